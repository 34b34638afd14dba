// Memory estimates and the memory budget (issue 17): a command estimates what it is about to
// allocate (the framebuffer of a hardware configuration, a trace line's arrays) and, beyond its
// budget, refuses with the estimate and what to change, instead of running for a minute and
// ending in std::bad_alloc or the kernel's OOM killer. Estimates are upper bounds of what the
// named arrays take, not of the whole process (code, the allocator's slack, small tables).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "framebuffer/config.hpp"

namespace onyx {

// "812 bytes", "64.0 KiB", "9.6 GiB": binary units, one decimal from KiB on.
std::string format_bytes(uint64_t bytes);
// A size as --max-memory takes it: a whole number of bytes ("1000000") or a number with a binary
// unit K, M, G or T (also KB/KiB, ..., any case: "512M", "8G", "1.5GiB"). nullopt when the text
// is not one, is 0, or does not fit 64 bits.
std::optional<uint64_t> parse_bytes(std::string_view text);

// The machine's memory: physical memory (sysconf), or the cgroup's limit (memory.max) when that
// is lower, as in a container.
uint64_t physical_memory_bytes();
// The default budget: half of physical_memory_bytes() (kDefaultBudgetPercent).
inline constexpr int kDefaultBudgetPercent = 50;
uint64_t default_memory_budget();

// An estimate: its bytes and what they are ("16384x16384: 4 rgba32f colour buffers (4.0 GiB
// each), ...").
struct MemoryEstimate {
  uint64_t bytes = 0;
  std::string detail;
  // Adds `bytes` described as `what` (a part of the detail, joined by ", ").
  void add(uint64_t part_bytes, const std::string& what);
};

// Every buffer the configuration can allocate, in whole tiles as the framebuffer stores them:
// the colour buffers in their format, the Z buffers, the stencil planes and the accumulation
// buffer. A buffer is allocated on first use (DESIGN.md rule 6), so this is the most one
// Context's framebuffer takes.
MemoryEstimate framebuffer_memory(const HardwareConfig& hw);

// A limit on what a command may allocate. max_bytes 0: no limit.
struct MemoryBudget {
  uint64_t max_bytes = 0;
  std::string name = "the memory budget";  // how messages call the limit ("--max-memory")

  bool limited() const { return max_bytes > 0; }
  // What is left beside `used` (0 when used is beyond the limit); the largest value when unlimited.
  uint64_t left_after(uint64_t used) const;
  // The limit as messages give it: "NAME (12.0 GiB)".
  std::string describe() const;
  // Throws onyx::Error "WHAT needs BYTES (DETAIL) but NAME is LIMIT; ADVICE" when e.bytes is
  // beyond the limit.
  void check(std::string_view what, const MemoryEstimate& e, std::string_view advice) const;
};

}  // namespace onyx
