// onyx_ward_fit: section 6.2's two-parameter fits of the Phong specular term to Ward's Gaussian,
// over a sweep of roughness alpha, as a Markdown table; optionally the figure of n and k_s
// (bench/studies/figure.hpp; bench/studies/plot.py draws it).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "bench/studies/figure.hpp"
#include "io/cli.hpp"
#include "pipeline/api.hpp"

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
  --plot FIG.json    also write the figure of n and k_s against alpha (log scale) as a
                     figure description; `python3 bench/studies/plot.py FIG.json` draws it as
                     FIG.svg and FIG.png. FIG.png or FIG.svg name that picture: FIG.json is
                     written.
  -h, --help         this text
)";

[[noreturn]] void usage_error(const std::string& m) { onyx::cli::usage_error("onyx_ward_fit", m); }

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
  for (cli::ArgReader a("onyx_ward_fit", argc, argv); a.next();) {
    if (a.is_help()) {
      std::cout << kUsage;
      return 0;
    } else if (a.is("--alphas")) alphas = a.int_value(1, 10000);
    else if (a.is("--steps")) grid.steps = a.int_value(1, 100000);
    else if (a.is("--azimuths")) grid.azimuth_steps = a.int_value(1, 100000);
    else if (a.is("--bare-phong")) grid.phong_carries_cos = false;
    else if (a.is("--plot")) {
      try {
        plot_path = figure_path_for(a.arg(), a.value());
      } catch (const Error& e) {
        usage_error(e.what());
      }
    } else a.unknown();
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
    PlotPanel pn, pk;
    pn.title = "exponent n";
    pk.title = "reflectance k_s";
    pn.x_label = pk.x_label = "roughness alpha";
    pn.y_label = "n";
    pk.y_label = "k_s";
    pn.log_y = pk.log_y = true;
    for (size_t v = 0; v < 3; ++v) {
      PlotCurve cn{std::string(to_string(variants[v])), {}, {}, true, "", {}};
      PlotCurve ck = cn;
      for (size_t i = 0; i < alpha.size(); ++i) {
        cn.x.push_back(alpha[i]);
        cn.y.push_back(fits[v][i].n);
        ck.x.push_back(alpha[i]);
        ck.y.push_back(fits[v][i].k_s);
      }
      pn.curves.push_back(cn);
      pk.curves.push_back(ck);
    }
    try {
      write_figure_json(plot_path, "Phong fit to Ward's Gaussian (section 6.2)", {pn, pk},
                        "onyx_ward_fit --alphas " + std::to_string(alphas) + " --steps " + std::to_string(grid.steps) +
                            " --azimuths " + std::to_string(grid.azimuth_steps) +
                            (grid.phong_carries_cos ? "" : " --bare-phong"));
    } catch (const std::exception& e) {
      std::cerr << "onyx_ward_fit: " << e.what() << "\n";
      return 1;
    }
    std::cerr << "onyx_ward_fit: wrote " << plot_path << " (draw it: python3 bench/studies/plot.py " << plot_path
              << ")\n";
  }
  return 0;
}
