#include "bench/peer/agreement.hpp"

#include <algorithm>
#include <cstdlib>

namespace onyx::peer {
namespace {

size_t histogram_bin(int d) {
  if (d <= 2) return static_cast<size_t>(d);
  if (d < 8) return 3;
  if (d < 64) return 4;
  return 5;
}

void check_same_size(const Buffers& a, const Buffers& b) {
  if (a.color.rgba8.size() != b.color.rgba8.size() || a.depth.values.size() != b.depth.values.size() ||
      a.stencil.values.size() != b.stencil.values.size())
    throw Error("compare: the two sides' buffers differ in size");
}

}  // namespace

Agreement compare(const Buffers& onyx, const Buffers& mesa) {
  check_same_size(onyx, mesa);
  Agreement g;
  const std::vector<uint8_t>& a = onyx.color.rgba8;
  const std::vector<uint8_t>& b = mesa.color.rgba8;
  g.color_values = a.size();
  size_t identical = 0, within = 0;
  for (size_t i = 0; i < a.size(); i += 4) {
    bool differs = false;
    for (size_t ch = 0; ch < 4; ++ch) {
      const int d = std::abs(static_cast<int>(a[i + ch]) - static_cast<int>(b[i + ch]));
      identical += d == 0;
      within += d <= 1;
      differs |= d != 0;
      g.max_diff = std::max(g.max_diff, d);
      ++g.color_histogram[histogram_bin(d)];
    }
    g.color_pixels_differing += differs;
  }
  const double nv = a.empty() ? 1.0 : static_cast<double>(a.size());
  g.identical_share = static_cast<double>(identical) / nv;
  g.within_1lsb_share = static_cast<double>(within) / nv;

  const std::vector<uint16_t>& sa = onyx.stencil.values;
  const std::vector<uint16_t>& sb = mesa.stencil.values;
  size_t s_identical = 0;
  for (size_t i = 0; i < sa.size(); ++i) {
    const int d = std::abs(static_cast<int>(sa[i]) - static_cast<int>(sb[i]));
    s_identical += d == 0;
    g.stencil_max_diff = std::max(g.stencil_max_diff, d);
  }
  g.stencil_pixels_differing = sa.size() - s_identical;
  g.stencil_identical_share = static_cast<double>(s_identical) / (sa.empty() ? 1.0 : static_cast<double>(sa.size()));

  const std::vector<uint32_t>& da = onyx.depth.values;
  const std::vector<uint32_t>& db = mesa.depth.values;
  size_t d_identical = 0, d_within = 0;
  for (size_t i = 0; i < da.size(); ++i) {
    const uint32_t d = da[i] > db[i] ? da[i] - db[i] : db[i] - da[i];
    d_identical += d == 0;
    d_within += d <= 1;
    g.depth_max_diff = std::max(g.depth_max_diff, d);
  }
  const double nd = da.empty() ? 1.0 : static_cast<double>(da.size());
  g.depth_identical_share = static_cast<double>(d_identical) / nd;
  g.depth_within_1lsb_share = static_cast<double>(d_within) / nd;
  return g;
}

ColorImage difference_image(const ColorImage& a, const ColorImage& b) {
  ColorImage d = a;
  for (size_t i = 0; i + 3 < a.rgba8.size() && i + 3 < b.rgba8.size(); i += 4) {
    int m = 0;
    for (size_t ch = 0; ch < 4; ++ch)
      m = std::max(m, std::abs(static_cast<int>(a.rgba8[i + ch]) - static_cast<int>(b.rgba8[i + ch])));
    const auto v = static_cast<uint8_t>(m == 0 ? 0 : std::min(255, 48 + 26 * m));
    d.rgba8[i] = d.rgba8[i + 1] = d.rgba8[i + 2] = v;
    d.rgba8[i + 3] = 255;
  }
  return d;
}

}  // namespace onyx::peer
