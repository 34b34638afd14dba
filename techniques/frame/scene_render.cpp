#include "techniques/frame/scene_render.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iterator>
#include <map>

#include <glm/gtc/matrix_transform.hpp>

#include "pipeline/api.hpp"
#include "scenes/conventions.hpp"
#include "techniques/accumulated_frames.hpp"
#include "techniques/clip_surface.hpp"
#include "techniques/frame/exposure.hpp"
#include "techniques/radiosity.hpp"
#include "techniques/shadow_volumes.hpp"

namespace onyx {
namespace {

// The ambient term of the first pass (section 6.1.1), or the indirect term that replaces it
// (section 6.3): a constant global ambient, or the radiosity solution's indirect part as colours
// of the vertices of the (subdivided) diffuse meshes. image_space: not in the first pass but added
// to the finished image where its depth is the diffuse mesh's (the image-space variant, masked at
// specular faces, whose images the radiosity image does not have).
struct IndirectLight {
  float ambient = kConstantAmbient;  // the global ambient level of the lighting unit
  std::map<const SceneMesh*, std::vector<glm::vec4>> colors;
  bool image_space = false;
  const std::vector<glm::vec4>* vertex_colors(const SceneMesh& m) const {
    const auto it = colors.find(&m);
    return it == colors.end() ? nullptr : &it->second;
  }
};

// One frame of an accumulated image (soft shadows and antialiasing, section 6.1.2): the jitter
// of every light (world offsets from its position, one per scene light; empty: none) and of the
// camera (in pixels), and the volume cache the frames share.
struct FrameSample {
  std::vector<glm::dvec3> light_jitter;
  glm::dvec2 pixel_jitter{0.0};
  int index = -1;                           // the frame's sample, -1: a single frame
  ShadowVolumeCache* cache = nullptr;       // kept across the frames (the approximations reuse volumes)
  const IndirectLight* indirect = nullptr;  // null: the constant ambient
};

const IndirectLight& indirect_of(const FrameSample& fs) {
  static const IndirectLight constant;
  return fs.indirect ? *fs.indirect : constant;
}

glm::vec3 jittered_position(const SceneLight& l, size_t i, const FrameSample& fs) {
  return i < fs.light_jitter.size() ? glm::vec3(glm::dvec3(l.position) + fs.light_jitter[i]) : l.position;
}

// The scene's lights (exposed: expose_scene) in the lighting unit, as light_source_of maps them
// (scenes/conventions.hpp: glTF's photometric units), a point light at its jittered position.
int set_lights(Context& ctx, const Scene& scene, int& ignored, const FrameSample& fs) {
  int n = 0;
  for (const SceneLight& l : scene.lights) {
    if (n == kMaxLights) {
      ++ignored;
      continue;
    }
    const LightSource src = light_source_of(l);
    ctx.light_enable(n, true);
    ctx.light_position(n, l.type == LightType::Directional
                              ? src.position
                              : glm::vec4(jittered_position(l, static_cast<size_t>(n), fs), 1.0f));
    ctx.light_color(n, src.ambient, src.diffuse, src.specular);
    ctx.light_attenuation(n, src.constant_attenuation, src.linear_attenuation, src.quadratic_attenuation);
    ctx.light_spot(n, src.spot_direction, src.spot_exponent, src.spot_cutoff);
    ++n;
  }
  for (int i = n; i < kMaxLights; ++i) ctx.light_enable(i, false);
  return n;
}

}  // namespace

namespace {

// A mesh's triangles to draw: all of them, or one planar face of a specular mesh (its triangles
// drawn alone give the same depths as the whole mesh: the same vertices and matrices).
struct DrawItem {
  const SceneMesh* mesh = nullptr;
  std::vector<uint32_t> indices;  // empty: mesh->indices
  int face = -1;                  // the specular face (index into the SpecularScene), -1 = none
  const std::vector<uint32_t>& triangles() const { return indices.empty() ? mesh->indices : indices; }
};

const SceneMaterial* material_ptr(const Scene& scene, const SceneMesh& mesh) {
  return mesh.material >= 0 ? &scene.materials[static_cast<size_t>(mesh.material)] : nullptr;
}

// Refractive meshes are seen from inside (the far faces of a slab through its near face): drawn
// double-sided like a glTF doubleSided material.
CullMode cull_of(const SceneMaterial* sm) {
  return sm && (sm->double_sided || sm->specular == SpecularKind::Refractive) ? CullMode::None : CullMode::Back;
}

// alpha >= 0 replaces the material's opacity (the geometry a transparency surface reveals).
// keep_texture: leave the texture unit as it is (a light filter of the shadow technique).
// colors: per-vertex colours (the indirect term): with lighting, colour material under a global
// ambient of 1 (the ambient pass: emission + the vertex colour); without, the colours as drawn.
void draw_mesh(Context& ctx, const Scene& scene, const SceneMesh& mesh, const glm::mat4& view, bool ambient_pass,
               float alpha = -1.0f, const std::vector<uint32_t>* indices = nullptr, bool keep_texture = false,
               const std::vector<glm::vec4>* colors = nullptr) {
  const SceneMaterial* sm = material_ptr(scene, mesh);
  Material mat = sm ? material_of(*sm, ambient_pass) : Material{};
  if (alpha >= 0.0f) mat.diffuse.a = mat.ambient.a = alpha;
  ctx.material(MaterialFace::FrontAndBack, mat);
  ctx.cull_face(cull_of(sm));
  const bool textured = sm && sm->base_color_texture >= 0 && !mesh.texcoords.empty();
  if (!keep_texture) {
    if (textured) {
      ctx.texture_image(scene.textures[static_cast<size_t>(sm->base_color_texture)]);
      ctx.texture_env(TexEnv::Modulate, glm::vec4(0.0f));
    }
    ctx.texture_enable(textured);
  }
  ctx.load_matrix(view * mesh.world);
  VertexInput v;
  v.positions = mesh.positions;
  v.normals = mesh.normals;
  v.texcoords = mesh.texcoords;
  if (colors) v.colors = *colors;
  ctx.draw_triangles(v, indices ? *indices : mesh.indices);
}

void draw_item(Context& ctx, const Scene& scene, const DrawItem& d, const glm::mat4& view, bool ambient_pass,
               float alpha = -1.0f, bool keep_texture = false) {
  draw_mesh(ctx, scene, *d.mesh, view, ambient_pass, alpha, &d.triangles(), keep_texture);
}

bool is_blended(const Scene& scene, const SceneMesh& m) {
  const SceneMaterial* sm = material_ptr(scene, m);
  return sm && sm->alpha_mode == AlphaMode::Blend;
}

// The opaque meshes lit with the light accumulation of section 6.1.1 into Z buffer `zbuffer`:
// ambient only with LESS and writes, then the lights added where the depth is EQUAL (the same Z,
// bit for bit). The other Z buffers' tests are left as they are (a clip surface's CLIPBUF).
// The specular face `exclude` (the one a specular image is seen through) is left out.
// One item of the first pass under the global ambient: emission + the ambient term, or with the
// indirect term as vertex colours (section 6.3: "the indirect radiosity vertex coloring is
// rendered using the hardware shading in the first pass of the pipeline process. This replaces
// the ambient-only rendering stage"): colour material under a global ambient of 1.
void draw_ambient_item(Context& ctx, const Scene& scene, const DrawItem& d, const glm::mat4& view,
                       const IndirectLight& ind) {
  const std::vector<glm::vec4>* colors = ind.image_space ? nullptr : ind.vertex_colors(*d.mesh);
  if (colors) {
    ctx.color_material(true);
    ctx.light_model_ambient({1, 1, 1, 1});
  }
  draw_mesh(ctx, scene, *d.mesh, view, true, -1.0f, &d.triangles(), false, colors);
  if (colors) {
    ctx.color_material(false);
    ctx.light_model_ambient({ind.ambient, ind.ambient, ind.ambient, 1.0f});
  }
}

void draw_ambient_pass(Context& ctx, const Scene& scene, const glm::mat4& view, int lights, int zbuffer,
                       const std::vector<DrawItem>& items, SceneRenderResult& r, int exclude,
                       const IndirectLight& ind) {
  for (int i = 0; i < lights; ++i) ctx.light_enable(i, false);
  ctx.lighting_enable(true);
  const glm::vec4 ambient(ind.ambient, ind.ambient, ind.ambient, 1.0f);
  ctx.light_model_ambient(ambient);
  ctx.depth_function(zbuffer, CompareFunc::Less);
  ctx.depth_write(zbuffer);
  ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
  for (const DrawItem& d : items) {
    if (d.face >= 0 && d.face == exclude) continue;
    draw_ambient_item(ctx, scene, d, view, ind);
    ++r.meshes_drawn;
    r.triangles += d.triangles().size() / 3;
  }
}

// The image-space variant of section 6.3: the indirect term drawn unlit and added where the depth
// is EQUAL to a diffuse mesh's (specular faces are not drawn, so their pixels, the specular
// images, get none: the masking the dissertation asks for).
void add_indirect_image(Context& ctx, const Scene& scene, const glm::mat4& view, const std::vector<DrawItem>& items,
                        const IndirectLight& ind) {
  PassScope pass(ctx, PassKind::Lighting, "indirect image");
  ctx.lighting_enable(false);
  ctx.depth_function(0, CompareFunc::Equal);
  ctx.depth_write(Context::kNoBuffer);
  ctx.blend_function(BlendFactor::One, BlendFactor::One);
  for (const DrawItem& d : items)
    if (d.face < 0)
      if (const std::vector<glm::vec4>* colors = ind.vertex_colors(*d.mesh))
        draw_mesh(ctx, scene, *d.mesh, view, true, -1.0f, &d.triangles(), false, colors);
  ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_write(0);
  ctx.lighting_enable(true);
}

// The lights (only `only` when >= 0) added where the depth is EQUAL.
// fog: the fog colour of a fogged level (translucency): an additive pass fogs towards black, so
// that the fog colour is added once, by the ambient pass (f (a + l) + (1 - f) fog), not once per pass.
void draw_lights_pass(Context& ctx, const Scene& scene, const glm::mat4& view, int lights, int zbuffer,
                      const std::vector<DrawItem>& items, int exclude, int only = -1, bool keep_texture = false,
                      const glm::vec4* fog = nullptr) {
  if (fog) ctx.fog_color({0.0f, 0.0f, 0.0f, fog->a});
  for (int i = 0; i < lights; ++i) ctx.light_enable(i, only < 0 || i == only);
  ctx.lighting_enable(true);
  ctx.light_model_ambient({0, 0, 0, 1});
  ctx.depth_function(zbuffer, CompareFunc::Equal);
  ctx.depth_write(Context::kNoBuffer);
  ctx.blend_function(BlendFactor::One, BlendFactor::One);
  for (const DrawItem& d : items)
    if (d.face < 0 || d.face != exclude) draw_item(ctx, scene, d, view, false, -1.0f, keep_texture);
  if (fog) ctx.fog_color(*fog);
}

// Lit in one pass from here on (the transparent surfaces).
void one_pass_lighting(Context& ctx, int lights, int zbuffer, const IndirectLight& ind) {
  for (int i = 0; i < lights; ++i) ctx.light_enable(i, true);
  ctx.light_model_ambient({ind.ambient, ind.ambient, ind.ambient, 1.0f});
  ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
  ctx.depth_function(zbuffer, CompareFunc::Less);
  ctx.depth_write(zbuffer);
}

void draw_opaque_lit(Context& ctx, const Scene& scene, const glm::mat4& view, int lights, int zbuffer,
                     const std::vector<DrawItem>& items, SceneRenderResult& r, const IndirectLight& ind,
                     int exclude = -1, const glm::vec4* fog = nullptr) {
  {
    PassScope pass(ctx, PassKind::Opaque, "ambient");
    draw_ambient_pass(ctx, scene, view, lights, zbuffer, items, r, exclude, ind);
  }
  if (lights > 0) {
    PassScope pass(ctx, PassKind::Lighting, "lights");
    draw_lights_pass(ctx, scene, view, lights, zbuffer, items, exclude, -1, false, fog);
  }
  one_pass_lighting(ctx, lights, zbuffer, ind);
}

// glTF's lines and points (after the opaque meshes, depth-tested and written in Z buffer 0):
// lines lit in one pass where they have normals, unlit where they have none (base colour x
// COLOR_0); points as squares of `size` pixels in window space, unlit.
void draw_line_sets(Context& ctx, const Scene& scene, const glm::mat4& view, double size, SceneRenderResult& r) {
  if (scene.lines.empty()) return;
  PassScope pass(ctx, PassKind::Opaque, "lines and points");
  ctx.texture_enable(false);
  ctx.cull_face(CullMode::None);
  const HardwareConfig& hw = ctx.config();
  const glm::mat4 projection = ctx.matrix(MatrixMode::Projection);
  for (const SceneLineSet& l : scene.lines) {
    const SceneMaterial* sm = l.material >= 0 ? &scene.materials[static_cast<size_t>(l.material)] : nullptr;
    const glm::vec4 base = sm ? sm->base_color : glm::vec4(1.0f);
    std::vector<glm::vec4> colors(l.positions.size(), base);
    for (size_t i = 0; i < l.colors.size() && i < colors.size(); ++i) colors[i] = base * l.colors[i];
    VertexInput v;
    if (!l.points) {
      ctx.load_matrix(view * l.world);
      const bool lit = !l.normals.empty();
      ctx.lighting_enable(lit);
      v.positions = l.positions;
      if (lit) {
        ctx.material(MaterialFace::FrontAndBack, material_of(*sm, true));
        v.normals = l.normals;
      } else {
        v.colors = colors;
      }
      ctx.draw_lines(v, l.indices);
      r.line_segments += l.indices.size() / 2;
      continue;
    }
    // Points: each a square about its projected centre, drawn with identity matrices in NDC.
    const glm::mat4 to_clip = projection * view * l.world;
    const float hx = static_cast<float>(size / hw.width), hy = static_cast<float>(size / hw.height);
    std::vector<glm::vec3> corners;
    std::vector<glm::vec4> corner_colors;
    for (uint32_t i : l.indices) {
      const glm::vec4 c = to_clip * glm::vec4(l.positions[i], 1.0f);
      if (!(c.w > 0.0f) || std::abs(c.z) > c.w) continue;  // behind the eye or outside near..far
      const glm::vec3 n = glm::vec3(c) / c.w;
      for (const glm::vec2 o : {glm::vec2(-1, -1), glm::vec2(1, -1), glm::vec2(1, 1), glm::vec2(-1, 1)}) {
        corners.emplace_back(n.x + o.x * hx, n.y + o.y * hy, n.z);
        corner_colors.push_back(colors[i]);
      }
    }
    std::vector<uint32_t> quads;
    for (uint32_t q = 0; q < corners.size(); q += 4) quads.insert(quads.end(), {q, q + 1, q + 2, q, q + 2, q + 3});
    ctx.lighting_enable(false);
    ctx.matrix_mode(MatrixMode::Projection);
    ctx.load_matrix(glm::mat4(1.0f));
    ctx.matrix_mode(MatrixMode::ModelView);
    ctx.load_matrix(glm::mat4(1.0f));
    v.positions = corners;
    v.colors = corner_colors;
    ctx.draw_triangles(v, quads);
    ctx.matrix_mode(MatrixMode::Projection);
    ctx.load_matrix(projection);
    ctx.matrix_mode(MatrixMode::ModelView);
    r.points += corners.size() / 4;
  }
  ctx.load_matrix(view);
  ctx.lighting_enable(true);
}

// Meshes as shadow casters (chapter 4), in world space, with their edge adjacency.
std::vector<ShadowCaster> shadow_casters(const Scene& scene, const std::vector<DrawItem>& items) {
  std::vector<ShadowCaster> casters;
  for (const DrawItem& d : items) {
    if (d.face >= 0) continue;  // a specular face casts with its mesh (not split here)
    const SceneMesh& m = *d.mesh;
    ShadowCaster c;
    c.name = m.name;
    for (const glm::vec3& p : m.positions) c.positions.emplace_back(glm::dvec3(m.world * glm::vec4(p, 1.0f)));
    c.indices = m.indices;
    for (const MeshEdge& e : m.edges) {
      c.edges.push_back({m.weld_vertex[e.v0], m.weld_vertex[e.v1]});
      c.edge_triangles.push_back(e.triangles);
    }
    c.closed_manifold = m.closed_manifold;
    c.in_depth = !is_blended(scene, m);
    casters.push_back(std::move(c));
  }
  return casters;
}

// The scene's lights as the shadow technique sees them (world positions; the lighting unit's index).
std::vector<ShadowLight> shadow_lights(const Scene& scene, int lights, const FrameSample& fs) {
  std::vector<ShadowLight> out;
  for (int i = 0; i < lights && i < static_cast<int>(scene.lights.size()); ++i) {
    const SceneLight& l = scene.lights[static_cast<size_t>(i)];
    ShadowLight s;
    s.index = i;
    const size_t k = static_cast<size_t>(i);
    if (l.type == LightType::Directional) {
      s.position = glm::dvec4(-glm::dvec3(l.direction), 0.0);
    } else {
      // The jittered position as the lighting unit has it (float), and its offset from the centre.
      s.position = glm::dvec4(glm::dvec3(jittered_position(l, k, fs)), 1.0);
      if (k < fs.light_jitter.size()) s.jitter = glm::dvec3(s.position) - glm::dvec3(l.position);
    }
    out.push_back(s);
  }
  return out;
}

// Every mesh can receive a shadow: their world bounding boxes.
std::vector<Bounds> receiver_bounds(const Scene& scene) {
  std::vector<Bounds> out;
  for (const SceneMesh& m : scene.meshes)
    if (m.bounds_min.x <= m.bounds_max.x) out.push_back({glm::dvec3(m.bounds_min), glm::dvec3(m.bounds_max)});
  return out;
}

// Past every receiver: the scene's diagonal beyond the caster (z-pass needs no far end; the
// capped method's second rendering and z-fail need theirs inside the far plane, 100 m in the
// bundled scenes' cameras, or z-fail's infinite one).
double shadow_extrusion(const Scene& scene) {
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const SceneMesh& m : scene.meshes) lo = glm::min(lo, m.bounds_min), hi = glm::max(hi, m.bounds_max);
  return std::max(1.5 * static_cast<double>(glm::length(hi - lo)), 1.0);
}

// A refractive material's transmittance (its weight in the image and in its light volumes).
double transmittance_of(const SceneMaterial& sm) {
  return sm.transmittance >= 0.0f ? sm.transmittance : sm.transmission;
}

// The blended meshes that cast filtered shadows (shadows.filtered, with light_volumes.enabled):
// those made of planar faces (finalize gives them theirs); a curved pane casts none.
std::vector<const SceneMesh*> filtering_meshes(const RenderSettings& settings,
                                               const std::vector<const SceneMesh*>& blended) {
  std::vector<const SceneMesh*> out;
  if (!settings.filtered_shadows || !settings.light_volumes) return out;
  for (const SceneMesh* m : blended)
    if (!m->faces.empty()) out.push_back(m);
  return out;
}

// Light through face k of a transmitting mesh (figure 4.14, docs/shadows.md): glass_light from
// `light`, or an inactive light for a face under a tenth of the mesh's largest (a slab's thin
// edges are not worth their passes). Glass passes its transmittance, tinted by its base colour
// with shadows.filtered, filtered by its texture (light_volumes.filter); a blended mesh passes
// blend_filter. An open mesh (a thin pane) passes the light from either side: its face is taken
// from the light's side (a closed one's faces turned away from the light pass none: the light
// left through the faces that it entered by).
VirtualLight through_light(const Scene& scene, const RenderSettings& settings, const SceneMesh& mesh, size_t k,
                           size_t casters, size_t own, size_t source, const glm::dvec4& light, double extrusion,
                           const std::string& name) {
  auto area = [&](const PlanarFace& pf) {
    const std::vector<glm::vec3> o = world_outline(mesh, pf);
    glm::dvec3 a(0.0);
    for (size_t i = 1; i + 1 < o.size(); ++i)
      a += glm::cross(glm::dvec3(o[i]) - glm::dvec3(o[0]), glm::dvec3(o[i + 1]) - glm::dvec3(o[0]));
    return 0.5 * glm::length(a);
  };
  double largest = 0.0;
  for (const PlanarFace& g : mesh.faces) largest = std::max(largest, area(g));
  const PlanarFace& pf = mesh.faces[k];
  if (area(pf) < 0.1 * largest) return VirtualLight{};
  glm::dvec4 plane(world_plane(mesh, pf));
  if (!mesh.closed_manifold && glm::dot(plane, light) < 0.0) plane = -plane;
  std::vector<glm::dvec3> outline;
  for (const glm::vec3& p : world_outline(mesh, pf)) outline.emplace_back(p);
  const SceneMaterial& sm = *material_ptr(scene, mesh);
  std::vector<glm::dvec2> uv;
  if (!mesh.texcoords.empty())
    for (uint32_t vi : pf.outline) uv.emplace_back(mesh.texcoords[vi].x, mesh.texcoords[vi].y);
  if (sm.alpha_mode == AlphaMode::Blend) {
    // A textured pane filters by its texels' (1 - alpha) + alpha x colour (blend_filter_texture,
    // built by finalize), projected from the light as glass's texture is (figure 4.14).
    const size_t mi = static_cast<size_t>(mesh.material);
    const Texture* filter = settings.light_filter && !uv.empty() && mi < scene.filter_textures.size() &&
                                    !scene.filter_textures[mi].texels.empty()
                                ? &scene.filter_textures[mi]
                                : nullptr;
    VirtualLight vl = glass_light(casters, own, source, light, plane, outline, uv, 1.0,
                                  filter ? glm::dvec3(1.0) : blend_filter(sm), filter, extrusion, name);
    if (filter && !vl.filter) vl.color = blend_filter(sm);  // a face the texture cannot be projected on
    return vl;
  }
  const Texture* filter = settings.light_filter && sm.base_color_texture >= 0 && !uv.empty()
                              ? &scene.textures[static_cast<size_t>(sm.base_color_texture)]
                              : nullptr;
  const glm::dvec3 tint = settings.filtered_shadows ? glm::dvec3(sm.specular_tint) : glm::dvec3(1.0);
  return glass_light(casters, own, source, light, plane, outline, uv, transmittance_of(sm), tint, filter, extrusion,
                     name);
}

// The blended meshes' filtered shadows from every light: each mesh a caster (appended to
// `casters` after the others, `first` the index of the first) and each of its faces the light
// reaches a light through it (through_light).
void add_filtering(const Scene& scene, const RenderSettings& settings, const std::vector<const SceneMesh*>& meshes,
                   const ShadowLight& light, size_t source, size_t casters, size_t first, double extrusion,
                   std::vector<VirtualLight>& out) {
  for (size_t i = 0; i < meshes.size(); ++i)
    for (size_t k = 0; k < meshes[i]->faces.size(); ++k) {
      const std::string name = meshes[i]->name + (meshes[i]->faces.size() > 1 ? " face " + std::to_string(k) : "") +
                               " / light " + std::to_string(light.index);
      VirtualLight vl =
          through_light(scene, settings, *meshes[i], k, casters, first + i, source, light.position, extrusion, name);
      if (vl.active) out.push_back(std::move(vl));
    }
}

// Where the light passes several transmitting faces, a light through all of them with the product
// of their filters (overlapping_lights, up to light_volumes.overlaps faces; with shadows.filtered).
void add_overlaps(const RenderSettings& settings, size_t casters, std::vector<VirtualLight>& lights) {
  if (!settings.filtered_shadows) return;
  std::vector<VirtualLight> more = overlapping_lights(lights, casters, settings.overlaps);
  lights.insert(lights.end(), std::make_move_iterator(more.begin()), std::make_move_iterator(more.end()));
}

// The light accumulation with shadow volumes (chapter 4, section 6.1.1); the blended meshes cast
// filtered shadows (add_filtering).
ShadowResult draw_shadowed(Context& ctx, const Scene& scene, const RenderSettings& settings, const glm::mat4& view,
                           const std::vector<DrawItem>& items, const std::vector<const SceneMesh*>& blended, int lights,
                           SceneRenderResult& r, const FrameSample& fs) {
  ShadowScene ss;
  const std::vector<const SceneMesh*> filtering = filtering_meshes(settings, blended);
  std::vector<DrawItem> casting = items;
  for (const SceneMesh* m : filtering) casting.push_back(DrawItem{m, {}, -1});
  ss.casters = shadow_casters(scene, casting);
  ss.lights = shadow_lights(scene, lights, fs);
  ss.view = view;
  ss.receivers = receiver_bounds(scene);
  const double extrusion = shadow_extrusion(scene);
  for (size_t l = 0; l < ss.lights.size(); ++l)
    add_filtering(scene, settings, filtering, ss.lights[l], l, ss.casters.size(), ss.casters.size() - filtering.size(),
                  extrusion, ss.virtual_lights);
  add_overlaps(settings, ss.casters.size(), ss.virtual_lights);
  ss.draw_ambient = [&](Context& c) { draw_ambient_pass(c, scene, view, lights, 0, items, r, -1, indirect_of(fs)); };
  ss.draw_lit = [&](Context& c, int light, bool keep) {
    draw_lights_pass(c, scene, view, lights, 0, items, -1, light, keep);
  };
  ShadowOptions opt = settings.shadows;
  opt.extrusion = extrusion;
  const ShadowResult res = render_shadowed(ctx, ss, opt, fs.cache);
  one_pass_lighting(ctx, lights, 0, indirect_of(fs));
  return res;
}

// Whether every vertex of a convex volume lies outside the pyramid a mirror's level shows: from
// its eye through the face's outline, beyond the face (one separating plane of the pyramid; a
// volume that only the pyramid's edges would separate is kept).
bool outside_view(const std::vector<glm::vec3>& volume, const glm::dvec3& eye, const SpecularFace& f) {
  std::vector<glm::dvec4> planes{f.plane};  // the kept side of the face, where the level draws
  glm::dvec3 centre(0.0);
  for (const glm::dvec3& p : f.outline) centre += p / static_cast<double>(f.outline.size());
  for (size_t i = 0; i < f.outline.size(); ++i) {
    const glm::dvec3 a = f.outline[i], b = f.outline[(i + 1) % f.outline.size()];
    glm::dvec3 n = glm::cross(a - eye, b - eye);
    if (!(glm::length(n) > 0.0)) return false;
    n = glm::normalize(n);
    if (glm::dot(n, centre - eye) < 0.0) n = -n;
    planes.emplace_back(n, -glm::dot(n, eye));
  }
  for (const glm::dvec4& p : planes)
    if (std::all_of(volume.begin(), volume.end(),
                    [&](const glm::vec3& x) { return glm::dot(glm::dvec3(p), glm::dvec3(x)) + p.w < -1e-6; }))
      return true;
  return false;
}

// z-fail needs the far end of every volume drawn: the projection's far plane moved to infinity
// (GL's infinite perspective: the same near plane, P[2][2] = -1, P[3][2] = -2 near).
void infinite_far_plane(Context& ctx) {
  glm::mat4 p = ctx.matrix(MatrixMode::Projection);
  if (p[2][3] != -1.0f || p[3][3] != 0.0f) return;  // not a perspective projection
  const float near = p[3][2] / (p[2][2] - 1.0f);
  p[2][2] = -1.0f;
  p[3][2] = -2.0f * near;
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_matrix(p);
  ctx.matrix_mode(MatrixMode::ModelView);
}

}  // namespace

