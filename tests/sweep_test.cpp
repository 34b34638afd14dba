// The sweep of `onyx sweep` (bench/studies/sweep.hpp): combinations in grid order, passes by kind, the
// error against a reference image, the Pareto front, the CSV and the report; bad settings and a
// reference of another size are refused before anything is rendered or written.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "framebuffer/error.hpp"
#include "pipeline/context.hpp"
#include "scenes/gltf_loader.hpp"
#include "io/image_io.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/frame/settings.hpp"
#include "bench/studies/sweep.hpp"

namespace onyx {
namespace {

std::filesystem::path scratch() {
  const auto d = std::filesystem::path(::testing::TempDir()) /
                 ("onyx_sweep_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(d);
  return d;
}

HardwareConfig small() {
  HardwareConfig hw;
  hw.width = 48;
  hw.height = 40;
  hw.threads = 1;
  return hw;
}

// mirrors at reflection.depth 4 as the reference (a deeper recursion than any row).
std::string reference_image(const std::filesystem::path& dir) {
  Context ctx(small());
  RenderSettings s;
  apply_setting(s, "reflection.depth", "4");
  render_scene(ctx, load_gltf(resolve_scene("mirrors")), s);
  const std::string path = (dir / "ref.png").string();
  write_color_image(path, ctx.read_color(0));
  return path;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(Sweep, GridAxesParse) {
  const SweepAxis a = parse_sweep_axis("reflection.depth=0,1,2");
  EXPECT_EQ(a.key, "reflection.depth");
  EXPECT_EQ(a.values, (std::vector<std::string>{"0", "1", "2"}));
  EXPECT_THROW(parse_sweep_axis("reflection.depth"), Error);
  EXPECT_THROW(parse_sweep_axis("=1,2"), Error);
  EXPECT_THROW(parse_sweep_axis("a=1,,2"), Error);
}

TEST(Sweep, RowsPassesErrorsAndOutputs) {
  const auto dir = scratch();
  SweepOptions o;
  o.scene = "mirrors";
  o.hw = small();
  o.repeat = 1;
  o.grid = {parse_sweep_axis("reflection.depth=0,1,3"), parse_sweep_axis("shadows.two_sided=off,on")};
  o.reference = reference_image(dir);
  o.reference_ms = 1000.0;
  o.out_csv = (dir / "r.csv").string();
  int calls = 0;
  const SweepResult r = run_sweep(o, [&](int done, int total, const std::string&) {
    ++calls;
    EXPECT_EQ(total, 6);
    EXPECT_EQ(done, calls);
  });
  ASSERT_EQ(r.rows.size(), 6u);
  // The last axis varies fastest.
  EXPECT_EQ(r.rows[0].values, (std::vector<std::string>{"0", "off"}));
  EXPECT_EQ(r.rows[1].values, (std::vector<std::string>{"0", "on"}));
  EXPECT_EQ(r.rows[5].values, (std::vector<std::string>{"3", "on"}));
  // Deeper recursion: more passes and specular images, nearer the depth-4 reference.
  EXPECT_LT(r.rows[0].passes, r.rows[2].passes);
  EXPECT_LT(r.rows[2].passes, r.rows[4].passes);
  EXPECT_EQ(r.rows[0].specular_images, 0);
  EXPECT_GT(r.rows[4].specular_images, r.rows[2].specular_images);
  EXPECT_GT(r.rows[0].error.rmse, r.rows[2].error.rmse);
  EXPECT_GT(r.rows[2].error.rmse, r.rows[4].error.rmse);
  // Two-sided stencil: the same image, fewer shadow-volume passes.
  EXPECT_EQ(r.rows[2].color_hash, r.rows[3].color_hash);
  EXPECT_LT(r.rows[3].passes_by_kind.at("shadow_volume"), r.rows[2].passes_by_kind.at("shadow_volume"));
  // The front: nothing both faster and more accurate than a front row; a dominated row is off it.
  for (const SweepRow& a : r.rows) {
    bool dominated = false;
    for (const SweepRow& b : r.rows)
      dominated |= &a != &b && b.ms_median <= a.ms_median && b.error.rmse <= a.error.rmse &&
                   (b.ms_median < a.ms_median || b.error.rmse < a.error.rmse);
    EXPECT_EQ(a.pareto, !dominated);
  }
  const std::vector<std::string> written = write_sweep_outputs(o, r);
  EXPECT_EQ(written.size(), 4u);  // csv, time-error plot, passes plot, report
  const std::string csv = slurp(o.out_csv);
  EXPECT_EQ(csv.substr(0, csv.find('\n')).rfind("reflection.depth,shadows.two_sided,ms_median,ms_min,passes", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
  EXPECT_TRUE(std::filesystem::exists(dir / "r_time_error.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "r_passes.png"));
  const std::string md = slurp((dir / "r.md").string());
  EXPECT_NE(md.find("![time against error](r_time_error.png)"), std::string::npos);
  EXPECT_NE(md.find("times as long"), std::string::npos);
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << e.path();
}

TEST(Sweep, RendersItsOwnReferenceWithTheRayTracer) {
  const auto dir = scratch();
  SweepOptions o;
  o.scene = "shadows";
  o.hw = small();
  o.repeat = 1;
  o.grid = {parse_sweep_axis("lighting.per_pixel=off,on")};
  o.reference_spp = 1;
  o.out_csv = (dir / "s.csv").string();
  const SweepResult r = run_sweep(o);
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_GT(r.reference_ms, 0.0);
  EXPECT_NE(r.reference_label.find("spp 1"), std::string::npos);
  ASSERT_TRUE(r.rows[0].compared && r.rows[1].compared);
  // The reference shades per pixel: per-pixel lighting is nearer it than Gouraud.
  EXPECT_LT(r.rows[1].error.rmse, r.rows[0].error.rmse);
  const std::vector<std::string> written = write_sweep_outputs(o, r);
  EXPECT_TRUE(std::filesystem::exists(dir / "s_reference.exr"));
  EXPECT_TRUE(std::filesystem::exists(dir / "s_reference.png"));
  EXPECT_NE(slurp((dir / "s.md").string()).find("times as long"), std::string::npos);
  o.reference = (dir / "s_reference.png").string();
  EXPECT_THROW(run_sweep(o), Error);  // both a reference image and --reference-spp
}

TEST(Sweep, BadInputIsRefusedBeforeRendering) {
  const auto dir = scratch();
  SweepOptions o;
  o.scene = "mirrors";
  o.hw = small();
  o.repeat = 1;
  o.out_csv = (dir / "r.csv").string();
  int rendered = 0;
  auto count = [&](int, int, const std::string&) { ++rendered; };
  o.grid = {parse_sweep_axis("reflection.depth=1,99")};
  EXPECT_THROW(run_sweep(o, count), Error);
  o.grid = {parse_sweep_axis("reflection.dpeth=1,2")};
  EXPECT_THROW(run_sweep(o, count), Error);
  o.grid = {parse_sweep_axis("reflection.depth=1,2")};
  HardwareConfig other = small();
  other.width = 64;
  {
    Context ctx(other);
    ctx.clear(kClearColor);
    write_color_image((dir / "wide.png").string(), ctx.read_color(0));
  }
  o.reference = (dir / "wide.png").string();
  try {
    run_sweep(o, count);
    FAIL() << "a 64x40 reference for a 48x40 sweep was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("64x40"), std::string::npos) << e.what();
  }
  o.reference.clear();
  o.out_csv = (dir / "no" / "such" / "r.csv").string();
  EXPECT_THROW(run_sweep(o, count), Error);
  EXPECT_EQ(rendered, 0);
  EXPECT_FALSE(std::filesystem::exists((dir / "r.csv")));
}

}  // namespace
}  // namespace onyx
