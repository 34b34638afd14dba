// The lighting unit (raster/lighting.hpp): hand-computed cases, an independent long double
// evaluation of the GL lighting equation over many random lights, materials, positions and
// normals (the unit, quantized to RGBA8, must be within 1 LSB of it per channel), the
// transform helpers, validation errors, and a golden hash that g++ and clang++ builds must
// both produce (DESIGN.md rule 4).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "framebuffer/error.hpp"
#include "raster/lighting.hpp"

namespace onyx {
namespace {

using glm::vec3;
using glm::vec4;

constexpr double kPi = 3.14159265358979323846;

// ---- random numbers: raw mt19937 bits only (the <random> distributions are
// implementation-defined), turned into floats exactly ----

float unit(std::mt19937& g) { return static_cast<float>(g() >> 8) * (1.0f / 16777216.0f); }  // [0, 1)
float uni(std::mt19937& g, float lo, float hi) { return lo + (hi - lo) * unit(g); }
int uni_int(std::mt19937& g, int n) { return static_cast<int>(g() % static_cast<uint32_t>(n)); }
// Braced initializers evaluate in order (function arguments do not): the same numbers land in
// the same places with any compiler.
vec3 uni3(std::mt19937& g, float lo, float hi) { return vec3{uni(g, lo, hi), uni(g, lo, hi), uni(g, lo, hi)}; }
vec4 color(std::mt19937& g, float hi) { return vec4{uni(g, 0, hi), uni(g, 0, hi), uni(g, 0, hi), unit(g)}; }

// A state with nothing lit: black materials, no global ambient, no light enabled.
LightingState dark_state() {
  LightingState s;
  s.enabled = true;
  s.global_ambient = vec4(0, 0, 0, 1);
  for (Material* m : {&s.front, &s.back}) {
    m->emission = vec4(0, 0, 0, 1);
    m->ambient = vec4(0, 0, 0, 1);
    m->diffuse = vec4(0, 0, 0, 1);
    m->specular = vec4(0, 0, 0, 1);
    m->shininess = 0;
  }
  for (LightSource& l : s.lights) l = LightSource{};
  return s;
}

// A white light enabled at lights[0].
LightSource& white_light(LightingState& s, const vec4& position) {
  LightSource& l = s.lights[0];
  l.enabled = true;
  l.position = position;
  l.diffuse = vec4(1);
  l.specular = vec4(1);
  l.ambient = vec4(0, 0, 0, 1);
  return l;
}

// =============================================================================================
// The independent reference: the GL 1.5 (2.14.1) equation in long double, written directly.
// =============================================================================================

using LD = long double;
struct D3 {
  LD x, y, z;
};
D3 d3(const vec3& v) { return {v.x, v.y, v.z}; }
D3 operator+(D3 a, D3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
D3 operator-(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 operator*(LD s, D3 a) { return {s * a.x, s * a.y, s * a.z}; }
LD dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
LD length(D3 a) { return std::sqrt(dot(a, a)); }
D3 normalize(D3 a) {
  const LD l = length(a);
  return l > 0 ? (1 / l) * a : D3{0, 0, 0};
}

struct RefResult {
  std::array<LD, 4> rgba{};
  // The input lies within reach of a discontinuity of the equation (N.L = 0 gates the
  // specular term, the spot cone edge, pow(x, s) with s < 2 near x = 0, H undefined): float
  // and long double may fall on different sides, so the sample proves nothing.
  bool near_discontinuity = false;
};

RefResult reference(const LightingState& s, const vec3& pos, const vec3& normal, bool back_face) {
  RefResult out;
  const bool back = back_face && s.two_sided;
  const Material& m = back ? s.back : s.front;
  const D3 n = normalize(back ? D3{-LD(normal.x), -LD(normal.y), -LD(normal.z)} : d3(normal));
  const D3 p = d3(pos);
  const D3 v = s.local_viewer ? normalize(LD(-1) * p) : D3{0, 0, 1};
  LD shin = m.shininess;
  if (shin > s.max_shininess) shin = s.max_shininess;

  std::array<LD, 3> c;
  for (int k = 0; k < 3; ++k) c[k] = LD(m.emission[k]) + LD(s.global_ambient[k]) * LD(m.ambient[k]);
  for (const LightSource& light : s.lights) {
    if (!light.enabled) continue;
    D3 l;
    LD att = 1;
    if (light.position.w == 0) {
      l = normalize(d3(vec3(light.position)));
    } else {
      const LD w = light.position.w;
      const D3 lp{light.position.x / w, light.position.y / w, light.position.z / w};
      const LD d = length(lp - p);
      l = normalize(lp - p);
      att = 1 / (LD(light.constant_attenuation) + LD(light.linear_attenuation) * d +
                 LD(light.quadratic_attenuation) * d * d);
    }
    LD spot = 1;
    if (light.spot_cutoff != 180) {
      const LD cd = -dot(l, normalize(d3(light.spot_direction)));
      const LD cc = std::cos(LD(light.spot_cutoff) * 3.14159265358979323846264338327950288L / 180);
      if (std::fabs(cd - cc) < 1e-4L) out.near_discontinuity = true;
      spot = cd >= cc ? std::pow(std::max(cd, LD(0)), LD(light.spot_exponent)) : 0;
    }
    const LD ndotl = dot(n, l);
    if (std::fabs(ndotl) < 1e-4L) out.near_discontinuity = true;
    LD spec = 0;
    if (ndotl > 0) {
      LD sd;
      if (s.specular_model == SpecularModel::Phong) {
        const D3 r = 2 * ndotl * n - l;  // reflect(-L, N)
        sd = dot(r, v);
      } else {
        if (length(l + v) < 1e-3L) out.near_discontinuity = true;
        sd = dot(n, normalize(l + v));
      }
      if (shin > 0 && shin < 2 && std::fabs(sd) < 1e-3L) out.near_discontinuity = true;
      spec = std::pow(std::max(sd, LD(0)), shin);
    }
    for (int k = 0; k < 3; ++k)
      c[k] +=
          att * spot *
          (LD(m.ambient[k]) * LD(light.ambient[k]) + std::max(ndotl, LD(0)) * LD(m.diffuse[k]) * LD(light.diffuse[k]) +
           spec * LD(m.specular[k]) * LD(light.specular[k]));
  }
  auto clamp01 = [](LD x) { return x < 0 ? LD(0) : x > 1 ? LD(1) : x; };
  for (int k = 0; k < 3; ++k) out.rgba[k] = clamp01(c[k]);
  out.rgba[3] = clamp01(m.diffuse.a);
  return out;
}

int q8(LD v) { return static_cast<int>(std::floor(v * 255 + LD(0.5))); }

// =============================================================================================
// Defaults
// =============================================================================================

TEST(LightingDefaults, MatchGL) {
  const LightingState s;
  EXPECT_FALSE(s.enabled);
  EXPECT_EQ(s.global_ambient, vec4(0.2f, 0.2f, 0.2f, 1.0f));
  EXPECT_FALSE(s.local_viewer);
  EXPECT_FALSE(s.two_sided);
  EXPECT_EQ(s.specular_model, SpecularModel::Blinn);
  EXPECT_EQ(s.max_shininess, 128.0f);
  EXPECT_FALSE(s.per_pixel);
  for (const Material* m : {&s.front, &s.back}) {
    EXPECT_EQ(m->emission, vec4(0, 0, 0, 1));
    EXPECT_EQ(m->ambient, vec4(0.2f, 0.2f, 0.2f, 1.0f));
    EXPECT_EQ(m->diffuse, vec4(0.8f, 0.8f, 0.8f, 1.0f));
    EXPECT_EQ(m->specular, vec4(0, 0, 0, 1));
    EXPECT_EQ(m->shininess, 0.0f);
  }
  for (int i = 0; i < kMaxLights; ++i) {
    const LightSource& l = s.lights[i];
    EXPECT_FALSE(l.enabled);
    EXPECT_EQ(l.position, vec4(0, 0, 1, 0));
    EXPECT_EQ(l.ambient, vec4(0, 0, 0, 1));
    EXPECT_EQ(l.diffuse, i == 0 ? vec4(1) : vec4(0, 0, 0, 1));
    EXPECT_EQ(l.specular, i == 0 ? vec4(1) : vec4(0, 0, 0, 1));
    EXPECT_EQ(l.spot_direction, vec3(0, 0, -1));
    EXPECT_EQ(l.spot_exponent, 0.0f);
    EXPECT_EQ(l.spot_cutoff, 180.0f);
    EXPECT_EQ(l.constant_attenuation, 1.0f);
    EXPECT_EQ(l.linear_attenuation, 0.0f);
    EXPECT_EQ(l.quadratic_attenuation, 0.0f);
  }
  EXPECT_NO_THROW(validate(s));
}

// GL's default state with light 0 on, facing the light: 0.2 * 0.2 + 0.8 * 1 = 0.84.
TEST(LightingDefaults, DefaultLightZeroOnDefaultMaterial) {
  LightingState s;
  s.enabled = true;
  s.lights[0].enabled = true;
  const vec4 c = light_vertex(s, vec3(0, 0, -5), vec3(0, 0, 1), false);
  EXPECT_FLOAT_EQ(c.r, 0.84f);
  EXPECT_FLOAT_EQ(c.g, 0.84f);
  EXPECT_FLOAT_EQ(c.b, 0.84f);
  EXPECT_EQ(c.a, 1.0f);
}

// =============================================================================================
// Hand-computed cases
// =============================================================================================

TEST(Lighting, DirectionalStraightOnIsDiffuseOnly) {
  LightingState s = dark_state();
  white_light(s, vec4(0, 0, 1, 0));
  s.front.diffuse = vec4(0.5f, 0.25f, 0.75f, 0.375f);
  // Exact: N = L = (0, 0, 1), N.L = 1, no specular material, no ambient.
  EXPECT_EQ(light_vertex(s, vec3(3, -2, -7), vec3(0, 0, 1), false), vec4(0.5f, 0.25f, 0.75f, 0.375f));
  // The light's position is a direction: its length does not matter.
  s.lights[0].position = vec4(0, 0, 8, 0);
  EXPECT_EQ(light_vertex(s, vec3(3, -2, -7), vec3(0, 0, 1), false), vec4(0.5f, 0.25f, 0.75f, 0.375f));
  // Facing away: nothing.
  EXPECT_EQ(light_vertex(s, vec3(3, -2, -7), vec3(0, 0, -1), false), vec4(0, 0, 0, 0.375f));
}

TEST(Lighting, DiffuseFollowsTheCosine) {
  LightingState s = dark_state();
  white_light(s, vec4(0, 0, 1, 0));
  s.front.diffuse = vec4(1);
  // Normal at 60 degrees from L: N.L = 0.5.
  const vec4 c = light_vertex(s, vec3(0, 0, -1), vec3(std::sqrt(3.0f), 0, 1), false);
  EXPECT_NEAR(c.r, 0.5f, 1e-6f);
  EXPECT_NEAR(c.g, 0.5f, 1e-6f);
  EXPECT_NEAR(c.b, 0.5f, 1e-6f);
}

TEST(Lighting, EmissionAndAmbientTerms) {
  LightingState s = dark_state();
  s.global_ambient = vec4(0.5f, 0.25f, 1.0f, 1.0f);
  s.front.emission = vec4(0.125f, 0, 0, 1);
  s.front.ambient = vec4(0.5f, 0.5f, 0.5f, 1);
  LightSource& l = white_light(s, vec4(0, 0, 1, 0));
  l.diffuse = vec4(0, 0, 0, 1);
  l.specular = vec4(0, 0, 0, 1);
  l.ambient = vec4(0.25f, 0.25f, 0.25f, 1);
  // emission + global * ambient + La * ambient, all exact; the light's ambient counts even
  // when the vertex faces away from it.
  const vec4 expect(0.125f + 0.25f + 0.125f, 0.125f + 0.125f, 0.5f + 0.125f, 1.0f);
  EXPECT_EQ(light_vertex(s, vec3(0, 0, -1), vec3(0, 0, -1), false), expect);
}

// N = (0, 0, 1), infinite viewer V = (0, 0, 1), L at 45 degrees. Phong: R at -45 degrees,
// R.V = cos 45. Blinn: H at 22.5 degrees, N.H = cos 22.5.
TEST(Lighting, PhongAndBlinnHandComputed) {
  LightingState s = dark_state();
  white_light(s, vec4(1, 0, 1, 0));
  s.front.specular = vec4(1, 1, 1, 1);
  const double c45 = std::cos(kPi / 4), c225 = std::cos(kPi / 8);
  for (float shin : {1.0f, 2.0f, 10.0f}) {
    s.front.shininess = shin;
    s.specular_model = SpecularModel::Phong;
    EXPECT_NEAR(light_vertex(s, vec3(0, 0, -1), vec3(0, 0, 1), false).r, std::pow(c45, shin), 1e-6) << shin;
    s.specular_model = SpecularModel::Blinn;
    EXPECT_NEAR(light_vertex(s, vec3(0, 0, -1), vec3(0, 0, 1), false).r, std::pow(c225, shin), 1e-6) << shin;
  }
  // Mirror direction: both give 1.
  s.lights[0].position = vec4(0, 0, 1, 0);
  s.front.shininess = 50;
  for (SpecularModel sm : {SpecularModel::Phong, SpecularModel::Blinn}) {
    s.specular_model = sm;
    EXPECT_EQ(light_vertex(s, vec3(0, 0, -1), vec3(0, 0, 1), false).r, 1.0f);
  }
}

// A local viewer sees the highlight from where it is: V = normalize(-p).
TEST(Lighting, LocalViewer) {
  LightingState s = dark_state();
  white_light(s, vec4(0, 0, 1, 0));
  s.front.specular = vec4(1);
  s.front.shininess = 1;
  s.specular_model = SpecularModel::Phong;
  // R = (0, 0, 1); the vertex at (1, 0, -1): V = (-1, 0, 1) / sqrt 2, R.V = cos 45.
  s.local_viewer = false;
  EXPECT_EQ(light_vertex(s, vec3(1, 0, -1), vec3(0, 0, 1), false).r, 1.0f);
  s.local_viewer = true;
  EXPECT_NEAR(light_vertex(s, vec3(1, 0, -1), vec3(0, 0, 1), false).r, std::cos(kPi / 4), 1e-6);
}

// No specular highlight on a face turned from the light, even if R.V or N.H is positive.
TEST(Lighting, SpecularNeedsNDotLPositive) {
  LightingState s = dark_state();
  white_light(s, vec4(0, 0, -1, 0));  // behind the surface
  s.front.specular = vec4(1);
  s.front.shininess = 0;  // pow(x, 0) = 1 whenever lit
  for (SpecularModel sm : {SpecularModel::Phong, SpecularModel::Blinn}) {
    s.specular_model = sm;
    EXPECT_EQ(light_vertex(s, vec3(0, 0, -1), vec3(0, 1, 1), false).r, 0.0f);
    EXPECT_EQ(light_vertex(s, vec3(0, 0, -1), vec3(0, 1, -1), false).r, 1.0f);
  }
}

// A spot at the origin pointing down -z with a 30 degree cutoff; vertices on the plane z = -5
// at 29 and 31 degrees off the axis, normals towards the light.
TEST(Lighting, SpotJustInsideAndOutsideTheCutoff) {
  LightingState s = dark_state();
  LightSource& l = white_light(s, vec4(0, 0, 0, 1));
  l.spot_direction = vec3(0, 0, -3);  // normalized when used
  l.spot_cutoff = 30;
  s.front.diffuse = vec4(1);
  auto at = [&](double degrees) {
    const vec3 p(static_cast<float>(5 * std::tan(degrees * kPi / 180)), 0, -5);
    return light_vertex(s, p, -p, false);  // N = L: diffuse 1 inside the cone
  };
  EXPECT_NEAR(at(29).r, 1.0f, 1e-6f);
  EXPECT_EQ(at(31).r, 0.0f);
  EXPECT_NEAR(at(29.9).r, 1.0f, 1e-6f);
  EXPECT_EQ(at(30.1).r, 0.0f);
  // The exponent: inside the cone the factor is cos^e of the angle off the axis.
  l.spot_exponent = 4;
  EXPECT_NEAR(at(20).r, std::pow(std::cos(20 * kPi / 180), 4), 1e-6);
  EXPECT_EQ(at(31).r, 0.0f);
  // cutoff 180 is no spot at all: light everywhere, also behind.
  l.spot_cutoff = 180;
  EXPECT_NEAR(at(80).r, 1.0f, 1e-6f);
  EXPECT_EQ(light_vertex(s, vec3(0, 0, 5), vec3(0, 0, -1), false).r, 1.0f);
}

TEST(Lighting, AttenuationAtDistanceTwo) {
  LightingState s = dark_state();
  LightSource& l = white_light(s, vec4(0, 0, 2, 1));  // 2 above the vertex at the origin
  s.front.diffuse = vec4(1);
  auto r = [&] { return light_vertex(s, vec3(0), vec3(0, 0, 1), false).r; };
  l.constant_attenuation = 0;
  l.quadratic_attenuation = 1;
  EXPECT_EQ(r(), 0.25f);  // 1 / d^2, exact
  l.quadratic_attenuation = 0;
  l.linear_attenuation = 1;
  EXPECT_EQ(r(), 0.5f);  // 1 / d
  l.linear_attenuation = 0;
  l.constant_attenuation = 4;
  EXPECT_EQ(r(), 0.25f);  // 1 / kc
  l.constant_attenuation = 1;
  l.linear_attenuation = 0.5f;
  l.quadratic_attenuation = 0.25f;
  EXPECT_EQ(r(), 1.0f / 3.0f);  // 1 / (1 + 1 + 1)
  // The homogeneous position (0, 0, 4, 2) is the same point.
  l.position = vec4(0, 0, 4, 2);
  EXPECT_EQ(r(), 1.0f / 3.0f);
  // Directional lights are not attenuated.
  l.position = vec4(0, 0, 2, 0);
  EXPECT_EQ(r(), 1.0f);
}

TEST(Lighting, ShininessIsCapped) {
  LightingState s = dark_state();
  white_light(s, vec4(1, 0, 1, 0));
  s.front.specular = vec4(1);
  s.front.shininess = 128;
  const vec4 at_cap = light_vertex(s, vec3(0, 0, -1), vec3(0.1f, 0, 1), false);
  s.front.shininess = 1000;
  EXPECT_EQ(light_vertex(s, vec3(0, 0, -1), vec3(0.1f, 0, 1), false), at_cap);
  s.max_shininess = 10;
  const vec4 capped = light_vertex(s, vec3(0, 0, -1), vec3(0.1f, 0, 1), false);
  s.front.shininess = 10;
  EXPECT_EQ(light_vertex(s, vec3(0, 0, -1), vec3(0.1f, 0, 1), false), capped);
  EXPECT_NE(capped, at_cap);
}

TEST(Lighting, TwoSidedBackFaces) {
  LightingState s = dark_state();
  white_light(s, vec4(0, 0, 1, 0));
  s.front.diffuse = vec4(1, 0, 0, 0.5f);
  s.back.diffuse = vec4(0, 1, 0, 0.25f);
  const vec3 p(0, 0, -1), away(0, 0, -1);  // a normal facing away from the light and viewer
  // One-sided: the front material and N as given, whatever the facing.
  EXPECT_EQ(light_vertex(s, p, away, false), vec4(0, 0, 0, 0.5f));
  EXPECT_EQ(light_vertex(s, p, away, true), vec4(0, 0, 0, 0.5f));
  // Two-sided: a back face uses the back material and -N.
  s.two_sided = true;
  EXPECT_EQ(light_vertex(s, p, away, true), vec4(0, 1, 0, 0.25f));
  EXPECT_EQ(light_vertex(s, p, away, false), vec4(0, 0, 0, 0.5f));
  EXPECT_EQ(light_vertex(s, p, -away, false), vec4(1, 0, 0, 0.5f));
}

TEST(Lighting, ZeroNormalGetsNoDiffuseOrSpecular) {
  LightingState s = dark_state();
  LightSource& l = white_light(s, vec4(0, 0, 1, 0));
  l.ambient = vec4(0.25f, 0.25f, 0.25f, 1);
  s.front.ambient = vec4(1);
  s.front.diffuse = vec4(1);
  s.front.specular = vec4(1);
  s.front.shininess = 0;  // would give specular 1 for any lit vertex
  for (SpecularModel sm : {SpecularModel::Phong, SpecularModel::Blinn}) {
    s.specular_model = sm;
    EXPECT_EQ(light_vertex(s, vec3(0, 0, -1), vec3(0), false), vec4(0.25f, 0.25f, 0.25f, 1));
  }
}

TEST(Lighting, NormalLengthDoesNotMatter) {
  std::mt19937 g(7);
  LightingState s = dark_state();
  LightSource& l = white_light(s, vec4(0, 2, 1, 1));
  l.ambient = vec4(0.1f, 0.1f, 0.1f, 1);
  s.front.diffuse = vec4(0.7f, 0.5f, 0.3f, 1);
  s.front.specular = vec4(0.5f);
  s.front.shininess = 20;
  s.local_viewer = true;
  for (int i = 0; i < 200; ++i) {
    const vec3 p{uni(g, -2, 2), uni(g, -2, 2), uni(g, -6, -2)};
    const vec3 n = uni3(g, -1, 1);
    const vec4 c = light_vertex(s, p, n, false);
    // Scaling by a power of two leaves the normalized normal's bits unchanged.
    EXPECT_EQ(light_vertex(s, p, 4.0f * n, false), c);
    EXPECT_EQ(light_vertex(s, p, 0.0078125f * n, false), c);
    // Any other length: the same colour to within float rounding.
    const vec4 c3 = light_vertex(s, p, 3.0f * n, false);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c3[k], c[k], 1e-5f);
  }
  // A normal too long to square in float still works.
  EXPECT_EQ(light_vertex(s, vec3(0, 0, -1), vec3(0, 0, 1e30f), false),
            light_vertex(s, vec3(0, 0, -1), vec3(0, 0, 1), false));
}

TEST(Lighting, AlphaIsTheDiffuseAlpha) {
  LightingState s;
  s.front.diffuse.a = 0.625f;
  s.front.emission.a = 0.0f;
  s.front.ambient.a = 0.0f;
  s.lights[0].enabled = true;
  EXPECT_EQ(light_vertex(s, vec3(0, 0, -1), vec3(0, 0, 1), false).a, 0.625f);
  s.front.diffuse.a = 3.0f;
  EXPECT_EQ(light_vertex(s, vec3(0, 0, -1), vec3(0, 0, 1), false).a, 1.0f);
}

TEST(Lighting, ResultIsClamped) {
  LightingState s = dark_state();
  s.front.emission = vec4(2.0f, -1.0f, 0.5f, 1);
  EXPECT_EQ(light_vertex(s, vec3(0, 0, -1), vec3(0, 0, 1), false), vec4(1, 0, 0.5f, 1));
}

TEST(Lighting, DisabledLightsAndThePerPixelFlagChangeNothing) {
  std::mt19937 g(11);
  LightingState s;
  s.lights[0].enabled = true;
  s.front.specular = vec4(0.5f);
  s.front.shininess = 16;
  const vec3 p(0.5f, 0.25f, -3), n(0.2f, 0.1f, 1);
  const vec4 c = light_vertex(s, p, n, false);
  for (int i = 1; i < kMaxLights; ++i) {
    s.lights[i].diffuse = color(g, 1);
    s.lights[i].ambient = color(g, 1);
    s.lights[i].position = vec4(uni3(g, -3, 3), 1);
  }
  EXPECT_EQ(light_vertex(s, p, n, false), c);
  s.per_pixel = true;
  EXPECT_EQ(light_vertex(s, p, n, false), c);
  // The enable is the caller's: the equation is evaluated either way.
  s.enabled = false;
  EXPECT_EQ(light_vertex(s, p, n, false), c);
}

// =============================================================================================
// Against the long double reference, random states
// =============================================================================================

LightSource random_light(std::mt19937& g) {
  LightSource l;
  l.enabled = uni_int(g, 5) != 0;
  l.ambient = color(g, 0.15f);
  l.diffuse = color(g, 0.6f);
  l.specular = color(g, 0.6f);
  const int kind = uni_int(g, 3);  // 0 directional, 1 point, 2 spot
  if (kind == 0) {
    l.position = vec4(uni3(g, -1, 1), 0.0f);
    if (uni_int(g, 3) == 0) l.position.z = std::fabs(l.position.z) + 0.5f;  // often in front
  } else {
    const vec3 at{uni(g, -4, 4), uni(g, -4, 4), uni(g, -6, 2)};
    const float w = uni_int(g, 4) == 0 ? uni(g, 0.25f, 4.0f) : 1.0f;
    l.position = vec4(w * at, w);
    if (uni_int(g, 2) == 0) l.constant_attenuation = uni(g, 0.25f, 2.0f);
    if (uni_int(g, 2) == 0) l.linear_attenuation = uni(g, 0.0f, 0.5f);
    if (uni_int(g, 2) == 0) l.quadratic_attenuation = uni(g, 0.0f, 0.25f);
    if (kind == 2) {
      // Aim at the region where the vertices are, give or take.
      const vec3 target{uni(g, -2, 2), uni(g, -2, 2), uni(g, -6, -2)};
      l.spot_direction = (target - at) * uni(g, 0.5f, 3.0f);
      l.spot_cutoff = uni_int(g, 8) == 0 ? 90.0f : uni(g, 5.0f, 90.0f);
      l.spot_exponent = uni_int(g, 4) == 0 ? 0.0f : uni(g, 0.0f, 128.0f);
    }
  }
  return l;
}

Material random_material(std::mt19937& g) {
  Material m;
  m.emission = color(g, 0.1f);
  m.ambient = color(g, 1.0f);
  m.diffuse = color(g, 1.0f);
  m.specular = color(g, 1.0f);
  const int k = uni_int(g, 6);
  m.shininess = k == 0 ? 0.0f : k == 1 ? uni(g, 0.0f, 2.0f) : uni(g, 0.0f, 200.0f);  // past the cap
  return m;
}

LightingState random_state(std::mt19937& g) {
  LightingState s;
  s.enabled = true;
  const int nlights = 1 + uni_int(g, kMaxLights);
  for (int i = 0; i < kMaxLights; ++i) {
    s.lights[i] = random_light(g);
    if (i >= nlights) s.lights[i].enabled = false;
  }
  s.global_ambient = color(g, 0.2f);
  s.local_viewer = uni_int(g, 2) == 0;
  s.two_sided = uni_int(g, 2) == 0;
  s.specular_model = uni_int(g, 2) == 0 ? SpecularModel::Phong : SpecularModel::Blinn;
  s.front = random_material(g);
  s.back = random_material(g);
  if (uni_int(g, 4) == 0) s.max_shininess = uni(g, 1.0f, 128.0f);
  return s;
}

TEST(LightingReference, RandomStatesWithinOneLsb) {
  std::mt19937 g(20240611);
  constexpr int kStates = 2000, kVertices = 25;
  int samples = 0, skipped = 0, interior = 0, specular_seen = 0;
  int max_diff = 0;
  for (int si = 0; si < kStates; ++si) {
    const LightingState s = random_state(g);
    ASSERT_NO_THROW(validate(s));
    for (int vi = 0; vi < kVertices; ++vi) {
      const vec3 p{uni(g, -2, 2), uni(g, -2, 2), uni(g, -6, -2)};
      vec3 n = uni3(g, -1, 1) * (uni_int(g, 2) == 0 ? 1.0f : uni(g, 0.05f, 20.0f));
      if (uni_int(g, 3) == 0) n.z = std::fabs(n.z) + 0.25f;  // towards the viewer, often
      const bool back_face = uni_int(g, 2) == 0;
      const RefResult ref = reference(s, p, n, back_face);
      if (ref.near_discontinuity) {
        ++skipped;
        continue;
      }
      ++samples;
      const vec4 got = light_vertex(s, p, n, back_face);
      for (int k = 0; k < 4; ++k) {
        const int want = q8(ref.rgba[k]), have = q8(got[k]);
        const int diff = std::abs(want - have);
        max_diff = std::max(max_diff, diff);
        if (k < 3 && want > 0 && want < 255) ++interior;
        ASSERT_LE(diff, 1) << "state " << si << " vertex " << vi << " channel " << k << ": got " << got[k]
                           << ", reference " << static_cast<double>(ref.rgba[k]);
      }
      // Did the specular term matter here? Recompute with a black specular material.
      LightingState dull = s;
      dull.front.specular = dull.back.specular = vec4(0, 0, 0, 1);
      if (light_vertex(dull, p, n, back_face) != got) ++specular_seen;
    }
  }
  // The samples cover the equation: few skipped, most channels unsaturated, specular active.
  EXPECT_LT(skipped, samples / 50);
  EXPECT_GT(interior, samples * 3 / 2);
  EXPECT_GT(specular_seen, samples / 4);
  RecordProperty("samples", samples);
  RecordProperty("max_lsb_diff", max_diff);
}

// One feature at a time, so that a failure says which part of the equation is wrong.
TEST(LightingReference, EachFeatureAlone) {
  std::mt19937 g(99);
  struct Variant {
    const char* name;
    int kind;  // light kind forced: 0 directional, 1 point, 2 spot
    SpecularModel model;
    bool local_viewer, two_sided, back_face;
  };
  const Variant variants[] = {
      {"directional blinn infinite", 0, SpecularModel::Blinn, false, false, false},
      {"directional phong infinite", 0, SpecularModel::Phong, false, false, false},
      {"directional blinn local", 0, SpecularModel::Blinn, true, false, false},
      {"directional phong local", 0, SpecularModel::Phong, true, false, false},
      {"point blinn local", 1, SpecularModel::Blinn, true, false, false},
      {"point phong infinite", 1, SpecularModel::Phong, false, false, false},
      {"spot blinn local", 2, SpecularModel::Blinn, true, false, false},
      {"spot phong local", 2, SpecularModel::Phong, true, false, false},
      {"two-sided back face", 1, SpecularModel::Blinn, true, true, true},
      {"one-sided back face", 1, SpecularModel::Phong, true, false, true},
  };
  for (const Variant& var : variants) {
    int samples = 0;
    for (int si = 0; si < 300; ++si) {
      LightingState s = random_state(g);
      for (LightSource& l : s.lights) {
        // Redraw until the light has the wanted kind.
        while (!((var.kind == 0 && l.position.w == 0) || (var.kind == 1 && l.position.w != 0 && l.spot_cutoff == 180) ||
                 (var.kind == 2 && l.spot_cutoff != 180)))
          l = random_light(g);
      }
      s.specular_model = var.model;
      s.local_viewer = var.local_viewer;
      s.two_sided = var.two_sided;
      for (int vi = 0; vi < 10; ++vi) {
        const vec3 p{uni(g, -2, 2), uni(g, -2, 2), uni(g, -6, -2)};
        const vec3 n = uni3(g, -1, 1);
        const RefResult ref = reference(s, p, n, var.back_face);
        if (ref.near_discontinuity) continue;
        ++samples;
        const vec4 got = light_vertex(s, p, n, var.back_face);
        for (int k = 0; k < 4; ++k)
          ASSERT_LE(std::abs(q8(ref.rgba[k]) - q8(got[k])), 1)
              << var.name << ": state " << si << " vertex " << vi << " channel " << k;
      }
    }
    EXPECT_GT(samples, 2500) << var.name;
  }
}

// =============================================================================================
// Golden hash: g++ and clang++ must agree (DESIGN.md rule 4)
// =============================================================================================

uint64_t fnv1a64(const void* data, size_t n, uint64_t h = 1469598103934665603ull) {
  const auto* b = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

// The float bits of light_vertex over a fixed set of random inputs. The value depends on the
// arithmetic order of lighting.cpp and on glibc's powf and cos (which g++ and clang++ builds
// both call); if a deliberate change of the equation changes it, recompute it.
TEST(LightingReference, GoldenHash) {
  std::mt19937 g(4242);
  uint64_t h = 1469598103934665603ull;
  for (int si = 0; si < 200; ++si) {
    const LightingState s = random_state(g);
    for (int vi = 0; vi < 20; ++vi) {
      const vec3 p{uni(g, -2, 2), uni(g, -2, 2), uni(g, -6, -2)};
      const vec3 n = uni3(g, -1, 1);
      const bool back_face = uni_int(g, 2) == 0;
      const vec4 c = light_vertex(s, p, n, back_face);
      float f[4] = {c.r, c.g, c.b, c.a};
      h = fnv1a64(f, sizeof f, h);
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  EXPECT_EQ(std::string(hex), "9bc71b1479a2680b");
}

// =============================================================================================
// Transform helpers
// =============================================================================================

TEST(LightingTransform, LightPositionToEye) {
  const glm::mat4 mv = glm::rotate(glm::translate(glm::mat4(1), vec3(1, 2, 3)), 0.5f, vec3(0, 1, 0));
  const vec4 point = light_position_to_eye(mv, vec4(0, 0, 0, 1));
  EXPECT_EQ(point, vec4(1, 2, 3, 1));  // the origin goes where the translation puts it
  // A direction (w = 0) is not translated, only rotated.
  const vec4 dir = light_position_to_eye(mv, vec4(0, 0, 1, 0));
  EXPECT_NEAR(dir.x, std::sin(0.5f), 1e-6f);
  EXPECT_EQ(dir.y, 0.0f);
  EXPECT_NEAR(dir.z, std::cos(0.5f), 1e-6f);
  EXPECT_EQ(dir.w, 0.0f);
  std::mt19937 g(5);
  for (int i = 0; i < 100; ++i) {
    glm::mat4 m;
    for (int c = 0; c < 4; ++c) m[c] = vec4(uni3(g, -2, 2), uni(g, -2, 2));
    const vec4 p(uni3(g, -5, 5), uni(g, -1, 1));
    const vec4 want = m * p;
    const vec4 got = light_position_to_eye(m, p);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(got[k], want[k], 1e-5f);
  }
}

TEST(LightingTransform, SpotDirectionToEye) {
  const glm::mat4 mv = glm::rotate(glm::translate(glm::mat4(1), vec3(1, 2, 3)), 0.5f, vec3(0, 1, 0));
  const vec3 d = spot_direction_to_eye(mv, vec3(0, 0, -1));  // the translation does not apply
  EXPECT_NEAR(d.x, -std::sin(0.5f), 1e-6f);
  EXPECT_EQ(d.y, 0.0f);
  EXPECT_NEAR(d.z, -std::cos(0.5f), 1e-6f);
}

TEST(LightingTransform, NormalMatrix) {
  // Scale: the inverse, exact for powers of two.
  const glm::mat3 s = normal_matrix(glm::scale(glm::mat4(1), vec3(2, 4, 0.5f)));
  EXPECT_EQ(s, glm::mat3(vec3(0.5f, 0, 0), vec3(0, 0.25f, 0), vec3(0, 0, 2)));
  // A rigid motion: the rotation itself; the translation plays no part.
  const glm::mat4 rt = glm::rotate(glm::translate(glm::mat4(1), vec3(5, -1, 2)), 1.1f, vec3(1, 2, 3));
  const glm::mat3 r = normal_matrix(rt);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(r[c][k], rt[c][k], 1e-6f);
  // A mirror keeps its sign (the inverse transpose of diag(-1, 1, 1) is itself).
  EXPECT_EQ(normal_matrix(glm::scale(glm::mat4(1), vec3(-1, 1, 1))),
            glm::mat3(vec3(-1, 0, 0), vec3(0, 1, 0), vec3(0, 0, 1)));
  // Random matrices: glm's inverse transpose.
  std::mt19937 g(3);
  for (int i = 0; i < 200; ++i) {
    glm::mat4 m(1);
    for (int c = 0; c < 3; ++c) m[c] = vec4(uni3(g, -2, 2), 0);
    m[3] = vec4(uni3(g, -9, 9), 1);
    const glm::mat3 want = glm::transpose(glm::inverse(glm::mat3(m)));
    if (std::fabs(glm::determinant(glm::mat3(m))) < 0.05f) continue;
    const glm::mat3 got = normal_matrix(m);
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[c][k], want[c][k], 1e-3f * (1 + std::fabs(want[c][k])));
    // A tangent t of the surface with normal n stays perpendicular: (M t) . (N n) = 0.
    const vec3 n = uni3(g, -1, 1);
    const vec3 t = glm::cross(n, uni3(g, -1, 1));
    const vec3 mt = glm::mat3(m) * t, nn = got * n;
    EXPECT_NEAR(glm::dot(mt, nn), 0.0f, 1e-5f * glm::length(mt) * glm::length(nn));
  }
  // Singular (a flattening scale): the cofactor matrix, the normals' limit direction.
  const glm::mat3 flat = normal_matrix(glm::scale(glm::mat4(1), vec3(1, 1, 0)));
  EXPECT_EQ(flat, glm::mat3(vec3(0, 0, 0), vec3(0, 0, 0), vec3(0, 0, 1)));
}

// =============================================================================================
// Validation
// =============================================================================================

void expect_error(const LightingState& s, const std::string& field, const std::string& value) {
  try {
    validate(s);
    ADD_FAILURE() << "no error for " << field;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(field), std::string::npos) << what;
    EXPECT_NE(what.find(value), std::string::npos) << what;
  }
}

TEST(LightingValidate, Errors) {
  const float inf = INFINITY, nan = NAN;
  {
    LightingState s;
    s.front.shininess = -1;
    expect_error(s, "front.shininess", "-1");
  }
  {
    LightingState s;
    s.back.shininess = -0.5f;
    expect_error(s, "back.shininess", "-0.5");
  }
  {
    LightingState s;
    s.front.shininess = 1000;  // above the cap: clamped, not an error
    EXPECT_NO_THROW(validate(s));
    s.max_shininess = -2;
    expect_error(s, "max_shininess", "-2");
  }
  {
    LightingState s;
    s.lights[2].linear_attenuation = -0.25f;
    expect_error(s, "lights[2].linear_attenuation", "-0.25");
  }
  {
    LightingState s;
    s.lights[0].constant_attenuation = -1;
    expect_error(s, "lights[0].constant_attenuation", "-1");
  }
  {
    LightingState s;
    s.lights[7].quadratic_attenuation = -3;
    expect_error(s, "lights[7].quadratic_attenuation", "-3");
  }
  {
    LightingState s;
    s.lights[1].constant_attenuation = 0;
    expect_error(s, "lights[1].constant_attenuation", "infinite");
    s.lights[1].quadratic_attenuation = 1;
    EXPECT_NO_THROW(validate(s));
  }
  for (float cutoff : {-1.0f, 90.5f, 179.0f, 181.0f}) {
    LightingState s;
    s.lights[3].spot_cutoff = cutoff;
    std::ostringstream v;
    v << cutoff;
    expect_error(s, "lights[3].spot_cutoff", v.str());
  }
  for (float cutoff : {0.0f, 45.0f, 90.0f, 180.0f}) {
    LightingState s;
    s.lights[3].spot_cutoff = cutoff;
    EXPECT_NO_THROW(validate(s)) << cutoff;
  }
  {
    LightingState s;
    s.lights[4].spot_exponent = -1;
    expect_error(s, "lights[4].spot_exponent", "-1");
    s.lights[4].spot_exponent = 129;
    expect_error(s, "lights[4].spot_exponent", "129");
  }
  {
    LightingState s;
    s.lights[5].spot_cutoff = 45;
    s.lights[5].spot_direction = vec3(0);
    expect_error(s, "lights[5].spot_direction", "zero");
    s.lights[5].spot_cutoff = 180;  // not a spot: the direction is unused
    EXPECT_NO_THROW(validate(s));
  }
  // Non-finite values anywhere.
  {
    LightingState s;
    s.lights[6].position.y = nan;
    expect_error(s, "lights[6].position[1]", "nan");
  }
  {
    LightingState s;
    s.lights[0].diffuse.b = inf;
    expect_error(s, "lights[0].diffuse[2]", "inf");
  }
  {
    LightingState s;
    s.global_ambient.r = -inf;
    expect_error(s, "global_ambient[0]", "-inf");
  }
  {
    LightingState s;
    s.front.emission.a = nan;
    expect_error(s, "front.emission[3]", "nan");
  }
  {
    LightingState s;
    s.back.specular.g = inf;
    expect_error(s, "back.specular[1]", "inf");
  }
  {
    LightingState s;
    s.front.shininess = inf;
    expect_error(s, "front.shininess", "inf");
  }
  {
    LightingState s;
    s.lights[2].spot_direction.x = nan;
    expect_error(s, "lights[2].spot_direction[0]", "nan");
  }
  {
    LightingState s;
    s.max_shininess = inf;
    expect_error(s, "max_shininess", "inf");
  }
}

}  // namespace
}  // namespace onyx
