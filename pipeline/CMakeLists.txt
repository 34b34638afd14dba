add_library(onyx_pipeline STATIC context.cpp stats.cpp trace.cpp replay.cpp)
target_link_libraries(onyx_pipeline PUBLIC onyx_raster glm::glm)
