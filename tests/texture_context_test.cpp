// Textures and fog through the Context: perspective-correct and projective texture mapping
// against the analytic mapping, fog on the eye distance, errors, and the trace.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>

#include "framebuffer/error.hpp"
#include "framebuffer/units.hpp"
#include "io/image_io.hpp"
#include "pipeline/context.hpp"
#include "pipeline/replay.hpp"
#include "techniques/frame/demo.hpp"
#include "tests/support/hardware.hpp"
#include "tests/support/pixels.hpp"

namespace onyx {
namespace {

constexpr int kW = 96, kH = 72;

HardwareConfig hw_small() { return test::tiled_hw(kW, kH, 16, 2); }

// A 4x4 texture of distinct colours: texel (i, j) = (40 i + 20, 40 j + 20, 200, 255).
Texture distinct4() {
  Texture t;
  t.width = t.height = 4;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) t.texels.push_back(pack8({40u * i + 20u, 40u * j + 20u, 200u, 255u}));
  return t;
}

uint32_t pixel(const ColorImage& img, int x, int y) { return test::rgba8_word(img.rgba8, kW, x, y); }

const glm::vec3 kEye(0.3f, 2.0f, 3.0f);
const glm::vec3 kCenter(0.0f, 0.0f, -1.0f);

void camera(Context& ctx) {
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.perspective(60.0f, static_cast<float>(kW) / static_cast<float>(kH), 0.5f, 20.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
  ctx.look_at(kEye, kCenter, {0, 1, 0});
}

// World point on the plane y = 0 seen through pixel (x, y), from the same matrices.
bool floor_point(int x, int y, glm::vec3& out) {
  const glm::mat4 proj =
      glm::perspective(glm::radians(60.0f), static_cast<float>(kW) / static_cast<float>(kH), 0.5f, 20.0f);
  const glm::mat4 view = glm::lookAt(kEye, kCenter, glm::vec3(0, 1, 0));
  const glm::vec4 vp(0, 0, kW, kH);
  const float px = static_cast<float>(x) + 0.5f, py = static_cast<float>(y) + 0.5f;
  const glm::vec3 a = glm::unProject(glm::vec3(px, py, 0.0f), view, proj, vp);
  const glm::vec3 b = glm::unProject(glm::vec3(px, py, 1.0f), view, proj, vp);
  if (std::abs(b.y - a.y) < 1e-6f) return false;
  const float t = -a.y / (b.y - a.y);
  if (t <= 0.0f) return false;
  out = a + t * (b - a);
  return true;
}

// The floor quad [-2, 2] x [-4, 1] at y = 0 with texture coordinates from its corners.
void draw_floor(Context& ctx, bool with_texcoords) {
  const glm::vec3 p[4] = {{-2, 0, 1}, {2, 0, 1}, {2, 0, -4}, {-2, 0, -4}};
  const glm::vec4 tc[4] = {{0, 0, 0, 1}, {1, 0, 0, 1}, {1, 1, 0, 1}, {0, 1, 0, 1}};
  const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
  VertexInput v;
  v.positions = p;
  if (with_texcoords) v.texcoords = tc;
  ctx.draw_triangles(v, idx);
}

// Texel index of coordinate s in [0, 1) at 4 texels, or -1 if too near a texel edge to judge.
int texel_of(float s) {
  const float u = s * 4.0f;
  if (u < 0.0f || u >= 4.0f || std::abs(u - std::round(u)) < 0.05f) return -1;
  return static_cast<int>(u);
}

// Every floor pixel for which st_of(w, st) gives texture coordinates st (w: the pixel's floor
// point) shows the texel of distinct4() they select, where st is clear of a texel edge. Returns
// how many pixels were checked.
template <typename F>
int expect_floor_texels(const ColorImage& img, F&& st_of) {
  int checked = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      glm::vec3 w;
      if (!floor_point(x, y, w)) continue;
      glm::vec2 st;
      if (!st_of(w, st)) continue;
      const int i = texel_of(st.x), j = texel_of(st.y);
      if (i < 0 || j < 0) continue;
      EXPECT_EQ(pixel(img, x, y), distinct4().at(i, j)) << x << "," << y;
      ++checked;
    }
  return checked;
}

TEST(TextureContext, PerspectiveCorrectMappingMatchesTheAnalyticOne) {
  Context ctx(hw_small());
  camera(ctx);
  ctx.texture_image(distinct4());
  ctx.texture_filter(TexFilter::Nearest);
  ctx.texture_env(TexEnv::Replace, glm::vec4(0.0f));
  ctx.texture_enable(true);
  draw_floor(ctx, true);
  const int checked = expect_floor_texels(ctx.read_color(0), [](const glm::vec3& w, glm::vec2& st) {
    st = {(w.x + 2.0f) / 4.0f, (1.0f - w.z) / 5.0f};
    return true;
  });
  EXPECT_GT(checked, 1000);
  EXPECT_GT(ctx.stats().total.texture_samples, 1000u);
}

// A projector (a second frustum) through eye-linear texgen and the texture matrix: the divide
// by q per fragment maps the texture where the projector's frustum meets the floor.
TEST(TextureContext, ProjectiveTextureFollowsTheProjector) {
  Context ctx(hw_small());
  camera(ctx);
  const glm::mat4 pview = glm::lookAt(glm::vec3(0.5f, 3.0f, -1.0f), glm::vec3(0.0f, 0.0f, -1.5f), glm::vec3(0, 0, -1));
  const glm::mat4 pproj = glm::perspective(glm::radians(40.0f), 1.0f, 0.5f, 10.0f);
  const glm::mat4 bias =
      glm::translate(glm::mat4(1.0f), glm::vec3(0.5f)) * glm::scale(glm::mat4(1.0f), glm::vec3(0.5f));
  // Eye-linear planes given under the camera's modelview are the identity rows in world space.
  const glm::vec4 rows[4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  for (int k = 0; k < 4; ++k) ctx.texgen(k, TexGenMode::EyeLinear, rows[k]);
  ctx.matrix_mode(MatrixMode::Texture);
  ctx.load_matrix(bias * pproj * pview);  // world -> projector texture coordinates
  ctx.matrix_mode(MatrixMode::ModelView);
  // The texgen eye planes were transformed by the inverse camera modelview, so texgen yields
  // world coordinates only if the camera modelview was current then: it was (camera()).
  ctx.texture_image(distinct4());
  ctx.texture_filter(TexFilter::Nearest);
  ctx.texture_wrap(TexWrap::Clamp, TexWrap::Clamp);
  ctx.texture_env(TexEnv::Replace, glm::vec4(0.0f));
  ctx.texture_enable(true);
  draw_floor(ctx, false);
  const int checked = expect_floor_texels(ctx.read_color(0), [&](const glm::vec3& w, glm::vec2& st) {
    if (w.x < -2 || w.x > 2 || w.z < -4 || w.z > 1) return false;
    const glm::vec4 c = bias * pproj * pview * glm::vec4(w, 1.0f);
    if (c.w <= 0.0f) return false;
    st = {c.x / c.w, c.y / c.w};
    return true;
  });
  EXPECT_GT(checked, 200);
}

TEST(TextureContext, FogFollowsTheEyeDistance) {
  Context ctx(hw_small());
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.perspective(30.0f, 1.0f, 0.5f, 40.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
  ctx.fog_enable(true);
  ctx.fog_mode(FogMode::Linear);
  ctx.fog_range(2.0f, 12.0f);
  ctx.fog_color({0.0f, 0.0f, 1.0f, 1.0f});
  ctx.color({1.0f, 0.0f, 0.0f, 1.0f});
  // A small quad facing the eye at distance 7: the centre pixel's eye distance is ~7.
  const glm::vec3 p[4] = {{-0.2f, -0.2f, -7}, {0.2f, -0.2f, -7}, {0.2f, 0.2f, -7}, {-0.2f, 0.2f, -7}};
  const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
  VertexInput v;
  v.positions = p;
  ctx.draw_triangles(v, idx);
  const ColorImage img = ctx.read_color(0);
  const float f = (12.0f - 7.0f) / 10.0f;  // 0.5: half fog
  const uint32_t want = pack8({unorm8(f), 0, unorm8(1.0f - f), 255});
  const uint32_t got = pixel(img, kW / 2, kH / 2);
  for (int ch = 0; ch < 4; ++ch)
    EXPECT_LE(std::abs(static_cast<int>((got >> (8 * ch)) & 0xFF) - static_cast<int>((want >> (8 * ch)) & 0xFF)), 1);
  EXPECT_GT(ctx.stats().total.fog_fragments, 0u);
}

TEST(TextureContext, BadStateIsAClearErrorAtTheDraw) {
  Context ctx(hw_small());
  ctx.texture_enable(true);
  const glm::vec3 p[3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  VertexInput v;
  v.positions = p;
  try {
    ctx.draw_triangles(v);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no texture_image"), std::string::npos) << e.what();
  }
  ctx.texture_enable(false);
  ctx.fog_enable(true);
  ctx.fog_range(3, 3);
  try {
    ctx.draw_triangles(v);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("draw_triangles: fog"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ctx.texgen(4, TexGenMode::ObjectLinear, {1, 0, 0, 0}), Error);
  Texture empty;
  EXPECT_THROW(ctx.texture_image(empty), Error);
}

TEST(TextureContext, TexturedFoggedLitDemoTracesReplayBitExactly) {
  for (DemoLighting lighting : {DemoLighting::Gouraud, DemoLighting::PerPixel}) {
    DemoSettings s;
    s.texture = "checker";
    s.fog = FogMode::Exp2;
    s.lighting = lighting;
    s.wireframe = true;
    HardwareConfig hw = hw_small();
    std::ostringstream trace;
    std::string hash;
    {
      Context ctx(hw);
      ctx.start_trace(trace);
      render_demo(ctx, s);
      const ColorImage img = ctx.read_color(0);
      hash = hex64(fnv1a64(img.data(), img.bytes()));
      ctx.stop_trace();
    }
    std::istringstream in(trace.str());
    ReplayOptions opt;
    opt.hw_overrides = {{"threads", "1"}, {"tile_size", "32"}};
    ReplayResult r = replay_trace(in, "demo.trace", opt);
    const ColorImage img = r.context->read_color(0);
    EXPECT_EQ(hex64(fnv1a64(img.data(), img.bytes())), hash) << to_string(lighting);
  }
}

}  // namespace
}  // namespace onyx
