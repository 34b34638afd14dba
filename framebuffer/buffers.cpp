#include "framebuffer/buffers.hpp"

#include "framebuffer/units.hpp"

namespace onyx {

FrameBuffers::FrameBuffers(const HardwareConfig& hw) : hw_(hw) {
  hw_.validate();
  tile_ = hw_.tile_size;
  tiles_x_ = (hw_.width + tile_ - 1) / tile_;
  const int tiles_y = (hw_.height + tile_ - 1) / tile_;
  tile_area_ = static_cast<size_t>(tile_) * tile_;
  storage_ = static_cast<size_t>(tiles_x_) * tiles_y * tile_area_;
}

void FrameBuffers::ensure_color(int i) {
  if (has_color(i)) return;
  if (hw_.color_format == ColorFormat::RGBA8) color8_[i].assign(storage_pixels(), 0u);
  else color32f_[i].assign(storage_pixels() * 4, 0.0f);
}

void FrameBuffers::ensure_depth(int i) {
  if (has_depth(i)) return;
  depth_[i].assign(storage_pixels(), quantize_depth(1.0, hw_.depth_format));
}

void FrameBuffers::ensure_stencil() {
  if (!has_stencil()) stencil_.assign(storage_pixels(), 0);
}

void FrameBuffers::ensure_accum() {
  if (has_accum()) return;
  if (hw_.accum_format == AccumFormat::Float32) accum32f_.assign(storage_pixels() * 4, 0.0f);
  else accum16_.assign(storage_pixels() * 4, 0);
}

size_t FrameBuffers::bytes_allocated() const {
  size_t n = stencil_.size() * 2 + accum16_.size() * 2 + accum32f_.size() * 4;
  for (const auto& c : color8_) n += c.size() * 4;
  for (const auto& c : color32f_) n += c.size() * 4;
  for (const auto& d : depth_) n += d.size() * 4;
  return n;
}

}  // namespace onyx
