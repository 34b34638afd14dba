#include "techniques/radiosity.hpp"

#include <algorithm>
#include <atomic>
#include <climits>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>

#include <embree3/rtcore.h>

#include "pipeline/api.hpp"

namespace onyx {
namespace {

constexpr double kPi = std::numbers::pi;
// Occlusion rays run over the parameter interval [kEndGap, 1 - kEndGap] of the segment between
// their two end points (and skip the two end patches by a filter): an occluder within 1e-4 of the
// segment's length of either end is not seen, a coplanar neighbour of an end patch never is.
constexpr float kEndGap = 1e-4f;

// ---- validation ----------------------------------------------------------------------------

std::string vec_string(const glm::dvec3& v) {
  return "(" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z) + ")";
}

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void check_inputs(const std::vector<RadiosityPatch>& patches, const std::vector<RadiosityLight>& lights,
                  const RadiosityOptions& opt) {
  const std::string call = "solve_radiosity: ";
  if (patches.size() > static_cast<size_t>(INT_MAX))
    throw Error(call + std::to_string(patches.size()) + " patches are more than " + std::to_string(INT_MAX));
  for (size_t i = 0; i < patches.size(); ++i) {
    const RadiosityPatch& p = patches[i];
    const std::string name = call + "patch " + std::to_string(i) + ": ";
    for (int k = 0; k < 3; ++k)
      if (!finite(p.v[k]))
        throw Error(name + "vertex " + std::to_string(k) + " = " + vec_string(p.v[k]) + " is not finite");
    const glm::dvec3 e1 = p.v[1] - p.v[0], e2 = p.v[2] - p.v[0], e3 = p.v[2] - p.v[1];
    const double longest2 = std::max({glm::dot(e1, e1), glm::dot(e2, e2), glm::dot(e3, e3)});
    // Zero area, or so thin that its normal is rounding noise.
    if (!(glm::length(glm::cross(e1, e2)) > 1e-12 * longest2))
      throw Error(name + "degenerate (zero-area) triangle " + vec_string(p.v[0]) + " " + vec_string(p.v[1]) + " " +
                  vec_string(p.v[2]));
    for (int c = 0; c < 3; ++c)
      if (!(p.reflectance[c] >= 0.0 && p.reflectance[c] < 1.0))
        throw Error(name + "reflectance " + vec_string(p.reflectance) + " must be in [0, 1) per channel");
    if (!finite(p.emission) || p.emission.x < 0.0 || p.emission.y < 0.0 || p.emission.z < 0.0)
      throw Error(name + "emission " + vec_string(p.emission) + " must be finite and >= 0");
  }
  for (size_t l = 0; l < lights.size(); ++l) {
    const RadiosityLight& light = lights[l];
    const std::string name = call + "light " + std::to_string(l) + ": ";
    if (!finite(light.position)) throw Error(name + "position " + vec_string(light.position) + " is not finite");
    if (!finite(light.intensity) || light.intensity.x < 0.0 || light.intensity.y < 0.0 || light.intensity.z < 0.0)
      throw Error(name + "intensity " + vec_string(light.intensity) + " must be finite and >= 0");
    if (!finite(light.spot_direction) || !std::isfinite(light.spot_cos_cutoff) || !std::isfinite(light.spot_exponent) ||
        light.spot_exponent < 0.0 || light.spot_cos_cutoff > 1.0)
      throw Error(name + "spot (direction " + vec_string(light.spot_direction) + ", cos cutoff " +
                  std::to_string(light.spot_cos_cutoff) + ", exponent " + std::to_string(light.spot_exponent) +
                  ") must be finite, the exponent >= 0 and the cos cutoff <= 1");
  }
  if (opt.shooter_samples < 1)
    throw Error(call + "shooter_samples = " + std::to_string(opt.shooter_samples) + " must be >= 1");
  if (opt.receiver_points != 1 && opt.receiver_points != 3 && opt.receiver_points != 6)
    throw Error(call + "receiver_points = " + std::to_string(opt.receiver_points) + " must be 1, 3 or 6");
  if (opt.shots < 0) throw Error(call + "shots = " + std::to_string(opt.shots) + " must be >= 0");
  if (opt.max_shots < 0) throw Error(call + "max_shots = " + std::to_string(opt.max_shots) + " must be >= 0");
  if (opt.threads < 0) throw Error(call + "threads = " + std::to_string(opt.threads) + " must be >= 0");
  if (!(std::isfinite(opt.threshold) && opt.threshold >= 0.0))
    throw Error(call + "threshold = " + std::to_string(opt.threshold) + " must be finite and >= 0");
}

// ---- receiver quadrature -------------------------------------------------------------------

struct QuadraturePoint {
  double b0, b1, b2, weight;
};

// Symmetric rules on the triangle with positive weights summing to 1: the centroid; Strang and
// Fix's 3-point rule (degree 2); Dunavant's 6-point rule (degree 4). All points are interior,
// so rays from them never start on an edge shared with a neighbour.
std::vector<QuadraturePoint> receiver_rule(int points) {
  if (points == 1) return {{1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 1.0}};
  if (points == 3) {
    const double a = 2.0 / 3.0, b = 1.0 / 6.0, w = 1.0 / 3.0;
    return {{a, b, b, w}, {b, a, b, w}, {b, b, a, w}};
  }
  const double a1 = 0.445948490915965, b1 = 1.0 - 2.0 * a1, w1 = 0.223381589678011;
  const double a2 = 0.091576213509771, b2 = 1.0 - 2.0 * a2, w2 = 0.109951743655322;
  return {{a1, a1, b1, w1}, {a1, b1, a1, w1}, {b1, a1, a1, w1}, {a2, a2, b2, w2}, {a2, b2, a2, w2}, {b2, a2, a2, w2}};
}

struct Patch {
  glm::dvec3 v[3];
  glm::dvec3 normal;  // unit, front side
  double area;
  double size;                     // sqrt(area): the length scale of plane tolerances
  std::vector<glm::dvec3> points;  // receiver quadrature points
};

Patch make_patch(const RadiosityPatch& p, const std::vector<QuadraturePoint>& rule) {
  Patch q;
  for (int k = 0; k < 3; ++k) q.v[k] = p.v[k];
  const glm::dvec3 c = glm::cross(p.v[1] - p.v[0], p.v[2] - p.v[0]);
  const double len = glm::length(c);
  q.normal = c / len;
  q.area = 0.5 * len;
  q.size = std::sqrt(q.area);
  for (const QuadraturePoint& r : rule) q.points.push_back(r.b0 * p.v[0] + r.b1 * p.v[1] + r.b2 * p.v[2]);
  return q;
}

// ---- the exact point-to-polygon form factor ------------------------------------------------

// Lambert's contour integral: F = -1/(2 pi) sum_k (n . c_k / |c_k|) angle(r_k, r_k+1), c_k =
// r_k x r_k+1, r_k = p_k - x. The minus sign: a polygon whose front faces x winds clockwise seen
// from x. The polygon must lie in x's upper half-space (clipped by the caller).
double point_polygon_form_factor(const glm::dvec3& x, const glm::dvec3& n, const glm::dvec3* poly, int count) {
  double sum = 0.0;
  for (int k = 0; k < count; ++k) {
    const glm::dvec3 r0 = poly[k] - x, r1 = poly[(k + 1) % count] - x;
    const glm::dvec3 c = glm::cross(r0, r1);
    const double cl = glm::length(c);
    if (!(cl > 0.0)) continue;  // x on the edge's line: no contribution
    sum += glm::dot(n, c) / cl * std::atan2(cl, glm::dot(r0, r1));
  }
  return std::max(-sum / (2.0 * kPi), 0.0);
}

// Sutherland-Hodgman: the part of the triangle with dot(n, p - o) >= 0 (at most 4 vertices).
int clip_triangle(const glm::dvec3 (&tri)[3], const glm::dvec3& o, const glm::dvec3& n, glm::dvec3 (&out)[4]) {
  int count = 0;
  for (int k = 0; k < 3; ++k) {
    const glm::dvec3& a = tri[k];
    const glm::dvec3& b = tri[(k + 1) % 3];
    const double da = glm::dot(n, a - o), db = glm::dot(n, b - o);
    if (da >= 0.0) out[count++] = a;
    if ((da >= 0.0) != (db >= 0.0)) out[count++] = a + (b - a) * (da / (da - db));
  }
  return count;
}

// ---- the stratified, seeded shooter samples ------------------------------------------------

uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double uniform01(uint64_t& state) { return static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53; }

// The point at parameter t in [0, 1) of the triangle's Sierpinski curve: newest-vertex
// bisection, the curve entering the triangle at a, leaving at b, apex c; bisecting a-b at m gives
// the halves (a, c, m) and (c, b, m), each half of the area, the curve running through them in
// that order. 52 halvings use every bit of t, so the map carries the uniform measure on [0, 1) to
// the uniform measure on the triangle, and an interval of t to a compact region of that area
// (bisection keeps the shapes to a few similarity classes).
glm::dvec3 sierpinski_point(glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, double t) {
  for (int level = 0; level < 52; ++level) {
    const glm::dvec3 m = 0.5 * (a + b);
    t *= 2.0;
    if (t < 1.0) {
      b = c;
      c = m;
    } else {
      t -= 1.0;
      a = c;
      c = m;
    }
  }
  return (a + b + c) / 3.0;
}

// `count` stratified points on the triangle: one uniform point in each of `count` equal
// intervals of the Sierpinski curve, i.e. in each of `count` compact strata of equal area, for
// any count. The first bisection is of the longest edge. One independent stream per shot, so a
// patch shot twice uses new points; std distributions are not used (their bits differ between
// standard libraries).
std::vector<glm::dvec3> shooter_samples(const Patch& p, int count, uint64_t seed, uint64_t stream) {
  uint64_t state = seed ^ (stream * 0xD1B54A32D192ED03ull);
  splitmix64(state);
  int longest = 0;  // the edge v[k] - v[k+1]
  double longest2 = -1.0;
  for (int k = 0; k < 3; ++k) {
    const glm::dvec3 e = p.v[(k + 1) % 3] - p.v[k];
    if (glm::dot(e, e) > longest2) longest2 = glm::dot(e, e), longest = k;
  }
  const glm::dvec3& a = p.v[longest];
  const glm::dvec3& b = p.v[(longest + 1) % 3];
  const glm::dvec3& c = p.v[(longest + 2) % 3];
  std::vector<glm::dvec3> out;
  out.reserve(static_cast<size_t>(count));
  for (int k = 0; k < count; ++k) out.push_back(sierpinski_point(a, b, c, (k + uniform01(state)) / count));
  return out;
}

// ---- Embree visibility ---------------------------------------------------------------------

// The context a filter sees: Embree's, then the two patches a ray joins (pointer-interconvertible
// because the Embree context is the first member of a standard-layout struct).
struct ExcludeContext {
  RTCIntersectContext base;
  unsigned exclude_a, exclude_b;
};

void exclude_end_patches(const RTCFilterFunctionNArguments* args) {
  const auto* ctx = reinterpret_cast<const ExcludeContext*>(args->context);
  for (unsigned k = 0; k < args->N; ++k) {
    if (args->valid[k] == 0) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, k);
    if (prim == ctx->exclude_a || prim == ctx->exclude_b) args->valid[k] = 0;
  }
}

