// The reference ray tracer (issue 9, chapter 7's "comparable ray-traced image"): the ground truth
// that onyx's multipass images are measured against (`onyx reference SCENE --out ref.exr`, then
// `onyx compare onyx.png ref.exr`). It renders the same glTF scene under the same conventions as
// the scene renderer (techniques/frame/scene_render.cpp: its camera, lights, materials, ambient term,
// specular weights and translucency fog), with exact visibility and exact optics instead of the
// pipeline's approximations. Embree 3 casts the rays (one build thread, the SSE2 kernels, as the
// radiosity preprocess: the same answer on every machine). No Context: a CPU library.
//
// What it models, per camera sample (docs/reference.md has the full list and what it leaves out):
// - primary rays through pixel centres, or with spp > 1 stratified sub-pixel positions (a
//   stratified pattern seeded per pixel) averaged with a box filter;
// - per hit, the lighting unit's equation (raster/lighting.hpp's light_vertex, called with the
//   scene renderer's lights, materials and light model: two-sided, local viewer) per pixel, with
//   the interpolated normal, the texture's bilinear base colour (MODULATE), emission and the
//   constant ambient; every light times its visible fraction (shadow rays; a disc of
//   soft_shadows.radius sampled with soft_shadows.samples > 1), glass passing its transmittance
//   (times its texture and, with reference.blend_shadows, its tint), an alphaMode BLEND mesh none
//   or, with reference.blend_shadows (the frame's shadows.filtered), (1 - alpha) + alpha x base
//   colour (a textured one texel by texel: Scene::filter_textures);
//   one bounce of each light off every mirror and partially specular face (the exact virtual
//   light, clipped by the face's outline);
// - mirrors and partially specular faces (front side): Whitted reflection, w x reflected +
//   (1 - w) x local; refractive faces: Snell's law with the material's ior, total internal
//   reflection as a reflection, w = the transmittance; the translucency fog over the distance
//   travelled beyond the first translucent face, and its shear as refracted rays with jittered
//   directions. Paths are followed to the reference's own limits (reference.depth: by default
//   until their weight falls below kReferenceWeightThreshold, at most kMaxReferenceDepth events),
//   never to the frame's reflection.depth;
// - alphaMode BLEND surfaces composited along every ray, sorted by distance;
// - optionally (reference.indirect=path, reference.glossy=on) path-traced diffuse
//   interreflection and glossy reflection sampled from Ward's BRDF.
// The colour of every surface is clamped to [0, 1] per channel as the lighting unit clamps it
// (the range of the pipeline's 8-bit buffers), so every composite stays in [0, 1]; the final
// colour is clamped too. Light gathered by the indirect and glossy rays is not clamped.
//
// The reference reads the frame's settings for what the scene is (camera, lights, materials, the
// local model and the ambient term: ReferenceSettings), never for the frame's approximations
// (reflection.depth, translucency.samples, the number of soft-shadow samples, Gouraud shading,
// ...): a sweep of those is measured against one reference.
//
// Determinism: every random choice comes from a counter-based generator keyed by the seed, the
// pixel and the sample, so the image has the same bits for any thread count and tile order.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "pipeline/api.hpp"
#include "scenes/scene.hpp"
#include "techniques/frame/settings.hpp"

