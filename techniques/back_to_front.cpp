#include "techniques/back_to_front.hpp"

#include <string>
#include <utility>

#include "framebuffer/error.hpp"

namespace onyx {
int stencil_bits_for_ids(size_t n) {
  int b = 0;
  while ((size_t{1} << b) <= n) ++b;
  return b;
}

BackToFrontResult render_back_to_front(Context& ctx, const TransparentScene& scene,
                                       const BackToFrontOptions& opt) {
  Requirements req;
  req.depth_buffers = 2;
  if (opt.two_pass) {
    req.stencil_bits = stencil_bits_for_ids(scene.surfaces.size());
  } else {
    req.color_buffers = 2;
    req.accumulation = true;
  }
  ctx.require(req, opt.two_pass ? "back-to-front transparency (two-pass)"
                                : "back-to-front transparency (one-pass)");
  if (opt.max_iterations < 1) throw Error("back-to-front transparency: max_iterations must be >= 1");

  int previous = 0, current = 1;
  BackToFrontResult result;
  {
    PassScope pass(ctx, PassKind::Opaque, "opaque objects");
    ctx.draw_buffer(0);
    ctx.depth_clear(previous, 0.0);  // ZMIN
    ctx.depth_clear(current, 1.0);   // ZMAX
    ctx.depth_write(current);
    ctx.depth_function(current, CompareFunc::Less);
    ctx.depth_function(previous, CompareFunc::None);  // normal Z-buffer operation
    ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
    if (scene.draw_opaque) scene.draw_opaque(ctx);
  }

  for (int it = 0; it < opt.max_iterations; ++it) {
    std::swap(previous, current);
    const std::string tag = "layer " + std::to_string(it + 1);
    uint64_t drawn = 0;
    {
      PassScope pass(ctx, opt.two_pass ? PassKind::DepthOnly : PassKind::Transparency, tag + " depth");
      ctx.depth_clear(current, 0.0);
      ctx.depth_function(current, CompareFunc::Greater);  // furthest
      ctx.depth_function(previous, CompareFunc::Less);    // and closer than last
      ctx.depth_write(current);
      if (opt.two_pass) {
        ctx.clear_stencil(0);
        ctx.clear(kClearStencil);
        ctx.color_write_mask(0);
      } else {
        ctx.draw_buffer(1);
        ctx.clear_color(glm::vec4(0.0f));
        ctx.clear(kClearColor);
        ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
      }
      const int q = ctx.begin_query();
      for (size_t i = 0; i < scene.surfaces.size(); ++i) {
        if (opt.two_pass) ctx.stencil(CompareFunc::None, 0, ThesisStencilPass::Replace, static_cast<uint32_t>(i + 1));
        scene.surfaces[i](ctx);
      }
      ctx.end_query();
      drawn = ctx.query_result(q);
    }
    if (drawn == 0) {
      result.drawn.push_back(0);
      break;
    }
    result.drawn.push_back(drawn);
    ++result.layers;
    if (opt.two_pass) {
      PassScope pass(ctx, PassKind::Transparency, tag + " colour");
      ctx.color_write_mask(0xFFFFFFFFu);
      ctx.depth_function(current, CompareFunc::None);  // turn off Z-buffering
      ctx.depth_function(previous, CompareFunc::None);
      ctx.depth_write(Context::kNoBuffer);
      ctx.blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
      for (size_t i = 0; i < scene.surfaces.size(); ++i) {
        ctx.stencil(CompareFunc::Equal, static_cast<uint32_t>(i + 1), ThesisStencilPass::Keep, 0);
        scene.surfaces[i](ctx);
      }
      ctx.stencil_enable(false);
    } else {
      PassScope pass(ctx, PassKind::Composite, tag + " blend");
      ctx.read_buffer(1);
      ctx.accumulate(AccumOp::Load, 1.0f);
      ctx.draw_buffer(0);
      ctx.blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
      ctx.accumulate(AccumOp::ReturnBlend, 1.0f);
    }
  }
  // Leave the usual state behind.
  ctx.stencil_enable(false);
  ctx.color_write_mask(0xFFFFFFFFu);
  ctx.draw_buffer(0);
  ctx.read_buffer(0);
  ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_function(1, CompareFunc::None);
  ctx.depth_write(0);
  return result;
}

}  // namespace onyx
