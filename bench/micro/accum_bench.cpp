// (5) Accumulation buffer at 1024x1024 (the default int16 accumulation format, RGBA8 colour):
// ACCUMULATE (accum += colour * value) and RETURN (colour = accum * value), one full-screen
// operation and a finish() per iteration.
#include <string>

#include "bench/micro/bench_common.hpp"

namespace onyx::bench {
namespace {

void run_accum(benchmark::State& state, AccumOp op, float value) {
  Context ctx(config(threads_arg(state)));
  ctx.clear_color(glm::vec4(0.2f, 0.4f, 0.6f, 0.8f));
  ctx.clear_accum(glm::vec4(0.0f));
  ctx.clear(kClearColor | kClearAccum);
  ctx.accumulate(AccumOp::Load, 0.5f);
  ctx.accumulate(op, value);  // warm-up
  ctx.finish();
  ctx.reset_stats();
  for (auto _ : state) {
    ctx.accumulate(op, value);
    ctx.finish();
    benchmark::ClobberMemory();
  }
  state.counters["Mpixel"] = mega_rate(kScreenPixels, state);
  const uint64_t want = static_cast<uint64_t>(state.iterations()) * static_cast<uint64_t>(kScreenPixels);
  const uint64_t got = ctx.stats().total.fullscreen_accum_pixels;
  if (got != want)
    state.SkipWithError(
        ("expected " + std::to_string(want) + " accumulation pixels, got " + std::to_string(got)).c_str());
}

void BM_AccumAccumulate(benchmark::State& state) { run_accum(state, AccumOp::Accumulate, 1.0f / 64.0f); }
void BM_AccumReturn(benchmark::State& state) { run_accum(state, AccumOp::Return, 1.0f); }
BENCHMARK(BM_AccumAccumulate)->Apply(thread_args)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AccumReturn)->Apply(thread_args)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace onyx::bench
