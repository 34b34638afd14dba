// techniques/ward_brdf: the BRDFs and lobes are checked against formulas written in angles
// (spherical law of cosines for the half vector and the mirror direction) rather than the code's
// vectors; the albedos are integrated numerically over the hemisphere; the fitter is checked on
// synthetic Phong data with known parameters and against the small-angle limit of the Gaussian.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "framebuffer/error.hpp"
#include "raster/ward_brdf.hpp"

namespace onyx {
namespace {

constexpr double kPi = std::numbers::pi;
double deg(double d) { return d * kPi / 180.0; }

const glm::dvec3 kN{0.0, 0.0, 1.0};

// l at (theta_i, azimuth 0), v at (theta_o, azimuth phi).
struct Config {
  double ti, to, phi;
};
const Config kConfigs[] = {{deg(0), deg(0), 0.0},        {deg(30), deg(30), kPi},     {deg(30), deg(25), kPi},
                           {deg(45), deg(50), deg(170)}, {deg(60), deg(10), deg(90)}, {deg(75), deg(70), deg(200)},
                           {deg(20), deg(80), deg(30)},  {deg(85), deg(84), kPi}};

glm::dvec3 dir(double theta, double phi) {
  // Written out here rather than calling direction_from_angles.
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// cos of the angle between l and v (spherical law of cosines).
double cos_gamma(const Config& c) {
  return std::cos(c.ti) * std::cos(c.to) + std::sin(c.ti) * std::sin(c.to) * std::cos(c.phi);
}
// |l + v|^2 = 2 + 2 cos gamma; n.(l + v) = cos ti + cos to; cos delta is their ratio.
double cos_delta(const Config& c) { return (std::cos(c.ti) + std::cos(c.to)) / std::sqrt(2.0 + 2.0 * cos_gamma(c)); }
double tan2(double cosd) { return 1.0 / (cosd * cosd) - 1.0; }

double ward_by_angles(const Config& c, double alpha) {
  return std::exp(-tan2(cos_delta(c)) / (alpha * alpha)) /
         (4.0 * kPi * alpha * alpha * std::sqrt(std::cos(c.ti) * std::cos(c.to)));
}
double bounded_by_angles(const Config& c, double alpha) {
  const double hh = 2.0 + 2.0 * cos_gamma(c), hn = std::cos(c.ti) + std::cos(c.to);
  return std::exp(-tan2(cos_delta(c)) / (alpha * alpha)) * hh / (kPi * alpha * alpha * std::pow(hn, 4.0));
}

TEST(WardBrdf, MatchesAngleFormulas) {
  for (const Config& c : kConfigs) {
    const glm::dvec3 l = dir(c.ti, 0.0), v = dir(c.to, c.phi);
    for (double alpha : {0.05, 0.15, 0.4}) {
      const double w = ward_by_angles(c, alpha), b = bounded_by_angles(c, alpha);
      EXPECT_NEAR(ward_brdf(kN, l, v, alpha), w, 1e-10 * std::max(w, 1e-300) + 1e-300) << c.ti << " " << c.to;
      EXPECT_NEAR(ward_brdf(kN, l, v, alpha, 0.3), 0.3 * w, 1e-10 * w + 1e-300);
      EXPECT_NEAR(ward_bounded_brdf(kN, l, v, alpha), b, 1e-10 * b + 1e-300);
      const double delta = std::acos(std::min(cos_delta(c), 1.0));
      EXPECT_NEAR(half_vector_angle(c.ti, c.to, c.phi), delta, 1e-7);
      EXPECT_NEAR(ward_full_gaussian(c.ti, c.to, delta, alpha), w, 1e-6 * w + 1e-300);
      EXPECT_NEAR(ward_simplified_gaussian(delta, alpha) / std::sqrt(std::cos(c.ti) * std::cos(c.to)), w,
                  1e-6 * w + 1e-300);
    }
  }
}

TEST(WardBrdf, SpecialValues) {
  // Normal incidence and view: both forms are 1 / (4 pi alpha^2).
  for (double alpha : {0.05, 0.2, 0.5}) {
    const double peak = 1.0 / (4.0 * kPi * alpha * alpha);
    EXPECT_NEAR(ward_brdf(kN, kN, kN, alpha), peak, 1e-12 * peak);
    EXPECT_NEAR(ward_bounded_brdf(kN, kN, kN, alpha), peak, 1e-12 * peak);
    EXPECT_NEAR(ward_simplified_gaussian(0.0, alpha), peak, 1e-12 * peak);
  }
  // In the plane of incidence on opposite sides, delta = |ti - to| / 2.
  EXPECT_NEAR(half_vector_angle(deg(40), deg(20), kPi), deg(10), 1e-12);
  EXPECT_NEAR(half_vector_angle(deg(10), deg(70), kPi), deg(30), 1e-12);
  // Same side: delta = (ti + to) / 2.
  EXPECT_NEAR(half_vector_angle(deg(10), deg(30), 0.0), deg(20), 1e-12);
  // Below the horizon: 0.
  const glm::dvec3 below = dir(deg(100), 0.0), up = dir(deg(20), kPi);
  EXPECT_EQ(ward_brdf(kN, below, up, 0.2), 0.0);
  EXPECT_EQ(ward_bounded_brdf(kN, up, below, 0.2), 0.0);
  EXPECT_EQ(phong_lobe(kN, below, up, 1.0, 10.0), 0.0);
  EXPECT_EQ(blinn_lobe(kN, below, up, 1.0, 10.0), 0.0);
  EXPECT_THROW(ward_brdf(kN, kN, kN, 0.0), Error);
  EXPECT_THROW(ward_simplified_gaussian(0.1, -1.0), Error);
  EXPECT_THROW(phong_lobe(kN, kN, kN, 1.0, -2.0), Error);
  EXPECT_NEAR(glm::length(direction_from_angles(0.7, 2.1) - dir(0.7, 2.1)), 0.0, 1e-15);
}

TEST(WardBrdf, PhongAndBlinnLobes) {
  for (const Config& c : kConfigs) {
    const glm::dvec3 l = dir(c.ti, 0.0), v = dir(c.to, c.phi);
    // The mirror of l is at (ti, azimuth pi): R.V by the law of cosines with azimuth phi - pi.
    const double rv = std::cos(c.ti) * std::cos(c.to) - std::sin(c.ti) * std::sin(c.to) * std::cos(c.phi);
    for (double e : {1.0, 8.0, 64.0}) {
      const double phong = 0.7 * std::pow(std::max(rv, 0.0), e);
      const double blinn = 0.7 * std::pow(cos_delta(c), e);
      EXPECT_NEAR(phong_lobe(kN, l, v, 0.7, e), phong, 1e-12);
      EXPECT_NEAR(blinn_lobe(kN, l, v, 0.7, e), blinn, 1e-12);
    }
  }
}

// Directional albedo: integral over the outgoing hemisphere of f cos(theta_o), midpoint rule in
// theta_o and phi (phi over [0, pi], doubled: both BRDFs are symmetric in the plane of incidence).
template <class F>
double albedo(F f, double theta_i, double alpha) {
  const int nt = 1200, np = 480;
  const double dt = (kPi / 2.0) / nt, dp = kPi / np;
  const glm::dvec3 l = dir(theta_i, 0.0);
  double sum = 0.0;
  for (int i = 0; i < nt; ++i) {
    const double t = (i + 0.5) * dt;
    const double jac = std::cos(t) * std::sin(t) * dt * dp;
    for (int j = 0; j < np; ++j) sum += f(kN, l, dir(t, (j + 0.5) * dp), alpha, 1.0) * jac;
  }
  return 2.0 * sum;
}

TEST(WardBrdf, BoundedAlbedoAtMostOneWard1992Exceeds) {
  const double incidences[] = {deg(0), deg(30), deg(60), deg(80), deg(89), deg(89.9)};
  for (double alpha : {0.05, 0.1, 0.2, 0.35, 0.5}) {
    for (double ti : incidences) {
      const double ab = albedo(ward_bounded_brdf, ti, alpha);
      const double aw = albedo(ward_brdf, ti, alpha);
      std::printf("alpha %.2f theta_i %4.1f deg: albedo bounded %.4f, ward 1992 %.4f\n", alpha, ti * 180.0 / kPi, ab,
                  aw);
      EXPECT_LE(ab, 1.0 + 1e-3) << "alpha " << alpha << " theta_i " << ti;
      EXPECT_GT(ab, 0.4);
      // Ward 1992 for a smooth surface: the lobe is about the mirror direction, where
      // f cos(theta_o) dw_o = exp(.) / (pi alpha^2) cos(theta_i) dw_h (dw_o = 4 (v.h) dw_h, h = n),
      // and the Beckmann-like exp(.) / (pi alpha^2) integrates to ~1 over dw_h: albedo ~ cos(theta_i).
      if (alpha == 0.05 && ti <= deg(60)) {
        EXPECT_NEAR(aw, std::cos(ti), 0.02) << ti;
      }
      // ... and near grazing the 1 / sqrt(cos(theta_i)) factor wins: above 1 for rough surfaces.
      if (alpha >= 0.35 && ti == deg(89.9)) {
        EXPECT_GT(aw, 1.0) << "Ward 1992, alpha " << alpha;
      }
    }
  }
  // It diverges as 1 / sqrt(cos(theta_i)): ten times closer to the horizon, ~sqrt(10) times the albedo.
  const double a1 = albedo(ward_brdf, deg(89.9), 0.5), a2 = albedo(ward_brdf, deg(89.99), 0.5);
  EXPECT_NEAR(a2 / a1, std::sqrt(std::cos(deg(89.9)) / std::cos(deg(89.99))), 0.1);
  EXPECT_GT(a2, 4.0);
  EXPECT_LE(albedo(ward_bounded_brdf, deg(89.99), 0.5), 1.0 + 1e-3);
}

TEST(WardFit, RecoversSyntheticPhong) {
  struct Case {
    double k_s, n;
    bool cos_factor;
  };
  for (const Case& c :
       {Case{3.7, 42.0, false}, Case{150.0, 2000.0, false}, Case{0.8, 3.0, true}, Case{25.0, 300.0, true}}) {
    // The fit grid's geometry, with the values replaced by a Phong (half-vector) lobe.
    std::vector<LobeSample> s = ward_fit_samples(0.1, WardFitVariant::RenderingEquation);
    for (LobeSample& x : s) {
      if (!c.cos_factor) x.factor = 1.0;
      x.value = c.k_s * x.factor * std::pow(x.cos_delta, c.n);
    }
    const PhongFit f = fit_phong_lobe(s);
    EXPECT_NEAR(f.k_s, c.k_s, 0.01 * c.k_s);
    EXPECT_NEAR(f.n, c.n, 0.01 * c.n);
    EXPECT_LT(f.relative_rms, 1e-4);
    EXPECT_EQ(f.samples, static_cast<int>(s.size()));
  }
  EXPECT_THROW(fit_phong_lobe({}), Error);
}

std::vector<double> sweep() {
  std::vector<double> a;
  for (int i = 0; i < 15; ++i) a.push_back(0.02 + (0.6 - 0.02) * i / 14.0);
  return a;
}

TEST(WardFit, ResidualsFiniteAndExponentFallsWithAlpha) {
  for (WardFitVariant v :
       {WardFitVariant::SimplifiedGaussian, WardFitVariant::FullGaussian, WardFitVariant::RenderingEquation}) {
    double last_n = 1e300;
    for (double alpha : sweep()) {
      const PhongFit f = fit_phong_to_ward(alpha, v);
      std::printf("%-20s alpha %.3f: k_s %10.4f  n %10.3f  chi2 %.4g  rms %.4g  rel %.4f\n",
                  std::string(to_string(v)).c_str(), alpha, f.k_s, f.n, f.chi_square, f.rms, f.relative_rms);
      EXPECT_TRUE(std::isfinite(f.chi_square) && std::isfinite(f.rms) && std::isfinite(f.relative_rms));
      EXPECT_GE(f.relative_rms, 0.0);
      EXPECT_LT(f.relative_rms, 1.0);
      EXPECT_GT(f.k_s, 0.0);
      EXPECT_LT(f.n, last_n) << to_string(v) << " alpha " << alpha;
      last_n = f.n;
    }
  }
}

TEST(WardFit, SimplifiedMatchesSmallAngleLimit) {
  // For small delta, tan^2 d ~ d^2 and cos^n d ~ exp(-n d^2 / 2): n ~ 2 / alpha^2 and
  // k_s ~ 1 / (4 pi alpha^2), the Gaussian's peak. The fit is close to exact for smooth surfaces.
  for (double alpha : {0.02, 0.05, 0.1}) {
    const PhongFit f = fit_phong_to_ward(alpha, WardFitVariant::SimplifiedGaussian);
    EXPECT_NEAR(f.n * alpha * alpha, 2.0, 0.1) << alpha;
    const double peak = 1.0 / (4.0 * kPi * alpha * alpha);
    EXPECT_NEAR(f.k_s, peak, 0.02 * peak) << alpha;
    EXPECT_LT(f.relative_rms, 0.02) << alpha;
  }
}

}  // namespace
}  // namespace onyx
