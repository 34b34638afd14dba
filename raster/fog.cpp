#include "raster/fog.hpp"

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>

#include "framebuffer/error.hpp"

namespace onyx {

namespace {

std::string num(float v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

void validate(const FogState& fs) {
  auto finite = [](const char* field, float v) {
    if (!std::isfinite(v)) throw Error(std::string("fog: ") + field + " (" + num(v) + ") is not finite");
  };
  finite("start", fs.start);
  finite("end", fs.end);
  finite("density", fs.density);
  static const char* const kColor[4] = {"color.r", "color.g", "color.b", "color.a"};
  for (int ch = 0; ch < 4; ++ch) finite(kColor[ch], fs.color[ch]);
  if (fs.density < 0.0f) throw Error("fog: density (" + num(fs.density) + ") is negative");
  if (fs.mode == FogMode::Linear && fs.end == fs.start)
    throw Error("fog: end equals start (" + num(fs.start) +
                ") in LINEAR mode, so (end - z) / (end - start) is undefined");
}

namespace detail {

double exp_nonpositive(double x) {
  if (x != x) return x;
  if (x >= 0.0) return 1.0;
  if (x < -110.0) return 0.0;
  // k = nearest integer to x / ln2 (x < 0, so truncating x / ln2 - 1/2 rounds it); |k| <= 159.
  const double kd = static_cast<double>(static_cast<int64_t>(x * 1.4426950408889634 - 0.5));
  // fdlibm's split of ln2: ln2_hi has 32 significant bits, so k ln2_hi is exact.
  const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
  const double r = (x - kd * ln2_hi) - kd * ln2_lo;
  // Taylor series of e^r to r^13 (truncation error < 5e-18 for |r| <= 0.35), Horner form.
  double p = 1.0 / 6227020800.0;  // 1/13!
  static const double kInvFact[13] = {
      1.0 / 479001600.0, 1.0 / 39916800.0, 1.0 / 3628800.0, 1.0 / 362880.0, 1.0 / 40320.0, 1.0 / 5040.0, 1.0 / 720.0,
      1.0 / 120.0,       1.0 / 24.0,       1.0 / 6.0,       1.0 / 2.0,      1.0,           1.0};  // 1/12! .. 1/0!
  for (double c : kInvFact) p = p * r + c;
  // 2^k is a normal double for k >= -160: build it from its exponent bits; the product is exact.
  const uint64_t bits = static_cast<uint64_t>(1023 + static_cast<int64_t>(kd)) << 52;
  double scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}

}  // namespace detail

float fog_factor(const FogState& fs, float eye_distance) {
  const double z = eye_distance;
  double f = 0.0;
  switch (fs.mode) {
    case FogMode::Linear: {
      const double e = fs.end, s = fs.start;
      if (e == s) return eye_distance < fs.end ? 1.0f : 0.0f;
      f = (e - z) / (e - s);
      break;
    }
    case FogMode::Exp: f = detail::exp_nonpositive(-(static_cast<double>(fs.density) * z)); break;
    case FogMode::Exp2: {
      const double d = static_cast<double>(fs.density) * z;
      f = detail::exp_nonpositive(-(d * d));
      break;
    }
  }
  if (!(f > 0.0)) return 0.0f;  // also NaN
  if (f > 1.0) return 1.0f;
  return static_cast<float>(f);
}

}  // namespace onyx
