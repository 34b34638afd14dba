#include "techniques/shadow_volumes.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>

#include "pipeline/api.hpp"
#include "techniques/specular_math.hpp"

namespace onyx {

void ShadowResult::add(const ShadowResult& o) {
  volumes_built += o.volumes_built;
  volumes_reused += o.volumes_reused;
  caps += o.caps;
  volume_passes += o.volume_passes;
  two_sided_saved += o.two_sided_saved;
  complexity = std::max(complexity, o.complexity);
  shad_zero = o.shad_zero;
  shad_min = o.shad_min;
  volumes_reclassified += o.volumes_reclassified;
  light_volumes += o.light_volumes;
  filtered += o.filtered;
  prisms_skipped += o.prisms_skipped;
  volumes_jittered += o.volumes_jittered;
  generations += o.generations;
  light_volumes_culled += o.light_volumes_culled;
}

uint32_t shadow_zero(int bits) { return bits <= 0 ? 0u : static_cast<uint32_t>((3ull << bits) / 4); }
uint32_t shadow_min(int bits) { return bits <= 0 ? 0u : static_cast<uint32_t>((1ull << bits) / 2); }

namespace {

// Direction from p towards the light (not normalised).
glm::dvec3 to_light(const glm::dvec4& light, const glm::dvec3& p) {
  return light.w != 0.0 ? glm::dvec3(light) / light.w - p : glm::dvec3(light);
}

glm::dvec3 extrude(const glm::dvec4& light, const glm::dvec3& p, double extrusion) {
  return p - glm::normalize(to_light(light, p)) * extrusion;
}

void push(std::vector<glm::vec3>& out, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  out.emplace_back(a);
  out.emplace_back(b);
  out.emplace_back(c);
}

// Moller-Trumbore: the ray o + t d hits triangle (a, b, c) at t in (t0, t1)?
bool hits(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
          double t0, double t1, double* t_out = nullptr) {
  const glm::dvec3 e1 = b - a, e2 = c - a;
  const glm::dvec3 p = glm::cross(d, e2);
  const double det = glm::dot(e1, p);
  if (std::abs(det) < 1e-300) return false;
  const double inv = 1.0 / det;
  const glm::dvec3 s = o - a;
  const double u = glm::dot(s, p) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const glm::dvec3 q = glm::cross(s, e1);
  const double v = glm::dot(d, q) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = glm::dot(e2, q) * inv;
  if (t_out) *t_out = t;
  return t > t0 && t < t1;
}

// How many of the caster's triangles a ray from the light crosses, at most, sampled through
// every triangle's centre: for every-face volumes the prisms a ray can be inside at once; for a
// silhouette volume half of it (a ray enters a closed caster's volume once per two crossings).
int sampled_complexity(const ShadowCaster& c, const glm::dvec4& light, bool every_face) {
  const size_t n = c.indices.size() / 3;
  int best = 0;
  for (size_t t = 0; t < n; ++t) {
    const glm::dvec3 a = c.positions[c.indices[3 * t]], b = c.positions[c.indices[3 * t + 1]],
                     cc = c.positions[c.indices[3 * t + 2]];
    const glm::dvec3 centre = (a + b + cc) / 3.0;
    const glm::dvec3 dir = -to_light(light, centre);
    const glm::dvec3 origin = light.w != 0.0 ? glm::dvec3(light) / light.w : centre - dir * 1e6;
    int count = 0;
    for (size_t u = 0; u < n; ++u)
      if (hits(origin, dir, c.positions[c.indices[3 * u]], c.positions[c.indices[3 * u + 1]],
               c.positions[c.indices[3 * u + 2]], 1e-9, 1e300))
        ++count;
    best = std::max(best, count);
  }
  return every_face ? best : (best + 1) / 2;
}

}  // namespace

ShadowCaster make_shadow_caster(std::string name, std::vector<glm::dvec3> positions, std::vector<uint32_t> indices) {
  ShadowCaster c;
  c.name = std::move(name);
  c.positions = std::move(positions);
  c.indices = std::move(indices);
  // Weld: the first vertex at each position.
  std::map<std::array<double, 3>, uint32_t> first;
  std::vector<uint32_t> weld(c.positions.size());
  for (size_t i = 0; i < c.positions.size(); ++i) {
    const glm::dvec3 p = c.positions[i];
    weld[i] = first.try_emplace({p.x + 0.0, p.y + 0.0, p.z + 0.0}, static_cast<uint32_t>(i)).first->second;
  }
  // Directed edges per undirected edge.
  std::map<std::pair<uint32_t, uint32_t>, std::vector<std::pair<uint32_t, bool>>> edges;  // -> (triangle, a<b)
  for (size_t t = 0; t + 2 < c.indices.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = weld[c.indices[t + static_cast<size_t>(k)]],
                     b = weld[c.indices[t + static_cast<size_t>((k + 1) % 3)]];
      if (a == b) continue;
      edges[{std::min(a, b), std::max(a, b)}].push_back({static_cast<uint32_t>(t / 3), a < b});
    }
  c.closed_manifold = !edges.empty();
  for (const auto& [e, uses] : edges) {
    c.edges.push_back({e.first, e.second});
    std::vector<uint32_t> tris;
    for (const auto& u : uses) tris.push_back(u.first);
    std::sort(tris.begin(), tris.end());
    c.edge_triangles.push_back(tris);
    if (uses.size() != 2 || uses[0].second == uses[1].second) c.closed_manifold = false;
  }
  return c;
}

ShadowVolume build_shadow_volume(const ShadowCaster& c, const glm::dvec4& light, double extrusion,
                                 const std::vector<Bounds>* receivers) {
  ShadowVolume v;
  const size_t n = c.indices.size() / 3;
  // Facing of every triangle: > 0 towards the light, < 0 away, 0 edge-on (or degenerate).
  std::vector<int> facing(n, 0);
  bool edge_on = false;
  for (size_t t = 0; t < n; ++t) {
    const glm::dvec3 a = c.positions[c.indices[3 * t]], b = c.positions[c.indices[3 * t + 1]],
                     cc = c.positions[c.indices[3 * t + 2]];
    const glm::dvec3 nrm = glm::cross(b - a, cc - a);
    const double len = glm::length(nrm);
    if (!(len > 0.0)) continue;  // degenerate: no facing, no volume
    const glm::dvec3 l = to_light(light, (a + b + cc) / 3.0);
    const double cosine = glm::dot(nrm / len, glm::normalize(l));
    if (std::abs(cosine) < 1e-9) edge_on = true;
    facing[t] = cosine > 0.0 ? 1 : cosine < 0.0 ? -1 : 0;
  }
  v.every_face = !c.closed_manifold || c.edges.empty() || edge_on;
  auto side = [&](const glm::dvec3& a, const glm::dvec3& b) {  // edge a -> b of a light-facing triangle
    const glm::dvec3 ea = extrude(light, a, extrusion), eb = extrude(light, b, extrusion);
    push(v.sides, b, a, ea);
    push(v.sides, b, ea, eb);
    push(v.sides_origin, b, a, a);
    push(v.sides_origin, b, a, b);
    // The capped method's pyramid: the near vertices at the light (a directional light's apex is
    // at infinity: the side stays a quad, far behind the caster, which is what it approaches).
    if (light.w != 0.0) {
      const glm::dvec3 apex = glm::dvec3(light) / light.w;
      push(v.pyramid, apex, ea, eb);
      push(v.pyramid_origin, apex, a, b);
    } else {
      push(v.pyramid, b, a, ea);
      push(v.pyramid, b, ea, eb);
      push(v.pyramid_origin, b, a, a);
      push(v.pyramid_origin, b, a, b);
    }
  };
  for (size_t t = 0; t < n; ++t) {
    if (facing[t] == 0 && !v.every_face) continue;
    glm::dvec3 p[3] = {c.positions[c.indices[3 * t]], c.positions[c.indices[3 * t + 1]],
                       c.positions[c.indices[3 * t + 2]]};
    if (v.every_face) {
      if (facing[t] == 0) continue;              // edge-on: a prism of no volume
      if (facing[t] < 0) std::swap(p[1], p[2]);  // an open mesh shadows from both sides
      if (receivers) {
        // Nothing behind the triangle's plane (away from the light): the prism holds nothing.
        const glm::dvec3 nrm = glm::normalize(glm::cross(p[1] - p[0], p[2] - p[0]));
        bool behind = false;
        for (const Bounds& b : *receivers)
          for (int k = 0; k < 8 && !behind; ++k) {
            const glm::dvec3 q((k & 1) ? b.max.x : b.min.x, (k & 2) ? b.max.y : b.min.y, (k & 4) ? b.max.z : b.min.z);
            behind = glm::dot(nrm, q - p[0]) < -1e-7;  // beyond a tenth of a micron
          }
        if (!behind) {
          ++v.prisms_skipped;
          continue;
        }
      }
      for (int k = 0; k < 3; ++k) side(p[k], p[(k + 1) % 3]);
      push(v.near_cap, p[0], p[1], p[2]);
      push(v.dark_cap, extrude(light, p[0], extrusion), extrude(light, p[2], extrusion),
           extrude(light, p[1], extrusion));
      push(v.dark_cap_origin, p[0], p[2], p[1]);
    } else if (facing[t] < 0) {
      // The dark side, extruded: it faces away from the light, outward at the far end. At its own
      // place, turned towards the light, it is the near cap: the volume is what lies behind the
      // dark side (bounded by the silhouette's sides like the light-facing side would be), so a
      // lit face of the caster never ties in depth with a cap (a tie shadows it or not by the
      // rounding of two transforms: stripes, where z-fail counts a specular image's shadows). The
      // dark faces it ties with get no light from it anyway.
      push(v.dark_cap, extrude(light, p[0], extrusion), extrude(light, p[1], extrusion),
           extrude(light, p[2], extrusion));
      push(v.dark_cap_origin, p[0], p[1], p[2]);
      push(v.near_cap, p[0], p[2], p[1]);
    }
  }
  if (!v.every_face) {
    for (size_t e = 0; e < c.edges.size(); ++e) {
      const std::vector<uint32_t>& tris = c.edge_triangles[e];
      if (tris.size() != 2 || facing[tris[0]] == facing[tris[1]]) continue;
      const uint32_t lit = facing[tris[0]] > 0 ? tris[0] : tris[1];
      // The edge's direction in the lit triangle's winding.
      const uint32_t* idx = &c.indices[3 * size_t{lit}];
      const glm::dvec3 e0 = c.positions[c.edges[e][0]], e1 = c.positions[c.edges[e][1]];
      glm::dvec3 a = e0, b = e1;
      for (int k = 0; k < 3; ++k) {
        const glm::dvec3 p = c.positions[idx[k]], q = c.positions[idx[(k + 1) % 3]];
        if (p == e1 && q == e0) {
          a = e1;
          b = e0;
        }
      }
      side(a, b);
      ++v.silhouette_edges;
    }
  }
  v.pyramid.insert(v.pyramid.end(), v.dark_cap.begin(), v.dark_cap.end());
  v.pyramid_origin.insert(v.pyramid_origin.end(), v.dark_cap_origin.begin(), v.dark_cap_origin.end());
  v.complexity = sampled_complexity(c, light, v.every_face);
  return v;
}

ShadowVolume transform_shadow_volume(const ShadowVolume& v, const glm::dmat4& m) {
  ShadowVolume out = v;
  const bool flip = glm::determinant(glm::dmat3(m)) < 0.0;
  for (std::vector<glm::vec3>* list : {&out.sides, &out.near_cap, &out.dark_cap, &out.pyramid, &out.sides_origin,
                                       &out.dark_cap_origin, &out.pyramid_origin}) {
    for (glm::vec3& p : *list) p = glm::vec3(glm::dvec3(m * glm::dvec4(glm::dvec3(p), 1.0)));
    if (flip)  // a mirror turns the winding round: keep the faces outward
      for (size_t i = 0; i + 2 < list->size(); i += 3) std::swap((*list)[i + 1], (*list)[i + 2]);
  }
  return out;
}

double jitter_constant(const ShadowCaster& c, const glm::dvec3& centre, double extrusion) {
  if (c.positions.empty()) return 0.0;
  glm::dvec3 sum(0.0);
  for (const glm::dvec3& p : c.positions) sum += p;
  const double d = glm::length(sum / static_cast<double>(c.positions.size()) - centre);
  return d > 0.0 ? extrusion / d : 0.0;
}

ShadowVolume jitter_shadow_volume(const ShadowVolume& v, const glm::dvec3& centre, const glm::dvec3& jitter,
                                  SoftShadowJitter mode, double constant) {
  if (mode == SoftShadowJitter::Exact)
    throw Error("jitter_shadow_volume: the exact jitter rebuilds the volume from the jittered light");
  ShadowVolume out = v;
  const glm::vec3 apex(centre);
  auto move = [&](std::vector<glm::vec3>& list, const std::vector<glm::vec3>& origin) {
    if (origin.size() != list.size())
      throw Error("jitter_shadow_volume: the volume has no extrusion origins (not built by build_shadow_volume)");
    for (size_t i = 0; i < list.size(); ++i) {
      const glm::dvec3 p(list[i]), o(origin[i]);
      if (list[i] == origin[i]) {
        if (origin[i] == apex) list[i] = glm::vec3(p + jitter);  // the pyramid's apex: the light itself
        continue;                                                // on the caster: stays
      }
      if (mode == SoftShadowJitter::Approx) {
        list[i] = glm::vec3(p - constant * jitter);
        continue;
      }
      // The lever about the caster vertex (figure "Jittered Light Shadow Volumes"): the far vertex
      // moves against the light by b2 / b1, for the jitter's part across the ray (its part along
      // the ray does not move a vertex extruded by a fixed length).
      const glm::dvec3 ray = o - centre;
      const double b1 = glm::length(ray);
      if (!(b1 > 0.0)) continue;
      const glm::dvec3 u = ray / b1;
      const glm::dvec3 across = jitter - glm::dot(jitter, u) * u;
      list[i] = glm::vec3(p - (glm::length(p - o) / b1) * across);
    }
  };
  move(out.sides, v.sides_origin);
  move(out.dark_cap, v.dark_cap_origin);
  move(out.pyramid, v.pyramid_origin);
  return out;
}

ShadowCaster clip_caster(const ShadowCaster& c, const glm::dvec4& plane) {
  std::vector<glm::dvec3> positions;
  std::vector<uint32_t> indices;
  for (size_t t = 0; t + 2 < c.indices.size(); t += 3) {
    // Sutherland-Hodgman against plane_distance > 0, then a fan.
    std::vector<glm::dvec3> poly;
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 a = c.positions[c.indices[t + static_cast<size_t>(k)]];
      const glm::dvec3 b = c.positions[c.indices[t + static_cast<size_t>((k + 1) % 3)]];
      const double da = plane_distance(plane, a), db = plane_distance(plane, b);
      if (da > 0.0) poly.push_back(a);
      if ((da > 0.0) != (db > 0.0)) poly.push_back(a + (b - a) * (da / (da - db)));
    }
    for (size_t k = 1; k + 1 < poly.size(); ++k) {
      const uint32_t base = static_cast<uint32_t>(positions.size());
      positions.insert(positions.end(), {poly[0], poly[k], poly[k + 1]});
      indices.insert(indices.end(), {base, base + 1, base + 2});
    }
  }
  return make_shadow_caster(c.name + " (in front of a face)", std::move(positions), std::move(indices));
}

