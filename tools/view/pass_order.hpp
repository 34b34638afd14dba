// The passes of a frame in the order they ended: the order replay's on_pass_end numbers them
// (--dump-passes' NNN and the pass browser's). FrameStats lists them in the order they began,
// each with its nesting depth; scopes nest, so a pass ends when the next pass at its depth or
// shallower begins, or with the frame (a post-order walk of the nesting).
#pragma once

#include <vector>

#include "pipeline/api.hpp"
#include "tools/view/session.hpp"

namespace onyx::view {

std::vector<PassEntry> pass_end_order(const FrameStats& stats);

}  // namespace onyx::view
