// One name table per enum. An enum that has names (in traces, stats JSON, --set and --hw values)
// declares them once, next to itself, as a constexpr table of {value, name} pairs and a hook
// that returns it (found by argument-dependent lookup):
//
//   enum class ShadowMethod : uint8_t { Capped, ZPass, ZFail };
//   inline constexpr EnumName<ShadowMethod> kShadowMethodNames[]{
//       {ShadowMethod::Capped, "capped"}, {ShadowMethod::ZPass, "zpass"}, {ShadowMethod::ZFail, "zfail"}};
//   constexpr EnumNames<ShadowMethod> enum_names(ShadowMethod) { return {kShadowMethodNames}; }
//
// Everything else comes from the table: to_string(e) (the name, "?" for a value not in it),
// parse_enum<E>(text), is_valid(e) (for a value given as an integer through the API or a cast),
// enum_values<E>() and the lists for help texts and messages, enum_name_list<E>() "a|b|c" and
// enum_alternatives<E>() "a, b or c". The table order is the order of the lists.
//
// The first name of an entry is the one written; `aliases` are other spellings parse_enum
// accepts (space-separated, never written). How text is compared is the table's NameMatch:
// exact by default; the framebuffer units' GL and dissertation names ignore case and the
// separators '_', '-' and ' ' ("zf_less" is LESS).
//
// The bottom layer (framebuffer/): every layer may name its enums with it.
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

namespace onyx {

enum class NameMatch : uint8_t {
  Exact,       // byte for byte
  IgnoreCase,  // ASCII letters without case
  Loose,       // without case, and '_', '-', ' ' skipped
};

template <typename E>
struct EnumName {
  E value;
  std::string_view name;          // what to_string writes
  std::string_view aliases = {};  // other spellings parse_enum accepts, space-separated
};

template <typename E>
struct EnumNames {
  std::span<const EnumName<E>> entries;
  NameMatch match = NameMatch::Exact;
};

// An enum with a name table: enum_names(E) returns it.
template <typename E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  { enum_names(e) } -> std::same_as<EnumNames<E>>;
};

namespace detail {

constexpr char fold_case(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

constexpr bool same_name(std::string_view a, std::string_view b, NameMatch m) {
  if (m == NameMatch::Exact) return a == b;
  const auto skipped = [m](char c) { return m == NameMatch::Loose && (c == '_' || c == '-' || c == ' '); };
  size_t i = 0, j = 0;
  while (true) {
    while (i < a.size() && skipped(a[i])) ++i;
    while (j < b.size() && skipped(b[j])) ++j;
    if (i == a.size() || j == b.size()) return i == a.size() && j == b.size();
    if (fold_case(a[i]) != fold_case(b[j])) return false;
    ++i, ++j;
  }
}

// Calls f on the name and on every alias of an entry until f returns true.
template <typename E, typename F>
constexpr bool any_spelling(const EnumName<E>& n, F f) {
  if (f(n.name)) return true;
  std::string_view rest = n.aliases;
  while (!rest.empty()) {
    const size_t space = rest.find(' ');
    const std::string_view alias = rest.substr(0, space);
    if (!alias.empty() && f(alias)) return true;
    if (space == std::string_view::npos) break;
    rest.remove_prefix(space + 1);
  }
  return false;
}

// A table is well formed when no value appears twice and no spelling of one entry matches a
// spelling of another (checked at compile time wherever a table is used).
template <typename E>
constexpr bool well_formed(EnumNames<E> t) {
  for (size_t i = 0; i < t.entries.size(); ++i)
    for (size_t j = i + 1; j < t.entries.size(); ++j) {
      if (t.entries[i].value == t.entries[j].value) return false;
      const bool clash = any_spelling(t.entries[i], [&](std::string_view a) {
        return any_spelling(t.entries[j], [&](std::string_view b) { return same_name(a, b, t.match); });
      });
      if (clash) return false;
    }
  return !t.entries.empty();
}

template <NamedEnum E>
constexpr EnumNames<E> checked_names() {
  static_assert(well_formed(enum_names(E{})), "an enum name table repeats a value or a name");
  return enum_names(E{});
}

}  // namespace detail

template <NamedEnum E>
constexpr bool is_valid(E e) {
  for (const EnumName<E>& n : detail::checked_names<E>().entries)
    if (n.value == e) return true;
  return false;
}

template <NamedEnum E>
constexpr std::string_view to_string(E e) {
  for (const EnumName<E>& n : detail::checked_names<E>().entries)
    if (n.value == e) return n.name;
  return "?";
}

template <NamedEnum E>
constexpr std::optional<E> parse_enum(std::string_view text) {
  constexpr EnumNames<E> t = detail::checked_names<E>();
  for (const EnumName<E>& n : t.entries)
    if (detail::any_spelling(n, [&](std::string_view s) { return detail::same_name(s, text, t.match); }))
      return n.value;
  return std::nullopt;
}

template <NamedEnum E>
constexpr size_t enum_count() {
  return detail::checked_names<E>().entries.size();
}

// Every value of the table, in its order.
template <NamedEnum E>
constexpr std::array<E, enum_count<E>()> enum_values() {
  std::array<E, enum_count<E>()> out{};
  for (size_t i = 0; i < out.size(); ++i) out[i] = detail::checked_names<E>().entries[i].value;
  return out;
}

// The names joined by sep: "a|b|c" (help texts, usage lines).
template <NamedEnum E>
std::string enum_name_list(std::string_view sep = "|") {
  std::string s;
  for (const EnumName<E>& n : detail::checked_names<E>().entries) {
    if (!s.empty()) s += sep;
    s += n.name;
  }
  return s;
}

// "a, b or c" (error messages: "expected a, b or c, got 'x'"); "a, b and c" with "and".
inline std::string alternatives(std::span<const std::string_view> names, std::string_view conjunction = "or") {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) {
      if (i + 1 == names.size()) s.append(" ").append(conjunction).append(" ");
      else s += ", ";
    }
    s += names[i];
  }
  return s;
}

template <NamedEnum E>
std::string enum_alternatives() {
  std::array<std::string_view, enum_count<E>()> names{};
  for (size_t i = 0; i < names.size(); ++i) names[i] = detail::checked_names<E>().entries[i].name;
  return alternatives(names);
}

}  // namespace onyx
