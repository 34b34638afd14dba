add_library(onyx_techniques STATIC transparency.cpp back_to_front.cpp clip_surface.cpp front_to_back.cpp)
target_link_libraries(onyx_techniques PUBLIC onyx_pipeline)
