#include "pipeline/context.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <cmath>
#include <deque>
#include <new>
#include <optional>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>

#include "framebuffer/buffers.hpp"
#include "framebuffer/error.hpp"
#include "framebuffer/fragment_ops.hpp"
#include "framebuffer/units.hpp"
#include "pipeline/trace.hpp"
#include "raster/clip.hpp"
#include "raster/rasterize.hpp"
#include "raster/setup.hpp"
#include "raster/thread_pool.hpp"

namespace onyx {

// ---- images ----
const void* ColorImage::data() const {
  return format == ColorFormat::RGBA8 ? static_cast<const void*>(rgba8.data())
                                      : static_cast<const void*>(rgba32f.data());
}
size_t ColorImage::bytes() const {
  return format == ColorFormat::RGBA8 ? rgba8.size() : rgba32f.size() * sizeof(float);
}
double DepthImage::unit(size_t i) const { return depth_to_unit(values[i], format); }

// The pass records of a frame, in chunks of plane memory (a huge page, populated at once):
// a frame of 20,000 tiny passes would otherwise take a page fault every few records (the
// counters make a record about 400 bytes). Records never move; clear() keeps the chunks for the
// next frame.
class PassLog {
 public:
  PassLog() = default;
  PassLog(const PassLog&) = delete;
  PassLog& operator=(const PassLog&) = delete;
  ~PassLog() {
    clear();
    for (PassRecord* c : chunks_) free_plane(c, kChunkBytes);
  }
  size_t size() const { return size_; }
  PassRecord& operator[](size_t i) { return chunks_[i / kChunk][i % kChunk]; }
  const PassRecord& operator[](size_t i) const { return chunks_[i / kChunk][i % kChunk]; }
  void emplace_back(PassKind kind, std::string&& label, int depth) {
    if (size_ == chunks_.size() * kChunk) {
      chunks_.push_back(static_cast<PassRecord*>(allocate_plane(kChunkBytes)));
    }
    PassRecord* r = new (&(*this)[size_]) PassRecord;  // counters zeroed in place, once
    r->kind = kind;
    r->label = std::move(label);
    r->depth = depth;
    ++size_;
  }
  void clear() {
    for (size_t i = 0; i < size_; ++i) (*this)[i].~PassRecord();
    size_ = 0;
  }

 private:
  static constexpr size_t kChunk = (size_t{2} << 20) / sizeof(PassRecord);  // a huge page's worth
  static constexpr size_t kChunkBytes = kChunk * sizeof(PassRecord);
  std::vector<PassRecord*> chunks_;
  size_t size_ = 0;
};

// ---- recorded commands ----
struct Context::Command {
  enum class Type : uint8_t { Draw, Clear, ApplyStencil, Accum, CopyDepth, ColorToDepth, DrawPixels };
  Type type = Type::Draw;
  int pass = 0;    // batch-local pass slot
  int query = -1;  // batch-local query slot
  uint32_t state = 0;
  uint32_t tri_begin = 0, tri_end = 0;
  Rect rect;
  ClearRequest clear;
  StencilState stencil;
  AccumRequest accum;
  int src = 0, dst = 0;
  int channel = 0;                          // ColorToDepth
  std::shared_ptr<const ColorImage> image;  // DrawPixels
  uint32_t color_write_mask = 0xFFFFFFFFu;  // DrawPixels
  int capture = -1;                         // Draw under fragment_capture: its draw ordinal since begin
};

struct Context::DrawState {
  FragmentState fs;
  ShadeState shade;
};

int Context::depth_write_buffer() const { return state_->fs.depth.write; }

namespace {
// A tile's results at a sync: the counters of each run of consecutive commands of one pass, the
// occlusion counts of the queries it adds to and its captured fragments; only what the tile
// touched, so the cost is its work.
struct PassRun {
  int pass;
  UnitCounters c;
};
struct TileResult {
  std::vector<PassRun> runs;
  std::vector<std::pair<int, uint64_t>> queries;
  std::vector<CapturedFragment> captured;
};

// One part of a large draw's geometry stage: its triangles, their primitives, its counters.
struct GeometryPart {
  TriangleStore store;
  std::vector<uint32_t> prim;
  UnitCounters c;
  std::vector<PassRun> runs;        // recorded draws: the counters per pass, run by run
  std::vector<uint32_t> draw_tris;  // recorded draws: each one's triangles
  void clear() {                    // for reuse, its memory kept
    store.clear();
    prim.clear();
    c = UnitCounters{};
    runs.clear();
    draw_tris.clear();
  }
};

// Room for `size` elements in vec, growing geometrically: a run of tiny draws stays linear, and
// a large draw into a fresh batch does not grow the store by copying it a dozen times.
template <typename Vec>
void reserve_geometric(Vec& vec, size_t size) {
  if (vec.capacity() < size) vec.reserve(std::max(2 * vec.capacity(), size));
}

// A run of a batch's triangles held in one store: the batch's triangles first .. first + count
// - 1 are the store's (and prim's) local .. local + count - 1.
struct Segment {
  uint32_t first = 0, count = 0;
  const TriangleStore* store = nullptr;
  const std::vector<uint32_t>* prim = nullptr;
  uint32_t local = 0;
};

// What the geometry stage reads besides the vertices: a draw's snapshot of the Context's
// transform, lighting, texgen, fog, clip and raster state.
struct GeometryState {
  glm::mat4 mv{1.0f}, mvp{1.0f}, tex{1.0f};
  glm::mat3 nm{1.0f};
  bool lit = false, per_pixel = false, two_sided = false, color_material = false;
  bool texture = false, fog = false, fog_plane_on = false;
  glm::vec4 fog_plane{0.0f}, color{1.0f};
  glm::vec3 normal{0.0f, 0.0f, 1.0f};
  uint32_t clip_enabled = 0;
  glm::vec4 clip_planes[kMaxUserClipPlanes];
  TexGenState texgen;
  int lighting = -1;  // a recorded draw lit per vertex: its Impl::rec_lightings entry
  RasterSetup rs;
};

// A draw's vertices: the caller's arrays, or a recorded draw's copies.
struct VertexSource {
  const glm::vec3* positions = nullptr;
  const glm::vec3* normals = nullptr;  // nullptr: the current normal
  const glm::vec4* colors = nullptr;   // nullptr: the current colour
  const glm::vec4* texcoords = nullptr;
  const uint32_t* indices = nullptr;  // nullptr: not indexed
};

// The clip position and the user clip distances of object position p (w = 1) into out.
void clip_position(const GeometryState& g, const glm::vec4& p, ClipVertex& out) {
  const glm::vec4 clip = g.mvp * p;
  out.pos[0] = clip.x;
  out.pos[1] = clip.y;
  out.pos[2] = clip.z;
  out.pos[3] = clip.w;
  if (g.clip_enabled) {
    const glm::vec4 eye = g.mv * p;
    for (int k = 0; k < kMaxUserClipPlanes; ++k)
      out.clip[k] = (g.clip_enabled & (1u << k)) ? glm::dot(g.clip_planes[k], eye) : 0.0f;
  } else {
    for (float& d : out.clip) d = 0.0f;
  }
}

// Vertices first .. first + n - 1 of v into to[0 .. n - 1]: transform, clip distances, texgen,
// fog coordinate and lighting (lit: the lighting when g lights per vertex). Reads its arguments
// only, so any thread may run any part of any draw.
void transform_vertices(const GeometryState& g, const LightingSnapshot* lit, const VertexSource& v, size_t first,
                        size_t n, ClipVertex* to) {
  for (size_t j = 0; j < n; ++j) {
    const size_t i = first + j;
    ClipVertex& out = to[j];
    for (float& x : out.var) x = 0.0f;  // slots this draw does not use still interpolate as 0
    const glm::vec4 p(v.positions[i], 1.0f);
    clip_position(g, p, out);
    const glm::vec4 e4 = (g.lit || g.texture || g.fog) ? g.mv * p : glm::vec4(0.0f);
    if (g.texture) {
      const glm::vec4 given = v.texcoords ? v.texcoords[i] : glm::vec4(0, 0, 0, 1);
      const glm::vec4 tc = g.tex * onyx::texgen(g.texgen, p, e4, given);
      for (int k = 0; k < 4; ++k) out.var[kVarTexCoord + k] = tc[k];
    }
    if (g.fog) out.var[kVarFog] = g.fog_plane_on ? glm::dot(g.fog_plane, e4) / e4.w : glm::length(glm::vec3(e4) / e4.w);
    const glm::vec4 col = v.colors ? v.colors[i] : g.color;
    if (!g.lit) {
      for (int k = 0; k < 4; ++k) out.var[kVarColor + k] = col[k];
      continue;
    }
    const glm::vec3 eye = glm::vec3(e4) / e4.w;
    const glm::vec3 en = g.nm * (v.normals ? v.normals[i] : g.normal);
    if (g.per_pixel) {
      for (int k = 0; k < 3; ++k) {
        out.var[kVarEyePos + k] = eye[k];
        out.var[kVarEyeNormal + k] = en[k];
      }
      for (int k = 0; k < 4; ++k) out.var[kVarColor + k] = g.color_material ? col[k] : 1.0f;
      continue;
    }
    const LightingState& ls = lit->state;
    Material front_m = ls.front, back_m = ls.back;
    if (g.color_material) front_m.ambient = front_m.diffuse = back_m.ambient = back_m.diffuse = col;
    const glm::vec4 front = light_vertex(ls, lit->front, front_m, eye, en, false);
    for (int k = 0; k < 4; ++k) out.var[kVarColor + k] = front[k];
    if (g.two_sided) {
      const glm::vec4 back = light_vertex(ls, lit->back, back_m, eye, en, true);
      for (int k = 0; k < 4; ++k) out.var[kVarBackColor + k] = back[k];
    }
  }
}

// Primitives p0 .. p0 + np - 1 of a draw set up into `store`, each triangle's primitive (its
// number in the draw) in `prim`: their vertices at vx[(p - p0) * per] when the draw is not
// indexed (vx holds those vertices transformed), through `indices` into vx when it is (vx holds
// every vertex).
void assemble(const RasterSetup& rs, bool lines, const uint32_t* indices, size_t p0, size_t np, const ClipVertex* vx,
              TriangleStore& store, std::vector<uint32_t>& prim, UnitCounters& c) {
  const size_t per = lines ? 2 : 3;
  for (size_t j = 0; j < np; ++j) {
    const size_t i = (p0 + j) * per;
    const ClipVertex* q = vx + j * per;
    const ClipVertex& a = indices ? vx[indices[i]] : q[0];
    const ClipVertex& b = indices ? vx[indices[i + 1]] : q[1];
    const ClipVertex& c2 = indices ? vx[indices[i + per - 1]] : q[per - 1];
    if (lines) setup_line(a, b, rs, store, c);
    else setup_triangle(a, b, c2, rs, store, c);
    prim.resize(store.tris.size(), static_cast<uint32_t>(p0 + j));
  }
}

// A draw recorded for the geometry stage at the sync: its command, its state, its pass, and
// where its vertices are among the batch's copies.
struct RecordedDraw {
  uint32_t cmd = 0;
  uint32_t geometry = 0;
  int pass = 0;
  bool lines = false;
  bool normals = false, colors = false, texcoords = false;
  size_t v0 = 0, nv = 0;  // vertices
  size_t i0 = 0, ni = 0;  // indices (ni = 0: not indexed)
  size_t nprim = 0;
};
// The batch's triangle t, its planes and its primitive, for t increasing from call to call.
struct SegmentReader {
  const std::vector<Segment>& segments;
  size_t s = 0;
  const Segment& of(uint32_t t) {
    while (t >= segments[s].first + segments[s].count) ++s;
    return segments[s];
  }
  const SetupTriangle& tri(uint32_t t) {
    const auto& g = of(t);
    return g.store->tris[g.local + (t - g.first)];
  }
  const float* planes(uint32_t t) { return of(t).store->planes.data(); }
  uint32_t prim(uint32_t t) {
    const auto& g = of(t);
    return (*g.prim)[g.local + (t - g.first)];
  }
};
}  // namespace

struct Context::Impl {
  // Plane storage: a batch of many tiny passes grows these to megabytes, in huge pages populated
  // at once rather than faulted in page by page.
  Plane<DrawState> states;
  Plane<Command> commands;
  TriangleStore store;
  int tiles_x = 0, tiles_y = 0, tile = 64;
  std::vector<std::vector<uint32_t>> bins;
  // Per tile, the commands of this batch that touch it, in order: a tile's worker visits only
  // those (a tiny pass costs the tiles it touches, not a walk over every command of the batch).
  std::vector<std::vector<uint32_t>> tile_commands;
  // Tiles some command of this batch touches; only they run at the sync.
  std::vector<int> active_tiles;
  // Command `cmd` (its index in `commands`) touches tile `index`.
  void touch(int index, uint32_t cmd) {
    std::vector<uint32_t>& list = tile_commands[static_cast<size_t>(index)];
    if (list.empty()) active_tiles.push_back(index);
    if (list.empty() || list.back() != cmd) list.push_back(cmd);
  }
  void touch(const Rect& r, uint32_t cmd) {
    if (r.empty()) return;
    for (int ty = r.y / tile; ty <= (r.y1() - 1) / tile; ++ty)
      for (int tx = r.x / tile; tx <= (r.x1() - 1) / tile; ++tx) touch(ty * tiles_x + tx, cmd);
  }

