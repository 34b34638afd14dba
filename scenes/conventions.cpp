#include "scenes/conventions.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>

namespace onyx {

glm::dvec3 blend_filter(const SceneMaterial& m) {
  const glm::dvec4 c = glm::clamp(glm::dvec4(m.base_color), glm::dvec4(0.0), glm::dvec4(1.0));
  return (1.0 - c.a) + c.a * glm::dvec3(c);
}

Texture blend_filter_texture(const SceneMaterial& m, const Texture& base) {
  const glm::dvec4 f = glm::clamp(glm::dvec4(m.base_color), glm::dvec4(0.0), glm::dvec4(1.0));
  Texture out;
  out.width = base.width;
  out.height = base.height;
  out.texels.reserve(base.texels.size());
  for (const uint32_t t : base.texels) {
    const double a = f.a * static_cast<double>(t >> 24) / 255.0;
    uint32_t texel = 0xFF000000u;
    for (int c = 0; c < 3; ++c) {
      const double v = (1.0 - a) + a * f[c] * static_cast<double>((t >> (8 * c)) & 0xFFu) / 255.0;
      texel |= static_cast<uint32_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)) << (8 * c);
    }
    out.texels.push_back(texel);
  }
  return out;
}

Material material_of(const SceneMaterial& m, bool ambient_pass) {
  Material out;
  const glm::vec4 base = m.base_color;
  out.diffuse = base;
  out.ambient = base;
  out.emission = ambient_pass ? glm::vec4(m.emissive, 1.0f) : glm::vec4(0, 0, 0, 1);
  // Dielectric F0 of 0.04 for rough plastics, the base colour for metals; Blinn exponent from
  // roughness (alpha = roughness^2, n = 2 / alpha^2 - 2, the usual Beckmann-Phong match).
  const float f0 = 0.04f + (1.0f - 0.04f) * m.metallic;
  out.specular = glm::vec4(glm::vec3(f0) * m.specular_factor * m.specular_color, 1.0f);
  const float alpha = std::max(m.roughness * m.roughness, 0.02f);
  out.shininess = std::min(2.0f / (alpha * alpha) - 2.0f, 1.0e4f);
  // Ward's alpha for lighting.model=fit-phong and ward (section 6.2; extras.onyx.ward_alpha, by
  // default roughness^2), whose specular colour is then Ward's rho_s.
  out.roughness = std::max(m.ward_alpha, kMinWardAlpha);
  return out;
}

void expose_scene(Scene& scene, float exposure) {
  const float light_scale = static_cast<float>(static_cast<double>(exposure) * kLuminancePerRadiance);
  for (SceneLight& l : scene.lights) l.intensity *= light_scale;
  for (SceneMaterial& m : scene.materials) m.emissive *= exposure;
}

LightSource light_source_of(const SceneLight& l) {
  constexpr float kPi = 3.14159265358979f;
  LightSource src;
  src.enabled = true;
  const glm::vec4 color(l.color, 1.0f);
  if (l.type == LightType::Directional) {
    src.position = glm::vec4(-l.direction, 0.0f);
    src.diffuse = src.specular = color * std::min(l.intensity, 4.0f);
    src.constant_attenuation = 1.0f;
    src.linear_attenuation = src.quadratic_attenuation = 0.0f;
    return src;
  }
  src.position = glm::vec4(l.position, 1.0f);
  src.diffuse = src.specular = color;
  src.constant_attenuation = src.linear_attenuation = 0.0f;
  src.quadratic_attenuation = 1.0f / std::max(l.intensity, 1e-6f);
  if (l.type == LightType::Spot) {
    const float outer = std::clamp(l.outer_cone * 180.0f / kPi, 0.0f, 90.0f);
    const float inner = std::clamp(l.inner_cone * 180.0f / kPi, 0.0f, outer);
    // A softer edge for a smaller inner cone: the exponent GL uses for the falloff.
    src.spot_exponent = outer > 0.0f ? 8.0f * (1.0f - inner / outer) : 0.0f;
    src.spot_cutoff = outer;
    src.spot_direction = l.direction;
  }
  return src;
}

