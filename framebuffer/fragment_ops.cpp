#include "framebuffer/fragment_ops.hpp"

#include <algorithm>
#include <cstring>

#include "framebuffer/simd.hpp"
#include "framebuffer/units.hpp"

namespace onyx {
namespace {

// The stencil update of one pixel: op through the write mask; counts a write if the value changed.
inline void update_stencil(uint16_t& stored, const StencilFaceState& f, StencilOp op, uint32_t s, uint32_t smax,
                           uint64_t& writes) {
  const uint32_t ns = stencil_update(f, op, s, smax);
  if (ns != s) {
    stored = static_cast<uint16_t>(ns);
    ++writes;
  }
}

}  // namespace

int depth_stencil_stage_reference(const FragmentState& st, FrameBuffers& fb, FragmentSpan& span, UnitCounters& c) {
  return depth_stencil_stage_from(st, fb, span, 0, c);
}

int depth_stencil_stage_from(const FragmentState& st, FrameBuffers& fb, FragmentSpan& span, int first,
                             UnitCounters& c) {
  const HardwareConfig& hw = fb.config();
  const size_t row = fb.index(span.x0, span.y);
  const bool use_stencil = st.stencil.enabled && fb.has_stencil();
  const uint32_t smax = stencil_max(hw.stencil_bits);
  const StencilFaceState& sf = (st.stencil.two_sided && span.facing == Face::Back) ? st.stencil.back : st.stencil.front;
  uint16_t* stencil = use_stencil ? fb.stencil() + row : nullptr;

  // The Z buffers this draw tests, and the one it writes.
  int tested[HardwareConfig::kMaxDepthBuffers];
  int ntested = 0;
  for (int b = 0; b < hw.depth_buffers; ++b)
    if (st.depth.func[b] != CompareFunc::None) tested[ntested++] = b;
  uint32_t* zwrite = st.depth.write >= 0 ? fb.depth(st.depth.write) + row : nullptr;

  const uint64_t stencil_writes_before = c.stencil_writes;
  int passed = 0;
  for (int i = first; i < span.n; ++i) {
    if (!span.alive[i]) continue;
    uint32_t s = 0;
    if (use_stencil) {
      s = stencil[i];
      ++c.stencil_tests;
      c.memory_bytes_read += 2;
      if (!stencil_test(sf, s, smax)) {
        ++c.stencil_fails;
        update_stencil(stencil[i], sf, sf.sfail, s, smax, c.stencil_writes);
        span.alive[i] = 0;
        continue;
      }
    }
    bool zpass = true;
    for (int t = 0; t < ntested && zpass; ++t) {
      const int b = tested[t];
      ++c.depth_tests;
      c.memory_bytes_read += 4;
      // ALWAYS and NEVER need no stored value: it is counted as read (the unit's model), not loaded.
      const CompareFunc f = st.depth.func[b];
      zpass = f == CompareFunc::Always || (f != CompareFunc::Never && compare(f, span.z[i], fb.depth(b)[row + i]));
    }
    if (!zpass) {
      ++c.depth_fails;
      if (use_stencil) {
        update_stencil(stencil[i], sf, sf.zfail, s, smax, c.stencil_writes);
      }
      span.alive[i] = 0;
      continue;
    }
    if (use_stencil) {
      update_stencil(stencil[i], sf, sf.zpass, s, smax, c.stencil_writes);
    }
    if (zwrite) {
      zwrite[i] = span.z[i];
      ++c.depth_writes;
      c.memory_bytes_written += 4;
    }
    ++passed;
  }
  c.memory_bytes_written += 2 * (c.stencil_writes - stencil_writes_before);
  c.occlusion_passed += static_cast<uint64_t>(passed);
  return passed;
}

SpanPrefetch::SpanPrefetch(const FragmentState& st, const FrameBuffers& fb) {
  const HardwareConfig& hw = fb.config();
  if (st.stencil.enabled && fb.has_stencil())
    write_[nwrite_++] = {reinterpret_cast<const char*>(fb.stencil()), sizeof(uint16_t)};
  // ALWAYS and NEVER read no stored value (simd.cpp DepthStencil); the written buffer is touched
  // for writing instead.
  for (int b = 0; b < hw.depth_buffers; ++b)
    if (st.depth.func[b] != CompareFunc::None && st.depth.func[b] != CompareFunc::Always &&
        st.depth.func[b] != CompareFunc::Never && b != st.depth.write && fb.has_depth(b))
      read_[nread_++] = {reinterpret_cast<const char*>(fb.depth(b)), sizeof(uint32_t)};
  if (st.depth.write >= 0 && fb.has_depth(st.depth.write))
    write_[nwrite_++] = {reinterpret_cast<const char*>(fb.depth(st.depth.write)), sizeof(uint32_t)};
  if (st.color_write_mask != 0 && fb.has_color(st.draw_buffer)) {
    if (hw.color_format == ColorFormat::RGBA8)
      write_[nwrite_++] = {reinterpret_cast<const char*>(fb.color8(st.draw_buffer)), sizeof(uint32_t)};
    else write_[nwrite_++] = {reinterpret_cast<const char*>(fb.color32f(st.draw_buffer)), 4 * sizeof(float)};
  }
}

int depth_stencil_stage(const FragmentState& st, FrameBuffers& fb, FragmentSpan& span, UnitCounters& c) {
  if (span.n <= kScalarSpan) return depth_stencil_stage_from(st, fb, span, 0, c);
  return simd::depth_stencil(st, fb, span, c);
}

namespace {

// The RGBA8 blend and write of a span's alive fragments from packed sources (src, or flat at
// every slot when src is null): the SIMD kernel for the modes with a direct formula.
void color_stage8(const FragmentState& st, FrameBuffers& fb, const FragmentSpan& span, const uint32_t* src,
                  uint32_t flat, UnitCounters& c) {
  const uint32_t wm = st.color_write_mask;
  uint32_t* dst = fb.color8(st.draw_buffer) + fb.index(span.x0, span.y);
  const Blend8Mode mode = blend8_mode(st.blend);
  uint64_t n = 0;
  if (mode != Blend8Mode::General && span.n > kScalarSpan) {
    n = simd::blend_span8(mode, src, flat, span.alive, span.n, wm, dst);
  } else if (mode != Blend8Mode::General) {  // the direct formulas (units.hpp), fragment by fragment
    for (int i = 0; i < span.n; ++i) {
      if (!span.alive[i]) continue;
      const uint32_t s = src ? src[i] : flat, d = dst[i];
      const uint32_t v = mode == Blend8Mode::Replace    ? s
                         : mode == Blend8Mode::Additive ? blend8_additive(s, d)
                                                        : blend8_over(s, d);
      dst[i] = (d & ~wm) | (v & wm);
      ++n;
    }
  } else {
    for (int i = 0; i < span.n; ++i) {
      if (!span.alive[i]) continue;
      const uint32_t d = dst[i];
      dst[i] = (d & ~wm) | (blend8(st.blend, src ? src[i] : flat, d) & wm);
      ++n;
    }
  }
  c.blend_fragments += n;
  c.color_writes += n;
  c.memory_bytes_written += 4 * n;
  if (!blend_is_replace(st.blend)) c.memory_bytes_read += 4 * n;
}

uint32_t pack_unorm8(const float* f) { return pack8({unorm8(f[0]), unorm8(f[1]), unorm8(f[2]), unorm8(f[3])}); }

}  // namespace

void color_stage(const FragmentState& st, FrameBuffers& fb, const FragmentSpan& span, const float* rgba,
                 UnitCounters& c) {
  const HardwareConfig& hw = fb.config();
  const uint32_t wm = st.color_write_mask;
  if (wm == 0) return;  // colour writes disabled: the blend unit does no work
  if (hw.color_format == ColorFormat::RGBA8) {
    alignas(64) uint32_t src[kMaxSpan];
    for (int i = 0; i < span.n; ++i) src[i] = span.alive[i] ? pack_unorm8(rgba + 4 * i) : 0u;
    color_stage8(st, fb, span, src, 0, c);
    return;
  }
  const bool replace = blend_is_replace(st.blend);
  float* dst = fb.color32f(st.draw_buffer) + fb.index(span.x0, span.y) * 4;
  for (int i = 0; i < span.n; ++i) {
    if (!span.alive[i]) continue;
    const float* f = rgba + 4 * i;
    float* d = dst + 4 * i;
    const Rgba32f s{f[0], f[1], f[2], f[3]};
    Rgba32f out = s;
    if (!replace) {
      out = blend32f(st.blend, s, {d[0], d[1], d[2], d[3]});
      c.memory_bytes_read += 16;
    }
    for (int ch = 0; ch < 4; ++ch)
      if (channel_written(wm, ch)) d[ch] = out[ch];
    ++c.blend_fragments;
    ++c.color_writes;
    c.memory_bytes_written += 16;
  }
}

void color_stage_packed(const FragmentState& st, FrameBuffers& fb, const FragmentSpan& span, const uint32_t* src8,
                        UnitCounters& c) {
  if (st.color_write_mask != 0) color_stage8(st, fb, span, src8, 0, c);
}

void color_stage_flat(const FragmentState& st, FrameBuffers& fb, const FragmentSpan& span, const float* rgba4,
                      UnitCounters& c) {
  if (st.color_write_mask == 0) return;
  if (fb.config().color_format == ColorFormat::RGBA8) {
    color_stage8(st, fb, span, nullptr, pack_unorm8(rgba4), c);
    return;
  }
  alignas(64) float rgba[4 * kMaxSpan];
  for (int i = 0; i < span.n; ++i)
    for (int ch = 0; ch < 4; ++ch) rgba[4 * i + ch] = rgba4[ch];
  color_stage(st, fb, span, rgba, c);
}

bool clear_overwrites(const ClearRequest& later, const Rect& later_rect, const ClearRequest& earlier,
                      const Rect& earlier_rect, const HardwareConfig& hw) {
  if (earlier_rect.empty()) return true;
  if (!contains(later_rect, earlier_rect)) return false;
  if ((earlier.color_buffers & ~later.color_buffers) != 0 || (earlier.depth_buffers & ~later.depth_buffers) != 0)
    return false;
  if (earlier.color_buffers != 0 && (earlier.color_write_mask & ~later.color_write_mask) != 0) return false;
  const uint32_t smax = stencil_max(hw.stencil_bits);
  if (earlier.stencil && !(later.stencil && (earlier.stencil_write_mask & ~later.stencil_write_mask & smax) == 0))
    return false;
  return !earlier.accum || later.accum;
}

void clear_rect(const ClearRequest& req, FrameBuffers& fb, const Rect& r, UnitCounters& c, bool store) {
  const HardwareConfig& hw = fb.config();
  const uint64_t npix = static_cast<uint64_t>(r.width) * r.height;
  if (npix == 0) return;
  // Without store the unit is asked for every pixel and counts them, but nothing reaches the
  // buffers: no memory traffic.
  const uint64_t stored = store ? npix : 0;
  for (int b = 0; b < hw.color_buffers; ++b) {
    if (!(req.color_buffers & (1u << b))) continue;
    const uint32_t wm = req.color_write_mask;
    if (hw.color_format == ColorFormat::RGBA8) {
      const uint32_t v =
          pack8({unorm8(req.color[0]), unorm8(req.color[1]), unorm8(req.color[2]), unorm8(req.color[3])});
      if (store)
        fb.for_each_run(r, [&](int, int, int n, size_t i) {
          uint32_t* p = fb.color8(b) + i;
          for (int k = 0; k < n; ++k) p[k] = (p[k] & ~wm) | (v & wm);
        });
      c.memory_bytes_written += stored * 4;
    } else {
      if (store)
        fb.for_each_run(r, [&](int, int, int n, size_t i) {
          float* p = fb.color32f(b) + i * 4;
          for (int k = 0; k < n; ++k)
            for (int ch = 0; ch < 4; ++ch)
              if (channel_written(wm, ch)) p[4 * k + ch] = req.color[ch];
        });
      c.memory_bytes_written += stored * 16;
    }
    c.fullscreen_clear_pixels += npix;
  }
  for (int b = 0; b < hw.depth_buffers; ++b) {
    if (!(req.depth_buffers & (1u << b))) continue;
    if (store) fb.for_each_run(r, [&](int, int, int n, size_t i) { std::fill_n(fb.depth(b) + i, n, req.depth[b]); });
    c.fullscreen_clear_pixels += npix;
    c.memory_bytes_written += stored * 4;
  }
  if (req.stencil && fb.has_stencil()) {
    const uint32_t wm = req.stencil_write_mask & stencil_max(hw.stencil_bits);
    const uint32_t v = req.stencil_value & wm;
    if (store)
      fb.for_each_run(r, [&](int, int, int n, size_t i) {
        uint16_t* p = fb.stencil() + i;
        for (int k = 0; k < n; ++k) p[k] = static_cast<uint16_t>((p[k] & ~wm) | v);
      });
    c.fullscreen_clear_pixels += npix;
    c.memory_bytes_written += stored * 2;
  }
  if (req.accum && fb.has_accum()) {
    if (hw.accum_format == AccumFormat::Float32) {
      if (store)
        fb.for_each_run(r, [&](int, int, int n, size_t i) {
          float* p = fb.accum32f() + i * 4;
          for (int k = 0; k < n; ++k)
            for (int ch = 0; ch < 4; ++ch) p[4 * k + ch] = req.accum_value[ch];
        });
      c.memory_bytes_written += stored * 16;
    } else {
      int16_t q[4];
      for (int ch = 0; ch < 4; ++ch) q[ch] = saturate16(accum_fixed(req.accum_value[ch]));
      if (store)
        fb.for_each_run(r, [&](int, int, int n, size_t i) {
          int16_t* p = fb.accum16() + i * 4;
          for (int k = 0; k < n; ++k)
            for (int ch = 0; ch < 4; ++ch) p[4 * k + ch] = q[ch];
        });
      c.memory_bytes_written += stored * 8;
    }
    c.fullscreen_clear_pixels += npix;
  }
}

void apply_stencil_rect(const StencilState& st, FrameBuffers& fb, const Rect& r, UnitCounters& c) {
  const uint32_t smax = stencil_max(fb.config().stencil_bits);
  fb.for_each_run(r, [&](int, int, int n, size_t i) {
    c.stencil_writes += simd::apply_stencil_span(st.front, smax, fb.stencil() + i, n);
  });
  const uint64_t npix = static_cast<uint64_t>(r.width) * r.height;
  c.stencil_tests += npix;
  c.fullscreen_applystencil_pixels += npix;
  c.memory_bytes_read += npix * 2;
  c.memory_bytes_written += npix * 2;
}

namespace {

// Colour channel ch of a pixel as a fraction: exact (c / 255 in double) for RGBA8.
inline double color_fraction(const FrameBuffers& fb, int b, size_t idx, int ch) {
  if (fb.config().color_format == ColorFormat::RGBA8)
    return static_cast<double>((fb.color8(b)[idx] >> (8 * ch)) & 0xFFu) / 255.0;
  return fb.color32f(b)[idx * 4 + ch];
}

}  // namespace

void accum_rect(const AccumRequest& req, FrameBuffers& fb, const Rect& r, UnitCounters& c) {
  const HardwareConfig& hw = fb.config();
  const bool fixed = hw.accum_format != AccumFormat::Float32;
  const bool rgba8 = hw.color_format == ColorFormat::RGBA8;
  const double v = req.value;
  const uint64_t npix = static_cast<uint64_t>(r.width) * r.height;
  const uint32_t accum_bytes = fixed ? 8 : 16;
  const uint32_t color_bytes = rgba8 ? 4 : 16;
  // ACCUMULATE, LOAD and RETURN between RGBA8 and the int16 buffer: the SIMD kernels, run by run.
  const bool simd_accum = fixed && rgba8 && (req.op == AccumOp::Accumulate || req.op == AccumOp::Load);
  const bool simd_return = fixed && rgba8 && req.op == AccumOp::Return;
  fb.for_each_run(r, [&](int, int, int n, size_t run) {
    if (simd_accum) {
      simd::accumulate_span8_int16(fb.color8(req.color_buffer) + run, n, v, req.op == AccumOp::Load,
                                   fb.accum16() + run * 4);
      return;
    }
    if (simd_return) {
      simd::return_span_int16_8(fb.accum16() + run * 4, n, v, req.color_write_mask, fb.color8(req.color_buffer) + run);
      return;
    }
    for (int k = 0; k < n; ++k) {
      const size_t idx = run + static_cast<size_t>(k);
      int16_t* a16 = fixed ? fb.accum16() + idx * 4 : nullptr;
      float* a32 = fixed ? nullptr : fb.accum32f() + idx * 4;
      switch (req.op) {
        case AccumOp::Clear: break;  // handled by clear_rect
        case AccumOp::Accumulate:
        case AccumOp::Load: {
          for (int ch = 0; ch < 4; ++ch) {
            if (fixed) {
              // A float colour (RGBA8 goes through the SIMD kernel above): llround(c v 32767).
              const double q = static_cast<double>(fb.color32f(req.color_buffer)[idx * 4 + ch]) * v * 32767.0;
              const long long base = req.op == AccumOp::Load ? 0 : a16[ch];
              a16[ch] = saturate16(base + round_half_away(q));
            } else {
              const float base = req.op == AccumOp::Load ? 0.0f : a32[ch];
              a32[ch] = base + static_cast<float>(color_fraction(fb, req.color_buffer, idx, ch) * v);
            }
          }
          break;
        }
        case AccumOp::Add:
          for (int ch = 0; ch < 4; ++ch) {
            if (fixed) a16[ch] = saturate16(a16[ch] + accum_fixed(v));
            else a32[ch] = a32[ch] + static_cast<float>(v);
          }
          break;
        case AccumOp::Mult:
          for (int ch = 0; ch < 4; ++ch) {
            if (fixed) a16[ch] = saturate16(round_half_away(static_cast<double>(a16[ch]) * v));
            else a32[ch] = a32[ch] * static_cast<float>(v);
          }
          break;
        case AccumOp::Return:
        case AccumOp::ReturnBlend: {
          const uint32_t wm = req.color_write_mask;
          if (rgba8) {
            // floor(acc / 32767 * v * 255 + 1/2), clamped: computed in double as acc v 255 / 32767.
            Rgba8 q;
            for (int ch = 0; ch < 4; ++ch)
              q[ch] = fixed ? return8_from16(a16[ch], v) : round_to_byte(static_cast<double>(a32[ch]) * v * 255.0);
            uint32_t* d = fb.color8(req.color_buffer) + idx;
            const uint32_t s8 = pack8(q);
            const uint32_t out = req.op == AccumOp::ReturnBlend ? blend8(req.blend, s8, *d) : s8;
            *d = (*d & ~wm) | (out & wm);
          } else {
            Rgba32f src;
            for (int ch = 0; ch < 4; ++ch)
              src[ch] = static_cast<float>((fixed ? static_cast<double>(a16[ch]) / 32767.0 : a32[ch]) * v);
            float* d = fb.color32f(req.color_buffer) + idx * 4;
            const Rgba32f out =
                req.op == AccumOp::ReturnBlend ? blend32f(req.blend, src, {d[0], d[1], d[2], d[3]}) : src;
            for (int ch = 0; ch < 4; ++ch)
              if (channel_written(wm, ch)) d[ch] = out[ch];
          }
          break;
        }
      }
    }
  });
  c.fullscreen_accum_pixels += npix;
  switch (req.op) {
    case AccumOp::Accumulate:
      c.memory_bytes_read += npix * (accum_bytes + color_bytes);
      c.memory_bytes_written += npix * accum_bytes;
      break;
    case AccumOp::Load:
      c.memory_bytes_read += npix * color_bytes;
      c.memory_bytes_written += npix * accum_bytes;
      break;
    case AccumOp::Add:
    case AccumOp::Mult:
      c.memory_bytes_read += npix * accum_bytes;
      c.memory_bytes_written += npix * accum_bytes;
      break;
    case AccumOp::Return:
      c.memory_bytes_read += npix * accum_bytes;
      c.memory_bytes_written += npix * color_bytes;
      c.color_writes += npix;
      break;
    case AccumOp::ReturnBlend:
      c.memory_bytes_read += npix * (accum_bytes + color_bytes);
      c.memory_bytes_written += npix * color_bytes;
      c.blend_fragments += npix;
      c.color_writes += npix;
      break;
    case AccumOp::Clear: break;
  }
}

void copy_depth_rect(int src, int dst, FrameBuffers& fb, const Rect& r, UnitCounters& c) {
  fb.for_each_run(r, [&](int, int, int n, size_t i) { std::copy_n(fb.depth(src) + i, n, fb.depth(dst) + i); });
  const uint64_t npix = static_cast<uint64_t>(r.width) * r.height;
  c.fullscreen_copy_pixels += npix;
  c.memory_bytes_read += npix * 4;
  c.memory_bytes_written += npix * 4;
}

void copy_color_to_depth_rect(int src, int ch, int dst, FrameBuffers& fb, const Rect& r, UnitCounters& c) {
  const HardwareConfig& hw = fb.config();
  const DepthQuantizer quantize(hw.depth_format);
  const bool rgba8 = hw.color_format == ColorFormat::RGBA8;
  fb.for_each_run(r, [&](int, int, int n, size_t run) {
    for (size_t idx = run; idx < run + static_cast<size_t>(n); ++idx) {
      // An RGBA8 channel c means c / 255 (exact in double); a float channel is its value.
      fb.depth(dst)[idx] = rgba8 ? quantize(static_cast<double>((fb.color8(src)[idx] >> (8 * ch)) & 0xFFu) / 255.0)
                                 : color_to_depth(fb.color32f(src)[idx * 4 + ch], quantize);
    }
  });
  const uint64_t npix = static_cast<uint64_t>(r.width) * r.height;
  c.fullscreen_copy_pixels += npix;
  c.memory_bytes_read += npix * (rgba8 ? 1 : 4);
  c.memory_bytes_written += npix * 4;
}

void draw_pixels_rect(int buffer, const uint8_t* rgba8, const float* rgba32f, uint32_t wm, FrameBuffers& fb,
                      const Rect& r, UnitCounters& c) {
  const HardwareConfig& hw = fb.config();
  const bool is8 = hw.color_format == ColorFormat::RGBA8;
  fb.for_each_run(r, [&](int x, int y, int n, size_t run) {
    const size_t from = static_cast<size_t>(y) * hw.width + x;  // the image is row-major
    for (int k = 0; k < n; ++k) {
      const size_t idx = run + static_cast<size_t>(k), at = from + static_cast<size_t>(k);
      if (is8) {
        const uint8_t* s = rgba8 + 4 * at;
        const uint32_t v = pack8({s[0], s[1], s[2], s[3]});
        uint32_t& d = fb.color8(buffer)[idx];
        d = (d & ~wm) | (v & wm);
      } else {
        float* d = fb.color32f(buffer) + 4 * idx;
        for (int ch = 0; ch < 4; ++ch)
          if (channel_written(wm, ch)) d[ch] = rgba32f[4 * at + ch];
      }
    }
  });
  const uint64_t npix = static_cast<uint64_t>(r.width) * r.height;
  c.fullscreen_draw_pixels_pixels += npix;
  c.color_writes += npix;
  c.memory_bytes_written += npix * (is8 ? 4 : 16);
}

}  // namespace onyx
