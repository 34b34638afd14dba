// The checked-in corpus of malformed glTF files (tests/data/gltf-malformed): every one is refused
// with an onyx::Error that names the file, the JSON path and what is wrong; none crashes or hangs.
// The corpus also seeds the loader fuzz target (tools/fuzz.sh): add a file here for every loader
// bug found. Below it, the cases generated here (too large to check in, or needing files beside
// them): deep nesting, GLB containers, image URIs and headers, the memory budget, and the legal
// files that must stay accepted.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "scenes/gltf_loader.hpp"
#include "scenes/gltf_validate.hpp"
#include "tests/support/gltf_errors.hpp"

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
      {"accessor-out-of-range.gltf", "accessors[1].bufferView"},
      {"aspect-ratio-zero.gltf", "cameras[0].perspective.aspectRatio: must be > 0, got 0"},
      {"bad-json.gltf", "parse error: invalid JSON at byte 60"},
      {"bad-onyx-extras.gltf", "shiny"},
      {"count-49999999.gltf", "accessors[0] reads bytes 0..599999988 of bufferViews[0], which has 36"},
      {"draco-required.gltf",
       "extensionsRequired[0]: the file requires the extension KHR_draco_mesh_compression, and "
       "onyx does not decode Draco-compressed meshes"},
      {"emissive-out-of-range.gltf", "materials[0].emissiveFactor[1]: must be in [0, 1], got 4"},
      {"factor-out-of-range.gltf", "materials[0].pbrMetallicRoughness.baseColorFactor[0]: must be in [0, 1], got 1.5"},
      {"image-device.gltf", "images[0].uri: '/dev/zero' is a character device, not a file"},
      {"image-directory.gltf", "images[0].uri: './' ("},
      {"index-out-of-range.gltf", "meshes[0].primitives[0].indices: index 7 at element 2 is out of range"},
      {"light-intensity-string.gltf",
       "extensions.KHR_lights_punctual.lights[0].intensity: must be a number, got the string 'bright'"},
      {"light-negative-color.gltf", "extensions.KHR_lights_punctual.lights[0].color[0]: must be in [0, 1], got -1"},
      {"lines-mode.gltf", "meshes[0].primitives[0]"},
      {"min-mismatch.gltf", "accessors[0].min[0]: declares -5, but the smallest value in the data is 0"},
      {"missing-buffer.gltf", "buffers[0].uri: 'missing.bin'"},
      {"missing-texture.gltf", "images[0].uri: 'no-such-image.png'"},
      {"nan-position.gltf", "POSITION"},
      {"negative-buffer-view.gltf",
       "accessors[0].bufferView: must be an index into bufferViews (an integer >= 0), "
       "got the number -1"},
      {"negative-byte-offset.gltf", "accessors[1].byteOffset: must be an integer >= 0, got -12"},
      {"node-cycle.gltf", "nodes"},
      {"position-string.gltf",
       "meshes[0].primitives[0].attributes.POSITION: must be an index into accessors (an "
       "integer >= 0), got the string '0'"},
      {"primitives-object.gltf", "meshes[0].primitives: must be an array, got an object"},
      {"projective-matrix.gltf", "nodes[0].matrix: is projective"},
      {"scene-node-not-root.gltf", "scenes[0].nodes[0]: nodes[0] is not a root node (it is a child of nodes[1])"},
      {"short-buffer.gltf", "buffer"},
      {"singular-camera.gltf",
       "nodes[1].scale: is singular: its x scale is 0, which collapses nodes[1] (it carries "
       "cameras[0])"},
      {"version-7.gltf", "asset.version: '7.0': onyx reads glTF 2.x files"},
      {"wrong-type.gltf", "accessors[0].count: must be an integer >= 1, got the string 'three'"},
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

// ---- generated cases ----

