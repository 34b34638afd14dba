// The texture unit (raster/texture.hpp) and texture files (io/texture_io.hpp).
//
// Expected values are hand-computed from the rules written at the top of raster/texture.hpp:
// NEAREST i = floor(s W); BILINEAR U = floor(256 s W + 1/2) - 128, i0 = floor(U / 256),
// a = U mod 256, weights (256 - a, a) x (256 - b, b), result sum / (255 * 65536). Coordinates
// are dyadic where possible, so the hand arithmetic is exact; each comment shows it.
#include <gtest/gtest.h>

#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <unistd.h>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "framebuffer/error.hpp"
#include "io/texture_io.hpp"
#include "raster/texture.hpp"
#include "tests/support/errors.hpp"

namespace onyx {
namespace {

using Color = std::array<float, 4>;

uint32_t rgba(uint32_t r, uint32_t g, uint32_t b, uint32_t a) { return r | (g << 8) | (b << 16) | (a << 24); }

// A row of R values (G = B = 0, A = 255).
Texture row_texture(std::initializer_list<uint32_t> reds) {
  Texture t;
  t.width = static_cast<int>(reds.size());
  t.height = 1;
  for (uint32_t r : reds) t.texels.push_back(rgba(r, 0, 0, 255));
  return t;
}

TextureState state(TexFilter f, TexWrap w) {
  TextureState ts;
  ts.filter = f;
  ts.wrap_s = ts.wrap_t = w;
  return ts;
}

// The exact value of a bilinear channel sum (in units of 1/(255 * 65536)).
float bsum(uint32_t sum) { return static_cast<float>(sum) / (255.0f * 65536.0f); }
float c8(uint32_t c) { return static_cast<float>(c) / 255.0f; }

float red(const Texture& tex, TexFilter f, TexWrap w, float s, float t = 0.5f) {
  return sample(tex, state(f, w), s, t)[0];
}

// ---- defaults ----

TEST(TextureState, Defaults) {
  const TextureState ts;
  EXPECT_FALSE(ts.enabled);
  EXPECT_EQ(ts.filter, TexFilter::Bilinear);
  EXPECT_EQ(ts.wrap_s, TexWrap::Repeat);
  EXPECT_EQ(ts.wrap_t, TexWrap::Repeat);
  EXPECT_EQ(ts.env, TexEnv::Modulate);
  EXPECT_EQ(ts.env_color, (Color{0, 0, 0, 0}));
  const TexGenState g;
  for (int k = 0; k < 4; ++k) EXPECT_EQ(g.coord[k].mode, TexGenMode::Off);
  EXPECT_EQ(g.coord[0].object_plane, glm::vec4(1, 0, 0, 0));
  EXPECT_EQ(g.coord[1].eye_plane, glm::vec4(0, 1, 0, 0));
  EXPECT_EQ(g.coord[2].object_plane, glm::vec4(0, 0, 0, 0));
  EXPECT_EQ(g.coord[3].eye_plane, glm::vec4(0, 0, 0, 0));
}

// ---- nearest ----

TEST(TextureNearest, TexelSelection4x1) {
  const Texture tex = row_texture({10, 20, 30, 40});
  for (TexWrap w : {TexWrap::Repeat, TexWrap::Clamp}) {
    EXPECT_EQ(red(tex, TexFilter::Nearest, w, 0.125f), c8(10));   // floor(0.5) = 0
    EXPECT_EQ(red(tex, TexFilter::Nearest, w, 0.0f), c8(10));     // floor(0) = 0
    EXPECT_EQ(red(tex, TexFilter::Nearest, w, 0.2499f), c8(10));  // floor(0.9996) = 0
    EXPECT_EQ(red(tex, TexFilter::Nearest, w, 0.25f), c8(20));    // floor(1) = 1
    EXPECT_EQ(red(tex, TexFilter::Nearest, w, 0.3f), c8(20));     // floor(1.2) = 1
    EXPECT_EQ(red(tex, TexFilter::Nearest, w, 0.99f), c8(40));    // floor(3.96) = 3
  }
}

TEST(TextureNearest, RepeatOutsideUnitRange) {
  const Texture tex = row_texture({10, 20, 30, 40});
  const auto r = [&](float s) { return red(tex, TexFilter::Nearest, TexWrap::Repeat, s); };
  EXPECT_EQ(r(1.0f), c8(10));     // floor(4) = 4 -> 0
  EXPECT_EQ(r(-0.1f), c8(40));    // floor(-0.4) = -1 -> 3
  EXPECT_EQ(r(-0.25f), c8(40));   // floor(-1) = -1 -> 3
  EXPECT_EQ(r(-0.26f), c8(30));   // floor(-1.04) = -2 -> 2
  EXPECT_EQ(r(1.3f), c8(20));     // floor(5.2) = 5 -> 1
  EXPECT_EQ(r(-2.9f), c8(10));    // floor(-11.6) = -12 -> 0
  EXPECT_EQ(r(7.6f), c8(30));     // floor(30.4) = 30 -> 2
  EXPECT_EQ(r(1.0e10f), c8(10));  // an integer s: s W is a multiple of W
  EXPECT_EQ(r(-3.0e30f), c8(10));
}

TEST(TextureNearest, ClampOutsideUnitRange) {
  const Texture tex = row_texture({10, 20, 30, 40});
  const auto r = [&](float s) { return red(tex, TexFilter::Nearest, TexWrap::Clamp, s); };
  EXPECT_EQ(r(1.0f), c8(40));
  EXPECT_EQ(r(-0.1f), c8(10));
  EXPECT_EQ(r(-5.0f), c8(10));
  EXPECT_EQ(r(1.3f), c8(40));
  EXPECT_EQ(r(1.0e30f), c8(40));
  EXPECT_EQ(r(-1.0e30f), c8(10));
}

TEST(TextureNearest, NonFiniteCoordinates) {
  const Texture tex = row_texture({10, 20, 30, 40});
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  for (TexFilter f : {TexFilter::Nearest, TexFilter::Bilinear}) {
    // NaN -> 0; +-inf -> +-FLT_MAX (an integer: s = 0 under REPEAT, an edge under CLAMP).
    EXPECT_EQ(red(tex, f, TexWrap::Repeat, nan), red(tex, f, TexWrap::Repeat, 0.0f));
    EXPECT_EQ(red(tex, f, TexWrap::Repeat, inf), red(tex, f, TexWrap::Repeat, 0.0f));
    EXPECT_EQ(red(tex, f, TexWrap::Repeat, -inf), red(tex, f, TexWrap::Repeat, 0.0f));
    EXPECT_EQ(red(tex, f, TexWrap::Clamp, nan), red(tex, f, TexWrap::Clamp, 0.0f));
    EXPECT_EQ(red(tex, f, TexWrap::Clamp, inf), c8(40));
    EXPECT_EQ(red(tex, f, TexWrap::Clamp, -inf), c8(10));
    for (float v : {nan, inf, -inf}) {
      const Color c = sample(tex, state(f, TexWrap::Repeat), v, v);
      for (float ch : c) EXPECT_FALSE(std::isnan(ch));
    }
  }
}

// 2x2: row 0 (t < 1/2) is the bottom. R = 0, 64 / 128, 255; G = 255 - R; B = 7; A alternates.
Texture quad_texture() {
  Texture t;
  t.width = t.height = 2;
  t.texels = {rgba(0, 255, 7, 255), rgba(64, 191, 7, 0),    // j = 0 (bottom)
              rgba(128, 127, 7, 255), rgba(255, 0, 7, 0)};  // j = 1 (top)
  return t;
}

TEST(TextureNearest, RowZeroIsTheBottom2x2) {
  const Texture tex = quad_texture();
  const TextureState ts = state(TexFilter::Nearest, TexWrap::Repeat);
  EXPECT_EQ(sample(tex, ts, 0.25f, 0.25f), (Color{0.0f, 1.0f, c8(7), 1.0f}));
  EXPECT_EQ(sample(tex, ts, 0.75f, 0.25f), (Color{c8(64), c8(191), c8(7), 0.0f}));
  EXPECT_EQ(sample(tex, ts, 0.25f, 0.75f), (Color{c8(128), c8(127), c8(7), 1.0f}));
  EXPECT_EQ(sample(tex, ts, 0.75f, 0.75f), (Color{1.0f, 0.0f, c8(7), 0.0f}));
  // t wraps on its own: t = -0.25 -> floor(-0.5) = -1 -> row 1.
  EXPECT_EQ(sample(tex, ts, 0.25f, -0.25f)[0], c8(128));
  TextureState mixed = ts;
  mixed.wrap_t = TexWrap::Clamp;
  EXPECT_EQ(sample(tex, mixed, -0.25f, -0.25f)[0], c8(64));  // s repeats to texel 1, t clamps to row 0
}

// ---- bilinear ----

TEST(TextureBilinear, Row4x1) {
  const Texture tex = row_texture({10, 20, 30, 40});
  // t = 0.5 on a one-texel column: V = floor(128.5) - 128 = 0, b = 0, j0 = 0.
  for (TexWrap w : {TexWrap::Repeat, TexWrap::Clamp}) {
    const auto r = [&](float s) { return red(tex, TexFilter::Bilinear, w, s); };
    // Texel centres: U = 256 i, a = 0: exactly c / 255 (the NEAREST value).
    EXPECT_EQ(r(0.125f), c8(10));
    EXPECT_EQ(r(0.375f), c8(20));
    EXPECT_EQ(r(0.875f), c8(40));
    // s = 1/4: 256 s W = 256, U = 128: i0 = 0, a = 128: (128*10 + 128*20) * 256 = 65536 * 15.
    EXPECT_EQ(r(0.25f), c8(15));
    // s = 0.3125: 256 s W = 320, U = 192: i0 = 0, a = 192: (64*10 + 192*20) * 256 = 1146880.
    EXPECT_EQ(r(0.3125f), bsum(1146880));
    // s = 0.2f = 0.200000003: 256 s W = 204.8000031, U = floor(205.3) - 128 = 77:
    // (179*10 + 77*20) * 256 = 3330 * 256 = 852480.
    EXPECT_EQ(r(0.2f), bsum(852480));
    // The 8-bit fraction rounds to nearest: 256 s W = 204.5 + 2^-9 -> U = 205 - 128 = 77 too;
    // 256 s W = 204.49 -> U = 204 - 128 = 76: (180*10 + 76*20) * 256 = 849920.
    EXPECT_EQ(r(204.5f / 1024.0f), bsum(852480));  // the tie rounds up
    EXPECT_EQ(r(204.25f / 1024.0f), bsum(849920));
  }
}

TEST(TextureBilinear, EdgesRepeatAndClamp) {
  const Texture tex = row_texture({10, 20, 30, 40});
  const auto rep = [&](float s) { return red(tex, TexFilter::Bilinear, TexWrap::Repeat, s); };
  const auto clp = [&](float s) { return red(tex, TexFilter::Bilinear, TexWrap::Clamp, s); };
  // s = 0: U = -128: i0 = -1, a = 128. REPEAT: texels 3 and 0 -> 25; CLAMP: both texel 0.
  EXPECT_EQ(rep(0.0f), c8(25));
  EXPECT_EQ(clp(0.0f), c8(10));
  // s = 1: U = 896: i0 = 3, a = 128, i1 = 4. REPEAT: texels 3 and 0 -> 25; CLAMP: texel 3.
  EXPECT_EQ(rep(1.0f), c8(25));
  EXPECT_EQ(clp(1.0f), c8(40));
  // s = -1/8: U = floor(-127.5) - 128 = -256: i0 = -1, a = 0: texel 3 / texel 0.
  EXPECT_EQ(rep(-0.125f), c8(40));
  EXPECT_EQ(clp(-0.125f), c8(10));
  // s = 9/8: U = 1024: i0 = 4, a = 0: texel 0 / texel 3.
  EXPECT_EQ(rep(1.125f), c8(10));
  EXPECT_EQ(clp(1.125f), c8(40));
  // s = -0.05f = -0.0500000007: 256 s W = -51.2000008, U = floor(-50.7) - 128 = -179:
  // i0 = floor(-179/256) = -1, a = -179 mod 256 = 77. REPEAT: (179*40 + 77*10) * 256 = 2030080.
  EXPECT_EQ(rep(-0.05f), bsum(2030080));
  EXPECT_EQ(clp(-0.05f), c8(10));
  // s = 2.3125 (REPEAT: the same as 0.3125); CLAMP: beyond the last centre, texel 3.
  EXPECT_EQ(rep(2.3125f), bsum(1146880));
  EXPECT_EQ(clp(2.3125f), c8(40));
  // s = -1.6875 = -2 + 0.3125.
  EXPECT_EQ(rep(-1.6875f), bsum(1146880));
}

TEST(TextureBilinear, TwoByTwo) {
  const Texture tex = quad_texture();
  const TextureState rep = state(TexFilter::Bilinear, TexWrap::Repeat);
  const TextureState clp = state(TexFilter::Bilinear, TexWrap::Clamp);
  // Centre (1/2, 1/2): U = V = 128, every weight 128 * 128 = 16384.
  // R: 16384 (0 + 64 + 128 + 255) = 7323648; G: 16384 (255 + 191 + 127 + 0) = 9388032;
  // B: 65536 * 7; A: 16384 (255 + 0 + 255 + 0) = 65536 * 127.5 = 8355840.
  const Color centre{bsum(7323648), bsum(9388032), c8(7), bsum(8355840)};
  EXPECT_EQ(sample(tex, rep, 0.5f, 0.5f), centre);
  EXPECT_EQ(sample(tex, clp, 0.5f, 0.5f), centre);
  // Texel centres are exact.
  EXPECT_EQ(sample(tex, rep, 0.75f, 0.25f), (Color{c8(64), c8(191), c8(7), 0.0f}));
  EXPECT_EQ(sample(tex, rep, 0.25f, 0.75f), (Color{c8(128), c8(127), c8(7), 1.0f}));
  // s = 3/8, t = 1/4: U = 64 (a = 64), V = 0: R = (192*0 + 64*64) * 256 = 65536 * 16.
  EXPECT_EQ(sample(tex, rep, 0.375f, 0.25f)[0], c8(16));
  // s = 3/8, t = 5/8: a = 64, b = 192. Weights w00 = 192*64 = 12288, w10 = 64*64 = 4096,
  // w01 = 192*192 = 36864, w11 = 64*192 = 12288. R = 4096*64 + 36864*128 + 12288*255 = 8114176;
  // A = (12288 + 36864) * 255 = 12533760.
  const Color c = sample(tex, rep, 0.375f, 0.625f);
  EXPECT_EQ(c[0], bsum(8114176));
  EXPECT_EQ(c[3], bsum(12533760));
  // Corner (0, 0): REPEAT averages the four texels; CLAMP gives texel (0, 0).
  EXPECT_EQ(sample(tex, rep, 0.0f, 0.0f), centre);
  EXPECT_EQ(sample(tex, clp, 0.0f, 0.0f), (Color{0.0f, 1.0f, c8(7), 1.0f}));
  // Top right corner under CLAMP: texel (1, 1).
  EXPECT_EQ(sample(tex, clp, 1.0f, 1.0f), (Color{1.0f, 0.0f, c8(7), 0.0f}));
  // Bottom edge between the columns under CLAMP: rows clamp to 0, columns average: R = 32.
  EXPECT_EQ(sample(tex, clp, 0.5f, -3.0f)[0], c8(32));
}

// A texel centre computed in float as (i + 1/2) / W is not exact when W is not a power of two;
// rounding the 8-bit fraction puts it back on the centre, so bilinear equals nearest there.
TEST(TextureBilinear, CentresOfANonPowerOfTwoTextureAreExact) {
  Texture tex;
  tex.width = 5;
  tex.height = 3;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 5; ++i)
      tex.texels.push_back(rgba(static_cast<uint32_t>(50 * i + 3), static_cast<uint32_t>(100 * j + 1),
                                static_cast<uint32_t>(17 * (i + j)), static_cast<uint32_t>(255 - 40 * i)));
  for (TexWrap w : {TexWrap::Repeat, TexWrap::Clamp})
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 5; ++i) {
        const float s = (static_cast<float>(i) + 0.5f) / 5.0f, t = (static_cast<float>(j) + 0.5f) / 3.0f;
        EXPECT_EQ(sample(tex, state(TexFilter::Bilinear, w), s, t), sample(tex, state(TexFilter::Nearest, w), s, t))
            << "texel " << i << "," << j;
      }
}

