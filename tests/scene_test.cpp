// The glTF loader and the scene model: topology (welding, manifold test), node transforms,
// specular planar faces, lights, cameras, materials, and malformed files (each a clear
// onyx::Error naming the file and the JSON path).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "scenes/gltf_loader.hpp"
#include "scenes/gltf_writer.hpp"
#include "tests/support/gltf_errors.hpp"

namespace onyx {
namespace {

std::string base64(const std::vector<unsigned char>& in) { return base64_encode(in); }

// One buffer: positions (float vec3) then u32 indices. Returns the JSON of buffers, bufferViews
// and accessors 0 (POSITION) and 1 (indices).
struct Geometry {
  std::vector<float> pos;
  std::vector<uint32_t> idx;
  size_t truncate = 0;  // bytes to drop from the buffer's data (a short buffer)
  std::string json() const {
    std::vector<unsigned char> bytes(pos.size() * 4 + idx.size() * 4);
    std::memcpy(bytes.data(), pos.data(), pos.size() * 4);
    std::memcpy(bytes.data() + pos.size() * 4, idx.data(), idx.size() * 4);
    const size_t pbytes = pos.size() * 4, ibytes = idx.size() * 4;
    bytes.resize(bytes.size() - truncate);
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    for (size_t i = 0; i < pos.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], pos[i]);
      hi[i % 3] = std::max(hi[i % 3], pos[i]);
    }
    std::string j = "\"buffers\":[{\"byteLength\":" + std::to_string(bytes.size()) +
                    ",\"uri\":\"data:application/octet-stream;base64," + base64(bytes) + "\"}],";
    j += "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":" + std::to_string(pbytes) +
         "},{\"buffer\":0,\"byteOffset\":" + std::to_string(pbytes) + ",\"byteLength\":" + std::to_string(ibytes) +
         "}],";
    // POSITION's min and max are required (glTF 3.7.2.1), written exactly (float32 as %.9g).
    auto vec3 = [](const float* v) {
      char b[80];
      std::snprintf(b, sizeof b, "[%.9g,%.9g,%.9g]", v[0], v[1], v[2]);
      return std::string(b);
    };
    j += "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":" + std::to_string(pos.size() / 3) +
         ",\"type\":\"VEC3\",\"min\":" + vec3(lo) + ",\"max\":" + vec3(hi) +
         "},{\"bufferView\":1,\"componentType\":5125,\"count\":" + std::to_string(idx.size()) +
         ",\"type\":\"SCALAR\"}]";
    return j;
  }
};

