// Replay of a command trace (docs/trace.md) into a new Context, optionally under another
// hardware configuration. A malformed or truncated trace, or a call the hardware cannot do,
// stops replay with an onyx::Error naming the file, the line and the call.
#pragma once

#include <functional>
#include <istream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/context.hpp"

namespace onyx {

struct ReplayOptions {
  // key=value overrides of the recorded hardware configuration (HardwareConfig::set keys).
  std::vector<std::pair<std::string, std::string>> hw_overrides;
  // Called after each end_pass line has run: the pass's ordinal (0-based, in the order the
  // passes ended), its kind and label.
  std::function<void(Context&, int ordinal, PassKind, const std::string& label)> on_pass_end;
};

struct ReplayResult {
  std::unique_ptr<Context> context;  // the replayed Context, synced
  HardwareConfig recorded;           // the configuration in the trace's header
  HardwareConfig used;               // after overrides
  size_t lines = 0;                  // calls replayed
  // Query results that differ from the recorded ones: the technique's control flow was
  // recorded for the original hardware, so a replay under another one may draw more or less.
  std::vector<std::string> warnings;
};

ReplayResult replay_trace(std::istream& in, const std::string& name, const ReplayOptions& opt);
ReplayResult replay_trace_file(const std::string& path, const ReplayOptions& opt);

}  // namespace onyx
