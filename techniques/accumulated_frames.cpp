#include "techniques/accumulated_frames.hpp"

#include <cmath>
#include <numeric>
#include <string>

#include "pipeline/api.hpp"

namespace onyx {

int jitter_frame_count(const JitterOptions& opt) {
  if (opt.light_samples < 1 || opt.pixel_samples < 1)
    throw Error("jittered frames: light_samples " + std::to_string(opt.light_samples) + " and pixel_samples " +
                std::to_string(opt.pixel_samples) + " must be at least 1");
  const long long n = std::lcm(static_cast<long long>(opt.light_samples), static_cast<long long>(opt.pixel_samples));
  if (n > kMaxJitterFrames)
    throw Error("jittered frames: " + std::to_string(opt.light_samples) + " light samples and " +
                std::to_string(opt.pixel_samples) + " pixel samples need lcm = " + std::to_string(n) +
                " frames, more than " + std::to_string(kMaxJitterFrames) + ": choose counts with a common factor");
  return static_cast<int>(n);
}

void render_jittered(Context& ctx, const JitterOptions& opt,
                     const std::function<void(Context&, const JitterFrame&)>& draw) {
  const int n = jitter_frame_count(opt);
  if (n == 1) {
    draw(ctx, JitterFrame{});
    return;
  }
  Requirements req;
  req.accumulation = true;
  ctx.require(req, "jittered frames (soft shadows, antialiasing)");
  const std::vector<glm::dvec2> light = sample_pattern(opt.light_pattern, opt.light_samples, opt.seed);
  // Another stream for the camera, so that the two patterns are not the same points.
  const std::vector<glm::dvec2> pixel =
      sample_pattern(opt.pixel_pattern, opt.pixel_samples, opt.seed + 0x9E3779B97F4A7C15ull);
  for (int s = 0; s < n; ++s) {
    JitterFrame f;
    f.index = s;
    f.count = n;
    if (opt.light_samples > 1) f.light = square_to_disc(light[static_cast<size_t>(s % opt.light_samples)]);
    if (opt.pixel_samples > 1) f.pixel = pixel[static_cast<size_t>(s % opt.pixel_samples)];
    draw(ctx, f);
    PassScope pass(ctx, PassKind::Accumulation, "accumulate frame " + std::to_string(s));
    ctx.accumulate(s == 0 ? AccumOp::Load : AccumOp::Accumulate, 1.0f / static_cast<float>(n));
  }
  PassScope pass(ctx, PassKind::Accumulation, "return frames");
  ctx.accumulate(AccumOp::Return, 1.0f);
}

glm::dvec3 disc_offset(const glm::dvec3& axis, double radius, const glm::dvec2& d) {
  const double len = glm::length(axis);
  const glm::dvec3 a = len > 0.0 ? axis / len : glm::dvec3(0, -1, 0);
  const glm::dvec3 ref = std::abs(a.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 t = glm::normalize(glm::cross(a, ref));
  const glm::dvec3 b = glm::cross(a, t);
  return radius * (d.x * t + d.y * b);
}

}  // namespace onyx
