// onyx_peer: the same command streams through onyx and through Mesa (OSMesa: llvmpipe or
// softpipe) in one run: the speed of both and the agreement of their pixels
// (bench/README.md, "The peer harness", docs/arithmetic.md "The peer agreement").
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "bench/peer/agreement.hpp"
#include "bench/peer/expectations.hpp"
#include "bench/peer/gl_executor.hpp"
#include "bench/peer/workloads.hpp"
#include "io/cli.hpp"
#include "io/image_io.hpp"
#include "io/stats_json.hpp"
#include "pipeline/api.hpp"

namespace onyx::peer {
namespace {

constexpr const char* kProgram = "onyx_peer";

constexpr const char* kUsage = R"(usage: onyx_peer [options]

Runs each workload's command stream (an onyx trace, recorded once and decoded once) through onyx
and through Mesa's OSMesa, times both (execution only: every timed run starts from a new context
with its buffers cleared, runs the untimed setup stream, then the timed body stream and a finish),
and compares the colour, stencil and Z buffers read back from both. Prints a Markdown table and
writes a JSON array, one object per workload.

options:
  --size N | WxH        framebuffer size (default 1024x1024)
  --threads N           onyx's tile workers (hw.threads) and llvmpipe's LP_NUM_THREADS (default 2)
  --runs N              timed runs per side and workload; the median is reported (default 5)
  --workloads LIST      comma-separated: W1 W2 W3 W4 W4b W5 W5b W6 W7 (every W7-*) W7-shadows
                        W7-brdf W7-mirrors W7-frosted F1 L1 L2 (default: all)
  --trace FILE          also run an onyx trace file (onyx render --trace), whole, as a workload;
                        a call outside the GL subset stops the run naming its line (repeatable)
  --agreement-only      no timing: one run per side, the agreement only
  --json PATH           where the JSON goes (default out/peer.json)
  --driver NAME         llvmpipe (default) or softpipe (GALLIUM_DRIVER)
  --check               exit 1 unless every workload's agreement is what docs/arithmetic.md
                        ("The peer agreement") explains: stencil identical, colour and Z within
                        the bounds of the difference classes named there (the peer_agreement ctest)
  --dump-dir DIR        write each workload's colour from both sides and their difference map
                        (DIR/NAME.onyx.png, .mesa.png, .diff.png)
  -h, --help            this text

Exit status: 0, 1 on an error (a call outside the GL subset, a failed --check), 2 on a usage error.
)";

struct Options {
  int width = 1024, height = 1024;
  int threads = 2;
  int runs = 5;
  std::vector<std::string> workloads;
  std::vector<std::string> traces;
  bool agreement_only = false;
  bool check = false;
  std::string json = "out/peer.json";
  std::string dump_dir;
  MesaDriver driver = MesaDriver::Llvmpipe;
};

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

