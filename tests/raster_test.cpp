// The rasterization rules of raster/setup.hpp, checked through the Context API: GL window
// coordinates (y up), pixel centres at +1/2, snap to 2^-S pixel, the top-left fill rule ("top" =
// the larger y), clipping (near plane, guard band, user planes), culling, lines,
// perspective-correct interpolation and bad input.
//
// Coverage is counted with the stencil unit (INCR on every fragment, depth ALWAYS) and compared
// with a reference written here from the documented conventions only: an orientation-free
// statement of the top-left rule on exactly representable (dyadic) window coordinates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "framebuffer/error.hpp"
#include "pipeline/context.hpp"
#include "tests/support/hardware.hpp"

namespace onyx {
namespace {

using glm::dvec2;
using glm::vec3;
using glm::vec4;

// ---- harness ----

HardwareConfig make_config(int w, int h, int subpixel_bits, int tile = 32, int threads = 1) {
  HardwareConfig hw = test::tiled_hw(w, h, tile, threads);
  hw.subpixel_bits = subpixel_bits;
  hw.color_buffers = 1;
  hw.depth_buffers = 1;
  hw.accum_format = AccumFormat::None;
  return hw;
}

// Orthographic projection mapping object units 1:1 onto window pixels.
void pixel_ortho(Context& ctx) {
  const HardwareConfig& hw = ctx.config();
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.ortho(0.0f, static_cast<float>(hw.width), 0.0f, static_cast<float>(hw.height), -1.0f, 1.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
}

// Every fragment increments the stencil value of its pixel: after the draws, the stencil
// planes hold the number of times each pixel was hit.
void start_counting(Context& ctx) {
  ctx.clear_stencil(0);
  ctx.clear(kClearColor | kClearDepth | kClearStencil);
  ctx.depth_function(0, CompareFunc::Always);
  ctx.stencil_enable(true);
  ctx.stencil_func(CompareFunc::Always, 0, 0xff);
  ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Incr);
}

std::vector<int> read_counts(Context& ctx) {
  const StencilImage s = ctx.read_stencil();
  return std::vector<int>(s.values.begin(), s.values.end());
}

void draw_positions(Context& ctx, const std::vector<vec3>& pos, const std::vector<uint32_t>& idx = {}) {
  VertexInput in;
  in.positions = pos;
  ctx.draw_triangles(in, idx);
}

// ---- an independent reference rasterizer ----

// A triangle in window coordinates, pixels.
struct WinTri {
  dvec2 a, b, c;
};

// Round to nearest multiple of 2^-S (ties up), as the header specifies.
double snap(double v, int S) {
  const double s = std::ldexp(1.0, S);
  return std::floor(v * s + 0.5) / s;
}

double cross(const dvec2& o, const dvec2& p, const dvec2& q) {
  return (p.x - o.x) * (q.y - o.y) - (p.y - o.y) * (q.x - o.x);
}

// Is the centre of pixel (px, py) inside t (already snapped)? Exact for dyadic coordinates.
// Top-left rule, stated without reference to the winding: a centre on an edge belongs to the
// triangle iff the interior lies to the right of that edge (a left edge), or the edge is
// horizontal with the interior below it (a top edge: y is up).
bool ref_covers(const WinTri& t, int px, int py) {
  const dvec2 s{px + 0.5, py + 0.5};
  const dvec2 v[3] = {t.a, t.b, t.c};
  const double area = cross(v[0], v[1], v[2]);
  if (area == 0.0) return false;
  for (int i = 0; i < 3; ++i) {
    const dvec2& p = v[i];
    const dvec2& q = v[(i + 1) % 3];
    double e = cross(p, q, s);
    dvec2 inward{-(q.y - p.y), q.x - p.x};
    if (area < 0.0) {
      e = -e;
      inward = -inward;
    }
    if (e > 0.0) continue;
    if (e < 0.0) return false;
    const bool left = inward.x > 0.0;
    const bool top = inward.x == 0.0 && inward.y < 0.0;
    if (!left && !top) return false;
  }
  return true;
}

WinTri snapped(const WinTri& t, int S) {
  return {{snap(t.a.x, S), snap(t.a.y, S)}, {snap(t.b.x, S), snap(t.b.y, S)}, {snap(t.c.x, S), snap(t.c.y, S)}};
}

std::vector<int> ref_counts(const std::vector<WinTri>& tris, int w, int h, int S) {
  std::vector<int> n(static_cast<size_t>(w) * h, 0);
  for (const WinTri& raw : tris) {
    const WinTri t = snapped(raw, S);
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({t.a.x, t.b.x, t.c.x}))) - 1);
    const int x1 = std::min(w, static_cast<int>(std::ceil(std::max({t.a.x, t.b.x, t.c.x}))) + 1);
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({t.a.y, t.b.y, t.c.y}))) - 1);
    const int y1 = std::min(h, static_cast<int>(std::ceil(std::max({t.a.y, t.b.y, t.c.y}))) + 1);
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x)
        if (ref_covers(t, x, y)) ++n[static_cast<size_t>(y) * w + x];
  }
  return n;
}

// Vertex order k of t rotated by r, reversed (clockwise from counter-clockwise) if `reverse`.
WinTri arranged(const WinTri& t, int r, bool reverse) {
  dvec2 v[3] = {t.a, t.b, t.c};
  if (reverse) std::swap(v[1], v[2]);
  return {v[r % 3], v[(r + 1) % 3], v[(r + 2) % 3]};
}

void draw_wintris(Context& ctx, const std::vector<WinTri>& tris) {
  std::vector<vec3> pos;
  pos.reserve(tris.size() * 3);
  for (const WinTri& t : tris)
    for (const dvec2& p : {t.a, t.b, t.c}) pos.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y), 0.0f);
  draw_positions(ctx, pos);
}

// ---- comparisons ----

::testing::AssertionResult same_counts(const std::vector<int>& got, const std::vector<int>& want, int w) {
  size_t bad = 0, first = 0;
  for (size_t i = 0; i < got.size(); ++i)
    if (got[i] != want[i] && bad++ == 0) first = i;
  if (got.size() == want.size() && bad == 0) return ::testing::AssertionSuccess();
  const int x = static_cast<int>(first % static_cast<size_t>(w)), y = static_cast<int>(first / static_cast<size_t>(w));
  return ::testing::AssertionFailure() << bad << " pixels differ; first at (" << x << ", " << y << "): got "
                                       << got[first] << ", expected " << want[first];
}

::testing::AssertionResult all_equal(const std::vector<int>& got, int value, int w) {
  return same_counts(got, std::vector<int>(got.size(), value), w);
}

int at(const std::vector<int>& n, int w, int x, int y) { return n[static_cast<size_t>(y) * w + x]; }

// ---- random numbers (the distributions of <random> are implementation-defined) ----

double uni(std::mt19937& g) { return static_cast<double>(g() >> 5) / 134217728.0; }  // [0, 1)
double uni(std::mt19937& g, double lo, double hi) { return lo + (hi - lo) * uni(g); }
int uni_int(std::mt19937& g, int n) { return static_cast<int>(g() % static_cast<uint32_t>(n)); }
double dyadic(double v) { return std::round(v * 256.0) / 256.0; }  // nearest multiple of 1/256
double on_centre(double v) { return std::floor(v) + 0.5; }         // nearest pixel centre below