  PassLog passes;
  std::vector<int> pass_stack;
  int unscoped = -1;
  std::vector<int> pass_slot;     // per pass: batch slot or -1
  std::vector<int> batch_passes;  // batch slot -> pass index

  std::vector<uint64_t> query_value;
  std::vector<int> query_slot;     // per query: batch slot or -1
  std::vector<int> batch_queries;  // batch slot -> query id
  int active_query = -1;

  std::vector<ClipVertex> vertices;  // scratch for the geometry stage
  // The geometry stage's parts on every thread: a large draw's (copied into `store`, then free
  // again) and the recorded draws' (read in place until the sync: a deque, so taking more never
  // moves them); their memory is reused from batch to batch.
  std::deque<GeometryPart> parts;
  size_t parts_used = 0;
  // Parts first .. first + n - 1 appended to `store` in order, copied on every thread at offsets
  // from their sizes (the store's new elements are not initialized first: Plane's allocator
  // default-initializes), each triangle's plane offset rebased; their primitives to tri_primitive.
  void append(const std::deque<GeometryPart>& from, size_t first, size_t n, ThreadPool& pool) {
    tri_at.resize(n + 1);
    plane_at.resize(n + 1);
    tri_at[0] = store.tris.size();
    plane_at[0] = store.planes.size();
    for (size_t k = 0; k < n; ++k) {
      tri_at[k + 1] = tri_at[k] + from[first + k].store.tris.size();
      plane_at[k + 1] = plane_at[k] + from[first + k].store.planes.size();
    }
    reserve_geometric(store.tris, tri_at[n]);
    reserve_geometric(store.planes, plane_at[n]);
    reserve_geometric(tri_primitive, tri_at[n]);
    store.tris.resize(tri_at[n]);
    store.planes.resize(plane_at[n]);
    tri_primitive.resize(tri_at[n]);
    pool.run(static_cast<int>(n), [&](int k) {
      const GeometryPart& part = from[first + static_cast<size_t>(k)];
      const size_t t0 = tri_at[static_cast<size_t>(k)];
      const uint32_t plane_base = static_cast<uint32_t>(plane_at[static_cast<size_t>(k)]);
      std::copy(part.store.tris.begin(), part.store.tris.end(), store.tris.begin() + static_cast<ptrdiff_t>(t0));
      for (size_t t = t0; t < tri_at[static_cast<size_t>(k) + 1]; ++t) store.tris[t].attr += plane_base;
      std::copy(part.store.planes.begin(), part.store.planes.end(),
                store.planes.begin() + static_cast<ptrdiff_t>(plane_base));
      std::copy(part.prim.begin(), part.prim.end(), tri_primitive.begin() + static_cast<ptrdiff_t>(t0));
    });
  }
  std::vector<size_t> tri_at, plane_at;  // append's offsets

  // n more parts for this batch: the first one's index.
  size_t take_parts(size_t n) {
    const size_t first = parts_used;
    parts_used += n;
    while (parts.size() < parts_used) parts.emplace_back();
    return first;
  }
  // The batch's triangles, numbered in order of recording, are segments: runs in `store` (the
  // draws set up as they are recorded, large draws' parts copied in) and the parts of the
  // recorded draws' geometry stage, read in place.
  std::vector<Segment> segments;
  uint32_t triangles = 0;  // of the batch so far
  // Draws recorded but not yet through the geometry stage (with several threads it runs at the
  // sync, over the batch's draws in parts on every thread), their states and vertex copies.
  std::vector<RecordedDraw> recorded;
  Plane<GeometryState> geometry_states;
  Plane<LightingSnapshot> rec_lightings;
  uint64_t rec_lighting_version = 0;  // Context::lighting_version_ of rec_lightings.back()
  Plane<glm::vec3> rec_positions, rec_normals;
  Plane<glm::vec4> rec_colors, rec_texcoords;
  Plane<uint32_t> rec_indices;
  std::vector<size_t> part_first;  // run_geometry's parts
  // Triangles appended to `local_store` (with their primitives in `local_prim`) since `local`
  // become the batch's next triangles: the last segment grows when it is that store's run.
  void add_segment(const TriangleStore& local_store, const std::vector<uint32_t>& local_prim, size_t local) {
    const uint32_t n = static_cast<uint32_t>(local_store.tris.size() - local);
    if (n == 0) return;
    if (!segments.empty() && segments.back().store == &local_store &&
        segments.back().local + segments.back().count == local &&
        segments.back().first + segments.back().count == triangles) {
      segments.back().count += n;
    } else {
      segments.push_back(Segment{triangles, n, &local_store, &local_prim, static_cast<uint32_t>(local)});
    }
    triangles += n;
  }
  std::vector<TileResult> tile_results;  // per active tile at a sync

  // fragment_capture
  bool capturing = false;
  uint32_t capture_draws = 0;              // draw calls since begin_fragment_capture
  bool batch_captures = false;             // some command of this batch captures
  std::vector<uint32_t> tri_primitive;     // per set-up triangle of the batch: its primitive
  std::vector<CapturedFragment> captured;  // merged per flush in tile order, sorted at end
};

// Records a call at the API edge: only the outermost call of a nest (blend_function calls
// color_blend_function and alpha_blend_function; only the first is a line of the trace).
struct Context::TraceScope {
  const Context& ctx;
  bool top;
  explicit TraceScope(const Context& c) : ctx(c), top(c.trace_depth_++ == 0) {}
  ~TraceScope() { --ctx.trace_depth_; }
  TraceScope(const TraceScope&) = delete;
  TraceScope& operator=(const TraceScope&) = delete;
};
#define ONYX_TRACE(...)                 \
  const TraceScope trace_scope_(*this); \
  if (trace_scope_.top && trace_) trace_->call(__VA_ARGS__)

void Context::start_trace(std::ostream& out) {
  if (trace_) throw Error("start_trace: a trace is already being recorded");
  trace_ = std::make_unique<TraceWriter>(out);
  trace_->header(hw_);
}

void Context::stop_trace() {
  if (!trace_) return;
  trace_->call("end");
  trace_->flush();
  trace_.reset();
}

namespace {

std::string fmt_vec(const glm::vec3& v) {
  std::ostringstream s;
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

std::string fmt_num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// NaN and infinity are refused in every matrix and vector argument, as in vertex positions: the
// pipeline has no meaning for them, and a NaN matrix draws nothing without saying why.
void check_finite(const char* call, const char* what, double v) {
  if (!std::isfinite(v)) throw Error(std::string(call) + ": " + what + " is not finite (" + fmt_num(v) + ")");
}
template <int N>
void check_finite(const char* call, const char* what, const glm::vec<N, float>& v) {
  for (int k = 0; k < N; ++k)
    if (!std::isfinite(v[k]))
      throw Error(std::string(call) + ": " + what + " component " + std::to_string(k) + " is not finite (" +
                  fmt_num(v[k]) + ")");
}
// The first entry of m that is not finite, as "(row r, column c) is not finite (v)"; "" if none.
std::string non_finite_entry(const glm::mat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r]))
        return "(row " + std::to_string(r) + ", column " + std::to_string(c) + ") is not finite (" + fmt_num(m[c][r]) +
               ")";
  return "";
}
void check_finite(const char* call, const glm::mat4& m) {
  if (const std::string e = non_finite_entry(m); !e.empty())
    throw Error(std::string(call) + ": the matrix's entry " + e);
}

// Bit masks in hexadecimal, as they are read.
std::string fmt_hex(uint32_t v) {
  std::ostringstream s;
  s << "0x" << std::hex << v;
  return s.str();
}

// An enum argument of the API (an integer to a caller that casts) must be in its name table.
template <NamedEnum E>
void check_enum(const char* call, const char* what, E v) {
  if (!is_valid(v))
    throw Error(std::string(call) + ": unknown " + what + " value " +
                std::to_string(static_cast<std::underlying_type_t<E>>(v)) + " (expected one of " + enum_name_list<E>() +
                ")");
}

}  // namespace

Context::Context(const HardwareConfig& hw)
    : hw_(hw), state_(std::make_unique<DrawState>()), raster_(std::make_unique<RasterSetup>()) {
  hw_.validate();
  fb_ = std::make_unique<FrameBuffers>(hw_);
  pool_ = std::make_unique<ThreadPool>(resolved_thread_count(hw_));
  impl_ = std::make_unique<Impl>();
  impl_->tile = hw_.tile_size;
  impl_->tiles_x = (hw_.width + hw_.tile_size - 1) / hw_.tile_size;
  impl_->tiles_y = (hw_.height + hw_.tile_size - 1) / hw_.tile_size;
  impl_->bins.resize(static_cast<size_t>(impl_->tiles_x) * impl_->tiles_y);
  impl_->tile_commands.resize(impl_->bins.size());
  for (auto& s : stacks_) s.assign(1, glm::mat4(1.0f));
  viewport_ = Rect{0, 0, hw_.width, hw_.height};
  state_->fs.scissor = viewport_;
  for (auto& p : clip_planes_) p = glm::vec4(0.0f);
  lighting_.max_shininess = hw_.max_shininess;
}

Context::~Context() = default;

std::vector<std::string> Context::extensions() {
  return {"dz_buffer",           // N Z buffers with their own compare functions (3.3.1)
          "split_blend",         // cblendfunction / ablendfunction (3.3.1)
          "blend_da_x_msa",      // the DA x (1 - SA) and SA x (1 - DA) factors (3.3.1)
          "accum_return_blend",  // RETURN through the blend function (3.3.1)
          "apply_stencil",       // applystencil over the whole screen
          "two_sided_stencil",   // stencil op chosen by facing (9.3.1)
          "blend_minmax",        // MIN / MAX blend equations (dual depth peeling)
          "depth_copy",          // Z buffer to Z buffer copy, counted
          "per_pixel_lighting",  // the lighting equation per fragment
          "fragment_capture",    // record the fragments that pass (exact references)
          "depth_color",         // the fragment's depth as its colour (min-max depth)
          "color_to_depth",      // a colour channel converted into a Z buffer, counted
          "fog_plane",           // fog on the distance from a plane (3.4)
          "image_transform"};    // a 2D projective map after projection, depth kept (3.2)
}

void check_requirements(const HardwareConfig& hw, const Requirements& r, const std::string& technique) {
  auto fail = [&](const std::string& what) {
    throw Error(technique + " needs " + what + "; the hardware configuration is: " + hw.describe());
  };
  if (hw.depth_buffers < r.depth_buffers)
    fail(std::to_string(r.depth_buffers) + " Z buffers (depth_buffers=" + std::to_string(r.depth_buffers) + ")");
  if (hw.stencil_bits < r.stencil_bits)
    fail(std::to_string(r.stencil_bits) + " stencil bits (stencil_bits=" + std::to_string(r.stencil_bits) + ")");
  if (hw.color_buffers < r.color_buffers)
    fail(std::to_string(r.color_buffers) + " colour buffers (color_buffers=" + std::to_string(r.color_buffers) + ")");
  if (r.accumulation && hw.accum_format == AccumFormat::None)
    fail("an accumulation buffer (accum_format=int16 or float32)");
  if (r.float_color && hw.color_format != ColorFormat::RGBA32F)
    fail("RGBA32F colour buffers (--hw color_format=rgba32f)");
}

