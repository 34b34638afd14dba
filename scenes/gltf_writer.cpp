// The scene generators' shared writer (scenes/gltf_writer.hpp).
#include "scenes/gltf_writer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>

namespace onyx {

std::string base64_encode(const std::vector<unsigned char>& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (unsigned{in[i]} << 16) | (unsigned{in[i + 1]} << 8) | in[i + 2];
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += t[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = unsigned{in[i]} << 16;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (unsigned{in[i]} << 16) | (unsigned{in[i + 1]} << 8);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

namespace gltf_writer {
namespace {

using glm::dvec2;
using glm::dvec3;

uint32_t crc32(const unsigned char* p, size_t n) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> tb{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      tb[i] = c;
    }
    return tb;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void put_be32(std::vector<unsigned char>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<unsigned char>((v >> s) & 0xFFu));
}

void png_chunk(std::vector<unsigned char>& out, const char* type, const std::vector<unsigned char>& data) {
  put_be32(out, static_cast<uint32_t>(data.size()));
  std::vector<unsigned char> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  out.insert(out.end(), body.begin(), body.end());
  put_be32(out, crc32(body.data(), body.size()));
}

}  // namespace

std::vector<unsigned char> png_rgb(uint32_t w, uint32_t h, const std::vector<unsigned char>& rgb) {
  std::vector<unsigned char> raw;
  for (uint32_t y = 0; y < h; ++y) {
    raw.push_back(0);  // filter: none
    raw.insert(raw.end(), rgb.begin() + static_cast<std::ptrdiff_t>(y * w * 3),
               rgb.begin() + static_cast<std::ptrdiff_t>((y + 1) * w * 3));
  }
  std::vector<unsigned char> z = {0x78, 0x01};
  for (size_t off = 0; off < raw.size() || off == 0; off += 65535) {
    const size_t n = std::min<size_t>(65535, raw.size() - off);
    const bool last = off + n >= raw.size();
    z.push_back(last ? 1 : 0);
    const auto len = static_cast<uint16_t>(n);
    const auto nlen = static_cast<uint16_t>(~len);
    z.push_back(static_cast<unsigned char>(len & 0xFFu));
    z.push_back(static_cast<unsigned char>(len >> 8));
    z.push_back(static_cast<unsigned char>(nlen & 0xFFu));
    z.push_back(static_cast<unsigned char>(nlen >> 8));
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(off),
             raw.begin() + static_cast<std::ptrdiff_t>(off + n));
    if (last) break;
  }
  uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521u;
    b = (b + a) % 65521u;
  }
  put_be32(z, (b << 16) | a);

  std::vector<unsigned char> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<unsigned char> ihdr;
  put_be32(ihdr, w);
  put_be32(ihdr, h);
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8 bits, RGB, deflate, adaptive filters, no interlace
  png_chunk(out, "IHDR", ihdr);
  png_chunk(out, "IDAT", z);
  png_chunk(out, "IEND", {});
  return out;
}

// ---- geometry ----

uint32_t Mesh::vertex(const dvec3& p, const dvec3& n, const dvec2& t) {
  pos.push_back(p);
  nrm.push_back(glm::normalize(n));
  uv.push_back(t);
  return static_cast<uint32_t>(pos.size() - 1);
}

void Mesh::triangle(uint32_t a, uint32_t b, uint32_t c) {
  const dvec3 fn = glm::cross(pos[b] - pos[a], pos[c] - pos[a]);
  if (glm::dot(fn, nrm[a] + nrm[b] + nrm[c]) < 0.0) std::swap(b, c);
  idx.insert(idx.end(), {a, b, c});
}

void add_quad(Mesh& m, const dvec3& c, const dvec3& n_in, const dvec3& up, double hw, double hh) {
  const dvec3 n = glm::normalize(n_in);
  const dvec3 u = glm::normalize(glm::cross(up, n));
  const dvec3 v = glm::normalize(glm::cross(n, u));
  const uint32_t a = m.vertex(c - u * hw - v * hh, n, {0, 0});
  const uint32_t b = m.vertex(c + u * hw - v * hh, n, {1, 0});
  const uint32_t d = m.vertex(c + u * hw + v * hh, n, {1, 1});
  const uint32_t e = m.vertex(c - u * hw + v * hh, n, {0, 1});
  m.triangle(a, b, d);
  m.triangle(a, d, e);
}

void add_grid(Mesh& m, const dvec3& c, const dvec3& n_in, const dvec3& up, double hw, double hh, int nx, int ny) {
  const dvec3 n = glm::normalize(n_in);
  const dvec3 u = glm::normalize(glm::cross(up, n));
  const dvec3 v = glm::normalize(glm::cross(n, u));
  std::vector<uint32_t> id;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double s = static_cast<double>(i) / nx, t = static_cast<double>(j) / ny;
      id.push_back(m.vertex(c + u * (hw * (2 * s - 1)) + v * (hh * (2 * t - 1)), n, {s, t}));
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const uint32_t a = id[static_cast<size_t>(j * (nx + 1) + i)], b = a + 1;
      const uint32_t e = id[static_cast<size_t>((j + 1) * (nx + 1) + i)], d = e + 1;
      m.triangle(a, b, d);
      m.triangle(a, d, e);
    }
}

