// onyx: the command line of the emulated extended pipeline.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "pipeline/context.hpp"
#include "tools/demo.hpp"
#include "tools/image_io.hpp"
#include "tools/stats_json.hpp"

namespace {

using namespace onyx;

constexpr const char* kUsage = R"(usage: onyx <command> [options]

commands:
  render    render the built-in demo (opaque floor and box, three interpenetrating
            transparent quads composited back to front with the DZ buffer)
  help      print this text

render options:
  --out FILE            write colour buffer 0 as RGB: FILE.png (8-bit) or FILE.exr (float)
  --alpha               keep the buffer's alpha channel in --out (RGBA)
  --stats FILE          write JSON: time_ms, color_hash, passes by kind, unit counters
  --width N             image width in pixels (default 512, max 16384)
  --height N            image height in pixels (default 512, max 16384)
  --threads N           tile worker threads (default 0 = the hardware's)
  --tile N              tile size in pixels, 8..256 (default 64)
  --set KEY=VALUE       technique and quality setting (repeatable; see below)
  --hw KEY=VALUE        hardware configuration (repeatable): width, height, color_format
                        (rgba8|rgba32f), color_buffers (1..4), depth_buffers (1..4),
                        depth_format (fixed16|fixed24|fixed32|float32), stencil_bits (0..16),
                        accum_format (none|int16|float32), subpixel_bits (4..8), tile_size,
                        threads
  --dump-buffers DIR    also write every allocated buffer as a picture: color<i>.png,
                        depth<i>.png (grey: near white, far black; never written: dark blue)
                        stencil.png (a colour per stencil value), and accum.png (clamped)
                        with accum.exr (signed values)
  -h, --help            print this text

settings (--set):
)";

struct Options {
  std::string out, stats, dump;
  bool alpha = false;
  HardwareConfig hw;
  DemoSettings demo;
};

[[noreturn]] void usage_error(const std::string& msg) {
  std::cerr << "onyx: " << msg << "\n(run 'onyx --help' for usage)\n";
  std::exit(2);
}

void print_usage(std::ostream& os) {
  os << kUsage;
  for (const auto& [k, h] : demo_setting_help()) os << "  " << k << ": " << h << "\n";
}

std::pair<std::string, std::string> split_kv(const std::string& opt, const std::string& s) {
  const auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0) usage_error(opt + " expects KEY=VALUE, got '" + s + "'");
  return {s.substr(0, eq), s.substr(eq + 1)};
}

Options parse_render(int argc, char** argv) {
  Options o;
  std::vector<std::pair<std::string, std::string>> hw_sets;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + " expects a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      print_usage(std::cout);
      std::exit(0);
    } else if (a == "--out") o.out = value();
    else if (a == "--alpha") o.alpha = true;
    else if (a == "--stats") o.stats = value();
    else if (a == "--dump-buffers") o.dump = value();
    else if (a == "--width") hw_sets.emplace_back("width", value());
    else if (a == "--height") hw_sets.emplace_back("height", value());
    else if (a == "--threads") hw_sets.emplace_back("threads", value());
    else if (a == "--tile") hw_sets.emplace_back("tile_size", value());
    else if (a == "--hw") hw_sets.push_back(split_kv(a, value()));
    else if (a == "--set") {
      const auto [k, v] = split_kv(a, value());
      apply_demo_setting(o.demo, k, v);
    } else usage_error("unknown option '" + a + "'");
  }
  for (const auto& [k, v] : hw_sets) o.hw.set(k, v);
  o.hw.validate();
  for (const std::string* f : {&o.out}) {
    if (f->empty()) continue;
    const std::string ext = std::filesystem::path(*f).extension().string();
    if (ext != ".png" && ext != ".exr" && ext != ".PNG" && ext != ".EXR")
      usage_error("--out '" + *f + "': the extension must be .png or .exr");
  }
  return o;
}

int render(int argc, char** argv) {
  const Options o = parse_render(argc, argv);
  const auto t0 = std::chrono::steady_clock::now();
  Context ctx(o.hw);
  const DemoResult r = render_demo(ctx, o.demo);
  const ColorImage img = ctx.read_color(0);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const FrameStats stats = ctx.stats();
  const std::string hash = hex64(fnv1a64(img.data(), img.bytes()));

  if (!o.out.empty()) write_color_image(o.out, img, o.alpha);
  if (!o.dump.empty()) {
    std::filesystem::create_directories(o.dump);
    for (int i = 0; i < o.hw.color_buffers; ++i)
      if (ctx.has_color_buffer(i)) write_color_image(o.dump + "/color" + std::to_string(i) + ".png", ctx.read_color(i));
    for (int i = 0; i < o.hw.depth_buffers; ++i)
      if (ctx.has_depth_buffer(i)) write_depth_image(o.dump + "/depth" + std::to_string(i) + ".png", ctx.read_depth(i));
    if (ctx.has_stencil_buffer()) write_stencil_image(o.dump + "/stencil.png", ctx.read_stencil());
    if (ctx.has_accum_buffer()) {
      const AccumImage acc = ctx.read_accum();
      write_accum_image(o.dump + "/accum.png", acc);
      write_accum_image(o.dump + "/accum.exr", acc);
    }
  }
  if (!o.stats.empty()) {
    nlohmann::json j;
    j["time_ms"] = ms;
    j["color_hash"] = hash;
    j["hardware"] = hardware_json(o.hw);
    j["passes"] = passes_json(stats);
    j["units"] = counters_json(stats.total);
    j["pass_list"] = pass_list_json(stats);
    j["transparency"]["layers"] = r.transparency.layers;
    j["transparency"]["drawn_per_iteration"] = r.transparency.drawn;
    write_json_file(o.stats, j);
  }
  std::cout << "onyx render: " << o.hw.width << "x" << o.hw.height << ", " << stats.pass_count()
            << " passes, " << r.transparency.layers << " transparency layers, " << ms << " ms, color_hash "
            << hash << (o.out.empty() ? "" : ", wrote " + o.out) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(std::cerr);
    return 2;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "render") return render(argc, argv);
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
