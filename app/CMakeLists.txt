# One binary: the viewer plus the render, bench and generator subcommands.
add_subdirectory(bench)
file(GLOB TEXVIEW_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(texview ${TEXVIEW_APP_SOURCES})
target_link_libraries(texview PRIVATE texview_engine texview_bench texview_texgen texview_modelgen texview::imgui CLI11::CLI11 texview::stb)
target_compile_definitions(texview PRIVATE GL_GLEXT_PROTOTYPES GLFW_INCLUDE_GLEXT)
