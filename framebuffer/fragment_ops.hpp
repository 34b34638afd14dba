// The per-fragment operations, one function per spec step in GL order (stencil test, depth test
// over every tested Z buffer, stencil update, blend, write mask, write), working on one row span
// of a tile; and the full-screen operations (clear, applystencil, accumulation, copy) over a
// rectangle. The hot kernels run in SIMD (framebuffer/simd.hpp) with the same bits.
#pragma once

#include <array>
#include <cstdint>

#include "framebuffer/buffers.hpp"
#include "framebuffer/counters.hpp"
#include "framebuffer/state.hpp"

namespace onyx {

constexpr int kMaxSpan = HardwareConfig::kMaxTileSize;

struct FragmentSpan {
  int x0 = 0;
  int y = 0;
  int n = 0;
  Face facing = Face::Front;
  uint8_t alive[kMaxSpan];  // coverage in, survivors of depth and stencil out
  uint32_t z[kMaxSpan];     // quantized depth in the configured format
};

// Spans of at most this many fragments run the scalar formulas, every other the SIMD kernels: for
// a fragment or two (the rows of a line, of a small triangle) the kernels' fixed cost, their state
// set into vectors and one masked vector, is larger than the scalar loop's. The same bits either
// way (the kernels are proven equal to the scalar reference, tests/simd_test.cpp).
constexpr int kScalarSpan = 2;

// Stencil test, depth test against every tested Z buffer, stencil update, depth write.
// Clears alive[i] of fragments that fail; returns how many passed (the occlusion count).
// This is the fast form; depth_stencil_stage_reference is the readable one it must equal, bit for
// bit and counter for counter, on every SIMD target (tests/simd_test.cpp).
int depth_stencil_stage(const FragmentState& st, FrameBuffers& fb, FragmentSpan& span, UnitCounters& c);
int depth_stencil_stage_reference(const FragmentState& st, FrameBuffers& fb, FragmentSpan& span, UnitCounters& c);
// The reference over the fragments first .. n - 1 of the span (the SIMD kernel's remainder).
int depth_stencil_stage_from(const FragmentState& st, FrameBuffers& fb, FragmentSpan& span, int first, UnitCounters& c);

// The memory the depth and stencil stage and the colour stage will touch for a span, fetched
// ahead into the cache (no effect on any value or counter). A thin primitive's rows (a line, a
// sliver) each land on their own cache lines, which the hardware prefetcher cannot predict: the
// rasterizer finds a triangle's row spans in a tile first, touches their memory here, then
// processes the rows while the fetches are in flight.
class SpanPrefetch {
 public:
  SpanPrefetch(const FragmentState& st, const FrameBuffers& fb);
  void operator()(size_t index, int n) const {
    for (int b = 0; b < nread_; ++b) touch(read_[b], index, n, false);
    for (int b = 0; b < nwrite_; ++b) touch(write_[b], index, n, true);
  }

