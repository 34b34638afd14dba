// The reference arithmetic of the fragment units: one small function per rule, readable as the
// spec. Fast paths elsewhere must give the same bits (tests/fast_path_test.cpp, tests/simd_test.cpp).
//
// Fixed-point rules (docs/arithmetic.md):
//   RGBA8 channel c in 0..255 means c/255. div255(x) = floor((x + 127) / 255) is exact
//   round-to-nearest for x >= 0 (255 is odd, so x/255 never lies halfway).
//   A blend factor is an 8-bit value; compound factors (DAxMSA, SAxMDA) are div255 of the
//   product. result = div255(s*fs + d*fd), saturated to 255 (ADD) or 0 (SUBTRACT): one rounding.
//   Depth: fixed N bits stores floor(z * (2^N - 1) + 0.5) of z clamped to [0, 1]; float32
//   stores the nearest float. Accumulation int16: value v in [-1, 1] stored as
//   llround(v * 32767) (half away from zero), saturated to [-32768, 32767].
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "framebuffer/enums.hpp"
#include "framebuffer/formats.hpp"
#include "framebuffer/state.hpp"

namespace onyx {

// ---- compare (depth and stencil) ----
// a = fragment value (or stencil reference), b = stored value.
inline bool compare(CompareFunc f, uint32_t a, uint32_t b) {
  switch (f) {
    case CompareFunc::Never: return false;
    case CompareFunc::Less: return a < b;
    case CompareFunc::LEqual: return a <= b;
    case CompareFunc::Equal: return a == b;
    case CompareFunc::Greater: return a > b;
    case CompareFunc::GEqual: return a >= b;
    case CompareFunc::NotEqual: return a != b;
    case CompareFunc::Always: return true;
    case CompareFunc::None: return true;
  }
  return false;
}

// ---- depth ----
// The depth formats' numbers (DepthQuantizer, quantize_depth, depth_to_unit): depth_format.hpp.

// The depth_color and color_to_depth extensions: a stored depth as a colour channel (float,
// the value in [0, 1] rounded once to float) and a colour channel back to the Z format (the
// depth unit's own quantizer on the channel's value). fixed16, fixed24 and float32 survive the
// round trip exactly (tests/extensions_test.cpp, every value); fixed32 does not (a float keeps
// 24 bits: the value comes back within 2^7 steps, i.e. within 2^-25 of the depth).
inline float depth_to_color(uint32_t q, DepthFormat f) { return static_cast<float>(depth_to_unit(q, f)); }
inline uint32_t color_to_depth(float c, const DepthQuantizer& quantize) { return quantize(static_cast<double>(c)); }

// ---- stencil ----
inline uint32_t stencil_max(int bits) { return bits >= 32 ? 0xFFFFFFFFu : (1u << bits) - 1u; }

inline uint32_t apply_stencil_op(StencilOp op, uint32_t s, uint32_t replace, uint32_t maxv) {
  switch (op) {
    case StencilOp::Keep: return s;
    case StencilOp::Zero: return 0;
    case StencilOp::Replace: return replace & maxv;
    case StencilOp::Incr: return s < maxv ? s + 1 : maxv;
    case StencilOp::Decr: return s > 0 ? s - 1 : 0;
    case StencilOp::IncrWrap: return (s + 1) & maxv;
    case StencilOp::DecrWrap: return (s - 1) & maxv;
    case StencilOp::Invert: return ~s & maxv;
  }
  return s;
}

// The stored value after op, through the stencil write mask.
inline uint32_t stencil_update(const StencilFaceState& f, StencilOp op, uint32_t s, uint32_t maxv) {
  const uint32_t v = apply_stencil_op(op, s, f.replace_value, maxv);
  const uint32_t wm = f.write_mask & maxv;
  return (s & ~wm) | (v & wm);
}

inline bool stencil_test(const StencilFaceState& f, uint32_t stored, uint32_t maxv) {
  const uint32_t m = f.value_mask & maxv;
  return compare(f.func, f.ref & m, stored & m);
}

// ---- blend, RGBA8 ----
inline uint32_t div255(uint32_t x) { return (x + 127u) / 255u; }

// unorm8, the RGBA8 channel of a value: formats.hpp.

using Rgba8 = std::array<uint32_t, 4>;  // channels 0..255, widened

inline Rgba8 unpack8(uint32_t p) { return {p & 0xFFu, (p >> 8) & 0xFFu, (p >> 16) & 0xFFu, p >> 24}; }
inline uint32_t pack8(const Rgba8& c) { return c[0] | (c[1] << 8) | (c[2] << 16) | (c[3] << 24); }

// Factor for channel ch (0..2 colour, 3 alpha) as an 8-bit value.
inline uint32_t blend_factor8(BlendFactor f, int ch, const Rgba8& s, const Rgba8& d, const Rgba8& k) {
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
    case BlendFactor::DstAlphaTimesOneMinusSrcAlpha: return div255(d[3] * (255 - s[3]));
    case BlendFactor::SrcAlphaTimesOneMinusDstAlpha: return div255(s[3] * (255 - d[3]));
    case BlendFactor::ConstantColor: return k[ch];
    case BlendFactor::OneMinusConstantColor: return 255 - k[ch];
    case BlendFactor::ConstantAlpha: return k[3];
    case BlendFactor::OneMinusConstantAlpha: return 255 - k[3];
    case BlendFactor::SrcAlphaSaturate: return ch == 3 ? 255 : std::min(s[3], 255 - d[3]);
  }
  return 0;
}