// n sorted angles around a full turn with every gap in [min_gap, pi - 0.2]: the fan triangles
// are then all counter-clockwise and never thin.
std::vector<double> fan_angles(std::mt19937& g, int n, double min_gap) {
  const double two_pi = 2.0 * std::numbers::pi;
  for (;;) {
    std::vector<double> a(static_cast<size_t>(n));
    for (double& v : a) v = uni(g, 0.0, two_pi);
    std::sort(a.begin(), a.end());
    bool ok = true;
    for (int i = 0; i < n && ok; ++i) {
      const double gap = i + 1 < n ? a[i + 1] - a[i] : a[0] + two_pi - a[i];
      ok = gap >= min_gap && gap <= std::numbers::pi - 0.2;
    }
    if (ok) return a;
  }
}

// =====================================================================================
// 1. Shared edges: no gap, no double hit.
// =====================================================================================

// A fan around an interior point, dyadic coordinates (some on pixel centres), compared with the
// reference pixel for pixel: the union is covered exactly once, nothing outside it.
TEST(RasterSharedEdges, FanMatchesReferenceExactlyOnce) {
  constexpr int W = 64, H = 64;
  for (int S : {4, 8}) {
    for (uint32_t seed = 1; seed <= 20; ++seed) {
      SCOPED_TRACE(::testing::Message() << "S=" << S << " seed=" << seed);
      std::mt19937 g(seed);
      dvec2 c{dyadic(uni(g, 24.0, 40.0)), dyadic(uni(g, 24.0, 40.0))};
      if (seed % 3 == 0) c = {on_centre(c.x), on_centre(c.y)};
      const int n = 5 + uni_int(g, 28);
      const std::vector<double> ang = fan_angles(g, n, 0.05);
      std::vector<dvec2> rim;
      for (int i = 0; i < n; ++i) {
        const double r = uni(g, 6.0, 30.0);
        dvec2 p{dyadic(c.x + r * std::cos(ang[i])), dyadic(c.y + r * std::sin(ang[i]))};
        if (i % 3 == 0) p = {on_centre(p.x), on_centre(p.y)};
        rim.push_back(p);
      }
      const bool clockwise = seed % 2 == 0;
      std::vector<WinTri> tris;
      for (int i = 0; i < n; ++i) tris.push_back(arranged({c, rim[i], rim[(i + 1) % n]}, uni_int(g, 3), clockwise));

      const std::vector<int> want = ref_counts(tris, W, H, S);
      ASSERT_LE(*std::max_element(want.begin(), want.end()), 1) << "reference fan overlaps itself";
      ASSERT_GT(std::count(want.begin(), want.end(), 1), 200);

      Context ctx(make_config(W, H, S, 16, 2));
      pixel_ortho(ctx);
      start_counting(ctx);
      draw_wintris(ctx, tris);
      EXPECT_TRUE(same_counts(read_counts(ctx), want, W));
    }
  }
}

// A fan whose rim lies far outside the viewport, arbitrary float positions (not dyadic, not a
// power-of-two viewport): every pixel exactly once. The far rim also goes through the
// guard-band clipper.
TEST(RasterSharedEdges, FanCoveringViewportHitsEveryPixelOnce) {
  constexpr int W = 80, H = 48;
  for (int S : {4, 8}) {
    for (double radius : {300.0, 1.0e5}) {
      for (uint32_t seed = 1; seed <= 10; ++seed) {
        SCOPED_TRACE(::testing::Message() << "S=" << S << " radius=" << radius << " seed=" << seed);
        std::mt19937 g(seed * 7919u);
        const float cx = static_cast<float>(uni(g, 5.0, W - 5.0));
        const float cy = static_cast<float>(uni(g, 5.0, H - 5.0));
        const int n = 6 + uni_int(g, 40);
        const std::vector<double> ang = fan_angles(g, n, 0.01);
        std::vector<vec3> rim;
        for (int i = 0; i < n; ++i) {
          const double r = radius * uni(g, 1.0, 1.5);
          rim.emplace_back(static_cast<float>(cx + r * std::cos(ang[i])), static_cast<float>(cy + r * std::sin(ang[i])),
                           0.0f);
        }
        std::vector<vec3> pos;
        for (int i = 0; i < n; ++i) {
          vec3 v[3] = {vec3(cx, cy, 0.0f), rim[i], rim[(i + 1) % n]};
          if (seed % 2 == 0) std::swap(v[1], v[2]);
          const int r = uni_int(g, 3);
          for (int k = 0; k < 3; ++k) pos.push_back(v[(k + r) % 3]);
        }
        Context ctx(make_config(W, H, S, 32, 2));
        pixel_ortho(ctx);
        start_counting(ctx);
        draw_positions(ctx, pos);
        EXPECT_TRUE(all_equal(read_counts(ctx), 1, W));
      }
    }
  }
}

double signed_area(const vec3& a, const vec3& b, const vec3& c) {
  return (static_cast<double>(b.x) - a.x) * (static_cast<double>(c.y) - a.y) -
         (static_cast<double>(b.y) - a.y) * (static_cast<double>(c.x) - a.x);
}

// A grid of quads split into two triangles (random diagonal), interior vertices jittered to
// arbitrary float positions, drawn over the whole viewport: every pixel exactly once.
TEST(RasterSharedEdges, JitteredGridCoversViewportOnce) {
  constexpr int W = 96, H = 72;
  constexpr int NX = 12, NY = 9;
  for (int S : {4, 8}) {
    for (uint32_t seed = 1; seed <= 12; ++seed) {
      SCOPED_TRACE(::testing::Message() << "S=" << S << " seed=" << seed);
      std::mt19937 g(seed * 104729u);
      const bool overhang = seed % 2 == 0;  // boundary vertices beyond the viewport, jittered too
      const double cw = W / static_cast<double>(NX), ch = H / static_cast<double>(NY);
      std::vector<vec3> verts;
      for (int j = 0; j <= NY; ++j) {
        for (int i = 0; i <= NX; ++i) {
          double x = i * cw, y = j * ch;
          const bool boundary = i == 0 || j == 0 || i == NX || j == NY;
          if (overhang) {
            if (i == 0) x -= 3.0;
            if (i == NX) x += 3.0;
            if (j == 0) y -= 3.0;
            if (j == NY) y += 3.0;
          }
          if (!boundary || overhang) {
            x += uni(g, -0.2, 0.2) * cw;  // small enough that no quad folds over
            y += uni(g, -0.2, 0.2) * ch;
          }
          verts.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
        }
      }
      std::vector<uint32_t> idx;
      auto vid = [&](int i, int j) { return static_cast<uint32_t>(j * (NX + 1) + i); };
      auto push = [&](uint32_t a, uint32_t b, uint32_t c) {
        ASSERT_GT(signed_area(verts[a], verts[b], verts[c]), 0.0) << "the jittered grid folds over";
        uint32_t v[3] = {a, b, c};
        if (uni_int(g, 2)) std::swap(v[1], v[2]);  // either winding
        const int r = uni_int(g, 3);
        for (int k = 0; k < 3; ++k) idx.push_back(v[(k + r) % 3]);
      };
      for (int j = 0; j < NY; ++j) {
        for (int i = 0; i < NX; ++i) {
          const uint32_t a = vid(i, j), b = vid(i + 1, j), c = vid(i + 1, j + 1), d = vid(i, j + 1);
          if (uni_int(g, 2)) {
            push(a, b, c);
            push(a, c, d);
          } else {
            push(a, b, d);
            push(b, c, d);
          }
        }
      }
      Context ctx(make_config(W, H, S, seed % 3 == 0 ? 16 : 64, 1 + static_cast<int>(seed % 2)));
      pixel_ortho(ctx);
      start_counting(ctx);
      draw_positions(ctx, verts, idx);
      EXPECT_TRUE(all_equal(read_counts(ctx), 1, W));
    }
  }
}

