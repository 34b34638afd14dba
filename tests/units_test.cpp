// Truth tables for the framebuffer units: compare functions (depth and stencil), stencil
// operations, blend factors and equations (colour and alpha apart), the accumulation unit and the
// colour write mask. Every expected value comes from a hand-computed constant or from a small
// independent model written here (exact integer / long double arithmetic), never from the unit
// under test. Each unit is checked both through its reference function (framebuffer/units.hpp)
// and end to end through the Context.
//
// Conventions used by the Context-level tests: an 8x8 framebuffer in one 8x8 tile, one thread;
// the projection is ortho(-1, 1, -1, 1, -1, 1), so NDC x, y are eye x, y and the window depth of
// eye z is (1 - z) / 2 (checked in DepthUnit.OrthoMapsEyeZToWindowDepth). Pixel (x, y) covers
// NDC [x/4 - 1, (x+1)/4 - 1] x [y/4 - 1, (y+1)/4 - 1].
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "framebuffer/enums.hpp"
#include "framebuffer/state.hpp"
#include "framebuffer/units.hpp"
#include "pipeline/context.hpp"

namespace {

using namespace onyx;

// ---------------------------------------------------------------------------------------------
// Enumerations, listed by hand (so a new enumerator shows up as a missing row).

constexpr std::array<CompareFunc, 9> kCompareFuncs = {CompareFunc::Never,    CompareFunc::Less,    CompareFunc::LEqual,
                                                      CompareFunc::Equal,    CompareFunc::Greater, CompareFunc::GEqual,
                                                      CompareFunc::NotEqual, CompareFunc::Always,  CompareFunc::None};

// Hand-written truth table, rows in kCompareFuncs order, columns: a < b, a == b, a > b.
constexpr bool kCompareTable[9][3] = {
    {false, false, false},  // NEVER
    {true, false, false},   // LESS
    {true, true, false},    // LEQUAL
    {false, true, false},   // EQUAL
    {false, false, true},   // GREATER
    {false, true, true},    // GEQUAL
    {true, false, true},    // NOTEQUAL
    {true, true, true},     // ALWAYS
    {true, true, true},     // NONE (the buffer / test is not applied: passes)
};

constexpr std::array<StencilOp, 8> kStencilOps = {StencilOp::Keep,     StencilOp::Zero,  StencilOp::Replace,
                                                  StencilOp::Incr,     StencilOp::Decr,  StencilOp::IncrWrap,
                                                  StencilOp::DecrWrap, StencilOp::Invert};

constexpr std::array<BlendFactor, 17> kBlendFactors = {BlendFactor::Zero,
                                                       BlendFactor::One,
                                                       BlendFactor::SrcColor,
                                                       BlendFactor::OneMinusSrcColor,
                                                       BlendFactor::DstColor,
                                                       BlendFactor::OneMinusDstColor,
                                                       BlendFactor::SrcAlpha,
                                                       BlendFactor::OneMinusSrcAlpha,
                                                       BlendFactor::DstAlpha,
                                                       BlendFactor::OneMinusDstAlpha,
                                                       BlendFactor::DstAlphaTimesOneMinusSrcAlpha,
                                                       BlendFactor::SrcAlphaTimesOneMinusDstAlpha,
                                                       BlendFactor::ConstantColor,
                                                       BlendFactor::OneMinusConstantColor,
                                                       BlendFactor::ConstantAlpha,
                                                       BlendFactor::OneMinusConstantAlpha,
                                                       BlendFactor::SrcAlphaSaturate};

constexpr std::array<BlendEquation, 5> kBlendEquations = {BlendEquation::Add, BlendEquation::Subtract,
                                                          BlendEquation::ReverseSubtract, BlendEquation::Min,
                                                          BlendEquation::Max};

// ---------------------------------------------------------------------------------------------
// Independent models.

int compare_row(CompareFunc f) {
  for (size_t i = 0; i < kCompareFuncs.size(); ++i)
    if (kCompareFuncs[i] == f) return static_cast<int>(i);
  ADD_FAILURE() << "compare function missing from the table";
  return 0;
}

// "a F b" from the hand table.
bool model_compare(CompareFunc f, uint64_t a, uint64_t b) {
  const int col = a < b ? 0 : (a == b ? 1 : 2);
  return kCompareTable[compare_row(f)][col];
}

uint32_t model_stencil_max(int bits) {
  uint32_t m = 0;
  for (int i = 0; i < bits; ++i) m = m * 2u + 1u;
  return m;
}

// The GL stencil operations on a value s of a `bits`-bit stencil buffer, written from the spec.
uint32_t model_stencil_op(StencilOp op, uint32_t s, uint32_t ref, int bits) {
  const uint32_t maxv = model_stencil_max(bits);
  switch (op) {
    case StencilOp::Keep: return s;
    case StencilOp::Zero: return 0;
    case StencilOp::Replace: return ref % (maxv + 1u);
    case StencilOp::Incr: return s == maxv ? maxv : s + 1;
    case StencilOp::Decr: return s == 0 ? 0 : s - 1;
    case StencilOp::IncrWrap: return s == maxv ? 0 : s + 1;
    case StencilOp::DecrWrap: return s == 0 ? maxv : s - 1;
    case StencilOp::Invert: return maxv - s;
  }
  ADD_FAILURE() << "unknown stencil op";
  return s;
}

// Bit by bit: bit i of the result is the new value's where the write mask has a 1 (and the
// buffer has bit i), the old value's elsewhere.
uint32_t model_masked_write(uint32_t old_value, uint32_t new_value, uint32_t write_mask, int bits) {
  uint32_t out = 0;
  for (int i = 0; i < bits; ++i) {
    const uint32_t bit = 1u << i;
    out |= ((write_mask & bit) ? new_value : old_value) & bit;
  }
  return out;
}

// round(x / 255) for an exact integer x, as floor(x / 255 + 1/2) in long double.
long long round_div255(long long x) {
  return static_cast<long long>(std::floor(static_cast<long double>(x) / 255.0L + 0.5L));
}

using Px = std::array<long long, 4>;  // RGBA, 0..255

long long model_factor(BlendFactor f, int ch, const Px& s, const Px& d, const Px& k) {
  switch (f) {
    case BlendFactor::Zero: return 0;
    case BlendFactor::One: return 255;
    case BlendFactor::SrcColor: return s[ch];
    case BlendFactor::OneMinusSrcColor: return 255 - s[ch];
    case BlendFactor::DstColor: return d[ch];
    case BlendFactor::OneMinusDstColor: return 255 - d[ch];
    case BlendFactor::SrcAlpha: return s[3];
    case BlendFactor::OneMinusSrcAlpha: return 255 - s[3];
    case BlendFactor::DstAlpha: return d[3];
    case BlendFactor::OneMinusDstAlpha: return 255 - d[3];
    case BlendFactor::DstAlphaTimesOneMinusSrcAlpha: return round_div255(d[3] * (255 - s[3]));
    case BlendFactor::SrcAlphaTimesOneMinusDstAlpha: return round_div255(s[3] * (255 - d[3]));
    case BlendFactor::ConstantColor: return k[ch];
    case BlendFactor::OneMinusConstantColor: return 255 - k[ch];
    case BlendFactor::ConstantAlpha: return k[3];
    case BlendFactor::OneMinusConstantAlpha: return 255 - k[3];
    case BlendFactor::SrcAlphaSaturate: return ch == 3 ? 255 : std::min(s[3], 255 - d[3]);
  }
  ADD_FAILURE() << "unknown blend factor";
  return 0;
}

long long model_blend_channel(BlendFactor fs, BlendFactor fd, BlendEquation e, int ch, const Px& s, const Px& d,
                              const Px& k) {
  if (e == BlendEquation::Min) return std::min(s[ch], d[ch]);
  if (e == BlendEquation::Max) return std::max(s[ch], d[ch]);
  const long long ps = s[ch] * model_factor(fs, ch, s, d, k);
  const long long pd = d[ch] * model_factor(fd, ch, s, d, k);
  long long x = 0;
  switch (e) {
    case BlendEquation::Add: x = ps + pd; break;
    case BlendEquation::Subtract: x = ps - pd; break;
    case BlendEquation::ReverseSubtract: x = pd - ps; break;
    default: break;
  }
  return std::clamp(round_div255(x), 0LL, 255LL);  // one rounding, then saturation
}

struct BlendSetup {
  BlendFactor cs = BlendFactor::One, cd = BlendFactor::Zero;
  BlendFactor as = BlendFactor::One, ad = BlendFactor::Zero;
  BlendEquation ce = BlendEquation::Add, ae = BlendEquation::Add;
};

// The factor pair (i, j) of the blend sweeps: colour factors i and j of kBlendFactors, alpha
// factors 5 and 11 places further on (so alpha is not always blended like colour).
BlendSetup factor_pair(size_t i, size_t j) {
  BlendSetup m;
  m.cs = kBlendFactors[i];
  m.cd = kBlendFactors[j];
  m.as = kBlendFactors[(i + 5) % kBlendFactors.size()];
  m.ad = kBlendFactors[(j + 11) % kBlendFactors.size()];
  return m;
}

Px model_blend(const BlendSetup& b, const Px& s, const Px& d, const Px& k) {
  Px out{};
  for (int ch = 0; ch < 3; ++ch) out[ch] = model_blend_channel(b.cs, b.cd, b.ce, ch, s, d, k);
  out[3] = model_blend_channel(b.as, b.ad, b.ae, 3, s, d, k);
  return out;
}

uint32_t model_pack(const Px& c) {
  return static_cast<uint32_t>(c[0]) + static_cast<uint32_t>(c[1]) * 256u + static_cast<uint32_t>(c[2]) * 65536u +
         static_cast<uint32_t>(c[3]) * 16777216u;
}

// llround: half away from zero, in long double.
long long model_llround(long double x) {
  return x >= 0 ? static_cast<long long>(std::floor(x + 0.5L)) : -static_cast<long long>(std::floor(-x + 0.5L));
}
long long model_sat16(long long v) { return std::clamp(v, -32768LL, 32767LL); }

// ACCUMULATE / LOAD increment of an RGBA8 channel c with value v: llround(c/255 * v * 32767).
// The product c * v * 32767 is exact in long double; one division follows.
long long model_accum_increment(long long c, float v) {
  return model_llround(static_cast<long double>(c) * static_cast<long double>(v) * 32767.0L / 255.0L);
}

// RETURN of an int16 accumulator value acc with value v into RGBA8:
// unorm8(clamp(acc / 32767 * v, 0, 1)), unorm8(x) = floor(x * 255 + 1/2).
long long model_return8(long long acc, float v) {
  const long double num = static_cast<long double>(acc) * static_cast<long double>(v);  // exact
  if (num <= 0.0L) return 0;
  if (num >= 32767.0L) return 255;
  return static_cast<long long>(std::floor(num * 255.0L / 32767.0L + 0.5L));
}

// ---------------------------------------------------------------------------------------------
// Context helpers.

HardwareConfig small_hw(int size = 8) {
  HardwareConfig hw;
  hw.width = size;
  hw.height = size;
  hw.tile_size = size;
  hw.threads = 1;
  hw.color_buffers = 1;
  hw.depth_buffers = 1;
  hw.stencil_bits = 8;
  hw.accum_format = AccumFormat::Int16;
  return hw;
}

void use_ortho(Context& ctx) {
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.ortho(-1, 1, -1, 1, -1, 1);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
}

// An axis-aligned quad in NDC at eye depth z, two triangles, counter-clockwise (front-facing)
// or clockwise (back-facing).
void draw_quad(Context& ctx, float x0, float y0, float x1, float y1, float z, bool ccw = true) {
  std::array<glm::vec3, 6> p;
  if (ccw) {
    p = {glm::vec3(x0, y0, z), glm::vec3(x1, y0, z), glm::vec3(x1, y1, z),
         glm::vec3(x0, y0, z), glm::vec3(x1, y1, z), glm::vec3(x0, y1, z)};
  } else {
    p = {glm::vec3(x0, y0, z), glm::vec3(x1, y1, z), glm::vec3(x1, y0, z),
         glm::vec3(x0, y0, z), glm::vec3(x0, y1, z), glm::vec3(x1, y1, z)};
  }
  VertexInput v;
  v.positions = p;
  ctx.draw_triangles(v);
}

void draw_full(Context& ctx, float z, bool ccw = true) { draw_quad(ctx, -1, -1, 1, 1, z, ccw); }

glm::vec4 rgba(long long r, long long g, long long b, long long a) {
  return glm::vec4(static_cast<float>(r) / 255.0f, static_cast<float>(g) / 255.0f, static_cast<float>(b) / 255.0f,
                   static_cast<float>(a) / 255.0f);
}
glm::vec4 rgba(const Px& c) { return rgba(c[0], c[1], c[2], c[3]); }

Px pixel8(const ColorImage& im, int x, int y) {
  const size_t i = (static_cast<size_t>(y) * static_cast<size_t>(im.width) + static_cast<size_t>(x)) * 4;
  return {im.rgba8[i], im.rgba8[i + 1], im.rgba8[i + 2], im.rgba8[i + 3]};
}

uint16_t stencil_at(const StencilImage& im, int x, int y) {
  return im.values[static_cast<size_t>(y) * static_cast<size_t>(im.width) + static_cast<size_t>(x)];
}
uint32_t depth_at(const DepthImage& im, int x, int y) {
  return im.values[static_cast<size_t>(y) * static_cast<size_t>(im.width) + static_cast<size_t>(x)];
}

// Runs f() with the scissor set to rectangle r (for clears of part of the screen).
template <typename F>
void in_scissor(Context& ctx, int x, int y, int w, int h, F&& f) {
  ctx.scissor(x, y, w, h);
  ctx.scissor_enable(true);
  f();
  ctx.scissor_enable(false);
}

// Runs clear(x, y) with the scissor set to pixel (x, y), for every pixel.
template <typename F>
void clear_each_pixel(Context& ctx, F&& clear) {
  const int w = ctx.config().width, h = ctx.config().height;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) in_scissor(ctx, x, y, 1, 1, [&] { clear(x, y); });
}

