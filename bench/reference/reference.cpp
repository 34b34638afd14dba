// The reference ray tracer (see reference.hpp and docs/reference.md).
//
// Order of a camera sample: the camera ray, the alphaMode BLEND surfaces in front of the first
// opaque surface collected (each lit where it is met), the opaque surface shaded (its local
// colour, then its specular image: reflected or refracted rays, recursively), and the blended
// surfaces composited over it back to front. The local colour is the lighting unit's equation
// (light_vertex) with every light's colour times the light's visible fraction.
#include "bench/reference/reference.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numbers>
#include <thread>

#include <embree3/rtcore.h>

#include "pipeline/api.hpp"
#include "techniques/accumulated_frames.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/sample_pattern.hpp"
#include "techniques/specular.hpp"
#include "techniques/specular_math.hpp"

namespace onyx {
namespace {

constexpr double kPi = std::numbers::pi;
// The frame's clear colour (scenes/conventions.hpp), also the background of every specular image.
const glm::dvec3 kBackgroundRgb{glm::vec3(kBackground)};
constexpr int kMaxLayers = 64;  // blended surfaces composited along one ray; farther ones are passed
// light_vertex clamps its sum to [0, 1]. Evaluated on lights, ambient and emission scaled by
// 2^-8 and the result scaled back, it gives the unclamped sum bit for bit (a power of two
// scales every product and sum exactly) below 256: the light the indirect rays gather.
constexpr float kUnclampScale = 1.0f / 256.0f;

// ---- the counter-based generator -------------------------------------------------------------

// splitmix64's finalizer: a counter-based generator, so a sample's random numbers depend only on
// its key (seed, pixel, sample), never on which thread draws them.
uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

struct Rng {
  uint64_t state = 0;
  uint64_t next_u64() { return mix(state++); }
  double next() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }  // [0, 1)
};

// n points of [-0.5, 0.5)^2, stratified (techniques/sample_pattern.hpp), seeded by `rng`; one
// point is uniform over the square (sample_pattern's single point is the centre).
std::vector<glm::dvec2> stratified_square(int n, Rng& rng) {
  if (n == 1) {
    const double x = rng.next() - 0.5;
    return {glm::dvec2(x, rng.next() - 0.5)};
  }
  return sample_pattern(SamplePattern::Stratified, n, rng.next_u64());
}

// A shear jitter in the plane of a translucent face: bound (u t + v b) for (u, v) in [-1, 1)^2, in
// the basis of techniques/specular.cpp's shear_jitter.
glm::dvec3 shear_offset(const glm::dvec4& plane, double bound, double u, double v) {
  const glm::dvec3 n(plane);
  const glm::dvec3 a = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 t = glm::normalize(glm::cross(n, a));
  const glm::dvec3 b = glm::cross(n, t);
  return bound * (u * t + v * b);
}

// The multipass's shear jitter of translucent face `face`, sample `sample` (techniques/specular.cpp
// shear_jitter: the same generator, the same basis), for reference.shear_samples=N: the reference
// shears its refracted rays as the multipass shears its images.
double unit_signed(uint64_t x) { return static_cast<double>(x >> 11) * (2.0 / 9007199254740992.0) - 1.0; }
glm::dvec3 shear_jitter(const glm::dvec4& plane, double bound, uint64_t seed, int face, int sample) {
  const uint64_t k = mix(seed ^ mix(static_cast<uint64_t>(face) * 0x100000001B3ull + static_cast<uint64_t>(sample)));
  return shear_offset(plane, bound, unit_signed(k), unit_signed(mix(k)));
}

// ---- the scene as the renderer sees it -------------------------------------------------------

// The renderer's material (material_of) for one pass that holds both the ambient pass's emission
// and the lights' terms.
Material lit_material(const SceneMaterial* sm) {
  return sm ? material_of(*sm, true) : Material{};  // no material: GL's defaults, as the renderer
}

struct MeshData {
  const SceneMesh* mesh = nullptr;
  const SceneMaterial* material = nullptr;
  Material lit;
  const Texture* texture = nullptr;         // the base colour texture (with texture coordinates)
  std::vector<glm::dvec3> positions;        // world
  std::vector<glm::vec3> normals;           // world, unit; empty: the triangles' own
  std::vector<glm::dvec3> triangle_normal;  // world, unit, the counter-clockwise front
  std::vector<int> face_of;                 // triangle -> specular face, -1: none
  bool cull = true;                         // single-sided: back faces are not seen
  bool blended = false;                     // alphaMode BLEND
  bool glass = false;                       // refractive (casts a shadow of its transmittance)
  double transmittance = 0.0;
  // The light's filter colour (reference.blend_shadows): glass's tint; a blended mesh's
  // blend_filter, where it has planar faces (the frame's light volumes need them).
  glm::dvec3 filter{1.0};
  bool filter_faces = false;
  // A textured blended mesh's filter texel by texel (Scene::filter_textures), in place of filter.
  const Texture* filter_texture = nullptr;
};

struct FaceData {
  SpecularFace face;  // plane, kind, weight, ior, fog, shear (specular_face_of)
  int id = 0;         // its index in Impl::faces (MeshData::face_of)
  int index = 0;      // the scene renderer's face number (its shear jitter's)
  unsigned mesh = 0;
  std::vector<unsigned> triangles;
  double fog = 0.0;    // the fog range beyond it (0: none)
  double shear = 0.0;  // the shear bound (0: none)
};

struct LightData {
  LightSource source;  // world space: position (x, y, z, 1) or direction (x, y, z, 0)
  bool directional = false;
  glm::dvec3 position{0.0};  // positional: world; directional: unit direction towards the light
};

// Linear fog towards `color` from the plane a translucent face lies in: f = (end - s) / end on
// the distance s travelled beyond it.
struct Fog {
  bool on = false;
  double end = 0.0;
  glm::dvec3 color{0.0};
  double travel = 0.0;  // the distance from the plane to the current ray's origin
  glm::dvec3 apply(const glm::dvec3& c, double t) const {
    if (!on) return c;
    const double f = std::clamp((end - (travel + t)) / end, 0.0, 1.0);
    return f * c + (1.0 - f) * color;
  }
};

struct PathState {
  int level = 0;         // specular levels used (reference.depth bounds them; glossy rays count)
  double weight = 1.0;   // the product of the specular (and glossy, diffuse) weights along the path
  int bounces = 0;       // diffuse bounces left (reference.indirect=path)
  bool gather = false;   // a ray whose light is gathered (indirect, glossy): not clamped
  bool sheared = false;  // inside a sheared translucent branch: no second shear (as the multipass)
  Fog fog;
};

// The surface a ray starts from, left out of its intersection tests: one triangle, or a whole
// specular face (its coplanar triangles cannot be hit by a ray leaving the plane).
struct Exclude {
  unsigned mesh = RTC_INVALID_GEOMETRY_ID;
  unsigned prim = RTC_INVALID_GEOMETRY_ID;
  int face = -1;
};

struct Hit {
  bool hit = false;
  unsigned mesh = 0;
  unsigned prim = 0;
  double t = 0.0;
  double u = 0.0, v = 0.0;
};

struct SurfacePoint {
  const MeshData* md = nullptr;
  unsigned mesh = 0, prim = 0;
  double t = 0.0;
  glm::dvec3 p{0.0};
  glm::dvec3 ng{0.0};  // the triangle's front normal
  glm::dvec3 n{0.0};   // the shading normal (interpolated), unflipped
  bool back = false;   // the ray meets the triangle's back
  glm::vec2 uv{0.0f};
  int face = -1;
  Exclude self() const { return {mesh, prim, face}; }
  glm::dvec3 facing_ng() const { return back ? -ng : ng; }
  glm::dvec3 facing_n() const { return back ? -n : n; }
};

struct TraceContext {
  RTCIntersectContext base;  // first: Embree hands the filter a pointer to it
  const std::vector<MeshData>* meshes = nullptr;
  Exclude exclude;
  bool cull = true;
};

void trace_filter(const RTCFilterFunctionNArguments* args) {
  const auto* ctx = reinterpret_cast<const TraceContext*>(args->context);
  for (unsigned k = 0; k < args->N; ++k) {
    if (args->valid[k] == 0) continue;
    const unsigned geom = RTCHitN_geomID(args->hit, args->N, k);
    const unsigned prim = RTCHitN_primID(args->hit, args->N, k);
    const MeshData& md = (*ctx->meshes)[geom];
    if (geom == ctx->exclude.mesh &&
        (prim == ctx->exclude.prim || (ctx->exclude.face >= 0 && md.face_of[prim] == ctx->exclude.face))) {
      args->valid[k] = 0;
      continue;
    }
    if (ctx->cull && md.cull) {
      // Back-face culling as the rasterizer's (single-sided meshes; refractive ones are seen from
      // inside): a ray meeting the back, or edge-on, does not see the triangle.
      const glm::dvec3 d(RTCRayN_dir_x(args->ray, args->N, k), RTCRayN_dir_y(args->ray, args->N, k),
                         RTCRayN_dir_z(args->ray, args->N, k));
      if (!(glm::dot(md.triangle_normal[prim], d) < 0.0)) args->valid[k] = 0;
    }
  }
}

glm::dvec3 reflect(const glm::dvec3& d, const glm::dvec3& n) { return d - 2.0 * glm::dot(d, n) * n; }

// An orthonormal basis with w = n (unit).
void basis(const glm::dvec3& n, glm::dvec3& t, glm::dvec3& b) {
  const glm::dvec3 a = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  t = glm::normalize(glm::cross(n, a));
  b = glm::cross(n, t);
}

glm::dvec3 clamp01(const glm::dvec3& c) { return glm::clamp(c, glm::dvec3(0.0), glm::dvec3(1.0)); }
double largest(const glm::dvec3& c) { return std::max({c.x, c.y, c.z}); }

// One step of a specular path: the ray leaving face f for direction d, or none (the face's back
// for a mirror).
struct SpecularStep {
  ReferenceEvent event = ReferenceEvent::Surface;
  glm::dvec3 direction{0.0};
};

SpecularStep specular_step(const SpecularFace& f, const glm::dvec3& d) {
  const glm::dvec3 n(f.plane);
  const double dn = glm::dot(n, d);
  if (f.kind != SpecularFaceKind::Refractive) {
    // A mirror or a partially specular face reflects on its front only (techniques/specular.cpp).
    if (!(dn < 0.0)) return {};
    return {ReferenceEvent::Reflection, reflect(d, n)};
  }
  if (dn == 0.0) return {};
  // eta = n_far / n_eye: ior entering from the front (outside), 1 / ior leaving.
  const double eta = dn < 0.0 ? f.ior : 1.0 / f.ior;
  const std::optional<glm::dvec3> r = refract_direction(d, n, eta);
  if (!r) return {ReferenceEvent::TotalInternalReflection, reflect(d, n)};
  return {ReferenceEvent::Refraction, *r};
}

}  // namespace