// A grid with every vertex on a pixel centre or a dyadic position, over part of the viewport:
// many pixel centres lie exactly on shared edges and vertices. Compared with the reference.
TEST(RasterSharedEdges, DyadicGridMatchesReference) {
  constexpr int W = 64, H = 64;
  constexpr int N = 6;
  for (int S : {4, 8}) {
    for (uint32_t seed = 1; seed <= 6; ++seed) {
      SCOPED_TRACE(::testing::Message() << "S=" << S << " seed=" << seed);
      std::mt19937 g(seed * 31u);
      std::vector<dvec2> v;
      for (int j = 0; j <= N; ++j)
        for (int i = 0; i <= N; ++i) {
          dvec2 p{8.5 + 7.0 * i, 8.5 + 7.0 * j};
          if (i > 0 && j > 0 && i < N && j < N) {
            p += dvec2{uni(g, -0.8, 0.8), uni(g, -0.8, 0.8)};
            p = uni_int(g, 2) ? dvec2(on_centre(p.x), on_centre(p.y)) : dvec2(dyadic(p.x), dyadic(p.y));
          }
          v.push_back(p);
        }
      std::vector<WinTri> tris;
      for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
          const dvec2 a = v[j * (N + 1) + i], b = v[j * (N + 1) + i + 1];
          const dvec2 c = v[(j + 1) * (N + 1) + i + 1], d = v[(j + 1) * (N + 1) + i];
          tris.push_back(arranged({a, b, c}, uni_int(g, 3), uni_int(g, 2) != 0));
          tris.push_back(arranged({a, c, d}, uni_int(g, 3), uni_int(g, 2) != 0));
        }
      const std::vector<int> want = ref_counts(tris, W, H, S);
      ASSERT_LE(*std::max_element(want.begin(), want.end()), 1);
      Context ctx(make_config(W, H, S, 8, 2));
      pixel_ortho(ctx);
      start_counting(ctx);
      draw_wintris(ctx, tris);
      const std::vector<int> got = read_counts(ctx);
      EXPECT_TRUE(same_counts(got, want, W));
      // The grid's outline is the square [8.5, 50.5]^2: left and top edges owned, right and
      // bottom edges not, so exactly columns 8..49 and rows 9..50.
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
          ASSERT_EQ(at(got, W, x, y), (x >= 8 && x <= 49 && y >= 9 && y <= 50) ? 1 : 0) << x << "," << y;
    }
  }
}

// =====================================================================================
// 2. The top-left rule.
// =====================================================================================

struct Probe {
  int x, y, covered;
};
struct TopLeftCase {
  const char* name;
  std::vector<WinTri> tris;  // counter-clockwise as written
  std::vector<Probe> probes;
};

std::vector<TopLeftCase> top_left_cases() {
  return {
      {"left edge owned",
       {{{10.5, 4.25}, {30.25, 20.25}, {10.5, 40.25}}},
       {{10, 20, 1}, {10, 4, 1}, {10, 39, 1}, {9, 20, 0}, {10, 40, 0}}},
      {"right edge not owned",
       {{{30.5, 4.25}, {30.5, 40.25}, {10.25, 20.25}}},
       {{30, 20, 0}, {30, 10, 0}, {29, 20, 1}, {29, 10, 1}}},
      {"top edge owned",
       {{{5.25, 30.5}, {20.25, 5.25}, {40.25, 30.5}}},
       {{20, 30, 1}, {5, 30, 1}, {39, 30, 1}, {20, 31, 0}, {20, 29, 1}}},
      {"bottom edge not owned",
       {{{5.25, 10.5}, {40.25, 10.5}, {20.25, 35.25}}},
       {{20, 10, 0}, {6, 10, 0}, {20, 11, 1}, {20, 9, 0}}},
      {"rectangle with corners on centres",
       {{{10.5, 5.5}, {20.5, 5.5}, {20.5, 15.5}}, {{10.5, 5.5}, {20.5, 15.5}, {10.5, 15.5}}},
       {{10, 15, 1},
        {19, 15, 1},
        {10, 6, 1},
        {19, 6, 1},
        {10, 5, 0},
        {20, 15, 0},
        {20, 5, 0},
        {10, 16, 0},
        {15, 10, 1},
        {11, 6, 1},
        {12, 7, 1}}},
      {"vertex on a centre, left and top edges",
       {{{20.5, 20.5}, {20.5, 10.25}, {30.25, 20.5}}},
       {{20, 20, 1}, {20, 11, 1}, {29, 20, 1}, {20, 21, 0}, {19, 20, 0}}},
      {"vertex on a centre, right and bottom edges",
       {{{20.5, 20.5}, {20.5, 30.75}, {10.75, 20.5}}},
       {{20, 20, 0}, {20, 25, 0}, {15, 20, 0}, {19, 21, 1}}},
      {"vertex on a centre, right and top edges",
       {{{20.5, 20.5}, {10.75, 20.5}, {20.5, 10.75}}},
       {{20, 20, 0}, {15, 20, 1}, {20, 15, 0}, {19, 19, 1}}},
      {"vertex on a centre, left and bottom edges",
       {{{20.5, 20.5}, {30.25, 20.5}, {20.5, 30.25}}},
       {{20, 20, 0}, {25, 20, 0}, {20, 25, 1}, {21, 21, 1}}},
  };
}

// Each case in both windings (facing does not change ownership) and all three vertex rotations,
// at 4 and 8 sub-pixel bits: the same pixels, the probes as stated, and the reference.
TEST(RasterTopLeft, EdgeOwnershipIndependentOfWindingAndRotation) {
  constexpr int W = 64, H = 64;
  for (const TopLeftCase& tc : top_left_cases()) {
    for (int S : {4, 8}) {
      const std::vector<int> want = ref_counts(tc.tris, W, H, S);
      for (const Probe& p : tc.probes)
        ASSERT_EQ(at(want, W, p.x, p.y), p.covered)
            << "reference disagrees with probe: " << tc.name << " (" << p.x << ", " << p.y << ")";
      for (bool reverse : {false, true}) {
        for (int r = 0; r < 3; ++r) {
          SCOPED_TRACE(::testing::Message()
                       << tc.name << " S=" << S << (reverse ? " clockwise" : " ccw") << " rotation=" << r);
          std::vector<WinTri> tris;
          for (const WinTri& t : tc.tris) tris.push_back(arranged(t, r, reverse));
          Context ctx(make_config(W, H, S, 16, 1));
          pixel_ortho(ctx);
          start_counting(ctx);
          draw_wintris(ctx, tris);
          const std::vector<int> got = read_counts(ctx);
          for (const Probe& p : tc.probes)
            EXPECT_EQ(at(got, W, p.x, p.y), p.covered) << "(" << p.x << ", " << p.y << ")";
          EXPECT_TRUE(same_counts(got, want, W));
        }
      }
    }
  }
}

// Many random triangles with every vertex on a half-integer (pixel centres, pixel corners,
// edge midpoints): edges through pixel centres everywhere. Counts match the reference.
TEST(RasterTopLeft, RandomHalfIntegerTrianglesMatchReference) {
  constexpr int W = 64, H = 64;
  for (int S : {4, 8}) {
    for (uint32_t seed = 1; seed <= 10; ++seed) {
      SCOPED_TRACE(::testing::Message() << "S=" << S << " seed=" << seed);
      std::mt19937 g(seed + 1000u);
      std::vector<WinTri> tris;
      for (int i = 0; i < 60; ++i) {
        auto pt = [&] { return dvec2{uni_int(g, 2 * W + 8) * 0.5 - 2.0, uni_int(g, 2 * H + 8) * 0.5 - 2.0}; };
        tris.push_back({pt(), pt(), pt()});
      }
      Context ctx(make_config(W, H, S, 16, 2));
      pixel_ortho(ctx);
      start_counting(ctx);
      draw_wintris(ctx, tris);
      EXPECT_TRUE(same_counts(read_counts(ctx), ref_counts(tris, W, H, S), W));
    }
  }
}