Options parse(int argc, char** argv) {
  Options o;
  bool named = false;
  for (cli::ArgReader a(kProgram, argc, argv, 1, {"--trace"}); a.next();) {
    if (a.is_help()) {
      std::cout << kUsage;
      std::exit(0);
    } else if (a.is("--size")) {
      const std::string v = a.value();
      const auto x = v.find('x');
      if (x == std::string::npos) {
        o.width = o.height = cli::parse_int(kProgram, "--size", v, 1, HardwareConfig::kMaxDimension);
      } else {
        o.width = cli::parse_int(kProgram, "--size (width)", v.substr(0, x), 1, HardwareConfig::kMaxDimension);
        o.height = cli::parse_int(kProgram, "--size (height)", v.substr(x + 1), 1, HardwareConfig::kMaxDimension);
      }
    } else if (a.is("--threads")) {
      o.threads = a.int_value(1, 64);
    } else if (a.is("--runs")) {
      o.runs = a.int_value(1, 1000);
    } else if (a.is("--workloads")) {
      const std::string v = a.value();
      try {
        o.workloads = resolve_workload_names(split_commas(v));
      } catch (const Error& e) {
        a.error(std::string("--workloads: ") + e.what());
      }
      if (o.workloads.empty()) a.error("--workloads '" + v + "' names no workload");
      named = true;
    } else if (a.is("--trace")) {
      o.traces.push_back(a.value());
    } else if (a.is("--agreement-only")) {
      o.agreement_only = true;
    } else if (a.is("--check")) {
      o.check = true;
    } else if (a.is("--json")) {
      o.json = a.value();
    } else if (a.is("--dump-dir")) {
      o.dump_dir = a.value();
    } else if (a.is("--driver")) {
      const std::string v = a.value();
      const auto d = parse_enum<MesaDriver>(v);
      if (!d) a.error("--driver '" + v + "': expected one of " + enum_name_list<MesaDriver>());
      o.driver = *d;
    } else {
      a.unknown();
    }
  }
  // Traces alone run only the traces; neither: every workload.
  if (!named && o.traces.empty()) o.workloads = workload_names();
  return o;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

uint64_t hash_of(const Buffers& b) {
  uint64_t h = fnv1a64(b.color.rgba8.data(), b.color.rgba8.size());
  h ^= fnv1a64(b.depth.values.data(), b.depth.values.size() * sizeof(uint32_t)) * 3;
  h ^= fnv1a64(b.stencil.values.data(), b.stencil.values.size() * sizeof(uint16_t)) * 5;
  return h;
}

// ---- the onyx side ----
struct OnyxRun {
  Buffers buffers;
  std::vector<std::string> warnings;
  double seconds = 0.0;
};

OnyxRun run_onyx(const Workload& w, const HardwareConfig& hw, bool timed) {
  OnyxRun r;
  Context ctx(hw);
  if (timed) {
    // A new Context allocates its buffers on first use; clear them all first (to what they hold
    // new: colour 0, Z 1, stencil 0, accumulation 0), so the timed run does not page them in.
    ctx.clear(kClearColor | kClearDepth | (hw.stencil_bits > 0 ? kClearStencil : 0u) |
              (hw.accum_format != AccumFormat::None ? kClearAccum : 0u));
    ctx.finish();
  }
  r.warnings = replay_calls(w.setup, ctx);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::string> more = replay_calls(w.body, ctx);  // ends with finish()
  r.seconds = seconds_since(t0);
  r.warnings.insert(r.warnings.end(), more.begin(), more.end());
  r.buffers.color = ctx.read_color(0);
  r.buffers.depth = ctx.read_depth(0);
  r.buffers.stencil = ctx.read_stencil();
  return r;
}

// ---- the GL side ----
void run_calls(const DecodedTrace& t, GlExecutor& gl, bool checked) {
  for (const TraceCall& c : t.calls) {
    apply_trace_call(t.name, c, gl);
    if (checked) {
      try {
        gl.check_gl_error();
      } catch (const Error& e) {
        throw Error(t.name + ":" + std::to_string(c.line) + ": " + c.name + ": " + e.what());
      }
    }
  }
  gl.finish();
}

struct MesaRun {
  Buffers buffers;
  std::vector<std::string> warnings;
  double seconds = 0.0;
};

MesaRun run_mesa(const Workload& w, GlExecutor& gl, const MesaContext& mesa, bool checked) {
  MesaRun r;
  gl.reset();
  run_calls(w.setup, gl, checked);
  const auto t0 = std::chrono::steady_clock::now();
  run_calls(w.body, gl, checked);  // ends with glFinish
  r.seconds = seconds_since(t0);
  r.warnings = gl.query_warnings();
  r.buffers.color = mesa.read_color();
  r.buffers.depth = mesa.read_depth();
  r.buffers.stencil = mesa.read_stencil();
  return r;
}

// ---- one workload ----
struct Row {
  Workload* w = nullptr;
  HardwareConfig hw;
  Agreement agreement;
  std::vector<double> onyx_s, mesa_s;
  bool repeatable = true;  // every timed run left the agreement run's buffers, on both sides
  std::vector<std::string> onyx_warnings, mesa_warnings;
  std::vector<std::string> check_failures;
  std::string renderer;
};

Row run_workload(Workload& w, const HardwareConfig& hw, const Options& o) {
  Row row;
  row.w = &w;
  row.hw = hw;
  MesaContext mesa(hw.width, hw.height);
  GlExecutor gl(hw, mesa);
  row.renderer = mesa.renderer();
  const OnyxRun onyx0 = run_onyx(w, hw, false);
  const MesaRun mesa0 = run_mesa(w, gl, mesa, true);
  row.agreement = compare(onyx0.buffers, mesa0.buffers);
  row.onyx_warnings = onyx0.warnings;
  row.mesa_warnings = mesa0.warnings;
  if (!o.dump_dir.empty()) {
    std::filesystem::create_directories(o.dump_dir);
    std::string base = o.dump_dir + "/" + std::filesystem::path(w.name).filename().string();
    write_color_image(base + ".onyx.png", onyx0.buffers.color, true);
    write_color_image(base + ".mesa.png", mesa0.buffers.color, true);
    write_color_image(base + ".diff.png", difference_image(onyx0.buffers.color, mesa0.buffers.color));
  }
  if (!o.agreement_only) {
    const uint64_t onyx_hash = hash_of(onyx0.buffers), mesa_hash = hash_of(mesa0.buffers);
    // Alternating, so that a change in the machine's load falls on both sides alike.
    for (int i = 0; i < o.runs; ++i) {
      const OnyxRun a = run_onyx(w, hw, true);
      row.onyx_s.push_back(a.seconds);
      row.repeatable &= hash_of(a.buffers) == onyx_hash;
      const MesaRun b = run_mesa(w, gl, mesa, false);
      row.mesa_s.push_back(b.seconds);
      row.repeatable &= hash_of(b.buffers) == mesa_hash;
    }
  }
  if (o.check) row.check_failures = check_agreement(w, onyx0.buffers, mesa0.buffers, row.agreement);
  return row;
}

// ---- output ----
std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
std::string share(double v) { return fixed(100.0 * v, v < 1.0 && v > 0.9999 ? 4 : 2) + "%"; }
std::string rate_text(double v) { return v >= 100 ? fixed(v, 1) : v >= 1 ? fixed(v, 2) : fixed(v, 3); }

nlohmann::json row_json(const Row& r, const Options& o, const std::string& renderer) {
  const Workload& w = *r.w;
  const Agreement& g = r.agreement;
  nlohmann::json j;
  j["workload"] = w.name;
  j["description"] = w.description;
  j["unit"] = unit_name(w.unit);
  if (o.agreement_only) {
    j["onyx"] = j["mesa"] = j["ratio"] = nullptr;
  } else {
    const double os = median(r.onyx_s), ms = median(r.mesa_s);
    j["onyx"] = rate_of(w, os);
    j["mesa"] = rate_of(w, ms);
    j["ratio"] = speed_of(w, os) / speed_of(w, ms);  // > 1: onyx is faster
    j["onyx_seconds"] = r.onyx_s;
    j["mesa_seconds"] = r.mesa_s;
    j["repeatable"] = r.repeatable;
  }
  j["identical_share"] = g.identical_share;
  j["within_1lsb_share"] = g.within_1lsb_share;
  j["max_diff"] = g.max_diff;
  j["color_values"] = g.color_values;
  j["color_pixels_differing"] = g.color_pixels_differing;
  j["color_diff_histogram"] = {{"0", g.color_histogram[0]},    {"1", g.color_histogram[1]},
                               {"2", g.color_histogram[2]},    {"3-7", g.color_histogram[3]},
                               {"8-63", g.color_histogram[4]}, {"64+", g.color_histogram[5]}};
  j["stencil_identical_share"] = g.stencil_identical_share;
  j["stencil_max_diff"] = g.stencil_max_diff;
  j["stencil_pixels_differing"] = g.stencil_pixels_differing;
  j["depth_identical_share"] = g.depth_identical_share;
  j["depth_within_1lsb_share"] = g.depth_within_1lsb_share;
  j["depth_max_diff"] = g.depth_max_diff;
  j["onyx_query_warnings"] = r.onyx_warnings;
  j["mesa_query_warnings"] = r.mesa_warnings;
  j["threads"] = o.threads;
  j["width"] = r.hw.width;
  j["height"] = r.hw.height;
  j["runs"] = o.agreement_only ? 1 : o.runs;
  j["driver"] = std::string(to_string(o.driver));
  j["renderer"] = renderer;
  if (o.check) j["check_failures"] = r.check_failures;
  return j;
}

void print_table(const std::vector<Row>& rows, const Options& o, const std::string& renderer) {
  std::cout << "\n" << renderer << "; onyx hw.threads = LP_NUM_THREADS = " << o.threads;
  if (!o.agreement_only) std::cout << "; median of " << o.runs << " runs; ratio > 1: onyx is faster";
  std::cout
      << "\n\n| workload | size | unit | onyx | Mesa | ratio | colour identical | colour within 1 LSB | colour max "
         "| stencil identical | stencil max | Z identical | Z within 1 LSB | Z max |\n"
         "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const Row& r : rows) {
    const Workload& w = *r.w;
    const Agreement& g = r.agreement;
    std::cout << "| " << w.name << " | " << r.hw.width << "x" << r.hw.height << " | " << unit_name(w.unit) << " | ";
    if (o.agreement_only) {
      std::cout << "- | - | - | ";
    } else {
      const double os = median(r.onyx_s), ms = median(r.mesa_s);
      std::cout << rate_text(rate_of(w, os)) << " | " << rate_text(rate_of(w, ms)) << " | "
                << fixed(speed_of(w, os) / speed_of(w, ms), 2) << " | ";
    }
    std::cout << share(g.identical_share) << " | " << share(g.within_1lsb_share) << " | " << g.max_diff << " | "
              << share(g.stencil_identical_share) << " | " << g.stencil_max_diff << " | "
              << share(g.depth_identical_share) << " | " << share(g.depth_within_1lsb_share) << " | "
              << g.depth_max_diff << " |\n";
  }
  for (const Row& r : rows) {
    if (!r.repeatable) std::cout << "\nwarning: " << r.w->name << ": a timed run left other buffers than the first\n";
    if (!r.mesa_warnings.empty())
      std::cout << "\nnote: " << r.w->name << ": " << r.mesa_warnings.size()
                << " of Mesa's occlusion query results differ from the recording's (first: " << r.mesa_warnings[0]
                << ")\n";
    for (const std::string& f : r.check_failures) std::cout << "\ncheck failed: " << r.w->name << ": " << f << "\n";
  }
}

