// 2-D sample patterns for jittering: the jittered light positions of soft shadows and the
// jittered camera of accumulation-buffer antialiasing, in the manner of the accumulation-buffer
// jitter tables of the OpenGL Programming Guide (the tables here are generated, not copied).
// Pure functions, double precision; no Context.
//
// Conventions (all of them, here once):
// - A pattern is n points in the square [-0.5, 0.5)^2 (a pixel, or the light's extent, centred
//   on 0), for n in 1..kMaxSamplePatternSize. n = 1 is {(0, 0)} for every pattern and seed.
// - Every coordinate is computed with integer arithmetic and IEEE + - * / only, so the bits are
//   the same for every compiler and flag set we build with (tests pin a hash of them).
// - Errors: n out of range, a size the tables lack, an out-of-range enum value, a point outside
//   the square given to star_discrepancy throw onyx::Error naming the call and the value.
//   parse_enum<SamplePattern> reports an unknown name by returning nullopt.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "pipeline/api.hpp"

namespace onyx {

enum class SamplePattern : uint8_t {
  // The jitter tables: fixed point sets for the sizes in kSampleTableSizes; the seed is ignored.
  // Each is an n-rooks set (a Latin square: the x coordinates are the n centres (2i+1-n)/(2n)
  // of n equal columns, the y coordinates the same n values in another order), so every
  // horizontal or vertical edge crossing the pixel sees n distinct coverage levels, and the mean
  // is exactly (0, 0) (the coordinates are symmetric about 0; no translation needed). The order
  // is chosen by a deterministic integer search: from counter-based random orders, swaps that
  // improve the Morris-Mitchell maximin criterion on the torus (the sorted list of toroidal pair
  // distances, compared lexicographically, so the pattern also tiles well across neighbouring
  // pixels), then the cyclic shift and reflection with the largest plain minimum distance and
  // the lowest star discrepancy. The points are listed in farthest-point order (each point the
  // farthest from those before it), so a prefix of a table is spread too, though only a whole
  // table has mean 0. Why not best-candidate plus Lloyd relaxation: Lloyd converges towards a
  // centroidal Voronoi tessellation, which for 4, 9 and 16 points is an axis-aligned grid
  // (sqrt(n) coverage levels for an axis-aligned edge). A prototype of it (best of 10 k
  // candidates for point k, then 30 iterations on a 128^2 grid) had 0.7 to 1.14 times our
  // minimum distance and 1.35 to 2.24 times our star discrepancy over these sizes. The test
  // SamplePatternTable.BetterSpreadThanRandom prints the figures of each size.
  Table,
  // One point uniformly in each of n equal-area strata. rows = floor(sqrt(n)); the first
  // n % rows rows (from y = -0.5 up) have ceil(n / rows) columns, the others floor(n / rows); a
  // row with c columns is c / n high, so every stratum has area exactly 1 / n and the
  // equal-weight average is unbiased. n a square: the sqrt(n) x sqrt(n) grid. The point of
  // stratum k (k counts columns first, then rows, from (-0.5, -0.5)) is placed by outputs 2k and
  // 2k + 1 of splitmix64 seeded with `seed`.
  Stratified,
  // The Halton points of bases 2 (x) and 3 (y), indices 1..n, shifted by -0.5. seed != 0 adds a
  // Cranley-Patterson rotation (both coordinates + an offset, modulo 1) by outputs 0 and 1 of
  // splitmix64 seeded with `seed`; seed 0: no rotation.
  Halton,
};

// --set soft_shadows.pattern and aa.pattern; read without case.
inline constexpr EnumName<SamplePattern> kSamplePatternNames[]{
    {SamplePattern::Stratified, "stratified"}, {SamplePattern::Table, "table"}, {SamplePattern::Halton, "halton"}};
constexpr EnumNames<SamplePattern> enum_names(SamplePattern) { return {kSamplePatternNames, NameMatch::IgnoreCase}; }

// The sizes the jitter tables have. sample_pattern(Table, n) with another n > 1 throws (use
// Stratified or Halton for other counts).
inline constexpr std::array<int, 12> kSampleTableSizes{2, 3, 4, 5, 6, 8, 9, 12, 16, 24, 32, 66};
inline constexpr int kMaxSamplePatternSize = 1024;

// n points in [-0.5, 0.5)^2, n in 1..kMaxSamplePatternSize (Table: 1 or a kSampleTableSizes
// entry). Each table is built once, on first use, thread-safely (about 50 ms of CPU for all
// twelve, most of it for 66).
std::vector<glm::dvec2> sample_pattern(SamplePattern p, int n, uint64_t seed = 1);

// Shirley and Chiu's concentric map ("A low distortion map between disk and square", 1997) from
// the square [-0.5, 0.5]^2 onto the unit disc, for round area lights: the square of half-size
// t / 2 about 0 goes to the circle of radius t, so areas are preserved (a uniform pattern stays
// uniform) and the corners go to radius 1. sin and cos are Taylor polynomials (|angle| <= pi/4,
// within an ulp or two), not libm, for reproducible bits. Points outside the square land outside
// the disc.
glm::dvec2 square_to_disc(const glm::dvec2& s);

// Quality figures for the docs and tests.
// The star discrepancy of the points shifted by +0.5 into [0, 1)^2: the largest difference
// between the share of points in a box [0, a) x [0, b) and its area a b. Exact (up to rounding
// of the differences) for every n, by the enumeration of the O(n^2) critical boxes whose corner
// coordinates are point coordinates or 1, in O(n^2) time. Throws for an empty set or a point
// outside [-0.5, 0.5]^2.
double star_discrepancy(const std::vector<glm::dvec2>& pts);
// The smallest Euclidean distance between two of the points (O(n^2)); +infinity for n < 2.
double min_distance(const std::vector<glm::dvec2>& pts);

}  // namespace onyx
