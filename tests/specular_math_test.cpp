// techniques/specular_math: each expectation is computed another way than the code under test
// computes it: mirror images by hand, refraction by angles (asin of Snell's law) rather than by
// the vector formula, homographies against a perspective projection of a 3D square and against
// their corner conditions, the adjugate against a hand-inverted integer matrix.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "framebuffer/error.hpp"
#include "techniques/specular_math.hpp"

namespace onyx {
namespace {

constexpr double kPi = std::numbers::pi;
double deg(double d) { return d * kPi / 180.0; }

glm::dvec3 xyz(const glm::dvec4& v) { return glm::dvec3(v); }
glm::dvec3 apply(const glm::dmat4& m, const glm::dvec3& p) {
  const glm::dvec4 h = m * glm::dvec4(p, 1.0);
  return xyz(h) / h.w;
}

struct Rng {
  std::mt19937_64 gen{20240601};
  double operator()(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen); }
  glm::dvec3 unit_vector() {
    for (;;) {
      const glm::dvec3 v((*this)(-1, 1), (*this)(-1, 1), (*this)(-1, 1));
      const double l = glm::length(v);
      if (l > 0.1 && l <= 1.0) return v / l;
    }
  }
};

// An orthonormal pair spanning the plane with unit normal n.
void tangents(const glm::dvec3& n, glm::dvec3& s1, glm::dvec3& s2) {
  const glm::dvec3 a = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  s1 = glm::normalize(glm::cross(n, a));
  s2 = glm::cross(n, s1);
}

double max_abs_diff(const glm::dmat4& a, const glm::dmat4& b) {
  double m = 0.0;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m = std::max(m, std::abs(a[c][r] - b[c][r]));
  return m;
}
double max_abs_diff(const glm::dmat3& a, const glm::dmat3& b) {
  double m = 0.0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m = std::max(m, std::abs(a[c][r] - b[c][r]));
  return m;
}

// ---- reflection and the Tangent Law matrix ----------------------------------------------------

TEST(SpecularMath, ReflectionMatrixMirrorsHandComputedPoints) {
  // z = 2: n = (0, 0, 1), d = -2.
  const glm::dmat4 mz = reflection_matrix({0, 0, 1, -2});
  const glm::dvec3 a = apply(mz, {1, 2, 5});
  EXPECT_NEAR(glm::length(a - glm::dvec3(1, 2, -1)), 0.0, 1e-15);
  EXPECT_NEAR(glm::length(apply(mz, {-3, 7, 2}) - glm::dvec3(-3, 7, 2)), 0.0, 1e-15);  // on the plane
  // x = -1 with the normal pointing to -x: n = (-1, 0, 0), d = -1.
  const glm::dmat4 mx = reflection_matrix({-1, 0, 0, -1});
  EXPECT_NEAR(glm::length(apply(mx, {3, 4, 5}) - glm::dvec3(-5, 4, 5)), 0.0, 1e-15);
  // x + y = 0: (x, y, z) -> (-y, -x, z).
  const double r = 1.0 / std::sqrt(2.0);
  const glm::dmat4 md = reflection_matrix({r, r, 0, 0});
  EXPECT_NEAR(glm::length(apply(md, {1, 0, 0}) - glm::dvec3(0, -1, 0)), 0.0, 1e-15);
  EXPECT_NEAR(glm::length(apply(md, {2, 5, -3}) - glm::dvec3(-5, -2, -3)), 0.0, 1e-14);
  // x + y = 2 through (1, 1, 0): (x, y, z) -> (2 - y, 2 - x, z).
  const glm::dmat4 mo = reflection_matrix(plane_through({1, 1, 0}, {3, 3, 0}));
  EXPECT_NEAR(glm::length(apply(mo, {4, -1, 6}) - glm::dvec3(3, -2, 6)), 0.0, 1e-14);
  // Affine: the bottom row is (0, 0, 0, 1).
  for (int c = 0; c < 4; ++c) EXPECT_EQ(mo[c][3], c == 3 ? 1.0 : 0.0);
}

TEST(SpecularMath, ReflectionIsAnInvolutionWithDeterminantMinusOne) {
  Rng rng;
  for (int k = 0; k < 50; ++k) {
    const glm::dvec4 plane = plane_through({rng(-5, 5), rng(-5, 5), rng(-5, 5)}, rng.unit_vector());
    const glm::dmat4 m = reflection_matrix(plane);
    EXPECT_LT(max_abs_diff(m * m, glm::dmat4(1.0)), 1e-13);
    EXPECT_NEAR(glm::determinant(m), -1.0, 1e-13);
    // The mirror image of P: on the other side at the same distance, P - P_r along N.
    const glm::dvec3 p(rng(-9, 9), rng(-9, 9), rng(-9, 9));
    const glm::dvec3 q = apply(m, p);
    EXPECT_NEAR(plane_distance(plane, q), -plane_distance(plane, p), 1e-12);
    EXPECT_NEAR(glm::length(glm::cross(q - p, glm::dvec3(plane))), 0.0, 1e-12);
  }
}

TEST(SpecularMath, TangentLawMinusOneIsTheReflectionExactly) {
  Rng rng;
  std::vector<glm::dvec4> planes = {{0, 0, 1, -2}, {1, 0, 0, 0}, {0, -1, 0, 3.25}};
  for (int k = 0; k < 50; ++k) planes.push_back(plane_through({rng(-5, 5), rng(-5, 5), rng(-5, 5)}, rng.unit_vector()));
  for (const glm::dvec4& p : planes) {
    const glm::dmat4 t = tangent_law_matrix(p, -1.0);
    const glm::dmat4 r = reflection_matrix(p);
    for (int c = 0; c < 4; ++c)
      for (int row = 0; row < 4; ++row) EXPECT_EQ(t[c][row], r[c][row]) << "column " << c << " row " << row;
  }
}

TEST(SpecularMath, TangentLawScalesDistancesFromThePlane) {
  Rng rng;
  for (const double alpha : {1.5, 1.33, 1.0 / 1.5, 0.25, 2.0, -1.0, 1.0}) {
    const glm::dvec4 plane = plane_through({rng(-5, 5), rng(-5, 5), rng(-5, 5)}, rng.unit_vector());
    const glm::dvec3 n(plane);
    glm::dvec3 s1, s2;
    tangents(n, s1, s2);
    const glm::dmat4 m = tangent_law_matrix(plane, alpha);
    EXPECT_NEAR(glm::determinant(m), alpha, 1e-13);
    for (int k = 0; k < 20; ++k) {
      // A point on the plane stays.
      const glm::dvec3 on = -plane.w * n + rng(-9, 9) * s1 + rng(-9, 9) * s2;
      EXPECT_LT(glm::length(apply(m, on) - on), 1e-12);
      // Any other point: its foot on the plane stays, its distance is multiplied by alpha.
      const double dist = rng(-9, 9);
      const glm::dvec3 p = on + dist * n;
      const glm::dvec3 q = apply(m, p);
      EXPECT_LT(glm::length(q - (on + alpha * dist * n)), 1e-12);
    }
  }
}

// ---- the Tangent Law viewpoint against exact Snell rays -------------------------------------

TEST(SpecularMath, TangentLawEyeIsTheLimitOfBackExtendedSnellRays) {
  Rng rng;
  for (const double eta : {1.5, 1.33, 1.0 / 1.5, 1.0 / 1.33, 2.4}) {
    for (int trial = 0; trial < 4; ++trial) {
      const glm::dvec4 plane = plane_through({rng(-3, 3), rng(-3, 3), rng(-3, 3)}, rng.unit_vector());
      const glm::dvec3 n(plane);
      const double dist = rng(0.5, 20.0) * (trial % 2 ? 1.0 : -1.0);  // either side of the plane
      glm::dvec3 s1, s2;
      tangents(n, s1, s2);
      const glm::dvec3 foot = -plane.w * n + rng(-4, 4) * s1 + rng(-4, 4) * s2;
      const glm::dvec3 eye = foot + dist * n;
      const double big_d = std::abs(dist);
      const glm::dvec3 n_eye = dist > 0 ? n : -n;  // towards the eye
      const glm::dvec3 virt = tangent_law_eye(eye, plane, eta);
      // On the eye's normal, eta D from the plane, on the eye's side.
      EXPECT_NEAR(plane_distance(plane, virt), eta * dist, 1e-12 * (1.0 + big_d));
      for (const double theta_deg : {0.05, 0.25, 0.5, 1.0}) {
        for (const double phi : {0.0, 1.9, 4.1}) {
          const double theta = deg(theta_deg);
          const glm::dvec3 u = std::cos(phi) * s1 + std::sin(phi) * s2;
          const glm::dvec3 d = -std::cos(theta) * n_eye + std::sin(theta) * u;
          const glm::dvec3 hit = eye + (big_d / std::cos(theta)) * d;
          // Snell by angles: sin(theta_t) = sin(theta) / eta.
          const double theta_t = std::asin(std::sin(theta) / eta);
          const glm::dvec3 t = -std::cos(theta_t) * n_eye + std::sin(theta_t) * u;
          // The vector formula agrees with the angles.
          const std::optional<glm::dvec3> tv = refract_direction(d, n, eta);
          ASSERT_TRUE(tv.has_value());
          EXPECT_LT(glm::length(*tv - t), 1e-12);
          // Back along -t until the tangential offset (big_d tan theta along u) is gone.
          const double lambda = big_d * std::tan(theta) / std::sin(theta_t);
          const glm::dvec3 cross_pt = hit - lambda * t;
          EXPECT_LT(glm::length(cross_pt - (foot + glm::dot(cross_pt - foot, n) * n)), 1e-9 * (1.0 + big_d));
          EXPECT_LT(glm::length(cross_pt - virt) / (eta * big_d), 1e-3)
              << "eta " << eta << " theta " << theta_deg << " deg";
        }
      }
    }
  }
}

// ---- Snell's law ------------------------------------------------------------------------------

TEST(SpecularMath, RefractDirectionObeysSnell) {
  Rng rng;
  for (const double eta : {1.5, 1.33, 1.0, 1.0 / 1.5, 1.0 / 1.33, 2.4}) {
    int refracted = 0, reflected = 0;
    for (int k = 0; k < 400; ++k) {
      const glm::dvec3 d = rng.unit_vector() * rng(0.2, 3.0);
      const glm::dvec3 n = rng.unit_vector() * rng(0.2, 3.0);  // any length, either orientation
      const glm::dvec3 du = glm::normalize(d), nu = glm::normalize(n);
      const double sin_i = glm::length(glm::cross(du, nu));
      const std::optional<glm::dvec3> t = refract_direction(d, n, eta);
      if (sin_i / eta > 1.0 + 1e-12) {
        EXPECT_FALSE(t.has_value()) << "sin_i " << sin_i << " eta " << eta;
        ++reflected;
        continue;
      }
      if (sin_i / eta > 1.0 - 1e-12) continue;  // too close to the critical angle to call
      ASSERT_TRUE(t.has_value());
      ++refracted;
      EXPECT_NEAR(glm::length(*t), 1.0, 1e-14);
      const double sin_t = glm::length(glm::cross(*t, nu));
      EXPECT_NEAR(1.0 * sin_i, eta * sin_t, 1e-12);  // n1 sin(theta_1) = n2 sin(theta_2), n1 = 1
      // In the plane of incidence, on the far side, on the same side of the normal line.
      EXPECT_NEAR(glm::dot(*t, glm::cross(du, nu)), 0.0, 1e-12);
      EXPECT_GT(glm::dot(*t, nu) * glm::dot(du, nu), 0.0);
      const glm::dvec3 tan_d = du - glm::dot(du, nu) * nu, tan_t = *t - glm::dot(*t, nu) * nu;
      EXPECT_GE(glm::dot(tan_d, tan_t), 0.0);
    }
    EXPECT_GT(refracted, 60);  // ~25% of 400 for eta = 1 / 1.5 (|cos| > 0.745); the samples depend on the
                               // compiler (the order it evaluates the rng calls in an expression)
    if (eta < 1.0) {
      EXPECT_GT(reflected, 20);
    } else {
      EXPECT_EQ(reflected, 0);
    }
  }
  // Normal incidence goes straight through; eta = 1 leaves every direction alone.
  EXPECT_LT(glm::length(*refract_direction({0, 0, -1}, {0, 0, 1}, 1.5) - glm::dvec3(0, 0, -1)), 1e-15);
  const glm::dvec3 oblique = glm::normalize(glm::dvec3(1, 2, -3));
  EXPECT_LT(glm::length(*refract_direction(oblique, {0, 0, 1}, 1.0) - oblique), 1e-15);
}

TEST(SpecularMath, CriticalAngleAndTotalInternalReflection) {
  ASSERT_TRUE(critical_angle(1.0 / 1.5).has_value());
  EXPECT_EQ(*critical_angle(1.0 / 1.5), std::asin(1.0 / 1.5));
  EXPECT_NEAR(*critical_angle(1.0 / 1.33), deg(48.753), 1e-4);  // water to air, textbook value
  EXPECT_FALSE(critical_angle(1.0).has_value());
  EXPECT_FALSE(critical_angle(1.5).has_value());
  // Glass to air, either side of the critical angle (41.81 degrees).
  const double c = std::asin(1.0 / 1.5);
  for (const double delta : {1e-6, 1e-3, 0.1}) {
    const glm::dvec3 below(std::sin(c - delta), 0, -std::cos(c - delta));
    const glm::dvec3 above(std::sin(c + delta), 0, -std::cos(c + delta));
    EXPECT_TRUE(refract_direction(below, {0, 0, 1}, 1.0 / 1.5).has_value());
    EXPECT_FALSE(refract_direction(above, {0, 0, 1}, 1.0 / 1.5).has_value());
  }
  EXPECT_THROW(critical_angle(0.0), Error);
  EXPECT_THROW(refract_direction({0, 0, -1}, {0, 0, 1}, -1.5), Error);
  EXPECT_THROW(refract_direction({0, 0, 0}, {0, 0, 1}, 1.5), Error);
}

TEST(SpecularMath, IncidenceAngleAndWhollyReflectiveFaces) {
  const glm::dvec4 water{0, 0, 1, 0};  // the surface z = 0, water below
  EXPECT_NEAR(incidence_angle({0, 0, 5}, {5, 0, 0}, water), deg(45), 1e-15);
  EXPECT_NEAR(incidence_angle({0, 0, 5}, {5, 0, 0}, -water), deg(45), 1e-15);  // normal's sign
  EXPECT_NEAR(incidence_angle({1, 1, -2}, {1, 1, 0}, water), 0.0, 1e-15);
  EXPECT_NEAR(incidence_angle({0, 0, -1}, {std::sqrt(3.0), 0, 0}, water), deg(60), 1e-15);
  // From under water (1.33) looking up: beyond 48.75 degrees the surface is a mirror.
  const glm::dvec3 diver(0, 0, -1);
  EXPECT_TRUE(wholly_reflective(diver, {std::tan(deg(60)), 0, 0}, water, 1.33, 1.0));
  EXPECT_TRUE(wholly_reflective(diver, {0, std::tan(deg(49)), 0}, water, 1.33, 1.0));
  EXPECT_FALSE(wholly_reflective(diver, {std::tan(deg(48.5)), 0, 0}, water, 1.33, 1.0));
  EXPECT_FALSE(wholly_reflective(diver, {std::tan(deg(30)), 0, 0}, water, 1.33, 1.0));
  // From the air every angle refracts.
  EXPECT_FALSE(wholly_reflective({0, 0, 1}, {std::tan(deg(89)), 0, 0}, water, 1.0, 1.33));
  EXPECT_THROW(wholly_reflective(diver, {1, 0, 0}, water, 0.0, 1.0), Error);
}

// ---- the original implementation's Snell rotation ----------------------------------------------

TEST(SpecularMath, SnellRotationEyeSeesXAlongTheRefractedDirection) {
  Rng rng;
  int ok = 0, tir = 0;
  for (const double eta : {1.5, 1.33, 1.0 / 1.5, 1.0 / 1.33}) {
    for (int k = 0; k < 60; ++k) {
      const glm::dvec4 plane = plane_through({rng(-3, 3), rng(-3, 3), rng(-3, 3)}, rng.unit_vector());
      const glm::dvec3 n(plane);
      glm::dvec3 s1, s2;
      tangents(n, s1, s2);
      const double dist = rng(1.0, 10.0) * (k % 2 ? 1.0 : -1.0);
      const glm::dvec3 eye = -plane.w * n + rng(-4, 4) * s1 + rng(-4, 4) * s2 + dist * n;
      const glm::dvec3 n_eye = dist > 0 ? n : -n;
      // A view axis towards the plane at incidence theta_i.
      const double theta_i = rng(0.0, deg(85));
      const double phi = rng(0.0, 2.0 * kPi);
      const glm::dvec3 u = std::cos(phi) * s1 + std::sin(phi) * s2;
      const glm::dvec3 view = -std::cos(theta_i) * n_eye + std::sin(theta_i) * u;
      const SnellRotation sr = snell_rotation_eye(eye, 2.5 * view, plane, eta);
      const glm::dvec3 x_expected = eye + (std::abs(dist) / std::cos(theta_i)) * view;
      EXPECT_LT(glm::length(sr.x - x_expected), 1e-9 * (1.0 + glm::length(x_expected)));
      EXPECT_NEAR(sr.incidence, theta_i, 1e-9);
      const double sin_t = std::sin(theta_i) / eta;
      if (sin_t > 1.0) {
        EXPECT_EQ(sr.status, SnellStatus::TotalInternalReflection);
        EXPECT_EQ(max_abs_diff(sr.rotation, glm::dmat4(1.0)), 0.0);
        ++tir;
        continue;
      }
      ASSERT_EQ(sr.status, SnellStatus::Ok);
      ++ok;
      const double theta_t = std::asin(sin_t);
      const glm::dvec3 t_expected = -std::cos(theta_t) * n_eye + std::sin(theta_t) * u;
      EXPECT_NEAR(sr.refraction, theta_t, 1e-9);
      EXPECT_NEAR(sr.angle, theta_i - theta_t, 1e-9);
      if (eta > 1.0) {
        EXPECT_GE(sr.angle, 0.0);
      }
      // A rigid motion about X.
      const glm::dmat3 r3(sr.rotation);
      EXPECT_LT(max_abs_diff(glm::transpose(r3) * r3, glm::dmat3(1.0)), 1e-13);
      EXPECT_NEAR(glm::determinant(r3), 1.0, 1e-13);
      EXPECT_LT(glm::length(apply(sr.rotation, sr.x) - sr.x), 1e-12 * (1.0 + glm::length(sr.x)));
      // The rotated eye: as far from X as the eye, looking at X along the refracted direction.
      const glm::dvec3 virt = apply(sr.rotation, eye);
      EXPECT_NEAR(glm::length(virt - sr.x), glm::length(eye - sr.x), 1e-11);
      EXPECT_LT(glm::length(glm::normalize(sr.x - virt) - t_expected), 1e-9);
      // The virtual camera = R * camera: its -Z axis is the refracted direction, through X.
      const glm::dvec3 right = glm::normalize(glm::cross(view, n_eye + 0.3 * u + glm::dvec3(0.01, 0.02, 0.03)));
      const glm::dvec3 up = glm::cross(right, view);
      const glm::dmat4 cam(glm::dvec4(right, 0), glm::dvec4(up, 0), glm::dvec4(-view, 0), glm::dvec4(eye, 1));
      const glm::dmat4 vcam = sr.rotation * cam;
      EXPECT_LT(glm::length(-xyz(vcam[2]) - t_expected), 1e-9);
      EXPECT_LT(glm::length(xyz(vcam[3]) - virt), 1e-12 * (1.0 + glm::length(virt)));
    }
  }
  EXPECT_GT(ok, 150);
  EXPECT_GT(tir, 5);
}

TEST(SpecularMath, SnellRotationReportsAMissedPlaneAndTakesAGivenPoint) {
  const glm::dvec4 plane{0, 0, 1, 0};
  const glm::dvec3 eye(0, 0, 4);
  EXPECT_EQ(snell_rotation_eye(eye, {0, 0.5, 1}, plane, 1.5).status, SnellStatus::MissesPlane);       // away
  EXPECT_EQ(snell_rotation_eye(eye, {1, 0, 0}, plane, 1.5).status, SnellStatus::MissesPlane);         // parallel
  EXPECT_EQ(snell_rotation_eye({0, 0, 0}, {0, 0, -1}, plane, 1.5).status, SnellStatus::MissesPlane);  // on it
  EXPECT_EQ(snell_rotation_about(eye, eye, plane, 1.5).status, SnellStatus::MissesPlane);
  // The fallback about the face centre (4, 0, 0): incidence 45 degrees, into glass.
  const SnellRotation sr = snell_rotation_about(eye, {4, 0, 0}, plane, 1.5);
  ASSERT_EQ(sr.status, SnellStatus::Ok);
  EXPECT_NEAR(sr.incidence, deg(45), 1e-15);
  const double theta_t = std::asin(std::sin(deg(45)) / 1.5);  // 28.13 degrees
  EXPECT_NEAR(sr.refraction, theta_t, 1e-15);
  // Rotation about the y axis (d x N_in = (1, 0, -1) x (0, 0, -1) / sqrt(2) / sin 45 = (0, 1, 0)).
  EXPECT_LT(glm::length(sr.axis - glm::dvec3(0, 1, 0)), 1e-15);
  const glm::dvec3 virt = apply(sr.rotation, eye);
  const glm::dvec3 expected =
      glm::dvec3(4, 0, 0) + std::sqrt(32.0) * glm::dvec3(-std::sin(theta_t), 0, std::cos(theta_t));
  EXPECT_LT(glm::length(virt - expected), 1e-13);
  // Normal incidence: no rotation at all.
  const SnellRotation straight = snell_rotation_eye(eye, {0, 0, -1}, plane, 1.5);
  ASSERT_EQ(straight.status, SnellStatus::Ok);
  EXPECT_EQ(max_abs_diff(straight.rotation, glm::dmat4(1.0)), 0.0);
  EXPECT_EQ(straight.angle, 0.0);
}

// ---- 2D projective maps ------------------------------------------------------------------------

// Four points on an ellipse at increasing angles are a convex quad; either orientation.
Quad2 random_convex_quad(Rng& rng) {
  for (;;) {
    std::array<double, 4> a;
    for (double& v : a) v = rng(0, 2 * kPi);
    std::sort(a.begin(), a.end());
    bool spread = a[3] - a[0] < 2 * kPi - 0.3;
    for (size_t i = 1; i < 4; ++i) spread = spread && a[i] - a[i - 1] > 0.3;
    if (!spread) continue;
    const glm::dvec2 c(rng(-500, 500), rng(-500, 500));
    const double rx = rng(1, 300), ry = rng(1, 300), rot = rng(0, kPi);
    Quad2 q;
    for (size_t i = 0; i < 4; ++i) {
      const glm::dvec2 e(rx * std::cos(a[i]), ry * std::sin(a[i]));
      q[i] = c + glm::dvec2(e.x * std::cos(rot) - e.y * std::sin(rot), e.x * std::sin(rot) + e.y * std::cos(rot));
    }
    if (rng(0, 1) < 0.5) std::swap(q[1], q[3]);
    return q;
  }
}

double extent(const Quad2& q) {
  double e = 0.0;
  for (const glm::dvec2& a : q)
    for (const glm::dvec2& b : q) e = std::max(e, glm::length(a - b));
  return e;
}

const Quad2 kSquare = {glm::dvec2(0, 0), glm::dvec2(1, 0), glm::dvec2(1, 1), glm::dvec2(0, 1)};

TEST(SpecularMath, AdjointInverts) {
  // Rows (1 2 3), (0 1 4), (5 6 0): det 1, inverse rows (-24 18 5), (20 -15 -4), (-5 4 1).
  const glm::dmat3 m = glm::transpose(glm::dmat3(1, 2, 3, 0, 1, 4, 5, 6, 0));
  const glm::dmat3 inv = glm::transpose(glm::dmat3(-24, 18, 5, 20, -15, -4, -5, 4, 1));
  EXPECT_EQ(max_abs_diff(adjoint(m), inv), 0.0);
  // Rows (2 0 0), (0 3 0), (0 0 4): adjugate diag(12, 8, 6).
  EXPECT_EQ(max_abs_diff(adjoint(glm::dmat3(glm::dvec3(2, 0, 0), glm::dvec3(0, 3, 0), glm::dvec3(0, 0, 4))),
                         glm::dmat3(glm::dvec3(12, 0, 0), glm::dvec3(0, 8, 0), glm::dvec3(0, 0, 6))),
            0.0);
  Rng rng;
  for (int k = 0; k < 100; ++k) {
    glm::dmat3 a;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) a[c][r] = rng(-10, 10);
    const double det = glm::determinant(a);
    EXPECT_LT(max_abs_diff(adjoint(a) * a, det * glm::dmat3(1.0)), 1e-11);
    EXPECT_LT(max_abs_diff(a * adjoint(a), det * glm::dmat3(1.0)), 1e-11);
  }
}