dvec3 up_for(const dvec3& n) { return std::abs(n.y) > 0.9 ? dvec3(0, 0, -1) : dvec3(0, 1, 0); }

void add_box(Mesh& m, const dvec3& c, const dvec3& h, bool open_top) {
  for (int axis = 0; axis < 3; ++axis) {
    for (int s = -1; s <= 1; s += 2) {
      if (open_top && axis == 1 && s == 1) continue;
      dvec3 n(0.0);
      n[axis] = s;
      const dvec3 up = up_for(n);
      const dvec3 u = glm::normalize(glm::cross(up, n));
      const dvec3 v = glm::cross(n, u);
      const double hw = std::abs(glm::dot(u, h)), hh = std::abs(glm::dot(v, h));
      add_quad(m, c + n * h[axis], n, up, hw, hh);
    }
  }
}

// ---- JSON values ----

double round6(double x) {
  const double r = std::round(x * 1e6) / 1e6;
  return r == 0.0 ? 0.0 : r;  // no -0
}

json vec(const dvec3& v) { return json::array({round6(v.x), round6(v.y), round6(v.z)}); }

glm::dquat look_rotation(const dvec3& eye, const dvec3& target) {
  const dvec3 f = glm::normalize(target - eye);
  const dvec3 up = std::abs(f.y) > 0.99 ? dvec3(0, 0, -1) : dvec3(0, 1, 0);
  const dvec3 r = glm::normalize(glm::cross(f, up));
  const dvec3 u = glm::cross(r, f);
  return glm::normalize(glm::quat_cast(glm::dmat3(r, u, -f)));
}

json quat(const glm::dquat& q) { return json::array({round6(q.x), round6(q.y), round6(q.z), round6(q.w)}); }

// ---- the document ----

int Document::material(json m) {
  if (m.contains("extensions")) {
    for (auto& [k, v] : m["extensions"].items()) extensions_.insert(k);
  }
  textured_.push_back(m["pbrMetallicRoughness"].contains("baseColorTexture"));
  materials_.push_back(std::move(m));
  return static_cast<int>(materials_.size() - 1);
}

int Document::texture(const std::vector<unsigned char>& png, const json& sampler, json image) {
  size_t s = 0;
  while (s < samplers_.size() && samplers_[s] != sampler) ++s;
  if (s == samplers_.size()) samplers_.push_back(sampler);
  image["mimeType"] = "image/png";
  image["uri"] = "data:image/png;base64," + base64_encode(png);
  images_.push_back(std::move(image));
  textures_.push_back({{"sampler", s}, {"source", images_.size() - 1}});
  return static_cast<int>(textures_.size() - 1);
}

size_t Document::view(const void* data, size_t bytes, int target) {
  while (bin_.size() % 4 != 0) bin_.push_back(0);
  const size_t off = bin_.size();
  bin_.resize(off + bytes);
  std::memcpy(bin_.data() + off, data, bytes);
  json v = {{"buffer", 0}, {"byteOffset", off}, {"byteLength", bytes}};
  if (target != 0) v["target"] = target;
  views_.push_back(std::move(v));
  return views_.size() - 1;
}

