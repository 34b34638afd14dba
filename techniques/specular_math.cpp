#include "techniques/specular_math.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "pipeline/api.hpp"

namespace onyx {
namespace {

void check_eta(const char* call, double eta) {
  if (!(std::isfinite(eta) && eta > 0.0))
    throw Error(std::string(call) + ": the relative index eta = n_far / n_eye must be finite and > 0 (got " +
                std::to_string(eta) + ")");
}

glm::dvec3 unit(const char* call, const char* what, const glm::dvec3& v) {
  const double len = glm::length(v);
  if (!(len > 0.0) || !std::isfinite(len)) throw Error(std::string(call) + ": " + what + " must be nonzero and finite");
  return v / len;
}

// The angle between two unit vectors, accurate near 0 and pi (acos is not).
double angle_between(const glm::dvec3& a, const glm::dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

double cross2(const glm::dvec2& a, const glm::dvec2& b) { return a.x * b.y - a.y * b.x; }

// No bijective projective map to q exists when three of its corners are collinear. The
// tolerance is relative to the quad's squared extent, so the test does not depend on units
// (pixels or NDC).
bool degenerate(const Quad2& q) {
  double extent2 = 0.0;
  for (size_t i = 0; i < 4; ++i) {
    if (!std::isfinite(q[i].x) || !std::isfinite(q[i].y)) return true;
    for (size_t j = i + 1; j < 4; ++j) {
      const glm::dvec2 e = q[j] - q[i];
      extent2 = std::max(extent2, glm::dot(e, e));
    }
  }
  if (!(extent2 > 0.0)) return true;
  for (size_t i = 0; i < 4; ++i) {
    const glm::dvec2& a = q[i];
    const glm::dvec2& b = q[(i + 1) % 4];
    const glm::dvec2& c = q[(i + 2) % 4];
    if (std::abs(cross2(b - a, c - a)) <= 1e-12 * extent2) return true;
  }
  return false;
}

}  // namespace

// ---- planes --------------------------------------------------------------------------------

glm::dvec4 plane_through(const glm::dvec3& point, const glm::dvec3& normal) {
  const glm::dvec3 n = unit("plane_through", "the normal", normal);
  return {n, -glm::dot(n, point)};
}

double plane_distance(const glm::dvec4& plane, const glm::dvec3& p) { return glm::dot(glm::dvec3(plane), p) + plane.w; }

// ---- virtual viewpoints (appendix B) -------------------------------------------------------

// Appendix B's M_r with (A, B, C) = N and D = d: the upper 3x3 is I - 2 N N^T and the
// translation -2 D N. Written out rather than as tangent_law_matrix(plane, -1), so that the
// test comparing the two compares two computations. (The two agree bit for bit: -2 is exact,
// and a + (-b) == a - b in IEEE arithmetic.)
glm::dmat4 reflection_matrix(const glm::dvec4& plane) {
  glm::dmat4 m(1.0);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m[c][r] = (r == c ? 1.0 : 0.0) - 2.0 * plane[r] * plane[c];
  for (int r = 0; r < 3; ++r) m[3][r] = -2.0 * plane.w * plane[r];
  return m;
}

// Appendix B's M_t: I + (alpha - 1) N N^T, translation (alpha - 1) D N.
glm::dmat4 tangent_law_matrix(const glm::dvec4& plane, double alpha) {
  const double k = alpha - 1.0;
  glm::dmat4 m(1.0);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m[c][r] = (r == c ? 1.0 : 0.0) + k * plane[r] * plane[c];
  for (int r = 0; r < 3; ++r) m[3][r] = k * plane.w * plane[r];
  return m;
}

glm::dvec3 tangent_law_eye(const glm::dvec3& eye, const glm::dvec4& plane, double eta) {
  check_eta("tangent_law_eye", eta);
  return eye + (eta - 1.0) * plane_distance(plane, eye) * glm::dvec3(plane);
}

// ---- Snell's law (section 3.2) -------------------------------------------------------------

// With n facing the incoming ray (cos_i = -dot(n, d) >= 0) and r = 1 / eta = n_eye / n_far:
// t = r d + (r cos_i - sqrt(k)) n, k = 1 - r^2 (1 - cos_i^2) = cos_t^2 (Snell: sin_t = r sin_i).
std::optional<glm::dvec3> refract_direction(const glm::dvec3& d, const glm::dvec3& n, double eta) {
  check_eta("refract_direction", eta);
  const glm::dvec3 i = unit("refract_direction", "the incident direction", d);
  glm::dvec3 m = unit("refract_direction", "the normal", n);
  double cos_i = -glm::dot(m, i);
  if (cos_i < 0.0) {
    m = -m;
    cos_i = -cos_i;
  }
  const double r = 1.0 / eta;
  const double k = 1.0 - r * r * (1.0 - cos_i * cos_i);
  if (k < 0.0) return std::nullopt;
  return glm::normalize(r * i + (r * cos_i - std::sqrt(k)) * m);
}

double incidence_angle(const glm::dvec3& eye, const glm::dvec3& point, const glm::dvec4& plane) {
  const glm::dvec3 d = unit("incidence_angle", "point - eye", point - eye);
  const glm::dvec3 n(plane);
  return std::atan2(glm::length(glm::cross(d, n)), std::abs(glm::dot(d, n)));
}

std::optional<double> critical_angle(double eta) {
  check_eta("critical_angle", eta);
  if (eta >= 1.0) return std::nullopt;
  return std::asin(eta);
}

bool wholly_reflective(const glm::dvec3& eye, const glm::dvec3& face_centre, const glm::dvec4& plane, double n_eye_side,
                       double n_far_side) {
  check_eta("wholly_reflective (n_eye_side)", n_eye_side);
  check_eta("wholly_reflective (n_far_side)", n_far_side);
  const glm::dvec3 d = unit("wholly_reflective", "face_centre - eye", face_centre - eye);
  return !refract_direction(d, glm::dvec3(plane), n_far_side / n_eye_side).has_value();
}

SnellRotation snell_rotation_eye(const glm::dvec3& eye, const glm::dvec3& view_direction, const glm::dvec4& plane,
                                 double eta) {
  check_eta("snell_rotation_eye", eta);
  const glm::dvec3 v = unit("snell_rotation_eye", "the view direction", view_direction);
  // eye + s v on the plane: L(eye) + s dot(n, v) = 0.
  const double s = -plane_distance(plane, eye) / glm::dot(glm::dvec3(plane), v);
  if (!(s > 0.0) || !std::isfinite(s)) return {};
  return snell_rotation_about(eye, eye + s * v, plane, eta);
}

SnellRotation snell_rotation_about(const glm::dvec3& eye, const glm::dvec3& x, const glm::dvec4& plane, double eta) {
  check_eta("snell_rotation_about", eta);
  SnellRotation r;
  r.x = x;
  const double dist = glm::length(x - eye);
  if (!(dist > 0.0) || !std::isfinite(dist)) return r;  // MissesPlane: no incident direction
  r.incident = (x - eye) / dist;
  glm::dvec3 n_in(plane);
  if (glm::dot(n_in, r.incident) < 0.0) n_in = -n_in;
  r.incidence = angle_between(r.incident, n_in);
  const std::optional<glm::dvec3> t = refract_direction(r.incident, n_in, eta);
  if (!t) {
    r.status = SnellStatus::TotalInternalReflection;
    return r;
  }
  r.status = SnellStatus::Ok;
  r.refracted = *t;
  r.refraction = angle_between(*t, n_in);
  const glm::dvec3 axis = glm::cross(r.incident, n_in);
  const double axis_len = glm::length(axis);
  if (axis_len == 0.0) return r;  // normal incidence: t = d, no rotation
  r.axis = axis / axis_len;
  // With d = cos_i N_in + sin_i s (s the unit tangent in the plane of incidence), Rodrigues'
  // formula about a = d x N_in / sin_i gives R d = cos(theta_i - phi) N_in + sin(theta_i - phi) s:
  // the angle to N_in drops by phi, so phi = theta_i - theta_t lands d on t.
  r.angle = r.incidence - r.refraction;
  const glm::dmat4 to_x = glm::translate(glm::dmat4(1.0), x);
  const glm::dmat4 from_x = glm::translate(glm::dmat4(1.0), -x);
  r.rotation = to_x * glm::rotate(glm::dmat4(1.0), r.angle, r.axis) * from_x;
  return r;
}

// ---- 2D projective maps (appendix A, [Hec89]) ----------------------------------------------

glm::dmat3 adjoint(const glm::dmat3& m) {
  // Rows of the adjugate are the cross products of pairs of columns: row_i . column_j is
  // det(M) for i == j (a triple product) and 0 otherwise.
  const glm::dvec3 r0 = glm::cross(m[1], m[2]);
  const glm::dvec3 r1 = glm::cross(m[2], m[0]);
  const glm::dvec3 r2 = glm::cross(m[0], m[1]);
  return glm::transpose(glm::dmat3(r0, r1, r2));
}

glm::dvec2 apply_homography(const glm::dmat3& m, const glm::dvec2& p) {
  const glm::dvec3 h = m * glm::dvec3(p, 1.0);
  return glm::dvec2(h.x, h.y) / h.z;
}

// Heckbert 1989, section 2.2.3 (the appendix's formulas, whose symbols the extraction lost):
// with sx = x0 - x1 + x2 - x3 (sy likewise), dx1 = x1 - x2, dx2 = x3 - x2 (dy likewise),
//   g = | sx dx2 ; sy dy2 | / | dx1 dx2 ; dy1 dy2 |,  h = | dx1 sx ; dy1 sy | / (the same),
//   a = x1 - x0 + g x1, b = x3 - x0 + h x3, c = x0, d = y1 - y0 + g y1, e = y3 - y0 + h y3,
//   f = y0, i = 1;
// and for a parallelogram (sx = sy = 0) the affine a = x1 - x0, b = x2 - x1, d = y1 - y0,
// e = y2 - y1, g = h = 0.
std::optional<glm::dmat3> square_to_quad(const Quad2& q) {
  if (degenerate(q)) return std::nullopt;
  const double sx = q[0].x - q[1].x + q[2].x - q[3].x;
  const double sy = q[0].y - q[1].y + q[2].y - q[3].y;
  double a, b, d, e, g, h;
  if (sx == 0.0 && sy == 0.0) {
    a = q[1].x - q[0].x;
    b = q[2].x - q[1].x;
    d = q[1].y - q[0].y;
    e = q[2].y - q[1].y;
    g = h = 0.0;
  } else {
    const glm::dvec2 d1 = q[1] - q[2], d2 = q[3] - q[2], s(sx, sy);
    const double den = cross2(d1, d2);  // nonzero: q1, q2, q3 are not collinear
    g = cross2(s, d2) / den;
    h = cross2(d1, s) / den;
    a = q[1].x - q[0].x + g * q[1].x;
    b = q[3].x - q[0].x + h * q[3].x;
    d = q[1].y - q[0].y + g * q[1].y;
    e = q[3].y - q[0].y + h * q[3].y;
  }
  // Columns are the dissertation's rows (a d g), (b e h), (c f i).
  return glm::dmat3(glm::dvec3(a, d, g), glm::dvec3(b, e, h), glm::dvec3(q[0].x, q[0].y, 1.0));
}

std::optional<glm::dmat3> quad_to_square(const Quad2& q) {
  const std::optional<glm::dmat3> m = square_to_quad(q);
  if (!m) return std::nullopt;
  // det(M) != 0: a singular M would send the square's corners onto one line, and no three of
  // the quad's corners are collinear.
  return adjoint(*m) * (1.0 / glm::determinant(*m));
}

std::optional<glm::dmat3> quad_to_quad(const Quad2& src, const Quad2& dst) {
  const std::optional<glm::dmat3> to_square = quad_to_square(src);
  const std::optional<glm::dmat3> from_square = square_to_quad(dst);
  if (!to_square || !from_square) return std::nullopt;
  return *from_square * *to_square;
}

// ---- the refraction correction (section 3.2, appendix A) -----------------------------------

// Appendix A's 4x4, rows (a d 0 g), (b e 0 h), (0 0 0 0), (c f 0 i) in its row-vector layout:
// here H's columns with a zero inserted for z, and a zero column for z.
glm::dmat4 homography_4x4_zero_z(const glm::dmat3& h) {
  glm::dmat4 m(0.0);
  m[0] = glm::dvec4(h[0].x, h[0].y, 0.0, h[0].z);
  m[1] = glm::dvec4(h[1].x, h[1].y, 0.0, h[1].z);
  m[3] = glm::dvec4(h[2].x, h[2].y, 0.0, h[2].z);
  return m;
}

namespace {
void check_viewport(const char* call, double width, double height) {
  if (!(width > 0.0 && height > 0.0 && std::isfinite(width) && std::isfinite(height)))
    throw Error(std::string(call) + ": the viewport size must be positive (got " + std::to_string(width) + " x " +
                std::to_string(height) + ")");
}
}  // namespace

glm::dmat3 window_to_ndc(double x, double y, double width, double height) {
  check_viewport("window_to_ndc", width, height);
  // x_ndc = 2 (x_w - x) / width - 1.
  return glm::dmat3(glm::dvec3(2.0 / width, 0.0, 0.0), glm::dvec3(0.0, 2.0 / height, 0.0),
                    glm::dvec3(-2.0 * x / width - 1.0, -2.0 * y / height - 1.0, 1.0));
}

glm::dmat3 ndc_to_window(double x, double y, double width, double height) {
  check_viewport("ndc_to_window", width, height);
  // x_w = x + (x_ndc + 1) width / 2.
  return glm::dmat3(glm::dvec3(0.5 * width, 0.0, 0.0), glm::dvec3(0.0, 0.5 * height, 0.0),
                    glm::dvec3(x + 0.5 * width, y + 0.5 * height, 1.0));
}

glm::dmat3 window_homography_to_ndc(const glm::dmat3& h_window, double x, double y, double width, double height) {
  return window_to_ndc(x, y, width, height) * h_window * ndc_to_window(x, y, width, height);
}

}  // namespace onyx