void ReferenceRayCounts::add(const ReferenceRayCounts& o) {
  camera += o.camera;
  specular += o.specular;
  shadow += o.shadow;
  indirect += o.indirect;
  glossy += o.glossy;
  deepest = std::max(deepest, o.deepest);
  capped += o.capped;
}

ReferenceSettings reference_settings(const RenderSettings& s) {
  ReferenceSettings r;
  r.camera_index = s.camera_index;
  r.camera_position = s.camera_position;
  r.camera_target = s.camera_target;
  r.camera_fov = s.camera_fov;
  r.auto_materials = s.materials.enabled;
  r.auto_metallic = s.materials.min_metallic;
  r.auto_roughness = s.materials.max_roughness;
  r.clip_surface = s.clip_surface;
  r.exposure = s.exposure;
  r.default_lights = s.default_lights;
  r.lighting_model = s.lighting_model;
  r.indirect = s.reference_indirect;
  if (r.indirect == ReferenceIndirect::Auto)
    r.indirect = s.indirect == IndirectTerm::None        ? ReferenceIndirect::None
                 : s.indirect == IndirectTerm::Radiosity ? ReferenceIndirect::Path
                                                         : ReferenceIndirect::Constant;
  r.bounces = r.indirect == ReferenceIndirect::Path ? s.reference_bounces : 0;
  r.glossy = s.reference_glossy;
  r.blend_shadows = s.reference_blend_shadows == ReferenceBlendShadows::Auto
                        ? s.filtered_shadows
                        : s.reference_blend_shadows == ReferenceBlendShadows::On;
  // soft_shadows.samples > 1 says the lights are discs (what the scene is); how many samples the
  // frame takes of them is its approximation, and the reference takes its own.
  const bool discs = s.soft_samples > 1 && s.soft_radius > 0.0;
  r.light_radius = discs ? s.soft_radius : 0.0;
  r.soft_samples = discs ? s.reference_soft_samples : 1;
  r.shear_scale = s.specular.shear_scale;
  r.fog_max = s.specular.fog_max;
  r.seed = s.specular.seed;
  r.depth = s.reference_depth;
  r.shear_samples = s.reference_shear_samples;
  r.fresnel = s.specular.fresnel;
  return r;
}

RenderSettings ReferenceSettings::scene_settings() const {
  RenderSettings s;
  s.camera_index = camera_index;
  s.camera_position = camera_position;
  s.camera_target = camera_target;
  s.camera_fov = camera_fov;
  s.materials.enabled = auto_materials;
  s.materials.min_metallic = auto_metallic;
  s.materials.max_roughness = auto_roughness;
  s.clip_surface = clip_surface;
  s.exposure = exposure;
  s.default_lights = default_lights;
  s.lighting_model = lighting_model;
  s.specular.seed = seed;
  s.specular.fresnel = fresnel;
  return s;
}

struct ReferenceTracer::Impl {
  Scene scene;            // lighting.exposure applied
  float exposure = 1.0f;  // lighting.exposure as used (auto resolved)
  ReferenceSettings settings;
  int width = 0, height = 0;
  ReferenceModel model;
  std::vector<MeshData> meshes;
  std::vector<FaceData> faces;
  std::vector<unsigned> mirror_faces;  // faces that reflect the lights (mirror, partial)
  std::vector<LightData> lights;
  glm::dvec3 centre{0.0};  // the scene bounds' centre: the soft-shadow discs face it
  double eps = 1e-6;       // ray offsets: 1e-6 of the scene's diagonal
  glm::dmat4 unproject{1.0};
  float ambient = 0.0f;
  SpecularModel lighting_model = SpecularModel::Blinn;
  RTCDevice device = nullptr;
  RTCScene rtc = nullptr;

