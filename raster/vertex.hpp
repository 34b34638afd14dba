// A vertex after the geometry stage: clip-space position, user clip distances and varyings.
#pragma once

#include <cstdint>

namespace onyx {

constexpr int kMaxVaryings = 16;    // colour(4) texcoord(4) fog(1) ... (see pipeline/geometry.hpp)
constexpr int kMaxUserClipPlanes = 8;

struct ClipVertex {
  float pos[4];                       // clip coordinates x, y, z, w
  float clip[kMaxUserClipPlanes];     // user clip distances; inside iff >= 0
  float var[kMaxVaryings];
};

}  // namespace onyx