TEST(SpecularMath, QuadToQuadSendsCornersToCorners) {
  Rng rng;
  for (int k = 0; k < 200; ++k) {
    const Quad2 src = random_convex_quad(rng), dst = random_convex_quad(rng);
    const std::optional<glm::dmat3> h = quad_to_quad(src, dst);
    ASSERT_TRUE(h.has_value());
    const double tol = 1e-9 * extent(dst);
    for (size_t i = 0; i < 4; ++i) EXPECT_LT(glm::length(apply_homography(*h, src[i]) - dst[i]), tol) << i;
    // w' = 1 at src[0] and positive inside the convex quad (clip space needs w > 0).
    EXPECT_NEAR((*h * glm::dvec3(src[0], 1.0)).z, 1.0, 1e-9);
    const glm::dvec2 mid = 0.25 * (src[0] + src[1] + src[2] + src[3]);
    EXPECT_GT((*h * glm::dvec3(mid, 1.0)).z, 0.0);
    for (size_t i = 0; i < 4; ++i) EXPECT_GT((*h * glm::dvec3(0.9 * src[i] + 0.1 * mid, 1.0)).z, 0.0);
  }
}

TEST(SpecularMath, SquareToQuadMatchesAPerspectiveProjectedSquare) {
  // A unit square in 3D, tilted away from a pinhole camera at the origin looking down -z: its
  // image is a trapezoid-like quad, and the projection (u, v) -> image is a homography, so the
  // square-to-quad map fixed by the four corners must agree with it inside the square as well.
  const glm::dvec3 origin(-0.5, -1.0, -3.0), eu(0.96, 0.0, -0.28), ev(0.0, 0.8, -0.6);
  auto project = [&](double u, double v) {
    const glm::dvec3 p = origin + u * eu + v * ev;
    return glm::dvec2(p.x / -p.z, p.y / -p.z) * 400.0 + glm::dvec2(320, 240);
  };
  const Quad2 trap = {project(0, 0), project(1, 0), project(1, 1), project(0, 1)};
  const std::optional<glm::dmat3> m = square_to_quad(trap);
  ASSERT_TRUE(m.has_value());
  EXPECT_GT(std::abs((*m)[0].z), 0.05);  // g and h: a perspective map, not affine
  EXPECT_GT(std::abs((*m)[1].z), 0.05);
  for (double u = 0.0; u <= 1.0; u += 0.125)
    for (double v = 0.0; v <= 1.0; v += 0.125)
      EXPECT_LT(glm::length(apply_homography(*m, {u, v}) - project(u, v)), 1e-9 * 400.0) << u << " " << v;
  // And the trapezoid back to the square.
  const std::optional<glm::dmat3> back = quad_to_square(trap);
  ASSERT_TRUE(back.has_value());
  EXPECT_LT(glm::length(apply_homography(*back, project(0.3, 0.7)) - glm::dvec2(0.3, 0.7)), 1e-12);
  // Trapezoid to trapezoid through quad_to_quad: the same surface seen by two cameras.
  auto project2 = [&](double u, double v) {
    const glm::dvec3 p = origin + u * eu + v * ev + glm::dvec3(0.4, 0.1, -0.5);
    return glm::dvec2(p.x / -p.z, p.y / -p.z) * 300.0 + glm::dvec2(100, 50);
  };
  const Quad2 trap2 = {project2(0, 0), project2(1, 0), project2(1, 1), project2(0, 1)};
  const std::optional<glm::dmat3> h = quad_to_quad(trap, trap2);
  ASSERT_TRUE(h.has_value());
  EXPECT_LT(glm::length(apply_homography(*h, project(0.6, 0.2)) - project2(0.6, 0.2)), 1e-9 * 300.0);
}

