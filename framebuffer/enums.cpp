#include "framebuffer/enums.hpp"

#include <array>
#include <cctype>
#include <string>

namespace onyx {
namespace {

template <typename E>
struct Name {
  E value;
  std::string_view name;     // canonical (what to_string prints)
  std::string_view alias1 = {};
  std::string_view alias2 = {};
};

std::string normalize(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '_' || c == '-' || c == ' ') continue;
    out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  }
  return out;
}

template <typename E, size_t N>
std::string_view name_of(const std::array<Name<E>, N>& table, E v) {
  for (const auto& n : table)
    if (n.value == v) return n.name;
  return "?";
}

template <typename E, size_t N>
std::optional<E> parse_in(const std::array<Name<E>, N>& table, std::string_view s) {
  const std::string k = normalize(s);
  for (const auto& n : table) {
    if (normalize(n.name) == k) return n.value;
    if (!n.alias1.empty() && normalize(n.alias1) == k) return n.value;
    if (!n.alias2.empty() && normalize(n.alias2) == k) return n.value;
  }
  return std::nullopt;
}

constexpr std::array<Name<CompareFunc>, 9> kCompare{{
    {CompareFunc::Never, "NEVER", "ZF_NEVER"},
    {CompareFunc::Less, "LESS", "ZF_LESS"},
    {CompareFunc::LEqual, "LEQUAL", "ZF_LEQUAL", "LTEQUAL"},
    {CompareFunc::Equal, "EQUAL", "ZF_EQUAL"},
    {CompareFunc::Greater, "GREATER", "ZF_GREATER"},
    {CompareFunc::GEqual, "GEQUAL", "ZF_GEQUAL", "GTEQUAL"},
    {CompareFunc::NotEqual, "NOTEQUAL", "ZF_NOTEQUAL"},
    {CompareFunc::Always, "ALWAYS", "ZF_ALWAYS"},
    {CompareFunc::None, "NONE", "ZF_NONE"},
}};

constexpr std::array<Name<StencilOp>, 8> kStencilOp{{
    {StencilOp::Keep, "KEEP"},
    {StencilOp::Zero, "ZERO"},
    {StencilOp::Replace, "REPLACE"},
    {StencilOp::Incr, "INCR", "INC"},
    {StencilOp::Decr, "DECR", "DEC"},
    {StencilOp::IncrWrap, "INCR_WRAP"},
    {StencilOp::DecrWrap, "DECR_WRAP"},
    {StencilOp::Invert, "INVERT"},
}};

constexpr std::array<Name<ThesisStencilPass>, 5> kThesisPass{{
    {ThesisStencilPass::Replace, "REPLACE"},
    {ThesisStencilPass::Clear, "CLEAR"},
    {ThesisStencilPass::Inc, "INC"},
    {ThesisStencilPass::Dec, "DEC"},
    {ThesisStencilPass::Keep, "KEEP"},
}};

constexpr std::array<Name<BlendFactor>, 17> kBlend{{
    {BlendFactor::Zero, "ZERO", "BF_ZERO"},
    {BlendFactor::One, "ONE", "BF_ONE"},
    {BlendFactor::SrcColor, "SC", "BF_SC", "SRC_COLOR"},
    {BlendFactor::OneMinusSrcColor, "MSC", "BF_MSC", "ONE_MINUS_SRC_COLOR"},
    {BlendFactor::DstColor, "DC", "BF_DC", "DST_COLOR"},
    {BlendFactor::OneMinusDstColor, "MDC", "BF_MDC", "ONE_MINUS_DST_COLOR"},
    {BlendFactor::SrcAlpha, "SA", "BF_SA", "SRC_ALPHA"},
    {BlendFactor::OneMinusSrcAlpha, "MSA", "BF_MSA", "ONE_MINUS_SRC_ALPHA"},
    {BlendFactor::DstAlpha, "DA", "BF_DA", "DST_ALPHA"},
    {BlendFactor::OneMinusDstAlpha, "MDA", "BF_MDA", "ONE_MINUS_DST_ALPHA"},
    {BlendFactor::DstAlphaTimesOneMinusSrcAlpha, "DAxMSA", "BF_DAxBF_MSA", "BF_DA_x_BF_MSA"},
    {BlendFactor::SrcAlphaTimesOneMinusDstAlpha, "SAxMDA", "BF_SAxBF_MDA", "BF_SA_x_BF_MDA"},
    {BlendFactor::ConstantColor, "CONSTANT_COLOR", "BF_CC"},
    {BlendFactor::OneMinusConstantColor, "ONE_MINUS_CONSTANT_COLOR", "BF_MCC"},
    {BlendFactor::ConstantAlpha, "CONSTANT_ALPHA", "BF_CA"},
    {BlendFactor::OneMinusConstantAlpha, "ONE_MINUS_CONSTANT_ALPHA", "BF_MCA"},
    {BlendFactor::SrcAlphaSaturate, "SRC_ALPHA_SATURATE", "BF_MIN_SA_MDA"},
}};

