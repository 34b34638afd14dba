// The command trace (docs/trace.md): a line-oriented text file, a header with the hardware
// configuration and then one Context call per line, self-contained. Numbers are written in the
// shortest form that reads back to the same bits (std::to_chars), so a replay is bit-exact.
#pragma once

#include <charconv>
#include <cstdint>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "framebuffer/config.hpp"
#include "framebuffer/enums.hpp"
#include "pipeline/stats.hpp"
#include "raster/fog.hpp"
#include "raster/texture.hpp"

namespace onyx {

struct VertexInput;
struct Material;
struct ColorImage;

constexpr std::string_view kTraceMagic = "onyx-trace";
constexpr int kTraceVersion = 1;

class TraceWriter {
 public:
  explicit TraceWriter(std::ostream& out) : out_(out) {}
  void header(const HardwareConfig& hw);

  template <typename... Args>
  void call(std::string_view name, const Args&... args) {
    out_ << name;
    (put(args), ...);
    out_ << '\n';
  }
  void flush() { out_.flush(); }

 private:
  template <typename T>
  void put_number(T v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out_ << ' ';
    out_.write(buf, r.ptr - buf);
  }
  void put(int v) { put_number(v); }
  void put(unsigned v) { put_number(v); }
  void put(unsigned long v) { put_number(v); }
  void put(unsigned long long v) { put_number(v); }
  void put(bool v) { out_ << (v ? " 1" : " 0"); }
  void put(float v) { put_number(v); }
  void put(double v) { put_number(v); }
  void put(std::string_view s);
  void put(const std::string& s) { put(std::string_view(s)); }
  void put(const char* s) { put(std::string_view(s)); }
  void put(const glm::vec3& v) { put(v.x), put(v.y), put(v.z); }
  void put(const glm::vec4& v) { put(v.x), put(v.y), put(v.z), put(v.w); }
  void put(const glm::mat4& m) {
    for (int c = 0; c < 4; ++c) put(m[c]);
  }
  void put(const glm::dmat3& m) {
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) put(m[c][r]);
  }
  template <NamedEnum E>  // by its name table (framebuffer/enum_names.hpp)
  void put(E e) {
    out_ << ' ' << to_string(e);
  }
  void put(const VertexInput& v);
  void put(const Material& m);
  void put(const Texture& t);
  void put(const ColorImage& img);
  void put(std::span<const uint32_t> indices);

  std::ostream& out_;
};

// The limits of a trace's text (docs/trace.md "Limits"). A line holds a whole draw's geometry
// inline, so it may be long; a word is a number, a name or a quoted string; the two header lines
// are a few hundred bytes. Each is refused as soon as it is longer (a replay reads no further),
// naming the line and the limit.
inline constexpr size_t kMaxTraceLineBytes = size_t{1} << 30;
inline constexpr size_t kMaxTraceWordBytes = size_t{64} << 10;
inline constexpr size_t kMaxTraceHeaderLineBytes = size_t{64} << 10;

// The words of one line, one at a time, without copying the line: bare words, or "quoted
// strings" with \", \\ and \n escapes. Throws onyx::Error with `where` ("file:line") on an
// unterminated string, a bad escape, or a word longer than kMaxTraceWordBytes.
class TraceWords {
 public:
  TraceWords(std::string_view line, std::string where) : line_(line), where_(std::move(where)) {}
  // The next word (a quoted string unescaped: valid until the next call), or false at the end.
  bool next(std::string_view& word);
  // The words from here to the end of the line, counted (each checked as next() checks it).
  size_t count() const;

 private:
  std::string_view line_;
  size_t pos_ = 0;
  std::string where_;
  std::string text_;  // the last quoted string, unescaped
};

// One line split into words, as TraceWords reads them.
std::vector<std::string> split_trace_line(std::string_view line, const std::string& where);

}  // namespace onyx