TEST(SpecularMath, QuadToSquareInvertsSquareToQuad) {
  Rng rng;
  for (int k = 0; k < 100; ++k) {
    const Quad2 q = random_convex_quad(rng);
    const glm::dmat3 m = *square_to_quad(q);
    const glm::dmat3 inv = *quad_to_square(q);
    for (const glm::dmat3& p : {inv * m, m * inv}) {
      ASSERT_NE(p[2][2], 0.0);
      EXPECT_LT(max_abs_diff(p * (1.0 / p[2][2]), glm::dmat3(1.0)), 1e-9);
    }
    for (size_t i = 0; i < 4; ++i) EXPECT_LT(glm::length(apply_homography(inv, q[i]) - kSquare[i]), 1e-9);
  }
}

TEST(SpecularMath, ParallelogramsAreAffineAndDegenerateQuadsAreEmpty) {
  const Quad2 para = {glm::dvec2(1, 1), glm::dvec2(5, 2), glm::dvec2(7, 6), glm::dvec2(3, 5)};
  const glm::dmat3 m = *square_to_quad(para);
  EXPECT_EQ(m[0].z, 0.0);  // g
  EXPECT_EQ(m[1].z, 0.0);  // h
  EXPECT_EQ(m[2].z, 1.0);  // i
  // Affine: the square's centre goes to the parallelogram's centre, (u, v) -> q0 + u e1 + v e3.
  EXPECT_LT(glm::length(apply_homography(m, {0.5, 0.5}) - glm::dvec2(4, 3.5)), 1e-15);
  EXPECT_LT(glm::length(apply_homography(m, {0.25, 0.75}) - glm::dvec2(1 + 1 + 1.5, 1 + 0.25 + 3)), 1e-14);
  // Three collinear corners, a repeated corner, a point, a NaN: no projective map.
  const Quad2 collinear = {glm::dvec2(0, 0), glm::dvec2(1, 1), glm::dvec2(2, 2), glm::dvec2(0, 3)};
  const Quad2 collinear2 = {glm::dvec2(0, 0), glm::dvec2(4, 0), glm::dvec2(1, 2), glm::dvec2(2, 0)};
  const Quad2 repeated = {glm::dvec2(0, 0), glm::dvec2(1, 0), glm::dvec2(1, 0), glm::dvec2(0, 1)};
  const Quad2 point = {glm::dvec2(3, 3), glm::dvec2(3, 3), glm::dvec2(3, 3), glm::dvec2(3, 3)};
  const Quad2 nan = {glm::dvec2(0, 0), glm::dvec2(1, 0), glm::dvec2(1, std::nan("")), glm::dvec2(0, 1)};
  for (const Quad2& q : {collinear, collinear2, repeated, point, nan}) {
    EXPECT_FALSE(square_to_quad(q).has_value());
    EXPECT_FALSE(quad_to_square(q).has_value());
    EXPECT_FALSE(quad_to_quad(q, kSquare).has_value());
    EXPECT_FALSE(quad_to_quad(kSquare, q).has_value());
  }
  // Nearly but not quite collinear (in pixel units) still has a map, corners exact.
  const Quad2 thin = {glm::dvec2(0, 0), glm::dvec2(1000, 0), glm::dvec2(1000, 1e-3), glm::dvec2(0, 1e-3)};
  const std::optional<glm::dmat3> t = quad_to_quad(kSquare, thin);
  ASSERT_TRUE(t.has_value());
  for (size_t i = 0; i < 4; ++i) EXPECT_LT(glm::length(apply_homography(*t, kSquare[i]) - thin[i]), 1e-9);
  // A non-convex quad (no three corners collinear) has one too.
  const Quad2 dart = {glm::dvec2(0, 0), glm::dvec2(4, 1), glm::dvec2(1, 1), glm::dvec2(1, 4)};
  const std::optional<glm::dmat3> dm = square_to_quad(dart);
  ASSERT_TRUE(dm.has_value());
  for (size_t i = 0; i < 4; ++i) EXPECT_LT(glm::length(apply_homography(*dm, kSquare[i]) - dart[i]), 1e-12);
}

