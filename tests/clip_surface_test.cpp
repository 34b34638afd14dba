// Clipping and transparency surfaces (techniques/clip_surface.hpp, chapter 8). A clip surface
// removes exactly the geometry in front of its farthest layer: pixel for pixel the same image
// and DRAWBUF depth as the scene cut analytically (trimmed polygons, user clip planes); nothing
// is removed where it covers no pixel; a concave clip surface and a self-overlapping one (the
// farthest Z wins, in any drawing order); the wireframe's depth test; the transparency surface
// equals the cut-away geometry composited over the clip rendering; too few Z buffers are refused
// before drawing; the bits do not depend on tiles or threads.
//
// Why the comparisons with the analytic cut are exact. The clip surface decides per sample, by
// comparing the object's quantized depth with CLIPBUF's; a geometric cut (a trimmed polygon, or
// a user clip plane, whose new vertices are computed in floating point and snapped to the
// sub-pixel grid) decides by the coverage of the cut edge. The two agree at every sample whose
// centre is farther from the cut line than the snap error (1/512 pixel at 8 sub-pixel bits)
// plus what a depth step amounts to in pixels (here ~1e-5). So the exact tests put every cut
// line on a pixel boundary -- objects are screen-aligned quads at depths where the slanted clip
// surfaces cross them at integer x -- and every pixel centre is half a pixel from the cut: the
// trimmed rectangles have the same coverage and the same constant depth as the kept parts, and
// the three renderings are bit-identical. In general position (GeneralPositionDiffersOnlyAtTheCut)
// the two may differ only at samples within a pixel of a cut line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "framebuffer/units.hpp"
#include "pipeline/context.hpp"
#include "techniques/clip_surface.hpp"
#include "tests/support/hardware.hpp"
#include "tests/support/pixels.hpp"
#include "tests/support/quad.hpp"