// Per-pixel colour fill through scissored clears (full write mask).
template <typename F>
void fill_color(Context& ctx, F&& color_of) {
  ctx.color_write_mask(0xFFFFFFFFu);
  clear_each_pixel(ctx, [&](int x, int y) {
    ctx.clear_color(rgba(color_of(x, y)));
    ctx.clear(kClearColor);
  });
}

// Per-pixel stencil fill through scissored clears (full stencil write mask).
template <typename F>
void fill_stencil(Context& ctx, F&& value_of) {
  ctx.stencil_write_mask(0xFFFFFFFFu);
  clear_each_pixel(ctx, [&](int x, int y) {
    ctx.clear_stencil(value_of(x, y));
    ctx.clear(kClearStencil);
  });
}

void clear_color_to(Context& ctx, const Px& c) {
  ctx.color_write_mask(0xFFFFFFFFu);
  ctx.clear_color(rgba(c));
  ctx.clear(kClearColor);
}

// Fixed24 quantization of a few depths, by hand: floor(z * (2^24 - 1) + 1/2).
constexpr uint32_t kQ24_0125 = 2097152u;  // 0.125 * 16777215 = 2097151.875
constexpr uint32_t kQ24_025 = 4194304u;   // 0.25  * 16777215 = 4194303.75
constexpr uint32_t kQ24_05 = 8388608u;    // 0.5   * 16777215 = 8388607.5
constexpr uint32_t kQ24_075 = 12582911u;  // 0.75  * 16777215 = 12582911.25
constexpr uint32_t kQ24_1 = 16777215u;

const Px kRed{255, 0, 0, 255};
const Px kBlack{0, 0, 0, 0};

// =============================================================================================
// 1. Compare functions.

// A rectangle's far edges and intersections are computed without signed overflow: an origin near
// INT_MAX (a scissor from a careless caller) is a rectangle that meets no pixel.
TEST(Rect, FarEdgesSaturateInsteadOfOverflowing) {
  constexpr int kMax = std::numeric_limits<int>::max(), kMin = std::numeric_limits<int>::min();
  const Rect far{kMax - 5, kMax - 5, 100, 100};
  EXPECT_EQ(far.x1(), kMax);
  EXPECT_EQ(far.y1(), kMax);
  const Rect screen{0, 0, 64, 48};
  EXPECT_TRUE(intersect(far, screen).empty());
  EXPECT_TRUE(intersect(screen, far).empty());
  // Everything: from INT_MIN, INT_MAX wide.
  const Rect all{kMin, kMin, kMax, kMax};
  EXPECT_EQ(all.x1(), -1);
  const Rect huge{-100, -100, kMax, kMax};
  EXPECT_EQ(intersect(huge, screen), screen);
  const Rect wide = intersect(Rect{kMin, 0, kMax, 1}, Rect{-1, 0, kMax, 1});
  EXPECT_EQ(wide, (Rect{-1, 0, 0, 1}));
  EXPECT_EQ(intersect(Rect{kMin + 1, 0, kMax, 1}, Rect{kMin, 0, kMax, 1}), (Rect{kMin + 1, 0, kMax - 1, 1}));
  EXPECT_TRUE(contains(screen, Rect{10, 10, 5, 5}));
  EXPECT_FALSE(contains(screen, far));
}

TEST(CompareUnit, TruthTableOnTriples) {
  struct Triple {
    uint32_t a, b;
    int col;  // 0: a < b, 1: a == b, 2: a > b
  };
  const Triple triples[] = {{3, 7, 0},           {5, 5, 1},
                            {9, 2, 2},           {0, 0xFFFFFFFFu, 0},
                            {0, 0, 1},           {0xFFFFFFFFu, 0xFFFFFFFFu, 1},
                            {0xFFFFFFFFu, 0, 2}, {0x7FFFFFFFu, 0x80000000u, 0}};
  for (size_t i = 0; i < kCompareFuncs.size(); ++i)
    for (const Triple& t : triples)
      EXPECT_EQ(compare(kCompareFuncs[i], t.a, t.b), kCompareTable[i][t.col])
          << to_string(kCompareFuncs[i]) << "(" << t.a << ", " << t.b << ")";
}

TEST(DepthUnit, OrthoMapsEyeZToWindowDepth) {
  Context ctx(small_hw());
  use_ortho(ctx);
  ctx.depth_function(0, CompareFunc::Always);
  ctx.depth_write(0);
  struct Case {
    float z_eye;
    uint32_t q;  // Fixed24 of (1 - z) / 2
    double unit;
  };
  const Case cases[] = {
      {0.5f, kQ24_025, 0.25}, {0.0f, kQ24_05, 0.5}, {-0.5f, kQ24_075, 0.75}, {0.75f, kQ24_0125, 0.125}};
  for (const Case& c : cases) {
    draw_full(ctx, c.z_eye);
    const DepthImage d = ctx.read_depth(0);
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        ASSERT_EQ(depth_at(d, x, y), c.q) << "z_eye=" << c.z_eye << " at " << x << "," << y;
        ASSERT_NEAR(d.unit(static_cast<size_t>(y * 8 + x)), c.unit, 1e-7);
      }
  }
  // depth_clear quantizes the same way.
  ctx.depth_clear(0, 0.75);
  EXPECT_EQ(depth_at(ctx.read_depth(0), 3, 3), kQ24_075);
}

TEST(DepthUnit, EveryCompareFuncThroughContext) {
  Context ctx(small_hw());
  use_ortho(ctx);
  ctx.depth_write(0);
  // The fragment is at window depth 0.5 (eye z = 0). Stored: 0.75 (frag < stored), 0.5, 0.25.
  const double stored[3] = {0.75, 0.5, 0.25};
  const uint32_t stored_q[3] = {kQ24_075, kQ24_05, kQ24_025};
  for (size_t i = 0; i < kCompareFuncs.size(); ++i) {
    for (int col = 0; col < 3; ++col) {
      clear_color_to(ctx, kBlack);
      ctx.depth_clear(0, stored[col]);
      ctx.depth_function(0, kCompareFuncs[i]);
      ctx.color(rgba(kRed));
      draw_full(ctx, 0.0f);
      const bool pass = kCompareTable[i][col];
      const ColorImage im = ctx.read_color(0);
      const DepthImage d = ctx.read_depth(0);
      for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
          ASSERT_EQ(pixel8(im, x, y), pass ? kRed : kBlack) << to_string(kCompareFuncs[i]) << " stored=" << stored[col];
          ASSERT_EQ(depth_at(d, x, y), pass ? kQ24_05 : stored_q[col])
              << to_string(kCompareFuncs[i]) << " stored=" << stored[col];
        }
    }
  }
}

// Shared body of the multi-buffer tests: every combination of per-buffer (function, stored
// depth) from the lists, and every zwrite designation (including none).
void check_multi_buffer_rule(int nbuf, const std::vector<CompareFunc>& funcs, const std::vector<double>& depths,
                             const std::vector<uint32_t>& depths_q) {
  HardwareConfig hw = small_hw();
  hw.depth_buffers = nbuf;
  Context ctx(hw);
  use_ortho(ctx);
  const size_t nf = funcs.size(), nd = depths.size();
  size_t combos = 1;
  for (int b = 0; b < nbuf; ++b) combos *= nf * nd;
  std::vector<int> writes;
  for (int b = 0; b < nbuf; ++b) writes.push_back(b);
  writes.push_back(Context::kNoBuffer);
  for (size_t combo = 0; combo < combos; ++combo) {
    size_t rest = combo;
    std::vector<size_t> fi(static_cast<size_t>(nbuf)), di(static_cast<size_t>(nbuf));
    for (int b = 0; b < nbuf; ++b) {
      fi[static_cast<size_t>(b)] = rest % nf;
      rest /= nf;
      di[static_cast<size_t>(b)] = rest % nd;
      rest /= nd;
    }
    // Model: pass iff every buffer whose function is not NONE passes (fragment depth 0.5).
    bool pass = true;
    for (int b = 0; b < nbuf; ++b) {
      const CompareFunc f = funcs[fi[static_cast<size_t>(b)]];
      if (f == CompareFunc::None) continue;
      pass = pass && model_compare(f, kQ24_05, depths_q[di[static_cast<size_t>(b)]]);
    }
    for (int wbuf : writes) {
      clear_color_to(ctx, kBlack);
      for (int b = 0; b < nbuf; ++b) {
        ctx.depth_clear(b, depths[di[static_cast<size_t>(b)]]);
        ctx.depth_function(b, funcs[fi[static_cast<size_t>(b)]]);
      }
      ctx.depth_write(wbuf);
      ctx.color(rgba(kRed));
      draw_full(ctx, 0.0f);
      std::string label = "write=" + std::to_string(wbuf);
      for (int b = 0; b < nbuf; ++b)
        label += std::string(" buf") + std::to_string(b) + "=" +
                 std::string(to_string(funcs[fi[static_cast<size_t>(b)]])) + "@" +
                 std::to_string(depths[di[static_cast<size_t>(b)]]);
      EXPECT_EQ(pixel8(ctx.read_color(0), 5, 2), pass ? kRed : kBlack) << label;
      for (int b = 0; b < nbuf; ++b) {
        const uint32_t expect = (pass && b == wbuf) ? kQ24_05 : depths_q[di[static_cast<size_t>(b)]];
        const DepthImage d = ctx.read_depth(b);
        EXPECT_EQ(depth_at(d, 0, 0), expect) << label << " reading buffer " << b;
        EXPECT_EQ(depth_at(d, 7, 7), expect) << label << " reading buffer " << b;
      }
    }
  }
}

TEST(DepthUnit, MultiBufferRuleTwoBuffersEveryFunc) {
  check_multi_buffer_rule(2, std::vector<CompareFunc>(kCompareFuncs.begin(), kCompareFuncs.end()), {0.75, 0.5, 0.25},
                          {kQ24_075, kQ24_05, kQ24_025});
}

TEST(DepthUnit, MultiBufferRuleThreeBuffers) {
  check_multi_buffer_rule(3, {CompareFunc::None, CompareFunc::Less, CompareFunc::GEqual, CompareFunc::Equal},
                          {0.75, 0.25}, {kQ24_075, kQ24_025});
}

TEST(DepthUnit, NoWriteBufferLeavesEveryBufferButColourIsWritten) {
  HardwareConfig hw = small_hw();
  hw.depth_buffers = 3;
  Context ctx(hw);
  use_ortho(ctx);
  for (int b = 0; b < 3; ++b) {
    ctx.depth_clear(b, 0.75);
    ctx.depth_function(b, CompareFunc::Less);
  }
  ctx.depth_write(Context::kNoBuffer);
  EXPECT_EQ(ctx.depth_write_buffer(), Context::kNoBuffer);
  ctx.color(rgba(kRed));
  draw_full(ctx, 0.0f);
  EXPECT_EQ(pixel8(ctx.read_color(0), 4, 4), kRed);
  for (int b = 0; b < 3; ++b) EXPECT_EQ(depth_at(ctx.read_depth(b), 4, 4), kQ24_075) << "buffer " << b;
  // A second draw nearer than the first still passes: nothing was written.
  clear_color_to(ctx, kBlack);
  draw_full(ctx, 0.0f);
  EXPECT_EQ(pixel8(ctx.read_color(0), 4, 4), kRed);
}

