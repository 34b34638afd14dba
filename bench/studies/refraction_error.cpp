// onyx_refraction_error: the pixel error of the specular-image technique's refraction (section
// 3.2: tangent-law or Snell viewpoint x no, 4x4 or image correction) against exact Snell
// refraction traced on the CPU (bench/studies/refraction_error_lib.hpp), on glTF scenes and on a slab
// swept through incidence angles.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/studies/figure.hpp"
#include "bench/studies/refraction_error_lib.hpp"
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

constexpr const char* kName = "onyx_refraction_error";

constexpr const char* kUsage = R"(usage: onyx_refraction_error [SCENE ...] [options]

Measures, in pixels, how far the specular-image technique's refracted images (section 3.2) put
what a pixel sees from where exact Snell refraction puts it. For each SCENE (a .gltf/.glb file
or a bundled scene name; default: frosted) and each combination of refraction.viewpoint
{tangent, snell} x refraction.correction {none, 4x4, image}: the exact ray through every pixel
centre is traced on the CPU (refracted by Snell's law through refractive faces, reflected by
mirrors, partial surfaces and total internal reflection) through up to --depth specular faces to
the point P it ends on; the technique's level through the same faces
(specular_child_view) shows P at p' (specular_window); the pixel's error is |p' - centre|.
Reported over the pixels whose exact path crosses a refractive face: the count, mean, RMS,
median, 95th percentile and max error. Counted apart, not measured: mode mismatches (the
technique takes a face as wholly reflective where the exact ray refracts, or the reverse), faces
the technique draws no image of from that level (not drawn), points behind the virtual eye.
Counted among the measured: "other path", pixels where the technique's own ray through the pixel,
level by level, does not follow the exact path's faces (the misfit of the dissertation's figure
3.8: the deeper image shows only where its face is seen in the approximate image). The 4x4
correction uses the image correction's 2D map (only its depths differ, all zero: no
Z-buffering), so its geometric error is the image correction's. Translucency (shear, fog) is not
part of the geometry and is ignored.

Then an angle sweep of one plate of glass (ior 1.5, 2 x 1 m) 2 m from the camera (40 degree
field of view), its view axis at 0..80 degrees to the normal: a slab 0.02 m and one 0.5 m thick
(front and back faces, no side faces, an opaque plane 1 m behind), measured over the pixels seen
in through the front and out through the back; and a block (glass without end, the opaque plane
0.5 m inside it), one refraction. RMS error and other-path share of tangent/snell x none/image.

options:
  --width N         image width in pixels (default 512)
  --height N        image height in pixels (default 512)
  --depth N         the technique's recursion depth, reflection.depth, 1..8 (default 2: in and
                    out of a slab)
  --json FILE       write the results as JSON
  --md FILE         write the tables as markdown
  --map-dir DIR     write a PNG heat map of the per-pixel error for each scene and combination,
                    a pixel per pixel (DIR/SCENE_VIEWPOINT_CORRECTION.png; log colour scale
                    0.1..100 px; dark grey: no refractive face, dark blue: the exact ray
                    leaves the scene, magenta: mode mismatch, cyan: no image drawn, tinted
                    green: the technique shows another path here), and per scene the figure
                    description DIR/SCENE_maps.json (the six maps titled, with the colour
                    scale and the colours' legend), created if missing
  --plot-dir DIR    write the figure descriptions DIR/refraction_rms.json (RMS per
                    combination, a panel per scene), DIR/refraction_sweep.json (RMS against
                    the angle) and DIR/refraction_sweep_other_path.json (other-path share
                    against the angle), created if missing
  --sweep-size N    the sweep's image size, N x N pixels (default 256)
  --no-sweep        skip the angle sweep
  -h, --help        print this text

`python3 bench/studies/plot.py FIG.json ...` draws figure descriptions as FIG.svg and FIG.png.
Without --json and --md the markdown goes to standard output. Every file is written whole (a
regular file beside it, then renamed over it; a FIFO or device directly). Progress goes to stderr.

exit status: 0 done, 1 a scene or file could not be read or written, 2 usage error,
3 internal error.
)";

