// The DZ/TZ peeling methods of section 3.3.2 (btf2, btf1, ftb-dz, ftb-tz, ftb-copy) and the
// dispatch to the others, against the Context API only.
//
// One iteration keeps, per pixel, the next fragment in compositing order after the one the
// last iteration kept. The order is by depth, and at equal depth by surface (transparency.hpp):
// back to front, the lower surface index first; front to back, the higher first. A fragment is
// a candidate when it is strictly past PREVIOUS in depth, or at PREVIOUS's depth exactly and
// past the last kept surface. The second kind needs the last kept surface's id, which the
// stencil still holds from the last iteration's tagging, so the depth pass has two parts:
//   (b) ties:  PREVIOUS EQUAL, stencil id compared with the surface's, drawn in order;
//   (a) the rest: PREVIOUS LESS (back to front) / GREATER (front to back);
// and in both CURRENT keeps the farthest / nearest candidate, the first drawn on equal depth.
// Front to back tags surface i with n + 1 - i, so that "past the last kept surface" is
// "tag greater than the stored tag" in both directions (one stencil comparison, GL's GREATER).
//
// The stencil (low bits first):
//   id  bits [0, b)      the tag of the surface kept in the pixel (1..n; 0 none)
//   N   bit b (+ 1)      "not drawn in this iteration": set over the screen when an iteration
//                        begins, cleared by the tag write. The colour pass draws where the tag
//                        is fresh (N clear), so a stale tag never blends its surface twice.
// The shrinking area (section 3.3.2: "the viable drawing area effectively shrinks with each
// iteration"): a pixel where an iteration drew nothing is closed for good. The dissertation
// keeps the iteration number in the stencil, valid where it equals the iteration and incremented
// where drawn; that needs log2(iterations) bits. Here the iteration number is kept modulo 2 --
// two N bits used alternately, the last iteration's tested (N clear = open), this iteration's
// written -- the kind of method "not limited by the stencil buffer depth" the text mentions: a
// closed pixel keeps its N bit set in every later iteration, since nothing is drawn there.
//
// The colour pass (btf2, ftb-*) draws surface i where the stencil holds its fresh tag and the
// fragment's depth is EQUAL to CURRENT. The dissertation turns Z off there; the EQUAL test is
// added so that a surface covering a pixel twice (a closed transparent mesh) blends only the
// fragment that was kept. Depth values are bit-identical between the passes (same geometry,
// same state), so EQUAL selects exactly the kept fragment.
#include "techniques/transparency.hpp"

#include <algorithm>
#include <bit>
#include <string>
#include <utility>

#include "pipeline/api.hpp"
#include "techniques/common.hpp"
#include "techniques/dual_peel.hpp"
#include "techniques/transparency_reference.hpp"
#include "techniques/wboit.hpp"

