// Dual depth peeling (techniques/dual_peel.hpp): over k staggered layers it runs ceil(k/2)
// iterations that peel and one that finds nothing, peels k depth layers, and equals the exact
// sorted composite within 1 LSB per channel at 8 bits; fragments of equal depth follow the rule
// of transparency.hpp (and a pixel whose interval holds one depth is blended once); it starts
// from a given opaque image and keeps its Z buffer; it refuses hardware it cannot run on; its
// bits do not depend on tiles or threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "pipeline/context.hpp"
#include "techniques/dual_peel.hpp"
#include "tests/support/errors.hpp"
#include "tests/support/layers.hpp"

namespace onyx {
namespace {

using test::expect_error;
using test::kLayersH;
using test::kLayersW;
using test::Layers;
using test::Quad;

HardwareConfig dual_hw(int tile = 16, int threads = 2) { return test::layers_hw(3, tile, threads); }

using Outcome = test::LayersOutcome;

Outcome run(const Layers& s, const HardwareConfig& hw, TransparencyOptions opt = {}) {
  opt.method = TransparencyMethod::DualPeel;
  return test::render_layers(s, hw, render_dual_peel, opt);
}

// The largest difference, in 8-bit steps, between the image and the exact composite under the
// rule (or under the wrong rule for equal depths), and how many channels differ by more than 1.
struct Diff {
  int worst = 0;
  int over_one = 0;
};
Diff compare(const ColorImage& img, const Layers& s, bool higher_over_lower = true) {
  Diff d;
  for (int y = 0; y < kLayersH; ++y)
    for (int x = 0; x < kLayersW; ++x) {
      const auto ref = test::exact_composite(test::pixel_layers(s, x, y, higher_over_lower));
      const size_t i = static_cast<size_t>(y) * kLayersW + x;
      for (int ch = 0; ch < 4; ++ch) {
        const int e = std::abs(test::to8(img.rgba32f[4 * i + ch]) - test::to8(ref[ch]));
        d.worst = std::max(d.worst, e);
        d.over_one += e > 1;
      }
    }
  return d;
}

class DualPeel : public ::testing::TestWithParam<int> {};

TEST_P(DualPeel, PeelsTwoLayersPerIterationAndEqualsTheSortedComposite) {
  const int k = GetParam();
  const Layers s = test::make_layers(k);
  const Outcome r = run(s, dual_hw());
  EXPECT_EQ(r.result.method, TransparencyMethod::DualPeel);
  EXPECT_EQ(r.result.iterations, (k + 1) / 2 + 1);
  EXPECT_EQ(r.result.layers, k);
  ASSERT_EQ(r.result.drawn.size(), static_cast<size_t>(r.result.iterations));
  EXPECT_EQ(r.result.drawn.back(), 0u);
  EXPECT_TRUE(r.result.complete);
  for (size_t i = 0; i + 1 < r.result.drawn.size(); ++i) EXPECT_GT(r.result.drawn[i], 0u);
  const Diff d = compare(r.image, s);
  EXPECT_LE(d.worst, 1) << k << " layers";
}

INSTANTIATE_TEST_SUITE_P(Layers, DualPeel, ::testing::Values(1, 2, 3, 4, 7, 8));

// Pairs of surfaces at one depth, in front and at the back of other layers, and a pixel where a
// pair is all there is (near == far with two fragments); a surface at exactly the opaque block's
// depth is hidden by it. The result follows the rule, and differs from the other order.
TEST(DualPeel, EqualDepthsFollowTheRule) {
  Layers s = test::make_layers(0);
  s.transparent = {
      {4, 4, 30, 30, -4.0f, {0.9f, 0.1f, 0.1f, 0.5f}},    // 0 \ one depth
      {10, 10, 36, 36, -4.0f, {0.1f, 0.9f, 0.1f, 0.7f}},  // 1 /
      {2, 8, 40, 20, -9.0f, {0.1f, 0.1f, 0.9f, 0.6f}},    // 2 \ one depth, behind
      {6, 2, 26, 38, -9.0f, {0.9f, 0.9f, 0.1f, 0.4f}},    // 3 /
      {20, 0, 44, 12, -6.5f, {0.1f, 0.8f, 0.8f, 0.5f}},   // 4 between them
      {28, 22, 40, 26, -6.0f, {0.8f, 0.1f, 0.8f, 0.8f}},  // 5 at the opaque block's depth
  };
  const Outcome r = run(s, dual_hw());
  const Diff d = compare(r.image, s);
  EXPECT_LE(d.worst, 1);
  const Diff wrong = compare(r.image, s, false);
  EXPECT_GT(wrong.over_one, 500);  // the rule matters on many pixels
  // Pixel (27, 28) holds only surfaces 0 and 1: 1 over 0 over the background.
  const test::PixelLayers only_pair = test::pixel_layers(s, 27, 28);
  ASSERT_EQ(only_pair.transparent.size(), 2u);
  EXPECT_EQ(only_pair.transparent[0], &s.transparent[1]);
  const auto ref = test::exact_composite(only_pair);
  const size_t i = static_cast<size_t>(28) * kLayersW + 27;
  for (int ch = 0; ch < 4; ++ch) EXPECT_NEAR(r.image.rgba32f[4 * i + ch], ref[ch], 1e-4) << ch;
  // Four distinct depths at most: two iterations peel, the third finds nothing.
  EXPECT_EQ(r.result.iterations, 3);
}

TEST(DualPeel, OneLayerIsBlendedOnce) {
  const Layers s = test::make_layers(1);
  const Outcome r = run(s, dual_hw());
  EXPECT_EQ(r.result.iterations, 2);
  EXPECT_EQ(r.result.layers, 1);  // near == far everywhere: the back pass composites nothing
  const FrameStats& st = r.stats;
  uint64_t back_blended = 0;
  for (const PassRecord& p : st.passes)
    if (p.label == "dual peel 1 back") back_blended = p.counters.blend_fragments;
  EXPECT_EQ(back_blended, 0u);
  EXPECT_LE(compare(r.image, s).worst, 1);
}

// Given the opaque image in colour buffer 0 and its depth in a Z buffer, the method does not
// draw the opaque objects, gives the same bits, and leaves that Z buffer as it was.
TEST(DualPeel, StartsFromAGivenOpaqueImageAndKeepsItsZBuffer) {
  const Layers s = test::make_layers(5);
  const Outcome drawn = run(s, dual_hw());
  for (int zbuffer : {2, 3}) {
    HardwareConfig hw = dual_hw();
    hw.depth_buffers = zbuffer + 1;
    Context ctx(hw);
    const TransparentScene scene = test::draw_opaque_first(ctx, s, zbuffer);
    const DepthImage before = ctx.read_depth(zbuffer);
    TransparencyOptions opt;
    opt.opaque_zbuffer = zbuffer;
    const TransparencyResult r = render_dual_peel(ctx, scene, opt);
    EXPECT_EQ(r.iterations, drawn.result.iterations);
    EXPECT_EQ(r.drawn, drawn.result.drawn);
    EXPECT_EQ(ctx.read_color(0).rgba32f, drawn.image.rgba32f) << "opaque Z buffer " << zbuffer;
    EXPECT_EQ(ctx.read_depth(zbuffer).values, before.values);
  }
}

TEST(DualPeel, SameBitsForEveryTileSizeAndThreadCount) {
  const Layers s = test::make_layers(6);
  const Outcome ref = run(s, dual_hw(64, 1));
  for (int tile : {8, 16, 40, 256})
    for (int threads : {1, 2, 3}) {
      const Outcome r = run(s, dual_hw(tile, threads));
      EXPECT_EQ(r.image.rgba32f, ref.image.rgba32f) << "tile " << tile << " threads " << threads;
      EXPECT_EQ(r.result.drawn, ref.result.drawn);
      EXPECT_EQ(r.result.layers, ref.result.layers);
    }
}

// Per iteration: a min-max pass with its two colour-to-depth copies, a front and a back pass; then
// one composite through the accumulation buffer. No Z buffer is cleared after the opaque pass.
TEST(DualPeel, PassesAndTheirCost) {
  const Layers s = test::make_layers(4);
  const Outcome r = run(s, dual_hw());
  ASSERT_EQ(r.result.iterations, 3);
  const FrameStats& st = r.stats;
  EXPECT_EQ(st.pass_count(PassKind::DepthOnly), 3);
  EXPECT_EQ(st.pass_count(PassKind::Transparency), 4);
  EXPECT_EQ(st.pass_count(PassKind::Composite), 1);
  EXPECT_EQ(st.pass_count(PassKind::Opaque), 1);
  std::vector<std::string> labels;
  for (const PassRecord& p : st.passes) labels.push_back(p.label);
  for (const char* want : {"dual peel opaque", "dual peel 1 min-max", "dual peel 2 front", "dual peel 2 back",
                           "dual peel 3 min-max", "dual peel front over back"})
    EXPECT_NE(std::find(labels.begin(), labels.end(), want), labels.end()) << want;
  EXPECT_EQ(st.total.fullscreen_copy_ops, 4u);  // two per iteration that found something
  EXPECT_EQ(st.total.fullscreen_accum_ops, 2u);
  EXPECT_EQ(st.total.fullscreen_depth_clears, 1u);
  // Each transparent quad is drawn three times per iteration that peels and once more in the last.
  EXPECT_EQ(st.total.geometry_triangles_in, 2u * (2 + 4 * (3 * 2 + 1)));
}

TEST(DualPeel, MaxIterationsStopsWithTheMiddleLayersMissing) {
  const Layers s = test::make_layers(6);
  TransparencyOptions opt;
  opt.max_iterations = 2;
  const Outcome r = run(s, dual_hw(), opt);
  EXPECT_EQ(r.result.iterations, 2);
  EXPECT_EQ(r.result.layers, 4);
  EXPECT_GT(r.result.drawn.back(), 0u);
  EXPECT_FALSE(r.result.complete);
  EXPECT_GT(compare(r.image, s).over_one, 100);
}

TEST(DualPeel, RefusesHardwareItCannotRunOn) {
  const Layers s = test::make_layers(2);
  auto attempt = [&](HardwareConfig hw) {
    Context ctx(hw);
    render_dual_peel(ctx, test::scene_of(s), {});
  };
  HardwareConfig hw = dual_hw();
  hw.color_format = ColorFormat::RGBA8;
  expect_error([&] { attempt(hw); }, {"dual depth peeling", "RGBA32F", "--hw color_format=rgba32f"});
  hw = dual_hw();
  hw.depth_format = DepthFormat::Fixed32;
  expect_error([&] { attempt(hw); }, {"dual depth peeling", "fixed32", "depth_format=fixed24"});
  hw = dual_hw();
  hw.depth_buffers = 2;
  expect_error([&] { attempt(hw); }, {"dual depth peeling", "3 Z buffers"});
  hw = dual_hw();
  hw.color_buffers = 2;
  expect_error([&] { attempt(hw); }, {"dual depth peeling", "3 colour buffers"});
  hw = dual_hw();
  hw.accum_format = AccumFormat::None;
  expect_error([&] { attempt(hw); }, {"dual depth peeling", "accumulation buffer"});
}

// The ordinary state afterwards: an opaque quad drawn next is neither blended nor tested against
// the peel's Z buffers, and writes Z buffer 0.
TEST(DualPeel, LeavesTheOrdinaryState) {
  const Layers s = test::make_layers(3);
  Context ctx(dual_hw());
  test::pixel_projection(ctx, kLayersW, kLayersH);
  render_dual_peel(ctx, test::scene_of(s), {});
  const Quad q{0, 0, kLayersW, kLayersH, -1.0f, {0.3f, 0.2f, 0.1f, 0.5f}};
  q.draw(ctx);
  const ColorImage img = ctx.read_color(0);
  for (size_t p = 0; p < img.rgba32f.size(); p += 4)
    for (int ch = 0; ch < 4; ++ch) ASSERT_EQ(img.rgba32f[p + ch], q.color[ch]) << p / 4;
  const DepthImage z = ctx.read_depth(0);
  EXPECT_EQ(*std::min_element(z.values.begin(), z.values.end()), *std::max_element(z.values.begin(), z.values.end()));
}

}  // namespace
}  // namespace onyx