namespace {

// The light's signed distance from the plane (a directional light: the cosine of its direction).
double light_side(const glm::dvec4& plane, const glm::dvec4& light) {
  return light.w != 0.0 ? plane_distance(plane, glm::dvec3(light) / light.w)
                        : glm::dot(glm::dvec3(plane), glm::dvec3(light));
}

bool in_front(const ShadowCaster& c, const glm::dvec4& plane) {  // a vertex strictly in front
  return std::any_of(c.positions.begin(), c.positions.end(),
                     [&](const glm::dvec3& p) { return plane_distance(plane, p) > 1e-9; });
}

bool wholly_in_front(const ShadowCaster& c, const glm::dvec4& plane) {  // no vertex behind (on it counts as in front)
  return std::all_of(c.positions.begin(), c.positions.end(),
                     [&](const glm::dvec3& p) { return plane_distance(plane, p) >= -1e-9; });
}

// The region a light reaches through a convex face: the face as the near cap, the outline
// extruded away from the light, the far cap; every triangle turned outward about the centre.
std::vector<glm::vec3> light_volume(const glm::dvec4& light, const std::vector<glm::dvec3>& outline, double extrusion) {
  std::vector<glm::dvec3> far;
  for (const glm::dvec3& p : outline) far.push_back(extrude(light, p, extrusion));
  glm::dvec3 centre(0.0);
  for (size_t i = 0; i < outline.size(); ++i) centre += outline[i] + far[i];
  centre /= 2.0 * static_cast<double>(outline.size());
  std::vector<glm::dvec3> tris;
  for (size_t i = 1; i + 1 < outline.size(); ++i) {
    tris.insert(tris.end(), {outline[0], outline[i], outline[i + 1]});
    tris.insert(tris.end(), {far[0], far[i], far[i + 1]});
  }
  for (size_t i = 0; i < outline.size(); ++i) {
    const size_t j = (i + 1) % outline.size();
    tris.insert(tris.end(), {outline[i], outline[j], far[j]});
    tris.insert(tris.end(), {outline[i], far[j], far[i]});
  }
  std::vector<glm::vec3> out;
  for (size_t i = 0; i + 2 < tris.size(); i += 3) {
    const glm::dvec3 nrm = glm::cross(tris[i + 1] - tris[i], tris[i + 2] - tris[i]);
    if (glm::dot(nrm, tris[i] - centre) < 0.0) std::swap(tris[i + 1], tris[i + 2]);
    push(out, tris[i], tris[i + 1], tris[i + 2]);
  }
  return out;
}

}  // namespace

