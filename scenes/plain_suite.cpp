// The plain-glTF corpus generator (scenes/plain_suite.hpp).
#include "scenes/plain_suite.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>

#include "scenes/gltf_writer.hpp"

namespace onyx {
namespace {

using glm::dquat;
using glm::dvec2;
using glm::dvec3;
using glm::dvec4;
using namespace gltf_writer;  // the generators' shared writer (scenes/gltf_writer.hpp)

constexpr const char* kGenerator = "onyx plain_suite (Blender glTF exporter conventions)";
constexpr double kAspect = 16.0 / 9.0;  // Blender's default output, 1920 x 1080
const dquat kIdentity(1.0, 0.0, 0.0, 0.0);

// Blender's exporter converts a point or spot light of P watts to P / (4 pi) * 683 / 1000
// candela (a 1000 W point light is 54.35 cd).
double watts_to_candela(double watts) { return watts / (4.0 * kPi) * 683.0 / 1000.0; }

dquat about(double degrees, const dvec3& axis) { return glm::angleAxis(degrees * kPi / 180.0, axis); }

// A Blender object's transform; the identity parts are not written.
struct Trs {
  dvec3 t{0.0};
  dquat r = kIdentity;
  dvec3 s{1.0};
};

json node(const std::string& name, const Trs& trs) {
  json n = {{"name", name}};
  if (trs.t != dvec3(0.0)) n["translation"] = vec(trs.t);
  if (trs.r != kIdentity) n["rotation"] = quat(trs.r);
  if (trs.s != dvec3(1.0)) n["scale"] = vec(trs.s);
  return n;
}

// Blender's Principled BSDF as the exporter writes it: factors equal to glTF's defaults (base
// colour 1, metallic 1, roughness 1) left out; double-sided (backface culling off).
json principled(const std::string& name, const dvec4& base, double metallic, double roughness) {
  json pbr = json::object();
  if (base != dvec4(1.0)) pbr["baseColorFactor"] = {round6(base.r), round6(base.g), round6(base.b), round6(base.a)};
  if (metallic != 1.0) pbr["metallicFactor"] = metallic;
  if (roughness != 1.0) pbr["roughnessFactor"] = roughness;
  return {{"name", name}, {"doubleSided", true}, {"pbrMetallicRoughness", pbr}};
}

json blended(const std::string& name, const dvec4& base) {
  json m = principled(name, base, 0.0, 0.5);
  m["alphaMode"] = "BLEND";
  return m;
}

// Transmission 1 and ior 1.5; a volume (thickness in the mesh's own space) where the glass is a
// solid, none where it is thin-walled. A volume's material is single-sided, as the extension
// asks (the validator warns otherwise).
json glass(const std::string& name, double thickness) {
  json m = principled(name, dvec4(1.0), 0.0, 0.0);
  m["extensions"] = {{"KHR_materials_transmission", {{"transmissionFactor", 1.0}}},
                     {"KHR_materials_ior", {{"ior", 1.5}}}};
  if (thickness > 0.0) {
    m.erase("doubleSided");
    m["extensions"]["KHR_materials_volume"] = {
        {"thicknessFactor", thickness}, {"attenuationDistance", 1.0}, {"attenuationColor", {0.9, 0.97, 0.95}}};
  }
  return m;
}

// glTF's point and line modes (Blender writes POINTS and LINES for loose vertices and edges; the
// loop and the strip come from other exporters).
enum class Mode { Points = 0, Lines = 1, LineLoop = 2, LineStrip = 3 };

// x, y, z of each, rounded to float once (+ 0.0f: no -0).
std::vector<float> floats3(const std::vector<dvec3>& v) {
  std::vector<float> f;
  for (const dvec3& p : v)
    for (int k = 0; k < 3; ++k) f.push_back(static_cast<float>(p[k]) + 0.0f);
  return f;
}

class Exporter {
 public:
  int material(json m) { return doc_.material(std::move(m)); }

  // The exporter's sampler (linear, trilinear minification, repeat left out) and a named image.
  int texture(const std::string& name, const std::vector<unsigned char>& png) {
    return doc_.texture(png, {{"magFilter", 9729}, {"minFilter", 9987}}, {{"name", name}});
  }

