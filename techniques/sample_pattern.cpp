#include "techniques/sample_pattern.hpp"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>

#include "pipeline/api.hpp"

namespace onyx {
namespace {

// Output `index` of splitmix64 seeded with `seed` (Steele, Lea and Flood 2014): counter-based,
// so any point of a pattern is computed without the ones before it.
uint64_t splitmix64(uint64_t seed, uint64_t index) {
  uint64_t z = seed + (index + 1) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
// [0, 1), exact: the top 53 bits.
double unit01(uint64_t x) { return static_cast<double>(x >> 11) * 0x1p-53; }

std::string sizes_list() {
  std::string s;
  for (int n : kSampleTableSizes) s += (s.empty() ? "" : ", ") + std::to_string(n);
  return s;
}

// ---- the jitter tables ---------------------------------------------------------------------
// A rooks set of n points: point i at column i, row row[i] (a permutation of 0..n-1). All the
// search is in integers: squared distances in units of the column width 1 / n.

int wrap(int d, int n) {
  d = d < 0 ? -d : d;
  return std::min(d, n - d);
}
int torus_d2(int n, int di, int dr) {
  const int dx = wrap(di, n), dy = wrap(dr, n);
  return dx * dx + dy * dy;
}
int max_torus_d2(int n) { return 2 * (n / 2) * (n / 2); }

// How many pairs are at each squared toroidal distance.
std::vector<int> torus_histogram(const std::vector<int>& row) {
  const int n = static_cast<int>(row.size());
  std::vector<int> h(max_torus_d2(n) + 1, 0);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) ++h[torus_d2(n, i - j, row[i] - row[j])];
  return h;
}

// Morris and Mitchell's maximin order: the set whose sorted pair distances are lexicographically
// larger is better, i.e. fewer pairs at the shortest distance where the histograms differ.
bool better_histogram(const std::vector<int>& a, const std::vector<int>& b) {
  for (size_t d = 0; d < a.size(); ++d)
    if (a[d] != b[d]) return a[d] < b[d];
  return false;
}

// Swap the rows of two points while that improves the histogram (first improvement, in a fixed
// order), to a local optimum. A swap changes the 2 (n - 2) pairs with one of the two points; the
// net change per distance tells whether the histogram improves, in O(n). A swap making a pair
// shorter than the shortest one now is worse at once (most swaps, near the optimum).
void hill_climb(std::vector<int>& row) {
  const int n = static_cast<int>(row.size()), w = 2 * n - 1;
  std::vector<int> tab(static_cast<size_t>(w * w));  // torus_d2 by offsets -(n-1)..n-1
  for (int di = 1 - n; di < n; ++di)
    for (int dr = 1 - n; dr < n; ++dr) tab[(di + n - 1) * w + dr + n - 1] = torus_d2(n, di, dr);
  auto d2 = [&](int di, int dr) { return tab[(di + n - 1) * w + dr + n - 1]; };
  std::vector<int> hist = torus_histogram(row);
  int shortest = 1;
  while (hist[shortest] == 0) ++shortest;
  std::vector<int> delta(hist.size(), 0);
  std::vector<int> touched;
  touched.reserve(static_cast<size_t>(4 * n));
  auto add = [&](int d, int v) {
    touched.push_back(d);
    delta[d] += v;
  };
  for (bool improved = true; improved;) {
    improved = false;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) {
        const int ra = row[a], rb = row[b];
        touched.clear();
        bool worse = false;
        for (int k = 0; k < n && !worse; ++k) {
          if (k == a || k == b) continue;
          const int na = d2(a - k, rb - row[k]), nb = d2(b - k, ra - row[k]);
          worse = na < shortest || nb < shortest;
          add(na, +1);
          add(nb, +1);
        }
        if (!worse)
          for (int k = 0; k < n; ++k) {
            if (k == a || k == b) continue;
            add(d2(a - k, ra - row[k]), -1);
            add(d2(b - k, rb - row[k]), -1);
          }
        int first = INT_MAX;
        if (!worse)
          for (int d : touched)
            if (delta[d] != 0) first = std::min(first, d);
        const bool gain = first != INT_MAX && delta[first] < 0;
        for (int d : touched) {
          if (gain) hist[d] += delta[d];
          delta[d] = 0;
        }
        if (gain) {
          std::swap(row[a], row[b]);
          while (hist[shortest] == 0) ++shortest;
          improved = true;
        }
      }
  }
}

// The rooks set's points in the square; column and row c go to the centre (2c + 1 - n) / (2n).
std::vector<glm::dvec2> rooks_points(const std::vector<int>& row, const std::vector<int>& order) {
  const int n = static_cast<int>(row.size());
  const double w = 2.0 * n;
  std::vector<glm::dvec2> pts;
  pts.reserve(order.size());
  for (int i : order)
    pts.emplace_back(static_cast<double>(2 * i + 1 - n) / w, static_cast<double>(2 * row[i] + 1 - n) / w);
  return pts;
}

// The smallest squared plain (not toroidal) distance and how many pairs have it; {0, 0} as soon
// as a pair is nearer than `floor`.
std::pair<int, int> plain_min(const std::vector<int>& row, int floor) {
  const int n = static_cast<int>(row.size());
  int best = INT_MAX, count = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const int dr = row[i] - row[j], d = (i - j) * (i - j) + dr * dr;
      if (d < floor) return {0, 0};
      if (d < best) {
        best = d;
        count = 1;
      } else if (d == best) {
        ++count;
      }
    }
  return {best, count};
}

