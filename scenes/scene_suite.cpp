// The scene suite generator (scenes/scene_suite.hpp).
#include "scenes/scene_suite.hpp"

#include <array>
#include <cmath>
#include <cstdint>

#include "scenes/gltf_writer.hpp"

namespace onyx {
namespace {

using glm::dvec2;
using glm::dvec3;
using namespace gltf_writer;  // the generators' shared writer (scenes/gltf_writer.hpp)

// 16x16 stained glass: coloured panes separated by dark lead lines.
std::vector<unsigned char> stained_glass_png() {
  const unsigned char panes[4][3] = {{200, 40, 40}, {40, 80, 200}, {230, 190, 40}, {40, 160, 70}};
  std::vector<unsigned char> rgb;
  for (uint32_t y = 0; y < 16; ++y) {
    for (uint32_t x = 0; x < 16; ++x) {
      const bool lead = x % 8 == 0 || y % 8 == 0 || x == y || x + y == 15;
      const unsigned char* c = panes[((y / 8) * 2 + x / 8 + (x > y ? 1 : 0)) % 4];
      for (int k = 0; k < 3; ++k) rgb.push_back(lead ? 30 : c[k]);
    }
  }
  return png_rgb(16, 16, rgb);
}

std::vector<unsigned char> checker_png(const std::array<unsigned char, 3>& c0, const std::array<unsigned char, 3>& c1) {
  std::vector<unsigned char> rgb;
  for (uint32_t y = 0; y < 16; ++y) {
    for (uint32_t x = 0; x < 16; ++x) {
      const auto& c = ((x / 4 + y / 4) % 2 == 0) ? c0 : c1;
      rgb.insert(rgb.end(), c.begin(), c.end());
    }
  }
  return png_rgb(16, 16, rgb);
}

// ---- geometry (world space, double until written) ----

// A UV sphere: triangle fans at the poles, so no triangle is degenerate.
void add_sphere(Mesh& m, const dvec3& c, double r, uint32_t slices, uint32_t stacks) {
  const auto base = static_cast<uint32_t>(m.pos.size());
  const uint32_t row = slices + 1;
  for (uint32_t i = 0; i <= stacks; ++i) {
    const double th = kPi * i / stacks;
    for (uint32_t j = 0; j <= slices; ++j) {
      const double ph = 2.0 * kPi * (j % slices) / slices;
      const double st = (i == 0 || i == stacks) ? 0.0 : std::sin(th);  // exact poles (welded)
      const double ct = i == 0 ? 1.0 : i == stacks ? -1.0 : std::cos(th);
      const dvec3 n(st * std::cos(ph), ct, st * std::sin(ph));
      m.vertex(c + n * r, n, {double(j) / slices, 1.0 - double(i) / stacks});
    }
  }
  for (uint32_t i = 0; i < stacks; ++i) {
    for (uint32_t j = 0; j < slices; ++j) {
      const uint32_t a = base + i * row + j, b = a + 1, d = a + row, e = d + 1;
      if (i != 0) m.triangle(a, b, e);
      if (i + 1 != stacks) m.triangle(a, e, d);
    }
  }
}

// A torus around the Y axis, wrapping without seam vertices (a closed manifold).
void add_torus(Mesh& m, const dvec3& c, double major, double minor, uint32_t nu, uint32_t nv) {
  const auto base = static_cast<uint32_t>(m.pos.size());
  for (uint32_t i = 0; i < nu; ++i) {
    const double ph = 2.0 * kPi * i / nu;
    const dvec3 radial(std::cos(ph), 0.0, std::sin(ph));
    for (uint32_t j = 0; j < nv; ++j) {
      const double th = 2.0 * kPi * j / nv;
      // A gentle ripple on the tube makes the surface less regular (still smooth).
      const double r = minor * (1.0 + 0.04 * std::sin(7.0 * ph + 3.0 * th));
      const dvec3 n = radial * std::cos(th) + dvec3(0, std::sin(th), 0);
      m.vertex(c + radial * major + n * r, n, {double(i) / nu, double(j) / nv});
    }
  }
  // Normals: recompute from the rippled surface (central differences of the grid).
  for (uint32_t i = 0; i < nu; ++i) {
    for (uint32_t j = 0; j < nv; ++j) {
      const dvec3 du = m.pos[base + ((i + 1) % nu) * nv + j] - m.pos[base + ((i + nu - 1) % nu) * nv + j];
      const dvec3 dv = m.pos[base + i * nv + (j + 1) % nv] - m.pos[base + i * nv + (j + nv - 1) % nv];
      dvec3 n = glm::normalize(glm::cross(dv, du));
      if (glm::dot(n, m.nrm[base + i * nv + j]) < 0.0) n = -n;
      m.nrm[base + i * nv + j] = n;
    }
  }
  for (uint32_t i = 0; i < nu; ++i) {
    for (uint32_t j = 0; j < nv; ++j) {
      const uint32_t a = base + i * nv + j, b = base + ((i + 1) % nu) * nv + j;
      const uint32_t d = base + i * nv + (j + 1) % nv, e = base + ((i + 1) % nu) * nv + (j + 1) % nv;
      m.triangle(a, b, e);
      m.triangle(a, e, d);
    }
  }
}

// A bowl: the hemisphere of radius r around c on the side opposite `axis` (unit), open towards
// +axis, its normals pointing in (the concave side faces the way the bowl opens). Seen from a
// point on the open side each line of sight meets it at most once. A fan closes the pole.
void add_bowl(Mesh& m, const dvec3& c, double r, const dvec3& axis, uint32_t slices, uint32_t stacks) {
  const auto base = static_cast<uint32_t>(m.pos.size());
  const dvec3 a = glm::normalize(axis);
  const dvec3 u = glm::normalize(glm::cross(up_for(a), a));
  const dvec3 v = glm::cross(a, u);
  const uint32_t row = slices + 1;
  for (uint32_t i = 0; i <= stacks; ++i) {  // i = 0: the rim; i = stacks: the pole (-axis)
    const double th = 0.5 * kPi * i / stacks;
    const double ct = i == stacks ? 0.0 : std::cos(th), st = i == stacks ? 1.0 : std::sin(th);
    for (uint32_t j = 0; j <= slices; ++j) {
      const double ph = 2.0 * kPi * (j % slices) / slices;
      const dvec3 out = (u * std::cos(ph) + v * std::sin(ph)) * ct - a * st;
      m.vertex(c + out * r, -out, {double(j) / slices, double(i) / stacks});
    }
  }
  for (uint32_t i = 0; i < stacks; ++i) {
    for (uint32_t j = 0; j < slices; ++j) {
      const uint32_t p = base + i * row + j, q = p + 1, d = p + row, e = d + 1;
      m.triangle(p, q, e);
      if (i + 1 != stacks) m.triangle(p, e, d);
    }
  }
}

// An open truncated cone (a lamp shade) around the Y axis: radius r0 at y0, r1 at y1.
void add_shade(Mesh& m, const dvec3& c, double r0, double y0, double r1, double y1, uint32_t segments) {
  const auto base = static_cast<uint32_t>(m.pos.size());
  const double slope = (r0 - r1) / (y1 - y0);
  for (uint32_t j = 0; j <= segments; ++j) {
    const double ph = 2.0 * kPi * (j % segments) / segments;
    const dvec3 radial(std::cos(ph), 0.0, std::sin(ph));
    const dvec3 n = radial + dvec3(0, slope, 0);
    m.vertex(c + radial * r0 + dvec3(0, y0, 0), n, {double(j) / segments, 0});
    m.vertex(c + radial * r1 + dvec3(0, y1, 0), n, {double(j) / segments, 1});
  }
  for (uint32_t j = 0; j < segments; ++j) {
    const uint32_t a = base + 2 * j, b = a + 2, d = a + 1, e = a + 3;
    m.triangle(a, b, e);
    m.triangle(a, e, d);
  }
}

// ---- the glTF writer: world-space meshes on nodes without transforms, onyx's extras ----

class Gltf {
 public:
  int material(json m) { return doc_.material(std::move(m)); }

