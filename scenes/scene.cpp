#include "scenes/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <string>
#include <unordered_map>

#include "pipeline/api.hpp"
#include "scenes/conventions.hpp"

namespace onyx {

namespace {

struct PosKey {
  uint32_t x, y, z;
  bool operator==(const PosKey&) const = default;
};

struct PosKeyHash {
  size_t operator()(const PosKey& k) const {
    uint64_t h = k.x;
    h = h * 0x9E3779B97F4A7C15ull ^ k.y;
    h = h * 0x9E3779B97F4A7C15ull ^ k.z;
    return static_cast<size_t>(h ^ (h >> 29));
  }
};

uint32_t float_bits(float f) {
  if (f == 0.0f) f = 0.0f;  // -0 welds with +0
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

std::string mesh_label(const SceneMesh& m) { return "mesh '" + m.name + "' (" + m.source + ")"; }

glm::dvec3 dpos(const SceneMesh& m, uint32_t v) { return glm::dvec3(m.positions[v]); }

// Unnormalized normal (twice the area) of triangle t, in double.
glm::dvec3 tri_cross(const SceneMesh& m, size_t t) {
  const glm::dvec3 a = dpos(m, m.indices[3 * t]);
  const glm::dvec3 b = dpos(m, m.indices[3 * t + 1]);
  const glm::dvec3 c = dpos(m, m.indices[3 * t + 2]);
  return glm::cross(b - a, c - a);
}

}  // namespace

void build_topology(SceneMesh& mesh) {
  const size_t nv = mesh.positions.size();
  mesh.weld.assign(nv, 0);
  mesh.weld_vertex.clear();
  std::unordered_map<PosKey, uint32_t, PosKeyHash> ids;
  ids.reserve(nv);
  for (size_t v = 0; v < nv; ++v) {
    const glm::vec3& p = mesh.positions[v];
    const PosKey k{float_bits(p.x), float_bits(p.y), float_bits(p.z)};
    auto [it, inserted] = ids.try_emplace(k, static_cast<uint32_t>(mesh.weld_vertex.size()));
    if (inserted) mesh.weld_vertex.push_back(static_cast<uint32_t>(v));
    mesh.weld[v] = it->second;
  }

  const size_t nt = mesh.triangle_count();
  mesh.degenerate.clear();
  mesh.triangle_edges.assign(nt, {~0u, ~0u, ~0u});
  // (key, triangle, corner) records, sorted: deterministic and without per-edge hashing.
  struct Use {
    uint64_t key;
    uint32_t tri;
    uint32_t corner;
  };
  std::vector<Use> uses;
  uses.reserve(3 * nt);
  for (size_t t = 0; t < nt; ++t) {
    uint32_t w[3];
    for (int c = 0; c < 3; ++c) w[c] = mesh.weld[mesh.indices[3 * t + c]];
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) {
      mesh.degenerate.push_back(static_cast<uint32_t>(t));
      continue;
    }
    for (uint32_t c = 0; c < 3; ++c) {
      const uint32_t a = w[c], b = w[(c + 1) % 3];
      const uint64_t key = (uint64_t{std::min(a, b)} << 32) | std::max(a, b);
      uses.push_back({key, static_cast<uint32_t>(t), c});
    }
  }
  std::sort(uses.begin(), uses.end(), [](const Use& x, const Use& y) {
    return x.key != y.key ? x.key < y.key : (x.tri != y.tri ? x.tri < y.tri : x.corner < y.corner);
  });

