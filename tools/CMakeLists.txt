# The face: the onyx command line (render, replay, scenes, compare, sweep, reference).
add_executable(onyx onyx.cpp)
target_link_libraries(onyx PRIVATE onyx_frame onyx_io onyx_reference onyx_studies)