void Context::require(const Requirements& r, const std::string& technique) const {
  ONYX_TRACE("require", technique, r.depth_buffers, r.stencil_bits, r.color_buffers, r.accumulation, r.float_color);
  check_requirements(hw_, r, technique);
}

// ---- checks ----
void Context::check_origin(const char* call, int x, int y) {
  for (const int v : {x, y})
    if (v < -kMaxWindowOrigin || v > kMaxWindowOrigin)
      throw Error(std::string(call) + ": origin (" + std::to_string(x) + ", " + std::to_string(y) +
                  ") is out of range [" + std::to_string(-kMaxWindowOrigin) + ", " + std::to_string(kMaxWindowOrigin) +
                  "] (twice the largest framebuffer, as GL's VIEWPORT_BOUNDS_RANGE)");
}
void Context::check_depth_buffer(const char* call, int buffer) const {
  if (buffer < 0 || buffer >= hw_.depth_buffers)
    throw Error(std::string(call) + ": Z buffer " + std::to_string(buffer) + " is not configured (the hardware has " +
                std::to_string(hw_.depth_buffers) + " Z buffer" + (hw_.depth_buffers == 1 ? "" : "s") + ", 0.." +
                std::to_string(hw_.depth_buffers - 1) + ")");
}
void Context::check_stencil(const char* call) const {
  if (hw_.stencil_bits == 0) throw Error(std::string(call) + ": the hardware has no stencil planes (stencil_bits=0)");
}
void Context::check_color_buffer(const char* call, int buffer) const {
  if (buffer < 0 || buffer >= hw_.color_buffers)
    throw Error(std::string(call) + ": colour buffer " + std::to_string(buffer) +
                " is not configured (the hardware has " + std::to_string(hw_.color_buffers) + ", 0.." +
                std::to_string(hw_.color_buffers - 1) + ")");
}
void Context::check_accum(const char* call) const {
  if (hw_.accum_format == AccumFormat::None)
    throw Error(std::string(call) + ": the hardware has no accumulation buffer (accum_format=none)");
}

// ---- matrices ----
void Context::matrix_mode(MatrixMode m) {
  ONYX_TRACE("matrix_mode", m);
  check_enum("matrix_mode", "matrix mode", m);
  matrix_mode_ = m;
}
void Context::push_matrix() {
  ONYX_TRACE("push_matrix");
  auto& s = stacks_[static_cast<int>(matrix_mode_)];
  if (s.size() >= 64) throw Error("push_matrix: matrix stack overflow (depth 64)");
  s.push_back(s.back());
}
void Context::pop_matrix() {
  ONYX_TRACE("pop_matrix");
  auto& s = stacks_[static_cast<int>(matrix_mode_)];
  if (s.size() <= 1) throw Error("pop_matrix: matrix stack underflow");
  s.pop_back();
}
void Context::load_identity() {
  ONYX_TRACE("load_identity");
  stacks_[static_cast<int>(matrix_mode_)].back() = glm::mat4(1.0f);
}
void Context::load_matrix(const glm::mat4& m) {
  ONYX_TRACE("load_matrix", m);
  check_finite("load_matrix", m);
  stacks_[static_cast<int>(matrix_mode_)].back() = m;
}
void Context::multiply_top(const char* call, const glm::mat4& m) {
  // The matrix a helper made from finite arguments can still be infinite (perspective with an
  // aspect that rounds to 0): refused naming the call. A product that overflows is not refused:
  // finite input that overflows in the transform is the geometry stage's to drop and count
  // (geometry.primitives_nonfinite), as for vertices.
  if (const std::string e = non_finite_entry(m); !e.empty())
    throw Error(std::string(call) + ": the matrix it makes has an entry " + e);
  auto& top = stacks_[static_cast<int>(matrix_mode_)].back();
  top = top * m;
}
void Context::mult_matrix(const glm::mat4& m) {
  ONYX_TRACE("mult_matrix", m);
  check_finite("mult_matrix", m);
  multiply_top("mult_matrix", m);
}
void Context::translate(const glm::vec3& t) {
  ONYX_TRACE("translate", t);
  check_finite("translate", "the offset", t);
  multiply_top("translate", glm::translate(glm::mat4(1.0f), t));
}
void Context::rotate(float degrees, const glm::vec3& axis) {
  ONYX_TRACE("rotate", degrees, axis);
  check_finite("rotate", "the angle", degrees);
  check_finite("rotate", "the axis", axis);
  // glm::rotate normalizes the axis: a zero one (or one whose length underflows) would be NaN.
  if (!(glm::length(axis) > 0.0f)) throw Error("rotate: the axis " + fmt_vec(axis) + " has no direction");
  multiply_top("rotate", glm::rotate(glm::mat4(1.0f), glm::radians(degrees), axis));
}
void Context::scale(const glm::vec3& s) {
  ONYX_TRACE("scale", s);
  check_finite("scale", "the factor", s);
  multiply_top("scale", glm::scale(glm::mat4(1.0f), s));
}
void Context::perspective(float fovy, float aspect, float zn, float zf) {
  ONYX_TRACE("perspective", fovy, aspect, zn, zf);
  check_finite("perspective", "fovy", fovy);
  check_finite("perspective", "aspect", aspect);
  check_finite("perspective", "near", zn);
  check_finite("perspective", "far", zf);
  if (!(zn > 0.0f) || !(zf > zn) || !(fovy > 0.0f && fovy < 180.0f) || !(aspect > 0.0f))
    throw Error("perspective: need 0 < near < far and 0 < fovy < 180 and aspect > 0 (got fovy=" + std::to_string(fovy) +
                " aspect=" + std::to_string(aspect) + " near=" + std::to_string(zn) + " far=" + std::to_string(zf) +
                ")");
  multiply_top("perspective", glm::perspective(glm::radians(fovy), aspect, zn, zf));
}
void Context::ortho(float l, float r, float b, float t, float zn, float zf) {
  ONYX_TRACE("ortho", l, r, b, t, zn, zf);
  const float v[6] = {l, r, b, t, zn, zf};
  const char* names[6] = {"left", "right", "bottom", "top", "near", "far"};
  for (int k = 0; k < 6; ++k) check_finite("ortho", names[k], v[k]);
  if (l == r || b == t || zn == zf) throw Error("ortho: the view volume is empty");
  multiply_top("ortho", glm::ortho(l, r, b, t, zn, zf));
}
void Context::look_at(const glm::vec3& eye, const glm::vec3& center, const glm::vec3& up) {
  ONYX_TRACE("look_at", eye, center, up);
  check_finite("look_at", "the eye", eye);
  check_finite("look_at", "the centre", center);
  check_finite("look_at", "the up vector", up);
  // glm::lookAt normalizes the line of sight and its cross product with up: either zero is NaN.
  const glm::vec3 sight = center - eye;
  if (!(glm::length(sight) > 0.0f))
    throw Error("look_at: the eye and the centre are the same point " + fmt_vec(eye) + ": no line of sight");
  if (!(glm::length(glm::cross(glm::normalize(sight), up)) > 0.0f))
    throw Error("look_at: the up vector " + fmt_vec(up) + " is zero or along the line of sight " + fmt_vec(sight));
  multiply_top("look_at", glm::lookAt(eye, center, up));
}
const glm::mat4& Context::matrix(MatrixMode m) const { return stacks_[static_cast<int>(m)].back(); }

// ---- viewport, rasterizer ----
void Context::viewport(int x, int y, int w, int h) {
  ONYX_TRACE("viewport", x, y, w, h);
  if (w <= 0 || h <= 0 || w > HardwareConfig::kMaxDimension || h > HardwareConfig::kMaxDimension)
    throw Error("viewport: size " + std::to_string(w) + "x" + std::to_string(h) + " is out of range [1, " +
                std::to_string(HardwareConfig::kMaxDimension) + "]");
  check_origin("viewport", x, y);
  viewport_ = Rect{x, y, w, h};
  raster_dirty_ = true;
}
void Context::depth_range(double zn, double zf) {
  ONYX_TRACE("depth_range", zn, zf);
  if (!(zn >= 0.0 && zn <= 1.0 && zf >= 0.0 && zf <= 1.0))
    throw Error("depth_range: values must lie in [0, 1] (got " + std::to_string(zn) + ", " + std::to_string(zf) + ")");
  raster_->depth_near = zn;
  raster_->depth_far = zf;
  raster_dirty_ = true;
}
void Context::scissor(int x, int y, int w, int h) {
  ONYX_TRACE("scissor", x, y, w, h);
  if (w < 0 || h < 0)
    throw Error("scissor: size " + std::to_string(w) + "x" + std::to_string(h) + " is negative (the size is >= 0)");
  check_origin("scissor", x, y);
  state_->fs.scissor = Rect{x, y, w, h};
  state_dirty_ = raster_dirty_ = true;
}
void Context::scissor_enable(bool on) {
  ONYX_TRACE("scissor_enable", on);
  state_->fs.scissor_enabled = on;
  state_dirty_ = raster_dirty_ = true;
}
void Context::cull_face(CullMode m) {
  ONYX_TRACE("cull_face", m);
  check_enum("cull_face", "cull mode", m);
  raster_->cull = m;
  raster_dirty_ = true;
}
void Context::front_face_ccw(bool ccw) {
  ONYX_TRACE("front_face_ccw", ccw);
  raster_->front_ccw = ccw;
  raster_dirty_ = true;
}
void Context::clip_plane(int i, const glm::vec4& plane) {
  ONYX_TRACE("clip_plane", i, plane);
  if (i < 0 || i >= kMaxUserClipPlanes)
    throw Error("clip_plane: plane " + std::to_string(i) + " out of range [0, " +
                std::to_string(kMaxUserClipPlanes - 1) + "]");
  if (!std::isfinite(plane.x) || !std::isfinite(plane.y) || !std::isfinite(plane.z) || !std::isfinite(plane.w))
    throw Error("clip_plane: plane " + std::to_string(i) + " has a non-finite coefficient");
  // Eye-space plane p: p . (M v) = (M^T p) . v, so the plane kept is p M^-1 applied to eye
  // coordinates of later vertices: GL stores p * inverse(modelview) at specification time.
  clip_planes_[i] = plane * glm::inverse(matrix(MatrixMode::ModelView));
}
void Context::clip_plane_enable(int i, bool on) {
  ONYX_TRACE("clip_plane_enable", i, on);
  if (i < 0 || i >= kMaxUserClipPlanes)
    throw Error("clip_plane_enable: plane " + std::to_string(i) + " out of range [0, " +
                std::to_string(kMaxUserClipPlanes - 1) + "]");
  if (on) clip_enabled_ |= 1u << i;
  else clip_enabled_ &= ~(1u << i);
  raster_dirty_ = true;
}

void Context::image_transform(const glm::dmat3& h) {
  ONYX_TRACE("image_transform", h);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      if (!std::isfinite(h[c][r]))
        throw Error("image_transform: entry (row " + std::to_string(r) + ", column " + std::to_string(c) +
                    ") is not finite (" + std::to_string(h[c][r]) + ")");
  image_transform_ = h;
  raster_->image = make_image_transform(h);
  raster_dirty_ = true;
}

void Context::color(const glm::vec4& c) {
  ONYX_TRACE("color", c);
  check_finite("color", "the colour", c);
  current_color_ = c;
}
void Context::normal(const glm::vec3& n) {
  ONYX_TRACE("normal", n);
  if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z))
    throw Error("normal: non-finite normal " + fmt_vec(n));
  current_normal_ = n;
}