// Each point the farthest (plain distance) from those before it; the first the nearest the
// centre. Ties: the lower column.
std::vector<int> farthest_point_order(const std::vector<int>& row) {
  const int n = static_cast<int>(row.size());
  auto d2 = [&](int i, int j) {  // in half-columns, from the centre when j < 0
    const int xi = 2 * i + 1 - n, yi = 2 * row[i] + 1 - n;
    const int xj = j < 0 ? 0 : 2 * j + 1 - n, yj = j < 0 ? 0 : 2 * row[j] + 1 - n;
    return (xi - xj) * (xi - xj) + (yi - yj) * (yi - yj);
  };
  std::vector<int> order;
  std::vector<int> nearest(static_cast<size_t>(n), INT_MAX);  // to the chosen ones
  std::vector<bool> used(static_cast<size_t>(n), false);
  int next = 0;
  for (int i = 1; i < n; ++i)
    if (d2(i, -1) < d2(next, -1)) next = i;
  for (int k = 0; k < n; ++k) {
    order.push_back(next);
    used[next] = true;
    int far = -1;
    for (int i = 0; i < n; ++i) {
      if (used[i]) continue;
      nearest[i] = std::min(nearest[i], d2(i, next));
      if (far < 0 || nearest[i] > nearest[far]) far = i;
    }
    next = far;
  }
  return order;
}

std::vector<glm::dvec2> build_table(int n) {
  // Restarts from counter-based random permutations; more for the small, cheap tables. (More
  // restarts, e.g. 4096 / n, find the same minimum distances for every size.)
  const int restarts = std::max(4, 256 / n);
  std::vector<std::vector<int>> finalists;  // the restarts with the best histogram
  std::vector<int> best_hist;
  for (int r = 0; r < restarts; ++r) {
    std::vector<int> row(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) row[i] = i;
    const uint64_t key = (static_cast<uint64_t>(n) << 32) | static_cast<uint64_t>(r);
    for (int i = n - 1; i > 0; --i) {  // Fisher-Yates
      const uint64_t j = splitmix64(key, static_cast<uint64_t>(i)) % static_cast<uint64_t>(i + 1);
      std::swap(row[i], row[static_cast<int>(j)]);
    }
    hill_climb(row);
    std::vector<int> hist = torus_histogram(row);
    if (finalists.empty() || better_histogram(hist, best_hist)) {
      finalists.clear();
      best_hist = std::move(hist);
    } else if (hist != best_hist) {
      continue;
    }
    finalists.push_back(std::move(row));
  }
  // The torus does not see cyclic shifts and reflections; the square does. Take the finalist,
  // shift and reflection with the largest plain minimum distance (then the fewest pairs at it, then the
  // lowest star discrepancy; the 4 reflections in x and y give the anchored boxes all the
  // orientations that matter, as it does not see the transposition).
  std::vector<int> chosen;
  std::pair<int, int> chosen_min{0, 0};
  double chosen_disc = 0.0;
  std::vector<int> identity(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) identity[i] = i;
  for (const std::vector<int>& finalist : finalists)
    for (int flip = 0; flip < 4; ++flip)
      for (int sx = 0; sx < n; ++sx)
        for (int sy = 0; sy < n; ++sy) {
          std::vector<int> row(static_cast<size_t>(n));
          for (int i = 0; i < n; ++i) {
            const int c = flip & 1 ? n - 1 - i : i, r = flip & 2 ? n - 1 - finalist[i] : finalist[i];
            row[(c + sx) % n] = (r + sy) % n;
          }
          const std::pair<int, int> m = plain_min(row, chosen_min.first);
          const bool wider =
              m.first > chosen_min.first || (m.first == chosen_min.first && m.second < chosen_min.second);
          if (!chosen.empty() && !wider && m != chosen_min) continue;
          const double disc = star_discrepancy(rooks_points(row, identity));
          if (chosen.empty() || wider || disc < chosen_disc) {
            chosen = std::move(row);
            chosen_min = m;
            chosen_disc = disc;
          }
        }
  return rooks_points(chosen, farthest_point_order(chosen));
}

