#include "pipeline/replay.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <limits>
#include <unordered_map>

#include "framebuffer/error.hpp"
#include "pipeline/trace.hpp"

namespace onyx {
namespace {

// What a line's arrays may take: the budget's share left beside the framebuffer (and what else
// the caller reserved), and how messages say so.
struct LineBudget {
  uint64_t left = std::numeric_limits<uint64_t>::max();
  std::string name;       // the budget's name ("--max-memory")
  std::string text;       // "--max-memory (4 GiB) leaves 1.2 GiB beside the framebuffer (2.8 GiB)"
  std::string line_text;  // "what --max-memory (4 GiB) leaves beside the framebuffer (2.8 GiB): 1.2 GiB"
};

// The arguments of one trace line, read left to right without copying them out of the line;
// every failure names the line and call.
class Args {
 public:
  Args(std::string_view line, std::string where, const LineBudget& budget)
      : line_bytes_(line.size()), words_(line, where), where_(std::move(where)), budget_(budget) {
    total_ = words_.count();
    std::string_view first;
    if (words_.next(first)) call_ = first;
  }

  bool empty() const { return total_ == 0; }
  const std::string& call() const { return call_; }
  [[noreturn]] void fail(const std::string& what) const { throw Error(where_ + ": " + excerpt(call()) + ": " + what); }
  size_t remaining() const { return total_ - next_; }

  // The call's arrays (`bytes` decoded, described as `what`) checked against the budget before
  // they are allocated: the line, and the arrays three times (the call's, the Context's copy of
  // them, and what its geometry stage makes of them).
  void check_arrays(uint64_t bytes, const std::string& what) const {
    const uint64_t need = line_bytes_ + 3 * bytes;
    if (need > budget_.left)
      fail("the call needs " + format_bytes(need) + " (the line, " + format_bytes(line_bytes_) +
           ", and three copies of its arrays: " + what + ") but " + budget_.text + "; raise " + budget_.name +
           " or split the call");
  }

  std::string_view word(const char* expected) {
    std::string_view w;
    if (!words_.next(w))
      fail("too few arguments (argument " + std::to_string(next_) + ", " + expected + ", is missing)");
    ++next_;
    return w;
  }
  template <typename T>
  T integer(const char* what) {
    const std::string_view w = word(what);
    T v{};
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (r.ec != std::errc() || r.ptr != w.data() + w.size())
      fail("argument " + std::to_string(next_ - 1) + ": expected " + what + ", got '" + excerpt(w) + "'");
    return v;
  }
  int i32() { return integer<int>("an integer"); }
  uint32_t u32() { return integer<uint32_t>("an unsigned integer"); }
  uint64_t u64() { return integer<uint64_t>("an unsigned integer"); }
  size_t count() { return integer<size_t>("a count"); }
  // A count kept as an int (require's): a negative one is refused, not read as "needs nothing".
  int count_i32() {
    const int v = integer<int>("a count");
    if (v < 0) fail("argument " + std::to_string(next_ - 1) + ": the count " + std::to_string(v) + " is negative");
    return v;
  }
  bool boolean() {
    const int v = integer<int>("0 or 1");
    if (v != 0 && v != 1) fail("argument " + std::to_string(next_ - 1) + ": expected 0 or 1");
    return v == 1;
  }
  template <typename T>
  T real() {
    const std::string_view w = word("a number");
    T v{};
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (r.ec != std::errc() || r.ptr != w.data() + w.size())
      fail("argument " + std::to_string(next_ - 1) + ": expected a number, got '" + excerpt(w) + "'");
    return v;
  }
  float f32() { return real<float>(); }
  double f64() { return real<double>(); }
  std::string str() { return std::string(word("a string")); }
  glm::vec3 v3() {
    glm::vec3 v;
    for (int k = 0; k < 3; ++k) v[k] = f32();
    return v;
  }
  glm::vec4 v4() {
    glm::vec4 v;
    for (int k = 0; k < 4; ++k) v[k] = f32();
    return v;
  }
  glm::mat4 m4() {
    glm::mat4 m;
    for (int c = 0; c < 4; ++c) m[c] = v4();
    return m;
  }
  // A name of E's table (framebuffer/enum_names.hpp).
  template <NamedEnum E>
  E enumeration(const char* what) {
    const std::string_view w = word(what);
    const auto v = parse_enum<E>(w);
    if (!v)
      fail("argument " + std::to_string(next_ - 1) + ": unknown " + what + " '" + excerpt(w) + "' (expected one of " +
           enum_name_list<E>() + ")");
    return *v;
  }
  void done() const {
    if (next_ != total_)
      fail("too many arguments (" + std::to_string(total_ - 1) + " given, " + std::to_string(next_ - 1) + " expected)");
  }

