// Front-to-back sorted transparency with the DZ / TZ buffer (section 3.3.2), against the Context
// API only. The opaque image is saved in the accumulation buffer; colour buffer 0 then gathers
// the transparent layers nearest first; at the end the opaque image is blended under them by
// the accumulation buffer's blending return.
//
// The blend equations (derived here; the extracted text lost the symbols). Alpha is opacity a;
// destination alpha A holds the opacity gathered so far (the buffer starts at (0, 0, 0, 0)):
//   colour  C = C + (1 - A) a Cs    cblendfunction(SA x MDA, ONE)  -- the factor of 3.3.1
//   alpha   A = A + (1 - A) a       ablendfunction(MDA, ONE)
// and the final composite, the saved opaque image O returned through the blend unit:
//   C = C + (1 - A) O               blendfunction(MDA, ONE), accbuf(RETURN_BLEND)
// which is the back-to-front result (O under the layers) regrouped.
//
// Each iteration keeps, per pixel, the nearest transparent fragment farther than PREVIOUS and
// nearer than the opaque surface. How the opaque depth gets into the test is the variant:
//  - Dz:      CURRENT is cleared and the opaque objects are redrawn depth-only each iteration;
//  - Tz:      the STATIC third Z buffer holds the opaque depth once and is tested LESS;
//  - DzCopy:  the opaque depth is saved once in a third Z buffer that is never tested and copied
//             into CURRENT each iteration (the per-iteration cost the TZ buffer removes).
// The layer's colour then goes in as in back_to_front's two-pass variant: a depth pass tags the
// stencil with the kept surface's id, a colour pass blends each surface where the stencil holds
// its fresh id. (A one-pass variant through a second image buffer would need the accumulation
// buffer, which here holds the opaque image: not built.) These are the ftb-dz, ftb-tz and
// ftb-copy methods of techniques/transparency.hpp, written in techniques/transparency.cpp
// (equal depths: the rule of transparency.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include "techniques/back_to_front.hpp"

namespace onyx {

enum class FrontToBackVariant : uint8_t { Dz, Tz, DzCopy };
// The demo's --set transparency.zbuffer (the methods ftb-dz, ftb-tz, ftb-copy).
inline constexpr EnumName<FrontToBackVariant> kFrontToBackVariantNames[]{
    {FrontToBackVariant::Tz, "tz"}, {FrontToBackVariant::Dz, "dz"}, {FrontToBackVariant::DzCopy, "dz-copy"}};
constexpr EnumNames<FrontToBackVariant> enum_names(FrontToBackVariant) { return {kFrontToBackVariantNames}; }

struct FrontToBackOptions {
  FrontToBackVariant variant = FrontToBackVariant::Tz;
  int max_iterations = 64;
  bool shrink = true;
};

struct FrontToBackResult {
  int layers = 0;
  std::vector<uint64_t> drawn;  // fragments that passed the depth test, per iteration
};

FrontToBackResult render_front_to_back(Context& ctx, const TransparentScene& scene, const FrontToBackOptions& opt);

}  // namespace onyx
