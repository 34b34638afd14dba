// The image_transform extension (section 3.2, appendix A): a 2D projective map of window
// coordinates after projection, depth kept.
// - identity (or no call) is bit-identical to the untransformed pipeline;
// - an integer translation shifts colour and depth exactly;
// - depth is the untransformed surface's depth at the pre-image of every pixel centre;
// - a full-screen quad warped square-to-quad covers exactly the analytic quadrilateral, with
//   perspective-correct colours;
// - the warped image is the same for every tile size, thread count and vertex rotation;
// - a mirroring map flips the facing;
// - nothing beyond the horizon is drawn, and nasty maps (near-singular, singular, zero, huge and
//   tiny scales) neither crash nor draw garbage;
// - the call is one trace line and replays bit for bit; malformed values are errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "framebuffer/units.hpp"
#include "io/image_io.hpp"
#include "pipeline/context.hpp"
#include "pipeline/replay.hpp"
#include "pipeline/trace.hpp"
#include "tests/support/errors.hpp"
#include "tests/support/hardware.hpp"

namespace onyx {
namespace {

constexpr int kW = 64, kH = 48;

HardwareConfig small(int tile = 16, int threads = 1) { return test::tiled_hw(kW, kH, tile, threads); }

using test::expect_error;

// ---- projective maps (Heckbert's square-to-quad, appendix A; column vectors) ----

glm::dvec2 apply(const glm::dmat3& h, glm::dvec2 p) {
  const glm::dvec3 r = h * glm::dvec3(p, 1.0);
  return glm::dvec2(r.x / r.z, r.y / r.z);
}
double w_of(const glm::dmat3& h, glm::dvec2 p) { return (h * glm::dvec3(p, 1.0)).z; }

// The unit square's corners (0,0), (1,0), (1,1), (0,1) to q[0..3].
glm::dmat3 square_to_quad(const glm::dvec2 q[4]) {
  const double px = q[0].x - q[1].x + q[2].x - q[3].x, py = q[0].y - q[1].y + q[2].y - q[3].y;
  double a, b, c, d, e, f, g = 0.0, h = 0.0;
  if (px == 0.0 && py == 0.0) {
    a = q[1].x - q[0].x, b = q[2].x - q[1].x, c = q[0].x;
    d = q[1].y - q[0].y, e = q[2].y - q[1].y, f = q[0].y;
  } else {
    const double dx1 = q[1].x - q[2].x, dx2 = q[3].x - q[2].x, dy1 = q[1].y - q[2].y, dy2 = q[3].y - q[2].y;
    const double den = dx1 * dy2 - dx2 * dy1;
    g = (px * dy2 - dx2 * py) / den;
    h = (dx1 * py - px * dy1) / den;
    a = q[1].x - q[0].x + g * q[1].x, b = q[3].x - q[0].x + h * q[3].x, c = q[0].x;
    d = q[1].y - q[0].y + g * q[1].y, e = q[3].y - q[0].y + h * q[3].y, f = q[0].y;
  }
  glm::dmat3 m;  // m[column][row]
  m[0] = glm::dvec3(a, d, g);
  m[1] = glm::dvec3(b, e, h);
  m[2] = glm::dvec3(c, f, 1.0);
  return m;
}

// The map taking quadrilateral src to quadrilateral dst, signed so that w_h > 0 on src.
glm::dmat3 quad_to_quad(const glm::dvec2 src[4], const glm::dvec2 dst[4]) {
  glm::dmat3 m = square_to_quad(dst) * glm::inverse(square_to_quad(src));
  const glm::dvec2 mid = (src[0] + src[1] + src[2] + src[3]) * 0.25;
  if (w_of(m, mid) < 0.0) m = -m;
  return m;
}

glm::dmat3 translation(double tx, double ty) {
  glm::dmat3 m(1.0);
  m[2] = glm::dvec3(tx, ty, 1.0);
  return m;
}

// The viewport warped onto a quadrilateral with a strong perspective.
glm::dmat3 perspective_map() {
  const glm::dvec2 src[4] = {{0, 0}, {kW, 0}, {kW, kH}, {0, kH}};
  const glm::dvec2 dst[4] = {{3, 2}, {61, 7}, {44, 45}, {15, 38}};
  return quad_to_quad(src, dst);
}

// w_h = 1 - x/40: the horizon is the line x = 40 of the input window. The visible part lands at
// x' >= ~23, the part beyond the horizon would land mirrored at x' <= ~20.
glm::dmat3 horizon_map() {
  glm::dmat3 core(1.0);  // x' = s (x - 20) / w_h, y' = s (y - 24) / w_h, then + (32, 24)
  const double s = 0.25;
  core[0] = glm::dvec3(s, 0.0, -1.0 / 40.0);
  core[1] = glm::dvec3(0.0, s, 0.0);
  core[2] = glm::dvec3(-20.0 * s, -24.0 * s, 1.0);
  return translation(32, 24) * core;
}

// ---- scenes ----

std::string buffers_hash(Context& ctx) {
  const ColorImage c = ctx.read_color(0);
  const DepthImage d = ctx.read_depth(0);
  return hex64(fnv1a64(c.data(), c.bytes()) ^ (fnv1a64(d.values.data(), d.values.size() * 4) * 3));
}

Texture checker() {
  Texture t;
  t.width = t.height = 8;
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 8; ++i)
      t.texels.push_back(((i + j) & 1) ? 0xFF2080F0u
                                       : 0xFFF0C010u ^ static_cast<uint32_t>(i * 0x050301 + j * 0x030507));
  return t;
}

void perspective_camera(Context& ctx) {
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.perspective(50.0f, static_cast<float>(kW) / kH, 0.5f, 20.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
}

// Perspective triangles (colour-interpolated, textured) and lines. rotate: every triangle's
// vertices one place on, every line's ends swapped.
void draw_scene(Context& ctx, bool rotate) {
  perspective_camera(ctx);
  ctx.translate(glm::vec3(0.3f, 0.05f, -1.4f));  // clear of the border by 8 pixels
  const glm::vec3 p[6] = {{-1.6f, -1.1f, -4.0f}, {1.5f, -1.2f, -6.5f},  {0.2f, 1.4f, -3.3f},
                          {-2.1f, 0.6f, -5.2f},  {-0.4f, -1.5f, -2.9f}, {1.2f, 1.1f, -7.3f}};
  const glm::vec4 col[6] = {{1, 0.1f, 0.1f, 1},    {0.1f, 1, 0.2f, 1},    {0.2f, 0.3f, 1, 1},
                            {0.9f, 0.9f, 0.1f, 1}, {0.1f, 0.8f, 0.9f, 1}, {0.7f, 0.2f, 0.8f, 1}};
  const glm::vec4 tc[6] = {{0, 0, 0, 1}, {2, 0, 0, 1},       {1, 2, 0, 1},
                           {0, 0, 0, 1}, {1.5f, 0.2f, 0, 1}, {0.3f, 1.7f, 0, 1}};
  VertexInput v;
  v.positions = p;
  v.colors = col;
  const uint32_t plain[3] = {0, 1, 2}, turned[3] = {1, 2, 0};
  ctx.draw_triangles(v, rotate ? std::span<const uint32_t>(turned) : std::span<const uint32_t>(plain));
  ctx.texture_image(checker());
  ctx.texture_filter(TexFilter::Bilinear);
  ctx.texture_enable(true);
  v.texcoords = tc;
  const uint32_t plain2[3] = {3, 4, 5}, turned2[3] = {5, 3, 4};
  ctx.draw_triangles(v, rotate ? std::span<const uint32_t>(turned2) : std::span<const uint32_t>(plain2));
  ctx.texture_enable(false);
  VertexInput lv;
  lv.positions = p;
  lv.colors = col;
  const uint32_t lines[6] = {0, 4, 1, 3, 2, 5}, swapped[6] = {4, 0, 3, 1, 5, 2};
  ctx.draw_lines(lv, rotate ? std::span<const uint32_t>(swapped) : std::span<const uint32_t>(lines));
}

// A quad over the whole viewport under an orthographic projection in pixels, at eye depth z,
// coloured (x / W, y / H, 0, 1).
void draw_screen_quad(Context& ctx, float z = -5.0f, float margin = 0.0f) {
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.ortho(0, kW, 0, kH, 0.5f, 20.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
  const float x0 = -margin, y0 = -margin, x1 = kW + margin, y1 = kH + margin;
  const glm::vec3 p[4] = {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
  glm::vec4 c[4];
  for (int i = 0; i < 4; ++i) c[i] = glm::vec4(p[i].x / kW, p[i].y / kH, 0.0f, 1.0f);
  const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
  VertexInput v;
  v.positions = p;
  v.colors = c;
  ctx.draw_triangles(v, idx);
}

size_t covered(const DepthImage& d) {
  const uint32_t clear = quantize_depth(1.0, d.format);
  return static_cast<size_t>(std::count_if(d.values.begin(), d.values.end(), [&](uint32_t z) { return z != clear; }));
}

// ---- tests ----

TEST(ImageTransform, IsNamed) {
  const auto ext = Context::extensions();
  EXPECT_NE(std::find(ext.begin(), ext.end(), "image_transform"), ext.end());
}

TEST(ImageTransform, IdentityIsBitIdenticalToNoCall) {
  Context plain(small());
  draw_scene(plain, false);
  const std::string want = buffers_hash(plain);
  ASSERT_GT(covered(plain.read_depth(0)), 300u);

  for (const glm::dmat3& id : {glm::dmat3(1.0), glm::dmat3(3.0), glm::dmat3(0.125)}) {
    Context ctx(small());
    ctx.image_transform(id);
    draw_scene(ctx, false);
    EXPECT_EQ(buffers_hash(ctx), want);
    EXPECT_EQ(ctx.stats().total.setup_image_transformed, 0u);
  }
  // On, then back to the identity: the later draws are untransformed.
  Context ctx(small());
  ctx.image_transform(perspective_map());
  ctx.image_transform(glm::dmat3(1.0));
  draw_scene(ctx, false);
  EXPECT_EQ(buffers_hash(ctx), want);
  EXPECT_EQ(ctx.image_transform_matrix(), glm::dmat3(1.0));
  // And a map that is on does change the image.
  Context warped(small());
  warped.image_transform(perspective_map());
  draw_scene(warped, false);
  EXPECT_NE(buffers_hash(warped), want);
  EXPECT_EQ(warped.stats().total.setup_image_transformed, 5u);  // 2 triangles, 3 lines
}

// RGBA32F and float32 depth too: the colours and depths are the same floats, not only the same
// after rounding to 8 bits.
TEST(ImageTransform, IntegerTranslationShiftsColourAndDepthExactly) {
  for (const bool floats : {false, true}) {
    HardwareConfig hw = small();
    if (floats) {
      hw.color_format = ColorFormat::RGBA32F;
      hw.depth_format = DepthFormat::Float32;
    }
    Context base(hw);
    draw_scene(base, false);
    const ColorImage c0 = base.read_color(0);
    const DepthImage d0 = base.read_depth(0);
    const size_t bpp = c0.bytes() / (static_cast<size_t>(kW) * kH);
    const auto* p0 = static_cast<const uint8_t*>(c0.data());
    // The scene keeps clear of the border, so nothing is shifted out or in.
    for (int x = 0; x < kW; ++x)
      for (int y = 0; y < kH; ++y)
        if (x < 8 || y < 6 || x >= kW - 8 || y >= kH - 6) {
          ASSERT_EQ(d0.values[static_cast<size_t>(y) * kW + x], quantize_depth(1.0, d0.format)) << x << "," << y;
        }
    ASSERT_GT(covered(d0), 300u);

    for (const auto& [tx, ty] : {std::pair{7, -5}, std::pair{-6, 3}, std::pair{1, 1}}) {
      Context ctx(hw);
      ctx.image_transform(translation(tx, ty));
      draw_scene(ctx, false);
      const ColorImage c = ctx.read_color(0);
      const DepthImage d = ctx.read_depth(0);
      const auto* p = static_cast<const uint8_t*>(c.data());
      const std::vector<uint8_t> clear(bpp, 0);
      int mismatches = 0;
      for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
          const int sx = x - tx, sy = y - ty;
          const size_t i = static_cast<size_t>(y) * kW + x;
          const bool inside = sx >= 0 && sy >= 0 && sx < kW && sy < kH;
          const size_t j = inside ? static_cast<size_t>(sy) * kW + sx : 0;
          const uint32_t want_z = inside ? d0.values[j] : quantize_depth(1.0, d.format);
          const uint8_t* want_c = inside ? p0 + j * bpp : clear.data();
          mismatches += d.values[i] != want_z || std::memcmp(p + i * bpp, want_c, bpp) != 0;
        }
      EXPECT_EQ(mismatches, 0) << "translation " << tx << "," << ty << (floats ? " (float buffers)" : "");
      EXPECT_EQ(ctx.stats().total.setup_image_transformed, 5u);
    }
  }
}

TEST(ImageTransform, DepthIsTheSurfaceDepthAtThePreimage) {
  for (const DepthFormat fmt : {DepthFormat::Fixed24, DepthFormat::Float32}) {
    HardwareConfig hw = small();
    hw.depth_format = fmt;
    Context ctx(hw);
    perspective_camera(ctx);
    ctx.depth_range(0.1, 0.9);
    // A triangle steep in depth.
    const glm::vec3 p[3] = {{-1.8f, -1.2f, -2.5f}, {1.9f, -0.8f, -9.0f}, {-0.3f, 1.6f, -4.0f}};
    const glm::mat4 mvp = ctx.matrix(MatrixMode::Projection) * ctx.matrix(MatrixMode::ModelView);
    glm::dvec2 win[3];
    double z[3];
    for (int i = 0; i < 3; ++i) {  // window position and depth exactly as the pipeline has them
      const glm::vec4 clip = mvp * glm::vec4(p[i], 1.0f);
      const double w = clip.w;
      win[i] = glm::dvec2((clip.x / w + 1.0) * 0.5 * kW, (clip.y / w + 1.0) * 0.5 * kH);
      z[i] = 0.1 + 0.8 * (clip.z / w * 0.5 + 0.5);
    }
    // A general perspective map taking the vertices to pixel-grid points (so snapping is exact)
    // and the centroid to a point that is not the target's centroid.
    const glm::dvec2 src[4] = {win[0], win[1], win[2], (win[0] + win[1] + win[2]) / 3.0};
    const glm::dvec2 dst[4] = {{5, 4}, {60, 12}, {18, 45}, {33, 23}};
    glm::dmat3 h(0.0);
    {  // solve the 8 x 8 system for h (h22 = 1) by Gauss-Jordan with partial pivoting
      double a[8][9] = {};
      for (int k = 0; k < 4; ++k) {
        const double x = src[k].x, y = src[k].y, u = dst[k].x, v = dst[k].y;
        const double r0[9] = {x, y, 1, 0, 0, 0, -u * x, -u * y, u};
        const double r1[9] = {0, 0, 0, x, y, 1, -v * x, -v * y, v};
        std::copy(r0, r0 + 9, a[2 * k]);
        std::copy(r1, r1 + 9, a[2 * k + 1]);
      }
      for (int c = 0; c < 8; ++c) {
        int piv = c;
        for (int r = c + 1; r < 8; ++r)
          if (std::fabs(a[r][c]) > std::fabs(a[piv][c])) piv = r;
        std::swap(a[c], a[piv]);
        for (int r = 0; r < 8; ++r) {
          if (r == c) continue;
          const double f = a[r][c] / a[c][c];
          for (int k = c; k < 9; ++k) a[r][k] -= f * a[c][k];
        }
      }
      double s[8];
      for (int k = 0; k < 8; ++k) s[k] = a[k][8] / a[k][k];
      h[0] = glm::dvec3(s[0], s[3], s[6]);
      h[1] = glm::dvec3(s[1], s[4], s[7]);
      h[2] = glm::dvec3(s[2], s[5], 1.0);
      if (w_of(h, src[3]) < 0.0) h = -h;
    }
    for (int k = 0; k < 4; ++k) ASSERT_LT(glm::length(apply(h, src[k]) - dst[k]), 1e-9) << k;
    ASSERT_GT(std::fabs(h[0][2]) + std::fabs(h[1][2]), 1e-4);  // truly projective

    ctx.image_transform(h);
    VertexInput v;
    v.positions = p;
    ctx.draw_triangles(v);
    const DepthImage d = ctx.read_depth(0);
    const glm::dmat3 inv = glm::inverse(h);
    const DepthQuantizer quantize(fmt);
    size_t checked = 0;
    double worst_affine = 0.0;  // how far an affine depth in the mapped screen would be off
    auto bary = [](glm::dvec2 q, const glm::dvec2* t, double b[3]) {
      const double det = (t[1].x - t[0].x) * (t[2].y - t[0].y) - (t[2].x - t[0].x) * (t[1].y - t[0].y);
      b[1] = ((q.x - t[0].x) * (t[2].y - t[0].y) - (t[2].x - t[0].x) * (q.y - t[0].y)) / det;
      b[2] = ((t[1].x - t[0].x) * (q.y - t[0].y) - (q.x - t[0].x) * (t[1].y - t[0].y)) / det;
      b[0] = 1.0 - b[1] - b[2];
    };
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const glm::dvec2 c(x + 0.5, y + 0.5);
        double bs[3], bt[3];
        bary(c, dst, bt);
        const bool inside = std::min({bt[0], bt[1], bt[2]}) > 0.0;
        const uint32_t stored = d.values[static_cast<size_t>(y) * kW + x];
        if (!inside) {
          if (std::min({bt[0], bt[1], bt[2]}) < -0.02) {
            EXPECT_EQ(stored, quantize(1.0)) << x << "," << y;
          }
          continue;
        }
        bary(apply(inv, c), src, bs);
        const double want = bs[0] * z[0] + bs[1] * z[1] + bs[2] * z[2];
        if (std::min({bt[0], bt[1], bt[2]}) > 0.02) {
          ASSERT_NE(stored, quantize(1.0)) << x << "," << y;
          ++checked;
        }
        if (stored == quantize(1.0)) continue;  // an edge pixel left uncovered
        if (fmt == DepthFormat::Float32) {
          EXPECT_NEAR(depth_to_unit(stored, fmt), want, 2e-7) << x << "," << y;
        } else {
          EXPECT_LE(std::abs(static_cast<double>(stored) - static_cast<double>(quantize(want))), 1.0) << x << "," << y;
        }
        worst_affine = std::max(worst_affine, std::fabs(bt[0] * z[0] + bt[1] * z[1] + bt[2] * z[2] - want));
      }
    EXPECT_GT(checked, 500u);
    EXPECT_GT(worst_affine, 1e-3);  // the test would catch an affine depth
  }
}

// Signed distance of c from the edges of a counter-clockwise convex quad: > 0 inside.
double quad_distance(const glm::dvec2 q[4], glm::dvec2 c) {
  double d = 1e300;
  for (int i = 0; i < 4; ++i) {
    const glm::dvec2 a = q[i], b = q[(i + 1) % 4];
    const glm::dvec2 e = b - a;
    d = std::min(d, (e.x * (c.y - a.y) - e.y * (c.x - a.x)) / glm::length(e));
  }
  return d;
}

TEST(ImageTransform, SquareToQuadCoversTheQuadWithPerspectiveCorrectColour) {
  const glm::dvec2 src[4] = {{0, 0}, {kW, 0}, {kW, kH}, {0, kH}};
  const glm::dvec2 dst[4] = {{5, 4}, {60, 9}, {50, 44}, {12, 38}};
  const glm::dmat3 h = quad_to_quad(src, dst);
  Context ctx(small());
  ctx.image_transform(h);
  draw_screen_quad(ctx);
  const ColorImage c = ctx.read_color(0);
  const DepthImage d = ctx.read_depth(0);
  Context flat(small());
  draw_screen_quad(flat);
  const uint32_t flat_z = flat.read_depth(0).values[0];
  const glm::dmat3 inv = glm::inverse(h);
  int inside = 0, outside = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const size_t i = static_cast<size_t>(y) * kW + x;
      const glm::dvec2 centre(x + 0.5, y + 0.5);
      const double dist = quad_distance(dst, centre);
      if (dist >= 1.0) {
        ++inside;
        EXPECT_NE(d.values[i], quantize_depth(1.0, d.format)) << x << "," << y;
        EXPECT_LE(std::abs(static_cast<int64_t>(d.values[i]) - static_cast<int64_t>(flat_z)), 1) << x << "," << y;
        const glm::dvec2 u = apply(inv, centre);  // the colour is affine in the input window
        EXPECT_NEAR(c.rgba8[4 * i], unorm8(static_cast<float>(u.x / kW)), 1) << x << "," << y;
        EXPECT_NEAR(c.rgba8[4 * i + 1], unorm8(static_cast<float>(u.y / kH)), 1) << x << "," << y;
      } else if (dist <= -1.0) {
        ++outside;
        EXPECT_EQ(d.values[i], quantize_depth(1.0, d.format)) << x << "," << y;
        EXPECT_EQ(c.rgba8[4 * i + 3], 0) << x << "," << y;
      }
    }
  EXPECT_GT(inside, 1000);
  EXPECT_GT(outside, 300);
  EXPECT_EQ(ctx.stats().total.setup_image_transformed, 2u);
}

TEST(ImageTransform, SameImageForEveryTileSizeThreadCountAndRotation) {
  for (const glm::dmat3& h : {perspective_map(), horizon_map()}) {
    std::string first;
    for (const auto& [tile, threads] : {std::pair{16, 1}, std::pair{64, 2}, std::pair{8, 3}})
      for (bool rotate : {false, true}) {
        Context ctx(small(tile, threads));
        ctx.image_transform(h);
        draw_scene(ctx, rotate);
        draw_screen_quad(ctx, -12.0f, 30.0f);
        const std::string hash = buffers_hash(ctx);
        if (first.empty()) {
          first = hash;
          EXPECT_GT(covered(ctx.read_depth(0)), 500u);
        }
        EXPECT_EQ(hash, first) << "tile " << tile << " threads " << threads << " rotate " << rotate;
      }
  }
}

TEST(ImageTransform, MirroringFlipsTheFacing) {
  glm::dmat3 mirror(1.0);  // x' = W - x: pixel x lands on pixel W - 1 - x
  mirror[0] = glm::dvec3(-1.0, 0.0, 0.0);
  mirror[2] = glm::dvec3(kW, 0.0, 1.0);
  Context base(small());
  base.cull_face(CullMode::Back);
  draw_scene(base, false);
  const ColorImage c0 = base.read_color(0);
  const DepthImage d0 = base.read_depth(0);
  ASSERT_GT(covered(d0), 300u);

  Context culled(small());
  culled.cull_face(CullMode::Back);
  culled.image_transform(mirror);
  const glm::vec3 p[3] = {{-1.6f, -1.1f, -4.0f}, {1.5f, -1.2f, -6.5f}, {0.2f, 1.4f, -3.3f}};  // front-facing
  perspective_camera(culled);
  VertexInput v;
  v.positions = p;
  culled.draw_triangles(v);
  EXPECT_EQ(covered(culled.read_depth(0)), 0u);
  EXPECT_EQ(culled.stats().total.setup_triangles_culled, 1u);

  Context ctx(small());
  ctx.cull_face(CullMode::Front);  // the mirrored triangles face back now
  ctx.image_transform(mirror);
  draw_scene(ctx, false);
  const ColorImage c = ctx.read_color(0);
  const DepthImage d = ctx.read_depth(0);
  int mismatches = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const size_t i = static_cast<size_t>(y) * kW + x, j = static_cast<size_t>(y) * kW + (kW - 1 - x);
      mismatches += d.values[i] != d0.values[j] || std::memcmp(&c.rgba8[4 * i], &c0.rgba8[4 * j], 4) != 0;
    }
  EXPECT_EQ(mismatches, 0);
}