size_t Document::append(json& array, json item) {
  array.push_back(std::move(item));
  return array.size() - 1;
}

size_t Document::floats(const std::vector<float>& v, const char* type, int target, bool with_bounds) {
  const std::string t = type;
  const size_t n = t == "SCALAR" ? 1 : t == "VEC2" ? 2 : t == "VEC3" ? 3 : 4;
  json a = {{"bufferView", view(v.data(), v.size() * 4, target)},
            {"componentType", 5126},
            {"count", v.size() / n},
            {"type", type}};
  if (with_bounds) {
    json lo = json::array(), hi = json::array();
    for (size_t k = 0; k < n; ++k) {
      float mn = v[k], mx = v[k];
      for (size_t i = k; i < v.size(); i += n) {
        mn = std::min(mn, v[i]);
        mx = std::max(mx, v[i]);
      }
      lo.push_back(double{mn});
      hi.push_back(double{mx});
    }
    a["min"] = lo;
    a["max"] = hi;
  }
  return accessor(std::move(a));
}

size_t Document::indices(const std::vector<uint32_t>& idx, int component) {
  size_t v = 0;
  if (component == 5123) {
    const std::vector<uint16_t> s(idx.begin(), idx.end());
    v = view(s.data(), s.size() * 2, 34963);
  } else {
    v = view(idx.data(), idx.size() * 4, 34963);
  }
  return accessor({{"bufferView", v}, {"componentType", component}, {"count", idx.size()}, {"type", "SCALAR"}});
}

std::string Document::finish(const std::string& generator, const std::string& scene_name) const {
  json root;
  root["asset"] = {{"version", "2.0"}, {"generator", generator}};
  root["buffers"] = json::array(
      {{{"byteLength", bin_.size()}, {"uri", "data:application/octet-stream;base64," + base64_encode(bin_)}}});
  const std::pair<const char*, const json*> arrays[] = {
      {"bufferViews", &views_}, {"accessors", &accessors_},  {"meshes", &meshes_}, {"materials", &materials_},
      {"nodes", &nodes_},       {"cameras", &cameras_},      {"images", &images_}, {"textures", &textures_},
      {"samplers", &samplers_}, {"animations", &animations_}};
  for (const auto& [key, a] : arrays) {
    if (!a->empty()) root[key] = *a;
  }
  std::set<std::string> ext = extensions_;
  if (!lights_.empty()) {
    root["extensions"] = {{"KHR_lights_punctual", {{"lights", lights_}}}};
    ext.insert("KHR_lights_punctual");
  }
  if (!ext.empty()) root["extensionsUsed"] = json(std::vector<std::string>(ext.begin(), ext.end()));
  std::set<size_t> children;
  for (const json& n : nodes_) {
    if (n.contains("children")) {
      for (const json& c : n["children"]) children.insert(c.get<size_t>());
    }
  }
  json roots = json::array();
  for (size_t i = 0; i < nodes_.size(); ++i) {
    if (children.count(i) == 0) roots.push_back(i);
  }
  root["scene"] = 0;
  root["scenes"] = json::array({{{"name", scene_name}, {"nodes", roots}}});
  return root.dump(1) + "\n";
}

std::vector<std::string> scene_names(const std::vector<NamedScene>& scenes) {
  std::vector<std::string> names;
  for (const NamedScene& s : scenes) names.emplace_back(s.name);
  return names;
}

std::string scene_gltf(const std::vector<NamedScene>& scenes, const std::string& name, const std::string& what) {
  for (const NamedScene& s : scenes) {
    if (name == s.name) return s.gltf();
  }
  throw std::invalid_argument("unknown " + what + " '" + name + "'");
}

void write_scenes(const std::string& dir, const std::vector<NamedScene>& scenes) {
  std::filesystem::create_directories(dir);
  for (const NamedScene& s : scenes) {
    const std::string t = s.gltf();
    const std::string path = (std::filesystem::path(dir) / (std::string(s.name) + ".gltf")).string();
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(t.data(), static_cast<std::streamsize>(t.size()));
    out.close();
    if (!out) throw std::runtime_error(path + ": cannot write");
  }
}

}  // namespace gltf_writer
}  // namespace onyx
