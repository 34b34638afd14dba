// onyx_peer_probe: the experiments behind the difference classes of docs/arithmetic.md ("The peer
// agreement"). Each draws one small scene on both sides, onyx and Mesa (the same calls: the
// Context and GlExecutor have the same methods), and places both results against the exact value
// computed here in double: which side is correctly rounded, and where they part.
//   fill       a rectangle with its edges on pixel centres: which rows and columns each side keeps
//   gouraud    a large triangle with its vertices on the 1/256 grid: colour and Z against exact
//   small      small Gouraud triangles off the grid: colour against the interpolation of the
//              snapped and of the unsnapped vertices
//   texture    a magnified 16x16 texture: NEAREST, BILINEAR, BILINEAR with MODULATE
//   fog        flat triangles under LINEAR, EXP and EXP2 fog
//   lines      vertical lines drawn up and down between pixel centres: the rows each side draws
// Usage: onyx_peer_probe [NAME ...] (default: all); llvmpipe with 2 threads (GALLIUM_DRIVER and
// LP_NUM_THREADS are set unless already in the environment).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "bench/peer/gl_executor.hpp"
#include "bench/peer/workloads.hpp"
#include "bench/random.hpp"

namespace onyx::peer {
namespace {

using Random = bench::SplitMix64;

struct Sides {
  ColorImage onyx_color, mesa_color;
  DepthImage onyx_depth, mesa_depth;
  StencilImage onyx_stencil, mesa_stencil;
};

// Runs `scene` (a generic lambda taking a Context or a GlExecutor) on both sides at size x size.
template <typename Scene>
Sides both(int size, Scene&& scene) {
  const HardwareConfig hw = peer_hardware(size, size, 2);
  Sides s;
  {
    Context ctx(hw);
    scene(ctx);
    ctx.finish();
    s.onyx_color = ctx.read_color(0);
    s.onyx_depth = ctx.read_depth(0);
    s.onyx_stencil = ctx.read_stencil();
  }
  MesaContext mesa(size, size);
  GlExecutor gl(hw, mesa);
  gl.reset();
  scene(gl);
  gl.finish();
  s.mesa_color = mesa.read_color();
  s.mesa_depth = mesa.read_depth();
  s.mesa_stencil = mesa.read_stencil();
  return s;
}

template <typename V>
void pixel_ortho(V& v, int size) {
  v.matrix_mode(MatrixMode::Projection);
  v.load_identity();
  v.ortho(0.0f, static_cast<float>(size), 0.0f, static_cast<float>(size), -1.0f, 1.0f);
  v.matrix_mode(MatrixMode::ModelView);
  v.load_identity();
}

// One Gouraud triangle (p, c) on both sides, in window coordinates, depth test ALWAYS.
Sides gouraud_triangle(int size, const std::vector<glm::vec3>& p, const std::vector<glm::vec4>& c) {
  return both(size, [&](auto& v) {
    pixel_ortho(v, size);
    v.depth_function(0, CompareFunc::Always);
    VertexInput in;
    in.positions = p;
    in.colors = c;
    v.draw_triangles(in, {});
  });
}

int unorm8(double v255) { return static_cast<int>(std::floor(v255 + 0.5)); }  // ties up
double pct(double a, double n) { return n > 0 ? 100.0 * a / n : 0.0; }

// Screen-space barycentrics of p in the triangle (x[k], y[k]).
void barycentric(const double* x, const double* y, double px, double py, double l[3]) {
  const double area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
  l[1] = ((px - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (py - y[0])) / area;
  l[2] = ((x[1] - x[0]) * (py - y[0]) - (px - x[0]) * (y[1] - y[0])) / area;
  l[0] = 1.0 - l[1] - l[2];
}

void fill() {
  constexpr int S = 32;
  const std::vector<glm::vec3> p = {{10.5f, 10.5f, 0}, {20.5f, 10.5f, 0}, {20.5f, 20.5f, 0}, {10.5f, 20.5f, 0}};
  const std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3};
  const Sides s = both(S, [&](auto& v) {
    pixel_ortho(v, S);
    v.depth_function(0, CompareFunc::Always);
    VertexInput in;
    in.positions = p;
    v.draw_triangles(in, idx);
  });
  auto extent = [&](const ColorImage& c, const char* who) {
    int x0 = S, x1 = -1, y0 = S, y1 = -1;
    for (int y = 0; y < S; ++y)
      for (int x = 0; x < S; ++x)
        if (c.rgba8[(static_cast<size_t>(y) * S + x) * 4]) {
          x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        }
    std::printf("  %s: columns %d..%d, rows %d..%d\n", who, x0, x1, y0, y1);
  };
  std::printf("fill: the square (10.5, 10.5)-(20.5, 20.5), every edge through pixel centres\n");
  extent(s.onyx_color, "onyx");
  extent(s.mesa_color, "Mesa");
}

void gouraud() {
  constexpr int S = 256;
  // On the 1/256 grid: snapping moves nothing, both sides interpolate the same triangle.
  const std::vector<glm::vec3> p = {{3.0f + 17 / 256.f, 5.0f + 99 / 256.f, -0.9f},
                                    {250.0f + 3 / 256.f, 20.0f + 201 / 256.f, 0.35f},
                                    {40.0f + 77 / 256.f, 249.0f + 13 / 256.f, 0.8f}};
  const std::vector<glm::vec4> c = {{0.9f, 0.1f, 0.3f, 1}, {0.2f, 0.7f, 0.05f, 0.5f}, {0.05f, 0.3f, 0.95f, 0.25f}};
  const Sides s = gouraud_triangle(S, p, c);
  const double x[3] = {p[0].x, p[1].x, p[2].x}, y[3] = {p[0].y, p[1].y, p[2].y};
  double n = 0, on = 0, mn = 0, dn = 0, od = 0, md = 0, omax = 0, mmax = 0;
  for (int j = 0; j < S; ++j)
    for (int i = 0; i < S; ++i) {
      double l[3];
      barycentric(x, y, i + 0.5, j + 0.5, l);
      if (l[0] <= 1e-9 || l[1] <= 1e-9 || l[2] <= 1e-9) continue;
      const size_t k = static_cast<size_t>(j) * S + i;
      for (int ch = 0; ch < 4; ++ch) {
        const int r = unorm8((l[0] * c[0][ch] + l[1] * c[1][ch] + l[2] * c[2][ch]) * 255.0);
        ++n;
        on += s.onyx_color.rgba8[k * 4 + ch] == r;
        mn += s.mesa_color.rgba8[k * 4 + ch] == r;
      }
      // Window z of the pixel ortho: (1 - z_eye) / 2, in steps of 1 / (2^24 - 1).
      const double z = (1.0 - (l[0] * p[0].z + l[1] * p[1].z + l[2] * p[2].z)) * 0.5 * 16777215.0;
      ++dn;
      od += s.onyx_depth.values[k] == std::floor(z + 0.5);
      md += s.mesa_depth.values[k] == std::floor(z + 0.5);
      omax = std::max(omax, std::fabs(s.onyx_depth.values[k] - z));
      mmax = std::max(mmax, std::fabs(s.mesa_depth.values[k] - z));
    }
  std::printf("gouraud: a large triangle, vertices on the 1/256 grid\n");
  std::printf("  colour, %.0f values correctly rounded: onyx %.4f%%, Mesa %.4f%%\n", n, pct(on, n), pct(mn, n));
  std::printf("  Z, %.0f pixels correctly rounded: onyx %.4f%% (largest error %.2f LSB), Mesa %.4f%% (%.2f LSB)\n", dn,
              pct(od, dn), omax, pct(md, dn), mmax);
}

void small() {
  constexpr int S = 128, kTriangles = 400;
  Random r{12345};
  double n = 0, differ = 0, snapped_o = 0, snapped_m = 0, raw_o = 0, raw_m = 0;
  for (int t = 0; t < kTriangles; ++t) {
    const float x = r.unit() * (S - 4.0f), y = r.unit() * (S - 4.0f), z = r.unit() * 1.6f - 0.8f;
    const std::vector<glm::vec3> p = {{x, y, z}, {x + 4, y, z}, {x, y + 4, z}};
    std::vector<glm::vec4> c;
    for (int k = 0; k < 3; ++k) c.emplace_back(r.unit(), r.unit(), r.unit(), 1.0f);
    const Sides s = gouraud_triangle(S, p, c);
    double sx[3], sy[3], ux[3], uy[3];
    for (int k = 0; k < 3; ++k) {
      ux[k] = p[k].x, uy[k] = p[k].y;
      sx[k] = std::floor(ux[k] * 256.0 + 0.5) / 256.0, sy[k] = std::floor(uy[k] * 256.0 + 0.5) / 256.0;
    }
    for (size_t k = 0; k < static_cast<size_t>(S) * S; ++k) {
      if (!s.onyx_color.rgba8[k * 4 + 3] || !s.mesa_color.rgba8[k * 4 + 3]) continue;  // covered by both
      const double px = static_cast<double>(k % S) + 0.5, py = static_cast<double>(k / S) + 0.5;
      double ls[3], lu[3];
      barycentric(sx, sy, px, py, ls);
      barycentric(ux, uy, px, py, lu);
      for (int ch = 0; ch < 3; ++ch) {
        const int rs = unorm8((ls[0] * c[0][ch] + ls[1] * c[1][ch] + ls[2] * c[2][ch]) * 255.0);
        const int ru = unorm8((lu[0] * c[0][ch] + lu[1] * c[1][ch] + lu[2] * c[2][ch]) * 255.0);
        const int o = s.onyx_color.rgba8[k * 4 + ch], m = s.mesa_color.rgba8[k * 4 + ch];
        ++n;
        differ += o != m;
        snapped_o += o == rs, snapped_m += m == rs, raw_o += o == ru, raw_m += m == ru;
      }
    }
  }
  std::printf("small: %d Gouraud triangles of 8 pixels off the grid, %.0f colour values, %.3f%% differ\n", kTriangles,
              n, pct(differ, n));
  std::printf("  correctly rounded for the snapped vertices: onyx %.3f%%, Mesa %.3f%%\n", pct(snapped_o, n),
              pct(snapped_m, n));
  std::printf("  correctly rounded for the vertices before snapping: onyx %.3f%%, Mesa %.3f%%\n", pct(raw_o, n),
              pct(raw_m, n));
}

void texture() {
  constexpr int S = 256, T = 16;
  Texture tx;
  tx.width = tx.height = T;
  Random r{99};
  for (int i = 0; i < T * T; ++i) tx.texels.push_back(static_cast<uint32_t>(r.next() >> 32) | 0xFF000000u);
  const glm::vec4 col(0.7f, 0.6f, 0.5f, 1.0f);
  const float s0 = 0.031f, s1 = 0.93f;
  const std::vector<glm::vec3> p = {{0, 0, 0}, {S, 0, 0}, {S, S, 0}, {0, S, 0}};
  const std::vector<glm::vec4> tc = {{s0, s0, 0, 1}, {s1, s0, 0, 1}, {s1, s1, 0, 1}, {s0, s1, 0, 1}};
  const std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3};
  std::printf(
      "texture: a %dx%d texture magnified over %dx%d pixels; exact with the texel coordinate rounded to "
      "1/256 texel (GL's u = s W - 1/2)\n",
      T, T, S, S);
  for (int mode = 0; mode < 3; ++mode) {
    const Sides s = both(S, [&](auto& v) {
      pixel_ortho(v, S);
      v.depth_function(0, CompareFunc::Always);
      v.texture_image(tx);
      v.texture_filter(mode == 0 ? TexFilter::Nearest : TexFilter::Bilinear);
      v.texture_wrap(TexWrap::Repeat, TexWrap::Repeat);
      v.texture_env(mode == 2 ? TexEnv::Modulate : TexEnv::Replace, glm::vec4(0.0f));
      v.texture_enable(true);
      v.color(col);
      VertexInput in;
      in.positions = p;
      in.texcoords = tc;
      v.draw_triangles(in, idx);
    });
    auto texel = [&](int i, int j, int ch) {
      return ((tx.at(((i % T) + T) % T, ((j % T) + T) % T) >> (8 * ch)) & 255u) / 255.0;
    };
    double n = 0, on = 0, mn = 0, differ = 0, mmax = 0;
    for (int y = 0; y < S; ++y)
      for (int x = 0; x < S; ++x) {
        const double ss = s0 + (s1 - s0) * (x + 0.5) / S, tt = s0 + (s1 - s0) * (y + 0.5) / S;
        const size_t k = static_cast<size_t>(y) * S + x;
        for (int ch = 0; ch < 3; ++ch) {
          double c;
          if (mode == 0) {
            c = texel(static_cast<int>(std::floor(ss * T)), static_cast<int>(std::floor(tt * T)), ch);
          } else {
            const double u = std::floor((ss * T - 0.5) * 256 + 0.5) / 256,
                         v = std::floor((tt * T - 0.5) * 256 + 0.5) / 256;
            const int i0 = static_cast<int>(std::floor(u)), j0 = static_cast<int>(std::floor(v));
            const double a = u - i0, b = v - j0;
            c = (1 - a) * (1 - b) * texel(i0, j0, ch) + a * (1 - b) * texel(i0 + 1, j0, ch) +
                (1 - a) * b * texel(i0, j0 + 1, ch) + a * b * texel(i0 + 1, j0 + 1, ch);
          }
          const double e = (mode == 2 ? c * col[ch] : c) * 255.0;
          const int o = s.onyx_color.rgba8[k * 4 + ch], m = s.mesa_color.rgba8[k * 4 + ch];
          ++n;
          on += o == unorm8(e), mn += m == unorm8(e), differ += o != m;
          mmax = std::max(mmax, std::fabs(m - e));
        }
      }
    const char* names[] = {"NEAREST, REPLACE", "BILINEAR, REPLACE", "BILINEAR, MODULATE"};
    std::printf("  %-18s %.3f%% differ; correctly rounded: onyx %.3f%%, Mesa %.3f%% (Mesa's largest error %.2f LSB)\n",
                names[mode], pct(differ, n), pct(on, n), pct(mn, n), mmax);
  }
}

void fog() {
  constexpr int S = 256, C = 8, N = (S / C) * (S / C);
  const glm::vec4 col(0.9f, 0.3f, 0.1f, 1.0f), fog_col(0.2f, 0.6f, 0.9f, 1.0f);
  std::printf("fog: %d flat-coloured triangles (eye distances 0.2..1.6), fog colour (0.2, 0.6, 0.9)\n", N);
  for (int mode = 0; mode < 3; ++mode) {
    Random r{4242};
    std::vector<glm::vec3> pos;
    std::vector<float> density;
    for (int i = 0; i < N; ++i) {
      const float zc = -(0.2f + 0.7f * r.unit());
      density.push_back(0.5f + 2.0f * r.unit());
      const int cx = i % (S / C), cy = i / (S / C);
      for (glm::vec2 q : {glm::vec2(0.5f, 0.5f), glm::vec2(C - 0.5f, 0.5f), glm::vec2(0.5f, C - 0.5f)})
        pos.emplace_back((static_cast<float>(cx * C) + q.x) * (1.0f / S),
                         (static_cast<float>(cy * C) + q.y) * (1.0f / S), zc);
    }
    const Sides s = both(S, [&](auto& v) {
      v.matrix_mode(MatrixMode::Projection);
      v.load_identity();
      v.ortho(0.0f, 1.0f, 0.0f, 1.0f, -1.0f, 1.0f);
      v.matrix_mode(MatrixMode::ModelView);
      v.load_identity();
      v.depth_function(0, CompareFunc::Always);
      v.fog_enable(true);
      v.fog_mode(mode == 0 ? FogMode::Linear : mode == 1 ? FogMode::Exp : FogMode::Exp2);
      v.fog_color(fog_col);
      v.fog_range(0.1f, 1.2f);
      v.color(col);
      for (int i = 0; i < N; ++i) {
        v.fog_density(density[static_cast<size_t>(i)]);
        VertexInput in;
        in.positions = std::span(pos).subspan(3 * static_cast<size_t>(i), 3);
        v.draw_triangles(in, {});
      }
    });
    double n = 0, on = 0, mn = 0, differ = 0, clamped = 0, clamped_differ = 0;
    for (int i = 0; i < N; ++i) {
      // The pixel 2 right and 2 up of the first vertex: barycentrics (3/7, 2/7, 2/7).
      const int cx = i % (S / C), cy = i / (S / C);
      const size_t k = static_cast<size_t>(cy * C + 2) * S + static_cast<size_t>(cx * C + 2);
      double dist = 0.0;
      const double l[3] = {3.0 / 7.0, 2.0 / 7.0, 2.0 / 7.0};
      for (int v = 0; v < 3; ++v) dist += l[v] * glm::length(glm::dvec3(pos[3 * static_cast<size_t>(i) + v]));
      const double d = density[static_cast<size_t>(i)];
      double f = mode == 0   ? (1.2 - dist) / (1.2 - 0.1)
                 : mode == 1 ? std::exp(-d * dist)
                             : std::exp(-(d * dist) * (d * dist));
      const bool clamp = f <= 0.0 || f >= 1.0;
      f = std::clamp(f, 0.0, 1.0);
      for (int ch = 0; ch < 3; ++ch) {
        const int e = unorm8((f * col[ch] + (1 - f) * fog_col[ch]) * 255.0);
        const int o = s.onyx_color.rgba8[k * 4 + ch], m = s.mesa_color.rgba8[k * 4 + ch];
        ++n;
        on += o == e, mn += m == e, differ += o != m;
        clamped += clamp, clamped_differ += clamp && o != m;
      }
    }
    const char* names[] = {"LINEAR", "EXP", "EXP2"};
    std::printf(
        "  %-6s %.0f values (%.0f where the factor clamps), %.3f%% differ (%.0f of them where it clamps); correctly "
        "rounded: onyx %.3f%%, Mesa %.3f%%\n",
        names[mode], n, clamped, pct(differ, n), clamped_differ, pct(on, n), pct(mn, n));
  }
}

void lines() {
  constexpr int S = 16;
  std::printf("lines: x = 5.5, between the centres of rows 2 and 10\n");
  for (bool up : {true, false}) {
    const std::vector<glm::vec3> p = {{5.5f, up ? 2.5f : 10.5f, 0}, {5.5f, up ? 10.5f : 2.5f, 0}};
    const Sides s = both(S, [&](auto& v) {
      pixel_ortho(v, S);
      v.depth_function(0, CompareFunc::Always);
      VertexInput in;
      in.positions = p;
      v.draw_lines(in, {});
    });
    auto rows = [&](const ColorImage& c) {
      std::string out;
      for (int y = 0; y < S; ++y)
        if (c.rgba8[(static_cast<size_t>(y) * S + 5) * 4]) {
          if (!out.empty()) out += ' ';
          out += std::to_string(y);
        }
      return out;
    };
    std::printf("  drawn %-4s onyx rows %s; Mesa rows %s\n", up ? "up:" : "down:", rows(s.onyx_color).c_str(),
                rows(s.mesa_color).c_str());
  }
}

}  // namespace
}  // namespace onyx::peer

int main(int argc, char** argv) {
  using namespace onyx::peer;
  if (!std::getenv("GALLIUM_DRIVER") || !std::getenv("LP_NUM_THREADS")) set_mesa_environment(MesaDriver::Llvmpipe, 2);
  const std::vector<std::pair<std::string, std::function<void()>>> probes = {
      {"fill", fill}, {"gouraud", gouraud}, {"small", small}, {"texture", texture}, {"fog", fog}, {"lines", lines}};
  std::vector<std::string> names(argv + 1, argv + argc);
  for (const std::string& n : names)
    if (std::none_of(probes.begin(), probes.end(), [&](const auto& p) { return p.first == n; })) {
      std::fprintf(stderr, "onyx_peer_probe: unknown probe '%s' (fill, gouraud, small, texture, fog, lines)\n",
                   n.c_str());
      return 2;
    }
  try {
    for (const auto& [name, run] : probes)
      if (names.empty() || std::find(names.begin(), names.end(), name) != names.end()) run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "onyx_peer_probe: %s\n", e.what());
    return 1;
  }
  return 0;
}