// =====================================================================================
// 3. Pixel-centre sampling.
// =====================================================================================

TEST(RasterSampling, IntegerRectangleCoversExactlyItsPixels) {
  constexpr int W = 48, H = 40;
  std::mt19937 g(77);
  for (int S : {4, 8}) {
    for (int k = 0; k < 10; ++k) {
      const int x0 = uni_int(g, W - 1), y0 = uni_int(g, H - 1);
      const int x1 = x0 + 1 + uni_int(g, W - x0), y1 = y0 + 1 + uni_int(g, H - y0);
      SCOPED_TRACE(::testing::Message() << "S=" << S << " [" << x0 << ", " << x1 << ") x [" << y0 << ", " << y1 << ")");
      const float fx0 = static_cast<float>(x0), fx1 = static_cast<float>(x1);
      const float fy0 = static_cast<float>(y0), fy1 = static_cast<float>(y1);
      Context ctx(make_config(W, H, S));
      pixel_ortho(ctx);
      start_counting(ctx);
      draw_positions(ctx, {{fx0, fy0, 0}, {fx1, fy0, 0}, {fx1, fy1, 0}, {fx0, fy0, 0}, {fx1, fy1, 0}, {fx0, fy1, 0}});
      const std::vector<int> got = read_counts(ctx);
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
          ASSERT_EQ(at(got, W, x, y), (x >= x0 && x < x1 && y >= y0 && y < y1) ? 1 : 0) << x << "," << y;
    }
  }
}

TEST(RasterSampling, TinyTriangles) {
  constexpr int W = 32, H = 32;
  struct Case {
    WinTri t;
    int x, y;  // the one pixel covered, or x < 0 for none
  };
  const std::vector<Case> cases = {
      {{{10.6, 10.6}, {10.95, 10.6}, {10.6, 10.95}}, -1, -1},   // between centres
      {{{10.55, 3.0}, {10.95, 3.0}, {10.95, 28.0}}, -1, -1},    // tall sliver between two columns
      {{{3.0, 10.55}, {28.0, 10.95}, {3.0, 10.95}}, -1, -1},    // long sliver between two rows
      {{{10.3, 10.3}, {10.9, 10.4}, {10.4, 10.9}}, 10, 10},     // around one centre
      {{{7.45, 20.45}, {7.55, 20.45}, {7.5, 20.56}}, 7, 20},    // a tenth of a pixel, around a centre
      {{{10.5, 10.25}, {10.75, 10.5}, {10.5, 10.75}}, 10, 10},  // centre on its left edge
      {{{10.5, 10.25}, {10.5, 10.75}, {10.25, 10.5}}, -1, -1},  // centre on its right edge
      {{{10.25, 10.5}, {10.75, 10.5}, {10.5, 10.25}}, 10, 10},  // centre on its top edge
      {{{10.25, 10.5}, {10.5, 10.75}, {10.75, 10.5}}, -1, -1},  // centre on its bottom edge
  };
  for (int S : {4, 8}) {
    for (size_t k = 0; k < cases.size(); ++k) {
      for (bool reverse : {false, true}) {
        SCOPED_TRACE(::testing::Message() << "S=" << S << " case " << k << (reverse ? " clockwise" : ""));
        const Case& c = cases[k];
        Context ctx(make_config(W, H, S));
        pixel_ortho(ctx);
        start_counting(ctx);
        draw_wintris(ctx, {arranged(c.t, 0, reverse)});
        std::vector<int> want(static_cast<size_t>(W) * H, 0);
        if (c.x >= 0) want[static_cast<size_t>(c.y) * W + c.x] = 1;
        EXPECT_TRUE(same_counts(read_counts(ctx), want, W));
        EXPECT_TRUE(same_counts(ref_counts({c.t}, W, H, S), want, W)) << "reference";
      }
    }
  }
}

// =====================================================================================
// 4. Clipping.
// =====================================================================================

// Eight user planes at once (half-planes in window pixels, none through a pixel centre: every
// centre is at least 0.25 px from every plane). Drawn as a covering quad and as a jittered grid
// whose shared edges the planes cut: exactly the pixels on the kept side, once.
TEST(RasterClip, EightUserPlanesKeepExactlyTheirSide) {
  constexpr int W = 64, H = 64;
  const std::vector<vec4> planes = {
      {1, 0, 0, -10.25f},   // x >= 10.25
      {-1, 0, 0, 50.75f},   // x <= 50.75
      {0, 1, 0, -8.25f},    // y >= 8.25
      {0, -1, 0, 55.75f},   // y <= 55.75
      {1, 1, 0, -30.5f},    // x + y >= 30.5
      {-1, 1, 0, 30.5f},    // x - y <= 30.5
      {1, -1, 0, 35.5f},    // y - x <= 35.5
      {-1, -1, 0, 100.5f},  // x + y <= 100.5
  };
  std::vector<int> want(static_cast<size_t>(W) * H, 0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      bool in = true;
      for (const vec4& p : planes) in = in && (p.x * (x + 0.5) + p.y * (y + 0.5) + p.w > 0.0);
      want[static_cast<size_t>(y) * W + x] = in ? 1 : 0;
    }
  ASSERT_GT(std::count(want.begin(), want.end(), 1), 1000);

  for (int S : {4, 8}) {
    for (int mesh = 0; mesh < 3; ++mesh) {
      SCOPED_TRACE(::testing::Message() << "S=" << S << " mesh=" << mesh);
      Context ctx(make_config(W, H, S, 16, 2));
      pixel_ortho(ctx);  // identity modelview: eye coordinates are window pixels
      for (int i = 0; i < static_cast<int>(planes.size()); ++i) {
        ctx.clip_plane(i, planes[i]);
        ctx.clip_plane_enable(i, true);
      }
      start_counting(ctx);
      std::vector<vec3> pos;
      if (mesh == 0) {  // a quad beyond the viewport, its diagonal cut by several planes
        pos = {{-10, -10, 0}, {74, -10, 0}, {74, 74, 0}, {-10, -10, 0}, {74, 74, 0}, {-10, 74, 0}};
      } else if (mesh == 1) {  // one huge triangle
        pos = {{-100, -100, 0}, {300, -100, 0}, {-100, 300, 0}};
      } else {  // a jittered 8x8 grid over the viewport
        std::mt19937 g(5);
        constexpr int N = 8;
        std::vector<vec3> v;
        for (int j = 0; j <= N; ++j)
          for (int i = 0; i <= N; ++i) {
            const bool inner = i > 0 && j > 0 && i < N && j < N;
            const double jx = inner ? uni(g, -1.5, 1.5) : 0.0;
            const double jy = inner ? uni(g, -1.5, 1.5) : 0.0;
            v.emplace_back(static_cast<float>(8 * i + jx), static_cast<float>(8 * j + jy), 0.0f);
          }
        for (int j = 0; j < N; ++j)
          for (int i = 0; i < N; ++i) {
            const vec3 a = v[j * (N + 1) + i], b = v[j * (N + 1) + i + 1];
            const vec3 c = v[(j + 1) * (N + 1) + i + 1], d = v[(j + 1) * (N + 1) + i];
            ASSERT_GT(signed_area(a, b, c), 0.0);
            ASSERT_GT(signed_area(a, c, d), 0.0);
            for (const vec3& p : {a, b, c, a, c, d}) pos.push_back(p);
          }
      }
      draw_positions(ctx, pos);
      EXPECT_TRUE(same_counts(read_counts(ctx), want, W));
      EXPECT_GT(ctx.stats().total.clip_primitives_clipped, 0u);
    }
  }
}

