#include "scenes/bundled.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "pipeline/api.hpp"

#ifndef ONYX_SOURCE_DIR
#define ONYX_SOURCE_DIR "."
#endif
#ifndef ONYX_INSTALL_DATADIR
#define ONYX_INSTALL_DATADIR "/usr/local/share"
#endif

namespace onyx {

std::filesystem::path bundled_scene_dir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (const char* env = std::getenv("ONYX_SCENES"); env && *env) return env;
  const fs::path source = fs::path(ONYX_SOURCE_DIR) / "scenes" / "data";
  if (fs::exists(source / "bathroom.gltf", ec)) return source;
  // An installed onyx (cmake/install.cmake): share/onyx/scenes beside the executable's bin/, or
  // under the prefix it was configured with.
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = exe.parent_path().parent_path() / "share" / "onyx" / "scenes";
    if (fs::exists(beside / "bathroom.gltf", ec)) return beside;
  }
  return fs::path(ONYX_INSTALL_DATADIR) / "onyx" / "scenes";
}

std::vector<std::string> bundled_scene_names() {
  std::vector<std::string> names;
  const std::filesystem::path dir = bundled_scene_dir();
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".gltf" || e.path().extension() == ".glb") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string resolve_scene(const std::string& s) {
  const std::string ext = std::filesystem::path(s).extension().string();
  if (ext == ".gltf" || ext == ".glb") return s;
  const std::filesystem::path dir = bundled_scene_dir();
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
