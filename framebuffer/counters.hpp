// Every unit counts its work (DESIGN.md rule 7). One flat struct of 64-bit counters, listed once
// in an X-macro so that summing, printing and JSON never forget a field.
#pragma once

#include <cstdint>

namespace onyx {

#define ONYX_UNIT_COUNTERS(X)                                                    \
  X(geometry, vertices_in)          /* vertices transformed */                   \
  X(geometry, vertices_lit)         /* vertices through the lighting equation */ \
  X(geometry, triangles_in)         /* triangles submitted */                    \
  X(geometry, lines_in)             /* lines submitted */                        \
  X(geometry, primitives_nonfinite) /* dropped: non-finite after transform */    \
  X(clip, primitives_clipped)       /* primitives that needed the clipper */     \
  X(clip, primitives_rejected)      /* wholly outside a clip plane */            \
  X(setup, triangles_culled)        /* removed by face culling */                \
  X(setup, triangles_degenerate)    /* zero area after snapping */               \
  X(setup, triangles_setup)         /* triangles set up and binned */            \
  X(setup, tile_bins)               /* (triangle, tile) pairs binned */          \
  X(setup, image_transformed)       /* primitives through image_transform's H */ \
  X(raster, fragments)              /* covered pixels */                         \
  X(texture, samples)               /* textured fragments */                     \
  X(texture, texel_reads)           /* texels read (1 nearest, 4 bilinear) */    \
  X(fog, fragments)                 /* fogged fragments */                       \
  X(stencil, tests)                                                              \
  X(stencil, fails)                                                              \
  X(stencil, writes)                                                             \
  X(depth, tests) /* one per (fragment, tested Z buffer) */                      \
  X(depth, fails)                                                                \
  X(depth, writes)                                                               \
  X(blend, fragments) /* fragments through the blend unit */                     \
  X(color, writes)                                                               \
  X(occlusion, passed)        /* fragments that passed depth and stencil */      \
  X(capture, fragments)       /* fragments recorded by fragment_capture */       \
  X(fullscreen, clear_pixels) /* pixels cleared, any buffer */                   \
  X(fullscreen, clears)       /* clear operations */                             \
  X(fullscreen, depth_clears) /* clear operations that clear a Z buffer */       \
  X(fullscreen, applystencil_pixels)                                             \
  X(fullscreen, applystencil_ops)                                                \
  X(fullscreen, accum_pixels)                                                    \
  X(fullscreen, accum_ops)                                                       \
  X(fullscreen, copy_pixels)                                                     \
  X(fullscreen, copy_ops) /* Z copies and colour-to-depth copies */              \
  X(fullscreen, draw_pixels_pixels)                                              \
  X(fullscreen, draw_pixels_ops)                                                 \
  X(memory, bytes_read)    /* buffer bytes read by the units */                  \
  X(memory, bytes_written) /* buffer bytes written by the units */

struct UnitCounters {
#define ONYX_DECLARE_COUNTER(unit, name) uint64_t unit##_##name = 0;
  ONYX_UNIT_COUNTERS(ONYX_DECLARE_COUNTER)
#undef ONYX_DECLARE_COUNTER

  UnitCounters& operator+=(const UnitCounters& o) {
#define ONYX_ADD_COUNTER(unit, name) unit##_##name += o.unit##_##name;
    ONYX_UNIT_COUNTERS(ONYX_ADD_COUNTER)
#undef ONYX_ADD_COUNTER
    return *this;
  }
  bool operator==(const UnitCounters&) const = default;
};

}  // namespace onyx
