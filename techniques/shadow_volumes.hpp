// Shadow volumes (chapter 4.1) and the light accumulation of section 6.1.1, against the Context
// API only.
//
// Volumes (build_shadow_volume). Per caster and light:
// - A closed manifold caster (every edge shared by two triangles in opposite directions) casts
//   its silhouette: the edges between a triangle facing the light and one facing away (the
//   inner-product test of section 4.1.1), each extruded away from the light into a side quad.
// - A mesh that is not a closed manifold, or one with a triangle edge-on to the light (where the
//   inner-product test fails), falls back to a volume from every triangle: each triangle's prism.
//   This is correct but costlier. A triangle facing away from the light is turned round, since an
//   open mesh shadows from both sides.
// - Winding: every face of a volume is wound counter-clockwise seen from outside, so a ray
//   entering the volume crosses a front face.
// - Caps: the light cap (the caster's light-facing triangles) and the dark cap (its other
//   triangles, extruded) close the volume for z-fail and for the capped method's second
//   rendering.
// - Extrusion: every extruded vertex is `extrusion` beyond its original along the ray from the
//   light (a directional light: along its direction). It must reach past every receiver, and for
//   z-pass stay inside the far plane; z-fail needs its far end inside the view volume too, so the
//   scene renderer gives z-fail an infinite far plane.
//
// Counting (the plus-minus method of [BB84]):
// - Stencil: the stencil holds SHAD_ZERO, three quarters of its range (section 5.2), where
//   nothing is counted; the area below SHAD_MIN (half the range) is left to the specular
//   recursion. Colour and Z writes are off while counting.
// - zpass: front faces INCR and back faces DECR where the depth test passes.
// - zfail (Carmack's reverse): back faces INCR and front faces DECR where it fails, with both
//   caps.
// - capped: the dissertation's method. It counts like zpass. Where the camera is inside a
//   caster's volume (section 4.1.2's test: the light-to-eye segment against the caster's
//   bounding box, then against its triangles, a hit between the light and the eye), it draws
//   that volume a second time with the silhouette's near vertices moved to the light, Z off and
//   the increments reversed. This pyramid is closed by the dark cap here: the dissertation's
//   pyramid was open at its base, so a ray leaving through the base was not counted.
// - The pyramid with Z off counts +1 exactly where the near plane lies inside it: the image-space
//   cap of section 4.1.2.
// - Two-sided stencil: the named extension (section 9.3.1) counts both facings in one pass
//   instead of two, and the passes saved are counted.
//
// Inside a specular image (a level below the first) count with z-fail: the level's clip plane
// cuts the volumes at the specular face, so z-pass counts from the face (wrong wherever the face
// itself is in shadow), while z-fail counts behind the receiver, which the clip plane never cuts.
// z-fail needs the far ends: give the frame an infinite far plane.
//
// Lighting (6.1.1): an ambient-only pass with normal Z, then per light: the stencil set to
// SHAD_ZERO, the volumes counted, and the light added with depth EQUAL where the stencil is still
// SHAD_ZERO (lit).
//
// Budget: the counts are modular in the bits below SHAD_MIN's (INCR_WRAP / DECR_WRAP under a
// write mask that keeps SHAD_MIN's bit, the mark of the counting area), so the order of the faces
// cannot saturate a count (a saturating count lost shadows behind floors of many prisms); the net
// count at a pixel must stay within [SHAD_MIN, max] of SHAD_ZERO: render_shadowed refuses, before
// drawing, a scene whose shadow complexity exceeds either headroom. The complexity is the sum
// over casters of how many of its volumes a ray can be inside at once, sampled from the light
// through every triangle's centre.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "pipeline/api.hpp"

