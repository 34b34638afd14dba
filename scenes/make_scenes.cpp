// make_scenes OUTDIR: writes the scene suite (scenes/scene_suite.hpp) as OUTDIR/<name>.gltf.
// The checked-in files are rebuilt with: build/bin/make_scenes scenes/data
#include <exception>
#include <iostream>

#include "scenes/scene_suite.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_scenes OUTDIR\n";
    return 2;
  }
  try {
    onyx::write_scene_suite(argv[1]);
    for (const auto& name : onyx::scene_suite_names()) std::cout << argv[1] << "/" << name << ".gltf\n";
  } catch (const std::exception& e) {
    std::cerr << "make_scenes: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
