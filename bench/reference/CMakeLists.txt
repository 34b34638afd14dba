# The reference ray tracer (issue 9): Embree 3 casts the rays; the scene conventions come from the
# scene renderer (onyx_io: set_scene_camera, specular_face_of, the settings).
find_package(embree 3 REQUIRED)
add_library(onyx_reference STATIC reference.cpp)
target_link_libraries(onyx_reference PUBLIC onyx_io PRIVATE embree Threads::Threads)
