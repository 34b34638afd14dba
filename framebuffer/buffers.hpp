// The buffers of the framebuffer: colour buffers, N Z buffers, stencil planes, accumulation
// buffer. Plain full-frame arrays, row-major, row 0 at the bottom (GL window coordinates).
// A buffer is allocated on first use (DESIGN.md rule 6); allocation happens while recording,
// never while tiles run, so tile workers see a fixed set of arrays.
#pragma once

#include <cstdint>
#include <vector>

#include "framebuffer/config.hpp"

namespace onyx {

// Initial contents of a newly allocated buffer: colour 0, depth ZMAX, stencil 0, accumulation 0.
class FrameBuffers {
 public:
  explicit FrameBuffers(const HardwareConfig& hw);

  const HardwareConfig& config() const { return hw_; }
  int width() const { return hw_.width; }
  int height() const { return hw_.height; }
  size_t pixel_count() const { return static_cast<size_t>(hw_.width) * hw_.height; }
  // The element index of pixel (x, y) in every buffer (times 4 for the 4-channel ones). The
  // pixels of one row of one tile are contiguous: a span or a rectangle row within a tile is
  // index(x0, y) + i.
  size_t index(int x, int y) const { return static_cast<size_t>(y) * hw_.width + x; }

  // Allocation (single-threaded, while recording). Indices are checked by the caller.
  void ensure_color(int i);
  void ensure_depth(int i);
  void ensure_stencil();
  void ensure_accum();

  bool has_color(int i) const { return !color8_[i].empty() || !color32f_[i].empty(); }
  bool has_depth(int i) const { return !depth_[i].empty(); }
  bool has_stencil() const { return !stencil_.empty(); }
  bool has_accum() const { return !accum16_.empty() || !accum32f_.empty(); }

  // RGBA8: one uint32 per pixel, bytes R,G,B,A in memory order. RGBA32F: 4 floats per pixel.
  uint32_t* color8(int i) { return color8_[i].data(); }
  const uint32_t* color8(int i) const { return color8_[i].data(); }
  float* color32f(int i) { return color32f_[i].data(); }
  const float* color32f(int i) const { return color32f_[i].data(); }
  // Depth: quantized values (fixed formats) or IEEE bit patterns of non-negative floats, so that
  // unsigned integer order is depth order for every format.
  uint32_t* depth(int i) { return depth_[i].data(); }
  const uint32_t* depth(int i) const { return depth_[i].data(); }
  uint16_t* stencil() { return stencil_.data(); }
  const uint16_t* stencil() const { return stencil_.data(); }
  int16_t* accum16() { return accum16_.data(); }
  const int16_t* accum16() const { return accum16_.data(); }
  float* accum32f() { return accum32f_.data(); }
  const float* accum32f() const { return accum32f_.data(); }

  size_t bytes_allocated() const;

 private:
  HardwareConfig hw_;
  std::vector<uint32_t> color8_[HardwareConfig::kMaxColorBuffers];
  std::vector<float> color32f_[HardwareConfig::kMaxColorBuffers];
  std::vector<uint32_t> depth_[HardwareConfig::kMaxDepthBuffers];
  std::vector<uint16_t> stencil_;
  std::vector<int16_t> accum16_;
  std::vector<float> accum32f_;
};

}  // namespace onyx