  ~Impl() {
    if (rtc) rtcReleaseScene(rtc);
    if (device) rtcReleaseDevice(device);
  }

  // Whether a path at `st` goes on through a specular event of weight w (its weight times its
  // tint, largest channel): reference.depth=N, N levels; auto, while the path's weight stays at
  // least kReferenceWeightThreshold, for at most kMaxReferenceDepth events (a path stopped there
  // above the threshold is counted as capped).
  bool follows(const PathState& st, double w, ReferenceRayCounts* counts) const {
    if (model.depth >= 0) return st.level < model.depth;
    if (!(st.weight * w >= kReferenceWeightThreshold)) return false;
    if (st.level < kMaxReferenceDepth) return true;
    if (counts) ++counts->capped;
    return false;
  }
  // Whether any specular event could still be followed at `st` (before a glossy direction is drawn).
  bool may_follow(const PathState& st) const {
    return model.depth >= 0 ? st.level < model.depth
                            : st.level < kMaxReferenceDepth && st.weight >= kReferenceWeightThreshold;
  }

  [[noreturn]] void embree_failed(const char* what) const {
    throw Error(std::string("reference: Embree ") + what + " failed: error " +
                std::to_string(static_cast<int>(rtcGetDeviceError(device))));
  }

  void build(const Scene& input, const RenderSettings& s, int w, int h);
  void build_embree();

  // ---- rays ----
  Hit intersect(const ReferenceRay& ray, const Exclude& ex, bool cull) const {
    TraceContext ctx;
    rtcInitIntersectContext(&ctx.base);
    ctx.base.filter = trace_filter;
    ctx.meshes = &meshes;
    ctx.exclude = ex;
    ctx.cull = cull;
    RTCRayHit rh{};
    rh.ray.org_x = static_cast<float>(ray.origin.x);
    rh.ray.org_y = static_cast<float>(ray.origin.y);
    rh.ray.org_z = static_cast<float>(ray.origin.z);
    rh.ray.dir_x = static_cast<float>(ray.direction.x);
    rh.ray.dir_y = static_cast<float>(ray.direction.y);
    rh.ray.dir_z = static_cast<float>(ray.direction.z);
    rh.ray.tnear = static_cast<float>(ray.tmin);
    rh.ray.tfar = ray.tmax >= static_cast<double>(FLT_MAX) ? FLT_MAX : static_cast<float>(ray.tmax);
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rtc, &ctx.base, &rh);
    Hit hit;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
    hit.hit = true;
    hit.mesh = rh.hit.geomID;
    hit.prim = rh.hit.primID;
    hit.t = static_cast<double>(rh.ray.tfar);
    hit.u = static_cast<double>(rh.hit.u);
    hit.v = static_cast<double>(rh.hit.v);
    return hit;
  }

  SurfacePoint surface(const Hit& h, const ReferenceRay& ray) const {
    SurfacePoint sp;
    const MeshData& md = meshes[h.mesh];
    sp.md = &md;
    sp.mesh = h.mesh;
    sp.prim = h.prim;
    sp.t = h.t;
    const std::vector<uint32_t>& idx = md.mesh->indices;
    const uint32_t i0 = idx[3 * size_t{h.prim}], i1 = idx[3 * size_t{h.prim} + 1], i2 = idx[3 * size_t{h.prim} + 2];
    const double b0 = 1.0 - h.u - h.v;
    // On the triangle itself (Embree's barycentrics on our double vertices), not origin + t d:
    // the point a secondary ray starts from lies on the surface.
    sp.p = b0 * md.positions[i0] + h.u * md.positions[i1] + h.v * md.positions[i2];
    sp.ng = md.triangle_normal[h.prim];
    sp.back = glm::dot(sp.ng, ray.direction) > 0.0;
    if (md.normals.empty()) {
      sp.n = sp.ng;
    } else {
      const glm::dvec3 n =
          b0 * glm::dvec3(md.normals[i0]) + h.u * glm::dvec3(md.normals[i1]) + h.v * glm::dvec3(md.normals[i2]);
      const double len = glm::length(n);
      sp.n = len > 0.0 ? n / len : sp.ng;
    }
    if (md.texture) {
      const std::vector<glm::vec4>& tc = md.mesh->texcoords;
      const glm::dvec2 uv = b0 * glm::dvec2(tc[i0]) + h.u * glm::dvec2(tc[i1]) + h.v * glm::dvec2(tc[i2]);
      sp.uv = glm::vec2(uv);
    }
    sp.face = md.face_of[h.prim];
    return sp;
  }

  std::array<float, 4> texel(const SurfacePoint& sp) const {
    if (!sp.md->texture) return {1.0f, 1.0f, 1.0f, 1.0f};
    // The scene renderer's texture state: bilinear, REPEAT (the unit's defaults), MODULATE.
    return sample(*sp.md->texture, TextureState{}, sp.uv.x, sp.uv.y);
  }

  // What passes from `from` to the light sample (a point, or a direction for a directional
  // light): 1 where nothing is in the way, 0 behind an opaque surface; a glass mesh passes its
  // transmittance (times its texture, as light_volumes.filter, and with reference.blend_shadows
  // its tint) once, where the ray enters it; a blended mesh passes all (shadows.filtered=off) or,
  // with reference.blend_shadows, (1 - alpha) + alpha x base colour once, where the ray first meets
  // it: a textured one its filter texture's texel there (Scene::filter_textures, the texels'
  // alpha and colour times the factors, as the frame's light volume projects it), an untextured
  // one the factors'.
  glm::dvec3 transmission(const glm::dvec3& from, const Exclude& start, const glm::dvec3& target, bool directional,
                          ReferenceRayCounts& counts) const {
    ReferenceRay ray;
    ray.origin = from;
    glm::dvec3 d = directional ? target : target - from;
    const double dist = glm::length(d);
    if (!(dist > 0.0)) return glm::dvec3(1.0);
    ray.direction = d / dist;
    ray.tmin = eps;
    ray.tmax = directional ? 1e30 : dist - eps;
    if (!(ray.tmax > ray.tmin)) return glm::dvec3(1.0);
    glm::dvec3 pass(1.0);
    Exclude ex = start;
    std::array<unsigned, 8> entered{};  // the glass meshes passed (each filters once)
    size_t n_entered = 0;
    auto has_entered = [&](unsigned mesh) {
      for (size_t k = 0; k < n_entered; ++k)
        if (entered[k] == mesh) return true;
      return false;
    };
    for (int guard = 0; guard < 4 * kMaxLayers; ++guard) {
      ++counts.shadow;
      const Hit h = intersect(ray, ex, false);
      if (!h.hit) return pass;
      const MeshData& md = meshes[h.mesh];
      if (!md.glass && !md.blended) return glm::dvec3(0.0);
      const SurfacePoint sp = surface(h, ray);
      if (md.blended) {
        if (model.blend_shadows && md.filter_faces && !has_entered(h.mesh)) {
          if (n_entered < entered.size()) entered[n_entered++] = h.mesh;
          if (md.filter_texture) {
            // Clamped at the edges, as the frame's light volume projects it (glass_light's filter).
            TextureState clamp;
            clamp.wrap_s = clamp.wrap_t = TexWrap::Clamp;
            const std::array<float, 4> f = sample(*md.filter_texture, clamp, sp.uv.x, sp.uv.y);
            pass *= glm::dvec3(f[0], f[1], f[2]);
          } else {
            pass *= md.filter;
          }
        }
      } else if (!sp.back && !has_entered(h.mesh)) {  // entering a glass mesh the ray has not yet
        if (n_entered < entered.size()) entered[n_entered++] = h.mesh;
        const std::array<float, 4> tx = texel(sp);
        pass *=
            md.transmittance * (model.blend_shadows ? md.filter : glm::dvec3(1.0)) * glm::dvec3(tx[0], tx[1], tx[2]);
      }
      if (pass == glm::dvec3(0.0)) return pass;
      ray.tmin = h.t + eps;
      ex = sp.self();
      if (!(ray.tmax > ray.tmin)) return pass;
    }
    return pass;
  }

  // The light sample positions of light `l` for one shading point: its centre, or with
  // soft_shadows.samples > 1 stratified points on its disc (perpendicular to the light's
  // direction to the scene's centre, as render_scene jitters it).
  void light_samples(const LightData& l, Rng& rng, std::vector<glm::dvec3>& out) const {
    out.clear();
    if (l.directional || !(model.soft_radius > 0.0)) {
      out.push_back(l.position);
      return;
    }
    for (const glm::dvec2& s : stratified_square(model.soft_samples, rng))
      out.push_back(l.position + disc_offset(centre - l.position, model.soft_radius, square_to_disc(s)));
  }

  // Whether the point x of face f's plane lies on the face (one of its triangles).
  bool on_face(const FaceData& f, const glm::dvec3& x) const {
    const MeshData& md = meshes[f.mesh];
    const glm::dvec3 n(f.face.plane);
    for (unsigned t : f.triangles) {
      const std::vector<uint32_t>& idx = md.mesh->indices;
      const glm::dvec3& a = md.positions[idx[3 * size_t{t}]];
      const glm::dvec3& b = md.positions[idx[3 * size_t{t} + 1]];
      const glm::dvec3& c = md.positions[idx[3 * size_t{t} + 2]];
      const double e0 = glm::dot(glm::cross(b - a, x - a), n), e1 = glm::dot(glm::cross(c - b, x - b), n),
                   e2 = glm::dot(glm::cross(a - c, x - c), n);
      if ((e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0) || (e0 <= 0.0 && e1 <= 0.0 && e2 <= 0.0)) return true;
    }
    return false;
  }

  // The light of light sample `ls` reflected by mirror face f to sp (section 4.3's virtual light,
  // exactly: the ray to the mirrored sample must pass through the face's outline), times what
  // passes before and after the bounce. Zero when either point is behind the face.
  glm::dvec3 mirror_transmission(const SurfacePoint& sp, const FaceData& f, const glm::dvec3& ls, bool directional,
                                 ReferenceRayCounts& counts) const {
    const glm::dvec4& plane = f.face.plane;
    const glm::dvec3 n(plane);
    const double dp = plane_distance(plane, sp.p);
    if (!(dp > 0.0)) return glm::dvec3(0.0);
    glm::dvec3 x;
    if (directional) {
      const double a = glm::dot(n, ls);
      if (!(a > 0.0)) return glm::dvec3(0.0);
      x = sp.p + (dp / a) * reflect(ls, n);
    } else {
      const double dl = plane_distance(plane, ls);
      if (!(dl > 0.0)) return glm::dvec3(0.0);
      const glm::dvec3 virt = ls - 2.0 * dl * n;
      x = sp.p + (dp / (dp + dl)) * (virt - sp.p);
    }
    if (!on_face(f, x)) return glm::dvec3(0.0);
    const Exclude face_ex{f.mesh, RTC_INVALID_GEOMETRY_ID, f.id};
    // Before the face: from sp to x (the face itself left out at x's end by the offset).
    glm::dvec3 pass = transmission(sp.p, sp.self(), x, false, counts);
    if (pass == glm::dvec3(0.0)) return pass;
    pass *= transmission(x, face_ex, ls, directional, counts);
    return pass;
  }

  // The local colour of a surface point: light_vertex with the scene renderer's lights, each
  // times its visible fraction, the ambient term (constant, or gathered by a diffuse ray), the
  // mirrors' light, and the glossy reflection (reference.glossy); texture MODULATE. Clamped to
  // [0, 1] like the lighting unit's result unless st.gather. alpha: the lit alpha.
  glm::dvec3 local(const SurfacePoint& sp, const glm::dvec3& origin, const glm::dvec3& dir, const PathState& st,
                   Rng& rng, ReferenceRayCounts& counts, double* alpha) const;

  glm::dvec3 trace(ReferenceRay ray, Exclude ex, const PathState& st, Rng& rng, ReferenceRayCounts& counts) const;
  glm::dvec3 shade(const SurfacePoint& sp, const ReferenceRay& ray, const PathState& st, Rng& rng,
                   ReferenceRayCounts& counts) const;
};

