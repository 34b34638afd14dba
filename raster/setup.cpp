#include "raster/setup.hpp"

#include <algorithm>
#include <cmath>

namespace onyx {
namespace {

struct WinVertex {
  int64_t x, y;   // fixed point, subpixel_bits fraction bits
  double px, py;  // the same in pixels (exact)
  double z;       // window depth
  float invw;
  double q;  // image_transform: 1/w_h (scaled per primitive; setup.hpp)
  const float* var;
};

bool finite_vertex(const ClipVertex& v) {
  for (float p : v.pos)
    if (!std::isfinite(p)) return false;
  return true;
}

// (x, y, z, w) lexicographic order of clip positions: the canonical first vertex.
bool position_less(const ClipVertex& a, const ClipVertex& b) {
  for (int k = 0; k < 4; ++k) {
    if (a.pos[k] < b.pos[k]) return true;
    if (a.pos[k] > b.pos[k]) return false;
  }
  return false;
}

WinVertex to_window(const ClipVertex& v, const RasterSetup& rs) {
  const double w = v.pos[3];
  const double nx = v.pos[0] / w, ny = v.pos[1] / w, nz = v.pos[2] / w;
  const double scale = static_cast<double>(int64_t{1} << rs.subpixel_bits);
  // Clipping keeps vertices on the guard band; the clamp (a pixel beyond it) only guards the
  // integer conversion against rounding, so products of snapped coordinates stay in 64 bits.
  const double lim = kGuardBandPixels + 1.0;
  const double xw =
      std::clamp(rs.viewport.x + (nx + 1.0) * 0.5 * rs.viewport.width, rs.viewport.x - lim, rs.viewport.x1() + lim);
  const double yw =
      std::clamp(rs.viewport.y + (ny + 1.0) * 0.5 * rs.viewport.height, rs.viewport.y - lim, rs.viewport.y1() + lim);
  WinVertex r;
  r.x = static_cast<int64_t>(std::floor(xw * scale + 0.5));
  r.y = static_cast<int64_t>(std::floor(yw * scale + 0.5));
  r.px = static_cast<double>(r.x) / scale;
  r.py = static_cast<double>(r.y) / scale;
  r.z = rs.depth_near + (rs.depth_far - rs.depth_near) * (nz * 0.5 + 0.5);
  r.invw = static_cast<float>(1.0 / w);
  r.q = 1.0;
  r.var = v.var;
  return r;
}

// ---- image_transform (raster/image_transform.hpp) ----

TransformBand transform_band(const Rect& vp) {
  const double g = kGuardBandPixels;
  return TransformBand{vp.x - g, vp.x1() + g, vp.y - g, vp.y1() + g};
}

// A transformed vertex snapped as to_window snaps an untransformed one; false if its position is
// not finite (rounding in a degenerate map). The second clipper keeps it on the guard band, the
// clamp (a pixel beyond) only guards the integer conversion.
bool to_window(const TransformedVertex& v, const RasterSetup& rs, WinVertex& r) {
  const double x = v.p / v.r, y = v.q / v.r;
  if (!(v.r > 0.0) || !std::isfinite(x) || !std::isfinite(y)) return false;
  const double scale = static_cast<double>(int64_t{1} << rs.subpixel_bits);
  const double lim = kGuardBandPixels + 1.0;
  const double xw = std::clamp(x, rs.viewport.x - lim, rs.viewport.x1() + lim);
  const double yw = std::clamp(y, rs.viewport.y - lim, rs.viewport.y1() + lim);
  r.x = static_cast<int64_t>(std::floor(xw * scale + 0.5));
  r.y = static_cast<int64_t>(std::floor(yw * scale + 0.5));
  r.px = static_cast<double>(r.x) / scale;
  r.py = static_cast<double>(r.y) / scale;
  const double nz = v.z / v.w;  // the window depth the vertex has without the transform
  r.z = rs.depth_near + (rs.depth_far - rs.depth_near) * (nz * 0.5 + 0.5);
  r.var = v.var;
  return true;
}

// The perspective weights of a transformed primitive: 1/(w_c w_h) for the attributes and 1/w_h
// for depth. Only their ratios matter, so each is scaled by one power of two per primitive (its
// largest value into [1/2, 1)): exact, and within float range for any H. False if they are not
// finite (w_h at the double limit).
bool set_weights(const TransformedVertex* tv, WinVertex* w, int n) {
  double a[kMaxTransformedPolygon], q[kMaxTransformedPolygon];
  double amax = 0.0, qmax = 0.0;
  for (int i = 0; i < n; ++i) {
    a[i] = 1.0 / (tv[i].w * tv[i].r);
    q[i] = 1.0 / tv[i].r;
    amax = std::max(amax, a[i]);
    qmax = std::max(qmax, q[i]);
  }
  if (!std::isfinite(amax) || !std::isfinite(qmax) || !(amax > 0.0) || !(qmax > 0.0)) return false;
  int ea = 0, eq = 0;
  (void)std::frexp(amax, &ea);
  (void)std::frexp(qmax, &eq);
  for (int i = 0; i < n; ++i) {
    w[i].invw = static_cast<float>(std::ldexp(a[i], -ea));
    w[i].q = std::ldexp(q[i], -eq);
  }
  return true;
}

// image_transform for a polygon out of the clip-space clipper: H, the horizon and the guard band
// of the mapped window, then the window vertices and their weights, into tv and w. Returns the
// vertex count left (< 3: nothing to draw). `clipped`: the clip-space clipper has counted it.
int map_polygon(const ClipVertex* poly, int n, bool clipped, const RasterSetup& rs, TransformedVertex* tv, WinVertex* w,
                UnitCounters& c) {
  ++c.setup_image_transformed;
  const TransformBand band = transform_band(rs.viewport);
  const int nvar = rs.clip.nvar;
  uint32_t any = 0, all = ~0u;
  for (int i = 0; i < n; ++i) {
    tv[i] = transform_vertex(poly[i], rs.viewport, rs.image, nvar);
    const uint32_t code = transform_outcode(tv[i], rs.image, band);
    any |= code;
    all &= code;
  }
  if (all) {
    ++c.clip_primitives_rejected;
    return 0;
  }
  if (any) {
    if (!clipped) ++c.clip_primitives_clipped;
    n = clip_transformed_polygon(tv, n, any, rs.image, band, nvar);
    if (n < 3) return 0;
  }
  for (int i = 0; i < n; ++i)
    if (!to_window(tv[i], rs, w[i])) {
      ++c.setup_triangles_degenerate;
      return 0;
    }
  if (!set_weights(tv, w, n)) {
    ++c.setup_triangles_degenerate;
    return 0;
  }
  return n;
}

inline int64_t area2(const WinVertex& a, const WinVertex& b, const WinVertex& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

inline int64_t floor_div(int64_t a, int64_t b) {  // b > 0
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

// Plane of f over the triangle: df/dx, df/dy from three samples (pixel units).
inline void plane(const WinVertex* v, double f0, double f1, double f2, double det, double& dx, double& dy) {
  const double x1 = v[1].px - v[0].px, y1 = v[1].py - v[0].py;
  const double x2 = v[2].px - v[0].px, y2 = v[2].py - v[0].py;
  dx = ((f1 - f0) * y2 - (f2 - f0) * y1) / det;
  dy = (x1 * (f2 - f0) - x2 * (f1 - f0)) / det;
}

// One triangle in window space whose signed area has sign `sign`.
void emit(const WinVertex* v, int64_t a2, Face facing, int nvar, const RasterSetup& rs, TriangleStore& out,
          UnitCounters& c) {
  const int S = rs.subpixel_bits;
  const int64_t one = int64_t{1} << S;
  const int64_t half = one >> 1;
  const int sign = a2 > 0 ? 1 : -1;

  SetupTriangle t;
  for (int i = 0; i < 3; ++i) {
    const WinVertex& a = v[(i + 1) % 3];
    const WinVertex& b = v[(i + 2) % 3];
    int64_t A = -(b.y - a.y), B = b.x - a.x;
    int64_t C = -(A * a.x + B * a.y);
    const int64_t ddx = sign * (b.x - a.x), ddy = sign * (b.y - a.y);
    A *= sign;
    B *= sign;
    C *= sign;
    const bool top_left = ddy < 0 || (ddy == 0 && ddx < 0);
    if (!top_left) C -= 1;
    t.ea[i] = A;
    t.eb[i] = B;
    t.ec[i] = C;
  }
  const int64_t minx = std::min({v[0].x, v[1].x, v[2].x}), maxx = std::max({v[0].x, v[1].x, v[2].x});
  const int64_t miny = std::min({v[0].y, v[1].y, v[2].y}), maxy = std::max({v[0].y, v[1].y, v[2].y});
  // Pixel x is sampled at x*one + half: first pixel with sample >= min, last with sample <= max.
  int64_t px0 = floor_div(minx - half + one - 1, one), px1 = floor_div(maxx - half, one) + 1;
  int64_t py0 = floor_div(miny - half + one - 1, one), py1 = floor_div(maxy - half, one) + 1;
  px0 = std::max<int64_t>(px0, rs.bounds.x);
  py0 = std::max<int64_t>(py0, rs.bounds.y);
  px1 = std::min<int64_t>(px1, rs.bounds.x1());
  py1 = std::min<int64_t>(py1, rs.bounds.y1());
  if (px0 >= px1 || py0 >= py1) return;  // covers no pixel centre inside the bounds
  t.x0 = static_cast<int32_t>(px0);
  t.x1 = static_cast<int32_t>(px1);
  t.y0 = static_cast<int32_t>(py0);
  t.y1 = static_cast<int32_t>(py1);

  const double det = (v[1].px - v[0].px) * (v[2].py - v[0].py) - (v[2].px - v[0].px) * (v[1].py - v[0].py);
  t.zx = v[0].px;
  t.zy = v[0].py;
  t.projective_depth = rs.image.enabled;
  t.line_first = false;
  if (t.projective_depth) {
    // z q and q are affine in the transformed screen; their ratio is the kept depth.
    const double f0 = v[0].z * v[0].q, f1 = v[1].z * v[1].q, f2 = v[2].z * v[2].q;
    t.z0 = f0;
    plane(v, f0, f1, f2, det, t.dzdx, t.dzdy);
    t.q0 = v[0].q;
    plane(v, v[0].q, v[1].q, v[2].q, det, t.dqdx, t.dqdy);
  } else {
    t.z0 = v[0].z;
    plane(v, v[0].z, v[1].z, v[2].z, det, t.dzdx, t.dzdy);
    t.q0 = 1.0;
    t.dqdx = t.dqdy = 0.0;
  }

  t.ax = static_cast<float>(v[0].px);
  t.ay = static_cast<float>(v[0].py);
  t.attr = static_cast<uint32_t>(out.planes.size());
  t.nvar = static_cast<uint16_t>(nvar);
  t.facing = facing;
  t.flat_color = nvar >= 4;
  for (int k = 0; k < 4 && t.flat_color; ++k) t.flat_color = v[0].var[k] == v[1].var[k] && v[0].var[k] == v[2].var[k];
  for (int k = -1; k < nvar; ++k) {
    if (t.flat_color && k >= 0 && k < 4) {
      out.planes.push_back(v[0].var[k]);
      out.planes.push_back(0.0f);
      out.planes.push_back(0.0f);
      continue;
    }
    double f[3];
    for (int i = 0; i < 3; ++i) f[i] = k < 0 ? v[i].invw : static_cast<double>(v[i].var[k]) * v[i].invw;
    double dx, dy;
    plane(v, f[0], f[1], f[2], det, dx, dy);
    out.planes.push_back(static_cast<float>(f[0]));
    out.planes.push_back(static_cast<float>(dx));
    out.planes.push_back(static_cast<float>(dy));
  }
  out.tris.push_back(t);
  ++c.setup_triangles_setup;
}

}  // namespace

ClipSetup guard_band_for(const Rect& viewport) {
  ClipSetup s;
  s.guard_x = 1.0f + 2.0f * kGuardBandPixels / static_cast<float>(std::max(viewport.width, 1));
  s.guard_y = 1.0f + 2.0f * kGuardBandPixels / static_cast<float>(std::max(viewport.height, 1));
  return s;
}

void setup_triangle(const ClipVertex& in0, const ClipVertex& in1, const ClipVertex& in2, const RasterSetup& rs,
                    TriangleStore& out, UnitCounters& c) {
  ++c.geometry_triangles_in;
  if (!finite_vertex(in0) || !finite_vertex(in1) || !finite_vertex(in2)) {
    ++c.geometry_primitives_nonfinite;
    return;
  }
  // Canonical rotation.
  const ClipVertex* src[3] = {&in0, &in1, &in2};
  int first = 0;
  if (position_less(in1, *src[first])) first = 1;
  if (position_less(in2, *src[first])) first = 2;

  ClipVertex poly[kMaxClipPolygon];
  const ClipSetup& cs = rs.clip;
  uint32_t any = 0, all = ~0u;
  for (int i = 0; i < 3; ++i) {
    poly[i] = *src[(first + i) % 3];
    const uint32_t code = clip_outcode(poly[i], cs);
    any |= code;
    all &= code;
  }
  if (all) {
    ++c.clip_primitives_rejected;
    return;
  }
  int n = 3;
  if (any) {
    ++c.clip_primitives_clipped;
    n = clip_polygon(poly, 3, any, cs);
    if (n < 3) return;
  }
  for (int i = 0; i < n; ++i)
    if (!(poly[i].pos[3] > 0.0f)) {  // a point at or behind the eye survived (degenerate input)
      ++c.setup_triangles_degenerate;
      return;
    }
  WinVertex w[kMaxTransformedPolygon];
  float* vars[kMaxTransformedPolygon];
  TransformedVertex tv[kMaxTransformedPolygon];
  if (!rs.image.enabled) {
    for (int i = 0; i < n; ++i) {
      w[i] = to_window(poly[i], rs);
      vars[i] = poly[i].var;
    }
  } else {
    n = map_polygon(poly, n, any != 0, rs, tv, w, c);
    if (n < 3) return;
    for (int i = 0; i < n; ++i) vars[i] = tv[i].var;
  }
  int64_t total = 0;
  for (int i = 1; i + 1 < n; ++i) total += area2(w[0], w[i], w[i + 1]);
  if (total == 0) {
    ++c.setup_triangles_degenerate;
    return;
  }
  const bool ccw = total > 0;
  const Face facing = (ccw == rs.front_ccw) ? Face::Front : Face::Back;
  if (rs.cull == CullMode::FrontAndBack || (rs.cull == CullMode::Front && facing == Face::Front) ||
      (rs.cull == CullMode::Back && facing == Face::Back)) {
    ++c.setup_triangles_culled;
    return;
  }
  if (rs.two_sided_color && facing == Face::Back)
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 4; ++k) vars[i][kVarColor + k] = vars[i][kVarBackColor + k];
  for (int i = 1; i + 1 < n; ++i) {
    const WinVertex tri[3] = {w[0], w[i], w[i + 1]};
    const int64_t a2 = area2(tri[0], tri[1], tri[2]);
    // A fan piece whose orientation disagrees with the polygon's is a snapping sliver.
    if (a2 == 0 || (a2 > 0) != ccw) {
      ++c.setup_triangles_degenerate;
      continue;
    }
    emit(tri, a2, facing, cs.nvar, rs, out, c);
  }
}

void setup_line(const ClipVertex& in_a, const ClipVertex& in_b, const RasterSetup& rs, TriangleStore& out,
                UnitCounters& c) {
  ++c.geometry_lines_in;
  if (!finite_vertex(in_a) || !finite_vertex(in_b)) {
    ++c.geometry_primitives_nonfinite;
    return;
  }
  ClipVertex a = in_a, b = in_b;
  if (position_less(b, a)) std::swap(a, b);  // canonical direction
  const ClipSetup& cs = rs.clip;
  const uint32_t ca = clip_outcode(a, cs), cb = clip_outcode(b, cs);
  if (ca & cb) {
    ++c.clip_primitives_rejected;
    return;
  }
  if (ca | cb) {
    ++c.clip_primitives_clipped;
    if (!clip_segment(a, b, ca | cb, cs)) return;
  }
  if (!(a.pos[3] > 0.0f) || !(b.pos[3] > 0.0f)) return;
  WinVertex wa, wb;
  TransformedVertex tv[2];
  if (!rs.image.enabled) {
    wa = to_window(a, rs);
    wb = to_window(b, rs);
  } else {
    ++c.setup_image_transformed;
    const TransformBand band = transform_band(rs.viewport);
    tv[0] = transform_vertex(a, rs.viewport, rs.image, cs.nvar);
    tv[1] = transform_vertex(b, rs.viewport, rs.image, cs.nvar);
    const uint32_t ta = transform_outcode(tv[0], rs.image, band), tb = transform_outcode(tv[1], rs.image, band);
    if (ta & tb) {
      ++c.clip_primitives_rejected;
      return;
    }
    if (ta | tb) {
      if (!(ca | cb)) ++c.clip_primitives_clipped;
      if (!clip_transformed_segment(tv[0], tv[1], ta | tb, rs.image, band, cs.nvar)) return;
    }
    WinVertex ends[2];
    if (!to_window(tv[0], rs, ends[0]) || !to_window(tv[1], rs, ends[1]) || !set_weights(tv, ends, 2)) {
      ++c.setup_triangles_degenerate;
      return;
    }
    wa = ends[0];
    wb = ends[1];
  }
  const int64_t dx = wb.x - wa.x, dy = wb.y - wa.y;
  if (dx == 0 && dy == 0) {
    ++c.setup_triangles_degenerate;
    return;
  }
  const int64_t half = (int64_t{1} << rs.subpixel_bits) >> 1;
  const bool xmajor = (dx < 0 ? -dx : dx) >= (dy < 0 ? -dy : dy);
  const int64_t ox = xmajor ? 0 : half, oy = xmajor ? half : 0;
  const double scale = static_cast<double>(int64_t{1} << rs.subpixel_bits);
  auto offset = [&](const WinVertex& v, int s) {
    WinVertex r = v;
    r.x += s * ox;
    r.y += s * oy;
    r.px = static_cast<double>(r.x) / scale;
    r.py = static_cast<double>(r.y) / scale;
    return r;
  };
  const WinVertex q[4] = {offset(wa, -1), offset(wb, -1), offset(wb, 1), offset(wa, 1)};
  const WinVertex t0[3] = {q[0], q[1], q[2]};
  const WinVertex t1[3] = {q[0], q[2], q[3]};
  const size_t before = out.tris.size();
  for (const WinVertex* t : {t0, t1}) {
    const int64_t a2 = area2(t[0], t[1], t[2]);
    if (a2 != 0) emit(t, a2, Face::Front, cs.nvar, rs, out, c);
  }
  if (out.tris.size() == before + 2) out.tris[before].line_first = true;
}

}  // namespace onyx
