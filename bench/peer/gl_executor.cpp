#include "bench/peer/gl_executor.hpp"

#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace onyx::peer {
namespace {

[[noreturn]] void outside(const std::string& why) { throw Error("outside the GL subset: " + why); }

std::string hex(unsigned v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04X", v);
  return buf;
}

GLenum gl_compare(CompareFunc f) {
  switch (f) {
    case CompareFunc::Never: return GL_NEVER;
    case CompareFunc::Less: return GL_LESS;
    case CompareFunc::LEqual: return GL_LEQUAL;
    case CompareFunc::Equal: return GL_EQUAL;
    case CompareFunc::Greater: return GL_GREATER;
    case CompareFunc::GEqual: return GL_GEQUAL;
    case CompareFunc::NotEqual: return GL_NOTEQUAL;
    case CompareFunc::Always: return GL_ALWAYS;
    case CompareFunc::None: return GL_ALWAYS;  // "not tested": passes
  }
  return GL_ALWAYS;
}

GLenum gl_stencil_op(StencilOp o) {
  switch (o) {
    case StencilOp::Keep: return GL_KEEP;
    case StencilOp::Zero: return GL_ZERO;
    case StencilOp::Replace: return GL_REPLACE;
    case StencilOp::Incr: return GL_INCR;
    case StencilOp::Decr: return GL_DECR;
    case StencilOp::IncrWrap: return GL_INCR_WRAP;
    case StencilOp::DecrWrap: return GL_DECR_WRAP;
    case StencilOp::Invert: return GL_INVERT;
  }
  return GL_KEEP;
}

GLenum gl_blend_factor(BlendFactor f, bool destination) {
  switch (f) {
    case BlendFactor::Zero: return GL_ZERO;
    case BlendFactor::One: return GL_ONE;
    case BlendFactor::SrcColor: return GL_SRC_COLOR;
    case BlendFactor::OneMinusSrcColor: return GL_ONE_MINUS_SRC_COLOR;
    case BlendFactor::DstColor: return GL_DST_COLOR;
    case BlendFactor::OneMinusDstColor: return GL_ONE_MINUS_DST_COLOR;
    case BlendFactor::SrcAlpha: return GL_SRC_ALPHA;
    case BlendFactor::OneMinusSrcAlpha: return GL_ONE_MINUS_SRC_ALPHA;
    case BlendFactor::DstAlpha: return GL_DST_ALPHA;
    case BlendFactor::OneMinusDstAlpha: return GL_ONE_MINUS_DST_ALPHA;
    case BlendFactor::ConstantColor: return GL_CONSTANT_COLOR;
    case BlendFactor::OneMinusConstantColor: return GL_ONE_MINUS_CONSTANT_COLOR;
    case BlendFactor::ConstantAlpha: return GL_CONSTANT_ALPHA;
    case BlendFactor::OneMinusConstantAlpha: return GL_ONE_MINUS_CONSTANT_ALPHA;
    case BlendFactor::SrcAlphaSaturate:
      if (destination) outside("SRC_ALPHA_SATURATE is a source factor only in GL 2.0");
      return GL_SRC_ALPHA_SATURATE;
    case BlendFactor::DstAlphaTimesOneMinusSrcAlpha:
    case BlendFactor::SrcAlphaTimesOneMinusDstAlpha: break;
  }
  outside(std::string("the blend factor ") + std::string(to_string(f)) +
          " (section 3.3.1's front-to-back factor) is not GL's");
}

GLenum gl_blend_equation(BlendEquation e) {
  switch (e) {
    case BlendEquation::Add: return GL_FUNC_ADD;
    case BlendEquation::Subtract: return GL_FUNC_SUBTRACT;
    case BlendEquation::ReverseSubtract: return GL_FUNC_REVERSE_SUBTRACT;
    case BlendEquation::Min: return GL_MIN;
    case BlendEquation::Max: return GL_MAX;
  }
  return GL_FUNC_ADD;
}

GLenum gl_face(MaterialFace f) {
  switch (f) {
    case MaterialFace::Front: return GL_FRONT;
    case MaterialFace::Back: return GL_BACK;
    case MaterialFace::FrontAndBack: return GL_FRONT_AND_BACK;
  }
  return GL_FRONT_AND_BACK;
}

GLenum gl_light(int i) { return static_cast<GLenum>(GL_LIGHT0 + i); }

void enable(GLenum cap, bool on) {
  if (on) glEnable(cap);
  else glDisable(cap);
}

// The light as GL holds it, from onyx's LightSource (positions and directions given under an
// identity modelview, so they are the eye-space values).
void set_light(int i, const LightSource& l) {
  const GLenum id = gl_light(i);
  enable(id, l.enabled);
  glLightfv(id, GL_POSITION, glm::value_ptr(l.position));
  glLightfv(id, GL_AMBIENT, glm::value_ptr(l.ambient));
  glLightfv(id, GL_DIFFUSE, glm::value_ptr(l.diffuse));
  glLightfv(id, GL_SPECULAR, glm::value_ptr(l.specular));
  glLightfv(id, GL_SPOT_DIRECTION, glm::value_ptr(l.spot_direction));
  glLightf(id, GL_SPOT_EXPONENT, l.spot_exponent);
  glLightf(id, GL_SPOT_CUTOFF, l.spot_cutoff);
  glLightf(id, GL_CONSTANT_ATTENUATION, l.constant_attenuation);
  glLightf(id, GL_LINEAR_ATTENUATION, l.linear_attenuation);
  glLightf(id, GL_QUADRATIC_ATTENUATION, l.quadratic_attenuation);
}

const GLenum kTexGenCoord[4] = {GL_S, GL_T, GL_R, GL_Q};
const GLenum kTexGenEnable[4] = {GL_TEXTURE_GEN_S, GL_TEXTURE_GEN_T, GL_TEXTURE_GEN_R, GL_TEXTURE_GEN_Q};

}  // namespace

