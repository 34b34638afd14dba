// The scene model: what a technique needs to know about a scene, independent of the file format
// (scenes/gltf_loader.hpp fills it from glTF 2.0).
//
// A SceneMesh is one triangle primitive of one glTF mesh instanced at one node: its vertices in
// object space, its world matrix, and the derived topology:
// - Welding. Vertices whose OBJECT-space positions are bit-identical (with -0 taken as +0) are one
//   welded vertex. Welding in object space, not after the world transform, keeps the adjacency
//   valid while the object moves (set_world): equal object positions stay equal after any
//   transform, and a moving mesh never has to be re-welded. Vertices that differ only in normal,
//   colour or texture coordinate (the split vertices of a flat-shaded cube) are welded.
// - Edges. Each edge is the sorted pair of welded vertex ids, with the triangles that use it in
//   ascending order. Triangles with a repeated welded vertex (zero area by construction) are
//   listed in `degenerate` and take no part in the edges, the manifold test or the faces.
// - closed_manifold: every edge has exactly two triangles, which traverse it in opposite
//   directions (a closed, consistently oriented surface: shadow volumes can use its silhouette).
// - Planar faces, for meshes whose material is specular (mirror, refractive, partial): the
//   triangles are grouped into faces, each a connected (through shared edges) set of coplanar
//   triangles: unit normals within kPlanarNormalTolerance of the face's first triangle and every
//   vertex within kPlanarDistanceTolerance x (bounding-box diagonal) of its plane. The rule a
//   specular mesh must obey (build_planar_faces throws onyx::Error naming the mesh otherwise):
//     1. it is made of planar faces: two adjacent triangles are either in the same face or meet
//        at a crease of at least kMinSpecularCreaseDegrees (a finely tessellated curved surface
//        is refused: the dissertation's reflection and refraction are per plane, section 3);
//     2. it has at most kMaxSpecularFaces faces (each face costs passes at every recursion);
//     3. each face is a simple polygon: its boundary edges form exactly one loop (no holes, no
//        bow ties) and no edge is shared by more than two of its triangles;
//     4. it has at least one non-degenerate triangle.
//   A face carries its plane (n, d) in object space, n the unit normal on the front (counter-
//   clockwise) side, dot(n, p) + d = 0 on the face, and its outline: the boundary loop as vertex
//   indices, counter-clockwise seen from the front, starting at the smallest welded id.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "pipeline/api.hpp"

namespace onyx {

// ---- materials ----
enum class AlphaMode : uint8_t { Opaque, Mask, Blend };
inline constexpr EnumName<AlphaMode> kAlphaModeNames[]{
    {AlphaMode::Opaque, "OPAQUE"}, {AlphaMode::Mask, "MASK"}, {AlphaMode::Blend, "BLEND"}};
constexpr EnumNames<AlphaMode> enum_names(AlphaMode) { return {kAlphaModeNames}; }

// onyx's specular kinds (extras.onyx.specular; none is the default).
enum class SpecularKind : uint8_t { None, Mirror, Refractive, Partial };
inline constexpr EnumName<SpecularKind> kSpecularKindNames[]{
    {SpecularKind::None, "none"},
    {SpecularKind::Mirror, "mirror"},
    {SpecularKind::Refractive, "refractive"},
    {SpecularKind::Partial, "partial"},
};
constexpr EnumNames<SpecularKind> enum_names(SpecularKind) { return {kSpecularKindNames}; }

struct SceneMaterial {
  std::string name;
  // pbrMetallicRoughness
  glm::vec4 base_color{1.0f, 1.0f, 1.0f, 1.0f};
  int base_color_texture = -1;  // index into Scene::textures, -1 = none (TEXCOORD_0 only)
  float metallic = 1.0f;
  float roughness = 1.0f;
  glm::vec3 emissive{0.0f, 0.0f, 0.0f};
  AlphaMode alpha_mode = AlphaMode::Opaque;
  float alpha_cutoff = 0.5f;  // used by Mask
  bool double_sided = false;
  // KHR_materials_transmission, KHR_materials_ior, KHR_materials_specular
  float transmission = 0.0f;
  float ior = 1.5f;
  float specular_factor = 1.0f;
  glm::vec3 specular_color{1.0f, 1.0f, 1.0f};
  // KHR_materials_volume: a thickness > 0 makes a transmissive surface the boundary of a volume
  // (refractive); without it the surface is thin-walled (glTF's rule).
  float thickness = 0.0f;
  // KHR_materials_clearcoat: a clear dielectric coat (its ior fixed at 1.5) over the material.
  float clearcoat = 0.0f;
  float clearcoat_roughness = 0.0f;
  // extras.onyx (defaults when absent)
  SpecularKind specular = SpecularKind::None;
  bool specular_given = false;     // extras.onyx.specular was in the file (the standard rules leave it)
  float reflectance = 1.0f;        // [0, 1]: fraction a mirror / partial surface reflects
  float transmittance = -1.0f;     // [0, 1]; -1 in the file's absence = `transmission`
  float ward_alpha = -1.0f;        // > 0; -1 in the file's absence = roughness^2 (glTF's alpha)
  float translucency_fog = 0.0f;   // >= 0: fog range behind translucent glass, 0 = clear
  float shear_jitter = 0.0f;       // >= 0: stochastic shear jitter (translucency), 0 = none
  float area_light_radius = 0.0f;  // >= 0: radius of an emitter's area for soft shadows
  // The specular image's colour filter (scenes/standard_materials.hpp sets it from the glTF
  // material: a metal's base colour, a glass's transmission colour); 1 = none.
  glm::vec3 specular_tint{1.0f, 1.0f, 1.0f};
  // A refractive surface's own Fresnel reflection, a second image on the same face (section 3.4's
  // partial specularity over a transmitter): its weight and colour. The standard rules set it for
  // thin-walled transmitters (glTF: F0 = ((ior - 1) / (ior + 1))^2 x specularFactor, tinted by
  // specularColorFactor); 0 = none (every refractive surface of extras.onyx).
  float surface_reflectance = 0.0f;
  glm::vec3 surface_reflection_tint{1.0f, 1.0f, 1.0f};

