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

# Warnings and optimisation travel on one interface target (pbrt-v4 / filament style).
add_library(texview_options INTERFACE)
target_compile_options(texview_options INTERFACE -Wall -Wextra -Wno-missing-field-initializers
  $<$<CONFIG:Release>:-O2 -march=x86-64-v2 -fno-math-errno>)
if(TEXVIEW_SANITIZE)
  # GCC 12 gives false -Wmaybe-uninitialized warnings under ASan instrumentation.
  target_compile_options(texview_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -Wno-maybe-uninitialized)
  target_link_options(texview_options INTERFACE -fsanitize=address,undefined)
endif()

include(third_party/packages.cmake)

add_subdirectory(engine)
if(TEXVIEW_BUILD_APP)
  add_subdirectory(app)
endif()
if(TEXVIEW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