std::filesystem::path temp_dir() {
  auto d = std::filesystem::temp_directory_path() / ("onyx_malformed_gltf_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

std::string write(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
  return p.string();
}

using test::error_of;

// One triangle (float positions, u32 indices) in a data: URI, POSITION with its min and max;
// `extra` is spliced into the root object, `node` is nodes[0], `prim` extends the primitive.
std::string triangle(const std::string& extra = "", const std::string& node = "{\"mesh\":0}",
                     const std::string& prim = "") {
  return "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[" + node +
         "],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1" + prim +
         "}]}],\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],"
         "\"max\":[1,1,0]},{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}],"
         "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,"
         "\"byteLength\":12}],\"buffers\":[{\"byteLength\":48,\"uri\":\"data:application/octet-stream;base64,"
         "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAEAAAACAAAA\"}]" +
         extra + "}";
}

// The triangle with a base colour texture from images[0] at `uri` (TEXCOORD_0 all zeros).
std::string textured(const std::string& uri) {
  std::string j = triangle(
      ",\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0}}}],"
      "\"textures\":[{\"source\":0}],\"images\":[{\"uri\":\"" +
          uri + "\"}]",
      "{\"mesh\":0}", ",\"material\":0");
  const std::string pos = "\"POSITION\":0";
  j.replace(j.find(pos), pos.size(), pos + ",\"TEXCOORD_0\":2");
  const std::string acc = "\"type\":\"SCALAR\"}";
  j.replace(j.find(acc), acc.size(), acc + ",{\"componentType\":5126,\"count\":3,\"type\":\"VEC2\"}");
  return j;
}

// A 2x2 RGBA PNG.
const std::vector<unsigned char> kPng = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00,
    0x02, 0x00, 0x00, 0x00, 0x02, 0x08, 0x06, 0x00, 0x00, 0x00, 0x72, 0xb6, 0x0d, 0x24, 0x00, 0x00, 0x00, 0x11, 0x49,
    0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0xf8, 0xdf, 0xc0, 0xf0, 0x1f, 0x84, 0x19, 0x60, 0x0c, 0x00, 0x5a, 0xca, 0x09,
    0xf9, 0xef, 0xae, 0x6a, 0xa1, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};

std::string png_bytes(uint32_t w = 2, uint32_t h = 2) {
  std::string p(kPng.begin(), kPng.end());
  for (int k = 0; k < 4; ++k) {
    p[static_cast<size_t>(16 + k)] = static_cast<char>(w >> (24 - 8 * k));
    p[static_cast<size_t>(20 + k)] = static_cast<char>(h >> (24 - 8 * k));
  }
  return p;
}

TEST(MalformedGltf, DeepNestingIsRefusedBeforeAnyParserRuns) {
  // 20,000 levels (57 KB) overflowed the stack inside tinygltf's JSON parser (SIGSEGV).
  std::string deep = ",\"extras\":" + std::string(20000, '[') + std::string(20000, ']');
  const std::string e = error_of(write(temp_dir() / "deep.gltf", triangle(deep)));
  EXPECT_CONTAINS(e, "deep.gltf: glTF parse error: the JSON nests deeper than 64 levels at byte ");
  // Brackets inside strings do not count; 60 levels of extras are legal.
  const std::string strings = ",\"extras\":{\"a\":\"" + std::string(100, '[') + "\\\"[[[\"}";
  EXPECT_NO_THROW(load_gltf(write(temp_dir() / "brackets.gltf", triangle(strings))));
  const std::string sixty = ",\"extras\":" + std::string(60, '[') + std::string(60, ']');
  EXPECT_NO_THROW(load_gltf(write(temp_dir() / "sixty.gltf", triangle(sixty))));
}

TEST(MalformedGltf, AHugeCountIsRefusedBeforeAnythingIsAllocated) {
  // 49,999,999 elements in a 36-byte view: the loader allocated 1.2 GB before its bounds check.
  std::string j = triangle();
  j.replace(j.find("\"count\":3"), 9, "\"count\":49999999");
  const std::string e = error_of(write(temp_dir() / "count.gltf", j));
  EXPECT_CONTAINS(e, "meshes[0].primitives[0].attributes.POSITION: accessors[0] reads bytes 0..599999988");
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  EXPECT_LT(ru.ru_maxrss, 200 * 1024) << "peak resident set in KiB";
}

TEST(MalformedGltf, LegalValuesAtTheEdgeOfTheirRangesAreAccepted) {
  // yfov 3.1415 < pi: legal (a very wide camera), as are the edge values of the factors.
  const std::string cam =
      ",\"cameras\":[{\"type\":\"perspective\",\"perspective\":{\"yfov\":3.1415,\"znear\":0.01}}],"
      "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorFactor\":[0,1,1,1],\"metallicFactor\":0,"
      "\"roughnessFactor\":1},\"emissiveFactor\":[1,0,1],\"alphaMode\":\"MASK\",\"alphaCutoff\":0}]";
  std::string j = triangle(cam, "{\"mesh\":0,\"children\":[1]},{\"camera\":0,\"translation\":[0,0,2]}");
  j.replace(j.find("\"indices\":1"), 11, "\"indices\":1,\"material\":0");
  const Scene s = load_gltf(write(temp_dir() / "wide.gltf", j));
  ASSERT_EQ(s.cameras.size(), 1u);
  EXPECT_FLOAT_EQ(s.cameras[0].yfov, 3.1415f);
  // An integral count written as 3.0 is an integer (JSON Schema); 3.5 is not.
  std::string f = triangle();
  f.replace(f.find("\"count\":3"), 9, "\"count\":3.0");
  EXPECT_NO_THROW(load_gltf(write(temp_dir() / "three.gltf", f)));
  f.replace(f.find("\"count\":3.0"), 11, "\"count\":3.5");
  EXPECT_CONTAINS(error_of(write(temp_dir() / "three.gltf", f)),
                  "accessors[0].count: must be an integer >= 1, got the number 3.5");
}

TEST(MalformedGltf, ImageUrisResolveRelativeAbsoluteAndFileUris) {
  const auto dir = temp_dir() / "images";
  std::filesystem::remove_all(dir);  // a directory left by an earlier process of the same pid (its FIFO)
  std::filesystem::create_directories(dir / "sub");
  write(dir / "sub" / "tex+1 %.png", png_bytes());
  // Relative to the .gltf's folder, percent-decoded ('+' is itself, %20 a space, %25 a '%').
  const std::string rel = write(dir / "rel.gltf", textured("sub/tex+1%20%25.png"));
  EXPECT_EQ(load_gltf(rel).textures.at(0).width, 2);
  // The same through a path typed relative to another folder than the file's.
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir / "sub");
  EXPECT_NO_THROW(load_gltf("../rel.gltf"));
  std::filesystem::current_path(cwd);
  // An absolute path, and a file:// URI (file:///PATH and file://localhost/PATH).
  const std::string abs = (dir / "sub" / "tex+1 %.png").string();
  std::string enc;
  for (char c : abs) enc += c == ' ' ? std::string("%20") : c == '%' ? std::string("%25") : std::string(1, c);
  write(dir / "sub" / "plain.png", png_bytes());
  EXPECT_NO_THROW(load_gltf(write(dir / "abs.gltf", textured((dir / "sub" / "plain.png").string()))));
  EXPECT_CONTAINS(error_of(write(dir / "raw.gltf", textured(abs))), "is not followed by two hex digits");
  EXPECT_NO_THROW(load_gltf(write(dir / "file.gltf", textured("file://" + enc))));
  EXPECT_NO_THROW(load_gltf(write(dir / "host.gltf", textured("file://localhost" + enc))));
  // What names no local regular file is refused by name.
  EXPECT_CONTAINS(error_of(write(dir / "dir.gltf", textured("sub"))), "images[0].uri: 'sub' (");
  EXPECT_CONTAINS(error_of(write(dir / "dir.gltf", textured("sub"))), "is a directory, not a file");
  EXPECT_CONTAINS(error_of(write(dir / "http.gltf", textured("http://example.com/a.png"))),
                  "images[0].uri: 'http://example.com/a.png' is a 'http:' URI: onyx reads local files only");
  EXPECT_CONTAINS(error_of(write(dir / "host2.gltf", textured("file://server/a.png"))), "naming the host 'server'");
  EXPECT_CONTAINS(error_of(write(dir / "pct.gltf", textured("a%2.png"))), "is not followed by two hex digits");
  std::filesystem::create_directories(dir / "fifo");
  const std::string fifo = (dir / "fifo" / "f.png").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_CONTAINS(error_of(write(dir / "fifo.gltf", textured("fifo/f.png"))), "is a FIFO, not a file");
}

