// The error of the specular-image technique's refracted images (section 3.2: a tangent-law or a
// Snell virtual viewpoint, with no correction, the 4x4 or the image correction) against exact
// Snell refraction traced on the CPU, in pixels.
//
// For a pixel centre, the exact ray from the eye is cast against every triangle of the scene
// (world space, double precision). Each specular face it meets is crossed exactly: refracted by
// Snell's law through a refractive face (refract_direction; eta = ior entering from the front
// side, 1 / ior leaving), reflected on total internal reflection and by a mirror or a partial
// surface (the partial surface's specular image is what is measured). The face just left is
// ignored by the next segment. After `depth` faces (the technique's recursion depth) the next hit,
// whatever it is, is the point P the pixel shows: the deepest level draws specular faces with
// their own look. The chain of faces f1..fk crossed names the level the technique draws at this
// pixel: v_i = specular_child_view(v_{i-1}, f_i), v_0 the camera. The approximate image shows P
// at p' = specular_window(v_k, P); the pixel's error is |p' - pixel centre|.
//
// What is not an error of the geometry and is counted apart:
// - mode mismatch: the technique takes a face of the chain as wholly reflective (face centre
//   beyond the critical angle from the level's eye) where the exact ray refracts, or refracts
//   where the exact ray is totally reflected: the pixel shows another path altogether;
// - not drawn: the level's eye is on the side of a face from which the technique spawns no
//   image (the back of a mirror, the plane of a refractive face);
// - behind the eye: P maps behind the level's virtual eye (w <= 0).
// The error says where the technique puts P. Whether the technique's image at this pixel is seen
// through the same faces at all is a second question, the misfit of figure 3.8: level k shows
// only where face f_k is visible in level k-1's approximate image. It is answered by casting the
// technique's own ray through the pixel at each level (the window point taken back through the
// level's image map and projection, from its virtual eye, clipped at the face it is seen
// through, that face left out) and following the faces it meets as the recursion would; a
// measured pixel where that chain differs from the exact one, or ends on no surface, is counted
// as "other path" (its error is still in the statistics).
//
// The 4x4 correction maps the virtual image with the same 2D homography as the image correction;
// only its depths differ (all zero: no Z-buffering inside the image). Its error is measured
// through the level's projection all the same; its failure to sort is not a geometric error.
//
// Ignored by the ray cast, as render_scene leaves them out of specular images: blended meshes
// (alphaMode BLEND) and clip-surface meshes. Alpha-masked texels are treated as opaque.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scenes/scene.hpp"
#include "techniques/specular.hpp"

