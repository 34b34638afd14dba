// onyx_stability: numerical stability at the extremes (issue 9, part 5; docs/stability.md). Runs
// the sweeps of bench/studies/stability_lib.hpp and writes their CSVs, figure descriptions (bench/studies/figure.hpp,
// drawn by bench/studies/plot.py), the pixels of their pictures and a Markdown summary.
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "bench/studies/figure.hpp"
#include "bench/studies/stability_lib.hpp"
#include "io/cli.hpp"
#include "io/image_io.hpp"
#include "io/stats_json.hpp"
#include "pipeline/api.hpp"
#include "techniques/specular.hpp"

namespace {

using namespace onyx;

constexpr const char* kName = "onyx_stability";

constexpr const char* kUsage = R"(usage: onyx_stability SWEEP [--out DIR]

Numerical stability of the pipeline at the extremes (docs/stability.md). SWEEP is one of
  depth       near/far ratio 1e-1 .. 1e-7 at fixed16, fixed24, fixed32 and float32 depth: the
              smallest separation of two parallel planes the Z test orders, against the
              analytic resolution; a picture of z-fighting
  subpixel    sub-pixel bits 4..8: the largest edge shift snapping causes, sliver coverage
  offset      geometry and camera 1e3 .. 1e7 units from the origin: edge and depth jitter
  grazing     a plane at 0 .. 89.99 degrees: coverage, depth slope, depth-EQUAL redraws
  refraction  refraction out of glass approaching the critical angle (tangent law, Snell)
  stencil     what each stencil budget allows: recursion depth, shadow complexity
  accum       the mean of 1 .. 1024 images in int16 and float32 accumulation
  equal       depth-EQUAL redraws of long thin quads, aspect 1:10 .. 1:10000
  all         every sweep
For each sweep DIR/SWEEP.csv, DIR/SWEEP.md and its figures as descriptions DIR/SWEEP_*.json
(pictures: their pixels, unlabelled, in DIR/SWEEP_*_pixels.png beside them); DIR/summary.md
holds the Markdown of the sweeps run, with their run times. The Markdown shows the figures as
DIR/SWEEP_*.png: `python3 bench/studies/plot.py DIR/*.json` draws them (.png and .svg).
Progress goes to stderr.

options:
  --out DIR   output directory (default out/stability), created if missing
  -h, --help  print this text

exit status: 0 done, 1 a file could not be written, 2 usage error, 3 internal error.
)";

[[noreturn]] void usage_error(const std::string& msg) { cli::usage_error(kName, msg); }

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
std::string g3(double v) { return std::isinf(v) ? "unresolved" : fmt("%.3g", v); }
std::string f2(double v) { return fmt("%.2f", v); }
std::string pct(double v) { return fmt("%.2f%%", 100.0 * v); }
std::string share(double v) { return v < 0.0 ? "-" : pct(v); }

const DepthFormat kFormats[] = {DepthFormat::Fixed16, DepthFormat::Fixed24, DepthFormat::Fixed32, DepthFormat::Float32};

std::string source(const std::string& sweep) { return std::string(kName) + " " + sweep; }

// group: curves of one group share a colour (a measurement and its bound).
PlotCurve curve(const std::string& label, const std::string& group = "") {
  PlotCurve c;
  c.label = label;
  c.group = group;
  return c;
}

PlotPanel curves_panel(const std::string& x_label, const std::string& y_label, std::vector<PlotCurve> curves) {
  PlotPanel p;
  p.x_label = x_label;
  p.y_label = y_label;
  p.curves = std::move(curves);
  return p;
}

std::array<uint8_t, 3> rgb(double r, double g, double b) {
  auto c = [](double v) { return static_cast<uint8_t>(std::lround(255.0 * v)); };
  return {c(r), c(g), c(b)};
}

// A picture figure: the images' pixels in a grid as DIR/NAME_pixels.png (no text), and
// DIR/NAME.json with a panel per image (its cell cropped, its label the title).
void write_pictures(const std::string& dir, const std::string& name, const std::string& title,
                    const std::vector<ColorImage>& images, const std::vector<std::string>& labels, int columns,
                    const std::vector<FigureSwatch>& swatches, const std::string& sweep) {
  const Montage m = montage(images, columns);
  const std::string pixels = name + "_pixels.png";
  write_color_image(dir + "/" + pixels, m.image);
  Figure fig;
  fig.title = title;
  fig.columns = columns;
  fig.source = source(sweep);
  fig.swatches = swatches;
  for (size_t k = 0; k < images.size(); ++k) {
    PlotPanel p;
    p.kind = PlotPanel::Kind::Image;
    p.image = pixels;
    p.crop = m.cells[k];
    p.title = k < labels.size() ? labels[k] : "";
    fig.panels.push_back(p);
  }
  write_figure_json(dir + "/" + name + ".json", fig);
}

