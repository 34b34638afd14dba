#include "techniques/frame/demo.hpp"

#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "io/texture_io.hpp"
#include "pipeline/api.hpp"

namespace onyx {
namespace {

struct Mesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::vec4> colors;
  std::vector<glm::vec4> texcoords;  // the floor: world x, z / 6
  std::vector<uint32_t> indices;
  void quad(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec3& d, const glm::vec4& col) {
    const auto base = static_cast<uint32_t>(positions.size());
    const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
    for (const auto& p : {a, b, c, d}) {
      positions.push_back(p);
      normals.push_back(n);
      colors.push_back(col);
      texcoords.emplace_back(p.x / 6.0f + 0.5f, p.z / 6.0f + 0.5f, 0.0f, 1.0f);
    }
    for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) indices.push_back(base + k);
  }
  void draw(Context& ctx) const {
    VertexInput v;
    v.positions = positions;
    v.colors = colors;
    if (ctx.lighting().enabled) v.normals = normals;
    v.texcoords = texcoords;
    ctx.draw_triangles(v, indices);
  }
  void draw_outline(Context& ctx) const {
    std::vector<uint32_t> lines;
    for (size_t q = 0; q + 5 < indices.size(); q += 6) {
      const uint32_t a = indices[q], b = indices[q + 1], c = indices[q + 2], d = indices[q + 5];
      for (uint32_t e : {a, b, b, c, c, d, d, a}) lines.push_back(e);
    }
    std::vector<glm::vec4> black(positions.size(), glm::vec4(0.05f, 0.05f, 0.05f, 1.0f));
    VertexInput v;
    v.positions = positions;
    v.colors = black;
    ctx.draw_lines(v, lines);
  }
};

Mesh make_floor() {
  Mesh m;
  const int n = 8;
  const float s = 6.0f / static_cast<float>(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const float x0 = -3.0f + static_cast<float>(i) * s, z0 = -3.0f + static_cast<float>(j) * s;
      const bool dark = (i + j) % 2 == 0;
      const glm::vec4 col = dark ? glm::vec4(0.25f, 0.27f, 0.32f, 1.0f) : glm::vec4(0.85f, 0.83f, 0.78f, 1.0f);
      m.quad({x0, 0, z0 + s}, {x0 + s, 0, z0 + s}, {x0 + s, 0, z0}, {x0, 0, z0}, col);
    }
  return m;
}

Mesh make_box(const glm::vec3& lo, const glm::vec3& hi) {
  Mesh m;
  const glm::vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                          {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  const glm::vec4 c(0.9f, 0.55f, 0.15f, 1.0f);
  m.quad(p[4], p[5], p[6], p[7], c);          // front (+z)
  m.quad(p[1], p[0], p[3], p[2], c * 0.6f);   // back
  m.quad(p[0], p[4], p[7], p[3], c * 0.75f);  // left
  m.quad(p[5], p[1], p[2], p[6], c * 0.85f);  // right
  m.quad(p[3], p[7], p[6], p[2], c * 1.0f);   // top
  for (auto& col : m.colors) col.a = 1.0f;
  return m;
}

// A vertical quad through the origin rotated about y, lifted by `y0`.
Mesh make_panel(float degrees, float half_width, float y0, float y1, const glm::vec4& col) {
  const glm::mat4 r = glm::rotate(glm::mat4(1.0f), glm::radians(degrees), glm::vec3(0, 1, 0));
  auto at = [&](float x, float y) { return glm::vec3(r * glm::vec4(x, y, 0.0f, 1.0f)); };
  Mesh m;
  m.quad(at(-half_width, y0), at(half_width, y0), at(half_width, y1), at(-half_width, y1), col);
  return m;
}

}  // namespace

