// Back-to-front sorted transparency with the DZ buffer (section 3.3.2): the btf2 (two-pass) and
// btf1 (one-pass) methods of techniques/transparency.hpp under their first interface, kept for
// the demo and the tests that predate it. The algorithm is written in techniques/transparency.cpp.
//  - two-pass: a depth-only pass tags the stencil with the kept surface's id, then a colour
//    pass draws each surface where the stencil holds its fresh id (and its depth is CURRENT's).
//  - one-pass: the layer is drawn with colour into a second image buffer (overwrite, cleared to
//    alpha 0 each iteration) and blended over the image by the accumulation buffer's blending
//    return (LOAD, then RETURN_BLEND with SA, MSA): alpha 0 where nothing was drawn leaves the
//    image unchanged.
// Alpha is opacity: each layer is blended with blendfunction(BF_SA, BF_MSA).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "pipeline/api.hpp"
#include "techniques/transparency.hpp"

namespace onyx {

struct BackToFrontOptions {
  bool two_pass = true;
  int max_iterations = 64;
  bool shrink = true;  // the shrinking stencil area (transparency.cpp)
};

struct BackToFrontResult {
  int layers = 0;               // iterations that drew something
  std::vector<uint64_t> drawn;  // fragments that passed the depth test, per iteration
};

// Needs 2 Z buffers and stencil bits for the surface ids (plus 1, plus 1 more with shrink); the
// one-pass variant also 2 colour buffers and an accumulation buffer. Renders into colour buffer 0.
BackToFrontResult render_back_to_front(Context& ctx, const TransparentScene& scene, const BackToFrontOptions& opt);

}  // namespace onyx
