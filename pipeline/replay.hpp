// Replay of a command trace (docs/trace.md) into a new Context, optionally under another
// hardware configuration. A malformed or truncated trace, or a call the hardware cannot do,
// stops replay with an onyx::Error naming the file, the line and the call.
//
// The trace has one parser. It decodes each line into a TraceCall: the line, the call's name and
// its arguments, decoded and bound to the call, which applies them to a TraceVisitor (a method
// per call of the trace). The Context executor of replay_trace is one visitor; bench/peer's GL
// executor is another. replay_trace decodes and runs a line at a time (so a trace's first error
// is the one reported, as it always was); decode_trace decodes a whole trace once, for a caller
// that runs the same calls many times (replay_calls, or its own visitor with apply_trace_call).
#pragma once

#include <cstdint>
#include <functional>
#include <istream>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "framebuffer/memory.hpp"
#include "pipeline/context.hpp"

namespace onyx {

// A consumer of decoded trace calls: one method per call of docs/trace.md, with the arguments
// of the Context method of the same name (the trace's lines are those calls). Three differ:
// begin_query returns nothing (the id is the query's ordinal, from 0), query_result carries the
// value the recording saw, and the fragment capture's records are not the visitor's business.
class TraceVisitor {
 public:
  virtual ~TraceVisitor() = default;

