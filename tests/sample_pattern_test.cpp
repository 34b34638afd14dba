// techniques/sample_pattern: the patterns' ranges, means and strata are checked against the
// layouts the header documents, rebuilt here; Halton against radical inverses worked by hand;
// the tables' quality against uniform random sets from the standard's bit-exact mt19937_64 (not
// the library's generator); star_discrepancy against a brute-force count and sampled boxes; the
// concentric map against libm's sin and cos and equal-area bins. The bits of every pattern are
// pinned by a hash, the same for g++ and clang++.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "techniques/sample_pattern.hpp"

namespace onyx {
namespace {

using Points = std::vector<glm::dvec2>;
constexpr SamplePattern kAll[] = {SamplePattern::Table, SamplePattern::Stratified, SamplePattern::Halton};
constexpr uint64_t kSeeds[] = {0, 1, 2, 0xFFFFFFFFFFFFFFFFull};

bool in_square(const glm::dvec2& p) { return p.x >= -0.5 && p.x < 0.5 && p.y >= -0.5 && p.y < 0.5; }

glm::dvec2 mean(const Points& pts) {
  glm::dvec2 m(0.0);
  for (const glm::dvec2& p : pts) m += p;
  return m / static_cast<double>(pts.size());
}

bool same_bits(const Points& a, const Points& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::bit_cast<uint64_t>(a[i].x) != std::bit_cast<uint64_t>(b[i].x) ||
        std::bit_cast<uint64_t>(a[i].y) != std::bit_cast<uint64_t>(b[i].y))
      return false;
  return true;
}

Points uniform_random(int n, std::mt19937_64& rng) {
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1p-53 - 0.5; };
  Points p;
  for (int i = 0; i < n; ++i) {
    const double x = u();
    p.emplace_back(x, u());
  }
  return p;
}

// The stratified layout as the header documents it: rows = floor(sqrt(n)), the first n % rows
// rows with one column more, row heights in proportion to their columns.
struct Row {
  int cols;
  double y0, y1;
};
std::vector<Row> strata_rows(int n) {
  int rows = 1;
  while ((rows + 1) * (rows + 1) <= n) ++rows;
  std::vector<Row> out;
  int below = 0;
  for (int r = 0; r < rows; ++r) {
    const int cols = n / rows + (r < n % rows ? 1 : 0);
    out.push_back({cols, static_cast<double>(below) / n - 0.5, static_cast<double>(below + cols) / n - 0.5});
    below += cols;
  }
  return out;
}

// ---- names and errors ----------------------------------------------------------------------

TEST(SamplePatternNames, RoundTripAndUnknown) {
  for (SamplePattern p : kAll) EXPECT_EQ(parse_enum<SamplePattern>(to_string(p)), p);
  EXPECT_EQ(to_string(SamplePattern::Table), "table");
  EXPECT_EQ(to_string(SamplePattern::Stratified), "stratified");
  EXPECT_EQ(to_string(SamplePattern::Halton), "halton");
  EXPECT_EQ(parse_enum<SamplePattern>("HALTON"), SamplePattern::Halton);
  for (const char* bad : {"", "jitter", "tables", "halton2", " table"})
    EXPECT_FALSE(parse_enum<SamplePattern>(bad)) << bad;
  // A value outside the table (a cast) has no name; the trace writes "?" before the API refuses it.
  EXPECT_FALSE(is_valid(static_cast<SamplePattern>(7)));
  EXPECT_EQ(to_string(static_cast<SamplePattern>(7)), "?");
}

void expect_error(SamplePattern p, int n, const std::string& part) {
  try {
    (void)sample_pattern(p, n);
    ADD_FAILURE() << to_string(p) << " n = " << n << " did not throw";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("sample_pattern"), std::string::npos) << what;
    EXPECT_NE(what.find("n = " + std::to_string(n)), std::string::npos) << what;
    EXPECT_NE(what.find(part), std::string::npos) << what;
  }
}

