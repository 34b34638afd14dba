#include "techniques/wboit.hpp"

#include <algorithm>
#include <string>

#include "pipeline/api.hpp"
#include "techniques/common.hpp"

namespace onyx {
namespace {

constexpr const char* kName = "weighted blended OIT";
constexpr int kImage = 0, kAccum = 1, kReveal = 2;  // colour buffers

}  // namespace

Requirements wboit_requirements(const TransparencyOptions& opt) {
  const int opaque = opt.opaque_zbuffer >= 0 ? opt.opaque_zbuffer : 0;
  Requirements req;
  req.depth_buffers = std::max(opaque, opt.reserved_zbuffer) + 1;
  req.color_buffers = 3;
  req.float_color = true;
  return req;
}

TransparencyResult render_wboit(Context& ctx, const TransparentScene& scene, const TransparencyOptions& opt) {
  const int opaque = opt.opaque_zbuffer >= 0 ? opt.opaque_zbuffer : 0;
  const Requirements req = wboit_requirements(opt);
  ctx.require(req, kName);

  TransparencyResult result;
  result.method = TransparencyMethod::Wboit;
  area_stencil(ctx, opt);
  ctx.color_write_mask(0xFFFFFFFFu);
  if (opt.opaque_zbuffer < 0) draw_opaque_pass(ctx, scene, opaque, "wboit opaque");
  depth_tests_off(ctx);
  ctx.depth_function(opaque, CompareFunc::Less);
  ctx.depth_write(Context::kNoBuffer);
  {
    PassScope pass(ctx, PassKind::Transparency, "wboit accumulate");
    ctx.draw_buffer(kAccum);
    ctx.clear_color(glm::vec4(0.0f));
    ctx.clear(kClearColor);
    ctx.color_blend_function(BlendFactor::SrcAlpha, BlendFactor::One);
    ctx.alpha_blend_function(BlendFactor::One, BlendFactor::One);
    const int q = ctx.begin_query();
    for (const auto& surface : scene.surfaces) surface(ctx);
    ctx.end_query();
    result.drawn.push_back(ctx.query_result(q));
  }
  {
    PassScope pass(ctx, PassKind::Transparency, "wboit revealage");
    ctx.draw_buffer(kReveal);
    ctx.clear_color(glm::vec4(1.0f));
    ctx.clear(kClearColor);
    ctx.color_mask(false, false, false, true);
    ctx.blend_function(BlendFactor::Zero, BlendFactor::OneMinusSrcAlpha);
    for (const auto& surface : scene.surfaces) surface(ctx);
    ctx.color_write_mask(0xFFFFFFFFu);
  }
  {
    // The full-screen shader step of the original, on the host: readbacks, the division, and
    // one draw_pixels.
    PassScope pass(ctx, PassKind::Composite, "wboit resolve (host)");
    ColorImage out = ctx.read_color(kImage);
    const ColorImage acc = ctx.read_color(kAccum);
    const ColorImage reveal = ctx.read_color(kReveal);
    for (size_t p = 0; p < out.rgba32f.size(); p += 4) {
      const float r = reveal.rgba32f[p + 3];
      const float sum_a = acc.rgba32f[p + 3];
      float* c = &out.rgba32f[p];
      if (sum_a > 0.0f) {
        const float cover = 1.0f - r;
        for (int ch = 0; ch < 3; ++ch) {
          const float average = std::clamp(acc.rgba32f[p + static_cast<size_t>(ch)] / sum_a, 0.0f, 1.0f);
          c[ch] = c[ch] * r + cover * average;
        }
        c[3] = c[3] * r + cover;
      }
    }
    ctx.draw_buffer(kImage);
    ctx.draw_pixels(out);
  }
  result.iterations = 1;
  result.complete = true;  // every fragment is in the sums: nothing is left for another pass
  result.layers = result.drawn[0] > 0 ? 1 : 0;

  ctx.clear_color(glm::vec4(0.0f));
  restore_ordinary_state(ctx);
  return result;
}

}  // namespace onyx
