#include "bench/peer/workloads.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "bench/random.hpp"
#include "scenes/bundled.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/frame/settings.hpp"

namespace onyx::peer {
namespace {

// Repeated full-screen operations per body run (W1, W2, W6): enough pixels to time.
constexpr int kFullScreenRepeats = 16;
constexpr size_t kSmallTriangles = 200'000;  // W3
constexpr int kTinyPasses = 20'000;          // W4, W4b
constexpr int kAccumulations = 20;           // W5
constexpr float kLeg = 4.0f;                 // the small triangles' legs, pixels: area 8

using Random = bench::SplitMix64;

// The W7 scenes and the settings that keep each in the GL subset.
struct SceneChoice {
  const char* name;
  std::vector<std::pair<std::string, std::string>> settings;
  const char* why;
};
const SceneChoice kScenes[] = {
    {"shadows", {}, "default settings"},
    {"brdf", {}, "default settings"},
    {"mirrors",
     {{"specular.enabled", "off"}},
     "specular.enabled=off: the mirror recursion counts in the stencil with applystencil INC, DEC and EQUAL"},
    {"frosted",
     {{"specular.enabled", "off"}},
     "specular.enabled=off: refraction needs image_transform and translucency fog_plane"},
};

DecodedTrace decode_text(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  return decode_trace(in, name);
}

// Records setup and body on one Context, as two traces.
template <typename Setup, typename Body>
void record(Workload& w, const HardwareConfig& hw, Setup&& setup, Body&& body) {
  Context ctx(hw);
  std::ostringstream setup_text, body_text;
  ctx.start_trace(setup_text);
  setup(ctx);
  ctx.stop_trace();
  ctx.start_trace(body_text);
  body(ctx);
  ctx.stop_trace();
  w.setup = decode_text(setup_text.str(), w.name + " (setup)");
  w.body = decode_text(body_text.str(), w.name);
}

// A quad over the whole viewport in clip space (identity matrices), its depth the plane
// z_ndc = zx x + zy y + z0: two triangles sharing the diagonal from (1, -1) to (-1, 1).
struct Quad {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec4> colors;
  std::vector<uint32_t> indices{0, 1, 2, 0, 2, 3};
  Quad(float z0, float zx, float zy) {
    for (const glm::vec2 p : {glm::vec2(-1, -1), glm::vec2(1, -1), glm::vec2(1, 1), glm::vec2(-1, 1)})
      positions.emplace_back(p.x, p.y, z0 + zx * p.x + zy * p.y);
  }
  void draw(Context& ctx) const {
    VertexInput v;
    v.positions = positions;
    v.colors = colors;
    ctx.draw_triangles(v, indices);
  }
};

// Pixel coordinates: x, y in pixels, z in [-1, 1] towards the viewer.
void pixel_ortho(Context& ctx, const HardwareConfig& hw) {
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.ortho(0.0f, static_cast<float>(hw.width), 0.0f, static_cast<float>(hw.height), -1.0f, 1.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
}

// Window coordinates, colour, Z and stencil cleared, depth ALWAYS without writes, the stencil
// on: the setup of the workloads whose stencil marks what each primitive covers (W4, L1, L2).
void stencil_marking(Context& ctx, const HardwareConfig& hw) {
  pixel_ortho(ctx, hw);
  ctx.clear_color(glm::vec4(0.0f));
  ctx.clear_stencil(0);
  ctx.clear(kClearColor | kClearDepth | kClearStencil);
  ctx.depth_function(0, CompareFunc::Always);
  ctx.depth_write(Context::kNoBuffer);
  ctx.stencil_enable(true);
}

// Right triangles with kLeg-pixel legs at random sub-pixel positions over the viewport, each
// vertex its own colour (Gouraud) and its own depth on a gentle slope.
struct SmallTriangles {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec4> colors;
  SmallTriangles(size_t n, const HardwareConfig& hw, uint64_t seed) {
    Random r{seed};
    positions.reserve(3 * n);
    colors.reserve(3 * n);
    const float w = static_cast<float>(hw.width) - kLeg, h = static_cast<float>(hw.height) - kLeg;
    for (size_t i = 0; i < n; ++i) {
      const float x = r.unit() * w, y = r.unit() * h, z = r.unit() * 1.6f - 0.8f;
      const float dz = (r.unit() - 0.5f) * 0.1f;
      positions.emplace_back(x, y, z);
      positions.emplace_back(x + kLeg, y, z + dz);
      positions.emplace_back(x, y + kLeg, z - dz);
      for (int k = 0; k < 3; ++k) colors.emplace_back(r.unit(), r.unit(), r.unit(), 1.0f);
    }
  }
  // The first n triangles in window coordinates (the pixel ortho maps x, y onto them).
  std::vector<std::array<glm::vec2, 3>> window(size_t n) const {
    std::vector<std::array<glm::vec2, 3>> out;
    for (size_t i = 0; i < n; ++i)
      out.push_back({glm::vec2(positions[3 * i]), glm::vec2(positions[3 * i + 1]), glm::vec2(positions[3 * i + 2])});
    return out;
  }
  // Their window depths: the pixel ortho's near -1 and far 1 put eye z at (1 - z) / 2.
  std::vector<std::array<float, 3>> window_z(size_t n) const {
    std::vector<std::array<float, 3>> out;
    for (size_t i = 0; i < n; ++i) {
      std::array<float, 3> z;
      for (size_t k = 0; k < 3; ++k) z[k] = (1.0f - positions[3 * i + k].z) * 0.5f;
      out.push_back(z);
    }
    return out;
  }
};

void w1(Workload& w, const HardwareConfig& hw) {
  w.description = std::to_string(kFullScreenRepeats) +
                  " full-screen quads: depth LESS against a cleared Z, no Z write, colour writes off, stencil ALWAYS "
                  "with INCR_WRAP on depth pass (shadow-volume counting)";
  w.unit = RateUnit::Gpixel;
  w.amount = static_cast<double>(kFullScreenRepeats) * hw.width * hw.height;
  const Quad quad(0.25f, 0.0f, 0.0f);
  record(
      w, hw,
      [&](Context& ctx) {
        ctx.clear_depth(1.0);
        ctx.clear_stencil(0);
        ctx.clear(kClearDepth | kClearStencil);
        ctx.color_mask(false, false, false, false);
        ctx.depth_function(0, CompareFunc::Less);
        ctx.depth_write(Context::kNoBuffer);
        ctx.stencil_enable(true);
        ctx.stencil_func(CompareFunc::Always, 0, 0xFFu);
        ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::IncrWrap);
        ctx.finish();
      },
      [&](Context& ctx) {
        for (int i = 0; i < kFullScreenRepeats; ++i) quad.draw(ctx);
        ctx.finish();
      });
}

void w2(Workload& w, const HardwareConfig& hw) {
  w.description = "depth laid once (a sloped full-screen quad), then " + std::to_string(kFullScreenRepeats) +
                  " quads with depth EQUAL, no Z write, blend ONE, ONE, a constant colour (light accumulation)";
  w.unit = RateUnit::Gpixel;
  w.amount = static_cast<double>(kFullScreenRepeats) * hw.width * hw.height;
  const Quad quad(0.1f, 0.3f, 0.2f);
  record(
      w, hw,
      [&](Context& ctx) {
        ctx.clear_color(glm::vec4(0.0f));
        ctx.clear_depth(1.0);
        ctx.clear(kClearColor | kClearDepth);
        ctx.color_mask(false, false, false, false);
        ctx.depth_function(0, CompareFunc::Less);
        ctx.depth_write(0);
        quad.draw(ctx);
        ctx.color_mask(true, true, true, true);
        ctx.depth_function(0, CompareFunc::Equal);
        ctx.depth_write(Context::kNoBuffer);
        ctx.blend_function(BlendFactor::One, BlendFactor::One);
        ctx.color(glm::vec4(0.02f, 0.03f, 0.05f, 0.01f));
        ctx.finish();
      },
      [&](Context& ctx) {
        for (int i = 0; i < kFullScreenRepeats; ++i) quad.draw(ctx);
        ctx.finish();
      });
}

void w3(Workload& w, const HardwareConfig& hw) {
  w.description =
      std::to_string(kSmallTriangles) +
      " triangles of 8 pixels (4-pixel legs) at random sub-pixel positions, depth LESS with writes, Gouraud "
      "colour, one draw";
  w.unit = RateUnit::Mtri;
  w.amount = static_cast<double>(kSmallTriangles);
  const SmallTriangles tris(kSmallTriangles, hw, 12345);
  w.triangles = tris.window(kSmallTriangles);
  w.triangle_z = tris.window_z(kSmallTriangles);
  record(
      w, hw,
      [&](Context& ctx) {
        pixel_ortho(ctx, hw);
        ctx.clear_color(glm::vec4(0.0f));
        ctx.clear_depth(1.0);
        ctx.clear(kClearColor | kClearDepth);
        ctx.depth_function(0, CompareFunc::Less);
        ctx.depth_write(0);
        ctx.finish();
      },
      [&](Context& ctx) {
        VertexInput v;
        v.positions = tris.positions;
        v.colors = tris.colors;
        ctx.draw_triangles(v);
        ctx.finish();
      });
}

// W4 and W4b: a tiny pass is one stencil-function change and one small triangle; the triangle
// writes the pass's reference into the stencil where it covers (REPLACE), its colour into colour.
void w4(Workload& w, const HardwareConfig& hw, bool scoped) {
  w.description = std::to_string(kTinyPasses) +
                  " tiny passes, each a stencil-function change (ALWAYS, ref = pass mod 256, REPLACE) and one 8-pixel "
                  "triangle" +
                  (scoped ? ", each inside begin_pass / end_pass" : "") + "; one finish at the end";
  w.unit = RateUnit::UsPerPass;
  w.amount = kTinyPasses;
  const SmallTriangles tris(kTinyPasses, hw, 777);
  w.triangles = tris.window(kTinyPasses);
  w.triangle_z = tris.window_z(kTinyPasses);
  record(
      w, hw,
      [&](Context& ctx) {
        stencil_marking(ctx, hw);
        ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Replace);
        ctx.finish();
      },
      [&](Context& ctx) {
        for (int i = 0; i < kTinyPasses; ++i) {
          if (scoped) ctx.begin_pass(PassKind::Stencil, "tiny");
          ctx.stencil_func(CompareFunc::Always, static_cast<uint32_t>(i) & 0xFFu, 0xFFu);
          VertexInput v;
          v.positions = std::span(tris.positions).subspan(3 * static_cast<size_t>(i), 3);
          v.colors = std::span(tris.colors).subspan(3 * static_cast<size_t>(i), 3);
          ctx.draw_triangles(v);
          if (scoped) ctx.end_pass();
        }
        ctx.finish();
      });
}

void w5(Workload& w, const HardwareConfig& hw) {
  w.description = "a Gouraud gradient over the screen, then " + std::to_string(kAccumulations) + " ACCUMULATE of 1/" +
                  std::to_string(kAccumulations) + " and one RETURN (1)";
  w.unit = RateUnit::Gpixel;
  w.amount = static_cast<double>(kAccumulations + 1) * hw.width * hw.height;
  Quad quad(0.0f, 0.0f, 0.0f);
  quad.colors = {
      {0.0f, 0.0f, 0.0f, 1.0f}, {1.0f, 0.0f, 0.5f, 1.0f}, {1.0f, 1.0f, 1.0f, 1.0f}, {0.0f, 1.0f, 0.5f, 1.0f}};
  record(
      w, hw,
      [&](Context& ctx) {
        ctx.clear_color(glm::vec4(0.0f));
        ctx.clear(kClearColor | kClearDepth);
        ctx.depth_function(0, CompareFunc::Always);
        quad.draw(ctx);
        ctx.accumulate(AccumOp::Clear, 0.0f);
        ctx.finish();
      },
      [&](Context& ctx) {
        for (int i = 0; i < kAccumulations; ++i) ctx.accumulate(AccumOp::Accumulate, 1.0f / kAccumulations);
        ctx.accumulate(AccumOp::Return, 1.0f);
        ctx.finish();
      });
}

// W5b: accumulation of different images (W5 accumulates one image, which every rounding rule
// returns unchanged): a gradient quad whose colours move with each frame.
void w5b(Workload& w, const HardwareConfig& hw) {
  w.description = std::to_string(kAccumulations) + " different Gouraud gradients, each drawn and accumulated with 1/" +
                  std::to_string(kAccumulations) + ", then one RETURN (1)";
  w.unit = RateUnit::Gpixel;
  w.amount = static_cast<double>(2 * kAccumulations + 1) * hw.width * hw.height;
  std::vector<Quad> quads;
  for (int i = 0; i < kAccumulations; ++i) {
    Quad q(0.0f, 0.0f, 0.0f);
    const float t = static_cast<float>(i) / kAccumulations;
    auto wave = [t](float a) { return 0.5f + 0.5f * std::sin(6.2831853f * (a + t)); };
    q.colors = {{wave(0.0f), wave(0.3f), wave(0.6f), 1.0f},
                {wave(0.25f), wave(0.55f), wave(0.85f), 0.5f},
                {wave(0.5f), wave(0.8f), wave(0.1f), 1.0f},
                {wave(0.75f), wave(0.05f), wave(0.35f), 0.25f}};
    quads.push_back(q);
  }
  record(
      w, hw,
      [&](Context& ctx) {
        ctx.clear_color(glm::vec4(0.0f));
        ctx.clear(kClearColor | kClearDepth);
        ctx.depth_function(0, CompareFunc::Always);
        ctx.accumulate(AccumOp::Clear, 0.0f);
        ctx.finish();
      },
      [&](Context& ctx) {
        for (const Quad& q : quads) {
          q.draw(ctx);
          ctx.accumulate(AccumOp::Accumulate, 1.0f / kAccumulations);
        }
        ctx.accumulate(AccumOp::Return, 1.0f);
        ctx.finish();
      });
}

// F1: the fixed-function shading units together: a tessellated floor in perspective, lit per
// vertex by a spot light (Blinn specular), textured (a bilinear checker, MODULATE) and fogged
// (EXP2 on the eye distance).
void f1(Workload& w, const HardwareConfig& hw) {
  constexpr int kGrid = 48;
  std::vector<glm::vec3> pos, nrm;
  std::vector<glm::vec4> tex;
  std::vector<uint32_t> idx;
  for (int j = 0; j <= kGrid; ++j)
    for (int i = 0; i <= kGrid; ++i) {
      const float u = static_cast<float>(i) / kGrid, v = static_cast<float>(j) / kGrid;
      pos.emplace_back(-6.0f + 12.0f * u, -1.0f + 0.15f * std::sin(9.0f * u) * std::cos(7.0f * v), -1.0f - 14.0f * v);
      nrm.push_back(glm::normalize(glm::vec3(-0.2f * std::cos(9.0f * u), 1.0f, 0.1f * std::sin(7.0f * v))));
      tex.emplace_back(4.0f * u, 6.0f * v, 0.0f, 1.0f);
    }
  for (int j = 0; j < kGrid; ++j)
    for (int i = 0; i < kGrid; ++i) {
      const uint32_t a = static_cast<uint32_t>(j * (kGrid + 1) + i), b = a + 1, c = a + kGrid + 1, d = c + 1;
      for (uint32_t k : {a, b, d, a, d, c}) idx.push_back(k);
    }
  Texture checker;
  checker.width = checker.height = 64;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const bool on = ((x / 8) + (y / 8)) % 2 == 0;
      const uint32_t r = on ? 230u : 40u, g = on ? 200u : 60u, b = on ? 160u : 90u;
      checker.texels.push_back(r | (g << 8) | (b << 16) | (255u << 24));
    }
  w.description = "a tessellated floor in perspective (" + std::to_string(idx.size() / 3) +
                  " triangles): a spot light with Blinn specular per vertex, a bilinear checker texture (MODULATE), "
                  "EXP2 fog on the eye distance";
  w.unit = RateUnit::Frames;
  w.amount = 1.0;
  record(
      w, hw,
      [&](Context& ctx) {
        ctx.matrix_mode(MatrixMode::Projection);
        ctx.load_identity();
        ctx.perspective(55.0f, static_cast<float>(hw.width) / static_cast<float>(hw.height), 0.5f, 40.0f);
        ctx.matrix_mode(MatrixMode::ModelView);
        ctx.load_identity();
        ctx.look_at(glm::vec3(0.0f, 1.2f, 1.5f), glm::vec3(0.0f, -0.6f, -6.0f), glm::vec3(0.0f, 1.0f, 0.0f));
        ctx.clear_color(glm::vec4(0.5f, 0.55f, 0.6f, 1.0f));
        ctx.clear(kClearColor | kClearDepth);
        ctx.depth_function(0, CompareFunc::Less);
        ctx.depth_write(0);
        ctx.lighting_enable(true);
        ctx.light_enable(0, true);
        ctx.light_position(0, glm::vec4(1.0f, 3.0f, -4.0f, 1.0f));
        ctx.light_color(0, glm::vec4(0.05f, 0.05f, 0.05f, 1.0f), glm::vec4(1.0f, 0.95f, 0.85f, 1.0f),
                        glm::vec4(1.0f, 1.0f, 1.0f, 1.0f));
        ctx.light_spot(0, glm::vec3(-0.1f, -1.0f, -0.2f), 6.0f, 50.0f);
        ctx.light_attenuation(0, 0.6f, 0.05f, 0.01f);
        ctx.light_model_local_viewer(true);
        Material m;
        m.ambient = glm::vec4(0.3f, 0.3f, 0.3f, 1.0f);
        m.diffuse = glm::vec4(0.8f, 0.8f, 0.8f, 1.0f);
        m.specular = glm::vec4(0.5f, 0.5f, 0.5f, 1.0f);
        m.shininess = 24.0f;
        ctx.material(MaterialFace::FrontAndBack, m);
        ctx.texture_image(checker);
        ctx.texture_filter(TexFilter::Bilinear);
        ctx.texture_wrap(TexWrap::Repeat, TexWrap::Repeat);
        ctx.texture_env(TexEnv::Modulate, glm::vec4(0.0f));
        ctx.texture_enable(true);
        ctx.fog_enable(true);
        ctx.fog_mode(FogMode::Exp2);
        ctx.fog_density(0.09f);
        ctx.fog_color(glm::vec4(0.5f, 0.55f, 0.6f, 1.0f));
        ctx.finish();
      },
      [&](Context& ctx) {
        VertexInput v;
        v.positions = pos;
        v.normals = nrm;
        v.texcoords = tex;
        ctx.draw_triangles(v, idx);
        ctx.read_color(0);
      });
}

