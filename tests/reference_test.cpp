// The reference ray tracer (bench/reference): its answers against closed forms (Lambert under a
// point light at every pixel, the mirrored camera, the nested images of two parallel mirrors,
// Snell's lateral shift through a slab (its path and its image), total internal reflection, a sorted BLEND stack, the
// exact shadow and the penumbra of a disc, the 1 / sqrt(spp) noise of a jittered area light), the settings it reads
// (what the scene is, never the frame's approximations), determinism, and refused input.
#include <gtest/gtest.h>

#include <algorithm>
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
#include "techniques/frame/settings.hpp"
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

// A diffuse albedo rho lit by I cd at exposure e (glTF's photometric units, scenes/conventions.hpp:
// e rho / pi I cos / d^2) and the constant ambient (a display level, not exposed).
glm::dvec3 lambert(double rho, glm::dvec3 p, glm::dvec3 n, glm::dvec3 light, double intensity, double exposure) {
  const glm::dvec3 to = light - p;
  const double d2 = glm::dot(to, to);
  const double cosine = std::max(glm::dot(n, to) / std::sqrt(d2), 0.0);
  return glm::dvec3(rho * (kAmbient + exposure / kPi * intensity * cosine / d2));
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

TEST(Reference, DiffusePlaneUnderPointLightIsExposedRhoOverPiICosOverD2PlusAmbient) {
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
  // Every pixel whose centre ray meets the floor (the quad spans |x|, |z| <= 10): rho (ambient +
  // e / pi I cos / d^2) at the hit, e the metered exposure. 2e-5: the image is float and
  // Embree's hit is a float t; the colour's gradient is far below 1 per scene unit, so the error
  // is the float rounding's.
  const double e = tracer.model().exposure;
  int checked = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const ReferenceRay ray = tracer.camera_ray(x + 0.5, y + 0.5);
      if (!(ray.direction.y < 0.0)) continue;
      const glm::dvec3 p = ray.origin + (-ray.origin.y / ray.direction.y) * ray.direction;
      if (std::abs(p.x) > 9.99 || std::abs(p.z) > 9.99) continue;
      const glm::dvec3 want = lambert(rho, p, {0, 1, 0}, {0.3, 2.0, -0.2}, intensity, e);
      ASSERT_LT(want.x, 1.0);  // below the clamp
      const float* px = &img.image.rgba32f[(static_cast<size_t>(y) * w + static_cast<size_t>(x)) * 4];
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[c], want[c], 2e-5) << "pixel " << x << "," << y << " channel " << c;
      ++checked;
    }
  EXPECT_GT(checked, w * h * 9 / 10);  // the floor fills the view but for a strip above the horizon
  // lighting.exposure scales the light, not the constant ambient.
  RenderSettings twice;
  twice.exposure = 1.5f;
  ReferenceTracer bright(s, twice, w, h);
  const ReferenceRay ray = bright.camera_ray(32.5, 10.5);
  const glm::dvec3 p = ray.origin + (-ray.origin.y / ray.direction.y) * ray.direction;
  EXPECT_NEAR(bright.radiance(ray, 0).x, lambert(rho, p, {0, 1, 0}, {0.3, 2.0, -0.2}, intensity, 1.5).x, 3e-5);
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

// ---- two parallel mirrors: the nested images ----------------------------------------------

// Settings under which a surface shows its emission alone: no lights (no default rig), no ambient,
// exposure 1.
RenderSettings emission_only() {
  RenderSettings s;
  s.default_lights = false;
  s.indirect = IndirectTerm::None;
  s.exposure = 1.0f;
  return s;
}

SceneMaterial emitter(glm::vec3 e, float alpha = 1.0f) {
  SceneMaterial m = diffuse(0.0f, true);
  m.name = "emitter";
  m.base_color = {0.0f, 0.0f, 0.0f, alpha};
  m.emissive = e;
  return m;
}

