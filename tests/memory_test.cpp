// The memory estimates and the budget (framebuffer/memory.hpp): sizes as --max-memory reads and
// messages write them, the framebuffer estimate against what the framebuffer allocates, and the
// budget's refusal.
#include <gtest/gtest.h>

#include <string>

#include "framebuffer/buffers.hpp"
#include "framebuffer/error.hpp"
#include "framebuffer/memory.hpp"

namespace onyx {
namespace {

TEST(Memory, SizesParseInBytesOrBinaryUnits) {
  EXPECT_EQ(parse_bytes("1000000"), 1000000u);
  EXPECT_EQ(parse_bytes("512M"), uint64_t{512} << 20);
  EXPECT_EQ(parse_bytes("8G"), uint64_t{8} << 30);
  EXPECT_EQ(parse_bytes("8g"), uint64_t{8} << 30);
  EXPECT_EQ(parse_bytes("8GB"), uint64_t{8} << 30);
  EXPECT_EQ(parse_bytes("8GiB"), uint64_t{8} << 30);
  EXPECT_EQ(parse_bytes("1.5G"), uint64_t{3} << 29);
  EXPECT_EQ(parse_bytes("64K"), uint64_t{64} << 10);
  EXPECT_EQ(parse_bytes("2T"), uint64_t{2} << 40);
  EXPECT_EQ(parse_bytes("100b"), 100u);
  for (const char* bad : {"", "0", "0M", "-1", "1.5", "M", "1.G", "12x", "8 G", "1e9", "nan", "inf", "99999999999T",
                          "18446744073709551616", "1GiBB", ".5G"})
    EXPECT_FALSE(parse_bytes(bad).has_value()) << bad;
}

TEST(Memory, SizesPrintInBinaryUnits) {
  EXPECT_EQ(format_bytes(0), "0 bytes");
  EXPECT_EQ(format_bytes(1), "1 byte");
  EXPECT_EQ(format_bytes(1023), "1023 bytes");
  EXPECT_EQ(format_bytes(1024), "1 KiB");
  EXPECT_EQ(format_bytes(uint64_t{512} << 20), "512 MiB");
  EXPECT_EQ(format_bytes(uint64_t{1} << 30), "1 GiB");
  EXPECT_EQ(format_bytes((uint64_t{96} << 30) / 10), "9.6 GiB");
  EXPECT_EQ(format_bytes((uint64_t{1} << 30) - 1), "1 GiB");  // not "1024 MiB"
}

// The estimate is what the framebuffer allocates with every buffer in use, for every format,
// odd sizes (padded edge tiles) included.
TEST(Memory, TheFramebufferEstimateIsWhatItsBuffersAllocate) {
  for (const ColorFormat cf : {ColorFormat::RGBA8, ColorFormat::RGBA32F})
    for (const AccumFormat af : {AccumFormat::None, AccumFormat::Int16, AccumFormat::Float32})
      for (const int stencil : {0, 8}) {
        HardwareConfig hw;
        hw.width = 100;
        hw.height = 37;
        hw.tile_size = 16;
        hw.color_format = cf;
        hw.accum_format = af;
        hw.stencil_bits = stencil;
        hw.color_buffers = 3;
        hw.depth_buffers = 2;
        FrameBuffers fb(hw);
        for (int i = 0; i < hw.color_buffers; ++i) fb.ensure_color(i);
        for (int i = 0; i < hw.depth_buffers; ++i) fb.ensure_depth(i);
        if (stencil > 0) fb.ensure_stencil();
        if (af != AccumFormat::None) fb.ensure_accum();
        EXPECT_EQ(framebuffer_memory(hw).bytes, fb.bytes_allocated()) << hw.describe();
      }
}

TEST(Memory, TheEstimateNamesEveryBuffer) {
  HardwareConfig hw;
  hw.width = hw.height = HardwareConfig::kMaxDimension;
  hw.color_format = ColorFormat::RGBA32F;
  hw.color_buffers = 4;
  const MemoryEstimate e = framebuffer_memory(hw);
  EXPECT_EQ(e.bytes, (uint64_t{16384} * 16384) * (4 * 16 + 2 * 4 + 2 + 8));
  EXPECT_EQ(e.detail,
            "16384x16384: 4 colour buffers (rgba32f, 4 GiB each), 2 Z buffers (fixed24, 1 GiB each), stencil (8 bits, "
            "512 MiB), accumulation buffer (int16, 2 GiB)");
}

TEST(Memory, TheBudgetRefusesBeyondItsLimitWithTheEstimateAndTheAdvice) {
  MemoryBudget b;
  EXPECT_FALSE(b.limited());
  EXPECT_NO_THROW(b.check("anything", MemoryEstimate{~uint64_t{0}, ""}, ""));
  b.max_bytes = uint64_t{1} << 30;
  b.name = "--max-memory";
  EXPECT_EQ(b.left_after(uint64_t{1} << 29), uint64_t{1} << 29);
  EXPECT_EQ(b.left_after(uint64_t{2} << 30), 0u);
  MemoryEstimate e;
  e.add(uint64_t{3} << 30, "three buffers");
  e.add(uint64_t{1} << 29, "an image");
  try {
    b.check("the framebuffer", e, "lower --width");
    FAIL() << "expected an error";
  } catch (const Error& err) {
    EXPECT_STREQ(err.what(),
                 "the framebuffer needs 3.5 GiB (three buffers, an image) but --max-memory is 1 GiB; lower --width");
  }
  EXPECT_NO_THROW(b.check("it", MemoryEstimate{uint64_t{1} << 30, ""}, ""));  // the limit itself is within
}

TEST(Memory, TheDefaultIsHalfOfTheMachinesMemory) {
  EXPECT_GT(physical_memory_bytes(), 0u);
  EXPECT_EQ(default_memory_budget(), physical_memory_bytes() / 100 * kDefaultBudgetPercent);
}

}  // namespace
}  // namespace onyx
