# The texture library's generator (assets/textures): a unit beside the frame's stages, used by
# `texview gen-textures` and the tests, not by a frame.
add_library(texview_texgen STATIC texgen.cpp)
target_link_libraries(texview_texgen PUBLIC texview_engine PRIVATE texview::stb)
