// Pass scopes and their statistics (DESIGN.md rule 7): every pass carries a kind and a label,
// and the unit counters of the work done inside it.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "framebuffer/counters.hpp"

namespace onyx {

enum class PassKind : uint8_t {
  Scene,          // a full scene rendering with colour
  Opaque,         // the opaque objects
  DepthOnly,      // depth (and stencil tagging), colour writes off
  Stencil,        // stencil-only masks
  Transparency,   // a transparency layer (section 3.3)
  ShadowVolume,   // shadow-volume stencil counting (chapter 4)
  LightVolume,
  SpecularImage,  // a reflected or refracted image (chapter 3)
  Lighting,       // a light-accumulation pass (section 6.1.1)
  Accumulation,   // accumulation-buffer operations
  Clear,
  Composite,      // final composites
  Overlay,        // wireframe and debug overlays
  Other,
  Unscoped,       // work issued outside any pass scope
};

std::string_view to_string(PassKind k);
std::optional<PassKind> parse_pass_kind(std::string_view s);
constexpr int kPassKindCount = static_cast<int>(PassKind::Unscoped) + 1;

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
  int pass_count() const;               // scoped passes (Unscoped excluded)
  int pass_count(PassKind k) const;
};

}  // namespace onyx
