// The GL side of the peer harness (bench/README.md, "The peer harness"): an onyx command trace
// run through Mesa (OSMesa: llvmpipe, or softpipe), call for call. GlExecutor is a second consumer
// of the trace's decoded calls (pipeline/replay.hpp's TraceVisitor; the Context executor is the
// first).
//
// The GL-standard subset it follows, each onyx call mapped to the GL 2.0 call (or calls) of the
// same meaning: one Z buffer; the stencil test one- and two-sided (glStencil*Separate); the
// dissertation's stencil(COMP, CVAL, PASS, PVAL) where GL can say it (REPLACE writes the reference,
// so PVAL must equal CVAL unless the compare ignores the reference); blend functions set apart
// for colour and alpha (glBlendFuncSeparate) with GL's factors, blend equations, the constant
// colour; the accumulation buffer (glAccum); per-channel colour masks; culling and facing;
// fixed-function Blinn lighting with up to 8 lights, two-sided lighting, local viewer, colour
// material (AMBIENT_AND_DIFFUSE); fog on the eye distance (GL_NV_fog_distance's EYE_RADIAL, as
// onyx); one 2D RGBA8 texture without mipmaps, texgen, the texture matrix; user clip planes;
// matrices; occlusion queries; the scissor; clears.
//
// What onyx does and GL cannot (the dissertation's extensions and onyx's own) makes the call
// throw onyx::Error("outside the GL subset: ..."); apply_trace_call prefixes the trace, line and
// call, and the harness stops with that message: Z buffers beyond the first (DZ, TZ), depth
// copies, apply_stencil (except in the one form that is a stencil clear: compare ALWAYS or NONE,
// pass REPLACE or CLEAR, which runs as glClear), a PASS VALUE GL cannot write, per-bit write
// masks within a channel, the DAxMSA and SAxMDA factors, SRC_ALPHA_SATURATE as a destination
// factor, RETURN_BLEND, a second colour buffer, draw_pixels, depth_color, color_to_depth,
// fog_plane, image_transform (other than the identity, which is off), per-pixel lighting, the
// Phong, fit-Phong and Ward specular models, shininess above GL's 128, fragment capture; and
// hardware GL's context cannot match (colour other than RGBA8, depth other than fixed24, stencil
// other than 0 or 8 bits, float accumulation, sub-pixel bits other than llvmpipe's 8).
//
// Matrices: translate, rotate, scale, perspective, ortho and look_at reach GL as the matrix
// onyx's Context builds for them (glm, in float), multiplied in by glMultMatrixf. GL has no
// perspective or look_at (they are GLU's), and glRotatef's sine and cosine are the
// implementation's: this way both sides multiply and transform with the same matrices, and what
// differs is the pipeline after them.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "pipeline/api.hpp"

namespace onyx::peer {

// The driver OSMesa loads: llvmpipe (the default) or softpipe. Selected by GALLIUM_DRIVER, and
// llvmpipe's rasterizer threads by LP_NUM_THREADS: set_mesa_environment sets both, and must run
// before the first OSMesa call (Mesa reads them once).
enum class MesaDriver : uint8_t { Llvmpipe, Softpipe };
inline constexpr EnumName<MesaDriver> kMesaDriverNames[]{{MesaDriver::Llvmpipe, "llvmpipe"},
                                                         {MesaDriver::Softpipe, "softpipe"}};
constexpr EnumNames<MesaDriver> enum_names(MesaDriver) { return {kMesaDriverNames}; }
void set_mesa_environment(MesaDriver driver, int threads);

// An OSMesa context and its framebuffer: RGBA8 colour, a 24-bit Z buffer with 8 stencil bits, a
// 16-bit accumulation buffer, current from construction to destruction (one at a time).
class MesaContext {
 public:
  MesaContext(int width, int height);  // throws onyx::Error
  ~MesaContext();
  MesaContext(const MesaContext&) = delete;
  MesaContext& operator=(const MesaContext&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  std::string renderer() const;  // GL_RENDERER, GL_VERSION

  // The buffers read back as onyx's Context reads its own: rows bottom to top, RGBA8 (R in byte
  // 0), the Z buffer as its stored 24-bit values, the stencil values.
  ColorImage read_color() const;
  DepthImage read_depth() const;
  StencilImage read_stencil() const;

 private:
  int width_, height_;
  void* context_ = nullptr;  // OSMesaContext
  std::vector<uint8_t> buffer_;
};

// Runs decoded trace calls on the current GL context (a MesaContext) under the trace's hardware.
class GlExecutor final : public TraceVisitor {
 public:
  // Throws onyx::Error when the hardware is one GL cannot follow, or is not the context's size.
  GlExecutor(const HardwareConfig& hw, const MesaContext& gl);

  // Every GL state to the defaults of a new onyx Context, every buffer to a new Context's
  // contents (colour 0, Z 1, stencil 0, accumulation 0), and synced: as if the context were new.
  void reset();
  // After a call: a GL error the call raised, as onyx::Error (GL reports errors, it does not throw).
  void check_gl_error() const;
  // Queries whose GL result differed from the value the recording saw (the recording's control
  // flow is replayed as recorded).
  const std::vector<std::string>& query_warnings() const { return query_warnings_; }