// ---- lighting ----
// A change is applied to a copy, validated, then kept: a refused call leaves the state as it was.
template <typename F>
void Context::change_lighting(const char* call, F&& change) {
  LightingState next = lighting_;
  change(next);
  try {
    validate(next);
  } catch (const Error& e) {
    throw Error(std::string(call) + ": " + e.what());
  }
  lighting_ = next;
  ++lighting_version_;
  state_dirty_ = raster_dirty_ = true;
}

namespace {
void check_light(const char* call, int i) {
  if (i < 0 || i >= kMaxLights)
    throw Error(std::string(call) + ": light " + std::to_string(i) + " out of range [0, " +
                std::to_string(kMaxLights - 1) + "]");
}
}  // namespace

void Context::lighting_enable(bool on) {
  ONYX_TRACE("lighting_enable", on);
  change_lighting("lighting_enable", [&](LightingState& l) { l.enabled = on; });
}
void Context::light_enable(int i, bool on) {
  ONYX_TRACE("light_enable", i, on);
  check_light("light_enable", i);
  change_lighting("light_enable", [&](LightingState& l) { l.lights[static_cast<size_t>(i)].enabled = on; });
}
void Context::light_position(int i, const glm::vec4& position) {
  ONYX_TRACE("light_position", i, position);
  check_light("light_position", i);
  const glm::vec4 eye = light_position_to_eye(matrix(MatrixMode::ModelView), position);
  change_lighting("light_position", [&](LightingState& l) { l.lights[static_cast<size_t>(i)].position = eye; });
}
void Context::light_color(int i, const glm::vec4& ambient, const glm::vec4& diffuse, const glm::vec4& specular) {
  ONYX_TRACE("light_color", i, ambient, diffuse, specular);
  check_light("light_color", i);
  change_lighting("light_color", [&](LightingState& l) {
    auto& L = l.lights[static_cast<size_t>(i)];
    L.ambient = ambient;
    L.diffuse = diffuse;
    L.specular = specular;
  });
}
void Context::light_spot(int i, const glm::vec3& direction, float exponent, float cutoff_degrees) {
  ONYX_TRACE("light_spot", i, direction, exponent, cutoff_degrees);
  check_light("light_spot", i);
  const glm::vec3 eye = spot_direction_to_eye(matrix(MatrixMode::ModelView), direction);
  change_lighting("light_spot", [&](LightingState& l) {
    auto& L = l.lights[static_cast<size_t>(i)];
    L.spot_direction = eye;
    L.spot_exponent = exponent;
    L.spot_cutoff = cutoff_degrees;
  });
}
void Context::light_attenuation(int i, float constant, float linear, float quadratic) {
  ONYX_TRACE("light_attenuation", i, constant, linear, quadratic);
  check_light("light_attenuation", i);
  change_lighting("light_attenuation", [&](LightingState& l) {
    auto& L = l.lights[static_cast<size_t>(i)];
    L.constant_attenuation = constant;
    L.linear_attenuation = linear;
    L.quadratic_attenuation = quadratic;
  });
}
void Context::material(MaterialFace face, const Material& m) {
  ONYX_TRACE("material", face, m);
  check_enum("material", "face", face);
  change_lighting("material", [&](LightingState& l) {
    if (face != MaterialFace::Back) l.front = m;
    if (face != MaterialFace::Front) l.back = m;
  });
}
void Context::light_model_ambient(const glm::vec4& c) {
  ONYX_TRACE("light_model_ambient", c);
  change_lighting("light_model_ambient", [&](LightingState& l) { l.global_ambient = c; });
}
void Context::light_model_local_viewer(bool on) {
  ONYX_TRACE("light_model_local_viewer", on);
  change_lighting("light_model_local_viewer", [&](LightingState& l) { l.local_viewer = on; });
}
void Context::light_model_two_sided(bool on) {
  ONYX_TRACE("light_model_two_sided", on);
  change_lighting("light_model_two_sided", [&](LightingState& l) { l.two_sided = on; });
}
void Context::specular_model(SpecularModel m) {
  ONYX_TRACE("specular_model", m);
  check_enum("specular_model", "specular model", m);
  change_lighting("specular_model", [&](LightingState& l) { l.specular_model = m; });
}
// ---- texture ----
void Context::texture_image(const Texture& t) {
  ONYX_TRACE("texture_image", t);
  try {
    validate(t);
  } catch (const Error& e) {
    throw Error(std::string("texture_image: ") + e.what());
  }
  texture_image_ = std::make_shared<const Texture>(t);
  state_dirty_ = true;
}
void Context::texture_enable(bool on) {
  ONYX_TRACE("texture_enable", on);
  texture_.enabled = on;
  state_dirty_ = raster_dirty_ = true;
}
void Context::texture_filter(TexFilter f) {
  ONYX_TRACE("texture_filter", f);
  check_enum("texture_filter", "filter", f);
  texture_.filter = f;
  state_dirty_ = true;
}
void Context::texture_wrap(TexWrap ws, TexWrap wt) {
  ONYX_TRACE("texture_wrap", ws, wt);
  for (TexWrap w : {ws, wt}) check_enum("texture_wrap", "wrap mode", w);
  texture_.wrap_s = ws;
  texture_.wrap_t = wt;
  state_dirty_ = true;
}
void Context::texture_env(TexEnv env, const glm::vec4& color) {
  ONYX_TRACE("texture_env", env, color);
  check_enum("texture_env", "environment", env);
  check_finite("texture_env", "the colour", color);
  texture_.env = env;
  texture_.env_color = {color.r, color.g, color.b, color.a};
  state_dirty_ = true;
}
void Context::texgen(int coord, TexGenMode mode, const glm::vec4& plane) {
  ONYX_TRACE("texgen", coord, mode, plane);
  if (coord < 0 || coord > 3)
    throw Error("texgen: coordinate " + std::to_string(coord) + " out of range [0, 3] (s, t, r, q)");
  check_enum("texgen", "mode", mode);
  for (int k = 0; k < 4; ++k)
    if (!std::isfinite(plane[k])) throw Error("texgen: the plane has a non-finite coefficient");
  TexGenCoord& g = texgen_.coord[static_cast<size_t>(coord)];
  g.mode = mode;
  if (mode == TexGenMode::EyeLinear) g.eye_plane = eye_plane(matrix(MatrixMode::ModelView), plane);
  if (mode == TexGenMode::ObjectLinear) g.object_plane = plane;
}

// ---- fog: validated at draw time, since start and end are set one after the other ----
void Context::fog_enable(bool on) {
  ONYX_TRACE("fog_enable", on);
  fog_.enabled = on;
  state_dirty_ = raster_dirty_ = true;
}
void Context::fog_mode(FogMode m) {
  ONYX_TRACE("fog_mode", m);
  check_enum("fog_mode", "fog mode", m);
  fog_.mode = m;
  state_dirty_ = true;
}
void Context::fog_range(float start, float end) {
  ONYX_TRACE("fog_range", start, end);
  check_finite("fog_range", "start", start);
  check_finite("fog_range", "end", end);
  fog_.start = start;
  fog_.end = end;
  state_dirty_ = true;
}
void Context::fog_density(float d) {
  ONYX_TRACE("fog_density", d);
  check_finite("fog_density", "the density", d);
  fog_.density = d;
  state_dirty_ = true;
}
void Context::fog_plane(bool on, const glm::vec4& plane) {
  ONYX_TRACE("fog_plane", on, plane);
  if (!std::isfinite(plane.x) || !std::isfinite(plane.y) || !std::isfinite(plane.z) || !std::isfinite(plane.w))
    throw Error("fog_plane: the plane has a non-finite coefficient");
  fog_plane_on_ = on;
  fog_plane_ = plane * glm::inverse(matrix(MatrixMode::ModelView));
}
void Context::fog_color(const glm::vec4& c) {
  ONYX_TRACE("fog_color", c);
  check_finite("fog_color", "the colour", c);
  fog_.color = {c.r, c.g, c.b, c.a};
  state_dirty_ = true;
}

void Context::color_material(bool on) {
  ONYX_TRACE("color_material", on);
  color_material_ = on;
  state_dirty_ = true;
}

void Context::per_pixel_lighting(bool on) {
  ONYX_TRACE("per_pixel_lighting", on);
  change_lighting("per_pixel_lighting", [&](LightingState& l) { l.per_pixel = on; });
}

// ---- depth ----
void Context::depth_function(int buffer, CompareFunc f) {
  ONYX_TRACE("depth_function", buffer, f);
  check_depth_buffer("depth_function", buffer);
  check_enum("depth_function", "compare function", f);
  state_->fs.depth.func[buffer] = f;
  state_dirty_ = true;
}
void Context::depth_write(int buffer) {
  ONYX_TRACE("depth_write", buffer);
  if (buffer != kNoBuffer) check_depth_buffer("depth_write", buffer);
  state_->fs.depth.write = buffer;
  state_dirty_ = true;
}
void Context::depth_clear(int buffer, double value) {
  ONYX_TRACE("depth_clear", buffer, value);
  check_depth_buffer("depth_clear", buffer);
  if (!(value >= 0.0 && value <= 1.0))
    throw Error("depth_clear: value " + std::to_string(value) + " is outside [0, 1] (ZMIN = 0, ZMAX = 1)");
  fb_->ensure_depth(buffer);
  Command cmd;
  cmd.type = Command::Type::Clear;
  cmd.clear.depth_buffers = 1u << buffer;
  cmd.clear.depth[buffer] = quantize_depth(value, hw_.depth_format);
  cmd.rect = screen_region();
  impl_->passes[current_pass()].counters.fullscreen_clears += 1;
  impl_->passes[current_pass()].counters.fullscreen_depth_clears += 1;
  push_command(std::move(cmd));
}
void Context::copy_depth(int src, int dst) {
  ONYX_TRACE("copy_depth", src, dst);
  check_depth_buffer("copy_depth", src);
  check_depth_buffer("copy_depth", dst);
  fb_->ensure_depth(src);
  fb_->ensure_depth(dst);
  Command cmd;
  cmd.type = Command::Type::CopyDepth;
  cmd.src = src;
  cmd.dst = dst;
  cmd.rect = Rect{0, 0, hw_.width, hw_.height};
  impl_->passes[current_pass()].counters.fullscreen_copy_ops += 1;
  push_command(std::move(cmd));
}
void Context::copy_color_to_depth(int color_buffer, int channel, int depth_buffer) {
  ONYX_TRACE("copy_color_to_depth", color_buffer, channel, depth_buffer);
  check_color_buffer("copy_color_to_depth", color_buffer);
  if (channel < 0 || channel > 3)
    throw Error("copy_color_to_depth: channel " + std::to_string(channel) + " out of range [0, 3] (R, G, B, A)");
  check_depth_buffer("copy_color_to_depth", depth_buffer);
  fb_->ensure_color(color_buffer);
  fb_->ensure_depth(depth_buffer);
  Command cmd;
  cmd.type = Command::Type::ColorToDepth;
  cmd.src = color_buffer;
  cmd.channel = channel;
  cmd.dst = depth_buffer;
  cmd.rect = screen_region();
  impl_->passes[current_pass()].counters.fullscreen_copy_ops += 1;
  push_command(std::move(cmd));
}

