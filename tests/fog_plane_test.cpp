// The fog_plane extension (Context::fog_plane, section 3.4): the fog coordinate is the signed
// distance from a plane given like a clip plane, interpolated exactly (it is linear in eye
// space); off, the fog coordinate is the eye distance again; a trace replays it.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "framebuffer/error.hpp"
#include "pipeline/context.hpp"
#include "pipeline/replay.hpp"
#include "tests/support/quad.hpp"

namespace onyx {
namespace {

constexpr int kW = 64, kH = 16;

HardwareConfig hw() {
  HardwareConfig h;
  h.width = kW;
  h.height = kH;
  return h;
}

// A white screen-filling quad at eye z = -5, fogged towards black, LINEAR from 0 to kW.
void draw_fogged(Context& ctx, bool plane_on, const glm::mat4& plane_modelview) {
  test::pixel_projection(ctx, kW, kH);
  ctx.clear_color({0, 0, 0, 1});
  ctx.clear(kClearColor | kClearDepth);
  ctx.fog_enable(true);
  ctx.fog_mode(FogMode::Linear);
  ctx.fog_range(0.0f, static_cast<float>(kW));
  ctx.fog_color({0, 0, 0, 1});
  ctx.load_matrix(plane_modelview);
  ctx.fog_plane(plane_on, {1, 0, 0, 0});  // x = 0 in the coordinates of plane_modelview
  ctx.load_identity();
  test::Quad{0, 0, kW, kH, -5.0f, {1, 1, 1, 1}}.draw(ctx);
}

TEST(FogPlane, FogCoordinateIsTheDistanceFromThePlane) {
  Context ctx(hw());
  draw_fogged(ctx, true, glm::mat4(1.0f));
  const ColorImage img = ctx.read_color(0);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const double f = (kW - (x + 0.5)) / kW;  // the pixel centre's distance from x = 0
      const int expect = static_cast<int>(std::lround(f * 255.0));
      const int got = img.rgba8[4 * (static_cast<size_t>(y) * kW + static_cast<size_t>(x))];
      ASSERT_LE(std::abs(got - expect), 1) << x << "," << y;
    }
}

TEST(FogPlane, PlaneIsGivenInTheCoordinatesOfTheModelviewAtTheCall) {
  Context a(hw()), b(hw());
  // Under a modelview translated by +16 in x, the plane x = 0 is the eye plane x = 16: the fog
  // coordinate is x - 16, so pixel x + 16 of b is pixel x of a.
  draw_fogged(a, true, glm::mat4(1.0f));
  glm::mat4 t(1.0f);
  t[3] = glm::vec4(16, 0, 0, 1);
  draw_fogged(b, true, t);
  const ColorImage ia = a.read_color(0), ib = b.read_color(0);
  for (int x = 0; x + 16 < kW; ++x)
    EXPECT_EQ(ia.rgba8[4 * static_cast<size_t>(x)], ib.rgba8[4 * static_cast<size_t>(x + 16)]) << x;
  EXPECT_EQ(ib.rgba8[0], 255) << "a negative fog coordinate clamps to no fog";
}

TEST(FogPlane, OffMeansTheEyeDistanceAgain) {
  Context a(hw()), b(hw());
  draw_fogged(a, false, glm::mat4(1.0f));
  const ColorImage ia = a.read_color(0);
  // The eye distance varies across the quad (sqrt(x^2 + y^2 + 25)): not the plane's ramp.
  EXPECT_NE(ia.rgba8[4 * 10], ia.rgba8[4 * 40]);
  b.fog_plane(true, {1, 0, 0, 0});
  b.fog_plane(false, {1, 0, 0, 0});
  draw_fogged(b, false, glm::mat4(1.0f));
  EXPECT_EQ(ia.rgba8, b.read_color(0).rgba8);
  EXPECT_THROW(b.fog_plane(true, {NAN, 0, 0, 0}), Error);
}

TEST(FogPlane, ATraceReplaysIt) {
  std::ostringstream trace;
  Context ctx(hw());
  ctx.start_trace(trace);
  draw_fogged(ctx, true, glm::mat4(1.0f));
  const ColorImage want = ctx.read_color(0);
  ctx.stop_trace();
  EXPECT_NE(trace.str().find("fog_plane"), std::string::npos);
  std::istringstream in(trace.str());
  const ReplayResult r = replay_trace(in, "fog_plane", ReplayOptions{});
  EXPECT_EQ(r.context->read_color(0).rgba8, want.rgba8);
}

}  // namespace
}  // namespace onyx