struct Sweep {
  std::string name;
  std::function<std::string(const std::string& dir)> run;  // returns the Markdown
};

// ---- 1. depth --------------------------------------------------------------------------------

std::string sweep_depth(const std::string& dir) {
  const DepthResolutionOptions opt;
  const std::vector<double> ratios{1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7};
  std::ostringstream csv, md;
  csv << "format,ratio,near,far,distance,spread,format_bound,clip_bound,position_bound,bound,resolved,half\n";
  md << "| format | near/far | near | one step, exact | one step, float clip | float spacing | bound | resolved | half "
        "ordered | resolved / bound |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  std::vector<PlotCurve> measured, analytic;
  for (size_t k = 0; k < 4; ++k) {
    const DepthFormat f = kFormats[k];
    const std::string fname(to_string(f));
    PlotCurve m = curve(fname, fname), a = curve(fname + " bound", fname);
    for (double r : ratios) {
      std::cerr << "  depth " << to_string(f) << " ratio " << r << "\n";
      const DepthResolution d = measure_depth_resolution(f, r, opt);
      csv << to_string(f) << ',' << r << ',' << d.near << ',' << d.far << ',' << d.distance << ',' << d.spread << ','
          << d.format_bound << ',' << d.clip_bound << ',' << d.position_bound << ',' << d.bound() << ',' << d.resolved
          << ',' << d.half << '\n';
      md << "| " << to_string(f) << " | " << g3(r) << " | " << g3(d.near) << " | " << g3(d.format_bound) << " | "
         << g3(d.clip_bound) << " | " << g3(d.position_bound) << " | " << g3(d.bound()) << " | " << g3(d.resolved)
         << " | " << g3(d.half) << " | "
         << (std::isinf(d.resolved) || std::isinf(d.bound()) ? "-" : f2(d.resolved / d.bound())) << " |\n";
      if (!std::isinf(d.resolved)) {
        m.x.push_back(r);
        m.y.push_back(d.resolved);
      }
      if (!std::isinf(d.bound())) {
        a.x.push_back(r);
        a.y.push_back(d.bound());
      }
    }
    measured.push_back(m);
    analytic.push_back(a);
  }
  // Reversed Z: float32 with depth_range(1, 0), where the float's fine steps are at the far end.
  PlotCurve rev_curve = curve("float32, reversed Z");
  {
    DepthResolutionOptions rev = opt;
    rev.reversed = true;
    for (double r : ratios) {
      std::cerr << "  depth float32 reversed ratio " << r << "\n";
      const DepthResolution d = measure_depth_resolution(DepthFormat::Float32, r, rev);
      if (!std::isinf(d.resolved)) {
        rev_curve.x.push_back(r);
        rev_curve.y.push_back(d.resolved);
      }
      csv << "float32-reversed," << r << ',' << d.near << ',' << d.far << ',' << d.distance << ',' << d.spread << ','
          << d.format_bound << ',' << d.clip_bound << ',' << d.position_bound << ',' << d.bound() << ',' << d.resolved
          << ',' << d.half << '\n';
      md << "| float32, depth_range(1, 0) | " << g3(r) << " | " << g3(d.near) << " | " << g3(d.format_bound) << " | "
         << g3(d.clip_bound) << " | " << g3(d.position_bound) << " | " << g3(d.bound()) << " | " << g3(d.resolved)
         << " | " << g3(d.half) << " | "
         << (std::isinf(d.resolved) || std::isinf(d.bound()) ? "-" : f2(d.resolved / d.bound())) << " |\n";
    }
  }
  std::vector<PlotCurve> all;
  for (size_t k = 0; k < 4; ++k) {
    all.push_back(measured[k]);
    all.push_back(analytic[k]);
  }
  all.push_back(rev_curve);
  {
    PlotPanel p = curves_panel("near/far", "smallest separation ordered (eye-distance units)", all);
    p.log_x = p.log_y = true;
    write_figure_json(dir + "/depth_resolution.json", "Smallest separation the Z test orders at 500 of far 1000", {p},
                      source("depth"));
  }
  // Z-fighting: a floor and a plane 1 cm above it, eye height 1.
  std::vector<ColorImage> imgs;
  std::vector<std::string> labels;
  for (DepthFormat f : kFormats)
    for (double r : {1e-3, 1e-5, 1e-7}) {
      imgs.push_back(render_zfight(f, r, 1000.0, 0.01, 160, 80));
      labels.push_back(std::string(to_string(f)) + ", near/far " + g3(r));
    }
  write_pictures(dir, "depth_zfight", "A plane 1 cm above a floor, eye height 1, far 1000", imgs, labels, 3,
                 {{"the plane (drawn last, nearer)", rgb(0.1, 0.7, 0.25)},
                  {"the floor showing through", rgb(0.85, 0.1, 0.1)},
                  {"the sky (clear colour)", rgb(0.62, 0.75, 0.9)}},
                 "depth");
  write_text_file(dir + "/depth.csv", csv.str());
  std::ostringstream out;
  out << "## 1. depth: near/far ratio\n\nfar = " << opt.far << ", front planes from eye distance " << opt.distance
      << " (the probes spread over one step of the format), separations on a grid of 2^(1/" << opt.steps_per_octave
      << "); every column in eye-distance units.\n\n"
      << md.str() << "\n![resolution](depth_resolution.png)\n\n![z-fighting](depth_zfight.png)\n";
  return out.str();
}

