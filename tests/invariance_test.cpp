// DESIGN.md rule 4: the output bits depend only on the command stream and the hardware
// configuration, not on the tile size, the thread count, or the rotation in which a
// triangle's vertices are given; and rule 5: redrawing the same triangle with depth EQUAL
// passes on every pixel it covers, whatever the colours.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "io/image_io.hpp"
#include "pipeline/context.hpp"
#include "tests/support/hardware.hpp"

namespace onyx {
namespace {

using glm::vec3;
using glm::vec4;

// ---- random numbers: raw mt19937 bits only (the <random> distributions are
// implementation-defined), turned into floats exactly ----

float unit(std::mt19937& g) { return static_cast<float>(g() >> 8) * (1.0f / 16777216.0f); }  // [0, 1)
float uni(std::mt19937& g, float lo, float hi) { return lo + (hi - lo) * unit(g); }
int uni_int(std::mt19937& g, int n) { return static_cast<int>(g() % static_cast<uint32_t>(n)); }

// ---- the command stream ----

struct Tri {
  vec3 p[3];
  vec4 c[3];
};
struct Seg {
  vec3 p[2];
  vec4 c[2];
};

struct Stream {
  std::vector<Tri> opaque;       // Z0 LESS, written
  std::vector<Tri> layer;        // Z1 LESS, written; colour masked
  std::vector<Tri> transparent;  // Z0 LEQUAL and Z1 GEQUAL, alpha blended
  std::vector<Seg> lines;        // additive
};

// Triangles in eye space in front of a camera at the origin looking down -z. Some are large
// enough to cross the near plane and the sides of the frustum; a few lie behind the eye.
Tri random_tri(std::mt19937& g, float alpha_lo, float alpha_hi) {
  Tri t;
  const int kind = uni_int(g, 20);
  const float spread = kind == 0 ? 40.0f : kind == 1 ? 12.0f : uni(g, 0.8f, 4.0f);
  const vec3 centre{uni(g, -10.0f, 10.0f), uni(g, -8.0f, 8.0f), kind == 2 ? uni(g, 0.5f, 3.0f) : uni(g, -30.0f, -2.0f)};
  for (int k = 0; k < 3; ++k) {
    t.p[k] = centre + spread * vec3{uni(g, -1.0f, 1.0f), uni(g, -1.0f, 1.0f), uni(g, -1.0f, 1.0f)};
    t.c[k] = vec4{unit(g), unit(g), unit(g), uni(g, alpha_lo, alpha_hi)};
  }
  return t;
}

Stream make_stream(uint32_t seed) {
  std::mt19937 g(seed);
  Stream s;
  for (int i = 0; i < 180; ++i) s.opaque.push_back(random_tri(g, 1.0f, 1.0f));
  for (int i = 0; i < 60; ++i) s.layer.push_back(random_tri(g, 1.0f, 1.0f));
  for (int i = 0; i < 90; ++i) s.transparent.push_back(random_tri(g, 0.15f, 0.85f));
  for (int i = 0; i < 40; ++i) {
    const Tri t = random_tri(g, 0.3f, 0.6f);
    s.lines.push_back({{t.p[0], t.p[1]}, {t.c[0] * 0.25f, t.c[1] * 0.25f}});
  }
  return s;
}

// How the vertices of each primitive are given: rotation 0, 1, 2 of every triangle (a line's
// endpoints swapped for odd rotations), or kRandomRotation: each primitive its own rotation.
constexpr int kRandomRotation = -1;

struct Options {
  int tile = 64;
  int threads = 1;
  int subpixel_bits = 8;
  int rotation = 0;
  bool indexed = false;  // one shared vertex array with an index list, instead of flat arrays
};

// Draws tris[begin, end) with the given vertex rotation.
void draw_tris(Context& ctx, const std::vector<Tri>& tris, size_t begin, size_t end, const Options& o,
               std::mt19937& rot) {
  std::vector<vec3> pos;
  std::vector<vec4> col;
  std::vector<uint32_t> idx;
  for (size_t i = begin; i < end; ++i) {
    const int r = o.rotation == kRandomRotation ? uni_int(rot, 3) : o.rotation;
    if (o.indexed) {
      // The triangle's vertices stored in reverse, addressed by rotated indices.
      const uint32_t base = static_cast<uint32_t>(pos.size());
      for (int k = 2; k >= 0; --k) {
        pos.push_back(tris[i].p[k]);
        col.push_back(tris[i].c[k]);
      }
      for (int k = 0; k < 3; ++k) idx.push_back(base + 2 - static_cast<uint32_t>((k + r) % 3));
    } else {
      for (int k = 0; k < 3; ++k) {
        pos.push_back(tris[i].p[(k + r) % 3]);
        col.push_back(tris[i].c[(k + r) % 3]);
      }
    }
  }
  VertexInput in;
  in.positions = pos;
  in.colors = col;
  ctx.draw_triangles(in, idx);
}

void draw_segs(Context& ctx, const std::vector<Seg>& segs, const Options& o, std::mt19937& rot) {
  std::vector<vec3> pos;
  std::vector<vec4> col;
  for (const Seg& s : segs) {
    const int r = o.rotation == kRandomRotation ? uni_int(rot, 3) : o.rotation;
    const int a = r % 2, b = 1 - a;
    pos.push_back(s.p[a]);
    pos.push_back(s.p[b]);
    col.push_back(s.c[a]);
    col.push_back(s.c[b]);
  }
  VertexInput in;
  in.positions = pos;
  in.colors = col;
  ctx.draw_lines(in);
}

struct Output {
  std::vector<uint8_t> color;
  std::vector<uint32_t> depth0, depth1;
  std::vector<uint16_t> stencil;
  std::vector<uint64_t> queries;
  UnitCounters counters;
};

constexpr int W = 160, H = 120;  // not a multiple of most tile sizes: partial tiles at the edges

// The framebuffer the streams are drawn into: one colour buffer, two Z buffers, 8 stencil planes,
// no accumulation buffer.
HardwareConfig stream_hw(int width, int height, int subpixel_bits, int tile, int threads) {
  HardwareConfig hw = test::tiled_hw(width, height, tile, threads);
  hw.color_buffers = 1;
  hw.depth_buffers = 2;
  hw.stencil_bits = 8;
  hw.accum_format = AccumFormat::None;
  hw.subpixel_bits = subpixel_bits;
  return hw;
}

// Colour buffer 0, both Z buffers, the stencil planes and the frame's counters into out.
void read_buffers(Context& ctx, Output& out) {
  out.color = ctx.read_color(0).rgba8;
  out.depth0 = ctx.read_depth(0).values;
  out.depth1 = ctx.read_depth(1).values;
  out.stencil = ctx.read_stencil().values;
  out.counters = ctx.stats().total;
}

Output render(const Stream& s, const Options& o) {
  Context ctx(stream_hw(W, H, o.subpixel_bits, o.tile, o.threads));
  std::mt19937 rot(12345);
  Output out;

  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.perspective(55.0f, static_cast<float>(W) / H, 1.0f, 40.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
  ctx.rotate(7.0f, vec3(0.2f, 1.0f, 0.1f));
  ctx.clear_color(vec4(0.1f, 0.2f, 0.3f, 0.4f));
  ctx.clear_depth(1.0);
  ctx.clear_stencil(0);
  ctx.clear(kClearColor | kClearDepth | kClearStencil);
  ctx.stencil_enable(true);
  ctx.stencil_func(CompareFunc::Always, 0, 0xff);
  ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Incr);

  // Opaque: Z0 LESS, in chunks with the cull mode changing between them.
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_write(0);
  for (size_t b = 0; b < s.opaque.size(); b += 30) {
    ctx.cull_face((b / 30) % 3 == 1 ? CullMode::Back : CullMode::None);
    draw_tris(ctx, s.opaque, b, std::min(s.opaque.size(), b + 30), o, rot);
  }
  ctx.cull_face(CullMode::None);

  // A second depth layer into Z1 (Z0 not tested), colour writes only to red and alpha.
  int q = ctx.begin_query();
  ctx.depth_function(0, CompareFunc::None);
  ctx.depth_function(1, CompareFunc::Less);
  ctx.depth_write(1);
  ctx.color_mask(true, false, false, true);
  draw_tris(ctx, s.layer, 0, s.layer.size(), o, rot);
  ctx.end_query();
  out.queries.push_back(ctx.query_result(q));  // a sync point in the middle of the stream
  ctx.color_mask(true, true, true, true);

  // A partial clear of Z1 under a scissor.
  ctx.scissor(23, 17, 61, 45);
  ctx.scissor_enable(true);
  ctx.depth_clear(1, 0.9);
  ctx.scissor_enable(false);

  // Transparent, blended, in front of Z0; then, under a scissor, also behind Z1. Depth-fail
  // fragments count in the stencil too.
  q = ctx.begin_query();
  ctx.depth_function(0, CompareFunc::LEqual);
  ctx.depth_function(1, CompareFunc::None);
  ctx.depth_write(Context::kNoBuffer);
  ctx.blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
  ctx.stencil_op(StencilOp::Keep, StencilOp::Incr, StencilOp::Incr);
  draw_tris(ctx, s.transparent, 0, 45, o, rot);
  ctx.depth_function(1, CompareFunc::GEqual);
  ctx.scissor(9, 31, 117, 70);
  ctx.scissor_enable(true);
  draw_tris(ctx, s.transparent, 45, s.transparent.size(), o, rot);
  ctx.scissor_enable(false);
  ctx.end_query();

  // Lines, additive, written into Z0.
  ctx.depth_function(1, CompareFunc::None);
  ctx.depth_write(0);
  ctx.blend_function(BlendFactor::One, BlendFactor::One);
  draw_segs(ctx, s.lines, o, rot);
  out.queries.push_back(ctx.query_result(q));

  read_buffers(ctx, out);
  return out;
}

template <class T>
::testing::AssertionResult same(const std::vector<T>& a, const std::vector<T>& b, const char* what,
                                size_t per_pixel = 1) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << what << ": sizes differ";
  size_t bad = 0, first = 0;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i] && bad++ == 0) first = i;
  if (bad == 0) return ::testing::AssertionSuccess();
  const size_t pixel = first / per_pixel;
  return ::testing::AssertionFailure() << what << ": " << bad << " values differ, first at pixel (" << pixel % W << ", "
                                       << pixel / W << "): " << +a[first] << " vs " << +b[first];
}

