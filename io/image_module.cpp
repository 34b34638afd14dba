#include "io/image_module.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "pipeline/api.hpp"

#ifndef ONYX_OIIO_MODULE_FROM_EXE
#error "ONYX_OIIO_MODULE_FROM_EXE (the module's path from the executable's directory) comes from io/CMakeLists.txt"
#endif

namespace onyx {
namespace {

struct Loaded {
  const OnyxImageApi* api = nullptr;
  std::string error;  // why api is null
};

Loaded load() {
  std::string path;
  try {
    path = image_module_path();
  } catch (const Error& e) {
    return {nullptr, e.what()};
  }
  const std::string what = "the image file module '" + path + "' ";
  const std::string hint = " (ONYX_OIIO_MODULE names the module to load)";
  // RTLD_NOW: a module with an unresolved symbol fails here, with dlerror()'s reason, rather
  // than at its first call. RTLD_LOCAL: OpenImageIO's symbols stay out of the program's scope.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* reason = dlerror();
    return {nullptr, what + "cannot be loaded: " + (reason ? reason : "unknown reason") + hint};
  }
  dlerror();  // clear, so that a null entry point is told from a failed dlsym
  auto entry = reinterpret_cast<OnyxImageModuleEntry>(dlsym(handle, ONYX_IMAGE_MODULE_ENTRY));
  if (!entry) {
    const char* reason = dlerror();
    const std::string r = reason ? reason : "the entry point is null";
    dlclose(handle);
    return {nullptr, what + "is not an onyx image module: " + r + hint};
  }
  const OnyxImageApi* api = entry();
  if (!api || api->abi_version != ONYX_IMAGE_MODULE_ABI || api->size != sizeof(OnyxImageApi)) {
    const std::string got =
        api ? "interface version " + std::to_string(api->abi_version) + " (" + std::to_string(api->size) + " bytes)"
            : "no interface";
    dlclose(handle);
    return {nullptr, what + "has " + got + "; this program needs version " + std::to_string(ONYX_IMAGE_MODULE_ABI) +
                         " (" + std::to_string(sizeof(OnyxImageApi)) + " bytes): rebuild it with the program" + hint};
  }
  // Never closed: OpenImageIO keeps threads and caches until the process exits.
  return {api, ""};
}

}  // namespace

// The one place that says where the module is. The build tree and an install share one rule:
// the module lies at ONYX_OIIO_MODULE_FROM_EXE from the executable's directory, a relative path
// io/CMakeLists.txt computes from GNUInstallDirs (from <bindir> to <libdir>/onyx/onyx_oiio.so,
// "../lib/onyx/onyx_oiio.so" by default). The build tree writes the module there beside build/bin
// (build/lib/onyx/); an install (issue 19: install(TARGETS onyx_oiio LIBRARY DESTINATION
// ${CMAKE_INSTALL_LIBDIR}/onyx)) puts bin/onyx and the module in the same places under its prefix,
// so a moved prefix still works. A program outside <bindir> (examples built against an install)
// sets ONYX_OIIO_MODULE; /proc/self/exe is read through symbolic links, so a link to onyx works.
std::string image_module_path() {
  if (const char* env = std::getenv("ONYX_OIIO_MODULE"); env && *env) return env;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec)
    throw Error(
        "the image file module cannot be found: the running executable's path (/proc/self/exe) cannot be read (" +
        ec.message() + "); set ONYX_OIIO_MODULE to the module's path");
  const std::filesystem::path beside = (exe.parent_path() / ONYX_OIIO_MODULE_FROM_EXE).lexically_normal();
  // A program of its own linked against the libraries (examples/, the Python module) is not in
  // onyx's bin/: the module of the build tree, or of the configured install, when there is one.
  if (!std::filesystem::exists(beside, ec))
    for (const char* other : {ONYX_OIIO_MODULE_BUILD, ONYX_OIIO_MODULE_INSTALL})
      if (std::filesystem::exists(other, ec)) return other;
  return beside.string();
}

const OnyxImageApi& detail::image_module(const std::string& context) {
  static const Loaded loaded = load();  // once per process, thread-safe (a function-local static)
  if (!loaded.api) throw Error(context + ": " + loaded.error);
  return *loaded.api;
}

}  // namespace onyx