TEST(SamplePatternErrors, SizesOutOfRangeAndMissingTables) {
  for (SamplePattern p : kAll)
    for (int n : {0, -1, 1025, 1 << 30}) expect_error(p, n, "1..1024");
  for (int n : {7, 10, 65, 67, 100, 1024})
    expect_error(SamplePattern::Table, n, "2, 3, 4, 5, 6, 8, 9, 12, 16, 24, 32, 66");
  EXPECT_THROW((void)sample_pattern(static_cast<SamplePattern>(3), 4), Error);
}

// ---- every pattern -------------------------------------------------------------------------

TEST(SamplePatternAll, OnePointIsTheCentre) {
  for (SamplePattern p : kAll)
    for (uint64_t seed : kSeeds) {
      const Points pts = sample_pattern(p, 1, seed);
      ASSERT_EQ(pts.size(), 1u);
      EXPECT_EQ(pts[0], glm::dvec2(0.0)) << to_string(p) << " seed " << seed;
    }
}

TEST(SamplePatternAll, PointsInTheHalfOpenSquare) {
  for (int n : kSampleTableSizes) {
    const Points pts = sample_pattern(SamplePattern::Table, n);
    ASSERT_EQ(pts.size(), static_cast<size_t>(n));
    for (const glm::dvec2& q : pts) EXPECT_TRUE(in_square(q)) << "table " << n << ": " << q.x << ", " << q.y;
  }
  for (SamplePattern p : {SamplePattern::Stratified, SamplePattern::Halton})
    for (uint64_t seed : kSeeds)
      for (int n = 1; n <= kMaxSamplePatternSize; n += n < 100 ? 1 : 37) {
        const Points pts = sample_pattern(p, n, seed);
        ASSERT_EQ(pts.size(), static_cast<size_t>(n));
        for (const glm::dvec2& q : pts)
          ASSERT_TRUE(in_square(q)) << to_string(p) << " n " << n << " seed " << seed << ": " << q.x << ", " << q.y;
      }
}

// Same seed, same bits; another seed, other points; a table is a table whatever the seed.
TEST(SamplePatternAll, SeededReproducibility) {
  for (int n : {2, 16, 66, 1000}) {
    for (SamplePattern p : {SamplePattern::Stratified, SamplePattern::Halton}) {
      EXPECT_TRUE(same_bits(sample_pattern(p, n, 5), sample_pattern(p, n, 5))) << to_string(p) << " " << n;
      const Points a = sample_pattern(p, n, 5), b = sample_pattern(p, n, 6);
      int same = 0;
      for (size_t i = 0; i < a.size(); ++i) same += a[i].x == b[i].x || a[i].y == b[i].y;
      EXPECT_EQ(same, 0) << to_string(p) << " " << n << ": seeds 5 and 6 share coordinates";
    }
  }
  for (int n : kSampleTableSizes)
    for (uint64_t seed : kSeeds)
      EXPECT_TRUE(same_bits(sample_pattern(SamplePattern::Table, n, seed), sample_pattern(SamplePattern::Table, n, 1)))
          << "table " << n << " depends on the seed";
}

// FNV-1a of every coordinate's bits. The constant is the same for g++ and clang++ (CMake's
// -ffp-contract=off; no libm in the generation). A change of algorithm changes it: update it
// then, and say so in the commit.
TEST(SamplePatternAll, BitsArePinned) {
  uint64_t h = 0xCBF29CE484222325ull;
  auto eat = [&](double v) {
    const uint64_t b = std::bit_cast<uint64_t>(v);
    for (int k = 0; k < 8; ++k) h = (h ^ ((b >> (8 * k)) & 0xFF)) * 0x100000001B3ull;
  };
  for (int n : kSampleTableSizes)
    for (const glm::dvec2& q : sample_pattern(SamplePattern::Table, n)) {
      eat(q.x);
      eat(q.y);
    }
  for (SamplePattern p : {SamplePattern::Stratified, SamplePattern::Halton})
    for (uint64_t seed : kSeeds)
      for (int n : {2, 3, 7, 16, 50, 1024})
        for (const glm::dvec2& q : sample_pattern(p, n, seed)) {
          eat(q.x);
          eat(q.y);
        }
  for (int i = 0; i <= 16; ++i)
    for (int j = 0; j <= 16; ++j) {
      const glm::dvec2 d = square_to_disc({i / 16.0 - 0.5, j / 16.0 - 0.5});
      eat(d.x);
      eat(d.y);
    }
  EXPECT_EQ(h, 0xADFC966A4FE710A6ull) << std::hex << "hash 0x" << h;
}

