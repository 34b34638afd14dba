#include "raster/shade_span.hpp"

#include <algorithm>

#include "raster/vertex.hpp"

namespace onyx {

void shade_span_reference(const ShadeSpanState& st, float dy, const FragmentSpan& span, float* rgba) {
  const float* p = st.planes;
  for (int i = 0; i < span.n; ++i) {
    if (!span.alive[i]) continue;
    float* out = rgba + 4 * i;
    const float dx = (static_cast<float>(span.x0 + i) + 0.5f) - st.ax;
    // Plane k (k = -1: 1/w; k >= 0: varying k over w) at the pixel, left to right.
    auto plane = [&](int k) {
      const float* q = p + 3 * (k + 1);
      return q[0] + q[1] * dx + q[2] * dy;
    };
    std::array<float, 4> col{out[0], out[1], out[2], out[3]};
    if (st.source == ColorSource::Flat) {
      col = st.flat;
    } else if (st.source == ColorSource::Gouraud) {
      const float w = 1.0f / plane(-1);
      for (int ch = 0; ch < 4; ++ch) col[ch] = std::clamp(plane(kVarColor + ch) * w, 0.0f, 1.0f);
    }
    if (st.texture) {
      // (s/w, t/w, r/w, q/w) are affine in screen space; w cancels in the divide by q.
      const float stq[4] = {plane(kVarTexCoord), plane(kVarTexCoord + 1), plane(kVarTexCoord + 2),
                            plane(kVarTexCoord + 3)};
      float s = 0, t = 0;
      // At or behind the projector's plane (q <= 0) nothing is projected: a transparent black texel.
      const std::array<float, 4> texel =
          project(stq, s, t) ? sample(*st.texture, st.tex, s, t) : std::array<float, 4>{0, 0, 0, 0};
      col = apply_env(st.tex.env, col, texel, st.tex.env_color);
    }
    if (st.fog) {
      const float w = 1.0f / plane(-1);
      col = apply_fog(*st.fog, col, fog_factor(*st.fog, plane(kVarFog) * w));
    }
    for (int ch = 0; ch < 4; ++ch) out[ch] = std::clamp(col[ch], 0.0f, 1.0f);
  }
}

}  // namespace onyx
