// A vertex after the geometry stage: clip-space position, user clip distances and varyings.
#pragma once

#include <cstdint>

#include "framebuffer/config.hpp"

namespace onyx {

// Varying slots. A draw carries the prefix it needs (ClipSetup::nvar).
constexpr int kVarColor = 0;       // r g b a (the front colour under two-sided lighting)
constexpr int kVarTexCoord = 4;    // s t r q (projective: divided by q per fragment)
constexpr int kVarFog = 8;         // eye distance, for fog
constexpr int kVarBackColor = 9;   // r g b a, two-sided lighting
constexpr int kVarEyePos = 13;     // per-pixel lighting: eye-space position
constexpr int kVarEyeNormal = 16;  // and normal
constexpr int kMaxVaryings = 19;
constexpr int kMaxUserClipPlanes = HardwareConfig::kMaxClipPlanes;

struct ClipVertex {
  float pos[4];                    // clip coordinates x, y, z, w
  float clip[kMaxUserClipPlanes];  // user clip distances; inside iff >= 0
  float var[kMaxVaryings];
};

}  // namespace onyx
