// A small raster line plot for the studies: axes, ticks, labelled curves, a legend, text in a
// built-in 5x7 bitmap font (upper case; lower case is drawn as upper case). Written as PNG
// through io/image_io.hpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace onyx {

struct PlotCurve {
  std::string label;
  uint8_t r = 0, g = 0, b = 0;
  int marker = 0;                  // 0 square, 1 diamond, 2 cross
  std::vector<double> x, y;
  bool lines = true;               // false: markers only (a scatter)
};

struct PlotPanel {
  std::string title, x_label, y_label;
  std::vector<PlotCurve> curves;
  double y_min = 0.0;              // y_max: chosen from the data (a rounded tick value)
};

struct RgbRaster {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;        // rows top to bottom
  RgbRaster(int w, int h);
  void fill_rect(int x0, int y0, int x1, int y1, uint8_t r, uint8_t g, uint8_t b);  // inclusive
  void line(int x0, int y0, int x1, int y1, uint8_t r, uint8_t g, uint8_t b, int thickness = 1);
  // Text with the 5x7 font at integer scale; returns the width drawn. vertical: bottom to top.
  int text(int x, int y, const std::string& s, uint8_t r, uint8_t g, uint8_t b, int scale = 1, bool vertical = false);
  static int text_width(const std::string& s, int scale = 1);
};

// Panels side by side under a title, with one shared legend below them.
RgbRaster plot_panels(const std::string& title, const std::vector<PlotPanel>& panels, int width, int height);
void write_raster_png(const std::string& path, const RgbRaster& img);

}  // namespace onyx
