// The enumerations of the framebuffer units, in the dissertation's vocabulary where it has one
// (section 2.3, 3.3.1) and GL's where it does not.
#pragma once

#include <cstdint>

#include "framebuffer/enum_names.hpp"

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
  Zero,
  One,
  SrcColor,
  OneMinusSrcColor,
  DstColor,
  OneMinusDstColor,
  SrcAlpha,
  OneMinusSrcAlpha,
  DstAlpha,
  OneMinusDstAlpha,
  DstAlphaTimesOneMinusSrcAlpha,
  SrcAlphaTimesOneMinusDstAlpha,
  ConstantColor,
  OneMinusConstantColor,
  ConstantAlpha,
  OneMinusConstantAlpha,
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

// The names: traces and --hw write the first; parse_enum also takes the GL and dissertation
// spellings ("ZF_LESS", "BF_MSA", "ACC_RETURN"), without case or separators (NameMatch::Loose).
inline constexpr EnumName<CompareFunc> kCompareFuncNames[]{
    {CompareFunc::Never, "NEVER", "ZF_NEVER"},
    {CompareFunc::Less, "LESS", "ZF_LESS"},
    {CompareFunc::LEqual, "LEQUAL", "ZF_LEQUAL LTEQUAL"},
    {CompareFunc::Equal, "EQUAL", "ZF_EQUAL"},
    {CompareFunc::Greater, "GREATER", "ZF_GREATER"},
    {CompareFunc::GEqual, "GEQUAL", "ZF_GEQUAL GTEQUAL"},
    {CompareFunc::NotEqual, "NOTEQUAL", "ZF_NOTEQUAL"},
    {CompareFunc::Always, "ALWAYS", "ZF_ALWAYS"},
    {CompareFunc::None, "NONE", "ZF_NONE"},
};
constexpr EnumNames<CompareFunc> enum_names(CompareFunc) { return {kCompareFuncNames, NameMatch::Loose}; }

inline constexpr EnumName<StencilOp> kStencilOpNames[]{
    {StencilOp::Keep, "KEEP"},          {StencilOp::Zero, "ZERO"},        {StencilOp::Replace, "REPLACE"},
    {StencilOp::Incr, "INCR", "INC"},   {StencilOp::Decr, "DECR", "DEC"}, {StencilOp::IncrWrap, "INCR_WRAP"},
    {StencilOp::DecrWrap, "DECR_WRAP"}, {StencilOp::Invert, "INVERT"},
};
constexpr EnumNames<StencilOp> enum_names(StencilOp) { return {kStencilOpNames, NameMatch::Loose}; }

inline constexpr EnumName<ThesisStencilPass> kThesisStencilPassNames[]{
    {ThesisStencilPass::Replace, "REPLACE"}, {ThesisStencilPass::Clear, "CLEAR"}, {ThesisStencilPass::Inc, "INC"},
    {ThesisStencilPass::Dec, "DEC"},         {ThesisStencilPass::Keep, "KEEP"},
};
// Exact: the trace's stencil call has always read these as written.
constexpr EnumNames<ThesisStencilPass> enum_names(ThesisStencilPass) { return {kThesisStencilPassNames}; }

inline constexpr EnumName<BlendFactor> kBlendFactorNames[]{
    {BlendFactor::Zero, "ZERO", "BF_ZERO"},
    {BlendFactor::One, "ONE", "BF_ONE"},
    {BlendFactor::SrcColor, "SC", "BF_SC SRC_COLOR"},
    {BlendFactor::OneMinusSrcColor, "MSC", "BF_MSC ONE_MINUS_SRC_COLOR"},
    {BlendFactor::DstColor, "DC", "BF_DC DST_COLOR"},
    {BlendFactor::OneMinusDstColor, "MDC", "BF_MDC ONE_MINUS_DST_COLOR"},
    {BlendFactor::SrcAlpha, "SA", "BF_SA SRC_ALPHA"},
    {BlendFactor::OneMinusSrcAlpha, "MSA", "BF_MSA ONE_MINUS_SRC_ALPHA"},
    {BlendFactor::DstAlpha, "DA", "BF_DA DST_ALPHA"},
    {BlendFactor::OneMinusDstAlpha, "MDA", "BF_MDA ONE_MINUS_DST_ALPHA"},
    {BlendFactor::DstAlphaTimesOneMinusSrcAlpha, "DAxMSA", "BF_DAxBF_MSA BF_DA_x_BF_MSA"},
    {BlendFactor::SrcAlphaTimesOneMinusDstAlpha, "SAxMDA", "BF_SAxBF_MDA BF_SA_x_BF_MDA"},
    {BlendFactor::ConstantColor, "CONSTANT_COLOR", "BF_CC"},
    {BlendFactor::OneMinusConstantColor, "ONE_MINUS_CONSTANT_COLOR", "BF_MCC"},
    {BlendFactor::ConstantAlpha, "CONSTANT_ALPHA", "BF_CA"},
    {BlendFactor::OneMinusConstantAlpha, "ONE_MINUS_CONSTANT_ALPHA", "BF_MCA"},
    {BlendFactor::SrcAlphaSaturate, "SRC_ALPHA_SATURATE", "BF_MIN_SA_MDA"},
};
constexpr EnumNames<BlendFactor> enum_names(BlendFactor) { return {kBlendFactorNames, NameMatch::Loose}; }