constexpr std::array<Name<BlendEquation>, 5> kEquation{{
    {BlendEquation::Add, "ADD", "FUNC_ADD"},
    {BlendEquation::Subtract, "SUBTRACT", "FUNC_SUBTRACT"},
    {BlendEquation::ReverseSubtract, "REVERSE_SUBTRACT", "FUNC_REVERSE_SUBTRACT"},
    {BlendEquation::Min, "MIN"},
    {BlendEquation::Max, "MAX"},
}};

constexpr std::array<Name<AccumOp>, 7> kAccum{{
    {AccumOp::Clear, "CLEAR", "ACC_CLEAR"},
    {AccumOp::Accumulate, "ACCUMULATE", "ACC_ACCUMULATE", "ACCUM"},
    {AccumOp::Load, "LOAD", "ACC_LOAD"},
    {AccumOp::Add, "ADD", "ACC_ADD"},
    {AccumOp::Mult, "MULT", "ACC_MULT"},
    {AccumOp::Return, "RETURN", "ACC_RETURN"},
    {AccumOp::ReturnBlend, "RETURN_BLEND", "ACC_RETURN_BLEND"},
}};

constexpr std::array<Name<ColorFormat>, 2> kColorFormat{{
    {ColorFormat::RGBA8, "rgba8"},
    {ColorFormat::RGBA32F, "rgba32f", "float"},
}};

constexpr std::array<Name<DepthFormat>, 4> kDepthFormat{{
    {DepthFormat::Fixed16, "fixed16", "16"},
    {DepthFormat::Fixed24, "fixed24", "24"},
    {DepthFormat::Fixed32, "fixed32", "32"},
    {DepthFormat::Float32, "float32", "float"},
}};

constexpr std::array<Name<AccumFormat>, 3> kAccumFormat{{
    {AccumFormat::None, "none"},
    {AccumFormat::Int16, "int16", "16"},
    {AccumFormat::Float32, "float32", "float"},
}};

constexpr std::array<Name<CullMode>, 4> kCull{{
    {CullMode::None, "none"},
    {CullMode::Front, "front"},
    {CullMode::Back, "back"},
    {CullMode::FrontAndBack, "front_and_back"},
}};

}  // namespace

std::string_view to_string(CompareFunc f) { return name_of(kCompare, f); }
std::string_view to_string(StencilOp op) { return name_of(kStencilOp, op); }
std::string_view to_string(ThesisStencilPass op) { return name_of(kThesisPass, op); }
std::string_view to_string(BlendFactor f) { return name_of(kBlend, f); }
std::string_view to_string(BlendEquation e) { return name_of(kEquation, e); }
std::string_view to_string(AccumOp op) { return name_of(kAccum, op); }
std::string_view to_string(ColorFormat f) { return name_of(kColorFormat, f); }
std::string_view to_string(DepthFormat f) { return name_of(kDepthFormat, f); }
std::string_view to_string(AccumFormat f) { return name_of(kAccumFormat, f); }
std::string_view to_string(CullMode m) { return name_of(kCull, m); }

std::optional<CompareFunc> parse_compare_func(std::string_view s) { return parse_in(kCompare, s); }
std::optional<StencilOp> parse_stencil_op(std::string_view s) { return parse_in(kStencilOp, s); }
std::optional<BlendFactor> parse_blend_factor(std::string_view s) { return parse_in(kBlend, s); }
std::optional<BlendEquation> parse_blend_equation(std::string_view s) { return parse_in(kEquation, s); }
std::optional<AccumOp> parse_accum_op(std::string_view s) { return parse_in(kAccum, s); }
std::optional<ColorFormat> parse_color_format(std::string_view s) { return parse_in(kColorFormat, s); }
std::optional<DepthFormat> parse_depth_format(std::string_view s) { return parse_in(kDepthFormat, s); }
std::optional<AccumFormat> parse_accum_format(std::string_view s) { return parse_in(kAccumFormat, s); }

}  // namespace onyx
