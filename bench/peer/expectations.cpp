#include "bench/peer/expectations.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace onyx::peer {
namespace {

// Edge pixels: the pixel centre within kEdgeDistance of an edge of a drawn triangle. The two
// sides' coverage may part there (the "edges" class: the fill convention on a sample exactly on
// a horizontal edge, and positions snapped from float or double a 1/256 step apart).
constexpr double kEdgeDistance = 1.0 / 64.0;

double segment_distance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 d = b - a;
  const double len2 = glm::dot(d, d);
  const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, d) / len2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * d));
}

std::vector<uint8_t> edge_pixels(const std::vector<std::array<glm::vec2, 3>>& tris, int w, int h) {
  std::vector<uint8_t> mask(static_cast<size_t>(w) * h, 0);
  for (const auto& t : tris) {
    const float x0 = std::min({t[0].x, t[1].x, t[2].x}), x1 = std::max({t[0].x, t[1].x, t[2].x});
    const float y0 = std::min({t[0].y, t[1].y, t[2].y}), y1 = std::max({t[0].y, t[1].y, t[2].y});
    for (int y = std::max(0, static_cast<int>(y0) - 1); y <= std::min(h - 1, static_cast<int>(y1) + 1); ++y)
      for (int x = std::max(0, static_cast<int>(x0) - 1); x <= std::min(w - 1, static_cast<int>(x1) + 1); ++x) {
        const glm::dvec2 c(x + 0.5, y + 0.5);
        for (int e = 0; e < 3; ++e)
          if (segment_distance(c, glm::dvec2(t[e]), glm::dvec2(t[(e + 1) % 3])) <= kEdgeDistance)
            mask[static_cast<size_t>(y) * w + x] = 1;
      }
  }
  return mask;
}

int channel_diff(const Buffers& a, const Buffers& b, size_t pixel) {
  int m = 0;
  for (size_t ch = 0; ch < 4; ++ch)
    m = std::max(
        m, std::abs(static_cast<int>(a.color.rgba8[pixel * 4 + ch]) - static_cast<int>(b.color.rgba8[pixel * 4 + ch])));
  return m;
}

uint32_t depth_diff(const Buffers& a, const Buffers& b, size_t i) {
  const uint32_t x = a.depth.values[i], y = b.depth.values[i];
  return x > y ? x - y : y - x;
}

// The largest Z slope, in LSB per pixel, of the triangles whose bounds hold each pixel (window z
// from the pixel ortho's eye z: (1 - z) / 2).
std::vector<double> z_slopes(const Workload& w, int width, int height) {
  std::vector<double> slope(static_cast<size_t>(width) * height, 0.0);
  for (size_t t = 0; t < w.triangles.size(); ++t) {
    const auto& p = w.triangles[t];
    const glm::dvec3 a(p[0], w.triangle_z[t][0]), b(p[1], w.triangle_z[t][1]), c(p[2], w.triangle_z[t][2]);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    if (n.z == 0.0) continue;
    const double g = std::hypot(n.x / n.z, n.y / n.z) * 0.5 * 16777215.0;
    const double x0 = std::min({a.x, b.x, c.x}), x1 = std::max({a.x, b.x, c.x});
    const double y0 = std::min({a.y, b.y, c.y}), y1 = std::max({a.y, b.y, c.y});
    for (int y = std::max(0, static_cast<int>(y0)); y <= std::min(height - 1, static_cast<int>(y1)); ++y)
      for (int x = std::max(0, static_cast<int>(x0)); x <= std::min(width - 1, static_cast<int>(x1)); ++x) {
        double& s = slope[static_cast<size_t>(y) * width + x];
        s = std::max(s, g);
      }
  }
  return slope;
}