namespace onyx {
namespace {

constexpr int kW = 64, kH = 48;
using test::Quad;

// A clip surface piece: the rectangle [x0, x1] x [y0, y1] at eye distance a + b x + c y.
struct Slant {
  float x0, y0, x1, y1;
  float a, b, c;
  float depth(float x, float y) const { return a + b * x + c * y; }
  void draw(Context& ctx) const {
    const glm::vec3 p[4] = {
        {x0, y0, -depth(x0, y0)}, {x1, y0, -depth(x1, y0)}, {x1, y1, -depth(x1, y1)}, {x0, y1, -depth(x0, y1)}};
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    VertexInput v;
    v.positions = p;
    ctx.draw_triangles(v, idx);
  }
  // The user clip plane keeping what lies beyond it (eye distance -z > a + b x + c y), in eye
  // coordinates (identity modelview).
  glm::vec4 plane() const { return {-b, -c, -1.0f, -a}; }
};

struct ClipScene {
  std::vector<Quad> objects;  // opaque colours
  std::vector<Slant> clip;
};

HardwareConfig hw_with(int depth_buffers, int tile = 16, int threads = 2) {
  HardwareConfig hw = test::tiled_hw(kW, kH, tile, threads);
  hw.depth_buffers = depth_buffers;
  return hw;
}

void clear_colour(Context& ctx) {
  ctx.clear_color({0.0f, 0.0f, 0.0f, 0.0f});
  ctx.clear(kClearColor);
}

ClipSurfaceScene scene_of(const ClipScene& s) {
  ClipSurfaceScene c;
  c.draw_clip_surface = [&s](Context& ctx) {
    for (const Slant& p : s.clip) p.draw(ctx);
  };
  c.draw_scene = [&s](Context& ctx, int) {
    for (const Quad& q : s.objects) q.draw(ctx);
  };
  return c;
}

struct Image {
  std::vector<uint8_t> color;
  std::vector<uint32_t> depth;  // Z buffer 0 (DRAWBUF)
};

Image read(Context& ctx) { return {ctx.read_color(0).rgba8, ctx.read_depth(0).values}; }

Image clipped(const ClipScene& s, uint64_t* clip_fragments = nullptr, int tile = 16, int threads = 2) {
  Context ctx(hw_with(2, tile, threads));
  test::pixel_projection(ctx, kW, kH);
  clear_colour(ctx);
  const ClipSurfaceResult r = render_clip_surface(ctx, scene_of(s), {});
  if (clip_fragments) *clip_fragments = r.clip_fragments;
  return read(ctx);
}

// Ordinary Z buffering (buffer 0 LESS) of `objects`, optionally with user clip planes.
Image plain(const std::vector<Quad>& objects, const std::vector<glm::vec4>& planes = {}) {
  Context ctx(hw_with(2));
  test::pixel_projection(ctx, kW, kH);
  clear_colour(ctx);
  ctx.clear(kClearDepth);
  for (size_t i = 0; i < planes.size(); ++i) {
    ctx.clip_plane(static_cast<int>(i), planes[i]);
    ctx.clip_plane_enable(static_cast<int>(i), true);
  }
  for (const Quad& q : objects) q.draw(ctx);
  return read(ctx);
}

// The part of q whose x lies in [lo, hi) (the cut lines are at integer x, between samples).
void keep_x(std::vector<Quad>& out, const Quad& q, float lo, float hi) {
  Quad k = q;
  k.x0 = std::max(q.x0, lo);
  k.x1 = std::min(q.x1, hi);
  if (k.x0 < k.x1) out.push_back(k);
}

uint32_t pixel(const std::vector<uint8_t>& rgba, int x, int y) { return test::rgba8_word(rgba, kW, x, y); }

int differing_pixels(const Image& a, const Image& b) {
  int n = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) n += pixel(a.color, x, y) != pixel(b.color, x, y);
  return n;
}

// Four overlapping quads at distances 3, 6, 9, 12 and a background at 15, not in depth order.
std::vector<Quad> stack() {
  return {{20, 34, 60, 46, -12.0f, {0.9f, 0.8f, 0.1f, 1.0f}},
          {2, 4, 30, 44, -3.0f, {0.9f, 0.1f, 0.1f, 1.0f}},
          {0, 0, kW, kH, -15.0f, {0.4f, 0.4f, 0.4f, 1.0f}},
          {6, 24, 62, 30, -9.0f, {0.1f, 0.2f, 0.9f, 1.0f}},
          {10, 12, 50, 20, -6.0f, {0.1f, 0.8f, 0.2f, 1.0f}}};
}

// The slanted clip surface of the exact tests: distance 2 + x / 4, crossing the stack's depths d
// at x = 4 (d - 2) = 4, 16, 28, 40, 52; beyond x = 52 even the background is cut.
Slant slanted(float y0, float y1) { return {0, y0, kW, y1, 2.0f, 0.25f, 0.0f}; }

TEST(ClipSurface, RemovesExactlyTheGeometryInFrontOfIt) {
  ClipScene s{stack(), {slanted(0, kH)}};
  uint64_t fragments = 0;
  const Image got = clipped(s, &fragments);
  EXPECT_EQ(fragments, static_cast<uint64_t>(kW * kH));  // one fragment per pixel covered
  // The analytic cut as trimmed polygons: quad at distance d keeps x < 4 (d - 2).
  std::vector<Quad> trimmed;
  for (const Quad& q : s.objects) keep_x(trimmed, q, 0.0f, 4.0f * (-q.z - 2.0f));
  const Image want = plain(trimmed);
  EXPECT_EQ(got.color, want.color);
  EXPECT_EQ(got.depth, want.depth);
  // And as a user clip plane equal to the clip surface's plane.
  const Image by_plane = plain(s.objects, {s.clip[0].plane()});
  EXPECT_EQ(by_plane.color, want.color);
  EXPECT_EQ(by_plane.depth, want.depth);
  // The cut did something: much of the stack, and the background beyond x = 52, is gone.
  EXPECT_GT(differing_pixels(got, plain(s.objects)), kW * kH / 3);
  EXPECT_EQ(pixel(got.color, 60, 2), 0u);                                  // everything cut: the cleared colour
  EXPECT_EQ(pixel(got.color, 2, 2), pixel(plain(s.objects).color, 2, 2));  // in front of all: kept
}

TEST(ClipSurface, RemovesNothingWhereItCoversNoPixel) {
  // The clip surface covers only rows 8..39 (and so not the pixels of the other rows).
  ClipScene s{stack(), {slanted(8, 40)}};
  uint64_t fragments = 0;
  const Image got = clipped(s, &fragments);
  EXPECT_EQ(fragments, static_cast<uint64_t>(kW * 32));
  const Image whole = plain(s.objects);
  int inside_changed = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const size_t i = static_cast<size_t>(y) * kW + x;
      if (y < 8 || y >= 40) {
        EXPECT_EQ(pixel(got.color, x, y), pixel(whole.color, x, y)) << x << "," << y;
        EXPECT_EQ(got.depth[i], whole.depth[i]) << x << "," << y;
      } else {
        inside_changed += pixel(got.color, x, y) != pixel(whole.color, x, y);
      }
    }
  EXPECT_GT(inside_changed, 500);
  // Inside the band, the trimmed polygons again.
  std::vector<Quad> trimmed;
  for (const Quad& q : s.objects) {
    Quad below = q, above = q, band = q;
    below.y1 = std::min(q.y1, 8.0f);
    above.y0 = std::max(q.y0, 40.0f);
    band.y0 = std::max(q.y0, 8.0f);
    band.y1 = std::min(q.y1, 40.0f);
    if (below.y0 < below.y1) trimmed.push_back(below);
    if (above.y0 < above.y1) trimmed.push_back(above);
    if (band.y0 < band.y1) keep_x(trimmed, band, 0.0f, 4.0f * (-q.z - 2.0f));
  }
  const Image want = plain(trimmed);
  EXPECT_EQ(got.color, want.color);
  EXPECT_EQ(got.depth, want.depth);
}

