// The scene conventions the frame (techniques/frame), the reference ray tracer (bench/reference)
// and the studies share, so that they see one scene the same way: the camera a scene is viewed
// through, the lighting unit's material for a glTF material, the background, the constant
// ambient, the clipping surface (chapter 8). Plain functions of the scene: no Context.
#pragma once

#include <string>

#include <glm/glm.hpp>

#include "pipeline/api.hpp"
#include "scenes/scene.hpp"

namespace onyx {

// The clear colour of every scene frame, and the reference's background.
inline constexpr glm::vec4 kBackground{0.05f, 0.05f, 0.06f, 1.0f};

// The constant ambient of indirect=constant (the lighting unit's global ambient, times
// lighting.exposure).
inline constexpr float kConstantAmbient = 0.25f;

// A scene material as the lighting unit's (base colour as ambient and diffuse, F0 and the
// Beckmann-matched shininess, Ward's alpha; the emission only in the ambient pass).
Material material_of(const SceneMaterial& m, bool ambient_pass);

// The light an alphaMode BLEND surface passes (shadows.filtered, docs/shadows.md): alpha is its
// coverage, so 1 - alpha of the light passes untouched and the covered fraction alpha meets the
// pane and is filtered by its base colour (the material's factors, clamped to [0, 1]):
// (1 - alpha) + alpha x base colour, per channel. Over a white ground a pane shows this colour.
glm::dvec3 blend_filter(const SceneMaterial& m);

// The projection and the view (modelview) of a scene's first camera for a width x height image,
// or of framing_camera when it has none, in the float arithmetic the Context's own
// matrix calls use (identity, translate, perspective or ortho), so loading them gives the bits
// the calls would. pixel_jitter: the image moved by that many pixels (antialiasing's camera
// jitter, a translation in NDC before the projection). Throws onyx::Error naming the camera when
// its projection is degenerate.
struct CameraMatrices {
  glm::mat4 projection{1.0f};
  glm::mat4 view{1.0f};
};
CameraMatrices scene_camera(const Scene& scene, int width, int height,
                            const glm::dvec2& pixel_jitter = glm::dvec2(0.0));

// The camera of a scene without one: the bounding sphere of every mesh and line set (world
// space) seen whole, looking at its centre from the front and above (the direction (0, 0.5, 2.5),
// 11 degrees above the horizon, +Y up), a vertical field of view of 45 degrees, at the distance
// where the sphere fits the narrower of the two fields of view (with a 5% margin); znear and zfar
// bracket the sphere. An empty scene is framed at the origin.
SceneCamera framing_camera(const Scene& scene, int width, int height);

// The world bounding box of every mesh and line set; empty scene: min > max.
void scene_bounds(const Scene& scene, glm::vec3& lo, glm::vec3& hi);

// The clipping surface (chapter 8) named by `name` (the clip.surface setting): a mesh's name,
// "none" for none, empty for the mesh the scene marks (nullptr when it marks none). Throws
// onyx::Error listing the meshes for an unknown name.
const SceneMesh* clip_mesh(const Scene& scene, const std::string& name);

}  // namespace onyx
