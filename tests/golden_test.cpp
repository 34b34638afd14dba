// Golden images: FNV-1a 64 hashes of the raw buffer bytes of fixed renders. They must not
// change silently: a change in any unit's arithmetic, the raster rules or the demo shows here.
// The same values must come out of g++ and clang++ (DESIGN.md rule 4). To update after an
// intended change, run this test and paste the printed values, and say why in the commit.
#include <gtest/gtest.h>

#include <string>

#include "framebuffer/simd.hpp"
#include "io/image_io.hpp"
#include "pipeline/context.hpp"
#include "techniques/frame/demo.hpp"

namespace onyx {
namespace {

struct Hashes {
  std::string color, depth0, depth1, stencil;
};

Hashes render(HardwareConfig hw, bool two_pass) {
  hw.width = 160;
  hw.height = 120;
  Context ctx(hw);
  DemoSettings s;
  s.two_pass = two_pass;
  s.wireframe = true;
  render_demo(ctx, s);
  Hashes h;
  const ColorImage c = ctx.read_color(0);
  h.color = hex64(fnv1a64(c.data(), c.bytes()));
  const DepthImage d0 = ctx.read_depth(0), d1 = ctx.read_depth(1);
  h.depth0 = hex64(fnv1a64(d0.values.data(), d0.values.size() * 4));
  h.depth1 = hex64(fnv1a64(d1.values.data(), d1.values.size() * 4));
  if (hw.stencil_bits > 0) {
    const StencilImage st = ctx.read_stencil();
    h.stencil = hex64(fnv1a64(st.values.data(), st.values.size() * 2));
  }
  std::printf("color %s depth0 %s depth1 %s stencil %s\n", h.color.c_str(), h.depth0.c_str(), h.depth1.c_str(),
              h.stencil.c_str());
  return h;
}

TEST(Golden, DemoTwoPassRgba8Fixed24) {
  const Hashes h = render(HardwareConfig{}, true);
  EXPECT_EQ(h.color, "d19fe2464b16addd");
  EXPECT_EQ(h.depth0, "80a69197c1fb9325");  // CURRENT of the last, empty iteration: ZMIN
  EXPECT_EQ(h.depth1, "e35fedc282203553");  // the nearest layer's depth
  EXPECT_EQ(h.stencil, "1bb8591be748fcf0");
}

// The same bits from every instruction set the SIMD kernels dispatch to (DESIGN.md rule 4).
TEST(Golden, EverySimdTargetGivesTheSameHashes) {
  for (const int64_t target : simd::available_targets()) {
    simd::force_targets(target);
    const Hashes h = render(HardwareConfig{}, true);
    const Hashes f = [] {
      HardwareConfig hw;
      hw.color_format = ColorFormat::RGBA32F;
      hw.depth_format = DepthFormat::Float32;
      hw.accum_format = AccumFormat::Float32;
      return render(hw, false);
    }();
    simd::force_targets(0);
    const std::string name = simd::target_name_of(target);
    EXPECT_EQ(h.color, "d19fe2464b16addd") << name;
    EXPECT_EQ(h.depth0, "80a69197c1fb9325") << name;
    EXPECT_EQ(h.depth1, "e35fedc282203553") << name;
    EXPECT_EQ(h.stencil, "1bb8591be748fcf0") << name;
    EXPECT_EQ(f.color, "19a3f2a8d349051f") << name;
    EXPECT_EQ(f.depth1, "9a3c534ccf7e8b71") << name;
  }
}

TEST(Golden, DemoOnePassMatchesTwoPassColour) {
  const Hashes a = render(HardwareConfig{}, true);
  const Hashes b = render(HardwareConfig{}, false);
  EXPECT_EQ(a.color, b.color);  // 8-bit colour survives the int16 accumulation round trip exactly
}

TEST(Golden, DemoFloatColourFloatDepth) {
  HardwareConfig hw;
  hw.color_format = ColorFormat::RGBA32F;
  hw.depth_format = DepthFormat::Float32;
  hw.accum_format = AccumFormat::Float32;
  const Hashes h = render(hw, false);
  EXPECT_EQ(h.color, "19a3f2a8d349051f");
  EXPECT_EQ(h.depth1, "9a3c534ccf7e8b71");
}

TEST(Golden, DemoFixed16DepthFourSubpixelBits) {
  HardwareConfig hw;
  hw.depth_format = DepthFormat::Fixed16;
  hw.subpixel_bits = 4;
  const Hashes h = render(hw, true);
  EXPECT_EQ(h.color, "9ef2a2f928493d62");
  EXPECT_EQ(h.depth1, "86ac015f3ac8f877");
}

}  // namespace
}  // namespace onyx