  // A mesh object: the mesh (in the object's space) of one triangle primitive, on its node.
  // `targets`: morph targets, each a POSITION delta per vertex, with the mesh's default weights.
  size_t object(const std::string& name, const Mesh& m, int mat, const Trs& trs,
                const std::vector<std::vector<dvec3>>& targets = {}, const std::vector<double>& weights = {}) {
    json attributes = {{"POSITION", doc_.floats(floats3(m.pos), "VEC3", 34962, true)},
                       {"NORMAL", doc_.floats(floats3(m.nrm), "VEC3", 34962, false)}};
    if (doc_.textured(mat)) {
      std::vector<float> t;
      for (const dvec2& uv : m.uv) {
        t.push_back(static_cast<float>(uv.x) + 0.0f);
        t.push_back(static_cast<float>(1.0 - uv.y) + 0.0f);  // Blender's V is up, glTF's down
      }
      attributes["TEXCOORD_0"] = doc_.floats(t, "VEC2", 34962, false);
    }
    json prim = {{"attributes", attributes}, {"indices", doc_.indices(m.idx, 5123)}, {"material", mat}};
    json mesh = {{"name", name}};
    if (!targets.empty()) {
      json tj = json::array();
      for (const auto& d : targets) tj.push_back({{"POSITION", doc_.floats(floats3(d), "VEC3", 34962, true)}});
      prim["targets"] = tj;
      mesh["weights"] = weights;
    }
    mesh["primitives"] = json::array({prim});
    json nd = node(name, trs);
    nd["mesh"] = doc_.mesh(mesh);
    return doc_.node(nd);
  }

  // A line or point object: POSITION (and COLOR_0 as normalized u16 RGBA where given), no NORMAL,
  // indexed where `idx` is not empty.
  size_t wire(const std::string& name, Mode mode, const std::vector<dvec3>& pos, const std::vector<uint32_t>& idx,
              const std::vector<dvec3>& colors, int mat, const Trs& trs) {
    json attributes = {{"POSITION", doc_.floats(floats3(pos), "VEC3", 34962, true)}};
    if (!colors.empty()) {
      std::vector<uint16_t> c;
      for (const dvec3& v : colors) {
        for (int k = 0; k < 3; ++k) c.push_back(static_cast<uint16_t>(std::lround(v[k] * 65535.0)));
        c.push_back(65535);
      }
      const size_t view = doc_.view(c.data(), c.size() * 2, 34962);
      attributes["COLOR_0"] = doc_.accessor({{"bufferView", view},
                                             {"componentType", 5123},
                                             {"normalized", true},
                                             {"count", colors.size()},
                                             {"type", "VEC4"}});
    }
    json prim = {{"attributes", attributes}, {"material", mat}, {"mode", static_cast<int>(mode)}};
    if (!idx.empty()) prim["indices"] = doc_.indices(idx, 5123);
    json nd = node(name, trs);
    nd["mesh"] = doc_.mesh({{"name", name}, {"primitives", json::array({prim})}});
    return doc_.node(nd);
  }

  void point_light(const std::string& name, const dvec3& p, double candela) {
    light(name, {{"name", name}, {"type", "point"}, {"color", {1.0, 1.0, 1.0}}, {"intensity", candela}}, {p});
  }

  void spot_light(const std::string& name, const dvec3& p, const dvec3& target, double candela, double inner,
                  double outer) {
    light(name,
          {{"name", name},
           {"type", "spot"},
           {"color", {1.0, 1.0, 1.0}},
           {"intensity", candela},
           {"spot", {{"innerConeAngle", inner}, {"outerConeAngle", outer}}}},
          {p, look_rotation(p, target)});
  }

  // A sun: placed at p (its position does not matter), shining towards target.
  void sun(const std::string& name, const dvec3& p, const dvec3& target, double lux) {
    light(name, {{"name", name}, {"type", "directional"}, {"color", {1.0, 1.0, 1.0}}, {"intensity", lux}},
          {p, look_rotation(p, target)});
  }

  void camera(const std::string& name, const dvec3& eye, const dvec3& target, double yfov) {
    const size_t c = doc_.camera(
        {{"name", name},
         {"type", "perspective"},
         {"perspective", {{"aspectRatio", round6(kAspect)}, {"yfov", yfov}, {"znear", 0.1}, {"zfar", 100.0}}}});
    json nd = node(name, {eye, look_rotation(eye, target)});
    nd["camera"] = c;
    doc_.node(nd);
  }

