// Fast paths proven equal to the reference (DESIGN.md rule 3): the row-interval coverage solver
// against the per-pixel edge test, on random triangles of every size and orientation.
#include <gtest/gtest.h>

#include <random>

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

}  // namespace
}  // namespace onyx
