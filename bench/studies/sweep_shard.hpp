// A sweep past one machine (`onyx sweep --shard K/N` and `onyx sweep merge`): each shard renders
// its share of the grid's combinations (sweep.hpp's shard_combinations: K and N alone say which)
// and writes a part, a JSON file stamped with the sweep's identity; the merge checks that its
// parts are every shard of one sweep, once each, and writes the outputs one unsharded sweep
// writes (write_sweep_outputs), the same bits but for the timings (and the Pareto front, which
// follows the timings).
//
// The identity: the scene as given and the hash of its file (a .gltf's external buffers and
// images too), the grid, the base settings, the emulated hardware (every --hw value, threads as
// given), the repeat count, onyx's version, and the reference (its path as given, the hash of its
// file, its time and label). A part also says where it ran (host, threads used, time taken): not
// part of the identity.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/studies/sweep.hpp"
#include "io/output_file.hpp"

namespace onyx {

struct SweepShard {
  int index = 0, count = 0;  // K of N, 1 <= K <= N
};

// "K/N" (integers, 1 <= K <= N <= 10000); throws onyx::Error naming the text and what is wrong.
SweepShard parse_sweep_shard(const std::string& text);

// The identity of the sweep `opt` describes (see above). Reads the scene's and the reference's
// files; throws onyx::Error when one cannot be read.
nlohmann::json sweep_identity(const SweepOptions& opt);

// The part of shard opt.shard/opt.shards: the identity, the shard, where it ran and its rows, as
// an output of `out` (all or none at its commit).
void write_sweep_part(OutputFiles& out, const std::string& path, const SweepOptions& opt, const SweepResult& r,
                      double elapsed_ms);

struct MergedSweep {
  SweepOptions options;  // as the shards were given them (out_csv empty; the caller sets it)
  SweepResult result;    // every combination in grid order, the Pareto front marked
  int shards = 0;
  std::vector<std::string> hosts;  // where each shard ran, in shard order
  double slowest_ms = 0.0;         // the longest a shard took
};

// Reads the parts and checks them: each is a part (format and version), all have the first's
// identity (else the fields that differ are named, with both files), one shard count, every shard
// from 1 to N once (a duplicate names both files, the missing ones are listed) and each shard's
// rows are its combinations. Throws onyx::Error before anything is written.
MergedSweep merge_sweep_parts(const std::vector<std::string>& parts);

}  // namespace onyx
