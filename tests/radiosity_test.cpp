// techniques/radiosity: the shooting solver against closed forms. The point-to-polygon kernel is
// checked against Howell's catalogue; the solver against the closed-enclosure balance, the
// parallel-squares form factor, an exactly computable partially shadowed form factor (the
// visibility estimate converging as the shooter samples grow), full occlusion, determinism across
// thread counts, and its input checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "framebuffer/error.hpp"
#include "techniques/radiosity.hpp"

namespace onyx {
namespace {

constexpr double kPi = std::numbers::pi;
using glm::dvec3;

// A parallelogram o + [0,1] u + [0,1] v cut into nu x nv cells of two triangles each, front side
// u x v.
void add_quad(std::vector<RadiosityPatch>& out, dvec3 o, dvec3 u, dvec3 v, int nu, int nv, dvec3 rho,
              dvec3 emission = dvec3(0.0)) {
  for (int a = 0; a < nu; ++a)
    for (int b = 0; b < nv; ++b) {
      const dvec3 p00 = o + u * (double(a) / nu) + v * (double(b) / nv);
      const dvec3 du = u / double(nu), dv = v / double(nv);
      out.push_back({{p00, p00 + du, p00 + du + dv}, rho, emission});
      out.push_back({{p00, p00 + du + dv, p00 + dv}, rho, emission});
    }
}

double area(const RadiosityPatch& p) { return 0.5 * glm::length(glm::cross(p.v[1] - p.v[0], p.v[2] - p.v[0])); }

// Sum of A_j B_j over patches [begin, end), per channel.
dvec3 power(const std::vector<RadiosityPatch>& patches, const std::vector<dvec3>& B, size_t begin, size_t end) {
  dvec3 s(0.0);
  for (size_t j = begin; j < end; ++j) s += area(patches[j]) * B[j];
  return s;
}

// Inward-facing box [0,size.x] x [0,size.y] x [0,size.z], each face with its own subdivision so
// that the patch areas differ (a form factor missing A_i / A_j would show).
std::vector<RadiosityPatch> closed_box(dvec3 size, dvec3 rho) {
  const double W = size.x, D = size.y, H = size.z;
  std::vector<RadiosityPatch> p;
  add_quad(p, {0, 0, 0}, {W, 0, 0}, {0, D, 0}, 5, 4, rho);  // floor, +z
  add_quad(p, {0, 0, H}, {0, D, 0}, {W, 0, 0}, 3, 4, rho);  // ceiling, -z
  add_quad(p, {0, 0, 0}, {0, D, 0}, {0, 0, H}, 3, 3, rho);  // x = 0, +x
  add_quad(p, {W, 0, 0}, {0, 0, H}, {0, D, 0}, 2, 4, rho);  // x = W, -x
  add_quad(p, {0, 0, 0}, {0, 0, H}, {W, 0, 0}, 2, 5, rho);  // y = 0, +y
  add_quad(p, {0, D, 0}, {W, 0, 0}, {0, 0, H}, 4, 3, rho);  // y = D, -y
  return p;
}

// Howell's catalogue C-11: between directly opposed parallel rectangles a x b at distance c.
double parallel_rectangles(double a, double b, double c) {
  const double X = a / c, Y = b / c, X1 = std::sqrt(1 + X * X), Y1 = std::sqrt(1 + Y * Y);
  return 2.0 / (kPi * X * Y) *
         (std::log(X1 * Y1 / std::sqrt(1 + X * X + Y * Y)) + X * Y1 * std::atan(X / Y1) + Y * X1 * std::atan(Y / X1) -
          X * std::atan(X) - Y * std::atan(Y));
}

// Howell B-3: from a plane element to a parallel a x b rectangle at distance c, the element's
// normal through one corner of the rectangle.
double element_to_corner_rectangle(double a, double b, double c) {
  const double A = a / c, B = b / c, A1 = std::sqrt(1 + A * A), B1 = std::sqrt(1 + B * B);
  return (A / A1 * std::atan(B / A1) + B / B1 * std::atan(A / B1)) / (2.0 * kPi);
}

TEST(Radiosity, PointTriangleFormFactorMatchesHowell) {
  // Element at the origin facing +z; rectangle [0,a] x [0,b] at height c facing -z, as two triangles.
  for (const dvec3 abc : {dvec3(1, 1, 1), dvec3(0.3, 2.0, 0.7), dvec3(5, 4, 0.2), dvec3(0.1, 0.1, 3)}) {
    const double a = abc.x, b = abc.y, c = abc.z;
    const dvec3 p00(0, 0, c), p10(a, 0, c), p11(a, b, c), p01(0, b, c);
    const dvec3 t1[3] = {p00, p11, p10}, t2[3] = {p00, p01, p11};  // front side -z
    const double f =
        point_triangle_form_factor({0, 0, 0}, {0, 0, 1}, t1) + point_triangle_form_factor({0, 0, 0}, {0, 0, 1}, t2);
    EXPECT_NEAR(f, element_to_corner_rectangle(a, b, c), 1e-12) << a << " " << b << " " << c;
    // Seen from behind, it emits nothing.
    EXPECT_EQ(point_triangle_form_factor({0, 0, 2 * c}, {0, 0, -1}, t1), 0.0);
  }
  // Only the part above the element's plane counts: a 2 x 2 square in the plane x = 1, facing
  // the element, straddling the element's plane z = 0 (two triangles, each cut by it), against a
  // midpoint-rule integral of cos_e cos_s / (pi r^2) over its upper half.
  const dvec3 q00(1, -1, -1), q10(1, 1, -1), q11(1, 1, 1), q01(1, -1, 1);
  const dvec3 s1[3] = {q00, q11, q10}, s2[3] = {q00, q01, q11};  // front side -x
  const double half =
      point_triangle_form_factor({0, 0, 0}, {0, 0, 1}, s1) + point_triangle_form_factor({0, 0, 0}, {0, 0, 1}, s2);
  double numeric = 0.0;
  const int n = 2000;
  for (int iy = 0; iy < n; ++iy)
    for (int iz = 0; iz < n / 2; ++iz) {
      const double y = -1 + 2.0 * (iy + 0.5) / n, z = (iz + 0.5) / (n / 2);
      const double r2 = 1 + y * y + z * z;
      numeric += z * 1.0 / (kPi * r2 * r2) * (2.0 / n) * (1.0 / (n / 2));
    }
  EXPECT_NEAR(half, numeric, 1e-6);
}

// 1. A closed box with one point light: every shot's power lands on some patch (no escape), the
// books balance, and the total agrees with the closed-enclosure result for uniform rho:
// sum A B = sum A B_direct / (1 - rho).
TEST(Radiosity, ClosedBoxConservesEnergy) {
  const double rho = 0.5;
  const std::vector<RadiosityPatch> box = closed_box({2.0, 1.5, 1.0}, dvec3(rho, 0.3, 0.7));
  const std::vector<RadiosityLight> lights = {{{0.6, 0.5, 0.7}, {1.0, 2.0, 0.5}}};
  RadiosityOptions opt;
  opt.shooter_samples = 4;  // a convex box: visibility is 1 for every sample
  const RadiositySolution s = solve_radiosity(box, lights, opt);
  ASSERT_EQ(s.total.size(), box.size());
  EXPECT_GT(s.shots, static_cast<int>(box.size()));  // every patch shot at least about once
  EXPECT_LT(s.unshot_fraction, opt.threshold);

  const dvec3 rhos(rho, 0.3, 0.7);
  const dvec3 in = s.power_in;
  // Point-light power reaching the walls: in a closed box, all of 4 pi I (the solid angles are exact).
  EXPECT_NEAR(in.x, 4 * kPi * 1.0, 4 * kPi * 1e-12);
  EXPECT_NEAR(in.y, 4 * kPi * 2.0, 4 * kPi * 1e-12);
  for (int c = 0; c < 3; ++c) {
    // The books: exact up to rounding.
    EXPECT_NEAR(in[c], s.power_absorbed[c] + s.power_unshot[c] + s.power_escaped[c], 1e-12 * in[c]) << c;
    // Physics: a closed box lets nothing escape (the form factors' rows sum to 1).
    EXPECT_LT(std::abs(s.power_escaped[c]), 2e-3 * in[c]) << c;
    // The enclosure: leaving power = rho/(1 - rho) * power in, = sum A B_direct / (1 - rho).
    // What is still unshot would add unshot * rho / (1 - rho) more.
    const double leaving = power(box, s.total, 0, box.size())[c];
    const double direct = power(box, s.direct, 0, box.size())[c];
    EXPECT_NEAR(direct, rhos[c] * in[c], 1e-12 * in[c]);
    const double expected = direct / (1 - rhos[c]);
    EXPECT_NEAR(leaving + s.power_unshot[c] * rhos[c] / (1 - rhos[c]), expected, 2e-3 * expected) << c;
  }
  // Indirect light reaches every patch, including the ceiling patches right above the light.
  for (const dvec3& b : s.indirect()) EXPECT_GT(b.x, 0.0);
}

// 2. Two directly opposed unit squares at distance 1: the emitter (rho 0) gives the receiver
// B = rho E F, F from Howell C-11; the error falls as the receiver is subdivided (the receiver
// quadrature converges to the area average of the point-to-area form factor).
TEST(Radiosity, ParallelSquaresMatchHowell) {
  const double F = parallel_rectangles(1, 1, 1);  // 0.19982...
  const double rho = 0.5, E = 2.0;
  double previous_error = 1.0;
  for (int n : {1, 2, 4, 8}) {
    std::vector<RadiosityPatch> p;
    add_quad(p, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, dvec3(0.0), dvec3(E));  // emitter, +z
    const size_t first = p.size();
    add_quad(p, {0, 0, 1}, {0, 1, 0}, {1, 0, 0}, n, n, dvec3(rho));  // receiver, -z
    RadiosityOptions opt;
    opt.receiver_points = 1;
    const RadiositySolution s = solve_radiosity(p, {}, opt);
    const double B = power(p, s.total, first, p.size()).x;  // area 1: the area average of B
    const double error = std::abs(B / (rho * E) - F) / F;
    std::printf("receiver %d x %d, 1 point each: relative error %.2e\n", n, n, error);
    EXPECT_LT(error, previous_error) << n;
    previous_error = error;
    // Only the emitter's shots reach it: all of it is direct.
    EXPECT_EQ(s.indirect()[first], dvec3(0.0));
    // What leaves the receiver towards the emitter is absorbed there; the rest escapes.
    EXPECT_NEAR(s.power_in.x, E, 1e-15);
    EXPECT_NEAR(s.power_escaped.x, E * (1 - F) + rho * E * F * (1 - F), 0.02 * E);
  }
  EXPECT_LT(previous_error, 0.01);
  // 3 receiver points on an 8 x 8 receiver: within 0.1%.
  std::vector<RadiosityPatch> p;
  add_quad(p, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, dvec3(0.0), dvec3(E));
  add_quad(p, {0, 0, 1}, {0, 1, 0}, {1, 0, 0}, 8, 8, dvec3(rho));
  const RadiositySolution s = solve_radiosity(p, {}, {});
  EXPECT_NEAR(power(p, s.total, 2, p.size()).x / (rho * E), F, 1e-3 * F);
}

// A tiny receiver at height 2 above the centre of a 2 x 2 emitter (two triangles), a blocker at
// height 1 over x < 0.1: the receiver sees the strip x in [0.2, 1] of the emitter, whose form
// factor is a difference of Howell B-3 corner terms. The visibility estimate converges to it as
// the shooter samples grow (stratified: about as N^-3/4 for a shadow edge).
double shadowed_error(int samples, uint64_t seed) {
  std::vector<RadiosityPatch> p;
  add_quad(p, {-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, 1, 1, dvec3(0.0), dvec3(1.0));  // emitter, +z
  add_quad(p, {-3, -3, 1}, {0, 6, 0}, {3.1, 0, 0}, 1, 1, dvec3(0.0));            // blocker, -z
  const double h = 0.005;
  add_quad(p, {-h, -h, 2}, {0, 2 * h, 0}, {2 * h, 0, 0}, 1, 1, dvec3(0.5));  // receiver, -z
  RadiosityOptions opt;
  opt.shooter_samples = samples;
  opt.seed = seed;
  const RadiositySolution s = solve_radiosity(p, {}, opt);
  const double exact = 2 * (element_to_corner_rectangle(1, 1, 2) - element_to_corner_rectangle(0.2, 1, 2));
  const double B = power(p, s.total, 4, 6).x / (4 * h * h);  // the receiver's mean B
  return (B / 0.5 - exact) / exact;
}

TEST(Radiosity, ShadowedFormFactorConvergesWithShooterSamples) {
  // RMS relative error over 16 seeds; measured 0.31, 0.096, 0.034, 0.012, 0.004.
  const std::pair<int, double> limits[] = {{4, 0.5}, {16, 0.15}, {64, 0.05}, {256, 0.02}, {1024, 0.008}};
  double previous = 1e30;
  for (const auto& [samples, limit] : limits) {
    double sum2 = 0.0;
    const int seeds = 16;
    for (uint64_t seed = 1; seed <= seeds; ++seed) {
      const double e = shadowed_error(samples, seed);
      sum2 += e * e;
    }
    const double rms = std::sqrt(sum2 / seeds);
    std::printf("shooter_samples %4d: rms relative error %.4f\n", samples, rms);
    EXPECT_LT(rms, limit) << samples;
    EXPECT_LT(rms, 0.5 * previous) << samples;
    previous = rms;
  }
}

// 3. A blocker between two facing squares cuts the transfer to 0 (and without it, it is not 0);
// a blocker between a point light and a floor leaves its shadow dark.
TEST(Radiosity, BlockerCutsTransfer) {
  for (bool blocked : {false, true}) {
    std::vector<RadiosityPatch> p;
    add_quad(p, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, dvec3(0.0), dvec3(1.0));     // emitter, +z
    add_quad(p, {0, 0, 2}, {0, 1, 0}, {1, 0, 0}, 2, 2, dvec3(0.5));                 // receiver, -z
    if (blocked) add_quad(p, {-2, -2, 1}, {0, 5, 0}, {5, 0, 0}, 1, 1, dvec3(0.5));  // blocker, -z
    const RadiositySolution s = solve_radiosity(p, {}, {});
    for (size_t j = 2; j < 10; ++j) {
      if (blocked) {
        EXPECT_EQ(s.total[j], dvec3(0.0)) << j;
      } else {
        EXPECT_GT(s.total[j].x, 0.01) << j;
      }
    }
  }
  // Light at height 2 over a floor [-2,2]^2; a blocker [-0.5,0.5]^2 at height 1 shadows the
  // floor's [-1,1]^2 (cells of 0.5: the 4 x 4 inner cells are fully in shadow).
  std::vector<RadiosityPatch> p;
  add_quad(p, {-2, -2, 0}, {4, 0, 0}, {0, 4, 0}, 8, 8, dvec3(0.5));      // floor, +z
  add_quad(p, {-0.5, -0.5, 1}, {0, 1, 0}, {1, 0, 0}, 1, 1, dvec3(0.0));  // blocker, -z (rho 0)
  const RadiositySolution s = solve_radiosity(p, {{{0, 0, 2}, dvec3(1.0)}}, {});
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b) {
      const bool shadow = a >= 2 && a < 6 && b >= 2 && b < 6;
      const bool lit = a == 0 || a == 7 || b == 0 || b == 7;
      for (int t = 0; t < 2; ++t) {
        const dvec3 d = s.direct[static_cast<size_t>(2 * (a * 8 + b) + t)];
        if (shadow) {
          EXPECT_EQ(d, dvec3(0.0)) << a << " " << b;
        }
        if (lit) {
          EXPECT_GT(d.x, 0.0) << a << " " << b;
        }
      }
    }
}

// A closed room with a floating slab: occlusion matters, so the shooter samples do.
std::vector<RadiosityPatch> room_with_slab() {
  std::vector<RadiosityPatch> p = closed_box({2.0, 1.5, 1.0}, dvec3(0.6, 0.5, 0.4));
  const dvec3 o(0.5, 0.4, 0.4), u(0.8, 0, 0), v(0, 0.6, 0), t(0, 0, 0.05);
  const dvec3 rho(0.7, 0.2, 0.3);
  add_quad(p, o + t, u, v, 2, 2, rho);  // top, +z
  add_quad(p, o, v, u, 2, 2, rho);      // bottom, -z
  add_quad(p, o, t, v, 1, 1, rho);      // x = 0.5, -x
  add_quad(p, o + u, v, t, 1, 1, rho);  // x = 1.3, +x
  add_quad(p, o, u, t, 1, 1, rho);      // y = 0.4, -y
  add_quad(p, o + v, t, u, 1, 1, rho);  // y = 1.0, +y
  // A small emitting patch on the ceiling, facing down.
  add_quad(p, {1.0, 0.6, 0.999}, {0, 0.2, 0}, {0.2, 0, 0}, 1, 1, dvec3(0.2), dvec3(5.0, 4.0, 3.0));
  return p;
}

bool same_bits(const RadiositySolution& a, const RadiositySolution& b) {
  return a.total == b.total && a.direct == b.direct && a.shots == b.shots && a.unshot_fraction == b.unshot_fraction &&
         a.power_in == b.power_in && a.power_absorbed == b.power_absorbed && a.power_unshot == b.power_unshot &&
         a.power_escaped == b.power_escaped;
}

// 4. Bit-identical for any thread count and for the same seed; the seed matters where occlusion
// does; indirect() is exactly total - direct; progress reports every shot.
TEST(Radiosity, DeterministicForAnyThreadCount) {
  const std::vector<RadiosityPatch> room = room_with_slab();
  const std::vector<RadiosityLight> lights = {{{1.6, 1.2, 0.8}, {0.5, 0.5, 0.5}}};
  RadiosityOptions opt;
  opt.shots = 150;
  opt.shooter_samples = 8;
  opt.threads = 1;
  std::vector<std::pair<int, double>> reports;
  const RadiositySolution one =
      solve_radiosity(room, lights, opt, [&](int shot, double unshot) { reports.emplace_back(shot, unshot); });
  EXPECT_EQ(one.shots, 150);
  ASSERT_EQ(reports.size(), 151u);
  for (size_t k = 0; k < reports.size(); ++k) EXPECT_EQ(reports[k].first, static_cast<int>(k));
  EXPECT_EQ(reports.back().second, one.unshot_fraction);
  EXPECT_LT(reports.back().second, reports.front().second);

  for (int threads : {2, 3}) {
    opt.threads = threads;
    EXPECT_TRUE(same_bits(one, solve_radiosity(room, lights, opt))) << threads << " threads";
  }
  opt.threads = 2;
  EXPECT_TRUE(same_bits(one, solve_radiosity(room, lights, opt)));
  opt.seed = 2;
  const RadiositySolution other = solve_radiosity(room, lights, opt);
  EXPECT_FALSE(same_bits(one, other)) << "the seed changed nothing: are the shooter samples seeded?";

  // The same bits from g++ and clang++ (compare this line between builds).
  uint64_t hash = 1469598103934665603ull;  // FNV-1a over the bits of total
  for (const dvec3& b : one.total)
    for (int c = 0; c < 3; ++c) {
      uint64_t bits;
      std::memcpy(&bits, &b[c], sizeof bits);
      hash = (hash ^ bits) * 1099511628211ull;
    }
  std::printf("room with slab, 150 shots: total hash %016llx\n", static_cast<unsigned long long>(hash));

  const std::vector<dvec3> ind = one.indirect();
  ASSERT_EQ(ind.size(), one.total.size());
  for (size_t j = 0; j < ind.size(); ++j) EXPECT_EQ(ind[j], one.total[j] - one.direct[j]) << j;
  // The emitter's own B includes its emission, in both total and direct.
  const size_t emitter = room.size() - 1;
  EXPECT_GE(one.direct[emitter].x, 5.0);
  // Occluded form factors still nearly conserve energy in the closed room.
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(one.power_in[c], one.power_absorbed[c] + one.power_unshot[c] + one.power_escaped[c],
                1e-12 * one.power_in[c]);
    EXPECT_LT(std::abs(one.power_escaped[c]), 0.02 * one.power_in[c]) << c;
  }
}

void expect_error(const std::vector<RadiosityPatch>& p, const std::vector<RadiosityLight>& l, const RadiosityOptions& o,
                  const std::string& part) {
  try {
    solve_radiosity(p, l, o);
    ADD_FAILURE() << "no error; expected one about \"" << part << "\"";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("solve_radiosity"), std::string::npos) << what;
    EXPECT_NE(what.find(part), std::string::npos) << what;
  }
}