  mesh.edges.clear();
  bool manifold = !uses.empty();
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    MeshEdge e;
    e.v0 = static_cast<uint32_t>(uses[i].key >> 32);
    e.v1 = static_cast<uint32_t>(uses[i].key & 0xFFFFFFFFu);
    int forward = 0;  // traversals v0 -> v1
    for (; j < uses.size() && uses[j].key == uses[i].key; ++j) {
      const Use& u = uses[j];
      e.triangles.push_back(u.tri);
      mesh.triangle_edges[u.tri][u.corner] = static_cast<uint32_t>(mesh.edges.size());
      if (mesh.weld[mesh.indices[3 * u.tri + u.corner]] == e.v0) ++forward;
    }
    if (e.triangles.size() != 2 || forward != 1) manifold = false;
    mesh.edges.push_back(std::move(e));
    i = j;
  }
  mesh.closed_manifold = manifold;
}

void update_bounds(SceneMesh& mesh) {
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  for (const glm::vec3& p : mesh.positions) {
    const glm::vec3 w = glm::vec3(mesh.world * glm::vec4(p, 1.0f));
    lo = glm::min(lo, w);
    hi = glm::max(hi, w);
  }
  if (mesh.positions.empty()) {
    lo = glm::vec3(1.0f);
    hi = glm::vec3(-1.0f);
  }
  mesh.bounds_min = lo;
  mesh.bounds_max = hi;
}

void set_world(SceneMesh& mesh, const glm::mat4& world) {
  mesh.world = world;
  mesh.changed = true;
  update_bounds(mesh);
}

