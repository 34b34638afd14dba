#include <benchmark/benchmark.h>

#include "pipeline/api.hpp"

// BENCHMARK_MAIN with the allocator settings of onyx's programs (pipeline/context.hpp).
int main(int argc, char** argv) {
  onyx::keep_freed_memory_mapped();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
