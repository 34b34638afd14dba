#include "techniques/clip_surface.hpp"

#include <string>

#include "pipeline/api.hpp"
#include "techniques/common.hpp"

namespace onyx {
namespace {

std::string technique_name(const ClipSurfaceOptions& o) {
  if (o.mode == ClipMode::Clip) return "clipping surface";
  return "transparency surface (" + std::string(to_string(o.transparency.method)) + ")";
}

}  // namespace

int clip_surface_depth_buffers(const ClipSurfaceOptions& o) {
  if (o.mode == ClipMode::Clip) return 2;
  switch (o.transparency.method) {
    case TransparencyMethod::FtbTz:
    case TransparencyMethod::FtbCopy:
    case TransparencyMethod::FtbDz: return 3;
    default: return 2;
  }
}

ClipSurfaceResult render_clip_surface(Context& ctx, const ClipSurfaceScene& s, const ClipSurfaceOptions& o) {
  const std::string name = technique_name(o);
  Requirements req;
  req.depth_buffers = clip_surface_depth_buffers(o);
  ctx.require(req, name);
  if (!s.draw_clip_surface) throw Error(name + ": the scene has no clip surface (draw_clip_surface is empty)");
  if (!s.draw_scene) throw Error(name + ": the scene has nothing to draw (draw_scene is empty)");

  ClipSurfaceResult result;
  {
    PassScope pass(ctx, PassKind::DepthOnly, "clip surface: farthest Z into CLIPBUF");
    depth_tests_off(ctx);                                       // zfunction(DRAWBUF, NONE)
    ctx.depth_clear(kClipClipBuffer, 0.0);                      // zclear(CLIPBUF, ZMIN)
    ctx.depth_function(kClipClipBuffer, CompareFunc::Greater);  // reverse Z sort
    ctx.depth_write(kClipClipBuffer);
    ctx.color_write_mask(0);  // wmpack(0x0)
    ctx.cull_face(CullMode::None);
    const int q = ctx.begin_query();
    s.draw_clip_surface(ctx);
    ctx.end_query();
    result.clip_fragments = ctx.query_result(q);
  }
  {
    PassScope pass(ctx, PassKind::Scene, "scene beyond the clip surface");
    ctx.depth_clear(kClipDrawBuffer, 1.0);                      // zclear(DRAWBUF, ZMAX)
    ctx.depth_function(kClipClipBuffer, CompareFunc::Greater);  // farther than CLIPBUF
    ctx.depth_function(kClipDrawBuffer, CompareFunc::Less);
    ctx.depth_write(kClipDrawBuffer);
    ctx.color_write_mask(0xFFFFFFFFu);
    ctx.draw_buffer(0);
    ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
    s.draw_scene(ctx, kClipDrawBuffer);
  }
  if (o.wireframe && s.draw_clip_wireframe) {
    PassScope pass(ctx, PassKind::Overlay, "clip surface wireframe");
    depth_tests_off(ctx);
    ctx.depth_function(kClipDrawBuffer, CompareFunc::LEqual);
    ctx.depth_write(Context::kNoBuffer);
    ctx.color_write_mask(0xFFFFFFFFu);
    ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
    s.draw_clip_wireframe(ctx);
  }
  if (o.mode == ClipMode::Transparent) {
    depth_tests_off(ctx);
    ctx.depth_write(Context::kNoBuffer);
    TransparencyOptions t = o.transparency;
    t.opaque_zbuffer = kClipDrawBuffer;
    TransparentScene ts{{}, s.transparent_segments};
    if (t.method == TransparencyMethod::FtbDz) {
      // ftb-dz redraws the opaque depth every iteration: here the clip rendering's, drawn again
      // beyond CLIPBUF (kept out of the method's hands) into the Z buffer the method writes.
      t.reserved_zbuffer = kClipClipBuffer;
      ts.draw_opaque = [&s](Context& c) {
        const int zbuffer = c.depth_write_buffer();
        c.depth_function(kClipClipBuffer, CompareFunc::Greater);
        s.draw_scene(c, zbuffer);
        c.depth_function(kClipClipBuffer, CompareFunc::None);
        c.depth_function(zbuffer, CompareFunc::Less);
        c.depth_write(zbuffer);
      };
    }
    result.transparency = o.transparency_step ? o.transparency_step(ctx, ts, t) : render_transparency(ctx, ts, t);
  }
  restore_ordinary_state(ctx);
  return result;
}

}  // namespace onyx