// ---- the tables ----------------------------------------------------------------------------

// n-rooks: the x coordinates are the n column centres (2i + 1 - n) / (2n), each once, and so are
// the y coordinates; so the mean is (0, 0) up to the rounding of the sum (1e-15 here).
TEST(SamplePatternTable, RooksAndZeroMean) {
  for (int n : kSampleTableSizes) {
    const Points pts = sample_pattern(SamplePattern::Table, n);
    std::vector<int> xs(static_cast<size_t>(n), 0), ys(static_cast<size_t>(n), 0);
    for (const glm::dvec2& q : pts)
      for (int i = 0; i < n; ++i) {
        const double c = static_cast<double>(2 * i + 1 - n) / (2.0 * n);
        xs[i] += q.x == c;
        ys[i] += q.y == c;
      }
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(xs[i], 1) << "table " << n << " column " << i;
      EXPECT_EQ(ys[i], 1) << "table " << n << " row " << i;
    }
    const glm::dvec2 m = mean(pts);
    EXPECT_LE(std::abs(m.x), 1e-15) << "table " << n;
    EXPECT_LE(std::abs(m.y), 1e-15) << "table " << n;
  }
}

// Farthest-point order: the first point is the one nearest the centre (the lowest column on a
// tie), each later one is at least as far from those before it as any point after it.
TEST(SamplePatternTable, FarthestPointOrder) {
  auto gap = [](const Points& pts, size_t k, size_t before) {  // from pts[k] to pts[0 .. before)
    double g = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < before; ++j) g = std::min(g, glm::length(pts[k] - pts[j]));
    return g;
  };
  for (int n : kSampleTableSizes) {
    const Points pts = sample_pattern(SamplePattern::Table, n);
    for (size_t k = 1; k < pts.size(); ++k)
      EXPECT_LE(glm::length(pts[0]), glm::length(pts[k]) + 1e-15) << "table " << n << " point " << k;
    for (size_t k = 1; k < pts.size(); ++k)
      for (size_t later = k + 1; later < pts.size(); ++later)
        ASSERT_GE(gap(pts, k, k), gap(pts, later, k) - 1e-15) << "table " << n << " point " << k << " vs " << later;
  }
}

// Star discrepancy below 0.7 times the average of 64 uniform random sets of the same size, and
// below the average of the stratified pattern; minimum distance above 0.8 / sqrt(n) (the tables
// reach 0.88 / sqrt(n) or more, but 0.82 / sqrt(n) at n = 3, where the rooks constraint binds;
// hexagonal packing would give about 1.07 / sqrt(n); random sets average far less).
TEST(SamplePatternTable, BetterSpreadThanRandom) {
  std::mt19937_64 rng(20240611);
  std::printf("    n  D*table  D*random  D*strat  dmin_table  dmin_random\n");
  for (int n : kSampleTableSizes) {
    const Points t = sample_pattern(SamplePattern::Table, n);
    double d_random = 0.0, m_random = 0.0, d_strat = 0.0;
    constexpr int kSets = 64;
    for (int s = 0; s < kSets; ++s) {
      const Points r = uniform_random(n, rng);
      d_random += star_discrepancy(r) / kSets;
      m_random += min_distance(r) / kSets;
      d_strat += star_discrepancy(sample_pattern(SamplePattern::Stratified, n, static_cast<uint64_t>(s + 100))) / kSets;
    }
    const double d = star_discrepancy(t), m = min_distance(t);
    std::printf("  %3d  %7.4f  %8.4f  %7.4f  %10.4f  %11.4f\n", n, d, d_random, d_strat, m, m_random);
    EXPECT_LT(d, 0.7 * d_random) << "table " << n;
    EXPECT_LT(d, d_strat) << "table " << n;
    EXPECT_GT(m, 0.8 / std::sqrt(n)) << "table " << n;
  }
}