// The pre-image of pixel centre c: the input window point u and the sign of its w_h.
struct Preimage {
  glm::dvec2 u;
  double w_sign;
};
Preimage preimage(const glm::dmat3& inv, glm::dvec2 c) {
  const glm::dvec3 v = inv * glm::dvec3(c, 1.0);  // h v = (c, 1), so w_h(u) = 1 / v.z
  return {glm::dvec2(v.x / v.z, v.y / v.z), v.z};
}

TEST(ImageTransform, NothingBeyondTheHorizonIsDrawn) {
  const glm::dmat3 h = horizon_map();
  const glm::dmat3 inv = glm::inverse(h);
  for (const auto& [tile, threads] : {std::pair{16, 1}, std::pair{64, 2}}) {
    Context ctx(small(tile, threads));
    ctx.image_transform(h);
    draw_screen_quad(ctx, -5.0f, 100.0f);  // the input quad [-100, 164] x [-100, 148]
    const DepthImage d = ctx.read_depth(0);
    Context flat(small());
    draw_screen_quad(flat, -5.0f);
    const uint32_t flat_z = flat.read_depth(0).values[0];
    int visible = 0, beyond = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const size_t i = static_cast<size_t>(y) * kW + x;
        const bool drawn = d.values[i] != quantize_depth(1.0, d.format);
        const Preimage pre = preimage(inv, glm::dvec2(x + 0.5, y + 0.5));
        auto in_quad = [&](double margin) {
          return pre.u.x > -100 + margin && pre.u.x < 164 - margin && pre.u.y > -100 + margin && pre.u.y < 148 - margin;
        };
        if (drawn) {  // only the visible side, and only the quad (an edge pixel may go either way)
          EXPECT_GT(pre.w_sign, 0.0) << "beyond the horizon: " << x << "," << y;
          EXPECT_TRUE(in_quad(-1.0)) << x << "," << y;
          EXPECT_LE(std::abs(static_cast<int64_t>(d.values[i]) - static_cast<int64_t>(flat_z)), 1) << x << "," << y;
        }
        if (!in_quad(1.0)) continue;
        if (pre.w_sign > 0.0) {
          ++visible;
          EXPECT_TRUE(drawn) << x << "," << y;
        } else {
          ++beyond;  // where the mirrored image would land
        }
      }
    EXPECT_GT(visible, 500);
    EXPECT_GT(beyond, 200);
  }
}