// ---- stencil ----
void Context::stencil(CompareFunc comp, uint32_t cval, ThesisStencilPass pass, uint32_t pval) {
  ONYX_TRACE("stencil", comp, cval, pass, pval);
  check_stencil("stencil");
  check_enum("stencil", "compare function", comp);
  check_enum("stencil", "pass function", pass);
  const uint32_t maxv = stencil_max(hw_.stencil_bits);
  if (cval > maxv || pval > maxv)
    throw Error("stencil: value " + std::to_string(cval > maxv ? cval : pval) + " exceeds the " +
                std::to_string(hw_.stencil_bits) + " stencil bits (max " + std::to_string(maxv) + ")");
  StencilState& st = state_->fs.stencil;
  st.enabled = true;
  st.front = thesis_stencil_face(comp, cval, pass, pval, st.front.write_mask);
  st.back = thesis_stencil_face(comp, cval, pass, pval, st.back.write_mask);
  state_dirty_ = true;
}
void Context::stencil_enable(bool on) {
  ONYX_TRACE("stencil_enable", on);
  if (on) check_stencil("stencil_enable");
  state_->fs.stencil.enabled = on;
  state_dirty_ = true;
}
void Context::stencil_func_face(Face face, CompareFunc f, uint32_t ref, uint32_t mask) {
  ONYX_TRACE("stencil_func_face", face, f, ref, mask);
  check_stencil("stencil_func");
  check_enum("stencil_func", "face", face);
  check_enum("stencil_func", "compare function", f);
  const uint32_t maxv = stencil_max(hw_.stencil_bits);
  if (ref > maxv)
    throw Error("stencil_func: reference value " + std::to_string(ref) + " exceeds the " +
                std::to_string(hw_.stencil_bits) + " stencil bits (max " + std::to_string(maxv) + ")");
  StencilFaceState& s = face == Face::Front ? state_->fs.stencil.front : state_->fs.stencil.back;
  s.func = f;
  s.ref = ref;
  s.replace_value = ref;
  s.value_mask = mask;
  state_dirty_ = true;
}
void Context::stencil_func(CompareFunc f, uint32_t ref, uint32_t mask) {
  ONYX_TRACE("stencil_func", f, ref, mask);
  stencil_func_face(Face::Front, f, ref, mask);
  stencil_func_face(Face::Back, f, ref, mask);
}
void Context::stencil_op_face(Face face, StencilOp sfail, StencilOp zfail, StencilOp zpass) {
  ONYX_TRACE("stencil_op_face", face, sfail, zfail, zpass);
  check_stencil("stencil_op");
  check_enum("stencil_op", "face", face);
  for (StencilOp o : {sfail, zfail, zpass}) check_enum("stencil_op", "stencil operation", o);
  StencilFaceState& s = face == Face::Front ? state_->fs.stencil.front : state_->fs.stencil.back;
  s.sfail = sfail;
  s.zfail = zfail;
  s.zpass = zpass;
  state_dirty_ = true;
}
void Context::stencil_op(StencilOp sfail, StencilOp zfail, StencilOp zpass) {
  ONYX_TRACE("stencil_op", sfail, zfail, zpass);
  stencil_op_face(Face::Front, sfail, zfail, zpass);
  stencil_op_face(Face::Back, sfail, zfail, zpass);
}
void Context::stencil_write_mask(uint32_t mask) {
  ONYX_TRACE("stencil_write_mask", mask);
  check_stencil("stencil_write_mask");
  state_->fs.stencil.front.write_mask = mask;
  state_->fs.stencil.back.write_mask = mask;
  state_dirty_ = true;
}
void Context::two_sided_stencil(bool on) {
  ONYX_TRACE("two_sided_stencil", on);
  check_stencil("two_sided_stencil");
  state_->fs.stencil.two_sided = on;
  state_dirty_ = true;
}
void Context::apply_stencil() {
  ONYX_TRACE("apply_stencil");
  check_stencil("apply_stencil");
  fb_->ensure_stencil();
  Command cmd;
  cmd.type = Command::Type::ApplyStencil;
  cmd.stencil = state_->fs.stencil;
  cmd.rect = screen_region();
  impl_->passes[current_pass()].counters.fullscreen_applystencil_ops += 1;
  push_command(std::move(cmd));
}

// ---- colour ----
void Context::color_write_mask(uint32_t mask) {
  ONYX_TRACE("color_write_mask", mask);
  state_->fs.color_write_mask = mask;
  state_dirty_ = true;
}
void Context::color_mask(bool r, bool g, bool b, bool a) {
  ONYX_TRACE("color_mask", r, g, b, a);
  color_write_mask((r ? 0xFFu : 0u) | (g ? 0xFF00u : 0u) | (b ? 0xFF0000u : 0u) | (a ? 0xFF000000u : 0u));
}
void Context::blend_function(BlendFactor s, BlendFactor d) {
  ONYX_TRACE("blend_function", s, d);
  color_blend_function(s, d);
  alpha_blend_function(s, d);
}
void Context::set_blend_factors(const char* call, BlendChannel& channel, BlendFactor s, BlendFactor d) {
  for (BlendFactor f : {s, d}) check_enum(call, "blend factor", f);
  channel.src = s;
  channel.dst = d;
  state_dirty_ = true;
}
void Context::color_blend_function(BlendFactor s, BlendFactor d) {
  ONYX_TRACE("color_blend_function", s, d);
  set_blend_factors("color_blend_function", state_->fs.blend.color, s, d);
}
void Context::alpha_blend_function(BlendFactor s, BlendFactor d) {
  ONYX_TRACE("alpha_blend_function", s, d);
  set_blend_factors("alpha_blend_function", state_->fs.blend.alpha, s, d);
}
void Context::blend_equation(BlendEquation c, BlendEquation a) {
  ONYX_TRACE("blend_equation", c, a);
  check_enum("blend_equation", "blend equation", c);
  check_enum("blend_equation", "blend equation", a);
  state_->fs.blend.color.equation = c;
  state_->fs.blend.alpha.equation = a;
  state_dirty_ = true;
}
void Context::blend_color(const glm::vec4& c) {
  ONYX_TRACE("blend_color", c);
  check_finite("blend_color", "the colour", c);
  state_->fs.blend.constant = {c.r, c.g, c.b, c.a};
  state_dirty_ = true;
}
void Context::draw_buffer(int i) {
  ONYX_TRACE("draw_buffer", i);
  check_color_buffer("draw_buffer", i);
  state_->fs.draw_buffer = i;
  state_dirty_ = true;
}
void Context::read_buffer(int i) {
  ONYX_TRACE("read_buffer", i);
  check_color_buffer("read_buffer", i);
  read_buffer_ = i;
}
void Context::fragment_depth_color(bool on) {
  ONYX_TRACE("fragment_depth_color", on);
  depth_color_ = on;
  state_dirty_ = true;
}
void Context::draw_pixels(const ColorImage& image) {
  ONYX_TRACE("draw_pixels", image);
  if (image.width != hw_.width || image.height != hw_.height)
    throw Error("draw_pixels: the image is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                " but the framebuffer is " + std::to_string(hw_.width) + "x" + std::to_string(hw_.height) +
                " (the image is drawn at the window origin and must cover the framebuffer)");
  if (image.format != hw_.color_format)
    throw Error("draw_pixels: the image's format is " + std::string(to_string(image.format)) +
                " but the colour buffers are " + std::string(to_string(hw_.color_format)));
  const size_t need = fb_->pixel_count() * 4;
  const size_t have = image.format == ColorFormat::RGBA8 ? image.rgba8.size() : image.rgba32f.size();
  if (have != need)
    throw Error("draw_pixels: the image holds " + std::to_string(have) + " values but a " +
                std::to_string(image.width) + "x" + std::to_string(image.height) + " " +
                std::string(to_string(image.format)) + " image has " + std::to_string(need));
  const int buffer = state_->fs.draw_buffer;
  fb_->ensure_color(buffer);
  Command cmd;
  cmd.type = Command::Type::DrawPixels;
  cmd.dst = buffer;
  cmd.image = std::make_shared<const ColorImage>(image);
  cmd.color_write_mask = state_->fs.color_write_mask;
  cmd.rect = screen_region();
  impl_->passes[current_pass()].counters.fullscreen_draw_pixels_ops += 1;
  push_command(std::move(cmd));
}

// ---- clears ----
void Context::clear_color(const glm::vec4& c) {
  ONYX_TRACE("clear_color", c);
  check_finite("clear_color", "the colour", c);
  clear_color_ = c;
}
void Context::clear_depth(double v) {
  ONYX_TRACE("clear_depth", v);
  if (!(v >= 0.0 && v <= 1.0)) throw Error("clear_depth: value " + std::to_string(v) + " is outside [0, 1]");
  clear_depth_ = v;
}
void Context::clear_stencil(uint32_t v) {
  ONYX_TRACE("clear_stencil", v);
  check_stencil("clear_stencil");
  const uint32_t maxv = stencil_max(hw_.stencil_bits);
  if (v > maxv)
    throw Error("clear_stencil: value " + std::to_string(v) + " exceeds the " + std::to_string(hw_.stencil_bits) +
                " stencil bits (max " + std::to_string(maxv) + ")");
  clear_stencil_ = v;
}
void Context::clear_accum(const glm::vec4& c) {
  ONYX_TRACE("clear_accum", c);
  check_finite("clear_accum", "the value", c);
  clear_accum_ = c;
}

void Context::clear(uint32_t bits) {
  ONYX_TRACE("clear", bits);
  if (bits & ~uint32_t{kClearColor | kClearDepth | kClearStencil | kClearAccum})
    throw Error("clear: unknown clear bits " +
                fmt_hex(bits & ~uint32_t{kClearColor | kClearDepth | kClearStencil | kClearAccum}) + " in " +
                fmt_hex(bits) + " (the bits are color " + fmt_hex(kClearColor) + ", depth " + fmt_hex(kClearDepth) +
                ", stencil " + fmt_hex(kClearStencil) + ", accum " + fmt_hex(kClearAccum) + ")");
  if (bits == 0) return;
  Command cmd;
  cmd.type = Command::Type::Clear;
  ClearRequest& r = cmd.clear;
  if (bits & kClearColor) {
    fb_->ensure_color(state_->fs.draw_buffer);
    r.color_buffers = 1u << state_->fs.draw_buffer;
    r.color = {clear_color_.r, clear_color_.g, clear_color_.b, clear_color_.a};
    r.color_write_mask = state_->fs.color_write_mask;
  }
  if (bits & kClearDepth) {
    for (int b = 0; b < hw_.depth_buffers; ++b) {
      fb_->ensure_depth(b);
      r.depth_buffers |= 1u << b;
      r.depth[b] = quantize_depth(clear_depth_, hw_.depth_format);
    }
  }
  if (bits & kClearStencil) {
    check_stencil("clear");
    fb_->ensure_stencil();
    r.stencil = true;
    r.stencil_value = clear_stencil_;
    r.stencil_write_mask = state_->fs.stencil.front.write_mask;
  }
  if (bits & kClearAccum) {
    check_accum("clear");
    fb_->ensure_accum();
    r.accum = true;
    r.accum_value = {clear_accum_.r, clear_accum_.g, clear_accum_.b, clear_accum_.a};
  }
  cmd.rect = screen_region();
  UnitCounters& c = impl_->passes[current_pass()].counters;
  c.fullscreen_clears += 1;
  if (bits & kClearDepth) c.fullscreen_depth_clears += 1;
  push_command(std::move(cmd));
}

// ---- accumulation ----
void Context::accumulate(AccumOp op, float value) {
  ONYX_TRACE("accumulate", op, value);
  check_accum("accumulate");
  check_enum("accumulate", "operation", op);
  if (!std::isfinite(value)) throw Error("accumulate: value is not finite");
  fb_->ensure_accum();
  if (op == AccumOp::Clear) {
    const glm::vec4 keep = clear_accum_;
    clear_accum_ = glm::vec4(0.0f);
    clear(kClearAccum);
    clear_accum_ = keep;
    return;
  }
  Command cmd;
  cmd.type = Command::Type::Accum;
  cmd.accum.op = op;
  cmd.accum.value = value;
  const bool reads = op == AccumOp::Accumulate || op == AccumOp::Load;
  cmd.accum.color_buffer = reads ? read_buffer_ : state_->fs.draw_buffer;
  if (reads || op == AccumOp::Return || op == AccumOp::ReturnBlend) fb_->ensure_color(cmd.accum.color_buffer);
  cmd.accum.blend = state_->fs.blend;
  cmd.accum.color_write_mask = state_->fs.color_write_mask;
  cmd.rect = screen_region();
  impl_->passes[current_pass()].counters.fullscreen_accum_ops += 1;
  push_command(std::move(cmd));
}

// ---- fragment capture ----
void Context::begin_fragment_capture() {
  ONYX_TRACE("begin_fragment_capture");
  if (impl_->capturing)
    throw Error(
        "begin_fragment_capture: a capture is already active (captures do not nest; call "
        "end_fragment_capture first)");
  impl_->capturing = true;
  impl_->capture_draws = 0;
  impl_->captured.clear();
}