// =============================================================================================
// 2. Stencil unit.

TEST(StencilUnit, OpsHandTable) {
  struct Row {
    int bits;
    uint32_t ref, s;
    uint32_t expect[8];  // kStencilOps order: KEEP ZERO REPLACE INCR DECR INCR_WRAP DECR_WRAP INVERT
  };
  const Row rows[] = {
      {1, 1, 0, {0, 0, 1, 1, 0, 1, 1, 1}},
      {1, 1, 1, {1, 0, 1, 1, 0, 0, 0, 0}},
      {1, 0, 1, {1, 0, 0, 1, 0, 0, 0, 0}},
      {8, 0xA5, 0, {0, 0, 0xA5, 1, 0, 1, 255, 255}},
      {8, 0xA5, 255, {255, 0, 0xA5, 255, 254, 0, 254, 0}},
      {8, 0xA5, 0x5A, {0x5A, 0, 0xA5, 0x5B, 0x59, 0x5B, 0x59, 0xA5}},
      {16, 0xBEEF, 0, {0, 0, 0xBEEF, 1, 0, 1, 0xFFFF, 0xFFFF}},
      {16, 0xBEEF, 0xFFFF, {0xFFFF, 0, 0xBEEF, 0xFFFF, 0xFFFE, 0, 0xFFFE, 0}},
      {16, 0xBEEF, 0x1234, {0x1234, 0, 0xBEEF, 0x1235, 0x1233, 0x1235, 0x1233, 0xEDCB}},
  };
  for (const Row& r : rows) {
    EXPECT_EQ(stencil_max(r.bits), model_stencil_max(r.bits));
    for (size_t i = 0; i < kStencilOps.size(); ++i)
      EXPECT_EQ(apply_stencil_op(kStencilOps[i], r.s, r.ref, stencil_max(r.bits)), r.expect[i])
          << to_string(kStencilOps[i]) << " bits=" << r.bits << " s=" << r.s;
  }
  EXPECT_EQ(stencil_max(1), 1u);
  EXPECT_EQ(stencil_max(8), 255u);
  EXPECT_EQ(stencil_max(16), 65535u);
}

TEST(StencilUnit, OpsAndWriteMaskExhaustiveAgainstModel) {
  for (int bits : {1, 8, 16}) {
    const uint32_t maxv = model_stencil_max(bits);
    const uint32_t ref = bits == 1 ? 1u : (bits == 8 ? 0xA5u : 0xBEEFu);
    std::vector<uint32_t> masks = {0xFFFFFFFFu, 0u, maxv};
    if (bits == 1) masks.push_back(0xFFFFFFFEu);  // no bit of the buffer
    if (bits == 8) masks.insert(masks.end(), {0x0Fu, 0xF0u, 0x81u, 0xFFFFFF00u});
    if (bits == 16) masks.insert(masks.end(), {0x00FFu, 0xF0F0u, 0x8001u});
    for (StencilOp op : kStencilOps) {
      for (uint32_t s = 0; s <= maxv; ++s) {
        const uint32_t v = model_stencil_op(op, s, ref, bits);
        ASSERT_EQ(apply_stencil_op(op, s, ref, stencil_max(bits)), v)
            << to_string(op) << " bits=" << bits << " s=" << s;
        // Write masks: only a subsample of s at 16 bits, to keep the run short.
        if (bits == 16 && (s % 97) != 0 && s > 3 && s < maxv - 3) continue;
        for (uint32_t wm : masks) {
          StencilFaceState f;
          f.replace_value = ref;
          f.write_mask = wm;
          ASSERT_EQ(stencil_update(f, op, s, stencil_max(bits)), model_masked_write(s, v, wm, bits))
              << to_string(op) << " bits=" << bits << " s=" << s << " mask=" << wm;
        }
      }
    }
  }
  // Hand examples of the write mask (8 bits).
  StencilFaceState f;
  f.write_mask = 0x0F;
  EXPECT_EQ(stencil_update(f, StencilOp::Invert, 0x05, 255), 0x0Au);  // 0x05 -> 0xFA, low nibble
  EXPECT_EQ(stencil_update(f, StencilOp::Zero, 0xFF, 255), 0xF0u);
  f.write_mask = 0xF0;
  EXPECT_EQ(stencil_update(f, StencilOp::IncrWrap, 0xFF, 255), 0x0Fu);  // 0xFF -> 0x00, high nibble
}

TEST(StencilUnit, TestWithValueMaskAgainstModel) {
  for (CompareFunc f : kCompareFuncs)
    for (uint32_t ref : {0u, 0x0Cu, 0x13u, 0xFFu})
      for (uint32_t mask : {0xFFFFFFFFu, 0xFFu, 0x0Fu, 0xF0u, 0u, 0x100u})
        for (uint32_t stored = 0; stored <= 255; ++stored) {
          StencilFaceState st;
          st.func = f;
          st.ref = ref;
          st.value_mask = mask;
          const uint32_t m = mask & 0xFFu;
          ASSERT_EQ(stencil_test(st, stored, 255), model_compare(f, ref & m, stored & m))
              << to_string(f) << " ref=" << ref << " mask=" << mask << " stored=" << stored;
        }
  // Hand examples: EQUAL 0x0C under mask 0x0F.
  StencilFaceState st;
  st.func = CompareFunc::Equal;
  st.ref = 0x0C;
  st.value_mask = 0x0F;
  EXPECT_TRUE(stencil_test(st, 0x3C, 255));
  EXPECT_TRUE(stencil_test(st, 0xFC, 255));
  EXPECT_FALSE(stencil_test(st, 0x0D, 255));
  st.value_mask = 0xFF;
  EXPECT_FALSE(stencil_test(st, 0x3C, 255));
}

// Initial stencil values of the 64 pixels for the Context tests: the corner cases first, then a
// scrambled pattern.
uint32_t stencil_init(int bits, int x, int y) {
  const uint32_t maxv = model_stencil_max(bits);
  const uint32_t special[] = {0, 1, 2, maxv - 1, maxv, maxv / 2, maxv / 2 + 1, 0x5Au & maxv};
  const int p = y * 8 + x;
  if (p < 8) return special[p] & maxv;
  return (static_cast<uint32_t>(p) * 2654435761u >> 7) & maxv;
}

TEST(StencilUnit, EveryOpThroughApplyStencilAt1And8And16Bits) {
  for (int bits : {1, 8, 16}) {
    HardwareConfig hw = small_hw();
    hw.stencil_bits = bits;
    Context ctx(hw);
    const uint32_t maxv = model_stencil_max(bits);
    const uint32_t ref = bits == 1 ? 1u : (bits == 8 ? 0xA5u : 0xBEEFu);
    std::vector<uint32_t> masks = {0xFFFFFFFFu, 0u};
    if (bits == 8) masks.insert(masks.end(), {0x0Fu, 0xA5u});
    if (bits == 16) masks.insert(masks.end(), {0x00FFu, 0xF00Fu});
    for (StencilOp op : kStencilOps) {
      // The other path gets an op that would show if it were chosen instead.
      const StencilOp other = op == StencilOp::Invert ? StencilOp::Zero : StencilOp::Invert;
      for (uint32_t wm : masks) {
        for (int path = 0; path < 2; ++path) {  // 0: the test passes (zpass), 1: it fails (sfail)
          fill_stencil(ctx, [&](int x, int y) { return stencil_init(bits, x, y); });
          ctx.stencil_write_mask(wm);
          ctx.stencil_func(path == 0 ? CompareFunc::Always : CompareFunc::Never, ref, 0xFFFFFFFFu);
          if (path == 0) ctx.stencil_op(other, other, op);
          else ctx.stencil_op(op, other, other);
          ctx.apply_stencil();
          const StencilImage im = ctx.read_stencil();
          EXPECT_EQ(im.bits, bits);
          for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
              const uint32_t s = stencil_init(bits, x, y);
              const uint32_t expect = model_masked_write(s, model_stencil_op(op, s, ref, bits), wm, bits);
              ASSERT_EQ(stencil_at(im, x, y), expect)
                  << to_string(op) << " bits=" << bits << " mask=" << wm << (path ? " sfail" : " zpass") << " s=" << s;
              ASSERT_LE(stencil_at(im, x, y), maxv);
            }
        }
      }
    }
  }
}

TEST(StencilUnit, SaturationAndWrapHandValuesThroughContext) {
  struct Case {
    int bits;
    uint32_t init;
    StencilOp op;
    uint32_t expect;
  };
  const Case cases[] = {
      {1, 1, StencilOp::Incr, 1},          {1, 0, StencilOp::Decr, 0},
      {1, 1, StencilOp::IncrWrap, 0},      {1, 0, StencilOp::DecrWrap, 1},
      {8, 255, StencilOp::Incr, 255},      {8, 0, StencilOp::Decr, 0},
      {8, 255, StencilOp::IncrWrap, 0},    {8, 0, StencilOp::DecrWrap, 255},
      {8, 0x5A, StencilOp::Invert, 0xA5},  {16, 65535, StencilOp::Incr, 65535},
      {16, 0, StencilOp::Decr, 0},         {16, 65535, StencilOp::IncrWrap, 0},
      {16, 0, StencilOp::DecrWrap, 65535}, {16, 0x1234, StencilOp::Invert, 0xEDCB},
  };
  for (const Case& c : cases) {
    HardwareConfig hw = small_hw();
    hw.stencil_bits = c.bits;
    Context ctx(hw);
    ctx.clear_stencil(c.init);
    ctx.clear(kClearStencil);
    ctx.stencil_func(CompareFunc::Always, 0, 0xFFFFFFFFu);
    ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, c.op);
    ctx.apply_stencil();
    EXPECT_EQ(stencil_at(ctx.read_stencil(), 2, 6), c.expect)
        << to_string(c.op) << " bits=" << c.bits << " init=" << c.init;
    // The same through a draw (stencil and depth pass: zpass).
    use_ortho(ctx);
    ctx.clear_stencil(c.init);
    ctx.clear(kClearStencil | kClearDepth);
    ctx.stencil_enable(true);
    draw_full(ctx, 0.0f);
    EXPECT_EQ(stencil_at(ctx.read_stencil(), 6, 2), c.expect)
        << "draw: " << to_string(c.op) << " bits=" << c.bits << " init=" << c.init;
  }
}

TEST(StencilUnit, ClearThroughStencilWriteMask) {
  Context ctx(small_hw());
  ctx.clear_stencil(0xF0);
  ctx.clear(kClearStencil);
  ctx.stencil_write_mask(0x3C);
  ctx.clear_stencil(0x0F);
  ctx.clear(kClearStencil);
  // (0xF0 & ~0x3C) | (0x0F & 0x3C) = 0xC0 | 0x0C
  EXPECT_EQ(stencil_at(ctx.read_stencil(), 1, 1), 0xCCu);
}