// ---- 2. subpixel -----------------------------------------------------------------------------

std::string sweep_subpixel(const std::string& dir) {
  const SubpixelOptions opt;
  std::ostringstream csv, md;
  csv << "bits,vertex_bound,edge_bound,max_shift,max_shift_axis,changed,covered";
  for (double w : opt.sliver_widths) csv << ",coverage_mean_w" << w << ",coverage_max_w" << w;
  csv << '\n';
  md << "| S | 2^-S px | vertex bound | edge bound | largest shift | shift / 2^-S | axis-aligned shift (Chebyshev) | "
        "pixels changed |";
  for (double w : opt.sliver_widths) md << " sliver " << w << " px: mean, max error |";
  md << "\n|";
  for (size_t i = 0; i < 8 + opt.sliver_widths.size(); ++i) md << " --- |";
  md << '\n';
  PlotCurve shift = curve("largest shift", "any"), bound = curve("bound sqrt(2)/2", "any"),
            axis = curve("axis-aligned shift (Chebyshev)", "axis"), abound = curve("axis-aligned bound 1/2", "axis");
  for (int s = 4; s <= 8; ++s) {
    std::cerr << "  subpixel " << s << "\n";
    const SubpixelResult r = measure_subpixel(s, opt);
    const double unit = std::ldexp(1.0, -s);
    csv << s << ',' << r.vertex_bound << ',' << r.edge_bound << ',' << r.max_shift << ',' << r.max_shift_axis << ','
        << r.changed << ',' << r.covered;
    md << "| " << s << " | " << g3(unit) << " | " << g3(r.vertex_bound) << " | " << g3(r.edge_bound) << " | "
       << g3(r.max_shift) << " | " << f2(r.max_shift / unit) << " | " << g3(r.max_shift_axis) << " | "
       << pct(static_cast<double>(r.changed) / static_cast<double>(std::max<uint64_t>(r.covered, 1))) << " |";
    for (size_t i = 0; i < r.widths.size(); ++i) {
      csv << ',' << r.coverage_mean[i] << ',' << r.coverage_max[i];
      md << ' ' << pct(r.coverage_mean[i]) << ", " << pct(r.coverage_max[i]) << " |";
    }
    csv << '\n';
    md << '\n';
    shift.x.push_back(s);
    shift.y.push_back(r.max_shift / unit);
    axis.x.push_back(s);
    axis.y.push_back(r.max_shift_axis / unit);
    bound.x.push_back(s);
    bound.y.push_back(r.edge_bound / unit);
    abound.x.push_back(s);
    abound.y.push_back(r.vertex_bound / unit);
  }
  {
    PlotPanel p = curves_panel("subpixel bits S", "edge shift (subpixels)", {shift, bound, axis, abound});
    p.y_min = 0.0;
    write_figure_json(dir + "/subpixel_shift.json", "Edge shift from snapping, in subpixel units", {p},
                      source("subpixel"));
  }
  write_pictures(dir, "subpixel_fan", "Slivers 0.3 px wide in a fan, 48 x 48 px zoomed 4 x",
                 {render_subpixel_fan(4, 48, 4), render_subpixel_fan(8, 48, 4)}, {"S = 4", "S = 8"}, 2,
                 {{"covered by both", {255, 255, 255}},
                  {"only by the snapped slivers", {255, 40, 40}},
                  {"only by the exact ones", {60, 120, 255}},
                  {"by neither", {0, 0, 0}}},
                 "subpixel");
  write_text_file(dir + "/subpixel.csv", csv.str());
  std::ostringstream out;
  out << "## 2. subpixel: snapping bits\n\n"
      << opt.size << " x " << opt.size << " window, " << opt.triangles << " random triangles and " << opt.triangles
      << " axis-aligned rectangles, " << opt.slivers << " slivers " << opt.sliver_length
      << " px long per width (vertices on a 2^-16 grid, window = object coordinates).\n\n"
      << md.str() << "\n![shift](subpixel_shift.png)\n\n![fan](subpixel_fan.png)\n\n"
      << "Fan: white covered by both, red only by the snapped slivers, blue only by the exact ones.\n";
  return out.str();
}