std::vector<CapturedFragment> Context::end_fragment_capture() {
  ONYX_TRACE("end_fragment_capture");
  if (!impl_->capturing) throw Error("end_fragment_capture: no capture is active (call begin_fragment_capture first)");
  flush();
  impl_->capturing = false;
  std::vector<CapturedFragment> out = std::move(impl_->captured);
  impl_->captured.clear();
  // Per flush the records arrive tile by tile, and a pixel belongs to one tile, whose fragments
  // come in submission order; the key is (y, x, draw, primitive), and the stable sort keeps
  // submission order for anything the key does not separate. Nothing depends on the tiling.
  std::stable_sort(out.begin(), out.end(), [](const CapturedFragment& a, const CapturedFragment& b) {
    if (a.y != b.y) return a.y < b.y;
    if (a.x != b.x) return a.x < b.x;
    if (a.draw != b.draw) return a.draw < b.draw;
    return a.primitive < b.primitive;
  });
  return out;
}

bool Context::capturing_fragments() const { return impl_->capturing; }

// ---- passes ----
int Context::current_pass() {
  Impl& m = *impl_;
  if (!m.pass_stack.empty()) return m.pass_stack.back();
  if (m.unscoped < 0) {
    m.unscoped = static_cast<int>(m.passes.size());
    m.passes.emplace_back(PassKind::Unscoped, "unscoped", 0);
    m.pass_slot.push_back(-1);
  }
  return m.unscoped;
}

void Context::begin_pass(PassKind kind, std::string label) {
  ONYX_TRACE("begin_pass", kind, label);
  check_enum("begin_pass", "pass kind", kind);
  if (kind == PassKind::Unscoped) throw Error("begin_pass: 'unscoped' is not a kind a pass can have");
  Impl& m = *impl_;
  const int depth = static_cast<int>(m.pass_stack.size());
  m.pass_stack.push_back(static_cast<int>(m.passes.size()));
  m.passes.emplace_back(kind, std::move(label), depth);
  m.pass_slot.push_back(-1);
}

void Context::end_pass() {
  ONYX_TRACE("end_pass");
  if (impl_->pass_stack.empty()) throw Error("end_pass: no pass is open");
  impl_->pass_stack.pop_back();
}

// ---- queries ----
int Context::begin_query() {
  ONYX_TRACE("begin_query");
  if (impl_->active_query >= 0) throw Error("begin_query: a query is already active");
  impl_->active_query = static_cast<int>(impl_->query_value.size());
  impl_->query_value.push_back(0);
  impl_->query_slot.push_back(-1);
  return impl_->active_query;
}
void Context::end_query() {
  ONYX_TRACE("end_query");
  if (impl_->active_query < 0) throw Error("end_query: no query is active");
  impl_->active_query = -1;
}
uint64_t Context::query_result(int id) {
  if (id < 0 || id >= static_cast<int>(impl_->query_value.size()))
    throw Error("query_result: unknown query " + std::to_string(id));
  if (id == impl_->active_query) throw Error("query_result: query " + std::to_string(id) + " is still active");
  if (impl_->query_slot[id] >= 0) flush();
  const uint64_t v = impl_->query_value[id];
  ONYX_TRACE("query_result", id, static_cast<unsigned long long>(v));
  return v;
}

// ---- recording ----
int Context::current_state_index() {
  if (state_dirty_ || impl_->states.empty()) {
    state_->shade.per_pixel_lighting = lighting_.enabled && lighting_.per_pixel;
    state_->shade.color_material = color_material_;
    state_->shade.lighting =
        state_->shade.per_pixel_lighting ? std::make_shared<const LightingSnapshot>(lighting_) : nullptr;
    state_->shade.texture = texture_;
    state_->shade.texture_image = texture_.enabled ? texture_image_ : nullptr;
    state_->shade.fog = fog_;
    state_->shade.depth_color = depth_color_;
    impl_->states.push_back(*state_);
    state_dirty_ = false;
  }
  return static_cast<int>(impl_->states.size()) - 1;
}

void Context::push_command(Command&& cmd) {
  Impl& m = *impl_;
  const int pass = current_pass();
  if (m.pass_slot[pass] < 0) {
    m.pass_slot[pass] = static_cast<int>(m.batch_passes.size());
    m.batch_passes.push_back(pass);
  }
  cmd.pass = m.pass_slot[pass];
  if (cmd.type == Command::Type::Draw && m.active_query >= 0) {
    const int q = m.active_query;
    if (m.query_slot[q] < 0) {
      m.query_slot[q] = static_cast<int>(m.batch_queries.size());
      m.batch_queries.push_back(q);
    }
    cmd.query = m.query_slot[q];
  }
  m.passes[pass].commands += 1;
  m.commands.push_back(std::move(cmd));  // binned at the sync (bin_commands)
}

// What a full-screen operation covers: the screen, cut by the scissor when it is enabled.
Rect Context::screen_region() const {
  const Rect screen{0, 0, hw_.width, hw_.height};
  return state_->fs.scissor_enabled ? intersect(state_->fs.scissor, screen) : screen;
}

const RasterSetup& Context::raster_setup() {
  if (raster_dirty_) {
    const Rect fbr{0, 0, hw_.width, hw_.height};
    Rect bounds = intersect(viewport_, fbr);
    if (state_->fs.scissor_enabled) bounds = intersect(bounds, state_->fs.scissor);
    raster_->viewport = viewport_;
    raster_->bounds = bounds;
    raster_->subpixel_bits = hw_.subpixel_bits;
    const ClipSetup g = guard_band_for(viewport_);
    raster_->clip.guard_x = g.guard_x;
    raster_->clip.guard_y = g.guard_y;
    raster_->clip.user_planes = clip_enabled_;
    const bool lit = lighting_.enabled;
    int nvar = kVarColor + 4;
    if (texture_.enabled) nvar = std::max(nvar, kVarTexCoord + 4);
    if (fog_.enabled) nvar = std::max(nvar, kVarFog + 1);
    if (lit && lighting_.two_sided && !lighting_.per_pixel) nvar = std::max(nvar, kVarBackColor + 4);
    if (lit && lighting_.per_pixel) nvar = kVarEyeNormal + 3;
    raster_->clip.nvar = nvar;
    raster_->two_sided_color = lit && lighting_.two_sided && !lighting_.per_pixel;
    raster_dirty_ = false;
  }
  return *raster_;
}

void Context::draw_triangles(const VertexInput& v, std::span<const uint32_t> indices) {
  ONYX_TRACE("draw_triangles", v, indices);
  draw("draw_triangles", v, indices, false);
}
void Context::draw_lines(const VertexInput& v, std::span<const uint32_t> indices) {
  ONYX_TRACE("draw_lines", v, indices);
  draw("draw_lines", v, indices, true);
}

