// Plain glTF as users bring it (issue 23), on the plain-glTF corpus (scenes/data/plain, written
// the way Blender's exporter writes files: no extras): standard materials become the
// dissertation's techniques and agree with the reference ray tracer, which follows the same rules;
// a thin pane does not bend what is behind it and a glass slab does; a scene without lights or
// camera is framed whole and neither black nor saturated; lines and points are drawn; the
// hardware is what the frame needs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "bench/reference/reference.hpp"
#include "framebuffer/error.hpp"
#include "scenes/conventions.hpp"
#include "scenes/gltf_loader.hpp"
#include "scenes/standard_materials.hpp"
#include "techniques/frame/scene_render.hpp"
#include "tests/support/reference_rgb.hpp"
#include "tests/support/scene_data.hpp"

namespace onyx {
namespace {

constexpr int kW = 128, kH = 96;

Scene plain(const std::string& name) {
  return load_gltf((test::scene_data_dir() / "plain" / (name + ".gltf")).string());
}

HardwareConfig small_hw(const Scene& scene, const RenderSettings& s) {
  HardwareConfig hw;
  hw.width = kW;
  hw.height = kH;
  hw.threads = 1;
  return fit_hardware(hw, frame_requirements(scene, s, kW, kH), {"width", "height", "threads"});
}

struct Frame {
  std::vector<glm::vec3> rgb;  // [0, 1]
  SceneRenderResult result;
};

Frame render_on(const Scene& scene, const RenderSettings& s, const HardwareConfig& hw) {
  Context ctx(hw);
  Frame f;
  f.result = render_scene(ctx, scene, s);
  const ColorImage img = ctx.read_color(0);
  for (size_t i = 0; i < static_cast<size_t>(kW) * kH; ++i) {
    if (img.format == ColorFormat::RGBA8)
      f.rgb.emplace_back(img.rgba8[4 * i] / 255.0f, img.rgba8[4 * i + 1] / 255.0f, img.rgba8[4 * i + 2] / 255.0f);
    else
      f.rgb.push_back(glm::clamp(glm::vec3(img.rgba32f[4 * i], img.rgba32f[4 * i + 1], img.rgba32f[4 * i + 2]),
                                 glm::vec3(0.0f), glm::vec3(1.0f)));
  }
  return f;
}

Frame render(const Scene& scene, const RenderSettings& s = {}) { return render_on(scene, s, small_hw(scene, s)); }

std::vector<glm::vec3> reference(const Scene& scene, const RenderSettings& s = {}) {
  return test::reference_rgb(scene, s, kW, kH, 4);
}

double mean_abs(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) sum += glm::dot(glm::abs(a[i] - b[i]), glm::vec3(1.0f / 3.0f));
  return sum / static_cast<double>(a.size());
}

// Pixels whose largest channel differs by more than 0.1.
double share_differing(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const glm::vec3 d = glm::abs(a[i] - b[i]);
    n += std::max({d.r, d.g, d.b}) > 0.1f ? 1 : 0;
  }
  return static_cast<double>(n) / static_cast<double>(a.size());
}

const MaterialDecision* decision(const SceneRenderResult& r, const std::string& mesh_part) {
  for (const MaterialDecision& d : r.prepared.materials)
    if (d.mesh.find(mesh_part) != std::string::npos) return &d;
  return nullptr;
}

TEST(PlainGltf, StandardMaterialsBecomeTechniques) {
  const Frame f = render(plain("mirror-room"));
  EXPECT_TRUE(f.result.specular_active);
  EXPECT_EQ(f.result.specular_faces, 2u);  // the mirror and the thin pane
  int mirrors = 0, refractive = 0;
  for (const MaterialDecision& d : f.result.prepared.materials) {
    EXPECT_TRUE(d.refused.empty()) << d.mesh << ": " << d.refused;
    mirrors += d.kind == SpecularKind::Mirror;
    refractive += d.kind == SpecularKind::Refractive;
  }
  EXPECT_EQ(mirrors, 1);
  EXPECT_EQ(refractive, 1);
  // specular.auto=off: the file's look only.
  RenderSettings off;
  off.materials.enabled = false;
  EXPECT_FALSE(render(plain("mirror-room"), off).result.specular_active);
}

