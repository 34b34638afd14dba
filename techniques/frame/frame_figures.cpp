#include "techniques/frame/frame_figures.hpp"

#include "io/stats_json.hpp"

namespace onyx {

int64_t specular_images_predicted(const SpecularResult& s) {
  int64_t n = 0;
  for (const SpecularLevelCount& l : s.levels) n += l.predicted;
  return n;
}

int64_t shadow_generations_predicted(const SceneRenderResult& r) {
  return static_cast<int64_t>(r.lights_used) * (1 + specular_images_predicted(r.specular)) * r.frames;
}

std::vector<FrameFigure> frame_figures(const SceneRenderResult& r, const FrameStats& stats, const HardwareConfig& hw) {
  auto number = [](auto v) { return static_cast<double>(v); };
  std::vector<FrameFigure> f;
  f.push_back({"passes.total", number(stats.pass_count())});
  for (const PassKind kind : enum_values<PassKind>())
    if (kind != PassKind::Unscoped)
      f.push_back({"passes." + std::string(to_string(kind)), number(stats.pass_count(kind))});
  const bool specular = r.specular_active, shadows = r.shadows_active, transparency = r.transparent_meshes > 0;
  f.push_back({"specular.images", specular ? number(r.specular.images) : 0.0});
  f.push_back({"specular.levels.predicted", specular ? number(specular_images_predicted(r.specular)) : 0.0});
  f.push_back({"shadows.generations", shadows ? number(r.shadows.generations) : 0.0});
  f.push_back({"shadows.generations_predicted", shadows ? number(shadow_generations_predicted(r)) : 0.0});
  f.push_back({"transparency.iterations", transparency ? number(r.transparency.iterations) : 0.0});
  f.push_back({"transparency.layers", transparency ? number(r.transparency.layers) : 0.0});
  f.push_back({"units.raster.fragments", number(stats.total.raster_fragments)});
  f.push_back({"units.memory.bytes_read", number(stats.total.memory_bytes_read)});
  f.push_back({"units.memory.bytes_written", number(stats.total.memory_bytes_written)});
  f.push_back({"hardware.bytes_per_pixel", bytes_per_pixel(hw)});
  return f;
}

}  // namespace onyx
