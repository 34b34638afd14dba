// The reference ray tracer (bench/reference): its answers against closed forms (Lambert under a
// point light, the mirrored camera, Snell's lateral shift through a slab, total internal
// reflection, the exact shadow and the penumbra of a disc), determinism, and refused input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "bench/reference/reference.hpp"
#include "framebuffer/error.hpp"
#include "scenes/bundled.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/scene_render.hpp"
#include "tests/support/objects.hpp"

namespace onyx {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr float kAmbient = 0.25f;  // the scene renderer's constant ambient (indirect=constant)

// ---- scene building -------------------------------------------------------------------------

int add_material(Scene& s, SceneMaterial m) {
  s.materials.push_back(std::move(m));
  return static_cast<int>(s.materials.size()) - 1;
}

// A grey Lambertian material: no specular term (specular_factor 0), one-sided unless asked.
SceneMaterial diffuse(float rho, bool double_sided = false) {
  SceneMaterial m;
  m.name = "diffuse";
  m.base_color = {rho, rho, rho, 1.0f};
  m.metallic = 0.0f;
  m.roughness = 1.0f;
  m.specular_factor = 0.0f;
  m.double_sided = double_sided;
  m.ward_alpha = 1.0f;
  return m;
}

SceneMaterial coloured(glm::vec3 c) {
  SceneMaterial m = diffuse(1.0f);
  m.base_color = glm::vec4(c, 1.0f);
  return m;
}

void add_object(Scene& s, const std::string& name, const test::Object& o, int material) {
  SceneMesh m;
  m.name = name;
  m.positions = o.positions;
  m.indices = o.indices;
  m.material = material;
  s.meshes.push_back(std::move(m));
}

void set_camera(Scene& s, glm::vec3 eye, glm::vec3 target, glm::vec3 up = {0, 1, 0}) {
  SceneCamera c;
  c.yfov = 0.9f;
  c.znear = 0.05f;
  c.zfar = 100.0f;
  c.world = glm::inverse(glm::lookAt(eye, target, up));
  s.cameras = {c};
}

void add_point_light(Scene& s, glm::vec3 p, float intensity) {
  SceneLight l;
  l.type = LightType::Point;
  l.position = p;
  l.intensity = intensity;
  s.lights.push_back(l);
}

glm::dvec3 lambert(double rho, glm::dvec3 p, glm::dvec3 n, glm::dvec3 light, double intensity) {
  const glm::dvec3 to = light - p;
  const double d2 = glm::dot(to, to);
  const double cosine = std::max(glm::dot(n, to) / std::sqrt(d2), 0.0);
  return glm::dvec3(rho * (kAmbient + intensity * cosine / d2));
}

// The floor y = 0 under a point light 2 above it, seen from above at an angle.
Scene lit_floor(double rho, float intensity) {
  Scene s;
  const int m = add_material(s, diffuse(static_cast<float>(rho)));
  add_object(s, "floor", test::quad({0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 10, 10, {}), m);
  add_point_light(s, {0.3f, 2.0f, -0.2f}, intensity);
  set_camera(s, {0, 3, 4}, {0, 0, 0});
  finalize(s);
  return s;
}

// ---- Lambert under a point light ------------------------------------------------------------

TEST(Reference, DiffusePlaneUnderPointLightIsRhoICosOverD2PlusAmbient) {
  const double rho = 0.5;
  const float intensity = 1.5f;
  const Scene s = lit_floor(rho, intensity);
  const int w = 64, h = 48;
  ReferenceTracer tracer(s, RenderSettings{}, w, h);
  ReferenceOptions opt;
  opt.width = w;
  opt.height = h;
  opt.threads = 2;
  const ReferenceResult img = tracer.render(opt);
  int checked = 0;
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{{32, 10}, {5, 3}, {60, 20}, {20, 30}, {45, 2}, {31, 24}}) {
    const ReferenceRay ray = tracer.camera_ray(x + 0.5, y + 0.5);
    ASSERT_LT(ray.direction.y, 0.0) << x << "," << y;
    const glm::dvec3 p = ray.origin + (-ray.origin.y / ray.direction.y) * ray.direction;
    const glm::dvec3 want = lambert(rho, p, {0, 1, 0}, {0.3, 2.0, -0.2}, intensity);
    ASSERT_LT(want.x, 1.0);  // below the clamp
    const float* px = &img.image.rgba32f[(static_cast<size_t>(y) * w + static_cast<size_t>(x)) * 4];
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[c], want[c], 2e-5) << "pixel " << x << "," << y << " channel " << c;
    ++checked;
  }
  EXPECT_EQ(checked, 6);
  // lighting.exposure scales the light and the ambient alike.
  RenderSettings twice;
  twice.exposure = 1.5f;
  ReferenceTracer bright(s, twice, w, h);
  const ReferenceRay ray = bright.camera_ray(32.5, 10.5);
  const glm::dvec3 p = ray.origin + (-ray.origin.y / ray.direction.y) * ray.direction;
  EXPECT_NEAR(bright.radiance(ray, 0).x, 1.5 * lambert(rho, p, {0, 1, 0}, {0.3, 2.0, -0.2}, intensity).x, 3e-5);
}

