# One test program, one file per pipeline stage (tests/<stage>_test.cpp), registered with CTest.
file(GLOB TEXVIEW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(texview_tests test_main.cpp support.cpp ${TEXVIEW_TEST_SOURCES})
if(NOT TARGET texview_study)  # the app (and with it app/bench) is not built
  add_subdirectory(${PROJECT_SOURCE_DIR}/app/bench ${CMAKE_CURRENT_BINARY_DIR}/bench)
endif()
target_link_libraries(texview_tests PRIVATE texview_engine texview_study texview_texgen Catch2::Catch2 texview::stb texview::hwy)
# The private stage headers (setup, shade, the SIMD kernels) have unit tests of their own.
target_include_directories(texview_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
target_compile_definitions(texview_tests PRIVATE
  TEXVIEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TEXVIEW_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
include(Catch)
catch_discover_tests(texview_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The steady-state frame allocates nothing: its own program, since it replaces operator new.
add_executable(texview_alloc_test alloc/alloc_test.cpp)
target_link_libraries(texview_alloc_test PRIVATE texview_engine)
target_compile_definitions(texview_alloc_test PRIVATE TEXVIEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME alloc.steady_frame COMMAND texview_alloc_test)

# Command-line and window tests run the real binary (shell scripts under tests/cli).
if(TEXVIEW_BUILD_APP)
  file(GLOB TEXVIEW_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
  foreach(script ${TEXVIEW_CLI_TESTS})
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:texview> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/out/cli)
  endforeach()
endif()

# The viewer's GL-free document unit (app/document.*) is tested here, without the app.
target_sources(texview_tests PRIVATE ${PROJECT_SOURCE_DIR}/app/document.cpp)
target_include_directories(texview_tests PRIVATE ${PROJECT_SOURCE_DIR}/app)
