#include "io/image_compare.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <limits>

#include <nlohmann/json.hpp>

#include "io/image_file.hpp"
#include "io/image_io.hpp"
#include "pipeline/api.hpp"

namespace onyx {
namespace {

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// "image A ('a.png')" or "image A" for a buffer.
std::string image_label(const RgbImage& img, const char* which) {
  std::string s = std::string("image ") + which;
  if (!img.source.empty()) s += " ('" + img.source + "')";
  return s;
}

void check_layout(const RgbImage& img, const char* which) {
  if (img.width < 1 || img.height < 1)
    throw Error("compare_images: " + image_label(img, which) + " is empty (size " + size_text(img.width, img.height) +
                ")");
  const size_t want = static_cast<size_t>(img.width) * img.height * 3;
  if (img.rgb.size() != want)
    throw Error("compare_images: " + image_label(img, which) + " has " + std::to_string(img.rgb.size()) +
                " values; size " + size_text(img.width, img.height) + " needs " + std::to_string(want));
}

[[noreturn]] void throw_non_finite(const RgbImage& img, const char* which, size_t value_index) {
  const size_t pixel = value_index / 3;
  const int x = static_cast<int>(pixel % static_cast<size_t>(img.width));
  const int y = static_cast<int>(pixel / static_cast<size_t>(img.width));
  const float v = img.rgb[value_index];
  throw Error("compare_images: " + image_label(img, which) + " has a non-finite value (" +
              (std::isnan(v) ? "nan"
               : v > 0       ? "+inf"
                             : "-inf") +
              ") at pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") from the top left, channel " +
              "RGB"[value_index % 3]);
}

bool is_exr_path(const std::string& path) {
  const std::string e = std::filesystem::path(path).extension().string();
  return e.size() == 4 && e[0] == '.' && std::tolower(static_cast<unsigned char>(e[1])) == 'e' &&
         std::tolower(static_cast<unsigned char>(e[2])) == 'x' && std::tolower(static_cast<unsigned char>(e[3])) == 'r';
}

// Samples converted to float in [0, 1] the way the project writes them (v / 255 for 8 bits).
template <typename T>
void normalise(const std::vector<T>& in, std::vector<float>& out, float max_value) {
  out.resize(in.size());
  for (size_t i = 0; i < in.size(); ++i) out[i] = static_cast<float>(in[i]) / max_value;
}

}  // namespace

RgbImage read_rgb_image(const std::string& path) {
  const std::string what = "read_rgb_image: '" + path + "'";
  detail::ImageInputFile in(path, what);
  const OnyxImageSpec& spec = in.spec();
  const int w = spec.width, h = spec.height, nc = spec.nchannels;
  if (w < 1 || h < 1 || nc < 1)
    throw Error(what + " is empty (size " + size_text(w, h) + ", " + std::to_string(nc) + " channels)");
  if (spec.depth > 1) throw Error(what + " is a volume image; only 2D images are compared");
  if (spec.deep) throw Error(what + " is a deep image; only flat images are compared");

  // Integer files are read in their own width and normalised here, so that an 8-bit value v
  // becomes exactly v / 255.0f (OpenImageIO's own conversion may differ in the last bit).
  const size_t npix = static_cast<size_t>(w) * h, nvals = npix * nc;
  std::vector<float> pix;
  if (spec.format == ONYX_IMAGE_UINT8) {
    std::vector<uint8_t> raw(nvals);
    in.read(nc, ONYX_IMAGE_UINT8, raw.data());
    normalise(raw, pix, 255.0f);
  } else if (spec.format == ONYX_IMAGE_UINT16) {
    std::vector<uint16_t> raw(nvals);
    in.read(nc, ONYX_IMAGE_UINT16, raw.data());
    normalise(raw, pix, 65535.0f);
  } else {
    pix.resize(nvals);
    in.read(nc, ONYX_IMAGE_FLOAT, pix.data());
  }
  in.close();

  RgbImage img;
  img.width = w;
  img.height = h;
  img.source = path;
  img.rgb.resize(npix * 3);
  const bool grey = nc <= 2;  // grey, or grey and alpha
  for (size_t i = 0; i < npix; ++i) {
    const float* p = pix.data() + i * nc;
    for (int k = 0; k < 3; ++k) img.rgb[i * 3 + k] = p[grey ? 0 : k];
  }
  return img;
}