  int texture(const std::vector<unsigned char>& png) {
    return doc_.texture(png, {{"magFilter", 9729}, {"minFilter", 9729}, {"wrapS", 10497}, {"wrapT", 10497}});
  }

  // `extras`: the glTF mesh's extras (null: none).
  void mesh(const std::string& name, const Mesh& m, int mat, const json& extras = nullptr) {
    std::vector<float> p, n, t;
    for (size_t i = 0; i < m.pos.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        p.push_back(static_cast<float>(m.pos[i][k]) + 0.0f);  // + 0.0f: no -0
        n.push_back(static_cast<float>(m.nrm[i][k]) + 0.0f);
      }
      // glTF's V runs down the image (V = 0 is its top row); the suite's uv are (u, up).
      t.push_back(static_cast<float>(m.uv[i].x));
      t.push_back(static_cast<float>(1.0 - m.uv[i].y) + 0.0f);
    }
    json attributes = {{"POSITION", doc_.floats(p, "VEC3", 34962, true)},
                       {"NORMAL", doc_.floats(n, "VEC3", 34962, false)}};
    // TEXCOORD_0 only where a texture reads it.
    if (doc_.textured(mat)) attributes["TEXCOORD_0"] = doc_.floats(t, "VEC2", 34962, false);
    json prim = {{"attributes", attributes}, {"indices", doc_.indices(m.idx, 5125)}, {"material", mat}, {"mode", 4}};
    json mesh = {{"name", name}, {"primitives", json::array({prim})}};
    if (!extras.is_null()) mesh["extras"] = extras;
    doc_.node({{"name", name}, {"mesh", doc_.mesh(mesh)}});
  }

