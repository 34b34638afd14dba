#include "bench/studies/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bench/reference/reference.hpp"
#include "bench/studies/figure.hpp"
#include "io/image_io.hpp"
#include "io/stats_json.hpp"
#include "pipeline/api.hpp"
#include "scenes/bundled.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/frame/settings.hpp"

namespace onyx {
namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string number(double x, int digits = 6) {
  if (!std::isfinite(x)) return x > 0 ? "inf" : "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

// The swept keys whose values change what the reference ray tracer renders (it reads them), in
// grid order: a value whose ReferenceSettings differ from the base's.
std::vector<std::string> keys_changing_reference(const RenderSettings& base, const std::vector<SweepAxis>& grid) {
  const ReferenceSettings ref = reference_settings(base);
  std::vector<std::string> keys;
  for (const SweepAxis& a : grid)
    for (const std::string& v : a.values) {
      RenderSettings probe = base;
      apply_setting(probe, a.key, v);
      if (reference_settings(probe) != ref) {
        keys.push_back(a.key);
        break;
      }
    }
  return keys;
}

// "lighting.model=blinn": the base's value of a key, as --set takes it.
std::string base_value(const SweepOptions& opt, const std::string& key) {
  RenderSettings base;
  for (const auto& [k, v] : opt.sets) apply_setting(base, k, v);
  const Setting* s = find_setting(key);
  return key + "=" + (s ? s->get(base) : std::string("?"));
}

std::string label_of(const std::vector<SweepAxis>& grid, const std::vector<std::string>& values) {
  std::string s;
  for (size_t i = 0; i < grid.size(); ++i) s += (i ? " " : "") + grid[i].key + "=" + values[i];
  return s.empty() ? "base" : s;
}

}  // namespace

SweepAxis parse_sweep_axis(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error("--grid '" + text + "': expected KEY=V1,V2,... (a --set key and its values)");
  SweepAxis a;
  a.key = text.substr(0, eq);
  std::string rest = text.substr(eq + 1);
  size_t start = 0;
  while (true) {
    const size_t comma = rest.find(',', start);
    const std::string v = rest.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (v.empty()) throw Error("--grid '" + text + "': an empty value");
    a.values.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return a;
}

size_t sweep_combinations(const std::vector<SweepAxis>& grid) {
  size_t combos = 1;
  for (const SweepAxis& a : grid) combos *= a.values.size();
  return combos;
}

std::vector<size_t> shard_combinations(size_t combos, int shard, int shards) {
  const size_t first = shards > 0 ? static_cast<size_t>(shard - 1) : 0;
  const size_t step = shards > 0 ? static_cast<size_t>(shards) : 1;
  std::vector<size_t> cs;
  for (size_t c = first; c < combos; c += step) cs.push_back(c);
  return cs;
}

std::vector<std::string> combination_values(const std::vector<SweepAxis>& grid, size_t c) {
  std::vector<std::string> values(grid.size());
  for (size_t i = grid.size(); i-- > 0;) {  // the last axis varies fastest
    values[i] = grid[i].values[c % grid[i].values.size()];
    c /= grid[i].values.size();
  }
  return values;
}

void mark_pareto(std::vector<SweepRow>& rows) {
  // No other row is at least as fast and as accurate, and better in one.
  for (SweepRow& a : rows) {
    if (!a.compared) continue;
    a.pareto = std::none_of(rows.begin(), rows.end(), [&](const SweepRow& b) {
      return &a != &b && b.ms_median <= a.ms_median && b.error.rmse <= a.error.rmse &&
             (b.ms_median < a.ms_median || b.error.rmse < a.error.rmse);
    });
  }
}

SweepResult run_sweep(const SweepOptions& opt, const std::function<void(int, int, const std::string&)>& progress) {
  if (opt.repeat < 1 || opt.repeat > 100)
    throw Error("sweep: --repeat " + std::to_string(opt.repeat) + " is outside 1..100");
  opt.hw.validate();
  if (!opt.out_csv.empty()) {
    // The outputs are written at the end: a path that cannot be written is refused now.
    const std::filesystem::path csv(opt.out_csv);
    if (csv.extension() != ".csv") throw Error("sweep: --out '" + opt.out_csv + "' must end in .csv");
    const std::filesystem::path dir = csv.parent_path();
    std::error_code ec;
    if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
      throw Error("sweep: --out '" + opt.out_csv + "': the directory '" + dir.string() + "' does not exist");
  }
  RenderSettings base;
  for (const auto& [k, v] : opt.sets) apply_setting(base, k, v);
  // Every value of every axis checked before anything is rendered.
  for (const SweepAxis& a : opt.grid) {
    if (a.values.empty()) throw Error("--grid " + a.key + ": no values");
    for (const std::string& v : a.values) {
      RenderSettings probe = base;
      apply_setting(probe, a.key, v);
    }
  }
  if (opt.reference_spp < 0 || opt.reference_spp > kMaxReferenceSpp)
    throw Error("sweep: --reference-spp " + std::to_string(opt.reference_spp) + " is outside 1.." +
                std::to_string(kMaxReferenceSpp));
  if (opt.reference_spp > 0 && !opt.reference.empty())
    throw Error("sweep: give --reference or --reference-spp, not both");
  const size_t combos = sweep_combinations(opt.grid);
  if (combos > 10000) throw Error("sweep: " + std::to_string(combos) + " combinations; at most 10000");
  if (opt.shards != 0 || opt.shard != 0) {
    if (opt.shards < 1 || opt.shard < 1 || opt.shard > opt.shards)
      throw Error("sweep: --shard " + std::to_string(opt.shard) + "/" + std::to_string(opt.shards) +
                  ": expected K/N with 1 <= K <= N");
    if (static_cast<size_t>(opt.shards) > combos)
      throw Error("sweep: --shard " + std::to_string(opt.shard) + "/" + std::to_string(opt.shards) + ": " +
                  std::to_string(opt.shards) + " shards of " + std::to_string(combos) +
                  " combinations would leave a shard empty (give N <= " + std::to_string(combos) + ")");
    if (opt.reference_spp > 0)
      throw Error(
          "sweep: --shard with --reference-spp would render the reference once per shard; render it once "
          "(onyx reference SCENE --out REF.exr --spp N) and give --reference REF.exr");
  }
  RgbImage reference;
  if (!opt.reference.empty()) {
    reference = read_rgb_image(opt.reference);
    if (reference.width != opt.hw.width || reference.height != opt.hw.height)
      throw Error("sweep: the reference '" + opt.reference + "' is " + std::to_string(reference.width) + "x" +
                  std::to_string(reference.height) + " but the sweep renders " + std::to_string(opt.hw.width) + "x" +
                  std::to_string(opt.hw.height) + " (give the same --width and --height)");
  }
  const Scene scene = load_gltf(resolve_scene(opt.scene));
  SweepResult result;
  result.grid = opt.grid;
  result.width = opt.hw.width;
  result.height = opt.hw.height;
  result.reference_ms = opt.reference_ms;
  result.reference_label = opt.reference_label;
  if (opt.reference_spp > 0) {
    // The ray tracer on the base settings as it reads them (a swept key never reaches it), timed
    // (its own clock: the tracing, not the loading); then its noise, against 4 times the samples.
    result.reference_keys = keys_changing_reference(base, opt.grid);
    if (progress) progress(0, 1, "reference");
    ReferenceOptions ro;
    ro.width = opt.hw.width;
    ro.height = opt.hw.height;
    ro.spp = opt.reference_spp;
    ro.threads = opt.hw.threads;
    const ReferenceTracer tracer(scene, base, ro.width, ro.height);
    ReferenceResult rr = tracer.render(ro);
    reference = to_rgb_image(rr.image);
    result.reference_ms = rr.ms;
    result.reference_label = "onyx reference, spp " + std::to_string(opt.reference_spp) + ", " +
                             std::to_string(rr.rays.total()) + " rays, " + number(rr.ms, 4) + " ms";
    result.reference_image = std::move(rr.image);
    ro.spp = std::min(4 * opt.reference_spp, kMaxReferenceSpp);
    if (ro.spp > opt.reference_spp) {
      if (progress) progress(0, 1, "reference at spp " + std::to_string(ro.spp));
      result.reference_noise_spp = ro.spp;
      ro.stream = 1;  // independent of the first: the difference is both images' noise
      result.reference_noise = compare_images(reference, to_rgb_image(tracer.render(ro).image)).rmse;
    }
  }
  const bool compare = !reference.rgb.empty();
  const std::vector<size_t> mine = shard_combinations(combos, opt.shard, opt.shards);
  const int total = static_cast<int>(mine.size()) * opt.repeat;
  int done = 0;
  for (const size_t c : mine) {
    SweepRow row;
    row.combination = c;
    RenderSettings s = base;
    row.values = combination_values(opt.grid, c);
    for (size_t i = 0; i < opt.grid.size(); ++i) apply_setting(s, opt.grid[i].key, row.values[i]);
    const std::string label = label_of(opt.grid, row.values);
    std::vector<double> ms;
    for (int r = 0; r < opt.repeat; ++r) {
      Context ctx(opt.hw);
      const auto t0 = std::chrono::steady_clock::now();
      const SceneRenderResult sr = render_scene(ctx, scene, s);
      const ColorImage img = ctx.read_color(0);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      if (r == 0) {
        row.color_hash = hex64(fnv1a64(img.data(), img.bytes()));
        const FrameStats& st = ctx.stats();
        row.passes = st.pass_count();
        for (const PassRecord& p : st.passes)
          if (p.kind != PassKind::Unscoped) ++row.passes_by_kind[std::string(to_string(p.kind))];
        row.frames = sr.frames;
        for (const SpecularLevelCount& l : sr.specular.levels) {
          row.specular_images += l.images;
          row.specular_culled += l.culled;
          row.specular_predicted += l.predicted;
        }
        if (compare) {
          row.error = compare_images(to_rgb_image(img), reference);
          row.error.error.clear();
          row.compared = true;
        }
      }
      ++done;
      if (progress) progress(done, total, label);
    }
    std::sort(ms.begin(), ms.end());
    row.ms_min = ms.front();
    row.ms_median = ms.size() % 2 ? ms[ms.size() / 2] : 0.5 * (ms[ms.size() / 2 - 1] + ms[ms.size() / 2]);
    result.rows.push_back(std::move(row));
  }
  mark_pareto(result.rows);
  return result;
}

std::vector<std::string> write_sweep_outputs(OutputFiles& out, const SweepOptions& opt, const SweepResult& r) {
  std::vector<std::string> written;
  const std::filesystem::path csv(opt.out_csv);
  if (csv.extension() != ".csv") throw Error("sweep: --out '" + opt.out_csv + "' must end in .csv");
  const std::string stem = (csv.parent_path() / csv.stem()).string();
  std::vector<std::string> kinds;
  for (const SweepRow& row : r.rows)
    for (const auto& [k, n] : row.passes_by_kind)
      if (std::find(kinds.begin(), kinds.end(), k) == kinds.end()) kinds.push_back(k);
  std::sort(kinds.begin(), kinds.end());
  const bool compared = !r.rows.empty() && r.rows.front().compared;

  // ---- the CSV ----
  std::ostringstream c;
  for (const SweepAxis& a : r.grid) c << csv_field(a.key) << ",";
  c << "ms_median,ms_min,passes";
  for (const std::string& k : kinds) c << ",passes_" << k;
  c << ",frames,specular_images,specular_culled,specular_predicted";
  if (compared) c << ",rmse,psnr,max_abs,mean_abs,over_share,pareto";
  c << ",color_hash\n";
  for (const SweepRow& row : r.rows) {
    for (const std::string& v : row.values) c << csv_field(v) << ",";
    c << number(row.ms_median) << "," << number(row.ms_min) << "," << row.passes;
    for (const std::string& k : kinds) {
      const auto it = row.passes_by_kind.find(k);
      c << "," << (it == row.passes_by_kind.end() ? 0 : it->second);
    }
    c << "," << row.frames << "," << row.specular_images << "," << row.specular_culled << "," << row.specular_predicted;
    if (compared)
      c << "," << number(row.error.rmse) << "," << number(row.error.psnr) << "," << number(row.error.max_abs) << ","
        << number(row.error.mean_abs) << "," << number(row.error.over_share) << "," << (row.pareto ? 1 : 0);
    c << "," << row.color_hash << "\n";
  }
  write_text_file(out, opt.out_csv, c.str());
  written.push_back(opt.out_csv);
  std::string reference_png;
  if (r.reference_image.width > 0) {
    write_color_image(out, stem + "_reference.exr", r.reference_image);
    reference_png = stem + "_reference.png";
    write_color_image(out, reference_png, r.reference_image);
    written.push_back(stem + "_reference.exr");
    written.push_back(reference_png);
  }

  // ---- the figures (bench/studies/plot.py draws them: STEM_time_error.png and .svg, ...) ----
  std::string time_plot, pass_plot;
  const std::string source = "onyx sweep " + opt.scene;
  if (compared) {
    PlotPanel p;
    p.x_label = "ms (median of " + std::to_string(opt.repeat) + ")";
    p.y_label = "RMSE";
    PlotCurve all{"combination", {}, {}, false, "", {}};
    PlotCurve front{"Pareto front", {}, {}, true, "", {}};
    std::vector<const SweepRow*> f;
    for (const SweepRow& row : r.rows) {
      all.x.push_back(row.ms_median);
      all.y.push_back(row.error.rmse);
      std::string values;  // the point's grid values, in the order of the title's keys
      for (const std::string& v : row.values) values += (values.empty() ? "" : ", ") + v;
      all.point_labels.push_back(values);
      if (row.pareto) f.push_back(&row);
    }
    if (!r.grid.empty()) {
      p.title = "points:";
      for (size_t i = 0; i < r.grid.size(); ++i) p.title += (i ? ", " : " ") + r.grid[i].key;
    }
    std::sort(f.begin(), f.end(), [](const SweepRow* a, const SweepRow* b) { return a->ms_median < b->ms_median; });
    for (const SweepRow* row : f) front.x.push_back(row->ms_median), front.y.push_back(row->error.rmse);
    p.curves = {all, front};
    p.log_x = spans_decades(p.curves, false);
    p.log_y = spans_decades(p.curves, true);
    if (!p.log_y) p.y_min = 0.0;
    time_plot = stem + "_time_error.json";
    write_figure_json(out, time_plot, opt.scene + ": time against error", {p}, source);
    written.push_back(time_plot);
  }
  const auto depth_axis =
      std::find_if(r.grid.begin(), r.grid.end(), [](const SweepAxis& a) { return a.key == "reflection.depth"; });
  if (depth_axis != r.grid.end() && !r.rows.empty()) {
    // Passes and specular images against the depth (the rows whose other values are the first
    // row's), with the images predicted without culling (n (n - 1)^(i - 1) summed over the
    // levels, as render_specular counts them).
    const size_t di = static_cast<size_t>(depth_axis - r.grid.begin());
    PlotPanel passes, images;
    passes.title = "passes";
    images.title = "specular images";
    passes.x_label = images.x_label = "reflection.depth";
    passes.y_label = "passes";
    images.y_label = "images";
    PlotCurve measured{"passes measured", {}, {}, true, "", {}};
    PlotCurve img{"images drawn", {}, {}, true, "", {}};
    PlotCurve pred{"images predicted (no culling)", {}, {}, true, "", {}};
    for (const SweepRow& row : r.rows) {
      bool same = true;
      for (size_t i = 0; i < r.grid.size(); ++i)
        if (i != di && row.values[i] != r.rows.front().values[i]) same = false;
      if (!same) continue;
      const double d = std::strtod(row.values[di].c_str(), nullptr);
      measured.x.push_back(d), measured.y.push_back(static_cast<double>(row.passes));
      img.x.push_back(d), img.y.push_back(static_cast<double>(row.specular_images));
      pred.x.push_back(d), pred.y.push_back(static_cast<double>(row.specular_predicted));
    }
    passes.curves = {measured};
    images.curves = {img, pred};
    for (PlotPanel* q : {&passes, &images}) {
      q->log_y = spans_decades(q->curves);
      if (!q->log_y) q->y_min = 0.0;
    }
    pass_plot = stem + "_passes.json";
    write_figure_json(out, pass_plot, opt.scene + ": passes against recursion depth", {passes, images}, source);
    written.push_back(pass_plot);
  }

  // ---- the report ----
  std::ostringstream md;
  md << "# Sweep: " << opt.scene << "\n\n";
  md << r.width << "x" << r.height << ", " << r.rows.size() << " combinations, each timed " << opt.repeat
     << " times (the median is reported; the machine is shared, so times are noisy).";
  if (!opt.sets.empty()) {
    md << " Base settings:";
    for (const auto& [k, v] : opt.sets) md << " `" << k << "=" << v << "`";
    md << ".";
  }
  const std::string ref_name =
      !opt.reference.empty() ? opt.reference : std::filesystem::path(reference_png).filename().string();
  if (compared)
    md << " Errors are against `" << ref_name << "`"
       << (r.reference_label.empty() ? "" : " (" + r.reference_label + ")")
       << ": RMSE over the RGB values, the share of pixels off by more than " << number(r.rows.front().error.threshold)
       << ".";
  if (compared && r.reference_noise >= 0.0)
    md << " The reference renders the base settings as it reads them, with its own limits (docs/reference.md), "
          "whatever the grid sets; its own noise: RMSE "
       << number(r.reference_noise, 4) << " against the same reference at spp " << r.reference_noise_spp
       << ", independent samples (if the noise falls as 1 / sqrt(spp), the reference's own error is about 0.9 times "
          "that: a row's error near it is within the reference's noise).";
  md << "\n\n";
  for (const std::string& w : sweep_warnings(opt, r)) md << "**Warning:** " << w << "\n\n";
  // The figures as bench/studies/plot.py draws them from their JSON.
  auto drawn = [](const std::string& fig) {
    return std::filesystem::path(fig).replace_extension(".png").filename().string();
  };
  if (!time_plot.empty()) md << "![time against error](" << drawn(time_plot) << ")\n\n";
  if (!pass_plot.empty()) md << "![passes against depth](" << drawn(pass_plot) << ")\n\n";
  if (!time_plot.empty() || !pass_plot.empty()) {
    md << "(Figures drawn from their descriptions by `python3 bench/studies/plot.py";
    for (const std::string& fig : {time_plot, pass_plot})
      if (!fig.empty()) md << " " << std::filesystem::path(fig).filename().string();
    md << "`.)\n\n";
  }
  md << "|";
  for (const SweepAxis& a : r.grid) md << " " << a.key << " |";
  md << " ms | passes | frames | specular images (culled / predicted) |";
  if (compared) md << " RMSE | PSNR | off | pareto |";
  md << "\n|";
  for (size_t i = 0; i < r.grid.size() + 4 + (compared ? 4 : 0); ++i) md << " --- |";
  md << "\n";
  for (const SweepRow& row : r.rows) {
    md << "|";
    for (const std::string& v : row.values) md << " " << v << " |";
    md << " " << number(row.ms_median, 4) << " | " << row.passes << " | " << row.frames << " | " << row.specular_images
       << " (" << row.specular_culled << " / " << row.specular_predicted << ") |";
    if (compared)
      md << " " << number(row.error.rmse, 4) << " | "
         << (std::isfinite(row.error.psnr) ? number(row.error.psnr, 4) : "inf") << " | "
         << number(100.0 * row.error.over_share, 3) << "% | " << (row.pareto ? "yes" : "") << " |";
    md << "\n";
  }
  if (compared && r.reference_ms > 0.0) {
    // Section 7's claim (5-50 times the speed of a comparable ray-traced image): the reference's
    // time over onyx's for the most accurate combination.
    const SweepRow* best = nullptr;
    for (const SweepRow& row : r.rows)
      if (!best || row.error.rmse < best->error.rmse) best = &row;
    md << "\nSpeed against the reference (" << number(r.reference_ms, 4) << " ms): the most accurate combination ("
       << label_of(r.grid, best->values) << ", RMSE " << number(best->error.rmse, 4) << ") takes "
       << number(best->ms_median, 4) << " ms: the reference takes " << number(r.reference_ms / best->ms_median, 3)
       << " times as long.\n";
  }
  const std::string report = stem + ".md";
  write_text_file(out, report, md.str());
  written.push_back(report);
  return written;
}

std::vector<std::string> sweep_warnings(const SweepOptions& opt, const SweepResult& r) {
  std::vector<std::string> out;
  for (const std::string& k : r.reference_keys)
    out.push_back("--grid " + k +
                  " changes the reference too: onyx reference reads it (it says what the scene is), and every row is "
                  "measured against the reference of the base settings (" +
                  base_value(opt, k) + "); sweep it with a reference of its own per value (--reference)");
  return out;
}

std::vector<std::string> write_sweep_outputs(const SweepOptions& opt, const SweepResult& r) {
  OutputFiles out;
  std::vector<std::string> written = write_sweep_outputs(out, opt, r);
  out.commit();
  return written;
}

}  // namespace onyx