// REPEAT is periodic with period 1 and CLAMP constant beyond the edges, for both filters
// (dyadic s: s + k is exact).
TEST(TextureBilinear, RepeatIsPeriodicAndClampIsFlatOutside) {
  const Texture tex = quad_texture();
  for (TexFilter f : {TexFilter::Nearest, TexFilter::Bilinear}) {
    const TextureState rep = state(f, TexWrap::Repeat), clp = state(f, TexWrap::Clamp);
    for (int k = -64; k <= 64; ++k) {
      const float s = static_cast<float>(k) / 64.0f, t = static_cast<float>(64 - k) / 128.0f;
      const Color c = sample(tex, rep, s, t);
      EXPECT_EQ(sample(tex, rep, s + 1.0f, t), c);
      EXPECT_EQ(sample(tex, rep, s - 3.0f, t + 2.0f), c);
      EXPECT_EQ(sample(tex, rep, s + 4096.0f, t - 4096.0f), c);
      if (s <= 0.0f) {
        EXPECT_EQ(sample(tex, clp, s - 1.0f, t), sample(tex, clp, 0.0f, t));
      }
      if (s >= 1.0f) {
        EXPECT_EQ(sample(tex, clp, s + 5.0f, t), sample(tex, clp, 1.0f, t));
      }
    }
  }
}