void w6(Workload& w, const HardwareConfig& hw) {
  w.description = std::to_string(kFullScreenRepeats) + " clears of Z (to 0.5) and stencil (to 0x5A) together";
  w.unit = RateUnit::Gpixel;
  w.amount = static_cast<double>(kFullScreenRepeats) * hw.width * hw.height;
  record(
      w, hw,
      [&](Context& ctx) {
        ctx.clear_depth(0.5);
        ctx.clear_stencil(0x5Au);
        ctx.finish();
      },
      [&](Context& ctx) {
        for (int i = 0; i < kFullScreenRepeats; ++i) ctx.clear(kClearDepth | kClearStencil);
        ctx.finish();
      });
}

void w7(Workload& w, const HardwareConfig& hw, const SceneChoice& scene) {
  RenderSettings settings;
  std::string set;
  for (const auto& [k, v] : scene.settings) {
    apply_setting(settings, k, v);
    set += " --set " + k + "=" + v;
  }
  w.description = std::string("the frame `onyx render ") + scene.name + set +
                  " --hw depth_buffers=1 --hw color_buffers=1 --trace` records (" + scene.why + ")";
  w.unit = RateUnit::Frames;
  w.amount = 1.0;
  const Scene loaded = load_gltf(resolve_scene(scene.name));
  record(
      w, hw, [](Context&) {},
      [&](Context& ctx) {
        render_scene(ctx, loaded, settings);
        ctx.read_color(0);
      });
}

