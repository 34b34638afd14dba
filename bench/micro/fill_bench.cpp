// Full-screen fill rate at 1024x1024: (1) depth+stencil only, (2) depth EQUAL + additive blend.
#include <string>

#include "bench/micro/bench_common.hpp"

namespace onyx::bench {
namespace {

// Checks that every iteration (and the warm-up) passed every pixel of the screen.
void check_all_passed(benchmark::State& state, Context& ctx, uint64_t draws) {
  const uint64_t want = draws * static_cast<uint64_t>(kScreenPixels);
  const uint64_t got = ctx.stats().total.occlusion_passed;
  if (got != want)
    state.SkipWithError(
        ("expected " + std::to_string(want) + " fragments to pass, got " + std::to_string(got)).c_str());
}

// (1) Colour writes off, stencil INCR_WRAP on zpass, depth ALWAYS with writes to Z buffer 0:
// every pixel of the quad reads and writes stencil and writes depth.
void BM_DepthStencilFill(benchmark::State& state) {
  Context ctx(config(threads_arg(state)));
  ctx.color_write_mask(0);
  ctx.stencil_enable(true);
  ctx.stencil_func(CompareFunc::Always, 0, 0xFFu);
  ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::IncrWrap);
  ctx.depth_function(0, CompareFunc::Always);
  ctx.depth_write(0);
  const FullScreenQuad quad(0.0f);
  time_quad_fill(state, ctx, quad);
  check_all_passed(state, ctx, static_cast<uint64_t>(state.iterations()) + 1);
}
BENCHMARK(BM_DepthStencilFill)->Apply(thread_args)->Unit(benchmark::kMillisecond);

// (2) Depth laid down once; each iteration: depth EQUAL against it, no depth write, blend
// ONE, ONE (the additive light-accumulation pass of section 6.1.1).
void BM_DepthEqualAdditiveFill(benchmark::State& state) {
  Context ctx(config(threads_arg(state)));
  const FullScreenQuad quad(0.25f);
  ctx.clear_color(glm::vec4(0.0f));
  ctx.clear(kClearColor | kClearDepth);
  ctx.color_write_mask(0);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_write(0);
  quad.draw(ctx);
  ctx.finish();
  ctx.reset_stats();

  ctx.color_write_mask(0xFFFFFFFFu);
  ctx.depth_function(0, CompareFunc::Equal);
  ctx.depth_write(Context::kNoBuffer);
  ctx.blend_function(BlendFactor::One, BlendFactor::One);
  ctx.color(glm::vec4(1.0f / 255.0f, 2.0f / 255.0f, 3.0f / 255.0f, 1.0f / 255.0f));
  time_quad_fill(state, ctx, quad);
  check_all_passed(state, ctx, static_cast<uint64_t>(state.iterations()) + 1);
}
BENCHMARK(BM_DepthEqualAdditiveFill)->Apply(thread_args)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace onyx::bench
