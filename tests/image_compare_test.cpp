// The image comparison behind `onyx compare` (io/image_compare.hpp): statistics against
// hand-computed values, symmetry, the refusals (sizes, non-finite values, missing and unreadable
// files), exact PNG and EXR round trips through write_color_image, the error map's ramp and
// legend, and the JSON text.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "framebuffer/error.hpp"
#include "io/image_compare.hpp"
#include "io/image_io.hpp"

namespace onyx {
namespace {

// A directory of its own under the test temp dir (pid: test cases run as separate processes,
// maybe at once), removed at the end of the test.
class ScratchDir {
 public:
  ScratchDir()
      : dir_(std::filesystem::path(::testing::TempDir()) /
             ("onyx_image_compare_" + std::to_string(::getpid()) + "_" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name())) {
    std::filesystem::create_directories(dir_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  std::filesystem::path dir_;
};

RgbImage uniform(int w, int h, float v) {
  RgbImage img;
  img.width = w;
  img.height = h;
  img.rgb.assign(static_cast<size_t>(w) * h * 3, v);
  return img;
}

float& at(RgbImage& img, int x, int y, int k) { return img.rgb[(static_cast<size_t>(y) * img.width + x) * 3 + k]; }
float at(const RgbImage& img, int x, int y, int k) { return img.rgb[(static_cast<size_t>(y) * img.width + x) * 3 + k]; }

// A deterministic image with every channel different (values in [0, 1)).
RgbImage pattern(int w, int h, unsigned seed) {
  RgbImage img = uniform(w, h, 0.0f);
  uint32_t s = seed;
  for (float& v : img.rgb) {
    s = s * 1664525u + 1013904223u;
    v = static_cast<float>(s >> 8) / 16777216.0f;
  }
  return img;
}

std::string thrown_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

// The 4x4 image with one pixel, (2, 1) from the top left, off by 0.5 in green.
struct OnePixelOff {
  RgbImage a = uniform(4, 4, 0.25f), b = uniform(4, 4, 0.25f);
  OnePixelOff() { at(b, 2, 1, 1) = 0.75f; }
};

TEST(ImageCompare, IdenticalImagesHaveNoError) {
  const RgbImage a = pattern(5, 3, 1);
  const CompareResult r = compare_images(a, a);
  EXPECT_EQ(r.width, 5);
  EXPECT_EQ(r.height, 3);
  EXPECT_EQ(r.pixels, 15u);
  EXPECT_EQ(r.rmse, 0.0);
  EXPECT_TRUE(std::isinf(r.psnr) && r.psnr > 0.0) << r.psnr;
  EXPECT_EQ(r.max_abs, 0.0);
  EXPECT_EQ(r.mean_abs, 0.0);
  EXPECT_EQ(r.over_pixels, 0u);
  EXPECT_EQ(r.over_share, 0.0);
  EXPECT_EQ(r.threshold, 0.01);
  EXPECT_EQ(r.error, std::vector<float>(15, 0.0f));
}

TEST(ImageCompare, OnePixelOffByHalfGivesHandComputedStatistics) {
  const OnePixelOff t;
  const CompareResult r = compare_images(t.a, t.b);
  // One of 48 channel values differs, by 0.5.
  EXPECT_DOUBLE_EQ(r.rmse, std::sqrt(0.25 / 48.0));
  EXPECT_DOUBLE_EQ(r.psnr, 20.0 * std::log10(1.0 / std::sqrt(0.25 / 48.0)));
  EXPECT_EQ(r.max_abs, 0.5);
  EXPECT_DOUBLE_EQ(r.mean_abs, 0.5 / 48.0);
  EXPECT_EQ(r.over_pixels, 1u);
  EXPECT_EQ(r.over_share, 1.0 / 16.0);
  std::vector<float> want(16, 0.0f);
  want[1 * 4 + 2] = 0.5f;  // row 1 from the top, column 2
  EXPECT_EQ(r.error, want);
}

TEST(ImageCompare, ThresholdIsStrict) {
  const OnePixelOff t;
  EXPECT_EQ(compare_images(t.a, t.b, {0.5}).over_pixels, 0u);  // 0.5 does not exceed 0.5
  EXPECT_EQ(compare_images(t.a, t.b, {0.4999}).over_pixels, 1u);
  EXPECT_EQ(compare_images(t.a, t.b, {0.0}).over_pixels, 1u);
  EXPECT_EQ(compare_images(t.a, t.b, {0.5}).threshold, 0.5);
}

TEST(ImageCompare, SymmetricInAAndB) {
  const RgbImage a = pattern(7, 5, 3), b = pattern(7, 5, 4);
  const CompareResult ab = compare_images(a, b), ba = compare_images(b, a);
  EXPECT_GT(ab.rmse, 0.0);
  EXPECT_EQ(ab.rmse, ba.rmse);
  EXPECT_EQ(ab.psnr, ba.psnr);
  EXPECT_EQ(ab.max_abs, ba.max_abs);
  EXPECT_EQ(ab.mean_abs, ba.mean_abs);
  EXPECT_EQ(ab.over_pixels, ba.over_pixels);
  EXPECT_EQ(ab.error, ba.error);
}

TEST(ImageCompare, PsnrOfUniformOffsetIsMinus20Log10Offset) {
  for (double d : {0.5, 0.125, 1.0 / 1024.0, 0.75}) {
    const RgbImage a = uniform(3, 2, 0.25f), b = uniform(3, 2, static_cast<float>(0.25 + d));
    const CompareResult r = compare_images(a, b);
    EXPECT_DOUBLE_EQ(r.rmse, d);
    EXPECT_NEAR(r.psnr, -20.0 * std::log10(d), 1e-12) << "offset " << d;
    EXPECT_EQ(r.over_pixels, d > 0.01 ? 6u : 0u);
  }
}

TEST(ImageCompare, SizeMismatchIsRefusedNamingBothSizes) {
  const std::string m = thrown_message([] { compare_images(uniform(4, 4, 0.0f), uniform(5, 3, 0.0f)); });
  EXPECT_NE(m.find("4x4"), std::string::npos) << m;
  EXPECT_NE(m.find("5x3"), std::string::npos) << m;
}

TEST(ImageCompare, NonFiniteValuesAreRefusedNamingPixelAndImage) {
  RgbImage a = uniform(5, 4, 0.5f), b = uniform(5, 4, 0.5f);  // not square: x and y cannot swap
  b.source = "render.exr";
  at(b, 3, 2, 2) = std::numeric_limits<float>::quiet_NaN();
  std::string m = thrown_message([&] { compare_images(a, b); });
  EXPECT_NE(m.find("image B ('render.exr')"), std::string::npos) << m;
  EXPECT_NE(m.find("nan"), std::string::npos) << m;
  EXPECT_NE(m.find("(3, 2)"), std::string::npos) << m;
  EXPECT_NE(m.find("channel B"), std::string::npos) << m;

  at(a, 0, 1, 0) = std::numeric_limits<float>::infinity();
  m = thrown_message([&] { compare_images(a, b); });
  EXPECT_NE(m.find("image A has a non-finite value (+inf) at pixel (0, 1)"), std::string::npos) << m;
}

TEST(ImageCompare, MalformedInputsAreRefused) {
  RgbImage short_data = uniform(2, 2, 0.0f);
  short_data.rgb.pop_back();
  EXPECT_NE(thrown_message([&] { compare_images(short_data, short_data); }).find("11 values"), std::string::npos);
  EXPECT_NE(thrown_message([] { compare_images(RgbImage{}, RgbImage{}); }).find("empty"), std::string::npos);
  const RgbImage a = uniform(2, 2, 0.0f);
  EXPECT_NE(thrown_message([&] { compare_images(a, a, {-0.1}); }).find("threshold"), std::string::npos);
  EXPECT_NE(thrown_message([&] { compare_images(a, a, {std::nan("")}); }).find("threshold"), std::string::npos);
}

TEST(ImageCompare, ToRgbImageFlipsRowsAndDropsAlpha) {
  ColorImage c;
  c.width = 2;
  c.height = 2;
  c.format = ColorFormat::RGBA8;
  c.rgba8 = {10, 20,  30,  40,  50,  60,  70,  80,    // bottom row
             90, 100, 110, 120, 130, 140, 150, 160};  // top row
  const RgbImage img = to_rgb_image(c);
  ASSERT_EQ(img.rgb.size(), 12u);
  EXPECT_EQ(at(img, 0, 0, 0), 90.0f / 255.0f);  // top left: the buffer's second row
  EXPECT_EQ(at(img, 1, 1, 2), 70.0f / 255.0f);  // bottom right: the buffer's first row

  c.format = ColorFormat::RGBA32F;
  c.rgba32f = {0.5f, -1.0f, 2.0f, 0.0f, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  const RgbImage f = to_rgb_image(c);
  EXPECT_EQ(std::vector<float>(f.rgb.begin(), f.rgb.end()),
            (std::vector<float>{5, 6, 7, 9, 10, 11, 0.5f, -1.0f, 2.0f, 1, 2, 3}));
  c.rgba32f.pop_back();
  EXPECT_NE(thrown_message([&] { to_rgb_image(c); }).find("RGBA32F"), std::string::npos);
}

TEST(ImageCompare, PngRoundTripsEightBitValuesExactly) {
  const ScratchDir dir;
  ColorImage c;
  c.width = 16;
  c.height = 8;  // 128 pixels, 384 colour values: every 8-bit value appears
  c.format = ColorFormat::RGBA8;
  for (int i = 0; i < c.width * c.height; ++i) {
    for (int k = 0; k < 3; ++k) c.rgba8.push_back(static_cast<uint8_t>((i * 3 + k) % 256));
    c.rgba8.push_back(static_cast<uint8_t>(i));  // alpha, not written
  }
  const std::string path = dir.path("colour.png");
  write_color_image(path, c);
  const RgbImage back = read_rgb_image(path);
  EXPECT_EQ(back.source, path);
  ASSERT_EQ(back.width, 16);
  ASSERT_EQ(back.height, 8);
  const RgbImage want = to_rgb_image(c);
  EXPECT_EQ(back.rgb, want.rgb);
  // The file's first row is the buffer's last: the bottom-left buffer pixel is the file's (0, 7).
  EXPECT_EQ(at(back, 0, 7, 0), static_cast<float>(c.rgba8[0]) / 255.0f);
  EXPECT_EQ(at(back, 0, 7, 1), static_cast<float>(c.rgba8[1]) / 255.0f);
  EXPECT_EQ(compare_images(back, want).max_abs, 0.0);
}

// Written with OpenImageIO directly: write_color_image(keep_alpha) would store colour divided by
// alpha (OpenImageIO takes the buffer as premultiplied).
void write_png(const std::string& path, int w, int h, int channels, const std::vector<uint8_t>& values) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out);
  OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:UnassociatedAlpha", 1);  // store the values as given
  ASSERT_TRUE(out->open(path, spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, values.data()));
  out->close();
}

TEST(ImageCompare, PngWithAlphaIsReadUnpremultiplied) {
  const ScratchDir dir;
  const std::string path = dir.path("alpha.png");
  write_png(path, 1, 1, 4, {200, 100, 50, 128});
  const RgbImage back = read_rgb_image(path);
  EXPECT_EQ(back.rgb, (std::vector<float>{200.0f / 255.0f, 100.0f / 255.0f, 50.0f / 255.0f}));
}

TEST(ImageCompare, GreyImageIsReplicatedIntoRgb) {
  const ScratchDir dir;
  const std::string path = dir.path("grey.png");
  write_png(path, 2, 1, 1, {7, 250});
  const RgbImage back = read_rgb_image(path);
  const float g0 = 7.0f / 255.0f, g1 = 250.0f / 255.0f;
  EXPECT_EQ(back.rgb, (std::vector<float>{g0, g0, g0, g1, g1, g1}));
  const std::string with_alpha = dir.path("grey_alpha.png");  // grey and alpha: alpha dropped
  write_png(with_alpha, 1, 1, 2, {90, 10});
  const float g = 90.0f / 255.0f;
  EXPECT_EQ(read_rgb_image(with_alpha).rgb, (std::vector<float>{g, g, g}));
}

TEST(ImageCompare, ExrRoundTripsFloatsExactly) {
  const ScratchDir dir;
  ColorImage c;
  c.width = 3;
  c.height = 2;
  c.format = ColorFormat::RGBA32F;
  c.rgba32f = {0.1f, 1e-7f, 3.5f, 1.0f, -2.0f, 0.3333333f, 65504.5f, 1.0f, 0.0f, 1e20f,  0.7f, 1.0f,
               0.2f, 0.4f,  0.6f, 1.0f, 0.8f,  1.25f,      -0.0f,    1.0f, 9.9f, 1e-30f, 5.0f, 1.0f};
  const std::string path = dir.path("colour.exr");
  write_color_image(path, c);
  const RgbImage back = read_rgb_image(path);
  EXPECT_EQ(back.rgb, to_rgb_image(c).rgb);
}

TEST(ImageCompare, MissingFileIsRefusedNamingIt) {
  const ScratchDir dir;
  const std::string path = dir.path("nowhere.png");
  const std::string m = thrown_message([&] { read_rgb_image(path); });
  EXPECT_NE(m.find("'" + path + "'"), std::string::npos) << m;
  EXPECT_NE(m.find("no such file"), std::string::npos) << m;
}

TEST(ImageCompare, UnreadableFileIsRefusedNamingIt) {
  const ScratchDir dir;
  const std::string path = dir.path("garbage.png");
  std::ofstream(path) << "this is not a PNG";
  const std::string m = thrown_message([&] { read_rgb_image(path); });
  EXPECT_NE(m.find("'" + path + "'"), std::string::npos) << m;
  EXPECT_NE(m.find("cannot be read"), std::string::npos) << m;
  EXPECT_NE(thrown_message([&] { read_rgb_image(dir.path("")); }).find("not a regular file"), std::string::npos);
}

TEST(ImageCompare, ErrorRampRunsBlackToWhiteWithRisingLuminance) {
  using Colour = std::array<uint8_t, 3>;
  EXPECT_EQ(error_ramp(0.0), (Colour{0, 0, 0}));
  EXPECT_EQ(error_ramp(1.0), (Colour{255, 255, 255}));
  EXPECT_EQ(error_ramp(-3.0), error_ramp(0.0));
  EXPECT_EQ(error_ramp(7.0), error_ramp(1.0));
  EXPECT_EQ(error_ramp(std::nan("")), error_ramp(0.0));
  auto decode = [](uint8_t v) {
    const double c = v / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  double previous = -1.0;
  for (int i = 0; i <= 1000; ++i) {
    const Colour c = error_ramp(i / 1000.0);
    const double y = 0.2126 * decode(c[0]) + 0.7152 * decode(c[1]) + 0.0722 * decode(c[2]);
    // 8-bit rounding of a falling channel may cost a few 1e-4 where another one rises.
    EXPECT_GE(y, previous - 1e-3) << "t = " << i / 1000.0;
    previous = std::max(previous, y);
  }
  // Not a grey ramp: the middle is coloured.
  const Colour mid = error_ramp(0.5);
  EXPECT_FALSE(mid[0] == mid[1] && mid[1] == mid[2]);
}

TEST(ImageCompare, ErrorMapShowsRampEndsAndLegend) {
  const ScratchDir dir;
  const OnePixelOff t;
  const CompareResult r = compare_images(t.a, t.b);
  const std::string path = dir.path("map.png");
  write_error_map(path, r);
  const RgbImage map = read_rgb_image(path);
  ASSERT_EQ(map.width, 4);
  ASSERT_EQ(map.height, 4 + kErrorLegendRows);
  auto is = [&](int x, int y, std::array<uint8_t, 3> c) {
    return at(map, x, y, 0) == c[0] / 255.0f && at(map, x, y, 1) == c[1] / 255.0f && at(map, x, y, 2) == c[2] / 255.0f;
  };
  EXPECT_TRUE(is(0, 0, error_ramp(0.0)));  // zero error
  EXPECT_TRUE(is(3, 3, error_ramp(0.0)));
  EXPECT_TRUE(is(2, 1, error_ramp(1.0)));  // the largest error, at the top of the ramp
  // The legend: two grey rows, then the ramp from 0 at the left to the scale at the right.
  for (int y = 4; y < 4 + kErrorLegendRows; ++y)
    for (int x = 0; x < 4; ++x)
      EXPECT_TRUE(is(x, y, y < 6 ? std::array<uint8_t, 3>{128, 128, 128} : error_ramp(x / 3.0))) << x << ", " << y;

  // A fixed scale of 1: the 0.5 error sits halfway up the ramp. No legend: the image's size.
  write_error_map(path, r, 1.0, /*legend=*/false);
  const RgbImage fixed = read_rgb_image(path);
  ASSERT_EQ(fixed.height, 4);
  EXPECT_EQ(at(fixed, 2, 1, 0), error_ramp(0.5)[0] / 255.0f);
  EXPECT_EQ(at(fixed, 2, 1, 1), error_ramp(0.5)[1] / 255.0f);

  // Identical images: the map is all the ramp's 0 colour (scale 1, not 0 / 0).
  write_error_map(path, compare_images(t.a, t.a), 0.0, false);
  EXPECT_EQ(read_rgb_image(path).rgb, std::vector<float>(48, 0.0f));
}

TEST(ImageCompare, ErrorMapAsExrHoldsTheRawError) {
  const ScratchDir dir;
  const CompareResult r = compare_images(pattern(5, 4, 8), pattern(5, 4, 9));
  const std::string path = dir.path("map.exr");
  write_error_map(path, r, 0.25);  // scale and legend do not apply
  const RgbImage map = read_rgb_image(path);
  ASSERT_EQ(map.width, 5);
  ASSERT_EQ(map.height, 4);
  for (size_t i = 0; i < r.error.size(); ++i)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(map.rgb[i * 3 + k], r.error[i]) << "pixel " << i;
}

TEST(ImageCompare, ErrorMapRefusesBadInput) {
  const ScratchDir dir;
  CompareResult r = compare_images(uniform(2, 2, 0.0f), uniform(2, 2, 0.5f));
  const std::string path = dir.path("map.png");
  EXPECT_NE(thrown_message([&] { write_error_map(path, r, std::numeric_limits<double>::infinity()); }).find(path),
            std::string::npos);
  EXPECT_NE(thrown_message([&] { write_error_map(dir.path("map.jpg"), r); }).find("map.jpg"), std::string::npos);
  r.error.pop_back();
  EXPECT_NE(thrown_message([&] { write_error_map(path, r); }).find("3 error values"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(ImageCompare, JsonParsesBackWithTheSameNumbers) {
  const OnePixelOff t;
  const CompareResult r = compare_images(t.a, t.b, {0.125});
  const nlohmann::json j = nlohmann::json::parse(compare_json(r));
  EXPECT_EQ(j.at("width").get<int>(), 4);
  EXPECT_EQ(j.at("height").get<int>(), 4);
  EXPECT_EQ(j.at("pixels").get<size_t>(), 16u);
  EXPECT_EQ(j.at("rmse").get<double>(), r.rmse);
  EXPECT_EQ(j.at("psnr").get<double>(), r.psnr);
  EXPECT_EQ(j.at("max_abs").get<double>(), 0.5);
  EXPECT_EQ(j.at("mean_abs").get<double>(), r.mean_abs);
  EXPECT_EQ(j.at("threshold").get<double>(), 0.125);
  EXPECT_EQ(j.at("over_pixels").get<size_t>(), 1u);
  EXPECT_EQ(j.at("over_share").get<double>(), 1.0 / 16.0);
  EXPECT_EQ(j.size(), 10u);

  const nlohmann::json same = nlohmann::json::parse(compare_json(compare_images(t.a, t.a)));
  EXPECT_TRUE(same.at("psnr").is_null()) << same.dump();
  EXPECT_EQ(same.at("rmse").get<double>(), 0.0);
}

}  // namespace
}  // namespace onyx

namespace onyx {
namespace {

TEST(ImageCompare, SignedDifferenceIsGreyWhereEqualAndShowsTheSign) {
  const ScratchDir dir;
  RgbImage a = uniform(3, 2, 0.5f), b = uniform(3, 2, 0.5f);
  at(a, 1, 0, 0) = 0.75f;  // a brighter in red: 0.5 + 2 * 0.25 = 1
  at(a, 2, 1, 2) = 0.4f;   // a darker in blue: 0.5 - 2 * 0.1 = 0.3
  const std::string path = dir.path("signed.png");
  write_difference_image(path, a, b, 2.0);
  const RgbImage d = read_rgb_image(path);
  ASSERT_EQ(d.width, 3);
  ASSERT_EQ(d.height, 2);
  EXPECT_EQ(at(d, 0, 0, 0), 128.0f / 255.0f);  // equal: mid grey (0.5 rounds to 128)
  EXPECT_EQ(at(d, 1, 0, 0), 1.0f);
  EXPECT_EQ(at(d, 1, 0, 1), 128.0f / 255.0f);
  EXPECT_NEAR(at(d, 2, 1, 2), 0.3f, 0.5f / 255.0f);
  EXPECT_NE(thrown_message([&] { write_difference_image(dir.path("x.png"), a, uniform(2, 2, 0.f)); }).find("3x2"),
            std::string::npos);
}

}  // namespace
}  // namespace onyx

namespace onyx {
namespace {

// write_color_image(keep_alpha) stores the colour as it is, not divided by alpha (OIIO took the
// buffer as premultiplied before image_io set oiio:UnassociatedAlpha).
TEST(ImageCompare, ColourWithAlphaIsWrittenUnpremultiplied) {
  const ScratchDir dir;
  ColorImage c;
  c.width = 1;
  c.height = 1;
  c.format = ColorFormat::RGBA8;
  c.rgba8 = {200, 100, 50, 128};
  const std::string path = dir.path("alpha.png");
  write_color_image(path, c, true);
  const RgbImage back = read_rgb_image(path);
  EXPECT_EQ(back.rgb, (std::vector<float>{200.0f / 255.0f, 100.0f / 255.0f, 50.0f / 255.0f}));
}

}  // namespace
}  // namespace onyx