class Occluder {
 public:
  explicit Occluder(const std::vector<RadiosityPatch>& patches) {
    // One build thread (the scenes are small; no TBB pool to spin up) and the SSE2 kernels on
    // every machine, so that a ray grazing an edge gets the same answer everywhere.
    device_ = rtcNewDevice("threads=1,isa=sse2");
    if (!device_) throw Error("solve_radiosity: Embree device: error " + std::to_string(rtcGetDeviceError(nullptr)));
    if (!rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED)) {
      rtcReleaseDevice(device_);
      throw Error("solve_radiosity: this Embree was built without filter functions (EMBREE_FILTER_FUNCTION)");
    }
    scene_ = rtcNewScene(device_);
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), 3 * patches.size()));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), patches.size()));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      fail("geometry buffers");
    }
    for (size_t i = 0; i < patches.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        for (int c = 0; c < 3; ++c)
          vb[9 * i + 3 * static_cast<size_t>(k) + static_cast<size_t>(c)] = static_cast<float>(patches[i].v[k][c]);
        ib[3 * i + static_cast<size_t>(k)] = static_cast<unsigned>(3 * i + static_cast<size_t>(k));
      }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene_, geom);  // geometry ID 0; primitive ID = patch index
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene_);
    if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) fail("scene build");
  }
  ~Occluder() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  [[noreturn]] void fail(const char* what) {
    const RTCError err = rtcGetDeviceError(device_);
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
    throw Error(std::string("solve_radiosity: Embree ") + what + " failed: error " +
                std::to_string(static_cast<int>(err)));
  }
  Occluder(const Occluder&) = delete;
  Occluder& operator=(const Occluder&) = delete;

  // True if nothing but patches a and b lies on the open segment from..to. Thread-safe.
  bool visible(const glm::dvec3& from, const glm::dvec3& to, int a, int b) const {
    const glm::vec3 o(from), d(to - from);
    RTCRay ray{};
    ray.org_x = o.x, ray.org_y = o.y, ray.org_z = o.z;
    ray.dir_x = d.x, ray.dir_y = d.y, ray.dir_z = d.z;
    ray.tnear = kEndGap;
    ray.tfar = 1.0f - kEndGap;
    ray.mask = 0xFFFFFFFFu;
    ExcludeContext ctx;
    rtcInitIntersectContext(&ctx.base);
    ctx.base.filter = exclude_end_patches;
    ctx.exclude_a = static_cast<unsigned>(a);
    ctx.exclude_b = static_cast<unsigned>(b);
    rtcOccluded1(scene_, &ctx.base, &ray);
    return ray.tfar >= 0.0f;  // Embree sets tfar to -inf on a hit
  }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

