// The SIMD forms of the per-fragment and full-screen kernels (Highway, runtime dispatch: the one
// binary runs AVX-512, AVX2, SSE4 or portable code as the processor allows). Each computes the
// same bits and the same counters as the scalar reference it replaces (fragment_ops.cpp), lane by
// lane with the same operations in the same order: no fused multiply-add, no reassociation
// (tests/simd_test.cpp forces every target the machine offers and compares).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "framebuffer/buffers.hpp"
#include "framebuffer/counters.hpp"
#include "framebuffer/formats.hpp"
#include "framebuffer/state.hpp"

namespace onyx {

struct FragmentSpan;
enum class Blend8Mode : uint8_t;

namespace simd {

// out[i] = quantize(zrow + dzdx * (px0 + i)) for i < n, every step in double as in the scalar
// rasterizer.
void quantize_depth_span(double zrow, double dzdx, double px0, int n, const DepthQuantizer& q, uint32_t* out);

// The stencil test, the depth test over every tested Z buffer, the stencil update and the depth
// write of one span (depth_stencil_stage_reference's result and counters).
int depth_stencil(const FragmentState& st, FrameBuffers& fb, FragmentSpan& span, UnitCounters& c);

// The RGBA8 blend and write of the alive fragments of a span: out = mode(src, dst) through the
// write mask wm. src: one packed source per slot, or nullptr for `flat` at every slot. mode is
// Replace, Additive or SrcAlphaOver. Returns the number of fragments written.
uint64_t blend_span8(Blend8Mode mode, const uint32_t* src, uint32_t flat, const uint8_t* alive, int n, uint32_t wm,
                     uint32_t* dst);

// applystencil over n contiguous stencil values (front face state, depth counted as passed);
// returns the number of values that changed.
uint64_t apply_stencil_span(const StencilFaceState& f, uint32_t smax, uint16_t* p, int n);

// ACCUMULATE / LOAD of n RGBA8 pixels into the int16 accumulation buffer, channel by channel
// units.hpp accum16_from8 (base = the stored value for ACCUMULATE, 0 for LOAD).
void accumulate_span8_int16(const uint32_t* color, int n, double v, bool load, int16_t* accum);
// RETURN of n int16 accumulation pixels into RGBA8 through the write mask, channel by channel
// units.hpp return8_from16.
void return_span_int16_8(const int16_t* accum, int n, double v, uint32_t wm, uint32_t* color);

// The Gouraud colour of n pixels from (x0 + 1/2, row) packed as RGBA8: `planes` holds the plane
// of 1/w then the colour channels' planes over w, each {a, d/dx, d/dy} about the reference x ax;
// dy is the row's offset from the reference y. Per pixel the scalar rasterizer's float operations
// in its order, clamped to [0, 1], then unorm8 (raster/rasterize.cpp).
void gouraud_span8(const float* planes, float ax, float dy, int x0, int n, uint32_t* out);

// The instruction set the dispatch runs now (Highway's bit) and its name ("AVX3" = AVX-512,
// "AVX2", "SSE4", "SSSE3", "SCALAR", ...).
int64_t dispatched_target();
std::string target_name();
// Every target compiled in and supported by this processor, as Highway's bits.
std::vector<int64_t> available_targets();
// Restricts dispatch to `targets` (0: everything the processor offers again). For tests and
// benchmarks that force one instruction set.
void force_targets(int64_t targets);
std::string target_name_of(int64_t target);

}  // namespace simd
}  // namespace onyx