TEST(MalformedGltf, ImageSizesAreReadFromTheHeaderBeforeDecoding) {
  const auto dir = temp_dir() / "big";
  std::filesystem::create_directories(dir);
  // A 20000x20000 PNG gave "Unknown image format" (tinygltf's decoder refuses it late).
  write(dir / "big.png", png_bytes(20000, 20000));
  EXPECT_CONTAINS(error_of(write(dir / "big.gltf", textured("big.png"))),
                  "images[0] ('big.png'): 20000x20000 pixels: onyx's textures are 1 to 16384 pixels a side");
  write(dir / "text.png", "not an image at all");
  EXPECT_CONTAINS(error_of(write(dir / "text.gltf", textured("text.png"))),
                  "images[0] ('text.png'): neither a PNG nor a JPEG image");
  // The declared type must be the data's.
  write(dir / "ok.png", png_bytes());
  std::string j = textured("ok.png");
  j.replace(j.find("\"uri\":\"ok.png\""), 14, "\"uri\":\"ok.png\",\"mimeType\":\"image/jpeg\"");
  EXPECT_CONTAINS(error_of(write(dir / "mime.gltf", j)), "is declared image/jpeg but holds image/png data");
}

TEST(MalformedGltf, ExternalBuffersAreCheckedAgainstTheirFilesBeforeReading) {
  const auto dir = temp_dir() / "bin";
  std::filesystem::create_directories(dir);
  std::string bin(48, '\0');
  write(dir / "tri.bin", bin);
  std::string j = triangle();
  const size_t b = j.find("data:application"), e = j.find('"', b);
  j = j.substr(0, b) + "tri.bin" + j.substr(e);
  // 48 zero bytes: three vertices at the origin; POSITION's max [1, 1, 0] is then wrong.
  EXPECT_CONTAINS(error_of(write(dir / "ext.gltf", j)),
                  "accessors[0].max[0]: declares 1, but the largest value in the data is 0");
  write(dir / "tri.bin", std::string(40, '\0'));
  EXPECT_CONTAINS(error_of(write(dir / "ext.gltf", j)),
                  "buffers[0].byteLength: 48, but 'tri.bin' has 40 bytes (they must be equal)");
}

