// Weighted blended OIT with uniform weights (techniques/wboit.hpp): exact (to float rounding)
// for one layer and for layers of one colour; for several layers its error against the exact
// sorted composite is measured and stays within the bound derived in the header,
//   |error| <= (1 - R) TV(u, v) (max C - min C)   per channel,
// which it meets with equality where two layers overlap; two geometry passes and a host resolve
// (one draw_pixels); refuses RGBA8; the same bits for every tile size and thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "pipeline/context.hpp"
#include "techniques/wboit.hpp"
#include "tests/support/layers.hpp"

namespace onyx {
namespace {

using test::kLayersH;
using test::kLayersW;
using test::Layers;
using test::Quad;

// Float rounding of the passes and the resolve: a few float operations per layer on values
// in [0, n], each off by at most 2^-24 relative; 1e-5 covers n <= 8 with room.
constexpr double kFloatSlack = 1e-5;

HardwareConfig wboit_hw(int tile = 16, int threads = 2) { return test::layers_hw(1, tile, threads); }

using Outcome = test::LayersOutcome;

Outcome run(const Layers& s, const HardwareConfig& hw, TransparencyOptions opt = {}) {
  opt.method = TransparencyMethod::Wboit;
  return test::render_layers(s, hw, render_wboit, opt);
}

// The header's bound at one pixel, per colour channel: (1 - R) TV(u, v) (max C - min C), with
// u_i = a_i / sum(a) (uniform weights) and v_i = a_i T_i / (1 - R) (the exact composite).
std::array<double, 3> error_bound(const test::PixelLayers& p) {
  std::array<double, 3> b{0, 0, 0};
  const size_t n = p.transparent.size();
  if (n == 0) return b;
  double sum_a = 0, t = 1;
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i) {
    const double a = p.transparent[i]->color.a;
    sum_a += a;
    v[i] = a * t;
    t *= 1 - a;
  }
  const double cover = 1 - t;
  double tv = 0;
  for (size_t i = 0; i < n; ++i) tv += std::abs(p.transparent[i]->color.a / sum_a - v[i] / cover);
  tv /= 2;
  for (int ch = 0; ch < 3; ++ch) {
    double lo = 1, hi = 0;
    for (const Quad* q : p.transparent) {
      lo = std::min(lo, static_cast<double>(q->color[ch]));
      hi = std::max(hi, static_cast<double>(q->color[ch]));
    }
    b[ch] = cover * tv * (hi - lo);
  }
  return b;
}

struct Measure {
  double worst = 0;          // largest |error| over pixels and colour channels
  double worst_excess = -1;  // largest |error| - bound (must be <= slack)
  double worst_two_gap = 0;  // largest | |error| - bound | where exactly two layers overlap
  int two_layer_pixels = 0;
};
Measure measure(const ColorImage& img, const Layers& s) {
  Measure m;
  for (int y = 0; y < kLayersH; ++y)
    for (int x = 0; x < kLayersW; ++x) {
      const test::PixelLayers p = test::pixel_layers(s, x, y);
      const auto ref = test::exact_composite(p);
      const auto bound = error_bound(p);
      const size_t i = static_cast<size_t>(y) * kLayersW + x;
      const bool two = p.transparent.size() == 2;
      m.two_layer_pixels += two;
      for (int ch = 0; ch < 3; ++ch) {
        const double e = std::abs(static_cast<double>(img.rgba32f[4 * i + ch]) - ref[ch]);
        m.worst = std::max(m.worst, e);
        m.worst_excess = std::max(m.worst_excess, e - bound[ch]);
        if (two) m.worst_two_gap = std::max(m.worst_two_gap, std::abs(e - bound[ch]));
      }
      // Alpha: O.a R + (1 - R) is exact (no weights in it).
      EXPECT_NEAR(img.rgba32f[4 * i + 3], ref[3], kFloatSlack) << x << "," << y;
    }
  return m;
}

TEST(Wboit, OneLayerIsExact) {
  const Layers s = test::make_layers(1);
  const Outcome r = run(s, wboit_hw());
  EXPECT_EQ(r.result.method, TransparencyMethod::Wboit);
  EXPECT_EQ(r.result.iterations, 1);
  EXPECT_EQ(r.result.layers, 1);
  EXPECT_TRUE(r.result.complete);
  const Measure m = measure(r.image, s);
  EXPECT_LE(m.worst, 1e-6);
}

TEST(Wboit, LayersOfOneColourAreExact) {
  Layers s = test::make_layers(5);
  for (Quad& q : s.transparent) q.color = glm::vec4(0.6f, 0.3f, 0.9f, q.color.a);
  const Measure m = measure(run(s, wboit_hw()).image, s);
  EXPECT_LE(m.worst, kFloatSlack);
}

class WboitLayers : public ::testing::TestWithParam<int> {};

TEST_P(WboitLayers, ErrorStaysWithinTheDerivedBound) {
  const int k = GetParam();
  const Layers s = test::make_layers(k);
  const Outcome r = run(s, wboit_hw());
  const Measure m = measure(r.image, s);
  std::printf("wboit, %d layers: largest error %.4f (%.1f of 255), bound exceeded by at most %.2g\n", k, m.worst,
              m.worst * 255.0, m.worst_excess);
  EXPECT_LE(m.worst_excess, kFloatSlack);
  EXPECT_GT(m.worst, 100 * kFloatSlack);  // it is an approximation: far above float rounding
  ASSERT_GT(m.two_layer_pixels, 20);
  EXPECT_LE(m.worst_two_gap, kFloatSlack);  // two layers: the bound is the error
}

INSTANTIATE_TEST_SUITE_P(Layers, WboitLayers, ::testing::Values(2, 3, 5, 8));

// Uniform weights cannot tell which of two layers is in front: swapping their depths leaves the
// image unchanged (the exact composite changes).
TEST(Wboit, TheOrderOfTwoLayersIsLost) {
  Layers a = test::make_layers(0), b = test::make_layers(0);
  a.transparent = {{4, 4, 30, 30, -3.0f, {0.9f, 0.1f, 0.1f, 0.6f}}, {10, 10, 36, 36, -5.0f, {0.1f, 0.1f, 0.9f, 0.6f}}};
  b.transparent = a.transparent;
  std::swap(b.transparent[0].z, b.transparent[1].z);
  const ColorImage ia = run(a, wboit_hw()).image, ib = run(b, wboit_hw()).image;
  EXPECT_EQ(ia.rgba32f, ib.rgba32f);
  const size_t i = static_cast<size_t>(20) * kLayersW + 20;  // both layers
  const auto ra = test::exact_composite(test::pixel_layers(a, 20, 20));
  const auto rb = test::exact_composite(test::pixel_layers(b, 20, 20));
  EXPECT_GT(std::abs(ra[0] - rb[0]), 0.1);
  // Equal opacities a = 0.6: the error is a^2 / 2 |C_1 - C_2| = 0.18 * 0.8 in red and blue.
  EXPECT_NEAR(std::abs(ia.rgba32f[4 * i] - ra[0]), 0.18 * 0.8, kFloatSlack);
}

TEST(Wboit, TwoGeometryPassesAndAHostResolve) {
  const Layers s = test::make_layers(4);
  const Outcome r = run(s, wboit_hw());
  const FrameStats& st = r.stats;
  EXPECT_EQ(st.pass_count(PassKind::Transparency), 2);
  EXPECT_EQ(st.pass_count(PassKind::Composite), 1);
  EXPECT_EQ(st.total.fullscreen_draw_pixels_ops, 1u);
  EXPECT_EQ(st.total.fullscreen_draw_pixels_pixels, static_cast<uint64_t>(kLayersW) * kLayersH);
  EXPECT_EQ(st.total.geometry_triangles_in, 2u * (2 + 4 * 2));  // opaque once, transparent twice
  ASSERT_EQ(r.result.drawn.size(), 1u);
  uint64_t accumulated = 0;
  for (const PassRecord& p : st.passes)
    if (p.label == "wboit accumulate") accumulated = p.counters.occlusion_passed;
  EXPECT_EQ(r.result.drawn[0], accumulated);
  EXPECT_GT(accumulated, 0u);
}

TEST(Wboit, StartsFromAGivenOpaqueImage) {
  const Layers s = test::make_layers(3);
  const Outcome drawn = run(s, wboit_hw());
  HardwareConfig hw = wboit_hw();
  hw.depth_buffers = 2;
  Context ctx(hw);
  const TransparentScene scene = test::draw_opaque_first(ctx, s, 1);
  TransparencyOptions opt;
  opt.opaque_zbuffer = 1;
  render_wboit(ctx, scene, opt);
  EXPECT_EQ(ctx.read_color(0).rgba32f, drawn.image.rgba32f);
}

TEST(Wboit, SameBitsForEveryTileSizeAndThreadCount) {
  const Layers s = test::make_layers(6);
  const Outcome ref = run(s, wboit_hw(64, 1));
  for (int tile : {8, 16, 40, 256})
    for (int threads : {1, 2, 3}) {
      const Outcome r = run(s, wboit_hw(tile, threads));
      EXPECT_EQ(r.image.rgba32f, ref.image.rgba32f) << "tile " << tile << " threads " << threads;
      EXPECT_EQ(r.result.drawn, ref.result.drawn);
    }
}

TEST(Wboit, RefusesRgba8) {
  HardwareConfig hw = wboit_hw();
  hw.color_format = ColorFormat::RGBA8;
  Context ctx(hw);
  const Layers s = test::make_layers(2);
  try {
    render_wboit(ctx, test::scene_of(s), {});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("weighted blended OIT"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--hw color_format=rgba32f"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace onyx
