#include "techniques/specular.hpp"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "pipeline/api.hpp"
#include "techniques/specular_math.hpp"

namespace onyx {

glm::dvec3 SpecularView::eye() const {
  const glm::dvec4 e = glm::inverse(view_d) * glm::dvec4(0, 0, 0, 1);
  return glm::dvec3(e) / e.w;
}

namespace {

// Whether face f draws its own reflection as a second image (a thin wall's Fresnel reflection).
bool own_reflection(const SpecularFace& f, const SpecularOptions& opt) {
  return opt.fresnel && f.kind == SpecularFaceKind::Refractive && f.reflectance > 0.0;
}

}  // namespace

int specular_stencil_bits(int depth) {
  int bits = 0;
  while ((1 << bits) - 1 < depth) ++bits;
  return bits;
}

namespace {

glm::dvec3 face_centre(const SpecularFace& f) {
  glm::dvec3 c(0.0);
  for (const glm::dvec3& p : f.outline) c += p;
  return f.outline.empty() ? c : c / static_cast<double>(f.outline.size());
}

// Four points of the face's outline in general position for the quad-to-quad map: the corners of
// a quadrilateral face; four outline vertices spread evenly round a polygon; a triangle's corners
// and its centroid (any four coplanar points, no three collinear, fix the map between two images
// of the plane).
std::array<glm::dvec3, 4> correction_points(const SpecularFace& f) {
  const size_t n = f.outline.size();
  if (n == 3) return {f.outline[0], f.outline[1], f.outline[2], face_centre(f)};
  std::array<glm::dvec3, 4> q;
  for (size_t i = 0; i < 4; ++i) q[i] = f.outline[(i * n) / 4];
  return q;
}

// The x-y shear of section 3.4 about the face's plane: P -> P + j L(P), j in the plane.
glm::dmat4 shear_matrix(const glm::dvec4& plane, const glm::dvec3& j) {
  glm::dmat4 s(1.0);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) s[c][r] += j[r] * plane[c];
  for (int r = 0; r < 3; ++r) s[3][r] += j[r] * plane.w;
  return s;
}

// splitmix64: a counter-based generator (the same sample of the same face gets the same jitter).
uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
double unit(uint64_t x) { return static_cast<double>(x >> 11) * (2.0 / 9007199254740992.0) - 1.0; }  // [-1, 1)

glm::dvec3 shear_jitter(const SpecularFace& f, double bound, uint64_t seed, int face, int sample) {
  const glm::dvec3 n(f.plane);
  const glm::dvec3 a = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 t = glm::normalize(glm::cross(n, a));
  const glm::dvec3 b = glm::cross(n, t);
  const uint64_t k = mix(seed ^ mix(static_cast<uint64_t>(face) * 0x100000001B3ull + static_cast<uint64_t>(sample)));
  return bound * (unit(k) * t + unit(mix(k)) * b);
}

struct Frame {
  Context& ctx;
  const SpecularScene& scene;
  const SpecularOptions& opt;
  int width, height;
  SpecularResult& result;
  // The screen rectangle the current level can touch: the bounds of the faces it is seen
  // through, nested. Every pass of a level's subtree is scissored to it, so the stencil pushes
  // and pops, the masks and the images do their work where the level can show and nowhere else.
  Rect box{0, 0, 0, 0};

  void confine(const Rect& r) {
    box = r;
    if (r == Rect{0, 0, width, height}) {
      ctx.scissor_enable(false);
    } else {
      ctx.scissor(r.x, r.y, r.width, r.height);
      ctx.scissor_enable(true);
    }
  }

  // The technique-owned state of a level: projection, image map, winding, clip plane, fog.
  void apply(const SpecularView& v) {
    ctx.matrix_mode(MatrixMode::Projection);
    ctx.load_matrix(glm::mat4(v.projection));
    ctx.matrix_mode(MatrixMode::ModelView);
    if (opt.correction == RefractionCorrection::Image) ctx.image_transform(v.image);
    ctx.front_face_ccw(!v.flip);
    if (v.has_clip) {
      ctx.load_matrix(v.view);
      ctx.clip_plane(opt.clip_plane, glm::vec4(v.clip));
    }
    ctx.clip_plane_enable(opt.clip_plane, v.has_clip);
    ctx.fog_enable(v.fog);
    if (v.fog) {
      ctx.load_matrix(v.view);
      ctx.fog_plane(true, glm::vec4(v.fog_plane));
      ctx.fog_mode(FogMode::Linear);
      ctx.fog_range(static_cast<float>(v.fog_start), static_cast<float>(v.fog_end));
      ctx.fog_color(v.fog_color);
    }
  }