TEST(TextureBilinear, StaysWithinTheTexelRange) {
  const Texture tex = row_texture({10, 20, 30, 40});
  for (int k = -300; k <= 300; ++k) {
    const float s = static_cast<float>(k) * 0.00731f;
    const float v = red(tex, TexFilter::Bilinear, TexWrap::Clamp, s);
    EXPECT_GE(v, c8(10));
    EXPECT_LE(v, c8(40));
  }
}

TEST(Texture, InvalidTextureSamplesWhiteAndValidateNamesTheProblem) {
  const Texture empty;
  EXPECT_EQ(sample(empty, TextureState{}, 0.5f, 0.5f), (Color{1, 1, 1, 1}));
  Texture short_data = row_texture({1, 2, 3});
  short_data.width = 4;
  EXPECT_EQ(sample(short_data, TextureState{}, 0.5f, 0.5f), (Color{1, 1, 1, 1}));
  EXPECT_NO_THROW(validate(row_texture({1, 2})));
  try {
    validate(empty);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("0x0"), std::string::npos) << e.what();
  }
  try {
    validate(short_data);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("3 texels"), std::string::npos) << e.what();
  }
  Texture huge;
  huge.width = kMaxTextureSize + 1;
  huge.height = 1;
  EXPECT_THROW(validate(huge), Error);
}