TEST(PlainGltf, ACurvedMirrorCandidateKeepsItsLookWithTheReason) {
  const Frame f = render(plain("no-lights-no-camera"));
  const MaterialDecision* d = decision(f.result, "Icosphere");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->kind, SpecularKind::None);
  EXPECT_NE(d->refused.find("planar faces"), std::string::npos) << d->refused;
  EXPECT_EQ(f.result.specular_faces, 1u);  // the clear-coated sheet's face alone
}

// KHR_materials_clearcoat: a smooth coat over a rough dielectric is a partially specular face of
// the coat's weight 0.04 x clearcoatFactor, untinted; over a smooth dielectric the two weights
// combine; a rough metal under it is not a mirror; a smooth metal stays one.
TEST(PlainGltf, AClearCoatIsAPartiallySpecularFace) {
  const Frame f = render(plain("no-lights-no-camera"));
  const MaterialDecision* d = decision(f.result, "Sheet");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->kind, SpecularKind::Partial);
  EXPECT_NE(d->rule.find("clear coat 1"), std::string::npos) << d->rule;
  auto applied = [](float metallic, float roughness, float coat, float coat_roughness) {
    Scene scene = plain("no-lights-no-camera");
    int sheet = -1;
    for (const SceneMesh& m : scene.meshes)
      if (m.name.find("Sheet") != std::string::npos) sheet = m.material;
    EXPECT_GE(sheet, 0);
    SceneMaterial& m = scene.materials[static_cast<size_t>(sheet)];
    m.metallic = metallic;
    m.roughness = roughness;
    m.clearcoat = coat;
    m.clearcoat_roughness = coat_roughness;
    apply_standard_materials(scene, StandardMaterialRules{});
    for (const SceneMesh& mesh : scene.meshes)
      if (mesh.name.find("Sheet") != std::string::npos) return scene.materials[static_cast<size_t>(mesh.material)];
    return SceneMaterial{};
  };
  const SceneMaterial coat_only = applied(0.0f, 0.6f, 0.5f, 0.03f);
  EXPECT_EQ(coat_only.specular, SpecularKind::Partial);
  EXPECT_FLOAT_EQ(coat_only.reflectance, 0.02f);
  EXPECT_EQ(coat_only.specular_tint, glm::vec3(1.0f));
  const SceneMaterial both = applied(0.0f, 0.05f, 1.0f, 0.0f);
  EXPECT_FLOAT_EQ(both.reflectance, 0.04f + 0.96f * 0.04f);
  EXPECT_EQ(applied(1.0f, 0.6f, 1.0f, 0.0f).specular, SpecularKind::Partial);  // rough metal, smooth coat
  EXPECT_EQ(applied(1.0f, 0.0f, 1.0f, 0.0f).specular, SpecularKind::Mirror);
  EXPECT_EQ(applied(0.0f, 0.6f, 1.0f, 0.5f).specular, SpecularKind::None);  // a rough coat is not specular
}

// The mirror shows what the mirrored camera sees: onyx agrees with the ray tracer (which reflects
// rays, following the same rules) far better than the same scene without its specular images.
TEST(PlainGltf, TheMirrorAgreesWithTheReference) {
  const Scene scene = plain("mirror-room");
  const std::vector<glm::vec3> ref = reference(scene);
  RenderSettings off;
  off.materials.enabled = false;
  const double with = mean_abs(render(scene).rgb, ref), without = mean_abs(render(scene, off).rgb, ref);
  EXPECT_LT(with, 0.04);
  EXPECT_LT(with, 0.6 * without) << "with " << with << " without " << without;
}

// The blue tint pane is seen in the mirror (blended meshes inside specular images).
TEST(PlainGltf, BlendedMeshesAppearInsideSpecularImages) {
  const Scene scene = plain("mirror-room");
  const std::vector<glm::vec3> ref = reference(scene);
  RenderSettings none;
  none.blended_in_images = false;
  const Frame with = render(scene), without = render(scene, none);
  const double changed = share_differing(with.rgb, without.rgb);
  EXPECT_GT(changed, 0.002) << "the pane is not in the mirror";
  EXPECT_LT(changed, 0.1);
  EXPECT_LT(mean_abs(with.rgb, ref), mean_abs(without.rgb, ref));
}

