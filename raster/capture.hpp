// Fragment capture (the named extension "fragment_capture", Context::begin_fragment_capture):
// the record of one fragment that passed every fragment test, as the blend unit received it.
// The rasterizer appends records to a per-tile list; the Context merges and sorts them.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace onyx {

struct CapturedFragment {
  int x = 0, y = 0;        // window pixel
  double depth = 0.0;      // the depth unit's value back in [0, 1]: depth_to_unit(depth_raw)
  uint32_t depth_raw = 0;  // the quantized value in the Z buffer's format (float32: IEEE bits)
  glm::vec4 color{0.0f};   // the colour entering the blend unit (after texture, fog, lighting,
                           // the clamp, and the depth_color replacement when that is on)
  uint32_t draw = 0;       // ordinal of the draw call since begin_fragment_capture, from 0
  uint32_t primitive = 0;  // triangle (or line) index within that draw
  bool front_facing = true;
};

// Where rasterize_triangle records the fragments of one primitive, and which primitive it is.
struct FragmentCaptureSink {
  std::vector<CapturedFragment>* out = nullptr;
  uint32_t draw = 0;
  uint32_t primitive = 0;
};

}  // namespace onyx
