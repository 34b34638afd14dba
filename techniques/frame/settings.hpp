// The --set settings of `onyx render`, shared by the built-in demo, the glTF scenes and the
// reference ray tracer: RenderSettings holds the values (the defaults are its member
// initializers), and the settings table (settings.cpp) names each key once, with its type, the
// values it takes, its help and the field it sets. apply_setting, the `onyx render --help` list
// and docs/settings.md (`onyx settings --markdown`) are all made from that table.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "pipeline/api.hpp"
#include "scenes/standard_materials.hpp"
#include "techniques/clip_surface.hpp"
#include "techniques/front_to_back.hpp"
#include "techniques/sample_pattern.hpp"
#include "techniques/shadow_volumes.hpp"
#include "techniques/specular.hpp"
#include "techniques/transparency.hpp"

namespace onyx {

// ---- the settings that are a choice of words, and have no enum of their own elsewhere ----

// The demo's first spelling of the transparency method: transparency.variant (two passes or one,
// back to front) and transparency.order (with transparency.zbuffer, a FrontToBackVariant).
enum class BackToFrontPasses : uint8_t { Two, One };
inline constexpr EnumName<BackToFrontPasses> kBackToFrontPassesNames[]{{BackToFrontPasses::Two, "two-pass"},
                                                                       {BackToFrontPasses::One, "one-pass"}};
constexpr EnumNames<BackToFrontPasses> enum_names(BackToFrontPasses) { return {kBackToFrontPassesNames}; }

enum class TransparencyOrder : uint8_t { BackToFront, FrontToBack };
inline constexpr EnumName<TransparencyOrder> kTransparencyOrderNames[]{
    {TransparencyOrder::BackToFront, "back-to-front"}, {TransparencyOrder::FrontToBack, "front-to-back"}};
constexpr EnumNames<TransparencyOrder> enum_names(TransparencyOrder) { return {kTransparencyOrderNames}; }

// lighting.per_pixel: the per_pixel_lighting extension, or per pixel for Ward's BRDF only.
enum class PerPixelLighting : uint8_t { Auto, On, Off };
inline constexpr EnumName<PerPixelLighting> kPerPixelLightingNames[]{
    {PerPixelLighting::Auto, "auto"}, {PerPixelLighting::On, "on"}, {PerPixelLighting::Off, "off"}};
constexpr EnumNames<PerPixelLighting> enum_names(PerPixelLighting) { return {kPerPixelLightingNames}; }

// indirect: the ambient term of the first pass (section 6.3).
enum class IndirectTerm : uint8_t { None, Constant, Radiosity };
inline constexpr EnumName<IndirectTerm> kIndirectTermNames[]{
    {IndirectTerm::None, "none"}, {IndirectTerm::Constant, "constant"}, {IndirectTerm::Radiosity, "radiosity"}};
constexpr EnumNames<IndirectTerm> enum_names(IndirectTerm) { return {kIndirectTermNames}; }

// radiosity.apply: where the radiosity solution's indirect light is added.
enum class RadiosityApply : uint8_t { Vertex, Image };
inline constexpr EnumName<RadiosityApply> kRadiosityApplyNames[]{{RadiosityApply::Vertex, "vertex"},
                                                                 {RadiosityApply::Image, "image"}};
constexpr EnumNames<RadiosityApply> enum_names(RadiosityApply) { return {kRadiosityApplyNames}; }

// reference.indirect: the reference ray tracer's indirect light. Auto follows `indirect` (none,
// constant, or path for radiosity); the tracer's model (ReferenceModel) is never Auto.
enum class ReferenceIndirect : uint8_t { Auto, None, Constant, Path };
inline constexpr EnumName<ReferenceIndirect> kReferenceIndirectNames[]{
    {ReferenceIndirect::Auto, "auto"},
    {ReferenceIndirect::None, "none"},
    {ReferenceIndirect::Constant, "constant"},
    {ReferenceIndirect::Path, "path"},
};
constexpr EnumNames<ReferenceIndirect> enum_names(ReferenceIndirect) { return {kReferenceIndirectNames}; }

// reference.blend_shadows: how alphaMode BLEND surfaces (and glass's tint) filter the reference's
// shadow rays. Auto follows shadows.filtered; On: the frame's filtered shadows' rule; Off: BLEND
// surfaces pass the light untouched, glass its transmittance untinted (the frame's
// shadows.filtered=off).
enum class ReferenceBlendShadows : uint8_t { Auto, On, Off };
inline constexpr EnumName<ReferenceBlendShadows> kReferenceBlendShadowsNames[]{
    {ReferenceBlendShadows::Auto, "auto"}, {ReferenceBlendShadows::On, "on"}, {ReferenceBlendShadows::Off, "off"}};
constexpr EnumNames<ReferenceBlendShadows> enum_names(ReferenceBlendShadows) { return {kReferenceBlendShadowsNames}; }

// The reference ray tracer's own limits (docs/reference.md), stated here because the settings'
// help states them. reference.depth=auto follows a specular path (mirrors, glass, glossy rays)
// while its weight, the product of the specular weights and tints along it (largest channel), is
// at least kReferenceWeightThreshold, and for at most kMaxReferenceDepth specular events: past
// the threshold the rest of the path changes a pixel by less than half an 8-bit step.
inline constexpr int kMaxReferenceDepth = 128;
inline constexpr double kReferenceWeightThreshold = 1.0 / 512.0;
// reference.shear_samples=auto: refracted rays per translucent face, each sheared by a jitter of
// the camera sample's own (so that the shear converges with the samples per pixel).
inline constexpr int kReferenceAutoShearSamples = 16;

// demo.lighting: a spot light and a sun, lit per vertex or per pixel.
enum class DemoLighting : uint8_t { Off, Gouraud, PerPixel };
inline constexpr EnumName<DemoLighting> kDemoLightingNames[]{
    {DemoLighting::Off, "off"}, {DemoLighting::Gouraud, "gouraud"}, {DemoLighting::PerPixel, "per-pixel"}};
constexpr EnumNames<DemoLighting> enum_names(DemoLighting) { return {kDemoLightingNames}; }

// The values of every --set key; settings.cpp's table says which key sets which field.
struct RenderSettings {
  // ---- sorted transparency (section 3.3) ----
  bool method_set = false;                               // transparency.method given
  TransparencyMethod method = TransparencyMethod::Btf2;  // transparency.method
  int max_iterations = 16;                               // transparency.max_iterations
  bool blended_in_images = true;                         // transparency.in_images: blended meshes in specular images
  bool shrink = true;                                    // transparency.shrink
  // The demo's first spelling of the method (kept): transparency.variant / .order / .zbuffer.
  bool two_pass = true;
  TransparencyOrder order = TransparencyOrder::BackToFront;
  FrontToBackVariant ftb = FrontToBackVariant::Tz;
  // ---- clipping and transparency surfaces (chapter 8), scenes only ----
  std::string clip_surface;             // clip.surface=MESH|none; empty: the scene's marked clip surface
  ClipMode clip_mode = ClipMode::Clip;  // clip.mode
  float clip_alpha = 0.3f;              // clip.alpha: opacity of the geometry a transparency surface reveals
  bool clip_wireframe = true;           // clip.wireframe
  glm::dvec3 clip_offset{0.0};          // clip.offset=X,Y,Z: the clip surface moved by this (world units)
  // ---- specular surfaces (chapter 3), scenes only ----
  SpecularOptions specular;         // specular.enabled, reflection.depth, refraction.*, translucency.*, seed
  StandardMaterialRules materials;  // specular.auto, specular.auto_metallic, specular.auto_roughness
  // ---- shadow volumes (chapter 4), scenes only ----
  ShadowOptions shadows;      // shadows.enabled, shadows.method, shadows.two_sided, soft_shadows.jitter
  bool light_volumes = true;  // light_volumes.enabled: light from mirrors and through glass (section 4.3)
  bool light_filter = true;   // light_volumes.filter: glass's texture filters its light (figure 4.14)
  // shadows.filtered: blended meshes cast shadows their light volumes fill with the light times
  // (1 - alpha) + alpha x base colour, and glass's light is tinted by its base colour
  bool filtered_shadows = true;
  int specular_bounces = 1;  // shadows.specular_bounces: mirror bounces the light takes, 0..2
  int clip_levels = 2;       // light_volumes.clip_levels: a two-bounce light volume's faces intersected
  // light_volumes.overlaps: the most transmitting faces (of different meshes) one light passes
  // through that get a light of their own, the product of their filters (overlapping_lights)
  int overlaps = 8;
  // ---- illumination (chapter 6), scenes only ----
  SpecularModel lighting_model = SpecularModel::Blinn;  // lighting.model
  PerPixelLighting per_pixel = PerPixelLighting::Auto;  // lighting.per_pixel
  bool per_pixel_lighting() const {
    return per_pixel == PerPixelLighting::Auto ? lighting_model == SpecularModel::Ward
                                               : per_pixel == PerPixelLighting::On;
  }
  // Soft shadows and antialiasing (section 6.1.2): whole frames with jittered lights and camera,
  // accumulated. soft_shadows.jitter is shadows.jitter.
  int soft_samples = 1;                                    // soft_shadows.samples
  SamplePattern soft_pattern = SamplePattern::Stratified;  // soft_shadows.pattern
  double soft_radius = 0.15;                               // soft_shadows.radius: the area light's radius
  int aa_samples = 1;                                      // aa.samples
  SamplePattern aa_pattern = SamplePattern::Stratified;    // aa.pattern
  IndirectTerm indirect = IndirectTerm::Constant;          // indirect: the ambient term (section 6.3)
  int radiosity_shots = 200;      // radiosity.shots: shooting iterations after the first bounce (0: to 0.1% unshot)
  double radiosity_patch = 0.35;  // radiosity.patch: diffuse meshes subdivided to edges of at most this (scene units)
  RadiosityApply radiosity_apply = RadiosityApply::Vertex;  // radiosity.apply
  bool radiosity_ambient = true;  // radiosity.ambient: Cohen et al.'s estimate of the unshot light added
  float exposure = -1.0f;         // lighting.exposure: the value of 1 cd/m^2 (lights, emission); -1: auto (metered)
  bool default_lights = true;     // lighting.default_lights: a scene without lights gets the default rig
  // ---- the camera, scenes only (scenes/conventions.hpp) ----
  int camera_index = 0;                       // camera.index (--camera N): the scene camera looked through
  std::optional<glm::dvec3> camera_position;  // camera.position=X,Y,Z (world); none: the camera's own
  std::optional<glm::dvec3> camera_target;    // camera.target=X,Y,Z (world); none: along the camera's view
  double camera_fov = -1.0;                   // camera.fov: vertical, degrees; -1: the camera's own
  double point_size = 3.0;                    // points.size: a POINTS primitive's squares, pixels
  // ---- the reference ray tracer (bench/reference: onyx reference), ignored by onyx render ----
  ReferenceIndirect reference_indirect = ReferenceIndirect::Auto;  // reference.indirect
  int reference_bounces = 2;      // reference.bounces: diffuse bounces of reference.indirect=path, 1..16
  bool reference_glossy = false;  // reference.glossy: glossy reflection sampled from Ward's BRDF
  // reference.blend_shadows: the filtered shadows' rule in the reference (auto: as shadows.filtered)
  ReferenceBlendShadows reference_blend_shadows = ReferenceBlendShadows::Auto;
  int reference_depth = -1;         // reference.depth: specular levels, 0..kMaxReferenceDepth; -1: auto
  int reference_soft_samples = 4;   // reference.soft_samples: shadow rays per light on a disc light
  int reference_shear_samples = 0;  // reference.shear_samples: the multipass's first N shears; 0: auto
  // ---- the demo ----
  bool wireframe = false;                     // demo.wireframe: outline the transparent quads
  std::string texture;                        // demo.texture=off|checker|FILE (empty: off): texture the floor
  std::optional<FogMode> fog;                 // demo.fog (none: off)
  DemoLighting lighting = DemoLighting::Off;  // demo.lighting

