// The checked-in corpus of malformed glTF files (tests/data/gltf-malformed): every one is refused
// with an onyx::Error that names the file and what is wrong; none crashes or hangs. The corpus
// also seeds the loader fuzz target (tools/fuzz.sh): add a file here for every loader bug found.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "framebuffer/error.hpp"
#include "scenes/gltf_loader.hpp"

namespace onyx {
namespace {

std::filesystem::path corpus_dir() {
  // ctest runs in build/tests; walk up to the source tree.
  for (auto p = std::filesystem::current_path(); !p.empty(); p = p.parent_path()) {
    const auto d = p / "tests" / "data" / "gltf-malformed";
    if (std::filesystem::exists(d)) return d;
    if (p == p.parent_path()) break;
  }
  const auto src = std::filesystem::path(__FILE__).parent_path() / "data" / "gltf-malformed";
  return src;
}

TEST(MalformedGltf, EveryFileIsRefusedWithAMessageNamingItAndTheReason) {
  // What each message must contain besides the file name.
  const std::map<std::string, std::string> expect{
      {"absurd-count.gltf", "accessors[0]"},
      {"accessor-out-of-range.gltf", "bufferView"},
      {"bad-json.gltf", "parse"},
      {"bad-onyx-extras.gltf", "shiny"},
      {"index-out-of-range.gltf", "index"},
      {"lines-mode.gltf", "meshes[0].primitives[0]"},
      {"missing-buffer.gltf", "missing.bin"},
      {"missing-texture.gltf", "no-such-image.png"},
      {"nan-position.gltf", "POSITION"},
      {"node-cycle.gltf", "nodes"},
      {"short-buffer.gltf", "buffer"},
      {"wrong-type.gltf", "count"},
  };
  const auto dir = corpus_dir();
  int seen = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    SCOPED_TRACE(name);
    const auto it = expect.find(name);
    ASSERT_NE(it, expect.end()) << "a corpus file without an expectation: add it to the table";
    try {
      load_gltf(e.path().string());
      ADD_FAILURE() << "loaded without an error";
    } catch (const Error& err) {
      const std::string msg = err.what();
      EXPECT_NE(msg.find(name), std::string::npos) << msg;
      EXPECT_NE(msg.find(it->second), std::string::npos) << msg;
    }
    ++seen;
  }
  EXPECT_EQ(seen, static_cast<int>(expect.size()));
}

}  // namespace
}  // namespace onyx