 private:
  size_t line_bytes_;
  TraceWords words_;
  std::string where_;
  const LineBudget& budget_;
  std::string call_;
  size_t total_ = 0, next_ = 1;
};

CompareFunc cmp(Args& a) { return a.enumeration<CompareFunc>("compare function"); }
StencilOp sop(Args& a) { return a.enumeration<StencilOp>("stencil operation"); }
BlendFactor bf(Args& a) { return a.enumeration<BlendFactor>("blend factor"); }
BlendEquation beq(Args& a) { return a.enumeration<BlendEquation>("blend equation"); }

// Vertex arrays as written by TraceWriter::put(VertexInput) followed by the index list.
struct Geometry {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::vec4> colors, texcoords;
  std::vector<uint32_t> indices;
  VertexInput input() const {
    VertexInput v;
    v.positions = positions;
    v.normals = normals;
    v.colors = colors;
    v.texcoords = texcoords;
    return v;
  }
};

Geometry read_geometry(Args& a) {
  Geometry g;
  const size_t n = a.count();
  const bool has_n = a.boolean(), has_c = a.boolean(), has_t = a.boolean();
  const size_t per_vertex = 3 + (has_n ? 3 : 0) + (has_c ? 4 : 0) + (has_t ? 4 : 0);
  if (n > a.remaining() || n * per_vertex > a.remaining())
    a.fail("declares " + std::to_string(n) + " vertices but the line holds only " + std::to_string(a.remaining()) +
           " more values");
  std::string what = std::to_string(n) + " vertices of " + std::to_string(per_vertex) + " floats";
  a.check_arrays(n * per_vertex * sizeof(float), what);
  g.positions.reserve(n);
  for (size_t i = 0; i < n; ++i) g.positions.push_back(a.v3());
  if (has_n)
    for (size_t i = 0; i < n; ++i) g.normals.push_back(a.v3());
  if (has_c)
    for (size_t i = 0; i < n; ++i) g.colors.push_back(a.v4());
  if (has_t)
    for (size_t i = 0; i < n; ++i) g.texcoords.push_back(a.v4());
  const size_t ni = a.count();
  if (ni > a.remaining())
    a.fail("declares " + std::to_string(ni) + " indices but the line holds only " + std::to_string(a.remaining()));
  a.check_arrays((n * per_vertex + ni) * sizeof(float), what + ", " + std::to_string(ni) + " indices");
  g.indices.reserve(ni);
  for (size_t i = 0; i < ni; ++i) g.indices.push_back(a.u32());
  return g;
}

// The decoder of each call: reads the line's arguments and returns the call bound to them.
using Decoder = std::function<void(TraceVisitor&)> (*)(Args&);

#define ONYX_DECODE(name, ...) \
  { name, [](Args & a) -> std::function<void(TraceVisitor&)> __VA_ARGS__ }

const std::unordered_map<std::string, Decoder>& decoders() {
  static const std::unordered_map<std::string, Decoder> t{
      ONYX_DECODE("require",
                  {
                    Requirements q;
                    const std::string technique = a.str();
                    q.depth_buffers = a.count_i32();
                    q.stencil_bits = a.count_i32();
                    q.color_buffers = a.count_i32();
                    q.accumulation = a.boolean();
                    if (a.remaining() > 0) q.float_color = a.boolean();  // absent in older traces
                    a.done();
                    return [=](TraceVisitor& to) { to.require(q, technique); };
                  }),
      ONYX_DECODE("matrix_mode",
                  {
                    const auto m = a.enumeration<MatrixMode>("matrix mode");
                    a.done();
                    return [=](TraceVisitor& to) { to.matrix_mode(m); };
                  }),
      ONYX_DECODE("push_matrix",
                  {
                    a.done();
                    return [=](TraceVisitor& to) { to.push_matrix(); };
                  }),
      ONYX_DECODE("pop_matrix",
                  {
                    a.done();
                    return [=](TraceVisitor& to) { to.pop_matrix(); };
                  }),
      ONYX_DECODE("load_identity",
                  {
                    a.done();
                    return [=](TraceVisitor& to) { to.load_identity(); };
                  }),
      ONYX_DECODE("load_matrix",
                  {
                    const auto m = a.m4();
                    a.done();
                    return [=](TraceVisitor& to) { to.load_matrix(m); };
                  }),
      ONYX_DECODE("mult_matrix",
                  {
                    const auto m = a.m4();
                    a.done();
                    return [=](TraceVisitor& to) { to.mult_matrix(m); };
                  }),
      ONYX_DECODE("translate",
                  {
                    const auto v = a.v3();
                    a.done();
                    return [=](TraceVisitor& to) { to.translate(v); };
                  }),
      ONYX_DECODE("rotate",
                  {
                    const float d = a.f32();
                    const auto v = a.v3();
                    a.done();
                    return [=](TraceVisitor& to) { to.rotate(d, v); };
                  }),
      ONYX_DECODE("scale",
                  {
                    const auto v = a.v3();
                    a.done();
                    return [=](TraceVisitor& to) { to.scale(v); };
                  }),
      ONYX_DECODE("perspective",
                  {
                    const float f = a.f32(), as = a.f32(), n = a.f32(), fa = a.f32();
                    a.done();
                    return [=](TraceVisitor& to) { to.perspective(f, as, n, fa); };
                  }),
      ONYX_DECODE("ortho",
                  {
                    float v[6];
                    for (float& x : v) x = a.f32();
                    a.done();
                    return [=](TraceVisitor& to) { to.ortho(v[0], v[1], v[2], v[3], v[4], v[5]); };
                  }),
      ONYX_DECODE("look_at",
                  {
                    const auto e = a.v3(), c = a.v3(), u = a.v3();
                    a.done();
                    return [=](TraceVisitor& to) { to.look_at(e, c, u); };
                  }),
      ONYX_DECODE("viewport",
                  {
                    const int x = a.i32(), y = a.i32(), w = a.i32(), h = a.i32();
                    a.done();
                    return [=](TraceVisitor& to) { to.viewport(x, y, w, h); };
                  }),
      ONYX_DECODE("depth_range",
                  {
                    const double n = a.f64(), f = a.f64();
                    a.done();
                    return [=](TraceVisitor& to) { to.depth_range(n, f); };
                  }),
      ONYX_DECODE("scissor",
                  {
                    const int x = a.i32(), y = a.i32(), w = a.i32(), h = a.i32();
                    a.done();
                    return [=](TraceVisitor& to) { to.scissor(x, y, w, h); };
                  }),
      ONYX_DECODE("scissor_enable",
                  {
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.scissor_enable(on); };
                  }),
      ONYX_DECODE("cull_face",
                  {
                    const auto m = a.enumeration<CullMode>("cull mode");
                    a.done();
                    return [=](TraceVisitor& to) { to.cull_face(m); };
                  }),
      ONYX_DECODE("front_face_ccw",
                  {
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.front_face_ccw(on); };
                  }),
      ONYX_DECODE("clip_plane",
                  {
                    const int i = a.i32();
                    const auto p = a.v4();
                    a.done();
                    return [=](TraceVisitor& to) { to.clip_plane(i, p); };
                  }),
      ONYX_DECODE("fog_plane",
                  {
                    const bool on = a.boolean();
                    const auto p = a.v4();
                    a.done();
                    return [=](TraceVisitor& to) { to.fog_plane(on, p); };
                  }),
      ONYX_DECODE("clip_plane_enable",
                  {
                    const int i = a.i32();
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.clip_plane_enable(i, on); };
                  }),
      ONYX_DECODE("image_transform",
                  {
                    glm::dmat3 h;
                    for (int c = 0; c < 3; ++c)
                      for (int row = 0; row < 3; ++row) h[c][row] = a.f64();
                    a.done();
                    return [=](TraceVisitor& to) { to.image_transform(h); };
                  }),
      ONYX_DECODE("color",
                  {
                    const auto c = a.v4();
                    a.done();
                    return [=](TraceVisitor& to) { to.color(c); };
                  }),
      ONYX_DECODE("normal",
                  {
                    const auto n = a.v3();
                    a.done();
                    return [=](TraceVisitor& to) { to.normal(n); };
                  }),
      ONYX_DECODE("lighting_enable",
                  {
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.lighting_enable(on); };
                  }),
      ONYX_DECODE("light_enable",
                  {
                    const int i = a.i32();
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.light_enable(i, on); };
                  }),
      ONYX_DECODE("light_position",
                  {
                    const int i = a.i32();
                    const auto p = a.v4();
                    a.done();
                    return [=](TraceVisitor& to) { to.light_position(i, p); };
                  }),
      ONYX_DECODE("light_color",
                  {
                    const int i = a.i32();
                    const auto am = a.v4(), di = a.v4(), sp = a.v4();
                    a.done();
                    return [=](TraceVisitor& to) { to.light_color(i, am, di, sp); };
                  }),
      ONYX_DECODE("light_spot",
                  {
                    const int i = a.i32();
                    const auto d = a.v3();
                    const float e = a.f32(), cut = a.f32();
                    a.done();
                    return [=](TraceVisitor& to) { to.light_spot(i, d, e, cut); };
                  }),
      ONYX_DECODE("light_attenuation",
                  {
                    const int i = a.i32();
                    const float k0 = a.f32(), k1 = a.f32(), k2 = a.f32();
                    a.done();
                    return [=](TraceVisitor& to) { to.light_attenuation(i, k0, k1, k2); };
                  }),
      ONYX_DECODE("material",
                  {
                    const auto f = a.enumeration<MaterialFace>("material face");
                    Material m;
                    m.emission = a.v4();
                    m.ambient = a.v4();
                    m.diffuse = a.v4();
                    m.specular = a.v4();
                    m.shininess = a.f32();
                    if (a.remaining() > 0) m.roughness = a.f32();  // absent in older traces
                    a.done();
                    return [=](TraceVisitor& to) { to.material(f, m); };
                  }),
      ONYX_DECODE("light_model_ambient",
                  {
                    const auto c = a.v4();
                    a.done();
                    return [=](TraceVisitor& to) { to.light_model_ambient(c); };
                  }),
      ONYX_DECODE("light_model_local_viewer",
                  {
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.light_model_local_viewer(on); };
                  }),
      ONYX_DECODE("light_model_two_sided",
                  {
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.light_model_two_sided(on); };
                  }),
      ONYX_DECODE("specular_model",
                  {
                    const auto m = a.enumeration<SpecularModel>("specular model");
                    a.done();
                    return [=](TraceVisitor& to) { to.specular_model(m); };
                  }),
      ONYX_DECODE("texture_image",
                  {
                    Texture tx;
                    tx.width = a.i32();
                    tx.height = a.i32();
                    if (tx.width <= 0 || tx.height <= 0 || tx.width > kMaxTextureSize || tx.height > kMaxTextureSize)
                      a.fail("texture size " + std::to_string(tx.width) + "x" + std::to_string(tx.height) +
                             " is out of range [1, " + std::to_string(kMaxTextureSize) + "]");
                    const size_t n = static_cast<size_t>(tx.width) * static_cast<size_t>(tx.height);
                    if (n > a.remaining())
                      a.fail("declares " + std::to_string(n) + " texels but the line holds only " +
                             std::to_string(a.remaining()));
                    a.check_arrays(n * sizeof(uint32_t), std::to_string(n) + " texels");
                    tx.texels.reserve(n);
                    for (size_t i = 0; i < n; ++i) tx.texels.push_back(a.u32());
                    a.done();
                    return [tx = std::move(tx)](TraceVisitor& to) { to.texture_image(tx); };
                  }),
      ONYX_DECODE("texture_enable",
                  {
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.texture_enable(on); };
                  }),
      ONYX_DECODE("texture_filter",
                  {
                    const auto f = a.enumeration<TexFilter>("filter");
                    a.done();
                    return [=](TraceVisitor& to) { to.texture_filter(f); };
                  }),
      ONYX_DECODE("texture_wrap",
                  {
                    const auto ws = a.enumeration<TexWrap>("wrap mode");
                    const auto wt = a.enumeration<TexWrap>("wrap mode");
                    a.done();
                    return [=](TraceVisitor& to) { to.texture_wrap(ws, wt); };
                  }),
      ONYX_DECODE("texture_env",
                  {
                    const auto e = a.enumeration<TexEnv>("texture environment");
                    const auto c = a.v4();
                    a.done();
                    return [=](TraceVisitor& to) { to.texture_env(e, c); };
                  }),
      ONYX_DECODE("texgen",
                  {
                    const int i = a.i32();
                    const auto m = a.enumeration<TexGenMode>("texgen mode");
                    const auto pl = a.v4();
                    a.done();
                    return [=](TraceVisitor& to) { to.texgen(i, m, pl); };
                  }),
      ONYX_DECODE("fog_enable",
                  {
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.fog_enable(on); };
                  }),
      ONYX_DECODE("fog_mode",
                  {
                    const auto m = a.enumeration<FogMode>("fog mode");
                    a.done();
                    return [=](TraceVisitor& to) { to.fog_mode(m); };
                  }),
      ONYX_DECODE("fog_range",
                  {
                    const float s0 = a.f32(), s1 = a.f32();
                    a.done();
                    return [=](TraceVisitor& to) { to.fog_range(s0, s1); };
                  }),
      ONYX_DECODE("fog_density",
                  {
                    const float d = a.f32();
                    a.done();
                    return [=](TraceVisitor& to) { to.fog_density(d); };
                  }),
      ONYX_DECODE("fog_color",
                  {
                    const auto c = a.v4();
                    a.done();
                    return [=](TraceVisitor& to) { to.fog_color(c); };
                  }),
      ONYX_DECODE("color_material",
                  {
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.color_material(on); };
                  }),
      ONYX_DECODE("per_pixel_lighting",
                  {
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.per_pixel_lighting(on); };
                  }),
      ONYX_DECODE("depth_function",
                  {
                    const int b = a.i32();
                    const auto f = cmp(a);
                    a.done();
                    return [=](TraceVisitor& to) { to.depth_function(b, f); };
                  }),
      ONYX_DECODE("depth_write",
                  {
                    const int b = a.i32();
                    a.done();
                    return [=](TraceVisitor& to) { to.depth_write(b); };
                  }),
      ONYX_DECODE("depth_clear",
                  {
                    const int b = a.i32();
                    const double v = a.f64();
                    a.done();
                    return [=](TraceVisitor& to) { to.depth_clear(b, v); };
                  }),
      ONYX_DECODE("copy_depth",
                  {
                    const int s = a.i32(), d = a.i32();
                    a.done();
                    return [=](TraceVisitor& to) { to.copy_depth(s, d); };
                  }),
      ONYX_DECODE("copy_color_to_depth",
                  {
                    const int c = a.i32(), ch = a.i32(), d = a.i32();
                    a.done();
                    return [=](TraceVisitor& to) { to.copy_color_to_depth(c, ch, d); };
                  }),
      ONYX_DECODE("fragment_depth_color",
                  {
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.fragment_depth_color(on); };
                  }),
      ONYX_DECODE("draw_pixels",
                  {
                    ColorImage img;
                    img.width = a.i32();
                    img.height = a.i32();
                    img.format = a.enumeration<ColorFormat>("colour format");
                    if (img.width <= 0 || img.height <= 0 || img.width > HardwareConfig::kMaxDimension ||
                        img.height > HardwareConfig::kMaxDimension)
                      a.fail("image size " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                             " is out of range [1, " + std::to_string(HardwareConfig::kMaxDimension) + "]");
                    const size_t n = static_cast<size_t>(img.width) * static_cast<size_t>(img.height) *
                                     (img.format == ColorFormat::RGBA8 ? 1 : 4);
                    if (n > a.remaining())
                      a.fail("declares " + std::to_string(n) + " values but the line holds only " +
                             std::to_string(a.remaining()));
                    a.check_arrays(n * 4, std::to_string(n) + " values");  // 4 bytes per packed pixel or float
                    if (img.format == ColorFormat::RGBA8) {
                      img.rgba8.reserve(n * 4);
                      for (size_t i = 0; i < n; ++i) {
                        const uint32_t p = a.u32();
                        for (int ch = 0; ch < 4; ++ch) img.rgba8.push_back(static_cast<uint8_t>(p >> (8 * ch)));
                      }
                    } else {
                      img.rgba32f.reserve(n);
                      for (size_t i = 0; i < n; ++i) img.rgba32f.push_back(a.f32());
                    }
                    a.done();
                    return [img = std::move(img)](TraceVisitor& to) { to.draw_pixels(img); };
                  }),
      ONYX_DECODE("stencil",
                  {
                    const auto c = cmp(a);
                    const uint32_t cv = a.u32();
                    const auto p = a.enumeration<ThesisStencilPass>("stencil pass function");
                    const uint32_t pv = a.u32();
                    a.done();
                    return [=](TraceVisitor& to) { to.stencil(c, cv, p, pv); };
                  }),
      ONYX_DECODE("stencil_enable",
                  {
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.stencil_enable(on); };
                  }),
      ONYX_DECODE("stencil_func",
                  {
                    const auto f = cmp(a);
                    const uint32_t ref = a.u32(), m = a.u32();
                    a.done();
                    return [=](TraceVisitor& to) { to.stencil_func(f, ref, m); };
                  }),
      ONYX_DECODE("stencil_op",
                  {
                    const auto s = sop(a), z = sop(a), p = sop(a);
                    a.done();
                    return [=](TraceVisitor& to) { to.stencil_op(s, z, p); };
                  }),
      ONYX_DECODE("stencil_write_mask",
                  {
                    const uint32_t m = a.u32();
                    a.done();
                    return [=](TraceVisitor& to) { to.stencil_write_mask(m); };
                  }),
      ONYX_DECODE("stencil_func_face",
                  {
                    const auto face = a.enumeration<Face>("face");
                    const auto f = cmp(a);
                    const uint32_t ref = a.u32(), m = a.u32();
                    a.done();
                    return [=](TraceVisitor& to) { to.stencil_func_face(face, f, ref, m); };
                  }),
      ONYX_DECODE("stencil_op_face",
                  {
                    const auto face = a.enumeration<Face>("face");
                    const auto s = sop(a), z = sop(a), p = sop(a);
                    a.done();
                    return [=](TraceVisitor& to) { to.stencil_op_face(face, s, z, p); };
                  }),
      ONYX_DECODE("two_sided_stencil",
                  {
                    const bool on = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.two_sided_stencil(on); };
                  }),
      ONYX_DECODE("apply_stencil",
                  {
                    a.done();
                    return [=](TraceVisitor& to) { to.apply_stencil(); };
                  }),
      ONYX_DECODE("color_write_mask",
                  {
                    const uint32_t m = a.u32();
                    a.done();
                    return [=](TraceVisitor& to) { to.color_write_mask(m); };
                  }),
      ONYX_DECODE("color_mask",
                  {
                    const bool cr = a.boolean(), cg = a.boolean(), cb = a.boolean(), ca = a.boolean();
                    a.done();
                    return [=](TraceVisitor& to) { to.color_mask(cr, cg, cb, ca); };
                  }),
      ONYX_DECODE("blend_function",
                  {
                    const auto s = bf(a), d = bf(a);
                    a.done();
                    return [=](TraceVisitor& to) { to.blend_function(s, d); };
                  }),
      ONYX_DECODE("color_blend_function",
                  {
                    const auto s = bf(a), d = bf(a);
                    a.done();
                    return [=](TraceVisitor& to) { to.color_blend_function(s, d); };
                  }),
      ONYX_DECODE("alpha_blend_function",
                  {
                    const auto s = bf(a), d = bf(a);
                    a.done();
                    return [=](TraceVisitor& to) { to.alpha_blend_function(s, d); };
                  }),
      ONYX_DECODE("blend_equation",
                  {
                    const auto c = beq(a), al = beq(a);
                    a.done();
                    return [=](TraceVisitor& to) { to.blend_equation(c, al); };
                  }),
      ONYX_DECODE("blend_color",
                  {
                    const auto c = a.v4();
                    a.done();
                    return [=](TraceVisitor& to) { to.blend_color(c); };
                  }),
      ONYX_DECODE("draw_buffer",
                  {
                    const int i = a.i32();
                    a.done();
                    return [=](TraceVisitor& to) { to.draw_buffer(i); };
                  }),
      ONYX_DECODE("read_buffer",
                  {
                    const int i = a.i32();
                    a.done();
                    return [=](TraceVisitor& to) { to.read_buffer(i); };
                  }),
      ONYX_DECODE("clear_color",
                  {
                    const auto c = a.v4();
                    a.done();
                    return [=](TraceVisitor& to) { to.clear_color(c); };
                  }),
      ONYX_DECODE("clear_depth",
                  {
                    const double v = a.f64();
                    a.done();
                    return [=](TraceVisitor& to) { to.clear_depth(v); };
                  }),
      ONYX_DECODE("clear_stencil",
                  {
                    const uint32_t v = a.u32();
                    a.done();
                    return [=](TraceVisitor& to) { to.clear_stencil(v); };
                  }),
      ONYX_DECODE("clear_accum",
                  {
                    const auto c = a.v4();
                    a.done();
                    return [=](TraceVisitor& to) { to.clear_accum(c); };
                  }),
      ONYX_DECODE("clear",
                  {
                    const uint32_t b = a.u32();
                    a.done();
                    return [=](TraceVisitor& to) { to.clear(b); };
                  }),
      ONYX_DECODE("accumulate",
                  {
                    const auto op = a.enumeration<AccumOp>("accumulation operation");
                    const float v = a.f32();
                    a.done();
                    return [=](TraceVisitor& to) { to.accumulate(op, v); };
                  }),
      ONYX_DECODE("draw_triangles",
                  {
                    Geometry g = read_geometry(a);
                    a.done();
                    return [g = std::move(g)](TraceVisitor& to) { to.draw_triangles(g.input(), g.indices); };
                  }),
      ONYX_DECODE("draw_lines",
                  {
                    Geometry g = read_geometry(a);
                    a.done();
                    return [g = std::move(g)](TraceVisitor& to) { to.draw_lines(g.input(), g.indices); };
                  }),
      ONYX_DECODE("begin_fragment_capture",
                  {
                    a.done();
                    return [=](TraceVisitor& to) { to.begin_fragment_capture(); };
                  }),
      ONYX_DECODE("end_fragment_capture",
                  {
                    a.done();
                    return [=](TraceVisitor& to) { to.end_fragment_capture(); };
                  }),
      ONYX_DECODE("begin_query",
                  {
                    a.done();
                    return [=](TraceVisitor& to) { to.begin_query(); };
                  }),
      ONYX_DECODE("end_query",
                  {
                    a.done();
                    return [=](TraceVisitor& to) { to.end_query(); };
                  }),
      ONYX_DECODE("query_result",
                  {
                    const int id = a.i32();
                    const uint64_t recorded = a.u64();
                    a.done();
                    return [=](TraceVisitor& to) { to.query_result(id, recorded); };
                  }),
      ONYX_DECODE("begin_pass",
                  {
                    const auto k = a.enumeration<PassKind>("pass kind");
                    const std::string label = a.str();
                    a.done();
                    return [=](TraceVisitor& to) { to.begin_pass(k, label); };
                  }),
      ONYX_DECODE("end_pass",
                  {
                    a.done();
                    return [=](TraceVisitor& to) { to.end_pass(); };
                  }),
      ONYX_DECODE("finish",
                  {
                    a.done();
                    return [=](TraceVisitor& to) { to.finish(); };
                  }),
      ONYX_DECODE("reset_stats",
                  {
                    a.done();
                    return [=](TraceVisitor& to) { to.reset_stats(); };
                  }),
      ONYX_DECODE("read_color",
                  {
                    const int i = a.i32();
                    a.done();
                    return [=](TraceVisitor& to) { to.read_color(i); };
                  }),
      ONYX_DECODE("read_depth",
                  {
                    const int i = a.i32();
                    a.done();
                    return [=](TraceVisitor& to) { to.read_depth(i); };
                  }),
      ONYX_DECODE("read_stencil",
                  {
                    a.done();
                    return [=](TraceVisitor& to) { to.read_stencil(); };
                  }),
      ONYX_DECODE("read_accum",
                  {
                    a.done();
                    return [=](TraceVisitor& to) { to.read_accum(); };
                  }),
  };
  return t;
}

