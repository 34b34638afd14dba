#include "scenes/standard_materials.hpp"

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

// The rules apply to the mesh at all: a material of its own, no specular kind from the file, not
// blended, not a clip surface, and smooth or transmissive.
const SceneMaterial* candidate(const std::vector<SceneMaterial>& materials, const SceneMesh& mesh,
                               const StandardMaterialRules& r) {
  if (mesh.material < 0 || mesh.clip_surface) return nullptr;
  const SceneMaterial& m = materials[static_cast<size_t>(mesh.material)];
  if (m.specular_given || m.is_specular() || m.alpha_mode == AlphaMode::Blend) return nullptr;
  return m.transmission > 0.0f || m.roughness <= r.max_roughness ? &m : nullptr;
}

Variant variant_of(const SceneMaterial& m, const SceneMesh& mesh, const StandardMaterialRules& r, std::string& rule) {
  if (m.transmission > 0.0f) {
    const bool volume = m.thickness > 0.0f && mesh.closed_manifold;
    rule = "transmission " + num(m.transmission) +
           (volume ? ", KHR_materials_volume thickness " + num(m.thickness) + " on a closed mesh: refractive, ior " +
                         num(m.ior)
            : m.thickness > 0.0f ? ", thickness " + num(m.thickness) +
                                       " but the mesh encloses no volume: thin-walled (ior 1, no bending)"
                                 : ", no KHR_materials_volume: thin-walled (ior 1, no bending)");
    return volume ? Variant::Volume : Variant::Thin;
  }
  if (m.metallic >= r.min_metallic) {
    rule = "metallic " + num(m.metallic) + " >= " + num(r.min_metallic) + ", roughness " + num(m.roughness) +
           " <= " + num(r.max_roughness) + ": a mirror tinted by the base colour";
    return Variant::Mirror;
  }
  rule = "metallic " + num(m.metallic) + " < " + num(r.min_metallic) + ", roughness " + num(m.roughness) +
         " <= " + num(r.max_roughness) + ": partially specular, weight F0 at ior " + num(m.ior);
  return Variant::Partial;
}

SceneMaterial specular_material(SceneMaterial m, Variant v) {
  switch (v) {
    case Variant::Mirror:
      m.specular = SpecularKind::Mirror;
      m.reflectance = 1.0f;
      m.specular_tint = glm::vec3(m.base_color);
      break;
    case Variant::Partial: {
      m.specular = SpecularKind::Partial;
      const float f = (m.ior - 1.0f) / (m.ior + 1.0f);
      m.reflectance = std::min(f * f * m.specular_factor, 1.0f);
      m.specular_tint = glm::min(m.specular_color, glm::vec3(1.0f));
      break;
    }
    case Variant::Volume:
    case Variant::Thin:
      m.specular = SpecularKind::Refractive;
      m.transmittance = m.transmission;
      m.specular_tint = glm::vec3(m.base_color);
      if (v == Variant::Thin) m.ior = 1.0f;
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
      scene.materials[static_cast<size_t>(target)] = specular_material(original[static_cast<size_t>(mesh.material)], v);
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
