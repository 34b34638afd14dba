// Filtered shadows (shadows.filtered, docs/shadows.md "Filtered shadows"): a white floor under a
// point light with a pane between. A red alphaMode BLEND pane (alpha 0.5) passes (1 - alpha) +
// alpha x base colour = (1, 0.5, 0.5) of the light, a thin transmissive pane (no volume) its
// transmittance times its base colour; with shadows.filtered=off a BLEND pane casts nothing; the
// reference ray tracer follows the same rule. The floor point looked at lies in the pane's shadow
// but the camera does not see it through the pane, so its colour is the light that reached it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "bench/reference/reference.hpp"
#include "scenes/conventions.hpp"
#include "techniques/frame/scene_render.hpp"
#include "tests/support/reference_rgb.hpp"

namespace onyx {
namespace {

constexpr int kW = 96, kH = 96;
const glm::vec3 kLight(-2.0f, 4.0f, 0.0f);
// From kLight over the pane's centre (0, 1.5, 0): the shadow's centre is at x = 1.2 on the floor,
// its half width 1.28. The camera above (0, 7, 0) sees the pane over |x| < 1.02: x = 1.9 is in
// the shadow and seen directly.
const glm::vec3 kShadowed(1.9f, 0.0f, 0.0f);

SceneMesh quad(const std::string& name, glm::vec3 centre, float half, bool facing_down, int material) {
  SceneMesh m;
  m.name = name;
  m.source = name;
  m.positions = {centre + glm::vec3(-half, 0, half), centre + glm::vec3(half, 0, half),
                 centre + glm::vec3(half, 0, -half), centre + glm::vec3(-half, 0, -half)};
  const glm::vec3 n(0.0f, facing_down ? -1.0f : 1.0f, 0.0f);
  m.normals.assign(4, n);
  m.indices = facing_down ? std::vector<uint32_t>{0, 2, 1, 0, 3, 2} : std::vector<uint32_t>{0, 1, 2, 0, 2, 3};
  m.material = material;
  return m;
}

// A point light of `intensity` cd at `position`, the camera looking straight down from 7 m, and
// the scene finalized.
void light_and_camera(Scene& s, const glm::vec3& position, float intensity) {
  SceneLight l;
  l.name = "light";
  l.position = position;
  l.intensity = intensity;
  s.lights.push_back(l);
  SceneCamera c;
  c.name = "camera";
  c.yfov = glm::radians(60.0f);
  c.znear = 0.1f;
  c.zfar = 100.0f;
  c.world = glm::inverse(glm::lookAt(glm::vec3(0.0f, 7.0f, 0.01f), glm::vec3(0.0f), glm::vec3(0, 0, -1)));
  s.cameras.push_back(c);
  finalize(s);
}

// The floor, and (unless `pane` is null) the pane at height 1.5 facing down, away from the light:
// an open mesh shadows and passes light from either side.
Scene floor_scene(const SceneMaterial* pane) {
  Scene s;
  SceneMaterial white;
  white.name = "white";
  white.metallic = 0.0f;
  white.roughness = 1.0f;
  s.materials.push_back(white);
  s.meshes.push_back(quad("floor", glm::vec3(0.0f), 4.0f, false, 0));
  if (pane) {
    s.materials.push_back(*pane);
    s.meshes.push_back(quad("pane", glm::vec3(0.0f, 1.5f, 0.0f), 0.8f, true, 1));
  }
  light_and_camera(s, kLight, 25.0f);
  return s;
}

SceneMaterial red_blend() {
  SceneMaterial m;
  m.name = "red tint";
  m.base_color = {1.0f, 0.0f, 0.0f, 0.5f};
  m.metallic = 0.0f;
  m.roughness = 1.0f;
  m.alpha_mode = AlphaMode::Blend;
  return m;
}

// Per pixel lighting (the reference lights per pixel), no ambient (the floor's colour is the
// light alone), a fixed exposure.
RenderSettings settings(bool filtered) {
  RenderSettings s;
  s.per_pixel = PerPixelLighting::On;
  s.indirect = IndirectTerm::None;
  s.exposure = 1.0f;
  s.filtered_shadows = filtered;
  return s;
}

// The colour of the pixel over world point p, the mean of its 3 x 3 neighbourhood.
glm::dvec3 at(const Scene& scene, const std::vector<glm::vec3>& img, glm::vec3 p) {
  const CameraMatrices cm = scene_camera(scene, kW, kH);
  const glm::vec4 c = cm.projection * cm.view * glm::vec4(p, 1.0f);
  const int x = static_cast<int>((c.x / c.w + 1.0f) * 0.5f * kW), y = static_cast<int>((c.y / c.w + 1.0f) * 0.5f * kH);
  glm::dvec3 sum(0.0);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) sum += glm::dvec3(img[static_cast<size_t>((y + dy) * kW + x + dx)]);
  return sum / 9.0;
}

std::vector<glm::vec3> frame(const Scene& scene, const RenderSettings& s) {
  HardwareConfig hw;
  hw.width = kW;
  hw.height = kH;
  hw.threads = 1;
  Context ctx(fit_hardware(hw, frame_requirements(scene, s, kW, kH), {"width", "height", "threads"}));
  render_scene(ctx, scene, s);
  const ColorImage img = ctx.read_color(0);
  EXPECT_EQ(img.format, ColorFormat::RGBA8);
  std::vector<glm::vec3> out;
  for (size_t i = 0; i < static_cast<size_t>(kW) * kH; ++i)
    out.emplace_back(img.rgba8[4 * i] / 255.0f, img.rgba8[4 * i + 1] / 255.0f, img.rgba8[4 * i + 2] / 255.0f);
  return out;
}

std::vector<glm::vec3> reference(const Scene& scene, const RenderSettings& s) {
  return test::reference_rgb(scene, s, kW, kH, 1);
}

// Two 8-bit steps: the frame's rounding of the light pass and of the floor's colour.
constexpr double kLsb2 = 2.0 / 255.0;

TEST(FilteredShadows, ABlendPaneCastsARedShadowOfItsFilter) {
  const SceneMaterial pane = red_blend();
  const Scene bare = floor_scene(nullptr), with = floor_scene(&pane);
  const glm::dvec3 lit = at(bare, frame(bare, settings(true)), kShadowed);
  // Unsaturated and well above black, so the factor can be measured.
  ASSERT_GT(lit.g, 0.1);
  ASSERT_LT(lit.r, 0.95);
  const glm::dvec3 shadowed = at(with, frame(with, settings(true)), kShadowed);
  const glm::dvec3 filter = blend_filter(pane);
  ASSERT_EQ(filter, glm::dvec3(1.0, 0.5, 0.5));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(shadowed[c], filter[c] * lit[c], kLsb2) << "channel " << c;
  // Red-tinted: R exceeds G and B by (1 - 0.5) of the light, less the rounding.
  EXPECT_GT(shadowed.r - shadowed.g, 0.5 * lit.g - kLsb2);
  EXPECT_GT(shadowed.r - shadowed.b, 0.5 * lit.b - kLsb2);
  // Outside the shadow (mirrored across the light's foot, x = -5.9 is off the floor: take z).
  const glm::vec3 outside(1.9f, 0.0f, 2.0f);
  EXPECT_EQ(at(with, frame(with, settings(true)), outside), at(bare, frame(bare, settings(true)), outside));
}

TEST(FilteredShadows, OffABlendPaneCastsNoShadow) {
  const SceneMaterial pane = red_blend();
  const Scene bare = floor_scene(nullptr), with = floor_scene(&pane);
  EXPECT_EQ(at(with, frame(with, settings(false)), kShadowed), at(bare, frame(bare, settings(false)), kShadowed));
}

// A thin transmissive pane (KHR_materials_transmission, no volume: refractive with ior 1 by the
// standard materials) passes its transmittance times its base colour.
TEST(FilteredShadows, AThinTransmissivePaneFiltersByItsBaseColour) {
  SceneMaterial pane;
  pane.name = "thin glass";
  pane.base_color = {1.0f, 0.5f, 0.25f, 1.0f};
  pane.metallic = 0.0f;
  pane.roughness = 0.0f;
  pane.transmission = 0.8f;
  const Scene bare = floor_scene(nullptr), with = floor_scene(&pane);
  const glm::dvec3 lit = at(bare, frame(bare, settings(true)), kShadowed);
  const std::vector<glm::vec3> img = frame(with, settings(true));
  const glm::dvec3 shadowed = at(with, img, kShadowed);
  const glm::dvec3 filter = 0.8 * glm::dvec3(1.0, 0.5, 0.25);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(shadowed[c], filter[c] * lit[c], kLsb2) << "channel " << c;
  // Off: the previous, untinted transmittance.
  const glm::dvec3 untinted = at(with, frame(with, settings(false)), kShadowed);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(untinted[c], 0.8 * lit[c], kLsb2) << "channel " << c;
}

// The reference follows shadows.filtered (reference.blend_shadows=auto) with the same rule: in
// the shadow region the two agree within 3 8-bit steps (the reference does not round), and off
// both leave the floor unshadowed.
TEST(FilteredShadows, TheReferenceAgreesInTheShadow) {
  const SceneMaterial pane = red_blend();
  const Scene with = floor_scene(&pane);
  for (bool filtered : {true, false}) {
    const RenderSettings s = settings(filtered);
    const std::vector<glm::vec3> f = frame(with, s), r = reference(with, s);
    for (const glm::vec3 p : {kShadowed, glm::vec3(1.6f, 0.0f, 0.5f), glm::vec3(2.2f, 0.0f, -0.6f)}) {
      const glm::dvec3 a = at(with, f, p), b = at(with, r, p);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(a[c], b[c], 3.0 / 255.0) << "filtered " << filtered << " at x " << p.x << " channel " << c;
    }
  }
}

// Two overlapping panes (light_volumes.overlaps): a red one (alpha 0.5) at height 1.5 and a blue
// one (alpha 0.5) at height 1.0 whose shadow lies inside the red one's around x = 1.9: there the
// light passes both, (1, 0.5, 0.5) x (0.5, 0.5, 1) = (0.5, 0.25, 0.5) of it, as the reference gives
// it; where it passes the red pane alone, (1, 0.5, 0.5). The blue pane's shadow on the floor is
// x in [0.67, 2.27], |z| < 0.8; the camera sees the pane over x in [0, 1.4], |z| < 0.7.
Scene two_pane_scene() {
  const SceneMaterial red = red_blend();
  Scene s = floor_scene(&red);
  SceneMaterial blue = red;
  blue.name = "blue tint";
  blue.base_color = {0.0f, 0.0f, 1.0f, 0.5f};
  s.materials.push_back(blue);
  s.meshes.push_back(quad("blue pane", glm::vec3(0.6f, 1.0f, 0.0f), 0.6f, true, 2));
  finalize(s);
  return s;
}

TEST(FilteredShadows, TwoOverlappingPanesPassTheProductOfTheirFilters) {
  const Scene bare = floor_scene(nullptr), with = two_pane_scene();
  const std::vector<glm::vec3> unshadowed = frame(bare, settings(true));
  const glm::dvec3 product = blend_filter(with.materials[1]) * blend_filter(with.materials[2]);
  ASSERT_EQ(product, glm::dvec3(0.5, 0.25, 0.5));
  const std::vector<glm::vec3> img = frame(with, settings(true)), ref = reference(with, settings(true));
  for (const glm::vec3 p : {kShadowed, glm::vec3(2.1f, 0.0f, 0.4f), glm::vec3(1.6f, 0.0f, -0.3f)}) {
    const glm::dvec3 lit = at(bare, unshadowed, p), got = at(with, img, p), want = at(with, ref, p);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(got[c], product[c] * lit[c], kLsb2) << "x " << p.x << " z " << p.z << " channel " << c;
      EXPECT_NEAR(got[c], want[c], 3.0 / 255.0) << "x " << p.x << " z " << p.z << " channel " << c;
    }
  }
  // Behind the red pane alone (|z| > 0.8): its filter only.
  const glm::vec3 red_only(1.9f, 0.0f, 1.05f);
  const glm::dvec3 lit_red = at(bare, unshadowed, red_only), got = at(with, img, red_only);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], blend_filter(with.materials[1])[c] * lit_red[c], kLsb2);
  // Without the light through both, each pane's light is shadowed by the other pane: dark there.
  RenderSettings single = settings(true);
  single.overlaps = 1;
  const glm::dvec3 lit = at(bare, unshadowed, kShadowed), dark = at(with, frame(with, single), kShadowed);
  for (int c = 0; c < 3; ++c) EXPECT_LT(dark[c], 0.5 * product[c] * lit[c]) << "channel " << c;
}

