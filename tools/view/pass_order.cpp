#include "tools/view/pass_order.hpp"

namespace onyx::view {

std::vector<PassEntry> pass_end_order(const FrameStats& stats) {
  std::vector<PassEntry> out;
  std::vector<const PassRecord*> open;
  auto end = [&] {
    const PassRecord& r = *open.back();
    open.pop_back();
    PassEntry e;
    e.ordinal = static_cast<int>(out.size());
    e.kind = r.kind;
    e.label = r.label;
    e.depth = r.depth;
    e.commands = r.commands;
    e.counters = r.counters;
    out.push_back(std::move(e));
  };
  for (const PassRecord& r : stats.passes) {
    if (r.kind == PassKind::Unscoped) continue;  // work outside every scope: no pass ended
    while (!open.empty() && open.back()->depth >= r.depth) end();
    open.push_back(&r);
  }
  while (!open.empty()) end();
  return out;
}

}  // namespace onyx::view
