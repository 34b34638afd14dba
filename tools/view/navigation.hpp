// onyx view's camera: orbit about a target and walk through the scene, +Y up (the camera.*
// settings' convention: techniques/frame/scene_render.cpp's chosen_camera). The state is an eye
// and a target; the frame sees it as camera.position and camera.target, written as text once
// (settings_text), so the window and `onyx render` with those --set values draw one image.
#pragma once

#include <string>

#include <glm/glm.hpp>

namespace onyx::view {

class Navigator {
 public:
  // Starts at eye looking at target; `scale` is the scene's size (its bounds' radius): a walking
  // step and a pan are fractions of it.
  void reset(const glm::dvec3& eye, const glm::dvec3& target, double scale);

  // Left drag: the eye turns about the target, kOrbitDegreesPerPixel per pixel (yaw about +Y,
  // pitch kept within kMaxPitchDegrees of the horizon).
  void orbit(double dx_pixels, double dy_pixels);
  // Right drag: the view turns about the eye (the target moves).
  void look(double dx_pixels, double dy_pixels);
  // Middle drag: eye and target move in the view plane, image_height pixels = the view's height
  // at the target's distance.
  void pan(double dx_pixels, double dy_pixels, double fov_degrees, int image_height);
  // WASD and Q/E: forward/back, left/right and down/up by steps of kWalkStep x scale.
  void walk(double forward, double right, double up);
  // The wheel: the eye moves towards the target, 0.9^clicks of the distance.
  void zoom(double clicks);

  // The world vector that moves a point `distance` ahead of the eye by (dx, dy) pixels (dy down)
  // in an image of image_height pixels and vertical field of view fov_degrees: in the view plane.
  glm::dvec3 view_plane_offset(double dx, double dy, double distance, double fov_degrees, int image_height) const;

  const glm::dvec3& eye() const { return eye_; }
  const glm::dvec3& target() const { return target_; }
  double scale() const { return scale_; }

  static constexpr double kOrbitDegreesPerPixel = 0.3;
  static constexpr double kMaxPitchDegrees = 89.0;
  static constexpr double kWalkStep = 0.05;

 private:
  // The view's unit vectors: forward, right (horizontal) and up (+Y looking down -Z).
  void basis(glm::dvec3& forward, glm::dvec3& right, glm::dvec3& up) const;

  glm::dvec3 eye_{0.0, 0.0, 1.0}, target_{0.0};
  double scale_ = 1.0;
};

// A point as the viewer writes it into camera.position and camera.target: "x,y,z" with 9
// significant digits (what `onyx render --set` reads back to the same double).
std::string point_text(const glm::dvec3& p);

}  // namespace onyx::view
