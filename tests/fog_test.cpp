// The fog unit (raster/fog.hpp): GL's LINEAR, EXP and EXP2 factors against hand-computed values
// (the expected exponentials are decimal constants to 17 digits, which the compiler rounds to
// the nearest float), the clamp to [0, 1], the colour blend and the state's validation.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "framebuffer/error.hpp"
#include "raster/fog.hpp"
#include "tests/support/errors.hpp"

namespace onyx {
namespace {

FogState fog(FogMode m, float start, float end, float density) {
  FogState f;
  f.enabled = true;
  f.mode = m;
  f.start = start;
  f.end = end;
  f.density = density;
  return f;
}

TEST(FogState, GLDefaults) {
  const FogState f;
  EXPECT_FALSE(f.enabled);
  EXPECT_EQ(f.mode, FogMode::Linear);
  EXPECT_EQ(f.start, 0.0f);
  EXPECT_EQ(f.end, 1.0f);
  EXPECT_EQ(f.density, 1.0f);
  EXPECT_EQ(f.color, (std::array<float, 4>{0, 0, 0, 0}));
  EXPECT_NO_THROW(validate(f));
}

TEST(FogFactor, Linear) {
  const FogState d;  // start 0, end 1
  EXPECT_EQ(fog_factor(d, 0.0f), 1.0f);
  EXPECT_EQ(fog_factor(d, 0.25f), 0.75f);
  EXPECT_EQ(fog_factor(d, 1.0f), 0.0f);
  const FogState f = fog(FogMode::Linear, 2.0f, 10.0f, 1.0f);
  EXPECT_EQ(fog_factor(f, 4.0f), 0.75f);  // (10 - 4) / 8
  EXPECT_EQ(fog_factor(f, 6.0f), 0.5f);
  EXPECT_EQ(fog_factor(f, 9.0f), 0.125f);
  // (10 - 5) / 8 = 0.625; (10 - 3) / 8 = 0.875; (10 - 7.5) / 8 = 0.3125.
  EXPECT_EQ(fog_factor(f, 5.0f), 0.625f);
  EXPECT_EQ(fog_factor(f, 3.0f), 0.875f);
  EXPECT_EQ(fog_factor(f, 7.5f), 0.3125f);
  // (3 - 1) / 3 = 2/3: one rounding, of the exact quotient.
  const FogState g = fog(FogMode::Linear, 0.0f, 3.0f, 1.0f);
  EXPECT_EQ(fog_factor(g, 1.0f), static_cast<float>(2.0 / 3.0));  // one rounding of 2/3
  // end < start is legal GL: the factor still follows the formula.
  const FogState r = fog(FogMode::Linear, 10.0f, 2.0f, 1.0f);
  EXPECT_EQ(fog_factor(r, 4.0f), 0.25f);  // (2 - 4) / (2 - 10)
}

TEST(FogFactor, LinearClamps) {
  const FogState f = fog(FogMode::Linear, 2.0f, 10.0f, 1.0f);
  EXPECT_EQ(fog_factor(f, 0.0f), 1.0f);  // 10/8
  EXPECT_EQ(fog_factor(f, -5.0f), 1.0f);
  EXPECT_EQ(fog_factor(f, 12.0f), 0.0f);  // -2/8
  EXPECT_EQ(fog_factor(f, 1e30f), 0.0f);
  EXPECT_EQ(fog_factor(f, std::numeric_limits<float>::infinity()), 0.0f);
  EXPECT_EQ(fog_factor(f, -std::numeric_limits<float>::infinity()), 1.0f);
  EXPECT_EQ(fog_factor(f, std::numeric_limits<float>::quiet_NaN()), 0.0f);  // NaN -> fog colour
}

TEST(FogFactor, LinearDegenerateIsAStep) {
  const FogState f = fog(FogMode::Linear, 3.0f, 3.0f, 1.0f);
  EXPECT_EQ(fog_factor(f, 2.0f), 1.0f);
  EXPECT_EQ(fog_factor(f, 3.0f), 0.0f);
  EXPECT_EQ(fog_factor(f, 4.0f), 0.0f);
}

TEST(FogFactor, Exp) {
  // e^-1 = 0.36787944117144233, e^-2 = 0.13533528323661270, e^-0.5 = 0.60653065971263342,
  // e^-10 = 4.5399929762484854e-05, e^-100 = 3.7200759760208360e-44 (a subnormal float).
  EXPECT_EQ(fog_factor(fog(FogMode::Exp, 0, 1, 0.5f), 2.0f), 0.36787944117144233f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp, 0, 1, 1.0f), 2.0f), 0.13533528323661270f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp, 0, 1, 0.25f), 2.0f), 0.60653065971263342f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp, 0, 1, 2.0f), 5.0f), 4.5399929762484854e-05f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp, 0, 1, 1.0f), 100.0f), 3.7200759760208360e-44f);
  // Clamps: z = 0 and z < 0 give 1, density 0 gives 1, far gives 0.
  EXPECT_EQ(fog_factor(fog(FogMode::Exp, 0, 1, 1.0f), 0.0f), 1.0f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp, 0, 1, 1.0f), -3.0f), 1.0f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp, 0, 1, 0.0f), 50.0f), 1.0f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp, 0, 1, 1.0f), 200.0f), 0.0f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp, 0, 1, 1.0f), std::numeric_limits<float>::infinity()), 0.0f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp, 0, 1, 0.0f), std::numeric_limits<float>::infinity()), 0.0f);  // 0 inf = NaN
}

