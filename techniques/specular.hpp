// Specular surfaces: recursive reflection through a virtual viewpoint (section 3.1), refraction
// through planar faces with the projective correction (section 3.2, appendices A and B),
// partially specular surfaces and translucency (section 3.4), with the stencil buffer as the
// depth-first recursion counter of section 5.2. Written only against the Context API.
//
// The recursion of the frame (drawwindow of chapter 5); each level's lighting and shadows are the
// caller's draw callbacks (techniques/frame/scene_render.cpp draws them with shadow volumes):
//   level 0: the scene from the camera, everywhere (stencil 0 is "the render area").
//   for each specular face f visible at level L (the area of level L holds stencil 0):
//     push:    applystencil INC everywhere: the area of level L becomes 1;
//     mask:    f drawn with depth LEQUAL against the scene's Z, stencil EQUAL 1 -> 0, no colour,
//              counted by an occlusion query; nothing drawn: f spawns no image (culling), pop;
//     reset:   f drawn inside the mask with Z ALWAYS at the far plane (depth_range(1, 1)) and the
//              background colour: a cleared sub-screen;
//     image:   level L+1 drawn inside the mask (stencil EQUAL 0) from f's virtual viewpoint,
//              clipped by f's plane (geometry on the wrong side of the face removed);
//     blend:   f's own lit rendering blended over its image by its weight w (figure 3.12:
//              result = w x image + (1 - w) x surface; a tint t filters the image:
//              w x t x image + (1 - w) x surface), with Z ALWAYS writing f's true depth back;
//     pop:     applystencil DEC with zero capped: the mask and the area of level L are 0 again.
//   A level L+1 image holds every deeper image before it is blended (depth first).
//
// Stencil budget: the area of level 0 holds the recursion depth d at the deepest push, so d must
// be at most 2^bits - 1 (INC saturates); render_specular refuses a larger depth before drawing.
//
// Virtual viewpoints (view = world to eye of a level):
//   reflection (mirror, partial, refractive beyond its critical angle): view_{L+1} = view_L x M_r,
//     M_r the reflection about f's plane (appendix B); it mirrors the image, so the front-face
//     winding flips at every reflection.
//   refraction, tangent law (Heckbert and Hanrahan's paraxial approximation, appendix B): the eye
//     displaced along f's normal to eta times its distance from the plane, orientation kept;
//   refraction, Snell (the original implementation): the eye rotated about the point where its
//     view axis meets f's plane by the angle Snell's law bends that ray through.
//   eta = n_far / n_eye: ior entering the face from its front (outside) side, 1 / ior leaving.
//   The critical-angle test uses the ray from the eye to the face centre; Snell's law uses the
//   view axis (section 3.2's two incidence angles).
// The refracted image does not fit the face's image: the projective correction maps f's
// quadrilateral in the virtual image onto f's quadrilateral in the level-L image (appendix A):
//   none:  no correction (the misfit of figure 3.8);
//   4x4:   the dissertation's hardware form: the 2D map as a 4x4 projection premultiplied onto the
//          projection matrix with zero Z scale (every depth 0: no Z-buffering inside that image,
//          no fog);
//   image: the proposed extension, the pipeline's image_transform unit: the 3x3 map applied to
//          window coordinates after projection, depth kept.
// Tangent law with the image correction is exactly the paraxial scaling M_t of appendix B seen
// from the real eye (the rigid virtual camera and a 2D projective map agree on every point).
//
// Translucency (section 3.4): a face is translucent when its fog_distance or its shear is > 0.
// Behind a translucent face, linear fog from the face's plane to fog_distance beyond it, towards
// the face's fog colour, on the distance from the plane (the fog_plane extension, not the eye
// distance: eye-distance fog starting at the plane's perpendicular distance fogs an oblique view
// at the glass itself); with shear > 0 and samples > 1, the image is drawn `samples` times, each with
// a stochastic X-Y shear about the face's normal (P -> P + j L(P), j in the face's plane, |j|
// <= shear), accumulated with weight 1/samples in the accumulation buffer and returned (the
// listing of section 3.4). The jitter comes from a counter-based generator seeded by
// SpecularOptions::seed, the face and the sample: a render is reproducible. The accumulation
// buffer is one: inside a sheared image, a deeper translucent face gets its fog but one sample.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "pipeline/api.hpp"

