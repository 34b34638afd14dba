#include "framebuffer/buffers.hpp"

#include "framebuffer/units.hpp"

#include <cstdlib>
#include <mutex>
#include <new>

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace onyx {

namespace {
constexpr size_t kHugePage = size_t{2} << 20;
constexpr size_t kLarge = size_t{1} << 20;  // from here on a plane is mapped, not heap memory
constexpr std::align_val_t kLineAlign{64};
constexpr size_t kKeptLimit = size_t{1} << 30;

// keep_freed_planes's store: freed large planes by their mapped size.
struct KeptPlanes {
  std::mutex mutex;
  bool enabled = false;
  size_t bytes = 0;
  std::vector<std::pair<void*, size_t>> planes;
};
KeptPlanes& kept() {
  // Never destroyed: the planes it holds stay reachable until the process ends (a leak checker
  // run at exit sees them held, not lost).
  static KeptPlanes* k = new KeptPlanes;
  return *k;
}
}  // namespace

void keep_freed_planes() {
  std::lock_guard<std::mutex> lock(kept().mutex);
  kept().enabled = true;
}

// A frame's planes are megabytes that every pass walks: in 4 KB pages the first touch of each
// takes a page fault (expensive under a hypervisor) and the walks miss the TLB. A large plane is
// aligned to 2 MB and asks for transparent huge pages, and its pages are populated in one call.
void* allocate_plane(size_t bytes) {
  if (bytes < kLarge) return ::operator new(bytes, kLineAlign);
  const size_t size = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  {
    KeptPlanes& k = kept();
    std::lock_guard<std::mutex> lock(k.mutex);
    // The smallest kept plane that holds it, up to twice its size: the rest of the block stays
    // mapped and unused until it is freed again, when it is kept as the size it was asked for
    // (never more than it has).
    size_t best = k.planes.size();
    for (size_t i = 0; i < k.planes.size(); ++i)
      if (k.planes[i].second >= size && k.planes[i].second <= 2 * size &&
          (best == k.planes.size() || k.planes[i].second < k.planes[best].second))
        best = i;
    if (best < k.planes.size()) {
      const auto [p, mapped] = k.planes[best];
      k.planes.erase(k.planes.begin() + static_cast<std::ptrdiff_t>(best));
      k.bytes -= mapped;
      return p;  // populated already
    }
  }
  void* p = std::aligned_alloc(kHugePage, size);
  if (!p) throw std::bad_alloc();
#ifdef __linux__
  madvise(p, size, MADV_HUGEPAGE);  // advice: ignored where THP is off
#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23  // Linux 5.14
#endif
  madvise(p, size, MADV_POPULATE_WRITE);  // an older kernel refuses: the pages fault as usual
#endif
  return p;
}

void free_plane(void* p, size_t bytes) {
  if (bytes < kLarge) {
    ::operator delete(p, kLineAlign);
    return;
  }
  const size_t size = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  {
    KeptPlanes& k = kept();
    std::lock_guard<std::mutex> lock(k.mutex);
    if (k.enabled && k.bytes + size <= kKeptLimit) {
      k.planes.emplace_back(p, size);
      k.bytes += size;
      return;
    }
  }
  std::free(p);
}

FrameBuffers::FrameBuffers(const HardwareConfig& hw) : hw_(hw) {
  hw_.validate();
  tile_ = hw_.tile_size;
  tiles_x_ = (hw_.width + tile_ - 1) / tile_;
  tile_area_ = static_cast<size_t>(tile_) * tile_;
  for (int k = 0; k < 31; ++k)
    if ((1 << k) == tile_) shift_ = k;
  storage_ = tiled_pixel_count(hw_);  // framebuffer_memory (memory.hpp) estimates from the same count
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