// Random user planes (some through mesh vertices, some nearly parallel to mesh edges) cutting a
// jittered grid over the viewport: never a double hit; every pixel centre more than 0.1 px
// inside all planes is hit once, every centre more than 0.1 px outside one is not.
TEST(RasterClip, RandomUserPlanesCutMeshWatertight) {
  constexpr int W = 64, H = 64, N = 8;
  for (int S : {4, 8}) {
    for (uint32_t seed = 1; seed <= 30; ++seed) {
      SCOPED_TRACE(::testing::Message() << "S=" << S << " seed=" << seed);
      std::mt19937 g(seed * 613u);
      std::vector<vec3> v;
      for (int j = 0; j <= N; ++j)
        for (int i = 0; i <= N; ++i) {
          const bool inner = i > 0 && j > 0 && i < N && j < N;
          const double jx = inner ? uni(g, -1.5, 1.5) : 0.0;
          const double jy = inner ? uni(g, -1.5, 1.5) : 0.0;
          v.emplace_back(static_cast<float>(8 * i + jx), static_cast<float>(8 * j + jy), 0.0f);
        }
      std::vector<uint32_t> idx;
      for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
          const uint32_t a = static_cast<uint32_t>(j * (N + 1) + i), b = a + 1, d = a + N + 1, c = d + 1;
          idx.insert(idx.end(), {a, b, c, a, c, d});
        }
      const int nplanes = 3 + uni_int(g, 6);
      std::vector<glm::dvec4> planes;
      for (int k = 0; k < nplanes; ++k) {
        double ang = uni(g, 0.0, 2.0 * std::numbers::pi);
        const vec3 through = k % 3 == 0
                                 ? v[static_cast<size_t>(uni_int(g, static_cast<int>(v.size())))]
                                 : vec3(static_cast<float>(uni(g, 8, 56)), static_cast<float>(uni(g, 8, 56)), 0.0f);
        if (k % 3 == 1) {  // nearly parallel to a grid edge
          const uint32_t t = idx[static_cast<size_t>(uni_int(g, static_cast<int>(idx.size())))];
          const vec3 e = v[t + 1 < v.size() ? t + 1 : t - 1] - v[t];
          ang = std::atan2(static_cast<double>(e.y), static_cast<double>(e.x)) + std::numbers::pi / 2 +
                uni(g, -1e-3, 1e-3);
        }
        const double nx = std::cos(ang), ny = std::sin(ang);
        planes.emplace_back(nx, ny, 0.0, -(nx * through.x + ny * through.y));
      }
      Context ctx(make_config(W, H, S, 16, 2));
      pixel_ortho(ctx);
      for (int k = 0; k < nplanes; ++k) {
        const glm::dvec4& p = planes[static_cast<size_t>(k)];
        ctx.clip_plane(k, vec4(static_cast<float>(p.x), static_cast<float>(p.y), 0.0f, static_cast<float>(p.w)));
        ctx.clip_plane_enable(k, true);
      }
      start_counting(ctx);
      draw_positions(ctx, v, idx);
      const std::vector<int> got = read_counts(ctx);
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
          const int n = at(got, W, x, y);
          ASSERT_LE(n, 1) << "double hit at (" << x << ", " << y << ")";
          double dmin = 1e30;
          for (const glm::dvec4& p : planes) {
            // The plane as the Context stores it: float coefficients.
            const double d =
                static_cast<float>(p.x) * (x + 0.5) + static_cast<float>(p.y) * (y + 0.5) + static_cast<float>(p.w);
            dmin = std::min(dmin, d);
          }
          if (dmin > 0.1) {
            EXPECT_EQ(n, 1) << "gap at (" << x << ", " << y << ")";
          }
          if (dmin < -0.1) {
            EXPECT_EQ(n, 0) << "outside pixel hit at (" << x << ", " << y << ")";
          }
        }
    }
  }
}

// Viewport and scissor: a triangle covering everything touches only viewport ∩ scissor, and
// object pixel (0, 0) maps to window pixel (viewport.x, viewport.y).
TEST(RasterClip, ViewportAndScissorBound) {
  constexpr int W = 64, H = 48;
  Context ctx(make_config(W, H, 8, 16, 2));
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.ortho(0.0f, 32.0f, 0.0f, 16.0f, -1.0f, 1.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.viewport(8, 4, 32, 16);
  start_counting(ctx);
  draw_positions(ctx, {{-1000, -1000, 0}, {1000, -1000, 0}, {0, 1000, 0}});
  draw_positions(ctx, {{2, 3, 0}, {3.2f, 3, 0}, {2, 4.2f, 0}});  // covers object pixel (2, 3) only
  std::vector<int> got = read_counts(ctx);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const bool in = x >= 8 && x < 40 && y >= 4 && y < 20;
      ASSERT_EQ(at(got, W, x, y), !in ? 0 : (x == 10 && y == 7) ? 2 : 1) << x << "," << y;
    }
  start_counting(ctx);
  ctx.scissor(20, 0, 100, 10);
  ctx.scissor_enable(true);
  draw_positions(ctx, {{-1000, -1000, 0}, {1000, -1000, 0}, {0, 1000, 0}});
  got = read_counts(ctx);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const bool in = x >= 20 && x < 40 && y >= 4 && y < 10;
      ASSERT_EQ(at(got, W, x, y), in ? 1 : 0) << x << "," << y;
    }
}

// GL semantics: a plane is transformed by the inverse of the modelview current when it is
// specified, and later draws are tested in eye space.
TEST(RasterClip, UserPlaneUsesModelViewAtSpecification) {
  constexpr int W = 32, H = 32;
  Context ctx(make_config(W, H, 8));
  pixel_ortho(ctx);
  ctx.push_matrix();
  ctx.translate(vec3(5, 0, 0));
  ctx.clip_plane(3, vec4(1, 0, 0, -10.25f));  // object x >= 10.25 under a +5 shift: eye x >= 15.25
  ctx.pop_matrix();
  ctx.clip_plane_enable(3, true);
  start_counting(ctx);
  draw_positions(ctx, {{-10, -10, 0}, {80, -10, 0}, {-10, 80, 0}});
  const std::vector<int> got = read_counts(ctx);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) ASSERT_EQ(at(got, W, x, y), x >= 15 ? 1 : 0) << x << "," << y;
  // Disabling the plane restores the whole triangle.
  ctx.clip_plane_enable(3, false);
  start_counting(ctx);
  draw_positions(ctx, {{-10, -10, 0}, {80, -10, 0}, {-10, 80, 0}});
  EXPECT_TRUE(all_equal(read_counts(ctx), 1, W));
}

