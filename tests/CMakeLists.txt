# One test program, one file per pipeline stage (tests/<stage>_test.cpp), registered with CTest.
file(GLOB TEXVIEW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(texview_tests test_main.cpp support.cpp ${TEXVIEW_TEST_SOURCES})
target_link_libraries(texview_tests PRIVATE texview_engine Catch2::Catch2 texview::stb)
target_compile_definitions(texview_tests PRIVATE
  TEXVIEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TEXVIEW_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
include(Catch)
catch_discover_tests(texview_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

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
