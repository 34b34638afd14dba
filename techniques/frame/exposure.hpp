// lighting.exposure=auto: the exposure metered from what the camera sees (issue 23).
//
// A camera's meter, in the pipeline: a preview of the frame at most kMeterSize pixels on its
// longer side, drawn through the Context into a float colour buffer (RGBA32F, one Z buffer), in
// two passes over the opaque meshes (the second only when one is textured):
//   1. each surface's normal (world space, as an unlit vertex colour) and its material's number,
//      depth written: what every preview pixel sees and where (its depth unprojected);
//   2. at EQUAL depth, the texture alone (white MODULATE): the texel that pixel shows.
// Each covered pixel's light is then predicted in double from the scene's lights as the frame
// sets them (light_source_of in scenes/conventions.hpp; glTF's photometric units: a diffuse
// albedo rho under I cd at d shows exposure x rho / pi x I cos(theta) / d^2), without shadows and
// without the specular term, two-sided (the normal turned to the eye), plus the emission and the
// constant ambient (a display level, which the exposure does not scale; counted whatever the
// `indirect` setting, so that it does not move the exposure). What a pixel shows at
// exposure e is
//   v(e) = max over R, G, B of  ambient x albedo + e x (emission + point and spot lights)
//                              + sum over directional lights of min(e E / pi, 4) x ...
// (4: the lighting unit's largest light colour), which grows with e. The exposure is the one
// that brings the kMeterPercentile quantile of the lit pixels' v to kMeterTarget: the brightest
// channel, the one that clips, rather than the luminance (an orange of luminance 0.6 clips red
// where a grey of 0.6 would not). It may raise the exposure above 1 as well as lower it.
// Lit pixels: covered by an opaque surface that is not a specular face (a mirror's or a glass's
// pixels show specular images of the rest of the scene, which the meter counts already) and that
// receives light or emits. No lit pixel: exposure 1.
//
// It depends on the scene (its lights, materials, camera) and the image's shape, never on a
// technique setting (the frame's approximations) nor on the hardware the frame runs on: every
// technique setting of one scene and camera, and the reference ray tracer, which calls it with
// the frame's prepared scene and size, see one exposure. The same bits for any tile size, thread
// count and SIMD target: the preview's own configuration is fixed (one thread, the default tile),
// the pipeline is bit-exact, and the prediction runs in double in pixel order.
//
// Not metered: the radiosity solution's indirect light (indirect=radiosity is solved at the
// exposure metered), specular highlights, shadows, blended meshes (drawn over what is metered),
// lines and points.
#pragma once

#include <cstddef>

#include "scenes/scene.hpp"
#include "techniques/frame/settings.hpp"

namespace onyx {

inline constexpr int kMeterSize = 64;              // the preview's longer side, pixels
inline constexpr double kMeterPercentile = 0.99;   // of the lit pixels
inline constexpr double kMeterTarget = 0.9;        // the value that quantile is shown at
inline constexpr double kMaxAutoExposure = 1.0e6;  // lighting.exposure's range
inline constexpr double kMinAutoExposure = 1.0e-6;

// What the meter measured (--stats: illumination.exposure_meter).
struct ExposureMeter {
  bool metered = false;         // lighting.exposure=auto
  int width = 0, height = 0;    // the preview
  size_t covered = 0;           // preview pixels an opaque mesh covers
  size_t lit = 0;               // of those, the lit pixels (above)
  double luminance_mean = 0.0;  // the lit pixels' luminance at exposure 1 (Rec. 709 Y of the direct
  double luminance_p99 = 0.0;   // light and emission, cd/m^2 for a file in candela): mean, 99th pct.
  double value_p99 = 0.0;       // the quantile of v at the exposure chosen (kMeterTarget, or less
                                // where the range or the directional lights' limit stop it)
  double ms = 0.0;              // the meter's time (not in --stats, whose blocks are deterministic)
};

// lighting.exposure for the prepared scene (prepare_scene's) at width x height: the setting's
// value, or with auto (-1) the meter's. `meter` (optional) receives what it measured.
float frame_exposure(const Scene& prepared, const RenderSettings& settings, int width, int height,
                     ExposureMeter* meter = nullptr);

}  // namespace onyx