// A floor quad (two triangles) from behind the eye to beyond the far distance, in perspective,
// rolled about the view axis: exactly the pixels whose ray meets the floor between the near
// plane (distance 2) and the floor's far edge (distance 50). Pixels within 0.1 px of either
// boundary line are skipped; the rest must match, and nothing is hit twice.
TEST(RasterClip, NearPlaneKeepsTheFarSide) {
  constexpr int W = 64, H = 64;
  constexpr double kNear = 2.0, kEdge = 50.0;
  for (int S : {4, 8}) {
    for (double roll : {0.0, 25.0, -40.0}) {
      SCOPED_TRACE(::testing::Message() << "S=" << S << " roll=" << roll);
      Context ctx(make_config(W, H, S, 16, 2));
      ctx.matrix_mode(MatrixMode::Projection);
      ctx.load_identity();
      ctx.perspective(90.0f, 1.0f, static_cast<float>(kNear), 100.0f);
      ctx.matrix_mode(MatrixMode::ModelView);
      ctx.load_identity();
      ctx.rotate(static_cast<float>(roll), vec3(0, 0, 1));
      start_counting(ctx);
      const float z0 = 5.0f, z1 = static_cast<float>(-kEdge);
      draw_positions(ctx,
                     {{-100, -1, z0}, {100, -1, z0}, {100, -1, z1}, {-100, -1, z0}, {100, -1, z1}, {-100, -1, z1}});
      const std::vector<int> got = read_counts(ctx);
      EXPECT_GT(ctx.stats().total.clip_primitives_clipped, 0u);

      // Floor normal in eye space n = R (0, 1, 0); the ray through NDC (xn, yn) is (xn, yn, -1)
      // (90 degrees, aspect 1) and meets n.p = -1 at distance t = -1 / (n.r).
      const double a = roll * std::numbers::pi / 180.0;
      const double nx = -std::sin(a), ny = std::cos(a);
      int checked = 0, kept = 0;
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
          const int n = at(got, W, x, y);
          ASSERT_LE(n, 1) << x << "," << y;
          const double xn = (x + 0.5) / (W / 2.0) - 1.0, yn = (y + 0.5) / (H / 2.0) - 1.0;
          const double nr = nx * xn + ny * yn;  // n.r; the ray hits at t = -1/nr if nr < 0
          // Boundaries are the lines n.r = -1/kNear and n.r = -1/kEdge; |n| = 1, 32 px per NDC.
          const double d_near = std::abs(nr + 1.0 / kNear) * (W / 2.0);
          const double d_edge = std::abs(nr + 1.0 / kEdge) * (W / 2.0);
          if (d_near < 0.1 || d_edge < 0.1) continue;
          const bool in = nr <= -1.0 / kEdge && nr >= -1.0 / kNear;
          ++checked;
          kept += in;
          EXPECT_EQ(n, in ? 1 : 0) << "pixel (" << x << ", " << y << ")";
        }
      EXPECT_GT(checked, W * H - 2 * W * 2);
      EXPECT_GT(kept, 500);
    }
  }
}

// Guard band: triangles with vertices a million pixels away still fill the viewport exactly
// once, with no gaps along their (clipped) shared edges.
TEST(RasterClip, HugeTrianglesFillViewportOnce) {
  constexpr int W = 80, H = 64;
  const float M = 1.0e6f;
  const std::vector<std::vector<vec3>> meshes = {
      {{-M, -M, 0}, {M, -M, 0}, {M, M, 0}, {-M, -M, 0}, {M, M, 0}, {-M, M, 0}},  // a quad
      {{-M, -M, 0}, {3 * M, -M, 0}, {-M, 3 * M, 0}},                             // one triangle
      {{40.3f, 30.7f, 0},
       {-M, -M, 0},
       {M, -0.7f * M, 0},  // a fan around an
       {40.3f, 30.7f, 0},
       {M, -0.7f * M, 0},
       {0.9f * M, M, 0},  // interior point
       {40.3f, 30.7f, 0},
       {0.9f * M, M, 0},
       {-0.2f * M, 1.1f * M, 0},
       {40.3f, 30.7f, 0},
       {-0.2f * M, 1.1f * M, 0},
       {-M, -M, 0}},
  };
  for (int S : {4, 8}) {
    for (size_t k = 0; k < meshes.size(); ++k) {
      SCOPED_TRACE(::testing::Message() << "S=" << S << " mesh " << k);
      Context ctx(make_config(W, H, S, 32, 2));
      pixel_ortho(ctx);
      start_counting(ctx);
      draw_positions(ctx, meshes[k]);
      EXPECT_TRUE(all_equal(read_counts(ctx), 1, W));
      EXPECT_GT(ctx.stats().total.clip_primitives_clipped, 0u);
    }
  }
}

// Clip-space coordinates far beyond the guard band, up to near the float limit (projection and
// modelview identity, so clip = object coordinates, w = 1). The input is finite, so the
// triangles must be drawn, and correctly: the viewport filled exactly once.
// (When written, meshes 1 and 2 failed: the guard-band intersection in raster/clip.cpp is
// interpolated in float, in + t (out - in), which cancels catastrophically, or overflows, at
// these magnitudes and leaves vertices far outside the guard band; see the report.)
TEST(RasterClip, EnormousFiniteClipCoordinatesFillViewportOnce) {
  constexpr int W = 64, H = 64;
  const float big = 1.0e38f, q = 3.0e10f;  // q NDC units: about 1e12 pixels
  const std::vector<std::vector<vec3>> meshes = {
      {{-0.999f, -0.999f, 0}, {big, -0.999f, 0}, {-0.999f, big, 0}},             // huge one way
      {{-3 * big, -3 * big, 0}, {3 * big, -3 * big, 0}, {0, 3 * big, 0}},        // huge both ways
      {{-q, -q, 0}, {q, -q, 0}, {q, q, 0}, {-q, -q, 0}, {q, q, 0}, {-q, q, 0}},  // a quad
  };
  for (size_t k = 0; k < meshes.size(); ++k) {
    SCOPED_TRACE(::testing::Message() << "mesh " << k);
    Context ctx(make_config(W, H, 8));
    start_counting(ctx);
    draw_positions(ctx, meshes[k]);
    EXPECT_TRUE(all_equal(read_counts(ctx), 1, W));
  }
}

// =====================================================================================
// 5. Facing, culling and lines.
// =====================================================================================

TEST(RasterFacing, CullingByWinding) {
  constexpr int W = 32, H = 32;
  // Left half: a counter-clockwise triangle; right half: a clockwise one.
  const std::vector<vec3> pos = {{1, 1, 0}, {15, 1, 0}, {1, 31, 0}, {17, 1, 0}, {17, 31, 0}, {31, 1, 0}};
  struct Case {
    CullMode cull;
    bool front_ccw;
    bool left, right;
  };
  const std::vector<Case> cases = {
      {CullMode::None, true, true, true},   {CullMode::Back, true, true, false},
      {CullMode::Front, true, false, true}, {CullMode::FrontAndBack, true, false, false},
      {CullMode::Back, false, false, true}, {CullMode::Front, false, true, false},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message() << "cull=" << static_cast<int>(c.cull) << " front_ccw=" << c.front_ccw);
    Context ctx(make_config(W, H, 8));
    pixel_ortho(ctx);
    ctx.cull_face(c.cull);
    ctx.front_face_ccw(c.front_ccw);
    start_counting(ctx);
    draw_positions(ctx, pos);
    const std::vector<int> got = read_counts(ctx);
    int left = 0, right = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) (x < 16 ? left : right) += at(got, W, x, y);
    EXPECT_EQ(left > 0, c.left);
    EXPECT_EQ(right > 0, c.right);
    const int culled = (c.left ? 0 : 1) + (c.right ? 0 : 1);
    EXPECT_EQ(ctx.stats().total.setup_triangles_culled, static_cast<uint64_t>(culled));
  }
}

