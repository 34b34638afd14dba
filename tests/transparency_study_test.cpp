// onyx_study end to end at a tiny size (96x72, one run, glass-stack): the JSON has a row per
// method with the fields the table needs (or, for a method this version does not build, the
// error it reported), the back-to-front methods are as close to the exact reference as their
// arithmetic allows, and --plot writes the study's figure description (bench/studies/figure.hpp).
//
// The bound at RGBA8: the back-to-front blend rounds the colour to 8 bits after each of the L
// layers, and a rounding error of at most 0.5 LSB made under k later layers is scaled by the
// product of their transmittances, at most (1 - a_min)^k; the reference rounds once at the end
// (0.5 LSB). So |btf - reference| <= 0.5 * sum_{k=0}^{L-1} (1 - a_min)^k + 0.5 LSB, with a_min
// the smallest opacity of the scene's blended materials (glass-stack: untextured, so the
// material alpha is the fragment alpha). At RGBA32F nothing is rounded until the final
// quantization of both images: within 1 LSB.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include <sys/wait.h>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "scenes/bundled.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/transparency.hpp"

#ifndef ONYX_STUDY_EXE
#error "ONYX_STUDY_EXE: the path of onyx_study"
#endif

namespace onyx {
namespace {

using nlohmann::json;

std::filesystem::path scratch(const std::string& tag) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("onyx_study_test_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// figure: also --plot DIR/figure.png (the picture's name: the description goes to figure.json).
json run_study(const std::string& extra, const std::string& tag, json* figure = nullptr) {
  const auto dir = scratch(tag);
  const std::string out = (dir / "study.json").string();
  const std::string plot = figure ? " --plot '" + (dir / "figure.png").string() + "'" : std::string();
  const std::string cmd = std::string("'") + ONYX_STUDY_EXE + "' glass-stack --width 96 --height 72 --repeat 1 " +
                          extra + plot + " --json '" + out + "' --markdown '" + (dir / "study.md").string() + "' 2>'" +
                          (dir / "stderr.txt").string() + "'";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(rc, 0) << cmd;
  std::ifstream f(out);
  EXPECT_TRUE(f.good()) << out;
  json j = json::parse(f);
  EXPECT_TRUE(std::filesystem::exists(dir / "study.md"));
  if (figure) {
    EXPECT_FALSE(std::filesystem::exists(dir / "figure.png")) << "the tool writes data; plot.py draws";
    std::ifstream g(dir / "figure.json");
    EXPECT_TRUE(g.good());
    *figure = g.good() ? json::parse(g) : json();
  }
  std::filesystem::remove_all(dir);
  return j;
}

// Runs onyx_study with args; returns its exit status and stderr.
std::pair<int, std::string> run_failing(const std::string& args, const std::string& tag) {
  const auto dir = scratch(tag);
  const std::string err = (dir / "stderr.txt").string();
  const int rc = std::system((std::string("'") + ONYX_STUDY_EXE + "' " + args + " 2>'" + err + "' >/dev/null").c_str());
  std::ifstream f(err);
  std::stringstream ss;
  ss << f.rdbuf();
  std::filesystem::remove_all(dir);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, ss.str()};
}

double min_blend_alpha(const Scene& scene) {
  double a = 1.0;
  for (const SceneMaterial& m : scene.materials)
    if (m.alpha_mode == AlphaMode::Blend) {
      EXPECT_LT(m.base_color_texture, 0) << m.name << ": a texture's alpha would change a_min";
      a = std::min(a, double(m.base_color.a));
    }
  return a;
}

double rgba8_bound(double a_min, int layers) {
  double s = 0.0;
  for (int k = 0; k < layers; ++k) s += std::pow(1.0 - a_min, k);
  return 0.5 * s + 0.5;
}

const json* row_of(const json& j, const std::string& method) {
  for (const json& r : j["rows"])
    if (r["method"] == method) return &r;
  return nullptr;
}

TEST(TransparencyStudy, RowPerMethodAndBackToFrontWithinTheRoundingBound) {
  json fig;
  const json j = run_study("", "rgba8", &fig);
  const double a_min = min_blend_alpha(load_gltf(resolve_scene("glass-stack")));
  ASSERT_GT(a_min, 0.0);
  ASSERT_EQ(j["rows"].size(), enum_values<TransparencyMethod>().size());
  for (TransparencyMethod m : enum_values<TransparencyMethod>()) {
    const json* r = row_of(j, std::string(to_string(m)));
    ASSERT_NE(r, nullptr) << to_string(m);
    ASSERT_TRUE(r->contains("config") && r->contains("hardware")) << to_string(m);
    if (r->contains("error_message")) {  // only a method this version does not build may fail
      EXPECT_NE((*r)["error_message"].get<std::string>().find("not built in this version"), std::string::npos)
          << to_string(m) << ": " << (*r)["error_message"];
      continue;
    }
    for (const char* k : {"passes", "iterations", "layers", "ms", "memory_bytes_per_pixel", "z_clears", "depth_copies",
                          "draw_pixels_ops", "error"})
      EXPECT_TRUE(r->contains(k)) << to_string(m) << " lacks " << k;
    EXPECT_GT((*r)["passes"]["total"].get<int>(), 0);
    EXPECT_GT((*r)["memory_bytes_per_pixel"]["total"].get<int>(), 0);
    for (const char* k : {"max_lsb", "rms_lsb", "pixels_over_1_lsb"}) EXPECT_TRUE((*r)["error"].contains(k));
    EXPECT_EQ((*r)["config"],
              (m == TransparencyMethod::DualPeel || m == TransparencyMethod::Wboit) ? "rgba32f" : "rgba8");
  }
  const json* ref = row_of(j, "reference");
  ASSERT_FALSE(ref->contains("error_message"));
  EXPECT_EQ((*ref)["error"]["max_lsb"], 0);
  for (const char* m : {"btf2", "btf1"}) {
    const json& r = *row_of(j, m);
    ASSERT_FALSE(r.contains("error_message")) << m;
    EXPECT_TRUE(r["complete"].get<bool>()) << m;
    const double bound = rgba8_bound(a_min, r["layers"].get<int>());
    EXPECT_LE(r["error"]["max_lsb"].get<double>(), bound) << m << ": a_min " << a_min << ", layers " << r["layers"];
  }
  // The study: L = depth complexity + 1 points per curve; the exact nearest-k composite is the
  // reference once k covers every layer, and btf2 is within its bound there.
  const json& s = j["error_vs_iterations"];
  const int L = s["L"].get<int>();
  EXPECT_EQ(L, s["max_depth_complexity"].get<int>() + 1);
  for (const char* c : {"btf2", "ftb-tz", "nearest-k"}) ASSERT_EQ(s["curves"][c].size(), static_cast<size_t>(L)) << c;
  EXPECT_EQ(s["curves"]["nearest-k"][L - 1]["max_lsb"], 0);
  EXPECT_LE(s["curves"]["btf2"][L - 1]["max_lsb"].get<double>(), rgba8_bound(a_min, L - 1));
  // Back to front stopped early misses the nearest layers (the holes of figure 3.11): worse
  // than front to back stopped at the same k.
  EXPECT_GT(s["curves"]["btf2"][0]["rms_lsb"].get<double>(), s["curves"]["ftb-tz"][0]["rms_lsb"].get<double>());
  // The figure: RMS and share-over-1-LSB panels, each the three curves over k = 1..L, their
  // values the study's, the study's numbers kept with it.
  ASSERT_TRUE(fig.is_object());
  EXPECT_EQ(fig["format"], "onyx-figure");
  EXPECT_EQ(fig["version"], 1);
  ASSERT_EQ(fig["panels"].size(), 2u);
  const char* names[3] = {"nearest-k", "btf2", "ftb-tz"};  // the curves' order: the exact one first
  for (size_t p = 0; p < 2; ++p) {
    const json& panel = fig["panels"][p];
    EXPECT_EQ(panel["kind"], "curves");
    EXPECT_EQ(panel["y_min"], 0.0);
    ASSERT_EQ(panel["curves"].size(), 3u);
    for (size_t c = 0; c < 3; ++c) {
      const json& curve = panel["curves"][c];
      ASSERT_EQ(curve["x"].size(), static_cast<size_t>(L)) << names[c];
      ASSERT_EQ(curve["y"].size(), static_cast<size_t>(L)) << names[c];
      EXPECT_EQ(curve["x"][0], 1.0);
      EXPECT_EQ(curve["x"][L - 1], static_cast<double>(L));
      if (p == 0) {
        EXPECT_DOUBLE_EQ(curve["y"][0].get<double>(), s["curves"][names[c]][0]["rms_lsb"].get<double>()) << names[c];
      }
    }
  }
  EXPECT_EQ(fig["data"]["L"], L);
}

TEST(TransparencyStudy, PlotOptionRefusesABadPathBeforeRendering) {
  const auto [rc1, err1] = run_failing("glass-stack --plot out.txt", "badext");
  EXPECT_EQ(rc1, 2);
  EXPECT_NE(err1.find("expected FIG.json"), std::string::npos) << err1;
  const auto [rc2, err2] = run_failing("glass-stack --plot /no/such/directory/fig.json", "nodir");
  EXPECT_EQ(rc2, 2);
  EXPECT_NE(err2.find("the directory '/no/such/directory' does not exist"), std::string::npos) << err2;
}

TEST(TransparencyStudy, Rgba32fBackToFrontWithinOneLsb) {
  const json j = run_study("--hw color_format=rgba32f --study none", "rgba32f");
  EXPECT_FALSE(j.contains("error_vs_iterations"));
  for (const char* m : {"btf2", "btf1"}) {
    const json* r = row_of(j, m);
    ASSERT_NE(r, nullptr) << m;
    ASSERT_FALSE(r->contains("error_message")) << m << ": " << (*r)["error_message"];
    EXPECT_EQ((*r)["config"], "rgba32f");
    EXPECT_LE((*r)["error"]["max_lsb"].get<int>(), 1) << m;
  }
}

}  // namespace
}  // namespace onyx
