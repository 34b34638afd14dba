# Highway: the SIMD kernels' runtime dispatch (framebuffer/simd.cpp, docs/decisions.md).
find_package(hwy REQUIRED)
add_library(onyx_framebuffer STATIC config.cpp buffers.cpp fragment_ops.cpp simd.cpp)
target_link_libraries(onyx_framebuffer PUBLIC onyx_options PRIVATE hwy::hwy)
