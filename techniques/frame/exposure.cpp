#include "techniques/frame/exposure.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <vector>

#include "pipeline/api.hpp"
#include "scenes/conventions.hpp"

namespace onyx {
namespace {

// One lit preview pixel's light, as v(e) takes it apart (exposure.hpp).
struct MeteredPixel {
  glm::dvec3 fixed{0.0};                             // the constant ambient x albedo: not scaled by the exposure
  glm::dvec3 linear{0.0};                            // emission + the positional lights at exposure 1
  std::array<glm::dvec3, kMaxLights> directional{};  // per directional light: albedo x colour x cos
};

struct DirectionalLight {
  double scale = 0.0;  // E / pi: the light's colour factor at exposure 1
  size_t slot = 0;     // its index into MeteredPixel::directional
};

// The material number the first pass writes as alpha (exact in a float colour buffer: constant
// across a triangle, and far apart): k in [0, materials] (materials: none), (k + 1) / (materials + 2).
float material_code(const Scene& scene, const SceneMesh& m) {
  const size_t k = m.material >= 0 ? static_cast<size_t>(m.material) : scene.materials.size();
  return static_cast<float>(static_cast<double>(k + 1) / static_cast<double>(scene.materials.size() + 2));
}

const SceneMaterial* material_ptr(const Scene& scene, const SceneMesh& m) {
  return m.material >= 0 ? &scene.materials[static_cast<size_t>(m.material)] : nullptr;
}

// The frame's culling (scene_render.cpp's cull_of): double-sided and refractive meshes both sides.
CullMode cull_of(const SceneMaterial* sm) {
  return sm && (sm->double_sided || sm->specular == SpecularKind::Refractive) ? CullMode::None : CullMode::Back;
}

// The meshes the meter draws: the opaque ones (blended meshes and clipping surfaces left out).
std::vector<const SceneMesh*> metered_meshes(const Scene& scene, const RenderSettings& settings) {
  const SceneMesh* clip = clip_mesh(scene, settings.clip_surface);
  std::vector<const SceneMesh*> out;
  for (const SceneMesh& m : scene.meshes) {
    if (&m == clip || m.clip_surface) continue;
    const SceneMaterial* sm = material_ptr(scene, m);
    if (sm && sm->alpha_mode == AlphaMode::Blend) continue;
    out.push_back(&m);
  }
  return out;
}

// The two preview passes (exposure.hpp): pass 1 normals and material numbers with depth, pass 2
// (textured scenes) the texel at EQUAL depth. Returns whether a texture was drawn.
bool draw_preview(Context& ctx, const Scene& scene, const std::vector<const SceneMesh*>& meshes, const glm::mat4& view,
                  ColorImage& normals, DepthImage& depth, ColorImage& texels) {
  ctx.lighting_enable(false);
  ctx.texture_enable(false);
  ctx.clear_color({0.0f, 0.0f, 0.0f, 0.0f});
  ctx.clear(kClearColor | kClearDepth);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_write(0);
  std::vector<glm::vec4> colors;
  std::vector<glm::vec3> corners;
  bool textured_any = false;
  for (const SceneMesh* m : meshes) {
    const SceneMaterial* sm = material_ptr(scene, *m);
    ctx.cull_face(cull_of(sm));
    const float code = material_code(scene, *m);
    const glm::dmat4 world(m->world);
    const glm::dmat3 nworld = glm::transpose(glm::inverse(glm::dmat3(world)));
    auto encode = [code](const glm::dvec3& n) {
      const double len = glm::length(n);
      return len > 0.0 ? glm::vec4(glm::vec3(0.5 * n / len + 0.5), code) : glm::vec4(0.5f, 0.5f, 0.5f, code);
    };
    ctx.load_matrix(view * m->world);
    VertexInput v;
    if (m->normals.size() == m->positions.size()) {
      colors.resize(m->positions.size());
      for (size_t i = 0; i < colors.size(); ++i) colors[i] = encode(nworld * glm::dvec3(m->normals[i]));
      v.positions = m->positions;
      v.colors = colors;
      ctx.draw_triangles(v, m->indices);
    } else {  // no normals: each triangle's own (the same vertices in the same order: the same depths)
      corners.clear();
      colors.clear();
      for (size_t t = 0; t + 2 < m->indices.size(); t += 3) {
        glm::dvec3 p[3];
        for (int k = 0; k < 3; ++k) {
          corners.push_back(m->positions[m->indices[t + static_cast<size_t>(k)]]);
          p[k] = glm::dvec3(world * glm::dvec4(glm::dvec3(corners.back()), 1.0));
        }
        colors.insert(colors.end(), 3, encode(glm::cross(p[1] - p[0], p[2] - p[0])));
      }
      v.positions = corners;
      v.colors = colors;
      ctx.draw_triangles(v);
    }
    textured_any = textured_any || (sm && sm->base_color_texture >= 0 && !m->texcoords.empty());
  }
  normals = ctx.read_color(0);
  depth = ctx.read_depth(0);
  if (!textured_any) return false;
  ctx.clear_color({1.0f, 1.0f, 1.0f, 1.0f});
  ctx.clear(kClearColor);
  ctx.depth_function(0, CompareFunc::Equal);
  ctx.depth_write(Context::kNoBuffer);
  ctx.texture_env(TexEnv::Modulate, glm::vec4(0.0f));
  for (const SceneMesh* m : meshes) {
    const SceneMaterial* sm = material_ptr(scene, *m);
    const bool textured = sm && sm->base_color_texture >= 0 && !m->texcoords.empty();
    ctx.cull_face(cull_of(sm));
    if (textured) ctx.texture_image(scene.textures[static_cast<size_t>(sm->base_color_texture)]);
    ctx.texture_enable(textured);
    colors.assign(m->positions.size(), glm::vec4(1.0f));
    ctx.load_matrix(view * m->world);
    VertexInput v;
    v.positions = m->positions;
    v.colors = colors;
    if (textured) v.texcoords = m->texcoords;
    ctx.draw_triangles(v, m->indices);
  }
  texels = ctx.read_color(0);
  return true;
}

double luminance(const glm::dvec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

// v(e) of one pixel (exposure.hpp).
double shown(const MeteredPixel& p, const std::vector<DirectionalLight>& dirs, double e) {
  glm::dvec3 c = p.fixed + e * p.linear;
  for (const DirectionalLight& d : dirs) c += std::min(e * d.scale, 4.0) * p.directional[d.slot];
  return std::max({c.r, c.g, c.b});
}

// The q quantile of the values (the smallest value at or above a share q of them).
double quantile(std::vector<double>& values, double q) {
  const size_t k = static_cast<size_t>(std::ceil(q * static_cast<double>(values.size()))) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

}  // namespace

float frame_exposure(const Scene& scene, const RenderSettings& settings, int width, int height, ExposureMeter* meter) {
  if (settings.exposure >= 0.0f) return settings.exposure;
  const auto t0 = std::chrono::steady_clock::now();
  ExposureMeter m;
  m.metered = true;
  const int longer = std::max(width, height);
  const int size = std::min(kMeterSize, longer);
  m.width = std::max(1, static_cast<int>(std::lround(static_cast<double>(width) * size / longer)));
  m.height = std::max(1, static_cast<int>(std::lround(static_cast<double>(height) * size / longer)));

  HardwareConfig hw;
  hw.width = m.width;
  hw.height = m.height;
  hw.color_format = ColorFormat::RGBA32F;
  hw.color_buffers = 1;
  hw.depth_buffers = 1;
  hw.stencil_bits = 0;
  hw.accum_format = AccumFormat::None;
  hw.threads = 1;
  Context ctx(hw);
  // The frame's camera for the image's shape (the preview's viewport scales it down).
  const CameraMatrices cam = scene_camera(scene, width, height);
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_matrix(cam.projection);
  ctx.matrix_mode(MatrixMode::ModelView);
  ColorImage normals, texels;
  DepthImage depth;
  const bool textured = draw_preview(ctx, scene, metered_meshes(scene, settings), cam.view, normals, depth, texels);

  // The lights as the frame sets them (the first kMaxLights), at exposure 1.
  struct Positional {
    glm::dvec3 position, color, spot_direction{0.0};
    double intensity = 0.0, spot_cos = -2.0, spot_exponent = 0.0;
  };
  std::vector<Positional> positional;
  std::vector<DirectionalLight> dirs;
  std::vector<glm::dvec3> dir_towards, dir_color;
  for (size_t i = 0; i < scene.lights.size() && i < static_cast<size_t>(kMaxLights); ++i) {
    const SceneLight& l = scene.lights[i];
    const double scale = static_cast<double>(l.intensity) * kLuminancePerRadiance;
    const LightSource src = light_source_of(l);
    if (l.type == LightType::Directional) {
      dirs.push_back({scale, dirs.size()});
      dir_towards.push_back(glm::normalize(-glm::dvec3(l.direction)));
      dir_color.push_back(glm::dvec3(l.color));
      continue;
    }
    Positional p;
    p.position = glm::dvec3(l.position);
    p.color = glm::dvec3(l.color);
    p.intensity = scale;
    if (src.spot_cutoff != 180.0f) {
      p.spot_direction = glm::normalize(glm::dvec3(src.spot_direction));
      p.spot_cos = std::cos(static_cast<double>(src.spot_cutoff) * 3.14159265358979323846 / 180.0);
      p.spot_exponent = src.spot_exponent;
    }
    positional.push_back(p);
  }
  // The constant ambient whatever `indirect` says: the exposure is the scene's, not the ambient
  // term's (indirect=none and radiosity frames are exposed as the constant ambient's).
  const double ambient = kConstantAmbient;

  const glm::dmat4 unproject = glm::inverse(glm::dmat4(cam.projection) * glm::dmat4(cam.view));
  auto world_at = [&](double x, double y, double z) {
    const glm::dvec4 p = unproject * glm::dvec4(x, y, z, 1.0);
    return glm::dvec3(p) / p.w;
  };
  std::vector<MeteredPixel> lit;
  double luminance_sum = 0.0;
  std::vector<double> luminances;
  const size_t materials = scene.materials.size();
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      const size_t i = static_cast<size_t>(y) * static_cast<size_t>(m.width) + static_cast<size_t>(x);
      const double u = depth.unit(i);
      if (!(u < 1.0)) continue;  // the background
      ++m.covered;
      const float* nc = &normals.rgba32f[4 * i];
      const long code = std::lround(static_cast<double>(nc[3]) * static_cast<double>(materials + 2)) - 1;
      if (code < 0 || static_cast<size_t>(code) > materials) continue;
      const SceneMaterial* sm =
          static_cast<size_t>(code) < materials ? &scene.materials[static_cast<size_t>(code)] : nullptr;
      if (sm && sm->is_specular()) continue;  // its pixels show specular images
      const glm::dvec3 base = sm ? glm::dvec3(sm->base_color) : glm::dvec3(1.0);
      const glm::dvec3 texel =
          textured ? glm::dvec3(texels.rgba32f[4 * i], texels.rgba32f[4 * i + 1], texels.rgba32f[4 * i + 2])
                   : glm::dvec3(1.0);
      const glm::dvec3 albedo = base * texel;
      const double nx = 2.0 * (x + 0.5) / m.width - 1.0, ny = 2.0 * (y + 0.5) / m.height - 1.0;
      const glm::dvec3 pos = world_at(nx, ny, 2.0 * u - 1.0);
      glm::dvec3 n = 2.0 * glm::dvec3(nc[0], nc[1], nc[2]) - 1.0;
      const double nlen = glm::length(n);
      MeteredPixel p;
      p.fixed = ambient * albedo;
      p.linear = sm ? glm::dvec3(sm->emissive) * texel : glm::dvec3(0.0);
      if (nlen > 0.5) {  // a normal (a mesh without normals gets no light)
        n /= nlen;
        // Two-sided lighting: the side the eye sees.
        if (glm::dot(n, world_at(nx, ny, 1.0) - world_at(nx, ny, -1.0)) > 0.0) n = -n;
        for (const Positional& l : positional) {
          const glm::dvec3 d = l.position - pos;
          const double d2 = glm::dot(d, d);
          if (!(d2 > 0.0)) continue;
          const glm::dvec3 dir = d / std::sqrt(d2);
          const double cos_n = glm::dot(n, dir);
          if (!(cos_n > 0.0)) continue;
          double spot = 1.0;
          if (l.spot_cos > -2.0) {
            const double c = glm::dot(-dir, l.spot_direction);
            if (c < l.spot_cos) continue;
            spot = l.spot_exponent > 0.0 ? std::pow(std::max(c, 0.0), l.spot_exponent) : 1.0;
          }
          p.linear += albedo * l.color * (l.intensity * cos_n * spot / d2);
        }
        for (const DirectionalLight& d : dirs)
          p.directional[d.slot] = albedo * dir_color[d.slot] * std::max(glm::dot(n, dir_towards[d.slot]), 0.0);
      }
      glm::dvec3 at_one = p.linear;
      for (const DirectionalLight& d : dirs) at_one += d.scale * p.directional[d.slot];
      if (!(std::max({at_one.r, at_one.g, at_one.b}) > 0.0)) continue;  // no light reaches it
      luminances.push_back(luminance(at_one));
      luminance_sum += luminances.back();
      lit.push_back(p);
    }
  m.lit = lit.size();
  double exposure = 1.0;
  if (!lit.empty()) {
    m.luminance_mean = luminance_sum / static_cast<double>(lit.size());
    m.luminance_p99 = quantile(luminances, kMeterPercentile);
    std::vector<double> values(lit.size());
    auto quantile_at = [&](double e) {
      for (size_t k = 0; k < lit.size(); ++k) values[k] = shown(lit[k], dirs, e);
      return quantile(values, kMeterPercentile);
    };
    // The largest e whose quantile is at most the target (it grows with e): bisection.
    double lo = 0.0, hi = kMaxAutoExposure;
    if (quantile_at(hi) <= kMeterTarget) lo = hi;
    else
      for (int it = 0; it < 80; ++it) {
        const double mid = 0.5 * (lo + hi);
        (quantile_at(mid) <= kMeterTarget ? lo : hi) = mid;
      }
    exposure = std::max(lo, kMinAutoExposure);
    m.value_p99 = quantile_at(exposure);
  }
  m.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (meter) *meter = m;
  return static_cast<float>(exposure);
}

}  // namespace onyx
