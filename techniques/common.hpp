// Pieces of state handling every technique here shares, against the Context only.
#pragma once

#include <string>
#include <vector>

#include "pipeline/api.hpp"
#include "techniques/transparency.hpp"

namespace onyx {

// zfunction(buf, NONE) for every configured Z buffer.
void depth_tests_off(Context& ctx);

// The opaque objects with colour into colour buffer 0: Z buffer `zbuffer` cleared to ZMAX,
// tested LESS and written, the other Z buffers not tested, blending off. One Opaque pass.
void draw_opaque_pass(Context& ctx, const TransparentScene& scene, int zbuffer, std::string label);

// The stencil test a method without stencil tags runs under: inside a stencil area
// (TransparencyOptions::stencil_area) EQUAL 0 on the area's bits, nothing written; else off.
void area_stencil(Context& ctx, const TransparencyOptions& opt);

// The first `n` Z buffers a method may take for itself: neither the opaque depth's nor the
// reserved one (TransparencyOptions::opaque_zbuffer, reserved_zbuffer).
std::vector<int> free_zbuffers(const TransparencyOptions& opt, int n);

// The state a technique leaves behind: colour buffer 0 drawn and read, every channel written,
// blending off (ONE, ZERO), Z buffer 0 tested LESS and written, the others not tested.
void restore_ordinary_state(Context& ctx);

}  // namespace onyx