// ---- the context ----
void set_mesa_environment(MesaDriver driver, int threads) {
  setenv("GALLIUM_DRIVER", std::string(to_string(driver)).c_str(), 1);
  setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 1);
}

MesaContext::MesaContext(int width, int height) : width_(width), height_(height) {
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         8,
                         OSMESA_ACCUM_BITS,
                         16,
                         OSMESA_PROFILE,
                         OSMESA_COMPAT_PROFILE,
                         0};
  context_ = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!context_) throw Error("OSMesa: cannot create a context (RGBA8, 24-bit Z, 8 stencil bits, 16-bit accumulation)");
  buffer_.assign(static_cast<size_t>(width) * height * 4, 0);
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_.data(), GL_UNSIGNED_BYTE, width, height)) {
    OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
    throw Error("OSMesa: cannot make a " + std::to_string(width) + "x" + std::to_string(height) + " buffer current");
  }
  GLint depth = 0, stencil = 0, accum = 0;
  glGetIntegerv(GL_DEPTH_BITS, &depth);
  glGetIntegerv(GL_STENCIL_BITS, &stencil);
  glGetIntegerv(GL_ACCUM_RED_BITS, &accum);
  if (depth != 24 || stencil != 8 || accum != 16) {
    OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
    throw Error("OSMesa: the context has " + std::to_string(depth) + " depth, " + std::to_string(stencil) +
                " stencil and " + std::to_string(accum) + " accumulation bits (24, 8, 16 asked for)");
  }
}

MesaContext::~MesaContext() { OSMesaDestroyContext(static_cast<OSMesaContext>(context_)); }

std::string MesaContext::renderer() const {
  return std::string(reinterpret_cast<const char*>(glGetString(GL_RENDERER))) + ", OpenGL " +
         reinterpret_cast<const char*>(glGetString(GL_VERSION));
}

ColorImage MesaContext::read_color() const {
  ColorImage img;
  img.width = width_;
  img.height = height_;
  img.format = ColorFormat::RGBA8;
  img.rgba8.resize(static_cast<size_t>(width_) * height_ * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba8.data());
  return img;
}

// Depth and stencil read together as GL_UNSIGNED_INT_24_8: the stored 24-bit Z in the high bits,
// the stencil in the low byte, both exactly as stored.
DepthImage MesaContext::read_depth() const {
  std::vector<GLuint> ds(static_cast<size_t>(width_) * height_);
  glReadPixels(0, 0, width_, height_, GL_DEPTH_STENCIL, GL_UNSIGNED_INT_24_8, ds.data());
  DepthImage img;
  img.width = width_;
  img.height = height_;
  img.format = DepthFormat::Fixed24;
  img.values.resize(ds.size());
  for (size_t i = 0; i < ds.size(); ++i) img.values[i] = ds[i] >> 8;
  return img;
}

StencilImage MesaContext::read_stencil() const {
  std::vector<GLuint> ds(static_cast<size_t>(width_) * height_);
  glReadPixels(0, 0, width_, height_, GL_DEPTH_STENCIL, GL_UNSIGNED_INT_24_8, ds.data());
  StencilImage img;
  img.width = width_;
  img.height = height_;
  img.bits = 8;
  img.values.resize(ds.size());
  for (size_t i = 0; i < ds.size(); ++i) img.values[i] = static_cast<uint16_t>(ds[i] & 0xFFu);
  return img;
}

// ---- the executor ----
GlExecutor::GlExecutor(const HardwareConfig& hw, const MesaContext& gl) : hw_(hw) {
  auto refuse = [&](const std::string& what) {
    throw Error("the trace's hardware (" + hw.describe() + ") is outside the GL subset: " + what);
  };
  if (hw.width != gl.width() || hw.height != gl.height())
    refuse("its size is not the GL context's " + std::to_string(gl.width()) + "x" + std::to_string(gl.height()));
  if (hw.color_format != ColorFormat::RGBA8) refuse("color_format must be rgba8");
  if (hw.depth_format != DepthFormat::Fixed24) refuse("depth_format must be fixed24 (the GL context's Z buffer)");
  if (hw.stencil_bits != 0 && hw.stencil_bits != 8) refuse("stencil_bits must be 8 (or 0)");
  if (hw.accum_format == AccumFormat::Float32) refuse("accum_format must be int16 (GL's 16-bit accumulation)");
  if (hw.subpixel_bits != 8) refuse("subpixel_bits must be 8 (llvmpipe snaps to 1/256 pixel)");
  if (hw.max_shininess > 128.0f) refuse("max_shininess above 128, GL's largest shininess");
}

void GlExecutor::check_gl_error() const {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) throw Error("GL error " + hex(e));
}

