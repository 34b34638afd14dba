// (6) Scene benchmarks: every bundled scene, and any glTF given on the command line, rendered by
// the scene frame (render_scene, then read_color) under a small named set of settings and
// hardware budgets, each reporting the frame's figures (techniques/frame/frame_figures.hpp: the
// same numbers as `onyx render --stats`) as user counters beside the time. Names are stable,
// BM_Scene/SCENE/VARIANT:
//   defaults                       the scene as `onyx render SCENE` draws it
//   reflection.depth:1..4          scenes with specular faces
//   transparency.method:M          every method, scenes with blended meshes
//   shadows.method:M               every method, scenes with lights
//   hw.depth_buffers:2, :3         the DZ and the TZ budget (the key pinned, as --hw pins it)
// The label is the `onyx render` command line of the same frame.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace onyx::bench {

using KeyValues = std::vector<std::pair<std::string, std::string>>;

struct SceneBenchOptions {
  std::vector<std::string> scenes;  // --scene: glTF files (or bundled names) beside the bundled scenes
  int width = 256, height = 256;    // --scene-size N or WxH (default: ONYX_SCENE_SIZE, else 256)
  KeyValues hw;                     // --hw KEY=VALUE: the budget of every scene benchmark (pinned)
  KeyValues sets;                   // --set KEY=VALUE: the base settings of every scene benchmark
};

// The text of --help for the options below.
extern const char* const kSceneOptionsHelp;

// Takes the scene options out of argv (benchmark::Initialize sees the rest). Throws onyx::Error
// naming the option and what it expects.
SceneBenchOptions parse_scene_options(int& argc, char** argv);

// Loads the scenes and registers their benchmarks. Throws onyx::Error for an unknown scene, a
// file that does not load, a bad --hw or --set, or two scenes of one name.
void register_scene_benchmarks(const SceneBenchOptions& opt);

}  // namespace onyx::bench
