// Fast paths proven equal to the reference (DESIGN.md rule 3): the row-interval coverage solver
// against the per-pixel edge test, on random triangles of every size and orientation; the direct
// blend formulas and the rounding helpers against their definitions.
#include <gtest/gtest.h>

#include <random>

#include <cmath>

#include "framebuffer/fragment_ops.hpp"
#include "framebuffer/units.hpp"
#include "raster/rasterize.hpp"
#include "raster/setup.hpp"

namespace onyx {
namespace {

ClipVertex vertex(float x, float y, float z, float w) {
  ClipVertex v{};
  v.pos[0] = x * w;
  v.pos[1] = y * w;
  v.pos[2] = z * w;
  v.pos[3] = w;
  for (int k = 0; k < 4; ++k) v.var[k] = 1.0f;
  return v;
}

void check_coverage(int subpixel_bits, float extent, uint32_t seed) {
  RasterSetup rs;
  rs.viewport = Rect{0, 0, 96, 80};
  rs.bounds = rs.viewport;
  rs.subpixel_bits = subpixel_bits;
  rs.clip = guard_band_for(rs.viewport);
  rs.clip.nvar = 4;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-extent, extent), w(0.5f, 3.0f);
  TriangleStore store;
  UnitCounters c;
  for (int i = 0; i < 400; ++i)
    setup_triangle(vertex(pos(rng), pos(rng), 0.1f, w(rng)), vertex(pos(rng), pos(rng), 0.2f, w(rng)),
                   vertex(pos(rng), pos(rng), 0.3f, w(rng)), rs, store, c);
  ASSERT_GT(store.tris.size(), 100u);
  const int64_t half = (int64_t{1} << subpixel_bits) >> 1;
  uint64_t pixels = 0;
  for (const SetupTriangle& t : store.tris) {
    const int64_t sx0 = (int64_t{t.x0} << subpixel_bits) + half;
    for (int y = t.y0; y < t.y1; ++y) {
      const int64_t sy = (int64_t{y} << subpixel_bits) + half;
      int lo = 0, hi = t.x1 - t.x0;
      const bool any = covered_interval(t, sx0, sy, subpixel_bits, lo, hi);
      for (int x = t.x0; x < t.x1; ++x) {
        const bool fast = any && x - t.x0 >= lo && x - t.x0 < hi;
        ASSERT_EQ(fast, covers_pixel(t, x, y, subpixel_bits)) << "pixel " << x << "," << y;
        pixels += fast;
      }
    }
  }
  EXPECT_GT(pixels, 0u);
}

TEST(FastPath, CoveredIntervalEqualsPerPixelTest) {
  for (int bits : {4, 6, 8})
    for (float extent : {0.05f, 0.3f, 1.5f, 300.0f})
      for (uint32_t seed : {1u, 2u, 3u}) check_coverage(bits, extent, seed);
}

// Triangles of every size and shape, and one-pixel lines (two slivers each), set up in a
// viewport of w x h.
TriangleStore random_primitives(int subpixel_bits, float extent, uint32_t seed, int w, int h) {
  RasterSetup rs;
  rs.viewport = Rect{0, 0, w, h};
  rs.bounds = rs.viewport;
  rs.subpixel_bits = subpixel_bits;
  rs.clip = guard_band_for(rs.viewport);
  rs.clip.nvar = 4;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-extent, extent), wv(0.5f, 3.0f);
  TriangleStore store;
  UnitCounters c;
  for (int i = 0; i < 300; ++i) {
    setup_triangle(vertex(pos(rng), pos(rng), 0.1f, wv(rng)), vertex(pos(rng), pos(rng), 0.2f, wv(rng)),
                   vertex(pos(rng), pos(rng), 0.3f, wv(rng)), rs, store, c);
    setup_line(vertex(pos(rng), pos(rng), 0.1f, 1.0f), vertex(pos(rng), pos(rng), 0.2f, 1.0f), rs, store, c);
  }
  return store;
}

// The stepped row intervals against the per-row solver, over windows of every placement (inside
// the triangle's box, across its edges, beyond it) and every tile width.
TEST(FastPath, CoveredRowsEqualCoveredInterval) {
  std::mt19937 rng(11);
  uint64_t rows_covered = 0, rows_checked = 0;
  for (int bits : {4, 6, 8})
    for (float extent : {0.05f, 0.4f, 1.5f, 40.0f})
      for (uint32_t seed : {1u, 2u}) {
        const TriangleStore store = random_primitives(bits, extent, seed, 300, 260);
        ASSERT_GT(store.tris.size(), 200u);
        const int64_t half = (int64_t{1} << bits) >> 1;
        for (const SetupTriangle& t : store.tris) {
          const int width = std::uniform_int_distribution<int>(1, HardwareConfig::kMaxTileSize)(rng);
          const int rows = std::uniform_int_distribution<int>(1, HardwareConfig::kMaxTileSize)(rng);
          const int x0 = std::uniform_int_distribution<int>(t.x0 - width, t.x1)(rng);
          const int y0 = std::uniform_int_distribution<int>(t.y0 - rows, t.y1)(rng);
          int16_t lo[HardwareConfig::kMaxTileSize], hi[HardwareConfig::kMaxTileSize];
          int r0 = -1, r1 = -1;
          const bool some = covered_rows(t, x0, width, y0, rows, bits, lo, hi, r0, r1);
          ASSERT_LE(0, r0);
          ASSERT_LE(r1, rows);
          const int64_t sx0 = (int64_t{x0} << bits) + half;
          bool any_row = false;
          for (int r = 0; r < rows; ++r) {
            int l = 0, h = width;
            const bool any = covered_interval(t, sx0, (int64_t{y0 + r} << bits) + half, bits, l, h);
            any_row = any_row || any;
            ++rows_checked;
            if (r < r0 || r >= r1) {
              ASSERT_FALSE(any) << "row " << r << " outside [" << r0 << ", " << r1 << ")";
              continue;
            }
            if (!any) {
              ASSERT_EQ(lo[r], 0) << "row " << r;
              ASSERT_EQ(hi[r], 0) << "row " << r;
              continue;
            }
            ++rows_covered;
            ASSERT_EQ(lo[r], l) << "row " << r;
            ASSERT_EQ(hi[r], h) << "row " << r;
          }
          ASSERT_EQ(some, any_row);
        }
      }
  EXPECT_GT(rows_covered, rows_checked / 50);
}

