#include "techniques/common.hpp"

#include <utility>

namespace onyx {

void depth_tests_off(Context& ctx) {
  for (int b = 0; b < ctx.config().depth_buffers; ++b) ctx.depth_function(b, CompareFunc::None);
}

void draw_opaque_pass(Context& ctx, const TransparentScene& scene, int zbuffer, std::string label) {
  PassScope pass(ctx, PassKind::Opaque, std::move(label));
  ctx.draw_buffer(0);
  ctx.color_write_mask(0xFFFFFFFFu);
  ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
  depth_tests_off(ctx);
  ctx.depth_clear(zbuffer, 1.0);  // ZMAX
  ctx.depth_function(zbuffer, CompareFunc::Less);
  ctx.depth_write(zbuffer);
  if (scene.draw_opaque) scene.draw_opaque(ctx);
}

void area_stencil(Context& ctx, const TransparencyOptions& opt) {
  if (opt.stencil_area == 0) {
    ctx.stencil_enable(false);
    return;
  }
  ctx.stencil_func(CompareFunc::Equal, 0, opt.stencil_area);
  ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Keep);
  ctx.stencil_enable(true);
}

std::vector<int> free_zbuffers(const TransparencyOptions& opt, int n) {
  std::vector<int> out;
  const int opaque = opt.opaque_zbuffer >= 0 ? opt.opaque_zbuffer : 0;
  for (int b = 0; static_cast<int>(out.size()) < n; ++b)
    if (b != opaque && b != opt.reserved_zbuffer) out.push_back(b);
  return out;
}

void restore_ordinary_state(Context& ctx) {
  ctx.color_write_mask(0xFFFFFFFFu);
  ctx.draw_buffer(0);
  ctx.read_buffer(0);
  ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
  depth_tests_off(ctx);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_write(0);
}

}  // namespace onyx
