// The numbers of the buffer formats (docs/arithmetic.md): an RGBA8 channel stores
// floor(v * 255 + 0.5) of v clamped to [0, 1]; a fixed N-bit depth stores floor(z * (2^N - 1) + 0.5)
// of z clamped to [0, 1], a float32 depth the nearest float. Vocabulary of the API (buffers read
// back are in these units), used by the units themselves.
#pragma once

#include <cstdint>
#include <cstring>

#include "framebuffer/enums.hpp"

namespace onyx {

// floor(v * 255 + 0.5) of v clamped to [0, 1], evaluated in double: exact for every float v
// (in float, v * 255 rounds up to n + 1/2 just below some midpoints). Truncation equals floor
// for the non-negative argument, and needs no libm call.
inline uint8_t unorm8(float v) {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 255;
  return static_cast<uint8_t>(static_cast<int>(static_cast<double>(v) * 255.0 + 0.5));
}

// Depth quantization with the per-format constant hoisted (the hot form). Truncation equals
// floor here because z * maxv + 0.5 >= 0.
struct DepthQuantizer {
  bool is_float = false;
  double maxv = 0.0;
  explicit DepthQuantizer(DepthFormat f)
      : is_float(f == DepthFormat::Float32), maxv(static_cast<double>((uint64_t{1} << depth_bits(f)) - 1)) {}
  uint32_t operator()(double z) const {
    if (!(z > 0.0)) z = 0.0;  // also maps NaN and -0 to +0
    if (z > 1.0) z = 1.0;
    if (is_float) {
      const float v = static_cast<float>(z);
      uint32_t bits;
      std::memcpy(&bits, &v, 4);
      return bits;
    }
    return static_cast<uint32_t>(static_cast<uint64_t>(z * maxv + 0.5));
  }
};

inline uint32_t quantize_depth(double z, DepthFormat f) { return DepthQuantizer(f)(z); }

inline double depth_to_unit(uint32_t q, DepthFormat f) {
  if (f == DepthFormat::Float32) {
    float v;
    std::memcpy(&v, &q, 4);
    return v;
  }
  const int n = depth_bits(f);
  return static_cast<double>(q) / static_cast<double>((uint64_t{1} << n) - 1);
}

}  // namespace onyx