// ---- a mirror shows the scene from the mirrored camera --------------------------------------

// Coloured boxes and a floor in front of the plane z = -2, with a mirror (reflectance 1) on that
// plane, or without it. The light is directional and parallel to the plane: the mirror neither
// blocks it nor reflects it, so the objects are lit alike in both scenes.
Scene mirror_room(bool with_mirror, bool mirrored_camera) {
  Scene s;
  const int floor = add_material(s, diffuse(0.6f));
  const int red = add_material(s, coloured({0.8f, 0.2f, 0.1f}));
  const int blue = add_material(s, coloured({0.1f, 0.3f, 0.9f}));
  // From z = -1.99: a ray leaving the mirror at its foot would meet the floor within the offset.
  add_object(s, "floor", test::quad({0, -1, 14.005f}, {0, 1, 0}, {0, 0, -1}, 30, 15.995f, {}), floor);
  add_object(s, "red box", test::box({1.1f, -0.4f, -1.3f}, {0.5f, 0.6f, 0.4f}, {}), red);
  add_object(s, "blue box", test::box({-1.2f, -0.6f, -1.0f}, {0.4f, 0.4f, 0.4f}, {}), blue);
  SceneLight sun;
  sun.type = LightType::Directional;
  sun.direction = glm::normalize(glm::vec3(-0.5f, -1.0f, 0.0f));
  sun.intensity = 0.7f;
  s.lights.push_back(sun);
  const glm::vec3 eye(0.3f, 0.3f, 2.0f), target(-0.2f, -0.2f, -2.0f);
  if (with_mirror) {
    SceneMaterial mm = diffuse(0.9f);
    mm.name = "mirror";
    mm.specular = SpecularKind::Mirror;
    mm.reflectance = 1.0f;
    add_object(s, "mirror", test::quad({0, 0, -2}, {0, 0, 1}, {0, 1, 0}, 40, 40, {}), add_material(s, mm));
  }
  set_camera(s, eye, target);
  if (mirrored_camera) {
    // The camera reflected in z = -2: z -> -4 - z (a camera of determinant -1).
    const glm::mat4 m = glm::translate(glm::mat4(1.0f), {0, 0, -2}) * glm::scale(glm::mat4(1.0f), {1, 1, -1}) *
                        glm::translate(glm::mat4(1.0f), {0, 0, 2});
    s.cameras[0].world = m * s.cameras[0].world;
  }
  finalize(s);
  return s;
}

