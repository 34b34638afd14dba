// Whole frames jittered and accumulated (section 6.1.2, "Soft Shadows"): "whereas antialiasing is
// performed by jittering the camera position in a stochastic manner soft shadows are created by
// jittering the light source", each frame drawn whole and blended in the accumulation buffer.
// Against the Context API only.
#pragma once

#include <functional>
#include <vector>

#include <glm/glm.hpp>

#include "pipeline/api.hpp"
#include "techniques/sample_pattern.hpp"

namespace onyx {

struct JitterOptions {
  int light_samples = 1;  // soft shadows: points on the light's disc
  SamplePattern light_pattern = SamplePattern::Stratified;
  int pixel_samples = 1;  // antialiasing: sub-pixel camera offsets
  SamplePattern pixel_pattern = SamplePattern::Stratified;
  uint64_t seed = 1;
};

// One frame of the accumulation: frame s of lcm(light_samples, pixel_samples) uses light sample
// s mod light_samples and pixel sample s mod pixel_samples (every sample of each pattern equally
// often).
struct JitterFrame {
  int index = 0;
  int count = 1;
  glm::dvec2 light{0.0};  // on the unit disc (Shirley-Chiu's map of the pattern's square)
  glm::dvec2 pixel{0.0};  // in pixels, in [-0.5, 0.5)^2
};

inline constexpr int kMaxJitterFrames = 4096;
int jitter_frame_count(const JitterOptions& opt);  // lcm; throws onyx::Error above kMaxJitterFrames

// Draws every frame (draw(ctx, frame) renders a whole image into the read buffer), accumulated at
// 1 / count: LOAD for the first, ACCUMULATE for the rest, RETURN at the end. A single frame is
// drawn without the accumulation buffer. Throws onyx::Error (before drawing) when more than one
// frame is needed and there is no accumulation buffer.
void render_jittered(Context& ctx, const JitterOptions& opt,
                     const std::function<void(Context&, const JitterFrame&)>& draw);

// A point on the unit disc to a world offset on the disc of `radius` perpendicular to `axis`
// (a light's disc facing the scene).
glm::dvec3 disc_offset(const glm::dvec3& axis, double radius, const glm::dvec2& unit_disc);

}  // namespace onyx
