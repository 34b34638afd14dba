// Opening an image file for reading through OpenImageIO, with the checks every reader here makes
// (the file exists and is a regular file; colour kept unassociated from alpha, as stored). For
// the readers in tools/ (textures, compared images); the rest of the project sees no OIIO.
#pragma once

#include <memory>
#include <string>

#include <OpenImageIO/imageio.h>

namespace onyx {

// Throws onyx::Error starting with `what` (e.g. "load_texture: 'x.png'"): no such file, not a
// regular file, or OIIO's reason it cannot be read.
std::unique_ptr<OIIO::ImageInput> open_image_input(const std::string& path, const std::string& what);

}  // namespace onyx
