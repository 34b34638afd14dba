// The stats JSON of a render: time, colour hash, passes by kind, unit counters.
#pragma once

#include <nlohmann/json.hpp>

#include "io/output_file.hpp"
#include "pipeline/api.hpp"

namespace onyx {

nlohmann::json counters_json(const UnitCounters& c);  // {"stencil": {"tests": n, ...}, ...}
nlohmann::json passes_json(const FrameStats& s);      // {"total": n, "<kind>": n, ...}
nlohmann::json pass_list_json(const FrameStats& s);   // [{"kind", "label", "units"}, ...]
nlohmann::json hardware_json(const HardwareConfig& hw);
// Every configured buffer of `hw` allocated, over its pixels (framebuffer_memory's estimate):
// --stats hardware.bytes_per_pixel.
double bytes_per_pixel(const HardwareConfig& hw);

// JSON (indented, a newline at the end) or any text as one output of a set (io/output_file.hpp).
void write_json_file(OutputFiles& out, const std::string& path, const nlohmann::json& j);
void write_text_file(OutputFiles& out, const std::string& path, const std::string& text);
// The same, as its own output, complete when the call returns (a regular file through a temporary
// renamed over it: never half a file). Throws onyx::Error naming the file and the reason.
void write_json_file(const std::string& path, const nlohmann::json& j);
void write_text_file(const std::string& path, const std::string& text);

}  // namespace onyx
