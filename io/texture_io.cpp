#include "io/texture_io.hpp"

#include <vector>

#include "io/image_file.hpp"
#include "pipeline/api.hpp"

namespace onyx {

Texture load_texture(const std::string& path) {
  const std::string what = "load_texture: '" + path + "'";
  detail::ImageInputFile in(path, what);
  const OnyxImageSpec& spec = in.spec();
  const std::string size = std::to_string(spec.width) + "x" + std::to_string(spec.height);
  if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1)
    throw Error(what + " is empty (size " + size + ", " + std::to_string(spec.nchannels) + " channels)");
  if (spec.depth > 1) throw Error(what + " is a volume image; textures are 2D");
  if (spec.width > kMaxTextureSize || spec.height > kMaxTextureSize)
    throw Error(what + ": size " + size + " exceeds the texture limit of " + std::to_string(kMaxTextureSize) +
                " texels a side");

  const int nc = spec.nchannels, w = spec.width, h = spec.height;
  const int keep = nc < 4 ? nc : 4;  // channels read
  std::vector<uint8_t> pix(static_cast<size_t>(w) * h * keep);
  in.read(keep, ONYX_IMAGE_UINT8, pix.data());
  in.close();

  Texture tex;
  tex.width = w;
  tex.height = h;
  tex.texels.resize(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    // File row y (top first) is texture row h - 1 - y (bottom first).
    const uint8_t* row = pix.data() + static_cast<size_t>(y) * w * keep;
    uint32_t* dst = tex.texels.data() + static_cast<size_t>(h - 1 - y) * w;
    for (int x = 0; x < w; ++x) {
      const uint8_t* p = row + static_cast<size_t>(x) * keep;
      uint32_t r, g, b, a = 255;
      if (keep <= 2) {
        r = g = b = p[0];
        if (keep == 2) a = p[1];
      } else {
        r = p[0], g = p[1], b = p[2];
        if (keep == 4) a = p[3];
      }
      dst[x] = r | (g << 8) | (b << 16) | (a << 24);
    }
  }
  return tex;
}

Texture make_checker_texture(int w, int h, int cell, uint32_t a, uint32_t b) {
  if (w < 1 || h < 1 || w > kMaxTextureSize || h > kMaxTextureSize)
    throw Error("make_checker_texture: size " + std::to_string(w) + "x" + std::to_string(h) + " is outside [1, " +
                std::to_string(kMaxTextureSize) + "] a side");
  if (cell < 1) throw Error("make_checker_texture: cell size " + std::to_string(cell) + " must be at least 1");
  Texture tex;
  tex.width = w;
  tex.height = h;
  tex.texels.resize(static_cast<size_t>(w) * h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) tex.texels[static_cast<size_t>(j) * w + i] = ((i / cell + j / cell) & 1) ? b : a;
  return tex;
}

}  // namespace onyx
