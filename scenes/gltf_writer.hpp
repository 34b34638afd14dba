// What the scene generators share (scenes/scene_suite.cpp, scenes/plain_suite.cpp): the encodings
// a self-contained .gltf needs (base64 data: URIs, PNG with stored deflate blocks), geometry
// builders in double precision, and a Document that collects the buffer, its views and accessors
// and the glTF arrays and writes them as one .gltf.
//
// Deterministic by construction: geometry is rounded to float once, when written; the JSON is
// nlohmann's sorted-key dump with shortest round-trip numbers; nothing reads the time or the
// environment. Depends on glm and nlohmann_json only (not on the pipeline or the loader).
#pragma once

#include <cstddef>
#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

namespace onyx {

// Standard base64 (RFC 4648, with padding), as glTF data: URIs use it.
std::string base64_encode(const std::vector<unsigned char>& in);

namespace gltf_writer {

using json = nlohmann::json;

inline constexpr double kPi = 3.14159265358979323846;

// An RGB8 image (row 0 at the top, as PNG stores it) as a PNG: zlib with stored (uncompressed)
// deflate blocks, so no compressor is needed and the bytes are fixed.
std::vector<unsigned char> png_rgb(uint32_t w, uint32_t h, const std::vector<unsigned char>& rgb);

// ---- geometry (double until written) ----

struct Mesh {
  std::vector<glm::dvec3> pos, nrm;
  std::vector<glm::dvec2> uv;
  std::vector<uint32_t> idx;

  uint32_t vertex(const glm::dvec3& p, const glm::dvec3& n, const glm::dvec2& t);
  // Counter-clockwise seen from the side the vertex normals point to (flips it otherwise).
  void triangle(uint32_t a, uint32_t b, uint32_t c);
};

// A rectangle: centre c, unit normal n (its front), half width hw along u = cross(up, n) and
// half height hh along v = cross(n, u); texture coordinates 0..1.
void add_quad(Mesh& m, const glm::dvec3& c, const glm::dvec3& n, const glm::dvec3& up, double hw, double hh);

// add_quad cut into nx x ny cells: a receiver the per-vertex (Gouraud) lighting can shade, and
// whose shadows (chapter 4) the light passes can show.
void add_grid(Mesh& m, const glm::dvec3& c, const glm::dvec3& n, const glm::dvec3& up, double hw, double hh, int nx,
              int ny);

// An up vector for a face of normal n: +Y, or -Z for a face looking up or down.
glm::dvec3 up_for(const glm::dvec3& n);

// An axis-aligned box of half extents h (outward faces, four vertices a face, so its normals
// are flat); open_top leaves out the +Y face (not manifold).
void add_box(Mesh& m, const glm::dvec3& c, const glm::dvec3& h, bool open_top = false);

// ---- JSON values ----

// x rounded to 6 decimals, without -0.
double round6(double x);
json vec(const glm::dvec3& v);
// The rotation (x, y, z, w) taking a node's -Z to (target - eye), +Y kept as up as possible:
// how glTF cameras, spot and directional lights are aimed.
glm::dquat look_rotation(const glm::dvec3& eye, const glm::dvec3& target);
json quat(const glm::dquat& q);

// ---- the document ----

class Document {
 public:
  // A material; the names under its "extensions" go into extensionsUsed.
  int material(json m);
  bool textured(int material) const { return textured_.at(static_cast<size_t>(material)); }

  // A PNG image as a data: URI, its texture and a sampler (one per distinct sampler).
  // `image` holds extra image members (for example a name).
  int texture(const std::vector<unsigned char>& png, const json& sampler, json image = json::object());

  // A bufferView over a copy of `bytes` bytes (4-byte aligned); target 0 writes none.
  size_t view(const void* data, size_t bytes, int target);
  size_t accessor(json a) { return append(accessors_, std::move(a)); }
  // Float data of `type` (SCALAR, VEC2, VEC3, VEC4) in a new view; with_bounds adds min and max.
  size_t floats(const std::vector<float>& v, const char* type, int target, bool with_bounds);
  // Indices as componentType 5123 (u16) or 5125 (u32).
  size_t indices(const std::vector<uint32_t>& idx, int component);

  // Each appends one item to its array and returns its index.
  size_t mesh(json m) { return append(meshes_, std::move(m)); }
  size_t node(json n) { return append(nodes_, std::move(n)); }
  size_t camera(json c) { return append(cameras_, std::move(c)); }
  size_t light(json l) { return append(lights_, std::move(l)); }  // KHR_lights_punctual
  size_t animation(json a) { return append(animations_, std::move(a)); }
  void use_extension(const std::string& name) { extensions_.insert(name); }

  // The .gltf text: one buffer, every array that is not empty, the KHR_lights_punctual lights,
  // extensionsUsed, and one scene holding every node that is no other node's child.
  std::string finish(const std::string& generator, const std::string& scene_name) const;

 private:
  static size_t append(json& array, json item);

  std::vector<unsigned char> bin_;
  json views_ = json::array(), accessors_ = json::array(), meshes_ = json::array();
  json materials_ = json::array(), nodes_ = json::array(), cameras_ = json::array();
  json images_ = json::array(), textures_ = json::array(), samplers_ = json::array();
  json lights_ = json::array(), animations_ = json::array();
  std::set<std::string> extensions_;
  std::vector<bool> textured_;  // per material: has a baseColorTexture
};

// ---- a generator's scenes ----

struct NamedScene {
  const char* name;
  std::string (*gltf)();  // the .gltf text
};

std::vector<std::string> scene_names(const std::vector<NamedScene>& scenes);
// The named scene's text; throws std::invalid_argument naming `what` for an unknown name.
std::string scene_gltf(const std::vector<NamedScene>& scenes, const std::string& name, const std::string& what);
// Writes every scene as DIR/<name>.gltf (creating DIR). Throws std::runtime_error on an I/O error.
void write_scenes(const std::string& dir, const std::vector<NamedScene>& scenes);

}  // namespace gltf_writer
}  // namespace onyx
