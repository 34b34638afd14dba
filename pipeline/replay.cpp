#include "pipeline/replay.hpp"

#include <charconv>
#include <fstream>
#include <unordered_map>

#include "framebuffer/error.hpp"
#include "pipeline/trace.hpp"

namespace onyx {
namespace {

// The arguments of one trace line, read left to right; every failure names the line and call.
class Args {
 public:
  Args(const std::vector<std::string>& words, std::string where) : words_(words), where_(std::move(where)) {}

  const std::string& call() const { return words_[0]; }
  [[noreturn]] void fail(const std::string& what) const { throw Error(where_ + ": " + call() + ": " + what); }
  size_t remaining() const { return words_.size() - next_; }

  const std::string& word(const char* expected) {
    if (next_ >= words_.size())
      fail("too few arguments (argument " + std::to_string(next_) + ", " + expected + ", is missing)");
    return words_[next_++];
  }
  template <typename T>
  T integer(const char* what) {
    const std::string& w = word(what);
    T v{};
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (r.ec != std::errc() || r.ptr != w.data() + w.size())
      fail("argument " + std::to_string(next_ - 1) + ": expected " + what + ", got '" + w + "'");
    return v;
  }
  int i32() { return integer<int>("an integer"); }
  uint32_t u32() { return integer<uint32_t>("an unsigned integer"); }
  uint64_t u64() { return integer<uint64_t>("an unsigned integer"); }
  size_t count() { return integer<size_t>("a count"); }
  bool boolean() {
    const int v = integer<int>("0 or 1");
    if (v != 0 && v != 1) fail("argument " + std::to_string(next_ - 1) + ": expected 0 or 1");
    return v == 1;
  }
  template <typename T>
  T real() {
    const std::string& w = word("a number");
    T v{};
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (r.ec != std::errc() || r.ptr != w.data() + w.size())
      fail("argument " + std::to_string(next_ - 1) + ": expected a number, got '" + w + "'");
    return v;
  }
  float f32() { return real<float>(); }
  double f64() { return real<double>(); }
  std::string str() { return word("a string"); }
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
    const std::string& w = word(what);
    const auto v = parse_enum<E>(w);
    if (!v)
      fail("argument " + std::to_string(next_ - 1) + ": unknown " + what + " '" + w + "' (expected one of " +
           enum_name_list<E>() + ")");
    return *v;
  }
  void done() const {
    if (next_ != words_.size())
      fail("too many arguments (" + std::to_string(words_.size() - 1) + " given, " + std::to_string(next_ - 1) +
           " expected)");
  }

 private:
  const std::vector<std::string>& words_;
  std::string where_;
  size_t next_ = 1;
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
  const size_t need = n * (3 + (has_n ? 3 : 0) + (has_c ? 4 : 0) + (has_t ? 4 : 0));
  if (n > a.remaining() || need > a.remaining())
    a.fail("declares " + std::to_string(n) + " vertices but the line holds only " + std::to_string(a.remaining()) +
           " more values");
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
  g.indices.reserve(ni);
  for (size_t i = 0; i < ni; ++i) g.indices.push_back(a.u32());
  return g;
}

struct Replayer {
  Context& ctx;
  const ReplayOptions& opt;
  ReplayResult& result;
  int passes_ended = 0;
  std::vector<std::pair<PassKind, std::string>> open;

  using Handler = void (*)(Replayer&, Args&);
  static const std::unordered_map<std::string, Handler>& table();

