// The stats JSON of a render: time, colour hash, passes by kind, unit counters.
#pragma once

#include <nlohmann/json.hpp>

#include "pipeline/api.hpp"

namespace onyx {

nlohmann::json counters_json(const UnitCounters& c);  // {"stencil": {"tests": n, ...}, ...}
nlohmann::json passes_json(const FrameStats& s);      // {"total": n, "<kind>": n, ...}
nlohmann::json pass_list_json(const FrameStats& s);   // [{"kind", "label", "units"}, ...]
nlohmann::json hardware_json(const HardwareConfig& hw);

// Writes JSON to path (temporary file + rename). Throws onyx::Error naming the file.
void write_json_file(const std::string& path, const nlohmann::json& j);
// Any text written whole: a temporary name, then renamed (no half-finished file). Throws
// onyx::Error naming the file.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace onyx
