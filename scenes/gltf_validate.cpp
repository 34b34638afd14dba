#include "scenes/gltf_validate.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string_view>

#include <nlohmann/json.hpp>

#include "pipeline/api.hpp"

namespace onyx {

namespace {

using json = nlohmann::json;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
// The Khronos validator's tolerances (glTF-Validator): |length - 1| of a unit vector.
constexpr double kUnitVec3Tolerance = 0.00674;
constexpr double kUnitQuatTolerance = 0.00769;
// A node matrix whose normalized columns' dot products exceed this is sheared (not TRS).
constexpr double kShearTolerance = 2.5e-4;
// A scale below this (a node's or a world transform's axis length) is taken as zero: the float
// matrices downstream keep nothing of such an axis, and a camera or light's direction is lost.
constexpr double kMinScale = 1e-30;
constexpr double kMaxFloat = 3.0e38;

std::string idx(const std::string& a, size_t i) { return a + "[" + std::to_string(i) + "]"; }
std::string dot(const std::string& jp, const std::string& key) { return jp.empty() ? key : jp + "." + key; }
std::string quote(const std::string& s, size_t n = 60) {
  return "'" + (s.size() > n ? s.substr(0, n) + "..." : s) + "'";
}
// A size for a message: bytes, KiB or MiB, rounded to the nearest.
std::string mib(uint64_t bytes) {
  if (bytes < 10 * 1024) return std::to_string(bytes) + " bytes";
  if (bytes < 10 * 1024 * 1024) return std::to_string((bytes + 512) >> 10) + " KiB";
  return std::to_string((bytes + (uint64_t{1} << 19)) >> 20) + " MiB";
}
// A number for a message: integral values without a fraction part, others as JSON writes them.
std::string num(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<int64_t>(v));
  return json(v).dump();
}
uint64_t sat_add(uint64_t a, uint64_t b) {
  uint64_t r;
  return __builtin_add_overflow(a, b, &r) ? std::numeric_limits<uint64_t>::max() : r;
}
uint64_t sat_mul(uint64_t a, uint64_t b) {
  uint64_t r;
  return __builtin_mul_overflow(a, b, &r) ? std::numeric_limits<uint64_t>::max() : r;
}

// "an object", "the string 'bright'", "the number -1": what a wrong value is, for messages.
std::string describe(const json& v) {
  switch (v.type()) {
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "the string " + quote(v.get_ref<const std::string&>(), 40);
    case json::value_t::boolean: return v.get<bool>() ? "true" : "false";
    case json::value_t::null: return "null";
    default: return "the number " + v.dump();
  }
}

// ---- files ----

std::string file_kind(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

// The whole scene file: a regular file or a FIFO (read up to the limit); anything else refused.
std::vector<unsigned char> read_scene_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw Error(path + ": cannot open the file: " + std::strerror(errno));
  const bool regular = S_ISREG(st.st_mode);
  if (!regular && !S_ISFIFO(st.st_mode)) throw Error(path + ": is " + file_kind(st.st_mode) + ", not a glTF file");
  if (regular && static_cast<uint64_t>(st.st_size) > kMaxGltfFileBytes) {
    throw Error(path + ": the file has " + std::to_string(st.st_size) + " bytes, more than onyx's limit of " +
                mib(kMaxGltfFileBytes) + " for a glTF file");
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(path + ": cannot open the file: " + std::strerror(errno));
  std::vector<unsigned char> out;
  if (regular) out.reserve(static_cast<size_t>(st.st_size));
  unsigned char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw Error(path + ": cannot read the file: " + std::strerror(e));
    }
    if (n == 0) break;
    out.insert(out.end(), buf, buf + n);
    if (out.size() > kMaxGltfFileBytes) {
      ::close(fd);
      throw Error(path + ": more than onyx's limit of " + mib(kMaxGltfFileBytes) + " for a glTF file");
    }
  }
  ::close(fd);
  return out;
}

struct FileStat {
  bool exists = false;
  bool regular = false;
  uint64_t size = 0;
  std::string kind;  // when not regular
  std::string error;
};

FileStat stat_file(const std::string& p) {
  FileStat f;
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) {
    f.error = std::strerror(errno);
    return f;
  }
  f.exists = true;
  f.regular = S_ISREG(st.st_mode);
  f.size = static_cast<uint64_t>(st.st_size);
  if (!f.regular) f.kind = file_kind(st.st_mode);
  return f;
}

// Reads n bytes at off of a file; returns how many were read.
size_t read_at(const std::string& p, uint64_t off, unsigned char* out, size_t n) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  size_t got = 0;
  while (got < n) {
    const ssize_t r = ::pread(fd, out + got, n - got, static_cast<off_t>(off + got));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    got += static_cast<size_t>(r);
  }
  ::close(fd);
  return got;
}

// ---- GLB ----

struct Glb {
  size_t json_offset = 0, json_length = 0;
  bool has_bin = false;
  size_t bin_offset = 0, bin_length = 0;
};

uint32_t u32le(const unsigned char* p) {
  return uint32_t{p[0]} | (uint32_t{p[1]} << 8) | (uint32_t{p[2]} << 16) | (uint32_t{p[3]} << 24);
}

// The container of glTF 2.0 section 4.4: a 12-byte header, a JSON chunk, an optional BIN chunk
// (second), chunks of other types skipped; every length within the file.
Glb parse_glb(const std::vector<unsigned char>& b, const std::string& path) {
  const std::string where = path + ": GLB: ";
  if (b.size() < 12)
    throw Error(where + "the file has " + std::to_string(b.size()) + " bytes, less than the header's 12");
  const uint32_t version = u32le(&b[4]), length = u32le(&b[8]);
  if (version != 2) {
    throw Error(where + "the header's version is " + std::to_string(version) + "; onyx reads GLB version 2 (glTF 2.0)");
  }
  if (length != b.size()) {
    throw Error(where + "the header's length is " + std::to_string(length) + " bytes, but the file has " +
                std::to_string(b.size()));
  }
  Glb g;
  size_t at = 12;
  int chunk = 0;
  bool seen_json = false;
  while (at < b.size()) {
    const std::string cn = "chunk " + std::to_string(chunk) + " (at byte " + std::to_string(at) + ")";
    if (b.size() - at < 8) throw Error(where + cn + ": the file ends inside the chunk's 8-byte header");
    const uint32_t clen = u32le(&b[at]), ctype = u32le(&b[at + 4]);
    if (clen > b.size() - at - 8) {
      throw Error(where + cn + ": its length " + std::to_string(clen) + " runs past the end of the file (" +
                  std::to_string(b.size() - at - 8) + " bytes remain)");
    }
    if (clen % 4 != 0) throw Error(where + cn + ": its length " + std::to_string(clen) + " is not a multiple of 4");
    const bool is_json = ctype == 0x4E4F534Au, is_bin = ctype == 0x004E4942u;
    if (chunk == 0 && !is_json) throw Error(where + "the first chunk must be the JSON chunk (type 0x4E4F534A)");
    if (is_json && seen_json) throw Error(where + cn + ": a second JSON chunk");
    if (is_bin && (chunk != 1)) throw Error(where + cn + ": the BIN chunk must be the second chunk");
    if ((is_json || is_bin) && clen == 0)
      throw Error(where + cn + ": an empty " + (is_json ? "JSON" : "BIN") + " chunk");
    if (is_json) {
      seen_json = true;
      g.json_offset = at + 8;
      g.json_length = clen;
    } else if (is_bin) {
      g.has_bin = true;
      g.bin_offset = at + 8;
      g.bin_length = clen;
    }
    at += 8 + size_t{clen};
    ++chunk;
  }
  if (!seen_json) throw Error(where + "the file has no JSON chunk");
  return g;
}

// ---- JSON ----

