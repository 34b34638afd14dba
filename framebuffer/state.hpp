// Plain state of the fragment units (DESIGN.md rule 2), with the hardware's defaults as member
// initializers. The Context keeps the current values and hands each draw an immutable copy.
#pragma once

#include <array>
#include <cstdint>

#include "framebuffer/enums.hpp"

namespace onyx {

// One face of the stencil unit, in the GL form. The dissertation's stencil(COMP, CVAL, PASS,
// PVAL) is translated into this form by thesis_stencil_face (below).
struct StencilFaceState {
  CompareFunc func = CompareFunc::Always;  // F(ref & value_mask, stored & value_mask)
  uint32_t ref = 0;
  uint32_t value_mask = 0xFFFFFFFFu;
  StencilOp sfail = StencilOp::Keep;
  StencilOp zfail = StencilOp::Keep;
  StencilOp zpass = StencilOp::Keep;
  uint32_t write_mask = 0xFFFFFFFFu;
  // The value REPLACE writes. GL's form sets it equal to ref; the dissertation's form has a
  // separate PASS VALUE.
  uint32_t replace_value = 0;
};

struct StencilState {
  bool enabled = false;
  // Named extension "two_sided_stencil" (section 9.3.1): back-facing fragments use `back`.
  bool two_sided = false;
  StencilFaceState front;
  StencilFaceState back;
};

// The depth unit with N Z buffers (section 3.3.1). A fragment passes iff it passes every buffer
// whose function is not NONE; it then writes the one designated buffer, if any.
struct DepthState {
  std::array<CompareFunc, 4> func{CompareFunc::Less, CompareFunc::None, CompareFunc::None, CompareFunc::None};
  int write = 0;  // the zwrite designation; -1 = none
};

struct BlendChannel {
  BlendFactor src = BlendFactor::One;
  BlendFactor dst = BlendFactor::Zero;
  BlendEquation equation = BlendEquation::Add;
};

// Colour and alpha functions set apart (cblendfunction / ablendfunction, section 3.3.1).
// ONE, ZERO, ADD for both is "no blending" (IRIS GL's default).
struct BlendState {
  BlendChannel color;
  BlendChannel alpha;
  std::array<float, 4> constant{0.0f, 0.0f, 0.0f, 0.0f};
};

// The arithmetic is done in 64 bits and saturated to int: an origin near INT_MAX (a scissor from a
// careless caller) gives a far edge of INT_MAX, never a signed overflow.
struct Rect {
  int x = 0, y = 0, width = 0, height = 0;
  int x1() const { return saturate(int64_t{x} + width); }
  int y1() const { return saturate(int64_t{y} + height); }
  bool empty() const { return width <= 0 || height <= 0; }
  bool operator==(const Rect&) const = default;

  static int saturate(int64_t v) { return v > INT32_MAX ? INT32_MAX : v < INT32_MIN ? INT32_MIN : static_cast<int>(v); }
};

inline Rect intersect(const Rect& a, const Rect& b) {
  const int x0 = a.x > b.x ? a.x : b.x;
  const int y0 = a.y > b.y ? a.y : b.y;
  const int x1 = a.x1() < b.x1() ? a.x1() : b.x1();
  const int y1 = a.y1() < b.y1() ? a.y1() : b.y1();
  const int64_t w = int64_t{x1} - x0, h = int64_t{y1} - y0;
  return Rect{x0, y0, w > 0 ? Rect::saturate(w) : 0, h > 0 ? Rect::saturate(h) : 0};
}

// Whether every pixel of `inner` lies in `outer` (an empty inner always does).
inline bool contains(const Rect& outer, const Rect& inner) { return inner.empty() || intersect(outer, inner) == inner; }

// The dissertation's stencil(COMP, CVAL, PASS, PVAL) (section 2.3) in GL's form: "stored COMP
// CVAL" is GL's "ref F stored" with F mirrored, NONE passes; PASS applies where both tests pass,
// the other ops keep; no compare mask. The write mask is separate state (IRIS GL's swritemask).
inline CompareFunc thesis_compare_to_gl(CompareFunc f) {
  switch (f) {
    case CompareFunc::Less: return CompareFunc::Greater;
    case CompareFunc::LEqual: return CompareFunc::GEqual;
    case CompareFunc::Greater: return CompareFunc::Less;
    case CompareFunc::GEqual: return CompareFunc::LEqual;
    case CompareFunc::None: return CompareFunc::Always;
    default: return f;
  }
}
inline StencilOp thesis_pass_op(ThesisStencilPass p) {
  switch (p) {
    case ThesisStencilPass::Replace: return StencilOp::Replace;
    case ThesisStencilPass::Clear: return StencilOp::Zero;
    case ThesisStencilPass::Inc: return StencilOp::Incr;
    case ThesisStencilPass::Dec: return StencilOp::Decr;
    case ThesisStencilPass::Keep: return StencilOp::Keep;
  }
  return StencilOp::Keep;
}
inline StencilFaceState thesis_stencil_face(CompareFunc comp, uint32_t cval, ThesisStencilPass pass, uint32_t pval,
                                            uint32_t write_mask) {
  StencilFaceState f;
  f.func = thesis_compare_to_gl(comp);
  f.ref = cval;
  f.sfail = f.zfail = StencilOp::Keep;
  f.zpass = thesis_pass_op(pass);
  f.replace_value = pval;
  f.write_mask = write_mask;
  return f;
}

// Everything the per-fragment units need for one draw.
struct FragmentState {
  StencilState stencil;
  DepthState depth;
  BlendState blend;
  // wmpack: a per-bit write mask over the packed RGBA8 pixel, byte 0 = R ... byte 3 = A.
  // For float buffers a channel is written iff any bit of its byte is set.
  uint32_t color_write_mask = 0xFFFFFFFFu;
  int draw_buffer = 0;
  bool scissor_enabled = false;
  Rect scissor;
};

}  // namespace onyx