// Left half stencil A, right half B; top half depth 0.25, bottom 1.0. A full-screen draw at
// depth 0.5 with stencil EQUAL A and depth LESS gives: right half sfail, left top zfail, left
// bottom zpass.
TEST(StencilUnit, SfailZfailZpassChosenPerPixelThroughDraw) {
  for (int bits : {1, 8, 16}) {
    HardwareConfig hw = small_hw();
    hw.stencil_bits = bits;
    Context ctx(hw);
    use_ortho(ctx);
    const uint32_t A = bits == 1 ? 1u : (bits == 8 ? 5u : 40000u);
    const uint32_t B = bits == 1 ? 0u : (bits == 8 ? 200u : 65535u);
    for (StencilOp op : kStencilOps) {
      for (int path = 0; path < 3; ++path) {  // which of sfail, zfail, zpass gets op
        ctx.stencil_enable(false);
        ctx.stencil_write_mask(0xFFFFFFFFu);
        in_scissor(ctx, 0, 0, 4, 8, [&] {
          ctx.clear_stencil(A);
          ctx.clear(kClearStencil);
        });
        in_scissor(ctx, 4, 0, 4, 8, [&] {
          ctx.clear_stencil(B);
          ctx.clear(kClearStencil);
        });
        in_scissor(ctx, 0, 4, 8, 4, [&] { ctx.depth_clear(0, 0.25); });
        in_scissor(ctx, 0, 0, 8, 4, [&] { ctx.depth_clear(0, 1.0); });
        clear_color_to(ctx, kBlack);
        ctx.stencil_enable(true);
        ctx.stencil_func(CompareFunc::Equal, A, 0xFFFFFFFFu);
        ctx.stencil_op(path == 0 ? op : StencilOp::Keep, path == 1 ? op : StencilOp::Keep,
                       path == 2 ? op : StencilOp::Keep);
        ctx.depth_function(0, CompareFunc::Less);
        ctx.depth_write(0);
        ctx.color(rgba(kRed));
        draw_full(ctx, 0.0f);
        const StencilImage st = ctx.read_stencil();
        const ColorImage col = ctx.read_color(0);
        const DepthImage dep = ctx.read_depth(0);
        const char* names[3] = {"sfail", "zfail", "zpass"};
        for (int y = 0; y < 8; ++y)
          for (int x = 0; x < 8; ++x) {
            const int which = x >= 4 ? 0 : (y >= 4 ? 1 : 2);
            const uint32_t s = x >= 4 ? B : A;
            const uint32_t expect = which == path ? model_stencil_op(op, s, A, bits) : s;
            ASSERT_EQ(stencil_at(st, x, y), expect)
                << to_string(op) << " on " << names[path] << ", pixel " << x << "," << y << " bits=" << bits;
            ASSERT_EQ(pixel8(col, x, y), which == 2 ? kRed : kBlack) << x << "," << y;
            const uint32_t dexp = which == 2 ? kQ24_05 : (y >= 4 ? kQ24_025 : kQ24_1);
            ASSERT_EQ(depth_at(dep, x, y), dexp) << x << "," << y;
          }
      }
    }
  }
}

TEST(StencilUnit, WriteMaskOnDraw) {
  Context ctx(small_hw());
  use_ortho(ctx);
  ctx.clear_stencil(0x05);
  ctx.clear(kClearStencil | kClearDepth);
  ctx.stencil_enable(true);
  ctx.stencil_func(CompareFunc::Always, 0, 0xFFu);
  ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Invert);
  ctx.stencil_write_mask(0x0F);
  draw_full(ctx, 0.0f);
  EXPECT_EQ(stencil_at(ctx.read_stencil(), 3, 3), 0x0Au);  // 0xFA through 0x0F onto 0x05
}

TEST(StencilUnit, CompareMaskThroughContext) {
  Context ctx(small_hw());
  use_ortho(ctx);
  const uint32_t vals[8] = {0x3C, 0x0C, 0x1D, 0xFC, 0x0D, 0x00, 0x23, 0xF3};
  auto value_of = [&](int x, int y) { return (vals[x] + 0x10u * static_cast<uint32_t>(y)) & 0xFFu; };
  // EQUAL 0x0C under mask 0x0F; pass: INCR, fail: ZERO (applystencil).
  fill_stencil(ctx, value_of);
  ctx.stencil_func(CompareFunc::Equal, 0x0C, 0x0F);
  ctx.stencil_op(StencilOp::Zero, StencilOp::Keep, StencilOp::Incr);
  ctx.apply_stencil();
  StencilImage im = ctx.read_stencil();
  // Hand-checked row 0.
  const uint32_t row0[8] = {0x3D, 0x0D, 0x00, 0xFD, 0x00, 0x00, 0x00, 0x00};
  for (int x = 0; x < 8; ++x) EXPECT_EQ(stencil_at(im, x, 0), row0[x]) << "x=" << x;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const uint32_t s = value_of(x, y);
      const uint32_t expect = model_compare(CompareFunc::Equal, 0x0C & 0x0F, s & 0x0F) ? s + 1 : 0;
      EXPECT_EQ(stencil_at(im, x, y), expect) << x << "," << y;
    }
  // The mask applies to the reference too: EQUAL 0x13 under 0x0F passes where the low nibble is 3.
  // LESS 0x03 under 0x0F passes where 3 < (stored & 0x0F). Through a draw; colour marks passes.
  for (CompareFunc f : {CompareFunc::Equal, CompareFunc::Less}) {
    const uint32_t ref = f == CompareFunc::Equal ? 0x13u : 0x03u;
    fill_stencil(ctx, value_of);
    ctx.clear(kClearDepth);
    clear_color_to(ctx, kBlack);
    ctx.stencil_enable(true);
    ctx.stencil_func(f, ref, 0x0F);
    ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Keep);
    ctx.color(rgba(kRed));
    draw_full(ctx, 0.0f);
    ctx.stencil_enable(false);
    const ColorImage c = ctx.read_color(0);
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        const uint32_t s = value_of(x, y);
        const bool pass = model_compare(f, ref & 0x0F, s & 0x0F);
        EXPECT_EQ(pixel8(c, x, y), pass ? kRed : kBlack) << to_string(f) << " s=" << s;
      }
    if (f == CompareFunc::Equal) {
      EXPECT_EQ(pixel8(c, 6, 0), kRed);    // 0x23 & 0x0F == 3
      EXPECT_EQ(pixel8(c, 7, 0), kRed);    // 0xF3
      EXPECT_EQ(pixel8(c, 0, 0), kBlack);  // 0x3C
    } else {
      EXPECT_EQ(pixel8(c, 0, 0), kRed);    // 3 < 0xC
      EXPECT_EQ(pixel8(c, 6, 0), kBlack);  // 3 < 3 is false
      EXPECT_EQ(pixel8(c, 5, 0), kBlack);  // 3 < 0
    }
  }
}

TEST(StencilUnit, EveryCompareFuncGlFormThroughDraw) {
  // GL form: ref F stored. ref = 5; columns store 6 (ref < stored), 5, 4 (ref > stored).
  Context ctx(small_hw());
  use_ortho(ctx);
  const uint32_t stored[3] = {6, 5, 4};
  for (size_t i = 0; i < kCompareFuncs.size(); ++i) {
    ctx.stencil_enable(false);
    fill_stencil(ctx, [&](int x, int) { return stored[x % 3]; });
    ctx.clear(kClearDepth);
    clear_color_to(ctx, kBlack);
    ctx.stencil_enable(true);
    ctx.stencil_func(kCompareFuncs[i], 5, 0xFFu);
    ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Keep);
    ctx.color(rgba(kRed));
    draw_full(ctx, 0.0f);
    const ColorImage c = ctx.read_color(0);
    for (int x = 0; x < 8; ++x)
      EXPECT_EQ(pixel8(c, x, 3), kCompareTable[i][x % 3] ? kRed : kBlack)
          << to_string(kCompareFuncs[i]) << " stored=" << stored[x % 3];
  }
}

TEST(StencilUnit, TwoSidedStencilBackFacesUseBackState) {
  Context ctx(small_hw());
  use_ortho(ctx);
  struct Case {
    bool two_sided, ccw;
    uint32_t expect;
  };
  // Front: INCR on zpass. Back: DECR on zpass. From 5.
  const Case cases[] = {{true, true, 6}, {true, false, 4}, {false, true, 6}, {false, false, 6}};
  for (const Case& c : cases) {
    ctx.stencil_enable(false);
    ctx.clear_stencil(5);
    ctx.clear(kClearStencil | kClearDepth);
    ctx.stencil_enable(true);
    ctx.two_sided_stencil(c.two_sided);
    ctx.stencil_func(CompareFunc::Always, 0, 0xFFu);
    ctx.stencil_op_face(Face::Front, StencilOp::Keep, StencilOp::Keep, StencilOp::Incr);
    ctx.stencil_op_face(Face::Back, StencilOp::Keep, StencilOp::Keep, StencilOp::Decr);
    draw_full(ctx, 0.0f, c.ccw);
    EXPECT_EQ(stencil_at(ctx.read_stencil(), 4, 4), c.expect)
        << "two_sided=" << c.two_sided << (c.ccw ? " ccw" : " cw");
  }
  // Per-face compare: front NEVER, back ALWAYS with REPLACE of the back reference.
  ctx.stencil_enable(false);
  ctx.clear_stencil(5);
  ctx.clear(kClearStencil | kClearDepth);
  ctx.stencil_enable(true);
  ctx.two_sided_stencil(true);
  ctx.stencil_func_face(Face::Front, CompareFunc::Never, 7, 0xFFu);
  ctx.stencil_func_face(Face::Back, CompareFunc::Always, 9, 0xFFu);
  ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Replace);
  draw_quad(ctx, -1, -1, 0, 1, 0.0f, false);  // left half, clockwise: back face
  draw_quad(ctx, 0, -1, 1, 1, 0.0f, true);    // right half, counter-clockwise: front face
  const StencilImage im = ctx.read_stencil();
  EXPECT_EQ(stencil_at(im, 1, 1), 9u);  // back: ALWAYS, REPLACE with 9
  EXPECT_EQ(stencil_at(im, 6, 1), 5u);  // front: NEVER, sfail KEEP
}

// The dissertation's stencil(COMP, CVAL, PASS, PVAL): "stored COMP CVAL"; PASS with PVAL where
// stencil and depth pass; kept elsewhere.
TEST(StencilUnit, DissertationFormThroughDraw) {
  const ThesisStencilPass passes[5] = {ThesisStencilPass::Replace, ThesisStencilPass::Clear, ThesisStencilPass::Inc,
                                       ThesisStencilPass::Dec, ThesisStencilPass::Keep};
  for (int bits : {8, 16}) {
    HardwareConfig hw = small_hw();
    hw.stencil_bits = bits;
    Context ctx(hw);
    use_ortho(ctx);
    const uint32_t maxv = model_stencil_max(bits);
    const uint32_t cval = bits == 8 ? 5u : 40000u;
    const uint32_t pval = bits == 8 ? 9u : 12345u;
    const uint32_t cols[8] = {0, cval - 1, cval, cval + 1, maxv, cval, 1, maxv - 1};
    for (CompareFunc comp : kCompareFuncs) {
      for (ThesisStencilPass pass : passes) {
        ctx.stencil_enable(false);
        fill_stencil(ctx, [&](int x, int) { return cols[x]; });
        in_scissor(ctx, 0, 4, 8, 4, [&] { ctx.depth_clear(0, 0.25); });  // top rows: depth fails
        in_scissor(ctx, 0, 0, 8, 4, [&] { ctx.depth_clear(0, 1.0); });
        clear_color_to(ctx, kBlack);
        ctx.stencil(comp, cval, pass, pval);
        ctx.depth_function(0, CompareFunc::Less);
        ctx.color(rgba(kRed));
        draw_full(ctx, 0.0f);
        const StencilImage st = ctx.read_stencil();
        const ColorImage col = ctx.read_color(0);
        for (int y = 0; y < 8; ++y)
          for (int x = 0; x < 8; ++x) {
            const uint32_t s = cols[x];
            const bool spass = model_compare(comp, s, cval);  // stored COMP cval
            const bool all = spass && y < 4;
            uint32_t expect = s;
            if (all) {
              switch (pass) {
                case ThesisStencilPass::Replace: expect = pval; break;
                case ThesisStencilPass::Clear: expect = 0; break;
                case ThesisStencilPass::Inc: expect = s == maxv ? maxv : s + 1; break;
                case ThesisStencilPass::Dec: expect = s == 0 ? 0 : s - 1; break;
                case ThesisStencilPass::Keep: expect = s; break;
              }
            }
            ASSERT_EQ(stencil_at(st, x, y), expect)
                << to_string(comp) << " " << to_string(pass) << " stored=" << s << " bits=" << bits << " y=" << y;
            ASSERT_EQ(pixel8(col, x, y), all ? kRed : kBlack)
                << to_string(comp) << " " << to_string(pass) << " stored=" << s;
          }
      }
    }
  }
  // Hand check: stencil(LESS, 5, REPLACE, 9) replaces where stored < 5.
  Context ctx(small_hw());
  use_ortho(ctx);
  const uint32_t cols[8] = {0, 4, 5, 6, 255, 3, 1, 254};
  const uint32_t after[8] = {9, 9, 5, 6, 255, 9, 9, 254};
  fill_stencil(ctx, [&](int x, int) { return cols[x]; });
  ctx.clear(kClearDepth);
  ctx.stencil(CompareFunc::Less, 5, ThesisStencilPass::Replace, 9);
  draw_full(ctx, 0.0f);
  const StencilImage st = ctx.read_stencil();
  for (int x = 0; x < 8; ++x) EXPECT_EQ(stencil_at(st, x, 7), after[x]) << "x=" << x;
  // NONE always passes; INC saturates at 255, DEC at 0 (depth ALWAYS: the first draw wrote 0.5).
  ctx.depth_function(0, CompareFunc::Always);
  ctx.stencil(CompareFunc::None, 0, ThesisStencilPass::Inc, 0);
  draw_full(ctx, 0.0f);
  draw_full(ctx, 0.0f);
  const uint32_t after_inc[8] = {11, 11, 7, 8, 255, 11, 11, 255};
  const StencilImage st2 = ctx.read_stencil();
  for (int x = 0; x < 8; ++x) EXPECT_EQ(stencil_at(st2, x, 0), after_inc[x]) << "x=" << x;
  ctx.clear_stencil(1);
  ctx.clear(kClearStencil);
  ctx.stencil(CompareFunc::None, 0, ThesisStencilPass::Dec, 0);
  draw_full(ctx, 0.0f);
  draw_full(ctx, 0.0f);
  EXPECT_EQ(stencil_at(ctx.read_stencil(), 2, 2), 0u);
  // applystencil with the dissertation form: the depth test counts as passed.
  ctx.clear_stencil(3);
  ctx.clear(kClearStencil);
  ctx.stencil(CompareFunc::Equal, 3, ThesisStencilPass::Clear, 0);
  ctx.apply_stencil();
  EXPECT_EQ(stencil_at(ctx.read_stencil(), 5, 5), 0u);
}