// ---- stratified ----------------------------------------------------------------------------

TEST(SamplePatternStratified, OnePointPerStratum) {
  for (int n = 2; n <= kMaxSamplePatternSize; n += n < 200 ? 1 : 41)
    for (uint64_t seed : {uint64_t{0}, uint64_t{9}}) {
      const Points pts = sample_pattern(SamplePattern::Stratified, n, seed);
      const std::vector<Row> rows = strata_rows(n);
      std::vector<std::vector<int>> hits(rows.size());
      for (size_t r = 0; r < rows.size(); ++r) hits[r].assign(static_cast<size_t>(rows[r].cols), 0);
      for (const glm::dvec2& q : pts)
        for (size_t r = 0; r < rows.size(); ++r) {
          if (!(q.y >= rows[r].y0 && q.y < rows[r].y1)) continue;
          const int c = rows[r].cols;
          for (int i = 0; i < c; ++i)
            hits[r][i] += q.x >= static_cast<double>(i) / c - 0.5 && q.x < static_cast<double>(i + 1) / c - 0.5;
        }
      for (size_t r = 0; r < rows.size(); ++r)
        for (int i = 0; i < rows[r].cols; ++i)
          ASSERT_EQ(hits[r][i], 1) << "n " << n << " seed " << seed << " row " << r << " column " << i;
    }
}

// Each point is uniform in its stratum and the strata's centroids average to 0 (equal areas),
// so the mean is 0 with standard deviation sigma = sqrt(sum of side^2 / 12) / n per axis; the
// bound is 5 sigma. (A point always at a stratum's low corner breaks it from n = 9 on.)
TEST(SamplePatternStratified, MeanNearZero) {
  for (int n = 2; n <= kMaxSamplePatternSize; n += n < 100 ? 1 : 29)
    for (uint64_t seed : {uint64_t{3}, uint64_t{4}}) {
      double vx = 0.0, vy = 0.0;
      for (const Row& r : strata_rows(n)) {
        const double w = 1.0 / r.cols, hgt = r.y1 - r.y0;
        vx += r.cols * w * w / 12.0;
        vy += r.cols * hgt * hgt / 12.0;
      }
      const glm::dvec2 m = mean(sample_pattern(SamplePattern::Stratified, n, seed));
      EXPECT_LT(std::abs(m.x), 5.0 * std::sqrt(vx) / n) << "n " << n << " seed " << seed;
      EXPECT_LT(std::abs(m.y), 5.0 * std::sqrt(vy) / n) << "n " << n << " seed " << seed;
    }
}

// ---- Halton --------------------------------------------------------------------------------

// Radical inverses by hand: i = 1..9 is 1, 10, 11, 100, 101, 110, 111, 1000, 1001 in base 2 and
// 1, 2, 10, 11, 12, 20, 21, 22, 100 in base 3; mirrored about the point.
TEST(SamplePatternHalton, HandComputedRadicalInverses) {
  const double x[] = {1.0 / 2, 1.0 / 4, 3.0 / 4, 1.0 / 8, 5.0 / 8, 3.0 / 8, 7.0 / 8, 1.0 / 16, 9.0 / 16};
  const double y[] = {1.0 / 3, 2.0 / 3, 1.0 / 9, 4.0 / 9, 7.0 / 9, 2.0 / 9, 5.0 / 9, 8.0 / 9, 1.0 / 27};
  const Points pts = sample_pattern(SamplePattern::Halton, 9, 0);
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(pts[i].x, x[i] - 0.5) << "index " << i + 1;
    EXPECT_EQ(pts[i].y, y[i] - 0.5) << "index " << i + 1;
  }
  // Index 1 -> (0.5, 1/3) before the shift.
  EXPECT_EQ(pts[0], glm::dvec2(0.0, 1.0 / 3.0 - 0.5));
  // The sequence: a shorter pattern is a prefix of a longer one.
  const Points many = sample_pattern(SamplePattern::Halton, 500, 0);
  EXPECT_TRUE(same_bits(Points(many.begin(), many.begin() + 9), pts));
}

