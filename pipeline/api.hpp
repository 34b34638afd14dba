// The public API of the emulated pipeline: the one header code above pipeline/ includes
// (techniques, scenes, the frame, bench, tools; DESIGN.md "Layers"). tests/layering_test checks it.
//
// It holds the vocabulary a technique talks in and nothing of how the units work:
// - errors (Error), the units' enumerations and their names, the hardware configuration and
//   the memory its framebuffer takes (framebuffer/memory.hpp: estimates and the memory budget);
// - the plain state values of the units (rectangles, stencil, depth and blend state, lighting,
//   texture and fog state) with the spec formulas that are functions of them alone (the lighting
//   equation, texture sampling, fog factors, the depth formats' numbers, Ward's BRDF and its
//   fits), so a CPU reference (the ray tracer, the studies) computes what the units compute;
// - the Context and PassScope, images read back, pass kinds and frame statistics, traces and
//   their replay.
// Not here: the buffers, the command list and tile executor, primitive setup and rasterization,
// the fragment operations and their fast paths, the thread pool (framebuffer/buffers.hpp,
// fragment_ops.hpp, units.hpp, raster/setup.hpp, rasterize.hpp, clip.hpp, ...). A technique
// that needs one of them needs a proposed hardware extension instead (DESIGN.md rule 1).
#pragma once

#include "framebuffer/config.hpp"
#include "framebuffer/counters.hpp"
#include "framebuffer/enum_names.hpp"
#include "framebuffer/enums.hpp"
#include "framebuffer/error.hpp"
#include "framebuffer/formats.hpp"
#include "framebuffer/memory.hpp"
#include "framebuffer/state.hpp"
#include "pipeline/context.hpp"
#include "pipeline/replay.hpp"
#include "pipeline/stats.hpp"
#include "raster/capture.hpp"
#include "raster/fog.hpp"
#include "raster/lighting.hpp"
#include "raster/texture.hpp"
#include "raster/ward_brdf.hpp"
