#include "bench/studies/stability_lib.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "bench/studies/refraction_error_lib.hpp"
#include "pipeline/api.hpp"
#include "techniques/shadow_volumes.hpp"
#include "techniques/specular.hpp"

namespace onyx {
namespace {

constexpr double kPi = 3.14159265358979323846;

double radians(double deg) { return deg * kPi / 180.0; }

// The spacing of floats at |x| (x normal): 2^(floor(log2 |x|) - 23).
double float_ulp(double x) {
  x = std::fabs(x);
  if (!(x > 0.0)) return std::ldexp(1.0, -149);
  int e = 0;
  (void)std::frexp(x, &e);  // x = m 2^e, m in [1/2, 1)
  return std::ldexp(1.0, e - 24);
}

// Projection and modelview such that object (x, y, z) lands at window (x, y) with depth z,
// exactly for coordinates with few enough bits (w and h powers of two): ortho(0, w, 0, h, 0, -1)
// gives z_ndc = 2 z - 1.
void window_projection(Context& ctx, int w, int h) {
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.ortho(0.0f, static_cast<float>(w), 0.0f, static_cast<float>(h), 0.0f, -1.0f);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
}

void draw(Context& ctx, const std::vector<glm::vec3>& pos, const std::vector<uint32_t>& idx, const glm::vec4& colour) {
  ctx.color(colour);
  VertexInput v;
  v.positions = pos;
  ctx.draw_triangles(v, idx);
}

const uint8_t* px(const ColorImage& img, size_t i) { return &img.rgba8[4 * i]; }

bool same_rgb(const uint8_t* a, const uint8_t* b) { return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; }

double segment_distance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * ab));
}

// The pipeline's coverage rule (raster/setup.hpp) on exact coordinates: every edge function
// >= 0 for a counter-clockwise order, > 0 on edges that are neither left nor top. T is int64_t
// (exact) or double.
template <typename T>
bool covers(const T (&x)[3], const T (&y)[3], T px_, T py_) {
  const T area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
  if (area == T(0)) return false;
  const T sign = area > T(0) ? T(1) : T(-1);
  for (int i = 0; i < 3; ++i) {
    const int a = (i + 1) % 3, b = (i + 2) % 3;
    const T e = sign * ((x[b] - x[a]) * (py_ - y[a]) - (y[b] - y[a]) * (px_ - x[a]));
    const T ddx = sign * (x[b] - x[a]), ddy = sign * (y[b] - y[a]);
    const bool top_left = ddy < T(0) || (ddy == T(0) && ddx < T(0));
    if (top_left ? e < T(0) : e <= T(0)) return false;
  }
  return true;
}

// Window coordinates of an eye-space point under projection p for w x h (double).
glm::dvec3 to_window(const glm::dmat4& p, const glm::dvec4& eye, int w, int h) {
  const glm::dvec4 c = p * eye;
  return {(c.x / c.w + 1.0) * 0.5 * w, (c.y / c.w + 1.0) * 0.5 * h, (c.z / c.w) * 0.5 + 0.5};
}

}  // namespace

HardwareConfig stability_hw(int w, int h, DepthFormat depth, int subpixel_bits) {
  HardwareConfig hw;
  hw.width = w;
  hw.height = h;
  hw.color_buffers = 1;
  hw.depth_buffers = 1;
  hw.depth_format = depth;
  hw.stencil_bits = 0;
  hw.accum_format = AccumFormat::None;
  hw.subpixel_bits = subpixel_bits;
  hw.tile_size = 64;
  hw.threads = 1;
  return hw;
}

// ---- 1. depth resolution -------------------------------------------------------------------

double window_depth(double d, double n, double f) { return f * (d - n) / ((f - n) * d); }
double window_depth_slope(double d, double n, double f) { return f * n / ((f - n) * d * d); }

double depth_format_step(DepthFormat f, double z) {
  if (f == DepthFormat::Float32) return float_ulp(z);
  return 1.0 / static_cast<double>((uint64_t{1} << depth_bits(f)) - 1);
}

double depth_separation_for_step(double d, double n, double f, double step, bool float_clip, double spacing) {
  // z_w(d + s) - z_w(d) = K s / (d (d + s)), K = f n / (f - n) exactly; with float clip
  // coordinates K = n (f - d) / (f - n) - spacing / 2 (stability_lib.hpp). One step needs
  // s = step d^2 / (K - step d).
  const double k = float_clip ? n * (f - d) / (f - n) - 0.5 * spacing : f * n / (f - n);
  if (!(k > step * d)) return kUnresolved;
  const double s = step * d * d / (k - step * d);
  return d + s < f ? s : kUnresolved;
}

double DepthResolution::bound() const { return clip_bound + 4.0 * position_bound; }

