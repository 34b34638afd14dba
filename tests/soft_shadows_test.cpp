// Soft shadows and antialiasing by jittered, accumulated frames (section 6.1.2;
// techniques/accumulated_frames.hpp) and the jitter approximations of the shadow volumes
// (techniques/shadow_volumes.hpp: jitter_shadow_volume):
// - the exact method's penumbra widens with the light's radius as similar triangles predict;
// - a seeded render is reproducible, another seed differs;
// - approx-ratio moves the far vertices to first order exactly, approx by one constant per caster,
//   and the images follow: approx-ratio nearer the exact image than approx;
// - camera jitter gives an edge pixel its coverage;
// - the accumulation buffer is required before anything is drawn, and the frame count is the lcm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "framebuffer/error.hpp"
#include "pipeline/context.hpp"
#include "techniques/accumulated_frames.hpp"
#include "techniques/shadow_volumes.hpp"
#include "tests/support/grey_passes.hpp"
#include "tests/support/objects.hpp"

namespace onyx {
namespace {

using test::Object;

constexpr int kSize = 200;  // pixels; the view spans [-4, 4] m: 0.04 m per pixel
constexpr double kPixel = 8.0 / kSize;
constexpr double kLightX = -2.5;  // the light's centre at (-2.5, 3, 0)
constexpr double kLightHeight = 3.0;
constexpr double kPlateHeight = 1.0;  // the caster's plate

// A floor at y = 0 seen from above (orthographic), a plate over x in [-3, 0] at height h = 1, the
// light at height H = 3 over the plate's far side: the plate's edge at x = 0 throws a shadow edge
// at x = 1.25 on the floor (in view beside the plate), with a penumbra of half-width R h / (H - h)
// for a horizontal disc light of radius R.
struct Scene {
  Object floor = test::quad({0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 4, 4, {1, 1, 1, 1});
  std::vector<Object> casters;
  glm::mat4 view = glm::lookAt(glm::vec3(0, 10, 0), glm::vec3(0, 0, 0), glm::vec3(0, 0, -1));

  Scene() {
    casters.push_back(test::box({-1.5f, static_cast<float>(kPlateHeight), 0}, {1.5f, 0.02f, 1.5f}, {1, 1, 1, 1}));
  }

  ShadowScene shadow_scene(const glm::dvec3& jitter) const {
    ShadowScene s;
    for (const Object& o : casters) {
      std::vector<glm::dvec3> p(o.positions.begin(), o.positions.end());
      s.casters.push_back(make_shadow_caster("caster", p, o.indices));
    }
    ShadowLight l;
    l.index = 0;
    l.position = glm::dvec4(glm::dvec3(kLightX, kLightHeight, 0) + jitter, 1.0);
    l.jitter = jitter;
    s.lights.push_back(l);
    s.view = view;
    std::vector<const Object*> all{&floor};
    for (const Object& o : casters) all.push_back(&o);
    test::set_grey_passes(s, all, view);
    return s;
  }
};

HardwareConfig hardware(AccumFormat accum = AccumFormat::Int16) {
  HardwareConfig h = test::hardware(kSize, kSize, 8);
  h.accum_format = accum;
  return h;
}

void set_camera(Context& ctx, const glm::dvec2& pixel_jitter = glm::dvec2(0.0)) {
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.translate(
      {static_cast<float>(2.0 * pixel_jitter.x / kSize), static_cast<float>(2.0 * pixel_jitter.y / kSize), 0.0f});
  ctx.ortho(-4, 4, -4, 4, 1, 30);
  ctx.matrix_mode(MatrixMode::ModelView);
}

struct SoftRender {
  std::vector<uint8_t> rgba;
  std::vector<glm::dvec2> disc;  // the light samples used (unit disc)
  ShadowResult result;
};

SoftRender render_soft(const Scene& sc, double radius, int samples, SoftShadowJitter mode, uint64_t seed = 1,
                       SamplePattern pattern = SamplePattern::Stratified) {
  Context ctx(hardware());
  JitterOptions jo;
  jo.light_samples = samples;
  jo.light_pattern = pattern;
  jo.seed = seed;
  SoftRender out;
  ShadowVolumeCache cache;
  render_jittered(ctx, jo, [&](Context& c, const JitterFrame& f) {
    set_camera(c);
    c.clear_color({0, 0, 0, 1});
    c.clear(kClearColor | kClearDepth | kClearStencil);
    const glm::dvec3 j = disc_offset({0, -1, 0}, radius, f.light);
    out.disc.push_back(f.light);
    ShadowOptions o;
    o.extrusion = 60.0;
    o.jitter = mode;
    out.result.add(render_shadowed(c, sc.shadow_scene(j), o, &cache));
  });
  out.rgba = ctx.read_color(0).rgba8;
  return out;
}

uint8_t red(const std::vector<uint8_t>& rgba, int x, int y) { return rgba[4 * (static_cast<size_t>(y) * kSize + x)]; }

// Pixels of the middle row strictly between the umbra's and the lit floor's values.
int penumbra_pixels(const std::vector<uint8_t>& rgba) {
  const int y = kSize / 2;
  const uint8_t dark = red(rgba, 106, y), lit = red(rgba, kSize - 10, y);  // x = 0.26 m (umbra), 3.8 m
  EXPECT_LT(dark, lit);
  int n = 0;
  for (int x = kSize / 2 + 2; x < kSize; ++x) {  // the floor beside the plate
    const uint8_t v = red(rgba, x, y);
    if (v > dark + 1 && v + 1 < lit) ++n;
  }
  return n;
}

TEST(SoftShadows, ExactPenumbraWidensWithTheLightRadiusAsGeometryPredicts) {
  const Scene sc;
  const double ratio = kPlateHeight / (kLightHeight - kPlateHeight);  // h / (H - h)
  std::vector<int> widths;
  for (double radius : {0.4, 0.8, 1.6}) {
    const SoftRender r = render_soft(sc, radius, 64, SoftShadowJitter::Exact);
    // The samples' extent across the edge, projected through it onto the floor.
    double lo = 1e9, hi = -1e9;
    for (const glm::dvec2& d : r.disc) {
      const double x = disc_offset({0, -1, 0}, radius, d).x;
      lo = std::min(lo, x), hi = std::max(hi, x);
    }
    const double predicted = (hi - lo) * ratio / kPixel;
    const int measured = penumbra_pixels(r.rgba);
    EXPECT_NEAR(measured, predicted, 2.0 + 0.05 * predicted) << "radius " << radius;
    widths.push_back(measured);
  }
  // Twice the radius, about twice the penumbra.
  EXPECT_NEAR(static_cast<double>(widths[1]) / widths[0], 2.0, 0.35);
  EXPECT_NEAR(static_cast<double>(widths[2]) / widths[1], 2.0, 0.25);
  // A point light: no penumbra at all.
  EXPECT_EQ(penumbra_pixels(render_soft(sc, 0.0, 4, SoftShadowJitter::Exact).rgba), 0);
}

TEST(SoftShadows, SeededRendersAreReproducible) {
  const Scene sc;
  for (SamplePattern p : {SamplePattern::Stratified, SamplePattern::Halton}) {
    const SoftRender a = render_soft(sc, 0.8, 16, SoftShadowJitter::Exact, 7, p);
    const SoftRender b = render_soft(sc, 0.8, 16, SoftShadowJitter::Exact, 7, p);
    const SoftRender c = render_soft(sc, 0.8, 16, SoftShadowJitter::Exact, 8, p);
    EXPECT_EQ(a.rgba, b.rgba) << to_string(p);
    EXPECT_NE(a.rgba, c.rgba) << to_string(p);
  }
}

TEST(SoftShadows, ApproximationsMoveTheFarVerticesAndKeepTheCaster) {
  const Scene sc;
  const ShadowScene s = sc.shadow_scene(glm::dvec3(0.0));
  const glm::dvec3 centre(kLightX, kLightHeight, 0), j(0.02, 0.0, -0.015);
  const double e = 60.0;
  const ShadowVolume base = build_shadow_volume(s.casters[0], glm::dvec4(centre, 1.0), e);
  const ShadowVolume exact = build_shadow_volume(s.casters[0], glm::dvec4(centre + j, 1.0), e);
  const ShadowVolume ratio = jitter_shadow_volume(base, centre, j, SoftShadowJitter::ApproxRatio, 0.0);
  const double c = jitter_constant(s.casters[0], centre, e);
  const ShadowVolume approx = jitter_shadow_volume(base, centre, j, SoftShadowJitter::Approx, c);
  ASSERT_EQ(exact.sides.size(), base.sides.size());  // the same silhouette for so small a jitter
  double ratio_err = 0, approx_err = 0, moved = 0;
  for (size_t i = 0; i < base.sides.size(); ++i) {
    if (base.sides[i] == base.sides_origin[i]) {  // on the caster: never moved
      EXPECT_EQ(ratio.sides[i], base.sides[i]);
      EXPECT_EQ(approx.sides[i], base.sides[i]);
      continue;
    }
    moved = std::max(moved, glm::length(glm::dvec3(exact.sides[i]) - glm::dvec3(base.sides[i])));
    ratio_err = std::max(ratio_err, glm::length(glm::dvec3(ratio.sides[i]) - glm::dvec3(exact.sides[i])));
    approx_err = std::max(approx_err, glm::length(glm::dvec3(approx.sides[i]) - glm::dvec3(exact.sides[i])));
  }
  // The exact far vertices move by about |j| e / b1 ~ 0.6 m; approx-ratio's error is second order
  // (|j|^2 e / b1^2 ~ a few millimetres), approx's first order in the spread of the distances.
  EXPECT_GT(moved, 0.3);
  EXPECT_LT(ratio_err, 0.02 * moved);
  EXPECT_GT(approx_err, 3.0 * ratio_err);
  // The capped method's pyramid: its apex is the light and moves with it.
  bool apex = false;
  for (size_t i = 0; i < base.pyramid.size(); ++i)
    if (glm::dvec3(base.pyramid[i]) == centre) {
      apex = true;
      EXPECT_NEAR(glm::length(glm::dvec3(ratio.pyramid[i]) - (centre + j)), 0.0, 1e-6);
    }
  EXPECT_TRUE(apex);
  EXPECT_THROW(jitter_shadow_volume(base, centre, j, SoftShadowJitter::Exact, c), Error);
}

TEST(SoftShadows, ApproxRatioImageIsNearerTheExactOneThanApprox) {
  auto wrong = [](const SoftRender& r, const SoftRender& exact) {
    int n = 0;
    for (size_t i = 0; i < r.rgba.size(); i += 4) n += std::abs(int(r.rgba[i]) - int(exact.rgba[i])) > 8;
    return n;
  };
  Scene sc;
  for (int near = 0; near < 2; ++near) {
    // With a second caster near the light: the lever of section 6.1.2 ("if the object is close a
    // lever effect produces a large movement"), where one constant per caster fits worst.
    if (near) sc.casters.push_back(test::box({-1.8f, 2.3f, 0.6f}, {0.4f, 0.02f, 0.4f}, {1, 1, 1, 1}));
    for (double radius : {0.2, 0.5}) {
      const SoftRender exact = render_soft(sc, radius, 16, SoftShadowJitter::Exact);
      const SoftRender ratio = render_soft(sc, radius, 16, SoftShadowJitter::ApproxRatio);
      const SoftRender approx = render_soft(sc, radius, 16, SoftShadowJitter::Approx);
      const int ratio_wrong = wrong(ratio, exact), approx_wrong = wrong(approx, exact);
      // Measured: 0 / 737 and 5 / 1711 pixels without the near caster, 85 / 1434 and 1068 / 2828 with it.
      if (!near) {
        EXPECT_LE(ratio_wrong, kSize * kSize / 2000) << "radius " << radius;  // 0.05% of the image
      }
      EXPECT_LT(2 * ratio_wrong, approx_wrong) << "near " << near << " radius " << radius;
      EXPECT_EQ(exact.result.volumes_jittered, 0);
      EXPECT_GT(ratio.result.volumes_jittered, 0);
      EXPECT_LT(ratio.result.volumes_built, exact.result.volumes_built);  // built once, at the centre
    }
  }
}

TEST(SoftShadows, CameraJitterGivesAnEdgePixelItsCoverage) {
  // A white half-plane x < 10.25 px (in window coordinates) on black: column 10 is a quarter
  // covered.
  auto render = [](int samples) {
    Context ctx(hardware());
    JitterOptions jo;
    jo.pixel_samples = samples;
    render_jittered(ctx, jo, [&](Context& c, const JitterFrame& f) {
      c.matrix_mode(MatrixMode::Projection);
      c.load_identity();
      c.translate({static_cast<float>(2.0 * f.pixel.x / kSize), static_cast<float>(2.0 * f.pixel.y / kSize), 0.0f});
      c.ortho(0, kSize, 0, kSize, -1, 1);
      c.matrix_mode(MatrixMode::ModelView);
      c.load_identity();
      c.clear_color({0, 0, 0, 1});
      c.clear(kClearColor | kClearDepth);
      c.lighting_enable(false);
      c.depth_function(0, CompareFunc::Always);
      Object q;
      q.positions = {{-10, -10, 0}, {10.25f, -10, 0}, {10.25f, 300, 0}, {-10, 300, 0}};
      q.indices = {0, 1, 2, 0, 2, 3};
      q.color = {1, 1, 1, 1};
      test::draw(c, q, glm::mat4(1.0f));
    });
    return ctx.read_color(0).rgba8;
  };
  const std::vector<uint8_t> hard = render(1), soft = render(16);
  for (int y : {5, 50, 150}) {
    EXPECT_TRUE(red(hard, 10, y) == 0 || red(hard, 10, y) == 255);
    EXPECT_NEAR(red(soft, 10, y) / 255.0, 0.25, 0.1) << y;
    EXPECT_EQ(red(soft, 9, y), 255);
    EXPECT_EQ(red(soft, 11, y), 0);
  }
}

TEST(SoftShadows, AccumulationBufferAndFrameCountAreCheckedBeforeDrawing) {
  JitterOptions jo;
  jo.light_samples = 6;
  jo.pixel_samples = 4;
  EXPECT_EQ(jitter_frame_count(jo), 12);
  jo.light_samples = 1021;  // prime
  jo.pixel_samples = 1019;
  try {
    jitter_frame_count(jo);
    FAIL() << "1021 x 1019 frames were accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lcm"), std::string::npos) << e.what();
  }
  Context none(hardware(AccumFormat::None));
  JitterOptions two;
  two.light_samples = 2;
  int drawn = 0;
  EXPECT_THROW(render_jittered(none, two, [&](Context&, const JitterFrame&) { ++drawn; }), Error);
  EXPECT_EQ(drawn, 0);
  // One frame needs no accumulation buffer.
  render_jittered(none, JitterOptions{}, [&](Context&, const JitterFrame&) { ++drawn; });
  EXPECT_EQ(drawn, 1);
}

}  // namespace
}  // namespace onyx
