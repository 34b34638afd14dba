// The lighting unit (see lighting.hpp for the equation).
//
// Order of operations, all in float (the project builds with -ffp-contract=off, so each line
// below is what runs, and g++ and clang++ give the same bits; the only library calls are
// std::sqrt, which is the correctly rounded instruction, and std::pow / std::cos from glibc,
// which both compilers call):
//   dot(a, b)          = (a.x b.x + a.y b.y) + a.z b.z
//   direction(v)       : m = max |v_k|; s = v / m; l = sqrt(dot(s, s)); unit = s / l,
//                        length = m l. Scaling by m first keeps every finite vector in range
//                        (no overflow or underflow in the squares); v = 0 gives unit 0, length 0.
//   L, d               = direction(P / w - p) (positional), direction(P.xyz) (directional)
//   att                = 1 / ((kc + kl d) + kq (d d)), 1 if w = 0
//   spot               = c >= cos(cutoff) ? pow(max(c, 0), exponent) : 0, c = dot(-L, Sdir),
//                        cos evaluated in double and rounded to float; 1 if cutoff = 180
//   V                  = direction(-p).unit (local viewer) or (0, 0, 1)
//   R                  = (2 N.L) N - L; Phong s = dot(R, V)
//   H                  = direction(L + V).unit; Blinn s = dot(N, H)
//   per channel k:       c_k = m.e_k + A_k m.a_k
//                        c_k = c_k + (att spot) ((m.a_k La_k + max(N.L, 0) (m.d_k Ld_k))
//                                                + f (m.s_k Ls_k))
//                        lights in index order, f = N.L > 0 ? pow(max(s, 0), shininess) : 0
//   clamp to [0, 1] last (NaN to 0).
#include "raster/lighting.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "framebuffer/error.hpp"
#include "raster/ward_brdf.hpp"

