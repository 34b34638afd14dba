#!/usr/bin/env python3
"""The scene benchmarks count what `onyx render --stats` reports (the numbers come from one place,
techniques/frame/frame_figures.hpp): every BM_Scene benchmark runs once at a small size, then the
command line in its label runs through onyx with --stats, and each counter must equal the --stats
field it is named by ("passes.specular_image" is stats["passes"]["specular_image"], a field
absent from --stats is 0, and a path through a list is the sum over its elements:
"specular.levels.predicted"). A benchmark that failed must fail as onyx render with the same
message (checked under --hw stencil_bits=0). Also: every bundled scene has its defaults
benchmark; the refusals of an unknown scene and of bad options (an unknown --set key, a --hw key
twice, a size of 0); bench/compare.py lines two runs up (a run against itself changes nothing, a
changed pass count is marked as a behaviour change) and refuses a file that is not a result.

    scene_bench_test.py ONYX_BENCH ONYX COMPARE_PY [SIZE]
"""

import concurrent.futures
import copy
import json
import os
import shlex
import subprocess
import sys
import tempfile

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL: " + what)


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def stats_value(stats, path):
    """The --stats value at a dotted path: absent is 0, a list is summed over its elements."""
    def walk(node, keys):
        if not keys:
            return node
        if isinstance(node, list):
            return sum(walk(e, keys) for e in node)
        if not isinstance(node, dict) or keys[0] not in node:
            return 0
        return walk(node[keys[0]], keys[1:])
    return walk(stats, path.split("."))


def render_stats(onyx, label, tmp, i):
    args = shlex.split(label)
    assert args[:2] == ["onyx", "render"], label
    path = os.path.join(tmp, f"stats{i}.json")
    p = run([onyx] + args[1:] + ["--stats", path])
    if p.returncode != 0:
        return None, p.stderr
    with open(path) as f:
        return json.load(f), p.stderr


def check_against_stats(onyx, benchmarks, tmp, size):
    """Each benchmark's counters against the --stats of its label's command line (run in parallel);
    a failed benchmark's message against that command's error. Returns the counters compared."""
    def one(ib):
        i, b = ib
        return b, render_stats(onyx, b["label"], tmp, i)

    compared = 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        for b, (stats, err) in pool.map(one, enumerate(benchmarks)):
            name = b["name"]
            if b.get("error_occurred"):
                msg = b.get("error_message", "")
                check(stats is None and msg and msg in err, f"{name} failed ('{msg}'); so must {b['label']} ({err.strip()})")
                continue
            if stats is None:
                check(False, f"{name}: {b['label']} failed: {err.strip()}")
                continue
            counters = {k: v for k, v in b.items()
                        if k.split(".")[0] in ("passes", "specular", "shadows", "transparency", "units", "hardware")}
            check(counters.get("passes.total", 0) > 0, f"{name}: counts passes")
            check(f"{stats['hardware']['width']}x{stats['hardware']['height']}" == size, f"{name}: rendered at {size}")
            for k, v in sorted(counters.items()):
                want = stats_value(stats, k)
                check(v == want, f"{name}: counter {k} = {v}, --stats of '{b['label']}' has {want}")
                compared += 1
    return compared