inline constexpr EnumName<BlendEquation> kBlendEquationNames[]{
    {BlendEquation::Add, "ADD", "FUNC_ADD"},
    {BlendEquation::Subtract, "SUBTRACT", "FUNC_SUBTRACT"},
    {BlendEquation::ReverseSubtract, "REVERSE_SUBTRACT", "FUNC_REVERSE_SUBTRACT"},
    {BlendEquation::Min, "MIN"},
    {BlendEquation::Max, "MAX"},
};
constexpr EnumNames<BlendEquation> enum_names(BlendEquation) { return {kBlendEquationNames, NameMatch::Loose}; }

inline constexpr EnumName<AccumOp> kAccumOpNames[]{
    {AccumOp::Clear, "CLEAR", "ACC_CLEAR"},
    {AccumOp::Accumulate, "ACCUMULATE", "ACC_ACCUMULATE ACCUM"},
    {AccumOp::Load, "LOAD", "ACC_LOAD"},
    {AccumOp::Add, "ADD", "ACC_ADD"},
    {AccumOp::Mult, "MULT", "ACC_MULT"},
    {AccumOp::Return, "RETURN", "ACC_RETURN"},
    {AccumOp::ReturnBlend, "RETURN_BLEND", "ACC_RETURN_BLEND"},
};
constexpr EnumNames<AccumOp> enum_names(AccumOp) { return {kAccumOpNames, NameMatch::Loose}; }

inline constexpr EnumName<Face> kFaceNames[]{{Face::Front, "front"}, {Face::Back, "back"}};
constexpr EnumNames<Face> enum_names(Face) { return {kFaceNames}; }

inline constexpr EnumName<CullMode> kCullModeNames[]{
    {CullMode::None, "none"},
    {CullMode::Front, "front"},
    {CullMode::Back, "back"},
    {CullMode::FrontAndBack, "front_and_back"},
};
constexpr EnumNames<CullMode> enum_names(CullMode) { return {kCullModeNames}; }

// --hw color_format, depth_format, accum_format (and the trace header).
inline constexpr EnumName<ColorFormat> kColorFormatNames[]{
    {ColorFormat::RGBA8, "rgba8"},
    {ColorFormat::RGBA32F, "rgba32f", "float"},
};
constexpr EnumNames<ColorFormat> enum_names(ColorFormat) { return {kColorFormatNames, NameMatch::Loose}; }

inline constexpr EnumName<DepthFormat> kDepthFormatNames[]{
    {DepthFormat::Fixed16, "fixed16", "16"},
    {DepthFormat::Fixed24, "fixed24", "24"},
    {DepthFormat::Fixed32, "fixed32", "32"},
    {DepthFormat::Float32, "float32", "float"},
};
constexpr EnumNames<DepthFormat> enum_names(DepthFormat) { return {kDepthFormatNames, NameMatch::Loose}; }

inline constexpr EnumName<AccumFormat> kAccumFormatNames[]{
    {AccumFormat::None, "none"},
    {AccumFormat::Int16, "int16", "16"},
    {AccumFormat::Float32, "float32", "float"},
};
constexpr EnumNames<AccumFormat> enum_names(AccumFormat) { return {kAccumFormatNames, NameMatch::Loose}; }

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
