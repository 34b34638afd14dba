// glTF 2.0 by the Khronos validator's rules, checked on the raw file before tinygltf parses it.
//
// Steps, in order; the first failure throws onyx::Error "FILE: JSON_PATH: reason":
//  1. The file: a regular file (or a pipe) of at most kMaxGltfFileBytes. A .glb's header and
//     chunk lengths are checked against the file's size; its JSON chunk is what is validated.
//  2. Nesting: a plain scan of the JSON bytes (strings and escapes respected) refuses nesting
//     deeper than kMaxGltfJsonDepth before any JSON parser runs (tinygltf's recursion overflows
//     the stack at some 20,000 levels).
//  3. JSON: parsed by nlohmann; a syntax error names its byte offset.
//  4. The schema: every property of the core schema and of the extensions onyx knows has the
//     stated type and range (indices integers >= 0 and inside their array, factors in [0, 1],
//     yfov in (0, pi), enums, array lengths), and the validator's semantic errors: the node
//     hierarchy (one parent, no loops, scene nodes are roots), matrix or TRS (decomposable,
//     unit rotations), accessor formats per attribute, sizes of accessors in buffer views and of
//     buffer views in buffers (overflow-safe), alignments, buffer view usage.
//  5. Extensions: each extensionsRequired entry must be in extensionsUsed and be one onyx
//     implements (kGltfImplementedExtensions); each extension object must be declared.
//  6. Node transforms: a singular matrix (a zero scale) or a projective one (last row not
//     0, 0, 0, 1) is refused naming the node and the camera or light it carries; so is a world
//     transform that underflows to singular or leaves the float range.
//  7. Resources: URIs are resolved relative to the file's folder, or are absolute paths or
//     file:// URIs (percent-decoded); what they name must be a regular file (a directory or a
//     device is refused by name), buffers must match their byteLength (a .bin is stat'ed, a
//     data: URI's decoded length computed, before anything is read), images must be PNG or
//     JPEG files of at most kMaxGltfImageFileBytes whose header (read before decoding) gives
//     at most kMaxTextureSize pixels a side.
//  8. The budget: buffers + decoded images + the loader's decoded vertex data, against
//     GltfLimits::max_bytes (scenes/gltf_loader.hpp), before anything large is allocated.
//  9. Data: accessor values against their declared min/max, non-finite floats, indices in range
//     (and not the primitive-restart value), unit normals, clamped colours.
// Not checked (onyx reads none of them): animation and skin semantics beyond their schema and
// references, morph target semantics beyond counts, sparse accessors' data.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scenes/gltf_loader.hpp"

namespace onyx {

constexpr int kMaxGltfJsonDepth = 64;
constexpr uint64_t kMaxGltfFileBytes = uint64_t{2} << 30;         // .gltf, .glb, .bin
constexpr uint64_t kMaxGltfImageFileBytes = uint64_t{256} << 20;  // one image file or image data

// The extensions onyx reads (scenes/gltf_loader.cpp); a file may require only these.
inline constexpr const char* kGltfImplementedExtensions[] = {"KHR_lights_punctual", "KHR_materials_transmission",
                                                             "KHR_materials_ior", "KHR_materials_specular",
                                                             "KHR_materials_volume"};

// What tinygltf is to parse once the file is valid: the JSON (or a .glb rebuilt around it) with
// every external URI replaced by the absolute path it resolved to, so that tinygltf, given an
// empty base directory, reads exactly the files that were checked (tinygltf 2.7.0 joins an
// absolute URI to the base directory, knows no file:// and decodes '+' as a space).
struct ValidatedGltf {
  bool binary = false;
  std::vector<unsigned char> bytes;
};

// Throws onyx::Error naming the file, the JSON path and the reason.
ValidatedGltf validate_gltf(const std::string& path, const GltfLimits& limits);

}  // namespace onyx
