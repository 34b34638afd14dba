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
// - lines and points (glTF's LINES, LINE_STRIP, LINE_LOOP and POINTS) after the opaque meshes:
//   lines with the pipeline's lines, lit in one pass where they have normals and unlit (base
//   colour x COLOR_0) where they have none, as glTF says; points as screen-aligned squares of
//   points.size pixels, unlit.
// - inside specular images, the blended meshes sorted back to front per mesh and blended
//   (transparency.in_images; the primary image uses transparency.method).
// Not drawn: blended meshes inside a clipped frame; specular faces in a clipped frame show their
// own look; lines and points inside specular images and clipped frames.
#pragma once

#include <functional>
#include <string>

#include "pipeline/api.hpp"
#include "scenes/conventions.hpp"
#include "scenes/scene.hpp"
#include "techniques/frame/exposure.hpp"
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

// What render_scene made of the file before drawing it (prepare_scene).
struct ScenePreparation {
  std::vector<MaterialDecision> materials;  // specular.auto's candidates (scenes/standard_materials.hpp)
  bool default_lights = false;              // the scene had no lights: the default rig was added
  std::string camera;                       // the view: the camera's name, or the framing, or the override
  float exposure = 1.0f;                    // lighting.exposure as used (auto: frame_exposure's meter)
  ExposureMeter meter;                      // what the meter measured (lighting.exposure=auto)
};

// The scene as the frame draws it, for a width x height image (render_scene and the reference ray
// tracer call it, so both see one scene):
// - the camera: camera.index picks the scene camera (moved to the front; an index past the last
//   is an error naming how many there are); camera.position, camera.target and camera.fov
//   replace its placement (a scene without cameras starts from framing_camera);
// - specular.auto: apply_standard_materials;
// - a scene with something to draw and no lights, with lighting.default_lights on: the default
//   rig. From the camera (its eye E, looking at the scene's centre C from distance d, right
//   vector R, up U): a key point light at E + 0.5 d R + 0.5 d U, of 0.6 pi |key - C|^2 cd (an
//   illuminance of 0.6 pi lux at the centre, where a diffuse albedo rho shows 0.6 rho at exposure
//   1), and a fill, a directional light of 0.2 pi lux shining from E - d R + 0.2 d U towards C.
//   Both cast shadows (every light does with shadows.enabled).
// The exposure is not chosen here: frame_exposure (techniques/frame/exposure.hpp) meters the
// prepared scene.
// Returns false (out untouched) when nothing applies: the scene is drawn as it is.
bool prepare_scene(const Scene& in, const RenderSettings& settings, int width, int height, Scene& out,
                   ScenePreparation& report);

// The exposure render_scene uses for `input` under `settings` at width x height: lighting.exposure
// as set, or with auto (-1) frame_exposure's meter on the scene as prepare_scene makes it. onyx
// view meters once and pins the value it returns (lighting.exposure=VALUE) while the camera moves.
float scene_exposure(const Scene& input, const RenderSettings& settings, int width, int height,
                     ExposureMeter* meter = nullptr);

// The camera the frame looks through for `settings` at width x height (camera.* applied; the
// framing camera for a scene without cameras): onyx view starts its navigation from it.
SceneCamera view_camera(const Scene& scene, const RenderSettings& settings, int width, int height);

// One technique's needs of the hardware, as the frame will check them (Context::require).
struct TechniqueRequirement {
  std::string technique;
  Requirements req;
};

// What render_scene will need for `input` (prepared as prepare_scene does) under `settings` at
// width x height: the frame itself (one Z buffer, colour buffer 0), shadow volumes (8 stencil
// bits: the frame counts around SHAD_ZERO and keeps the specular recursion below SHAD_MIN),
// specular images (specular_stencil_bits of reflection.depth; the accumulation buffer for sheared
// translucent faces), the transparency method for the blended meshes, a clipping surface, and
// the jittered frames of soft shadows and antialiasing (the accumulation buffer). Only what the
// scene has: a scene without lights needs no stencil planes for shadows.
std::vector<TechniqueRequirement> frame_requirements(const Scene& input, const RenderSettings& settings, int width,
                                                     int height);

// What the frame's techniques find in `input`, prepared as prepare_scene does under `settings` at
// width x height (frame_requirements counts the same): the meshes drawn opaque and the blended
// (alphaMode BLEND) ones, the clipping surface apart; the specular faces; the lights, the default
// rig included.
struct SceneContents {
  size_t opaque_meshes = 0;
  size_t blended_meshes = 0;
  size_t specular_faces = 0;
  size_t lights = 0;
  bool clip_surface = false;  // the mesh marked as one, or clip.surface's
};
SceneContents scene_contents(const Scene& input, const RenderSettings& settings, int width, int height);

// `hw` with every field a requirement names set to the least that meets them all (colour buffers,
// Z buffers, stencil bits, RGBA32F colour or RGBA8, the accumulation buffer or none), except the
// keys in `pinned` (HardwareConfig::set's names, given with --hw), which are kept as they are (a
// shortfall is then refused by Context::require as before).
HardwareConfig fit_hardware(HardwareConfig hw, const std::vector<TechniqueRequirement>& reqs,
                            const std::vector<std::string>& pinned);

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
  ScenePreparation prepared;  // prepare_scene's report
  size_t line_segments = 0;   // LINES, LINE_STRIP and LINE_LOOP primitives' segments drawn
  size_t points = 0;          // POINTS drawn (screen-aligned squares of points.size pixels)
  // The blended meshes inside specular images (transparency.in_images): levels composited by the
  // transparency method inside the level's stencil area, levels by the mesh-level sort, and why
  // the sort (the method cannot run there, or the hardware has no room for it).
  struct InImages {
    int64_t by_method = 0;
    int64_t by_sort = 0;
    std::string sort_reason;
  } blended_in_images;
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