// The binner's and rasterizer's rectangle test against every pixel of the rectangle: Outside
// covers none, Inside all; and Outside exactly when some edge is negative at all four corners.
TEST(FastPath, RectCoverageAgreesWithThePixels) {
  std::mt19937 rng(12);
  int outside = 0, inside = 0, partial = 0;
  for (int bits : {4, 8})
    for (float extent : {0.05f, 0.4f, 1.5f})
      for (uint32_t seed : {3u, 4u}) {
        const TriangleStore store = random_primitives(bits, extent, seed, 120, 100);
        const int64_t half = (int64_t{1} << bits) >> 1;
        for (const SetupTriangle& t : store.tris) {
          const int x0 = std::uniform_int_distribution<int>(t.x0, t.x1 - 1)(rng);
          const int y0 = std::uniform_int_distribution<int>(t.y0, t.y1 - 1)(rng);
          const int x1 = std::uniform_int_distribution<int>(x0 + 1, t.x1)(rng);
          const int y1 = std::uniform_int_distribution<int>(y0 + 1, t.y1)(rng);
          const RectCoverage cover = rect_coverage(t, x0, y0, x1, y1, bits);
          bool corners_reject = false;
          for (int k = 0; k < 3; ++k) {
            bool all_negative = true;
            for (int cx : {x0, x1 - 1})
              for (int cy : {y0, y1 - 1})
                all_negative =
                    all_negative &&
                    t.ea[k] * ((int64_t{cx} << bits) + half) + t.eb[k] * ((int64_t{cy} << bits) + half) + t.ec[k] < 0;
            corners_reject = corners_reject || all_negative;
          }
          ASSERT_EQ(cover == RectCoverage::Outside, corners_reject);
          int covered = 0;
          for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) covered += covers_pixel(t, x, y, bits);
          if (cover == RectCoverage::Outside) {
            ASSERT_EQ(covered, 0);
          }
          if (cover == RectCoverage::Inside) {
            ASSERT_EQ(covered, (x1 - x0) * (y1 - y0));
          }
          outside += cover == RectCoverage::Outside;
          inside += cover == RectCoverage::Inside;
          partial += cover == RectCoverage::Partial;
        }
      }
  EXPECT_GT(outside, 0);
  EXPECT_GT(inside, 0);
  EXPECT_GT(partial, 0);
}

// The SIMD depth/stencil stage against its reference, on every instruction set: simd_test.cpp.

TEST(FastPath, DirectBlendModesEqualTheGeneralRule) {
  BlendState add, over;
  add.color = add.alpha = {BlendFactor::One, BlendFactor::One, BlendEquation::Add};
  over.color = over.alpha = {BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha, BlendEquation::Add};
  ASSERT_EQ(blend8_mode(add), Blend8Mode::Additive);
  ASSERT_EQ(blend8_mode(over), Blend8Mode::SrcAlphaOver);
  ASSERT_EQ(blend8_mode(BlendState{}), Blend8Mode::Replace);
  for (uint32_t sa = 0; sa < 256; ++sa)
    for (uint32_t v = 0; v < 256; ++v)
      for (uint32_t d : {0u, 1u, 77u, 128u, 254u, 255u}) {
        // Vary every channel: source (v, 255 - v, v ^ 0x5A, sa), destination (d, v, 255 - d, v).
        const uint32_t src = pack8({v, 255 - v, v ^ 0x5Au, sa});
        const uint32_t dst = pack8({d, v, 255 - d, v});
        ASSERT_EQ(blend8_additive(src, dst), blend8(add, src, dst));
        ASSERT_EQ(blend8_over(src, dst), blend8(over, src, dst));
      }
}

TEST(FastPath, RoundHalfAwayEqualsLlround) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-70000.0, 70000.0);
  for (int i = 0; i < 200000; ++i) {
    const double x = u(rng);
    ASSERT_EQ(round_half_away(x), std::llround(x)) << x;
  }
  for (double x : {0.5, -0.5, 1.5, -1.5, 2.5, 0.49999999999999994, -0.49999999999999994, 32766.5, -32767.5,
                   4503599627370495.5, 0.0, -0.0})
    EXPECT_EQ(round_half_away(x), std::llround(x)) << x;
}

TEST(FastPath, Unorm8AndDepthQuantizerFollowTheirFloorDefinitions) {
  for (int i = 0; i <= 100000; ++i) {
    const float v = static_cast<float>(i) / 100000.0f;
    ASSERT_EQ(unorm8(v), static_cast<uint8_t>(std::floor(static_cast<double>(v) * 255.0 + 0.5))) << v;
  }
  const DepthQuantizer q24(DepthFormat::Fixed24), q32(DepthFormat::Fixed32);
  for (int i = 0; i <= 100000; ++i) {
    const double z = static_cast<double>(i) / 100000.0;
    ASSERT_EQ(q24(z), static_cast<uint32_t>(std::floor(z * 16777215.0 + 0.5)));
    ASSERT_EQ(q32(z), static_cast<uint32_t>(std::floor(z * 4294967295.0 + 0.5)));
  }
}

}  // namespace
}  // namespace onyx
