// The SIMD kernels (framebuffer/simd.hpp) equal the scalar reference bit for bit and counter for
// counter, on every instruction set this machine offers: each test runs once per target, forced
// (AVX-512, AVX2, SSE4, the portable EMU128 and the one-lane scalar as available), over random
// state, random buffer contents and spans of every length up to the longest tile row.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <random>
#include <string>

#include "framebuffer/fragment_ops.hpp"
#include "framebuffer/simd.hpp"
#include "framebuffer/units.hpp"
#include "raster/shade_span.hpp"
#include "raster/vertex.hpp"

namespace onyx {
namespace {

// What a span's slots beyond its end hold before a kernel runs, and must hold after.
constexpr uint32_t kUntouched = 0xA5A5A5A5u;

class SimdTarget : public ::testing::TestWithParam<int64_t> {
 protected:
  void SetUp() override { simd::force_targets(GetParam()); }
  void TearDown() override { simd::force_targets(0); }
};

std::string target_label(const ::testing::TestParamInfo<int64_t>& info) {
  std::string s = simd::target_name_of(info.param);
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return s;
}

INSTANTIATE_TEST_SUITE_P(Targets, SimdTarget, ::testing::ValuesIn(simd::available_targets()), target_label);

TEST(SimdTargets, TheMachineOffersMoreThanThePortablePath) {
  // On x86-64 Highway compiles SSE4, AVX2 and AVX-512 besides the portable code; a dispatch
  // table of one entry would mean the runtime dispatch is not built in.
  EXPECT_GE(simd::available_targets().size(), 2u);
  EXPECT_FALSE(simd::target_name().empty());
}

struct Rng {
  std::mt19937 gen;
  explicit Rng(uint32_t seed) : gen(seed) {}
  uint32_t operator()() { return static_cast<uint32_t>(gen()); }
  int pick(int n) { return static_cast<int>((*this)() % static_cast<uint32_t>(n)); }
};

// Random state, random buffer contents: the dispatched depth/stencil stage and the reference leave
// the same buffers, the same survivors and the same counters.
TEST_P(SimdTarget, TheForcedTargetIsTheOneThatRuns) { EXPECT_EQ(simd::dispatched_target(), GetParam()); }

TEST_P(SimdTarget, DepthStencilStageEqualsReference) {
  Rng rng(7);
  for (int bits : {1, 3, 8, 16})
    for (int nz : {1, 2, 3, 4})
      for (int trial = 0; trial < 60; ++trial) {
        HardwareConfig hw;
        hw.width = kMaxSpan;  // one tile: a span never leaves its tile
        hw.height = 2;
        hw.tile_size = kMaxSpan;
        hw.depth_buffers = nz;
        hw.stencil_bits = bits;
        hw.depth_format = DepthFormat::Fixed16;
        FrameBuffers a(hw), b(hw);
        a.ensure_stencil();
        b.ensure_stencil();
        const uint32_t smax = stencil_max(bits);
        for (int k = 0; k < nz; ++k) {
          a.ensure_depth(k);
          b.ensure_depth(k);
        }
        for (size_t p = 0; p < a.storage_pixels(); ++p) {
          a.stencil()[p] = b.stencil()[p] = static_cast<uint16_t>(rng() & smax);
          for (int k = 0; k < nz; ++k) a.depth(k)[p] = b.depth(k)[p] = rng() % 8u;  // many ties
        }
        FragmentState st;
        st.stencil.enabled = rng.pick(4) != 0;
        st.stencil.two_sided = rng.pick(2) != 0;
        for (StencilFaceState* f : {&st.stencil.front, &st.stencil.back}) {
          f->func = static_cast<CompareFunc>(rng.pick(9));
          f->ref = rng() & smax;
          f->value_mask = rng.pick(2) ? 0xFFFFFFFFu : rng();
          f->write_mask = rng.pick(2) ? 0xFFFFFFFFu : rng();
          f->replace_value = rng() & smax;
          f->sfail = static_cast<StencilOp>(rng.pick(8));
          f->zfail = static_cast<StencilOp>(rng.pick(8));
          f->zpass = static_cast<StencilOp>(rng.pick(8));
        }
        for (int k = 0; k < nz; ++k) st.depth.func[static_cast<size_t>(k)] = static_cast<CompareFunc>(rng.pick(9));
        st.depth.write = rng.pick(nz + 1) - 1;
        FragmentSpan sa;
        std::fill_n(sa.alive, kMaxSpan, uint8_t{1});
        sa.n = 1 + rng.pick(kMaxSpan);
        sa.x0 = rng.pick(kMaxSpan - sa.n + 1);
        sa.y = rng.pick(2);
        sa.facing = rng.pick(2) ? Face::Front : Face::Back;
        const int dead = rng.pick(3);  // some spans all alive, some sparse
        for (int i = 0; i < sa.n; ++i) {
          sa.alive[i] = dead == 0 || rng.pick(5) != 0;
          sa.z[i] = rng() % 8u;
        }
        FragmentSpan sb = sa;
        UnitCounters ca, cb;
        // The kernel itself: depth_stencil_stage sends the shortest spans to the reference.
        const int pa = simd::depth_stencil(st, a, sa, ca);
        const int pb = depth_stencil_stage_reference(st, b, sb, cb);
        ASSERT_EQ(pa, pb);
        ASSERT_TRUE(ca == cb);
        for (int i = 0; i < kMaxSpan; ++i) ASSERT_EQ(sa.alive[i], sb.alive[i]) << i;  // beyond n: untouched
        for (size_t p = 0; p < a.storage_pixels(); ++p) {
          ASSERT_EQ(a.stencil()[p], b.stencil()[p]) << p;
          for (int k = 0; k < nz; ++k) ASSERT_EQ(a.depth(k)[p], b.depth(k)[p]) << p;
        }
      }
}

TEST_P(SimdTarget, DepthSpanEqualsTheQuantizer) {
  Rng rng(11);
  std::uniform_real_distribution<double> u(-0.5, 1.5), slope(-0.01, 0.01);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (DepthFormat f : {DepthFormat::Fixed16, DepthFormat::Fixed24, DepthFormat::Fixed32, DepthFormat::Float32}) {
    const DepthQuantizer q(f);
    for (int trial = 0; trial < 2000; ++trial) {
      double zrow = u(rng.gen), dzdx = slope(rng.gen);
      if (trial % 50 == 1) zrow = nan;
      if (trial % 50 == 2) dzdx = inf;
      if (trial % 50 == 3) zrow = -0.0, dzdx = 0.0;
      if (trial % 50 == 4) dzdx = 1.0 / 3.0;  // crosses 0 and 1 within the span
      // The rasterizer's px0 is (x0 + 1/2) - zx for the triangle's reference point zx: any double,
      // so px0 + i must be one rounding (not (px0 + i0) + lane, which can round twice).
      const double px0 = trial % 2 == 0 ? static_cast<double>(rng.pick(4096)) + 0.5
                                        : static_cast<double>(rng.pick(4096)) + 0.5 - u(rng.gen) * 977.123456789;
      const int n = 1 + rng.pick(kMaxSpan);
      uint32_t out[kMaxSpan];
      std::fill_n(out, kMaxSpan, kUntouched);
      simd::quantize_depth_span(zrow, dzdx, px0, n, q, out);
      for (int i = 0; i < n; ++i)
        ASSERT_EQ(out[i], q(zrow + dzdx * (px0 + static_cast<double>(i))))
            << "format " << static_cast<int>(f) << " zrow " << zrow << " dzdx " << dzdx << " i " << i;
      for (int i = n; i < kMaxSpan; ++i) ASSERT_EQ(out[i], kUntouched) << "written beyond the span at " << i;
    }
  }
}

TEST_P(SimdTarget, BlendSpanEqualsTheBlendUnit) {
  Rng rng(5);
  BlendState add, over;
  add.color = add.alpha = {BlendFactor::One, BlendFactor::One, BlendEquation::Add};
  over.color = over.alpha = {BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha, BlendEquation::Add};
  const BlendState replace;
  for (const BlendState* b : std::initializer_list<const BlendState*>{&replace, &add, &over})
    for (int trial = 0; trial < 300; ++trial) {
      const int n = 1 + rng.pick(kMaxSpan);
      const bool flat = rng.pick(2) != 0;
      const uint32_t wm = rng.pick(2) ? 0xFFFFFFFFu : rng();
      uint32_t src[kMaxSpan], dst[kMaxSpan], want[kMaxSpan];
      uint8_t alive[kMaxSpan];
      std::fill_n(dst, kMaxSpan, kUntouched);
      std::fill_n(alive, kMaxSpan, uint8_t{1});  // beyond the span: alive, but not the kernel's to write
      const uint32_t flat_src = rng();
      uint64_t live = 0;
      for (int i = 0; i < n; ++i) {
        src[i] = flat ? flat_src : rng();
        dst[i] = want[i] = rng();
        alive[i] = rng.pick(4) != 0;
        if (alive[i]) want[i] = (dst[i] & ~wm) | (blend8(*b, src[i], dst[i]) & wm), ++live;
      }
      const uint64_t got = simd::blend_span8(blend8_mode(*b), flat ? nullptr : src, flat_src, alive, n, wm, dst);
      ASSERT_EQ(got, live);
      for (int i = 0; i < n; ++i) ASSERT_EQ(dst[i], want[i]) << "mode " << static_cast<int>(blend8_mode(*b));
      for (int i = n; i < kMaxSpan; ++i) ASSERT_EQ(dst[i], kUntouched) << "written beyond the span at " << i;
    }
}

TEST_P(SimdTarget, ApplyStencilSpanEqualsTheStencilUnit) {
  Rng rng(9);
  for (int bits : {1, 4, 8, 16})
    for (int trial = 0; trial < 200; ++trial) {
      const uint32_t smax = stencil_max(bits);
      StencilFaceState f;
      f.func = static_cast<CompareFunc>(rng.pick(9));
      f.ref = rng() & smax;
      f.value_mask = rng.pick(2) ? 0xFFFFFFFFu : rng();
      f.write_mask = rng.pick(2) ? 0xFFFFFFFFu : rng();
      f.replace_value = rng() & smax;
      f.sfail = static_cast<StencilOp>(rng.pick(8));
      f.zpass = static_cast<StencilOp>(rng.pick(8));
      const int n = 1 + rng.pick(kMaxSpan);
      uint16_t p[kMaxSpan], want[kMaxSpan];
      uint64_t writes = 0;
      for (int i = 0; i < n; ++i) {
        p[i] = static_cast<uint16_t>(rng() & smax);
        const uint32_t ns = stencil_update(f, stencil_test(f, p[i], smax) ? f.zpass : f.sfail, p[i], smax);
        want[i] = static_cast<uint16_t>(ns);
        writes += ns != p[i];
      }
      ASSERT_EQ(simd::apply_stencil_span(f, smax, p, n), writes);
      for (int i = 0; i < n; ++i) ASSERT_EQ(p[i], want[i]);
    }
}

TEST_P(SimdTarget, AccumulationSpansEqualTheAccumulationUnit) {
  Rng rng(13);
  const float values[] = {1.0f / 20.0f, 1.0f, 0.5f, -0.75f, 2.0f, 1e-7f, -3.0e5f, 7.0e30f, 1.0f / 3.0f};
  for (float v : values)
    for (int trial = 0; trial < 40; ++trial) {
      const int n = 1 + rng.pick(kMaxSpan);
      const bool load = rng.pick(3) == 0;
      uint32_t color[kMaxSpan];
      int16_t accum[4 * kMaxSpan], want[4 * kMaxSpan];
      for (int i = 0; i < n; ++i) {
        color[i] = rng();
        for (int ch = 0; ch < 4; ++ch) {
          const int j = 4 * i + ch;
          accum[j] = static_cast<int16_t>(rng());
          const double q = static_cast<double>((color[i] >> (8 * ch)) & 0xFFu) * v * 32767.0 / 255.0;
          want[j] = saturate16((load ? 0 : accum[j]) + round_half_away(q));
        }
      }
      simd::accumulate_span8_int16(color, n, v, load, accum);
      for (int j = 0; j < 4 * n; ++j) ASSERT_EQ(accum[j], want[j]) << "v " << v << " j " << j;

      // RETURN of the same buffer through a random write mask.
      const uint32_t wm = rng.pick(2) ? 0xFFFFFFFFu : rng();
      uint32_t out[kMaxSpan], expect[kMaxSpan];
      for (int i = 0; i < n; ++i) {
        out[i] = rng();
        uint32_t packed = 0;
        for (int ch = 0; ch < 4; ++ch) {
          const double x = static_cast<double>(accum[4 * i + ch]) * v * 255.0 / 32767.0;
          const uint32_t byte = !(x > 0.0) ? 0u : x >= 255.0 ? 255u : static_cast<uint32_t>(x + 0.5);
          packed |= byte << (8 * ch);
        }
        expect[i] = (out[i] & ~wm) | (packed & wm);
      }
      simd::return_span_int16_8(accum, n, v, wm, out);
      for (int i = 0; i < n; ++i) ASSERT_EQ(out[i], expect[i]) << "v " << v << " i " << i;
    }
}

TEST_P(SimdTarget, GouraudSpanEqualsTheRasterizersFloatOperations) {
  Rng rng(17);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f), small(-0.05f, 0.05f), pos(50.0f, 900.0f);
  for (int trial = 0; trial < 400; ++trial) {
    float planes[15];  // 1/w, then r, g, b, a over w: {a, d/dx, d/dy}
    for (int k = 0; k < 15; ++k) planes[k] = k % 3 == 0 ? u(rng.gen) : small(rng.gen);
    planes[0] = trial % 40 == 0 ? 0.0f : std::abs(planes[0]) + 0.1f;  // 1/w > 0; once 0: w infinite
    const float ax = pos(rng.gen), dy = small(rng.gen) * 100.0f;
    const int x0 = rng.pick(800), n = 1 + rng.pick(kMaxSpan);
    uint32_t out[kMaxSpan];
    std::fill_n(out, kMaxSpan, kUntouched);
    simd::gouraud_span8(planes, ax, dy, x0, n, out);
    for (int i = 0; i < n; ++i) {
      const float dx = (static_cast<float>(x0 + i) + 0.5f) - ax;
      const float w = 1.0f / (planes[0] + planes[1] * dx + planes[2] * dy);
      uint32_t want = 0;
      for (int ch = 0; ch < 4; ++ch) {
        const float* q = planes + 3 * (ch + 1);
        want |= static_cast<uint32_t>(unorm8(std::clamp((q[0] + q[1] * dx + q[2] * dy) * w, 0.0f, 1.0f))) << (8 * ch);
      }
      ASSERT_EQ(out[i], want) << "trial " << trial << " pixel " << i;
    }
    for (int i = n; i < kMaxSpan; ++i) ASSERT_EQ(out[i], kUntouched) << "written beyond the span at " << i;
  }
}

// The shading kernel (raster/shade_span.hpp) against its one-fragment-at-a-time reference: random
// textures of every small size (non-powers of two, 1 x N), both filters and wraps, every texture
// environment, every fog mode (with LINEAR's degenerate end == start), every colour source, and
// planes that reach q <= 0, coordinates beyond REPEAT's 2^23 and fog exponents below -110.
TEST_P(SimdTarget, ShadeSpanEqualsTheReference) {
  Rng rng(23);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f), sym(-1.0f, 1.0f);
  constexpr int kPlanes = 3 * (1 + kVarFog + 1);
  uint64_t compared = 0, behind = 0, fogged_out = 0;
  for (int trial = 0; trial < 600; ++trial) {
    Texture tex;
    tex.width = 1 + rng.pick(40);
    tex.height = 1 + rng.pick(40);
    tex.texels.resize(static_cast<size_t>(tex.width) * static_cast<size_t>(tex.height));
    for (uint32_t& t : tex.texels) t = rng();
    if (trial % 29 == 0) tex.texels.pop_back();  // fails validate: samples as opaque white
    FogState fog;
    fog.enabled = true;
    fog.mode = static_cast<FogMode>(rng.pick(3));
    fog.density = 0.6f * unit(rng.gen);
    fog.start = 4.0f * sym(rng.gen);
    fog.end = trial % 17 == 0 ? fog.start : fog.start + 10.0f * sym(rng.gen);
    for (float& c : fog.color) c = unit(rng.gen);
    ShadeSpanState st;
    if (rng.pick(5) != 0) {
      st.texture = &tex;
      st.tex.enabled = true;
      st.tex.filter = static_cast<TexFilter>(rng.pick(2));
      st.tex.wrap_s = static_cast<TexWrap>(rng.pick(2));
      st.tex.wrap_t = static_cast<TexWrap>(rng.pick(2));
      st.tex.env = static_cast<TexEnv>(rng.pick(4));
      for (float& c : st.tex.env_color) c = unit(rng.gen);
    }
    if (rng.pick(4) != 0) st.fog = &fog;
    st.source = static_cast<ColorSource>(rng.pick(3));
    for (float& c : st.flat) c = unit(rng.gen);
    float planes[kPlanes];
    for (int k = 0; k < kPlanes; ++k) planes[k] = k % 3 == 0 ? 2.0f * sym(rng.gen) : 0.01f * sym(rng.gen);
    planes[0] = std::abs(planes[0]) + 0.05f;  // 1/w > 0
    const float coord_scale = trial % 7 == 0 ? 3e7f : (trial % 3 == 0 ? 40.0f : 2.0f);
    for (int k = kVarTexCoord; k < kVarTexCoord + 2; ++k)
      for (int j = 0; j < 3; ++j) planes[3 * (k + 1) + j] *= coord_scale;
    float* q = planes + 3 * (kVarTexCoord + 3 + 1);
    q[0] = trial % 5 == 0 ? 0.2f * sym(rng.gen) : 1.0f + unit(rng.gen);  // q crosses 0 within some spans
    float* z = planes + 3 * (kVarFog + 1);
    z[0] = 30.0f * unit(rng.gen);
    z[1] = 0.2f * sym(rng.gen);
    st.planes = planes;
    st.ax = 300.0f * unit(rng.gen);
    const float dy = 40.0f * sym(rng.gen);
    FragmentSpan span;
    span.x0 = rng.pick(600);
    span.n = 1 + rng.pick(kMaxSpan);
    const bool all_alive = rng.pick(3) == 0;
    for (int i = 0; i < span.n; ++i) span.alive[i] = all_alive || rng.pick(4) != 0;
    static float fast[4 * (kMaxSpan + kShadeSpanPad)], ref[4 * (kMaxSpan + kShadeSpanPad)];
    for (float& v : fast) v = 2.0f * unit(rng.gen) - 0.5f;  // given colours are not clamped yet
    std::copy(std::begin(fast), std::end(fast), ref);
    shade_span(st, dy, span.x0, span.n, fast);
    static uint32_t packed[kMaxSpan + kShadeSpanPad];
    if (st.source != ColorSource::Given) shade_span8(st, dy, span.x0, span.n, packed);
    shade_span_reference(st, dy, span, ref);
    for (int i = 0; i < span.n; ++i) {
      if (!span.alive[i]) continue;
      ++compared;
      ASSERT_EQ(std::memcmp(fast + 4 * i, ref + 4 * i, 4 * sizeof(float)), 0)
          << "trial " << trial << " slot " << i << ": " << fast[4 * i] << " " << fast[4 * i + 1] << " "
          << fast[4 * i + 2] << " " << fast[4 * i + 3] << " against " << ref[4 * i] << " " << ref[4 * i + 1] << " "
          << ref[4 * i + 2] << " " << ref[4 * i + 3];
      if (st.source != ColorSource::Given) {
        uint32_t want = 0;
        for (int ch = 0; ch < 4; ++ch) want |= static_cast<uint32_t>(unorm8(ref[4 * i + ch])) << (8 * ch);
        ASSERT_EQ(packed[i], want) << "trial " << trial << " slot " << i << " (RGBA8)";
      }
      const float dx = (static_cast<float>(span.x0 + i) + 0.5f) - st.ax;
      behind += st.texture && !(q[0] + q[1] * dx + q[2] * dy >= kMinTexQ);
      fogged_out += st.fog && ref[4 * i] == fog.color[0] && ref[4 * i + 1] == fog.color[1];
    }
  }
  // The random state reaches the rules' corners: fragments behind the projector, fully fogged.
  EXPECT_GT(compared, 20000u);
  EXPECT_GT(behind, 100u);
  EXPECT_GT(fogged_out, 100u);
}

}  // namespace
}  // namespace onyx
