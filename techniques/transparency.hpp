// Sorted transparency behind one interface (section 3.3 and the comparators of later practice):
// the dissertation's DZ/TZ methods, dual depth peeling, weighted blended OIT and the exact
// CPU reference, all written against the Context API only.
//
// The scene: an opaque part and transparent surfaces, each drawn by a callback that issues its
// draws with whatever shading state it needs but leaves the depth, stencil, blend and colour
// mask state to the technique. Alpha is opacity.
//
// Fragments of equal depth (the rule every method here keeps, the reference included): two
// transparent fragments of different surfaces at one pixel and one depth are both composited,
// the surface with the higher index over the one with the lower index (as if drawn in surface
// order with blending). A transparent fragment at exactly the opaque depth is hidden (strict
// LESS against the opaque surface, as a Z buffer with LESS would do).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "pipeline/api.hpp"

namespace onyx {

struct TransparentScene {
  // Draws the opaque objects with colour; the technique has set the depth test and write.
  // May be empty (no opaque objects). With TransparencyOptions::opaque_zbuffer >= 0 it is
  // called only by methods that redraw the opaque depth (ftb-dz), colour writes off.
  std::function<void(Context&)> draw_opaque;
  std::vector<std::function<void(Context&)>> surfaces;  // one transparent surface each
};

enum class TransparencyMethod : uint8_t {
  Btf2,       // back to front, DZ buffer, two passes per iteration (stencil-tagged colour)
  Btf1,       // back to front, DZ buffer, one pass (second image buffer + blending return)
  FtbDz,      // front to back, DZ buffer, opaque depth redrawn each iteration
  FtbTz,      // front to back, TZ buffer (STATIC holds the opaque depth)
  FtbCopy,    // front to back, DZ buffer plus a depth copy per iteration
  DualPeel,   // dual depth peeling (min-max), later practice
  Wboit,      // weighted blended order-independent transparency, one pass, approximate
  Reference,  // every fragment captured, sorted and composited on the CPU
};

// --set transparency.method, the stats JSON, the study's tables.
inline constexpr EnumName<TransparencyMethod> kTransparencyMethodNames[]{
    {TransparencyMethod::Btf2, "btf2"},        {TransparencyMethod::Btf1, "btf1"},
    {TransparencyMethod::FtbDz, "ftb-dz"},     {TransparencyMethod::FtbTz, "ftb-tz"},
    {TransparencyMethod::FtbCopy, "ftb-copy"}, {TransparencyMethod::DualPeel, "dual-peel"},
    {TransparencyMethod::Wboit, "wboit"},      {TransparencyMethod::Reference, "reference"},
};
constexpr EnumNames<TransparencyMethod> enum_names(TransparencyMethod) { return {kTransparencyMethodNames}; }
bool is_exact(TransparencyMethod m);  // every method but wboit
// Stencil bits needed to tag n surfaces with the ids 1..n (0 = untagged).
int stencil_bits_for_ids(size_t n);

struct TransparencyOptions {
  TransparencyMethod method = TransparencyMethod::Btf2;
  int max_iterations = 64;
  // The shrinking stencil area of section 3.3.2 (DZ methods): a pixel where an iteration drew
  // nothing is closed for every later iteration.
  bool shrink = true;
  // >= 0: the opaque image is already in colour buffer 0 and its depth in this Z buffer
  // (e.g. a clip rendering, chapter 8); the method starts from it instead of drawing the
  // opaque objects. -1: the method draws scene.draw_opaque itself.
  int opaque_zbuffer = -1;
  // >= 0: a Z buffer the method leaves alone (a clip surface's CLIPBUF, which draw_opaque tests
  // when ftb-dz redraws the clip rendering). DZ methods only.
  int reserved_zbuffer = -1;
  // Inside a stencil-counted area (a specular image's level, section 5.2), the opaque image
  // given: every method touches only fragments where the bits of `stencil_area` read 0 (the
  // area's mark, never written); the DZ methods keep their tags from bit `stencil_shift` up,
  // below the mark, and leave them 0 at the end. 0: the whole screen.
  int stencil_shift = 0;
  uint32_t stencil_area = 0;
};

struct TransparencyResult {
  TransparencyMethod method = TransparencyMethod::Btf2;
  int iterations = 0;           // iterations run, the last (empty) one included
  int layers = 0;               // iterations that drew something
  bool complete = false;        // the last iteration drew nothing (not stopped by max_iterations)
  std::vector<uint64_t> drawn;  // fragments that passed the depth test, per iteration
};

// What the method of `opt` needs of the hardware to composite `surfaces` surfaces (the check
// render_transparency makes, for choosing a configuration before a Context exists). Throws
// onyx::Error for options no configuration satisfies.
Requirements transparency_requirements(const TransparencyOptions& opt, size_t surfaces);
// The method's name in requirement messages ("back-to-front transparency (btf2: ...)").
const char* technique_name(TransparencyMethod m);

// Renders into colour buffer 0. Checks the hardware (Context::require) before drawing anything.
TransparencyResult render_transparency(Context& ctx, const TransparentScene& scene, const TransparencyOptions& opt);

}  // namespace onyx
