#include "pipeline/trace.hpp"

#include <algorithm>

#include "framebuffer/error.hpp"
#include "pipeline/context.hpp"

namespace onyx {

// Texels inline, as packed RGBA8 integers: the trace stays one self-contained file.
void TraceWriter::put(const Texture& t) {
  put(t.width), put(t.height);
  for (uint32_t texel : t.texels) put(texel);
}

// draw_pixels images inline: width, height, format, then per pixel a packed RGBA8 integer (as
// texels) or four floats (RGBA32F, each in the shortest form that reads back to its bits).
void TraceWriter::put(const ColorImage& img) {
  put(img.width), put(img.height), put(img.format);
  if (img.format == ColorFormat::RGBA8) {
    for (size_t i = 0; i + 3 < img.rgba8.size(); i += 4)
      put(static_cast<unsigned>(img.rgba8[i] | (img.rgba8[i + 1] << 8) | (img.rgba8[i + 2] << 16) |
                                (static_cast<unsigned>(img.rgba8[i + 3]) << 24)));
  } else {
    for (float v : img.rgba32f) put(v);
  }
}

void TraceWriter::put(const Material& m) {
  put(m.emission), put(m.ambient), put(m.diffuse), put(m.specular), put(m.shininess), put(m.roughness);
}

void TraceWriter::header(const HardwareConfig& hw) {
  out_ << kTraceMagic << ' ' << kTraceVersion << '\n';
  out_ << "hw " << hw.describe() << '\n';
}

void TraceWriter::put(std::string_view s) {
  out_ << " \"";
  for (char c : s) {
    if (c == '"' || c == '\\') out_ << '\\';
    if (c == '\n') {
      out_ << "\\n";
      continue;
    }
    out_ << c;
  }
  out_ << '"';
}

void TraceWriter::put(const VertexInput& v) {
  put(static_cast<unsigned long>(v.positions.size()));
  put(!v.normals.empty());
  put(!v.colors.empty());
  put(!v.texcoords.empty());
  for (const auto& p : v.positions) put(p);
  for (const auto& n : v.normals) put(n);
  for (const auto& c : v.colors) put(c);
  for (const auto& t : v.texcoords) put(t);
}

void TraceWriter::put(std::span<const uint32_t> indices) {
  put(static_cast<unsigned long>(indices.size()));
  for (uint32_t i : indices) put(i);
}

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// The word that starts at line[i] (not a space): returns the index after it. A quoted string is
// unescaped into *text when text is given; a bare word is line[i, returned index). A word is
// refused as soon as it is longer than the limit (an unterminated string is not read to the end
// of a long line first).
size_t scan_word(std::string_view line, size_t i, std::string* text, const std::string& where) {
  const size_t begin = i, end = std::min(line.size(), begin + kMaxTraceWordBytes + 1);
  auto too_long = [&] {
    size_t j = begin;  // the whole word's length, for the message
    while (j < line.size() && (line[begin] == '"' || !is_space(line[j]))) ++j;
    throw Error(where + ": the word '" + excerpt(line.substr(begin, j - begin)) + "' is longer than " +
                std::to_string(kMaxTraceWordBytes) + " bytes, the most a trace word may have");
  };
  if (line[i] == '"') {
    ++i;
    bool closed = false;
    while (i < end) {
      const char c = line[i++];
      if (c == '"') {
        closed = true;
        break;
      }
      if (c == '\\' && i < line.size()) {
        const char e = line[i++];
        if (e != 'n' && e != '"' && e != '\\')
          throw Error(where + ": bad escape '\\" + std::string(1, e) +
                      "' in a string (the escapes are \\\", \\\\ and \\n)");
        if (text) text->push_back(e == 'n' ? '\n' : e);
      } else if (text) {
        text->push_back(c);
      }
    }
    if (!closed) {
      if (i >= end && end < line.size()) too_long();
      throw Error(where + ": unterminated string");
    }
  } else {
    while (i < end && !is_space(line[i])) ++i;
  }
  if (i - begin > kMaxTraceWordBytes) too_long();
  return i;
}

}  // namespace

bool TraceWords::next(std::string_view& word) {
  while (pos_ < line_.size() && is_space(line_[pos_])) ++pos_;
  if (pos_ >= line_.size()) return false;
  const size_t begin = pos_;
  if (line_[pos_] == '"') {
    text_.clear();
    pos_ = scan_word(line_, pos_, &text_, where_);
    word = text_;
  } else {
    pos_ = scan_word(line_, pos_, nullptr, where_);
    word = line_.substr(begin, pos_ - begin);
  }
  return true;
}

size_t TraceWords::count() const {
  size_t n = 0;
  for (size_t i = pos_;;) {
    while (i < line_.size() && is_space(line_[i])) ++i;
    if (i >= line_.size()) return n;
    i = scan_word(line_, i, nullptr, where_);
    ++n;
  }
}

std::vector<std::string> split_trace_line(std::string_view line, const std::string& where) {
  std::vector<std::string> words;
  TraceWords reader(line, where);
  for (std::string_view w; reader.next(w);) words.emplace_back(w);
  return words;
}

}  // namespace onyx
