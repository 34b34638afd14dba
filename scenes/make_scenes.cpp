// make_scenes OUTDIR: writes the scene suite (scenes/scene_suite.hpp) as OUTDIR/<name>.gltf and
// the plain-glTF corpus (scenes/plain_suite.hpp) as OUTDIR/plain/<name>.gltf.
// The checked-in files are rebuilt with: build/bin/make_scenes scenes/data
#include <exception>
#include <filesystem>
#include <iostream>

#include "scenes/plain_suite.hpp"
#include "scenes/scene_suite.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_scenes OUTDIR\n";
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    onyx::write_scene_suite(dir.string());
    onyx::write_plain_suite((dir / "plain").string());
    for (const auto& name : onyx::scene_suite_names()) std::cout << (dir / (name + ".gltf")).string() << "\n";
    for (const auto& name : onyx::plain_suite_names()) std::cout << (dir / "plain" / (name + ".gltf")).string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "make_scenes: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
