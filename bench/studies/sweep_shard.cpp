#include "bench/studies/sweep_shard.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "io/image_compare.hpp"
#include "io/image_io.hpp"
#include "io/stats_json.hpp"
#include "pipeline/api.hpp"
#include "scenes/bundled.hpp"

#ifndef ONYX_VERSION
#error "ONYX_VERSION is defined by bench/studies/CMakeLists.txt"
#endif

namespace onyx {
namespace {

constexpr const char* kPartFormat = "onyx-sweep-part";
constexpr int kPartVersion = 1;

std::string read_file(const std::string& path, const std::string& what) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("sweep: cannot read " + what + " '" + path + "'");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string hash_of(const std::string& bytes) { return hex64(fnv1a64(bytes.data(), bytes.size())); }

// The scene file's hash; a .gltf's with the files its buffers and images name (data: URIs are in
// the file already), in the order it names them.
std::string scene_hash(const std::string& scene) {
  const std::string path = resolve_scene(scene);
  std::string bytes = read_file(path, "the scene");
  if (std::filesystem::path(path).extension() == ".gltf") {
    const nlohmann::json j = nlohmann::json::parse(bytes, nullptr, false);
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    std::string all = bytes;
    if (!j.is_discarded())
      for (const char* list : {"buffers", "images"})
        if (j.contains(list) && j[list].is_array())
          for (const nlohmann::json& e : j[list])
            if (e.is_object() && e.contains("uri") && e["uri"].is_string()) {
              const std::string uri = e["uri"].get<std::string>();
              if (uri.rfind("data:", 0) != 0) all += read_file((dir / uri).string(), "the scene's file");
            }
    bytes = std::move(all);
  }
  return hash_of(bytes);
}

nlohmann::json row_json(const SweepRow& row) {
  nlohmann::json j;
  j["combination"] = row.combination;
  j["values"] = row.values;
  j["ms_median"] = row.ms_median;
  j["ms_min"] = row.ms_min;
  j["passes"] = row.passes;
  j["passes_by_kind"] = row.passes_by_kind;
  j["frames"] = row.frames;
  j["specular_images"] = row.specular_images;
  j["specular_culled"] = row.specular_culled;
  j["specular_predicted"] = row.specular_predicted;
  j["color_hash"] = row.color_hash;
  j["compared"] = row.compared;
  if (row.compared) j["error"] = nlohmann::json::parse(compare_json(row.error));  // onyx compare's JSON
  return j;
}

SweepRow row_of(const nlohmann::json& j) {
  SweepRow row;
  row.combination = j.at("combination").get<size_t>();
  row.values = j.at("values").get<std::vector<std::string>>();
  row.ms_median = j.at("ms_median").get<double>();
  row.ms_min = j.at("ms_min").get<double>();
  row.passes = j.at("passes").get<int64_t>();
  row.passes_by_kind = j.at("passes_by_kind").get<std::map<std::string, int64_t>>();
  row.frames = j.at("frames").get<int>();
  row.specular_images = j.at("specular_images").get<int64_t>();
  row.specular_culled = j.at("specular_culled").get<int64_t>();
  row.specular_predicted = j.at("specular_predicted").get<int64_t>();
  row.color_hash = j.at("color_hash").get<std::string>();
  row.compared = j.at("compared").get<bool>();
  if (row.compared) {
    const nlohmann::json& e = j.at("error");
    row.error.width = e.at("width").get<int>();
    row.error.height = e.at("height").get<int>();
    row.error.pixels = e.at("pixels").get<size_t>();
    row.error.rmse = e.at("rmse").get<double>();
    // null: identical images (JSON has no infinity).
    row.error.psnr = e.at("psnr").is_null() ? std::numeric_limits<double>::infinity() : e.at("psnr").get<double>();
    row.error.max_abs = e.at("max_abs").get<double>();
    row.error.mean_abs = e.at("mean_abs").get<double>();
    row.error.over_share = e.at("over_share").get<double>();
    row.error.over_pixels = e.at("over_pixels").get<size_t>();
    row.error.threshold = e.at("threshold").get<double>();
  }
  return row;
}

std::string shard_text(int k, int n) { return std::to_string(k) + "/" + std::to_string(n); }

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

}  // namespace

SweepShard parse_sweep_shard(const std::string& text) {
  const std::string what = "--shard '" + text + "'";
  const size_t slash = text.find('/');
  auto integer = [&](const std::string& s, const char* name) {
    if (s.empty() || s.size() > 5 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw Error(what + ": " + name + " must be a whole number (expected K/N, shard K of N, 1 <= K <= N)");
    return std::stoi(s);
  };
  if (slash == std::string::npos) throw Error(what + ": expected K/N (shard K of N, 1 <= K <= N)");
  SweepShard s;
  s.index = integer(text.substr(0, slash), "K");
  s.count = integer(text.substr(slash + 1), "N");
  if (s.count < 1 || s.count > 10000) throw Error(what + ": N must be 1..10000");
  if (s.index < 1 || s.index > s.count)
    throw Error(what + ": K must be 1.." + std::to_string(s.count) + " (shards count from 1)");
  return s;
}

nlohmann::json sweep_identity(const SweepOptions& opt) {
  nlohmann::json id;
  id["scene"] = opt.scene;
  id["scene_hash"] = scene_hash(opt.scene);
  nlohmann::json grid = nlohmann::json::array();
  for (const SweepAxis& a : opt.grid) grid.push_back({{"key", a.key}, {"values", a.values}});
  id["grid"] = grid;
  nlohmann::json sets = nlohmann::json::array();
  for (const auto& [k, v] : opt.sets) sets.push_back({k, v});
  id["settings"] = sets;
  nlohmann::json hw = hardware_json(opt.hw);
  hw["threads"] = opt.hw.threads;  // as given (0: each machine's own), not as this machine resolves it
  hw.erase("bytes_per_pixel");
  id["hardware"] = hw;
  id["repeat"] = opt.repeat;
  id["onyx_version"] = ONYX_VERSION;
  if (opt.reference.empty()) id["reference"] = nullptr;
  else
    id["reference"] = {{"path", opt.reference},
                       {"hash", hash_of(read_file(opt.reference, "the reference"))},
                       {"ms", opt.reference_ms},
                       {"label", opt.reference_label}};
  return id;
}

void write_sweep_part(OutputFiles& out, const std::string& path, const SweepOptions& opt, const SweepResult& r,
                      double elapsed_ms) {
  nlohmann::json j;
  j["format"] = kPartFormat;
  j["version"] = kPartVersion;
  j["sweep"] = sweep_identity(opt);
  j["shard"] = {{"index", opt.shard}, {"count", opt.shards}};
  j["combinations"] = sweep_combinations(opt.grid);
  j["ran"] = {{"host", host_name()}, {"threads", resolved_thread_count(opt.hw)}, {"ms", elapsed_ms}};
  nlohmann::json rows = nlohmann::json::array();
  for (const SweepRow& row : r.rows) rows.push_back(row_json(row));
  j["rows"] = rows;
  write_json_file(out, path, j);
}

namespace {

MergedSweep merge_checked(const std::vector<std::string>& parts) {
  if (parts.empty()) throw Error("sweep merge: no parts given");
  struct Part {
    std::string path;
    nlohmann::json j;
    int k = 0, n = 0;
  };
  std::vector<Part> ps;
  for (const std::string& path : parts) {
    Part p;
    p.path = path;
    p.j = nlohmann::json::parse(read_file(path, "the part"), nullptr, false);
    if (p.j.is_discarded() || !p.j.is_object() || p.j.value("format", "") != kPartFormat)
      throw Error("sweep merge: '" + path + "' is not a sweep part (onyx sweep --shard K/N --out PART.json)");
    if (p.j.value("version", 0) != kPartVersion)
      throw Error("sweep merge: '" + path + "' is a part of version " + p.j.value("version", nlohmann::json()).dump() +
                  "; this onyx reads version " + std::to_string(kPartVersion));
    try {
      p.k = p.j.at("shard").at("index").get<int>();
      p.n = p.j.at("shard").at("count").get<int>();
      p.j.at("sweep").at("grid");
      p.j.at("rows").get<std::vector<nlohmann::json>>();
    } catch (const nlohmann::json::exception& e) {
      throw Error("sweep merge: '" + path + "' is not a complete part: " + e.what());
    }
    ps.push_back(std::move(p));
  }
  // One sweep: the first part's identity, field by field.
  const Part& first = ps.front();
  for (const Part& p : ps) {
    std::string differ;
    const nlohmann::json &a = first.j["sweep"], &b = p.j["sweep"];
    for (const auto& [key, value] : a.items())
      if (!b.contains(key) || b[key] != value) differ += (differ.empty() ? "" : ", ") + key;
    for (const auto& [key, value] : b.items())
      if (!a.contains(key)) differ += (differ.empty() ? "" : ", ") + key;
    if (!differ.empty()) {
      std::string detail;
      for (const char* key : {"scene", "scene_hash", "onyx_version", "repeat"})
        if (a.value(key, nlohmann::json()) != b.value(key, nlohmann::json()))
          detail += std::string("; ") + key + " " + a.value(key, nlohmann::json()).dump() + " against " +
                    b.value(key, nlohmann::json()).dump();
      throw Error("sweep merge: '" + p.path + "' and '" + first.path + "' are parts of different sweeps: their " +
                  differ + " differ" + detail);
    }
    if (p.n != first.n)
      throw Error("sweep merge: '" + p.path + "' is shard " + shard_text(p.k, p.n) + " but '" + first.path +
                  "' is shard " + shard_text(first.k, first.n) + ": one sweep is cut into one number of shards");
  }
  // Every shard once.
  const int n = first.n;
  if (n < 1) throw Error("sweep merge: '" + first.path + "' says " + std::to_string(n) + " shards");
  std::vector<const Part*> by_shard(static_cast<size_t>(n), nullptr);
  for (const Part& p : ps) {
    if (p.k < 1 || p.k > n) throw Error("sweep merge: '" + p.path + "' says it is shard " + shard_text(p.k, n));
    const Part*& slot = by_shard[static_cast<size_t>(p.k - 1)];
    if (slot)
      throw Error("sweep merge: shard " + shard_text(p.k, n) + " is given twice: '" + slot->path + "' and '" + p.path +
                  "'");
    slot = &p;
  }
  std::string missing;
  int missing_count = 0;
  for (int k = 1; k <= n; ++k)
    if (!by_shard[static_cast<size_t>(k - 1)]) {
      missing += (missing.empty() ? "" : ", ") + shard_text(k, n);
      ++missing_count;
    }
  if (missing_count > 0)
    throw Error("sweep merge: " + std::string(missing_count == 1 ? "shard " : "shards ") + missing +
                (missing_count == 1 ? " is" : " are") + " missing (" + std::to_string(ps.size()) + " of " +
                std::to_string(n) + " parts given)");

  // The options the shards ran with.
  MergedSweep m;
  m.shards = n;
  const nlohmann::json& id = first.j["sweep"];
  SweepOptions& o = m.options;
  o.scene = id.at("scene").get<std::string>();
  for (const nlohmann::json& a : id.at("grid")) {
    SweepAxis axis;
    axis.key = a.at("key").get<std::string>();
    axis.values = a.at("values").get<std::vector<std::string>>();
    o.grid.push_back(std::move(axis));
  }
  for (const nlohmann::json& kv : id.at("settings"))
    o.sets.emplace_back(kv.at(0).get<std::string>(), kv.at(1).get<std::string>());
  o.repeat = id.at("repeat").get<int>();
  o.hw.width = id.at("hardware").at("width").get<int>();
  o.hw.height = id.at("hardware").at("height").get<int>();
  if (!id.at("reference").is_null()) {
    o.reference = id["reference"].at("path").get<std::string>();
    o.reference_ms = id["reference"].at("ms").get<double>();
    o.reference_label = id["reference"].at("label").get<std::string>();
  }
  // The rows, in grid order: each shard's are its combinations, with their values.
  const size_t combos = sweep_combinations(o.grid);
  SweepResult& r = m.result;
  r.grid = o.grid;
  r.width = o.hw.width;
  r.height = o.hw.height;
  r.reference_ms = o.reference_ms;
  r.reference_label = o.reference_label;
  r.rows.resize(combos);
  for (int k = 1; k <= n; ++k) {
    const Part& p = *by_shard[static_cast<size_t>(k - 1)];
    const std::vector<size_t> mine = shard_combinations(combos, k, n);
    const nlohmann::json& rows = p.j["rows"];
    if (rows.size() != mine.size())
      throw Error("sweep merge: '" + p.path + "' has " + std::to_string(rows.size()) + " rows; shard " +
                  shard_text(k, n) + " of " + std::to_string(combos) + " combinations has " +
                  std::to_string(mine.size()));
    for (size_t i = 0; i < mine.size(); ++i) {
      SweepRow row;
      try {
        row = row_of(rows[i]);
      } catch (const nlohmann::json::exception& e) {
        throw Error("sweep merge: '" + p.path + "': row " + std::to_string(i) + " is not complete: " + e.what());
      }
      if (row.combination != mine[i] || row.values != combination_values(o.grid, mine[i]))
        throw Error("sweep merge: '" + p.path + "': row " + std::to_string(i) + " is combination " +
                    std::to_string(row.combination) + ", not shard " + shard_text(k, n) + "'s " +
                    std::to_string(mine[i]));
      r.rows[mine[i]] = std::move(row);
    }
    m.hosts.push_back(p.j.value("ran", nlohmann::json::object()).value("host", "?"));
    m.slowest_ms = std::max(m.slowest_ms, p.j.value("ran", nlohmann::json::object()).value("ms", 0.0));
  }
  mark_pareto(r.rows);
  return m;
}

}  // namespace

MergedSweep merge_sweep_parts(const std::vector<std::string>& parts) {
  try {
    return merge_checked(parts);
  } catch (const nlohmann::json::exception& e) {
    // A part edited or cut short: a field missing or of another type.
    throw Error(std::string("sweep merge: a part is not as onyx sweep --shard writes it: ") + e.what());
  }
}

}  // namespace onyx
