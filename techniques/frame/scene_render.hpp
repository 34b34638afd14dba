// The scene frame (chapter 5's drawwindow): a loaded glTF scene rendered through the techniques.
// The scene's first camera (scenes/conventions.hpp), up to 8 of its lights, and per frame:
// - the light accumulation of section 6.1.1: an ambient pass (or the indirect term of section
//   6.3: a constant ambient, or the radiosity solution), then per light an additive depth-EQUAL
//   pass, with shadow volumes counted around SHAD_ZERO where the scene has stencil planes
//   (chapter 4, techniques/shadow_volumes.hpp), light from mirrors and through glass by light
//   volumes;
// - the specular images of chapter 3 (techniques/specular.hpp): mirrors, partially specular and
//   refractive planar faces drawn from virtual viewpoints, recursively, the stencil buffer as the
//   recursion counter (section 5.2), each level lit and shadowed like the primary image;
// - the blended (alphaMode BLEND) meshes, composited by the sorted transparency method of the
//   settings (section 3.3, techniques/transparency.hpp);
// - a clipping or transparency surface (chapter 8, techniques/clip_surface.hpp) when the scene
//   marks one or clip.surface names one;
// - with soft_shadows.samples or aa.samples above 1, whole frames jittered and accumulated
//   (section 6.1.2, techniques/accumulated_frames.hpp).
// Not drawn: blended meshes inside specular images and inside a clipped frame; specular faces in a
// clipped frame show their own look.
#pragma once

#include <functional>
#include <string>

#include "pipeline/api.hpp"
#include "scenes/conventions.hpp"
#include "scenes/scene.hpp"
#include "techniques/frame/settings.hpp"
#include "techniques/shadow_volumes.hpp"
#include "techniques/specular.hpp"
#include "techniques/transparency.hpp"
#include "techniques/transparency_reference.hpp"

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
  bool shadows_active = false;  // shadow volumes were drawn (shadows.enabled, lights, stencil planes)
  ShadowResult shadows;
  int frames = 1;             // accumulated frames (soft shadows, antialiasing)
  RadiosityReport radiosity;  // indirect=radiosity
};

// With soft_shadows.samples or aa.samples above 1: lcm(both) frames accumulated (section 6.1.2);
// the result's counts are the first frame's, the shadow counts summed over the frames. With
// indirect=radiosity the radiosity solution comes first, on the scene with its diffuse meshes
// subdivided. progress(stage, done, total) reports both ("radiosity shot", "frame").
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

}  // namespace onyx