void set_scene_camera(Context& ctx, const Scene& scene, const glm::dvec2& pixel_jitter) {
  const HardwareConfig& hw = ctx.config();
  const CameraMatrices cam = scene_camera(scene, hw.width, hw.height, pixel_jitter);
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_matrix(cam.projection);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_matrix(cam.view);
}

// The camera render_scene looks through, with camera.* applied (scene_render.hpp).
SceneCamera view_camera(const Scene& scene, const RenderSettings& s, int width, int height) {
  const size_t k = static_cast<size_t>(s.camera_index);
  if (k > 0 && k >= scene.cameras.size())
    throw Error(
        "--camera " + std::to_string(k) + ": the scene has " + std::to_string(scene.cameras.size()) + " camera" +
        (scene.cameras.size() == 1 ? "" : "s") +
        (scene.cameras.empty() ? " (it is framed whole)" : " (0.." + std::to_string(scene.cameras.size() - 1) + ")"));
  SceneCamera c = scene.cameras.empty() ? framing_camera(scene, width, height) : scene.cameras[k];
  if (!s.camera_position && !s.camera_target && s.camera_fov < 0.0) return c;
  const glm::dvec3 eye = s.camera_position ? *s.camera_position : glm::dvec3(c.world[3]);
  const glm::dvec3 forward = -glm::dvec3(glm::normalize(glm::vec3(c.world[2])));
  const glm::dvec3 target = s.camera_target ? *s.camera_target : eye + forward;
  const glm::dvec3 dir = target - eye;
  if (!(glm::length(dir) > 1e-9)) throw Error("--set camera.target: the target is the camera's position");
  const glm::dvec3 up = std::abs(glm::dot(glm::normalize(dir), glm::dvec3(0, 1, 0))) > 0.9999 ? glm::dvec3(0, 0, -1)
                                                                                              : glm::dvec3(0, 1, 0);
  if (s.camera_position || s.camera_target) c.world = glm::mat4(glm::inverse(glm::lookAt(eye, target, up)));
  if (s.camera_fov >= 0.0) {
    if (!c.perspective) throw Error("--set camera.fov: camera '" + c.name + "' is orthographic");
    c.yfov = static_cast<float>(glm::radians(s.camera_fov));
  }
  if (s.camera_position) {
    // A moved eye: near and far bracket the scene's bounds from there.
    glm::vec3 lo, hi;
    scene_bounds(scene, lo, hi);
    if (lo.x <= hi.x) {
      const double r = 0.5 * glm::length(glm::dvec3(hi) - glm::dvec3(lo));
      const double d = glm::length(0.5 * (glm::dvec3(lo) + glm::dvec3(hi)) - eye);
      c.znear = static_cast<float>(std::max(d - 1.5 * r, 1e-3 * std::max(d + r, 1e-3)));
      c.zfar = static_cast<float>(d + 1.5 * r);
    }
  }
  c.name += " (camera.* set)";
  return c;
}

