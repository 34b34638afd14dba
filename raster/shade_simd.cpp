// shade_span (raster/shade_span.hpp) compiled once per instruction set by Highway's
// foreach_target and dispatched at run time. Lanes are doubles' width: every float quantity is a
// half-width vector beside the doubles it is promoted to, as framebuffer/simd.cpp's Gouraud
// kernel does.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raster/shade_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <cfloat>
#include <cstring>

#include "raster/shade_span.hpp"
#include "raster/vertex.hpp"

HWY_BEFORE_NAMESPACE();
namespace onyx {
namespace shade_simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DD = hn::ScalableTag<double>;
using DF = hn::Rebind<float, DD>;
using DI = hn::Rebind<int32_t, DD>;
using DU = hn::Rebind<uint32_t, DD>;
using VD = hn::Vec<DD>;
using VF = hn::Vec<DF>;
using VU = hn::Vec<DU>;

// std::clamp(v, lo, hi): v < lo ? lo : (hi < v ? hi : v); a NaN stays NaN.
HWY_INLINE VF clamp_v(VF v, VF lo, VF hi) {
  return hn::IfThenElse(hn::Lt(v, lo), lo, hn::IfThenElse(hn::Lt(hi, v), hi, v));
}

// texture.hpp's sanitize_texcoord: NaN -> 0, then into [-FLT_MAX, FLT_MAX].
HWY_INLINE VF sanitize_v(DF df, VF v) {
  v = hn::IfThenElseZero(hn::Not(hn::IsNaN(v)), v);
  return hn::Min(hn::Max(v, hn::Set(df, -FLT_MAX)), hn::Set(df, FLT_MAX));
}

// texture.cpp's reduce: the range rule of texture.hpp.
HWY_INLINE VF reduce_v(DF df, VF s, TexWrap w) {
  s = sanitize_v(df, s);
  if (w == TexWrap::Repeat) {
    const VF big = hn::Set(df, 8388608.0f);
    return hn::IfThenZeroElse(hn::Or(hn::Ge(s, big), hn::Le(s, hn::Neg(big))), s);
  }
  return clamp_v(s, hn::Set(df, -1.0f), hn::Set(df, 2.0f));
}

// texture.cpp's wrap of an integer texel index i (a double holding an integer, |i| < 2^38):
// REPEAT i mod W in [0, W) (the quotient i / W rounds to the same floor: its distance from an
// integer, at least 1/W >= 2^-14, is far above half its ulp, at most 2^-15), CLAMP into [0, W - 1].
// A power-of-two W divides exactly as a multiply by 1 / W (the same quotient, bit for bit).
HWY_INLINE VD wrap_v(DD dd, VD i, double size, TexWrap w) {
  const VD vsize = hn::Set(dd, size);
  if (w == TexWrap::Repeat) {
    const bool pow2 = (static_cast<uint32_t>(size) & (static_cast<uint32_t>(size) - 1u)) == 0;
    const VD q = pow2 ? hn::Mul(i, hn::Set(dd, 1.0 / size)) : hn::Div(i, vsize);
    return hn::Sub(i, hn::Mul(vsize, hn::Floor(q)));
  }
  return hn::Min(hn::Max(i, hn::Zero(dd)), hn::Set(dd, size - 1.0));
}

// wrap(i + 1) from i and m = wrap(i): REPEAT's successor of m, CLAMP's clamp of i + 1.
HWY_INLINE VD next_v(DD dd, VD i, VD m, double size, TexWrap w) {
  const VD one = hn::Set(dd, 1.0);
  if (w == TexWrap::Repeat) {
    const VD m1 = hn::Add(m, one);
    return hn::IfThenZeroElse(hn::Eq(m1, hn::Set(dd, size)), m1);
  }
  return wrap_v(dd, hn::Add(i, one), size, w);
}

// Channel ch (0..3) of packed RGBA8 texels as 32-bit integers.
HWY_INLINE VU channel_v(DU du, VU p, int ch) { return hn::And(hn::ShiftRightSame(p, 8 * ch), hn::Set(du, 0xFFu)); }

struct Texel {
  VF c[4];
};

// texture.cpp's sample at reduced, projected (s, t); an unusable image gives opaque white.
HWY_INLINE Texel sample_v(const ShadeSpanState& st, bool usable, VF s, VF t) {
  const DD dd;
  const DF df;
  const DI di;
  const DU du;
  Texel out;
  if (!usable) {
    for (VF& c : out.c) c = hn::Set(df, 1.0f);
    return out;
  }
  const Texture& tex = *st.texture;
  const TextureState& ts = st.tex;
  const double W = tex.width, H = tex.height;
  const uint32_t* texels = tex.texels.data();
  s = reduce_v(df, s, ts.wrap_s);
  t = reduce_v(df, t, ts.wrap_t);
  const VD sd = hn::PromoteTo(dd, s), td = hn::PromoteTo(dd, t);
  // The texel's offset j W + i, exact in double (< 2^28), as a 32-bit gather index.
  auto index = [&](VD i, VD j) { return hn::DemoteTo(di, hn::Add(hn::Mul(j, hn::Set(dd, W)), i)); };
  if (ts.filter == TexFilter::Nearest) {
    const VD i = wrap_v(dd, hn::Floor(hn::Mul(sd, hn::Set(dd, W))), W, ts.wrap_s);
    const VD j = wrap_v(dd, hn::Floor(hn::Mul(td, hn::Set(dd, H))), H, ts.wrap_t);
    const VU p = hn::GatherIndex(du, texels, index(i, j));
    for (int ch = 0; ch < 4; ++ch)
      out.c[ch] = hn::Div(hn::ConvertTo(df, hn::BitCast(di, channel_v(du, p, ch))), hn::Set(df, 255.0f));
    return out;
  }
  // U = floor(s W 256 + 1/2) - 128; i0 = floor(U / 256) (U / 256 is exact), a = U - 256 i0.
  const VD half = hn::Set(dd, 0.5), c128 = hn::Set(dd, 128.0), c256 = hn::Set(dd, 256.0);
  const VD inv256 = hn::Set(dd, 1.0 / 256.0);
  const VD u = hn::Sub(hn::Floor(hn::Add(hn::Mul(sd, hn::Set(dd, W * 256.0)), half)), c128);
  const VD v = hn::Sub(hn::Floor(hn::Add(hn::Mul(td, hn::Set(dd, H * 256.0)), half)), c128);
  const VD iu = hn::Floor(hn::Mul(u, inv256)), jv = hn::Floor(hn::Mul(v, inv256));
  const VD a = hn::Sub(u, hn::Mul(iu, c256)), b = hn::Sub(v, hn::Mul(jv, c256));
  const VD i0 = wrap_v(dd, iu, W, ts.wrap_s), j0 = wrap_v(dd, jv, H, ts.wrap_t);
  const VD i1 = next_v(dd, iu, i0, W, ts.wrap_s), j1 = next_v(dd, jv, j0, H, ts.wrap_t);
  const VU p00 = hn::GatherIndex(du, texels, index(i0, j0)), p10 = hn::GatherIndex(du, texels, index(i1, j0));
  const VU p01 = hn::GatherIndex(du, texels, index(i0, j1)), p11 = hn::GatherIndex(du, texels, index(i1, j1));
  const VU au = hn::BitCast(du, hn::DemoteTo(di, a)), bu = hn::BitCast(du, hn::DemoteTo(di, b));
  const VU k256 = hn::Set(du, 256u), na = hn::Sub(k256, au), nb = hn::Sub(k256, bu);
  const VU w00 = hn::Mul(na, nb), w10 = hn::Mul(au, nb), w01 = hn::Mul(na, bu), w11 = hn::Mul(au, bu);
  const VF scale = hn::Set(df, 255.0f * 65536.0f);
  for (int ch = 0; ch < 4; ++ch) {
    // Integers below 2^24: the sum is exact in any order, and so is its conversion to float.
    const VU sum = hn::Add(hn::Add(hn::Mul(w00, channel_v(du, p00, ch)), hn::Mul(w10, channel_v(du, p10, ch))),
                           hn::Add(hn::Mul(w01, channel_v(du, p01, ch)), hn::Mul(w11, channel_v(du, p11, ch))));
    out.c[ch] = hn::Div(hn::ConvertTo(df, hn::BitCast(di, sum)), scale);
  }
  return out;
}

// fog.cpp's detail::exp_nonpositive for x in [-110, 0) (other lanes: any finite result).
HWY_INLINE VD exp_nonpositive_v(DD dd, VD x) {
  using DU64 = hn::RebindToUnsigned<DD>;
  const DU64 du64;
  x = hn::Min(hn::Max(x, hn::Set(dd, -110.0)), hn::Set(dd, -0.0));
  // k: x / ln2 - 1/2 truncated towards zero, which for a negative value is its ceiling.
  const VD kd = hn::Ceil(hn::Sub(hn::Mul(x, hn::Set(dd, 1.4426950408889634)), hn::Set(dd, 0.5)));
  const VD r = hn::Sub(hn::Sub(x, hn::Mul(kd, hn::Set(dd, 6.93147180369123816490e-01))),
                       hn::Mul(kd, hn::Set(dd, 1.90821492927058770002e-10)));
  static constexpr double kInvFact[13] = {
      1.0 / 479001600.0, 1.0 / 39916800.0, 1.0 / 3628800.0, 1.0 / 362880.0, 1.0 / 40320.0, 1.0 / 5040.0, 1.0 / 720.0,
      1.0 / 120.0,       1.0 / 24.0,       1.0 / 6.0,       1.0 / 2.0,      1.0,           1.0};
  VD p = hn::Set(dd, 1.0 / 6227020800.0);
  for (double c : kInvFact) p = hn::Add(hn::Mul(p, r), hn::Set(dd, c));
  // 2^k from its exponent bits: k + 1023 in [863, 1023] is the low mantissa bits of
  // (k + 1023) + 2^52, exactly.
  const VD biased = hn::Add(hn::Add(kd, hn::Set(dd, 1023.0)), hn::Set(dd, 4503599627370496.0));
  const auto e = hn::And(hn::BitCast(du64, biased), hn::Set(du64, uint64_t{0x7FF}));
  return hn::Mul(p, hn::BitCast(dd, hn::ShiftLeft<52>(e)));
}

// fog.cpp's fog_factor of the eye distance z.
HWY_INLINE VF fog_factor_v(const FogState& fs, VF z) {
  const DD dd;
  const DF df;
  const VF one = hn::Set(df, 1.0f);
  if (fs.mode == FogMode::Linear && fs.end == fs.start) return hn::IfThenElseZero(hn::Lt(z, hn::Set(df, fs.end)), one);
  const VD zd = hn::PromoteTo(dd, z);
  VD f;
  if (fs.mode == FogMode::Linear) {
    const double e = fs.end, s = fs.start;
    f = hn::Div(hn::Sub(hn::Set(dd, e), zd), hn::Set(dd, e - s));
  } else {
    VD x;
    if (fs.mode == FogMode::Exp) {
      x = hn::Neg(hn::Mul(hn::Set(dd, static_cast<double>(fs.density)), zd));
    } else {
      const VD d = hn::Mul(hn::Set(dd, static_cast<double>(fs.density)), zd);
      x = hn::Neg(hn::Mul(d, d));
    }
    // exp_nonpositive: 1 for x >= 0, 0 below -110 and for NaN (which the clamp maps to 0 too).
    const VD ex = exp_nonpositive_v(dd, x);
    f = hn::IfThenElse(hn::Ge(x, hn::Zero(dd)), hn::Set(dd, 1.0),
                       hn::IfThenElseZero(hn::Ge(x, hn::Set(dd, -110.0)), ex));
  }
  // !(f > 0) -> 0 (also NaN), f > 1 -> 1, else the one rounding to float.
  f = hn::IfThenElseZero(hn::Gt(f, hn::Zero(dd)), f);
  return hn::DemoteTo(df, hn::Min(f, hn::Set(dd, 1.0)));
}

// The shaded colours of the N pixels from dx's lanes on (see ShadeSpan): `given` supplies the
// colours of ColorSource::Given.
struct Shaded {
  VF c[4];
};

// q0 + q1 dx + q2 dy of plane k (k = -1: 1/w), left to right as the reference's plane().
HWY_INLINE VF plane_v(DF df, const float* p, int k, float dy, VF dx) {
  const float* q = p + 3 * (k + 1);
  return hn::Add(hn::Add(hn::Set(df, q[0]), hn::Mul(hn::Set(df, q[1]), dx)), hn::Set(df, q[2] * dy));
}

// The lanes' dx: float(x0 + i) + lane is exact (pixel coordinates are below 2^24).
HWY_INLINE VF lane_dx(DF df, VF lane, int x, float ax) {
  return hn::Sub(hn::Add(hn::Add(hn::Set(df, static_cast<float>(x)), lane), hn::Set(df, 0.5f)), hn::Set(df, ax));
}

// The fog factors of a span's slots, before the rest of the shading: a loop of nothing but the
// polynomial lets the processor overlap the vectors' long dependency chains (Horner's 26 steps).
void fog_factors(const ShadeSpanState& st, float dy, int x0, int n, float* out) {
  const DD dd;
  const DF df;
  const int N = static_cast<int>(hn::Lanes(dd));
  const VF lane = hn::Iota(df, 0.0f), one = hn::Set(df, 1.0f);
  for (int i = 0; i < n; i += N) {
    const VF dx = lane_dx(df, lane, x0 + i, st.ax);
    const VF w = hn::Div(one, plane_v(df, st.planes, -1, dy, dx));
    hn::Store(fog_factor_v(*st.fog, hn::Mul(plane_v(df, st.planes, kVarFog, dy, dx), w)), df, out + i);
  }
}

// The colours of the N slots from i on; fog: their factors (fog_factors), or null.
template <class Given>
HWY_INLINE Shaded shade_lanes(const ShadeSpanState& st, bool usable, float dy, VF dx, const float* fog, Given&& given) {
  const DF df;
  const VF one = hn::Set(df, 1.0f), zero = hn::Zero(df);
  auto plane = [&](int k) { return plane_v(df, st.planes, k, dy, dx); };
  Shaded out;
  VF* col = out.c;
  if (st.source == ColorSource::Given) {
    given(col);
  } else if (st.source == ColorSource::Flat) {
    for (int ch = 0; ch < 4; ++ch) col[ch] = hn::Set(df, st.flat[ch]);
  } else {
    const VF w = hn::Div(one, plane(-1));
    for (int ch = 0; ch < 4; ++ch) col[ch] = clamp_v(hn::Mul(plane(kVarColor + ch), w), zero, one);
  }
  if (st.texture) {
    const VF q = plane(kVarTexCoord + 3);
    // texture.hpp's project: q >= the smallest normal float divides; otherwise s = t = 0 and a
    // transparent black texel.
    const auto projected = hn::Ge(q, hn::Set(df, kMinTexQ));
    const VF s = hn::IfThenElseZero(projected, sanitize_v(df, hn::Div(plane(kVarTexCoord), q)));
    const VF t = hn::IfThenElseZero(projected, sanitize_v(df, hn::Div(plane(kVarTexCoord + 1), q)));
    Texel tx = sample_v(st, usable, s, t);
    for (VF& c : tx.c) c = hn::IfThenElseZero(projected, c);
    const std::array<float, 4>& cc = st.tex.env_color;
    switch (st.tex.env) {
      case TexEnv::Modulate:
        for (int ch = 0; ch < 4; ++ch) col[ch] = hn::Mul(col[ch], tx.c[ch]);
        break;
      case TexEnv::Replace:
        for (int ch = 0; ch < 4; ++ch) col[ch] = tx.c[ch];
        break;
      case TexEnv::Decal: {
        const VF na = hn::Sub(one, tx.c[3]);
        for (int ch = 0; ch < 3; ++ch) col[ch] = hn::Add(hn::Mul(col[ch], na), hn::Mul(tx.c[ch], tx.c[3]));
        break;
      }
      case TexEnv::Blend:
        for (int ch = 0; ch < 3; ++ch)
          col[ch] = hn::Add(hn::Mul(col[ch], hn::Sub(one, tx.c[ch])), hn::Mul(hn::Set(df, cc[ch]), tx.c[ch]));
        col[3] = hn::Mul(col[3], tx.c[3]);
        break;
    }
  }
  if (fog) {
    const VF f = hn::Load(df, fog);
    const VF g = hn::Sub(one, f);
    for (int ch = 0; ch < 3; ++ch) col[ch] = hn::Add(hn::Mul(f, col[ch]), hn::Mul(g, hn::Set(df, st.fog->color[ch])));
  }
  for (int ch = 0; ch < 4; ++ch) col[ch] = clamp_v(col[ch], zero, one);
  return out;
}

void ShadeSpan(const ShadeSpanState& st, float dy, int x0, int n, float* rgba) {
  const DD dd;
  const DF df;
  const int N = static_cast<int>(hn::Lanes(dd));
  const bool usable = st.texture && onyx::usable(*st.texture);
  const VF lane = hn::Iota(df, 0.0f);
  HWY_ALIGN float fog[kMaxSpan + kShadeSpanPad];
  if (st.fog) fog_factors(st, dy, x0, n, fog);
  for (int i = 0; i < n; i += N) {
    float* out = rgba + 4 * i;
    const Shaded sh = shade_lanes(st, usable, dy, lane_dx(df, lane, x0 + i, st.ax), st.fog ? fog + i : nullptr,
                                  [&](VF* col) { hn::LoadInterleaved4(df, out, col[0], col[1], col[2], col[3]); });
    hn::StoreInterleaved4(sh.c[0], sh.c[1], sh.c[2], sh.c[3], df, out);
  }
}

// The same colours as unorm8 (formats.hpp), packed as RGBA8: the value is already in [0, 1] or NaN,
// which unorm8 maps to 0.
void ShadeSpan8(const ShadeSpanState& st, float dy, int x0, int n, uint32_t* out) {
  const DD dd;
  const DF df;
  const DI di;
  const DU du;
  const int N = static_cast<int>(hn::Lanes(dd));
  const bool usable = st.texture && onyx::usable(*st.texture);
  const VF lane = hn::Iota(df, 0.0f);
  const VD d255 = hn::Set(dd, 255.0), dhalf = hn::Set(dd, 0.5), dzero = hn::Zero(dd), done = hn::Set(dd, 1.0);
  HWY_ALIGN float fog[kMaxSpan + kShadeSpanPad];
  if (st.fog) fog_factors(st, dy, x0, n, fog);
  for (int i = 0; i < n; i += N) {
    const Shaded sh =
        shade_lanes(st, usable, dy, lane_dx(df, lane, x0 + i, st.ax), st.fog ? fog + i : nullptr, [&](VF* col) {
          for (int ch = 0; ch < 4; ++ch) col[ch] = hn::Zero(df);
        });
    VU packed = hn::Zero(du);
    for (int ch = 0; ch < 4; ++ch) {
      const VD v = hn::PromoteTo(dd, sh.c[ch]);
      VD b = hn::IfThenElseZero(hn::Gt(v, dzero), hn::Add(hn::Mul(v, d255), dhalf));
      b = hn::IfThenElse(hn::Ge(v, done), d255, b);
      packed = hn::Or(packed, hn::ShiftLeftSame(hn::BitCast(du, hn::DemoteTo(di, b)), 8 * ch));
    }
    hn::StoreU(packed, du, out + i);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace shade_simd
}  // namespace onyx
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace onyx {
namespace shade_simd {
HWY_EXPORT(ShadeSpan);
HWY_EXPORT(ShadeSpan8);
}  // namespace shade_simd

void shade_span(const ShadeSpanState& st, float dy, int x0, int n, float* rgba) {
  HWY_DYNAMIC_DISPATCH(shade_simd::ShadeSpan)(st, dy, x0, n, rgba);
}

void shade_span8(const ShadeSpanState& st, float dy, int x0, int n, uint32_t* out) {
  HWY_DYNAMIC_DISPATCH(shade_simd::ShadeSpan8)(st, dy, x0, n, out);
}

}  // namespace onyx
#endif  // HWY_ONCE