TEST(Reference, MirrorShowsTheSceneFromTheMirroredCamera) {
  const int w = 80, h = 60;
  const Scene with = mirror_room(true, false), seen = mirror_room(false, true);
  ReferenceTracer a(with, RenderSettings{}, w, h), b(seen, RenderSettings{}, w, h);
  int compared = 0, on_objects = 0;
  for (int y = 1; y < h; y += 2)
    for (int x = 1; x < w; x += 2) {
      const ReferenceRay ra = a.camera_ray(x + 0.5, y + 0.5);
      const std::vector<ReferencePathVertex> path = a.specular_path(ra);
      if (path.empty() || path[0].event != ReferenceEvent::Reflection) continue;
      ASSERT_GE(path.size(), 2u);
      ++compared;
      if (path[1].event != ReferenceEvent::Miss && path[1].mesh != "floor") ++on_objects;
      const glm::dvec3 ca = a.radiance(ra, 0), cb = b.radiance(b.camera_ray(x + 0.5, y + 0.5), 0);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(ca[c], cb[c], 1e-4) << "pixel " << x << "," << y << " channel " << c;
    }
  EXPECT_GT(compared, 400);
  EXPECT_GT(on_objects, 20);
}

// ---- glass ----------------------------------------------------------------------------------

// A slab of glass (ior 1.5, transmittance 1), 2 half x 2 half x `thickness`, centred on z = 0.
Scene glass_slab(double thickness, float half = 2.0f) {
  Scene s;
  SceneMaterial g = diffuse(0.9f, true);
  g.name = "glass";
  g.specular = SpecularKind::Refractive;
  g.ior = 1.5f;
  g.transmittance = 1.0f;
  add_object(s, "slab", test::box({0, 0, 0}, {half, half, static_cast<float>(thickness / 2)}, {}), add_material(s, g));
  add_object(s, "wall", test::quad({0, 0, -3}, {0, 0, 1}, {0, 1, 0}, 20, 20, {}), add_material(s, diffuse(0.5f)));
  set_camera(s, {0, 0, 3}, {0, 0, 0});
  finalize(s);
  return s;
}

TEST(Reference, GlassSlabShiftsARayBySnellsLateralOffset) {
  const double t = 0.2, ior = 1.5;
  const Scene s = glass_slab(t);
  ReferenceTracer tracer(s, RenderSettings{}, 32, 32);
  for (double deg : {10.0, 35.0, 60.0}) {
    const double i = deg * kPi / 180.0, r = std::asin(std::sin(i) / ior);
    ReferenceRay ray;
    ray.origin = {-0.5, 0.1, 1.0};
    ray.direction = {std::sin(i), 0.0, -std::cos(i)};
    const std::vector<ReferencePathVertex> path = tracer.specular_path(ray);
    ASSERT_GE(path.size(), 3u) << deg;
    ASSERT_EQ(path[0].event, ReferenceEvent::Refraction) << deg;
    ASSERT_EQ(path[1].event, ReferenceEvent::Refraction) << deg;
    EXPECT_EQ(path[2].mesh, "wall");
    // Inside: the refraction angle; after: parallel to the incident ray, shifted by t sin(i - r) / cos r.
    EXPECT_NEAR(std::acos(-path[0].direction.z), r, 1e-6) << deg;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(path[1].direction[c], ray.direction[c], 1e-6) << deg;
    const glm::dvec3 e = path[1].position - ray.origin;
    const double offset = glm::length(e - glm::dot(e, ray.direction) * ray.direction);
    EXPECT_NEAR(offset, t * std::sin(i - r) / std::cos(r), 2e-6) << deg;
    EXPECT_NEAR(path[0].position.z, t / 2, 1e-6);
    EXPECT_NEAR(path[1].position.z, -t / 2, 1e-6);
  }
}

