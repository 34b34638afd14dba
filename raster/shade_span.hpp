// The shading of one span after the depth and stencil stage: the fragment colour (given, flat or
// Gouraud), the texture environment, fog and the clamp to [0, 1] (rasterize.hpp's order), as
// one SIMD kernel (shade_span, Highway with runtime dispatch, raster/shade_simd.cpp) and its
// scalar reference (shade_span_reference), which the kernel equals bit for bit on every target:
// lane by lane the same float and double operations in the same order, no fused multiply-add
// (tests/simd_test.cpp forces every target and compares). The texture unit's integer and
// double index arithmetic is exact, so the kernel may compute it in doubles: every value is an
// integer below 2^53 (texture.hpp's range rule), and the one division, i / W for REPEAT's
// i mod W with |i| < 2^38 and W <= 2^14, cannot round across an integer.
#pragma once

#include <array>
#include <cstdint>

#include "framebuffer/fragment_ops.hpp"
#include "raster/fog.hpp"
#include "raster/texture.hpp"

namespace onyx {

enum class ColorSource : uint8_t {
  Given,    // rgba holds the fragment colours already (per-pixel lighting)
  Flat,     // ShadeSpanState::flat for every fragment (flat shading, or no colour varyings)
  Gouraud,  // clamp(colour plane / (1/w plane), 0, 1), perspective-correct
};

struct ShadeSpanState {
  // The triangle's planes (setup.hpp): 1/w, then each varying over w, {a, d/dx, d/dy} about the
  // reference point (ax, ay); dy below is the row's offset from ay.
  const float* planes = nullptr;
  float ax = 0.0f;
  ColorSource source = ColorSource::Given;
  std::array<float, 4> flat{1.0f, 1.0f, 1.0f, 1.0f};  // ColorSource::Flat, already clamped
  // The texture stage (varyings kVarTexCoord..+3), or none. An image that fails validate
  // samples as opaque white, as sample() does.
  const Texture* texture = nullptr;
  TextureState tex;
  const FogState* fog = nullptr;  // the fog stage (varying kVarFog), or none
};

// Slots a caller's rgba must hold beyond the span's n: the kernel computes and stores whole
// vectors (every slot up to n rounded up to the vector length, alive or not; the values of dead
// slots and of slots past n are meaningless).
constexpr int kShadeSpanPad = 16;

// rgba[4 i .. 4 i + 3] for the pixels x0 + i of the row, i < n: the source colour (Given: the
// colour already there), then texture, then fog, then the clamp.
void shade_span(const ShadeSpanState& st, float dy, int x0, int n, float* rgba);

// The same colours as RGBA8 (formats.hpp unorm8 of each channel, packed as the colour buffer
// holds them), for a source other than Given; out must hold n + kShadeSpanPad slots.
void shade_span8(const ShadeSpanState& st, float dy, int x0, int n, uint32_t* out);

// The same for the alive fragments of `span` only, one fragment at a time through texture.hpp's
// sample and apply_env and fog.hpp's fog_factor and apply_fog (the readable form).
void shade_span_reference(const ShadeSpanState& st, float dy, const FragmentSpan& span, float* rgba);

}  // namespace onyx
