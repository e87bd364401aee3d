# The roofline of docs/performance.md (issue 25 §4): micro-benchmarks of the machine's bounds for
# each kind of work a frame does, and the engine's stages per unit of work beside them.
add_executable(roofline roofline.cpp roofline_kernels.cpp)
target_link_libraries(roofline PRIVATE texview_engine texview::hwy)
target_include_directories(roofline PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # HWY_TARGET_INCLUDE
# The kernels time what the hardware does, not what the compiler may fold: no FMA contraction
# questions arise (they use FMA on purpose), but keep the loops as written.
set_source_files_properties(roofline_kernels.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
