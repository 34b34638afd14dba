add_library(onyx_scenes STATIC scene.cpp gltf_loader.cpp)
target_link_libraries(onyx_scenes PUBLIC onyx_pipeline glm::glm PRIVATE TinyGLTF::TinyGLTF)