DepthResolution measure_depth_resolution(DepthFormat f, double ratio, const DepthResolutionOptions& o) {
  constexpr int kCell = 4;
  constexpr float kFov = 40.0f;
  const int n = o.probes, size = n * kCell, count = n * n;
  DepthResolution r;
  r.format = f;
  r.ratio = ratio;
  r.far = o.far;
  r.near = ratio * o.far;
  r.distance = o.distance;
  const float fn = static_cast<float>(r.near), ff = static_cast<float>(r.far);

  // The probes spread over one step of the format in window depth (every alignment of a plane
  // with the quantizer's steps), at least 64 float spacings of the distance (every phase of the
  // float rounding), at most 5% of the distance.
  const double d0 = o.distance;
  r.reversed = o.reversed;
  // Reversed: depth_range(1, 0) stores 1 - z, where a float has its fine steps.
  auto stored = [&](double d) {
    return o.reversed ? 1.0 - window_depth(d, r.near, r.far) : window_depth(d, r.near, r.far);
  };
  const double step0 = depth_format_step(f, stored(d0));
  r.spread = std::clamp(step0 / window_depth_slope(d0, r.near, r.far), 64.0 * float_ulp(d0), 0.05 * d0);
  const double dmax = d0 + r.spread;
  const double step = depth_format_step(f, stored(dmax));
  const glm::mat4 pm = glm::perspective(glm::radians(kFov), 1.0f, fn, ff);
  r.position_bound = float_ulp(static_cast<double>(pm[2][2]) * dmax);
  r.format_bound = depth_separation_for_step(dmax, r.near, r.far, step, false);
  r.clip_bound = depth_separation_for_step(dmax, r.near, r.far, step, true, r.position_bound);

  Context ctx(stability_hw(size, size, f));
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.perspective(kFov, 1.0f, fn, ff);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
  const double t = std::tan(radians(kFov / 2.0));
  std::vector<double> dist(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) dist[static_cast<size_t>(i)] = d0 + r.spread * i / std::max(1, count - 1);
  // Probe i: the square seen through pixel cell (i % n, i / n) at eye distance d.
  auto planes = [&](double s, std::vector<glm::vec3>& pos, std::vector<uint32_t>& idx) {
    pos.clear();
    idx.clear();
    for (int i = 0; i < count; ++i) {
      const double d = dist[static_cast<size_t>(i)] + s;
      const float z = -static_cast<float>(d);
      const int cx = i % n, cy = i / n;
      const double x0 = (2.0 * cx * kCell / size - 1.0) * d * t, x1 = (2.0 * (cx + 1) * kCell / size - 1.0) * d * t;
      const double y0 = (2.0 * cy * kCell / size - 1.0) * d * t, y1 = (2.0 * (cy + 1) * kCell / size - 1.0) * d * t;
      const uint32_t b = static_cast<uint32_t>(pos.size());
      pos.push_back({static_cast<float>(x0), static_cast<float>(y0), z});
      pos.push_back({static_cast<float>(x1), static_cast<float>(y0), z});
      pos.push_back({static_cast<float>(x1), static_cast<float>(y1), z});
      pos.push_back({static_cast<float>(x0), static_cast<float>(y1), z});
      for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) idx.push_back(b + k);
    }
  };
  std::vector<glm::vec3> near_pos, far_pos;
  std::vector<uint32_t> near_idx, far_idx;
  planes(0.0, near_pos, near_idx);
  const glm::vec4 red(1, 0, 0, 1), green(0, 1, 0, 1);
  // LEQUAL: equal depths let the second plane win, so a tie is wrong in one of the two orders
  // (with LESS a far plane quantized to the cleared ZMAX would never be drawn, and look ordered).
  ctx.depth_function(0, o.reversed ? CompareFunc::GEqual : CompareFunc::LEqual);
  ctx.depth_write(0);
  ctx.clear_color(glm::vec4(0, 0, 0, 1));
  ctx.clear_depth(o.reversed ? 0.0 : 1.0);
  if (o.reversed) ctx.depth_range(1.0, 0.0);
  auto ordered = [&](double s) {
    planes(s, far_pos, far_idx);
    std::vector<uint8_t> good(static_cast<size_t>(size) * size, 1);
    for (int order = 0; order < 2; ++order) {
      ctx.clear(kClearColor | kClearDepth);
      if (order == 0) {
        draw(ctx, far_pos, far_idx, green);
        draw(ctx, near_pos, near_idx, red);
      } else {
        draw(ctx, near_pos, near_idx, red);
        draw(ctx, far_pos, far_idx, green);
      }
      const ColorImage img = ctx.read_color(0);
      for (size_t i = 0; i < good.size(); ++i) good[i] &= px(img, i)[0] == 255 && px(img, i)[1] == 0;
    }
    return static_cast<double>(std::count(good.begin(), good.end(), 1)) / static_cast<double>(good.size());
  };
  const double s_max = 0.999 * (r.far - dist.back());
  const int steps = std::max(1, o.steps_per_octave);
  for (int k = -30 * steps;; ++k) {
    const double s = d0 * std::exp2(static_cast<double>(k) / steps);
    if (s > s_max) break;
    r.separations.push_back(s);
    r.fraction.push_back(ordered(s));
  }
  for (size_t i = r.separations.size(); i-- > 0;) {
    if (r.fraction[i] < 1.0) break;
    r.resolved = r.separations[i];
  }
  for (size_t i = 0; i < r.separations.size(); ++i)
    if (r.fraction[i] >= 0.5) {
      r.half = r.separations[i];
      break;
    }
  return r;
}

ColorImage render_zfight(DepthFormat f, double ratio, double far, double lift, int w, int h) {
  Context ctx(stability_hw(w, h, f));
  const float fn = static_cast<float>(ratio * far), ff = static_cast<float>(far);
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.perspective(40.0f, static_cast<float>(w) / static_cast<float>(h), fn, ff);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
  ctx.look_at({0, 0, 0}, {0, -0.25f, -1}, {0, 1, 0});
  ctx.clear_color(glm::vec4(0.62f, 0.75f, 0.9f, 1));
  ctx.clear_depth(1.0);
  ctx.clear(kClearColor | kClearDepth);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_write(0);
  const float x = ff, z = -0.99f * ff;
  auto plane = [&](float y) { return std::vector<glm::vec3>{{-x, y, 0}, {x, y, 0}, {x, y, z}, {-x, y, z}}; };
  const std::vector<uint32_t> idx{0, 1, 2, 0, 2, 3};
  draw(ctx, plane(-1.0f), idx, glm::vec4(0.85f, 0.1f, 0.1f, 1));
  draw(ctx, plane(static_cast<float>(-1.0 + lift)), idx, glm::vec4(0.1f, 0.7f, 0.25f, 1));
  return ctx.read_color(0);
}

// ---- 2. sub-pixel snapping -------------------------------------------------------------------

namespace {

constexpr double kFix = 65536.0;  // positions on a 2^-16 pixel grid: exact in float and int64

double on_grid(double v) { return std::floor(v * kFix) / kFix; }

struct ExactPoly {  // triangles on the 2^-16 grid, and the boundary edges to measure from
  std::vector<glm::dvec2> v;
  std::vector<uint32_t> tris;
  std::vector<std::pair<uint32_t, uint32_t>> boundary;
};

// Chebyshev distance (the larger coordinate difference) from c to the boundary of the box.
double box_boundary_distance(glm::dvec2 c, glm::dvec2 lo, glm::dvec2 hi) {
  if (c.x >= lo.x && c.x <= hi.x && c.y >= lo.y && c.y <= hi.y)
    return std::min({c.x - lo.x, hi.x - c.x, c.y - lo.y, hi.y - c.y});
  return std::max(std::max({lo.x - c.x, 0.0, c.x - hi.x}), std::max({lo.y - c.y, 0.0, c.y - hi.y}));
}

// Renders p white on black at S bits and compares with the exact coverage of its triangles.
// Adds to changed / covered; returns the largest distance of a changed pixel centre from p's
// boundary edges (Euclidean), or with `box` from the boundary of the axis-aligned box
// (box[0], box[1]) in the Chebyshev metric.
double compare_coverage(Context& ctx, int size, const ExactPoly& p, uint64_t& changed, uint64_t& covered,
                        int64_t* snapped_count = nullptr, int64_t* exact_count = nullptr,
                        const glm::dvec2* box = nullptr) {
  std::vector<glm::vec3> pos;
  for (const glm::dvec2& q : p.v) pos.push_back({static_cast<float>(q.x), static_cast<float>(q.y), 0.5f});
  ctx.clear(kClearColor);
  draw(ctx, pos, p.tris, glm::vec4(1, 1, 1, 1));
  const ColorImage img = ctx.read_color(0);
  double worst = 0.0;
  int64_t ns = 0, ne = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const int64_t cx = (2 * int64_t{x} + 1) * 32768, cy = (2 * int64_t{y} + 1) * 32768;
      bool exact = false;
      for (size_t t = 0; t + 2 < p.tris.size() && !exact; t += 3) {
        int64_t tx[3], ty[3];
        for (int k = 0; k < 3; ++k) {
          tx[k] = static_cast<int64_t>(p.v[p.tris[t + static_cast<size_t>(k)]].x * kFix);
          ty[k] = static_cast<int64_t>(p.v[p.tris[t + static_cast<size_t>(k)]].y * kFix);
        }
        exact = covers(tx, ty, cx, cy);
      }
      const bool snapped = px(img, static_cast<size_t>(y) * size + x)[0] == 255;
      ns += snapped;
      ne += exact;
      if (snapped == exact) continue;
      ++changed;
      const glm::dvec2 c(x + 0.5, y + 0.5);
      double d = 1e300;
      if (box) d = box_boundary_distance(c, box[0], box[1]);
      else
        for (const auto& e : p.boundary) d = std::min(d, segment_distance(c, p.v[e.first], p.v[e.second]));
      worst = std::max(worst, d);
    }
  covered += static_cast<uint64_t>(ns);
  if (snapped_count) *snapped_count = ns;
  if (exact_count) *exact_count = ne;
  return worst;
}