// ---- 3. offset -------------------------------------------------------------------------------

std::string sweep_offset(const std::string& dir) {
  const OffsetOptions opt;
  const std::vector<double> offsets{1e3, 3e3, 1e4, 3e4, 1e5, 3e5, 1e6, 3e6, 1e7};
  std::ostringstream csv, md;
  csv << "offset,ulp,nearest,predicted_px,bound_px,object_pixels,changed,max_edge_shift_px,max_depth,max_depth_"
         "distance,broken\n";
  md << "| offset | ulp(offset) | 1 ulp at the nearest depth, px | bound px | pixels changed | largest edge shift px | "
        "shift / 1 ulp | depth change (window) | depth change (units) | broken |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  PlotCurve meas = curve("largest edge shift"), pred = curve("bound");
  for (double off : offsets) {
    std::cerr << "  offset " << off << "\n";
    const OffsetResult r = measure_offset(off, opt);
    const double ulp =
        r.predicted_px * r.nearest / (0.5 * opt.height / std::tan(opt.fov_degrees * 3.14159265358979 / 360.0));
    csv << off << ',' << ulp << ',' << r.nearest << ',' << r.predicted_px << ',' << r.bound() << ',' << r.object_pixels
        << ',' << r.changed << ',' << r.max_edge_shift << ',' << r.max_depth << ',' << r.max_depth_distance << ','
        << r.broken() << '\n';
    md << "| " << g3(off) << " | " << g3(ulp) << " | " << g3(r.predicted_px) << " | " << g3(r.bound()) << " | "
       << pct(static_cast<double>(r.changed) / static_cast<double>(r.object_pixels)) << " | " << g3(r.max_edge_shift)
       << " | " << (r.predicted_px > 0 ? f2(r.max_edge_shift / r.predicted_px) : "-") << " | " << g3(r.max_depth)
       << " | " << g3(r.max_depth_distance) << " | " << (r.broken() ? "yes" : "no") << " |\n";
    if (r.max_edge_shift > 0) {
      meas.x.push_back(off);
      meas.y.push_back(r.max_edge_shift);
    }
    pred.x.push_back(off);
    pred.y.push_back(r.bound());
  }
  {
    PlotPanel p = curves_panel("offset from the origin (units)", "edge shift (px)", {meas, pred});
    p.log_x = p.log_y = true;
    write_figure_json(dir + "/offset_shift.json", "Edge jitter against the distance from the origin", {p},
                      source("offset"));
  }
  std::vector<ColorImage> imgs;
  std::vector<std::string> labels;
  for (double off : {0.0, 1e5, 1e6, 3e6, 1e7}) {
    imgs.push_back(render_offset(off, opt));
    labels.push_back(off == 0 ? "at the origin" : "offset " + g3(off));
  }
  write_pictures(dir, "offset_images", "A unit cube on a floor, moved away from the origin", imgs, labels, 5, {},
                 "offset");
  write_text_file(dir + "/offset.csv", csv.str());
  std::ostringstream out;
  out << "## 3. offset: far from the origin\n\nA unit cube on a floor, the camera " << opt.camera_distance
      << " units away, " << opt.width << " x " << opt.height << ", fov " << opt.fov_degrees
      << "; everything moved by offset x (1, 1, 1) (float positions, look_at in float), against the same at the "
         "origin.\n\n"
      << md.str() << "\n![shift](offset_shift.png)\n\n![images](offset_images.png)\n";
  return out.str();
}

// ---- 4. grazing ------------------------------------------------------------------------------