// The bits of a sweep over coordinates (both filters, both wraps, all environments) are pinned:
// g++ and clang++, at any optimization level, must give these (DESIGN.md rule 4). The constant
// is not hand-computed; change it only with a deliberate change of the rules in texture.hpp.
TEST(Texture, SweepBitsArePinned) {
  Texture tex;
  tex.width = 7;
  tex.height = 5;
  uint32_t x = 12345;
  for (int i = 0; i < 35; ++i) tex.texels.push_back(x = x * 1664525u + 1013904223u);
  uint64_t h = 0xcbf29ce484222325ull;
  const auto add = [&h](float v) {
    uint32_t b;
    std::memcpy(&b, &v, 4);
    for (int k = 0; k < 4; ++k) h = (h ^ ((b >> (8 * k)) & 0xFFu)) * 0x100000001b3ull;
  };
  uint32_t r = 1;
  for (int i = 0; i < 20000; ++i) {
    r = r * 1664525u + 1013904223u;
    const float s = static_cast<float>(static_cast<int>(r >> 8) - (1 << 23)) / 1048576.0f;
    r = r * 1664525u + 1013904223u;
    const float t = static_cast<float>(static_cast<int>(r >> 8) - (1 << 23)) / 3000000.0f;
    for (TexFilter f : {TexFilter::Nearest, TexFilter::Bilinear})
      for (TexWrap w : {TexWrap::Repeat, TexWrap::Clamp}) {
        TextureState ts;
        ts.filter = f;
        ts.wrap_s = w;
        ts.wrap_t = w == TexWrap::Repeat ? TexWrap::Clamp : TexWrap::Repeat;
        const Color c = sample(tex, ts, s, t);
        for (float v : c) add(v);
        const TexEnv env = static_cast<TexEnv>((i + static_cast<int>(f) + static_cast<int>(w)) & 3);
        for (float v : apply_env(env, Color{0.3f, 0.6f, 0.7f, 0.5f}, c, Color{0.1f, 0.2f, 0.3f, 0.4f})) add(v);
      }
    const float stq[4] = {s, t, 0.0f, t * 0.01f};
    float ps, pt;
    project(stq, ps, pt);
    add(ps);
    add(pt);
  }
  EXPECT_EQ(h, 0xb66a34d3b0798a37ull);
}