RgbImage to_rgb_image(const ColorImage& img) {
  const size_t npix = static_cast<size_t>(std::max(img.width, 0)) * std::max(img.height, 0);
  const bool f32 = img.format == ColorFormat::RGBA32F;
  const size_t have = f32 ? img.rgba32f.size() : img.rgba8.size();
  if (have != npix * 4)
    throw Error("to_rgb_image: the " + std::string(f32 ? "RGBA32F" : "RGBA8") + " buffer has " + std::to_string(have) +
                " values; size " + size_text(img.width, img.height) + " needs " + std::to_string(npix * 4));
  RgbImage out;
  out.width = img.width;
  out.height = img.height;
  out.rgb.resize(npix * 3);
  for (int y = 0; y < img.height; ++y) {
    // Row y from the top is buffer row height - 1 - y from the bottom.
    const size_t src_row = static_cast<size_t>(img.height - 1 - y) * img.width;
    const size_t dst_row = static_cast<size_t>(y) * img.width;
    for (int x = 0; x < img.width; ++x)
      for (int k = 0; k < 3; ++k) {
        const size_t s = (src_row + x) * 4 + k;
        out.rgb[(dst_row + x) * 3 + k] = f32 ? img.rgba32f[s] : static_cast<float>(img.rgba8[s]) / 255.0f;
      }
  }
  return out;
}

CompareResult compare_images(const RgbImage& a, const RgbImage& b, const CompareOptions& opt) {
  check_layout(a, "A");
  check_layout(b, "B");
  if (a.width != b.width || a.height != b.height)
    throw Error("compare_images: the sizes differ: " + image_label(a, "A") + " is " + size_text(a.width, a.height) +
                ", " + image_label(b, "B") + " is " + size_text(b.width, b.height));
  if (!std::isfinite(opt.threshold) || opt.threshold < 0.0)
    throw Error("compare_images: the threshold " + std::to_string(opt.threshold) + " must be a finite number >= 0");

  CompareResult r;
  r.width = a.width;
  r.height = a.height;
  r.pixels = static_cast<size_t>(a.width) * a.height;
  r.threshold = opt.threshold;
  r.error.resize(r.pixels);
  // Differences of two floats are exact in double; sums in double keep RMSE exact enough for
  // hand-computed expectations on small images.
  double sum_sq = 0.0, sum_abs = 0.0;
  for (size_t i = 0; i < r.pixels; ++i) {
    double pixel_max = 0.0;
    for (size_t k = i * 3; k < i * 3 + 3; ++k) {
      if (!std::isfinite(a.rgb[k])) throw_non_finite(a, "A", k);
      if (!std::isfinite(b.rgb[k])) throw_non_finite(b, "B", k);
      const double d = std::abs(static_cast<double>(a.rgb[k]) - static_cast<double>(b.rgb[k]));
      sum_sq += d * d;
      sum_abs += d;
      pixel_max = std::max(pixel_max, d);
    }
    r.error[i] = static_cast<float>(pixel_max);
    r.max_abs = std::max(r.max_abs, pixel_max);
    if (pixel_max > opt.threshold) ++r.over_pixels;
  }
  const double values = 3.0 * static_cast<double>(r.pixels);
  r.rmse = std::sqrt(sum_sq / values);
  r.mean_abs = sum_abs / values;
  r.psnr = r.rmse > 0.0 ? 20.0 * std::log10(1.0 / r.rmse) : std::numeric_limits<double>::infinity();
  r.over_share = static_cast<double>(r.over_pixels) / static_cast<double>(r.pixels);
  return r;
}

std::array<uint8_t, 3> error_ramp(double t) {
  // Control points in 8-bit sRGB, evenly spaced in t; their CIE L* is about 0, 16, 35, 49, 61,
  // 76, 91, 100. Interpolated in sRGB, the luminance rises within each segment too.
  static constexpr uint8_t kRamp[][3] = {{0, 0, 0},      {20, 20, 120},  {120, 40, 170}, {210, 50, 140},
                                         {245, 100, 60}, {250, 170, 30}, {250, 230, 80}, {255, 255, 255}};
  constexpr int kSegments = static_cast<int>(std::size(kRamp)) - 1;
  if (!(t > 0.0)) t = 0.0;  // also NaN
  if (t > 1.0) t = 1.0;
  const double s = t * kSegments;
  const int i = std::min(static_cast<int>(s), kSegments - 1);
  const double f = s - i;
  std::array<uint8_t, 3> c{};
  for (int k = 0; k < 3; ++k) {
    const double v = kRamp[i][k] + (kRamp[i + 1][k] - kRamp[i][k]) * f;
    c[k] = static_cast<uint8_t>(static_cast<int>(v + 0.5));
  }
  return c;
}