ExactPoly rectangle(glm::dvec2 c, double angle, double length, double width) {
  const glm::dvec2 u(std::cos(angle), std::sin(angle)), v(-u.y, u.x);
  ExactPoly p;
  for (glm::dvec2 q : {c - 0.5 * length * u - 0.5 * width * v, c + 0.5 * length * u - 0.5 * width * v,
                       c + 0.5 * length * u + 0.5 * width * v, c - 0.5 * length * u + 0.5 * width * v})
    p.v.push_back({on_grid(q.x), on_grid(q.y)});
  p.tris = {0, 1, 2, 0, 2, 3};
  p.boundary = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  return p;
}

}  // namespace

SubpixelResult measure_subpixel(int bits, const SubpixelOptions& o) {
  SubpixelResult r;
  r.bits = bits;
  r.vertex_bound = std::ldexp(1.0, -(bits + 1));
  r.edge_bound = std::sqrt(2.0) * r.vertex_bound;
  const int n = o.size;
  Context ctx(stability_hw(n, n, DepthFormat::Fixed24, bits));
  window_projection(ctx, n, n);
  ctx.depth_function(0, CompareFunc::Always);
  ctx.depth_write(Context::kNoBuffer);
  ctx.clear_color(glm::vec4(0, 0, 0, 1));
  // Random draws in braced lists and separate declarations: sequenced, so g++ and clang++ draw
  // the same geometry (the order of function arguments is not specified).
  std::mt19937_64 g(o.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double lo = 2.0, hi = n - 2.0;
  // Triangles of every shape: three points in a box of random size.
  for (int i = 0; i < o.triangles; ++i) {
    const double span = std::exp(u01(g) * std::log(0.5 * n));
    const double x0 = lo + u01(g) * (hi - lo - span), y0 = lo + u01(g) * (hi - lo - span);
    ExactPoly p;
    for (int k = 0; k < 3; ++k) p.v.push_back({on_grid(x0 + u01(g) * span), on_grid(y0 + u01(g) * span)});
    p.tris = {0, 1, 2};
    p.boundary = {{0, 1}, {1, 2}, {2, 0}};
    r.max_shift = std::max(r.max_shift, compare_coverage(ctx, n, p, r.changed, r.covered));
  }
  // Axis-aligned rectangles: every edge moves by one coordinate's rounding alone.
  for (int i = 0; i < o.triangles; ++i) {
    const double w = 1.0 + u01(g) * 0.4 * n, h = 1.0 + u01(g) * 0.4 * n;
    const glm::dvec2 c{lo + w / 2 + u01(g) * (hi - lo - w), lo + h / 2 + u01(g) * (hi - lo - h)};
    const ExactPoly p = rectangle(c, 0.0, w, h);
    const glm::dvec2 box[2] = {p.v[0], p.v[2]};
    uint64_t changed = 0, covered = 0;
    r.max_shift_axis = std::max(r.max_shift_axis, compare_coverage(ctx, n, p, changed, covered, nullptr, nullptr, box));
  }
  // Slivers: the count of covered pixels against the exact count, over the exact area.
  for (double width : o.sliver_widths) {
    double sum = 0.0, worst = 0.0;
    for (int i = 0; i < o.slivers; ++i) {
      const double angle = u01(g) * kPi;
      const double half = 0.5 * o.sliver_length;
      const glm::dvec2 c{lo + half + u01(g) * (hi - lo - 2 * half), lo + half + u01(g) * (hi - lo - 2 * half)};
      const ExactPoly p = rectangle(c, angle, o.sliver_length, width);
      uint64_t changed = 0, covered = 0;
      int64_t ns = 0, ne = 0;
      r.max_shift = std::max(r.max_shift, compare_coverage(ctx, n, p, changed, covered, &ns, &ne));
      const double e = static_cast<double>(std::llabs(ns - ne)) / (o.sliver_length * width);
      sum += e;
      worst = std::max(worst, e);
    }
    r.widths.push_back(width);
    r.coverage_mean.push_back(sum / std::max(1, o.slivers));
    r.coverage_max.push_back(worst);
  }
  return r;
}

ColorImage render_subpixel_fan(int bits, int size, int zoom) {
  Context ctx(stability_hw(size, size, DepthFormat::Fixed24, bits));
  window_projection(ctx, size, size);
  ctx.depth_function(0, CompareFunc::Always);
  ctx.depth_write(Context::kNoBuffer);
  ctx.clear_color(glm::vec4(0, 0, 0, 1));
  ColorImage out;
  out.width = out.height = size;
  out.rgba8.assign(static_cast<size_t>(size) * size * 4, 0);
  for (size_t i = 0; i < out.rgba8.size(); i += 4) out.rgba8[i + 3] = 255;
  const glm::dvec2 centre(size / 2.0 + 0.3, size / 2.0 + 0.2);
  for (int k = 0; k < 10; ++k) {
    const double a = kPi * k / 10.0 + 0.05;
    const glm::dvec2 u(std::cos(a), std::sin(a));
    const double len = 0.44 * size;
    ExactPoly p = rectangle(centre + (0.5 * len + 3.0) * u, a, len, 0.3);
    ExactPoly q = rectangle(centre - (0.5 * len + 3.0) * u, a, len, 0.3);
    for (const ExactPoly* e : {&p, &q}) {
      std::vector<glm::vec3> pos;
      for (const glm::dvec2& v : e->v) pos.push_back({static_cast<float>(v.x), static_cast<float>(v.y), 0.5f});
      ctx.clear(kClearColor);
      draw(ctx, pos, e->tris, glm::vec4(1, 1, 1, 1));
      const ColorImage img = ctx.read_color(0);
      for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
          const int64_t cx = (2 * int64_t{x} + 1) * 32768, cy = (2 * int64_t{y} + 1) * 32768;
          bool exact = false;
          for (size_t t = 0; t < 6 && !exact; t += 3) {
            int64_t tx[3], ty[3];
            for (int j = 0; j < 3; ++j) {
              tx[j] = static_cast<int64_t>(e->v[e->tris[t + static_cast<size_t>(j)]].x * kFix);
              ty[j] = static_cast<int64_t>(e->v[e->tris[t + static_cast<size_t>(j)]].y * kFix);
            }
            exact = covers(tx, ty, cx, cy);
          }
          const size_t i = static_cast<size_t>(y) * size + x;
          const bool snapped = px(img, i)[0] == 255;
          uint8_t* d = &out.rgba8[4 * i];
          if (snapped && exact) d[0] = d[1] = d[2] = 255;
          else if (snapped) d[0] = 255, d[1] = 40, d[2] = 40;
          else if (exact) d[0] = 60, d[1] = 120, d[2] = 255;
        }
    }
  }
  if (zoom <= 1) return out;
  ColorImage big;
  big.width = big.height = size * zoom;
  big.rgba8.resize(static_cast<size_t>(big.width) * big.height * 4);
  for (int y = 0; y < big.height; ++y)
    for (int x = 0; x < big.width; ++x)
      std::memcpy(&big.rgba8[4 * (static_cast<size_t>(y) * big.width + x)],
                  &out.rgba8[4 * (static_cast<size_t>(y / zoom) * size + x / zoom)], 4);
  return big;
}

