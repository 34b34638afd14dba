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

// The constant ambient of indirect=constant: the lighting unit's global ambient, a display level
// (a quarter of the base colour) that lighting.exposure does not scale. It stands for the light a
// scene interreflects, which a file lit in candela does not state; the exposure brings the lights
// to the display's range, and the ambient is that range's quarter whatever the lights' units.
inline constexpr float kConstantAmbient = 0.25f;

// glTF's photometric light units (KHR_lights_punctual) in the lighting unit's terms. A diffuse
// surface of albedo rho at distance d from a point or spot light of I candela, lit at the angle
// theta, has the luminance rho / pi x I cos(theta) / d^2 cd/m^2 (a Lambertian surface's radiance
// is its exitance rho E over pi; E = I cos(theta) / d^2 lux); under a directional light of E lux,
// rho / pi x E cos(theta). The image shows exposure x luminance. The lighting unit's diffuse term
// is rho x colour x cos(theta) x attenuation, GL's attenuation 1 / (kc + kl d + kq d^2), so a
// positional light of intensity exposure x I / pi with kc = kl = 0 and kq = 1 / (that intensity),
// and a directional light of colour exposure x E / pi, give exactly exposure x luminance
// (expose_scene scales the intensities, light_source_of maps them). Emission (emissiveFactor) is
// taken as a luminance in the same units: shown as exposure x emission. The mapping is exact and
// costs nothing per fragment: one factor on each light, once per frame.
inline constexpr double kLuminancePerRadiance = 0.31830988618379067;  // 1 / pi

// The scene's lights and emission at `exposure` (the photometric mapping above): every light's
// intensity times exposure / pi, every material's emission times exposure.
void expose_scene(Scene& scene, float exposure);

// A scene light (its intensity as expose_scene leaves it) as the lighting unit's light source, in
// world space: a point or spot light as GL's I / d^2 (kc = kl = 0, kq = 1 / I), a spot's outer
// cone as GL's cutoff and the ratio of the cones as the exponent 8 (1 - inner / outer); a
// directional light of colour min(E, 4) x colour (4: the lighting unit's largest light colour).
// The frame (set_lights), the reference tracer and the exposure meter use it.
LightSource light_source_of(const SceneLight& l);

// A scene material as the lighting unit's (base colour as ambient and diffuse, F0 and the
// Beckmann-matched shininess, Ward's alpha; the emission only in the ambient pass).
Material material_of(const SceneMaterial& m, bool ambient_pass);

// The light an alphaMode BLEND surface passes (shadows.filtered, docs/shadows.md): alpha is its
// coverage, so 1 - alpha of the light passes untouched and the covered fraction alpha meets the
// pane and is filtered by its base colour (the material's factors, clamped to [0, 1]):
// (1 - alpha) + alpha x base colour, per channel. Over a white ground a pane shows this colour.
glm::dvec3 blend_filter(const SceneMaterial& m);
// The same texel by texel for a textured BLEND material: alpha = the alpha factor x the texel's
// alpha, base colour = the factor x the texel's colour (factors clamped to [0, 1]); each channel of
// (1 - alpha) + alpha x base colour rounded to the nearest of 0..255, alpha 255. The frame's light
// volume projects it from the light and the reference samples it where a shadow ray meets the
// pane, so both filter by the same texels.
Texture blend_filter_texture(const SceneMaterial& m, const Texture& base);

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

// The image size for a scene's camera (camera_index: the camera.index setting). When that camera
// is perspective with an aspectRatio, the size follows it: the width given (or the default's)
// kept and the height width / aspectRatio (rounded, at least 1), or, with only the height given,
// the width height x aspectRatio; with both given, or no aspect ratio (orthographic, the framing
// camera, the field left out), the size as given. A given size whose shape is not the camera's
// keeps the camera's vertical field of view (the horizontal one follows the image) and `note`
// says so in one line. Sizes stay within HardwareConfig::kMaxDimension.
struct ImageSize {
  int width = 0, height = 0;
  std::string note;  // empty: the size follows the camera, or the camera gives no ratio
};
ImageSize camera_image_size(const Scene& scene, int camera_index, int width, int height, bool width_given,
                            bool height_given);

// The world bounding box of every mesh and line set; empty scene: min > max.
void scene_bounds(const Scene& scene, glm::vec3& lo, glm::vec3& hi);

// The clipping surface (chapter 8) named by `name` (the clip.surface setting): a mesh's name,
// "none" for none, empty for the mesh the scene marks (nullptr when it marks none). Throws
// onyx::Error listing the meshes for an unknown name.
const SceneMesh* clip_mesh(const Scene& scene, const std::string& name);

}  // namespace onyx