// The lines' state: pixel coordinates, each line adding one to the stencil where it lands (INCR),
// so the stencil counts the hits of every pixel; colour white.
void record_lines(Workload& w, const HardwareConfig& hw, const std::vector<glm::vec3>& pos) {
  w.lines = pos.size() / 2;
  for (size_t i = 0; i + 1 < pos.size(); i += 2) w.segments.push_back({glm::vec2(pos[i]), glm::vec2(pos[i + 1])});
  w.unit = RateUnit::Mline;
  w.amount = static_cast<double>(w.lines);
  record(
      w, hw,
      [&](Context& ctx) {
        stencil_marking(ctx, hw);
        ctx.stencil_func(CompareFunc::Always, 0, 0xFFu);
        ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Incr);
        ctx.color(glm::vec4(1.0f));
        ctx.finish();
      },
      [&](Context& ctx) {
        VertexInput v;
        v.positions = pos;
        ctx.draw_lines(v);
        ctx.finish();
      });
}

// L1: axis-aligned one-pixel lines with their ends on pixel centres, drawn up, down, right and
// left in turn: where GL's diamond-exit rule (the first end's pixel, not the last's) and onyx's
// end rule part.
void l1(Workload& w, const HardwareConfig& hw) {
  std::vector<glm::vec3> pos;
  const int len = std::max(2, std::min(hw.width, hw.height) / 4);
  const float a = 1.5f, b = a + static_cast<float>(len);
  for (int i = 0; 4 * i + 2 < hw.width; ++i) {  // vertical, in the lower half, every 4 columns
    const float x = static_cast<float>(4 * i + 1) + 0.5f;
    pos.emplace_back(x, i % 2 ? b : a, 0.0f);
    pos.emplace_back(x, i % 2 ? a : b, 0.0f);
  }
  for (int j = 0; hw.height / 2 + 4 * j + 2 < hw.height; ++j) {  // horizontal, in the upper half
    const float y = static_cast<float>(hw.height / 2 + 4 * j + 1) + 0.5f;
    pos.emplace_back(j % 2 ? b : a, y, 0.0f);
    pos.emplace_back(j % 2 ? a : b, y, 0.0f);
  }
  w.description = std::to_string(pos.size() / 2) +
                  " axis-aligned one-pixel lines, ends on pixel centres, drawn up, down, right and left in turn; the "
                  "stencil counts each pixel's hits";
  record_lines(w, hw, pos);
}

