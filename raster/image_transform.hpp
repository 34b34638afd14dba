// The image_transform extension (section 3.2, appendix A): a 2D projective map H of window
// coordinates applied after projection, before snapping, with depth kept. The refraction
// technique warps the image seen from a virtual viewpoint so that the refracting face's
// quadrilateral lands on its quadrilateral in the normal image ("inserted directly at the end of
// the rendering pipeline"). Context::image_transform (pipeline/context.hpp) states the semantics;
// docs/arithmetic.md the arithmetic. This unit is the geometry after the clip-space clipper:
// a vertex's transformed position and the second clipper, against the horizon and the guard band
// of the transformed window, in double.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "framebuffer/state.hpp"
#include "raster/clip.hpp"
#include "raster/vertex.hpp"

namespace onyx {

struct ImageTransform {
  bool enabled = false;  // false: H is a positive multiple of the identity (the map is off)
  // H scaled by a power of two so that its largest |entry| lies in [1/2, 1): the same map and
  // the same side of the horizon, and every product scales exactly. Row-major: h[row][column].
  double h[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  // A point is kept iff w_h >= horizon: 2^-20 pixel of input window on the visible side of the
  // horizon line w_h = 0, or, for an affine H (h20 = h21 = 0), w_h = h22 >= 2^-1022.
  double horizon = 0.0;
};

// Distance, in input window pixels, of the horizon plane from the horizon line.
constexpr double kHorizonMarginPixels = 0x1p-20;

// H as given (glm: m[column][row], column vectors: (x', y', w') = m (x, y, 1)), every entry
// finite (the caller checks). H = 0 keeps nothing.
ImageTransform make_image_transform(const glm::dmat3& m);

// A vertex after H: (p, q, r) = H (x_w, y_w, 1) for its window position (x_w, y_w), so its
// transformed window position is (p / r, q / r) and r is its w_h. z, w are its clip z and w: the
// quantities w p, w q, w r, z, w and the varyings are linear in clip space, so a clipped vertex
// interpolates them.
struct TransformedVertex {
  double p, q, r;
  double z, w;
  float var[kMaxVaryings];
};

// The transformed window region a vertex must lie in: [x0, x1] x [y0, y1] (the guard band about
// the viewport, in pixels).
struct TransformBand {
  double x0, x1, y0, y1;
};

// Five planes: the horizon, then x >= x0, x <= x1, y >= y0, y <= y1.
constexpr int kTransformPlanes = 5;
// A polygon out of the clip-space clipper, then cut by the five planes.
constexpr int kMaxTransformedPolygon = kMaxClipPolygon + kTransformPlanes;

// v (w > 0, finite) through the viewport map and H; copies nvar varyings.
TransformedVertex transform_vertex(const ClipVertex& v, const Rect& viewport, const ImageTransform& t, int nvar);

// Bit p set iff v is outside plane p (NaN counts as outside).
uint32_t transform_outcode(const TransformedVertex& v, const ImageTransform& t, const TransformBand& band);

// Sutherland-Hodgman against the planes in `planes` (the union of the vertices' outcodes), in
// double, cutting from the inside vertex towards the outside one (a shared edge is cut at the
// same point by both triangles). A cut by a band plane is put exactly on the band, a cut by the
// horizon plane exactly on it. Returns the new count (0 = wholly clipped); poly holds
// kMaxTransformedPolygon vertices.
int clip_transformed_polygon(TransformedVertex* poly, int n, uint32_t planes, const ImageTransform& t,
                             const TransformBand& band, int nvar);
bool clip_transformed_segment(TransformedVertex& a, TransformedVertex& b, uint32_t planes, const ImageTransform& t,
                              const TransformBand& band, int nvar);

}  // namespace onyx