// Nesting depth by a plain scan: '[' and '{' outside strings (escapes respected).
void check_nesting(const unsigned char* p, size_t n, size_t base, const std::string& path) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = p[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxGltfJsonDepth) {
        throw Error(path + ": glTF parse error: the JSON nests deeper than " + std::to_string(kMaxGltfJsonDepth) +
                    " levels at byte " + std::to_string(base + i) +
                    " (glTF itself needs fewer than 10; refused before parsing)");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

std::string without_prefix(const std::string& what) {
  const size_t e = what.find("] ");
  return what.rfind("[json.exception", 0) == 0 && e != std::string::npos ? what.substr(e + 2) : what;
}

json parse_json(const unsigned char* p, size_t n, size_t base, const std::string& path) {
  try {
    return json::parse(p, p + n);
  } catch (const json::parse_error& e) {
    throw Error(path + ": glTF parse error: invalid JSON at byte " + std::to_string(base + e.byte) + ": " +
                without_prefix(e.what()));
  } catch (const json::exception& e) {
    throw Error(path + ": glTF parse error: invalid JSON: " + without_prefix(e.what()));
  }
}

// ---- URIs ----

int b64_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

struct DataUri {
  std::string media;
  std::string_view payload;  // base64, padding stripped
  uint64_t length = 0;       // decoded bytes
};

// A data: URI as tinygltf reads it ("data:MEDIA;base64,PAYLOAD"). Returns a reason on failure.
std::string parse_data_uri(const std::string& uri, DataUri& d) {
  const size_t comma = uri.find(',');
  if (comma == std::string::npos) return "a data: URI without ','";
  const std::string header = uri.substr(5, comma - 5);
  const std::string b64 = ";base64";
  if (header.size() < b64.size() || header.compare(header.size() - b64.size(), b64.size(), b64) != 0) {
    return "a data: URI that is not base64 (onyx reads \"data:MEDIA;base64,...\" only)";
  }
  d.media = header.substr(0, header.size() - b64.size());
  std::string_view s(uri);
  s.remove_prefix(comma + 1);
  size_t pad = 0;
  while (!s.empty() && s.back() == '=' && pad < 2) {
    s.remove_suffix(1);
    ++pad;
  }
  for (size_t i = 0; i < s.size(); ++i) {
    if (b64_value(s[i]) < 0) return "the data: URI's base64 has an invalid character at position " + std::to_string(i);
  }
  if (s.size() % 4 == 1 || (pad > 0 && (s.size() + pad) % 4 != 0)) return "the data: URI's base64 has a bad length";
  d.payload = s;
  d.length = s.size() / 4 * 3 + (s.size() % 4 == 0 ? 0 : s.size() % 4 - 1);
  return "";
}

// Decodes bytes [off, off + n) of a base64 payload (padding stripped); returns how many.
size_t base64_read(std::string_view s, uint64_t length, uint64_t off, unsigned char* out, size_t n) {
  if (off >= length) return 0;
  n = static_cast<size_t>(std::min<uint64_t>(n, length - off));
  for (size_t k = 0; k < n; ++k) {
    const uint64_t byte = off + k, g = byte / 3 * 4;
    auto v = [&](uint64_t i) { return i < s.size() ? static_cast<unsigned>(b64_value(s[i])) : 0u; };
    unsigned b = 0;
    switch (byte % 3) {
      case 0: b = (v(g) << 2) | (v(g + 1) >> 4); break;
      case 1: b = ((v(g + 1) & 15u) << 4) | (v(g + 2) >> 2); break;
      default: b = ((v(g + 2) & 3u) << 6) | v(g + 3); break;
    }
    out[k] = static_cast<unsigned char>(b);
  }
  return n;
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// A URI naming a local file, as a normalized absolute path: relative to the glTF file's folder,
// an absolute path, or file:///PATH (file://localhost/PATH); percent-decoded (RFC 3986: '+' is
// itself); a query or fragment ignored. Returns "" and sets `why` when it names no local file.
std::string resolve_uri(const std::string& uri, const std::filesystem::path& dir, std::string& why) {
  std::string u = uri.substr(0, uri.find_first_of("?#"));
  size_t colon = u.find(':');
  bool scheme = colon != std::string::npos && colon > 0 && std::isalpha(static_cast<unsigned char>(u[0]));
  for (size_t i = 1; scheme && i < colon; ++i) {
    const char c = u[i];
    scheme = std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.';
  }
  if (scheme) {
    std::string s = u.substr(0, colon);
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (s != "file") {
      why = "a '" + s + ":' URI: onyx reads local files only (a relative path, an absolute path or a file:// URI)";
      return "";
    }
    u = u.substr(colon + 1);
    if (u.rfind("//", 0) == 0) {
      const size_t slash = u.find('/', 2);
      const std::string host = u.substr(2, slash == std::string::npos ? std::string::npos : slash - 2);
      if (!host.empty() && host != "localhost") {
        why = "a file:// URI naming the host '" + host + "': onyx reads local files only";
        return "";
      }
      u = slash == std::string::npos ? "" : u.substr(slash);
    }
    if (u.empty() || u[0] != '/') {
      why = "a file: URI without an absolute path";
      return "";
    }
  }
  std::string decoded;
  for (size_t i = 0; i < u.size(); ++i) {
    if (u[i] != '%') {
      decoded += u[i];
      continue;
    }
    const int h = i + 2 < u.size() ? hex_value(u[i + 1]) : -1, l = i + 2 < u.size() ? hex_value(u[i + 2]) : -1;
    if (h < 0 || l < 0) {
      why = "an invalid URI: '%' at position " + std::to_string(i) + " is not followed by two hex digits";
      return "";
    }
    if (h == 0 && l == 0) {
      why = "an invalid URI: it encodes a NUL byte (%00)";
      return "";
    }
    decoded += static_cast<char>(h * 16 + l);
    i += 2;
  }
  if (decoded.empty()) {
    why = "an empty path";
    return "";
  }
  std::filesystem::path p(decoded);
  if (p.is_relative()) p = dir / p;
  return p.lexically_normal().string();
}

// The URI that tinygltf 2.7.0 decodes back to `path` (its decoder maps %XX and '+').
std::string tinygltf_uri(const std::string& path) {
  std::string out;
  for (char c : path) {
    if (c == '%') out += "%25";
    else if (c == '+') out += "%2B";
    else out += c;
  }
  return out;
}

// ---- images ----

using Peek = std::function<size_t(uint64_t off, unsigned char* out, size_t n)>;

struct ImageHeader {
  std::string mime;  // image/png or image/jpeg
  uint32_t width = 0, height = 0;
  uint32_t bytes_per_channel = 1;
};

uint32_t be16(const unsigned char* p) { return (uint32_t{p[0]} << 8) | p[1]; }
uint32_t be32(const unsigned char* p) { return (be16(p) << 16) | be16(p + 2); }

// The PNG IHDR or the JPEG frame header (SOFn), read before anything is decoded. Returns a
// reason on failure.
std::string read_image_header(const Peek& peek, uint64_t size, ImageHeader& h) {
  unsigned char b[32] = {};
  const size_t n = peek(0, b, 26);
  static const unsigned char png[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (n >= 8 && std::memcmp(b, png, 8) == 0) {
    if (n < 26 || std::memcmp(b + 12, "IHDR", 4) != 0) return "a PNG file without its IHDR header (truncated?)";
    h.mime = "image/png";
    h.width = be32(b + 16);
    h.height = be32(b + 20);
    h.bytes_per_channel = b[24] == 16 ? 2 : 1;
    return "";
  }
  if (n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) {
    h.mime = "image/jpeg";
    uint64_t at = 2;
    for (int segments = 0; segments < 100000; ++segments) {
      unsigned char m[9];
      if (peek(at, m, 4) < 4) return "a JPEG file that ends before its frame header (truncated?)";
      if (m[0] != 0xFF) return "a JPEG file with a broken segment at byte " + std::to_string(at);
      const unsigned marker = m[1];
      if (marker == 0xFF) {  // fill byte
        ++at;
        continue;
      }
      if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // no length
        at += 2;
        continue;
      }
      if (marker == 0xD9 || marker == 0xDA) return "a JPEG file without a frame header before its image data";
      const uint32_t len = be16(m + 2);
      if (len < 2) return "a JPEG file with a broken segment length at byte " + std::to_string(at);
      if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
        if (peek(at, m, 9) < 9) return "a JPEG file that ends inside its frame header";
        h.height = be16(m + 5);
        h.width = be16(m + 7);
        h.bytes_per_channel = m[4] > 8 ? 2 : 1;
        return h.height == 0 ? "a JPEG file whose height is given after the image data (DNL): not supported" : "";
      }
      at += 2 + len;
      if (at >= size) break;
    }
    return "a JPEG file without a frame header";
  }
  return "neither a PNG nor a JPEG image (glTF 2.0 images are PNG or JPEG)";
}

// ---- accessors ----

size_t component_size(int64_t ct) {
  switch (ct) {
    case 5120:
    case 5121: return 1;
    case 5122:
    case 5123: return 2;
    case 5125:
    case 5126: return 4;
    default: return 0;
  }
}

const char* component_name(int64_t ct) {
  switch (ct) {
    case 5120: return "BYTE";
    case 5121: return "UNSIGNED_BYTE";
    case 5122: return "SHORT";
    case 5123: return "UNSIGNED_SHORT";
    case 5125: return "UNSIGNED_INT";
    case 5126: return "FLOAT";
    default: return "?";
  }
}

size_t type_components(const std::string& t) {
  if (t == "SCALAR") return 1;
  if (t == "VEC2") return 2;
  if (t == "VEC3") return 3;
  if (t == "VEC4" || t == "MAT2") return 4;
  if (t == "MAT3") return 9;
  if (t == "MAT4") return 16;
  return 0;
}

enum class Usage { None, Vertex, Index, Image, Skin, Animation, Sparse };

const char* usage_name(Usage u) {
  switch (u) {
    case Usage::Vertex: return "vertex attribute data";
    case Usage::Index: return "indices";
    case Usage::Image: return "image data";
    case Usage::Skin: return "inverse bind matrices";
    case Usage::Animation: return "animation data";
    case Usage::Sparse: return "sparse accessor data";
    default: return "nothing";
  }
}

struct Range {
  double lo, hi;
  bool lo_open, hi_open;
  const char* text;
  bool contains(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
};
constexpr Range kAnyNumber{-kInf, kInf, false, false, "a number"};
constexpr Range kUnit{0.0, 1.0, false, false, "in [0, 1]"};
constexpr Range kPositive{0.0, kInf, true, false, "> 0"};
constexpr Range kNonNegative{0.0, kInf, false, false, ">= 0"};
constexpr Range kSigned{-1.0, 1.0, false, false, "in [-1, 1]"};

class Validator {
 public:
  Validator(const std::string& file, json& doc, const Glb* glb, const std::vector<unsigned char>& bytes,
            const GltfLimits& limits)
      : file_(file), doc_(doc), glb_(glb), bytes_(bytes), limits_(limits) {
    std::error_code ec;
    std::filesystem::path abs = std::filesystem::absolute(file, ec);
    dir_ = (ec ? std::filesystem::path(file) : abs).parent_path();
  }

  void run() {
    root();
    extension_lists();  // first: every object's extensions are checked against extensionsUsed
    asset();
    buffers();
    buffer_views();
    accessors();
    images();
    samplers();
    textures();
    materials();
    meshes();
    cameras();
    lights();
    skins();
    nodes();
    scenes();
    animations();
    hierarchy();
    primitives();
    sizes_and_usage();
    transforms();
    resources();
    budget();
    data();
    rewrite_uris();
  }

 private:
  struct BufferInfo {
    uint64_t length = 0;
    enum class Kind { Glb, Data, File } kind = Kind::File;
    std::string uri, resolved;
    DataUri data;
  };
  struct ViewInfo {
    size_t buffer = 0;
    uint64_t offset = 0, length = 0, stride = 0;
    int64_t target = 0;
    Usage usage = Usage::None;
    std::string usage_from;
    std::set<size_t> vertex_accessors;
  };
  struct AccessorInfo {
    bool has_view = false;
    size_t view = 0;
    uint64_t offset = 0, count = 0, elem = 0;
    int64_t ct = 0;
    size_t csize = 0, comps = 0;
    std::string type;
    bool normalized = false, sparse = false;
    std::vector<double> min, max;
    Usage usage = Usage::None;
    std::string usage_from;
  };
  struct ImageInfo {
    std::string uri, resolved, mime;
    bool has_view = false, is_data = false;
    size_t view = 0;
    DataUri data;
    ImageHeader header;
  };
  struct NodeInfo {
    int64_t parent = -1;
    std::string parent_from;
    int64_t camera = -1, mesh = -1, light = -1;
    std::vector<size_t> children;
    bool has_matrix = false;
    double scale[3] = {1, 1, 1};
    double local[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  };

  [[noreturn]] void fail(const std::string& jp, const std::string& reason) const {
    throw Error(file_ + ": " + jp + ": " + reason);
  }

  // ---- typed access ----

  static json* opt(json& obj, const char* key) {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  json& req(json& obj, const char* key, const std::string& jp) const {
    auto it = obj.find(key);
    if (it == obj.end()) fail(jp, std::string("'") + key + "' is required");
    return *it;
  }
  json& object(json& v, const std::string& jp) const {
    if (!v.is_object()) fail(jp, "must be an object, got " + describe(v));
    return v;
  }
  json& array(json& v, const std::string& jp, bool nonempty = true) const {
    if (!v.is_array()) fail(jp, "must be an array, got " + describe(v));
    if (nonempty && v.empty()) fail(jp, "must not be an empty array");
    return v;
  }
  const std::string& string(json& v, const std::string& jp) const {
    if (!v.is_string()) fail(jp, "must be a string, got " + describe(v));
    return v.get_ref<const std::string&>();
  }
  bool boolean(json& v, const std::string& jp) const {
    if (!v.is_boolean()) fail(jp, "must be true or false, got " + describe(v));
    return v.get<bool>();
  }
  // An integer; an integral number written with a fraction part (3.0) is one too, and is
  // rewritten as an integer for tinygltf, which reads integers only.
  int64_t integer(json& v, const std::string& jp, int64_t lo, int64_t hi = std::numeric_limits<int64_t>::max()) const {
    int64_t x = 0;
    const std::string range = hi == std::numeric_limits<int64_t>::max()
                                  ? ">= " + std::to_string(lo)
                                  : "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (v.is_number_unsigned()) {
      if (v.get<uint64_t>() > static_cast<uint64_t>(hi)) fail(jp, "must be an integer " + range + ", got " + v.dump());
      x = static_cast<int64_t>(v.get<uint64_t>());
    } else if (v.is_number_integer()) {
      x = v.get<int64_t>();
    } else if (v.is_number_float()) {
      const double d = v.get<double>();
      if (d != std::floor(d) || std::abs(d) > 9.007199254740992e15) {
        fail(jp, "must be an integer " + range + ", got " + describe(v));
      }
      x = static_cast<int64_t>(d);
      v = x;
    } else {
      fail(jp, "must be an integer " + range + ", got " + describe(v));
    }
    if (x < lo || x > hi) fail(jp, "must be an integer " + range + ", got " + std::to_string(x));
    return x;
  }
  // An index into `array` (of `n` elements).
  size_t index(json& v, const std::string& jp, const std::string& array_name, size_t n) const {
    const bool integral =
        (v.is_number_unsigned()) || (v.is_number_integer() && v.get<int64_t>() >= 0) ||
        (v.is_number_float() && v.get<double>() >= 0 && v.get<double>() == std::floor(v.get<double>()));
    if (!integral) fail(jp, "must be an index into " + array_name + " (an integer >= 0), got " + describe(v));
    const double i = v.get<double>();
    if (!(i < static_cast<double>(n))) {
      fail(jp, (n == 0 ? "refers to " + array_name + "[" + v.dump() + "], but the file has no " + array_name
                       : "refers to " + array_name + "[" + v.dump() + "], but " + array_name + " has " +
                             std::to_string(n) + (n == 1 ? " element" : " elements")));
    }
    v = static_cast<int64_t>(i);  // an integer for tinygltf (3.0 is one too)
    return static_cast<size_t>(i);
  }
  size_t index(json& v, const std::string& jp, const char* root_array) const {
    return index(v, jp, root_array, count(root_array));
  }
  double number(json& v, const std::string& jp, const Range& r = kAnyNumber) const {
    if (!v.is_number()) fail(jp, "must be a number, got " + describe(v));
    const double d = v.get<double>();
    if (!r.contains(d)) fail(jp, std::string("must be ") + r.text + ", got " + v.dump());
    return d;
  }
  std::vector<double> numbers(json& v, const std::string& jp, size_t n, const Range& r = kAnyNumber) const {
    array(v, jp, false);
    if (v.size() != n) fail(jp, "must have " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
    std::vector<double> out;
    for (size_t i = 0; i < n; ++i) out.push_back(number(v[i], idx(jp, i), r));
    return out;
  }
  void enumerated(json& v, const std::string& jp, std::initializer_list<int64_t> values, const char* names) const {
    bool integral = false;
    int64_t x = 0;
    if (v.is_number_integer() && !(v.is_number_unsigned() && v.get<uint64_t>() > uint64_t{1} << 62)) {
      integral = true;
      x = v.get<int64_t>();
    } else if (v.is_number_float() && v.get<double>() == std::floor(v.get<double>()) &&
               std::abs(v.get<double>()) < 9.007199254740992e15) {
      integral = true;
      x = static_cast<int64_t>(v.get<double>());
      v = x;  // tinygltf reads integers only
    }
    for (int64_t a : values) {
      if (integral && a == x) return;
    }
    fail(jp, std::string("must be one of ") + names + ", got " + describe(v));
  }
  const std::string& one_of(json& v, const std::string& jp, std::initializer_list<const char*> values) const {
    const std::string& s = string(v, jp);
    std::string list;
    for (const char* a : values) {
      if (s == a) return s;
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    fail(jp, quote(s) + " is not one of " + list);
  }
  // Indices into `array_name`, unique.
  std::vector<size_t> indices(json& v, const std::string& jp, const char* array_name) const {
    array(v, jp);
    std::vector<size_t> out;
    std::set<size_t> seen;
    for (size_t i = 0; i < v.size(); ++i) {
      const size_t k = index(v[i], idx(jp, i), array_name);
      if (!seen.insert(k).second) fail(idx(jp, i), idx(array_name, k) + " is listed twice");
      out.push_back(k);
    }
    return out;
  }
  size_t count(const std::string& root_array) const {
    auto it = doc_.find(root_array);
    return it == doc_.end() ? 0 : it->size();
  }
  json& root_array(const char* name) {
    static json empty = json::array();
    json* a = opt(doc_, name);
    return a ? *a : empty;
  }
  void name(json& o, const std::string& jp) const {
    if (json* n = opt(o, "name")) string(*n, dot(jp, "name"));
  }

  // An object's "extensions": an object of objects, each declared in extensionsUsed; the
  // extensions onyx knows only where the specification puts them.
  void extensions(json& o, const std::string& jp, const char* where) const {
    json* e = opt(o, "extensions");
    if (!e) return;
    object(*e, dot(jp, "extensions"));
    for (auto& [k, v] : e->items()) {
      const std::string kp = dot(jp, "extensions." + k);
      if (!used_.count(k)) fail(kp, "the extension " + k + " is not declared in extensionsUsed");
      object(v, kp);
      extensions(v, kp, "extension");  // an extension object may carry extensions too
      const char* belongs = nullptr;
      if (k == "KHR_lights_punctual") belongs = std::strcmp(where, "node") == 0 ? "node" : "root";
      else if (k.rfind("KHR_materials_", 0) == 0 && k != "KHR_materials_variants") belongs = "material";
      else if (k == "KHR_texture_transform") belongs = "texture reference";
      else if (k == "KHR_draco_mesh_compression") belongs = "mesh primitive";
      if (belongs && std::strcmp(belongs, where) != 0) {
        fail(kp, k + " does not belong on a " + where + " (it extends " +
                     (std::strcmp(belongs, "root") == 0 ? std::string("the root object and nodes")
                                                        : std::string("a ") + belongs) +
                     ")");
      }
    }
  }
  json* extension(json& o, const char* name) {
    json* e = opt(o, "extensions");
    return e ? opt(*e, name) : nullptr;
  }

  // ---- the schema ----

  void root() {
    if (!doc_.is_object()) fail("(root)", "a glTF file must be a JSON object, got " + describe(doc_));
    for (const char* a : {"accessors", "animations", "buffers", "bufferViews", "cameras", "images", "materials",
                          "meshes", "nodes", "samplers", "scenes", "skins", "textures"}) {
      if (json* v = opt(doc_, a)) {
        array(*v, a);
        for (size_t i = 0; i < v->size(); ++i) object((*v)[i], idx(a, i));
      }
    }
    if (json* e = opt(doc_, "extensions")) {
      object(*e, "extensions");
      if (json* l = opt(*e, "KHR_lights_punctual"); l && l->is_object()) {
        if (json* ls = opt(*l, "lights")) {
          array(*ls, "extensions.KHR_lights_punctual.lights");
          for (size_t i = 0; i < ls->size(); ++i) object((*ls)[i], idx("extensions.KHR_lights_punctual.lights", i));
          light_count_ = ls->size();
        }
      }
    }
  }

  void asset() {
    json& a = object(req(doc_, "asset", "(root)"), "asset");
    auto version = [&](const char* key) -> std::pair<long, long> {
      const std::string jp = dot("asset", key);
      const std::string& s = string(*opt(a, key), jp);
      const size_t d = s.find('.');
      const bool ok = d != std::string::npos && d > 0 && d + 1 < s.size() &&
                      std::all_of(s.begin(), s.end(),
                                  [](char c) { return std::isdigit(static_cast<unsigned char>(c)) || c == '.'; }) &&
                      s.find('.', d + 1) == std::string::npos && s.size() < 12;
      if (!ok) fail(jp, quote(s) + " is not a version MAJOR.MINOR (for example \"2.0\")");
      return {std::stol(s.substr(0, d)), std::stol(s.substr(d + 1))};
    };
    req(a, "version", "asset");
    const auto v = version("version");
    if (v.first != 2) {
      fail("asset.version", quote(a["version"].get<std::string>()) + ": onyx reads glTF 2.x files (version 2.0)");
    }
    if (opt(a, "minVersion")) {
      const auto mv = version("minVersion");
      if (mv > v) fail("asset.minVersion", "is greater than asset.version");
      if (mv > std::make_pair(2L, 0L)) {
        fail("asset.minVersion", quote(a["minVersion"].get<std::string>()) +
                                     ": the file needs a reader of that glTF version; onyx reads glTF 2.0");
      }
    }
    for (const char* k : {"copyright", "generator"}) {
      if (json* s = opt(a, k)) string(*s, dot("asset", k));
    }
    extensions(a, "asset", "asset");
  }

  void extension_lists() {
    auto list = [&](const char* key) {
      std::set<std::string> out;
      if (json* l = opt(doc_, key)) {
        array(*l, key);
        for (size_t i = 0; i < l->size(); ++i) {
          if (!out.insert(string((*l)[i], idx(key, i))).second)
            fail(idx(key, i), quote((*l)[i].get<std::string>()) + " is listed twice");
        }
      }
      return out;
    };
    used_ = list("extensionsUsed");
    const std::set<std::string> required = list("extensionsRequired");
    extensions(doc_, "", "root");
    size_t i = 0;
    for (json& r : root_array("extensionsRequired")) {
      const std::string& name_ = r.get_ref<const std::string&>();
      const std::string jp = idx("extensionsRequired", i++);
      if (!used_.count(name_))
        fail(jp, name_ + " is required but not in extensionsUsed (every required extension must be listed there too)");
      bool implemented = false;
      for (const char* e : kGltfImplementedExtensions) implemented = implemented || name_ == e;
      if (implemented) continue;
      std::string why = "onyx does not implement it";
      if (name_ == "KHR_draco_mesh_compression") why = "onyx does not decode Draco-compressed meshes";
      else if (name_ == "EXT_meshopt_compression" || name_ == "KHR_meshopt_compression")
        why = "onyx does not decode meshoptimizer-compressed buffers";
      else if (name_ == "KHR_mesh_quantization") why = "onyx does not read quantized (integer) positions and normals";
      else if (name_ == "KHR_texture_basisu") why = "onyx does not decode KTX2 / Basis Universal textures";
      else if (name_ == "EXT_texture_webp") why = "onyx does not decode WebP images";
      else if (name_ == "EXT_texture_avif") why = "onyx does not decode AVIF images";
      std::string known;
      for (const char* e : kGltfImplementedExtensions) known += (known.empty() ? "" : ", ") + std::string(e);
      fail(jp, "the file requires the extension " + name_ + ", and " + why + " (onyx implements " + known + ")");
    }
    if (json* s = opt(doc_, "scene")) index(*s, "scene", "scenes");
  }

  void buffers() {
    json& bs = root_array("buffers");
    for (size_t i = 0; i < bs.size(); ++i) {
      json& b = bs[i];
      const std::string bp = idx("buffers", i);
      BufferInfo info;
      info.length = static_cast<uint64_t>(integer(req(b, "byteLength", bp), dot(bp, "byteLength"), 1));
      if (json* u = opt(b, "uri")) info.uri = string(*u, dot(bp, "uri"));
      name(b, bp);
      extensions(b, bp, "buffer");
      buffers_.push_back(std::move(info));
    }
  }

  void buffer_views() {
    json& vs = root_array("bufferViews");
    for (size_t i = 0; i < vs.size(); ++i) {
      json& v = vs[i];
      const std::string vp = idx("bufferViews", i);
      ViewInfo info;
      info.buffer = index(req(v, "buffer", vp), dot(vp, "buffer"), "buffers");
      if (json* o = opt(v, "byteOffset")) info.offset = static_cast<uint64_t>(integer(*o, dot(vp, "byteOffset"), 0));
      info.length = static_cast<uint64_t>(integer(req(v, "byteLength", vp), dot(vp, "byteLength"), 1));
      if (json* s = opt(v, "byteStride")) {
        info.stride = static_cast<uint64_t>(integer(*s, dot(vp, "byteStride"), 4, 252));
        if (info.stride % 4 != 0)
          fail(dot(vp, "byteStride"), "must be a multiple of 4, got " + std::to_string(info.stride));
        if (info.stride > info.length) {
          fail(dot(vp, "byteStride"),
               std::to_string(info.stride) + " is larger than the view's byteLength " + std::to_string(info.length));
        }
      }
      if (json* t = opt(v, "target")) {
        enumerated(*t, dot(vp, "target"), {34962, 34963}, "34962 (ARRAY_BUFFER), 34963 (ELEMENT_ARRAY_BUFFER)");
        info.target = t->get<int64_t>();
      }
      name(v, vp);
      extensions(v, vp, "buffer view");
      views_.push_back(std::move(info));
    }
  }

  void accessors() {
    json& as = root_array("accessors");
    for (size_t i = 0; i < as.size(); ++i) {
      json& a = as[i];
      const std::string ap = idx("accessors", i);
      AccessorInfo info;
      if (json* v = opt(a, "bufferView")) {
        info.has_view = true;
        info.view = index(*v, dot(ap, "bufferView"), "bufferViews");
      }
      if (json* o = opt(a, "byteOffset")) {
        info.offset = static_cast<uint64_t>(integer(*o, dot(ap, "byteOffset"), 0));
        if (!info.has_view && info.offset != 0)
          fail(dot(ap, "byteOffset"), "is given, but the accessor has no bufferView");
      }
      json& ct = req(a, "componentType", ap);
      enumerated(ct, dot(ap, "componentType"), {5120, 5121, 5122, 5123, 5125, 5126},
                 "5120 (BYTE), 5121 (UNSIGNED_BYTE), 5122 (SHORT), 5123 (UNSIGNED_SHORT), 5125 (UNSIGNED_INT), "
                 "5126 (FLOAT)");
      info.ct = ct.get<int64_t>();
      info.csize = component_size(info.ct);
      if (json* n = opt(a, "normalized")) {
        info.normalized = boolean(*n, dot(ap, "normalized"));
        if (info.normalized && (info.ct == 5125 || info.ct == 5126)) {
          fail(dot(ap, "normalized"), std::string("only BYTE, UNSIGNED_BYTE, SHORT and UNSIGNED_SHORT accessors can be "
                                                  "normalized, this one is ") +
                                          component_name(info.ct));
        }
      }
      info.count = static_cast<uint64_t>(integer(req(a, "count", ap), dot(ap, "count"), 1));
      info.type =
          one_of(req(a, "type", ap), dot(ap, "type"), {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"});
      info.comps = type_components(info.type);
      if (info.type.rfind("MAT", 0) == 0) {  // columns start on 4-byte boundaries
        const size_t n = static_cast<size_t>(info.type[3] - '0');
        info.elem = n * ((n * info.csize + 3) / 4 * 4);
      } else {
        info.elem = info.comps * info.csize;
      }
      for (const char* k : {"min", "max"}) {
        if (json* m = opt(a, k)) {
          (k[1] == 'i' ? info.min : info.max) = numbers(*m, dot(ap, k), info.comps);
        }
      }
      if (json* s = opt(a, "sparse")) sparse(*s, dot(ap, "sparse"), info);
      name(a, ap);
      extensions(a, ap, "accessor");
      accessors_.push_back(std::move(info));
    }
  }

  void sparse(json& s, const std::string& sp, AccessorInfo& info) {
    object(s, sp);
    info.sparse = true;
    const int64_t n = integer(req(s, "count", sp), dot(sp, "count"), 1);
    if (static_cast<uint64_t>(n) > info.count) {
      fail(dot(sp, "count"), std::to_string(n) + " is more than the accessor's count " + std::to_string(info.count));
    }
    // Indices and values inside their buffer views (overflow-safe: count <= the accessor's).
    auto part = [&](const char* key, uint64_t elem_size) {
      const std::string kp = dot(sp, key);
      json& o = object(req(s, key, sp), kp);
      const size_t v = index(req(o, "bufferView", kp), dot(kp, "bufferView"), "bufferViews");
      uint64_t off = 0, bytes = 0, end = 0;
      if (json* x = opt(o, "byteOffset")) off = static_cast<uint64_t>(integer(*x, dot(kp, "byteOffset"), 0));
      if (elem_size == 0) {  // the indices: their component type gives the size
        json& ct = req(o, "componentType", kp);
        enumerated(ct, dot(kp, "componentType"), {5121, 5123, 5125},
                   "5121 (UNSIGNED_BYTE), 5123 (UNSIGNED_SHORT), 5125 (UNSIGNED_INT)");
        elem_size = component_size(ct.get<int64_t>());
      }
      use_view(v, Usage::Sparse, kp);
      if (__builtin_mul_overflow(static_cast<uint64_t>(n), elem_size, &bytes) ||
          __builtin_add_overflow(bytes, off, &end) || end > views_[v].length) {
        fail(kp, "reads bytes " + std::to_string(off) + ".." + std::to_string(end) + " of " + idx("bufferViews", v) +
                     ", which has " + std::to_string(views_[v].length));
      }
    };
    part("indices", 0);
    part("values", info.elem);
  }

  void images() {
    json& is = root_array("images");
    for (size_t i = 0; i < is.size(); ++i) {
      json& im = is[i];
      const std::string ip = idx("images", i);
      ImageInfo info;
      json* u = opt(im, "uri");
      json* v = opt(im, "bufferView");
      if ((u != nullptr) == (v != nullptr)) fail(ip, "must have exactly one of 'uri' and 'bufferView'");
      if (u) info.uri = string(*u, dot(ip, "uri"));
      if (v) {
        info.has_view = true;
        info.view = index(*v, dot(ip, "bufferView"), "bufferViews");
        if (!opt(im, "mimeType")) fail(ip, "'mimeType' is required with 'bufferView'");
      }
      if (json* m = opt(im, "mimeType")) {
        info.mime = string(*m, dot(ip, "mimeType"));
        if (info.mime != "image/png" && info.mime != "image/jpeg") {
          fail(dot(ip, "mimeType"), quote(info.mime) + ": onyx reads image/png and image/jpeg only");
        }
      }
      name(im, ip);
      extensions(im, ip, "image");
      images_.push_back(std::move(info));
    }
  }

  void samplers() {
    json& ss = root_array("samplers");
    for (size_t i = 0; i < ss.size(); ++i) {
      json& s = ss[i];
      const std::string sp = idx("samplers", i);
      if (json* f = opt(s, "magFilter"))
        enumerated(*f, dot(sp, "magFilter"), {9728, 9729}, "9728 (NEAREST), 9729 (LINEAR)");
      if (json* f = opt(s, "minFilter")) {
        enumerated(*f, dot(sp, "minFilter"), {9728, 9729, 9984, 9985, 9986, 9987},
                   "9728 (NEAREST), 9729 (LINEAR), 9984..9987 (the MIPMAP filters)");
      }
      for (const char* k : {"wrapS", "wrapT"}) {
        if (json* w = opt(s, k)) {
          enumerated(*w, dot(sp, k), {33071, 33648, 10497},
                     "33071 (CLAMP_TO_EDGE), 33648 (MIRRORED_REPEAT), 10497 (REPEAT)");
        }
      }
      name(s, sp);
      extensions(s, sp, "sampler");
    }
  }

  void textures() {
    json& ts = root_array("textures");
    for (size_t i = 0; i < ts.size(); ++i) {
      json& t = ts[i];
      const std::string tp = idx("textures", i);
      if (json* s = opt(t, "sampler")) index(*s, dot(tp, "sampler"), "samplers");
      if (json* s = opt(t, "source")) index(*s, dot(tp, "source"), "images");
      name(t, tp);
      extensions(t, tp, "texture");
    }
  }

  // A textureInfo (glTF 5.28) and its variants; records the texCoord set a material needs.
  void texture_info(json& t, const std::string& tp, std::set<int64_t>& texcoords, const char* extra = nullptr) {
    object(t, tp);
    index(req(t, "index", tp), dot(tp, "index"), "textures");
    int64_t tc = 0;
    if (json* c = opt(t, "texCoord")) tc = integer(*c, dot(tp, "texCoord"), 0);
    if (extra && std::strcmp(extra, "scale") == 0) {
      if (json* s = opt(t, "scale")) number(*s, dot(tp, "scale"));
    } else if (extra && std::strcmp(extra, "strength") == 0) {
      if (json* s = opt(t, "strength")) number(*s, dot(tp, "strength"), kUnit);
    }
    extensions(t, tp, "texture reference");
    if (json* x = extension(t, "KHR_texture_transform")) {
      const std::string xp = dot(tp, "extensions.KHR_texture_transform");
      if (json* o = opt(*x, "offset")) numbers(*o, dot(xp, "offset"), 2);
      if (json* r = opt(*x, "rotation")) number(*r, dot(xp, "rotation"));
      if (json* s = opt(*x, "scale")) numbers(*s, dot(xp, "scale"), 2);
      if (json* c = opt(*x, "texCoord")) tc = integer(*c, dot(xp, "texCoord"), 0);
    }
    texcoords.insert(tc);
  }

  void materials() {
    json& ms = root_array("materials");
    material_texcoords_.resize(ms.size());
    for (size_t i = 0; i < ms.size(); ++i) {
      json& m = ms[i];
      const std::string mp = idx("materials", i);
      std::set<int64_t>& tc = material_texcoords_[i];
      if (json* p = opt(m, "pbrMetallicRoughness")) {
        const std::string pp = dot(mp, "pbrMetallicRoughness");
        object(*p, pp);
        if (json* f = opt(*p, "baseColorFactor")) numbers(*f, dot(pp, "baseColorFactor"), 4, kUnit);
        if (json* f = opt(*p, "metallicFactor")) number(*f, dot(pp, "metallicFactor"), kUnit);
        if (json* f = opt(*p, "roughnessFactor")) number(*f, dot(pp, "roughnessFactor"), kUnit);
        for (const char* k : {"baseColorTexture", "metallicRoughnessTexture"}) {
          if (json* t = opt(*p, k)) texture_info(*t, dot(pp, k), tc);
        }
        extensions(*p, pp, "pbrMetallicRoughness");
      }
      if (json* t = opt(m, "normalTexture")) texture_info(*t, dot(mp, "normalTexture"), tc, "scale");
      if (json* t = opt(m, "occlusionTexture")) texture_info(*t, dot(mp, "occlusionTexture"), tc, "strength");
      if (json* t = opt(m, "emissiveTexture")) texture_info(*t, dot(mp, "emissiveTexture"), tc);
      // In [0, 1] even with KHR_materials_emissive_strength, which scales it (its schema).
      if (json* f = opt(m, "emissiveFactor")) numbers(*f, dot(mp, "emissiveFactor"), 3, kUnit);
      if (json* a = opt(m, "alphaMode")) one_of(*a, dot(mp, "alphaMode"), {"OPAQUE", "MASK", "BLEND"});
      if (json* c = opt(m, "alphaCutoff")) number(*c, dot(mp, "alphaCutoff"), kNonNegative);
      if (json* d = opt(m, "doubleSided")) boolean(*d, dot(mp, "doubleSided"));
      name(m, mp);
      extensions(m, mp, "material");
      const std::string ep = dot(mp, "extensions.");
      if (json* x = extension(m, "KHR_materials_transmission")) {
        if (json* f = opt(*x, "transmissionFactor"))
          number(*f, ep + "KHR_materials_transmission.transmissionFactor", kUnit);
        if (json* t = opt(*x, "transmissionTexture"))
          texture_info(*t, ep + "KHR_materials_transmission.transmissionTexture", tc);
      }
      if (json* x = extension(m, "KHR_materials_ior")) {
        if (json* f = opt(*x, "ior")) {
          const double ior = number(*f, ep + "KHR_materials_ior.ior");
          if (ior != 0.0 && ior < 1.0) fail(ep + "KHR_materials_ior.ior", "must be 0 or >= 1, got " + f->dump());
        }
      }
      if (json* x = extension(m, "KHR_materials_specular")) {
        const std::string xp = ep + "KHR_materials_specular";
        if (json* f = opt(*x, "specularFactor")) number(*f, dot(xp, "specularFactor"), kUnit);
        if (json* f = opt(*x, "specularColorFactor")) numbers(*f, dot(xp, "specularColorFactor"), 3, kNonNegative);
        for (const char* k : {"specularTexture", "specularColorTexture"}) {
          if (json* t = opt(*x, k)) texture_info(*t, dot(xp, k), tc);
        }
      }
      if (json* x = extension(m, "KHR_materials_clearcoat")) {
        const std::string xp = ep + "KHR_materials_clearcoat";
        for (const char* k : {"clearcoatFactor", "clearcoatRoughnessFactor"})
          if (json* f = opt(*x, k)) number(*f, dot(xp, k), kUnit);
        for (const char* k : {"clearcoatTexture", "clearcoatRoughnessTexture"})
          if (json* t = opt(*x, k)) texture_info(*t, dot(xp, k), tc);
        if (json* t = opt(*x, "clearcoatNormalTexture"))
          texture_info(*t, dot(xp, "clearcoatNormalTexture"), tc, "scale");
      }
      if (json* x = extension(m, "KHR_materials_volume")) {
        const std::string xp = ep + "KHR_materials_volume";
        if (json* f = opt(*x, "thicknessFactor")) number(*f, dot(xp, "thicknessFactor"), kNonNegative);
        if (json* f = opt(*x, "attenuationDistance")) number(*f, dot(xp, "attenuationDistance"), kPositive);
        if (json* f = opt(*x, "attenuationColor")) numbers(*f, dot(xp, "attenuationColor"), 3, kUnit);
        if (json* t = opt(*x, "thicknessTexture")) texture_info(*t, dot(xp, "thicknessTexture"), tc);
      }
      if (json* x = extension(m, "KHR_materials_emissive_strength")) {
        if (json* f = opt(*x, "emissiveStrength")) {
          number(*f, ep + "KHR_materials_emissive_strength.emissiveStrength", kNonNegative);
        }
      }
    }
  }

  void meshes() {
    json& ms = root_array("meshes");
    for (size_t i = 0; i < ms.size(); ++i) {
      json& m = ms[i];
      const std::string mp = idx("meshes", i);
      json& ps = array(req(m, "primitives", mp), dot(mp, "primitives"));
      for (size_t k = 0; k < ps.size(); ++k) {
        json& p = object(ps[k], idx(dot(mp, "primitives"), k));
        const std::string pp = idx(dot(mp, "primitives"), k);
        json& at = object(req(p, "attributes", pp), dot(pp, "attributes"));
        if (at.empty()) fail(dot(pp, "attributes"), "must not be empty");
        for (auto& [n, v] : at.items()) index(v, dot(pp, "attributes." + n), "accessors");
        if (json* x = opt(p, "indices")) index(*x, dot(pp, "indices"), "accessors");
        if (json* x = opt(p, "material")) index(*x, dot(pp, "material"), "materials");
        if (json* x = opt(p, "mode")) integer(*x, dot(pp, "mode"), 0, 6);
        if (json* t = opt(p, "targets")) {
          array(*t, dot(pp, "targets"));
          for (size_t j = 0; j < t->size(); ++j) {
            json& tj = object((*t)[j], idx(dot(pp, "targets"), j));
            for (auto& [n, v] : tj.items()) index(v, idx(dot(pp, "targets"), j) + "." + n, "accessors");
          }
        }
        extensions(p, pp, "mesh primitive");
      }
      if (json* w = opt(m, "weights")) {
        array(*w, dot(mp, "weights"));
        for (size_t j = 0; j < w->size(); ++j) number((*w)[j], idx(dot(mp, "weights"), j));
      }
      name(m, mp);
      extensions(m, mp, "mesh");
    }
  }

  void cameras() {
    json& cs = root_array("cameras");
    for (size_t i = 0; i < cs.size(); ++i) {
      json& c = cs[i];
      const std::string cp = idx("cameras", i);
      const std::string& type = one_of(req(c, "type", cp), dot(cp, "type"), {"perspective", "orthographic"});
      const char* other = type == "perspective" ? "orthographic" : "perspective";
      if (opt(c, other)) fail(dot(cp, other), std::string("is given, but the camera's type is ") + type);
      json& p = object(req(c, type.c_str(), cp), dot(cp, type));
      const std::string pp = dot(cp, type);
      if (type == "perspective") {
        const double yfov = number(req(p, "yfov", pp), dot(pp, "yfov"), kPositive);
        if (!(yfov < kPi))
          fail(dot(pp, "yfov"), "must be less than pi (a vertical field of view in radians), got " + num(yfov));
        if (json* a = opt(p, "aspectRatio")) number(*a, dot(pp, "aspectRatio"), kPositive);
        const double znear = number(req(p, "znear", pp), dot(pp, "znear"), kPositive);
        if (json* f = opt(p, "zfar")) {
          const double zfar = number(*f, dot(pp, "zfar"), kPositive);
          if (!(zfar > znear))
            fail(dot(pp, "zfar"), "must be greater than znear (" + num(znear) + "), got " + num(zfar));
        }
      } else {
        for (const char* k : {"xmag", "ymag"}) {
          if (number(req(p, k, pp), dot(pp, k)) == 0.0) fail(dot(pp, k), "must not be 0");
        }
        const double znear = number(req(p, "znear", pp), dot(pp, "znear"), kNonNegative);
        const double zfar = number(req(p, "zfar", pp), dot(pp, "zfar"), kPositive);
        if (!(zfar > znear)) fail(dot(pp, "zfar"), "must be greater than znear (" + num(znear) + "), got " + num(zfar));
      }
      extensions(p, pp, "camera projection");
      name(c, cp);
      extensions(c, cp, "camera");
    }
  }

  void lights() {
    json* e = opt(doc_, "extensions");
    json* l = e ? opt(*e, "KHR_lights_punctual") : nullptr;
    if (!l) return;
    const std::string lp = "extensions.KHR_lights_punctual";
    json& ls = array(req(*l, "lights", lp), dot(lp, "lights"));
    for (size_t i = 0; i < ls.size(); ++i) {
      json& g = ls[i];
      const std::string gp = idx(dot(lp, "lights"), i);
      const std::string& type = one_of(req(g, "type", gp), dot(gp, "type"), {"directional", "point", "spot"});
      if (json* c = opt(g, "color")) numbers(*c, dot(gp, "color"), 3, kUnit);
      if (json* n = opt(g, "intensity")) number(*n, dot(gp, "intensity"), kNonNegative);
      if (json* r = opt(g, "range")) number(*r, dot(gp, "range"), kPositive);
      if (type == "spot") {
        json& s = object(req(g, "spot", gp), dot(gp, "spot"));
        const std::string sp = dot(gp, "spot");
        const Range inner{0.0, kPi / 2, false, false, "in [0, pi/2]"}, outer{0.0, kPi / 2, true, false, "in (0, pi/2]"};
        double a = 0.0, b = kPi / 4;
        if (json* x = opt(s, "innerConeAngle")) a = number(*x, dot(sp, "innerConeAngle"), inner);
        if (json* x = opt(s, "outerConeAngle")) b = number(*x, dot(sp, "outerConeAngle"), outer);
        if (!(a < b)) fail(sp, "needs innerConeAngle (" + num(a) + ") < outerConeAngle (" + num(b) + ")");
        extensions(s, sp, "spot");
      } else if (opt(g, "spot")) {
        fail(dot(gp, "spot"), "is given, but the light's type is " + type);
      }
      name(g, gp);
      extensions(g, gp, "light");
    }
  }

  void skins() {
    json& ss = root_array("skins");
    for (size_t i = 0; i < ss.size(); ++i) {
      json& s = ss[i];
      const std::string sp = idx("skins", i);
      const std::vector<size_t> joints = indices(req(s, "joints", sp), dot(sp, "joints"), "nodes");
      if (json* x = opt(s, "skeleton")) index(*x, dot(sp, "skeleton"), "nodes");
      if (json* x = opt(s, "inverseBindMatrices")) {
        const size_t a = index(*x, dot(sp, "inverseBindMatrices"), "accessors");
        const AccessorInfo& ai = accessors_[a];
        if (ai.type != "MAT4" || ai.ct != 5126) {
          fail(dot(sp, "inverseBindMatrices"),
               idx("accessors", a) + " must be MAT4 FLOAT, it is " + ai.type + " " + component_name(ai.ct));
        }
        if (ai.count < joints.size()) {
          fail(dot(sp, "inverseBindMatrices"), idx("accessors", a) + " has " + std::to_string(ai.count) +
                                                   " matrices for " + std::to_string(joints.size()) + " joints");
        }
        use_accessor(a, Usage::Skin, dot(sp, "inverseBindMatrices"));
      }
      name(s, sp);
      extensions(s, sp, "skin");
    }
  }

  void nodes() {
    json& ns = root_array("nodes");
    nodes_.resize(ns.size());
    for (size_t i = 0; i < ns.size(); ++i) {
      json& n = ns[i];
      const std::string np = idx("nodes", i);
      NodeInfo& info = nodes_[i];
      if (json* x = opt(n, "camera")) info.camera = static_cast<int64_t>(index(*x, dot(np, "camera"), "cameras"));
      if (json* x = opt(n, "mesh")) info.mesh = static_cast<int64_t>(index(*x, dot(np, "mesh"), "meshes"));
      if (json* x = opt(n, "skin")) {
        index(*x, dot(np, "skin"), "skins");
        if (info.mesh < 0) fail(dot(np, "skin"), "is given, but the node has no mesh");
      }
      if (json* x = opt(n, "weights")) {
        array(*x, dot(np, "weights"));
        for (size_t j = 0; j < x->size(); ++j) number((*x)[j], idx(dot(np, "weights"), j));
        if (info.mesh < 0) fail(dot(np, "weights"), "is given, but the node has no mesh");
      }
      if (json* x = opt(n, "children")) info.children = indices(*x, dot(np, "children"), "nodes");
      json* matrix = opt(n, "matrix");
      json* t = opt(n, "translation");
      json* r = opt(n, "rotation");
      json* s = opt(n, "scale");
      if (matrix && (t || r || s)) {
        fail(np, std::string("has both a matrix and ") +
                     (t   ? "a translation"
                      : r ? "a rotation"
                          : "a scale") +
                     " (a node's transform is either a matrix or translation/rotation/scale)");
      }
      if (matrix) {
        info.has_matrix = true;
        const std::vector<double> m = numbers(*matrix, dot(np, "matrix"), 16);
        std::copy(m.begin(), m.end(), info.local);
      } else {
        double tv[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, sv[3] = {1, 1, 1};
        if (t) {
          const auto v = numbers(*t, dot(np, "translation"), 3);
          std::copy(v.begin(), v.end(), tv);
        }
        if (r) {
          const auto v = numbers(*r, dot(np, "rotation"), 4, kSigned);
          std::copy(v.begin(), v.end(), q);
          const double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
          if (!(std::abs(len - 1.0) <= kUnitQuatTolerance)) {
            fail(dot(np, "rotation"), "must be a unit quaternion (x, y, z, w), its length is " + num(len));
          }
          for (double& c : q) c /= len;
        }
        if (s) {
          const auto v = numbers(*s, dot(np, "scale"), 3);
          std::copy(v.begin(), v.end(), sv);
          std::copy(v.begin(), v.end(), info.scale);
        }
        trs_matrix(tv, q, sv, info.local);
      }
      extensions(n, np, "node");
      if (json* x = extension(n, "KHR_lights_punctual")) {
        info.light = static_cast<int64_t>(index(req(*x, "light", dot(np, "extensions.KHR_lights_punctual")),
                                                dot(np, "extensions.KHR_lights_punctual.light"),
                                                "extensions.KHR_lights_punctual.lights", light_count_));
      }
      name(n, np);
    }
  }

  static void trs_matrix(const double t[3], const double q[4], const double s[3], double m[16]) {
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                         2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                         2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 3; ++k) m[4 * c + k] = r[3 * c + k] * s[c];
      m[4 * c + 3] = 0.0;
    }
    m[12] = t[0];
    m[13] = t[1];
    m[14] = t[2];
    m[15] = 1.0;
  }

  void scenes() {
    json& ss = root_array("scenes");
    for (size_t i = 0; i < ss.size(); ++i) {
      json& s = ss[i];
      const std::string sp = idx("scenes", i);
      if (json* n = opt(s, "nodes")) scene_nodes_.push_back({sp, indices(*n, dot(sp, "nodes"), "nodes")});
      name(s, sp);
      extensions(s, sp, "scene");
    }
  }

  void animations() {
    json& as = root_array("animations");
    for (size_t i = 0; i < as.size(); ++i) {
      json& a = as[i];
      const std::string ap = idx("animations", i);
      json& ss = array(req(a, "samplers", ap), dot(ap, "samplers"));
      for (size_t k = 0; k < ss.size(); ++k) {
        const std::string sp = idx(dot(ap, "samplers"), k);
        json& s = object(ss[k], sp);
        for (const char* key : {"input", "output"}) {
          use_accessor(index(req(s, key, sp), dot(sp, key), "accessors"), Usage::Animation, dot(sp, key));
        }
        if (json* x = opt(s, "interpolation")) one_of(*x, dot(sp, "interpolation"), {"LINEAR", "STEP", "CUBICSPLINE"});
        extensions(s, sp, "animation sampler");
      }
      json& cs = array(req(a, "channels", ap), dot(ap, "channels"));
      for (size_t k = 0; k < cs.size(); ++k) {
        const std::string cp = idx(dot(ap, "channels"), k);
        json& c = object(cs[k], cp);
        index(req(c, "sampler", cp), dot(cp, "sampler"), dot(ap, "samplers"), ss.size());
        json& t = object(req(c, "target", cp), dot(cp, "target"));
        if (json* x = opt(t, "node")) index(*x, dot(cp, "target.node"), "nodes");
        one_of(req(t, "path", dot(cp, "target")), dot(cp, "target.path"),
               {"translation", "rotation", "scale", "weights"});
        extensions(c, cp, "animation channel");
      }
      name(a, ap);
      extensions(a, ap, "animation");
    }
  }

  // ---- semantics ----

  std::string node_name(size_t i) const {
    std::string s = idx("nodes", i);
    const NodeInfo& n = nodes_[i];
    if (n.camera >= 0) s += " (it carries cameras[" + std::to_string(n.camera) + "])";
    if (n.light >= 0)
      s += " (it carries the light extensions.KHR_lights_punctual.lights[" + std::to_string(n.light) + "])";
    return s;
  }

  // One parent per node, no loops, scene nodes are roots.
  void hierarchy() {
    for (size_t i = 0; i < nodes_.size(); ++i) {
      for (size_t k = 0; k < nodes_[i].children.size(); ++k) {
        const size_t c = nodes_[i].children[k];
        const std::string cp = idx(idx("nodes", i) + ".children", k);
        if (c == i) fail(cp, idx("nodes", i) + " is its own child");
        if (nodes_[c].parent >= 0) {
          fail(cp, idx("nodes", c) + " is already a child of " + idx("nodes", static_cast<size_t>(nodes_[c].parent)) +
                       " (a node has at most one parent)");
        }
        nodes_[c].parent = static_cast<int64_t>(i);
      }
    }
    // With one parent each, a loop is a chain of parents that never reaches a root.
    std::vector<int> state(nodes_.size(), 0);  // 0 unknown, 1 on the current chain, 2 reaches a root
    for (size_t i = 0; i < nodes_.size(); ++i) {
      std::vector<size_t> chain;
      int64_t n = static_cast<int64_t>(i);
      while (n >= 0 && state[static_cast<size_t>(n)] == 0) {
        state[static_cast<size_t>(n)] = 1;
        chain.push_back(static_cast<size_t>(n));
        n = nodes_[static_cast<size_t>(n)].parent;
      }
      if (n >= 0 && state[static_cast<size_t>(n)] == 1) {
        fail(idx("nodes", static_cast<size_t>(n)), "is part of a loop of nodes (it is its own ancestor)");
      }
      for (size_t c : chain) state[c] = 2;
    }
    for (auto& [sp, ns] : scene_nodes_) {
      for (size_t k = 0; k < ns.size(); ++k) {
        if (nodes_[ns[k]].parent >= 0) {
          fail(idx(sp + ".nodes", k), idx("nodes", ns[k]) + " is not a root node (it is a child of " +
                                          idx("nodes", static_cast<size_t>(nodes_[ns[k]].parent)) + ")");
        }
      }
    }
  }

  void use_accessor(size_t a, Usage u, const std::string& from) {
    AccessorInfo& ai = accessors_[a];
    if (ai.usage != Usage::None && ai.usage != u) {
      fail(from, idx("accessors", a) + " is used for " + usage_name(u) + " here and for " + usage_name(ai.usage) +
                     " at " + ai.usage_from + " (an accessor has one use)");
    }
    if (ai.usage == Usage::None) {
      ai.usage = u;
      ai.usage_from = from;
    }
    if (ai.has_view) use_view(ai.view, u, from + " (" + idx("accessors", a) + ")");
  }

  void use_view(size_t v, Usage u, const std::string& from) {
    ViewInfo& vi = views_[v];
    const std::string vn = idx("bufferViews", v);
    if (vi.usage != Usage::None && vi.usage != u) {
      fail(from, vn + " holds " + usage_name(u) + " here and " + usage_name(vi.usage) + " at " + vi.usage_from +
                     " (a buffer view has one use)");
    }
    if (vi.usage == Usage::None) {
      vi.usage = u;
      vi.usage_from = from;
    }
    if ((vi.target == 34962 && u != Usage::Vertex) || (vi.target == 34963 && u != Usage::Index)) {
      fail(from, vn + " holds " + usage_name(u) + ", but its target says " +
                     (vi.target == 34962 ? "ARRAY_BUFFER (vertex data)" : "ELEMENT_ARRAY_BUFFER (indices)"));
    }
    if (vi.stride != 0 && u != Usage::Vertex) {
      fail(from, vn + " holds " + usage_name(u) + " and has a byteStride; only vertex data may have one");
    }
  }

  // Attribute names, formats and counts; indices; material texture coordinates; morph targets.
  void primitives() {
    json& ms = root_array("meshes");
    for (size_t i = 0; i < ms.size(); ++i) {
      json& ps = ms[i]["primitives"];
      size_t targets = 0;
      for (size_t k = 0; k < ps.size(); ++k) {
        json& p = ps[k];
        const std::string pp = idx(idx("meshes", i) + ".primitives", k);
        std::map<std::string, std::set<int64_t>> sets;
        uint64_t count = 0;
        std::string first;
        for (auto& [n, v] : p["attributes"].items()) {
          const std::string ap = dot(pp, "attributes." + n);
          const size_t a = v.get<size_t>();
          attribute_format(n, a, ap, sets);
          use_accessor(a, Usage::Vertex, ap);
          const AccessorInfo& ai = accessors_[a];
          if (ai.has_view) {
            views_[ai.view].vertex_accessors.insert(a);
            if (ai.offset % 4 != 0 || (views_[ai.view].offset + ai.offset) % 4 != 0) {
              fail(ap, idx("accessors", a) + " starts at byte " + std::to_string(views_[ai.view].offset + ai.offset) +
                           " of its buffer; vertex attributes must start on 4-byte boundaries");
            }
          }
          if (first.empty()) {
            first = n;
            count = ai.count;
          } else if (ai.count != count) {
            fail(ap, idx("accessors", a) + " has " + std::to_string(ai.count) + " elements, " + first + " has " +
                         std::to_string(count) + " (a primitive's attributes have one count)");
          }
        }
        for (auto& [semantic, ns] : sets) {
          int64_t expect = 0;
          for (int64_t n : ns) {
            if (n != expect++) {
              fail(dot(pp, "attributes"), semantic + "_" + std::to_string(n) + " without " + semantic + "_" +
                                              std::to_string(n - 1) + " (sets are numbered from 0 without gaps)");
            }
          }
        }
        if (sets.count("JOINTS") != sets.count("WEIGHTS") ||
            (sets.count("JOINTS") && sets["JOINTS"].size() != sets["WEIGHTS"].size())) {
          fail(dot(pp, "attributes"), "has a different number of JOINTS_n and WEIGHTS_n sets");
        }
        if (json* x = opt(p, "indices")) {
          const std::string ip = dot(pp, "indices");
          const size_t a = x->get<size_t>();
          const AccessorInfo& ai = accessors_[a];
          if (ai.type != "SCALAR" || (ai.ct != 5121 && ai.ct != 5123 && ai.ct != 5125) || ai.normalized) {
            fail(ip, idx("accessors", a) + " is " + (ai.normalized ? "normalized " : "") + ai.type + " " +
                         component_name(ai.ct) + "; indices are SCALAR UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
          }
          // Legal (all zeros), but tinygltf 2.7.0 refuses it with "invalid bufferView".
          if (!ai.has_view) fail(ip, idx("accessors", a) + " has no bufferView; onyx reads indices from a buffer view");
          use_accessor(a, Usage::Index, ip);
        }
        if (json* x = opt(p, "material")) {
          for (int64_t tc : material_texcoords_[x->get<size_t>()]) {
            if (!sets.count("TEXCOORD") || !sets["TEXCOORD"].count(tc)) {
              fail(dot(pp, "material"), idx("materials", x->get<size_t>()) + " uses TEXCOORD_" + std::to_string(tc) +
                                            ", which the primitive does not have");
            }
          }
        }
        const size_t nt = opt(p, "targets") ? p["targets"].size() : 0;
        if (k > 0 && nt != targets)
          fail(dot(pp, "targets"), "every primitive of a mesh has the same number of morph targets");
        targets = nt;
        for (size_t j = 0; j < nt; ++j) {
          for (auto& [n, v] : p["targets"][j].items()) {
            const std::string tp = idx(dot(pp, "targets"), j) + "." + n;
            if (!p["attributes"].contains(n)) fail(tp, "the primitive has no " + n + " attribute to morph");
            const size_t a = v.get<size_t>();
            use_accessor(a, Usage::Vertex, tp);
            if (accessors_[a].has_view) views_[accessors_[a].view].vertex_accessors.insert(a);
            if (accessors_[a].count != count) {
              fail(tp, idx("accessors", a) + " has " + std::to_string(accessors_[a].count) + " elements, the " +
                           "primitive's attributes " + std::to_string(count));
            }
          }
        }
      }
      if (json* w = opt(ms[i], "weights"); w && w->size() != targets) {
        fail(idx("meshes", i) + ".weights",
             "has " + std::to_string(w->size()) + " weights for " + std::to_string(targets) + " morph targets");
      }
    }
    for (size_t i = 0; i < nodes_.size(); ++i) {
      json& n = root_array("nodes")[i];
      if (json* w = opt(n, "weights")) {
        json& ps = root_array("meshes")[static_cast<size_t>(nodes_[i].mesh)]["primitives"];
        const size_t nt = opt(ps[0], "targets") ? ps[0]["targets"].size() : 0;
        if (w->size() != nt) {
          fail(idx("nodes", i) + ".weights",
               "has " + std::to_string(w->size()) + " weights, its mesh has " + std::to_string(nt) + " morph targets");
        }
      }
    }
  }

  void attribute_format(const std::string& n, size_t a, const std::string& ap,
                        std::map<std::string, std::set<int64_t>>& sets) {
    const AccessorInfo& ai = accessors_[a];
    const bool f = ai.ct == 5126, nu8 = ai.normalized && (ai.ct == 5121 || ai.ct == 5123);
    bool ok = true;
    const char* expect = "";
    std::string semantic = n;
    const size_t us = n.rfind('_');
    if (n[0] != '_' && us != std::string::npos && us + 1 < n.size() &&
        std::all_of(n.begin() + static_cast<long>(us) + 1, n.end(),
                    [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
      semantic = n.substr(0, us);
      if (semantic == "TEXCOORD" || semantic == "COLOR" || semantic == "JOINTS" || semantic == "WEIGHTS") {
        if (n.size() - us - 1 > 6) fail(ap, "an attribute set number that large is not valid");
        sets[semantic].insert(std::stol(n.substr(us + 1)));
      }
    }
    if (n == "POSITION") {
      ok = ai.type == "VEC3" && f;
      expect = "VEC3 FLOAT";
      if (ok && (ai.min.empty() || ai.max.empty()))
        fail(ap, idx("accessors", a) + " needs min and max (required for POSITION)");
    } else if (n == "NORMAL") {
      ok = ai.type == "VEC3" && f;
      expect = "VEC3 FLOAT";
    } else if (n == "TANGENT") {
      ok = ai.type == "VEC4" && f;
      expect = "VEC4 FLOAT";
    } else if (semantic == "TEXCOORD" && semantic != n) {
      ok = ai.type == "VEC2" && (f || nu8);
      expect = "VEC2 FLOAT, or normalized UNSIGNED_BYTE or UNSIGNED_SHORT";
    } else if (semantic == "COLOR" && semantic != n) {
      ok = (ai.type == "VEC3" || ai.type == "VEC4") && (f || nu8);
      expect = "VEC3 or VEC4, FLOAT or normalized UNSIGNED_BYTE or UNSIGNED_SHORT";
    } else if (semantic == "JOINTS" && semantic != n) {
      ok = ai.type == "VEC4" && !ai.normalized && (ai.ct == 5121 || ai.ct == 5123);
      expect = "VEC4 UNSIGNED_BYTE or UNSIGNED_SHORT";
    } else if (semantic == "WEIGHTS" && semantic != n) {
      ok = ai.type == "VEC4" && (f || nu8);
      expect = "VEC4 FLOAT, or normalized UNSIGNED_BYTE or UNSIGNED_SHORT";
    } else if (n[0] != '_') {
      fail(ap, quote(n) +
                   " is not a glTF attribute name (POSITION, NORMAL, TANGENT, TEXCOORD_n, COLOR_n, "
                   "JOINTS_n, WEIGHTS_n, or an application-specific name starting with '_')");
    } else {
      ok = ai.ct != 5125;
      expect = "a type other than UNSIGNED_INT";
    }
    if (!ok) {
      fail(ap, idx("accessors", a) + " is " + (ai.normalized ? "normalized " : "") + ai.type + " " +
                   component_name(ai.ct) + "; " + n + " must be " + expect);
    }
  }

  // Each accessor inside its buffer view, each view inside its buffer: overflow-safe, in bytes.
  void sizes_and_usage() {
    // The accessors a primitive reads first, so that the message names the use.
    json& ms = root_array("meshes");
    for (size_t i = 0; i < ms.size(); ++i) {
      json& ps = ms[i]["primitives"];
      for (size_t k = 0; k < ps.size(); ++k) {
        const std::string pp = idx(idx("meshes", i) + ".primitives", k);
        for (auto& [n, v] : ps[k]["attributes"].items()) accessor_fits(v.get<size_t>(), dot(pp, "attributes." + n));
        if (json* x = opt(ps[k], "indices")) accessor_fits(x->get<size_t>(), dot(pp, "indices"));
      }
    }
    for (size_t v = 0; v < views_.size(); ++v) {
      const ViewInfo& vi = views_[v];
      view_fits(v, idx("bufferViews", v), "");
      if (vi.usage == Usage::Vertex && vi.stride == 0 && vi.vertex_accessors.size() > 1) {
        fail(idx("bufferViews", v),
             "holds " + std::to_string(vi.vertex_accessors.size()) +
                 " vertex attribute accessors and no byteStride (it must say how they interleave)");
      }
    }
    for (size_t a = 0; a < accessors_.size(); ++a) accessor_fits(a, idx("accessors", a));
  }

  // A buffer view inside its buffer's byteLength. `via` prefixes the message ("accessors[1]
  // reads bufferViews[1], which ").
  void view_fits(size_t v, const std::string& where, const std::string& via) const {
    const ViewInfo& vi = views_[v];
    const uint64_t bl = buffers_[vi.buffer].length;
    if (vi.offset > bl || vi.length > bl - vi.offset) {
      fail(where, via + "covers bytes " + std::to_string(vi.offset) + ".." + std::to_string(vi.offset + vi.length) +
                      " of " + idx("buffers", vi.buffer) + ", which has " + std::to_string(bl) +
                      " bytes (its byteLength): a short buffer");
    }
  }

  // An accessor inside its buffer view (and the view inside its buffer), overflow-safe.
  void accessor_fits(size_t a, const std::string& where) const {
    const AccessorInfo& ai = accessors_[a];
    const std::string an = idx("accessors", a);
    const std::string who = where == an ? "" : an + " ";  // the message's subject when `where` is a use
    if (!ai.has_view) return;
    const ViewInfo& vi = views_[ai.view];
    const std::string vn = idx("bufferViews", ai.view);
    view_fits(ai.view, where, an + " reads " + vn + ", which ");
    if (ai.offset % ai.csize != 0) {
      fail(where, who + "byteOffset " + std::to_string(ai.offset) + " is not a multiple of the component size " +
                      std::to_string(ai.csize));
    }
    if ((vi.offset + ai.offset) % ai.csize != 0) {
      fail(where, who + "starts at byte " + std::to_string(vi.offset + ai.offset) + " of its buffer (" + vn +
                      ".byteOffset + byteOffset), not a multiple of the component size " + std::to_string(ai.csize));
    }
    if (ai.type.rfind("MAT", 0) == 0 && (ai.offset % 4 != 0 || (vi.offset + ai.offset) % 4 != 0)) {
      fail(where, who + "is a matrix accessor, which must start on a 4-byte boundary");
    }
    if (vi.stride != 0 && vi.stride < ai.elem) {
      fail(where, who + "has elements of " + std::to_string(ai.elem) + " bytes, more than " + vn + ".byteStride " +
                      std::to_string(vi.stride));
    }
    const uint64_t stride = vi.stride != 0 ? vi.stride : ai.elem;
    uint64_t span = 0, end = 0;
    const bool overflow = __builtin_mul_overflow(stride, ai.count - 1, &span) ||
                          __builtin_add_overflow(span, ai.elem, &span) || __builtin_add_overflow(span, ai.offset, &end);
    if (overflow || end > vi.length) {
      fail(where, who + "reads bytes " + std::to_string(ai.offset) + ".." +
                      (overflow ? "(beyond 2^64)" : std::to_string(end)) + " of " + vn + ", which has " +
                      std::to_string(vi.length) + " (count " + std::to_string(ai.count) + " of " + ai.type + " " +
                      component_name(ai.ct) + ", stride " + std::to_string(stride) + ")");
    }
  }

  // Local transforms (matrix: not projective, decomposable, not singular; TRS: no zero scale),
  // then world transforms (float range, not singular).
  void transforms() {
    for (size_t i = 0; i < nodes_.size(); ++i) {
      const double* m = nodes_[i].local;
      const bool has_matrix = nodes_[i].has_matrix;
      const std::string where = idx("nodes", i) + (has_matrix ? ".matrix" : ".scale");
      if (has_matrix && (m[3] != 0.0 || m[7] != 0.0 || m[11] != 0.0 || m[15] != 1.0)) {
        fail(where, "is projective (its last row is " + num(m[3]) + ", " + num(m[7]) + ", " + num(m[11]) + ", " +
                        num(m[15]) + ", not 0, 0, 0, 1): " + node_name(i) + " needs a TRS-decomposable matrix");
      }
      double len[3];
      for (int c = 0; c < 3; ++c) {
        len[c] = std::sqrt(m[4 * c] * m[4 * c] + m[4 * c + 1] * m[4 * c + 1] + m[4 * c + 2] * m[4 * c + 2]);
        if (!(len[c] >= kMinScale)) {
          const char* axis = c == 0 ? "x" : c == 1 ? "y" : "z";
          fail(where, std::string("is singular: its ") + axis + " scale is " +
                          num(has_matrix ? len[c] : nodes_[i].scale[c]) + ", which collapses " + node_name(i) +
                          " to a plane, a line or a point");
        }
        if (!(len[c] <= kMaxFloat)) fail(where, "scales " + node_name(i) + " beyond the float range");
      }
      if (has_matrix) {
        for (int a = 0; a < 3; ++a) {
          for (int b = a + 1; b < 3; ++b) {
            const double d =
                (m[4 * a] * m[4 * b] + m[4 * a + 1] * m[4 * b + 1] + m[4 * a + 2] * m[4 * b + 2]) / (len[a] * len[b]);
            if (std::abs(d) > kShearTolerance) {
              fail(where, "is sheared (columns " + std::to_string(a) + " and " + std::to_string(b) +
                              " are not perpendicular): " + node_name(i) +
                              " needs a matrix decomposable into translation, rotation and scale");
            }
          }
        }
      }
    }
    // World transforms, parents first (the hierarchy is a forest now).
    std::vector<std::array<double, 16>> world(nodes_.size());
    std::vector<size_t> order;
    for (size_t i = 0; i < nodes_.size(); ++i) {
      if (nodes_[i].parent < 0) order.push_back(i);
    }
    for (size_t k = 0; k < order.size(); ++k) {
      const size_t i = order[k];
      const double* l = nodes_[i].local;
      std::array<double, 16>& w = world[i];
      if (nodes_[i].parent < 0) {
        std::copy(l, l + 16, w.begin());
      } else {
        const std::array<double, 16>& p = world[static_cast<size_t>(nodes_[i].parent)];
        for (int c = 0; c < 4; ++c) {
          for (int r = 0; r < 4; ++r) {
            double s = 0.0;
            for (int j = 0; j < 4; ++j) s += p[static_cast<size_t>(4 * j + r)] * l[4 * c + j];
            w[static_cast<size_t>(4 * c + r)] = s;
          }
        }
      }
      for (int c = 0; c < 4; ++c) {
        const double x = w[static_cast<size_t>(4 * c)], y = w[static_cast<size_t>(4 * c + 1)],
                     z = w[static_cast<size_t>(4 * c + 2)];
        const double len = std::sqrt(x * x + y * y + z * z);
        if (!(len <= kMaxFloat)) {
          fail(idx("nodes", i),
               "its world transform (its ancestors' and its own) leaves the float range: " + node_name(i));
        }
        if (c < 3 && !(len >= kMinScale)) {
          fail(idx("nodes", i), "its world transform (its ancestors' and its own) is singular (an axis scaled by " +
                                    num(len) + "): " + node_name(i));
        }
      }
      for (size_t c : nodes_[i].children) order.push_back(c);
    }
  }

  // Buffers' and images' bytes, before anything is read: where they are and how large.
  void resources() {
    for (size_t i = 0; i < buffers_.size(); ++i) {
      BufferInfo& b = buffers_[i];
      const std::string bp = idx("buffers", i);
      if (b.uri.empty()) {
        if (!glb_ || i != 0) fail(bp, "has no uri (only the first buffer of a .glb may omit it, for the BIN chunk)");
        if (!glb_->has_bin) fail(bp, "refers to the .glb's BIN chunk, but the file has none");
        b.kind = BufferInfo::Kind::Glb;
        if (glb_->bin_length < b.length) {
          fail(dot(bp, "byteLength"),
               std::to_string(b.length) + ", but the BIN chunk has " + std::to_string(glb_->bin_length) + " bytes");
        }
        continue;
      }
      if (b.uri.rfind("data:", 0) == 0) {
        b.kind = BufferInfo::Kind::Data;
        const std::string why = parse_data_uri(b.uri, b.data);
        if (!why.empty()) fail(dot(bp, "uri"), why);
        if (b.data.media != "application/octet-stream" && b.data.media != "application/gltf-buffer") {
          fail(dot(bp, "uri"),
               "a buffer's data: URI must be application/octet-stream or application/gltf-buffer, not " +
                   quote(b.data.media));
        }
        if (b.data.length != b.length) {
          fail(dot(bp, "byteLength"), std::to_string(b.length) + ", but the data: URI holds " +
                                          std::to_string(b.data.length) + " bytes (they must be equal)");
        }
        continue;
      }
      b.kind = BufferInfo::Kind::File;
      b.resolved = resolve(b.uri, dot(bp, "uri"));
      const FileStat st = checked_file(b.uri, b.resolved, dot(bp, "uri"));
      if (st.size > kMaxGltfFileBytes) {
        fail(dot(bp, "uri"), quote(b.uri) + " has " + std::to_string(st.size) + " bytes, more than onyx's limit of " +
                                 mib(kMaxGltfFileBytes) + " for a buffer file");
      }
      if (st.size != b.length) {
        fail(dot(bp, "byteLength"), std::to_string(b.length) + ", but " + quote(b.uri) + " has " +
                                        std::to_string(st.size) + " bytes (they must be equal)");
      }
    }
    for (size_t i = 0; i < images_.size(); ++i) {
      ImageInfo& im = images_[i];
      const std::string ip = idx("images", i);
      const std::string what = im.uri.empty() || im.uri.rfind("data:", 0) == 0 ? ip : ip + " (" + quote(im.uri) + ")";
      Peek peek;
      uint64_t size = 0;
      if (im.has_view) {
        const ViewInfo& vi = views_[im.view];
        use_view(im.view, Usage::Image, dot(ip, "bufferView"));
        size = vi.length;
        peek = [this, &vi](uint64_t off, unsigned char* out, size_t n) {
          if (off >= vi.length) return size_t{0};
          return buffer_read(vi.buffer, vi.offset + off, out,
                             static_cast<size_t>(std::min<uint64_t>(n, vi.length - off)));
        };
      } else if (im.uri.rfind("data:", 0) == 0) {
        im.is_data = true;
        const std::string why = parse_data_uri(im.uri, im.data);
        if (!why.empty()) fail(dot(ip, "uri"), why);
        if (im.data.media != "image/png" && im.data.media != "image/jpeg") {
          fail(dot(ip, "uri"), "an image's data: URI must be image/png or image/jpeg, not " + quote(im.data.media));
        }
        size = im.data.length;
        peek = [&im](uint64_t off, unsigned char* out, size_t n) {
          return base64_read(im.data.payload, im.data.length, off, out, n);
        };
        if (im.mime.empty()) im.mime = im.data.media;
      } else {
        im.resolved = resolve(im.uri, dot(ip, "uri"));
        size = checked_file(im.uri, im.resolved, dot(ip, "uri")).size;
        const std::string p = im.resolved;
        peek = [p](uint64_t off, unsigned char* out, size_t n) { return read_at(p, off, out, n); };
      }
      if (size > kMaxGltfImageFileBytes) {
        fail(what, std::to_string(size) + " bytes of image data, more than onyx's limit of " +
                       mib(kMaxGltfImageFileBytes) + " for an image");
      }
      const std::string why = read_image_header(peek, size, im.header);
      if (!why.empty()) fail(what, why);
      if (!im.mime.empty() && im.mime != im.header.mime) {
        fail(what, "is declared " + im.mime + " but holds " + im.header.mime + " data");
      }
      const ImageHeader& h = im.header;
      if (h.width < 1 || h.height < 1 || h.width > static_cast<uint32_t>(kMaxTextureSize) ||
          h.height > static_cast<uint32_t>(kMaxTextureSize)) {
        fail(what, std::to_string(h.width) + "x" + std::to_string(h.height) + " pixels: onyx's textures are 1 to " +
                       std::to_string(kMaxTextureSize) +
                       " pixels a side (read from the image's header, before decoding)");
      }
    }
  }

  std::string resolve(const std::string& uri, const std::string& jp) const {
    std::string why;
    const std::string p = resolve_uri(uri, dir_, why);
    if (p.empty()) fail(jp, quote(uri) + " is " + why);
    return p;
  }

  // A file a URI names: it must exist and be a regular file.
  FileStat checked_file(const std::string& uri, const std::string& resolved, const std::string& jp) const {
    const FileStat st = stat_file(resolved);
    const std::string named = quote(uri) + (resolved == uri ? "" : " (" + resolved + ")");
    if (!st.exists) fail(jp, named + " cannot be opened: " + st.error);
    if (!st.regular) fail(jp, named + " is " + st.kind + ", not a file");
    if (st.size == 0) fail(jp, named + " is empty");
    return st;
  }

  // Bytes of a buffer, from the .glb's BIN chunk, its data: URI or its file.
  size_t buffer_read(size_t b, uint64_t off, unsigned char* out, size_t n) const {
    const BufferInfo& bi = buffers_[b];
    if (off >= bi.length) return 0;
    n = static_cast<size_t>(std::min<uint64_t>(n, bi.length - off));
    switch (bi.kind) {
      case BufferInfo::Kind::Glb: std::memcpy(out, bytes_.data() + glb_->bin_offset + off, n); return n;
      case BufferInfo::Kind::Data: return base64_read(bi.data.payload, bi.data.length, off, out, n);
      default: return read_at(bi.resolved, off, out, n);
    }
  }

  // The memory the scene will take: buffers, decoded images (tinygltf's decoded pixels and the
  // RGBA8 texture), and the loader's decoded vertex data (doubles, then floats) per instance.
  void budget() {
    uint64_t buffers = 0, images = 0, vertices = 0;
    for (const BufferInfo& b : buffers_) buffers = sat_add(buffers, b.length);
    for (const ImageInfo& im : images_) {
      const uint64_t px = uint64_t{im.header.width} * im.header.height;
      images += px * 4 * im.header.bytes_per_channel + px * 4;
    }
    std::vector<uint64_t> instances(count("meshes"), 0);
    for (const NodeInfo& n : nodes_) {
      if (n.mesh >= 0) ++instances[static_cast<size_t>(n.mesh)];
    }
    json& ms = root_array("meshes");
    for (size_t i = 0; i < ms.size(); ++i) {
      for (json& p : ms[i]["primitives"]) {
        uint64_t bytes = 0;
        for (auto& [n, v] : p["attributes"].items()) {
          const AccessorInfo& ai = accessors_[v.get<size_t>()];
          bytes = sat_add(bytes, sat_mul(ai.count, ai.comps * 12));
        }
        if (json* x = opt(p, "indices")) bytes = sat_add(bytes, sat_mul(accessors_[x->get<size_t>()].count, 12));
        vertices = sat_add(vertices, sat_mul(bytes, instances[i]));
      }
    }
    const uint64_t total = sat_add(sat_add(buffers, images), vertices);
    if (limits_.max_bytes != 0 && total > limits_.max_bytes) {
      throw Error(file_ + ": the scene needs about " + mib(total) + " (buffers " + mib(buffers) + ", decoded images " +
                  mib(images) + ", vertex data " + mib(vertices) + "), more than the memory budget of " +
                  mib(limits_.max_bytes) + ": raise --max-memory, or use smaller images or fewer vertices");
    }
  }

  // ---- data ----

  // Component c of element e of an accessor, as stored (integers not normalized).
  static double component(const unsigned char* p, int64_t ct) {
    switch (ct) {
      case 5120: return static_cast<double>(static_cast<int8_t>(*p));
      case 5121: return static_cast<double>(*p);
      case 5122: {
        int16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      case 5123: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      case 5125: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
      default: {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      }
    }
  }

  // Calls fn(e, v) for each element e, v its components as stored (matrix columns unpadded).
  // An accessor without a buffer view is all zeros: its element 0 stands for all.
  template <typename Fn>
  void each_element(size_t a, Fn&& fn) {
    const AccessorInfo& ai = accessors_[a];
    double v[16] = {};
    if (!ai.has_view) {
      fn(uint64_t{0}, v);
      return;
    }
    const ViewInfo& vi = views_[ai.view];
    const unsigned char* base = buffer_bytes(vi.buffer) + vi.offset + ai.offset;
    const uint64_t stride = vi.stride != 0 ? vi.stride : ai.elem;
    const bool mat = ai.type.rfind("MAT", 0) == 0;
    const size_t rows = mat ? static_cast<size_t>(ai.type[3] - '0') : ai.comps;
    const size_t column = mat ? (rows * ai.csize + 3) / 4 * 4 : rows * ai.csize;
    for (uint64_t e = 0; e < ai.count; ++e) {
      for (size_t c = 0; c < ai.comps; ++c) {
        v[c] = component(base + e * stride + (c / rows) * column + (c % rows) * ai.csize, ai.ct);
      }
      fn(e, static_cast<const double*>(v));
    }
  }

  const unsigned char* buffer_bytes(size_t b) {
    const BufferInfo& bi = buffers_[b];
    if (bi.kind == BufferInfo::Kind::Glb) return bytes_.data() + glb_->bin_offset;
    auto it = loaded_.find(b);
    if (it == loaded_.end()) {
      std::vector<unsigned char> d(static_cast<size_t>(bi.length));
      if (buffer_read(b, 0, d.data(), d.size()) != d.size()) {
        fail(idx("buffers", b), "could not read its " + std::to_string(bi.length) + " bytes" +
                                    (bi.kind == BufferInfo::Kind::File ? " from " + quote(bi.uri) : ""));
      }
      it = loaded_.emplace(b, std::move(d)).first;
    }
    return it->second.data();
  }

  // Finite floats and the declared bounds (as the validator: min and max are the data's,
  // compared as float32 for FLOAT accessors). `where` is the first use's path.
  void check_values(size_t a, const std::string& where) {
    if (checked_[a]) return;
    checked_[a] = true;
    const AccessorInfo& ai = accessors_[a];
    if (ai.sparse) return;  // the bounds apply to the data with the sparse values substituted
    const std::string an = idx("accessors", a);
    double lo[16], hi[16];
    std::fill(lo, lo + 16, kInf);
    std::fill(hi, hi + 16, -kInf);
    each_element(a, [&](uint64_t e, const double* v) {
      for (size_t c = 0; c < ai.comps; ++c) {
        if (!std::isfinite(v[c])) {
          fail(where, (where == an ? "" : an + " ") + "element " + std::to_string(e) + " component " +
                          std::to_string(c) + " is not a finite number (" + (std::isnan(v[c]) ? "NaN" : "infinite") +
                          ")");
        }
        lo[c] = std::min(lo[c], v[c]);
        hi[c] = std::max(hi[c], v[c]);
      }
    });
    auto declared = [&](double x) { return ai.ct == 5126 ? static_cast<double>(static_cast<float>(x)) : x; };
    for (size_t c = 0; c < ai.comps; ++c) {
      if (!ai.min.empty() && declared(ai.min[c]) != lo[c]) {
        fail(idx(an + ".min", c), "declares " + num(ai.min[c]) + ", but the smallest value in the data is " +
                                      num(lo[c]) + " (min and max must be the data's bounds)");
      }
      if (!ai.max.empty() && declared(ai.max[c]) != hi[c]) {
        fail(idx(an + ".max", c), "declares " + num(ai.max[c]) + ", but the largest value in the data is " +
                                      num(hi[c]) + " (min and max must be the data's bounds)");
      }
    }
  }

  // Per use: unit normals and tangents, colours in [0, 1], indices in range and not the
  // primitive-restart value; then every accessor's values.
  void data() {
    checked_.assign(accessors_.size(), false);
    json& ms = root_array("meshes");
    for (size_t i = 0; i < ms.size(); ++i) {
      json& ps = ms[i]["primitives"];
      for (size_t k = 0; k < ps.size(); ++k) {
        json& p = ps[k];
        const std::string pp = idx(idx("meshes", i) + ".primitives", k);
        uint64_t vertices = std::numeric_limits<uint64_t>::max();
        for (auto& [key, v] : p["attributes"].items()) {
          const std::string n = key;  // a variable the lambdas below can capture (clang 14)
          const size_t a = v.get<size_t>();
          const std::string ap = dot(pp, "attributes." + n);
          const AccessorInfo& ai = accessors_[a];
          const std::string an = idx("accessors", a);
          vertices = std::min(vertices, ai.count);
          check_values(a, ap);
          if (ai.sparse) continue;
          if (n == "NORMAL" || n == "TANGENT") {
            each_element(a, [&](uint64_t e, const double* x) {
              const double len = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
              if (!(std::abs(len - 1.0) <= kUnitVec3Tolerance)) {
                fail(ap, an + " element " + std::to_string(e) + " has length " + num(len) + "; " + n +
                             " vectors must be unit length");
              }
              if (n == "TANGENT" && x[3] != 1.0 && x[3] != -1.0) {
                fail(ap, an + " element " + std::to_string(e) + " has w = " + num(x[3]) + "; a TANGENT's w is 1 or -1");
              }
            });
          }
          if (n.rfind("COLOR_", 0) == 0 && ai.ct == 5126) {
            each_element(a, [&](uint64_t e, const double* x) {
              for (size_t c = 0; c < ai.comps; ++c) {
                if (x[c] < 0.0 || x[c] > 1.0) {
                  fail(ap, an + " element " + std::to_string(e) + " component " + std::to_string(c) + " is " +
                               num(x[c]) + "; colours are in [0, 1]");
                }
              }
            });
          }
        }
        if (json* x = opt(p, "indices")) {
          const size_t a = x->get<size_t>();
          const std::string ip = dot(pp, "indices");
          check_values(a, ip);
          if (accessors_[a].sparse) continue;
          const int64_t ct = accessors_[a].ct;
          const double restart = ct == 5121 ? 255.0 : ct == 5123 ? 65535.0 : 4294967295.0;
          each_element(a, [&](uint64_t e, const double* v) {
            if (v[0] >= static_cast<double>(vertices)) {
              fail(ip, "index " + std::to_string(static_cast<uint64_t>(v[0])) + " at element " + std::to_string(e) +
                           " is out of range (the primitive has " + std::to_string(vertices) + " vertices)");
            }
            if (v[0] == restart) {
              fail(ip, "index " + std::to_string(static_cast<uint64_t>(v[0])) + " at element " + std::to_string(e) +
                           " is the primitive restart value, which glTF does not allow");
            }
          });
        }
      }
    }
    for (size_t a = 0; a < accessors_.size(); ++a) check_values(a, idx("accessors", a));
    loaded_.clear();
  }

  // The external URIs as the absolute paths they resolved to (see ValidatedGltf).
  void rewrite_uris() {
    for (size_t i = 0; i < buffers_.size(); ++i) {
      if (buffers_[i].kind == BufferInfo::Kind::File) doc_["buffers"][i]["uri"] = tinygltf_uri(buffers_[i].resolved);
    }
    for (size_t i = 0; i < images_.size(); ++i) {
      if (!images_[i].resolved.empty()) doc_["images"][i]["uri"] = tinygltf_uri(images_[i].resolved);
    }
  }

  std::string file_;
  json& doc_;
  const Glb* glb_;
  const std::vector<unsigned char>& bytes_;
  const GltfLimits& limits_;
  std::filesystem::path dir_;
  std::set<std::string> used_;
  size_t light_count_ = 0;
  std::vector<BufferInfo> buffers_;
  std::vector<ViewInfo> views_;
  std::vector<AccessorInfo> accessors_;
  std::vector<ImageInfo> images_;
  std::vector<NodeInfo> nodes_;
  std::vector<std::set<int64_t>> material_texcoords_;
  std::vector<std::pair<std::string, std::vector<size_t>>> scene_nodes_;
  std::map<size_t, std::vector<unsigned char>> loaded_;
  std::vector<bool> checked_;
};

}  // namespace

ValidatedGltf validate_gltf(const std::string& path, const GltfLimits& limits) {
  std::vector<unsigned char> bytes = read_scene_file(path);
  ValidatedGltf out;
  out.binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  Glb glb;
  size_t json_offset = 0, json_length = bytes.size();
  if (out.binary) {
    glb = parse_glb(bytes, path);
    json_offset = glb.json_offset;
    json_length = glb.json_length;
  }
  check_nesting(bytes.data() + json_offset, json_length, json_offset, path);
  json doc = parse_json(bytes.data() + json_offset, json_length, json_offset, path);
  Validator(path, doc, out.binary ? &glb : nullptr, bytes, limits).run();

  const std::string text = doc.dump();
  if (!out.binary) {
    out.bytes.assign(text.begin(), text.end());
    return out;
  }
  // The .glb again, around the rewritten JSON (padded with spaces) and the same BIN chunk.
  const size_t json_padded = (text.size() + 3) / 4 * 4;
  const size_t total = 12 + 8 + json_padded + (glb.has_bin ? 8 + glb.bin_length : 0);
  if (total > std::numeric_limits<uint32_t>::max()) throw Error(path + ": GLB: more than 4 GiB once rewritten");
  auto u32 = [&](size_t v) {
    for (int k = 0; k < 4; ++k) out.bytes.push_back(static_cast<unsigned char>(v >> (8 * k)));
  };
  out.bytes.reserve(total);
  out.bytes.insert(out.bytes.end(), {'g', 'l', 'T', 'F'});
  u32(2);
  u32(total);
  u32(json_padded);
  u32(0x4E4F534Au);
  out.bytes.insert(out.bytes.end(), text.begin(), text.end());
  out.bytes.resize(out.bytes.size() + json_padded - text.size(), ' ');
  if (glb.has_bin) {
    u32(glb.bin_length);
    u32(0x004E4942u);
    out.bytes.insert(out.bytes.end(), bytes.begin() + static_cast<long>(glb.bin_offset),
                     bytes.begin() + static_cast<long>(glb.bin_offset + glb.bin_length));
  }
  return out;
}

}  // namespace onyx
