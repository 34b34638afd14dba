#include "techniques/back_to_front.hpp"

namespace onyx {
BackToFrontResult render_back_to_front(Context& ctx, const TransparentScene& scene, const BackToFrontOptions& opt) {
  TransparencyOptions o;
  o.method = opt.two_pass ? TransparencyMethod::Btf2 : TransparencyMethod::Btf1;
  o.max_iterations = opt.max_iterations;
  o.shrink = opt.shrink;
  const TransparencyResult r = render_transparency(ctx, scene, o);
  return {r.layers, r.drawn};
}

}  // namespace onyx
