// Rendering a loaded glTF scene with what the pipeline has so far: the scene's first camera,
// up to 8 of its lights, and the light accumulation of section 6.1.1 without shadows: an
// ambient pass with normal Z, then one additive pass with depth EQUAL for the lights. Blended
// (alphaMode BLEND) meshes follow, lit in one pass, composited by the sorted transparency method
// of the settings (section 3.3; techniques/transparency.hpp). Specular materials are drawn with
// their base colour until the specular techniques (issue 5) land.
#pragma once

#include <string>

#include "pipeline/context.hpp"
#include "scenes/scene.hpp"
#include "techniques/transparency.hpp"
#include "techniques/transparency_reference.hpp"
#include "tools/settings.hpp"

namespace onyx {

struct SceneRenderResult {
  int lights_used = 0;
  int lights_ignored = 0;  // beyond the 8 the lighting unit has
  size_t meshes_drawn = 0;
  size_t triangles = 0;
  std::string clip_surface;         // the mesh used as a clipping surface (chapter 8), if any
  size_t transparent_meshes = 0;    // alphaMode BLEND meshes, composited by the transparency method
  TransparencyResult transparency;  // when there were any
};

SceneRenderResult render_scene(Context& ctx, const Scene& scene, const RenderSettings& settings);

// For studies: render_scene with the transparency step replaced by capture_reference, so the
// result holds the scene's opaque image and every transparent fragment in front of it (empty
// when the scene has no blended meshes); ReferenceComposite::composite(k) then gives the exact
// composite of the nearest k layers. Colour buffer 0 holds the opaque image afterwards.
ReferenceComposite capture_scene_reference(Context& ctx, const Scene& scene, const RenderSettings& settings);

// The bundled scenes: names of scenes/data/*.gltf in the source tree, sorted.
std::vector<std::string> bundled_scene_names();
// A bundled name (e.g. "bathroom") to its path; a path ending in .gltf or .glb is returned as
// is. Throws onyx::Error listing the bundled names for an unknown name.
std::string resolve_scene(const std::string& name_or_path);

}  // namespace onyx