// ---- texture environments ----

TEST(TextureEnv, HandComputed) {
  const Color f{0.5f, 0.25f, 1.0f, 0.75f}, tx{0.5f, 1.0f, 0.0f, 0.25f}, cc{1.0f, 0.5f, 0.25f, 0.125f};
  // MODULATE: C = Cf Ct, A = Af At.
  EXPECT_EQ(apply_env(TexEnv::Modulate, f, tx, cc), (Color{0.25f, 0.25f, 0.0f, 0.1875f}));
  // REPLACE: C = Ct, A = At.
  EXPECT_EQ(apply_env(TexEnv::Replace, f, tx, cc), tx);
  // DECAL: C = Cf (1 - At) + Ct At = 0.75 Cf + 0.25 Ct, A = Af.
  EXPECT_EQ(apply_env(TexEnv::Decal, f, tx, cc), (Color{0.5f, 0.4375f, 0.75f, 0.75f}));
  // BLEND: C = Cf (1 - Ct) + Cc Ct, A = Af At.
  EXPECT_EQ(apply_env(TexEnv::Blend, f, tx, cc), (Color{0.75f, 0.5f, 1.0f, 0.1875f}));
}

TEST(TextureEnv, IdentitiesAreExact) {
  const Color f{0.3f, 0.7f, 0.11f, 0.9f}, white{1, 1, 1, 1}, black{0, 0, 0, 0};
  const Color tx{0.2f, 0.45f, 0.66f, 1.0f}, clear{0.2f, 0.45f, 0.66f, 0.0f};
  EXPECT_EQ(apply_env(TexEnv::Modulate, f, white, black), f);
  const Color decal_opaque = apply_env(TexEnv::Decal, f, tx, black);
  EXPECT_EQ(decal_opaque, (Color{tx[0], tx[1], tx[2], f[3]}));
  EXPECT_EQ(apply_env(TexEnv::Decal, f, clear, black), f);
  // BLEND with a black texel keeps Cf; with a white one gives Cc.
  EXPECT_EQ(apply_env(TexEnv::Blend, f, Color{0, 0, 0, 1}, tx), f);
  const Color b = apply_env(TexEnv::Blend, f, white, tx);
  EXPECT_EQ(b, (Color{tx[0], tx[1], tx[2], f[3]}));
}

// ---- the projective divide ----

TEST(TextureProject, Divides) {
  float s = -1, t = -1;
  const float a[4] = {1.0f, 3.0f, 0.0f, 2.0f};
  EXPECT_TRUE(project(a, s, t));
  EXPECT_EQ(s, 0.5f);
  EXPECT_EQ(t, 1.5f);
  const float tiny[4] = {1e-30f, -2e-30f, 0.0f, 1e-30f};  // a tiny but normal q is divided by
  EXPECT_TRUE(project(tiny, s, t));
  EXPECT_FLOAT_EQ(s, 1.0f);
  EXPECT_FLOAT_EQ(t, -2.0f);
}

TEST(TextureProject, QAtOrBehindTheProjectorSamplesAtZero) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (float q : {0.0f, -0.0f, -1.0f, -1e-30f, 1e-40f /* subnormal */, FLT_MIN / 2, nan, -inf}) {
    float s = 7, t = 7;
    const float v[4] = {0.3f, 0.6f, 0.0f, q};
    EXPECT_FALSE(project(v, s, t)) << q;
    EXPECT_EQ(s, 0.0f);
    EXPECT_EQ(t, 0.0f);
  }
  float s = 7, t = 7;
  const float at_min[4] = {0.5f, 0.5f, 0.0f, FLT_MIN};
  EXPECT_TRUE(project(at_min, s, t));
}

TEST(TextureProject, NeverNaN) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  float s, t;
  const float a[4] = {nan, inf, 0.0f, 1.0f};
  EXPECT_TRUE(project(a, s, t));
  EXPECT_EQ(s, 0.0f);
  EXPECT_EQ(t, FLT_MAX);
  const float b[4] = {1e30f, -1e30f, 0.0f, 1e-30f};  // overflows
  EXPECT_TRUE(project(b, s, t));
  EXPECT_EQ(s, FLT_MAX);
  EXPECT_EQ(t, -FLT_MAX);
  const float c[4] = {inf, 1.0f, 0.0f, inf};  // inf / inf
  EXPECT_TRUE(project(c, s, t));
  EXPECT_EQ(s, 0.0f);
  EXPECT_EQ(t, 0.0f);
}

// A tilted quad in perspective: the plane z = -3 - x, corners (-1, -1, -2), (1, -1, -4),
// (1, 1, -4), (-1, 1, -2), texture coordinates s = (x + 1) / 2, t = (y + 1) / 2. As the rasterizer
// does, the homogeneous coordinates (s, t, 0, q) / w are interpolated linearly in screen space
// (barycentrics of the projected triangle); project() must recover the mapping found by
// intersecting the eye ray with the plane. Vertex q = 1 is an ordinary texture; other q give a
// projective (quad-to-quad) mapping, whose analytic value is the object-space interpolation of
// the homogeneous coordinates, divided.
struct PerspectiveCase {
  glm::dvec3 q;  // q at corners A, B, C of the triangle
};