std::filesystem::path temp_dir() {
  auto d = std::filesystem::temp_directory_path() / ("onyx_scene_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

std::string write(const std::string& name, const std::string& text) {
  const auto p = temp_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

// A file with one mesh (one primitive, material 0 if materials given) on one node.
std::string one_mesh(const Geometry& g, const std::string& node = "{\"mesh\":0}", const std::string& materials = "",
                     const std::string& prim_extra = "") {
  std::string j = "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],";
  j += "\"nodes\":[" + node + "],";
  j += "\"meshes\":[{\"name\":\"thing\",\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1" +
       std::string(materials.empty() ? "" : ",\"material\":0") + prim_extra + "}]}],";
  if (!materials.empty()) j += "\"materials\":[" + materials + "],";
  j += g.json() + "}";
  return j;
}

Geometry cube() {
  Geometry g;
  for (int i = 0; i < 8; ++i) {
    g.pos.insert(g.pos.end(), {float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)});
  }
  // Outward counter-clockwise faces (vertex i = (x, y, z) bits).
  const uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (auto& f : q) g.idx.insert(g.idx.end(), {f[0], f[1], f[2], f[0], f[2], f[3]});
  return g;
}

Geometry quad(float z = 0.0f) {
  Geometry g;
  g.pos = {0, 0, z, 1, 0, z, 1, 1, z, 0, 1, z};
  g.idx = {0, 1, 2, 0, 2, 3};
  return g;
}

using test::error_of;

TEST(Scene, CubeIsClosedManifold) {
  const Scene s = load_gltf(write("cube.gltf", one_mesh(cube())));
  ASSERT_EQ(s.meshes.size(), 1u);
  const SceneMesh& m = s.meshes[0];
  EXPECT_EQ(m.triangle_count(), 12u);
  // Flat normals (no NORMAL): 36 vertices, welded back to the 8 corners.
  EXPECT_EQ(m.positions.size(), 36u);
  EXPECT_EQ(m.weld_vertex.size(), 8u);
  EXPECT_EQ(m.edges.size(), 18u);  // 12 cube edges + 6 face diagonals; V - E + F = 8 - 18 + 12 = 2
  for (const MeshEdge& e : m.edges) EXPECT_EQ(e.triangles.size(), 2u);
  EXPECT_TRUE(m.closed_manifold);
  EXPECT_TRUE(m.degenerate.empty());
  EXPECT_EQ(m.bounds_min, glm::vec3(0.0f));
  EXPECT_EQ(m.bounds_max, glm::vec3(1.0f));
  EXPECT_EQ(m.name, "thing");
  ASSERT_EQ(s.materials.size(), 1u);  // the default material
  EXPECT_EQ(m.material, 0);
}

TEST(Scene, CubeWithAFlippedTriangleIsNotManifold) {
  Geometry g = cube();
  std::swap(g.idx[1], g.idx[2]);
  const Scene s = load_gltf(write("cube_flipped.gltf", one_mesh(g)));
  EXPECT_FALSE(s.meshes[0].closed_manifold);
  EXPECT_EQ(s.meshes[0].edges.size(), 18u);
}

TEST(Scene, OpenQuadIsNotManifold) {
  const Scene s = load_gltf(write("quad.gltf", one_mesh(quad())));
  const SceneMesh& m = s.meshes[0];
  EXPECT_EQ(m.edges.size(), 5u);
  EXPECT_FALSE(m.closed_manifold);
  EXPECT_TRUE(m.faces.empty());  // not specular: no faces
}

TEST(Scene, NodeHierarchyComposesTransforms) {
  // Parent: translation (10, 0, 0); child: rotation 90 degrees about Z, scale 2.
  const float h = std::sqrt(0.5f);
  const std::string nodes =
      "{\"translation\":[10,0,0],\"children\":[1]},"
      "{\"mesh\":0,\"rotation\":[0,0," +
      std::to_string(h) + "," + std::to_string(h) + "],\"scale\":[2,2,2]}";
  const Scene s = load_gltf(write("hierarchy.gltf", one_mesh(quad(), nodes)));
  ASSERT_EQ(s.meshes.size(), 1u);
  const SceneMesh& m = s.meshes[0];
  // (1, 0, 0) -> scale (2, 0, 0) -> rotate (0, 2, 0) -> translate (10, 2, 0).
  const glm::vec3 w = glm::vec3(m.world * glm::vec4(1, 0, 0, 1));
  EXPECT_NEAR(w.x, 10.0f, 1e-5f);
  EXPECT_NEAR(w.y, 2.0f, 1e-5f);
  EXPECT_NEAR(w.z, 0.0f, 1e-5f);
  EXPECT_NEAR(m.bounds_min.x, 8.0f, 1e-5f);
  EXPECT_NEAR(m.bounds_max.x, 10.0f, 1e-5f);
  EXPECT_NEAR(m.bounds_max.y, 2.0f, 1e-5f);
  EXPECT_NE(m.source.find("nodes[1]"), std::string::npos);
  // Matrix form too, and moving the mesh keeps the topology.
  SceneMesh moved = m;
  moved.changed = false;
  set_world(moved, glm::mat4(1.0f));
  EXPECT_TRUE(moved.changed);
  EXPECT_EQ(moved.bounds_max, glm::vec3(1, 1, 0));
  EXPECT_EQ(moved.edges.size(), m.edges.size());
}

TEST(Scene, NodeMatrix) {
  const Scene s =
      load_gltf(write("matrix.gltf", one_mesh(quad(), "{\"mesh\":0,\"matrix\":[1,0,0,0, 0,1,0,0, 0,0,1,0, 3,4,5,1]}")));
  EXPECT_EQ(s.meshes[0].bounds_min, glm::vec3(3, 4, 5));
}

const char* kMirror = "{\"name\":\"glass\",\"extras\":{\"onyx\":{\"specular\":\"mirror\",\"reflectance\":0.8}}}";

TEST(Scene, MirrorQuadHasOnePlanarFace) {
  const Scene s =
      load_gltf(write("mirror.gltf", one_mesh(quad(2.0f), "{\"mesh\":0,\"translation\":[0,0,1]}", kMirror)));
  const SceneMesh& m = s.meshes[0];
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].specular, SpecularKind::Mirror);
  EXPECT_FLOAT_EQ(s.materials[0].reflectance, 0.8f);
  ASSERT_EQ(m.faces.size(), 1u);
  const PlanarFace& f = m.faces[0];
  EXPECT_EQ(f.triangles, (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(f.plane, glm::vec4(0, 0, 1, -2));  // object space: z = 2
  const glm::vec4 wp = world_plane(m, f);
  EXPECT_NEAR(wp.z, 1.0f, 1e-6f);
  EXPECT_NEAR(wp.w, -3.0f, 1e-5f);  // world: z = 3
  ASSERT_EQ(f.outline.size(), 4u);
  const auto wo = world_outline(m, f);
  // Counter-clockwise from the front (+z): the signed area is positive.
  float area = 0.0f;
  for (size_t i = 0; i < wo.size(); ++i) {
    const glm::vec3 a = wo[i], b = wo[(i + 1) % wo.size()];
    area += a.x * b.y - b.x * a.y;
    EXPECT_FLOAT_EQ(a.z, 3.0f);
  }
  EXPECT_FLOAT_EQ(area, 2.0f);
}

TEST(Scene, SpecularBoxHasSixFaces) {
  const Scene s = load_gltf(write("mirror_box.gltf", one_mesh(cube(), "{\"mesh\":0}", kMirror)));
  ASSERT_EQ(s.meshes[0].faces.size(), 6u);
  for (const PlanarFace& f : s.meshes[0].faces) {
    EXPECT_EQ(f.triangles.size(), 2u);
    EXPECT_EQ(f.outline.size(), 4u);
    EXPECT_FLOAT_EQ(glm::length(glm::vec3(f.plane)), 1.0f);
  }
}

TEST(Scene, CurvedSpecularMeshIsAnError) {
  // A quad folded along its diagonal by a few degrees (under the 10 degree crease minimum).
  Geometry g = quad();
  g.pos[2 * 3 + 2] = 0.03f;  // vertex 2 lifted: the triangles meet at a shallow crease
  const std::string e = error_of(write("bent.gltf", one_mesh(g, "{\"mesh\":0}", kMirror)));
  EXPECT_CONTAINS(e, "bent.gltf");
  EXPECT_CONTAINS(e, "mesh 'thing'");
  EXPECT_CONTAINS(e, "not made of planar faces");
}

TEST(Scene, LightsAndCamera) {
  const std::string j =
      "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"KHR_lights_punctual\"],"
      "\"extensions\":{\"KHR_lights_punctual\":{\"lights\":["
      "{\"name\":\"lamp\",\"type\":\"point\",\"color\":[1,0.5,0.25],\"intensity\":20,\"range\":9},"
      "{\"type\":\"spot\",\"spot\":{\"innerConeAngle\":0.2,\"outerConeAngle\":0.5}},"
      "{\"type\":\"directional\"}]}},"
      "\"cameras\":[{\"type\":\"perspective\",\"perspective\":{\"yfov\":0.8,\"aspectRatio\":1.5,\"znear\":0.1,\"zfar\":"
      "100}},"
      "{\"type\":\"orthographic\",\"orthographic\":{\"xmag\":2,\"ymag\":1,\"znear\":0,\"zfar\":10}}],"
      "\"scene\":0,\"scenes\":[{\"nodes\":[0,1,2,3]}],\"nodes\":["
      "{\"translation\":[1,2,3],\"extensions\":{\"KHR_lights_punctual\":{\"light\":0}}},"
      "{\"rotation\":[-0.7071068,0,0,0.7071068],\"extensions\":{\"KHR_lights_punctual\":{\"light\":1}}},"
      "{\"extensions\":{\"KHR_lights_punctual\":{\"light\":2}}},"
      "{\"translation\":[0,1,5],\"camera\":0,\"children\":[4]},{\"camera\":1}]}";
  const Scene s = load_gltf(write("lights.gltf", j));
  ASSERT_EQ(s.lights.size(), 3u);
  EXPECT_EQ(s.lights[0].name, "lamp");
  EXPECT_EQ(s.lights[0].type, LightType::Point);
  EXPECT_EQ(s.lights[0].color, glm::vec3(1, 0.5f, 0.25f));
  EXPECT_FLOAT_EQ(s.lights[0].intensity, 20.0f);
  EXPECT_FLOAT_EQ(s.lights[0].range, 9.0f);
  EXPECT_EQ(s.lights[0].position, glm::vec3(1, 2, 3));
  EXPECT_EQ(s.lights[1].type, LightType::Spot);
  EXPECT_FLOAT_EQ(s.lights[1].inner_cone, 0.2f);
  EXPECT_FLOAT_EQ(s.lights[1].outer_cone, 0.5f);
  // Rotated -90 degrees about X: -Z turns to -Y (pointing down).
  EXPECT_NEAR(s.lights[1].direction.y, -1.0f, 1e-5f);
  EXPECT_EQ(s.lights[2].type, LightType::Directional);
  EXPECT_EQ(s.lights[2].direction, glm::vec3(0, 0, -1));
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_TRUE(s.cameras[0].perspective);
  EXPECT_FLOAT_EQ(s.cameras[0].yfov, 0.8f);
  EXPECT_FLOAT_EQ(s.cameras[0].aspect, 1.5f);
  EXPECT_FLOAT_EQ(s.cameras[0].znear, 0.1f);
  EXPECT_FLOAT_EQ(s.cameras[0].zfar, 100.0f);
  EXPECT_EQ(glm::vec3(s.cameras[0].world[3]), glm::vec3(0, 1, 5));
  EXPECT_FALSE(s.cameras[1].perspective);
  EXPECT_FLOAT_EQ(s.cameras[1].xmag, 2.0f);
  EXPECT_EQ(glm::vec3(s.cameras[1].world[3]), glm::vec3(0, 1, 5));  // inherits the parent's
}

TEST(Scene, TransmissionIorAndAlpha) {
  const std::string mat =
      "{\"name\":\"door\",\"alphaMode\":\"BLEND\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.5,0.6,0.7,0.3],"
      "\"roughnessFactor\":0.5},\"extensions\":{\"KHR_materials_transmission\":{\"transmissionFactor\":0.9},"
      "\"KHR_materials_ior\":{\"ior\":1.33}},\"extras\":{\"onyx\":{\"specular\":\"refractive\","
      "\"translucency_fog\":2,\"shear_jitter\":0.01,\"area_light_radius\":0.5}}}";
  std::string j = one_mesh(quad(), "{\"mesh\":0}", mat);
  j.insert(1, "\"extensionsUsed\":[\"KHR_materials_transmission\",\"KHR_materials_ior\"],");
  const Scene s = load_gltf(write("glass.gltf", j));
  const SceneMaterial& m = s.materials[0];
  EXPECT_EQ(m.name, "door");
  EXPECT_EQ(m.alpha_mode, AlphaMode::Blend);
  EXPECT_EQ(m.base_color, glm::vec4(0.5f, 0.6f, 0.7f, 0.3f));
  EXPECT_FLOAT_EQ(m.transmission, 0.9f);
  EXPECT_FLOAT_EQ(m.transmittance, 0.9f);  // defaults to the transmission factor
  EXPECT_FLOAT_EQ(m.ior, 1.33f);
  EXPECT_FLOAT_EQ(m.ward_alpha, 0.25f);  // defaults to roughness^2
  EXPECT_EQ(m.specular, SpecularKind::Refractive);
  EXPECT_FLOAT_EQ(m.translucency_fog, 2.0f);
  EXPECT_FLOAT_EQ(m.shear_jitter, 0.01f);
  EXPECT_FLOAT_EQ(m.area_light_radius, 0.5f);
  EXPECT_EQ(s.meshes[0].faces.size(), 1u);
}

TEST(Scene, TriangleStripAndFan) {
  Geometry g = quad();
  g.idx = {0, 1, 3, 2};  // strip: (0 1 3) (3 1 2)... per glTF: {p1, p3, p2} odd
  const Scene s = load_gltf(write("strip.gltf", one_mesh(g, "{\"mesh\":0}", "", ",\"mode\":5")));
  EXPECT_EQ(s.meshes[0].triangle_count(), 2u);
  g.idx = {0, 1, 2, 3};
  const Scene f = load_gltf(write("fan.gltf", one_mesh(g, "{\"mesh\":0}", "", ",\"mode\":6")));
  EXPECT_EQ(f.meshes[0].triangle_count(), 2u);
  // Both are counter-clockwise: one planar, consistent quad with 5 edges.
  EXPECT_EQ(s.meshes[0].edges.size(), 5u);
  EXPECT_EQ(f.meshes[0].edges.size(), 5u);
}

TEST(Scene, BinaryGlb) {
  // The cube as .glb: JSON chunk (buffer without uri) + BIN chunk.
  Geometry g = cube();
  std::string j = g.json();
  std::vector<unsigned char> bin(g.pos.size() * 4 + g.idx.size() * 4);
  std::memcpy(bin.data(), g.pos.data(), g.pos.size() * 4);
  std::memcpy(bin.data() + g.pos.size() * 4, g.idx.data(), g.idx.size() * 4);
  const size_t b = j.find("\"buffers\":[{"), e = j.find("}],", b);
  j = j.substr(0, b) + "\"buffers\":[{\"byteLength\":" + std::to_string(bin.size()) + j.substr(e);
  std::string json =
      "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
      "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}]," +
      j + "}";
  while (json.size() % 4) json += ' ';
  while (bin.size() % 4) bin.push_back(0);
  std::string out = "glTF";
  auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(static_cast<uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  u32(static_cast<uint32_t>(json.size()));
  u32(0x4E4F534A);
  out += json;
  u32(static_cast<uint32_t>(bin.size()));
  u32(0x004E4942);
  out.append(reinterpret_cast<const char*>(bin.data()), bin.size());
  const Scene s = load_gltf(write("cube.glb", out));
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_TRUE(s.meshes[0].closed_manifold);
  EXPECT_EQ(s.meshes[0].name, "meshes[0]");
}

// ---- malformed files ----

TEST(SceneErrors, MissingFile) {
  const std::string e = error_of((temp_dir() / "nope.gltf").string());
  EXPECT_CONTAINS(e, "nope.gltf");
  EXPECT_CONTAINS(e, "cannot open");
}

TEST(SceneErrors, BadJson) {
  const std::string e = error_of(write("bad.gltf", "{\"asset\":{\"version\":\"2.0\"}, \"nodes\": [ {"));
  EXPECT_CONTAINS(e, "bad.gltf");
  EXPECT_CONTAINS(e, "parse error");
}

TEST(SceneErrors, MissingBuffer) {
  std::string j = one_mesh(quad());
  const size_t b = j.find("data:application"), e = j.find('"', b);
  j = j.substr(0, b) + "missing.bin" + j.substr(e);
  const std::string msg = error_of(write("missing_buffer.gltf", j));
  EXPECT_CONTAINS(msg, "missing_buffer.gltf");
  EXPECT_CONTAINS(msg, "missing.bin");
}

TEST(SceneErrors, ShortBuffer) {
  Geometry g = quad();
  g.truncate = 8;  // the index view runs past the buffer's end
  const std::string e = error_of(write("short.gltf", one_mesh(g)));
  EXPECT_CONTAINS(e, "short.gltf");
  EXPECT_CONTAINS(e, "meshes[0].primitives[0].indices");
  EXPECT_CONTAINS(e, "short buffer");
}

TEST(SceneErrors, AccessorOutOfRange) {
  std::string j = one_mesh(quad());
  const size_t p = j.find("\"count\":4");
  j.replace(p, 9, "\"count\":5");
  const std::string e = error_of(write("accessor_range.gltf", j));
  EXPECT_CONTAINS(e, "accessor_range.gltf");
  EXPECT_CONTAINS(e, "meshes[0].primitives[0].attributes.POSITION");
  EXPECT_CONTAINS(e, "accessors[0] reads bytes");
}

TEST(SceneErrors, IndexOutOfRange) {
  Geometry g = quad();
  g.idx[4] = 7;
  const std::string e = error_of(write("index.gltf", one_mesh(g)));
  EXPECT_CONTAINS(e, "index.gltf");
  EXPECT_CONTAINS(e, "meshes[0].primitives[0].indices");
  EXPECT_CONTAINS(e, "index 7 at element 4 is out of range");
}

TEST(SceneErrors, NanPosition) {
  Geometry g = quad();
  g.pos[4] = std::nanf("");
  const std::string e = error_of(write("nan.gltf", one_mesh(g)));
  EXPECT_CONTAINS(e, "nan.gltf");
  EXPECT_CONTAINS(e, "attributes.POSITION");
  EXPECT_CONTAINS(e, "not a finite number");
}

// LINES, LINE_STRIP, LINE_LOOP and POINTS load as line sets (segments or points); a mode that is
// not glTF's is refused naming it.
TEST(SceneLoad, LineModesBecomeLineSets) {
  const Geometry g = quad();  // 4 vertices, 6 indices
  const struct {
    int mode;
    size_t indices;  // after conversion
    bool points;
  } cases[] = {{0, 6, true}, {1, 6, false}, {2, 12, false}, {3, 10, false}};
  for (const auto& c : cases) {
    SCOPED_TRACE("mode " + std::to_string(c.mode));
    const Scene s =
        load_gltf(write("lines.gltf", one_mesh(g, "{\"mesh\":0}", "", ",\"mode\":" + std::to_string(c.mode))));
    EXPECT_TRUE(s.meshes.empty());
    ASSERT_EQ(s.lines.size(), 1u);
    EXPECT_EQ(s.lines[0].points, c.points);
    EXPECT_EQ(s.lines[0].indices.size(), c.indices);
    EXPECT_TRUE(s.warnings.empty());
  }
  const std::string e = error_of(write("lines.gltf", one_mesh(g, "{\"mesh\":0}", "", ",\"mode\":7")));
  EXPECT_CONTAINS(e, "meshes[0].primitives[0].mode");
  EXPECT_CONTAINS(e, "[0, 6], got 7");
}

TEST(SceneErrors, MissingTexture) {
  const std::string mat = "{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":3}}}";
  const std::string e = error_of(write("tex.gltf", one_mesh(quad(), "{\"mesh\":0}", mat)));
  EXPECT_CONTAINS(e, "tex.gltf");
  EXPECT_CONTAINS(e, "materials[0].pbrMetallicRoughness.baseColorTexture.index");
}