TEST(ClipSurface, CutsWhatLiesOnItAndIgnoresTheCallersCulling) {
  // Clip surface at distance 10 over [8, 32] x [8, 40], given clockwise (back-facing) while the
  // caller culls back faces: the technique draws it with culling off. A quad at exactly its
  // depth is cut (kept only strictly beyond, GREATER), one just beyond it is kept.
  const std::vector<Quad> objects = {{0, 0, kW, kH, -19.0f, {0.4f, 0.4f, 0.4f, 1.0f}},
                                     {0, 16, 40, 24, -10.0f, {0.9f, 0.1f, 0.1f, 1.0f}},
                                     {0, 28, 40, 36, -10.25f, {0.1f, 0.8f, 0.2f, 1.0f}}};
  ClipScene s{objects, {{32, 8, 8, 40, 10.0f, 0.0f, 0.0f}}};  // x0 > x1: clockwise
  Context ctx(hw_with(2));
  test::pixel_projection(ctx, kW, kH);
  clear_colour(ctx);
  ctx.cull_face(CullMode::Back);
  const ClipSurfaceResult r = render_clip_surface(ctx, scene_of(s), {});
  EXPECT_EQ(r.clip_fragments, 24u * 32u);
  const Image got = read(ctx);
  const Image whole = plain(objects);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const bool on_red = y >= 16 && y < 24 && x < 40, in_clip = x >= 8 && x < 32 && y >= 8 && y < 40;
      if (on_red && in_clip) {
        EXPECT_EQ(pixel(got.color, x, y), pixel(whole.color, 0, 0)) << x << "," << y;  // the background
      } else {
        EXPECT_EQ(pixel(got.color, x, y), pixel(whole.color, x, y)) << x << "," << y;
      }
    }
}

TEST(ClipSurface, ConcaveClipSurface) {
  // A trough open towards the eye: distance 18 - |x - 32| / 2 (two pieces meeting at x = 32).
  // What it keeps, the union of two half-spaces, is not convex: no set of user clip planes
  // gives it. A quad at distance d keeps |x - 32| > 2 (18 - d).
  std::vector<Quad> objects = {{0, 0, kW, kH, -19.0f, {0.4f, 0.4f, 0.4f, 1.0f}},
                               {2, 4, 62, 20, -4.0f, {0.9f, 0.1f, 0.1f, 1.0f}},
                               {0, 14, 64, 30, -8.0f, {0.1f, 0.8f, 0.2f, 1.0f}},
                               {4, 26, 60, 40, -12.0f, {0.1f, 0.2f, 0.9f, 1.0f}},
                               {8, 34, 56, 48, -16.0f, {0.9f, 0.8f, 0.1f, 1.0f}}};
  ClipScene s{objects, {{0, 0, 32, kH, 2.0f, 0.5f, 0.0f}, {32, 0, kW, kH, 34.0f, -0.5f, 0.0f}}};
  uint64_t fragments = 0;
  const Image got = clipped(s, &fragments);
  EXPECT_EQ(fragments, static_cast<uint64_t>(kW * kH));  // the two pieces share their edge
  std::vector<Quad> trimmed;
  for (const Quad& q : objects) {
    const float w = 2.0f * (18.0f + q.z);
    keep_x(trimmed, q, 0.0f, 32.0f - w);
    keep_x(trimmed, q, 32.0f + w, static_cast<float>(kW));
  }
  const Image want = plain(trimmed);
  EXPECT_EQ(got.color, want.color);
  EXPECT_EQ(got.depth, want.depth);
  // The two outer pieces of the red quad are kept, its middle is cut.
  EXPECT_EQ(pixel(got.color, 2, 10), pixel(plain(objects).color, 2, 10));
  EXPECT_EQ(pixel(got.color, 61, 10), pixel(plain(objects).color, 61, 10));
  EXPECT_NE(pixel(got.color, 32, 10), pixel(plain(objects).color, 32, 10));
}

