# Highway: the SIMD kernels' runtime dispatch (framebuffer/simd.cpp, docs/decisions.md).
find_package(hwy REQUIRED)
add_library(onyx_framebuffer STATIC config.cpp buffers.cpp memory.cpp fragment_ops.cpp simd.cpp)
target_link_libraries(onyx_framebuffer PUBLIC onyx_determinism $<BUILD_INTERFACE:onyx_options> PRIVATE hwy::hwy)
if(ONYX_FUZZ OR ONYX_SANITIZE)
  # clang 14 crashes in instruction selection (SelectionDAG::salvageDebugInfo) on the AVX-512
  # depth and stencil kernel when it keeps debug information: the fuzz and sanitizer builds, the
  # ones built with debug information, compile the kernels without it.
  set_source_files_properties(simd.cpp PROPERTIES COMPILE_OPTIONS "-g0")
endif()
