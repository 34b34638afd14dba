// The settings table: every --set key once, with its value type, the field it sets and its help.
#include "techniques/frame/settings.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <type_traits>

#include "pipeline/api.hpp"

namespace onyx {

TransparencyMethod RenderSettings::effective_method() const {
  if (method_set) return method;
  if (order == TransparencyOrder::FrontToBack) {
    switch (ftb) {
      case FrontToBackVariant::Dz: return TransparencyMethod::FtbDz;
      case FrontToBackVariant::Tz: return TransparencyMethod::FtbTz;
      case FrontToBackVariant::DzCopy: return TransparencyMethod::FtbCopy;
    }
  }
  return two_pass ? TransparencyMethod::Btf2 : TransparencyMethod::Btf1;
}

TransparencyOptions RenderSettings::transparency_options() const {
  TransparencyOptions o;
  o.method = effective_method();
  o.max_iterations = max_iterations;
  o.shrink = shrink;
  return o;
}

namespace {

// ---- value types: each parses a --set value, writes one back, and says what it takes ----
// `values` is the short form of the help and docs ("0..8"), `expected` the phrase of the error
// message ("an integer in 0..8"). A type whose values are a few words lists them (`words`).

// "1e+06" as "1e6": numbers written the way they are typed.
std::string format_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  std::string s = buf;
  const size_t e = s.find('e');
  if (e != std::string::npos) {
    std::string exp = s.substr(e + 1);
    const bool negative = exp[0] == '-';
    if (exp[0] == '+' || exp[0] == '-') exp.erase(0, 1);
    while (exp.size() > 1 && exp[0] == '0') exp.erase(0, 1);
    s = s.substr(0, e) + "e" + (negative ? "-" : "") + exp;
  }
  return s;
}

// "a, b or c".
std::string either(const std::vector<std::string>& words) {
  const std::vector<std::string_view> v(words.begin(), words.end());
  return alternatives(v);
}

struct OnOff {
  using type = bool;
  static constexpr SettingType kType = SettingType::Bool;
  std::optional<bool> parse(std::string_view v) const {
    if (v == "on") return true;
    if (v == "off") return false;
    return std::nullopt;
  }
  std::string write(bool b) const { return b ? "on" : "off"; }
  std::vector<std::string> words() const { return {"on", "off"}; }
  std::string values() const { return "on|off"; }
  std::string expected() const { return either(words()); }
};

// An integer in lo..hi; a range of at most three values is listed ("0, 1 or 2").
template <typename T = int>
struct IntRange {
  using type = T;
  static constexpr SettingType kType = SettingType::Integer;
  T lo, hi;
  std::optional<T> parse(std::string_view v) const {
    T n{};
    const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
    if (ec != std::errc() || p != v.data() + v.size() || n < lo || n > hi) return std::nullopt;
    return n;
  }
  std::string write(T n) const { return std::to_string(n); }
  std::vector<std::string> words() const {
    std::vector<std::string> w;
    if (hi - lo < 3)
      for (T n = lo; n <= hi; ++n) w.push_back(write(n));
    return w;
  }
  std::string values() const {
    if (hi == std::numeric_limits<T>::max()) return ">= " + write(lo);
    return write(lo) + ".." + write(hi);
  }
  std::string expected() const {
    if (!words().empty()) return either(words());
    if (hi == std::numeric_limits<T>::max()) return "an integer >= " + write(lo);
    return "an integer in " + values();
  }
};

// A number in lo..hi, stored as T (float or double).
template <typename T>
struct Real {
  using type = T;
  static constexpr SettingType kType = SettingType::Number;
  double lo, hi;
  std::optional<T> parse(std::string_view v) const {
    const std::string text(v);
    char* end = nullptr;
    const double x = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !(x >= lo && x <= hi)) return std::nullopt;
    return static_cast<T>(x);
  }
  std::string write(T x) const { return format_number(static_cast<double>(x)); }
  std::vector<std::string> words() const { return {}; }
  std::string values() const { return format_number(lo) + ".." + format_number(hi); }
  std::string expected() const { return "a number in " + values(); }
};