CameraMatrices scene_camera(const Scene& scene, int width, int height, const glm::dvec2& pixel_jitter) {
  constexpr float kPi = 3.14159265358979f;
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  CameraMatrices m;
  // The same float operations, in the same order, as Context's load_identity, translate (a
  // product with glm::translate), perspective (glm::perspective of the degrees made radians) and
  // ortho: a frame that loads these matrices gets the bits the calls would give.
  glm::mat4& p = m.projection;
  p = glm::mat4(1.0f);
  // The camera jitter of antialiasing: the image moved by a fraction of a pixel, a translation in
  // NDC before the projection (2 / size per pixel).
  if (pixel_jitter != glm::dvec2(0.0))
    p = p * glm::translate(glm::mat4(1.0f), glm::vec3(static_cast<float>(2.0 * pixel_jitter.x / width),
                                                      static_cast<float>(2.0 * pixel_jitter.y / height), 0.0f));
  auto perspective = [&](const std::string& camera, float fovy_degrees, float zn, float zf) {
    if (!(zn > 0.0f) || !(zf > zn) || !(fovy_degrees > 0.0f && fovy_degrees < 180.0f) || !(aspect > 0.0f))
      throw Error("camera '" + camera + "': need 0 < znear < zfar and 0 < yfov < pi (got yfov=" +
                  std::to_string(fovy_degrees * kPi / 180.0f) + " znear=" + std::to_string(zn) +
                  " zfar=" + std::to_string(zf) + ")");
    p = p * glm::perspective(glm::radians(fovy_degrees), aspect, zn, zf);
  };
  const SceneCamera c = scene.cameras.empty() ? framing_camera(scene, width, height) : scene.cameras.front();
  if (c.perspective) {
    const float zfar = c.zfar > c.znear ? c.zfar : c.znear * 1.0e4f;
    perspective(c.name, c.yfov * 180.0f / kPi, c.znear, zfar);
  } else {
    if (c.xmag == 0.0f || c.ymag == 0.0f || c.znear == c.zfar)
      throw Error("camera '" + c.name + "': the orthographic view volume is empty (xmag, ymag or znear = zfar)");
    p = p * glm::ortho(-c.xmag, c.xmag, -c.ymag, c.ymag, c.znear, c.zfar);
  }
  m.view = glm::inverse(c.world);
  return m;
}

ImageSize camera_image_size(const Scene& scene, int camera_index, int width, int height, bool width_given,
                            bool height_given) {
  ImageSize out{width, height, {}};
  const size_t k = static_cast<size_t>(std::max(camera_index, 0));
  if (k >= scene.cameras.size()) return out;
  const SceneCamera& c = scene.cameras[k];
  if (!c.perspective || !(c.aspect > 0.0f)) return out;
  const double aspect = c.aspect;
  auto dimension = [](double v) {
    return static_cast<int>(std::clamp<double>(std::round(v), 1.0, HardwareConfig::kMaxDimension));
  };
  if (width_given && height_given) {
    if (dimension(width / aspect) != height) {
      char ratio[32];
      std::snprintf(ratio, sizeof ratio, "%.4g", aspect);
      out.note = "camera '" + c.name + "' has aspectRatio " + ratio + "; the image's " + std::to_string(width) + "x" +
                 std::to_string(height) + " is used, with the camera's vertical field of view";
    }
    return out;
  }
  if (height_given) out.width = dimension(height * aspect);
  else out.height = dimension(width / aspect);
  return out;
}

void scene_bounds(const Scene& scene, glm::vec3& lo, glm::vec3& hi) {
  lo = glm::vec3(1e30f);
  hi = glm::vec3(-1e30f);
  for (const SceneMesh& mesh : scene.meshes) {
    if (!(mesh.bounds_min.x <= mesh.bounds_max.x)) continue;
    lo = glm::min(lo, mesh.bounds_min);
    hi = glm::max(hi, mesh.bounds_max);
  }
  for (const SceneLineSet& l : scene.lines)
    for (uint32_t i : l.indices) {
      const glm::vec3 p(l.world * glm::vec4(l.positions[i], 1.0f));
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
}

SceneCamera framing_camera(const Scene& scene, int width, int height) {
  constexpr double kHalfFov = 22.5 * 3.14159265358979323846 / 180.0;
  glm::vec3 lo, hi;
  scene_bounds(scene, lo, hi);
  if (!(lo.x <= hi.x)) lo = hi = glm::vec3(0.0f);
  const glm::dvec3 center = 0.5 * (glm::dvec3(lo) + glm::dvec3(hi));
  const double radius = std::max(0.5 * glm::length(glm::dvec3(hi) - glm::dvec3(lo)), 1e-3);
  const double aspect = static_cast<double>(width) / static_cast<double>(height);
  const double half = std::min(kHalfFov, std::atan(std::tan(kHalfFov) * aspect));  // the narrower half-angle
  const double distance = 1.05 * radius / std::sin(half);
  const glm::dvec3 eye = center + glm::normalize(glm::dvec3(0.0, 0.5, 2.5)) * distance;
  SceneCamera c;
  c.name = "(none: the scene's bounds framed)";
  c.perspective = true;
  c.yfov = static_cast<float>(2.0 * kHalfFov);
  c.znear = static_cast<float>(std::max(distance - 1.5 * radius, 1e-3 * distance));
  c.zfar = static_cast<float>(distance + 1.5 * radius);
  c.world = glm::mat4(glm::inverse(glm::lookAt(eye, center, glm::dvec3(0.0, 1.0, 0.0))));
  return c;
}

// The clipping surface the settings choose: clip.surface names a mesh, "none" turns it off,
// and by default it is the mesh the scene marks as its clip surface (if any).
const SceneMesh* clip_mesh(const Scene& scene, const std::string& name) {
  if (name == "none") return nullptr;
  if (name.empty()) {
    for (const SceneMesh& m : scene.meshes)
      if (m.clip_surface) return &m;
    return nullptr;
  }
  std::string names;
  for (const SceneMesh& m : scene.meshes) {
    if (m.name == name) return &m;
    names += (names.empty() ? "'" : ", '") + m.name + "'";
  }
  throw Error("--set clip.surface: the scene has no mesh named '" + name + "' (meshes: " + names + ")");
}

}  // namespace onyx