  bool is_specular() const { return specular != SpecularKind::None; }
};

// ---- lights (KHR_lights_punctual) ----
enum class LightType : uint8_t { Point, Spot, Directional };
inline constexpr EnumName<LightType> kLightTypeNames[]{
    {LightType::Point, "point"}, {LightType::Spot, "spot"}, {LightType::Directional, "directional"}};
constexpr EnumNames<LightType> enum_names(LightType) { return {kLightTypeNames}; }

struct SceneLight {
  std::string name;
  LightType type = LightType::Point;
  glm::vec3 color{1.0f, 1.0f, 1.0f};
  float intensity = 1.0f;                  // candela (point, spot) or lux (directional), as glTF
  float range = 0.0f;                      // 0 = infinite
  float inner_cone = 0.0f;                 // radians, spot only
  float outer_cone = 0.7853982f;           // radians, spot only (pi / 4, glTF's default)
  glm::vec3 position{0.0f};                // world; the node's origin
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  // world, unit; the node's -Z (the light shines along)
};

// ---- cameras ----
struct SceneCamera {
  std::string name;
  bool perspective = true;
  float yfov = 0.0f;    // radians
  float aspect = 0.0f;  // 0 = not given (use the viewport's)
  float xmag = 0.0f;    // orthographic half extents
  float ymag = 0.0f;
  float znear = 0.0f;
  float zfar = 0.0f;      // 0 = infinite (perspective only)
  glm::mat4 world{1.0f};  // camera to world; the camera looks along its -Z, +Y up
};

// ---- meshes ----
constexpr float kPlanarNormalTolerance = 1e-5f;    // 1 - dot(n, n_face) at most (~0.26 degree)
constexpr float kPlanarDistanceTolerance = 1e-5f;  // times the object-space bbox diagonal
constexpr float kMinSpecularCreaseDegrees = 10.0f;
constexpr size_t kMaxSpecularFaces = 64;

struct MeshEdge {
  uint32_t v0 = 0, v1 = 0;          // welded ids, v0 < v1
  std::vector<uint32_t> triangles;  // ascending
};

struct PlanarFace {
  glm::vec4 plane{0.0f};            // object space: (n, d), |n| = 1
  std::vector<uint32_t> triangles;  // ascending
  std::vector<uint32_t> outline;    // vertex indices (into positions), counter-clockwise
};

struct SceneMesh {
  std::string name;                  // the glTF mesh's name, or "meshes[i]"
  std::string source;                // "nodes[n] meshes[i].primitives[p]", for messages
  std::vector<glm::vec3> positions;  // object space
  std::vector<glm::vec3> normals;    // object space, one per vertex (or empty)
  std::vector<glm::vec4> colors;     // COLOR_0 as RGBA (or empty)
  std::vector<glm::vec4> texcoords;  // TEXCOORD_0 as (s, t, 0, 1) (or empty)
  std::vector<uint32_t> indices;     // triangles, 3 per triangle
  int material = -1;                 // index into Scene::materials
  glm::mat4 world{1.0f};             // object to world
  // The glTF mesh's extras.onyx.clip_surface: the mesh is a clipping surface (chapter 8), a role
  // of the geometry rather than of its look (it is drawn without colour), so it is the mesh's.
  bool clip_surface = false;
  bool changed = true;  // set by set_world; a technique clears it after rebuilding what it caches