// ---- 3. far from the origin ------------------------------------------------------------------

namespace {

struct OffsetScene {
  std::vector<glm::dvec3> v;  // local (about the object's centre)
  std::vector<uint32_t> tris;
  std::vector<glm::vec4> colour;  // per triangle
};

// A unit cube with a colour per face standing on a floor.
const OffsetScene& offset_scene() {
  static const OffsetScene s = [] {
    OffsetScene o;
    const glm::vec4 faces[6] = {{0.9f, 0.2f, 0.2f, 1}, {0.2f, 0.8f, 0.3f, 1}, {0.25f, 0.35f, 0.9f, 1},
                                {0.9f, 0.8f, 0.2f, 1}, {0.8f, 0.3f, 0.8f, 1}, {0.2f, 0.8f, 0.8f, 1}};
    for (int a = 0; a < 3; ++a)
      for (int sgn = -1; sgn <= 1; sgn += 2) {
        glm::dvec3 nrm(0.0), t1(0.0), t2(0.0);
        nrm[a] = sgn;
        t1[(a + 1) % 3] = 1.0;
        t2[(a + 2) % 3] = 1.0;
        if (sgn < 0) std::swap(t1, t2);
        const uint32_t b = static_cast<uint32_t>(o.v.size());
        for (glm::dvec2 q : {glm::dvec2(-1, -1), glm::dvec2(1, -1), glm::dvec2(1, 1), glm::dvec2(-1, 1)})
          o.v.push_back(0.5 * (nrm + q.x * t1 + q.y * t2));
        for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) o.tris.push_back(b + k);
        o.colour.push_back(faces[a * 2 + (sgn > 0)]);
        o.colour.push_back(faces[a * 2 + (sgn > 0)]);
      }
    const uint32_t b = static_cast<uint32_t>(o.v.size());
    for (glm::dvec2 q : {glm::dvec2(-3, 3), glm::dvec2(3, 3), glm::dvec2(3, -3), glm::dvec2(-3, -3)})
      o.v.push_back({q.x, -0.5, q.y});
    for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) o.tris.push_back(b + k);
    o.colour.push_back({0.55f, 0.55f, 0.55f, 1});
    o.colour.push_back({0.45f, 0.45f, 0.45f, 1});
    return o;
  }();
  return s;
}

glm::dvec3 offset_eye(const OffsetOptions& o) { return glm::normalize(glm::dvec3(3.0, 2.0, 4.0)) * o.camera_distance; }
constexpr double kOffsetNear = 0.5, kOffsetFar = 50.0;

struct OffsetRender {
  ColorImage colour;
  DepthImage depth;
};

OffsetRender offset_render(double offset, const OffsetOptions& o) {
  const OffsetScene& s = offset_scene();
  Context ctx(stability_hw(o.width, o.height, DepthFormat::Fixed24));
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.perspective(static_cast<float>(o.fov_degrees), static_cast<float>(o.width) / static_cast<float>(o.height),
                  static_cast<float>(kOffsetNear), static_cast<float>(kOffsetFar));
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
  const glm::dvec3 base(offset, offset, offset);
  const glm::dvec3 eye = base + offset_eye(o);
  ctx.look_at(glm::vec3(eye), glm::vec3(base), {0, 1, 0});
  ctx.clear_color(glm::vec4(0, 0, 0, 1));
  ctx.clear_depth(1.0);
  ctx.clear(kClearColor | kClearDepth);
  ctx.depth_function(0, CompareFunc::Less);
  ctx.depth_write(0);
  for (size_t t = 0; t < s.colour.size(); ++t) {
    std::vector<glm::vec3> pos;
    for (int k = 0; k < 3; ++k) pos.emplace_back(base + s.v[s.tris[3 * t + static_cast<size_t>(k)]]);
    draw(ctx, pos, {0, 1, 2}, s.colour[t]);
  }
  return {ctx.read_color(0), ctx.read_depth(0)};
}

}  // namespace

bool OffsetResult::broken() const { return max_edge_shift > 1.0; }
double OffsetResult::bound() const { return kOffsetBoundUlps * predicted_px + kOffsetSnap; }

ColorImage render_offset(double offset, const OffsetOptions& o) { return offset_render(offset, o).colour; }