// Mirrors of reflectance r on the planes z = 0 (facing +z) and z = 1 (facing -z), an emissive
// card between them at z = 0.5 (x in [0.3, 0.45], y in [-0.5, 0.5]) and the camera at z = 0.95
// looking down -z. Unfolded, a ray that has been reflected k times travels straight on through the
// card's k-th image: at z = -k + 0.5 for even k, -(k - 1) - 0.5 for odd k, with the card's own x
// and y (a reflection in a plane z = c keeps them). It shows the nearest image it passes through,
// at r^k times the card's emission; all else is black (the mirrors' own look is unlit).
constexpr double kCardX0 = 0.3, kCardX1 = 0.45, kCardY = 0.5, kCardZ = 0.5, kGap = 1.0;
Scene parallel_mirrors(float r) {
  Scene s;
  SceneMaterial mm = diffuse(0.9f);
  mm.name = "mirror";
  mm.specular = SpecularKind::Mirror;
  mm.reflectance = r;
  const int mirror = add_material(s, mm);
  add_object(s, "mirror A", test::quad({0, 0, 0}, {0, 0, 1}, {0, 1, 0}, 60, 60, {}), mirror);
  add_object(s, "mirror B", test::quad({0, 0, static_cast<float>(kGap)}, {0, 0, -1}, {0, 1, 0}, 60, 60, {}), mirror);
  add_object(s, "card",
             test::quad({static_cast<float>(0.5 * (kCardX0 + kCardX1)), 0, static_cast<float>(kCardZ)}, {0, 0, 1},
                        {0, 1, 0}, static_cast<float>(0.5 * (kCardX1 - kCardX0)), static_cast<float>(kCardY), {}),
             add_material(s, emitter({0.9f, 0.6f, 0.3f})));
  set_camera(s, {0, 0, 0.95f}, {0, 0, 0});
  s.cameras[0].yfov = 0.0108f;  // 2001 x 9 pixels: the tangent of the half-width is about 1.2
  finalize(s);
  return s;
}

// The first image of the card a ray passes through (-1: none among the first `images`), or -2
// when it passes within `margin` of an image's edge (Embree's float hits decide those).
int card_image(const ReferenceRay& ray, int images, double margin) {
  for (int k = 0; k < images; ++k) {
    const double z = k % 2 == 0 ? -k * kGap + kCardZ : -(k - 1) * kGap - kCardZ;
    const double t = (z - ray.origin.z) / ray.direction.z;
    const glm::dvec3 p = ray.origin + t * ray.direction;
    const double dx = std::min(std::abs(p.x - kCardX0), std::abs(p.x - kCardX1)), dy = std::abs(std::abs(p.y) - kCardY);
    if (dx < margin || dy < margin) return -2;
    if (p.x > kCardX0 && p.x < kCardX1 && std::abs(p.y) < kCardY) return k;
  }
  return -1;
}