  void point_light(const std::string& name, const dvec3& p, const dvec3& color, double intensity) {
    light_node(name, p, nullptr,
               doc_.light({{"name", name}, {"type", "point"}, {"color", vec(color)}, {"intensity", intensity}}));
  }

  void spot_light(const std::string& name, const dvec3& p, const dvec3& target, const dvec3& color, double intensity,
                  double inner, double outer) {
    light_node(name, p, &target,
               doc_.light({{"name", name},
                           {"type", "spot"},
                           {"color", vec(color)},
                           {"intensity", intensity},
                           {"spot", {{"innerConeAngle", inner}, {"outerConeAngle", outer}}}}));
  }

  void camera(const std::string& name, const dvec3& eye, const dvec3& target, double yfov) {
    const size_t c = doc_.camera(
        {{"name", name},
         {"type", "perspective"},
         {"perspective", {{"aspectRatio", round6(4.0 / 3.0)}, {"yfov", yfov}, {"znear", 0.05}, {"zfar", 100.0}}}});
    doc_.node(
        {{"name", name}, {"camera", c}, {"translation", vec(eye)}, {"rotation", quat(look_rotation(eye, target))}});
  }

  std::string finish(const std::string& scene_name) const { return doc_.finish("onyx scenes/make_scenes", scene_name); }

 private:
  void light_node(const std::string& name, const dvec3& p, const dvec3* target, size_t light) {
    json node = {
        {"name", name}, {"translation", vec(p)}, {"extensions", {{"KHR_lights_punctual", {{"light", light}}}}}};
    if (target != nullptr) node["rotation"] = quat(look_rotation(p, *target));
    doc_.node(node);
  }

  Document doc_;
};
json pbr(const std::string& name, const dvec3& c, double alpha = 1.0, double metallic = 0.0, double roughness = 0.8) {
  return {
      {"name", name},
      {"pbrMetallicRoughness",
       {{"baseColorFactor", {c.x, c.y, c.z, alpha}}, {"metallicFactor", metallic}, {"roughnessFactor", roughness}}}};
}

json textured(const std::string& name, int tex) {
  json m = pbr(name, {1, 1, 1});
  m["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", tex}};
  return m;
}

json mirror(const std::string& name, double reflectance) {
  json m = pbr(name, {0.95, 0.95, 0.95}, 1.0, 1.0, 0.0);
  m["extras"] = {{"onyx", {{"specular", "mirror"}, {"reflectance", reflectance}}}};
  return m;
}

json glass(const std::string& name, json onyx_extras) {
  json m = pbr(name, {0.95, 0.97, 1.0}, 1.0, 0.0, 0.0);
  m["extensions"] = {{"KHR_materials_transmission", {{"transmissionFactor", 1.0}}},
                     {"KHR_materials_ior", {{"ior", 1.5}}}};
  onyx_extras["specular"] = "refractive";
  m["extras"] = {{"onyx", onyx_extras}};
  return m;
}