// Where a trace's text comes from, for the reader's limits: a regular file's size is known and
// it is read a line at a time, so its lines are what is held; a pipe or a device may not end
// (`onyx replay /dev/zero`), so it is read up to the budget in all.
struct TraceSource {
  MemoryBudget budget;
  bool regular = true;
};

TraceSource trace_source(const std::string& path, const MemoryBudget& budget) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  return {budget, ec || st.type() == std::filesystem::file_type::regular};
}

// The trace's text, a line at a time: the header, then each call decoded.
class TraceReader {
 public:
  TraceReader(std::istream& in, const std::string& name, const TraceSource& source)
      : in_(in), name_(name), source_(source) {
    reserve(0);
    // Header: magic and version, then the hardware configuration.
    if (!read_line(kMaxTraceHeaderLineBytes, "the header line")) throw Error(name_ + ": empty file, not an onyx trace");
    {
      const auto w = split_trace_line(line_, where());
      if (w.size() != 2 || w[0] != kTraceMagic)
        throw Error(where() + ": not an onyx trace (the first line must be '" + std::string(kTraceMagic) + " " +
                    std::to_string(kTraceVersion) + "')");
      if (w[1] != std::to_string(kTraceVersion))
        throw Error(where() + ": trace version " + excerpt(w[1]) + " is not supported (this onyx reads version " +
                    std::to_string(kTraceVersion) + ")");
    }
    if (!read_line(kMaxTraceHeaderLineBytes, "the header line"))
      throw Error(name_ + ": the trace ends before its 'hw' line (truncated?)");
    const auto w = split_trace_line(line_, where());
    if (w.empty() || w[0] != "hw") throw Error(where() + ": expected the 'hw' line");
    // Every key once: the recording writes them all, so a key twice or one missing is a damaged
    // header, not a configuration to guess.
    std::vector<std::string> seen;
    for (size_t i = 1; i < w.size(); ++i) {
      const auto eq = w[i].find('=');
      if (eq == std::string::npos) throw Error(where() + ": hw: expected key=value, got '" + excerpt(w[i]) + "'");
      const std::string key = w[i].substr(0, eq);
      try {
        hardware_.set(key, w[i].substr(eq + 1));
      } catch (const Error& e) {
        throw Error(where() + ": hw: " + e.what());
      }
      if (std::find(seen.begin(), seen.end(), key) != seen.end())
        throw Error(where() + ": hw: the key '" + key + "' is given twice");
      seen.push_back(key);
    }
    std::string missing;
    for (const std::string& k : HardwareConfig::keys())
      if (std::find(seen.begin(), seen.end(), k) == seen.end()) missing += (missing.empty() ? "" : ", ") + k;
    if (!missing.empty())
      throw Error(where() + ": hw: the keys " + missing + " are missing (a trace's hw line has every key)");
    try {
      hardware_.validate();
    } catch (const Error& e) {
      throw Error(where() + ": hw: " + e.what());
    }
  }