// seed != 0: every point moves by the same offset, modulo 1.
TEST(SamplePatternHalton, SeedIsOneRotation) {
  const Points h = sample_pattern(SamplePattern::Halton, 300, 0);
  for (uint64_t seed : {uint64_t{1}, uint64_t{77}}) {
    const Points r = sample_pattern(SamplePattern::Halton, 300, seed);
    auto frac = [](double v) { return v - std::floor(v); };
    const glm::dvec2 o(frac(r[0].x - h[0].x), frac(r[0].y - h[0].y));
    EXPECT_GT(o.x + o.y, 0.0) << "seed " << seed << " did not rotate";
    for (size_t i = 0; i < h.size(); ++i) {
      const double ex = std::abs(frac(r[i].x - h[i].x) - o.x), ey = std::abs(frac(r[i].y - h[i].y) - o.y);
      EXPECT_LT(std::min(ex, 1.0 - ex), 1e-15) << "seed " << seed << " point " << i;
      EXPECT_LT(std::min(ey, 1.0 - ey), 1e-15) << "seed " << seed << " point " << i;
    }
  }
}

// ---- the figures ---------------------------------------------------------------------------

// All boxes with corner coordinates from the points' and 1, counted directly: O(n^3).
double brute_star_discrepancy(const Points& pts) {
  std::vector<double> xs{1.0}, ys{1.0};
  for (const glm::dvec2& p : pts) xs.push_back(p.x + 0.5), ys.push_back(p.y + 0.5);
  const double n = static_cast<double>(pts.size());
  double d = 0.0;
  for (double a : xs)
    for (double b : ys) {
      int open = 0, closed = 0;
      for (const glm::dvec2& p : pts) {
        open += p.x + 0.5 < a && p.y + 0.5 < b;
        closed += p.x + 0.5 <= a && p.y + 0.5 <= b;
      }
      d = std::max({d, a * b - open / n, closed / n - a * b});
    }
  return d;
}

TEST(SamplePatternFigures, StarDiscrepancy) {
  // One point at q = (a, b) in [0, 1)^2: max(1 - a b, a, b).
  EXPECT_DOUBLE_EQ(star_discrepancy({{0.0, 0.0}}), 0.75);
  EXPECT_DOUBLE_EQ(star_discrepancy({{0.25, -0.25}}), std::max({1.0 - 0.75 * 0.25, 0.75, 0.25}));
  // The 2 x 2 grid of cell centres: the closed box [0, 3/4]^2 holds all 4 in 9/16 of the area.
  EXPECT_DOUBLE_EQ(star_discrepancy({{-0.25, -0.25}, {0.25, -0.25}, {-0.25, 0.25}, {0.25, 0.25}}), 7.0 / 16.0);
  // Random sets, with repeated coordinates too: the brute force, and no sampled box beyond it.
  std::mt19937_64 rng(7);
  for (int n : {1, 2, 5, 17, 40}) {
    Points p = uniform_random(n, rng);
    if (n > 2) p[1].x = p[0].x, p[2].y = p[0].y;
    const double d = star_discrepancy(p);
    EXPECT_NEAR(d, brute_star_discrepancy(p), 1e-15) << "n " << n;
    double sampled = 0.0;
    for (int i = 1; i <= 64; ++i)
      for (int j = 1; j <= 64; ++j) {
        const double a = i / 64.0, b = j / 64.0;
        int c = 0;
        for (const glm::dvec2& q : p) c += q.x + 0.5 < a && q.y + 0.5 < b;
        sampled = std::max(sampled, std::abs(c / static_cast<double>(n) - a * b));
      }
    EXPECT_LE(sampled, d + 1e-15) << "n " << n;
    EXPECT_GT(sampled, d - 0.1) << "n " << n;
  }
  EXPECT_THROW((void)star_discrepancy({}), Error);
  EXPECT_THROW((void)star_discrepancy({{0.0, 0.0}, {0.6, 0.0}}), Error);
  EXPECT_THROW((void)star_discrepancy({{std::nan(""), 0.0}}), Error);
}

