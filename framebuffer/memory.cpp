#include "framebuffer/memory.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>

#include "framebuffer/enum_names.hpp"
#include "framebuffer/error.hpp"

namespace onyx {

std::string format_bytes(uint64_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes");
  static constexpr const char* kUnits[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double v = static_cast<double>(bytes) / 1024.0;
  int u = 0;
  while (v >= 1023.95 && u + 1 < 6) {  // 1023.95 would print as "1024.0"
    v /= 1024.0;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  std::string s = buf;
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);  // "512 MiB", not "512.0 MiB"
  return s + " " + kUnits[u];
}

std::optional<uint64_t> parse_bytes(std::string_view text) {
  size_t i = 0;
  while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) ++i;
  size_t digits_end = i;
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) ++i;
  }
  const std::string_view number = text.substr(0, i);
  if (digits_end == 0 || number.back() == '.') return std::nullopt;
  std::string unit(text.substr(i));
  for (char& c : unit) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  int shift = -1;
  static constexpr const char* kPrefixes = "kmgt";
  if (unit.empty() || unit == "b") shift = 0;
  else if (const char* p = std::strchr(kPrefixes, unit[0]);
           p && *p && (unit.size() == 1 || unit.substr(1) == "b" || unit.substr(1) == "ib"))
    shift = 10 * static_cast<int>(p - kPrefixes + 1);
  if (shift < 0) return std::nullopt;
  const bool fraction = digits_end != number.size();
  if (shift == 0) {  // bytes: a whole number
    if (fraction) return std::nullopt;
    uint64_t v = 0;
    const auto [p, ec] = std::from_chars(number.data(), number.data() + number.size(), v);
    if (ec != std::errc() || p != number.data() + number.size() || v == 0) return std::nullopt;
    return v;
  }
  // A number times 2^shift: in long double (64-bit mantissa), checked against 2^64 before it is
  // converted.
  const long double v = std::strtold(std::string(number).c_str(), nullptr) * static_cast<long double>(1ull << shift);
  if (!(v >= 1.0L) || v >= 18446744073709551616.0L) return std::nullopt;
  return static_cast<uint64_t>(v);
}

namespace {

// A cgroup's memory limit in bytes from its file ("max", or a number), nullopt when unlimited or
// unreadable.
std::optional<uint64_t> cgroup_limit(const char* path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word)) return std::nullopt;
  uint64_t v = 0;
  const auto [p, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
  if (ec != std::errc() || p != word.data() + word.size() || v == 0) return std::nullopt;
  return v;
}

}  // namespace

uint64_t physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  uint64_t total = pages > 0 && page > 0 ? static_cast<uint64_t>(pages) * static_cast<uint64_t>(page)
                                         : uint64_t{4} << 30;  // unknown: assume 4 GiB
  for (const char* path : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"})
    if (const auto limit = cgroup_limit(path)) total = std::min(total, *limit);
  return total;
}

uint64_t default_memory_budget() { return physical_memory_bytes() / 100 * kDefaultBudgetPercent; }

void MemoryEstimate::add(uint64_t part_bytes, const std::string& what) {
  bytes += part_bytes;
  if (!detail.empty()) detail += ", ";
  detail += what;
}

MemoryEstimate framebuffer_memory(const HardwareConfig& hw) {
  const uint64_t px = tiled_pixel_count(hw);
  MemoryEstimate e;
  // "2 Z buffers (fixed24, 1 GiB each)", "stencil (8 bits, 512 MiB)"
  auto part = [&](const std::string& name, int count, const std::string& format, uint64_t bytes_per_pixel) {
    const uint64_t each = px * bytes_per_pixel;
    e.bytes += each * static_cast<uint64_t>(count);
    std::string what = (count == 1 ? name : std::to_string(count) + " " + name + "s") + " (" + format + ", " +
                       format_bytes(each) + (count == 1 ? ")" : " each)");
    e.detail += (e.detail.empty() ? std::to_string(hw.width) + "x" + std::to_string(hw.height) + ": " : ", ") + what;
  };
  part("colour buffer", hw.color_buffers, std::string(to_string(hw.color_format)),
       hw.color_format == ColorFormat::RGBA8 ? 4 : 16);
  part("Z buffer", hw.depth_buffers, std::string(to_string(hw.depth_format)), 4);             // every format in 32 bits
  if (hw.stencil_bits > 0) part("stencil", 1, std::to_string(hw.stencil_bits) + " bits", 2);  // 16 bits stored
  if (hw.accum_format != AccumFormat::None)
    part("accumulation buffer", 1, std::string(to_string(hw.accum_format)),
         hw.accum_format == AccumFormat::Int16 ? 8 : 16);
  return e;
}

uint64_t MemoryBudget::left_after(uint64_t used) const {
  if (!limited()) return std::numeric_limits<uint64_t>::max();
  return used >= max_bytes ? 0 : max_bytes - used;
}

std::string MemoryBudget::describe() const { return name + " (" + format_bytes(max_bytes) + ")"; }

void MemoryBudget::check(std::string_view what, const MemoryEstimate& e, std::string_view advice) const {
  if (!limited() || e.bytes <= max_bytes) return;
  std::string msg = std::string(what) + " needs " + format_bytes(e.bytes);
  if (!e.detail.empty()) msg += " (" + e.detail + ")";
  msg += " but " + name + " is " + format_bytes(max_bytes);
  if (!advice.empty()) msg += "; " + std::string(advice);
  throw Error(msg);
}

}  // namespace onyx
