# One test program, one file per pipeline stage (tests/<stage>_test.cpp), registered with CTest.
file(GLOB TEXVIEW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(texview_tests test_main.cpp support.cpp ${TEXVIEW_TEST_SOURCES})
if(NOT TARGET texview_study)  # the app (and with it app/bench) is not built
  add_subdirectory(${PROJECT_SOURCE_DIR}/app/bench ${CMAKE_CURRENT_BINARY_DIR}/bench)
endif()
target_link_libraries(texview_tests PRIVATE texview_engine texview_study texview_texgen texview_modelgen Catch2::Catch2 texview::stb texview::hwy)
# test_main.cpp is Catch2's whole implementation (CATCH_CONFIG_RUNNER) and the longest test file to
# compile: 25.6 CPU s at Release's -O2, 16.6 at -O1, 14.5 at -O0. -O1 keeps the assertion handling
# every test calls optimised; the sanitizer build's -O0 below replaces it there.
set_source_files_properties(test_main.cpp PROPERTIES COMPILE_OPTIONS -O1)
# Under the sanitizers the test files themselves compile unoptimised (the engine they call stays
# at -O1): the sanitizer build took 8.6 of a clean-clone test.sh's 13 minutes, its 25 test files
# full of Catch2 assertions are a large part of it, and the tests' own code is not where the
# time of a test goes.
if(TEXVIEW_SANITIZE)
  set_source_files_properties(test_main.cpp support.cpp ${TEXVIEW_TEST_SOURCES} PROPERTIES COMPILE_OPTIONS -O0)
endif()
# Catch2's single header, the standard headers and the engine headers most test files include,
# parsed once for the program instead of once a file (about 1.4 CPU s a file in Release, 2 under the
# sanitizers). The header is built with the test files' own flags (-O0 under the sanitizers: GCC
# drops a precompiled header built at another -O, and -Werror=invalid-pch makes that an error).
# test_main.cpp defines CATCH_CONFIG_RUNNER before its include, and the app's two GL-free units
# are not test code: they are compiled as they are. Not through ccache (the developers' build/):
# ccache does not cache a file compiled with a precompiled header unless told to be sloppy about
# it, so there the files keep their plain includes and their cache hits; test.sh's builds use none.
if(NOT CMAKE_CXX_COMPILER_LAUNCHER MATCHES "ccache")
  target_precompile_headers(texview_tests PRIVATE <catch2/catch.hpp> <algorithm> <cmath> <cstdlib>
    <cstring> <filesystem> <fstream> <map> <random> <sstream> <string> <vector> <glm/glm.hpp>
    <glm/gtc/matrix_transform.hpp> <texview/renderer.h> <texview/image.h> <texview/mesh.h>
    <texview/texture.h> "support.h")
  target_compile_options(texview_tests PRIVATE -Werror=invalid-pch)
  set_source_files_properties(test_main.cpp ${PROJECT_SOURCE_DIR}/app/document.cpp
    ${PROJECT_SOURCE_DIR}/app/motion_quality.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
  if(TEXVIEW_SANITIZE)
    set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/texview_tests.dir/cmake_pch.hxx.cxx
      PROPERTIES COMPILE_OPTIONS -O0)
  endif()
endif()
# The private stage headers (setup, shade, the SIMD kernels) have unit tests of their own.
target_include_directories(texview_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
target_compile_definitions(texview_tests PRIVATE
  TEXVIEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TEXVIEW_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
include(Catch)
catch_discover_tests(texview_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# The unit entries that take seconds get a COST too: they exist only once ctest reads the
# discovered list, so the file that sets it is read after that list (see there).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/test_costs.cmake)
# catch_discover_tests makes one ctest entry a test case, named by the case; a ';' in a name splits
# it into two entries that match no case (test_main.cpp makes those fail rather than pass empty).
# This entry names the culprits before anyone has to read two mysterious failures.
add_test(NAME meta.test_names_have_no_semicolon
         COMMAND sh -c "! \"$1\" --list-test-names-only | grep -n ';'" sh $<TARGET_FILE:texview_tests>)

# The ThreadSanitizer pass of test.sh runs only the multi-threaded renderer tests: a program of
# their own, so that build compiles the engine and these files rather than every test and the study.
if(TEXVIEW_TSAN)
  add_executable(texview_thread_tests test_main.cpp support.cpp threads_test.cpp golden_test.cpp)
  target_link_libraries(texview_thread_tests PRIVATE texview_engine Catch2::Catch2)
  target_include_directories(texview_thread_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
  target_compile_definitions(texview_thread_tests PRIVATE
    TEXVIEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TEXVIEW_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
endif()

# The steady-state frame allocates nothing: its own program, since it replaces operator new.
add_executable(texview_alloc_test alloc/alloc_test.cpp)
target_link_libraries(texview_alloc_test PRIVATE texview_engine)
target_compile_definitions(texview_alloc_test PRIVATE TEXVIEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME alloc.steady_frame COMMAND texview_alloc_test)

# Command-line and window tests run the real binary (shell scripts under tests/cli).
# In the sanitizer build they run the app through tools/sanitized_app.sh (the GL driver stays
# loaded, see there), by way of a one-line launcher, since the scripts take one binary path.
if(TEXVIEW_BUILD_APP)
  set(TEXVIEW_CLI_BINARY $<TARGET_FILE:texview>)
  if(TEXVIEW_SANITIZE)
    set(TEXVIEW_CLI_BINARY ${CMAKE_CURRENT_BINARY_DIR}/texview-sanitized)
    file(GENERATE OUTPUT ${TEXVIEW_CLI_BINARY}
         CONTENT "#!/bin/sh\nexec '${PROJECT_SOURCE_DIR}/tools/sanitized_app.sh' '$<TARGET_FILE:texview>' \"$@\"\n"
         FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  endif()
  file(GLOB TEXVIEW_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
  # Each script's seconds in the ASan + UBSan stage of a quiet clean-clone run (2026-12-25 09:30,
  # ctest -j2; glbench_cli raised to 90 for the shadow and displacement cases merged since; the Release stage has the same order, about half the times). A script not listed
  # gets 30 (detail_study, new today), ahead of the unit entries (tests/test_costs.cmake).
  set(TEXVIEW_CLI_COSTS glbench_cli 90 export_cli 70 hostile_cli 68 viewer_compare 53 viewer_input 28
    viewer_export 26 viewer_screenshot 17 study_cli 17 viewer_recovery 17 viewer_files 14 render_cli 13
    model_cli 12 viewer_usability 11 mesh_cli 10 viewer_mesh 8 reference_cli 5 detail_cli 3 limits_cli 2)
  foreach(script ${TEXVIEW_CLI_TESTS})
    get_filename_component(name ${script} NAME_WE)
    # The surface-detail study's smoke test (a Python driver, gnuplot and ImageMagick around
    # `texview render` and `render --reference`) runs in the Release stage only: under the
    # sanitizers it took 81 s, and the engine paths it drives are the reference and displacement
    # unit tests' ([reference], [displace], [detail]), which the ASan stage runs.
    if(TEXVIEW_SANITIZE AND name STREQUAL "detail_study")
      continue()
    endif()
    add_test(NAME cli.${name} COMMAND bash ${script} ${TEXVIEW_CLI_BINARY} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/out/cli)
    # Under `ctest -j2` the longest entries start first, longest first, and the hundreds of short
    # unit entries fill the other core around them. Without a COST a fresh clone (no
    # Testing/Temporary/CTestCostData.txt yet, as in every clean ./test.sh) runs the entries in the
    # order ctest lists them, the 300 unit entries first and the scripts last, where the longest
    # can leave a core idle at the end. Later runs order by the times ctest recorded.
    list(FIND TEXVIEW_CLI_COSTS ${name} at)
    set(cost 30)
    if(at GREATER -1)
      math(EXPR at "${at} + 1")
      list(GET TEXVIEW_CLI_COSTS ${at} cost)
    endif()
    set_tests_properties(cli.${name} PROPERTIES COST ${cost})
  endforeach()
  # The GL peer's test also checks tools/plain_gl, the program its speed is checked against.
  set(plain_gl_env "PLAIN_GL=$<TARGET_FILE:plain_gl>")
  if(TEXVIEW_SANITIZE)
    list(APPEND plain_gl_env "PLAIN_GL_WRAP=${PROJECT_SOURCE_DIR}/tools/sanitized_app.sh")
  endif()
  set_tests_properties(cli.glbench_cli PROPERTIES ENVIRONMENT "${plain_gl_env}")
  # A script may do a costly step on a smaller input under the sanitizers, where it still runs
  # the same code (glbench_cli's displacement map): TEXVIEW_SANITIZED says it is one.
  if(TEXVIEW_SANITIZE)
    foreach(script ${TEXVIEW_CLI_TESTS})
      get_filename_component(name ${script} NAME_WE)
      if(TEST cli.${name})
        set_property(TEST cli.${name} APPEND PROPERTY ENVIRONMENT TEXVIEW_SANITIZED=1)
      endif()
    endforeach()
  endif()
endif()

# The viewer's GL-free units (app/document.*, app/motion_quality.*) are tested here, without the
# app: the objects the app links (app/CMakeLists.txt), or, where the app is not built, their sources.
if(TARGET texview_app_units)
  target_link_libraries(texview_tests PRIVATE texview_app_units)
else()
  target_sources(texview_tests PRIVATE ${PROJECT_SOURCE_DIR}/app/document.cpp ${PROJECT_SOURCE_DIR}/app/motion_quality.cpp)
endif()
target_include_directories(texview_tests PRIVATE ${PROJECT_SOURCE_DIR}/app)

# Sanitizer build: the LeakSanitizer suppressions for the GL driver still let our own leaks fail.
if(TEXVIEW_SANITIZE)
  add_executable(lsan_leak_check lsan_leak_check.cpp)
  target_link_libraries(lsan_leak_check PRIVATE texview_options)
  add_test(NAME lsan.own_leak_still_fails COMMAND lsan_leak_check)
  set_tests_properties(lsan.own_leak_still_fails PROPERTIES
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tools/lsan.supp"
    PASS_REGULAR_EXPRESSION "SUMMARY: AddressSanitizer: 100 byte\\(s\\) leaked in 1 allocation")
endif()