TEST(Reference, ParallelMirrorsShowTheNestedImagesAtTheirPlacesAndSizes) {
  const float r = 0.8f;
  const Scene s = parallel_mirrors(r);
  const int w = 2001, h = 9, row = 4;
  const glm::dvec3 e(glm::vec3(0.9f, 0.6f, 0.3f));
  // reference.depth=auto: every image whose weight r^k is at least the threshold (k <= 27 for
  // r = 0.8); reference.depth=3: the first four (0..3) only.
  for (int depth : {-1, 3}) {
    RenderSettings set = emission_only();
    set.reference_depth = depth;
    const ReferenceTracer tracer(s, set, w, h);
    std::vector<int> seen(40, 0);
    for (int x = 0; x < w; ++x) {
      const ReferenceRay ray = tracer.camera_ray(x + 0.5, row + 0.5);
      // 1e-4 scene units at the image: well above the float error of a hit after 30 bounces over
      // 60 units (about 1e-5), well below a pixel (about 0.7e-3 x the image's distance).
      const int k = card_image(ray, 40, 1e-4);
      if (k == -2) continue;
      double weight = 1.0;  // r^k, as the tracer multiplies it (double of the float reflectance)
      for (int i = 0; i < k; ++i) weight *= static_cast<double>(r);
      const bool shown =
          k >= 0 && (depth < 0 ? weight >= kReferenceWeightThreshold && k <= kMaxReferenceDepth : k <= depth);
      const glm::dvec3 want = shown ? weight * e : glm::dvec3(0.0);
      const glm::dvec3 got = tracer.radiance(ray, 0);
      // 1e-5: the emission is a float through light_vertex (exact in its 2^-8 scaling), r^k in
      // double; the colours differ only by rounding.
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(got[c], want[c], 1e-5) << "x " << x << " image " << k << " depth " << depth;
      if (k >= 0 && k < 40) ++seen[static_cast<size_t>(k)];
    }
    // Each of the images 0..8 is met by several pixels (the nearer image hides most of the next:
    // image k shows a strip x0 (1 / d_k - 1 / d_(k-1)) wide, 3 pixels or more to k = 8).
    for (int k = 0; k <= 8; ++k) EXPECT_GE(seen[static_cast<size_t>(k)], 3) << "image " << k;
  }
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

// The same shift seen in the image: a slab before a wall that is red for x < 0 and blue for
// x > 0 (both emissive, nothing else lit). A ray at incidence i from (x0, 0.1, 1) would meet the
// wall z = -3 at x0 + 4 tan i; through the slab of thickness t it meets it t (tan i - tan r)
// nearer, and shows the colour of that half. Rays between the two points show the colour the
// straight line would not.
TEST(Reference, GlassSlabShowsTheWallShiftedBySnellsLaw) {
  const double t = 0.2, ior = 1.5;
  Scene s;
  SceneMaterial g = diffuse(0.0f, true);
  g.name = "glass";
  g.specular = SpecularKind::Refractive;
  g.ior = static_cast<float>(ior);
  g.transmittance = 1.0f;
  add_object(s, "slab", test::box({0, 0, 0}, {6.0f, 6.0f, static_cast<float>(t / 2)}, {}), add_material(s, g));
  const glm::vec3 red(0.8f, 0.1f, 0.1f), blue(0.1f, 0.2f, 0.9f);
  add_object(s, "red", test::quad({-5, 0, -3}, {0, 0, 1}, {0, 1, 0}, 5, 5, {}), add_material(s, emitter(red)));
  add_object(s, "blue", test::quad({5, 0, -3}, {0, 0, 1}, {0, 1, 0}, 5, 5, {}), add_material(s, emitter(blue)));
  set_camera(s, {0, 0, 3}, {0, 0, 0});
  finalize(s);
  const ReferenceTracer tracer(s, emission_only(), 16, 16);
  int checked = 0, decided_by_the_shift = 0;
  for (double deg : {20.0, 45.0}) {
    const double i = deg * kPi / 180.0, r = std::asin(std::sin(i) / ior);
    for (double x0 = -4.0 * std::tan(i) - 0.2; x0 <= -4.0 * std::tan(i) + 0.2; x0 += 0.0002) {
      const double straight = x0 + 4.0 * std::tan(i), shifted = straight - t * (std::tan(i) - std::tan(r));
      if (std::abs(shifted) < 1e-4) continue;  // the seam: Embree's float hit decides
      ReferenceRay ray;
      ray.origin = {x0, 0.1, 1.0};
      ray.direction = {std::sin(i), 0.0, -std::cos(i)};
      const glm::dvec3 want(shifted < 0.0 ? red : blue), got = tracer.radiance(ray, 0);
      // 1e-6: the emission passes the slab with weight 1 (transmittance 1, no fog); only float
      // rounding of the emission remains.
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(got[c], want[c], 1e-6) << deg << " deg, x0 " << x0;
      ++checked;
      decided_by_the_shift += (straight < 0.0) != (shifted < 0.0);
    }
  }
  EXPECT_GT(checked, 2000);
  // t (tan i - tan r) is 0.023 at 20 degrees and 0.077 at 45: about 100 rays in all.
  EXPECT_GT(decided_by_the_shift, 80);
}

TEST(Reference, TotalInternalReflectionBeyondTheCriticalAngle) {
  const double ior = 1.5, critical = std::asin(1.0 / ior);  // 41.8 degrees
  const Scene s = glass_slab(0.2, 10.0f);
  RenderSettings deep;
  deep.reference_depth = 4;  // reference.depth=4: four events, then the face's own look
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
    ASSERT_EQ(p.size(), 5u) << deg;
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(p[k].event, ReferenceEvent::TotalInternalReflection) << deg << " bounce " << k;
      EXPECT_NEAR(std::abs(p[k].position.z), 0.1, 1e-6);
    }
    EXPECT_EQ(p[4].event, ReferenceEvent::Surface) << deg;                     // past reference.depth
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
    const double lit = lambert(0.5, {xs[k], 0, 0}, {0, 1, 0}, {0, 3, 0}, 2.0, tracer.model().exposure).x;
    const double dark = 0.5 * kAmbient;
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
    soft.soft_samples = 2;              // the lights are discs
    soft.reference_soft_samples = 256;  // sampled finely at each point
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

// ---- a BLEND stack: the sorted composite ---------------------------------------------------

// Emissive alphaMode BLEND squares at z = -1 .. -4, of half-sizes 0.6 .. 1.5 and in shuffled file
// order, before an emissive opaque wall at z = -6; the camera at z = 2 looks down -z. A ray's
// colour is the wall's composited under every square it crosses, back to front with SRC_ALPHA,
// ONE_MINUS_SRC_ALPHA: c = a_i e_i + (1 - a_i) c from the farthest to the nearest.
struct Layer {
  double z, half, alpha;
  glm::vec3 e;
};

TEST(Reference, ABlendStackIsTheSortedComposite) {
  const std::vector<Layer> layers{{-3, 1.2, 0.5, {0.9f, 0.1f, 0.1f}},
                                  {-1, 0.6, 0.3, {0.1f, 0.8f, 0.2f}},
                                  {-4, 1.5, 0.7, {0.2f, 0.3f, 0.9f}},
                                  {-2, 0.9, 0.4, {0.8f, 0.8f, 0.1f}}};
  const glm::vec3 wall(0.3f, 0.5f, 0.7f);
  Scene s;
  for (const Layer& l : layers) {
    SceneMaterial m = emitter(l.e, static_cast<float>(l.alpha));
    m.alpha_mode = AlphaMode::Blend;
    add_object(s, "layer",
               test::quad({0, 0, static_cast<float>(l.z)}, {0, 0, 1}, {0, 1, 0}, static_cast<float>(l.half),
                          static_cast<float>(l.half), {}),
               add_material(s, m));
  }
  add_object(s, "wall", test::quad({0, 0, -6}, {0, 0, 1}, {0, 1, 0}, 20, 20, {}), add_material(s, emitter(wall)));
  set_camera(s, {0, 0, 2}, {0, 0, -1});
  finalize(s);
  const int w = 64, h = 48;
  ReferenceOptions opt;
  opt.width = w;
  opt.height = h;
  const ReferenceTracer tracer(s, emission_only(), w, h);
  const ReferenceResult img = tracer.render(opt);
  std::vector<Layer> sorted = layers;
  std::sort(sorted.begin(), sorted.end(), [](const Layer& a, const Layer& b) { return a.z < b.z; });  // farthest first
  int checked = 0, crossing_all = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const ReferenceRay ray = tracer.camera_ray(x + 0.5, y + 0.5);
      glm::dvec3 want(wall);
      bool edge = false;
      int crossed = 0;
      for (const Layer& l : sorted) {
        const glm::dvec3 p = ray.origin + ((l.z - ray.origin.z) / ray.direction.z) * ray.direction;
        const double m = std::max(std::abs(p.x), std::abs(p.y));
        edge |= std::abs(m - l.half) < 1e-4;  // Embree's float hit decides a ray this near an edge
        if (m < l.half) {
          want = l.alpha * glm::dvec3(l.e) + (1.0 - l.alpha) * want;
          ++crossed;
        }
      }
      if (edge) continue;
      const float* px = &img.image.rgba32f[(static_cast<size_t>(y) * w + static_cast<size_t>(x)) * 4];
      // 1e-5: float emission and alpha, the composite in double, the image in float.
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[c], want[c], 1e-5) << "pixel " << x << "," << y << " channel " << c;
      ++checked;
      crossing_all += crossed == 4;
    }
  EXPECT_GT(checked, w * h * 9 / 10);
  EXPECT_GT(crossing_all, 50);  // the composite of all four is tested, not just the wall
}