void Context::draw(const char* call, const VertexInput& v, std::span<const uint32_t> indices, bool lines) {
  const size_t nv = v.positions.size();
  const size_t per = lines ? 2 : 3;
  const size_t count = indices.empty() ? nv : indices.size();
  auto size_error = [&](const char* what, size_t n) {
    throw Error(std::string(call) + ": " + what + " has " + std::to_string(n) + " entries but there are " +
                std::to_string(nv) + " positions");
  };
  if (!v.normals.empty() && v.normals.size() != nv) size_error("normals", v.normals.size());
  if (!v.colors.empty() && v.colors.size() != nv) size_error("colors", v.colors.size());
  if (!v.texcoords.empty() && v.texcoords.size() != nv) size_error("texcoords", v.texcoords.size());
  if (count % per != 0)
    throw Error(std::string(call) + ": " + std::to_string(count) + (indices.empty() ? " vertices" : " indices") +
                " is not a multiple of " + std::to_string(per));
  for (size_t i = 0; i < indices.size(); ++i)
    if (indices[i] >= nv)
      throw Error(std::string(call) + ": index " + std::to_string(i) + " is " + std::to_string(indices[i]) +
                  " but there are only " + std::to_string(nv) + " positions");
  for (size_t i = 0; i < nv; ++i) {
    const glm::vec3& p = v.positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw Error(std::string(call) + ": vertex " + std::to_string(i) + " has a non-finite position " + fmt_vec(p));
  }
  if (count == 0) {
    if (impl_->capturing) ++impl_->capture_draws;
    return;
  }

  if (texture_.enabled && !texture_image_)
    throw Error(std::string(call) + ": texturing is enabled but no texture_image was given");
  if (fog_.enabled) {
    try {
      validate(fog_);
    } catch (const Error& e) {
      throw Error(std::string(call) + ": " + e.what());
    }
  }

  // Buffers this draw touches exist from now on.
  const FragmentState& fs = state_->fs;
  if (fs.color_write_mask != 0) fb_->ensure_color(fs.draw_buffer);
  for (int b = 0; b < hw_.depth_buffers; ++b)
    if (fs.depth.func[b] != CompareFunc::None) fb_->ensure_depth(b);
  if (fs.depth.write >= 0) fb_->ensure_depth(fs.depth.write);
  if (fs.stencil.enabled) fb_->ensure_stencil();

  const RasterSetup& rs = raster_setup();
  Impl& m = *impl_;
  UnitCounters& c = m.passes[current_pass()].counters;

  // The geometry stage's state for this draw.
  GeometryState g;
  g.mv = matrix(MatrixMode::ModelView);
  g.mvp = matrix(MatrixMode::Projection) * g.mv;
  g.tex = matrix(MatrixMode::Texture);
  g.lit = lighting_.enabled;
  g.nm = g.lit ? normal_matrix(g.mv) : glm::mat3(1.0f);
  g.per_pixel = lighting_.per_pixel;
  g.two_sided = lighting_.two_sided;
  g.color_material = color_material_;
  g.texture = texture_.enabled;
  g.fog = fog_.enabled;
  g.fog_plane_on = fog_plane_on_;
  g.fog_plane = fog_plane_;
  g.color = current_color_;
  g.normal = current_normal_;
  g.clip_enabled = clip_enabled_;
  for (int k = 0; k < kMaxUserClipPlanes; ++k) g.clip_planes[k] = clip_planes_[k];
  g.texgen = texgen_;
  const bool vertex_lit = g.lit && !g.per_pixel;
  c.geometry_vertices_in += nv;
  if (g.lit) c.geometry_vertices_lit += nv;

  Command cmd;
  cmd.type = Command::Type::Draw;
  cmd.state = static_cast<uint32_t>(current_state_index());
  cmd.tri_begin = m.triangles;
  if (m.capturing) {
    cmd.capture = static_cast<int>(m.capture_draws++);
    m.batch_captures = true;
  }
  const size_t nprim = count / per;
  // A draw wholly outside one clip plane skips the rest of the geometry stage: every vertex
  // outside the plane (its clip position and clip distances from clip_position, as
  // transform_vertices has them) makes every primitive one that setup rejects trivially, and
  // counts as setup counts it.
  auto outside_one_plane = [&] {
    uint32_t all = ~0u;
    ClipVertex cv;  // clip_outcode reads pos and clip only
    for (size_t i = 0; i < nv && all != 0; ++i) {
      clip_position(g, glm::vec4(v.positions[i], 1.0f), cv);
      for (const float x : cv.pos)
        if (!std::isfinite(x)) return false;  // setup counts it non-finite
      all &= clip_outcode(cv, rs.clip);
    }
    return all != 0;
  };
  if (outside_one_plane()) {
    (lines ? c.geometry_lines_in : c.geometry_triangles_in) += nprim;
    c.clip_primitives_rejected += nprim;
    cmd.tri_end = cmd.tri_begin;
    push_command(std::move(cmd));
    return;
  }

  constexpr size_t kPartPrimitives = 256;
  const bool threads = pool_->size() > 1;
  if (threads && nprim < 2 * kPartPrimitives) {
    // Recorded: its state and vertices kept, its geometry stage at the sync with the batch's
    // other recorded draws, in parts on every thread (run_geometry).
    RecordedDraw r;
    r.cmd = static_cast<uint32_t>(m.commands.size());
    r.geometry = static_cast<uint32_t>(m.geometry_states.size());
    r.pass = current_pass();
    r.lines = lines;
    r.nv = nv;
    r.nprim = nprim;
    r.v0 = m.rec_positions.size();
    m.rec_positions.insert(m.rec_positions.end(), v.positions.begin(), v.positions.end());
    // An attribute array is indexed by r.v0 like the positions: padded where draws before gave
    // none (the padding is never read).
    auto keep = [&](auto& to, const auto& from, bool& has) {
      has = !from.empty();
      if (!has) return;
      to.resize(r.v0);
      to.insert(to.end(), from.begin(), from.end());
    };
    keep(m.rec_normals, v.normals, r.normals);
    keep(m.rec_colors, v.colors, r.colors);
    keep(m.rec_texcoords, v.texcoords, r.texcoords);
    r.i0 = m.rec_indices.size();
    r.ni = indices.size();
    m.rec_indices.insert(m.rec_indices.end(), indices.begin(), indices.end());
    if (vertex_lit) {
      if (m.rec_lightings.empty() || m.rec_lighting_version != lighting_version_) {
        m.rec_lightings.emplace_back(lighting_);
        m.rec_lighting_version = lighting_version_;
      }
      g.lighting = static_cast<int>(m.rec_lightings.size()) - 1;
    }
    g.rs = rs;
    m.geometry_states.push_back(g);
    m.recorded.push_back(r);
    push_command(std::move(cmd));
    return;
  }

  // The geometry stage now (draws recorded before this one go first, so the batch's triangles
  // stay in the order of their draws).
  run_geometry();
  cmd.tri_begin = m.triangles;
  std::optional<LightingSnapshot> snapshot;
  if (vertex_lit) snapshot.emplace(lighting_);
  const LightingSnapshot* lit = snapshot ? &*snapshot : nullptr;
  const VertexSource src{
      v.positions.data(), v.normals.empty() ? nullptr : v.normals.data(), v.colors.empty() ? nullptr : v.colors.data(),
      v.texcoords.empty() ? nullptr : v.texcoords.data(), indices.empty() ? nullptr : indices.data()};
  if (threads) {
    // A draw of two parts or more: the geometry stage in parts on every thread (transform and
    // setup of kPartPrimitives primitives each), the parts then appended to the store in order, so
    // the triangles and their numbers are the ones a single thread sets up, bit for bit.
    if (!indices.empty()) {
      m.vertices.resize(nv);
      const size_t nparts = (nv + kPartPrimitives - 1) / kPartPrimitives;
      pool_->run(static_cast<int>(nparts), [&](int k) {
        const size_t first = static_cast<size_t>(k) * kPartPrimitives;
        transform_vertices(g, lit, src, first, std::min(kPartPrimitives, nv - first), m.vertices.data() + first);
      });
    }
    const size_t nparts = (nprim + kPartPrimitives - 1) / kPartPrimitives;
    const size_t part0 = m.take_parts(nparts);
    pool_->run(static_cast<int>(nparts), [&](int k) {
      GeometryPart& part = m.parts[part0 + static_cast<size_t>(k)];
      part.clear();
      const size_t p0 = static_cast<size_t>(k) * kPartPrimitives, np = std::min(kPartPrimitives, nprim - p0);
      part.store.tris.reserve(np);
      part.store.planes.reserve(np * 3 * static_cast<size_t>(1 + rs.clip.nvar));
      part.prim.reserve(np);
      const ClipVertex* vx = m.vertices.data();
      if (indices.empty()) {
        thread_local std::vector<ClipVertex> scratch;  // a worker's transformed vertices, part after part
        scratch.resize(np * per);
        transform_vertices(g, lit, src, p0 * per, np * per, scratch.data());
        vx = scratch.data();
      }
      assemble(rs, lines, src.indices, p0, np, vx, part.store, part.prim, part.c);
    });
    for (size_t k = part0; k < part0 + nparts; ++k) c += m.parts[k].c;
    // The parts copied into the batch's store, one run there: the tiles read a large draw's
    // triangles scattered over megabytes, which the store keeps in huge pages (a part's own store
    // is too small for them, and a tile walking hundreds of 4 KB-paged parts misses the TLB at
    // every triangle: 200,000 small triangles 43 -> 54 ms on two threads).
    const size_t local = m.store.tris.size();
    m.append(m.parts, part0, nparts, *pool_);
    m.add_segment(m.store, m.tri_primitive, local);
    m.parts_used = part0;  // copied: the parts are free for the batch's next large draw
  } else {
    // One thread: into the batch's own store, with room for the draw's triangles (one per
    // primitive unless clipping splits it).
    reserve_geometric(m.store.tris, m.store.tris.size() + nprim);
    reserve_geometric(m.store.planes, m.store.planes.size() + nprim * 3 * static_cast<size_t>(1 + rs.clip.nvar));
    reserve_geometric(m.tri_primitive, m.tri_primitive.size() + nprim);
    const size_t local = m.store.tris.size();
    if (indices.empty()) {
      // Non-indexed: transform and assemble a chunk at a time, so the transformed vertices are
      // still in the cache when their primitives are set up (the same operations, vertex by vertex).
      constexpr size_t kChunk = 3 * 2 * 128;  // whole triangles and whole lines
      m.vertices.resize(kChunk);
      for (size_t first = 0; first < nv; first += kChunk) {
        const size_t n = std::min(kChunk, nv - first);
        transform_vertices(g, lit, src, first, n, m.vertices.data());
        assemble(rs, lines, nullptr, first / per, n / per, m.vertices.data(), m.store, m.tri_primitive, c);
      }
    } else {
      m.vertices.resize(nv);
      transform_vertices(g, lit, src, 0, nv, m.vertices.data());
      assemble(rs, lines, src.indices, 0, nprim, m.vertices.data(), m.store, m.tri_primitive, c);
    }
    m.add_segment(m.store, m.tri_primitive, local);
  }
  cmd.tri_end = m.triangles;
  push_command(std::move(cmd));
}

// The geometry stage of the draws recorded since the last: parts of consecutive draws of about
// kPart primitives each on every thread, each part a segment of the batch's triangles in order
// (so the triangles and their numbers are the ones a single thread sets up draw by draw).
void Context::run_geometry() {
  Impl& m = *impl_;
  if (m.recorded.empty()) return;
  constexpr size_t kPart = 256;
  // Part k holds the recorded draws first[k] .. first[k + 1] - 1.
  std::vector<size_t>& first = m.part_first;
  first.assign(1, 0);
  size_t prims = 0;
  for (size_t d = 0; d < m.recorded.size(); ++d) {
    prims += m.recorded[d].nprim;
    if (prims >= kPart && d + 1 < m.recorded.size()) {
      first.push_back(d + 1);
      prims = 0;
    }
  }
  first.push_back(m.recorded.size());
  const size_t nparts = first.size() - 1;
  const size_t part0 = m.take_parts(nparts);
  pool_->run(static_cast<int>(nparts), [&](int k) {
    GeometryPart& part = m.parts[part0 + static_cast<size_t>(k)];
    part.clear();
    thread_local std::vector<ClipVertex> scratch;  // a worker's transformed vertices, draw after draw
    for (size_t d = first[static_cast<size_t>(k)]; d < first[static_cast<size_t>(k) + 1]; ++d) {
      const RecordedDraw& r = m.recorded[d];
      const GeometryState& g = m.geometry_states[r.geometry];
      const VertexSource src{m.rec_positions.data() + r.v0, r.normals ? m.rec_normals.data() + r.v0 : nullptr,
                             r.colors ? m.rec_colors.data() + r.v0 : nullptr,
                             r.texcoords ? m.rec_texcoords.data() + r.v0 : nullptr,
                             r.ni ? m.rec_indices.data() + r.i0 : nullptr};
      if (part.runs.empty() || part.runs.back().pass != r.pass) part.runs.push_back(PassRun{r.pass, {}});
      scratch.resize(r.nv);
      const LightingSnapshot* lit = g.lighting >= 0 ? &m.rec_lightings[static_cast<size_t>(g.lighting)] : nullptr;
      transform_vertices(g, lit, src, 0, r.nv, scratch.data());
      const size_t before = part.store.tris.size();
      assemble(g.rs, r.lines, src.indices, 0, r.nprim, scratch.data(), part.store, part.prim, part.runs.back().c);
      part.draw_tris.push_back(static_cast<uint32_t>(part.store.tris.size() - before));
    }
  });
  // Each draw's triangles among the batch's, each part a segment, the counters to their passes.
  for (size_t k = 0; k < nparts; ++k) {
    const GeometryPart& part = m.parts[part0 + k];
    uint32_t at = m.triangles;
    for (size_t d = first[k]; d < first[k + 1]; ++d) {
      Command& cmd = m.commands[m.recorded[d].cmd];
      cmd.tri_begin = at;
      at += part.draw_tris[d - first[k]];
      cmd.tri_end = at;
    }
    m.add_segment(part.store, part.prim, 0);
    for (const PassRun& run : part.runs) m.passes[static_cast<size_t>(run.pass)].counters += run.c;
  }
  m.recorded.clear();
  m.geometry_states.clear();
  m.rec_lightings.clear();
  m.rec_positions.clear();
  m.rec_normals.clear();
  m.rec_colors.clear();
  m.rec_texcoords.clear();
  m.rec_indices.clear();
}

// Every command of the batch binned, in order: a draw's triangles to the tiles their rectangles
// touch, another command to the tiles of its rectangle.
void Context::bin_commands() {
  Impl& m = *impl_;
  SegmentReader reader{m.segments};
  for (size_t ci = 0; ci < m.commands.size(); ++ci) {
    const Command& cmd = m.commands[ci];
    const uint32_t id = static_cast<uint32_t>(ci);
    if (cmd.type != Command::Type::Draw) {
      m.touch(cmd.rect, id);
      continue;
    }
    uint64_t bins = 0;
    for (uint32_t t = cmd.tri_begin; t < cmd.tri_end; ++t) {
      const SetupTriangle& st = reader.tri(t);
      const int tx0 = st.x0 / m.tile, tx1 = (st.x1 - 1) / m.tile;
      const int ty0 = st.y0 / m.tile, ty1 = (st.y1 - 1) / m.tile;
      const bool several = tx0 != tx1 || ty0 != ty1;
      for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx) {
          // A triangle over several tiles skips those its edges reject (a line's or a sliver's
          // bounding box is mostly tiles it misses): the rasterizer's own first test, on the same
          // rectangle, so a skipped tile is one where it would have returned at once.
          if (several && rect_coverage(st, std::max(st.x0, tx * m.tile), std::max(st.y0, ty * m.tile),
                                       std::min(st.x1, (tx + 1) * m.tile), std::min(st.y1, (ty + 1) * m.tile),
                                       hw_.subpixel_bits) == RectCoverage::Outside)
            continue;
          m.bins[static_cast<size_t>(ty) * m.tiles_x + tx].push_back(t);
          m.touch(ty * m.tiles_x + tx, id);
          ++bins;
        }
    }
    m.passes[static_cast<size_t>(m.batch_passes[static_cast<size_t>(cmd.pass)])].counters.setup_tile_bins += bins;
  }
}

// ---- execution ----