// A name of E's table (framebuffer/enum_names.hpp).
template <NamedEnum E>
struct Choice {
  using type = E;
  static constexpr SettingType kType = SettingType::Choice;
  std::optional<E> parse(std::string_view v) const { return parse_enum<E>(v); }
  std::string write(E e) const { return std::string(to_string(e)); }
  std::vector<std::string> words() const {
    std::vector<std::string> w;
    for (E e : enum_values<E>()) w.push_back(write(e));
    return w;
  }
  std::string values() const { return enum_name_list<E>(); }
  std::string expected() const { return enum_alternatives<E>(); }
};

// Any non-empty text (a mesh name, a file).
struct Text {
  using type = std::string;
  static constexpr SettingType kType = SettingType::Text;
  std::string_view shape;    // "MESH|none"
  std::string_view expects;  // "a mesh name or none"
  std::optional<std::string> parse(std::string_view v) const {
    if (v.empty()) return std::nullopt;
    return std::string(v);
  }
  std::string write(const std::string& s) const { return s; }
  std::vector<std::string> words() const { return {}; }
  std::string values() const { return std::string(shape); }
  std::string expected() const { return std::string(expects); }
};

// Three finite numbers separated by commas: a world position ("1.5,2,-3").
struct Point {
  using type = glm::dvec3;
  static constexpr SettingType kType = SettingType::Point;
  std::optional<glm::dvec3> parse(std::string_view v) const {
    glm::dvec3 p(0.0);
    size_t start = 0;
    for (int i = 0; i < 3; ++i) {
      const size_t comma = i < 2 ? v.find(',', start) : v.size();
      if (comma == std::string_view::npos) return std::nullopt;
      const std::string text(v.substr(start, comma - start));
      char* end = nullptr;
      const double x = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(x) || std::abs(x) > 1e30) return std::nullopt;
      p[i] = x;
      start = comma + 1;
    }
    return p;
  }
  std::string write(const glm::dvec3& p) const {
    return format_number(p.x) + "," + format_number(p.y) + "," + format_number(p.z);
  }
  std::vector<std::string> words() const { return {}; }
  std::string values() const { return "X,Y,Z"; }
  std::string expected() const { return "three finite numbers X,Y,Z"; }
};

template <typename T>
struct is_optional : std::false_type {};
template <typename T>
struct is_optional<std::optional<T>> : std::true_type {};

// Inner's values or one word that stands for `sentinel` (demo.fog=off: no fog; T an optional
// and the sentinel nullopt), as in translucency.fog_max=material (-1: each material's own).
template <typename Inner, typename T = typename Inner::type>
struct OrWord {
  using type = T;
  static constexpr SettingType kType = Inner::kType;
  Inner inner;
  std::string_view word;
  T sentinel;
  std::optional<T> parse(std::string_view v) const {
    if (v == word) return std::optional<T>(std::in_place, sentinel);
    if (auto x = inner.parse(v)) return std::optional<T>(std::in_place, *x);
    return std::nullopt;
  }
  std::string write(const T& t) const {
    if (t == sentinel) return std::string(word);
    if constexpr (is_optional<T>::value) return inner.write(*t);
    else return inner.write(t);
  }
  std::vector<std::string> words() const {
    std::vector<std::string> w = inner.words();
    if (!w.empty()) w.insert(w.begin(), std::string(word));
    return w;
  }
  std::string values() const { return std::string(word) + "|" + inner.values(); }
  std::string expected() const {
    if (!words().empty()) return either(words());
    return std::string(word) + " or " + inner.expected();
  }
};

// ---- building the table's entries ----

// A setting of any value type, through a getter and a setter.
template <typename Type, typename Get, typename Set>
Setting setting(std::string_view key, Type type, Get get, Set set, std::string_view help) {
  Setting s;
  s.key = key;
  s.type = Type::kType;
  s.values = type.values();
  s.help = help;
  s.set = [name = std::string(key), type, set](RenderSettings& r, std::string_view v) {
    const std::optional<typename Type::type> x = type.parse(v);
    if (!x) throw Error("--set " + name + ": expected " + type.expected() + ", got '" + std::string(v) + "'");
    set(r, *x);
  };
  s.get = [type, get](const RenderSettings& r) { return type.write(get(r)); };
  s.default_value = s.get(RenderSettings{});
  return s;
}

