// The image file module (MODULE library onyx_oiio): io/image_module_abi.hpp's table over
// OpenImageIO, the only code of the project that includes or links it. Loaded by
// io/image_module.cpp on the first image file read or written.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "io/image_module_abi.hpp"

struct OnyxImageInput {
  std::unique_ptr<OIIO::ImageInput> in;
};

namespace {

// The reason of the calling thread's last failure: what the table's functions return.
const char* fail(std::string reason) {
  thread_local std::string last;
  last = std::move(reason);
  return last.c_str();
}

OIIO::TypeDesc type_desc(int32_t type) {
  switch (type) {
    case ONYX_IMAGE_UINT8: return OIIO::TypeDesc::UINT8;
    case ONYX_IMAGE_UINT16: return OIIO::TypeDesc::UINT16;
    case ONYX_IMAGE_FLOAT: return OIIO::TypeDesc::FLOAT;
    default: return OIIO::TypeDesc::UNKNOWN;
  }
}

int32_t image_type(const OIIO::ImageSpec& spec) {
  if (!spec.channelformats.empty()) return ONYX_IMAGE_OTHER;  // the channels differ
  if (spec.format == OIIO::TypeDesc::UINT8) return ONYX_IMAGE_UINT8;
  if (spec.format == OIIO::TypeDesc::UINT16) return ONYX_IMAGE_UINT16;
  if (spec.format == OIIO::TypeDesc::FLOAT) return ONYX_IMAGE_FLOAT;
  return ONYX_IMAGE_OTHER;
}

const char* encode_image(const char* format, int32_t width, int32_t height, int32_t channels, int32_t type,
                         const void* first_row, ptrdiff_t xstride, ptrdiff_t ystride, OnyxImageSink sink,
                         void* sink_user) {
  try {
    const OIIO::TypeDesc desc = type_desc(type);
    if (desc == OIIO::TypeDesc::UNKNOWN) return fail("unknown sample type " + std::to_string(type));
    // Into memory: where the bytes go (a temporary renamed at the end, a FIFO, standard output)
    // and checking every write of them is io/output_file's.
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    // The writer is chosen by a file name's extension; the name goes nowhere (the proxy is the file).
    const std::string name = format[0] == '.' ? std::string("image") + format : std::string(format);
    auto out = OIIO::ImageOutput::create(name, &proxy);
    if (!out) return fail(OIIO::geterror());
    if (!out->supports("ioproxy"))
      return fail(std::string("the ") + out->format_name() + " writer cannot write to memory");
    OIIO::ImageSpec spec(width, height, channels, desc);
    // The buffer's alpha is blend state, not a premultiplied coverage: OIIO must not divide the
    // colour by it when it writes PNG's unassociated alpha.
    if (channels == 4) spec.attribute("oiio:UnassociatedAlpha", 1);
    if (!out->open(name, spec)) return fail(out->geterror());
    if (!out->write_image(desc, first_row, xstride, ystride)) {
      const std::string err = out->geterror();
      out->close();
      return fail(err);
    }
    // PNG writes its last chunks, EXR its offset table, at close: a failure there is a broken file.
    if (!out->close()) return fail(out->geterror());
    sink(sink_user, bytes.data(), bytes.size());
    return nullptr;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

const char* open_input(const char* file, OnyxImageInput** in, OnyxImageSpec* spec) {
  try {
    // PNG and TIFF readers premultiply colour by alpha unless asked not to: keep the values as stored.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto opened = OIIO::ImageInput::open(file, &config);
    if (!opened) return fail(OIIO::geterror());
    const OIIO::ImageSpec& s = opened->spec();
    *spec = OnyxImageSpec{s.width, s.height, s.depth, s.nchannels, s.deep ? 1 : 0, image_type(s)};
    *in = new OnyxImageInput{std::move(opened)};
    return nullptr;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

const char* read_input(OnyxImageInput* in, int32_t channels, int32_t type, void* data) {
  try {
    const OIIO::TypeDesc desc = type_desc(type);
    if (desc == OIIO::TypeDesc::UNKNOWN) return fail("unknown sample type " + std::to_string(type));
    if (!in->in->read_image(0, 0, 0, channels, desc, data)) return fail(in->in->geterror());
    return nullptr;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

void close_input(OnyxImageInput* in) {
  if (!in) return;
  try {
    in->in->close();
  } catch (...) {
    // Closing a file only read from has nothing to report; the handle is freed regardless.
  }
  delete in;
}

constexpr OnyxImageApi kApi = {
    ONYX_IMAGE_MODULE_ABI, sizeof(OnyxImageApi), encode_image, open_input, read_input, close_input};

}  // namespace

extern "C" __attribute__((visibility("default"))) const OnyxImageApi* onyx_image_module(void) { return &kApi; }