namespace onyx {

enum class SpecularFaceKind : uint8_t { Mirror, Partial, Refractive };
enum class RefractionViewpoint : uint8_t { Tangent, Snell };
enum class RefractionCorrection : uint8_t { None, Homography4x4, Image };

// --set refraction.viewpoint and refraction.correction.
inline constexpr EnumName<RefractionViewpoint> kRefractionViewpointNames[]{{RefractionViewpoint::Tangent, "tangent"},
                                                                           {RefractionViewpoint::Snell, "snell"}};
constexpr EnumNames<RefractionViewpoint> enum_names(RefractionViewpoint) { return {kRefractionViewpointNames}; }
inline constexpr EnumName<RefractionCorrection> kRefractionCorrectionNames[]{
    {RefractionCorrection::None, "none"},
    {RefractionCorrection::Homography4x4, "4x4"},
    {RefractionCorrection::Image, "image"}};
constexpr EnumNames<RefractionCorrection> enum_names(RefractionCorrection) { return {kRefractionCorrectionNames}; }

// What a level draws with: the camera of that level and what its image is warped by.
struct SpecularView {
  glm::mat4 view{1.0f};        // world to eye, for the modelview (the scene multiplies its objects)
  glm::dmat4 view_d{1.0};      // the same in double (the technique's arithmetic)
  glm::dmat4 projection{1.0};  // the level's projection (4x4 correction premultiplied)
  glm::dmat3 image{1.0};       // the level's window-space map (the image correction); identity = none
  int level = 0;
  int face = -1;              // the face this level is seen through (not drawn in it); -1 at level 0
  bool flip = false;          // the image is mirrored (odd reflections): front faces wind clockwise
  bool has_clip = false;      // the clip plane at the face this level is seen through
  glm::dvec4 clip{0.0};       // world: kept where dot(n, p) + d >= 0
  bool fog = false;           // translucency fog behind a face on the path
  glm::dvec4 fog_plane{0.0};  // world: the fog coordinate is the distance from this plane
  double fog_start = 0.0, fog_end = 0.0;
  glm::vec4 fog_color{0.0f};
  bool in_accumulation = false;     // inside a sheared image or a refractive face's reflection (the
                                    // accumulation buffer is in use)
  bool surface_reflection = false;  // the reflection of the refractive face `face` (its second image)
  // The eye the critical-angle test looks from: the real eye at level 0, then moved along the
  // light's path (reflected by mirrors, rotated by Snell's bend at each refraction), so that the
  // line from it to the next face's centre is the refracted ray. A tangent-law eye is displaced
  // along the normal only: from it, a parallel slab's far face would look beyond its critical
  // angle where no ray is (bench/studies/refraction_error.sh found it).
  bool has_incidence_eye = false;
  glm::dvec3 incidence_eye{0.0};
  glm::dvec3 critical_eye() const { return has_incidence_eye ? incidence_eye : eye(); }
  glm::dvec3 eye() const;  // the level's eye in world coordinates
};

struct SpecularFace {
  SpecularFaceKind kind = SpecularFaceKind::Mirror;
  glm::dvec4 plane{0, 0, 1, 0};     // world, unit normal on the front side: dot(n, p) + d = 0
  std::vector<glm::dvec3> outline;  // world, the face's boundary (counter-clockwise from the front)
  double weight = 1.0;              // the image's share: reflectance (mirror, partial), transmittance (refractive)
  double ior = 1.5;                 // refractive: index behind the front side (the other side is 1)
  // The image's colour filter: image x weight x tint (a metal's F0, a glass's transmission colour);
  // 1 = none (the dissertation's grey weight of figure 3.12).
  glm::dvec3 tint{1.0};
  // Refractive: the face's own reflection as a second image on the same pixels (a thin wall's
  // Fresnel reflection): result = r x rt x reflection + (1 - r x rt) x (the refraction's blend).
  // 0 = none. The face's pixels hold one image at a time, so the first composite waits in the
  // accumulation buffer while the reflection is drawn and is blended back by the return
  // (section 3.3.1's ACC RETURN through the blend function).
  double reflectance = 0;
  glm::dvec3 reflection_tint{1.0};
  double fog_distance = 0;  // translucency: fog range beyond the plane (0 = clear)
  double shear = 0;         // translucency: the stochastic shear's bound (0 = none)
  glm::vec4 fog_color{0.8f, 0.8f, 0.8f, 1.0f};
  std::string name;
  // The face's triangles alone (positions suffice), with `view` as the camera: the same vertices,
  // matrices and culling as the scene draws them, so that its depths are the scene's bit for bit.
  std::function<void(Context&, const glm::mat4& view)> draw_face;
  // The face's own lit (and textured) rendering, one pass, any state but blending, stencil and the
  // depth test (which the technique sets).
  std::function<void(Context&, const glm::mat4& view)> draw_surface;
};

struct SpecularScene {
  // Everything at one level: every object lit, the specular faces with their own look, except
  // the face `v.face` the level is seen through. Loads its matrices as v.view x object; must not
  // change the clip planes, the projection, fog, the front-face winding or the image transform
  // (the technique owns them). Z buffer 0, its own depth tests (LESS, EQUAL). The stencil test is
  // EQUAL 0 (the level's area); the scene may use the values from SpecularOptions::stencil_limit
  // up (shadows, section 5.2) if it gives them back as 0 and sets EQUAL 0 again.
  std::function<void(Context&, const SpecularView& v)> draw_scene;
  // Optional, at every level below 0: what is composited over the level's image once its faces'
  // images are in it (the blended meshes; at level 0 the caller composites after the frame). The
  // state as for draw_scene, the stencil test EQUAL 0 on entry; it may use the stencil bits above
  // the recursion's (specular_stencil_bits(depth)) and Z buffers other than 0 if it gives the
  // stencil back as it found it, and must leave Z buffer 0 alone outside the level's area.
  std::function<void(Context&, const SpecularView& v)> draw_after;
  std::vector<SpecularFace> faces;
  glm::mat4 view{1.0f};  // the camera (level 0)
  glm::mat4 projection{1.0f};
  glm::vec4 background{0, 0, 0, 1};
};

struct SpecularOptions {
  bool enabled = true;  // specular.enabled: off = level 0 only (faces show their own look)
  int depth = 2;        // reflection.depth: levels of specular images, 0..kMaxSpecularDepth
  RefractionViewpoint viewpoint = RefractionViewpoint::Tangent;
  RefractionCorrection correction = RefractionCorrection::Image;
  int translucency_samples = 8;  // sheared images per translucent face (1 = no scattering)
  // >= 0 with translucency_samples 1: one image sheared by that sample's jitter, not accumulated
  // (the caller accumulates whole frames: soft shadows and antialiasing own the buffer).
  int shear_sample = -1;
  double shear_scale = 1.0;  // translucency.shear: multiplier m on each face's shear (figure 3.15)
  double fog_max = -1.0;     // translucency.fog_max: the fog's range beyond the plane for every
                             // translucent face (0 = no fog); < 0: each face's own fog_distance
  uint64_t seed = 1;
  bool cull = true;            // a face whose mask draws nothing spawns no image
  int clip_plane = 0;          // the user clip plane the technique uses
  uint32_t stencil_limit = 0;  // > 0: the scene's shadows use the stencil values from here up
                               // (SHAD_MIN); the recursion's values must stay below
  bool fresnel = true;         // specular.fresnel: refractive faces' own reflections (SpecularFace::reflectance)
  // The caller's accumulated frames own the accumulation buffer (soft shadows, antialiasing): no
  // face may use it, so refractive faces' reflections are left out (counted as skipped).
  bool accumulation_owned = false;
};
constexpr int kMaxSpecularDepth = 8;

struct SpecularLevelCount {
  int level = 0;       // 1 = images seen directly
  int64_t images = 0;  // specular images drawn at this level
  int64_t culled = 0;  // faces whose mask drew nothing
  // Of those, faces whose screen bounds missed the level's rectangle: culled on the CPU before
  // any pass (no push, mask, query or pop).
  int64_t view_culled = 0;
  int64_t predicted = 0;    // n (n - 1)^(level - 1): every one of n faces mutually visible, no culling
  int64_t reflections = 0;  // refractive faces' own reflections drawn at this level (second images)
};

struct SpecularResult {
  int64_t images = 0;             // specular images drawn (each sheared sample counted once)
  int64_t wholly_reflective = 0;  // refractive faces taken as mirrors (beyond the critical angle)
  int64_t translucent_samples = 0;
  int64_t reflections = 0;  // refractive faces' own reflections drawn (SpecularFace::reflectance)
  // Reflections left out because the accumulation buffer was in use: the caller's accumulated
  // frames, a sheared image, or another face's reflection being drawn around this one.
  int64_t reflections_skipped = 0;
  std::vector<SpecularLevelCount> levels;  // levels 1..depth
};

// The stencil bits the recursion needs for `depth` levels.
int specular_stencil_bits(int depth);
// What render_specular needs of the hardware for these faces and options (the check it makes,
// for choosing a configuration before a Context exists): one Z buffer, the recursion's stencil
// bits, the accumulation buffer for sheared translucent faces.
Requirements specular_requirements(const std::vector<SpecularFace>& faces, const SpecularOptions& opt);

// The frame from level 0 down; the caller has cleared colour and Z buffer 0 and set the
// projection and the viewport. The stencil buffer is cleared here. Throws onyx::Error before any
// drawing when the depth, the stencil bits or (for sheared translucency) the accumulation buffer
// do not fit.
SpecularResult render_specular(Context& ctx, const SpecularScene& scene, const SpecularOptions& opt);

// ---- the virtual viewpoints, public for tests and studies ----
// The level the face `face` of `scene` shows from `parent` (reflection or refraction, with the
// correction), for a framebuffer of width x height. `reflective` reports whether it is a
// reflection (a refractive face beyond its critical angle is).
SpecularView specular_child_view(const SpecularView& parent, const SpecularScene& scene, int face,
                                 const SpecularOptions& opt, int width, int height, bool* reflective = nullptr);
// The reflection of face `face` from `parent` whatever its kind: a refractive face's own
// reflection (SpecularFace::reflectance), with the mirror's viewpoint, winding and clip plane.
SpecularView specular_reflection_view(const SpecularView& parent, const SpecularScene& scene, int face,
                                      const SpecularOptions& opt, int width, int height);
// Window coordinates of a world point under a level's full chain (projection, view, viewport,
// image map), for width x height; w <= 0 behind the eye.
glm::dvec3 specular_window(const SpecularView& v, const glm::dvec3& p, int width, int height);
// Whether a refractive face is wholly reflective from `eye` (section 3.2: the ray to the face's
// centre beyond the critical angle).
bool face_wholly_reflective(const SpecularFace& f, const glm::dvec3& eye);

}  // namespace onyx