TEST(ClipSurface, FarthestLayerWinsInAnyOrder) {
  // Two full-screen planes crossing at x = 32: distances 2 + x / 4 and 18 - x / 4. Every pixel
  // is covered twice; the farther layer cuts, whichever is drawn first. What it keeps (the
  // intersection of two half-spaces) is what the two user clip planes keep.
  std::vector<Quad> objects = {{0, 0, kW, kH, -19.0f, {0.4f, 0.4f, 0.4f, 1.0f}},
                               {0, 2, 64, 14, -11.0f, {0.9f, 0.1f, 0.1f, 1.0f}},
                               {0, 10, 64, 26, -13.0f, {0.1f, 0.8f, 0.2f, 1.0f}},
                               {0, 22, 64, 38, -15.0f, {0.1f, 0.2f, 0.9f, 1.0f}},
                               {0, 34, 64, 46, -17.0f, {0.9f, 0.8f, 0.1f, 1.0f}}};
  const Slant rising{0, 0, kW, kH, 2.0f, 0.25f, 0.0f}, falling{0, 0, kW, kH, 18.0f, -0.25f, 0.0f};
  uint64_t frag_a = 0, frag_b = 0;
  const Image a = clipped({objects, {rising, falling}}, &frag_a);
  const Image b = clipped({objects, {falling, rising}}, &frag_b);
  EXPECT_EQ(a.color, b.color);
  EXPECT_EQ(a.depth, b.depth);
  // The second layer passes GREATER on the half where it is the farther one.
  EXPECT_EQ(frag_a, static_cast<uint64_t>(kW * kH + kW * kH / 2));
  EXPECT_EQ(frag_b, frag_a);
  const Image by_planes = plain(objects, {rising.plane(), falling.plane()});
  EXPECT_EQ(a.color, by_planes.color);
  EXPECT_EQ(a.depth, by_planes.depth);
  // A quad at distance d keeps 4 (18 - d) < x < 4 (d - 2).
  std::vector<Quad> trimmed;
  for (const Quad& q : objects) keep_x(trimmed, q, 4.0f * (18.0f + q.z), 4.0f * (-q.z - 2.0f));
  const Image want = plain(trimmed);
  EXPECT_EQ(a.color, want.color);
  EXPECT_EQ(a.depth, want.depth);
  // Only the nearer layer would cut less: the farthest one is the one in effect.
  EXPECT_NE(a.color, clipped({objects, {rising}}).color);
}

TEST(ClipSurface, GeneralPositionDiffersOnlyAtTheCut) {
  // A clip plane at a general slant: distance 3.3 + 0.17 x + 0.11 y, crossing the quads off the
  // pixel grid. Against a user clip plane, a pixel may differ only within a pixel of a cut line.
  std::vector<Quad> objects = {{0, 0, kW, kH, -19.8f, {0.4f, 0.4f, 0.4f, 1.0f}},
                               {1.3f, 2.7f, 47.1f, 31.2f, -5.1f, {0.9f, 0.1f, 0.1f, 1.0f}},
                               {9.6f, 11.4f, 61.9f, 24.8f, -8.7f, {0.1f, 0.8f, 0.2f, 1.0f}},
                               {3.2f, 19.9f, 58.4f, 44.3f, -12.4f, {0.1f, 0.2f, 0.9f, 1.0f}},
                               {14.7f, 6.1f, 63.0f, 47.5f, -16.2f, {0.9f, 0.8f, 0.1f, 1.0f}}};
  const Slant clip{0, 0, kW, kH, 3.3f, 0.17f, 0.11f};
  const Image got = clipped({objects, {clip}});
  const Image by_plane = plain(objects, {clip.plane()});
  const Image whole = plain(objects);
  const double grad = std::sqrt(0.17 * 0.17 + 0.11 * 0.11);
  int cut = 0, near_a_cut_line = 0, mismatches = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const double cx = x + 0.5, cy = y + 0.5;
      bool near_line = false;
      for (const Quad& q : objects)
        near_line = near_line || (q.covers(x, y) &&
                                  std::abs(-q.z - clip.depth(static_cast<float>(cx), static_cast<float>(cy))) < grad);
      near_a_cut_line += near_line;
      cut += pixel(got.color, x, y) != pixel(whole.color, x, y);
      if (pixel(got.color, x, y) != pixel(by_plane.color, x, y)) {
        ++mismatches;
        EXPECT_TRUE(near_line) << "pixel " << x << "," << y << " differs away from every cut line";
      }
    }
  EXPECT_GT(cut, 600);
  EXPECT_LE(mismatches, near_a_cut_line);
}

// ---- the wireframe ----