void expect_same(const Output& a, const Output& b, bool same_tiles) {
  EXPECT_TRUE(same(a.color, b.color, "colour", 4));
  EXPECT_TRUE(same(a.depth0, b.depth0, "Z0"));
  EXPECT_TRUE(same(a.depth1, b.depth1, "Z1"));
  EXPECT_TRUE(same(a.stencil, b.stencil, "stencil"));
  EXPECT_EQ(a.queries, b.queries);
  // The unit counters too (DESIGN.md rule 7: counts are part of the output); only the number
  // of (triangle, tile) bins depends on the tile size.
  UnitCounters ca = a.counters, cb = b.counters;
  if (!same_tiles) ca.setup_tile_bins = cb.setup_tile_bins = 0;
  EXPECT_TRUE(ca == cb) << "unit counters differ (raster fragments " << ca.raster_fragments << " vs "
                        << cb.raster_fragments << ", depth tests " << ca.depth_tests << " vs " << cb.depth_tests << ")";
}

// The stream is not trivial: it exercises what it claims to.
void expect_rich(const Output& o) {
  std::set<uint32_t> colours;
  for (size_t i = 0; i + 3 < o.color.size(); i += 4) {
    uint32_t v;
    std::memcpy(&v, &o.color[i], 4);
    colours.insert(v);
  }
  EXPECT_GT(colours.size(), 2000u);
  EXPECT_GE(*std::max_element(o.stencil.begin(), o.stencil.end()), 4);
  const uint32_t zmax = 0xFFFFFFu;  // 1.0 in the default Fixed24 format
  EXPECT_GT(std::count_if(o.depth0.begin(), o.depth0.end(), [&](uint32_t z) { return z < zmax; }), W * H / 2);
  EXPECT_GT(std::count_if(o.depth1.begin(), o.depth1.end(), [&](uint32_t z) { return z < zmax; }), W * H / 4);
  ASSERT_EQ(o.queries.size(), 2u);
  EXPECT_GT(o.queries[0], 1000u);
  EXPECT_GT(o.queries[1], 100u);
  EXPECT_GT(o.counters.clip_primitives_clipped, 10u);
  EXPECT_GT(o.counters.clip_primitives_rejected, 1u);
  EXPECT_GT(o.counters.setup_triangles_culled, 1u);
}

