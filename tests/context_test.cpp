// The Context API at its edge: clear errors for invalid calls, requirements, lazy buffers,
// pass scopes and their counters, occlusion queries.
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "pipeline/context.hpp"
#include "tests/support/errors.hpp"
#include "tests/support/hardware.hpp"

namespace onyx {
namespace {

HardwareConfig tiny() { return test::tiled_hw(32, 24, 16, 1); }

using test::expect_error;

void pixel_projection(Context& ctx) {
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.ortho(0, static_cast<float>(ctx.config().width), 0, static_cast<float>(ctx.config().height), -1, 1);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
}

void quad(Context& ctx, float x0, float y0, float x1, float y1) {
  const glm::vec3 p[4] = {{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}};
  const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
  VertexInput v;
  v.positions = p;
  ctx.draw_triangles(v, idx);
}

TEST(HardwareConfigErrors, NameTheFieldAndValue) {
  for (auto [key, value] : std::initializer_list<std::pair<const char*, const char*>>{{"width", "0"},
                                                                                      {"height", "16385"},
                                                                                      {"depth_buffers", "5"},
                                                                                      {"depth_buffers", "0"},
                                                                                      {"stencil_bits", "17"},
                                                                                      {"subpixel_bits", "3"},
                                                                                      {"subpixel_bits", "9"},
                                                                                      {"tile_size", "4"},
                                                                                      {"color_buffers", "0"}}) {
    HardwareConfig hw;
    hw.set(key, value);
    expect_error([&] { hw.validate(); }, {key, value});
    expect_error([&] { Context ctx(hw); }, {key});
  }
  HardwareConfig hw;
  expect_error([&] { hw.set("depth_bufers", "2"); }, {"unknown key", "depth_bufers", "depth_buffers"});
  expect_error([&] { hw.set("width", "12x"); }, {"width", "12x"});
  expect_error([&] { hw.set("depth_format", "fixed20"); }, {"depth_format", "fixed20"});
}

// NaN and infinity in a matrix or vector argument are refused naming the call and the value, as
// in vertex positions; a refused call leaves the matrix stack as it was.
TEST(ContextErrors, NonFiniteMatricesAndVectorsAreRefused) {
  Context ctx(tiny());
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  glm::mat4 m(1.0f);
  m[2][1] = nan;
  expect_error([&] { ctx.load_matrix(m); }, {"load_matrix", "(row 1, column 2) is not finite (nan)"});
  expect_error([&] { ctx.mult_matrix(m); }, {"mult_matrix", "not finite"});
  ctx.matrix_mode(MatrixMode::Texture);
  expect_error([&] { ctx.load_matrix(m); }, {"load_matrix", "not finite"});
  expect_error([&] { ctx.rotate(45.0f, glm::vec3(0.0f)); }, {"rotate", "(0, 0, 0) has no direction"});
  expect_error([&] { ctx.rotate(45.0f, glm::vec3(1e-30f, 0.0f, 0.0f)); }, {"rotate", "has no direction"});
  expect_error([&] { ctx.rotate(inf, glm::vec3(0, 0, 1)); }, {"rotate", "angle"});
  expect_error([&] { ctx.scale({1.0f, inf, 1.0f}); }, {"scale", "component 1"});
  expect_error([&] { ctx.translate({nan, 0.0f, 0.0f}); }, {"translate", "component 0"});
  expect_error([&] { ctx.ortho(0, 1, 0, 1, -1, inf); }, {"ortho", "far is not finite"});
  expect_error([&] { ctx.perspective(45, inf, 1, 10); }, {"perspective", "aspect is not finite"});
  expect_error([&] { ctx.look_at({0, 0, 1}, {0, 0, 1}, {0, 1, 0}); }, {"look_at", "same point"});
  expect_error([&] { ctx.look_at({0, 0, 1}, {0, 0, 0}, {0, 0, 2}); }, {"look_at", "along the line of sight"});
  expect_error([&] { ctx.look_at({0, 0, 1}, {0, 0, 0}, {0, 0, 0}); }, {"look_at", "zero"});
  expect_error([&] { ctx.perspective(45, 1e-45f, 1, 10); }, {"perspective", "the matrix it makes", "(inf)"});
  EXPECT_EQ(ctx.matrix(MatrixMode::Texture), glm::mat4(1.0f));  // every refused call left it
  expect_error([&] { ctx.color({nan, 0, 0, 1}); }, {"color", "component 0"});
  expect_error([&] { ctx.clear_color({0, 0, 0, inf}); }, {"clear_color", "component 3"});
  expect_error([&] { ctx.clear_accum({0, nan, 0, 0}); }, {"clear_accum"});
  expect_error([&] { ctx.blend_color({0, 0, -inf, 0}); }, {"blend_color"});
  expect_error([&] { ctx.fog_color({0, 0, nan, 0}); }, {"fog_color"});
  expect_error([&] { ctx.fog_range(0, nan); }, {"fog_range", "end"});
  expect_error([&] { ctx.fog_density(inf); }, {"fog_density"});
  expect_error([&] { ctx.texture_env(TexEnv::Modulate, {nan, 0, 0, 0}); }, {"texture_env"});
}

TEST(ContextErrors, ViewportAndScissorRangesAreChecked) {
  Context ctx(tiny());
  constexpr int kBig = std::numeric_limits<int>::max() - 5;
  expect_error([&] { ctx.viewport(kBig, 0, 16, 16); }, {"viewport", "origin", "out of range"});
  expect_error([&] { ctx.viewport(0, -kMaxWindowOrigin - 1, 16, 16); }, {"viewport", "origin"});
  expect_error([&] { ctx.scissor(kBig, kBig, 100, 100); }, {"scissor", "origin", "out of range"});
  expect_error([&] { ctx.scissor(0, 0, 4, -1); }, {"scissor", "4x-1 is negative"});
  // The bounds themselves, and a scissor wider than any framebuffer, are fine.
  ctx.viewport(-kMaxWindowOrigin, kMaxWindowOrigin, 16, 16);
  ctx.scissor(-kMaxWindowOrigin, -kMaxWindowOrigin, std::numeric_limits<int>::max(), std::numeric_limits<int>::max());
  ctx.scissor_enable(true);
  ctx.clear(kClearColor);
  ctx.finish();
}

TEST(ContextErrors, UnknownEnumsNameTheCallAndValue) {
  Context ctx(tiny());
  expect_error([&] { ctx.depth_function(0, static_cast<CompareFunc>(42)); }, {"depth_function", "42"});
  expect_error([&] { ctx.stencil_op(StencilOp::Keep, static_cast<StencilOp>(99), StencilOp::Keep); },
               {"stencil_op", "99"});
  expect_error([&] { ctx.blend_function(static_cast<BlendFactor>(77), BlendFactor::One); }, {"blend_function", "77"});
  expect_error([&] { ctx.blend_equation(BlendEquation::Add, static_cast<BlendEquation>(9)); }, {"blend_equation", "9"});
  expect_error([&] { ctx.accumulate(static_cast<AccumOp>(50)); }, {"accumulate", "50"});
  expect_error([&] { ctx.cull_face(static_cast<CullMode>(8)); }, {"cull_face", "8"});
  expect_error([&] { ctx.clear(0x100); }, {"clear"});
}

TEST(ContextErrors, ZBufferIndexMustBeConfigured) {
  HardwareConfig hw = tiny();
  hw.depth_buffers = 2;
  Context ctx(hw);
  expect_error([&] { ctx.depth_function(2, CompareFunc::Less); }, {"depth_function", "Z buffer 2", "2 Z buffers"});
  expect_error([&] { ctx.depth_write(3); }, {"depth_write", "Z buffer 3"});
  expect_error([&] { ctx.depth_clear(-2, 1.0); }, {"depth_clear", "Z buffer -2"});
  expect_error([&] { ctx.depth_clear(0, 1.5); }, {"depth_clear", "1.5"});
  expect_error([&] { ctx.read_depth(2); }, {"read_depth"});
  ctx.depth_write(Context::kNoBuffer);  // none is valid
  ctx.depth_function(1, CompareFunc::Greater);
}

TEST(ContextErrors, StencilValuesMustFitTheConfiguredBits) {
  HardwareConfig hw = tiny();
  hw.stencil_bits = 4;
  Context ctx(hw);
  expect_error([&] { ctx.stencil_func(CompareFunc::Equal, 16, 0xF); }, {"stencil_func", "16", "4 stencil bits", "15"});
  expect_error([&] { ctx.stencil(CompareFunc::Equal, 3, ThesisStencilPass::Replace, 200); }, {"stencil", "200"});
  expect_error([&] { ctx.clear_stencil(99); }, {"clear_stencil", "99"});
  ctx.stencil_func(CompareFunc::Equal, 15, 0xF);

  hw.stencil_bits = 0;
  Context none(hw);
  expect_error([&] { none.stencil_enable(true); }, {"stencil_enable", "no stencil planes"});
  expect_error([&] { none.apply_stencil(); }, {"apply_stencil", "no stencil planes"});
  expect_error([&] { none.clear(kClearStencil); }, {"clear", "no stencil planes"});
}

TEST(ContextErrors, MissingUnitsAreErrorsBeforeRendering) {
  HardwareConfig hw = tiny();
  hw.accum_format = AccumFormat::None;
  hw.color_buffers = 1;
  hw.depth_buffers = 2;
  Context ctx(hw);
  expect_error([&] { ctx.accumulate(AccumOp::Accumulate); }, {"accumulate", "no accumulation buffer"});
  expect_error([&] { ctx.draw_buffer(1); }, {"draw_buffer", "colour buffer 1"});
  Requirements r;
  r.depth_buffers = 3;
  expect_error([&] { ctx.require(r, "tri-z transparency"); }, {"tri-z transparency", "3 Z buffers"});
  r = Requirements{};
  r.accumulation = true;
  expect_error([&] { ctx.require(r, "soft shadows"); }, {"soft shadows", "accumulation"});
}

TEST(ContextErrors, BadDrawsNameTheVertexOrIndex) {
  Context ctx(tiny());
  const glm::vec3 p[3] = {{0, 0, 0}, {1, std::numeric_limits<float>::quiet_NaN(), 0}, {0, 1, 0}};
  VertexInput v;
  v.positions = p;
  expect_error([&] { ctx.draw_triangles(v); }, {"draw_triangles", "vertex 1", "nan"});
  const glm::vec3 q[3] = {{0, 0, 0}, {1, 0, 0}, {0, std::numeric_limits<float>::infinity(), 0}};
  v.positions = q;
  expect_error([&] { ctx.draw_lines(v, std::vector<uint32_t>{0, 2}); }, {"draw_lines", "vertex 2", "inf"});
  const glm::vec3 ok[3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  v.positions = ok;
  expect_error([&] { ctx.draw_triangles(v, std::vector<uint32_t>{0, 1, 3}); }, {"draw_triangles", "index 2", "3"});
  expect_error([&] { ctx.draw_triangles(v, std::vector<uint32_t>{0, 1}); }, {"draw_triangles", "multiple of 3"});
  const glm::vec4 colors[2] = {};
  v.colors = colors;
  expect_error([&] { ctx.draw_triangles(v); }, {"draw_triangles", "colors"});
  expect_error([&] { ctx.viewport(0, 0, 0, 10); }, {"viewport"});
  expect_error([&] { ctx.pop_matrix(); }, {"pop_matrix", "underflow"});
  expect_error([&] { ctx.clip_plane(8, glm::vec4(1)); }, {"clip_plane", "8"});
  expect_error([&] { ctx.end_pass(); }, {"end_pass"});
  expect_error([&] { ctx.query_result(7); }, {"query_result", "7"});
}

TEST(Context, BuffersExistOnlyWhenUsed) {
  HardwareConfig hw = tiny();
  hw.depth_buffers = 3;
  Context ctx(hw);
  pixel_projection(ctx);
  ctx.depth_function(0, CompareFunc::None);
  ctx.depth_write(Context::kNoBuffer);
  quad(ctx, 0, 0, 10, 10);
  ctx.finish();
  EXPECT_TRUE(ctx.has_color_buffer(0));
  EXPECT_FALSE(ctx.has_color_buffer(1));
  EXPECT_FALSE(ctx.has_depth_buffer(0));
  EXPECT_FALSE(ctx.has_stencil_buffer());
  ctx.depth_function(1, CompareFunc::Less);
  quad(ctx, 0, 0, 10, 10);
  EXPECT_TRUE(ctx.has_depth_buffer(1));
  EXPECT_FALSE(ctx.has_depth_buffer(2));
}

TEST(Context, PassScopesCarryKindLabelAndCounters) {
  Context ctx(tiny());
  pixel_projection(ctx);
  {
    PassScope p(ctx, PassKind::Opaque, "first");
    ctx.clear(kClearColor | kClearDepth);
    quad(ctx, 0, 0, 8, 4);  // 32 pixels
  }
  {
    PassScope p(ctx, PassKind::DepthOnly, "second");
    ctx.color_write_mask(0);
    ctx.depth_function(0, CompareFunc::Always);
    quad(ctx, 0, 0, 4, 4);  // 16 pixels
  }
  const FrameStats s = ctx.stats();
  ASSERT_EQ(s.passes.size(), 2u);
  EXPECT_EQ(s.pass_count(), 2);
  EXPECT_EQ(s.pass_count(PassKind::Opaque), 1);
  EXPECT_EQ(s.passes[0].label, "first");
  EXPECT_EQ(s.passes[0].counters.raster_fragments, 32u);
  EXPECT_EQ(s.passes[0].counters.color_writes, 32u);
  EXPECT_EQ(s.passes[0].counters.fullscreen_clears, 1u);
  // kClearDepth clears every configured Z buffer (2 by default) besides the colour buffer.
  EXPECT_EQ(s.passes[0].counters.fullscreen_clear_pixels, 3u * 32 * 24);
  EXPECT_EQ(s.passes[1].counters.raster_fragments, 16u);
  EXPECT_EQ(s.passes[1].counters.color_writes, 0u);
  EXPECT_EQ(s.passes[1].counters.depth_writes, 16u);
  EXPECT_EQ(s.total.raster_fragments, 48u);
}

TEST(Context, OcclusionQueryCountsFragmentsThatPassed) {
  Context ctx(tiny());
  pixel_projection(ctx);
  ctx.clear(kClearDepth);
  int q = ctx.begin_query();
  quad(ctx, 2, 2, 12, 7);  // 50 pixels
  ctx.end_query();
  EXPECT_EQ(ctx.query_result(q), 50u);
  // The same quad again with LESS: nothing is nearer, nothing drawn.
  q = ctx.begin_query();
  quad(ctx, 2, 2, 12, 7);
  ctx.end_query();
  EXPECT_EQ(ctx.query_result(q), 0u);
  ctx.depth_function(0, CompareFunc::LEqual);
  q = ctx.begin_query();
  quad(ctx, 0, 0, 12, 7);
  ctx.end_query();
  EXPECT_EQ(ctx.query_result(q), 84u);
}

TEST(Context, ClipPlaneIsGivenInEyeSpace) {
  Context ctx(tiny());
  pixel_projection(ctx);
  // As in GL, the plane is given in the coordinates of the modelview current when it is
  // specified and stored in eye space: under a translation by +10 in x, x >= 15 there is
  // eye x >= 25 ...
  ctx.push_matrix();
  ctx.translate({10, 0, 0});
  ctx.clip_plane(0, {1, 0, 0, -15});
  ctx.pop_matrix();
  ctx.clip_plane_enable(0, true);
  // ... and stays there: drawn with the identity modelview, pixels 25..31 remain.
  const int q = ctx.begin_query();
  ctx.depth_function(0, CompareFunc::Always);
  quad(ctx, 0, 0, 32, 1);
  ctx.end_query();
  EXPECT_EQ(ctx.query_result(q), 7u);
}

}  // namespace
}  // namespace onyx

namespace onyx {
namespace {

// A draw whose every vertex lies outside one clip plane skips the geometry stage after its
// positions (pipeline/context.cpp): its counters must be those setup gives primitive by
// primitive. Checked against the same primitives drawn together with one visible primitive,
// which makes the draw go through setup whole.
UnitCounters counters_of(bool lines, bool user_plane, const std::vector<glm::vec3>& positions) {
  Context ctx(tiny());
  pixel_projection(ctx);
  ctx.lighting_enable(true);  // the work the shortcut saves
  if (user_plane) {
    ctx.clip_plane(0, glm::vec4(-1.0f, 0.0f, 0.0f, 20.0f));  // inside iff x <= 20
    ctx.clip_plane_enable(0, true);
  }
  VertexInput v;
  v.positions = positions;
  if (lines) ctx.draw_lines(v);
  else ctx.draw_triangles(v);
  return ctx.stats().total;
}

TEST(GeometryStage, ADrawWhollyOutsideOnePlaneCountsAsSetupWould) {
  for (const bool lines : {false, true})
    for (const bool user_plane : {false, true}) {
      const size_t per = lines ? 2 : 3;
      // In front of the ortho volume's near plane (eye z 5; x and y are clipped only beyond the
      // guard band), or right of the user plane (x > 20).
      const float x0 = user_plane ? 24.0f : 2.0f, z = user_plane ? 0.0f : 5.0f;
      std::vector<glm::vec3> outside;
      for (int i = 0; i < 5; ++i)
        for (size_t k = 0; k < per; ++k)
          outside.emplace_back(x0 + static_cast<float>(k + i), 2.0f + static_cast<float>(3 * k + i), z);
      std::vector<glm::vec3> inside;
      for (size_t k = 0; k < per; ++k)
        inside.emplace_back(4.0f + 6.0f * static_cast<float>(k), 4.0f + 5.0f * static_cast<float>(k % 2), 0.0f);
      std::vector<glm::vec3> both = outside;
      both.insert(both.end(), inside.begin(), inside.end());
      const UnitCounters a = counters_of(lines, user_plane, outside), b = counters_of(lines, user_plane, both),
                         c = counters_of(lines, user_plane, inside);
      SCOPED_TRACE(std::string(lines ? "lines" : "triangles") + (user_plane ? ", user plane" : ", frustum"));
      EXPECT_EQ(a.clip_primitives_rejected, 5u);
      EXPECT_EQ(lines ? a.geometry_lines_in : a.geometry_triangles_in, 5u);
      EXPECT_EQ(a.raster_fragments, 0u);
      EXPECT_EQ(a.geometry_vertices_lit, 5u * per);
      UnitCounters sum = a;
      sum += c;
      sum.setup_tile_bins = b.setup_tile_bins;
      EXPECT_TRUE(sum == b) << "rejected " << sum.clip_primitives_rejected << " vs " << b.clip_primitives_rejected
                            << ", fragments " << sum.raster_fragments << " vs " << b.raster_fragments;
    }
}

// read_pixel (the viewer's pixel inspector) gives what the whole-buffer reads give at that pixel,
// for every allocated buffer, across tile boundaries and in both colour formats; outside the
// frame it is an error.
TEST(ContextReadPixel, EqualsTheWholeBufferReads) {
  for (ColorFormat format : {ColorFormat::RGBA8, ColorFormat::RGBA32F}) {
    HardwareConfig hw = tiny();
    hw.color_format = format;
    hw.depth_buffers = 2;
    hw.stencil_bits = 8;
    hw.accum_format = AccumFormat::Int16;
    Context ctx(hw);
    pixel_projection(ctx);
    ctx.clear_color({0.1f, 0.2f, 0.3f, 0.4f});
    ctx.clear(kClearColor | kClearDepth | kClearStencil);
    ctx.stencil_enable(true);
    ctx.stencil_func(CompareFunc::Always, 0, 0xff);
    ctx.stencil_op(StencilOp::Keep, StencilOp::Incr, StencilOp::Incr);  // depth pass or fail: counted
    ctx.depth_clear(1, 0.0);
    ctx.color(glm::vec4(0.9f, 0.5f, 0.25f, 1.0f));
    quad(ctx, 3, 2, 21, 19);
    quad(ctx, 10, 5, 30, 23);
    ctx.accumulate(AccumOp::Load, 0.5f);
    const ColorImage c = ctx.read_color(0);
    const DepthImage d0 = ctx.read_depth(0), d1 = ctx.read_depth(1);
    const StencilImage st = ctx.read_stencil();
    const AccumImage acc = ctx.read_accum();
    for (auto [x, y] : std::initializer_list<std::pair<int, int>>{{0, 0}, {15, 15}, {16, 16}, {12, 6}, {31, 23}}) {
      const PixelValues p = ctx.read_pixel(x, y);
      const size_t i = static_cast<size_t>(y) * hw.width + x;
      ASSERT_TRUE(p.has_color[0]);
      EXPECT_FALSE(p.has_color[1]);
      for (int k = 0; k < 4; ++k) {
        const float want =
            format == ColorFormat::RGBA8 ? static_cast<float>(c.rgba8[i * 4 + k]) / 255.0f : c.rgba32f[i * 4 + k];
        EXPECT_EQ(p.color[0][k], want) << x << "," << y << " channel " << k;
        EXPECT_EQ(p.accum[k], acc.values[i * 4 + k]);
      }
      ASSERT_TRUE(p.has_depth[0] && p.has_depth[1]);
      EXPECT_EQ(p.depth_raw[0], d0.values[i]);
      EXPECT_EQ(p.depth_raw[1], d1.values[i]);
      EXPECT_EQ(p.depth[1], d1.unit(i));
      ASSERT_TRUE(p.has_stencil && p.has_accum);
      EXPECT_EQ(p.stencil, st.values[i]);
    }
    EXPECT_EQ(ctx.read_pixel(12, 6).stencil, 2);  // inside both quads
    expect_error([&] { ctx.read_pixel(32, 0); }, {"read_pixel", "32", "outside"});
    expect_error([&] { ctx.read_pixel(0, -1); }, {"read_pixel", "-1"});
  }
}

}  // namespace
}  // namespace onyx