  virtual void require(const Requirements& r, const std::string& technique) = 0;
  // ---- matrices ----
  virtual void matrix_mode(MatrixMode m) = 0;
  virtual void push_matrix() = 0;
  virtual void pop_matrix() = 0;
  virtual void load_identity() = 0;
  virtual void load_matrix(const glm::mat4& m) = 0;
  virtual void mult_matrix(const glm::mat4& m) = 0;
  virtual void translate(const glm::vec3& t) = 0;
  virtual void rotate(float degrees, const glm::vec3& axis) = 0;
  virtual void scale(const glm::vec3& s) = 0;
  virtual void perspective(float fovy_degrees, float aspect, float z_near, float z_far) = 0;
  virtual void ortho(float left, float right, float bottom, float top, float z_near, float z_far) = 0;
  virtual void look_at(const glm::vec3& eye, const glm::vec3& center, const glm::vec3& up) = 0;
  // ---- viewport, rasterizer ----
  virtual void viewport(int x, int y, int width, int height) = 0;
  virtual void depth_range(double z_near, double z_far) = 0;
  virtual void scissor(int x, int y, int width, int height) = 0;
  virtual void scissor_enable(bool on) = 0;
  virtual void cull_face(CullMode m) = 0;
  virtual void front_face_ccw(bool ccw) = 0;
  virtual void clip_plane(int i, const glm::vec4& plane) = 0;
  virtual void clip_plane_enable(int i, bool on) = 0;
  virtual void image_transform(const glm::dmat3& h) = 0;
  // ---- current vertex attributes, lighting ----
  virtual void color(const glm::vec4& c) = 0;
  virtual void normal(const glm::vec3& n) = 0;
  virtual void lighting_enable(bool on) = 0;
  virtual void light_enable(int i, bool on) = 0;
  virtual void light_position(int i, const glm::vec4& position) = 0;
  virtual void light_color(int i, const glm::vec4& ambient, const glm::vec4& diffuse, const glm::vec4& specular) = 0;
  virtual void light_spot(int i, const glm::vec3& direction, float exponent, float cutoff_degrees) = 0;
  virtual void light_attenuation(int i, float constant, float linear, float quadratic) = 0;
  virtual void material(MaterialFace face, const Material& m) = 0;
  virtual void light_model_ambient(const glm::vec4& c) = 0;
  virtual void light_model_local_viewer(bool on) = 0;
  virtual void light_model_two_sided(bool on) = 0;
  virtual void specular_model(SpecularModel m) = 0;
  virtual void color_material(bool on) = 0;
  virtual void per_pixel_lighting(bool on) = 0;
  // ---- texture, fog ----
  virtual void texture_image(const Texture& t) = 0;
  virtual void texture_enable(bool on) = 0;
  virtual void texture_filter(TexFilter f) = 0;
  virtual void texture_wrap(TexWrap s, TexWrap t) = 0;
  virtual void texture_env(TexEnv env, const glm::vec4& color) = 0;
  virtual void texgen(int coord, TexGenMode mode, const glm::vec4& plane) = 0;
  virtual void fog_enable(bool on) = 0;
  virtual void fog_mode(FogMode m) = 0;
  virtual void fog_range(float start, float end) = 0;
  virtual void fog_density(float d) = 0;
  virtual void fog_color(const glm::vec4& c) = 0;
  virtual void fog_plane(bool on, const glm::vec4& plane) = 0;
  // ---- depth unit ----
  virtual void depth_function(int buffer, CompareFunc f) = 0;
  virtual void depth_write(int buffer) = 0;
  virtual void depth_clear(int buffer, double value) = 0;
  virtual void copy_depth(int src, int dst) = 0;
  virtual void copy_color_to_depth(int color_buffer, int channel, int depth_buffer) = 0;
  // ---- stencil unit ----
  virtual void stencil(CompareFunc comp, uint32_t cval, ThesisStencilPass pass, uint32_t pval) = 0;
  virtual void stencil_enable(bool on) = 0;
  virtual void stencil_func(CompareFunc f, uint32_t ref, uint32_t mask) = 0;
  virtual void stencil_op(StencilOp sfail, StencilOp zfail, StencilOp zpass) = 0;
  virtual void stencil_write_mask(uint32_t mask) = 0;
  virtual void stencil_func_face(Face face, CompareFunc f, uint32_t ref, uint32_t mask) = 0;
  virtual void stencil_op_face(Face face, StencilOp sfail, StencilOp zfail, StencilOp zpass) = 0;
  virtual void two_sided_stencil(bool on) = 0;
  virtual void apply_stencil() = 0;
  // ---- colour: write mask, blend unit, buffers ----
  virtual void color_write_mask(uint32_t mask) = 0;
  virtual void color_mask(bool r, bool g, bool b, bool a) = 0;
  virtual void blend_function(BlendFactor s, BlendFactor d) = 0;
  virtual void color_blend_function(BlendFactor s, BlendFactor d) = 0;
  virtual void alpha_blend_function(BlendFactor s, BlendFactor d) = 0;
  virtual void blend_equation(BlendEquation color, BlendEquation alpha) = 0;
  virtual void blend_color(const glm::vec4& c) = 0;
  virtual void draw_buffer(int i) = 0;
  virtual void read_buffer(int i) = 0;
  virtual void fragment_depth_color(bool on) = 0;
  virtual void draw_pixels(const ColorImage& image) = 0;
  // ---- clears, accumulation ----
  virtual void clear_color(const glm::vec4& c) = 0;
  virtual void clear_depth(double value) = 0;
  virtual void clear_stencil(uint32_t value) = 0;
  virtual void clear_accum(const glm::vec4& c) = 0;
  virtual void clear(uint32_t bits) = 0;
  virtual void accumulate(AccumOp op, float value) = 0;
  // ---- draws ----
  virtual void draw_triangles(const VertexInput& v, std::span<const uint32_t> indices) = 0;
  virtual void draw_lines(const VertexInput& v, std::span<const uint32_t> indices) = 0;
  // ---- fragment capture, queries, passes ----
  virtual void begin_fragment_capture() = 0;
  virtual void end_fragment_capture() = 0;
  virtual void begin_query() = 0;
  virtual void end_query() = 0;
  virtual void query_result(int id, uint64_t recorded) = 0;
  virtual void begin_pass(PassKind kind, const std::string& label) = 0;
  virtual void end_pass() = 0;
  // ---- sync, readback, stats ----
  virtual void finish() = 0;
  virtual void reset_stats() = 0;
  virtual void read_color(int buffer) = 0;
  virtual void read_depth(int buffer) = 0;
  virtual void read_stencil() = 0;
  virtual void read_accum() = 0;
};

// One decoded line of a trace: where it is, which call, and the call with its decoded arguments,
// ready to be applied to any visitor (as often as wanted: apply does not consume the arguments).
struct TraceCall {
  size_t line = 0;   // 1-based line in the trace
  std::string name;  // the call's name, as written
  std::function<void(TraceVisitor&)> apply;
};

// A whole trace, decoded: the header's hardware configuration and every call before 'end'.
struct DecodedTrace {
  std::string name;  // what error messages call the trace ("FILE:LINE: call: ...")
  HardwareConfig hardware;
  std::vector<TraceCall> calls;
};

// Decodes a whole trace. Throws onyx::Error as replay_trace does for a malformed or truncated
// one (the header, an unknown call or argument, no 'end' line, text after it); a call the
// hardware cannot do is found only when the calls run.
// Within `budget` (unlimited by default): each line and its arrays, and a non-regular file (a
// pipe, a device) in all, as ReplayOptions::budget says.
DecodedTrace decode_trace(std::istream& in, const std::string& name, const MemoryBudget& budget = {});
DecodedTrace decode_trace_file(const std::string& path, const MemoryBudget& budget = {});

// Applies one call to a visitor. An onyx::Error the visitor throws comes back naming the trace,
// the line and the call ("FILE:LINE: call: what"), as replay_trace reports the Context's errors.
void apply_trace_call(const std::string& trace_name, const TraceCall& call, TraceVisitor& visitor);

struct ReplayOptions {
  // key=value overrides of the recorded hardware configuration (HardwareConfig::set keys).
  std::vector<std::pair<std::string, std::string>> hw_overrides;
  // Called after each end_pass line has run: the pass's ordinal (0-based, in the order the
  // passes ended), its kind and label.
  std::function<void(Context&, int ordinal, PassKind, const std::string& label)> on_pass_end;
  // The memory budget (unlimited by default; docs/trace.md "Limits"). Every line is also within
  // kMaxTraceLineBytes and its words within kMaxTraceWordBytes (pipeline/trace.hpp), whatever the
  // budget. Within it: a line no longer than what the budget leaves beside the framebuffer, a
  // call whose arrays (three copies: the call's, the Context's, its geometry stage's) fit beside
  // it too, and, from a file that is not a regular one (a pipe, a device), at most max_bytes of
  // text in all. Each is refused naming the line and the budget.
  MemoryBudget budget;
  // Called with the configuration replay is about to make its Context with, before it exists:
  // checks the framebuffer against a budget (an onyx::Error stops the replay) and returns the
  // bytes of the budget it takes (the framebuffer, the caller's outputs); the lines get the
  // rest. Unset: framebuffer_memory(config) is taken, unchecked.
  std::function<uint64_t(const HardwareConfig&)> before_context;
};

struct ReplayResult {
  std::unique_ptr<Context> context;  // the replayed Context, synced
  HardwareConfig recorded;           // the configuration in the trace's header
  HardwareConfig used;               // after overrides
  size_t lines = 0;                  // calls replayed
  // Query results that differ from the recorded ones: the technique's control flow was
  // recorded for the original hardware, so a replay under another one may draw more or less.
  std::vector<std::string> warnings;
};

ReplayResult replay_trace(std::istream& in, const std::string& name, const ReplayOptions& opt);
ReplayResult replay_trace_file(const std::string& path, const ReplayOptions& opt);

// Runs decoded calls on `ctx` with replay_trace's executor (opt.on_pass_end is called as there;
// opt.hw_overrides is not used: the caller made the Context), then syncs it (finish). Returns the
// query warnings. Throws as replay_trace does, and when the trace ends inside a pass.
std::vector<std::string> replay_calls(const DecodedTrace& trace, Context& ctx, const ReplayOptions& opt = {});

}  // namespace onyx
