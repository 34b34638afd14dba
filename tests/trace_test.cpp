// The command trace: record -> replay is bit-identical; replay under another hardware
// configuration renders or stops with an error naming the line and the call; malformed traces
// stop with an error naming the line, never a crash.
#include <gtest/gtest.h>

#include <limits>
#include <sstream>
#include <string>

#include "framebuffer/error.hpp"
#include "io/image_io.hpp"
#include "pipeline/context.hpp"
#include "pipeline/replay.hpp"
#include "pipeline/trace.hpp"
#include "techniques/dual_peel.hpp"
#include "techniques/frame/demo.hpp"
#include "techniques/wboit.hpp"

namespace onyx {
namespace {

std::string buffers_hash(Context& ctx) {
  const ColorImage c = ctx.read_color(0);
  uint64_t h = fnv1a64(c.data(), c.bytes());
  for (int i = 0; i < ctx.config().depth_buffers; ++i)
    if (ctx.has_depth_buffer(i)) {
      const DepthImage d = ctx.read_depth(i);
      h ^= fnv1a64(d.values.data(), d.values.size() * 4) + static_cast<uint64_t>(i);
    }
  if (ctx.has_stencil_buffer()) {
    const StencilImage s = ctx.read_stencil();
    h ^= fnv1a64(s.values.data(), s.values.size() * 2) * 3;
  }
  return hex64(h);
}

// Renders the demo while recording; returns the trace text and the buffers' hash.
std::pair<std::string, std::string> record_demo(const HardwareConfig& hw, const DemoSettings& s) {
  std::ostringstream trace;
  Context ctx(hw);
  ctx.start_trace(trace);
  render_demo(ctx, s);
  const std::string h = buffers_hash(ctx);
  ctx.stop_trace();
  return {trace.str(), h};
}

// The first two lines of a trace as the recording writes them: the hw line has every key.
std::string trace_head(int width, int height) {
  HardwareConfig hw;
  hw.width = width;
  hw.height = height;
  hw.threads = 1;
  return std::string(kTraceMagic) + " " + std::to_string(kTraceVersion) + "\nhw " + hw.describe() + "\n";
}

ReplayResult replay_text(const std::string& text, const ReplayOptions& opt = {}) {
  std::istringstream in(text);
  return replay_trace(in, "t.trace", opt);
}

// The golden configurations of tests/golden_test.cpp.
std::vector<HardwareConfig> golden_configs() {
  std::vector<HardwareConfig> v(3);
  for (auto& hw : v) {
    hw.width = 160;
    hw.height = 120;
  }
  v[1].color_format = ColorFormat::RGBA32F;
  v[1].depth_format = DepthFormat::Float32;
  v[1].accum_format = AccumFormat::Float32;
  v[2].depth_format = DepthFormat::Fixed16;
  v[2].subpixel_bits = 4;
  return v;
}

TEST(Trace, RecordReplayIsBitIdenticalForTheGoldenRenders) {
  for (const HardwareConfig& hw : golden_configs())
    for (bool two_pass : {true, false}) {
      DemoSettings s;
      s.two_pass = two_pass;
      s.wireframe = true;
      const auto [text, hash] = record_demo(hw, s);
      ReplayResult r = replay_text(text);
      EXPECT_EQ(buffers_hash(*r.context), hash) << hw.describe() << " two_pass=" << two_pass;
      EXPECT_TRUE(r.warnings.empty());
      EXPECT_GT(r.lines, 50u);
    }
}

TEST(Trace, ReplayStatsMatchTheRecording) {
  HardwareConfig hw;
  hw.width = 96;
  hw.height = 64;
  std::ostringstream trace;
  Context ctx(hw);
  ctx.start_trace(trace);
  render_demo(ctx, DemoSettings{});
  const FrameStats a = ctx.stats();
  ctx.stop_trace();
  ReplayResult r = replay_text(trace.str());
  const FrameStats b = r.context->stats();
  ASSERT_EQ(a.passes.size(), b.passes.size());
  for (size_t i = 0; i < a.passes.size(); ++i) {
    EXPECT_EQ(a.passes[i].label, b.passes[i].label);
    EXPECT_TRUE(a.passes[i].counters == b.passes[i].counters) << a.passes[i].label;
  }
}

// Every call of the API, recorded and replayed, on one thread and on three.
TEST(Trace, EveryCallRoundTrips) {
  HardwareConfig hw;
  hw.width = 40;
  hw.height = 30;
  hw.depth_buffers = 3;
  hw.threads = 1;
  std::ostringstream trace;
  std::string hash;
  {
    Context ctx(hw);
    ctx.start_trace(trace);
    const glm::vec3 p[4] = {{-1, -1, 0.5f}, {1, -1, -0.5f}, {1, 1, 0.2f}, {-1, 1, 0}};
    const glm::vec3 n[4] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    const glm::vec4 c[4] = {{1, 0, 0, 0.5f}, {0, 1, 0, 1}, {0, 0, 1, 0.25f}, {1, 1, 1, 1}};
    const glm::vec4 t[4] = {{0, 0, 0, 1}, {1, 0, 0, 1}, {1, 1, 0, 1}, {0, 1, 0, 1}};
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    const uint32_t lines[4] = {0, 2, 1, 3};
    VertexInput v{p, n, c, t};
    ctx.matrix_mode(MatrixMode::Projection);
    ctx.load_identity();
    ctx.ortho(-1.2f, 1.2f, -1.2f, 1.2f, -1, 1);
    ctx.matrix_mode(MatrixMode::ModelView);
    ctx.load_identity();
    ctx.begin_pass(PassKind::Scene, "every \"call\"");
    ctx.require(Requirements{3, 4, 2, true}, "round trip");
    ctx.viewport(1, 2, 36, 26);
    ctx.depth_range(0.1, 0.9);
    ctx.scissor(0, 0, 38, 28);
    ctx.scissor_enable(true);
    ctx.cull_face(CullMode::Front);
    ctx.front_face_ccw(false);
    ctx.push_matrix();
    ctx.translate({0.1f, 0, 0});
    ctx.rotate(10.0f, {0, 0, 1});
    ctx.scale({0.9f, 0.95f, 1});
    ctx.clip_plane(0, {1, 0.2f, 0, 0.8f});
    ctx.clip_plane_enable(0, true);
    ctx.color({0.3f, 0.6f, 0.9f, 1});
    ctx.clear_color({0.1f, 0.2f, 0.3f, 0.4f});
    ctx.clear_depth(1.0);
    ctx.clear_stencil(1);
    ctx.clear_accum({0.1f, 0, 0, 0});
    ctx.clear(kClearColor | kClearDepth | kClearStencil | kClearAccum);
    ctx.depth_function(0, CompareFunc::LEqual);
    ctx.depth_function(2, CompareFunc::GEqual);
    ctx.depth_clear(2, 0.0);
    ctx.depth_write(1);
    ctx.stencil(CompareFunc::GEqual, 1, ThesisStencilPass::Inc, 0);
    ctx.stencil_write_mask(0x7);
    ctx.two_sided_stencil(true);
    ctx.stencil_func_face(Face::Back, CompareFunc::Always, 2, 0xF);
    ctx.stencil_op_face(Face::Back, StencilOp::Keep, StencilOp::Invert, StencilOp::IncrWrap);
    ctx.blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
    ctx.alpha_blend_function(BlendFactor::DstAlphaTimesOneMinusSrcAlpha, BlendFactor::One);
    ctx.blend_color({0.5f, 0.5f, 0.5f, 0.5f});
    ctx.blend_equation(BlendEquation::Add, BlendEquation::Max);
    ctx.begin_fragment_capture();
    const int q = ctx.begin_query();
    ctx.draw_triangles(v, idx);
    ctx.end_query();
    ctx.query_result(q);
    EXPECT_FALSE(ctx.end_fragment_capture().empty());
    ctx.cull_face(CullMode::None);
    VertexInput three{std::span(p, 3), std::span(n, 3), std::span(c, 3), std::span(t, 3)};
    ctx.draw_triangles(three);  // non-indexed
    ctx.pop_matrix();
    ctx.color_mask(true, false, true, true);
    ctx.draw_lines(v, lines);
    ctx.color_write_mask(0xFFFFFFFFu);
    ctx.stencil_enable(true);
    ctx.stencil_func(CompareFunc::Equal, 2, 0x3);
    ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Zero);
    ctx.apply_stencil();
    ctx.stencil_enable(false);
    ctx.copy_depth(1, 0);
    ctx.fragment_depth_color(true);
    ctx.draw_triangles(three);
    ctx.fragment_depth_color(false);
    ctx.copy_color_to_depth(0, 1, 2);
    {
      glm::dmat3 h(1.0);  // the image_transform extension: a perspective warp, then off again
      h[0] = glm::dvec3(0.9, 0.1, 1.0 / 300.0);
      h[2] = glm::dvec3(3.5, -2.0, 1.0);
      ctx.image_transform(h);
      ctx.draw_triangles(three);
      ctx.draw_lines(v, lines);
      ctx.image_transform(glm::dmat3(1.0));
    }
    {
      ColorImage img;
      img.width = hw.width;
      img.height = hw.height;
      for (int i = 0; i < hw.width * hw.height * 4; ++i) img.rgba8.push_back(static_cast<uint8_t>(i * 37 + 5));
      ctx.color_write_mask(0x00FF00FFu);
      ctx.draw_pixels(img);
      ctx.color_write_mask(0xFFFFFFFFu);
    }
    ctx.read_buffer(0);
    ctx.accumulate(AccumOp::Accumulate, 0.5f);
    ctx.accumulate(AccumOp::Mult, 1.5f);
    ctx.accumulate(AccumOp::Add, -0.1f);
    ctx.draw_buffer(1);
    ctx.accumulate(AccumOp::Load, 1.0f);
    ctx.color_blend_function(BlendFactor::One, BlendFactor::One);
    ctx.accumulate(AccumOp::ReturnBlend, 0.75f);
    ctx.draw_buffer(0);
    ctx.accumulate(AccumOp::Return, 1.0f);
    ctx.load_matrix(glm::mat4(2.0f));
    ctx.mult_matrix(glm::mat4(0.5f));
    ctx.perspective(60, 1.3f, 0.1f, 10);
    ctx.look_at({0, 0, 2}, {0, 0, 0}, {0, 1, 0});
    ctx.end_pass();
    ctx.finish();
    hash = buffers_hash(ctx);
    ctx.stop_trace();
  }
  for (const char* call : {"\nbegin_fragment_capture\n", "\nend_fragment_capture\n"})
    EXPECT_NE(trace.str().find(call), std::string::npos) << call;
  for (const char* threads : {"1", "3"}) {
    ReplayOptions opt;
    opt.hw_overrides = {{"threads", threads}, {"tile_size", "16"}};
    ReplayResult r = replay_text(trace.str(), opt);
    EXPECT_EQ(buffers_hash(*r.context), hash) << "threads " << threads;
    const UnitCounters u = r.context->stats().total;
    EXPECT_GT(u.color_writes, 100u);
    EXPECT_GT(u.stencil_writes, 0u);
    EXPECT_GT(u.fullscreen_accum_pixels, 0u);
    EXPECT_GT(u.fullscreen_copy_pixels, 0u);
    EXPECT_GT(u.clip_primitives_clipped, 0u);
    EXPECT_GT(u.capture_fragments, 0u);
    EXPECT_EQ(u.fullscreen_draw_pixels_ops, 1u);
    EXPECT_GT(u.fullscreen_draw_pixels_pixels, 0u);
    EXPECT_GT(u.fullscreen_depth_clears, 0u);
    EXPECT_EQ(u.setup_image_transformed, 3u);
    EXPECT_FALSE(r.context->capturing_fragments());
  }
}

// RGBA32F images inline (odd floats, infinities and NaN among them), depth_color with MIN/MAX
// and color_to_depth: the replay's buffers are the recording's, bit for bit.
TEST(Trace, FloatImagesAndDepthColourRoundTripBitExactly) {
  HardwareConfig hw;
  hw.width = 24;
  hw.height = 20;
  hw.color_format = ColorFormat::RGBA32F;
  hw.color_buffers = 2;
  hw.threads = 1;
  auto hash_all = [](Context& ctx) {
    uint64_t h = 0;
    for (int b = 0; b < 2; ++b) {
      const ColorImage c = ctx.read_color(b);
      h = h * 31 + fnv1a64(c.data(), c.bytes());
      const DepthImage d = ctx.read_depth(b);
      h = h * 31 + fnv1a64(d.values.data(), d.values.size() * 4);
    }
    return h;
  };
  std::ostringstream trace;
  uint64_t hash = 0;
  {
    Context ctx(hw);
    ctx.start_trace(trace);
    ctx.matrix_mode(MatrixMode::Projection);
    ctx.ortho(0, 24, 0, 20, 0.5f, 20.0f);
    ctx.matrix_mode(MatrixMode::ModelView);
    ColorImage img;
    img.width = hw.width;
    img.height = hw.height;
    img.format = ColorFormat::RGBA32F;
    const float odd[8] = {1e-30f,
                          -0.0f,
                          3.4e38f,
                          0.1f,
                          std::numeric_limits<float>::infinity(),
                          std::numeric_limits<float>::quiet_NaN(),
                          -7.25f,
                          std::numeric_limits<float>::denorm_min()};
    for (int i = 0; i < hw.width * hw.height * 4; ++i) img.rgba32f.push_back(odd[i % 8] * (i % 3 == 0 ? 1.0f : 0.5f));
    ctx.draw_pixels(img);
    ctx.draw_buffer(1);
    ctx.clear_color({1, 1, 1, 0});
    ctx.clear(kClearColor);
    ctx.depth_function(0, CompareFunc::None);
    ctx.fragment_depth_color(true);
    ctx.blend_equation(BlendEquation::Min, BlendEquation::Max);
    const glm::vec3 p[6] = {{1, 1, -1}, {23, 3, -19}, {9, 19, -7}, {22, 18, -2}, {2, 12, -15}, {14, 0.5f, -9}};
    VertexInput v;
    v.positions = p;
    ctx.draw_triangles(v);
    ctx.fragment_depth_color(false);
    ctx.copy_color_to_depth(1, 0, 0);
    ctx.copy_color_to_depth(1, 3, 1);
    hash = hash_all(ctx);
    ctx.stop_trace();
  }
  EXPECT_NE(trace.str().find("draw_pixels 24 20 rgba32f 1e-30 "), std::string::npos);
  ReplayResult r = replay_text(trace.str());
  EXPECT_EQ(hash_all(*r.context), hash);
}

// The comparator techniques record and replay bit for bit: dual peeling (queries decide its
// loop; depth_color and color_to_depth every iteration) and WBOIT (its host resolve is an inline
// draw_pixels image).
TEST(Trace, DualPeelAndWboitReplayBitExactly) {
  HardwareConfig hw;
  hw.width = 32;
  hw.height = 24;
  hw.color_format = ColorFormat::RGBA32F;
  hw.color_buffers = 3;
  hw.depth_buffers = 3;
  hw.threads = 2;
  const glm::vec3 p[9] = {{1, 1, -3},  {30, 4, -9}, {12, 22, -5}, {2, 20, -2},  {31, 18, -12},
                          {20, 1, -7}, {0, 0, -15}, {32, 0, -15}, {16, 24, -15}};
  const glm::vec4 c[9] = {{1, 0, 0, 0.5f},       {1, 0, 0, 0.5f},       {1, 0, 0, 0.5f},
                          {0, 1, 0, 0.3f},       {0, 1, 0, 0.3f},       {0, 1, 0, 0.3f},
                          {0.2f, 0.2f, 0.2f, 1}, {0.2f, 0.2f, 0.2f, 1}, {0.2f, 0.2f, 0.2f, 1}};
  auto tri = [&](int first) {
    return [&, first](Context& ctx) {
      VertexInput v;
      v.positions = std::span(p + first, 3);
      v.colors = std::span(c + first, 3);
      ctx.draw_triangles(v);
    };
  };
  TransparentScene scene;
  scene.draw_opaque = tri(6);
  scene.surfaces = {tri(0), tri(3)};
  for (TransparencyMethod m : {TransparencyMethod::DualPeel, TransparencyMethod::Wboit}) {
    std::ostringstream trace;
    std::vector<float> image;
    {
      Context ctx(hw);
      ctx.start_trace(trace);
      ctx.matrix_mode(MatrixMode::Projection);
      ctx.ortho(0, 32, 0, 24, 0.5f, 20.0f);
      ctx.matrix_mode(MatrixMode::ModelView);
      TransparencyOptions opt;
      opt.method = m;
      if (m == TransparencyMethod::DualPeel) render_dual_peel(ctx, scene, opt);
      else render_wboit(ctx, scene, opt);
      image = ctx.read_color(0).rgba32f;
      ctx.stop_trace();
    }
    ReplayOptions opt;
    opt.hw_overrides = {{"threads", "3"}, {"tile_size", "8"}};
    ReplayResult r = replay_text(trace.str(), opt);
    EXPECT_EQ(r.context->read_color(0).rgba32f, image);
    EXPECT_TRUE(r.warnings.empty());
    // Replay under RGBA8 stops at the technique's declaration.
    opt.hw_overrides = {{"color_format", "rgba8"}};
    try {
      replay_text(trace.str(), opt);
      ADD_FAILURE() << "expected an error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("require: "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("color_format=rgba32f"), std::string::npos) << e.what();
    }
  }
  // A require line of a trace written before float_color existed (four numbers) still reads.
  EXPECT_NO_THROW(replay_text(trace_head(16, 16) + "require \"old\" 1 0 1 0\nend\n"));
}

// Expects replay of `text` to fail with a message containing every part.
void expect_replay_error(const std::string& text, std::initializer_list<const char*> parts) {
  try {
    replay_text(text);
    ADD_FAILURE() << "expected an error for:\n" << text;
  } catch (const Error& e) {
    const std::string msg = e.what();
    for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

const std::string kHead = trace_head(16, 16);

// kHead with its hw line's `key=value` replaced by `with` (nothing: the key left out).
std::string head_with(const std::string& key, const std::string& with) {
  std::string h = kHead;
  const size_t at = h.find(" " + key + "=");
  const size_t end = h.find_first_of(" \n", at + 1);
  h.replace(at, end - at, with.empty() ? "" : " " + with);
  return h;
}

TEST(Trace, MalformedTracesNameTheLine) {
  expect_replay_error("", {"empty file"});
  expect_replay_error("not-a-trace 1\n", {"t.trace:1", "not an onyx trace"});
  expect_replay_error("onyx-trace 7\n", {"t.trace:1", "version 7"});
  expect_replay_error("onyx-trace 1\n", {"ends before its 'hw' line"});
  expect_replay_error(head_with("width", "width=0") + "end\n", {"t.trace:2", "hw: ", "width = 0"});
  expect_replay_error("onyx-trace 1\nhw colour=3\nend\n", {"t.trace:2", "unknown key 'colour'"});
  expect_replay_error(kHead + "frobnicate 1 2\nend\n", {"t.trace:3", "frobnicate", "unknown call"});
  expect_replay_error(kHead + "depth_function 0\nend\n", {"t.trace:3", "depth_function", "too few arguments"});
  expect_replay_error(kHead + "depth_function 0 LESS 7\nend\n", {"t.trace:3", "too many arguments"});
  expect_replay_error(kHead + "viewport 0 0 ten 10\nend\n", {"t.trace:3", "viewport", "'ten'"});
  expect_replay_error(kHead + "color 1 0 0 x1\nend\n", {"t.trace:3", "expected a number"});
  expect_replay_error(kHead + "depth_function 0 SOMETIMES\nend\n",
                      {"t.trace:3", "unknown compare function 'SOMETIMES'"});
  expect_replay_error(kHead + "depth_function 5 LESS\nend\n", {"t.trace:3", "Z buffer 5 is not configured"});
  expect_replay_error(kHead + "depth_clear 0 2\nend\n", {"t.trace:3", "depth_clear", "outside [0, 1]"});
  expect_replay_error(kHead + "stencil EQUAL 300 KEEP 0\nend\n", {"t.trace:3", "stencil", "300"});
  expect_replay_error(kHead + "begin_pass scene \"unterminated\nend\n", {"t.trace:3", "unterminated string"});
  expect_replay_error(kHead + "draw_triangles 1000000000 0 0 0 1 2 3\nend\n",
                      {"t.trace:3", "declares 1000000000 vertices"});
  expect_replay_error(kHead + "draw_triangles 3 0 0 0 0 0 0 1 0 0 0 1 0 3 0 1 9\nend\n", {"t.trace:3", "index 2 is 9"});
  expect_replay_error(kHead + "draw_triangles 3 0 0 0 0 0 0 1 0 0 0 nan 0 0\nend\n", {"t.trace:3", "non-finite"});
  expect_replay_error(kHead + "clear 1\n", {"without its 'end' line", "truncated"});
  expect_replay_error(kHead + "begin_pass scene \"open\"\nend\n", {"ends inside pass 'open'"});
  expect_replay_error(kHead + "end\nclear 1\n", {"t.trace:4", "after the 'end' line"});
  expect_replay_error(kHead + "end_pass\nend\n", {"t.trace:3", "no pass is open"});
  expect_replay_error(kHead + "draw_pixels 16 16 rgba8 1 2 3\nend\n",
                      {"t.trace:3", "draw_pixels", "declares 256 values"});
  expect_replay_error(kHead + "draw_pixels 16 16 rgb5 1\nend\n", {"t.trace:3", "unknown colour format 'rgb5'"});
  expect_replay_error(kHead + "draw_pixels 0 16 rgba8\nend\n", {"t.trace:3", "image size 0x16"});
  expect_replay_error(kHead + "draw_pixels 2 1 rgba8 1 2\nend\n", {"t.trace:3", "draw_pixels: the image is 2x1"});
  expect_replay_error(kHead + "copy_color_to_depth 0 5 0\nend\n", {"t.trace:3", "channel 5"});
  expect_replay_error(kHead + "end_fragment_capture\nend\n", {"t.trace:3", "no capture is active"});
}

// The hw line's ranges, keys given twice or left out, long words, NaN and infinity in matrix and
// vector calls, bad escapes, negative counts: each refused with FILE:LINE, the call and the value.
TEST(Trace, HardenedInputIsRefusedNamingTheLineAndTheValue) {
  expect_replay_error(head_with("height", "height=0") + "end\n", {"t.trace:2: hw: ", "height = 0"});
  expect_replay_error(head_with("tile_size", "tile_size=3") + "end\n", {"t.trace:2: hw: ", "tile_size = 3"});
  expect_replay_error(head_with("threads", "threads=999") + "end\n", {"t.trace:2: hw: ", "threads = 999"});
  expect_replay_error(head_with("width", "width=16 width=32") + "end\n",
                      {"t.trace:2: hw: ", "the key 'width' is given twice"});
  expect_replay_error(head_with("max_shininess", "") + "end\n", {"t.trace:2: hw: ", "max_shininess", "missing"});
  expect_replay_error(head_with("stencil_bits", "") + "end\n", {"t.trace:2: hw: ", "stencil_bits"});

  // A long word is quoted by its first 40 characters and its length, never whole (a word within
  // the limits: kMaxTraceWordBytes, and kMaxTraceHeaderLineBytes for the hw line).
  const std::string word(60000, 'x');
  const std::string shown = std::string(40, 'x') + "... (60000 characters)";
  for (const std::string& text :
       {kHead + word + "\nend\n", kHead + "viewport 0 0 " + word + " 1\nend\n",
        kHead + "color 1 " + word + " 0 1\nend\n", kHead + "depth_function 0 " + word + "\nend\n",
        head_with("width", "width=" + word) + "end\n", head_with("width", word + "=1") + "end\n"}) {
    try {
      replay_text(text);
      ADD_FAILURE() << "expected an error";
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(shown), std::string::npos) << msg.substr(0, 300);
      EXPECT_LT(msg.size(), 600u) << msg.substr(0, 300);
    }
  }

  // NaN and infinity in every matrix and vector call, as in vertex positions.
  const std::string nan16 = "nan 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1";
  expect_replay_error(kHead + "load_matrix " + nan16 + "\nend\n",
                      {"t.trace:3", "load_matrix", "entry (row 0, column 0) is not finite"});
  expect_replay_error(kHead + "matrix_mode texture\nload_matrix 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 inf\nend\n",
                      {"t.trace:4", "load_matrix", "(row 3, column 3) is not finite (inf)"});
  expect_replay_error(kHead + "mult_matrix " + nan16 + "\nend\n", {"t.trace:3", "mult_matrix", "not finite"});
  expect_replay_error(
      kHead + "perspective 45 1e-45 1 10\nend\n",
      {"t.trace:3", "perspective: the matrix it makes has an entry (row 0, column 0) is not finite (inf)"});
  expect_replay_error(kHead + "ortho nan 1 0 1 -1 1\nend\n", {"t.trace:3", "ortho", "left is not finite"});
  expect_replay_error(kHead + "perspective 45 1 0.5 inf\nend\n", {"t.trace:3", "perspective", "far is not finite"});
  expect_replay_error(kHead + "rotate 30 0 0 0\nend\n", {"t.trace:3", "rotate", "has no direction"});
  expect_replay_error(kHead + "rotate nan 0 0 1\nend\n", {"t.trace:3", "rotate", "the angle is not finite"});
  expect_replay_error(kHead + "translate 0 nan 0\nend\n", {"t.trace:3", "translate", "component 1 is not finite"});
  expect_replay_error(kHead + "look_at 1 2 3 1 2 3 0 1 0\nend\n", {"t.trace:3", "look_at", "same point"});
  expect_replay_error(kHead + "look_at 0 0 5 0 0 0 0 0 1\nend\n", {"t.trace:3", "look_at", "along the line of sight"});
  for (const char* call : {"color", "clear_color", "clear_accum", "blend_color", "fog_color"})
    expect_replay_error(kHead + call + " 1 0 -inf 1\nend\n", {"t.trace:3", call, "component 2 is not finite"});
  expect_replay_error(kHead + "texture_env modulate 0 0 0 nan\nend\n", {"t.trace:3", "texture_env", "not finite"});
  expect_replay_error(kHead + "fog_range 0 inf\nend\n", {"t.trace:3", "fog_range", "end is not finite"});
  expect_replay_error(kHead + "fog_density nan\nend\n", {"t.trace:3", "fog_density", "not finite"});

  expect_replay_error(kHead + "begin_pass scene \"a\\qb\"\nend\n", {"t.trace:3", "bad escape '\\q'"});
  expect_replay_error(kHead + "require \"t\" -1 0 1 0 0\nend\n", {"t.trace:3", "require", "the count -1 is negative"});
  expect_replay_error(kHead + "require \"t\" 1 -8 1 0 0\nend\n", {"t.trace:3", "argument 3", "-8 is negative"});
  expect_replay_error(kHead + "clear 16384\nend\n", {"t.trace:3", "clear", "unknown clear bits 0x4000 in 0x4000"});
  expect_replay_error(kHead + "clear 17\nend\n", {"unknown clear bits 0x10 in 0x11"});

  // Viewport and scissor origins in GL's bounds range; a scissor's size is not negative.
  expect_replay_error(kHead + "viewport 2147483600 0 16 16\nend\n",
                      {"t.trace:3", "viewport", "origin (2147483600, 0)"});
  expect_replay_error(kHead + "scissor 0 -2147483600 16 16\nend\n",
                      {"t.trace:3", "scissor", "out of range [-32768, 32768]"});
  expect_replay_error(kHead + "scissor 0 0 -1 16\nend\n", {"t.trace:3", "scissor", "size -1x16 is negative"});
  EXPECT_NO_THROW(replay_text(kHead + "viewport -32768 32768 16 16\nscissor 32768 -32768 2147483647 2147483647\n"
                                      "scissor_enable 1\nclear 1\nend\n"));
}

TEST(Trace, ReplayUnderTooFewStencilBitsNamesTheCall) {
  HardwareConfig hw;
  hw.width = 64;
  hw.height = 48;
  const auto [text, hash] = record_demo(hw, DemoSettings{});
  ReplayOptions opt;
  opt.hw_overrides = {{"stencil_bits", "1"}};
  try {
    replay_text(text, opt);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("t.trace:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("require"), std::string::npos) << msg;
    EXPECT_NE(msg.find("4 stencil bits"), std::string::npos) << msg;
  }
  // Without the technique's declaration, the stencil call itself is refused.
  std::string stripped;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("require", 0) != 0) stripped += line + "\n";
  try {
    replay_text(stripped, opt);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("clear_stencil: value 4 exceeds the 1 stencil bits"), std::string::npos)
        << e.what();
  }
}

// Expects replay of `text` under `opt` to fail with a message containing every part, short.
void expect_replay_error_with(const std::string& text, const ReplayOptions& opt,
                              std::initializer_list<const char*> parts) {
  try {
    replay_text(text, opt);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
    EXPECT_LT(msg.size(), 600u) << msg.substr(0, 300);
  }
}

// The limits of docs/trace.md "Limits": a word, a header line, a line and a call's arrays against
// the memory budget, each refused naming the line and the limit before anything is allocated.
TEST(Trace, WordsLinesAndArraysBeyondTheirLimitsAreRefused) {
  const std::string long_word(kMaxTraceWordBytes + 1, '7');
  expect_replay_error(
      kHead + "viewport 0 0 " + long_word + " 1\nend\n",
      {"t.trace:3", "is longer than 65536 bytes, the most a trace word may have", "(65537 characters)"});
  expect_replay_error(kHead + "begin_pass scene \"" + long_word + "\"\nend_pass\nend\n",
                      {"t.trace:3", "the most a trace word may have"});
  // An unterminated string is refused at the word limit, not read to the end of the line.
  expect_replay_error(kHead + "begin_pass scene \"" + long_word + long_word + "\nend\n",
                      {"t.trace:3", "the most a trace word may have"});
  // A word just within the limit is a word (here: a label).
  EXPECT_NO_THROW(
      replay_text(kHead + "begin_pass scene \"" + std::string(kMaxTraceWordBytes - 2, 'a') + "\"\nend_pass\nend\n"));
  // The header lines: the first line of /dev/zero is refused after 64 KiB.
  expect_replay_error(std::string(kMaxTraceHeaderLineBytes + 10, '\0'),
                      {"t.trace:1", "the line is longer than 64 KiB, the most the header line may have"});
  expect_replay_error(std::string(kTraceMagic) + " 1\nhw " + std::string(kMaxTraceHeaderLineBytes, 'w'),
                      {"t.trace:2", "the most the header line may have"});

  // Under a budget: the framebuffer (16x16, one tile of 64x64: 2 colour buffers, 2 Z buffers,
  // 8 stencil bits, int16 accumulation: 104 KiB) is taken first; a line gets the rest.
  HardwareConfig hw;
  hw.width = hw.height = 16;
  hw.tile_size = 64;
  ASSERT_EQ(framebuffer_memory(hw).bytes, uint64_t{64 * 64 * (4 + 4 + 4 + 4 + 2 + 8)});
  const std::string head = head_with("tile_size", "tile_size=64");
  ReplayOptions opt;
  opt.budget.max_bytes = 200000;
  opt.budget.name = "the test's budget";
  std::string draw = "draw_triangles 30000 0 0 0";  // 90,000 values: a 180 KB line
  for (int i = 0; i < 90000; ++i) draw += " 0";
  expect_replay_error_with(head + draw + " 0\nend\n", opt,
                           {"t.trace:3: the line is longer than what the test's budget (195.3 KiB) leaves beside "
                            "the framebuffer (104 KiB): 91.3 KiB; raise the test's budget"});
  opt.budget.max_bytes = 800000;  // the line fits; its arrays three times (360 KB x 3) do not
  expect_replay_error_with(head + draw + " 0\nend\n", opt,
                           {"t.trace:3: draw_triangles: the call needs", "30000 vertices of 3 floats",
                            "but the test's budget (781.2 KiB) leaves 677.2 KiB beside the framebuffer (104 KiB)"});
  opt.budget.max_bytes = 4000000;
  EXPECT_NO_THROW(replay_text(head + draw + " 0\nend\n", opt));

  // The caller's hook sees the configuration before the Context exists; its error stops replay,
  // and the bytes it returns are what the lines do not get.
  opt.before_context = [](const HardwareConfig& used) -> uint64_t {
    if (used.width > 8) throw Error("the hook refuses " + std::to_string(used.width));
    return 3900000;
  };
  expect_replay_error_with(head + "end\n", opt, {"the hook refuses 16"});
  opt.hw_overrides = {{"width", "8"}};
  expect_replay_error_with(head + draw + " 0\nend\n", opt,
                           {"t.trace:3: the line is longer than what the test's budget (3.8 MiB) leaves beside the "
                            "framebuffer (3.7 MiB)"});
}

TEST(Trace, ReplayUnderAnotherBudgetRendersAndWarnsWhereQueriesDiffer) {
  HardwareConfig hw;
  hw.width = 64;
  hw.height = 48;
  const auto [text, hash] = record_demo(hw, DemoSettings{});
  ReplayOptions opt;
  opt.hw_overrides = {{"depth_format", "fixed16"}, {"stencil_bits", "4"}};
  ReplayResult r = replay_text(text, opt);
  EXPECT_EQ(r.used.depth_format, DepthFormat::Fixed16);
  EXPECT_EQ(r.recorded.depth_format, DepthFormat::Fixed24);
  opt.hw_overrides = {{"width", "80"}};
  r = replay_text(text, opt);
  EXPECT_FALSE(r.warnings.empty());  // more pixels, other query counts
}

}  // namespace
}  // namespace onyx