void GlExecutor::reset() {
  while (glGetError() != GL_NO_ERROR) {}
  for (GLenum mode : {GL_TEXTURE, GL_PROJECTION, GL_MODELVIEW}) {
    glMatrixMode(mode);
    const GLenum depth_query = mode == GL_TEXTURE      ? GL_TEXTURE_STACK_DEPTH
                               : mode == GL_PROJECTION ? GL_PROJECTION_STACK_DEPTH
                                                       : GL_MODELVIEW_STACK_DEPTH;
    GLint depth = 1;
    glGetIntegerv(depth_query, &depth);
    for (; depth > 1; --depth) glPopMatrix();
    glLoadIdentity();
  }
  // The modelview is the identity: every position, direction and plane below is given in eye space.
  glViewport(0, 0, hw_.width, hw_.height);
  glDepthRange(0.0, 1.0);
  glScissor(0, 0, hw_.width, hw_.height);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  for (int i = 0; i < HardwareConfig::kMaxClipPlanes; ++i) {
    const GLdouble zero[4] = {0, 0, 0, 0};
    glClipPlane(static_cast<GLenum>(GL_CLIP_PLANE0 + i), zero);
    glDisable(static_cast<GLenum>(GL_CLIP_PLANE0 + i));
  }
  current_color_ = glm::vec4(1.0f);
  current_normal_ = glm::vec3(0.0f, 0.0f, 1.0f);
  glColor4fv(glm::value_ptr(current_color_));
  glNormal3fv(glm::value_ptr(current_normal_));
  glTexCoord4f(0.0f, 0.0f, 0.0f, 1.0f);

  // Lighting: onyx's LightingState defaults are GL's, set here explicitly.
  const LightingState lighting;
  glDisable(GL_LIGHTING);
  for (int i = 0; i < kMaxLights; ++i) set_light(i, lighting.lights[static_cast<size_t>(i)]);
  front_ = lighting.front;
  back_ = lighting.back;
  glDisable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  set_material(MaterialFace::Front, front_);
  set_material(MaterialFace::Back, back_);
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, glm::value_ptr(lighting.global_ambient));
  glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, lighting.local_viewer ? GL_TRUE : GL_FALSE);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, lighting.two_sided ? GL_TRUE : GL_FALSE);
  glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, GL_SINGLE_COLOR);
  glEnable(GL_NORMALIZE);  // onyx normalizes every normal (raster/lighting.hpp)

  // Texture: one object, onyx's TextureState and TexGenState defaults; no image yet.
  if (texture_ == 0) glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glDisable(GL_TEXTURE_2D);
  texture_filter(TextureState{}.filter);
  texture_wrap(TextureState{}.wrap_s, TextureState{}.wrap_t);
  const TextureState tex;
  texture_env(tex.env, glm::vec4(tex.env_color[0], tex.env_color[1], tex.env_color[2], tex.env_color[3]));
  const TexGenState texgen;
  for (int k = 0; k < 4; ++k) {
    const TexGenCoord& g = texgen.coord[static_cast<size_t>(k)];
    glTexGeni(kTexGenCoord[k], GL_TEXTURE_GEN_MODE, GL_OBJECT_LINEAR);
    glTexGenfv(kTexGenCoord[k], GL_OBJECT_PLANE, glm::value_ptr(g.object_plane));
    glTexGenfv(kTexGenCoord[k], GL_EYE_PLANE, glm::value_ptr(g.eye_plane));
    glDisable(kTexGenEnable[k]);
  }

  // Fog: onyx's FogState defaults, on the Euclidean eye distance as onyx (raster/fog.hpp).
  const FogState fog;
  glDisable(GL_FOG);
  fog_mode(fog.mode);
  fog_range(fog.start, fog.end);
  fog_density(fog.density);
  fog_color(glm::vec4(fog.color[0], fog.color[1], fog.color[2], fog.color[3]));
  glFogi(GL_FOG_DISTANCE_MODE_NV, GL_EYE_RADIAL_NV);

  // Fragment operations: onyx's DepthState, StencilState and BlendState defaults.
  glEnable(GL_DEPTH_TEST);  // onyx's Z buffer 0 is tested (LESS) and written by default
  glDepthFunc(gl_compare(DepthState{}.func[0]));
  depth_write_ = DepthState{}.write == 0;
  glDepthMask(depth_write_ ? GL_TRUE : GL_FALSE);
  stencil_ = StencilState{};
  apply_stencil_state();
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  blend_ = BlendState{};
  apply_blend_state();
  glDisable(GL_DITHER);  // onyx does not dither (GL enables it by default)
  glDisable(GL_ALPHA_TEST);

  // Queries of a previous run.
  if (!queries_.empty()) glDeleteQueries(static_cast<GLsizei>(queries_.size()), queries_.data());
  queries_.clear();
  active_query_ = -1;
  query_warnings_.clear();

  // A new onyx Context's buffers: colour 0, Z 1.0, stencil 0, accumulation 0.
  clear_color(glm::vec4(0.0f));
  clear_depth(1.0);
  clear_stencil(0);
  clear_accum(glm::vec4(0.0f));
  glStencilMask(0xFFu);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT | GL_ACCUM_BUFFER_BIT);
  glDepthMask(depth_write_ ? GL_TRUE : GL_FALSE);
  apply_stencil_state();
  glFinish();
  check_gl_error();
}

void GlExecutor::require(const Requirements& r, const std::string& technique) {
  if (r.depth_buffers > 1)
    outside(technique + " needs " + std::to_string(r.depth_buffers) +
            " Z buffers (the DZ / TZ buffer of section 3.3.1); GL has one");
  if (r.color_buffers > 1) outside(technique + " needs " + std::to_string(r.color_buffers) + " colour buffers");
  if (r.float_color) outside(technique + " needs RGBA32F colour buffers");
  if (r.stencil_bits > 8) outside(technique + " needs " + std::to_string(r.stencil_bits) + " stencil bits");
  if (r.stencil_bits > hw_.stencil_bits || (r.accumulation && hw_.accum_format == AccumFormat::None))
    outside(technique + " needs more than the trace's hardware has");
}

