// The DZ/TZ methods behind techniques/transparency.hpp: fragments of equal depth are all
// composited in surface order (the rule the header states), a surface covering a pixel twice
// blends each of its fragments once, the shrinking stencil area changes the work and not the
// image, a given opaque image starts the peel, and a missing TZ buffer is refused before any
// drawing. Expectations are the sorted composites under the same fixed-point rules (blend8), so
// the comparisons are exact.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "framebuffer/units.hpp"
#include "pipeline/context.hpp"
#include "techniques/transparency.hpp"
#include "tests/support/hardware.hpp"
#include "tests/support/pixels.hpp"
#include "tests/support/quad.hpp"

namespace onyx {
namespace {

constexpr int kW = 40, kH = 32;
using test::Quad;

struct Scene {
  std::vector<Quad> opaque;
  std::vector<std::vector<Quad>> surfaces;  // a surface may be several quads
};

uint32_t pack(const glm::vec4& c) { return pack8({unorm8(c.r), unorm8(c.g), unorm8(c.b), unorm8(c.a)}); }

bool back_to_front(TransparencyMethod m) { return m == TransparencyMethod::Btf2 || m == TransparencyMethod::Btf1; }

// The composite of pixel (x, y) in the order of transparency.hpp: by depth, and at equal depth
// the higher surface index over the lower; within one surface, later quads over earlier ones.
uint32_t expected(const Scene& s, TransparencyMethod m, int x, int y) {
  const Quad* front = nullptr;
  for (const Quad& q : s.opaque)
    if (q.covers(x, y) && (!front || q.z > front->z)) front = &q;
  struct Hit {
    const Quad* q;
    size_t surface, index;
  };
  std::vector<Hit> hits;
  for (size_t i = 0; i < s.surfaces.size(); ++i)
    for (size_t k = 0; k < s.surfaces[i].size(); ++k) {
      const Quad& q = s.surfaces[i][k];
      if (q.covers(x, y) && (!front || q.z > front->z)) hits.push_back({&q, i, k});
    }
  // Back to front: farthest (most negative eye z) first, then lower surface, then earlier quad.
  std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) {
    if (a.q->z != b.q->z) return a.q->z < b.q->z;
    if (a.surface != b.surface) return a.surface < b.surface;
    return a.index < b.index;
  });
  const uint32_t opaque = front ? pack(front->color) : 0u;
  if (back_to_front(m)) {
    BlendState over;
    over.color = over.alpha = {BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha, BlendEquation::Add};
    uint32_t c = opaque;
    for (const Hit& h : hits) c = blend8(over, pack(h.q->color), c);
    return c;
  }
  BlendState gather;
  gather.color = {BlendFactor::SrcAlphaTimesOneMinusDstAlpha, BlendFactor::One, BlendEquation::Add};
  gather.alpha = {BlendFactor::OneMinusDstAlpha, BlendFactor::One, BlendEquation::Add};
  uint32_t acc = 0;
  for (auto it = hits.rbegin(); it != hits.rend(); ++it) acc = blend8(gather, pack(it->q->color), acc);
  BlendState under;
  under.color = under.alpha = {BlendFactor::OneMinusDstAlpha, BlendFactor::One, BlendEquation::Add};
  return blend8(under, opaque, acc);
}

HardwareConfig hw_for(TransparencyMethod m, int tile = 16, int threads = 2) {
  HardwareConfig hw = test::tiled_hw(kW, kH, tile, threads);
  hw.depth_buffers = (back_to_front(m) || m == TransparencyMethod::FtbDz) ? 2 : 3;
  return hw;
}

TransparentScene scene_of(const Scene& s) {
  TransparentScene t;
  t.draw_opaque = [&s](Context& c) {
    for (const Quad& q : s.opaque) q.draw(c);
  };
  for (const auto& surf : s.surfaces)
    t.surfaces.push_back([&surf](Context& c) {
      for (const Quad& q : surf) q.draw(c);
    });
  return t;
}

struct Outcome {
  TransparencyResult result;
  ColorImage image;
  FrameStats stats;
};

Outcome run(const Scene& s, TransparencyOptions opt, int tile = 16, int threads = 2) {
  Context ctx(hw_for(opt.method, tile, threads));
  test::pixel_projection(ctx, kW, kH);
  Outcome r;
  r.result = render_transparency(ctx, scene_of(s), opt);
  r.image = ctx.read_color(0);
  r.stats = ctx.stats();
  return r;
}

