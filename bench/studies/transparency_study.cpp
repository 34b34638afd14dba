// onyx_study: the sorted-transparency methods of techniques/transparency.hpp side by side on
// glTF scenes (passes, layers, time, memory, full-screen operations, error against the exact
// reference), and the error against the number of peeling iterations (section 3.3.2, figures
// 3.10/3.11: front to back looks right early, back to front has holes until the last layer).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bench/studies/figure.hpp"
#include "io/cli.hpp"
#include "io/image_io.hpp"
#include "io/stats_json.hpp"
#include "pipeline/api.hpp"
#include "scenes/bundled.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/scene_render.hpp"

namespace {

using namespace onyx;
using nlohmann::json;

constexpr const char* kUsage = R"(usage: onyx_study [SCENE ...] [options]

Renders each SCENE (a .gltf/.glb file or a bundled scene name; default: glass-stack clip-probe)
with every sorted-transparency method (btf2 btf1 ftb-dz ftb-tz ftb-copy dual-peel wboit
reference) and reports per method: passes (total and by kind), iterations, layers, the median
time of render_scene + read_color over --repeat runs, memory per pixel (the buffers the method's
Context allocated, each at its configured format's size: colour rgba8 4 / rgba32f 16 bytes,
depth 2/3/4 bytes by format, stencil ceil(bits/8), accumulation int16 8 / float32 16), Z
clears, depth copies, draw_pixels operations, and the error against the reference method
rendered with the same hardware configuration: max and RMS difference over RGB in 8-bit LSB
(RGBA32F images quantized to 8 bits first) and the pixels off by more than 1 LSB. A method
that cannot run (not built in this version, missing hardware) is reported as an error row and
the study goes on.

Then the error against the number of iterations for one scene (--study): btf2 and ftb-tz with
transparency.max_iterations = 1..L (L = the scene's depth complexity + 1), and the exact
composite of only the nearest k layers (what an ideal front-to-back peel stopped after k has).

options:
  --width N            image width (default 512)
  --height N           image height (default 512)
  --hw KEY=VALUE       hardware configuration over the study's default (repeatable; see
                       onyx --help). Default: depth_buffers=4 color_buffers=4
                       color_format=rgba8 accum_format=float32 stencil_bits=8; dual-peel and
                       wboit (float-only) always run with color_format=rgba32f. Each row
                       records the configuration it used.
  --set [SCENE:]KEY=VALUE
                       render setting (repeatable; see onyx --help), for every scene or, with
                       SCENE: (a scene argument as given), for that scene only. clip-probe has
                       transparent geometry only with --set clip-probe:clip.mode=transparent
                       (where render_scene supports it); transparency.method and
                       transparency.max_iterations are set by the study (max_iterations 255
                       for the table).
  --repeat N           timed runs per method, the median reported (default 5)
  --study SCENE|none   the scene of the error-versus-iterations study (default glass-stack)
  --json FILE          write every row and the study as JSON
  --markdown FILE      write the table (and the study's numbers) as markdown
  --plot FIG.json      write the study's figure description, its numbers included (under
                       "data"); `python3 bench/studies/plot.py FIG.json` draws it as FIG.svg
                       and FIG.png. FIG.png or FIG.svg name that picture: FIG.json is written.
  -h, --help           print this text

exit status: 0 done (error rows included), 1 a scene or file could not be read or written,
2 usage error, 3 internal error. Progress goes to stderr, one line per row.
)";

[[noreturn]] void usage_error(const std::string& msg) { cli::usage_error("onyx_study", msg); }

struct Options {
  std::vector<std::string> scenes;
  std::vector<std::pair<std::string, std::string>> hw_sets;
  struct Setting {
    std::string scene, key, value;
  };  // scene empty: every scene
  std::vector<Setting> settings;
  int repeat = 5;
  std::string study = "glass-stack";
  std::string json_path, markdown_path, plot_path;
};