TEST(ClipSurface, WireframeIsDepthTestedAgainstTheClipRendering) {
  // A clip surface at distance 10 over [8, 32] x [8, 40]; a red quad at 5 inside it (cut away),
  // a green block at 4 and a grey block at 14 outside it (kept), a background at 19. The
  // wireframe callback draws one horizontal line at distance 10 across the screen, row 24,
  // columns 2..61: it runs off the clip surface, so that its depth test can be seen. It must
  // show where the clip removed the red quad (the line was behind it before the clip), over the
  // grey block and the background, and be hidden behind the green block; and write no depth.
  ClipScene s{{{0, 0, kW, kH, -19.0f, {0.4f, 0.4f, 0.4f, 1.0f}},
               {10, 20, 30, 28, -5.0f, {0.9f, 0.1f, 0.1f, 1.0f}},
               {40, 16, 56, 32, -4.0f, {0.1f, 0.8f, 0.2f, 1.0f}},
               {34, 20, 39, 30, -14.0f, {0.6f, 0.6f, 0.6f, 1.0f}}},
              {{8, 8, 32, 40, 10.0f, 0.0f, 0.0f}}};
  const glm::vec4 wire_colour(1.0f, 1.0f, 1.0f, 1.0f);
  const uint32_t wire = 0xFFFFFFFFu;
  auto run = [&](bool wireframe, FrameStats* stats) {
    Context ctx(hw_with(2));
    test::pixel_projection(ctx, kW, kH);
    clear_colour(ctx);
    ClipSurfaceScene c = scene_of(s);
    c.draw_clip_wireframe = [&](Context& cx) {
      const glm::vec3 p[2] = {{2.25f, 24.25f, -10.0f}, {61.75f, 24.25f, -10.0f}};
      const glm::vec4 col[2] = {wire_colour, wire_colour};
      VertexInput v;
      v.positions = p;
      v.colors = col;
      cx.draw_lines(v);
    };
    ClipSurfaceOptions o;
    o.wireframe = wireframe;
    render_clip_surface(ctx, c, o);
    if (stats) *stats = ctx.stats();
    return read(ctx);
  };
  FrameStats with_stats, without_stats;
  const Image with = run(true, &with_stats), without = run(false, &without_stats);
  EXPECT_EQ(with.depth, without.depth);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const bool on_line = y == 24 && x >= 2 && x <= 61;
      const bool behind_green = x >= 40 && x < 56;
      if (on_line && !behind_green) {
        EXPECT_EQ(pixel(with.color, x, y), wire) << x << "," << y;
      } else {
        EXPECT_EQ(pixel(with.color, x, y), pixel(without.color, x, y)) << x << "," << y;
      }
    }
  // Before the wireframe, (20, 24) shows the background: the red quad in front of the line is cut.
  EXPECT_EQ(pixel(without.color, 20, 24), pack8({unorm8(0.4f), unorm8(0.4f), unorm8(0.4f), 255}));
  EXPECT_EQ(with_stats.pass_count(PassKind::Overlay), 1);
  EXPECT_EQ(without_stats.pass_count(PassKind::Overlay), 0);
}

// ---- the transparency surface ----

bool back_to_front(TransparencyMethod m) { return m == TransparencyMethod::Btf2 || m == TransparencyMethod::Btf1; }

uint32_t pack(const glm::vec4& c) { return pack8({unorm8(c.r), unorm8(c.g), unorm8(c.b), unorm8(c.a)}); }

// The stored depth of a screen-aligned quad (read back from a rendering of it alone).
uint32_t stored_depth(const Quad& q) {
  Context ctx(hw_with(2));
  test::pixel_projection(ctx, kW, kH);
  ctx.clear(kClearDepth);
  q.draw(ctx);
  return ctx.read_depth(0).values[static_cast<size_t>(q.y0) * kW + static_cast<size_t>(q.x0)];
}

// `fragments` (nearest last) composited over `base` under the method's rules.
uint32_t composite(TransparencyMethod m, uint32_t base, const std::vector<const Quad*>& back_to_front_hits,
                   const std::vector<glm::vec4>& colours, const std::vector<Quad>& objects) {
  auto colour_of = [&](const Quad* q) { return pack(colours[static_cast<size_t>(q - objects.data())]); };
  if (back_to_front(m)) {
    BlendState over;
    over.color = over.alpha = {BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha, BlendEquation::Add};
    uint32_t c = base;
    for (const Quad* q : back_to_front_hits) c = blend8(over, colour_of(q), c);
    return c;
  }
  BlendState gather;
  gather.color = {BlendFactor::SrcAlphaTimesOneMinusDstAlpha, BlendFactor::One, BlendEquation::Add};
  gather.alpha = {BlendFactor::OneMinusDstAlpha, BlendFactor::One, BlendEquation::Add};
  uint32_t acc = 0;
  for (auto it = back_to_front_hits.rbegin(); it != back_to_front_hits.rend(); ++it)
    acc = blend8(gather, colour_of(*it), acc);
  BlendState under;
  under.color = under.alpha = {BlendFactor::OneMinusDstAlpha, BlendFactor::One, BlendEquation::Add};
  return blend8(under, base, acc);
}

struct TransparentSetup {
  std::vector<Quad> objects;
  std::vector<glm::vec4> transparent;  // each object's colour as a transparent surface
  Slant clip;
};

TransparentSetup transparent_setup() {
  TransparentSetup t;
  t.objects = stack();
  t.clip = slanted(8, 40);
  for (size_t i = 0; i < t.objects.size(); ++i) {
    glm::vec4 c = t.objects[i].color;
    c.a = 0.3f + 0.1f * static_cast<float>(i);
    t.transparent.push_back(c);
  }
  return t;
}

struct Rendered {
  ClipSurfaceResult result;
  std::vector<uint8_t> color;
  std::vector<uint32_t> drawbuf;
};