// =====================================================================================
// 1. Tile size and thread count.
// =====================================================================================

TEST(Invariance, TileSizeAndThreadCount) {
  for (int S : {8, 4}) {
    SCOPED_TRACE(::testing::Message() << "subpixel_bits=" << S);
    const Stream s = make_stream(2024u + static_cast<uint32_t>(S));
    Options base;
    base.subpixel_bits = S;
    const Output ref = render(s, base);
    expect_rich(ref);
    for (int tile : {8, 16, 32, 64, 128}) {
      for (int threads : {1, 2, 3, 4}) {
        if (S == 4 && threads != 3) continue;  // the full matrix once is enough
        SCOPED_TRACE(::testing::Message() << "tile=" << tile << " threads=" << threads);
        Options o = base;
        o.tile = tile;
        o.threads = threads;
        expect_same(render(s, o), ref, tile == base.tile);
      }
    }
  }
}

// A draw of 512 primitives or more runs its geometry stage in parts on every thread, and one of
// 16,384 triangles or more is binned in chunks on every thread (pipeline/context.cpp): the
// triangles keep their order, so the bits, the counters and the query are those of one thread,
// indexed or not, lit or not, triangles and lines (20,000 triangles; 9,000 lines, 18,000 triangles).
TEST(Invariance, LargeDrawsInPartsEqualOneThread) {
  std::mt19937 g(77);
  std::vector<Tri> tris;
  for (int i = 0; i < 20000; ++i) tris.push_back(random_tri(g, 0.3f, 1.0f));
  std::vector<Seg> segs;
  for (int i = 0; i < 9000; ++i) {
    const Tri t = random_tri(g, 0.5f, 0.5f);
    segs.push_back({{t.p[0], t.p[1]}, {t.c[0], t.c[1]}});
  }
  auto run = [&](int threads, bool indexed) {
    Context ctx(stream_hw(W, H, 8, 32, threads));
    ctx.matrix_mode(MatrixMode::Projection);
    ctx.perspective(55.0f, static_cast<float>(W) / H, 1.0f, 40.0f);
    ctx.matrix_mode(MatrixMode::ModelView);
    ctx.clear(kClearColor | kClearDepth | kClearStencil);
    ctx.stencil_enable(true);
    ctx.stencil_func(CompareFunc::Always, 0, 0xff);
    ctx.stencil_op(StencilOp::Keep, StencilOp::Incr, StencilOp::Incr);
    ctx.depth_function(0, CompareFunc::LEqual);
    ctx.depth_write(0);
    ctx.cull_face(CullMode::Back);
    Options o;
    o.indexed = indexed;
    o.rotation = kRandomRotation;
    std::mt19937 rot(5);
    const int q = ctx.begin_query();
    draw_tris(ctx, tris, 0, tris.size(), o, rot);
    ctx.end_query();
    ctx.cull_face(CullMode::None);
    ctx.blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
    ctx.lighting_enable(true);
    ctx.light_enable(0, true);
    ctx.color_material(true);
    draw_tris(ctx, tris, 0, tris.size(), o, rot);
    ctx.lighting_enable(false);
    ctx.blend_function(BlendFactor::One, BlendFactor::One);
    draw_segs(ctx, segs, o, rot);
    Output out;
    out.queries.push_back(ctx.query_result(q));
    read_buffers(ctx, out);
    return out;
  };
  for (const bool indexed : {false, true}) {
    SCOPED_TRACE(::testing::Message() << "indexed=" << indexed);
    const Output ref = run(1, indexed);
    EXPECT_GT(ref.counters.clip_primitives_clipped, 100u);
    EXPECT_GT(ref.counters.setup_triangles_culled, 1000u);
    EXPECT_GT(ref.queries[0], 10000u);
    for (const int threads : {2, 3}) {
      SCOPED_TRACE(::testing::Message() << "threads=" << threads);
      expect_same(run(threads, indexed), ref, true);
    }
  }
}