// A setting that is a field of RenderSettings, by its member path:
// field<&RenderSettings::specular, &SpecularOptions::depth>("reflection.depth", ...).
template <auto... Path, typename Type>
Setting field(std::string_view key, Type type, std::string_view help) {
  return setting(
      key, type, [](const RenderSettings& r) -> const typename Type::type& { return (r.*....*Path); },
      [](RenderSettings& r, const typename Type::type& v) { (r.*....*Path) = v; }, help);
}

using S = RenderSettings;

// A setting of the scenes that the reference ray tracer reads too (bench/reference/reference.cpp).
Setting also_reference(Setting s) {
  s.readers |= kReadByReference;
  return s;
}

std::vector<SettingGroup> make_table() {
  return {
      {"Sorted transparency (section 3.3)",
       kReadByDemo | kReadByScenes,
       {
           setting(
               "transparency.method", Choice<TransparencyMethod>{}, [](const S& s) { return s.method; },
               [](S& s, TransparencyMethod m) {
                 s.method = m;
                 s.method_set = true;
               },
               "how the transparent surfaces are composited. btf2, btf1: back to front with the DZ buffer, two passes "
               "or one (one needs 2 colour buffers); ftb-dz, ftb-tz, ftb-copy: front to back, the opaque depth "
               "redrawn, "
               "in the TZ buffer's STATIC or copied each iteration (tz and copy need --hw depth_buffers=3); dual-peel: "
               "min-max peeling (needs --hw color_format=rgba32f); wboit: weighted blended OIT, one pass, approximate "
               "(rgba32f); reference: every fragment captured and composited on the CPU"),
           field<&S::max_iterations>("transparency.max_iterations", IntRange<>{1, 255},
                                     "upper bound on peeling iterations"),
           field<&S::blended_in_images>("transparency.in_images", OnOff{},
                                        "the blended meshes inside specular images too (mirrors, glass), over each "
                                        "image once its own images are in it: by transparency.method inside the "
                                        "image's stencil area (a copy of the opaque depth and stencil bits above "
                                        "the recursion's, fitted without --hw), else sorted back to front per mesh "
                                        "(--stats specular.blended_in_images says which and why)"),
           field<&S::shrink>("transparency.shrink", OnOff{},
                             "the shrinking stencil area of section 3.3.2: a pixel where an iteration drew nothing is "
                             "closed for every later iteration"),
           setting(
               "transparency.variant", Choice<BackToFrontPasses>{},
               [](const S& s) { return s.two_pass ? BackToFrontPasses::Two : BackToFrontPasses::One; },
               [](S& s, BackToFrontPasses p) { s.two_pass = p == BackToFrontPasses::Two; },
               "the demo's first spelling of transparency.method btf2 (two-pass) and btf1 (one-pass)"),
           field<&S::order>("transparency.order", Choice<TransparencyOrder>{},
                            "the demo's first spelling: front-to-back is transparency.method ftb-tz, ftb-dz or "
                            "ftb-copy, as transparency.zbuffer says"),
           field<&S::ftb>("transparency.zbuffer", Choice<FrontToBackVariant>{},
                          "with transparency.order=front-to-back: tz, dz and dz-copy are transparency.method ftb-tz, "
                          "ftb-dz and ftb-copy"),
       }},
      {"Clipping and transparency surfaces (chapter 8)",
       kReadByScenes,
       {
           also_reference(field<&S::clip_surface>(
               "clip.surface", Text{"MESH|none", "a mesh name or none"},
               "the mesh used as a clipping surface, or none; unset: the mesh the scene marks with "
               "extras.onyx.clip_surface, if any")),
           field<&S::clip_mode>("clip.mode", Choice<ClipMode>{},
                                "clip: the geometry in front of the clip surface is removed; transparent: it is drawn "
                                "transparent over the clip rendering (the transparency surface)"),
           field<&S::clip_alpha>("clip.alpha", Real<float>{0.0, 1.0},
                                 "with clip.mode=transparent: the opacity of the revealed geometry"),
           field<&S::clip_wireframe>("clip.wireframe", OnOff{}, "draw the clip surface as lines afterwards"),
           field<&S::clip_offset>(
               "clip.offset", Point{},
               "the clip surface moved by this world vector (onyx view drags it; 0,0,0: where the file puts it)"),
       }},
      {"Specular surfaces (chapter 3)",
       kReadByScenes,
       {
           field<&S::specular, &SpecularOptions::enabled>(
               "specular.enabled", OnOff{},
               "the specular images of mirrors, partially specular and refractive faces; off draws every face with "
               "its own look (onyx reference: reference.depth=0)"),
           also_reference(field<&S::materials, &StandardMaterialRules::enabled>(
               "specular.auto", OnOff{},
               "glTF's standard materials as specular surfaces where extras.onyx names none (docs/scenes.md): a "
               "planar metal of low roughness is a mirror, a planar low-roughness dielectric partially specular, a "
               "KHR_materials_transmission surface refractive (with KHR_materials_volume) or thin-walled glass")),
           also_reference(field<&S::materials, &StandardMaterialRules::min_metallic>(
               "specular.auto_metallic", Real<float>{0.0, 1.0},
               "with specular.auto: the metallic factor from which a smooth planar surface is a mirror")),
           also_reference(field<&S::materials, &StandardMaterialRules::max_roughness>(
               "specular.auto_roughness", Real<float>{0.0, 1.0},
               "with specular.auto: the roughness up to which a planar surface is a mirror or partially specular")),
           also_reference(field<&S::specular, &SpecularOptions::fresnel>(
               "specular.fresnel", OnOff{},
               "a thin-walled transmitter's own Fresnel reflection (F0 of its ior) as a second image over its "
               "transmission, the first kept in the accumulation buffer meanwhile (needs it; left out inside "
               "accumulated frames: soft shadows, antialiasing)")),
           field<&S::specular, &SpecularOptions::cull>(
               "specular.cull", OnOff{},
               "a face whose mask draws nothing (an occlusion query) spawns no image; off draws every image the "
               "recursion predicts, n (n - 1)^(i - 1) at level i"),
           field<&S::specular, &SpecularOptions::depth>(
               "reflection.depth", IntRange<>{0, kMaxSpecularDepth},
               "levels of specular images (reflections of reflections, refractions; a refracting slab needs 2, in and "
               "out); needs depth <= 2^stencil_bits - 1 (onyx reference: reference.depth)"),
           field<&S::specular, &SpecularOptions::viewpoint>(
               "refraction.viewpoint", Choice<RefractionViewpoint>{},
               "tangent: the paraxial tangent law of appendix B; snell: the camera rotated by Snell's law about its "
               "view axis' hit point (the original implementation)"),
           field<&S::specular, &SpecularOptions::correction>(
               "refraction.correction", Choice<RefractionCorrection>{},
               "appendix A's correction of the refracted image. image: the image_transform extension, a 3x3 map "
               "after projection, depth kept; 4x4: the map in the projection with zero Z scale (no Z-buffering in "
               "the refracted image); none"),
           field<&S::specular, &SpecularOptions::translucency_samples>(
               "translucency.samples", IntRange<>{1, 1024},
               "stochastically sheared images per translucent face, accumulated (1 = fog only; needs the "
               "accumulation buffer; onyx reference: reference.shear_samples)"),
           also_reference(field<&S::specular, &SpecularOptions::shear_scale>(
               "translucency.shear", Real<double>{0.0, 1e6},
               "a multiplier on each translucent material's shear_jitter")),
           also_reference(field<&S::specular, &SpecularOptions::fog_max>(
               "translucency.fog_max", OrWord<Real<double>>{{0.0, 1e12}, "material", -1.0},
               "the fog range beyond a translucent face in scene units; material: each material's translucency_fog")),
       }},
      {"Shadows and light from mirrors (chapters 4 and 5)",
       kReadByScenes,
       {
           field<&S::shadows, &ShadowOptions::enabled>(
               "shadows.enabled", OnOff{},
               "shadow volumes per light, in every specular image too (the recursive frame of chapter 5); not in "
               "clipped scenes (chapter 8)"),
           field<&S::shadows, &ShadowOptions::method>(
               "shadows.method", Choice<ShadowMethod>{},
               "capped: z-pass with the dissertation's cap where the camera is inside a volume; zpass: no cap (wrong "
               "with the camera inside a volume); zfail: Carmack's reverse, capped volumes, an infinite far plane"),
           field<&S::shadows, &ShadowOptions::two_sided>(
               "shadows.two_sided", OnOff{}, "count both facings in one pass (the two_sided_stencil extension)"),
           field<&S::light_volumes>(
               "light_volumes.enabled", OnOff{},
               "light reflected by mirrors and partially specular faces and passed by glass, through their light "
               "volumes, with shadows before and after the bounce (section 4.3; needs shadows.enabled); off: glass "
               "casts no shadow"),
           field<&S::light_filter>("light_volumes.filter", OnOff{},
                                   "a textured glass filters the light through it by its texture projected from the "
                                   "light (figure 4.14), a textured blended pane by its texels' (1 - alpha) + alpha x "
                                   "colour; off: by the material's factors"),
           also_reference(field<&S::filtered_shadows>(
               "shadows.filtered", OnOff{},
               "alphaMode BLEND meshes made of planar faces cast shadows that their light volumes fill with the "
               "light times (1 - alpha) + alpha x base colour, and glass's light is tinted by its base colour "
               "(needs light_volumes.enabled); off: BLEND meshes cast no shadow, glass's light is untinted")),
           field<&S::specular_bounces>("shadows.specular_bounces", IntRange<>{0, 2},
                                       "how many mirror or partially specular bounces the light takes (with its "
                                       "shadows before, between and after them)"),
           field<&S::clip_levels>("light_volumes.clip_levels", IntRange<>{1, 2},
                                  "2: a twice-reflected light's volume is the intersection of both faces' volumes; 1: "
                                  "the last face's alone (cheaper, too much light)"),
           field<&S::overlaps>("light_volumes.overlaps", IntRange<>{1, 16},
                               "where the light passes several glass faces or blended panes of different meshes, "
                               "a light through all of them (the intersection of their light volumes) with the "
                               "product of their filters, for up to this many (with shadows.filtered); a region "
                               "behind more stays dark; 1: none (each face's light is shadowed by the others)"),
       }},
      {"Illumination (chapter 6)",
       kReadByScenes,
       {
           also_reference(field<&S::lighting_model>(
               "lighting.model", Choice<SpecularModel>{},
               "blinn: GL's N.H lobe, the exponent from the material's roughness; phong: R.V; fit-phong: the N.H lobe "
               "with k_s and n fitted to Ward's Gaussian at the material's alpha = roughness^2 (section 6.2); ward: "
               "Ward's 1992 BRDF itself, per pixel by default")),
           field<&S::per_pixel>("lighting.per_pixel", Choice<PerPixelLighting>{},
                                "the per_pixel_lighting extension; auto: per pixel for lighting.model=ward, per vertex "
                                "(Gouraud) otherwise"),
           also_reference(field<&S::exposure>(
               "lighting.exposure", OrWord<Real<float>>{{1e-6, 1e6}, "auto", -1.0f},
               "the image's value of a luminance of 1 cd/m^2 (glTF's photometric units: a light of I cd lights a "
               "diffuse albedo rho as rho / pi I cos / d^2), every emission scaled by it too, before the clamp to "
               "[0, 1]; the constant ambient is not scaled; auto: metered from a 64-pixel preview of the camera's "
               "view, the 99th percentile of the lit pixels' brightest channel shown at 0.9 "
               "(techniques/frame/exposure.hpp, docs/scenes.md), reported in --stats")),
           also_reference(field<&S::default_lights>(
               "lighting.default_lights", OnOff{},
               "a scene without lights gets onyx's default rig (docs/scenes.md): a key light over the camera's "
               "shoulder, casting shadows, and a dimmer fill from the other side; off: ambient light only")),
           also_reference(
               field<&S::soft_samples>("soft_shadows.samples", IntRange<>{1, kMaxSamplePatternSize},
                                       "jittered light positions per point light (1: hard shadows); the frames are "
                                       "accumulated (section 6.1.2; needs the accumulation buffer). onyx reference "
                                       "reads only whether it is above 1 (each point light a disc of "
                                       "soft_shadows.radius), and samples the disc with reference.soft_samples")),
           field<&S::soft_pattern>("soft_shadows.pattern", Choice<SamplePattern>{},
                                   "where the light's samples lie on its disc; table: the jitter tables, of 2, 3, 4, "
                                   "5, 6, 8, 9, 12, 16, 24, 32 or 66 samples"),
           field<&S::shadows, &ShadowOptions::jitter>(
               "soft_shadows.jitter", Choice<SoftShadowJitter>{},
               "exact: every sample's volumes rebuilt; approx: the centre's volumes with the far vertices moved by the "
               "jitter times a constant per caster; approx-ratio: times each vertex's distance ratio (section 6.1.2)"),
           also_reference(field<&S::soft_radius>("soft_shadows.radius", Real<double>{0.0, 1e6},
                                                 "the radius of each point light's disc, in scene units")),
           field<&S::aa_samples>("aa.samples", IntRange<>{1, kMaxSamplePatternSize},
                                 "jittered camera positions (antialiasing); with soft_shadows.samples the frames are "
                                 "lcm(aa.samples, soft_shadows.samples)"),
           field<&S::aa_pattern>("aa.pattern", Choice<SamplePattern>{}, "the sub-pixel camera offsets"),
           also_reference(field<&S::indirect>(
               "indirect", Choice<IndirectTerm>{},
               "constant: a global ambient of 0.25 in the first pass; none; radiosity: the indirect part "
               "of a progressive-refinement radiosity solution (total minus first bounce) as the vertex "
               "colours of the diffuse meshes in the first pass (section 6.3)")),
           field<&S::radiosity_shots>("radiosity.shots", IntRange<>{0, 100000},
                                      "with indirect=radiosity: shooting iterations after the first bounce (0: until "
                                      "0.1% of the power is left unshot)"),
           field<&S::radiosity_patch>("radiosity.patch", Real<double>{1e-6, 1e12},
                                      "with indirect=radiosity: the diffuse meshes are subdivided (midpoint splits) "
                                      "until every edge is at most this long, in scene units; every pass draws the "
                                      "subdivided meshes"),
           field<&S::radiosity_apply>("radiosity.apply", Choice<RadiosityApply>{},
                                      "with indirect=radiosity. vertex: the first pass's colours, seen in specular "
                                      "images too; image: added to the finished image where a diffuse mesh is seen "
                                      "(masked at specular faces)"),
           field<&S::radiosity_ambient>("radiosity.ambient", OnOff{},
                                        "with indirect=radiosity: the light not shot yet, spread as Cohen et al.'s "
                                        "ambient term (the unshot power over the area, interreflected at the mean "
                                        "reflectance)"),
           also_reference(field<&S::specular, &SpecularOptions::seed>(
               "seed", IntRange<uint64_t>{0, std::numeric_limits<uint64_t>::max()},
               "the seed of every stochastic choice (translucency shears, stratified and halton patterns, form-factor "
               "rays)")),
       }},
      {"The camera, lines and points (docs/scenes.md)",
       kReadByScenes,
       {
           also_reference(field<&S::camera_index>(
               "camera.index", IntRange<>{0, 1 << 20},
               "the scene camera looked through, in the order the nodes are walked (--camera N); "
               "a scene without cameras is framed whole")),
           also_reference(
               field<&S::camera_position>("camera.position", OrWord<Point, std::optional<glm::dvec3>>{{}, "scene", {}},
                                          "the eye's world position; scene: the camera's own (or the framing's)")),
           also_reference(
               field<&S::camera_target>("camera.target", OrWord<Point, std::optional<glm::dvec3>>{{}, "scene", {}},
                                        "the world point looked at (up is +Y); scene: along the camera's own view")),
           also_reference(field<&S::camera_fov>(
               "camera.fov", OrWord<Real<double>>{{1.0, 179.0}, "scene", -1.0},
               "the vertical field of view in degrees (a perspective camera); scene: the camera's "
               "own")),
           field<&S::point_size>("points.size", Real<double>{0.5, 64.0},
                                 "the side in pixels of the screen-aligned square a glTF POINTS primitive draws per "
                                 "point"),
       }},
      {"The reference ray tracer (docs/reference.md)",
       kReadByReference,
       {
           field<&S::reference_indirect>(
               "reference.indirect", Choice<ReferenceIndirect>{},
               "auto: as indirect says (none, constant, or path for radiosity); constant: the "
               "global ambient of 0.25 (a display level, not scaled by lighting.exposure); path: diffuse "
               "interreflection "
               "path-traced, reference.bounces bounces, replacing the ambient"),
           field<&S::reference_bounces>("reference.bounces", IntRange<>{1, 16},
                                        "with reference.indirect=path: the diffuse bounces"),
           field<&S::reference_glossy>("reference.glossy", OnOff{},
                                       "the glossy reflection of the surroundings by sampling Ward's BRDF (rho_s the "
                                       "specular colour, the material's alpha) on every surface that is not a specular "
                                       "face, to reference.depth levels"),
           field<&S::reference_blend_shadows>(
               "reference.blend_shadows", Choice<ReferenceBlendShadows>{},
               "auto: as shadows.filtered; on: each alphaMode BLEND mesh a shadow ray enters passes (1 - alpha) + "
               "alpha x base colour of the light, and glass its transmittance times its tint; off: BLEND meshes pass "
               "the light untouched, glass its transmittance untinted"),
           field<&S::reference_depth>(
               "reference.depth", OrWord<IntRange<>>{{0, kMaxReferenceDepth}, "auto", -1},
               "the specular events (mirror, glass and glossy bounces) a path follows, whatever reflection.depth "
               "says; auto: until the path's weight (the product of the specular weights and tints along it) falls "
               "below 1/" +
                   std::to_string(static_cast<int>(std::lround(1.0 / kReferenceWeightThreshold))) + ", at most " +
                   std::to_string(kMaxReferenceDepth) +
                   "; N: N levels, to match a raster reflection.depth=N on purpose"),
           field<&S::reference_soft_samples>(
               "reference.soft_samples", IntRange<>{1, kMaxSamplePatternSize},
               "with soft_shadows.samples > 1: the shadow rays to each disc light per shading point, stratified "
               "and drawn afresh for every camera sample (whatever soft_shadows.samples says)"),
           field<&S::reference_shear_samples>(
               "reference.shear_samples", OrWord<IntRange<>>{{1, 1024}, "auto", 0},
               "the refracted rays at a translucent face, whatever translucency.samples says; auto: " +
                   std::to_string(kReferenceAutoShearSamples) +
                   ", each sheared "
                   "by a jitter drawn afresh for every camera sample (the shear's average as the samples per pixel "
                   "grow); N: the multipass's own first N shears, to match translucency.samples=N (1: no shear)"),
       }},
      {"The built-in demo",
       kReadByDemo,
       {
           field<&S::wireframe>("demo.wireframe", OnOff{}, "outline the transparent quads with lines"),
           setting(
               "demo.texture", Text{"off|checker|FILE", "off, checker or an image file"},
               [](const S& s) { return s.texture.empty() ? std::string("off") : s.texture; },
               [](S& s, const std::string& v) { s.texture = v == "off" ? "" : v; },
               "texture the floor (modulate): a checkerboard or an image file (PNG, EXR, ...)"),
           field<&S::fog>("demo.fog", OrWord<Choice<FogMode>, std::optional<FogMode>>{{}, "off", std::nullopt},
                          "fog on the eye distance"),
           field<&S::lighting>("demo.lighting", Choice<DemoLighting>{},
                               "a spot light and a sun, Blinn specular, lit per vertex (gouraud) or per pixel"),
       }},
  };
}

