// The SIMD kernels of framebuffer/simd.hpp, compiled once per instruction set by Highway's
// foreach_target and dispatched at run time. Every kernel handles whole vectors; a span's last,
// partial vector runs in masked lanes where the target has true masked loads and stores
// (kMaskedTail) and through the scalar formula elsewhere, with the same bits either way.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "framebuffer/simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "framebuffer/fragment_ops.hpp"
#include "framebuffer/simd.hpp"
#include "framebuffer/units.hpp"

HWY_BEFORE_NAMESPACE();
namespace onyx {
namespace simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Whether a span's last, partial vector runs in the lanes: where masked loads and stores touch
// only their lanes for every lane size (AVX-512). Elsewhere the scalar formula finishes the span.
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
constexpr bool kMaskedTail = true;
#else
constexpr bool kMaskedTail = false;
#endif

// lanes(i, false, N) over the whole vectors of a span of n, then lanes(i, true, rem) over its
// last, partial one where kMaskedTail; returns where the scalar remainder starts (n: none).
template <class F>
HWY_INLINE int over_span(int n, int N, F&& lanes) {
  int i = 0;
  for (; i + N <= n; i += N) lanes(i, false, static_cast<size_t>(N));
  if (kMaskedTail && i < n) {
    lanes(i, true, static_cast<size_t>(n - i));
    i = n;
  }
  return i;
}

// F(a, b) of a compare function, lane by lane (a = fragment or reference, b = stored). `all` is
// the all-true mask, made once outside the caller's loop.
template <class D, class V, class M>
HWY_INLINE M compare_v(CompareFunc f, V a, V b, M all) {
  switch (f) {
    case CompareFunc::Never: return hn::AndNot(all, all);
    case CompareFunc::Less: return hn::Lt(a, b);
    case CompareFunc::LEqual: return hn::Not(hn::Gt(a, b));
    case CompareFunc::Equal: return hn::Eq(a, b);
    case CompareFunc::Greater: return hn::Gt(a, b);
    case CompareFunc::GEqual: return hn::Not(hn::Lt(a, b));
    case CompareFunc::NotEqual: return hn::Not(hn::Eq(a, b));
    case CompareFunc::Always:
    case CompareFunc::None: return all;
  }
  return all;
}

// apply_stencil_op then the write mask (units.hpp stencil_update), lane by lane.
template <class D, class V>
HWY_INLINE V stencil_update_v(D d, StencilOp op, V s, V replace, V maxv, V wm) {
  const V one = hn::Set(d, 1u);
  V v = s;
  switch (op) {
    case StencilOp::Keep: return s;
    case StencilOp::Zero: v = hn::Zero(d); break;
    case StencilOp::Replace: v = replace; break;
    case StencilOp::Incr: v = hn::IfThenElse(hn::Lt(s, maxv), hn::Add(s, one), maxv); break;
    case StencilOp::Decr: v = hn::IfThenElseZero(hn::Gt(s, hn::Zero(d)), hn::Sub(s, one)); break;
    case StencilOp::IncrWrap: v = hn::And(hn::Add(s, one), maxv); break;
    case StencilOp::DecrWrap: v = hn::And(hn::Sub(s, one), maxv); break;
    case StencilOp::Invert: v = hn::AndNot(s, maxv); break;
  }
  return hn::Or(hn::AndNot(wm, s), hn::And(v, wm));
}

void QuantizeDepthSpan(double zrow, double dzdx, double px0, int n, const DepthQuantizer& q, uint32_t* out) {
  const hn::ScalableTag<double> df;
  const hn::Rebind<int32_t, decltype(df)> di;
  const hn::Rebind<float, decltype(df)> df32;
  const int N = static_cast<int>(hn::Lanes(df));
  const bool fits_i32 = q.is_float || q.maxv < 2147483647.0;
  int i = 0;
  if (dzdx == 0.0 && std::isfinite(px0 + static_cast<double>(n))) {
    // A depth plane level along the row (screen-aligned faces, full-screen passes): zrow + 0 x
    // is zrow at every pixel, one quantization for the row.
    std::fill_n(out, n, q(zrow + dzdx * px0));
    return;
  }
  if (fits_i32) {
    const hn::Rebind<uint32_t, decltype(df)> du;
    const auto zero = hn::Zero(df), one = hn::Set(df, 1.0), half = hn::Set(df, 0.5), maxv = hn::Set(df, q.maxv);
    const auto vrow = hn::Set(df, zrow), vd = hn::Set(df, dzdx), vpx0 = hn::Set(df, px0);
    const auto lane = hn::Iota(df, 0.0);  // once: Highway's Iota stores and reloads its lanes
    // Lanes i .. i + N - 1 (tail: only the first rem stored).
    auto lanes = [&](int at, bool tail, size_t rem) {
      // px0 + i in one rounding, as the scalar formula: i = at + lane is an exact integer.
      const auto x = hn::Add(vpx0, hn::Add(hn::Set(df, static_cast<double>(at)), lane));
      auto z = hn::Add(vrow, hn::Mul(vd, x));
      z = hn::IfThenElse(hn::Gt(z, zero), z, zero);  // NaN and -0 to +0
      z = hn::IfThenElse(hn::Gt(z, one), one, z);
      // Float: the bits of the float; fixed: z maxv + 1/2 >= 0 and below 2^31, so truncation is floor.
      const auto t = q.is_float ? hn::BitCast(du, hn::DemoteTo(df32, z))
                                : hn::BitCast(du, hn::DemoteTo(di, hn::Add(hn::Mul(z, maxv), half)));
      if (tail) hn::BlendedStore(t, hn::FirstN(du, rem), du, out + at);
      else hn::StoreU(t, du, out + at);
    };
    i = over_span(n, N, lanes);
  }
  for (; i < n; ++i) out[i] = q(zrow + dzdx * (px0 + static_cast<double>(i)));
}

int DepthStencil(const FragmentState& st, FrameBuffers& fb, FragmentSpan& span, UnitCounters& c) {
  const hn::ScalableTag<uint32_t> d;
  const hn::Rebind<uint16_t, decltype(d)> d16;
  const hn::Rebind<uint8_t, decltype(d)> d8;
  using V = hn::Vec<decltype(d)>;
  using M = hn::Mask<decltype(d)>;
  const int N = static_cast<int>(hn::Lanes(d));

  const HardwareConfig& hw = fb.config();
  const size_t row = fb.index(span.x0, span.y);
  const bool use_stencil = st.stencil.enabled && fb.has_stencil();
  const uint32_t smax = stencil_max(hw.stencil_bits);
  const StencilFaceState& sf = (st.stencil.two_sided && span.facing == Face::Back) ? st.stencil.back : st.stencil.front;
  uint16_t* stencil = use_stencil ? fb.stencil() + row : nullptr;
  const uint32_t* zbuf[HardwareConfig::kMaxDepthBuffers];
  CompareFunc zfunc[HardwareConfig::kMaxDepthBuffers];
  int ntested = 0;
  for (int b = 0; b < hw.depth_buffers; ++b)
    if (st.depth.func[b] != CompareFunc::None) {
      zbuf[ntested] = fb.depth(b) + row;
      zfunc[ntested++] = st.depth.func[b];
    }
  uint32_t* zwrite = st.depth.write >= 0 ? fb.depth(st.depth.write) + row : nullptr;
  const uint32_t smask = sf.value_mask & smax;
  const uint32_t sref = sf.ref & smask;

  const V vmax = hn::Set(d, smax), vsmask = hn::Set(d, smask), vsref = hn::Set(d, sref);
  const V vrep = hn::Set(d, sf.replace_value & smax), vwm = hn::Set(d, sf.write_mask & smax);
  const V vone = hn::Set(d, 1u);
  const M all = hn::FirstN(d, static_cast<size_t>(N));
  // KEEP everywhere, or a write mask of 0: the test reads the stencil and nothing writes it.
  const bool stencil_updates =
      use_stencil && (sf.write_mask & smax) != 0 &&
      !(sf.sfail == StencilOp::Keep && sf.zfail == StencilOp::Keep && sf.zpass == StencilOp::Keep);
  // The lanes count only the alive fragments, the stencil fails, the survivors of each Z buffer
  // after the first, the survivors of all and the stencil writes: the other counters follow.
  uint64_t v_alive = 0, v_sfail = 0, v_zmid = 0, v_pass = 0, swrites = 0;
  // The lanes i .. i + N - 1, or (tail) only the first `rem` of them: masked loads read nothing
  // beyond the span and masked stores write nothing beyond it.
  auto lanes = [&](int i, bool tail, size_t rem) {
    const M valid = tail ? hn::FirstN(d, rem) : all;
    const auto v8 = hn::FirstN(d8, rem);
    const auto v16 = hn::FirstN(d16, rem);
    const M alive = hn::Ne(
        hn::PromoteTo(d, tail ? hn::MaskedLoad(v8, d8, span.alive + i) : hn::LoadU(d8, span.alive + i)), hn::Zero(d));
    if (hn::AllFalse(d, alive)) return;
    v_alive += hn::CountTrue(d, alive);
    const V z = tail ? hn::MaskedLoad(valid, d, span.z + i) : hn::LoadU(d, span.z + i);
    M reach = alive;  // fragments that reach the depth test
    V s = hn::Zero(d);
    M sfail = hn::FirstN(d, 0);
    if (use_stencil) {
      s = hn::PromoteTo(d, tail ? hn::MaskedLoad(v16, d16, stencil + i) : hn::LoadU(d16, stencil + i));
      sfail = hn::AndNot(compare_v<decltype(d)>(sf.func, vsref, hn::And(s, vsmask), all), alive);
      reach = hn::AndNot(sfail, alive);
      v_sfail += hn::CountTrue(d, sfail);
    }
    M zp = reach;
    for (int t = 0; t < ntested; ++t) {
      if (t > 0) v_zmid += hn::CountTrue(d, zp);
      // ALWAYS and NEVER do not look at the stored value: it is counted as read (the unit's
      // model) but not loaded, a cache miss per fragment saved where a pass ignores depth.
      if (zfunc[t] == CompareFunc::Always) continue;
      if (zfunc[t] == CompareFunc::Never) {
        zp = hn::AndNot(all, all);
        continue;
      }
      const V stored = tail ? hn::MaskedLoad(valid, d, zbuf[t] + i) : hn::LoadU(d, zbuf[t] + i);
      zp = hn::And(zp, compare_v<decltype(d)>(zfunc[t], z, stored, all));
    }
    const M zfail = hn::AndNot(zp, reach);
    const uint64_t n_pass = hn::CountTrue(d, zp);
    v_pass += n_pass;
    if (stencil_updates) {
      V ns = s;
      if (sf.sfail != StencilOp::Keep)
        ns = hn::IfThenElse(sfail, stencil_update_v(d, sf.sfail, s, vrep, vmax, vwm), ns);
      if (sf.zfail != StencilOp::Keep)
        ns = hn::IfThenElse(zfail, stencil_update_v(d, sf.zfail, s, vrep, vmax, vwm), ns);
      if (sf.zpass != StencilOp::Keep) ns = hn::IfThenElse(zp, stencil_update_v(d, sf.zpass, s, vrep, vmax, vwm), ns);
      const M changed = hn::Ne(ns, s);  // only alive lanes change
      if (!hn::AllFalse(d, changed)) {
        swrites += hn::CountTrue(d, changed);
        if (tail) hn::BlendedStore(hn::TruncateTo(d16, ns), v16, d16, stencil + i);
        else hn::StoreU(hn::TruncateTo(d16, ns), d16, stencil + i);
      }
    }
    if (zwrite && n_pass != 0) hn::BlendedStore(z, zp, d, zwrite + i);
    const auto out8 = hn::TruncateTo(d8, hn::IfThenElseZero(zp, vone));
    if (tail) hn::BlendedStore(out8, v8, d8, span.alive + i);
    else hn::StoreU(out8, d8, span.alive + i);
  };
  const int i = over_span(span.n, N, lanes);
  // The counters from the lanes' counts: every Z test starts from the fragments the stencil
  // let through, and a Z failure is one of those that did not survive.
  const uint64_t reached = v_alive - v_sfail;
  const uint64_t stests = use_stencil ? v_alive : 0, ztests = (ntested > 0 ? reached : 0) + v_zmid;
  const uint64_t zwrites = zwrite ? v_pass : 0;
  c.stencil_tests += stests;
  c.stencil_fails += v_sfail;
  c.stencil_writes += swrites;
  c.depth_tests += ztests;
  c.depth_fails += reached - v_pass;
  c.depth_writes += zwrites;
  c.memory_bytes_read += 2 * stests + 4 * ztests;
  c.memory_bytes_written += 2 * swrites + 4 * zwrites;
  c.occlusion_passed += v_pass;
  // The remainder, fragment by fragment: the reference itself, from where the lanes stopped.
  if (i == span.n) return static_cast<int>(v_pass);
  return static_cast<int>(v_pass) + depth_stencil_stage_from(st, fb, span, i, c);
}

uint64_t BlendSpan8(Blend8Mode mode, const uint32_t* src, uint32_t flat, const uint8_t* alive, int n, uint32_t wm,
                    uint32_t* dst) {
  const hn::ScalableTag<uint32_t> d;
  const hn::Rebind<uint8_t, decltype(d)> d8;
#if HWY_TARGET != HWY_SCALAR
  const hn::Repartition<uint8_t, decltype(d)> db;  // the same vector as bytes
#endif
  const int N = static_cast<int>(hn::Lanes(d));
  const auto vwm = hn::Set(d, wm), vflat = hn::Set(d, flat), ff = hn::Set(d, 0xFFu);
  uint64_t count = 0;
  // Lanes i .. i + N - 1 (tail: only the first rem read and written).
  auto lanes = [&](int i, bool tail, size_t rem) {
    const auto valid = hn::FirstN(d, rem);
    const auto live =
        hn::Ne(hn::PromoteTo(d, tail ? hn::MaskedLoad(hn::FirstN(d8, rem), d8, alive + i) : hn::LoadU(d8, alive + i)),
               hn::Zero(d));
    if (hn::AllFalse(d, live)) return;
    const auto s = src ? (tail ? hn::MaskedLoad(valid, d, src + i) : hn::LoadU(d, src + i)) : vflat;
    const auto dv = tail ? hn::MaskedLoad(valid, d, dst + i) : hn::LoadU(d, dst + i);
    hn::Vec<decltype(d)> out = s;
    if (mode == Blend8Mode::Additive) {
#if HWY_TARGET == HWY_SCALAR
      out = hn::Zero(d);  // one lane: no byte view, the channels one by one
      for (int ch = 0; ch < 4; ++ch) {
        const int sh = 8 * ch;
        const auto sum = hn::Add(hn::And(hn::ShiftRightSame(s, sh), ff), hn::And(hn::ShiftRightSame(dv, sh), ff));
        out = hn::Or(out, hn::ShiftLeftSame(hn::Min(sum, ff), sh));
      }
#else
      out = hn::BitCast(d, hn::SaturatedAdd(hn::BitCast(db, s), hn::BitCast(db, dv)));
#endif
    } else if (mode == Blend8Mode::SrcAlphaOver) {
      // div255(s sa + d (255 - sa)) per channel, div255(x) = floor((x + 127) / 255) computed as
      // (y + 1 + (y >> 8)) >> 8 of y = x + 127 (exact for y < 65536 + 256).
      const auto sa = hn::ShiftRight<24>(s), msa = hn::Sub(ff, sa);
      out = hn::Zero(d);
      for (int ch = 0; ch < 4; ++ch) {
        const int sh = 8 * ch;
        const auto sc = hn::And(hn::ShiftRightSame(s, sh), ff), dc = hn::And(hn::ShiftRightSame(dv, sh), ff);
        const auto y = hn::Add(hn::Add(hn::Mul(sc, sa), hn::Mul(dc, msa)), hn::Set(d, 127u));
        const auto q = hn::ShiftRight<8>(hn::Add(hn::Add(y, hn::Set(d, 1u)), hn::ShiftRight<8>(y)));
        out = hn::Or(out, hn::ShiftLeftSame(q, sh));
      }
    }
    const auto w = hn::Or(hn::AndNot(vwm, dv), hn::And(out, vwm));
    if (tail) hn::BlendedStore(w, live, d, dst + i);  // live lanes are valid ones
    else hn::StoreU(hn::IfThenElse(live, w, dv), d, dst + i);
    count += hn::CountTrue(d, live);
  };
  int i = over_span(n, N, lanes);
  for (; i < n; ++i) {
    if (!alive[i]) continue;
    const uint32_t s = src ? src[i] : flat;
    const uint32_t dv = dst[i];
    const uint32_t out = mode == Blend8Mode::Additive       ? blend8_additive(s, dv)
                         : mode == Blend8Mode::SrcAlphaOver ? blend8_over(s, dv)
                                                            : s;
    dst[i] = (dv & ~wm) | (out & wm);
    ++count;
  }
  return count;
}

uint64_t ApplyStencilSpan(const StencilFaceState& f, uint32_t smax, uint16_t* p, int n) {
  const hn::ScalableTag<uint32_t> d;
  const hn::Rebind<uint16_t, decltype(d)> d16;
  const int N = static_cast<int>(hn::Lanes(d));
  const uint32_t m = f.value_mask & smax;
  const auto vmax = hn::Set(d, smax), vm = hn::Set(d, m), vref = hn::Set(d, f.ref & m);
  const auto vrep = hn::Set(d, f.replace_value & smax), vwm = hn::Set(d, f.write_mask & smax);
  const auto all = hn::FirstN(d, static_cast<size_t>(N));
  uint64_t writes = 0;
  int i = 0;
  for (; i + N <= n; i += N) {
    const auto s = hn::PromoteTo(d, hn::LoadU(d16, p + i));
    const auto pass = compare_v<decltype(d)>(f.func, vref, hn::And(s, vm), all);
    const auto ns = hn::IfThenElse(pass, stencil_update_v(d, f.zpass, s, vrep, vmax, vwm),
                                   stencil_update_v(d, f.sfail, s, vrep, vmax, vwm));
    const auto changed = hn::Ne(ns, s);
    if (hn::AllFalse(d, changed)) continue;
    writes += hn::CountTrue(d, changed);
    hn::StoreU(hn::TruncateTo(d16, ns), d16, p + i);
  }
  for (; i < n; ++i) {
    const uint32_t s = p[i];
    const uint32_t ns = stencil_update(f, stencil_test(f, s, smax) ? f.zpass : f.sfail, s, smax);
    if (ns != s) p[i] = static_cast<uint16_t>(ns), ++writes;
  }
  return writes;
}

void AccumulateSpan8Int16(const uint32_t* color, int n, double v, bool load, int16_t* accum) {
  const hn::ScalableTag<double> df;
  const hn::Rebind<int32_t, decltype(df)> di;
  const hn::Rebind<int16_t, decltype(df)> d16;
  const hn::Rebind<uint8_t, decltype(df)> d8;
  const int N = static_cast<int>(hn::Lanes(df));
  const uint8_t* bytes = reinterpret_cast<const uint8_t*>(color);  // R, G, B, A of each pixel
  const int total = 4 * n;
  const auto vv = hn::Set(df, v), k32767 = hn::Set(df, 32767.0), k255 = hn::Set(df, 255.0);
  const auto half = hn::Set(df, 0.5), mhalf = hn::Set(df, -0.5), one = hn::Set(df, 1.0);
  const auto big = hn::Set(df, 1.0e6), lo = hn::Set(df, -32768.0), hi = hn::Set(df, 32767.0);
  int j = 0;
  for (; j + N <= total; j += N) {
    const auto c = hn::PromoteTo(df, hn::PromoteTo(di, hn::LoadU(d8, bytes + j)));
    auto q = hn::Div(hn::Mul(hn::Mul(c, vv), k32767), k255);
    q = hn::IfThenElseZero(hn::Eq(q, q), q);            // NaN: 0, as round_half_away
    q = hn::Min(hn::Max(q, hn::Neg(big)), big);         // beyond +-1e6 the sum saturates anyway
    const auto t = hn::Trunc(q), frac = hn::Sub(q, t);  // exact
    auto r = hn::IfThenElse(hn::Ge(frac, half), hn::Add(t, one), t);
    r = hn::IfThenElse(hn::Le(frac, mhalf), hn::Sub(t, one), r);
    const auto base = load ? hn::Zero(df) : hn::PromoteTo(df, hn::PromoteTo(di, hn::LoadU(d16, accum + j)));
    const auto sum = hn::Min(hn::Max(hn::Add(base, r), lo), hi);
    hn::StoreU(hn::DemoteTo(d16, hn::DemoteTo(di, sum)), d16, accum + j);
  }
  for (; j < total; ++j) accum[j] = accum16_from8(load ? 0 : accum[j], bytes[j], v);
}

void ReturnSpanInt16To8(const int16_t* accum, int n, double v, uint32_t wm, uint32_t* color) {
  const hn::ScalableTag<double> df;
  const hn::Rebind<int32_t, decltype(df)> di;
  const hn::Rebind<int16_t, decltype(df)> d16;
  const hn::Rebind<uint8_t, decltype(df)> d8;
  const int N = static_cast<int>(hn::Lanes(df));
  alignas(64) uint8_t out[4 * kMaxSpan];
  const int total = 4 * n;
  const auto vv = hn::Set(df, v), k255 = hn::Set(df, 255.0), k32767 = hn::Set(df, 32767.0);
  const auto half = hn::Set(df, 0.5), zero = hn::Zero(df);
  int j = 0;
  for (; j + N <= total; j += N) {
    const auto a = hn::PromoteTo(df, hn::PromoteTo(di, hn::LoadU(d16, accum + j)));
    const auto x = hn::Div(hn::Mul(hn::Mul(a, vv), k255), k32767);
    // round_to_byte: 0 unless x > 0, 255 from 255 up, else trunc(x + 1/2).
    auto b = hn::IfThenElse(hn::Gt(x, zero), hn::Add(x, half), zero);
    b = hn::IfThenElse(hn::Ge(x, k255), k255, b);
    hn::StoreU(hn::DemoteTo(d8, hn::DemoteTo(di, b)), d8, out + j);
  }
  for (; j < total; ++j) out[j] = static_cast<uint8_t>(return8_from16(accum[j], v));
  for (int i = 0; i < n; ++i) {
    uint32_t o;
    std::memcpy(&o, out + 4 * i, 4);
    color[i] = (color[i] & ~wm) | (o & wm);
  }
}

// Gouraud colour of a span, packed RGBA8: per pixel the rasterizer's float operations in its
// order (dx = (x + 1/2) - ax; w = 1 / (1/w plane); channel = clamp(plane * w, 0, 1)), then unorm8.
void GouraudSpan8(const float* p, float ax, float dy, int x0, int n, uint32_t* out) {
  const hn::ScalableTag<double> dd;
  const hn::Rebind<float, decltype(dd)> df;
  const hn::Rebind<int32_t, decltype(dd)> di;
  const hn::Rebind<uint32_t, decltype(dd)> du;
  const int N = static_cast<int>(hn::Lanes(dd));
  const auto half = hn::Set(df, 0.5f), vax = hn::Set(df, ax), one = hn::Set(df, 1.0f), zero = hn::Zero(df);
  const auto lane = hn::Iota(df, 0.0f);  // once: Highway's Iota stores and reloads its lanes
  const auto d255 = hn::Set(dd, 255.0), dhalf = hn::Set(dd, 0.5), dzero = hn::Zero(dd), done = hn::Set(dd, 1.0);
  // q0 + q1 dx + q2 dy of plane k (k = -1: 1/w), evaluated left to right as plane_at does.
  auto plane = [&](int k, decltype(half) dx) {
    const float* q = p + 3 * (k + 1);
    return hn::Add(hn::Add(hn::Set(df, q[0]), hn::Mul(hn::Set(df, q[1]), dx)), hn::Set(df, q[2] * dy));
  };
  // Lanes i .. i + N - 1 (tail: only the first rem stored).
  auto lanes = [&](int i, bool tail, size_t rem) {
    // float(x0 + i) + lane is exact (pixel coordinates are below 2^24).
    const auto dx = hn::Sub(hn::Add(hn::Add(hn::Set(df, static_cast<float>(x0 + i)), lane), half), vax);
    const auto w = hn::Div(one, plane(-1, dx));
    auto packed = hn::Zero(du);
    for (int ch = 0; ch < 4; ++ch) {
      auto v = hn::Mul(plane(ch, dx), w);  // varyings 0..3 are the colour
      v = hn::IfThenElse(hn::Lt(v, zero), zero, hn::IfThenElse(hn::Lt(one, v), one, v));  // std::clamp
      const auto vd = hn::PromoteTo(dd, v);
      auto b = hn::IfThenElseZero(hn::Gt(vd, dzero), hn::Add(hn::Mul(vd, d255), dhalf));
      b = hn::IfThenElse(hn::Ge(vd, done), d255, b);
      packed = hn::Or(packed, hn::ShiftLeftSame(hn::BitCast(du, hn::DemoteTo(di, b)), 8 * ch));
    }
    if (tail) hn::BlendedStore(packed, hn::FirstN(du, rem), du, out + i);
    else hn::StoreU(packed, du, out + i);
  };
  int i = over_span(n, N, lanes);
  for (; i < n; ++i) {
    const float dx = (static_cast<float>(x0 + i) + 0.5f) - ax;
    const float w = 1.0f / ((p[0] + p[1] * dx) + p[2] * dy);
    uint32_t packed = 0;
    for (int ch = 0; ch < 4; ++ch) {
      const float* q = p + 3 * (ch + 1);
      packed |= static_cast<uint32_t>(unorm8(std::clamp(((q[0] + q[1] * dx) + q[2] * dy) * w, 0.0f, 1.0f))) << (8 * ch);
    }
    out[i] = packed;
  }
}

// The instruction set of the code the dispatch runs.
int64_t DispatchedTarget() { return HWY_TARGET; }

}  // namespace HWY_NAMESPACE
}  // namespace simd
}  // namespace onyx
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace onyx {
namespace simd {

HWY_EXPORT(QuantizeDepthSpan);
HWY_EXPORT(DepthStencil);
HWY_EXPORT(BlendSpan8);
HWY_EXPORT(ApplyStencilSpan);
HWY_EXPORT(AccumulateSpan8Int16);
HWY_EXPORT(ReturnSpanInt16To8);
HWY_EXPORT(DispatchedTarget);
HWY_EXPORT(GouraudSpan8);

void quantize_depth_span(double zrow, double dzdx, double px0, int n, const DepthQuantizer& q, uint32_t* out) {
  HWY_DYNAMIC_DISPATCH(QuantizeDepthSpan)(zrow, dzdx, px0, n, q, out);
}
int depth_stencil(const FragmentState& st, FrameBuffers& fb, FragmentSpan& span, UnitCounters& c) {
  return HWY_DYNAMIC_DISPATCH(DepthStencil)(st, fb, span, c);
}
uint64_t blend_span8(Blend8Mode mode, const uint32_t* src, uint32_t flat, const uint8_t* alive, int n, uint32_t wm,
                     uint32_t* dst) {
  return HWY_DYNAMIC_DISPATCH(BlendSpan8)(mode, src, flat, alive, n, wm, dst);
}
uint64_t apply_stencil_span(const StencilFaceState& f, uint32_t smax, uint16_t* p, int n) {
  return HWY_DYNAMIC_DISPATCH(ApplyStencilSpan)(f, smax, p, n);
}
void accumulate_span8_int16(const uint32_t* color, int n, double v, bool load, int16_t* accum) {
  HWY_DYNAMIC_DISPATCH(AccumulateSpan8Int16)(color, n, v, load, accum);
}
void return_span_int16_8(const int16_t* accum, int n, double v, uint32_t wm, uint32_t* color) {
  HWY_DYNAMIC_DISPATCH(ReturnSpanInt16To8)(accum, n, v, wm, color);
}

std::string target_name_of(int64_t target) { return hwy::TargetName(target); }

void gouraud_span8(const float* planes, float ax, float dy, int x0, int n, uint32_t* out) {
  HWY_DYNAMIC_DISPATCH(GouraudSpan8)(planes, ax, dy, x0, n, out);
}

int64_t dispatched_target() { return HWY_DYNAMIC_DISPATCH(DispatchedTarget)(); }

std::string target_name() { return target_name_of(dispatched_target()); }

std::vector<int64_t> available_targets() { return hwy::SupportedAndGeneratedTargets(); }

void force_targets(int64_t targets) { hwy::SetSupportedTargetsForTest(targets); }

}  // namespace simd
}  // namespace onyx
#endif  // HWY_ONCE