// Back-to-back clears within a batch: a clear its tile's next clear wholly overwrites stores
// nothing (pipeline/context.cpp). Random buffers, values, write masks and scissors, recorded
// back to back or each in its own batch (a finish after each): the same buffers and the same
// counts, with less memory written.
TEST(Invariance, BackToBackClearsEqualClearsOneAtATime) {
  auto run = [](uint32_t seed, bool batched) {
    std::mt19937 g(seed);
    HardwareConfig hw = stream_hw(W, H, 8, 32, 2);
    hw.accum_format = AccumFormat::Int16;
    Context ctx(hw);
    for (int i = 0; i < 40; ++i) {
      ctx.clear_color(vec4(unit(g), unit(g), unit(g), unit(g)));
      ctx.clear_depth(unit(g));
      ctx.clear_stencil(static_cast<uint32_t>(g() & 0xFFu));
      ctx.clear_accum(vec4(unit(g), -unit(g), unit(g), unit(g)));
      ctx.color_write_mask(uni_int(g, 3) == 0 ? static_cast<uint32_t>(g()) : 0xFFFFFFFFu);
      ctx.stencil_write_mask(uni_int(g, 3) == 0 ? static_cast<uint32_t>(g()) : 0xFFFFFFFFu);
      const bool scissor = uni_int(g, 3) == 0;
      ctx.scissor(uni_int(g, W), uni_int(g, H), uni_int(g, W), uni_int(g, H));
      ctx.scissor_enable(scissor);
      const uint32_t bits[] = {kClearDepth | kClearStencil, kClearColor, kClearDepth, kClearStencil,
                               kClearColor | kClearDepth | kClearStencil | kClearAccum};
      ctx.clear(bits[uni_int(g, 5)]);
      if (!batched) ctx.finish();
    }
    Output out;
    out.color = ctx.read_color(0).rgba8;
    out.depth0 = ctx.read_depth(0).values;
    out.stencil = ctx.read_stencil().values;
    const AccumImage a = ctx.read_accum();
    for (int16_t v : a.raw16) out.queries.push_back(static_cast<uint64_t>(static_cast<uint16_t>(v)));
    out.counters = ctx.stats().total;
    return out;
  };
  uint64_t saved = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed=" << seed);
    Output batched = run(seed, true), single = run(seed, false);
    EXPECT_LE(batched.counters.memory_bytes_written, single.counters.memory_bytes_written);
    saved += single.counters.memory_bytes_written - batched.counters.memory_bytes_written;
    batched.counters.memory_bytes_written = single.counters.memory_bytes_written = 0;
    expect_same(batched, single, true);
  }
  EXPECT_GT(saved, 0u);  // some clears were wholly overwritten
}

