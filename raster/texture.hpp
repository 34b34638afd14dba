// The texture unit of the raster stage: 2D RGBA8 textures, nearest and bilinear sampling with
// REPEAT and CLAMP_TO_EDGE wrapping, the projective divide of (s, t, r, q), GL 1.1's texture
// environments, and texgen (object- and eye-linear), as pure functions of plain state.
//
// Exact arithmetic (docs/arithmetic.md, "Texture"); every step below is exact or one IEEE
// rounding in the order written, so g++ and clang++ give the same bits:
// - Coordinates are sanitized first: NaN -> 0, +-inf -> +-FLT_MAX.
// - Range: REPEAT replaces s by 0 when |s| >= 2^23 (such a float is an integer, so s W is a
//   multiple of W and both filters give what s = 0 gives: exact); CLAMP clamps s to [-1, 2]
//   (every s <= 0 selects texel 0 and every s >= 1 texel W - 1 already: exact).
// - NEAREST: i = floor(s W), computed in double, where s W is exact (24 x 14 bits); then wrapped
//   (REPEAT: i mod W, always in [0, W)) or clamped to [0, W - 1]. This is GL's rule exactly.
// - BILINEAR: the texel-space coordinate is snapped to 8 fraction bits, rounding to nearest with
//   ties up: U = floor(s W 256 + 1/2) - 128 (in double: exact, and the floor is that of the exact
//   sum), i.e. GL's u = s W - 1/2 in units of 1/256 texel. i0 = floor(U / 256), a = U mod 256,
//   i1 = i0 + 1, each wrapped or clamped as above; t likewise (j0, j1, b).
//   Rounding (not truncation) keeps a texel centre computed as (i + 1/2) / W in float, which is
//   within an ulp of the centre, on the centre: a = 0 exactly.
// - Weights are integers summing to 2^16: (256 - a)(256 - b), a (256 - b), (256 - a) b, a b.
//   Each channel sums w c over the four texels (c in 0..255) exactly in 32 bits (< 2^24), and
//   the result is float(sum) / (255 * 2^16): one correctly rounded division. A weight of 2^16 on
//   one texel therefore gives exactly c / 255.0f, the value NEAREST returns for that texel.
// - Texture environments and texgen are float expressions evaluated as written (left to right,
//   no contraction); see apply_env and texgen.
//
// Not implemented: mipmaps (one filter serves minification and magnification), texture borders,
// GL_CLAMP (the border-blending clamp), 1D and 3D textures (r is carried but not used), the
// luminance/intensity base formats (a texture is always RGBA; see io/texture_io.hpp), sphere
// map texgen.
#pragma once

#include <array>
#include <cfloat>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "framebuffer/enum_names.hpp"

