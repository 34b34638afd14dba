// Pass scopes and their statistics (DESIGN.md rule 7): every pass carries a kind and a label,
// and the unit counters of the work done inside it.
#pragma once

#include <string>
#include <vector>

#include "framebuffer/counters.hpp"
#include "framebuffer/enum_names.hpp"

namespace onyx {

enum class PassKind : uint8_t {
  Scene,         // a full scene rendering with colour
  Opaque,        // the opaque objects
  DepthOnly,     // depth (and stencil tagging), colour writes off
  Stencil,       // stencil-only masks
  Transparency,  // a transparency layer (section 3.3)
  ShadowVolume,  // shadow-volume stencil counting (chapter 4)
  LightVolume,
  SpecularImage,  // a reflected or refracted image (chapter 3)
  Lighting,       // a light-accumulation pass (section 6.1.1)
  Accumulation,   // accumulation-buffer operations
  Clear,
  Composite,  // final composites
  Overlay,    // wireframe and debug overlays
  Other,
  Unscoped,  // work issued outside any pass scope
};

// The names of the stats JSON, the trace's begin_pass and the --dump-passes file names.
inline constexpr EnumName<PassKind> kPassKindNames[]{
    {PassKind::Scene, "scene"},
    {PassKind::Opaque, "opaque"},
    {PassKind::DepthOnly, "depth_only"},
    {PassKind::Stencil, "stencil"},
    {PassKind::Transparency, "transparency"},
    {PassKind::ShadowVolume, "shadow_volume"},
    {PassKind::LightVolume, "light_volume"},
    {PassKind::SpecularImage, "specular_image"},
    {PassKind::Lighting, "lighting"},
    {PassKind::Accumulation, "accumulation"},
    {PassKind::Clear, "clear"},
    {PassKind::Composite, "composite"},
    {PassKind::Overlay, "overlay"},
    {PassKind::Other, "other"},
    {PassKind::Unscoped, "unscoped"},
};
constexpr EnumNames<PassKind> enum_names(PassKind) { return {kPassKindNames}; }
constexpr int kPassKindCount = static_cast<int>(enum_count<PassKind>());
static_assert(kPassKindCount == static_cast<int>(PassKind::Unscoped) + 1, "the kinds are 0..Unscoped");

struct PassRecord {
  PassKind kind = PassKind::Other;
  std::string label;
  int depth = 0;          // nesting depth of the scope
  uint64_t commands = 0;  // draws and full-screen operations issued in this pass
  UnitCounters counters;
};

struct FrameStats {
  std::vector<PassRecord> passes;  // in the order they began; Unscoped work is one record
  UnitCounters total;
  int pass_count() const;  // scoped passes (Unscoped excluded)
  int pass_count(PassKind k) const;
};

}  // namespace onyx