// =====================================================================================
// 2. Vertex rotation (and index lists).
// =====================================================================================

TEST(Invariance, VertexRotation) {
  for (uint32_t seed : {7u, 8u}) {
    SCOPED_TRACE(::testing::Message() << "seed=" << seed);
    const Stream s = make_stream(seed);
    Options base;
    base.tile = 32;
    base.threads = 2;
    const Output ref = render(s, base);
    expect_rich(ref);
    for (int rotation : {1, 2, kRandomRotation}) {
      for (bool indexed : {false, true}) {
        SCOPED_TRACE(::testing::Message() << "rotation=" << rotation << " indexed=" << indexed);
        Options o = base;
        o.rotation = rotation;
        o.indexed = indexed;
        expect_same(render(s, o), ref, true);
      }
    }
    // Rotation and tiling together.
    Options o = base;
    o.rotation = kRandomRotation;
    o.tile = 16;
    o.threads = 3;
    expect_same(render(s, o), ref, false);
  }
}

// =====================================================================================
// 3. Depth EQUAL redraw.
// =====================================================================================

// A mesh built in screen space (so that it does not overlap itself), each vertex at its own
// random distance: vertex (xn, yn) in NDC at distance d is the eye point
// (xn d tan(fov/2) aspect, yn d tan(fov/2), -d).
struct Mesh {
  std::vector<vec3> pos;
  std::vector<uint32_t> idx;
};

