#include "bench/studies/refraction_error_lib.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <glm/gtc/matrix_transform.hpp>

#include "pipeline/api.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/specular_math.hpp"

namespace onyx {
namespace {

// Segments start on the surface they leave; a hit closer than this (metres) is that surface.
constexpr double kMinT = 1e-9;

bool ray_box(const glm::dvec3& o, const glm::dvec3& inv_d, const glm::dvec3& lo, const glm::dvec3& hi, double t_max) {
  double t0 = 0.0, t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    double a = (lo[k] - o[k]) * inv_d[k], b = (hi[k] - o[k]) * inv_d[k];
    if (std::isnan(a) || std::isnan(b)) {  // 0 * inf: the ray runs in the slab's boundary plane
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}

glm::dvec3 reflect_direction(const glm::dvec3& d, const glm::dvec3& n) {
  return glm::normalize(d - 2.0 * glm::dot(d, n) * n);
}

glm::dvec3 to_point(const glm::dvec4& h) { return glm::dvec3(h) / h.w; }

// The levels the technique draws through a chain of faces, for one combination.
struct Chain {
  std::vector<uint8_t> reflective;  // per level reached: the technique takes the face as a mirror
  bool drawn = true;                // every face of the chain spawns an image from its level
  std::vector<SpecularView> views;  // levels 1..k
  // The same levels with the image correction in place of the 4x4 (the same 2D map; the 4x4
  // projection is singular and cannot be inverted for the technique's rays).
  std::vector<SpecularView> ray_views;
  std::vector<glm::dmat3> ray_image_inverse;  // per level: window -> the virtual camera's own window
  std::vector<glm::dmat4> ray_unproject;      // per level: inverse(projection x view)
};

// Frame::draw_level's test: a mirror or partial surface reflects on its front only, a refractive
// face both ways (not from its plane).
bool spawns_image(const SpecularFace& f, const glm::dvec3& eye) {
  const double side = plane_distance(f.plane, eye);
  return f.kind != SpecularFaceKind::Refractive ? side > 0.0 : side != 0.0;
}

std::vector<SpecularView> views_of(const SpecularView& v0, const SpecularScene& ss, const std::vector<int>& faces,
                                   const SpecularOptions& opt, int width, int height, Chain* c) {
  std::vector<SpecularView> out;
  SpecularView v = v0;
  for (int face : faces) {
    if (!spawns_image(ss.faces[static_cast<size_t>(face)], v.eye())) {
      if (c) c->drawn = false;
      return out;
    }
    bool reflective = false;
    v = specular_child_view(v, ss, face, opt, width, height, &reflective);
    if (c) c->reflective.push_back(reflective ? 1 : 0);
    out.push_back(v);
  }
  return out;
}

Chain chain_of(const SpecularView& v0, const SpecularScene& ss, const std::vector<int>& faces,
               const SpecularOptions& opt, int width, int height) {
  Chain c;
  c.views = views_of(v0, ss, faces, opt, width, height, &c);
  if (opt.correction == RefractionCorrection::Homography4x4) {
    SpecularOptions o = opt;
    o.correction = RefractionCorrection::Image;
    c.ray_views = views_of(v0, ss, faces, o, width, height, nullptr);
  } else {
    c.ray_views = c.views;
  }
  for (const SpecularView& v : c.ray_views) {
    c.ray_image_inverse.push_back(glm::inverse(v.image));
    c.ray_unproject.push_back(glm::inverse(v.projection * v.view_d));
  }
  return c;
}

SpecularView level_zero(const SpecularScene& ss) {
  SpecularView v0;
  v0.view = ss.view;
  v0.view_d = glm::dmat4(ss.view);
  v0.projection = glm::dmat4(ss.projection);
  return v0;
}

}  // namespace

// ---- the scene -------------------------------------------------------------------------------

void add_trace_group(RefractionSetup& s, std::vector<TraceTriangle> tris) {
  if (tris.empty()) return;
  RefractionSetup::Group g;
  g.lo = glm::dvec3(std::numeric_limits<double>::infinity());
  g.hi = -g.lo;
  for (const TraceTriangle& t : tris)
    for (const glm::dvec3& p : {t.a, t.b, t.c}) {
      g.lo = glm::min(g.lo, p);
      g.hi = glm::max(g.hi, p);
    }
  g.begin = s.triangles.size();
  s.triangles.insert(s.triangles.end(), tris.begin(), tris.end());
  g.end = s.triangles.size();
  s.groups.push_back(g);
}

RefractionSetup refraction_setup(const Scene& scene, const std::string& name, int width, int height) {
  RefractionSetup s;
  s.name = name;
  s.width = width;
  s.height = height;
  const CameraMatrices cam = scene_camera(scene, width, height);
  s.specular.view = cam.view;
  s.specular.projection = cam.projection;
  s.specular.faces = scene_specular_faces(scene);
  // The meshes render_scene draws in specular images, with the face numbering of
  // scene_specular_faces: meshes in file order, each specular mesh's planar faces in order.
  int next_face = 0;
  for (const SceneMesh& m : scene.meshes) {
    const SceneMaterial* sm = m.material >= 0 ? &scene.materials[static_cast<size_t>(m.material)] : nullptr;
    if (m.clip_surface || (sm && sm->alpha_mode == AlphaMode::Blend)) continue;
    std::vector<int> face_of(m.triangle_count(), -1);
    if (sm && sm->is_specular()) {
      for (size_t k = 0; k < m.faces.size(); ++k)
        for (uint32_t t : m.faces[k].triangles) face_of[t] = next_face + static_cast<int>(k);
      next_face += static_cast<int>(m.faces.size());
    }
    // render_scene's cull_of: refractive and double-sided materials are drawn without culling.
    const bool cull = !(sm && (sm->double_sided || sm->specular == SpecularKind::Refractive));
    const glm::dmat4 world(m.world);
    auto at = [&](uint32_t i) { return to_point(world * glm::dvec4(glm::dvec3(m.positions[i]), 1.0)); };
    std::vector<TraceTriangle> tris;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      TraceTriangle tri;
      tri.a = at(m.indices[3 * t]);
      tri.b = at(m.indices[3 * t + 1]);
      tri.c = at(m.indices[3 * t + 2]);
      tri.face = face_of[t];
      tri.cull_back = cull;
      tris.push_back(tri);
    }
    add_trace_group(s, std::move(tris));
  }
  if (next_face != static_cast<int>(s.specular.faces.size()))
    throw Error("refraction_setup: " + name + ": " + std::to_string(next_face) +
                " specular faces among the traced meshes, " + std::to_string(s.specular.faces.size()) +
                " from scene_specular_faces");
  return s;
}

// ---- exact rays --------------------------------------------------------------------------------

std::optional<TraceHit> trace_nearest(const RefractionSetup& s, const glm::dvec3& o, const glm::dvec3& d,
                                      int ignore_face, const glm::dvec4* clip) {
  std::optional<TraceHit> best;
  double t_best = std::numeric_limits<double>::infinity();
  const glm::dvec3 inv_d(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
  for (const RefractionSetup::Group& g : s.groups) {
    if (!ray_box(o, inv_d, g.lo, g.hi, t_best)) continue;
    for (size_t i = g.begin; i < g.end; ++i) {
      const TraceTriangle& tri = s.triangles[i];
      if (ignore_face >= 0 && tri.face == ignore_face) continue;
      const glm::dvec3 e1 = tri.b - tri.a, e2 = tri.c - tri.a;
      const glm::dvec3 p = glm::cross(d, e2);
      // det = -dot(d, e1 x e2): positive when the ray meets the counter-clockwise (front) side.
      const double det = glm::dot(e1, p);
      if (det == 0.0 || (tri.cull_back && det < 0.0)) continue;
      const double inv = 1.0 / det;
      const glm::dvec3 tv = o - tri.a;
      const double u = glm::dot(tv, p) * inv;
      if (u < 0.0 || u > 1.0) continue;
      const glm::dvec3 q = glm::cross(tv, e1);
      const double v = glm::dot(d, q) * inv;
      if (v < 0.0 || u + v > 1.0) continue;
      const double t = glm::dot(e2, q) * inv;
      if (!(t > kMinT) || !(t < t_best)) continue;
      const glm::dvec3 hit = o + t * d;
      if (clip && plane_distance(*clip, hit) < -kMinT) continue;
      t_best = t;
      best = TraceHit{t, i, hit};
    }
  }
  return best;
}

bool ExactPath::through_refractive() const {
  return std::any_of(transport.begin(), transport.end(), [](Transport t) { return t != Transport::Reflected; });
}

ExactPath trace_exact(const RefractionSetup& s, const glm::dvec3& origin, const glm::dvec3& dir, int depth) {
  ExactPath path;
  glm::dvec3 o = origin, d = glm::normalize(dir);
  path.vertices.push_back(o);
  path.directions.push_back(d);
  int ignore = -1;
  for (;;) {
    const std::optional<TraceHit> hit = trace_nearest(s, o, d, ignore);
    if (!hit) return path;
    const TraceTriangle& tri = s.triangles[hit->triangle];
    if (tri.face < 0 || static_cast<int>(path.faces.size()) >= depth) {
      path.hit = true;
      path.point = hit->point;
      path.vertices.push_back(hit->point);
      return path;
    }
    const SpecularFace& f = s.specular.faces[static_cast<size_t>(tri.face)];
    const glm::dvec3 n(f.plane);
    Transport how = Transport::Reflected;
    glm::dvec3 next = reflect_direction(d, n);
    if (f.kind == SpecularFaceKind::Refractive) {
      // The face's ior is the index behind its front side, 1 in front (SpecularFace::ior).
      const double eta = glm::dot(d, n) < 0.0 ? f.ior : 1.0 / f.ior;
      if (const std::optional<glm::dvec3> t = refract_direction(d, n, eta)) {
        next = *t;
        how = Transport::Refracted;
      } else {
        how = Transport::TotalInternalReflection;
      }
    }
    path.faces.push_back(tri.face);
    path.transport.push_back(how);
    path.vertices.push_back(hit->point);
    path.directions.push_back(next);
    o = hit->point;
    d = next;
    ignore = tri.face;
  }
}

namespace {
Ray unproject(const glm::dmat4& inv, int width, int height, double x, double y) {
  const double nx = 2.0 * x / width - 1.0, ny = 2.0 * y / height - 1.0;
  const glm::dvec3 near_p = to_point(inv * glm::dvec4(nx, ny, -1.0, 1.0));
  const glm::dvec3 far_p = to_point(inv * glm::dvec4(nx, ny, 1.0, 1.0));
  return Ray{near_p, glm::normalize(far_p - near_p)};
}

// Whether the technique's image at window point (x, y) is seen through `faces`, the exact path's
// (which ends on a surface). Level 0 is the camera's: its face is the exact one. At level j the
// technique's ray through the point (back through the level's image map, then its projection and
// view; clipped by the plane of the face the level is seen through, that face not drawn) must
// meet the path's next face, one the recursion spawns an image of from this level, or, at the
// path's last level, a surface that spawns no deeper image.
bool technique_follows(const RefractionSetup& s, const Chain& c, const std::vector<int>& faces, int depth, double x,
                       double y) {
  if (c.ray_views.size() != faces.size()) return false;
  for (size_t j = 0; j < faces.size(); ++j) {
    const SpecularView& v = c.ray_views[j];  // level j + 1
    glm::dvec3 q = c.ray_image_inverse[j] * glm::dvec3(x, y, 1.0);
    if (!(q.z > 0.0)) return false;  // beyond the map's line at infinity
    q /= q.z;
    const Ray r = unproject(c.ray_unproject[j], s.width, s.height, q.x, q.y);
    const std::optional<TraceHit> hit = trace_nearest(s, r.origin, r.dir, v.face, v.has_clip ? &v.clip : nullptr);
    if (!hit) return false;
    const int g = s.triangles[hit->triangle].face;
    const bool deeper =
        g >= 0 && static_cast<int>(j) + 1 < depth && spawns_image(s.specular.faces[static_cast<size_t>(g)], v.eye());
    if (j + 1 < faces.size() ? !deeper || g != faces[j + 1] : deeper) return false;
  }
  return true;
}

}  // namespace

Ray window_ray(const glm::dmat4& view, const glm::dmat4& projection, int width, int height, double x, double y) {
  return unproject(glm::inverse(projection * view), width, height, x, y);
}

// ---- the measurement ---------------------------------------------------------------------------

std::string RefractionCombination::label() const {
  return std::string(to_string(viewpoint)) + "+" + std::string(to_string(correction));
}

std::vector<RefractionCombination> all_refraction_combinations() {
  std::vector<RefractionCombination> v;
  for (RefractionViewpoint p : {RefractionViewpoint::Tangent, RefractionViewpoint::Snell})
    for (RefractionCorrection c :
         {RefractionCorrection::None, RefractionCorrection::Homography4x4, RefractionCorrection::Image})
      v.push_back({p, c});
  return v;
}

ErrorStats error_stats(std::vector<double> e) {
  ErrorStats s;
  s.count = e.size();
  if (e.empty()) return s;
  std::sort(e.begin(), e.end());
  double sum = 0.0, sq = 0.0;
  for (double x : e) sum += x, sq += x * x;
  const double n = static_cast<double>(e.size());
  s.mean = sum / n;
  s.rms = std::sqrt(sq / n);
  const size_t m = e.size() / 2;
  s.median = e.size() % 2 ? e[m] : 0.5 * (e[m - 1] + e[m]);
  const size_t rank = static_cast<size_t>(std::ceil(0.95 * n));
  s.p95 = e[std::clamp<size_t>(rank, 1, e.size()) - 1];
  s.max = e.back();
  return s;
}

RefractionError measure_refraction_error(const RefractionSetup& s, const std::vector<RefractionCombination>& combos,
                                         const MeasureOptions& opt) {
  if (opt.depth < 1 || opt.depth > kMaxSpecularDepth)
    throw Error("measure_refraction_error: depth " + std::to_string(opt.depth) + " is outside 1.." +
                std::to_string(kMaxSpecularDepth));
  const int W = s.width, H = s.height;
  RefractionError r;
  r.width = W;
  r.height = H;
  r.depth = opt.depth;
  r.pixels = static_cast<uint64_t>(W) * static_cast<uint64_t>(H);
  const SpecularView v0 = level_zero(s.specular);
  const glm::dmat4 inv = glm::inverse(v0.projection * v0.view_d);
  const size_t n_combos = combos.size();
  std::vector<SpecularOptions> options(n_combos);
  for (size_t i = 0; i < n_combos; ++i) {
    options[i].viewpoint = combos[i].viewpoint;
    options[i].correction = combos[i].correction;
    options[i].depth = opt.depth;
    r.combinations.push_back(CombinationError{combos[i], {}, 0, 0, 0, 0, {}, {}});
    if (opt.keep_maps) {
      r.combinations[i].error.assign(r.pixels, std::numeric_limits<float>::quiet_NaN());
      r.combinations[i].cls.assign(r.pixels, PixelClass::None);
    }
  }
  std::vector<std::map<std::vector<int>, Chain>> cache(n_combos);
  std::map<std::vector<int>, Chain> mirror_cache;
  std::vector<std::vector<double>> errors(n_combos);
  std::vector<double> mirror_errors;
  auto chain = [&](std::map<std::vector<int>, Chain>& c, const std::vector<int>& faces,
                   const SpecularOptions& o) -> const Chain& {
    auto it = c.find(faces);
    if (it == c.end()) it = c.emplace(faces, chain_of(v0, s.specular, faces, o, W, H)).first;
    return it->second;
  };
  auto window_error = [&](const SpecularView& v, const glm::dvec3& p, double cx, double cy, double& e) {
    const glm::dvec3 w = specular_window(v, p, W, H);
    if (!(w.z > 0.0)) return false;
    e = std::hypot(w.x - cx, w.y - cy);
    return true;
  };
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t pixel = static_cast<size_t>(y) * static_cast<size_t>(W) + static_cast<size_t>(x);
      const double cx = x + 0.5, cy = y + 0.5;
      const Ray ray = unproject(inv, W, H, cx, cy);
      const ExactPath path = trace_exact(s, ray.origin, ray.dir, opt.depth);
      auto mark = [&](size_t i, PixelClass c) {
        if (opt.keep_maps) r.combinations[i].cls[pixel] = c;
      };
      if (!path.through_refractive()) {
        // Reflections alone: the technique's mirror viewpoint is exact, a check of the machinery.
        if (!path.faces.empty() && path.hit) {
          const Chain& c = chain(mirror_cache, path.faces, SpecularOptions{});
          double e = 0.0;
          if (c.drawn && window_error(c.views.back(), path.point, cx, cy, e)) mirror_errors.push_back(e);
        }
        continue;
      }
      ++r.through_refractive;
      if (!opt.only_path.empty() &&
          (path.faces != opt.only_path || !std::all_of(path.transport.begin(), path.transport.end(),
                                                       [](Transport t) { return t == Transport::Refracted; }))) {
        ++r.excluded;
        for (size_t i = 0; i < n_combos; ++i) mark(i, PixelClass::Excluded);
        continue;
      }
      if (!path.hit) {
        ++r.to_background;
        for (size_t i = 0; i < n_combos; ++i) mark(i, PixelClass::ToBackground);
        continue;
      }
      for (size_t i = 0; i < n_combos; ++i) {
        CombinationError& ce = r.combinations[i];
        const Chain& c = chain(cache[i], path.faces, options[i]);
        if (!c.drawn) {
          ++ce.not_drawn;
          mark(i, PixelClass::NotDrawn);
          continue;
        }
        bool mismatch = false;
        for (size_t k = 0; k < path.faces.size(); ++k)
          mismatch = mismatch || ((path.transport[k] != Transport::Refracted) != (c.reflective[k] != 0));
        if (mismatch) {
          ++ce.mode_mismatches;
          mark(i, PixelClass::ModeMismatch);
          continue;
        }
        double e = 0.0;
        if (!window_error(c.views.back(), path.point, cx, cy, e)) {
          ++ce.behind_eye;
          mark(i, PixelClass::BehindEye);
          continue;
        }
        errors[i].push_back(e);
        if (technique_follows(s, c, path.faces, opt.depth, cx, cy)) {
          mark(i, PixelClass::Measured);
        } else {
          ++ce.other_path;
          mark(i, PixelClass::OtherPath);
        }
        if (opt.keep_maps) ce.error[pixel] = static_cast<float>(e);
      }
    }
  for (size_t i = 0; i < n_combos; ++i) r.combinations[i].stats = error_stats(std::move(errors[i]));
  r.reflection_only = error_stats(std::move(mirror_errors));
  return r;
}

// ---- the angle sweep ---------------------------------------------------------------------------

RefractionSetup slab_setup(const SlabSweep& sw, const SlabSweep::Config& config, double angle_degrees, int width,
                           int height) {
  if (!(config.thickness > 0.0) || !(angle_degrees >= 0.0 && angle_degrees < 90.0))
    throw Error("slab_setup: need thickness > 0 and 0 <= angle < 90 degrees");
  RefractionSetup s;
  s.name = config.label;
  s.width = width;
  s.height = height;
  const double w = sw.half_width, h = sw.half_height, z1 = -config.thickness;
  auto face = [&](const std::string& name, const glm::dvec4& plane, std::vector<glm::dvec3> outline) {
    SpecularFace f;
    f.kind = SpecularFaceKind::Refractive;
    f.ior = sw.ior;
    f.name = name;
    f.plane = plane;
    f.outline = std::move(outline);
    return f;
  };
  auto fan = [](const std::vector<glm::dvec3>& o, int face_id) {
    std::vector<TraceTriangle> t;
    for (size_t i = 1; i + 1 < o.size(); ++i) t.push_back(TraceTriangle{o[0], o[i], o[i + 1], face_id, false});
    return t;
  };
  // Outlines counter-clockwise from the front (the side the normal points to).
  s.specular.faces.push_back(face("front", {0, 0, 1, 0}, {{-w, -h, 0}, {w, -h, 0}, {w, h, 0}, {-w, h, 0}}));
  if (config.back_face)
    s.specular.faces.push_back(face("back", {0, 0, -1, z1}, {{-w, -h, z1}, {-w, h, z1}, {w, h, z1}, {w, -h, z1}}));
  for (size_t i = 0; i < s.specular.faces.size(); ++i)
    add_trace_group(s, fan(s.specular.faces[i].outline, static_cast<int>(i)));
  const double zb = config.back_face ? z1 - sw.background : z1, big = 1e3;
  add_trace_group(s, fan({{-big, -big, zb}, {big, -big, zb}, {big, big, zb}, {-big, big, zb}}, -1));
  const double a = glm::radians(angle_degrees);
  const glm::dvec3 eye(sw.distance * std::sin(a), 0.0, sw.distance * std::cos(a));
  s.specular.view = glm::mat4(glm::lookAt(eye, glm::dvec3(0.0), glm::dvec3(0, 1, 0)));
  s.specular.projection = glm::mat4(glm::perspective(
      glm::radians(sw.fov_degrees), static_cast<double>(width) / static_cast<double>(height), 0.05, 1e4));
  return s;
}

std::vector<int> slab_path(const SlabSweep::Config& config) {
  return config.back_face ? std::vector<int>{0, 1} : std::vector<int>{0};
}

std::vector<SlabSweepPoint> slab_sweep(const SlabSweep& sw, const std::vector<RefractionCombination>& combos, int width,
                                       int height) {
  std::vector<SlabSweepPoint> out;
  for (size_t k = 0; k < sw.configs.size(); ++k) {
    MeasureOptions mo;
    mo.depth = 2;
    mo.only_path = slab_path(sw.configs[k]);
    for (double a : sw.angles_degrees) {
      SlabSweepPoint p;
      p.config = k;
      p.angle_degrees = a;
      p.error = measure_refraction_error(slab_setup(sw, sw.configs[k], a, width, height), combos, mo);
      out.push_back(std::move(p));
    }
  }
  return out;
}

}  // namespace onyx
