// The exact reference of sorted transparency: the order and arithmetic are in
// techniques/transparency_reference.cpp. render_reference is the "reference" method of
// techniques/transparency.hpp; capture_reference gives the captured fragments for studies
// (error against the number of layers kept).
#pragma once

#include <cstdint>
#include <vector>

#include "techniques/transparency.hpp"

namespace onyx {

struct ReferenceComposite {
  int width = 0, height = 0;
  ColorImage opaque;                        // colour buffer 0 after the opaque objects
  std::vector<CapturedFragment> fragments;  // every transparent fragment in front of them
  std::vector<uint32_t> surface_of;         // the surface index of each fragment
  std::vector<uint32_t> start;              // per pixel (y * width + x): [start[p], start[p+1]) in order
  std::vector<uint32_t> order;              // fragment indices, per pixel back to front
  int max_depth_complexity = 0;             // most fragments at one pixel
  // The composite over the opaque image; max_layers >= 0 keeps only the nearest that many
  // fragments of each pixel (a front-to-back peel stopped early), -1 all of them.
  ColorImage composite(int max_layers = -1) const;
};

// Draws the opaque objects (unless opt.opaque_zbuffer >= 0) and captures the transparent
// fragments in front of them; colour buffer 0 holds the opaque image afterwards.
ReferenceComposite capture_reference(Context& ctx, const TransparentScene& scene, const TransparencyOptions& opt);

TransparencyResult render_reference(Context& ctx, const TransparentScene& scene, const TransparencyOptions& opt);

}  // namespace onyx