Mesh screen_grid(std::mt19937& g, int nx, int ny, float x0, float x1, float y0, float y1, float d0, float d1,
                 float tan_half, float aspect) {
  Mesh m;
  const float cx = (x1 - x0) / static_cast<float>(nx), cy = (y1 - y0) / static_cast<float>(ny);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      float xn = x0 + cx * static_cast<float>(i), yn = y0 + cy * static_cast<float>(j);
      if (i > 0 && j > 0 && i < nx && j < ny) {
        xn += cx * uni(g, -0.2f, 0.2f);
        yn += cy * uni(g, -0.2f, 0.2f);
      }
      const float d = uni(g, d0, d1);
      m.pos.emplace_back(xn * d * tan_half * aspect, yn * d * tan_half, -d);
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const uint32_t a = static_cast<uint32_t>(j * (nx + 1) + i), b = a + 1;
      const uint32_t d = a + static_cast<uint32_t>(nx + 1), c = d + 1;
      if (uni_int(g, 2)) {
        m.idx.insert(m.idx.end(), {a, b, c, a, c, d});
      } else {
        m.idx.insert(m.idx.end(), {a, b, d, b, c, d});
      }
    }
  return m;
}

std::vector<vec4> random_colours(std::mt19937& g, size_t n, vec4 lo, vec4 hi) {
  std::vector<vec4> c(n);
  for (vec4& v : c) v = vec4{uni(g, lo.r, hi.r), uni(g, lo.g, hi.g), uni(g, lo.b, hi.b), uni(g, lo.a, hi.a)};
  return c;
}

void draw_mesh(Context& ctx, const Mesh& m, const std::vector<vec4>& colours, int rotation, bool reverse_order,
               bool indexed) {
  std::vector<uint32_t> idx;
  const size_t n = m.idx.size() / 3;
  for (size_t t = 0; t < n; ++t) {
    const size_t src = reverse_order ? n - 1 - t : t;
    for (int k = 0; k < 3; ++k) idx.push_back(m.idx[3 * src + static_cast<size_t>((k + rotation) % 3)]);
  }
  VertexInput in;
  if (indexed) {
    in.positions = m.pos;
    in.colors = colours;
    ctx.draw_triangles(in, idx);
  } else {
    std::vector<vec3> pos;
    std::vector<vec4> col;
    for (uint32_t i : idx) {
      pos.push_back(m.pos[i]);
      col.push_back(colours[i]);
    }
    in.positions = pos;
    in.colors = col;
    ctx.draw_triangles(in);
  }
}

