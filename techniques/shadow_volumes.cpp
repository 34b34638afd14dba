#include "techniques/shadow_volumes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "framebuffer/error.hpp"

namespace onyx {

std::string_view to_string(ShadowMethod m) {
  switch (m) {
    case ShadowMethod::Capped: return "capped";
    case ShadowMethod::ZPass: return "zpass";
    case ShadowMethod::ZFail: return "zfail";
  }
  return "?";
}

bool parse_shadow_method(const std::string& s, ShadowMethod& out) {
  if (s == "capped") out = ShadowMethod::Capped;
  else if (s == "zpass") out = ShadowMethod::ZPass;
  else if (s == "zfail") out = ShadowMethod::ZFail;
  else return false;
  return true;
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
      const uint32_t a = weld[c.indices[t + static_cast<size_t>(k)]], b = weld[c.indices[t + static_cast<size_t>((k + 1) % 3)]];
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

ShadowVolume build_shadow_volume(const ShadowCaster& c, const glm::dvec4& light, double extrusion) {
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
    // The capped method's pyramid: the near vertices at the light (a directional light's apex is
    // at infinity: the side stays a quad, far behind the caster, which is what it approaches).
    if (light.w != 0.0) {
      push(v.pyramid, glm::dvec3(light) / light.w, ea, eb);
    } else {
      push(v.pyramid, b, a, ea);
      push(v.pyramid, b, ea, eb);
    }
  };
  for (size_t t = 0; t < n; ++t) {
    if (facing[t] == 0 && !v.every_face) continue;
    glm::dvec3 p[3] = {c.positions[c.indices[3 * t]], c.positions[c.indices[3 * t + 1]], c.positions[c.indices[3 * t + 2]]};
    if (v.every_face) {
      if (facing[t] == 0) continue;           // edge-on: a prism of no volume
      if (facing[t] < 0) std::swap(p[1], p[2]);  // an open mesh shadows from both sides
      for (int k = 0; k < 3; ++k) side(p[k], p[(k + 1) % 3]);
      push(v.light_cap, p[0], p[1], p[2]);
      push(v.dark_cap, extrude(light, p[0], extrusion), extrude(light, p[2], extrusion), extrude(light, p[1], extrusion));
    } else if (facing[t] > 0) {
      push(v.light_cap, p[0], p[1], p[2]);
    } else {
      // The dark side, extruded: it faces away from the light, outward at the far end.
      push(v.dark_cap, extrude(light, p[0], extrusion), extrude(light, p[1], extrusion), extrude(light, p[2], extrusion));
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
  v.complexity = sampled_complexity(c, light, v.every_face);
  return v;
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
                                           double extrusion, bool* built) {
  auto [it, fresh] = entries_.try_emplace({caster, light});
  Entry& e = it->second;
  const bool stale = fresh || e.version != c.version || e.light != pos || e.extrusion != extrusion;
  if (stale) {
    e.volume = build_shadow_volume(c, pos, extrusion);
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

ShadowResult render_shadowed(Context& ctx, const ShadowScene& scene, const ShadowOptions& opt, ShadowVolumeCache* cache) {
  ShadowResult r;
  const int bits = ctx.config().stencil_bits;
  const bool shadows = opt.enabled && !scene.casters.empty() && !scene.lights.empty();
  ShadowVolumeCache local;
  ShadowVolumeCache& vc = cache ? *cache : local;
  // Build (or fetch) every volume first: the budget is checked before anything is drawn.
  std::vector<std::vector<const ShadowVolume*>> volumes(scene.lights.size());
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
        const ShadowVolume& v = vc.get(c, scene.casters[c], l, scene.lights[l].position, opt.extrusion, &built);
        (built ? r.volumes_built : r.volumes_reused) += 1;
        volumes[l].push_back(&v);
        complexity += v.complexity;
      }
      r.complexity = std::max(r.complexity, complexity);
    }
    const int64_t up = static_cast<int64_t>(max - r.shad_zero), down = static_cast<int64_t>(r.shad_zero - r.shad_min);
    if (r.complexity > up || r.complexity > down)
      throw Error("shadow volumes: a ray can be inside " + std::to_string(r.complexity) +
                  " volumes at once, but " + std::to_string(bits) + " stencil bits count only " +
                  std::to_string(std::min(up, down)) + " around SHAD_ZERO = " + std::to_string(r.shad_zero) +
                  " (section 5.2's split); give --hw stencil_bits more bits or fewer casters");
  }
  const glm::dvec3 eye = [&] {
    const glm::dvec4 e = glm::inverse(glm::dmat4(scene.view)) * glm::dvec4(0, 0, 0, 1);
    return glm::dvec3(e) / e.w;
  }();

  const bool area = opt.level_area;
  {
    PassScope pass(ctx, PassKind::Opaque, "ambient");
    scene.draw_ambient(ctx);
  }
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    const ShadowLight& light = scene.lights[l];
    if (shadows) {
      {
        // The area to SHAD_ZERO: the whole screen, or the level's area (stencil 0).
        PassScope pass(ctx, PassKind::Clear, "shadow zero");
        ctx.stencil(area ? CompareFunc::Equal : CompareFunc::None, 0, ThesisStencilPass::Replace, r.shad_zero);
        ctx.apply_stencil();
      }
      ctx.color_mask(false, false, false, false);
      ctx.depth_write(Context::kNoBuffer);
      ctx.lighting_enable(false);
      ctx.texture_enable(false);
      ctx.fog_enable(false);
      ctx.stencil_enable(true);
      // Count where the stencil holds a shadow count (>= SHAD_MIN: GL's "ref <= stored").
      if (area) ctx.stencil_func(CompareFunc::LEqual, r.shad_min, 0xFFFFu);
      else ctx.stencil_func(CompareFunc::Always, 0, 0xFFFFu);
      ctx.load_matrix(scene.view);
      const bool zfail = opt.method == ShadowMethod::ZFail;
      // One counting pass (two-sided) or two (front, then back faces).
      auto count = [&](const std::vector<const std::vector<glm::vec3>*>& lists, StencilOp front, StencilOp back,
                       bool on_fail, CompareFunc depth, const std::string& label) {
        ctx.depth_function(0, depth);
        auto ops = [&](Face f, StencilOp op) {
          if (on_fail) ctx.stencil_op_face(f, StencilOp::Keep, op, StencilOp::Keep);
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
      std::vector<const std::vector<glm::vec3>*> lists;
      for (const ShadowVolume* v : volumes[l]) {
        lists.push_back(&v->sides);
        if (zfail) {
          lists.push_back(&v->light_cap);
          lists.push_back(&v->dark_cap);
        }
      }
      const std::string name = "light " + std::to_string(light.index);
      if (zfail) count(lists, StencilOp::Decr, StencilOp::Incr, true, CompareFunc::Less, "zfail " + name);
      else count(lists, StencilOp::Incr, StencilOp::Decr, false, CompareFunc::Less, "zpass " + name);
      if (opt.method == ShadowMethod::Capped) {
        // The image-space cap for every volume the camera is inside: the pyramid, Z off, reversed.
        std::vector<const std::vector<glm::vec3>*> capped;
        for (size_t c = 0; c < scene.casters.size(); ++c)
          if (eye_in_shadow(scene.casters[c], light.position, eye)) capped.push_back(&volumes[l][c]->pyramid);
        if (!capped.empty()) {
          count(capped, StencilOp::Decr, StencilOp::Incr, false, CompareFunc::Always, "cap " + name);
          r.caps += static_cast<int64_t>(capped.size());
        }
      }
      ctx.cull_face(CullMode::Back);
      ctx.color_mask(true, true, true, true);
      ctx.stencil_func(CompareFunc::Equal, r.shad_zero, 0xFFFFu);
      ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Keep);
    }
    {
      PassScope pass(ctx, PassKind::Lighting, "light " + std::to_string(light.index));
      scene.draw_lit(ctx, light.index);
    }
    if (shadows && area) {
      // Section 5.2: every shadow value back to 0, the level's area again.
      PassScope pass(ctx, PassKind::Clear, "shadow values to 0");
      ctx.stencil(CompareFunc::GEqual, r.shad_min, ThesisStencilPass::Replace, 0);
      ctx.apply_stencil();
    }
  }
  if (area) ctx.stencil(CompareFunc::Equal, 0, ThesisStencilPass::Keep, 0);
  else if (shadows) ctx.stencil_enable(false);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_write(0);
  ctx.cull_face(CullMode::Back);
  return r;
}

}  // namespace onyx
