// onyx-view: the window onto the emulated pipeline (`onyx view` runs it). Options as onyx
// render's where they mean the same; the scene is loaded and the script checked before the
// window opens, so a bad argument or a bad script line fails without a display.
#include <fstream>
#include <iostream>

#include "io/cli.hpp"
#include "pipeline/api.hpp"
#include "techniques/frame/settings.hpp"
#include "tools/view/app.hpp"

namespace {

using namespace onyx;

constexpr const char* kUsage = R"(usage: onyx view [SCENE] [options]

A window onto the emulated pipeline: SCENE (a bundled scene name, or a .gltf/.glb file; default
bathroom) drawn by onyx's pipeline, live. The image area shows colour buffer 0, 1:1; the panel
beside it has the frame's figures (those of --stats), every --set key and the hardware budget,
and the pass browser. While nothing moves the frame keeps adding antialiasing and soft-shadow
samples through the accumulation buffer up to their settings' counts; any change restarts at one.
The exposure (lighting.exposure=auto) is metered when the session starts, when a setting changes
and on M, and kept while the camera moves; lighting.exposure=VALUE fixes it.

options:
  --width N, --height N   the image size (default 640 wide; the height from the scene camera's
                          aspectRatio, as onyx render's, or 480 without one; a size given whole
                          is kept, the camera's vertical field of view with it)
  --set KEY=VALUE         a setting, as onyx render's (repeatable, each key once; onyx settings)
  --hw KEY=VALUE          pin a hardware key (repeatable); unpinned keys fit what the frame needs
  --camera N              look through the scene's camera N
  --threads N, --tile N   tile worker threads and tile size (as onyx render's)
  --samples N             the refinement budget: aa.samples=N unless --set gives aa.samples
                          (default 8; 1 for none)
  --script FILE           run the actions of FILE and exit (tests, demos; the actions are listed
                          in docs/view.md): every line is checked first, a bad one is an error
                          naming FILE:LINE
  -h, --help              this text

mouse and keys (over the image):
  left drag    orbit about the target         C          left drag moves the clipping surface
  right drag   look around                    P          pause on the frame: the pass browser
  middle drag  pan                            left/right step through the passes (paused)
  wheel        towards or away from the target  click    inspect a pixel (paused)
  W A S D      walk forward, left, back, right   H        the overlay on or off
  Q E          down, up                        Escape   quit
                                               M        meter the exposure again

The picture a complete frame shows is the one `onyx render` draws with the arguments the Frame
tab prints (and the script's `command` action writes).
)";

[[noreturn]] void usage_error(const std::string& msg) { cli::usage_error("onyx view", msg); }

void add_once(view::KeyValues& kv, const std::string& key, const std::string& value, const char* option) {
  for (const auto& [k, v] : kv)
    if (k == key) usage_error(std::string(option) + " " + key + " is given twice; give each key once");
  kv.emplace_back(key, value);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    view::ViewOptions o;
    std::string script_file;
    // argv[1] may be "view" (onyx view runs this program with its own arguments).
    const int first = argc > 1 && std::string(argv[1]) == "view" ? 2 : 1;
    for (cli::ArgReader a("onyx view", argc, argv, first, {"--set", "--hw"}); a.next();) {
      if (a.is_help()) {
        std::cout << kUsage;
        return 0;
      } else if (a.is("--width")) o.width = a.int_value(16, 4096), o.width_given = true;
      else if (a.is("--height")) o.height = a.int_value(16, 4096), o.height_given = true;
      else if (a.is("--set")) {
        const auto [k, v] = a.key_value();
        RenderSettings trial;
        apply_setting(trial, k, v);
        const std::string why = setting_not_read(k, kReadByScenes);
        if (!why.empty()) usage_error(why);
        add_once(o.sets, k, v, "--set");
      } else if (a.is("--hw")) {
        const auto [k, v] = a.key_value();
        if (k == "width" || k == "height") usage_error("--hw " + k + ": the image size is --width/--height");
        HardwareConfig trial;
        trial.set(k, v);
        add_once(o.hw_sets, k, v, "--hw");
      } else if (a.is("--threads")) add_once(o.hw_sets, "threads", std::to_string(a.int_value(0, 256)), "--threads");
      else if (a.is("--tile")) add_once(o.hw_sets, "tile_size", std::to_string(a.int_value(8, 256)), "--tile");
      else if (a.is("--camera")) add_once(o.sets, "camera.index", std::to_string(a.int_value(0, 1 << 20)), "--camera");
      else if (a.is("--samples")) o.samples = a.int_value(1, 256);
      else if (a.is("--script")) script_file = a.value();
      else if (a.positional() && o.scene.empty()) o.scene = a.arg();
      else a.unknown("view");
    }
    if (o.scene.empty()) o.scene = "bathroom";
    std::vector<view::Action> script;
    if (!script_file.empty()) {
      std::ifstream in(script_file);
      if (!in) usage_error("--script '" + script_file + "': cannot be read");
      script = view::parse_script(in, script_file);
    }
    view::Session session(o);
    for (const std::string& w : session.scene().warnings)
      std::cerr << "onyx view: warning: " << o.scene << ": " << w << "\n";
    std::cout << "onyx view: " << o.scene << ": " << session.size_line() << "\n" << std::flush;
    return view::run_app(session, std::move(script), !script_file.empty());
  } catch (const Error& e) {
    std::cerr << "onyx view: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "onyx view: internal error: " << e.what() << "\n";
    return 3;
  }
}
