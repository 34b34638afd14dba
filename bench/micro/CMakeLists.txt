# Google Benchmark programs: one executable, onyx_bench (in ${CMAKE_BINARY_DIR}/bin).
# See bench/README.md; bench/run_benchmarks.sh builds Release and runs them.
add_executable(onyx_bench
  bench_main.cpp
  fill_bench.cpp
  triangles_bench.cpp
  state_change_bench.cpp
  accum_bench.cpp
  scene_bench.cpp)
target_link_libraries(onyx_bench PRIVATE onyx_frame benchmark::benchmark)
