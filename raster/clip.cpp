#include "raster/clip.hpp"

#include <utility>

namespace onyx {
namespace {

// Plane order: near, far, -x, +x, -y, +y guard planes, then user planes.
constexpr int kFixedPlanes = 6;

inline float plane_distance(const ClipVertex& v, int p, const ClipSetup& s) {
  const float x = v.pos[0], y = v.pos[1], z = v.pos[2], w = v.pos[3];
  switch (p) {
    case 0: return z + w;
    case 1: return w - z;
    case 2: return s.guard_x * w + x;
    case 3: return s.guard_x * w - x;
    case 4: return s.guard_y * w + y;
    case 5: return s.guard_y * w - y;
    default: return v.clip[p - kFixedPlanes];
  }
}

// in + t * (out - in), t = d_in / (d_in - d_out); in is the inside vertex.
inline ClipVertex intersect(const ClipVertex& in, const ClipVertex& out, float din, float dout,
                            int nvar) {
  const float t = din / (din - dout);
  ClipVertex r;
  for (int k = 0; k < 4; ++k) r.pos[k] = in.pos[k] + t * (out.pos[k] - in.pos[k]);
  for (int k = 0; k < kMaxUserClipPlanes; ++k) r.clip[k] = in.clip[k] + t * (out.clip[k] - in.clip[k]);
  for (int k = 0; k < nvar; ++k) r.var[k] = in.var[k] + t * (out.var[k] - in.var[k]);
  return r;
}

}  // namespace

uint32_t clip_outcode(const ClipVertex& v, const ClipSetup& s) {
  uint32_t code = 0;
  for (int p = 0; p < kFixedPlanes; ++p)
    if (!(plane_distance(v, p, s) >= 0.0f)) code |= 1u << p;  // NaN counts as outside
  for (int i = 0; i < kMaxUserClipPlanes; ++i)
    if ((s.user_planes & (1u << i)) && !(v.clip[i] >= 0.0f)) code |= 1u << (kFixedPlanes + i);
  return code;
}

int clip_polygon(ClipVertex* poly, int n, uint32_t planes, const ClipSetup& s) {
  ClipVertex tmp[kMaxClipPolygon];
  ClipVertex* src = poly;
  ClipVertex* dst = tmp;
  for (int p = 0; p < kFixedPlanes + kMaxUserClipPlanes && n > 0; ++p) {
    if (!(planes & (1u << p))) continue;
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const ClipVertex& a = src[i];
      const ClipVertex& b = src[(i + 1) % n];
      const float da = plane_distance(a, p, s);
      const float db = plane_distance(b, p, s);
      const bool ain = da >= 0.0f, bin = db >= 0.0f;
      if (ain) dst[m++] = a;
      if (ain != bin && m < kMaxClipPolygon) {
        dst[m++] = ain ? intersect(a, b, da, db, s.nvar) : intersect(b, a, db, da, s.nvar);
      }
    }
    n = m;
    std::swap(src, dst);
  }
  if (src != poly)
    for (int i = 0; i < n; ++i) poly[i] = src[i];
  return n;
}

bool clip_segment(ClipVertex& a, ClipVertex& b, uint32_t planes, const ClipSetup& s) {
  for (int p = 0; p < kFixedPlanes + kMaxUserClipPlanes; ++p) {
    if (!(planes & (1u << p))) continue;
    const float da = plane_distance(a, p, s);
    const float db = plane_distance(b, p, s);
    const bool ain = da >= 0.0f, bin = db >= 0.0f;
    if (!ain && !bin) return false;
    if (ain && !bin) b = intersect(a, b, da, db, s.nvar);
    else if (!ain && bin) a = intersect(b, a, db, da, s.nvar);
  }
  return true;
}

}  // namespace onyx
