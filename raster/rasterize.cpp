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

namespace {

// The rows r >= 0 where a + r b >= 0, as [r0, r1) (clamped to [0, rows)).
inline void rows_nonnegative(int64_t a, int64_t b, int rows, int& r0, int& r1) {
  r0 = 0;
  r1 = rows;
  if (b == 0) {
    if (a < 0) r1 = 0;
  } else if (b > 0) {  // r >= ceil(-a / b)
    const int64_t first = -floor_div(a, b);
    if (first > 0) r0 = first > rows ? rows : static_cast<int>(first);
  } else {  // r <= floor(a / -b)
    const int64_t last = floor_div(a, -b) + 1;
    if (last < rows) r1 = last < 0 ? 0 : static_cast<int>(last);
  }
  if (r1 < r0) r1 = r0;
}

}  // namespace

bool covered_rows(const SetupTriangle& t, int x0, int width, int y0, int rows, int S, int16_t* lo, int16_t* hi, int& r0,
                  int& r1) {
  const int64_t half = (int64_t{1} << S) >> 1;
  const int64_t sx0 = (int64_t{x0} << S) + half, sy0 = (int64_t{y0} << S) + half;
  const int64_t last_i = width - 1;
  int64_t e[3], step[3], rstep[3];
  // Per edge, over a row's pixels E is largest at one end and smallest at the other: the rows
  // where the largest is negative are empty (the alive rows are the intersection of the three
  // half-lines), and in those where the smallest is non-negative the edge constrains nothing.
  int a0 = 0, a1 = rows;
  int free0[3], free1[3];
  for (int k = 0; k < 3; ++k) {
    e[k] = t.ea[k] * sx0 + t.eb[k] * sy0 + t.ec[k];
    step[k] = t.ea[k] << S;
    rstep[k] = t.eb[k] << S;
    const int64_t emax = e[k] + (step[k] > 0 ? last_i * step[k] : 0);
    const int64_t emin = e[k] + (step[k] < 0 ? last_i * step[k] : 0);
    int b0 = 0, b1 = 0;
    rows_nonnegative(emax, rstep[k], rows, b0, b1);
    a0 = std::max(a0, b0);
    a1 = std::min(a1, b1);
    rows_nonnegative(emin, rstep[k], rows, free0[k], free1[k]);
  }
  r0 = a0;
  r1 = a1 > a0 ? a1 : a0;
  if (r0 >= r1) return false;
  int32_t l[HardwareConfig::kMaxTileSize], h[HardwareConfig::kMaxTileSize];
  for (int r = r0; r < r1; ++r) {
    l[r] = 0;
    h[r] = width;
  }
  for (int k = 0; k < 3; ++k) {
    // The rows where edge k constrains: the alive rows outside its free half-line [free0, free1)
    // (which reaches row 0 or the last row, so what is left is one interval).
    int c0 = r0, c1 = r1;
    if (free0[k] < free1[k]) {
      if (free0[k] <= r0) c0 = std::max(c0, free1[k]);
      else c1 = std::min(c1, free0[k]);
    }
    if (c0 >= c1) continue;
    // e + i step >= 0 solved for i, step != 0 here (a constant row is all in or all out): with
    // d = |step|, f = floor(e / d) and the remainder of e, both carried to the next row by the
    // quotient and remainder of rstep / d.
    const int64_t d = step[k] > 0 ? step[k] : -step[k];
    const int64_t ec = e[k] + c0 * rstep[k];
    int64_t f = floor_div(ec, d), rem = ec - f * d;
    const int64_t qs = floor_div(rstep[k], d), rs = rstep[k] - qs * d;
    // Without branches in the rows (the carry follows the slope, which no predictor learns): the
    // bound clamped to [0, width] meets the row's interval, which lies within it.
    auto next_row = [&] {
      rem += rs;
      const int64_t carry = -static_cast<int64_t>(rem >= d);  // all ones or zero
      f += qs - carry;
      rem -= d & carry;
    };
    const int64_t w = width;
    if (step[k] > 0) {  // i >= ceil(-e / d) = -f
      for (int r = c0; r < c1; ++r, next_row())
        l[r] = std::max(l[r], static_cast<int32_t>(std::clamp(-f, int64_t{0}, w)));
    } else {  // i <= floor(e / d) = f
      for (int r = c0; r < c1; ++r, next_row())
        h[r] = std::min(h[r], static_cast<int32_t>(std::clamp(f + 1, int64_t{0}, w)));
    }
  }
  bool any = false;
  for (int r = r0; r < r1; ++r) {
    const bool covered = l[r] < h[r];
    lo[r] = static_cast<int16_t>(covered ? l[r] : 0);
    hi[r] = static_cast<int16_t>(covered ? h[r] : 0);
    any = any || covered;
  }
  return any;
}

