// The Context: the GL-like API of the emulated extended pipeline. Techniques use only this
// (DESIGN.md rule 1). State calls mirror the dissertation's IRIS GL calls (README table);
// draws and full-screen operations are recorded into a command list, binned to tiles, and run
// per tile at a sync point (a readback, a query result, stats, finish).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "framebuffer/config.hpp"
#include "framebuffer/enum_names.hpp"
#include "framebuffer/state.hpp"
#include "pipeline/stats.hpp"
#include "raster/capture.hpp"
#include "raster/fog.hpp"
#include "raster/lighting.hpp"
#include "raster/texture.hpp"

namespace onyx {

// The units' implementation stays behind the API (DESIGN.md: code above pipeline/ sees only the
// vocabulary): the buffers, the rasterizer's setup and the shading snapshot are opaque here.
class FrameBuffers;
class ThreadPool;
class TraceWriter;
struct RasterSetup;

enum class MatrixMode : uint8_t { ModelView, Projection, Texture };
inline constexpr EnumName<MatrixMode> kMatrixModeNames[]{
    {MatrixMode::ModelView, "modelview"}, {MatrixMode::Projection, "projection"}, {MatrixMode::Texture, "texture"}};
constexpr EnumNames<MatrixMode> enum_names(MatrixMode) { return {kMatrixModeNames}; }

enum class MaterialFace : uint8_t { Front, Back, FrontAndBack };
inline constexpr EnumName<MaterialFace> kMaterialFaceNames[]{
    {MaterialFace::Front, "front"}, {MaterialFace::Back, "back"}, {MaterialFace::FrontAndBack, "front_and_back"}};
constexpr EnumNames<MaterialFace> enum_names(MaterialFace) { return {kMaterialFaceNames}; }

// Vertex arrays of one draw. positions is required; the others are optional (empty) or have
// one entry per position.
struct VertexInput {
  std::span<const glm::vec3> positions;
  std::span<const glm::vec3> normals;
  std::span<const glm::vec4> colors;     // empty: the current colour
  std::span<const glm::vec4> texcoords;  // (s, t, r, q)
};

// The viewport's and the scissor's origin lie in [-kMaxWindowOrigin, kMaxWindowOrigin]: twice the
// largest framebuffer, as GL's smallest VIEWPORT_BOUNDS_RANGE for its viewport size.
inline constexpr int kMaxWindowOrigin = 2 * HardwareConfig::kMaxDimension;

// Clear targets (bitwise or).
enum ClearBits : uint32_t {
  kClearColor = 1u,  // the current draw buffer
  kClearDepth = 2u,  // every configured Z buffer (depth_clear clears one)
  kClearStencil = 4u,
  kClearAccum = 8u,
};

// What a technique needs of the hardware; Context::require checks it before rendering.
struct Requirements {
  int depth_buffers = 1;
  int stencil_bits = 0;
  int color_buffers = 1;
  bool accumulation = false;
  bool float_color = false;  // RGBA32F colour buffers (sums above 1, depths as colours)
};

// Throws onyx::Error "TECHNIQUE needs WHAT; the hardware configuration is: ..." when `hw` falls
// short of `r` (Context::require's check, for a configuration before its Context exists).
void check_requirements(const HardwareConfig& hw, const Requirements& r, const std::string& technique);

struct ColorImage {  // a colour buffer read back: RGBA, rows bottom to top
  int width = 0, height = 0;
  ColorFormat format = ColorFormat::RGBA8;
  std::vector<uint8_t> rgba8;  // 4 bytes per pixel (RGBA8)
  std::vector<float> rgba32f;  // 4 floats per pixel (RGBA32F)
  const void* data() const;
  size_t bytes() const;
};

struct DepthImage {
  int width = 0, height = 0;
  DepthFormat format = DepthFormat::Fixed24;
  std::vector<uint32_t> values;  // raw stored values
  double unit(size_t i) const;   // value in [0, 1]
};

struct StencilImage {
  int width = 0, height = 0;
  int bits = 0;
  std::vector<uint16_t> values;
};

struct AccumImage {  // the accumulation buffer read back: 4 values per pixel
  int width = 0, height = 0;
  AccumFormat format = AccumFormat::Int16;
  std::vector<int16_t> raw16;  // Int16: stored values (v * 32767)
  std::vector<float> values;   // every format: the values as numbers (raw / 32767 for Int16)
};

// One pixel of every allocated buffer (Context::read_pixel): what a frame debugger's pixel
// inspector shows. Unallocated buffers are absent (has_* false, values 0).
struct PixelValues {
  static constexpr int kMaxBuffers = 4;
  bool has_color[kMaxBuffers] = {};
  float color[kMaxBuffers][4] = {};  // RGBA8 as v / 255
  bool has_depth[kMaxBuffers] = {};
  uint32_t depth_raw[kMaxBuffers] = {};  // stored value
  double depth[kMaxBuffers] = {};        // in [0, 1]
  bool has_stencil = false;
  uint16_t stencil = 0;
  bool has_accum = false;
  float accum[4] = {};
};

class Context {
 public:
  static constexpr int kNoBuffer = -1;