VirtualLight glass_light(size_t casters, size_t own_caster, size_t source, const glm::dvec4& light,
                         const glm::dvec4& plane, const std::vector<glm::dvec3>& outline,
                         const std::vector<glm::dvec2>& uv, double transmittance, const glm::dvec3& color,
                         const Texture* filter, double extrusion, std::string name) {
  VirtualLight vl;
  vl.source = static_cast<int>(source);
  vl.name = std::move(name);
  vl.weight = transmittance;
  vl.color = color;
  vl.position = light;
  vl.through = true;
  const glm::dvec3 n(plane);
  const double a = light_side(plane, light);
  // The light must reach the face's front; a face edge-on to the light passes none.
  vl.active = a > 1e-9 && outline.size() >= 3 && light.w != 0.0;
  if (!vl.active) return vl;
  vl.light_volumes.push_back(light_volume(light, outline, extrusion));
  vl.planes.push_back(plane);
  vl.outlines.push_back(outline);
  LightStage st;
  st.position = light;
  st.source = true;
  for (size_t c = 0; c < casters; ++c)
    if (c != own_caster) st.casters.push_back(c);
  vl.stages.push_back(std::move(st));
  vl.own_casters = {own_caster};
  if (filter && uv.size() == outline.size() && outline.size() >= 4) {
    // Texture coordinates of a receiver point P: where the ray from the light through P meets the
    // face's plane, X = (a P - L d(P)) / (a - d(P)), d the plane's distance; the face's (u, v) is
    // affine in X on the plane (from corners 0, 1 and 3). Everything is linear in P before the
    // division by q = a - d(P): four texgen planes, the texture unit divides (projective texture).
    const glm::dvec3 l = glm::dvec3(light) / light.w, x0 = outline[0];
    const glm::dvec3 e1 = outline[1] - x0, e2 = outline[3] - x0;
    // The dual basis of (e1, e2) in the plane.
    const double g11 = glm::dot(e1, e1), g12 = glm::dot(e1, e2), g22 = glm::dot(e2, e2), det = g11 * g22 - g12 * g12;
    if (std::abs(det) > 1e-300) {
      const glm::dvec3 d1 = (g22 * e1 - g12 * e2) / det, d2 = (g11 * e2 - g12 * e1) / det;
      const glm::dvec2 du = uv[1] - uv[0], dv = uv[3] - uv[0];
      auto coords = [&](const glm::dvec3& p) {  // (s_h, t_h, q) at P
        const double dp = glm::dot(n, p) + plane.w, q = a - dp;
        const glm::dvec3 xh = a * p - l * dp - x0 * q;  // (X - X0) q
        const double s1 = glm::dot(xh, d1), s2 = glm::dot(xh, d2);
        return glm::dvec3(uv[0].x * q + du.x * s1 + dv.x * s2, uv[0].y * q + du.y * s1 + dv.y * s2, q);
      };
      const glm::dvec3 f0 = coords(glm::dvec3(0.0));
      const glm::dvec3 fx = coords({1, 0, 0}) - f0, fy = coords({0, 1, 0}) - f0, fz = coords({0, 0, 1}) - f0;
      vl.filter_planes[0] = {fx[0], fy[0], fz[0], f0[0]};
      vl.filter_planes[1] = {fx[1], fy[1], fz[1], f0[1]};
      vl.filter_planes[2] = {0, 0, 0, 0};
      vl.filter_planes[3] = {fx[2], fy[2], fz[2], f0[2]};
      vl.filter = filter;
    }
  }
  return vl;
}

