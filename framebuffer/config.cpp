#include "framebuffer/config.hpp"

#include <charconv>
#include <sstream>
#include <thread>

#include "framebuffer/error.hpp"

namespace onyx {
namespace {

void check_range(const char* field, int v, int lo, int hi) {
  if (v < lo || v > hi) {
    throw Error("hardware configuration: " + std::string(field) + " = " + std::to_string(v) + " is out of range [" +
                std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

int parse_int(std::string_view key, std::string_view v) {
  int out = 0;
  auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
  if (ec != std::errc() || p != v.data() + v.size()) {
    throw Error("hardware configuration: " + std::string(key) + " expects an integer, got '" + excerpt(v) + "'");
  }
  return out;
}

}  // namespace

void HardwareConfig::validate() const {
  check_range("width", width, 1, kMaxDimension);
  check_range("height", height, 1, kMaxDimension);
  check_range("color_buffers", color_buffers, 1, kMaxColorBuffers);
  check_range("depth_buffers", depth_buffers, 1, kMaxDepthBuffers);
  check_range("stencil_bits", stencil_bits, 0, kMaxStencilBits);
  check_range("subpixel_bits", subpixel_bits, 4, 8);
  check_range("tile_size", tile_size, 8, kMaxTileSize);
  check_range("threads", threads, 0, 256);
  if (!(max_shininess >= 1.0f && max_shininess <= 1.0e6f))
    throw Error("hardware configuration: max_shininess = " + std::to_string(max_shininess) +
                " is out of range [1, 1e6]");
}

void HardwareConfig::set(std::string_view key, std::string_view value) {
  auto bad = [&](const std::string& expected) {
    return Error("hardware configuration: " + std::string(key) + " expects " + expected + ", got '" + excerpt(value) +
                 "'");
  };
  if (key == "width") width = parse_int(key, value);
  else if (key == "height") height = parse_int(key, value);
  else if (key == "color_buffers") color_buffers = parse_int(key, value);
  else if (key == "depth_buffers") depth_buffers = parse_int(key, value);
  else if (key == "stencil_bits") stencil_bits = parse_int(key, value);
  else if (key == "subpixel_bits") subpixel_bits = parse_int(key, value);
  else if (key == "tile_size") tile_size = parse_int(key, value);
  else if (key == "threads") threads = parse_int(key, value);
  else if (key == "max_shininess") {
    float v = 0;
    auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
    if (ec != std::errc() || p != value.data() + value.size()) throw bad("a number");
    max_shininess = v;
  } else if (key == "color_format") {
    auto f = parse_enum<ColorFormat>(value);
    if (!f) throw bad(enum_alternatives<ColorFormat>());
    color_format = *f;
  } else if (key == "depth_format") {
    auto f = parse_enum<DepthFormat>(value);
    if (!f) throw bad(enum_alternatives<DepthFormat>());
    depth_format = *f;
  } else if (key == "accum_format") {
    auto f = parse_enum<AccumFormat>(value);
    if (!f) throw bad(enum_alternatives<AccumFormat>());
    accum_format = *f;
  } else {
    std::string known;
    for (const auto& k : keys()) known += (known.empty() ? "" : ", ") + k;
    throw Error("hardware configuration: unknown key '" + excerpt(key) + "' (known: " + known + ")");
  }
}

std::vector<std::string> HardwareConfig::keys() {
  return {"width",        "height",       "color_format",  "color_buffers", "depth_buffers", "depth_format",
          "stencil_bits", "accum_format", "subpixel_bits", "tile_size",     "threads",       "max_shininess"};
}

std::string HardwareConfig::describe() const {
  std::ostringstream s;
  s << "width=" << width << " height=" << height << " color_format=" << to_string(color_format)
    << " color_buffers=" << color_buffers << " depth_buffers=" << depth_buffers
    << " depth_format=" << to_string(depth_format) << " stencil_bits=" << stencil_bits
    << " accum_format=" << to_string(accum_format) << " subpixel_bits=" << subpixel_bits << " tile_size=" << tile_size
    << " threads=" << threads;
  char buf[32];  // shortest form that reads back to the same float (the trace header uses it)
  const auto r = std::to_chars(buf, buf + sizeof buf, max_shininess);
  s << " max_shininess=" << std::string_view(buf, static_cast<size_t>(r.ptr - buf));
  return s.str();
}

int resolved_thread_count(const HardwareConfig& hw) {
  if (hw.threads > 0) return hw.threads;
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

uint64_t tiled_pixel_count(const HardwareConfig& hw) {
  const uint64_t t = static_cast<uint64_t>(hw.tile_size);
  const uint64_t tiles_x = (static_cast<uint64_t>(hw.width) + t - 1) / t;
  const uint64_t tiles_y = (static_cast<uint64_t>(hw.height) + t - 1) / t;
  return tiles_x * tiles_y * t * t;
}

}  // namespace onyx
