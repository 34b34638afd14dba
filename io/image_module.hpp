// The image file module, loaded on first use: the readers and writers of io/ reach OpenImageIO
// only through it, so that a program start loads none of OpenImageIO's dependency tree
// (docs/decisions.md, "Image files through a module loaded on first use").
#pragma once

#include <string>

#include "io/image_module_abi.hpp"

namespace onyx {

// The path the module is loaded from: $ONYX_OIIO_MODULE when set and not empty, else the
// module's place relative to the running executable (io/image_module.cpp says how a build tree
// and an install agree on it). Throws onyx::Error when the executable's path cannot be read.
std::string image_module_path();

namespace detail {

// The module's table, loaded (dlopen) by the first call of the process and kept for its life;
// later calls return it at once. Thread-safe. When the module is missing or broken (no such
// file, not a loadable library, a dependency missing, no entry point, another ABI version)
// every call throws onyx::Error "CONTEXT: ..." naming the path and dlerror()'s reason.
const OnyxImageApi& image_module(const std::string& context);

}  // namespace detail
}  // namespace onyx