namespace {

// A convex polygon of the plane seen from a point light (overlapping_lights): the central
// projection onto the plane at unit distance along `axis`, in the basis (u, v).
using Polygon2 = std::vector<glm::dvec2>;

double signed_area(const Polygon2& p) {
  double a = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const glm::dvec2 &x = p[i], &y = p[(i + 1) % p.size()];
    a += x.x * y.y - x.y * y.x;
  }
  return 0.5 * a;
}

// The outline's part in front of the light (dot(x - L, axis) > 0, a little margin), projected;
// counter-clockwise.
Polygon2 project_outline(const std::vector<glm::dvec3>& outline, const glm::dvec3& l, const glm::dvec3& axis,
                         const glm::dvec3& u, const glm::dvec3& v) {
  std::vector<glm::dvec3> front;
  auto depth = [&](const glm::dvec3& x) { return glm::dot(x - l, axis) - 1e-6 * glm::length(x - l); };
  for (size_t i = 0; i < outline.size(); ++i) {
    const glm::dvec3 &a = outline[i], &b = outline[(i + 1) % outline.size()];
    const double da = depth(a), db = depth(b);
    if (da > 0.0) front.push_back(a);
    if ((da > 0.0) != (db > 0.0)) front.push_back(a + (b - a) * (da / (da - db)));
  }
  Polygon2 out;
  for (const glm::dvec3& x : front) {
    const glm::dvec3 q = (x - l) / glm::dot(x - l, axis);
    out.emplace_back(glm::dot(q, u), glm::dot(q, v));
  }
  if (signed_area(out) < 0.0) std::reverse(out.begin(), out.end());
  return out;
}

// Sutherland-Hodgman: the convex polygon p cut by the convex, counter-clockwise polygon c.
Polygon2 intersect(Polygon2 p, const Polygon2& c) {
  for (size_t i = 0; i < c.size() && !p.empty(); ++i) {
    const glm::dvec2 a = c[i], e = c[(i + 1) % c.size()] - a;
    auto inside = [&](const glm::dvec2& x) { return e.x * (x.y - a.y) - e.y * (x.x - a.x); };
    Polygon2 next;
    for (size_t k = 0; k < p.size(); ++k) {
      const glm::dvec2 x = p[k], y = p[(k + 1) % p.size()];
      const double dx = inside(x), dy = inside(y);
      if (dx >= 0.0) next.push_back(x);
      if ((dx >= 0.0) != (dy >= 0.0)) next.push_back(x + (y - x) * (dx / (dx - dy)));
    }
    p = std::move(next);
  }
  return p;
}

bool contains(const Polygon2& c, const Polygon2& p, double eps) {
  for (size_t i = 0; i < c.size(); ++i) {
    const glm::dvec2 a = c[i], e = c[(i + 1) % c.size()] - a;
    for (const glm::dvec2& x : p)
      if (e.x * (x.y - a.y) - e.y * (x.x - a.x) < -eps * glm::length(e)) return false;
  }
  return c.size() >= 3;
}

glm::dvec3 mean_colour(const Texture& t) {
  glm::dvec3 sum(0.0);
  for (uint32_t x : t.texels) sum += glm::dvec3(x & 0xFFu, (x >> 8) & 0xFFu, (x >> 16) & 0xFFu);
  return t.texels.empty() ? glm::dvec3(1.0) : sum / (255.0 * static_cast<double>(t.texels.size()));
}

}  // namespace