// ---- a pool of workers over receivers ------------------------------------------------------

// run(count, job) calls job(j) once for every j in [0, count) on the caller and the helper
// threads. Jobs write only their own j's slot, so which thread runs which j never shows.
class Workers {
 public:
  explicit Workers(int threads) {
    for (int t = 1; t < threads; ++t) helpers_.emplace_back([this] { helper(); });
  }
  ~Workers() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    start_.notify_all();
    for (std::thread& t : helpers_) t.join();
  }
  Workers(const Workers&) = delete;
  Workers& operator=(const Workers&) = delete;

  void run(int count, const std::function<void(int)>& job) {
    if (helpers_.empty()) {
      for (int j = 0; j < count; ++j) job(j);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = &job;
      count_ = count;
      next_.store(0);
      busy_ = static_cast<int>(helpers_.size());
      ++generation_;
    }
    start_.notify_all();
    work();
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return busy_ == 0; });
  }

 private:
  void work() {
    for (int j = next_.fetch_add(1); j < count_; j = next_.fetch_add(1)) (*job_)(j);
  }
  void helper() {
    uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        start_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      work();
      std::lock_guard<std::mutex> lock(mutex_);
      if (--busy_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> helpers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(int)>* job_ = nullptr;
  int count_ = 0;
  std::atomic<int> next_{0};
  uint64_t generation_ = 0;
  int busy_ = 0;
  bool stop_ = false;
};

// ---- the solver ----------------------------------------------------------------------------

double channel_sum(const glm::dvec3& v) { return v.x + v.y + v.z; }

class Solver {
 public:
  Solver(const std::vector<RadiosityPatch>& patches, const std::vector<RadiosityLight>& lights,
         const RadiosityOptions& opt)
      : in_(patches),
        lights_(lights),
        opt_(opt),
        rule_(receiver_rule(opt.receiver_points)),
        occluder_(patches),
        workers_(thread_count(opt.threads, static_cast<int>(patches.size()))) {
    for (const RadiosityPatch& p : patches) patch_.push_back(make_patch(p, rule_));
    const size_t n = patches.size();
    sol_.total.assign(n, glm::dvec3(0.0));
    sol_.direct.assign(n, glm::dvec3(0.0));
    unshot_.assign(n, glm::dvec3(0.0));
    factor_.assign(n, 0.0);
  }

  RadiositySolution solve(const std::function<void(int, double)>& progress) {
    first_bounce();
    report(progress);
    const int limit = opt_.shots > 0 ? opt_.shots : opt_.max_shots;
    while (sol_.shots < limit) {
      if (opt_.shots == 0 && channel_sum(sol_.power_unshot) < opt_.threshold * shot_in_all_) break;
      int shooter = -1;
      double most = 0.0;
      for (size_t i = 0; i < patch_.size(); ++i) {
        const double power = channel_sum(unshot_[i]) * patch_[i].area;
        if (power > most) most = power, shooter = static_cast<int>(i);  // strict: ties to the lowest index
      }
      if (shooter < 0) break;  // nothing left to shoot
      const glm::dvec3 dB = unshot_[static_cast<size_t>(shooter)];
      unshot_[static_cast<size_t>(shooter)] = glm::dvec3(0.0);
      shoot(shooter, dB, false);
      ++sol_.shots;
      report(progress);
    }
    return std::move(sol_);
  }

 private:
  static int thread_count(int requested, int patches) {
    int t = requested > 0 ? requested : static_cast<int>(std::thread::hardware_concurrency());
    return std::clamp(t, 1, std::max(patches, 1));
  }

  // The point lights, then each emitting patch's emission, shot once: everything received here is
  // the first bounce (direct). The reflected part of it is the unshot radiosity the loop shoots.
  void first_bounce() {
    const size_t n = patch_.size();
    std::vector<glm::dvec3> irradiance(n, glm::dvec3(0.0));
    if (!lights_.empty())
      workers_.run(static_cast<int>(n), [&](int j) { irradiance[static_cast<size_t>(j)] = light_irradiance(j); });
    for (size_t j = 0; j < n; ++j) {
      const glm::dvec3 received = irradiance[j] * patch_[j].area;
      const glm::dvec3 rho = in_[j].reflectance;
      sol_.power_in += received;
      sol_.power_absorbed += (1.0 - rho) * received;
      const glm::dvec3 B = rho * irradiance[j];
      unshot_[j] += B;
      sol_.direct[j] += in_[j].emission + B;
      sol_.total[j] += in_[j].emission + B;
    }
    shot_in_all_ = channel_sum(sol_.power_in);
    for (size_t i = 0; i < n; ++i) {
      if (channel_sum(in_[i].emission) == 0.0) continue;
      const glm::dvec3 emitted = in_[i].emission * patch_[i].area;
      sol_.power_in += emitted;
      shoot(static_cast<int>(i), in_[i].emission, true);
    }
    update_unshot_power();
  }

  // The mean irradiance over patch j: intensity * (the patch's solid angle seen from the light) /
  // area, exact unoccluded, times the visibility of the light from the receiver points, weighted
  // by their irradiance.
  glm::dvec3 light_irradiance(int j) const {
    const Patch& p = patch_[static_cast<size_t>(j)];
    glm::dvec3 e(0.0);
    for (const RadiosityLight& light : lights_) {
      if (!(glm::dot(p.normal, light.position - p.v[0]) > 0.0)) continue;  // behind the patch
      const bool spot = light.spot_direction != glm::dvec3(0.0);
      const glm::dvec3 axis = spot ? glm::normalize(light.spot_direction) : glm::dvec3(0.0);
      double seen = 0.0, all = 0.0;
      for (size_t m = 0; m < rule_.size(); ++m) {
        const glm::dvec3 d = light.position - p.points[m];
        const double d2 = glm::dot(d, d);
        const double w = rule_[m].weight * glm::dot(p.normal, d) / (d2 * std::sqrt(d2));  // cos / d^2
        all += w;
        // The spot's cone and falloff at the receiver point (1 for a point light).
        double cone = 1.0;
        if (spot) {
          const double c = -glm::dot(axis, d) / std::sqrt(d2);
          cone =
              c >= light.spot_cos_cutoff ? (light.spot_exponent > 0.0 ? std::pow(c, light.spot_exponent) : 1.0) : 0.0;
        }
        if (cone > 0.0 && occluder_.visible(p.points[m], light.position, j, j)) seen += w * cone;
      }
      if (seen == 0.0) continue;
      e += light.intensity * (solid_angle(p, light.position) / p.area * (seen / all));
    }
    return e;
  }

  // Van Oosterom and Strackee 1983: the solid angle of the triangle seen from x.
  static double solid_angle(const Patch& p, const glm::dvec3& x) {
    const glm::dvec3 a = p.v[0] - x, b = p.v[1] - x, c = p.v[2] - x;
    const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    const double num = std::abs(glm::dot(a, glm::cross(b, c)));
    const double den = la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la;
    return 2.0 * std::atan2(num, den);
  }

  // Shoots radiosity dB from patch i: dB_j = rho_j dB F(j -> i) to every receiver j, and books
  // the power. first: the first bounce (received light goes to direct too).
  void shoot(int i, const glm::dvec3& dB, bool first) {
    const Patch& s = patch_[static_cast<size_t>(i)];
    const std::vector<glm::dvec3> samples =
        shooter_samples(s, opt_.shooter_samples, opt_.seed, static_cast<uint64_t>(streams_++));
    workers_.run(static_cast<int>(patch_.size()),
                 [&](int j) { factor_[static_cast<size_t>(j)] = j == i ? 0.0 : form_factor(j, i, samples); });
    const glm::dvec3 shot = dB * s.area;
    glm::dvec3 received_all(0.0);
    for (size_t j = 0; j < patch_.size(); ++j) {
      if (factor_[j] == 0.0) continue;
      const glm::dvec3 rho = in_[j].reflectance;
      const glm::dvec3 received = dB * (patch_[j].area * factor_[j]);  // = shot * F(i -> j)
      received_all += received;
      sol_.power_absorbed += (1.0 - rho) * received;
      const glm::dvec3 dBj = rho * dB * factor_[j];
      unshot_[j] += dBj;
      sol_.total[j] += dBj;
      if (first) sol_.direct[j] += dBj;
    }
    sol_.power_escaped += shot - received_all;
    shot_in_all_ += channel_sum(shot);
    update_unshot_power();
  }

  // F(j -> i): the receiver quadrature of the exact point-to-polygon form factor times the
  // kernel-weighted visibility of the shooter samples.
  double form_factor(int j, int i, const std::vector<glm::dvec3>& samples) const {
    const Patch& r = patch_[static_cast<size_t>(j)];
    const Patch& s = patch_[static_cast<size_t>(i)];
    // Plane tests with a tolerance, so that coplanar and edge-sharing patches are decided by
    // geometry, not by rounding.
    const double tol = 1e-9 * (r.size + s.size + glm::length(r.points[0] - s.points[0]));
    auto above = [&](const Patch& plane, const Patch& p) {
      for (int k = 0; k < 3; ++k)
        if (glm::dot(plane.normal, p.v[k] - plane.v[0]) > tol) return true;
      return false;
    };
    if (!above(s, r) || !above(r, s)) return 0.0;
    glm::dvec3 clipped[4];
    const int count = clip_triangle(s.v, r.v[0], r.normal, clipped);
    if (count < 3) return 0.0;
    double f = 0.0;
    for (size_t m = 0; m < rule_.size(); ++m) {
      const glm::dvec3& x = r.points[m];
      if (!(glm::dot(s.normal, x - s.v[0]) > tol)) continue;  // x behind the shooter
      const double unoccluded = point_polygon_form_factor(x, r.normal, clipped, count);
      if (unoccluded == 0.0) continue;
      double seen = 0.0, all = 0.0;
      for (const glm::dvec3& y : samples) {
        const glm::dvec3 d = y - x;
        const double cos_r = glm::dot(r.normal, d), cos_s = -glm::dot(s.normal, d);  // times |d| each
        if (!(cos_r > 0.0 && cos_s > 0.0)) continue;
        const double d2 = glm::dot(d, d);
        const double w = cos_r * cos_s / (d2 * d2);
        all += w;
        if (occluder_.visible(x, y, j, i)) seen += w;
      }
      double visibility;
      if (all > 0.0) {
        visibility = seen / all;
      } else {  // no sample in the clipped part: one ray to its centroid
        glm::dvec3 c(0.0);
        for (int k = 0; k < count; ++k) c += clipped[k];
        visibility = occluder_.visible(x, c / static_cast<double>(count), j, i) ? 1.0 : 0.0;
      }
      f += rule_[m].weight * unoccluded * visibility;
    }
    return f;
  }

  void update_unshot_power() {
    sol_.power_unshot = glm::dvec3(0.0);
    for (size_t j = 0; j < patch_.size(); ++j) sol_.power_unshot += unshot_[j] * patch_[j].area;
    sol_.unshot_fraction = shot_in_all_ > 0.0 ? channel_sum(sol_.power_unshot) / shot_in_all_ : 0.0;
  }

  void report(const std::function<void(int, double)>& progress) const {
    if (progress) progress(sol_.shots, sol_.unshot_fraction);
  }

  const std::vector<RadiosityPatch>& in_;
  const std::vector<RadiosityLight>& lights_;
  const RadiosityOptions& opt_;
  const std::vector<QuadraturePoint> rule_;
  std::vector<Patch> patch_;
  Occluder occluder_;
  Workers workers_;
  RadiositySolution sol_;
  std::vector<glm::dvec3> unshot_;  // unshot radiosity per patch
  std::vector<double> factor_;      // F(j -> shooter) of the current shot, one slot per receiver
  double shot_in_all_ = 0.0;        // channels summed
  uint64_t streams_ = 0;
};

}  // namespace

std::vector<glm::dvec3> RadiositySolution::indirect() const {
  std::vector<glm::dvec3> out(total.size());
  for (size_t j = 0; j < total.size(); ++j) out[j] = total[j] - direct[j];
  return out;
}

double point_triangle_form_factor(const glm::dvec3& x, const glm::dvec3& n, const glm::dvec3 (&tri)[3]) {
  const glm::dvec3 tn = glm::cross(tri[1] - tri[0], tri[2] - tri[0]);
  if (!(glm::dot(tn, x - tri[0]) > 0.0)) return 0.0;
  glm::dvec3 clipped[4];
  const int count = clip_triangle(tri, x, n, clipped);
  return count < 3 ? 0.0 : point_polygon_form_factor(x, n, clipped, count);
}

RadiositySolution solve_radiosity(const std::vector<RadiosityPatch>& patches, const std::vector<RadiosityLight>& lights,
                                  const RadiosityOptions& opt,
                                  const std::function<void(int shot, double unshot_fraction)>& progress) {
  check_inputs(patches, lights, opt);
  if (patches.empty()) return {};
  Solver solver(patches, lights, opt);
  return solver.solve(progress);
}

}  // namespace onyx