// A .glb around `json` (padded) with an optional BIN chunk; `length` overrides the header's.
std::string glb(std::string json, const std::string& bin, int64_t length = -1) {
  while (json.size() % 4) json += ' ';
  std::string out = "glTF";
  auto u32 = [&](size_t v) {
    const auto x = static_cast<uint32_t>(v);
    out.append(reinterpret_cast<const char*>(&x), 4);
  };
  u32(2);
  const size_t total = 12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size());
  u32(length >= 0 ? static_cast<size_t>(length) : total);
  u32(json.size());
  u32(0x4E4F534A);
  out += json;
  if (!bin.empty()) {
    u32(bin.size());
    u32(0x004E4942);
    out += bin;
  }
  return out;
}

TEST(MalformedGltf, GlbContainersAreCheckedAgainstTheFileSize) {
  const auto dir = temp_dir();
  const std::string j = "{\"asset\":{\"version\":\"2.0\"}}";
  EXPECT_NO_THROW(load_gltf(write(dir / "empty.glb", glb(j, ""))));
  EXPECT_CONTAINS(error_of(write(dir / "len.glb", glb(j, "", 9999))),
                  "len.glb: GLB: the header's length is 9999 bytes, but the file has 48");
  std::string cut = glb(j, std::string(16, '\0'));
  cut.resize(cut.size() - 8);
  std::memcpy(&cut[8], "\x40\x00\x00\x00", 4);  // the header's length says what is left
  EXPECT_CONTAINS(error_of(write(dir / "cut.glb", cut)), "cut.glb: GLB: chunk 1 (at byte 48): its length 16 runs past");
  std::string v1 = glb(j, "");
  v1[4] = 1;
  EXPECT_CONTAINS(error_of(write(dir / "v1.glb", v1)), "GLB: the header's version is 1; onyx reads GLB version 2");
  // The BIN chunk must hold buffers[0].byteLength.
  const std::string b = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":64}]}";
  EXPECT_CONTAINS(error_of(write(dir / "bin.glb", glb(b, std::string(16, '\0')))),
                  "buffers[0].byteLength: 64, but the BIN chunk has 16 bytes");
  EXPECT_CONTAINS(error_of(write(dir / "nobin.glb", glb(b, ""))),
                  "buffers[0]: refers to the .glb's BIN chunk, but the file has none");
}