// Maps with no sensible image, or extreme ones: no crash, no non-finite colour, nothing drawn
// where nothing can be.
TEST(ImageTransform, NastyMapsDoNotCrash) {
  glm::dmat3 near_singular(1.0);
  near_singular[0] = glm::dvec3(1.0, 1.0, -1.0 / 40.0);
  near_singular[1] = glm::dvec3(1.0, 1.0 + 1e-13, 0.0);
  glm::dmat3 rank2(1.0);  // everything onto the line y' = x'
  rank2[0] = glm::dvec3(1.0, 1.0, 0.0);
  rank2[1] = glm::dvec3(0.0, 0.0, 0.0);
  glm::dmat3 no_w(1.0);  // w_h = 0 everywhere
  no_w[2] = glm::dvec3(0.0, 0.0, 0.0);
  glm::dmat3 huge_entries(1e300);
  huge_entries[2][0] = -1e-300;
  glm::dmat3 spread(1.0);  // entries 600 orders of magnitude apart
  spread[0][0] = 1e300;
  spread[1][1] = 1e-300;
  spread[2][2] = 1e-300;
  glm::dmat3 w_crossing(1.0);  // the horizon through the middle of every triangle of the scene
  w_crossing[0][2] = -1.0 / 32.0;
  w_crossing[1][2] = 1.0 / 1000.0;
  const glm::dmat3 maps[] = {near_singular, rank2,  glm::dmat3(0.0), -glm::dmat3(1.0),   no_w,
                             huge_entries,  spread, w_crossing,      glm::dmat3(-1e-300)};
  for (size_t k = 0; k < std::size(maps); ++k) {
    HardwareConfig hw = small();
    hw.color_format = ColorFormat::RGBA32F;
    Context ctx(hw);
    ctx.image_transform(maps[k]);
    draw_scene(ctx, false);
    draw_screen_quad(ctx, -6.0f, 300.0f);
    const ColorImage c = ctx.read_color(0);
    EXPECT_TRUE(std::all_of(c.rgba32f.begin(), c.rgba32f.end(), [](float f) { return std::isfinite(f); })) << k;
    const size_t n = covered(ctx.read_depth(0));
    if (k == 2 || k == 3 || k == 4 || k == 8) {
      EXPECT_EQ(n, 0u) << "map " << k << " keeps nothing";
    }
    if (k == 1) {
      EXPECT_LE(n, static_cast<size_t>(2 * kW)) << "a singular map draws at most lines";
    }
  }
}

