// onyx_ward_fit: section 6.2's two-parameter fits of the Phong specular term to Ward's Gaussian,
// over a sweep of roughness alpha, as a Markdown table; optionally a PNG plot of n and k_s.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "raster/ward_brdf.hpp"
#include "tools/raster_plot.hpp"

namespace {

const char* const kUsage = R"(usage: onyx_ward_fit [options]

Fits k_s cos^n(delta) (delta: angle between the normal and the half vector) to Ward's isotropic
Gaussian at each roughness alpha, for section 6.2's three targets:
  simplified-gaussian  exp(-tan^2 d / a^2) / (4 pi a^2)
  full-gaussian        the same / sqrt(cos theta_i cos theta_o)            (Ward 1992)
  rendering-equation   full-gaussian cos theta_i, model k_s cos^n d cos theta_i
                       (--bare-phong: model k_s cos^n d, the lobe as the lighting unit draws it)
Grid: theta_i, theta_o at STEPS points over [0, 1.4] rad in the plane of incidence (mirror side),
unit weights; the residual is sqrt(chi^2 / sum y^2) (0 exact, 1 useless).

options:
  --alphas N         number of alpha values, evenly spaced over [0.02, 0.6] (default 15)
  --steps N          grid points per angle (default 141)
  --azimuths N       relative azimuths over [0, pi] (default 1: the plane of incidence only)
  --bare-phong       rendering-equation: fit the bare hardware lobe (no cos theta_i on Phong)
  --plot FILE.png    also draw n and k_s against alpha (log scale) as a PNG
  -h, --help         this text
)";

[[noreturn]] void usage_error(const std::string& m) {
  std::cerr << "onyx_ward_fit: " << m << "\n(see onyx_ward_fit --help)\n";
  std::exit(2);
}

int parse_positive(const std::string& opt, const std::string& v) {
  try {
    size_t n = 0;
    const int x = std::stoi(v, &n);
    if (n == v.size() && x > 0) return x;
  } catch (const std::exception&) {
  }
  usage_error(opt + " expects a positive integer, got '" + v + "'");
}

std::string fmt(double x, const char* f) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace onyx;
  int alphas = 15;
  FitGrid grid;
  std::string plot_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + " expects a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--alphas") alphas = parse_positive(a, value());
    else if (a == "--steps") grid.steps = parse_positive(a, value());
    else if (a == "--azimuths") grid.azimuth_steps = parse_positive(a, value());
    else if (a == "--bare-phong") grid.phong_carries_cos = false;
    else if (a == "--plot") {
      plot_path = value();
      if (plot_path.size() < 4 || plot_path.substr(plot_path.size() - 4) != ".png")
        usage_error("--plot '" + plot_path + "': expected a .png file");
    } else usage_error("unknown option '" + a + "'");
  }
  if (grid.steps < 2) usage_error("--steps must be at least 2");

  const WardFitVariant variants[3] = {WardFitVariant::SimplifiedGaussian, WardFitVariant::FullGaussian,
                                      WardFitVariant::RenderingEquation};
  std::vector<double> alpha(static_cast<size_t>(alphas));
  for (int i = 0; i < alphas; ++i)
    alpha[static_cast<size_t>(i)] = alphas == 1 ? 0.02 : 0.02 + (0.6 - 0.02) * i / (alphas - 1);

  std::vector<std::vector<PhongFit>> fits(3);
  try {
    for (size_t v = 0; v < 3; ++v)
      for (double a : alpha) fits[v].push_back(fit_phong_to_ward(a, variants[v], grid));
  } catch (const Error& e) {
    std::cerr << "onyx_ward_fit: " << e.what() << "\n";
    return 1;
  }

  std::cout << "| alpha |";
  for (const WardFitVariant v : variants) {
    const std::string s(to_string(v));
    std::cout << " " << s << " k_s | " << s << " n | " << s << " resid |";
  }
  std::cout << "\n|---:|";
  for (int c = 0; c < 9; ++c) std::cout << "---:|";
  std::cout << "\n";
  for (size_t i = 0; i < alpha.size(); ++i) {
    std::cout << "| " << fmt(alpha[i], "%.3f") << " |";
    for (size_t v = 0; v < 3; ++v) {
      const PhongFit& f = fits[v][i];
      std::cout << " " << fmt(f.k_s, "%.4g") << " | " << fmt(f.n, "%.4g") << " | " << fmt(f.relative_rms, "%.4f")
                << " |";
    }
    std::cout << "\n";
  }

  if (!plot_path.empty()) {
    struct Style {
      uint8_t r, g, b;
      int marker;
    };
    const Style styles[3] = {{214, 39, 40, 0}, {31, 119, 180, 1}, {120, 200, 120, 2}};
    // x is 100 alpha: raster_plot puts x ticks at integer steps of at least 1.
    PlotPanel pn{"exponent n", "100 alpha", "log10 n", {}, 0.0};
    PlotPanel pk{"reflectance k_s", "100 alpha", "log10 k_s", {}, 0.0};
    double k_min = 0.0;
    for (size_t v = 0; v < 3; ++v) {
      PlotCurve cn{std::string(to_string(variants[v])), styles[v].r, styles[v].g, styles[v].b, styles[v].marker, {}, {}};
      PlotCurve ck = cn;
      for (size_t i = 0; i < alpha.size(); ++i) {
        cn.x.push_back(100.0 * alpha[i]);
        cn.y.push_back(std::log10(fits[v][i].n));
        ck.x.push_back(100.0 * alpha[i]);
        ck.y.push_back(std::log10(fits[v][i].k_s));
        k_min = std::min(k_min, std::floor(ck.y.back()));
      }
      pn.curves.push_back(cn);
      pk.curves.push_back(ck);
    }
    pk.y_min = k_min;
    try {
      write_raster_png(plot_path, plot_panels("Phong fit to Ward's Gaussian (section 6.2)", {pn, pk}, 720, 400));
    } catch (const std::exception& e) {
      std::cerr << "onyx_ward_fit: " << e.what() << "\n";
      return 1;
    }
    std::cerr << "onyx_ward_fit: wrote " << plot_path << "\n";
  }
  return 0;
}