  void stencil_all(ThesisStencilPass op) {
    ctx.stencil(CompareFunc::Always, 0, op, 0);
    ctx.apply_stencil();
  }

  // The mask's Z at the far plane and its colour the background: a cleared sub-screen. Behind a
  // translucent face the background is beyond the fog's end: the fog colour.
  void reset_mask(const SpecularView& v, const SpecularFace& f, const SpecularView& child) {
    PassScope pass(ctx, PassKind::Stencil, "reset " + f.name);
    ctx.fog_enable(false);
    ctx.stencil(CompareFunc::Equal, 0, ThesisStencilPass::Keep, 0);
    ctx.color_mask(true, true, true, true);
    ctx.lighting_enable(false);
    ctx.texture_enable(false);
    ctx.color(child.fog ? child.fog_color : scene.background);
    ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
    ctx.depth_function(0, CompareFunc::Always);
    ctx.depth_write(0);
    ctx.depth_range(1.0, 1.0);
    f.draw_face(ctx, v.view);
    ctx.depth_range(0.0, 1.0);
    ctx.fog_enable(v.fog);
  }

  // Window-space bounding box of the face under v, or the screen when a corner is behind the eye.
  Rect face_box(const SpecularView& v, const SpecularFace& f) const {
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const glm::dvec3& p : f.outline) {
      const glm::dvec3 w = specular_window(v, p, width, height);
      if (!(w.z > 0.0)) return Rect{0, 0, width, height};
      x0 = std::min(x0, w.x), y0 = std::min(y0, w.y), x1 = std::max(x1, w.x), y1 = std::max(y1, w.y);
    }
    const int ix0 = static_cast<int>(std::clamp(std::floor(x0) - 1.0, 0.0, static_cast<double>(width)));
    const int iy0 = static_cast<int>(std::clamp(std::floor(y0) - 1.0, 0.0, static_cast<double>(height)));
    const int ix1 = static_cast<int>(std::clamp(std::ceil(x1) + 1.0, 0.0, static_cast<double>(width)));
    const int iy1 = static_cast<int>(std::clamp(std::ceil(y1) + 1.0, 0.0, static_cast<double>(height)));
    return Rect{ix0, iy0, ix1 - ix0, iy1 - iy0};
  }

  // A refractive face's own reflection over its refraction (a thin wall's Fresnel reflection):
  // the face's pixels hold one image at a time, so the refraction's composite C is saved in the
  // accumulation buffer (LOAD), the reflection R drawn in the same mask like a mirror's image,
  // and C returned through the blend function (section 3.3.1's modified ACC RETURN):
  // r x rt x R + (1 - r x rt) x C. LOAD and RETURN cover the face's screen box, not only its mask;
  // a pixel of the box outside the mask comes back as it was: an RGBA8 value returns from the
  // 16-bit buffer exactly, and blending it over itself with complementary 8-bit factors gives it
  // back (div255(255 c) = c). In a float colour buffer it may move by the 16-bit buffer's step
  // times r. The face's depth is written back afterwards, as after its blend.
  void draw_reflection(const SpecularView& v, const SpecularFace& f, int face, SpecularLevelCount& count) {
    {
      PassScope pass(ctx, PassKind::Accumulation, "save " + f.name);
      ctx.accumulate(AccumOp::Load, 1.0f);
    }
    SpecularView child = specular_reflection_view(v, scene, face, opt, width, height);
    child.in_accumulation = true;  // the buffer holds C until the return
    reset_mask(v, f, child);
    draw_level(child);
    apply(v);
    {
      PassScope pass(ctx, PassKind::Accumulation, "return " + f.name + " under its reflection");
      const double r = std::clamp(f.reflectance, 0.0, 1.0);
      const glm::dvec3 k = r * glm::clamp(f.reflection_tint, 0.0, 1.0);
      ctx.blend_color(
          {static_cast<float>(k.r), static_cast<float>(k.g), static_cast<float>(k.b), static_cast<float>(r)});
      ctx.color_blend_function(BlendFactor::OneMinusConstantColor, BlendFactor::ConstantColor);
      ctx.alpha_blend_function(BlendFactor::OneMinusConstantAlpha, BlendFactor::ConstantAlpha);
      ctx.accumulate(AccumOp::ReturnBlend, 1.0f);
      ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
    }
    {
      PassScope pass(ctx, PassKind::Composite, "depth " + f.name);
      ctx.stencil(CompareFunc::Equal, 0, ThesisStencilPass::Keep, 0);
      ctx.color_mask(false, false, false, false);
      ctx.depth_function(0, CompareFunc::Always);
      ctx.depth_write(0);
      f.draw_face(ctx, v.view);
      ctx.color_mask(true, true, true, true);
    }
    ++count.reflections;
    ++result.reflections;
  }

