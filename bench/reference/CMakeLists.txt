# The reference ray tracer (issue 9): Embree 3 casts the rays; the scene conventions come from
# scenes/conventions.hpp, the specular faces and settings from the frame.
find_package(embree 3 REQUIRED)
add_library(onyx_reference STATIC reference.cpp)
target_link_libraries(onyx_reference PUBLIC onyx_frame PRIVATE embree Threads::Threads)
