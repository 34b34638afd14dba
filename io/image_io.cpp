#include "io/image_io.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "io/image_module.hpp"
#include "pipeline/api.hpp"

namespace onyx {
namespace {

std::string lower_ext(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// Rows given bottom-to-top as a top-to-bottom image file, its format from the path's extension:
// encoded in memory, then one output of `out` (io/output_file.hpp says where the bytes go).
void write_file(OutputFiles& out, const std::string& path, int w, int h, int channels, OnyxImageType type,
                const void* bottom_up) {
  const std::string ext = lower_ext(path);
  if (ext != ".png" && ext != ".exr") throw Error("cannot write '" + path + "': the extension must be .png or .exr");
  const OnyxImageApi& module = detail::image_module("cannot write '" + path + "'");
  const size_t pixel_bytes =
      static_cast<size_t>(channels) * (type == ONYX_IMAGE_FLOAT ? sizeof(float) : sizeof(uint8_t));
  const size_t row_bytes = pixel_bytes * static_cast<size_t>(w);
  // Start at the last row and step backwards: the file's first row is the image's top.
  const auto* last_row = static_cast<const char*>(bottom_up) + row_bytes * static_cast<size_t>(h - 1);
  std::string bytes;
  const OnyxImageSink sink = [](void* user, const void* data, size_t size) {
    static_cast<std::string*>(user)->assign(static_cast<const char*>(data), size);
  };
  if (const char* err =
          module.encode_image(ext.c_str(), w, h, channels, type, last_row, static_cast<ptrdiff_t>(pixel_bytes),
                              -static_cast<ptrdiff_t>(row_bytes), sink, &bytes))
    throw Error("cannot write '" + path + "': " + std::string(err));
  out.write(path, bytes);
}

}  // namespace

void write_color_image(OutputFiles& out, const std::string& path, const ColorImage& img, bool keep_alpha) {
  const std::string ext = lower_ext(path);
  const size_t npix = static_cast<size_t>(img.width) * img.height;
  const int ch = keep_alpha ? 4 : 3;
  if (ext == ".exr") {
    std::vector<float> f(npix * ch);
    for (size_t i = 0; i < npix; ++i)
      for (int k = 0; k < ch; ++k)
        f[i * ch + k] = img.format == ColorFormat::RGBA8 ? static_cast<float>(img.rgba8[i * 4 + k]) / 255.0f
                                                         : img.rgba32f[i * 4 + k];
    write_file(out, path, img.width, img.height, ch, ONYX_IMAGE_FLOAT, f.data());
  } else {
    if (!keep_alpha) {
      write_picture(out, path, color_picture(img));
      return;
    }
    std::vector<uint8_t> b(npix * 4);
    for (size_t i = 0; i < npix * 4; ++i)
      b[i] = img.format == ColorFormat::RGBA8 ? img.rgba8[i] : unorm8(img.rgba32f[i]);
    write_file(out, path, img.width, img.height, 4, ONYX_IMAGE_UINT8, b.data());
  }
}

Picture depth_picture(const DepthImage& img) {
  const size_t n = img.values.size();
  const uint32_t zmax = quantize_depth(1.0, img.format);
  uint32_t lo = std::numeric_limits<uint32_t>::max(), hi = 0;
  for (uint32_t v : img.values)
    if (v != zmax) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  const double dlo = lo <= hi ? depth_to_unit(lo, img.format) : 0.0;
  const double dhi = lo <= hi ? depth_to_unit(hi, img.format) : 1.0;
  Picture pic{img.width, img.height, std::vector<uint8_t>(n * 3)};
  for (size_t i = 0; i < n; ++i) {
    uint8_t* p = &pic.rgb[3 * i];
    if (img.values[i] == zmax) {
      p[0] = 10, p[1] = 10, p[2] = 40;
      continue;
    }
    const double t = dhi > dlo ? (depth_to_unit(img.values[i], img.format) - dlo) / (dhi - dlo) : 0.0;
    const auto g = static_cast<uint8_t>(std::clamp(255.0 - 235.0 * t, 0.0, 255.0));
    p[0] = p[1] = p[2] = g;
  }
  return pic;
}

void stencil_colour(uint16_t v, uint8_t rgb[3]) {
  static const uint8_t palette[12][3] = {{230, 25, 75},  {60, 180, 75},   {255, 225, 25}, {0, 130, 200},
                                         {245, 130, 48}, {145, 30, 180},  {70, 240, 240}, {240, 50, 230},
                                         {210, 245, 60}, {250, 190, 212}, {0, 128, 128},  {170, 110, 40}};
  if (v == 0) {
    rgb[0] = rgb[1] = rgb[2] = 0;
    return;
  }
  const uint8_t* c = palette[(v - 1) % 12];
  // Values beyond the palette repeat it, darker each round, so neighbours stay distinct.
  const int round = std::min((v - 1) / 12, 3);
  for (int k = 0; k < 3; ++k) rgb[k] = static_cast<uint8_t>(c[k] * (4 - round) / 4);
}

Picture stencil_picture(const StencilImage& img) {
  const size_t n = img.values.size();
  Picture pic{img.width, img.height, std::vector<uint8_t>(n * 3)};
  for (size_t i = 0; i < n; ++i) stencil_colour(img.values[i], &pic.rgb[3 * i]);
  return pic;
}

Picture color_picture(const ColorImage& img) {
  const size_t npix = static_cast<size_t>(img.width) * img.height;
  Picture pic{img.width, img.height, std::vector<uint8_t>(npix * 3)};
  for (size_t i = 0; i < npix; ++i)
    for (int k = 0; k < 3; ++k)
      pic.rgb[i * 3 + k] = img.format == ColorFormat::RGBA8 ? img.rgba8[i * 4 + k] : unorm8(img.rgba32f[i * 4 + k]);
  return pic;
}

Picture accum_picture(const AccumImage& img) {
  const size_t npix = static_cast<size_t>(img.width) * img.height;
  Picture pic{img.width, img.height, std::vector<uint8_t>(npix * 3)};
  for (size_t i = 0; i < npix; ++i)
    for (int k = 0; k < 3; ++k) pic.rgb[i * 3 + k] = unorm8(img.values[i * 4 + k]);
  return pic;
}

void write_picture(OutputFiles& out, const std::string& path, const Picture& pic) {
  write_file(out, path, pic.width, pic.height, 3, ONYX_IMAGE_UINT8, pic.rgb.data());
}

void write_depth_image(OutputFiles& out, const std::string& path, const DepthImage& img) {
  write_picture(out, path, depth_picture(img));
}

void write_stencil_image(OutputFiles& out, const std::string& path, const StencilImage& img) {
  write_picture(out, path, stencil_picture(img));
}

void write_accum_image(OutputFiles& out, const std::string& path, const AccumImage& img) {
  if (lower_ext(path) == ".exr") {
    write_file(out, path, img.width, img.height, 4, ONYX_IMAGE_FLOAT, img.values.data());
    return;
  }
  write_picture(out, path, accum_picture(img));
}

void write_color_image(const std::string& path, const ColorImage& img, bool keep_alpha) {
  OutputFiles out;
  write_color_image(out, path, img, keep_alpha);
  out.commit();
}
void write_depth_image(const std::string& path, const DepthImage& img) {
  OutputFiles out;
  write_depth_image(out, path, img);
  out.commit();
}
void write_stencil_image(const std::string& path, const StencilImage& img) {
  OutputFiles out;
  write_stencil_image(out, path, img);
  out.commit();
}
void write_accum_image(const std::string& path, const AccumImage& img) {
  OutputFiles out;
  write_accum_image(out, path, img);
  out.commit();
}

uint64_t fnv1a64(const void* data, size_t bytes) {
  uint64_t h = 0xcbf29ce484222325ull;
  const auto* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string hex64(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::vector<uint8_t> to_rgba8_top_down(const ColorImage& img) {
  std::vector<uint8_t> out(static_cast<size_t>(img.width) * img.height * 4);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width * 4; ++x) {
      const size_t src = static_cast<size_t>(img.height - 1 - y) * img.width * 4 + x;
      out[static_cast<size_t>(y) * img.width * 4 + x] =
          img.format == ColorFormat::RGBA8 ? img.rgba8[src] : unorm8(img.rgba32f[src]);
    }
  return out;
}

}  // namespace onyx