void ReferenceTracer::Impl::build(const Scene& input, const RenderSettings& frame_settings, int w, int h) {
  if (w < 1 || w > HardwareConfig::kMaxDimension || h < 1 || h > HardwareConfig::kMaxDimension)
    throw Error("reference: the image size " + std::to_string(w) + "x" + std::to_string(h) + " is outside 1.." +
                std::to_string(HardwareConfig::kMaxDimension));
  // Only what the settings say the scene is; the frame's approximations are not read.
  settings = reference_settings(frame_settings);
  const ReferenceSettings& s = settings;
  width = w;
  height = h;
  // The scene as render_scene prepares it (camera.*, specular.auto, the default lights), the
  // frame's exposure (its meter, techniques/frame/exposure.hpp, on the same prepared scene and
  // size), applied as the frame applies it: glTF's photometric units (expose_scene); the constant
  // ambient is a display level.
  ScenePreparation preparation;
  if (!prepare_scene(input, s.scene_settings(), w, h, scene, preparation)) scene = input;
  exposure = frame_exposure(scene, s.scene_settings(), w, h);
  expose_scene(scene, exposure);
  lighting_model = s.lighting_model;

  model.indirect = s.indirect;
  ambient = s.indirect == ReferenceIndirect::Constant ? kConstantAmbient : 0.0f;
  model.ambient = ambient;
  model.bounces = s.bounces;
  model.glossy = s.glossy;
  model.blend_shadows = s.blend_shadows;
  model.depth = s.depth;
  model.exposure = exposure;
  model.soft_samples = s.soft_samples;
  model.soft_radius = s.light_radius;
  model.own_shears = s.shear_samples == 0;
  model.shear_samples = model.own_shears ? kReferenceAutoShearSamples : s.shear_samples;

  // The clipping surface the scene renderer would use: left out, as every mesh marked as one (a
  // tool, not an object). What it clips is not modelled.
  const SceneMesh* clip = clip_mesh(scene, s.clip_surface);
  if (clip) model.clip_surface = clip->name;

  glm::dvec3 lo(1e300), hi(-1e300);
  for (const SceneMesh& m : scene.meshes) {
    lo = glm::min(lo, glm::dvec3(m.bounds_min));
    hi = glm::max(hi, glm::dvec3(m.bounds_max));
  }
  centre = scene.meshes.empty() ? glm::dvec3(0.0) : 0.5 * (lo + hi);
  const double diagonal = scene.meshes.empty() ? 1.0 : glm::length(hi - lo);
  eps = 1e-6 * std::max(diagonal, 1e-3);

  int face_number = 0;  // render_scene's numbering: specular faces of the drawn meshes in file order
  for (const SceneMesh& m : scene.meshes) {
    if (&m == clip || m.clip_surface) continue;
    MeshData md;
    md.mesh = &m;
    md.material = m.material >= 0 && static_cast<size_t>(m.material) < scene.materials.size()
                      ? &scene.materials[static_cast<size_t>(m.material)]
                      : nullptr;
    const SceneMaterial* sm = md.material;
    md.lit = lit_material(sm);
    if (sm && sm->base_color_texture >= 0 && static_cast<size_t>(sm->base_color_texture) < scene.textures.size() &&
        m.texcoords.size() == m.positions.size())
      md.texture = &scene.textures[static_cast<size_t>(sm->base_color_texture)];
    const glm::dmat4 world(m.world);
    for (const glm::vec3& p : m.positions) md.positions.push_back(glm::dvec3(world * glm::dvec4(glm::dvec3(p), 1.0)));
    if (m.normals.size() == m.positions.size()) {
      const glm::dmat3 nm = glm::transpose(glm::inverse(glm::dmat3(world)));
      for (const glm::vec3& n : m.normals) {
        const glm::dvec3 wn = nm * glm::dvec3(n);
        const double len = glm::length(wn);
        md.normals.push_back(glm::vec3(len > 0.0 ? wn / len : wn));
      }
    }
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
      const glm::dvec3 c = glm::cross(md.positions[m.indices[t + 1]] - md.positions[m.indices[t]],
                                      md.positions[m.indices[t + 2]] - md.positions[m.indices[t]]);
      const double len = glm::length(c);
      md.triangle_normal.push_back(len > 0.0 ? c / len : glm::dvec3(0.0));
    }
    md.face_of.assign(md.triangle_normal.size(), -1);
    // techniques/frame/scene_render.cpp's cull_of: refractive meshes are seen from inside.
    md.cull = !(sm && (sm->double_sided || sm->specular == SpecularKind::Refractive));
    md.blended = sm && sm->alpha_mode == AlphaMode::Blend;
    md.glass = !md.blended && sm && sm->specular == SpecularKind::Refractive;
    if (md.glass) {
      md.transmittance =
          std::clamp(static_cast<double>(sm->transmittance >= 0.0f ? sm->transmittance : sm->transmission), 0.0, 1.0);
      md.filter = glm::dvec3(sm->specular_tint);
    }
    if (md.blended) {
      md.filter = blend_filter(*sm);
      md.filter_faces = !m.faces.empty();
      const size_t mi = static_cast<size_t>(m.material);
      if (md.texture && mi < scene.filter_textures.size() && !scene.filter_textures[mi].texels.empty())
        md.filter_texture = &scene.filter_textures[mi];
    }
    const unsigned mesh_id = static_cast<unsigned>(meshes.size());
    if (sm && sm->is_specular() && !md.blended) {
      for (size_t k = 0; k < m.faces.size(); ++k) {
        FaceData f;
        f.face = specular_face_of(scene, m, k);
        f.id = static_cast<int>(faces.size());
        f.index = face_number++;
        f.mesh = mesh_id;
        for (uint32_t t : m.faces[k].triangles) {
          f.triangles.push_back(t);
          md.face_of[t] = f.id;
        }
        const bool translucent = f.face.fog_distance > 0.0 || f.face.shear > 0.0;
        f.fog = !translucent ? 0.0 : s.fog_max >= 0.0 ? s.fog_max : f.face.fog_distance;
        f.shear = f.face.shear * s.shear_scale;
        if (f.face.kind != SpecularFaceKind::Refractive) mirror_faces.push_back(static_cast<unsigned>(f.id));
        faces.push_back(std::move(f));
      }
    }
    model.triangles += m.triangle_count();
    meshes.push_back(std::move(md));
  }
  model.meshes = meshes.size();
  model.specular_faces = faces.size();

  // techniques/frame/scene_render.cpp's set_lights: light_source_of (scenes/conventions.hpp), in
  // world space. The first 8 lights; the rest are ignored, as the lighting unit's.
  for (const SceneLight& l : scene.lights) {
    if (static_cast<int>(lights.size()) == kMaxLights) {
      ++model.lights_ignored;
      continue;
    }
    LightData d;
    d.source = light_source_of(l);
    d.directional = l.type == LightType::Directional;
    d.position = d.directional ? glm::normalize(-glm::dvec3(l.direction)) : glm::dvec3(l.position);
    d.source.diffuse.a = d.source.specular.a = 1.0f;
    lights.push_back(d);
  }
  model.lights_used = static_cast<int>(lights.size());

  // The camera: the frame's projection and view, for this size.
  const CameraMatrices cam = scene_camera(scene, w, h);
  unproject = glm::inverse(glm::dmat4(cam.projection) * glm::dmat4(cam.view));

  build_embree();
}