RectCoverage rect_coverage(const SetupTriangle& t, int x0, int y0, int x1, int y1, int S) {
  const int64_t half = (int64_t{1} << S) >> 1;
  const int64_t sxa = (int64_t{x0} << S) + half, sxb = (int64_t{x1 - 1} << S) + half;
  const int64_t sya = (int64_t{y0} << S) + half, syb = (int64_t{y1 - 1} << S) + half;
  bool inside = true;
  for (int k = 0; k < 3; ++k) {
    // The corner where E_k is largest, and the one where it is smallest.
    const int64_t hi = t.ea[k] * (t.ea[k] > 0 ? sxb : sxa) + t.eb[k] * (t.eb[k] > 0 ? syb : sya) + t.ec[k];
    if (hi < 0) return RectCoverage::Outside;
    const int64_t lo = t.ea[k] * (t.ea[k] > 0 ? sxa : sxb) + t.eb[k] * (t.eb[k] > 0 ? sya : syb) + t.ec[k];
    inside = inside && lo >= 0;
  }
  return inside ? RectCoverage::Inside : RectCoverage::Partial;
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

// The quantized depths of t at the pixels x .. x + n - 1 of row y.
void span_depths(const SetupTriangle& t, const DepthQuantizer& quantize, int x, int y, int n, uint32_t* out) {
  const double pyc = (static_cast<double>(y) + 0.5) - t.zy;
  const double zrow = t.z0 + t.dzdy * pyc;
  const double px0 = (static_cast<double>(x) + 0.5) - t.zx;
  if (!t.projective_depth && n > kScalarSpan) {
    simd::quantize_depth_span(zrow, t.dzdx, px0, n, quantize, out);
  } else if (!t.projective_depth) {  // the kernel's formula (simd.hpp), fragment by fragment
    for (int i = 0; i < n; ++i) out[i] = quantize(zrow + t.dzdx * (px0 + static_cast<double>(i)));
  } else {  // image_transform: the kept depth, (z q) / q per fragment (setup.hpp)
    const double qrow = t.q0 + t.dqdy * pyc;
    for (int i = 0; i < n; ++i) {
      const double d = px0 + static_cast<double>(i);
      out[i] = quantize((zrow + t.dzdx * d) / (qrow + t.dqdx * d));
    }
  }
}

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
  const DepthQuantizer quantize(fb.config().depth_format);
  const bool want_color = fs.color_write_mask != 0;
  // Nothing after the interpolated colour needs it as floats (no texture, fog or capture): a flat
  // span goes to the blend unit as one colour, a Gouraud one (RGBA8) packed straight from SIMD.
  const bool plain_color = !capture && !sh.texture.enabled && !sh.fog.enabled;
  const bool packed_gouraud = plain_color && fb.config().color_format == ColorFormat::RGBA8;
  const float* p = planes + t.attr;

  // Outside: no pixel here; Inside: every pixel, and the rows need no edge solving.
  const RectCoverage cover = rect_coverage(t, x0, y0, x1, y1, S);
  if (cover == RectCoverage::Outside) return;
  const bool inside = cover == RectCoverage::Inside;

  // A triangle that does not cover the whole rectangle: its rows' covered intervals first, each
  // span's memory fetched ahead (SpanPrefetch), so that the rows of a thin primitive, each on
  // cache lines of its own, wait for memory together rather than one after the other.
  int16_t row_lo[kMaxSpan], row_hi[kMaxSpan];
  int ya = y0, yb = y1;  // the rows that may be covered
  if (!inside) {
    int r0 = 0, r1 = 0;
    if (!covered_rows(t, x0, x1 - x0, y0, y1 - y0, S, row_lo, row_hi, r0, r1)) return;
    ya = y0 + r0;
    yb = y0 + r1;
    const SpanPrefetch prefetch(fs, fb);
    for (int y = ya; y < yb; ++y)
      if (row_lo[y - y0] < row_hi[y - y0]) prefetch(fb.index(x0 + row_lo[y - y0], y), row_hi[y - y0] - row_lo[y - y0]);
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

  for (int y = ya; y < yb; ++y) {
    int lo = 0, hi = x1 - x0;
    if (!inside) {
      lo = row_lo[y - y0];
      hi = row_hi[y - y0];
      if (lo >= hi) continue;
    }
    span.x0 = x0 + lo;
    span.n = hi - lo;
    for (int i = 0; i < span.n; ++i) span.alive[i] = 1;
    c.raster_fragments += static_cast<uint64_t>(span.n);
    span.y = y;
    span_depths(t, quantize, span.x0, y, span.n, span.z);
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

namespace {

// A sliver's one colour when rasterize_triangle would send its spans to color_stage_flat as is
// (the flat branch with plain colour); false otherwise.
bool plain_flat(const SetupTriangle& t, const float* planes, const ShadeState& sh, float* flat) {
  if (sh.texture.enabled || sh.fog.enabled || sh.depth_color || sh.per_pixel_lighting || t.projective_depth)
    return false;
  if (!(t.nvar < 4 || t.flat_color)) return false;
  const float* p = planes + t.attr;
  for (int ch = 0; ch < 4; ++ch) flat[ch] = t.nvar < 4 ? 1.0f : std::clamp(p[3 * (ch + 1)], 0.0f, 1.0f);
  return true;
}

// A sliver's covered run of every row of the tile, in pixels: [x0 + lo[r], x0 + hi[r]) for the
// rows y0 + r of [r0, r1), nothing elsewhere; false if it covers nothing here. As
// rasterize_triangle finds them: its box within the tile, then the rectangle test and the rows.
bool sliver_rows(const SetupTriangle& t, const Rect& tile, int S, int& x0, int& y0, int& r0, int& r1, int16_t* lo,
                 int16_t* hi) {
  x0 = std::max(t.x0, tile.x);
  y0 = std::max(t.y0, tile.y);
  const int x1 = std::min(t.x1, tile.x1()), y1 = std::min(t.y1, tile.y1());
  if (x0 >= x1 || y0 >= y1) return false;
  const RectCoverage cover = rect_coverage(t, x0, y0, x1, y1, S);
  if (cover == RectCoverage::Outside) return false;
  if (cover == RectCoverage::Partial) return covered_rows(t, x0, x1 - x0, y0, y1 - y0, S, lo, hi, r0, r1);
  r0 = 0;
  r1 = y1 - y0;
  for (int r = r0; r < r1; ++r) {
    lo[r] = 0;
    hi[r] = static_cast<int16_t>(x1 - x0);
  }
  return true;
}

}  // namespace

void rasterize_line(const SetupTriangle& a, const float* planes_a, const SetupTriangle& b, const float* planes_b,
                    const FragmentState& fs, const ShadeState& sh, int subpixel_bits, const Rect& tile,
                    FrameBuffers& fb, UnitCounters& c) {
  float flat[4], flat_b[4];
  if (!plain_flat(a, planes_a, sh, flat) || !plain_flat(b, planes_b, sh, flat_b) ||
      !std::equal(flat, flat + 4, flat_b) || a.facing != b.facing) {
    rasterize_triangle(a, planes_a, fs, sh, subpixel_bits, tile, fb, c);
    rasterize_triangle(b, planes_b, fs, sh, subpixel_bits, tile, fb, c);
    return;
  }
  const SetupTriangle* tri[2] = {&a, &b};
  int x0[2], y0[2], r0[2] = {0, 0}, r1[2] = {0, 0};
  int16_t lo[2][kMaxSpan], hi[2][kMaxSpan];
  bool any = false;
  for (int k = 0; k < 2; ++k) {
    if (sliver_rows(*tri[k], tile, subpixel_bits, x0[k], y0[k], r0[k], r1[k], lo[k], hi[k])) {
      any = true;
    } else {
      r0[k] = r1[k] = 0;
      y0[k] = tile.y;
    }
  }
  if (!any) return;
  // Sliver k's run of row y: [s, e) in pixels, empty when s >= e.
  auto run = [&](int k, int y, int& s, int& e) {
    const int r = y - y0[k];
    s = e = 0;
    if (r < r0[k] || r >= r1[k] || lo[k][r] >= hi[k][r]) return;
    s = x0[k] + lo[k][r];
    e = x0[k] + hi[k][r];
  };
  const int ya = std::min(r0[0] < r1[0] ? y0[0] + r0[0] : tile.y1(), r0[1] < r1[1] ? y0[1] + r0[1] : tile.y1());
  const int yb = std::max(r0[0] < r1[0] ? y0[0] + r1[0] : tile.y, r0[1] < r1[1] ? y0[1] + r1[1] : tile.y);
  {
    const SpanPrefetch prefetch(fs, fb);
    for (int y = ya; y < yb; ++y)
      for (int k = 0; k < 2; ++k) {
        int s = 0, e = 0;
        run(k, y, s, e);
        if (s < e) prefetch(fb.index(s, y), e - s);
      }
  }
  const DepthQuantizer quantize(fb.config().depth_format);
  const bool want_color = fs.color_write_mask != 0;
  FragmentSpan span;
  span.facing = a.facing;
  // The fragments of [s, e) of row y, their depths from sliver k's plane at offset `at` of the span.
  auto add = [&](int k, int y, int s, int e, int at) {
    span_depths(*tri[k], quantize, s, y, e - s, span.z + at);
    for (int i = at; i < at + (e - s); ++i) span.alive[i] = 1;
  };
  auto finish_span = [&]() {
    c.raster_fragments += static_cast<uint64_t>(span.n);
    const int passed = depth_stencil_stage(fs, fb, span, c);
    if (passed != 0 && want_color) color_stage_flat(fs, fb, span, flat, c);
  };
  for (int y = ya; y < yb; ++y) {
    int s[2], e[2];
    run(0, y, s[0], e[0]);
    run(1, y, s[1], e[1]);
    const bool has0 = s[0] < e[0], has1 = s[1] < e[1];
    span.y = y;
    if (has0 && has1 && (e[0] == s[1] || e[1] == s[0])) {  // one run: the two meet
      const int first = e[0] == s[1] ? 0 : 1;
      span.x0 = s[first];
      span.n = e[1 - first] - s[first];
      add(first, y, s[first], e[first], 0);
      add(1 - first, y, s[1 - first], e[1 - first], e[first] - s[first]);
      finish_span();
      continue;
    }
    for (int k = 0; k < 2; ++k) {  // apart (or one of them alone): a span each, a's first
      if (s[k] >= e[k]) continue;
      span.x0 = s[k];
      span.n = e[k] - s[k];
      add(k, y, s[k], e[k], 0);
      finish_span();
    }
  }
}

}  // namespace onyx
