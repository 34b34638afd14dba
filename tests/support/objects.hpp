// Flat-coloured test objects in world space: rectangles and boxes as triangle lists, drawn
// unlit with the current modelview set to a view matrix.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "pipeline/context.hpp"

namespace onyx::test {

struct Object {
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;
  glm::vec4 color;
  int face = -1;  // the specular face it is, or -1
};

// A rectangle about centre c with unit normal n (counter-clockwise seen from n's side).
inline Object quad(glm::vec3 c, glm::vec3 n, glm::vec3 up, float hw, float hh, glm::vec4 color, int face = -1) {
  const glm::vec3 r = glm::normalize(glm::cross(up, n)) * hw;
  const glm::vec3 u = glm::normalize(up) * hh;
  Object o;
  o.positions = {c - r - u, c + r - u, c + r + u, c - r + u};
  o.indices = {0, 1, 2, 0, 2, 3};
  o.color = color;
  o.face = face;
  return o;
}

inline Object box(glm::vec3 c, glm::vec3 h, glm::vec4 color) {
  Object o;
  o.color = color;
  const glm::vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int a = 0; a < 3; ++a)
    for (int s = -1; s <= 1; s += 2) {
      const glm::vec3 n = axes[a] * static_cast<float>(s);
      const glm::vec3 up = axes[(a + 1) % 3];
      const float hw = glm::length(glm::cross(up, n) * h), hh = glm::length(up * h);
      Object q = quad(c + n * h, n, up, hw, hh, color);
      const uint32_t base = static_cast<uint32_t>(o.positions.size());
      o.positions.insert(o.positions.end(), q.positions.begin(), q.positions.end());
      for (uint32_t i : q.indices) o.indices.push_back(base + i);
    }
  return o;
}

inline void draw(Context& ctx, const Object& o, const glm::mat4& view) {
  ctx.load_matrix(view);
  ctx.color(o.color);
  VertexInput v;
  v.positions = o.positions;
  ctx.draw_triangles(v, o.indices);
}

// A small framebuffer with one Z buffer and `stencil_bits` stencil planes.
inline HardwareConfig hardware(int width, int height, int stencil_bits) {
  HardwareConfig h;
  h.width = width;
  h.height = height;
  h.depth_buffers = 1;
  h.stencil_bits = stencil_bits;
  return h;
}

}  // namespace onyx::test
