// The geometry of planar specular transport (sections 3.1 and 3.2, appendices A and B): the
// reflected and refracted virtual viewpoints and the 2D projective maps that warp a refracted
// image onto the face it is seen through. Pure functions, double precision; no Context.
//
// Conventions (all of them, here once):
// - Column vectors and GLM's column-major matrices: p' = M * p, and M[c][r] is column c, row r.
//   A 4x4 acts on homogeneous points (x, y, z, 1); a 3x3 homography on (x, y, 1).
// - A plane is glm::dvec4 (n, d) with |n| = 1; its points satisfy dot(n, p) + d = 0. The
//   dissertation's L(P) = dot(n, P) + d is the signed distance of P from the plane, positive
//   on the side n points to. plane_through() builds one from a point and any nonzero normal.
//   Functions taking a plane assume |n| = 1 and do not renormalise it.
// - eta is always the ratio of refractive indices n_far / n_eye = n2 / n1: the index of the
//   medium the light is going into over the index of the medium it comes from (the eye's side
//   when looking through a face). Glass seen from air: eta = 1.5; air seen from under water:
//   eta = 1 / 1.33. This is the reciprocal of GLSL's refract() argument. It does not depend on
//   which way the plane's normal points.
// - Angles are radians; an incidence angle is measured from the plane's normal, in [0, pi/2].
// - Viewport (window) coordinates are GL's, as raster/setup.cpp maps them:
//   x_w = x + (x_ndc + 1) w / 2, y_w = y + (y_ndc + 1) h / 2, y up.
// - Errors: invalid arguments (eta or an index <= 0 or not finite, a zero direction or
//   normal, a viewport of non-positive size) throw onyx::Error naming the call; degenerate
//   geometry (a quad with three collinear corners, a view axis missing the plane, total
//   internal reflection) is a value: std::optional or SnellStatus.
#pragma once

#include <array>
#include <optional>

#include <glm/glm.hpp>

