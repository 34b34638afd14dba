// A screen-aligned coloured quad for the transparency tests: pixel coordinates under an
// orthographic projection, at eye depth z.
#pragma once

#include <cstdint>

#include "pipeline/context.hpp"

namespace onyx::test {

struct Quad {
  float x0, y0, x1, y1, z;
  glm::vec4 color;
  void draw(Context& ctx) const {
    const glm::vec3 p[4] = {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
    const glm::vec4 c[4] = {color, color, color, color};
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    VertexInput v;
    v.positions = p;
    v.colors = c;
    ctx.draw_triangles(v, idx);
  }
  // Does the quad cover pixel (x, y)'s centre (half-open, as the top-left rule gives for it)?
  bool covers(int x, int y) const {
    const float cx = static_cast<float>(x) + 0.5f, cy = static_cast<float>(y) + 0.5f;
    return cx >= x0 && cx < x1 && cy >= y0 && cy < y1;
  }
};

// An orthographic projection in pixels: x in [0, w), y in [0, h), eye z in [-20, -0.5]; the
// modelview matrix is the identity.
inline void pixel_projection(Context& ctx, int w, int h) {
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.ortho(0, static_cast<float>(w), 0, static_cast<float>(h), 0.5f, 20.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
}

}  // namespace onyx::test