  explicit Context(const HardwareConfig& hw);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const HardwareConfig& config() const { return hw_; }
  // Throws onyx::Error naming `technique` and what is missing.
  void require(const Requirements& r, const std::string& technique) const;
  static std::vector<std::string> extensions();

  // ---- matrices ----
  void matrix_mode(MatrixMode m);
  void push_matrix();
  void pop_matrix();
  void load_identity();
  void load_matrix(const glm::mat4& m);
  void mult_matrix(const glm::mat4& m);
  void translate(const glm::vec3& t);
  void rotate(float degrees, const glm::vec3& axis);
  void scale(const glm::vec3& s);
  void perspective(float fovy_degrees, float aspect, float z_near, float z_far);
  void ortho(float left, float right, float bottom, float top, float z_near, float z_far);
  void look_at(const glm::vec3& eye, const glm::vec3& center, const glm::vec3& up);
  const glm::mat4& matrix(MatrixMode m) const;

  // ---- viewport, rasterizer ----
  void viewport(int x, int y, int width, int height);
  void depth_range(double z_near, double z_far);
  void scissor(int x, int y, int width, int height);
  void scissor_enable(bool on);
  void cull_face(CullMode m);
  void front_face_ccw(bool ccw);
  // User clip plane i (a, b, c, d): kept where a x + b y + c z + d w >= 0. As in GL, the plane
  // is given in the coordinates of the modelview matrix current when it is specified (identity:
  // eye space) and stored in eye space, transformed by that matrix's inverse.
  void clip_plane(int i, const glm::vec4& plane);
  void clip_plane_enable(int i, bool on);
  // Named extension "image_transform" (section 3.2, appendix A): a 2D projective map of window
  // coordinates after projection, with depth kept. Refraction warps the image seen from the
  // virtual viewpoint so that the refracting face's quadrilateral lands on its quadrilateral in
  // the normal image ("inserted directly at the end of the rendering pipeline"). h maps window
  // coordinates (pixels, (0, 0) at the bottom left, y up), column vectors, glm's h[column][row]:
  // (x', y', w') = h (x, y, 1), and the point lands at (x'/w', y'/w'); w' is its w_h. Doubles, so
  // a map solved from four point pairs is used as solved. Every entry must be finite. It is state:
  // every later draw_triangles and draw_lines goes through it until it is changed; a positive
  // multiple of the identity (the default) turns it off, and then every bit is as if it had never
  // been called. In detail (docs/arithmetic.md):
  // - Positions: each vertex's window position is mapped before snapping; snapping, the top-left
  //   rule, the edge functions, facing and culling act on the mapped positions. A mirroring h
  //   (det < 0) flips the facing: the window-space winding is what the hardware sees.
  // - Depth is kept: every point of a primitive gets the window depth it has without the map
  //   (depth range included). In the mapped screen depth is no longer affine; z/w_h and 1/w_h
  //   are, and the depth unit gets their ratio, one division per fragment (the same bits for every
  //   tile size, thread count and vertex rotation).
  // - Attributes stay perspective-correct: the weight 1/w_c of a vertex becomes 1/(w_c w_h).
  // - Clipping: first in clip space exactly as without the map (near, far, the user clip planes,
  //   the guard band about the untransformed viewport). What is visible is decided in the mapped
  //   window: the image is cut to the viewport and the scissor there, so geometry outside the
  //   viewport that h brings into it is drawn, as if h were part of the projection. Then, in
  //   double, two more clips: the horizon, keeping w_h = a x + b y + c >= 2^-20 |(a, b)| (h scaled
  //   to its largest entry in [1/2, 1)), i.e. 2^-20 pixel on the visible side of the line w_h = 0
  //   (an affine h, a = b = 0, keeps everything iff c > 0), so nothing at or beyond the horizon is
  //   drawn (h and -h differ: -h keeps what h drops); and the guard band about the viewport in
  //   the mapped window (kGuardBandPixels), so snapped coordinates stay in range for any h. An h
  //   with w_h = 0 everywhere (h = 0 too) draws nothing.
  // - Lines stay one pixel wide in the mapped window.
  // Counted as setup.image_transformed, per primitive that reaches the map.
  void image_transform(const glm::dmat3& h);
  const glm::dmat3& image_transform_matrix() const { return image_transform_; }

