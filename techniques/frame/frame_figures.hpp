// The figures of one rendered scene frame, computed once for `onyx render --stats` and for the
// scene benchmarks' counters (bench/micro/scene_bench.cpp): passes in total and by kind, specular
// images drawn and predicted, shadow generations measured and predicted, transparency iterations
// and layers, fragments, bytes read and written, and framebuffer bytes per pixel. Each figure is
// named by the --stats field that holds it ("passes.specular_image", "units.raster.fragments";
// "specular.levels.predicted" is that field summed over the levels), so a benchmark's counters
// read as the same render's --stats, and tests/scene_bench_test.py checks that they are equal.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/api.hpp"
#include "techniques/frame/scene_render.hpp"

namespace onyx {

struct FrameFigure {
  std::string name;  // the --stats path
  double value = 0.0;
};

// The specular images predicted for mutually visible faces without culling, summed over the
// levels (--stats specular.levels.predicted).
int64_t specular_images_predicted(const SpecularResult& s);

// Section 7.2's count of shadow generations beside the measured one: one per light and image,
// L (1 + I) per accumulated frame, with I the specular images predicted for mutually visible
// faces without culling (the dissertation's exponents were lost in the text: this is the count
// the frame would make).
int64_t shadow_generations_predicted(const SceneRenderResult& r);

// The figures of a frame that render_scene drew into a Context of configuration `hw`, whose
// statistics are `stats`. Every pass kind is listed (0 where the frame had none), and the
// specular, shadow and transparency figures are 0 when the frame drew none (--stats then has no
// such section), so that two frames' lists name the same figures.
std::vector<FrameFigure> frame_figures(const SceneRenderResult& r, const FrameStats& stats, const HardwareConfig& hw);

}  // namespace onyx
