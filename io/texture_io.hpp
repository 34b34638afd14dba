// Textures in from image files through OpenImageIO, and a checkerboard for tests and demos.
#pragma once

#include <cstdint>
#include <string>

#include "pipeline/api.hpp"

namespace onyx {

// Reads the first subimage of an image file as an RGBA8 texture, row 0 at the bottom (the file's
// last row). Channels: 1 = grey (g, g, g, 1), 2 = grey + alpha (g, g, g, a), 3 = RGB (A = 1),
// 4 or more = the first four as RGBA. Alpha is read unassociated (straight), as GL textures hold
// it; deeper formats are converted to 8 bits by OpenImageIO (round to nearest). Throws
// onyx::Error naming the file if it is missing or unreadable, or if its size is zero, a volume,
// or more than kMaxTextureSize a side.
Texture load_texture(const std::string& path);

// w x h texels in square cells of `cell` texels, cell (0, 0) (bottom left) is `a`, its
// neighbours `b`: texel (i, j) = ((i / cell + j / cell) odd) ? b : a. Colours are packed RGBA8
// (byte 0 = R). Throws onyx::Error for a size outside [1, kMaxTextureSize] or cell < 1.
Texture make_checker_texture(int w, int h, int cell, uint32_t a, uint32_t b);

}  // namespace onyx
