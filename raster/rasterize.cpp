#include "raster/rasterize.hpp"

#include <algorithm>

#include "framebuffer/fragment_ops.hpp"
#include "framebuffer/units.hpp"

namespace onyx {

float interpolate_varying(const SetupTriangle& t, const float* planes, int k, int x, int y) {
  const float* p = planes + t.attr;
  const float dx = (static_cast<float>(x) + 0.5f) - t.ax;
  const float dy = (static_cast<float>(y) + 0.5f) - t.ay;
  const float invw = p[0] + p[1] * dx + p[2] * dy;
  if (k < 0) return invw;
  const float w = 1.0f / invw;
  const float* q = p + 3 * (k + 1);
  return (q[0] + q[1] * dx + q[2] * dy) * w;
}

void rasterize_triangle(const SetupTriangle& t, const float* planes, const FragmentState& fs,
                        const ShadeState& sh, int subpixel_bits, const Rect& tile, FrameBuffers& fb,
                        UnitCounters& c) {
  const int x0 = std::max(t.x0, tile.x), x1 = std::min(t.x1, tile.x1());
  const int y0 = std::max(t.y0, tile.y), y1 = std::min(t.y1, tile.y1());
  if (x0 >= x1 || y0 >= y1) return;
  const int S = subpixel_bits;
  const int64_t half = (int64_t{1} << S) >> 1;
  const int64_t sx0 = (int64_t{x0} << S) + half;
  const DepthFormat dfmt = fb.config().depth_format;
  const bool want_color = fs.color_write_mask != 0;
  const float* p = planes + t.attr;

  FragmentSpan span;
  span.facing = t.facing;
  span.x0 = x0;
  span.n = x1 - x0;
  alignas(16) float rgba[4 * kMaxSpan];

  for (int y = y0; y < y1; ++y) {
    const int64_t sy = (int64_t{y} << S) + half;
    int64_t e[3], step[3];
    for (int i = 0; i < 3; ++i) {
      e[i] = t.ea[i] * sx0 + t.eb[i] * sy + t.ec[i];
      step[i] = t.ea[i] << S;
    }
    int covered = 0;
    for (int i = 0; i < span.n; ++i) {
      const bool in = (e[0] | e[1] | e[2]) >= 0;  // all three non-negative
      span.alive[i] = in;
      covered += in;
      e[0] += step[0];
      e[1] += step[1];
      e[2] += step[2];
    }
    if (covered == 0) continue;
    c.raster_fragments += static_cast<uint64_t>(covered);
    span.y = y;
    const double pyc = (static_cast<double>(y) + 0.5) - t.zy;
    const double zrow = t.z0 + t.dzdy * pyc;
    for (int i = 0; i < span.n; ++i) {
      if (!span.alive[i]) continue;
      const double pxc = (static_cast<double>(x0 + i) + 0.5) - t.zx;
      span.z[i] = quantize_depth(zrow + t.dzdx * pxc, dfmt);
    }
    const int passed = depth_stencil_stage(fs, fb, span, c);
    if (passed == 0 || !want_color) continue;

    const float dy = (static_cast<float>(y) + 0.5f) - t.ay;
    for (int i = 0; i < span.n; ++i) {
      if (!span.alive[i]) continue;
      float* out = rgba + 4 * i;
      if (!sh.color_from_varyings || t.nvar < 4) {
        for (int ch = 0; ch < 4; ++ch) out[ch] = sh.constant_color[ch];
      } else {
        const float dx = (static_cast<float>(x0 + i) + 0.5f) - t.ax;
        const float invw = p[0] + p[1] * dx + p[2] * dy;
        const float w = 1.0f / invw;
        for (int ch = 0; ch < 4; ++ch) {
          const float* q = p + 3 * (ch + 1);
          out[ch] = (q[0] + q[1] * dx + q[2] * dy) * w;
        }
      }
      for (int ch = 0; ch < 4; ++ch) out[ch] = std::clamp(out[ch], 0.0f, 1.0f);
    }
    color_stage(fs, fb, span, rgba, c);
  }
}

}  // namespace onyx