inline uint32_t blend_channel8(const BlendChannel& b, int ch, const Rgba8& s, const Rgba8& d, const Rgba8& k) {
  switch (b.equation) {
    case BlendEquation::Min: return std::min(s[ch], d[ch]);
    case BlendEquation::Max: return std::max(s[ch], d[ch]);
    default: break;
  }
  const uint32_t ps = s[ch] * blend_factor8(b.src, ch, s, d, k);
  const uint32_t pd = d[ch] * blend_factor8(b.dst, ch, s, d, k);
  switch (b.equation) {
    case BlendEquation::Add: return std::min(255u, div255(ps + pd));
    case BlendEquation::Subtract: return ps > pd ? std::min(255u, div255(ps - pd)) : 0u;
    case BlendEquation::ReverseSubtract: return pd > ps ? std::min(255u, div255(pd - ps)) : 0u;
    default: return 0;
  }
}

inline Rgba8 constant8(const BlendState& b) {
  return {unorm8(b.constant[0]), unorm8(b.constant[1]), unorm8(b.constant[2]), unorm8(b.constant[3])};
}

// Blend a packed RGBA8 source over a packed destination (write mask applied by the caller).
inline uint32_t blend8(const BlendState& b, uint32_t src, uint32_t dst) {
  const Rgba8 s = unpack8(src), d = unpack8(dst), k = constant8(b);
  Rgba8 out;
  for (int ch = 0; ch < 3; ++ch) out[ch] = blend_channel8(b.color, ch, s, d, k);
  out[3] = blend_channel8(b.alpha, 3, s, d, k);
  return pack8(out);
}

// Blend modes with a direct RGBA8 formula, chosen once per draw; each equals blend8 for every
// (src, dst) (tests/fast_path_test.cpp checks them exhaustively per channel).
enum class Blend8Mode : uint8_t { Replace, Additive, SrcAlphaOver, General };

inline bool channel_is(const BlendChannel& c, BlendFactor s, BlendFactor d) {
  return c.src == s && c.dst == d && c.equation == BlendEquation::Add;
}

inline Blend8Mode blend8_mode(const BlendState& b) {
  if (channel_is(b.color, BlendFactor::One, BlendFactor::Zero) &&
      channel_is(b.alpha, BlendFactor::One, BlendFactor::Zero))
    return Blend8Mode::Replace;
  if (channel_is(b.color, BlendFactor::One, BlendFactor::One) &&
      channel_is(b.alpha, BlendFactor::One, BlendFactor::One))
    return Blend8Mode::Additive;
  if (channel_is(b.color, BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha) &&
      channel_is(b.alpha, BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha))
    return Blend8Mode::SrcAlphaOver;
  return Blend8Mode::General;
}

// ONE, ONE: div255(255 s + 255 d) = s + d exactly, saturated.
inline uint32_t blend8_additive(uint32_t src, uint32_t dst) {
  uint32_t out = 0;
  for (int ch = 0; ch < 4; ++ch) {
    const uint32_t v = ((src >> (8 * ch)) & 0xFFu) + ((dst >> (8 * ch)) & 0xFFu);
    out |= (v > 255u ? 255u : v) << (8 * ch);
  }
  return out;
}

// SA, MSA: div255(s sa + d (255 - sa)), never above 255.
inline uint32_t blend8_over(uint32_t src, uint32_t dst) {
  const uint32_t sa = src >> 24, msa = 255u - sa;
  uint32_t out = 0;
  for (int ch = 0; ch < 4; ++ch)
    out |= div255(((src >> (8 * ch)) & 0xFFu) * sa + ((dst >> (8 * ch)) & 0xFFu) * msa) << (8 * ch);
  return out;
}

inline bool blend_is_replace(const BlendState& b) {
  return b.color.src == BlendFactor::One && b.color.dst == BlendFactor::Zero &&
         b.color.equation == BlendEquation::Add && b.alpha.src == BlendFactor::One &&
         b.alpha.dst == BlendFactor::Zero && b.alpha.equation == BlendEquation::Add;
}

// ---- blend, RGBA32F ----
using Rgba32f = std::array<float, 4>;

