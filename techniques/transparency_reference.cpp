// The exact reference of sorted transparency (issue 6): every transparent fragment in front of
// the opaque surface is captured (the fragment_capture extension), sorted per pixel and
// composited on the CPU in double precision, then written to colour buffer 0 with draw_pixels.
//
// Order: back to front by the depth the depth unit saw (the quantized value); at equal depth
// the lower surface index first (under), and within one surface the earlier draw and primitive
// first -- the rule of transparency.hpp, which the DZ methods keep except for the last case:
// two fragments of one surface at one pixel and one depth carry one stencil tag, so a DZ
// method keeps only the first; the reference composites both.
// Arithmetic: each fragment's colour is first quantized to the colour buffer's format (what the
// blend unit receives), then C = a S + (1 - a) C and A = a a + (1 - a) A, blendfunction(SA, MSA)
// on every channel as btf does, exactly in double; the result is quantized once.
#include "techniques/transparency_reference.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "pipeline/api.hpp"
#include "techniques/common.hpp"

namespace onyx {
namespace {

double quantize(double v, bool rgba8) {
  if (!rgba8) return v;
  const double c = std::clamp(v, 0.0, 1.0);
  return std::floor(c * 255.0 + 0.5) / 255.0;
}

uint8_t to_unorm8(double v) {
  const double c = std::clamp(v, 0.0, 1.0);
  return static_cast<uint8_t>(std::floor(c * 255.0 + 0.5));
}

}  // namespace

ReferenceComposite capture_reference(Context& ctx, const TransparentScene& scene, const TransparencyOptions& opt) {
  Requirements req;
  req.depth_buffers = opt.opaque_zbuffer >= 0 ? opt.opaque_zbuffer + 1 : 1;
  ctx.require(req, "transparency reference (fragment capture)");
  const int opaque_z = opt.opaque_zbuffer >= 0 ? opt.opaque_zbuffer : 0;
  depth_tests_off(ctx);
  if (opt.opaque_zbuffer < 0) draw_opaque_pass(ctx, scene, opaque_z, "opaque objects");
  ReferenceComposite rc;
  rc.width = ctx.config().width;
  rc.height = ctx.config().height;
  rc.opaque = ctx.read_color(0);
  {
    PassScope pass(ctx, PassKind::Other, "reference capture");
    area_stencil(ctx, opt);                           // inside a stencil area only its fragments
    ctx.depth_function(opaque_z, CompareFunc::Less);  // in front of the opaque surface
    ctx.depth_write(Context::kNoBuffer);
    ctx.color_write_mask(0);
    for (size_t i = 0; i < scene.surfaces.size(); ++i) {
      ctx.begin_fragment_capture();
      scene.surfaces[i](ctx);
      std::vector<CapturedFragment> f = ctx.end_fragment_capture();
      rc.surface_of.insert(rc.surface_of.end(), f.size(), static_cast<uint32_t>(i));
      rc.fragments.insert(rc.fragments.end(), f.begin(), f.end());
    }
    ctx.color_write_mask(0xFFFFFFFFu);
    ctx.depth_function(opaque_z, CompareFunc::Less);
    ctx.depth_write(opaque_z);
  }
  // Per pixel, in compositing order (counting sort by pixel, then the order of the file comment).
  const size_t npix = static_cast<size_t>(rc.width) * static_cast<size_t>(rc.height);
  rc.start.assign(npix + 1, 0);
  for (const CapturedFragment& f : rc.fragments)
    ++rc.start[static_cast<size_t>(f.y) * static_cast<size_t>(rc.width) + static_cast<size_t>(f.x) + 1];
  for (size_t p = 0; p < npix; ++p) rc.start[p + 1] += rc.start[p];
  rc.order.resize(rc.fragments.size());
  std::vector<uint32_t> fill(rc.start.begin(), rc.start.end() - 1);
  for (uint32_t k = 0; k < rc.fragments.size(); ++k) {
    const CapturedFragment& f = rc.fragments[k];
    rc.order[fill[static_cast<size_t>(f.y) * static_cast<size_t>(rc.width) + static_cast<size_t>(f.x)]++] = k;
  }
  for (size_t p = 0; p < npix; ++p) {
    auto b = rc.order.begin() + rc.start[p], e = rc.order.begin() + rc.start[p + 1];
    std::sort(b, e, [&](uint32_t i, uint32_t j) {
      const CapturedFragment &a = rc.fragments[i], &c = rc.fragments[j];
      if (a.depth != c.depth) return a.depth > c.depth;  // farther first
      if (rc.surface_of[i] != rc.surface_of[j]) return rc.surface_of[i] < rc.surface_of[j];
      if (a.draw != c.draw) return a.draw < c.draw;
      return a.primitive < c.primitive;
    });
    rc.max_depth_complexity = std::max<int>(rc.max_depth_complexity, static_cast<int>(e - b));
  }
  return rc;
}

ColorImage ReferenceComposite::composite(int max_layers) const {
  const bool rgba8 = opaque.format == ColorFormat::RGBA8;
  ColorImage out = opaque;
  const size_t npix = static_cast<size_t>(width) * static_cast<size_t>(height);
  for (size_t p = 0; p < npix; ++p) {
    double c[4];
    for (int ch = 0; ch < 4; ++ch)
      c[ch] = rgba8 ? opaque.rgba8[4 * p + static_cast<size_t>(ch)] / 255.0
                    : opaque.rgba32f[4 * p + static_cast<size_t>(ch)];
    uint32_t first = start[p];
    // Only the nearest max_layers fragments (what a front-to-back peel has after that many).
    if (max_layers >= 0 && start[p + 1] - first > static_cast<uint32_t>(max_layers))
      first = start[p + 1] - static_cast<uint32_t>(max_layers);
    for (uint32_t k = first; k < start[p + 1]; ++k) {
      const CapturedFragment& f = fragments[order[k]];
      const double a = quantize(f.color.a, rgba8);
      for (int ch = 0; ch < 4; ++ch) c[ch] = a * quantize(f.color[ch], rgba8) + (1.0 - a) * c[ch];
    }
    for (int ch = 0; ch < 4; ++ch) {
      if (rgba8) out.rgba8[4 * p + static_cast<size_t>(ch)] = to_unorm8(c[ch]);
      else out.rgba32f[4 * p + static_cast<size_t>(ch)] = static_cast<float>(c[ch]);
    }
  }
  return out;
}

TransparencyResult render_reference(Context& ctx, const TransparentScene& scene, const TransparencyOptions& opt) {
  const ReferenceComposite rc = capture_reference(ctx, scene, opt);
  {
    PassScope pass(ctx, PassKind::Composite, "reference composite (CPU)");
    ctx.draw_buffer(0);
    ctx.draw_pixels(rc.composite());
  }
  restore_ordinary_state(ctx);
  TransparencyResult r;
  r.method = TransparencyMethod::Reference;
  r.iterations = 1;
  r.layers = rc.max_depth_complexity;
  r.complete = true;
  r.drawn.push_back(rc.fragments.size());
  return r;
}

}  // namespace onyx
