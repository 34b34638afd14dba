// The onyx Python module (pybind11, NumPy): the Context with every state call, draws from NumPy
// arrays, passes and queries; the hardware configuration; every buffer read back as a NumPy
// array (rows top to bottom, as image files and matplotlib have them); scenes; onyx.render (the
// frame of `onyx render`, its --stats dict); the sweep; image files. onyx::Error becomes
// onyx.Error (a RuntimeError) with the same message. docs/extending.md has a walk-through.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cctype>
#include <chrono>
#include <cstring>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bench/studies/sweep.hpp"
#include "io/image_file.hpp"
#include "io/image_io.hpp"
#include "io/stats_json.hpp"
#include "pipeline/api.hpp"
#include "scenes/bundled.hpp"
#include "scenes/conventions.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/render_stats.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/frame/settings.hpp"

namespace py = pybind11;
using namespace onyx;

namespace {

// ---- conversions ----

using Vec = std::vector<float>;

glm::vec3 vec3(const Vec& v, const char* what) {
  if (v.size() != 3) throw Error(std::string(what) + ": expected 3 numbers, got " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}
glm::vec4 vec4(const Vec& v, const char* what) {
  if (v.size() != 4) throw Error(std::string(what) + ": expected 4 numbers, got " + std::to_string(v.size()));
  return {v[0], v[1], v[2], v[3]};
}
// A 4x4 matrix as NumPy writes it (m[row][column]) to glm's columns.
glm::mat4 mat4(const py::array_t<float, py::array::c_style | py::array::forcecast>& a, const char* what) {
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) throw Error(std::string(what) + ": expected a 4x4 matrix");
  glm::mat4 m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[c][r] = a.at(r, c);
  return m;
}
py::array_t<float> from_mat4(const glm::mat4& m) {
  py::array_t<float> a({4, 4});
  auto v = a.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v(r, c) = m[c][r];
  return a;
}

// Rows bottom to top (the buffers) to an H x W (x C) array with rows top to bottom.
template <typename T>
py::array_t<T> top_down(const T* data, int w, int h, int channels) {
  std::vector<py::ssize_t> shape = {h, w};
  if (channels > 1) shape.push_back(channels);
  py::array_t<T> a(shape);
  T* out = a.mutable_data();
  const size_t row = static_cast<size_t>(w) * channels;
  for (int y = 0; y < h; ++y)
    std::memcpy(out + static_cast<size_t>(y) * row, data + static_cast<size_t>(h - 1 - y) * row, row * sizeof(T));
  return a;
}

py::array color_array(const ColorImage& img) {
  if (img.format == ColorFormat::RGBA8) return top_down(img.rgba8.data(), img.width, img.height, 4);
  return top_down(img.rgba32f.data(), img.width, img.height, 4);
}

// An N x K float32 array as N glm vectors (K = 3 or 4; texcoords may be N x 2: (s, t, 0, 1)).
template <typename V>
std::vector<V> rows_of(const py::object& o, int k, const char* what, bool st_ok = false) {
  std::vector<V> out;
  if (o.is_none()) return out;
  const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(o);
  if (!a) throw Error(std::string("draw: ") + what + " must be an array of numbers");
  const int cols = a.ndim() == 2 ? static_cast<int>(a.shape(1)) : -1;
  if (a.ndim() != 2 || (cols != k && !(st_ok && cols == 2)))
    throw Error(std::string("draw: ") + what + " must be N x " + std::to_string(k) + (st_ok ? " (or N x 2)" : "") +
                ", got " + std::to_string(a.ndim()) + " dimensions");
  out.resize(static_cast<size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    V v(0.0f);
    for (int c = 0; c < cols; ++c) v[c] = a.at(i, c);
    if constexpr (V::length() == 4)
      if (cols == 2) v[3] = 1.0f;
    out[static_cast<size_t>(i)] = v;
  }
  return out;
}

std::vector<uint32_t> indices_of(const py::object& o) {
  std::vector<uint32_t> out;
  if (o.is_none()) return out;
  const auto a = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(o);
  if (!a) throw Error("draw: indices must be an array of integers");
  const int64_t* p = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    if (p[i] < 0 || p[i] > 0xFFFFFFFFll) throw Error("draw: index " + std::to_string(p[i]) + " is not a uint32");
    out.push_back(static_cast<uint32_t>(p[i]));
  }
  return out;
}

