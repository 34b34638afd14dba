// The settings table (techniques/frame/settings.cpp) and the enum name tables (framebuffer/enum_names.hpp):
// docs/settings.md is the table as generated, every key sets what it reads back, and bad values
// are refused with the key, the value and what the key takes.
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "framebuffer/error.hpp"
#include "pipeline/context.hpp"
#include "techniques/frame/settings.hpp"

namespace onyx {
namespace {

std::vector<const Setting*> all_settings() {
  std::vector<const Setting*> v;
  for (const SettingGroup& g : settings_table())
    for (const Setting& s : g.settings) v.push_back(&s);
  return v;
}

// Every key's value, as --set would take it.
std::vector<std::string> snapshot(const RenderSettings& r) {
  std::vector<std::string> v;
  for (const Setting* s : all_settings()) v.push_back(s->key + "=" + s->get(r));
  return v;
}

std::string error_of(const std::string& key, const std::string& value) {
  RenderSettings r;
  try {
    apply_setting(r, key, value);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(Settings, DocsTableIsCurrent) {
  const std::string path = std::string(ONYX_SOURCE_DIR) + "/docs/settings.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << "cannot read " << path;
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_TRUE(text.str() == settings_markdown())
      << path
      << " differs from the settings table; regenerate it: build/bin/onyx settings --markdown > docs/settings.md";
}

TEST(Settings, KeysAreUniqueAndFound) {
  std::set<std::string> keys;
  for (const Setting* s : all_settings()) {
    EXPECT_TRUE(keys.insert(s->key).second) << s->key << " twice";
    EXPECT_EQ(find_setting(s->key), s);
    EXPECT_FALSE(s->values.empty()) << s->key;
    EXPECT_FALSE(s->help.empty()) << s->key;
  }
  EXPECT_EQ(find_setting("transparency.mode"), nullptr);
  EXPECT_GE(keys.size(), 48u);
}

TEST(Settings, DefaultsReadBackUnchanged) {
  const std::vector<std::string> defaults = snapshot(RenderSettings{});
  for (const Setting* s : all_settings()) {
    EXPECT_EQ(s->default_value, s->get(RenderSettings{})) << s->key;
    if (s->default_value.empty()) continue;  // clip.surface: unset means the scene's own
    RenderSettings r;
    apply_setting(r, s->key, s->default_value);
    EXPECT_EQ(snapshot(r), defaults) << s->key << "=" << s->default_value;
  }
}

// Every word of a bool or choice setting sets that value and nothing else.
TEST(Settings, EveryChoiceSetsItself) {
  for (const Setting* s : all_settings()) {
    if (s->type != SettingType::Bool && s->type != SettingType::Choice) continue;
    std::string_view rest = s->values;
    while (!rest.empty()) {
      const size_t bar = rest.find('|');
      const std::string word(rest.substr(0, bar));
      RenderSettings r;
      s->set(r, word);
      EXPECT_EQ(s->get(r), word) << s->key;
      const std::vector<std::string> a = snapshot(r), d = snapshot(RenderSettings{});
      int changed = 0;
      for (size_t i = 0; i < a.size(); ++i) changed += a[i] != d[i];
      EXPECT_LE(changed, 1) << s->key << "=" << word << " changed another key";
      if (bar == std::string_view::npos) break;
      rest.remove_prefix(bar + 1);
    }
  }
}

TEST(Settings, BadValuesNameTheKeyTheValueAndTheChoices) {
  for (const Setting* s : all_settings()) {
    if (s->type == SettingType::Text) continue;  // a mesh name or a file: any text
    const std::string e = error_of(s->key, "bogus");
    EXPECT_NE(e.find("--set " + s->key + ": expected "), std::string::npos) << e;
    EXPECT_NE(e.find("got 'bogus'"), std::string::npos) << e;
  }
  EXPECT_EQ(error_of("indirect", "photons"), "--set indirect: expected none, constant or radiosity, got 'photons'");
  EXPECT_EQ(error_of("lighting.model", "cook"),
            "--set lighting.model: expected blinn, phong, fit-phong or ward, got 'cook'");
  EXPECT_EQ(error_of("transparency.method", "btf3"),
            "--set transparency.method: expected btf2, btf1, ftb-dz, ftb-tz, ftb-copy, dual-peel, wboit or reference, "
            "got 'btf3'");
  EXPECT_EQ(error_of("reflection.depth", "9"), "--set reflection.depth: expected an integer in 0..8, got '9'");
  EXPECT_EQ(error_of("shadows.specular_bounces", "3"), "--set shadows.specular_bounces: expected 0, 1 or 2, got '3'");
  EXPECT_EQ(error_of("light_volumes.clip_levels", "0"), "--set light_volumes.clip_levels: expected 1 or 2, got '0'");
  EXPECT_EQ(error_of("clip.alpha", "2"), "--set clip.alpha: expected a number in 0..1, got '2'");
  EXPECT_EQ(error_of("translucency.fog_max", "x"),
            "--set translucency.fog_max: expected material or a number in 0..1e12, got 'x'");
  EXPECT_EQ(error_of("demo.fog", "fog"), "--set demo.fog: expected off, linear, exp or exp2, got 'fog'");
  EXPECT_EQ(error_of("lighting.per_pixel", "maybe"), "--set lighting.per_pixel: expected auto, on or off, got 'maybe'");
  EXPECT_EQ(error_of("seed", "-1"), "--set seed: expected an integer >= 0, got '-1'");
  EXPECT_EQ(error_of("reference.glossy", "yes"), "--set reference.glossy: expected on or off, got 'yes'");
  EXPECT_EQ(error_of("clip.surface", ""), "--set clip.surface: expected a mesh name or none, got ''");
  const std::string unknown = error_of("transparency.mode", "x");
  EXPECT_EQ(unknown.rfind("--set: unknown setting 'transparency.mode' (known: transparency.method, ", 0), 0u)
      << unknown;
}

TEST(Settings, ValuesReachTheirFields) {
  RenderSettings r;
  apply_setting(r, "reflection.depth", "4");
  apply_setting(r, "translucency.fog_max", "2.5");
  apply_setting(r, "seed", "18446744073709551615");
  apply_setting(r, "clip.mode", "transparent");
  apply_setting(r, "demo.fog", "exp");
  apply_setting(r, "demo.texture", "checker");
  apply_setting(r, "lighting.model", "ward");
  apply_setting(r, "indirect", "radiosity");
  apply_setting(r, "reference.indirect", "path");
  EXPECT_EQ(r.specular.depth, 4);
  EXPECT_EQ(r.specular.fog_max, 2.5);
  EXPECT_EQ(r.specular.seed, UINT64_MAX);
  EXPECT_EQ(r.clip_mode, ClipMode::Transparent);
  EXPECT_TRUE(r.fog == FogMode::Exp);
  EXPECT_EQ(r.texture, "checker");
  EXPECT_TRUE(r.per_pixel_lighting());  // auto: per pixel for ward
  EXPECT_EQ(r.indirect, IndirectTerm::Radiosity);
  EXPECT_EQ(r.reference_indirect, ReferenceIndirect::Path);
  apply_setting(r, "translucency.fog_max", "material");
  apply_setting(r, "demo.fog", "off");
  apply_setting(r, "demo.texture", "off");
  apply_setting(r, "lighting.per_pixel", "off");
  EXPECT_EQ(r.specular.fog_max, -1.0);
  EXPECT_FALSE(r.fog);
  EXPECT_EQ(r.texture, "");
  EXPECT_FALSE(r.per_pixel_lighting());
}

// The demo's first spelling of the method, and transparency.method over it.
TEST(Settings, EffectiveTransparencyMethod) {
  RenderSettings r;
  EXPECT_EQ(r.effective_method(), TransparencyMethod::Btf2);
  apply_setting(r, "transparency.variant", "one-pass");
  EXPECT_EQ(r.effective_method(), TransparencyMethod::Btf1);
  apply_setting(r, "transparency.order", "front-to-back");
  EXPECT_EQ(r.effective_method(), TransparencyMethod::FtbTz);
  apply_setting(r, "transparency.zbuffer", "dz-copy");
  EXPECT_EQ(r.effective_method(), TransparencyMethod::FtbCopy);
  apply_setting(r, "transparency.zbuffer", "dz");
  EXPECT_EQ(r.effective_method(), TransparencyMethod::FtbDz);
  apply_setting(r, "transparency.method", "wboit");
  EXPECT_EQ(r.effective_method(), TransparencyMethod::Wboit);
}

TEST(Settings, HelpListsEveryKeyWithItsValues) {
  const std::string help = settings_help_text();
  for (const Setting* s : all_settings())
    EXPECT_NE(help.find("  " + s->key + "=" + s->values), std::string::npos) << s->key;
  const std::string md = settings_markdown();
  for (const Setting* s : all_settings()) EXPECT_NE(md.find("| `" + s->key + "` |"), std::string::npos) << s->key;
}

// ---- the enum name tables ----

template <NamedEnum E>
void expect_round_trip() {
  for (E e : enum_values<E>()) {
    EXPECT_TRUE(is_valid(e));
    EXPECT_EQ(parse_enum<E>(to_string(e)), e) << to_string(e);
  }
}

TEST(EnumNames, EveryTableRoundTrips) {
  expect_round_trip<CompareFunc>();
  expect_round_trip<StencilOp>();
  expect_round_trip<ThesisStencilPass>();
  expect_round_trip<BlendFactor>();
  expect_round_trip<BlendEquation>();
  expect_round_trip<AccumOp>();
  expect_round_trip<Face>();
  expect_round_trip<CullMode>();
  expect_round_trip<ColorFormat>();
  expect_round_trip<DepthFormat>();
  expect_round_trip<AccumFormat>();
  expect_round_trip<PassKind>();
  expect_round_trip<MatrixMode>();
  expect_round_trip<MaterialFace>();
  expect_round_trip<SpecularModel>();
  expect_round_trip<TexFilter>();
  expect_round_trip<TexWrap>();
  expect_round_trip<TexEnv>();
  expect_round_trip<TexGenMode>();
  expect_round_trip<FogMode>();
  expect_round_trip<TransparencyMethod>();
  expect_round_trip<SamplePattern>();
  expect_round_trip<RefractionViewpoint>();
  expect_round_trip<RefractionCorrection>();
  expect_round_trip<ShadowMethod>();
  expect_round_trip<SoftShadowJitter>();
  expect_round_trip<ClipMode>();
  expect_round_trip<FrontToBackVariant>();
  expect_round_trip<IndirectTerm>();
  expect_round_trip<ReferenceIndirect>();
  expect_round_trip<DemoLighting>();
}

TEST(EnumNames, MatchingAliasesAndLists) {
  // The units' names: GL and dissertation spellings, without case or separators.
  EXPECT_EQ(parse_enum<CompareFunc>("zf_less"), CompareFunc::Less);
  EXPECT_EQ(parse_enum<CompareFunc>("LtEqual"), CompareFunc::LEqual);
  EXPECT_EQ(parse_enum<BlendFactor>("BF_DA_x_BF_MSA"), BlendFactor::DstAlphaTimesOneMinusSrcAlpha);
  EXPECT_EQ(parse_enum<AccumOp>("acc-return"), AccumOp::Return);
  EXPECT_EQ(parse_enum<DepthFormat>("24"), DepthFormat::Fixed24);
  EXPECT_FALSE(parse_enum<CompareFunc>("SOMETIMES"));
  // Aliases are read, never written or listed.
  EXPECT_EQ(to_string(StencilOp::Incr), "INCR");
  EXPECT_EQ(enum_name_list<ColorFormat>(), "rgba8|rgba32f");
  EXPECT_EQ(enum_alternatives<DepthFormat>(), "fixed16, fixed24, fixed32 or float32");
  // Exact tables: as written only.
  EXPECT_FALSE(parse_enum<SpecularModel>("Fit-Phong"));
  EXPECT_FALSE(parse_enum<SpecularModel>("fitphong"));
  EXPECT_EQ(parse_enum<SpecularModel>("fit-phong"), SpecularModel::FitPhong);
  // Without case only.
  EXPECT_EQ(parse_enum<SamplePattern>("Halton"), SamplePattern::Halton);
  EXPECT_FALSE(parse_enum<SamplePattern>("hal-ton"));
  // A cast value outside the table.
  EXPECT_FALSE(is_valid(static_cast<CompareFunc>(42)));
  EXPECT_EQ(to_string(static_cast<BlendEquation>(9)), "?");
  // The table order is the list order, not the enumerators'.
  EXPECT_EQ(enum_name_list<SpecularModel>(), "blinn|phong|fit-phong|ward");
  static_assert(enum_values<SpecularModel>()[0] == SpecularModel::Blinn);
  static_assert(enum_count<PassKind>() == kPassKindCount);
}

TEST(EnumNames, TheApiRefusesValuesOutsideTheTables) {
  HardwareConfig hw;
  hw.width = hw.height = 8;
  Context ctx(hw);
  try {
    ctx.fog_mode(static_cast<FogMode>(3));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "fog_mode: unknown fog mode value 3 (expected one of linear|exp|exp2)");
  }
  EXPECT_THROW(ctx.texture_filter(static_cast<TexFilter>(2)), Error);
  EXPECT_THROW(ctx.stencil_op_face(static_cast<Face>(2), StencilOp::Keep, StencilOp::Keep, StencilOp::Keep), Error);
  EXPECT_NO_THROW(ctx.fog_mode(FogMode::Exp2));
}

}  // namespace
}  // namespace onyx
