#include "techniques/front_to_back.hpp"

#include <string>
#include <utility>

#include "framebuffer/error.hpp"

namespace onyx {
namespace {

const char* name_of(FrontToBackVariant v) {
  switch (v) {
    case FrontToBackVariant::Dz: return "front-to-back transparency (DZ, opaque redrawn)";
    case FrontToBackVariant::Tz: return "front-to-back transparency (TZ, STATIC buffer)";
    case FrontToBackVariant::DzCopy: return "front-to-back transparency (DZ + depth copy)";
  }
  return "front-to-back transparency";
}

}  // namespace

FrontToBackResult render_front_to_back(Context& ctx, const TransparentScene& scene,
                                       const FrontToBackOptions& opt) {
  Requirements req;
  req.depth_buffers = opt.variant == FrontToBackVariant::Dz ? 2 : 3;
  req.accumulation = true;
  req.stencil_bits = stencil_bits_for_ids(scene.surfaces.size());
  ctx.require(req, name_of(opt.variant));
  if (opt.max_iterations < 1) throw Error("front-to-back transparency: max_iterations must be >= 1");

  const int kStatic = 2;  // the TZ buffer's STATIC, or the saved opaque depth of DzCopy
  int previous = 0, current = 1;
  FrontToBackResult result;
  {
    PassScope pass(ctx, PassKind::Opaque, "opaque objects");
    ctx.draw_buffer(0);
    ctx.read_buffer(0);
    const int opaque_z = opt.variant == FrontToBackVariant::Dz ? current : kStatic;
    for (int b = 0; b < ctx.config().depth_buffers; ++b) ctx.depth_function(b, CompareFunc::None);
    ctx.depth_clear(opaque_z, 1.0);
    ctx.depth_function(opaque_z, CompareFunc::Less);
    ctx.depth_write(opaque_z);
    ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
    if (scene.draw_opaque) scene.draw_opaque(ctx);
  }
  {
    PassScope pass(ctx, PassKind::Accumulation, "save the opaque image");
    ctx.accumulate(AccumOp::Load, 1.0f);
    ctx.clear_color(glm::vec4(0.0f));
    ctx.clear(kClearColor);
  }
  ctx.depth_clear(previous, 0.0);  // ZMIN: every transparent fragment is farther than it

  for (int it = 0; it < opt.max_iterations; ++it) {
    const std::string tag = "layer " + std::to_string(it + 1);
    uint64_t drawn = 0;
    {
      PassScope pass(ctx, PassKind::DepthOnly, tag + " depth");
      for (int b = 0; b < ctx.config().depth_buffers; ++b) ctx.depth_function(b, CompareFunc::None);
      ctx.color_write_mask(0);
      switch (opt.variant) {
        case FrontToBackVariant::Dz:  // re-establish the opaque depth in CURRENT
          ctx.depth_clear(current, 1.0);
          ctx.depth_function(current, CompareFunc::Less);
          ctx.depth_write(current);
          if (scene.draw_opaque) scene.draw_opaque(ctx);
          break;
        case FrontToBackVariant::Tz:
          ctx.depth_clear(current, 1.0);
          ctx.depth_function(kStatic, CompareFunc::Less);
          break;
        case FrontToBackVariant::DzCopy:
          ctx.copy_depth(kStatic, current);
          break;
      }
      ctx.depth_function(current, CompareFunc::Less);      // closest
      ctx.depth_function(previous, CompareFunc::Greater);  // and farther than the last layer
      ctx.depth_write(current);
      ctx.clear_stencil(0);
      ctx.clear(kClearStencil);
      const int q = ctx.begin_query();
      for (size_t i = 0; i < scene.surfaces.size(); ++i) {
        ctx.stencil(CompareFunc::None, 0, ThesisStencilPass::Replace, static_cast<uint32_t>(i + 1));
        scene.surfaces[i](ctx);
      }
      ctx.end_query();
      drawn = ctx.query_result(q);
      ctx.stencil_enable(false);
    }
    result.drawn.push_back(drawn);
    if (drawn == 0) break;
    ++result.layers;
    {
      PassScope pass(ctx, PassKind::Transparency, tag + " colour");
      ctx.color_write_mask(0xFFFFFFFFu);
      for (int b = 0; b < ctx.config().depth_buffers; ++b) ctx.depth_function(b, CompareFunc::None);
      ctx.depth_write(Context::kNoBuffer);
      ctx.color_blend_function(BlendFactor::SrcAlphaTimesOneMinusDstAlpha, BlendFactor::One);
      ctx.alpha_blend_function(BlendFactor::OneMinusDstAlpha, BlendFactor::One);
      for (size_t i = 0; i < scene.surfaces.size(); ++i) {
        ctx.stencil(CompareFunc::Equal, static_cast<uint32_t>(i + 1), ThesisStencilPass::Keep, 0);
        scene.surfaces[i](ctx);
      }
      ctx.stencil_enable(false);
    }
    std::swap(previous, current);
  }
  {
    PassScope pass(ctx, PassKind::Composite, "opaque under the layers");
    ctx.color_write_mask(0xFFFFFFFFu);
    ctx.draw_buffer(0);
    ctx.blend_function(BlendFactor::OneMinusDstAlpha, BlendFactor::One);
    ctx.accumulate(AccumOp::ReturnBlend, 1.0f);
  }
  ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
  for (int b = 0; b < ctx.config().depth_buffers; ++b) ctx.depth_function(b, CompareFunc::None);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_write(0);
  ctx.read_buffer(0);
  return result;
}

}  // namespace onyx
