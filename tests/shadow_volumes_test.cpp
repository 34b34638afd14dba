// Shadow volumes (techniques/shadow_volumes.hpp, chapter 4.1, section 6.1.1) against the exact
// shadow computed on the CPU: a pixel whose floor point (the pixel centre's ray on the floor)
// sees the light past a caster is shadowed, every other floor pixel is lit. Pixels whose centre
// lies within 1/16 pixel of a shadow edge are left out (the rasterized volume decides at the
// snapped sub-pixel grid). Each method (capped, zpass, zfail, two-sided or not) against a box
// (closed manifold: its silhouette) and an open box (every face); with the camera inside a
// volume, capped and zfail are exact and zpass is not; the budget, the cache, the passes the
// two-sided extension saves, and tile/thread invariance.
#include <gtest/gtest.h>

#include <array>
#include <map>

#include <cmath>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "framebuffer/error.hpp"
#include "pipeline/context.hpp"
#include "techniques/shadow_volumes.hpp"
#include "techniques/specular_math.hpp"
#include "tests/support/grey_passes.hpp"
#include "tests/support/objects.hpp"

namespace onyx {
namespace {

constexpr int kW = 240, kH = 180;
using test::Object;

struct ShadowTest {
  Object floor = test::quad({0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 8, 8, {1, 1, 1, 1});
  std::vector<Object> casters;
  glm::dvec3 light{-2.5, 2.2, -2.0};  // behind and left: the shadows fall towards the camera
  glm::vec3 eye{0.0f, 6.0f, 6.0f}, at{0.0f, 0.0f, 0.0f};
  glm::mat4 view, projection;

  ShadowScene scene() {
    view = glm::lookAt(eye, at, glm::vec3(0, 1, 0));
    ShadowScene s;
    for (const Object& o : casters) {
      std::vector<glm::dvec3> p(o.positions.begin(), o.positions.end());
      s.casters.push_back(make_shadow_caster("caster", p, o.indices));
    }
    s.lights.push_back({0, glm::dvec4(light, 1.0)});
    s.view = view;
    // Ambient: 0.2 everywhere; the light adds 0.5 where it is lit. Unlit colours: two values.
    test::set_grey_passes(s, all(), view);
    return s;
  }
  std::vector<const Object*> all() const {
    std::vector<const Object*> v{&floor};
    for (const Object& o : casters) v.push_back(&o);
    return v;
  }
};

HardwareConfig hw(int stencil_bits = 8) { return test::hardware(kW, kH, stencil_bits); }

struct Render {
  std::vector<uint8_t> rgba;
  ShadowResult result;
};

Render render(ShadowTest& t, ShadowOptions o, const HardwareConfig& h = hw(), ShadowVolumeCache* cache = nullptr) {
  Context ctx(h);
  ShadowScene s = t.scene();
  t.projection = glm::perspective(glm::radians(60.0f), static_cast<float>(kW) / kH, 0.1f, 100.0f);
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_matrix(t.projection);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.clear_color({0, 0, 0, 1});
  ctx.clear(kClearColor | kClearDepth);
  o.extrusion = 60.0;
  Render r;
  r.result = render_shadowed(ctx, s, o, cache);
  r.rgba = ctx.read_color(0).rgba8;
  return r;
}

bool hit(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
         double tmax, double* t_out = nullptr) {
  // Plane then inside-edges test (independent of the technique's Moller-Trumbore).
  const glm::dvec3 n = glm::cross(b - a, c - a);
  const double den = glm::dot(n, d);
  if (den == 0.0) return false;
  const double t = glm::dot(n, a - o) / den;
  if (!(t > 1e-9 && t < tmax)) return false;
  const glm::dvec3 p = o + t * d;
  const double s0 = glm::dot(glm::cross(b - a, p - a), n), s1 = glm::dot(glm::cross(c - b, p - b), n),
               s2 = glm::dot(glm::cross(a - c, p - c), n);
  if (t_out) *t_out = t;
  return (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
}

// The eye ray through window position (x, y) in world space: o on the near plane, o + d on the
// far plane.
struct WindowRay {
  glm::dvec3 o, d;
};
WindowRay window_ray(const glm::mat4& projection, const glm::mat4& view, double x, double y) {
  const glm::dvec4 ndc(2.0 * x / kW - 1.0, 2.0 * y / kH - 1.0, -1.0, 1.0);
  const glm::dmat4 inv = glm::inverse(glm::dmat4(projection) * glm::dmat4(view));
  const glm::dvec4 n = inv * ndc, f = inv * glm::dvec4(ndc.x, ndc.y, 1.0, 1.0);
  const glm::dvec3 o = glm::dvec3(n) / n.w;
  return {o, glm::dvec3(f) / f.w - o};
}

// Calls f(st, red) for every pixel whose centre has an exact state st >= 0 (red: the red
// byte of the pixel in rgba) that the four points 1/16 pixel away diagonally share; the others,
// on an edge, the rasterized volume decides at its snapped sub-pixel grid. Returns how many
// pixels were left out as edges.
template <typename State, typename F>
int for_each_interior_pixel(const std::vector<uint8_t>& rgba, State&& state, F&& f) {
  int edges = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const double cx = x + 0.5, cy = y + 0.5;
      const int st = state(cx, cy);
      if (st < 0) continue;
      bool edge = false;
      for (double dx : {-1.0 / 16, 1.0 / 16})
        for (double dy : {-1.0 / 16, 1.0 / 16}) edge = edge || state(cx + dx, cy + dy) != st;
      if (edge) {
        ++edges;
        continue;
      }
      f(st, rgba[4 * (static_cast<size_t>(y) * kW + static_cast<size_t>(x))]);
    }
  return edges;
}

// The exact state at window position (x, y): -1 not the floor, 0 lit, 1 shadowed.
int exact(const ShadowTest& t, double x, double y) {
  const auto [o, d] = window_ray(t.projection, t.view, x, y);
  if (d.y >= 0.0) return -1;
  const double tf = -o.y / d.y;
  const glm::dvec3 p = o + tf * d;
  if (std::abs(p.x) > 8 || std::abs(p.z) > 8) return -1;
  for (const Object& c : t.casters)  // a caster in front of the floor point
    for (size_t i = 0; i < c.indices.size(); i += 3)
      if (hit(o, d, c.positions[c.indices[i]], c.positions[c.indices[i + 1]], c.positions[c.indices[i + 2]],
              tf * (1 - 1e-9)))
        return -1;
  const glm::dvec3 to = t.light - p;
  for (const Object& c : t.casters)
    for (size_t i = 0; i < c.indices.size(); i += 3)
      if (hit(p, to, c.positions[c.indices[i]], c.positions[c.indices[i + 1]], c.positions[c.indices[i + 2]], 1.0))
        return 1;
  return 0;
}

struct Compare {
  int lit = 0, shadowed = 0, wrong = 0, edge = 0;
};

Compare compare(const ShadowTest& t, const std::vector<uint8_t>& img) {
  Compare c;
  c.edge = for_each_interior_pixel(
      img, [&](double x, double y) { return exact(t, x, y); },
      [&](int s, uint8_t v) {
        const int got = (v == 178 || v == 179) ? 0 : v == 51 ? 1 : 2;  // 0.7 lit, 0.2 shadowed
        if (got != s) ++c.wrong;
        (s ? c.shadowed : c.lit) += 1;
      });
  return c;
}

ShadowOptions method(ShadowMethod m, bool two_sided = false) {
  ShadowOptions o;
  o.method = m;
  o.two_sided = two_sided;
  return o;
}

// The two passes of the unlit test scenes: ambient 0.2, then `lit` times light i's diffuse red
// (a virtual light's scaled colour) added where depth is EQUAL; the texture unit is left alone
// when the technique filters the light.
void set_passes(ShadowScene& s, std::function<void(Context&, float)> draw, float lit) {
  s.draw_ambient = [draw](Context& c) {
    c.depth_function(0, CompareFunc::Less);
    c.depth_write(0);
    c.blend_function(BlendFactor::One, BlendFactor::Zero);
    c.texture_enable(false);
    draw(c, 0.2f);
  };
  s.draw_lit = [draw, lit](Context& c, int i, bool keep) {
    if (!keep) c.texture_enable(false);
    c.depth_function(0, CompareFunc::Equal);
    c.depth_write(Context::kNoBuffer);
    c.blend_function(BlendFactor::One, BlendFactor::One);
    draw(c, lit * c.lighting().lights[static_cast<size_t>(i)].diffuse.r);
    c.blend_function(BlendFactor::One, BlendFactor::Zero);
  };
}

// render_shadowed (z-fail) with the camera, light 0 white, colour and Z cleared.
Render render_at(const glm::mat4& proj, const glm::mat4& view, const ShadowScene& s) {
  Context ctx(hw());
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_matrix(proj);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_matrix(view);
  ctx.light_color(0, {0, 0, 0, 1}, {1, 1, 1, 1}, {1, 1, 1, 1});
  ctx.clear_color({0, 0, 0, 1});
  ctx.clear(kClearColor | kClearDepth);
  ShadowOptions o;
  o.method = ShadowMethod::ZFail;
  o.extrusion = 60.0;
  Render r;
  r.result = render_shadowed(ctx, s, o);
  r.rgba = ctx.read_color(0).rgba8;
  EXPECT_EQ(ctx.lighting().lights[0].diffuse.r, 1.0f) << "the light is given back";
  return r;
}

TEST(ShadowVolumes, BoxOnAPlaneMatchesTheExactShadowForEveryMethod) {
  ShadowTest t;
  t.casters.push_back(test::box({0.3f, 0.5f, -0.2f}, {0.4f, 0.5f, 0.3f}, {1, 1, 1, 1}));
  ASSERT_TRUE(t.scene().casters[0].closed_manifold);
  for (ShadowMethod m : {ShadowMethod::Capped, ShadowMethod::ZPass, ShadowMethod::ZFail})
    for (bool two : {false, true}) {
      const Render r = render(t, method(m, two));
      const Compare c = compare(t, r.rgba);
      EXPECT_EQ(c.wrong, 0) << to_string(m) << (two ? " two-sided" : "");
      EXPECT_GT(c.shadowed, 1000);
      EXPECT_GT(c.lit, 20000);
      EXPECT_EQ(r.result.caps, 0) << "the camera is outside every volume";
    }
  const ShadowVolume v = build_shadow_volume(t.scene().casters[0], glm::dvec4(t.light, 1.0), 10.0);
  EXPECT_FALSE(v.every_face);
  EXPECT_GE(v.silhouette_edges, 4u);
  EXPECT_EQ(v.complexity, 1);
}

TEST(ShadowVolumes, NonManifoldCasterCastsTheExactShadow) {
  ShadowTest t;
  // An open box (no top): not a closed manifold, so every face casts.
  Object open = test::box({-0.4f, 0.4f, 0.3f}, {0.45f, 0.4f, 0.35f}, {1, 1, 1, 1});
  open.indices.erase(open.indices.begin() + 18, open.indices.begin() + 24);  // the +y face (axis 1, s = +1)
  t.casters.push_back(open);
  ASSERT_FALSE(t.scene().casters[0].closed_manifold);
  for (ShadowMethod m : {ShadowMethod::Capped, ShadowMethod::ZFail}) {
    const Render r = render(t, method(m));
    const Compare c = compare(t, r.rgba);
    EXPECT_EQ(c.wrong, 0) << to_string(m);
    EXPECT_GT(c.shadowed, 1000);
  }
  EXPECT_TRUE(build_shadow_volume(t.scene().casters[0], glm::dvec4(t.light, 1.0), 10.0).every_face);
}

TEST(ShadowVolumes, CameraInsideAVolumeCappedAndZfailAreExactZpassIsNot) {
  ShadowTest t;
  // A large shade over the camera: the camera is in its shadow, the floor far around is lit.
  t.casters.push_back(test::quad({0, 4, 0}, {0, -1, 0}, {0, 0, -1}, 1.2f, 1.2f, {1, 1, 1, 1}));
  t.light = {0.0, 6.0, 0.0};
  t.eye = {0.3f, 1.5f, 0.6f};
  t.at = {0.0f, 0.0f, -5.0f};
  ASSERT_TRUE(eye_in_shadow(t.scene().casters[0], glm::dvec4(t.light, 1.0), glm::dvec3(t.eye)));
  for (ShadowMethod m : {ShadowMethod::Capped, ShadowMethod::ZFail, ShadowMethod::ZPass}) {
    const Render r = render(t, method(m));
    const Compare c = compare(t, r.rgba);
    if (m == ShadowMethod::ZPass) {
      EXPECT_GT(c.wrong, 5000) << "z-pass without a cap inverts the shadow";
    } else {
      EXPECT_EQ(c.wrong, 0) << to_string(m);
    }
    EXPECT_GT(c.shadowed, 5000);
    EXPECT_GT(c.lit, 2000);
    EXPECT_EQ(r.result.caps, m == ShadowMethod::Capped ? 1 : 0);
  }
  // The dissertation's test says no for an eye beside the shadow, or beyond the light.
  const ShadowCaster c = t.scene().casters[0];
  EXPECT_FALSE(eye_in_shadow(c, glm::dvec4(t.light, 1.0), {6.0, 1.5, 0.0}));
  EXPECT_FALSE(eye_in_shadow(c, glm::dvec4(t.light, 1.0), {0.0, 8.0, 0.0}));
}

TEST(ShadowVolumes, StencilTooSmallForTheComplexityIsRefusedBeforeDrawing) {
  ShadowTest t;
  t.casters.push_back(test::box({0.3f, 0.5f, -0.2f}, {0.4f, 0.5f, 0.3f}, {1, 1, 1, 1}));
  Context ctx(hw(2));  // SHAD_ZERO 3 = the maximum: no room to count up
  ShadowScene s = t.scene();
  try {
    render_shadowed(ctx, s, ShadowOptions{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("2 stencil bits"), std::string::npos) << e.what();
  }
  EXPECT_EQ(ctx.stats().total.raster_fragments, 0u);
  EXPECT_EQ(shadow_zero(8), 192u);
  EXPECT_EQ(shadow_min(8), 128u);
  Context ok(hw(4));
  EXPECT_NO_THROW(render_shadowed(ok, s, ShadowOptions{}));
}

TEST(ShadowVolumes, CacheRebuildsOnlyWhatMoved) {
  ShadowTest t;
  t.casters.push_back(test::box({0.3f, 0.5f, -0.2f}, {0.4f, 0.5f, 0.3f}, {1, 1, 1, 1}));
  t.casters.push_back(test::box({-1.5f, 0.3f, 0.5f}, {0.3f, 0.3f, 0.3f}, {1, 1, 1, 1}));
  ShadowVolumeCache cache;
  const Render a = render(t, ShadowOptions{}, hw(), &cache);
  EXPECT_EQ(a.result.volumes_built, 2);
  EXPECT_EQ(a.result.volumes_reused, 0);
  const Render b = render(t, ShadowOptions{}, hw(), &cache);
  EXPECT_EQ(b.result.volumes_built, 0);
  EXPECT_EQ(b.result.volumes_reused, 2);
  EXPECT_EQ(a.rgba, b.rgba);
  // Move the second caster: its version changes, only it is rebuilt.
  for (glm::vec3& p : t.casters[1].positions) p.x += 0.5f;
  Context ctx(hw());
  ShadowScene s = t.scene();
  s.casters[1].version = 1;
  ctx.clear(kClearColor | kClearDepth);
  ShadowOptions o;
  o.extrusion = 60.0;  // as render() gives
  const ShadowResult r = render_shadowed(ctx, s, o, &cache);
  EXPECT_EQ(r.volumes_built, 1);
  EXPECT_EQ(r.volumes_reused, 1);
}

TEST(ShadowVolumes, TwoSidedStencilSavesHalfTheCountingPassesSameImage) {
  ShadowTest t;
  t.casters.push_back(test::box({0.3f, 0.5f, -0.2f}, {0.4f, 0.5f, 0.3f}, {1, 1, 1, 1}));
  const Render one = render(t, method(ShadowMethod::ZFail, false));
  const Render two = render(t, method(ShadowMethod::ZFail, true));
  EXPECT_EQ(one.rgba, two.rgba);
  EXPECT_EQ(one.result.volume_passes, 2);
  EXPECT_EQ(two.result.volume_passes, 1);
  EXPECT_EQ(two.result.two_sided_saved, 1);
}

TEST(ShadowVolumes, SameBitsForAnyTileSizeAndThreadCount) {
  ShadowTest t;
  t.casters.push_back(test::box({0.3f, 0.5f, -0.2f}, {0.4f, 0.5f, 0.3f}, {1, 1, 1, 1}));
  t.casters.push_back(test::quad({-1, 1.2f, 1}, {0, 1, 0.3f}, {0, 0, -1}, 0.5f, 0.4f, {1, 1, 1, 1}));
  HardwareConfig a = hw(), b = hw();
  a.tile_size = 16;
  a.threads = 1;
  b.tile_size = 64;
  b.threads = 2;
  EXPECT_EQ(render(t, ShadowOptions{}, a).rgba, render(t, ShadowOptions{}, b).rgba);
}

}  // namespace
}  // namespace onyx

namespace onyx {
namespace {

// Light from a mirror (section 4.3): the floor is lit by the light and by its reflection in a
// wall mirror; a box shadows both. The exact answer per floor point P: direct light iff the
// segment P -> L is free; reflected light iff the segment P -> L' (the mirrored light) crosses the
// mirror at X and both P -> X and X -> L are free.
TEST(ShadowVolumes, LightFromAMirrorAndItsShadowsMatchTheMirroredGeometry) {
  const glm::dvec4 plane(1, 0, 0, 2);  // the mirror at x = -2, facing +x
  const glm::dvec3 light(0.0, 1.6, 0.0);
  Object mirror = test::quad({-2, 1, 0}, {1, 0, 0}, {0, 1, 0}, 1.2f, 0.8f, {1, 1, 1, 1});
  Object box = test::box({-0.9f, 0.35f, 0.25f}, {0.25f, 0.35f, 0.25f}, {1, 1, 1, 1});
  Object floor = test::quad({0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 6, 6, {1, 1, 1, 1});
  const glm::mat4 view = glm::lookAt(glm::vec3(2.0f, 6.0f, 3.0f), glm::vec3(-1.0f, 0.0f, 0.0f), glm::vec3(0, 1, 0));
  const glm::mat4 proj = glm::perspective(glm::radians(60.0f), static_cast<float>(kW) / kH, 0.1f, 100.0f);
  ShadowScene s;
  for (const Object* o : {&mirror, &box}) {
    std::vector<glm::dvec3> p(o->positions.begin(), o->positions.end());
    s.casters.push_back(make_shadow_caster("caster", p, o->indices));
  }
  s.lights.push_back({0, glm::dvec4(light, 1.0)});
  s.view = view;
  const std::vector<glm::dvec3> outline(mirror.positions.begin(), mirror.positions.end());
  s.virtual_lights.push_back(mirror_light(s.casters, 0, glm::dvec4(light, 1.0), plane, outline, 0.5, 60.0, "mirror"));
  ASSERT_TRUE(s.virtual_lights[0].active);
  ASSERT_EQ(s.virtual_lights[0].stages.size(), 2u);
  EXPECT_EQ(s.virtual_lights[0].stages[0].casters, std::vector<size_t>{1}) << "the box; the mirror lies on its plane";
  set_passes(s, test::draw_grey({&floor, &mirror, &box}, view), 0.4f);
  const Render rendered = render_at(proj, view, s);
  const ShadowResult& res = rendered.result;
  EXPECT_EQ(res.light_volumes, 1);
  EXPECT_EQ(res.volumes_reclassified, 1);
  const std::vector<uint8_t>& img = rendered.rgba;

  const glm::dvec3 virt(-4.0, 1.6, 0.0);
  auto blocked = [&](const glm::dvec3& a, const glm::dvec3& b) {
    for (size_t i = 0; i < box.indices.size(); i += 3)
      if (hit(a, b - a, box.positions[box.indices[i]], box.positions[box.indices[i + 1]],
              box.positions[box.indices[i + 2]], 1.0))
        return true;
    return false;
  };
  auto state = [&](double x, double y) -> int {  // bit 0 direct, bit 1 reflected; -1 not the floor
    const auto [o3, d] = window_ray(proj, view, x, y);
    const double t = -o3.y / d.y;
    const glm::dvec3 p = o3 + t * d;
    if (!(d.y < 0) || p.x < -1.95 || std::abs(p.x) > 6 || std::abs(p.z) > 6) return -1;
    if (blocked(o3, p)) return -1;  // the box in front
    int st = blocked(p, light) ? 0 : 1;
    const double u = (-2.0 - p.x) / (virt.x - p.x);  // where P -> L' meets x = -2
    const glm::dvec3 xm = p + u * (virt - p);
    if (u > 0 && u < 1 && std::abs(xm.z) < 1.2 && xm.y > 0.2 && xm.y < 1.8 && !blocked(p, xm) && !blocked(xm, light))
      st |= 2;
    return st;
  };
  int counts[4] = {0, 0, 0, 0}, wrong = 0;
  for_each_interior_pixel(img, state, [&](int st, int v) {
    const int expect = static_cast<int>(std::lround(255.0 * (0.2 + ((st & 1) ? 0.4 : 0.0) + ((st & 2) ? 0.2 : 0.0))));
    if (std::abs(v - expect) > 1) ++wrong;
    ++counts[st];
  });
  EXPECT_EQ(wrong, 0);
  for (int k = 0; k < 4; ++k) EXPECT_GT(counts[k], 60) << "state " << k;
}

TEST(ShadowVolumes, AReclassifiedVolumeEqualsARebuiltOne) {
  const glm::dvec4 plane(glm::normalize(glm::dvec3(1, 0.2, -0.3)), 1.5);
  Object o = test::box({0.3f, 0.5f, -0.2f}, {0.4f, 0.5f, 0.3f}, {1, 1, 1, 1});
  std::vector<glm::dvec3> p(o.positions.begin(), o.positions.end());
  const ShadowCaster c = make_shadow_caster("box", p, o.indices);
  const VirtualLight vl =
      mirror_light({c}, 0, {1.0, 3.0, 2.0, 1.0}, plane, {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}}, 1.0, 20.0, "m");
  // The mirrored caster built directly: mirrored positions, the winding turned round.
  std::vector<glm::dvec3> mp;
  for (const glm::dvec3& q : p) mp.emplace_back(vl.transform * glm::dvec4(q, 1.0));
  std::vector<uint32_t> mi = o.indices;
  for (size_t i = 0; i < mi.size(); i += 3) std::swap(mi[i + 1], mi[i + 2]);
  const ShadowCaster mc = make_shadow_caster("mirrored box", mp, mi);
  const ShadowVolume rebuilt = build_shadow_volume(mc, vl.position, 20.0);
  const ShadowVolume moved = transform_shadow_volume(build_shadow_volume(c, {1.0, 3.0, 2.0, 1.0}, 20.0), vl.transform);
  // The same triangles (each up to rotation of its corners), in some order.
  auto canon = [](const std::vector<glm::vec3>& t) {
    std::vector<std::array<double, 9>> out;
    for (size_t i = 0; i + 2 < t.size(); i += 3) {
      size_t k = 0;  // start at the smallest corner: a rotation keeps the winding
      for (size_t j = 1; j < 3; ++j)
        if (std::tie(t[i + j].x, t[i + j].y, t[i + j].z) < std::tie(t[i + k].x, t[i + k].y, t[i + k].z)) k = j;
      std::array<double, 9> a;
      for (size_t j = 0; j < 3; ++j)
        for (int d = 0; d < 3; ++d) a[3 * j + static_cast<size_t>(d)] = std::round(t[i + (k + j) % 3][d] * 1e4) / 1e4;
      out.push_back(a);
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  // Side quads: two triangles each, split along either diagonal; compare the corner sets and the
  // outward normal.
  auto quads = [](const std::vector<glm::vec3>& t) {
    std::vector<std::array<double, 15>> out;
    for (size_t i = 0; i + 5 < t.size(); i += 6) {
      std::vector<std::array<double, 3>> corners;
      for (size_t j = 0; j < 6; ++j) {
        const std::array<double, 3> v{std::round(t[i + j].x * 1e4) / 1e4, std::round(t[i + j].y * 1e4) / 1e4,
                                      std::round(t[i + j].z * 1e4) / 1e4};
        if (std::find(corners.begin(), corners.end(), v) == corners.end()) corners.push_back(v);
      }
      std::sort(corners.begin(), corners.end());
      const glm::dvec3 n = glm::normalize(glm::cross(glm::dvec3(t[i + 1] - t[i]), glm::dvec3(t[i + 2] - t[i])));
      std::array<double, 15> a{};
      for (size_t j = 0; j < 4 && j < corners.size(); ++j)
        for (size_t d = 0; d < 3; ++d) a[3 * j + d] = corners[j][d];
      for (int d = 0; d < 3; ++d) a[12 + static_cast<size_t>(d)] = std::round(n[d] * 1e3) / 1e3;
      out.push_back(a);
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  EXPECT_EQ(quads(moved.sides), quads(rebuilt.sides));
  EXPECT_EQ(canon(moved.near_cap), canon(rebuilt.near_cap));
  EXPECT_EQ(canon(moved.dark_cap), canon(rebuilt.dark_cap));
  EXPECT_EQ(moved.silhouette_edges, rebuilt.silhouette_edges);
  EXPECT_FALSE(rebuilt.sides.empty());
}

}  // namespace
}  // namespace onyx

#include "techniques/specular.hpp"

namespace onyx {
namespace {

// A shadow seen in a mirror (the recursive frame, section 5.2): the specular level lights its own
// area with shadow volumes. Inside the mirror, every floor pixel that the reflected ray reaches
// is lit or shadowed as the exact test says for that reflected floor point.
TEST(ShadowVolumes, AShadowSeenInAMirrorMatchesTheMirroredView) {
  const glm::dvec4 plane(0, 0, 1, 3);  // the mirror at z = -3, facing +z
  const glm::dvec3 light(-1.8, 1.4, -2.7);
  Object mirror = test::quad({0, 1.2f, -3}, {0, 0, 1}, {0, 1, 0}, 2.5f, 1.1f, {1, 0, 1, 1});
  Object box = test::box({-0.7f, 0.5f, -1.9f}, {0.25f, 0.5f, 0.25f}, {1, 1, 1, 1});
  Object floor = test::quad({0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 6, 6, {1, 1, 1, 1});
  const glm::mat4 view = glm::lookAt(glm::vec3(0.8f, 1.4f, 2.5f), glm::vec3(0.0f, 0.6f, -3.0f), glm::vec3(0, 1, 0));
  const glm::mat4 proj = glm::perspective(glm::radians(60.0f), static_cast<float>(kW) / kH, 0.1f, 100.0f);
  std::vector<ShadowCaster> casters;
  {
    std::vector<glm::dvec3> p(box.positions.begin(), box.positions.end());
    casters.push_back(make_shadow_caster("box", p, box.indices));
  }
  SpecularScene ss;
  ss.view = view;
  ss.projection = proj;
  SpecularFace f;
  f.kind = SpecularFaceKind::Mirror;
  f.plane = plane;
  for (const glm::vec3& q : mirror.positions) f.outline.emplace_back(q);
  f.weight = 1.0;
  f.name = "mirror";
  f.draw_face = [&](Context& c, const glm::mat4& v) {
    c.cull_face(CullMode::None);
    test::draw(c, mirror, v);
  };
  f.draw_surface = f.draw_face;
  ss.faces.push_back(f);
  ShadowVolumeCache cache;
  ss.draw_scene = [&](Context& c, const SpecularView& v) {
    ShadowScene sh;
    sh.casters = casters;
    sh.lights.push_back({0, glm::dvec4(light, 1.0)});
    sh.view = v.view;
    auto everything = [&](Context& cc, float level) {
      cc.lighting_enable(false);
      cc.cull_face(CullMode::None);
      for (const Object* o : {&floor, &box, &mirror}) {
        if (o == &mirror && v.face == 0) continue;
        Object x = *o;
        x.color = {level, level, level, 1};
        test::draw(cc, x, v.view);
      }
    };
    sh.draw_ambient = [&](Context& cc) {
      cc.depth_function(0, CompareFunc::Less);
      cc.depth_write(0);
      cc.blend_function(BlendFactor::One, BlendFactor::Zero);
      everything(cc, 0.2f);
    };
    sh.draw_lit = [&](Context& cc, int, bool) {
      cc.depth_function(0, CompareFunc::Equal);
      cc.depth_write(Context::kNoBuffer);
      cc.blend_function(BlendFactor::One, BlendFactor::One);
      everything(cc, 0.5f);
      cc.blend_function(BlendFactor::One, BlendFactor::Zero);
    };
    ShadowOptions o;
    o.level_area = true;
    o.extrusion = 60.0;
    o.method = v.level > 0 ? ShadowMethod::ZFail : ShadowMethod::Capped;
    render_shadowed(c, sh, o, &cache);
  };
  Context ctx(hw());
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_matrix(proj);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_matrix(view);
  ctx.clear_color({0, 0, 0, 1});
  ctx.clear(kClearColor | kClearDepth);
  SpecularOptions so;
  so.depth = 1;
  so.stencil_limit = shadow_min(8);
  const SpecularResult sr = render_specular(ctx, ss, so);
  ASSERT_EQ(sr.images, 1);
  const std::vector<uint8_t> img = ctx.read_color(0).rgba8;

  auto blocked = [&](const glm::dvec3& a, const glm::dvec3& b) {
    for (size_t i = 0; i < box.indices.size(); i += 3)
      if (hit(a, b - a, box.positions[box.indices[i]], box.positions[box.indices[i + 1]],
              box.positions[box.indices[i + 2]], 1.0))
        return true;
    return false;
  };
  // -1: not a floor point seen in the mirror; else 1 shadowed, 0 lit.
  auto state = [&](double x, double y) -> int {
    const auto [o3, d] = window_ray(proj, view, x, y);
    if (!(d.z < 0)) return -1;
    const double tm = (-3.0 - o3.z) / d.z;  // the mirror plane
    const glm::dvec3 m = o3 + tm * d;
    if (std::abs(m.x) > 2.5 || m.y < 0.1 || m.y > 2.3) return -1;
    if (blocked(o3, m)) return -1;       // the box in front of the mirror
    const glm::dvec3 r(d.x, d.y, -d.z);  // the reflected direction
    if (!(r.y < 0)) return -1;
    const double tf = -m.y / r.y;
    const glm::dvec3 p = m + tf * r;
    if (std::abs(p.x) > 6 || std::abs(p.z) > 6) return -1;
    if (blocked(m, p)) return -1;  // the box itself, seen in the mirror
    return blocked(p, light) ? 1 : 0;
  };
  int lit = 0, shadowed = 0, wrong = 0;
  for_each_interior_pixel(img, state, [&](int st, int v) {
    if (std::abs(v - (st ? 51 : 179)) > 1) ++wrong;
    (st ? shadowed : lit) += 1;
  });
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(shadowed, 200);
  EXPECT_GT(lit, 1000);
}

}  // namespace
}  // namespace onyx

namespace onyx {
namespace {

// Light through a textured glass (figure 4.14): the glass shadows the light, its light volume
// gives back the light times the transmittance, filtered by the glass's texture projected from
// the light. A 2 x 2 texture of four colours over a horizontal pane: each quadrant of the pane's
// projection on the floor is lit by its texel's colour.
TEST(ShadowVolumes, LightThroughTexturedGlassIsFilteredByTheProjectedTexture) {
  const glm::dvec3 light(0.0, 4.0, 0.0);
  Object pane = test::quad({0, 2, 0}, {0, 1, 0}, {0, 0, -1}, 0.8f, 0.8f, {1, 1, 1, 1});
  Object floor = test::quad({0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 6, 6, {1, 1, 1, 1});
  // RGBA8 texels, row 0 at the bottom: red, green / blue, white.
  Texture tex;
  tex.width = tex.height = 2;
  tex.texels = {0xFF0000FFu, 0xFF00FF00u, 0xFFFF0000u, 0xFFFFFFFFu};
  const glm::mat4 view = glm::lookAt(glm::vec3(0.0f, 7.0f, 0.01f), glm::vec3(0.0f, 0.0f, 0.0f), glm::vec3(0, 0, -1));
  const glm::mat4 proj = glm::perspective(glm::radians(60.0f), static_cast<float>(kW) / kH, 0.1f, 100.0f);
  ShadowScene s;
  {
    std::vector<glm::dvec3> p(pane.positions.begin(), pane.positions.end());
    s.casters.push_back(make_shadow_caster("pane", p, pane.indices));
  }
  s.lights.push_back({0, glm::dvec4(light, 1.0)});
  s.view = view;
  const glm::dvec4 plane(0, 1, 0, -2);
  const std::vector<glm::dvec3> outline(pane.positions.begin(), pane.positions.end());
  const std::vector<glm::dvec2> uv{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  s.virtual_lights.push_back(
      glass_light(1, 0, 0, glm::dvec4(light, 1.0), plane, outline, uv, 0.5, glm::dvec3(1.0), &tex, 60.0, "pane"));
  ASSERT_TRUE(s.virtual_lights[0].active);
  set_passes(s, test::draw_grey({&floor}, view), 0.8f);
  const Render rendered = render_at(proj, view, s);
  const ShadowResult& r = rendered.result;
  const std::vector<uint8_t>& img = rendered.rgba;
  EXPECT_EQ(r.filtered, 1);
  // The pane's shadow on the floor: the corners (+-0.8, 2, +-0.8) from (0, 4, 0) land at
  // (+-1.6, 0, +-1.6). Quadrant centres at (+-0.8, 0, +-0.8) (uv 0.25 / 0.75); outside at 2.5.
  const glm::mat4 pv = proj * view;
  auto at = [&](glm::vec3 p) {
    const glm::vec4 c = pv * glm::vec4(p, 1.0f);
    const int x = static_cast<int>((c.x / c.w + 1) * 0.5f * kW), y = static_cast<int>((c.y / c.w + 1) * 0.5f * kH);
    const uint8_t* px = &img[4 * (static_cast<size_t>(y) * kW + static_cast<size_t>(x))];
    return glm::ivec3(px[0], px[1], px[2]);
  };
  // Ambient 0.2 (51); lit outside: + 0.8 (255 clamped: 1.0); under the glass: + 0.8 x 0.5 x texel.
  // Bilinear sampling near a texel centre and the projective interpolation leave a few LSB.
  auto near = [](glm::ivec3 a, glm::ivec3 b) { return glm::all(glm::lessThanEqual(glm::abs(a - b), glm::ivec3(3))); };
  EXPECT_EQ(at({2.5f, 0, 2.5f}), glm::ivec3(255, 255, 255));
  const int lit = 51 + 102;  // 0.2 + 0.4
  // uv (u, v) = the pane's corners: u along +x, v along -z (corner 3 = (-0.8, 2, -0.8) has v = 1).
  EXPECT_TRUE(near(at({-0.8f, 0, 0.8f}), glm::ivec3(lit, 51, 51))) << "u < 1/2, v < 1/2: red";
  EXPECT_TRUE(near(at({0.8f, 0, 0.8f}), glm::ivec3(51, lit, 51))) << "u > 1/2, v < 1/2: green";
  EXPECT_TRUE(near(at({-0.8f, 0, -0.8f}), glm::ivec3(51, 51, lit))) << "u < 1/2, v > 1/2: blue";
  EXPECT_TRUE(near(at({0.8f, 0, -0.8f}), glm::ivec3(lit, lit, lit))) << "u > 1/2, v > 1/2: white";
}

}  // namespace
}  // namespace onyx

namespace onyx {
namespace {

// Two bounces (section 4.3's multiple bounces): a small high mirror f and a large mirror g facing
// it; the light reflected by f, then by g, reaches the floor where the ray from the floor point to
// the twice-mirrored light passes through g and through f's image in g. With two clip levels the
// lit region is that intersection exactly; with one (g's volume alone) it is too large.
TEST(ShadowVolumes, TwoBouncesIntersectTheirLightVolumes) {
  const glm::dvec3 light(0.0, 1.0, 0.0);
  const glm::dvec4 pf(1, 0, 0, 2), pg(-1, 0, 0, 2);  // f at x = -2 facing +x, g at x = 2 facing -x
  Object f = test::quad({-2, 0.6f, 0}, {1, 0, 0}, {0, 1, 0}, 0.3f, 0.3f, {1, 1, 1, 1});
  Object g = test::quad({2, 1.3f, 0}, {-1, 0, 0}, {0, 1, 0}, 2.0f, 1.2f, {1, 1, 1, 1});
  Object floor = test::quad({0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 6, 6, {1, 1, 1, 1});
  const glm::mat4 view = glm::lookAt(glm::vec3(0.0f, 6.0f, 0.01f), glm::vec3(0.0f, 0.0f, 0.0f), glm::vec3(0, 0, -1));
  const glm::mat4 proj = glm::perspective(glm::radians(70.0f), static_cast<float>(kW) / kH, 0.1f, 100.0f);
  ShadowScene s;
  for (const Object* o : {&f, &g}) {
    std::vector<glm::dvec3> p(o->positions.begin(), o->positions.end());
    s.casters.push_back(make_shadow_caster("mirror", p, o->indices));
  }
  s.lights.push_back({0, glm::dvec4(light, 1.0)});
  s.view = view;
  const std::vector<glm::dvec3> of(f.positions.begin(), f.positions.end()), og(g.positions.begin(), g.positions.end());
  const VirtualLight first = mirror_light(s.casters, 0, glm::dvec4(light, 1.0), pf, of, 1.0, 60.0, "f");
  ASSERT_TRUE(first.active);
  set_passes(s, test::draw_grey({&floor}, view), 0.4f);
  const glm::dvec3 l2(8.0, 1.0, 0.0);  // M_g M_f L
  auto inside = [](const glm::dvec3& p, const glm::dvec3& q, double x, double y0, double y1, double z) {
    const double t = (x - p.x) / (q.x - p.x);  // where p -> q crosses the plane x
    if (!(t > 0 && t < 1)) return false;
    const glm::dvec3 h = p + t * (q - p);
    return h.y > y0 && h.y < y1 && std::abs(h.z) < z;
  };
  int wrong[3] = {0, 0, 0}, lit = 0, dark = 0;
  for (int levels : {1, 2}) {
    s.virtual_lights = {second_bounce(s.casters, first, pg, og, 0.5, levels, 60.0, "f, g")};
    ASSERT_TRUE(s.virtual_lights[0].active);
    EXPECT_EQ(s.virtual_lights[0].light_volumes.size(), static_cast<size_t>(levels));
    EXPECT_EQ(glm::dvec3(s.virtual_lights[0].position), l2);
    const Render rendered = render_at(proj, view, s);
    auto state = [&](double px, double py) {
      const auto [o3, d] = window_ray(proj, view, px, py);
      const glm::dvec3 p = o3 + (-o3.y / d.y) * d;
      if (p.x < -1.95 || p.x > 1.95 || std::abs(p.z) > 5.5) return -1;
      // Through g (x = 2) and through f's image in g (x = 6).
      return inside(p, l2, 2.0, 0.1, 2.5, 2.0) && inside(p, l2, 6.0, 0.3, 0.9, 0.3) ? 1 : 0;
    };
    for_each_interior_pixel(rendered.rgba, state, [&](int st, int v) {
      const int expect = st ? 204 : 153;  // 0.2 + 0.4 direct (+ 0.4 x 0.5 twice reflected)
      if (std::abs(v - expect) > 1) ++wrong[levels];
      if (levels == 2) (st ? lit : dark) += 1;
    });
  }
  EXPECT_EQ(wrong[2], 0) << "two clip levels: the intersection";
  EXPECT_GT(wrong[1], 200) << "one clip level lights too much";
  EXPECT_GT(lit, 500);
  EXPECT_GT(dark, 5000);
}

}  // namespace
}  // namespace onyx

namespace onyx {
namespace {

// A room whose back wall the mirror hangs on, 1 cm behind the mirror's plane: the walls are one
// caster with vertices in front of the face. Its part behind the face is on no path of the
// mirror's light; whole, the back wall would shadow all of it from the virtual light behind it.
TEST(ShadowVolumes, AMirrorsWallIsCutToTheFrontOfTheFace) {
  std::vector<glm::dvec3> p;
  std::vector<uint32_t> idx;
  auto quad = [&](glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, glm::dvec3 d) {
    const uint32_t base = static_cast<uint32_t>(p.size());
    p.insert(p.end(), {a, b, c, d});
    idx.insert(idx.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  };
  quad({-2, 0, -2.01}, {2, 0, -2.01}, {2, 3, -2.01}, {-2, 3, -2.01});  // back wall
  quad({-2, 0, 2}, {-2, 0, -2.01}, {-2, 3, -2.01}, {-2, 3, 2});        // left wall
  quad({2, 0, -2.01}, {2, 0, 2}, {2, 3, 2}, {2, 3, -2.01});            // right wall
  const std::vector<ShadowCaster> casters{make_shadow_caster("walls", p, idx),
                                          make_shadow_caster("box", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 2})};
  const glm::dvec4 plane(0, 0, 1, 2);  // z = -2, facing +z
  const std::vector<glm::dvec3> outline{{-0.5, 1, -2}, {0.5, 1, -2}, {0.5, 2, -2}, {-0.5, 2, -2}};
  const VirtualLight vl = mirror_light(casters, 0, {0, 2.5, 0, 1}, plane, outline, 0.9, 50.0, "mirror");
  ASSERT_TRUE(vl.active);
  ASSERT_EQ(vl.stages.size(), 2u);
  for (const LightStage& st : vl.stages) {
    EXPECT_EQ(st.casters, (std::vector<size_t>{1}));  // the box, wholly in front, by index
    ASSERT_EQ(st.clipped.size(), 1u);                 // the walls, cut
    const ShadowCaster& cut = st.clipped[0];
    double area = 0.0;
    for (size_t t = 0; t + 2 < cut.indices.size(); t += 3) {
      const glm::dvec3 a = cut.positions[cut.indices[t]], b = cut.positions[cut.indices[t + 1]],
                       c = cut.positions[cut.indices[t + 2]];
      EXPECT_GT(plane_distance(plane, a), -1e-12);
      EXPECT_GT(plane_distance(plane, b), -1e-12);
      EXPECT_GT(plane_distance(plane, c), -1e-12);
      area += 0.5 * glm::length(glm::cross(b - a, c - a));
    }
    EXPECT_NEAR(area, 2 * 3 * 4.0, 1e-9);  // the side walls in front of z = -2; no back wall
  }
  // Nothing in front: nothing left.
  EXPECT_TRUE(clip_caster(casters[0], glm::dvec4(0, 0, 1, -10)).indices.empty());
}

// A closed caster's volume is what lies behind its dark side: the near cap is made of the dark
// triangles turned towards the light, never a light-facing one (a lit face tying in depth with a
// cap is shadowed or not by rounding: stripes under z-fail), and sides, near and far caps close
// the volume (every edge used twice, once each way).
TEST(ShadowVolumes, AClosedCastersNearCapIsItsDarkSideAndTheVolumeIsClosed) {
  const Object box = test::box({0.3f, 0.5f, -0.2f}, {0.4f, 0.5f, 0.3f}, {1, 1, 1, 1});
  std::vector<glm::dvec3> p(box.positions.begin(), box.positions.end());
  const ShadowCaster c = make_shadow_caster("box", p, box.indices);
  ASSERT_TRUE(c.closed_manifold);
  for (const glm::dvec4& light : {glm::dvec4(2.0, 3.0, 1.5, 1.0), glm::dvec4(-0.3, 1.0, 0.2, 0.0)}) {
    const ShadowVolume v = build_shadow_volume(c, light, 50.0);
    ASSERT_FALSE(v.every_face);
    ASSERT_FALSE(v.near_cap.empty());
    for (size_t i = 0; i + 2 < v.near_cap.size(); i += 3) {
      const glm::dvec3 a(v.near_cap[i]), b(v.near_cap[i + 1]), cc(v.near_cap[i + 2]);
      const glm::dvec3 centre = (a + b + cc) / 3.0;
      const glm::dvec3 to_light = light.w != 0.0 ? glm::dvec3(light) / light.w - centre : glm::dvec3(light);
      // Turned towards the light (the volume's outside)...
      EXPECT_GT(glm::dot(glm::cross(b - a, cc - a), to_light), 0.0) << "near cap triangle " << i / 3;
      // ... and a caster triangle facing away from it: the dark side, never a lit face.
      bool dark = false, found = false;
      for (size_t t = 0; t + 2 < c.indices.size(); t += 3) {
        const glm::dvec3 q0 = c.positions[c.indices[t]], q1 = c.positions[c.indices[t + 1]],
                         q2 = c.positions[c.indices[t + 2]];
        auto has = [&](const glm::dvec3& x) { return x == a || x == b || x == cc; };
        if (!has(q0) || !has(q1) || !has(q2)) continue;
        found = true;
        dark = glm::dot(glm::cross(q1 - q0, q2 - q0), to_light) < 0.0;
      }
      EXPECT_TRUE(found && dark) << "near cap triangle " << i / 3 << " is not a dark-side triangle of the caster";
    }
    std::map<std::pair<std::array<float, 3>, std::array<float, 3>>, int> directed;
    auto key = [](const glm::vec3& q) { return std::array<float, 3>{q.x, q.y, q.z}; };
    for (const std::vector<glm::vec3>* list : {&v.sides, &v.near_cap, &v.dark_cap})
      for (size_t i = 0; i + 2 < list->size(); i += 3)
        for (int k = 0; k < 3; ++k) {
          const glm::vec3 &from = (*list)[i + k], &to = (*list)[i + (k + 1) % 3];
          if (key(from) != key(to)) ++directed[{key(from), key(to)}];
        }
    for (const auto& [edge, n] : directed) {
      EXPECT_EQ(n, 1) << "an edge used twice the same way";
      EXPECT_EQ(directed.count({edge.second, edge.first}), 1u) << "an edge without its reverse: the volume is open";
    }
  }
}

}  // namespace
}  // namespace onyx

namespace onyx {
namespace {

// overlapping_lights: three panes of one outline stacked under a light (heights 3, 2, 1), so each
// lower pane's cone from the light lies inside the ones above. Every pair and the triple overlap;
// a set whose overlap lies inside another pane's outline and behind its plane is shadowed wholly
// by that pane and left out: {1, 2} (by pane 0) and {0, 2} (by pane 1). Each light kept intersects
// its faces' light volumes, multiplies their weights and colours, and leaves its faces' casters out
// of its stage; max_faces 2 keeps the pair only, 1 none.
TEST(ShadowVolumes, OverlappingPanesGetALightThroughEachSetOfThem) {
  const glm::dvec4 light(0.0, 4.0, 0.0, 1.0);
  std::vector<VirtualLight> panes;
  const glm::dvec3 colors[3] = {{1.0, 0.5, 0.5}, {0.5, 1.0, 0.5}, {0.5, 0.5, 1.0}};
  for (int i = 0; i < 3; ++i) {
    const double h = 3.0 - i;
    const std::vector<glm::dvec3> outline{{-0.5, h, 0.5}, {0.5, h, 0.5}, {0.5, h, -0.5}, {-0.5, h, -0.5}};
    panes.push_back(glass_light(4, static_cast<size_t>(i), 0, light, {0, 1, 0, -h}, outline, {}, 0.9, colors[i],
                                nullptr, 50.0, "pane " + std::to_string(i)));
    ASSERT_TRUE(panes.back().active);
  }
  const std::vector<VirtualLight> all = overlapping_lights(panes, 4, 8);
  std::vector<std::string> names;
  for (const VirtualLight& vl : all) names.push_back(vl.name);
  EXPECT_EQ(names, (std::vector<std::string>{"pane 0 + pane 1", "pane 0 + pane 1 + pane 2"}));
  ASSERT_EQ(all.size(), 2u);
  const VirtualLight& triple = all[1];
  EXPECT_EQ(triple.light_volumes.size(), 3u);
  EXPECT_DOUBLE_EQ(triple.weight, 0.9 * 0.9 * 0.9);
  EXPECT_EQ(triple.color, colors[0] * colors[1] * colors[2]);
  ASSERT_EQ(triple.stages.size(), 1u);
  EXPECT_EQ(triple.stages[0].casters, std::vector<size_t>{3});  // every caster but the three panes
  EXPECT_TRUE(triple.stages[0].source);
  EXPECT_EQ(overlapping_lights(panes, 4, 2).size(), 1u);
  EXPECT_TRUE(overlapping_lights(panes, 4, 1).empty());
  // A pane beside the others (its light volume meets none) joins no set.
  const std::vector<glm::dvec3> aside{{2.5, 2.0, 0.5}, {3.5, 2.0, 0.5}, {3.5, 2.0, -0.5}, {2.5, 2.0, -0.5}};
  panes.push_back(
      glass_light(5, 4, 0, light, {0, 1, 0, -2.0}, aside, {}, 0.9, glm::dvec3(1.0), nullptr, 50.0, "aside"));
  EXPECT_EQ(overlapping_lights(panes, 5, 8).size(), 2u);
}

}  // namespace
}  // namespace onyx
