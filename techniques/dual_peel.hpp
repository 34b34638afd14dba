// Dual depth peeling (Bavoil and Myers 2008) in fixed-function terms, against the Context API
// only: a comparator for the dissertation's DZ/TZ methods (section 3.3.2). Each iteration peels
// the nearest and the farthest remaining transparent layer at once, so k layers take ceil(k/2)
// iterations (plus the one that finds nothing) where front-to-back peeling takes k.
//
// Hardware: RGBA32F colour buffers (depths travel through a colour channel), 3 colour buffers,
// 3 Z buffers, an accumulation buffer, and the extensions depth_color, color_to_depth and
// blend_minmax. The Z format must survive a float channel exactly: fixed16, fixed24 or float32
// (fixed32 does not, Context::copy_color_to_depth; it is refused).
//
// Buffers: colour 0 holds the opaque image and receives the back layers; colour 1 the min-max
// depths; colour 2 the front accumulator F (cleared to 0). Z buffers: OPAQUE (the opaque depth,
// never written by the peel: opaque_zbuffer, or 0 when the method draws the opaque objects),
// NEAR and FAR (the two lowest other indices), the current interval.
//
// Iteration j (PassScope labels "dual peel j min-max", "dual peel j front", "dual peel j back"):
//  (a) min-max, colour 1 cleared to (1, 1, 1, 0), fragment_depth_color on, blend_equation(MIN,
//      MAX) (factors ONE, ONE, ignored): over the transparent fragments strictly inside the
//      previous interval (GREATER NEAR, LESS FAR; in iteration 1 only LESS OPAQUE: no nearer
//      bound, so a fragment at ZMIN is kept) it leaves z_near in R and z_far in A. A pixel
//      with none keeps (1, 0): an empty interval from then on. An occlusion query counts the
//      fragments; none anywhere ends the loop (TransparencyResult::drawn holds these counts).
//  (b) copy_color_to_depth: R into NEAR, A into FAR (exact, see above).
//  (c) front layer into F, fragments EQUAL NEAR (and LEQUAL FAR, which rejects only the empty
//      pixels' near = ZMAX), the front-to-back under-blend of techniques/front_to_back.hpp:
//        F.rgb += (1 - F.a) a C      cblendfunction(SA x MDA, ONE)
//        F.a   += (1 - F.a) a        ablendfunction(MDA, ONE)
//  (d) back layer into colour 0, fragments EQUAL FAR and GREATER NEAR (so a pixel whose
//      interval holds one depth, near == far, is blended once, by (c)), premultiplied over:
//        X.rgb = a C + (1 - a) X.rgb  cblendfunction(SA, MSA)
//        X.a   = a + (1 - a) X.a      ablendfunction(ONE, MSA)
//      The back layers arrive farthest first, so blending them straight over the opaque image
//      O gives X = back layers over O: the "opaque under the back accumulator" composite done
//      as it goes (over is associative), which saves a back accumulator buffer and a
//      full-screen transfer compared with keeping B apart and compositing B over O at the end.
// Final composite ("dual peel front over back"), F over X, through the accumulation buffer:
//   C.rgb = F.rgb + (1 - F.a) X.rgb,  C.a = F.a + (1 - F.a) X.a
//   read_buffer(2), accbuf(LOAD), blendfunction(ONE, MSA), accbuf(RETURN_BLEND) into colour 0.
// This is the exact sorted composite, front layers under-blended and back layers over-blended,
// regrouped: C = F + (1 - F.a) (B + (1 - B.a) O) with X = B + (1 - B.a) O.
//
// Equal depths (the rule of transparency.hpp: both composited, the higher surface index over
// the lower): in (c) the surfaces are drawn from the highest index down (under-blending puts a
// later fragment under an earlier one), in (d) from the lowest up (over-blending puts it over).
// Fragments at one depth are peeled together, in (c) or in (d), never split.
//
// Counts: iterations = iterations run, the empty one included; layers = depth layers peeled,
// one per (c) or (d) pass that composited something: 2 per iteration except possibly the last.
// At max_iterations the loop stops and the layers still inside the interval are not drawn
// (complete = false; true when the last iteration found nothing).
// The state left behind: blending off (ONE, ZERO, ADD), Z buffer 0 tested LESS and written, the
// others NONE, draw and read buffer 0, all colour channels written, depth_color off, clear
// colour 0.
#pragma once

#include "techniques/transparency.hpp"

namespace onyx {

// What it needs of the hardware (render_dual_peel checks it first).
Requirements dual_peel_requirements(const TransparencyOptions& opt);
TransparencyResult render_dual_peel(Context& ctx, const TransparentScene& scene, const TransparencyOptions& opt);

}  // namespace onyx