  // ---- current vertex attributes ----
  void color(const glm::vec4& c);
  void normal(const glm::vec3& n);  // used by draws without normals

  // ---- lighting: the geometry stage's Gouraud Phong/Blinn (section 6.2; raster/lighting.hpp) ----
  // Positions and spot directions are transformed by the modelview current at the call, as in
  // GL. Shininess is clamped to the hardware's max_shininess.
  void lighting_enable(bool on);
  void light_enable(int i, bool on);
  void light_position(int i, const glm::vec4& position);  // w = 0: directional
  void light_color(int i, const glm::vec4& ambient, const glm::vec4& diffuse, const glm::vec4& specular);
  void light_spot(int i, const glm::vec3& direction, float exponent, float cutoff_degrees);
  void light_attenuation(int i, float constant, float linear, float quadratic);
  void material(MaterialFace face, const Material& m);
  void light_model_ambient(const glm::vec4& c);
  void light_model_local_viewer(bool on);
  void light_model_two_sided(bool on);
  void specular_model(SpecularModel m);
  // GL's colour material (AMBIENT_AND_DIFFUSE): the vertex colour (or the current colour)
  // stands for the material's ambient and diffuse colour, alpha included, on both faces.
  void color_material(bool on);
  // Named extension "per_pixel_lighting": the equation per fragment, not per vertex.
  void per_pixel_lighting(bool on);
  const LightingState& lighting() const { return lighting_; }

  // ---- texture: one 2D RGBA8 texture unit (raster/texture.hpp), projective coordinates ----
  void texture_image(const Texture& t);  // copies the texels; validates the size
  void texture_enable(bool on);
  void texture_filter(TexFilter f);
  void texture_wrap(TexWrap s, TexWrap t);
  void texture_env(TexEnv env, const glm::vec4& color);
  // Texgen for coordinate i (0..3 = s, t, r, q). EyeLinear planes are transformed by the inverse
  // of the modelview current at the call (as GL); ObjectLinear planes are kept as given.
  void texgen(int coord, TexGenMode mode, const glm::vec4& plane);