TEST(Reference, TotalInternalReflectionBeyondTheCriticalAngle) {
  const double ior = 1.5, critical = std::asin(1.0 / ior);  // 41.8 degrees
  const Scene s = glass_slab(0.2, 10.0f);
  RenderSettings deep;
  deep.specular.depth = 4;
  ReferenceTracer tracer(s, deep, 32, 32);
  auto from_inside = [&](double deg) {
    const double a = deg * kPi / 180.0;
    ReferenceRay ray;
    ray.origin = {0.0, 0.0, 0.0};  // inside the slab
    ray.direction = {std::sin(a), 0.0, std::cos(a)};
    return tracer.specular_path(ray);
  };
  for (double deg : {critical * 180.0 / kPi + 0.5, 60.0, 80.0}) {
    const std::vector<ReferencePathVertex> p = from_inside(deg);
    ASSERT_GE(p.size(), 4u) << deg;
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(p[k].event, ReferenceEvent::TotalInternalReflection) << deg << " bounce " << k;
      EXPECT_NEAR(std::abs(p[k].position.z), 0.1, 1e-6);
    }
    EXPECT_NEAR(p[0].direction.z, -std::cos(deg * kPi / 180.0), 1e-9) << deg;  // mirrored about the face
  }
  for (double deg : {20.0, critical * 180.0 / kPi - 0.5}) {
    const std::vector<ReferencePathVertex> p = from_inside(deg);
    ASSERT_GE(p.size(), 1u);
    EXPECT_EQ(p[0].event, ReferenceEvent::Refraction) << deg;
    EXPECT_NEAR(std::hypot(p[0].direction.x, p[0].direction.y), ior * std::sin(deg * kPi / 180.0), 1e-6) << deg;
  }
}

// ---- shadows --------------------------------------------------------------------------------