// A huge magnification about a point still fills the screen with that point's depth; a tiny one
// shrinks everything below a pixel.
TEST(ImageTransform, HugeAndTinyScales) {
  const glm::dvec2 c(20.3, 17.6);
  for (const double s : {1e30, 1e-30}) {
    const glm::dmat3 h = translation(c.x, c.y) * glm::dmat3(s, 0, 0, 0, s, 0, 0, 0, 1) * translation(-c.x, -c.y);
    Context ctx(small());
    ctx.image_transform(h);
    draw_screen_quad(ctx, -5.0f);
    const DepthImage d = ctx.read_depth(0);
    Context flat(small());
    draw_screen_quad(flat, -5.0f);
    const uint32_t flat_z = flat.read_depth(0).values[0];
    if (s > 1.0) {
      EXPECT_EQ(covered(d), static_cast<size_t>(kW) * kH);
      for (uint32_t z : d.values) ASSERT_LE(std::abs(static_cast<int64_t>(z) - static_cast<int64_t>(flat_z)), 1);
    } else {
      EXPECT_EQ(covered(d), 0u);
    }
  }
}

TEST(ImageTransform, RedrawWithDepthEqualPassesEverywhere) {
  Context ctx(small(16, 2));
  ctx.image_transform(perspective_map());
  draw_scene(ctx, false);
  const size_t n = covered(ctx.read_depth(0));
  ctx.depth_function(0, CompareFunc::Equal);
  const int q = ctx.begin_query();
  ctx.fragment_depth_color(true);  // another shading state, the same depth (section 6.1.1)
  draw_scene(ctx, true);
  ctx.end_query();
  EXPECT_GE(ctx.query_result(q), n);
}