// Markdown cells: a '|' would end the cell.
std::string cell(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

// Words wrapped to `width` columns, every line after the first indented by `indent`.
std::string wrap(std::string_view text, size_t width, size_t indent) {
  std::string out, line(indent, ' ');
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find(' ', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view word = text.substr(start, end - start);
    if (line.size() > indent && line.size() + 1 + word.size() > width) {
      out += line + "\n";
      line.assign(indent, ' ');
    }
    if (line.size() > indent) line += ' ';
    line += word;
    start = end + 1;
  }
  return out + line + "\n";
}

// "the scenes (...); onyx reference reads clip.surface too": the group's readers, and the keys
// that more read.
std::string group_readers_text(const SettingGroup& g) {
  std::string text = g.scope();
  for (uint8_t bit : {kReadByDemo, kReadByScenes, kReadByReference}) {
    std::vector<std::string_view> keys;
    for (const Setting& k : g.settings)
      if ((k.readers & bit) && !(g.readers & bit)) keys.push_back(k.key);
    if (!keys.empty())
      text.append("; ")
          .append(setting_readers_text(bit))
          .append(" reads ")
          .append(alternatives(keys, "and"))
          .append(" too");
  }
  return text;
}

}  // namespace

std::string setting_readers_text(uint8_t readers) {
  std::vector<std::string_view> names;
  if (readers & kReadByDemo) names.push_back("the demo (onyx render without a scene)");
  if (readers & kReadByScenes) names.push_back("the scenes (onyx render SCENE, onyx sweep)");
  if (readers & kReadByReference) names.push_back("onyx reference");
  return names.empty() ? std::string("nothing") : alternatives(names, "and");
}