// ---- matrices: the Context's own formulas (glm, float), multiplied in by GL ----
void GlExecutor::matrix_mode(MatrixMode m) {
  glMatrixMode(m == MatrixMode::ModelView ? GL_MODELVIEW : m == MatrixMode::Projection ? GL_PROJECTION : GL_TEXTURE);
}
void GlExecutor::push_matrix() { glPushMatrix(); }
void GlExecutor::pop_matrix() { glPopMatrix(); }
void GlExecutor::load_identity() { glLoadIdentity(); }
void GlExecutor::load_matrix(const glm::mat4& m) { glLoadMatrixf(glm::value_ptr(m)); }
void GlExecutor::mult_matrix(const glm::mat4& m) { glMultMatrixf(glm::value_ptr(m)); }
void GlExecutor::translate(const glm::vec3& t) { mult_matrix(glm::translate(glm::mat4(1.0f), t)); }
void GlExecutor::rotate(float degrees, const glm::vec3& axis) {
  mult_matrix(glm::rotate(glm::mat4(1.0f), glm::radians(degrees), axis));
}
void GlExecutor::scale(const glm::vec3& s) { mult_matrix(glm::scale(glm::mat4(1.0f), s)); }
void GlExecutor::perspective(float fovy, float aspect, float zn, float zf) {
  mult_matrix(glm::perspective(glm::radians(fovy), aspect, zn, zf));
}
void GlExecutor::ortho(float l, float r, float b, float t, float zn, float zf) {
  mult_matrix(glm::ortho(l, r, b, t, zn, zf));
}
void GlExecutor::look_at(const glm::vec3& eye, const glm::vec3& center, const glm::vec3& up) {
  mult_matrix(glm::lookAt(eye, center, up));
}

// ---- viewport, rasterizer ----
void GlExecutor::viewport(int x, int y, int w, int h) { glViewport(x, y, w, h); }
void GlExecutor::depth_range(double zn, double zf) { glDepthRange(zn, zf); }
void GlExecutor::scissor(int x, int y, int w, int h) { glScissor(x, y, w, h); }
void GlExecutor::scissor_enable(bool on) { enable(GL_SCISSOR_TEST, on); }
void GlExecutor::cull_face(CullMode m) {
  enable(GL_CULL_FACE, m != CullMode::None);
  if (m != CullMode::None)
    glCullFace(m == CullMode::Front ? GL_FRONT : m == CullMode::Back ? GL_BACK : GL_FRONT_AND_BACK);
}
void GlExecutor::front_face_ccw(bool ccw) { glFrontFace(ccw ? GL_CCW : GL_CW); }
void GlExecutor::clip_plane(int i, const glm::vec4& p) {
  const GLdouble eq[4] = {p.x, p.y, p.z, p.w};
  glClipPlane(static_cast<GLenum>(GL_CLIP_PLANE0 + i), eq);
}
void GlExecutor::clip_plane_enable(int i, bool on) { enable(static_cast<GLenum>(GL_CLIP_PLANE0 + i), on); }
void GlExecutor::image_transform(const glm::dmat3& h) {
  // A positive multiple of the identity is the map turned off (it changes no bit).
  const bool off = h[0][0] > 0.0 && h[1][1] == h[0][0] && h[2][2] == h[0][0] && h[0][1] == 0.0 && h[0][2] == 0.0 &&
                   h[1][0] == 0.0 && h[1][2] == 0.0 && h[2][0] == 0.0 && h[2][1] == 0.0;
  if (!off) outside("the image_transform extension (a 2D projective map after projection, section 3.2) is not GL's");
}