void build_planar_faces(SceneMesh& mesh) {
  mesh.faces.clear();
  const size_t nt = mesh.triangle_count();
  if (mesh.weld.size() != mesh.positions.size() || mesh.triangle_edges.size() != nt) {
    build_topology(mesh);
  }

  // Object-space extent, for the distance tolerance.
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (const glm::vec3& p : mesh.positions) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  const double diag = mesh.positions.empty() ? 0.0 : glm::length(hi - lo);
  const double dist_tol = double{kPlanarDistanceTolerance} * std::max(diag, 1e-30);

  // Unit normals; zero-area triangles (collinear) are left out like the degenerate ones.
  std::vector<glm::dvec3> n(nt, glm::dvec3(0.0));
  std::vector<bool> usable(nt, false);
  for (size_t t = 0; t < nt; ++t) {
    if (mesh.triangle_edges[t][0] == ~0u) continue;
    const glm::dvec3 c = tri_cross(mesh, t);
    const double len = glm::length(c);
    if (!(len > 0.0) || !std::isfinite(len)) continue;
    n[t] = c / len;
    usable[t] = true;
  }

  constexpr uint32_t kNone = ~0u;
  std::vector<uint32_t> face_of(nt, kNone);
  const double cos_crease = std::cos(double{kMinSpecularCreaseDegrees} * 3.14159265358979323846 / 180.0);
  for (size_t seed = 0; seed < nt; ++seed) {
    if (!usable[seed] || face_of[seed] != kNone) continue;
    const uint32_t f = static_cast<uint32_t>(mesh.faces.size());
    if (mesh.faces.size() == kMaxSpecularFaces) {
      throw Error("specular " + mesh_label(mesh) + " has more than " + std::to_string(kMaxSpecularFaces) +
                  " planar faces (see scenes/scene.hpp: a specular surface is a few planar faces)");
    }
    const glm::dvec3 ns = n[seed];
    const double ds = -glm::dot(ns, dpos(mesh, mesh.indices[3 * seed]));
    PlanarFace face;
    std::vector<uint32_t> stack{static_cast<uint32_t>(seed)};
    face_of[seed] = f;
    while (!stack.empty()) {
      const uint32_t t = stack.back();
      stack.pop_back();
      face.triangles.push_back(t);
      for (uint32_t ei : mesh.triangle_edges[t]) {
        for (uint32_t u : mesh.edges[ei].triangles) {
          if (u == t || !usable[u] || face_of[u] != kNone) continue;
          bool coplanar = 1.0 - glm::dot(n[u], ns) <= double{kPlanarNormalTolerance};
          for (int c = 0; c < 3 && coplanar; ++c) {
            coplanar = std::abs(glm::dot(ns, dpos(mesh, mesh.indices[3 * u + c])) + ds) <= dist_tol;
          }
          if (coplanar) {
            face_of[u] = f;
            stack.push_back(u);
          }
        }
      }
    }
    std::sort(face.triangles.begin(), face.triangles.end());
    mesh.faces.push_back(std::move(face));
  }
  if (mesh.faces.empty()) {
    throw Error("specular " + mesh_label(mesh) + " has no triangle with a non-zero area");
  }

  // Rule 1: neighbours in different faces meet at a real crease.
  for (const MeshEdge& e : mesh.edges) {
    for (size_t i = 0; i < e.triangles.size(); ++i) {
      for (size_t j = i + 1; j < e.triangles.size(); ++j) {
        const uint32_t a = e.triangles[i], b = e.triangles[j];
        if (!usable[a] || !usable[b] || face_of[a] == face_of[b]) continue;
        const double c = glm::dot(n[a], n[b]);
        if (c > cos_crease) {
          const double deg = std::acos(std::min(1.0, c)) * 180.0 / 3.14159265358979323846;
          throw Error("specular " + mesh_label(mesh) + " is not made of planar faces: triangles " + std::to_string(a) +
                      " and " + std::to_string(b) + " meet at " + std::to_string(deg) +
                      " degrees (a crease between planar faces must be at "
                      "least " +
                      std::to_string(kMinSpecularCreaseDegrees) +
                      " degrees; a curved specular surface is not supported)");
        }
      }
    }
  }

  // Planes and outlines.
  for (size_t fi = 0; fi < mesh.faces.size(); ++fi) {
    PlanarFace& face = mesh.faces[fi];
    glm::dvec3 sum(0.0);
    for (uint32_t t : face.triangles) sum += tri_cross(mesh, t);  // area weighted
    const glm::dvec3 nn = glm::normalize(sum);
    double dsum = 0.0;
    size_t count = 0;
    // Boundary: edges used once by this face, directed as the triangle traverses them.
    std::map<uint32_t, uint32_t> next;  // welded start -> welded end
    for (uint32_t t : face.triangles) {
      for (uint32_t c = 0; c < 3; ++c) {
        dsum += glm::dot(nn, dpos(mesh, mesh.indices[3 * t + c]));
        ++count;
        const MeshEdge& e = mesh.edges[mesh.triangle_edges[t][c]];
        size_t in_face = 0;
        for (uint32_t u : e.triangles) in_face += (usable[u] && face_of[u] == fi) ? 1 : 0;
        if (in_face > 2) {
          throw Error("specular " + mesh_label(mesh) + ": planar face " + std::to_string(fi) +
                      " has an edge shared by " + std::to_string(in_face) +
                      " of its triangles (a face must be a simple polygon)");
        }
        if (in_face == 2) continue;
        const uint32_t a = mesh.weld[mesh.indices[3 * t + c]];
        const uint32_t b = mesh.weld[mesh.indices[3 * t + (c + 1) % 3]];
        if (!next.emplace(a, b).second) {
          throw Error("specular " + mesh_label(mesh) + ": planar face " + std::to_string(fi) +
                      " is not a simple polygon (its boundary touches itself at vertex " +
                      std::to_string(mesh.weld_vertex[a]) + ")");
        }
      }
    }
    face.plane = glm::vec4(glm::vec3(nn), static_cast<float>(-dsum / static_cast<double>(count)));
    if (next.empty()) {
      throw Error("specular " + mesh_label(mesh) + ": planar face " + std::to_string(fi) +
                  " has no boundary (a closed planar sheet)");
    }
    const uint32_t start = next.begin()->first;
    uint32_t v = start;
    do {
      auto it = next.find(v);
      if (it == next.end() || face.outline.size() > next.size()) {
        throw Error("specular " + mesh_label(mesh) + ": planar face " + std::to_string(fi) +
                    " has an open boundary (a face must be a simple polygon)");
      }
      face.outline.push_back(mesh.weld_vertex[v]);
      v = it->second;
    } while (v != start);
    if (face.outline.size() != next.size()) {
      throw Error("specular " + mesh_label(mesh) + ": planar face " + std::to_string(fi) +
                  " has more than one boundary loop (holes are not supported)");
    }
  }
}