TEST(ImageTransform, NonFiniteEntriesAreErrors) {
  Context ctx(small());
  ctx.image_transform(translation(2, 3));
  glm::dmat3 bad(1.0);
  bad[1][2] = std::nan("");
  expect_error([&] { ctx.image_transform(bad); }, {"image_transform", "row 2, column 1", "not finite"});
  bad[1][2] = HUGE_VAL;
  expect_error([&] { ctx.image_transform(bad); }, {"image_transform", "not finite"});
  EXPECT_EQ(ctx.image_transform_matrix(), translation(2, 3));  // unchanged
}

TEST(ImageTransform, TraceRoundTrip) {
  std::ostringstream trace;
  std::string want;
  {
    Context ctx(small(16, 2));
    ctx.start_trace(trace);
    ctx.image_transform(perspective_map());
    draw_scene(ctx, false);
    glm::dmat3 odd = horizon_map();
    odd[0][1] = 1.0 / 3.0e5;  // a number with no short decimal form
    ctx.image_transform(odd);
    draw_screen_quad(ctx, -12.0f, 30.0f);
    ctx.image_transform(glm::dmat3(1.0));
    draw_scene(ctx, true);
    want = buffers_hash(ctx);
    ctx.stop_trace();
  }
  const std::string text = trace.str();
  std::istringstream lines(text);
  std::string line;
  int calls = 0;
  while (std::getline(lines, line))
    if (line.rfind("image_transform ", 0) == 0) {
      ++calls;
      EXPECT_EQ(split_trace_line(line, "t").size(), 10u) << line;
    }
  EXPECT_EQ(calls, 3);
  std::istringstream in(text);
  ReplayResult r = replay_trace(in, "t.trace", ReplayOptions{});
  EXPECT_EQ(buffers_hash(*r.context), want);
  // Replayed under another tiling: the same bits.
  std::istringstream in2(text);
  ReplayOptions opt;
  opt.hw_overrides = {{"tile_size", "8"}, {"threads", "3"}};
  ReplayResult r2 = replay_trace(in2, "t.trace", opt);
  EXPECT_EQ(buffers_hash(*r2.context), want);
}

