// onyx view without its window: the script's checks, the camera's navigation, the pass order of
// the pass browser, and the Session's frames (the window shows what they hold; tests/view_test.sh
// runs the window itself under Xvfb).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

#include "io/image_io.hpp"
#include "pipeline/api.hpp"
#include "scenes/bundled.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/scene_render.hpp"
#include "tests/support/errors.hpp"
#include "tools/view/navigation.hpp"
#include "tools/view/pass_order.hpp"
#include "tools/view/script.hpp"
#include "tools/view/session.hpp"

namespace onyx::view {
namespace {

std::vector<Action> parse(const std::string& text) {
  std::istringstream in(text);
  return parse_script(in, "s.view");
}

TEST(ViewScript, ParsesEveryAction) {
  const std::vector<Action> a = parse(
      "# a comment\n"
      "set reflection.depth=3   # trailing comment\n"
      "\n"
      "hw depth_buffers=3\n"
      "camera 0\n"
      "key w 4\n"
      "drag left 10 20 30 40 5\n"
      "scroll -2\n"
      "wait\n"
      "pass 7\n"
      "buffer stencil\n"
      "pixel 3 4\n"
      "screenshot out.png\n"
      "quit\n");
  ASSERT_EQ(a.size(), 12u);
  EXPECT_EQ(a[0].verb, "set");
  EXPECT_EQ(a[0].args, (std::vector<std::string>{"reflection.depth", "3"}));
  EXPECT_EQ(a[0].where, "s.view:2");
  EXPECT_EQ(a[1].args, (std::vector<std::string>{"depth_buffers", "3"}));
  EXPECT_EQ(a[3].numbers, (std::vector<double>{4}));
  EXPECT_EQ(a[4].numbers, (std::vector<double>{10, 20, 30, 40, 5}));
  EXPECT_EQ(a[5].numbers, (std::vector<double>{-2}));
  EXPECT_EQ(a[11].line, 14);
}

TEST(ViewScript, ABadLineNamesFileLineAndWhatItShouldBe) {
  using test::expect_error;
  expect_error([] { parse("wait\nzoom 3\n"); }, {"s.view:2", "unknown action 'zoom'", "drag"});
  expect_error([] { parse("drag left 1 2 3\n"); }, {"s.view:1", "drag left|right|middle X0 Y0 X1 Y1"});
  expect_error([] { parse("drag up 1 2 3 4\n"); }, {"s.view:1", "left, right or middle", "up"});
  expect_error([] { parse("pass x\n"); }, {"s.view:1", "'x' is not an integer"});
  expect_error([] { parse("pass -1\n"); }, {"s.view:1", "0 or more"});
  expect_error([] { parse("key z\n"); }, {"s.view:1", "unknown key 'z'"});
  expect_error([] { parse("\n\nset reflection.depht=3\n"); }, {"s.view:3", "reflection.depht"});
  expect_error([] { parse("set reflection.depth=99\n"); }, {"s.view:1", "reflection.depth", "99"});
  expect_error([] { parse("set reflection.depth\n"); }, {"s.view:1", "set KEY=VALUE"});
  expect_error([] { parse("set demo.fog=linear\n"); }, {"s.view:1", "demo.fog", "not by the scenes"});
  expect_error([] { parse("hw depth_buffers=9\n"); }, {"s.view:1", "depth_buffers"});
  expect_error([] { parse("hw width=100\n"); }, {"s.view:1", "--width"});
  expect_error([] { parse("buffer depth9\n"); }, {"s.view:1", "depth9", "stencil"});
  expect_error([] { parse("quit now\n"); }, {"s.view:1", "expected 'quit'"});
}

TEST(ViewNavigation, OrbitKeepsTheDistanceAndUndoes) {
  Navigator n;
  n.reset({0, 1, 5}, {0, 1, 0}, 2.0);
  n.orbit(100, 0);
  EXPECT_NEAR(glm::length(n.eye() - n.target()), 5.0, 1e-12);
  EXPECT_NEAR(n.eye().y, 1.0, 1e-12);  // a yaw about +Y
  EXPECT_GT(std::abs(n.eye().x), 1.0);
  n.orbit(-100, 0);
  EXPECT_NEAR(glm::length(n.eye() - glm::dvec3(0, 1, 5)), 0.0, 1e-9);
  // Pitch stops short of the pole (up stays +Y: camera.* would refuse a view along it).
  n.orbit(0, 10000);
  const glm::dvec3 d = glm::normalize(n.eye() - n.target());
  EXPECT_NEAR(std::asin(d.y) * 180.0 / 3.14159265358979323846, Navigator::kMaxPitchDegrees, 1e-9);
}

TEST(ViewNavigation, WalkAndLookMoveByTheirSteps) {
  Navigator n;
  n.reset({0, 0, 5}, {0, 0, 0}, 2.0);
  n.walk(1, 0, 0);
  EXPECT_NEAR(n.eye().z, 5.0 - Navigator::kWalkStep * 2.0, 1e-12);
  EXPECT_NEAR(n.target().z, -Navigator::kWalkStep * 2.0, 1e-12);
  n.walk(0, 1, 1);  // right is +X looking down -Z
  EXPECT_NEAR(n.eye().x, Navigator::kWalkStep * 2.0, 1e-12);
  EXPECT_NEAR(n.eye().y, Navigator::kWalkStep * 2.0, 1e-12);
  const glm::dvec3 eye = n.eye();
  n.look(50, 20);
  EXPECT_EQ(n.eye(), eye);  // looking turns about the eye
  n.zoom(1);
  EXPECT_NEAR(glm::length(n.eye() - n.target()), 0.9 * 5.0, 1e-9);
  EXPECT_EQ(point_text({1.0, -0.5, 1.0 / 3.0}), "1,-0.5,0.333333333");
}

RenderSettings small_settings(const std::string& key = "", const std::string& value = "") {
  RenderSettings s;
  if (!key.empty()) apply_setting(s, key, value);
  return s;
}

// The pass browser numbers passes as replay's on_pass_end (and --dump-passes) does; pass_end_order
// derives that order from the frame's statistics, nested scopes included.
TEST(ViewPassOrder, IsTheReplaysOrder) {
  const Scene scene = load_gltf(resolve_scene("mirrors"));
  HardwareConfig hw;
  hw.width = 64;
  hw.height = 48;
  const RenderSettings s = small_settings("aa.samples", "2");
  hw = fit_hardware(hw, frame_requirements(scene, s, 64, 48), {});
  Context ctx(hw);
  std::ostringstream trace;
  ctx.start_trace(trace);
  render_scene(ctx, scene, s);
  ctx.stop_trace();
  const FrameStats stats = ctx.stats();
  const std::vector<PassEntry> order = pass_end_order(stats);
  bool nested = false;
  for (const PassRecord& r : stats.passes) nested = nested || r.depth > 0;
  EXPECT_TRUE(nested) << "the frame should nest passes for this test to mean something";
  std::vector<std::pair<PassKind, std::string>> replayed;
  std::istringstream in(trace.str());
  ReplayOptions ro;
  ro.on_pass_end = [&](Context&, int ordinal, PassKind kind, const std::string& label) {
    EXPECT_EQ(ordinal, static_cast<int>(replayed.size()));
    replayed.emplace_back(kind, label);
  };
  replay_trace(in, "test", ro);
  ASSERT_EQ(order.size(), replayed.size());
  for (size_t i = 0; i < order.size(); ++i) {
    EXPECT_EQ(order[i].ordinal, static_cast<int>(i));
    EXPECT_EQ(order[i].kind, replayed[i].first) << i;
    EXPECT_EQ(order[i].label, replayed[i].second) << i;
  }
}

// Waits for the Session's complete frame (or its error), keeping every picture it showed.
FrameResult complete_frame(Session& s, std::vector<int>* samples_seen = nullptr) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    if (std::optional<FrameResult> r = s.take_frame()) {
      if (samples_seen) samples_seen->push_back(r->samples_done);
      if (r->complete || !r->error.empty()) return *r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ADD_FAILURE() << "no complete frame in 120 s";
  return {};
}

// The picture a complete frame shows is onyx render's for the Session's command line: the same
// settings, the same fitted hardware, the same colour hash. Intermediate pictures come after each
// sample, in order.
TEST(ViewSession, TheCompleteFrameIsTheRendersAndRefinesInSamples) {
  ViewOptions o;
  o.scene = "mirrors";
  o.width = 80;
  o.height = 60;
  o.samples = 3;
  Session s(o);
  Navigator& nav = s.navigator();
  nav.orbit(40, 10);
  nav.walk(2, 0, 0);
  s.camera_moved();
  EXPECT_EQ(s.set("reflection.depth", "3"), "");
  std::vector<int> seen;
  const FrameResult r = complete_frame(s, &seen);
  ASSERT_EQ(r.error, "");
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), 3);
  // Each picture at least as far as the last (the last sample's picture, before the return, and
  // the complete frame both say 3 of 3; the window may skip pictures, never go back).
  EXPECT_GE(seen.front(), 1);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i], seen[i - 1]);

  // The same frame as onyx render draws it from the command line's settings.
  const std::vector<std::string> args = s.command_line();
  RenderSettings rs;
  for (size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == "--set") {
      const std::string kv = args[i + 1];
      apply_setting(rs, kv.substr(0, kv.find('=')), kv.substr(kv.find('=') + 1));
    }
  EXPECT_EQ(rs.aa_samples, 3);
  EXPECT_EQ(rs.specular.depth, 3);
  ASSERT_TRUE(rs.camera_position.has_value());
  const Scene scene = load_gltf(resolve_scene("mirrors"));
  HardwareConfig hw;
  hw.width = 80;
  hw.height = 60;
  hw = fit_hardware(hw, frame_requirements(scene, rs, 80, 60), {});
  Context ctx(hw);
  render_scene(ctx, scene, rs);
  const ColorImage img = ctx.read_color(0);
  EXPECT_EQ(r.color_hash, hex64(fnv1a64(img.data(), img.bytes())));
  EXPECT_EQ(r.picture.rgb, color_picture(img).rgb);
  EXPECT_GT(r.figures.passes, 0);
  EXPECT_EQ(r.figures.passes, ctx.stats().pass_count());
}