namespace onyx {

inline constexpr int kMaxReferenceSpp = 4096;

struct ReferenceOptions {
  int width = 512;  // 1..HardwareConfig::kMaxDimension
  int height = 512;
  int spp = 1;      // camera samples per pixel, 1..kMaxReferenceSpp
  int threads = 0;  // worker threads; 0 = std::thread::hardware_concurrency()
  int tile = 16;    // tile side in pixels, 1..256 (the image does not depend on it)
  // Another stream of random numbers (mixed into every pixel's key): images of different streams
  // are independent estimates of the same image (onyx sweep measures the reference's noise so).
  uint64_t stream = 0;
  // Called after each finished tile with (tiles done, tiles in all), from the worker threads,
  // one call at a time.
  std::function<void(int done, int total)> progress;
};

// Rays cast, by kind. A shadow ray is one segment tested (a ray passing glass or a blended
// surface continues and counts once per surface it meets).
struct ReferenceRayCounts {
  uint64_t camera = 0;
  uint64_t specular = 0;  // reflected and refracted rays (total internal reflection included)
  uint64_t shadow = 0;
  uint64_t indirect = 0;  // reference.indirect=path
  uint64_t glossy = 0;    // reference.glossy=on
  uint64_t total() const { return camera + specular + shadow + indirect + glossy; }
  // Not rays: the deepest specular level a path reached, and the paths stopped at
  // kMaxReferenceDepth with their weight still above the threshold (reference.depth=auto).
  int deepest = 0;
  uint64_t capped = 0;
  void add(const ReferenceRayCounts& o);
};

// What the reference made of the settings (for --stats).
// The settings as the reference reads them: everything its image depends on, resolved (auto
// words decided, settings that do not apply at their defaults). Two RenderSettings with equal
// ReferenceSettings give the same reference image; onyx sweep names a swept key that changes it.
struct ReferenceSettings {
  // ---- what the scene is, shared with the frame ----
  int camera_index = 0;  // camera.*
  std::optional<glm::dvec3> camera_position, camera_target;
  double camera_fov = -1.0;
  bool auto_materials = true;  // specular.auto, specular.auto_metallic, specular.auto_roughness
  float auto_metallic = 0.9f;
  float auto_roughness = 0.1f;
  std::string clip_surface;    // clip.surface (left out of the scene)
  float exposure = -1.0f;      // lighting.exposure (-1: auto)
  bool default_lights = true;  // lighting.default_lights
  SpecularModel lighting_model = SpecularModel::Blinn;
  ReferenceIndirect indirect = ReferenceIndirect::Constant;  // reference.indirect resolved (never Auto)
  int bounces = 0;                                           // diffuse bounces (indirect Path; else 0)
  bool glossy = false;                                       // reference.glossy
  bool blend_shadows = true;                                 // reference.blend_shadows resolved (never auto)
  double light_radius = 0.0;  // > 0: each point light is a disc of this radius (soft_shadows.samples > 1)
  double shear_scale = 1.0;   // translucency.shear
  double fog_max = -1.0;      // translucency.fog_max
  uint64_t seed = 1;
  // ---- the reference's own limits ----
  int depth = -1;         // reference.depth: specular events; -1: auto (the weight threshold, the cap)
  int soft_samples = 1;   // reference.soft_samples on a disc light (1 with point lights)
  int shear_samples = 0;  // reference.shear_samples: N the multipass's shears; 0: auto
  bool fresnel = true;    // specular.fresnel: a thin wall's own reflection over its transmission
  bool operator==(const ReferenceSettings&) const = default;
  // The frame's settings that say what the scene is (camera, standard materials, default lights,
  // exposure): prepare_scene's input, the frame's approximations at their defaults.
  RenderSettings scene_settings() const;
};
ReferenceSettings reference_settings(const RenderSettings& s);

struct ReferenceModel {
  ReferenceIndirect indirect = ReferenceIndirect::None;  // none, constant or path (never auto)
  float ambient = 0.0f;                                  // the constant ambient level (indirect "constant")
  float exposure = 1.0f;                                 // lighting.exposure as used (auto resolved)
  int bounces = 0;                                       // diffuse bounces (indirect "path")
  bool glossy = false;
  // The filtered shadows' rule (docs/shadows.md): a BLEND mesh passes (1 - alpha) + alpha x base
  // colour, glass its transmittance times its tint; else BLEND meshes pass all, glass untinted.
  bool blend_shadows = true;
  int depth = -1;        // reference.depth: specular events; -1: auto (weight threshold and cap)
  int soft_samples = 1;  // shadow rays per light and shading point
  double soft_radius = 0.0;
  int shear_samples = 1;   // refracted rays at a sheared translucent face (1: no shear)
  bool own_shears = true;  // the shears drawn per camera sample (auto), else the multipass's
  int lights_used = 0;
  int lights_ignored = 0;  // beyond the lighting unit's 8, as the scene renderer
  size_t meshes = 0;
  size_t triangles = 0;
  size_t specular_faces = 0;
  std::string clip_surface;  // a clip surface left out (chapter 8's clipping is not modelled)
};

struct ReferenceResult {
  ColorImage image;  // RGBA32F, rows bottom to top as Context::read_color gives them; alpha 1
  ReferenceRayCounts rays;
  ReferenceModel model;
  int threads = 1;
  double ms = 0.0;  // time taken: render_reference's includes building the tracer, render's not
};

// A ray: origin + t direction for t in [tmin, tmax]; direction of unit length.
struct ReferenceRay {
  glm::dvec3 origin{0.0};
  glm::dvec3 direction{0.0, 0.0, -1.0};
  double tmin = 0.0;
  double tmax = 1e30;
};

// One surface on a ray's specular path (ReferenceTracer::specular_path).
enum class ReferenceEvent : uint8_t {
  Reflection,               // a mirror or partially specular face's front: the reflected ray goes on
  Refraction,               // a refractive face: the refracted ray goes on
  TotalInternalReflection,  // a refractive face beyond the critical angle: reflected
  Surface,                  // any other surface, or a specular face past reference.depth: the path ends
  Miss,                     // nothing hit: the path ends
};

struct ReferencePathVertex {
  ReferenceEvent event = ReferenceEvent::Miss;
  glm::dvec3 position{0.0};   // the hit (Miss: none)
  glm::dvec3 direction{0.0};  // the ray leaving it (Reflection, Refraction, TIR), else the incoming
  std::string mesh;           // the mesh hit
};

// The scene prepared for tracing: the settings applied (exposure, ambient, specular depth, soft
// shadows), the acceleration structure built. Thread-safe once built. Throws onyx::Error naming
// the problem: an unknown clip.surface mesh, an Embree failure, a size out of range.
class ReferenceTracer {
 public:
  ReferenceTracer(const Scene& scene, const RenderSettings& settings, int width, int height);
  ~ReferenceTracer();
  ReferenceTracer(const ReferenceTracer&) = delete;
  ReferenceTracer& operator=(const ReferenceTracer&) = delete;

  const ReferenceModel& model() const;
  // The camera ray through window position (x, y) (GL's: pixel (i, j) has its centre at
  // (i + 0.5, j + 0.5), row 0 at the bottom), from the near plane to the far plane of the camera
  // set_scene_camera sets up.
  ReferenceRay camera_ray(double x, double y) const;
  // The colour a camera sample sees along `ray`, clamped to [0, 1]; `key` seeds its random
  // choices (soft-shadow samples, indirect and glossy directions).
  glm::dvec3 radiance(const ReferenceRay& ray, uint64_t key, ReferenceRayCounts* counts = nullptr) const;
  // The path of `ray` through the specular faces: each surface met, following the reflected or
  // refracted ray, to reference.depth's limits (blended surfaces are passed).
  std::vector<ReferencePathVertex> specular_path(const ReferenceRay& ray) const;
  // Every pixel, on opt.threads threads (opt.width and opt.height must be the tracer's).
  ReferenceResult render(const ReferenceOptions& opt) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Checks the options (throws onyx::Error naming the field and value), builds the tracer, renders.
ReferenceResult render_reference(const Scene& scene, const RenderSettings& settings, const ReferenceOptions& opt);
void validate(const ReferenceOptions& opt);

}  // namespace onyx
