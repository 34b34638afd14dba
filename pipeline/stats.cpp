#include "pipeline/stats.hpp"

#include <array>

namespace onyx {
namespace {
constexpr std::array<std::string_view, kPassKindCount> kNames{
    "scene",     "opaque",       "depth_only", "stencil", "transparency",
    "shadow_volume", "light_volume", "specular_image", "lighting", "accumulation",
    "clear",     "composite",    "overlay",    "other",   "unscoped"};
}

std::string_view to_string(PassKind k) { return kNames[static_cast<size_t>(k)]; }

std::optional<PassKind> parse_pass_kind(std::string_view s) {
  for (size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == s) return static_cast<PassKind>(i);
  return std::nullopt;
}

int FrameStats::pass_count() const {
  int n = 0;
  for (const auto& p : passes) n += p.kind != PassKind::Unscoped;
  return n;
}

int FrameStats::pass_count(PassKind k) const {
  int n = 0;
  for (const auto& p : passes) n += p.kind == k;
  return n;
}

}  // namespace onyx
