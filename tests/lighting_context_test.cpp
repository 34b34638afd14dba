// Lighting through the Context: Gouraud colours at the vertices, two-sided lighting by facing,
// the per_pixel_lighting extension, the hardware's shininess cap, errors, and the trace.
#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>
#include <sstream>

#include "framebuffer/error.hpp"
#include "framebuffer/units.hpp"
#include "io/image_io.hpp"
#include "pipeline/context.hpp"
#include "pipeline/replay.hpp"
#include "tests/support/hardware.hpp"
#include "tests/support/pixels.hpp"

namespace onyx {
namespace {

constexpr int kW = 64, kH = 48;

HardwareConfig hw_small() { return test::tiled_hw(kW, kH, 16, 1); }

void pixel_ortho(Context& ctx) {
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.ortho(0, kW, 0, kH, -10, 10);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
}

uint32_t pixel(const ColorImage& img, int x, int y) { return test::rgba8_word(img.rgba8, kW, x, y); }

uint32_t quantize(const glm::vec4& c) { return pack8({unorm8(c.r), unorm8(c.g), unorm8(c.b), unorm8(c.a)}); }

int max_channel_diff(uint32_t a, uint32_t b) {
  int d = 0;
  for (int ch = 0; ch < 4; ++ch)
    d = std::max(d, std::abs(static_cast<int>((a >> (8 * ch)) & 0xFF) - static_cast<int>((b >> (8 * ch)) & 0xFF)));
  return d;
}

void setup_lights(Context& ctx) {
  ctx.lighting_enable(true);
  ctx.light_enable(0, true);
  ctx.light_position(0, {20, 30, 40, 1});
  ctx.light_color(0, {0.1f, 0.1f, 0.1f, 1}, {0.7f, 0.6f, 0.5f, 1}, {0.9f, 0.9f, 0.9f, 1});
  ctx.light_attenuation(0, 1.0f, 0.0f, 0.0001f);
  ctx.light_enable(1, true);
  ctx.light_position(1, {-0.3f, 0.2f, 1.0f, 0});
  ctx.light_color(1, {0, 0, 0, 1}, {0.2f, 0.3f, 0.5f, 1}, {0.3f, 0.3f, 0.3f, 1});
  Material front;
  front.diffuse = {0.8f, 0.7f, 0.6f, 1};
  front.specular = {0.5f, 0.5f, 0.5f, 1};
  front.shininess = 20;
  Material back;
  back.diffuse = {0.1f, 0.9f, 0.2f, 1};
  back.ambient = {0.1f, 0.3f, 0.1f, 1};
  ctx.material(MaterialFace::Front, front);
  ctx.material(MaterialFace::Back, back);
  ctx.light_model_local_viewer(true);
}

// A triangle whose vertices sit on pixel centres, with distinct normals.
struct Tri {
  glm::vec3 p[3] = {{4.5f, 3.5f, 0.0f}, {58.5f, 9.5f, -2.0f}, {20.5f, 44.5f, 1.0f}};
  glm::vec3 n[3] = {{0.0f, 0.0f, 1.0f}, {0.6f, 0.0f, 0.8f}, {-0.3f, 0.5f, 0.8f}};
  void draw(Context& ctx, bool clockwise = false) const {
    const glm::vec3 pp[3] = {p[0], clockwise ? p[2] : p[1], clockwise ? p[1] : p[2]};
    const glm::vec3 nn[3] = {n[0], clockwise ? n[2] : n[1], clockwise ? n[1] : n[2]};
    VertexInput v;
    v.positions = pp;
    v.normals = nn;
    ctx.draw_triangles(v);
  }
};

// Barycentric coordinates of pixel (x, y)'s centre in t; false if outside (or on an edge).
bool barycentric(const Tri& t, int x, int y, float l[3]) {
  const glm::vec2 q(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
  const glm::vec2 p0(t.p[0]), p1(t.p[1]), p2(t.p[2]);
  const float area = (p1.x - p0.x) * (p2.y - p0.y) - (p2.x - p0.x) * (p1.y - p0.y);
  l[1] = ((q.x - p0.x) * (p2.y - p0.y) - (p2.x - p0.x) * (q.y - p0.y)) / area;
  l[2] = ((p1.x - p0.x) * (q.y - p0.y) - (q.x - p0.x) * (p1.y - p0.y)) / area;
  l[0] = 1.0f - l[1] - l[2];
  return l[0] > 0.01f && l[1] > 0.01f && l[2] > 0.01f;
}

TEST(LightingContext, GouraudColoursMixTheLitVertexColours) {
  Context ctx(hw_small());
  pixel_ortho(ctx);
  setup_lights(ctx);
  const Tri t;
  t.draw(ctx);
  const ColorImage img = ctx.read_color(0);
  // Orthographic: Gouraud colour is the barycentric mix of the three lit vertex colours.
  const glm::vec4 c[3] = {light_vertex(ctx.lighting(), t.p[0], t.n[0], false),
                          light_vertex(ctx.lighting(), t.p[1], t.n[1], false),
                          light_vertex(ctx.lighting(), t.p[2], t.n[2], false)};
  int checked = 0;
  for (int y = 0; y < kH; y += 3)
    for (int x = 0; x < kW; x += 3) {
      float l[3];
      if (!barycentric(t, x, y, l)) continue;
      const glm::vec4 want = l[0] * c[0] + l[1] * c[1] + l[2] * c[2];
      EXPECT_LE(max_channel_diff(pixel(img, x, y), quantize(want)), 1) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 50);
  EXPECT_EQ(ctx.stats().total.geometry_vertices_lit, 3u);
}

TEST(LightingContext, TwoSidedLightingUsesTheBackMaterialForBackFaces) {
  Context ctx(hw_small());
  pixel_ortho(ctx);
  setup_lights(ctx);
  ctx.light_model_two_sided(true);
  const Tri t;
  t.draw(ctx, true);  // clockwise: a back face
  const ColorImage img = ctx.read_color(0);
  const glm::vec4 back[3] = {light_vertex(ctx.lighting(), t.p[0], t.n[0], true),
                             light_vertex(ctx.lighting(), t.p[1], t.n[1], true),
                             light_vertex(ctx.lighting(), t.p[2], t.n[2], true)};
  const glm::vec4 front0 = light_vertex(ctx.lighting(), t.p[0], t.n[0], false);
  float l[3];
  ASSERT_TRUE(barycentric(t, 12, 10, l));
  const uint32_t got = pixel(img, 12, 10);
  EXPECT_LE(max_channel_diff(got, quantize(l[0] * back[0] + l[1] * back[1] + l[2] * back[2])), 1);
  EXPECT_GT(max_channel_diff(got, quantize(front0)), 10);
}

TEST(LightingContext, PerPixelLightingEvaluatesTheEquationPerFragment) {
  Context gouraud(hw_small()), per_pixel(hw_small());
  for (Context* c : {&gouraud, &per_pixel}) {
    pixel_ortho(*c);
    setup_lights(*c);
  }
  per_pixel.per_pixel_lighting(true);
  const Tri t;
  t.draw(gouraud);
  t.draw(per_pixel);
  const ColorImage a = gouraud.read_color(0), b = per_pixel.read_color(0);
  // At pixel (24, 18), inside the triangle: the equation at the interpolated position and
  // normal (orthographic, so interpolation is affine: barycentrics computed here).
  const glm::vec2 q(24.5f, 18.5f);
  const glm::vec2 p0(t.p[0]), p1(t.p[1]), p2(t.p[2]);
  const float area = (p1.x - p0.x) * (p2.y - p0.y) - (p2.x - p0.x) * (p1.y - p0.y);
  const float l1 = ((q.x - p0.x) * (p2.y - p0.y) - (p2.x - p0.x) * (q.y - p0.y)) / area;
  const float l2 = ((p1.x - p0.x) * (q.y - p0.y) - (q.x - p0.x) * (p1.y - p0.y)) / area;
  const float l0 = 1.0f - l1 - l2;
  ASSERT_GT(l0, 0.0f);
  ASSERT_GT(l1, 0.0f);
  ASSERT_GT(l2, 0.0f);
  const glm::vec3 eye = l0 * t.p[0] + l1 * t.p[1] + l2 * t.p[2];
  const glm::vec3 nrm = l0 * t.n[0] + l1 * t.n[1] + l2 * t.n[2];
  const uint32_t want = quantize(light_vertex(per_pixel.lighting(), eye, nrm, false));
  EXPECT_LE(max_channel_diff(pixel(b, 24, 18), want), 1);
  // And it is not the Gouraud image.
  int differ = 0;
  for (size_t i = 0; i < a.rgba8.size(); ++i) differ += a.rgba8[i] != b.rgba8[i];
  EXPECT_GT(differ, 100);
}

TEST(LightingContext, ShininessIsCappedByTheHardware) {
  HardwareConfig hw = hw_small();
  hw.max_shininess = 16;
  Context capped(hw), exact(hw_small());
  for (Context* c : {&capped, &exact}) {
    pixel_ortho(*c);
    setup_lights(*c);
  }
  Material m;
  m.specular = {1, 1, 1, 1};
  m.shininess = 100;
  capped.material(MaterialFace::Front, m);
  m.shininess = 16;
  exact.material(MaterialFace::Front, m);
  const Tri t;
  t.draw(capped);
  t.draw(exact);
  EXPECT_EQ(capped.read_color(0).rgba8, exact.read_color(0).rgba8);
}

TEST(LightingContext, RefusedCallsNameTheCallAndLeaveTheStateAlone) {
  Context ctx(hw_small());
  const LightingState before = ctx.lighting();
  try {
    ctx.light_spot(2, {0, 0, -1}, 2, 95);
    FAIL();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("light_spot"), std::string::npos) << m;
    EXPECT_NE(m.find("spot_cutoff"), std::string::npos) << m;
  }
  EXPECT_EQ(ctx.lighting().lights[2].spot_cutoff, before.lights[2].spot_cutoff);
  EXPECT_THROW(ctx.light_enable(8, true), Error);
  EXPECT_THROW(ctx.light_attenuation(0, 0, 0, 0), Error);
  Material bad;
  bad.shininess = -1;
  EXPECT_THROW(ctx.material(MaterialFace::FrontAndBack, bad), Error);
  EXPECT_THROW(ctx.normal({0, std::numeric_limits<float>::infinity(), 0}), Error);
}

TEST(LightingContext, LitTracesReplayBitExactly) {
  for (int variant = 0; variant < 3; ++variant) {
    std::ostringstream trace;
    std::string hash;
    {
      Context ctx(hw_small());
      ctx.start_trace(trace);
      pixel_ortho(ctx);
      setup_lights(ctx);
      ctx.specular_model(variant == 1 ? SpecularModel::Phong : SpecularModel::Blinn);
      ctx.light_model_ambient({0.3f, 0.2f, 0.1f, 1});
      ctx.light_spot(0, {-0.2f, -0.3f, -1}, 4, 60);
      if (variant == 2) ctx.per_pixel_lighting(true);
      ctx.light_model_two_sided(true);
      const Tri t;
      t.draw(ctx, variant == 1);
      ctx.normal({0, 0.2f, 1});
      const glm::vec3 p[3] = {{40, 40, 0}, {60, 40, 0}, {60, 47, 0}};
      VertexInput v;
      v.positions = p;
      ctx.draw_triangles(v);
      const ColorImage img = ctx.read_color(0);
      hash = hex64(fnv1a64(img.data(), img.bytes()));
      ctx.stop_trace();
    }
    std::istringstream in(trace.str());
    ReplayResult r = replay_trace(in, "lit.trace", {});
    const ColorImage img = r.context->read_color(0);
    EXPECT_EQ(hex64(fnv1a64(img.data(), img.bytes())), hash) << "variant " << variant;
  }
}

}  // namespace
}  // namespace onyx
