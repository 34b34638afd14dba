// Coverage, depth and attribute interpolation of one set-up triangle within one tile, feeding
// the framebuffer units row span by row span. The reference path.
#pragma once

#include "framebuffer/buffers.hpp"
#include "framebuffer/counters.hpp"
#include "framebuffer/state.hpp"
#include "raster/setup.hpp"

namespace onyx {

// The per-fragment colour computation before the blend unit. Varyings 0..3 are the colour
// (Gouraud-interpolated, perspective-correct); later stages (texture, fog) extend this.
struct ShadeState {
  bool color_from_varyings = true;
  float constant_color[4] = {1, 1, 1, 1};  // used when color_from_varyings is false
};

void rasterize_triangle(const SetupTriangle& t, const float* planes, const FragmentState& fs,
                        const ShadeState& sh, int subpixel_bits, const Rect& tile, FrameBuffers& fb,
                        UnitCounters& c);

// The reference coverage rule: pixel (x, y)'s centre lies inside t (every biased E_k >= 0).
bool covers_pixel(const SetupTriangle& t, int x, int y, int subpixel_bits);
// The fast form used by rasterize_triangle: narrows [lo, hi) (pixel offsets from the pixel whose
// fixed-point sample x is sx0, on the row whose sample y is sy) to the pixels covered, solving
// the three edge inequalities exactly in integers. Returns false if none is covered. Must equal
// covers_pixel on every pixel (tests/fast_path_test.cpp).
bool covered_interval(const SetupTriangle& t, int64_t sx0, int64_t sy, int subpixel_bits, int& lo, int& hi);

// Perspective-correct varying k (k = -1: 1/w) of triangle t at the centre of pixel (x, y).
float interpolate_varying(const SetupTriangle& t, const float* planes, int k, int x, int y);

}  // namespace onyx
