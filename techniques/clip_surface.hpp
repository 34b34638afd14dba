// Clipping surfaces and transparency surfaces with the DZ buffer (chapter 8, "Clipping Surface"
// and "Transparency Surface"), written against the Context API only.
//
// The clip (the dissertation's pseudocode, one Z buffer per role):
//   1. CLIPBUF: cleared to ZMIN, GREATER, written; every other Z buffer not tested; colour
//      writes off. The clip surface is drawn and CLIPBUF keeps its farthest Z per pixel (a
//      "reverse Z sort"), so a concave or self-overlapping surface cuts at its farthest layer
//      whatever the order of its triangles. Culling is turned off first: the farthest layer of
//      a closed surface faces away from the eye.
//   2. DRAWBUF: cleared to ZMAX, LESS, written; CLIPBUF tested GREATER, not written; colour on.
//      The scene is drawn: a fragment survives iff it lies strictly beyond the clip surface's
//      farthest layer at its pixel. Where the clip surface covers no pixel CLIPBUF holds ZMIN
//      and nothing is removed (a fragment at window depth exactly 0, on the near plane, is
//      the one exception GREATER makes there).
// DRAWBUF is Z buffer 0 (the ordinary one, which the state left behind also uses) and CLIPBUF
// is Z buffer 1. The colour buffer (colour buffer 0) is not cleared: the caller sets the
// background first.
//
// The wireframe (optional): drawn after the scene, depth-tested LEQUAL against DRAWBUF, not
// written, CLIPBUF not tested. On the clip surface itself the test passes -- nothing in front
// of the cut survives, and DRAWBUF lies beyond CLIPBUF there -- but a line's pixels also fall
// just outside the surface's coverage (at its silhouette, or where the line rasterizer's pixels
// and the triangles' differ), where kept geometry may be in front of the line; there the test
// hides it, as it would be hidden. (Testing CLIPBUF too would cut the line's pixels outside the
// coverage, half of every silhouette line.)
//
// The transparency surface (mode Transparent): the clip as above, the wireframe, then
// render_transparency(ctx, {{}, transparent_segments}, opt) with opt.opaque_zbuffer = DRAWBUF:
// the clip rendering is the first PREVIOUS (the back-to-front methods) or the saved opaque image
// and STATIC depth (front to back), and every transparent fragment strictly nearer than DRAWBUF
// is composited over it. That is exactly the geometry the clip cut away: a fragment at z <=
// CLIPBUF was cut, and no fragment of the scene lies between CLIPBUF and DRAWBUF (DRAWBUF holds
// the nearest one beyond CLIPBUF). It needs transparent_segments to draw the same triangles as
// draw_scene with the same transforms and culling, so that their depths are bit-identical
// (DESIGN.md rule 5). The wireframe comes before the transparent layers, so that they lie over
// it, as the dissertation notes; that is right for a clip surface that covers each pixel once
// (a height field seen from the eye). Where it covers a pixel several times, the lines of its
// nearer layers are also drawn under the cut-away geometry between those layers and the
// farthest one.
//
// Z buffers (clip_surface_depth_buffers): the clip needs 2. With mode Transparent the method
// starts from DRAWBUF (Z buffer 0) and reuses CLIPBUF, whose work is done:
//   btf2, btf1        2: PREVIOUS = DRAWBUF, CURRENT = CLIPBUF's buffer
//   ftb-tz            3: DRAWBUF is STATIC, buffers 1 and 2 are PREVIOUS and CURRENT
//   ftb-copy          3: DRAWBUF is the saved depth copied into CURRENT, 1 and 2 peel
//   ftb-dz            3: redraws the opaque depth each iteration: the clip rendering again,
//                       beyond CLIPBUF, which the method keeps out of its hands (reserved)
//   dual-peel, wboit, reference: as render_transparency requires (checked there; not built
//                       in render_transparency yet)
// render_clip_surface checks these Z buffers before drawing anything; the method's other needs
// (stencil bits, colour buffers, accumulation) are checked by render_transparency itself, after
// the clip has been drawn.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "pipeline/api.hpp"
#include "techniques/transparency.hpp"

namespace onyx {

struct ClipSurfaceScene {
  // The clip surface's triangles (no colour needed: colour writes are off).
  std::function<void(Context&)> draw_clip_surface;
  // Draws every object with colour. The technique has set Z buffer `zbuffer` to LESS with
  // writes and the CLIPBUF test GREATER; a callback that draws in several passes (an ambient
  // pass, then lights added with depth EQUAL) may change zbuffer's test and write (and the
  // blend function) but must leave the other Z buffers alone.
  std::function<void(Context&, int zbuffer)> draw_scene;
  // The transparency surface (mode Transparent): the objects again, each as a transparent
  // surface (drawn with its alpha), one callback per surface; see render_transparency.
  std::vector<std::function<void(Context&)>> transparent_segments;
  // Optional: the clip surface as lines, with their colour.
  std::function<void(Context&)> draw_clip_wireframe;
};

enum class ClipMode : uint8_t { Clip, Transparent };  // --set clip.mode
inline constexpr EnumName<ClipMode> kClipModeNames[]{{ClipMode::Clip, "clip"}, {ClipMode::Transparent, "transparent"}};
constexpr EnumNames<ClipMode> enum_names(ClipMode) { return {kClipModeNames}; }

struct ClipSurfaceOptions {
  ClipMode mode = ClipMode::Clip;
  bool wireframe = true;             // draws draw_clip_wireframe if given
  TransparencyOptions transparency;  // mode Transparent; opaque_zbuffer is set by the technique
  // Mode Transparent: what composites the segments; empty: render_transparency (a study may
  // put a fragment capture here).
  std::function<TransparencyResult(Context&, const TransparentScene&, const TransparencyOptions&)> transparency_step;
};

struct ClipSurfaceResult {
  TransparencyResult transparency;  // mode Transparent only
  // Fragments of the clip surface that passed CLIPBUF's GREATER test and were written: the
  // pixels it covers when it covers each once; a pixel where a farther layer is drawn after a
  // nearer one counts again.
  uint64_t clip_fragments = 0;
};

constexpr int kClipDrawBuffer = 0;  // DRAWBUF
constexpr int kClipClipBuffer = 1;  // CLIPBUF

// The Z buffers render_clip_surface checks for (the table above).
int clip_surface_depth_buffers(const ClipSurfaceOptions& o);

// Renders into colour buffer 0. Throws onyx::Error for missing callbacks or too few Z buffers
// before drawing; render_transparency's own errors (mode Transparent) come through.
ClipSurfaceResult render_clip_surface(Context& ctx, const ClipSurfaceScene& s, const ClipSurfaceOptions& o);

}  // namespace onyx