// =============================================================================================
// 3. Blend unit.

// Destination pixels for the blend tests: corner values first, then a scrambled pattern.
Px blend_dst(int p) {
  if (p == 0) return {0, 0, 0, 0};
  if (p == 1) return {255, 255, 255, 255};
  if (p == 2) return {128, 127, 1, 254};
  if (p == 3) return {100, 200, 250, 64};
  Px d{};
  for (int ch = 0; ch < 4; ++ch) d[ch] = (p * (2 * ch + 3) * 29 + ch * 71) % 256;
  return d;
}

const Px kBlendConstant{30, 60, 90, 200};

glm::vec4 constant_vec() { return rgba(kBlendConstant); }

TEST(BlendUnit, ByteFractionsAreExact) {
  for (int k = 0; k < 256; ++k) EXPECT_EQ(unorm8(static_cast<float>(k) / 255.0f), k);
  EXPECT_EQ(div255(0), 0u);
  EXPECT_EQ(div255(127), 0u);  // 127/255 = 0.498
  EXPECT_EQ(div255(128), 1u);  // 0.502
  EXPECT_EQ(div255(255 * 255), 255u);
  EXPECT_EQ(div255(382), 1u);  // 1.498
  EXPECT_EQ(div255(383), 2u);  // 1.502
}

TEST(BlendUnit, HandComputedCases) {
  BlendState b;
  const uint32_t src = 200u | (100u << 8) | (50u << 16) | (128u << 24);
  const uint32_t dst = 100u | (200u << 8) | (250u << 16) | (64u << 24);
  // colour SA, 1-SA: (200*128 + 100*127)/255 = 150.196; (100*128+200*127)/255 = 149.80;
  // (50*128 + 250*127)/255 = 149.61. Alpha DAxMSA, ONE: f = round(64*127/255) = round(31.87) = 32;
  // (128*32 + 64*255)/255 = 80.06.
  b.color = {BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha, BlendEquation::Add};
  b.alpha = {BlendFactor::DstAlphaTimesOneMinusSrcAlpha, BlendFactor::One, BlendEquation::Add};
  EXPECT_EQ(blend8(b, src, dst), 150u | (150u << 8) | (150u << 16) | (80u << 24));
  // colour SAxMDA, ZERO: f = round(128*191/255) = round(95.87) = 96: 200*96/255 = 75.29,
  // 100*96/255 = 37.65, 50*96/255 = 18.82. Alpha SRC_ALPHA_SATURATE, ZERO: alpha factor 1 -> 128.
  b.color = {BlendFactor::SrcAlphaTimesOneMinusDstAlpha, BlendFactor::Zero, BlendEquation::Add};
  b.alpha = {BlendFactor::SrcAlphaSaturate, BlendFactor::Zero, BlendEquation::Add};
  EXPECT_EQ(blend8(b, src, dst), 75u | (38u << 8) | (19u << 16) | (128u << 24));
  // SRC_ALPHA_SATURATE on colour: min(128, 255-64) = 128: 200*128/255 = 100.39, 50.20, 25.10.
  b.color = {BlendFactor::SrcAlphaSaturate, BlendFactor::Zero, BlendEquation::Add};
  EXPECT_EQ(blend8(b, src, dst) & 0xFFFFFFu, 100u | (50u << 8) | (25u << 16));
  // Equations with ONE, ONE: ADD saturates at 255; SUBTRACT and REVERSE_SUBTRACT clamp at 0.
  b.color = {BlendFactor::One, BlendFactor::One, BlendEquation::Add};
  b.alpha = {BlendFactor::One, BlendFactor::One, BlendEquation::Subtract};
  EXPECT_EQ(blend8(b, src, dst), 255u | (255u << 8) | (255u << 16) | (64u << 24));
  b.color.equation = BlendEquation::Subtract;
  b.alpha.equation = BlendEquation::ReverseSubtract;
  EXPECT_EQ(blend8(b, src, dst), 100u | (0u << 8) | (0u << 16) | (0u << 24));
  b.color.equation = BlendEquation::ReverseSubtract;
  b.alpha.equation = BlendEquation::Subtract;
  EXPECT_EQ(blend8(b, src, dst), 0u | (100u << 8) | (200u << 16) | (64u << 24));
  // MIN and MAX ignore the factors.
  b.color = {BlendFactor::Zero, BlendFactor::Zero, BlendEquation::Min};
  b.alpha = {BlendFactor::Zero, BlendFactor::Zero, BlendEquation::Max};
  EXPECT_EQ(blend8(b, src, dst), 100u | (100u << 8) | (50u << 16) | (128u << 24));
  b.color.equation = BlendEquation::Max;
  b.alpha.equation = BlendEquation::Min;
  EXPECT_EQ(blend8(b, src, dst), 200u | (200u << 8) | (250u << 16) | (64u << 24));
  // Constants: k = (30, 60, 90, 200). CONSTANT_COLOR, ONE_MINUS_CONSTANT_ALPHA:
  // (200*30 + 100*55)/255 = 45.10; (100*60 + 200*55)/255 = 66.67; (50*90 + 250*55)/255 = 71.57.
  // Alpha CONSTANT_ALPHA, ONE_MINUS_CONSTANT_COLOR (alpha: 1 - k.a): (128*200 + 64*55)/255 = 114.20.
  b.constant = {30.0f / 255.0f, 60.0f / 255.0f, 90.0f / 255.0f, 200.0f / 255.0f};
  b.color = {BlendFactor::ConstantColor, BlendFactor::OneMinusConstantAlpha, BlendEquation::Add};
  b.alpha = {BlendFactor::ConstantAlpha, BlendFactor::OneMinusConstantColor, BlendEquation::Add};
  EXPECT_EQ(blend8(b, src, dst), 45u | (67u << 8) | (72u << 16) | (114u << 24));
}