namespace {

// The default rig's illuminances in lux (key at the scene's centre, fill): 0.6 and 0.2 of the
// albedo shown at exposure 1 (0.6 pi and 0.2 pi lux, glTF's photometric units).
constexpr double kRigKeyIlluminance = 0.6 * 3.14159265358979323846;
constexpr double kRigFillIlluminance = 0.2 * 3.14159265358979323846;

// The default rig of prepare_scene, placed from the camera.
void add_default_lights(Scene& scene, const SceneCamera& cam) {
  glm::vec3 lo, hi;
  scene_bounds(scene, lo, hi);
  const glm::dvec3 centre = lo.x <= hi.x ? 0.5 * (glm::dvec3(lo) + glm::dvec3(hi)) : glm::dvec3(0.0);
  const glm::dvec3 eye(cam.world[3]);
  const glm::dvec3 right = glm::normalize(glm::dvec3(cam.world[0]));
  const glm::dvec3 up = glm::normalize(glm::dvec3(cam.world[1]));
  const double d = std::max(glm::length(centre - eye), 1e-3);
  SceneLight key;
  key.name = "default key";
  key.type = LightType::Point;
  const glm::dvec3 kp = eye + 0.5 * d * right + 0.5 * d * up;
  key.position = glm::vec3(kp);
  // An illuminance of 0.6 pi lux at the centre: at exposure 1 a diffuse surface there shows
  // 0.6 x its albedo (rho / pi x 0.6 pi), the rig's look before glTF's units were modelled.
  key.intensity = static_cast<float>(kRigKeyIlluminance * glm::dot(kp - centre, kp - centre));
  key.direction = glm::vec3(glm::normalize(centre - kp));
  SceneLight fill;
  fill.name = "default fill";
  fill.type = LightType::Directional;
  fill.intensity = static_cast<float>(kRigFillIlluminance);
  fill.direction = glm::vec3(glm::normalize(centre - (eye - d * right + 0.2 * d * up)));
  fill.position = glm::vec3(eye - d * right + 0.2 * d * up);
  scene.lights.push_back(key);
  scene.lights.push_back(fill);
}

}  // namespace