  void draw_level(const SpecularView& v) {
    draw_images(v);
    // What is composited over the level's whole image, its faces' images in it (the blended
    // meshes): with the level's state again, inside its area.
    if (v.level > 0 && scene.draw_after) {
      apply(v);
      ctx.stencil(CompareFunc::Equal, 0, ThesisStencilPass::Keep, 0);
      PassScope pass(ctx, PassKind::Composite,
                     "over level " + std::to_string(v.level) + " " + scene.faces[static_cast<size_t>(v.face)].name);
      scene.draw_after(ctx, v);
      ctx.stencil(CompareFunc::Equal, 0, ThesisStencilPass::Keep, 0);
    }
  }

  // The level's scene and, depth first, the images of the faces it shows.
  void draw_images(const SpecularView& v) {
    apply(v);
    ctx.stencil(CompareFunc::Equal, 0, ThesisStencilPass::Keep, 0);
    {
      PassScope pass(ctx, v.level == 0 ? PassKind::Scene : PassKind::SpecularImage,
                     v.level == 0 ? "scene"
                                  : "specular image level " + std::to_string(v.level) + " " +
                                        scene.faces[static_cast<size_t>(v.face)].name);
      scene.draw_scene(ctx, v);
    }
    if (v.level >= opt.depth) return;
    for (size_t fi = 0; fi < scene.faces.size(); ++fi) {
      const int face = static_cast<int>(fi);
      if (face == v.face) continue;
      const SpecularFace& f = scene.faces[fi];
      const double side = plane_distance(f.plane, v.eye());
      // A mirror or a partial surface reflects on its front only; a refractive face both ways.
      if (f.kind != SpecularFaceKind::Refractive ? !(side > 0.0) : side == 0.0) continue;
      SpecularLevelCount& count = result.levels[static_cast<size_t>(v.level)];
      // The dissertation's more accurate viewpoint culling (section 3.5): a face whose screen
      // bounds miss the level's rectangle cannot show, and costs no pass and no query.
      const Rect parent_box = box;
      const Rect fbox = intersect(face_box(v, f), parent_box);
      if (opt.cull && fbox.empty()) {
        ++count.culled;
        ++count.view_culled;
        continue;
      }
      confine(fbox);
      // Push, and the mask of the face's visible part.
      int query = 0;
      {
        PassScope pass(ctx, PassKind::Stencil, "mask " + f.name);
        ctx.fog_enable(false);
        stencil_all(ThesisStencilPass::Inc);
        ctx.stencil(CompareFunc::Equal, 1, ThesisStencilPass::Replace, 0);
        ctx.color_mask(false, false, false, false);
        ctx.depth_function(0, CompareFunc::LEqual);
        ctx.depth_write(Context::kNoBuffer);
        query = ctx.begin_query();
        f.draw_face(ctx, v.view);
        ctx.end_query();
        ctx.color_mask(true, true, true, true);
      }
      if (opt.cull && ctx.query_result(query) == 0) {
        PassScope pass(ctx, PassKind::Stencil, "pop " + f.name);
        stencil_all(ThesisStencilPass::Dec);
        ++count.culled;
        confine(parent_box);
        continue;
      }
      bool reflective = true;
      SpecularView child = specular_child_view(v, scene, face, opt, width, height, &reflective);
      if (f.kind == SpecularFaceKind::Refractive && reflective) ++result.wholly_reflective;
      const double shear = f.shear * opt.shear_scale;
      const bool sheared = shear > 0.0 && opt.translucency_samples > 1 && !v.in_accumulation;
      if (sheared) {
        // Section 3.4's listing: stochastically sheared images, accumulated, returned.
        {
          PassScope pass(ctx, PassKind::Accumulation, "clear accumulation " + f.name);
          ctx.accumulate(AccumOp::Clear);
        }
        const int n = opt.translucency_samples;
        for (int s = 0; s < n; ++s) {
          reset_mask(v, f, child);
          SpecularView cs = child;
          cs.view_d = child.view_d * shear_matrix(f.plane, shear_jitter(f, shear, opt.seed, face, s));
          cs.view = glm::mat4(cs.view_d);
          cs.in_accumulation = true;
          draw_level(cs);
          PassScope pass(ctx, PassKind::Accumulation, "accumulate " + f.name);
          ctx.accumulate(AccumOp::Accumulate, 1.0f / static_cast<float>(n));
        }
        {
          PassScope pass(ctx, PassKind::Accumulation, "return " + f.name);
          ctx.accumulate(AccumOp::Return, 1.0f);
        }
        result.translucent_samples += n;
      } else if (shear > 0.0 && opt.shear_sample >= 0 && !v.in_accumulation) {
        // One sheared image of the caller's accumulated frame.
        reset_mask(v, f, child);
        SpecularView cs = child;
        cs.view_d = child.view_d * shear_matrix(f.plane, shear_jitter(f, shear, opt.seed, face, opt.shear_sample));
        cs.view = glm::mat4(cs.view_d);
        draw_level(cs);
        ++result.translucent_samples;
      } else {
        reset_mask(v, f, child);
        draw_level(child);
      }
      ++count.images;
      ++result.images;
      // The face's own rendering over its image by 1 - weight, its depth written back (figure 3.12).
      apply(v);
      {
        PassScope pass(ctx, PassKind::Composite, "surface " + f.name);
        ctx.stencil(CompareFunc::Equal, 0, ThesisStencilPass::Keep, 0);
        ctx.depth_function(0, CompareFunc::Always);
        ctx.depth_write(0);
        const double w = std::clamp(f.weight, 0.0, 1.0);
        if (f.tint == glm::dvec3(1.0)) {
          ctx.blend_color({0.0f, 0.0f, 0.0f, static_cast<float>(1.0 - w)});
          ctx.blend_function(BlendFactor::ConstantAlpha, BlendFactor::OneMinusConstantAlpha);
        } else {
          // A tinted image (a metal's F0, a glass's transmission colour): image x (w tint), the
          // surface x (1 - w), through the constant colour's RGB and its alpha.
          const glm::dvec3 keep = 1.0 - w * glm::clamp(f.tint, 0.0, 1.0);
          ctx.blend_color({static_cast<float>(keep.r), static_cast<float>(keep.g), static_cast<float>(keep.b),
                           static_cast<float>(1.0 - w)});
          ctx.blend_function(BlendFactor::ConstantAlpha, BlendFactor::OneMinusConstantColor);
        }
        f.draw_surface(ctx, v.view);
        ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
      }
      if (own_reflection(f, opt) && !reflective) {
        if (opt.accumulation_owned || v.in_accumulation) ++result.reflections_skipped;
        else draw_reflection(v, f, face, count);
      }
      {
        PassScope pass(ctx, PassKind::Stencil, "pop " + f.name);
        stencil_all(ThesisStencilPass::Dec);
      }
      confine(parent_box);
      ctx.stencil(CompareFunc::Equal, 0, ThesisStencilPass::Keep, 0);
    }
  }
};

}  // namespace

