// The enumerations of the framebuffer units, in the dissertation's vocabulary where it has one
// (section 2.3, 3.3.1) and GL's where it does not.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace onyx {

// zfunction / stencil compare. F(fragment, stored) for depth; for the GL stencil form
// F(ref & mask, stored & mask). NONE means "this buffer is not tested" (passes, section 3.3.1).
enum class CompareFunc : uint8_t { Never, Less, LEqual, Equal, Greater, GEqual, NotEqual, Always, None };

// GL stencil operations. The dissertation's pass functions map onto these (stencil_unit.hpp).
enum class StencilOp : uint8_t { Keep, Zero, Replace, Incr, Decr, IncrWrap, DecrWrap, Invert };

// The dissertation's stencil() pass functions (section 2.3): REPLACE, CLEAR, INC, DEC, KEEP.
enum class ThesisStencilPass : uint8_t { Replace, Clear, Inc, Dec, Keep };

// Blend factors. DstAlphaTimesOneMinusSrcAlpha (BF_DA x BF_MSA) and SrcAlphaTimesOneMinusDstAlpha
// are the extra factors of section 3.3.1 that front-to-back compositing needs.
enum class BlendFactor : uint8_t {
  Zero, One,
  SrcColor, OneMinusSrcColor, DstColor, OneMinusDstColor,
  SrcAlpha, OneMinusSrcAlpha, DstAlpha, OneMinusDstAlpha,
  DstAlphaTimesOneMinusSrcAlpha, SrcAlphaTimesOneMinusDstAlpha,
  ConstantColor, OneMinusConstantColor, ConstantAlpha, OneMinusConstantAlpha,
  SrcAlphaSaturate,
};

// Blend equations. Min and Max are the named extension dual depth peeling needs (issue 6);
// they ignore the factors, as in GL.
enum class BlendEquation : uint8_t { Add, Subtract, ReverseSubtract, Min, Max };

// accbuf operations (section 2.3, 3.3.1). Return copies; ReturnBlend is the proposed
// extension: the returned colour goes through the current blend function and write mask.
enum class AccumOp : uint8_t { Clear, Accumulate, Load, Add, Mult, Return, ReturnBlend };

enum class Face : uint8_t { Front, Back };
enum class CullMode : uint8_t { None, Front, Back, FrontAndBack };

enum class ColorFormat : uint8_t { RGBA8, RGBA32F };
enum class DepthFormat : uint8_t { Fixed16, Fixed24, Fixed32, Float32 };
enum class AccumFormat : uint8_t { None, Int16, Float32 };

std::string_view to_string(CompareFunc f);
std::string_view to_string(StencilOp op);
std::string_view to_string(ThesisStencilPass op);
std::string_view to_string(BlendFactor f);
std::string_view to_string(BlendEquation e);
std::string_view to_string(AccumOp op);
std::string_view to_string(ColorFormat f);
std::string_view to_string(DepthFormat f);
std::string_view to_string(AccumFormat f);
std::string_view to_string(CullMode m);

// Name lookup (exact, case-insensitive, dissertation spellings accepted: "ZF_LESS", "BF_MSA").
std::optional<CompareFunc> parse_compare_func(std::string_view s);
std::optional<StencilOp> parse_stencil_op(std::string_view s);
std::optional<BlendFactor> parse_blend_factor(std::string_view s);
std::optional<BlendEquation> parse_blend_equation(std::string_view s);
std::optional<AccumOp> parse_accum_op(std::string_view s);
std::optional<ColorFormat> parse_color_format(std::string_view s);
std::optional<DepthFormat> parse_depth_format(std::string_view s);
std::optional<AccumFormat> parse_accum_format(std::string_view s);

// Bits of a depth format (Float32 counts as 32).
constexpr int depth_bits(DepthFormat f) {
  switch (f) {
    case DepthFormat::Fixed16: return 16;
    case DepthFormat::Fixed24: return 24;
    case DepthFormat::Fixed32: return 32;
    case DepthFormat::Float32: return 32;
  }
  return 0;
}

}  // namespace onyx