// A textured BLEND pane (alpha 0.5, white factors) filters by its texels: a 1 x 2 texture, red in
// row 0 (v = 0, the pane's +z edge) and blue in row 1, gives (1, 0.5, 0.5) of the light in the
// shadow's +z part and (0.5, 0.5, 1) in its -z part (the floor's z is the pane's times 1.6), as
// the reference gives them; with light_volumes.filter=off the factors' filter, white: no shadow.
TEST(FilteredShadows, ATexturedPaneFiltersByItsTexels) {
  SceneMaterial pane = red_blend();
  pane.name = "two colours";
  pane.base_color = {1.0f, 1.0f, 1.0f, 0.5f};
  pane.base_color_texture = 0;
  Scene with = floor_scene(&pane);
  Texture tex;
  tex.width = 1;
  tex.height = 2;
  tex.texels = {0xFF0000FFu, 0xFFFF0000u};  // RGBA8, byte 0 = R: red, then blue
  with.textures.push_back(tex);
  with.meshes[1].texcoords = {{0, 0, 0, 1}, {1, 0, 0, 1}, {1, 1, 0, 1}, {0, 1, 0, 1}};  // quad(): v grows towards -z
  finalize(with);
  ASSERT_EQ(with.filter_textures.size(), 2u);
  ASSERT_EQ(with.filter_textures[1].texels, (std::vector<uint32_t>{0xFF8080FFu, 0xFFFF8080u}));
  const Scene bare = floor_scene(nullptr);
  const std::vector<glm::vec3> unshadowed = frame(bare, settings(true)), img = frame(with, settings(true)),
                               ref = reference(with, settings(true));
  const glm::vec3 red_part(1.9f, 0.0f, 0.9f), blue_part(1.9f, 0.0f, -0.9f);
  for (const auto& [p, filter] :
       {std::pair{red_part, glm::dvec3(1.0, 0.5, 0.5)}, std::pair{blue_part, glm::dvec3(0.5, 0.5, 1.0)}}) {
    const glm::dvec3 lit = at(bare, unshadowed, p), got = at(with, img, p), want = at(with, ref, p);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(got[c], filter[c] * lit[c], kLsb2) << "z " << p.z << " channel " << c;
      EXPECT_NEAR(got[c], want[c], 3.0 / 255.0) << "z " << p.z << " channel " << c;
    }
  }
  EXPECT_GT(at(with, img, red_part).r - at(with, img, red_part).b, 0.25 * at(bare, unshadowed, red_part).r);
  EXPECT_GT(at(with, img, blue_part).b - at(with, img, blue_part).r, 0.25 * at(bare, unshadowed, blue_part).b);
  RenderSettings factors = settings(true);
  factors.light_filter = false;
  const std::vector<glm::vec3> plain = frame(with, factors);
  for (const glm::vec3 p : {red_part, blue_part}) {
    const glm::dvec3 lit = at(bare, unshadowed, p), got = at(with, plain, p);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], lit[c], kLsb2) << "z " << p.z << " channel " << c;
  }
}

