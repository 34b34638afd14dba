// Triangle and line setup: viewport snap to a fixed sub-pixel grid, 64-bit integer edge
// functions with the top-left fill rule, facing, the depth plane and the perspective-correct
// attribute planes. Everything is computed once per primitive, in a canonical vertex order, and
// shared by every tile (DESIGN.md rule 5).
//
// Conventions (docs/arithmetic.md):
// - Window coordinates are GL's: pixel (0, 0) at the bottom left, y up. Pixel (x, y) is sampled
//   at its centre (x + 1/2, y + 1/2).
// - Positions snap to round-to-nearest multiples of 2^-S pixel, S = subpixel_bits (4..8).
// - Canonical order: a triangle's vertices are rotated (never reflected, so the winding is kept)
//   to start at the vertex whose clip position is smallest in (x, y, z, w) order. Everything
//   downstream is a function of that order, so the three rotations give the same bits.
// - Top-left rule: a pixel centre on an edge belongs to the triangle iff the edge is a left edge
//   or a top edge ("top" = the visual top of the image, the larger y).
// - Depth: window z is affine in screen space; z(p) = z0 + dzdx (px - x0) + dzdy (py - y0) in
//   double, from the snapped positions, then quantized by the depth unit.
// - Under the image_transform extension (raster/image_transform.hpp) each vertex's window
//   position goes through H after the clip-space clipper and a second clipper (the horizon and
//   the guard band of the transformed window); snapping, the fill rule, facing and culling act on
//   the transformed positions. Depth is then projective in screen space: the planes hold z q and
//   q, q = 1/w_h, and z(p) = (z q)(p) / q(p) per fragment (SetupTriangle::projective_depth).
//
// Not implemented: wide lines, line stipple, polygon offset, multisampling, points.
#pragma once

#include <cstdint>
#include <vector>

#include "framebuffer/buffers.hpp"
#include "framebuffer/counters.hpp"
#include "framebuffer/enums.hpp"
#include "framebuffer/state.hpp"
#include "raster/clip.hpp"
#include "raster/image_transform.hpp"

namespace onyx {

struct RasterSetup {
  Rect viewport;            // window rectangle of the viewport
  Rect bounds;              // pixels that may be touched: viewport ∩ framebuffer ∩ scissor
  double depth_near = 0.0;  // depth range
  double depth_far = 1.0;
  int subpixel_bits = 8;
  CullMode cull = CullMode::None;
  bool front_ccw = true;
  // Two-sided lighting: back-facing triangles take their colour from the back-colour slots.
  bool two_sided_color = false;
  ClipSetup clip;
  ImageTransform image;  // the image_transform extension; off by default
};

// Guard band: snapped coordinates stay within this many pixels outside the viewport, so that
// edge-function products fit comfortably in 64 bits (|coord| < 2^16 px, < 2^24 sub-pixel units).
constexpr int kGuardBandPixels = 16384;
ClipSetup guard_band_for(const Rect& viewport);

struct SetupTriangle {
  int64_t ea[3], eb[3], ec[3];    // E_i = ea x + eb y + ec at fixed-point sample (x, y); covered
                                  // iff every E_i >= 0 (the top-left bias is folded into ec)
  int32_t x0, y0, x1, y1;         // pixel bounding box [x0, x1) x [y0, y1) within bounds
  double zx, zy, z0, dzdx, dzdy;  // depth plane about (zx, zy) in pixels (projective: of z q)
  double q0, dqdx, dqdy;          // projective depth only: the plane of q = 1/w_h about (zx, zy)
  float ax, ay;                   // attribute planes about (ax, ay) in pixels
  uint32_t attr;                  // offset in TriangleStore::planes: (1 + nvar) x {a, d/dx, d/dy}
  uint16_t nvar;
  Face facing;
  // Varyings 0..3 (the colour) are equal at the three vertices: the colour is that value exactly
  // at every pixel, and its planes hold (colour, 0, 0) instead of colour/w.
  bool flat_color;
  // image_transform: depth is (z0 + dzdx dx + dzdy dy) / (q0 + dqdx dx + dqdy dy). Off, the affine
  // plane alone (q0 = 1, dqdx = dqdy = 0 unused).
  bool projective_depth;
  // A line's first sliver; its second is the next triangle of the store (raster/rasterize.hpp
  // rasterize_line takes both at once).
  bool line_first;
};

// Triangles set up for one batch of commands (between two sync points).
// Plane memory (framebuffer/buffers.hpp): a large batch's store in huge pages, populated at once.
struct TriangleStore {
  Plane<SetupTriangle> tris;
  Plane<float> planes;
  void clear() {
    tris.clear();
    planes.clear();
  }
};

// Clip, snap, cull and set up one triangle; appends 0 or more SetupTriangles (a clipped
// polygon is fanned from its first vertex). Counts into c.
void setup_triangle(const ClipVertex& v0, const ClipVertex& v1, const ClipVertex& v2, const RasterSetup& rs,
                    TriangleStore& out, UnitCounters& c);

// A line as a screen-space quad one pixel wide (offset across its minor axis), two triangles
// sharing a diagonal; never culled, always front-facing.
void setup_line(const ClipVertex& a, const ClipVertex& b, const RasterSetup& rs, TriangleStore& out, UnitCounters& c);

}  // namespace onyx
