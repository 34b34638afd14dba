// Specular images (techniques/specular.hpp, chapter 3 and section 5.2): a mirror's image inside
// its mask is the scene rendered directly from the reflected camera with the mirror's plane as a
// clip plane, pixel for pixel; two parallel mirrors show d nested images at the places the
// unfolded geometry predicts, and no more; a refractive face switches to wholly reflective once
// as the view sweeps across its critical angle; an occluded face spawns no image; the stencil
// budget is checked before anything is drawn; translucency is reproducible and leaves the rest of
// the frame untouched; the image does not depend on tiles or threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "framebuffer/error.hpp"
#include "pipeline/context.hpp"
#include "techniques/specular.hpp"
#include "tests/support/objects.hpp"
#include "tests/support/pixels.hpp"

namespace onyx {
namespace {

constexpr int kW = 320, kH = 240;

using test::box;
using test::draw;
using test::Object;
using test::quad;

// An unlit scene of flat-coloured objects; each specular face is one of the objects.
struct TestScene {
  std::vector<Object> objects;
  SpecularScene scene;

  void add_face(SpecularFaceKind kind, const Object& o, double weight, double ior = 1.5) {
    SpecularFace f;
    f.kind = kind;
    const glm::dvec3 p0(o.positions[0]), p1(o.positions[1]), p2(o.positions[2]);
    const glm::dvec3 n = glm::normalize(glm::cross(p1 - p0, p2 - p0));
    f.plane = glm::dvec4(n, -glm::dot(n, p0));
    for (const glm::vec3& p : o.positions) f.outline.emplace_back(p);
    f.weight = weight;
    f.ior = ior;
    f.name = "face " + std::to_string(scene.faces.size());
    objects.push_back(o);
    objects.back().face = static_cast<int>(scene.faces.size());
    scene.faces.push_back(std::move(f));
  }

