// The refraction error measurement (bench/studies/refraction_error_lib.hpp) and onyx_refraction_error:
// the exact tracer against Snell's law computed from angles, the approximations' error where the
// paraxial theory says it is small (the centre at normal incidence) and how it behaves with the
// incidence angle, the 4x4 and image corrections' shared geometry on the frosted scene, and the
// command line's errors and outputs (the figure descriptions of --plot-dir and --map-dir).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "bench/studies/refraction_error_lib.hpp"
#include "framebuffer/error.hpp"
#include "scenes/bundled.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/specular_math.hpp"

#ifndef ONYX_REFRACTION_ERROR_EXE
#error "ONYX_REFRACTION_ERROR_EXE: the path of onyx_refraction_error"
#endif

namespace onyx {
namespace {

constexpr double kPi = 3.14159265358979323846;

const CombinationError& combo(const RefractionError& r, RefractionViewpoint v, RefractionCorrection c) {
  for (const CombinationError& e : r.combinations)
    if (e.combination.viewpoint == v && e.combination.correction == c) return e;
  throw Error("no such combination");
}

SlabSweep::Config slab(double thickness) { return {"slab", thickness, true}; }
SlabSweep::Config block(double depth) { return {"block", depth, false}; }

RefractionError sweep_point(const SlabSweep::Config& config, double angle, int size, bool maps = false) {
  MeasureOptions mo;
  mo.only_path = slab_path(config);
  mo.keep_maps = maps;
  return measure_refraction_error(slab_setup(SlabSweep{}, config, angle, size, size), all_refraction_combinations(),
                                  mo);
}

// Snell's law from angles (n1 sin t1 = n2 sin t2), not from refract_direction's vector form.
double snell_angle(double incidence, double n1, double n2) { return std::asin(n1 * std::sin(incidence) / n2); }

TEST(RefractionError, ExactRayFollowsSnellsLawThroughASlab) {
  const double t = 0.5, theta = 35.0 * kPi / 180.0;
  const SlabSweep sw;
  const RefractionSetup s = slab_setup(sw, slab(t), 0.0, 16, 16);
  const glm::dvec3 d(std::sin(theta), 0.0, -std::cos(theta));
  const glm::dvec3 o = glm::dvec3(-0.2, 0.1, 0.0) - 2.0 * d;  // meets the front face at (-0.2, 0.1, 0)
  const ExactPath p = trace_exact(s, o, d, 2);
  ASSERT_TRUE(p.hit);
  ASSERT_EQ(p.faces, (std::vector<int>{0, 1}));
  ASSERT_EQ(p.transport.size(), 2u);
  EXPECT_EQ(p.transport[0], Transport::Refracted);
  EXPECT_EQ(p.transport[1], Transport::Refracted);
  ASSERT_EQ(p.vertices.size(), 4u);  // origin, front, back, P
  const double inside = snell_angle(theta, 1.0, sw.ior);
  EXPECT_NEAR(p.vertices[1].x, -0.2, 1e-12);
  EXPECT_NEAR(p.vertices[1].z, 0.0, 1e-12);
  // Inside: bent towards the normal by Snell's law; the vector form agrees.
  const glm::dvec3 in = p.directions[1];
  EXPECT_NEAR(std::atan2(in.x, -in.z), inside, 1e-12);
  const glm::dvec3 t1 = *refract_direction(d, glm::dvec3(0, 0, 1), sw.ior);
  EXPECT_NEAR(glm::length(in - t1), 0.0, 1e-14);
  EXPECT_NEAR(p.vertices[2].z, -t, 1e-12);
  EXPECT_NEAR(p.vertices[2].x, -0.2 + t * std::tan(inside), 1e-12);
  // Out of a parallel slab: the incident direction again, displaced.
  EXPECT_NEAR(glm::length(p.directions[2] - d), 0.0, 1e-12);
  EXPECT_NEAR(p.point.z, -t - sw.background, 1e-12);
  EXPECT_NEAR(p.point.x, -0.2 + t * std::tan(inside) + sw.background * std::tan(theta), 1e-12);
  EXPECT_NEAR(p.point.y, 0.1, 1e-12);
}

TEST(RefractionError, ExactRayIsTotallyReflectedBeyondTheCriticalAngle) {
  // One refractive face (glass below z = 0, air above) and an opaque floor at z = -2; a ray in the
  // glass meeting the face at 60 degrees (critical angle asin(1 / 1.5) = 41.8 degrees).
  RefractionSetup s;
  s.width = s.height = 8;
  SpecularFace f;
  f.kind = SpecularFaceKind::Refractive;
  f.ior = 1.5;
  f.plane = glm::dvec4(0, 0, 1, 0);
  f.outline = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
  s.specular.faces = {f};
  add_trace_group(s, {TraceTriangle{f.outline[0], f.outline[1], f.outline[2], 0, false},
                      TraceTriangle{f.outline[0], f.outline[2], f.outline[3], 0, false}});
  add_trace_group(s, {TraceTriangle{{-50, -50, -2}, {50, -50, -2}, {50, 50, -2}, -1, true},
                      TraceTriangle{{-50, -50, -2}, {50, 50, -2}, {-50, 50, -2}, -1, true}});
  const double a = 60.0 * kPi / 180.0;
  const glm::dvec3 d(std::sin(a), 0.0, std::cos(a));
  const ExactPath p = trace_exact(s, glm::dvec3(0, 0, -1), d, 2);
  ASSERT_TRUE(p.hit);
  ASSERT_EQ(p.faces, std::vector<int>{0});
  EXPECT_EQ(p.transport[0], Transport::TotalInternalReflection);
  EXPECT_FALSE(refract_direction(d, glm::dvec3(0, 0, 1), 1.0 / 1.5).has_value());
  EXPECT_NEAR(p.point.z, -2.0, 1e-12);
  EXPECT_NEAR(p.point.x, 3.0 * std::tan(a), 1e-12);  // up 1 to the face, down 2 to the floor
  // Just inside the critical angle it refracts, grazing out by Snell's law.
  const double b = 41.0 * kPi / 180.0;
  const glm::dvec3 e(std::sin(b), 0.0, std::cos(b));
  RefractionSetup open = s;
  open.groups.pop_back();  // no floor: the refracted ray leaves the scene
  const ExactPath q = trace_exact(open, glm::dvec3(0, 0, -1), e, 2);
  ASSERT_EQ(q.transport.size(), 1u);
  EXPECT_EQ(q.transport[0], Transport::Refracted);
  EXPECT_FALSE(q.hit);
  EXPECT_NEAR(std::asin(q.directions[1].x), snell_angle(b, 1.5, 1.0), 1e-12);
}

TEST(RefractionError, NormalIncidenceThinSlabCentreWithinHalfAPixel) {
  const int n = 64;
  const RefractionError r = sweep_point(slab(0.02), 0.0, n, true);
  ASSERT_EQ(r.combinations.size(), 6u);
  for (const CombinationError& c : r.combinations)
    for (int y = n / 2 - 1; y <= n / 2; ++y)
      for (int x = n / 2 - 1; x <= n / 2; ++x) {
        const size_t p = static_cast<size_t>(y * n + x);
        ASSERT_EQ(c.cls[p], PixelClass::Measured) << c.combination.label() << " at " << x << "," << y;
        EXPECT_LT(c.error[p], 0.5) << c.combination.label() << " at " << x << "," << y;
      }
}

TEST(RefractionError, TangentImageErrorGrowsWithTheIncidenceAngle) {
  for (const SlabSweep::Config& config : {slab(0.02), slab(0.5), block(0.5)}) {
    double last = -1.0;
    for (double a : {0.0, 20.0, 40.0, 50.0}) {
      // combo returns a reference into the measurement: keep it alive while the reference is used.
      const RefractionError r = sweep_point(config, a, 48);
      const CombinationError& c = combo(r, RefractionViewpoint::Tangent, RefractionCorrection::Image);
      ASSERT_GT(c.stats.count, 100u) << config.label << " " << config.thickness << " m at " << a;
      EXPECT_GT(c.stats.rms, last) << config.label << " " << config.thickness << " m at " << a << " degrees";
      last = c.stats.rms;
    }
  }
}

// Through a parallel slab the two tangent-law viewpoints compose to a translation of the eye,
// and the back face's correction is the identity: where the technique puts the point seen is
// the same with and without the correction. What the correction mends is the misfit of the
// virtual image and the face (figure 3.8): without it, the deeper image shows where the exact
// ray does not go there. Through one refraction (the block) the uncorrected image is misplaced.
TEST(RefractionError, TangentImageBeatsTangentNoneForTheThickSlabAt30Degrees) {
  const RefractionError r = sweep_point(slab(0.5), 30.0, 48);
  const CombinationError& img = combo(r, RefractionViewpoint::Tangent, RefractionCorrection::Image);
  const CombinationError& none = combo(r, RefractionViewpoint::Tangent, RefractionCorrection::None);
  ASSERT_GT(img.stats.count, 100u);
  ASSERT_EQ(img.stats.count, none.stats.count);
  EXPECT_LE(img.stats.rms, none.stats.rms + 1e-9);
  EXPECT_LT(4 * img.other_path, none.other_path) << img.other_path << " vs " << none.other_path;
  const RefractionError b = sweep_point(block(0.5), 30.0, 48);
  const CombinationError& bimg = combo(b, RefractionViewpoint::Tangent, RefractionCorrection::Image);
  const CombinationError& bnone = combo(b, RefractionViewpoint::Tangent, RefractionCorrection::None);
  ASSERT_GT(bimg.stats.count, 100u);
  EXPECT_LT(4 * bimg.stats.rms, bnone.stats.rms);
}

// The exact rays never meet the back face of a parallel slab beyond the critical angle (the angle
// inside is at most asin(1 / ior)), and the Snell viewpoint, whose eye sees the face centre along
// the refracted ray, never takes it as wholly reflective.
TEST(RefractionError, NoTotalReflectionThroughAParallelSlab) {
  for (double a : {50.0, 70.0, 80.0}) {
    MeasureOptions mo;  // every path
    const RefractionSetup s = slab_setup(SlabSweep{}, slab(0.5), a, 32, 32);
    const RefractionError r = measure_refraction_error(s, all_refraction_combinations(), mo);
    ASSERT_GT(r.through_refractive, 100u);
    for (RefractionCorrection c : {RefractionCorrection::None, RefractionCorrection::Image})
      EXPECT_EQ(combo(r, RefractionViewpoint::Snell, c).mode_mismatches, 0u) << a;
  }
}

TEST(RefractionError, FrostedFacesAndTheFourByFourSharesTheImageGeometry) {
  const Scene scene = load_gltf(resolve_scene("frosted"));
  const RefractionSetup s = refraction_setup(scene, "frosted", 48, 36);
  ASSERT_EQ(s.specular.faces.size(), 6u);
  MeasureOptions mo;
  const RefractionError r = measure_refraction_error(s, all_refraction_combinations(), mo);
  EXPECT_GT(r.through_refractive, r.pixels / 20);
  for (RefractionViewpoint v : {RefractionViewpoint::Tangent, RefractionViewpoint::Snell}) {
    const CombinationError& a = combo(r, v, RefractionCorrection::Homography4x4);
    const CombinationError& b = combo(r, v, RefractionCorrection::Image);
    ASSERT_GT(b.stats.count, 0u);
    EXPECT_EQ(a.stats.count, b.stats.count) << to_string(v);
    EXPECT_NEAR(a.stats.rms, b.stats.rms, 1e-6 * (1.0 + b.stats.rms)) << to_string(v);
    EXPECT_NEAR(a.stats.max, b.stats.max, 1e-6 * (1.0 + b.stats.max)) << to_string(v);
  }
}

struct CliRun {
  int status = -1;
  std::string err;
};

CliRun run_cli(const std::string& args, const std::filesystem::path& dir) {
  const std::string err = (dir / "stderr.txt").string();
  const std::string cmd = std::string("'") + ONYX_REFRACTION_ERROR_EXE + "' " + args + " 2>'" + err + "' >/dev/null";
  const int rc = std::system(cmd.c_str());
  CliRun r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream f(err);
  std::stringstream ss;
  ss << f.rdbuf();
  r.err = ss.str();
  return r;
}

TEST(RefractionError, CliRejectsAnUnknownSceneAndBadNumbersWritingNothing) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("onyx_refraction_error_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string json = (dir / "out.json").string();
  const CliRun a = run_cli("frosted no-such-scene --width 16 --height 16 --no-sweep --json '" + json + "'", dir);
  EXPECT_EQ(a.status, 1);
  EXPECT_NE(a.err.find("unknown scene 'no-such-scene'"), std::string::npos) << a.err;
  EXPECT_FALSE(std::filesystem::exists(json));
  EXPECT_FALSE(std::filesystem::exists(json + ".partial"));
  for (const char* bad : {"--width 12x", "--depth 9"}) {  // each run starts a process: a few
    const CliRun b = run_cli(std::string("frosted ") + bad + " --json '" + json + "'", dir);
    EXPECT_EQ(b.status, 2) << bad;
    EXPECT_FALSE(b.err.empty()) << bad;
    EXPECT_FALSE(std::filesystem::exists(json)) << bad;
  }
  // A tiny complete run: the JSON holds both tables; the figures are descriptions, the maps pixels.
  const auto maps = dir / "maps";
  const CliRun c = run_cli("frosted --width 24 --height 18 --sweep-size 12 --json '" + json + "' --plot-dir '" +
                               dir.string() + "' --map-dir '" + maps.string() + "'",
                           dir);
  EXPECT_EQ(c.status, 0) << c.err;
  std::ifstream f(json);
  ASSERT_TRUE(f.good());
  const nlohmann::json j = nlohmann::json::parse(f);
  ASSERT_EQ(j["scenes"].size(), 1u);
  EXPECT_EQ(j["scenes"][0]["combinations"].size(), 6u);
  const SlabSweep sw;
  EXPECT_EQ(j["angle_sweep"]["points"].size(), sw.configs.size() * sw.angles_degrees.size());
  auto figure = [](const std::filesystem::path& p) {
    std::ifstream g(p);
    EXPECT_TRUE(g.good()) << p;
    const nlohmann::json fig = g.good() ? nlohmann::json::parse(g) : nlohmann::json::object();
    EXPECT_EQ(fig.value("format", ""), "onyx-figure") << p;
    return fig;
  };
  // RMS bars: a panel per scene, the two viewpoints, a bar series per correction, the table's RMS.
  const nlohmann::json rms = figure(dir / "refraction_rms.json");
  ASSERT_EQ(rms["panels"].size(), 1u);
  EXPECT_EQ(rms["panels"][0]["kind"], "bars");
  EXPECT_EQ(rms["panels"][0]["categories"].size(), 2u);
  ASSERT_EQ(rms["panels"][0]["series"].size(), 3u);
  for (const nlohmann::json& s : rms["panels"][0]["series"]) EXPECT_EQ(s["values"].size(), 2u);
  for (const nlohmann::json& comb : j["scenes"][0]["combinations"]) {
    if (comb["viewpoint"] != "tangent" || comb["correction"] != "none" || comb["rms_px"].is_null()) continue;
    EXPECT_DOUBLE_EQ(rms["panels"][0]["series"][0]["values"][0].get<double>(), comb["rms_px"].get<double>());
  }
  // The sweep against the angle: a panel per configuration, four combinations, at most an angle each.
  for (const char* name : {"refraction_sweep.json", "refraction_sweep_other_path.json"}) {
    const nlohmann::json sf = figure(dir / name);
    ASSERT_EQ(sf["panels"].size(), sw.configs.size()) << name;
    for (const nlohmann::json& p : sf["panels"]) {
      ASSERT_EQ(p["curves"].size(), 4u) << name;
      for (const nlohmann::json& cv : p["curves"]) {
        EXPECT_EQ(cv["x"].size(), cv["y"].size());
        EXPECT_LE(cv["x"].size(), sw.angles_degrees.size());
      }
    }
  }
  // The maps: a PNG per combination, a pixel per pixel, and the scene's figure of them.
  const nlohmann::json mf = figure(maps / "frosted_maps.json");
  ASSERT_EQ(mf["panels"].size(), 6u);
  for (const nlohmann::json& p : mf["panels"]) {
    EXPECT_EQ(p["kind"], "image");
    EXPECT_TRUE(std::filesystem::exists(maps / p["image"].get<std::string>())) << p["image"];
  }
  EXPECT_TRUE(mf["colorbar"]["log"].get<bool>());
  for (const char* png : {"refraction_rms.png", "refraction_sweep.png", "refraction_sweep_other_path.png"})
    EXPECT_FALSE(std::filesystem::exists(dir / png)) << png << ": the tool writes data; plot.py draws";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace onyx