// Two blended panes crossing each other, seen in the mirror: the chosen transparency method
// composites them fragment by fragment inside the mirror's image, as at level 0 (issue 23,
// item 7); the mesh-level sort, the fallback (forced here by pinning two Z buffers, which leave
// no room for the opaque depth's copy), lays one pane wholly over the other. Where the two
// differ the method is the nearer to the reference.
TEST(PlainGltf, TheTransparencyMethodCompositesInsideSpecularImages) {
  Scene scene = plain("mirror-room");
  const SceneMesh* blue = nullptr;
  for (const SceneMesh& m : scene.meshes) {
    const SceneMaterial& sm = scene.materials[static_cast<size_t>(m.material)];
    if (sm.alpha_mode == AlphaMode::Blend && sm.base_color.b > sm.base_color.r) blue = &m;
  }
  ASSERT_NE(blue, nullptr);
  SceneMesh cross = *blue;
  cross.name = "crossing pane";
  SceneMaterial yellow = scene.materials[static_cast<size_t>(blue->material)];
  yellow.name = "yellow tint";
  yellow.base_color = {0.9f, 0.8f, 0.1f, 0.5f};
  cross.material = static_cast<int>(scene.materials.size());
  scene.materials.push_back(yellow);
  const glm::vec3 c = 0.5f * (blue->bounds_min + blue->bounds_max);
  cross.world = glm::translate(glm::mat4(1.0f), c) * glm::rotate(glm::mat4(1.0f), 0.5f, glm::vec3(0, 1, 0)) *
                glm::translate(glm::mat4(1.0f), -c) * blue->world;
  scene.meshes.push_back(std::move(cross));
  finalize(scene);

  RenderSettings s;
  s.exposure = 1.0f;
  s.shadows.enabled = false;  // the panes' shadows are another test's
  const Frame method = render(scene, s);
  EXPECT_GT(method.result.blended_in_images.by_method, 0);
  EXPECT_EQ(method.result.blended_in_images.by_sort, 0);

  HardwareConfig pinned;
  pinned.width = kW;
  pinned.height = kH;
  pinned.threads = 1;
  pinned.depth_buffers = 2;
  pinned = fit_hardware(pinned, frame_requirements(scene, s, kW, kH), {"width", "height", "threads", "depth_buffers"});
  Context ctx(pinned);
  Frame sorted;
  sorted.result = render_scene(ctx, scene, s);
  const ColorImage img = ctx.read_color(0);
  for (size_t i = 0; i < static_cast<size_t>(kW) * kH; ++i)
    sorted.rgb.emplace_back(img.rgba8[4 * i] / 255.0f, img.rgba8[4 * i + 1] / 255.0f, img.rgba8[4 * i + 2] / 255.0f);
  EXPECT_GT(sorted.result.blended_in_images.by_sort, 0);
  EXPECT_NE(sorted.result.blended_in_images.sort_reason.find("Z buffer"), std::string::npos)
      << sorted.result.blended_in_images.sort_reason;

  const double changed = share_differing(method.rgb, sorted.rgb);
  EXPECT_GT(changed, 0.001) << "the crossing is not in the mirror";  // 30 pixels of 12,288 measured
  const std::vector<glm::vec3> ref = reference(scene, s);
  double e_method = 0.0, e_sorted = 0.0;
  for (size_t i = 0; i < ref.size(); ++i) {
    const glm::vec3 d = glm::abs(method.rgb[i] - sorted.rgb[i]);
    if (std::max({d.r, d.g, d.b}) <= 0.05f) continue;
    e_method += glm::dot(glm::abs(method.rgb[i] - ref[i]), glm::vec3(1.0f / 3.0f));
    e_sorted += glm::dot(glm::abs(sorted.rgb[i] - ref[i]), glm::vec3(1.0f / 3.0f));
  }
  EXPECT_LT(e_method, 0.5 * e_sorted) << "method " << e_method << " sorted " << e_sorted;

  // Every method composites inside the images (the level's area marked, each method's tests
  // asking for it): the exact ones give btf2's picture on the same hardware within the few LSB
  // their 8-bit layers round apart (docs/decisions.md); wboit, approximate, only runs there. (Without
  // the thin pane's reflection, whose image holds the accumulation buffer that btf1, the ftb
  // methods and dual peeling use: there they fall back to the sort, which the first check below
  // would catch.)
  RenderSettings plain_glass = s;
  plain_glass.specular.fresnel = false;
  for (const TransparencyMethod m :
       {TransparencyMethod::Btf1, TransparencyMethod::FtbDz, TransparencyMethod::FtbTz, TransparencyMethod::FtbCopy,
        TransparencyMethod::DualPeel, TransparencyMethod::Wboit, TransparencyMethod::Reference}) {
    RenderSettings sm = plain_glass;
    sm.method = m;
    sm.method_set = true;
    HardwareConfig h = small_hw(scene, sm);
    const HardwareConfig hb = small_hw(scene, plain_glass);  // btf2's own needs beside the method's
    h.depth_buffers = std::max(h.depth_buffers, hb.depth_buffers);
    h.stencil_bits = std::max(h.stencil_bits, hb.stencil_bits);
    const Frame other = render_on(scene, sm, h), base = render_on(scene, plain_glass, h);
    EXPECT_GT(other.result.blended_in_images.by_method, 0) << to_string(m);
    EXPECT_EQ(other.result.blended_in_images.by_sort, 0) << to_string(m);
    EXPECT_EQ(other.result.blended_in_images.sort_reason, "") << to_string(m);
    if (m == TransparencyMethod::Wboit) continue;
    float worst = 0.0f;
    for (size_t i = 0; i < other.rgb.size(); ++i) {
      const glm::vec3 d = glm::abs(other.rgb[i] - base.rgb[i]);
      worst = std::max({worst, d.r, d.g, d.b});
    }
    EXPECT_LE(worst, 3.0f / 255.0f + 1e-6f) << to_string(m);
  }
}

