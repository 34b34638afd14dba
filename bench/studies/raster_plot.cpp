#include "bench/studies/raster_plot.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>

#include "pipeline/api.hpp"
#include "io/image_io.hpp"

namespace onyx {
namespace {

// 5x7 glyphs, 7 rows of 5 columns, '#' set.
const std::map<char, const char*>& font() {
  static const std::map<char, const char*> f{
      {' ', "..................................."},
      {'0', ".###.#...##..###.#.###..##...#.###."}, {'1', "..#...##....#....#....#....#...###."},
      {'2', ".###.#...#....#...#...#...#...#####"}, {'3', "#####...#...#.....#.....##...#.###."},
      {'4', "...#...##..#.#.#..#.#####...#....#."}, {'5', "######....####.....#....##...#.###."},
      {'6', "..##..#...#....####.#...##...#.###."}, {'7', "#####....#...#...#...#....#....#..."},
      {'8', ".###.#...##...#.###.#...##...#.###."}, {'9', ".###.#...##...#.####....#...#..##.."},
      {'A', ".###.#...##...#######...##...##...#"}, {'B', "####.#...##...#####.#...##...#####."},
      {'C', ".###.#...##....#....#....#...#.###."}, {'D', "###..#..#.#...##...##...##..#.###.."},
      {'E', "######....#....####.#....#....#####"}, {'F', "######....#....####.#....#....#...."},
      {'G', ".###.#...##....#.####...##...#.####"}, {'H', "#...##...##...#######...##...##...#"},
      {'I', ".###...#....#....#....#....#...###."}, {'J', "..###...#....#....#....##..#..##..."},
      {'K', "#...##..#.#.#..##...#.#..#..#.#...#"}, {'L', "#....#....#....#....#....#....#####"},
      {'M', "#...###.###.#.##.#.##...##...##...#"}, {'N', "#...##...###..##.#.##..###...##...#"},
      {'O', ".###.#...##...##...##...##...#.###."}, {'P', "####.#...##...#####.#....#....#...."},
      {'Q', ".###.#...##...##...##.#.##..#..##.#"}, {'R', "####.#...##...#####.#.#..#..#.#...#"},
      {'S', ".#####....#.....###.....#....#####."}, {'T', "#####..#....#....#....#....#....#.."},
      {'U', "#...##...##...##...##...##...#.###."}, {'V', "#...##...##...##...##...#.#.#...#.."},
      {'W', "#...##...##...##.#.##.#.##.#.#.#.#."}, {'X', "#...##...#.#.#...#...#.#.#...##...#"},
      {'Y', "#...##...##...#.#.#...#....#....#.."}, {'Z', "#####....#...#...#...#...#....#####"},
      {'.', "..........................##...##.."}, {',', ".....................##...#...#...."},
      {'-', "...............###................."}, {'+', ".......#....#..#####..#....#......."},
      {'>', "#.....#.....#.....#...#...#...#...."}, {'<', "...#...#...#...#.....#.....#.....#."},
      {'=', "..........#####.....#####.........."}, {'%', "##...##..#...#...#...#...#..##...##"},
      {'(', "...#...#...#....#....#.....#.....#."}, {')', ".#.....#.....#....#....#...#...#..."},
      {'/', ".....#...#...#...#...#...#........."}, {':', "......##...##........##...##......."},
      {'_', "..............................#####"}, {'\'', "..#....#...#......................."},
      {'[', ".###..#....#....#....#....#....###."}, {']', ".###....#....#....#....#....#..###."},
      {'*', ".......#..#.#.#.###.#.#.#..#......."},
  };
  return f;
}

bool glyph_bit(char c, int row, int col) {
  const auto& f = font();
  auto it = f.find(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  if (it == f.end()) it = f.find('*');
  const char* g = it->second;
  const size_t n = std::char_traits<char>::length(g);
  const size_t i = static_cast<size_t>(row * 5 + col);
  return i < n && g[i] == '#';
}

// A round tick step (1, 2 or 5 times a power of ten) giving about `n` ticks over `range`.
double nice_step(double range, int n) {
  if (range <= 0) return 1.0;
  const double raw = range / n;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

std::string tick_label(double v, double step) {
  char buf[32];
  if (step >= 1.0 || std::fabs(v) < 1e-12) std::snprintf(buf, sizeof buf, "%.0f", v);
  else if (step >= 0.1) std::snprintf(buf, sizeof buf, "%.1f", v);
  else std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

void marker(RgbRaster& img, int x, int y, int kind, uint8_t r, uint8_t g, uint8_t b) {
  if (kind == 0) img.fill_rect(x - 3, y - 3, x + 3, y + 3, r, g, b);
  else if (kind == 1) {
    for (int d = -4; d <= 4; ++d) {
      const int w = 4 - std::abs(d);
      img.fill_rect(x - w, y + d, x + w, y + d, r, g, b);
    }
  } else {
    img.line(x - 4, y - 4, x + 4, y + 4, r, g, b, 2);
    img.line(x - 4, y + 4, x + 4, y - 4, r, g, b, 2);
  }
}

void draw_panel(RgbRaster& img, const PlotPanel& p, int x0, int y0, int x1, int y1) {
  // x0,y0..x1,y1: the panel's box; the axes sit inside with room for labels.
  const int ax0 = x0 + 44, ax1 = x1 - 8, ay0 = y0 + 18, ay1 = y1 - 30;  // plot area
  double xmin = 1e300, xmax = -1e300, ymax = p.y_min;
  for (const auto& c : p.curves)
    for (size_t i = 0; i < c.x.size(); ++i) {
      xmin = std::min(xmin, c.x[i]);
      xmax = std::max(xmax, c.x[i]);
      ymax = std::max(ymax, c.y[i]);
    }
  if (xmin > xmax) xmin = 0, xmax = 1;
  if (xmax == xmin) xmax = xmin + 1;
  const double ystep = nice_step(ymax - p.y_min, 5);
  ymax = p.y_min + std::ceil((ymax - p.y_min) / ystep) * ystep;
  if (ymax <= p.y_min) ymax = p.y_min + ystep;
  auto px = [&](double x) { return ax0 + static_cast<int>(std::lround((x - xmin) / (xmax - xmin) * (ax1 - ax0))); };
  auto py = [&](double y) { return ay1 - static_cast<int>(std::lround((y - p.y_min) / (ymax - p.y_min) * (ay1 - ay0))); };

  img.text((x0 + x1) / 2 - RgbRaster::text_width(p.title) / 2, y0 + 4, p.title, 0, 0, 0);
  // Grid and ticks.
  for (double y = p.y_min; y <= ymax + ystep * 1e-6; y += ystep) {
    const int yy = py(y);
    img.line(ax0, yy, ax1, yy, 225, 225, 225);
    img.line(ax0 - 4, yy, ax0, yy, 0, 0, 0);
    const std::string t = tick_label(y, ystep);
    img.text(ax0 - 6 - RgbRaster::text_width(t), yy - 3, t, 0, 0, 0);
  }
  const double xstep = std::max(1.0, nice_step(xmax - xmin, 10));
  for (double x = std::ceil(xmin / xstep) * xstep; x <= xmax + 1e-9; x += xstep) {
    const int xx = px(x);
    img.line(xx, ay0, xx, ay1, 235, 235, 235);
    img.line(xx, ay1, xx, ay1 + 4, 0, 0, 0);
    const std::string t = tick_label(x, xstep);
    img.text(xx - RgbRaster::text_width(t) / 2, ay1 + 7, t, 0, 0, 0);
  }
  img.line(ax0, ay0, ax0, ay1, 0, 0, 0);
  img.line(ax0, ay1, ax1, ay1, 0, 0, 0);
  img.text((ax0 + ax1) / 2 - RgbRaster::text_width(p.x_label) / 2, ay1 + 18, p.x_label, 0, 0, 0);
  img.text(x0 + 4, (ay0 + ay1) / 2 + RgbRaster::text_width(p.y_label) / 2, p.y_label, 0, 0, 0, 1, true);
  for (const auto& c : p.curves) {
    for (size_t i = 1; c.lines && i < c.x.size(); ++i)
      img.line(px(c.x[i - 1]), py(c.y[i - 1]), px(c.x[i]), py(c.y[i]), c.r, c.g, c.b, 2);
    for (size_t i = 0; i < c.x.size(); ++i) marker(img, px(c.x[i]), py(c.y[i]), c.marker, c.r, c.g, c.b);
  }
}

}  // namespace

RgbRaster::RgbRaster(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3, 255) {}

void RgbRaster::fill_rect(int x0, int y0, int x1, int y1, uint8_t r, uint8_t g, uint8_t b) {
  for (int y = std::max(0, y0); y <= std::min(height - 1, y1); ++y)
    for (int x = std::max(0, x0); x <= std::min(width - 1, x1); ++x) {
      uint8_t* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
      p[0] = r, p[1] = g, p[2] = b;
    }
}

void RgbRaster::line(int x0, int y0, int x1, int y1, uint8_t r, uint8_t g, uint8_t b, int thickness) {
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  const int lo = -(thickness - 1) / 2, hi = thickness / 2;
  for (;;) {
    fill_rect(x0 + lo, y0 + lo, x0 + hi, y0 + hi, r, g, b);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) err += dy, x0 += sx;
    if (e2 <= dx) err += dx, y0 += sy;
  }
}

int RgbRaster::text_width(const std::string& s, int scale) { return static_cast<int>(s.size()) * 6 * scale; }

int RgbRaster::text(int x, int y, const std::string& s, uint8_t r, uint8_t g, uint8_t b, int scale, bool vertical) {
  for (size_t i = 0; i < s.size(); ++i)
    for (int row = 0; row < 7; ++row)
      for (int col = 0; col < 5; ++col) {
        if (!glyph_bit(s[i], row, col)) continue;
        const int off = static_cast<int>(i) * 6 * scale;
        if (!vertical) fill_rect(x + off + col * scale, y + row * scale, x + off + col * scale + scale - 1, y + row * scale + scale - 1, r, g, b);
        else fill_rect(x + row * scale, y - off - col * scale - scale + 1, x + row * scale + scale - 1, y - off - col * scale, r, g, b);
      }
  return text_width(s, scale);
}

RgbRaster plot_panels(const std::string& title, const std::vector<PlotPanel>& panels, int width, int height) {
  RgbRaster img(width, height);
  img.text(width / 2 - RgbRaster::text_width(title, 2) / 2, 6, title, 0, 0, 0, 2);
  const int legend_h = 22, top = 26;
  const int n = std::max<int>(1, static_cast<int>(panels.size()));
  const int pw = width / n;
  for (int i = 0; i < static_cast<int>(panels.size()); ++i)
    draw_panel(img, panels[static_cast<size_t>(i)], i * pw, top, (i + 1) * pw - 1, height - legend_h - 1);
  // The legend: every label once (panels that share curves list them once), in one row.
  std::vector<const PlotCurve*> legend;
  for (const auto& p : panels)
    for (const auto& c : p.curves)
      if (std::none_of(legend.begin(), legend.end(), [&](const PlotCurve* l) { return l->label == c.label; }))
        legend.push_back(&c);
  if (!legend.empty()) {
    int total = 0;
    for (const PlotCurve* c : legend) total += 30 + RgbRaster::text_width(c->label) + 18;
    int x = std::max(4, width / 2 - total / 2);
    const int y = height - legend_h / 2 - 2;
    for (const PlotCurve* cp : legend) {
      const PlotCurve& c = *cp;
      img.line(x, y, x + 22, y, c.r, c.g, c.b, 2);
      marker(img, x + 11, y, c.marker, c.r, c.g, c.b);
      x += 30;
      x += img.text(x, y - 3, c.label, 0, 0, 0) + 18;
    }
  }
  return img;
}

void write_raster_png(const std::string& path, const RgbRaster& img) {
  ColorImage c;
  c.width = img.width;
  c.height = img.height;
  c.format = ColorFormat::RGBA8;
  c.rgba8.resize(static_cast<size_t>(img.width) * img.height * 4);
  for (int y = 0; y < img.height; ++y)  // ColorImage rows run bottom to top
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* s = &img.rgb[(static_cast<size_t>(y) * img.width + x) * 3];
      uint8_t* d = &c.rgba8[(static_cast<size_t>(img.height - 1 - y) * img.width + x) * 4];
      d[0] = s[0], d[1] = s[1], d[2] = s[2], d[3] = 255;
    }
  write_color_image(path, c);
}

}  // namespace onyx