// 5. Bad input is refused with a message naming the call and the problem.
TEST(Radiosity, RefusesBadInput) {
  std::vector<RadiosityPatch> good;
  add_quad(good, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, dvec3(0.5));
  const RadiosityOptions opt;
  auto with = [&](auto edit) {
    std::vector<RadiosityPatch> p = good;
    edit(p[1]);
    return p;
  };
  const double nan = std::nan(""), inf = INFINITY;
  expect_error(with([](RadiosityPatch& q) { q.v[2] = q.v[1]; }), {}, opt, "patch 1: degenerate");
  expect_error(with([](RadiosityPatch& q) { q.v[2] = (q.v[0] + q.v[1]) * 0.5; }), {}, opt, "patch 1: degenerate");
  expect_error(with([&](RadiosityPatch& q) { q.v[0].y = nan; }), {}, opt, "patch 1: vertex 0");
  expect_error(with([&](RadiosityPatch& q) { q.v[1].z = inf; }), {}, opt, "not finite");
  expect_error(with([](RadiosityPatch& q) { q.reflectance = dvec3(0.5, 1.0, 0.5); }), {}, opt, "patch 1: reflectance");
  expect_error(with([](RadiosityPatch& q) { q.reflectance.x = -0.1; }), {}, opt, "[0, 1)");
  expect_error(with([&](RadiosityPatch& q) { q.reflectance.z = nan; }), {}, opt, "reflectance");
  expect_error(with([](RadiosityPatch& q) { q.emission.y = -1.0; }), {}, opt, "patch 1: emission");
  expect_error(with([&](RadiosityPatch& q) { q.emission.x = inf; }), {}, opt, "emission");
  expect_error(good, {{{0, 0, nan}, dvec3(1.0)}}, opt, "light 0: position");
  expect_error(good, {{{0, 0, 1}, dvec3(1.0)}, {{0, 0, 1}, dvec3(-1.0)}}, opt, "light 1: intensity");
  RadiosityOptions bad = opt;
  bad.shooter_samples = 0;
  expect_error(good, {}, bad, "shooter_samples = 0");
  bad = opt;
  bad.receiver_points = 4;
  expect_error(good, {}, bad, "receiver_points = 4");
  bad = opt;
  bad.threads = -1;
  expect_error(good, {}, bad, "threads = -1");
  bad = opt;
  bad.shots = -2;
  expect_error(good, {}, bad, "shots = -2");
  bad = opt;
  bad.threshold = nan;
  expect_error(good, {}, bad, "threshold");
  // Nothing to do is not an error.
  EXPECT_TRUE(solve_radiosity({}, {}, opt).total.empty());
  const RadiositySolution dark = solve_radiosity(good, {}, opt);
  EXPECT_EQ(dark.total[0], dvec3(0.0));
  EXPECT_EQ(dark.shots, 0);
}

}  // namespace
}  // namespace onyx