// A perfect mirror quad (extras.onyx's kind, reflectance 1) with the given corners and normal.
void add_mirror(Scene& s, const std::vector<glm::vec3>& corners, const glm::vec3& normal) {
  SceneMaterial mm;
  mm.name = "mirror";
  mm.base_color = {0.9f, 0.9f, 0.9f, 1.0f};
  mm.metallic = 1.0f;
  mm.roughness = 0.0f;
  mm.specular = SpecularKind::Mirror;
  mm.specular_given = true;
  mm.reflectance = 1.0f;
  s.materials.push_back(mm);
  SceneMesh m;
  m.name = "mirror";
  m.source = "mirror";
  m.positions = corners;
  m.normals.assign(corners.size(), normal);
  m.indices = {0, 1, 2, 0, 2, 3};
  m.material = static_cast<int>(s.materials.size()) - 1;
  s.meshes.push_back(m);
}

// The red pane's shadow seen in a mirror (a specular image, level 1): a mirror in z = -3 facing
// +z, from y = 2.5 to 3.5 (its reflected light reaches the floor only beyond z = 2, away from the
// shadow); the camera at (1.9, 6.5, 2) sees the floor point (1.9, 0, 0.8), in the pane's shadow,
// at the mirror image of it, (1.9, 0, -6.8), its reflected ray passing beside the pane. There the
// light through the pane is red as the reference gives it; with shadows.filtered=off the pane
// casts nothing in the image (the old frame), as the reference's off does.
Scene mirror_scene(bool pane_too) {
  const SceneMaterial red = red_blend();
  Scene s = floor_scene(pane_too ? &red : nullptr);
  add_mirror(s, {{-2.0f, 2.5f, -3.0f}, {4.0f, 2.5f, -3.0f}, {4.0f, 3.5f, -3.0f}, {-2.0f, 3.5f, -3.0f}},
             {0.0f, 0.0f, 1.0f});
  s.cameras[0].world =
      glm::inverse(glm::lookAt(glm::vec3(1.9f, 6.5f, 2.0f), glm::vec3(1.9f, 2.8f, -3.0f), glm::vec3(0, 1, 0)));
  finalize(s);
  return s;
}