  const HardwareConfig& hardware() const { return hardware_; }

  // `bytes` of the budget taken by the caller (the framebuffer, the outputs): each line and its
  // arrays get what is left.
  void reserve(uint64_t bytes) {
    const MemoryBudget& b = source_.budget;
    line_budget_.left = b.left_after(bytes);
    line_budget_.name = b.name;
    line_budget_.text = bytes == 0 ? b.name + " is " + format_bytes(b.max_bytes)
                                   : b.describe() + " leaves " + format_bytes(line_budget_.left) +
                                         " beside the framebuffer (" + format_bytes(bytes) + ")";
    line_budget_.line_text = bytes == 0 ? b.describe()
                                        : "what " + b.describe() + " leaves beside the framebuffer (" +
                                              format_bytes(bytes) + "): " + format_bytes(line_budget_.left);
  }

  // The next call, or false after the 'end' line (and only blank lines after it). Throws on a
  // malformed line, on text after 'end', and when the text ends without 'end' (truncated).
  bool next(TraceCall& call) {
    while (read_line(kMaxTraceLineBytes, "a trace line")) {
      Args args(line_, where(), line_budget_);
      if (args.empty() || args.call()[0] == '#') continue;
      if (args.call() == "end") {
        if (args.remaining() != 0) throw Error(where() + ": end: too many arguments");
        while (read_line(kMaxTraceLineBytes, "a trace line"))
          if (line_.find_first_not_of(" \t\r") != std::string::npos)
            throw Error(where() + ": text after the 'end' line");
        return false;
      }
      const auto& table = decoders();
      const auto it = table.find(args.call());
      if (it == table.end()) args.fail("unknown call");
      call.line = lineno_;
      call.name = args.call();
      call.apply = it->second(args);
      return true;
    }
    throw Error(name_ + ":" + std::to_string(lineno_) + ": the trace ends without its 'end' line (truncated?)");
  }