glm::dvec3 specular_window(const SpecularView& v, const glm::dvec3& p, int width, int height) {
  const glm::dvec4 c = v.projection * v.view_d * glm::dvec4(p, 1.0);
  const glm::dvec3 win((c.x / c.w + 1.0) * 0.5 * width, (c.y / c.w + 1.0) * 0.5 * height, 1.0);
  const glm::dvec3 h = v.image * win;
  return {h.x / h.z, h.y / h.z, c.w * h.z};
}

bool face_wholly_reflective(const SpecularFace& f, const glm::dvec3& eye) {
  if (f.kind != SpecularFaceKind::Refractive) return true;
  const double side = plane_distance(f.plane, eye);
  const double n_eye = side > 0.0 ? 1.0 : f.ior, n_far = side > 0.0 ? f.ior : 1.0;
  return wholly_reflective(eye, face_centre(f), f.plane, n_eye, n_far);
}

namespace {

// specular_child_view, or with `mirror` the face's reflection whatever its kind (a refractive
// face's own reflection: specular_reflection_view).
SpecularView child_view(const SpecularView& parent, const SpecularScene& scene, int face, const SpecularOptions& opt,
                        int width, int height, bool* reflective, bool mirror) {
  const SpecularFace& f = scene.faces.at(static_cast<size_t>(face));
  const glm::dvec3 e = parent.eye();
  const double side = plane_distance(f.plane, e);
  const glm::dvec3 ie = parent.critical_eye();
  const bool reflect = mirror || face_wholly_reflective(f, ie);
  if (reflective) *reflective = reflect;
  SpecularView c = parent;
  c.has_incidence_eye = true;
  if (reflect) {
    c.incidence_eye = glm::dvec3(reflection_matrix(f.plane) * glm::dvec4(ie, 1.0));
  } else {
    const double ie_side = plane_distance(f.plane, ie);
    const double ie_eta = ie_side > 0.0 ? f.ior : 1.0 / f.ior;
    const SnellRotation r = snell_rotation_about(ie, face_centre(f), f.plane, ie_eta);
    c.incidence_eye = glm::dvec3(r.rotation * glm::dvec4(ie, 1.0));
  }
  c.level = parent.level + 1;
  c.face = face;
  c.has_clip = true;
  const double s = side >= 0.0 ? 1.0 : -1.0;
  if (reflect) {
    // Section 3.1: the virtual viewpoint reflected about the plane; the part of the scene in front
    // of the mirror (the eye's side) is what the reflection shows.
    c.view_d = parent.view_d * reflection_matrix(f.plane);
    c.flip = !parent.flip;
    c.clip = s * f.plane;
  } else {
    const double eta = side > 0.0 ? f.ior : 1.0 / f.ior;
    if (opt.viewpoint == RefractionViewpoint::Tangent) {
      const glm::dvec3 virt = tangent_law_eye(e, f.plane, eta);
      c.view_d = parent.view_d * glm::translate(glm::dmat4(1.0), e - virt);
    } else {
      // Section 3.2's second angle: Snell's law where the view axis meets the plane; where it
      // does not (or beyond the critical angle there), about the face centre.
      const glm::dvec4 axis = glm::inverse(parent.view_d) * glm::dvec4(0, 0, -1, 0);
      SnellRotation r = snell_rotation_eye(e, glm::normalize(glm::dvec3(axis)), f.plane, eta);
      if (r.status != SnellStatus::Ok) r = snell_rotation_about(e, face_centre(f), f.plane, eta);
      c.view_d = parent.view_d * glm::inverse(r.rotation);
    }
    c.clip = -s * f.plane;  // what lies beyond the face
    if (opt.correction != RefractionCorrection::None) {
      // Appendix A: the face's quadrilateral in the virtual image onto its quadrilateral in the
      // parent's image.
      const std::array<glm::dvec3, 4> pts = correction_points(f);
      Quad2 src, dst;
      SpecularView plain = c;
      plain.image = glm::dmat3(1.0);
      bool ok = true;
      for (size_t i = 0; i < 4; ++i) {
        const glm::dvec3 o = specular_window(parent, pts[i], width, height);
        const glm::dvec3 w = specular_window(plain, pts[i], width, height);
        ok = ok && o.z > 0.0 && w.z > 0.0;
        dst[i] = glm::dvec2(o);
        src[i] = glm::dvec2(w);
      }
      const std::optional<glm::dmat3> h = ok ? quad_to_quad(src, dst) : std::nullopt;
      if (h) {
        if (glm::determinant(*h) < 0.0) c.flip = !c.flip;
        if (opt.correction == RefractionCorrection::Image) {
          c.image = *h;
        } else {
          c.projection = homography_4x4_zero_z(window_homography_to_ndc(*h, 0, 0, width, height)) * parent.projection;
          c.image = parent.image;
        }
      }
    }
  }
  c.view = glm::mat4(c.view_d);
  const bool translucent = !mirror && (f.fog_distance > 0.0 || f.shear > 0.0);
  const double fog = !translucent ? 0.0 : opt.fog_max >= 0.0 ? opt.fog_max : f.fog_distance;
  if (fog > 0.0 && !parent.fog) {
    // Section 3.4: fog from the refracting plane to the material's distance beyond it, on the
    // distance from the plane itself (the fog_plane extension) rather than from the eye: "a more
    // versatile fog function supporting a general linear transform". The first translucent face
    // on the path sets it (a slab's far face does not restart it).
    c.fog = true;
    c.fog_plane = c.clip;
    c.fog_start = 0.0;
    c.fog_end = fog;
    c.fog_color = f.fog_color;
  }
  c.surface_reflection = mirror && f.kind == SpecularFaceKind::Refractive;
  return c;
}

}  // namespace