// ---- current attributes, lighting ----
void GlExecutor::color(const glm::vec4& c) {
  current_color_ = c;
  glColor4fv(glm::value_ptr(c));
}
void GlExecutor::normal(const glm::vec3& n) {
  current_normal_ = n;
  glNormal3fv(glm::value_ptr(n));
}
void GlExecutor::lighting_enable(bool on) { enable(GL_LIGHTING, on); }
void GlExecutor::light_enable(int i, bool on) { enable(gl_light(i), on); }
void GlExecutor::light_position(int i, const glm::vec4& p) { glLightfv(gl_light(i), GL_POSITION, glm::value_ptr(p)); }
void GlExecutor::light_color(int i, const glm::vec4& a, const glm::vec4& d, const glm::vec4& s) {
  glLightfv(gl_light(i), GL_AMBIENT, glm::value_ptr(a));
  glLightfv(gl_light(i), GL_DIFFUSE, glm::value_ptr(d));
  glLightfv(gl_light(i), GL_SPECULAR, glm::value_ptr(s));
}
void GlExecutor::light_spot(int i, const glm::vec3& d, float exponent, float cutoff) {
  glLightfv(gl_light(i), GL_SPOT_DIRECTION, glm::value_ptr(d));
  glLightf(gl_light(i), GL_SPOT_EXPONENT, exponent);
  glLightf(gl_light(i), GL_SPOT_CUTOFF, cutoff);
}
void GlExecutor::light_attenuation(int i, float k0, float k1, float k2) {
  glLightf(gl_light(i), GL_CONSTANT_ATTENUATION, k0);
  glLightf(gl_light(i), GL_LINEAR_ATTENUATION, k1);
  glLightf(gl_light(i), GL_QUADRATIC_ATTENUATION, k2);
}
void GlExecutor::set_material(MaterialFace face, const Material& m) {
  // onyx clamps the shininess to the hardware's cap (128 by default): GL's range is [0, 128].
  const float shininess = std::min(m.shininess, hw_.max_shininess);
  const GLenum f = gl_face(face);
  glMaterialfv(f, GL_EMISSION, glm::value_ptr(m.emission));
  glMaterialfv(f, GL_AMBIENT, glm::value_ptr(m.ambient));
  glMaterialfv(f, GL_DIFFUSE, glm::value_ptr(m.diffuse));
  glMaterialfv(f, GL_SPECULAR, glm::value_ptr(m.specular));
  glMaterialf(f, GL_SHININESS, shininess);
}
void GlExecutor::material(MaterialFace face, const Material& m) {
  if (face != MaterialFace::Back) front_ = m;
  if (face != MaterialFace::Front) back_ = m;
  set_material(face, m);
}
void GlExecutor::light_model_ambient(const glm::vec4& c) { glLightModelfv(GL_LIGHT_MODEL_AMBIENT, glm::value_ptr(c)); }
void GlExecutor::light_model_local_viewer(bool on) {
  glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, on ? GL_TRUE : GL_FALSE);
}
void GlExecutor::light_model_two_sided(bool on) { glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, on ? GL_TRUE : GL_FALSE); }
void GlExecutor::specular_model(SpecularModel m) {
  if (m != SpecularModel::Blinn)
    outside("the specular model " + std::string(to_string(m)) + " (GL's lighting is Blinn's N.H lobe)");
}
void GlExecutor::color_material(bool on) {
  enable(GL_COLOR_MATERIAL, on);
  if (!on) {
    // GL's colour material wrote the tracked colours into the material; onyx's only stands in for
    // them while it is on. The material as onyx holds it again:
    set_material(MaterialFace::Front, front_);
    set_material(MaterialFace::Back, back_);
  }
}
void GlExecutor::per_pixel_lighting(bool on) {
  if (on) outside("the per_pixel_lighting extension (GL's fixed-function lighting is per vertex)");
}

// ---- texture ----
void GlExecutor::texture_image(const Texture& t) {
  // Texels packed like the colour buffer, byte 0 = R, row 0 at t = 0: GL's RGBA, UNSIGNED_BYTE.
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, t.width, t.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, t.texels.data());
}
void GlExecutor::texture_enable(bool on) { enable(GL_TEXTURE_2D, on); }
void GlExecutor::texture_filter(TexFilter f) {
  // No mipmaps (raster/texture.hpp): one filter for minification and magnification.
  const GLint filter = f == TexFilter::Nearest ? GL_NEAREST : GL_LINEAR;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
}
void GlExecutor::texture_wrap(TexWrap s, TexWrap t) {
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, s == TexWrap::Repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, t == TexWrap::Repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE);
}
void GlExecutor::texture_env(TexEnv env, const glm::vec4& c) {
  const GLint mode = env == TexEnv::Modulate  ? GL_MODULATE
                     : env == TexEnv::Replace ? GL_REPLACE
                     : env == TexEnv::Decal   ? GL_DECAL
                                              : GL_BLEND;
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, mode);
  glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, glm::value_ptr(c));
}
void GlExecutor::texgen(int coord, TexGenMode mode, const glm::vec4& plane) {
  const GLenum c = kTexGenCoord[coord];
  enable(kTexGenEnable[coord], mode != TexGenMode::Off);
  if (mode == TexGenMode::ObjectLinear) {
    glTexGeni(c, GL_TEXTURE_GEN_MODE, GL_OBJECT_LINEAR);
    glTexGenfv(c, GL_OBJECT_PLANE, glm::value_ptr(plane));
  } else if (mode == TexGenMode::EyeLinear) {
    glTexGeni(c, GL_TEXTURE_GEN_MODE, GL_EYE_LINEAR);
    glTexGenfv(c, GL_EYE_PLANE, glm::value_ptr(plane));  // under the current modelview, as onyx
  }
}

// ---- fog ----
void GlExecutor::fog_enable(bool on) { enable(GL_FOG, on); }
void GlExecutor::fog_mode(FogMode m) {
  glFogi(GL_FOG_MODE, m == FogMode::Linear ? GL_LINEAR : m == FogMode::Exp ? GL_EXP : GL_EXP2);
}
void GlExecutor::fog_range(float start, float end) {
  glFogf(GL_FOG_START, start);
  glFogf(GL_FOG_END, end);
}
void GlExecutor::fog_density(float d) { glFogf(GL_FOG_DENSITY, d); }
void GlExecutor::fog_color(const glm::vec4& c) { glFogfv(GL_FOG_COLOR, glm::value_ptr(c)); }
void GlExecutor::fog_plane(bool on, const glm::vec4&) {
  if (on) outside("the fog_plane extension (fog on the distance from a plane, section 3.4)");
}