// Every (colour src, colour dst) factor pair with a different alpha pair, every equation pair,
// all 256 values of every source channel (and alpha) against a few destinations, and the other
// way round.
TEST(BlendUnit, Blend8AgainstModelExhaustive) {
  const Px k = kBlendConstant;
  BlendState b;
  b.constant = {static_cast<float>(k[0]) / 255.0f, static_cast<float>(k[1]) / 255.0f, static_cast<float>(k[2]) / 255.0f,
                static_cast<float>(k[3]) / 255.0f};
  auto scrambled = [](long long v) -> Px { return {v, 255 - v, (3 * v + 17) & 255, (5 * v + 101) & 255}; };
  int failures = 0;
  for (size_t e = 0; e < kBlendEquations.size(); ++e) {
    for (size_t i = 0; i < kBlendFactors.size(); ++i) {
      for (size_t j = 0; j < kBlendFactors.size(); ++j) {
        BlendSetup m = factor_pair(i, j);
        m.ce = kBlendEquations[e];
        m.ae = kBlendEquations[(e + 2) % kBlendEquations.size()];
        b.color = {m.cs, m.cd, m.ce};
        b.alpha = {m.as, m.ad, m.ae};
        for (long long v = 0; v < 256; ++v) {
          for (int p = 0; p < 6; ++p) {
            const Px fixed = blend_dst(p);
            for (int dir = 0; dir < 2; ++dir) {
              const Px s = dir == 0 ? scrambled(v) : fixed;
              const Px d = dir == 0 ? fixed : scrambled(v);
              const uint32_t got = blend8(b, model_pack(s), model_pack(d));
              const uint32_t want = model_pack(model_blend(m, s, d, k));
              if (got != want && ++failures <= 10)
                ADD_FAILURE() << "colour " << to_string(m.cs) << "," << to_string(m.cd) << " " << to_string(m.ce)
                              << " alpha " << to_string(m.as) << "," << to_string(m.ad) << " " << to_string(m.ae)
                              << " s=" << model_pack(s) << " d=" << model_pack(d) << " got " << std::hex << got
                              << " want " << want << std::dec;
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(failures, 0);
}

// Through the Context: every factor pair for colour, a different pair for alpha (set with
// color_blend_function / alpha_blend_function), 64 destination pixels.
TEST(BlendUnit, EveryFactorThroughContextColourAndAlphaApart) {
  Context ctx(small_hw());
  use_ortho(ctx);
  ctx.depth_function(0, CompareFunc::Always);
  ctx.blend_color(constant_vec());
  const Px sources[3] = {{200, 100, 50, 128}, {17, 240, 255, 3}, {255, 0, 128, 255}};
  int n = 0;
  for (size_t i = 0; i < kBlendFactors.size(); ++i) {
    for (size_t j = 0; j < kBlendFactors.size(); ++j) {
      BlendSetup m = factor_pair(i, j);
      const Px s = sources[(i + j) % 3];
      ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
      fill_color(ctx, [](int x, int y) { return blend_dst(y * 8 + x); });
      // Both call orders, so that neither call may touch the other channel's factors.
      if ((i + j) % 2 == 0) {
        ctx.color_blend_function(m.cs, m.cd);
        ctx.alpha_blend_function(m.as, m.ad);
      } else {
        ctx.alpha_blend_function(m.as, m.ad);
        ctx.color_blend_function(m.cs, m.cd);
      }
      ctx.blend_equation(BlendEquation::Add, BlendEquation::Add);
      ctx.color(rgba(s));
      draw_full(ctx, 0.0f);
      const ColorImage im = ctx.read_color(0);
      for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
          const Px want = model_blend(m, s, blend_dst(y * 8 + x), kBlendConstant);
          ASSERT_EQ(pixel8(im, x, y), want) << "colour " << to_string(m.cs) << "," << to_string(m.cd) << " alpha "
                                            << to_string(m.as) << "," << to_string(m.ad) << " pixel " << x << "," << y;
        }
      ++n;
    }
  }
  EXPECT_EQ(n, 17 * 17);
  // blend_function sets both.
  ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
  fill_color(ctx, [](int x, int y) { return blend_dst(y * 8 + x); });
  ctx.blend_function(BlendFactor::DstAlphaTimesOneMinusSrcAlpha, BlendFactor::One);
  ctx.color(rgba(sources[0]));
  draw_full(ctx, 0.0f);
  BlendSetup both;
  both.cs = both.as = BlendFactor::DstAlphaTimesOneMinusSrcAlpha;
  both.cd = both.ad = BlendFactor::One;
  EXPECT_EQ(pixel8(ctx.read_color(0), 3, 0), model_blend(both, sources[0], blend_dst(3), kBlendConstant));
}

TEST(BlendUnit, EveryEquationThroughContext) {
  Context ctx(small_hw());
  use_ortho(ctx);
  ctx.depth_function(0, CompareFunc::Always);
  ctx.blend_color(constant_vec());
  const std::pair<BlendFactor, BlendFactor> factor_sets[3] = {
      {BlendFactor::One, BlendFactor::One},
      {BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha},
      {BlendFactor::DstColor, BlendFactor::SrcAlphaTimesOneMinusDstAlpha}};
  const Px sources[2] = {{200, 100, 50, 128}, {10, 250, 129, 77}};
  for (BlendEquation ce : kBlendEquations)
    for (BlendEquation ae : kBlendEquations)
      for (const auto& fsets : factor_sets)
        for (const Px& s : sources) {
          BlendSetup m;
          m.cs = fsets.first;
          m.cd = fsets.second;
          m.as = BlendFactor::One;
          m.ad = BlendFactor::One;
          m.ce = ce;
          m.ae = ae;
          ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
          ctx.blend_equation(BlendEquation::Add, BlendEquation::Add);
          fill_color(ctx, [](int x, int y) { return blend_dst(y * 8 + x); });
          ctx.color_blend_function(m.cs, m.cd);
          ctx.alpha_blend_function(m.as, m.ad);
          ctx.blend_equation(ce, ae);
          ctx.color(rgba(s));
          draw_full(ctx, 0.0f);
          const ColorImage im = ctx.read_color(0);
          for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x)
              ASSERT_EQ(pixel8(im, x, y), model_blend(m, s, blend_dst(y * 8 + x), kBlendConstant))
                  << to_string(ce) << "/" << to_string(ae) << " " << to_string(m.cs) << "," << to_string(m.cd)
                  << " pixel " << x << "," << y;
        }
  // Hand values: dst (100, 200, 250, 64), src (200, 100, 50, 128), ONE/ONE.
  auto one_case = [&](BlendEquation ce, BlendEquation ae) {
    ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
    ctx.blend_equation(BlendEquation::Add, BlendEquation::Add);
    clear_color_to(ctx, {100, 200, 250, 64});
    ctx.blend_function(BlendFactor::One, BlendFactor::One);
    ctx.blend_equation(ce, ae);
    ctx.color(rgba(200, 100, 50, 128));
    draw_full(ctx, 0.0f);
    return pixel8(ctx.read_color(0), 1, 1);
  };
  EXPECT_EQ(one_case(BlendEquation::Add, BlendEquation::Add), (Px{255, 255, 255, 192}));
  EXPECT_EQ(one_case(BlendEquation::Subtract, BlendEquation::Subtract), (Px{100, 0, 0, 64}));
  EXPECT_EQ(one_case(BlendEquation::ReverseSubtract, BlendEquation::ReverseSubtract), (Px{0, 100, 200, 0}));
  EXPECT_EQ(one_case(BlendEquation::Min, BlendEquation::Max), (Px{100, 100, 50, 128}));
  EXPECT_EQ(one_case(BlendEquation::Max, BlendEquation::Min), (Px{200, 200, 250, 64}));
}

TEST(BlendUnit, FloatPathHandCases) {
  HardwareConfig hw = small_hw();
  hw.color_format = ColorFormat::RGBA32F;
  Context ctx(hw);
  use_ortho(ctx);
  ctx.depth_function(0, CompareFunc::Always);
  // Dyadic values: every product and sum below is exact in float. Destination alpha is not 1/2
  // where the case uses it, so that DA and 1 - DA differ.
  const glm::vec4 d0(0.25f, 0.5f, 0.5f, 0.5f);
  const glm::vec4 d1(0.25f, 0.5f, 0.5f, 0.75f);
  const glm::vec4 d2(0.25f, 0.5f, 0.5f, 0.875f);
  const glm::vec4 src(0.5f, 0.25f, 0.75f, 0.25f);
  struct Case {
    BlendSetup b;
    glm::vec4 dst;
    std::array<float, 4> expect;
  };
  const Case cases[] = {
      // SA, 1-SA | ONE, ZERO: 0.5*0.25 + 0.25*0.75 = 0.3125, 0.0625 + 0.375, 0.1875 + 0.375.
      {{BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha, BlendFactor::One, BlendFactor::Zero},
       d0,
       {0.3125f, 0.4375f, 0.5625f, 0.25f}},
      // DAx(1-SA) = 0.75*0.75 = 0.5625, ONE | SAx(1-DA) = 0.25*0.25 = 0.0625, ONE.
      // 0.5*0.5625 + 0.25, 0.25*0.5625 + 0.5, 0.75*0.5625 + 0.5 | 0.25*0.0625 + 0.75.
      {{BlendFactor::DstAlphaTimesOneMinusSrcAlpha, BlendFactor::One, BlendFactor::SrcAlphaTimesOneMinusDstAlpha,
        BlendFactor::One},
       d1,
       {0.53125f, 0.640625f, 0.921875f, 0.765625f}},
      // SRC_ALPHA_SATURATE = min(0.25, 1 - 0.875) = 0.125 for colour, 1 for alpha.
      {{BlendFactor::SrcAlphaSaturate, BlendFactor::Zero, BlendFactor::SrcAlphaSaturate, BlendFactor::Zero},
       d2,
       {0.0625f, 0.03125f, 0.09375f, 0.25f}},
      // MIN colour, MAX alpha.
      {{BlendFactor::Zero, BlendFactor::Zero, BlendFactor::Zero, BlendFactor::Zero, BlendEquation::Min,
        BlendEquation::Max},
       d0,
       {0.25f, 0.25f, 0.5f, 0.5f}},
      // SUBTRACT ONE, SA: s - d*0.25 | REVERSE_SUBTRACT ONE, ONE: 0.5 - 0.25.
      {{BlendFactor::One, BlendFactor::SrcAlpha, BlendFactor::One, BlendFactor::One, BlendEquation::Subtract,
        BlendEquation::ReverseSubtract},
       d0,
       {0.4375f, 0.125f, 0.625f, 0.25f}},
      // constant (0.5, 0.25, 0.75, 0.5): CC, 1-CA | CA, 1-CC (alpha: 1 - k.a).
      {{BlendFactor::ConstantColor, BlendFactor::OneMinusConstantAlpha, BlendFactor::ConstantAlpha,
        BlendFactor::OneMinusConstantColor},
       d0,
       {0.375f, 0.3125f, 0.8125f, 0.375f}},
      // DC, MDC | DA, MDA: s*d + d*(1-d); alpha 0.25*0.75 + 0.75*0.25.
      {{BlendFactor::DstColor, BlendFactor::OneMinusDstColor, BlendFactor::DstAlpha, BlendFactor::OneMinusDstAlpha},
       d1,
       {0.3125f, 0.375f, 0.625f, 0.375f}},
      // SC, MSC | MDA, DA: s*s + d*(1-s); alpha 0.25*0.25 + 0.75*0.75.
      {{BlendFactor::SrcColor, BlendFactor::OneMinusSrcColor, BlendFactor::OneMinusDstAlpha, BlendFactor::DstAlpha},
       d1,
       {0.375f, 0.4375f, 0.6875f, 0.625f}},
  };
  ctx.blend_color(glm::vec4(0.5f, 0.25f, 0.75f, 0.5f));
  for (const Case& c : cases) {
    ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
    ctx.blend_equation(BlendEquation::Add, BlendEquation::Add);
    ctx.clear_color(c.dst);
    ctx.clear(kClearColor);
    ctx.color_blend_function(c.b.cs, c.b.cd);
    ctx.alpha_blend_function(c.b.as, c.b.ad);
    ctx.blend_equation(c.b.ce, c.b.ae);
    ctx.color(src);
    draw_full(ctx, 0.0f);
    const ColorImage im = ctx.read_color(0);
    ASSERT_EQ(im.format, ColorFormat::RGBA32F);
    for (int ch = 0; ch < 4; ++ch)
      EXPECT_EQ(im.rgba32f[static_cast<size_t>(4 * 9 + ch)], c.expect[static_cast<size_t>(ch)])
          << to_string(c.b.cs) << "," << to_string(c.b.cd) << " | " << to_string(c.b.as) << "," << to_string(c.b.ad)
          << " channel " << ch;
  }
}

// =============================================================================================
// 4. Accumulation unit.

HardwareConfig accum_hw(AccumFormat af, ColorFormat cf, int size = 8) {
  HardwareConfig hw = small_hw(size);
  hw.accum_format = af;
  hw.color_format = cf;
  return hw;
}

// The int16 accumulator read back exactly: RETURN(1) into an RGBA32F buffer writes acc / 32767.
long long acc16_at(const ColorImage& im, int p, int ch) {
  return std::llround(static_cast<double>(im.rgba32f[static_cast<size_t>(4 * p + ch)]) * 32767.0);
}

Px accum_color(int p) { return {p & 255, 255 - (p & 255), (p * 7) & 255, (p * 11 + 3) & 255}; }

TEST(AccumUnit, Int16AccumulateLoadReturnExhaustiveOverChannelValues) {
  // 16x16 pixels: pixel p holds accum_color(p), so every channel sees all 256 values.
  Context ctx(accum_hw(AccumFormat::Int16, ColorFormat::RGBA8, 16));
  struct Case {
    AccumOp first;
    float v1;
    float v2;  // second ACCUMULATE (0: none)
    float ret;
  };
  const Case cases[] = {
      {AccumOp::Accumulate, 1.0f, 0.0f, 1.0f},  {AccumOp::Accumulate, 0.5f, 0.25f, 1.0f},
      {AccumOp::Accumulate, 0.1f, 0.3f, 2.0f},  {AccumOp::Accumulate, 1.0f / 3.0f, 1.0f / 3.0f, 1.0f},
      {AccumOp::Accumulate, 0.7f, 0.9f, 0.75f}, {AccumOp::Accumulate, -0.5f, 1.0f, 1.0f},
      {AccumOp::Accumulate, 1.0f, 1.0f, 0.5f},  {AccumOp::Load, 0.25f, 0.0f, 4.0f},
      {AccumOp::Load, 1.0f, 0.5f, 0.5f},        {AccumOp::Load, 0.125f, 0.0f, 1.0f},
  };
  for (const Case& c : cases) {
    fill_color(ctx, [](int x, int y) { return accum_color(y * 16 + x); });
    ctx.accumulate(AccumOp::Clear);
    ctx.accumulate(AccumOp::Add, 0.3f);  // LOAD must ignore this; ACCUMULATE adds to it
    ctx.accumulate(c.first, c.v1);
    if (c.v2 != 0.0f) ctx.accumulate(AccumOp::Accumulate, c.v2);
    ctx.accumulate(AccumOp::Return, c.ret);
    const ColorImage im = ctx.read_color(0);
    // ADD 0.3: llround(0.3f * 32767) = 9830 (LOAD replaces it).
    const long long base = c.first == AccumOp::Load ? 0 : model_llround(static_cast<long double>(0.3f) * 32767.0L);
    for (int p = 0; p < 256; ++p) {
      const Px col = accum_color(p);
      const Px got = pixel8(im, p % 16, p / 16);
      for (int ch = 0; ch < 4; ++ch) {
        long long acc = model_sat16(base + model_accum_increment(col[ch], c.v1));
        if (c.v2 != 0.0f) acc = model_sat16(acc + model_accum_increment(col[ch], c.v2));
        ASSERT_EQ(got[ch], model_return8(acc, c.ret))
            << to_string(c.first) << " " << c.v1 << " then " << c.v2 << ", RETURN " << c.ret << ": c=" << col[ch]
            << " channel " << ch << " acc=" << acc;
      }
    }
  }
}

TEST(AccumUnit, Int16ExactValuesAndSaturation) {
  Context ctx(accum_hw(AccumFormat::Int16, ColorFormat::RGBA32F));
  auto read_acc = [&]() {
    ctx.accumulate(AccumOp::Return, 1.0f);
    const ColorImage im = ctx.read_color(0);
    std::array<long long, 4> a{};
    for (int ch = 0; ch < 4; ++ch) a[static_cast<size_t>(ch)] = acc16_at(im, 27, ch);
    return a;
  };
  using A4 = std::array<long long, 4>;
  // CLEAR: zero, whatever clear_accum holds; kClearAccum uses clear_accum.
  ctx.clear_accum(glm::vec4(0.5f, -0.5f, 0.25f, 1.0f));
  ctx.clear(kClearAccum);
  EXPECT_EQ(read_acc(), (A4{16384, -16384, 8192, 32767}));  // llround(16383.5) = 16384 (away from 0)
  ctx.accumulate(AccumOp::Clear);
  EXPECT_EQ(read_acc(), (A4{0, 0, 0, 0}));
  // ACCUMULATE of white, value 1, three times: 32767 (saturated), RETURN gives 1.
  ctx.clear_color(glm::vec4(1.0f));
  ctx.clear(kClearColor);
  for (int i = 0; i < 3; ++i) ctx.accumulate(AccumOp::Accumulate, 1.0f);
  EXPECT_EQ(read_acc(), (A4{32767, 32767, 32767, 32767}));
  // ADD 0.75: llround(24575.25) = 24575; again: 49150 saturates to 32767.
  ctx.accumulate(AccumOp::Clear);
  ctx.accumulate(AccumOp::Add, 0.75f);
  EXPECT_EQ(read_acc(), (A4{24575, 24575, 24575, 24575}));
  ctx.accumulate(AccumOp::Add, 0.75f);
  EXPECT_EQ(read_acc(), (A4{32767, 32767, 32767, 32767}));
  // Negative: -0.75 twice saturates to -32768.
  ctx.accumulate(AccumOp::Clear);
  ctx.accumulate(AccumOp::Add, -0.75f);
  EXPECT_EQ(read_acc(), (A4{-24575, -24575, -24575, -24575}));
  ctx.accumulate(AccumOp::Add, -0.75f);
  EXPECT_EQ(read_acc(), (A4{-32768, -32768, -32768, -32768}));
  // MULT: llround(acc * v), half away from zero, saturated.
  ctx.accumulate(AccumOp::Clear);
  ctx.accumulate(AccumOp::Add, 5.0f / 32767.0f);
  EXPECT_EQ(read_acc(), (A4{5, 5, 5, 5}));
  ctx.accumulate(AccumOp::Mult, 0.5f);  // 2.5 -> 3
  EXPECT_EQ(read_acc(), (A4{3, 3, 3, 3}));
  ctx.accumulate(AccumOp::Mult, -0.5f);  // -1.5 -> -2
  EXPECT_EQ(read_acc(), (A4{-2, -2, -2, -2}));
  ctx.accumulate(AccumOp::Clear);
  ctx.accumulate(AccumOp::Add, 0.5f);  // 16384
  ctx.accumulate(AccumOp::Mult, 0.5f);
  EXPECT_EQ(read_acc(), (A4{8192, 8192, 8192, 8192}));
  ctx.accumulate(AccumOp::Mult, 8.0f);  // 65536 -> 32767
  EXPECT_EQ(read_acc(), (A4{32767, 32767, 32767, 32767}));
  ctx.accumulate(AccumOp::Mult, -2.0f);  // -65534 -> -32768
  EXPECT_EQ(read_acc(), (A4{-32768, -32768, -32768, -32768}));
  // LOAD replaces: colour (1, 0.5, 0.25, 0) with value 0.5.
  ctx.clear_color(glm::vec4(1.0f, 0.5f, 0.25f, 0.0f));
  ctx.clear(kClearColor);
  ctx.accumulate(AccumOp::Load, 0.5f);  // 16383.5 -> 16384, 8191.75 -> 8192, 4095.875 -> 4096
  EXPECT_EQ(read_acc(), (A4{16384, 8192, 4096, 0}));
  // RETURN with a value: acc * v, unclamped into a float buffer.
  ctx.accumulate(AccumOp::Clear);
  ctx.accumulate(AccumOp::Add, 0.5f);
  ctx.accumulate(AccumOp::Return, -2.0f);
  EXPECT_FLOAT_EQ(ctx.read_color(0).rgba32f[0], static_cast<float>(-32768.0 / 32767.0));
}

TEST(AccumUnit, Int16ReturnIntoRgba8ClampsAndRounds) {
  Context ctx(accum_hw(AccumFormat::Int16, ColorFormat::RGBA8));
  // White accumulated three times: saturated at 32767, RETURN gives 255.
  clear_color_to(ctx, {255, 255, 255, 255});
  ctx.accumulate(AccumOp::Clear);
  for (int i = 0; i < 3; ++i) ctx.accumulate(AccumOp::Accumulate, 1.0f);
  clear_color_to(ctx, kBlack);
  ctx.accumulate(AccumOp::Return, 1.0f);
  EXPECT_EQ(pixel8(ctx.read_color(0), 0, 0), (Px{255, 255, 255, 255}));
  // Negative saturates at -32768, RETURN clamps to 0.
  clear_color_to(ctx, {9, 9, 9, 9});
  ctx.accumulate(AccumOp::Clear);
  ctx.accumulate(AccumOp::Add, -0.75f);
  ctx.accumulate(AccumOp::Add, -0.75f);
  ctx.accumulate(AccumOp::Return, 1.0f);
  EXPECT_EQ(pixel8(ctx.read_color(0), 0, 0), kBlack);
  // 16384 / 32767 * 255 = 127.504 -> 128; RETURN(2) of 16384 -> 1.00003 clamps -> 255;
  // 32767 with RETURN(0.5): exactly 127.5 -> 128.
  ctx.accumulate(AccumOp::Clear);
  ctx.accumulate(AccumOp::Add, 0.5f);
  ctx.accumulate(AccumOp::Return, 1.0f);
  EXPECT_EQ(pixel8(ctx.read_color(0), 0, 0), (Px{128, 128, 128, 128}));
  ctx.accumulate(AccumOp::Return, 2.0f);
  EXPECT_EQ(pixel8(ctx.read_color(0), 0, 0), (Px{255, 255, 255, 255}));
  ctx.accumulate(AccumOp::Add, 0.75f);  // saturates at 32767
  ctx.accumulate(AccumOp::Return, 0.5f);
  EXPECT_EQ(pixel8(ctx.read_color(0), 0, 0), (Px{128, 128, 128, 128}));
  // Every accumulator value from 0 to 32767 in steps of 1 (set by kClearAccum) returns
  // round(acc * 255 / 32767).
  Context big(accum_hw(AccumFormat::Int16, ColorFormat::RGBA8, 16));
  for (long long k0 = 0; k0 < 32768; k0 += 256) {
    for (int p = 0; p < 256; ++p)
      in_scissor(big, p % 16, p / 16, 1, 1, [&] {
        big.clear_accum(glm::vec4(static_cast<float>(static_cast<double>(k0 + p) / 32767.0)));
        big.clear(kClearAccum);
      });
    big.accumulate(AccumOp::Return, 1.0f);
    const ColorImage im = big.read_color(0);
    for (int p = 0; p < 256; ++p) {
      const long long acc = k0 + p;
      ASSERT_EQ(pixel8(im, p % 16, p / 16)[0], (2 * acc * 255 + 32767) / (2 * 32767)) << "acc=" << acc;
    }
  }
}

TEST(AccumUnit, ReturnThroughColourWriteMask) {
  Context ctx(accum_hw(AccumFormat::Int16, ColorFormat::RGBA8));
  const Px d{10, 20, 30, 40};
  ctx.accumulate(AccumOp::Clear);
  ctx.accumulate(AccumOp::Add, 0.5f);  // RETURN(1) gives 128 in every channel
  // color_mask: all 16 combinations.
  for (int m = 0; m < 16; ++m) {
    clear_color_to(ctx, d);
    ctx.color_mask(m & 1, m & 2, m & 4, m & 8);
    ctx.accumulate(AccumOp::Return, 1.0f);
    const Px got = pixel8(ctx.read_color(0), 5, 6);
    for (int ch = 0; ch < 4; ++ch) EXPECT_EQ(got[ch], (m >> ch) & 1 ? 128 : d[ch]) << "mask " << m << " ch " << ch;
  }
  // Per bit: mask bytes R=0xF0, G=0xF0, B=0x0F, A=0x0F; 128 = 0x80.
  // R: 0x0A&0x0F | 0x80&0xF0 = 0x8A; G: 0x14&0x0F | 0x80 = 0x84; B: 0x1E&0xF0 | 0 = 0x10; A: 0x28&0xF0 = 0x20.
  clear_color_to(ctx, d);
  ctx.color_write_mask(0x0F0FF0F0u);
  ctx.accumulate(AccumOp::Return, 1.0f);
  EXPECT_EQ(pixel8(ctx.read_color(0), 0, 7), (Px{0x8A, 0x84, 0x10, 0x20}));
}

TEST(AccumUnit, ReturnBlendThroughBlendFunctionAndMask) {
  Context ctx(accum_hw(AccumFormat::Int16, ColorFormat::RGBA8));
  ctx.accumulate(AccumOp::Clear);
  ctx.accumulate(AccumOp::Add, 0.5f);  // returned source: 128 per channel
  const Px s{128, 128, 128, 128};
  auto run = [&](const Px& d, const BlendSetup& b, uint32_t wm) {
    ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
    ctx.blend_equation(BlendEquation::Add, BlendEquation::Add);
    clear_color_to(ctx, d);
    ctx.color_blend_function(b.cs, b.cd);
    ctx.alpha_blend_function(b.as, b.ad);
    ctx.blend_equation(b.ce, b.ae);
    ctx.color_write_mask(wm);
    ctx.accumulate(AccumOp::ReturnBlend, 1.0f);
    return pixel8(ctx.read_color(0), 2, 3);
  };
  BlendSetup add;
  add.cs = add.cd = add.as = add.ad = BlendFactor::One;
  EXPECT_EQ(run({10, 20, 30, 40}, add, 0xFFFFFFFFu), (Px{138, 148, 158, 168}));
  BlendSetup over;
  over.cs = BlendFactor::SrcAlpha;
  over.cd = BlendFactor::OneMinusSrcAlpha;
  over.as = BlendFactor::Zero;
  over.ad = BlendFactor::One;
  // (128*128 + d*127)/255: 69.23, 74.20, 79.18; alpha keeps 40.
  EXPECT_EQ(run({10, 20, 30, 40}, over, 0xFFFFFFFFu), (Px{69, 74, 79, 40}));
  BlendSetup rsub = add;
  rsub.ce = rsub.ae = BlendEquation::ReverseSubtract;
  EXPECT_EQ(run({10, 20, 30, 40}, rsub, 0xFFFFFFFFu), (Px{0, 0, 0, 0}));
  EXPECT_EQ(run({200, 150, 129, 255}, rsub, 0xFFFFFFFFu), (Px{72, 22, 1, 127}));
  // Blend, then the mask: only G and B written.
  EXPECT_EQ(run({10, 20, 30, 40}, add, 0x00FFFF00u), (Px{10, 148, 158, 40}));
  // Against the model for every factor pair (colour / alpha apart).
  const Px d{77, 200, 3, 150};
  for (size_t i = 0; i < kBlendFactors.size(); ++i)
    for (size_t j = 0; j < kBlendFactors.size(); j += 3) {
      BlendSetup b;
      b.cs = kBlendFactors[i];
      b.cd = kBlendFactors[j];
      b.as = kBlendFactors[(i + 7) % kBlendFactors.size()];
      b.ad = kBlendFactors[(j + 2) % kBlendFactors.size()];
      EXPECT_EQ(run(d, b, 0xFFFFFFFFu), model_blend(b, s, d, {0, 0, 0, 0}))
          << to_string(b.cs) << "," << to_string(b.cd) << " | " << to_string(b.as) << "," << to_string(b.ad);
    }
}

TEST(AccumUnit, Float32Operations) {
  {
    Context ctx(accum_hw(AccumFormat::Float32, ColorFormat::RGBA32F));
    auto read_acc = [&]() {
      ctx.accumulate(AccumOp::Return, 1.0f);
      const ColorImage im = ctx.read_color(0);
      return std::array<float, 4>{im.rgba32f[40], im.rgba32f[41], im.rgba32f[42], im.rgba32f[43]};
    };
    using F4 = std::array<float, 4>;
    ctx.clear_accum(glm::vec4(0.5f, -0.25f, 2.0f, 0.0f));
    ctx.clear(kClearAccum);
    EXPECT_EQ(read_acc(), (F4{0.5f, -0.25f, 2.0f, 0.0f}));
    ctx.accumulate(AccumOp::Clear);
    EXPECT_EQ(read_acc(), (F4{0, 0, 0, 0}));
    // No saturation: 0.75 + 0.75 = 1.5; -1.5.
    ctx.accumulate(AccumOp::Add, 0.75f);
    ctx.accumulate(AccumOp::Add, 0.75f);
    EXPECT_EQ(read_acc(), (F4{1.5f, 1.5f, 1.5f, 1.5f}));
    ctx.accumulate(AccumOp::Mult, -0.5f);
    EXPECT_EQ(read_acc(), (F4{-0.75f, -0.75f, -0.75f, -0.75f}));
    // ACCUMULATE and LOAD of the colour (1, 0.5, 0.25, 0).
    ctx.clear_color(glm::vec4(1.0f, 0.5f, 0.25f, 0.0f));
    ctx.clear(kClearColor);
    ctx.accumulate(AccumOp::Load, 2.0f);
    ctx.accumulate(AccumOp::Accumulate, 1.0f);  // reads the same colour (RETURN has not run yet)
    EXPECT_EQ(read_acc(), (F4{3.0f, 1.5f, 0.75f, 0.0f}));
    ctx.accumulate(AccumOp::Return, 0.5f);
    const ColorImage im = ctx.read_color(0);
    EXPECT_EQ((F4{im.rgba32f[0], im.rgba32f[1], im.rgba32f[2], im.rgba32f[3]}), (F4{1.5f, 0.75f, 0.375f, 0.0f}));
    // RETURN_BLEND with ONE, ONE: destination (0.25, ...) + accumulator (3, 1.5, 0.75, 0).
    ctx.clear_color(glm::vec4(0.25f));
    ctx.clear(kClearColor);
    ctx.blend_function(BlendFactor::One, BlendFactor::One);
    ctx.accumulate(AccumOp::ReturnBlend, 1.0f);
    const ColorImage im2 = ctx.read_color(0);
    EXPECT_EQ((F4{im2.rgba32f[0], im2.rgba32f[1], im2.rgba32f[2], im2.rgba32f[3]}), (F4{3.25f, 1.75f, 1.0f, 0.25f}));
    // Float write mask: a channel is written iff any bit of its byte is set.
    ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
    ctx.clear_color(glm::vec4(0.25f));
    ctx.clear(kClearColor);
    ctx.color_write_mask(0x01000100u);  // G and A
    ctx.accumulate(AccumOp::Return, 1.0f);
    const ColorImage im3 = ctx.read_color(0);
    EXPECT_EQ((F4{im3.rgba32f[0], im3.rgba32f[1], im3.rgba32f[2], im3.rgba32f[3]}), (F4{0.25f, 1.5f, 0.25f, 0.0f}));
  }
  {
    // Float accumulator, RGBA8 colour: RETURN clamps to [0, 1].
    Context ctx(accum_hw(AccumFormat::Float32, ColorFormat::RGBA8, 16));
    fill_color(ctx, [](int x, int y) { return accum_color(y * 16 + x); });
    ctx.accumulate(AccumOp::Clear);
    ctx.accumulate(AccumOp::Accumulate, 0.5f);
    ctx.accumulate(AccumOp::Accumulate, 0.5f);  // exactly c / 255 again
    ctx.accumulate(AccumOp::Return, 1.0f);
    const ColorImage im = ctx.read_color(0);
    for (int p = 0; p < 256; ++p) ASSERT_EQ(pixel8(im, p % 16, p / 16), accum_color(p)) << "p=" << p;
    ctx.accumulate(AccumOp::Clear);
    ctx.accumulate(AccumOp::Add, 0.75f);
    ctx.accumulate(AccumOp::Add, 0.75f);
    ctx.accumulate(AccumOp::Return, 1.0f);  // 1.5 clamps to 1
    EXPECT_EQ(pixel8(ctx.read_color(0), 3, 3), (Px{255, 255, 255, 255}));
    ctx.accumulate(AccumOp::Return, 0.5f);  // 0.75 -> floor(191.25 + 0.5) = 191
    EXPECT_EQ(pixel8(ctx.read_color(0), 3, 3), (Px{191, 191, 191, 191}));
    ctx.accumulate(AccumOp::Mult, -1.0f);
    ctx.accumulate(AccumOp::Return, 1.0f);  // -1.5 clamps to 0
    EXPECT_EQ(pixel8(ctx.read_color(0), 3, 3), kBlack);
  }
}

// Regression: ACCUMULATE once computed c/255 in float before scaling, which is off by one where
// the exact product lies within float error of a half. c = 146, value = 0.14f: exact
// 2626.49993 -> 2626 (the float form gave 2627). RETURN with 4.9166f separates the two:
// 2626 -> 100.478 -> 100, 2627 -> 100.516 -> 101.
TEST(AccumUnit, AccumulateRoundsTheExactQuotient) {
  EXPECT_EQ(model_accum_increment(146, 0.14f), 2626);
  const float ret = 4.9166f;
  ASSERT_EQ(model_return8(2626, ret), 100);
  ASSERT_EQ(model_return8(2627, ret), 101);
  Context ctx(accum_hw(AccumFormat::Int16, ColorFormat::RGBA8));
  clear_color_to(ctx, {146, 146, 146, 146});
  ctx.accumulate(AccumOp::Clear);
  ctx.accumulate(AccumOp::Accumulate, 0.14f);
  ctx.accumulate(AccumOp::Return, ret);
  EXPECT_EQ(pixel8(ctx.read_color(0), 0, 0)[0], 100) << "ACCUMULATE stored 2627, not llround(2626.49993)";
}

// Regression: RETURN once converted acc/32767*value to float and rounded in float, off by one
// where x*255 lies just below a half. acc = 9362, value = 0.35f: exact 25.4999996 -> 25.
TEST(AccumUnit, ReturnRoundsTheExactValue) {
  EXPECT_EQ(model_return8(9362, 0.35f), 25);
  Context ctx(accum_hw(AccumFormat::Int16, ColorFormat::RGBA8));
  ctx.accumulate(AccumOp::Clear);
  ctx.accumulate(AccumOp::Add, 9362.0f / 32767.0f);  // llround(9362.00000x) = 9362
  ctx.accumulate(AccumOp::Return, 1.0f);
  ASSERT_EQ(pixel8(ctx.read_color(0), 0, 0)[0], model_return8(9362, 1.0f));  // 72.85 -> 73
  ctx.accumulate(AccumOp::Return, 0.35f);
  EXPECT_EQ(pixel8(ctx.read_color(0), 0, 0)[0], 25);
}

// Regression: unorm8 once evaluated floor(v*255 + 0.5) in float; for the float just below
// (n + 1/2)/255 the product rounds up to n + 1/2 and gave n + 1 (128 of the 255 midpoints,
// e.g. v = 0.0019607842f gave 1). It is evaluated in double now.
TEST(BlendUnit, Unorm8RoundsExactlyNearHalfway) {
  int wrong = 0;
  std::string first;
  for (int n = 0; n < 255; ++n) {
    const long double mid = (static_cast<long double>(n) + 0.5L) / 255.0L;
    float v = static_cast<float>(mid);
    while (static_cast<long double>(v) >= mid) v = std::nextafter(v, 0.0f);  // largest float below
    if (unorm8(v) != n) {
      if (wrong++ == 0)
        first = "n=" + std::to_string(n) + " v=" + std::to_string(v) + " gives " + std::to_string(unorm8(v));
    }
    const float above = std::nextafter(v, 1.0f);  // first float at or above the midpoint
    EXPECT_EQ(unorm8(above), n + 1) << "n=" << n;
  }
  EXPECT_EQ(wrong, 0) << "floats just below a midpoint round up; first: " << first;
}

// =============================================================================================
// 5. Colour write mask.

uint32_t model_mask_write(uint32_t d, uint32_t s, uint32_t wm) {
  uint32_t out = 0;
  for (int i = 0; i < 32; ++i) {
    const uint32_t bit = 1u << i;
    out |= ((wm & bit) ? s : d) & bit;
  }
  return out;
}

TEST(WriteMask, PerBitOnDrawsAndClears) {
  Context ctx(small_hw());
  use_ortho(ctx);
  ctx.depth_function(0, CompareFunc::Always);
  const Px d{10, 20, 30, 40};
  const Px s{200, 150, 100, 50};
  const Px c2{0xAA, 0x55, 0xF0, 0x0F};
  const uint32_t masks[] = {0xFFFFFFFFu, 0u,          0x000000FFu, 0xFF00FF00u, 0x0F0FF0F0u,
                            0x12345678u, 0x80000001u, 0x00FFFF00u, 0xFFFFFF00u};
  for (uint32_t wm : masks) {
    // Draw.
    clear_color_to(ctx, d);
    ctx.color_write_mask(wm);
    ctx.color(rgba(s));
    draw_full(ctx, 0.0f);
    const uint32_t want = model_mask_write(model_pack(d), model_pack(s), wm);
    EXPECT_EQ(model_pack(pixel8(ctx.read_color(0), 7, 0)), want) << std::hex << "draw, mask " << wm;
    // Clear.
    clear_color_to(ctx, d);
    ctx.color_write_mask(wm);
    ctx.clear_color(rgba(c2));
    ctx.clear(kClearColor);
    EXPECT_EQ(model_pack(pixel8(ctx.read_color(0), 0, 7)), model_mask_write(model_pack(d), model_pack(c2), wm))
        << std::hex << "clear, mask " << wm;
  }
  // Hand example: mask 0x0F0FF0F0 over d = (0x0A, 0x14, 0x1E, 0x28), s = (0xC8, 0x96, 0x64, 0x32).
  clear_color_to(ctx, d);
  ctx.color_write_mask(0x0F0FF0F0u);
  draw_full(ctx, 0.0f);
  EXPECT_EQ(pixel8(ctx.read_color(0), 3, 3), (Px{0xCA, 0x94, 0x14, 0x22}));
}

TEST(WriteMask, ColorMaskAllCombinationsOnDrawsAndClears) {
  Context ctx(small_hw());
  use_ortho(ctx);
  ctx.depth_function(0, CompareFunc::Always);
  const Px d{10, 20, 30, 40};
  const Px s{200, 150, 100, 50};
  for (int m = 0; m < 16; ++m) {
    for (int op = 0; op < 2; ++op) {
      clear_color_to(ctx, d);
      ctx.color_mask(m & 1, m & 2, m & 4, m & 8);
      if (op == 0) {
        ctx.color(rgba(s));
        draw_full(ctx, 0.0f);
      } else {
        ctx.clear_color(rgba(s));
        ctx.clear(kClearColor);
      }
      const Px got = pixel8(ctx.read_color(0), 4, 1);
      for (int ch = 0; ch < 4; ++ch)
        EXPECT_EQ(got[ch], (m >> ch) & 1 ? s[ch] : d[ch]) << (op ? "clear" : "draw") << " mask " << m << " ch " << ch;
    }
  }
}

TEST(WriteMask, FloatBufferChannelWrittenIffAnyBitOfItsByte) {
  HardwareConfig hw = small_hw();
  hw.color_format = ColorFormat::RGBA32F;
  Context ctx(hw);
  use_ortho(ctx);
  ctx.depth_function(0, CompareFunc::Always);
  struct Case {
    uint32_t wm;
    bool written[4];
  };
  const Case cases[] = {{0x00000100u, {false, true, false, false}},
                        {0x80000000u, {false, false, false, true}},
                        {0x00010001u, {true, false, true, false}},
                        {0xFFFFFFFFu, {true, true, true, true}},
                        {0u, {false, false, false, false}}};
  for (const Case& c : cases) {
    for (int op = 0; op < 2; ++op) {
      ctx.color_write_mask(0xFFFFFFFFu);
      ctx.clear_color(glm::vec4(0.25f));
      ctx.clear(kClearColor);
      ctx.color_write_mask(c.wm);
      if (op == 0) {
        ctx.color(glm::vec4(0.75f));
        draw_full(ctx, 0.0f);
      } else {
        ctx.clear_color(glm::vec4(0.75f));
        ctx.clear(kClearColor);
      }
      const ColorImage im = ctx.read_color(0);
      for (int ch = 0; ch < 4; ++ch)
        EXPECT_EQ(im.rgba32f[static_cast<size_t>(ch)], c.written[ch] ? 0.75f : 0.25f)
            << (op ? "clear" : "draw") << " mask " << std::hex << c.wm << " ch " << ch;
    }
  }
}

TEST(WriteMask, ZeroColourMaskStillWritesDepthAndStencil) {
  Context ctx(small_hw());
  use_ortho(ctx);
  clear_color_to(ctx, {1, 2, 3, 4});
  ctx.clear(kClearDepth | kClearStencil);
  ctx.stencil_enable(true);
  ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Incr);
  ctx.color_write_mask(0);
  ctx.color(rgba(kRed));
  draw_full(ctx, 0.5f);  // depth 0.25
  EXPECT_EQ(pixel8(ctx.read_color(0), 2, 2), (Px{1, 2, 3, 4}));
  EXPECT_EQ(depth_at(ctx.read_depth(0), 2, 2), kQ24_025);
  EXPECT_EQ(stencil_at(ctx.read_stencil(), 2, 2), 1u);
}

}  // namespace
