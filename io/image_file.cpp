#include "io/image_file.hpp"

#include <filesystem>
#include <system_error>

#include "io/image_module.hpp"
#include "pipeline/api.hpp"

namespace onyx::detail {

ImageInputFile::ImageInputFile(const std::string& path, const std::string& what) : what_(what) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(what + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(what + " is not a regular file");
  api_ = &image_module(what + " cannot be read");
  if (const char* err = api_->open_input(path.c_str(), &in_, &spec_)) throw Error(what + " cannot be read: " + err);
}

ImageInputFile::~ImageInputFile() { close(); }

void ImageInputFile::read(int channels, OnyxImageType type, void* data) {
  if (!in_) throw Error(what_ + " cannot be read: the file is closed");
  if (const char* err = api_->read_input(in_, channels, type, data)) throw Error(what_ + " cannot be read: " + err);
}

void ImageInputFile::close() {
  if (in_) api_->close_input(in_);
  in_ = nullptr;
}

}  // namespace onyx::detail
