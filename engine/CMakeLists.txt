# The engine: scene in, pixels out. No window, GL or ImGui here.
file(GLOB TEXVIEW_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(texview_engine STATIC ${TEXVIEW_ENGINE_SOURCES})
target_include_directories(texview_engine PUBLIC include PRIVATE src)
target_link_libraries(texview_engine
  PUBLIC glm::glm texview_options
  PRIVATE nlohmann_json::nlohmann_json texview::stb Threads::Threads)
target_compile_definitions(texview_engine PRIVATE
  TEXVIEW_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets"
  GLM_FORCE_INLINE)
target_compile_definitions(texview_engine PUBLIC GLM_ENABLE_EXPERIMENTAL)

add_subdirectory(texgen)
