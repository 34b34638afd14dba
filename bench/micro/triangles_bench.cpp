// (3) Small-triangle throughput: 200k right triangles with 4 px legs (area 8 px, so about 8
// covered pixels each), scattered over a 1024x1024 viewport, ortho projection, depth LESS,
// Gouraud colour on. One draw call per iteration, after a clear of Z buffer 0 so that the
// depth test keeps passing (overlaps still fail it where they are behind).
#include <vector>

#include "bench/micro/bench_common.hpp"
#include "bench/random.hpp"

namespace onyx::bench {
namespace {

constexpr size_t kTriangles = 200'000;
constexpr float kLeg = 4.0f;

using Random = SplitMix64;

struct Scatter {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec4> colors;
  Scatter() {
    Random r{12345};
    positions.reserve(3 * kTriangles);
    colors.reserve(3 * kTriangles);
    const float span = static_cast<float>(kSize) - kLeg;
    for (size_t i = 0; i < kTriangles; ++i) {
      const float x = r.unit() * span, y = r.unit() * span;
      const float z = r.unit() * 1.8f - 0.9f;  // eye z; ortho near -1, far 1
      const glm::vec4 c(r.unit(), r.unit(), r.unit(), 1.0f);
      for (const glm::vec3& p : {glm::vec3(x, y, z), glm::vec3(x + kLeg, y, z), glm::vec3(x, y + kLeg, z)}) {
        positions.push_back(p);
        colors.push_back(c);
      }
    }
  }
  void draw(Context& ctx) const {
    VertexInput v;
    v.positions = positions;
    v.colors = colors;
    ctx.draw_triangles(v);
  }
};

void BM_SmallTriangles(benchmark::State& state) {
  static const Scatter scatter;
  Context ctx(config(threads_arg(state)));
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.ortho(0.0f, static_cast<float>(kSize), 0.0f, static_cast<float>(kSize), -1.0f, 1.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
  ctx.clear(kClearColor);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_write(0);
  ctx.depth_clear(0, 1.0);  // warm-up
  scatter.draw(ctx);
  ctx.finish();
  ctx.reset_stats();
  for (auto _ : state) {
    ctx.depth_clear(0, 1.0);
    scatter.draw(ctx);
    ctx.finish();
    benchmark::ClobberMemory();
  }
  const UnitCounters c = ctx.stats().total;
  const auto iters = static_cast<double>(state.iterations());
  state.counters["Mtri"] = mega_rate(static_cast<double>(kTriangles), state);
  // Work actually done per triangle, as a check of the scene (not rates).
  state.counters["frag_per_tri"] = static_cast<double>(c.raster_fragments) / (iters * kTriangles);
  state.counters["bins_per_tri"] = static_cast<double>(c.setup_tile_bins) / (iters * kTriangles);
  if (c.setup_triangles_setup != static_cast<uint64_t>(state.iterations()) * kTriangles)
    state.SkipWithError("not every triangle was set up");
}
BENCHMARK(BM_SmallTriangles)->Apply(thread_args)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace onyx::bench