std::string setting_not_read(const std::string& key, SettingReader reader) {
  const Setting* s = find_setting(key);
  if (!s || (s->readers & reader)) return "";
  return "--set " + key + " is read by " + setting_readers_text(s->readers) + ", not by " +
         setting_readers_text(reader) + ": it has no effect here";
}

const std::vector<SettingGroup>& settings_table() {
  static const std::vector<SettingGroup> table = [] {
    std::vector<SettingGroup> t = make_table();
    for (SettingGroup& g : t)
      for (Setting& k : g.settings) k.readers |= g.readers;  // the group's readers, and a key's own
    return t;
  }();
  return table;
}

const Setting* find_setting(std::string_view key) {
  for (const SettingGroup& g : settings_table())
    for (const Setting& s : g.settings)
      if (s.key == key) return &s;
  return nullptr;
}

void apply_setting(RenderSettings& s, const std::string& key, const std::string& value) {
  if (const Setting* setting = find_setting(key)) return setting->set(s, value);
  std::string known;
  for (const SettingGroup& g : settings_table())
    for (const Setting& k : g.settings) known += (known.empty() ? "" : ", ") + k.key;
  throw Error("--set: unknown setting '" + key + "' (known: " + known + ")");
}

// (Appended piece by piece: g++ 12 warns, wrongly, of an overlapping copy in "literal" + string.)
std::string settings_help_text() {
  std::string out;
  for (const SettingGroup& g : settings_table()) {
    // " Title, read by ...:" wrapped, its continuation lines indented under the title.
    std::string head = g.title;
    head.append(", read by ").append(group_readers_text(g)).append(":");
    out.append(" ").append(wrap(head, 100, 3), 3, std::string::npos);
    for (const Setting& s : g.settings) {
      out.append("  ").append(s.key).append("=").append(s.values);
      if (!s.default_value.empty()) out.append(" (default ").append(s.default_value).append(")");
      out.append("\n").append(wrap(s.help, 100, 6));
    }
  }
  return out;
}