void ReferenceTracer::Impl::build_embree() {
  // One build thread and the SSE2 kernels (as techniques/radiosity.cpp): the same hierarchy and
  // the same answer for a ray grazing an edge on every machine.
  device = rtcNewDevice("threads=1,isa=sse2");
  if (!device)
    throw Error("reference: Embree device: error " + std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))));
  if (!rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED))
    throw Error("reference: this Embree was built without filter functions (EMBREE_FILTER_FUNCTION)");
  rtc = rtcNewScene(device);
  rtcSetSceneFlags(rtc, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  for (size_t i = 0; i < meshes.size(); ++i) {
    const MeshData& md = meshes[i];
    const size_t nv = md.positions.size(), nt = md.mesh->indices.size() / 3;
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), std::max<size_t>(nv, 1)));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), std::max<size_t>(nt, 1)));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      embree_failed("geometry buffers");
    }
    for (size_t v = 0; v < nv; ++v)
      for (int c = 0; c < 3; ++c) vb[3 * v + static_cast<size_t>(c)] = static_cast<float>(md.positions[v][c]);
    if (nv == 0) vb[0] = vb[1] = vb[2] = 0.0f;
    for (size_t k = 0; k < 3 * nt; ++k) ib[k] = md.mesh->indices[k];
    if (nt == 0) ib[0] = ib[1] = ib[2] = 0;  // a degenerate triangle: never hit
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(rtc, geom, static_cast<unsigned>(i));  // geometry ID = index into meshes
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(rtc);
  if (rtcGetDeviceError(device) != RTC_ERROR_NONE) embree_failed("scene build");
}

