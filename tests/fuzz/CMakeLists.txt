# Fuzz targets (docs/fuzzing.md). With TEXVIEW_FUZZ=ON (clang) they link libFuzzer and every
# source, the engine's included, carries ASan + UBSan + coverage instrumentation. In the ordinary
# builds the same targets link replay_main.cpp instead, so CTest replays the seed corpora and the
# committed regression inputs everywhere (under ASan + UBSan in the sanitizer build).
set(TEXVIEW_FUZZ_TARGETS scene camera_path image obj assimp)

# The replay programs' shared main, compiled once for the five of them.
if(NOT TEXVIEW_FUZZ)
  add_library(texview_fuzz_replay_main OBJECT replay_main.cpp)
  target_link_libraries(texview_fuzz_replay_main PRIVATE texview_options)
endif()

foreach(name ${TEXVIEW_FUZZ_TARGETS})
  if(TEXVIEW_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} ${name}_fuzz.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_${name}_replay)
    add_executable(${exe} ${name}_fuzz.cpp)
    target_link_libraries(${exe} PRIVATE texview_fuzz_replay_main)
  endif()
  target_link_libraries(${exe} PRIVATE texview_engine)
  if(name STREQUAL "image")
    target_sources(${exe} PRIVATE stb_image_instrumented.cpp)
    target_link_libraries(${exe} PRIVATE texview::stb)
    # stb_image's own code is third-party: keep its warnings out of ours. Two of UBSan's checks
    # are off in this file only, each for a harmless report in Debian's stb_image 2.27 that no
    # check of ours in front of it can prevent (docs/fuzzing.md, findings 4 and 9):
    # - nonnull-attribute: memcpy of length 0 from a null buffer for an empty first IDAT chunk
    #   (a legal PNG; tests/fuzz/regressions/image/png_empty_idat.png);
    # - shift (shift-exponent; GCC 12 ignores -fno-sanitize=shift-exponent, so the whole
    #   shift group): corrupt progressive AC data (an end-of-band run longer than the bits
    #   left) drives the bit reader's count below zero and it shifts a byte by 32 or more
    #   (upstream issue 1293, fixed in 2.28). The byte only feeds the pixels of the corrupt
    #   file; no memory access depends on it (tests/fuzz/regressions/image/jpeg_prog_ac_eob_run_past_data.jpg).
    set_source_files_properties(stb_image_instrumented.cpp PROPERTIES COMPILE_OPTIONS
      "-w;-fno-sanitize=nonnull-attribute;-fno-sanitize=shift")
  endif()

  # Every seed and every committed crash input must run clean.
  file(GLOB inputs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}/*
                                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}/*)
  if(inputs)
    add_test(NAME fuzz.replay.${name} COMMAND ${exe} ${inputs})
    # tools/lsan.supp: third-party modules' own leaks only (assimp's FBX parser leaks on broken
    # files); however CTest is started (test.sh's sanitizer pass sets it too, run.sh does not).
    set_tests_properties(fuzz.replay.${name} PROPERTIES LABELS fuzz
      ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tools/lsan.supp:print_suppressions=0")
  endif()
endforeach()