// ---- the scenes ----

std::string bathroom() {
  Gltf g;
  const dvec3 up(0, 1, 0);
  // Room 6 x 2.8 x 6 m, walls and ceiling facing in.
  Mesh walls;
  add_quad(walls, {0, 1.4, -3}, {0, 0, 1}, up, 3, 1.4);
  add_quad(walls, {0, 1.4, 3}, {0, 0, -1}, up, 3, 1.4);
  add_quad(walls, {-3, 1.4, 0}, {1, 0, 0}, up, 3, 1.4);
  add_quad(walls, {3, 1.4, 0}, {-1, 0, 0}, up, 3, 1.4);
  add_quad(walls, {0, 2.8, 0}, {0, -1, 0}, {0, 0, -1}, 3, 3);
  g.mesh("walls", walls, g.material(pbr("tiles", {0.85, 0.88, 0.9})));
  // Partially specular floor.
  Mesh floor;
  add_quad(floor, {0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 3, 3);
  json fm = pbr("polished floor", {0.45, 0.42, 0.4}, 1.0, 0.0, 0.2);
  fm["extras"] = {{"onyx", {{"specular", "partial"}, {"reflectance", 0.3}}}};
  g.mesh("floor", floor, g.material(fm));
  // Wall mirror over the basin on the back wall.
  Mesh mir;
  add_quad(mir, {0, 1.55, -2.99}, {0, 0, 1}, up, 0.6, 0.45);
  const int mirror_material = g.material(mirror("mirror", 0.9));
  g.mesh("wall mirror", mir, mirror_material);
  // A mirror on the front wall behind the camera, facing the wall mirror: the wall mirror shows
  // it, and in it the wall mirror again (reflections of reflections, section 5.2).
  Mesh front_mirror;
  add_quad(front_mirror, {-0.6, 1.45, 2.99}, {0, 0, -1}, up, 0.7, 0.6);
  g.mesh("front mirror", front_mirror, mirror_material);
  Mesh basin;
  add_box(basin, {0, 0.8, -2.75}, {0.35, 0.08, 0.22});
  g.mesh("basin", basin, g.material(pbr("porcelain", {0.95, 0.95, 0.93}, 1.0, 0.0, 0.3)));
  // Tub in the back left corner.
  Mesh tub;
  add_box(tub, {-2.2, 0.3, -1.6}, {0.75, 0.3, 1.35});
  g.mesh("tub", tub, g.material(pbr("enamel", {0.97, 0.97, 0.97}, 1.0, 0.0, 0.25)));
  // Shower in the back right corner: a glass door (thin slab) in front of a tray.
  Mesh tray;
  add_box(tray, {2.4, 0.04, -2.4}, {0.58, 0.04, 0.58});
  g.mesh("shower tray", tray, g.material(pbr("tray", {0.8, 0.8, 0.82})));
  Mesh door_glass;
  add_box(door_glass, {2.4, 1.05, -1.8}, {0.55, 0.95, 0.006});
  // The door's glass is patterned (the stained glass of the entrance door's window): the light
  // through it is filtered by the pattern (figure 4.14).
  const int stained = g.texture(stained_glass_png());
  json shower_glass = glass("shower glass", {{"transmittance", 0.9}, {"reflectance", 0.08}});
  shower_glass["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", stained}};
  g.mesh("shower door", door_glass, g.material(shower_glass));
  // A frosted bath screen standing on the tub's rim (translucency, section 3.4).
  Mesh screen;
  add_box(screen, {-1.47, 1.15, -2.1}, {0.012, 0.55, 0.55});
  g.mesh("bath screen", screen,
         g.material(glass(
             "frosted screen",
             {{"translucency_fog", 0.6}, {"shear_jitter", 0.03}, {"transmittance", 0.85}, {"reflectance", 0.05}})));
  // Entrance door on the right wall with a stained glass window.
  Mesh door;
  add_box(door, {2.97, 1.0, 1.5}, {0.03, 1.0, 0.45});
  g.mesh("door", door, g.material(pbr("wood", {0.45, 0.28, 0.15})));
  Mesh window;
  add_quad(window, {2.935, 1.45, 1.5}, {-1, 0, 0}, up, 0.25, 0.35);
  json wm = textured("stained glass", stained);
  wm["alphaMode"] = "BLEND";
  wm["pbrMetallicRoughness"]["baseColorFactor"] = {1.0, 1.0, 1.0, 0.7};
  wm["doubleSided"] = true;
  g.mesh("stained glass", window, g.material(wm));
  // Four lights: two ceiling points, a spot over the tub and one on the mirror.
  g.point_light("ceiling left", {-1.2, 2.6, 0.5}, {1.0, 0.95, 0.85}, 8.0);
  g.point_light("ceiling right", {1.2, 2.6, 0.5}, {1.0, 0.95, 0.85}, 8.0);
  g.spot_light("tub spot", {-2.0, 2.7, -1.2}, {-2.2, 0.3, -1.6}, {1.0, 1.0, 1.0}, 15.0, 0.3, 0.6);
  g.spot_light("mirror spot", {0, 2.6, -2.2}, {0, 1.2, -2.9}, {1.0, 0.98, 0.9}, 10.0, 0.35, 0.7);
  g.camera("view", {0.6, 1.65, 2.6}, {-0.2, 1.0, -2.6}, 1.1);
  return g.finish("bathroom");
}

