#include "raster/image_transform.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <utility>

namespace onyx {
namespace {

// Signed distance of v from plane p, for a vertex of weight 1 (the clip-space distance is w times
// this; w > 0, so the sign is the same).
inline double distance(const TransformedVertex& v, int p, const ImageTransform& t, const TransformBand& b) {
  switch (p) {
    case 0: return v.r - t.horizon;
    case 1: return v.p - b.x0 * v.r;
    case 2: return b.x1 * v.r - v.p;
    case 3: return v.q - b.y0 * v.r;
    default: return b.y1 * v.r - v.q;
  }
}

inline double lerp(double a, double b, double s) { return a + s * (b - a); }
inline float lerpf(float a, float b, double s) {
  return static_cast<float>(static_cast<double>(a) + s * (static_cast<double>(b) - static_cast<double>(a)));
}

// The point of segment in -> out on plane p; `in` is the inside vertex. The parameter is that of
// the clip-space segment, so it interpolates the clip-linear quantities w p, w q, w r, z, w and
// the varyings.
TransformedVertex intersect(const TransformedVertex& in, const TransformedVertex& out, double din, double dout, int p,
                            const ImageTransform& t, const TransformBand& b, int nvar) {
  const double hin = in.w * din, hout = out.w * dout;  // clip-space distances
  const double s = hin / (hin - hout);
  TransformedVertex r;
  r.w = lerp(in.w, out.w, s);
  r.z = lerp(in.z, out.z, s);
  r.p = lerp(in.w * in.p, out.w * out.p, s) / r.w;
  r.q = lerp(in.w * in.q, out.w * out.q, s) / r.w;
  r.r = lerp(in.w * in.r, out.w * out.r, s) / r.w;
  for (int k = 0; k < nvar; ++k) r.var[k] = lerpf(in.var[k], out.var[k], s);
  switch (p) {  // exactly on the plane, so that rounding cannot leave the vertex outside it
    case 0: r.r = t.horizon; break;
    case 1: r.p = b.x0 * r.r; break;
    case 2: r.p = b.x1 * r.r; break;
    case 3: r.q = b.y0 * r.r; break;
    default: r.q = b.y1 * r.r; break;
  }
  return r;
}

}  // namespace

ImageTransform make_image_transform(const glm::dmat3& m) {
  ImageTransform t;
  double largest = 0.0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      t.h[r][c] = m[c][r];
      largest = std::max(largest, std::fabs(m[c][r]));
    }
  if (largest > 0.0) {
    int e = 0;
    (void)std::frexp(largest, &e);  // largest = f 2^e, f in [1/2, 1)
    for (auto& row : t.h)
      for (double& x : row) x = std::ldexp(x, -e);
  }
  const auto& h = t.h;
  const bool scaled_identity = h[0][1] == 0.0 && h[0][2] == 0.0 && h[1][0] == 0.0 && h[1][2] == 0.0 && h[2][0] == 0.0 &&
                               h[2][1] == 0.0 && h[0][0] > 0.0 && h[0][0] == h[1][1] && h[1][1] == h[2][2];
  t.enabled = !scaled_identity;
  t.horizon = std::max(kHorizonMarginPixels * std::hypot(h[2][0], h[2][1]), DBL_MIN);
  return t;
}

TransformedVertex transform_vertex(const ClipVertex& v, const Rect& viewport, const ImageTransform& t, int nvar) {
  const double w = v.pos[3];
  // The window position exactly as raster/setup.cpp computes it without the transform.
  const double xw = viewport.x + (v.pos[0] / w + 1.0) * 0.5 * viewport.width;
  const double yw = viewport.y + (v.pos[1] / w + 1.0) * 0.5 * viewport.height;
  TransformedVertex r;
  r.p = t.h[0][0] * xw + t.h[0][1] * yw + t.h[0][2];
  r.q = t.h[1][0] * xw + t.h[1][1] * yw + t.h[1][2];
  r.r = t.h[2][0] * xw + t.h[2][1] * yw + t.h[2][2];
  r.z = v.pos[2];
  r.w = w;
  for (int k = 0; k < nvar; ++k) r.var[k] = v.var[k];
  return r;
}

uint32_t transform_outcode(const TransformedVertex& v, const ImageTransform& t, const TransformBand& band) {
  uint32_t code = 0;
  for (int p = 0; p < kTransformPlanes; ++p)
    if (!(distance(v, p, t, band) >= 0.0)) code |= 1u << p;
  return code;
}

int clip_transformed_polygon(TransformedVertex* poly, int n, uint32_t planes, const ImageTransform& t,
                             const TransformBand& band, int nvar) {
  TransformedVertex tmp[kMaxTransformedPolygon];
  TransformedVertex* src = poly;
  TransformedVertex* dst = tmp;
  for (int p = 0; p < kTransformPlanes && n > 0; ++p) {
    if (!(planes & (1u << p))) continue;
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const TransformedVertex& a = src[i];
      const TransformedVertex& b = src[(i + 1) % n];
      const double da = distance(a, p, t, band), db = distance(b, p, t, band);
      const bool ain = da >= 0.0, bin = db >= 0.0;
      if (ain && m < kMaxTransformedPolygon) dst[m++] = a;
      if (ain != bin && m < kMaxTransformedPolygon)
        dst[m++] = ain ? intersect(a, b, da, db, p, t, band, nvar) : intersect(b, a, db, da, p, t, band, nvar);
    }
    n = m;
    std::swap(src, dst);
  }
  if (src != poly)
    for (int i = 0; i < n; ++i) poly[i] = src[i];
  return n;
}

bool clip_transformed_segment(TransformedVertex& a, TransformedVertex& b, uint32_t planes, const ImageTransform& t,
                              const TransformBand& band, int nvar) {
  for (int p = 0; p < kTransformPlanes; ++p) {
    if (!(planes & (1u << p))) continue;
    const double da = distance(a, p, t, band), db = distance(b, p, t, band);
    const bool ain = da >= 0.0, bin = db >= 0.0;
    if (!ain && !bin) return false;
    if (ain && !bin) b = intersect(a, b, da, db, p, t, band, nvar);
    else if (!ain && bin) a = intersect(b, a, db, da, p, t, band, nvar);
  }
  return true;
}

}  // namespace onyx