void wire_outline(Context& ctx) {  // the clip surface's outline, in white
  const Slant s = slanted(8, 40);
  const glm::vec3 p[4] = {{s.x0 + 0.25f, s.y0 + 0.25f, -s.depth(s.x0, s.y0)},
                          {s.x1 - 0.25f, s.y0 + 0.25f, -s.depth(s.x1, s.y0)},
                          {s.x1 - 0.25f, s.y1 - 0.25f, -s.depth(s.x1, s.y1)},
                          {s.x0 + 0.25f, s.y1 - 0.25f, -s.depth(s.x0, s.y1)}};
  const glm::vec4 c[4] = {glm::vec4(1.0f), glm::vec4(1.0f), glm::vec4(1.0f), glm::vec4(1.0f)};
  const uint32_t idx[8] = {0, 1, 1, 2, 2, 3, 3, 0};
  VertexInput v;
  v.positions = p;
  v.colors = c;
  ctx.draw_lines(v, idx);
}

Rendered render_mode(const TransparentSetup& t, const HardwareConfig& hw, ClipSurfaceOptions o) {
  Context ctx(hw);
  test::pixel_projection(ctx, kW, kH);
  clear_colour(ctx);
  ClipSurfaceScene c;
  c.draw_clip_surface = [&t](Context& cx) { t.clip.draw(cx); };
  c.draw_scene = [&t](Context& cx, int) {
    for (const Quad& q : t.objects) q.draw(cx);
  };
  for (size_t i = 0; i < t.objects.size(); ++i) {
    Quad q = t.objects[i];
    q.color = t.transparent[i];
    c.transparent_segments.push_back([q](Context& cx) { q.draw(cx); });
  }
  c.draw_clip_wireframe = wire_outline;
  Rendered r;
  r.result = render_clip_surface(ctx, c, o);
  r.color = ctx.read_color(0).rgba8;
  r.drawbuf = ctx.read_depth(kClipDrawBuffer).values;
  return r;
}

TEST(TransparencySurface, IsTheCutAwayGeometryCompositedOverTheClip) {
  const TransparentSetup t = transparent_setup();
  std::vector<uint32_t> depth_of;
  for (const Quad& q : t.objects) depth_of.push_back(stored_depth(q));
  for (TransparencyMethod m :
       {TransparencyMethod::Btf2, TransparencyMethod::Btf1, TransparencyMethod::FtbTz, TransparencyMethod::FtbCopy}) {
    SCOPED_TRACE(to_string(m));
    ClipSurfaceOptions o;
    o.transparency.method = m;
    const HardwareConfig hw = hw_with(clip_surface_depth_buffers({ClipMode::Transparent, true, o.transparency, {}}));
    o.mode = ClipMode::Clip;
    const Rendered clip = render_mode(t, hw, o);  // the clip rendering, its wireframe included
    o.mode = ClipMode::Transparent;
    const Rendered got = render_mode(t, hw, o);
    EXPECT_TRUE(got.result.transparency.complete);
    EXPECT_EQ(got.result.clip_fragments, clip.result.clip_fragments);
    int mismatches = 0, composited = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const size_t i = static_cast<size_t>(y) * kW + x;
        std::vector<const Quad*> hits;  // nearer than the clip rendering: what the clip cut away
        for (size_t k = 0; k < t.objects.size(); ++k)
          if (t.objects[k].covers(x, y) && depth_of[k] < clip.drawbuf[i]) hits.push_back(&t.objects[k]);
        std::sort(hits.begin(), hits.end(), [](const Quad* a, const Quad* b) { return a->z < b->z; });
        if (y < 8 || y >= 40) {
          EXPECT_TRUE(hits.empty());  // outside the clip surface nothing was cut
        }
        composited += !hits.empty();
        const uint32_t want = composite(m, pixel(clip.color, x, y), hits, t.transparent, t.objects);
        mismatches += (pixel(got.color, x, y) & 0x00FFFFFFu) != (want & 0x00FFFFFFu);
      }
    EXPECT_EQ(mismatches, 0);
    EXPECT_GT(composited, 800);
    EXPECT_EQ(got.result.transparency.layers, 2);  // at most two quads are cut at a pixel
  }
}

TEST(TransparencySurface, FtbDzRedrawsTheClipRenderingAndEqualsFtbTz) {
  // ftb-dz redraws the opaque depth every iteration: the clip rendering, beyond CLIPBUF, which
  // it must leave alone. Its arithmetic is ftb-tz's, so the bits are the same.
  const TransparentSetup t = transparent_setup();
  ClipSurfaceOptions dz, tz;
  dz.mode = tz.mode = ClipMode::Transparent;
  dz.transparency.method = TransparencyMethod::FtbDz;
  tz.transparency.method = TransparencyMethod::FtbTz;
  const auto a = render_mode(t, hw_with(3), dz);
  const auto b = render_mode(t, hw_with(3), tz);
  EXPECT_EQ(a.result.transparency.layers, 2);
  EXPECT_EQ(a.result.transparency.layers, b.result.transparency.layers);
  EXPECT_EQ(a.color, b.color);
  EXPECT_THROW(render_mode(t, hw_with(2), dz), Error);  // three Z buffers: DRAWBUF, CLIPBUF, PREVIOUS
}