template <typename F>
void draw_with(Context& ctx, const py::object& positions, const py::object& normals, const py::object& colors,
               const py::object& texcoords, const py::object& indices, F&& call) {
  if (positions.is_none()) throw Error("draw: positions are required");
  const std::vector<glm::vec3> p = rows_of<glm::vec3>(positions, 3, "positions");
  const std::vector<glm::vec3> n = rows_of<glm::vec3>(normals, 3, "normals");
  const std::vector<glm::vec4> c = rows_of<glm::vec4>(colors, 4, "colors");
  const std::vector<glm::vec4> t = rows_of<glm::vec4>(texcoords, 4, "texcoords", true);
  const std::vector<uint32_t> idx = indices_of(indices);
  VertexInput v;
  v.positions = p;
  v.normals = n;
  v.colors = c;
  v.texcoords = t;
  call(ctx, v, std::span<const uint32_t>(idx));
}

// A Python name for an enum value: its onyx name with '-' as '_' ("ftb-dz" -> "ftb_dz").
std::string py_name(std::string_view s) {
  std::string out(s);
  for (char& ch : out)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  if (!out.empty() && std::isdigit(static_cast<unsigned char>(out[0]))) out = "_" + out;
  return out;
}

template <NamedEnum E>
void bind_enum(py::module_& m, const char* name) {
  py::enum_<E> e(m, name);
  for (const EnumName<E>& n : enum_names(E{}).entries) e.value(py_name(n.name).c_str(), n.value);
}

HardwareConfig hardware_of(const py::dict& d, HardwareConfig hw = {}) {
  for (const auto& [k, v] : d) hw.set(py::str(k).cast<std::string>(), py::str(v).cast<std::string>());
  hw.validate();
  return hw;
}

// A setting's value as --set spells it: True and False as on and off, anything else as str() writes it.
std::string setting_text(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "on" : "off";
  return py::str(v).cast<std::string>();
}

RenderSettings settings_of(const py::dict& d) {
  RenderSettings s;
  for (const auto& [k, v] : d) apply_setting(s, py::str(k).cast<std::string>(), setting_text(v));
  return s;
}

py::object json_to_py(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// The image size as onyx render takes --width and --height (camera_image_size, docs/scenes.md):
// None for a size not given; the default 512 wide, and a file camera's aspectRatio sets the size
// not given (512 x 384 for 4:3). Both given in another shape: kept, and onyx render's note as a
// Python warning (UserWarning).
ImageSize image_size(const Scene& scene, int camera_index, const py::object& width, const py::object& height) {
  const HardwareConfig defaults;
  auto dimension = [](const py::object& v, int fallback, const char* what) {
    if (v.is_none()) return fallback;
    const int n = v.cast<int>();
    if (n < 1 || n > HardwareConfig::kMaxDimension)
      throw Error(std::string(what) + " " + std::to_string(n) + " is outside 1.." +
                  std::to_string(HardwareConfig::kMaxDimension));
    return n;
  };
  const ImageSize size =
      camera_image_size(scene, camera_index, dimension(width, defaults.width, "width"),
                        dimension(height, defaults.height, "height"), !width.is_none(), !height.is_none());
  if (!size.note.empty()) py::module_::import("warnings").attr("warn")("onyx: note: " + size.note);
  return size;
}

// The text a Python-started trace is written into, per Context (the stream must outlive the
// recording; stop_trace hands the text back and forgets it).
std::map<const Context*, std::unique_ptr<std::ostringstream>>& traces() {
  static std::map<const Context*, std::unique_ptr<std::ostringstream>> t;
  return t;
}

}  // namespace