OffsetResult measure_offset(double offset, const OffsetOptions& o) {
  OffsetResult r;
  r.offset = offset;
  const OffsetRender ref = offset_render(0.0, o), cur = offset_render(offset, o);
  // The exact projection of the scene's edges (double, the camera at the origin).
  const OffsetScene& s = offset_scene();
  const glm::dmat4 view = glm::lookAt(offset_eye(o), glm::dvec3(0.0), glm::dvec3(0, 1, 0));
  const glm::dmat4 proj =
      glm::perspective(radians(o.fov_degrees), static_cast<double>(o.width) / o.height, kOffsetNear, kOffsetFar);
  std::vector<glm::dvec2> win;
  for (const glm::dvec3& p : s.v) win.emplace_back(to_window(proj, view * glm::dvec4(p, 1.0), o.width, o.height));
  const uint8_t black[4] = {0, 0, 0, 255};
  // Eye distance (along the view axis) of a window depth.
  auto eye_z = [](double z) { return kOffsetNear * kOffsetFar / (kOffsetFar - z * (kOffsetFar - kOffsetNear)); };
  double nearest = 1e300;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const size_t i = static_cast<size_t>(y) * o.width + x;
      const bool obj = !same_rgb(px(ref.colour, i), black);
      r.object_pixels += obj;
      if (obj) nearest = std::min(nearest, eye_z(ref.depth.unit(i)));
      if (same_rgb(px(ref.colour, i), px(cur.colour, i))) {
        if (obj) {
          const double dz = std::fabs(cur.depth.unit(i) - ref.depth.unit(i));
          r.max_depth = std::max(r.max_depth, dz);
          const double d = eye_z(ref.depth.unit(i));
          r.max_depth_distance = std::max(r.max_depth_distance, dz / window_depth_slope(d, kOffsetNear, kOffsetFar));
        }
        continue;
      }
      ++r.changed;
      const glm::dvec2 c(x + 0.5, y + 0.5);
      double d = 1e300;
      for (size_t t = 0; t + 2 < s.tris.size(); t += 3)
        for (int k = 0; k < 3; ++k)
          d = std::min(d, segment_distance(c, win[s.tris[t + static_cast<size_t>(k)]],
                                           win[s.tris[t + static_cast<size_t>((k + 1) % 3)]]));
      r.max_edge_shift = std::max(r.max_edge_shift, d);
    }
  r.nearest = nearest;
  const double focal = 0.5 * o.height / std::tan(radians(o.fov_degrees / 2.0));
  r.predicted_px = offset > 0.0 ? float_ulp(offset) * focal / nearest : 0.0;
  return r;
}

// ---- 4. grazing view angles ------------------------------------------------------------------

GrazingResult measure_grazing(double angle_degrees, const GrazingOptions& o) {
  GrazingResult r;
  r.angle = angle_degrees;
  const int n = o.size;
  HardwareConfig hw = stability_hw(n, n, o.format);
  hw.stencil_bits = 8;
  Context ctx(hw);
  const double a = radians(angle_degrees);
  const glm::dvec3 eye(0.0, -o.distance * std::sin(a), o.distance * std::cos(a));
  const glm::dvec3 up(0.0, std::cos(a), std::sin(a));
  const float fov = 30.0f, zn = 0.1f, zf = 10.0f;
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_identity();
  ctx.perspective(fov, 1.0f, zn, zf);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_identity();
  // Aimed 0.37 pixel off the plane's centre: at grazing angles the plane's image is a strip about
  // that point's row, which would otherwise lie exactly between two rows of pixel centres.
  const glm::dvec3 target = up * (0.37 * o.distance * std::tan(radians(fov / 2.0)) / (0.5 * n));
  ctx.look_at(glm::vec3(eye), glm::vec3(target), glm::vec3(up));
  // The plane z = 0: the quad (two triangles) and a grid of grid x grid quads, shared vertices.
  // Turned about its normal so that no symmetry of the view makes its snapped corners coplanar.
  const double hs = o.half_size, turn = radians(27.0);
  auto plane_point = [&](double u, double v) {
    return glm::vec3(static_cast<float>(u * std::cos(turn) - v * std::sin(turn)),
                     static_cast<float>(u * std::sin(turn) + v * std::cos(turn)), 0.0f);
  };
  const std::vector<glm::vec3> quad{plane_point(-hs, -hs), plane_point(hs, -hs), plane_point(hs, hs),
                                    plane_point(-hs, hs)};
  const std::vector<uint32_t> diag{0, 1, 2, 0, 2, 3}, rotated{1, 2, 0, 2, 3, 0}, other{0, 1, 3, 1, 2, 3};
  const int g = o.grid;
  std::vector<glm::vec3> grid_pos;
  std::vector<uint32_t> grid_idx;
  for (int j = 0; j <= g; ++j)
    for (int i = 0; i <= g; ++i) grid_pos.push_back(plane_point(-hs + 2.0 * hs * i / g, -hs + 2.0 * hs * j / g));
  for (int j = 0; j < g; ++j)
    for (int i = 0; i < g; ++i) {
      const uint32_t v0 = static_cast<uint32_t>(j * (g + 1) + i), v1 = v0 + 1, v3 = v0 + static_cast<uint32_t>(g + 1),
                     v2 = v3 + 1;
      for (uint32_t k : {v0, v1, v2, v0, v2, v3}) grid_idx.push_back(k);
    }
  const glm::vec4 red(1, 0, 0, 1), blue(0, 0, 1, 1);
  ctx.clear_color(glm::vec4(0, 0, 0, 1));
  ctx.clear_depth(1.0);
  ctx.clear_stencil(0);
  auto first_pass = [&] {
    ctx.clear(kClearColor | kClearDepth | kClearStencil);
    ctx.depth_function(0, CompareFunc::Less);
    ctx.depth_write(0);
    draw(ctx, quad, diag, red);
  };
  // Coverage and slope of the first pass.
  first_pass();
  const DepthImage z = ctx.read_depth(0);
  const uint32_t zclear = quantize_depth(1.0, o.format);
  // The exact projection of the quad (double).
  const glm::dmat4 view = glm::lookAt(eye, target, up);
  const glm::dmat4 proj = glm::perspective(radians(fov), 1.0, static_cast<double>(zn), static_cast<double>(zf));
  double wx[4], wy[4], wz[4];
  for (int k = 0; k < 4; ++k) {
    const glm::dvec3 w = to_window(proj, view * glm::dvec4(glm::dvec3(quad[static_cast<size_t>(k)]), 1.0), n, n);
    wx[k] = w.x;
    wy[k] = w.y;
    wz[k] = w.z;
  }
  {  // The depth plane (window depth is affine on the screen for a plane) from three corners.
    const double x1 = wx[1] - wx[0], y1 = wy[1] - wy[0], x2 = wx[2] - wx[0], y2 = wy[2] - wy[0];
    const double det = x1 * y2 - x2 * y1;
    const double zx = ((wz[1] - wz[0]) * y2 - (wz[2] - wz[0]) * y1) / det;
    const double zy = (x1 * (wz[2] - wz[0]) - x2 * (wz[1] - wz[0])) / det;
    r.slope = std::fabs(zx) + std::fabs(zy);
    r.slope_steps = r.slope / depth_format_step(o.format, 1.0 - 1e-9);
  }
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const size_t i = static_cast<size_t>(y) * n + x;
      r.covered += z.values[i] != zclear;
      const double t0x[3] = {wx[0], wx[1], wx[2]}, t0y[3] = {wy[0], wy[1], wy[2]};
      const double t1x[3] = {wx[0], wx[2], wx[3]}, t1y[3] = {wy[0], wy[2], wy[3]};
      r.exact += covers(t0x, t0y, x + 0.5, y + 0.5) || covers(t1x, t1y, x + 0.5, y + 0.5);
    }
  // The grid, counted in the stencil: every pixel hit at most once, none missed inside.
  ctx.clear(kClearColor | kClearDepth | kClearStencil);
  ctx.depth_function(0, CompareFunc::Always);
  ctx.depth_write(Context::kNoBuffer);
  ctx.stencil_enable(true);
  ctx.stencil_func(CompareFunc::Always, 0, 0xff);
  ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Incr);
  draw(ctx, grid_pos, grid_idx, red);
  ctx.stencil_enable(false);
  const StencilImage st = ctx.read_stencil();
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const size_t i = static_cast<size_t>(y) * n + x;
      r.grid_twice += st.values[i] >= 2;
      if (st.values[i] == 0 && x > 0 && y > 0 && x + 1 < n && y + 1 < n)
        r.grid_holes += st.values[i - 1] && st.values[i + 1] && st.values[i - static_cast<size_t>(n)] &&
                        st.values[i + static_cast<size_t>(n)];
    }
  // The depth-EQUAL redraws.
  auto matched = [&](const std::vector<glm::vec3>& pos, const std::vector<uint32_t>& idx) {
    first_pass();
    ctx.depth_function(0, CompareFunc::Equal);
    ctx.depth_write(Context::kNoBuffer);
    draw(ctx, pos, idx, blue);
    const ColorImage img = ctx.read_color(0);
    uint64_t hit = 0, total = 0;
    for (size_t i = 0; i < static_cast<size_t>(n) * n; ++i) {
      const uint8_t* p = px(img, i);
      hit += p[2] == 255;
      total += p[2] == 255 || p[0] == 255;
    }
    return total ? static_cast<double>(hit) / static_cast<double>(total) : -1.0;
  };
  // The two diagonals' depths where both cover.
  first_pass();
  const DepthImage za = ctx.read_depth(0);
  ctx.clear(kClearDepth);
  draw(ctx, quad, other, red);
  const DepthImage zb = ctx.read_depth(0);
  for (size_t i = 0; i < za.values.size(); ++i)
    if (za.values[i] != zclear && zb.values[i] != zclear)
      r.max_depth_diff = std::max(r.max_depth_diff, std::fabs(za.unit(i) - zb.unit(i)));
  const double step = depth_format_step(o.format, 1.0 - 1e-9);
  r.depth_bound = r.slope * std::ldexp(1.0, -hw.subpixel_bits) + std::ldexp(1.0, -23) + step;
  r.same = matched(quad, diag);
  r.rotated = matched(quad, rotated);
  r.other_diagonal = matched(quad, other);
  r.grid = matched(grid_pos, grid_idx);
  return r;
}

