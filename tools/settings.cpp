#include "tools/settings.hpp"

#include <charconv>
#include <cstdio>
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

std::string format_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

double parse_number(const std::string& key, const std::string& v, double lo, double hi) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(x >= lo && x <= hi))
    throw Error("--set " + key + ": expected a number in " + format_number(lo) + ".." + format_number(hi) + ", got '" + v +
                "'");
  return x;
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
      {"specular.enabled", "scenes: on (default) or off: the specular images of mirrors, partially specular and "
                           "refractive faces (chapter 3); off draws every face with its own look"},
      {"reflection.depth", "scenes: levels of specular images (reflections of reflections, refractions), 0..8 "
                           "(default 2: a refracting slab needs 2, in and out); needs depth <= 2^stencil_bits - 1"},
      {"refraction.viewpoint", "scenes: tangent (default: the paraxial tangent law of appendix B) or snell (the camera "
                               "rotated by Snell's law about its view axis' hit point, the original implementation)"},
      {"refraction.correction", "scenes: image (default: the image_transform extension, a 3x3 map after projection, "
                                "depth kept), 4x4 (the map in the projection with zero Z scale: no Z-buffering in the "
                                "refracted image) or none (appendix A)"},
      {"translucency.samples", "scenes: stochastically sheared images per translucent face, accumulated, 1..1024 "
                               "(default 8; 1 = fog only; needs the accumulation buffer)"},
      {"translucency.shear", "scenes: multiplier m on each translucent material's shear_jitter, >= 0 (default 1)"},
      {"translucency.fog_max", "scenes: fog range beyond a translucent face in scene units, >= 0, or material "
                               "(default: each material's translucency_fog)"},
      {"shadows.enabled", "scenes: on (default) or off: shadow volumes per light (chapter 4), in every specular "
                          "image too (the recursive frame of chapter 5); not in clipped scenes (chapter 8)"},
      {"shadows.method", "scenes: capped (default: z-pass with the dissertation's cap where the camera is inside a "
                         "volume), zpass (no cap: wrong with the camera inside a volume) or zfail (Carmack's reverse, "
                         "capped volumes, an infinite far plane)"},
      {"shadows.two_sided", "scenes: off (default) or on: count both facings in one pass (the two_sided_stencil "
                            "extension)"},
      {"light_volumes.enabled", "scenes: on (default) or off: light reflected by mirrors and partially specular "
                                "faces and passed by glass, through their light volumes, with shadows before and after "
                                "the bounce (section 4.3; needs shadows.enabled); off: glass casts no shadow"},
      {"light_volumes.filter", "scenes: on (default) or off: a textured glass filters the light through it by its "
                               "texture projected from the light (figure 4.14)"},
      {"shadows.specular_bounces", "scenes: 0, 1 (default) or 2: how many mirror or partially specular bounces the "
                                   "light takes (with its shadows before, between and after them)"},
      {"light_volumes.clip_levels", "scenes: 2 (default) or 1: a twice-reflected light's volume is the intersection "
                                    "of both faces' volumes, or the last face's alone (cheaper, too much light)"},
      {"lighting.model", "scenes: blinn (default: GL's N.H lobe, the exponent from the material's roughness), phong "
                         "(R.V), fit-phong (the N.H lobe with k_s and n fitted to Ward's Gaussian at the material's "
                         "alpha = roughness^2, section 6.2) or ward (Ward's 1992 BRDF itself, per pixel by default)"},
      {"lighting.per_pixel", "scenes: auto (default: per pixel for lighting.model=ward, per vertex (Gouraud) "
                             "otherwise), on or off: the per_pixel_lighting extension"},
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
  } else if (key == "specular.enabled") {
    s.specular.enabled = parse_on_off(key, value);
  } else if (key == "reflection.depth") {
    int n = 0;
    if (!parse_int(value, n) || n < 0 || n > kMaxSpecularDepth)
      throw Error("--set reflection.depth: expected an integer in 0.." + std::to_string(kMaxSpecularDepth) + ", got '" +
                  value + "'");
    s.specular.depth = n;
  } else if (key == "refraction.viewpoint") {
    if (!parse_refraction_viewpoint(value, s.specular.viewpoint))
      throw Error("--set refraction.viewpoint: expected tangent or snell, got '" + value + "'");
  } else if (key == "refraction.correction") {
    if (!parse_refraction_correction(value, s.specular.correction))
      throw Error("--set refraction.correction: expected none, 4x4 or image, got '" + value + "'");
  } else if (key == "translucency.samples") {
    int n = 0;
    if (!parse_int(value, n) || n < 1 || n > 1024)
      throw Error("--set translucency.samples: expected an integer in 1..1024, got '" + value + "'");
    s.specular.translucency_samples = n;
  } else if (key == "translucency.shear") {
    s.specular.shear_scale = parse_number(key, value, 0.0, 1e6);
  } else if (key == "translucency.fog_max") {
    s.specular.fog_max = value == "material" ? -1.0 : parse_number(key, value, 0.0, 1e12);
  } else if (key == "shadows.enabled") {
    s.shadows.enabled = parse_on_off(key, value);
  } else if (key == "shadows.method") {
    if (!parse_shadow_method(value, s.shadows.method))
      throw Error("--set shadows.method: expected capped, zpass or zfail, got '" + value + "'");
  } else if (key == "shadows.two_sided") {
    s.shadows.two_sided = parse_on_off(key, value);
  } else if (key == "light_volumes.enabled") {
    s.light_volumes = parse_on_off(key, value);
  } else if (key == "light_volumes.filter") {
    s.light_filter = parse_on_off(key, value);
  } else if (key == "shadows.specular_bounces") {
    int n = 0;
    if (!parse_int(value, n) || n < 0 || n > 2)
      throw Error("--set shadows.specular_bounces: expected 0, 1 or 2, got '" + value + "'");
    s.specular_bounces = n;
  } else if (key == "light_volumes.clip_levels") {
    int n = 0;
    if (!parse_int(value, n) || n < 1 || n > 2)
      throw Error("--set light_volumes.clip_levels: expected 1 or 2, got '" + value + "'");
    s.clip_levels = n;
  } else if (key == "lighting.model") {
    if (value == "blinn") s.lighting_model = SpecularModel::Blinn;
    else if (value == "phong") s.lighting_model = SpecularModel::Phong;
    else if (value == "fit-phong") s.lighting_model = SpecularModel::FitPhong;
    else if (value == "ward") s.lighting_model = SpecularModel::Ward;
    else throw Error("--set lighting.model: expected blinn, phong, fit-phong or ward, got '" + value + "'");
  } else if (key == "lighting.per_pixel") {
    s.per_pixel = value == "auto" ? -1 : parse_on_off(key, value) ? 1 : 0;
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