struct Options {
  std::vector<std::string> scenes;
  int width = 512, height = 512, depth = 2, sweep_size = 256;
  bool sweep = true;
  std::string json_path, md_path, map_dir, plot_dir;
};

Options parse(int argc, char** argv) {
  Options o;
  const int max_dim = HardwareConfig::kMaxDimension;
  for (cli::ArgReader a(kName, argc, argv); a.next();) {
    if (a.is_help()) {
      std::cout << kUsage;
      std::exit(0);
    } else if (a.is("--width")) o.width = a.int_value(1, max_dim);
    else if (a.is("--height")) o.height = a.int_value(1, max_dim);
    else if (a.is("--depth")) o.depth = a.int_value(1, kMaxSpecularDepth);
    else if (a.is("--sweep-size")) o.sweep_size = a.int_value(1, max_dim);
    else if (a.is("--no-sweep")) o.sweep = false;
    else if (a.is("--json")) o.json_path = a.value();
    else if (a.is("--md")) o.md_path = a.value();
    else if (a.is("--map-dir")) o.map_dir = a.value();
    else if (a.is("--plot-dir")) o.plot_dir = a.value();
    else if (a.positional()) o.scenes.push_back(a.arg());
    else a.unknown();
  }
  if (o.scenes.empty()) o.scenes = {"frosted"};
  return o;
}

