// The built-in demo of `onyx render` with no scene (and of the golden tests): an opaque checkered floor and box, and
// three interpenetrating transparent quads composited back to front with the DZ buffer
// (section 3.3.2). It exercises the stencil unit, two Z buffers, blending and (one-pass) the
// accumulation buffer's blending return.
#pragma once

#include "pipeline/api.hpp"
#include "techniques/frame/settings.hpp"
#include "techniques/transparency.hpp"

namespace onyx {

using DemoSettings = RenderSettings;

struct DemoResult {
  TransparencyResult transparency;
};

// The transparent quads the demo composites (for its hardware requirement).
inline constexpr size_t kDemoSurfaces = 3;

// Renders one frame into ctx (colour buffer 0).
DemoResult render_demo(Context& ctx, const DemoSettings& s);

}  // namespace onyx