namespace onyx {

namespace {

constexpr double kPiD = 3.14159265358979323846;

float dot3(const glm::vec3& a, const glm::vec3& b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }

struct Direction {
  glm::vec3 unit{0.0f};
  float length = 0.0f;
};

Direction direction(const glm::vec3& v) {
  const float m = std::max(std::max(std::fabs(v.x), std::fabs(v.y)), std::fabs(v.z));
  if (!(m > 0.0f)) return {};
  const glm::vec3 s{v.x / m, v.y / m, v.z / m};
  const float l = std::sqrt(dot3(s, s));  // in [1, sqrt(3)]
  return {glm::vec3{s.x / l, s.y / l, s.z / l}, m * l};
}

float clamp01(float v) {
  if (!(v > 0.0f)) return 0.0f;  // also NaN
  return v < 1.0f ? v : 1.0f;
}

float cos_degrees(float degrees) {
  constexpr double kPi = 3.14159265358979323846;
  return static_cast<float>(std::cos(static_cast<double>(degrees) * (kPi / 180.0)));
}

// ---- validation messages ----
std::string num(float v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

// A field's name ("lights[2].position", "front.ambient", "max_shininess"), built only when its
// check fails: validation runs on every lighting call and must cost no string work.
struct Field {
  const char* base;
  int index = -1;  // lights[index]
  const char* member = "";
  std::string str(int component = -1) const {
    std::ostringstream s;
    s << base;
    if (index >= 0) s << '[' << index << ']';
    s << member;
    if (component >= 0) s << '[' << component << ']';
    return s.str();
  }
};

[[noreturn]] void fail(const std::string& field, const std::string& value, const std::string& why) {
  throw Error("lighting: " + field + " = " + value + " " + why);
}

void check_finite(const Field& f, float v) {
  if (!std::isfinite(v)) fail(f.str(), num(v), "is not finite");
}

template <int N>
void check_finite(const Field& f, const glm::vec<N, float>& v) {
  for (int k = 0; k < N; ++k)
    if (!std::isfinite(v[k])) fail(f.str(k), num(v[k]), "is not finite");
}

void validate_material(const char* name, const Material& m) {
  check_finite(Field{name, -1, ".emission"}, m.emission);
  check_finite(Field{name, -1, ".ambient"}, m.ambient);
  check_finite(Field{name, -1, ".diffuse"}, m.diffuse);
  check_finite(Field{name, -1, ".specular"}, m.specular);
  const Field shininess{name, -1, ".shininess"}, roughness{name, -1, ".roughness"};
  check_finite(shininess, m.shininess);
  if (m.shininess < 0.0f) fail(shininess.str(), num(m.shininess), "is negative");
  check_finite(roughness, m.roughness);
  if (m.roughness < 0.0f) fail(roughness.str(), num(m.roughness), "is negative");
}

void validate_light(int i, const LightSource& l) {
  auto field = [i](const char* member) { return Field{"lights", i, member}; };
  check_finite(field(".position"), l.position);
  check_finite(field(".ambient"), l.ambient);
  check_finite(field(".diffuse"), l.diffuse);
  check_finite(field(".specular"), l.specular);
  check_finite(field(".spot_direction"), l.spot_direction);
  check_finite(field(".spot_exponent"), l.spot_exponent);
  check_finite(field(".spot_cutoff"), l.spot_cutoff);
  check_finite(field(".constant_attenuation"), l.constant_attenuation);
  check_finite(field(".linear_attenuation"), l.linear_attenuation);
  check_finite(field(".quadratic_attenuation"), l.quadratic_attenuation);
  if (!(l.spot_exponent >= 0.0f && l.spot_exponent <= 128.0f))
    fail(field(".spot_exponent").str(), num(l.spot_exponent), "is outside [0, 128]");
  if (!((l.spot_cutoff >= 0.0f && l.spot_cutoff <= 90.0f) || l.spot_cutoff == 180.0f))
    fail(field(".spot_cutoff").str(), num(l.spot_cutoff), "is outside [0, 90] and not 180");
  if (l.spot_cutoff != 180.0f && l.spot_direction == glm::vec3(0.0f))
    fail(field(".spot_direction").str(), "(0, 0, 0)",
         "is zero on a spot light (spot_cutoff " + num(l.spot_cutoff) + ")");
  const float att[3] = {l.constant_attenuation, l.linear_attenuation, l.quadratic_attenuation};
  const char* att_name[3] = {".constant_attenuation", ".linear_attenuation", ".quadratic_attenuation"};
  for (int k = 0; k < 3; ++k)
    if (att[k] < 0.0f) fail(field(att_name[k]).str(), num(att[k]), "is negative");
  if (att[0] == 0.0f && att[1] == 0.0f && att[2] == 0.0f)
    fail(field(".constant_attenuation").str(), "0",
         "with linear and quadratic also 0: the attenuation 1 / 0 is infinite");
}

}  // namespace

std::array<LightSource, kMaxLights> default_lights() {
  std::array<LightSource, kMaxLights> lights{};
  lights[0].diffuse = glm::vec4(1.0f);
  lights[0].specular = glm::vec4(1.0f);
  return lights;
}

void validate(const LightingState& s) {
  for (int i = 0; i < kMaxLights; ++i) validate_light(i, s.lights[i]);
  check_finite(Field{"global_ambient"}, s.global_ambient);
  validate_material("front", s.front);
  validate_material("back", s.back);
  check_finite(Field{"max_shininess"}, s.max_shininess);
  if (s.max_shininess < 0.0f) fail("max_shininess", num(s.max_shininess), "is negative");
}

glm::vec4 light_vertex(const LightingState& s, const glm::vec3& eye_pos, const glm::vec3& eye_normal, bool back_face) {
  const bool back = back_face && s.two_sided;
  return light_vertex(s, back ? s.back : s.front, eye_pos, eye_normal, back_face);
}

PreparedLighting prepare_lighting(const LightingState& s, const Material& m) {
  PreparedLighting p;
  p.shininess = std::min(std::max(m.shininess, 0.0f), s.max_shininess);
  // The physically based models (section 6.2): Ward's alpha, and for FitPhong its fitted lobe.
  p.alpha = std::clamp(m.roughness, kMinWardAlpha, kMaxWardAlpha);
  if (s.specular_model == SpecularModel::FitPhong) {
    // The fit under the hardware's exponent cap: past it, k_s fitted again for the capped lobe.
    const PhongFitParams f = phong_fit_for(p.alpha, static_cast<double>(s.max_shininess));
    p.fit_scale = static_cast<float>(kPiD * f.k_s);
    p.fit_exponent = std::min(static_cast<float>(f.n), s.max_shininess);
  }
  for (int i = 0; i < kMaxLights; ++i) {
    const LightSource& light = s.lights[static_cast<size_t>(i)];
    if (!light.enabled) continue;
    PreparedLighting::Light& l = p.lights[static_cast<size_t>(p.count++)];
    l.index = i;
    l.positional = light.position.w != 0.0f;
    if (l.positional) {
      const float w = light.position.w;
      l.position = {light.position.x / w, light.position.y / w, light.position.z / w};
    } else {
      l.to_light = direction(glm::vec3(light.position)).unit;
    }
    l.spot = light.spot_cutoff != 180.0f;
    if (l.spot) {
      l.spot_unit = direction(light.spot_direction).unit;
      l.cos_cutoff = cos_degrees(light.spot_cutoff);
    }
  }
  return p;
}

glm::vec4 light_vertex(const LightingState& s, const Material& m, const glm::vec3& eye_pos, const glm::vec3& eye_normal,
                       bool back_face) {
  return light_vertex(s, prepare_lighting(s, m), m, eye_pos, eye_normal, back_face);
}

glm::vec4 light_vertex(const LightingState& s, const PreparedLighting& p, const Material& m, const glm::vec3& eye_pos,
                       const glm::vec3& eye_normal, bool back_face) {
  const bool back = back_face && s.two_sided;
  const glm::vec3 n = direction(back ? -eye_normal : eye_normal).unit;
  const glm::vec3 v = s.local_viewer ? direction(-eye_pos).unit : glm::vec3(0.0f, 0.0f, 1.0f);
  const bool ward = s.specular_model == SpecularModel::Ward;
  const bool fitted = s.specular_model == SpecularModel::FitPhong;

  float c[3];
  for (int k = 0; k < 3; ++k) c[k] = m.emission[k] + s.global_ambient[k] * m.ambient[k];

  for (int i = 0; i < p.count; ++i) {
    const PreparedLighting::Light& pl = p.lights[static_cast<size_t>(i)];
    const LightSource& light = s.lights[static_cast<size_t>(pl.index)];
    glm::vec3 l;
    float att = 1.0f;
    if (!pl.positional) {
      l = pl.to_light;
    } else {
      const Direction to_light = direction(pl.position - eye_pos);
      l = to_light.unit;
      const float d = to_light.length;
      att =
          1.0f / ((light.constant_attenuation + light.linear_attenuation * d) + light.quadratic_attenuation * (d * d));
    }
    // The spot factor: c = dot(-L, Sdir) against the cutoff's cosine.
    float spot = 1.0f;
    if (pl.spot) {
      const float cs = dot3(-l, pl.spot_unit);
      spot = !(cs >= pl.cos_cutoff) ? 0.0f : std::pow(std::max(cs, 0.0f), light.spot_exponent);
    }

    const float ndotl = dot3(n, l);
    float spec = 0.0f;
    if (ndotl > 0.0f) {
      if (ward) {
        // pi f_ward (N.L), in double (ward_brdf's precision), rounded once.
        const double f = ward_brdf(glm::dvec3(n), glm::dvec3(l), glm::dvec3(v), static_cast<double>(p.alpha));
        spec = static_cast<float>(kPiD * f * static_cast<double>(ndotl));
      } else if (s.specular_model == SpecularModel::Phong) {
        const float two_ndotl = 2.0f * ndotl;
        const glm::vec3 r{two_ndotl * n.x - l.x, two_ndotl * n.y - l.y, two_ndotl * n.z - l.z};
        const float sdot = dot3(r, v);
        spec = std::pow(std::max(sdot, 0.0f), p.shininess);
      } else {
        const float sdot = dot3(n, direction(l + v).unit);
        spec = fitted ? p.fit_scale * std::pow(std::max(sdot, 0.0f), p.fit_exponent)
                      : std::pow(std::max(sdot, 0.0f), p.shininess);
      }
    }
    const float diff = std::max(ndotl, 0.0f);
    const float scale = att * spot;
    for (int k = 0; k < 3; ++k) {
      const float term = (m.ambient[k] * light.ambient[k] + diff * (m.diffuse[k] * light.diffuse[k])) +
                         spec * (m.specular[k] * light.specular[k]);
      c[k] = c[k] + scale * term;
    }
  }
  return {clamp01(c[0]), clamp01(c[1]), clamp01(c[2]), clamp01(m.diffuse.a)};
}

glm::vec4 light_position_to_eye(const glm::mat4& modelview, const glm::vec4& object_pos) {
  glm::vec4 r;
  for (int row = 0; row < 4; ++row)
    r[row] =
        ((modelview[0][row] * object_pos.x + modelview[1][row] * object_pos.y) + modelview[2][row] * object_pos.z) +
        modelview[3][row] * object_pos.w;
  return r;
}

glm::vec3 spot_direction_to_eye(const glm::mat4& modelview, const glm::vec3& object_dir) {
  glm::vec3 r;
  for (int row = 0; row < 3; ++row)
    r[row] = (modelview[0][row] * object_dir.x + modelview[1][row] * object_dir.y) + modelview[2][row] * object_dir.z;
  return r;
}

glm::mat3 normal_matrix(const glm::mat4& modelview) {
  // a(row, col) of the upper 3x3; glm is column-major: modelview[col][row].
  auto a = [&](int row, int col) { return modelview[col][row]; };
  // Cofactor C(i, j) = (-1)^(i+j) minor(i, j); inverse transpose = C / det.
  glm::mat3 cof;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const int i0 = (i + 1) % 3, i1 = (i + 2) % 3, j0 = (j + 1) % 3, j1 = (j + 2) % 3;
      // The cyclic choice of rows and columns folds the sign (-1)^(i+j) in.
      cof[j][i] = a(i0, j0) * a(i1, j1) - a(i0, j1) * a(i1, j0);
    }
  }
  const float det = (a(0, 0) * cof[0][0] + a(0, 1) * cof[1][0]) + a(0, 2) * cof[2][0];
  if (det == 0.0f) return cof;
  glm::mat3 r;
  for (int col = 0; col < 3; ++col)
    for (int row = 0; row < 3; ++row) r[col][row] = cof[col][row] / det;
  return r;
}

}  // namespace onyx