std::string mirrors() {
  Gltf g;
  const dvec3 up(0, 1, 0);
  Mesh floor;
  add_grid(floor, {0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 4, 4, 16, 16);
  g.mesh("floor", floor, g.material(pbr("floor", {0.5, 0.45, 0.4})));
  const int mm = g.material(mirror("mirror", 0.92));
  Mesh back, front, side;
  add_quad(back, {0, 1.3, -3}, {0, 0, 1}, up, 2.5, 1.2);
  add_quad(front, {0, 1.3, 3}, {0, 0, -1}, up, 2.5, 1.2);
  add_quad(side, {-3.5, 1.3, 0}, {1, 0, 0}, up, 2.5, 1.2);
  g.mesh("mirror back", back, mm);
  g.mesh("mirror front", front, mm);
  g.mesh("mirror side", side, mm);
  const dvec3 colors[3] = {{0.8, 0.2, 0.15}, {0.2, 0.6, 0.25}, {0.2, 0.3, 0.85}};
  const dvec3 centres[3] = {{-1.0, 0.3, -0.5}, {0.6, 0.5, 0.4}, {0.2, 0.2, -1.6}};
  const dvec3 halves[3] = {{0.3, 0.3, 0.3}, {0.25, 0.5, 0.25}, {0.4, 0.2, 0.2}};
  for (int i = 0; i < 3; ++i) {
    Mesh b;
    add_box(b, centres[i], halves[i]);
    g.mesh("box " + std::to_string(i), b, g.material(pbr("box " + std::to_string(i), colors[i])));
  }
  g.point_light("lamp", {0.5, 2.8, 0.5}, {1, 1, 1}, 12.0);
  g.camera("view", {1.8, 1.5, 2.4}, {-0.6, 0.8, -3.0}, 0.9);
  return g.finish("mirrors");
}

std::string glass_stack() {
  Gltf g;
  const dvec3 up(0, 1, 0);
  Mesh bg;
  add_quad(bg, {0, 0, -5}, {0, 0, 1}, up, 4, 3);
  g.mesh("background", bg, g.material(textured("background", g.texture(checker_png({220, 220, 220}, {60, 60, 60})))));
  const dvec3 colors[8] = {{1, 0.2, 0.2}, {0.2, 1, 0.2}, {0.2, 0.3, 1}, {1, 1, 0.2},
                           {1, 0.2, 1},   {0.2, 1, 1},   {1, 0.6, 0.2}, {0.6, 0.2, 1}};
  for (int i = 0; i < 8; ++i) {
    Mesh layer;
    const double x = -1.4 + 0.4 * i, y = (i % 2 == 0 ? -0.3 : 0.3), z = -4.5 + 0.5 * i;
    add_quad(layer, {x, y, z}, {0, 0, 1}, up, 1.2, 0.9);
    json m = pbr("layer " + std::to_string(i), colors[i], 0.3 + 0.3 * i / 7.0);
    m["alphaMode"] = "BLEND";
    m["doubleSided"] = true;
    g.mesh("layer " + std::to_string(i), layer, g.material(m));
  }
  // Two transparent quads crossing each other (and some layers) at +-35 degrees about Y.
  for (int i = 0; i < 2; ++i) {
    const double a = (i == 0 ? 1.0 : -1.0) * 35.0 * kPi / 180.0;
    Mesh q;
    add_quad(q, {0, 0, -2.0}, {std::sin(a), 0, std::cos(a)}, up, 1.5, 1.0);
    json m = pbr("crossing " + std::to_string(i), i == 0 ? dvec3(0.9, 0.9, 0.3) : dvec3(0.3, 0.9, 0.9), 0.45);
    m["alphaMode"] = "BLEND";
    m["doubleSided"] = true;
    g.mesh("crossing " + std::to_string(i), q, g.material(m));
  }
  g.point_light("light", {0, 3, 2}, {1, 1, 1}, 20.0);
  g.camera("view", {0.3, 0.2, 3.0}, {0, 0, -3}, 0.9);
  return g.finish("glass-stack");
}

std::string shadows() {
  Gltf g;
  Mesh floor;
  add_grid(floor, {0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 8, 8, 24, 24);
  g.mesh("floor", floor, g.material(pbr("floor", {0.7, 0.7, 0.7})));
  Mesh closed;
  add_box(closed, {-1.6, 0.5, -0.4}, {0.5, 0.5, 0.5});
  g.mesh("closed box", closed, g.material(pbr("closed box", {0.8, 0.3, 0.2})));
  Mesh open;
  add_box(open, {1.6, 0.4, -0.4}, {0.45, 0.4, 0.45}, true);
  json om = pbr("open box", {0.2, 0.5, 0.8});
  om["doubleSided"] = true;
  g.mesh("open box", open, g.material(om));
  Mesh card;
  add_quad(card, {0, 1.0, -1.8}, glm::normalize(dvec3(0, 0.4, 1)), {0, 1, 0}, 0.6, 0.4);
  json cm = pbr("card", {0.3, 0.8, 0.3});
  cm["doubleSided"] = true;
  g.mesh("card", card, g.material(cm));
  // The lamp: a point light inside an open shade; the camera, lower than the shade's rim and off
  // to the side, sits in the shade's shadow.
  const dvec3 lamp(0, 3.0, 0);
  Mesh shade;
  add_shade(shade, {lamp.x, 0, lamp.z}, 0.5, 2.6, 0.3, 3.4, 32);
  json sm = pbr("shade", {0.9, 0.85, 0.7});
  sm["doubleSided"] = true;
  g.mesh("lamp shade", shade, g.material(sm));
  g.point_light("bulb", lamp, {1, 0.95, 0.85}, 25.0);
  g.camera("view", {0.4, 2.2, 4.0}, {0, 0.5, -0.5}, 0.9);
  return g.finish("shadows");
}

std::string frosted() {
  Gltf g;
  const dvec3 up(0, 1, 0);
  Mesh floor;
  add_quad(floor, {0, 0, -2}, {0, 1, 0}, {0, 0, -1}, 5, 5);
  g.mesh("floor", floor, g.material(pbr("floor", {0.6, 0.6, 0.6})));
  Mesh pane;
  add_box(pane, {0, 1.1, 0}, {1.6, 1.1, 0.01});
  g.mesh("frosted pane", pane,
         g.material(glass(
             "frosted glass",
             {{"translucency_fog", 2.0}, {"shear_jitter", 0.02}, {"transmittance", 0.85}, {"reflectance", 0.05}})));
  const int t0 = g.texture(checker_png({230, 60, 50}, {240, 240, 230}));
  const int t1 = g.texture(checker_png({40, 90, 220}, {240, 240, 230}));
  const int t2 = g.texture(stained_glass_png());
  const double dist[3] = {0.15, 0.8, 2.5};
  const double xs[3] = {-0.9, 0.2, 1.0};
  const int tex[3] = {t0, t1, t2};
  for (int i = 0; i < 3; ++i) {
    Mesh b;
    add_box(b, {xs[i], 0.4 + 0.2 * i, -dist[i] - 0.3}, {0.3, 0.4 + 0.2 * i, 0.3});
    g.mesh("object at " + std::to_string(i), b, g.material(textured("object " + std::to_string(i), tex[i])));
  }
  Mesh poster;
  add_quad(poster, {0, 1.5, -6}, {0, 0, 1}, up, 2.0, 1.2);
  g.mesh("poster", poster, g.material(textured("poster", t2)));
  g.point_light("light", {0, 3.0, -1.5}, {1, 1, 1}, 20.0);
  g.camera("view", {0.2, 1.2, 3.0}, {0, 0.9, -2}, 0.9);
  return g.finish("frosted");
}

std::string clip_probe() {
  Gltf g;
  Mesh floor;
  add_quad(floor, {0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 4, 4);
  g.mesh("floor", floor, g.material(pbr("floor", {0.6, 0.6, 0.6})));
  Mesh torus;
  add_torus(torus, {0, 0.8, 0}, 1.4, 0.5, 160, 160);
  // Double-sided: where a clip opens the tube, its inside (the back faces) is what is seen.
  json tm = pbr("probe", {0.7, 0.6, 0.3}, 1.0, 0.0, 0.5);
  tm["doubleSided"] = true;
  g.mesh("dense torus", torus, g.material(tm));
  // The clip surface (chapter 8): a bowl around the front of the tube, open towards the camera,
  // so that every line of sight meets it once. It cuts the tube through; the clip shows the
  // tube's inside and the floor behind. Its material is a faint glass, for viewers that do not
  // know the extras key and draw it as an object.
  const dvec3 eye(0, 2.6, 4.2);
  const dvec3 cut(0, 0.8, 1.4);
  Mesh bowl;
  add_bowl(bowl, cut, 0.75, eye - cut, 40, 10);  // deeper than the tube (0.52), above the floor
  json bm = pbr("clip surface", {0.6, 0.8, 1.0}, 0.2, 0.0, 0.1);
  bm["alphaMode"] = "BLEND";
  bm["doubleSided"] = true;
  g.mesh("clip surface", bowl, g.material(bm), {{"onyx", {{"clip_surface", true}}}});
  g.point_light("light", {1.5, 4.0, 2.0}, {1, 1, 1}, 30.0);
  g.camera("view", eye, {0, 0.6, 0}, 0.8);
  return g.finish("clip-probe");
}

std::string brdf() {
  Gltf g;
  Mesh floor;
  add_quad(floor, {0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 7, 4);
  g.mesh("floor", floor, g.material(pbr("floor", {0.35, 0.35, 0.35})));
  const double alphas[5] = {0.05, 0.1, 0.2, 0.3, 0.4};
  for (int i = 0; i < 5; ++i) {
    Mesh s;
    add_sphere(s, {-4.0 + 2.0 * i, 0.8, 0}, 0.8, 48, 24);
    json m = pbr("ward " + std::to_string(i), {0.75, 0.3, 0.2}, 1.0, 0.0, round6(std::sqrt(alphas[i])));
    m["extras"] = {{"onyx", {{"ward_alpha", alphas[i]}}}};
    g.mesh("sphere " + std::to_string(i), s, g.material(m));
  }
  g.point_light("light", {1.0, 5.0, 4.0}, {1, 1, 1}, 60.0);
  g.camera("view", {0, 2.2, 7.5}, {0, 0.7, 0}, 0.8);
  return g.finish("brdf");
}

const std::vector<NamedScene> kScenes = {{"bathroom", bathroom}, {"mirrors", mirrors}, {"glass-stack", glass_stack},
                                         {"shadows", shadows},   {"frosted", frosted}, {"clip-probe", clip_probe},
                                         {"brdf", brdf}};

}  // namespace

std::vector<std::string> scene_suite_names() { return scene_names(kScenes); }

std::string scene_suite_gltf(const std::string& name) { return scene_gltf(kScenes, name, "suite scene"); }

void write_scene_suite(const std::string& dir) { write_scenes(dir, kScenes); }

}  // namespace onyx