  // ---- fog: linear, exp, exp2 on the eye distance |eye position| (raster/fog.hpp) ----
  void fog_enable(bool on);
  void fog_mode(FogMode m);
  void fog_range(float start, float end);
  void fog_density(float d);
  void fog_color(const glm::vec4& c);
  // Named extension "fog_plane" (section 3.4 asks for "a more versatile fog function supporting a
  // general linear transform"): while on, the fog coordinate of a vertex is its signed distance
  // a x + b y + c z + d w from the plane (a, b, c, d) instead of its eye distance; the plane is
  // given like a clip plane, in the coordinates of the modelview matrix current at the call, and
  // stored in eye space. Linear in eye space, so the perspective-correct interpolation is exact
  // across a triangle. Translucency fogs from a refracting plane with it.
  void fog_plane(bool on, const glm::vec4& plane);

  // ---- depth unit (section 3.3.1) ----
  void depth_function(int buffer, CompareFunc f);  // zfunction(buf, F)
  void depth_write(int buffer);                    // zwrite(buf); kNoBuffer = none
  void depth_clear(int buffer, double value);      // zclear(buf, v): 0 = ZMIN, 1 = ZMAX
  void copy_depth(int src, int dst);               // a Z buffer copy (counted)
  // Named extension "color_to_depth": channel `channel` (0..3 = R, G, B, A) of colour buffer
  // `color_buffer` converted to the Z buffer's format by the depth unit's own quantizer (a value
  // outside [0, 1] clamps, NaN gives 0; an RGBA8 channel c is the value c / 255) and stored in Z
  // buffer `depth_buffer`, over the screen cut by the scissor. Counted as a copy
  // (fullscreen.copy_ops, copy_pixels). With an RGBA32F colour buffer holding depths written by
  // depth_color, the round trip is exact for fixed16, fixed24 and float32 Z buffers (every value:
  // tests/extensions_test.cpp). For fixed32 it is not: a float keeps 24 bits, so a value comes
  // back within 2^7 steps of 2^-32 (within 2^-25). Through an RGBA8 colour buffer the depth keeps
  // only 8 bits (a value comes back within 1/510 of where it was), for every Z format.
  void copy_color_to_depth(int color_buffer, int channel, int depth_buffer);
  int depth_write_buffer() const;

  // ---- stencil unit ----
  // The dissertation's form stencil(COMP, CVAL, PASS, PVAL) (section 2.3): enables the test;
  // the stored value is compared with CVAL ("stored COMP CVAL"); PASS is applied with PVAL
  // where both the stencil and depth tests pass, the value is kept elsewhere. INC and DEC step
  // by one and saturate; CLEAR writes 0; NONE as COMP always passes.
  void stencil(CompareFunc comp, uint32_t cval, ThesisStencilPass pass, uint32_t pval);
  // GL's form. face: Front, Back, or both (the default) — separate faces are the two_sided
  // extension and take effect when two_sided_stencil(true).
  void stencil_enable(bool on);
  void stencil_func(CompareFunc f, uint32_t ref, uint32_t mask);
  void stencil_op(StencilOp sfail, StencilOp zfail, StencilOp zpass);
  void stencil_write_mask(uint32_t mask);
  void stencil_func_face(Face face, CompareFunc f, uint32_t ref, uint32_t mask);
  void stencil_op_face(Face face, StencilOp sfail, StencilOp zfail, StencilOp zpass);
  void two_sided_stencil(bool on);  // named extension "two_sided_stencil"
  void apply_stencil();             // applystencil(): the stencil operation over the screen

  // ---- colour: write mask and blend unit ----
  void color_write_mask(uint32_t mask);  // wmpack(mask): per bit, byte 0 = R .. byte 3 = A
  void color_mask(bool r, bool g, bool b, bool a);
  void blend_function(BlendFactor s, BlendFactor d);        // blendfunction
  void color_blend_function(BlendFactor s, BlendFactor d);  // cblendfunction
  void alpha_blend_function(BlendFactor s, BlendFactor d);  // ablendfunction
  void blend_equation(BlendEquation color, BlendEquation alpha);
  void blend_color(const glm::vec4& c);
  void draw_buffer(int i);
  void read_buffer(int i);
  // Named extension "depth_color": while on, every fragment's colour is replaced, before the
  // blend unit, by (z, z, z, z), z its window depth exactly as the depth unit sees it (the
  // quantized value back in [0, 1], rounded once to float). With an RGBA32F colour buffer
  // cleared to (1, 1, 1, 0) and blend_equation(Min, Max) one pass gives every pixel's nearest
  // depth in R, G, B and farthest in A (dual depth peeling's min-max pass).
  void fragment_depth_color(bool on);

