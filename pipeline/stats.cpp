#include "pipeline/stats.hpp"

namespace onyx {

int FrameStats::pass_count() const {
  int n = 0;
  for (const auto& p : passes) n += p.kind != PassKind::Unscoped;
  return n;
}

int FrameStats::pass_count(PassKind k) const {
  int n = 0;
  for (const auto& p : passes) n += p.kind == k;
  return n;
}

}  // namespace onyx
