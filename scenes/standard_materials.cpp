#include "scenes/standard_materials.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <utility>

#include "pipeline/api.hpp"

namespace onyx {
namespace {

std::string num(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
  return buf;
}

// What a material would be on a given mesh (before the planar test).
enum class Variant : uint8_t { None, Mirror, Partial, Volume, Thin };

// KHR_materials_clearcoat's layer: a dielectric of ior 1.5 (the extension fixes it), so its
// normal-incidence reflectance is ((1.5 - 1) / (1.5 + 1))^2 = 0.04, times the coat factor.
bool smooth_coat(const SceneMaterial& m, const StandardMaterialRules& r) {
  return m.clearcoat > 0.0f && m.clearcoat_roughness <= r.max_roughness;
}
constexpr float kCoatF0 = 0.04f;

// The rules apply to the mesh at all: a material of its own, no specular kind from the file, not
// blended, not a clip surface, and smooth or transmissive.
const SceneMaterial* candidate(const std::vector<SceneMaterial>& materials, const SceneMesh& mesh,
                               const StandardMaterialRules& r) {
  if (mesh.material < 0 || mesh.clip_surface) return nullptr;
  const SceneMaterial& m = materials[static_cast<size_t>(mesh.material)];
  if (m.specular_given || m.is_specular() || m.alpha_mode == AlphaMode::Blend) return nullptr;
  return m.transmission > 0.0f || m.roughness <= r.max_roughness || smooth_coat(m, r) ? &m : nullptr;
}

Variant variant_of(const SceneMaterial& m, const SceneMesh& mesh, const StandardMaterialRules& r, std::string& rule) {
  if (m.transmission > 0.0f) {
    const bool volume = m.thickness > 0.0f && mesh.closed_manifold;
    rule = "transmission " + num(m.transmission) +
           (volume ? ", KHR_materials_volume thickness " + num(m.thickness) + " on a closed mesh: refractive, ior " +
                         num(m.ior)
            : m.thickness > 0.0f ? ", thickness " + num(m.thickness) +
                                       " but the mesh encloses no volume: thin-walled (ior 1, no bending)"
                                 : ", no KHR_materials_volume: thin-walled (ior 1, no bending)") +
           (volume ? "" : ", its Fresnel reflection F0 at ior " + num(m.ior) + " a second image");
    return volume ? Variant::Volume : Variant::Thin;
  }
  const std::string coat =
      smooth_coat(m, r) ? ", clear coat " + num(m.clearcoat) + " (roughness " + num(m.clearcoat_roughness) + ")" : "";
  if (m.roughness > r.max_roughness) {  // only the coat is smooth
    rule = "roughness " + num(m.roughness) + " > " + num(r.max_roughness) + coat +
           ": partially specular, the coat's weight 0.04 x " + num(m.clearcoat) + ", untinted";
    return Variant::Partial;
  }
  if (m.metallic >= r.min_metallic) {
    rule = "metallic " + num(m.metallic) + " >= " + num(r.min_metallic) + ", roughness " + num(m.roughness) +
           " <= " + num(r.max_roughness) + ": a mirror tinted by the base colour";
    return Variant::Mirror;
  }
  rule = "metallic " + num(m.metallic) + " < " + num(r.min_metallic) + ", roughness " + num(m.roughness) +
         " <= " + num(r.max_roughness) + coat + ": partially specular, weight F0 at ior " + num(m.ior) +
         (coat.empty() ? "" : " under the coat's");
  return Variant::Partial;
}

SceneMaterial specular_material(SceneMaterial m, Variant v, const StandardMaterialRules& r) {
  switch (v) {
    case Variant::Mirror:
      m.specular = SpecularKind::Mirror;
      m.reflectance = 1.0f;
      m.specular_tint = glm::vec3(m.base_color);
      break;
    case Variant::Partial: {
      m.specular = SpecularKind::Partial;
      // The base's own smooth reflection (none when only the coat is smooth), then the coat over
      // it: the coat reflects wc, the base wb of the 1 - wc the coat lets through, and the
      // image's tint is the two's colours weighted by their shares.
      const float f = (m.ior - 1.0f) / (m.ior + 1.0f);
      const float wb = m.roughness <= r.max_roughness ? std::min(f * f * m.specular_factor, 1.0f) : 0.0f;
      const glm::vec3 tb = glm::min(m.specular_color, glm::vec3(1.0f));
      const float wc = smooth_coat(m, r) ? kCoatF0 * m.clearcoat : 0.0f;
      m.reflectance = wc + (1.0f - wc) * wb;
      m.specular_tint =
          m.reflectance > 0.0f ? (glm::vec3(wc) + (1.0f - wc) * wb * tb) / m.reflectance : glm::vec3(1.0f);
      if (wc == 0.0f) m.specular_tint = tb;  // no coat: the base's tint exactly
      break;
    }
    case Variant::Volume:
    case Variant::Thin:
      m.specular = SpecularKind::Refractive;
      m.transmittance = m.transmission;
      m.specular_tint = glm::vec3(m.base_color);
      if (v == Variant::Thin) {
        // The thin wall's Fresnel reflection at normal incidence, from the file's ior, before the
        // wall's ior becomes 1 (seen through without bending). glTF's thin-walled BTDF reflects
        // the same F0 on either side.
        const float f = (m.ior - 1.0f) / (m.ior + 1.0f);
        m.surface_reflectance = std::min(f * f * m.specular_factor, 1.0f);
        m.surface_reflection_tint = glm::min(m.specular_color, glm::vec3(1.0f));
        m.ior = 1.0f;
      }
      break;
    case Variant::None: break;
  }
  return m;
}

}  // namespace

std::vector<MaterialDecision> apply_standard_materials(Scene& scene, const StandardMaterialRules& rules) {
  std::vector<MaterialDecision> out;
  if (!rules.enabled) return out;
  const std::vector<SceneMaterial> original = scene.materials;  // before any change
  std::map<std::pair<int, Variant>, int> index;                 // (material, variant) -> the material drawn
  std::map<int, bool> in_place;                                 // material i already stands for one variant
  for (SceneMesh& mesh : scene.meshes) {
    const SceneMaterial* cm = candidate(original, mesh, rules);
    if (!cm) continue;
    const SceneMaterial& m = *cm;
    MaterialDecision d;
    Variant v = variant_of(m, mesh, rules, d.rule);
    d.mesh = mesh.name;
    d.source = mesh.source;
    d.material = m.name;
    try {
      build_planar_faces(mesh);
    } catch (const Error& e) {
      mesh.faces.clear();
      d.refused = e.what();
      v = Variant::None;
    }
    const std::pair<int, Variant> key{mesh.material, v};
    auto it = index.find(key);
    if (it == index.end()) {
      int target = mesh.material;
      if (in_place[mesh.material]) {
        target = static_cast<int>(scene.materials.size());
        scene.materials.push_back(original[static_cast<size_t>(mesh.material)]);
      }
      in_place[mesh.material] = true;
      scene.materials[static_cast<size_t>(target)] =
          specular_material(original[static_cast<size_t>(mesh.material)], v, rules);
      it = index.emplace(key, target).first;
    }
    mesh.material = it->second;
    d.kind = v == Variant::None ? SpecularKind::None : scene.materials[static_cast<size_t>(mesh.material)].specular;
    out.push_back(std::move(d));
  }
  return out;
}

bool has_standard_material_candidates(const Scene& scene, const StandardMaterialRules& rules) {
  if (!rules.enabled) return false;
  for (const SceneMesh& mesh : scene.meshes)
    if (candidate(scene.materials, mesh, rules)) return true;
  return false;
}

}  // namespace onyx
