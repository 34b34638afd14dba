// The scene suite (issue 4, item 3): seven self-contained glTF 2.0 files, generated here so every
// checked-in file under scenes/data can be rebuilt (build/bin/make_scenes scenes/data).
//
// Each file is one .gltf (JSON) with its binary buffer and its PNG images embedded as base64
// data: URIs. The output is deterministic: the same bytes on every run and every machine (the
// geometry is computed in double and rounded to float once, the JSON is nlohmann's sorted-key
// dump with shortest round-trip number formatting, nothing depends on time or the environment).
//
// This code depends on glm and nlohmann_json only (not on the pipeline or the loader); what it
// shares with the plain-glTF corpus (scenes/plain_suite.hpp) is in scenes/gltf_writer.hpp.
#pragma once

#include <string>
#include <vector>

namespace onyx {

// The names of the suite's scenes, in a fixed order: bathroom, mirrors, glass-stack, shadows,
// frosted, clip-probe, brdf. The file of scene N is N + ".gltf".
std::vector<std::string> scene_suite_names();

// The text of one scene's .gltf file; throws std::invalid_argument for an unknown name.
std::string scene_suite_gltf(const std::string& name);

// Writes every scene as DIR/<name>.gltf (creating DIR). Throws std::runtime_error on an I/O error.
void write_scene_suite(const std::string& dir);

}  // namespace onyx