bool prepare_scene(const Scene& in, const RenderSettings& settings, int width, int height, Scene& out,
                   ScenePreparation& report) {
  const bool camera =
      settings.camera_index != 0 || settings.camera_position || settings.camera_target || settings.camera_fov >= 0.0;
  const bool lights = in.lights.empty() && settings.default_lights && (!in.meshes.empty() || !in.lines.empty());
  const bool materials = has_standard_material_candidates(in, settings.materials);
  const SceneMesh* clip = settings.clip_offset != glm::dvec3(0.0) ? clip_mesh(in, settings.clip_surface) : nullptr;
  const SceneCamera cam = view_camera(in, settings, width, height);
  report.camera = cam.name;
  if (!camera && !lights && !materials && !clip) return false;
  out = in;
  if (camera) {
    out.cameras.clear();
    out.cameras.push_back(cam);
  }
  if (clip) {
    // clip.offset: the clipping surface translated in world space (chapter 8's surface moved
    // through the scene: onyx view drags it).
    SceneMesh& m = out.meshes[static_cast<size_t>(clip - in.meshes.data())];
    set_world(m, glm::translate(glm::mat4(1.0f), glm::vec3(settings.clip_offset)) * m.world);
  }
  if (materials) report.materials = apply_standard_materials(out, settings.materials);
  if (lights) {
    add_default_lights(out, cam);
    report.default_lights = true;
  }
  return true;
}

