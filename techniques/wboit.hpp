// Weighted blended order-independent transparency (McGuire and Bavoil 2013), approximate, in
// fixed-function terms, against the Context API only: the one-pass comparator of the exact
// sorted methods (section 3.3.2 and dual_peel.hpp).
//
// The original composites C = O R + (1 - R) sum(w_i a_i C_i) / sum(w_i a_i), R = prod(1 - a_i)
// (O the opaque colour, alpha is opacity), with a per-fragment weight w(z, a) computed in a
// fragment shader, two render targets written in one geometry pass, and a full-screen shader
// for the division. The 1996 pipeline has none of the three; here:
//  - The weight is uniform (w = 1): the weighted-average form. No fixed-function unit can
//    scale a fragment's colour and its alpha by the same function of depth: fog is the only
//    depth-dependent multiplier (with fog colour 0, C' = f(z) C), but it leaves alpha alone, so
//    the denominator sum(w a) cannot carry the weight the numerator would (and the technique
//    would take the fog unit away from the scene's own use). McGuire's weight needs a new unit
//    (say, fog applied to alpha too): not built. What uniform weights cost is below.
//  - No second render target: two geometry passes, both LESS against the opaque depth, no
//    depth writes:
//      "wboit accumulate" into colour 1, cleared to 0:  rgb += a C   cblendfunction(SA, ONE)
//                                                       a   += a     ablendfunction(ONE, ONE)
//      "wboit revealage" into colour 2, cleared to 1, alpha written only:
//                                                       a   *= 1 - a ablendfunction(ZERO, MSA)
//    (The five numbers sum(a C), sum(a) and R need two four-channel buffers whatever the
//    arrangement; moving R into colour 1's alpha and sum(a) into colour 2 costs the same.)
//  - No full-screen shader: the resolve runs on the host, standing for the original's
//    full-screen shader step: read_color of colours 0, 1 and 2, then per pixel
//      C.rgb = O.rgb R + (1 - R) sum(a C) / sum(a),   C.a = O.a R + (1 - R)
//    (sum(a) = 0: C = O), and draw_pixels of the result into colour 0. Its cost is visible as
//    three readbacks (sync points in the trace) and one draw_pixels (counted).
// Needs RGBA32F colour buffers (sum(a) exceeds 1) and 3 colour buffers; no stencil, no
// accumulation buffer, one Z buffer.
//
// Accuracy (measured in tests/wboit_test.cpp). At a pixel with transparent layers i = 1..n,
// nearest first, and T_i = prod_{j<i} (1 - a_j), the exact composite is
//   O R + (1 - R) sum v_i C_i,  v_i = a_i T_i / (1 - R),
// and this method gives O R + (1 - R) sum u_i C_i with u_i = a_i / sum(a). Both weight sets sum
// to 1, so per channel
//   |error| = (1 - R) |sum (u_i - v_i) C_i| <= (1 - R) TV(u, v) (max_i C_i - min_i C_i),
//   TV(u, v) = (1/2) sum |u_i - v_i|,
// with equality for two layers. The term O R is exact, so the error is 0 for one layer and for
// layers of one colour; it vanishes as the opacities go to 0 and grows with opacity and colour
// contrast. Two layers of opacity a: |error| = (a^2 / 2) |C_1 - C_2| (1/8 of the contrast at
// a = 1/2), the same for either order: uniform weights cannot tell the nearer layer, which is
// what McGuire's depth weight approximates.
//
// Counts: iterations = 1, layers = 1 if any transparent fragment passed, drawn = {that count},
// complete = true (every fragment is in the sums; the approximation is in the weights).
// The state left behind is the ordinary one (dual_peel.hpp).
#pragma once

#include "techniques/transparency.hpp"

namespace onyx {

// What it needs of the hardware (render_wboit checks it first).
Requirements wboit_requirements(const TransparencyOptions& opt);
TransparencyResult render_wboit(Context& ctx, const TransparentScene& scene, const TransparencyOptions& opt);

}  // namespace onyx
