// The lighting unit of the geometry stage: GL 1.x / IRIS GL fixed-function lighting, evaluated
// per vertex for Gouraud interpolation (the hardware shading model of section 6.1: "the
// cosine-based Phong lighting model is used to determine vertex intensities while Gouraud
// shading interpolates between neighboring vertices"). Plain state (DESIGN.md rule 2) and one
// pure reference function; the Context owns the state and calls light_vertex per vertex.
//
// The equation (GL 1.5 section 2.14.1), for the material m of the face and eye-space vertex p:
//   c = m.emission + global_ambient * m.ambient
//     + sum over enabled lights i, in index order, of
//       att_i * spot_i * (m.ambient * La_i + max(N.L, 0) * m.diffuse * Ld_i
//                         + (N.L > 0 ? max(s, 0)^shininess : 0) * m.specular * Ls_i)
//   s = R.V with R = reflect(-L, N) (Phong) or N.H with H = normalize(L + V) (Blinn, GL's)
//   rgb clamped to [0, 1]; alpha = m.diffuse alpha, clamped.
//
// Not implemented: GL_SEPARATE_SPECULAR_COLOR, colour material (glColorMaterial), colour
// index lighting. Normals are always normalized (GL_NORMALIZE on).
//
// The unit lives in raster/ (it depends on glm and onyx::Error only) because the raster stage
// evaluates the same equation per fragment for the "per_pixel_lighting" extension.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include <glm/glm.hpp>

#include "framebuffer/enum_names.hpp"