// ---- depth unit: Z buffer 0 is GL's ----
void GlExecutor::depth_function(int buffer, CompareFunc f) {
  if (buffer == 0) {
    glDepthFunc(gl_compare(f));  // NONE, "not tested", passes: ALWAYS (and writes if designated)
    return;
  }
  // A further Z buffer left untested changes nothing GL would see.
  if (f != CompareFunc::None)
    outside("Z buffer " + std::to_string(buffer) + " tested (the DZ / TZ buffer of section 3.3.1); GL has one");
}
void GlExecutor::depth_write(int buffer) {
  if (buffer > 0)
    outside("Z buffer " + std::to_string(buffer) + " written (the DZ / TZ buffer of section 3.3.1); GL has one");
  depth_write_ = buffer == 0;
  glDepthMask(depth_write_ ? GL_TRUE : GL_FALSE);
}
void GlExecutor::depth_clear(int buffer, double value) {
  if (buffer != 0)
    outside("Z buffer " + std::to_string(buffer) + " cleared (the DZ / TZ buffer of section 3.3.1); GL has one");
  // zclear clears whatever the zwrite designation; GL's clear obeys the depth mask.
  glClearDepth(value);
  glDepthMask(GL_TRUE);
  glClear(GL_DEPTH_BUFFER_BIT);
  glDepthMask(depth_write_ ? GL_TRUE : GL_FALSE);
  glClearDepth(clear_depth_);
}
void GlExecutor::copy_depth(int, int) { outside("Z buffer copies (the depth_copy extension)"); }
void GlExecutor::copy_color_to_depth(int, int, int) { outside("the color_to_depth extension"); }

// ---- stencil unit ----
// GL's stencil state from onyx's: the back face follows the front unless two-sided (onyx's
// two_sided_stencil; GL 2.0's state is always per face). REPLACE writes GL's reference, so a
// different PASS VALUE is sayable only where the compare ignores the reference.
void GlExecutor::apply_stencil_state() {
  enable(GL_STENCIL_TEST, stencil_.enabled);
  const StencilFaceState* faces[2] = {&stencil_.front, stencil_.two_sided ? &stencil_.back : &stencil_.front};
  const GLenum gl_faces[2] = {GL_FRONT, GL_BACK};
  for (int k = 0; k < 2; ++k) {
    const StencilFaceState& f = *faces[k];
    GLint ref = static_cast<GLint>(f.ref);
    const bool replaces =
        f.sfail == StencilOp::Replace || f.zfail == StencilOp::Replace || f.zpass == StencilOp::Replace;
    if (replaces && f.replace_value != f.ref) {
      if (f.func != CompareFunc::Always && f.func != CompareFunc::None && f.func != CompareFunc::Never)
        outside("REPLACE with the value " + std::to_string(f.replace_value) + " under a compare against " +
                std::to_string(f.ref) + " (the dissertation's PASS VALUE; GL's REPLACE writes the reference)");
      ref = static_cast<GLint>(f.replace_value);
    }
    glStencilFuncSeparate(gl_faces[k], gl_compare(f.func), ref, f.value_mask);
    glStencilOpSeparate(gl_faces[k], gl_stencil_op(f.sfail), gl_stencil_op(f.zfail), gl_stencil_op(f.zpass));
    glStencilMaskSeparate(gl_faces[k], f.write_mask);
  }
}
void GlExecutor::stencil(CompareFunc comp, uint32_t cval, ThesisStencilPass pass, uint32_t pval) {
  for (StencilFaceState* f : {&stencil_.front, &stencil_.back})
    *f = thesis_stencil_face(comp, cval, pass, pval, f->write_mask);
  stencil_.enabled = true;
  apply_stencil_state();
}
void GlExecutor::stencil_enable(bool on) {
  stencil_.enabled = on;
  enable(GL_STENCIL_TEST, on);
}
void GlExecutor::stencil_func(CompareFunc f, uint32_t ref, uint32_t mask) {
  for (StencilFaceState* s : {&stencil_.front, &stencil_.back}) {
    s->func = f;
    s->ref = s->replace_value = ref;
    s->value_mask = mask;
  }
  apply_stencil_state();
}
void GlExecutor::stencil_op(StencilOp sfail, StencilOp zfail, StencilOp zpass) {
  for (StencilFaceState* s : {&stencil_.front, &stencil_.back}) {
    s->sfail = sfail;
    s->zfail = zfail;
    s->zpass = zpass;
  }
  apply_stencil_state();
}
void GlExecutor::stencil_write_mask(uint32_t mask) {
  stencil_.front.write_mask = stencil_.back.write_mask = mask;
  apply_stencil_state();
}
void GlExecutor::stencil_func_face(Face face, CompareFunc f, uint32_t ref, uint32_t mask) {
  StencilFaceState& s = face == Face::Front ? stencil_.front : stencil_.back;
  s.func = f;
  s.ref = s.replace_value = ref;
  s.value_mask = mask;
  apply_stencil_state();
}
void GlExecutor::stencil_op_face(Face face, StencilOp sfail, StencilOp zfail, StencilOp zpass) {
  StencilFaceState& s = face == Face::Front ? stencil_.front : stencil_.back;
  s.sfail = sfail;
  s.zfail = zfail;
  s.zpass = zpass;
  apply_stencil_state();
}
void GlExecutor::two_sided_stencil(bool on) {
  stencil_.two_sided = on;
  apply_stencil_state();
}
void GlExecutor::apply_stencil() {
  // applystencil runs the front face's operation on every pixel (the test against the stored
  // value, zpass where it passes, sfail where not). With a compare that ignores the stored value
  // and REPLACE or ZERO, that is a stencil clear through the front write mask and the scissor:
  // GL's glClear. Any other form needs geometry in GL.
  const StencilFaceState& f = stencil_.front;
  const bool passes = f.func == CompareFunc::Always || f.func == CompareFunc::None;
  const bool fails = f.func == CompareFunc::Never;
  const StencilOp op = passes ? f.zpass : f.sfail;
  if (!(passes || fails) || (op != StencilOp::Replace && op != StencilOp::Zero && op != StencilOp::Keep))
    outside(
        "the applystencil extension (a stencil operation over the screen without geometry); only its clear form, "
        "compare ALWAYS or NONE with REPLACE or CLEAR, is GL's glClear");
  if (op == StencilOp::Keep) return;
  glClearStencil(op == StencilOp::Replace ? static_cast<GLint>(f.replace_value) : 0);
  glClear(GL_STENCIL_BUFFER_BIT);
  glClearStencil(static_cast<GLint>(clear_stencil_));
}

