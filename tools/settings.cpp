#include "tools/settings.hpp"

#include <charconv>
#include <cstdlib>

#include "framebuffer/error.hpp"

namespace onyx {
namespace {

bool parse_int(const std::string& v, int& out) {
  auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
  return ec == std::errc() && p == v.data() + v.size();
}

bool parse_on_off(const std::string& key, const std::string& v) {
  if (v == "on") return true;
  if (v == "off") return false;
  throw Error("--set " + key + ": expected on or off, got '" + v + "'");
}

std::string method_list() {
  std::string s;
  for (TransparencyMethod m : all_transparency_methods()) {
    if (!s.empty()) s += '|';
    s += to_string(m);
  }
  return s;
}

}  // namespace

TransparencyMethod RenderSettings::effective_method() const {
  if (method_set) return method;
  if (order == "front-to-back") return ftb;
  return two_pass ? TransparencyMethod::Btf2 : TransparencyMethod::Btf1;
}

TransparencyOptions RenderSettings::transparency_options() const {
  TransparencyOptions o;
  o.method = effective_method();
  o.max_iterations = max_iterations;
  o.shrink = shrink;
  return o;
}

const std::map<std::string, std::string>& setting_help() {
  static const std::map<std::string, std::string> help{
      {"transparency.method",
       method_list() + " (default btf2). btf2/btf1: back to front with the DZ buffer, two passes or one "
       "(one needs 2 colour buffers); ftb-dz/ftb-tz/ftb-copy: front to back, opaque depth redrawn / in the "
       "TZ buffer's STATIC / copied each iteration (tz and copy need --hw depth_buffers=3); dual-peel: "
       "min-max peeling (needs --hw color_format=rgba32f); wboit: weighted blended OIT, one pass, "
       "approximate (rgba32f); reference: every fragment captured and composited on the CPU"},
      {"transparency.max_iterations", "upper bound on peeling iterations, 1..255 (default 16)"},
      {"transparency.shrink", "on (default) or off: the shrinking stencil area of section 3.3.2"},
      {"transparency.variant", "demo: two-pass (default) or one-pass; the same as method btf2 / btf1"},
      {"transparency.order", "demo: back-to-front (default) or front-to-back (with transparency.zbuffer)"},
      {"transparency.zbuffer", "demo, front-to-back: tz (default), dz or dz-copy; the same as method ftb-tz / ftb-dz / ftb-copy"},
      {"clip.surface", "scenes: the mesh used as a clipping surface (chapter 8), or none; default: the mesh the "
                       "scene marks with extras.onyx.clip_surface, if any"},
      {"clip.mode", "scenes: clip (default: the geometry in front of the clip surface is removed) or transparent "
                    "(it is drawn transparent over the clip rendering: the transparency surface)"},
      {"clip.alpha", "scenes, clip.mode=transparent: opacity of the revealed geometry, 0..1 (default 0.3)"},
      {"clip.wireframe", "scenes: on (default) or off: draw the clip surface as lines afterwards"},
      {"demo.wireframe", "on or off (default off): outline the transparent quads with lines"},
      {"demo.texture", "off (default), checker, or an image file (PNG, EXR, ...): texture the floor"},
      {"demo.fog", "off (default), linear, exp or exp2: fog on the eye distance"},
      {"demo.lighting", "off (default), gouraud or per-pixel: a spot light and a sun, Blinn specular"},
  };
  return help;
}

void apply_setting(RenderSettings& s, const std::string& key, const std::string& value) {
  if (key == "transparency.method") {
    if (!parse_transparency_method(value, s.method))
      throw Error("--set transparency.method: expected one of " + method_list() + ", got '" + value + "'");
    s.method_set = true;
  } else if (key == "transparency.variant") {
    if (value == "two-pass") s.two_pass = true;
    else if (value == "one-pass") s.two_pass = false;
    else throw Error("--set transparency.variant: expected two-pass or one-pass, got '" + value + "'");
  } else if (key == "transparency.max_iterations") {
    int n = 0;
    if (!parse_int(value, n) || n < 1 || n > 255)
      throw Error("--set transparency.max_iterations: expected an integer in 1..255, got '" + value + "'");
    s.max_iterations = n;
  } else if (key == "transparency.shrink") {
    s.shrink = parse_on_off(key, value);
  } else if (key == "transparency.order") {
    if (value != "back-to-front" && value != "front-to-back")
      throw Error("--set transparency.order: expected back-to-front or front-to-back, got '" + value + "'");
    s.order = value;
  } else if (key == "transparency.zbuffer") {
    if (value == "tz") s.ftb = TransparencyMethod::FtbTz;
    else if (value == "dz") s.ftb = TransparencyMethod::FtbDz;
    else if (value == "dz-copy") s.ftb = TransparencyMethod::FtbCopy;
    else throw Error("--set transparency.zbuffer: expected tz, dz or dz-copy, got '" + value + "'");
  } else if (key == "clip.surface") {
    if (value.empty()) throw Error("--set clip.surface: expected a mesh name or none");
    s.clip_surface = value;
  } else if (key == "clip.mode") {
    if (value != "clip" && value != "transparent")
      throw Error("--set clip.mode: expected clip or transparent, got '" + value + "'");
    s.clip_mode = value;
  } else if (key == "clip.alpha") {
    char* end = nullptr;
    const double a = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !(a >= 0.0 && a <= 1.0))
      throw Error("--set clip.alpha: expected a number in 0..1, got '" + value + "'");
    s.clip_alpha = static_cast<float>(a);
  } else if (key == "clip.wireframe") {
    s.clip_wireframe = parse_on_off(key, value);
  } else if (key == "demo.wireframe") {
    s.wireframe = parse_on_off(key, value);
  } else if (key == "demo.texture") {
    s.texture = value == "off" ? "" : value;
  } else if (key == "demo.fog") {
    if (value != "off" && value != "linear" && value != "exp" && value != "exp2")
      throw Error("--set demo.fog: expected off, linear, exp or exp2, got '" + value + "'");
    s.fog = value;
  } else if (key == "demo.lighting") {
    if (value != "off" && value != "gouraud" && value != "per-pixel")
      throw Error("--set demo.lighting: expected off, gouraud or per-pixel, got '" + value + "'");
    s.lighting = value;
  } else {
    std::string known;
    for (const auto& [k, h] : setting_help()) known += (known.empty() ? "" : ", ") + k;
    throw Error("--set: unknown setting '" + key + "' (known: " + known + ")");
  }
}

}  // namespace onyx
