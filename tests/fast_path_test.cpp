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