TEST(SamplePatternFigures, MinDistance) {
  EXPECT_EQ(min_distance({}), std::numeric_limits<double>::infinity());
  EXPECT_EQ(min_distance({{0.1, 0.2}}), std::numeric_limits<double>::infinity());
  EXPECT_DOUBLE_EQ(min_distance({{0.0, 0.0}, {0.3, 0.4}, {-0.4, 0.0}, {0.3, -0.4}}), 0.4);
  EXPECT_EQ(min_distance({{0.1, 0.1}, {0.1, 0.1}}), 0.0);
}

// ---- the concentric map --------------------------------------------------------------------

TEST(SquareToDisc, CornersEdgesCentre) {
  EXPECT_EQ(square_to_disc({0.0, 0.0}), glm::dvec2(0.0));
  for (double sx : {-0.5, 0.5})
    for (double sy : {-0.5, 0.5}) {
      const glm::dvec2 d = square_to_disc({sx, sy});
      EXPECT_NEAR(glm::length(d), 1.0, 1e-15) << sx << ", " << sy;
      EXPECT_NEAR(d.x, sx * std::numbers::sqrt2, 1e-15);
      EXPECT_NEAR(d.y, sy * std::numbers::sqrt2, 1e-15);
    }
  EXPECT_EQ(square_to_disc({0.5, 0.0}), glm::dvec2(1.0, 0.0));
  EXPECT_EQ(square_to_disc({0.0, -0.5}), glm::dvec2(0.0, -1.0));
  EXPECT_EQ(square_to_disc({-0.5, 0.0}), glm::dvec2(-1.0, 0.0));
}

// The square of half-size h / 2 goes to the circle of radius h, at Shirley and Chiu's angle
// (here with libm's sin and cos: the polynomial is within 1e-15).
TEST(SquareToDisc, ConcentricSquaresToCircles) {
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) {
      const glm::dvec2 s(i / 40.0 - 0.5, j / 40.0 - 0.5);
      const double a = 2.0 * s.x, b = 2.0 * s.y;
      const glm::dvec2 d = square_to_disc(s);
      EXPECT_NEAR(glm::length(d), std::max(std::abs(a), std::abs(b)), 1e-15) << s.x << ", " << s.y;
      if (a == 0.0 && b == 0.0) continue;
      const double quarter = std::numbers::pi / 4.0;
      const glm::dvec2 want = std::abs(a) > std::abs(b)
                                  ? glm::dvec2(a * std::cos(quarter * b / a), a * std::sin(quarter * b / a))
                                  : glm::dvec2(b * std::sin(quarter * a / b), b * std::cos(quarter * a / b));
      EXPECT_NEAR(d.x, want.x, 1e-15) << s.x << ", " << s.y;
      EXPECT_NEAR(d.y, want.y, 1e-15) << s.x << ", " << s.y;
    }
}

// Areas are preserved: a uniform grid of 200 x 200 cell centres lands with the same share
// (1/32, within 0.002) in each of 32 equal-area bins (4 rings in r^2, 8 sectors), and a quarter
// of it inside r < 0.5.
TEST(SquareToDisc, PreservesAreaFractions) {
  constexpr int kG = 200;
  int bins[4][8] = {};
  int inner = 0;
  for (int i = 0; i < kG; ++i)
    for (int j = 0; j < kG; ++j) {
      const glm::dvec2 d = square_to_disc({(i + 0.5) / kG - 0.5, (j + 0.5) / kG - 0.5});
      const double r2 = glm::dot(d, d);
      ASSERT_LT(r2, 1.0 + 1e-15);
      inner += r2 < 0.25;
      const double phi = std::atan2(d.y, d.x) + std::numbers::pi;  // [0, 2 pi]
      const int ring = std::min(3, static_cast<int>(r2 * 4.0));
      const int sector = std::min(7, static_cast<int>(phi / (std::numbers::pi / 4.0)));
      ++bins[ring][sector];
    }
  const double total = kG * kG;
  EXPECT_NEAR(inner / total, 0.25, 1e-12);
  for (int r = 0; r < 4; ++r)
    for (int s = 0; s < 8; ++s) EXPECT_NEAR(bins[r][s] / total, 1.0 / 32.0, 0.002) << "ring " << r << " sector " << s;
}

}  // namespace
}  // namespace onyx
