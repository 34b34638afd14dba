// The --set settings of `onyx render`, shared by the built-in demo and the glTF scenes.
#pragma once

#include <map>
#include <string>

#include "techniques/shadow_volumes.hpp"
#include "techniques/specular.hpp"
#include "techniques/sample_pattern.hpp"
#include "techniques/transparency.hpp"
#include "pipeline/api.hpp"

namespace onyx {

struct RenderSettings {
  // ---- sorted transparency (section 3.3) ----
  bool method_set = false;                               // transparency.method given
  TransparencyMethod method = TransparencyMethod::Btf2;  // transparency.method
  int max_iterations = 16;                               // transparency.max_iterations
  bool shrink = true;                                    // transparency.shrink=on|off
  // The demo's first spelling of the method (kept): transparency.variant / .order / .zbuffer.
  bool two_pass = true;
  std::string order = "back-to-front";
  TransparencyMethod ftb = TransparencyMethod::FtbTz;
  // ---- clipping and transparency surfaces (chapter 8), scenes only ----
  std::string clip_surface;         // clip.surface=MESH|none; empty: the scene's marked clip surface
  std::string clip_mode = "clip";   // clip.mode=clip|transparent
  float clip_alpha = 0.3f;          // clip.alpha: opacity of the geometry a transparency surface reveals
  bool clip_wireframe = true;       // clip.wireframe=on|off
  // ---- specular surfaces (chapter 3), scenes only ----
  SpecularOptions specular;  // specular.enabled, reflection.depth, refraction.*, translucency.*
  // ---- shadow volumes (chapter 4), scenes only ----
  ShadowOptions shadows;  // shadows.enabled, shadows.method, shadows.two_sided
  bool light_volumes = true;  // light_volumes.enabled: light from mirrors and through glass (section 4.3)
  bool light_filter = true;   // light_volumes.filter: glass's texture filters its light (figure 4.14)
  int specular_bounces = 1;   // shadows.specular_bounces: mirror bounces the light takes, 0..2
  int clip_levels = 2;        // light_volumes.clip_levels: a two-bounce light volume's faces intersected
  // ---- illumination (chapter 6), scenes only ----
  SpecularModel lighting_model = SpecularModel::Blinn;  // lighting.model
  // lighting.per_pixel: -1 auto (per pixel for ward only), 0 off, 1 on (the per_pixel_lighting extension)
  int per_pixel = -1;
  bool per_pixel_lighting() const { return per_pixel < 0 ? lighting_model == SpecularModel::Ward : per_pixel == 1; }
  // Soft shadows and antialiasing (section 6.1.2): whole frames with jittered lights and camera,
  // accumulated. soft_shadows.jitter is shadows.jitter.
  int soft_samples = 1;                                  // soft_shadows.samples
  SamplePattern soft_pattern = SamplePattern::Stratified;  // soft_shadows.pattern
  double soft_radius = 0.15;                             // soft_shadows.radius: the area light's radius
  int aa_samples = 1;                                    // aa.samples
  SamplePattern aa_pattern = SamplePattern::Stratified;  // aa.pattern
  // The ambient term (section 6.3): indirect=none|constant|radiosity.
  std::string indirect = "constant";
  int radiosity_shots = 200;            // radiosity.shots: shooting iterations after the first bounce (0: to 0.1% unshot)
  double radiosity_patch = 0.35;        // radiosity.patch: diffuse meshes subdivided to edges of at most this (scene units)
  bool radiosity_image = false;         // radiosity.apply=image: added in image space instead of the first pass
  bool radiosity_ambient = true;        // radiosity.ambient: Cohen et al.'s estimate of the unshot light added
  float exposure = 1.0f;                // lighting.exposure: every light, emission and the ambient scaled
  // ---- the reference ray tracer (bench/reference: onyx reference), ignored by onyx render ----
  std::string reference_indirect = "auto";  // reference.indirect=auto|none|constant|path
  int reference_bounces = 2;                // reference.bounces: diffuse bounces of reference.indirect=path, 1..16
  bool reference_glossy = false;            // reference.glossy=on|off: glossy reflection sampled from Ward's BRDF
  bool reference_blend_shadows = false;     // reference.blend_shadows=on|off: BLEND surfaces pass 1 - alpha of the light
  // ---- the demo ----
  bool wireframe = false;         // demo.wireframe=on|off: outline the transparent quads
  std::string texture;            // demo.texture=off|checker|FILE: texture the floor (modulate)
  std::string fog = "off";        // demo.fog=off|linear|exp|exp2
  std::string lighting = "off";   // demo.lighting=off|gouraud|per-pixel: a spot and a sun

  // The method in effect: transparency.method, else the demo's order/variant/zbuffer.
  TransparencyMethod effective_method() const;
  TransparencyOptions transparency_options() const;
};

// Known --set keys with their help text.
const std::map<std::string, std::string>& setting_help();
// Applies one --set key=value; throws onyx::Error naming the key or value.
void apply_setting(RenderSettings& s, const std::string& key, const std::string& value);

}  // namespace onyx
