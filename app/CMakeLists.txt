# One binary: the viewer plus the render, bench and generator subcommands.
add_subdirectory(bench)
file(GLOB TEXVIEW_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The viewer's GL-free units, which tests/ tests as well: compiled once for the app and the test
# program (an object library both link), not once for each.
add_library(texview_app_units OBJECT document.cpp motion_quality.cpp)
target_link_libraries(texview_app_units PUBLIC texview_engine)
list(REMOVE_ITEM TEXVIEW_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/document.cpp ${CMAKE_CURRENT_SOURCE_DIR}/motion_quality.cpp)
add_executable(texview ${TEXVIEW_APP_SOURCES})
target_link_libraries(texview PRIVATE texview_app_units texview_engine texview_bench texview_texgen texview_modelgen texview::imgui CLI11::CLI11 texview::stb)
target_compile_definitions(texview PRIVATE GL_GLEXT_PROTOTYPES GLFW_INCLUDE_GLEXT)