namespace onyx {

// ---- planes --------------------------------------------------------------------------------

// The plane through `point` with normal direction `normal` (normalised here; nonzero).
glm::dvec4 plane_through(const glm::dvec3& point, const glm::dvec3& normal);
// L(P) = dot(n, P) + d.
double plane_distance(const glm::dvec4& plane, const glm::dvec3& p);

// ---- virtual viewpoints (appendix B) -------------------------------------------------------

// M_r: P_r = P - 2 L(P) N (section 3.1, [HH84]), the mirror image of P in the plane. Affine,
// an involution, determinant -1 (it flips handedness: a mirrored camera's image is flipped,
// so the caller reverses its front-face winding).
glm::dmat4 reflection_matrix(const glm::dvec4& plane);

// M_t: P_t = P + (alpha - 1) L(P) N, a scaling by alpha perpendicular to the plane: points on
// the plane stay, every other point's signed distance is multiplied by alpha. (The
// dissertation's symbol for the factor was lost in the text extraction; we call it alpha.)
// alpha = -1 is the reflection: tangent_law_matrix(p, -1) == reflection_matrix(p) bit for bit.
// The refracted viewpoint of section 3.2 ("Tangent Law") is alpha = eta; see tangent_law_eye.
glm::dmat4 tangent_law_matrix(const glm::dvec4& plane, double alpha);

// The paraxial virtual eye for an eye looking through the plane into a medium of relative
// index eta = n_far / n_eye: eye + (eta - 1) L(eye) N, i.e. eta times the eye's distance from
// the plane, on the same side. Derivation (small-angle Snell, sin x ~ tan x ~ x): an eye at
// distance D sends a ray at angle theta to the normal; it meets the plane at x = D theta and
// continues at theta / eta. The straight line with that slope through the hit point crosses the
// eye's normal at x / (theta / eta) = eta D, for every small theta: one virtual eye serves all
// paraxial rays. (The dissertation states the converse view of [HH84]: seen from the eye, the
// far medium's contents appear at 1 / eta of their distance.)
glm::dvec3 tangent_law_eye(const glm::dvec3& eye, const glm::dvec4& plane, double eta);

// ---- Snell's law (section 3.2) -------------------------------------------------------------

// The refracted direction of incident direction d at a surface with normal n (either
// orientation; d and n nonzero, normalised here), relative index eta = n_far / n_eye > 0.
// Unit length. Empty on total internal reflection (sin of the refraction angle > 1); at
// exactly the critical angle the grazing direction is returned.
std::optional<glm::dvec3> refract_direction(const glm::dvec3& d, const glm::dvec3& n, double eta);

// The angle between the ray eye -> point and the plane's normal line, in [0, pi/2].
double incidence_angle(const glm::dvec3& eye, const glm::dvec3& point, const glm::dvec4& plane);

// asin(eta) for eta < 1 (light going into a less dense medium); empty for eta >= 1, where every
// incidence angle refracts.
std::optional<double> critical_angle(double eta);

// Section 3.2's first angle: the incident ray from the camera to the face centre. Beyond the
// critical angle the face is taken to be wholly reflective (no refracted image is drawn).
// Exactly at the critical angle it is not (the same test as refract_direction's).
bool wholly_reflective(const glm::dvec3& eye, const glm::dvec3& face_centre, const glm::dvec4& plane, double n_eye_side,
                       double n_far_side);

// The original implementation's refracted viewpoint (section 3.2, before the Tangent Law):
// the camera rotated about the point X, by the angle between the incident direction
// d = normalize(X - eye) and its Snell refraction t, so that the rotated eye sees X along t
// at its old distance. Section 3.2's second angle: X is where the view axis (the camera's
// -Z axis) meets the plane.
enum class SnellStatus : unsigned char {
  Ok,
  MissesPlane,              // the view axis does not meet the plane in front of the eye (or
                            // the eye is at X): use snell_rotation_about with the face centre
  TotalInternalReflection,  // d is beyond the critical angle: no refracted direction
};
struct SnellRotation {
  SnellStatus status = SnellStatus::MissesPlane;
  // Rigid, about X: the virtual camera-to-world is rotation * camera-to-world, the virtual eye
  // rotation * eye. Identity unless status == Ok.
  glm::dmat4 rotation{1.0};
  glm::dvec3 x{0.0};          // the centre of rotation X, on the plane
  glm::dvec3 incident{0.0};   // d, unit
  glm::dvec3 refracted{0.0};  // t, unit (status Ok)
  // Unit: normalize(d x N_in), N_in the plane normal oriented along d (dot(N_in, d) > 0); the
  // rotation turns by `angle` about it, right-handed. Zero at normal incidence (no rotation).
  glm::dvec3 axis{0.0};
  double incidence = 0.0;   // theta_i, from the normal
  double refraction = 0.0;  // theta_t, from the normal (status Ok)
  double angle = 0.0;       // theta_i - theta_t: > 0 when eta > 1 (bent towards the normal)
};
// X = the first point of eye + s * view_direction (s > 0) on the plane.
SnellRotation snell_rotation_eye(const glm::dvec3& eye, const glm::dvec3& view_direction, const glm::dvec4& plane,
                                 double eta);
// X given (e.g. the face centre when the view axis misses); X should lie on the plane.
SnellRotation snell_rotation_about(const glm::dvec3& eye, const glm::dvec3& x, const glm::dvec4& plane, double eta);

// ---- 2D projective maps (appendix A, [Hec89]) ----------------------------------------------

// Homographies act on homogeneous 2D points: (x', y', w') = M * (u, v, 1), then (x'/w', y'/w').
// The dissertation writes M in Heckbert's row-vector layout [u v 1] M with rows (a d g),
// (b e h), (c f i); here M's columns are those rows: M[0] = (a, d, g), M[1] = (b, e, h),
// M[2] = (c, f, i), so x' = a u + b v + c, y' = d u + e v + f, w' = g u + h v + i.
using Quad2 = std::array<glm::dvec2, 4>;

// The classical adjoint (adjugate): adjoint(M) * M = M * adjoint(M) = det(M) * I. As a
// homography it is M's inverse up to the scale det(M).
glm::dmat3 adjoint(const glm::dmat3& m);

// (x'/w', y'/w') of M * (p, 1). Non-finite where w' = 0 (the point maps to infinity).
glm::dvec2 apply_homography(const glm::dmat3& m, const glm::dvec2& p);

// The map taking the unit square's corners (0,0), (1,0), (1,1), (0,1) to q[0], q[1], q[2], q[3]
// (Heckbert's square-to-quadrilateral, i = 1). A parallelogram gives the affine case g = h = 0
// exactly. Degenerate quads are values, not exceptions: empty when three corners are collinear
// (to a relative tolerance of 1e-12 of the quad's squared extent) or a coordinate is not
// finite, since then no bijective projective map exists. Non-convex quads do have one (the
// square's image then crosses the line at infinity); for a convex quad w' > 0 on the square.
std::optional<glm::dmat3> square_to_quad(const Quad2& q);

// The inverse map, q[k] -> the square's corner k: the adjoint of square_to_quad(q) (appendix A:
// the two maps are adjoints), scaled by 1 / det so that it is the inverse. The scale is not
// cosmetic: it keeps w' = 1 at q[0] and w' > 0 inside a convex quad, and a homography used in
// clip space (homography_4x4_zero_z) must keep w positive or clipping discards the image.
std::optional<glm::dmat3> quad_to_square(const Quad2& q);

// src[k] -> dst[k] for k = 0..3: square_to_quad(dst) * quad_to_square(src). w' = 1 at src[0];
// w' > 0 inside src when both quads are convex. Empty if either quad is degenerate.
std::optional<glm::dmat3> quad_to_quad(const Quad2& src, const Quad2& dst);

// ---- the refraction correction (section 3.2, appendix A) -----------------------------------

// Appendix A's 4x4 built from a 3x3 NDC homography H (H acting on (x_ndc, y_ndc, 1)). On clip
// coordinates: (x, y, z, w) -> (x', y', 0, w') with (x', y', w') = H * (x, y, w); since
// (x, y, w) = w (x_ndc, y_ndc, 1), the divided result is apply_homography(H, (x_ndc, y_ndc))
// and NDC z = 0 (window depth (near + far) / 2). Premultiply onto the projection matrix:
// projection' = homography_4x4_zero_z(H) * projection. The zero Z scale keeps the warp's
// tapering out of the depths, at the price the dissertation names: every depth is the same, so
// the Z buffer cannot sort and fog (section 3.4) has no depth; and near/far clipping is gone
// (z' = 0 passes both), only the w' > 0 test remains.
glm::dmat4 homography_4x4_zero_z(const glm::dmat3& h);

// Viewport (x, y, width, height) window coordinates <-> NDC, as homographies:
// window_to_ndc maps (x_w, y_w, 1) to (x_ndc, y_ndc, 1); ndc_to_window is its inverse. A window
// homography H_w (e.g. quad_to_quad of two projected faces in pixels) is the NDC homography
// window_to_ndc * H_w * ndc_to_window (window_homography_to_ndc). width, height > 0.
glm::dmat3 window_to_ndc(double x, double y, double width, double height);
glm::dmat3 ndc_to_window(double x, double y, double width, double height);
glm::dmat3 window_homography_to_ndc(const glm::dmat3& h_window, double x, double y, double width, double height);

}  // namespace onyx