void Context::flush() {
  Impl& m = *impl_;
  if (m.commands.empty()) return;
  run_geometry();
  bin_commands();
  // Tiles run in any order on any thread; their results are summed in tile order below (the
  // counters are integers, so the sums do not depend on the order anyway).
  std::sort(m.active_tiles.begin(), m.active_tiles.end());
  const int nactive = static_cast<int>(m.active_tiles.size());
  // Per tile: its results (kept from flush to flush, their memory reused).
  if (m.tile_results.size() < static_cast<size_t>(nactive)) m.tile_results.resize(static_cast<size_t>(nactive));
  std::vector<TileResult>& results = m.tile_results;
  for (int k = 0; k < nactive; ++k) {
    TileResult& r = results[static_cast<size_t>(k)];
    r.runs.clear();
    r.queries.clear();
    r.captured.clear();
  }
  const int S = hw_.subpixel_bits;

  constexpr size_t kPrefetch = 4;
  pool_->run(nactive, [&](int slot) {
    const int tile = m.active_tiles[static_cast<size_t>(slot)];
    const int tx = tile % m.tiles_x, ty = tile / m.tiles_x;
    const Rect tr = intersect(Rect{tx * m.tile, ty * m.tile, m.tile, m.tile}, Rect{0, 0, hw_.width, hw_.height});
    const std::vector<uint32_t>& bin = m.bins[static_cast<size_t>(tile)];
    TileResult& out = results[static_cast<size_t>(slot)];
    size_t cursor = 0;
    // The tile's triangles are read in increasing number: each reader finds a triangle's
    // segment by moving forward only.
    SegmentReader here{m.segments}, ahead1{m.segments}, ahead2{m.segments};
    const std::vector<uint32_t>& list = m.tile_commands[static_cast<size_t>(tile)];
    // The run's counters live on this worker's stack and are stored at each change of pass and
    // at the end: written per span, they would otherwise share cache lines with a neighbouring
    // tile's (small heap blocks side by side) that the other worker is writing (two threads ran
    // the fill passes 18% slower each).
    PassRun run{-1, {}};
    auto store_run = [&] {
      if (run.pass >= 0) out.runs.push_back(run);
    };
    for (size_t li = 0; li < list.size(); ++li) {
      const Command& cmd = m.commands[list[li]];
      if (run.pass != cmd.pass) {
        store_run();
        run = PassRun{cmd.pass, {}};
      }
      UnitCounters& c = run.c;
      switch (cmd.type) {
        case Command::Type::Draw: {
          const DrawState& ds = m.states[cmd.state];
          const uint64_t before = c.occlusion_passed;
          FragmentCaptureSink sink;
          if (cmd.capture >= 0) {
            sink.out = &out.captured;
            sink.draw = static_cast<uint32_t>(cmd.capture);
          }
          while (cursor < bin.size() && bin[cursor] < cmd.tri_begin) ++cursor;
          while (cursor < bin.size() && bin[cursor] < cmd.tri_end) {
            // The store is too large for the cache when a draw has many triangles, and a tile
            // reads its triangles in index order with gaps: fetch the triangles 2k bins ahead, and
            // the planes of those k ahead (whose triangle, fetched k bins ago, is now in cache).
            if (cursor + 2 * kPrefetch < bin.size()) {
              const char* a = reinterpret_cast<const char*>(&ahead2.tri(bin[cursor + 2 * kPrefetch]));
              for (size_t off = 0; off < sizeof(SetupTriangle); off += 64) __builtin_prefetch(a + off);
            }
            if (cursor + kPrefetch < bin.size()) {
              const uint32_t t = bin[cursor + kPrefetch];
              const float* planes = ahead1.planes(t) + ahead1.tri(t).attr;
              __builtin_prefetch(planes);
              __builtin_prefetch(planes + 16);
            }
            const uint32_t ti = bin[cursor++];
            const SetupTriangle& tri = here.tri(ti);
            // A line whose two slivers both reach this tile (its second is the next triangle, so
            // the next bin entry): rasterized together, half the spans.
            if (tri.line_first && !sink.out && cursor < bin.size() && bin[cursor] == ti + 1) {
              ++cursor;
              const SetupTriangle& second = here.tri(ti + 1);
              rasterize_line(tri, here.planes(ti), second, here.planes(ti + 1), ds.fs, ds.shade, S, tr, *fb_, c);
              continue;
            }
            // The primitive numbers are another array read at the triangles' scattered indices:
            // only a capture needs them.
            if (sink.out) sink.primitive = here.prim(ti);
            rasterize_triangle(tri, here.planes(ti), ds.fs, ds.shade, S, tr, *fb_, c, sink.out ? &sink : nullptr);
          }
          if (cmd.query >= 0) out.queries.emplace_back(cmd.query, c.occlusion_passed - before);
          break;
        }
        case Command::Type::Clear: {
          // A clear the tile's next command, another clear, wholly overwrites is counted but not
          // stored (back-to-back clears, as a tiler discards a tile's cleared work).
          const Rect r = intersect(cmd.rect, tr);
          const Command* next = li + 1 < list.size() ? &m.commands[list[li + 1]] : nullptr;
          const bool dead = next && next->type == Command::Type::Clear &&
                            clear_overwrites(next->clear, intersect(next->rect, tr), cmd.clear, r, hw_);
          clear_rect(cmd.clear, *fb_, r, c, !dead);
          break;
        }
        case Command::Type::ApplyStencil: apply_stencil_rect(cmd.stencil, *fb_, intersect(cmd.rect, tr), c); break;
        case Command::Type::Accum: accum_rect(cmd.accum, *fb_, intersect(cmd.rect, tr), c); break;
        case Command::Type::CopyDepth: copy_depth_rect(cmd.src, cmd.dst, *fb_, intersect(cmd.rect, tr), c); break;
        case Command::Type::ColorToDepth:
          copy_color_to_depth_rect(cmd.src, cmd.channel, cmd.dst, *fb_, intersect(cmd.rect, tr), c);
          break;
        case Command::Type::DrawPixels:
          draw_pixels_rect(cmd.dst, cmd.image->rgba8.data(), cmd.image->rgba32f.data(), cmd.color_write_mask, *fb_,
                           intersect(cmd.rect, tr), c);
          break;
      }
    }
    store_run();
  });

  // Sum per-tile results in tile order: deterministic for any thread count.
  for (int k = 0; k < nactive; ++k) {
    const TileResult& r = results[static_cast<size_t>(k)];
    for (const PassRun& run : r.runs) m.passes[static_cast<size_t>(m.batch_passes[run.pass])].counters += run.c;
    for (const auto& [q, n] : r.queries) m.query_value[static_cast<size_t>(m.batch_queries[q])] += n;
    m.captured.insert(m.captured.end(), r.captured.begin(), r.captured.end());
  }
  m.batch_captures = false;
  for (int tile : m.active_tiles) {
    m.bins[static_cast<size_t>(tile)].clear();
    m.tile_commands[static_cast<size_t>(tile)].clear();
  }
  m.active_tiles.clear();
  for (int p : m.batch_passes) m.pass_slot[p] = -1;
  for (int q : m.batch_queries) m.query_slot[q] = -1;
  m.batch_passes.clear();
  m.batch_queries.clear();
  m.commands.clear();
  m.store.clear();
  m.tri_primitive.clear();
  m.segments.clear();
  m.triangles = 0;
  m.parts_used = 0;
  // Keep the current state as the first snapshot of the next batch.
  m.states.clear();
  state_dirty_ = true;
}

void Context::finish() {
  ONYX_TRACE("finish");
  flush();
}

ColorImage Context::read_color(int buffer) {
  ONYX_TRACE("read_color", buffer);
  check_color_buffer("read_color", buffer);
  flush();
  fb_->ensure_color(buffer);
  ColorImage img;
  img.width = hw_.width;
  img.height = hw_.height;
  img.format = hw_.color_format;
  const size_t n = fb_->pixel_count();
  if (hw_.color_format == ColorFormat::RGBA8) {
    img.rgba8.resize(n * 4);
    fb_->to_row_major(fb_->color8(buffer), 1, img.rgba8.data());
  } else {
    img.rgba32f.resize(n * 4);
    fb_->to_row_major(fb_->color32f(buffer), 4, img.rgba32f.data());
  }
  return img;
}

DepthImage Context::read_depth(int buffer) {
  ONYX_TRACE("read_depth", buffer);
  check_depth_buffer("read_depth", buffer);
  flush();
  fb_->ensure_depth(buffer);
  DepthImage img;
  img.width = hw_.width;
  img.height = hw_.height;
  img.format = hw_.depth_format;
  img.values.resize(fb_->pixel_count());
  fb_->to_row_major(fb_->depth(buffer), 1, img.values.data());
  return img;
}

StencilImage Context::read_stencil() {
  ONYX_TRACE("read_stencil");
  check_stencil("read_stencil");
  flush();
  fb_->ensure_stencil();
  StencilImage img;
  img.width = hw_.width;
  img.height = hw_.height;
  img.bits = hw_.stencil_bits;
  img.values.resize(fb_->pixel_count());
  fb_->to_row_major(fb_->stencil(), 1, img.values.data());
  return img;
}

AccumImage Context::read_accum() {
  ONYX_TRACE("read_accum");
  check_accum("read_accum");
  flush();
  fb_->ensure_accum();
  AccumImage img;
  img.width = hw_.width;
  img.height = hw_.height;
  img.format = hw_.accum_format;
  const size_t n = fb_->pixel_count() * 4;
  if (hw_.accum_format == AccumFormat::Float32) {
    img.values.resize(n);
    fb_->to_row_major(fb_->accum32f(), 4, img.values.data());
  } else {
    img.raw16.resize(n);
    fb_->to_row_major(fb_->accum16(), 4, img.raw16.data());
    img.values.resize(n);
    for (size_t i = 0; i < n; ++i) img.values[i] = static_cast<float>(img.raw16[i]) / 32767.0f;
  }
  return img;
}

PixelValues Context::read_pixel(int x, int y) {
  if (x < 0 || y < 0 || x >= hw_.width || y >= hw_.height)
    throw Error("read_pixel: (" + std::to_string(x) + ", " + std::to_string(y) + ") is outside the " +
                std::to_string(hw_.width) + "x" + std::to_string(hw_.height) + " frame");
  flush();
  PixelValues p;
  const size_t i = fb_->index(x, y);
  for (int b = 0; b < std::min(hw_.color_buffers, PixelValues::kMaxBuffers); ++b) {
    if (!fb_->has_color(b)) continue;
    p.has_color[b] = true;
    if (hw_.color_format == ColorFormat::RGBA8) {
      const auto* c = reinterpret_cast<const uint8_t*>(fb_->color8(b) + i);
      for (int k = 0; k < 4; ++k) p.color[b][k] = static_cast<float>(c[k]) / 255.0f;
    } else {
      for (int k = 0; k < 4; ++k) p.color[b][k] = fb_->color32f(b)[i * 4 + k];
    }
  }
  for (int b = 0; b < std::min(hw_.depth_buffers, PixelValues::kMaxBuffers); ++b) {
    if (!fb_->has_depth(b)) continue;
    p.has_depth[b] = true;
    p.depth_raw[b] = fb_->depth(b)[i];
    p.depth[b] = depth_to_unit(p.depth_raw[b], hw_.depth_format);
  }
  if (fb_->has_stencil()) {
    p.has_stencil = true;
    p.stencil = fb_->stencil()[i];
  }
  if (fb_->has_accum()) {
    p.has_accum = true;
    for (int k = 0; k < 4; ++k)
      p.accum[k] = hw_.accum_format == AccumFormat::Float32 ? fb_->accum32f()[i * 4 + k]
                                                            : static_cast<float>(fb_->accum16()[i * 4 + k]) / 32767.0f;
  }
  return p;
}

FrameStats Context::stats() {
  flush();
  FrameStats s;
  s.passes.reserve(impl_->passes.size());
  for (size_t i = 0; i < impl_->passes.size(); ++i) s.passes.push_back(impl_->passes[i]);
  for (const auto& p : s.passes) s.total += p.counters;
  return s;
}

void Context::reset_stats() {
  ONYX_TRACE("reset_stats");
  flush();
  if (!impl_->pass_stack.empty()) throw Error("reset_stats: a pass is still open");
  impl_->passes.clear();
  impl_->pass_slot.clear();
  impl_->unscoped = -1;
}

void keep_freed_memory_mapped() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 256 << 20);  // blocks below 256 MB from the heap, not their own mapping
  mallopt(M_TRIM_THRESHOLD, 1 << 30);    // the heap's free top is kept up to 1 GB
  mallopt(M_TOP_PAD, 64 << 20);          // and grows 64 MB at a time (address space, not pages)
#endif
  keep_freed_planes();
}

bool Context::has_color_buffer(int i) const { return i >= 0 && i < hw_.color_buffers && fb_->has_color(i); }
bool Context::has_depth_buffer(int i) const { return i >= 0 && i < hw_.depth_buffers && fb_->has_depth(i); }
bool Context::has_stencil_buffer() const { return fb_->has_stencil(); }
bool Context::has_accum_buffer() const { return fb_->has_accum(); }

}  // namespace onyx
