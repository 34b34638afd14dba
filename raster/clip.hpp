// Homogeneous clipping (Sutherland-Hodgman) against near/far, the x/y guard band and the user
// clip planes. Intersections are always computed from the inside vertex towards the outside one,
// so an edge shared by two triangles is cut at the same point whichever triangle cuts it.
#pragma once

#include "raster/vertex.hpp"

namespace onyx {

struct ClipSetup {
  float guard_x = 1.0f;  // |x| <= guard_x * w (NDC extent of the guard band)
  float guard_y = 1.0f;
  uint32_t user_planes = 0;  // bit i: user clip plane i enabled
  int nvar = 0;              // varyings to carry
};

constexpr int kMaxClipPolygon = 3 + 6 + kMaxUserClipPlanes + 1;

// Outcode of one vertex: bit p set iff the vertex is outside plane p.
uint32_t clip_outcode(const ClipVertex& v, const ClipSetup& s);

// Clip a convex polygon in place; returns the new vertex count (0 = wholly clipped).
// `planes` is the union of the vertices' outcodes: only those planes are visited.
int clip_polygon(ClipVertex* poly, int n, uint32_t planes, const ClipSetup& s);

// Clip a segment; returns false if nothing is left.
bool clip_segment(ClipVertex& a, ClipVertex& b, uint32_t planes, const ClipSetup& s);

}  // namespace onyx
