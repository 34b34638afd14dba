#include "raster/texture.hpp"

#include <string>

#include "framebuffer/error.hpp"

namespace onyx {

void validate(const Texture& tex) {
  const std::string size = std::to_string(tex.width) + "x" + std::to_string(tex.height);
  if (tex.width < 1 || tex.height < 1)
    throw Error("texture: size " + size + " is empty (width and height must be at least 1)");
  if (tex.width > kMaxTextureSize || tex.height > kMaxTextureSize)
    throw Error("texture: size " + size + " exceeds the limit of " + std::to_string(kMaxTextureSize) +
                " texels a side");
  const size_t n = static_cast<size_t>(tex.width) * static_cast<size_t>(tex.height);
  if (tex.texels.size() != n)
    throw Error("texture: " + std::to_string(tex.texels.size()) + " texels given for size " + size + " (" +
                std::to_string(n) + " expected)");
}

bool usable(const Texture& tex) {
  return tex.width >= 1 && tex.height >= 1 && tex.width <= kMaxTextureSize && tex.height <= kMaxTextureSize &&
         tex.texels.size() == static_cast<size_t>(tex.width) * static_cast<size_t>(tex.height);
}

namespace {

// The range rule of texture.hpp: afterwards |s| < 2^23, so s * size * 256 < 2^45.
float reduce(float s, TexWrap w) {
  s = sanitize_texcoord(s);
  if (w == TexWrap::Repeat) return (s >= 8388608.0f || s <= -8388608.0f) ? 0.0f : s;
  return s < -1.0f ? -1.0f : (s > 2.0f ? 2.0f : s);
}

int wrap(int64_t i, int size, TexWrap w) {
  if (w == TexWrap::Repeat) {
    const int64_t m = i % size;
    return static_cast<int>(m < 0 ? m + size : m);
  }
  return static_cast<int>(i < 0 ? 0 : (i >= size ? size - 1 : i));
}

// floor(x) for |x| < 2^62 without a libm call: truncation, then one step down for a negative
// non-integer.
int64_t floor_i64(double x) {
  const auto i = static_cast<int64_t>(x);
  return static_cast<double>(i) > x ? i - 1 : i;
}

// floor(s * size), exact: the double product of a float and an integer below 2^15 is exact.
int64_t nearest_index(float s, int size) { return floor_i64(static_cast<double>(s) * static_cast<double>(size)); }

// GL's u = s * size - 1/2 in units of 1/256 texel, rounded to nearest, ties up (texture.hpp).
// x is exact; x + 1/2 may round, but never across an integer (x has at most 46 significant bits,
// so the sum is inexact only when |x| < 2^-9, far from one).
int64_t bilinear_fixed(float s, int size) {
  const double x = static_cast<double>(s) * static_cast<double>(size * 256);
  return floor_i64(x + 0.5) - 128;
}

constexpr float kBilinearScale = 255.0f * 65536.0f;  // exact in float (< 2^24)

}  // namespace

std::array<float, 4> sample(const Texture& tex, const TextureState& ts, float s, float t) {
  if (!usable(tex)) return {1.0f, 1.0f, 1.0f, 1.0f};
  s = reduce(s, ts.wrap_s);
  t = reduce(t, ts.wrap_t);
  std::array<float, 4> out;
  if (ts.filter == TexFilter::Nearest) {
    const int i = wrap(nearest_index(s, tex.width), tex.width, ts.wrap_s);
    const int j = wrap(nearest_index(t, tex.height), tex.height, ts.wrap_t);
    const uint32_t p = tex.at(i, j);
    for (int ch = 0; ch < 4; ++ch) out[ch] = static_cast<float>((p >> (8 * ch)) & 0xFFu) / 255.0f;
    return out;
  }
  const int64_t u = bilinear_fixed(s, tex.width), v = bilinear_fixed(t, tex.height);
  const uint32_t a = static_cast<uint32_t>(u & 255), b = static_cast<uint32_t>(v & 255);
  const int i0 = wrap(u >> 8, tex.width, ts.wrap_s), i1 = wrap((u >> 8) + 1, tex.width, ts.wrap_s);
  const int j0 = wrap(v >> 8, tex.height, ts.wrap_t), j1 = wrap((v >> 8) + 1, tex.height, ts.wrap_t);
  const uint32_t p00 = tex.at(i0, j0), p10 = tex.at(i1, j0), p01 = tex.at(i0, j1), p11 = tex.at(i1, j1);
  const uint32_t w00 = (256 - a) * (256 - b), w10 = a * (256 - b), w01 = (256 - a) * b, w11 = a * b;
  for (int ch = 0; ch < 4; ++ch) {
    const int sh = 8 * ch;
    const uint32_t sum = w00 * ((p00 >> sh) & 0xFFu) + w10 * ((p10 >> sh) & 0xFFu) + w01 * ((p01 >> sh) & 0xFFu) +
                         w11 * ((p11 >> sh) & 0xFFu);
    out[ch] = static_cast<float>(sum) / kBilinearScale;  // sum < 2^24: exact as a float
  }
  return out;
}

std::array<float, 4> apply_env(TexEnv env, const std::array<float, 4>& f, const std::array<float, 4>& tx,
                               const std::array<float, 4>& cc) {
  std::array<float, 4> out;
  switch (env) {
    case TexEnv::Modulate:
      for (int ch = 0; ch < 4; ++ch) out[ch] = f[ch] * tx[ch];
      return out;
    case TexEnv::Replace: return tx;
    case TexEnv::Decal:
      for (int ch = 0; ch < 3; ++ch) out[ch] = f[ch] * (1.0f - tx[3]) + tx[ch] * tx[3];
      out[3] = f[3];
      return out;
    case TexEnv::Blend:
      for (int ch = 0; ch < 3; ++ch) out[ch] = f[ch] * (1.0f - tx[ch]) + cc[ch] * tx[ch];
      out[3] = f[3] * tx[3];
      return out;
  }
  return f;
}

glm::vec4 texgen(const TexGenState& g, const glm::vec4& object_pos, const glm::vec4& eye_pos,
                 const glm::vec4& given_texcoord) {
  glm::vec4 out = given_texcoord;
  for (int k = 0; k < 4; ++k) {
    const TexGenCoord& c = g.coord[k];
    switch (c.mode) {
      case TexGenMode::Off: break;
      case TexGenMode::ObjectLinear: out[k] = glm::dot(c.object_plane, object_pos); break;
      case TexGenMode::EyeLinear: out[k] = glm::dot(c.eye_plane, eye_pos); break;
    }
  }
  return out;
}

}  // namespace onyx
