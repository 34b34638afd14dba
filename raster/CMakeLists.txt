# Highway: the shading kernel's runtime dispatch (shade_simd.cpp), as in framebuffer/.
find_package(hwy REQUIRED)
add_library(onyx_raster STATIC clip.cpp image_transform.cpp setup.cpp rasterize.cpp shade_span.cpp shade_simd.cpp
                               thread_pool.cpp texture.cpp fog.cpp lighting.cpp ward_brdf.cpp)
target_link_libraries(onyx_raster PUBLIC onyx_framebuffer glm::glm Threads::Threads PRIVATE hwy::hwy)
if(ONYX_FUZZ OR ONYX_SANITIZE)
  # As framebuffer/simd.cpp: the fuzz and sanitizer builds compile the SIMD kernels without debug
  # information (clang 14's instruction selection crashes on AVX-512 kernels with it).
  set_source_files_properties(shade_simd.cpp PROPERTIES COMPILE_OPTIONS "-g0")
endif()
