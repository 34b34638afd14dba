// Numerical stability at the extremes (docs/stability.md, bench/studies/stability_lib.hpp): small instances
// of onyx_stability's sweeps, each asserting the bound the document states.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "bench/studies/stability_lib.hpp"
#include "techniques/specular.hpp"

namespace onyx {
namespace {

// ---- 1. depth ------------------------------------------------------------------------------

TEST(StabilityDepth, AnalyticDepthAndSteps) {
  EXPECT_DOUBLE_EQ(window_depth(1.0, 1.0, 100.0), 0.0);
  EXPECT_DOUBLE_EQ(window_depth(100.0, 1.0, 100.0), 1.0);
  // d z / d d = f n / ((f - n) d^2), against a central difference.
  const double d = 7.0, h = 1e-4;
  EXPECT_NEAR(window_depth_slope(d, 1.0, 100.0),
              (window_depth(d + h, 1.0, 100.0) - window_depth(d - h, 1.0, 100.0)) / (2 * h), 1e-9);
  EXPECT_DOUBLE_EQ(depth_format_step(DepthFormat::Fixed24, 0.5), 1.0 / 16777215.0);
  EXPECT_DOUBLE_EQ(depth_format_step(DepthFormat::Float32, 0.75), std::ldexp(1.0, -24));
  EXPECT_DOUBLE_EQ(depth_format_step(DepthFormat::Float32, 0.3), std::ldexp(1.0, -25));
  // One step at the separation it returns (exact arithmetic).
  const double s = depth_separation_for_step(500.0, 1.0, 1000.0, 1e-5, false);
  EXPECT_NEAR(window_depth(500.0 + s, 1.0, 1000.0) - window_depth(500.0, 1.0, 1000.0), 1e-5, 1e-12);
  // Float clip coordinates halve the rate at half the far distance.
  EXPECT_GT(depth_separation_for_step(500.0, 1.0, 1000.0, 1e-5, true), 2.0 * s);
  EXPECT_TRUE(std::isinf(depth_separation_for_step(500.0, 0.01, 1000.0, 1.0 / 65535.0, false)));
}

// Every format at three ratios: the measured separation lies between the format's one step
// (nothing orders closer planes at every alignment) and the documented bound.
TEST(StabilityDepth, SeparationBetweenOneStepAndTheBound) {
  for (DepthFormat f : {DepthFormat::Fixed16, DepthFormat::Fixed24, DepthFormat::Fixed32, DepthFormat::Float32})
    for (double ratio : {1e-1, 1e-3, 1e-5}) {
      SCOPED_TRACE(std::string(to_string(f)) + " ratio " + std::to_string(ratio));
      const DepthResolution r = measure_depth_resolution(f, ratio);
      if (std::isinf(r.bound())) continue;
      ASSERT_FALSE(std::isinf(r.resolved));
      EXPECT_LE(r.resolved, r.bound());
      EXPECT_GE(r.resolved, 0.9 * r.format_bound);
      EXPECT_GE(r.resolved, r.position_bound);  // a float distance apart at least
      EXPECT_LE(r.half, r.resolved);
    }
}

// fixed32 gains nothing like its 256 times finer step over fixed24 once the float clip
// coordinates limit it (1 - d / f of the rate within a binade); float32 is fixed24 at z near 1.
TEST(StabilityDepth, FloatClipCoordinatesLimitFixed32AndFloat32) {
  const DepthResolution f24 = measure_depth_resolution(DepthFormat::Fixed24, 1e-3);
  const DepthResolution f32 = measure_depth_resolution(DepthFormat::Fixed32, 1e-3);
  const DepthResolution fl = measure_depth_resolution(DepthFormat::Float32, 1e-3);
  EXPECT_GE(f32.resolved, 1.5 * f32.format_bound);
  EXPECT_NEAR(fl.resolved / f24.resolved, 1.0, 0.1);
}

// Reversed Z (float32, depth_range(1, 0), GEQUAL): the float's fine steps at the far end, and
// the viewport transform in double keeps 1 / d exact, so only the float spacing of the distances
// limits it, down to 1e-7.
TEST(StabilityDepth, ReversedFloatDepthIsLimitedOnlyByThePositions) {
  DepthResolutionOptions o;
  o.reversed = true;
  for (double ratio : {1e-1, 1e-4, 1e-7}) {
    SCOPED_TRACE("ratio " + std::to_string(ratio));
    const DepthResolution r = measure_depth_resolution(DepthFormat::Float32, ratio, o);
    EXPECT_LE(r.resolved, r.bound());
    EXPECT_LE(r.resolved, 4.0 * r.position_bound);
  }
}

// Where it breaks: at 1e-6 no separation in the back half of the range orders two planes in
// 16 bits, and the picture shows the floor through the lifted plane (z-fighting).
TEST(StabilityDepth, Fixed16BreaksAtSmallRatios) {
  const DepthResolution r = measure_depth_resolution(DepthFormat::Fixed16, 1e-6);
  EXPECT_TRUE(std::isinf(r.bound()));
  EXPECT_TRUE(std::isinf(r.resolved));
  auto red = [](const ColorImage& img) {
    int n = 0;
    for (size_t i = 0; i < img.rgba8.size(); i += 4) n += img.rgba8[i] > 200 && img.rgba8[i + 1] < 60;
    return n;
  };
  EXPECT_GT(red(render_zfight(DepthFormat::Fixed16, 1e-5, 1000.0, 0.01, 80, 40)), 40);
  EXPECT_EQ(red(render_zfight(DepthFormat::Fixed24, 1e-3, 1000.0, 0.01, 80, 40)), 0);
}

// ---- 2. subpixel -----------------------------------------------------------------------------

TEST(StabilitySubpixel, EdgeShiftWithinTheSnappingBound) {
  SubpixelOptions o;
  o.triangles = 120;
  o.slivers = 60;
  for (int bits : {4, 6, 8}) {
    SCOPED_TRACE("S=" + std::to_string(bits));
    const SubpixelResult r = measure_subpixel(bits, o);
    const double unit = std::ldexp(1.0, -bits);
    EXPECT_DOUBLE_EQ(r.vertex_bound, unit / 2);
    EXPECT_LE(r.max_shift, r.edge_bound);
    EXPECT_LE(r.max_shift_axis, r.vertex_bound);
    EXPECT_GT(r.max_shift, 0.3 * unit);  // snapping really moves edges by that much
    EXPECT_GT(r.changed, 0u);
    // Every changed centre is within edge_bound of the boundary: a sliver's count errs on
    // average by at most the centres in that band, 4 L edge_bound, over its area L w.
    for (size_t i = 0; i < r.widths.size(); ++i) EXPECT_LE(r.coverage_mean[i], 4.0 * r.edge_bound / r.widths[i]);
  }
}

// ---- 3. offset -------------------------------------------------------------------------------

TEST(StabilityOffset, EdgeJitterWithinUlpsOfTheOffset) {
  const OffsetResult origin = measure_offset(0.0);
  EXPECT_EQ(origin.changed, 0u);
  EXPECT_EQ(origin.max_depth, 0.0);
  for (double off : {1e3, 1e5, 1e6, 1e7}) {
    SCOPED_TRACE("offset " + std::to_string(off));
    const OffsetResult r = measure_offset(off);
    EXPECT_LE(r.max_edge_shift, r.bound());
  }
  EXPECT_FALSE(measure_offset(1e5).broken());
  EXPECT_TRUE(measure_offset(1e6).broken());
}

// ---- 4. grazing ------------------------------------------------------------------------------

TEST(StabilityGrazing, RedrawsMatchAndTheGridIsWatertight) {
  for (double a : {60.0, 89.0, 89.8}) {
    SCOPED_TRACE("angle " + std::to_string(a));
    const GrazingResult r = measure_grazing(a);
    ASSERT_GT(r.covered, 0u);
    EXPECT_EQ(r.same, 1.0);
    EXPECT_EQ(r.rotated, 1.0);
    EXPECT_EQ(r.grid_twice, 0u);
    EXPECT_EQ(r.grid_holes, 0u);
    EXPECT_LE(std::llabs(static_cast<long long>(r.covered) - static_cast<long long>(r.exact)), 2);
    EXPECT_LE(r.max_depth_diff, r.depth_bound);
  }
  // Another tessellation of the same plane does not match at 24 bits at grazing angles.
  EXPECT_LT(measure_grazing(89.0).other_diagonal, 0.5);
}

// ---- 5. refraction ---------------------------------------------------------------------------

TEST(StabilityRefraction, ErrorGrowsAndTheModeSwitchesAtTheCriticalAngle) {
  CriticalOptions o;
  o.size = 40;
  o.offsets_degrees = {-30, -10, -3, -1, 1, 10};
  const std::vector<CriticalPoint> p = measure_critical(o);
  ASSERT_EQ(p.size(), 6u);
  EXPECT_NEAR(p[0].critical, std::asin(1.0 / 1.5) * 180.0 / 3.14159265358979323846, 1e-12);
  // Half the image's diagonal: no pixel sees the face on the other side of the critical angle
  // beyond it.
  const double half_diagonal = std::atan(std::sqrt(2.0) * std::tan(o.fov_degrees / 2 * 3.14159265358979323846 / 180));
  for (const CriticalPoint& c : p) {
    const bool far = std::fabs(c.angle - c.critical) > half_diagonal * 180.0 / 3.14159265358979323846;
    for (const auto& k : c.combos) {
      SCOPED_TRACE(k.label + " at " + std::to_string(c.angle));
      if (far) {
        EXPECT_EQ(k.mismatched, 0u);
      } else {
        EXPECT_GT(k.mismatched, 0u);
      }
      if (c.angle > c.critical) {
        EXPECT_LT(k.max, 1e-6);  // wholly reflective: the mirror image is exact
      }
    }
  }
  // The tangent law's error grows towards the critical angle.
  EXPECT_GT(p[1].combos[0].rms, 10.0 * p[0].combos[0].rms);
  EXPECT_GT(p[3].combos[0].rms, p[1].combos[0].rms);
}

// ---- 6. stencil ------------------------------------------------------------------------------

TEST(StabilityStencil, TheBudgetTable) {
  const StencilBudget b8 = stencil_budget(8);
  EXPECT_EQ(b8.specular_depth, kMaxSpecularDepth);
  EXPECT_EQ(b8.shad_zero, 192u);
  EXPECT_EQ(b8.shad_min, 128u);
  EXPECT_EQ(b8.shadow_complexity, 63);
  const StencilBudget b2 = stencil_budget(2);
  EXPECT_EQ(b2.specular_depth, 3);
  EXPECT_EQ(b2.shadowed_depth, 1);
  EXPECT_EQ(b2.shadow_complexity, 0);
  for (int bits = 2; bits <= 16; ++bits) EXPECT_EQ(stencil_budget(bits).shadow_complexity, (1 << (bits - 2)) - 1);
}

TEST(StabilityStencil, TheTechniquesAcceptExactlyTheBudget) {
  for (int bits = 1; bits <= 5; ++bits) {
    SCOPED_TRACE("stencil_bits=" + std::to_string(bits));
    const StencilBudget b = stencil_budget(bits);
    const StencilCheck c = check_stencil_budget(bits, b.shadow_complexity + 1);
    EXPECT_EQ(c.specular_depth, b.specular_depth);
    EXPECT_EQ(c.shadowed_depth, b.shadowed_depth);
    EXPECT_EQ(c.shadow_complexity, b.shadow_complexity);
    EXPECT_TRUE(c.deepest_level_drawn);
  }
}

// ---- 7. accum --------------------------------------------------------------------------------

TEST(StabilityAccum, Int16LosesWhereValueOverNRoundsAway) {
  for (int n : {1, 16, 128, 129, 512, 1024}) {
    SCOPED_TRACE("N=" + std::to_string(n));
    const AccumResult c = measure_accum(AccumFormat::Int16, AccumPattern::Constant, n);
    EXPECT_LE(c.max_value_error, c.value_bound);
    EXPECT_LE(c.max_return_error, 0.5 + c.value_bound);
    // N constant images of level c: each adds llround(c 32767 / (255 N)), off by up to 1/2, N
    // times: the returned level is exact while N / 2 x 255 / 32767 < 1/2 (N <= 128).
    if (n <= 128) {
      EXPECT_EQ(c.misrounded, 0u);
    } else {
      EXPECT_GT(c.misrounded, 0u);
    }
    // Level c is lost (returned 0) iff c 32767 / (255 N) < 1/2.
    uint64_t lost = 0;
    for (int level = 1; level < 256; ++level) lost += level * 32767.0 / (255.0 * n) < 0.5;
    EXPECT_EQ(c.lost, lost);
    const AccumResult r = measure_accum(AccumFormat::Int16, AccumPattern::Ramp, n);
    EXPECT_LE(r.max_value_error, r.value_bound);
  }
  EXPECT_EQ(measure_accum(AccumFormat::Int16, AccumPattern::Constant, 1024).lost, 3u);
}

TEST(StabilityAccum, Float32HoldsTheMeanOf1024Images) {
  for (AccumPattern p : {AccumPattern::Constant, AccumPattern::Ramp})
    for (int n : {3, 100, 1024}) {
      const AccumResult r = measure_accum(AccumFormat::Float32, p, n);
      EXPECT_LE(r.max_value_error, r.value_bound);
      EXPECT_EQ(r.misrounded, 0u);
      EXPECT_EQ(r.lost, 0u);
    }
}

// ---- 8. equal --------------------------------------------------------------------------------

TEST(StabilityEqual, SameAndRotatedRedrawsHitEveryPixelAtEveryAspect) {
  EqualOptions o;
  o.quads = 12;
  for (double aspect : {1e-1, 1e-2, 1e-3, 1e-4}) {
    SCOPED_TRACE("aspect " + std::to_string(aspect));
    const EqualResult r = measure_equal(aspect, o);
    ASSERT_GT(r.written, 0u);
    EXPECT_EQ(r.same, 1.0);
    EXPECT_EQ(r.rotated, 1.0);
    EXPECT_LE(r.max_depth_diff, r.depth_bound);
    EXPECT_LT(r.other_diagonal, 0.9);  // another tessellation is not the same depth at 24 bits
  }
}

TEST(StabilityEqual, TheOtherDiagonalMatchesMoreOftenInFewerBits) {
  EqualOptions o;
  o.quads = 12;
  o.format = DepthFormat::Fixed16;
  const EqualResult f16 = measure_equal(1e-2, o);
  o.format = DepthFormat::Fixed32;
  const EqualResult f32 = measure_equal(1e-2, o);
  EXPECT_LE(f16.max_depth_diff, f16.depth_bound);
  EXPECT_LE(f32.max_depth_diff, f32.depth_bound);
  EXPECT_GT(f16.other_diagonal, 0.9);
  EXPECT_LT(f32.other_diagonal, 0.5);
}

}  // namespace
}  // namespace onyx