  // GL 1.0's glDrawPixels at the window origin into the current draw buffer: `image` must have
  // the framebuffer's size and the colour format (a read_color image has). Written through the
  // colour write mask and the scissor only: no blending, no depth or stencil test, no
  // fragments. Counted as fullscreen.draw_pixels_ops and draw_pixels_pixels.
  void draw_pixels(const ColorImage& image);

  // ---- clears ----
  void clear_color(const glm::vec4& c);
  void clear_depth(double value);  // the value kClearDepth writes
  void clear_stencil(uint32_t value);
  void clear_accum(const glm::vec4& c);
  void clear(uint32_t bits);

  // ---- accumulation unit: accbuf(op) ----
  // ACCUMULATE and LOAD read the read buffer; RETURN and RETURN_BLEND write the draw buffer
  // (RETURN_BLEND through the current blend function: the proposed extension of 3.3.1).
  void accumulate(AccumOp op, float value = 1.0f);

  // ---- draws ----
  void draw_triangles(const VertexInput& v, std::span<const uint32_t> indices = {});
  void draw_lines(const VertexInput& v, std::span<const uint32_t> indices = {});

  // ---- queries: occlusion counter ("something was drawn") ----
  int begin_query();
  void end_query();
  uint64_t query_result(int id);  // syncs if needed

  // ---- fragment capture: named extension "fragment_capture" ----
  // Between begin and end, every fragment of a draw that passes all the fragment tests (the
  // scissor, the stencil test, every tested Z buffer) is recorded as a CapturedFragment
  // (raster/capture.hpp): its pixel, its depth as the depth unit saw it (the quantized value and
  // that value back in [0, 1]), its colour as it enters the blend unit (float, after texture,
  // fog and lighting, and after the depth_color replacement), the ordinal of its draw call since
  // begin (from 0; every accepted draw_triangles / draw_lines call counts, even an empty one),
  // the index of its triangle or line within that draw, and its facing. Processing is otherwise
  // unchanged: the fragments are blended and written as usual (set the masks to write nothing).
  // Full-screen operations (clear, apply_stencil, accumulate, copies, draw_pixels) make no
  // fragments. end returns the records sorted by (y, x) and, at one pixel, in submission order
  // (draw, primitive): the same for every tile size and thread count. Captures do not nest;
  // end without begin is an error. Counted as capture.fragments. In a trace both calls are
  // lines; replay runs them and discards the records.
  void begin_fragment_capture();
  std::vector<CapturedFragment> end_fragment_capture();
  bool capturing_fragments() const;

  // ---- passes ----
  void begin_pass(PassKind kind, std::string label);
  void end_pass();

  // ---- trace (docs/trace.md) ----
  // Records the hardware configuration, then every later call, one line each, into `out`
  // (which must outlive the recording) until stop_trace.
  void start_trace(std::ostream& out);
  void stop_trace();
  bool tracing() const { return trace_ != nullptr; }

  // ---- sync, readback, stats ----
  void finish();
  ColorImage read_color(int buffer);
  DepthImage read_depth(int buffer);
  StencilImage read_stencil();
  AccumImage read_accum();
  // Pixel (x, y) (window coordinates, row 0 at the bottom) of every allocated buffer, synced; not
  // recorded in a trace (an inspection, not a command). Throws onyx::Error outside the frame.
  PixelValues read_pixel(int x, int y);
  FrameStats stats();
  void reset_stats();
  bool has_color_buffer(int i) const;
  bool has_depth_buffer(int i) const;
  bool has_stencil_buffer() const;
  bool has_accum_buffer() const;

