// splitmix64: the one fixed pseudo-random sequence of the benchmarks and the peer workloads, the
// same on every platform and compiler (std's distributions are not specified).
#pragma once

#include <cstdint>

namespace onyx::bench {

struct SplitMix64 {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  float unit() { return static_cast<float>(next() >> 40) * (1.0f / 16777216.0f); }  // [0, 1)
};

}  // namespace onyx::bench
