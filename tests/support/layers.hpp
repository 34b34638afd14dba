// Transparency test scenes of screen-aligned quads and their exact sorted composite, computed
// in double from the quads themselves (no pipeline arithmetic): the reference that the
// comparator methods (dual peeling, WBOIT) are measured against; tests/ftb_test.cpp peels the
// same scene. Also the framebuffer and the runs those two methods' tests share.
#pragma once

#include <algorithm>
#include <array>
#include <vector>

#include <gtest/gtest.h>

#include "techniques/transparency.hpp"
#include "tests/support/quad.hpp"

namespace onyx::test {

constexpr int kLayersW = 48, kLayersH = 40;

struct Layers {
  std::vector<Quad> opaque;
  std::vector<Quad> transparent;
};

// k staggered quads at distinct depths, not submitted in depth order; an opaque background and
// an opaque block that hides part of them.
inline Layers make_layers(int k) {
  Layers s;
  s.opaque.push_back({0, 0, kLayersW, kLayersH, -19.0f, {0.2f, 0.3f, 0.4f, 1.0f}});
  s.opaque.push_back({30, 20, 44, 36, -6.0f, {0.9f, 0.8f, 0.1f, 1.0f}});
  for (int i = 0; i < k; ++i) {
    const int order = i % 2 == 0 ? i / 2 : k - 1 - i / 2;
    const float fi = static_cast<float>(i);
    s.transparent.push_back({4.0f + 2.0f * fi,
                             4.0f + fi,
                             40.0f - fi,
                             34.0f - 2.0f * fi,
                             -2.0f - 1.5f * static_cast<float>(order),
                             {0.1f + 0.1f * static_cast<float>(i % 8), 0.9f - 0.1f * static_cast<float>(i % 7),
                              0.3f + 0.07f * fi, 0.25f + 0.07f * static_cast<float>(i % 5)}});
  }
  return s;
}

// The scene refers to `s`, which must outlive it.
inline TransparentScene scene_of(const Layers& s) {
  TransparentScene scene;
  scene.draw_opaque = [&s](Context& c) {
    for (const Quad& q : s.opaque) q.draw(c);
  };
  for (const Quad& q : s.transparent) scene.surfaces.push_back([&q](Context& c) { q.draw(c); });
  return scene;
}

// What one pixel sees: the nearest opaque quad and the transparent quads strictly in front of it
// (eye z larger = nearer), nearest first; at equal depth the higher surface index first (it is
// composited over the lower), or the lower first with higher_over_lower = false (the wrong rule,
// for tests that must tell the two apart).
struct PixelLayers {
  const Quad* opaque = nullptr;
  std::vector<const Quad*> transparent;
};
inline PixelLayers pixel_layers(const Layers& s, int x, int y, bool higher_over_lower = true) {
  PixelLayers p;
  for (const Quad& q : s.opaque)
    if (q.covers(x, y) && (!p.opaque || q.z > p.opaque->z)) p.opaque = &q;
  std::vector<size_t> idx;
  for (size_t i = 0; i < s.transparent.size(); ++i)
    if (s.transparent[i].covers(x, y) && (!p.opaque || s.transparent[i].z > p.opaque->z)) idx.push_back(i);
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) {
    if (s.transparent[a].z != s.transparent[b].z) return s.transparent[a].z > s.transparent[b].z;
    return higher_over_lower ? a > b : a < b;
  });
  for (size_t i : idx) p.transparent.push_back(&s.transparent[i]);
  return p;
}

// The exact composite in double: the layers front to back (alpha is opacity), then the opaque
// colour under them. Alpha: the opacity gathered, then the opaque alpha under it.
inline std::array<double, 4> exact_composite(const PixelLayers& p) {
  std::array<double, 4> c{0, 0, 0, 0};
  double t = 1.0;  // transmittance of the layers in front
  for (const Quad* q : p.transparent) {
    const double a = q->color.a;
    for (int ch = 0; ch < 3; ++ch) c[ch] += t * a * q->color[ch];
    t *= 1.0 - a;
  }
  const glm::vec4 o = p.opaque ? p.opaque->color : glm::vec4(0.0f);
  for (int ch = 0; ch < 3; ++ch) c[ch] += t * o[ch];
  c[3] = (1.0 - t) + t * o.a;
  return c;
}

// As an application that drew the opaque objects itself: under the pixel projection, the opaque
// quads drawn into colour buffer 0 and Z buffer `zbuffer` (Z buffer 0 not applied). Returns the
// scene of `s` (which must outlive it) whose opaque objects are not to be drawn again.
inline TransparentScene draw_opaque_first(Context& ctx, const Layers& s, int zbuffer) {
  pixel_projection(ctx, kLayersW, kLayersH);
  ctx.depth_function(0, CompareFunc::None);
  ctx.depth_write(zbuffer);
  ctx.depth_function(zbuffer, CompareFunc::Less);
  for (const Quad& q : s.opaque) q.draw(ctx);
  TransparentScene scene = scene_of(s);
  scene.draw_opaque = [](Context&) { ADD_FAILURE() << "the opaque objects were drawn again"; };
  return scene;
}

// The framebuffer the comparator methods run the layers on: the layers' size, RGBA32F, three
// colour buffers and `depth_buffers` Z buffers.
inline HardwareConfig layers_hw(int depth_buffers, int tile, int threads) {
  HardwareConfig hw;
  hw.width = kLayersW;
  hw.height = kLayersH;
  hw.color_format = ColorFormat::RGBA32F;
  hw.color_buffers = 3;
  hw.depth_buffers = depth_buffers;
  hw.tile_size = tile;
  hw.threads = threads;
  return hw;
}

// One rendering of the layers by a transparency method (render_dual_peel, render_wboit) under
// the pixel projection: its result, colour buffer 0 and the frame's statistics.
struct LayersOutcome {
  TransparencyResult result;
  ColorImage image;
  FrameStats stats;
};
using TransparencyRenderer = TransparencyResult (*)(Context&, const TransparentScene&, const TransparencyOptions&);
inline LayersOutcome render_layers(const Layers& s, const HardwareConfig& hw, TransparencyRenderer render,
                                   const TransparencyOptions& opt) {
  Context ctx(hw);
  pixel_projection(ctx, kLayersW, kLayersH);
  LayersOutcome r;
  r.result = render(ctx, scene_of(s), opt);
  r.image = ctx.read_color(0);
  r.stats = ctx.stats();
  return r;
}

inline int to8(double v) {
  const double c = std::clamp(v, 0.0, 1.0);
  return static_cast<int>(c * 255.0 + 0.5);
}

}  // namespace onyx::test