  void require(const Requirements& r, const std::string& technique) override;
  void matrix_mode(MatrixMode m) override;
  void push_matrix() override;
  void pop_matrix() override;
  void load_identity() override;
  void load_matrix(const glm::mat4& m) override;
  void mult_matrix(const glm::mat4& m) override;
  void translate(const glm::vec3& t) override;
  void rotate(float degrees, const glm::vec3& axis) override;
  void scale(const glm::vec3& s) override;
  void perspective(float fovy, float aspect, float zn, float zf) override;
  void ortho(float l, float r, float b, float t, float zn, float zf) override;
  void look_at(const glm::vec3& eye, const glm::vec3& center, const glm::vec3& up) override;
  void viewport(int x, int y, int w, int h) override;
  void depth_range(double zn, double zf) override;
  void scissor(int x, int y, int w, int h) override;
  void scissor_enable(bool on) override;
  void cull_face(CullMode m) override;
  void front_face_ccw(bool ccw) override;
  void clip_plane(int i, const glm::vec4& plane) override;
  void clip_plane_enable(int i, bool on) override;
  void image_transform(const glm::dmat3& h) override;
  void color(const glm::vec4& c) override;
  void normal(const glm::vec3& n) override;
  void lighting_enable(bool on) override;
  void light_enable(int i, bool on) override;
  void light_position(int i, const glm::vec4& p) override;
  void light_color(int i, const glm::vec4& a, const glm::vec4& d, const glm::vec4& s) override;
  void light_spot(int i, const glm::vec3& d, float exponent, float cutoff) override;
  void light_attenuation(int i, float k0, float k1, float k2) override;
  void material(MaterialFace face, const Material& m) override;
  void light_model_ambient(const glm::vec4& c) override;
  void light_model_local_viewer(bool on) override;
  void light_model_two_sided(bool on) override;
  void specular_model(SpecularModel m) override;
  void color_material(bool on) override;
  void per_pixel_lighting(bool on) override;
  void texture_image(const Texture& t) override;
  void texture_enable(bool on) override;
  void texture_filter(TexFilter f) override;
  void texture_wrap(TexWrap s, TexWrap t) override;
  void texture_env(TexEnv env, const glm::vec4& c) override;
  void texgen(int coord, TexGenMode mode, const glm::vec4& plane) override;
  void fog_enable(bool on) override;
  void fog_mode(FogMode m) override;
  void fog_range(float start, float end) override;
  void fog_density(float d) override;
  void fog_color(const glm::vec4& c) override;
  void fog_plane(bool on, const glm::vec4& plane) override;
  void depth_function(int buffer, CompareFunc f) override;
  void depth_write(int buffer) override;
  void depth_clear(int buffer, double value) override;
  void copy_depth(int src, int dst) override;
  void copy_color_to_depth(int color_buffer, int channel, int depth_buffer) override;
  void stencil(CompareFunc comp, uint32_t cval, ThesisStencilPass pass, uint32_t pval) override;
  void stencil_enable(bool on) override;
  void stencil_func(CompareFunc f, uint32_t ref, uint32_t mask) override;
  void stencil_op(StencilOp sfail, StencilOp zfail, StencilOp zpass) override;
  void stencil_write_mask(uint32_t mask) override;
  void stencil_func_face(Face face, CompareFunc f, uint32_t ref, uint32_t mask) override;
  void stencil_op_face(Face face, StencilOp sfail, StencilOp zfail, StencilOp zpass) override;
  void two_sided_stencil(bool on) override;
  void apply_stencil() override;
  void color_write_mask(uint32_t mask) override;
  void color_mask(bool r, bool g, bool b, bool a) override;
  void blend_function(BlendFactor s, BlendFactor d) override;
  void color_blend_function(BlendFactor s, BlendFactor d) override;
  void alpha_blend_function(BlendFactor s, BlendFactor d) override;
  void blend_equation(BlendEquation color, BlendEquation alpha) override;
  void blend_color(const glm::vec4& c) override;
  void draw_buffer(int i) override;
  void read_buffer(int i) override;
  void fragment_depth_color(bool on) override;
  void draw_pixels(const ColorImage& image) override;
  void clear_color(const glm::vec4& c) override;
  void clear_depth(double value) override;
  void clear_stencil(uint32_t value) override;
  void clear_accum(const glm::vec4& c) override;
  void clear(uint32_t bits) override;
  void accumulate(AccumOp op, float value) override;
  void draw_triangles(const VertexInput& v, std::span<const uint32_t> indices) override;
  void draw_lines(const VertexInput& v, std::span<const uint32_t> indices) override;
  void begin_fragment_capture() override;
  void end_fragment_capture() override;
  void begin_query() override;
  void end_query() override;
  void query_result(int id, uint64_t recorded) override;
  void begin_pass(PassKind kind, const std::string& label) override;
  void end_pass() override;
  void finish() override;
  void reset_stats() override;
  void read_color(int buffer) override;
  void read_depth(int buffer) override;
  void read_stencil() override;
  void read_accum() override;

 private:
  void apply_stencil_state();
  void apply_blend_state();
  void set_material(MaterialFace face, const Material& m);
  void draw(unsigned mode, const VertexInput& v, std::span<const uint32_t> indices);
  void read_back(unsigned format, unsigned type, size_t bytes_per_pixel);

  HardwareConfig hw_;
  // The onyx state GL's calls are made from (what GL cannot hold as onyx does).
  StencilState stencil_;
  BlendState blend_;
  bool depth_write_ = true;
  double clear_depth_ = 1.0;
  uint32_t clear_stencil_ = 0;
  glm::vec4 clear_accum_{0.0f};
  glm::vec4 current_color_{1.0f};
  glm::vec3 current_normal_{0.0f, 0.0f, 1.0f};
  Material front_, back_;  // restored when colour material is turned off (GL's tracking changes them)
  unsigned texture_ = 0;   // the texture object
  std::vector<unsigned> queries_;
  int active_query_ = -1;
  std::vector<std::string> query_warnings_;
  std::vector<uint8_t> scratch_;  // readbacks the trace asks for
};

}  // namespace onyx::peer
