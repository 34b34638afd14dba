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

void check_coverage(int subpixel_bits, float extent, uint32_t seed) {
  const TriangleStore store = random_primitives(subpixel_bits, extent, seed, 96, 80);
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

// A line's two slivers at once (rasterize_line, the one span per row) against rasterize_triangle
// on each: every buffer and counter, over random lines (one colour, or two: the fallback),
// random depth, stencil and blend state, a scissor or none, every tile of the frame.
TEST(FastPath, LinePairsEqualTheirSliversOneByOne) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> ux(-30.0f, 230.0f), uy(-30.0f, 180.0f), uz(-0.9f, 0.9f), u01(0.0f, 1.0f);
  uint64_t merged_fragments = 0;
  for (int trial = 0; trial < 24; ++trial) {
    HardwareConfig hw;
    hw.width = 200;
    hw.height = 150;
    hw.tile_size = trial % 3 == 0 ? 32 : 64;
    hw.depth_buffers = 1;
    hw.stencil_bits = 8;
    hw.depth_format = DepthFormat::Fixed24;
    FrameBuffers a(hw), b(hw);
    for (FrameBuffers* f : {&a, &b}) {
      f->ensure_color(0);
      f->ensure_depth(0);
      f->ensure_stencil();
    }
    for (size_t p = 0; p < a.storage_pixels(); ++p) {
      a.color8(0)[p] = b.color8(0)[p] = static_cast<uint32_t>(rng());
      a.depth(0)[p] = b.depth(0)[p] = static_cast<uint32_t>(rng()) & 0xFFFFFFu;
      a.stencil()[p] = b.stencil()[p] = static_cast<uint16_t>(rng() & 3u);
    }
    RasterSetup rs;
    rs.viewport = Rect{0, 0, hw.width, hw.height};
    rs.bounds = trial % 2 ? Rect{13, 9, 150, 120} : rs.viewport;
    rs.subpixel_bits = trial % 4 == 1 ? 4 : 8;
    rs.clip = guard_band_for(rs.viewport);
    rs.clip.nvar = 4;
    FragmentState fs;
    fs.stencil.enabled = trial % 4 != 3;
    fs.stencil.front.func = trial % 3 == 0 ? CompareFunc::Always : CompareFunc::LEqual;
    fs.stencil.front.ref = 1;
    fs.stencil.front.zpass = StencilOp::Incr;
    fs.stencil.front.zfail = trial % 2 ? StencilOp::Keep : StencilOp::Invert;
    fs.stencil.front.sfail = StencilOp::Zero;
    const CompareFunc zf[] = {CompareFunc::Always, CompareFunc::Less, CompareFunc::GEqual, CompareFunc::Never};
    fs.depth.func[0] = zf[trial % 4];
    fs.depth.write = trial % 5 == 0 ? -1 : 0;
    if (trial % 3 == 1) fs.blend.color = fs.blend.alpha = {BlendFactor::One, BlendFactor::One, BlendEquation::Add};
    fs.color_write_mask = trial % 7 == 6 ? 0x00FF00FFu : 0xFFFFFFFFu;
    const ShadeState sh;
    TriangleStore store;
    UnitCounters setup_counters;
    for (int i = 0; i < 60; ++i) {
      ClipVertex p = vertex(ux(rng) / 100.0f - 1.0f, uy(rng) / 75.0f - 1.0f, uz(rng), 1.0f);
      ClipVertex q = vertex(ux(rng) / 100.0f - 1.0f, uy(rng) / 75.0f - 1.0f, uz(rng), 1.0f);
      const bool one_colour = i % 4 != 3;
      for (int k = 0; k < 4; ++k) {
        p.var[k] = u01(rng);
        q.var[k] = one_colour ? p.var[k] : u01(rng);
      }
      setup_line(p, q, rs, store, setup_counters);
    }
    UnitCounters ca, cb;
    int pairs = 0;
    for (size_t i = 0; i + 1 < store.tris.size(); ++i) {
      if (!store.tris[i].line_first) continue;
      ++pairs;
      const SetupTriangle& t0 = store.tris[i];
      const SetupTriangle& t1 = store.tris[i + 1];
      for (int ty = 0; ty < hw.height; ty += hw.tile_size)
        for (int tx = 0; tx < hw.width; tx += hw.tile_size) {
          const Rect tile = intersect(Rect{tx, ty, hw.tile_size, hw.tile_size}, rs.viewport);
          const uint64_t before = ca.raster_fragments;
          rasterize_line(t0, store.planes.data(), t1, store.planes.data(), fs, sh, rs.subpixel_bits, tile, a, ca);
          merged_fragments += ca.raster_fragments - before;
          rasterize_triangle(t0, store.planes.data(), fs, sh, rs.subpixel_bits, tile, b, cb);
          rasterize_triangle(t1, store.planes.data(), fs, sh, rs.subpixel_bits, tile, b, cb);
        }
    }
    ASSERT_GT(pairs, 20);
    ASSERT_TRUE(ca == cb) << "trial " << trial;
    for (size_t p = 0; p < a.storage_pixels(); ++p) {
      ASSERT_EQ(a.color8(0)[p], b.color8(0)[p]) << "trial " << trial << " pixel " << p;
      ASSERT_EQ(a.depth(0)[p], b.depth(0)[p]) << "trial " << trial << " pixel " << p;
      ASSERT_EQ(a.stencil()[p], b.stencil()[p]) << "trial " << trial << " pixel " << p;
    }
  }
  EXPECT_GT(merged_fragments, 10000u);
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
