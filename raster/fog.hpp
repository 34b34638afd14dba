// The fog unit of the raster stage: GL's LINEAR, EXP and EXP2 fog factors of the eye distance,
// and the blend towards the fog colour. Pure functions of plain state.
//
// Exact arithmetic (docs/arithmetic.md, "Fog"):
// - The factor is computed in double from the float inputs and rounded to float once, after the
//   clamp to [0, 1] (a NaN factor clamps to 0: the fog colour).
//   LINEAR (end - z) / (end - start); EXP e^(-density z); EXP2 e^(-(density z)^2).
// - e^x is onyx's own (fog.cpp, detail::exp_nonpositive): Cody-Waite reduction x = k ln2 + r,
//   |r| <= ln2 / 2, a degree-13 Taylor polynomial in Horner form, and an exact scale by 2^k, all
//   in IEEE double. It does not depend on the C library, so the bits are the same everywhere;
//   its error is a few double ulps, so the float factor is the nearest float to the true value
//   except within ~1e-15 of a rounding midpoint. x >= 0 gives 1 (the clamp would), x < -110
//   gives 0 (below half the smallest float).
// - apply_fog is float, evaluated as written: C = f Cf + (1 - f) Cfog; f = 1 gives Cf exactly.
//
// The eye distance z is what the geometry stage provides per vertex and the rasterizer
// interpolates (perspective-correct): GL allows the Euclidean eye distance or |z_eye|.
#pragma once

#include <array>
#include <cstdint>

#include "framebuffer/enum_names.hpp"

namespace onyx {

enum class FogMode : uint8_t { Linear, Exp, Exp2 };
inline constexpr EnumName<FogMode> kFogModeNames[]{
    {FogMode::Linear, "linear"}, {FogMode::Exp, "exp"}, {FogMode::Exp2, "exp2"}};
constexpr EnumNames<FogMode> enum_names(FogMode) { return {kFogModeNames}; }

// GL defaults.
struct FogState {
  bool enabled = false;
  FogMode mode = FogMode::Linear;
  float start = 0.0f;
  float end = 1.0f;
  float density = 1.0f;
  std::array<float, 4> color{0.0f, 0.0f, 0.0f, 0.0f};
};

// Throws onyx::Error naming the field: a non-finite start, end, density or colour channel, a
// negative density, or end == start in LINEAR mode. Call it on the state a draw uses (not in each
// setter: setting start, then end, passes through start == end legitimately).
void validate(const FogState& fs);

// The fraction f of the fragment's own colour that survives, in [0, 1]. For the degenerate
// LINEAR state end == start (which validate rejects) f is a step: 1 for z < end, else 0.
float fog_factor(const FogState& fs, float eye_distance);

// RGB = f Cf + (1 - f) Cfog, alpha unchanged.
inline std::array<float, 4> apply_fog(const FogState& fs, const std::array<float, 4>& color, float factor) {
  const float g = 1.0f - factor;
  return {factor * color[0] + g * fs.color[0], factor * color[1] + g * fs.color[1], factor * color[2] + g * fs.color[2],
          color[3]};
}

namespace detail {
// e^x for x <= 0 in double without libm (see the header comment); exposed for tests.
double exp_nonpositive(double x);
}  // namespace detail

}  // namespace onyx
