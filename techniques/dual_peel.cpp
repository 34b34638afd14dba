#include "techniques/dual_peel.hpp"

#include <algorithm>
#include <string>

#include "pipeline/api.hpp"
#include "techniques/common.hpp"

namespace onyx {
namespace {

constexpr const char* kName = "dual depth peeling";
constexpr int kImage = 0, kMinMax = 1, kFront = 2;  // colour buffers

}  // namespace

Requirements dual_peel_requirements(const TransparencyOptions& opt) {
  const int opaque = opt.opaque_zbuffer >= 0 ? opt.opaque_zbuffer : 0;
  Requirements req;
  const std::vector<int> own = free_zbuffers(opt, 2);
  req.depth_buffers = std::max({3, opaque + 1, own[0] + 1, own[1] + 1});
  req.color_buffers = 3;
  req.accumulation = true;
  req.float_color = true;
  return req;
}

TransparencyResult render_dual_peel(Context& ctx, const TransparentScene& scene, const TransparencyOptions& opt) {
  const int opaque = opt.opaque_zbuffer >= 0 ? opt.opaque_zbuffer : 0;
  const Requirements req = dual_peel_requirements(opt);
  ctx.require(req, kName);
  if (ctx.config().depth_format == DepthFormat::Fixed32)
    throw Error(std::string(kName) +
                " needs a Z format that a float colour channel holds exactly (fixed16, fixed24 or float32: "
                "--hw depth_format=fixed24); the hardware configuration is: " +
                ctx.config().describe());
  if (opt.max_iterations < 1) throw Error(std::string(kName) + ": max_iterations must be >= 1");

  const std::vector<int> own = free_zbuffers(opt, 2);
  const int znear = own[0], zfar = own[1];

  TransparencyResult result;
  result.method = TransparencyMethod::DualPeel;
  if (opt.opaque_zbuffer < 0) draw_opaque_pass(ctx, scene, opaque, "dual peel opaque");
  area_stencil(ctx, opt);
  ctx.color_write_mask(0xFFFFFFFFu);
  ctx.depth_write(Context::kNoBuffer);
  {
    PassScope pass(ctx, PassKind::Clear, "dual peel clear the front accumulator");
    ctx.draw_buffer(kFront);
    ctx.clear_color(glm::vec4(0.0f));
    ctx.clear(kClearColor);
  }

  std::vector<int> front_queries, back_queries;
  const size_t n = scene.surfaces.size();
  for (int it = 0; it < opt.max_iterations; ++it) {
    const std::string tag = "dual peel " + std::to_string(it + 1);
    uint64_t drawn = 0;
    {
      PassScope pass(ctx, PassKind::DepthOnly, tag + " min-max");
      ctx.draw_buffer(kMinMax);
      ctx.clear_color({1.0f, 1.0f, 1.0f, 0.0f});
      ctx.clear(kClearColor);
      depth_tests_off(ctx);
      if (it > 0) ctx.depth_function(znear, CompareFunc::Greater);
      ctx.depth_function(it == 0 ? opaque : zfar, CompareFunc::Less);
      ctx.fragment_depth_color(true);
      ctx.blend_equation(BlendEquation::Min, BlendEquation::Max);
      ctx.blend_function(BlendFactor::One, BlendFactor::One);
      const int q = ctx.begin_query();
      for (const auto& surface : scene.surfaces) surface(ctx);
      ctx.end_query();
      ctx.fragment_depth_color(false);
      ctx.blend_equation(BlendEquation::Add, BlendEquation::Add);
      drawn = ctx.query_result(q);
      if (drawn > 0) {
        ctx.copy_color_to_depth(kMinMax, 0, znear);
        ctx.copy_color_to_depth(kMinMax, 3, zfar);
      }
    }
    ++result.iterations;
    result.drawn.push_back(drawn);
    if (drawn == 0) {
      result.complete = true;
      break;
    }
    {
      PassScope pass(ctx, PassKind::Transparency, tag + " front");
      ctx.draw_buffer(kFront);
      depth_tests_off(ctx);
      ctx.depth_function(znear, CompareFunc::Equal);
      ctx.depth_function(zfar, CompareFunc::LEqual);
      ctx.color_blend_function(BlendFactor::SrcAlphaTimesOneMinusDstAlpha, BlendFactor::One);
      ctx.alpha_blend_function(BlendFactor::OneMinusDstAlpha, BlendFactor::One);
      front_queries.push_back(ctx.begin_query());
      for (size_t i = n; i-- > 0;) scene.surfaces[i](ctx);  // higher index first: it lands on top
      ctx.end_query();
    }
    {
      PassScope pass(ctx, PassKind::Transparency, tag + " back");
      ctx.draw_buffer(kImage);
      depth_tests_off(ctx);
      ctx.depth_function(zfar, CompareFunc::Equal);
      ctx.depth_function(znear, CompareFunc::Greater);
      ctx.color_blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
      ctx.alpha_blend_function(BlendFactor::One, BlendFactor::OneMinusSrcAlpha);
      back_queries.push_back(ctx.begin_query());
      for (size_t i = 0; i < n; ++i) scene.surfaces[i](ctx);  // higher index last: it lands on top
      ctx.end_query();
    }
  }
  {
    PassScope pass(ctx, PassKind::Composite, "dual peel front over back");
    ctx.read_buffer(kFront);
    ctx.accumulate(AccumOp::Load, 1.0f);
    ctx.draw_buffer(kImage);
    ctx.blend_function(BlendFactor::One, BlendFactor::OneMinusSrcAlpha);
    ctx.accumulate(AccumOp::ReturnBlend, 1.0f);
  }
  for (size_t i = 0; i < front_queries.size(); ++i)
    result.layers += (ctx.query_result(front_queries[i]) > 0) + (ctx.query_result(back_queries[i]) > 0);

  ctx.clear_color(glm::vec4(0.0f));
  restore_ordinary_state(ctx);
  return result;
}

}  // namespace onyx
