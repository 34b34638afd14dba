// The built-in demo of `onyx render` until scenes land: an opaque checkered floor and box, and
// three interpenetrating transparent quads composited back to front with the DZ buffer
// (section 3.3.2). It exercises the stencil unit, two Z buffers, blending and (one-pass) the
// accumulation buffer's blending return.
#pragma once

#include <map>
#include <string>

#include "pipeline/context.hpp"
#include "techniques/back_to_front.hpp"
#include "techniques/front_to_back.hpp"

namespace onyx {

struct DemoSettings {
  bool two_pass = true;     // transparency.variant=two-pass|one-pass (back to front)
  std::string order = "back-to-front";  // transparency.order=back-to-front|front-to-back
  FrontToBackVariant ftb = FrontToBackVariant::Tz;  // transparency.zbuffer=dz|tz|dz-copy
  int max_iterations = 16;  // transparency.max_iterations
  bool wireframe = false;   // demo.wireframe=on|off: outline the transparent quads
  std::string texture;      // demo.texture=off|checker|FILE: texture the floor (modulate)
  std::string fog = "off";  // demo.fog=off|linear|exp|exp2
  std::string lighting = "off";  // demo.lighting=off|gouraud|per-pixel: a spot and a sun
};

// Known --set keys with their help text.
const std::map<std::string, std::string>& demo_setting_help();
// Applies one --set key=value; throws onyx::Error naming the key or value.
void apply_demo_setting(DemoSettings& s, const std::string& key, const std::string& value);

struct DemoResult {
  BackToFrontResult transparency;  // layers and drawn per iteration, whichever order ran
};

// Renders one frame into ctx (colour buffer 0).
DemoResult render_demo(Context& ctx, const DemoSettings& s);

}  // namespace onyx
