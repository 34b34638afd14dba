#include "raster/rasterize.hpp"

#include <algorithm>

#include "framebuffer/fragment_ops.hpp"
#include "framebuffer/simd.hpp"
#include "framebuffer/units.hpp"
#include "raster/shade_span.hpp"

namespace onyx {

namespace {

// Plane k of a triangle (k = -1: 1/w; k >= 0: varying k over w) at (dx, dy) from its reference.
inline float plane_at(const float* p, int k, float dx, float dy) {
  const float* q = p + 3 * (k + 1);
  return q[0] + q[1] * dx + q[2] * dy;
}

inline int64_t floor_div(int64_t a, int64_t b) {  // b > 0
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

}  // namespace

// The pixels i in [lo, hi) of a row whose centres satisfy E_k >= 0 for all three edges, solved
// exactly in integers: E_k(i) = e_k + i * step_k with step_k = ea_k << S. This is the same set a
// per-pixel test of the three signs gives (tests/raster_test.cpp checks coverage rules).
bool covered_interval(const SetupTriangle& t, int64_t sx0, int64_t sy, int S, int& lo, int& hi) {
  for (int k = 0; k < 3; ++k) {
    const int64_t e = t.ea[k] * sx0 + t.eb[k] * sy + t.ec[k];
    const int64_t step = t.ea[k] << S;
    // E is affine in i: when it holds at both ends of [lo, hi) it holds on all of it, and the
    // edge constrains nothing (no division: most rows of a large triangle).
    if (lo < hi) {
      const int64_t e_lo = e + step * lo, e_hi = e + step * (hi - 1);
      if (e_lo >= 0 && e_hi >= 0) continue;
      if (e_lo < 0 && e_hi < 0) return false;  // fails at both ends: everywhere between
    }
    if (step == 0) {
      if (e < 0) return false;
    } else if (step > 0) {
      // e + i step >= 0  <=>  i >= ceil(-e / step)
      const int64_t first = -floor_div(e, step);
      if (first > lo) lo = first > hi ? hi : static_cast<int>(first);
    } else {
      // e + i step >= 0  <=>  i <= floor(e / -step)
      const int64_t last = floor_div(e, -step) + 1;
      if (last < hi) hi = last < lo ? lo : static_cast<int>(last);
    }
  }
  return lo < hi;
}

bool covers_pixel(const SetupTriangle& t, int x, int y, int S) {
  const int64_t half = (int64_t{1} << S) >> 1;
  const int64_t sx = (int64_t{x} << S) + half, sy = (int64_t{y} << S) + half;
  for (int k = 0; k < 3; ++k)
    if (t.ea[k] * sx + t.eb[k] * sy + t.ec[k] < 0) return false;
  return true;
}

float interpolate_varying(const SetupTriangle& t, const float* planes, int k, int x, int y) {
  const float* p = planes + t.attr;
  const float dx = (static_cast<float>(x) + 0.5f) - t.ax;
  const float dy = (static_cast<float>(y) + 0.5f) - t.ay;
  const float invw = plane_at(p, -1, dx, dy);
  if (k < 0) return invw;
  if (t.flat_color && k < 4) return p[3 * (k + 1)];
  return plane_at(p, k, dx, dy) * (1.0f / invw);
}

namespace {

// The capture extension: one record per fragment that passed, with the colour the blend unit
// is about to receive.
void record_fragments(const FragmentCaptureSink& sink, const FragmentSpan& span, const float* rgba, DepthFormat format,
                      UnitCounters& c) {
  for (int i = 0; i < span.n; ++i) {
    if (!span.alive[i]) continue;
    CapturedFragment f;
    f.x = span.x0 + i;
    f.y = span.y;
    f.depth_raw = span.z[i];
    f.depth = depth_to_unit(span.z[i], format);
    f.color = glm::vec4(rgba[4 * i], rgba[4 * i + 1], rgba[4 * i + 2], rgba[4 * i + 3]);
    f.draw = sink.draw;
    f.primitive = sink.primitive;
    f.front_facing = span.facing == Face::Front;
    sink.out->push_back(f);
    ++c.capture_fragments;
  }
}

}  // namespace

void rasterize_triangle(const SetupTriangle& t, const float* planes, const FragmentState& fs, const ShadeState& sh,
                        int subpixel_bits, const Rect& tile, FrameBuffers& fb, UnitCounters& c,
                        const FragmentCaptureSink* capture) {
  const int x0 = std::max(t.x0, tile.x), x1 = std::min(t.x1, tile.x1());
  const int y0 = std::max(t.y0, tile.y), y1 = std::min(t.y1, tile.y1());
  if (x0 >= x1 || y0 >= y1) return;
  const int S = subpixel_bits;
  const int64_t half = (int64_t{1} << S) >> 1;
  const int64_t sx0 = (int64_t{x0} << S) + half;
  const DepthQuantizer quantize(fb.config().depth_format);
  const bool want_color = fs.color_write_mask != 0;
  // Nothing after the interpolated colour needs it as floats (no texture, fog or capture): a flat
  // span goes to the blend unit as one colour, a Gouraud one (RGBA8) packed straight from SIMD.
  const bool plain_color = !capture && !sh.texture.enabled && !sh.fog.enabled;
  const bool packed_gouraud = plain_color && fb.config().color_format == ColorFormat::RGBA8;
  const float* p = planes + t.attr;

  // The edge functions are affine: over the rectangle of sample points their extremes are at its
  // corners. An edge negative at all four rejects the triangle here; every edge non-negative at
  // all four covers every pixel, and the rows need no edge solving.
  bool inside = true;
  {
    const int64_t sxa = sx0, sxb = (int64_t{x1 - 1} << S) + half;
    const int64_t sya = (int64_t{y0} << S) + half, syb = (int64_t{y1 - 1} << S) + half;
    for (int k = 0; k < 3; ++k) {
      const int64_t e00 = t.ea[k] * sxa + t.eb[k] * sya + t.ec[k], e10 = t.ea[k] * sxb + t.eb[k] * sya + t.ec[k];
      const int64_t e01 = t.ea[k] * sxa + t.eb[k] * syb + t.ec[k], e11 = t.ea[k] * sxb + t.eb[k] * syb + t.ec[k];
      if (e00 < 0 && e10 < 0 && e01 < 0 && e11 < 0) return;
      inside = inside && e00 >= 0 && e10 >= 0 && e01 >= 0 && e11 >= 0;
    }
  }

  // Texture or fog: the shading kernel (shade_span.hpp) takes the colour from its source and
  // applies both, then the clamp, to every slot of the span at once.
  const bool shading = !sh.depth_color && (sh.texture.enabled || sh.fog.enabled);
  ShadeSpanState shade;
  shade.planes = p;
  shade.ax = t.ax;
  if (sh.texture.enabled && sh.texture_image && t.nvar >= kVarTexCoord + 4) {
    shade.texture = sh.texture_image.get();
    shade.tex = sh.texture;
  }
  if (sh.fog.enabled && t.nvar >= kVarFog + 1) shade.fog = &sh.fog;
  if (sh.per_pixel_lighting) {
    shade.source = ColorSource::Given;
  } else if (t.nvar < 4 || t.flat_color) {
    shade.source = ColorSource::Flat;
    for (int ch = 0; ch < 4; ++ch) shade.flat[ch] = t.nvar < 4 ? 1.0f : std::clamp(p[3 * (ch + 1)], 0.0f, 1.0f);
  } else {
    shade.source = ColorSource::Gouraud;
  }
  const uint64_t texel_reads = sh.texture.filter == TexFilter::Bilinear ? 4 : 1;
  const bool shade_packed =
      shading && !capture && shade.source != ColorSource::Given && fb.config().color_format == ColorFormat::RGBA8;

  FragmentSpan span;
  span.facing = t.facing;
  alignas(64) float rgba[4 * (kMaxSpan + kShadeSpanPad)];
  // The kernel reads every slot of a given colour: the lighting loop fills the alive ones only.
  if (shading && shade.source == ColorSource::Given) std::fill(std::begin(rgba), std::end(rgba), 0.0f);

  for (int y = y0; y < y1; ++y) {
    const int64_t sy = (int64_t{y} << S) + half;
    int lo = 0, hi = x1 - x0;
    if (!inside && !covered_interval(t, sx0, sy, S, lo, hi)) continue;
    span.x0 = x0 + lo;
    span.n = hi - lo;
    for (int i = 0; i < span.n; ++i) span.alive[i] = 1;
    c.raster_fragments += static_cast<uint64_t>(span.n);
    span.y = y;
    const double pyc = (static_cast<double>(y) + 0.5) - t.zy;
    const double zrow = t.z0 + t.dzdy * pyc;
    const double px0 = (static_cast<double>(span.x0) + 0.5) - t.zx;
    if (!t.projective_depth) {
      simd::quantize_depth_span(zrow, t.dzdx, px0, span.n, quantize, span.z);
    } else {  // image_transform: the kept depth, (z q) / q per fragment (setup.hpp)
      const double qrow = t.q0 + t.dqdy * pyc;
      for (int i = 0; i < span.n; ++i) {
        const double d = px0 + static_cast<double>(i);
        span.z[i] = quantize((zrow + t.dzdx * d) / (qrow + t.dqdx * d));
      }
    }
    const int passed = depth_stencil_stage(fs, fb, span, c);
    if (passed == 0 || !(want_color || capture)) continue;

    const float dy = (static_cast<float>(y) + 0.5f) - t.ay;
    if (sh.depth_color) {
      const DepthFormat format = fb.config().depth_format;
      for (int i = 0; i < span.n; ++i) {
        if (!span.alive[i]) continue;
        const float z = depth_to_color(span.z[i], format);
        for (int ch = 0; ch < 4; ++ch) rgba[4 * i + ch] = z;
      }
    } else if (sh.per_pixel_lighting) {
      const LightingState& ls = sh.lighting->state;
      const bool back = t.facing == Face::Back && ls.two_sided;
      const PreparedLighting& prepared = back ? sh.lighting->back : sh.lighting->front;
      for (int i = 0; i < span.n; ++i) {
        if (!span.alive[i]) continue;
        const float dx = (static_cast<float>(span.x0 + i) + 0.5f) - t.ax;
        const float w = 1.0f / plane_at(p, -1, dx, dy);
        auto at = [&](int k) { return plane_at(p, k, dx, dy) * w; };
        const glm::vec3 eye(at(kVarEyePos), at(kVarEyePos + 1), at(kVarEyePos + 2));
        const glm::vec3 normal(at(kVarEyeNormal), at(kVarEyeNormal + 1), at(kVarEyeNormal + 2));
        const Material& base = back ? ls.back : ls.front;
        glm::vec4 lit;
        if (sh.color_material) {
          Material m = base;
          for (int k = 0; k < 4; ++k)  // flat colour planes hold the colour itself (setup.hpp)
            m.ambient[k] = m.diffuse[k] = t.flat_color ? p[3 * (kVarColor + k + 1)] : at(kVarColor + k);
          lit = light_vertex(ls, prepared, m, eye, normal, back);
        } else {
          lit = light_vertex(ls, prepared, base, eye, normal, back);
        }
        for (int ch = 0; ch < 4; ++ch) rgba[4 * i + ch] = lit[ch];
      }
    } else if (shading) {
      // the colour comes from shade.source in the kernel below
    } else if (t.nvar < 4 || t.flat_color) {
      if (plain_color) {
        color_stage_flat(fs, fb, span, shade.flat.data(), c);
        continue;
      }
      for (int i = 0; i < span.n; ++i)
        for (int ch = 0; ch < 4; ++ch) rgba[4 * i + ch] = shade.flat[ch];
    } else if (packed_gouraud) {
      alignas(64) uint32_t src8[kMaxSpan];
      simd::gouraud_span8(p, t.ax, dy, span.x0, span.n, src8);
      color_stage_packed(fs, fb, span, src8, c);
      continue;
    } else {
      for (int i = 0; i < span.n; ++i) {
        if (!span.alive[i]) continue;
        float* out = rgba + 4 * i;
        const float dx = (static_cast<float>(span.x0 + i) + 0.5f) - t.ax;
        const float w = 1.0f / plane_at(p, -1, dx, dy);
        for (int ch = 0; ch < 4; ++ch) out[ch] = std::clamp(plane_at(p, kVarColor + ch, dx, dy) * w, 0.0f, 1.0f);
      }
    }
    if (shading) {
      const auto n = static_cast<uint64_t>(passed);
      if (shade.texture) {
        c.texture_samples += n;
        c.texture_texel_reads += n * texel_reads;
      }
      if (shade.fog) c.fog_fragments += n;
      if (shade_packed) {  // nothing needs the floats: RGBA8 straight from the kernel
        alignas(64) uint32_t src8[kMaxSpan + kShadeSpanPad];
        shade_span8(shade, dy, span.x0, span.n, src8);
        color_stage_packed(fs, fb, span, src8, c);
        continue;
      }
      shade_span(shade, dy, span.x0, span.n, rgba);
    }
    if (capture) record_fragments(*capture, span, rgba, fb.config().depth_format, c);
    color_stage(fs, fb, span, rgba, c);
  }
}

}  // namespace onyx