TEST(MalformedGltf, TheMemoryBudgetIsCheckedBeforeLoading) {
  const auto dir = temp_dir() / "budget";
  std::filesystem::create_directories(dir);
  write(dir / "tex.png", png_bytes(4096, 4096));  // a header: the estimate is read from it
  const std::string p = write(dir / "b.gltf", textured("tex.png"));
  // 4096 x 4096 x (4 decoded + 4 texture) bytes = 128 MiB, over a 64 MiB budget.
  EXPECT_CONTAINS(
      error_of(p, GltfLimits{64u << 20}),
      "b.gltf: the scene needs about 128 MiB (buffers 48 bytes, decoded images 128 MiB, vertex data 216 bytes), "
      "more than the memory budget of 64 MiB: raise --max-memory");
}

TEST(MalformedGltf, ExtensionsMustBeDeclaredAndImplemented) {
  const auto dir = temp_dir();
  // Required without being used.
  EXPECT_CONTAINS(error_of(write(dir / "req.gltf", triangle(",\"extensionsRequired\":[\"KHR_lights_punctual\"]"))),
                  "extensionsRequired[0]: KHR_lights_punctual is required but not in extensionsUsed");
  // An extension object not declared in extensionsUsed.
  EXPECT_CONTAINS(
      error_of(write(dir / "undeclared.gltf", triangle("", "{\"mesh\":0,\"extensions\":{\"EXT_foo\":{}}}"))),
      "nodes[0].extensions.EXT_foo: the extension EXT_foo is not declared in extensionsUsed");
  // A used, not required, extension onyx does not implement is ignored.
  EXPECT_NO_THROW(load_gltf(write(dir / "used.gltf", triangle(",\"extensionsUsed\":[\"KHR_materials_volume\"]"))));
  // Required and implemented: accepted.
  EXPECT_NO_THROW(load_gltf(write(
      dir / "lights.gltf",
      triangle(",\"extensionsUsed\":[\"KHR_lights_punctual\"],\"extensionsRequired\":[\"KHR_lights_punctual\"]"))));
  // Named, with why, for the compressions and quantization.
  EXPECT_CONTAINS(
      error_of(write(dir / "meshopt.gltf", triangle(",\"extensionsUsed\":[\"EXT_meshopt_compression\"],"
                                                    "\"extensionsRequired\":[\"EXT_meshopt_compression\"]"))),
      "EXT_meshopt_compression, and onyx does not decode meshoptimizer-compressed buffers");
}