 private:
  struct Target {
    const char* base;
    size_t bytes;  // per pixel
  };
  static void touch(const Target& t, size_t index, int n, bool write) {
    const char* first = t.base + index * t.bytes;
    const char* last = first + (static_cast<size_t>(n) * t.bytes - 1);
    if (write) {
      __builtin_prefetch(first, 1);
      if ((reinterpret_cast<uintptr_t>(first) >> 6) != (reinterpret_cast<uintptr_t>(last) >> 6))
        __builtin_prefetch(last, 1);
    } else {
      __builtin_prefetch(first, 0);
      if ((reinterpret_cast<uintptr_t>(first) >> 6) != (reinterpret_cast<uintptr_t>(last) >> 6))
        __builtin_prefetch(last, 0);
    }
  }
  // Read only: the tested Z buffers; read and written: the stencil, the written Z buffer, the
  // colour draw buffer.
  Target read_[HardwareConfig::kMaxDepthBuffers];
  Target write_[3];
  int nread_ = 0, nwrite_ = 0;
};

// Blend and write the alive fragments; rgba holds 4 floats per span slot, clamped to [0, 1].
void color_stage(const FragmentState& st, FrameBuffers& fb, const FragmentSpan& span, const float* rgba,
                 UnitCounters& c);
// The same from packed RGBA8 sources (one per slot; RGBA8 colour buffers only).
void color_stage_packed(const FragmentState& st, FrameBuffers& fb, const FragmentSpan& span, const uint32_t* src8,
                        UnitCounters& c);
// The same with one colour (4 floats in [0, 1]) at every slot: a flat-shaded or unlit span.
void color_stage_flat(const FragmentState& st, FrameBuffers& fb, const FragmentSpan& span, const float* rgba4,
                      UnitCounters& c);

struct ClearRequest {
  uint32_t color_buffers = 0;  // bit i: clear colour buffer i
  std::array<float, 4> color{0, 0, 0, 0};
  uint32_t color_write_mask = 0xFFFFFFFFu;
  uint32_t depth_buffers = 0;       // bit i: clear Z buffer i
  std::array<uint32_t, 4> depth{};  // quantized values per buffer
  bool stencil = false;
  uint32_t stencil_value = 0;
  uint32_t stencil_write_mask = 0xFFFFFFFFu;
  bool accum = false;
  std::array<float, 4> accum_value{0, 0, 0, 0};
};
// With store = false the clear is counted but writes nothing: a later clear overwrites all of it
// (clear_overwrites), so its stores are dead.
void clear_rect(const ClearRequest& req, FrameBuffers& fb, const Rect& r, UnitCounters& c, bool store = true);
// Whether clearing `later` within later_rect leaves every value `earlier` wrote within
// earlier_rect overwritten: each buffer earlier writes, later writes too, over a rectangle that
// contains earlier's, through a write mask that contains earlier's.
bool clear_overwrites(const ClearRequest& later, const Rect& later_rect, const ClearRequest& earlier,
                      const Rect& earlier_rect, const HardwareConfig& hw);

// applystencil: the stencil test and update of every pixel at once, no geometry (section 2.3).
// The depth test counts as passed: fail pixels take sfail, the others zpass (front face state).
void apply_stencil_rect(const StencilState& st, FrameBuffers& fb, const Rect& r, UnitCounters& c);

struct AccumRequest {
  AccumOp op = AccumOp::Accumulate;
  float value = 1.0f;
  int color_buffer = 0;  // read by ACCUMULATE/LOAD, written by RETURN/RETURN_BLEND
  BlendState blend;      // RETURN_BLEND only
  uint32_t color_write_mask = 0xFFFFFFFFu;
};
void accum_rect(const AccumRequest& req, FrameBuffers& fb, const Rect& r, UnitCounters& c);

// Z buffer copy (the per-iteration cost the TZ buffer removes, section 3.3.2).
void copy_depth_rect(int src, int dst, FrameBuffers& fb, const Rect& r, UnitCounters& c);

// The color_to_depth extension: channel ch (0..3 = R, G, B, A) of colour buffer `src` converted
// to the Z format by the depth unit's quantizer (units.hpp color_to_depth; an RGBA8 channel is
// its value c / 255) and stored in Z buffer `dst`.
void copy_color_to_depth_rect(int src, int ch, int dst, FrameBuffers& fb, const Rect& r, UnitCounters& c);

// glDrawPixels at the window origin: a full-frame image (rgba8: 4 bytes per pixel, or rgba32f:
// 4 floats per pixel, matching the colour format) written into colour buffer `buffer` within r,
// through the write mask only: no blending, no tests.
void draw_pixels_rect(int buffer, const uint8_t* rgba8, const float* rgba32f, uint32_t write_mask, FrameBuffers& fb,
                      const Rect& r, UnitCounters& c);

}  // namespace onyx
