# The scene generators (the bundled suite and the plain-glTF corpus, on their shared writer): glm
# and nlohmann_json only (no pipeline), so make_scenes builds on its own; onyx_scenes carries them
# too (PUBLIC), so whatever links onyx_scenes can regenerate.
add_library(onyx_scene_suite STATIC gltf_writer.cpp scene_suite.cpp plain_suite.cpp)
target_link_libraries(onyx_scene_suite PUBLIC glm::glm nlohmann_json::nlohmann_json PRIVATE $<BUILD_INTERFACE:onyx_options>)
target_link_libraries(onyx_scene_suite PUBLIC onyx_determinism)
add_executable(make_scenes make_scenes.cpp)
target_link_libraries(make_scenes PRIVATE onyx_scene_suite onyx_options)

# The scene model, the glTF validation layer and loader, the conventions the frame and the reference share, and the
# bundled scenes (found in the source tree).
add_library(onyx_scenes STATIC scene.cpp gltf_validate.cpp gltf_loader.cpp standard_materials.cpp conventions.cpp
            bundled.cpp)
target_link_libraries(onyx_scenes PUBLIC onyx_pipeline glm::glm onyx_scene_suite PRIVATE TinyGLTF::TinyGLTF
                      nlohmann_json::nlohmann_json)
include(GNUInstallDirs)
set_source_files_properties(bundled.cpp PROPERTIES COMPILE_DEFINITIONS
                            "ONYX_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\";ONYX_INSTALL_DATADIR=\"${CMAKE_INSTALL_FULL_DATADIR}\"")