glm::dvec3 ReferenceTracer::Impl::local(const SurfacePoint& sp, const glm::dvec3& origin, const glm::dvec3& dir,
                                        const PathState& st, Rng& rng, ReferenceRayCounts& counts,
                                        double* alpha) const {
  const MeshData& md = *sp.md;
  const glm::dvec3 nf = sp.facing_n();  // the shading normal on the side the ray comes from
  PathState gathered = st;
  gathered.gather = true;
  if (gathered.fog.on) gathered.fog.travel += sp.t;

  // The ambient term: the constant global ambient, or a diffuse ray's light (the cosine-weighted
  // estimate of the irradiance over pi: the lighting unit's ambient term m.ambient x it is then
  // rho x the incoming radiance, the Lambertian reflection of it).
  glm::dvec3 ambient_light(static_cast<double>(ambient));
  if (model.bounces > 0) {
    ambient_light = glm::dvec3(0.0);
    if (st.bounces > 0) {
      const glm::dvec3 w = sp.facing_ng();
      glm::dvec3 t, b;
      basis(w, t, b);
      const double u1 = rng.next(), u2 = rng.next();
      const double r = std::sqrt(u1), phi = 2.0 * kPi * u2;
      const glm::dvec3 d = glm::normalize(r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(1.0 - u1) * w);
      PathState child = gathered;
      --child.bounces;
      child.weight *= largest(glm::dvec3(md.lit.ambient));  // the ambient term's rho
      ++counts.indirect;
      ambient_light = trace({sp.p, d, eps, 1e30}, sp.self(), child, rng, counts);
    }
  }

  // Glossy reflection (reference.glossy): one direction from Ward's lobe about the shading
  // normal (h with tan^2 delta = -alpha^2 ln u, the half vector's density
  // exp(-tan^2 delta / alpha^2) / (pi alpha^2 cos^3 delta), over 4 (v.h) for l), weighted by
  // f_ward (n.l) / pdf; rho_s is the material's specular colour, as the Ward model reads it.
  glm::dvec3 glossy(0.0);
  const glm::dvec3 rho_s(md.lit.specular);
  if (model.glossy && sp.face < 0 && may_follow(st) && (rho_s.x > 0.0 || rho_s.y > 0.0 || rho_s.z > 0.0)) {
    const double a = std::clamp(static_cast<double>(md.lit.roughness), static_cast<double>(kMinWardAlpha),
                                static_cast<double>(kMaxWardAlpha));
    const glm::dvec3 v = -dir;
    glm::dvec3 t, b;
    basis(nf, t, b);
    const double u1 = rng.next(), u2 = rng.next();
    const double tan2 = -a * a * std::log(1.0 - u1);
    const double cos_h = 1.0 / std::sqrt(1.0 + tan2), sin_h = std::sqrt(tan2) * cos_h, phi = 2.0 * kPi * u2;
    const glm::dvec3 hv = sin_h * std::cos(phi) * t + sin_h * std::sin(phi) * b + cos_h * nf;
    const double vh = glm::dot(v, hv);
    if (vh > 0.0) {
      const glm::dvec3 l = glm::normalize(2.0 * vh * hv - v);
      const double nl = glm::dot(nf, l), nv = glm::dot(nf, v);
      if (nl > 0.0 && nv > 0.0) {
        const double pdf_h = std::exp(-tan2 / (a * a)) / (kPi * a * a * cos_h * cos_h * cos_h);
        const double pdf_l = pdf_h / (4.0 * vh);
        const double weight = ward_brdf(nf, l, v, a) * nl / pdf_l;
        if (weight > 0.0 && std::isfinite(weight) && follows(st, weight * largest(rho_s), &counts)) {
          PathState child = gathered;
          ++child.level;
          child.weight *= weight * largest(rho_s);
          counts.deepest = std::max(counts.deepest, child.level);
          ++counts.glossy;
          glossy = weight * rho_s * trace({sp.p, l, eps, 1e30}, sp.self(), child, rng, counts);
        }
      }
    }
  }

  // The lights, each with its colour times the fraction of it that reaches the point, and each
  // light's image in every mirror and partially specular face (its virtual light).
  std::vector<LightSource> sources;
  std::vector<glm::dvec3> samples;
  for (const LightData& l : lights) {
    light_samples(l, rng, samples);
    const double inv_n = 1.0 / static_cast<double>(samples.size());
    const glm::dvec3 to = l.directional ? l.position : l.position - sp.p;
    if (glm::dot(nf, to) > 0.0) {  // a light behind the surface adds nothing (N.L <= 0)
      glm::dvec3 vis(0.0);
      for (const glm::dvec3& s : samples) vis += transmission(sp.p, sp.self(), s, l.directional, counts);
      vis *= inv_n;
      if (vis != glm::dvec3(0.0)) {
        LightSource src = l.source;
        if (!l.directional) src.position = glm::vec4(glm::vec3(l.position - origin), 1.0f);
        const glm::vec4 k(glm::vec3(vis) * kUnclampScale, 1.0f);
        src.diffuse *= k;
        src.specular *= k;
        sources.push_back(src);
      }
    }
    for (unsigned fi : mirror_faces) {
      const FaceData& f = faces[fi];
      const double w = std::clamp(f.face.weight, 0.0, 1.0);
      if (!(w > 0.0) || sp.face == f.id) continue;
      const glm::dvec4& plane = f.face.plane;
      const glm::dvec3 n(plane);
      if (!(plane_distance(plane, sp.p) > 0.0)) continue;
      glm::dvec3 virt;
      if (l.directional) {
        if (!(glm::dot(n, l.position) > 0.0)) continue;
        virt = reflect(l.position, n);
        if (!(glm::dot(nf, virt) > 0.0)) continue;
      } else {
        const double dl = plane_distance(plane, l.position);
        if (!(dl > 0.0)) continue;
        virt = l.position - 2.0 * dl * n;
        if (!(glm::dot(nf, virt - sp.p) > 0.0)) continue;
      }
      glm::dvec3 vis(0.0);
      for (const glm::dvec3& s : samples) vis += mirror_transmission(sp, f, s, l.directional, counts);
      vis *= inv_n * w;
      if (vis == glm::dvec3(0.0)) continue;
      LightSource src = l.source;
      src.position = l.directional ? glm::vec4(glm::vec3(virt), 0.0f) : glm::vec4(glm::vec3(virt - origin), 1.0f);
      if (src.spot_cutoff != 180.0f) src.spot_direction = glm::vec3(reflect(glm::dvec3(src.spot_direction), n));
      const glm::vec4 k(glm::vec3(vis) * kUnclampScale, 1.0f);
      src.diffuse *= k;
      src.specular *= k;
      sources.push_back(src);
    }
  }

  // The lighting unit's equation, eight lights at a time, on inputs scaled by 2^-8 (the sum is
  // then unclamped below 256; see kUnclampScale): emission (with the glossy light) and the
  // ambient in the first evaluation only.
  LightingState s;
  s.enabled = true;
  s.two_sided = true;  // the scene renderer's light_model_two_sided(true)
  s.local_viewer = true;
  s.specular_model = lighting_model;
  Material m = md.lit;
  m.emission = glm::vec4(glm::vec3(m.emission) * kUnclampScale + glm::vec3(glossy) * kUnclampScale, 1.0f);
  s.global_ambient = glm::vec4(glm::vec3(ambient_light) * kUnclampScale, 1.0f);
  const glm::vec3 eye_pos(sp.p - origin);
  const glm::vec3 normal(sp.n);
  glm::dvec3 sum(0.0);
  float lit_alpha = 1.0f;
  for (size_t first = 0; first == 0 || first < sources.size(); first += kMaxLights) {
    for (size_t k = 0; k < static_cast<size_t>(kMaxLights); ++k)
      s.lights[k] = first + k < sources.size() ? sources[first + k] : LightSource{};
    if (first > 0) {
      m.emission = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
      s.global_ambient = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    }
    s.front = s.back = m;
    const glm::vec4 c = light_vertex(s, eye_pos, normal, sp.back);
    sum += glm::dvec3(glm::vec3(c)) * 256.0;
    lit_alpha = c.a;
  }
  // The lighting unit clamps, then the texture MODULATEs (GL's order).
  glm::dvec3 c = st.gather ? sum : clamp01(sum);
  const std::array<float, 4> tx = texel(sp);
  c *= glm::dvec3(tx[0], tx[1], tx[2]);
  if (alpha) *alpha = static_cast<double>(lit_alpha) * static_cast<double>(tx[3]);
  return c;
}

