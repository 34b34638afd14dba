#include "scenes/bundled.hpp"

#include <algorithm>
#include <filesystem>

#include "pipeline/api.hpp"

#ifndef ONYX_SOURCE_DIR
#define ONYX_SOURCE_DIR "."
#endif

namespace onyx {

std::vector<std::string> bundled_scene_names() {
  std::vector<std::string> names;
  const std::filesystem::path dir = std::filesystem::path(ONYX_SOURCE_DIR) / "scenes" / "data";
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".gltf" || e.path().extension() == ".glb") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string resolve_scene(const std::string& s) {
  const std::string ext = std::filesystem::path(s).extension().string();
  if (ext == ".gltf" || ext == ".glb") return s;
  const std::filesystem::path dir = std::filesystem::path(ONYX_SOURCE_DIR) / "scenes" / "data";
  for (const char* e : {".gltf", ".glb"}) {
    const auto p = dir / (s + e);
    if (std::filesystem::exists(p)) return p.string();
  }
  std::string known;
  for (const auto& n : bundled_scene_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown scene '" + s + "': give a .gltf or .glb file or a bundled scene (" +
              (known.empty() ? "none found in " + dir.string() : known) + ")");
}

}  // namespace onyx