namespace onyx {

// Largest width or height accepted (keeps s W 256 below 2^45 and texel counts reasonable).
constexpr int kMaxTextureSize = 16384;

// RGBA8 texels packed like the colour buffer (byte 0 = R .. byte 3 = A), row-major with row 0 at
// the bottom: t = 0 is the bottom edge, as in GL.
struct Texture {
  int width = 0;
  int height = 0;
  std::vector<uint32_t> texels;  // width * height
  uint32_t at(int i, int j) const { return texels[static_cast<size_t>(j) * width + i]; }
};

// Throws onyx::Error unless 1 <= width, height <= kMaxTextureSize and texels.size() matches.
// The Context calls it when a texture is specified; sample() assumes it held.
void validate(const Texture& tex);
// Whether validate would accept it, without the error: sample() treats a texture that fails as
// opaque white, and so does the shading kernel.
bool usable(const Texture& tex);

enum class TexFilter : uint8_t { Nearest, Bilinear };
enum class TexWrap : uint8_t { Repeat, Clamp };  // Clamp = GL's CLAMP_TO_EDGE
enum class TexEnv : uint8_t { Modulate, Replace, Decal, Blend };
inline constexpr EnumName<TexFilter> kTexFilterNames[]{{TexFilter::Nearest, "nearest"},
                                                       {TexFilter::Bilinear, "bilinear"}};
constexpr EnumNames<TexFilter> enum_names(TexFilter) { return {kTexFilterNames}; }
inline constexpr EnumName<TexWrap> kTexWrapNames[]{{TexWrap::Repeat, "repeat"}, {TexWrap::Clamp, "clamp"}};
constexpr EnumNames<TexWrap> enum_names(TexWrap) { return {kTexWrapNames}; }
inline constexpr EnumName<TexEnv> kTexEnvNames[]{
    {TexEnv::Modulate, "modulate"}, {TexEnv::Replace, "replace"}, {TexEnv::Decal, "decal"}, {TexEnv::Blend, "blend"}};
constexpr EnumNames<TexEnv> enum_names(TexEnv) { return {kTexEnvNames}; }

// GL defaults, except the filter: GL's minification default needs mipmaps, which onyx lacks.
struct TextureState {
  bool enabled = false;
  TexFilter filter = TexFilter::Bilinear;
  TexWrap wrap_s = TexWrap::Repeat;
  TexWrap wrap_t = TexWrap::Repeat;
  TexEnv env = TexEnv::Modulate;
  std::array<float, 4> env_color{0.0f, 0.0f, 0.0f, 0.0f};  // GL_TEXTURE_ENV_COLOR, for BLEND
};

// ---- the projective divide ----
// The smallest q that is divided by: the smallest normal float. Smaller, zero, negative or NaN
// q marks a fragment at or behind the projector's plane (section 4's projected textures would
// otherwise show a mirrored back-projection there).
constexpr float kMinTexQ = FLT_MIN;

inline float sanitize_texcoord(float v) {
  if (v != v) return 0.0f;  // NaN
  return v < -FLT_MAX ? -FLT_MAX : (v > FLT_MAX ? FLT_MAX : v);
}

// s = s/q, t = t/q, one float division each. Rule for q: if !(q >= kMinTexQ) (q tiny, zero,
// negative or NaN) the fragment samples at s = t = 0 and the function returns false, so that a
// caller may instead treat it as untextured or transparent. Never divides by zero and never
// returns NaN: a NaN s or t becomes 0 and an overflowed quotient +-FLT_MAX.
inline bool project(const float stq[4], float& s, float& t) {
  const float q = stq[3];
  if (!(q >= kMinTexQ)) {
    s = t = 0.0f;
    return false;
  }
  s = sanitize_texcoord(stq[0] / q);
  t = sanitize_texcoord(stq[1] / q);
  return true;
}

// ---- sampling ----
// The texel at (s, t) (already divided by q) as floats in [0, 1], channels R, G, B, A. An
// invalid texture (see validate) samples as opaque white, which MODULATE leaves unchanged.
std::array<float, 4> sample(const Texture& tex, const TextureState& ts, float s, float t);

// GL 1.1's RGBA texture environments, in float, evaluated as written:
//   MODULATE  C = Cf Ct,                 A = Af At
//   REPLACE   C = Ct,                    A = At
//   DECAL     C = Cf (1 - At) + Ct At,   A = Af
//   BLEND     C = Cf (1 - Ct) + Cc Ct,   A = Af At
// (Cc = env_color). Inputs are not clamped; the rasterizer clamps before the blend unit.
std::array<float, 4> apply_env(TexEnv env, const std::array<float, 4>& fragment, const std::array<float, 4>& texel,
                               const std::array<float, 4>& env_color);

// ---- texgen (geometry stage, per vertex) ----
enum class TexGenMode : uint8_t { Off, ObjectLinear, EyeLinear };
inline constexpr EnumName<TexGenMode> kTexGenModeNames[]{
    {TexGenMode::Off, "off"}, {TexGenMode::ObjectLinear, "object_linear"}, {TexGenMode::EyeLinear, "eye_linear"}};
constexpr EnumNames<TexGenMode> enum_names(TexGenMode) { return {kTexGenModeNames}; }

// One texture coordinate's generation. GL keeps the object plane and the eye plane as separate
// state; the mode selects which one is used. eye_plane is stored already transformed (see
// eye_plane()).
struct TexGenCoord {
  TexGenMode mode = TexGenMode::Off;
  glm::vec4 object_plane{0.0f};
  glm::vec4 eye_plane{0.0f};
};

// Coordinates s, t, r, q; GL's default planes: s (1, 0, 0, 0), t (0, 1, 0, 0), r and q zero.
struct TexGenState {
  std::array<TexGenCoord, 4> coord{
      TexGenCoord{TexGenMode::Off, {1, 0, 0, 0}, {1, 0, 0, 0}},
      TexGenCoord{TexGenMode::Off, {0, 1, 0, 0}, {0, 1, 0, 0}},
      TexGenCoord{},
      TexGenCoord{},
  };
};

// The plane GL stores for TexGen(EYE_PLANE, p) (and ClipPlane) under the current modelview:
// p M^-1, so that dot(p M^-1, M v) = dot(p, v). Computed as Context::clip_plane does
// (glm::inverse in float, then the row-vector product), so the two give the same bits.
inline glm::vec4 eye_plane(const glm::mat4& modelview, const glm::vec4& plane) {
  return plane * glm::inverse(modelview);
}

// Per coordinate: Off -> the given coordinate, ObjectLinear -> dot(object_plane, object_pos),
// EyeLinear -> dot(eye_plane, eye_pos). The dot products are glm::dot, whose scalar order is
// (x x' + y y') + (z z' + w w'), the same as the user clip distances.
glm::vec4 texgen(const TexGenState& g, const glm::vec4& object_pos, const glm::vec4& eye_pos,
                 const glm::vec4& given_texcoord);

}  // namespace onyx