// ---- the refraction correction -----------------------------------------------------------------

TEST(SpecularMath, Homography4x4WarpsClipCoordinatesAndZeroesDepth) {
  Rng rng;
  const Quad2 ndc_square = {glm::dvec2(-1, -1), glm::dvec2(1, -1), glm::dvec2(1, 1), glm::dvec2(-1, 1)};
  const glm::dmat4 proj = glm::perspective(deg(50), 4.0 / 3.0, 0.5, 40.0);
  for (int k = 0; k < 50; ++k) {
    Quad2 dst;
    for (size_t i = 0; i < 4; ++i) dst[i] = ndc_square[i] * rng(0.5, 1.0) + glm::dvec2(rng(-0.2, 0.2), rng(-0.2, 0.2));
    const glm::dmat3 h = *quad_to_quad(ndc_square, dst);
    const glm::dmat4 h4 = homography_4x4_zero_z(h);
    // Clip coordinates with w > 0.
    const glm::dvec4 clip(rng(-3, 3), rng(-3, 3), rng(-3, 3), rng(0.5, 3));
    const glm::dvec4 out = h4 * clip;
    EXPECT_EQ(out.z, 0.0);
    const glm::dvec2 expected = apply_homography(h, glm::dvec2(clip.x, clip.y) / clip.w);
    EXPECT_LT(glm::length(glm::dvec2(out.x, out.y) / out.w - expected), 1e-12 * (1.0 + glm::length(expected)));
    // Premultiplied onto a projection: an eye-space point lands where H sends its NDC image.
    const glm::dvec4 eye_pt(rng(-2, 2), rng(-2, 2), rng(-20, -1), 1.0);
    const glm::dvec4 c0 = proj * eye_pt;
    const glm::dvec4 c1 = (h4 * proj) * eye_pt;
    EXPECT_EQ(c1.z, 0.0);
    const glm::dvec2 ndc0 = glm::dvec2(c0.x, c0.y) / c0.w;
    if (std::abs(ndc0.x) < 1.0 && std::abs(ndc0.y) < 1.0) {
      EXPECT_GT(c1.w, 0.0);  // inside the warped square the warp keeps w positive
      EXPECT_LT(glm::length(glm::dvec2(c1.x, c1.y) / c1.w - apply_homography(h, ndc0)), 1e-12);
    }
  }
  // The layout of appendix A: H's third column (c f i) is the 4x4's w column, z row and column 0.
  const glm::dmat3 h(glm::dvec3(1, 2, 3), glm::dvec3(4, 5, 6), glm::dvec3(7, 8, 9));
  const glm::dmat4 h4 = homography_4x4_zero_z(h);
  const glm::dmat4 expected(glm::dvec4(1, 2, 0, 3), glm::dvec4(4, 5, 0, 6), glm::dvec4(0, 0, 0, 0),
                            glm::dvec4(7, 8, 0, 9));
  EXPECT_EQ(max_abs_diff(h4, expected), 0.0);
}

