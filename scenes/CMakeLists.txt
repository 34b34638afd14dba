# The scene suite generator: glm and nlohmann_json only (no pipeline), so make_scenes builds on
# its own; onyx_scenes carries it too (PUBLIC), so whatever links onyx_scenes can regenerate.
add_library(onyx_scene_suite STATIC scene_suite.cpp)
target_link_libraries(onyx_scene_suite PUBLIC glm::glm PRIVATE onyx_options nlohmann_json::nlohmann_json)
target_include_directories(onyx_scene_suite PUBLIC ${CMAKE_SOURCE_DIR})
add_executable(make_scenes make_scenes.cpp)
target_link_libraries(make_scenes PRIVATE onyx_scene_suite onyx_options)

# The scene model, the glTF validation layer and loader, the conventions the frame and the reference share, and the
# bundled scenes (found in the source tree).
add_library(onyx_scenes STATIC scene.cpp gltf_validate.cpp gltf_loader.cpp conventions.cpp bundled.cpp)
target_link_libraries(onyx_scenes PUBLIC onyx_pipeline glm::glm onyx_scene_suite PRIVATE TinyGLTF::TinyGLTF
                      nlohmann_json::nlohmann_json)
set_source_files_properties(bundled.cpp PROPERTIES COMPILE_DEFINITIONS ONYX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
