// libFuzzer target over the trace parser and replay (tools/fuzz.sh). Any input must either
// replay or stop with onyx::Error; anything else (a crash, a sanitizer report, another
// exception, a hang) is a bug. The resolution is forced small so every input runs fast.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "framebuffer/error.hpp"
#include "pipeline/replay.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  onyx::ReplayOptions opt;
  opt.hw_overrides = {{"width", "24"}, {"height", "16"}, {"threads", "1"}, {"tile_size", "8"}};
  opt.budget.max_bytes = uint64_t{256} << 20;  // the lines' limits against a budget too (docs/trace.md "Limits")
  try {
    onyx::replay_trace(in, "fuzz", opt);
  } catch (const onyx::Error&) {}
  return 0;
}
