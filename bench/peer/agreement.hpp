// The pixel agreement of the two sides of a peer workload: the colour, stencil and Z buffers read
// back from onyx and from Mesa, compared value for value.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "pipeline/api.hpp"

namespace onyx::peer {

// What both sides left in their buffers.
struct Buffers {
  ColorImage color;      // RGBA8, rows bottom to top
  DepthImage depth;      // fixed24: the stored values
  StencilImage stencil;  // 8 bits
};

struct Agreement {
  // Colour: over every channel value (R, G, B and A of every pixel).
  size_t color_values = 0;
  double identical_share = 0.0, within_1lsb_share = 0.0;
  int max_diff = 0;
  // Channel values by |difference|: 0, 1, 2, 3..7, 8..63, 64 and more.
  std::array<size_t, 6> color_histogram{};
  size_t color_pixels_differing = 0;  // pixels with any channel different
  // Stencil: per pixel, the stored values.
  double stencil_identical_share = 0.0;
  int stencil_max_diff = 0;
  size_t stencil_pixels_differing = 0;
  // Z: per pixel, the stored 24-bit values (both sides quantize to fixed24, so a unit of
  // difference is one step of 1 / (2^24 - 1)).
  double depth_identical_share = 0.0, depth_within_1lsb_share = 0.0;
  uint32_t depth_max_diff = 0;
};

Agreement compare(const Buffers& onyx, const Buffers& mesa);

// A picture of where the colour differs: black where identical, grey levels by the largest
// channel difference (1 LSB dark grey ... 8 and more white), for looking at the pixels.
ColorImage difference_image(const ColorImage& a, const ColorImage& b);

}  // namespace onyx::peer