def main():
    bench, onyx, compare = sys.argv[1:4]
    size = sys.argv[4] if len(sys.argv) > 4 else "48x32"  # WxH
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "scenes.json")
        p = run([bench, "--benchmark_filter=^BM_Scene/", "--benchmark_min_time=0", "--scene-size=" + size,
                 "--benchmark_out=" + out, "--benchmark_out_format=json", "--benchmark_format=json"])
        check(p.returncode == 0, f"onyx_bench exits {p.returncode}: {p.stderr[-2000:]}")
        with open(out) as f:
            result = json.load(f)
        benchmarks = result["benchmarks"]
        names = [b["name"] for b in benchmarks]
        check(len(names) == len(set(names)), "benchmark names are unique")
        scenes = run([onyx, "scenes"]).stdout.split()
        check(len(scenes) > 0, "onyx scenes lists the bundled scenes")
        for s in scenes:
            check(f"BM_Scene/{s}/defaults" in names, f"BM_Scene/{s}/defaults is a benchmark")
        for b in benchmarks:
            check(b["name"].count("/") == 2 and b["name"].startswith("BM_Scene/"),
                  f"{b['name']}: named BM_Scene/SCENE/VARIANT")
            check(b.get("iterations", 1) == 1 or b.get("error_occurred"), f"{b['name']}: ran once")
        keysets = {tuple(sorted(k for k in b if "." in k)) for b in benchmarks if not b.get("error_occurred")}
        check(len(keysets) == 1, f"every scene benchmark has the same counters: {len(keysets)} sets")

        compared = check_against_stats(onyx, benchmarks, tmp, size)
        check(compared > 0, "counters compared")
        print(f"scene_bench_test: {len(benchmarks)} scene benchmarks, {compared} counters compared with --stats")

        # A budget the frame refuses: the benchmark fails with onyx render's message.
        refused = os.path.join(tmp, "refused.json")
        p = run([bench, "--benchmark_filter=^BM_Scene/(glass-stack|shadows)/defaults$", "--benchmark_min_time=0",
                 "--scene-size=" + size, "--hw", "stencil_bits=0", "--benchmark_out=" + refused,
                 "--benchmark_out_format=json", "--benchmark_format=json"])
        with open(refused) as f:
            pinned = json.load(f)["benchmarks"]
        check([b["name"] for b in pinned if b.get("error_occurred")] == ["BM_Scene/glass-stack/defaults"],
              "--hw stencil_bits=0 fails glass-stack's transparency and not shadows' frame")
        check_against_stats(onyx, pinned, tmp, size)

        # Refusals: clear errors, non-zero exits.
        p = run([bench, "--scene", "no-such-scene", "--benchmark_list_tests"])
        check(p.returncode != 0 and "no-such-scene" in p.stderr, f"unknown scene refused: {p.returncode} {p.stderr}")
        p = run([bench, "--scene", os.path.join(tmp, "missing.gltf"), "--benchmark_list_tests"])
        check(p.returncode != 0 and "missing.gltf" in p.stderr, f"missing glTF refused: {p.returncode} {p.stderr}")
        p = run([bench, "--hw", "depth_buffers", "--benchmark_list_tests"])
        check(p.returncode != 0 and "--hw" in p.stderr, f"--hw without = refused: {p.stderr}")
        p = run([bench, "--set", "no.such.key=1", "--benchmark_list_tests"])
        check(p.returncode != 0 and "no.such.key" in p.stderr, f"unknown --set key refused: {p.stderr}")
        p = run([bench, "--hw", "depth_buffers=2", "--hw=depth_buffers=3", "--benchmark_list_tests"])
        check(p.returncode != 0 and "depth_buffers is given twice" in p.stderr, f"a --hw key twice refused: {p.stderr}")
        p = run([bench, "--scene-size=0", "--benchmark_list_tests"])
        check(p.returncode != 0 and "--scene-size" in p.stderr, f"--scene-size=0 refused: {p.stderr}")

        # bench/compare.py: the run against itself, and against a copy with a pass count changed.
        p = run([sys.executable, compare, out, out])
        check(p.returncode == 0, f"compare.py A A exits {p.returncode}: {p.stderr}")
        lines = p.stdout.splitlines()
        check(any(l.startswith("Benchmark") and "Time Old" in l for l in lines), "compare.py prints the table header")
        for b in benchmarks:
            check(any(l.startswith(b["name"] + " ") for l in lines), f"compare.py has a row for {b['name']}")
        check("BEHAVIOUR" not in p.stdout and "0 with a counter changed" in p.stdout,
              "a run against itself changes no counter")
        changed = copy.deepcopy(result)
        victim = next(b for b in changed["benchmarks"] if not b.get("error_occurred"))
        victim["passes.total"] += 1
        victim["units.raster.fragments"] += 1
        other = os.path.join(tmp, "changed.json")
        with open(other, "w") as f:
            json.dump(changed, f)
        p = run([sys.executable, compare, out, other])
        check(p.returncode == 0, f"compare.py exits 0 without --fail-on-behaviour: {p.returncode}")
        behaviour = [l for l in p.stdout.splitlines() if "BEHAVIOUR" in l]
        check(len(behaviour) == 1 and "passes.total" in behaviour[0], f"the pass count change is marked: {behaviour}")
        check(any("units.raster.fragments" in l and "BEHAVIOUR" not in l for l in p.stdout.splitlines()),
              "a changed counter that is not a pass count is listed unmarked")
        check(f"1 with a pass count changed (behaviour changes): {victim['name']}" in p.stdout,
              "the summary names the benchmark whose passes changed")
        p = run([sys.executable, compare, "--fail-on-behaviour", out, other])
        check(p.returncode == 1, f"--fail-on-behaviour exits 1 on a pass count change: {p.returncode}")
        bad = os.path.join(tmp, "bad.json")
        with open(bad, "w") as f:
            f.write("{not json")
        for path, what in ((bad, "not JSON"), (os.path.join(tmp, "absent.json"), "cannot read it"), (onyx, "not JSON")):
            p = run([sys.executable, compare, out, path])
            check(p.returncode == 2 and path in p.stderr and what in p.stderr,
                  f"compare.py refuses {path} ({what}): {p.returncode} {p.stderr}")
        with open(bad, "w") as f:
            json.dump({"context": {}}, f)
        p = run([sys.executable, compare, bad, out])
        check(p.returncode == 2 and "not a Google Benchmark result" in p.stderr, f"compare.py refuses JSON without benchmarks: {p.stderr}")

    if failures:
        print(f"scene_bench_test: {len(failures)} failures")
        return 1
    print("scene_bench_test: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
