// The sweep of `onyx sweep` (bench/studies/sweep.hpp): combinations in grid order, passes by kind, the
// error against a reference image, the Pareto front, the CSV, the figure descriptions and the
// report; bad settings and a reference of another size are refused before anything is rendered
// or written.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "bench/studies/sweep.hpp"
#include "bench/studies/sweep_shard.hpp"
#include "framebuffer/error.hpp"
#include "io/image_io.hpp"
#include "io/output_file.hpp"
#include "pipeline/context.hpp"
#include "scenes/bundled.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/frame/settings.hpp"
#include "tests/support/errors.hpp"

namespace onyx {
namespace {

std::filesystem::path scratch() {
  const auto d =
      std::filesystem::path(::testing::TempDir()) / ("onyx_sweep_" + std::to_string(::getpid()) + "_" +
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

// A sweep of `scene` at the small size, one run per combination, writing `csv` in `dir`.
SweepOptions small_sweep(const std::string& scene, const std::filesystem::path& dir, const std::string& csv,
                         std::vector<SweepAxis> grid = {}) {
  SweepOptions o;
  o.scene = scene;
  o.hw = small();
  o.repeat = 1;
  o.grid = std::move(grid);
  o.out_csv = (dir / csv).string();
  return o;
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
  SweepOptions o =
      small_sweep("mirrors", dir, "r.csv",
                  {parse_sweep_axis("reflection.depth=0,1,3"), parse_sweep_axis("shadows.two_sided=off,on")});
  o.reference = reference_image(dir);
  o.reference_ms = 1000.0;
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
  EXPECT_EQ(written.size(), 4u);  // csv, time-error figure, passes figure, report
  const std::string csv = slurp(o.out_csv);
  EXPECT_EQ(csv.substr(0, csv.find('\n')).rfind("reflection.depth,shadows.two_sided,ms_median,ms_min,passes", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
  // The time-error figure: every row a point (its grid values beside it), the front in order of time.
  const nlohmann::json te = nlohmann::json::parse(slurp((dir / "r_time_error.json").string()));
  EXPECT_EQ(te["format"], "onyx-figure");
  EXPECT_EQ(te["version"], 1);
  ASSERT_EQ(te["panels"].size(), 1u);
  const nlohmann::json& tp = te["panels"][0];
  EXPECT_EQ(tp["kind"], "curves");
  ASSERT_EQ(tp["curves"].size(), 2u);
  const nlohmann::json& all = tp["curves"][0];
  EXPECT_EQ(all["style"], "markers");
  ASSERT_EQ(all["x"].size(), r.rows.size());
  ASSERT_EQ(all["y"].size(), r.rows.size());
  ASSERT_EQ(all["point_labels"].size(), r.rows.size());
  for (size_t i = 0; i < r.rows.size(); ++i) {
    EXPECT_DOUBLE_EQ(all["x"][i].get<double>(), r.rows[i].ms_median);
    EXPECT_DOUBLE_EQ(all["y"][i].get<double>(), r.rows[i].error.rmse);
  }
  EXPECT_EQ(all["point_labels"][0], "0, off");
  EXPECT_EQ(all["point_labels"][5], "3, on");
  const nlohmann::json& front = tp["curves"][1];
  EXPECT_EQ(front["label"], "Pareto front");
  EXPECT_EQ(front["style"], "lines");
  EXPECT_EQ(front["x"].size(), static_cast<size_t>(std::count_if(r.rows.begin(), r.rows.end(),
                                                                 [](const SweepRow& w) { return w.pareto; })));
  for (size_t i = 1; i < front["x"].size(); ++i)
    EXPECT_LE(front["x"][i - 1].get<double>(), front["x"][i].get<double>());
  // The passes figure: against the depth for the rows with the first row's other values
  // (two_sided off: rows 0, 2, 4), images drawn and predicted beside.
  const nlohmann::json pf = nlohmann::json::parse(slurp((dir / "r_passes.json").string()));
  ASSERT_EQ(pf["panels"].size(), 2u);
  const nlohmann::json& passes = pf["panels"][0]["curves"];
  const nlohmann::json& images = pf["panels"][1]["curves"];
  ASSERT_EQ(passes.size(), 1u);
  ASSERT_EQ(images.size(), 2u);
  EXPECT_EQ(passes[0]["x"], nlohmann::json({0.0, 1.0, 3.0}));
  for (size_t i = 0; i < 3; ++i) {
    const SweepRow& row = r.rows[2 * i];
    EXPECT_EQ(passes[0]["y"][i].get<double>(), static_cast<double>(row.passes));
    EXPECT_EQ(images[0]["y"][i].get<double>(), static_cast<double>(row.specular_images));
    EXPECT_EQ(images[1]["y"][i].get<double>(), static_cast<double>(row.specular_predicted));
  }
  EXPECT_EQ(images[1]["label"], "images predicted (no culling)");
  // The report shows the figures as bench/studies/plot.py names them, and says how to draw them.
  const std::string md = slurp((dir / "r.md").string());
  EXPECT_NE(md.find("![time against error](r_time_error.png)"), std::string::npos);
  EXPECT_NE(md.find("bench/studies/plot.py r_time_error.json r_passes.json"), std::string::npos);
  EXPECT_NE(md.find("times as long"), std::string::npos);
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << e.path();
}

TEST(Sweep, RendersItsOwnReferenceWithTheRayTracer) {
  const auto dir = scratch();
  SweepOptions o = small_sweep("shadows", dir, "s.csv", {parse_sweep_axis("lighting.per_pixel=off,on")});
  o.reference_spp = 1;
  const SweepResult r = run_sweep(o);
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_GT(r.reference_ms, 0.0);
  EXPECT_NE(r.reference_label.find("spp 1"), std::string::npos);
  ASSERT_TRUE(r.rows[0].compared && r.rows[1].compared);
  // The reference shades per pixel: per-pixel lighting is nearer it than Gouraud.
  EXPECT_LT(r.rows[1].error.rmse, r.rows[0].error.rmse);
  // Its noise, against 4 times the samples: above 0 (spp 1 aliases every edge the spp 4 one
  // smooths), and smaller at spp 4 against 16 (it converges as the samples grow).
  EXPECT_EQ(r.reference_noise_spp, 4);
  EXPECT_GT(r.reference_noise, 0.0);
  {
    SweepOptions more = o;
    more.reference_spp = 4;
    more.out_csv.clear();
    const SweepResult m = run_sweep(more);
    EXPECT_EQ(m.reference_noise_spp, 16);
    EXPECT_GT(m.reference_noise, 0.0);
    EXPECT_LT(m.reference_noise, r.reference_noise);
  }
  EXPECT_TRUE(r.reference_keys.empty());  // lighting.per_pixel is the frame's: the reference ignores it
  const std::vector<std::string> written = write_sweep_outputs(o, r);
  EXPECT_TRUE(std::filesystem::exists(dir / "s_reference.exr"));
  EXPECT_TRUE(std::filesystem::exists(dir / "s_reference.png"));
  const std::string md = slurp((dir / "s.md").string());
  EXPECT_NE(md.find("times as long"), std::string::npos);
  EXPECT_NE(md.find("its own noise: RMSE"), std::string::npos);
  EXPECT_EQ(md.find("Warning"), std::string::npos);
  o.reference = (dir / "s_reference.png").string();
  EXPECT_THROW(run_sweep(o), Error);  // both a reference image and --reference-spp
}

// The issue 21 study, small: reflection.depth swept against the sweep's own reference. The
// reference follows the mirrors' paths to its own limits, whatever the grid says, so the error
// cannot rise with the depth: each level the frame adds is a level of the reference's image.
// (Against a reference that stopped at the base's reflection.depth=2, depth 3 was farther than 2.)
TEST(Sweep, DepthIsMeasuredAgainstAReferenceThatDoesNotMoveWithIt) {
  const auto dir = scratch();
  SweepOptions o =
      small_sweep("mirrors", dir, "d.csv",
                  {parse_sweep_axis("reflection.depth=0,1,2,3,4"), parse_sweep_axis("lighting.per_pixel=on,off")});
  o.reference_spp = 1;
  const SweepResult r = run_sweep(o);
  ASSERT_EQ(r.rows.size(), 10u);
  EXPECT_TRUE(r.reference_keys.empty());
  for (size_t lighting = 0; lighting < 2; ++lighting)
    for (size_t d = 1; d < 5; ++d)
      EXPECT_LT(r.rows[2 * d + lighting].error.rmse, r.rows[2 * (d - 1) + lighting].error.rmse)
          << "depth " << d << " " << r.rows[2 * d + lighting].values[1];
}

// A swept key that the reference reads (it says what the scene is, here the light model) changes
// the reference too: named in the result, the report and the terminal's warnings; the frame's
// keys beside it are not.
TEST(Sweep, ASweptKeyTheReferenceReadsIsNamed) {
  const auto dir = scratch();
  SweepOptions o =
      small_sweep("shadows", dir, "k.csv",
                  {parse_sweep_axis("shadows.method=capped,zfail"), parse_sweep_axis("lighting.model=blinn,phong"),
                   parse_sweep_axis("translucency.samples=1,4")});
  o.sets = {{"lighting.model", "phong"}};
  o.reference_spp = 1;
  const SweepResult r = run_sweep(o);
  EXPECT_EQ(r.reference_keys, std::vector<std::string>{"lighting.model"});
  const std::vector<std::string> warnings = sweep_warnings(o, r);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("--grid lighting.model changes the reference too"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("(lighting.model=phong)"), std::string::npos) << warnings[0];  // the base's value
  write_sweep_outputs(o, r);
  EXPECT_NE(slurp((dir / "k.md").string()).find("**Warning:** --grid lighting.model changes the reference too"),
            std::string::npos);
}

TEST(Sweep, BadInputIsRefusedBeforeRendering) {
  const auto dir = scratch();
  SweepOptions o = small_sweep("mirrors", dir, "r.csv");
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

// ---- sharded sweeps (bench/studies/sweep_shard.hpp) ----

// The CSV's cells without the timing columns (ms_median, ms_min and the Pareto front, which
// follows the timings).
std::vector<std::vector<std::string>> untimed_cells(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(slurp(path));
  std::vector<bool> keep;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream l(line);
    for (std::string cell; std::getline(l, cell, ',');) cells.push_back(cell);
    if (keep.empty())
      for (const std::string& c : cells) keep.push_back(c != "ms_median" && c != "ms_min" && c != "pareto");
    std::vector<std::string> kept;
    for (size_t i = 0; i < cells.size(); ++i)
      if (i < keep.size() && keep[i]) kept.push_back(cells[i]);
    rows.push_back(kept);
  }
  return rows;
}

// mirrors over 6 combinations against the depth-4 image.
SweepOptions shardable_sweep(const std::filesystem::path& dir, const std::string& csv) {
  SweepOptions o = small_sweep(
      "mirrors", dir, csv, {parse_sweep_axis("reflection.depth=0,1,2"), parse_sweep_axis("shadows.two_sided=off,on")});
  o.reference = reference_image(dir);
  o.reference_ms = 1000.0;
  return o;
}

// Shard k of n of `o` rendered and written as dir/part-k.json.
std::string write_part(SweepOptions o, const std::filesystem::path& dir, int k, int n) {
  o.shard = k;
  o.shards = n;
  o.out_csv.clear();
  const SweepResult r = run_sweep(o);
  const std::string path = (dir / ("part-" + std::to_string(k) + ".json")).string();
  OutputFiles out;
  write_sweep_part(out, path, o, r, 1.0);
  out.commit();
  return path;
}

TEST(SweepShard, KOfNParses) {
  const SweepShard s = parse_sweep_shard("2/3");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 3);
  EXPECT_EQ(parse_sweep_shard("1/1").count, 1);
  EXPECT_NE(test::error_message([] { parse_sweep_shard("0/3"); }).find("K must be 1..3"), std::string::npos);
  EXPECT_NE(test::error_message([] { parse_sweep_shard("4/3"); }).find("K must be 1..3"), std::string::npos);
  EXPECT_NE(test::error_message([] { parse_sweep_shard("1/0"); }).find("N must be"), std::string::npos);
  EXPECT_NE(test::error_message([] { parse_sweep_shard("3"); }).find("expected K/N"), std::string::npos);
  for (const char* bad : {"a/3", "1/", "/3", "-1/3", "1/3x", "1.5/3", "1/99999999"})
    EXPECT_NE(test::error_message([&] { parse_sweep_shard(bad); }).find(std::string("--shard '") + bad + "'"),
              std::string::npos)
        << bad;
}

TEST(SweepShard, ShardsSplitTheCombinationsByIndex) {
  EXPECT_EQ(shard_combinations(7, 1, 3), (std::vector<size_t>{0, 3, 6}));
  EXPECT_EQ(shard_combinations(7, 3, 3), (std::vector<size_t>{2, 5}));
  EXPECT_EQ(shard_combinations(3, 0, 0), (std::vector<size_t>{0, 1, 2}));
  // Every combination in exactly one shard.
  for (int n = 1; n <= 5; ++n) {
    std::vector<int> seen(11, 0);
    for (int k = 1; k <= n; ++k)
      for (const size_t c : shard_combinations(11, k, n)) ++seen[c];
    EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), 11) << n;
  }
}

TEST(SweepShard, BadShardsAreRefusedBeforeRendering) {
  const auto dir = scratch();
  SweepOptions o = shardable_sweep(dir, "r.csv");
  int rendered = 0;
  auto count = [&](int, int, const std::string&) { ++rendered; };
  o.shard = 4, o.shards = 3;
  EXPECT_NE(test::error_message([&] { run_sweep(o, count); }).find("--shard 4/3"), std::string::npos);
  o.shard = 0, o.shards = 3;
  EXPECT_NE(test::error_message([&] { run_sweep(o, count); }).find("1 <= K <= N"), std::string::npos);
  o.shard = 1, o.shards = 7;  // 6 combinations
  EXPECT_NE(test::error_message([&] { run_sweep(o, count); }).find("would leave a shard empty"), std::string::npos);
  o.shards = 3;
  o.reference.clear();
  o.reference_spp = 1;
  EXPECT_NE(test::error_message([&] { run_sweep(o, count); }).find("once per shard"), std::string::npos);
  EXPECT_EQ(rendered, 0);
}

// Three shards merged: the outputs of the unsharded sweep but for the timings.
TEST(SweepShard, MergedShardsAreTheUnshardedSweep) {
  const auto dir = scratch();
  SweepOptions whole = shardable_sweep(dir, "whole.csv");
  write_sweep_outputs(whole, run_sweep(whole));
  std::vector<std::string> parts;
  for (int k : {3, 1, 2}) parts.push_back(write_part(whole, dir, k, 3));  // any order
  const nlohmann::json part = nlohmann::json::parse(slurp(parts[1]));
  EXPECT_EQ(part["format"], "onyx-sweep-part");
  EXPECT_EQ(part["rows"].size(), 2u);  // combinations 0 and 3
  EXPECT_EQ(part["rows"][1]["combination"], 3);
  MergedSweep m = merge_sweep_parts(parts);
  EXPECT_EQ(m.shards, 3);
  ASSERT_EQ(m.result.rows.size(), 6u);
  m.options.out_csv = (dir / "merged.csv").string();
  EXPECT_EQ(write_sweep_outputs(m.options, m.result).size(), 4u);
  const auto a = untimed_cells((dir / "whole.csv").string()), b = untimed_cells((dir / "merged.csv").string());
  EXPECT_EQ(a.size(), 7u);
  EXPECT_EQ(a, b);
  EXPECT_EQ(slurp((dir / "whole_passes.json").string()), slurp((dir / "merged_passes.json").string()));
  // The report: the same settings, reference and table (times aside) in the same order.
  const std::string md = slurp((dir / "merged.md").string());
  EXPECT_NE(md.find("6 combinations"), std::string::npos);
  EXPECT_NE(md.find("Errors are against `" + whole.reference + "`"), std::string::npos);
  EXPECT_NE(md.find("![time against error](merged_time_error.png)"), std::string::npos);
}

// merge_sweep_parts's refusal of `parts` ("" when it merges them).
std::string merge_error(const std::vector<std::string>& parts) {
  return test::error_message([&] { merge_sweep_parts(parts); });
}

TEST(SweepShard, MergeRefusesMixedDuplicatedAndMissingParts) {
  const auto dir = scratch();
  const SweepOptions o = shardable_sweep(dir, "r.csv");
  const std::string p1 = write_part(o, dir, 1, 3), p2 = write_part(o, dir, 2, 3), p3 = write_part(o, dir, 3, 3);
  EXPECT_EQ(merge_error({p1, p2, p3}), "");
  // A missing shard and two missing shards, named.
  EXPECT_NE(merge_error({p1, p3}).find("shard 2/3 is missing"), std::string::npos);
  EXPECT_NE(merge_error({p2}).find("shards 1/3, 3/3 are missing"), std::string::npos);
  // A duplicate names both files.
  const std::string copy = (dir / "copy.json").string();
  std::filesystem::copy_file(p2, copy);
  const std::string dup = merge_error({p1, p2, copy, p3});
  EXPECT_NE(dup.find("shard 2/3 is given twice"), std::string::npos) << dup;
  EXPECT_NE(dup.find(copy), std::string::npos) << dup;
  // A part of another sweep (other base settings), named with the field that differs.
  std::filesystem::create_directories(dir / "other");
  SweepOptions other = o;
  other.sets = {{"lighting.per_pixel", "on"}};
  const std::string q2 = write_part(other, dir / "other", 2, 3);
  const std::string mixed = merge_error({p1, q2, p3});
  EXPECT_NE(mixed.find("parts of different sweeps: their settings differ"), std::string::npos) << mixed;
  EXPECT_NE(mixed.find(q2), std::string::npos) << mixed;
  // Another reference image: its hash differs.
  SweepOptions other_ref = o;
  other_ref.reference = (dir / "other" / "ref.png").string();
  {
    Context ctx(small());
    ctx.clear(kClearColor);
    write_color_image(other_ref.reference, ctx.read_color(0));
  }
  const std::string r2 = write_part(other_ref, dir / "other", 2, 3);
  EXPECT_NE(merge_error({p1, r2, p3}).find("their reference differ"), std::string::npos);
  // The same sweep cut into another number of shards.
  EXPECT_NE(merge_error({p1, write_part(o, dir / "other", 1, 2)}).find("one number of shards"), std::string::npos);
  // Not a part at all, and no part.
  EXPECT_NE(merge_error({p1, o.reference}).find("is not a sweep part"), std::string::npos);
  EXPECT_NE(merge_error({}).find("no parts"), std::string::npos);
  // A part whose rows were edited into another shard's, and one with a row cut short.
  nlohmann::json j = nlohmann::json::parse(slurp(p3));
  j["rows"][0]["combination"] = 0;
  const std::string edited = (dir / "edited.json").string();
  std::ofstream(edited) << j.dump();
  EXPECT_NE(merge_error({p1, p2, edited}).find("not shard 3/3's"), std::string::npos);
  j = nlohmann::json::parse(slurp(p3));
  j["rows"][1].erase("passes");
  std::ofstream(edited) << j.dump();
  EXPECT_NE(merge_error({p1, p2, edited}).find("row 1 is not complete"), std::string::npos);
  // The identity cut short in every part: refused, not a crash.
  std::vector<std::string> cut;
  for (const std::string& p : {p1, p2, p3}) {
    j = nlohmann::json::parse(slurp(p));
    j["sweep"].erase("repeat");
    cut.push_back((dir / ("cut-" + std::to_string(cut.size()) + ".json")).string());
    std::ofstream(cut.back()) << j.dump();
  }
  EXPECT_NE(merge_error(cut).find("not as onyx sweep --shard writes it"), std::string::npos) << merge_error(cut);
}

}  // namespace
}  // namespace onyx