// Depth ties: pixels whose centre two triangles cover with depths closer than the Z class moves
// them (4 LSB + slope / 128 each), so that the two sides' depth tests may keep either.
std::vector<uint8_t> depth_ties(const Workload& w, const std::vector<double>& slopes, int width, int height) {
  if (w.triangle_z.empty()) return std::vector<uint8_t>(static_cast<size_t>(width) * height, 0);
  std::vector<double> z1(static_cast<size_t>(width) * height, 1e30), z2 = z1;
  for (size_t t = 0; t < w.triangles.size(); ++t) {
    const auto& p = w.triangles[t];
    const glm::dvec3 a(p[0], w.triangle_z[t][0]), b(p[1], w.triangle_z[t][1]), c(p[2], w.triangle_z[t][2]);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    if (n.z == 0.0) continue;
    auto inside = [&](glm::dvec2 q) {
      auto e = [](glm::dvec2 u, glm::dvec2 v, glm::dvec2 r) {
        return (v.x - u.x) * (r.y - u.y) - (v.y - u.y) * (r.x - u.x);
      };
      const double s = n.z > 0 ? 1.0 : -1.0;
      return s * e(a, b, q) >= -1e-3 && s * e(b, c, q) >= -1e-3 && s * e(c, a, q) >= -1e-3;
    };
    const double x0 = std::min({a.x, b.x, c.x}), x1 = std::max({a.x, b.x, c.x});
    const double y0 = std::min({a.y, b.y, c.y}), y1 = std::max({a.y, b.y, c.y});
    for (int y = std::max(0, static_cast<int>(y0)); y <= std::min(height - 1, static_cast<int>(y1)); ++y)
      for (int x = std::max(0, static_cast<int>(x0)); x <= std::min(width - 1, static_cast<int>(x1)); ++x) {
        const glm::dvec2 q(x + 0.5, y + 0.5);
        if (!inside(q)) continue;
        const double z = (a.z - (n.x * (q.x - a.x) + n.y * (q.y - a.y)) / n.z) * 16777215.0;
        const size_t i = static_cast<size_t>(y) * width + x;
        if (z < z1[i]) {
          z2[i] = z1[i];
          z1[i] = z;
        } else if (z < z2[i]) {
          z2[i] = z;
        }
      }
  }
  std::vector<uint8_t> ties(z1.size(), 0);
  for (size_t i = 0; i < ties.size(); ++i) ties[i] = z2[i] - z1[i] <= 2.0 * (4.0 + slopes[i] / 128.0);
  return ties;
}

// The triangle workloads (W3, W4, W4b): away from edges, colour within 1 LSB (the interpolation
// class), stencil identical, and Z within 4 LSB (float evaluation) plus what the interpolation
// class moves it by: Mesa's planes are set up from the positions before snapping and come out up
// to about 1/256 pixel from onyx's, which moves Z by up to its slope / 256 (W3 measures up to
// 1 / 225); the bound is slope / 128. Where two triangles lie closer in depth than that, either
// may win the depth test (colour then differs anywhere); at edges anything (the edges class).
void check_triangles(const Workload& w, const Buffers& a, const Buffers& b, std::vector<std::string>& fail) {
  constexpr double kZ = 4.0;
  const int width = a.color.width, height = a.color.height;
  const std::vector<uint8_t> edges = edge_pixels(w.triangles, width, height);
  const std::vector<double> slopes = z_slopes(w, width, height);
  const std::vector<uint8_t> ties = depth_ties(w, slopes, width, height);
  size_t colour = 0, stencil = 0, depth = 0, at_edges = 0;
  for (size_t i = 0; i < edges.size(); ++i) {
    const bool differs = channel_diff(a, b, i) > 0 || a.stencil.values[i] != b.stencil.values[i];
    if (edges[i]) {
      at_edges += differs;
      continue;
    }
    colour += channel_diff(a, b, i) > 1 && !ties[i];
    stencil += a.stencil.values[i] != b.stencil.values[i];
    depth += static_cast<double>(depth_diff(a, b, i)) > kZ + slopes[i] / 128.0;
  }
  if (colour) fail.push_back(std::to_string(colour) + " pixels away from edges differ in colour by more than 1 LSB");
  if (stencil) fail.push_back(std::to_string(stencil) + " pixels away from edges differ in stencil");
  if (depth)
    fail.push_back(std::to_string(depth) + " pixels away from edges differ in Z by more than 4 LSB + slope / 128");
  (void)at_edges;
}