// An invalid edit is an error, not applied; a newer change cancels the running frame, and the
// result is the newest settings'.
TEST(ViewSession, InvalidEditsAreRefusedAndChangesRestart) {
  ViewOptions o;
  o.scene = "glass-stack";
  o.width = 64;
  o.height = 48;
  o.samples = 1;
  Session s(o);
  EXPECT_NE(s.set("reflection.depth", "99").find("reflection.depth"), std::string::npos);
  EXPECT_NE(s.set("no.such.key", "1").find("no.such.key"), std::string::npos);
  EXPECT_NE(s.set("clip.surface", "nothing-by-that-name").find("nothing-by-that-name"), std::string::npos);
  EXPECT_NE(s.set_hw("depth_buffers", "9").find("depth_buffers"), std::string::npos);
  EXPECT_EQ(s.value_of("reflection.depth"), "");
  EXPECT_EQ(s.set("transparency.method", "btf1"), "");
  EXPECT_EQ(s.set("transparency.method", "ftb-tz"), "");
  const FrameResult r = complete_frame(s);
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.job, s.current_job());
  EXPECT_EQ(s.settings().effective_method(), TransparencyMethod::FtbTz);
  // Pinned too small: the frame refuses (Context::require), and the Session says so.
  EXPECT_NE(s.set_hw("depth_buffers", "1"), "");
}

}  // namespace
}  // namespace onyx::view
