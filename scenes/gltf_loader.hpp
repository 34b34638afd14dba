// glTF 2.0 (.gltf and .glb) into the scene model, through tinygltf.
//
// What is read: the default scene's node hierarchy (scene 0 if none is named default; every root
// node if the file has no scenes), each node's TRS or matrix composed down the hierarchy; mesh
// primitives in mode TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN (converted to triangles), LINES,
// LINE_STRIP, LINE_LOOP (converted to segments) or POINTS (Scene::lines), indexed (u8/u16/u32) or
// not; POSITION and NORMAL (float vec3), TEXCOORD_0 (float or normalized
// u8/u16 vec2, padded to (s, t, 0, 1)), COLOR_0 (vec3 or vec4, float or normalized u8/u16; vec3
// gets alpha 1). A primitive without NORMAL gets flat normals (as glTF requires): it is
// de-indexed, three vertices per triangle, each with its face normal. Materials, textures
// (decoded PNG/JPEG to RGBA8, row 0 at the bottom), KHR_lights_punctual, cameras, and the onyx
// extras (scenes/scene.hpp, SceneMaterial), KHR_materials_volume's thicknessFactor. Not applied,
// with a sentence in Scene::warnings: skins (the bind pose), morph targets (the base shape),
// animations (the file's transforms); a scene with nothing to draw is a warning too. Refused:
// sparse accessors, texture coordinate sets other than 0 (refused when a material
// asks for one), samplers (onyx's texture unit state is the technique's choice).
//
// Before tinygltf runs, scenes/gltf_validate.hpp checks the file by the Khronos validator's
// rules (nesting depth, schema types and ranges, references, sizes, transforms, URIs, image
// headers, the memory budget).
//
// Every failure is an onyx::Error "FILE: JSON_PATH: reason", for example
//   scene.gltf: meshes[2].primitives[0].attributes.POSITION: accessors[3] reads bytes 0..96 of
//   bufferViews[1], which has 48
// Counts are capped (kMaxGltfVertices, kMaxGltfIndices); the node hierarchy is walked without
// recursion, and a node reached twice (a cycle or a shared child) is an error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "scenes/scene.hpp"

namespace onyx {

constexpr size_t kMaxGltfVertices = 50'000'000;  // per accessor and per scene
constexpr size_t kMaxGltfIndices = 150'000'000;  // per accessor and per scene

struct GltfLimits {
  uint64_t max_bytes = 0;  // 0: no limit; the budget for the scene's buffers, decoded images and vertex data
};

// Validates (scenes/gltf_validate.hpp), loads and finalizes (scenes/scene.hpp: finalize) a scene.
// Throws onyx::Error.
Scene load_gltf(const std::string& path, const GltfLimits& limits = {});

}  // namespace onyx
