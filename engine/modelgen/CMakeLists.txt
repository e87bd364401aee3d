# The model library's generator (assets/models): a unit beside the frame's stages, used by
# `texview gen-models` and the tests, not by a frame.
add_library(texview_modelgen STATIC modelgen.cpp)
target_link_libraries(texview_modelgen PUBLIC texview_engine PRIVATE texview::stb)
