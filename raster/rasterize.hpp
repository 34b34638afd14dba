// Coverage, depth and attribute interpolation of one set-up triangle within one tile, feeding
// the framebuffer units row span by row span.
#pragma once

#include <memory>
#include "framebuffer/buffers.hpp"
#include "framebuffer/counters.hpp"
#include "framebuffer/state.hpp"

#include "raster/capture.hpp"
#include "raster/fog.hpp"
#include "raster/lighting.hpp"
#include "raster/setup.hpp"
#include "raster/texture.hpp"

namespace onyx {

// The per-fragment colour computation before the blend unit: the Gouraud-interpolated
// (perspective-correct) colour of varyings kVarColor.., or, under the per_pixel_lighting
// extension, the lighting equation evaluated at the interpolated eye position and normal.
// Then, as in GL: the texture environment (a sample at the projected (s/q, t/q) of varyings
// kVarTexCoord..), then fog on the interpolated eye distance (kVarFog), then a clamp to [0, 1].
struct ShadeState {
  bool per_pixel_lighting = false;
  // Set iff per_pixel_lighting: shared, so a state snapshot does not copy eight lights.
  std::shared_ptr<const LightingSnapshot> lighting;
  bool color_material = false;  // per-pixel: the interpolated colour is the ambient and diffuse
  TextureState texture;
  std::shared_ptr<const Texture> texture_image;  // set iff texture.enabled
  FogState fog;
  // The depth_color extension: the colour is (z, z, z, z), z the fragment's quantized depth back
  // in [0, 1] as a float (units.hpp depth_to_color); nothing of the shading survives, so it is
  // not evaluated (no texture samples, no fog, no lighting).
  bool depth_color = false;
};

// With a capture sink, every fragment that passes the depth and stencil stage is recorded with
// its shaded colour (which is then computed even when colour writes are off), before the
// colour stage runs as usual.
void rasterize_triangle(const SetupTriangle& t, const float* planes, const FragmentState& fs, const ShadeState& sh,
                        int subpixel_bits, const Rect& tile, FrameBuffers& fb, UnitCounters& c,
                        const FragmentCaptureSink* capture = nullptr);

// A line's two slivers (setup_line: a.line_first, b the next triangle) within one tile, without
// capture. Their pixels are disjoint and each row's are one run, so where both are one colour
// and nothing follows the colour (no texture, fog, lighting per pixel, depth_color, image
// transform) the two runs of a row go through the fragment stages as one span, each fragment's
// depth from its own sliver's plane: the values and counters of rasterize_triangle on a then b
// (tests/fast_path_test.cpp), with half the spans. Otherwise it is rasterize_triangle on each.
void rasterize_line(const SetupTriangle& a, const float* planes_a, const SetupTriangle& b, const float* planes_b,
                    const FragmentState& fs, const ShadeState& sh, int subpixel_bits, const Rect& tile,
                    FrameBuffers& fb, UnitCounters& c);

// The reference coverage rule: pixel (x, y)'s centre lies inside t (every biased E_k >= 0).
bool covers_pixel(const SetupTriangle& t, int x, int y, int subpixel_bits);
// The fast form used by rasterize_triangle: narrows [lo, hi) (pixel offsets from the pixel whose
// fixed-point sample x is sx0, on the row whose sample y is sy) to the pixels covered, solving
// the three edge inequalities exactly in integers. Returns false if none is covered. Must equal
// covers_pixel on every pixel (tests/fast_path_test.cpp).
bool covered_interval(const SetupTriangle& t, int64_t sx0, int64_t sy, int subpixel_bits, int& lo, int& hi);

// The covered intervals of `rows` rows from y0 over the `width` pixels from x0: every row outside
// [r0, r1) covers nothing, and row r within covers the pixels x0 + lo[r] .. x0 + hi[r] - 1
// (lo[r] == hi[r] == 0: none). Returns false if no row is covered. Per edge, the rows where it
// rejects the whole row or constrains nothing are found by one division each, and its bound on
// the rows between is stepped in exact integers (quotient and remainder carried), so no row
// divides; the intervals are covered_interval's (tests/fast_path_test.cpp). rows, width <=
// kMaxTileSize.
bool covered_rows(const SetupTriangle& t, int x0, int width, int y0, int rows, int subpixel_bits, int16_t* lo,
                  int16_t* hi, int& r0, int& r1);

// How a triangle meets the pixels [x0, x1) x [y0, y1): Outside when some edge is negative at every
// pixel centre there (it covers none of them), Inside when every edge is non-negative at every one
// (it covers them all), Partial otherwise. An edge function is affine, so its extremes over the
// rectangle of centres are at the corners: one corner per edge decides. The binner skips the tiles
// a triangle is Outside of, the rasterizer returns on them: the same test.
enum class RectCoverage : uint8_t { Outside, Partial, Inside };
RectCoverage rect_coverage(const SetupTriangle& t, int x0, int y0, int x1, int y1, int subpixel_bits);

// Perspective-correct varying k (k = -1: 1/w) of triangle t at the centre of pixel (x, y).
float interpolate_varying(const SetupTriangle& t, const float* planes, int k, int x, int y);

}  // namespace onyx
