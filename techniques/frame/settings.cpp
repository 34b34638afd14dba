#include "techniques/frame/settings.hpp"

#include <charconv>
#include <cstdio>
#include <cstdlib>

#include "pipeline/api.hpp"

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
      {"specular.cull", "scenes: on (default) or off: a face whose mask draws nothing (an occlusion query) spawns no "
                        "image; off draws every image the recursion predicts, n (n - 1)^(i - 1) at level i"},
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
      {"soft_shadows.samples", "scenes: jittered light positions per point light, 1..1024 (default 1: hard "
                               "shadows); the frames are accumulated (section 6.1.2; needs the accumulation buffer)"},
      {"soft_shadows.pattern", "scenes: stratified (default), table (the jitter tables: 2, 3, 4, 5, 6, 8, 9, 12, 16, "
                               "24, 32 or 66 samples) or halton: where the light's samples lie on its disc"},
      {"soft_shadows.jitter", "scenes: exact (default: every sample's volumes rebuilt), approx (the centre's volumes "
                              "with the far vertices moved by the jitter times a constant per caster) or approx-ratio "
                              "(times each vertex's distance ratio; section 6.1.2)"},
      {"soft_shadows.radius", "scenes: the radius of each point light's disc, in scene units, >= 0 (default 0.15)"},
      {"aa.samples", "scenes: jittered camera positions (antialiasing), 1..1024 (default 1); with soft_shadows.samples "
                     "the frames are lcm(aa.samples, soft_shadows.samples)"},
      {"aa.pattern", "scenes: stratified (default), table or halton: the sub-pixel camera offsets"},
      {"indirect", "scenes: constant (default: a global ambient of 0.25 in the first pass), none, or radiosity (the "
                   "indirect part of a progressive-refinement radiosity solution, total minus first bounce, as the "
                   "vertex colours of the diffuse meshes in the first pass; section 6.3)"},
      {"radiosity.shots", "scenes, indirect=radiosity: shooting iterations after the first bounce, 0..100000 (default "
                          "200; 0: until 0.1% of the power is left unshot)"},
      {"radiosity.patch", "scenes, indirect=radiosity: the diffuse meshes are subdivided (midpoint splits) until every "
                          "edge is at most this long, in scene units, > 0 (default 0.35); every pass draws the "
                          "subdivided meshes"},
      {"radiosity.apply", "scenes, indirect=radiosity: vertex (default: the first pass's colours, seen in specular "
                          "images too) or image (added to the finished image where a diffuse mesh is seen; masked at "
                          "specular faces)"},
      {"radiosity.ambient", "scenes, indirect=radiosity: on (default) or off: the light not shot yet, spread as "
                            "Cohen et al.'s ambient term (the unshot power over the area, interreflected at the mean "
                            "reflectance)"},
      {"lighting.exposure", "scenes: every light's intensity, every emission and the constant ambient scaled by "
                            "this, > 0 (default 1): the image's exposure before the clamp to [0, 1]"},
      {"reference.indirect", "onyx reference: auto (default: as indirect says: none, constant, or path for radiosity), "
                             "none, constant (the global ambient of 0.25 x lighting.exposure) or path (diffuse "
                             "interreflection path-traced, reference.bounces bounces, replacing the ambient)"},
      {"reference.bounces", "onyx reference, reference.indirect=path: diffuse bounces, 1..16 (default 2)"},
      {"reference.blend_shadows", "onyx reference: off (default: alphaMode BLEND surfaces cast no shadow, as in onyx "
                                  "render, where they are no shadow casters) or on (each passes 1 - alpha of the light: "
                                  "its coverage)"},
      {"reference.glossy", "onyx reference: off (default) or on: the glossy reflection of the surroundings by "
                           "sampling Ward's BRDF (rho_s the specular colour, the material's alpha) on every surface "
                           "that is not a specular face, to reflection.depth levels"},
      {"seed", "scenes: the seed of every stochastic choice (translucency shears, stratified and halton "
               "patterns), an integer >= 0 (default 1)"},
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
  } else if (key == "specular.cull") {
    s.specular.cull = parse_on_off(key, value);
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
  } else if (key == "soft_shadows.samples" || key == "aa.samples") {
    int n = 0;
    if (!parse_int(value, n) || n < 1 || n > 1024)
      throw Error("--set " + key + ": expected an integer in 1..1024, got '" + value + "'");
    (key == "aa.samples" ? s.aa_samples : s.soft_samples) = n;
  } else if (key == "soft_shadows.pattern" || key == "aa.pattern") {
    SamplePattern p{};
    if (!parse_sample_pattern(value, p))
      throw Error("--set " + key + ": expected stratified, table or halton, got '" + value + "'");
    (key == "aa.pattern" ? s.aa_pattern : s.soft_pattern) = p;
  } else if (key == "soft_shadows.jitter") {
    if (!parse_soft_shadow_jitter(value, s.shadows.jitter))
      throw Error("--set soft_shadows.jitter: expected exact, approx or approx-ratio, got '" + value + "'");
  } else if (key == "soft_shadows.radius") {
    s.soft_radius = parse_number(key, value, 0.0, 1e6);
  } else if (key == "indirect") {
    if (value != "none" && value != "constant" && value != "radiosity")
      throw Error("--set indirect: expected none, constant or radiosity, got '" + value + "'");
    s.indirect = value;
  } else if (key == "radiosity.shots") {
    int n = 0;
    if (!parse_int(value, n) || n < 0 || n > 100000)
      throw Error("--set radiosity.shots: expected an integer in 0..100000, got '" + value + "'");
    s.radiosity_shots = n;
  } else if (key == "radiosity.patch") {
    s.radiosity_patch = parse_number(key, value, 1e-6, 1e12);
  } else if (key == "radiosity.apply") {
    if (value != "vertex" && value != "image")
      throw Error("--set radiosity.apply: expected vertex or image, got '" + value + "'");
    s.radiosity_image = value == "image";
  } else if (key == "radiosity.ambient") {
    s.radiosity_ambient = parse_on_off(key, value);
  } else if (key == "lighting.exposure") {
    s.exposure = static_cast<float>(parse_number(key, value, 1e-6, 1e6));
  } else if (key == "seed") {
    unsigned long long n = 0;
    auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), n);
    if (ec != std::errc() || p != value.data() + value.size())
      throw Error("--set seed: expected an integer >= 0, got '" + value + "'");
    s.specular.seed = n;
  } else if (key == "reference.indirect") {
    if (value != "auto" && value != "none" && value != "constant" && value != "path")
      throw Error("--set reference.indirect: expected auto, none, constant or path, got '" + value + "'");
    s.reference_indirect = value;
  } else if (key == "reference.bounces") {
    int n = 0;
    if (!parse_int(value, n) || n < 1 || n > 16)
      throw Error("--set reference.bounces: expected an integer in 1..16, got '" + value + "'");
    s.reference_bounces = n;
  } else if (key == "reference.glossy") {
    s.reference_glossy = parse_on_off(key, value);
  } else if (key == "reference.blend_shadows") {
    s.reference_blend_shadows = parse_on_off(key, value);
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
