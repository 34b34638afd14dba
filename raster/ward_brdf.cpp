#include "raster/ward_brdf.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <numbers>
#include <utility>
#include <vector>

#include "framebuffer/error.hpp"

namespace onyx {
namespace {

constexpr double kPi = std::numbers::pi;

void check_alpha(const char* call, double alpha) {
  if (!(std::isfinite(alpha) && alpha > 0.0))
    throw Error(std::string(call) + ": alpha = " + std::to_string(alpha) + " must be finite and > 0");
}

void check_exponent(const char* call, double exponent) {
  if (!(std::isfinite(exponent) && exponent >= 0.0))
    throw Error(std::string(call) + ": exponent = " + std::to_string(exponent) + " must be finite and >= 0");
}

// tan^2 of the angle between n and h from the unnormalised h: (|h|^2 - (h.n)^2) / (h.n)^2.
double tan2_delta(const glm::dvec3& n, const glm::dvec3& h) {
  const double hn = glm::dot(h, n);
  return std::max(glm::dot(h, h) - hn * hn, 0.0) / (hn * hn);
}

// Chi-square of the best k_s at exponent n, and that k_s.
struct Trial {
  double n, k_s, chi_square;
};

Trial trial(const std::vector<LobeSample>& s, const std::vector<double>& log_cos, double sum_wyy, double n) {
  double sum_wyg = 0.0, sum_wgg = 0.0;
  for (size_t j = 0; j < s.size(); ++j) {
    const double g = s[j].factor * std::exp(n * log_cos[j]);
    sum_wyg += s[j].weight * s[j].value * g;
    sum_wgg += s[j].weight * g * g;
  }
  if (!(sum_wgg > 0.0)) return {n, 0.0, sum_wyy};
  const double k_s = sum_wyg / sum_wgg;
  // sum w (y - k g)^2 expanded at the optimum; clamp the rounding below 0.
  return {n, k_s, std::max(sum_wyy - k_s * sum_wyg, 0.0)};
}

}  // namespace

// ---- the BRDFs -----------------------------------------------------------------------------

double ward_brdf(const glm::dvec3& n, const glm::dvec3& l, const glm::dvec3& v, double alpha, double rho_s) {
  check_alpha("ward_brdf", alpha);
  const double ci = glm::dot(n, l), co = glm::dot(n, v);
  if (ci <= 0.0 || co <= 0.0) return 0.0;
  const double a2 = alpha * alpha;
  return rho_s * std::exp(-tan2_delta(n, l + v) / a2) / (4.0 * kPi * a2 * std::sqrt(ci * co));
}

double ward_bounded_brdf(const glm::dvec3& n, const glm::dvec3& l, const glm::dvec3& v, double alpha, double rho_s) {
  check_alpha("ward_bounded_brdf", alpha);
  if (glm::dot(n, l) <= 0.0 || glm::dot(n, v) <= 0.0) return 0.0;
  const glm::dvec3 h = l + v;
  const double hn = glm::dot(h, n), a2 = alpha * alpha;
  const double hn2 = hn * hn;
  return rho_s * std::exp(-tan2_delta(n, h) / a2) * glm::dot(h, h) / (kPi * a2 * hn2 * hn2);
}

double ward_simplified_gaussian(double delta, double alpha) {
  check_alpha("ward_simplified_gaussian", alpha);
  const double t = std::tan(delta), a2 = alpha * alpha;
  return std::exp(-t * t / a2) / (4.0 * kPi * a2);
}

double ward_full_gaussian(double theta_i, double theta_o, double delta, double alpha) {
  check_alpha("ward_full_gaussian", alpha);
  const double ci = std::cos(theta_i), co = std::cos(theta_o);
  if (ci <= 0.0 || co <= 0.0) return 0.0;
  return ward_simplified_gaussian(delta, alpha) / std::sqrt(ci * co);
}

double half_vector_angle(double theta_i, double theta_o, double phi) {
  // l + v with l = (sin ti, 0, cos ti), v = (sin to cos phi, sin to sin phi, cos to).
  const double hx = std::sin(theta_i) + std::sin(theta_o) * std::cos(phi);
  const double hy = std::sin(theta_o) * std::sin(phi);
  const double hz = std::cos(theta_i) + std::cos(theta_o);
  return std::atan2(std::hypot(hx, hy), hz);
}

glm::dvec3 direction_from_angles(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// ---- the hardware lobes --------------------------------------------------------------------

double phong_lobe(const glm::dvec3& n, const glm::dvec3& l, const glm::dvec3& v, double k_s, double exponent) {
  check_exponent("phong_lobe", exponent);
  const double nl = glm::dot(n, l);
  if (nl <= 0.0) return 0.0;
  const glm::dvec3 r = 2.0 * nl * n - l;
  return k_s * std::pow(std::max(glm::dot(r, v), 0.0), exponent);
}

double blinn_lobe(const glm::dvec3& n, const glm::dvec3& l, const glm::dvec3& v, double k_s, double exponent) {
  check_exponent("blinn_lobe", exponent);
  if (glm::dot(n, l) <= 0.0) return 0.0;
  const glm::dvec3 h = l + v;
  const double len = glm::length(h);
  if (len == 0.0) return 0.0;  // l = -v: no half vector
  return k_s * std::pow(std::max(glm::dot(n, h) / len, 0.0), exponent);
}

// ---- the fits ------------------------------------------------------------------------------

PhongFit fit_phong_lobe(const std::vector<LobeSample>& samples, double n_min, double n_max) {
  if (samples.empty()) throw Error("fit_phong_lobe: no samples");
  if (!(n_min > 0.0 && n_max > n_min && std::isfinite(n_max)))
    throw Error("fit_phong_lobe: need 0 < n_min < n_max, got [" + std::to_string(n_min) + ", " + std::to_string(n_max) +
                "]");
  std::vector<double> log_cos(samples.size());
  double sum_w = 0.0, sum_wyy = 0.0, sum_wf = 0.0;
  for (size_t j = 0; j < samples.size(); ++j) {
    const LobeSample& s = samples[j];
    if (!(std::isfinite(s.value) && std::isfinite(s.factor) && s.weight >= 0.0 && s.cos_delta >= 0.0 &&
          s.cos_delta <= 1.0))
      throw Error("fit_phong_lobe: sample " + std::to_string(j) + " is invalid (cos_delta " +
                  std::to_string(s.cos_delta) + ", value " + std::to_string(s.value) + ")");
    log_cos[j] = std::log(s.cos_delta);  // -inf at cos_delta = 0: exp(n * -inf) = 0 for n > 0
    sum_w += s.weight;
    sum_wyy += s.weight * s.value * s.value;
    if (s.cos_delta > 0.0) sum_wf += s.weight * s.factor * s.factor;
  }
  if (!(sum_wf > 0.0)) throw Error("fit_phong_lobe: every sample's model term is 0 (cos_delta or factor or weight)");

  // Coarse scan in log n (ratio ~1.1 per step), then golden section on the bracket around the
  // best scan point. chi-square(n) is smooth; the bracket holds its minimum unless the minimum
  // is at a scan end, which is then returned as is.
  const int scan = 200;
  const double lo = std::log(n_min), hi = std::log(n_max);
  auto at = [&](double log_n) { return trial(samples, log_cos, sum_wyy, std::exp(log_n)); };
  int best = 0;
  Trial best_trial = at(lo);
  for (int k = 1; k <= scan; ++k) {
    const Trial t = at(lo + (hi - lo) * k / scan);
    if (t.chi_square < best_trial.chi_square) {
      best = k;
      best_trial = t;
    }
  }
  double a = lo + (hi - lo) * std::max(best - 1, 0) / scan;
  double b = lo + (hi - lo) * std::min(best + 1, scan) / scan;
  const double gr = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = b - gr * (b - a), x2 = a + gr * (b - a);
  Trial t1 = at(x1), t2 = at(x2);
  for (int it = 0; it < 100 && b - a > 1e-13; ++it) {
    if (t1.chi_square <= t2.chi_square) {
      b = x2;
      x2 = x1;
      t2 = t1;
      x1 = b - gr * (b - a);
      t1 = at(x1);
    } else {
      a = x1;
      x1 = x2;
      t1 = t2;
      x2 = a + gr * (b - a);
      t2 = at(x2);
    }
  }
  for (const Trial& t : {t1, t2})
    if (t.chi_square < best_trial.chi_square) best_trial = t;

  PhongFit fit;
  fit.k_s = best_trial.k_s;
  fit.n = best_trial.n;
  fit.chi_square = best_trial.chi_square;
  fit.rms = sum_w > 0.0 ? std::sqrt(best_trial.chi_square / sum_w) : 0.0;
  fit.relative_rms = sum_wyy > 0.0 ? std::sqrt(best_trial.chi_square / sum_wyy) : 0.0;
  fit.samples = static_cast<int>(samples.size());
  return fit;
}

std::vector<LobeSample> ward_fit_samples(double alpha, WardFitVariant variant, const FitGrid& grid) {
  check_alpha("ward_fit_samples", alpha);
  if (grid.steps < 2 || grid.azimuth_steps < 1 || !(grid.theta_max > 0.0 && grid.theta_max < kPi / 2.0))
    throw Error("ward_fit_samples: grid needs steps >= 2, azimuth_steps >= 1, 0 < theta_max < pi/2 (got " +
                std::to_string(grid.steps) + ", " + std::to_string(grid.azimuth_steps) + ", " +
                std::to_string(grid.theta_max) + ")");
  std::vector<LobeSample> out;
  out.reserve(static_cast<size_t>(grid.steps) * static_cast<size_t>(grid.steps) *
              static_cast<size_t>(grid.azimuth_steps));
  for (int a = 0; a < grid.azimuth_steps; ++a) {
    // azimuth_steps = 1: pi only; otherwise 0 .. pi inclusive.
    const double phi = grid.azimuth_steps == 1 ? kPi : kPi * a / (grid.azimuth_steps - 1);
    for (int i = 0; i < grid.steps; ++i) {
      const double ti = grid.theta_max * i / (grid.steps - 1);
      for (int o = 0; o < grid.steps; ++o) {
        const double to = grid.theta_max * o / (grid.steps - 1);
        const double delta = half_vector_angle(ti, to, phi);
        LobeSample s;
        s.cos_delta = std::clamp(std::cos(delta), 0.0, 1.0);
        switch (variant) {
          case WardFitVariant::SimplifiedGaussian: s.value = ward_simplified_gaussian(delta, alpha); break;
          case WardFitVariant::FullGaussian: s.value = ward_full_gaussian(ti, to, delta, alpha); break;
          case WardFitVariant::RenderingEquation:
            s.value = ward_full_gaussian(ti, to, delta, alpha) * std::cos(ti);
            s.factor = grid.phong_carries_cos ? std::cos(ti) : 1.0;
            break;
        }
        out.push_back(s);
      }
    }
  }
  return out;
}

PhongFit fit_phong_to_ward(double alpha, WardFitVariant variant, const FitGrid& grid) {
  return fit_phong_lobe(ward_fit_samples(alpha, variant, grid));
}

const std::vector<PhongFitEntry>& phong_fit_table() {
  static const std::vector<PhongFitEntry> table = [] {
    std::vector<PhongFitEntry> t;
    const FitGrid grid = phong_fit_table_grid();
    const double lo = std::log(0.02), hi = std::log(1.0);
    for (int i = 0; i < kPhongFitTableSize; ++i) {
      PhongFitEntry e;
      e.alpha = std::exp(lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(kPhongFitTableSize - 1));
      e.fit = fit_phong_to_ward(e.alpha, WardFitVariant::RenderingEquation, grid);
      t.push_back(e);
    }
    return t;
  }();
  return table;
}

FitGrid phong_fit_table_grid() {
  FitGrid grid;
  grid.steps = 61;  // a 1.4 / 60 rad grid: the fits are within 1% of the default grid's, 5 times faster
  grid.phong_carries_cos = false;
  return grid;
}

const std::vector<PhongFitEntry>& phong_fit_table(double max_exponent) {
  if (!(max_exponent < std::numeric_limits<double>::infinity())) return phong_fit_table();
  const double cap = std::max(max_exponent, 0.02);  // fit_phong_lobe's n range starts at 0.01
  // One capped table per cap, built once; a thread asks again for the cap it used last without
  // the lock (the per-pixel path calls this per fragment).
  static std::mutex mutex;
  static std::vector<std::pair<double, std::unique_ptr<std::vector<PhongFitEntry>>>> tables;
  thread_local double last_cap = -1.0;
  thread_local const std::vector<PhongFitEntry>* last = nullptr;
  if (last && last_cap == cap) return *last;
  const std::lock_guard<std::mutex> lock(mutex);
  const std::vector<PhongFitEntry>* found = nullptr;
  for (const auto& [c, t] : tables)
    if (c == cap) found = t.get();
  if (!found) {
    auto t = std::make_unique<std::vector<PhongFitEntry>>(phong_fit_table());
    for (PhongFitEntry& e : *t)
      if (e.fit.n > cap)
        e.fit = fit_phong_lobe(ward_fit_samples(e.alpha, WardFitVariant::RenderingEquation, phong_fit_table_grid()),
                               1.0e-2, cap);
    found = t.get();
    tables.emplace_back(cap, std::move(t));
  }
  last_cap = cap;
  last = found;
  return *found;
}

PhongFitParams phong_fit_for(double alpha, double max_exponent) {
  const std::vector<PhongFitEntry>& t = phong_fit_table(max_exponent);
  if (!(alpha > t.front().alpha)) return {t.front().fit.k_s, t.front().fit.n};  // also NaN
  if (alpha >= t.back().alpha) return {t.back().fit.k_s, t.back().fit.n};
  size_t i = 1;
  while (t[i].alpha < alpha) ++i;
  const PhongFitEntry& a = t[i - 1];
  const PhongFitEntry& b = t[i];
  const double u = (std::log(alpha) - std::log(a.alpha)) / (std::log(b.alpha) - std::log(a.alpha));
  auto lerp_log = [u](double x, double y) { return std::exp(std::log(x) + u * (std::log(y) - std::log(x))); };
  return {lerp_log(a.fit.k_s, b.fit.k_s), lerp_log(a.fit.n, b.fit.n)};
}

}  // namespace onyx
