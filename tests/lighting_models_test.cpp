// The lighting unit's physically based models of section 6.2 (raster/lighting.hpp): FitPhong
// uses the fitted (k_s, n) of the material's alpha, Ward evaluates Ward's BRDF, both against
// independent evaluations; the fit table's interpolation against direct fits; the roughness
// is validated, traced and replayed; a sphere rendered per pixel under each model.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "framebuffer/error.hpp"
#include "pipeline/context.hpp"
#include "pipeline/replay.hpp"
#include "raster/lighting.hpp"
#include "raster/ward_brdf.hpp"

namespace onyx {
namespace {

constexpr double kPi = 3.14159265358979323846;

// One white light, a material with only a specular part (rho_s in `specular`), an infinite or
// local viewer at the origin looking down -z.
LightingState specular_only(SpecularModel model, float alpha, const glm::vec4& light_pos) {
  LightingState s;
  s.enabled = true;
  s.global_ambient = glm::vec4(0, 0, 0, 1);
  s.local_viewer = true;
  s.specular_model = model;
  for (Material* m : {&s.front, &s.back}) {
    m->emission = glm::vec4(0, 0, 0, 1);
    m->ambient = glm::vec4(0, 0, 0, 1);
    m->diffuse = glm::vec4(0, 0, 0, 1);
    m->specular = glm::vec4(0.04f, 0.02f, 0.01f, 1);
    m->roughness = alpha;
    m->shininess = 7.0f;  // ignored by FitPhong and Ward
  }
  for (LightSource& l : s.lights) l = LightSource{};
  s.lights[0].enabled = true;
  s.lights[0].position = light_pos;
  s.lights[0].diffuse = glm::vec4(1);
  s.lights[0].specular = glm::vec4(1);
  return s;
}

struct Geometry {
  glm::vec3 pos, normal, light;  // eye space; light is a position (w = 1)
};

// A few configurations: at the mirror direction, off it, and near grazing.
std::vector<Geometry> geometries() {
  return {
      {{0, 0, -4}, {0, 0, 1}, {0, 0, 0}},           // light at the eye: N = H
      {{0, 0, -4}, {0.2f, 0.1f, 1}, {1, 0.5f, 0}},  // off the mirror direction
      {{0.5f, -1, -3}, {0.1f, 0.9f, 0.3f}, {-2, 3, -1}},
      {{2, 0, -2}, {-0.05f, 0, 1}, {-3, 0, -2.1f}},  // towards grazing
  };
}

TEST(LightingModels, FitPhongIsBlinnWithTheFittedParameters) {
  for (float alpha : {0.05f, 0.13f, 0.3f, 0.55f}) {
    const PhongFitParams p = phong_fit_for(alpha);
    ASSERT_GT(p.k_s, 0.0);
    ASSERT_GT(p.n, 0.0);
    for (const Geometry& g : geometries()) {
      LightingState fit = specular_only(SpecularModel::FitPhong, alpha, glm::vec4(g.light, 1));
      fit.max_shininess = 1e6f;  // no cap: compare the fitted exponent itself
      LightingState blinn = specular_only(SpecularModel::Blinn, alpha, glm::vec4(g.light, 1));
      blinn.max_shininess = 1e6f;
      const float scale = static_cast<float>(kPi * p.k_s);
      for (Material* m : {&blinn.front, &blinn.back}) {
        m->shininess = static_cast<float>(p.n);
        m->specular = glm::vec4(glm::vec3(fit.front.specular) * scale, 1);
      }
      const glm::vec4 a = light_vertex(fit, g.pos, g.normal, false);
      const glm::vec4 b = light_vertex(blinn, g.pos, g.normal, false);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(a[k], b[k], 2e-6f * std::max(1.0f, b[k])) << "alpha " << alpha << " channel " << k;
    }
  }
}

TEST(LightingModels, FitPhongUnderTheExponentCapIsFittedAgain) {
  // alpha 0.05 fits n ~ 800 freely; under the hardware's cap of 128 the lobe is the n = 128 one
  // with its own k_s, fitted again on the same samples.
  const float alpha = 0.05f;
  const PhongFitParams free_fit = phong_fit_for(alpha);
  const PhongFitParams capped_fit = phong_fit_for(alpha, 128.0);
  ASSERT_GT(free_fit.n, 128.0);
  EXPECT_NEAR(capped_fit.n, 128.0, 1e-6);
  EXPECT_LT(capped_fit.k_s, 0.75 * free_fit.k_s);  // a broader lobe, a lower peak (measured 0.55)
  for (const PhongFitEntry& e : phong_fit_table(128.0)) EXPECT_LE(e.fit.n, 128.0 * (1.0 + 1e-9)) << e.alpha;
  // The constraint cannot fit better than the free fit.
  const std::vector<PhongFitEntry>& free_table = phong_fit_table();
  const std::vector<PhongFitEntry>& capped_table = phong_fit_table(128.0);
  for (size_t i = 0; i < free_table.size(); ++i)
    EXPECT_GE(capped_table[i].fit.chi_square, free_table[i].fit.chi_square * (1.0 - 1e-12)) << i;
  const Geometry g{{0, 0, -4}, {0.05f, 0, 1}, {0, 0, 0}};
  LightingState capped = specular_only(SpecularModel::FitPhong, alpha, glm::vec4(g.light, 1));
  capped.max_shininess = 128.0f;
  LightingState blinn = specular_only(SpecularModel::Blinn, alpha, glm::vec4(g.light, 1));
  for (Material* m : {&blinn.front, &blinn.back}) {
    m->shininess = 128.0f;
    m->specular = glm::vec4(glm::vec3(capped.front.specular) * static_cast<float>(kPi * capped_fit.k_s), 1);
  }
  const glm::vec4 a = light_vertex(capped, g.pos, g.normal, false);
  const glm::vec4 b = light_vertex(blinn, g.pos, g.normal, false);
  EXPECT_NEAR(a.r, b.r, 1e-6f);
  EXPECT_GT(a.r, 0.0f);
}

TEST(LightingModels, WardIsPiRhoWardBrdfCosine) {
  for (float alpha : {0.08f, 0.2f, 0.45f}) {
    for (const Geometry& g : geometries()) {
      const LightingState s = specular_only(SpecularModel::Ward, alpha, glm::vec4(g.light, 1));
      const glm::vec4 c = light_vertex(s, g.pos, g.normal, false);
      // Independently: the unit vectors in double and Ward's 1992 formula written out.
      const glm::dvec3 n = glm::normalize(glm::dvec3(g.normal));
      const glm::dvec3 l = glm::normalize(glm::dvec3(g.light) - glm::dvec3(g.pos));
      const glm::dvec3 v = glm::normalize(-glm::dvec3(g.pos));
      const double cos_i = glm::dot(n, l), cos_o = glm::dot(n, v);
      double f = 0.0;
      if (cos_i > 0 && cos_o > 0) {
        const glm::dvec3 h = glm::normalize(l + v);
        const double cd = glm::dot(n, h);
        const double tan2 = (1.0 - cd * cd) / (cd * cd);
        const double a2 = static_cast<double>(alpha) * static_cast<double>(alpha);
        f = std::exp(-tan2 / a2) / (4.0 * kPi * a2 * std::sqrt(cos_i * cos_o));
      }
      // GL's default attenuation is 1: no distance term.
      for (int k = 0; k < 3; ++k) {
        const double expect = std::min(1.0, kPi * f * cos_i * static_cast<double>(s.front.specular[k]));
        EXPECT_NEAR(c[k], expect, 1e-4 * std::max(1.0, expect)) << "alpha " << alpha << " channel " << k;
      }
    }
  }
}

TEST(LightingModels, RoughnessIsClampedToTheFittedRange) {
  const Geometry g{{0, 0, -4}, {0.1f, 0, 1}, {0.5f, 0, 0}};
  for (SpecularModel m : {SpecularModel::FitPhong, SpecularModel::Ward}) {
    const glm::vec4 zero = light_vertex(specular_only(m, 0.0f, glm::vec4(g.light, 1)), g.pos, g.normal, false);
    const glm::vec4 lo = light_vertex(specular_only(m, kMinWardAlpha, glm::vec4(g.light, 1)), g.pos, g.normal, false);
    const glm::vec4 big = light_vertex(specular_only(m, 7.0f, glm::vec4(g.light, 1)), g.pos, g.normal, false);
    const glm::vec4 hi = light_vertex(specular_only(m, kMaxWardAlpha, glm::vec4(g.light, 1)), g.pos, g.normal, false);
    EXPECT_EQ(zero, lo);
    EXPECT_EQ(big, hi);
  }
}

TEST(LightingModels, FitTableInterpolatesTheFitsBetweenItsEntries) {
  const std::vector<PhongFitEntry>& t = phong_fit_table();
  ASSERT_EQ(t.size(), static_cast<size_t>(kPhongFitTableSize));
  EXPECT_NEAR(t.front().alpha, 0.02, 1e-12);
  EXPECT_NEAR(t.back().alpha, 1.0, 1e-12);
  // At an entry: the entry itself.
  const PhongFitParams at = phong_fit_for(t[10].alpha);
  EXPECT_NEAR(at.k_s, t[10].fit.k_s, 1e-9 * t[10].fit.k_s);
  EXPECT_NEAR(at.n, t[10].fit.n, 1e-9 * t[10].fit.n);
  // Between entries: within 2% of a direct fit at that alpha (the same grid and variant), and the
  // table's coarser grid within 1% of the default grid's fit.
  FitGrid fine;
  fine.phong_carries_cos = false;
  for (double alpha : {0.031, 0.077, 0.19, 0.41}) {
    const PhongFit direct = fit_phong_to_ward(alpha, WardFitVariant::RenderingEquation, phong_fit_table_grid());
    const PhongFitParams p = phong_fit_for(alpha);
    EXPECT_NEAR(p.k_s, direct.k_s, 0.02 * direct.k_s) << alpha;
    EXPECT_NEAR(p.n, direct.n, 0.02 * direct.n) << alpha;
    const PhongFit reference = fit_phong_to_ward(alpha, WardFitVariant::RenderingEquation, fine);
    EXPECT_NEAR(direct.k_s, reference.k_s, 0.01 * reference.k_s) << alpha;
    EXPECT_NEAR(direct.n, reference.n, 0.01 * reference.n) << alpha;
  }
  // The fits the table holds: rougher is broader and dimmer.
  for (size_t i = 1; i < t.size(); ++i) {
    EXPECT_LT(t[i].fit.n, t[i - 1].fit.n) << i;
    EXPECT_LT(t[i].fit.k_s, t[i - 1].fit.k_s) << i;
  }
}

TEST(LightingModels, NegativeRoughnessIsRefusedByName) {
  Context ctx(HardwareConfig{});
  Material m;
  m.roughness = -0.1f;
  try {
    ctx.material(MaterialFace::Front, m);
    FAIL() << "a negative roughness was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("roughness"), std::string::npos) << e.what();
  }
}

// A lit sphere (a latitude-longitude mesh) drawn with the model; returns the colour buffer.
ColorImage render_sphere(Context& ctx, SpecularModel model, bool per_pixel, float alpha) {
  std::vector<glm::vec3> pos, nrm;
  std::vector<uint32_t> idx;
  const int rings = 16, segs = 24;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j <= segs; ++j) {
      const double th = kPi * i / rings, ph = 2 * kPi * j / segs;
      const glm::vec3 p(static_cast<float>(std::sin(th) * std::cos(ph)), static_cast<float>(std::cos(th)),
                        static_cast<float>(std::sin(th) * std::sin(ph)));
      pos.push_back(p);
      nrm.push_back(p);
    }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segs; ++j) {
      const uint32_t a = static_cast<uint32_t>(i * (segs + 1) + j), b = a + static_cast<uint32_t>(segs + 1);
      idx.insert(idx.end(), {a, a + 1, b, a + 1, b + 1, b});
    }
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.perspective(40.0f, 1.0f, 1.0f, 10.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
  ctx.clear_color({0, 0, 0, 1});
  ctx.clear(kClearColor | kClearDepth);
  ctx.lighting_enable(true);
  ctx.light_model_local_viewer(true);
  ctx.specular_model(model);
  ctx.per_pixel_lighting(per_pixel);
  ctx.light_enable(0, true);
  ctx.light_position(0, {2, 2, 0, 1});
  Material m;
  m.diffuse = {0.3f, 0.1f, 0.1f, 1};
  m.specular = {0.3f, 0.3f, 0.3f, 1};
  m.shininess = 20.0f;
  m.roughness = alpha;
  ctx.material(MaterialFace::FrontAndBack, m);
  ctx.translate({0, 0, -4});
  VertexInput v;
  v.positions = pos;
  v.normals = nrm;
  ctx.draw_triangles(v, idx);
  return ctx.read_color(0);
}

TEST(LightingModels, TracedAndReplayedWithTheRoughness) {
  HardwareConfig hw;
  hw.width = hw.height = 48;
  hw.threads = 1;
  std::ostringstream trace;
  ColorImage direct;
  {
    Context ctx(hw);
    ctx.start_trace(trace);
    render_sphere(ctx, SpecularModel::FitPhong, false, 0.2f);
    render_sphere(ctx, SpecularModel::Ward, true, 0.3f);
    direct = ctx.read_color(0);
    ctx.stop_trace();
  }
  EXPECT_NE(trace.str().find("specular_model ward"), std::string::npos);
  std::istringstream in(trace.str());
  ReplayResult r = replay_trace(in, "models.trace", {});
  EXPECT_EQ(r.context->read_color(0).rgba8, direct.rgba8);
}

TEST(LightingModels, ModelsDrawDifferentHighlightsOfTheSameSphere) {
  HardwareConfig hw;
  hw.width = hw.height = 64;
  Context ctx(hw);
  const ColorImage blinn = render_sphere(ctx, SpecularModel::Blinn, true, 0.15f);
  const ColorImage fit = render_sphere(ctx, SpecularModel::FitPhong, true, 0.15f);
  const ColorImage ward = render_sphere(ctx, SpecularModel::Ward, true, 0.15f);
  auto diff = [](const ColorImage& a, const ColorImage& b) {
    double s = 0;
    for (size_t i = 0; i < a.rgba8.size(); ++i) s += std::abs(double(a.rgba8[i]) - double(b.rgba8[i]));
    return s;
  };
  EXPECT_GT(diff(blinn, ward), 0.0);
  // The fit approximates Ward: nearer to it than the unfitted Blinn lobe of shininess 20.
  EXPECT_LT(diff(fit, ward), diff(blinn, ward));
}

}  // namespace
}  // namespace onyx