SpecularView specular_child_view(const SpecularView& parent, const SpecularScene& scene, int face,
                                 const SpecularOptions& opt, int width, int height, bool* reflective) {
  return child_view(parent, scene, face, opt, width, height, reflective, false);
}

SpecularView specular_reflection_view(const SpecularView& parent, const SpecularScene& scene, int face,
                                      const SpecularOptions& opt, int width, int height) {
  return child_view(parent, scene, face, opt, width, height, nullptr, true);
}

Requirements specular_requirements(const std::vector<SpecularFace>& faces, const SpecularOptions& opt) {
  const int depth = opt.enabled && !faces.empty() ? opt.depth : 0;
  Requirements req;
  req.depth_buffers = 1;
  req.stencil_bits = depth > 0 ? specular_stencil_bits(depth) : 0;
  for (const SpecularFace& f : faces) {
    if (depth > 0 && f.shear * opt.shear_scale > 0.0 && opt.translucency_samples > 1) req.accumulation = true;
    // A refractive face's own reflection waits in the accumulation buffer (unless the caller's
    // frames own it, and then it is not drawn).
    if (depth > 0 && !opt.accumulation_owned && own_reflection(f, opt)) req.accumulation = true;
  }
  return req;
}

SpecularResult render_specular(Context& ctx, const SpecularScene& scene, const SpecularOptions& opt) {
  if (opt.depth < 0 || opt.depth > kMaxSpecularDepth)
    throw Error("specular: reflection.depth " + std::to_string(opt.depth) + " is outside 0.." +
                std::to_string(kMaxSpecularDepth));
  if (opt.translucency_samples < 1 || opt.translucency_samples > 1024)
    throw Error("specular: translucency.samples " + std::to_string(opt.translucency_samples) + " is outside 1..1024");
  const int depth = opt.enabled && !scene.faces.empty() ? opt.depth : 0;
  const bool reflections = std::any_of(scene.faces.begin(), scene.faces.end(),
                                       [&](const SpecularFace& f) { return own_reflection(f, opt); });
  ctx.require(specular_requirements(scene.faces, opt),
              "specular images (reflection.depth=" + std::to_string(depth) + ": the stencil counts " +
                  std::to_string(depth) + " levels of recursion, section 5.2" +
                  (reflections && depth > 0 && !opt.accumulation_owned
                       ? "; a thin wall's reflection waits in the accumulation buffer, specular.fresnel=off leaves it "
                         "out"
                       : "") +
                  ")");
  if (opt.stencil_limit > 0 && depth > 0 && static_cast<uint32_t>(depth) >= opt.stencil_limit)
    throw Error("specular: reflection.depth=" + std::to_string(depth) + " needs stencil values up to " +
                std::to_string(depth) + ", but the shadows use the values from " + std::to_string(opt.stencil_limit) +
                " up (section 5.2's SHAD_MIN, half of the stencil range): give --hw stencil_bits more bits");
  const HardwareConfig& hw = ctx.config();
  SpecularResult result;
  const int64_t n = static_cast<int64_t>(scene.faces.size());
  for (int i = 1; i <= depth; ++i) {
    SpecularLevelCount c;
    c.level = i;
    c.predicted = n;
    for (int k = 1; k < i; ++k) c.predicted *= std::max<int64_t>(n - 1, 0);
    result.levels.push_back(c);
  }
  SpecularOptions o = opt;
  o.depth = depth;
  if (depth > 0) {
    PassScope pass(ctx, PassKind::Clear, "clear stencil");
    ctx.clear_stencil(0);
    ctx.clear(kClearStencil);
  }
  SpecularView v0;
  v0.view = scene.view;
  v0.view_d = glm::dmat4(scene.view);
  v0.projection = glm::dmat4(scene.projection);
  // levels[i - 1] counts level i: draw_level indexes by the parent's level.
  Frame frame{ctx, scene, o, hw.width, hw.height, result};
  frame.box = Rect{0, 0, hw.width, hw.height};
  frame.draw_level(v0);
  // The ordinary state back.
  if (depth > 0) ctx.stencil_enable(false);
  ctx.clip_plane_enable(opt.clip_plane, false);
  if (opt.correction == RefractionCorrection::Image) ctx.image_transform(glm::dmat3(1.0));
  ctx.front_face_ccw(true);
  ctx.fog_enable(false);
  ctx.fog_plane(false, glm::vec4(0.0f));
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_matrix(scene.projection);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_matrix(scene.view);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_write(0);
  ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
  return result;
}

}  // namespace onyx