TEST(ImageTransform, MalformedTraceLinesAreErrors) {
  std::ostringstream head;
  head << kTraceMagic << ' ' << kTraceVersion << "\nhw " << small().describe() << '\n';
  auto replay = [&](const std::string& call) {
    std::istringstream in(head.str() + call + "\nend\n");
    (void)replay_trace(in, "bad.trace", ReplayOptions{});
  };
  expect_error([&] { replay("image_transform 1 0 0 0 1 0 0 0"); }, {"bad.trace:3", "image_transform", "too few"});
  expect_error([&] { replay("image_transform 1 0 0 0 1 0 0 0 1 0"); }, {"bad.trace:3", "image_transform", "too many"});
  for (const char* line : {"image_transform 1 0 0 0 nan 0 0 0 1", "image_transform 1 0 0 0 1 0 -inf 0 1"})
    expect_error([&] { replay(line); }, {"bad.trace:3", "image_transform", "not finite"});
  expect_error([&] { replay("image_transform 1 0 0 0 1e999 0 0 0 1"); }, {"bad.trace:3", "image_transform", "number"});
  expect_error([&] { replay("image_transform 1 0 0 x 1 0 0 0 1"); }, {"bad.trace:3", "image_transform", "number"});
  replay("image_transform 1 0 0 0 1 0 0 0 0");  // H with w_h = 0 is a valid call that keeps nothing
}

}  // namespace
}  // namespace onyx