TEST(FilteredShadows, APanesShadowSeenInAMirrorIsFiltered) {
  const Scene with = mirror_scene(true), bare = mirror_scene(false);
  const glm::vec3 seen(1.9f, 0.0f, -6.8f);  // (1.9, 0, 0.8) in the mirror
  const glm::dvec3 lit = at(bare, frame(bare, settings(true)), seen);
  ASSERT_GT(lit.g, 0.1);
  ASSERT_LT(lit.r, 0.95);
  const glm::dvec3 got = at(with, frame(with, settings(true)), seen),
                   want = at(with, reference(with, settings(true)), seen);
  const glm::dvec3 filter = blend_filter(with.materials[1]);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(got[c], want[c], 3.0 / 255.0) << "channel " << c;
    EXPECT_NEAR(got[c], filter[c] * lit[c], 3.0 / 255.0) << "channel " << c;
  }
  EXPECT_GT(got.r - got.g, 0.4 * lit.g);
  const glm::dvec3 off = at(with, frame(with, settings(false)), seen);
  const glm::dvec3 off_ref = at(with, reference(with, settings(false)), seen);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(off[c], at(bare, frame(bare, settings(false)), seen)[c], 1.0 / 255.0) << "channel " << c;
    EXPECT_NEAR(off[c], off_ref[c], 3.0 / 255.0) << "channel " << c;
  }
}

