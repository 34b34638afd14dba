#include "tools/view/navigation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace onyx::view {
namespace {

constexpr double kPi = 3.14159265358979323846;
double radians(double d) { return d * kPi / 180.0; }

// (yaw, pitch) of a direction: yaw about +Y from -Z, pitch above the horizon.
void angles_of(const glm::dvec3& d, double& yaw, double& pitch) {
  const double len = glm::length(d);
  yaw = std::atan2(d.x, -d.z);
  pitch = std::asin(std::clamp(d.y / len, -1.0, 1.0));
}

glm::dvec3 direction(double yaw, double pitch) {
  return {std::sin(yaw) * std::cos(pitch), std::sin(pitch), -std::cos(yaw) * std::cos(pitch)};
}

double clamp_pitch(double p) {
  const double m = radians(Navigator::kMaxPitchDegrees);
  return std::clamp(p, -m, m);
}

}  // namespace

void Navigator::reset(const glm::dvec3& eye, const glm::dvec3& target, double scale) {
  eye_ = eye;
  target_ = glm::length(target - eye) > 1e-12 ? target : eye + glm::dvec3(0.0, 0.0, -1.0);
  scale_ = scale > 0.0 && std::isfinite(scale) ? scale : 1.0;
}

void Navigator::orbit(double dx, double dy) {
  const glm::dvec3 arm = eye_ - target_;
  const double dist = glm::length(arm);
  double yaw = 0.0, pitch = 0.0;
  angles_of(arm, yaw, pitch);
  yaw -= radians(dx * kOrbitDegreesPerPixel);
  pitch = clamp_pitch(pitch + radians(dy * kOrbitDegreesPerPixel));
  eye_ = target_ + dist * direction(yaw, pitch);
}

void Navigator::look(double dx, double dy) {
  const glm::dvec3 view = target_ - eye_;
  const double dist = glm::length(view);
  double yaw = 0.0, pitch = 0.0;
  angles_of(view, yaw, pitch);
  yaw += radians(dx * kOrbitDegreesPerPixel);
  pitch = clamp_pitch(pitch - radians(dy * kOrbitDegreesPerPixel));
  target_ = eye_ + dist * direction(yaw, pitch);
}

void Navigator::basis(glm::dvec3& forward, glm::dvec3& right, glm::dvec3& up) const {
  forward = glm::normalize(target_ - eye_);
  right = glm::cross(forward, glm::dvec3(0.0, 1.0, 0.0));
  right = glm::length(right) < 1e-9 ? glm::dvec3(1.0, 0.0, 0.0) : glm::normalize(right);
  up = glm::cross(right, forward);
}

glm::dvec3 Navigator::view_plane_offset(double dx, double dy, double distance, double fov_degrees,
                                        int image_height) const {
  glm::dvec3 f, right, up;
  basis(f, right, up);
  const double per_pixel = 2.0 * distance * std::tan(radians(fov_degrees) / 2.0) / std::max(image_height, 1);
  return (dx * right - dy * up) * per_pixel;
}

void Navigator::pan(double dx, double dy, double fov_degrees, int image_height) {
  // The image follows the cursor: the camera moves the other way.
  const glm::dvec3 move = -view_plane_offset(dx, dy, glm::length(target_ - eye_), fov_degrees, image_height);
  eye_ += move;
  target_ += move;
}

void Navigator::walk(double forward, double right_steps, double up_steps) {
  glm::dvec3 f, right, up;
  basis(f, right, up);
  const double step = kWalkStep * scale_;
  const glm::dvec3 move = step * (forward * f + right_steps * right + up_steps * glm::dvec3(0.0, 1.0, 0.0));
  eye_ += move;
  target_ += move;
}

void Navigator::zoom(double clicks) {
  const glm::dvec3 arm = eye_ - target_;
  const double dist = glm::length(arm) * std::pow(0.9, clicks);
  eye_ = target_ + std::max(dist, 1e-6 * scale_) * glm::normalize(arm);
}

std::string point_text(const glm::dvec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g", p.x, p.y, p.z);
  return buf;
}

}  // namespace onyx::view