  void run(Args& a) {
    const auto& t = table();
    const auto it = t.find(a.call());
    if (it == t.end()) a.fail("unknown call");
    it->second(*this, a);
  }
};

#define ONYX_REPLAY(name, ...)       \
  {                                  \
    name, [](Replayer& r, Args& a) { \
      (void)r;                       \
      __VA_ARGS__;                   \
    }                                \
  }

const std::unordered_map<std::string, Replayer::Handler>& Replayer::table() {
  static const std::unordered_map<std::string, Handler> t{
      ONYX_REPLAY("require",
                  {
                    Requirements q;
                    const std::string technique = a.str();
                    q.depth_buffers = a.i32();
                    q.stencil_bits = a.i32();
                    q.color_buffers = a.i32();
                    q.accumulation = a.boolean();
                    if (a.remaining() > 0) q.float_color = a.boolean();  // absent in older traces
                    a.done();
                    r.ctx.require(q, technique);
                  }),
      ONYX_REPLAY("matrix_mode",
                  {
                    const auto m = a.enumeration<MatrixMode>("matrix mode");
                    a.done();
                    r.ctx.matrix_mode(m);
                  }),
      ONYX_REPLAY("push_matrix",
                  {
                    a.done();
                    r.ctx.push_matrix();
                  }),
      ONYX_REPLAY("pop_matrix",
                  {
                    a.done();
                    r.ctx.pop_matrix();
                  }),
      ONYX_REPLAY("load_identity",
                  {
                    a.done();
                    r.ctx.load_identity();
                  }),
      ONYX_REPLAY("load_matrix",
                  {
                    const auto m = a.m4();
                    a.done();
                    r.ctx.load_matrix(m);
                  }),
      ONYX_REPLAY("mult_matrix",
                  {
                    const auto m = a.m4();
                    a.done();
                    r.ctx.mult_matrix(m);
                  }),
      ONYX_REPLAY("translate",
                  {
                    const auto v = a.v3();
                    a.done();
                    r.ctx.translate(v);
                  }),
      ONYX_REPLAY("rotate",
                  {
                    const float d = a.f32();
                    const auto v = a.v3();
                    a.done();
                    r.ctx.rotate(d, v);
                  }),
      ONYX_REPLAY("scale",
                  {
                    const auto v = a.v3();
                    a.done();
                    r.ctx.scale(v);
                  }),
      ONYX_REPLAY("perspective",
                  {
                    const float f = a.f32(), as = a.f32(), n = a.f32(), fa = a.f32();
                    a.done();
                    r.ctx.perspective(f, as, n, fa);
                  }),
      ONYX_REPLAY("ortho",
                  {
                    float v[6];
                    for (float& x : v) x = a.f32();
                    a.done();
                    r.ctx.ortho(v[0], v[1], v[2], v[3], v[4], v[5]);
                  }),
      ONYX_REPLAY("look_at",
                  {
                    const auto e = a.v3(), c = a.v3(), u = a.v3();
                    a.done();
                    r.ctx.look_at(e, c, u);
                  }),
      ONYX_REPLAY("viewport",
                  {
                    const int x = a.i32(), y = a.i32(), w = a.i32(), h = a.i32();
                    a.done();
                    r.ctx.viewport(x, y, w, h);
                  }),
      ONYX_REPLAY("depth_range",
                  {
                    const double n = a.f64(), f = a.f64();
                    a.done();
                    r.ctx.depth_range(n, f);
                  }),
      ONYX_REPLAY("scissor",
                  {
                    const int x = a.i32(), y = a.i32(), w = a.i32(), h = a.i32();
                    a.done();
                    r.ctx.scissor(x, y, w, h);
                  }),
      ONYX_REPLAY("scissor_enable",
                  {
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.scissor_enable(on);
                  }),
      ONYX_REPLAY("cull_face",
                  {
                    const auto m = a.enumeration<CullMode>("cull mode");
                    a.done();
                    r.ctx.cull_face(m);
                  }),
      ONYX_REPLAY("front_face_ccw",
                  {
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.front_face_ccw(on);
                  }),
      ONYX_REPLAY("clip_plane",
                  {
                    const int i = a.i32();
                    const auto p = a.v4();
                    a.done();
                    r.ctx.clip_plane(i, p);
                  }),
      ONYX_REPLAY("fog_plane",
                  {
                    const bool on = a.boolean();
                    const auto p = a.v4();
                    a.done();
                    r.ctx.fog_plane(on, p);
                  }),
      ONYX_REPLAY("clip_plane_enable",
                  {
                    const int i = a.i32();
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.clip_plane_enable(i, on);
                  }),
      ONYX_REPLAY("image_transform",
                  {
                    glm::dmat3 h;
                    for (int c = 0; c < 3; ++c)
                      for (int row = 0; row < 3; ++row) h[c][row] = a.f64();
                    a.done();
                    r.ctx.image_transform(h);
                  }),
      ONYX_REPLAY("color",
                  {
                    const auto c = a.v4();
                    a.done();
                    r.ctx.color(c);
                  }),
      ONYX_REPLAY("normal",
                  {
                    const auto n = a.v3();
                    a.done();
                    r.ctx.normal(n);
                  }),
      ONYX_REPLAY("lighting_enable",
                  {
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.lighting_enable(on);
                  }),
      ONYX_REPLAY("light_enable",
                  {
                    const int i = a.i32();
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.light_enable(i, on);
                  }),
      ONYX_REPLAY("light_position",
                  {
                    const int i = a.i32();
                    const auto p = a.v4();
                    a.done();
                    r.ctx.light_position(i, p);
                  }),
      ONYX_REPLAY("light_color",
                  {
                    const int i = a.i32();
                    const auto am = a.v4(), di = a.v4(), sp = a.v4();
                    a.done();
                    r.ctx.light_color(i, am, di, sp);
                  }),
      ONYX_REPLAY("light_spot",
                  {
                    const int i = a.i32();
                    const auto d = a.v3();
                    const float e = a.f32(), cut = a.f32();
                    a.done();
                    r.ctx.light_spot(i, d, e, cut);
                  }),
      ONYX_REPLAY("light_attenuation",
                  {
                    const int i = a.i32();
                    const float k0 = a.f32(), k1 = a.f32(), k2 = a.f32();
                    a.done();
                    r.ctx.light_attenuation(i, k0, k1, k2);
                  }),
      ONYX_REPLAY("material",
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
                    r.ctx.material(f, m);
                  }),
      ONYX_REPLAY("light_model_ambient",
                  {
                    const auto c = a.v4();
                    a.done();
                    r.ctx.light_model_ambient(c);
                  }),
      ONYX_REPLAY("light_model_local_viewer",
                  {
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.light_model_local_viewer(on);
                  }),
      ONYX_REPLAY("light_model_two_sided",
                  {
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.light_model_two_sided(on);
                  }),
      ONYX_REPLAY("specular_model",
                  {
                    const auto m = a.enumeration<SpecularModel>("specular model");
                    a.done();
                    r.ctx.specular_model(m);
                  }),
      ONYX_REPLAY("texture_image",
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
                    tx.texels.reserve(n);
                    for (size_t i = 0; i < n; ++i) tx.texels.push_back(a.u32());
                    a.done();
                    r.ctx.texture_image(tx);
                  }),
      ONYX_REPLAY("texture_enable",
                  {
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.texture_enable(on);
                  }),
      ONYX_REPLAY("texture_filter",
                  {
                    const auto f = a.enumeration<TexFilter>("filter");
                    a.done();
                    r.ctx.texture_filter(f);
                  }),
      ONYX_REPLAY("texture_wrap",
                  {
                    const auto ws = a.enumeration<TexWrap>("wrap mode");
                    const auto wt = a.enumeration<TexWrap>("wrap mode");
                    a.done();
                    r.ctx.texture_wrap(ws, wt);
                  }),
      ONYX_REPLAY("texture_env",
                  {
                    const auto e = a.enumeration<TexEnv>("texture environment");
                    const auto c = a.v4();
                    a.done();
                    r.ctx.texture_env(e, c);
                  }),
      ONYX_REPLAY("texgen",
                  {
                    const int i = a.i32();
                    const auto m = a.enumeration<TexGenMode>("texgen mode");
                    const auto pl = a.v4();
                    a.done();
                    r.ctx.texgen(i, m, pl);
                  }),
      ONYX_REPLAY("fog_enable",
                  {
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.fog_enable(on);
                  }),
      ONYX_REPLAY("fog_mode",
                  {
                    const auto m = a.enumeration<FogMode>("fog mode");
                    a.done();
                    r.ctx.fog_mode(m);
                  }),
      ONYX_REPLAY("fog_range",
                  {
                    const float s0 = a.f32(), s1 = a.f32();
                    a.done();
                    r.ctx.fog_range(s0, s1);
                  }),
      ONYX_REPLAY("fog_density",
                  {
                    const float d = a.f32();
                    a.done();
                    r.ctx.fog_density(d);
                  }),
      ONYX_REPLAY("fog_color",
                  {
                    const auto c = a.v4();
                    a.done();
                    r.ctx.fog_color(c);
                  }),
      ONYX_REPLAY("color_material",
                  {
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.color_material(on);
                  }),
      ONYX_REPLAY("per_pixel_lighting",
                  {
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.per_pixel_lighting(on);
                  }),
      ONYX_REPLAY("depth_function",
                  {
                    const int b = a.i32();
                    const auto f = cmp(a);
                    a.done();
                    r.ctx.depth_function(b, f);
                  }),
      ONYX_REPLAY("depth_write",
                  {
                    const int b = a.i32();
                    a.done();
                    r.ctx.depth_write(b);
                  }),
      ONYX_REPLAY("depth_clear",
                  {
                    const int b = a.i32();
                    const double v = a.f64();
                    a.done();
                    r.ctx.depth_clear(b, v);
                  }),
      ONYX_REPLAY("copy_depth",
                  {
                    const int s = a.i32(), d = a.i32();
                    a.done();
                    r.ctx.copy_depth(s, d);
                  }),
      ONYX_REPLAY("copy_color_to_depth",
                  {
                    const int c = a.i32(), ch = a.i32(), d = a.i32();
                    a.done();
                    r.ctx.copy_color_to_depth(c, ch, d);
                  }),
      ONYX_REPLAY("fragment_depth_color",
                  {
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.fragment_depth_color(on);
                  }),
      ONYX_REPLAY("draw_pixels",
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
                    r.ctx.draw_pixels(img);
                  }),
      ONYX_REPLAY("stencil",
                  {
                    const auto c = cmp(a);
                    const uint32_t cv = a.u32();
                    const auto p = a.enumeration<ThesisStencilPass>("stencil pass function");
                    const uint32_t pv = a.u32();
                    a.done();
                    r.ctx.stencil(c, cv, p, pv);
                  }),
      ONYX_REPLAY("stencil_enable",
                  {
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.stencil_enable(on);
                  }),
      ONYX_REPLAY("stencil_func",
                  {
                    const auto f = cmp(a);
                    const uint32_t ref = a.u32(), m = a.u32();
                    a.done();
                    r.ctx.stencil_func(f, ref, m);
                  }),
      ONYX_REPLAY("stencil_op",
                  {
                    const auto s = sop(a), z = sop(a), p = sop(a);
                    a.done();
                    r.ctx.stencil_op(s, z, p);
                  }),
      ONYX_REPLAY("stencil_write_mask",
                  {
                    const uint32_t m = a.u32();
                    a.done();
                    r.ctx.stencil_write_mask(m);
                  }),
      ONYX_REPLAY("stencil_func_face",
                  {
                    const auto face = a.enumeration<Face>("face");
                    const auto f = cmp(a);
                    const uint32_t ref = a.u32(), m = a.u32();
                    a.done();
                    r.ctx.stencil_func_face(face, f, ref, m);
                  }),
      ONYX_REPLAY("stencil_op_face",
                  {
                    const auto face = a.enumeration<Face>("face");
                    const auto s = sop(a), z = sop(a), p = sop(a);
                    a.done();
                    r.ctx.stencil_op_face(face, s, z, p);
                  }),
      ONYX_REPLAY("two_sided_stencil",
                  {
                    const bool on = a.boolean();
                    a.done();
                    r.ctx.two_sided_stencil(on);
                  }),
      ONYX_REPLAY("apply_stencil",
                  {
                    a.done();
                    r.ctx.apply_stencil();
                  }),
      ONYX_REPLAY("color_write_mask",
                  {
                    const uint32_t m = a.u32();
                    a.done();
                    r.ctx.color_write_mask(m);
                  }),
      ONYX_REPLAY("color_mask",
                  {
                    const bool cr = a.boolean(), cg = a.boolean(), cb = a.boolean(), ca = a.boolean();
                    a.done();
                    r.ctx.color_mask(cr, cg, cb, ca);
                  }),
      ONYX_REPLAY("blend_function",
                  {
                    const auto s = bf(a), d = bf(a);
                    a.done();
                    r.ctx.blend_function(s, d);
                  }),
      ONYX_REPLAY("color_blend_function",
                  {
                    const auto s = bf(a), d = bf(a);
                    a.done();
                    r.ctx.color_blend_function(s, d);
                  }),
      ONYX_REPLAY("alpha_blend_function",
                  {
                    const auto s = bf(a), d = bf(a);
                    a.done();
                    r.ctx.alpha_blend_function(s, d);
                  }),
      ONYX_REPLAY("blend_equation",
                  {
                    const auto c = beq(a), al = beq(a);
                    a.done();
                    r.ctx.blend_equation(c, al);
                  }),
      ONYX_REPLAY("blend_color",
                  {
                    const auto c = a.v4();
                    a.done();
                    r.ctx.blend_color(c);
                  }),
      ONYX_REPLAY("draw_buffer",
                  {
                    const int i = a.i32();
                    a.done();
                    r.ctx.draw_buffer(i);
                  }),
      ONYX_REPLAY("read_buffer",
                  {
                    const int i = a.i32();
                    a.done();
                    r.ctx.read_buffer(i);
                  }),
      ONYX_REPLAY("clear_color",
                  {
                    const auto c = a.v4();
                    a.done();
                    r.ctx.clear_color(c);
                  }),
      ONYX_REPLAY("clear_depth",
                  {
                    const double v = a.f64();
                    a.done();
                    r.ctx.clear_depth(v);
                  }),
      ONYX_REPLAY("clear_stencil",
                  {
                    const uint32_t v = a.u32();
                    a.done();
                    r.ctx.clear_stencil(v);
                  }),
      ONYX_REPLAY("clear_accum",
                  {
                    const auto c = a.v4();
                    a.done();
                    r.ctx.clear_accum(c);
                  }),
      ONYX_REPLAY("clear",
                  {
                    const uint32_t b = a.u32();
                    a.done();
                    r.ctx.clear(b);
                  }),
      ONYX_REPLAY("accumulate",
                  {
                    const auto op = a.enumeration<AccumOp>("accumulation operation");
                    const float v = a.f32();
                    a.done();
                    r.ctx.accumulate(op, v);
                  }),
      ONYX_REPLAY("draw_triangles",
                  {
                    const Geometry g = read_geometry(a);
                    a.done();
                    r.ctx.draw_triangles(g.input(), g.indices);
                  }),
      ONYX_REPLAY("draw_lines",
                  {
                    const Geometry g = read_geometry(a);
                    a.done();
                    r.ctx.draw_lines(g.input(), g.indices);
                  }),
      ONYX_REPLAY("begin_fragment_capture",
                  {
                    a.done();
                    r.ctx.begin_fragment_capture();
                  }),
      ONYX_REPLAY("end_fragment_capture",
                  {
                    a.done();
                    r.ctx.end_fragment_capture();
                  }),
      ONYX_REPLAY("begin_query",
                  {
                    a.done();
                    r.ctx.begin_query();
                  }),
      ONYX_REPLAY("end_query",
                  {
                    a.done();
                    r.ctx.end_query();
                  }),
      ONYX_REPLAY("query_result",
                  {
                    const int id = a.i32();
                    const uint64_t recorded = a.u64();
                    a.done();
                    const uint64_t got = r.ctx.query_result(id);
                    if (got != recorded)
                      r.result.warnings.push_back("query " + std::to_string(id) + " returned " + std::to_string(got) +
                                                  ", the recording saw " + std::to_string(recorded));
                  }),
      ONYX_REPLAY("begin_pass",
                  {
                    const auto k = a.enumeration<PassKind>("pass kind");
                    const std::string label = a.str();
                    a.done();
                    r.ctx.begin_pass(k, label);
                    r.open.emplace_back(k, label);
                  }),
      ONYX_REPLAY("end_pass",
                  {
                    a.done();
                    r.ctx.end_pass();
                    const auto [k, label] = r.open.back();
                    r.open.pop_back();
                    if (r.opt.on_pass_end) r.opt.on_pass_end(r.ctx, r.passes_ended, k, label);
                    ++r.passes_ended;
                  }),
      ONYX_REPLAY("finish",
                  {
                    a.done();
                    r.ctx.finish();
                  }),
      ONYX_REPLAY("reset_stats",
                  {
                    a.done();
                    r.ctx.reset_stats();
                  }),
      ONYX_REPLAY("read_color",
                  {
                    const int i = a.i32();
                    a.done();
                    r.ctx.read_color(i);
                  }),
      ONYX_REPLAY("read_depth",
                  {
                    const int i = a.i32();
                    a.done();
                    r.ctx.read_depth(i);
                  }),
      ONYX_REPLAY("read_stencil",
                  {
                    a.done();
                    r.ctx.read_stencil();
                  }),
      ONYX_REPLAY("read_accum",
                  {
                    a.done();
                    r.ctx.read_accum();
                  }),
  };
  return t;
}

}  // namespace

