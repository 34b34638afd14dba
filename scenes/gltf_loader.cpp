#include "scenes/gltf_loader.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <tiny_gltf.h>  // a system header (/usr/include): its warnings are not ours

#include "pipeline/api.hpp"
#include "scenes/gltf_validate.hpp"

namespace onyx {

namespace {

using tinygltf::Model;

std::string idx(const char* array, size_t i) { return std::string(array) + "[" + std::to_string(i) + "]"; }

class Loader {
 public:
  Loader(const std::string& path, const Model& model) : path_(path), m_(model) {}

  [[noreturn]] void fail(const std::string& json_path, const std::string& reason) const {
    throw Error(path_ + ": " + json_path + ": " + reason);
  }

  Scene run();

 private:
  struct Decoded {
    size_t count = 0;
    int components = 0;
    std::vector<double> values;  // count * components
  };

  // Reads accessor `ai` (referenced from `where`) as doubles; checks every bound. allowed:
  // accepted component types for non-float data must be normalized unless `integer`.
  Decoded read_accessor(int ai, const std::string& where, std::initializer_list<int> types, bool allow_float,
                        bool allow_normalized_int, bool integer, size_t cap) const;
  void load_materials(Scene& s) const;
  void load_textures(Scene& s) const;
  void load_primitive(Scene& s, size_t node, size_t mesh, size_t prim, const glm::mat4& world);
  void load_line_set(Scene& s, const SceneMesh& sm, std::vector<uint32_t> elems, int mode, const std::string& ip,
                     int material, const std::string& pp);
  int material_index(Scene& s, int material, const std::string& pp);
  bool mesh_is_clip_surface(size_t mesh) const;
  glm::mat4 local_matrix(size_t node) const;
  double finite(double v, const std::string& where) const {
    if (!std::isfinite(v)) fail(where, "not a finite number");
    return v;
  }
  float to_float(double v, const std::string& where) const {
    finite(v, where);
    if (std::abs(v) > 3.0e38) fail(where, "out of the float range");
    return static_cast<float>(v);
  }

  std::string path_;
  const Model& m_;
  size_t total_vertices_ = 0;
  size_t total_indices_ = 0;
  int default_material_ = -1;
  bool warned_morph_ = false;
};

int component_size(int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

int type_components(int t) {
  switch (t) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;
  }
}

const char* type_name(int t) {
  switch (t) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "unknown";
  }
}

Loader::Decoded Loader::read_accessor(int ai, const std::string& where, std::initializer_list<int> types,
                                      bool allow_float, bool allow_normalized_int, bool integer, size_t cap) const {
  if (ai < 0 || static_cast<size_t>(ai) >= m_.accessors.size()) {
    fail(where, "accessor " + std::to_string(ai) + " does not exist (the file has " +
                    std::to_string(m_.accessors.size()) + ")");
  }
  const std::string an = idx("accessors", static_cast<size_t>(ai));
  const tinygltf::Accessor& a = m_.accessors[static_cast<size_t>(ai)];
  if (a.sparse.isSparse) fail(where, an + " is sparse (not supported)");
  bool type_ok = false;
  for (int t : types) type_ok = type_ok || t == a.type;
  if (!type_ok) fail(where, an + " has type " + type_name(a.type) + ", which is not accepted here");
  const int csize = component_size(a.componentType);
  if (csize == 0) fail(where, an + " has an unsupported componentType " + std::to_string(a.componentType));
  const bool is_float = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
  if (is_float && !allow_float) fail(where, an + " is float; an integer type is required");
  if (!is_float) {
    if (integer) {
      if (a.normalized) fail(where, an + " is normalized; indices must not be");
      if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
          a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
        fail(where, an + " must be unsigned byte, short or int");
      }
    } else if (!allow_normalized_int || !a.normalized || a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      fail(where,
           an + " must be float" + std::string(allow_normalized_int ? " or normalized unsigned byte/short" : ""));
    } else if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
               a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      fail(where, an + " must be float or normalized unsigned byte/short");
    }
  }
  if (a.count == 0) fail(where, an + " has count 0");
  if (a.count > cap) {
    fail(where, an + " has count " + std::to_string(a.count) + ", more than the limit " + std::to_string(cap));
  }
  Decoded d;
  d.count = a.count;
  d.components = type_components(a.type);
  const size_t comps = static_cast<size_t>(d.components);
  d.values.assign(d.count * comps, 0.0);
  if (a.bufferView < 0) return d;  // no buffer view: zeros (glTF 3.6.2.4)
  if (static_cast<size_t>(a.bufferView) >= m_.bufferViews.size()) {
    fail(where, an + ".bufferView " + std::to_string(a.bufferView) + " does not exist");
  }
  const std::string bn = idx("bufferViews", static_cast<size_t>(a.bufferView));
  const tinygltf::BufferView& bv = m_.bufferViews[static_cast<size_t>(a.bufferView)];
  if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= m_.buffers.size()) {
    fail(where, bn + ".buffer " + std::to_string(bv.buffer) + " does not exist");
  }
  const tinygltf::Buffer& buf = m_.buffers[static_cast<size_t>(bv.buffer)];
  const size_t bsize = buf.data.size();
  if (bv.byteOffset > bsize || bv.byteLength > bsize - bv.byteOffset) {
    fail(where, bn + " covers bytes " + std::to_string(bv.byteOffset) + ".." + std::to_string(bv.byteOffset) + "+" +
                    std::to_string(bv.byteLength) + " of " + idx("buffers", static_cast<size_t>(bv.buffer)) +
                    ", which has " + std::to_string(bsize) + " bytes (missing or short buffer)");
  }
  const size_t elem = comps * static_cast<size_t>(csize);
  size_t stride = bv.byteStride == 0 ? elem : bv.byteStride;
  if (stride < elem || stride > 252 || stride % static_cast<size_t>(csize) != 0) {
    fail(where, bn + ".byteStride " + std::to_string(bv.byteStride) + " is invalid for " + an);
  }
  if (a.byteOffset % static_cast<size_t>(csize) != 0) fail(where, an + ".byteOffset is not aligned");
  // needed = byteOffset + stride (count - 1) + elem, overflow-safe (count <= cap, stride <= 252).
  const size_t needed_tail = stride * (d.count - 1) + elem;
  if (a.byteOffset > bv.byteLength || needed_tail > bv.byteLength - a.byteOffset) {
    fail(where, an + " reads bytes " + std::to_string(a.byteOffset) + ".." +
                    std::to_string(a.byteOffset + needed_tail) + " of " + bn + ", which has " +
                    std::to_string(bv.byteLength));
  }
  const unsigned char* base = buf.data.data() + bv.byteOffset + a.byteOffset;
  for (size_t i = 0; i < d.count; ++i) {
    const unsigned char* e = base + i * stride;
    for (size_t c = 0; c < comps; ++c) {
      const unsigned char* p = e + c * static_cast<size_t>(csize);
      double v = 0.0;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
          float f;
          std::memcpy(&f, p, 4);
          if (!std::isfinite(f)) {
            fail(where,
                 an + " element " + std::to_string(i) + " component " + std::to_string(c) + " is not a finite number");
          }
          v = f;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          v = *p;
          if (!integer) v /= 255.0;
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          uint16_t u;
          std::memcpy(&u, p, 2);
          v = u;
          if (!integer) v /= 65535.0;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
          uint32_t u;
          std::memcpy(&u, p, 4);
          v = u;
          break;
        }
        default: break;  // refused above
      }
      d.values[i * comps + c] = v;
    }
  }
  return d;
}