// ---- colour ----
void GlExecutor::color_write_mask(uint32_t mask) {
  GLboolean on[4];
  for (int ch = 0; ch < 4; ++ch) {
    const uint32_t byte = (mask >> (8 * ch)) & 0xFFu;
    if (byte != 0 && byte != 0xFFu)
      outside("a write mask of single bits within a channel (wmpack " + hex(mask) + "); GL's masks are per channel");
    on[ch] = byte ? GL_TRUE : GL_FALSE;
  }
  glColorMask(on[0], on[1], on[2], on[3]);
}
void GlExecutor::color_mask(bool r, bool g, bool b, bool a) { glColorMask(r, g, b, a); }
// GL blends unless both channels are ONE, ZERO, ADD: IRIS GL's "no blending", and onyx's.
void GlExecutor::apply_blend_state() {
  const BlendChannel& c = blend_.color;
  const BlendChannel& a = blend_.alpha;
  const GLenum cs = gl_blend_factor(c.src, false), cd = gl_blend_factor(c.dst, true);
  const GLenum as = gl_blend_factor(a.src, false), ad = gl_blend_factor(a.dst, true);
  auto replaces = [](const BlendChannel& ch) {
    return ch.src == BlendFactor::One && ch.dst == BlendFactor::Zero && ch.equation == BlendEquation::Add;
  };
  const bool replace = replaces(c) && replaces(a);
  enable(GL_BLEND, !replace);
  glBlendFuncSeparate(cs, cd, as, ad);
  glBlendEquationSeparate(gl_blend_equation(c.equation), gl_blend_equation(a.equation));
  glBlendColor(blend_.constant[0], blend_.constant[1], blend_.constant[2], blend_.constant[3]);
}
void GlExecutor::blend_function(BlendFactor s, BlendFactor d) {
  blend_.color.src = blend_.alpha.src = s;
  blend_.color.dst = blend_.alpha.dst = d;
  apply_blend_state();
}
void GlExecutor::color_blend_function(BlendFactor s, BlendFactor d) {
  blend_.color.src = s;
  blend_.color.dst = d;
  apply_blend_state();
}
void GlExecutor::alpha_blend_function(BlendFactor s, BlendFactor d) {
  blend_.alpha.src = s;
  blend_.alpha.dst = d;
  apply_blend_state();
}
void GlExecutor::blend_equation(BlendEquation color, BlendEquation alpha) {
  blend_.color.equation = color;
  blend_.alpha.equation = alpha;
  apply_blend_state();
}
void GlExecutor::blend_color(const glm::vec4& c) {
  blend_.constant = {c.r, c.g, c.b, c.a};
  glBlendColor(c.r, c.g, c.b, c.a);
}
void GlExecutor::draw_buffer(int i) {
  if (i != 0) outside("colour buffer " + std::to_string(i) + " (GL's context has one colour buffer)");
}
void GlExecutor::read_buffer(int i) {
  if (i != 0) outside("colour buffer " + std::to_string(i) + " (GL's context has one colour buffer)");
}
void GlExecutor::fragment_depth_color(bool on) {
  if (on) outside("the depth_color extension (the fragment's depth as its colour)");
}
void GlExecutor::draw_pixels(const ColorImage&) {
  outside("draw_pixels (onyx writes the image past every fragment test; GL's glDrawPixels makes fragments)");
}

// ---- clears and the accumulation buffer ----
void GlExecutor::clear_color(const glm::vec4& c) { glClearColor(c.r, c.g, c.b, c.a); }
void GlExecutor::clear_depth(double value) {
  clear_depth_ = value;
  glClearDepth(value);
}
void GlExecutor::clear_stencil(uint32_t value) {
  clear_stencil_ = value;
  glClearStencil(static_cast<GLint>(value));
}
void GlExecutor::clear_accum(const glm::vec4& c) {
  clear_accum_ = c;
  glClearAccum(c.r, c.g, c.b, c.a);
}
void GlExecutor::clear(uint32_t bits) {
  GLbitfield mask = 0;
  if (bits & kClearColor) mask |= GL_COLOR_BUFFER_BIT;
  if (bits & kClearDepth) mask |= GL_DEPTH_BUFFER_BIT;
  if (bits & kClearStencil) mask |= GL_STENCIL_BUFFER_BIT;
  if (bits & kClearAccum) mask |= GL_ACCUM_BUFFER_BIT;
  if (mask == 0) return;
  // onyx clears the Z buffers whatever the zwrite designation; GL's clear obeys the depth mask.
  if (bits & kClearDepth) glDepthMask(GL_TRUE);
  glClear(mask);
  if (bits & kClearDepth) glDepthMask(depth_write_ ? GL_TRUE : GL_FALSE);
}
void GlExecutor::accumulate(AccumOp op, float value) {
  switch (op) {
    case AccumOp::Clear:  // accbuf(ACC_CLEAR): to zero, whatever clear_accum holds
      glClearAccum(0.0f, 0.0f, 0.0f, 0.0f);
      glClear(GL_ACCUM_BUFFER_BIT);
      glClearAccum(clear_accum_.r, clear_accum_.g, clear_accum_.b, clear_accum_.a);
      return;
    case AccumOp::Accumulate: glAccum(GL_ACCUM, value); return;
    case AccumOp::Load: glAccum(GL_LOAD, value); return;
    case AccumOp::Add: glAccum(GL_ADD, value); return;
    case AccumOp::Mult: glAccum(GL_MULT, value); return;
    case AccumOp::Return: glAccum(GL_RETURN, value); return;
    case AccumOp::ReturnBlend: break;
  }
  outside("RETURN_BLEND (the blending accumulation return proposed in section 3.3.1)");
}

