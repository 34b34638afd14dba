// Back-to-front sorted transparency with the DZ buffer (section 3.3.2), written against the
// Context API only. After the opaque scene, each iteration swaps the PREVIOUS and CURRENT
// designations, clears CURRENT to ZMIN, and keeps, per pixel, the farthest transparent fragment
// that is nearer than PREVIOUS: the next layer from the back. It is blended over the image;
// the loop stops when an iteration draws nothing.
//
// Variants:
//  - two-pass: a depth-only pass tags the stencil with the winning surface's id, then a colour
//    pass (Z off) draws each surface where the stencil holds its id. The stencil is cleared at
//    the start of each iteration: a tag left from an earlier iteration would blend its surface
//    a second time where this iteration drew nothing.
//  - one-pass: the layer is drawn with colour into a second image buffer (overwrite, cleared to
//    alpha 0 each iteration) and blended over the image by the accumulation buffer's blending
//    return (LOAD, then RETURN_BLEND with SA, MSA): alpha 0 where nothing was drawn leaves the
//    image unchanged.
// Alpha is opacity: each layer is blended with blendfunction(BF_SA, BF_MSA).
// Issue 6 adds the shrinking stencil area, front-to-back, TZ and the exact reference.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "pipeline/context.hpp"
#include "techniques/transparency.hpp"

namespace onyx {

struct BackToFrontOptions {
  bool two_pass = true;
  int max_iterations = 64;
};

struct BackToFrontResult {
  int layers = 0;                         // iterations that drew something
  std::vector<uint64_t> drawn;            // fragments that passed the depth test, per iteration
};

// Stencil bits needed to tag n surfaces with the ids 1..n (0 = untagged).
int stencil_bits_for_ids(size_t n);

// Needs 2 Z buffers; the two-pass variant needs stencil bits for the surface ids, the one-pass
// variant 2 colour buffers and an accumulation buffer. Renders into colour buffer 0.
BackToFrontResult render_back_to_front(Context& ctx, const TransparentScene& scene,
                                       const BackToFrontOptions& opt);

}  // namespace onyx
