// The narrow C interface between io/ and the image file module (io/oiio_module.cpp, built as the
// MODULE library onyx_oiio): the only code that links OpenImageIO. io/ loads the module with
// dlopen on the first image file it reads or writes (io/image_module.cpp), so that a program
// which reads or writes none never loads OpenImageIO's 260 shared libraries (docs/decisions.md,
// "Image files through a module loaded on first use").
//
// Plain C types only, no exceptions across it: every call returns nullptr on success or the
// reason it failed, a string owned by the module and valid until the calling thread's next call.
#pragma once

#include <cstddef>
#include <cstdint>

extern "C" {

// Raised whenever a field of OnyxImageApi or OnyxImageSpec changes meaning or place.
#define ONYX_IMAGE_MODULE_ABI 2
// The one symbol the module exports: `const OnyxImageApi* onyx_image_module(void)`.
#define ONYX_IMAGE_MODULE_ENTRY "onyx_image_module"

// Sample types of pixel data handed across (what a file stores is converted to it).
enum OnyxImageType : int32_t {
  ONYX_IMAGE_UINT8 = 0,
  ONYX_IMAGE_UINT16 = 1,
  ONYX_IMAGE_FLOAT = 2,
  ONYX_IMAGE_OTHER = 3
};

// What a file opened for reading holds (its first subimage).
struct OnyxImageSpec {
  int32_t width, height, depth, nchannels;
  int32_t deep;    // 1 for a deep image (several samples a pixel)
  int32_t format;  // OnyxImageType of every channel; ONYX_IMAGE_OTHER for any other or mixed types
};

struct OnyxImageInput;  // an open file, owned by the module

// Receives an encoded file's bytes (OnyxImageApi::encode_image).
typedef void (*OnyxImageSink)(void* user, const void* data, size_t size);

struct OnyxImageApi {
  uint32_t abi_version;  // ONYX_IMAGE_MODULE_ABI of the module's build
  uint32_t size;         // sizeof(OnyxImageApi) of the module's build
  // Encodes an image of `channels` samples of `type` a pixel in the file format `format` names
  // (".png", ".exr": an extension, or a file name ending in one), rows top first; the first row
  // starts at `first_row` and the next pixel and row are `xstride` and `ystride` bytes on (either
  // may be negative). An alpha fourth channel is written as it is (unassociated), never divided
  // into the colour. The file's bytes, complete (the writer closed without error), are handed to
  // `sink` once, valid only during that call; the caller writes them where they go (io/output_file).
  const char* (*encode_image)(const char* format, int32_t width, int32_t height, int32_t channels, int32_t type,
                              const void* first_row, ptrdiff_t xstride, ptrdiff_t ystride, OnyxImageSink sink,
                              void* sink_user);
  // Opens `file` for reading with alpha kept unassociated (as stored); *in is set only on success.
  const char* (*open_input)(const char* file, OnyxImageInput** in, OnyxImageSpec* spec);
  // Reads channels [0, channels) of every pixel as `type`, rows top first, packed.
  const char* (*read_input)(OnyxImageInput* in, int32_t channels, int32_t type, void* data);
  // Closes and frees the file (nullptr is ignored).
  void (*close_input)(OnyxImageInput* in);
};

typedef const OnyxImageApi* (*OnyxImageModuleEntry)(void);

}  // extern "C"