ReplayResult replay_trace(std::istream& in, const std::string& name, const ReplayOptions& opt) {
  ReplayResult result;
  std::string line;
  size_t lineno = 0;
  auto where = [&] { return name + ":" + std::to_string(lineno); };
  // Header: magic and version, then the hardware configuration.
  if (!std::getline(in, line)) throw Error(name + ": empty file, not an onyx trace");
  ++lineno;
  {
    const auto w = split_trace_line(line, where());
    if (w.size() != 2 || w[0] != kTraceMagic)
      throw Error(where() + ": not an onyx trace (the first line must be '" + std::string(kTraceMagic) + " " +
                  std::to_string(kTraceVersion) + "')");
    if (w[1] != std::to_string(kTraceVersion))
      throw Error(where() + ": trace version " + w[1] + " is not supported (this onyx reads version " +
                  std::to_string(kTraceVersion) + ")");
  }
  if (!std::getline(in, line)) throw Error(name + ": the trace ends before its 'hw' line (truncated?)");
  ++lineno;
  {
    const auto w = split_trace_line(line, where());
    if (w.empty() || w[0] != "hw") throw Error(where() + ": expected the 'hw' line");
    for (size_t i = 1; i < w.size(); ++i) {
      const auto eq = w[i].find('=');
      if (eq == std::string::npos) throw Error(where() + ": hw: expected key=value, got '" + w[i] + "'");
      try {
        result.recorded.set(w[i].substr(0, eq), w[i].substr(eq + 1));
      } catch (const Error& e) {
        throw Error(where() + ": " + e.what());
      }
    }
  }
  result.used = result.recorded;
  for (const auto& [k, v] : opt.hw_overrides) result.used.set(k, v);
  result.used.validate();
  result.context = std::make_unique<Context>(result.used);
  Replayer r{*result.context, opt, result, 0, {}};

  bool ended = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (ended) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      throw Error(where() + ": text after the 'end' line");
    }
    const auto words = split_trace_line(line, where());
    if (words.empty() || words[0][0] == '#') continue;
    if (words[0] == "end") {
      if (words.size() != 1) throw Error(where() + ": end: too many arguments");
      ended = true;
      continue;
    }
    Args args(words, where());
    try {
      r.run(args);
    } catch (const Error& e) {
      const std::string msg = e.what();
      // Parse errors already carry the line; Context errors mostly start with the call's name.
      if (msg.rfind(name + ":", 0) == 0) throw;
      if (msg.rfind(words[0] + ":", 0) == 0) throw Error(where() + ": " + msg);
      throw Error(where() + ": " + words[0] + ": " + msg);
    }
    ++result.lines;
  }
  if (!ended) throw Error(name + ":" + std::to_string(lineno) + ": the trace ends without its 'end' line (truncated?)");
  if (!r.open.empty()) throw Error(name + ": the trace ends inside pass '" + r.open.back().second + "'");
  result.context->finish();
  return result;
}

ReplayResult replay_trace_file(const std::string& path, const ReplayOptions& opt) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read trace '" + path + "'");
  return replay_trace(in, path, opt);
}

}  // namespace onyx
