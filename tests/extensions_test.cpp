// The named extensions of the transparency comparators and glDrawPixels:
// - fragment_capture records exactly the fragments that pass, with the colour the blend unit
//   receives, in an order independent of tiles and threads;
// - depth_color with MIN/MAX blending gives each pixel's nearest and farthest depth, equal to
//   the Z buffers of separate LESS and GREATER renders;
// - color_to_depth brings such a depth back into a Z buffer exactly (fixed16, fixed24, float32:
//   every value) and within the stated error otherwise (fixed32, an RGBA8 colour buffer);
// - draw_pixels writes an image through the write mask and the scissor only;
// - fullscreen.depth_clears counts the clears that clear a Z buffer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "framebuffer/units.hpp"
#include "pipeline/context.hpp"
#include "tests/support/errors.hpp"
#include "tests/support/hardware.hpp"
#include "tests/support/quad.hpp"

namespace onyx {
namespace {

constexpr int kW = 48, kH = 40;

using test::Quad;

HardwareConfig small(int tile = 16, int threads = 2) { return test::tiled_hw(kW, kH, tile, threads); }

using test::expect_error;

bool same_bits(const glm::vec4& a, const glm::vec4& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same(const CapturedFragment& a, const CapturedFragment& b) {
  return a.x == b.x && a.y == b.y && a.depth_raw == b.depth_raw && a.depth == b.depth && same_bits(a.color, b.color) &&
         a.draw == b.draw && a.primitive == b.primitive && a.front_facing == b.front_facing;
}

// Quad triangles are (0, 1, 2) and (0, 2, 3): triangle 0 lies below the diagonal from the
// lower-left to the upper-right corner. (No pixel centre of the quads used lies on it.)
uint32_t quad_primitive(const Quad& q, int x, int y) {
  const float cx = static_cast<float>(x) + 0.5f - q.x0, cy = static_cast<float>(y) + 0.5f - q.y0;
  return cy * (q.x1 - q.x0) < cx * (q.y1 - q.y0) ? 0u : 1u;
}

// ---- fragment_capture ----

TEST(FragmentCapture, IsNamed) {
  const auto ext = Context::extensions();
  EXPECT_NE(std::find(ext.begin(), ext.end(), "fragment_capture"), ext.end());
}

TEST(FragmentCapture, RecordsExactlyTheFragmentsThatPass) {
  Context ctx(small());
  test::pixel_projection(ctx, kW, kH);
  const Quad a{0, 0, 20, 16, -5.0f, {0.8f, 0.1f, 0.2f, 0.5f}};
  const Quad b{10, 8, 30, 24, -3.0f, {0.1f, 0.7f, 0.3f, 0.25f}};
  const Quad hidden{4, 2, 9, 7, -8.0f, {1, 1, 1, 1}};  // behind a everywhere
  ctx.begin_fragment_capture();
  EXPECT_TRUE(ctx.capturing_fragments());
  const int q = ctx.begin_query();
  a.draw(ctx);
  b.draw(ctx);
  hidden.draw(ctx);
  ctx.end_query();
  const std::vector<CapturedFragment> f = ctx.end_fragment_capture();
  EXPECT_FALSE(ctx.capturing_fragments());
  // Hand-computed coverage: 20 x 16 pixels each, b entirely nearer than a, `hidden` entirely behind a.
  EXPECT_EQ(f.size(), 640u);
  EXPECT_EQ(ctx.query_result(q), f.size());
  EXPECT_EQ(ctx.stats().total.capture_fragments, f.size());

  const DepthImage z = ctx.read_depth(0);
  const ColorImage c = ctx.read_color(0);
  std::vector<int> at_pixel(static_cast<size_t>(kW) * kH, 0);
  for (size_t i = 0; i < f.size(); ++i) {
    const CapturedFragment& r = f[i];
    if (i > 0) {  // sorted by (y, x), then submission order
      const CapturedFragment& p = f[i - 1];
      EXPECT_TRUE(p.y < r.y || (p.y == r.y && (p.x < r.x || (p.x == r.x && p.draw < r.draw)))) << i;
    }
    ASSERT_LT(r.draw, 2u);  // nothing of `hidden` passed
    const Quad& quad = r.draw == 0 ? a : b;
    EXPECT_TRUE(quad.covers(r.x, r.y)) << r.x << "," << r.y;
    EXPECT_EQ(r.primitive, quad_primitive(quad, r.x, r.y)) << r.x << "," << r.y;
    EXPECT_TRUE(r.front_facing);
    EXPECT_TRUE(same_bits(r.color, quad.color));
    EXPECT_EQ(r.depth, depth_to_unit(r.depth_raw, DepthFormat::Fixed24));
    const size_t idx = static_cast<size_t>(r.y) * kW + r.x;
    ++at_pixel[idx];
    // The last fragment at a pixel is the one the Z buffer and the colour buffer hold.
    if (i + 1 == f.size() || f[i + 1].x != r.x || f[i + 1].y != r.y) {
      EXPECT_EQ(r.depth_raw, z.values[idx]);
      EXPECT_EQ(r.depth, z.unit(idx));
      for (int ch = 0; ch < 4; ++ch) EXPECT_EQ(c.rgba8[4 * idx + ch], unorm8(r.color[ch]));
    }
  }
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      EXPECT_EQ(at_pixel[static_cast<size_t>(y) * kW + x], int(a.covers(x, y)) + int(b.covers(x, y))) << x << "," << y;
}

// Scissor, stencil and a second Z buffer all remove fragments from the record; masks that write
// nothing leave the buffers alone and the record (colours included) unchanged.
TEST(FragmentCapture, FollowsEveryFragmentTestAndIgnoresTheMasks) {
  const Quad base{0, 0, kW, kH, -10.0f, {0.2f, 0.2f, 0.2f, 1}};
  const Quad stamp{5, 5, 25, 25, -9.0f, {0, 0, 0, 1}};
  const Quad shield{26, 3, 29, 10, -3.0f, {0, 0, 0, 1}};
  const Quad probe{2, 3, 40, 33, -4.0f, {0.3f, 0.6f, 0.9f, 0.7f}};
  struct Run {
    std::vector<CapturedFragment> f;
    uint64_t query = 0;
    ColorImage before, after;
  };
  auto run = [&](bool write_nothing) {
    Run r;
    Context ctx(small(8, 3));
    test::pixel_projection(ctx, kW, kH);
    ctx.clear_stencil(0);
    ctx.clear(kClearColor | kClearDepth | kClearStencil);
    base.draw(ctx);
    ctx.depth_function(0, CompareFunc::Always);
    ctx.depth_write(Context::kNoBuffer);
    ctx.stencil(CompareFunc::None, 0, ThesisStencilPass::Replace, 1);
    stamp.draw(ctx);  // stencil 1 under the stamp
    ctx.stencil(CompareFunc::None, 0, ThesisStencilPass::Keep, 0);
    ctx.depth_write(1);
    shield.draw(ctx);  // Z buffer 1: the shield's depth, nearer than the probe; ZMAX elsewhere
    // The probe: scissored, only where the stencil is 0, in front of Z 0 and of Z 1.
    ctx.depth_function(0, CompareFunc::Less);
    ctx.depth_function(1, CompareFunc::Less);
    ctx.depth_write(Context::kNoBuffer);
    ctx.stencil(CompareFunc::Equal, 0, ThesisStencilPass::Keep, 0);
    ctx.scissor(0, 0, 30, 30);
    ctx.scissor_enable(true);
    if (write_nothing) ctx.color_write_mask(0);
    r.before = ctx.read_color(0);
    ctx.begin_fragment_capture();
    const int q = ctx.begin_query();
    probe.draw(ctx);
    ctx.end_query();
    r.f = ctx.end_fragment_capture();
    r.query = ctx.query_result(q);
    r.after = ctx.read_color(0);
    return r;
  };
  const Run w = run(false), n = run(true);
  // Hand-computed: the probe within the scissor is [2, 30) x [3, 30) = 28 x 27 pixels, minus the
  // stamp's 20 x 20 and the shield's 3 x 7 (disjoint, both inside).
  EXPECT_EQ(w.f.size(), 28u * 27u - 400u - 21u);
  EXPECT_EQ(w.query, w.f.size());
  ASSERT_EQ(n.f.size(), w.f.size());
  for (size_t i = 0; i < n.f.size(); ++i) EXPECT_TRUE(same(n.f[i], w.f[i])) << i;
  for (const CapturedFragment& r : w.f) {
    EXPECT_TRUE(r.x < 30 && r.y < 30 && !stamp.covers(r.x, r.y) && !shield.covers(r.x, r.y)) << r.x << "," << r.y;
    EXPECT_TRUE(same_bits(r.color, probe.color));
  }
  EXPECT_EQ(n.after.rgba8, n.before.rgba8);  // the mask 0 wrote nothing
  EXPECT_NE(w.after.rgba8, w.before.rgba8);
}

// The colour recorded is the one the blend unit receives: with blending off into RGBA32F, the
// buffer holds the last record's colour bit for bit, after interpolation, texture and fog.
TEST(FragmentCapture, ColourIsWhatTheBlendUnitReceives) {
  HardwareConfig hw = small(16, 2);
  hw.color_format = ColorFormat::RGBA32F;
  Context ctx(hw);
  test::pixel_projection(ctx, kW, kH);
  Texture tex;
  tex.width = tex.height = 2;
  tex.texels = {0xFF0000FFu, 0xFF00FF00u, 0xFFFF0000u, 0x80FFFFFFu};
  ctx.texture_image(tex);
  ctx.texture_enable(true);
  ctx.texture_env(TexEnv::Modulate, glm::vec4(0.0f));
  ctx.fog_enable(true);
  ctx.fog_range(1.0f, 12.0f);
  ctx.fog_color({0.5f, 0.25f, 0.125f, 1.0f});
  const glm::vec3 p[3] = {{2, 3, -2}, {45, 9, -11}, {14, 37, -6}};
  const glm::vec4 col[3] = {{1, 0, 0, 1}, {0, 1, 0, 0.5f}, {0, 0, 1, 0.25f}};
  const glm::vec4 st[3] = {{0, 0, 0, 1}, {1, 0, 0, 1}, {0, 1, 0, 1}};
  VertexInput v;
  v.positions = p;
  v.colors = col;
  v.texcoords = st;
  ctx.begin_fragment_capture();
  ctx.draw_triangles(v);
  const std::vector<CapturedFragment> f = ctx.end_fragment_capture();
  ASSERT_GT(f.size(), 300u);
  const ColorImage img = ctx.read_color(0);
  const DepthImage z = ctx.read_depth(0);
  bool varied = false;
  for (const CapturedFragment& r : f) {
    const size_t idx = static_cast<size_t>(r.y) * kW + r.x;
    const glm::vec4 stored(img.rgba32f[4 * idx], img.rgba32f[4 * idx + 1], img.rgba32f[4 * idx + 2],
                           img.rgba32f[4 * idx + 3]);
    EXPECT_TRUE(same_bits(r.color, stored)) << r.x << "," << r.y;
    EXPECT_EQ(r.depth_raw, z.values[idx]);
    varied = varied || !same_bits(r.color, f.front().color);
  }
  EXPECT_TRUE(varied);
}

TEST(FragmentCapture, DepthIsTheQuantizedValueInEveryFormat) {
  for (DepthFormat fmt : {DepthFormat::Fixed16, DepthFormat::Fixed24, DepthFormat::Fixed32, DepthFormat::Float32}) {
    HardwareConfig hw = small();
    hw.depth_format = fmt;
    Context ctx(hw);
    test::pixel_projection(ctx, kW, kH);
    const glm::vec3 p[3] = {{1, 1, -1}, {47, 5, -19}, {20, 39, -9}};
    VertexInput v;
    v.positions = p;
    ctx.begin_fragment_capture();
    ctx.draw_triangles(v);
    const auto f = ctx.end_fragment_capture();
    ASSERT_GT(f.size(), 500u);
    const DepthImage z = ctx.read_depth(0);
    for (const CapturedFragment& r : f) {
      const size_t idx = static_cast<size_t>(r.y) * kW + r.x;
      EXPECT_EQ(r.depth_raw, z.values[idx]);
      EXPECT_EQ(r.depth, z.unit(idx));
      EXPECT_GE(r.depth, 0.0);
      EXPECT_LE(r.depth, 1.0);
    }
  }
}

// The draw ordinal counts draw calls since begin (across sync points, empty draws included);
// draws issued before begin are not recorded even if they have not run yet; facing is recorded.
TEST(FragmentCapture, DrawOrdinalsFacingAndSyncPoints) {
  Context ctx(small());
  test::pixel_projection(ctx, kW, kH);
  ctx.depth_function(0, CompareFunc::Always);
  const Quad before{0, 0, 10, 10, -5, {1, 0, 0, 1}};
  before.draw(ctx);  // pending, not captured
  ctx.begin_fragment_capture();
  const Quad first{0, 0, 4, 2, -5, {0, 1, 0, 1}};
  first.draw(ctx);
  ctx.finish();  // a sync point inside the capture
  VertexInput none;
  ctx.draw_triangles(none);  // draw 1: empty
  // Draw 2: a clockwise quad (back-facing) over [6, 8) x [0, 3).
  const glm::vec3 cw[4] = {{6, 0, -5}, {6, 3, -5}, {8, 3, -5}, {8, 0, -5}};
  const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
  VertexInput v;
  v.positions = cw;
  ctx.draw_triangles(v, idx);
  const auto f = ctx.end_fragment_capture();
  ASSERT_EQ(f.size(), 8u + 6u);
  int front = 0, back = 0;
  for (const CapturedFragment& r : f) {
    if (r.draw == 0) {
      EXPECT_TRUE(r.front_facing);
      EXPECT_LT(r.x, 4);
      ++front;
    } else {
      EXPECT_EQ(r.draw, 2u);
      EXPECT_FALSE(r.front_facing);
      EXPECT_GE(r.x, 6);
      ++back;
    }
  }
  EXPECT_EQ(front, 8);
  EXPECT_EQ(back, 6);
  // A second capture starts again from draw 0 and from an empty record.
  ctx.begin_fragment_capture();
  first.draw(ctx);
  const auto g = ctx.end_fragment_capture();
  ASSERT_EQ(g.size(), 8u);
  EXPECT_EQ(g.front().draw, 0u);
}

TEST(FragmentCapture, NestingAndEndWithoutBeginAreErrors) {
  Context ctx(small());
  expect_error([&] { ctx.end_fragment_capture(); }, {"end_fragment_capture", "no capture is active"});
  ctx.begin_fragment_capture();
  expect_error([&] { ctx.begin_fragment_capture(); }, {"begin_fragment_capture", "already active", "do not nest"});
  EXPECT_TRUE(ctx.capturing_fragments());
  EXPECT_NO_THROW(ctx.end_fragment_capture());
}

// A scene with interpolated colours, lines, overlapping and crossing triangles, a stencil test
// and blending, captured under every tile size and thread count: the same records, bit for bit.
std::vector<CapturedFragment> capture_mixed_scene(int tile, int threads) {
  Context ctx(small(tile, threads));
  test::pixel_projection(ctx, kW, kH);
  ctx.clear_stencil(0);
  ctx.clear(kClearColor | kClearDepth | kClearStencil);
  ctx.begin_fragment_capture();
  const glm::vec3 p[6] = {{0.3f, 0.7f, -2},   {47.6f, 3.1f, -15}, {23.2f, 39.4f, -7},
                          {46.1f, 38.2f, -1}, {1.4f, 20.5f, -18}, {30.3f, 0.2f, -9}};
  const glm::vec4 c[6] = {{1, 0, 0, 0.5f}, {0, 1, 0, 0.75f}, {0, 0, 1, 0.25f},
                          {1, 1, 0, 1},    {0, 1, 1, 0.5f},  {1, 0, 1, 0.6f}};
  VertexInput v;
  v.positions = p;
  v.colors = c;
  ctx.blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
  ctx.draw_triangles(v);  // two crossing triangles: draw 0, primitives 0 and 1
  ctx.stencil(CompareFunc::None, 0, ThesisStencilPass::Inc, 0);
  ctx.depth_function(0, CompareFunc::LEqual);
  const uint32_t lines[6] = {0, 3, 1, 4, 2, 5};
  ctx.draw_lines(v, lines);                                       // draw 1
  ctx.stencil(CompareFunc::Less, 1, ThesisStencilPass::Keep, 0);  // stored < 1
  ctx.depth_function(0, CompareFunc::Always);
  const Quad q{8, 6, 41, 30, -12, {0.4f, 0.5f, 0.6f, 0.5f}};
  q.draw(ctx);  // draw 2
  return ctx.end_fragment_capture();
}

TEST(FragmentCapture, SameRecordsForEveryTileSizeAndThreadCount) {
  const auto ref = capture_mixed_scene(64, 1);
  ASSERT_GT(ref.size(), 1500u);
  bool overlap = false;
  for (size_t i = 1; i < ref.size(); ++i) overlap = overlap || (ref[i].x == ref[i - 1].x && ref[i].y == ref[i - 1].y);
  EXPECT_TRUE(overlap);
  for (int tile : {8, 16, 40, 256})
    for (int threads : {1, 2, 3}) {
      const auto got = capture_mixed_scene(tile, threads);
      ASSERT_EQ(got.size(), ref.size()) << "tile " << tile << " threads " << threads;
      for (size_t i = 0; i < got.size(); ++i)
        ASSERT_TRUE(same(got[i], ref[i])) << "tile " << tile << " threads " << threads << " record " << i;
    }
}

// ---- depth_color ----

// Overlapping quads and a slanted triangle (many distinct depths), drawn in a scrambled order.
void draw_depth_scene(Context& ctx) {
  const Quad quads[3] = {{3, 2, 30, 25, -6.0f, {1, 0, 0, 0.5f}},
                         {12, 9, 44, 37, -2.5f, {0, 1, 0, 0.5f}},
                         {6, 15, 26, 34, -14.0f, {0, 0, 1, 0.5f}}};
  quads[1].draw(ctx);
  const glm::vec3 p[3] = {{0.5f, 1.5f, -1.0f}, {47.0f, 12.0f, -19.5f}, {20.0f, 39.5f, -8.25f}};
  VertexInput v;
  v.positions = p;
  ctx.draw_triangles(v);
  quads[2].draw(ctx);
  quads[0].draw(ctx);
}

HardwareConfig float_color(DepthFormat fmt, int tile = 16, int threads = 2) {
  HardwareConfig hw = small(tile, threads);
  hw.color_format = ColorFormat::RGBA32F;
  hw.depth_format = fmt;
  return hw;
}

// One pass with depth_color and MIN/MAX into colour buffer 1; its R and A then copied into Z
// buffers 0 and 1.
struct MinMax {
  ColorImage color;
  DepthImage near, far;
  UnitCounters counters;
};
MinMax min_max_pass(const HardwareConfig& hw) {
  Context ctx(hw);
  test::pixel_projection(ctx, kW, kH);
  ctx.draw_buffer(1);
  ctx.clear_color({1, 1, 1, 0});
  ctx.clear(kClearColor);
  ctx.depth_function(0, CompareFunc::None);
  ctx.depth_write(Context::kNoBuffer);
  ctx.fragment_depth_color(true);
  ctx.blend_equation(BlendEquation::Min, BlendEquation::Max);
  ctx.blend_function(BlendFactor::One, BlendFactor::One);
  draw_depth_scene(ctx);
  ctx.fragment_depth_color(false);
  ctx.copy_color_to_depth(1, 0, 0);
  ctx.copy_color_to_depth(1, 3, 1);
  MinMax m;
  m.color = ctx.read_color(1);
  m.near = ctx.read_depth(0);
  m.far = ctx.read_depth(1);
  m.counters = ctx.stats().total;
  return m;
}

// The scene's Z buffer under LESS (from ZMAX) or GREATER (from ZMIN): the nearest or farthest depth.
DepthImage separate_render(const HardwareConfig& hw, bool nearest) {
  Context ctx(hw);
  test::pixel_projection(ctx, kW, kH);
  ctx.depth_clear(0, nearest ? 1.0 : 0.0);
  ctx.depth_function(0, nearest ? CompareFunc::Less : CompareFunc::Greater);
  draw_depth_scene(ctx);
  return ctx.read_depth(0);
}

TEST(DepthColor, AreNamed) {
  const auto ext = Context::extensions();
  for (const char* name : {"depth_color", "color_to_depth", "blend_minmax"})
    EXPECT_NE(std::find(ext.begin(), ext.end(), name), ext.end()) << name;
}

TEST(DepthColor, MinMaxBlendingGivesTheNearestAndFarthestDepth) {
  for (DepthFormat fmt : {DepthFormat::Fixed16, DepthFormat::Fixed24, DepthFormat::Fixed32, DepthFormat::Float32}) {
    const HardwareConfig hw = float_color(fmt);
    const MinMax m = min_max_pass(hw);
    const DepthImage zmin = separate_render(hw, true), zmax = separate_render(hw, false);
    const uint32_t zmax_value = quantize_depth(1.0, fmt);
    int covered = 0, distinct_exact = 0;
    for (size_t i = 0; i < zmin.values.size(); ++i) {
      const float* c = &m.color.rgba32f[4 * i];
      const bool hit = zmin.values[i] != zmax_value;
      covered += hit;
      // Uncovered pixels keep the clear colour (1, 1, 1, 0); covered ones the converted extremes.
      const float lo = hit ? depth_to_color(zmin.values[i], fmt) : 1.0f;
      const float hi = hit ? depth_to_color(zmax.values[i], fmt) : 0.0f;
      ASSERT_EQ(c[0], lo) << to_string(fmt) << " pixel " << i;
      ASSERT_EQ(c[1], lo);
      ASSERT_EQ(c[2], lo);
      ASSERT_EQ(c[3], hi) << to_string(fmt) << " pixel " << i;
      if (fmt != DepthFormat::Fixed32) {
        // Back in a Z buffer, exactly the separate renders' Z buffers, uncovered pixels included.
        ASSERT_EQ(m.near.values[i], zmin.values[i]) << to_string(fmt) << " pixel " << i;
        ASSERT_EQ(m.far.values[i], zmax.values[i]) << to_string(fmt) << " pixel " << i;
        distinct_exact += hit && zmin.values[i] != zmax.values[i];
      }
    }
    EXPECT_GT(covered, 1200) << to_string(fmt);
    if (fmt != DepthFormat::Fixed32) {
      EXPECT_GT(distinct_exact, 700) << to_string(fmt);
    }
    EXPECT_EQ(m.counters.fullscreen_copy_ops, 2u);
    EXPECT_EQ(m.counters.fullscreen_copy_pixels, 2u * kW * kH);
  }
}

TEST(DepthColor, SameBitsForEveryTileSizeAndThreadCount) {
  const MinMax ref = min_max_pass(float_color(DepthFormat::Fixed24, 64, 1));
  for (int tile : {8, 16, 40, 256})
    for (int threads : {1, 3}) {
      const MinMax m = min_max_pass(float_color(DepthFormat::Fixed24, tile, threads));
      EXPECT_EQ(m.color.rgba32f, ref.color.rgba32f) << "tile " << tile << " threads " << threads;
      EXPECT_EQ(m.near.values, ref.near.values);
      EXPECT_EQ(m.far.values, ref.far.values);
      EXPECT_EQ(m.counters.blend_fragments, ref.counters.blend_fragments);
    }
}

// The colour the blend unit receives is (z, z, z, z); the shading is not evaluated at all.
TEST(DepthColor, ReplacesTheShadedColourBeforeTheBlendUnit) {
  Context ctx(float_color(DepthFormat::Fixed24));
  test::pixel_projection(ctx, kW, kH);
  Texture tex;
  tex.width = tex.height = 1;
  tex.texels = {0xFF336699u};
  ctx.texture_image(tex);
  ctx.texture_enable(true);
  ctx.fog_enable(true);
  ctx.fragment_depth_color(true);
  ctx.begin_fragment_capture();
  draw_depth_scene(ctx);
  const auto f = ctx.end_fragment_capture();
  ASSERT_GT(f.size(), 1000u);
  for (const CapturedFragment& r : f) {
    const float z = depth_to_color(r.depth_raw, DepthFormat::Fixed24);
    ASSERT_TRUE(same_bits(r.color, glm::vec4(z)));
    EXPECT_EQ(static_cast<double>(z), static_cast<double>(static_cast<float>(r.depth)));
  }
  const UnitCounters u = ctx.stats().total;
  EXPECT_EQ(u.texture_samples, 0u);
  EXPECT_EQ(u.fog_fragments, 0u);
  // Off again: the ordinary colour.
  ctx.fragment_depth_color(false);
  ctx.texture_enable(false);
  ctx.fog_enable(false);
  ctx.begin_fragment_capture();
  const Quad q{0, 0, 4, 4, -1.0f, {0.25f, 0.5f, 0.75f, 1.0f}};
  q.draw(ctx);
  const auto g = ctx.end_fragment_capture();
  ASSERT_EQ(g.size(), 16u);
  EXPECT_TRUE(same_bits(g[0].color, q.color));
}

// ---- color_to_depth ----

// The conversions themselves, over every fixed16 and fixed24 value and a dense sample of the
// float32 depths in [0, 1]: exact. fixed32 is not, and stays within 2^7 steps.
TEST(ColorToDepth, ConversionRoundTripsEveryValue) {
  for (DepthFormat fmt : {DepthFormat::Fixed16, DepthFormat::Fixed24}) {
    const DepthQuantizer quantize(fmt);
    const uint32_t maxv = quantize(1.0);
    uint32_t bad = 0;
    for (uint32_t q = 0;; ++q) {
      bad += color_to_depth(depth_to_color(q, fmt), quantize) != q;
      if (q == maxv) break;
    }
    EXPECT_EQ(bad, 0u) << to_string(fmt);
  }
  {
    const DepthQuantizer quantize(DepthFormat::Float32);
    uint32_t bad = 0;
    const uint32_t one = 0x3F800000u;  // the bits of 1.0f
    for (uint64_t bits = 0; bits <= one; bits += 61) {
      const uint32_t q = static_cast<uint32_t>(bits);
      bad += color_to_depth(depth_to_color(q, DepthFormat::Float32), quantize) != q;
    }
    bad += color_to_depth(depth_to_color(one, DepthFormat::Float32), quantize) != one;
    EXPECT_EQ(bad, 0u);
  }
  {
    const DepthQuantizer quantize(DepthFormat::Fixed32);
    int64_t worst = 0;
    uint64_t inexact = 0;
    for (uint64_t q = 0; q <= 0xFFFFFFFFull; q += 977) {
      const int64_t back = color_to_depth(depth_to_color(static_cast<uint32_t>(q), DepthFormat::Fixed32), quantize);
      const int64_t e = back - static_cast<int64_t>(q);
      worst = std::max(worst, e < 0 ? -e : e);
      inexact += e != 0;
    }
    EXPECT_LE(worst, 128);
    EXPECT_GT(worst, 64);
    EXPECT_GT(inexact, 0u);
  }
}

// Through the Context: every fixed16 value, and a dense sample of fixed24 values, written as the
// floats depth_color gives, copied into Z buffers from two channels.
TEST(ColorToDepth, ContextRoundTripIsExactForFixed16AndFixed24) {
  for (DepthFormat fmt : {DepthFormat::Fixed16, DepthFormat::Fixed24}) {
    HardwareConfig hw;
    hw.width = hw.height = 256;  // 65536 pixels: every fixed16 value once
    hw.color_format = ColorFormat::RGBA32F;
    hw.depth_format = fmt;
    hw.threads = 2;
    Context ctx(hw);
    const uint32_t maxv = quantize_depth(1.0, fmt);
    const size_t n = 256 * 256;
    std::vector<uint32_t> expect_r(n), expect_a(n);
    ColorImage img;
    img.width = img.height = 256;
    img.format = ColorFormat::RGBA32F;
    img.rgba32f.resize(4 * n);
    for (size_t i = 0; i < n; ++i) {
      // fixed24: 256 evenly spread values per step of 2^16, the low bits scrambled.
      const uint32_t qi = static_cast<uint32_t>(i);
      expect_r[i] = fmt == DepthFormat::Fixed16 ? qi : (qi << 8) | ((qi * 37u + 11u) & 0xFFu);
      expect_a[i] = maxv - expect_r[i];
      img.rgba32f[4 * i] = depth_to_color(expect_r[i], fmt);
      img.rgba32f[4 * i + 1] = -1.0f;  // not read
      img.rgba32f[4 * i + 3] = depth_to_color(expect_a[i], fmt);
    }
    ctx.draw_buffer(1);
    ctx.draw_pixels(img);
    ctx.copy_color_to_depth(1, 0, 0);
    ctx.copy_color_to_depth(1, 3, 1);
    EXPECT_EQ(ctx.read_depth(0).values, expect_r) << to_string(fmt);
    EXPECT_EQ(ctx.read_depth(1).values, expect_a) << to_string(fmt);
  }
}

// Depth through an RGBA8 colour buffer keeps 8 bits: within 1/510 of the depth, for any format.
TEST(ColorToDepth, ThroughRgba8TheDepthKeepsEightBits) {
  HardwareConfig hw = small();
  hw.depth_format = DepthFormat::Fixed16;
  Context ctx(hw);
  test::pixel_projection(ctx, kW, kH);
  ctx.fragment_depth_color(true);
  draw_depth_scene(ctx);  // LESS into Z buffer 0, the nearest depth as colour into colour buffer 0
  ctx.copy_color_to_depth(0, 0, 1);
  const DepthImage z = ctx.read_depth(0), back = ctx.read_depth(1);
  int inexact = 0;
  for (size_t i = 0; i < z.values.size(); ++i) {
    if (z.values[i] == 0xFFFFu) continue;  // not covered: colour 0, Z buffer ZMAX
    const double e = std::abs(z.unit(i) - back.unit(i));
    ASSERT_LE(e, 1.0 / 510.0 + 1.0 / 65535.0) << i;
    inexact += e != 0.0;
  }
  EXPECT_GT(inexact, 1000);
}

TEST(ColorToDepth, ScissorChannelClampAndCounters) {
  Context ctx(float_color(DepthFormat::Fixed16, 8, 3));
  ColorImage img;
  img.width = kW;
  img.height = kH;
  img.format = ColorFormat::RGBA32F;
  img.rgba32f.resize(4 * kW * kH);
  for (size_t i = 0; i < static_cast<size_t>(kW) * kH; ++i) {
    const float v[4] = {0.25f, -0.5f, 2.0f, std::numeric_limits<float>::quiet_NaN()};
    for (int ch = 0; ch < 4; ++ch) img.rgba32f[4 * i + ch] = v[ch];
  }
  ctx.draw_pixels(img);
  ctx.depth_clear(0, 0.5);
  ctx.depth_clear(1, 0.5);
  ctx.depth_clear(2 % ctx.config().depth_buffers, 0.5);
  ctx.scissor(5, 7, 20, 11);
  ctx.scissor_enable(true);
  ctx.reset_stats();
  ctx.copy_color_to_depth(0, 0, 0);  // 0.25
  ctx.copy_color_to_depth(0, 1, 1);  // -0.5 clamps to 0
  const UnitCounters u = ctx.stats().total;
  EXPECT_EQ(u.fullscreen_copy_ops, 2u);
  EXPECT_EQ(u.fullscreen_copy_pixels, 2u * 20u * 11u);
  const DepthImage z0 = ctx.read_depth(0), z1 = ctx.read_depth(1);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const size_t i = static_cast<size_t>(y) * kW + x;
      const bool inside = x >= 5 && x < 25 && y >= 7 && y < 18;
      EXPECT_EQ(z0.values[i],
                inside ? quantize_depth(0.25, DepthFormat::Fixed16) : quantize_depth(0.5, DepthFormat::Fixed16));
      EXPECT_EQ(z1.values[i], inside ? 0u : quantize_depth(0.5, DepthFormat::Fixed16));
    }
  ctx.scissor_enable(false);
  ctx.copy_color_to_depth(0, 2, 0);  // 2.0 clamps to ZMAX
  ctx.copy_color_to_depth(0, 3, 1);  // NaN gives 0
  EXPECT_EQ(ctx.read_depth(0).values, std::vector<uint32_t>(z0.values.size(), 0xFFFFu));
  EXPECT_EQ(ctx.read_depth(1).values, std::vector<uint32_t>(z0.values.size(), 0u));
}

TEST(ColorToDepth, Errors) {
  Context ctx(small());
  expect_error([&] { ctx.copy_color_to_depth(0, 4, 0); }, {"copy_color_to_depth", "channel 4", "[0, 3]"});
  expect_error([&] { ctx.copy_color_to_depth(0, -1, 0); }, {"copy_color_to_depth", "channel -1"});
  expect_error([&] { ctx.copy_color_to_depth(2, 0, 0); }, {"copy_color_to_depth", "colour buffer 2 is not configured"});
  expect_error([&] { ctx.copy_color_to_depth(0, 0, 2); }, {"copy_color_to_depth", "Z buffer 2 is not configured"});
}

// ---- draw_pixels ----

ColorImage pattern_image(ColorFormat fmt) {
  ColorImage img;
  img.width = kW;
  img.height = kH;
  img.format = fmt;
  const size_t n = static_cast<size_t>(kW) * kH;
  for (size_t i = 0; i < n; ++i)
    for (int ch = 0; ch < 4; ++ch) {
      if (fmt == ColorFormat::RGBA8)
        img.rgba8.push_back(static_cast<uint8_t>((i * 7 + static_cast<size_t>(ch) * 61) & 0xFF));
      else img.rgba32f.push_back(static_cast<float>(i) * 0.01f - 3.0f + static_cast<float>(ch) * 1e-3f);
    }
  return img;
}

// No blending, no depth or stencil test, only the write mask and the scissor, into the current
// draw buffer; counted.
ColorImage draw_pixels_run(ColorFormat fmt, int tile, int threads, UnitCounters* counters = nullptr) {
  HardwareConfig hw = small(tile, threads);
  hw.color_format = fmt;
  Context ctx(hw);
  ctx.draw_buffer(1);
  ctx.clear_color({0.5f, 0.25f, 0.75f, 1.0f});
  ctx.clear(kClearColor);
  ctx.clear_stencil(0);
  ctx.clear(kClearStencil | kClearDepth);
  ctx.blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
  ctx.depth_function(0, CompareFunc::Never);
  ctx.stencil(CompareFunc::Equal, 5, ThesisStencilPass::Keep, 0);  // fails everywhere
  ctx.scissor(3, 4, 30, 21);
  ctx.scissor_enable(true);
  ctx.color_write_mask(fmt == ColorFormat::RGBA8 ? 0xF0FF0F0Fu : 0xFF00FF00u);  // RGBA32F: G and A
  ctx.reset_stats();
  ctx.draw_pixels(pattern_image(fmt));
  if (counters) *counters = ctx.stats().total;
  EXPECT_FALSE(ctx.has_color_buffer(0));  // only the draw buffer was touched
  return ctx.read_color(1);
}

TEST(DrawPixels, WritesThroughTheWriteMaskAndTheScissorOnly) {
  for (ColorFormat fmt : {ColorFormat::RGBA8, ColorFormat::RGBA32F}) {
    UnitCounters u;
    const ColorImage got = draw_pixels_run(fmt, 16, 2, &u);
    const ColorImage img = pattern_image(fmt);
    EXPECT_EQ(u.fullscreen_draw_pixels_ops, 1u);
    EXPECT_EQ(u.fullscreen_draw_pixels_pixels, 30u * 21u);
    EXPECT_EQ(u.color_writes, 30u * 21u);
    EXPECT_EQ(u.blend_fragments + u.depth_tests + u.stencil_tests + u.raster_fragments, 0u);
    const float clear[4] = {0.5f, 0.25f, 0.75f, 1.0f};
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const size_t i = static_cast<size_t>(y) * kW + x;
        const bool inside = x >= 3 && x < 33 && y >= 4 && y < 25;
        if (fmt == ColorFormat::RGBA8) {
          uint32_t g, src;
          std::memcpy(&g, &got.rgba8[4 * i], 4);
          std::memcpy(&src, &img.rgba8[4 * i], 4);
          const uint32_t old = pack8({unorm8(clear[0]), unorm8(clear[1]), unorm8(clear[2]), unorm8(clear[3])});
          ASSERT_EQ(g, inside ? (old & ~0xF0FF0F0Fu) | (src & 0xF0FF0F0Fu) : old) << x << "," << y;
        } else {
          for (int ch = 0; ch < 4; ++ch) {
            const bool written = inside && (ch == 1 || ch == 3);
            ASSERT_EQ(got.rgba32f[4 * i + ch], written ? img.rgba32f[4 * i + ch] : clear[ch]) << x << "," << y;
          }
        }
      }
  }
}

TEST(DrawPixels, SameBitsForEveryTileSizeAndThreadCount) {
  for (ColorFormat fmt : {ColorFormat::RGBA8, ColorFormat::RGBA32F}) {
    const ColorImage ref = draw_pixels_run(fmt, 64, 1);
    for (int tile : {8, 24, 256})
      for (int threads : {1, 3}) {
        const ColorImage got = draw_pixels_run(fmt, tile, threads);
        EXPECT_EQ(got.rgba8, ref.rgba8);
        EXPECT_EQ(got.rgba32f, ref.rgba32f);
      }
  }
}

TEST(DrawPixels, RefusesAnImageOfAnotherSizeOrFormat) {
  Context ctx(small());
  ColorImage img = pattern_image(ColorFormat::RGBA8);
  img.width = kW - 1;
  expect_error([&] { ctx.draw_pixels(img); }, {"draw_pixels", "47x40", "48x40"});
  img = pattern_image(ColorFormat::RGBA32F);
  expect_error([&] { ctx.draw_pixels(img); }, {"draw_pixels", "rgba32f", "rgba8"});
  img = pattern_image(ColorFormat::RGBA8);
  img.rgba8.pop_back();
  expect_error([&] { ctx.draw_pixels(img); }, {"draw_pixels", "holds 7679 values", "has 7680"});
  EXPECT_NO_THROW(ctx.draw_pixels(ctx.read_color(0)));  // a readback is a valid image
}

// ---- depth clears ----

TEST(DepthClears, CountTheClearsThatClearAZBuffer) {
  HardwareConfig hw = small();
  hw.depth_buffers = 3;
  Context ctx(hw);
  auto depth_clears = [&] {
    const uint64_t n = ctx.stats().total.fullscreen_depth_clears;
    ctx.reset_stats();
    return n;
  };
  ctx.clear(kClearColor);
  EXPECT_EQ(depth_clears(), 0u);
  ctx.clear(kClearDepth);  // all three Z buffers, one operation
  EXPECT_EQ(depth_clears(), 1u);
  ctx.clear(kClearColor | kClearDepth | kClearStencil);
  EXPECT_EQ(depth_clears(), 1u);
  ctx.depth_clear(1, 0.0);
  ctx.depth_clear(2, 1.0);
  EXPECT_EQ(depth_clears(), 2u);
  ctx.clear(kClearStencil);
  ctx.copy_depth(0, 1);
  EXPECT_EQ(depth_clears(), 0u);
}

}  // namespace
}  // namespace onyx
