// What `onyx render --stats` writes, built in one place for the command line and the Python
// module's onyx.render (python/onyx_python.cpp): the frame's own part (time, colour hash, the
// hardware used, passes, unit counters, the pass list) and, for a scene, what the frame made of
// it (requirements, the scene, shadows, specular images, illumination, transparency).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pipeline/api.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/frame/settings.hpp"

namespace onyx {

// time_ms, color_hash, hardware, passes, units, pass_list.
nlohmann::json frame_stats_json(const FrameStats& stats, const HardwareConfig& hw, const std::string& color_hash,
                                double ms);

// hardware_requirements and hardware_pinned.
nlohmann::json requirements_json(const std::vector<TechniqueRequirement>& reqs, const std::vector<std::string>& pinned);

// transparency: the method, iterations, layers, whether it finished, fragments drawn per iteration.
nlohmann::json transparency_json(const TransparencyResult& tr);

// What a scene frame adds: scene (name, counts, camera, default lights, warnings, standard
// materials), shadows (when drawn), specular (when drawn), illumination, transparency (when the
// scene has blended meshes).
nlohmann::json scene_stats_json(const std::string& name, const SceneRenderResult& sr, const RenderSettings& settings,
                                const std::vector<std::string>& warnings);

// The warning for a legal frame whose picture is the background alone (a camera facing away, a
// scene outside its near and far planes): the scene has something to draw and no fragment was
// drawn. Empty otherwise.
std::string frame_sees_nothing(const Scene& scene, const FrameStats& stats);

// The summary line's middle for a scene frame: "N meshes, T triangles, L lights, shadows ..., "
// (onyx render prints it before the size, passes, time and hash).
std::string scene_summary(const SceneRenderResult& sr, const RenderSettings& settings);

}  // namespace onyx
