// The checked-in scene files (scenes/data in the source tree, scenes/data/plain for the
// plain-glTF corpus), found from the working directory: ctest runs in build/tests.
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace onyx::test {

// scenes/data above the working directory, or empty when there is none.
inline std::filesystem::path scene_data_dir() {
  namespace fs = std::filesystem;
  for (fs::path p = fs::current_path(); !p.empty(); p = p.parent_path()) {
    if (fs::exists(p / "scenes" / "data" / "bathroom.gltf")) return p / "scenes" / "data";
    if (p == p.parent_path()) break;
  }
  return {};
}

inline std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace onyx::test