 private:
  std::string where() const { return name_ + ":" + std::to_string(lineno_); }

  // The next line into line_ (without its newline), or false at the end of the text. A line is
  // refused once it is longer than `limit` or than what the budget leaves (it is never read
  // further into memory), and a pipe or device once it has given the whole budget.
  bool read_line(size_t limit, const char* what) {
    ++lineno_;
    line_.clear();
    const bool budget_first = line_budget_.left < limit;
    const uint64_t max_line = budget_first ? line_budget_.left : limit;
    bool any = false;
    for (;;) {
      in_.getline(chunk_.data(), static_cast<std::streamsize>(chunk_.size()));
      const size_t got = static_cast<size_t>(in_.gcount());
      if (in_.bad()) throw Error(where() + ": the trace cannot be read");
      const bool newline = !in_.fail() && !in_.eof();  // getline stopped at (and took) the newline
      const size_t text = newline ? got - 1 : got;
      read_ += got;
      if (!source_.regular && source_.budget.limited() && read_ > source_.budget.max_bytes)
        throw Error(where() + ": the trace is longer than " + source_.budget.describe() +
                    " (it is not a regular file: a pipe or a device is read up to that budget in all)");
      line_.append(chunk_.data(), text);
      any = any || got > 0;
      if (line_.size() > max_line) {
        if (budget_first)
          throw Error(where() + ": the line is longer than " + line_budget_.line_text + "; raise " + line_budget_.name);
        throw Error(where() + ": the line is longer than " + format_bytes(limit) + ", the most " + what + " may have");
      }
      if (newline) return true;
      if (in_.eof()) {  // the last line without a newline, or the end of the text
        if (!any) --lineno_;
        return any;
      }
      in_.clear();  // the chunk was full: the line goes on
    }
  }

