// The plain-glTF corpus (issue 23, item 8): small glTF 2.0 scenes written the way Blender's glTF
// exporter writes them, with no `extras` at all, so the loader and the frame are tried on files
// as users bring them. Generated here like the bundled suite (scenes/scene_suite.hpp):
// build/bin/make_scenes scenes/data writes them as scenes/data/plain/<name>.gltf.
//
// The exporter's conventions followed: Y up, metres; one object = one node with translation,
// rotation and scale (identity parts left out) and a mesh of one primitive (one material);
// vertices in the object's own space; NORMAL always on triangles, none on lines and points;
// TEXCOORD_0 only where a texture reads it, V flipped as the exporter flips it; u16 indices;
// POSITION accessors with min and max; the triangle mode left out (the default); materials
// double-sided (Blender's default, backface culling off) with factors at the glTF default left
// out (so a perfect metal has no metallicFactor); KHR_lights_punctual in candela (point, spot)
// and lux (directional); cameras with aspectRatio 16:9 (Blender's 1920x1080), znear 0.1 and
// zfar 100; KHR_materials_* only where used and listed in extensionsUsed. docs/scenes.md ("The
// plain-glTF corpus") lists the scenes and what each exercises.
//
// Deterministic: the same bytes on every run (scenes/gltf_writer.hpp).
#pragma once

#include <string>
#include <vector>

namespace onyx {

// The corpus's scenes, in a fixed order: mirror-room, glass-slab, thin-pane,
// no-lights-no-camera, lines-points, two-cameras, animated. Scene N is file N + ".gltf".
std::vector<std::string> plain_suite_names();

// The text of one scene's .gltf file; throws std::invalid_argument for an unknown name.
std::string plain_suite_gltf(const std::string& name);

// Writes every scene as DIR/<name>.gltf (creating DIR). Throws std::runtime_error on an I/O error.
void write_plain_suite(const std::string& dir);

}  // namespace onyx
