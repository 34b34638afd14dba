// Numerical stability at the extremes (issue 9, part 5; docs/stability.md): the measurements
// behind onyx_stability and tests/stability_test.cpp. Every sweep renders through the public
// Context API (as a technique would) and compares with an exact value computed here in double,
// or with the same scene rendered where the arithmetic is easy.
//
// 1. depth:      the smallest separation of two parallel planes the Z test orders, against the
//                near/far ratio, per depth format, and the analytic resolution.
// 2. subpixel:   the largest shift of an edge that snapping to 2^-S pixel causes, and the
//                coverage error of slivers, for S = 4..8.
// 3. offset:     the same geometry and camera moved 1e3..1e7 units from the origin.
// 4. grazing:    a plane seen at 0..89.99 degrees: coverage, depth slope, depth-EQUAL redraws.
// 5. refraction: bench/studies/refraction_error_lib.hpp's slab sweep approaching the critical angle.
// 6. stencil:    what each stencil budget allows (specular recursion depth, shadow complexity).
// 7. accum:      the mean of N images through the accumulation buffer (int16, float32).
// 8. equal:      depth-EQUAL redraws of long thin quads: same order, rotated order, the other
//                diagonal.
// Each measurement is deterministic (seeded, one thread) and sized by its options, so the tests
// run small instances of what the tool runs.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "pipeline/api.hpp"

