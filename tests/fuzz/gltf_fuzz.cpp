// libFuzzer target over the glTF loader (tools/fuzz.sh): load_gltf, so the validation layer
// (scenes/gltf_validate.hpp) first, then tinygltf and the loader. Any input must load or stop
// with onyx::Error; a crash, a sanitizer report, another exception or a hang is a bug. The loader
// reads files, so each input is written to a scratch file first (.glb if it starts with the
// binary magic, else .gltf).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include <unistd.h>

#include "framebuffer/error.hpp"
#include "scenes/gltf_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool glb = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
  const std::string path = "/tmp/onyx-gltf-fuzz-" + std::to_string(getpid()) + (glb ? ".glb" : ".gltf");
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    onyx::load_gltf(path);
  } catch (const onyx::Error&) {}
  std::remove(path.c_str());
  return 0;
}