std::string settings_markdown() {
  std::string md =
      "# Settings\n"
      "\n"
      "The `--set KEY=VALUE` settings of `onyx render`, `onyx sweep` (`--grid KEY=V1,V2`) and `onyx reference`.\n"
      "This page is generated from the settings table (techniques/frame/settings.cpp) by `onyx settings --markdown`; "
      "after a\n"
      "change to the table, regenerate it with\n"
      "\n"
      "    build/bin/onyx settings --markdown > docs/settings.md\n"
      "\n"
      "(tests/settings_test.cpp fails while it differs from the table).\n"
      "\n"
      "Each group says what reads its keys. A key given to a command whose renderer does not read it (a `demo.*` key\n"
      "on a scene, a scene's key on the demo, `reference.*` on `onyx render`) is a warning naming the key and what "
      "reads\n"
      "it; under `--strict` it is an error. Each key is given once: the same key twice is an error.\n";
  for (const SettingGroup& g : settings_table()) {
    md.append("\n## ").append(g.title).append("\n\nRead by ").append(group_readers_text(g)).append(".\n\n");
    md.append("| key | type | values | default | meaning |\n| --- | --- | --- | --- | --- |\n");
    for (const Setting& s : g.settings) {
      md.append("| `").append(s.key).append("` | ").append(to_string(s.type)).append(" | `").append(cell(s.values));
      md.append("` | ");
      if (s.default_value.empty()) md.append("(unset)");
      else md.append("`").append(cell(s.default_value)).append("`");
      md.append(" | ").append(cell(s.help)).append(" |\n");
    }
  }
  return md;
}

}  // namespace onyx