 private:
  struct DrawState;  // the fragment and shading state a draw snapshots (context.cpp)
  struct Command;
  struct Impl;
  struct TraceScope;

  // Viewport and scissor origins lie in [-kMaxWindowOrigin, kMaxWindowOrigin].
  static void check_origin(const char* call, int x, int y);
  void check_depth_buffer(const char* call, int buffer) const;
  void check_stencil(const char* call) const;
  void check_color_buffer(const char* call, int buffer) const;
  void check_accum(const char* call) const;
  void set_blend_factors(const char* call, BlendChannel& channel, BlendFactor s, BlendFactor d);
  // The current matrix times m, the matrix `call` made; a non-finite m is refused naming the call.
  void multiply_top(const char* call, const glm::mat4& m);
  const RasterSetup& raster_setup();
  Rect screen_region() const;
  int current_state_index();
  int current_pass();
  void push_command(Command&& cmd);
  void draw(const char* call, const VertexInput& v, std::span<const uint32_t> indices, bool lines);
  void run_geometry();
  void bin_commands();
  void flush();

  HardwareConfig hw_;
  std::unique_ptr<FrameBuffers> fb_;
  std::unique_ptr<ThreadPool> pool_;
  std::unique_ptr<Impl> impl_;

  std::unique_ptr<DrawState> state_;
  bool state_dirty_ = true;
  MatrixMode matrix_mode_ = MatrixMode::ModelView;
  std::vector<glm::mat4> stacks_[3];
  glm::vec4 current_color_{1, 1, 1, 1};
  glm::vec3 current_normal_{0, 0, 1};
  LightingState lighting_;
  uint64_t lighting_version_ = 0;  // counts the changes of lighting_ (a recorded draw's snapshot is reused until one)
  bool color_material_ = false;
  bool depth_color_ = false;
  TextureState texture_;
  std::shared_ptr<const Texture> texture_image_;
  TexGenState texgen_;
  FogState fog_;
  bool fog_plane_on_ = false;
  glm::vec4 fog_plane_{0.0f};
  template <typename F>
  void change_lighting(const char* call, F&& change);
  glm::vec4 clear_color_{0, 0, 0, 0};
  double clear_depth_ = 1.0;
  uint32_t clear_stencil_ = 0;
  glm::vec4 clear_accum_{0, 0, 0, 0};
  int read_buffer_ = 0;
  std::unique_ptr<RasterSetup> raster_;
  bool raster_dirty_ = true;
  Rect viewport_;
  glm::vec4 clip_planes_[HardwareConfig::kMaxClipPlanes];
  uint32_t clip_enabled_ = 0;
  glm::dmat3 image_transform_{1.0};
  std::unique_ptr<TraceWriter> trace_;
  mutable int trace_depth_ = 0;
};

// Process-wide allocator settings for a program whose frames allocate and free large command
// lists and buffers (glibc's malloc): freed memory stays mapped and is reused instead of going
// back to the kernel and being faulted in again page by page, which in a virtual machine costs
// microseconds a page (docs/decisions.md, "Speed"). A program calls it once, first thing; the
// library never calls it itself. Without glibc it changes only the plane store: freed large planes
// are kept for reuse (framebuffer/buffers.hpp keep_freed_planes).
void keep_freed_memory_mapped();

// RAII pass scope.
class PassScope {
 public:
  PassScope(Context& ctx, PassKind kind, std::string label) : ctx_(ctx) { ctx_.begin_pass(kind, std::move(label)); }
  ~PassScope() { ctx_.end_pass(); }
  PassScope(const PassScope&) = delete;
  PassScope& operator=(const PassScope&) = delete;

 private:
  Context& ctx_;
};

}  // namespace onyx