// ---- errors ----

TEST(ClipSurface, TooFewZBuffersAreRefusedBeforeDrawing) {
  const TransparentSetup t = transparent_setup();
  auto message = [&](const HardwareConfig& hw, const ClipSurfaceOptions& o, uint64_t* fragments) {
    Context ctx(hw);
    test::pixel_projection(ctx, kW, kH);
    ClipSurfaceScene c;
    c.draw_clip_surface = [&t](Context& cx) { t.clip.draw(cx); };
    c.draw_scene = [&t](Context& cx, int) {
      for (const Quad& q : t.objects) q.draw(cx);
    };
    std::string msg = "no error";
    try {
      render_clip_surface(ctx, c, o);
    } catch (const Error& e) {
      msg = e.what();
    }
    *fragments = ctx.stats().total.raster_fragments + ctx.stats().total.fullscreen_clears;
    return msg;
  };
  uint64_t work = 0;
  const std::string clip = message(hw_with(1), {}, &work);
  EXPECT_NE(clip.find("clipping surface needs 2 Z buffers"), std::string::npos) << clip;
  EXPECT_EQ(work, 0u);
  ClipSurfaceOptions o;
  o.mode = ClipMode::Transparent;
  o.transparency.method = TransparencyMethod::FtbTz;
  const std::string tz = message(hw_with(2), o, &work);
  EXPECT_NE(tz.find("transparency surface (ftb-tz) needs 3 Z buffers"), std::string::npos) << tz;
  EXPECT_EQ(work, 0u);
  o.transparency.method = TransparencyMethod::FtbCopy;
  EXPECT_NE(message(hw_with(2), o, &work).find("3 Z buffers"), std::string::npos);
  // What the table in the header promises is enough.
  for (TransparencyMethod m :
       {TransparencyMethod::Btf2, TransparencyMethod::Btf1, TransparencyMethod::FtbTz, TransparencyMethod::FtbCopy}) {
    o.transparency.method = m;
    EXPECT_EQ(message(hw_with(clip_surface_depth_buffers(o)), o, &work), "no error") << to_string(m);
  }
  EXPECT_EQ(clip_surface_depth_buffers({}), 2);
}

TEST(ClipSurface, MissingCallbacksAreErrors) {
  Context ctx(hw_with(2));
  ClipSurfaceScene c;
  c.draw_scene = [](Context&, int) {};
  try {
    render_clip_surface(ctx, c, {});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("draw_clip_surface"), std::string::npos) << e.what();
  }
  c.draw_clip_surface = [](Context&) {};
  c.draw_scene = nullptr;
  try {
    render_clip_surface(ctx, c, {});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("draw_scene"), std::string::npos) << e.what();
  }
}

// ---- state and passes ----

TEST(ClipSurface, PassesAndTheStateLeftBehind) {
  const TransparentSetup t = transparent_setup();
  ClipSurfaceOptions o;
  o.mode = ClipMode::Transparent;
  Context ctx(hw_with(2));
  test::pixel_projection(ctx, kW, kH);
  ClipSurfaceScene c;
  c.draw_clip_surface = [&t](Context& cx) { t.clip.draw(cx); };
  int zbuffer_seen = -1;
  c.draw_scene = [&](Context& cx, int z) {
    zbuffer_seen = z;
    for (const Quad& q : t.objects) q.draw(cx);
  };
  for (size_t i = 0; i < t.objects.size(); ++i) {
    Quad q = t.objects[i];
    q.color = t.transparent[i];
    c.transparent_segments.push_back([q](Context& cx) { q.draw(cx); });
  }
  c.draw_clip_wireframe = wire_outline;
  const ClipSurfaceResult r = render_clip_surface(ctx, c, o);
  EXPECT_EQ(r.transparency.layers, 2);
  EXPECT_EQ(zbuffer_seen, kClipDrawBuffer);
  const FrameStats st = ctx.stats();
  ASSERT_GE(st.passes.size(), 4u);
  EXPECT_EQ(st.passes[0].kind, PassKind::DepthOnly);
  EXPECT_EQ(st.passes[1].kind, PassKind::Scene);
  EXPECT_EQ(st.passes[2].kind, PassKind::Overlay);
  EXPECT_GE(st.pass_count(PassKind::Transparency), 1);
  // The usual state: drawing a quad nearer than the background with LESS on Z buffer 0 alone
  // shows it everywhere (CLIPBUF no longer tested), colour written.
  clear_colour(ctx);
  ctx.clear(kClearDepth);
  const Quad q{0, 0, kW, kH, -1.0f, {0.5f, 0.25f, 1.0f, 1.0f}};
  q.draw(ctx);
  const ColorImage img = ctx.read_color(0);
  for (int y = 0; y < kH; y += 7)
    for (int x = 0; x < kW; x += 7) EXPECT_EQ(pixel(img.rgba8, x, y), pack(q.color));
  EXPECT_EQ(ctx.depth_write_buffer(), 0);
}

