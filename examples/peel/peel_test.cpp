// A pixel-exact test of the peel example through onyx::testing: the staggered layers of
// tests/support/layers.hpp, against their exact sorted composite, with either Z-buffer budget,
// the passes it takes by kind, and the same bits for any tile size and thread count.
#include <gtest/gtest.h>

#include <cmath>

#include "examples/peel/peel.hpp"
#include "tests/support/errors.hpp"
#include "tests/support/layers.hpp"

namespace {

using namespace onyx;

struct Peeled {
  peel::Result result;
  ColorImage image;
  FrameStats stats;
};

Peeled run(const test::Layers& s, int depth_buffers, int tile = 16, int threads = 1) {
  Context ctx(test::layers_hw(depth_buffers, tile, threads));
  test::pixel_projection(ctx, test::kLayersW, test::kLayersH);
  Peeled r;
  r.result = peel::peel(
      ctx,
      [&](Context& c) {
        for (const test::Quad& q : s.opaque) q.draw(c);
      },
      [&](Context& c) {
        for (const test::Quad& q : s.transparent) q.draw(c);
      },
      16);
  r.image = ctx.read_color(0);
  r.stats = ctx.stats();
  return r;
}

TEST(Peel, EveryPixelIsTheExactCompositeWithEitherBudget) {
  const test::Layers s = test::make_layers(5);
  for (int zbuffers : {2, 3, 4}) {
    const Peeled r = run(s, zbuffers);
    EXPECT_EQ(r.result.static_opaque, zbuffers >= 3);
    EXPECT_TRUE(r.result.complete);
    size_t deepest = 0;
    for (int y = 0; y < test::kLayersH; ++y)
      for (int x = 0; x < test::kLayersW; ++x) {
        const test::PixelLayers p = test::pixel_layers(s, x, y);
        deepest = std::max(deepest, p.transparent.size());
        const std::array<double, 4> want = test::exact_composite(p);
        const size_t i = 4 * (static_cast<size_t>(y) * test::kLayersW + x);
        for (int ch = 0; ch < 4; ++ch)
          ASSERT_NEAR(r.image.rgba32f[i + ch], want[ch], 2e-6) << zbuffers << " Z buffers, pixel " << x << "," << y;
      }
    // One layer per iteration, as deep as the deepest pixel, and one more iteration to find none.
    EXPECT_EQ(r.result.layers, static_cast<int>(deepest));
    ASSERT_EQ(r.result.fragments.size(), deepest + 1);
    EXPECT_EQ(r.result.fragments.back(), 0u);
    const int layers = r.result.layers;
    EXPECT_EQ(r.stats.pass_count(PassKind::DepthOnly), layers + 1 + (zbuffers >= 3 ? 1 : 0));
    EXPECT_EQ(r.stats.pass_count(PassKind::Transparency), layers);
    EXPECT_EQ(r.stats.pass_count(PassKind::Composite), 1);
  }
}

TEST(Peel, TheSameBitsForAnyTileSizeAndThreadCount) {
  const test::Layers s = test::make_layers(4);
  for (int zbuffers : {2, 3}) {
    const Peeled base = run(s, zbuffers, 16, 1);
    for (auto [tile, threads] : {std::pair{8, 2}, std::pair{32, 1}, std::pair{64, 2}}) {
      const Peeled other = run(s, zbuffers, tile, threads);
      EXPECT_EQ(other.image.rgba32f, base.image.rgba32f) << "tile " << tile << ", " << threads << " threads";
    }
  }
}

TEST(Peel, DeclaresItsRequirements) {
  HardwareConfig hw = test::layers_hw(2, 16, 1);
  hw.depth_buffers = 1;
  Context ctx(hw);
  const test::Layers s = test::make_layers(2);
  test::expect_error(
      [&] {
        peel::peel(
            ctx,
            [&](Context& c) {
              for (const test::Quad& q : s.opaque) q.draw(c);
            },
            [&](Context& c) {
              for (const test::Quad& q : s.transparent) q.draw(c);
            },
            4);
      },
      {"peel", "depth_buffers"});
  EXPECT_EQ(peel::requirements(2).depth_buffers, 2);
  EXPECT_EQ(peel::requirements(4).depth_buffers, 3);
}

}  // namespace