inline float blend_factor32f(BlendFactor f, int ch, const Rgba32f& s, const Rgba32f& d, const Rgba32f& k) {
  switch (f) {
    case BlendFactor::Zero: return 0.0f;
    case BlendFactor::One: return 1.0f;
    case BlendFactor::SrcColor: return s[ch];
    case BlendFactor::OneMinusSrcColor: return 1.0f - s[ch];
    case BlendFactor::DstColor: return d[ch];
    case BlendFactor::OneMinusDstColor: return 1.0f - d[ch];
    case BlendFactor::SrcAlpha: return s[3];
    case BlendFactor::OneMinusSrcAlpha: return 1.0f - s[3];
    case BlendFactor::DstAlpha: return d[3];
    case BlendFactor::OneMinusDstAlpha: return 1.0f - d[3];
    case BlendFactor::DstAlphaTimesOneMinusSrcAlpha: return d[3] * (1.0f - s[3]);
    case BlendFactor::SrcAlphaTimesOneMinusDstAlpha: return s[3] * (1.0f - d[3]);
    case BlendFactor::ConstantColor: return k[ch];
    case BlendFactor::OneMinusConstantColor: return 1.0f - k[ch];
    case BlendFactor::ConstantAlpha: return k[3];
    case BlendFactor::OneMinusConstantAlpha: return 1.0f - k[3];
    case BlendFactor::SrcAlphaSaturate: return ch == 3 ? 1.0f : std::min(s[3], 1.0f - d[3]);
  }
  return 0.0f;
}

inline float blend_channel32f(const BlendChannel& b, int ch, const Rgba32f& s, const Rgba32f& d, const Rgba32f& k) {
  switch (b.equation) {
    case BlendEquation::Min: return std::min(s[ch], d[ch]);
    case BlendEquation::Max: return std::max(s[ch], d[ch]);
    default: break;
  }
  const float ps = s[ch] * blend_factor32f(b.src, ch, s, d, k);
  const float pd = d[ch] * blend_factor32f(b.dst, ch, s, d, k);
  switch (b.equation) {
    case BlendEquation::Add: return ps + pd;
    case BlendEquation::Subtract: return ps - pd;
    case BlendEquation::ReverseSubtract: return pd - ps;
    default: return 0.0f;
  }
}

inline Rgba32f blend32f(const BlendState& b, const Rgba32f& s, const Rgba32f& d) {
  const Rgba32f k = b.constant;
  Rgba32f out;
  for (int ch = 0; ch < 3; ++ch) out[ch] = blend_channel32f(b.color, ch, s, d, k);
  out[3] = blend_channel32f(b.alpha, 3, s, d, k);
  return out;
}

// Write mask for float buffers: channel ch is written iff any bit of byte ch is set.
inline bool channel_written(uint32_t mask, int ch) { return ((mask >> (8 * ch)) & 0xFFu) != 0; }

// ---- accumulation, int16 ----
inline int16_t saturate16(long long v) { return static_cast<int16_t>(std::clamp<long long>(v, -32768, 32767)); }
// llround (half away from zero) without the libm call: t = trunc(x) is exact, and so is
// x - t for |x| < 2^52, so comparing the fraction with 1/2 rounds exactly as llround does.
inline long long round_half_away(double x) {
  if (!(x == x)) return 0;
  if (x > 9.0e18) return static_cast<long long>(9.0e18);
  if (x < -9.0e18) return -static_cast<long long>(9.0e18);
  const auto t = static_cast<long long>(x);
  const double frac = x - static_cast<double>(t);
  if (frac >= 0.5) return t + 1;
  if (frac <= -0.5) return t - 1;
  return t;
}
inline long long accum_fixed(double v) { return round_half_away(v * 32767.0); }

// ACCUMULATE (base = the stored value) or LOAD (base = 0) of an RGBA8 channel c with value v:
// llround(c v 32767 / 255), one rounding of the value computed in double, saturated.
inline int16_t accum16_from8(long long base, uint32_t c, double v) {
  return saturate16(base + round_half_away(static_cast<double>(c) * v * 32767.0 / 255.0));
}
// floor(x + 1/2) of x clamped to [0, 255], x = value * 255 computed in double.
inline uint32_t round_to_byte(double x) {
  if (!(x > 0.0)) return 0;
  if (x >= 255.0) return 255;
  return static_cast<uint32_t>(x + 0.5);
}
// RETURN of an int16 accumulation value a with value v to an RGBA8 channel: a v 255 / 32767,
// rounded to a byte.
inline uint32_t return8_from16(int16_t a, double v) {
  return round_to_byte(static_cast<double>(a) * v * 255.0 / 32767.0);
}
inline float accum_to_float(int16_t q) { return static_cast<float>(q) / 32767.0f; }

}  // namespace onyx