// Each table is built on first use, once (call_once makes that thread-safe).
const std::vector<glm::dvec2>& table(int n) {
  static std::array<std::once_flag, kSampleTableSizes.size()> built;
  static std::array<std::vector<glm::dvec2>, kSampleTableSizes.size()> tables;
  for (size_t k = 0; k < kSampleTableSizes.size(); ++k)
    if (kSampleTableSizes[k] == n) {
      std::call_once(built[k], [&] { tables[k] = build_table(n); });
      return tables[k];
    }
  throw Error("sample_pattern(table, n = " + std::to_string(n) + "): no table of that size; the tables have " +
              sizes_list() + " points (or n = 1); use stratified or halton for other counts");
}

// ---- stratified and Halton -----------------------------------------------------------------

int isqrt(int n) {
  int r = static_cast<int>(std::sqrt(static_cast<double>(n)));
  while (r * r > n) --r;
  while ((r + 1) * (r + 1) <= n) ++r;
  return r;
}

// lo + u (hi - lo) for u in [0, 1), kept below hi where rounding would reach it.
double within(double lo, double hi, double u) {
  const double t = lo + u * (hi - lo);
  return t < hi ? t : std::nextafter(hi, lo);
}

std::vector<glm::dvec2> stratified(int n, uint64_t seed) {
  std::vector<glm::dvec2> pts;
  pts.reserve(static_cast<size_t>(n));
  const int rows = isqrt(n), base = n / rows, extra = n % rows;
  int below = 0;  // points in the rows below
  uint64_t k = 0;
  for (int r = 0; r < rows; ++r) {
    const int cols = base + (r < extra ? 1 : 0);
    const double y0 = static_cast<double>(below) / n - 0.5, y1 = static_cast<double>(below + cols) / n - 0.5;
    for (int c = 0; c < cols; ++c, ++k) {
      const double x0 = static_cast<double>(c) / cols - 0.5, x1 = static_cast<double>(c + 1) / cols - 0.5;
      pts.emplace_back(within(x0, x1, unit01(splitmix64(seed, 2 * k))),
                       within(y0, y1, unit01(splitmix64(seed, 2 * k + 1))));
    }
    below += cols;
  }
  return pts;
}

// The radical inverse of i in base b: its digits mirrored about the point, as one correctly
// rounded division of integers.
double radical_inverse(uint64_t i, uint64_t b) {
  uint64_t num = 0, den = 1;
  for (; i > 0; i /= b) {
    num = num * b + i % b;
    den *= b;
  }
  return static_cast<double>(num) / static_cast<double>(den);
}

std::vector<glm::dvec2> halton(int n, uint64_t seed) {
  const double ox = seed == 0 ? 0.0 : unit01(splitmix64(seed, 0));
  const double oy = seed == 0 ? 0.0 : unit01(splitmix64(seed, 1));
  auto rotate = [](double h, double o) {
    const double t = h + o;  // in [0, 2); t - 1 is exact
    return (t >= 1.0 ? t - 1.0 : t) - 0.5;
  };
  std::vector<glm::dvec2> pts;
  pts.reserve(static_cast<size_t>(n));
  for (uint64_t i = 1; i <= static_cast<uint64_t>(n); ++i)
    pts.emplace_back(rotate(radical_inverse(i, 2), ox), rotate(radical_inverse(i, 3), oy));
  return pts;
}

// sin and cos of |t| <= pi/4 by their Taylor series in Horner form (the first omitted terms are
// below 1e-19).
void sin_cos(double t, double& s, double& c) {
  const double t2 = t * t;
  s = 1.0;
  for (int k = 8; k >= 1; --k) s = 1.0 - t2 * s / static_cast<double>((2 * k) * (2 * k + 1));
  s *= t;
  c = 1.0;
  for (int k = 9; k >= 1; --k) c = 1.0 - t2 * c / static_cast<double>((2 * k - 1) * (2 * k));
}

}  // namespace

