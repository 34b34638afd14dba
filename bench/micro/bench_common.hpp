// Shared helpers of the onyx benchmarks (bench/README.md).
#pragma once

#include <array>
#include <cstdint>

#include <benchmark/benchmark.h>
#include <glm/glm.hpp>

#include "pipeline/api.hpp"

namespace onyx::bench {

constexpr int kSize = 1024;  // framebuffer width and height of every benchmark
constexpr double kScreenPixels = static_cast<double>(kSize) * kSize;

// The default hardware configuration at kSize x kSize with `threads` tile workers
// (tile_size stays at its default, 64).
inline HardwareConfig config(int threads) {
  HardwareConfig hw;
  hw.width = kSize;
  hw.height = kSize;
  hw.threads = threads;
  return hw;
}

// The thread count is the benchmark's first argument.
inline int threads_arg(const benchmark::State& state) { return static_cast<int>(state.range(0)); }

// Registers the thread counts 1 and 2 and the wall-clock timing every benchmark needs: the
// tiles run on pool threads, whose CPU time the default (main-thread CPU) timer would miss.
inline void thread_args(benchmark::internal::Benchmark* b) { b->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime(); }

// A full-screen quad (two triangles) at NDC depth z, with identity matrices.
struct FullScreenQuad {
  std::array<glm::vec3, 6> positions;
  explicit FullScreenQuad(float z)
      : positions{glm::vec3(-1, -1, z), glm::vec3(1, -1, z), glm::vec3(1, 1, z),
                  glm::vec3(-1, -1, z), glm::vec3(1, 1, z),  glm::vec3(-1, 1, z)} {}
  void draw(Context& ctx) const {
    VertexInput v;
    v.positions = positions;
    ctx.draw_triangles(v);
  }
};

// A rate counter in millions of `items` per second of wall-clock time.
inline benchmark::Counter mega_rate(double items_per_iteration, const benchmark::State& state) {
  return benchmark::Counter(items_per_iteration * static_cast<double>(state.iterations()) * 1e-6,
                            benchmark::Counter::kIsRate);
}

// The timed loop of a fill benchmark: the quad drawn once untimed (the buffers are allocated and
// touched before timing), then once per iteration with a finish; the rate in Mpixel/s.
inline void time_quad_fill(benchmark::State& state, Context& ctx, const FullScreenQuad& quad) {
  quad.draw(ctx);
  ctx.finish();
  for (auto _ : state) {
    quad.draw(ctx);
    ctx.finish();
    benchmark::ClobberMemory();
  }
  state.counters["Mpixel"] = mega_rate(kScreenPixels, state);
}

}  // namespace onyx::bench
