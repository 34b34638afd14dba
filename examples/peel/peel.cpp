#include "examples/peel/peel.hpp"

#include <string>
#include <utility>

namespace peel {

using namespace onyx;

Requirements requirements(int depth_buffers) {
  Requirements r;
  r.depth_buffers = depth_buffers >= 3 ? 3 : 2;
  return r;
}

namespace {

void tests_off(Context& ctx) {
  for (int b = 0; b < ctx.config().depth_buffers; ++b) ctx.depth_function(b, CompareFunc::None);
}

}  // namespace

Result peel(Context& ctx, const std::function<void(Context&)>& draw_opaque,
            const std::function<void(Context&)>& draw_transparent, int max_layers) {
  Result result;
  result.static_opaque = ctx.config().depth_buffers >= 3;
  ctx.require(requirements(ctx.config().depth_buffers), "peel (examples/peel)");
  const int opaque_z = 2;  // TZ only
  int previous = 0, current = 1;
  {
    PassScope pass(ctx, PassKind::Clear, "clear");
    ctx.clear_color(glm::vec4(0.0f));
    ctx.clear(kClearColor);
  }
  if (result.static_opaque) {
    PassScope pass(ctx, PassKind::DepthOnly, "opaque depth (STATIC)");
    ctx.color_write_mask(0);
    tests_off(ctx);
    ctx.depth_clear(opaque_z, 1.0);
    ctx.depth_function(opaque_z, CompareFunc::Less);
    ctx.depth_write(opaque_z);
    draw_opaque(ctx);
  }
  for (int layer = 0; layer < max_layers; ++layer) {
    const std::string label = "layer " + std::to_string(layer + 1);
    uint64_t passed = 0;
    {
      // The nearest transparent fragment behind the last layer and in front of the opaque ones.
      PassScope pass(ctx, PassKind::DepthOnly, label + " depth");
      ctx.color_write_mask(0);
      tests_off(ctx);
      ctx.depth_clear(current, 1.0);
      ctx.depth_function(current, CompareFunc::Less);
      ctx.depth_write(current);
      if (result.static_opaque) ctx.depth_function(opaque_z, CompareFunc::Less);
      else draw_opaque(ctx);  // the DZ buffer: the opaque depth again, into CURRENT
      if (layer > 0) ctx.depth_function(previous, CompareFunc::Greater);
      const int q = ctx.begin_query();
      draw_transparent(ctx);
      ctx.end_query();
      passed = ctx.query_result(q);
    }
    result.fragments.push_back(passed);
    if (passed == 0) {
      result.complete = true;
      break;
    }
    {
      PassScope pass(ctx, PassKind::Transparency, label + " colour");
      ctx.color_write_mask(0xFFFFFFFFu);
      tests_off(ctx);
      ctx.depth_function(current, CompareFunc::Equal);
      ctx.depth_write(Context::kNoBuffer);
      ctx.color_blend_function(BlendFactor::SrcAlphaTimesOneMinusDstAlpha, BlendFactor::One);
      ctx.alpha_blend_function(BlendFactor::OneMinusDstAlpha, BlendFactor::One);
      draw_transparent(ctx);
    }
    ++result.layers;
    std::swap(previous, current);
  }
  {
    PassScope pass(ctx, PassKind::Composite, "opaque under the layers");
    tests_off(ctx);
    int z = opaque_z;
    if (!result.static_opaque) {
      z = current;
      ctx.color_write_mask(0);
      ctx.depth_clear(z, 1.0);
      ctx.depth_function(z, CompareFunc::Less);
      ctx.depth_write(z);
      draw_opaque(ctx);
    }
    ctx.color_write_mask(0xFFFFFFFFu);
    ctx.depth_function(z, CompareFunc::Equal);
    ctx.depth_write(Context::kNoBuffer);
    ctx.blend_function(BlendFactor::OneMinusDstAlpha, BlendFactor::One);
    draw_opaque(ctx);
  }
  // The ordinary state again: Z buffer 0, LESS, written; no blending.
  tests_off(ctx);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_write(0);
  ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
  return result;
}

}  // namespace peel
