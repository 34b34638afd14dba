#include <cstring>
#include <iostream>

#include <benchmark/benchmark.h>

#include "bench/micro/scene_bench.hpp"
#include "pipeline/api.hpp"

// BENCHMARK_MAIN with the allocator settings of onyx's programs (pipeline/context.hpp), and the
// scene benchmarks registered from the scene options (bench/micro/scene_bench.hpp).
int main(int argc, char** argv) {
  onyx::keep_freed_memory_mapped();
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--help") == 0) std::cout << onyx::bench::kSceneOptionsHelp << "\n";
  try {
    onyx::bench::register_scene_benchmarks(onyx::bench::parse_scene_options(argc, argv));
  } catch (const onyx::Error& e) {
    std::cerr << "onyx_bench: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "onyx_bench: internal error: " << e.what() << "\n";
    return 3;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