Options parse(int argc, char** argv) {
  Options o;
  o.hw_sets = {{"depth_buffers", "4"},
               {"color_buffers", "4"},
               {"color_format", "rgba8"},
               {"accum_format", "float32"},
               {"stencil_bits", "8"}};
  constexpr int kMaxDim = HardwareConfig::kMaxDimension;
  for (cli::ArgReader a("onyx_study", argc, argv, 1, {"--hw", "--set"}); a.next();) {
    if (a.is_help()) {
      std::cout << kUsage;
      std::exit(0);
    } else if (a.is("--width")) o.hw_sets.emplace_back("width", std::to_string(a.int_value(1, kMaxDim)));
    else if (a.is("--height")) o.hw_sets.emplace_back("height", std::to_string(a.int_value(1, kMaxDim)));
    else if (a.is("--hw")) o.hw_sets.push_back(a.key_value());
    else if (a.is("--set")) {
      auto [k, v] = a.key_value();
      std::string scene;
      if (const auto colon = k.find(':'); colon != std::string::npos) {
        scene = k.substr(0, colon);
        k = k.substr(colon + 1);
        if (scene.empty() || k.empty())
          usage_error("--set expects [SCENE:]KEY=VALUE, got '" + std::string(argv[a.index()]) + "'");
      }
      if (k == "transparency.method" || k == "transparency.max_iterations")
        usage_error("--set " + k + " is chosen by the study");
      o.settings.push_back({scene, k, v});
    } else if (a.is("--repeat")) o.repeat = a.int_value(1, 1000);
    else if (a.is("--study")) o.study = a.value();
    else if (a.is("--json")) o.json_path = a.value();
    else if (a.is("--markdown")) o.markdown_path = a.value();
    else if (a.is("--plot")) {
      try {
        o.plot_path = figure_path_for(a.arg(), a.value());
      } catch (const Error& e) {
        usage_error(e.what());
      }
    } else if (a.positional()) o.scenes.push_back(a.arg());
    else a.unknown();
  }
  if (o.scenes.empty()) o.scenes = {"glass-stack", "clip-probe"};
  return o;
}

bool float_only(TransparencyMethod m) { return m == TransparencyMethod::DualPeel || m == TransparencyMethod::Wboit; }

int depth_bytes(DepthFormat f) { return (depth_bits(f) + 7) / 8; }
int color_bytes(ColorFormat f) { return f == ColorFormat::RGBA8 ? 4 : 16; }
int accum_bytes(AccumFormat f) { return f == AccumFormat::Int16 ? 8 : f == AccumFormat::Float32 ? 16 : 0; }

// Bytes per pixel of the buffers this Context allocated, by kind.
json memory_json(const Context& ctx) {
  const HardwareConfig& hw = ctx.config();
  int color = 0, depth = 0, stencil = 0, accum = 0, nc = 0, nd = 0;
  for (int i = 0; i < hw.color_buffers; ++i)
    if (ctx.has_color_buffer(i)) color += color_bytes(hw.color_format), ++nc;
  for (int i = 0; i < hw.depth_buffers; ++i)
    if (ctx.has_depth_buffer(i)) depth += depth_bytes(hw.depth_format), ++nd;
  if (ctx.has_stencil_buffer()) stencil = (hw.stencil_bits + 7) / 8;
  if (ctx.has_accum_buffer()) accum = accum_bytes(hw.accum_format);
  return {{"total", color + depth + stencil + accum},
          {"color", color},
          {"color_buffers", nc},
          {"depth", depth},
          {"depth_buffers", nd},
          {"stencil", stencil},
          {"accum", accum}};
}

struct ImageError {
  int max_lsb = 0;
  double rms_lsb = 0.0;
  uint64_t pixels_over_1 = 0;
  uint64_t pixels = 0;
  json to_json() const {
    return {{"max_lsb", max_lsb},
            {"rms_lsb", rms_lsb},
            {"pixels_over_1_lsb", pixels_over_1},
            {"fraction_over_1_lsb", pixels ? static_cast<double>(pixels_over_1) / static_cast<double>(pixels) : 0.0}};
  }
};

// RGB of both images at 8 bits (RGBA32F quantized as a PNG would be).
ImageError compare(const ColorImage& a, const ColorImage& b) {
  if (a.width != b.width || a.height != b.height) throw Error("internal: images of different sizes compared");
  const std::vector<uint8_t> x = to_rgba8_top_down(a), y = to_rgba8_top_down(b);
  ImageError e;
  e.pixels = static_cast<uint64_t>(a.width) * static_cast<uint64_t>(a.height);
  double sq = 0.0;
  for (size_t p = 0; p < e.pixels; ++p) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(int(x[4 * p + c]) - int(y[4 * p + c]));
      worst = std::max(worst, d);
      sq += double(d) * d;
    }
    e.max_lsb = std::max(e.max_lsb, worst);
    if (worst > 1) ++e.pixels_over_1;
  }
  e.rms_lsb = e.pixels ? std::sqrt(sq / (3.0 * static_cast<double>(e.pixels))) : 0.0;
  return e;
}

