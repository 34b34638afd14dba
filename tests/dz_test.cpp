// The DZ buffer's back-to-front loop (section 3.3.2): over k overlapping layers it peels exactly
// k layers, then draws nothing; the composite equals the exact back-to-front blend of every
// layer in depth order, with no fragment dropped or blended twice.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "framebuffer/error.hpp"
#include "framebuffer/units.hpp"
#include "pipeline/context.hpp"
#include "techniques/back_to_front.hpp"
#include "tests/support/hardware.hpp"
#include "tests/support/pixels.hpp"
#include "tests/support/quad.hpp"

namespace onyx {
namespace {

constexpr int kW = 48, kH = 40;

using test::Quad;

HardwareConfig small_hw(int threads = 1, int tile = 16) { return test::tiled_hw(kW, kH, tile, threads); }

struct LayerSet {
  Quad background{0, 0, kW, kH, -19.0f, {0.2f, 0.3f, 0.4f, 1.0f}};
  std::vector<Quad> layers;
};

// k quads, all covering [8, 40) x [6, 34), at distinct depths, submitted in a scrambled order.
LayerSet stacked(int k) {
  LayerSet s;
  for (int i = 0; i < k; ++i) {
    const int order = i % 2 == 0 ? i / 2 : k - 1 - i / 2;  // a permutation, not sorted by depth
    const float z = -2.0f - 1.5f * static_cast<float>(order);
    const glm::vec4 col(0.1f + 0.1f * static_cast<float>(i % 8), 0.9f - 0.1f * static_cast<float>(i % 7),
                        0.3f + 0.07f * static_cast<float>(i), 0.25f + 0.05f * static_cast<float>(i % 5));
    s.layers.push_back(Quad{8, 6, 40, 34, z, col});
  }
  return s;
}

TransparentScene scene_of(const LayerSet& s) {
  TransparentScene scene;
  scene.draw_opaque = [&s](Context& c) { s.background.draw(c); };
  for (const Quad& q : s.layers) scene.surfaces.push_back([&q](Context& c) { q.draw(c); });
  return scene;
}

uint32_t pack_color(const glm::vec4& c) { return pack8({unorm8(c.r), unorm8(c.g), unorm8(c.b), unorm8(c.a)}); }

// The exact reference: the layers covering a pixel, sorted far to near, blended one by one with
// the fixed-point SA/MSA rule over the opaque colour.
uint32_t reference_pixel(const LayerSet& s, int x, int y) {
  std::vector<const Quad*> hits;
  for (const Quad& q : s.layers) {
    if (q.covers(x, y)) hits.push_back(&q);
  }
  std::sort(hits.begin(), hits.end(), [](const Quad* a, const Quad* b) { return a->z < b->z; });
  BlendState b;
  b.color = {BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha, BlendEquation::Add};
  b.alpha = b.color;
  uint32_t out = pack_color(s.background.color);
  for (const Quad* q : hits) out = blend8(b, pack_color(q->color), out);
  return out;
}

class DzBackToFront : public ::testing::TestWithParam<std::tuple<int, bool>> {};

TEST_P(DzBackToFront, PeelsExactlyKLayersThenNothing) {
  const auto [k, two_pass] = GetParam();
  const LayerSet s = stacked(k);
  Context ctx(small_hw());
  test::pixel_projection(ctx, kW, kH);
  BackToFrontOptions opt;
  opt.two_pass = two_pass;
  opt.max_iterations = 32;
  const BackToFrontResult r = render_back_to_front(ctx, scene_of(s), opt);
  EXPECT_EQ(r.layers, k);
  ASSERT_EQ(r.drawn.size(), static_cast<size_t>(k) + 1);
  // Each layer's iteration wins every pixel of the quad exactly once (32 x 28 pixels).
  for (int i = 0; i < k; ++i) EXPECT_GE(r.drawn[i], 32u * 28u) << "iteration " << i;
  EXPECT_EQ(r.drawn[k], 0u);

  const ColorImage img = ctx.read_color(0);
  int mismatches = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const uint32_t got = test::rgba8_word(img.rgba8, kW, x, y);
      mismatches += got != reference_pixel(s, x, y);
    }
  EXPECT_EQ(mismatches, 0);
}

INSTANTIATE_TEST_SUITE_P(Layers, DzBackToFront,
                         ::testing::Combine(::testing::Values(1, 2, 3, 5, 8), ::testing::Bool()));

TEST(DzBackToFront, StopsAtMaxIterations) {
  const LayerSet s = stacked(6);
  Context ctx(small_hw());
  test::pixel_projection(ctx, kW, kH);
  BackToFrontOptions opt;
  opt.max_iterations = 4;
  const BackToFrontResult r = render_back_to_front(ctx, scene_of(s), opt);
  EXPECT_EQ(r.layers, 4);
  EXPECT_EQ(r.drawn.size(), 4u);
}

TEST(DzBackToFront, RefusesHardwareWithoutASecondZBuffer) {
  HardwareConfig hw = small_hw();
  hw.depth_buffers = 1;
  Context ctx(hw);
  const LayerSet s = stacked(2);
  try {
    render_back_to_front(ctx, scene_of(s), {});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("2 Z buffers"), std::string::npos) << e.what();
  }
}

TEST(DzBackToFront, SameBitsForAnyTileSizeAndThreadCount) {
  const LayerSet s = stacked(5);
  std::vector<uint8_t> first;
  for (int tile : {8, 16, 64})
    for (int threads : {1, 2, 3}) {
      Context ctx(small_hw(threads, tile));
      test::pixel_projection(ctx, kW, kH);
      render_back_to_front(ctx, scene_of(s), {});
      const ColorImage img = ctx.read_color(0);
      if (first.empty()) first = img.rgba8;
      EXPECT_EQ(img.rgba8, first) << "tile " << tile << " threads " << threads;
    }
}

}  // namespace
}  // namespace onyx