std::string fmt(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// A file name part from a scene argument: its stem, [A-Za-z0-9_-] kept.
std::string file_part(const std::string& s) {
  std::string stem = std::filesystem::path(s).stem().string(), out;
  for (char c : stem) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return out.empty() ? "scene" : out;
}

json stats_json(const ErrorStats& s) {
  if (s.count == 0)
    return {{"count", 0},           {"mean_px", nullptr}, {"rms_px", nullptr},
            {"median_px", nullptr}, {"p95_px", nullptr},  {"max_px", nullptr}};
  return {{"count", s.count},      {"mean_px", s.mean}, {"rms_px", s.rms},
          {"median_px", s.median}, {"p95_px", s.p95},   {"max_px", s.max}};
}

json combination_json(const CombinationError& c) {
  json j{{"viewpoint", to_string(c.combination.viewpoint)},
         {"correction", to_string(c.combination.correction)},
         {"label", c.combination.label()}};
  j.update(stats_json(c.stats));
  j["measured"] = c.stats.count;
  j["mode_mismatches"] = c.mode_mismatches;
  j["not_drawn"] = c.not_drawn;
  j["behind_eye"] = c.behind_eye;
  j["other_path"] = c.other_path;
  return j;
}

struct SceneRun {
  std::string arg, path;
  size_t faces = 0, refractive_faces = 0;
  RefractionError error;
};

// ---- pictures ----------------------------------------------------------------------------------

using Rgb = std::array<uint8_t, 3>;

// The heat map's colour stops: log10 from 0.1 px (dark) to 100 px (bright), an inferno-like ramp.
const Rgb kHeatStops[] = {{0, 0, 4}, {87, 16, 110}, {188, 55, 84}, {249, 142, 9}, {252, 255, 164}};

Rgb heat(double e) {
  const double t = std::clamp((std::log10(std::max(e, 1e-6)) + 1.0) / 3.0, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  Rgb c;
  for (int k = 0; k < 3; ++k)
    c[k] = static_cast<uint8_t>(std::lround(kHeatStops[i][k] + (kHeatStops[i + 1][k] - kHeatStops[i][k]) * f));
  return c;
}

Rgb class_colour(PixelClass c) {
  switch (c) {
    case PixelClass::ModeMismatch: return {255, 0, 255};
    case PixelClass::NotDrawn: return {0, 200, 200};
    case PixelClass::BehindEye: return {255, 255, 255};
    case PixelClass::ToBackground: return {25, 25, 90};
    case PixelClass::Excluded: return {110, 110, 110};
    case PixelClass::OtherPath: return {0, 170, 0};
    default: return {60, 60, 60};
  }
}

const char* class_label(PixelClass c) {
  switch (c) {
    case PixelClass::None: return "no refractive face";
    case PixelClass::ToBackground: return "out of the scene";
    case PixelClass::Excluded: return "not on the measured path";
    case PixelClass::ModeMismatch: return "mode mismatch";
    case PixelClass::NotDrawn: return "no image drawn";
    case PixelClass::BehindEye: return "behind the virtual eye";
    case PixelClass::OtherPath: return "another path (error tinted green)";
    default: return "measured";
  }
}

Rgb other_path_tint(const Rgb& h) {  // the error's colour, half green
  return {static_cast<uint8_t>(h[0] / 2), static_cast<uint8_t>(h[1] / 2 + 90), static_cast<uint8_t>(h[2] / 2)};
}

// The map: a pixel per pixel, no text (the figure of SCENE_maps.json titles it).
void write_map(const std::string& path, const RefractionError& r, const CombinationError& c) {
  ColorImage img;
  img.width = r.width;
  img.height = r.height;
  img.rgba8.assign(static_cast<size_t>(r.width) * static_cast<size_t>(r.height) * 4, 255);
  for (size_t p = 0; p < c.cls.size(); ++p) {  // both rows bottom to top
    Rgb col = class_colour(c.cls[p]);
    if (c.cls[p] == PixelClass::Measured) col = heat(c.error[p]);
    if (c.cls[p] == PixelClass::OtherPath) col = other_path_tint(heat(c.error[p]));
    for (int k = 0; k < 3; ++k) img.rgba8[4 * p + static_cast<size_t>(k)] = col[k];
  }
  write_color_image(path, img);
}

// The figure of one scene's maps: a panel per combination (viewpoint rows, correction columns),
// the colour scale and the flat colours that occur.
void write_maps_figure(const std::string& path, const std::string& scene, const RefractionError& r,
                       const std::vector<std::string>& maps) {
  Figure fig;
  fig.title = "Refraction error per pixel: " + scene + " " + std::to_string(r.width) + "x" + std::to_string(r.height) +
              ", reflection.depth " + std::to_string(r.depth) + " (viewpoint+correction)";
  fig.source = std::string(kName) + " " + scene + " --map-dir";
  fig.columns = 3;
  bool seen[8] = {};
  for (size_t i = 0; i < r.combinations.size(); ++i) {
    const CombinationError& c = r.combinations[i];
    PlotPanel p;
    p.kind = PlotPanel::Kind::Image;
    p.image = std::filesystem::path(maps[i]).filename().string();
    p.title = c.combination.label() + "\nRMS " + (c.stats.count ? fmt(c.stats.rms, 3) + " px" : std::string("-"));
    fig.panels.push_back(p);
    for (PixelClass k : c.cls) seen[static_cast<size_t>(k)] = true;
  }
  fig.colorbar =
      FigureColorbar{"error (px)", 0.1, 100.0, true, std::vector<Rgb>(std::begin(kHeatStops), std::end(kHeatStops))};
  for (PixelClass k : {PixelClass::None, PixelClass::ToBackground, PixelClass::Excluded, PixelClass::ModeMismatch,
                       PixelClass::NotDrawn, PixelClass::BehindEye, PixelClass::OtherPath})
    if (seen[static_cast<size_t>(k)])
      fig.swatches.push_back(
          {class_label(k), k == PixelClass::OtherPath ? other_path_tint(heat(1.0)) : class_colour(k)});
  write_figure_json(path, fig);
}

// RMS per combination: a panel per scene, bars grouped by viewpoint, a bar per correction.
void write_rms_bars(const std::string& path, const std::vector<SceneRun>& runs) {
  const RefractionCorrection corrections[3] = {RefractionCorrection::None, RefractionCorrection::Homography4x4,
                                               RefractionCorrection::Image};
  const char* names[3] = {"no correction", "4x4 (zero Z)", "image (3x3)"};
  std::vector<PlotPanel> panels;
  for (const SceneRun& run : runs) {
    const RefractionError& r = run.error;
    PlotPanel p;
    p.kind = PlotPanel::Kind::Bars;
    p.title = run.arg + " " + std::to_string(r.width) + "x" + std::to_string(r.height);
    p.x_label = "viewpoint (" +
                fmt(100.0 * static_cast<double>(r.through_refractive) / static_cast<double>(r.pixels), 1) +
                "% of the pixels through glass)";
    p.y_label = "RMS error (px)";
    p.categories = {"tangent law", "Snell"};
    p.value_labels = true;
    for (int k = 0; k < 3; ++k) {
      PlotBarSeries s{names[k], {NAN, NAN}};
      for (const CombinationError& c : r.combinations)
        if (c.combination.correction == corrections[k] && c.stats.count > 0)
          s.values[c.combination.viewpoint == RefractionViewpoint::Tangent ? 0 : 1] = c.stats.rms;
      p.series.push_back(s);
    }
    std::vector<double> all;
    for (const PlotBarSeries& s : p.series) all.insert(all.end(), s.values.begin(), s.values.end());
    p.log_y = spans_decades(all);
    panels.push_back(p);
  }
  write_figure_json(path, "RMS error of the refraction approximations (exact Snell reference)", panels,
                    std::string(kName) + " --plot-dir");
}

const std::vector<RefractionCombination> kSweepCombinations{{RefractionViewpoint::Tangent, RefractionCorrection::None},
                                                            {RefractionViewpoint::Tangent, RefractionCorrection::Image},
                                                            {RefractionViewpoint::Snell, RefractionCorrection::None},
                                                            {RefractionViewpoint::Snell, RefractionCorrection::Image}};

// The sweep against the angle: a panel per configuration, a curve per combination; `other`: the
// share of measured pixels where the technique shows another path, else the RMS error.
void write_sweep_plot(const std::string& path, const SlabSweep& sw, const std::vector<SlabSweepPoint>& pts, int size,
                      bool other) {
  std::vector<PlotPanel> panels;
  for (size_t k = 0; k < sw.configs.size(); ++k) {
    PlotPanel p;
    p.title = sw.configs[k].label;
    p.x_label = "view axis incidence (degrees)";
    p.y_label = other ? "% other path" : "RMS error (px)";
    for (size_t i = 0; i < kSweepCombinations.size(); ++i) {
      PlotCurve c{kSweepCombinations[i].label(), {}, {}, true, "", {}};
      for (const SlabSweepPoint& q : pts) {
        if (q.config != k) continue;
        const CombinationError& e = q.error.combinations[i];
        if (e.stats.count == 0) continue;  // every pixel a mode mismatch: no point
        c.x.push_back(q.angle_degrees);
        c.y.push_back(other ? 100.0 * static_cast<double>(e.other_path) / static_cast<double>(e.stats.count)
                            : e.stats.rms);
      }
      p.curves.push_back(c);
    }
    panels.push_back(p);
  }
  for (PlotPanel& p : panels) {  // log where a panel's values span decades
    p.log_y = spans_decades(p.curves);
    if (!p.log_y) p.y_min = 0.0;
  }
  const std::string title = std::string(other ? "Other-path share" : "Refraction RMS error") +
                            " against incidence, ior " + fmt(sw.ior, 1) + ", " + std::to_string(size) + "x" +
                            std::to_string(size);
  write_figure_json(path, title, panels, std::string(kName) + " --plot-dir");
}

// ---- text --------------------------------------------------------------------------------------

std::string scene_markdown(const SceneRun& run) {
  const RefractionError& r = run.error;
  std::ostringstream md;
  md << "\n## " << run.arg << "\n\n"
     << r.width << "x" << r.height << ", reflection.depth " << r.depth << "; " << run.faces << " specular faces ("
     << run.refractive_faces << " refractive). " << r.through_refractive << " of " << r.pixels << " pixels ("
     << fmt(100.0 * static_cast<double>(r.through_refractive) / static_cast<double>(r.pixels), 2)
     << "%) are seen through a refractive face";
  if (r.to_background) md << "; " << r.to_background << " of them leave the scene (no point to measure)";
  md << ".\n\n| viewpoint | correction | measured px | mean px | RMS px | median px | p95 px | max px | mode "
        "mismatches | "
        "not drawn | behind eye | other path |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const CombinationError& c : r.combinations) {
    const ErrorStats& s = c.stats;
    auto v = [&](double x) { return s.count ? fmt(x, 3) : std::string("-"); };
    md << "| " << to_string(c.combination.viewpoint) << " | " << to_string(c.combination.correction) << " | " << s.count
       << " | " << v(s.mean) << " | " << v(s.rms) << " | " << v(s.median) << " | " << v(s.p95) << " | " << v(s.max)
       << " | " << c.mode_mismatches << " | " << c.not_drawn << " | " << c.behind_eye << " | " << c.other_path
       << " |\n";
  }
  if (r.reflection_only.count)
    md << "\nCheck: " << r.reflection_only.count
       << " pixels seen through mirrors and partial surfaces only (exact reflections in the technique): max error "
       << fmt(r.reflection_only.max, 6) << " px.\n";
  return md.str();
}

std::string sweep_markdown(const SlabSweep& sw, const std::vector<SlabSweepPoint>& pts, int size) {
  std::ostringstream md;
  md << "\n## Angle sweep: one plate of glass\n\n"
     << "Glass of ior " << fmt(sw.ior, 2) << ", " << fmt(2 * sw.half_width, 1) << " x " << fmt(2 * sw.half_height, 1)
     << " m, " << fmt(sw.distance, 1) << " m from the camera (" << fmt(sw.fov_degrees, 0)
     << " degree vertical field of view, " << size << "x" << size
     << "), its view axis at the angle to the plate's normal. A slab has a front and a back face (no side faces) and "
        "an "
        "opaque plane "
     << fmt(sw.background, 1)
     << " m behind it, parallel; measured over the pixels seen in through the front and out through the back. A block "
        "is glass without end below the front face with the opaque plane inside it; measured over the pixels seen "
        "through the front. Cells: RMS error in pixels / share of those pixels where the technique's image shows "
        "another path (figure 3.8's misfit); \"TIR\": every pixel a mode mismatch (the technique takes the back face "
        "as wholly reflective), nothing measured (the plots leave the point out); \"+n TIR\": n mode mismatches "
        "besides.\n";
  for (size_t k = 0; k < sw.configs.size(); ++k) {
    md << "\n### " << sw.configs[k].label << "\n\n| angle | pixels |";
    for (const RefractionCombination& c : kSweepCombinations) md << " " << c.label() << " |";
    md << "\n|---:|---:|";
    for (size_t i = 0; i < kSweepCombinations.size(); ++i) md << "---:|";
    md << "\n";
    for (const SlabSweepPoint& q : pts) {
      if (q.config != k) continue;
      const CombinationError& c0 = q.error.combinations[0];
      md << "| " << fmt(q.angle_degrees, 0) << " | "
         << (c0.stats.count + c0.mode_mismatches + c0.not_drawn + c0.behind_eye) << " |";
      for (const CombinationError& c : q.error.combinations) {
        if (c.stats.count)
          md << " " << fmt(c.stats.rms, 3) << " / "
             << fmt(100.0 * static_cast<double>(c.other_path) / static_cast<double>(c.stats.count), 1) << "%";
        else md << " TIR";
        if (c.mode_mismatches && c.stats.count) md << " +" << c.mode_mismatches << " TIR";
        md << " |";
      }
      md << "\n";
    }
  }
  return md.str();
}

json sweep_json(const SlabSweep& sw, const std::vector<SlabSweepPoint>& pts, int size) {
  json configs = json::array();
  for (const SlabSweep::Config& c : sw.configs)
    configs.push_back({{"label", c.label},
                       {"thickness_m", c.thickness},
                       {"kind", c.back_face ? "slab" : "block"},
                       {"path", slab_path(c)}});
  json j{{"ior", sw.ior},
         {"plate_width_m", 2 * sw.half_width},
         {"plate_height_m", 2 * sw.half_height},
         {"camera_distance_m", sw.distance},
         {"slab_background_behind_m", sw.background},
         {"fov_degrees", sw.fov_degrees},
         {"width", size},
         {"height", size},
         {"configs", configs},
         {"angles_degrees", sw.angles_degrees},
         {"measured_over",
          "pixels whose exact path is the configuration's path (slab: in through the front face, out "
          "through the back; block: through the front face), refracted at each face"}};
  json points = json::array();
  for (const SlabSweepPoint& q : pts) {
    json p{{"config", sw.configs[q.config].label},
           {"angle_degrees", q.angle_degrees},
           {"pixels_on_path", q.error.through_refractive - q.error.excluded - q.error.to_background}};
    json combos = json::array();
    for (const CombinationError& c : q.error.combinations) combos.push_back(combination_json(c));
    p["combinations"] = combos;
    points.push_back(p);
  }
  j["points"] = points;
  return j;
}

void check_parent_dir(const std::string& file) {
  if (file.empty()) return;
  const std::filesystem::path parent = std::filesystem::path(file).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw Error("cannot write '" + file + "': no directory '" + parent.string() + "'");
}

int run(const Options& o) {
  // Everything that can fail on input before any measuring or writing.
  check_parent_dir(o.json_path);
  check_parent_dir(o.md_path);
  std::vector<SceneRun> runs;
  std::vector<Scene> scenes;
  for (const std::string& s : o.scenes) {
    SceneRun r;
    r.arg = s;
    r.path = resolve_scene(s);
    scenes.push_back(load_gltf(r.path));
    runs.push_back(std::move(r));
  }
  MeasureOptions mo;
  mo.depth = o.depth;
  mo.keep_maps = !o.map_dir.empty();
  for (size_t i = 0; i < runs.size(); ++i) {
    const RefractionSetup setup = refraction_setup(scenes[i], runs[i].arg, o.width, o.height);
    runs[i].faces = setup.specular.faces.size();
    for (const SpecularFace& f : setup.specular.faces)
      runs[i].refractive_faces += f.kind == SpecularFaceKind::Refractive;
    if (runs[i].refractive_faces == 0)
      std::cerr << kName << ": warning: " << runs[i].arg << " has no refractive faces: nothing to measure\n";
    runs[i].error = measure_refraction_error(setup, all_refraction_combinations(), mo);
    for (const CombinationError& c : runs[i].error.combinations)
      std::cerr << kName << ": " << runs[i].arg << " " << c.combination.label() << ": " << c.stats.count
                << " px measured, rms " << fmt(c.stats.rms, 3) << " max " << fmt(c.stats.max, 3) << " px, "
                << c.mode_mismatches << " mode mismatches\n";
  }
  const SlabSweep sweep;
  std::vector<SlabSweepPoint> points;
  if (o.sweep) {
    points = slab_sweep(sweep, kSweepCombinations, o.sweep_size, o.sweep_size);
    std::cerr << kName << ": angle sweep: " << points.size() << " points\n";
  }

  // Output.
  json out{{"tool", kName},
           {"width", o.width},
           {"height", o.height},
           {"depth", o.depth},
           {"definitions",
            {{"error_px",
              "|specular_window(level through the exact path's faces, P) - pixel centre|, P the point the "
              "exact Snell ray through the pixel centre ends on"},
             {"measured",
              "pixels whose exact path crosses a refractive face and ends on a surface, minus mode "
              "mismatches, not drawn and behind eye"},
             {"median_px", "the middle value (mean of the two middle ones for an even count)"},
             {"p95_px", "nearest rank: the ceil(0.95 n)-th smallest"},
             {"mode_mismatches",
              "the technique takes a face of the path as wholly reflective where the exact ray "
              "refracts, or the reverse"},
             {"not_drawn", "the technique spawns no image through a face of the path from that level's eye"},
             {"behind_eye", "P maps behind the level's virtual eye"},
             {"other_path",
              "of the measured pixels, those where the technique's own ray through the pixel, level by "
              "level, does not follow the exact path's faces to a surface (the misfit of figure 3.8); "
              "their error is in the statistics"},
             {"4x4", "the same 2D map as image, with zero depth (no Z-buffering): its failure is not geometric"}}}};
  std::ostringstream md;
  md << "# Refraction error: the technique's approximations against exact Snell refraction\n\n"
     << "Error in pixels between where the technique's refracted image shows a point and where the exact ray through "
        "the pixel centre sees it (bench/studies/refraction_error_lib.hpp). The 4x4 correction has the image "
        "correction's 2D "
        "map: the same geometry, with every depth 0, so that its failure (no Z-buffering inside the image, no fog) "
        "is not a geometric error and does not show here.\n";
  json jscenes = json::array();
  for (const SceneRun& r : runs) {
    json j{{"scene", r.arg},
           {"path", r.path},
           {"specular_faces", r.faces},
           {"refractive_faces", r.refractive_faces},
           {"pixels", r.error.pixels},
           {"through_refractive", r.error.through_refractive},
           {"through_refractive_share",
            static_cast<double>(r.error.through_refractive) / static_cast<double>(r.error.pixels)},
           {"to_background", r.error.to_background},
           {"reflection_only", stats_json(r.error.reflection_only)}};
    json combos = json::array();
    for (const CombinationError& c : r.error.combinations) {
      json cj = combination_json(c);
      if (!o.map_dir.empty())
        cj["map"] = (std::filesystem::path(o.map_dir) /
                     (file_part(r.arg) + "_" + std::string(to_string(c.combination.viewpoint)) + "_" +
                      std::string(to_string(c.combination.correction)) + ".png"))
                        .string();
      combos.push_back(cj);
    }
    j["combinations"] = combos;
    jscenes.push_back(j);
    md << scene_markdown(r);
  }
  out["scenes"] = jscenes;
  if (o.sweep) {
    out["angle_sweep"] = sweep_json(sweep, points, o.sweep_size);
    md << sweep_markdown(sweep, points, o.sweep_size);
  }
  if (!o.map_dir.empty()) {
    std::filesystem::create_directories(o.map_dir);
    for (size_t s = 0; s < runs.size(); ++s) {
      std::vector<std::string> maps;
      for (size_t i = 0; i < runs[s].error.combinations.size(); ++i) {
        const CombinationError& c = runs[s].error.combinations[i];
        const std::string path = jscenes[s]["combinations"][i]["map"];
        write_map(path, runs[s].error, c);
        maps.push_back(path);
      }
      write_maps_figure((std::filesystem::path(o.map_dir) / (file_part(runs[s].arg) + "_maps.json")).string(),
                        runs[s].arg, runs[s].error, maps);
    }
    std::cerr << kName << ": wrote the error maps and their figures (SCENE_maps.json) to " << o.map_dir << "\n";
  }
  if (!o.plot_dir.empty()) {
    std::filesystem::create_directories(o.plot_dir);
    const std::filesystem::path d(o.plot_dir);
    write_rms_bars((d / "refraction_rms.json").string(), runs);
    if (o.sweep) {
      write_sweep_plot((d / "refraction_sweep.json").string(), sweep, points, o.sweep_size, false);
      write_sweep_plot((d / "refraction_sweep_other_path.json").string(), sweep, points, o.sweep_size, true);
    }
    std::cerr << kName << ": wrote the figure descriptions to " << o.plot_dir
              << " (draw them: python3 bench/studies/plot.py " << (d / "refraction_*.json").string() << ")\n";
  }
  if (!o.json_path.empty()) write_json_file(o.json_path, out);
  if (!o.md_path.empty()) write_text_file(o.md_path, md.str());
  if (o.json_path.empty() && o.md_path.empty()) std::cout << md.str();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const onyx::Error& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << kName << ": internal error: " << e.what() << "\n";
    return 3;
  }
}
