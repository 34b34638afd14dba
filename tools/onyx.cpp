// onyx: the command line of the emulated extended pipeline.
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "bench/reference/reference.hpp"
#include "bench/studies/sweep.hpp"
#include "bench/studies/sweep_shard.hpp"
#include "io/cli.hpp"
#include "io/image_compare.hpp"
#include "io/image_io.hpp"
#include "io/image_module.hpp"
#include "io/output_file.hpp"
#include "io/stats_json.hpp"
#include "pipeline/api.hpp"
#include "scenes/bundled.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/demo.hpp"
#include "techniques/frame/frame_figures.hpp"
#include "techniques/frame/render_stats.hpp"
#include "techniques/frame/scene_render.hpp"

namespace {

using namespace onyx;

constexpr const char* kUsage = R"(usage: onyx <command> [options]

commands:
  render    render a glTF scene: onyx render [SCENE] [options], SCENE a .gltf/.glb file
            or a bundled scene name (onyx scenes); without SCENE, the built-in demo
            (opaque floor and box, three interpenetrating transparent quads composited
            back to front with the DZ buffer)
  scenes    list the bundled scenes
  settings  list the --set settings (as below): onyx settings [--markdown]; --markdown prints
            them as the tables of docs/settings.md (regenerate it with
            onyx settings --markdown > docs/settings.md)
  replay    replay a recorded trace: onyx replay FILE.trace [options]
  compare   compare two images: onyx compare A B [--map DIFF.png] [--threshold T] [--scale S]
            [--json FILE] [--signed FILE.png [--gain G]]; prints JSON (rmse, psnr (null when identical), max_abs, mean_abs,
            threshold, over_pixels, over_share) over the RGB values as stored (PNG v/255, EXR
            floats); --map writes the per-pixel largest channel error as a false-colour PNG
            (black 0 .. white S, S default the largest error; a legend below) or as raw EXR;
            --threshold: a pixel is "over" when its error exceeds T (default 0.01); --signed
            writes 0.5 + G (A - B) per channel (grey is equal; figure 6.12's difference images)
  sweep     render every combination of a grid of settings, timed, against a reference:
            onyx sweep SCENE --grid KEY=V1,V2,... [--grid ...] --out RESULTS.csv [--repeat N]
            [--reference REF.exr [--reference-ms MS] | --reference-spp N] [--width/--height/--set/
            --hw/--threads/--tile as render]; --reference-spp renders the reference with the ray
            tracer at the base settings first, converged to its own limits whatever the grid
            sets (timed, written as RESULTS_reference.exr/.png; its noise against 4x the samples
            in the report; a swept key it reads is named as changing it);
            writes the CSV (passes by kind, median ms, error against the reference),
            RESULTS.md (a report), the figure descriptions RESULTS_time_error.json (time
            against RMSE, the Pareto front marked) and, when reflection.depth is swept,
            RESULTS_passes.json, which bench/studies/plot.py draws as .svg and .png;
            --shard K/N (1 <= K <= N, with --reference) renders every N-th combination from the
            K-th and writes a part, --out PART.json, stamped with the sweep's identity (scene and
            reference file hashes, grid, settings, hardware, version); onyx sweep merge PART...
            --out RESULTS.csv checks that the parts are every shard of one sweep once (naming a
            mixed, duplicated or missing part) and writes what the unsharded sweep writes
            (bench/cluster/: over Slurm job arrays or GNU parallel)
  reference render a glTF scene with the reference ray tracer (bench/reference, Embree): the same
            camera, lights, materials and local model, exact visibility and optics, none of the
            frame's approximations (reflection.depth: reference.depth=auto), as the ground
            truth for compare: onyx reference SCENE --out REF.exr|.png [--spp N] [--width N]
            [--height N] [--set KEY=VALUE]... [--stats FILE.json] [--threads N] [--max-memory SIZE]
            [--strict]; --spp: camera
            samples per pixel, stratified, 1..4096 (default 1); the reference.* settings below
            are its own (docs/reference.md)
  view      a window onto the pipeline: onyx view [SCENE] [options] (onyx view --help; the
            onyx-view program beside this one, built unless ONYX_BUILD_VIEWER=OFF)
  help      print this text

environment:
  ONYX_OIIO_MODULE      the image file module to load (OpenImageIO's readers and writers, loaded
                        on the first image file read or written, by no other command); unset: the
                        onyx_oiio.so found relative to this executable; this run's:
                        {image_module}

options of render and replay:
  --out FILE            write colour buffer 0 as RGB: FILE.png (8-bit) or FILE.exr (float)
  --alpha               keep the buffer's alpha channel in --out (RGBA)
  --stats FILE          write JSON: time_ms, color_hash, passes by kind, unit counters
                        (- for standard output)
  --hw KEY=VALUE        hardware configuration (repeatable): width, height, color_format
                        ({color_format}), color_buffers (1..4), depth_buffers (1..4),
                        depth_format ({depth_format}), stencil_bits (0..16),
                        accum_format ({accum_format}), subpixel_bits (4..8), tile_size,
                        threads; for replay, overrides the recorded configuration
  --threads N           tile worker threads (default 0 = the hardware's)
  --tile N              tile size in pixels, 8..256 (default 128)
  --dump-buffers DIR    also write every allocated buffer as a picture at the end: color<i>.png,
                        depth<i>.png (grey: near white, far black; never written: dark blue),
                        stencil.png (a colour per stencil value), and accum.png (clamped)
                        with accum.exr (signed values)
  --max-memory SIZE     the memory budget (also of sweep and reference): bytes, or a number with
                        K, M, G or T (512M, 8G, 1.5G; powers of 1024); default {default_budget}.
                        Before anything is allocated, the framebuffer (every configured buffer,
                        in its format) and the images read back are estimated, and for replay each
                        trace line and its arrays; beyond the budget the command is refused with
                        the estimate and what to change (docs/trace.md "Limits")

render only:
  --width N             image width in pixels (default 512, max 16384)
  --height N            image height in pixels (default 512, max 16384); a file camera's
                        aspectRatio sets the one not given (512 x 384 for 4:3; docs/scenes.md)
  --set KEY=VALUE       technique and quality setting (repeatable, each key once; see below); a
                        key that what is rendered does not read (demo.* on a scene, a scene's key
                        on the demo, reference.* on render) is a warning naming it and why
  --strict              make that warning an error (also for sweep and reference)
  --trace FILE          record the frame's command stream (docs/trace.md; - for standard output)
  --camera N            look through the scene's camera N (from 0; --set camera.index=N)

  --dump-passes DIR     after each pass, write the colour buffer and the stencil picture,
                        numbered and labelled: DIR/NNN-kind-label.color.png, .stencil.png
                        (render: the frame is recorded and replayed to take the pictures)

every option is given once, but --set (each key once), --hw (each key once, and not also as
--width, --height, --threads or --tile) and sweep's --grid (each key once)

outputs (--out, --stats, --trace, --dump-*; compare's, sweep's and reference's):
  written all or none when the command ends: a regular file is replaced whole (written beside it,
  then renamed), a symbolic link's target is replaced and the link kept, a FIFO or a character
  device is written directly, - (or /dev/stdout, /dev/fd/N) is standard output (the command's
  own messages then go to stderr); a failed write fails the command naming the file and the
  reason, and two outputs that are one file are refused before any work

settings (--set KEY=VALUE; docs/settings.md):
)";

using KeyValues = std::vector<std::pair<std::string, std::string>>;

struct Options {
  std::string out, stats, dump, trace, dump_passes, input;
  bool alpha = false;
  bool strict = false;  // a --set key the renderer does not read is an error, not a warning
  HardwareConfig hw;
  KeyValues hw_sets;                 // --hw, --width, --height, --threads, --tile: key=value
  std::vector<std::string> hw_from;  // the option that gave each (for a key given twice)
  KeyValues sets;                    // --set, applied to `demo` (checked) as they come
  DemoSettings demo;
  MemoryBudget budget;
};

[[noreturn]] void usage_error(const std::string& msg) { cli::usage_error("onyx", msg); }

// ---- the memory budget (--max-memory) ----

// The default: kDefaultBudgetPercent of the machine's memory.
MemoryBudget default_budget() {
  MemoryBudget b;
  b.max_bytes = default_memory_budget();
  b.name = "--max-memory";
  return b;
}

std::string default_budget_text() {
  return std::to_string(kDefaultBudgetPercent) + "% of the " + format_bytes(physical_memory_bytes()) +
         " of memory here: " + format_bytes(default_memory_budget());
}

MemoryBudget parse_max_memory(cli::ArgReader& a) {
  const std::string v = a.value();
  const std::optional<uint64_t> bytes = parse_bytes(v);
  if (!bytes)
    a.error("--max-memory expects a size: bytes, or a number with K, M, G or T (512M, 8G, 1.5G), got '" + v + "'");
  MemoryBudget b;
  b.max_bytes = *bytes;
  b.name = "--max-memory";
  return b;
}

// What a refusal adds about the limit: how to raise it, and the default's share.
std::string raise_budget_text() { return "raise --max-memory (default " + default_budget_text() + ")"; }

// The framebuffer of `hw` and the images a command reads back for its outputs: the colour image
// (for the hash, --out and --stats), its conversion for --out, and with --dump-buffers the largest
// buffer read back and converted (the accumulation buffer: 24 bytes a pixel, 16 for its EXR).
MemoryEstimate frame_memory(const HardwareConfig& hw, const Options& o) {
  MemoryEstimate e = framebuffer_memory(hw);
  const uint64_t px = static_cast<uint64_t>(hw.width) * static_cast<uint64_t>(hw.height);
  uint64_t readback = px * (hw.color_format == ColorFormat::RGBA8 ? 4 : 16);
  if (!o.out.empty()) readback += px * (o.alpha ? 4 : 3) * (cli::has_extension(o.out, {".exr"}) ? 4 : 1);
  if (!o.dump.empty()) readback += px * 40;
  e.add(readback, "the images read back for the outputs (" + format_bytes(readback) + ")");
  return e;
}

// The tool's one glTF call site: the scene gets what the budget leaves beside the framebuffer
// (its buffers, images and decoded vertices, estimated by the validation layer before loading).
// (onyx sweep loads its scene in bench/studies/sweep.cpp, without a budget.)
Scene load_scene(const std::string& input, uint64_t max_bytes) {
  GltfLimits limits;
  limits.max_bytes = max_bytes;
  return load_gltf(resolve_scene(input), limits);
}

// ---- settings and repeated options ----

// Sets `key` once per command: the same --set key twice is a usage error naming it.
void add_setting(KeyValues& sets, const std::string& key, const std::string& value) {
  for (const auto& [k, v] : sets)
    if (k == key)
      usage_error("--set " + key + " is given twice ('" + excerpt(v) + "', then '" + excerpt(value) +
                  "'); give each key once");
  sets.emplace_back(key, value);
}

// A --set key that the renderer of this command does not read: a warning on stderr, an error
// under --strict (exit 2, before any work).
void check_settings_read(const KeyValues& sets, SettingReader reader, bool strict, const std::string& command) {
  for (const auto& [k, v] : sets) {
    const std::string why = setting_not_read(k, reader);
    if (why.empty()) continue;
    if (strict) usage_error(why + " (--strict)");
    std::cerr << command << ": warning: " << why << " (--strict makes this an error)\n";
  }
}

// The image file module this run would load, or why none can be found.
std::string image_module_text() {
  try {
    return image_module_path();
  } catch (const Error& e) {
    return e.what();
  }
}

// The usage text with the format names filled in from their enum tables.
void print_usage(std::ostream& os) {
  std::string text = kUsage;
  const std::pair<std::string, std::string> names[] = {{"{color_format}", enum_name_list<ColorFormat>()},
                                                       {"{depth_format}", enum_name_list<DepthFormat>()},
                                                       {"{accum_format}", enum_name_list<AccumFormat>()},
                                                       {"{image_module}", image_module_text()},
                                                       {"{default_budget}", default_budget_text()}};
  for (const auto& [field, list] : names) text.replace(text.find(field), field.size(), list);
  os << text << settings_help_text();
}

// One hardware key from an option (--width, --hw width=..., ...): a key set twice, by one
// option or by two, is a usage error naming both.
void add_hw(Options& o, const std::string& key, const std::string& value, const std::string& option) {
  for (size_t i = 0; i < o.hw_sets.size(); ++i)
    if (o.hw_sets[i].first == key)
      usage_error(o.hw_from[i] + " and " + option + " both set the hardware's " + excerpt(key) + "; give it once");
  o.hw_sets.emplace_back(key, value);
  o.hw_from.push_back(option);
}

Options parse(int argc, char** argv, bool replay) {
  Options o;
  o.budget = default_budget();
  for (cli::ArgReader a("onyx", argc, argv, 2, {"--hw", "--set"}); a.next();) {
    if (a.is_help()) {
      print_usage(std::cout);
      std::exit(0);
    } else if (a.is("--out")) o.out = a.value();
    else if (a.is("--alpha")) o.alpha = true;
    else if (a.is("--stats")) o.stats = a.value();
    else if (a.is("--dump-buffers")) o.dump = a.value();
    else if (a.is("--threads") || a.is("--tile") || (!replay && (a.is("--width") || a.is("--height")))) {
      const std::string flag = a.arg(), v = a.value();
      add_hw(o, flag == "--tile" ? "tile_size" : flag.substr(2), v, flag + " " + excerpt(v));
    } else if (a.is("--hw")) {
      const auto [k, v] = a.key_value();
      add_hw(o, k, v, "--hw " + excerpt(k) + "=" + excerpt(v));
    } else if (a.is("--max-memory")) o.budget = parse_max_memory(a);
    else if (!replay && a.is("--trace")) o.trace = a.value();
    else if (!replay && a.is("--camera")) apply_setting(o.demo, "camera.index", a.value());
    else if (!replay && a.is("--strict")) o.strict = true;
    else if (!replay && a.is("--set")) {
      const auto [k, v] = a.key_value();
      apply_setting(o.demo, k, v);
      add_setting(o.sets, k, v);
    } else if (a.is("--dump-passes")) o.dump_passes = a.value();
    else if (a.positional() && o.input.empty()) o.input = a.arg();
    else a.unknown(replay ? "replay" : "render");
  }
  if (replay && o.input.empty()) usage_error("replay needs a trace file: onyx replay FILE.trace");
  for (const auto& [k, v] : o.hw_sets) o.hw.set(k, v);  // for replay, checked against the trace later
  if (!replay) o.hw.validate();
  if (!o.out.empty() && !cli::has_extension(o.out, {".png", ".exr"}))
    usage_error("--out '" + o.out + "': the extension must be .png or .exr");
  return o;
}

// The outputs of render and replay, declared before the frame is drawn: a path that cannot be
// written, or two outputs that are one file, stop the command before any work.
void declare_outputs(OutputFiles& out, const Options& o) {
  if (!o.out.empty()) out.declare(o.out, "--out");
  if (!o.stats.empty()) out.declare(o.stats, "--stats");
  if (!o.trace.empty()) out.declare(o.trace, "--trace");
  if (!o.dump.empty()) out.make_directory(o.dump, "--dump-buffers");
  if (!o.dump_passes.empty()) out.make_directory(o.dump_passes, "--dump-passes");
}

// Everything both commands write once the frame is done, then committed together. Returns the
// summary's end (size, passes, time, hash, what was written), for after the outputs exist.
std::string write_outputs(OutputFiles& out, Context& ctx, const Options& o, double ms, nlohmann::json extra) {
  const ColorImage img = ctx.read_color(0);
  const FrameStats stats = ctx.stats();
  const std::string hash = hex64(fnv1a64(img.data(), img.bytes()));
  const HardwareConfig& hw = ctx.config();
  if (!o.out.empty()) write_color_image(out, o.out, img, o.alpha);
  if (!o.dump.empty()) {
    auto dump = [&](const std::string& name) {
      const std::string path = o.dump + "/" + name;
      out.declare(path, "--dump-buffers");
      return path;
    };
    for (int i = 0; i < hw.color_buffers; ++i)
      if (ctx.has_color_buffer(i))
        write_color_image(out, dump("color" + std::to_string(i) + ".png"), ctx.read_color(i));
    for (int i = 0; i < hw.depth_buffers; ++i)
      if (ctx.has_depth_buffer(i))
        write_depth_image(out, dump("depth" + std::to_string(i) + ".png"), ctx.read_depth(i));
    if (ctx.has_stencil_buffer()) write_stencil_image(out, dump("stencil.png"), ctx.read_stencil());
    if (ctx.has_accum_buffer()) {
      const AccumImage acc = ctx.read_accum();
      write_accum_image(out, dump("accum.png"), acc);
      write_accum_image(out, dump("accum.exr"), acc);
    }
  }
  if (!o.stats.empty()) {
    nlohmann::json j = std::move(extra);
    j.update(frame_stats_json(stats, hw, hash, ms));
    write_json_file(out, o.stats, j);
  }
  out.commit();
  std::ostringstream summary;
  summary << hw.width << "x" << hw.height << ", " << stats.pass_count() << " passes, " << ms << " ms, color_hash "
          << hash << (o.out.empty() ? "" : ", wrote " + o.out) << "\n";
  return summary.str();
}

std::string file_safe(const std::string& s) {
  std::string out;
  for (char c : s) out.push_back(std::isalnum(static_cast<unsigned char>(c)) ? c : '_');
  return out;
}

// The --dump-passes pictures, taken after each pass of a replay: outputs of `out`, in the
// directory declare_outputs made.
std::function<void(Context&, int, PassKind, const std::string&)> pass_dumper(OutputFiles& out, const std::string& dir) {
  return [&out, dir](Context& ctx, int ordinal, PassKind kind, const std::string& label) {
    char num[16];
    std::snprintf(num, sizeof num, "%03d", ordinal);
    const std::string base = dir + "/" + num + "-" + std::string(to_string(kind)) + "-" + file_safe(label);
    out.declare(base + ".color.png", "--dump-passes");
    write_color_image(out, base + ".color.png", ctx.read_color(0));
    if (ctx.has_stencil_buffer()) {
      out.declare(base + ".stencil.png", "--dump-passes");
      write_stencil_image(out, base + ".stencil.png", ctx.read_stencil());
    }
  };
}

// The image size of a scene's camera (camera_image_size, docs/scenes.md): the height (or width)
// the file camera's aspectRatio gives where the size is not given whole; a note where it is given
// in another shape.
void follow_camera_aspect(HardwareConfig& hw, const Scene& scene, int camera_index,
                          const std::vector<std::string>& given, const char* command) {
  auto is_given = [&](const char* key) { return std::find(given.begin(), given.end(), key) != given.end(); };
  const ImageSize size =
      camera_image_size(scene, camera_index, hw.width, hw.height, is_given("width"), is_given("height"));
  hw.width = size.width;
  hw.height = size.height;
  if (!size.note.empty()) std::cerr << command << ": note: " << size.note << "\n";
}

int render(int argc, char** argv) {
  const Options o = parse(argc, argv, false);
  const bool scene = !o.input.empty();
  check_settings_read(o.sets, scene ? kReadByScenes : kReadByDemo, o.strict, "onyx render");
  // The scene first (its hardware depends on it), within what the framebuffer of the given
  // configuration leaves of the budget.
  Scene loaded;
  std::vector<TechniqueRequirement> reqs;
  HardwareConfig hw = o.hw;
  std::vector<std::string> pinned;
  for (const auto& kv : o.hw_sets) pinned.push_back(kv.first);
  if (scene) {
    loaded = load_scene(o.input, o.budget.left_after(frame_memory(o.hw, o).bytes));
    for (const std::string& w : loaded.warnings) std::cerr << "onyx render: warning: " << o.input << ": " << w << "\n";
    follow_camera_aspect(hw, loaded, o.demo.camera_index, pinned, "onyx render");
    // The hardware the frame needs, unless --hw pins it (docs/scenes.md).
    reqs = frame_requirements(loaded, o.demo, hw.width, hw.height);
    hw = fit_hardware(hw, reqs, pinned);
  } else {
    // The demo keeps its configuration, raised to what the transparency method needs.
    reqs.push_back({technique_name(o.demo.effective_method()),
                    transparency_requirements(o.demo.transparency_options(), kDemoSurfaces)});
    const HardwareConfig fitted = fit_hardware(hw, reqs, pinned);
    hw.depth_buffers = std::max(hw.depth_buffers, fitted.depth_buffers);
    hw.stencil_bits = std::max(hw.stencil_bits, fitted.stencil_bits);
    hw.color_buffers = std::max(hw.color_buffers, fitted.color_buffers);
    if (fitted.color_format == ColorFormat::RGBA32F) hw.color_format = fitted.color_format;
  }
  hw.validate();
  // The framebuffer before it exists (and a second one for --dump-passes' replay).
  MemoryEstimate memory = frame_memory(hw, o);
  if (!o.dump_passes.empty())
    memory.add(framebuffer_memory(hw).bytes,
               "a second framebuffer for --dump-passes' replay (" + format_bytes(framebuffer_memory(hw).bytes) + ")");
  o.budget.check("the framebuffer", memory,
                 "lower --width/--height, configure fewer or smaller buffers (--hw color_buffers=N, "
                 "color_format=rgba8, depth_buffers=N, stencil_bits=0, accum_format=none) or " +
                     raise_budget_text());
  OutputFiles out;
  declare_outputs(out, o);
  // The summary line, printed once the outputs exist: on stderr when an output is standard output.
  std::ostream& say = out.writes_stdout() ? std::cerr : std::cout;
  std::ostringstream line;
  // --trace and --dump-passes record the frame's command stream in memory; the file is written
  // whole at the end (never a half-finished trace), the pass pictures come from its replay.
  const bool recording = !o.trace.empty() || !o.dump_passes.empty();
  std::ostringstream trace_text;
  const auto t0 = std::chrono::steady_clock::now();
  DemoResult r;
  SceneRenderResult sr;
  Context ctx(hw);
  if (recording) ctx.start_trace(trace_text);
  if (scene) {
    // Progress on stderr for an accumulated image (soft shadows, antialiasing) when it is a terminal.
    sr = render_scene(ctx, loaded, o.demo, cli::Progress("onyx render", ""));
    if (sr.prepared.default_lights)
      std::cerr << "onyx render: note: " << o.input
                << " has no lights: lit by the default rig (a key light over the camera's shoulder and a fill; "
                   "--set lighting.default_lights=off for ambient only)\n";
    for (const MaterialDecision& d : sr.prepared.materials)
      if (!d.refused.empty())
        std::cerr << "onyx render: note: mesh '" << d.mesh << "' (" << d.source << ") keeps its own look: " << d.rule
                  << ", but " << d.refused << "\n";
  } else {
    r = render_demo(ctx, o.demo);
  }
  std::vector<std::string> warnings = loaded.warnings;
  if (scene) {
    const std::string blind = frame_sees_nothing(loaded, ctx.stats());
    if (!blind.empty()) {
      warnings.push_back(blind);
      std::cerr << "onyx render: warning: " << o.input << ": " << blind << "\n";
    }
  }
  ctx.read_color(0);
  if (recording) ctx.stop_trace();
  if (!o.trace.empty()) write_text_file(out, o.trace, trace_text.str());
  int pass_pictures = 0;
  if (!o.dump_passes.empty()) {
    std::istringstream in(trace_text.str());
    ReplayOptions ro;
    ro.on_pass_end = pass_dumper(out, o.dump_passes);
    pass_pictures = replay_trace(in, "render", ro).context->stats().pass_count();
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // --stats (techniques/frame/render_stats.hpp, as the Python module's onyx.render has it).
  nlohmann::json extra = requirements_json(reqs, pinned);
  const TransparencyResult& tr = scene ? sr.transparency : r.transparency;
  if (scene) {
    extra.update(scene_stats_json(o.input, sr, o.demo, warnings));
    line << "onyx render: " << o.input << ", " << scene_summary(sr, o.demo);
    if (sr.lights_ignored > 0)
      std::cerr << "onyx render: warning: " << sr.lights_ignored
                << " lights beyond the lighting unit's 8 are ignored\n";
  } else {
    extra["transparency"] = transparency_json(tr);
    line << "onyx render: ";
  }
  if (!scene || sr.transparent_meshes > 0)
    line << to_string(tr.method) << " " << tr.layers << " transparency layers"
         << (tr.complete ? "" : " (stopped at transparency.max_iterations)") << ", ";
  line << write_outputs(out, ctx, o, ms, std::move(extra));
  say << line.str();
  if (!o.dump_passes.empty())
    say << "onyx render: wrote " << pass_pictures << " pass pictures to " << o.dump_passes << "\n";
  return 0;
}

int compare(int argc, char** argv) {
  std::vector<std::string> files;
  std::string map, json, signed_map;
  CompareOptions opt;
  double scale = 0.0, gain = 1.0;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (cli::ArgReader a("onyx", argc, argv, 2); a.next();) {
    if (a.is("--map")) map = a.value();
    else if (a.is("--json")) json = a.value();
    else if (a.is("--signed")) signed_map = a.value();
    else if (a.is("--gain")) gain = a.double_value(0.0, kInf);
    else if (a.is("--threshold")) opt.threshold = a.double_value(0.0, kInf);
    else if (a.is("--scale")) scale = a.double_value(0.0, kInf);
    else if (a.is_help()) {
      print_usage(std::cout);
      return 0;
    } else if (a.positional()) files.push_back(a.arg());
    else a.unknown("compare");
  }
  if (files.size() != 2) usage_error("compare needs two images, got " + std::to_string(files.size()));
  OutputFiles out;
  if (!map.empty()) out.declare(map, "--map");
  if (!signed_map.empty()) out.declare(signed_map, "--signed");
  if (!json.empty()) out.declare(json, "--json");
  const RgbImage a = read_rgb_image(files[0]), b = read_rgb_image(files[1]);
  const CompareResult r = compare_images(a, b, opt);
  const std::string text = compare_json(r);
  if (!map.empty()) write_error_map(out, map, r, scale);
  if (!signed_map.empty()) write_difference_image(out, signed_map, a, b, gain);
  if (!json.empty()) write_text_file(out, json, text + "\n");
  const bool json_is_stdout = out.writes_stdout();
  out.commit();
  if (!json_is_stdout) std::cout << text << "\n";  // printed once: --json - is standard output already
  if (!map.empty())
    std::cerr << "onyx compare: wrote " << map << " (black 0 .. white "
              << (scale > 0.0 ? scale : (r.max_abs > 0.0 ? r.max_abs : 1.0)) << ")\n";
  return 0;
}

// onyx sweep merge PART... --out RESULTS.csv: the parts of a sharded sweep, checked, as one.
int sweep_merge(int argc, char** argv) {
  std::vector<std::string> parts;
  std::string out_csv;
  for (cli::ArgReader a("onyx", argc, argv, 3); a.next();) {
    if (a.is("--out")) out_csv = a.value();
    else if (a.is_help()) {
      print_usage(std::cout);
      return 0;
    } else if (a.positional()) parts.push_back(a.arg());
    else a.unknown("sweep merge");
  }
  if (parts.empty()) usage_error("sweep merge needs the parts: onyx sweep merge PART.json... --out RESULTS.csv");
  if (out_csv.empty() || !cli::has_extension(out_csv, {".csv"})) usage_error("sweep merge needs --out FILE.csv");
  OutputFiles out;
  out.declare(out_csv, "--out");
  MergedSweep m = merge_sweep_parts(parts);
  m.options.out_csv = out_csv;
  const std::vector<std::string> written = write_sweep_outputs(out, m.options, m.result);
  out.commit();
  for (const std::string& w : sweep_warnings(m.options, m.result))
    std::cerr << "onyx sweep merge: warning: " << w << "\n";
  std::cout << "onyx sweep merge: " << m.options.scene << ", " << m.result.rows.size() << " combinations from "
            << m.shards << " shards, wrote";
  for (const std::string& w : written) std::cout << " " << w;
  std::cout << "\n";
  return 0;
}

int sweep(int argc, char** argv) {
  if (argc > 2 && std::string(argv[2]) == "merge") return sweep_merge(argc, argv);
  SweepOptions so;
  std::vector<char*> rest{argv[0], argv[1]};
  for (cli::ArgReader a("onyx", argc, argv, 2, {"--grid", "--set"}); a.next();) {
    if (a.is("--grid")) {
      try {
        so.grid.push_back(parse_sweep_axis(a.value()));
      } catch (const Error& e) {
        usage_error(e.what());
      }
      for (size_t i = 0; i + 1 < so.grid.size(); ++i)
        if (so.grid[i].key == so.grid.back().key)
          usage_error("--grid " + so.grid.back().key + " is given twice; give each key once");
    } else if (a.is("--repeat")) so.repeat = a.int_value(1, 100);
    else if (a.is("--reference")) so.reference = a.value();
    else if (a.is("--reference-spp")) so.reference_spp = a.int_value(1, kMaxReferenceSpp);
    else if (a.is("--reference-ms")) {
      so.reference_ms = a.double_value(0.0, std::numeric_limits<double>::infinity());
      if (!(so.reference_ms > 0.0)) usage_error("--reference-ms: expected a time > 0");
    } else if (a.is("--out")) so.out_csv = a.value();
    else if (a.is("--shard")) {
      try {
        const SweepShard shard = parse_sweep_shard(a.value());
        so.shard = shard.index;
        so.shards = shard.count;
      } catch (const Error& e) {
        usage_error(e.what());
      }
    } else if (a.is("--set")) {
      const auto [k, v] = a.key_value();
      add_setting(so.sets, k, v);
    } else rest.push_back(argv[a.index()]);  // render's options, parsed below
  }
  const Options o = parse(static_cast<int>(rest.size()), rest.data(), false);
  // The base settings as the scenes read them, and with --reference-spp as the reference does
  // too; the grid's keys as the scenes alone (a swept key never reaches the reference).
  const auto base_readers =
      so.reference_spp > 0 ? static_cast<SettingReader>(kReadByScenes | kReadByReference) : kReadByScenes;
  check_settings_read(so.sets, base_readers, o.strict, "onyx sweep");
  KeyValues grid_keys;
  for (const SweepAxis& g : so.grid) grid_keys.emplace_back(g.key, "");
  check_settings_read(grid_keys, kReadByScenes, o.strict, "onyx sweep");
  if (o.input.empty()) usage_error("sweep needs a scene: onyx sweep SCENE --grid KEY=V1,V2 --out RESULTS.csv");
  if (so.grid.empty()) usage_error("sweep needs at least one --grid KEY=V1,V2,...");
  const bool part = so.shards > 0;
  if (part) {
    if (so.out_csv.empty() || !cli::has_extension(so.out_csv, {".json"}))
      usage_error("sweep --shard K/N writes a part: --out PART.json (onyx sweep merge makes the CSV)");
    if (so.reference.empty())
      usage_error(
          "sweep --shard needs --reference REF.exr: render the reference once (onyx reference SCENE --out "
          "REF.exr), not once per shard");
  } else if (so.out_csv.empty() || !cli::has_extension(so.out_csv, {".csv"})) {
    usage_error("sweep needs --out FILE.csv");
  }
  if (so.reference_ms > 0.0 && so.reference.empty()) usage_error("--reference-ms needs --reference");
  if (so.reference_spp > 0 && !so.reference.empty()) usage_error("give --reference or --reference-spp, not both");
  so.scene = o.input;
  so.hw = o.hw;
  {  // the size of the scene's camera, as render and reference take it
    std::vector<std::string> given;
    for (const auto& kv : o.hw_sets) given.push_back(kv.first);
    follow_camera_aspect(so.hw, load_scene(o.input, o.budget.left_after(frame_memory(o.hw, o).bytes)),
                         o.demo.camera_index, given, "onyx sweep");
  }
  // One combination's framebuffer at a time, and the reference image (RGBA32F) beside it.
  MemoryEstimate memory = frame_memory(so.hw, o);
  if (!so.reference.empty() || so.reference_spp > 0) {
    const uint64_t reference_image = static_cast<uint64_t>(so.hw.width) * static_cast<uint64_t>(so.hw.height) * 16;
    memory.add(reference_image, "the reference image (" + format_bytes(reference_image) + ")");
  }
  o.budget.check("the sweep's framebuffer", memory,
                 "lower --width/--height, configure fewer or smaller buffers (--hw ...) or " + raise_budget_text());
  OutputFiles out;
  out.declare(so.out_csv, "--out");
  cli::Progress progress("onyx sweep", "");
  const std::string part_path = part ? so.out_csv : "";
  if (part) so.out_csv.clear();  // run_sweep checks a CSV's path; the part is declared above
  const auto t0 = std::chrono::steady_clock::now();
  const SweepResult r =
      run_sweep(so, [&progress](int done, int total, const std::string& label) { progress(label, done, total); });
  if (part) {
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    write_sweep_part(out, part_path, so, r, ms);
    out.commit();
    std::cout << "onyx sweep: " << so.scene << ", shard " << so.shard << "/" << so.shards << ": " << r.rows.size()
              << " combinations x " << so.repeat << " runs, wrote " << part_path << "\n";
    return 0;
  }
  const std::vector<std::string> written = write_sweep_outputs(out, so, r);
  out.commit();
  for (const std::string& w : sweep_warnings(so, r)) std::cerr << "onyx sweep: warning: " << w << "\n";
  std::cout << "onyx sweep: " << so.scene << ", " << r.rows.size() << " combinations x " << so.repeat << " runs, wrote";
  for (const std::string& w : written) std::cout << " " << w;
  std::cout << "\n";
  return 0;
}

// onyx reference: the reference ray tracer on a scene, with render's --width, --height, --set,
// --stats and --threads (the same checks and messages), and its own --spp.
int reference(int argc, char** argv) {
  std::string input, out, stats;
  HardwareConfig hw;               // width, height and threads, checked as render checks them
  std::vector<std::string> given;  // --width, --height
  RenderSettings settings;
  int spp = 1;
  KeyValues sets;
  bool strict = false;
  MemoryBudget budget = default_budget();
  for (cli::ArgReader a("onyx", argc, argv, 2, {"--set"}); a.next();) {
    if (a.is_help()) {
      print_usage(std::cout);
      return 0;
    } else if (a.is("--out")) out = a.value();
    else if (a.is("--stats")) stats = a.value();
    else if (a.is("--width") || a.is("--height")) {
      const std::string key = std::string(a.arg()).substr(2);
      hw.set(key, a.value());
      given.push_back(key);
    } else if (a.is("--threads")) hw.set("threads", a.value());
    else if (a.is("--max-memory")) budget = parse_max_memory(a);
    else if (a.is("--strict")) strict = true;
    else if (a.is("--set")) {
      const auto [k, v] = a.key_value();
      apply_setting(settings, k, v);
      add_setting(sets, k, v);
    } else if (a.is("--spp")) spp = a.int_value(1, kMaxReferenceSpp);
    else if (a.positional() && input.empty()) input = a.arg();
    else a.unknown("reference");
  }
  if (input.empty()) usage_error("reference needs a scene: onyx reference SCENE --out REF.exr");
  if (out.empty() && stats.empty()) usage_error("reference needs --out FILE.exr|.png (or --stats FILE)");
  hw.validate();
  if (!out.empty() && !cli::has_extension(out, {".png", ".exr"}))
    usage_error("--out '" + out + "': the extension must be .png or .exr");
  check_settings_read(sets, kReadByReference, strict, "onyx reference");
  // The traced image (RGBA32F) and its conversion for --out; the scene gets the rest.
  auto image_memory = [&budget](const HardwareConfig& h) {
    MemoryEstimate m;
    const uint64_t px = static_cast<uint64_t>(h.width) * static_cast<uint64_t>(h.height);
    m.add(px * 32, std::to_string(h.width) + "x" + std::to_string(h.height) + ": the image and its conversion (" +
                       format_bytes(px * 32) + ")");
    budget.check("the reference image", m, "lower --width/--height or " + raise_budget_text());
    return m;
  };
  const MemoryEstimate memory = image_memory(hw);
  OutputFiles outputs;
  if (!out.empty()) outputs.declare(out, "--out");
  if (!stats.empty()) outputs.declare(stats, "--stats");
  std::ostream& say = outputs.writes_stdout() ? std::cerr : std::cout;
  const Scene scene = load_scene(input, budget.left_after(memory.bytes));
  follow_camera_aspect(hw, scene, settings.camera_index, given, "onyx reference");
  image_memory(hw);  // the camera's shape may have widened it
  ReferenceOptions opt;
  opt.width = hw.width;
  opt.height = hw.height;
  opt.threads = hw.threads;
  opt.spp = spp;
  opt.progress = cli::Progress("onyx reference", "tiles");
  const ReferenceResult r = render_reference(scene, settings, opt);
  const std::string hash = hex64(fnv1a64(r.image.data(), r.image.bytes()));
  if (!out.empty()) write_color_image(outputs, out, r.image);
  if (!stats.empty()) {
    const ReferenceModel& m = r.model;
    nlohmann::json j;
    j["command"] = "reference";
    j["scene"] = {{"name", input},
                  {"meshes", m.meshes},
                  {"triangles", m.triangles},
                  {"specular_faces", m.specular_faces},
                  {"lights_used", m.lights_used},
                  {"lights_ignored", m.lights_ignored}};
    if (!m.clip_surface.empty()) j["scene"]["clip_surface_left_out"] = m.clip_surface;
    j["time_ms"] = r.ms;
    j["color_hash"] = hash;
    j["width"] = opt.width;
    j["height"] = opt.height;
    j["spp"] = spp;
    j["threads"] = r.threads;
    j["rays"] = {{"total", r.rays.total()}, {"camera", r.rays.camera},     {"specular", r.rays.specular},
                 {"shadow", r.rays.shadow}, {"indirect", r.rays.indirect}, {"glossy", r.rays.glossy}};
    j["settings"] = {{"reference_depth", m.depth >= 0 ? nlohmann::json(m.depth) : nlohmann::json("auto")},
                     {"deepest_level", r.rays.deepest},
                     {"capped_paths", r.rays.capped},
                     {"lighting_model", to_string(settings.lighting_model)},
                     {"exposure", m.exposure},
                     {"indirect", to_string(m.indirect)},
                     {"ambient", m.ambient},
                     {"bounces", m.bounces},
                     {"glossy", m.glossy},
                     {"blend_shadows", m.blend_shadows},
                     {"soft_shadow_samples", m.soft_samples},
                     {"soft_shadow_radius", m.soft_radius},
                     {"shear_samples", m.shear_samples},
                     {"seed", settings.specular.seed}};
    write_json_file(outputs, stats, j);
  }
  outputs.commit();
  if (r.model.lights_ignored > 0)
    std::cerr << "onyx reference: warning: " << r.model.lights_ignored
              << " lights beyond the lighting unit's 8 are ignored\n";
  if (r.rays.capped > 0)
    std::cerr << "onyx reference: warning: " << r.rays.capped << " paths stopped at reference.depth's cap of "
              << kMaxReferenceDepth << " specular events with their weight still above the threshold\n";
  if (!r.model.clip_surface.empty())
    std::cerr << "onyx reference: note: the clip surface '" << r.model.clip_surface
              << "' is left out; clipping (chapter 8) is not modelled\n";
  say << "onyx reference: " << input << ", " << opt.width << "x" << opt.height << ", spp " << spp << ", "
      << r.rays.total() << " rays, " << r.threads << " threads, " << r.ms << " ms, color_hash " << hash
      << (out.empty() ? "" : ", wrote " + out) << "\n";
  return 0;
}

// onyx settings [--markdown]: the settings table, as the help lists it or as docs/settings.md.
int settings(int argc, char** argv) {
  bool markdown = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--markdown") markdown = true;
    else usage_error("unknown option '" + a + "' for settings (onyx settings [--markdown])");
  }
  std::cout << (markdown ? settings_markdown() : settings_help_text());
  return 0;
}

int replay(int argc, char** argv) {
  const Options o = parse(argc, argv, true);
  OutputFiles out;
  declare_outputs(out, o);
  std::ostream& say = out.writes_stdout() ? std::cerr : std::cout;
  ReplayOptions ro;
  ro.hw_overrides = o.hw_sets;
  if (!o.dump_passes.empty()) ro.on_pass_end = pass_dumper(out, o.dump_passes);
  // The trace's framebuffer (under the overrides) before it exists; its lines get the rest.
  ro.budget = o.budget;
  ro.before_context = [&o](const HardwareConfig& hw) {
    const MemoryEstimate memory = frame_memory(hw, o);
    o.budget.check("the trace's framebuffer", memory,
                   "replay it at a smaller size or with fewer or smaller buffers (--hw width=N, height=N, "
                   "color_buffers=N, color_format=rgba8, depth_buffers=N, accum_format=none) or " +
                       raise_budget_text());
    return memory.bytes;
  };
  const auto t0 = std::chrono::steady_clock::now();
  ReplayResult res = replay_trace_file(o.input, ro);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& w : res.warnings) std::cerr << "onyx replay: warning: " << w << "\n";
  nlohmann::json extra;
  extra["trace"]["file"] = o.input;
  extra["trace"]["calls"] = res.lines;
  extra["trace"]["recorded_hardware"] = hardware_json(res.recorded);
  extra["trace"]["warnings"] = res.warnings;
  const std::string summary = write_outputs(out, *res.context, o, ms, std::move(extra));
  say << "onyx replay: " << res.lines << " calls, " << summary;
  return 0;
}

// onyx view: the onyx-view program beside this executable, run in its place with the same
// arguments (the window's libraries stay out of this program: docs/decisions.md, "The viewer").
int view(int argc, char** argv) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path program = (ec ? std::filesystem::path(argv[0]) : self).parent_path() / "onyx-view";
  if (!std::filesystem::exists(program))
    throw Error("onyx view: " + program.string() +
                " is not there (it is built with the viewer: cmake -DONYX_BUILD_VIEWER=ON, which needs "
                "libsdl2-dev, libimgui-dev and libgl-dev)");
  std::vector<char*> args(argv, argv + argc);
  args.push_back(nullptr);
  const std::string path = program.string();
  args[0] = const_cast<char*>(path.c_str());
  execv(path.c_str(), args.data());
  throw Error("onyx view: cannot run " + path + ": " + std::strerror(errno));
}

}  // namespace

int main(int argc, char** argv) {
  onyx::keep_freed_memory_mapped();
  if (argc < 2) {
    print_usage(std::cerr);
    return 2;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "render") return render(argc, argv);
    if (cmd == "replay") return replay(argc, argv);
    if (cmd == "compare") return compare(argc, argv);
    if (cmd == "sweep") return sweep(argc, argv);
    if (cmd == "reference") return reference(argc, argv);
    if (cmd == "settings") return settings(argc, argv);
    if (cmd == "view") return view(argc, argv);
    if (cmd == "scenes") {
      for (const auto& n : bundled_scene_names()) std::cout << n << "\n";
      return 0;
    }
    if (cmd == "help" || cmd == "-h" || cmd == "--help") {
      print_usage(std::cout);
      return 0;
    }
    usage_error("unknown command '" + cmd + "'");
  } catch (const onyx::Error& e) {
    std::cerr << "onyx: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "onyx: internal error: " << e.what() << "\n";
    return 3;
  }
}