glm::dvec3 ReferenceTracer::Impl::trace(ReferenceRay ray, Exclude ex, const PathState& st, Rng& rng,
                                        ReferenceRayCounts& counts) const {
  // Blended surfaces in front of the first opaque one, nearest first, lit where they are met;
  // then composited over it back to front (SRC_ALPHA, ONE_MINUS_SRC_ALPHA, exactly sorted).
  std::array<glm::dvec4, kMaxLayers> layers;
  int n = 0;
  glm::dvec3 c = st.fog.on ? st.fog.color : kBackgroundRgb;  // behind translucent glass the background is fogged away
  for (int guard = 0; guard < 4 * kMaxLayers; ++guard) {
    const Hit h = intersect(ray, ex, true);
    if (!h.hit) break;
    const SurfacePoint sp = surface(h, ray);
    if (sp.md->blended) {
      if (n < kMaxLayers) {
        double a = 1.0;
        const glm::dvec3 lc = st.fog.apply(local(sp, ray.origin, ray.direction, st, rng, counts, &a), h.t);
        layers[static_cast<size_t>(n++)] = glm::dvec4(lc, a);
      }
      ray.tmin = h.t + eps;
      ex = sp.self();
      if (!(ray.tmax > ray.tmin)) break;
      continue;
    }
    c = shade(sp, ray, st, rng, counts);
    break;
  }
  for (int i = n - 1; i >= 0; --i) {
    const glm::dvec4& l = layers[static_cast<size_t>(i)];
    c = l.w * glm::dvec3(l) + (1.0 - l.w) * c;
  }
  return c;
}

glm::dvec3 ReferenceTracer::Impl::shade(const SurfacePoint& sp, const ReferenceRay& ray, const PathState& st, Rng& rng,
                                        ReferenceRayCounts& counts) const {
  const glm::dvec3 lc = st.fog.apply(local(sp, ray.origin, ray.direction, st, rng, counts, nullptr), sp.t);
  if (sp.face < 0) return lc;
  const FaceData& f = faces[static_cast<size_t>(sp.face)];
  const SpecularStep step = specular_step(f.face, ray.direction);
  if (step.event == ReferenceEvent::Surface) return lc;  // a mirror's back
  const double w = std::clamp(f.face.weight, 0.0, 1.0);
  // Past the reference's limits a specular face shows its own look, as the deepest level draws it.
  if (!follows(st, largest(w * glm::dvec3(f.face.tint)), &counts)) return lc;
  PathState child = st;
  ++child.level;
  child.weight *= largest(w * glm::dvec3(f.face.tint));
  counts.deepest = std::max(counts.deepest, child.level);
  if (child.fog.on) child.fog.travel += sp.t;
  ReferenceRay r{sp.p, step.direction, eps, 1e30};
  glm::dvec3 image(0.0);
  bool sampled = false;  // the image is the sheared rays' average
  if (step.event == ReferenceEvent::Refraction) {
    // Section 3.4's translucency: fog from the first translucent face on the path over the
    // distance travelled beyond it; the shear as refracted rays jittered like the multipass's
    // sheared images, P -> P + j L(P), i.e. the direction d - j (n.d), averaged.
    if (f.fog > 0.0 && !st.fog.on) {
      child.fog.on = true;
      child.fog.end = f.fog;
      child.fog.color = glm::dvec3(f.face.fog_color);
      child.fog.travel = 0.0;
    }
    if (f.shear > 0.0 && model.shear_samples > 1 && !st.sheared) {
      // reference.shear_samples=auto: jitters uniform over the multipass's square, stratified and
      // drawn afresh per camera sample (their average converges with the samples per pixel); N:
      // the multipass's own N jitters.
      child.sheared = true;
      const glm::dvec3 n(f.face.plane);
      const std::vector<glm::dvec2> own =
          model.own_shears ? stratified_square(model.shear_samples, rng) : std::vector<glm::dvec2>{};
      for (int k = 0; k < model.shear_samples; ++k) {
        const glm::dvec3 j = model.own_shears ? shear_offset(f.face.plane, f.shear, 2.0 * own[static_cast<size_t>(k)].x,
                                                             2.0 * own[static_cast<size_t>(k)].y)
                                              : shear_jitter(f.face.plane, f.shear, settings.seed, f.index, k);
        r.direction = glm::normalize(step.direction - j * glm::dot(n, step.direction));
        ++counts.specular;
        image += trace(r, sp.self(), child, rng, counts);
      }
      image /= static_cast<double>(model.shear_samples);
      sampled = true;
    }
  }
  if (!sampled) {
    ++counts.specular;
    image = trace(r, sp.self(), child, rng, counts);
  }
  const glm::dvec3 through = w * f.face.tint * image + (1.0 - w) * lc;  // the multipass's tinted blend (figure 3.12)
  // A thin wall's own reflection over that (SpecularFace::reflectance): k R + (1 - k) through, as
  // the multipass's return through the blend function.
  const double rr = std::clamp(f.face.reflectance, 0.0, 1.0);
  if (step.event != ReferenceEvent::Refraction || !(rr > 0.0) || !settings.fresnel) return through;
  const glm::dvec3 k = rr * glm::clamp(f.face.reflection_tint, 0.0, 1.0);
  if (!follows(st, largest(k), &counts)) return through;
  PathState mirror = st;
  ++mirror.level;
  mirror.weight *= largest(k);
  if (mirror.fog.on) mirror.fog.travel += sp.t;
  counts.deepest = std::max(counts.deepest, mirror.level);
  ++counts.specular;
  const glm::dvec3 reflected =
      trace({sp.p, reflect(ray.direction, glm::dvec3(f.face.plane)), eps, 1e30}, sp.self(), mirror, rng, counts);
  return k * reflected + (1.0 - k) * through;
}

// ---- the public face ---------------------------------------------------------------------------

ReferenceTracer::ReferenceTracer(const Scene& scene, const RenderSettings& settings, int width, int height)
    : impl_(std::make_unique<Impl>()) {
  impl_->build(scene, settings, width, height);
}

ReferenceTracer::~ReferenceTracer() = default;

const ReferenceModel& ReferenceTracer::model() const { return impl_->model; }

