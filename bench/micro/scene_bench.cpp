// (6) Scene benchmarks (bench/micro/scene_bench.hpp; bench/README.md, "Scene benchmarks").
#include "bench/micro/scene_bench.hpp"

#include <cstdlib>
#include <deque>
#include <filesystem>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "pipeline/api.hpp"
#include "scenes/bundled.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/frame_figures.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/frame/settings.hpp"

namespace onyx::bench {

const char* const kSceneOptionsHelp = R"(scene benchmarks (BM_Scene/SCENE/VARIANT; bench/README.md):
  --scene FILE.gltf|FILE.glb   benchmark this scene too, named by its file's stem (repeatable)
  --scene-size N|WxH           the image size (default: ONYX_SCENE_SIZE, else 256)
  --hw KEY=VALUE               the hardware budget of every scene benchmark, pinned as onyx
                               render --hw pins it (repeatable, each key once; a variant's own
                               key wins)
  --set KEY=VALUE              a base setting of every scene benchmark (as --hw)
)";

namespace {

// One scene benchmark: the scene, its settings and fitted hardware, and the command line of the
// same frame.
struct SceneCase {
  const Scene* scene = nullptr;
  RenderSettings settings;
  HardwareConfig hw;
  std::string command;  // onyx render ...
};

// A variant of the named set: its name (KEY:VALUE) and what it sets over the base.
struct Variant {
  std::string name;
  KeyValues sets, hw;
};

[[noreturn]] void option_error(const std::string& msg) { throw Error(msg); }

std::pair<std::string, std::string> key_value(const std::string& option, const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == 0 || eq == std::string::npos) option_error(option + " expects KEY=VALUE, got '" + text + "'");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

// One side of a size, 1..kMaxDimension, or 0.
int size_side(const std::string& text) {
  size_t used = 0;
  long v = 0;
  try {
    v = std::stol(text, &used);
  } catch (const std::exception&) {
    return 0;
  }
  return used == text.size() && v >= 1 && v <= HardwareConfig::kMaxDimension ? static_cast<int>(v) : 0;
}

// `kv` added to `list`; a key given twice is refused (each option once, as onyx's commands).
void add_once(const std::string& option, KeyValues& list, const std::pair<std::string, std::string>& kv) {
  for (const auto& [k, v] : list)
    if (k == kv.first)
      option_error(option + " " + k + " is given twice ('" + v + "', then '" + kv.second + "'); give each key once");
  list.push_back(kv);
}

// "N" (N x N) or "WxH".
void parse_size(const std::string& option, const std::string& text, int& width, int& height) {
  const size_t x = text.find('x');
  width = size_side(x == std::string::npos ? text : text.substr(0, x));
  height = x == std::string::npos ? width : size_side(text.substr(x + 1));
  if (width == 0 || height == 0)
    option_error(option + " expects N or WxH, each 1.." + std::to_string(HardwareConfig::kMaxDimension) + ", got '" +
                 text + "'");
}

// `over` set on top of `base`: a key of both takes over's value, in base's place.
KeyValues merged(KeyValues base, const KeyValues& over) {
  for (const auto& [k, v] : over) {
    bool found = false;
    for (auto& kv : base)
      if (kv.first == k) kv.second = v, found = true;
    if (!found) base.emplace_back(k, v);
  }
  return base;
}

// A word of a shell command line, quoted when it needs to be.
std::string shell_word(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.,:/=+@") ==
                        std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The named set for a scene of these contents.
std::vector<Variant> variants_of(const SceneContents& c) {
  std::vector<Variant> v{{"defaults", {}, {}}};
  if (c.specular_faces > 0)
    for (int d = 1; d <= 4; ++d)
      v.push_back({"reflection.depth:" + std::to_string(d), {{"reflection.depth", std::to_string(d)}}, {}});
  if (c.blended_meshes > 0)
    for (const TransparencyMethod m : enum_values<TransparencyMethod>()) {
      const std::string name(to_string(m));
      v.push_back({"transparency.method:" + name, {{"transparency.method", name}}, {}});
    }
  if (c.lights > 0)
    for (const ShadowMethod m : enum_values<ShadowMethod>()) {
      const std::string name(to_string(m));
      v.push_back({"shadows.method:" + name, {{"shadows.method", name}}, {}});
    }
  for (const int n : {2, 3})  // DZ and TZ
    v.push_back({"hw.depth_buffers:" + std::to_string(n), {}, {{"depth_buffers", std::to_string(n)}}});
  return v;
}

// The case of one variant: settings and hardware as `onyx render` makes them from the same
// options (the configuration given, fitted to the frame's requirements but for the keys given).
SceneCase make_case(const Scene& scene, const std::string& scene_arg, const SceneBenchOptions& opt,
                    const Variant& var) {
  SceneCase c;
  c.scene = &scene;
  const KeyValues sets = merged(opt.sets, var.sets), hw_sets = merged(opt.hw, var.hw);
  c.command = "onyx render " + shell_word(scene_arg) + " --width " + std::to_string(opt.width) + " --height " +
              std::to_string(opt.height);
  for (const auto& [k, v] : sets) {
    apply_setting(c.settings, k, v);
    c.command += " --set " + shell_word(k + "=" + v);
  }
  HardwareConfig hw;
  hw.width = opt.width;
  hw.height = opt.height;
  std::vector<std::string> pinned;
  for (const auto& [k, v] : hw_sets) {
    hw.set(k, v);
    pinned.push_back(k);
    c.command += " --hw " + shell_word(k + "=" + v);
  }
  hw.validate();
  c.hw = fit_hardware(hw, frame_requirements(scene, c.settings, hw.width, hw.height), pinned);
  c.hw.validate();
  return c;
}

// One frame of the case in a new Context, made and destroyed untimed: with `state`, the timer
// (paused on entry) runs over render_scene and read_color only. Returns the frame's figures.
std::vector<FrameFigure> render_frame(const SceneCase& c, benchmark::State* state) {
  auto ctx = std::make_unique<Context>(c.hw);
  if (state) state->ResumeTiming();
  const SceneRenderResult r = render_scene(*ctx, *c.scene, c.settings);
  ctx->read_color(0);
  if (state) state->PauseTiming();
  return frame_figures(r, ctx->stats(), ctx->config());
}

// The first figure of `now` that differs from `want`, as a message; empty when none does.
std::string first_change(const std::vector<FrameFigure>& want, const std::vector<FrameFigure>& now) {
  for (size_t i = 0; i < want.size(); ++i)
    if (now[i].value != want[i].value)
      return "the frame's " + want[i].name + " changed between iterations: " + std::to_string(want[i].value) +
             ", then " + std::to_string(now[i].value);
  return "";
}

// One frame untimed first (the buffers and the workers warmed up, as the micro benchmarks do):
// its figures are the counters, and every timed frame must count the same (the frame is
// deterministic), or the benchmark fails. A frame the hardware refuses fails it with the message.
void run_scene(benchmark::State& state, const SceneCase& c) {
  state.SetLabel(c.command);
  std::vector<FrameFigure> figures;
  try {
    figures = render_frame(c, nullptr);
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  for (const FrameFigure& f : figures) state.counters[f.name] = f.value;
  std::string error;
  for (auto _ : state) {
    state.PauseTiming();
    try {
      error = first_change(figures, render_frame(c, &state));
    } catch (const Error& e) {
      error = e.what();
    }
    if (!error.empty()) break;
    state.ResumeTiming();
  }
  if (!error.empty()) state.SkipWithError(error.c_str());
}

bool is_gltf_path(const std::string& s) {
  const std::string ext = std::filesystem::path(s).extension().string();
  return ext == ".gltf" || ext == ".glb";
}

}  // namespace

SceneBenchOptions parse_scene_options(int& argc, char** argv) {
  SceneBenchOptions opt;
  if (const char* env = std::getenv("ONYX_SCENE_SIZE"); env && *env)
    parse_size("ONYX_SCENE_SIZE", env, opt.width, opt.height);
  int out = 1;
  bool size_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    // --name=VALUE or --name VALUE; null when `a` is another option.
    auto value = [&](const std::string& name) -> const char* {
      if (a.rfind(name + "=", 0) == 0) return argv[i] + name.size() + 1;
      if (a != name) return nullptr;
      if (i + 1 >= argc) option_error(name + " needs a value");
      return argv[++i];
    };
    const char* v = nullptr;
    if ((v = value("--scene"))) opt.scenes.emplace_back(v);
    else if ((v = value("--scene-size"))) {
      if (size_given) option_error("--scene-size is given twice; give it once");
      size_given = true;
      parse_size("--scene-size", v, opt.width, opt.height);
    } else if ((v = value("--hw"))) {
      const auto kv = key_value("--hw", v);
      if (kv.first == "width" || kv.first == "height")
        option_error("--hw " + kv.first + ": give the size with --scene-size");
      add_once("--hw", opt.hw, kv);
    } else if ((v = value("--set"))) add_once("--set", opt.sets, key_value("--set", v));
    else argv[out++] = argv[i];
  }
  argc = out;
  argv[argc] = nullptr;
  return opt;
}

void register_scene_benchmarks(const SceneBenchOptions& opt) {
  static std::deque<Scene> scenes;  // the benchmarks hold pointers into both until the program ends
  static std::deque<SceneCase> cases;
  std::vector<std::pair<std::string, std::string>> named;  // (name, the argument onyx render takes)
  for (const std::string& n : bundled_scene_names()) named.emplace_back(n, n);
  for (const std::string& s : opt.scenes) {
    const std::string name = is_gltf_path(s) ? std::filesystem::path(s).stem().string() : s;
    resolve_scene(s);  // an unknown bundled name: the error lists the bundled scenes
    bool known = false;
    for (const auto& [n, arg] : named)
      if (n == name) {
        if (arg != s)
          option_error("--scene " + s + ": a scene named '" + name + "' is benchmarked already (" + arg + ")");
        known = true;
      }
    if (!known) named.emplace_back(name, s);
  }
  for (const auto& [name, arg] : named) {
    scenes.push_back(load_gltf(resolve_scene(arg)));
    const Scene& scene = scenes.back();
    RenderSettings base;
    for (const auto& [k, v] : opt.sets) apply_setting(base, k, v);
    for (const Variant& var : variants_of(scene_contents(scene, base, opt.width, opt.height))) {
      cases.push_back(make_case(scene, arg, opt, var));
      const SceneCase* c = &cases.back();
      benchmark::RegisterBenchmark(("BM_Scene/" + name + "/" + var.name).c_str(), [c](benchmark::State& state) {
        run_scene(state, *c);
      })->Unit(benchmark::kMillisecond);
    }
  }
}

}  // namespace onyx::bench
