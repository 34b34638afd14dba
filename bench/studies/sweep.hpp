// The sweep of `onyx sweep` (chapter 7's study of speed against accuracy): every combination of
// a grid of --set values rendered in-process, each timed (median of several runs), its passes
// counted by kind, and its image compared with a reference image (the ray tracer's, or any
// image of the same size). Writes the CSV, plots (time against error with the Pareto front;
// passes against recursion depth with the predicted curve when reflection.depth is swept) and a
// Markdown report that embeds them.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "io/image_compare.hpp"
#include "pipeline/api.hpp"

namespace onyx {

struct SweepAxis {
  std::string key;
  std::vector<std::string> values;
};

// "key=v1,v2,..." to an axis; throws onyx::Error naming the text (no '=', no key, an empty value).
SweepAxis parse_sweep_axis(const std::string& text);

struct SweepOptions {
  std::string scene;                                      // a bundled name or a .gltf / .glb
  HardwareConfig hw;                                      // --width, --height, --hw, --threads, --tile
  std::vector<std::pair<std::string, std::string>> sets;  // --set: the base settings
  std::vector<SweepAxis> grid;                            // --grid, in order (the last varies fastest)
  int repeat = 3;                                         // timed runs per combination (the median is kept)
  std::string reference;                                  // reference image ("": no error columns)
  double reference_ms = -1.0;                             // the reference's own time (< 0: unknown)
  std::string reference_label;                            // how the reference was made (for the report)
  // > 0 with no reference image: the reference ray tracer (bench/reference) renders the base
  // settings at this many samples per pixel first, timed, as it reads them (its own limits, never
  // a swept key: bench/reference/reference.hpp's ReferenceSettings); its image is written beside
  // the CSV. A second one at 4 times the samples measures its noise.
  int reference_spp = 0;
  // --shard K/N (bench/studies/sweep_shard.hpp): only the combinations c with c % N == K - 1 are
  // rendered (K from 1; 0/0: all of them). A shard needs a reference image (--reference): the
  // reference is rendered once, not once per shard.
  int shard = 0, shards = 0;
  std::string out_csv;  // results.csv; plots and report beside it
};

struct SweepRow {
  size_t combination = 0;           // its index in the grid (the last axis varies fastest)
  std::vector<std::string> values;  // one per axis
  double ms_median = 0.0, ms_min = 0.0;
  int64_t passes = 0;
  std::map<std::string, int64_t> passes_by_kind;  // PassKind names
  int frames = 1;
  int64_t specular_images = 0, specular_culled = 0, specular_predicted = 0;
  std::string color_hash;
  bool compared = false;
  CompareResult error;  // against the reference (error vector dropped)
  bool pareto = false;  // on the time-error front (no other row is both faster and more accurate)
};

struct SweepResult {
  std::vector<SweepAxis> grid;
  std::vector<SweepRow> rows;
  int width = 0, height = 0;
  double reference_ms = -1.0;   // the reference's time (given, or measured with reference_spp)
  std::string reference_label;  // how it was made
  ColorImage reference_image;   // the rendered reference (reference_spp), empty otherwise
  // With reference_spp: the reference's RMSE against one with reference_noise_spp samples per
  // pixel (4 times as many, at most kMaxReferenceSpp; 0 and -1: not measured), and the swept keys
  // that change the reference (it reads them: they say what the scene is), in grid order.
  int reference_noise_spp = 0;
  double reference_noise = -1.0;
  std::vector<std::string> reference_keys;
};

// The number of combinations of a grid (the product of its axes' sizes).
size_t sweep_combinations(const std::vector<SweepAxis>& grid);
// The combinations of shard K of N (K from 1), in order: every N-th from K - 1, strided so that
// each shard gets its share of every axis's values, the costly ones too. shards 0: all of them.
std::vector<size_t> shard_combinations(size_t combos, int shard, int shards);
// The values of combination c, one per axis.
std::vector<std::string> combination_values(const std::vector<SweepAxis>& grid, size_t c);

// Marks each compared row that is on the time-error front (SweepRow::pareto).
void mark_pareto(std::vector<SweepRow>& rows);

// What the terminal says besides the files: a warning per swept key that changes the reference
// ("--grid lighting.model changes the reference too: ..."), without the program's name.
std::vector<std::string> sweep_warnings(const SweepOptions& opt, const SweepResult& r);

// Checks every setting and value first (applies each to a copy of the base): a bad key or value
// throws onyx::Error before anything is rendered. progress(done, total, label) after each run.
SweepResult run_sweep(const SweepOptions& opt, const std::function<void(int, int, const std::string&)>& progress = {});

// The outputs: the CSV (one row per combination, RFC 4180 quoting), the figure descriptions
// (bench/studies/figure.hpp; bench/studies/plot.py draws them) and the report (Markdown, showing the
// figures as plot.py names them) beside it (same stem: STEM.md, STEM_time_error.json,
// STEM_passes.json, and STEM_reference.exr / .png when the sweep rendered its reference), as
// outputs of `out` (io/output_file.hpp: all of them appear at its commit, or none); the form
// without a set commits them itself. Returns the paths written.
std::vector<std::string> write_sweep_outputs(OutputFiles& out, const SweepOptions& opt, const SweepResult& r);
std::vector<std::string> write_sweep_outputs(const SweepOptions& opt, const SweepResult& r);

}  // namespace onyx