void check_tilted_quad(const glm::dvec3& qv) {
  const glm::dmat4 proj = glm::perspective(glm::radians(60.0), 1.0, 0.5, 10.0);
  const glm::dvec3 obj[3] = {{-1, -1, -2}, {1, -1, -4}, {1, 1, -4}};  // triangle A B C
  glm::dvec2 scr[3];
  double w[3];
  glm::dvec4 hom[3];  // (s q, t q, 0, q)
  for (int i = 0; i < 3; ++i) {
    const glm::dvec4 c = proj * glm::dvec4(obj[i], 1.0);
    w[i] = c.w;
    scr[i] = glm::dvec2(c.x, c.y) / c.w;
    const double s = (obj[i].x + 1) / 2, t = (obj[i].y + 1) / 2;
    hom[i] = glm::dvec4(s * qv[i], t * qv[i], 0.0, qv[i]);
  }
  const double tan_half = std::tan(glm::radians(30.0));
  const auto area = [](glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  };
  const double total = area(scr[0], scr[1], scr[2]);
  int checked = 0;
  for (int iy = 0; iy <= 20; ++iy)
    for (int ix = 0; ix <= 20; ++ix) {
      const glm::dvec2 p(-1.0 + ix / 10.0, -1.0 + iy / 10.0);
      const double l0 = area(p, scr[1], scr[2]) / total, l1 = area(scr[0], p, scr[2]) / total;
      const double l2 = 1.0 - l0 - l1;
      if (l0 < 0 || l1 < 0 || l2 < 0) continue;
      // The rasterizer's view: linear interpolation of hom / w in screen space, in float.
      float stq[4];
      for (int k = 0; k < 4; ++k)
        stq[k] = static_cast<float>(l0 * hom[0][k] / w[0] + l1 * hom[1][k] / w[1] + l2 * hom[2][k] / w[2]);
      float s, t;
      ASSERT_TRUE(project(stq, s, t));
      // Analytic: the eye ray through p meets z = -3 - x at lambda d, d = (p tan, -1).
      const glm::dvec3 d(p.x * tan_half, p.y * tan_half, -1.0);
      const glm::dvec3 x = d * (3.0 / (1.0 - d.x));
      // Object-space barycentrics of x in A B C (the triangle spans x and y affinely).
      const double m1 = (x.x + 1) / 2 - (x.y + 1) / 2, m2 = (x.y + 1) / 2, m0 = 1 - m1 - m2;
      const glm::dvec4 h = m0 * hom[0] + m1 * hom[1] + m2 * hom[2];
      EXPECT_NEAR(s, h.x / h.w, 2e-6) << p.x << "," << p.y;
      EXPECT_NEAR(t, h.y / h.w, 2e-6) << p.x << "," << p.y;
      if (qv == glm::dvec3(1.0)) {
        EXPECT_NEAR(s, (x.x + 1) / 2, 2e-6);
        EXPECT_NEAR(t, (x.y + 1) / 2, 2e-6);
      }
      ++checked;
    }
  EXPECT_GT(checked, 40);
}

TEST(TextureProject, TiltedQuadInPerspective) { check_tilted_quad(glm::dvec3(1.0)); }
TEST(TextureProject, TiltedQuadWithProjectiveCoordinates) { check_tilted_quad(glm::dvec3(1.0, 2.0, 0.5)); }

// ---- texgen ----

TEST(TexGen, OffPassesTheGivenCoordinate) {
  const glm::vec4 given(0.25f, 0.5f, 0.75f, 2.0f);
  EXPECT_EQ(texgen(TexGenState{}, glm::vec4(3, 4, 5, 1), glm::vec4(6, 7, 8, 1), given), given);
}

TEST(TexGen, ObjectLinear) {
  TexGenState g;
  g.coord[0] = {TexGenMode::ObjectLinear, {1, 2, 3, 4}, {0, 0, 0, 0}};
  g.coord[1].mode = TexGenMode::ObjectLinear;  // default plane (0, 1, 0, 0)
  g.coord[3] = {TexGenMode::ObjectLinear, {0.5f, 0, 0, 1}, {}};
  const glm::vec4 obj(0.5f, -1.0f, 2.0f, 1.0f);
  const glm::vec4 out = texgen(g, obj, glm::vec4(100, 100, 100, 1), glm::vec4(9, 9, 9, 9));
  EXPECT_EQ(out.x, 8.5f);   // 0.5 - 2 + 6 + 4
  EXPECT_EQ(out.y, -1.0f);  // y
  EXPECT_EQ(out.z, 9.0f);   // r stays as given
  EXPECT_EQ(out.w, 1.25f);  // 0.25 + 1
}

