# The benchmarks and the study: not part of the viewer. texview_study (the SPEC §7 scenes and the
# statistics) needs only the engine, so the tests link it too; texview_bench adds the CPU bench,
# the GL peer and the study runners, and is linked into the single texview binary.
add_library(texview_study STATIC gallery.cpp study_scene.cpp stats.cpp)
target_include_directories(texview_study PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(texview_study PUBLIC texview_engine)

if(TEXVIEW_BUILD_APP)
  add_library(texview_bench STATIC accuracy.cpp charts.cpp coursework.cpp cpu_bench.cpp glbench.cpp machine.cpp study.cpp)
  target_link_libraries(texview_bench PUBLIC texview_study PRIVATE texview::imgui)
  target_compile_definitions(texview_bench PRIVATE GL_GLEXT_PROTOTYPES GLFW_INCLUDE_GLEXT)
endif()