// Accumulated frames (antialiasing, soft shadows) hold their sum in the one accumulation buffer:
// a transparency method that keeps an image there is refused before drawing, naming both; btf2
// composites inside them, in the specular images too.
TEST(PlainGltf, AMethodThatHoldsTheAccumulationBufferIsRefusedWithAccumulatedFrames) {
  const Scene scene = plain("mirror-room");
  RenderSettings s;
  s.exposure = 1.0f;
  s.aa_samples = 2;
  for (const TransparencyMethod m : {TransparencyMethod::Btf1, TransparencyMethod::FtbTz, TransparencyMethod::FtbCopy,
                                     TransparencyMethod::DualPeel}) {
    RenderSettings sm = s;
    sm.method = m;
    sm.method_set = true;
    try {
      render(scene, sm);
      ADD_FAILURE() << to_string(m) << " was not refused";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("accumulation buffer"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("aa.samples"), std::string::npos) << e.what();
    }
  }
  const Frame f = render(scene, s);
  EXPECT_EQ(f.result.frames, 2);
  EXPECT_GT(f.result.blended_in_images.by_method, 0);
  EXPECT_EQ(f.result.specular.reflections, 0);  // the thin pane's reflection needs the buffer too
  EXPECT_GT(f.result.specular.reflections_skipped, 0);
}

// A thin pane (no KHR_materials_volume) is seen through without bending: the image equals the
// scene without the pane but where its tint and edges are; a slab (a volume) shifts the stripes
// behind it, as the reference does.
TEST(PlainGltf, AThinPaneDoesNotBendAndASlabDoes) {
  auto without_glass = [](Scene s) {
    std::vector<SceneMesh> kept;
    for (SceneMesh& m : s.meshes)
      if (s.materials[static_cast<size_t>(m.material)].transmission == 0.0f) kept.push_back(std::move(m));
    s.meshes = std::move(kept);
    return s;
  };
  RenderSettings unshadowed;  // the glass's light volume is the shadow technique's, not this test's
  unshadowed.shadows.enabled = false;
  const Scene thin = plain("thin-pane"), slab = plain("glass-slab");
  const double thin_change = share_differing(render(thin, unshadowed).rgb, render(without_glass(thin), unshadowed).rgb);
  const double slab_change = share_differing(render(slab, unshadowed).rgb, render(without_glass(slab), unshadowed).rgb);
  EXPECT_LT(thin_change, 0.03) << "the thin pane bends or hides what is behind it";
  EXPECT_GT(slab_change, 0.08) << "the slab does not shift the stripes";
  EXPECT_GT(slab_change, 3.0 * thin_change);
  const std::vector<glm::vec3> ref = reference(slab, unshadowed);
  EXPECT_LT(mean_abs(render(slab, unshadowed).rgb, ref), mean_abs(render(without_glass(slab), unshadowed).rgb, ref));
}