namespace onyx {

inline constexpr int kMaxLights = 8;

// One light source (glLight / IRIS GL lmdef(DEFLIGHT)). GL's defaults; light 0 differs (white
// diffuse and specular), see default_lights().
struct LightSource {
  bool enabled = false;
  // Eye space (transformed by the modelview current when it was given: light_position_to_eye).
  // w = 0: directional, towards (x, y, z); w != 0: positional at (x, y, z) / w.
  glm::vec4 position{0.0f, 0.0f, 1.0f, 0.0f};
  glm::vec4 ambient{0.0f, 0.0f, 0.0f, 1.0f};
  glm::vec4 diffuse{0.0f, 0.0f, 0.0f, 1.0f};
  glm::vec4 specular{0.0f, 0.0f, 0.0f, 1.0f};
  glm::vec3 spot_direction{0.0f, 0.0f, -1.0f};  // eye space; normalized when used
  float spot_exponent = 0.0f;                   // [0, 128], as GL
  float spot_cutoff = 180.0f;                   // degrees, [0, 90] or 180 (not a spot)
  float constant_attenuation = 1.0f;
  float linear_attenuation = 0.0f;
  float quadratic_attenuation = 0.0f;
};

// glMaterial / lmdef(DEFMATERIAL), GL's defaults.
struct Material {
  glm::vec4 emission{0.0f, 0.0f, 0.0f, 1.0f};
  glm::vec4 ambient{0.2f, 0.2f, 0.2f, 1.0f};
  glm::vec4 diffuse{0.8f, 0.8f, 0.8f, 1.0f};
  glm::vec4 specular{0.0f, 0.0f, 0.0f, 1.0f};
  float shininess = 0.0f;  // >= 0; above LightingState::max_shininess it is clamped
  // Ward's roughness alpha (RMS surface slope) for the FitPhong and Ward models (chapter 6.2);
  // >= 0, used clamped to [kMinWardAlpha, kMaxWardAlpha]. The other models ignore it.
  float roughness = 0.0f;
};

// The range of Ward alphas the FitPhong table covers (and the Ward model is evaluated at): below
// 0.02 the lobe is narrower than any exponent the fit can reach, above 1 it is no longer a lobe.
inline constexpr float kMinWardAlpha = 0.02f;
inline constexpr float kMaxWardAlpha = 1.0f;

// The specular dot product raised to the shininess. The dissertation notes (section 6.1) that
// what hardware calls "Phong" is usually Blinn's model; both are offered.
//
// The two physically based models of section 6.2 read the material's specular colour as Ward's
// specular reflectance rho_s and its roughness as Ward's alpha. Their specular term replaces
// max(s, 0)^shininess * m.specular with:
//   FitPhong: pi k_s(alpha) max(N.H, 0)^n(alpha) * m.specular: the hardware's Blinn term with the
//             parameters of the fit of section 6.2 to Ward's Gaussian under the rendering
//             equation (raster/ward_brdf.hpp: phong_fit_for), fitted with n <= max_shininess
//             (where the free fit's n is above the hardware's cap, k_s is fitted again for the
//             capped lobe);
//   Ward:     pi f_ward(N, L, V; alpha) (N.L) * m.specular: Ward's 1992 isotropic BRDF itself
//             (ward_brdf), the reference the fit approximates.
// The factor pi: the unit's diffuse term m.diffuse (N.L) Ld is pi times the radiance of a
// Lambertian surface of albedo m.diffuse under irradiance Ld (N.L), so a BRDF f contributes
// pi f (N.L) Ls on the same scale.
enum class SpecularModel : uint8_t {
  Phong,     // R.V, R = reflect(-L, N)
  Blinn,     // N.H, H = normalize(L + V): GL's
  FitPhong,  // Blinn with Ward-fitted k_s and n (section 6.2)
  Ward,      // Ward's BRDF evaluated (per pixel with per_pixel_lighting)
};
// The trace's specular_model and --set lighting.model.
inline constexpr EnumName<SpecularModel> kSpecularModelNames[]{
    {SpecularModel::Blinn, "blinn"},
    {SpecularModel::Phong, "phong"},
    {SpecularModel::FitPhong, "fit-phong"},
    {SpecularModel::Ward, "ward"},
};
constexpr EnumNames<SpecularModel> enum_names(SpecularModel) { return {kSpecularModelNames}; }

// GL's light defaults: every light black except light 0, whose diffuse and specular are white.
std::array<LightSource, kMaxLights> default_lights();

struct LightingState {
  bool enabled = false;  // off: the vertex colour is the current colour (the caller's choice)
  std::array<LightSource, kMaxLights> lights = default_lights();
  glm::vec4 global_ambient{0.2f, 0.2f, 0.2f, 1.0f};  // GL_LIGHT_MODEL_AMBIENT
  bool local_viewer = false;                         // false: infinite viewer, V = (0, 0, 1)
  bool two_sided = false;                            // back faces use `back` and the negated normal
  SpecularModel specular_model = SpecularModel::Blinn;
  Material front;
  Material back;
  // The specular exponent cap of the dissertation's hardware (IRIS GL's SHININESS range,
  // 0..128); a larger shininess is clamped to it, not rejected.
  float max_shininess = 128.0f;
  // Named extension "per_pixel_lighting": the raster stage evaluates light_vertex per fragment
  // with the perspective-interpolated eye position and normal instead of interpolating vertex
  // colours (raster/rasterize.cpp). light_vertex itself does not depend on it.
  bool per_pixel = false;
};

// Throws onyx::Error naming the field and the value: a non-finite number anywhere, a negative
// shininess or max_shininess, a negative attenuation or all three zero, a spot exponent outside
// [0, 128], a spot cutoff outside [0, 90] and not 180, a zero spot direction on a spot light.
void validate(const LightingState& s);

// The lit colour of one vertex (or fragment). eye_pos and eye_normal are in eye space; the
// normal need not be unit length (a zero normal lights as if N.L = 0 for every light).
// back_face with two_sided: the back material and -N; back_face without two_sided: the front
// material and N, as GL. Evaluates the equation whether or not s.enabled; s is assumed valid
// (validate), a state that is not gives finite or clamped but unspecified colours.
glm::vec4 light_vertex(const LightingState& s, const glm::vec3& eye_pos, const glm::vec3& eye_normal, bool back_face);
// The same with the material given (colour material: the vertex colour as ambient and diffuse).
// back_face still selects the negated normal under two-sided lighting.
glm::vec4 light_vertex(const LightingState& s, const Material& m, const glm::vec3& eye_pos, const glm::vec3& eye_normal,
                       bool back_face);

// What light_vertex computes from the state and the material alone, never from the vertex: made
// once per draw (or per-pixel state) instead of once per vertex or fragment. The same operations
// on the same values, so light_vertex gives the same bits with or without it.
struct PreparedLighting {
  struct Light {
    int index = 0;  // into LightingState::lights; only the enabled ones are listed
    bool positional = false;
    glm::vec3 position{0};  // positional: P / w
    glm::vec3 to_light{0};  // directional: the unit direction of P.xyz
    bool spot = false;      // spot_cutoff != 180
    glm::vec3 spot_unit{0};
    float cos_cutoff = -1.0f;
  };
  std::array<Light, kMaxLights> lights{};
  int count = 0;
  float shininess = 0.0f;                       // the material's, clamped to [0, max_shininess]
  float alpha = 0.0f;                           // Ward's alpha from the material's roughness
  float fit_scale = 0.0f, fit_exponent = 0.0f;  // FitPhong's lobe
};
// For the material's shininess and roughness (colour material changes neither).
PreparedLighting prepare_lighting(const LightingState& s, const Material& m);
// light_vertex with the state's constant part prepared (p = prepare_lighting(s, m') for a material
// m' with m's shininess and roughness).
glm::vec4 light_vertex(const LightingState& s, const PreparedLighting& p, const Material& m, const glm::vec3& eye_pos,
                       const glm::vec3& eye_normal, bool back_face);

// A lighting state with its constant part prepared for the front and the back material: what a
// draw recorded for a later geometry stage keeps, and a per-pixel lit draw's shading state.
struct LightingSnapshot {
  LightingState state;
  PreparedLighting front, back;
  explicit LightingSnapshot(const LightingState& s)
      : state(s), front(prepare_lighting(s, s.front)), back(prepare_lighting(s, s.back)) {}
};

// GL transforms a light position by the modelview current when glLight(GL_POSITION) is called.
glm::vec4 light_position_to_eye(const glm::mat4& modelview, const glm::vec4& object_pos);
// ... and a spot direction by its upper 3x3 (a direction, not a normal).
glm::vec3 spot_direction_to_eye(const glm::mat4& modelview, const glm::vec3& object_dir);

// Normals go to eye space by the inverse transpose of the modelview's upper 3x3, computed as
// the cofactor matrix over the determinant. A singular matrix gives the cofactor matrix alone:
// the limit direction of the normals (light_vertex normalizes them anyway).
glm::mat3 normal_matrix(const glm::mat4& modelview);

}  // namespace onyx