int run(const Options& o) {
  set_mesa_environment(o.driver, o.threads);
  const HardwareConfig hw = peer_hardware(o.width, o.height, o.threads);
  std::vector<Workload> workloads;
  for (const std::string& name : o.workloads) workloads.push_back(make_workload(name, hw));
  for (const std::string& path : o.traces) workloads.push_back(trace_workload(path));
  std::vector<Row> rows;
  std::string renderer;
  for (Workload& w : workloads) {
    HardwareConfig whw = w.body.hardware;  // the recorded hardware, with --threads
    whw.threads = o.threads;
    std::cerr << kProgram << ": " << w.name << " (" << w.body.calls.size() << " calls)\n";
    rows.push_back(run_workload(w, whw, o));
    renderer = rows.back().renderer;
  }
  nlohmann::json all = nlohmann::json::array();
  for (const Row& r : rows) all.push_back(row_json(r, o, renderer));
  const std::filesystem::path json_path(o.json);
  if (json_path.has_parent_path()) std::filesystem::create_directories(json_path.parent_path());
  write_json_file(o.json, all);
  print_table(rows, o, renderer);
  std::cout << "\nwrote " << o.json << "\n";
  for (const Row& r : rows)
    if (!r.check_failures.empty()) return 1;
  return 0;
}

}  // namespace
}  // namespace onyx::peer

int main(int argc, char** argv) {
  onyx::keep_freed_memory_mapped();
  const onyx::peer::Options o = onyx::peer::parse(argc, argv);
  try {
    return onyx::peer::run(o);
  } catch (const std::exception& e) {
    std::cerr << onyx::peer::kProgram << ": " << e.what() << "\n";
    return 1;
  }
}