glm::mat4 Loader::local_matrix(size_t ni) const {
  const tinygltf::Node& n = m_.nodes[ni];
  const std::string np = idx("nodes", ni);
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16) fail(np + ".matrix", "must have 16 numbers");
    glm::mat4 mat(1.0f);
    for (int i = 0; i < 16; ++i) {
      glm::value_ptr(mat)[i] = to_float(n.matrix[static_cast<size_t>(i)], np + ".matrix");
    }
    return mat;  // column-major, as glTF
  }
  glm::mat4 t(1.0f), r(1.0f), s(1.0f);
  if (!n.translation.empty()) {
    if (n.translation.size() != 3) fail(np + ".translation", "must have 3 numbers");
    t[3] = glm::vec4(to_float(n.translation[0], np + ".translation"), to_float(n.translation[1], np + ".translation"),
                     to_float(n.translation[2], np + ".translation"), 1.0f);
  }
  if (!n.rotation.empty()) {
    if (n.rotation.size() != 4) fail(np + ".rotation", "must have 4 numbers (x, y, z, w)");
    glm::dquat q(finite(n.rotation[3], np + ".rotation"), finite(n.rotation[0], np + ".rotation"),
                 finite(n.rotation[1], np + ".rotation"), finite(n.rotation[2], np + ".rotation"));
    const double len = glm::length(q);
    if (!(len > 1e-6) || !std::isfinite(len)) fail(np + ".rotation", "is not a unit quaternion");
    r = glm::mat4(glm::mat4_cast(q / len));
  }
  if (!n.scale.empty()) {
    if (n.scale.size() != 3) fail(np + ".scale", "must have 3 numbers");
    s = glm::scale(glm::mat4(1.0f), glm::vec3(to_float(n.scale[0], np + ".scale"), to_float(n.scale[1], np + ".scale"),
                                              to_float(n.scale[2], np + ".scale")));
  }
  return t * r * s;
}

