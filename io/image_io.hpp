// Images out through OpenImageIO (the image file module, loaded on the first write): colour buffers as PNG (8-bit) or
// EXR (float), and debugging pictures of Z buffers (grey ramp over the written range) and stencil planes (a palette per
// value). Each image is one output of an OutputFiles set (io/output_file.hpp: a regular file replaced
// whole by a rename, a FIFO or device written directly, every write checked); the forms without a
// set write and commit the one file at once.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/output_file.hpp"
#include "pipeline/api.hpp"

namespace onyx {

// The pictures the files show, 8-bit RGB, rows bottom to top (as the buffers are read back): the
// colour buffer clamped, a Z buffer's grey ramp, the stencil palette, the accumulation buffer
// clamped. The writers below write these; the viewer shows the same (onyx view's pass browser).
struct Picture {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};
Picture color_picture(const ColorImage& img);
Picture depth_picture(const DepthImage& img);
Picture stencil_picture(const StencilImage& img);
Picture accum_picture(const AccumImage& img);
// The stencil palette's colour of one value (black for 0).
void stencil_colour(uint16_t value, uint8_t rgb[3]);
void write_picture(OutputFiles& out, const std::string& path, const Picture& pic);

// Writes a colour buffer read back from the Context. The format follows the extension:
// .png (8-bit, values clamped) or .exr (32-bit float). RGB unless keep_alpha: the buffer's alpha
// is blend state (transmittance, coverage), not something a viewer should composite over white.
// Throws onyx::Error naming the file.
void write_color_image(OutputFiles& out, const std::string& path, const ColorImage& img, bool keep_alpha = false);
// Z buffer as a grey picture: ZMAX (never written) is shown dark blue, the written range is
// stretched from white (near) to black (far).
void write_depth_image(OutputFiles& out, const std::string& path, const DepthImage& img);
// Stencil planes: value 0 black, every other value its own colour from a fixed palette.
void write_stencil_image(OutputFiles& out, const std::string& path, const StencilImage& img);
// Accumulation buffer: .exr keeps the signed values; .png shows them clamped to [0, 1].
void write_accum_image(OutputFiles& out, const std::string& path, const AccumImage& img);

// The same, each image its own output, complete (or not written at all) when the call returns.
void write_color_image(const std::string& path, const ColorImage& img, bool keep_alpha = false);
void write_depth_image(const std::string& path, const DepthImage& img);
void write_stencil_image(const std::string& path, const StencilImage& img);
void write_accum_image(const std::string& path, const AccumImage& img);

// FNV-1a 64 of raw bytes, printed as 16 hex digits.
uint64_t fnv1a64(const void* data, size_t bytes);
std::string hex64(uint64_t v);

// Rows top to bottom, RGBA8, for comparisons with other images (no file involved).
std::vector<uint8_t> to_rgba8_top_down(const ColorImage& img);

}  // namespace onyx
