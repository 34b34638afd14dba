add_library(onyx_raster STATIC clip.cpp image_transform.cpp setup.cpp rasterize.cpp thread_pool.cpp texture.cpp fog.cpp lighting.cpp ward_brdf.cpp)
target_link_libraries(onyx_raster PUBLIC onyx_framebuffer glm::glm Threads::Threads)