float number_in(const Loader& L, const tinygltf::Value& v, const std::string& where, double lo, double hi) {
  if (!v.IsNumber()) L.fail(where, "must be a number");
  const double d = v.GetNumberAsDouble();
  if (!std::isfinite(d) || d < lo || d > hi) {
    L.fail(where, "must be a finite number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return static_cast<float>(d);
}

void Loader::load_materials(Scene& s) const {
  for (size_t i = 0; i < m_.materials.size(); ++i) {
    const tinygltf::Material& gm = m_.materials[i];
    const std::string mp = idx("materials", i);
    SceneMaterial sm;
    sm.name = gm.name.empty() ? mp : gm.name;
    const auto& pbr = gm.pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() != 4) fail(mp + ".pbrMetallicRoughness.baseColorFactor", "must have 4 numbers");
    for (int c = 0; c < 4; ++c) {
      sm.base_color[c] =
          to_float(pbr.baseColorFactor[static_cast<size_t>(c)], mp + ".pbrMetallicRoughness.baseColorFactor");
    }
    if (pbr.baseColorTexture.index >= 0) {
      const std::string tp = mp + ".pbrMetallicRoughness.baseColorTexture";
      if (static_cast<size_t>(pbr.baseColorTexture.index) >= m_.textures.size()) {
        fail(tp + ".index", "texture " + std::to_string(pbr.baseColorTexture.index) + " does not exist");
      }
      if (pbr.baseColorTexture.texCoord != 0) fail(tp + ".texCoord", "only TEXCOORD_0 is supported");
      sm.base_color_texture = pbr.baseColorTexture.index;
    }
    sm.metallic = to_float(pbr.metallicFactor, mp + ".pbrMetallicRoughness.metallicFactor");
    sm.roughness = to_float(pbr.roughnessFactor, mp + ".pbrMetallicRoughness.roughnessFactor");
    if (gm.emissiveFactor.size() == 3) {
      for (int c = 0; c < 3; ++c) {
        sm.emissive[c] = to_float(gm.emissiveFactor[static_cast<size_t>(c)], mp + ".emissiveFactor");
      }
    } else if (!gm.emissiveFactor.empty()) {
      fail(mp + ".emissiveFactor", "must have 3 numbers");
    }
    if (const auto mode = parse_enum<AlphaMode>(gm.alphaMode)) sm.alpha_mode = *mode;
    else fail(mp + ".alphaMode", "'" + gm.alphaMode + "' is not " + enum_alternatives<AlphaMode>());
    sm.alpha_cutoff = to_float(gm.alphaCutoff, mp + ".alphaCutoff");
    sm.double_sided = gm.doubleSided;

    auto ext = [&](const char* name) -> const tinygltf::Value* {
      auto it = gm.extensions.find(name);
      return it == gm.extensions.end() || !it->second.IsObject() ? nullptr : &it->second;
    };
    if (const auto* t = ext("KHR_materials_transmission"); t && t->Has("transmissionFactor")) {
      sm.transmission = number_in(*this, t->Get("transmissionFactor"),
                                  mp + ".extensions.KHR_materials_transmission.transmissionFactor", 0, 1);
    }
    if (const auto* t = ext("KHR_materials_ior"); t && t->Has("ior")) {
      sm.ior = number_in(*this, t->Get("ior"), mp + ".extensions.KHR_materials_ior.ior", 1, 10);
    }
    if (const auto* t = ext("KHR_materials_volume"); t && t->Has("thicknessFactor")) {
      sm.thickness =
          number_in(*this, t->Get("thicknessFactor"), mp + ".extensions.KHR_materials_volume.thicknessFactor", 0, 3e38);
    }
    if (const auto* t = ext("KHR_materials_clearcoat")) {
      const std::string ep = mp + ".extensions.KHR_materials_clearcoat";
      if (t->Has("clearcoatFactor"))
        sm.clearcoat = number_in(*this, t->Get("clearcoatFactor"), ep + ".clearcoatFactor", 0, 1);
      if (t->Has("clearcoatRoughnessFactor"))
        sm.clearcoat_roughness =
            number_in(*this, t->Get("clearcoatRoughnessFactor"), ep + ".clearcoatRoughnessFactor", 0, 1);
    }
    if (const auto* t = ext("KHR_materials_specular")) {
      const std::string ep = mp + ".extensions.KHR_materials_specular";
      if (t->Has("specularFactor"))
        sm.specular_factor = number_in(*this, t->Get("specularFactor"), ep + ".specularFactor", 0, 1);
      if (t->Has("specularColorFactor")) {
        const auto& c = t->Get("specularColorFactor");
        if (!c.IsArray() || c.ArrayLen() != 3) fail(ep + ".specularColorFactor", "must have 3 numbers");
        for (int k = 0; k < 3; ++k) {
          sm.specular_color[k] = number_in(*this, c.Get(k), ep + ".specularColorFactor", 0, 1e30);
        }
      }
    }

    if (gm.extras.IsObject() && gm.extras.Has("onyx")) {
      const std::string op = mp + ".extras.onyx";
      const tinygltf::Value& o = gm.extras.Get("onyx");
      if (!o.IsObject()) fail(op, "must be an object");
      for (const std::string& key : o.Keys()) {
        const tinygltf::Value& v = o.Get(key);
        const std::string kp = op + "." + key;
        if (key == "specular") {
          if (!v.IsString()) fail(kp, "must be a string: " + enum_alternatives<SpecularKind>());
          const std::string& k = v.Get<std::string>();
          sm.specular_given = true;
          if (const auto kind = parse_enum<SpecularKind>(k)) sm.specular = *kind;
          else fail(kp, "'" + k + "' is not " + enum_alternatives<SpecularKind>());
        } else if (key == "reflectance") {
          sm.reflectance = number_in(*this, v, kp, 0, 1);
        } else if (key == "transmittance") {
          sm.transmittance = number_in(*this, v, kp, 0, 1);
        } else if (key == "ward_alpha") {
          sm.ward_alpha = number_in(*this, v, kp, 1e-6, 10);
        } else if (key == "translucency_fog") {
          sm.translucency_fog = number_in(*this, v, kp, 0, 1e30);
        } else if (key == "shear_jitter") {
          sm.shear_jitter = number_in(*this, v, kp, 0, 1e30);
        } else if (key == "area_light_radius") {
          sm.area_light_radius = number_in(*this, v, kp, 0, 1e30);
        } else if (key == "clip_surface") {
          fail(kp, "clip_surface is a mesh's key: put it in the mesh's extras.onyx, not the material's");
        } else {
          fail(kp,
               "unknown onyx parameter (known: specular, reflectance, transmittance, "
               "ward_alpha, translucency_fog, shear_jitter, area_light_radius)");
        }
      }
    }
    if (sm.transmittance < 0.0f) sm.transmittance = sm.transmission;
    if (sm.ward_alpha < 0.0f) sm.ward_alpha = std::max(sm.roughness * sm.roughness, 1e-6f);
    s.materials.push_back(std::move(sm));
  }
}

void Loader::load_textures(Scene& s) const {
  for (size_t i = 0; i < m_.textures.size(); ++i) {
    const std::string tp = idx("textures", i);
    const int src = m_.textures[i].source;
    if (src < 0 || static_cast<size_t>(src) >= m_.images.size()) {
      fail(tp + ".source", "image " + std::to_string(src) + " does not exist");
    }
    const tinygltf::Image& im = m_.images[static_cast<size_t>(src)];
    const std::string ip = idx("images", static_cast<size_t>(src));
    const std::string what = im.uri.empty() || im.uri.rfind("data:", 0) == 0 ? ip : ip + " ('" + im.uri + "')";
    if (im.image.empty() || im.width < 1 || im.height < 1) fail(what, "missing or undecodable image");
    if (im.width > kMaxTextureSize || im.height > kMaxTextureSize) {
      fail(what, std::to_string(im.width) + "x" + std::to_string(im.height) + " is larger than " +
                     std::to_string(kMaxTextureSize) + " a side");
    }
    if (im.component < 1 || im.component > 4 || (im.bits != 8 && im.bits != 16)) {
      fail(what, "unsupported pixel format (" + std::to_string(im.component) + " channels of " +
                     std::to_string(im.bits) + " bits)");
    }
    const size_t w = static_cast<size_t>(im.width), h = static_cast<size_t>(im.height);
    const size_t comp = static_cast<size_t>(im.component), bytes = static_cast<size_t>(im.bits / 8);
    if (im.image.size() < w * h * comp * bytes) fail(what, "decoded image is shorter than its size");
    Texture tex;
    tex.width = im.width;
    tex.height = im.height;
    tex.texels.resize(w * h);
    for (size_t y = 0; y < h; ++y) {
      for (size_t x = 0; x < w; ++x) {
        uint32_t ch[4] = {0, 0, 0, 255};
        for (size_t c = 0; c < comp; ++c) {
          const size_t o = ((y * w + x) * comp + c) * bytes;
          uint32_t v = im.image[o];
          if (bytes == 2) {
            uint16_t u;
            std::memcpy(&u, &im.image[o], 2);
            v = (uint32_t{u} * 255u + 32767u) / 65535u;  // round to nearest
          }
          ch[c] = v;
        }
        if (comp <= 2) {  // grey (+ alpha)
          ch[3] = comp == 2 ? ch[1] : 255u;
          ch[1] = ch[2] = ch[0];
        }
        // glTF's row 0 is the top; onyx's the bottom.
        tex.texels[(h - 1 - y) * w + x] = ch[0] | (ch[1] << 8) | (ch[2] << 16) | (ch[3] << 24);
      }
    }
    s.textures.push_back(std::move(tex));
  }
}

// A mesh's extras.onyx: clip_surface (a boolean) is the only key.
bool Loader::mesh_is_clip_surface(size_t mi) const {
  const tinygltf::Value& extras = m_.meshes[mi].extras;
  if (!extras.IsObject() || !extras.Has("onyx")) return false;
  const std::string op = idx("meshes", mi) + ".extras.onyx";
  const tinygltf::Value& o = extras.Get("onyx");
  if (!o.IsObject()) fail(op, "must be an object");
  bool clip = false;
  for (const std::string& key : o.Keys()) {
    const tinygltf::Value& v = o.Get(key);
    const std::string kp = op + "." + key;
    if (key == "clip_surface") {
      if (!v.IsBool()) fail(kp, "must be true or false");
      clip = v.Get<bool>();
    } else {
      fail(kp, "unknown onyx parameter of a mesh (known: clip_surface)");
    }
  }
  return clip;
}

void Loader::load_primitive(Scene& s, size_t ni, size_t mi, size_t pi, const glm::mat4& world) {
  const tinygltf::Mesh& gmesh = m_.meshes[mi];
  const tinygltf::Primitive& p = gmesh.primitives[pi];
  const std::string pp = idx("meshes", mi) + ".primitives[" + std::to_string(pi) + "]";
  const std::string mname = gmesh.name.empty() ? idx("meshes", mi) : gmesh.name;
  const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  if (mode < TINYGLTF_MODE_POINTS || mode > TINYGLTF_MODE_TRIANGLE_FAN) {
    fail(pp + ".mode", "mesh '" + mname + "' primitive " + std::to_string(pi) + " has mode " + std::to_string(mode) +
                           ", which is not a glTF mode (0..6)");
  }
  const bool line_mode = mode == TINYGLTF_MODE_POINTS || mode == TINYGLTF_MODE_LINE ||
                         mode == TINYGLTF_MODE_LINE_LOOP || mode == TINYGLTF_MODE_LINE_STRIP;
  if (!p.targets.empty() && !warned_morph_) {
    s.warnings.push_back(pp + ": morph targets are not applied: mesh '" + mname +
                         "' (and any other) is drawn in its base shape");
    warned_morph_ = true;
  }
  auto attr = [&](const char* name) {
    auto it = p.attributes.find(name);
    return it == p.attributes.end() ? -1 : it->second;
  };
  const int apos = attr("POSITION");
  if (apos < 0) fail(pp + ".attributes", "no POSITION attribute");
  const std::string ap = pp + ".attributes.";
  const Decoded pos = read_accessor(apos, ap + "POSITION", {TINYGLTF_TYPE_VEC3}, true, false, false, kMaxGltfVertices);
  const size_t nv = pos.count;
  total_vertices_ += nv;
  if (total_vertices_ > kMaxGltfVertices) {
    fail(ap + "POSITION", "the scene has more than " + std::to_string(kMaxGltfVertices) + " vertices");
  }
  auto same_count = [&](const Decoded& d, const char* name) {
    if (d.count != nv) {
      fail(ap + name, "has " + std::to_string(d.count) + " elements, POSITION has " + std::to_string(nv));
    }
  };
  SceneMesh sm;
  sm.name = mname;
  sm.source = idx("nodes", ni) + " " + pp;
  sm.clip_surface = mesh_is_clip_surface(mi);
  sm.world = world;
  sm.positions.resize(nv);
  for (size_t v = 0; v < nv; ++v) {
    for (int c = 0; c < 3; ++c)
      sm.positions[v][c] = to_float(pos.values[3 * v + static_cast<size_t>(c)], ap + "POSITION");
  }
  if (const int an = attr("NORMAL"); an >= 0) {
    const Decoded d = read_accessor(an, ap + "NORMAL", {TINYGLTF_TYPE_VEC3}, true, false, false, kMaxGltfVertices);
    same_count(d, "NORMAL");
    sm.normals.resize(nv);
    for (size_t v = 0; v < nv; ++v) {
      for (int c = 0; c < 3; ++c) sm.normals[v][c] = static_cast<float>(d.values[3 * v + static_cast<size_t>(c)]);
    }
  }
  if (const int at = attr("TEXCOORD_0"); at >= 0) {
    const Decoded d = read_accessor(at, ap + "TEXCOORD_0", {TINYGLTF_TYPE_VEC2}, true, true, false, kMaxGltfVertices);
    same_count(d, "TEXCOORD_0");
    sm.texcoords.resize(nv);
    for (size_t v = 0; v < nv; ++v) {
      // glTF's V = 0 is the image's top row; onyx's t = 0 its bottom row (textures are stored
      // bottom-up, as GL's): t = 1 - V.
      sm.texcoords[v] = glm::vec4(static_cast<float>(d.values[2 * v]),
                                  static_cast<float>(1.0 - d.values[2 * v + 1]) + 0.0f, 0.0f, 1.0f);
    }
  }
  if (const int ac = attr("COLOR_0"); ac >= 0) {
    const Decoded d = read_accessor(ac, ap + "COLOR_0", {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4}, true, true, false,
                                    kMaxGltfVertices);
    same_count(d, "COLOR_0");
    sm.colors.resize(nv);
    const size_t k = static_cast<size_t>(d.components);
    for (size_t v = 0; v < nv; ++v) {
      glm::vec4 c(1.0f);
      for (size_t j = 0; j < k; ++j) c[static_cast<int>(j)] = static_cast<float>(d.values[k * v + j]);
      sm.colors[v] = c;
    }
  }

  // Element list, then triangles.
  std::vector<uint32_t> elems;
  std::string ip = pp + ".indices";
  if (p.indices >= 0) {
    const Decoded d = read_accessor(p.indices, ip, {TINYGLTF_TYPE_SCALAR}, false, false, true, kMaxGltfIndices);
    elems.resize(d.count);
    for (size_t i = 0; i < d.count; ++i) {
      if (d.values[i] >= static_cast<double>(nv)) {
        fail(ip, "index " + std::to_string(static_cast<uint64_t>(d.values[i])) + " at element " + std::to_string(i) +
                     " is out of range (POSITION has " + std::to_string(nv) + " vertices)");
      }
      elems[i] = static_cast<uint32_t>(d.values[i]);
    }
  } else {
    ip = ap + "POSITION";
    elems.resize(nv);
    for (size_t i = 0; i < nv; ++i) elems[i] = static_cast<uint32_t>(i);
  }
  const size_t n = elems.size();
  if (line_mode) {
    load_line_set(s, sm, std::move(elems), mode, ip, p.material, pp);
    return;
  }
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (n % 3 != 0) fail(ip, std::to_string(n) + " elements is not a multiple of 3 (TRIANGLES)");
    sm.indices = std::move(elems);
  } else {
    if (n < 3) fail(ip, std::to_string(n) + " elements make no triangle");
    sm.indices.reserve(3 * (n - 2));
    for (size_t i = 0; i + 2 < n; ++i) {
      if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {  // glTF 3.7.2.1: {p_i, p_i+1+i%2, p_i+2-i%2}
        sm.indices.insert(sm.indices.end(), {elems[i], elems[i + 1 + i % 2], elems[i + 2 - i % 2]});
      } else {  // fan: {p_i+1, p_i+2, p_0}
        sm.indices.insert(sm.indices.end(), {elems[i + 1], elems[i + 2], elems[0]});
      }
    }
  }
  total_indices_ += sm.indices.size();
  if (total_indices_ > kMaxGltfIndices) {
    fail(ip, "the scene has more than " + std::to_string(kMaxGltfIndices) + " triangle indices");
  }

  // No normals: flat normals, one vertex per triangle corner.
  if (sm.normals.empty()) {
    SceneMesh flat = sm;
    flat.positions.clear();
    flat.colors.clear();
    flat.texcoords.clear();
    flat.indices.clear();
    const size_t nt = sm.indices.size() / 3;
    if (3 * nt > kMaxGltfVertices) fail(ap + "NORMAL", "flat normals would need too many vertices");
    for (size_t t = 0; t < nt; ++t) {
      const uint32_t* tri = &sm.indices[3 * t];
      const glm::vec3 a = sm.positions[tri[0]], b = sm.positions[tri[1]], c = sm.positions[tri[2]];
      glm::vec3 nn = glm::cross(b - a, c - a);
      const float len = glm::length(nn);
      nn = len > 0.0f && std::isfinite(len) ? nn / len : glm::vec3(0.0f, 0.0f, 1.0f);
      for (int k = 0; k < 3; ++k) {
        flat.indices.push_back(static_cast<uint32_t>(flat.positions.size()));
        flat.positions.push_back(sm.positions[tri[k]]);
        flat.normals.push_back(nn);
        if (!sm.colors.empty()) flat.colors.push_back(sm.colors[tri[k]]);
        if (!sm.texcoords.empty()) flat.texcoords.push_back(sm.texcoords[tri[k]]);
      }
    }
    sm = std::move(flat);
  }

  sm.material = material_index(s, p.material, pp);
  s.meshes.push_back(std::move(sm));
}