// A thin pane's own Fresnel reflection (specular.fresnel): a second image over its transmission,
// as the reference's reflected ray adds it. The file's ior raised to 4 (F0 = 0.36) to make it
// plain; the pipeline with the reflection is nearer the reference with it than without, and the
// reflection moves the pane's pixels.
TEST(PlainGltf, AThinPaneReflectsItsFresnelShare) {
  Scene scene = plain("thin-pane");
  for (SceneMaterial& m : scene.materials)
    if (m.transmission > 0.0f) m.ior = 4.0f;
  RenderSettings s;
  s.exposure = 1.0f;  // one exposure for both (the meter sees the reflection)
  RenderSettings off = s;
  off.specular.fresnel = false;
  const Frame with = render(scene, s), without = render(scene, off);
  EXPECT_EQ(with.result.specular.reflections, 1);
  EXPECT_EQ(without.result.specular.reflections, 0);
  const double moved = share_differing(with.rgb, without.rgb);
  EXPECT_GT(moved, 0.02) << "the reflection does not show";
  // Where the reflection moved a pixel (the stripes' edges elsewhere are the reference's
  // antialiasing against the pipeline's point samples, alike with and without).
  const std::vector<glm::vec3> ref = reference(scene, s), ref_off = reference(scene, off);
  double e_with = 0.0, e_without = 0.0, e_off = 0.0;
  for (size_t i = 0; i < ref.size(); ++i) {
    const glm::vec3 d = glm::abs(with.rgb[i] - without.rgb[i]);
    if (std::max({d.r, d.g, d.b}) <= 0.05f) continue;
    e_with += glm::dot(glm::abs(with.rgb[i] - ref[i]), glm::vec3(1.0f / 3.0f));
    e_without += glm::dot(glm::abs(without.rgb[i] - ref[i]), glm::vec3(1.0f / 3.0f));
    e_off += glm::dot(glm::abs(without.rgb[i] - ref_off[i]), glm::vec3(1.0f / 3.0f));
  }
  EXPECT_LT(e_with, 0.4 * e_without) << "with " << e_with << " without " << e_without << " off " << e_off;
  EXPECT_LT(e_off, 0.6 * e_without) << "the reference does not follow specular.fresnel=off: " << e_with << " " << e_off;
}

// No lights, no camera: the default rig and the framing; neither black nor saturated.
TEST(PlainGltf, ASceneWithoutLightsOrCameraIsFramedAndLit) {
  const Scene scene = plain("no-lights-no-camera");
  ASSERT_TRUE(scene.lights.empty());
  ASSERT_TRUE(scene.cameras.empty());
  const Frame f = render(scene);
  EXPECT_TRUE(f.result.prepared.default_lights);
  EXPECT_EQ(f.result.lights_used, 2);
  std::vector<float> lum;
  for (const glm::vec3& c : f.rgb)
    if (glm::length(c - glm::vec3(kBackground)) > 0.02f) lum.push_back(0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b);
  ASSERT_GT(lum.size(), f.rgb.size() / 10) << "the scene covers less than a tenth of the image";
  std::sort(lum.begin(), lum.end());
  double mean = 0.0;
  for (float l : lum) mean += l;
  mean /= static_cast<double>(lum.size());
  EXPECT_GT(mean, 0.2);
  EXPECT_LT(mean, 0.8);
  // The 99th percentile may touch white (the metal sphere's highlight), the 95th may not.
  EXPECT_GT(lum[lum.size() * 99 / 100], 0.5f);
  EXPECT_LT(lum[lum.size() * 95 / 100], 0.97f) << "the 95th percentile is saturated";
  // Every vertex inside the view.
  const CameraMatrices cm = scene_camera(scene, kW, kH);
  for (const SceneMesh& m : scene.meshes)
    for (const glm::vec3& p : m.positions) {
      const glm::vec4 c = cm.projection * cm.view * m.world * glm::vec4(p, 1.0f);
      EXPECT_LE(std::abs(c.x), c.w);
      EXPECT_LE(std::abs(c.y), c.w);
    }
}