int rgb_mismatches(const Scene& s, TransparencyMethod m, const ColorImage& img) {
  int bad = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const uint32_t got = test::rgba8_word(img.rgba8, kW, x, y);
      bad += (got & 0x00FFFFFFu) != (expected(s, m, x, y) & 0x00FFFFFFu);
    }
  return bad;
}

const TransparencyMethod kDzMethods[] = {TransparencyMethod::Btf2, TransparencyMethod::Btf1, TransparencyMethod::FtbDz,
                                         TransparencyMethod::FtbTz, TransparencyMethod::FtbCopy};

// Three surfaces share the depth -6 where they overlap, a fourth is nearer, a fifth farther;
// surfaces are numbered so that the equal-depth order is not the order of drawing alone.
Scene coplanar_scene() {
  Scene s;
  s.opaque.push_back({0, 0, kW, kH, -15.0f, {0.2f, 0.3f, 0.4f, 1.0f}});
  s.opaque.push_back({28, 0, 34, 10, -3.0f, {0.9f, 0.9f, 0.1f, 1.0f}});  // hides a corner
  s.surfaces.push_back({{{4, 4, 24, 20, -6.0f, {0.9f, 0.1f, 0.1f, 0.5f}}}});
  s.surfaces.push_back({{{10, 8, 30, 26, -4.0f, {0.1f, 0.1f, 0.9f, 0.4f}}}});
  s.surfaces.push_back({{{12, 2, 36, 16, -6.0f, {0.1f, 0.9f, 0.1f, 0.6f}}}});
  s.surfaces.push_back({{{2, 10, 20, 30, -9.0f, {0.8f, 0.5f, 0.9f, 0.7f}}}});
  s.surfaces.push_back({{{16, 6, 26, 22, -6.0f, {0.95f, 0.6f, 0.2f, 0.35f}}}});
  return s;
}

class DzMethods : public ::testing::TestWithParam<std::tuple<TransparencyMethod, bool>> {};

TEST_P(DzMethods, EqualDepthFragmentsAreAllCompositedInSurfaceOrder) {
  const auto [m, shrink] = GetParam();
  const Scene s = coplanar_scene();
  TransparencyOptions opt;
  opt.method = m;
  opt.shrink = shrink;
  const Outcome r = run(s, opt);
  // Depth complexity 5 where every surface overlaps (x 16..20, y 10..16): 5 layers, then nothing.
  EXPECT_EQ(r.result.layers, 5);
  EXPECT_EQ(r.result.iterations, 6);
  EXPECT_TRUE(r.result.complete);
  EXPECT_EQ(r.result.drawn.back(), 0u);
  EXPECT_EQ(rgb_mismatches(s, m, r.image), 0);
}

TEST_P(DzMethods, ASurfaceCoveringAPixelTwiceBlendsEachFragmentOnce) {
  const auto [m, shrink] = GetParam();
  Scene s;
  s.opaque.push_back({0, 0, kW, kH, -15.0f, {0.1f, 0.6f, 0.3f, 1.0f}});
  // Surface 0 is two quads at two depths (a closed mesh's front and back), surface 1 between.
  s.surfaces.push_back(
      {{4, 4, 30, 24, -10.0f, {0.9f, 0.2f, 0.1f, 0.5f}}, {8, 6, 34, 28, -5.0f, {0.2f, 0.3f, 0.9f, 0.5f}}});
  s.surfaces.push_back({{{0, 10, 20, 20, -7.0f, {0.9f, 0.9f, 0.9f, 0.3f}}}});
  TransparencyOptions opt;
  opt.method = m;
  opt.shrink = shrink;
  const Outcome r = run(s, opt);
  EXPECT_EQ(r.result.layers, 3);
  EXPECT_EQ(rgb_mismatches(s, m, r.image), 0);
}

TEST_P(DzMethods, MaxIterationsStopsEarlyAndSaysSo) {
  const auto [m, shrink] = GetParam();
  TransparencyOptions opt;
  opt.method = m;
  opt.shrink = shrink;
  opt.max_iterations = 2;
  const Outcome r = run(coplanar_scene(), opt);
  EXPECT_EQ(r.result.iterations, 2);
  EXPECT_EQ(r.result.layers, 2);
  EXPECT_FALSE(r.result.complete);
}

