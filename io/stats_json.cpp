#include "io/stats_json.hpp"

#include "pipeline/api.hpp"

namespace onyx {

nlohmann::json counters_json(const UnitCounters& c) {
  nlohmann::json j = nlohmann::json::object();
#define ONYX_JSON_COUNTER(unit, name) j[#unit][#name] = c.unit##_##name;
  ONYX_UNIT_COUNTERS(ONYX_JSON_COUNTER)
#undef ONYX_JSON_COUNTER
  return j;
}

nlohmann::json passes_json(const FrameStats& s) {
  nlohmann::json j = nlohmann::json::object();
  j["total"] = s.pass_count();
  for (const PassKind kind : enum_values<PassKind>()) {
    if (kind == PassKind::Unscoped) continue;
    const int n = s.pass_count(kind);
    if (n > 0) j[std::string(to_string(kind))] = n;
  }
  return j;
}

nlohmann::json pass_list_json(const FrameStats& s) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : s.passes) {
    nlohmann::json e;
    e["kind"] = std::string(to_string(p.kind));
    e["label"] = p.label;
    e["depth"] = p.depth;
    e["commands"] = p.commands;
    e["units"] = counters_json(p.counters);
    a.push_back(std::move(e));
  }
  return a;
}

nlohmann::json hardware_json(const HardwareConfig& hw) {
  nlohmann::json j;
  j["width"] = hw.width;
  j["height"] = hw.height;
  j["color_format"] = std::string(to_string(hw.color_format));
  j["color_buffers"] = hw.color_buffers;
  j["depth_buffers"] = hw.depth_buffers;
  j["depth_format"] = std::string(to_string(hw.depth_format));
  j["stencil_bits"] = hw.stencil_bits;
  j["accum_format"] = std::string(to_string(hw.accum_format));
  j["subpixel_bits"] = hw.subpixel_bits;
  j["tile_size"] = hw.tile_size;
  j["threads"] = resolved_thread_count(hw);
  j["bytes_per_pixel"] = bytes_per_pixel(hw);
  return j;
}

double bytes_per_pixel(const HardwareConfig& hw) {
  return static_cast<double>(framebuffer_memory(hw).bytes) /
         (static_cast<double>(hw.width) * static_cast<double>(hw.height));
}

void write_text_file(OutputFiles& out, const std::string& path, const std::string& text) { out.write(path, text); }
void write_json_file(OutputFiles& out, const std::string& path, const nlohmann::json& j) {
  out.write(path, j.dump(2) + "\n");
}
void write_text_file(const std::string& path, const std::string& text) { write_output_file(path, text); }
void write_json_file(const std::string& path, const nlohmann::json& j) { write_output_file(path, j.dump(2) + "\n"); }

}  // namespace onyx