TEST(Invariance, DepthEqualRedrawPassesEverywhere) {
  const DepthFormat formats[] = {DepthFormat::Fixed16, DepthFormat::Fixed24, DepthFormat::Fixed32,
                                 DepthFormat::Float32};
  for (DepthFormat fmt : formats) {
    for (int S : {4, 8}) {
      SCOPED_TRACE(::testing::Message() << "depth_format=" << to_string(fmt) << " S=" << S);
      HardwareConfig hw;
      hw.width = W;
      hw.height = H;
      hw.color_buffers = 1;
      hw.depth_buffers = 1;
      hw.depth_format = fmt;
      hw.accum_format = AccumFormat::None;
      hw.subpixel_bits = S;
      hw.tile_size = S == 4 ? 16 : 64;
      hw.threads = 2;
      Context ctx(hw);
      const float fovy = 60.0f, aspect = static_cast<float>(W) / H;
      ctx.matrix_mode(MatrixMode::Projection);
      ctx.load_identity();
      ctx.perspective(fovy, aspect, 0.5f, 50.0f);
      ctx.matrix_mode(MatrixMode::ModelView);
      ctx.load_identity();
      const float tan_half = 0.57735027f;  // tan(30 degrees)
      std::mt19937 g(99u + static_cast<uint32_t>(S));
      // A far mesh and a nearer one covering part of it: hidden fragments of the far mesh
      // must fail EQUAL, visible ones pass.
      const Mesh far = screen_grid(g, 12, 9, -0.85f, 0.75f, -0.8f, 0.85f, 12.0f, 20.0f, tan_half, aspect);
      const Mesh near = screen_grid(g, 5, 4, -0.3f, 0.95f, -0.95f, 0.2f, 3.0f, 8.0f, tan_half, aspect);

      ctx.clear_color(vec4(0, 0, 0, 0));
      ctx.clear(kClearColor | kClearDepth | kClearStencil);
      ctx.stencil_enable(true);
      ctx.stencil_func(CompareFunc::Always, 0, 0xff);
      ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Incr);
      // Pass 1: depth LESS, red; the stencil counts how often the far mesh covers each pixel.
      ctx.depth_function(0, CompareFunc::Less);
      draw_mesh(ctx, far, random_colours(g, far.pos.size(), vec4(1, 0, 0, 1), vec4(1, 0.1f, 0.5f, 1)), 0, false, true);
      const StencilImage st = ctx.read_stencil();
      ASSERT_LE(*std::max_element(st.values.begin(), st.values.end()), 1) << "the mesh overlaps itself";
      const auto far_covered = static_cast<uint64_t>(std::count(st.values.begin(), st.values.end(), 1));
      ASSERT_GT(far_covered, static_cast<uint64_t>(W * H / 2));
      ctx.stencil_enable(false);
      draw_mesh(ctx, near, random_colours(g, near.pos.size(), vec4(1, 0, 0, 1), vec4(1, 0.1f, 0.5f, 1)), 0, false,
                true);
      const DepthImage z = ctx.read_depth(0);
      const uint32_t zmax = z.values[0];  // a corner: never covered
      const auto covered =
          static_cast<uint64_t>(std::count_if(z.values.begin(), z.values.end(), [&](uint32_t v) { return v != zmax; }));
      ASSERT_GT(covered, far_covered);

      // Pass 2..4: EQUAL with other colours, other vertex rotations, reversed triangle order,
      // flat arrays instead of an index list.
      ctx.depth_function(0, CompareFunc::Equal);
      struct Redraw {
        int rotation;
        bool reverse, indexed;
        vec4 lo, hi;
      };
      const Redraw redraws[] = {
          {0, false, true, vec4(0, 0.2f, 0, 1), vec4(0, 1, 1, 1)},
          {1, true, false, vec4(0, 0, 0.3f, 1), vec4(0, 0.1f, 1, 1)},
          {2, false, false, vec4(0.2f, 0.2f, 0.2f, 1), vec4(0.3f, 0.3f, 0.3f, 1)},
      };
      for (const Redraw& r : redraws) {
        SCOPED_TRACE(::testing::Message()
                     << "rotation=" << r.rotation << " reverse=" << r.reverse << " indexed=" << r.indexed);
        const int query = ctx.begin_query();
        draw_mesh(ctx, far, random_colours(g, far.pos.size(), r.lo, r.hi), r.rotation, r.reverse, r.indexed);
        draw_mesh(ctx, near, random_colours(g, near.pos.size(), r.lo, r.hi), r.rotation, r.reverse, r.indexed);
        ctx.end_query();
        EXPECT_EQ(ctx.query_result(query), covered);
        const ColorImage img = ctx.read_color(0);
        size_t wrong = 0;
        for (size_t i = 0; i < z.values.size(); ++i) {
          const uint8_t* p = &img.rgba8[4 * i];
          bool ok = true;
          if (z.values[i] == zmax) {
            ok = p[0] == 0 && p[1] == 0 && p[2] == 0 && p[3] == 0;
          } else {
            for (int ch = 0; ch < 3; ++ch) {
              const int lo = static_cast<int>(r.lo[ch] * 255.0f) - 1, hi = static_cast<int>(r.hi[ch] * 255.0f) + 1;
              ok = ok && p[ch] >= lo && p[ch] <= hi;
            }
            ok = ok && p[3] == 255;
          }
          wrong += !ok;
        }
        EXPECT_EQ(wrong, 0u) << "pixels not repainted by the EQUAL pass";
      }
    }
  }
}