PYBIND11_MODULE(onyx, m) {
  m.doc() = "onyx: a software emulation of Diefenbach's multi-pass pipeline (docs/extending.md)";
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      error(e.what());
    }
  });

  bind_enum<CompareFunc>(m, "CompareFunc");
  bind_enum<StencilOp>(m, "StencilOp");
  bind_enum<ThesisStencilPass>(m, "ThesisStencilPass");
  bind_enum<BlendFactor>(m, "BlendFactor");
  bind_enum<BlendEquation>(m, "BlendEquation");
  bind_enum<AccumOp>(m, "AccumOp");
  bind_enum<Face>(m, "Face");
  bind_enum<CullMode>(m, "CullMode");
  bind_enum<ColorFormat>(m, "ColorFormat");
  bind_enum<DepthFormat>(m, "DepthFormat");
  bind_enum<AccumFormat>(m, "AccumFormat");
  bind_enum<FogMode>(m, "FogMode");
  bind_enum<SpecularModel>(m, "SpecularModel");
  bind_enum<TexFilter>(m, "TexFilter");
  bind_enum<TexWrap>(m, "TexWrap");
  bind_enum<TexEnv>(m, "TexEnv");
  bind_enum<TexGenMode>(m, "TexGenMode");
  bind_enum<MatrixMode>(m, "MatrixMode");
  bind_enum<MaterialFace>(m, "MaterialFace");
  bind_enum<PassKind>(m, "PassKind");
  m.attr("CLEAR_COLOR") = static_cast<uint32_t>(kClearColor);
  m.attr("CLEAR_DEPTH") = static_cast<uint32_t>(kClearDepth);
  m.attr("CLEAR_STENCIL") = static_cast<uint32_t>(kClearStencil);
  m.attr("CLEAR_ACCUM") = static_cast<uint32_t>(kClearAccum);
  m.attr("NO_BUFFER") = Context::kNoBuffer;

  py::class_<HardwareConfig>(m, "HardwareConfig")
      .def(py::init([](const py::kwargs& kw) {
             py::dict d;
             for (const auto& [k, v] : kw) d[k] = v;
             return hardware_of(d);
           }),
           "HardwareConfig(width=512, height=512, depth_buffers=..., ...): the keys of --hw")
      .def("set", [](HardwareConfig& hw, const std::string& k,
                     const py::object& v) { hw.set(k, py::str(v).cast<std::string>()); })
      .def("validate", &HardwareConfig::validate)
      .def_static("keys", &HardwareConfig::keys)
      .def("as_dict", [](const HardwareConfig& hw) { return json_to_py(hardware_json(hw)); })
      .def_readwrite("width", &HardwareConfig::width)
      .def_readwrite("height", &HardwareConfig::height)
      .def_readwrite("depth_buffers", &HardwareConfig::depth_buffers)
      .def_readwrite("color_buffers", &HardwareConfig::color_buffers)
      .def_readwrite("stencil_bits", &HardwareConfig::stencil_bits)
      .def_readwrite("color_format", &HardwareConfig::color_format)
      .def_readwrite("depth_format", &HardwareConfig::depth_format)
      .def_readwrite("accum_format", &HardwareConfig::accum_format)
      .def_readwrite("tile_size", &HardwareConfig::tile_size)
      .def_readwrite("threads", &HardwareConfig::threads)
      .def("__repr__", [](const HardwareConfig& hw) { return "HardwareConfig(" + hardware_json(hw).dump() + ")"; });

  py::class_<Requirements>(m, "Requirements")
      .def(py::init<>())
      .def_readwrite("depth_buffers", &Requirements::depth_buffers)
      .def_readwrite("stencil_bits", &Requirements::stencil_bits)
      .def_readwrite("color_buffers", &Requirements::color_buffers)
      .def_readwrite("accumulation", &Requirements::accumulation)
      .def_readwrite("float_color", &Requirements::float_color);

  py::class_<Material>(m, "Material")
      .def(py::init<>())
      .def_property(
          "emission",
          [](const Material& x) {
            return std::array<float, 4>{x.emission.r, x.emission.g, x.emission.b, x.emission.a};
          },
          [](Material& x, const Vec& v) { x.emission = vec4(v, "Material.emission"); })
      .def_property(
          "ambient",
          [](const Material& x) {
            return std::array<float, 4>{x.ambient.r, x.ambient.g, x.ambient.b, x.ambient.a};
          },
          [](Material& x, const Vec& v) { x.ambient = vec4(v, "Material.ambient"); })
      .def_property(
          "diffuse",
          [](const Material& x) {
            return std::array<float, 4>{x.diffuse.r, x.diffuse.g, x.diffuse.b, x.diffuse.a};
          },
          [](Material& x, const Vec& v) { x.diffuse = vec4(v, "Material.diffuse"); })
      .def_property(
          "specular",
          [](const Material& x) {
            return std::array<float, 4>{x.specular.r, x.specular.g, x.specular.b, x.specular.a};
          },
          [](Material& x, const Vec& v) { x.specular = vec4(v, "Material.specular"); })
      .def_readwrite("shininess", &Material::shininess)
      .def_readwrite("roughness", &Material::roughness);

  py::class_<PassRecord>(m, "PassRecord")
      .def_readonly("kind", &PassRecord::kind)
      .def_readonly("label", &PassRecord::label)
      .def_readonly("depth", &PassRecord::depth)
      .def_readonly("commands", &PassRecord::commands)
      .def_property_readonly("counters", [](const PassRecord& r) { return json_to_py(counters_json(r.counters)); });

  py::class_<Context>(m, "Context")
      .def(py::init<const HardwareConfig&>())
      .def(py::init([](const py::kwargs& kw) {
             py::dict d;
             for (const auto& [k, v] : kw) d[k] = v;
             return new Context(hardware_of(d));
           }),
           "Context(width=..., height=..., depth_buffers=..., ...): a framebuffer of those --hw keys")
      .def_property_readonly("config", &Context::config)
      .def("require", &Context::require)
      .def_static("extensions", &Context::extensions)
      // matrices
      .def("matrix_mode", &Context::matrix_mode)
      .def("push_matrix", &Context::push_matrix)
      .def("pop_matrix", &Context::pop_matrix)
      .def("load_identity", &Context::load_identity)
      .def("load_matrix", [](Context& c, const py::array_t<float, py::array::c_style | py::array::forcecast>& a) { c.load_matrix(mat4(a, "load_matrix")); })
      .def("mult_matrix", [](Context& c, const py::array_t<float, py::array::c_style | py::array::forcecast>& a) { c.mult_matrix(mat4(a, "mult_matrix")); })
      .def("translate", [](Context& c, const Vec& t) { c.translate(vec3(t, "translate")); })
      .def("rotate", [](Context& c, float deg, const Vec& axis) { c.rotate(deg, vec3(axis, "rotate")); })
      .def("scale", [](Context& c, const Vec& s) { c.scale(vec3(s, "scale")); })
      .def("perspective", &Context::perspective)
      .def("ortho", &Context::ortho)
      .def("look_at", [](Context& c, const Vec& e, const Vec& t, const Vec& u) {
        c.look_at(vec3(e, "look_at"), vec3(t, "look_at"), vec3(u, "look_at"));
      })
      .def("matrix", [](const Context& c, MatrixMode mm) { return from_mat4(c.matrix(mm)); })
      // viewport, scissor, culling, clip planes
      .def("viewport", &Context::viewport)
      .def("depth_range", &Context::depth_range)
      .def("scissor", &Context::scissor)
      .def("scissor_enable", &Context::scissor_enable)
      .def("cull_face", &Context::cull_face)
      .def("front_face_ccw", &Context::front_face_ccw)
      .def("clip_plane", [](Context& c, int i, const Vec& p) { c.clip_plane(i, vec4(p, "clip_plane")); })
      .def("clip_plane_enable", &Context::clip_plane_enable)
      .def("image_transform", [](Context& c, const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
        if (a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3) throw Error("image_transform: expected a 3x3 matrix");
        glm::dmat3 h;
        for (int r = 0; r < 3; ++r)
          for (int col = 0; col < 3; ++col) h[col][r] = a.at(r, col);
        c.image_transform(h);
      }, "the named extension image_transform (section 3.2): a 3x3 projective map of window coordinates")
      // colour, normals, lighting
      .def("color", [](Context& c, const Vec& v) { c.color(vec4(v, "color")); })
      .def("normal", [](Context& c, const Vec& v) { c.normal(vec3(v, "normal")); })
      .def("lighting_enable", &Context::lighting_enable)
      .def("light_enable", &Context::light_enable)
      .def("light_position", [](Context& c, int i, const Vec& p) { c.light_position(i, vec4(p, "light_position")); })
      .def("light_color", [](Context& c, int i, const Vec& a, const Vec& d, const Vec& s) {
        c.light_color(i, vec4(a, "light_color"), vec4(d, "light_color"), vec4(s, "light_color"));
      })
      .def("light_spot", [](Context& c, int i, const Vec& dir, float e, float cutoff) { c.light_spot(i, vec3(dir, "light_spot"), e, cutoff); })
      .def("light_attenuation", &Context::light_attenuation)
      .def("material", &Context::material)
      .def("light_model_ambient", [](Context& c, const Vec& v) { c.light_model_ambient(vec4(v, "light_model_ambient")); })
      .def("light_model_local_viewer", &Context::light_model_local_viewer)
      .def("light_model_two_sided", &Context::light_model_two_sided)
      .def("specular_model", &Context::specular_model)
      .def("color_material", &Context::color_material)
      .def("per_pixel_lighting", &Context::per_pixel_lighting)
      // textures: an H x W x 4 uint8 array (rows top to bottom)
      .def("texture_image", [](Context& c, const py::array_t<uint8_t, py::array::c_style | py::array::forcecast>& a) {
        if (a.ndim() != 3 || a.shape(2) != 4) throw Error("texture_image: expected an H x W x 4 uint8 array");
        Texture t;
        t.width = static_cast<int>(a.shape(1));
        t.height = static_cast<int>(a.shape(0));
        t.texels.resize(static_cast<size_t>(t.width) * t.height);
        for (int j = 0; j < t.height; ++j)  // texel row 0 is the bottom (t = 0)
          std::memcpy(&t.texels[static_cast<size_t>(j) * t.width], a.data(t.height - 1 - j, 0, 0), static_cast<size_t>(t.width) * 4);
        c.texture_image(t);
      })
      .def("texture_enable", &Context::texture_enable)
      .def("texture_filter", &Context::texture_filter)
      .def("texture_wrap", &Context::texture_wrap)
      .def("texture_env", [](Context& c, TexEnv e, const Vec& col) { c.texture_env(e, vec4(col, "texture_env")); })
      .def("texgen", [](Context& c, int coord, TexGenMode mode, const Vec& plane) { c.texgen(coord, mode, vec4(plane, "texgen")); })
      // fog
      .def("fog_enable", &Context::fog_enable)
      .def("fog_mode", &Context::fog_mode)
      .def("fog_range", &Context::fog_range)
      .def("fog_density", &Context::fog_density)
      .def("fog_color", [](Context& c, const Vec& v) { c.fog_color(vec4(v, "fog_color")); })
      .def("fog_plane", [](Context& c, bool on, const Vec& p) { c.fog_plane(on, vec4(p, "fog_plane")); })
      // the Z buffers (the DZ and TZ extension)
      .def("depth_function", &Context::depth_function)
      .def("depth_write", &Context::depth_write)
      .def("depth_clear", &Context::depth_clear)
      .def("copy_depth", &Context::copy_depth)
      .def("copy_color_to_depth", &Context::copy_color_to_depth)
      .def("depth_write_buffer", &Context::depth_write_buffer)
      // stencil planes
      .def("stencil", &Context::stencil)
      .def("stencil_enable", &Context::stencil_enable)
      .def("stencil_func", &Context::stencil_func)
      .def("stencil_op", &Context::stencil_op)
      .def("stencil_write_mask", &Context::stencil_write_mask)
      .def("stencil_func_face", &Context::stencil_func_face)
      .def("stencil_op_face", &Context::stencil_op_face)
      .def("two_sided_stencil", &Context::two_sided_stencil)
      .def("apply_stencil", &Context::apply_stencil)
      // colour writes and blending
      .def("color_write_mask", &Context::color_write_mask)
      .def("color_mask", &Context::color_mask)
      .def("blend_function", &Context::blend_function)
      .def("color_blend_function", &Context::color_blend_function)
      .def("alpha_blend_function", &Context::alpha_blend_function)
      .def("blend_equation", &Context::blend_equation)
      .def("blend_color", [](Context& c, const Vec& v) { c.blend_color(vec4(v, "blend_color")); })
      .def("draw_buffer", &Context::draw_buffer)
      .def("read_buffer", &Context::read_buffer)
      .def("fragment_depth_color", &Context::fragment_depth_color)
      .def("draw_pixels", [](Context& c, const py::array& a) {
        // An H x W x 4 array, rows top to bottom: uint8 for RGBA8 buffers, float32 for RGBA32F.
        if (a.ndim() != 3 || a.shape(2) != 4) throw Error("draw_pixels: expected an H x W x 4 array");
        ColorImage img;
        img.width = static_cast<int>(a.shape(1));
        img.height = static_cast<int>(a.shape(0));
        img.format = c.config().color_format;
        const size_t row = static_cast<size_t>(img.width) * 4;
        if (img.format == ColorFormat::RGBA8) {
          const auto u = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(a);
          img.rgba8.resize(row * img.height);
          for (int y = 0; y < img.height; ++y)
            std::memcpy(&img.rgba8[static_cast<size_t>(y) * row], u.data(img.height - 1 - y, 0, 0), row);
        } else {
          const auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
          img.rgba32f.resize(row * img.height);
          for (int y = 0; y < img.height; ++y)
            std::memcpy(&img.rgba32f[static_cast<size_t>(y) * row], f.data(img.height - 1 - y, 0, 0), row * sizeof(float));
        }
        c.draw_pixels(img);
      })
      // the named extension fragment_capture: every fragment that passes, as a list of dicts
      .def("begin_fragment_capture", &Context::begin_fragment_capture)
      .def("end_fragment_capture", [](Context& c) {
        py::list out;
        for (const CapturedFragment& f : c.end_fragment_capture())
          out.append(py::dict(py::arg("x") = f.x, py::arg("y") = f.y, py::arg("depth") = f.depth,
                              py::arg("depth_raw") = f.depth_raw,
                              py::arg("color") = std::array<float, 4>{f.color.r, f.color.g, f.color.b, f.color.a},
                              py::arg("draw") = f.draw, py::arg("primitive") = f.primitive,
                              py::arg("front_facing") = f.front_facing));
        return out;
      })
      .def("capturing_fragments", &Context::capturing_fragments)
      // clears and the accumulation buffer
      .def("clear_color", [](Context& c, const Vec& v) { c.clear_color(vec4(v, "clear_color")); })
      .def("clear_depth", &Context::clear_depth)
      .def("clear_stencil", &Context::clear_stencil)
      .def("clear_accum", [](Context& c, const Vec& v) { c.clear_accum(vec4(v, "clear_accum")); })
      .def("clear", &Context::clear)
      .def("accumulate", &Context::accumulate, py::arg("op"), py::arg("value") = 1.0f)
      // draws: N x 3 positions, optional N x 3 normals, N x 4 colours, N x 4 (or N x 2) texture
      // coordinates, indices (a flat array; none: the vertices in order)
      .def(
          "draw_triangles",
          [](Context& c, const py::object& positions, const py::object& normals, const py::object& colors,
             const py::object& texcoords, const py::object& indices) {
            draw_with(c, positions, normals, colors, texcoords, indices,
                      [](Context& x, const VertexInput& v, std::span<const uint32_t> i) { x.draw_triangles(v, i); });
          },
          py::arg("positions"), py::arg("normals") = py::none(), py::arg("colors") = py::none(),
          py::arg("texcoords") = py::none(), py::arg("indices") = py::none())
      .def(
          "draw_lines",
          [](Context& c, const py::object& positions, const py::object& normals, const py::object& colors,
             const py::object& texcoords, const py::object& indices) {
            draw_with(c, positions, normals, colors, texcoords, indices,
                      [](Context& x, const VertexInput& v, std::span<const uint32_t> i) { x.draw_lines(v, i); });
          },
          py::arg("positions"), py::arg("normals") = py::none(), py::arg("colors") = py::none(),
          py::arg("texcoords") = py::none(), py::arg("indices") = py::none())
      // passes and queries
      .def("begin_pass", &Context::begin_pass)
      .def("end_pass", &Context::end_pass)
      .def("begin_query", &Context::begin_query)
      .def("end_query", &Context::end_query)
      .def("query_result", &Context::query_result)
      .def("finish", &Context::finish)
      .def("stats", [](Context& c) {
        const FrameStats s = c.stats();
        py::dict d;
        d["passes"] = json_to_py(passes_json(s));
        d["units"] = json_to_py(counters_json(s.total));
        d["pass_list"] = s.passes;
        return d;
      })
      .def("reset_stats", &Context::reset_stats)
      // the trace (docs/trace.md): the calls from here on, as text, until stop_trace returns it
      .def("start_trace", [](Context& c) {
        auto* text = new std::ostringstream;
        traces()[&c].reset(text);
        c.start_trace(*text);
      })
      .def("stop_trace", [](Context& c) {
        auto it = traces().find(&c);
        if (it == traces().end()) throw Error("stop_trace: no trace was started on this Context");
        c.stop_trace();
        const std::string text = it->second->str();
        traces().erase(it);
        return text;
      })
      .def("tracing", &Context::tracing)
      // readback: rows top to bottom
      .def("read_color", [](Context& c, int i) { return color_array(c.read_color(i)); }, py::arg("buffer") = 0)
      .def("read_depth", [](Context& c, int i) {
        const DepthImage d = c.read_depth(i);
        std::vector<double> unit(d.values.size());
        for (size_t k = 0; k < unit.size(); ++k) unit[k] = d.unit(k);
        return top_down(unit.data(), d.width, d.height, 1);
      }, py::arg("buffer") = 0, "Z buffer i as values in [0, 1] (0: ZMIN, 1: ZMAX)")
      .def("read_depth_raw", [](Context& c, int i) {
        const DepthImage d = c.read_depth(i);
        return top_down(d.values.data(), d.width, d.height, 1);
      }, py::arg("buffer") = 0, "Z buffer i as stored (fixed-point values or float bits)")
      .def("read_stencil", [](Context& c) {
        const StencilImage s = c.read_stencil();
        return top_down(s.values.data(), s.width, s.height, 1);
      })
      .def("read_accum", [](Context& c) {
        const AccumImage a = c.read_accum();
        return top_down(a.values.data(), a.width, a.height, 4);
      })
      .def("color_hash", [](Context& c, int i) {
        const ColorImage img = c.read_color(i);
        return hex64(fnv1a64(img.data(), img.bytes()));
      }, py::arg("buffer") = 0, "FNV-1a 64 of the buffer's bytes, as --stats' color_hash")
      .def(
          "picture",
          [](Context& c, const std::string& buffer, int i) {
            // The picture --dump-buffers writes of that buffer (io/image_io.hpp): RGB, rows top to bottom.
            Picture p;
            if (buffer == "color") p = color_picture(c.read_color(i));
            else if (buffer == "depth") p = depth_picture(c.read_depth(i));
            else if (buffer == "stencil") p = stencil_picture(c.read_stencil());
            else if (buffer == "accum") p = accum_picture(c.read_accum());
            else throw Error("picture: the buffer is color, depth, stencil or accum, got '" + buffer + "'");
            return top_down(p.rgb.data(), p.width, p.height, 3);
          },
          py::arg("buffer"), py::arg("index") = 0)
      .def("read_pixel", [](Context& c, int x, int y) {
        const PixelValues v = c.read_pixel(x, y);
        py::dict d;
        py::list color, depth;
        for (int b = 0; b < PixelValues::kMaxBuffers; ++b) {
          if (v.has_color[b]) color.append(std::array<float, 4>{v.color[b][0], v.color[b][1], v.color[b][2], v.color[b][3]});
          if (v.has_depth[b]) depth.append(v.depth[b]);
        }
        d["color"] = color;
        d["depth"] = depth;
        d["stencil"] = v.has_stencil ? py::object(py::int_(v.stencil)) : py::object(py::none());
        d["accum"] = v.has_accum ? py::object(py::cast(std::array<float, 4>{v.accum[0], v.accum[1], v.accum[2], v.accum[3]}))
                                 : py::object(py::none());
        return d;
      }, "pixel (x, y), window coordinates (row 0 at the bottom), of every allocated buffer")
      .def("has_color_buffer", &Context::has_color_buffer)
      .def("has_depth_buffer", &Context::has_depth_buffer)
      .def("has_stencil_buffer", &Context::has_stencil_buffer)
      .def("has_accum_buffer", &Context::has_accum_buffer);

  // ---- scenes and the frame ----
  py::class_<Scene>(m, "Scene")
      .def_property_readonly("meshes",
                             [](const Scene& s) {
                               std::vector<std::string> names;
                               for (const SceneMesh& mesh : s.meshes) names.push_back(mesh.name);
                               return names;
                             })
      .def_property_readonly("cameras", [](const Scene& s) { return s.cameras.size(); })
      .def_property_readonly("lights", [](const Scene& s) { return s.lights.size(); })
      .def_property_readonly("warnings", [](const Scene& s) { return s.warnings; });
  m.def(
      "load_scene", [](const std::string& name) { return load_gltf(resolve_scene(name)); },
      "a .gltf/.glb file or a bundled scene name (onyx.scenes())");
  m.def("scenes", &bundled_scene_names);
  m.def(
      "settings",
      [] {
        py::dict d;
        for (const SettingGroup& g : settings_table())
          for (const Setting& s : g.settings)
            d[py::str(s.key)] =
                py::dict(py::arg("values") = s.values, py::arg("default") = s.default_value, py::arg("help") = s.help);
        return d;
      },
      "every --set key: its values, default and help");
  m.def(
      "render",
      [](const py::object& scene_arg, const py::object& width_arg, const py::object& height_arg,
         const py::dict& settings, const py::dict& hw) {
        const Scene scene = py::isinstance<Scene>(scene_arg)
                                ? scene_arg.cast<Scene>()
                                : load_gltf(resolve_scene(py::str(scene_arg).cast<std::string>()));
        const RenderSettings s = settings_of(settings);
        const ImageSize size = image_size(scene, s.camera_index, width_arg, height_arg);
        const int width = size.width, height = size.height;
        HardwareConfig base;
        base.width = width;
        base.height = height;
        std::vector<std::string> pinned = {"width", "height"};  // as onyx render's --width and --height
        for (const auto& [k, v] : hw) pinned.push_back(py::str(k).cast<std::string>());
        base = hardware_of(hw, base);
        const std::vector<TechniqueRequirement> reqs = frame_requirements(scene, s, width, height);
        const HardwareConfig fitted = fit_hardware(base, reqs, pinned);
        fitted.validate();
        const auto t0 = std::chrono::steady_clock::now();
        Context ctx(fitted);
        const SceneRenderResult r = render_scene(ctx, scene, s);
        std::vector<std::string> warnings = scene.warnings;
        const FrameStats st = ctx.stats();
        if (const std::string blind = frame_sees_nothing(scene, st); !blind.empty()) warnings.push_back(blind);
        const ColorImage img = ctx.read_color(0);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        const std::string name =
            py::isinstance<Scene>(scene_arg) ? std::string("(a Scene)") : py::str(scene_arg).cast<std::string>();
        nlohmann::json j = requirements_json(reqs, pinned);
        j.update(scene_stats_json(name, r, s, warnings));
        j.update(frame_stats_json(ctx.stats(), fitted, hex64(fnv1a64(img.data(), img.bytes())), ms));
        py::dict out;
        out["image"] = color_array(img);
        out["stats"] = json_to_py(j);
        return out;
      },
      py::arg("scene"), py::arg("width") = py::none(), py::arg("height") = py::none(), py::arg("settings") = py::dict(),
      py::arg("hw") = py::dict(),
      "the frame of `onyx render SCENE --width W --height H --set K=V... --hw K=V...`: a dict with 'image' "
      "(H x W x 4, rows top to bottom) and 'stats' (what --stats writes, color_hash included; the exposure used "
      "in stats['illumination']['exposure'], metered when stats['illumination']['exposure_auto']). width and "
      "height as onyx render's: a size not given follows the scene camera's aspectRatio, 512 wide by default "
      "(512 x 384 for 4:3, 512 x 512 without one)");

  m.def(
      "replay",
      [](const std::string& path, const py::dict& hw) {
        ReplayOptions ro;
        for (const auto& [k, v] : hw)
          ro.hw_overrides.emplace_back(py::str(k).cast<std::string>(), py::str(v).cast<std::string>());
        ReplayResult r = replay_trace_file(path, ro);
        return std::move(r.context);
      },
      py::arg("path"), py::arg("hw") = py::dict(),
      "a trace (onyx render --trace) replayed, under its recorded hardware or with --hw overrides: the Context");
  m.def(
      "sweep",
      [](const std::string& scene, const py::dict& grid, const py::object& width, const py::object& height,
         const py::dict& settings, const py::dict& hw, int repeat, int reference_spp) {
        SweepOptions o;
        o.scene = scene;
        {  // the size of the scene's camera, as onyx sweep takes it
          const ImageSize size =
              image_size(load_gltf(resolve_scene(scene)), settings_of(settings).camera_index, width, height);
          o.hw.width = size.width;
          o.hw.height = size.height;
        }
        o.hw = hardware_of(hw, o.hw);
        for (const auto& [k, v] : settings) o.sets.emplace_back(py::str(k).cast<std::string>(), setting_text(v));
        for (const auto& [k, values] : grid) {
          SweepAxis a;
          a.key = py::str(k).cast<std::string>();
          for (const py::handle& v : values) a.values.push_back(py::str(v).cast<std::string>());
          if (a.values.empty()) throw Error("sweep: the grid's " + a.key + " has no values");
          o.grid.push_back(std::move(a));
        }
        if (o.grid.empty()) throw Error("sweep: the grid is empty");
        o.repeat = repeat;
        o.reference_spp = reference_spp;
        const SweepResult r = run_sweep(o);
        py::list rows;
        for (const SweepRow& row : r.rows) {
          py::dict d;
          for (size_t i = 0; i < r.grid.size(); ++i) d[py::str(r.grid[i].key)] = row.values[i];
          d["ms_median"] = row.ms_median;
          d["passes"] = row.passes;
          d["passes_by_kind"] = row.passes_by_kind;
          d["specular_images"] = row.specular_images;
          d["color_hash"] = row.color_hash;
          if (row.compared) {
            d["rmse"] = row.error.rmse;
            d["max_abs"] = row.error.max_abs;
          }
          d["pareto"] = row.pareto;
          rows.append(d);
        }
        return rows;
      },
      py::arg("scene"), py::arg("grid"), py::arg("width") = py::none(), py::arg("height") = py::none(),
      py::arg("settings") = py::dict(), py::arg("hw") = py::dict(), py::arg("repeat") = 1, py::arg("reference_spp") = 0,
      "onyx sweep's rows: every combination of the grid rendered, timed, with its passes and hash (and its error "
      "against the ray-traced reference with reference_spp > 0); width and height as onyx.render's (onyx sweep's)");

  // ---- image files (through the image file module, as onyx's own readers) ----
  m.def(
      "read_image",
      [](const std::string& path) {
        detail::ImageInputFile f(path, "read_image: '" + path + "'");
        const int w = f.spec().width, h = f.spec().height, ch = f.spec().nchannels;
        py::array_t<float> a({h, w, ch});
        f.read(ch, ONYX_IMAGE_FLOAT, a.mutable_data());
        return a;
      },
      "an image file as an H x W x C float32 array (rows top to bottom; 8-bit files as v / 255)");
}