void write_error_map(OutputFiles& out, const std::string& path, const CompareResult& r, double scale, bool legend) {
  const std::string what = "write_error_map: '" + path + "'";
  const size_t npix = static_cast<size_t>(std::max(r.width, 0)) * std::max(r.height, 0);
  if (npix == 0) throw Error(what + ": the result is empty (size " + size_text(r.width, r.height) + ")");
  if (r.error.size() != npix)
    throw Error(what + ": the result has " + std::to_string(r.error.size()) + " error values; size " +
                size_text(r.width, r.height) + " needs " + std::to_string(npix));
  if (!std::isfinite(scale)) throw Error(what + ": the scale " + std::to_string(scale) + " is not finite");

  ColorImage img;
  img.width = r.width;
  if (is_exr_path(path)) {
    img.height = r.height;
    img.format = ColorFormat::RGBA32F;
    img.rgba32f.resize(npix * 4);
    for (int y = 0; y < r.height; ++y)
      for (int x = 0; x < r.width; ++x) {
        float* p = &img.rgba32f[(static_cast<size_t>(r.height - 1 - y) * r.width + x) * 4];
        p[0] = p[1] = p[2] = r.error[static_cast<size_t>(y) * r.width + x];
        p[3] = 1.0f;
      }
    write_color_image(out, path, img);
    return;
  }

  if (scale <= 0.0) {
    // The largest value in r.error is max_abs rounded to float: the worst pixel maps to exactly 1.
    const float top = *std::max_element(r.error.begin(), r.error.end());
    scale = top > 0.0f ? static_cast<double>(top) : 1.0;
  }
  img.height = r.height + (legend ? kErrorLegendRows : 0);
  img.format = ColorFormat::RGBA8;
  img.rgba8.assign(static_cast<size_t>(img.width) * img.height * 4, 255);
  // Row y counted from the top of the picture is buffer row height - 1 - y.
  auto put = [&](int x, int y, std::array<uint8_t, 3> c) {
    uint8_t* p = &img.rgba8[(static_cast<size_t>(img.height - 1 - y) * img.width + x) * 4];
    p[0] = c[0], p[1] = c[1], p[2] = c[2];
  };
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x)
      put(x, y, error_ramp(static_cast<double>(r.error[static_cast<size_t>(y) * r.width + x]) / scale));
  if (legend)
    for (int row = 0; row < kErrorLegendRows; ++row)
      for (int x = 0; x < r.width; ++x) {
        // Two grey rows keep the ramp's black from running into dark pixels of the map.
        const double t = r.width > 1 ? static_cast<double>(x) / (r.width - 1) : 0.0;
        put(x, r.height + row, row < 2 ? std::array<uint8_t, 3>{128, 128, 128} : error_ramp(t));
      }
  write_color_image(out, path, img);
}

std::string compare_json(const CompareResult& r) {
  nlohmann::ordered_json j;
  j["width"] = r.width;
  j["height"] = r.height;
  j["pixels"] = r.pixels;
  j["rmse"] = r.rmse;
  if (std::isfinite(r.psnr)) j["psnr"] = r.psnr;
  else j["psnr"] = nullptr;
  j["max_abs"] = r.max_abs;
  j["mean_abs"] = r.mean_abs;
  j["threshold"] = r.threshold;
  j["over_pixels"] = r.over_pixels;
  j["over_share"] = r.over_share;
  return j.dump(2);
}

void write_difference_image(OutputFiles& out, const std::string& path, const RgbImage& a, const RgbImage& b,
                            double gain) {
  const std::string what = "write_difference_image: '" + path + "'";
  if (a.width != b.width || a.height != b.height)
    throw Error(what + ": image A is " + size_text(a.width, a.height) + " but image B is " +
                size_text(b.width, b.height));
  if (!std::isfinite(gain)) throw Error(what + ": the gain " + std::to_string(gain) + " is not finite");
  const size_t npix = static_cast<size_t>(std::max(a.width, 0)) * std::max(a.height, 0);
  if (npix == 0 || a.rgb.size() != 3 * npix || b.rgb.size() != 3 * npix)
    throw Error(what + ": the images are empty or their data does not match their size");
  ColorImage img;
  img.width = a.width;
  img.height = a.height;
  img.format = ColorFormat::RGBA8;
  img.rgba8.resize(4 * npix);
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const size_t src = 3 * (static_cast<size_t>(y) * a.width + x);
      const size_t dst = 4 * (static_cast<size_t>(a.height - 1 - y) * a.width + x);  // bottom-up rows
      for (int c = 0; c < 3; ++c) {
        const double d = 0.5 + gain * (static_cast<double>(a.rgb[src + c]) - static_cast<double>(b.rgb[src + c]));
        img.rgba8[dst + c] = static_cast<uint8_t>(std::lround(std::clamp(d, 0.0, 1.0) * 255.0));
      }
      img.rgba8[dst + 3] = 255;
    }
  write_color_image(out, path, img);
}

void write_error_map(const std::string& path, const CompareResult& r, double scale, bool legend) {
  OutputFiles out;
  write_error_map(out, path, r, scale, legend);
  out.commit();
}

void write_difference_image(const std::string& path, const RgbImage& a, const RgbImage& b, double gain) {
  OutputFiles out;
  write_difference_image(out, path, a, b, gain);
  out.commit();
}

}  // namespace onyx
