# The engine: scene in, pixels out. No window, GL or ImGui here.
file(GLOB TEXVIEW_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The SIMD kernels first, shade_simd.cpp (the longest compile in every build) at their head: a
# build compiles a target's files in this order, so the long ones start first and the short ones
# fill the other core beside them. Listed alphabetically, shade_simd.cpp started among the last and
# compiled alone while the other core waited for the engine (ASan build, docs/testing.md).
file(GLOB TEXVIEW_ENGINE_KERNELS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*_simd.cpp)
list(REMOVE_ITEM TEXVIEW_ENGINE_SOURCES ${TEXVIEW_ENGINE_KERNELS})
list(REMOVE_ITEM TEXVIEW_ENGINE_KERNELS ${CMAKE_CURRENT_SOURCE_DIR}/src/shade_simd.cpp)
add_library(texview_engine STATIC src/shade_simd.cpp ${TEXVIEW_ENGINE_KERNELS} ${TEXVIEW_ENGINE_SOURCES})
target_include_directories(texview_engine PUBLIC include PRIVATE src)
target_link_libraries(texview_engine
  PUBLIC glm::glm texview_options
  PRIVATE nlohmann_json::nlohmann_json texview::stb texview::hwy texview::tinyobjloader texview::meshoptimizer
          texview::embree texview::assimp ZLIB::ZLIB
          Threads::Threads)
target_compile_definitions(texview_engine PRIVATE
  TEXVIEW_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets"
  GLM_FORCE_INLINE)
# Sanitizer and fuzz builds compile only the baseline (SSE4) kernels: the AVX2 and AVX-512 ones
# are the same Highway source with wider vectors, and the Release suite compares every target
# with the scalar kernel bit for bit (tests/simd_test.cpp). Instrumented, each extra target cost
# about a minute of shade_simd.cpp alone (2 min for SSE4 + AVX2 under GCC's ASan at -O1), on the
# critical path of ./test.sh.
set(TEXVIEW_HWY_DISABLED "HWY_SSSE3")
if(TEXVIEW_SANITIZE OR TEXVIEW_TSAN OR TEXVIEW_FUZZ)
  set(TEXVIEW_HWY_DISABLED "(HWY_SSSE3|HWY_AVX2|HWY_AVX3)")
endif()
target_compile_definitions(texview_engine PUBLIC GLM_ENABLE_EXPERIMENTAL
  # SSSE3 is below the x86-64-v2 baseline (SSE4), so its kernels could never be chosen; not
  # compiling them saves a quarter of shade_simd.cpp's build. Public so tests see the same set.
  HWY_DISABLED_TARGETS=${TEXVIEW_HWY_DISABLED})
# The SIMD kernels repeat the scalar kernels' arithmetic operation for operation, so that the
# colours agree bit for bit. GCC contracts a*b+c into FMA by default in C++ wherever the target
# has FMA (the AVX2 and AVX-512 builds of these files); forbid it here.
if(TEXVIEW_FUZZ)
  # The fuzz targets read files and never shade; clang's fuzzer + ASan instrumentation of the
  # Highway kernels took over 15 minutes for this one file, so it is built plain and unoptimised.
  set_source_files_properties(src/shade_simd.cpp src/shade_detail_simd.cpp src/vertex_simd.cpp src/setup_simd.cpp src/raster_simd.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-sanitize=all;-O0")
else()
  set_source_files_properties(src/shade_simd.cpp src/shade_detail_simd.cpp src/vertex_simd.cpp src/setup_simd.cpp src/raster_simd.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()

add_subdirectory(texgen)
add_subdirectory(modelgen)