  std::istream& in_;
  const std::string& name_;
  TraceSource source_;
  LineBudget line_budget_;
  std::string line_;
  std::vector<char> chunk_ = std::vector<char>(size_t{1} << 16);
  uint64_t read_ = 0;
  size_t lineno_ = 0;
  HardwareConfig hardware_;
};

// replay's executor: every call on the Context, the passes followed for on_pass_end, the query
// results compared with the recorded ones.
class ContextExecutor final : public TraceVisitor {
 public:
  ContextExecutor(Context& ctx, const ReplayOptions& opt, std::vector<std::string>& warnings)
      : ctx_(ctx), opt_(opt), warnings_(warnings) {}

  // The end of the calls: a pass left open means the trace was cut inside it.
  void check_closed(const std::string& trace_name) const {
    if (!open_.empty()) throw Error(trace_name + ": the trace ends inside pass '" + open_.back().second + "'");
  }

  void require(const Requirements& r, const std::string& technique) override { ctx_.require(r, technique); }
  void matrix_mode(MatrixMode m) override { ctx_.matrix_mode(m); }
  void push_matrix() override { ctx_.push_matrix(); }
  void pop_matrix() override { ctx_.pop_matrix(); }
  void load_identity() override { ctx_.load_identity(); }
  void load_matrix(const glm::mat4& m) override { ctx_.load_matrix(m); }
  void mult_matrix(const glm::mat4& m) override { ctx_.mult_matrix(m); }
  void translate(const glm::vec3& t) override { ctx_.translate(t); }
  void rotate(float degrees, const glm::vec3& axis) override { ctx_.rotate(degrees, axis); }
  void scale(const glm::vec3& s) override { ctx_.scale(s); }
  void perspective(float fovy, float aspect, float zn, float zf) override { ctx_.perspective(fovy, aspect, zn, zf); }
  void ortho(float l, float r, float b, float t, float zn, float zf) override { ctx_.ortho(l, r, b, t, zn, zf); }
  void look_at(const glm::vec3& e, const glm::vec3& c, const glm::vec3& u) override { ctx_.look_at(e, c, u); }
  void viewport(int x, int y, int w, int h) override { ctx_.viewport(x, y, w, h); }
  void depth_range(double zn, double zf) override { ctx_.depth_range(zn, zf); }
  void scissor(int x, int y, int w, int h) override { ctx_.scissor(x, y, w, h); }
  void scissor_enable(bool on) override { ctx_.scissor_enable(on); }
  void cull_face(CullMode m) override { ctx_.cull_face(m); }
  void front_face_ccw(bool ccw) override { ctx_.front_face_ccw(ccw); }
  void clip_plane(int i, const glm::vec4& p) override { ctx_.clip_plane(i, p); }
  void clip_plane_enable(int i, bool on) override { ctx_.clip_plane_enable(i, on); }
  void image_transform(const glm::dmat3& h) override { ctx_.image_transform(h); }
  void color(const glm::vec4& c) override { ctx_.color(c); }
  void normal(const glm::vec3& n) override { ctx_.normal(n); }
  void lighting_enable(bool on) override { ctx_.lighting_enable(on); }
  void light_enable(int i, bool on) override { ctx_.light_enable(i, on); }
  void light_position(int i, const glm::vec4& p) override { ctx_.light_position(i, p); }
  void light_color(int i, const glm::vec4& a, const glm::vec4& d, const glm::vec4& s) override {
    ctx_.light_color(i, a, d, s);
  }
  void light_spot(int i, const glm::vec3& d, float e, float cut) override { ctx_.light_spot(i, d, e, cut); }
  void light_attenuation(int i, float k0, float k1, float k2) override { ctx_.light_attenuation(i, k0, k1, k2); }
  void material(MaterialFace f, const Material& m) override { ctx_.material(f, m); }
  void light_model_ambient(const glm::vec4& c) override { ctx_.light_model_ambient(c); }
  void light_model_local_viewer(bool on) override { ctx_.light_model_local_viewer(on); }
  void light_model_two_sided(bool on) override { ctx_.light_model_two_sided(on); }
  void specular_model(SpecularModel m) override { ctx_.specular_model(m); }
  void color_material(bool on) override { ctx_.color_material(on); }
  void per_pixel_lighting(bool on) override { ctx_.per_pixel_lighting(on); }
  void texture_image(const Texture& t) override { ctx_.texture_image(t); }
  void texture_enable(bool on) override { ctx_.texture_enable(on); }
  void texture_filter(TexFilter f) override { ctx_.texture_filter(f); }
  void texture_wrap(TexWrap s, TexWrap t) override { ctx_.texture_wrap(s, t); }
  void texture_env(TexEnv e, const glm::vec4& c) override { ctx_.texture_env(e, c); }
  void texgen(int i, TexGenMode m, const glm::vec4& p) override { ctx_.texgen(i, m, p); }
  void fog_enable(bool on) override { ctx_.fog_enable(on); }
  void fog_mode(FogMode m) override { ctx_.fog_mode(m); }
  void fog_range(float s, float e) override { ctx_.fog_range(s, e); }
  void fog_density(float d) override { ctx_.fog_density(d); }
  void fog_color(const glm::vec4& c) override { ctx_.fog_color(c); }
  void fog_plane(bool on, const glm::vec4& p) override { ctx_.fog_plane(on, p); }
  void depth_function(int b, CompareFunc f) override { ctx_.depth_function(b, f); }
  void depth_write(int b) override { ctx_.depth_write(b); }
  void depth_clear(int b, double v) override { ctx_.depth_clear(b, v); }
  void copy_depth(int s, int d) override { ctx_.copy_depth(s, d); }
  void copy_color_to_depth(int c, int ch, int d) override { ctx_.copy_color_to_depth(c, ch, d); }
  void stencil(CompareFunc c, uint32_t cv, ThesisStencilPass p, uint32_t pv) override { ctx_.stencil(c, cv, p, pv); }
  void stencil_enable(bool on) override { ctx_.stencil_enable(on); }
  void stencil_func(CompareFunc f, uint32_t ref, uint32_t m) override { ctx_.stencil_func(f, ref, m); }
  void stencil_op(StencilOp s, StencilOp z, StencilOp p) override { ctx_.stencil_op(s, z, p); }
  void stencil_write_mask(uint32_t m) override { ctx_.stencil_write_mask(m); }
  void stencil_func_face(Face face, CompareFunc f, uint32_t ref, uint32_t m) override {
    ctx_.stencil_func_face(face, f, ref, m);
  }
  void stencil_op_face(Face face, StencilOp s, StencilOp z, StencilOp p) override {
    ctx_.stencil_op_face(face, s, z, p);
  }
  void two_sided_stencil(bool on) override { ctx_.two_sided_stencil(on); }
  void apply_stencil() override { ctx_.apply_stencil(); }
  void color_write_mask(uint32_t m) override { ctx_.color_write_mask(m); }
  void color_mask(bool r, bool g, bool b, bool a) override { ctx_.color_mask(r, g, b, a); }
  void blend_function(BlendFactor s, BlendFactor d) override { ctx_.blend_function(s, d); }
  void color_blend_function(BlendFactor s, BlendFactor d) override { ctx_.color_blend_function(s, d); }
  void alpha_blend_function(BlendFactor s, BlendFactor d) override { ctx_.alpha_blend_function(s, d); }
  void blend_equation(BlendEquation c, BlendEquation a) override { ctx_.blend_equation(c, a); }
  void blend_color(const glm::vec4& c) override { ctx_.blend_color(c); }
  void draw_buffer(int i) override { ctx_.draw_buffer(i); }
  void read_buffer(int i) override { ctx_.read_buffer(i); }
  void fragment_depth_color(bool on) override { ctx_.fragment_depth_color(on); }
  void draw_pixels(const ColorImage& img) override { ctx_.draw_pixels(img); }
  void clear_color(const glm::vec4& c) override { ctx_.clear_color(c); }
  void clear_depth(double v) override { ctx_.clear_depth(v); }
  void clear_stencil(uint32_t v) override { ctx_.clear_stencil(v); }
  void clear_accum(const glm::vec4& c) override { ctx_.clear_accum(c); }
  void clear(uint32_t bits) override { ctx_.clear(bits); }
  void accumulate(AccumOp op, float v) override { ctx_.accumulate(op, v); }
  void draw_triangles(const VertexInput& v, std::span<const uint32_t> i) override { ctx_.draw_triangles(v, i); }
  void draw_lines(const VertexInput& v, std::span<const uint32_t> i) override { ctx_.draw_lines(v, i); }
  void begin_fragment_capture() override { ctx_.begin_fragment_capture(); }
  // The records are discarded; the capture's cost and its sync point are what replay reproduces.
  void end_fragment_capture() override { ctx_.end_fragment_capture(); }
  void begin_query() override { ctx_.begin_query(); }
  void end_query() override { ctx_.end_query(); }
  void query_result(int id, uint64_t recorded) override {
    const uint64_t got = ctx_.query_result(id);
    if (got != recorded)
      warnings_.push_back("query " + std::to_string(id) + " returned " + std::to_string(got) + ", the recording saw " +
                          std::to_string(recorded));
  }
  void begin_pass(PassKind k, const std::string& label) override {
    ctx_.begin_pass(k, label);
    open_.emplace_back(k, label);
  }
  void end_pass() override {
    ctx_.end_pass();
    const auto [k, label] = open_.back();
    open_.pop_back();
    if (opt_.on_pass_end) opt_.on_pass_end(ctx_, passes_ended_, k, label);
    ++passes_ended_;
  }
  void finish() override { ctx_.finish(); }
  void reset_stats() override { ctx_.reset_stats(); }
  void read_color(int i) override { ctx_.read_color(i); }
  void read_depth(int i) override { ctx_.read_depth(i); }
  void read_stencil() override { ctx_.read_stencil(); }
  void read_accum() override { ctx_.read_accum(); }