// ---- 5. refraction near the critical angle ---------------------------------------------------

std::vector<CriticalPoint> measure_critical(const CriticalOptions& o) {
  SlabSweep sw;
  sw.ior = 1.0 / o.glass_ior;
  sw.half_width = 3.0;
  sw.half_height = 3.0;
  sw.fov_degrees = o.fov_degrees;
  const SlabSweep::Config block{"block", 0.5, false};
  const double critical = std::asin(1.0 / o.glass_ior) * 180.0 / kPi;
  const std::vector<RefractionCombination> combos{{RefractionViewpoint::Tangent, RefractionCorrection::Image},
                                                  {RefractionViewpoint::Snell, RefractionCorrection::Image}};
  std::vector<CriticalPoint> out;
  for (double off : o.offsets_degrees) {
    CriticalPoint p;
    p.critical = critical;
    p.angle = critical + off;
    RefractionSetup s = slab_setup(sw, block, p.angle, o.size, o.size);
    // A ceiling behind the camera catches the totally reflected rays, so that they end on a
    // surface and a wrong mode is counted as a mismatch, not as a ray out of the scene.
    const double zc = 2.0 * sw.distance, big = 1e3;
    add_trace_group(s, {TraceTriangle{{-big, -big, zc}, {-big, big, zc}, {big, big, zc}, -1, false},
                        TraceTriangle{{-big, -big, zc}, {big, big, zc}, {big, -big, zc}, -1, false}});
    MeasureOptions mo;
    mo.depth = 1;
    const RefractionError e = measure_refraction_error(s, combos, mo);
    p.through = e.through_refractive;
    for (const CombinationError& c : e.combinations) {
      CriticalPoint::Combo k;
      k.label = c.combination.label();
      k.measured = c.stats.count;
      k.mismatched = c.mode_mismatches;
      k.rms = c.stats.rms;
      k.max = c.stats.max;
      k.mismatch_share = e.through_refractive
                             ? static_cast<double>(c.mode_mismatches) / static_cast<double>(e.through_refractive)
                             : 0.0;
      p.combos.push_back(k);
    }
    out.push_back(std::move(p));
  }
  return out;
}

// ---- 6. recursion depth against stencil bits -------------------------------------------------

StencilBudget stencil_budget(int bits) {
  StencilBudget b;
  b.bits = bits;
  b.specular_depth = static_cast<int>(std::min<int64_t>((int64_t{1} << bits) - 1, kMaxSpecularDepth));
  b.shad_zero = shadow_zero(bits);
  b.shad_min = shadow_min(bits);
  b.shadowed_depth =
      static_cast<int>(std::min<int64_t>(std::max<int64_t>(int64_t{b.shad_min} - 1, 0), b.specular_depth));
  const int64_t max = (int64_t{1} << bits) - 1;
  b.shadow_complexity = bits < 2 ? 0 : static_cast<int>(std::min(max - b.shad_zero, int64_t{b.shad_zero} - b.shad_min));
  return b;
}