TEST(SceneErrors, MissingImageFile) {
  std::string j = one_mesh(quad());
  j.pop_back();
  j += ",\"textures\":[{\"source\":0}],\"images\":[{\"uri\":\"nothere.png\"}]}";
  const std::string e = error_of(write("image.gltf", j));
  EXPECT_CONTAINS(e, "image.gltf");
  EXPECT_CONTAINS(e, "nothere.png");
}

TEST(SceneErrors, BadOnyxExtras) {
  const std::string mat = "{\"extras\":{\"onyx\":{\"specular\":\"shiny\"}}}";
  const std::string e = error_of(write("extras.gltf", one_mesh(quad(), "{\"mesh\":0}", mat)));
  EXPECT_CONTAINS(e, "materials[0].extras.onyx.specular");
  const std::string mat2 = "{\"extras\":{\"onyx\":{\"reflectance\":3}}}";
  EXPECT_CONTAINS(error_of(write("extras2.gltf", one_mesh(quad(), "{\"mesh\":0}", mat2))),
                  "materials[0].extras.onyx.reflectance");
}

// A mesh's extras (extras.onyx.clip_surface, chapter 8's clipping surface).
std::string with_mesh_extras(const std::string& extras) {
  std::string j = one_mesh(quad());
  const std::string name = "\"name\":\"thing\",";
  j.replace(j.find(name), name.size(), name + "\"extras\":" + extras + ",");
  return j;
}