// The line workloads (L1, L2): GL's own tolerance for line rasterization (GL 2.1 section 3.4.1:
// another algorithm than the diamond-exit rule may produce fragments at most one pixel away, and
// at most one fragment more or fewer per segment): a pixel one side hits more often lies within
// one pixel of a line's end (the end rule: the line's fragments moved along it by one) or has, in
// its 3x3 neighbourhood, one the other side hits more often (a fragment moved across the line);
// the hits differ by at most one per line. L1 (axis-aligned, ends on pixel centres) differs only
// at the ends.
void check_lines(const Workload& w, const Buffers& a, const Buffers& b, std::vector<std::string>& fail) {
  const int width = a.stencil.width, height = a.stencil.height;
  auto diff = [&](int x, int y) {
    const size_t i = static_cast<size_t>(y) * width + x;
    return static_cast<int>(a.stencil.values[i]) - static_cast<int>(b.stencil.values[i]);
  };
  long long hits_a = 0, hits_b = 0;
  size_t unmatched = 0, not_at_end = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const size_t i = static_cast<size_t>(y) * width + x;
      hits_a += a.stencil.values[i];
      hits_b += b.stencil.values[i];
      const int d = diff(x, y);
      if (d == 0) continue;
      bool matched = false;
      for (int dy = -1; dy <= 1 && !matched; ++dy)
        for (int dx = -1; dx <= 1 && !matched; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx >= 0 && ny >= 0 && nx < width && ny < height && diff(nx, ny) * d < 0) matched = true;
        }
      const glm::dvec2 c(x + 0.5, y + 0.5);
      bool near_end = false;
      for (const auto& s : w.segments)
        near_end |= glm::length(c - glm::dvec2(s[0])) <= 1.0 || glm::length(c - glm::dvec2(s[1])) <= 1.0;
      unmatched += !matched && !near_end;
      if (w.name == "L1") not_at_end += !near_end;
    }
  if (unmatched)
    fail.push_back(std::to_string(unmatched) +
                   " pixels differ away from the lines' ends with no opposite difference next to them (GL allows a "
                   "line's fragments to move by one pixel)");
  if (static_cast<size_t>(std::llabs(hits_a - hits_b)) > w.lines)
    fail.push_back("the hits differ by " + std::to_string(std::llabs(hits_a - hits_b)) + ", more than one per line (" +
                   std::to_string(w.lines) + ")");
  if (not_at_end) fail.push_back(std::to_string(not_at_end) + " pixels differ away from the lines' ends");
  // Colour is white where a line landed: it follows the stencil.
  size_t colour = 0;
  for (size_t i = 0; i < a.stencil.values.size(); ++i)
    colour += (a.stencil.values[i] > 0) == (b.stencil.values[i] > 0) && channel_diff(a, b, i) > 0;
  if (colour) fail.push_back(std::to_string(colour) + " pixels hit on both sides differ in colour");
}

}  // namespace

std::vector<std::string> check_agreement(const Workload& w, const Buffers& a, const Buffers& b, const Agreement& g) {
  std::vector<std::string> fail;
  const auto pixels = static_cast<double>(a.stencil.values.size());
  auto exact_stencil_and_z = [&] {
    if (g.stencil_pixels_differing)
      fail.push_back(std::to_string(g.stencil_pixels_differing) + " stencil values differ");
    if (g.depth_max_diff) fail.push_back("Z differs by up to " + std::to_string(g.depth_max_diff) + " LSB");
  };
  const std::string& n = w.name;
  if (n == "W1" || n == "W5" || n == "W6") {
    // Constant colours, pixel-aligned quads, clears: nothing rounds differently.
    if (g.max_diff) fail.push_back("colour differs by up to " + std::to_string(g.max_diff) + " LSB");
    exact_stencil_and_z();
  } else if (n == "W2") {
    // A constant colour added 16 times; Z from a plane: the Z-interpolation class (4 LSB).
    if (g.max_diff) fail.push_back("colour differs by up to " + std::to_string(g.max_diff) + " LSB");
    if (g.stencil_pixels_differing)
      fail.push_back(std::to_string(g.stencil_pixels_differing) + " stencil values differ");
    if (g.depth_max_diff > 4) fail.push_back("Z differs by up to " + std::to_string(g.depth_max_diff) + " LSB");
  } else if (n == "W5b") {
    // The accumulation class: ACCUMULATE rounds (onyx) or truncates (Mesa): within 1 LSB.
    if (g.max_diff > 1) fail.push_back("colour differs by up to " + std::to_string(g.max_diff) + " LSB");
    exact_stencil_and_z();
  } else if (!w.triangles.empty()) {
    check_triangles(w, a, b, fail);
  } else if (!w.segments.empty()) {
    check_lines(w, a, b, fail);
  } else {
    // Whole frames (W7, F1, traces): their edges are not known here. The edges class bounded by
    // its share of pixels, everything else by the interpolation, texture, conversion classes.
    constexpr double kShare = 0.0005;
    const double beyond_1lsb = 1.0 - g.within_1lsb_share;
    if (beyond_1lsb > kShare)
      fail.push_back(std::to_string(100.0 * beyond_1lsb) + "% of colour values differ by more than 1 LSB (at most " +
                     std::to_string(100.0 * kShare) + "% at edges)");
    if (static_cast<double>(g.stencil_pixels_differing) > kShare * pixels)
      fail.push_back(std::to_string(g.stencil_pixels_differing) + " stencil values differ (at most " +
                     std::to_string(100.0 * kShare) + "% at edges)");
  }
  return fail;
}

}  // namespace onyx::peer