 private:
  Context& ctx_;
  const ReplayOptions& opt_;
  std::vector<std::string>& warnings_;
  int passes_ended_ = 0;
  std::vector<std::pair<PassKind, std::string>> open_;
};

}  // namespace

void apply_trace_call(const std::string& trace_name, const TraceCall& call, TraceVisitor& visitor) {
  try {
    call.apply(visitor);
  } catch (const Error& e) {
    const std::string msg = e.what();
    // Errors that already carry the line pass as they are; Context errors mostly start with
    // the call's name.
    if (msg.rfind(trace_name + ":", 0) == 0) throw;
    const std::string where = trace_name + ":" + std::to_string(call.line);
    if (msg.rfind(call.name + ":", 0) == 0) throw Error(where + ": " + msg);
    throw Error(where + ": " + call.name + ": " + msg);
  }
}

DecodedTrace decode_trace(std::istream& in, const std::string& name, const MemoryBudget& budget) {
  DecodedTrace t;
  t.name = name;
  TraceReader reader(in, t.name, TraceSource{budget, true});
  t.hardware = reader.hardware();
  for (TraceCall call; reader.next(call);) t.calls.push_back(std::move(call));
  return t;
}

DecodedTrace decode_trace_file(const std::string& path, const MemoryBudget& budget) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read trace '" + path + "'");
  DecodedTrace t;
  t.name = path;
  TraceReader reader(in, t.name, trace_source(path, budget));
  t.hardware = reader.hardware();
  for (TraceCall call; reader.next(call);) t.calls.push_back(std::move(call));
  return t;
}

