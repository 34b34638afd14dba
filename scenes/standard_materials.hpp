// glTF's standard materials as onyx's techniques ("model only what a scene requires"): a file
// without extras.onyx gets its mirrors, glass and glossy floors from its PBR parameters.
//
// The rules, for a material whose extras.onyx names no specular kind, on an opaque or MASK mesh
// that is not a clipping surface (a BLEND mesh keeps its blended look):
//   transmission > 0 (KHR_materials_transmission):
//     with KHR_materials_volume (thicknessFactor > 0) on a closed mesh: refractive, the
//       dissertation's glass (section 3.2), ior from KHR_materials_ior (default 1.5);
//     otherwise thin-walled (glTF: no volume, or a surface that encloses none): refractive with
//       ior 1, seen through without bending. Not drawn: the Fresnel reflection of a thin pane
//       (a face is one kind of specular image; onyx draws the transmitted one);
//     either way the transmittance is the transmission factor and the image is tinted by the
//     base colour (glTF: transmitted light is filtered by the base colour).
//   metallic >= specular.auto_metallic and roughness <= specular.auto_roughness: a mirror, its
//     image tinted by the base colour (a metal's F0, glTF's metal Fresnel at normal incidence).
//   metallic < specular.auto_metallic and roughness <= specular.auto_roughness: partially
//     specular, a constant weight F0 = ((ior - 1) / (ior + 1))^2 x specularFactor (0.04 at ior
//     1.5), tinted by specularColorFactor: a constant, the normal-incidence Fresnel, not a
//     weight at the view angle (the multipass blends one weight per face).
//   a clear coat (KHR_materials_clearcoat, factor c > 0, coat roughness <= specular.auto_roughness)
//     on an opaque dielectric or a rough metal: partially specular; the coat's weight is
//     wc = 0.04 c (its fixed ior 1.5), untinted; under a coat a smooth dielectric's own weight wb
//     adds as wc + (1 - wc) wb with the tint weighted by the shares. A smooth metal stays a mirror
//     and a transmitter stays what its transmission makes it (the coat is not drawn on either).
// A candidate mesh must meet build_planar_faces's rule (scenes/scene.hpp); one that does not (a
// curved mirror, a finely tessellated sphere of glass) keeps its own look, with the reason in
// the report. A candidate on a material shared with a planar mesh gets its own copy of the
// material without the specular kind.
#pragma once

#include <string>
#include <vector>

#include "scenes/scene.hpp"

namespace onyx {

struct StandardMaterialRules {
  bool enabled = true;         // specular.auto
  float min_metallic = 0.9f;   // specular.auto_metallic: at least this metallic is a mirror
  float max_roughness = 0.1f;  // specular.auto_roughness: at most this rough is specular
};

// One candidate mesh and what became of it.
struct MaterialDecision {
  std::string mesh;                        // the mesh's name
  std::string source;                      // nodes[n] meshes[i].primitives[p]
  std::string material;                    // the material's name
  SpecularKind kind = SpecularKind::None;  // what it is drawn as (None: its own look)
  std::string rule;                        // the rule that chose it, e.g. "metallic 1 >= 0.9, roughness 0 <= 0.1"
  std::string refused;                     // why a candidate keeps its own look (empty when it became specular)
};

// Applies the rules (nothing when !rules.enabled) to a finalized scene: materials gain their
// specular kind, weight, ior and tint; candidate meshes gain their planar faces. Returns every
// candidate mesh, in mesh order.
std::vector<MaterialDecision> apply_standard_materials(Scene& scene, const StandardMaterialRules& rules);
// Whether apply_standard_materials has a candidate mesh in the scene (a cheap test before a copy).
bool has_standard_material_candidates(const Scene& scene, const StandardMaterialRules& rules);

}  // namespace onyx
