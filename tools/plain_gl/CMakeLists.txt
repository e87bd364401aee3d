# The check on the GL peer (issue 20, docs/llvmpipe.md): a plain OpenGL 3.3 program drawing the same
# frame as `texview bench --gl`, sharing no GL code with it.
add_executable(plain_gl plain_gl.cpp)
target_link_libraries(plain_gl PRIVATE texview_engine texview_study texview::imgui)
target_compile_definitions(plain_gl PRIVATE GL_GLEXT_PROTOTYPES GLFW_INCLUDE_GLEXT)
