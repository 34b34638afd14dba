// Front-to-back transparency with the DZ and TZ buffers (section 3.3.2): over k layers it peels
// exactly k then draws nothing; the result equals the exact front-to-back composite of the
// sorted fragments under the same fixed-point rules (no fragment dropped or blended twice);
// all three variants agree bit for bit; and it matches back-to-front within the rounding of
// the two groupings. Equal depths are never split: the layers here are at distinct depths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <vector>

#include "framebuffer/error.hpp"
#include "framebuffer/units.hpp"
#include "pipeline/context.hpp"
#include "techniques/back_to_front.hpp"
#include "techniques/front_to_back.hpp"
#include "tests/support/layers.hpp"
#include "tests/support/pixels.hpp"

namespace onyx {
namespace {

constexpr int kW = test::kLayersW, kH = test::kLayersH;

using test::Layers;
using test::make_layers;
using test::Quad;
using test::scene_of;

uint32_t pack(const glm::vec4& c) { return pack8({unorm8(c.r), unorm8(c.g), unorm8(c.b), unorm8(c.a)}); }

// The exact reference: the visible opaque colour, the transparent fragments in front of it
// sorted near to far, gathered with the front-to-back rules, then the opaque image under them.
uint32_t reference_ftb(const Layers& s, int x, int y) {
  const Quad* front = nullptr;
  for (const Quad& q : s.opaque)
    if (q.covers(x, y) && (!front || q.z > front->z)) front = &q;
  std::vector<const Quad*> hits;
  for (const Quad& q : s.transparent)
    if (q.covers(x, y) && (!front || q.z > front->z)) hits.push_back(&q);
  std::sort(hits.begin(), hits.end(), [](const Quad* a, const Quad* b) { return a->z > b->z; });
  BlendState gather;
  gather.color = {BlendFactor::SrcAlphaTimesOneMinusDstAlpha, BlendFactor::One, BlendEquation::Add};
  gather.alpha = {BlendFactor::OneMinusDstAlpha, BlendFactor::One, BlendEquation::Add};
  uint32_t acc = 0;
  for (const Quad* q : hits) acc = blend8(gather, pack(q->color), acc);
  BlendState under;
  under.color = under.alpha = {BlendFactor::OneMinusDstAlpha, BlendFactor::One, BlendEquation::Add};
  return blend8(under, pack(front->color), acc);
}

HardwareConfig hw_for(FrontToBackVariant v) {
  HardwareConfig hw;
  hw.width = kW;
  hw.height = kH;
  hw.threads = 2;
  hw.tile_size = 16;
  hw.depth_buffers = v == FrontToBackVariant::Dz ? 2 : 3;
  return hw;
}

class FrontToBack : public ::testing::TestWithParam<std::tuple<int, FrontToBackVariant>> {};

TEST_P(FrontToBack, PeelsKLayersAndEqualsTheSortedComposite) {
  const auto [k, variant] = GetParam();
  const Layers s = make_layers(k);
  Context ctx(hw_for(variant));
  test::pixel_projection(ctx, kW, kH);
  FrontToBackOptions opt;
  opt.variant = variant;
  const FrontToBackResult r = render_front_to_back(ctx, scene_of(s), opt);
  EXPECT_EQ(r.layers, k);
  ASSERT_EQ(r.drawn.size(), static_cast<size_t>(k) + 1);
  EXPECT_EQ(r.drawn.back(), 0u);
  const ColorImage img = ctx.read_color(0);
  int mismatches = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const uint32_t got = test::rgba8_word(img.rgba8, kW, x, y);
      mismatches += (got & 0x00FFFFFFu) != (reference_ftb(s, x, y) & 0x00FFFFFFu);
    }
  EXPECT_EQ(mismatches, 0);
}

INSTANTIATE_TEST_SUITE_P(Variants, FrontToBack,
                         ::testing::Combine(::testing::Values(1, 2, 4, 7),
                                            ::testing::Values(FrontToBackVariant::Dz, FrontToBackVariant::Tz,
                                                              FrontToBackVariant::DzCopy)));

TEST(FrontToBack, VariantsAgreeAndDifferInCost) {
  const Layers s = make_layers(5);
  std::vector<uint8_t> first;
  uint64_t copies[3] = {}, opaque_redraws[3] = {};
  int i = 0;
  for (FrontToBackVariant v : {FrontToBackVariant::Dz, FrontToBackVariant::Tz, FrontToBackVariant::DzCopy}) {
    Context ctx(hw_for(v));
    test::pixel_projection(ctx, kW, kH);
    FrontToBackOptions opt;
    opt.variant = v;
    render_front_to_back(ctx, scene_of(s), opt);
    const ColorImage img = ctx.read_color(0);
    if (first.empty()) first = img.rgba8;
    EXPECT_EQ(img.rgba8, first);
    const FrameStats st = ctx.stats();
    copies[i] = st.total.fullscreen_copy_ops;
    opaque_redraws[i] = st.total.geometry_triangles_in;
    ++i;
  }
  EXPECT_EQ(copies[0], 0u);
  EXPECT_EQ(copies[1], 0u);
  EXPECT_EQ(copies[2], 6u);                         // one per iteration (5 layers + the empty one)
  EXPECT_GT(opaque_redraws[0], opaque_redraws[1]);  // DZ redraws the opaque objects
  EXPECT_EQ(opaque_redraws[1], opaque_redraws[2]);
}

TEST(FrontToBack, MatchesBackToFrontWithinRounding) {
  const Layers s = make_layers(4);
  HardwareConfig hw = hw_for(FrontToBackVariant::Tz);
  Context a(hw), b(hw);
  test::pixel_projection(a, kW, kH);
  test::pixel_projection(b, kW, kH);
  render_front_to_back(a, scene_of(s), {});
  render_back_to_front(b, scene_of(s), {});
  const ColorImage ia = a.read_color(0), ib = b.read_color(0);
  int worst = 0;
  for (size_t p = 0; p < ia.rgba8.size(); p += 4)
    for (int ch = 0; ch < 3; ++ch)
      worst = std::max(worst, std::abs(static_cast<int>(ia.rgba8[p + ch]) - static_cast<int>(ib.rgba8[p + ch])));
  EXPECT_LE(worst, 4);  // 8-bit rounding of two groupings of the same sum, over 4 layers
}

TEST(FrontToBack, TzNeedsAThirdZBuffer) {
  HardwareConfig hw = hw_for(FrontToBackVariant::Dz);
  Context ctx(hw);
  const Layers s = make_layers(2);
  FrontToBackOptions opt;
  opt.variant = FrontToBackVariant::Tz;
  EXPECT_THROW(render_front_to_back(ctx, scene_of(s), opt), Error);
}

}  // namespace
}  // namespace onyx