// L2: one-pixel lines that are not axis-aligned: diagonals and lines between random points.
void l2(Workload& w, const HardwareConfig& hw) {
  std::vector<glm::vec3> pos;
  const float len = static_cast<float>(std::max(2, std::min(hw.width, hw.height) / 8));
  Random r{99};
  const float w_px = static_cast<float>(hw.width), h_px = static_cast<float>(hw.height);
  for (int i = 0; i < 256; ++i) {
    const glm::vec3 p(r.unit() * w_px, r.unit() * h_px, 0.0f);
    const glm::vec3 q = i < 64 ? p + glm::vec3(len * ((i & 1) ? 1.0f : -1.0f), len * ((i & 2) ? 1.0f : -1.0f), 0.0f)
                               : glm::vec3(r.unit() * w_px, r.unit() * h_px, 0.0f);
    pos.push_back(p);
    pos.push_back(q);
  }
  w.description = std::to_string(pos.size() / 2) +
                  " one-pixel lines that are not axis-aligned (64 diagonals, the rest between random points); the "
                  "stencil counts each pixel's hits";
  record_lines(w, hw, pos);
}

}  // namespace

std::vector<std::string> workload_names() {
  std::vector<std::string> n = {"W1", "W2", "W3", "W4", "W4b", "W5", "W5b", "W6"};
  for (const SceneChoice& s : kScenes) n.push_back(std::string("W7-") + s.name);
  n.push_back("F1");
  n.push_back("L1");
  n.push_back("L2");
  return n;
}

