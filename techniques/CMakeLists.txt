add_library(onyx_techniques STATIC common.cpp transparency.cpp transparency_reference.cpp back_to_front.cpp front_to_back.cpp
  dual_peel.cpp wboit.cpp clip_surface.cpp specular_math.cpp specular.cpp shadow_volumes.cpp)
target_link_libraries(onyx_techniques PUBLIC onyx_pipeline)