TEST(Scene, ClipSurfaceIsAMeshKey) {
  EXPECT_FALSE(load_gltf(write("plain.gltf", one_mesh(quad()))).meshes.at(0).clip_surface);
  EXPECT_TRUE(
      load_gltf(write("clip.gltf", with_mesh_extras("{\"onyx\":{\"clip_surface\":true}}"))).meshes.at(0).clip_surface);
  EXPECT_FALSE(load_gltf(write("noclip.gltf", with_mesh_extras("{\"onyx\":{\"clip_surface\":false}}")))
                   .meshes.at(0)
                   .clip_surface);
  // Other extras (not onyx's) are the file's own business.
  EXPECT_FALSE(load_gltf(write("other.gltf", with_mesh_extras("{\"note\":1}"))).meshes.at(0).clip_surface);
}

TEST(SceneErrors, BadClipSurfaceExtras) {
  // (A JSON null is not among them: tinygltf drops null members, so it reads as absent.)
  for (const char* bad : {"1", "\"true\"", "[true]", "{\"on\":true}"}) {
    const std::string e =
        error_of(write("clipbad.gltf", with_mesh_extras(std::string("{\"onyx\":{\"clip_surface\":") + bad + "}}")));
    EXPECT_CONTAINS(e, "clipbad.gltf");
    EXPECT_CONTAINS(e, "meshes[0].extras.onyx.clip_surface: must be true or false");
  }
  EXPECT_CONTAINS(error_of(write("clipkey.gltf", with_mesh_extras("{\"onyx\":{\"clip_surfaces\":true}}"))),
                  "meshes[0].extras.onyx.clip_surfaces: unknown onyx parameter of a mesh (known: clip_surface)");
  EXPECT_CONTAINS(error_of(write("clipobj.gltf", with_mesh_extras("{\"onyx\":true}"))),
                  "meshes[0].extras.onyx: must be an object");
  // On a material it is refused with a pointer to where it belongs.
  const std::string mat = "{\"extras\":{\"onyx\":{\"clip_surface\":true}}}";
  EXPECT_CONTAINS(error_of(write("clipmat.gltf", one_mesh(quad(), "{\"mesh\":0}", mat))),
                  "materials[0].extras.onyx.clip_surface: clip_surface is a mesh's key");
}

TEST(SceneErrors, NodeCycle) {
  const std::string e = error_of(write("cycle.gltf", one_mesh(quad(), "{\"mesh\":0,\"children\":[0]}")));
  EXPECT_CONTAINS(e, "cycle.gltf");
  EXPECT_CONTAINS(e, "nodes[0].children[0]");
}

TEST(SceneErrors, AbsurdCount) {
  std::string j = one_mesh(quad());
  const size_t p = j.find("\"count\":4");
  j.replace(p, 9, "\"count\":4000000000");
  const std::string e = error_of(write("absurd.gltf", j));
  EXPECT_CONTAINS(e, "absurd.gltf");
  EXPECT_CONTAINS(e, "attributes.POSITION");
}

}  // namespace
}  // namespace onyx
