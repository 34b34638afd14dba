// Light units, exposure and the camera's shape (issue 23): glTF's photometric units against their
// closed forms (a diffuse albedo rho under I cd at d shows exposure x rho / pi x I cos / d^2, under
// a sun of E lux exposure x rho / pi x E cos), the exposure meter of lighting.exposure=auto
// (techniques/frame/exposure.hpp: from what the camera sees, raising as well as lowering, one
// exposure for every technique setting and the reference), plain and bundled scenes neither
// black nor saturated, and the image size a camera's aspectRatio gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "bench/reference/reference.hpp"
#include "framebuffer/simd.hpp"
#include "scenes/conventions.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/exposure.hpp"
#include "techniques/frame/scene_render.hpp"
#include "tests/support/hardware.hpp"
#include "tests/support/scene_data.hpp"

namespace onyx {
namespace {

constexpr double kPi = std::numbers::pi;

// A 20 x 20 m floor (y = 0, normals up) of a grey Lambertian albedo (no specular term) under one
// light, seen from (0, 3, 4) looking at the origin.
Scene lit_floor(float rho, const SceneLight& light) {
  Scene s;
  SceneMaterial m;
  m.name = "floor";
  m.base_color = {rho, rho, rho, 1.0f};
  m.metallic = 0.0f;
  m.roughness = 1.0f;
  m.specular_factor = 0.0f;
  s.materials.push_back(m);
  SceneMesh mesh;
  mesh.name = "floor";
  mesh.positions = {{-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}};
  mesh.normals.assign(4, glm::vec3(0, 1, 0));
  mesh.indices = {0, 1, 2, 0, 2, 3};
  mesh.material = 0;
  s.meshes.push_back(mesh);
  s.lights.push_back(light);
  SceneCamera c;
  c.name = "camera";
  c.yfov = 0.9f;
  c.znear = 0.05f;
  c.zfar = 100.0f;
  c.world = glm::inverse(glm::lookAt(glm::vec3(0, 3, 4), glm::vec3(0, 0, 0), glm::vec3(0, 1, 0)));
  s.cameras.push_back(c);
  finalize(s);
  return s;
}

SceneLight point_light(glm::vec3 p, float candela) {
  SceneLight l;
  l.name = "bulb";
  l.type = LightType::Point;
  l.position = p;
  l.intensity = candela;
  return l;
}

struct Rendered {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba8;
  SceneRenderResult result;
  glm::vec3 rgb(size_t i) const { return glm::vec3(rgba8[4 * i], rgba8[4 * i + 1], rgba8[4 * i + 2]) / 255.0f; }
};

Rendered render(const Scene& scene, const RenderSettings& s, int w, int h, int tile = 64, int threads = 1) {
  const HardwareConfig hw = fit_hardware(test::tiled_hw(w, h, tile, threads), frame_requirements(scene, s, w, h),
                                         {"width", "height", "tile_size", "threads"});
  Context ctx(hw);
  Rendered r;
  r.result = render_scene(ctx, scene, s);
  const ColorImage img = ctx.read_color(0);
  r.width = w;
  r.height = h;
  EXPECT_EQ(img.format, ColorFormat::RGBA8);
  r.rgba8 = img.rgba8;
  return r;
}

// Where the centre of pixel (x, y) (row 0 at the bottom) looks onto the floor y = 0.
bool floor_point(const Scene& s, int w, int h, int x, int y, glm::dvec3& p) {
  const CameraMatrices cm = scene_camera(s, w, h);
  const glm::dmat4 inv = glm::inverse(glm::dmat4(cm.projection) * glm::dmat4(cm.view));
  auto at = [&](double z) {
    const glm::dvec4 q = inv * glm::dvec4(2.0 * (x + 0.5) / w - 1.0, 2.0 * (y + 0.5) / h - 1.0, z, 1.0);
    return glm::dvec3(q) / q.w;
  };
  const glm::dvec3 a = at(-1.0), b = at(1.0);
  if (!(b.y < a.y) || a.y <= 0.0) return false;
  p = a + (a.y / (a.y - b.y)) * (b - a);
  return std::abs(p.x) < 9.9 && std::abs(p.z) < 9.9;
}

// The floor's pixels against want(p) (display values), within 1 LSB of the 8-bit image.
template <typename Want>
void expect_floor(const Scene& s, const RenderSettings& st, Want want) {
  const int w = 96, h = 72;
  const Rendered r = render(s, st, w, h);
  int checked = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      glm::dvec3 p;
      if (!floor_point(s, w, h, x, y, p)) continue;
      const double v = want(p);
      ASSERT_LT(v, 0.99) << "the closed form is clamped at " << p.x << "," << p.z;
      const size_t i = static_cast<size_t>(y) * w + static_cast<size_t>(x);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(r.rgba8[4 * i + static_cast<size_t>(c)], 255.0 * v, 1.0) << "pixel " << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, w * h / 2);
}

RenderSettings closed_form_settings(float exposure) {
  RenderSettings s;
  s.exposure = exposure;
  s.indirect = IndirectTerm::None;     // no ambient: the light alone
  s.shadows.enabled = false;           // nothing casts
  s.per_pixel = PerPixelLighting::On;  // the lighting equation at every pixel, not interpolated
  return s;
}

TEST(Photometric, APointLightOfICandelaShowsExposureTimesRhoOverPiICosOverD2) {
  const double rho = 0.6, candela = 40.0, exposure = 0.5;
  const glm::dvec3 light(0.3, 2.0, -0.2);
  const Scene s = lit_floor(static_cast<float>(rho), point_light(glm::vec3(light), static_cast<float>(candela)));
  expect_floor(s, closed_form_settings(static_cast<float>(exposure)), [&](const glm::dvec3& p) {
    const glm::dvec3 to = light - p;
    const double d2 = glm::dot(to, to);
    return exposure * rho / kPi * candela * (to.y / std::sqrt(d2)) / d2;
  });
}

TEST(Photometric, ASunOfELuxShowsExposureTimesRhoOverPiECos) {
  const double rho = 0.8, lux = 3.0, exposure = 1.1;
  SceneLight sun;
  sun.name = "sun";
  sun.type = LightType::Directional;
  sun.intensity = static_cast<float>(lux);
  sun.direction = glm::normalize(glm::vec3(-0.3f, -1.0f, -0.2f));
  const Scene s = lit_floor(static_cast<float>(rho), sun);
  const double cos_theta = -static_cast<double>(sun.direction.y);
  expect_floor(s, closed_form_settings(static_cast<float>(exposure)),
               [&](const glm::dvec3&) { return exposure * rho / kPi * lux * cos_theta; });
}

// The reference ray tracer takes the same units: its radiance at a floor point is the closed form
// (float image and hit: 2e-5).
TEST(Photometric, TheReferenceFollowsTheSameUnits) {
  const double rho = 0.5, candela = 12.0, exposure = 1.3;
  const glm::dvec3 light(0.3, 2.0, -0.2);
  const Scene s = lit_floor(static_cast<float>(rho), point_light(glm::vec3(light), static_cast<float>(candela)));
  RenderSettings st;
  st.exposure = static_cast<float>(exposure);
  st.indirect = IndirectTerm::None;
  const ReferenceTracer tracer(s, st, 64, 48);
  int checked = 0;
  for (int y = 0; y < 48; y += 3)
    for (int x = 0; x < 64; x += 3) {
      const ReferenceRay ray = tracer.camera_ray(x + 0.5, y + 0.5);
      if (!(ray.direction.y < 0.0)) continue;
      const glm::dvec3 p = ray.origin + (-ray.origin.y / ray.direction.y) * ray.direction;
      const glm::dvec3 to = light - p;
      const double d2 = glm::dot(to, to);
      EXPECT_NEAR(tracer.radiance(ray, 0).x, exposure * rho / kPi * candela * (to.y / std::sqrt(d2)) / d2, 2e-5);
      ++checked;
    }
  EXPECT_GT(checked, 100);
}

// ---- the exposure meter ---------------------------------------------------------------------

Scene bundled(const std::string& name) { return load_gltf((test::scene_data_dir() / (name + ".gltf")).string()); }
Scene plain(const std::string& name) {
  return load_gltf((test::scene_data_dir() / "plain" / (name + ".gltf")).string());
}

// The lights' intensities times k give the exposure over k, and so the same picture (the products
// exposure x intensity agree to float rounding).
TEST(ExposureMeter, LightsTimesKGiveTheExposureOverK) {
  const Scene scene = plain("mirror-room");
  Scene brighter = scene;
  for (SceneLight& l : brighter.lights) l.intensity *= 8.0f;
  const Rendered a = render(scene, {}, 128, 72), b = render(brighter, {}, 128, 72);
  EXPECT_NEAR(b.result.prepared.exposure * 8.0 / a.result.prepared.exposure, 1.0, 1e-5);
  size_t off = 0;
  for (size_t i = 0; i < a.rgba8.size(); ++i) off += std::abs(a.rgba8[i] - b.rgba8[i]) > 1 ? 1 : 0;
  EXPECT_LT(off, a.rgba8.size() / 1000) << "the pictures differ beyond rounding";
}

// Auto raises the exposure of a dim scene and lowers that of a bright one; both show their
// metered quantile at the target.
TEST(ExposureMeter, RaisesAsWellAsLowers) {
  const glm::vec3 bulb(0.3f, 2.0f, -0.2f);
  const Rendered dim = render(lit_floor(0.6f, point_light(bulb, 0.05f)), {}, 96, 72);
  const Rendered bright = render(lit_floor(0.6f, point_light(bulb, 5000.0f)), {}, 96, 72);
  EXPECT_GT(dim.result.prepared.exposure, 10.0f);
  EXPECT_LT(bright.result.prepared.exposure, 0.1f);
  for (const Rendered* r : {&dim, &bright}) {
    const ExposureMeter& m = r->result.prepared.meter;
    EXPECT_TRUE(m.metered);
    EXPECT_GT(m.lit, m.covered / 2);
    EXPECT_NEAR(m.value_p99, kMeterTarget, 1e-6);
  }
  EXPECT_NEAR(dim.result.prepared.exposure * 0.05, bright.result.prepared.exposure * 5000.0,
              1e-4 * dim.result.prepared.exposure * 0.05);
}

// One exposure for a scene and camera whatever the technique settings and the hardware, and the
// reference traces at the frame's exposure.
TEST(ExposureMeter, OneExposureForEveryTechniqueSettingTheHardwareAndTheReference) {
  const Scene scene = bundled("shadows");
  const int w = 128, h = 96;
  const Rendered base = render(scene, {}, w, h);
  const float e = base.result.prepared.exposure;
  EXPECT_TRUE(base.result.prepared.meter.metered);
  std::vector<RenderSettings> variants(5);
  variants[0].shadows.enabled = false;
  variants[1].indirect = IndirectTerm::None;
  variants[2].specular.depth = 1;
  variants[3].per_pixel = PerPixelLighting::On;
  variants[4].method = TransparencyMethod::Wboit;
  variants[4].method_set = true;
  for (const RenderSettings& v : variants) EXPECT_EQ(frame_exposure(scene, v, w, h), e);
  EXPECT_EQ(render(scene, {}, w, h, 16, 2).result.prepared.exposure, e);
  EXPECT_EQ(ReferenceTracer(scene, RenderSettings{}, w, h).model().exposure, e);
  RenderSettings fixed;
  fixed.exposure = 0.5f;
  EXPECT_EQ(ReferenceTracer(scene, fixed, w, h).model().exposure, 0.5f);
  EXPECT_FALSE(render(scene, fixed, w, h).result.prepared.meter.metered);
}

// The meter's bits on every instruction set this machine offers (the pipeline's dispatch forced):
// the same exposure and the same measurement.
TEST(ExposureMeter, SameBitsOnEverySimdTarget) {
  const Scene scene = plain("no-lights-no-camera");  // textured: both preview passes
  Scene prepared;
  ScenePreparation prep;
  ASSERT_TRUE(prepare_scene(scene, {}, 160, 90, prepared, prep));  // the default rig
  ExposureMeter first;
  const float e = frame_exposure(prepared, {}, 160, 90, &first);
  ASSERT_GT(first.lit, 0u);
  for (int64_t target : simd::available_targets()) {
    simd::force_targets(target);
    ExposureMeter m;
    EXPECT_EQ(frame_exposure(prepared, {}, 160, 90, &m), e) << simd::target_name_of(target);
    EXPECT_EQ(m.lit, first.lit);
    EXPECT_EQ(m.luminance_p99, first.luminance_p99);
  }
  simd::force_targets(0);
}

// A scene lit in candela (or by the default rig) at its auto exposure: over the pixels that show
// the scene (not the background), the mean luminance (Rec. 709 of the 8-bit values) and its 99th
// percentile in a range that is neither dark nor saturated, and few pixels with a clipped channel.
struct Exposed {
  double mean = 0.0, p99 = 0.0, clipped = 0.0;
};
Exposed exposed(const Scene& scene, const RenderSettings& s = {}) {
  const int w = 160, h = 90;
  const Rendered r = render(scene, s, w, h);
  std::vector<double> lum;
  size_t clipped = 0;
  for (size_t i = 0; i < static_cast<size_t>(w) * h; ++i) {
    const glm::vec3 c = r.rgb(i);
    if (glm::length(c - glm::vec3(kBackground)) < 0.02f) continue;
    lum.push_back(0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b);
    clipped += std::max({c.r, c.g, c.b}) >= 1.0f ? 1 : 0;
  }
  EXPECT_GT(lum.size(), static_cast<size_t>(w) * h / 10);
  Exposed out;
  for (double l : lum) out.mean += l;
  out.mean /= static_cast<double>(lum.size());
  std::sort(lum.begin(), lum.end());
  out.p99 = lum[lum.size() * 99 / 100];
  out.clipped = static_cast<double>(clipped) / static_cast<double>(lum.size());
  return out;
}

void expect_well_exposed(const std::string& name, const Exposed& e) {
  EXPECT_GT(e.mean, 0.15) << name << ": too dark";
  EXPECT_LT(e.mean, 0.6) << name << ": too bright";
  EXPECT_GT(e.p99, 0.5) << name << ": the brightest are dim";
  EXPECT_LT(e.p99, 0.98) << name << ": the 99th percentile is saturated";
  EXPECT_LT(e.clipped, 0.03) << name << ": clipped";
}

TEST(ExposureMeter, PlainScenesLitInCandelaAreNeitherBlackNorSaturated) {
  for (const char* name : {"mirror-room", "no-lights-no-camera", "two-cameras", "glass-slab"})
    expect_well_exposed(name, exposed(plain(name)));
}

// shadows: 44% of its pixels clipped at the lights' GL meaning and exposure 1 (issue 23).
TEST(ExposureMeter, TheBundledShadowsSceneIsNeitherBlackNorSaturated) {
  expect_well_exposed("shadows", exposed(bundled("shadows")));
}

// ---- the camera's aspectRatio ---------------------------------------------------------------

TEST(CameraAspect, TheImageSizeFollowsTheFileCamerasAspectRatio) {
  const Scene two = plain("two-cameras");  // both cameras 16:9
  ASSERT_EQ(two.cameras.size(), 2u);
  ASSERT_NEAR(two.cameras[1].aspect, 16.0 / 9.0, 1e-5);
  ImageSize s = camera_image_size(two, 0, 512, 512, false, false);
  EXPECT_EQ(s.width, 512);
  EXPECT_EQ(s.height, 288);
  EXPECT_TRUE(s.note.empty());
  s = camera_image_size(two, 1, 640, 512, true, false);
  EXPECT_EQ(s.width, 640);
  EXPECT_EQ(s.height, 360);
  s = camera_image_size(two, 0, 512, 360, false, true);
  EXPECT_EQ(s.width, 640);
  EXPECT_EQ(s.height, 360);
  s = camera_image_size(two, 0, 640, 360, true, true);
  EXPECT_EQ(s.width, 640);
  EXPECT_TRUE(s.note.empty());
  s = camera_image_size(two, 0, 512, 512, true, true);
  EXPECT_EQ(s.height, 512);
  EXPECT_NE(s.note.find("aspectRatio 1.778"), std::string::npos) << s.note;
  EXPECT_NE(s.note.find("512x512"), std::string::npos) << s.note;
  // No camera (the framing camera), or a camera without an aspect ratio: the size as given.
  s = camera_image_size(plain("no-lights-no-camera"), 0, 512, 512, false, false);
  EXPECT_EQ(s.height, 512);
  Scene none = two;
  none.cameras[0].aspect = 0.0f;
  EXPECT_EQ(camera_image_size(none, 0, 300, 200, false, false).height, 200);
  none.cameras[0].perspective = false;
  none.cameras[0].aspect = 2.0f;
  EXPECT_EQ(camera_image_size(none, 0, 300, 200, false, false).height, 200);
}

}  // namespace
}  // namespace onyx