namespace onyx {

enum class ShadowMethod : uint8_t { Capped, ZPass, ZFail };
inline constexpr EnumName<ShadowMethod> kShadowMethodNames[]{
    {ShadowMethod::Capped, "capped"}, {ShadowMethod::ZPass, "zpass"}, {ShadowMethod::ZFail, "zfail"}};
constexpr EnumNames<ShadowMethod> enum_names(ShadowMethod) { return {kShadowMethodNames}; }

// How a jittered light's volumes follow it (soft shadows, section 6.1.2: "Jittered Light Shadow
// Volumes" and "Jitter Approximation Shadow Volumes"):
// - Exact: rebuilt from the jittered light (silhouette and extrusion).
// - Approx: the volume of the light's centre, with every extruded (far) vertex moved by
//   -C j, j the light's jitter and C one constant per caster: the extrusion over the distance
//   from the light's centre to the caster's centroid (the dissertation's constant multiplier,
//   "the jitter size as compared to the distances involved is relatively minute").
// - ApproxRatio: the dissertation's exact variant: each far vertex with its own ratio b2 / b1 (its
//   extrusion over its caster vertex's distance from the light), for the jitter's part across the
//   ray through the vertex (the part along the ray does not move a vertex extruded by a fixed
//   length): the far vertex's movement to first order. Both approximations keep the centre's
//   silhouette and caps; that, and the first order, is their error.
enum class SoftShadowJitter : uint8_t { Exact, Approx, ApproxRatio };
inline constexpr EnumName<SoftShadowJitter> kSoftShadowJitterNames[]{{SoftShadowJitter::Exact, "exact"},
                                                                     {SoftShadowJitter::Approx, "approx"},
                                                                     {SoftShadowJitter::ApproxRatio, "approx-ratio"}};
constexpr EnumNames<SoftShadowJitter> enum_names(SoftShadowJitter) { return {kSoftShadowJitterNames}; }

struct ShadowCaster {
  std::string name;
  std::vector<glm::dvec3> positions;  // world space
  std::vector<uint32_t> indices;      // triangles
  // Edges between welded vertices: the two vertex indices (into positions) and the triangles
  // using the edge (ascending). Empty: no adjacency, every face casts.
  std::vector<std::array<uint32_t, 2>> edges;
  std::vector<std::vector<uint32_t>> edge_triangles;
  bool closed_manifold = false;
  uint64_t version = 0;  // bumped by the owner when the caster moves (the cache's update flag)
  // Drawn into the depth buffer (an opaque mesh). A caster that is not (a blended pane casting a
  // filtered shadow) does not hide what lies behind it, so a view ray can leave its volume through
  // the near cap: z-pass counts its near cap too.
  bool in_depth = true;
};

// A caster from a world-space triangle list: vertices at bit-identical positions welded, the
// edges and the triangles using each, and the closed-manifold test (every edge used by two
// triangles in opposite directions), as scenes/scene.hpp builds them for a SceneMesh.
ShadowCaster make_shadow_caster(std::string name, std::vector<glm::dvec3> positions, std::vector<uint32_t> indices);

struct ShadowVolume {
  std::vector<glm::vec3> sides;  // triangles, three vertices each
  // The near cap: a closed caster's dark-side triangles turned towards the light (the volume is
  // what lies behind the dark side), an every-face prism's triangle itself. z-fail draws it.
  std::vector<glm::vec3> near_cap;
  std::vector<glm::vec3> dark_cap;
  std::vector<glm::vec3> pyramid;  // the sides with their near vertices at the light, and the dark cap
  bool every_face = false;
  size_t silhouette_edges = 0;
  size_t prisms_skipped = 0;  // every-face prisms with no receiver behind their triangle
  int complexity = 0;         // volumes of this caster a ray can be inside at once (sampled)
  // Per vertex of sides, dark_cap and pyramid: the caster vertex it was extruded from (the vertex
  // itself when it lies on the caster; the light for the pyramid's apex). The jitter
  // approximations move the extruded vertices by it (jitter_shadow_volume).
  std::vector<glm::vec3> sides_origin, dark_cap_origin, pyramid_origin;
};

// light: (position, 1) for a point or spot light, (direction towards the light, 0) for a
// directional light.
// receivers: world bounding boxes (min, max) of everything that can be shadowed; when given, an
// every-face prism is left out if no receiver corner lies behind its triangle's plane (seen from
// the light): such a prism holds nothing (a floor or a wall facing the light inside a room).
struct Bounds {
  glm::dvec3 min{0.0}, max{0.0};
};
ShadowVolume build_shadow_volume(const ShadowCaster& caster, const glm::dvec4& light, double extrusion,
                                 const std::vector<Bounds>* receivers = nullptr);

// The capped method's test: is `eye` inside the caster's shadow from `light`?
bool eye_in_shadow(const ShadowCaster& caster, const glm::dvec4& light, const glm::dvec3& eye);

// A stored volume moved by a specular transform (section 4.2's reclassification): the volume of
// the caster mirrored, from the light mirrored, without rebuilding it. A mirroring transform
// (det < 0) has its triangles rewound so that they stay outward.
ShadowVolume transform_shadow_volume(const ShadowVolume& v, const glm::dmat4& m);

// A stored volume of a point light at `centre` moved for the light at centre + jitter by the
// approximation `mode` (Approx or ApproxRatio; see SoftShadowJitter), with `constant` Approx's C.
// Caster vertices stay; extruded vertices move by -C jitter (Approx) or by -(|far - origin| /
// |origin - centre|) times the jitter's part across the ray (ApproxRatio); the pyramid's apex moves
// with the light. Exact throws (it rebuilds).
ShadowVolume jitter_shadow_volume(const ShadowVolume& v, const glm::dvec3& centre, const glm::dvec3& jitter,
                                  SoftShadowJitter mode, double constant);
// Approx's constant for a caster: extrusion / |centroid of the caster's vertices - centre|.
double jitter_constant(const ShadowCaster& c, const glm::dvec3& centre, double extrusion);

// Light from a specular face (section 4.3, Virtual Position Recursion, a single bounce): the
// source light mirrored by the face, its light volume (the region the reflected light reaches:
// the face's outline extruded away from the virtual light, closed by the face and a far cap), the
// face's weight (its reflectance), and the casters that shadow it: those with a vertex in front of
// the face, both from the virtual light (after the bounce) and reclassified by the face's
// transform (before it).
// One set of shadows of a virtual light: the casters' volumes from `position` (the source light
// itself: its stored volumes), moved by `transform` (the specular transforms after that point of
// the path: the reclassification of section 4.2).
struct LightStage {
  glm::dvec4 position{0.0};
  glm::dmat4 transform{1.0};
  bool source = false;          // position is the source light's: reuse its volumes
  std::vector<size_t> casters;  // indices into ShadowScene::casters
  // Casters that lie partly behind the face, cut to its front (clip_caster): only that part is on
  // the light's path (a wall the mirror hangs on would otherwise shadow the whole reflected light,
  // from the virtual light behind it). Their volumes are built for the stage, from `position`.
  std::vector<ShadowCaster> clipped;
};

// The part of a caster strictly in front of the plane (each triangle clipped, the pieces fanned),
// welded like make_shadow_caster; empty when nothing is in front.
ShadowCaster clip_caster(const ShadowCaster& c, const glm::dvec4& plane);

struct VirtualLight {
  int source = 0;  // index into ShadowScene::lights
  std::string name;
  glm::dvec4 position{0.0};   // world (the light mirrored along its path)
  glm::dmat4 transform{1.0};  // the path's transform (M_r; M_g M_f for two bounces)
  double weight = 1.0;        // the light's colour is scaled by it
  // And by this per channel: a light through a coloured transmitter (glass_light's filter colour).
  glm::dvec3 color{1.0};
  bool active = false;  // the light reaches the face's front side
  // The light volumes whose intersection the light reaches (the clip levels: one per face of the
  // path, or only the last); each counted one down.
  std::vector<std::vector<glm::vec3>> light_volumes;
  std::vector<LightStage> stages;
  // The faces of the path (planes and outlines), for longer paths.
  std::vector<glm::dvec4> planes;
  std::vector<std::vector<glm::dvec3>> outlines;
  // Light through a transparent face (glass_light): the face's texture, projected from the light,
  // filters it.
  bool through = false;
  const Texture* filter = nullptr;
  glm::dvec4 filter_planes[4]{};  // world texgen planes for (s, t, r, q): the projection from the light
  // The casters whose faces it passes through, left out of its stages (glass_light's own caster;
  // every face's of a light through several, overlapping_lights).
  std::vector<size_t> own_casters;
};
VirtualLight mirror_light(const std::vector<ShadowCaster>& casters, size_t source, const glm::dvec4& light,
                          const glm::dvec4& plane, const std::vector<glm::dvec3>& outline, double weight,
                          double extrusion, std::string name);
// The second bounce (section 4.3's multiple bounces): the light of `first` (a mirror_light)
// reflected again by the face (plane, outline, weight). clip_levels 2: its light volume is the
// intersection of the pyramid through this face with the first face's, mirrored (the light that
// reached this face through the first); 1: this face's alone (too much light where the first face
// did not send any). Shadows: after the second bounce from the new virtual light, between the
// faces from the first one (moved by this face's transform), and before the first face from the
// source (moved by both).
VirtualLight second_bounce(const std::vector<ShadowCaster>& casters, const VirtualLight& first, const glm::dvec4& plane,
                           const std::vector<glm::dvec3>& outline, double weight, int clip_levels, double extrusion,
                           std::string name);

// A mirror's light through a filtering pane (figure 4.14's light volumes on section 4.3's reflected
// light): for `mirror` (a mirror_light) and each of `panes` (glass_lights of the same source, the
// pane wholly in front of the mirror), the path that crosses the pane after the bounce (its light
// volume from the virtual light) and the path that crosses it before (its light volume from the
// source, reflected by the mirror), where that volume overlaps the mirror's. Each is the mirror's
// light with the pane's volume as one more clip level, times the pane's colour (its texture by its
// mean colour) and weight, its stage on that side of the bounce without the pane's caster. A path
// that crosses the pane on both sides, or two panes, gets no light (the mirror light keeps the
// panes as casters of both stages).
std::vector<VirtualLight> mirror_through_panes(const VirtualLight& mirror,
                                               const std::vector<const VirtualLight*>& panes,
                                               const std::vector<ShadowCaster>& casters, double extrusion);

// Light through a transparent face (section 4.3's light volumes for refraction, figure 4.14's
// filtering): the light volume behind the face from the light itself (a thin slab displaces the
// light by its thickness times 1 - 1/n, millimetres: the light is taken unrefracted), the light's
// colour times the face's transmittance and its filter colour (per channel: a tinted glass's tint,
// a blended pane's (1 - alpha) + alpha x base colour), shadowed by every caster but the face's own
// (`own_caster`), and filtered by `filter` (the face's texture, or nullptr) projected from the
// light through the face, whose outline corners 0, 1 and 3 carry the texture coordinates uv.
VirtualLight glass_light(size_t casters, size_t own_caster, size_t source, const glm::dvec4& light,
                         const glm::dvec4& plane, const std::vector<glm::dvec3>& outline,
                         const std::vector<glm::dvec2>& uv, double transmittance, const glm::dvec3& color,
                         const Texture* filter, double extrusion, std::string name);

// Light through several transmitting faces at once (figure 4.14's light volumes, where they
// overlap): where the light passes faces A and B of two meshes, each one's light volume is
// shadowed by the other's caster, so neither gives the light back there. The path through both is
// a light of two events, as section 4.3's multiple bounces are: its light volume the intersection
// of both faces' (each counted one down, as light_volumes.clip_levels=2 intersects a second
// bounce's), its weight and colour the products of theirs, shadowed by every caster but the
// faces' own.
// - The sets: for each source light, every set of 2 .. max_faces of `through`'s active
//   glass_lights of different casters whose light volumes overlap (their outlines, projected from
//   the light, intersect) gives one such light.
// - Left out: a set whose overlap some other face's caster shadows wholly (the overlap inside
//   that face's outline, and one of the set's faces wholly behind its plane).
// - The bound: sets smallest first, at most kMaxOverlapLights per source light (and a frontier of
//   four times that). A region behind more faces than the sets taken stays dark.
// - Filters: the first textured face's projected texture; any further textured face's texture by
//   its mean colour (one texture unit).
inline constexpr size_t kMaxOverlapLights = 256;
std::vector<VirtualLight> overlapping_lights(const std::vector<VirtualLight>& through, size_t casters, int max_faces);

struct ShadowLight {
  int index = 0;                    // the lighting unit's light
  glm::dvec4 position{0, 0, 0, 1};  // world; w = 0: directional (towards the light)
  // A jittered light (soft shadows): position is the jittered one, position - jitter the light's
  // centre, from which ShadowOptions::jitter's approximations move the stored volumes.
  glm::dvec3 jitter{0.0};
};

struct ShadowScene {
  std::vector<ShadowCaster> casters;
  std::vector<ShadowLight> lights;
  glm::mat4 view{1.0f};  // the camera's world-to-eye matrix (the volumes are drawn with it)
  // Every object, ambient only, Z buffer 0 LESS with writes (section 6.1.1's first pass).
  std::function<void(Context&)> draw_ambient;
  // Every object lit by `light` alone, added (ONE, ONE) where the depth is EQUAL, no Z writes.
  // The technique sets the stencil test; the callback must not change it. keep_texture: the
  // technique has set the texture unit (a light filter); the objects' own textures stay off.
  std::function<void(Context&, int light, bool keep_texture)> draw_lit;
  // Light from mirrors (light_volumes.enabled): each lit by its source's lighting-unit light,
  // moved to the virtual position and scaled by the weight while it is drawn.
  std::vector<VirtualLight> virtual_lights;
  // Everything that can be shadowed (empty: not known, every prism is drawn).
  std::vector<Bounds> receivers;
};

struct ShadowOptions {
  bool enabled = true;                         // shadows.enabled
  ShadowMethod method = ShadowMethod::Capped;  // shadows.method
  bool two_sided = false;                      // shadows.two_sided: the two_sided_stencil extension
  double extrusion = 100.0;                    // scene units beyond the caster
  // The recursive frame of chapter 5 (section 5.2's stenciling): draw only in the caller's area,
  // the pixels whose stencil is 0 (a specular level's area, with the caller's EQUAL 0 test set).
  // Per light the area becomes SHAD_ZERO, the volumes count only where the stencil is at least
  // SHAD_MIN, the light is added where it is SHAD_ZERO, and every value from SHAD_MIN up goes back
  // to 0; the EQUAL 0 test is set again at the end. The caller's values (the recursion levels)
  // must stay below SHAD_MIN.
  bool level_area = false;
  // How the volumes of a jittered light (ShadowLight::jitter) follow it (soft_shadows.jitter).
  SoftShadowJitter jitter = SoftShadowJitter::Exact;
  // After a virtual light's light volumes are counted, an occlusion query (one pass and a sync)
  // asks whether any pixel of the area lies inside them; where none does, its shadows and its lit
  // pass are left out (the image is the same). The scene renderer asks it inside specular images,
  // where most virtual lights light nothing the image shows.
  bool cull_light_volumes = false;
};

struct ShadowResult {
  int64_t volumes_built = 0;
  int64_t volumes_reused = 0;
  int64_t caps = 0;                  // capped method: second renderings (camera inside)
  int64_t volume_passes = 0;         // stencil-counting passes drawn
  int64_t two_sided_saved = 0;       // passes the two-sided extension saved
  int complexity = 0;                // the budget's shadow complexity (largest over the lights)
  int64_t volumes_reclassified = 0;  // stored volumes moved by a specular transform (not rebuilt)
  int64_t light_volumes = 0;         // virtual lights drawn through their light volumes
  int64_t filtered = 0;              // of them, filtered by a projected texture
  int64_t prisms_skipped = 0;        // every-face prisms with no receiver behind them (built volumes)
  int64_t volumes_jittered = 0;      // stored volumes moved by a jitter approximation (not rebuilt)
  int64_t generations = 0;           // shadow generations: a real light's volumes counted for one image (section 7.2)
  int64_t light_volumes_culled = 0;  // virtual lights whose light volumes held no pixel (cull_light_volumes)
  // Another frame part's counts added to these (the levels of a specular frame).
  void add(const ShadowResult& o);
  uint32_t shad_zero = 0, shad_min = 0;
};

// Volumes kept per caster and light, rebuilt only when the caster's version or the light moved.
class ShadowVolumeCache {
 public:
  const ShadowVolume& get(size_t caster, const ShadowCaster& c, size_t light, const glm::dvec4& pos, double extrusion,
                          bool* built, const std::vector<Bounds>* receivers = nullptr);
  void clear() { entries_.clear(); }

 private:
  struct Entry {
    uint64_t version = 0;
    glm::dvec4 light{0.0};
    double extrusion = 0.0;
    ShadowVolume volume;
  };
  std::map<std::pair<size_t, size_t>, Entry> entries_;
};

uint32_t shadow_zero(int stencil_bits);  // SHAD_ZERO: three quarters of the stencil range
uint32_t shadow_min(int stencil_bits);   // SHAD_MIN: half of it

// The ambient pass and the shadowed light passes. Throws onyx::Error before drawing when the
// stencil cannot hold the shadow complexity (or there is no stencil). With opt.enabled false:
// the ambient pass and unshadowed light passes.
ShadowResult render_shadowed(Context& ctx, const ShadowScene& scene, const ShadowOptions& opt,
                             ShadowVolumeCache* cache = nullptr);

}  // namespace onyx