  void finish(glm::vec3 eye, glm::vec3 at, float fovy = 60.0f) {
    scene.view = glm::lookAt(eye, at, glm::vec3(0, 1, 0));
    scene.projection = glm::perspective(glm::radians(fovy), static_cast<float>(kW) / kH, 0.1f, 100.0f);
    scene.background = {0.0f, 0.0f, 0.0f, 1.0f};
    for (const Object& o : objects) {
      if (o.face < 0) continue;
      SpecularFace& f = scene.faces[static_cast<size_t>(o.face)];
      const Object* obj = &o;
      f.draw_face = [obj](Context& c, const glm::mat4& view) {
        c.cull_face(CullMode::None);
        draw(c, *obj, view);
      };
      f.draw_surface = [obj](Context& c, const glm::mat4& view) {
        c.lighting_enable(false);
        c.texture_enable(false);
        c.cull_face(CullMode::None);
        draw(c, *obj, view);
      };
    }
    scene.draw_scene = [this](Context& c, const SpecularView& v) {
      c.lighting_enable(false);
      c.texture_enable(false);
      c.cull_face(CullMode::None);
      c.depth_function(0, CompareFunc::Less);
      c.depth_write(0);
      c.blend_function(BlendFactor::One, BlendFactor::Zero);
      for (const Object& o : objects)
        if (o.face < 0 || o.face != v.face) draw(c, o, v.view);
    };
  }
};

HardwareConfig hw(int stencil_bits = 8) { return test::hardware(kW, kH, stencil_bits); }

void begin_frame(Context& ctx, const SpecularScene& s) {
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_matrix(s.projection);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_matrix(s.view);
  ctx.clear_color(s.background);
  ctx.clear_depth(1.0);
  ctx.clear(kClearColor | kClearDepth);
}

std::vector<uint8_t> render(const HardwareConfig& h, const SpecularScene& s, const SpecularOptions& o,
                            SpecularResult* result = nullptr) {
  Context ctx(h);
  begin_frame(ctx, s);
  const SpecularResult r = render_specular(ctx, s, o);
  if (result) *result = r;
  return ctx.read_color(0).rgba8;
}

uint32_t pixel(const std::vector<uint8_t>& img, int x, int y) { return test::rgba8_word(img, kW, x, y); }

uint32_t pack(glm::vec4 c) {
  const uint8_t b[4] = {static_cast<uint8_t>(std::lround(c.r * 255)), static_cast<uint8_t>(std::lround(c.g * 255)),
                        static_cast<uint8_t>(std::lround(c.b * 255)), static_cast<uint8_t>(std::lround(c.a * 255))};
  uint32_t v;
  std::memcpy(&v, b, 4);
  return v;
}

const glm::vec4 kRed{1, 0, 0, 1}, kGreen{0, 1, 0, 1}, kBlue{0, 0, 1, 1}, kYellow{1, 1, 0, 1},
    kGrey{0.5f, 0.5f, 0.5f, 1}, kMagenta{1, 0, 1, 1}, kCyan{0, 1, 1, 1}, kWhite{1, 1, 1, 1};

// A wall mirror with objects in front, a wall behind the camera, and a yellow box behind the
// mirror that only a missing clip plane would show.
TestScene mirror_scene() {
  TestScene t;
  t.objects.push_back(box({-0.6f, -0.3f, -1.5f}, {0.3f, 0.3f, 0.3f}, kRed));
  t.objects.push_back(box({0.7f, 0.2f, -2.2f}, {0.25f, 0.5f, 0.25f}, kGreen));
  t.objects.push_back(quad({0, 0, 4}, {0, 0, -1}, {0, 1, 0}, 6, 4, kBlue));
  t.objects.push_back(quad({0, -1.2f, 0}, {0, 1, 0}, {0, 0, -1}, 6, 6, kGrey));
  t.objects.push_back(box({0.0f, 0.0f, -3.6f}, {0.8f, 0.8f, 0.3f}, kYellow));
  t.add_face(SpecularFaceKind::Mirror, quad({0, 0.1f, -3}, {0, 0, 1}, {0, 1, 0}, 1.6f, 1.0f, kMagenta), 1.0);
  t.finish({0.4f, 0.3f, 2.0f}, {0, 0, -3});
  return t;
}

TEST(Specular, MirrorImageEqualsTheReflectedCameraWithAClipPlane) {
  TestScene t = mirror_scene();
  SpecularOptions o;
  o.depth = 1;
  o.correction = RefractionCorrection::None;
  const std::vector<uint8_t> img = render(hw(), t.scene, o);
  SpecularOptions off = o;
  off.enabled = false;
  const std::vector<uint8_t> plain = render(hw(), t.scene, off);

  // The scene drawn directly from the reflected camera, clipped by the mirror's plane.
  Context ctx(hw());
  begin_frame(ctx, t.scene);
  SpecularView v0;
  v0.view = t.scene.view;
  v0.view_d = glm::dmat4(t.scene.view);
  v0.projection = glm::dmat4(t.scene.projection);
  const SpecularView r = specular_child_view(v0, t.scene, 0, o, kW, kH);
  ctx.load_matrix(r.view);
  ctx.clip_plane(0, glm::vec4(r.clip));
  ctx.clip_plane_enable(0, true);
  ctx.front_face_ccw(false);
  t.scene.draw_scene(ctx, r);
  const std::vector<uint8_t> direct = ctx.read_color(0).rgba8;

  const uint32_t magenta = pack(kMagenta);
  int inside = 0, red = 0, blue = 0, yellow = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      if (pixel(plain, x, y) == magenta) {
        ++inside;
        ASSERT_EQ(pixel(img, x, y), pixel(direct, x, y)) << "inside the mirror at " << x << "," << y;
        red += pixel(img, x, y) == pack(kRed);
        blue += pixel(img, x, y) == pack(kBlue);
        yellow += pixel(img, x, y) == pack(kYellow);
      } else {
        ASSERT_EQ(pixel(img, x, y), pixel(plain, x, y)) << "outside the mirror at " << x << "," << y;
      }
    }
  EXPECT_GT(inside, 2000);
  EXPECT_GT(red, 50) << "the red box's reflection";
  EXPECT_GT(blue, 200) << "the wall behind the camera";
  EXPECT_EQ(yellow, 0) << "the box behind the mirror is clipped away";
}

// Two parallel mirrors facing each other, a red box between them nearer the back one, the
// camera looking at the back mirror: the k-th nested image of the box is the box reflected k
// times, at z = -6k for mirrors at z = -3 and z = +3 (A(p) = -6 - z, B(p) = 6 - z alternately).
TEST(Specular, ParallelMirrorsShowDNestedImagesWhereTheGeometryPutsThem) {
  TestScene t;
  // Narrow view, box off-axis: image k's centre lies 448 x 1.2 / (1.5 + 6k) pixels right of the
  // image centre and the box is 448 x 2 x 0.12 / (1.5 + 6k) pixels wide, so images k and k + 1
  // are apart by more than half a box (two pixels at k = 4).
  const glm::vec3 centre(1.2f, 0.0f, 0.0f);
  t.objects.push_back(box(centre, {0.12f, 0.12f, 0.12f}, kRed));
  t.add_face(SpecularFaceKind::Mirror, quad({0, 0, -3}, {0, 0, 1}, {0, 1, 0}, 6, 4, kGrey), 1.0);
  t.add_face(SpecularFaceKind::Mirror, quad({0, 0, 3}, {0, 0, -1}, {0, 1, 0}, 6, 4, kCyan), 1.0);
  const glm::vec3 eye(0.0f, 0.0f, 1.5f);
  t.finish(eye, {0, 0, -3}, 30.0f);
  const glm::mat4 pv = t.scene.projection * t.scene.view;
  auto image_pixel = [&](int k) {
    const glm::vec4 c = pv * glm::vec4(centre.x, centre.y, -6.0f * static_cast<float>(k), 1.0f);
    return glm::ivec2(static_cast<int>((c.x / c.w + 1) * 0.5f * kW), static_cast<int>((c.y / c.w + 1) * 0.5f * kH));
  };
  for (int d = 1; d <= 4; ++d) {
    SpecularOptions o;
    o.depth = d;
    SpecularResult res;
    const std::vector<uint8_t> img = render(hw(), t.scene, o, &res);
    for (int k = 1; k <= d + 1; ++k) {
      const glm::ivec2 p = image_pixel(k);
      const bool red = pixel(img, p.x, p.y) == pack(kRed);
      EXPECT_EQ(red, k <= d) << "depth " << d << ": image " << k << " at " << p.x << "," << p.y;
    }
    ASSERT_EQ(res.levels.size(), static_cast<size_t>(d));
    // Each level sees the one mirror it did not come through: one image per level; predicted
    // n (n - 1)^(i - 1) = 2 for two mutually visible faces; level 1 culls the mirror behind the eye.
    for (const SpecularLevelCount& l : res.levels) {
      EXPECT_EQ(l.images, 1) << "level " << l.level;
      EXPECT_EQ(l.predicted, 2);
    }
  }
}

TEST(Specular, OccludedFaceSpawnsNoImage) {
  TestScene t = mirror_scene();
  // A wall between the camera and the mirror.
  t.objects.insert(t.objects.begin(), quad({0, 0, -2.8f}, {0, 0, 1}, {0, 1, 0}, 5, 5, kWhite));
  t.finish({0.4f, 0.3f, 2.0f}, {0, 0, -3});
  SpecularOptions o;
  o.depth = 3;
  SpecularResult r;
  render(hw(), t.scene, o, &r);
  EXPECT_EQ(r.images, 0);
  EXPECT_EQ(r.levels[0].culled, 1);
  TestScene visible = mirror_scene();
  render(hw(), visible.scene, o, &r);
  EXPECT_EQ(r.images, 1);  // one mirror: level 2 has no other face to see
  EXPECT_EQ(r.levels[0].culled, 0);
}

// A mirror in front of the eye but outside the view (section 3.5's viewpoint culling): culled
// on the CPU from its screen bounds, with no push, mask, query or pop pass, and the same image
// the occlusion query's culling gives.
TEST(Specular, FaceOutsideTheViewIsCulledBeforeAnyPass) {
  TestScene t = mirror_scene();
  const glm::vec3 eye(0.4f, 0.3f, 2.0f);
  t.finish(eye, eye + glm::vec3(1.0f, 0.0f, -0.6f), 30.0f);
  SpecularOptions o;
  o.depth = 2;
  Context ctx(hw());
  begin_frame(ctx, t.scene);
  const SpecularResult r = render_specular(ctx, t.scene, o);
  EXPECT_EQ(r.images, 0);
  EXPECT_EQ(r.levels[0].culled, 1);
  EXPECT_EQ(r.levels[0].view_culled, 1);
  for (const PassRecord& p : ctx.stats().passes)
    EXPECT_EQ(p.label.find("mask"), std::string::npos) << "a mask pass ran: " << p.label;
  SpecularOptions off = o;
  off.enabled = false;
  EXPECT_EQ(ctx.read_color(0).rgba8, render(hw(), t.scene, off));

  // In view, the mirror is masked and drawn as before.
  TestScene visible = mirror_scene();
  SpecularResult seen;
  render(hw(), visible.scene, o, &seen);
  EXPECT_EQ(seen.levels[0].view_culled, 0);
  EXPECT_EQ(seen.images, 1);
}

TEST(Specular, DepthBeyondTheStencilBitsIsRefusedBeforeDrawing) {
  TestScene t = mirror_scene();
  SpecularOptions o;
  o.depth = 4;  // needs 3 bits
  Context ctx(hw(2));
  begin_frame(ctx, t.scene);
  ctx.reset_stats();
  try {
    render_specular(ctx, t.scene, o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stencil"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("reflection.depth=4"), std::string::npos) << e.what();
  }
  EXPECT_EQ(ctx.stats().total.raster_fragments, 0u);
  EXPECT_EQ(specular_stencil_bits(3), 2);
  EXPECT_EQ(specular_stencil_bits(4), 3);
  o.depth = 3;
  Context ok(hw(2));
  begin_frame(ok, t.scene);
  EXPECT_NO_THROW(render_specular(ok, t.scene, o));
}

// A glass face seen from inside the glass (the eye behind its front side): refraction out of
// the glass until the ray to the face's centre passes the critical angle asin(1/1.5), then a
// mirror. The eye sweeps sideways; the mode switches once, where the angle says.
TEST(Specular, CriticalAngleSwitchesToWhollyReflectiveOnceAcrossASweep) {
  TestScene t;
  t.objects.push_back(quad({0, 0, -6}, {0, 0, 1}, {0, 1, 0}, 30, 30, kGreen));  // beyond the face
  t.objects.push_back(quad({0, 0, 6}, {0, 0, -1}, {0, 1, 0}, 30, 30, kRed));    // behind the eye
  // Front side +z: the eye (z > -2 side is the glass) looks out through the face's back.
  t.add_face(SpecularFaceKind::Refractive, quad({0, 0, -2}, {0, 0, -1}, {0, 1, 0}, 1.5f, 1.5f, kGrey), 1.0);
  const double critical = std::asin(1.0 / 1.5);
  int switches = 0;
  bool last = false;
  for (int i = 0; i <= 40; ++i) {
    const float x = 0.1f * static_cast<float>(i);  // the eye at (x, 0, 0), 2 from the plane
    t.finish({x, 0.0f, 0.0f}, {0, 0, -2}, 90.0f);
    SpecularOptions o;
    o.depth = 1;
    o.correction = RefractionCorrection::None;
    SpecularResult r;
    const std::vector<uint8_t> img = render(hw(), t.scene, o, &r);
    const bool reflective = r.wholly_reflective > 0;
    const double angle = std::atan2(static_cast<double>(x), 2.0);
    EXPECT_EQ(reflective, angle > critical) << "x " << x;
    EXPECT_EQ(reflective, face_wholly_reflective(t.scene.faces[0], glm::dvec3(x, 0, 0)));
    // The face's centre shows what lies beyond (green) or, reflected, what lies behind (red).
    const glm::dvec3 c = specular_window(
        SpecularView{t.scene.view, glm::dmat4(t.scene.view), glm::dmat4(t.scene.projection)}, {0, 0, -2}, kW, kH);
    EXPECT_EQ(pixel(img, static_cast<int>(c.x), static_cast<int>(c.y)), pack(reflective ? kRed : kGreen)) << "x " << x;
    if (i > 0 && reflective != last) ++switches;
    last = reflective;
  }
  EXPECT_EQ(switches, 1);
  EXPECT_TRUE(last);
}

TEST(Specular, SameBitsForAnyTileSizeAndThreadCount) {
  TestScene t;
  t.objects.push_back(box({0.8f, 0.0f, 0.0f}, {0.25f, 0.25f, 0.25f}, kRed));
  t.objects.push_back(box({-0.5f, -0.4f, -1.0f}, {0.3f, 0.2f, 0.4f}, kGreen));
  t.add_face(SpecularFaceKind::Mirror, quad({0, 0, -3}, {0, 0, 1}, {0, 1, 0}, 6, 4, kGrey), 0.9);
  t.add_face(SpecularFaceKind::Partial, quad({0, -1, 0}, {0, 1, 0}, {0, 0, -1}, 6, 6, kBlue), 0.4);
  t.add_face(SpecularFaceKind::Refractive, quad({-2, 0, 0}, {1, 0, 0}, {0, 1, 0}, 2, 2, kYellow), 0.8);
  t.finish({0.2f, 0.3f, 2.0f}, {0, 0, -3});
  SpecularOptions o;
  o.depth = 3;
  HardwareConfig a = hw(), b = hw();
  a.tile_size = 16;
  a.threads = 1;
  b.tile_size = 64;
  b.threads = 2;
  EXPECT_EQ(render(a, t.scene, o), render(b, t.scene, o));
}

TEST(Specular, TranslucencyIsSeededAndTouchesOnlyItsFace) {
  TestScene t;
  for (int i = 0; i < 5; ++i)
    t.objects.push_back(box({-1.0f + 0.5f * static_cast<float>(i), 0.0f, -3.0f - static_cast<float>(i)},
                            {0.15f, 0.6f, 0.15f}, i % 2 ? kRed : kYellow));
  t.objects.push_back(quad({0, -1, 0}, {0, 1, 0}, {0, 0, -1}, 8, 8, kGrey));
  t.add_face(SpecularFaceKind::Refractive, quad({0, 0, -1.5f}, {0, 0, 1}, {0, 1, 0}, 1.0f, 0.8f, kWhite), 0.9);
  t.scene.faces[0].shear = 0.05;
  t.scene.faces[0].fog_distance = 3.0;
  t.finish({0.0f, 0.0f, 2.0f}, {0, 0, -3});
  SpecularOptions o;
  o.depth = 1;
  o.translucency_samples = 8;
  SpecularResult r;
  HardwareConfig h = hw();
  const std::vector<uint8_t> a = render(h, t.scene, o, &r);
  EXPECT_EQ(r.translucent_samples, 8);
  EXPECT_EQ(a, render(h, t.scene, o)) << "seeded: the same bits again";
  SpecularOptions other = o;
  other.seed = 2;
  EXPECT_NE(a, render(h, t.scene, other)) << "another seed scatters differently";
  SpecularOptions off = o;
  off.enabled = false;
  const std::vector<uint8_t> plain = render(h, t.scene, off);
  const uint32_t white = pack(kWhite);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (pixel(plain, x, y) != white) {
        ASSERT_EQ(pixel(a, x, y), pixel(plain, x, y)) << x << "," << y;
      }
  HardwareConfig none = hw();
  none.accum_format = AccumFormat::None;
  EXPECT_THROW(render(none, t.scene, o), Error);
}

// A thin wall's own reflection (a second image on the face, kept apart by the accumulation
// buffer and blended back by the return): red seen through the pane, green behind the camera
// seen in it, reflectance 1/4: the pane shows 3/4 red + 1/4 green within 1 LSB, and every pixel
// off the pane keeps its bits.
TEST(Specular, AThinWallReflectsOverItsTransmission) {
  TestScene t;
  t.objects.push_back(quad({0, 0, -4}, {0, 0, 1}, {0, 1, 0}, 20, 20, kRed));
  t.objects.push_back(quad({0, 0, 4}, {0, 0, -1}, {0, 1, 0}, 20, 20, kGreen));
  t.add_face(SpecularFaceKind::Refractive, quad({0, 0, -1.5f}, {0, 0, 1}, {0, 1, 0}, 1.0f, 0.8f, kWhite), 1.0, 1.0);
  t.finish({0.2f, 0.1f, 2.0f}, {0, 0, -3});
  SpecularOptions o;
  o.depth = 1;
  SpecularResult r;
  const HardwareConfig h = hw();
  const std::vector<uint8_t> plain = render(h, t.scene, o);  // reflectance 0: the transmission only
  t.scene.faces[0].reflectance = 0.25;
  const std::vector<uint8_t> a = render(h, t.scene, o, &r);
  EXPECT_EQ(r.reflections, 1);
  EXPECT_EQ(r.levels[0].reflections, 1);
  SpecularOptions off = o;
  off.enabled = false;
  const std::vector<uint8_t> look = render(h, t.scene, off);
  const uint32_t white = pack(kWhite);
  int pane = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      if (pixel(look, x, y) != white) {
        ASSERT_EQ(pixel(a, x, y), pixel(plain, x, y)) << "off the pane at " << x << "," << y;
        continue;
      }
      ++pane;
      ASSERT_EQ(pixel(plain, x, y), pack(kRed));
      const size_t i = 4 * (static_cast<size_t>(y) * kW + static_cast<size_t>(x));
      ASSERT_NEAR(a[i], 0.75 * 255, 1.0) << x << "," << y;
      ASSERT_NEAR(a[i + 1], 0.25 * 255, 1.0) << x << "," << y;
      ASSERT_EQ(a[i + 2], 0) << x << "," << y;
    }
  EXPECT_GT(pane, 2000);
  // specular.fresnel=off, and the caller's accumulated frames owning the buffer: the
  // transmission alone, bit for bit (the latter counted as skipped).
  SpecularOptions no = o;
  no.fresnel = false;
  EXPECT_EQ(render(h, t.scene, no), plain);
  SpecularOptions owned = o;
  owned.accumulation_owned = true;
  EXPECT_EQ(render(h, t.scene, owned, &r), plain);
  EXPECT_EQ(r.reflections_skipped, 1);
  EXPECT_EQ(r.reflections, 0);
  // It needs the accumulation buffer, and says so before drawing.
  HardwareConfig none = h;
  none.accum_format = AccumFormat::None;
  EXPECT_THROW(render(none, t.scene, o), Error);
  EXPECT_EQ(render(none, t.scene, no), plain);
  // The same bits for any tile size and thread count.
  HardwareConfig tiled = h;
  tiled.tile_size = 16;
  tiled.threads = 2;
  EXPECT_EQ(render(tiled, t.scene, o), a);
}

}  // namespace
}  // namespace onyx
