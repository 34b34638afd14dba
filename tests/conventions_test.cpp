// The scene conventions (scenes/conventions.hpp): the camera computed without a Context equals,
// bit for bit, what the Context's own matrix calls make of the same camera (the route the frame
// took before the conventions had a home), for every bundled scene, with and without the
// antialiasing jitter, and for a scene without a camera; a degenerate camera is refused by name.
#include <gtest/gtest.h>

#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include "pipeline/api.hpp"
#include "scenes/bundled.hpp"
#include "scenes/conventions.hpp"
#include "scenes/gltf_loader.hpp"

namespace onyx {
namespace {

constexpr float kPi = 3.14159265358979f;

// The camera through Context calls: load_identity, translate, perspective/ortho, load_matrix.
void camera_by_calls(Context& ctx, const Scene& scene, const glm::dvec2& jitter) {
  const HardwareConfig& hw = ctx.config();
  const float aspect = static_cast<float>(hw.width) / static_cast<float>(hw.height);
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  if (jitter != glm::dvec2(0.0))
    ctx.translate(
        {static_cast<float>(2.0 * jitter.x / hw.width), static_cast<float>(2.0 * jitter.y / hw.height), 0.0f});
  glm::mat4 view(1.0f);
  // A scene without a camera is seen through framing_camera (its own test below).
  const SceneCamera c = scene.cameras.empty() ? framing_camera(scene, hw.width, hw.height) : scene.cameras.front();
  if (c.perspective) {
    const float zfar = c.zfar > c.znear ? c.zfar : c.znear * 1.0e4f;
    ctx.perspective(c.yfov * 180.0f / kPi, aspect, c.znear, zfar);
  } else {
    ctx.ortho(-c.xmag, c.xmag, -c.ymag, c.ymag, c.znear, c.zfar);
  }
  view = glm::inverse(c.world);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_matrix(view);
}

bool same_bits(const glm::mat4& a, const glm::mat4& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same_camera(const Scene& scene, int w, int h, const glm::dvec2& jitter, const std::string& what) {
  HardwareConfig hw;
  hw.width = w;
  hw.height = h;
  hw.threads = 1;
  Context ctx(hw);
  camera_by_calls(ctx, scene, jitter);
  const CameraMatrices m = scene_camera(scene, w, h, jitter);
  EXPECT_TRUE(same_bits(m.projection, ctx.matrix(MatrixMode::Projection))) << what << ": projection";
  EXPECT_TRUE(same_bits(m.view, ctx.matrix(MatrixMode::ModelView))) << what << ": view";
}

TEST(Conventions, SceneCameraEqualsTheContextsMatrixCalls) {
  const std::vector<std::string> names = bundled_scene_names();
  ASSERT_EQ(names.size(), 7u);
  for (const std::string& n : names) {
    const Scene s = load_gltf(resolve_scene(n));
    expect_same_camera(s, 512, 512, glm::dvec2(0.0), n);
    expect_same_camera(s, 320, 200, glm::dvec2(0.3125, -0.4375), n + " jittered");
  }
}

TEST(Conventions, SceneWithoutCameraEqualsTheContextsMatrixCalls) {
  Scene s = load_gltf(resolve_scene("mirrors"));
  s.cameras.clear();
  expect_same_camera(s, 256, 128, glm::dvec2(0.0), "no camera");
}

TEST(Conventions, DegenerateCameraIsRefusedByName) {
  Scene s = load_gltf(resolve_scene("shadows"));
  ASSERT_FALSE(s.cameras.empty());
  s.cameras.front().name = "Lens";
  s.cameras.front().znear = 0.0f;
  try {
    scene_camera(s, 64, 64);
    FAIL() << "a zero znear was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("camera 'Lens'"), std::string::npos) << e.what();
  }
}

TEST(Conventions, ClipMeshByName) {
  const Scene s = load_gltf(resolve_scene("clip-probe"));
  const SceneMesh* marked = clip_mesh(s, "");
  ASSERT_NE(marked, nullptr);
  EXPECT_TRUE(marked->clip_surface);
  EXPECT_EQ(clip_mesh(s, "none"), nullptr);
  EXPECT_EQ(clip_mesh(s, marked->name), marked);
  EXPECT_THROW(clip_mesh(s, "no such mesh"), Error);
}

// framing_camera sees a scene without a camera whole: every vertex of every mesh projects inside
// the image, for wide, square and tall images, and the nearest of them is not far from an edge
// (the scene fills the view rather than sitting small in its middle).
TEST(Conventions, FramingSeesEveryVertexAndFillsTheView) {
  Scene s = load_gltf(resolve_scene("mirrors"));
  s.cameras.clear();
  for (SceneMesh& m : s.meshes) set_world(m, glm::translate(glm::mat4(1.0f), glm::vec3(40.0f, -3.0f, 7.0f)) * m.world);
  for (const auto& [w, h] : {std::pair{640, 360}, std::pair{400, 400}, std::pair{300, 600}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    const CameraMatrices cm = scene_camera(s, w, h);
    double extent = 0.0;  // the largest |x| or |y| in NDC
    for (const SceneMesh& m : s.meshes)
      for (const glm::vec3& p : m.positions) {
        const glm::vec4 c = cm.projection * cm.view * m.world * glm::vec4(p, 1.0f);
        ASSERT_GT(c.w, 0.0f);
        const glm::vec3 n = glm::vec3(c) / c.w;
        EXPECT_LE(std::abs(n.x), 1.0f);
        EXPECT_LE(std::abs(n.y), 1.0f);
        EXPECT_GT(n.z, -1.0f);
        EXPECT_LT(n.z, 1.0f);
        extent = std::max({extent, double(std::abs(n.x)), double(std::abs(n.y))});
      }
    EXPECT_GT(extent, 0.4) << "the scene is framed too small";
  }
}

}  // namespace
}  // namespace onyx
