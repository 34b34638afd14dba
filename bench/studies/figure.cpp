#include "bench/studies/figure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "io/stats_json.hpp"
#include "pipeline/api.hpp"

namespace onyx {
namespace {

using nlohmann::json;

json numbers(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? json(x) : json(nullptr));
  return a;
}

json ticks(const std::vector<std::pair<double, std::string>>& t) {
  json a = json::array();
  for (const auto& [at, label] : t) a.push_back(json::array({at, label}));
  return a;
}

json panel_json(const PlotPanel& p, size_t index) {
  const std::string where = "figure panel " + std::to_string(index + 1) + (p.title.empty() ? "" : " '" + p.title + "'");
  json j{{"title", p.title}, {"x_label", p.x_label}, {"y_label", p.y_label}};
  switch (p.kind) {
    case PlotPanel::Kind::Curves: {
      j["kind"] = "curves";
      j["log_x"] = p.log_x;
      j["log_y"] = p.log_y;
      j["reverse_x"] = p.reverse_x;
      if (p.y_min) j["y_min"] = *p.y_min;
      if (p.y_max) j["y_max"] = *p.y_max;
      json curves = json::array();
      for (const PlotCurve& c : p.curves) {
        if (c.x.size() != c.y.size())
          throw Error(where + ": curve '" + c.label + "' has " + std::to_string(c.x.size()) + " x values but " +
                      std::to_string(c.y.size()) + " y values");
        for (double x : c.x)
          if (!std::isfinite(x)) throw Error(where + ": curve '" + c.label + "' has an x that is not finite");
        json cj{{"label", c.label}, {"x", numbers(c.x)}, {"y", numbers(c.y)}, {"style", c.lines ? "lines" : "markers"}};
        if (!c.group.empty()) cj["group"] = c.group;
        if (!c.point_labels.empty()) {
          if (c.point_labels.size() != c.x.size())
            throw Error(where + ": curve '" + c.label + "' has " + std::to_string(c.point_labels.size()) +
                        " point labels for " + std::to_string(c.x.size()) + " points");
          cj["point_labels"] = c.point_labels;
        }
        curves.push_back(cj);
      }
      j["curves"] = curves;
      break;
    }
    case PlotPanel::Kind::Bars: {
      j["kind"] = "bars";
      j["log_y"] = p.log_y;
      j["categories"] = p.categories;
      j["value_labels"] = p.value_labels;
      json series = json::array();
      for (const PlotBarSeries& s : p.series) {
        if (s.values.size() != p.categories.size())
          throw Error(where + ": bar series '" + s.label + "' has " + std::to_string(s.values.size()) + " values for " +
                      std::to_string(p.categories.size()) + " categories");
        series.push_back({{"label", s.label}, {"values", numbers(s.values)}});
      }
      j["series"] = series;
      break;
    }
    case PlotPanel::Kind::Image: {
      j["kind"] = "image";
      if (p.image.empty()) throw Error(where + ": an image panel without its image");
      j["image"] = p.image;
      if (p.crop) {
        const auto& c = *p.crop;
        if (c[0] < 0 || c[1] < 0 || c[2] <= 0 || c[3] <= 0) throw Error(where + ": a crop needs x, y >= 0 and a size");
        j["crop"] = {c[0], c[1], c[2], c[3]};
      }
      j["x_ticks"] = ticks(p.x_ticks);
      j["y_ticks"] = ticks(p.y_ticks);
      j["aspect"] = p.aspect_auto ? "auto" : "equal";
      break;
    }
  }
  return j;
}

}  // namespace

std::string hex_colour(const std::array<uint8_t, 3>& c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

json figure_json(const Figure& f) {
  if (f.panels.empty()) throw Error("figure '" + f.title + "': no panels");
  json j{{"format", "onyx-figure"}, {"version", 1}, {"title", f.title}, {"columns", f.columns}, {"source", f.source}};
  json panels = json::array();
  for (size_t i = 0; i < f.panels.size(); ++i) panels.push_back(panel_json(f.panels[i], i));
  j["panels"] = panels;
  if (f.colorbar) {
    const FigureColorbar& c = *f.colorbar;
    if (c.colors.size() < 2 || !(c.max > c.min) || (c.log && !(c.min > 0.0)))
      throw Error("figure '" + f.title + "': a colour bar needs two colours and min < max (min > 0 when log)");
    json colors = json::array();
    for (const auto& s : c.colors) colors.push_back(hex_colour(s));
    j["colorbar"] = {{"label", c.label}, {"min", c.min}, {"max", c.max}, {"log", c.log}, {"colors", colors}};
  }
  if (!f.swatches.empty()) {
    json s = json::array();
    for (const FigureSwatch& w : f.swatches) s.push_back({{"label", w.label}, {"color", hex_colour(w.color)}});
    j["swatches"] = s;
  }
  if (!f.data.is_null()) j["data"] = f.data;
  return j;
}

void write_figure_json(OutputFiles& out, const std::string& path, const Figure& figure) {
  write_json_file(out, path, figure_json(figure));
}
void write_figure_json(const std::string& path, const Figure& figure) { write_json_file(path, figure_json(figure)); }

void write_figure_json(OutputFiles& out, const std::string& path, const std::string& title,
                       const std::vector<PlotPanel>& panels, const std::string& source) {
  Figure f;
  f.title = title;
  f.panels = panels;
  f.source = source;
  write_figure_json(out, path, f);
}

void write_figure_json(const std::string& path, const std::string& title, const std::vector<PlotPanel>& panels,
                       const std::string& source) {
  OutputFiles out;
  write_figure_json(out, path, title, panels, source);
  out.commit();
}

bool spans_decades(const std::vector<double>& values) {
  double lo = INFINITY, hi = 0.0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    if (v <= 0.0) return false;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return hi > 0.0 && hi >= 100.0 * lo;
}

bool spans_decades(const std::vector<PlotCurve>& curves, bool y) {
  std::vector<double> all;
  for (const PlotCurve& c : curves) all.insert(all.end(), (y ? c.y : c.x).begin(), (y ? c.y : c.x).end());
  return spans_decades(all);
}

std::string figure_path_for(const std::string& option, const std::string& arg) {
  std::filesystem::path p(arg);
  const std::string ext = p.extension().string();
  if (ext == ".png" || ext == ".svg") p.replace_extension(".json");
  else if (ext != ".json")
    throw Error(option + " '" + arg +
                "': expected FIG.json, the figure description (FIG.png or FIG.svg name the "
                "picture bench/studies/plot.py draws from FIG.json, which is then written)");
  const std::filesystem::path dir = p.parent_path();
  std::error_code ec;
  if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
    throw Error(option + " '" + arg + "': the directory '" + dir.string() + "' does not exist");
  return p.string();
}

}  // namespace onyx