// ---- a jittered area light: the error falls as 1 / sqrt(spp) --------------------------------

// The floor y = 0 under a disc light of radius R = 0.5 at height 3 (horizontal: it faces the
// bounds' centre below it), and an opaque half-plane at y = 1 over x < 0. From the floor point
// (x, 0, z) the half-plane's edge is projected onto the light's plane at x_l = -2x: the light
// visible is the disc's part beyond that line, f = (R^2 acos(d / R) - d sqrt(R^2 - d^2)) / (pi R^2)
// for d = -2x (0 beyond R, 1 before -R). The reference lights the point at the disc's centre
// times the visible fraction: c = rho (ambient + I cos / dist^2 f).
constexpr double kDiscR = 0.5, kDiscI = 2.0, kDiscRho = 0.5;
double disc_visible(double x) {
  const double d = -2.0 * x;
  if (d >= kDiscR) return 0.0;
  if (d <= -kDiscR) return 1.0;
  return (kDiscR * kDiscR * std::acos(d / kDiscR) - d * std::sqrt(kDiscR * kDiscR - d * d)) / (kPi * kDiscR * kDiscR);
}

TEST(Reference, AJitteredAreaLightsErrorFallsAsOneOverSqrtSpp) {
  Scene s;
  add_object(s, "floor", test::quad({0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 5, 5, {}),
             add_material(s, diffuse(static_cast<float>(kDiscRho))));
  add_object(s, "half-plane", test::quad({-2.5f, 1, 0}, {0, 1, 0}, {0, 0, -1}, 2.5f, 5, {}),
             add_material(s, diffuse(0.5f, true)));
  add_point_light(s, {0, 3, 0}, static_cast<float>(kDiscI));
  set_camera(s, {1.2f, 0.8f, 1.2f}, {0, 0, 0});
  finalize(s);
  RenderSettings set;
  set.exposure = static_cast<float>(kPi);  // pi: the light shows rho I cos / d^2 (glTF's 1 / pi undone)
  set.soft_samples = 2;  // the lights are discs (the frame would take 2 samples; the reference its own)
  set.soft_radius = kDiscR;
  set.reference_soft_samples = 1;  // one light sample per camera sample: plain Monte Carlo over spp
  const int w = 64, h = 64;
  const ReferenceTracer tracer(s, set, w, h);
  // Per pixel, over a 16 x 16 grid of its area: the mean colour (what the stratified camera
  // samples average to) and the variance of one sample, g^2 f (1 - f) with g = rho I cos / dist^2
  // (a Bernoulli visibility times the light's term). Pixels whose grid misses the floor are left out.
  struct Pixel {
    int x, y;
    double mean, variance;
  };
  std::vector<Pixel> penumbra;
  int exact = 0;
  const ReferenceResult one = [&] {
    ReferenceOptions o;
    o.width = w;
    o.height = h;
    o.spp = 4;
    return tracer.render(o);
  }();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double mean = 0.0, variance = 0.0;
      bool floor = true;
      constexpr int kGrid = 16;
      for (int j = 0; j < kGrid && floor; ++j)
        for (int i = 0; i < kGrid; ++i) {
          const ReferenceRay ray = tracer.camera_ray(x + (i + 0.5) / kGrid, y + (j + 0.5) / kGrid);
          const glm::dvec3 p = ray.origin + (-ray.origin.y / ray.direction.y) * ray.direction;
          if (!(ray.direction.y < 0.0) || std::abs(p.x) > 4.9 || std::abs(p.z) > 4.9) {
            floor = false;
            break;
          }
          const glm::dvec3 to = glm::dvec3(0, 3, 0) - p;
          const double d2 = glm::dot(to, to), g = kDiscRho * kDiscI * (to.y / std::sqrt(d2)) / d2;
          const double f = disc_visible(p.x);
          mean += kDiscRho * kAmbient + g * f;
          variance += g * g * f * (1.0 - f);
        }
      if (!floor) continue;
      mean /= kGrid * kGrid;
      variance /= kGrid * kGrid;
      if (variance > 0.0) {
        penumbra.push_back({x, y, mean, variance});
      } else {
        // Wholly lit or wholly hidden: no noise at all, the colour's pixel mean (the floor's shading
        // is smooth; 2e-3 is its variation over a pixel's samples, far above float rounding).
        EXPECT_NEAR(one.image.rgba32f[(static_cast<size_t>(y) * w + static_cast<size_t>(x)) * 4], mean, 2e-3)
            << x << "," << y;
        ++exact;
      }
    }
  ASSERT_GT(penumbra.size(), 150u);
  ASSERT_GT(exact, 1000);
  std::vector<double> rmse;
  for (int spp : {4, 16, 64}) {
    ReferenceOptions o;
    o.width = w;
    o.height = h;
    o.spp = spp;
    const ReferenceResult img = tracer.render(o);
    double se = 0.0, predicted = 0.0;
    for (const Pixel& p : penumbra) {
      const double e = img.image.rgba32f[(static_cast<size_t>(p.y) * w + static_cast<size_t>(p.x)) * 4] - p.mean;
      se += e * e;
      predicted += p.variance / spp;  // spp independent samples, each of the pixel's variance
    }
    rmse.push_back(std::sqrt(se / static_cast<double>(penumbra.size())));
    // The measured RMSE against the closed form's: with N >= 150 pixels, the mean of their squared
    // errors is within about sqrt(2 / N) = 12% of its expectation (one sigma), the RMSE within 6%;
    // +-25% allows 4 sigma, and the stratified camera samples' own variance (of the smooth
    // shading within a stratum) is below 1% of the light's.
    EXPECT_NEAR(rmse.back() / std::sqrt(predicted / static_cast<double>(penumbra.size())), 1.0, 0.25) << "spp " << spp;
  }
  // 1 / sqrt(spp): a quarter of the error at 16 times the samples (the slope of log RMSE against
  // log spp is -1/2; 3.2..5 is the ratio within the bound above).
  EXPECT_GT(rmse[0] / rmse[2], 3.2);
  EXPECT_LT(rmse[0] / rmse[2], 5.0);
  EXPECT_GT(rmse[0], rmse[1]);
  EXPECT_GT(rmse[1], rmse[2]);
}

