// The peer workloads (bench/README.md, "The peer harness"): each is onyx command streams recorded
// from a Context with start_trace and decoded, so that onyx and GL run the very same calls. A
// workload is a setup stream (not timed) and a body stream (timed), run one after the other on one
// context.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "pipeline/api.hpp"

namespace onyx::peer {

enum class RateUnit : uint8_t { Gpixel, Mtri, Mline, UsPerPass, Frames };

struct Workload {
  std::string name;         // "W1", ..., "W7-shadows", "L1"
  std::string description;  // what the body does
  RateUnit unit = RateUnit::Gpixel;
  double amount = 0.0;  // per body run, in the unit's count: pixels, triangles, lines, passes, frames
  DecodedTrace setup, body;
  // The primitives in window coordinates, where the workload draws in pixel coordinates (W3, W4,
  // W4b, L1, L2): --check places the pixels where the two sides differ against their edges.
  std::vector<std::array<glm::vec2, 3>> triangles;
  std::vector<std::array<float, 3>> triangle_z;  // their window depths (in [0, 1])
  std::vector<std::array<glm::vec2, 2>> segments;
  size_t lines = 0;
};

// The names --workloads takes, in the order they run ("W7" stands for every W7-*).
std::vector<std::string> workload_names();
// Expands "W7" and checks every name; throws onyx::Error naming an unknown one.
std::vector<std::string> resolve_workload_names(const std::vector<std::string>& names);

// The hardware every workload is recorded and run under: the size and threads asked for, one Z
// buffer (fixed24), 8 stencil bits, one RGBA8 colour buffer, the int16 accumulation buffer.
HardwareConfig peer_hardware(int width, int height, int threads);

// Records the workload on a Context of that hardware (which renders it once, untimed).
Workload make_workload(const std::string& name, const HardwareConfig& hw);
// A trace file as a workload (unit frames/s): the whole trace is the body.
Workload trace_workload(const std::string& path);

std::string unit_name(RateUnit u);  // "Gpixel/s", "Mtri/s", "Mline/s", "us/pass", "frames/s"
// The rate in the unit from the seconds of one body run; speed is the same number made larger-is-
// faster (us/pass inverted), so that ratio = onyx speed / Mesa speed reads alike on every row.
double rate_of(const Workload& w, double seconds);
double speed_of(const Workload& w, double seconds);

}  // namespace onyx::peer