namespace {

ReplayResult replay_from(std::istream& in, const std::string& name, const ReplayOptions& opt,
                         const TraceSource& source) {
  ReplayResult result;
  TraceReader reader(in, name, source);
  result.recorded = reader.hardware();
  result.used = result.recorded;
  for (const auto& [k, v] : opt.hw_overrides) result.used.set(k, v);
  result.used.validate();
  // The framebuffer (and what else the caller counts) before the Context exists; each line gets
  // the rest of the budget.
  reader.reserve(opt.before_context ? opt.before_context(result.used) : framebuffer_memory(result.used).bytes);
  result.context = std::make_unique<Context>(result.used);
  ContextExecutor exec(*result.context, opt, result.warnings);
  // One line at a time: decoded, then run, so the first error of the trace is the one reported.
  for (TraceCall call; reader.next(call);) {
    apply_trace_call(name, call, exec);
    ++result.lines;
  }
  exec.check_closed(name);
  result.context->finish();
  return result;
}

}  // namespace

ReplayResult replay_trace(std::istream& in, const std::string& name, const ReplayOptions& opt) {
  return replay_from(in, name, opt, TraceSource{opt.budget, true});
}

ReplayResult replay_trace_file(const std::string& path, const ReplayOptions& opt) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read trace '" + path + "'");
  return replay_from(in, path, opt, trace_source(path, opt.budget));
}

std::vector<std::string> replay_calls(const DecodedTrace& trace, Context& ctx, const ReplayOptions& opt) {
  std::vector<std::string> warnings;
  ContextExecutor exec(ctx, opt, warnings);
  for (const TraceCall& call : trace.calls) apply_trace_call(trace.name, call, exec);
  exec.check_closed(trace.name);
  ctx.finish();
  return warnings;
}

}  // namespace onyx