// ---- the settings it reads ------------------------------------------------------------------

// A value of every key the settings table lists: its words, the ends of its range, a point.
std::vector<std::string> probe_values(const Setting& k) {
  std::vector<std::string> out;
  std::string v = k.values;
  for (size_t start = 0; start <= v.size();) {
    size_t end = v.find_first_of("|", start);
    if (end == std::string::npos) end = v.size();
    const std::string word = v.substr(start, end - start);
    const size_t dots = word.find("..");
    if (dots != std::string::npos) {
      out.push_back(word.substr(0, dots));
      out.push_back(word.substr(dots + 2));
    } else {
      out.push_back(word);
    }
    start = end + 1;
  }
  // Two points (clip.offset's values are points alone); small integers (seed: ">= 0").
  for (const char* extra : {"1,2,3", "0,0,0", "0", "3"}) out.push_back(extra);
  return out;
}

// The settings table's onyx reference bits are the truth: a key without it leaves
// ReferenceSettings (everything the reference's image depends on) unchanged at every value; a
// key with it changes them at some value. reflection.depth, translucency.samples and the other
// approximations of the frame are among the first.
TEST(Reference, ReadsWhatTheSceneIsNeverTheFramesApproximations) {
  RenderSettings base;  // discs and path tracing, so that every reference key has an effect
  base.soft_samples = 4;
  base.indirect = IndirectTerm::Radiosity;
  const ReferenceSettings before = reference_settings(base), plain = reference_settings(RenderSettings{});
  int read = 0, ignored = 0;
  for (const SettingGroup& g : settings_table())
    for (const Setting& k : g.settings) {
      bool changed = false;
      int probes = 0;
      for (const std::string& v : probe_values(k)) {
        RenderSettings a = base, b;
        try {
          apply_setting(a, k.key, v);
          apply_setting(b, k.key, v);
        } catch (const Error&) {
          continue;  // not a value of this key
        }
        ++probes;
        changed |= reference_settings(a) != before || reference_settings(b) != plain;
      }
      ASSERT_GT(probes, 1) << k.key;
      if (k.readers & kReadByReference) {
        EXPECT_TRUE(changed) << k.key << " is marked as read by onyx reference, but no value of it changes it";
        ++read;
      } else {
        EXPECT_FALSE(changed) << k.key << " changes the reference, but is not marked as read by it";
        ++ignored;
      }
    }
  EXPECT_GT(read, 20);
  EXPECT_GT(ignored, 20);
  for (const char* knob : {"reflection.depth", "translucency.samples", "specular.enabled", "lighting.per_pixel"})
    EXPECT_FALSE(find_setting(knob)->readers & kReadByReference) << knob;
  // soft_shadows.samples is read for what the light is (a disc above 1), not for its count.
  RenderSettings a = base, b = base;
  a.soft_samples = 4;
  b.soft_samples = 64;
  EXPECT_TRUE(reference_settings(a) == reference_settings(b));
  b.soft_samples = 1;
  EXPECT_FALSE(reference_settings(a) == reference_settings(b));
}

// ---- determinism ----------------------------------------------------------------------------

TEST(Reference, SameBitsForAnyThreadCountAndSeed) {
  const Scene s = load_gltf(resolve_scene("bathroom"));
  RenderSettings set;
  set.soft_samples = 4;
  set.reference_indirect = ReferenceIndirect::Path;
  set.reference_glossy = true;
  // Three levels: the bathroom's paths at reference.depth=auto follow its mirrors for up to 59
  // levels, the indirect rays' too (seconds at this size); the bits' independence of the threads
  // does not depend on how deep they go.
  set.reference_depth = 3;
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
