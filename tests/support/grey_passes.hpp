// The two passes of section 6.1.1 for unlit test scenes: every object drawn grey, `ambient` with
// LESS and Z writes, then `lit` added (ONE, ONE) where the depth is EQUAL. A pixel is then
// ambient (shadowed) or ambient + lit (lit): two values a test can tell apart.
#pragma once

#include <functional>
#include <utility>
#include <vector>

#include "pipeline/context.hpp"
#include "techniques/shadow_volumes.hpp"
#include "tests/support/objects.hpp"

namespace onyx::test {

// Draws every one of `objects` unlit, both faces, in grey `level` (the objects must outlive it).
inline std::function<void(Context&, float)> draw_grey(std::vector<const Object*> objects, const glm::mat4& view) {
  return [objects, view](Context& c, float level) {
    c.lighting_enable(false);
    c.cull_face(CullMode::None);
    for (const Object* o : objects) {
      Object x = *o;
      x.color = {level, level, level, 1};
      draw(c, x, view);
    }
  };
}

inline void set_grey_passes(ShadowScene& s, std::vector<const Object*> objects, const glm::mat4& view,
                            float ambient = 0.2f, float lit = 0.5f) {
  const std::function<void(Context&, float)> everything = draw_grey(std::move(objects), view);
  s.draw_ambient = [everything, ambient](Context& c) {
    c.depth_function(0, CompareFunc::Less);
    c.depth_write(0);
    c.blend_function(BlendFactor::One, BlendFactor::Zero);
    everything(c, ambient);
  };
  s.draw_lit = [everything, lit](Context& c, int, bool) {
    c.depth_function(0, CompareFunc::Equal);
    c.depth_write(Context::kNoBuffer);
    c.blend_function(BlendFactor::One, BlendFactor::One);
    everything(c, lit);
    c.blend_function(BlendFactor::One, BlendFactor::Zero);
  };
}

}  // namespace onyx::test
