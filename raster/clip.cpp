#include "raster/clip.hpp"

#include <utility>

namespace onyx {
namespace {

// Plane order: near, far, -x, +x, -y, +y guard planes, then user planes.
constexpr int kFixedPlanes = 6;

// In double: float clip coordinates near the float limit neither overflow nor cancel here.
inline double plane_distance(const ClipVertex& v, int p, const ClipSetup& s) {
  const double x = v.pos[0], y = v.pos[1], z = v.pos[2], w = v.pos[3];
  const double gx = s.guard_x, gy = s.guard_y;
  switch (p) {
    case 0: return z + w;
    case 1: return w - z;
    case 2: return gx * w + x;
    case 3: return gx * w - x;
    case 4: return gy * w + y;
    case 5: return gy * w - y;
    default: return v.clip[p - kFixedPlanes];
  }
}

inline float lerp(float a, float b, double t) {
  return static_cast<float>(static_cast<double>(a) + t * (static_cast<double>(b) - static_cast<double>(a)));
}

// in + t * (out - in), t = d_in / (d_in - d_out), in double; `in` is the inside vertex. A cut by
// a guard-band plane is put exactly on the band, so rounding cannot leave it outside.
inline ClipVertex intersect(const ClipVertex& in, const ClipVertex& out, double din, double dout, int plane,
                            const ClipSetup& s) {
  const double t = din / (din - dout);
  ClipVertex r;
  for (int k = 0; k < 4; ++k) r.pos[k] = lerp(in.pos[k], out.pos[k], t);
  for (int k = 0; k < kMaxUserClipPlanes; ++k) r.clip[k] = lerp(in.clip[k], out.clip[k], t);
  for (int k = 0; k < s.nvar; ++k) r.var[k] = lerp(in.var[k], out.var[k], t);
  const double w = r.pos[3];
  switch (plane) {
    case 2: r.pos[0] = static_cast<float>(-s.guard_x * w); break;
    case 3: r.pos[0] = static_cast<float>(s.guard_x * w); break;
    case 4: r.pos[1] = static_cast<float>(-s.guard_y * w); break;
    case 5: r.pos[1] = static_cast<float>(s.guard_y * w); break;
    default: break;
  }
  return r;
}

}  // namespace

uint32_t clip_outcode(const ClipVertex& v, const ClipSetup& s) {
  uint32_t code = 0;
  for (int p = 0; p < kFixedPlanes; ++p)
    if (!(plane_distance(v, p, s) >= 0.0)) code |= 1u << p;  // NaN counts as outside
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
      const double da = plane_distance(a, p, s);
      const double db = plane_distance(b, p, s);
      const bool ain = da >= 0.0, bin = db >= 0.0;
      if (ain) dst[m++] = a;
      if (ain != bin && m < kMaxClipPolygon) {
        dst[m++] = ain ? intersect(a, b, da, db, p, s) : intersect(b, a, db, da, p, s);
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
    const double da = plane_distance(a, p, s);
    const double db = plane_distance(b, p, s);
    const bool ain = da >= 0.0, bin = db >= 0.0;
    if (!ain && !bin) return false;
    if (ain && !bin) b = intersect(a, b, da, db, p, s);
    else if (!ain && bin) a = intersect(b, a, db, da, p, s);
  }
  return true;
}

}  // namespace onyx
