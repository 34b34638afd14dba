// Image files read through the image file module (io/image_module.hpp, loaded on first use),
// with the checks every reader here makes (the file exists and is a regular file; colour kept
// unassociated from alpha, as stored). For the readers of io/ (textures, compared images).
#pragma once

#include <string>

#include "io/image_module_abi.hpp"

namespace onyx::detail {

class ImageInputFile {
 public:
  // Throws onyx::Error starting with `what` (e.g. "load_texture: 'x.png'"): no such file, not a
  // regular file, or the reason it cannot be read (the module's when it cannot be loaded).
  ImageInputFile(const std::string& path, const std::string& what);
  ~ImageInputFile();
  ImageInputFile(const ImageInputFile&) = delete;
  ImageInputFile& operator=(const ImageInputFile&) = delete;

  const OnyxImageSpec& spec() const { return spec_; }
  // Channels [0, channels) of the first subimage as `type` (an OnyxImageType), rows top first,
  // packed; throws onyx::Error "WHAT cannot be read: REASON".
  void read(int channels, OnyxImageType type, void* data);
  void close();

 private:
  std::string what_;
  const OnyxImageApi* api_ = nullptr;
  OnyxImageInput* in_ = nullptr;
  OnyxImageSpec spec_{};
};

}  // namespace onyx::detail