// A scene lit in candela for a photometric renderer is kept out of saturation by the auto
// exposure (the meter, techniques/frame/exposure.hpp): under 3% of its pixels clip to white, and
// at four times that exposure more than a tenth do.
TEST(PlainGltf, AutoExposureKeepsAPlainSceneOutOfSaturation) {
  auto clipped = [](const Frame& f) {
    size_t n = 0;
    for (const glm::vec3& c : f.rgb) n += std::min({c.r, c.g, c.b}) >= 1.0f ? 1 : 0;
    return static_cast<double>(n) / static_cast<double>(f.rgb.size());
  };
  const Scene scene = plain("mirror-room");
  const Frame f = render(scene);
  EXPECT_TRUE(f.result.prepared.meter.metered);
  EXPECT_LT(clipped(f), 0.03);
  RenderSettings over;
  over.exposure = 4.0f * f.result.prepared.exposure;
  EXPECT_GT(clipped(render(scene, over)), 0.1);
}

TEST(PlainGltf, LinesAndPointsAreDrawn) {
  Scene scene = plain("lines-points");
  ASSERT_EQ(scene.lines.size(), 4u);
  const Frame f = render(scene);
  EXPECT_GT(f.result.line_segments, 0u);
  EXPECT_GT(f.result.points, 0u);
  scene.lines.clear();
  const double drawn = share_differing(f.rgb, render(scene).rgb);
  EXPECT_GT(drawn, 0.01);
}

TEST(PlainGltf, TheCameraIsChosenAndOverridden) {
  const Scene scene = plain("two-cameras");
  RenderSettings second;
  second.camera_index = 1;
  EXPECT_GT(share_differing(render(scene).rgb, render(scene, second).rgb), 0.1);
  RenderSettings third;
  third.camera_index = 2;
  try {
    render(scene, third);
    ADD_FAILURE() << "camera 2 of 2 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("2 cameras"), std::string::npos) << e.what();
  }
  RenderSettings moved;
  moved.camera_position = glm::dvec3(0.0, 6.0, 0.01);
  moved.camera_target = glm::dvec3(0.0);
  EXPECT_GT(share_differing(render(scene).rgb, render(scene, moved).rgb), 0.1);
}

TEST(PlainGltf, WhatIsNotAppliedIsSaid) {
  const Scene scene = plain("animated");
  ASSERT_EQ(scene.warnings.size(), 2u);
  EXPECT_NE(scene.warnings[0].find("morph targets"), std::string::npos);
  EXPECT_NE(scene.warnings[1].find("animation"), std::string::npos);
}

// The hardware is what the frame needs: no blended meshes, no second Z buffer; wboit gets its
// float colour buffers without --hw; a pinned shortfall is refused.
TEST(PlainGltf, TheHardwareFitsTheFrame) {
  const Scene room = plain("mirror-room"), cams = plain("two-cameras");
  const HardwareConfig lean = small_hw(cams, {});
  EXPECT_EQ(lean.depth_buffers, 1);
  EXPECT_EQ(lean.color_buffers, 1);
  EXPECT_EQ(lean.stencil_bits, 8);  // shadows
  EXPECT_EQ(lean.accum_format, AccumFormat::None);
  RenderSettings wboit;
  wboit.method = TransparencyMethod::Wboit;
  wboit.method_set = true;
  const HardwareConfig w = small_hw(room, wboit);
  EXPECT_EQ(w.color_format, ColorFormat::RGBA32F);
  EXPECT_EQ(w.color_buffers, 3);
  EXPECT_TRUE(render(room, wboit).result.transparent_meshes > 0);
  HardwareConfig pinned;
  pinned.width = kW;
  pinned.height = kH;
  pinned.threads = 1;
  pinned.depth_buffers = 1;
  pinned = fit_hardware(pinned, frame_requirements(room, {}, kW, kH), {"width", "height", "threads", "depth_buffers"});
  Context ctx(pinned);
  EXPECT_THROW(render_scene(ctx, room, {}), Error);
}

}  // namespace
}  // namespace onyx