// ---- draws: client-side arrays, as the trace holds them ----
void GlExecutor::draw(unsigned mode, const VertexInput& v, std::span<const uint32_t> indices) {
  const size_t count = indices.empty() ? v.positions.size() : indices.size();
  if (count == 0) return;
  glEnableClientState(GL_VERTEX_ARRAY);
  glVertexPointer(3, GL_FLOAT, 0, v.positions.data());
  // GL leaves the current attribute undefined after a draw with its array; onyx's current
  // normal and colour (and texture coordinate (0, 0, 0, 1)) are given again where no array is.
  if (!v.normals.empty()) {
    glEnableClientState(GL_NORMAL_ARRAY);
    glNormalPointer(GL_FLOAT, 0, v.normals.data());
  } else {
    glDisableClientState(GL_NORMAL_ARRAY);
    glNormal3fv(glm::value_ptr(current_normal_));
  }
  if (!v.colors.empty()) {
    glEnableClientState(GL_COLOR_ARRAY);
    glColorPointer(4, GL_FLOAT, 0, v.colors.data());
  } else {
    glDisableClientState(GL_COLOR_ARRAY);
    glColor4fv(glm::value_ptr(current_color_));
  }
  if (!v.texcoords.empty()) {
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glTexCoordPointer(4, GL_FLOAT, 0, v.texcoords.data());
  } else {
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    glTexCoord4f(0.0f, 0.0f, 0.0f, 1.0f);
  }
  if (indices.empty()) glDrawArrays(mode, 0, static_cast<GLsizei>(count));
  else glDrawElements(mode, static_cast<GLsizei>(count), GL_UNSIGNED_INT, indices.data());
}
void GlExecutor::draw_triangles(const VertexInput& v, std::span<const uint32_t> indices) {
  draw(GL_TRIANGLES, v, indices);
}
void GlExecutor::draw_lines(const VertexInput& v, std::span<const uint32_t> indices) { draw(GL_LINES, v, indices); }

// ---- capture, queries, passes ----
void GlExecutor::begin_fragment_capture() { outside("the fragment_capture extension"); }
void GlExecutor::end_fragment_capture() { outside("the fragment_capture extension"); }
void GlExecutor::begin_query() {
  GLuint q = 0;
  glGenQueries(1, &q);
  active_query_ = static_cast<int>(queries_.size());
  queries_.push_back(q);
  glBeginQuery(GL_SAMPLES_PASSED, q);  // the samples that pass the stencil and depth tests: onyx's count
}
void GlExecutor::end_query() {
  glEndQuery(GL_SAMPLES_PASSED);
  active_query_ = -1;
}
void GlExecutor::query_result(int id, uint64_t recorded) {
  if (id < 0 || id >= static_cast<int>(queries_.size()))
    throw Error("query " + std::to_string(id) + " was never begun");
  GLuint got = 0;  // 32 bits: OSMesa exports no glGetQueryObjectui64v
  glGetQueryObjectuiv(queries_[static_cast<size_t>(id)], GL_QUERY_RESULT, &got);
  if (got != recorded)
    query_warnings_.push_back("query " + std::to_string(id) + " returned " + std::to_string(got) +
                              ", the recording saw " + std::to_string(recorded));
}
void GlExecutor::begin_pass(PassKind, const std::string&) {}  // GL keeps no pass records
void GlExecutor::end_pass() {}
void GlExecutor::finish() { glFinish(); }
void GlExecutor::reset_stats() {}

// ---- readbacks: the sync points of the trace, read into scratch memory ----
void GlExecutor::read_back(unsigned format, unsigned type, size_t bytes_per_pixel) {
  scratch_.resize(static_cast<size_t>(hw_.width) * hw_.height * bytes_per_pixel);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, hw_.width, hw_.height, format, type, scratch_.data());
}
void GlExecutor::read_color(int buffer) {
  if (buffer != 0) outside("colour buffer " + std::to_string(buffer) + " (GL's context has one colour buffer)");
  read_back(GL_RGBA, GL_UNSIGNED_BYTE, 4);
}
void GlExecutor::read_depth(int buffer) {
  if (buffer != 0) outside("Z buffer " + std::to_string(buffer) + " (the DZ / TZ buffer of section 3.3.1)");
  read_back(GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, 4);
}
void GlExecutor::read_stencil() { read_back(GL_STENCIL_INDEX, GL_UNSIGNED_BYTE, 1); }
// GL has no readback of the accumulation buffer: the sync point alone.
void GlExecutor::read_accum() { glFinish(); }

}  // namespace onyx::peer