std::vector<VirtualLight> overlapping_lights(const std::vector<VirtualLight>& through, size_t casters, int max_faces) {
  std::vector<VirtualLight> out;
  if (max_faces < 2) return out;
  // The lights through one face each, by source (and position: one frame's jitter).
  std::map<std::pair<int, std::array<double, 4>>, std::vector<const VirtualLight*>> groups;
  for (const VirtualLight& vl : through)
    if (vl.active && vl.through && vl.own_casters.size() == 1 && vl.outlines.size() == 1 && vl.position.w != 0.0)
      groups[{vl.source, {vl.position.x, vl.position.y, vl.position.z, vl.position.w}}].push_back(&vl);
  for (const auto& group : groups) {
    const std::vector<const VirtualLight*>& faces = group.second;  // (not a binding: lambdas capture it)
    const glm::dvec4 light = faces[0]->position;
    const glm::dvec3 l = glm::dvec3(light) / light.w;
    const size_t n = faces.size();
    // Each set is projected from the light along its first face's mean direction: the set
    // overlaps only inside that face's cone, which lies in front of the light along the axis.
    // proj[r][j]: face j (any j) in the frame of first face r.
    std::vector<std::vector<Polygon2>> proj(n);
    std::vector<double> tiny(n, 0.0);
    for (size_t r = 0; r < n; ++r) {
      glm::dvec3 axis(0.0);
      for (const glm::dvec3& p : faces[r]->outlines[0]) axis += glm::normalize(p - l);
      if (!(glm::length(axis) > 0.0)) continue;
      axis = glm::normalize(axis);
      const glm::dvec3 u =
          glm::normalize(glm::cross(axis, std::abs(axis.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
      const glm::dvec3 v = glm::cross(axis, u);
      proj[r].resize(n);
      for (size_t j = 0; j < n; ++j) proj[r][j] = project_outline(faces[j]->outlines[0], l, axis, u, v);
      tiny[r] = 1e-9 * std::abs(signed_area(proj[r][r]));
    }
    auto same_mesh = [&](const std::vector<size_t>& set, size_t j) {  // a mesh filters the light once
      return std::any_of(set.begin(), set.end(),
                         [&](size_t s) { return faces[s]->own_casters[0] == faces[j]->own_casters[0]; });
    };
    // Face j's caster shadows all of the set's overlap q: q lies within j's outline and one of the
    // set's faces lies wholly behind j's plane (every point beyond the set's faces is beyond j).
    auto shadowed = [&](const std::vector<size_t>& set, const Polygon2& q) {
      for (size_t j = 0; j < n; ++j) {
        if (std::find(set.begin(), set.end(), j) != set.end() || same_mesh(set, j)) continue;
        if (!contains(proj[set[0]][j], q, 1e-9)) continue;
        for (size_t s : set)
          if (std::all_of(faces[s]->outlines[0].begin(), faces[s]->outlines[0].end(),
                          [&](const glm::dvec3& p) { return plane_distance(faces[j]->planes[0], p) < -1e-9; }))
            return true;
      }
      return false;
    };
    auto emit = [&](const std::vector<size_t>& set) {
      VirtualLight vl;
      vl.source = faces[set[0]]->source;
      vl.position = light;
      vl.through = true;
      vl.active = true;
      LightStage st;
      st.position = light;
      st.source = true;
      for (size_t s : set) {
        const VirtualLight& f = *faces[s];
        vl.name += (vl.name.empty() ? "" : " + ") + f.name;
        vl.weight *= f.weight;
        vl.color *= f.color;
        vl.light_volumes.push_back(f.light_volumes[0]);
        vl.planes.push_back(f.planes[0]);
        vl.outlines.push_back(f.outlines[0]);
        vl.own_casters.push_back(f.own_casters[0]);
        if (f.filter && !vl.filter) {
          vl.filter = f.filter;
          std::copy(std::begin(f.filter_planes), std::end(f.filter_planes), std::begin(vl.filter_planes));
        } else if (f.filter) {
          vl.color *= mean_colour(*f.filter);
        }
      }
      for (size_t c = 0; c < casters; ++c)
        if (std::find(vl.own_casters.begin(), vl.own_casters.end(), c) == vl.own_casters.end()) st.casters.push_back(c);
      vl.stages.push_back(std::move(st));
      out.push_back(std::move(vl));
    };
    // The sets by size, smallest first (each once: its faces in ascending order), so that the cap
    // leaves out the deepest overlaps.
    struct Set {
      std::vector<size_t> faces;
      Polygon2 overlap;
    };
    std::vector<Set> level;
    for (size_t r = 0; r < n; ++r)
      if (!proj[r].empty() && tiny[r] > 0.0) level.push_back({{r}, proj[r][r]});
    size_t emitted = 0;
    for (int size = 2; size <= max_faces && !level.empty() && emitted < kMaxOverlapLights; ++size) {
      std::vector<Set> next;
      for (const Set& set : level)
        for (size_t j = set.faces.back() + 1;
             j < n && emitted < kMaxOverlapLights && next.size() < 4 * kMaxOverlapLights; ++j) {
          if (same_mesh(set.faces, j)) continue;
          const size_t r = set.faces[0];
          Polygon2 q = intersect(set.overlap, proj[r][j]);
          if (q.size() < 3 || !(std::abs(signed_area(q)) > tiny[r])) continue;
          Set grown{set.faces, std::move(q)};
          grown.faces.push_back(j);
          if (!shadowed(grown.faces, grown.overlap)) {
            emit(grown.faces);
            ++emitted;
          }
          next.push_back(std::move(grown));
        }
      level = std::move(next);
    }
  }
  return out;
}

VirtualLight mirror_light(const std::vector<ShadowCaster>& casters, size_t source, const glm::dvec4& light,
                          const glm::dvec4& plane, const std::vector<glm::dvec3>& outline, double weight,
                          double extrusion, std::string name) {
  VirtualLight vl;
  vl.source = static_cast<int>(source);
  vl.name = std::move(name);
  vl.weight = weight;
  const glm::dmat4 m = reflection_matrix(plane);
  vl.transform = m;
  vl.position = m * light;
  vl.active = light_side(plane, light) > 0.0 && outline.size() >= 3;
  if (!vl.active) return vl;
  vl.light_volumes.push_back(light_volume(vl.position, outline, extrusion));
  vl.planes.push_back(plane);
  vl.outlines.push_back(outline);
  // Casters with a vertex in front of the face: they shadow the reflected light after the face
  // (from the virtual light) and before it (their stored volume, reclassified by M_r). Casters
  // wholly behind the face are not on any path of its light.
  LightStage after, before;
  after.position = vl.position;
  before.position = light;
  before.transform = m;
  before.source = true;
  for (size_t c = 0; c < casters.size(); ++c) {
    if (!in_front(casters[c], plane)) continue;
    if (wholly_in_front(casters[c], plane)) {
      after.casters.push_back(c);
      before.casters.push_back(c);
    } else {
      // Partly behind the face (the wall a mirror hangs on, with the room's other walls): its part
      // behind the face is on no path of the reflected light, and would shadow all of it.
      ShadowCaster front = clip_caster(casters[c], plane);
      if (front.indices.empty()) continue;
      after.clipped.push_back(front);
      before.clipped.push_back(std::move(front));
    }
  }
  vl.stages = {after, before};
  return vl;
}

VirtualLight second_bounce(const std::vector<ShadowCaster>& casters, const VirtualLight& first, const glm::dvec4& plane,
                           const std::vector<glm::dvec3>& outline, double weight, int clip_levels, double extrusion,
                           std::string name) {
  VirtualLight vl;
  vl.source = first.source;
  vl.name = std::move(name);
  vl.weight = first.weight * weight;
  const glm::dmat4 m = reflection_matrix(plane);
  vl.transform = m * first.transform;
  vl.position = m * first.position;
  vl.active = first.active && !first.through && light_side(plane, first.position) > 0.0 && outline.size() >= 3 &&
              first.planes.size() == 1;
  if (!vl.active) return vl;
  vl.light_volumes.push_back(light_volume(vl.position, outline, extrusion));
  if (clip_levels >= 2) {
    // The first face seen in this one: its outline mirrored, the pyramid from the new virtual
    // light through it.
    std::vector<glm::dvec3> mirrored;
    for (const glm::dvec3& p : first.outlines[0]) mirrored.emplace_back(m * glm::dvec4(p, 1.0));
    std::reverse(mirrored.begin(), mirrored.end());
    vl.light_volumes.push_back(light_volume(vl.position, mirrored, extrusion));
  }
  vl.planes = {first.planes[0], plane};
  vl.outlines = {first.outlines[0], outline};
  LightStage after, between, before;
  after.position = vl.position;
  between.position = first.position;
  between.transform = m;
  before.position = first.stages.back().position;  // the source light
  before.transform = vl.transform;
  before.source = true;
  for (size_t c = 0; c < casters.size(); ++c) {
    const bool front_second = in_front(casters[c], plane), front_first = in_front(casters[c], first.planes[0]);
    if (front_second) after.casters.push_back(c);
    if (front_second && front_first) between.casters.push_back(c);
    if (front_first) before.casters.push_back(c);
  }
  vl.stages = {after, between, before};
  return vl;
}

std::vector<VirtualLight> mirror_through_panes(const VirtualLight& mirror,
                                               const std::vector<const VirtualLight*>& panes,
                                               const std::vector<ShadowCaster>& casters, double extrusion) {
  std::vector<VirtualLight> out;
  if (!mirror.active || mirror.through || mirror.planes.size() != 1 || mirror.stages.size() != 2) return out;
  const glm::dvec4& mplane = mirror.planes[0];
  const std::vector<glm::dvec3>& moutline = mirror.outlines[0];
  // Do the outlines a and b overlap, seen from the point light l (b beyond a or before it)?
  auto overlap = [&](const glm::dvec3& l, const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
    glm::dvec3 axis(0.0);
    for (const glm::dvec3& p : a) axis += glm::normalize(p - l);
    if (!(glm::length(axis) > 0.0)) return false;
    axis = glm::normalize(axis);
    const glm::dvec3 u =
        glm::normalize(glm::cross(axis, std::abs(axis.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
    const glm::dvec3 v = glm::cross(axis, u);
    const Polygon2 pa = project_outline(a, l, axis, u, v), pb = project_outline(b, l, axis, u, v);
    const Polygon2 q = intersect(pa, pb);
    return q.size() >= 3 && std::abs(signed_area(q)) > 1e-9 * std::abs(signed_area(pa));
  };
  const glm::dvec3 source = glm::dvec3(mirror.stages[1].position) / mirror.stages[1].position.w;
  const glm::dvec3 virt = glm::dvec3(mirror.position) / mirror.position.w;
  for (const VirtualLight* p : panes) {
    if (!p->active || !p->through || p->source != mirror.source || p->own_casters.size() != 1 ||
        p->outlines.size() != 1 || p->position.w == 0.0 || mirror.position.w == 0.0)
      continue;
    const std::vector<glm::dvec3>& o = p->outlines[0];
    if (!std::all_of(o.begin(), o.end(), [&](const glm::dvec3& x) { return plane_distance(mplane, x) > 1e-9; }))
      continue;
    const size_t own = p->own_casters[0];
    const std::string clipped_name = own < casters.size() ? casters[own].name + " (in front of a face)" : "";
    glm::dvec3 color = p->color;
    if (p->filter) color *= mean_colour(*p->filter);
    for (int side = 0; side < 2; ++side) {  // 0: the pane after the bounce, 1: before it
      if (side == 0 ? !overlap(virt, moutline, o) : !overlap(source, moutline, o)) continue;
      VirtualLight vl = mirror;
      vl.name = mirror.name + (side == 0 ? " then " : " after ") + p->name;
      vl.weight *= p->weight;
      vl.color *= color;
      if (side == 0) {
        vl.light_volumes.push_back(light_volume(mirror.position, o, extrusion));
      } else {
        // The pane's volume from the source, reflected: after the bounce, where the light that
        // crossed the pane goes. A reflection turns the triangles inward: rewound.
        std::vector<glm::vec3> lv = light_volume(p->position, o, extrusion);
        for (glm::vec3& x : lv) x = glm::vec3(glm::dvec3(mirror.transform * glm::dvec4(glm::dvec3(x), 1.0)));
        for (size_t i = 0; i + 2 < lv.size(); i += 3) std::swap(lv[i + 1], lv[i + 2]);
        vl.light_volumes.push_back(std::move(lv));
      }
      LightStage& st = vl.stages[static_cast<size_t>(side)];  // mirror_light's {after, before}
      std::erase(st.casters, own);
      std::erase_if(st.clipped, [&](const ShadowCaster& c) { return c.name == clipped_name; });
      out.push_back(std::move(vl));
    }
  }
  return out;
}

bool eye_in_shadow(const ShadowCaster& c, const glm::dvec4& light, const glm::dvec3& eye) {
  // Section 4.1.2: the light-to-view segment against the caster's bounding box, then the caster,
  // then the distances: the hit must lie between the light and the eye.
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (const glm::dvec3& p : c.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const glm::dvec3 dir = to_light(light, eye);  // eye towards the light
  const double t_max = light.w != 0.0 ? 1.0 : 1e300;
  // Slab test of the segment eye + t dir, t in (0, t_max).
  double t0 = 0.0, t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(dir[k]) < 1e-300) {
      if (eye[k] < lo[k] || eye[k] > hi[k]) return false;
      continue;
    }
    double a = (lo[k] - eye[k]) / dir[k], b = (hi[k] - eye[k]) / dir[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  for (size_t t = 0; t + 2 < c.indices.size(); t += 3)
    if (hits(eye, dir, c.positions[c.indices[t]], c.positions[c.indices[t + 1]], c.positions[c.indices[t + 2]], 1e-12,
             t_max - 1e-12))
      return true;
  return false;
}

const ShadowVolume& ShadowVolumeCache::get(size_t caster, const ShadowCaster& c, size_t light, const glm::dvec4& pos,
                                           double extrusion, bool* built, const std::vector<Bounds>* receivers) {
  auto [it, fresh] = entries_.try_emplace({caster, light});
  Entry& e = it->second;
  const bool stale = fresh || e.version != c.version || e.light != pos || e.extrusion != extrusion;
  if (stale) {
    e.volume = build_shadow_volume(c, pos, extrusion, receivers);
    e.version = c.version;
    e.light = pos;
    e.extrusion = extrusion;
  }
  if (built) *built = stale;
  return e.volume;
}

namespace {

void draw_list(Context& ctx, const std::vector<glm::vec3>& tris) {
  if (tris.empty()) return;
  VertexInput v;
  v.positions = tris;
  ctx.draw_triangles(v);
}

}  // namespace

ShadowResult render_shadowed(Context& ctx, const ShadowScene& scene, const ShadowOptions& opt,
                             ShadowVolumeCache* cache) {
  ShadowResult r;
  const int bits = ctx.config().stencil_bits;
  const bool shadows = opt.enabled && !scene.casters.empty() && !scene.lights.empty();
  ShadowVolumeCache local;
  ShadowVolumeCache& vc = cache ? *cache : local;
  const std::vector<Bounds>* rec = scene.receivers.empty() ? nullptr : &scene.receivers;
  // Build (or fetch) every volume first: the budget is checked before anything is drawn.
  std::vector<std::vector<const ShadowVolume*>> volumes(scene.lights.size());
  std::deque<ShadowVolume> jittered;  // the approximations' moved copies (stable addresses)
  if (shadows) {
    Requirements req;
    req.stencil_bits = 2;
    ctx.require(req, "shadow volumes (shadows.enabled)");
    r.shad_zero = shadow_zero(bits);
    r.shad_min = shadow_min(bits);
    const uint32_t max = (1u << bits) - 1u;
    for (size_t l = 0; l < scene.lights.size(); ++l) {
      int complexity = 0;
      for (size_t c = 0; c < scene.casters.size(); ++c) {
        bool built = false;
        const ShadowLight& sl = scene.lights[l];
        // A jittered point light under an approximation: the centre's volume (built once, kept),
        // moved (section 6.1.2).
        const bool approx =
            opt.jitter != SoftShadowJitter::Exact && sl.position.w != 0.0 && sl.jitter != glm::dvec3(0.0);
        const glm::dvec3 centre = glm::dvec3(sl.position) / (sl.position.w != 0.0 ? sl.position.w : 1.0) - sl.jitter;
        const ShadowVolume& v =
            vc.get(c, scene.casters[c], l, approx ? glm::dvec4(centre, 1.0) : sl.position, opt.extrusion, &built, rec);
        (built ? r.volumes_built : r.volumes_reused) += 1;
        if (built) r.prisms_skipped += static_cast<int64_t>(v.prisms_skipped);
        if (approx) {
          jittered.push_back(jitter_shadow_volume(v, centre, sl.jitter, opt.jitter,
                                                  jitter_constant(scene.casters[c], centre, opt.extrusion)));
          ++r.volumes_jittered;
          volumes[l].push_back(&jittered.back());
        } else {
          volumes[l].push_back(&v);
        }
        complexity += v.complexity;
      }
      r.complexity = std::max(r.complexity, complexity);
    }
    // A virtual light counts its light volume (one down) and its casters twice over (after and
    // before the bounce): bounded by the source's complexity, twice, and one.
    for (const VirtualLight& vl : scene.virtual_lights) {
      if (!vl.active) continue;
      int complexity = static_cast<int>(vl.light_volumes.size());
      for (const LightStage& st : vl.stages) {
        for (size_t c : st.casters) complexity += volumes[static_cast<size_t>(vl.source)][c]->complexity;
        for (const ShadowCaster& cc : st.clipped)
          complexity += build_shadow_volume(cc, st.position, opt.extrusion, rec).complexity;
      }
      r.complexity = std::max(r.complexity, complexity);
    }
    const int64_t up = static_cast<int64_t>(max - r.shad_zero), down = static_cast<int64_t>(r.shad_zero - r.shad_min);
    if (r.complexity > up || r.complexity > down)
      throw Error("shadow volumes: a ray can be inside " + std::to_string(r.complexity) + " volumes at once, but " +
                  std::to_string(bits) + " stencil bits count only " + std::to_string(std::min(up, down)) +
                  " around SHAD_ZERO = " + std::to_string(r.shad_zero) +
                  " (section 5.2's split); give --hw stencil_bits more bits or fewer casters");
  }
  const glm::dvec3 eye = [&] {
    const glm::dvec4 e = glm::inverse(glm::dmat4(scene.view)) * glm::dvec4(0, 0, 0, 1);
    return glm::dvec3(e) / e.w;
  }();

  const bool area = opt.level_area;
  // One counting pass (two-sided) or two (front faces, then back faces) over `lists`: zpass
  // INCR front / DECR back where the depth passes, zfail INCR back / DECR front where it fails;
  // `reversed` swaps the two (the capped method's second rendering, light volumes).
  auto count = [&](const std::vector<const std::vector<glm::vec3>*>& lists, bool zfail, bool reversed,
                   CompareFunc depth, const std::string& label) {
    StencilOp front = zfail ? StencilOp::DecrWrap : StencilOp::IncrWrap,
              back = zfail ? StencilOp::IncrWrap : StencilOp::DecrWrap;
    if (reversed) std::swap(front, back);
    ctx.depth_function(0, depth);
    auto ops = [&](Face f, StencilOp op) {
      if (zfail) ctx.stencil_op_face(f, StencilOp::Keep, op, StencilOp::Keep);
      else ctx.stencil_op_face(f, StencilOp::Keep, StencilOp::Keep, op);
    };
    if (opt.two_sided) {
      PassScope pass(ctx, PassKind::ShadowVolume, label);
      ctx.two_sided_stencil(true);
      ops(Face::Front, front);
      ops(Face::Back, back);
      ctx.cull_face(CullMode::None);
      for (const auto* list : lists) draw_list(ctx, *list);
      ctx.two_sided_stencil(false);
      ++r.volume_passes;
      ++r.two_sided_saved;
    } else {
      for (int side = 0; side < 2; ++side) {
        PassScope pass(ctx, PassKind::ShadowVolume, label + (side == 0 ? " front" : " back"));
        ops(Face::Front, side == 0 ? front : back);
        ops(Face::Back, side == 0 ? front : back);
        ctx.cull_face(side == 0 ? CullMode::Back : CullMode::Front);
        for (const auto* list : lists) draw_list(ctx, *list);
        ++r.volume_passes;
      }
    }
  };
  // The counting state: the area at SHAD_ZERO, colour and Z writes off, counting where the
  // stencil holds a count (>= SHAD_MIN: GL's "ref <= stored") in a level's area.
  auto begin_counting = [&](const std::string& label) {
    {
      PassScope pass(ctx, PassKind::Clear, "shadow zero " + label);
      ctx.stencil(area ? CompareFunc::Equal : CompareFunc::None, 0, ThesisStencilPass::Replace, r.shad_zero);
      ctx.apply_stencil();
    }
    ctx.color_mask(false, false, false, false);
    ctx.depth_write(Context::kNoBuffer);
    ctx.lighting_enable(false);
    ctx.texture_enable(false);
    // Fog is left as the caller set it (colour writes are off here; the lit passes need it).
    ctx.stencil_enable(true);
    // Modular counting in the bits below SHAD_MIN's (the write mask keeps SHAD_MIN's bit, which
    // marks the counting area): the order in which faces arrive cannot saturate a count, whatever
    // the depth complexity; only the net count, within the budget, has to fit.
    ctx.stencil_write_mask(r.shad_min - 1u);
    if (area) ctx.stencil_func(CompareFunc::Equal, r.shad_min, r.shad_min);
    else ctx.stencil_func(CompareFunc::Always, 0, 0xFFFFu);
    ctx.load_matrix(scene.view);
  };
  // Lit where the count is `lit` (SHAD_ZERO; one below it inside a light volume).
  auto light_where = [&](uint32_t lit, int light, const std::string& label, bool keep_texture = false) {
    ctx.cull_face(CullMode::Back);
    ctx.color_mask(true, true, true, true);
    ctx.stencil_write_mask(0xFFFFu);
    ctx.stencil_func(CompareFunc::Equal, lit, 0xFFFFu);
    ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Keep);
    {
      PassScope pass(ctx, PassKind::Lighting, label);
      scene.draw_lit(ctx, light, keep_texture);
    }
    if (area) {
      // Section 5.2: every shadow value back to 0, the level's area again.
      PassScope pass(ctx, PassKind::Clear, "shadow values to 0");
      ctx.stencil(CompareFunc::GEqual, r.shad_min, ThesisStencilPass::Replace, 0);
      ctx.apply_stencil();
    }
  };
  {
    PassScope pass(ctx, PassKind::Opaque, "ambient");
    scene.draw_ambient(ctx);
  }
  const bool zfail = opt.method == ShadowMethod::ZFail;
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    const ShadowLight& light = scene.lights[l];
    const std::string name = "light " + std::to_string(light.index);
    if (!shadows) {
      PassScope pass(ctx, PassKind::Lighting, name);
      scene.draw_lit(ctx, light.index, false);
      continue;
    }
    begin_counting(name);
    ++r.generations;
    std::vector<const std::vector<glm::vec3>*> lists;
    for (size_t c = 0; c < volumes[l].size(); ++c) {
      const ShadowVolume* v = volumes[l][c];
      lists.push_back(&v->sides);
      if (zfail || !scene.casters[c].in_depth) lists.push_back(&v->near_cap);
      if (zfail) lists.push_back(&v->dark_cap);
    }
    count(lists, zfail, false, CompareFunc::Less, (zfail ? "zfail " : "zpass ") + name);
    if (opt.method == ShadowMethod::Capped) {
      // The image-space cap for every volume the camera is inside: the pyramid, Z off, reversed.
      std::vector<const std::vector<glm::vec3>*> capped;
      for (size_t c = 0; c < scene.casters.size(); ++c)
        if (eye_in_shadow(scene.casters[c], light.position, eye)) capped.push_back(&volumes[l][c]->pyramid);
      if (!capped.empty()) {
        count(capped, false, true, CompareFunc::Always, "cap " + name);
        r.caps += static_cast<int64_t>(capped.size());
      }
    }
    light_where(r.shad_zero, light.index, name);
  }
  // Light from specular faces (section 4.3): a virtual light lights its light volume, counted one
  // below SHAD_ZERO (z-fail, reversed), less the shadows of its casters: the ones in front of the
  // face from the virtual light, and the stored volumes of the real light reclassified by the
  // face's transform.
  for (const VirtualLight& vl : scene.virtual_lights) {
    if (!shadows) break;
    if (!vl.active) continue;
    const std::string name = "virtual light " + vl.name;
    const size_t src = static_cast<size_t>(vl.source);
    // The cache keys a virtual light's stages after the real lights.
    const size_t base = scene.lights.size() + 4 * static_cast<size_t>(&vl - scene.virtual_lights.data());
    std::vector<const ShadowVolume*> own;
    std::vector<ShadowVolume> moved;
    std::deque<ShadowVolume> cut;  // the clipped casters' volumes (stable addresses)
    for (size_t si = 0; si < vl.stages.size(); ++si) {
      const LightStage& st = vl.stages[si];
      const bool identity = st.transform == glm::dmat4(1.0);
      for (const ShadowCaster& cc : st.clipped) {
        cut.push_back(build_shadow_volume(cc, st.position, opt.extrusion, rec));
        ++r.volumes_built;
        if (identity) {
          own.push_back(&cut.back());
        } else {
          moved.push_back(transform_shadow_volume(cut.back(), st.transform));
          ++r.volumes_reclassified;
        }
      }
      for (size_t c : st.casters) {
        const ShadowVolume* v = nullptr;
        if (st.source) {
          v = volumes[src][c];
          ++r.volumes_reused;
        } else {
          bool built = false;
          v = &vc.get(c, scene.casters[c], base + si, st.position, opt.extrusion, &built, rec);
          (built ? r.volumes_built : r.volumes_reused) += 1;
        }
        if (identity) {
          own.push_back(v);
        } else {
          moved.push_back(transform_shadow_volume(*v, st.transform));
          ++r.volumes_reclassified;
        }
      }
    }
    const bool lighting_was = ctx.lighting().enabled;  // a culled light gives it back (below)
    begin_counting(name);
    std::vector<const std::vector<glm::vec3>*> lv;
    for (const auto& v : vl.light_volumes) lv.push_back(&v);
    count(lv, true, true, CompareFunc::Less, "light volume " + vl.name);
    const uint32_t lit = r.shad_zero - static_cast<uint32_t>(vl.light_volumes.size());
    if (opt.cull_light_volumes) {
      // Does any pixel of the area hold a visible point inside the light volumes? Only there
      // could the light be added (its shadows only raise the count). Every such pixel is covered by
      // the first volume's faces (the view ray leaves it behind the point, on the kept side of a
      // level's clip plane), so they are drawn with Z off, counting where the stencil holds the
      // lit value: the occlusion counter's "something was drawn".
      bool any = false;
      {
        PassScope pass(ctx, PassKind::ShadowVolume, "light volume query " + vl.name);
        ctx.stencil_func(CompareFunc::Equal, lit, 0xFFFFu);
        ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Keep);
        ctx.depth_function(0, CompareFunc::Always);
        ctx.cull_face(CullMode::None);
        const int q = ctx.begin_query();
        draw_list(ctx, vl.light_volumes[0]);
        ctx.end_query();
        any = ctx.query_result(q) > 0;
      }
      if (!any) {
        // The state a lit pass would have left: colour writes, the lighting, all stencil bits.
        ++r.light_volumes_culled;
        ctx.lighting_enable(lighting_was);
        ctx.cull_face(CullMode::Back);
        ctx.color_mask(true, true, true, true);
        ctx.stencil_write_mask(0xFFFFu);
        if (area) {
          PassScope pass(ctx, PassKind::Clear, "shadow values to 0");
          ctx.stencil(CompareFunc::GEqual, r.shad_min, ThesisStencilPass::Replace, 0);
          ctx.apply_stencil();
        }
        continue;
      }
      if (area) ctx.stencil_func(CompareFunc::Equal, r.shad_min, r.shad_min);
      else ctx.stencil_func(CompareFunc::Always, 0, 0xFFFFu);
    }
    std::vector<const std::vector<glm::vec3>*> lists;
    std::vector<const ShadowVolume*> all = own;
    for (const ShadowVolume& v : moved) all.push_back(&v);
    for (const ShadowVolume* v : all) {
      lists.push_back(&v->sides);
      lists.push_back(&v->near_cap);
      lists.push_back(&v->dark_cap);
    }
    count(lists, true, false, CompareFunc::Less, "zfail " + name);
    // The source light moved to the virtual position, its colour times the face's weight (and the
    // filter colour, per channel: the light is filtered before the lighting clamp, as light is).
    const LightSource saved = ctx.lighting().lights[static_cast<size_t>(scene.lights[src].index)];
    const int li = scene.lights[src].index;
    const glm::dmat4 view_d(scene.view);
    const glm::dvec3 dir_world = glm::dvec3(glm::inverse(view_d) * glm::dvec4(glm::dvec3(saved.spot_direction), 0.0));
    ctx.load_matrix(scene.view);
    ctx.light_position(li, glm::vec4(vl.position));
    ctx.light_spot(li, glm::vec3(glm::dvec3(vl.transform * glm::dvec4(dir_world, 0.0))), saved.spot_exponent,
                   saved.spot_cutoff);
    const glm::vec4 w(glm::vec3(vl.weight * vl.color), static_cast<float>(vl.weight));
    ctx.light_color(li, saved.ambient * w, saved.diffuse * w, saved.specular * w);
    if (vl.filter) {
      // Figure 4.14: the face's texture projected from the light filters its light.
      ctx.texture_image(*vl.filter);
      ctx.texture_env(TexEnv::Modulate, glm::vec4(0.0f));
      ctx.texture_filter(TexFilter::Bilinear);
      ctx.texture_wrap(TexWrap::Clamp, TexWrap::Clamp);
      for (int k = 0; k < 4; ++k) ctx.texgen(k, TexGenMode::EyeLinear, glm::vec4(vl.filter_planes[k]));
      ctx.texture_enable(true);
      ++r.filtered;
    }
    light_where(lit, li, name, vl.filter != nullptr);
    if (vl.filter) {
      for (int k = 0; k < 4; ++k) ctx.texgen(k, TexGenMode::Off, glm::vec4(k == 0, k == 1, k == 2, k == 3));
      ctx.texture_enable(false);
    }
    ctx.load_identity();
    ctx.light_position(li, saved.position);
    ctx.light_spot(li, saved.spot_direction, saved.spot_exponent, saved.spot_cutoff);
    ctx.light_color(li, saved.ambient, saved.diffuse, saved.specular);
    ctx.load_matrix(scene.view);
    ++r.light_volumes;
  }
  if (area) ctx.stencil(CompareFunc::Equal, 0, ThesisStencilPass::Keep, 0);
  else if (shadows) ctx.stencil_enable(false);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_write(0);
  ctx.cull_face(CullMode::Back);
  return r;
}

}  // namespace onyx