INSTANTIATE_TEST_SUITE_P(All, DzMethods, ::testing::Combine(::testing::ValuesIn(kDzMethods), ::testing::Bool()),
                         [](const auto& p) {
                           std::string n = std::string(to_string(std::get<0>(p.param))) +
                                           (std::get<1>(p.param) ? "_shrink" : "_noshrink");
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(Transparency, ShrinkingAreaChangesTheWorkNotTheImage) {
  const Scene s = coplanar_scene();
  for (TransparencyMethod m : kDzMethods) {
    TransparencyOptions on, off;
    on.method = off.method = m;
    on.shrink = true;
    off.shrink = false;
    const Outcome a = run(s, on), b = run(s, off);
    EXPECT_EQ(a.image.rgba8, b.image.rgba8) << to_string(m);
    EXPECT_EQ(a.result.drawn, b.result.drawn) << to_string(m);
    // Closed pixels are rejected by the stencil test before the depth test sees them.
    EXPECT_GT(a.stats.total.stencil_fails, b.stats.total.stencil_fails) << to_string(m);
    EXPECT_LT(a.stats.total.depth_tests, b.stats.total.depth_tests) << to_string(m);
  }
}

TEST(Transparency, SameBitsForAnyTileSizeAndThreadCount) {
  const Scene s = coplanar_scene();
  for (TransparencyMethod m : kDzMethods) {
    TransparencyOptions opt;
    opt.method = m;
    const Outcome first = run(s, opt, 8, 1);
    for (int tile : {16, 64})
      for (int threads : {2, 4}) EXPECT_EQ(run(s, opt, tile, threads).image.rgba8, first.image.rgba8) << to_string(m);
  }
}

TEST(Transparency, AGivenOpaqueImageStartsThePeel) {
  const Scene s = coplanar_scene();
  for (TransparencyMethod m :
       {TransparencyMethod::Btf2, TransparencyMethod::Btf1, TransparencyMethod::FtbTz, TransparencyMethod::FtbCopy}) {
    TransparencyOptions opt;
    opt.method = m;
    const Outcome direct = run(s, opt);
    HardwareConfig hw = hw_for(m);
    hw.depth_buffers = 3;
    Context ctx(hw);
    test::pixel_projection(ctx, kW, kH);
    ctx.depth_function(0, CompareFunc::None);
    ctx.depth_clear(2, 1.0);
    ctx.depth_function(2, CompareFunc::Less);
    ctx.depth_write(2);
    for (const Quad& q : s.opaque) q.draw(ctx);
    TransparentScene t = scene_of(s);
    t.draw_opaque = nullptr;
    opt.opaque_zbuffer = 2;
    const TransparencyResult r = render_transparency(ctx, t, opt);
    EXPECT_EQ(r.layers, direct.result.layers) << to_string(m);
    EXPECT_EQ(ctx.read_color(0).rgba8, direct.image.rgba8) << to_string(m);
  }
  // ftb-dz redraws the opaque depth each iteration: without the opaque objects it cannot.
  Context ctx(hw_for(TransparencyMethod::FtbDz));
  TransparentScene t = scene_of(s);
  t.draw_opaque = nullptr;
  TransparencyOptions opt;
  opt.method = TransparencyMethod::FtbDz;
  opt.opaque_zbuffer = 0;
  EXPECT_THROW(render_transparency(ctx, t, opt), Error);
}

TEST(Transparency, TzWithTwoZBuffersIsRefusedBeforeDrawing) {
  HardwareConfig hw = hw_for(TransparencyMethod::FtbTz);
  hw.depth_buffers = 2;
  Context ctx(hw);
  test::pixel_projection(ctx, kW, kH);
  const Scene s = coplanar_scene();
  TransparencyOptions opt;
  opt.method = TransparencyMethod::FtbTz;
  try {
    render_transparency(ctx, scene_of(s), opt);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("ftb-tz"), std::string::npos) << msg;
    EXPECT_NE(msg.find("3 Z buffers"), std::string::npos) << msg;
  }
  EXPECT_EQ(ctx.stats().total.raster_fragments, 0u);
  EXPECT_EQ(ctx.stats().total.fullscreen_clears, 0u);
}

TEST(Transparency, MethodNamesRoundTrip) {
  for (TransparencyMethod m : enum_values<TransparencyMethod>())
    EXPECT_EQ(parse_enum<TransparencyMethod>(to_string(m)), m);
  EXPECT_FALSE(parse_enum<TransparencyMethod>("btf3"));
}

}  // namespace
}  // namespace onyx
