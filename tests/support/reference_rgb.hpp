// The reference ray tracer's picture of a scene as RGB clamped to [0, 1], pixel by pixel in the
// reference image's order (tests comparing the multipass frame with it).
#pragma once

#include <algorithm>
#include <vector>

#include <glm/glm.hpp>

#include "bench/reference/reference.hpp"

namespace onyx::test {

inline std::vector<glm::vec3> reference_rgb(const Scene& scene, const RenderSettings& s, int width, int height,
                                            int spp) {
  ReferenceOptions o;
  o.width = width;
  o.height = height;
  o.spp = spp;
  o.threads = 1;
  const ReferenceResult r = render_reference(scene, s, o);
  std::vector<glm::vec3> out;
  for (size_t i = 0; i < static_cast<size_t>(width) * static_cast<size_t>(height); ++i) {
    const float* p = &r.image.rgba32f[4 * i];
    out.emplace_back(std::clamp(p[0], 0.0f, 1.0f), std::clamp(p[1], 0.0f, 1.0f), std::clamp(p[2], 0.0f, 1.0f));
  }
  return out;
}

}  // namespace onyx::test
