// The hardware configuration: a value (DESIGN.md rule 6). Buffers exist only when configured
// (and are allocated on first use); too few bits or a missing unit is an error before drawing.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "framebuffer/enums.hpp"

namespace onyx {

struct HardwareConfig {
  static constexpr int kMaxDimension = 16384;  // width and height, pixels
  static constexpr int kMaxColorBuffers = 4;
  static constexpr int kMaxDepthBuffers = 4;  // 1 classic, 2 DZ, 3 TZ (section 3.3.1)
  static constexpr int kMaxStencilBits = 16;
  static constexpr int kMaxClipPlanes = 8;
  static constexpr int kMaxTileSize = 256;

  int width = 512;
  int height = 512;
  ColorFormat color_format = ColorFormat::RGBA8;
  int color_buffers = 2;  // the second image buffer of section 3.3.2
  int depth_buffers = 2;  // a DZ buffer; 3 = TZ, 1 = classic Z buffer
  DepthFormat depth_format = DepthFormat::Fixed24;
  int stencil_bits = 8;  // 0 = no stencil planes
  AccumFormat accum_format = AccumFormat::Int16;
  int subpixel_bits = 8;  // 4..8
  int tile_size = 128;    // 8..256, pixels per side (docs/decisions.md, "Speed": why 128)
  int threads = 0;        // 0 = the hardware's thread count
  // The lighting unit's specular exponent cap: the dissertation's hardware (IRIS GL) capped
  // shininess at 128 (section 6.2); a larger material shininess is clamped to it.
  float max_shininess = 128.0f;

  // Throws onyx::Error naming the field and the value.
  void validate() const;
  // Sets one field from text ("width", "depth_buffers", "depth_format", ...). Throws on an
  // unknown key or a value that does not parse; validate() checks ranges.
  void set(std::string_view key, std::string_view value);
  static std::vector<std::string> keys();
  std::string describe() const;  // one line, key=value pairs
};

// Threads a configuration with threads = 0 actually uses.
int resolved_thread_count(const HardwareConfig& hw);

// Pixels of one buffer plane as the framebuffer stores it: whole tiles, the right and top edge
// tiles padded (framebuffer/buffers.hpp).
uint64_t tiled_pixel_count(const HardwareConfig& hw);

}  // namespace onyx