// Lines are never culled.
TEST(RasterFacing, LinesAreNotCulled) {
  Context ctx(make_config(32, 32, 8));
  pixel_ortho(ctx);
  ctx.cull_face(CullMode::FrontAndBack);
  start_counting(ctx);
  const std::vector<vec3> pos = {{2, 10.3f, 0}, {30, 10.3f, 0}, {30, 20.3f, 0}, {2, 20.3f, 0}};
  VertexInput in;
  in.positions = pos;
  ctx.draw_lines(in);
  const std::vector<int> got = read_counts(ctx);
  EXPECT_EQ(std::count(got.begin(), got.end(), 1), 2 * 28);
}

void draw_line_strip(Context& ctx, const std::vector<vec3>& pts) {
  std::vector<vec3> pos;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    pos.push_back(pts[i]);
    pos.push_back(pts[i + 1]);
  }
  VertexInput in;
  in.positions = pos;
  ctx.draw_lines(in);
}

// How many times each pixel is hit by the line strip through pts, drawn under the pixel ortho.
std::vector<int> line_strip_counts(const HardwareConfig& hw, const std::vector<vec3>& pts) {
  Context ctx(hw);
  pixel_ortho(ctx);
  start_counting(ctx);
  draw_line_strip(ctx, pts);
  return read_counts(ctx);
}

// hits[i] is how many pixels row or column i holds: one where the centre i + 0.5 lies in
// (in_lo, in_hi), none where it lies outside [out_lo, out_hi] (between, the end decides).
void expect_one_hit_between(const std::vector<int>& hits, double in_lo, double in_hi, double out_lo, double out_hi,
                            const char* line) {
  for (size_t i = 0; i < hits.size(); ++i) {
    const double c = static_cast<double>(i) + 0.5;
    if (c > in_lo && c < in_hi) {
      EXPECT_EQ(hits[i], 1) << line << " " << i;
    }
    if (c < out_lo || c > out_hi) {
      EXPECT_EQ(hits[i], 0) << line << " " << i;
    }
  }
}

// An x-major line covers exactly one pixel in every column from its start up to its end, the
// pixel whose centre is within half a pixel of the line; nothing else.
TEST(RasterLines, XMajorOnePixelPerColumn) {
  constexpr int W = 64, H = 48;
  struct Line {
    float x0, y0, x1, y1;
  };
  const std::vector<Line> lines = {
      {5.25f, 20.3f, 50.75f, 20.3f},  // horizontal
      {4.3f, 7.7f, 58.6f, 40.1f},     // shallow rising
      {3.1f, 40.2f, 60.2f, 2.9f},     // shallow falling
      {10.0f, 10.0f, 40.0f, 40.0f},   // 45 degrees (x-major by the tie rule)
      {59.7f, 30.4f, 6.2f, 12.9f},    // right to left
  };
  for (int S : {4, 8}) {
    for (size_t k = 0; k < lines.size(); ++k) {
      SCOPED_TRACE(::testing::Message() << "S=" << S << " line " << k);
      const Line& l = lines[k];
      const std::vector<int> got = line_strip_counts(make_config(W, H, S, 16, 2), {{l.x0, l.y0, 0}, {l.x1, l.y1, 0}});
      const double xa = std::min(l.x0, l.x1), xb = std::max(l.x0, l.x1);
      for (int x = 0; x < W; ++x) {
        const double cx = x + 0.5;
        int hits = 0, row = -1;
        for (int y = 0; y < H; ++y) {
          ASSERT_LE(at(got, W, x, y), 1);
          if (at(got, W, x, y)) {
            ++hits;
            row = y;
          }
        }
        if (cx < xa - 0.01 || cx > xb + 0.01) {
          EXPECT_EQ(hits, 0) << "column " << x;
        } else if (cx > xa + 0.01 && cx < xb - 0.01) {
          ASSERT_EQ(hits, 1) << "column " << x;
          const double yl = l.y0 + (l.y1 - l.y0) * (cx - l.x0) / (l.x1 - l.x0);
          EXPECT_LE(std::abs(row + 0.5 - yl), 0.5 + 1.0 / 16) << "column " << x;
        }
      }
    }
  }
}

// A y-major line: one pixel per row. A polyline of x-major segments, monotone in x: every
// column exactly once across the joints.
TEST(RasterLines, YMajorAndPolylines) {
  constexpr int W = 48, H = 64;
  for (int S : {4, 8}) {
    SCOPED_TRACE(::testing::Message() << "S=" << S);
    {
      const std::vector<int> got = line_strip_counts(make_config(W, H, S), {{10.2f, 3.3f, 0}, {30.9f, 60.6f, 0}});
      std::vector<int> rows(H, 0);
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) rows[y] += at(got, W, x, y);
      expect_one_hit_between(rows, 3.4, 60.5, 3.2, 60.7, "row");
    }
    {
      const std::vector<int> got = line_strip_counts(make_config(W, H, S), {{1.3f, 30.2f, 0},
                                                                            {9.7f, 35.1f, 0},
                                                                            {17.5f, 34.2f, 0},
                                                                            {18.6f, 33.9f, 0},
                                                                            {30.2f, 24.3f, 0},
                                                                            {46.6f, 25.4f, 0}});
      std::vector<int> columns(W, 0);
      for (int x = 0; x < W; ++x)
        for (int y = 0; y < H; ++y) columns[x] += at(got, W, x, y);
      expect_one_hit_between(columns, 1.4, 46.5, 1.2, 46.7, "column");
    }
  }
}

// =====================================================================================
// 6. Perspective-correct interpolation.
// =====================================================================================

// A floor quad in perspective whose colour is an affine function of its eye-space position
// (red along the depth, green across): at every pixel well inside it the colour is that
// function at the point where the pixel-centre ray meets the floor, within 1/255. Window depth
// is affine in screen space (no perspective division): the GL depth of that point.
TEST(RasterInterpolation, PerspectiveCorrectColour) {
  constexpr int W = 128, H = 128;
  constexpr double kFovy = 60.0;
  constexpr double kX = 4.0, kD0 = 1.5, kD1 = 8.0;  // |x| <= kX, distance kD0..kD1, y = -1
  HardwareConfig hw = make_config(W, H, 8, 32, 2);
  Context ctx(hw);
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.perspective(static_cast<float>(kFovy), 1.0f, 1.0f, 100.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
  ctx.clear(kClearColor | kClearDepth);

  auto colour = [&](double x, double d) {
    return vec4(static_cast<float>((d - kD0) / (kD1 - kD0)), static_cast<float>((x + kX) / (2 * kX)), 0.25f, 1.0f);
  };
  const float X = static_cast<float>(kX), Z0 = static_cast<float>(-kD0), Z1 = static_cast<float>(-kD1);
  const std::vector<vec3> pos = {{-X, -1, Z0}, {X, -1, Z0}, {X, -1, Z1}, {-X, -1, Z1}};
  const std::vector<vec4> col = {colour(-kX, kD0), colour(kX, kD0), colour(kX, kD1), colour(-kX, kD1)};
  const std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3};
  VertexInput in;
  in.positions = pos;
  in.colors = col;
  ctx.draw_triangles(in, idx);
  const ColorImage img = ctx.read_color(0);
  const DepthImage depth = ctx.read_depth(0);

  const double f = 1.0 / std::tan(kFovy * std::numbers::pi / 360.0);
  constexpr double kN = 1.0, kF = 100.0;
  auto window_depth = [&](double d) { return 0.5 + 0.5 * ((kF + kN) / (kF - kN) - 2.0 * kF * kN / ((kF - kN) * d)); };
  // The ray through the centre of pixel (x, y) meets the floor at distance t, lateral x.
  auto hit = [&](int x, int y, double& t, double& px) {
    const double xn = (x + 0.5) / (W / 2.0) - 1.0, yn = (y + 0.5) / (H / 2.0) - 1.0;
    if (yn >= 0.0) return false;
    t = f / -yn;
    px = t * xn / f;
    return std::abs(px) < kX && t > kD0 && t < kD1;
  };
  // Window y of the near and far edges: what a screen-linear interpolation would use.
  const double y_near = (1.0 - f / kD0) * (H / 2.0), y_far = (1.0 - f / kD1) * (H / 2.0);
  int checked = 0;
  double max_affine_error = 0.0;
  for (int y = 1; y + 1 < H; ++y)
    for (int x = 1; x + 1 < W; ++x) {
      double t, px;
      bool inside = true;
      for (int dy = -1; dy <= 1 && inside; ++dy)
        for (int dx = -1; dx <= 1 && inside; ++dx) inside = hit(x + dx, y + dy, t, px);
      if (!inside) continue;
      hit(x, y, t, px);
      const vec4 want = colour(px, t);
      const uint8_t* p = &img.rgba8[4 * (static_cast<size_t>(y) * W + x)];
      EXPECT_LE(std::abs(p[0] - 255.0 * want.r), 1.0) << "red at (" << x << ", " << y << ")";
      EXPECT_LE(std::abs(p[1] - 255.0 * want.g), 1.0) << "green at (" << x << ", " << y << ")";
      EXPECT_EQ(p[2], 64) << "(" << x << ", " << y << ")";  // 0.25 * 255 + 0.5 = 64.25
      EXPECT_EQ(p[3], 255);
      // 1e-4: the depth gradient near the far edge times the snap (1/512 px), plus float
      // transform error.
      EXPECT_NEAR(depth.unit(static_cast<size_t>(y) * W + x), window_depth(t), 1e-4) << "(" << x << ", " << y << ")";
      max_affine_error = std::max(max_affine_error, std::abs(want.r - ((y + 0.5) - y_near) / (y_far - y_near)));
      ++checked;
    }
  EXPECT_GT(checked, 2000);
  // The test discriminates: screen-linear interpolation would be far off.
  EXPECT_GT(max_affine_error, 0.2);
}