std::string sweep_grazing(const std::string& dir) {
  const std::vector<double> angles{0, 30, 60, 75, 80, 85, 88, 89, 89.5, 89.8, 89.9, 89.95, 89.99};
  std::ostringstream csv, md;
  csv << "format,angle,covered,exact,grid_twice,grid_holes,slope,slope_steps,max_depth_diff,depth_bound,same,rotated,"
         "other_diagonal,grid\n";
  md << "| format | angle | pixels | exact pixels | grid hit twice | grid holes | depth slope (window per px) | in "
        "steps | diagonals' depth difference | bound | EQUAL same | rotated | other diagonal | 8x8 grid |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  std::vector<PlotCurve> curves;
  for (DepthFormat f : {DepthFormat::Fixed16, DepthFormat::Fixed24, DepthFormat::Float32}) {
    GrazingOptions opt;
    opt.format = f;
    const std::string fname(to_string(f));
    PlotCurve diag = curve(fname + " other diagonal", fname), grid = curve(fname + " 8x8 grid", fname);
    for (double a : angles) {
      std::cerr << "  grazing " << to_string(f) << " " << a << "\n";
      const GrazingResult r = measure_grazing(a, opt);
      csv << to_string(f) << ',' << a << ',' << r.covered << ',' << r.exact << ',' << r.grid_twice << ','
          << r.grid_holes << ',' << r.slope << ',' << r.slope_steps << ',' << r.max_depth_diff << ',' << r.depth_bound
          << ',' << r.same << ',' << r.rotated << ',' << r.other_diagonal << ',' << r.grid << '\n';
      md << "| " << to_string(f) << " | " << a << " | " << r.covered << " | " << r.exact << " | " << r.grid_twice
         << " | " << r.grid_holes << " | " << g3(r.slope) << " | " << g3(r.slope_steps) << " | " << g3(r.max_depth_diff)
         << " | " << g3(r.depth_bound) << " | " << share(r.same) << " | " << share(r.rotated) << " | "
         << share(r.other_diagonal) << " | " << share(r.grid) << " |\n";
      if (r.covered == 0) continue;
      const double x = 90.0 - a;
      diag.x.push_back(x);
      diag.y.push_back(100.0 * r.other_diagonal);
      grid.x.push_back(x);
      grid.y.push_back(100.0 * r.grid);
    }
    if (f != DepthFormat::Float32) {  // float32 measures as fixed24 (its ulp at depth near 1 is 2^-24)
      curves.push_back(diag);
      curves.push_back(grid);
    }
  }
  {
    PlotPanel p = curves_panel("90 - angle (degrees from edge-on)", "% of the pixels matched", curves);
    p.log_x = p.reverse_x = true;
    p.y_min = 0.0;
    write_figure_json(dir + "/grazing_equal.json", "Depth EQUAL after another tessellation", {p}, source("grazing"));
  }
  write_text_file(dir + "/grazing.csv", csv.str());
  std::ostringstream out;
  const GrazingOptions opt;
  out << "## 4. grazing: a plane seen edge-on\n\nA " << 2 * opt.half_size << " square plane " << opt.distance
      << " from the camera (fov 30, " << opt.size << " x " << opt.size
      << "), at an angle to its normal. The first pass "
      << "draws it as two triangles with LESS; the EQUAL pass redraws it.\n\n"
      << md.str() << "\n![equal](grazing_equal.png)\n";
  return out.str();
}

// ---- 5. refraction ---------------------------------------------------------------------------

std::string sweep_refraction(const std::string& dir) {
  const CriticalOptions opt;
  std::cerr << "  refraction\n";
  const std::vector<CriticalPoint> pts = measure_critical(opt);
  std::ostringstream csv, md;
  csv << "angle,critical,offset,through";
  for (const auto& c : pts[0].combos)
    csv << ',' << c.label << "_measured," << c.label << "_rms_px," << c.label << "_max_px," << c.label
        << "_mismatch_share";
  csv << '\n';
  md << "| angle | from critical | pixels through the face |";
  for (const auto& c : pts[0].combos) md << ' ' << c.label << " RMS px | max px | mode mismatch |";
  md << "\n| --- | --- | --- |";
  for (size_t i = 0; i < pts[0].combos.size(); ++i) md << " --- | --- | --- |";
  md << '\n';
  std::vector<PlotCurve> rms, mis;
  for (size_t i = 0; i < pts[0].combos.size(); ++i) {
    rms.push_back(curve(pts[0].combos[i].label));
    mis.push_back(curve(pts[0].combos[i].label));
  }
  for (const CriticalPoint& p : pts) {
    csv << p.angle << ',' << p.critical << ',' << p.angle - p.critical << ',' << p.through;
    md << "| " << f2(p.angle) << " | " << f2(p.angle - p.critical) << " | " << p.through << " |";
    for (size_t i = 0; i < p.combos.size(); ++i) {
      const auto& c = p.combos[i];
      csv << ',' << c.measured << ',' << c.rms << ',' << c.max << ',' << c.mismatch_share;
      md << ' ' << g3(c.rms) << " | " << g3(c.max) << " | " << pct(c.mismatch_share) << " |";
      if (c.measured > 0 && p.angle < p.critical) {  // beyond it the image is a mirror's: exact
        rms[i].x.push_back(p.angle - p.critical);
        rms[i].y.push_back(c.rms);
      }
      mis[i].x.push_back(p.angle - p.critical);
      mis[i].y.push_back(100.0 * c.mismatch_share);
    }
    csv << '\n';
    md << '\n';
  }
  {
    PlotPanel a = curves_panel("angle - critical angle (degrees)", "RMS error (px)", rms);
    a.title = "RMS error below the critical angle";
    a.log_y = true;
    PlotPanel b = curves_panel("angle - critical angle (degrees)", "% of the pixels", mis);
    b.title = "mode mismatch";
    b.y_min = 0.0;
    write_figure_json(dir + "/refraction_critical.json", "Looking out of glass towards the critical angle", {a, b},
                      source("refraction"));
  }
  write_text_file(dir + "/refraction.csv", csv.str());
  std::ostringstream out;
  out << "## 5. refraction: the critical angle\n\nThe camera in glass (ior " << opt.glass_ior
      << ") looking out through a plane face at air 0.5 behind it (slab_setup's block with index 1/" << opt.glass_ior
      << ", a ceiling behind the camera for the totally reflected rays), " << opt.size << " x " << opt.size << ", fov "
      << opt.fov_degrees << "; critical angle " << f2(pts[0].critical) << " degrees.\n\n"
      << md.str() << "\n![critical](refraction_critical.png)\n";
  return out.str();
}

