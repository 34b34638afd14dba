// Reading one pixel of an RGBA8 image read back (ColorImage::rgba8, rows bottom to top): its four
// bytes as one word, R in the low byte (the layout pack8 in framebuffer/units.hpp packs).
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

namespace onyx::test {

inline uint32_t rgba8_word(const std::vector<uint8_t>& rgba8, int width, int x, int y) {
  uint32_t v;
  std::memcpy(&v, &rgba8[4 * (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x))], 4);
  return v;
}

}  // namespace onyx::test