  // The method in effect: transparency.method, else the demo's order/variant/zbuffer.
  TransparencyMethod effective_method() const;
  TransparencyOptions transparency_options() const;
};

// ---- the settings table ----

// What a key takes (the "type" column of docs/settings.md).
enum class SettingType : uint8_t { Bool, Integer, Number, Choice, Text, Point };
inline constexpr EnumName<SettingType> kSettingTypeNames[]{
    {SettingType::Bool, "bool"},     {SettingType::Integer, "integer"}, {SettingType::Number, "number"},
    {SettingType::Choice, "choice"}, {SettingType::Text, "text"},       {SettingType::Point, "point"},
};
constexpr EnumNames<SettingType> enum_names(SettingType) { return {kSettingTypeNames}; }

// What reads the settings: the built-in demo (onyx render without a scene), the scenes' frame
// (onyx render SCENE, onyx sweep) and the reference ray tracer (onyx reference). A set of these
// bits; a key given to a command whose renderer does not read it is a warning (--strict: an
// error).
enum SettingReader : uint8_t {
  kReadByDemo = 1u,
  kReadByScenes = 2u,
  kReadByReference = 4u,
};
// "the demo (onyx render without a scene) and the scenes (onyx render SCENE, onyx sweep)".
std::string setting_readers_text(uint8_t readers);

// One --set key. values, default_value, set and get are made from the key's value type and field
// (settings.cpp); nothing else spells them.
struct Setting {
  std::string key;
  uint8_t readers = 0;  // SettingReader bits: its group's, and more for some (onyx reference's)
  SettingType type = SettingType::Text;
  std::string values;         // what it takes: "on|off", "0..8", "btf2|btf1|...", "MESH|none"
  std::string default_value;  // get(RenderSettings{}); empty when the default has no spelling
  std::string help;
  // Parses and stores; throws onyx::Error "--set KEY: expected ..., got 'VALUE'".
  std::function<void(RenderSettings&, std::string_view)> set;
  std::function<std::string(const RenderSettings&)> get;  // the value as --set would take it
};

struct SettingGroup {
  std::string title;    // "Sorted transparency (section 3.3)"
  uint8_t readers = 0;  // SettingReader bits: what reads every key of the group
  std::vector<Setting> settings;
  std::string scope() const { return setting_readers_text(readers); }  // "the demo and the scenes ..."
};

// Every --set key, grouped, in the order of the help and the docs.
const std::vector<SettingGroup>& settings_table();
// The key's entry, or null.
const Setting* find_setting(std::string_view key);
// Applies one --set key=value; throws onyx::Error naming the key, the value and what it takes.
void apply_setting(RenderSettings& s, const std::string& key, const std::string& value);
// Why `reader` (one SettingReader bit) does not read the key: "--set demo.fog is read by the demo
// (onyx render without a scene) only, not by the scenes (...): it has no effect here"; empty when
// it reads it (or the key is unknown: apply_setting refuses those).
std::string setting_not_read(const std::string& key, SettingReader reader);
// The settings list of `onyx render --help`.
std::string settings_help_text();
// docs/settings.md: `onyx settings --markdown`.
std::string settings_markdown();

}  // namespace onyx