// ---- 6. stencil ------------------------------------------------------------------------------

std::string sweep_stencil(const std::string& dir) {
  std::ostringstream csv, md;
  csv << "bits,specular_depth,shad_zero,shad_min,shadowed_depth,shadow_complexity,accepted_specular_depth,accepted_"
         "shadowed_depth,accepted_complexity,deepest_level_drawn\n";
  md << "| stencil bits | depth alone | SHAD_ZERO | SHAD_MIN | depth with shadows | shadow complexity | accepted: "
        "depth alone | with shadows | complexity | deepest level drawn |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (int bits = 1; bits <= 16; ++bits) {
    const StencilBudget b = stencil_budget(bits);
    StencilCheck c;
    const bool checked = bits <= 8;
    if (checked) {
      std::cerr << "  stencil " << bits << "\n";
      c = check_stencil_budget(bits, std::min(8, b.shadow_complexity + 1));
    }
    csv << bits << ',' << b.specular_depth << ',' << b.shad_zero << ',' << b.shad_min << ',' << b.shadowed_depth << ','
        << b.shadow_complexity;
    md << "| " << bits << " | " << b.specular_depth << " | " << b.shad_zero << " | " << b.shad_min << " | "
       << b.shadowed_depth << " | " << b.shadow_complexity << " |";
    if (checked) {
      csv << ',' << c.specular_depth << ',' << c.shadowed_depth << ',' << c.shadow_complexity << ','
          << c.deepest_level_drawn;
      md << ' ' << c.specular_depth << " | " << c.shadowed_depth << " | " << c.shadow_complexity
         << (c.shadow_complexity == 8 ? "+" : "") << " | " << (c.deepest_level_drawn ? "yes" : "no") << " |";
    } else {
      csv << ",,,,";
      md << " | | | |";
    }
    csv << '\n';
    md << '\n';
  }
  write_text_file(dir + "/stencil.csv", csv.str());
  std::ostringstream out;
  out << "## 6. stencil: recursion depth against stencil bits\n\nAnalytic budget (techniques/specular.hpp, "
         "shadow_volumes.hpp) "
         "and what render_specular / render_shadowed accept (bits 1..8; complexity tried up to 8, one past the budget)."
         " Depth is capped at kMaxSpecularDepth = "
      << kMaxSpecularDepth << ".\n\n"
      << md.str();
  return out.str();
}

// ---- 7. accum --------------------------------------------------------------------------------