int Loader::material_index(Scene& s, int material, const std::string& pp) {
  if (material >= 0) {
    if (static_cast<size_t>(material) >= m_.materials.size()) {
      fail(pp + ".material", "material " + std::to_string(material) + " does not exist");
    }
    return material;
  }
  if (default_material_ < 0) {
    default_material_ = static_cast<int>(s.materials.size());
    SceneMaterial dm;
    dm.name = "default";
    dm.ward_alpha = 1.0f;
    dm.transmittance = 0.0f;
    s.materials.push_back(dm);
  }
  return default_material_;
}

// A POINTS, LINES, LINE_LOOP or LINE_STRIP primitive: its element list as points or segments
// (glTF 3.7.2.1: a strip joins p_i to p_i+1, a loop also the last to the first).
void Loader::load_line_set(Scene& s, const SceneMesh& sm, std::vector<uint32_t> elems, int mode, const std::string& ip,
                           int material, const std::string& pp) {
  SceneLineSet ls;
  ls.name = sm.name;
  ls.source = sm.source;
  ls.points = mode == TINYGLTF_MODE_POINTS;
  ls.positions = sm.positions;
  ls.normals = sm.normals;
  ls.colors = sm.colors;
  ls.world = sm.world;
  const size_t n = elems.size();
  if (mode == TINYGLTF_MODE_POINTS || mode == TINYGLTF_MODE_LINE) {
    if (mode == TINYGLTF_MODE_LINE && n % 2 != 0)
      fail(ip, std::to_string(n) + " elements is not a multiple of 2 (LINES)");
    ls.indices = std::move(elems);
  } else {
    if (n < 2) fail(ip, std::to_string(n) + " elements make no line");
    const size_t segments = mode == TINYGLTF_MODE_LINE_LOOP ? n : n - 1;
    ls.indices.reserve(2 * segments);
    for (size_t i = 0; i < segments; ++i) ls.indices.insert(ls.indices.end(), {elems[i], elems[(i + 1) % n]});
  }
  total_indices_ += ls.indices.size();
  if (total_indices_ > kMaxGltfIndices) {
    fail(ip, "the scene has more than " + std::to_string(kMaxGltfIndices) + " indices");
  }
  ls.material = material_index(s, material, pp);
  s.lines.push_back(std::move(ls));
}