// =====================================================================================
// 7. Bad input.
// =====================================================================================

TEST(RasterBadInput, NonFinitePositionThrowsNamingCallAndVertex) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  struct Case {
    std::vector<vec3> pos;
    bool lines;
    const char* call;
    const char* vertex;
  };
  const std::vector<Case> cases = {
      {{{1, 1, 0}, {nan, 2, 0}, {3, 1, 0}}, false, "draw_triangles", "vertex 1"},
      {{{1, 1, 0}, {2, 2, 0}, {3, 1, 0}, {1, 1, 0}, {2, 2, 0}, {3, 1, -inf}}, false, "draw_triangles", "vertex 5"},
      {{{inf, 1, 0}, {2, 2, 0}, {3, 1, 0}}, false, "draw_triangles", "vertex 0"},
      {{{1, 1, 0}, {2, nan, 0}}, true, "draw_lines", "vertex 1"},
  };
  for (const Case& c : cases) {
    Context ctx(make_config(16, 16, 8));
    pixel_ortho(ctx);
    start_counting(ctx);
    VertexInput in;
    in.positions = c.pos;
    try {
      if (c.lines) ctx.draw_lines(in);
      else ctx.draw_triangles(in);
      ADD_FAILURE() << c.call << " did not throw";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(c.call), std::string::npos) << what;
      EXPECT_NE(what.find(c.vertex), std::string::npos) << what;
    }
    EXPECT_TRUE(all_equal(read_counts(ctx), 0, 16)) << "a rejected draw must draw nothing";
  }
}

TEST(RasterBadInput, BadIndicesAndCountsThrow) {
  Context ctx(make_config(16, 16, 8));
  pixel_ortho(ctx);
  start_counting(ctx);
  const std::vector<vec3> pos = {{1, 1, 0}, {9, 1, 0}, {1, 9, 0}};
  VertexInput in;
  in.positions = pos;
  const std::vector<uint32_t> out_of_range = {0, 1, 3};
  try {
    ctx.draw_triangles(in, out_of_range);
    ADD_FAILURE() << "index 3 of 3 positions accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("draw_triangles"), std::string::npos) << what;
    EXPECT_NE(what.find("index 2"), std::string::npos) << what;
  }
  const std::vector<uint32_t> huge = {0, 1, 0xFFFFFFFFu};
  EXPECT_THROW(ctx.draw_triangles(in, huge), Error);
  const std::vector<uint32_t> line_out_of_range = {0, 3};
  EXPECT_THROW(ctx.draw_lines(in, line_out_of_range), Error);
  const std::vector<uint32_t> four = {0, 1, 2, 0};
  EXPECT_THROW(ctx.draw_triangles(in, four), Error);
  EXPECT_THROW(ctx.draw_lines(in), Error);  // 3 vertices are not a whole number of lines
  const std::vector<vec4> two_colours = {vec4(1), vec4(1)};
  VertexInput bad_colours = in;
  bad_colours.colors = two_colours;
  EXPECT_THROW(ctx.draw_triangles(bad_colours), Error);
  EXPECT_TRUE(all_equal(read_counts(ctx), 0, 16));
}

// Finite input that overflows in the transform: the triangle is dropped (and counted), the
// other triangles of the same draw are drawn, and no other pixel is touched.
TEST(RasterBadInput, NonFiniteAfterTransformDrawsNothing) {
  constexpr int W = 64, H = 64;
  for (int S : {4, 8}) {
    SCOPED_TRACE(::testing::Message() << "S=" << S);
    Context ctx(make_config(W, H, S, 16, 2));
    pixel_ortho(ctx);
    start_counting(ctx);
    ctx.scale(vec3(1.0e38f));
    // Scaled by 1e38 and by the projection's 2/64, x = 120 overflows to +inf; x = y = 1e-37
    // lands at 10 pixels.
    const float e = 1.0e-37f;
    const std::vector<vec3> pos = {
        {0, 0, 0}, {120, 0, 0},    {0, 1, 0},      // vertex 1 becomes infinite
        {0, 0, 0}, {e, 0, 0},      {0, e, 0},      // finite: (0, 0), (10, 0), (0, 10) pixels
        {0, 0, 0}, {-120, 120, 0}, {120, 120, 0},  // two vertices infinite, of both signs
    };
    draw_positions(ctx, pos);
    const std::vector<int> got = read_counts(ctx);
    const std::vector<int> want = ref_counts({{{0, 0}, {10, 0}, {0, 10}}}, W, H, S);
    EXPECT_EQ(std::count(want.begin(), want.end(), 1), 45);
    EXPECT_TRUE(same_counts(got, want, W));
    EXPECT_EQ(ctx.stats().total.geometry_primitives_nonfinite, 2u);

    // A modelview that is itself infinite: 0 * inf makes every clip coordinate NaN.
    ctx.reset_stats();
    ctx.scale(vec3(1.0e38f));
    draw_positions(ctx, {{1, 1, 0}, {30, 1, 0}, {1, 30, 0}, {2, 2, 0}, {3, 2, 0}, {2, 3, 0}});
    VertexInput in;
    const std::vector<vec3> line = {{1, 1, 0}, {30, 20, 0}};
    in.positions = line;
    ctx.draw_lines(in);
    EXPECT_TRUE(same_counts(read_counts(ctx), want, W)) << "nothing more drawn";
    EXPECT_EQ(ctx.stats().total.geometry_primitives_nonfinite, 3u);
  }
}

}  // namespace
}  // namespace onyx
