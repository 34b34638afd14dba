// A technique written outside onyx, against the Context API alone: front-to-back depth peeling
// of up to k transparent layers (section 3.3's layers, found one per iteration), with the Z
// buffers the hardware has. Three or more: the TZ buffer's roles, the opaque depth kept STATIC in
// Z buffer 2 and tested by every pass; two (the DZ buffer): the opaque depth drawn again into the
// current layer's buffer at each iteration. Each layer is gathered under the ones before it
// (colour SRC_ALPHA x (1 - DST_ALPHA), ONE; alpha 1 - DST_ALPHA, ONE), the opaque objects under
// them last. Assumes no two transparent surfaces at one depth in a pixel (onyx's own
// techniques tag surfaces in the stencil planes for that).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "pipeline/api.hpp"

namespace peel {

struct Result {
  int layers = 0;                   // layers gathered
  bool complete = false;            // an iteration found none left (else max_layers stopped it)
  bool static_opaque = false;       // the TZ roles (three Z buffers) were used
  std::vector<uint64_t> fragments;  // per iteration: fragments that passed the layer's depth pass
};

// What peel() needs of the hardware with a budget of `depth_buffers` Z buffers (2, or 3 or more).
onyx::Requirements requirements(int depth_buffers);

// Colour buffer 0 is cleared and ends with the composite. draw_opaque and draw_transparent issue
// the geometry with its colours (alpha is opacity); they set no depth or blend state.
Result peel(onyx::Context& ctx, const std::function<void(onyx::Context&)>& draw_opaque,
            const std::function<void(onyx::Context&)>& draw_transparent, int max_layers);

}  // namespace peel
