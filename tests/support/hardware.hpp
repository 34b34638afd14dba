// The small framebuffers the tests render into: a size, a tile size and a thread count, every
// other setting HardwareConfig's default (a test sets what it needs besides on the result).
#pragma once

#include "framebuffer/config.hpp"

namespace onyx::test {

inline HardwareConfig tiled_hw(int width, int height, int tile, int threads) {
  HardwareConfig hw;
  hw.width = width;
  hw.height = height;
  hw.tile_size = tile;
  hw.threads = threads;
  return hw;
}

}  // namespace onyx::test
