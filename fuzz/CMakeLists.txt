# Fuzz targets (docs/fuzzing.md). With TEXVIEW_FUZZ=ON (clang) they link libFuzzer and every
# source, the engine's included, carries ASan + UBSan + coverage instrumentation. In the ordinary
# builds the same targets link replay_main.cpp instead, so CTest replays the seed corpora and the
# committed regression inputs everywhere (under ASan + UBSan in the sanitizer build).
set(TEXVIEW_FUZZ_TARGETS scene camera_path image)

foreach(name ${TEXVIEW_FUZZ_TARGETS})
  if(TEXVIEW_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} ${name}_fuzz.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_${name}_replay)
    add_executable(${exe} ${name}_fuzz.cpp replay_main.cpp)
  endif()
  target_link_libraries(${exe} PRIVATE texview_engine)
  if(name STREQUAL "image")
    target_sources(${exe} PRIVATE stb_image_instrumented.cpp)
    target_link_libraries(${exe} PRIVATE texview::stb)
    # stb_image's own code is third-party: keep its warnings out of ours. It passes a null
    # buffer with length 0 to memcpy for an empty first IDAT chunk (a legal PNG): harmless, but
    # UBSan's nonnull-attribute check stops on it, so that one check is off in this file only
    # (docs/fuzzing.md, fuzz/regressions/image/png_empty_idat.png).
    set_source_files_properties(stb_image_instrumented.cpp PROPERTIES COMPILE_OPTIONS "-w;-fno-sanitize=nonnull-attribute")
  endif()

  # Every seed and every committed crash input must run clean.
  file(GLOB inputs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}/*
                                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}/*)
  if(inputs)
    add_test(NAME fuzz.replay.${name} COMMAND ${exe} ${inputs})
    set_tests_properties(fuzz.replay.${name} PROPERTIES LABELS fuzz)
  endif()
endforeach()