Scene Loader::run() {
  Scene s;
  load_textures(s);
  load_materials(s);

  // Roots.
  std::vector<int> roots;
  if (!m_.scenes.empty()) {
    const int si = m_.defaultScene >= 0 ? m_.defaultScene : 0;
    if (static_cast<size_t>(si) >= m_.scenes.size()) fail("scene", "scene " + std::to_string(si) + " does not exist");
    roots = m_.scenes[static_cast<size_t>(si)].nodes;
  } else {
    std::vector<bool> child(m_.nodes.size(), false);
    for (const auto& n : m_.nodes) {
      for (int c : n.children) {
        if (c >= 0 && static_cast<size_t>(c) < child.size()) child[static_cast<size_t>(c)] = true;
      }
    }
    for (size_t i = 0; i < m_.nodes.size(); ++i) {
      if (!child[i]) roots.push_back(static_cast<int>(i));
    }
  }

  std::vector<bool> visited(m_.nodes.size(), false);
  struct Item {
    int node;
    glm::mat4 parent;
    std::string from;
  };
  std::vector<Item> stack;
  for (size_t i = roots.size(); i-- > 0;)
    stack.push_back({roots[i], glm::mat4(1.0f), "scenes.nodes[" + std::to_string(i) + "]"});
  while (!stack.empty()) {
    Item it = std::move(stack.back());
    stack.pop_back();
    if (it.node < 0 || static_cast<size_t>(it.node) >= m_.nodes.size()) {
      fail(it.from, "node " + std::to_string(it.node) + " does not exist");
    }
    const size_t ni = static_cast<size_t>(it.node);
    if (visited[ni]) fail(it.from, "node " + std::to_string(ni) + " is reached twice (a cycle or a shared child)");
    visited[ni] = true;
    const tinygltf::Node& n = m_.nodes[ni];
    const std::string np = idx("nodes", ni);
    const glm::mat4 world = it.parent * local_matrix(ni);
    if (n.mesh >= 0) {
      if (static_cast<size_t>(n.mesh) >= m_.meshes.size())
        fail(np + ".mesh", "mesh " + std::to_string(n.mesh) + " does not exist");
      const size_t mi = static_cast<size_t>(n.mesh);
      for (size_t pi = 0; pi < m_.meshes[mi].primitives.size(); ++pi) load_primitive(s, ni, mi, pi, world);
    } else if (n.mesh != -1) {
      fail(np + ".mesh", "invalid index " + std::to_string(n.mesh));
    }
    if (n.camera >= 0) {
      if (static_cast<size_t>(n.camera) >= m_.cameras.size())
        fail(np + ".camera", "camera " + std::to_string(n.camera) + " does not exist");
      const tinygltf::Camera& gc = m_.cameras[static_cast<size_t>(n.camera)];
      const std::string cp = idx("cameras", static_cast<size_t>(n.camera));
      SceneCamera c;
      c.name = gc.name.empty() ? cp : gc.name;
      c.world = world;
      if (gc.type == "perspective") {
        c.perspective = true;
        c.yfov = to_float(gc.perspective.yfov, cp + ".perspective.yfov");
        c.aspect = to_float(gc.perspective.aspectRatio, cp + ".perspective.aspectRatio");
        c.znear = to_float(gc.perspective.znear, cp + ".perspective.znear");
        c.zfar = to_float(gc.perspective.zfar, cp + ".perspective.zfar");
        if (!(c.yfov > 0.0f && c.yfov < 3.14159f)) fail(cp + ".perspective.yfov", "must be in (0, pi)");
        if (!(c.znear > 0.0f)) fail(cp + ".perspective.znear", "must be > 0");
        if (c.zfar != 0.0f && !(c.zfar > c.znear)) fail(cp + ".perspective.zfar", "must be > znear (or absent)");
        if (c.aspect < 0.0f) fail(cp + ".perspective.aspectRatio", "must be > 0");
      } else if (gc.type == "orthographic") {
        c.perspective = false;
        c.xmag = to_float(gc.orthographic.xmag, cp + ".orthographic.xmag");
        c.ymag = to_float(gc.orthographic.ymag, cp + ".orthographic.ymag");
        c.znear = to_float(gc.orthographic.znear, cp + ".orthographic.znear");
        c.zfar = to_float(gc.orthographic.zfar, cp + ".orthographic.zfar");
        if (c.xmag == 0.0f || c.ymag == 0.0f) fail(cp + ".orthographic", "xmag and ymag must not be 0");
        if (!(c.zfar > c.znear) || c.znear < 0.0f) fail(cp + ".orthographic.zfar", "must be > znear >= 0");
      } else {
        fail(cp + ".type", "'" + gc.type + "' is not perspective or orthographic");
      }
      s.cameras.push_back(std::move(c));
    }
    if (auto e = n.extensions.find("KHR_lights_punctual"); e != n.extensions.end()) {
      const std::string lp = np + ".extensions.KHR_lights_punctual.light";
      if (!e->second.IsObject() || !e->second.Get("light").IsInt()) fail(lp, "must be an integer");
      const int li = e->second.Get("light").GetNumberAsInt();
      if (li < 0 || static_cast<size_t>(li) >= m_.lights.size())
        fail(lp, "light " + std::to_string(li) + " does not exist");
      const tinygltf::Light& gl = m_.lights[static_cast<size_t>(li)];
      const std::string gp = "extensions.KHR_lights_punctual.lights[" + std::to_string(li) + "]";
      SceneLight l;
      l.name = gl.name.empty() ? gp : gl.name;
      if (const auto type = parse_enum<LightType>(gl.type)) l.type = *type;
      else fail(gp + ".type", "'" + gl.type + "' is not " + enum_alternatives<LightType>());
      if (!gl.color.empty()) {
        if (gl.color.size() != 3) fail(gp + ".color", "must have 3 numbers");
        for (int c = 0; c < 3; ++c) l.color[c] = to_float(gl.color[static_cast<size_t>(c)], gp + ".color");
      }
      l.intensity = to_float(gl.intensity, gp + ".intensity");
      l.range = to_float(gl.range, gp + ".range");
      if (l.intensity < 0.0f) fail(gp + ".intensity", "must be >= 0");
      if (l.range < 0.0f) fail(gp + ".range", "must be > 0 (or absent)");
      if (l.type == LightType::Spot) {
        l.inner_cone = to_float(gl.spot.innerConeAngle, gp + ".spot.innerConeAngle");
        l.outer_cone = to_float(gl.spot.outerConeAngle, gp + ".spot.outerConeAngle");
        if (!(l.inner_cone >= 0.0f && l.inner_cone < l.outer_cone && l.outer_cone <= 1.5707964f)) {
          fail(gp + ".spot", "needs 0 <= innerConeAngle < outerConeAngle <= pi/2");
        }
      }
      l.position = glm::vec3(world[3]);
      const glm::vec3 d = glm::mat3(world) * glm::vec3(0.0f, 0.0f, -1.0f);
      const float dl = glm::length(d);
      if (!(dl > 0.0f) || !std::isfinite(dl)) fail(np, "the light's node transform is singular");
      l.direction = d / dl;
      s.lights.push_back(std::move(l));
    }
    for (size_t i = n.children.size(); i-- > 0;) {
      stack.push_back({n.children[i], world, np + ".children[" + std::to_string(i) + "]"});
    }
  }

  size_t skinned = 0;
  for (size_t ni = 0; ni < m_.nodes.size(); ++ni) skinned += visited[ni] && m_.nodes[ni].skin >= 0 ? 1 : 0;
  if (skinned > 0) {
    s.warnings.push_back(std::to_string(skinned) + " skinned node" + (skinned > 1 ? "s are" : " is") +
                         " drawn in the bind pose (skins are not applied)");
  }
  if (!m_.animations.empty()) {
    s.warnings.push_back(std::to_string(m_.animations.size()) + " animation" +
                         (m_.animations.size() > 1 ? "s are" : " is") +
                         " not played: the nodes are drawn with the transforms the file gives them");
  }
  if (s.meshes.empty() && s.lines.empty()) {
    s.warnings.push_back(
        "the scene has nothing to draw (no mesh primitive in its nodes): the picture is the "
        "background alone");
  }
  try {
    finalize(s);
  } catch (const Error& e) {
    throw Error(path_ + ": " + e.what());
  }
  return s;
}