  // Topology (build_topology).
  std::vector<uint32_t> weld;                           // vertex -> welded id
  std::vector<uint32_t> weld_vertex;                    // welded id -> its first vertex
  std::vector<MeshEdge> edges;                          // sorted by (v0, v1)
  std::vector<std::array<uint32_t, 3>> triangle_edges;  // edges of triangle t (degenerate: ~0u)
  std::vector<uint32_t> degenerate;                     // triangles with a repeated welded vertex
  bool closed_manifold = false;

  // World-space bounding box of the positions (update_bounds); empty mesh: min > max.
  glm::vec3 bounds_min{1.0f};
  glm::vec3 bounds_max{-1.0f};

  // Specular meshes, and blended ones made of planar faces (build_planar_faces; finalize).
  std::vector<PlanarFace> faces;

  size_t triangle_count() const { return indices.size() / 3; }
};

// Welds, builds the edges and the manifold flag. Indices must be < positions.size().
void build_topology(SceneMesh& mesh);
// World bounding box from positions and world.
void update_bounds(SceneMesh& mesh);
// Groups the triangles into planar faces under the rule above; throws onyx::Error naming the
// mesh (name and source) and the reason. Needs build_topology first.
void build_planar_faces(SceneMesh& mesh);
// Moves the mesh: new world matrix, bounds updated, changed = true. Topology and faces (object
// space) stay valid.
void set_world(SceneMesh& mesh, const glm::mat4& world);

// The mesh with every triangle split into four at its edges' midpoints, `levels` times (4^levels
// triangles for each): the same surface, finer vertices (the patches of a radiosity solution,
// drawn with their vertex colours). A midpoint is shared by the two triangles of its edge and
// computed symmetrically, so the mesh stays watertight; normals, colours and texture coordinates
// are interpolated (normals renormalised). Topology and bounds are rebuilt; planar faces are not
// (call build_planar_faces for a specular mesh). Throws onyx::Error for levels outside 0..6.
SceneMesh subdivide_mesh(const SceneMesh& mesh, int levels);

// A face's plane and outline in world space.
glm::vec4 world_plane(const SceneMesh& mesh, const PlanarFace& face);
std::vector<glm::vec3> world_outline(const SceneMesh& mesh, const PlanarFace& face);

// A LINES, LINE_STRIP, LINE_LOOP or POINTS primitive at one node, drawn with the pipeline's lines
// or as screen-aligned squares. Strips and loops are converted to segments.
struct SceneLineSet {
  std::string name;    // the glTF mesh's name, or "meshes[i]"
  std::string source;  // "nodes[n] meshes[i].primitives[p]"
  bool points = false;
  std::vector<glm::vec3> positions;  // object space
  std::vector<glm::vec3> normals;    // empty: drawn unlit (glTF: points and lines without normals)
  std::vector<glm::vec4> colors;     // COLOR_0 (or empty)
  std::vector<uint32_t> indices;     // segments: 2 per line; points: 1 per point
  int material = -1;
  glm::mat4 world{1.0f};
};

struct Scene {
  std::vector<SceneMesh> meshes;
  std::vector<SceneLineSet> lines;       // lines and points
  std::vector<SceneMaterial> materials;  // a primitive without a material uses a default one
  std::vector<SceneLight> lights;
  std::vector<SceneCamera> cameras;
  std::vector<Texture> textures;  // RGBA8, row 0 at the bottom; indexed like glTF's textures
  // Per material (finalize): an alphaMode BLEND material's base-colour texture as the light it
  // passes, texel by texel (blend_filter_texture, scenes/conventions.hpp); empty (0 x 0) for the
  // others. The frame's filtered shadows project it from the light; the reference samples it.
  std::vector<Texture> filter_textures;
  // What the file has that is not drawn as the file means it (skins, morph targets, animations,
  // nothing to draw), one sentence each, for the terminal and --stats.
  std::vector<std::string> warnings;
};

// build_topology, update_bounds, and build_planar_faces for every specular mesh and every blended
// one that meets the rule (the faces of a blended mesh's filtered shadow; one that does not keeps
// none); the filter textures of the blended materials with a base-colour texture.
void finalize(Scene& scene);

}  // namespace onyx
