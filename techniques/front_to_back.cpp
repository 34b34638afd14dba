#include "techniques/front_to_back.hpp"

namespace onyx {

FrontToBackResult render_front_to_back(Context& ctx, const TransparentScene& scene, const FrontToBackOptions& opt) {
  TransparencyOptions o;
  o.method = opt.variant == FrontToBackVariant::Dz   ? TransparencyMethod::FtbDz
             : opt.variant == FrontToBackVariant::Tz ? TransparencyMethod::FtbTz
                                                     : TransparencyMethod::FtbCopy;
  o.max_iterations = opt.max_iterations;
  o.shrink = opt.shrink;
  const TransparencyResult r = render_transparency(ctx, scene, o);
  return {r.layers, r.drawn};
}

}  // namespace onyx