// =====================================================================================
// 4. Golden hash (g++ and clang++ must agree).
// =====================================================================================

// A fixed command stream whose colour and depth bytes hash to a fixed value. The same value
// must come out of a g++ build and a clang++ build (CXX=clang++): DESIGN.md rule 4. The
// stream uses only +, -, *, / (no tan, sin, cos: a glm::frustum projection, exact random
// floats), so that the value does not depend on the C library's transcendental functions.
// If a deliberate change of the raster rules changes the picture, recompute the value.
TEST(Invariance, GoldenHash) {
  constexpr int GW = 96, GH = 64;
  Context ctx(stream_hw(GW, GH, 8, 32, 2));
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_matrix(glm::frustum(-0.75f, 0.75f, -0.5f, 0.5f, 1.0f, 32.0f));
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
  ctx.translate(vec3(0.25f, -0.5f, -1.0f));
  ctx.clip_plane(0, vec4(0.125f, 1.0f, 0.0f, 6.0f));
  ctx.clip_plane_enable(0, true);
  ctx.clear_color(vec4(0.25f, 0.5f, 0.75f, 1.0f));
  ctx.clear(kClearColor | kClearDepth | kClearStencil);

  std::mt19937 g(31337);
  auto tris = [&](int n, float alpha) {
    std::vector<vec3> pos;
    std::vector<vec4> col;
    for (int i = 0; i < n; ++i) {
      // Braced initializers: their elements are evaluated in order (function arguments are
      // not), so the random numbers land in the same places with any compiler.
      const vec3 c{uni(g, -8.0f, 8.0f), uni(g, -6.0f, 6.0f), uni(g, -24.0f, -1.5f)};
      const float spread = i % 10 == 0 ? 16.0f : 3.0f;
      for (int k = 0; k < 3; ++k) {
        pos.push_back(c + spread * vec3{uni(g, -1, 1), uni(g, -1, 1), uni(g, -1, 1)});
        col.push_back(vec4{unit(g), unit(g), unit(g), alpha});
      }
    }
    VertexInput in;
    in.positions = pos;
    in.colors = col;
    ctx.draw_triangles(in);
  };
  ctx.stencil_enable(true);
  ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Incr);
  tris(150, 1.0f);
  ctx.depth_function(0, CompareFunc::LEqual);
  ctx.depth_function(1, CompareFunc::Less);
  ctx.depth_write(1);
  ctx.blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
  tris(60, 0.5f);
  ctx.depth_write(0);
  ctx.blend_function(BlendFactor::One, BlendFactor::One);
  {
    std::vector<vec3> pos;
    for (int i = 0; i < 40; ++i) pos.push_back(vec3{uni(g, -8, 8), uni(g, -6, 6), uni(g, -20, -2)});
    const std::vector<vec4> col(pos.size(), vec4(0.125f, 0.0625f, 0.25f, 1.0f));
    VertexInput in;
    in.positions = pos;
    in.colors = col;
    ctx.draw_lines(in);
  }

  std::vector<uint8_t> bytes = ctx.read_color(0).rgba8;
  for (int b = 0; b < 2; ++b) {
    const std::vector<uint32_t> z = ctx.read_depth(b).values;
    const size_t at = bytes.size();
    bytes.resize(at + z.size() * sizeof(uint32_t));
    std::memcpy(bytes.data() + at, z.data(), z.size() * sizeof(uint32_t));
  }
  EXPECT_EQ(hex64(fnv1a64(bytes.data(), bytes.size())), "8a859e047507e86e");
}

}  // namespace
}  // namespace onyx
