add_library(onyx_techniques STATIC common.cpp transparency.cpp transparency_reference.cpp back_to_front.cpp front_to_back.cpp
  dual_peel.cpp wboit.cpp clip_surface.cpp specular_math.cpp specular.cpp shadow_volumes.cpp
  accumulated_frames.cpp sample_pattern.cpp)
target_link_libraries(onyx_techniques PUBLIC onyx_pipeline)

# The radiosity preprocess (section 6.3): a pure CPU library, no Context; Embree casts its rays.
find_package(embree 3 REQUIRED)
add_library(onyx_radiosity STATIC radiosity.cpp)
target_link_libraries(onyx_radiosity PUBLIC onyx_determinism $<BUILD_INTERFACE:onyx_options> glm::glm PRIVATE embree Threads::Threads)
