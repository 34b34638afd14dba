#include "scenes/conventions.hpp"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace onyx {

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
  if (!scene.cameras.empty()) {
    const SceneCamera& c = scene.cameras.front();
    if (c.perspective) {
      const float zfar = c.zfar > c.znear ? c.zfar : c.znear * 1.0e4f;
      perspective(c.name, c.yfov * 180.0f / kPi, c.znear, zfar);
    } else {
      if (c.xmag == 0.0f || c.ymag == 0.0f || c.znear == c.zfar)
        throw Error("camera '" + c.name + "': the orthographic view volume is empty (xmag, ymag or znear = zfar)");
      p = p * glm::ortho(-c.xmag, c.xmag, -c.ymag, c.ymag, c.znear, c.zfar);
    }
    m.view = glm::inverse(c.world);
  } else {
    // No camera: look at the scene's bounds from the front, above.
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const SceneMesh& mesh : scene.meshes) {
      lo = glm::min(lo, mesh.bounds_min);
      hi = glm::max(hi, mesh.bounds_max);
    }
    if (scene.meshes.empty()) lo = hi = glm::vec3(0.0f);
    const glm::vec3 center = 0.5f * (lo + hi);
    const float radius = std::max(0.5f * glm::length(hi - lo), 1e-3f);
    perspective("(none: the scene's bounds)", 45.0f, radius * 0.05f, radius * 10.0f);
    m.view = glm::lookAt(center + glm::vec3(0.0f, 0.5f, 2.5f) * radius, center, glm::vec3(0, 1, 0));
  }
  return m;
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