TEST(FogFactor, Exp2) {
  // e^-((0.5 * 2)^2) = e^-1; e^-((1 * 2)^2) = e^-4 = 0.018315638888734179;
  // e^-((0.25 * 2)^2) = e^-0.25 = 0.77880078307140487; e^-((0.1 * 3)^2) = e^-0.09 (0.1f is not 0.1:
  // (0.1f * 3)^2 = 0.090000002682209030, e^- of it = 0.91393118281987370).
  EXPECT_EQ(fog_factor(fog(FogMode::Exp2, 0, 1, 0.5f), 2.0f), 0.36787944117144233f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp2, 0, 1, 1.0f), 2.0f), 0.018315638888734179f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp2, 0, 1, 0.25f), 2.0f), 0.77880078307140487f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp2, 0, 1, 0.1f), 3.0f), 0.91393118281987370f);
  // The square makes the sign of z irrelevant.
  EXPECT_EQ(fog_factor(fog(FogMode::Exp2, 0, 1, 0.5f), -2.0f), 0.36787944117144233f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp2, 0, 1, 1.0f), 0.0f), 1.0f);
  EXPECT_EQ(fog_factor(fog(FogMode::Exp2, 0, 1, 1.0f), 11.0f), 0.0f);  // e^-121
  EXPECT_EQ(fog_factor(fog(FogMode::Exp2, 0, 1, 1.0f), 1e30f), 0.0f);
}

// The libm-free exponential against the C library's: within 2 double ulps over the range used,
// and monotone.
TEST(FogFactor, ExponentialMatchesLibm) {
  double prev = 0.0;
  for (int i = 0; i <= 110000; ++i) {
    const double x = -110.0 + i * 0.001;
    const double mine = detail::exp_nonpositive(x), ref = std::exp(x);
    EXPECT_LE(std::fabs(mine - ref), 2.0 * (std::nextafter(ref, 2.0) - ref)) << x;
    EXPECT_GE(mine, prev) << x;
    prev = mine;
  }
  EXPECT_EQ(detail::exp_nonpositive(0.0), 1.0);
  EXPECT_EQ(detail::exp_nonpositive(-0.0), 1.0);
  EXPECT_EQ(detail::exp_nonpositive(-111.0), 0.0);
  EXPECT_TRUE(std::isnan(detail::exp_nonpositive(std::numeric_limits<double>::quiet_NaN())));
}