glm::vec4 world_plane(const SceneMesh& mesh, const PlanarFace& face) {
  glm::vec4 p = face.plane * glm::inverse(mesh.world);  // p M^-1, as eye_plane()
  const float len = glm::length(glm::vec3(p));
  return len > 0.0f ? p / len : p;
}

std::vector<glm::vec3> world_outline(const SceneMesh& mesh, const PlanarFace& face) {
  std::vector<glm::vec3> out;
  out.reserve(face.outline.size());
  for (uint32_t v : face.outline) out.push_back(glm::vec3(mesh.world * glm::vec4(mesh.positions[v], 1.0f)));
  return out;
}

void finalize(Scene& scene) {
  for (SceneMesh& m : scene.meshes) {
    build_topology(m);
    update_bounds(m);
    m.faces.clear();
    const SceneMaterial* sm = m.material >= 0 && static_cast<size_t>(m.material) < scene.materials.size()
                                  ? &scene.materials[static_cast<size_t>(m.material)]
                                  : nullptr;
    if (sm && sm->is_specular()) {
      build_planar_faces(m);
    } else if (sm && sm->alpha_mode == AlphaMode::Blend) {
      // A blended mesh's faces carry its filtered shadow's light volumes (docs/shadows.md); one
      // that breaks the rule (a curved pane) keeps none and casts no shadow.
      try {
        build_planar_faces(m);
      } catch (const Error&) {
        m.faces.clear();
      }
    }
  }
  scene.filter_textures.assign(scene.materials.size(), Texture{});
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const SceneMaterial& sm = scene.materials[i];
    if (sm.alpha_mode == AlphaMode::Blend && sm.base_color_texture >= 0 &&
        static_cast<size_t>(sm.base_color_texture) < scene.textures.size() &&
        usable(scene.textures[static_cast<size_t>(sm.base_color_texture)]))
      scene.filter_textures[i] = blend_filter_texture(sm, scene.textures[static_cast<size_t>(sm.base_color_texture)]);
  }
}

SceneMesh subdivide_mesh(const SceneMesh& mesh, int levels) {
  if (levels < 0 || levels > 6)
    throw Error("subdivide_mesh: mesh '" + mesh.name + "': levels " + std::to_string(levels) + " is outside 0..6");
  SceneMesh out = mesh;
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    std::vector<uint32_t> indices;
    indices.reserve(out.indices.size() * 4);
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const uint32_t n = static_cast<uint32_t>(out.positions.size());
      // (p_a + p_b) / 2 is the same whichever way round the edge is met.
      out.positions.push_back((out.positions[a] + out.positions[b]) * 0.5f);
      if (!out.normals.empty()) {
        const glm::vec3 s = out.normals[a] + out.normals[b];
        const float len = glm::length(s);
        out.normals.push_back(len > 0.0f ? s / len : out.normals[a]);
      }
      if (!out.colors.empty()) out.colors.push_back((out.colors[a] + out.colors[b]) * 0.5f);
      if (!out.texcoords.empty()) out.texcoords.push_back((out.texcoords[a] + out.texcoords[b]) * 0.5f);
      mid.emplace(key, n);
      return n;
    };
    for (size_t t = 0; t + 2 < out.indices.size(); t += 3) {
      const uint32_t a = out.indices[t], b = out.indices[t + 1], c = out.indices[t + 2];
      const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      indices.insert(indices.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
    }
    out.indices = std::move(indices);
  }
  out.faces.clear();
  build_topology(out);
  update_bounds(out);
  return out;
}

}  // namespace onyx