std::vector<glm::dvec2> sample_pattern(SamplePattern p, int n, uint64_t seed) {
  if (!is_valid(p))
    throw Error("sample_pattern: pattern " + std::to_string(static_cast<int>(p)) + " is not a sample pattern (" +
                enum_alternatives<SamplePattern>() + ")");
  if (n < 1 || n > kMaxSamplePatternSize)
    throw Error("sample_pattern(" + std::string(to_string(p)) + ", n = " + std::to_string(n) + "): n must be in 1.." +
                std::to_string(kMaxSamplePatternSize));
  if (n == 1) return {glm::dvec2(0.0)};
  switch (p) {
    case SamplePattern::Table: return table(n);
    case SamplePattern::Stratified: return stratified(n, seed);
    case SamplePattern::Halton: return halton(n, seed);
  }
  return {};  // not reached
}

glm::dvec2 square_to_disc(const glm::dvec2& s) {
  const double a = 2.0 * s.x, b = 2.0 * s.y;
  if (a == 0.0 && b == 0.0) return glm::dvec2(0.0);
  constexpr double kQuarterPi = std::numbers::pi / 4.0;
  double sn = 0.0, cs = 0.0;
  // The wedge |a| > |b| (left and right): radius |a|, angle (pi/4) (b / a) from the x axis;
  // the other wedge: radius |b|, angle (pi/4) (a / b) from the y axis.
  if (std::abs(a) > std::abs(b)) {
    sin_cos(kQuarterPi * (b / a), sn, cs);
    return {a * cs, a * sn};
  }
  sin_cos(kQuarterPi * (a / b), sn, cs);
  return {b * sn, b * cs};
}

double star_discrepancy(const std::vector<glm::dvec2>& pts) {
  if (pts.empty()) throw Error("star_discrepancy: no points");
  const size_t n = pts.size();
  std::vector<glm::dvec2> q(n);
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec2& p = pts[i];
    if (!(p.x >= -0.5 && p.x <= 0.5 && p.y >= -0.5 && p.y <= 0.5))
      throw Error("star_discrepancy: point " + std::to_string(i) + " (" + std::to_string(p.x) + ", " +
                  std::to_string(p.y) + ") is outside [-0.5, 0.5]^2");
    q[i] = p + 0.5;
  }
  // Critical coordinates: the points' and 1 (Niederreiter 1992, section 2.1).
  std::vector<double> ys(n);
  for (size_t i = 0; i < n; ++i) ys[i] = q[i].y;
  ys.push_back(1.0);
  std::sort(ys.begin(), ys.end());
  ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
  std::sort(q.begin(), q.end(), [](const glm::dvec2& u, const glm::dvec2& v) { return u.x < v.x; });
  std::vector<double> xs;
  for (const glm::dvec2& p : q) xs.push_back(p.x);
  xs.push_back(1.0);
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());

  // cnt[j]: the points so far (x below the current a) whose y is ys[j].
  std::vector<int> cnt(ys.size(), 0);
  const double dn = static_cast<double>(n);
  double d = 0.0;
  size_t next = 0;
  for (double a : xs) {
    // Open boxes [0, a) x [0, b): the area exceeds the share.
    int below = 0;
    for (size_t j = 0; j < ys.size(); ++j) {
      d = std::max(d, a * ys[j] - static_cast<double>(below) / dn);
      below += cnt[j];
    }
    // Closed boxes [0, a] x [0, b] (limits of boxes just beyond): the share exceeds the area.
    for (; next < n && q[next].x == a; ++next) ++cnt[std::lower_bound(ys.begin(), ys.end(), q[next].y) - ys.begin()];
    int upto = 0;
    for (size_t j = 0; j < ys.size(); ++j) {
      upto += cnt[j];
      d = std::max(d, static_cast<double>(upto) / dn - a * ys[j]);
    }
  }
  return d;
}

double min_distance(const std::vector<glm::dvec2>& pts) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < pts.size(); ++i)
    for (size_t j = i + 1; j < pts.size(); ++j) {
      const glm::dvec2 d = pts[i] - pts[j];
      best = std::min(best, d.x * d.x + d.y * d.y);
    }
  return std::sqrt(best);
}

}  // namespace onyx