DemoResult render_demo(Context& ctx, const DemoSettings& s) {
  const HardwareConfig& hw = ctx.config();
  static const Mesh floor = make_floor();
  static const Mesh box = make_box({-1.6f, 0.0f, -2.2f}, {-0.4f, 1.1f, -1.0f});
  static const std::vector<Mesh> panels = {
      // kDemoSurfaces
      make_panel(30.0f, 1.3f, 0.15f, 1.75f, {0.95f, 0.15f, 0.15f, 0.5f}),
      make_panel(-35.0f, 1.3f, 0.05f, 1.55f, {0.15f, 0.85f, 0.25f, 0.5f}),
      make_panel(90.0f, 1.1f, 0.4f, 1.3f, {0.2f, 0.35f, 0.95f, 0.45f}),
  };

  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.perspective(45.0f, static_cast<float>(hw.width) / static_cast<float>(hw.height), 0.5f, 30.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
  ctx.look_at({2.2f, 2.4f, 5.2f}, {0.0f, 0.7f, 0.0f}, {0, 1, 0});

  {
    PassScope pass(ctx, PassKind::Clear, "clear");
    ctx.clear_color({0.55f, 0.62f, 0.72f, 1.0f});
    ctx.clear(kClearColor);
  }
  if (s.lighting != DemoLighting::Off) {
    ctx.lighting_enable(true);
    ctx.per_pixel_lighting(s.lighting == DemoLighting::PerPixel);
    ctx.light_model_two_sided(true);
    ctx.light_enable(0, true);  // a spot above the floor, looking down
    ctx.light_position(0, {0.8f, 3.5f, 1.0f, 1.0f});
    ctx.light_color(0, {0.05f, 0.05f, 0.05f, 1}, {1.0f, 0.95f, 0.85f, 1}, {1, 1, 1, 1});
    ctx.light_spot(0, {-0.2f, -1.0f, -0.2f}, 8.0f, 45.0f);
    ctx.light_attenuation(0, 1.0f, 0.05f, 0.01f);
    ctx.light_enable(1, true);  // a dim sun
    ctx.light_position(1, {-0.4f, 1.0f, 0.6f, 0.0f});
    ctx.light_color(1, {0, 0, 0, 1}, {0.35f, 0.38f, 0.45f, 1}, {0.2f, 0.2f, 0.2f, 1});
    Material m;
    m.ambient = {0.3f, 0.3f, 0.3f, 1};
    m.diffuse = {0.85f, 0.85f, 0.85f, 1};
    m.specular = {0.6f, 0.6f, 0.6f, 1};
    m.shininess = 40.0f;
    ctx.material(MaterialFace::FrontAndBack, m);
    ctx.color_material(true);  // the vertex colours (and the panels' alpha) stand for the material
  }
  if (s.fog) {
    ctx.fog_enable(true);
    ctx.fog_mode(*s.fog);
    ctx.fog_range(4.0f, 11.0f);
    ctx.fog_density(*s.fog == FogMode::Exp ? 0.15f : 0.12f);
    ctx.fog_color({0.55f, 0.62f, 0.72f, 1.0f});
  }
  const bool textured = !s.texture.empty();
  if (textured) {
    ctx.texture_image(s.texture == "checker" ? make_checker_texture(64, 64, 2, 0xFFFFFFFFu, 0xFF8C8C8Cu)
                                             : load_texture(s.texture));
    ctx.texture_filter(TexFilter::Bilinear);
    ctx.texture_env(TexEnv::Modulate, glm::vec4(0.0f));
  }
  TransparentScene scene;
  scene.draw_opaque = [&](Context& c) {
    if (textured) c.texture_enable(true);
    floor.draw(c);
    if (textured) c.texture_enable(false);
    box.draw(c);
  };
  for (const Mesh& p : panels) scene.surfaces.push_back([&p](Context& c) { p.draw(c); });

  DemoResult r;
  r.transparency = render_transparency(ctx, scene, s.transparency_options());

  if (s.wireframe) {
    PassScope pass(ctx, PassKind::Overlay, "wireframe");
    ctx.depth_function(0, CompareFunc::Always);
    ctx.depth_write(Context::kNoBuffer);
    for (const Mesh& p : panels) p.draw_outline(ctx);
    ctx.depth_function(0, CompareFunc::Less);
    ctx.depth_write(0);
  }
  return r;
}

}  // namespace onyx