namespace {

// The transparency method's options inside a specular image: the opaque depth given in Z buffer
// 1 (a copy) with Z buffer 0 reserved, the method's stencil values above the recursion's
// `recursion_bits`, the level's area marked by the top stencil bit.
TransparencyOptions in_image_transparency(const RenderSettings& settings, int recursion_bits, int stencil_bits) {
  TransparencyOptions o = settings.transparency_options();
  o.opaque_zbuffer = 1;
  o.reserved_zbuffer = 0;
  o.stencil_shift = recursion_bits;
  o.stencil_area = stencil_bits > 0 ? 1u << (stencil_bits - 1) : 0u;
  return o;
}

// Why the method of `o` cannot composite inside a specular image here ("" when it can): the
// hardware lacks what it needs there, or the accumulation buffer it uses is taken (accumulated
// frames, a sheared image, a thin wall's reflection around the level).
std::string in_image_refusal(const HardwareConfig& hw, TransparencyOptions o, size_t surfaces, bool in_accumulation) {
  if (hw.stencil_bits < 1) return "the hardware has no stencil planes";
  o.stencil_area = 1u << (hw.stencil_bits - 1);
  try {
    const Requirements req = transparency_requirements(o, surfaces);
    check_requirements(hw, req, std::string(technique_name(o.method)) + " inside specular images");
    if (req.accumulation && in_accumulation)
      return std::string(to_string(o.method)) + " needs the accumulation buffer, which this image uses";
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The meshes of a prepared scene as the frame draws them: the clipping surface (clip_mesh) and
// marked ones apart, the blended and the opaque.
SceneContents count_contents(const Scene& scene, const SceneMesh* clip) {
  SceneContents c;
  c.clip_surface = clip != nullptr;
  for (const SceneMesh& m : scene.meshes) {
    if (&m == clip || m.clip_surface) continue;
    if (is_blended(scene, m)) ++c.blended_meshes;
    else ++c.opaque_meshes;
  }
  c.lights = scene.lights.size();
  return c;
}

}  // namespace

SceneContents scene_contents(const Scene& input, const RenderSettings& settings, int width, int height) {
  Scene prepared;
  ScenePreparation report;
  const Scene& scene = prepare_scene(input, settings, width, height, prepared, report) ? prepared : input;
  SceneContents c = count_contents(scene, clip_mesh(scene, settings.clip_surface));
  c.specular_faces = scene_specular_faces(scene).size();
  return c;
}

std::vector<TechniqueRequirement> frame_requirements(const Scene& input, const RenderSettings& settings, int width,
                                                     int height) {
  Scene prepared;
  ScenePreparation report;
  const Scene& scene = prepare_scene(input, settings, width, height, prepared, report) ? prepared : input;
  std::vector<TechniqueRequirement> out;
  out.push_back({"the frame (colour buffer 0, Z buffer 0)", Requirements{}});
  const SceneMesh* clip = clip_mesh(scene, settings.clip_surface);
  const SceneContents contents = count_contents(scene, clip);
  size_t blended = contents.blended_meshes;
  const bool drawn = contents.opaque_meshes > 0;
  const bool lit = contents.lights > 0;
  if (settings.shadows.enabled && lit && (drawn || blended > 0)) {
    Requirements r;
    r.stencil_bits = 8;
    out.push_back({"shadow volumes (shadows.enabled): 8 stencil bits, counted around SHAD_ZERO", r});
  }
  const std::vector<SpecularFace> faces = scene_specular_faces(scene);
  if (!clip && settings.specular.enabled && !faces.empty() && settings.specular.depth > 0)
    out.push_back({"specular images (reflection.depth=" + std::to_string(settings.specular.depth) + ")",
                   specular_requirements(faces, settings.specular)});
  if (!clip && settings.specular.enabled && !faces.empty() && settings.specular.depth > 0 && blended > 0 &&
      settings.blended_in_images) {
    // The method inside the specular images: its stencil bits above the recursion's and the
    // area's mark above those, the opaque depth's copy beside Z buffer 0.
    TransparencyOptions o = in_image_transparency(settings, specular_stencil_bits(settings.specular.depth), 0);
    const int need = std::max(transparency_requirements(o, blended).stencil_bits, o.stencil_shift) + 1;
    o.stencil_area = 1u << (need - 1);
    out.push_back({std::string(technique_name(o.method)) + " inside specular images (transparency.in_images)",
                   transparency_requirements(o, blended)});
  }
  TransparencyOptions topt = settings.transparency_options();
  topt.opaque_zbuffer = 0;
  if (clip) {
    ClipSurfaceOptions co;
    co.mode = settings.clip_mode;
    co.transparency = topt;
    Requirements r;
    r.depth_buffers = clip_surface_depth_buffers(co);
    out.push_back({"clipping surface (chapter 8, clip.mode=" + std::string(to_string(settings.clip_mode)) + ")", r});
    if (settings.clip_mode == ClipMode::Transparent) {
      topt.opaque_zbuffer = 0;  // kClipDrawBuffer
      topt.reserved_zbuffer = 1;
      blended += drawn ? 1 : 0;
    }
  }
  if (blended > 0) out.push_back({technique_name(topt.method), transparency_requirements(topt, blended)});
  if (settings.soft_samples > 1 || settings.aa_samples > 1) {
    Requirements r;
    r.accumulation = true;
    out.push_back({"jittered frames (soft_shadows.samples, aa.samples)", r});
  }
  return out;
}

HardwareConfig fit_hardware(HardwareConfig hw, const std::vector<TechniqueRequirement>& reqs,
                            const std::vector<std::string>& pinned) {
  Requirements u;
  for (const TechniqueRequirement& t : reqs) {
    u.depth_buffers = std::max(u.depth_buffers, t.req.depth_buffers);
    u.stencil_bits = std::max(u.stencil_bits, t.req.stencil_bits);
    u.color_buffers = std::max(u.color_buffers, t.req.color_buffers);
    u.accumulation = u.accumulation || t.req.accumulation;
    u.float_color = u.float_color || t.req.float_color;
  }
  auto free = [&](const char* key) { return std::find(pinned.begin(), pinned.end(), key) == pinned.end(); };
  if (free("depth_buffers")) hw.depth_buffers = u.depth_buffers;
  if (free("stencil_bits")) hw.stencil_bits = u.stencil_bits;
  if (free("color_buffers")) hw.color_buffers = u.color_buffers;
  if (free("color_format")) hw.color_format = u.float_color ? ColorFormat::RGBA32F : ColorFormat::RGBA8;
  if (free("accum_format"))
    hw.accum_format = !u.accumulation                        ? AccumFormat::None
                      : hw.accum_format == AccumFormat::None ? AccumFormat::Int16
                                                             : hw.accum_format;
  return hw;
}

SpecularFace specular_face_of(const Scene& scene, const SceneMesh& mesh, size_t k) {
  const SceneMaterial* sm = material_ptr(scene, mesh);
  if (!sm || !sm->is_specular() || k >= mesh.faces.size())
    throw Error("specular_face_of: mesh '" + mesh.name + "' has no specular face " + std::to_string(k));
  const PlanarFace& pf = mesh.faces[k];
  SpecularFace f;
  f.kind = sm->specular == SpecularKind::Mirror    ? SpecularFaceKind::Mirror
           : sm->specular == SpecularKind::Partial ? SpecularFaceKind::Partial
                                                   : SpecularFaceKind::Refractive;
  f.plane = glm::dvec4(world_plane(mesh, pf));
  for (const glm::vec3& p : world_outline(mesh, pf)) f.outline.emplace_back(p);
  f.weight = f.kind == SpecularFaceKind::Refractive ? transmittance_of(*sm) : sm->reflectance;
  f.ior = sm->ior;
  f.tint = glm::dvec3(sm->specular_tint);
  f.reflectance = f.kind == SpecularFaceKind::Refractive ? sm->surface_reflectance : 0.0;
  f.reflection_tint = glm::dvec3(sm->surface_reflection_tint);
  f.fog_distance = sm->translucency_fog;
  f.shear = sm->shear_jitter;
  // Fog towards the glass's own colour in the room's light (the ambient level of the lighting).
  f.fog_color = glm::vec4(glm::vec3(sm->base_color) * 0.8f, 1.0f);
  f.name = mesh.name + (mesh.faces.size() > 1 ? " face " + std::to_string(k) : "");
  return f;
}

std::vector<SpecularFace> scene_specular_faces(const Scene& scene) {
  std::vector<SpecularFace> faces;
  for (const SceneMesh& m : scene.meshes) {
    const SceneMaterial* sm = material_ptr(scene, m);
    if (m.clip_surface || !sm || !sm->is_specular() || sm->alpha_mode == AlphaMode::Blend) continue;
    for (size_t k = 0; k < m.faces.size(); ++k) faces.push_back(specular_face_of(scene, m, k));
  }
  return faces;
}

namespace {

// The specular images (chapter 3; techniques/specular.hpp) of the scene's specular meshes: every
// planar face a SpecularFace, the opaque items (specular faces among them) the scene of every
// level, lit with the lights placed under that level's view.
// The blended meshes inside a specular image (level > 0): sorted back to front by the distance of
// their bounds' centres from the level's eye and blended over the level's opaque image (SRC_ALPHA,
// ONE_MINUS_SRC_ALPHA, depth tested, not written), lit in one pass. A mesh-level sort, not the
// transparency method of the primary image: the method's stencil layout and Z buffers are the
// recursion's inside an image. Interpenetrating or self-overlapping blended meshes are composited
// in mesh order there.
void draw_blended_in_image(Context& c, const Scene& scene, const std::vector<const SceneMesh*>& blended,
                           const SpecularView& v) {
  if (blended.empty()) return;
  const glm::dvec3 eye = v.eye();
  std::vector<std::pair<double, const SceneMesh*>> order;
  for (const SceneMesh* m : blended)
    order.emplace_back(glm::length(0.5 * (glm::dvec3(m->bounds_min) + glm::dvec3(m->bounds_max)) - eye), m);
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  PassScope pass(c, PassKind::Composite, "blended meshes in the image");
  c.blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
  c.depth_write(Context::kNoBuffer);
  for (const auto& [d, m] : order) draw_mesh(c, scene, *m, v.view, true);
  c.blend_function(BlendFactor::One, BlendFactor::Zero);
  c.depth_write(0);
}

SpecularResult draw_specular(Context& ctx, const Scene& scene, const RenderSettings& settings,
                             std::vector<DrawItem>& items, const std::vector<const SceneMesh*>& blended, int lights,
                             SceneRenderResult& r, const FrameSample& fs) {
  SpecularScene ss;
  std::vector<std::pair<const SceneMesh*, size_t>> face_of;  // ss.faces[i] is face face_of[i].second of its mesh
  ss.view = ctx.matrix(MatrixMode::ModelView);
  ss.projection = ctx.matrix(MatrixMode::Projection);
  ss.background = kBackground;
  std::vector<DrawItem> split;
  for (const DrawItem& d : items) {
    const SceneMaterial* sm = material_ptr(scene, *d.mesh);
    if (!sm || !sm->is_specular() || d.mesh->faces.empty()) {
      split.push_back(d);
      continue;
    }
    for (size_t k = 0; k < d.mesh->faces.size(); ++k) {
      const PlanarFace& pf = d.mesh->faces[k];
      DrawItem item;
      item.mesh = d.mesh;
      for (uint32_t t : pf.triangles)
        for (int c = 0; c < 3; ++c) item.indices.push_back(d.mesh->indices[3 * size_t{t} + static_cast<size_t>(c)]);
      item.face = static_cast<int>(ss.faces.size());
      ss.faces.push_back(specular_face_of(scene, *d.mesh, k));
      face_of.emplace_back(d.mesh, k);
      split.push_back(std::move(item));
    }
  }
  items = std::move(split);
  for (const DrawItem& d : items) {
    if (d.face < 0) continue;
    SpecularFace& f = ss.faces[static_cast<size_t>(d.face)];
    const DrawItem* item = &d;
    f.draw_face = [&scene, item](Context& c, const glm::mat4& view) {
      c.cull_face(cull_of(material_ptr(scene, *item->mesh)));
      c.load_matrix(view * item->mesh->world);
      VertexInput v;
      v.positions = item->mesh->positions;
      c.draw_triangles(v, item->indices);
    };
    f.draw_surface = [&scene, item, lights, &fs](Context& c, const glm::mat4& view) {
      c.lighting_enable(true);
      c.load_matrix(view);
      int ignored = 0;
      set_lights(c, scene, ignored, fs);
      for (int i = lights; i < kMaxLights; ++i) c.light_enable(i, false);
      const float a = indirect_of(fs).ambient;
      c.light_model_ambient({a, a, a, 1.0f});
      draw_ambient_item(c, scene, *item, view, indirect_of(fs));
    };
  }
  // Shadows in every level (the recursive frame of chapter 5): the casters are the opaque meshes,
  // the specular ones whole, then the blended meshes that cast filtered shadows; refractive
  // meshes cast theirs only with their light volumes, which give the light back.
  const bool shadowed = settings.shadows.enabled && lights > 0 && ctx.config().stencil_bits > 0;
  std::vector<ShadowCaster> casters;
  std::vector<const SceneMesh*> caster_mesh;  // casters[i] is caster_mesh[i]
  const std::vector<const SceneMesh*> filtering =
      shadowed ? filtering_meshes(settings, blended) : std::vector<const SceneMesh*>{};
  if (shadowed) {
    std::vector<DrawItem> whole;
    for (const DrawItem& d : items) {
      if (std::find(caster_mesh.begin(), caster_mesh.end(), d.mesh) != caster_mesh.end()) continue;
      // Glass casts its shadow only where its light volume gives the light back.
      const SceneMaterial* sm = material_ptr(scene, *d.mesh);
      if (!settings.light_volumes && sm && sm->specular == SpecularKind::Refractive) continue;
      caster_mesh.push_back(d.mesh);
      whole.push_back(DrawItem{d.mesh, {}, -1});
    }
    for (const SceneMesh* m : filtering) {
      caster_mesh.push_back(m);
      whole.push_back(DrawItem{m, {}, -1});
    }
    casters = shadow_casters(scene, whole);
  }
  // Light from the mirrors and partially specular faces (section 4.3): a virtual light per light
  // and face, with the face's reflectance; through glass and blended meshes (figure 4.14).
  const double extrusion = shadow_extrusion(scene);  // the scene's bounds, once
  std::vector<VirtualLight> virtual_lights;
  // A second bounce's light passes the blended meshes untouched, as before filtered shadows: as
  // casters of its stages they would shadow it wholly, where the reference filters it (darker than
  // no filter at all: mirror-room's back wall; docs/shadows.md). A first bounce's keeps them as
  // casters and gets its light through each open pane apart (mirror_through_panes).
  const size_t first_filtering = casters.size() - filtering.size();
  auto unfiltered = [&](VirtualLight vl) {
    for (LightStage& st : vl.stages) {
      std::erase_if(st.casters, [&](size_t c) { return c >= first_filtering; });
      std::erase_if(st.clipped, [&](const ShadowCaster& c) {
        return std::any_of(filtering.begin(), filtering.end(), [&](const SceneMesh* m) { return m->name == c.name; });
      });
    }
    return vl;
  };
  if (shadowed && settings.light_volumes) {
    const std::vector<ShadowLight> sl = shadow_lights(scene, lights, fs);
    for (size_t l = 0; l < sl.size(); ++l) {
      const size_t mirrors_begin = virtual_lights.size();
      for (size_t fi = 0; fi < ss.faces.size(); ++fi) {
        const SpecularFace& f = ss.faces[fi];
        const std::string name = f.name + " / light " + std::to_string(sl[l].index);
        if (f.kind != SpecularFaceKind::Refractive) {
          if (settings.specular_bounces < 1) continue;
          VirtualLight vl = mirror_light(casters, l, sl[l].position, f.plane, f.outline, f.weight, extrusion, name);
          if (!vl.active) continue;
          if (settings.specular_bounces >= 2)
            for (const SpecularFace& g : ss.faces) {
              if (&g == &f || g.kind == SpecularFaceKind::Refractive) continue;
              VirtualLight v2 =
                  unfiltered(second_bounce(casters, vl, g.plane, g.outline, g.weight, settings.clip_levels, extrusion,
                                           f.name + ", " + g.name + " / light " + std::to_string(sl[l].index)));
              if (v2.active) virtual_lights.push_back(std::move(v2));
            }
          virtual_lights.push_back(std::move(vl));
          continue;
        }
        // Light through glass (figure 4.14).
        const SceneMesh* mesh = face_of[fi].first;
        const size_t own =
            static_cast<size_t>(std::find(caster_mesh.begin(), caster_mesh.end(), mesh) - caster_mesh.begin());
        VirtualLight vl = through_light(scene, settings, *mesh, face_of[fi].second, casters.size(), own, l,
                                        sl[l].position, extrusion, name);
        if (vl.active) virtual_lights.push_back(std::move(vl));
      }
      const size_t panes_begin = virtual_lights.size();
      add_filtering(scene, settings, filtering, sl[l], l, casters.size(), casters.size() - filtering.size(), extrusion,
                    virtual_lights);
      // The mirrors' light through the open panes, before or after the bounce.
      std::vector<const VirtualLight*> panes;
      for (size_t i = panes_begin; i < virtual_lights.size(); ++i)
        if (!caster_mesh[virtual_lights[i].own_casters[0]]->closed_manifold) panes.push_back(&virtual_lights[i]);
      std::vector<VirtualLight> through_panes;
      for (size_t i = mirrors_begin; i < panes_begin; ++i)
        if (!virtual_lights[i].through && virtual_lights[i].planes.size() == 1) {
          std::vector<VirtualLight> more = mirror_through_panes(virtual_lights[i], panes, casters, extrusion);
          through_panes.insert(through_panes.end(), std::make_move_iterator(more.begin()),
                               std::make_move_iterator(more.end()));
        }
      virtual_lights.insert(virtual_lights.end(), std::make_move_iterator(through_panes.begin()),
                            std::make_move_iterator(through_panes.end()));
    }
    add_overlaps(settings, casters.size(), virtual_lights);
  }
  // The lights through glass and blended panes (section 4.3's light volumes for refraction,
  // figure 4.14), which every level draws with shadows.filtered (the mirrors' only the primary).
  const bool through_in_levels = settings.filtered_shadows;
  std::vector<VirtualLight> through_lights;
  if (through_in_levels)
    std::copy_if(virtual_lights.begin(), virtual_lights.end(), std::back_inserter(through_lights),
                 [](const VirtualLight& vl) { return vl.through; });
  const std::vector<Bounds> receivers = receiver_bounds(scene);
  ShadowVolumeCache frame_cache;  // one build per caster and light, every level reuses it
  ShadowVolumeCache& cache = fs.cache ? *fs.cache : frame_cache;
  ss.draw_scene = [&](Context& c, const SpecularView& v) {
    c.lighting_enable(true);
    c.load_matrix(v.view);
    int ignored = 0;
    set_lights(c, scene, ignored, fs);
    SceneRenderResult counts;
    if (shadowed) {
      ShadowScene sh;
      sh.casters = casters;
      // A level seen through glass: the glass it is seen through casts no shadow in it (without
      // its light volume everything behind the pane would lie in its shadow). An empty caster in
      // its place keeps the others' indices (the volume cache's keys); its version marks it apart.
      auto uncast = [&](const SceneMesh* m) {
        const auto it = std::find(caster_mesh.begin(), caster_mesh.end(), m);
        if (it == caster_mesh.end()) return;
        ShadowCaster& gc = sh.casters[static_cast<size_t>(it - caster_mesh.begin())];
        gc = ShadowCaster{gc.name, {}, {}, {}, {}, false, ~uint64_t{0}};
      };
      const SceneMesh* seen_through =
          v.face >= 0 && ss.faces[static_cast<size_t>(v.face)].kind == SpecularFaceKind::Refractive &&
                  !v.surface_reflection  // a thin wall's own reflection is not seen through it
              ? face_of[static_cast<size_t>(v.face)].first
              : nullptr;
      // With shadows.filtered the lights through glass and blended panes (their light volumes) are
      // drawn in every level, so the panes and glass cast their shadows there as in the primary
      // image (as the reference's shadow rays see them). A thin pane a level is seen through too:
      // what lies behind it gets the light through it. A closed glass mesh keeps the rule above in
      // the level seen through it, and its lights are left out there: its own faces, seen from
      // inside and lit on their back by the two-sided lighting, lie on its volume's caps (a tie
      // in depth: speckles). Without (shadows.filtered=off, the old images), the blended meshes
      // cast no shadow inside any specular image either (they would be black there).
      const bool own_rule = seen_through && (!through_in_levels || seen_through->closed_manifold);
      if (own_rule) uncast(seen_through);
      if (!through_in_levels && v.level > 0)
        for (const SceneMesh* m : filtering) uncast(m);
      sh.lights = shadow_lights(scene, lights, fs);
      sh.view = v.view;
      // Light from mirrors in the primary image only: inside a specular image every virtual light
      // would cost its passes again for light that is a few percent of the image's own.
      if (v.level == 0) {
        sh.virtual_lights = virtual_lights;
      } else if (through_in_levels) {
        // Section 3.5's viewpoint culling for the light volumes: a mirror's level shows only the
        // pyramid from its eye through the face, beyond the face; a light volume wholly outside it
        // lights nothing there. (The occlusion query of cull_light_volumes takes the rest.)
        const SpecularFace& f = ss.faces[static_cast<size_t>(v.face)];
        const size_t own = own_rule
                               ? static_cast<size_t>(std::find(caster_mesh.begin(), caster_mesh.end(), seen_through) -
                                                     caster_mesh.begin())
                               : casters.size();
        for (const VirtualLight& vl : through_lights) {
          if (std::find(vl.own_casters.begin(), vl.own_casters.end(), own) != vl.own_casters.end()) continue;
          if (f.kind == SpecularFaceKind::Refractive || !outside_view(vl.light_volumes[0], v.eye(), f))
            sh.virtual_lights.push_back(vl);
        }
      }
      sh.receivers = receivers;
      sh.draw_ambient = [&](Context& cc) {
        draw_ambient_pass(cc, scene, v.view, lights, 0, items, counts, v.face, indirect_of(fs));
      };
      sh.draw_lit = [&](Context& cc, int light, bool keep) {
        draw_lights_pass(cc, scene, v.view, lights, 0, items, v.face, light, keep, v.fog ? &v.fog_color : nullptr);
      };
      ShadowOptions so = settings.shadows;
      so.extrusion = extrusion;
      so.level_area = true;
      if (v.level > 0) so.method = ShadowMethod::ZFail;  // the level's clip plane cuts z-pass's count
      // A specular image shows a little of the scene: most lights through glass light none of it.
      so.cull_light_volumes = v.level > 0;
      r.shadows.add(render_shadowed(c, sh, so, &cache));
      one_pass_lighting(c, lights, 0, indirect_of(fs));
    } else {
      draw_opaque_lit(c, scene, v.view, lights, 0, items, counts, indirect_of(fs), v.face,
                      v.fog ? &v.fog_color : nullptr);
    }
    if (v.level == 0) {
      r.meshes_drawn += counts.meshes_drawn;
      r.triangles += counts.triangles;
    }
  };
  // The blended meshes over every specular image, once its faces' images are in it (item 7 of
  // issue 23): with the chosen transparency method inside the level's stencil area where it can
  // run there (in_image_transparency), else the mesh-level sort.
  const int recursion_bits = specular_stencil_bits(settings.specular.depth);
  if (settings.blended_in_images && !blended.empty())
    ss.draw_after = [&, recursion_bits](Context& c, const SpecularView& v) {
      c.lighting_enable(true);
      c.load_matrix(v.view);  // the lights under this level's view again (the deeper levels moved them)
      int ignored = 0;
      set_lights(c, scene, ignored, fs);
      TransparencyOptions topt = in_image_transparency(settings, recursion_bits, c.config().stencil_bits);
      const std::string refusal =
          in_image_refusal(c.config(), topt, blended.size(), v.in_accumulation || fs.index >= 0);
      if (!refusal.empty()) {
        ++r.blended_in_images.by_sort;
        r.blended_in_images.sort_reason = refusal;
        draw_blended_in_image(c, scene, blended, v);
        return;
      }
      // The level's area marked in the stencil's top bit (everything else in the box, whose
      // recursion count is not 0), its opaque depth copied to Z buffer 1: the method leaves Z
      // buffer 0 (the parent levels' depths around the area) alone.
      {
        PassScope pass(c, PassKind::Stencil, "mark the level's area");
        c.stencil_write_mask(topt.stencil_area);
        c.stencil(CompareFunc::NotEqual, 0, ThesisStencilPass::Replace, topt.stencil_area);
        c.apply_stencil();
        c.stencil_write_mask(0xFFFFu & ((1u << c.config().stencil_bits) - 1u));
      }
      {
        PassScope pass(c, PassKind::DepthOnly, "copy the level's opaque depth");
        c.copy_depth(0, topt.opaque_zbuffer);
      }
      TransparentScene t;
      t.draw_opaque = [&, level = v](Context& cc) {  // ftb-dz's opaque depth again: the level's objects
        for (const DrawItem& d : items)
          if (d.face < 0 || d.face != level.face) draw_item(cc, scene, d, level.view, true);
      };
      for (const SceneMesh* m : blended)
        t.surfaces.push_back([&scene, m, view = v.view](Context& cc) { draw_mesh(cc, scene, *m, view, true); });
      render_transparency(c, t, topt);
      ++r.blended_in_images.by_method;
      // Only Z buffer 0 tested from here on (the level's masks and blends test it alone).
      for (int b = 1; b < c.config().depth_buffers; ++b) c.depth_function(b, CompareFunc::None);
      {
        PassScope pass(c, PassKind::Stencil, "unmark the level's area");
        c.stencil_write_mask(topt.stencil_area);
        c.clear_stencil(0);
        c.clear(kClearStencil);
        c.stencil_write_mask(0xFFFFu & ((1u << c.config().stencil_bits) - 1u));
      }
    };
  r.specular_faces = ss.faces.size();
  SpecularOptions so = settings.specular;
  so.accumulation_owned = fs.index >= 0;
  if (fs.index >= 0 && so.translucency_samples > 1) {
    // Inside an accumulated frame the accumulation buffer is the frame's: each frame draws one
    // sheared image (its own sample), and the frames' average is the shear's.
    so.translucency_samples = 1;
    so.shear_sample = fs.index;
  }
  if (shadowed) {
    so.stencil_limit = shadow_min(ctx.config().stencil_bits);
    r.shadows_active = true;
  }
  return render_specular(ctx, ss, so);
}

using TransparencyStep =
    std::function<TransparencyResult(Context&, const TransparentScene&, const TransparencyOptions&)>;

// render_scene with the sorted-transparency step given (render_transparency, or a capture).
}  // namespace

namespace {

SceneRenderResult render_scene_with(Context& ctx, const Scene& scene, const RenderSettings& settings,
                                    const TransparencyStep& transparency, const FrameSample& fs = {}) {
  SceneRenderResult r;
  set_scene_camera(ctx, scene, fs.pixel_jitter);
  const glm::mat4 view = ctx.matrix(MatrixMode::ModelView);
  ctx.light_model_two_sided(true);
  ctx.light_model_local_viewer(true);
  ctx.specular_model(settings.lighting_model);
  ctx.per_pixel_lighting(settings.per_pixel_lighting());
  ctx.lighting_enable(true);
  r.lights_used = set_lights(ctx, scene, r.lights_ignored, fs);
  {
    PassScope pass(ctx, PassKind::Clear, "clear");
    ctx.clear_color(kBackground);
    // A frame after the first of an accumulated image starts from a clear stencil too (every
    // technique gives its values back, but a frame must not depend on that).
    ctx.clear(kClearColor | kClearDepth | (fs.index > 0 && ctx.config().stencil_bits > 0 ? kClearStencil : 0u));
  }
  for (int b = 1; b < ctx.config().depth_buffers; ++b) ctx.depth_function(b, CompareFunc::None);
  // Roles: the clipping surface (drawn only as a clip), opaque meshes, blended meshes.
  const SceneMesh* clip = clip_mesh(scene, settings.clip_surface);
  std::vector<DrawItem> opaque;
  std::vector<const SceneMesh*> blended;
  for (const SceneMesh& m : scene.meshes) {
    if (&m == clip || m.clip_surface) continue;  // a marked clip surface is a tool, not an object
    if (is_blended(scene, m)) blended.push_back(&m);
    else opaque.push_back(DrawItem{&m, {}, -1});
  }
  TransparentScene t;                // the blended meshes, sorted (section 3.3)
  t.draw_opaque = [&](Context& c) {  // the opaque depth again (ftb-dz), colour writes off
    for (const DrawItem& d : opaque) draw_item(c, scene, d, view, true);
  };
  for (const SceneMesh* m : blended) {
    t.surfaces.push_back([&scene, &view, m](Context& c) { draw_mesh(c, scene, *m, view, true); });
    ++r.meshes_drawn;
    r.triangles += m->triangle_count();
  }
  TransparencyOptions opt = settings.transparency_options();
  opt.opaque_zbuffer = 0;

  if (!clip) {
    glm::mat4 level0_projection = ctx.matrix(MatrixMode::Projection);
    if (settings.specular.enabled && std::any_of(opaque.begin(), opaque.end(), [&](const DrawItem& d) {
          const SceneMaterial* sm = material_ptr(scene, *d.mesh);
          return sm && sm->is_specular();
        })) {
      if (settings.shadows.enabled && r.lights_used > 0 && ctx.config().stencil_bits > 0) infinite_far_plane(ctx);
      level0_projection = ctx.matrix(MatrixMode::Projection);
      r.specular = draw_specular(ctx, scene, settings, opaque, blended, r.lights_used, r, fs);
      r.specular_active = true;
      // The lights again under the camera: each level placed them under its own view, and the
      // blended meshes, lines and points after the frame are lit in level 0's eye space.
      ctx.load_matrix(view);
      int ignored = 0;
      set_lights(ctx, scene, ignored, fs);
    } else if (settings.shadows.enabled && r.lights_used > 0 && ctx.config().stencil_bits > 0) {
      if (settings.shadows.method == ShadowMethod::ZFail) infinite_far_plane(ctx);
      level0_projection = ctx.matrix(MatrixMode::Projection);
      r.shadows = draw_shadowed(ctx, scene, settings, view, opaque, blended, r.lights_used, r, fs);
      r.shadows_active = true;
    } else {
      draw_opaque_lit(ctx, scene, view, r.lights_used, 0, opaque, r, indirect_of(fs));
    }
    if (!scene.lines.empty()) {
      // Level 0's projection again (the specular frame leaves its last level's).
      ctx.matrix_mode(MatrixMode::Projection);
      ctx.load_matrix(level0_projection);
      ctx.matrix_mode(MatrixMode::ModelView);
      draw_line_sets(ctx, scene, view, settings.point_size, r);
    }
    if (indirect_of(fs).image_space) {
      // After the frame (level 0's projection again: the specular frame leaves its last level's).
      ctx.matrix_mode(MatrixMode::Projection);
      ctx.load_matrix(level0_projection);
      ctx.matrix_mode(MatrixMode::ModelView);
      add_indirect_image(ctx, scene, view, opaque, indirect_of(fs));
    }
    if (!t.surfaces.empty()) {
      r.transparency = transparency(ctx, t, opt);
      r.transparent_meshes = t.surfaces.size();
    }
  } else {
    // Chapter 8: the clipping surface, or the transparency surface.
    r.clip_surface = clip->name;
    ClipSurfaceScene cs;
    cs.draw_clip_surface = [&](Context& c) {
      c.load_matrix(view * clip->world);
      VertexInput v;
      v.positions = clip->positions;
      c.draw_triangles(v, clip->indices);
    };
    bool counted = false;
    cs.draw_scene = [&](Context& c, int zbuffer) {  // counted once (ftb-dz draws it again each iteration)
      SceneRenderResult counts;
      draw_opaque_lit(c, scene, view, r.lights_used, zbuffer, opaque, counts, indirect_of(fs));
      if (!counted) {
        r.meshes_drawn += counts.meshes_drawn;
        r.triangles += counts.triangles;
        counted = true;
      }
    };
    const bool transparent_mode = settings.clip_mode == ClipMode::Transparent;
    if (transparent_mode) {
      // Everything the clip may cut away, as transparent surfaces: the opaque meshes at
      // clip.alpha (the same triangles, transforms and culling as draw_scene: the same depths),
      // and the blended meshes with their own opacity.
      for (const DrawItem& d : opaque)
        cs.transparent_segments.push_back([&scene, &view, m = d.mesh, a = settings.clip_alpha](Context& c) {
          draw_mesh(c, scene, *m, view, true, a);
        });
      cs.transparent_segments.insert(cs.transparent_segments.end(), t.surfaces.begin(), t.surfaces.end());
    }
    std::vector<uint32_t> edges;  // the clip surface's edges, each once
    {
      std::vector<std::pair<uint32_t, uint32_t>> e;
      for (size_t i = 0; i + 2 < clip->indices.size(); i += 3)
        for (int k = 0; k < 3; ++k) {
          uint32_t a = clip->indices[i + static_cast<size_t>(k)],
                   b = clip->indices[i + static_cast<size_t>((k + 1) % 3)];
          if (a > b) std::swap(a, b);
          e.emplace_back(a, b);
        }
      std::sort(e.begin(), e.end());
      e.erase(std::unique(e.begin(), e.end()), e.end());
      for (const auto& [a, b] : e) {
        edges.push_back(a);
        edges.push_back(b);
      }
    }
    cs.draw_clip_wireframe = [&](Context& c) {
      c.lighting_enable(false);
      c.texture_enable(false);
      c.color({0.85f, 0.9f, 1.0f, 1.0f});
      c.load_matrix(view * clip->world);
      VertexInput v;
      v.positions = clip->positions;
      c.draw_lines(v, edges);
      c.lighting_enable(true);
    };
    ClipSurfaceOptions co;
    co.mode = transparent_mode ? ClipMode::Transparent : ClipMode::Clip;
    co.wireframe = settings.clip_wireframe;
    co.transparency = opt;
    co.transparency_step = transparency;
    const ClipSurfaceResult cr = render_clip_surface(ctx, cs, co);
    if (transparent_mode) {
      r.transparency = cr.transparency;
      r.transparent_meshes = cs.transparent_segments.size();
    } else if (!t.surfaces.empty()) {
      // Blended meshes are composited over the clip rendering, not clipped themselves.
      r.transparency = transparency(ctx, t, opt);
      r.transparent_meshes = t.surfaces.size();
    }
  }
  ctx.blend_function(BlendFactor::One, BlendFactor::Zero);
  for (int b = 0; b < ctx.config().depth_buffers; ++b) ctx.depth_function(b, CompareFunc::None);
  ctx.depth_write(0);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.texture_enable(false);
  ctx.lighting_enable(false);
  return r;
}

// The meshes a radiosity solution covers: the opaque diffuse ones (partially specular ones for
// their diffuse part); mirrors, glass, blended meshes and clip surfaces are not patches and block
// no light.
bool radiosity_mesh(const Scene& scene, const SceneMesh& m) {
  const SceneMaterial* sm = material_ptr(scene, m);
  if (m.clip_surface || is_blended(scene, m)) return false;
  return !sm || (sm->specular != SpecularKind::Mirror && sm->specular != SpecularKind::Refractive);
}

// The scene with its diffuse meshes subdivided until no world edge is longer than `patch`
// (partially specular meshes are patches as they are).
Scene radiosity_scene(const Scene& scene, double patch) {
  Scene out = scene;
  for (SceneMesh& m : out.meshes) {
    if (!radiosity_mesh(out, m)) continue;
    // A partially specular mesh keeps its triangles: its planar faces (specular images) come from them.
    const SceneMaterial* sm = material_ptr(out, m);
    if (sm && sm->is_specular()) continue;
    double longest = 0.0;
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3)
      for (int k = 0; k < 3; ++k) {
        const glm::dvec3 a(m.world * glm::vec4(m.positions[m.indices[t + static_cast<size_t>(k)]], 1.0f));
        const glm::dvec3 b(m.world * glm::vec4(m.positions[m.indices[t + static_cast<size_t>((k + 1) % 3)]], 1.0f));
        longest = std::max(longest, glm::length(a - b));
      }
    const int levels = longest > patch ? std::min(5, static_cast<int>(std::ceil(std::log2(longest / patch)))) : 0;
    if (levels > 0) m = subdivide_mesh(m, levels);
  }
  return out;
}

// Section 6.3's indirect term: the radiosity solution over the diffuse meshes' triangles (the
// point lights shot first, as intensity colour x candela, the GL attenuation the renderer gives
// them), its indirect part (total
// minus the first bounce) per vertex as the area-weighted mean of the triangles around it.
// Spot lights keep their cone and falloff; directional lights are left out (counted).
IndirectLight solve_indirect(const Scene& scene, const RenderSettings& settings, int threads, RadiosityReport& report,
                             const std::function<void(const std::string&, int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<RadiosityPatch> patches;
  std::vector<std::pair<const SceneMesh*, size_t>> owner;  // patch -> (mesh, first index of its triangle)
  for (const SceneMesh& m : scene.meshes) {
    if (!radiosity_mesh(scene, m)) continue;
    const SceneMaterial* sm = material_ptr(scene, m);
    const glm::dvec3 rho = glm::clamp(glm::dvec3(sm ? glm::vec3(sm->base_color) : glm::vec3(0.8f)), 0.0, 0.95);
    const glm::dvec3 emission = sm ? glm::dvec3(sm->emissive) : glm::dvec3(0.0);
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
      RadiosityPatch p;
      for (int k = 0; k < 3; ++k)
        p.v[k] = glm::dvec3(m.world * glm::vec4(m.positions[m.indices[t + static_cast<size_t>(k)]], 1.0f));
      if (!(glm::length(glm::cross(p.v[1] - p.v[0], p.v[2] - p.v[0])) > 0.0)) continue;  // degenerate
      p.reflectance = rho;
      p.emission = emission;
      patches.push_back(p);
      owner.emplace_back(&m, t);
    }
  }
  std::vector<RadiosityLight> lights;
  for (const SceneLight& l : scene.lights) {
    if (l.type == LightType::Directional) {
      ++report.lights_left_out;
      continue;
    }
    RadiosityLight rl;
    rl.position = glm::dvec3(l.position);
    rl.intensity = glm::dvec3(l.color) * static_cast<double>(l.intensity);
    if (l.type == LightType::Spot) {  // the cone and falloff set_lights gives the lighting unit
      const LightSource src = light_source_of(l);
      rl.spot_direction = glm::dvec3(src.spot_direction);
      rl.spot_cos_cutoff = std::cos(static_cast<double>(src.spot_cutoff) * 3.14159265358979323846 / 180.0);
      rl.spot_exponent = src.spot_exponent;
    }
    lights.push_back(rl);
  }
  RadiosityOptions opt;
  opt.shots = settings.radiosity_shots;
  opt.shooter_samples = 8;
  opt.seed = settings.specular.seed;
  opt.threads = threads;
  const int total = settings.radiosity_shots;
  const RadiositySolution sol = solve_radiosity(patches, lights, opt, [&](int shot, double) {
    if (progress && total > 0 && (shot % 10 == 0 || shot == total)) progress("radiosity shot", shot, total);
  });
  std::vector<glm::dvec3> ind = sol.indirect();
  // The light not shot yet (a closed room of bright walls needs tens of thousands of shots to
  // settle): Cohen, Chen, Wallace and Greenberg's ambient term, the unshot power spread over the
  // area and interreflected at the mean reflectance, rho_j times it added to every patch.
  if (settings.radiosity_ambient && !patches.empty()) {
    double area = 0.0;
    glm::dvec3 rho_area(0.0);
    for (const RadiosityPatch& p : patches) {
      const double a = 0.5 * glm::length(glm::cross(p.v[1] - p.v[0], p.v[2] - p.v[0]));
      area += a;
      rho_area += p.reflectance * a;
    }
    const glm::dvec3 rho_mean = rho_area / area;
    report.ambient = sol.power_unshot / area / (glm::dvec3(1.0) - rho_mean);
    for (size_t i = 0; i < patches.size(); ++i) ind[i] += patches[i].reflectance * report.ambient;
  }
  IndirectLight out;
  out.ambient = 0.0f;
  out.image_space = settings.radiosity_apply == RadiosityApply::Image;
  std::map<const SceneMesh*, std::vector<glm::dvec4>> sum;  // rgb weighted, weight
  for (size_t i = 0; i < patches.size(); ++i) {
    const auto [m, t] = owner[i];
    std::vector<glm::dvec4>& acc = sum[m];
    if (acc.empty()) acc.assign(m->positions.size(), glm::dvec4(0.0));
    const double area =
        0.5 * glm::length(glm::cross(patches[i].v[1] - patches[i].v[0], patches[i].v[2] - patches[i].v[0]));
    for (int k = 0; k < 3; ++k) acc[m->indices[t + static_cast<size_t>(k)]] += glm::dvec4(ind[i] * area, area);
  }
  for (const auto& [m, acc] : sum) {
    std::vector<glm::vec4>& c = out.colors[m];
    for (const glm::dvec4& a : acc) c.emplace_back(a.w > 0.0 ? glm::vec3(glm::dvec3(a) / a.w) : glm::vec3(0.0f), 1.0f);
  }
  report.patches = patches.size();
  report.shots = sol.shots;
  report.unshot_fraction = sol.unshot_fraction;
  report.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

// The scene as the frame draws it (render_scene, capture_scene_reference): prepared
// (prepare_scene), metered (frame_exposure) and exposed: glTF's photometric units at
// lighting.exposure, every light's intensity times exposure / pi and every emission times
// exposure (scenes/conventions.hpp); the constant ambient is a display level, not exposed.
Scene exposed_scene(const Scene& input, const RenderSettings& settings, int width, int height,
                    ScenePreparation& report) {
  Scene out;
  if (!prepare_scene(input, settings, width, height, out, report)) out = input;
  report.exposure = frame_exposure(out, settings, width, height, &report.meter);
  expose_scene(out, report.exposure);
  return out;
}

}  // namespace

float scene_exposure(const Scene& input, const RenderSettings& settings, int width, int height, ExposureMeter* meter) {
  if (settings.exposure >= 0.0f) return frame_exposure(input, settings, width, height, meter);
  Scene prepared;
  ScenePreparation report;
  const bool changed = prepare_scene(input, settings, width, height, prepared, report);
  return frame_exposure(changed ? prepared : input, settings, width, height, meter);
}

SceneRenderResult render_scene(Context& ctx, const Scene& input, const RenderSettings& settings,
                               const std::function<void(const std::string&, int, int)>& progress) {
  // The ambient term: constant, none, or the radiosity solution's indirect part on the
  // subdivided scene (every pass draws the subdivided meshes: the same depths throughout).
  IndirectLight indirect;
  RadiosityReport report;
  ScenePreparation preparation;
  const Scene exposed = exposed_scene(input, settings, ctx.config().width, ctx.config().height, preparation);
  Scene refined;
  const Scene* use = &exposed;
  indirect.ambient = settings.indirect == IndirectTerm::None ? 0.0f : kConstantAmbient;
  if (settings.indirect == IndirectTerm::Radiosity) {
    refined = radiosity_scene(*use, settings.radiosity_patch);
    indirect = solve_indirect(refined, settings, resolved_thread_count(ctx.config()), report, progress);
    use = &refined;
  }
  const Scene& scene = *use;
  JitterOptions jo;
  jo.light_samples = settings.soft_samples;
  jo.light_pattern = settings.soft_pattern;
  jo.pixel_samples = settings.aa_samples;
  jo.pixel_pattern = settings.aa_pattern;
  jo.seed = settings.specular.seed;
  const int frames = jitter_frame_count(jo);
  if (frames > 1) {
    // One accumulation buffer: the frames' sum lives in it from the first frame to the return, so
    // a transparency method that keeps an image there (btf1, the ftb methods, dual peeling) would
    // overwrite the sum in every frame after the first.
    const SceneMesh* clip = clip_mesh(scene, settings.clip_surface);
    const SceneContents contents = count_contents(scene, clip);
    size_t blended = contents.blended_meshes;
    if (clip && settings.clip_mode == ClipMode::Transparent && contents.opaque_meshes > 0) ++blended;
    TransparencyOptions topt = settings.transparency_options();
    topt.opaque_zbuffer = 0;
    if (blended > 0 && transparency_requirements(topt, blended).accumulation)
      throw Error("transparency.method=" + std::string(to_string(topt.method)) +
                  " keeps an image in the accumulation buffer, which the " + std::to_string(frames) +
                  " accumulated frames of " +
                  (settings.aa_samples > 1 && settings.soft_samples > 1 ? "aa.samples and soft_shadows.samples"
                   : settings.aa_samples > 1                            ? "aa.samples"
                                                                        : "soft_shadows.samples") +
                  " hold: use btf2, wboit or reference with them (the hardware has one accumulation buffer)");
  }
  // Section 6.1.2: whole frames with the point lights jittered over their discs (soft shadows)
  // and the camera over the pixel (antialiasing), accumulated (one frame: drawn as it is). Each
  // disc faces the scene: it is perpendicular to the light's direction to the centre of the
  // scene's bounds.
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const SceneMesh& m : scene.meshes)
    lo = glm::min(lo, glm::dvec3(m.bounds_min)), hi = glm::max(hi, glm::dvec3(m.bounds_max));
  const glm::dvec3 centre = scene.meshes.empty() ? glm::dvec3(0.0) : 0.5 * (lo + hi);
  ShadowVolumeCache cache;  // the approximations build each volume once, at the light's centre
  SceneRenderResult total;
  render_jittered(ctx, jo, [&](Context& c, const JitterFrame& f) {
    FrameSample fs;
    fs.index = frames > 1 ? f.index : -1;
    fs.cache = &cache;
    fs.pixel_jitter = f.pixel;
    fs.indirect = &indirect;
    if (settings.soft_samples > 1)
      for (const SceneLight& l : scene.lights)
        fs.light_jitter.push_back(l.type == LightType::Directional
                                      ? glm::dvec3(0.0)
                                      : disc_offset(centre - glm::dvec3(l.position), settings.soft_radius, f.light));
    SceneRenderResult r = render_scene_with(c, scene, settings, render_transparency, fs);
    if (f.index == 0) {
      total = std::move(r);
    } else {
      total.shadows.add(r.shadows);
      total.shadows.complexity = std::max(total.shadows.complexity, r.shadows.complexity);
    }
    total.frames = f.count;
    if (progress && frames > 1) progress("frame", f.index + 1, f.count);
  });
  total.radiosity = report;
  total.prepared = std::move(preparation);
  return total;
}

ReferenceComposite capture_scene_reference(Context& ctx, const Scene& input, const RenderSettings& settings) {
  ReferenceComposite rc;
  ScenePreparation preparation;
  const Scene scene = exposed_scene(input, settings, ctx.config().width, ctx.config().height, preparation);
  IndirectLight ambient;  // render_scene's constant ambient or none (radiosity is not solved here)
  ambient.ambient = settings.indirect == IndirectTerm::None ? 0.0f : kConstantAmbient;
  FrameSample fs;
  fs.indirect = &ambient;
  render_scene_with(
      ctx, scene, settings,
      [&rc](Context& c, const TransparentScene& t, const TransparencyOptions& opt) {
        rc = capture_reference(c, t, opt);
        TransparencyResult tr;
        tr.method = TransparencyMethod::Reference;
        return tr;
      },
      fs);
  return rc;
}

}  // namespace onyx