TEST(SpecularMath, WindowAndNdcHomographies) {
  const double x = 10, y = 20, w = 640, h = 480;
  const glm::dmat3 to_ndc = window_to_ndc(x, y, w, h);
  const glm::dmat3 to_win = ndc_to_window(x, y, w, h);
  EXPECT_LT(glm::length(apply_homography(to_ndc, {10, 20}) - glm::dvec2(-1, -1)), 1e-15);
  EXPECT_LT(glm::length(apply_homography(to_ndc, {650, 500}) - glm::dvec2(1, 1)), 1e-15);
  EXPECT_LT(glm::length(apply_homography(to_ndc, {330, 260}) - glm::dvec2(0, 0)), 1e-15);
  EXPECT_LT(max_abs_diff(to_win * to_ndc, glm::dmat3(1.0)), 1e-15);
  // ndc_to_window is raster/setup.cpp's to_window: x + (nx + 1) * 0.5 * width.
  const glm::dvec2 nd(0.3, -0.7);
  EXPECT_LT(glm::length(apply_homography(to_win, nd) - glm::dvec2(x + (nd.x + 1) * 0.5 * w, y + (nd.y + 1) * 0.5 * h)),
            1e-12);
  // A window-space homography between two projected faces, turned into NDC and back.
  const Quad2 src_w = {glm::dvec2(100, 100), glm::dvec2(400, 120), glm::dvec2(380, 350), glm::dvec2(90, 300)};
  const Quad2 dst_w = {glm::dvec2(150, 80), glm::dvec2(420, 90), glm::dvec2(460, 380), glm::dvec2(120, 360)};
  const glm::dmat3 hw = *quad_to_quad(src_w, dst_w);
  const glm::dmat3 hn = window_homography_to_ndc(hw, x, y, w, h);
  for (size_t i = 0; i < 4; ++i) {
    const glm::dvec2 s(2 * (src_w[i].x - x) / w - 1, 2 * (src_w[i].y - y) / h - 1);
    const glm::dvec2 d(2 * (dst_w[i].x - x) / w - 1, 2 * (dst_w[i].y - y) / h - 1);
    EXPECT_LT(glm::length(apply_homography(hn, s) - d), 1e-12);
  }
  EXPECT_LT(max_abs_diff(to_win * hn * to_ndc, hw), 1e-9);
  EXPECT_THROW(window_to_ndc(0, 0, 0, 10), Error);
  EXPECT_THROW(ndc_to_window(0, 0, 10, -1), Error);
}

}  // namespace
}  // namespace onyx