// A mirror's light through a pane (mirror_through_panes): a light at (0, 3, 0), a mirror in x = 2
// facing -x (y 0.5 .. 2.5, |z| < 1), whose light reaches the floor at x < 1.6, and the red pane at
// height 1 over x in [0.1, 0.9]. The mirror's light that crosses the pane after the bounce falls on
// x in [-1.85, -0.65], |z| < 0.6, beside the pane's own shadow (x in [0.15, 1.35]): there the floor
// gets the direct light and the mirror's light times (1, 0.5, 0.5), as in the reference.
Scene mirror_light_scene(bool pane_too) {
  Scene s;
  SceneMaterial white;
  white.name = "white";
  white.metallic = 0.0f;
  white.roughness = 1.0f;
  s.materials.push_back(white);
  s.meshes.push_back(quad("floor", glm::vec3(0.0f), 4.0f, false, 0));
  add_mirror(s, {{2.0f, 0.5f, -1.0f}, {2.0f, 0.5f, 1.0f}, {2.0f, 2.5f, 1.0f}, {2.0f, 2.5f, -1.0f}},
             {-1.0f, 0.0f, 0.0f});
  if (pane_too) {
    s.materials.push_back(red_blend());
    s.meshes.push_back(quad("pane", glm::vec3(0.5f, 1.0f, 0.0f), 0.4f, true, 2));
  }
  light_and_camera(s, glm::vec3(0.0f, 3.0f, 0.0f), 12.0f);
  return s;
}

TEST(FilteredShadows, AMirrorsLightThroughAPaneIsFiltered) {
  const Scene with = mirror_light_scene(true), bare = mirror_light_scene(false);
  const glm::vec3 p(-1.25f, 0.0f, 0.0f);
  const glm::dvec3 lit = at(bare, frame(bare, settings(true)), p);
  ASSERT_LT(lit.r, 0.95);
  const glm::dvec3 got = at(with, frame(with, settings(true)), p), want = at(with, reference(with, settings(true)), p);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 3.0 / 255.0) << "channel " << c;
  // Red passes whole; green and blue lose half of the mirror's light (more than 2 LSB).
  EXPECT_NEAR(got.r, lit.r, kLsb2);
  EXPECT_LT(got.g, lit.g - kLsb2);
  EXPECT_LT(got.b, lit.b - kLsb2);
}

}  // namespace
}  // namespace onyx