std::vector<std::string> resolve_workload_names(const std::vector<std::string>& names) {
  const std::vector<std::string> all = workload_names();
  std::vector<std::string> out;
  for (const std::string& n : names) {
    if (n == "W7") {
      for (const std::string& a : all)
        if (a.rfind("W7-", 0) == 0) out.push_back(a);
    } else if (std::find(all.begin(), all.end(), n) != all.end()) {
      out.push_back(n);
    } else {
      std::string list;
      for (const std::string& a : all) list += (list.empty() ? "" : ", ") + a;
      throw Error("unknown workload '" + n + "' (expected W7 or one of " + list + ")");
    }
  }
  return out;
}

HardwareConfig peer_hardware(int width, int height, int threads) {
  HardwareConfig hw;
  hw.width = width;
  hw.height = height;
  hw.threads = threads;
  hw.color_format = ColorFormat::RGBA8;
  hw.color_buffers = 1;
  hw.depth_buffers = 1;
  hw.depth_format = DepthFormat::Fixed24;
  hw.stencil_bits = 8;
  hw.accum_format = AccumFormat::Int16;
  hw.validate();
  return hw;
}

Workload make_workload(const std::string& name, const HardwareConfig& hw) {
  Workload w;
  w.name = name;
  if (name == "W1") w1(w, hw);
  else if (name == "W2") w2(w, hw);
  else if (name == "W3") w3(w, hw);
  else if (name == "W4") w4(w, hw, false);
  else if (name == "W4b") w4(w, hw, true);
  else if (name == "W5") w5(w, hw);
  else if (name == "W5b") w5b(w, hw);
  else if (name == "F1") f1(w, hw);
  else if (name == "W6") w6(w, hw);
  else if (name == "L1") l1(w, hw);
  else if (name == "L2") l2(w, hw);
  else {
    for (const SceneChoice& s : kScenes)
      if (name == std::string("W7-") + s.name) {
        w7(w, hw, s);
        return w;
      }
    throw Error("unknown workload '" + name + "'");
  }
  return w;
}