namespace onyx {

// ---- the scene the exact rays see ------------------------------------------------------------

struct TraceTriangle {
  glm::dvec3 a{0.0}, b{0.0}, c{0.0};  // world, counter-clockwise from the front
  int face = -1;                      // specular face (index into SpecularScene::faces), -1 = ordinary
  bool cull_back = false;             // drawn with back faces culled: a ray from behind passes through
};

struct RefractionSetup {
  std::string name;
  SpecularScene specular;  // faces (no draw callbacks), view and projection of level 0
  std::vector<TraceTriangle> triangles;
  struct Group {  // a bounding box over triangles [begin, end): one per mesh
    glm::dvec3 lo{0.0}, hi{0.0};
    size_t begin = 0, end = 0;
  };
  std::vector<Group> groups;
  int width = 0, height = 0;
};

// The scene's triangles and specular faces (numbered as scene_specular_faces numbers them) with
// its camera for a width x height image (set_scene_camera on a Context of that size).
RefractionSetup refraction_setup(const Scene& scene, const std::string& name, int width, int height);

// Appends a group of triangles (its bounding box computed here).
void add_trace_group(RefractionSetup& s, std::vector<TraceTriangle> tris);

// ---- exact rays --------------------------------------------------------------------------------

struct TraceHit {
  double t = 0.0;  // along the unit direction
  size_t triangle = 0;
  glm::dvec3 point{0.0};
};
// The nearest triangle hit by origin + t dir (t > 0, dir unit), triangles of face `ignore_face`
// skipped, and with a clip plane (n, d) hits where dot(n, p) + d < 0 skipped (the part a user clip
// plane removes). Moller-Trumbore in double.
std::optional<TraceHit> trace_nearest(const RefractionSetup& s, const glm::dvec3& origin, const glm::dvec3& dir,
                                      int ignore_face = -1, const glm::dvec4* clip = nullptr);

enum class Transport : uint8_t {
  Refracted,                // Snell's law through a refractive face
  TotalInternalReflection,  // a refractive face beyond the critical angle: reflected exactly
  Reflected,                // a mirror or a partial surface
};

struct ExactPath {
  bool hit = false;                    // ended on a surface at `point`; false: left the scene
  glm::dvec3 point{0.0};               // P
  std::vector<int> faces;              // the specular faces crossed, in order (at most depth)
  std::vector<Transport> transport;    // how the ray went through each
  std::vector<glm::dvec3> vertices;    // the origin, each crossing, then P when hit
  std::vector<glm::dvec3> directions;  // the unit direction of each segment
  bool through_refractive() const;     // a refractive face crossed (refracted or reflected)
};
ExactPath trace_exact(const RefractionSetup& s, const glm::dvec3& origin, const glm::dvec3& dir, int depth);

struct Ray {
  glm::dvec3 origin{0.0}, dir{0.0};  // origin on the near plane, dir unit
};
// The eye ray through window point (x, y) (GL window coordinates, y up; pixel centres at + 0.5).
Ray window_ray(const glm::dmat4& view, const glm::dmat4& projection, int width, int height, double x, double y);

// ---- the measurement ---------------------------------------------------------------------------

struct RefractionCombination {
  RefractionViewpoint viewpoint = RefractionViewpoint::Tangent;
  RefractionCorrection correction = RefractionCorrection::Image;
  std::string label() const;  // "tangent+image"
};
// {tangent, snell} x {none, 4x4, image}.
std::vector<RefractionCombination> all_refraction_combinations();

struct ErrorStats {
  uint64_t count = 0;
  double mean = 0, rms = 0, median = 0, p95 = 0, max = 0;  // pixels; 0 when count == 0
};
// median: the middle value (the mean of the two middle ones for an even count); p95: the
// nearest-rank 95th percentile (the ceil(0.95 n)-th smallest).
ErrorStats error_stats(std::vector<double> errors);

enum class PixelClass : uint8_t {
  None,  // no refractive face on the exact path
  Measured,
  ModeMismatch,
  NotDrawn,
  BehindEye,
  ToBackground,  // through a refractive face, then out of the scene: no P
  Excluded,      // through a refractive face, but not along MeasureOptions::only_path
  OtherPath,     // measured, but the technique's image at this pixel is through other faces
};

struct CombinationError {
  RefractionCombination combination;
  ErrorStats stats;
  uint64_t mode_mismatches = 0, not_drawn = 0, behind_eye = 0;
  uint64_t other_path = 0;      // of the measured pixels (stats.count), those of class OtherPath
  std::vector<float> error;     // per pixel, row 0 at the bottom (when maps are kept); NaN unless measured
  std::vector<PixelClass> cls;  // likewise
};

struct RefractionError {
  int width = 0, height = 0, depth = 0;
  uint64_t pixels = 0;
  uint64_t through_refractive = 0;  // exact paths through at least one refractive face
  uint64_t to_background = 0;       // of those, leaving the scene (no P)
  uint64_t excluded = 0;            // of those, not along only_path
  ErrorStats reflection_only;       // paths through mirrors and partial surfaces only (exact: ~0)
  std::vector<CombinationError> combinations;
};

struct MeasureOptions {
  int depth = 2;               // the technique's recursion depth (reflection.depth), >= 1
  bool keep_maps = false;      // keep the per-pixel error and class
  std::vector<int> only_path;  // measure only exact paths through exactly these faces, refracting (empty: every path)
};

RefractionError measure_refraction_error(const RefractionSetup& s, const std::vector<RefractionCombination>& combos,
                                         const MeasureOptions& opt);

// ---- the angle sweep: one slab, no glTF --------------------------------------------------------

// A glass plate of ior `ior`, `half_width` x `half_height` about the z axis, its front face (face
// 0) at z = 0 with normal +z, seen by a camera `distance` from the front face's centre, looking at
// it, its view axis at an angle to the normal (rotated about y), vertical field of view
// `fov_degrees`. A configuration is either a slab (a back face, face 1, at
// z = -thickness with normal -z, no side faces, and an opaque background plane parallel to it
// `background` metres behind) measured over the pixels seen in through the front and out through
// the back; or a block (glass below the front face without end, the opaque background plane
// inside it at z = -thickness) measured over the pixels seen through the front face: one
// refraction, where the tangent law and the correction are used on their own.
struct SlabSweep {
  struct Config {
    std::string label;
    double thickness = 0.02;
    bool back_face = true;  // false: a block
  };
  double ior = 1.5;
  double half_width = 1.0, half_height = 0.5;
  double distance = 2.0;
  double background = 1.0;
  double fov_degrees = 40.0;
  std::vector<Config> configs{{"slab 0.02 m", 0.02, true}, {"slab 0.5 m", 0.5, true}, {"block 0.5 m deep", 0.5, false}};
  std::vector<double> angles_degrees{0, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 75, 80};
};
RefractionSetup slab_setup(const SlabSweep& sweep, const SlabSweep::Config& config, double angle_degrees, int width,
                           int height);
// The exact paths a configuration measures: {0, 1} for a slab, {0} for a block.
std::vector<int> slab_path(const SlabSweep::Config& config);

struct SlabSweepPoint {
  size_t config = 0;  // index into SlabSweep::configs
  double angle_degrees = 0;
  RefractionError error;  // no maps
};
std::vector<SlabSweepPoint> slab_sweep(const SlabSweep& sweep, const std::vector<RefractionCombination>& combos,
                                       int width, int height);

}  // namespace onyx