std::string sweep_accum(const std::string& dir) {
  const std::vector<int> ns{1, 2, 3, 4, 8, 10, 16, 32, 64, 100, 128, 129, 200, 256, 512, 1000, 1024};
  std::ostringstream csv, md;
  csv << "format,pattern,samples,max_value_error,value_bound,max_return_error,pixels,misrounded,lost\n";
  md << "| format | pattern | N | value error (levels) | bound | returned error (levels) | pixels misrounded | "
        "non-zero means lost |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  std::vector<PlotCurve> curves;
  for (AccumFormat f : {AccumFormat::Int16, AccumFormat::Float32})
    for (AccumPattern p : {AccumPattern::Constant, AccumPattern::Ramp}) {
      const std::string pname(to_string(p));
      const std::string fname(to_string(f));
      PlotCurve c = curve(fname + " " + pname, fname);
      for (int n : ns) {
        const AccumResult r = measure_accum(f, p, n);
        csv << to_string(f) << ',' << pname << ',' << n << ',' << r.max_value_error << ',' << r.value_bound << ','
            << r.max_return_error << ',' << r.pixels << ',' << r.misrounded << ',' << r.lost << '\n';
        md << "| " << to_string(f) << " | " << pname << " | " << n << " | " << g3(r.max_value_error) << " | "
           << g3(r.value_bound) << " | " << g3(r.max_return_error) << " | " << r.misrounded << " | " << r.lost
           << " |\n";
        c.x.push_back(n);
        c.y.push_back(r.max_value_error);
      }
      curves.push_back(c);
    }
  PlotCurve b = curve("int16 bound", "int16");
  for (int n : ns) {
    b.x.push_back(n);
    b.y.push_back(255.0 * n * 0.5 / 32767.0);
  }
  curves.insert(curves.begin() + 2, b);  // beside the int16 curves
  {
    PlotPanel p = curves_panel("N images", "largest error of the mean (8-bit levels)", curves);
    p.log_x = p.log_y = true;
    write_figure_json(dir + "/accum_error.json", "Accumulated mean of N images: the error in 8-bit levels", {p},
                      source("accum"));
  }
  // A picture: the returned constant ramp's error per level (columns) for each N (rows), int16;
  // a pixel per level and N (the figure's panel stretches it).
  const std::vector<int> rows{1, 16, 64, 128, 129, 256, 512, 1024};
  ColorImage pic;
  pic.width = 256;
  pic.height = static_cast<int>(rows.size());
  pic.rgba8.assign(static_cast<size_t>(pic.width) * static_cast<size_t>(pic.height) * 4, 255);
  PlotPanel levels;
  levels.kind = PlotPanel::Kind::Image;
  levels.image = "accum_levels_pixels.png";
  levels.aspect_auto = true;
  levels.x_label = "level of the constant images";
  levels.y_label = "N images";
  for (int lv : {0, 64, 128, 192, 255}) levels.x_ticks.emplace_back(lv, std::to_string(lv));
  for (size_t j = 0; j < rows.size(); ++j) {
    HardwareConfig hw = stability_hw(256, 1);
    hw.accum_format = AccumFormat::Int16;
    Context ctx(hw);
    ColorImage img;
    img.width = 256;
    img.height = 1;
    img.rgba8.assign(256 * 4, 255);
    for (int x = 0; x < 256; ++x)
      for (int ch = 0; ch < 3; ++ch)
        img.rgba8[4 * static_cast<size_t>(x) + static_cast<size_t>(ch)] = static_cast<uint8_t>(x);
    ctx.clear(kClearAccum);
    for (int i = 0; i < rows[j]; ++i) {
      ctx.draw_pixels(img);
      ctx.accumulate(AccumOp::Accumulate, 1.0f / static_cast<float>(rows[j]));
    }
    ctx.accumulate(AccumOp::Return, 1.0f);
    const ColorImage out = ctx.read_color(0);
    levels.y_ticks.emplace_back(static_cast<double>(j), std::to_string(rows[j]));
    const size_t row = rows.size() - 1 - j;  // the first N on top (rows bottom to top)
    for (int x = 0; x < 256; ++x) {
      const int got = out.rgba8[4 * static_cast<size_t>(x)], e = got - x;
      uint8_t c[3] = {235, 235, 235};
      if (x > 0 && got == 0) c[0] = 0, c[1] = 0, c[2] = 0;
      else if (e > 0) c[0] = 255, c[1] = static_cast<uint8_t>(std::max(0, 200 - 50 * e)), c[2] = c[1];
      else if (e < 0) c[2] = 255, c[0] = static_cast<uint8_t>(std::max(0, 200 + 50 * e)), c[1] = c[0];
      uint8_t* d = &pic.rgba8[4 * (row * 256 + static_cast<size_t>(x))];
      d[0] = c[0], d[1] = c[1], d[2] = c[2];
    }
  }
  write_color_image(dir + "/accum_levels_pixels.png", pic);
  {
    Figure fig;
    fig.title = "int16 accumulation: the mean of N constant images returned, per level";
    fig.panels = {levels};
    fig.source = source("accum");
    fig.swatches = {{"exact", {235, 235, 235}},
                    {"too high (1 level; darker: more)", {255, 150, 150}},
                    {"too low (1 level; darker: more)", {150, 150, 255}},
                    {"lost (returned 0)", {0, 0, 0}}};
    write_figure_json(dir + "/accum_levels.json", fig);
  }

  write_text_file(dir + "/accum.csv", csv.str());
  std::ostringstream out;
  out << "## 7. accum: the mean of N images\n\nRGBA8 images drawn with draw_pixels, ACCUMULATE(1/N) each, read back "
         "(value) and RETURN(1) (returned). constant: every image the ramp 0..255 (each pixel one level); ramp: image "
         "i "
         "holds (x + 97 i) mod 256. Errors against the exact mean in 8-bit levels; misrounded: returned more than 1/2 "
         "level from the mean.\n\n"
      << md.str() << "\n![error](accum_error.png)\n\n![levels](accum_levels.png)\n\n"
      << "Levels picture (int16, constant images): columns are the levels 0..255, a row per N; red returned too "
         "high, blue too low (darker: more levels), black lost (returned 0).\n";
  return out.str();
}

