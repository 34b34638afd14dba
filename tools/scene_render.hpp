// Rendering a loaded glTF scene with what the pipeline has so far: the scene's first camera,
// up to 8 of its lights, and the light accumulation of section 6.1.1 without shadows: an
// ambient pass with normal Z, then one additive pass with depth EQUAL for the lights. Blended
// (alphaMode BLEND) meshes follow, lit in one pass, composited by the sorted transparency method
// of the settings (section 3.3; techniques/transparency.hpp). Specular meshes (mirror, partial,
// refractive) are split into their planar faces and drawn with the specular images of chapter 3
// (techniques/specular.hpp) when the scene is not clipped; in a clipped scene (chapter 8) and
// inside specular images, blended meshes are not drawn in the images and specular faces in a
// clip rendering show their own look.
#pragma once

#include <functional>
#include <string>

#include "pipeline/context.hpp"
#include "scenes/scene.hpp"
#include "techniques/shadow_volumes.hpp"
#include "techniques/specular.hpp"
#include "techniques/transparency.hpp"
#include "techniques/transparency_reference.hpp"
#include "tools/settings.hpp"

namespace onyx {

struct RadiosityReport {  // the radiosity solution of indirect=radiosity (section 6.3)
  size_t patches = 0;
  int shots = 0;
  double unshot_fraction = 0.0;
  int lights_left_out = 0;  // directional lights: not in the solution
  glm::dvec3 ambient{0.0};  // the ambient estimate of the unshot power (radiosity.ambient)
  double ms = 0.0;
};

struct SceneRenderResult {
  int lights_used = 0;
  int lights_ignored = 0;  // beyond the 8 the lighting unit has
  size_t meshes_drawn = 0;
  size_t triangles = 0;
  std::string clip_surface;         // the mesh used as a clipping surface (chapter 8), if any
  size_t transparent_meshes = 0;    // alphaMode BLEND meshes, composited by the transparency method
  TransparencyResult transparency;  // when there were any
  bool specular_active = false;     // the specular images were drawn (specular meshes, specular.enabled)
  size_t specular_faces = 0;
  SpecularResult specular;
  bool shadows_active = false;      // shadow volumes were drawn (shadows.enabled, lights, stencil planes)
  ShadowResult shadows;
  int frames = 1;                   // accumulated frames (soft shadows, antialiasing)
  RadiosityReport radiosity;        // indirect=radiosity
};

// With soft_shadows.samples or aa.samples above 1: lcm(both) frames accumulated (section 6.1.2);
// the result's counts are the first frame's, the shadow counts summed over the frames. With
// indirect=radiosity the radiosity solution comes first, on the scene with its diffuse meshes
// subdivided. progress(stage, done, total) reports both ("radiosity shot", "frame").
// The constant ambient of indirect=constant (the lighting unit's global ambient, times
// lighting.exposure).
inline constexpr float kConstantAmbient = 0.25f;

// A scene material as the lighting unit's (base colour as ambient and diffuse, F0 and the
// Beckmann-matched shininess, Ward's alpha; the emission only in the ambient pass).
Material material_of(const SceneMaterial& m, bool ambient_pass);

// The clipping surface the settings choose (chapter 8): clip.surface names a mesh, "none" turns it
// off, by default the mesh the scene marks; nullptr for none. Throws onyx::Error for an unknown name.
const SceneMesh* clip_mesh(const Scene& scene, const RenderSettings& settings);

SceneRenderResult render_scene(Context& ctx, const Scene& scene, const RenderSettings& settings,
                               const std::function<void(const std::string&, int, int)>& progress = {});

// The projection and modelview (the view) of the scene's first camera for the context's size, or
// a view of the scene's bounds when it has none.
// pixel_jitter: the image moved by that many pixels (antialiasing's camera jitter).
void set_scene_camera(Context& ctx, const Scene& scene, const glm::dvec2& pixel_jitter = glm::dvec2(0.0));

// The specular face k of a specular mesh (geometry and material; no draw callbacks), and every
// specular face of the scene in the order render_scene numbers them (meshes in file order, an
// alphaMode BLEND or clip-surface mesh skipped).
SpecularFace specular_face_of(const Scene& scene, const SceneMesh& mesh, size_t k);
std::vector<SpecularFace> scene_specular_faces(const Scene& scene);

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
