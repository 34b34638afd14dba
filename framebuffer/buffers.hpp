// The buffers of the framebuffer: colour buffers, N Z buffers, stencil planes, accumulation
// buffer. Tile-resident, as a tiler keeps them on chip: the pixels of one tile are one contiguous
// block, row by row within the tile (row 0 at the bottom, GL window coordinates), and every block
// starts on a cache line, so two threads working on two tiles never write one cache line. The
// frame's right and top edge tiles are padded to whole tiles. A buffer is allocated on first use
// (DESIGN.md rule 6); allocation happens while recording, never while tiles run, so tile workers
// see a fixed set of arrays.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>
#include <vector>

#include "framebuffer/config.hpp"
#include "framebuffer/state.hpp"

namespace onyx {

// Plane memory: aligned to a cache line (and to the widest SIMD register); a large plane in
// huge pages where the system offers them, its pages populated at once (buffers.cpp).
void* allocate_plane(size_t bytes);
void free_plane(void* p, size_t bytes);
// From now on a freed large plane is kept (up to 1 GB in all, populated and mapped) for the next
// plane of its size: a process that makes Context after Context (the peer harness's timed runs,
// the viewer's jobs, a sweep) then pays neither the page faults nor the population walk again.
// keep_freed_memory_mapped (pipeline/context.hpp) turns it on; the library alone never does.
void keep_freed_planes();

template <typename T>
struct CacheLineAllocator {
  using value_type = T;
  CacheLineAllocator() = default;
  template <typename U>
  explicit CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(size_t n) { return static_cast<T*>(allocate_plane(n * sizeof(T))); }
  // resize() default-initializes (no zeroing of a plane about to be overwritten); a value given
  // (assign, push_back) is copied as usual.
  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  void deallocate(T* p, size_t n) { free_plane(p, n * sizeof(T)); }
  bool operator==(const CacheLineAllocator&) const { return true; }
};
template <typename T>
using Plane = std::vector<T, CacheLineAllocator<T>>;

// Initial contents of a newly allocated buffer: colour 0, depth ZMAX, stencil 0, accumulation 0.
class FrameBuffers {
 public:
  explicit FrameBuffers(const HardwareConfig& hw);

  const HardwareConfig& config() const { return hw_; }
  int width() const { return hw_.width; }
  int height() const { return hw_.height; }
  size_t pixel_count() const { return static_cast<size_t>(hw_.width) * hw_.height; }
  int tile_size() const { return tile_; }
  // Elements of one plane: whole tiles, the padding included.
  size_t storage_pixels() const { return storage_; }

  // The element index of pixel (x, y) in every buffer (times 4 for the 4-channel ones). The
  // pixels of one row of one tile are contiguous: a span within a tile is index(x0, y) + i.
  size_t index(int x, int y) const {
    // Coordinates are non-negative: a power-of-two tile divides by shifting.
    const int tx = shift_ >= 0 ? x >> shift_ : x / tile_, ty = shift_ >= 0 ? y >> shift_ : y / tile_;
    return (static_cast<size_t>(ty) * tiles_x_ + tx) * tile_area_ + static_cast<size_t>(y - ty * tile_) * tile_ +
           static_cast<size_t>(x - tx * tile_);
  }
  // fn(x, y, n, i) for every run of r: the pixels (x .. x + n - 1, y) of one tile row, contiguous
  // from element index i. Rows bottom to top, runs left to right.
  template <typename F>
  void for_each_run(const Rect& r, F&& fn) const {
    for (int y = r.y; y < r.y1(); ++y)
      for (int x = r.x; x < r.x1();) {
        const int n = std::min(r.x1(), (x / tile_ + 1) * tile_) - x;
        fn(x, y, n, index(x, y));
        x += n;
      }
  }
  // A plane (`channels` values of T per pixel) copied out in row-major order, row 0 at the
  // bottom, into `out` (width x height x channels values of T, or their bytes: an RGBA8 plane
  // read out as R, G, B, A bytes).
  template <typename T>
  void to_row_major(const T* plane, int channels, void* out) const {
    const size_t pixel = sizeof(T) * static_cast<size_t>(channels);
    for_each_run(Rect{0, 0, hw_.width, hw_.height}, [&](int x, int y, int n, size_t i) {
      std::memcpy(static_cast<char*>(out) + (static_cast<size_t>(y) * hw_.width + x) * pixel, plane + i * channels,
                  static_cast<size_t>(n) * pixel);
    });
  }

  // Allocation (single-threaded, while recording). Indices are checked by the caller.
  void ensure_color(int i);
  void ensure_depth(int i);
  void ensure_stencil();
  void ensure_accum();

  bool has_color(int i) const { return !color8_[i].empty() || !color32f_[i].empty(); }
  bool has_depth(int i) const { return !depth_[i].empty(); }
  bool has_stencil() const { return !stencil_.empty(); }
  bool has_accum() const { return !accum16_.empty() || !accum32f_.empty(); }

  // Planes in the tile layout (index()). RGBA8: one uint32 per pixel, bytes R,G,B,A in memory
  // order. RGBA32F: 4 floats per pixel.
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
  int tile_ = 64, tiles_x_ = 1;
  int shift_ = -1;  // log2(tile_) when tile_ is a power of two
  size_t tile_area_ = 0, storage_ = 0;
  Plane<uint32_t> color8_[HardwareConfig::kMaxColorBuffers];
  Plane<float> color32f_[HardwareConfig::kMaxColorBuffers];
  Plane<uint32_t> depth_[HardwareConfig::kMaxDepthBuffers];
  Plane<uint16_t> stencil_;
  Plane<int16_t> accum16_;
  Plane<float> accum32f_;
};

}  // namespace onyx
