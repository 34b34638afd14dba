#include "pipeline/trace.hpp"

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

std::vector<std::string> split_trace_line(std::string_view line, const std::string& where) {
  std::vector<std::string> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size()) break;
    std::string w;
    if (line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < line.size()) {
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
          w.push_back(e == 'n' ? '\n' : e);
        } else {
          w.push_back(c);
        }
      }
      if (!closed) throw Error(where + ": unterminated string");
    } else {
      while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') w.push_back(line[i++]);
    }
    words.push_back(std::move(w));
  }
  return words;
}

}  // namespace onyx
