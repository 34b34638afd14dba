// (4) Per-pass overhead: one state change (blend function toggled between replace and
// SRC_ALPHA, ONE_MINUS_SRC_ALPHA), one small triangle, then finish(), at 1024x1024.
// Time per iteration is microseconds per pass; us_per_pass repeats it as a counter.
#include <chrono>
#include <string>

#include "bench/micro/bench_common.hpp"

namespace onyx::bench {
namespace {

struct TinyTriangle {
  std::array<glm::vec3, 3> positions{glm::vec3(100, 100, 0), glm::vec3(104, 100, 0), glm::vec3(100, 104, 0)};
  void draw(Context& ctx) const {
    VertexInput v;
    v.positions = positions;
    ctx.draw_triangles(v);
  }
};

void setup(Context& ctx) {
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.ortho(0.0f, static_cast<float>(kSize), 0.0f, static_cast<float>(kSize), -1.0f, 1.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.depth_function(0, CompareFunc::Always);
  ctx.color(glm::vec4(0.5f, 0.5f, 0.5f, 0.5f));
}

void toggle_blend(Context& ctx, bool& on) {
  on = !on;
  if (on) ctx.blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
  else ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
}

template <bool kScoped>
void BM_TinyDrawStateChange_usPerPass(benchmark::State& state) {
  Context ctx(config(threads_arg(state)));
  setup(ctx);
  const TinyTriangle tri;
  bool on = false;
  tri.draw(ctx);  // warm-up
  const uint64_t per_draw = ctx.stats().total.raster_fragments;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    if constexpr (kScoped) ctx.begin_pass(PassKind::Other, "tiny");
    toggle_blend(ctx, on);
    tri.draw(ctx);
    if constexpr (kScoped) ctx.end_pass();
    ctx.finish();
    benchmark::ClobberMemory();
  }
  const auto t1 = std::chrono::steady_clock::now();
  state.counters["us_per_pass"] =
      std::chrono::duration<double, std::micro>(t1 - t0).count() / static_cast<double>(state.iterations());
  const uint64_t want = per_draw * (static_cast<uint64_t>(state.iterations()) + 1);
  const uint64_t got = ctx.stats().total.raster_fragments;
  if (per_draw == 0 || got != want)
    state.SkipWithError(("expected " + std::to_string(want) + " fragments, got " + std::to_string(got)).c_str());
}
BENCHMARK(BM_TinyDrawStateChange_usPerPass<false>)
    ->Name("BM_TinyDrawStateChange_usPerPass")
    ->Apply(thread_args)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TinyDrawStateChange_usPerPass<true>)
    ->Name("BM_TinyDrawStateChangeInPass_usPerPass")
    ->Apply(thread_args)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace onyx::bench