  // An animation: each channel (node, path) with its sampler's output over the shared input
  // `times` (seconds), interpolated linearly, as the exporter bakes an action.
  struct Channel {
    size_t node;
    std::string path;  // rotation, weights
    std::vector<float> output;
    const char* type;  // VEC4 for rotation, SCALAR for weights
  };
  void animation(const std::string& name, const std::vector<float>& times, const std::vector<Channel>& channels) {
    const size_t input = doc_.floats(times, "SCALAR", 0, true);
    json samplers = json::array(), cj = json::array();
    for (const Channel& c : channels) {
      samplers.push_back(
          {{"input", input}, {"interpolation", "LINEAR"}, {"output", doc_.floats(c.output, c.type, 0, false)}});
      cj.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", c.node}, {"path", c.path}}}});
    }
    doc_.animation({{"name", name}, {"channels", cj}, {"samplers", samplers}});
  }

  std::string finish() const { return doc_.finish(kGenerator, "Scene"); }

 private:
  void light(const std::string& name, json l, const Trs& trs) {
    const size_t i = doc_.light(std::move(l));
    json nd = node(name, trs);
    nd["extensions"] = {{"KHR_lights_punctual", {{"light", i}}}};
    doc_.node(nd);
  }

  Document doc_;
};

// ---- textures ----

// Vertical stripes, 64 of them, 4 texels each, black and white, the one starting at the middle
// red (a marker a test can find): across the 3.2 m wall, 5 cm stripes.
std::vector<unsigned char> stripes_png() {
  constexpr uint32_t w = 256, h = 8;
  std::vector<unsigned char> rgb;
  for (uint32_t y = 0; y < h; ++y) {
    for (uint32_t x = 0; x < w; ++x) {
      const uint32_t stripe = x / 4;
      const std::array<unsigned char, 3> c = stripe == 32      ? std::array<unsigned char, 3>{220, 30, 30}
                                             : stripe % 2 == 0 ? std::array<unsigned char, 3>{235, 235, 235}
                                                               : std::array<unsigned char, 3>{20, 20, 20};
      rgb.insert(rgb.end(), c.begin(), c.end());
    }
  }
  return png_rgb(w, h, rgb);
}

// A UV test grid: 8 x 8 cells, light and dark, tinted by quadrant so the orientation shows.
std::vector<unsigned char> uv_grid_png() {
  constexpr uint32_t n = 32;
  const std::array<std::array<int, 3>, 4> tint = {{{255, 120, 120}, {120, 255, 120}, {120, 160, 255}, {255, 230, 110}}};
  std::vector<unsigned char> rgb;
  for (uint32_t y = 0; y < n; ++y) {
    for (uint32_t x = 0; x < n; ++x) {
      const int level = ((x / 4 + y / 4) % 2 == 0) ? 230 : 70;
      const auto& t = tint[(y < n / 2 ? 0 : 2) + (x < n / 2 ? 0 : 1)];
      for (int k = 0; k < 3; ++k) rgb.push_back(static_cast<unsigned char>(level * t[static_cast<size_t>(k)] / 255));
    }
  }
  return png_rgb(n, n, rgb);
}

// ---- geometry in an object's own space ----

// Blender's plane: a quad (or an nx x ny grid) in the XZ plane facing +Y, texture V along -Z.
Mesh plane(double hx, double hz, int nx = 1, int ny = 1) {
  Mesh m;
  add_grid(m, dvec3(0.0), {0, 1, 0}, {0, 0, -1}, hx, hz, nx, ny);
  return m;
}

Mesh cube(const dvec3& half) {
  Mesh m;
  add_box(m, dvec3(0.0), half);
  return m;
}

// Blender's icosphere: an icosahedron whose edges are cut `subdivisions` times, on the unit
// sphere scaled by r, smooth (vertex normals along the radius).
Mesh icosphere(double r, int subdivisions) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<dvec3> v = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                          {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  for (dvec3& p : v) p = glm::normalize(p);
  std::vector<std::array<uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    const auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(glm::normalize(v[a] + v[b]));
      const auto i = static_cast<uint32_t>(v.size() - 1);
      mid.emplace(key, i);
      return i;
    };
    std::vector<std::array<uint32_t, 3>> next;
    for (const auto& t : f) {
      const uint32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({t[1], bc, ab});
      next.push_back({t[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    f = std::move(next);
  }
  Mesh m;
  for (const dvec3& p : v) m.vertex(p * r, p, {0.5 + std::atan2(p.z, p.x) / (2.0 * kPi), 0.5 + std::asin(p.y) / kPi});
  for (const auto& t : f) m.triangle(t[0], t[1], t[2]);
  return m;
}

// ---- the scenes ----

// The scene: a room corner with a wall mirror, a thin glass pane in front of a box, two
// tint panes and a second box; one 40 cd point light.
std::string mirror_room() {
  Exporter e;
  const dquat face_z = about(90, {1, 0, 0});   // a plane's +Y turned to +Z
  const dquat face_x = about(-90, {0, 0, 1});  // ... to +X
  e.object("Floor", plane(2.5, 2.5, 10, 10), e.material(principled("Floor", {0.55, 0.5, 0.45, 1}, 0.0, 0.7)), {});
  const int wall = e.material(principled("Wall", {0.75, 0.75, 0.72, 1}, 0.0, 0.9));
  e.object("BackWall", plane(2.5, 1.25, 8, 4), wall, {{0, 1.25, -2.5}, face_z});
  e.object("SideWall", plane(1.25, 2.5, 4, 8), wall, {{-2.5, 1.25, 0}, face_x});
  // The mirror hangs 2 cm in front of the side wall, 2.2 m along it, 1.4 m high.
  e.object("Mirror", plane(0.7, 1.1), e.material(principled("Mirror", {0.9, 0.9, 0.9, 1}, 1.0, 0.0)),
           {{-2.48, 1.25, -0.6}, face_x});
  // The glass pane stands on the floor; the orange box is behind it.
  e.object("Glass", plane(0.5, 0.6), e.material(glass("Glass", 0.0)), {{0.6, 0.62, -0.4}, face_z});
  e.object("Cube", cube(dvec3(1.0)), e.material(principled("Orange", {0.8, 0.3, 0.08, 1}, 0.0, 0.5)),
           {{0.6, 0.25, -1.2}, about(15, {0, 1, 0}), dvec3(0.25)});
  e.object("Cube.001", cube(dvec3(1.0)), e.material(principled("Green", {0.15, 0.55, 0.2, 1}, 0.0, 0.5)),
           {{-1.5, 0.6, -1.5}, about(20, {0, 1, 0}), {0.3, 0.6, 0.3}});
  e.object("TintRed", plane(0.35, 0.5), e.material(blended("TintRed", {0.9, 0.1, 0.1, 0.4})),
           {{1.0, 0.75, 0.7}, about(25, {0, 1, 0}) * face_z});
  e.object("TintBlue", plane(0.4, 0.5), e.material(blended("TintBlue", {0.1, 0.2, 0.9, 0.4})),
           {{-0.6, 0.8, -1.9}, about(-30, {0, 1, 0}) * face_z});
  e.point_light("Light", {0, 2.4, 0.5}, 40.0);
  e.camera("Camera", {1.6, 1.6, 3.4}, {-0.9, 0.9, -1.0}, 0.9);
  return e.finish();
}

// What glass-slab and thin-pane share: a striped wall 0.8 m behind the glass, which stands on a
// stand 0.3 m high (so that every line of sight through the glass ends on the wall), seen through
// it at 30 degrees.
const dvec3 kGlassCentre(0.0, 0.9, -0.7);
constexpr double kWallZ = -1.5;

void striped_wall_and_view(Exporter& e) {
  e.object("Floor", plane(2.0, 2.0, 8, 8), e.material(principled("Floor", {0.5, 0.5, 0.5, 1}, 0.0, 0.8)), {});
  json wall = principled("Stripes", dvec4(1.0), 0.0, 0.8);
  wall["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", e.texture("stripes", stripes_png())}};
  e.object("Wall", plane(1.6, 1.0, 8, 4), e.material(wall), {{0, 1.0, kWallZ}, about(90, {1, 0, 0})});
  e.object("Stand", cube({0.55, 0.14, 0.15}), e.material(principled("Stand", {0.15, 0.15, 0.15, 1}, 0.0, 0.6)),
           {{kGlassCentre.x, 0.14, kGlassCentre.z}});
  e.point_light("Light", {0.8, 2.6, 1.2}, 50.0);
  // The camera looks at the glass's centre from 3 m, 30 degrees off its normal (+Z) about Y.
  const double a = 30.0 * kPi / 180.0, d = 3.0;
  e.camera("Camera", kGlassCentre + dvec3(d * std::sin(a), 0.4, d * std::cos(a)), kGlassCentre, 0.75);
}

// A closed glass slab 20 cm thick (KHR_materials_volume): what is behind it shifts.
std::string glass_slab() {
  Exporter e;
  striped_wall_and_view(e);
  e.object("Slab", cube({0.5, 0.6, 0.1}), e.material(glass("Glass", 0.2)), {kGlassCentre});
  return e.finish();
}

// The same scene with the glass a single thin-walled quad (no volume) at the slab's middle: what
// is behind it must not shift.
std::string thin_pane() {
  Exporter e;
  striped_wall_and_view(e);
  e.object("Pane", plane(0.5, 0.6), e.material(glass("Glass", 0.0)), {kGlassCentre, about(90, {1, 0, 0})});
  return e.finish();
}

// A downloaded sample as it comes: a textured box, a smooth metal icosphere (curved: not a
// mirror) and a clear-coated sheet, around (3, 1, -2); no lights, no camera.
std::string no_lights_no_camera() {
  Exporter e;
  json boxm = principled("UVGrid", dvec4(1.0), 0.0, 0.5);
  boxm["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", e.texture("uv_grid", uv_grid_png())}};
  e.object("Cube", cube(dvec3(1.0)), e.material(boxm), {{2.4, 0.95, -2.0}, about(-20, {0, 1, 0}), dvec3(0.4)});
  e.object("Icosphere", icosphere(1.0, 1), e.material(principled("Chrome", {0.95, 0.93, 0.88, 1}, 1.0, 0.05)),
           {{3.6, 1.0, -2.0}, kIdentity, dvec3(0.45)});
  json coat = principled("ClearcoatRed", {0.6, 0.04, 0.04, 1}, 0.0, 0.6);
  coat["extensions"] = {{"KHR_materials_clearcoat", {{"clearcoatFactor", 1.0}, {"clearcoatRoughnessFactor", 0.03}}}};
  e.object("Sheet", plane(1.3, 0.9, 4, 4), e.material(coat), {{3.0, 0.55, -2.0}});
  return e.finish();
}

// Every primitive mode but triangles, beside a ground of triangles; one sun.
std::string lines_points() {
  Exporter e;
  e.object("Ground", plane(2.0, 2.0, 4, 4), e.material(principled("Ground", {0.45, 0.45, 0.45, 1}, 0.0, 0.9)), {});
  // The axis cross: X red, Y green, Z blue (COLOR_0), 1 m each way through its origin.
  std::vector<dvec3> axes, colors;
  for (int k = 0; k < 3; ++k) {
    dvec3 d(0.0), c(0.0);
    d[k] = 0.5;
    c[k] = 1.0;
    axes.insert(axes.end(), {-d, d});
    colors.insert(colors.end(), {c, c});
  }
  e.wire("Axes", Mode::Lines, axes, {0, 1, 2, 3, 4, 5}, colors, e.material(principled("Axes", dvec4(1.0), 0.0, 1.0)),
         {{-0.75, 0.65, 0.2}});
  std::vector<dvec3> zigzag;
  for (int i = 0; i <= 8; ++i) zigzag.push_back({0.15 * i, i % 2 == 0 ? 0.0 : 0.3, 0.0});
  e.wire("ZigZag", Mode::LineStrip, zigzag, {}, {}, e.material(principled("Yellow", {0.9, 0.8, 0.1, 1}, 0.0, 1.0)),
         {{-0.3, 0.1, 0.9}});
  const std::vector<dvec3> square = {{-0.3, -0.3, 0}, {0.3, -0.3, 0}, {0.3, 0.3, 0}, {-0.3, 0.3, 0}};
  e.wire("Square", Mode::LineLoop, square, {0, 1, 2, 3}, {},
         e.material(principled("Cyan", {0.1, 0.8, 0.9, 1}, 0.0, 1.0)), {{1.0, 0.6, -0.3}, about(-20, {0, 1, 0})});
  std::vector<dvec3> points;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 8; ++i) points.push_back({-1.4 + 0.4 * i, 1.1 + 0.25 * j, 0.0});
  e.wire("Points", Mode::Points, points, {}, {}, e.material(principled("Magenta", {0.9, 0.1, 0.8, 1}, 0.0, 1.0)),
         {{0, 0, -1.5}});
  e.sun("Sun", {2, 4, 3}, {0, 0, 0}, 3.0);
  e.camera("Camera", {0.6, 1.8, 4.2}, {0, 0.6, -0.2}, 0.7);
  return e.finish();
}

// A box on a floor under a spot light, seen by two cameras (--camera 1 picks the second).
std::string two_cameras() {
  Exporter e;
  e.object("Floor", plane(3.0, 3.0, 8, 8), e.material(principled("Floor", {0.6, 0.6, 0.6, 1}, 0.0, 0.8)), {});
  e.object("Cube", cube(dvec3(1.0)), e.material(principled("Box", {0.7, 0.45, 0.15, 1}, 0.0, 0.5)),
           {{0, 0.4, 0}, about(30, {0, 1, 0}), dvec3(0.4)});
  e.spot_light("Spot", {1.5, 3.0, 1.5}, {0, 0.4, 0}, watts_to_candela(1000.0), 0.45, 0.6);
  e.camera("Camera", {0, 1.5, 4.5}, {0, 0.4, 0}, 0.6);
  e.camera("Camera.001", {-3.5, 3.0, -2.0}, {0, 0.3, 0}, 0.8);
  return e.finish();
}

// A box with a morph target (its top raised 0.6 m) at weight 0, and an action that turns it half
// a turn about Y and raises the top and lowers it again over 2 s; the first frame is the rest pose.
std::string animated() {
  Exporter e;
  e.object("Floor", plane(2.0, 2.0, 8, 8), e.material(principled("Floor", {0.6, 0.6, 0.6, 1}, 0.0, 0.8)), {});
  const Mesh box = cube(dvec3(0.5));
  std::vector<dvec3> raise;
  for (const dvec3& p : box.pos) raise.push_back({0.0, p.y > 0.0 ? 0.6 : 0.0, 0.0});
  const size_t cube_node =
      e.object("Cube", box, e.material(principled("Box", {0.2, 0.4, 0.8, 1}, 0.0, 0.5)), {{0, 0.5, 0}}, {raise}, {0.0});
  const std::vector<float> times = {0.0f, 0.5f, 1.0f, 1.5f, 2.0f};
  std::vector<float> rotation, weights = {0.0f, 0.5f, 1.0f, 0.5f, 0.0f};
  for (size_t i = 0; i < times.size(); ++i) {
    const dquat q = about(90.0 * times[i], {0, 1, 0});
    for (const double c : {q.x, q.y, q.z, q.w}) rotation.push_back(static_cast<float>(round6(c)) + 0.0f);
  }
  e.animation("CubeAction", times,
              {{cube_node, "rotation", rotation, "VEC4"}, {cube_node, "weights", weights, "SCALAR"}});
  e.point_light("Light", {1.0, 2.5, 1.5}, 30.0);
  e.camera("Camera", {2.0, 1.6, 3.8}, {0, 0.7, 0}, 0.7);
  return e.finish();
}

const std::vector<NamedScene> kScenes = {{"mirror-room", mirror_room},   {"glass-slab", glass_slab},
                                         {"thin-pane", thin_pane},       {"no-lights-no-camera", no_lights_no_camera},
                                         {"lines-points", lines_points}, {"two-cameras", two_cameras},
                                         {"animated", animated}};

}  // namespace

std::vector<std::string> plain_suite_names() { return scene_names(kScenes); }

std::string plain_suite_gltf(const std::string& name) { return scene_gltf(kScenes, name, "plain-glTF scene"); }

void write_plain_suite(const std::string& dir) { write_scenes(dir, kScenes); }

}  // namespace onyx