// A 0.5 x 0.5 card at height 1 over the floor, a point light at height 3 above its centre: the
// shadow's edge on the floor lies at x = 0.25 x 3 / 2 = 0.375; a disc of radius R there gives a
// penumbra from 0.375 - R / 2 to 0.375 + R / 2.
Scene card_shadow() {
  Scene s;
  add_object(s, "floor", test::quad({0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 5, 5, {}), add_material(s, diffuse(0.5f)));
  add_object(s, "card", test::quad({0, 1, 0}, {0, 1, 0}, {0, 0, -1}, 0.25f, 0.25f, {}),
             add_material(s, diffuse(0.5f, true)));
  add_point_light(s, {0, 3, 0}, 2.0f);
  set_camera(s, {0, 4, 4}, {0, 0, 0});
  finalize(s);
  return s;
}

// The visible fraction of the light at floor points (x, 0, 0), from the floor's colour.
std::vector<double> visible_fraction(const ReferenceTracer& tracer, const std::vector<double>& xs) {
  std::vector<double> out;
  for (size_t k = 0; k < xs.size(); ++k) {
    ReferenceRay ray;
    ray.origin = {xs[k], 0.5, 0.0};  // below the card
    ray.direction = {0, -1, 0};
    const double c = tracer.radiance(ray, 1000 + k).x;
    const double lit = lambert(0.5, {xs[k], 0, 0}, {0, 1, 0}, {0, 3, 0}, 2.0).x, dark = 0.5 * kAmbient;
    out.push_back((c - dark) / (lit - dark));
  }
  return out;
}

TEST(Reference, PointLightShadowIsExactAndTheDiscsPenumbraWidensWithItsRadius) {
  const Scene s = card_shadow();
  std::vector<double> xs;
  for (double x = 0.0; x <= 0.8; x += 0.0025) xs.push_back(x);
  {
    ReferenceTracer hard(s, RenderSettings{}, 16, 16);
    const std::vector<double> f = visible_fraction(hard, xs);
    double edge = -1.0;
    for (size_t k = 0; k < xs.size(); ++k) {
      // No penumbra: every point fully lit or fully dark.
      EXPECT_TRUE(std::abs(f[k]) < 1e-5 || std::abs(f[k] - 1.0) < 1e-5) << "x " << xs[k] << " fraction " << f[k];
      if (k > 0 && f[k - 1] < 0.5 && f[k] >= 0.5) edge = 0.5 * (xs[k - 1] + xs[k]);
    }
    EXPECT_NEAR(edge, 0.375, 0.0025);
  }
  auto penumbra = [&](double radius) {
    RenderSettings soft;
    soft.soft_samples = 256;
    soft.soft_radius = radius;
    ReferenceTracer tracer(s, soft, 16, 16);
    const std::vector<double> f = visible_fraction(tracer, xs);
    double lo = 1e9, hi = -1e9;
    for (size_t k = 0; k < xs.size(); ++k) {
      EXPECT_GE(f[k], -1e-5);
      EXPECT_LE(f[k], 1.0 + 1e-5);
      if (f[k] > 0.02 && f[k] < 0.98) lo = std::min(lo, xs[k]), hi = std::max(hi, xs[k]);
    }
    // Centred on the hard edge, about R wide (the extreme 2% of the disc's area are cut off).
    EXPECT_NEAR(0.5 * (lo + hi), 0.375, 0.02) << radius;
    return hi - lo;
  };
  const double narrow = penumbra(0.1), wide = penumbra(0.3);
  EXPECT_NEAR(narrow, 0.1, 0.03);
  EXPECT_NEAR(wide, 0.3, 0.06);
  EXPECT_GT(wide, 2.0 * narrow);
}

// ---- determinism ----------------------------------------------------------------------------

TEST(Reference, SameBitsForAnyThreadCountAndSeed) {
  const Scene s = load_gltf(resolve_scene("bathroom"));
  RenderSettings set;
  set.soft_samples = 4;
  set.reference_indirect = ReferenceIndirect::Path;
  set.reference_glossy = true;
  ReferenceOptions opt;
  opt.width = 40;
  opt.height = 30;
  opt.spp = 2;
  opt.tile = 7;
  opt.threads = 1;
  const ReferenceResult one = render_reference(s, set, opt);
  opt.threads = 3;
  opt.tile = 16;
  const ReferenceResult three = render_reference(s, set, opt);
  ASSERT_EQ(one.image.rgba32f.size(), three.image.rgba32f.size());
  EXPECT_EQ(std::memcmp(one.image.rgba32f.data(), three.image.rgba32f.data(), one.image.bytes()), 0);
  EXPECT_EQ(one.rays.total(), three.rays.total());
  EXPECT_GT(one.rays.indirect, 0u);
  EXPECT_GT(one.rays.glossy, 0u);
  set.specular.seed = 2;
  const ReferenceResult other = render_reference(s, set, opt);
  EXPECT_NE(std::memcmp(one.image.rgba32f.data(), other.image.rgba32f.data(), one.image.bytes()), 0);
}

// ---- bad input ------------------------------------------------------------------------------

void expect_error(const std::function<void()>& f, const std::string& words) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one naming '" << words << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(Reference, BadInputIsRefusedWithTheProblemNamed) {
  const Scene s = lit_floor(0.5, 1.0f);
  auto with = [&](auto edit) {
    return [&s, edit] {
      ReferenceOptions o;
      o.width = 8;
      o.height = 8;
      edit(o);
      render_reference(s, RenderSettings{}, o);
    };
  };
  expect_error(with([](ReferenceOptions& o) { o.spp = 0; }), "spp = 0");
  expect_error(with([](ReferenceOptions& o) { o.spp = kMaxReferenceSpp + 1; }), "spp = 4097");
  expect_error(with([](ReferenceOptions& o) { o.width = 0; }), "width = 0");
  expect_error(with([](ReferenceOptions& o) { o.height = 20000; }), "height = 20000");
  expect_error(with([](ReferenceOptions& o) { o.threads = -1; }), "threads = -1");
  expect_error(with([](ReferenceOptions& o) { o.tile = 0; }), "tile = 0");
  RenderSettings set;
  expect_error([&] { apply_setting(set, "reference.indirect", "photons"); }, "reference.indirect");
  expect_error([&] { apply_setting(set, "reference.bounces", "0"); }, "reference.bounces");
  expect_error([&] { apply_setting(set, "reference.bounces", "17"); }, "1..16");
  expect_error([&] { apply_setting(set, "reference.glossy", "yes"); }, "on or off");
  expect_error([&] { apply_setting(set, "reference.bogus", "1"); }, "unknown setting 'reference.bogus'");
  set.clip_surface = "no such mesh";
  expect_error([&] { ReferenceTracer t(s, set, 8, 8); }, "no mesh named 'no such mesh'");
  ReferenceTracer t(s, RenderSettings{}, 8, 8);
  ReferenceOptions o;
  o.width = 9;
  o.height = 8;
  expect_error([&] { t.render(o); }, "built for 8x8");
}

}  // namespace
}  // namespace onyx