// Image callback: decodes URI images at once (tinygltf hands us their bytes); images in buffer
// views are decoded after the load, once their view is checked against its buffer (tinygltf
// 2.7.0 passes a pointer into the buffer without checking the view's range).
bool load_image(tinygltf::Image* image, const int image_idx, std::string* err, std::string* warn, int req_w, int req_h,
                const unsigned char* bytes, int size, void*) {
  if (image->bufferView >= 0) return true;
  return tinygltf::LoadImageData(image, image_idx, err, warn, req_w, req_h, bytes, size, nullptr);
}

void decode_buffer_view_images(const std::string& path, Model& m) {
  for (size_t i = 0; i < m.images.size(); ++i) {
    tinygltf::Image& im = m.images[i];
    if (im.bufferView < 0 || !im.image.empty()) continue;
    const std::string ip = path + ": " + idx("images", i) + ".bufferView";
    if (static_cast<size_t>(im.bufferView) >= m.bufferViews.size()) throw Error(ip + ": does not exist");
    const tinygltf::BufferView& bv = m.bufferViews[static_cast<size_t>(im.bufferView)];
    if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= m.buffers.size())
      throw Error(ip + ": its buffer does not exist");
    const auto& data = m.buffers[static_cast<size_t>(bv.buffer)].data;
    if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset || bv.byteLength == 0 ||
        bv.byteLength > static_cast<size_t>(INT32_MAX)) {
      throw Error(ip + ": the view is outside its buffer (missing or short buffer)");
    }
    std::string err, warn;
    if (!tinygltf::LoadImageData(&im, static_cast<int>(i), &err, &warn, 0, 0, data.data() + bv.byteOffset,
                                 static_cast<int>(bv.byteLength), nullptr)) {
      throw Error(path + ": " + idx("images", i) + ": cannot decode the image: " + err);
    }
  }
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  for (char& c : s) {
    if (c == '\n') c = ';';
  }
  return s;
}

}  // namespace

Scene load_gltf(const std::string& path, const GltfLimits& limits) {
  // tinygltf parses what was validated, from memory, with every external URI already an
  // absolute path and no base directory (scenes/gltf_validate.hpp: ValidatedGltf).
  const ValidatedGltf v = validate_gltf(path, limits);
  Model model;
  std::string err, warn;
  bool ok = false;
  try {
    tinygltf::TinyGLTF gltf;
    gltf.SetImageLoader(load_image, nullptr);
    const auto size = static_cast<unsigned int>(v.bytes.size());
    ok = v.binary
             ? gltf.LoadBinaryFromMemory(&model, &err, &warn, v.bytes.data(), size, "")
             : gltf.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(v.bytes.data()), size, "");
  } catch (const std::exception& e) {
    throw Error(path + ": glTF parse error: " + e.what());
  }
  if (!ok) {
    throw Error(path + ": glTF parse error: " + (err.empty() ? std::string("unknown") : trim(err)));
  }
  decode_buffer_view_images(path, model);
  try {
    return Loader(path, model).run();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(path + ": " + e.what());
  }
}

}  // namespace onyx
