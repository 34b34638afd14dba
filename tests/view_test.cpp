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
#include "tests/support/scene_data.hpp"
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
  EXPECT_EQ(parse("key m\n")[0].args, std::vector<std::string>{"m"});  // meter the exposure again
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

// The value of --set lighting.exposure in a command line (empty: not there), and how often it is given.
std::string exposure_arg(const std::vector<std::string>& args, int* count = nullptr) {
  std::string v;
  int n = 0;
  for (size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == "--set" && args[i + 1].rfind("lighting.exposure=", 0) == 0) {
      v = args[i + 1].substr(std::string("lighting.exposure=").size());
      ++n;
    }
  if (count) *count = n;
  return v;
}

// lighting.exposure=auto: metered once from the first view; moving the camera (and dragging the
// clipping surface) keeps it, every frame is drawn at it, and the command line pins it; meter_again
// meters the current view; a setting changed meters too; lighting.exposure=VALUE fixes it.
TEST(ViewSession, TheExposureIsMeteredOnceAndKeptAsTheCameraMoves) {
  ViewOptions o;
  o.scene = "mirrors";
  o.width = 80;
  o.height = 60;
  o.samples = 1;
  Session s(o);
  const Scene scene = load_gltf(resolve_scene("mirrors"));
  ASSERT_TRUE(s.exposure_auto());
  const float first = s.exposure();
  // The first view's meter is onyx render's auto exposure for the scene's camera.
  EXPECT_EQ(first, scene_exposure(scene, RenderSettings{}, 80, 60));
  EXPECT_TRUE(s.meter().metered);
  EXPECT_GT(s.meter().lit, 0u);
  s.restart();  // the window starts the first frame
  EXPECT_EQ(complete_frame(s).figures.exposure, first);

  Navigator& nav = s.navigator();
  for (int step = 0; step < 4; ++step) {
    nav.orbit(60, 15);
    nav.walk(2, 0, 0);
    s.camera_moved();
    EXPECT_EQ(s.exposure(), first) << step;
    const FrameResult r = complete_frame(s);
    ASSERT_EQ(r.error, "");
    EXPECT_EQ(r.figures.exposure, first) << step;
    EXPECT_TRUE(r.figures.exposure_auto);
  }
  EXPECT_TRUE(s.moved_since_meter());
  // The moved view meters otherwise: what the test shows is the value kept, not the view's.
  const float here = scene_exposure(scene, s.settings(), 80, 60);
  ASSERT_NE(here, first) << "the orbit should change what the meter sees for this test to mean something";
  // The command line draws the same frame: the kept exposure, given once, reading back exactly.
  int given = 0;
  const std::string text = exposure_arg(s.command_line(), &given);
  EXPECT_EQ(given, 1);
  EXPECT_EQ(small_settings("lighting.exposure", text).exposure, first) << text;
  // The settings keep auto; only the frames' settings pin it.
  EXPECT_LT(s.settings().exposure, 0.0f);
  EXPECT_EQ(s.frame_settings().exposure, first);

  // Meter again: the current view's exposure.
  EXPECT_TRUE(s.meter_again());
  EXPECT_EQ(s.exposure(), here);
  EXPECT_FALSE(s.moved_since_meter());
  EXPECT_EQ(complete_frame(s).figures.exposure, here);

  // A setting changed (not the navigation's keys) meters from the view of the moment.
  nav.orbit(-120, -20);
  s.camera_moved();
  EXPECT_EQ(s.exposure(), here);
  EXPECT_EQ(s.set("reflection.depth", "2"), "");
  EXPECT_EQ(s.exposure(), scene_exposure(scene, s.settings(), 80, 60));

  // lighting.exposure=VALUE fixes it: moving and meter_again keep the value.
  EXPECT_EQ(s.set("lighting.exposure", "0.5"), "");
  EXPECT_FALSE(s.exposure_auto());
  EXPECT_EQ(s.exposure(), 0.5f);
  EXPECT_FALSE(s.meter().metered);
  nav.orbit(30, 0);
  s.camera_moved();
  EXPECT_FALSE(s.meter_again());
  const FrameResult fixed = complete_frame(s);
  EXPECT_EQ(fixed.figures.exposure, 0.5f);
  EXPECT_FALSE(fixed.figures.exposure_auto);
  EXPECT_EQ(exposure_arg(s.command_line(), &given), "0.5");
  EXPECT_EQ(given, 1);
  // Back to auto: metered again, from this view.
  EXPECT_EQ(s.set("lighting.exposure", ""), "");
  EXPECT_TRUE(s.exposure_auto());
  EXPECT_EQ(s.exposure(), scene_exposure(scene, s.settings(), 80, 60));
}

// The image size follows the scene camera's aspectRatio where --width or --height is not given
// (camera_image_size, as onyx render's); a size given whole is kept, with a note.
TEST(ViewSession, TheCamerasAspectSetsTheImageSize) {
  const std::string wide = (test::scene_data_dir() / "plain" / "two-cameras.gltf").string();  // 16:9
  auto session = [&](int w, int h, bool wg, bool hg, const std::string& scene) {
    ViewOptions o;
    o.scene = scene;
    o.width = w, o.height = h;
    o.width_given = wg, o.height_given = hg;
    o.samples = 1;
    return std::make_unique<Session>(o);
  };
  {
    auto s = session(640, 480, false, false, wide);
    EXPECT_EQ(s->width(), 640);
    EXPECT_EQ(s->height(), 360);
    EXPECT_NE(s->size_line().find("640x360"), std::string::npos) << s->size_line();
    EXPECT_NE(s->size_line().find("aspectRatio 1.778"), std::string::npos) << s->size_line();
  }
  {
    auto s = session(160, 480, true, false, wide);
    EXPECT_EQ(s->width(), 160);
    EXPECT_EQ(s->height(), 90);
    // The frame is drawn at that size, and the command line says it.
    s->restart();
    const FrameResult r = complete_frame(*s);
    ASSERT_EQ(r.error, "");
    EXPECT_EQ(r.picture.width, 160);
    EXPECT_EQ(r.picture.height, 90);
    const std::vector<std::string> args = s->command_line();
    ASSERT_GE(args.size(), 5u);
    EXPECT_EQ(std::vector<std::string>(args.begin() + 1, args.begin() + 5),
              (std::vector<std::string>{"--width", "160", "--height", "90"}));
  }
  {
    auto s = session(640, 90, false, true, wide);
    EXPECT_EQ(s->width(), 160);
    EXPECT_EQ(s->height(), 90);
  }
  {
    // Both given, another shape: kept (the camera's vertical field of view, the window's aspect).
    auto s = session(120, 120, true, true, wide);
    EXPECT_EQ(s->width(), 120);
    EXPECT_EQ(s->height(), 120);
    EXPECT_EQ(s->size_line().rfind("note: camera 'Camera' has aspectRatio 1.778", 0), 0u) << s->size_line();
  }
  {
    // No camera (the framing camera): the options' size.
    auto s = session(640, 480, false, false, (test::scene_data_dir() / "plain" / "no-lights-no-camera.gltf").string());
    EXPECT_EQ(s->width(), 640);
    EXPECT_EQ(s->height(), 480);
    EXPECT_NE(s->size_line().find("(the default)"), std::string::npos) << s->size_line();
  }
}

}  // namespace
}  // namespace onyx::view
