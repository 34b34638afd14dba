add_library(onyx_framebuffer STATIC config.cpp buffers.cpp fragment_ops.cpp)
target_link_libraries(onyx_framebuffer PUBLIC onyx_options)