// ---- determinism ----

// A bowl in perspective (a concave clip surface), tilted quads, the transparency surface and
// the wireframe: the bits are the same for every tile size and thread count.
TEST(ClipSurface, TileAndThreadInvariance) {
  constexpr int kSlices = 16, kStacks = 6;
  std::vector<glm::vec3> bowl;
  std::vector<uint32_t> bowl_tris, bowl_lines;
  const glm::vec3 centre(0.3f, -0.2f, -6.0f);
  for (int i = 0; i <= kStacks; ++i)
    for (int j = 0; j < kSlices; ++j) {
      const float th = 1.5707963f * static_cast<float>(i) / kStacks, ph = 6.2831853f * static_cast<float>(j) / kSlices;
      bowl.push_back(centre +
                     2.2f * glm::vec3(std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), -std::sin(th)));
    }
  for (int i = 0; i < kStacks; ++i)
    for (int j = 0; j < kSlices; ++j) {
      const uint32_t a = static_cast<uint32_t>(i * kSlices + j),
                     b = static_cast<uint32_t>(i * kSlices + (j + 1) % kSlices);
      const uint32_t d = a + kSlices, e = b + kSlices;
      bowl_tris.insert(bowl_tris.end(), {a, b, e, a, e, d});
      bowl_lines.insert(bowl_lines.end(), {a, b, a, d});
    }
  struct Tilted {
    glm::vec3 p[4];
    glm::vec4 c;
  };
  std::vector<Tilted> objects;
  for (int k = 0; k < 6; ++k) {
    const float fk = static_cast<float>(k);
    const float z = -4.5f - 0.6f * fk, tilt = 0.3f * (fk - 2.5f);
    objects.push_back({{{-2.5f + 0.3f * fk, -2.0f, z - tilt},
                        {2.0f + 0.2f * fk, -1.8f, z + tilt},
                        {2.2f, 2.0f - 0.2f * fk, z + tilt},
                        {-2.4f, 1.9f, z - tilt}},
                       {0.15f * fk, 0.9f - 0.12f * fk, 0.4f + 0.1f * fk, 0.35f + 0.08f * fk}});
  }
  auto draw = [](Context& ctx, const Tilted& t, float alpha) {
    const glm::vec4 c(glm::vec3(t.c), alpha);
    const glm::vec4 cs[4] = {c, c, c, c};
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    VertexInput v;
    v.positions = t.p;
    v.colors = cs;
    ctx.draw_triangles(v, idx);
  };
  ClipSurfaceScene c;
  c.draw_clip_surface = [&](Context& ctx) {
    VertexInput v;
    v.positions = bowl;
    ctx.draw_triangles(v, bowl_tris);
  };
  c.draw_scene = [&](Context& ctx, int) {
    for (const Tilted& t : objects) draw(ctx, t, 1.0f);
  };
  for (const Tilted& t : objects) c.transparent_segments.push_back([&draw, &t](Context& ctx) { draw(ctx, t, t.c.a); });
  c.draw_clip_wireframe = [&](Context& ctx) {
    ctx.color({1.0f, 1.0f, 0.6f, 1.0f});
    VertexInput v;
    v.positions = bowl;
    ctx.draw_lines(v, bowl_lines);
  };
  ClipSurfaceOptions o;
  o.mode = ClipMode::Transparent;
  std::vector<uint8_t> first_colour;
  std::vector<uint32_t> first_depth[2];
  int first_layers = -1;
  for (int tile : {8, 16, 24, 64, 128})
    for (int threads : {1, 2, 3, 4}) {
      SCOPED_TRACE("tile " + std::to_string(tile) + " threads " + std::to_string(threads));
      Context ctx(hw_with(2, tile, threads));
      ctx.matrix_mode(MatrixMode::Projection);
      ctx.load_identity();
      ctx.perspective(60.0f, static_cast<float>(kW) / kH, 0.5f, 30.0f);
      ctx.matrix_mode(MatrixMode::ModelView);
      ctx.load_identity();
      clear_colour(ctx);
      const ClipSurfaceResult r = render_clip_surface(ctx, c, o);
      const std::vector<uint8_t> colour = ctx.read_color(0).rgba8;
      const std::vector<uint32_t> d0 = ctx.read_depth(0).values, d1 = ctx.read_depth(1).values;
      if (first_layers < 0) {
        first_colour = colour;
        first_depth[0] = d0;
        first_depth[1] = d1;
        first_layers = r.transparency.layers;
        EXPECT_GE(first_layers, 2);  // the bowl cuts through several quads
        EXPECT_GT(r.clip_fragments, 500u);
        continue;
      }
      EXPECT_EQ(colour, first_colour);
      EXPECT_EQ(d0, first_depth[0]);
      EXPECT_EQ(d1, first_depth[1]);
      EXPECT_EQ(r.transparency.layers, first_layers);
    }
}

}  // namespace
}  // namespace onyx
