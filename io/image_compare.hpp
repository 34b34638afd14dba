// Image comparison for `onyx compare A B [--map diff.png]`: error statistics of two images of the
// same size (RMSE, PSNR, largest and mean channel error, the share of pixels over a threshold) and
// a false-colour map of the per-pixel error.
//
// Values are compared as stored, with no colour management: a PNG's 8-bit values / 255 (sRGB-coded
// values, not linearised), an EXR's floats as they are. Comparing a PNG against an EXR therefore
// compares coded against linear values unless both came from the same kind of buffer.
// Alpha is not compared: a read-back buffer's alpha is blend state (see write_color_image).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "io/output_file.hpp"
#include "pipeline/api.hpp"

namespace onyx {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<float> rgb;  // 3 floats per pixel, rows top to bottom (file order)
  std::string source;      // the file it was read from, for messages; "" for a buffer
};

// Reads PNG, EXR and whatever else OpenImageIO reads (first subimage). One channel (grey) or grey
// and alpha: the grey is replicated into R, G and B; three or more: the first three, the rest
// (alpha) dropped. Alpha is read unassociated: colour values are not premultiplied on the way in.
// 8-bit files give v / 255, 16-bit v / 65535, float and half files their values.
// Throws onyx::Error naming the file: missing, unreadable, zero size, a volume or deep image.
RgbImage read_rgb_image(const std::string& path);

// A colour buffer read back from the Context (rows bottom to top, RGBA8 or RGBA32F) in RgbImage's
// layout: rows flipped to top first, RGBA8 as v / 255 (as write_color_image's EXR), alpha dropped.
RgbImage to_rgb_image(const ColorImage& img);

struct CompareOptions {
  double threshold = 0.01;  // a pixel is "over" when its largest channel error exceeds this (>= 0)
};

struct CompareResult {
  int width = 0, height = 0;
  size_t pixels = 0;
  double rmse = 0;  // over all 3 * pixels channel values
  // 20 log10(1 / rmse) in dB (peak value 1). +infinity when the images are identical: a JSON
  // writer must write null (compare_json does) or a large number of its choosing, not inf.
  double psnr = 0;
  double max_abs = 0;      // largest channel error |a - b|
  double mean_abs = 0;     // mean channel error over all 3 * pixels values
  double over_share = 0;   // over_pixels / pixels
  size_t over_pixels = 0;  // pixels whose largest channel error > threshold
  double threshold = 0;
  std::vector<float> error;  // per pixel: the largest channel |a - b|, rows top to bottom
};

// Statistics in double precision. Symmetric in a and b. Throws onyx::Error when the sizes differ
// (naming both), an image is empty or its data does not match its size, the threshold is
// negative or not finite, or a value is not finite (NaN or infinity, naming the image - its file
// when it has one - the pixel from the top left and the channel).
CompareResult compare_images(const RgbImage& a, const RgbImage& b, const CompareOptions& opt = {});

// The error map's false-colour ramp at t in [0, 1] (clamped; NaN is 0), 8-bit sRGB: black, deep
// blue, violet, magenta, orange, amber, yellow, white. Its luminance rises monotonically (to
// within 8-bit rounding), so the map reads in grey too; t = 0 is black, t = 1 white.
std::array<uint8_t, 3> error_ramp(double t);

// Height of the legend bar write_error_map adds under a PNG map: 2 grey rows, then 10 rows of the
// ramp from 0 (left) to scale (right).
inline constexpr int kErrorLegendRows = 12;

// Writes r.error as a picture. PNG: each pixel is error_ramp(e / scale); scale <= 0 means the
// largest error (r.max_abs, or 1 when the images are identical); with legend the picture is
// r.width x (r.height + kErrorLegendRows), the legend bar below the image so that no pixel of
// the map is hidden. EXR (path ends .exr): the raw error as floats, replicated into R, G and B,
// r.width x r.height, with neither scale nor legend. One output of `out` (io/output_file.hpp); the
// form without a set writes the file at once. Throws onyx::Error naming the file (or for a
// non-finite scale, or an error vector that does not match the size).
void write_error_map(OutputFiles& out, const std::string& path, const CompareResult& r, double scale = 0.0,
                     bool legend = true);
void write_error_map(const std::string& path, const CompareResult& r, double scale = 0.0, bool legend = true);

// The result as JSON text, keys in this order: {"width", "height", "pixels", "rmse", "psnr" (null
// when infinite), "max_abs", "mean_abs", "threshold", "over_pixels", "over_share"}. Numbers are
// written with enough digits to parse back to the same doubles.
std::string compare_json(const CompareResult& r);

// The signed difference picture of figure 6.12 ("a gray RGB value of 128 from a range of 256
// representing the zero value"): per channel 0.5 + gain (a - b), clamped to [0, 1], as PNG. The
// sizes must agree (throws naming both). One output of `out`, or, without a set, written at once.
void write_difference_image(OutputFiles& out, const std::string& path, const RgbImage& a, const RgbImage& b,
                            double gain = 1.0);
void write_difference_image(const std::string& path, const RgbImage& a, const RgbImage& b, double gain = 1.0);

}  // namespace onyx