TEST(MalformedGltf, NodeTransformsAreRefusedNamingTheNodeAndWhatItCarries) {
  const auto dir = temp_dir();
  const std::string lights =
      ",\"extensionsUsed\":[\"KHR_lights_punctual\"],\"extensions\":{\"KHR_lights_punctual\":{\"lights\":[{\"type\":"
      "\"directional\"}]}}";
  // A matrix with a zero column on a light's node.
  EXPECT_CONTAINS(
      error_of(write(dir / "m.gltf", triangle(lights,
                                              "{\"mesh\":0,\"children\":[1]},{\"matrix\":[1,0,0,0,0,0,0,0,0,0,"
                                              "1,0,0,0,0,1],\"extensions\":{\"KHR_lights_punctual\":{\"light\":0}"
                                              "}}"))),
      "nodes[1].matrix: is singular: its y scale is 0, which collapses nodes[1] (it carries the light "
      "extensions.KHR_lights_punctual.lights[0])");
  EXPECT_CONTAINS(
      error_of(write(dir / "shear.gltf", triangle("", "{\"mesh\":0,\"matrix\":[1,0,0,0,0.5,1,0,0,0,0,1,0,0,0,0,1]}"))),
      "nodes[0].matrix: is sheared");
  EXPECT_CONTAINS(error_of(write(dir / "trs.gltf", triangle("",
                                                            "{\"mesh\":0,\"matrix\":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1],"
                                                            "\"translation\":[1,2,3]}"))),
                  "nodes[0]: has both a matrix and a translation");
  EXPECT_CONTAINS(error_of(write(dir / "q.gltf", triangle("", "{\"mesh\":0,\"rotation\":[0,0,0.5,0.5]}"))),
                  "nodes[0].rotation: must be a unit quaternion (x, y, z, w), its length is 0.7071");
  // Each scale legal, the product underflows: a camera that sees nothing but NaN.
  std::string deep =
      "{\"mesh\":0,\"children\":[1]},{\"scale\":[1e-20,1e-20,1e-20],\"children\":[2]},"
      "{\"scale\":[1e-20,1e-20,1e-20],\"camera\":0}";
  EXPECT_CONTAINS(
      error_of(write(dir / "under.gltf", triangle(",\"cameras\":[{\"type\":\"perspective\",\"perspective\":{\"yfov\":1,"
                                                  "\"znear\":0.1}}]",
                                                  deep))),
      "nodes[2]: its world transform (its ancestors' and its own) is singular");
}

TEST(MalformedGltf, SparseAccessorsFitTheirViewsAndHaveViewsOfTheirOwn) {
  const auto dir = temp_dir();
  auto with_sparse = [](const std::string& sparse) {
    std::string j = triangle();
    const std::string acc = "\"type\":\"SCALAR\"}";
    j.replace(j.find(acc), acc.size(),
              acc + ",{\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"sparse\":" + sparse + "}");
    return j;
  };
  EXPECT_CONTAINS(
      error_of(write(dir / "sparse.gltf", with_sparse("{\"count\":2,\"indices\":{\"bufferView\":1,\"byteOffset\":8,"
                                                      "\"componentType\":5125},\"values\":{\"bufferView\":0}}"))),
      "accessors[2].sparse.indices: reads bytes 8..16 of bufferViews[1], which has 12");
  EXPECT_CONTAINS(
      error_of(write(dir / "sparse2.gltf", with_sparse("{\"count\":1,\"indices\":{\"bufferView\":1,"
                                                       "\"componentType\":5125},\"values\":{\"bufferView\":0}}"))),
      "bufferViews[0] holds vertex attribute data here and sparse accessor data at accessors[2].sparse.values");
}

}  // namespace
}  // namespace onyx
