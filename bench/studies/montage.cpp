// onyx_montage: images side by side in a grid (for the figures in docs/), RGB, a gap of 4 grey
// pixels between cells; cells as large as the largest image, smaller images top-left aligned.
//   onyx_montage --out FILE.png [--cols N] IMAGE...
#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "io/cli.hpp"
#include "io/image_compare.hpp"
#include "io/image_io.hpp"
#include "pipeline/api.hpp"

namespace {

constexpr const char* kUsage =
    "usage: onyx_montage --out FILE.png [--cols N] IMAGE...\n"
    "  IMAGE... in a grid of N columns (default: all in one row), row by row, 4 grey pixels apart;\n"
    "  PNG or EXR in (EXR values clamped to [0, 1]), PNG or EXR out.\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace onyx;
  std::string out;
  int cols = 0;
  std::vector<std::string> in;
  for (cli::ArgReader a("onyx_montage", argc, argv); a.next();) {
    if (a.is_help()) {
      std::cout << kUsage;
      return 0;
    } else if (a.is("--out")) out = a.value();
    else if (a.is("--cols")) cols = a.int_value(1, 64);
    else if (a.positional()) in.push_back(a.arg());
    else a.unknown();
  }
  if (out.empty() || in.empty()) cli::usage_error("onyx_montage", "needs --out and at least one image");
  try {
    std::vector<RgbImage> images;
    int cw = 0, ch = 0;
    for (const std::string& p : in) {
      images.push_back(read_rgb_image(p));
      cw = std::max(cw, images.back().width);
      ch = std::max(ch, images.back().height);
    }
    const int n = static_cast<int>(images.size());
    if (cols == 0) cols = n;
    const int rows = (n + cols - 1) / cols, gap = 4;
    ColorImage m;
    m.width = cols * cw + (cols - 1) * gap;
    m.height = rows * ch + (rows - 1) * gap;
    m.format = ColorFormat::RGBA8;
    m.rgba8.assign(static_cast<size_t>(m.width) * m.height * 4, 96);
    for (int k = 0; k < n; ++k) {
      const RgbImage& im = images[static_cast<size_t>(k)];
      const int x0 = (k % cols) * (cw + gap), top = (k / cols) * (ch + gap);
      for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x) {
          const size_t src = 3 * (static_cast<size_t>(y) * im.width + x);
          const int row = m.height - 1 - (top + y);  // ColorImage rows run bottom to top
          const size_t dst = 4 * (static_cast<size_t>(row) * m.width + x0 + x);
          for (int c = 0; c < 3; ++c)
            m.rgba8[dst + c] = static_cast<uint8_t>(std::clamp(im.rgb[src + c], 0.0f, 1.0f) * 255.0f + 0.5f);
          m.rgba8[dst + 3] = 255;
        }
    }
    write_color_image(out, m);
  } catch (const Error& e) {
    std::cerr << "onyx_montage: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