// ---- 8. equal --------------------------------------------------------------------------------

std::string sweep_equal(const std::string& dir) {
  const std::vector<double> aspects{1.0, 3e-1, 1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4};
  std::ostringstream csv, md;
  csv << "format,aspect,written,same,rotated,other_diagonal,max_depth_diff,depth_bound\n";
  md << "| format | aspect | pixels written | EQUAL same | rotated | other diagonal | depth difference (window) | "
        "bound |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  std::vector<PlotCurve> curves;
  for (DepthFormat f : kFormats) {
    EqualOptions opt;
    opt.format = f;
    PlotCurve c = curve(std::string(to_string(f)));
    for (double a : aspects) {
      std::cerr << "  equal " << to_string(f) << " " << a << "\n";
      const EqualResult r = measure_equal(a, opt);
      csv << to_string(f) << ',' << a << ',' << r.written << ',' << r.same << ',' << r.rotated << ','
          << r.other_diagonal << ',' << r.max_depth_diff << ',' << r.depth_bound << '\n';
      md << "| " << to_string(f) << " | 1:" << std::lround(1.0 / a) << " | " << r.written << " | " << pct(r.same)
         << " | " << pct(r.rotated) << " | " << pct(r.other_diagonal) << " | " << g3(r.max_depth_diff) << " | "
         << g3(r.depth_bound) << " |\n";
      c.x.push_back(1.0 / a);
      c.y.push_back(100.0 * r.other_diagonal);
    }
    curves.push_back(c);
  }
  {
    PlotPanel p = curves_panel("length / width", "% of the pixels matched", curves);
    p.log_x = true;
    p.y_min = 0.0;
    write_figure_json(dir + "/equal_tessellation.json", "Depth EQUAL after the other diagonal", {p}, source("equal"));
  }
  write_text_file(dir + "/equal.csv", csv.str());
  const EqualOptions opt;
  std::ostringstream out;
  out << "## 8. equal: depth-EQUAL multipass on long thin quads\n\n"
      << opt.quads << " rectangles " << opt.length << " px long per aspect in a " << opt.size << " x " << opt.size
      << " window (window = object coordinates), depth "
      << "gradient " << g3(opt.gradient) << " per pixel in a random direction; first pass diagonal 0-2 with LESS, then "
      << "EQUAL with the same triangles, each rotated (a b c -> b c a), and the other diagonal 1-3.\n\n"
      << md.str() << "\n![tessellation](equal_tessellation.png)\n";
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::string which, dir = "out/stability";
  for (cli::ArgReader a(kName, argc, argv); a.next();) {
    if (a.is_help()) {
      std::cout << kUsage;
      return 0;
    } else if (a.is("--out")) dir = a.value();
    else if (a.positional() && which.empty()) which = a.arg();
    else a.unknown();
  }
  const std::vector<Sweep> sweeps{{"depth", sweep_depth},           {"subpixel", sweep_subpixel},
                                  {"offset", sweep_offset},         {"grazing", sweep_grazing},
                                  {"refraction", sweep_refraction}, {"stencil", sweep_stencil},
                                  {"accum", sweep_accum},           {"equal", sweep_equal}};
  if (which.empty()) usage_error("name a sweep (or all)");
  bool known = which == "all";
  for (const Sweep& s : sweeps) known = known || s.name == which;
  if (!known) usage_error("unknown sweep '" + which + "'");
  try {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw Error("cannot create the output directory " + dir + ": " + ec.message());
    std::ostringstream summary, times;
    summary << "# onyx_stability " << which << "\n\n";
    times << "| sweep | seconds |\n| --- | --- |\n";
    std::ostringstream body;
    for (const Sweep& s : sweeps) {
      if (which != "all" && which != s.name) continue;
      std::cerr << kName << ": " << s.name << "\n";
      const auto t0 = std::chrono::steady_clock::now();
      const std::string md = s.run(dir);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::cerr << kName << ": " << s.name << " done in " << fmt("%.1f", secs) << " s\n";
      write_text_file(dir + "/" + s.name + ".md", md);
      body << md << "\n";
      times << "| " << s.name << " | " << fmt("%.1f", secs) << " |\n";
    }
    summary << times.str() << "\n" << body.str();
    write_text_file(dir + "/summary.md", summary.str());
  } catch (const Error& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << kName << ": internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