TEST(FogFactor, AlwaysInUnitRange) {
  for (FogMode m : {FogMode::Linear, FogMode::Exp, FogMode::Exp2})
    for (int i = -100; i <= 100; ++i) {
      const float z = static_cast<float>(i) * 0.37f;
      const float f = fog_factor(fog(m, 1.0f, 20.0f, 0.3f), z);
      EXPECT_GE(f, 0.0f);
      EXPECT_LE(f, 1.0f);
    }
}

TEST(ApplyFog, BlendsRgbKeepsAlpha) {
  FogState f;
  f.color = {1.0f, 0.5f, 0.0f, 0.25f};
  const std::array<float, 4> c{0.25f, 0.75f, 1.0f, 0.5f};
  EXPECT_EQ(apply_fog(f, c, 1.0f), c);  // exact: 1 Cf + 0 Cfog
  EXPECT_EQ(apply_fog(f, c, 0.0f), (std::array<float, 4>{1.0f, 0.5f, 0.0f, 0.5f}));
  // f = 1/4: 0.25 Cf + 0.75 Cfog = (0.0625 + 0.75, 0.1875 + 0.375, 0.25 + 0, alpha 0.5).
  EXPECT_EQ(apply_fog(f, c, 0.25f), (std::array<float, 4>{0.8125f, 0.5625f, 0.25f, 0.5f}));
}

// The bits of a sweep over eye distances in the three modes are pinned: g++ and clang++, at any
// optimization level, must give these (DESIGN.md rule 4). The constant is not hand-computed.
TEST(FogFactor, SweepBitsArePinned) {
  uint64_t h = 0xcbf29ce484222325ull;
  const auto add = [&h](float v) {
    uint32_t b;
    std::memcpy(&b, &v, 4);
    for (int k = 0; k < 4; ++k) h = (h ^ ((b >> (8 * k)) & 0xFFu)) * 0x100000001b3ull;
  };
  for (int i = 0; i < 30000; ++i) {
    const FogState f = fog(static_cast<FogMode>(i % 3), 1.0f, 30.0f, 0.07f);
    const float z = static_cast<float>(i) * 0.00377f - 5.0f;
    const float factor = fog_factor(f, z);
    add(factor);
    FogState g = f;
    g.color = {0.9f, 0.8f, 0.7f, 0.6f};
    for (float v : apply_fog(g, {0.2f, 0.4f, 0.6f, 0.8f}, factor)) add(v);
  }
  EXPECT_EQ(h, 0x4dc7cf4cc5cf459bull);
}

std::string error_of(const FogState& f) {
  return test::error_message([&] { validate(f); });
}

TEST(FogValidate, NamesTheField) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  EXPECT_NE(error_of(fog(FogMode::Linear, 2.0f, 2.0f, 1.0f)).find("end equals start"), std::string::npos);
  EXPECT_EQ(error_of(fog(FogMode::Exp, 2.0f, 2.0f, 1.0f)), "");  // start and end unused
  EXPECT_NE(error_of(fog(FogMode::Exp, 0.0f, 1.0f, -0.5f)).find("density (-0.5) is negative"), std::string::npos);
  EXPECT_NE(error_of(fog(FogMode::Linear, nan, 1.0f, 1.0f)).find("start"), std::string::npos);
  EXPECT_NE(error_of(fog(FogMode::Linear, 0.0f, inf, 1.0f)).find("end (inf) is not finite"), std::string::npos);
  EXPECT_NE(error_of(fog(FogMode::Exp2, 0.0f, 1.0f, inf)).find("density"), std::string::npos);
  FogState c;
  c.color[1] = nan;
  EXPECT_NE(error_of(c).find("color.g"), std::string::npos);
  EXPECT_EQ(error_of(fog(FogMode::Linear, 10.0f, 2.0f, 0.0f)), "");
}

}  // namespace
}  // namespace onyx