namespace onyx {

bool is_exact(TransparencyMethod m) { return m != TransparencyMethod::Wboit; }

int stencil_bits_for_ids(size_t n) {
  int b = 0;
  while ((size_t{1} << b) <= n) ++b;
  return b;
}

namespace {

bool back_to_front(TransparencyMethod m) { return m == TransparencyMethod::Btf2 || m == TransparencyMethod::Btf1; }

}  // namespace

const char* technique_name(TransparencyMethod m) {
  switch (m) {
    case TransparencyMethod::Btf2: return "back-to-front transparency (btf2: DZ buffer, two passes)";
    case TransparencyMethod::Btf1: return "back-to-front transparency (btf1: DZ buffer, one pass)";
    case TransparencyMethod::FtbDz: return "front-to-back transparency (ftb-dz: DZ buffer, opaque redrawn)";
    case TransparencyMethod::FtbTz: return "front-to-back transparency (ftb-tz: TZ buffer, STATIC)";
    case TransparencyMethod::FtbCopy: return "front-to-back transparency (ftb-copy: DZ buffer + a depth copy)";
    case TransparencyMethod::DualPeel: return "dual depth peeling";
    case TransparencyMethod::Wboit: return "weighted blended OIT";
    case TransparencyMethod::Reference: return "transparency reference (fragment capture)";
  }
  return "transparency";
}

namespace {

// The stencil layout of the file comment.
struct StencilLayout {
  int id_bits = 0;
  uint32_t id_mask = 0;
  uint32_t n_bit[2] = {0, 0};  // the N bit of even and odd iterations (the same without shrink)
  int bits = 0;
};

StencilLayout stencil_layout(size_t surfaces, bool shrink) {
  StencilLayout l;
  l.id_bits = stencil_bits_for_ids(surfaces);
  l.id_mask = (1u << l.id_bits) - 1u;
  l.n_bit[0] = 1u << l.id_bits;
  l.n_bit[1] = shrink ? 1u << (l.id_bits + 1) : l.n_bit[0];
  l.bits = l.id_bits + (shrink ? 2 : 1);
  return l;
}

Requirements dz_requirements(const TransparencyOptions& opt, size_t surfaces) {
  const TransparencyMethod m = opt.method;
  const bool btf = back_to_front(m);
  const bool one_pass = m == TransparencyMethod::Btf1;
  const bool given = opt.opaque_zbuffer >= 0;
  Requirements req;
  req.stencil_bits = opt.stencil_shift + stencil_layout(surfaces, opt.shrink).bits;
  req.depth_buffers = (btf || m == TransparencyMethod::FtbDz) ? 2 : 3;
  if (given && req.depth_buffers < opt.opaque_zbuffer + 1) req.depth_buffers = opt.opaque_zbuffer + 1;
  if (opt.reserved_zbuffer >= 0) {
    if (!given || opt.reserved_zbuffer == opt.opaque_zbuffer)
      throw Error(std::string(technique_name(m)) + ": reserved_zbuffer needs a given opaque image in another Z buffer");
    req.depth_buffers = std::max(req.depth_buffers + 1, opt.reserved_zbuffer + 1);
  }
  // (The buffers other than opaque_zbuffer are taken in order below; with 2 buffers and
  // opaque_zbuffer 1 they are 0 and, for the 3-buffer methods, 2.)
  req.accumulation = one_pass || !btf;
  req.color_buffers = one_pass ? 2 : 1;
  return req;
}

TransparencyResult render_dz(Context& ctx, const TransparentScene& scene, const TransparencyOptions& opt) {
  const TransparencyMethod m = opt.method;
  const bool btf = back_to_front(m);
  const bool one_pass = m == TransparencyMethod::Btf1;
  const size_t n = scene.surfaces.size();
  const StencilLayout st = stencil_layout(n, opt.shrink);
  const bool given = opt.opaque_zbuffer >= 0;  // the opaque image is already there

  ctx.require(dz_requirements(opt, n), technique_name(m));
  // The stencil unit through the area (TransparencyOptions::stencil_area): the method's values
  // shifted up, every test also asking that the area's bits read 0. The area's bits are the
  // highest compared, so a GREATER test fails outside it whatever the tags; ALWAYS becomes EQUAL
  // on the area alone (the reference keeps the tag for REPLACE).
  const int sh = opt.stencil_shift;
  const uint32_t area = opt.stencil_area;
  auto stencil_func = [&](CompareFunc f, uint32_t ref, uint32_t mask) {
    if (f == CompareFunc::Always && area != 0) ctx.stencil_func(CompareFunc::Equal, ref << sh, area);
    else ctx.stencil_func(f, ref << sh, (mask << sh) | area);
  };
  auto stencil_write_mask = [&](uint32_t bits) { ctx.stencil_write_mask(bits << sh); };
  auto clear_stencil = [&](uint32_t v) {
    ctx.clear_stencil(v << sh);
    ctx.clear(kClearStencil);
  };
  if (opt.max_iterations < 1) throw Error(std::string(technique_name(m)) + ": max_iterations must be >= 1");
  if (m == TransparencyMethod::FtbDz && !scene.draw_opaque)
    throw Error(std::string(technique_name(m)) +
                " redraws the opaque depth every iteration and needs the opaque objects (draw_opaque); "
                "use ftb-tz or ftb-copy when the opaque image is given");

  // Z buffer roles. Back to front: PREVIOUS starts as the opaque depth. Front to back: the
  // opaque depth is STATIC (TZ), the copy source (ftb-copy), or redrawn into CURRENT (ftb-dz).
  int previous = 0, current = 1, opaque_z = 0;
  if (given) {
    opaque_z = opt.opaque_zbuffer;
    int others[2], k = 0;
    for (int b = 0; b < 4 && k < 2; ++b)
      if (b != opaque_z && b != opt.reserved_zbuffer) others[k++] = b;
    if (btf) {
      previous = opaque_z;
      current = others[0];
    } else if (m == TransparencyMethod::FtbDz) {  // redrawn each iteration: its buffer is free
      previous = others[0];
      current = opaque_z;
    } else {
      previous = others[0];
      current = others[1];
    }
  } else {
    opaque_z = btf ? previous : (m == TransparencyMethod::FtbDz ? current : 2);
  }

  TransparencyResult result;
  result.method = m;
  if (!given) draw_opaque_pass(ctx, scene, opaque_z, "opaque objects");
  if (!btf) {
    PassScope pass(ctx, PassKind::Accumulation, "save the opaque image");
    ctx.read_buffer(0);
    ctx.accumulate(AccumOp::Load, 1.0f);
    ctx.draw_buffer(0);
    ctx.clear_color(glm::vec4(0.0f));
    ctx.clear(kClearColor);
    ctx.depth_clear(previous, 0.0);  // ZMIN: every transparent fragment is farther than it
  }
  stencil_write_mask(0xFFFFu & ((1u << st.bits) - 1u));
  clear_stencil(0);  // no tags, every pixel open

  // Surface i's tag and the drawing order (ties resolve to the first drawn).
  auto tag = [&](size_t i) { return static_cast<uint32_t>(btf ? i + 1 : n - i); };
  auto surface_at = [&](size_t k) { return btf ? k : n - 1 - k; };          // ascending tag
  const CompareFunc past = btf ? CompareFunc::Less : CompareFunc::Greater;  // PREVIOUS test
  const CompareFunc keep = btf ? CompareFunc::Greater : CompareFunc::Less;  // CURRENT test

  for (int it = 0; it < opt.max_iterations; ++it) {
    if (btf && it > 0) std::swap(previous, current);
    const uint32_t n_open = st.n_bit[(it + 1) % 2];  // last iteration's N (shrink)
    const uint32_t n_now = st.n_bit[it % 2];
    const std::string label = "layer " + std::to_string(it + 1);
    ++result.iterations;
    uint64_t drawn = 0;
    {
      PassScope pass(ctx, one_pass ? PassKind::Transparency : PassKind::DepthOnly, label + (one_pass ? "" : " depth"));
      depth_tests_off(ctx);
      if (btf) {
        ctx.depth_clear(current, 0.0);  // ZMIN, for "furthest"
      } else if (m == TransparencyMethod::FtbDz) {
        ctx.color_write_mask(0);
        ctx.stencil_enable(false);
        ctx.depth_clear(current, 1.0);
        ctx.depth_function(current, CompareFunc::Less);
        ctx.depth_write(current);
        scene.draw_opaque(ctx);  // the opaque depth again, colour off
      } else if (m == TransparencyMethod::FtbTz) {
        ctx.depth_clear(current, 1.0);
        ctx.depth_function(opaque_z, CompareFunc::Less);  // the STATIC buffer
      } else {
        ctx.copy_depth(opaque_z, current);
      }
      // This iteration's N bit, set everywhere; the tag writes clear it.
      stencil_write_mask(n_now);
      clear_stencil(n_now);
      stencil_write_mask(st.id_mask | n_now);
      ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Replace);
      ctx.stencil_enable(true);
      ctx.depth_function(current, keep);
      ctx.depth_write(current);
      if (one_pass) {
        ctx.draw_buffer(1);
        ctx.clear_color(glm::vec4(0.0f));
        ctx.clear(kClearColor);
        ctx.blend_function(BlendFactor::One, BlendFactor::Zero);  // overwrite: the last kept wins
        ctx.color_write_mask(0xFFFFFFFFu);
      } else {
        ctx.color_write_mask(0);
      }
      const int q = ctx.begin_query();
      if (it > 0) {  // (b) ties at PREVIOUS's depth, past the stored tag (in an open pixel)
        ctx.depth_function(previous, CompareFunc::Equal);
        const uint32_t cmp_mask = st.id_mask | (opt.shrink ? n_open : 0u);
        for (size_t k = 0; k < n; ++k) {
          const size_t i = surface_at(k);
          stencil_func(CompareFunc::Greater, tag(i), cmp_mask);  // tag > stored (closed: N set, larger)
          scene.surfaces[i](ctx);
        }
      }
      ctx.depth_function(previous, past);  // (a) strictly past PREVIOUS
      for (size_t k = 0; k < n; ++k) {
        const size_t i = surface_at(k);
        if (opt.shrink && it > 0) stencil_func(CompareFunc::Equal, tag(i), n_open);  // open pixels
        else stencil_func(CompareFunc::Always, tag(i), 0u);
        scene.surfaces[i](ctx);
      }
      ctx.end_query();
      drawn = ctx.query_result(q);
    }
    result.drawn.push_back(drawn);
    if (drawn == 0) {
      result.complete = true;
      break;
    }
    ++result.layers;
    if (one_pass) {
      PassScope pass(ctx, PassKind::Composite, label + " blend");
      ctx.stencil_enable(false);
      ctx.read_buffer(1);
      ctx.accumulate(AccumOp::Load, 1.0f);
      ctx.draw_buffer(0);
      ctx.blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
      ctx.accumulate(AccumOp::ReturnBlend, 1.0f);
    } else {
      PassScope pass(ctx, PassKind::Transparency, label + " colour");
      ctx.color_write_mask(0xFFFFFFFFu);
      depth_tests_off(ctx);
      ctx.depth_function(current, CompareFunc::Equal);  // the kept fragment only (file comment)
      ctx.depth_write(Context::kNoBuffer);
      ctx.stencil_op(StencilOp::Keep, StencilOp::Keep, StencilOp::Keep);
      if (btf) {
        ctx.blend_function(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
      } else {  // gather under (front_to_back.hpp)
        ctx.color_blend_function(BlendFactor::SrcAlphaTimesOneMinusDstAlpha, BlendFactor::One);
        ctx.alpha_blend_function(BlendFactor::OneMinusDstAlpha, BlendFactor::One);
      }
      for (size_t i = 0; i < n; ++i) {
        stencil_func(CompareFunc::Equal, tag(i), st.id_mask | n_now);  // fresh tag
        scene.surfaces[i](ctx);
      }
    }
    if (!btf) std::swap(previous, current);
  }
  if (area != 0) {  // the method's bits back to 0 (the area's owner counts on them)
    stencil_write_mask(0xFFFFu & ((1u << st.bits) - 1u));
    clear_stencil(0);
  }
  ctx.stencil_enable(false);
  ctx.stencil_write_mask(0xFFFFu & ((1u << ctx.config().stencil_bits) - 1u));
  if (!btf) {
    PassScope pass(ctx, PassKind::Composite, "opaque under the layers");
    ctx.color_write_mask(0xFFFFFFFFu);
    ctx.draw_buffer(0);
    ctx.blend_function(BlendFactor::OneMinusDstAlpha, BlendFactor::One);
    ctx.accumulate(AccumOp::ReturnBlend, 1.0f);
  }
  restore_ordinary_state(ctx);
  return result;
}

}  // namespace

TransparencyResult render_transparency(Context& ctx, const TransparentScene& scene, const TransparencyOptions& opt) {
  if (opt.opaque_zbuffer >= ctx.config().depth_buffers)
    throw Error("transparency: opaque_zbuffer " + std::to_string(opt.opaque_zbuffer) + " is not one of the " +
                std::to_string(ctx.config().depth_buffers) + " Z buffers");
  if (opt.stencil_area != 0)  // the area's bits on top of what each method checks itself
    ctx.require(transparency_requirements(opt, scene.surfaces.size()), technique_name(opt.method));
  switch (opt.method) {
    case TransparencyMethod::Btf2:
    case TransparencyMethod::Btf1:
    case TransparencyMethod::FtbDz:
    case TransparencyMethod::FtbTz:
    case TransparencyMethod::FtbCopy: return render_dz(ctx, scene, opt);
    case TransparencyMethod::DualPeel: return render_dual_peel(ctx, scene, opt);
    case TransparencyMethod::Wboit: return render_wboit(ctx, scene, opt);
    case TransparencyMethod::Reference: return render_reference(ctx, scene, opt);
  }
  throw Error("transparency: unknown method " + std::to_string(static_cast<int>(opt.method)));
}

Requirements transparency_requirements(const TransparencyOptions& opt, size_t surfaces) {
  Requirements req;
  switch (opt.method) {
    case TransparencyMethod::DualPeel: req = dual_peel_requirements(opt); break;
    case TransparencyMethod::Wboit: req = wboit_requirements(opt); break;
    case TransparencyMethod::Reference: req.depth_buffers = opt.opaque_zbuffer >= 0 ? opt.opaque_zbuffer + 1 : 1; break;
    default: req = dz_requirements(opt, surfaces); break;
  }
  if (opt.stencil_area != 0) {
    // Inside a stencil area the area's bits lie above every bit the method (its tags) and the
    // area's owner (below stencil_shift) use, and the opaque image is the owner's.
    const int below = std::max(req.stencil_bits, opt.stencil_shift);
    if (opt.opaque_zbuffer < 0)
      throw Error(std::string(technique_name(opt.method)) +
                  " composites inside a stencil area only over a given opaque image");
    if ((opt.stencil_area & ((1u << below) - 1u)) != 0)
      throw Error(std::string(technique_name(opt.method)) + ": the stencil area's bits must lie above the " +
                  std::to_string(below) + " bits below them");
    req.stencil_bits = std::bit_width(opt.stencil_area);
  }
  return req;
}

}  // namespace onyx