struct Render {
  ColorImage image;
  FrameStats stats;
  SceneRenderResult result;
  json memory;
  std::vector<double> ms;
};

Render render(const HardwareConfig& hw, const Scene& scene, RenderSettings s, TransparencyMethod m, int max_iterations,
              int repeat) {
  s.method = m;
  s.method_set = true;
  s.max_iterations = max_iterations;
  Render r;
  for (int i = 0; i < repeat; ++i) {
    Context ctx(hw);
    const auto t0 = std::chrono::steady_clock::now();
    SceneRenderResult sr = render_scene(ctx, scene, s);
    ColorImage img = ctx.read_color(0);
    r.ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (i == 0) {
      r.image = std::move(img);
      r.stats = ctx.stats();
      r.result = sr;
      r.memory = memory_json(ctx);
    }
  }
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string short_config(const HardwareConfig& hw) { return std::string(to_string(hw.color_format)); }

std::string fmt(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string kinds_text(const json& passes) {
  std::string s;
  for (const auto& [k, v] : passes.items()) {
    if (k == "total") continue;
    if (!s.empty()) s += ", ";
    s += k + " " + std::to_string(v.get<int>());
  }
  return s;
}

// The settings of one scene; an empty name checks every setting (scene-scoped ones included).
RenderSettings make_settings(const Options& o, const std::string& scene) {
  RenderSettings s;
  for (const auto& x : o.settings)
    if (scene.empty() || x.scene.empty() || x.scene == scene) apply_setting(s, x.key, x.value);
  return s;
}

json settings_json(const Options& o, const std::string& scene) {
  json j = json::object();
  for (const auto& x : o.settings)
    if (x.scene.empty() || x.scene == scene) j[x.key] = x.value;
  return j;
}

HardwareConfig make_config(const Options& o, bool rgba32f) {
  HardwareConfig hw;
  for (const auto& [k, v] : o.hw_sets) hw.set(k, v);
  if (rgba32f) hw.set("color_format", "rgba32f");
  hw.validate();
  return hw;
}

json table(const Options& o, std::string& markdown) {
  json rows = json::array();
  std::ostringstream md;
  md << "| scene | method | colour | passes | passes by kind | iterations | layers | ms (median of " << o.repeat
     << ") | bytes/pixel | Z clears | depth copies | draw_pixels | max LSB | RMS LSB | pixels > 1 LSB |\n"
     << "|---|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  std::map<std::string, std::string> configs;  // short name -> describe()
  std::set<std::string> no_transparency;       // scenes without blended meshes under their settings
  for (const std::string& name : o.scenes) {
    const Scene scene = load_gltf(resolve_scene(name));
    const RenderSettings settings = make_settings(o, name);
    std::map<std::string, ColorImage> reference;  // by configuration
    for (TransparencyMethod m : enum_values<TransparencyMethod>()) {
      const HardwareConfig hw = make_config(o, float_only(m));
      configs[short_config(hw)] = hw.describe();
      json row{{"scene", name},
               {"method", to_string(m)},
               {"config", short_config(hw)},
               {"hardware", hardware_json(hw)},
               {"settings", settings_json(o, name)}};
      try {
        const std::string key = hw.describe();
        if (!reference.count(key)) {
          Render ref = render(hw, scene, settings, TransparencyMethod::Reference, 255, 1);
          reference[key] = std::move(ref.image);
        }
        Render r = render(hw, scene, settings, m, 255, o.repeat);
        const ImageError err = compare(r.image, reference[key]);
        const UnitCounters& u = r.stats.total;
        row["passes"] = passes_json(r.stats);
        row["transparent_meshes"] = r.result.transparent_meshes;
        row["iterations"] = r.result.transparency.iterations;
        row["layers"] = r.result.transparency.layers;
        row["complete"] = r.result.transparency.complete;
        row["ms"] = median(r.ms);
        row["ms_runs"] = r.ms;
        row["memory_bytes_per_pixel"] = r.memory;
        row["z_clears"] = u.fullscreen_depth_clears;
        row["depth_copies"] = u.fullscreen_copy_ops;
        row["draw_pixels_ops"] = u.fullscreen_draw_pixels_ops;
        row["error"] = err.to_json();
        md << "| " << name << " | " << to_string(m) << " | " << short_config(hw) << " | " << r.stats.pass_count()
           << " | " << kinds_text(row["passes"]) << " | " << row["iterations"] << " | " << row["layers"] << " | "
           << fmt(median(r.ms), 2) << " | " << r.memory["total"] << " | " << u.fullscreen_depth_clears << " | "
           << u.fullscreen_copy_ops << " | " << u.fullscreen_draw_pixels_ops << " | " << err.max_lsb << " | "
           << fmt(err.rms_lsb, 3) << " | " << err.pixels_over_1 << " |\n";
        std::cerr << "onyx_study: " << name << " " << to_string(m) << " [" << short_config(hw)
                  << "]: " << r.stats.pass_count() << " passes, " << r.result.transparency.layers << " layers, "
                  << fmt(median(r.ms), 2) << " ms, " << r.memory["total"] << " B/px, error max " << err.max_lsb
                  << " rms " << fmt(err.rms_lsb, 3) << " LSB\n";
        if (r.result.transparent_meshes == 0) no_transparency.insert(name);
        if (r.result.transparent_meshes == 0)
          std::cerr << "onyx_study: warning: " << name << " has no blended meshes under these settings\n";
      } catch (const Error& e) {
        row["error_message"] = e.what();
        md << "| " << name << " | " << to_string(m) << " | " << short_config(hw) << " | "
           << "error: " << e.what() << " |||||||||||\n";
        std::cerr << "onyx_study: " << name << " " << to_string(m) << " [" << short_config(hw)
                  << "]: error: " << e.what() << "\n";
      }
      rows.push_back(std::move(row));
    }
  }
  for (const std::string& n : no_transparency)
    md << "\n" << n << ": no blended meshes under its settings, so every method drew the opaque image only.\n";
  md << "\nConfigurations (colour column):\n\n";
  for (const auto& [k, v] : configs) md << "- " << k << ": `" << v << "`\n";
  markdown = md.str();
  return rows;
}

// The error against the number of iterations (the plot).
json study(const Options& o, std::string& markdown) {
  const RenderSettings settings = make_settings(o, o.study);
  const HardwareConfig hw = make_config(o, false);
  const Scene scene = load_gltf(resolve_scene(o.study));
  const Render ref = render(hw, scene, settings, TransparencyMethod::Reference, 255, 1);
  ReferenceComposite rc;
  {
    Context ctx(hw);
    rc = capture_scene_reference(ctx, scene, settings);
  }
  const int L = std::min(255, rc.max_depth_complexity + 1);
  json j{
      {"scene", o.study},           {"settings", settings_json(o, o.study)},           {"hardware", hardware_json(hw)},
      {"config", short_config(hw)}, {"max_depth_complexity", rc.max_depth_complexity}, {"L", L}};
  uint64_t covered = 0;
  for (size_t p = 0; p + 1 < rc.start.size(); ++p) covered += rc.start[p + 1] > rc.start[p];
  j["pixels_with_transparency"] = covered;
  j["pixels"] = static_cast<uint64_t>(hw.width) * static_cast<uint64_t>(hw.height);
  std::ostringstream md;
  md << "\nError against the reference by iterations: " << o.study << ", " << hw.width << "x" << hw.height << " "
     << short_config(hw) << ", depth complexity " << rc.max_depth_complexity
     << " (RMS LSB / max LSB / % pixels > 1 LSB)\n\n"
     << "| k | btf2 | ftb-tz | nearest k layers (exact) |\n|---:|---|---|---|\n";
  json curves = json::object();
  std::vector<std::vector<ImageError>> errs(3);
  const std::vector<std::string> names{"btf2", "ftb-tz", "nearest-k"};
  for (int k = 1; k <= L; ++k) {
    for (int c = 0; c < 2; ++c) {
      const TransparencyMethod m = c == 0 ? TransparencyMethod::Btf2 : TransparencyMethod::FtbTz;
      try {
        const Render r = render(hw, scene, settings, m, k, 1);
        ImageError e = compare(r.image, ref.image);
        json p = e.to_json();
        p["k"] = k;
        p["iterations"] = r.result.transparency.iterations;
        p["layers"] = r.result.transparency.layers;
        curves[names[static_cast<size_t>(c)]].push_back(p);
        errs[static_cast<size_t>(c)].push_back(e);
      } catch (const Error& ex) {
        std::cerr << "onyx_study: study " << names[static_cast<size_t>(c)] << " k=" << k << ": error: " << ex.what()
                  << "\n";
        curves[names[static_cast<size_t>(c)] + "_error"] = ex.what();
      }
    }
    const ImageError e = compare(rc.width ? rc.composite(k) : ref.image, ref.image);
    json p = e.to_json();
    p["k"] = k;
    curves["nearest-k"].push_back(p);
    errs[2].push_back(e);
    md << "| " << k;
    for (int c = 0; c < 3; ++c) {
      const auto& v = errs[static_cast<size_t>(c)];
      if (v.size() == static_cast<size_t>(k)) {
        const ImageError& x = v.back();
        md << " | " << fmt(x.rms_lsb, 2) << " / " << x.max_lsb << " / "
           << fmt(100.0 * static_cast<double>(x.pixels_over_1) / static_cast<double>(x.pixels), 2) << "%";
      } else {
        md << " | error";
      }
    }
    md << " |\n";
    std::cerr << "onyx_study: study " << o.study << " k=" << k << "/" << L << ": rms btf2 "
              << (errs[0].size() == size_t(k) ? fmt(errs[0].back().rms_lsb, 2) : "error") << ", ftb-tz "
              << (errs[1].size() == size_t(k) ? fmt(errs[1].back().rms_lsb, 2) : "error") << ", nearest-k "
              << fmt(e.rms_lsb, 2) << " LSB\n";
  }
  j["curves"] = curves;
  markdown = md.str();

  if (!o.plot_path.empty()) {
    const char* labels[3] = {"btf2 (back to front)", "ftb-tz (front to back)", "exact nearest k layers"};
    PlotPanel rms, frac;
    rms.title = "RMS error";
    frac.title = "pixels off by more than 1 LSB";
    rms.x_label = frac.x_label = "iterations k (transparency.max_iterations)";
    rms.y_label = "RMS error (8-bit LSB)";
    frac.y_label = "% of pixels";
    rms.y_min = frac.y_min = 0.0;
    for (int c : {2, 0, 1}) {  // the exact curve first (underneath): ftb-tz lies on it
      PlotCurve a{labels[c], {}, {}, true, "", {}};
      PlotCurve b = a;
      for (size_t i = 0; i < errs[static_cast<size_t>(c)].size(); ++i) {
        const ImageError& e = errs[static_cast<size_t>(c)][i];
        a.x.push_back(double(i + 1));
        a.y.push_back(e.rms_lsb);
        b.x.push_back(double(i + 1));
        b.y.push_back(100.0 * static_cast<double>(e.pixels_over_1) / static_cast<double>(e.pixels));
      }
      rms.curves.push_back(a);
      frac.curves.push_back(b);
    }
    Figure fig;
    fig.title = "Error against iterations: " + o.study + " " + std::to_string(hw.width) + "x" +
                std::to_string(hw.height) + " " + short_config(hw);
    fig.panels = {rms, frac};
    fig.source = "onyx_study --study " + o.study;
    fig.data = j;
    write_figure_json(o.plot_path, fig);
    std::cerr << "onyx_study: wrote " << o.plot_path << " (draw it: python3 bench/studies/plot.py " << o.plot_path
              << ")\n";
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    try {
      make_settings(o, "");
      make_config(o, false);
    } catch (const Error& e) {
      usage_error(e.what());
    }
    std::string md_table, md_study;
    json out;
    out["repeat"] = o.repeat;
    out["rows"] = table(o, md_table);
    if (o.study != "none") out["error_vs_iterations"] = study(o, md_study);
    if (!o.json_path.empty()) write_json_file(o.json_path, out);
    if (!o.markdown_path.empty()) write_text_file(o.markdown_path, md_table + md_study);
    if (o.json_path.empty() && o.markdown_path.empty()) std::cout << md_table << md_study;
    return 0;
  } catch (const onyx::Error& e) {
    std::cerr << "onyx_study: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "onyx_study: internal error: " << e.what() << "\n";
    return 3;
  }
}
