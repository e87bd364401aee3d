cmake_minimum_required(VERSION 3.20)
project(texview LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TEXVIEW_BUILD_TESTS "Build the Catch2 test program" ON)
option(TEXVIEW_BUILD_APP "Build the texview binary (needs GLFW, GL, ImGui)" ON)
option(TEXVIEW_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(TEXVIEW_TSAN "Build with ThreadSanitizer (tests only: the parallel frame)" OFF)
option(TEXVIEW_FUZZ "Build only the libFuzzer targets under tests/fuzz/ (clang, ASan + UBSan)" OFF)

# Warnings and optimisation travel on one interface target (pbrt-v4 / filament style).
add_library(texview_options INTERFACE)
target_compile_options(texview_options INTERFACE -Wall -Wextra -Wno-missing-field-initializers
  $<$<CONFIG:Release>:-O2 -march=x86-64-v2 -fno-math-errno>)
if(TEXVIEW_SANITIZE)
  # GCC 12 gives false -Wmaybe-uninitialized warnings under ASan instrumentation.
  # -O1 after Release's -O2: the instrumented build compiles in far less time, still fast enough.
  target_compile_options(texview_options INTERFACE -O1 -fsanitize=address,undefined -fno-omit-frame-pointer
    -Wno-maybe-uninitialized)
  # -no-pie: a position-independent executable carries a relative relocation for every pointer in
  # its data, and the sanitizers' metadata (global descriptors, type descriptors) make that 1.8
  # million of them in the app (44 MB of .rela.dyn, 720 without PIE), which the loader applies,
  # writing those pages, at every start: 0.12 of the 0.27 CPU s a refused render took, and the
  # ASan test stage starts the app and the test program about 600 times.
  target_link_options(texview_options INTERFACE -fsanitize=address,undefined -no-pie)
endif()
if(TEXVIEW_TSAN)
  if(TEXVIEW_SANITIZE OR TEXVIEW_FUZZ)
    message(FATAL_ERROR "TEXVIEW_TSAN cannot be combined with TEXVIEW_SANITIZE or TEXVIEW_FUZZ")
  endif()
  # -g1: the line tables and function descriptions a report's stack needs (file:line, inlined
  # frames included), without the variables' debug information full -g writes: a quarter of each
  # file's compile time (shade.cpp 5.39 -> 4.05 CPU s, renderer.cpp 7.67 -> 5.94).
  target_compile_options(texview_options INTERFACE -O1 -fsanitize=thread -fno-omit-frame-pointer -g1)
  target_link_options(texview_options INTERFACE -fsanitize=thread)
endif()
if(TEXVIEW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TEXVIEW_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for libFuzzer on every source; UB aborts so that libFuzzer records the input.
  target_compile_options(texview_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -gline-tables-only)
  target_link_options(texview_options INTERFACE -fsanitize=address,undefined)
  set(TEXVIEW_BUILD_APP OFF)
  set(TEXVIEW_BUILD_TESTS OFF)
endif()

include(third_party/packages.cmake)

add_subdirectory(engine)
if(TEXVIEW_BUILD_APP)
  add_subdirectory(app)
  add_subdirectory(tools/plain_gl)
  # docs/performance.md, "Roofline": a timing tool no test runs, so the sanitizer build, which
  # exists to run the tests, does not compile it (the Release build still does).
  if(NOT TEXVIEW_SANITIZE)
    add_subdirectory(tools/roofline)
  endif()
endif()
if(TEXVIEW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TEXVIEW_BUILD_TESTS OR TEXVIEW_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