namespace onyx {

constexpr double kUnresolved = std::numeric_limits<double>::infinity();

// A configuration for the sweeps: w x h, RGBA8, one colour buffer, one Z buffer of `depth`,
// no stencil, no accumulation, one thread.
HardwareConfig stability_hw(int w, int h, DepthFormat depth = DepthFormat::Fixed24, int subpixel_bits = 8);

// ---- 1. depth resolution -------------------------------------------------------------------

// Window depth of eye distance d under perspective(near, far) with depth range [0, 1] (double).
double window_depth(double d, double near, double far);
// d(window depth)/d(eye distance) at d: f n / ((f - n) d^2).
double window_depth_slope(double d, double near, double far);
// The spacing of representable window depths at z: fixed N bits 1 / (2^N - 1); float32 the ulp
// of z (2^(e - 23) for z in [2^e, 2^(e+1))).
double depth_format_step(DepthFormat f, double z);

// The separation s of two planes at eye distances d and d + s whose window depths differ by
// `step`: s = step d^2 / (K - step d), kUnresolved if no s < far - d does. K = f n / (f - n)
// for exact arithmetic. With float clip coordinates (float_clip) K = n (f - d) / (f - n) -
// spacing / 2: the projection's m22 = -(1 + delta), delta = 2 n / (f - n), multiplies a float
// distance d into a product on d's grid (spacing: that grid's), so within a binade
// z_c = fl(fl(m22 z_e) + m32) is d plus a constant C (delta d and m32 rounded to the grid,
// jumping upward every 1 / delta spacings) and window depth 1 + C / (2 d) grows at |C| / |m32|
// = (1 - d / f) of its exact rate, less half a spacing's rounding of C.
double depth_separation_for_step(double d, double near, double far, double step, bool float_clip, double spacing = 0.0);

struct DepthResolutionOptions {
  double far = 1000.0;        // near = ratio x far
  double distance = 500.0;    // eye distance of the nearest probe's front plane
  int probes = 8;             // probes x probes pairs of squares, each a 4 x 4 pixel cell
  bool reversed = false;      // depth_range(1, 0), GEQUAL, cleared to 0 ("reversed Z")
  int steps_per_octave = 16;  // the separation grid: distance x 2^(k / steps), k = -30 x steps ..
};

struct DepthResolution {
  DepthFormat format = DepthFormat::Fixed24;
  bool reversed = false;
  double ratio = 0, near = 0, far = 0, distance = 0;
  // The probes' front planes lie at distance .. distance + spread: one step of the format in
  // window depth, at least 64 float spacings of the distance, at most 5% of it.
  double spread = 0;
  // Analytic, in eye-distance units at the farthest probe: one step of the format (fixed N bits
  // 1 / (2^N - 1), float32 the ulp of the depth) with exact arithmetic and with float clip
  // coordinates (depth_separation_for_step); the float spacing of the product m22 z_e (the
  // planes' vertices are floats, and so is their clip z: a binade above d when |m22| d crosses a
  // power of two).
  double format_bound = 0, clip_bound = 0, position_bound = 0;
  // The documented bound: clip_bound + 4 position_bound (each plane's distance and product
  // round by up to half a spacing; the sweep finds every separation ordered beyond it).
  double bound() const;
  // Measured: the smallest separation of the grid from which every probe pixel, in both drawing
  // orders (depth LEQUAL), shows the nearer plane at that and every larger separation
  // (kUnresolved if none up to far - distance); the smallest separation at which half of them do.
  double resolved = kUnresolved;
  double half = kUnresolved;
  std::vector<double> separations, fraction;  // the grid and the share ordered correctly
};

DepthResolution measure_depth_resolution(DepthFormat f, double ratio, const DepthResolutionOptions& o = {});

// Z-fighting: a floor (red) and a plane `lift` above it (green) from eye height 1 at
// perspective(near = ratio x far, far), looking down the floor to the horizon; where the Z
// test fails the floor shows through in stripes.
ColorImage render_zfight(DepthFormat f, double ratio, double far, double lift, int w, int h);

// ---- 2. sub-pixel snapping -------------------------------------------------------------------

struct SubpixelOptions {
  int size = 64;         // viewport, pixels (a power of two: window = object coordinates exactly)
  int triangles = 1000;  // random triangles (every shape), and as many axis-aligned rectangles
  int slivers = 400;     // random slivers per width for the coverage error
  double sliver_length = 48.0;
  std::vector<double> sliver_widths{1.0, 0.25, 0.0625};
  uint32_t seed = 1;
};

struct SubpixelResult {
  int bits = 8;
  double vertex_bound = 0;  // 2^-(S+1): round to nearest, per axis
  double edge_bound = 0;    // sqrt(2) 2^-(S+1): the largest move of a vertex, so of an edge
  // Measured: the largest distance of a pixel centre whose coverage snapping changed from the
  // exact triangle's boundary (pixels); the share of pixels changed; over axis-aligned rectangles
  // the largest Chebyshev distance (the larger of x and y) from the rectangle's boundary, which
  // one coordinate's rounding bounds: 2^-(S+1) (the Euclidean distance reaches sqrt 2 times it
  // diagonally off a corner).
  double max_shift = 0, max_shift_axis = 0;
  uint64_t changed = 0, covered = 0;
  // Per sliver width: mean and largest |covered - exact covered| / exact area over the slivers.
  std::vector<double> widths, coverage_mean, coverage_max;
};

SubpixelResult measure_subpixel(int bits, const SubpixelOptions& o = {});

// A fan of slivers (0.3 pixel wide) at S bits in a size x size window, each pixel drawn zoom x
// zoom: white where snapped and exact coverage agree, red where only the snapped sliver covers,
// blue where only the exact one does.
ColorImage render_subpixel_fan(int bits, int size, int zoom = 1);

// ---- 3. far from the origin ------------------------------------------------------------------

struct OffsetOptions {
  int width = 128, height = 96;
  double camera_distance = 5.0;  // from the object's centre
  double fov_degrees = 40.0;
};

// The documented bound on an edge's shift (OffsetResult::bound): kOffsetBoundUlps ulps of the
// offset projected at the nearest visible depth, plus the two images' snapping (2^-8 sqrt 2 px).
constexpr double kOffsetBoundUlps = 4.0;
constexpr double kOffsetSnap = 0.0056;

struct OffsetResult {
  double offset = 0;  // the geometry and camera moved by offset x (1, 1, 1)
  // Predicted: one ulp(offset) (a float position rounds by half of it per coordinate; the
  // modelview's float translation cancels against it with a few more) at the nearest visible eye
  // depth `nearest`, in pixels: ulp focal / nearest.
  double nearest = 0, predicted_px = 0;
  // Measured against the same scene at the origin: pixels whose colour differs (share of the
  // object's pixels), the largest distance of such a pixel from an edge of the exact projection
  // (pixels), and the largest depth difference where both show the same face (window units, and
  // mapped back to eye-distance units at each pixel).
  uint64_t object_pixels = 0, changed = 0;
  double max_edge_shift = 0;
  double max_depth = 0, max_depth_distance = 0;
  double bound() const;  // kOffsetBoundUlps predicted_px + kOffsetSnap
  bool broken() const;   // an edge moved by more than one pixel
};

OffsetResult measure_offset(double offset, const OffsetOptions& o = {});
ColorImage render_offset(double offset, const OffsetOptions& o = {});

// ---- 4. grazing view angles ------------------------------------------------------------------

struct GrazingOptions {
  int size = 128;
  double distance = 4.0;   // camera from the plane's centre
  double half_size = 0.8;  // the plane is 2 half_size square, turned 27 degrees about its normal
  int grid = 8;            // the second tessellation: grid x grid quads
  DepthFormat format = DepthFormat::Fixed24;
};

struct GrazingResult {
  double angle = 0;  // between the view axis and the plane's normal, degrees
  // Coverage: pixels of the two-triangle plane against the pixel centres inside the exact
  // projection; the grid's pixels hit twice (cracks or overlaps at its shared edges) and missed.
  uint64_t covered = 0, exact = 0, grid_twice = 0, grid_holes = 0;
  // The depth slope |z_x| + |z_y| of the exact projection: window depth per pixel, and in steps
  // of the format (at depth 1).
  double slope = 0, slope_steps = 0;
  // depth EQUAL redraws of the first pass (two triangles): share of its pixels matched by the
  // same draw, by every triangle's vertices rotated, by the other diagonal, by the grid (-1: the
  // first pass wrote no pixel).
  double same = 0, rotated = 0, other_diagonal = 0, grid = 0;
  // The two diagonals' depths where both cover: the largest difference (window units) and the
  // bound of sweep 8, slope 2^-S + 2^-23 + one step.
  double max_depth_diff = 0, depth_bound = 0;
};

GrazingResult measure_grazing(double angle_degrees, const GrazingOptions& o = {});

// ---- 5. refraction near the critical angle ---------------------------------------------------

struct CriticalOptions {
  double glass_ior = 1.5;  // the camera in glass looking out: the slab's relative index 1 / ior
  int size = 128;
  double fov_degrees = 10.0;
  std::vector<double> offsets_degrees{-40,  -30,  -20,  -10, -5,  -3, -2, -1,
                                      -0.5, -0.2, -0.1, 0.1, 0.5, 1,  3,  5};  // from the critical angle
};

struct CriticalPoint {
  double angle = 0, critical = 0;  // view axis to the normal; asin(1 / ior), degrees
  uint64_t through = 0;            // pixels whose exact path refracts out through the face
  // Per combination (tangent+image, snell+image): the measured pixels' RMS and largest error
  // (pixels) and the mode mismatches (the technique takes the face as a mirror where the exact
  // ray refracts, or the reverse) as a share of the pixels through the face or reflected by it.
  struct Combo {
    std::string label;
    uint64_t measured = 0, mismatched = 0;
    double rms = 0, max = 0, mismatch_share = 0;
  };
  std::vector<Combo> combos;
};

std::vector<CriticalPoint> measure_critical(const CriticalOptions& o = {});

// ---- 6. recursion depth against stencil bits -------------------------------------------------

struct StencilBudget {
  int bits = 0;
  int specular_depth = 0;  // reflection alone: min(2^bits - 1, kMaxSpecularDepth)
  uint32_t shad_zero = 0, shad_min = 0;
  int shadowed_depth = 0;     // with shadows: the levels must stay below SHAD_MIN
  int shadow_complexity = 0;  // volumes a ray may be inside: min(max - SHAD_ZERO, SHAD_ZERO - SHAD_MIN)
};
StencilBudget stencil_budget(int bits);  // the analytic table

struct StencilCheck {
  int bits = 0;
  // What the techniques actually accept: the largest depth render_specular draws without
  // refusing (alone, and with stencil_limit SHAD_MIN), the largest shadow complexity
  // render_shadowed accepts (0: it refuses every caster); whether the deepest level accepted
  // adds to the image (the recursion really counts that deep).
  int specular_depth = -1, shadowed_depth = -1, shadow_complexity = -1;
  bool deepest_level_drawn = false;
};
StencilCheck check_stencil_budget(int bits, int max_complexity = 8);

// ---- 7. accumulated samples ------------------------------------------------------------------

enum class AccumPattern : uint8_t { Constant, Ramp };
inline constexpr EnumName<AccumPattern> kAccumPatternNames[]{{AccumPattern::Constant, "constant"},
                                                             {AccumPattern::Ramp, "ramp"}};
constexpr EnumNames<AccumPattern> enum_names(AccumPattern) { return {kAccumPatternNames}; }
struct AccumResult {
  AccumFormat format = AccumFormat::Int16;
  AccumPattern pattern = AccumPattern::Constant;
  int samples = 0;
  // The buffer's value against the exact mean of the 8-bit images (in 8-bit levels, 1/255), and
  // the analytic bound on it; the returned RGBA8 image against the exact mean (levels) and the
  // pixels where it is not the mean correctly rounded; non-zero means returned as 0.
  double max_value_error = 0, value_bound = 0;
  double max_return_error = 0;
  uint64_t pixels = 0, misrounded = 0, lost = 0;
};
// Constant: every image the ramp 0..255 across the pixels (each pixel a constant over the
// samples). Ramp: image i at pixel x holds (x + 97 i) mod 256 (each pixel a different value
// per sample). Each image drawn with draw_pixels, accumulated with ACCUMULATE(1/N), returned.
AccumResult measure_accum(AccumFormat f, AccumPattern p, int samples);

// ---- 8. depth-EQUAL on long thin quads ------------------------------------------------------

struct EqualOptions {
  int size = 256;
  int quads = 48;                 // random rectangles per aspect
  double length = 200.0;          // pixels
  double gradient = 1.0 / 512.0;  // window depth per pixel, random direction
  DepthFormat format = DepthFormat::Fixed24;
  int subpixel_bits = 8;
  uint32_t seed = 7;
};

struct EqualResult {
  double aspect = 0;     // width / length
  uint64_t written = 0;  // pixels the first pass (diagonal 0-2) wrote
  // Shares of them the depth-EQUAL pass hits: the same triangles, every triangle rotated
  // (a b c -> b c a), the other diagonal (1-3).
  double same = 0, rotated = 0, other_diagonal = 0;
  // The two diagonals' depths where both cover: the largest difference (window units) and the
  // analytic bound (|z_x| + |z_y|) 2^-S + 2^-23 (the vertices' snapping moved along the gradient,
  // twice, and the float clip depth) plus one step of the format.
  double max_depth_diff = 0, depth_bound = 0;
};

EqualResult measure_equal(double aspect, const EqualOptions& o = {});

// ---- pictures --------------------------------------------------------------------------------

// Images of one size in a grid, `columns` per row, 4 white pixels apart, no text: the pixels of
// a picture figure (bench/studies/figure.hpp), whose panels crop the cells and title them.
struct Montage {
  ColorImage image;
  std::vector<std::array<int, 4>> cells;  // each image's x, y (from the top), width, height
};
Montage montage(const std::vector<ColorImage>& images, int columns);

}  // namespace onyx
