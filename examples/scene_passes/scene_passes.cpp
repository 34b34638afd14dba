// scene_passes SCENE [KEY=VALUE...]: a glTF scene (a file, or a bundled name) rendered by onyx's
// frame with --set style settings, at 256x256 with the hardware fitted to it as onyx render
// fits it; prints the passes by kind, the specular images and the colour hash as JSON.
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "io/image_io.hpp"
#include "io/stats_json.hpp"
#include "scenes/bundled.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/frame/settings.hpp"

int main(int argc, char** argv) {
  using namespace onyx;
  if (argc < 2) {
    std::cerr << "usage: scene_passes SCENE [KEY=VALUE...]\n";
    return 2;
  }
  try {
    const Scene scene = load_gltf(resolve_scene(argv[1]));
    RenderSettings settings;
    for (int i = 2; i < argc; ++i) {
      const std::string kv = argv[i];
      const size_t eq = kv.find('=');
      if (eq == std::string::npos) throw Error("expected KEY=VALUE, got '" + kv + "'");
      apply_setting(settings, kv.substr(0, eq), kv.substr(eq + 1));
    }
    HardwareConfig hw;
    hw.width = hw.height = 256;
    hw = fit_hardware(hw, frame_requirements(scene, settings, hw.width, hw.height), {});
    Context ctx(hw);
    const SceneRenderResult r = render_scene(ctx, scene, settings);
    const ColorImage img = ctx.read_color(0);
    nlohmann::json j;
    j["scene"] = argv[1];
    j["passes"] = passes_json(ctx.stats());
    j["specular_images"] = r.specular.images;
    j["color_hash"] = hex64(fnv1a64(img.data(), img.bytes()));
    std::cout << j.dump(2) << "\n";
  } catch (const Error& e) {
    std::cerr << "scene_passes: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
