// Figure descriptions for the studies. The tools write only data: where a study has a plot, the
// tool writes what the plot shows (panels side by side, each of curves, bars or pictures, with
// their titles, axis labels and scales) as a JSON figure description, and
// bench/studies/plot.py draws it with matplotlib as SVG and PNG. The format (version 1):
//
//   {"format": "onyx-figure", "version": 1, "title": "...", "columns": 0,  (panels a row; 0: one row)
//    "source": "the command that wrote it",
//    "panels": [
//      {"kind": "curves", "title", "x_label", "y_label", "log_x", "log_y", "reverse_x",
//       "y_min", "y_max" (optional),
//       "curves": [{"label", "x": [...], "y": [...] (null: no point), "style": "lines" | "markers",
//                   "group" (optional: curves of a group share a colour),
//                   "point_labels": [...] (optional: a short text beside each point)}]},
//      {"kind": "bars", "title", "x_label", "y_label", "log_y", "categories": [...],
//       "series": [{"label", "values": [...] (a value per category, null: no bar)}], "value_labels"},
//      {"kind": "image", "title", "image": "pixels.png" (relative to the JSON file),
//       "crop": [x, y, w, h] (optional, pixels, top-left origin), "x_label", "y_label",
//       "x_ticks" / "y_ticks": [[pixel, "label"], ...] (none: no axes), "aspect": "equal" | "auto"}],
//    "colorbar": {"label", "min", "max", "log", "colors": ["#rrggbb", ...]} (optional, image figures),
//    "swatches": [{"label", "color": "#rrggbb"}] (optional: the flat colours of pictures),
//    "data": {...} (optional: the numbers behind the figure, kept with it; plot.py ignores it)}
//
// Axes whose data span decades are flagged log (the values are not log10'd); a curve's colour,
// marker and line style are plot.py's, the same for a label in every figure panel.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/output_file.hpp"

namespace onyx {

struct PlotCurve {
  std::string label;
  std::vector<double> x, y;               // of one length; a y that is not finite is no point (null)
  bool lines = true;                      // false: markers only (a scatter)
  std::string group;                      // curves of one group share a colour (a measurement and its bound)
  std::vector<std::string> point_labels;  // empty, or a short text per point, written beside it
};

struct PlotBarSeries {
  std::string label;
  std::vector<double> values;  // one per category; not finite: no bar
};

struct PlotPanel {
  enum class Kind { Curves, Bars, Image };
  Kind kind = Kind::Curves;
  std::string title, x_label, y_label;
  // Curves.
  std::vector<PlotCurve> curves;
  bool log_x = false, log_y = false;  // log axes (log_y also for bars)
  bool reverse_x = false;             // x grows to the left
  std::optional<double> y_min, y_max;
  // Bars: a group of bars per category, a bar per series.
  std::vector<std::string> categories;
  std::vector<PlotBarSeries> series;
  bool value_labels = false;  // each bar's value written over it
  // Image: a PNG beside the figure's JSON (a file name or a path relative to that directory).
  std::string image;
  std::optional<std::array<int, 4>> crop;                        // x, y, width, height
  std::vector<std::pair<double, std::string>> x_ticks, y_ticks;  // at pixel centres; none: no axes
  bool aspect_auto = false;                                      // false: square pixels
};

struct FigureColorbar {
  std::string label;
  double min = 0.0, max = 1.0;
  bool log = false;
  std::vector<std::array<uint8_t, 3>> colors;  // evenly spaced stops from min to max
};

struct FigureSwatch {
  std::string label;
  std::array<uint8_t, 3> color{};
};

struct Figure {
  std::string title;
  std::vector<PlotPanel> panels;
  int columns = 0;     // panels per row; 0: all in one row
  std::string source;  // the tool (and sweep) that wrote it
  std::optional<FigureColorbar> colorbar;
  std::vector<FigureSwatch> swatches;
  nlohmann::json data;  // null: none
};

// The figure as JSON (the format above). Throws onyx::Error on a malformed figure: a curve whose
// x and y differ in length, a bar series without a value per category, an image panel without
// its image.
nlohmann::json figure_json(const Figure& figure);
// Writes it to path, as one output of `out` (io/output_file.hpp) or, without a set, at once (a
// regular file through a temporary renamed over it). Throws onyx::Error naming the file.
void write_figure_json(OutputFiles& out, const std::string& path, const Figure& figure);
void write_figure_json(const std::string& path, const Figure& figure);
void write_figure_json(OutputFiles& out, const std::string& path, const std::string& title,
                       const std::vector<PlotPanel>& panels, const std::string& source = "");
void write_figure_json(const std::string& path, const std::string& title, const std::vector<PlotPanel>& panels,
                       const std::string& source = "");

// True when every value of the curves' y (or x) is positive and the largest is at least 100 times
// the smallest: such an axis is drawn log.
bool spans_decades(const std::vector<PlotCurve>& curves, bool y = true);
bool spans_decades(const std::vector<double>& values);  // the same over values (not finite: left out)

// The file a `--plot FILE` option names: FIG.json as given, or for FIG.png / FIG.svg (the picture
// plot.py draws from it) FIG.json beside it. Any other extension, or a directory that does not
// exist, throws onyx::Error naming the option.
std::string figure_path_for(const std::string& option, const std::string& arg);
// "#rrggbb".
std::string hex_colour(const std::array<uint8_t, 3>& c);

}  // namespace onyx
