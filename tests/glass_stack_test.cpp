// Every exact transparency method on the bundled glass-stack scene (8 staggered layers and two
// quads crossing them and each other) against the exact reference (fragments captured, sorted
// and composited in double): within 1 LSB per RGB channel on every pixel, iterations = layers
// + 1. The colour buffers are RGBA32F so that the comparison is of the methods, not of 8-bit
// rounding; at RGBA8 the rounding of each layer's blend adds up (bench/studies/transparency_study.sh
// measures it), and the back-to-front methods stay within the bound derived below.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "scenes/bundled.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/transparency.hpp"

namespace onyx {
namespace {

HardwareConfig hw_f32() {
  HardwareConfig hw;
  hw.width = 160;
  hw.height = 128;
  hw.color_format = ColorFormat::RGBA32F;
  hw.accum_format = AccumFormat::Float32;
  hw.depth_buffers = 4;
  hw.color_buffers = 4;
  hw.threads = 2;
  return hw;
}

struct Rendered {
  TransparencyResult result;
  ColorImage image;
};

Rendered render(const Scene& scene, const HardwareConfig& hw, TransparencyMethod m) {
  Context ctx(hw);
  RenderSettings s;
  s.method_set = true;
  s.method = m;
  s.max_iterations = 32;
  Rendered r;
  r.result = render_scene(ctx, scene, s).transparency;
  r.image = ctx.read_color(0);
  return r;
}

int lsb(const ColorImage& img, size_t i) {
  if (img.format == ColorFormat::RGBA8) return img.rgba8[i];
  return static_cast<int>(std::floor(std::clamp(img.rgba32f[i], 0.0f, 1.0f) * 255.0 + 0.5));
}

int max_rgb_difference(const ColorImage& a, const ColorImage& b) {
  int worst = 0;
  const size_t n = static_cast<size_t>(a.width) * static_cast<size_t>(a.height);
  for (size_t p = 0; p < n; ++p)
    for (size_t ch = 0; ch < 3; ++ch) worst = std::max(worst, std::abs(lsb(a, 4 * p + ch) - lsb(b, 4 * p + ch)));
  return worst;
}

const Scene& glass_stack() {
  static const Scene s = load_gltf(resolve_scene("glass-stack"));
  return s;
}

class GlassStack : public ::testing::TestWithParam<TransparencyMethod> {};

TEST_P(GlassStack, ExactMethodEqualsTheReferenceWithin1Lsb) {
  const HardwareConfig hw = hw_f32();
  const Rendered ref = render(glass_stack(), hw, TransparencyMethod::Reference);
  ASSERT_GE(ref.result.layers, 8);  // the stack's depth complexity somewhere in the picture
  const Rendered got = render(glass_stack(), hw, GetParam());
  EXPECT_LE(max_rgb_difference(got.image, ref.image), 1);
  EXPECT_TRUE(got.result.complete);
  EXPECT_EQ(got.result.layers, ref.result.layers);
  if (GetParam() != TransparencyMethod::DualPeel) {
    EXPECT_EQ(got.result.iterations, ref.result.layers + 1);
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, GlassStack,
                         ::testing::Values(TransparencyMethod::Btf2, TransparencyMethod::Btf1,
                                           TransparencyMethod::FtbDz, TransparencyMethod::FtbTz,
                                           TransparencyMethod::FtbCopy, TransparencyMethod::DualPeel),
                         [](const auto& p) {
                           std::string n(to_string(p.param));
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

// At RGBA8 each back-to-front blend rounds once (|r| <= 1/2 LSB) and the error of the layers
// below is scaled by (1 - a): |e| <= 1/2 * sum_k (1 - a_min)^k < 1 / (2 a_min), plus 1/2 for
// the reference's own rounding. The stack's least opacity is 0.3: |difference| <= 2 LSB.
TEST(GlassStack, BackToFrontAtRgba8StaysWithinTheRoundingBound) {
  HardwareConfig hw = hw_f32();
  hw.color_format = ColorFormat::RGBA8;
  double a_min = 1.0;
  for (const SceneMaterial& m : glass_stack().materials)
    if (m.alpha_mode == AlphaMode::Blend) a_min = std::min(a_min, static_cast<double>(m.base_color.a));
  const int bound = static_cast<int>(std::floor(0.5 / a_min + 0.5));
  ASSERT_EQ(bound, 2);
  const Rendered ref = render(glass_stack(), hw, TransparencyMethod::Reference);
  for (TransparencyMethod m : {TransparencyMethod::Btf2, TransparencyMethod::Btf1})
    EXPECT_LE(max_rgb_difference(render(glass_stack(), hw, m).image, ref.image), bound) << to_string(m);
}

}  // namespace
}  // namespace onyx