namespace {

struct Mesh {
  std::vector<glm::vec3> pos;
  std::vector<uint32_t> idx;
  glm::vec4 colour{1.0f};
};

Mesh quad_mesh(glm::vec3 c, glm::vec3 nrm, glm::vec3 up, float hw, float hh, glm::vec4 colour) {
  const glm::vec3 r = glm::normalize(glm::cross(up, nrm)) * hw, u = glm::normalize(up) * hh;
  return {{c - r - u, c + r - u, c + r + u, c - r + u}, {0, 1, 2, 0, 2, 3}, colour};
}

// A closed cube (8 welded vertices, counter-clockwise from outside).
Mesh cube_mesh(glm::vec3 c, float h, glm::vec4 colour) {
  Mesh m;
  m.colour = colour;
  for (int i = 0; i < 8; ++i) m.pos.push_back(c + h * glm::vec3((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1));
  m.idx = {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4, 2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
  return m;
}

void draw_mesh(Context& ctx, const Mesh& m, const glm::mat4& view) {
  ctx.load_matrix(view);
  draw(ctx, m.pos, m.idx, m.colour);
}

// Two parallel mirrors with a box between them, the camera looking at one: depth d shows d
// nested images of the box.
std::vector<uint8_t> render_mirrors(int bits, int depth, uint32_t stencil_limit, int64_t* deepest_images) {
  static const std::vector<Mesh> objects{cube_mesh({0.6f, 0.0f, 0.0f}, 0.25f, {1, 0, 0, 1}),
                                         quad_mesh({0, 0, -1.5f}, {0, 0, 1}, {0, 1, 0}, 4, 3, {0.5f, 0.5f, 0.5f, 1}),
                                         quad_mesh({0, 0, 1.5f}, {0, 0, -1}, {0, 1, 0}, 4, 3, {0, 0.6f, 0.6f, 1})};
  const int W = 96, H = 72;
  HardwareConfig hw = stability_hw(W, H);
  hw.stencil_bits = bits;
  Context ctx(hw);
  SpecularScene scene;
  for (size_t f = 1; f <= 2; ++f) {
    const Mesh* m = &objects[f];
    SpecularFace face;
    face.kind = SpecularFaceKind::Mirror;
    const glm::dvec3 p0(m->pos[0]), p1(m->pos[1]), p2(m->pos[2]);
    const glm::dvec3 nrm = glm::normalize(glm::cross(p1 - p0, p2 - p0));
    face.plane = glm::dvec4(nrm, -glm::dot(nrm, p0));
    for (const glm::vec3& p : m->pos) face.outline.emplace_back(p);
    face.weight = 0.9;
    face.draw_face = [m](Context& c, const glm::mat4& view) {
      c.cull_face(CullMode::None);
      draw_mesh(c, *m, view);
    };
    face.draw_surface = face.draw_face;
    scene.faces.push_back(std::move(face));
  }
  scene.draw_scene = [](Context& c, const SpecularView& v) {
    c.cull_face(CullMode::None);
    c.depth_function(0, CompareFunc::Less);
    c.depth_write(0);
    for (size_t i = 0; i < objects.size(); ++i)
      if (static_cast<int>(i) - 1 != v.face) draw_mesh(c, objects[i], v.view);
  };
  scene.view = glm::lookAt(glm::vec3(0.0f, 0.0f, 1.0f), glm::vec3(0, 0, -1.5f), glm::vec3(0, 1, 0));
  scene.projection = glm::perspective(glm::radians(40.0f), static_cast<float>(W) / H, 0.1f, 100.0f);
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_matrix(scene.projection);
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_matrix(scene.view);
  ctx.clear_color(scene.background);
  ctx.clear_depth(1.0);
  ctx.clear(kClearColor | kClearDepth);
  SpecularOptions opt;
  opt.depth = depth;
  opt.stencil_limit = stencil_limit;
  const SpecularResult res = render_specular(ctx, scene, opt);
  if (deepest_images) *deepest_images = res.levels.empty() ? 0 : res.levels.back().images;
  return ctx.read_color(0).rgba8;
}

// k closed cubes in a column under a point light, over a floor.
bool shadows_accepted(int bits, int k) {
  const int W = 32, H = 32;
  HardwareConfig hw = stability_hw(W, H);
  hw.stencil_bits = bits;
  Context ctx(hw);
  std::vector<Mesh> meshes{quad_mesh({0, -1, 0}, {0, 1, 0}, {0, 0, -1}, 4, 4, {0.7f, 0.7f, 0.7f, 1})};
  ShadowScene scene;
  for (int i = 0; i < k; ++i) {
    meshes.push_back(cube_mesh({0.0f, 0.3f * static_cast<float>(i), 0.0f}, 0.1f, {1, 0, 0, 1}));
    std::vector<glm::dvec3> p(meshes.back().pos.begin(), meshes.back().pos.end());
    scene.casters.push_back(make_shadow_caster("cube " + std::to_string(i), p, meshes.back().idx));
  }
  scene.lights.push_back(ShadowLight{0, glm::dvec4(0.05, 5.0, 0.02, 1.0), glm::dvec3(0.0)});
  scene.view = glm::lookAt(glm::vec3(3, 2, 4), glm::vec3(0, 0, 0), glm::vec3(0, 1, 0));
  scene.draw_ambient = [&](Context& c) {
    c.depth_function(0, CompareFunc::Less);
    c.depth_write(0);
    for (const Mesh& m : meshes) draw_mesh(c, m, scene.view);
  };
  scene.draw_lit = [&](Context& c, int, bool) {
    for (const Mesh& m : meshes) draw_mesh(c, m, scene.view);
  };
  ctx.matrix_mode(MatrixMode::Projection);
  ctx.load_matrix(glm::perspective(glm::radians(50.0f), 1.0f, 0.1f, 200.0f));
  ctx.matrix_mode(MatrixMode::ModelView);
  ctx.load_matrix(scene.view);
  ctx.clear(kClearColor | kClearDepth);
  try {
    render_shadowed(ctx, scene, ShadowOptions{});
  } catch (const Error&) {
    return false;
  }
  return true;
}

}  // namespace

StencilCheck check_stencil_budget(int bits, int max_complexity) {
  StencilCheck c;
  c.bits = bits;
  auto accepted = [&](int depth, uint32_t limit) {
    try {
      render_mirrors(bits, depth, limit, nullptr);
    } catch (const Error&) {
      return false;
    }
    return true;
  };
  for (int d = 0; d <= kMaxSpecularDepth && accepted(d, 0); ++d) c.specular_depth = d;
  const uint32_t limit = shadow_min(bits);
  for (int d = 0; d <= kMaxSpecularDepth && accepted(d, limit); ++d) c.shadowed_depth = d;
  c.shadow_complexity = 0;
  for (int k = 1; k <= max_complexity && shadows_accepted(bits, k); ++k) c.shadow_complexity = k;
  if (c.specular_depth >= 1) {
    int64_t images = 0;
    const std::vector<uint8_t> deep = render_mirrors(bits, c.specular_depth, 0, &images);
    const std::vector<uint8_t> shallower = render_mirrors(bits, c.specular_depth - 1, 0, nullptr);
    c.deepest_level_drawn = images > 0 && deep != shallower;
  }
  return c;
}

// ---- 7. accumulated samples ------------------------------------------------------------------

AccumResult measure_accum(AccumFormat f, AccumPattern pattern, int samples) {
  AccumResult r;
  r.format = f;
  r.pattern = pattern;
  r.samples = samples;
  const int W = 256;
  HardwareConfig hw = stability_hw(W, 1);
  hw.accum_format = f;
  Context ctx(hw);
  ctx.clear_accum(glm::vec4(0.0f));
  ctx.clear(kClearAccum);
  const float v = 1.0f / static_cast<float>(samples);
  std::vector<double> sum(W, 0.0);
  ColorImage img;
  img.width = W;
  img.height = 1;
  img.rgba8.assign(static_cast<size_t>(W) * 4, 255);
  for (int i = 0; i < samples; ++i) {
    for (int x = 0; x < W; ++x) {
      const int c = pattern == AccumPattern::Constant ? x : (x + 97 * i) % 256;
      for (int ch = 0; ch < 3; ++ch)
        img.rgba8[4 * static_cast<size_t>(x) + static_cast<size_t>(ch)] = static_cast<uint8_t>(c);
      sum[static_cast<size_t>(x)] += c;
    }
    ctx.draw_pixels(img);
    ctx.accumulate(AccumOp::Accumulate, v);
  }
  const AccumImage acc = ctx.read_accum();
  ctx.accumulate(AccumOp::Return, 1.0f);
  const ColorImage out = ctx.read_color(0);
  const double n = samples;
  if (f == AccumFormat::Int16) r.value_bound = 255.0 * (n * 0.5 / 32767.0 + std::ldexp(1.0, -24));
  else r.value_bound = 255.0 * (n * std::ldexp(1.0, -25) + 2.0 * std::ldexp(1.0, -24));
  for (int x = 0; x < W; ++x) {
    const size_t i = static_cast<size_t>(x);
    const double mean = sum[i] / n;  // in levels
    const double value = f == AccumFormat::Int16 ? static_cast<double>(acc.raw16[4 * i]) / 32767.0 * 255.0
                                                 : static_cast<double>(acc.values[4 * i]) * 255.0;
    r.max_value_error = std::max(r.max_value_error, std::fabs(value - mean));
    const double ret = out.rgba8[4 * i];
    const double e = std::fabs(ret - mean);
    r.max_return_error = std::max(r.max_return_error, e);
    ++r.pixels;
    r.misrounded += e > 0.5 + 1e-9;
    r.lost += mean > 0.0 && ret == 0.0;
  }
  return r;
}

// ---- 8. depth-EQUAL on long thin quads ------------------------------------------------------

EqualResult measure_equal(double aspect, const EqualOptions& o) {
  EqualResult r;
  r.aspect = aspect;
  const int n = o.size;
  Context ctx(stability_hw(n, n, o.format, o.subpixel_bits));
  window_projection(ctx, n, n);
  ctx.clear_color(glm::vec4(0, 0, 0, 1));
  ctx.clear_depth(1.0);
  std::mt19937_64 g(o.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const std::vector<uint32_t> diag{0, 1, 2, 0, 2, 3}, rotated{1, 2, 0, 2, 3, 0}, other{0, 1, 3, 1, 2, 3};
  const uint32_t zclear = quantize_depth(1.0, o.format);
  uint64_t same = 0, rot = 0, oth = 0;
  const double grad_bound_base = std::ldexp(1.0, -o.subpixel_bits) * o.gradient * std::sqrt(2.0);
  for (int q = 0; q < o.quads; ++q) {
    const double angle = u01(g) * kPi, gdir = u01(g) * 2.0 * kPi;
    const double half = 0.5 * o.length;
    const double m = 2.0 + half;
    const glm::dvec2 c{m + u01(g) * (n - 2 * m), m + u01(g) * (n - 2 * m)};
    const glm::dvec2 u(std::cos(angle), std::sin(angle)), v(-u.y, u.x), gd(std::cos(gdir), std::sin(gdir));
    const double width = o.length * aspect;
    std::vector<glm::vec3> pos;
    for (glm::dvec2 p : {c - half * u - 0.5 * width * v, c + half * u - 0.5 * width * v, c + half * u + 0.5 * width * v,
                         c - half * u + 0.5 * width * v}) {
      p = {on_grid(p.x), on_grid(p.y)};
      const double z = 0.5 + o.gradient * glm::dot(gd, p - c);
      pos.push_back({static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(z)});
    }
    auto pass = [&](const std::vector<uint32_t>& idx, CompareFunc f, bool write) {
      ctx.depth_function(0, f);
      ctx.depth_write(write ? 0 : Context::kNoBuffer);
      const int id = ctx.begin_query();
      draw(ctx, pos, idx, glm::vec4(1, 1, 1, 1));
      ctx.end_query();
      return id;
    };
    ctx.clear(kClearColor | kClearDepth);
    const int w = pass(diag, CompareFunc::Less, true);
    const int s0 = pass(diag, CompareFunc::Equal, false);
    const int s1 = pass(rotated, CompareFunc::Equal, false);
    const int s2 = pass(other, CompareFunc::Equal, false);
    r.written += ctx.query_result(w);
    same += ctx.query_result(s0);
    rot += ctx.query_result(s1);
    oth += ctx.query_result(s2);
    const DepthImage za = ctx.read_depth(0);
    ctx.clear(kClearDepth);
    pass(other, CompareFunc::Less, true);
    const DepthImage zb = ctx.read_depth(0);
    for (size_t i = 0; i < za.values.size(); ++i)
      if (za.values[i] != zclear && zb.values[i] != zclear)
        r.max_depth_diff = std::max(r.max_depth_diff, std::fabs(za.unit(i) - zb.unit(i)));
  }
  // |z_x| + |z_y| <= sqrt(2) |grad z|.
  r.depth_bound = grad_bound_base + std::ldexp(1.0, -23) + depth_format_step(o.format, 0.75);
  const double w = static_cast<double>(std::max<uint64_t>(r.written, 1));
  r.same = static_cast<double>(same) / w;
  r.rotated = static_cast<double>(rot) / w;
  r.other_diagonal = static_cast<double>(oth) / w;
  return r;
}

// ---- pictures --------------------------------------------------------------------------------

Montage montage(const std::vector<ColorImage>& images, int columns) {
  if (images.empty()) throw Error("montage: no images");
  const int cw = images[0].width, ch = images[0].height, gap = 4;
  const int cols = std::max(1, std::min(columns, static_cast<int>(images.size())));
  const int rows = (static_cast<int>(images.size()) + cols - 1) / cols;
  Montage m;
  ColorImage& out = m.image;
  out.width = cols * (cw + gap) + gap;
  out.height = rows * (ch + gap) + gap;
  out.rgba8.assign(static_cast<size_t>(out.width) * static_cast<size_t>(out.height) * 4, 255);  // white gaps
  for (size_t k = 0; k < images.size(); ++k) {
    const ColorImage& img = images[k];
    if (img.width != cw || img.height != ch || img.format != ColorFormat::RGBA8)
      throw Error("montage: the images must be RGBA8 and of one size");
    const int x0 = gap + static_cast<int>(k % static_cast<size_t>(cols)) * (cw + gap);
    const int y0 = gap + static_cast<int>(k / static_cast<size_t>(cols)) * (ch + gap);  // from the top
    m.cells.push_back({x0, y0, cw, ch});
    for (int y = 0; y < ch; ++y)  // rows bottom to top in both
      for (int x = 0; x < cw; ++x) {
        const uint8_t* s = &img.rgba8[4 * (static_cast<size_t>(y) * static_cast<size_t>(cw) + static_cast<size_t>(x))];
        const size_t oy = static_cast<size_t>(out.height - 1 - (y0 + ch - 1 - y));
        uint8_t* d = &out.rgba8[4 * (oy * static_cast<size_t>(out.width) + static_cast<size_t>(x0 + x))];
        d[0] = s[0], d[1] = s[1], d[2] = s[2], d[3] = 255;
      }
  }
  return m;
}

}  // namespace onyx
