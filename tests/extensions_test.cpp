// The named extensions of the transparency comparators: fragment_capture (exactly the fragments
// that pass, with the colour the blend unit receives, in an order independent of tiles and
// threads).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "framebuffer/units.hpp"
#include "pipeline/context.hpp"
#include "tests/support/quad.hpp"

namespace onyx {
namespace {

constexpr int kW = 48, kH = 40;

using test::Quad;

HardwareConfig small(int tile = 16, int threads = 2) {
  HardwareConfig hw;
  hw.width = kW;
  hw.height = kH;
  hw.tile_size = tile;
  hw.threads = threads;
  return hw;
}

void pixel_projection(Context& ctx) {
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.ortho(0, kW, 0, kH, 0.5f, 20.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
}

template <typename F>
void expect_error(F&& fn, std::initializer_list<const char*> parts) {
  try {
    fn();
    ADD_FAILURE() << "expected onyx::Error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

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
  pixel_projection(ctx);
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
    pixel_projection(ctx);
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
  pixel_projection(ctx);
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
    pixel_projection(ctx);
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
  pixel_projection(ctx);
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
  pixel_projection(ctx);
  ctx.clear_stencil(0);
  ctx.clear(kClearColor | kClearDepth | kClearStencil);
  ctx.begin_fragment_capture();
  const glm::vec3 p[6] = {{0.3f, 0.7f, -2}, {47.6f, 3.1f, -15}, {23.2f, 39.4f, -7},
                          {46.1f, 38.2f, -1}, {1.4f, 20.5f, -18}, {30.3f, 0.2f, -9}};
  const glm::vec4 c[6] = {{1, 0, 0, 0.5f}, {0, 1, 0, 0.75f}, {0, 0, 1, 0.25f},
                          {1, 1, 0, 1}, {0, 1, 1, 0.5f}, {1, 0, 1, 0.6f}};
  VertexInput v;
  v.positions = p;
  v.colors = c;
  ctx.blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
  ctx.draw_triangles(v);  // two crossing triangles: draw 0, primitives 0 and 1
  ctx.stencil(CompareFunc::None, 0, ThesisStencilPass::Inc, 0);
  ctx.depth_function(0, CompareFunc::LEqual);
  const uint32_t lines[6] = {0, 3, 1, 4, 2, 5};
  ctx.draw_lines(v, lines);  // draw 1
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

}  // namespace
}  // namespace onyx