ReferenceRay ReferenceTracer::camera_ray(double x, double y) const {
  const double nx = 2.0 * x / impl_->width - 1.0, ny = 2.0 * y / impl_->height - 1.0;
  glm::dvec4 a = impl_->unproject * glm::dvec4(nx, ny, -1.0, 1.0);
  glm::dvec4 b = impl_->unproject * glm::dvec4(nx, ny, 1.0, 1.0);
  const glm::dvec3 pa = glm::dvec3(a) / a.w, pb = glm::dvec3(b) / b.w;
  ReferenceRay r;
  r.origin = pa;
  const double len = glm::length(pb - pa);
  r.direction = (pb - pa) / len;
  r.tmin = 0.0;
  r.tmax = len;
  return r;
}

glm::dvec3 ReferenceTracer::radiance(const ReferenceRay& ray, uint64_t key, ReferenceRayCounts* counts) const {
  ReferenceRayCounts local;
  ReferenceRayCounts& c = counts ? *counts : local;
  Rng rng{mix(key)};
  PathState st;
  st.bounces = impl_->model.bounces;
  ++c.camera;
  return clamp01(impl_->trace(ray, Exclude{}, st, rng, c));
}

std::vector<ReferencePathVertex> ReferenceTracer::specular_path(const ReferenceRay& ray) const {
  const Impl& im = *impl_;
  std::vector<ReferencePathVertex> out;
  ReferenceRay r = ray;
  Exclude ex;
  PathState st;  // its level and weight
  for (int guard = 0; guard < kMaxReferenceDepth + 4 * kMaxLayers + 1; ++guard) {
    const Hit h = im.intersect(r, ex, true);
    ReferencePathVertex v;
    if (!h.hit) {
      v.direction = r.direction;
      out.push_back(v);
      break;
    }
    const SurfacePoint sp = im.surface(h, r);
    if (sp.md->blended) {
      r.tmin = h.t + im.eps;
      ex = sp.self();
      continue;
    }
    v.position = sp.p;
    v.mesh = sp.md->mesh->name;
    v.event = ReferenceEvent::Surface;
    v.direction = r.direction;
    if (sp.face >= 0) {
      const SpecularFace& f = im.faces[static_cast<size_t>(sp.face)].face;
      const SpecularStep step = specular_step(f, r.direction);
      const double w = largest(std::clamp(f.weight, 0.0, 1.0) * glm::dvec3(f.tint));
      if (step.event != ReferenceEvent::Surface && im.follows(st, w, nullptr)) {
        v.event = step.event;
        v.direction = step.direction;
        ++st.level;
        st.weight *= w;
      }
    }
    out.push_back(v);
    if (v.event == ReferenceEvent::Surface) break;
    r = ReferenceRay{sp.p, v.direction, im.eps, 1e30};
    ex = sp.self();
  }
  return out;
}

void validate(const ReferenceOptions& opt) {
  auto range = [](const char* field, int v, int lo, int hi) {
    if (v < lo || v > hi)
      throw Error(std::string("reference: ") + field + " = " + std::to_string(v) + " is outside " + std::to_string(lo) +
                  ".." + std::to_string(hi));
  };
  range("width", opt.width, 1, HardwareConfig::kMaxDimension);
  range("height", opt.height, 1, HardwareConfig::kMaxDimension);
  range("spp", opt.spp, 1, kMaxReferenceSpp);
  range("threads", opt.threads, 0, 1024);
  range("tile", opt.tile, 1, 256);
}

ReferenceResult ReferenceTracer::render(const ReferenceOptions& opt) const {
  validate(opt);
  const Impl& im = *impl_;
  if (opt.width != im.width || opt.height != im.height)
    throw Error("reference: render at " + std::to_string(opt.width) + "x" + std::to_string(opt.height) +
                " with a tracer built for " + std::to_string(im.width) + "x" + std::to_string(im.height));
  const auto t0 = std::chrono::steady_clock::now();
  ReferenceResult res;
  res.model = im.model;
  res.image.width = opt.width;
  res.image.height = opt.height;
  res.image.format = ColorFormat::RGBA32F;
  res.image.rgba32f.assign(static_cast<size_t>(opt.width) * static_cast<size_t>(opt.height) * 4, 0.0f);
  const int tiles_x = (opt.width + opt.tile - 1) / opt.tile, tiles_y = (opt.height + opt.tile - 1) / opt.tile;
  const int total = tiles_x * tiles_y;
  int threads = opt.threads > 0 ? opt.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, total);
  res.threads = threads;
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::mutex progress_mutex;
  int done = 0;
  std::exception_ptr error;
  std::vector<ReferenceRayCounts> counts(static_cast<size_t>(threads));
  const uint64_t seed = im.settings.seed;
  auto work = [&](int worker) {
    ReferenceRayCounts& c = counts[static_cast<size_t>(worker)];
    try {
      for (;;) {
        const int k = next++;
        if (k >= total || failed) break;
        const int x0 = (k % tiles_x) * opt.tile, y0 = (k / tiles_x) * opt.tile;
        const int x1 = std::min(x0 + opt.tile, opt.width), y1 = std::min(y0 + opt.tile, opt.height);
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x) {
            // The pixel's key: the seed and the pixel; its samples' keys follow from it.
            const uint64_t pixel_key = mix(seed ^ mix(static_cast<uint64_t>(y) * static_cast<uint64_t>(opt.width) +
                                                      static_cast<uint64_t>(x))) ^
                                       (opt.stream ? mix(opt.stream ^ 0x5851F42D4C957F2Dull) : 0);
            const std::vector<glm::dvec2> offsets = opt.spp == 1
                                                        ? std::vector<glm::dvec2>{glm::dvec2(0.0)}
                                                        : sample_pattern(SamplePattern::Stratified, opt.spp, pixel_key);
            glm::dvec3 sum(0.0);
            for (size_t s = 0; s < offsets.size(); ++s) {
              const ReferenceRay ray = camera_ray(x + 0.5 + offsets[s].x, y + 0.5 + offsets[s].y);
              sum += radiance(ray, pixel_key ^ mix(s + 1), &c);
            }
            const glm::dvec3 col = clamp01(sum / static_cast<double>(offsets.size()));
            const size_t pixel = static_cast<size_t>(y) * static_cast<size_t>(opt.width) + static_cast<size_t>(x);
            float* out = &res.image.rgba32f[pixel * 4];
            out[0] = static_cast<float>(col.r);
            out[1] = static_cast<float>(col.g);
            out[2] = static_cast<float>(col.b);
            out[3] = 1.0f;
          }
        if (opt.progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          opt.progress(++done, total);
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> helpers;
  for (int t = 1; t < threads; ++t) helpers.emplace_back(work, t);
  work(0);
  for (std::thread& t : helpers) t.join();
  if (error) std::rethrow_exception(error);
  for (const ReferenceRayCounts& c : counts) res.rays.add(c);
  res.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

ReferenceResult render_reference(const Scene& scene, const RenderSettings& settings, const ReferenceOptions& opt) {
  validate(opt);
  const auto t0 = std::chrono::steady_clock::now();
  const ReferenceTracer tracer(scene, settings, opt.width, opt.height);
  ReferenceResult r = tracer.render(opt);
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace onyx