Workload trace_workload(const std::string& path) {
  Workload w;
  w.name = path;
  w.description = "the trace " + path;
  w.unit = RateUnit::Frames;
  w.amount = 1.0;
  w.body = decode_trace_file(path);
  w.setup.name = path + " (setup)";
  w.setup.hardware = w.body.hardware;
  return w;
}

std::string unit_name(RateUnit u) {
  switch (u) {
    case RateUnit::Gpixel: return "Gpixel/s";
    case RateUnit::Mtri: return "Mtri/s";
    case RateUnit::Mline: return "Mline/s";
    case RateUnit::UsPerPass: return "us/pass";
    case RateUnit::Frames: return "frames/s";
  }
  return "";
}

double rate_of(const Workload& w, double seconds) {
  switch (w.unit) {
    case RateUnit::Gpixel: return w.amount / seconds * 1e-9;
    case RateUnit::Mtri:
    case RateUnit::Mline: return w.amount / seconds * 1e-6;
    case RateUnit::UsPerPass: return seconds * 1e6 / w.amount;
    case RateUnit::Frames: return w.amount / seconds;
  }
  return 0.0;
}

double speed_of(const Workload& w, double seconds) {
  const double r = rate_of(w, seconds);
  return w.unit == RateUnit::UsPerPass ? 1.0 / r : r;
}

}  // namespace onyx::peer