TEST(TexGen, EyeLinearPlaneIsTransformedByTheInverseModelview) {
  // Specified under a translation by (1, 2, 3): p M^-1 = (1, 0, 0, 0) T(-1, -2, -3) = (1, 0, 0, -1).
  const glm::mat4 mv = glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3));
  EXPECT_EQ(eye_plane(mv, glm::vec4(1, 0, 0, 0)), glm::vec4(1, 0, 0, -1));
  EXPECT_EQ(eye_plane(mv, glm::vec4(0, 0, 1, 0.5f)), glm::vec4(0, 0, 1, -2.5f));
  TexGenState g;
  g.coord[0] = {TexGenMode::EyeLinear, {}, eye_plane(mv, glm::vec4(1, 0, 0, 0))};
  g.coord[1] = {TexGenMode::EyeLinear, {}, glm::vec4(0, 1, 0, 0)};  // specified under identity
  const glm::vec4 obj(0.5f, 0.25f, -1.0f, 1.0f);
  const glm::vec4 eye = mv * obj;  // (1.5, 2.25, 2, 1)
  const glm::vec4 out = texgen(g, obj, eye, glm::vec4(0, 0, 0, 1));
  EXPECT_EQ(out.x, 0.5f);   // 1.5 - 1: the object x, as the plane was given under mv
  EXPECT_EQ(out.y, 2.25f);  // eye y
  EXPECT_EQ(out.w, 1.0f);
}

TEST(TexGen, EyeLinearUnderAGeneralModelviewEqualsObjectLinear) {
  glm::mat4 mv = glm::translate(glm::mat4(1.0f), glm::vec3(0.3f, -2, -7));
  mv = glm::rotate(mv, 0.7f, glm::normalize(glm::vec3(1, 2, 0.5f)));
  mv = glm::scale(mv, glm::vec3(1.5f, 0.5f, 2));
  const glm::vec4 p(0.2f, -1.0f, 0.6f, 0.35f);
  TexGenState g;
  for (int k = 0; k < 4; ++k) g.coord[k] = {TexGenMode::EyeLinear, {}, eye_plane(mv, p)};
  for (float x : {-1.0f, 0.0f, 2.5f}) {
    const glm::vec4 obj(x, 0.5f * x + 1, 3 - x, 1);
    const glm::vec4 out = texgen(g, obj, mv * obj, glm::vec4(0));
    EXPECT_NEAR(out.x, glm::dot(p, obj), 1e-5f);
  }
}

// A projector (section 4's projected textures): eye-linear texgen rows of
// bias * projection * view, then the projective divide, give the projector's normalized
// window coordinates of the point.
TEST(TexGen, ProjectorWithTheDivideGivesProjectedCoordinates) {
  const glm::mat4 bias =
      glm::translate(glm::mat4(1.0f), glm::vec3(0.5f)) * glm::scale(glm::mat4(1.0f), glm::vec3(0.5f));
  const glm::mat4 light = glm::perspective(glm::radians(50.0f), 1.0f, 1.0f, 20.0f) *
                          glm::lookAt(glm::vec3(2, 5, 3), glm::vec3(0, 0, 0), glm::vec3(0, 1, 0));
  const glm::mat4 m = bias * light;
  TexGenState g;
  for (int k = 0; k < 4; ++k) {
    const glm::vec4 row(m[0][k], m[1][k], m[2][k], m[3][k]);
    g.coord[k] = {TexGenMode::EyeLinear, {}, eye_plane(glm::mat4(1.0f), row)};  // planes given in eye space
  }
  for (const glm::vec3 pnt : {glm::vec3(0, 0, 0), glm::vec3(1, 0, -1), glm::vec3(-0.5f, 0.3f, 0.2f)}) {
    const glm::vec4 eye(pnt, 1.0f);
    const glm::vec4 stq = texgen(g, eye, eye, glm::vec4(0));
    const float v[4] = {stq.x, stq.y, stq.z, stq.w};
    float s, t;
    ASSERT_TRUE(project(v, s, t));
    const glm::dvec4 c = glm::dmat4(light) * glm::dvec4(eye);
    EXPECT_NEAR(s, 0.5 * c.x / c.w + 0.5, 1e-5);
    EXPECT_NEAR(t, 0.5 * c.y / c.w + 0.5, 1e-5);
  }
  // A point behind the projector has q < 0 and samples at (0, 0).
  const glm::vec4 behind(4, 10, 6, 1);
  const glm::vec4 stq = texgen(g, behind, behind, glm::vec4(0));
  EXPECT_LT(stq.w, 0.0f);
  const float v[4] = {stq.x, stq.y, stq.z, stq.w};
  float s, t;
  EXPECT_FALSE(project(v, s, t));
}

// ---- files ----

class TextureFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("onyx_texture_test_" + std::to_string(::getpid()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  // Writes rows top first, as files store them; straight (unassociated) alpha.
  std::string write(const std::string& name, int w, int h, int nc, OIIO::TypeDesc type, const void* data) {
    const std::string path = (dir_ / name).string();
    auto out = OIIO::ImageOutput::create(path);
    EXPECT_TRUE(out);
    OIIO::ImageSpec spec(w, h, nc, type);
    spec.attribute("oiio:UnassociatedAlpha", 1);
    EXPECT_TRUE(out->open(path, spec)) << out->geterror();
    EXPECT_TRUE(out->write_image(type, data)) << out->geterror();
    out->close();
    return path;
  }
  std::filesystem::path dir_;
};

std::string error_of(const std::string& path) {
  return test::error_message([&] { load_texture(path); });
}

TEST_F(TextureFile, RgbaRoundTripFlipsRowsAndKeepsStraightAlpha) {
  // 3x2, top row first: the file's top row becomes texture row 1.
  const uint8_t px[2][3][4] = {{{255, 0, 0, 255}, {0, 255, 0, 128}, {0, 0, 255, 0}},
                               {{10, 20, 30, 40}, {50, 60, 70, 80}, {200, 100, 50, 0}}};
  const Texture tex = load_texture(write("rgba.png", 3, 2, 4, OIIO::TypeDesc::UINT8, px));
  ASSERT_EQ(tex.width, 3);
  ASSERT_EQ(tex.height, 2);
  ASSERT_EQ(tex.texels.size(), 6u);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) {
      const uint8_t* p = px[y][x];
      EXPECT_EQ(tex.at(x, 1 - y), rgba(p[0], p[1], p[2], p[3])) << x << "," << y;
    }
  // Sampling the loaded texture: (s, t) = (1/6, 3/4) is texel (0, 1), the file's top left.
  EXPECT_EQ(sample(tex, state(TexFilter::Nearest, TexWrap::Clamp), 1.0f / 6.0f, 0.75f),
            (Color{1.0f, 0.0f, 0.0f, 1.0f}));
}

TEST_F(TextureFile, ChannelCountsExpandToRgba) {
  const uint8_t grey[2][2] = {{0, 100}, {200, 255}};
  const Texture g = load_texture(write("grey.png", 2, 2, 1, OIIO::TypeDesc::UINT8, grey));
  EXPECT_EQ(g.at(1, 1), rgba(100, 100, 100, 255));
  EXPECT_EQ(g.at(0, 0), rgba(200, 200, 200, 255));

  const uint8_t ga[1][2][2] = {{{90, 30}, {250, 255}}};
  const Texture la = load_texture(write("ga.png", 2, 1, 2, OIIO::TypeDesc::UINT8, ga));
  EXPECT_EQ(la.at(0, 0), rgba(90, 90, 90, 30));
  EXPECT_EQ(la.at(1, 0), rgba(250, 250, 250, 255));

  const uint8_t rgb[1][2][3] = {{{1, 2, 3}, {4, 5, 6}}};
  const Texture c = load_texture(write("rgb.png", 2, 1, 3, OIIO::TypeDesc::UINT8, rgb));
  EXPECT_EQ(c.at(0, 0), rgba(1, 2, 3, 255));
  EXPECT_EQ(c.at(1, 0), rgba(4, 5, 6, 255));

  // 16-bit: 257 k is exactly k / 255.
  const uint16_t deep[1][2][3] = {{{257 * 9, 65535, 0}, {257 * 128, 257 * 77, 257}}};
  const Texture d = load_texture(write("deep.png", 2, 1, 3, OIIO::TypeDesc::UINT16, deep));
  EXPECT_EQ(d.at(0, 0), rgba(9, 255, 0, 255));
  EXPECT_EQ(d.at(1, 0), rgba(128, 77, 1, 255));
}

TEST_F(TextureFile, ErrorsNameTheFile) {
  const std::string missing = (dir_ / "missing.png").string();
  const std::string e1 = error_of(missing);
  EXPECT_NE(e1.find(missing), std::string::npos) << e1;
  EXPECT_NE(e1.find("no such file"), std::string::npos) << e1;

  const std::string garbage = (dir_ / "garbage.png").string();
  std::ofstream(garbage) << "this is not a PNG file";
  const std::string e2 = error_of(garbage);
  EXPECT_NE(e2.find(garbage), std::string::npos) << e2;
  EXPECT_NE(e2.find("cannot be read"), std::string::npos) << e2;

  const std::string e3 = error_of(dir_.string());  // a directory
  EXPECT_NE(e3.find("not a regular file"), std::string::npos) << e3;

  std::vector<uint8_t> wide(static_cast<size_t>(kMaxTextureSize) + 1, 0);
  const std::string big = write("wide.png", kMaxTextureSize + 1, 1, 1, OIIO::TypeDesc::UINT8, wide.data());
  const std::string e4 = error_of(big);
  EXPECT_NE(e4.find(big), std::string::npos) << e4;
  EXPECT_NE(e4.find("16385x1"), std::string::npos) << e4;
}

TEST(CheckerTexture, Cells) {
  const uint32_t a = rgba(255, 255, 255, 255), b = rgba(0, 0, 0, 255);
  const Texture t = make_checker_texture(5, 4, 2, a, b);
  ASSERT_EQ(t.width, 5);
  ASSERT_EQ(t.height, 4);
  EXPECT_NO_THROW(validate(t));
  EXPECT_EQ(t.at(0, 0), a);
  EXPECT_EQ(t.at(1, 1), a);
  EXPECT_EQ(t.at(2, 0), b);
  EXPECT_EQ(t.at(0, 2), b);
  EXPECT_EQ(t.at(2, 2), a);
  EXPECT_EQ(t.at(4, 3), b);  // cell (2, 1)
  EXPECT_THROW(make_checker_texture(0, 4, 1, a, b), Error);
  EXPECT_THROW(make_checker_texture(4, kMaxTextureSize + 1, 1, a, b), Error);
  EXPECT_THROW(make_checker_texture(4, 4, 0, a, b), Error);
}

}  // namespace
}  // namespace onyx
