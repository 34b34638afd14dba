#!/usr/bin/env python3
"""Line up two Google Benchmark JSON results by name and print, per benchmark, the change of its
time and every user counter that changed, in the manner of Google Benchmark's own compare tool
(tools/compare.py benchmarks A B): the Time and CPU columns are the relative change (new - old) /
old, then the old and new values in the results' time unit (that tool's U test of the
repetitions needs scipy and is left out). Beside them, the ratio new / old of
the time with its spread: ratio x sqrt(cv_old^2 + cv_new^2), the cv (stddev / mean of the
repetitions) from the results' cv aggregate or from the repetitions themselves; "?" with a single
run. The time compared is the median where the results have repetitions.

Under a benchmark, each counter whose value differs, old -> new. A change of a pass count
(passes.*, the scene benchmarks' counters: bench/README.md) is a behaviour change, marked
"BEHAVIOUR"; the summary at the end lists those benchmarks. Benchmarks only in one file and
benchmarks that failed are listed too.

    bench/compare.py [--filter REGEX] [--fail-on-behaviour] A.json B.json

Exit status: 0; 1 with --fail-on-behaviour when a pass count changed; 2 for bad arguments or a
file that is not a benchmark result (the message names the file and what is wrong).
"""

import argparse
import json
import math
import re
import statistics
import sys

# The fields of a benchmark entry that are not user counters.
STANDARD = {
    "name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
    "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit",
    "aggregate_name", "aggregate_unit", "label", "error_occurred", "error_message",
}
BEHAVIOUR = re.compile(r"^passes\.")


class BadInput(Exception):
    pass


class Result:
    """One benchmark of one file: its time (median of the repetitions), cv, counters, label."""

    def __init__(self, name):
        self.name = name
        self.runs = []        # iteration entries (one per repetition)
        self.aggregates = {}  # aggregate_name -> entry
        self.error = None

    def entry(self):
        """The entry whose values stand for the benchmark: the median, else the one run, else the mean."""
        if "median" in self.aggregates:
            return self.aggregates["median"]
        if len(self.runs) == 1:
            return self.runs[0]
        if "mean" in self.aggregates:
            return self.aggregates["mean"]
        return None

    def time(self, field):
        e = self.entry()
        if e is not None:
            return e[field]
        return statistics.median(r[field] for r in self.runs)

    def cv(self, field):
        if "cv" in self.aggregates and self.aggregates["cv"].get("aggregate_unit", "percentage") == "percentage":
            return self.aggregates["cv"][field]
        if "stddev" in self.aggregates and "mean" in self.aggregates and self.aggregates["mean"][field]:
            return self.aggregates["stddev"][field] / self.aggregates["mean"][field]
        values = [r[field] for r in self.runs]
        if len(values) >= 2 and statistics.mean(values):
            return statistics.stdev(values) / statistics.mean(values)
        return None

    def time_unit(self):
        return (self.entry() or self.runs[0]).get("time_unit", "ns")

    def counters(self):
        e = self.entry() or self.runs[0]
        return {k: v for k, v in e.items() if k not in STANDARD and isinstance(v, (int, float))}

    def label(self):
        e = self.entry() or self.runs[0]
        return e.get("label", "")


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except OSError as e:
        raise BadInput(f"{path}: cannot read it: {e.strerror}")
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise BadInput(f"{path}: not JSON: {e}")
    if not isinstance(data, dict) or not isinstance(data.get("benchmarks"), list):
        raise BadInput(f"{path}: not a Google Benchmark result (no \"benchmarks\" list; "
                       "write one with --benchmark_out=FILE --benchmark_out_format=json)")
    results = {}
    for i, b in enumerate(data["benchmarks"]):
        if not isinstance(b, dict) or not isinstance(b.get("name"), str):
            raise BadInput(f"{path}: benchmarks[{i}] has no name")
        name = b.get("run_name", b["name"])
        r = results.setdefault(name, Result(name))
        if b.get("error_occurred"):
            r.error = b.get("error_message", "failed")
            continue
        for field in ("real_time", "cpu_time"):
            if not isinstance(b.get(field), (int, float)):
                raise BadInput(f"{path}: {b['name']}: no {field}")
        if b.get("run_type") == "aggregate":
            r.aggregates[b.get("aggregate_name", "")] = b
        else:
            r.runs.append(b)
    return data.get("context", {}), results


def relative(old, new):
    if old == new:
        return 0.0
    return (new - old) / abs(old) if old else math.inf


def number(v):
    if isinstance(v, float) and v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def time_text(v):
    return f"{v:.3g}" if v < 100 else f"{v:.0f}"


def main(argv):
    ap = argparse.ArgumentParser(prog="bench/compare.py", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old", metavar="A.json")
    ap.add_argument("new", metavar="B.json")
    ap.add_argument("--filter", default="", help="compare only benchmarks whose name matches this regex")
    ap.add_argument("--fail-on-behaviour", action="store_true",
                    help="exit 1 when a pass count changed (a behaviour change)")
    args = ap.parse_args(argv)
    try:
        pattern = re.compile(args.filter)
    except re.error as e:
        print(f"bench/compare.py: --filter '{args.filter}': not a regular expression: {e}", file=sys.stderr)
        return 2
    try:
        ctx_old, old = load(args.old)
        ctx_new, new = load(args.new)
    except BadInput as e:
        print(f"bench/compare.py: {e}", file=sys.stderr)
        return 2

    names = [n for n in old if n in new and pattern.search(n)]
    width = max([len(n) for n in names] + [len("Benchmark")]) + 2
    out = [f"Comparing {args.old} to {args.new}"]
    for key in ("host_name", "num_cpus", "mhz_per_cpu", "library_build_type"):
        if ctx_old.get(key) != ctx_new.get(key):
            out.append(f"note: {key} differs: {ctx_old.get(key)} vs {ctx_new.get(key)}")
    relabelled = [n for n in names if old[n].label() != new[n].label() and not old[n].error and not new[n].error]
    if relabelled:
        n = relabelled[0]
        out.append(f"note: {len(relabelled)} of {len(names)} benchmarks ran another command line, e.g. {n}:")
        out.append(f"  old: {old[n].label()}")
        out.append(f"  new: {new[n].label()}")
    units = {r.time_unit() for n in names for r in (old[n], new[n]) if not r.error}
    if len(units) == 1:
        out.append(f"times in {units.pop()}; ratio = new / old time, ± its spread from the repetitions' cv")
        units = None  # one unit for all: said once
    header = (f"{'Benchmark':<{width}}{'Time':>10}{'CPU':>12}{'Time Old':>14}{'Time New':>14}"
              f"{'CPU Old':>14}{'CPU New':>14}   Ratio ± spread")
    out += [header, "-" * len(header)]
    behaviour, changed, failed = [], [], []
    for n in names:
        a, b = old[n], new[n]
        if a.error or b.error:
            out.append(f"{n:<{width}}error: " + "; ".join(
                f"{side}: {r.error}" for side, r in (("old", a), ("new", b)) if r.error))
            failed.append(n)
            continue
        unit = a.time_unit()
        ta, tb = a.time("real_time"), b.time("real_time")
        ca, cb = a.time("cpu_time"), b.time("cpu_time")
        if b.time_unit() != unit:
            out.append(f"{n:<{width}}time units differ ({unit} vs {b.time_unit()}): not compared")
            continue
        ratio = tb / ta if ta else math.inf
        cva, cvb = a.cv("real_time"), b.cv("real_time")
        spread = "?" if cva is None or cvb is None else f"{ratio * math.hypot(cva, cvb):.3f}"
        out.append(f"{n:<{width}}{relative(ta, tb):>+10.4f}{relative(ca, cb):>+12.4f}"
                   f"{time_text(ta):>14}{time_text(tb):>14}{time_text(ca):>14}{time_text(cb):>14}"
                   f"   {ratio:.3f} ± {spread}" + ("" if units is None else f" ({unit})"))
        ka, kb = a.counters(), b.counters()
        moved = False
        for k in sorted(set(ka) | set(kb)):
            va, vb = ka.get(k), kb.get(k)
            if va == vb:
                continue
            mark = "BEHAVIOUR" if BEHAVIOUR.match(k) else ""
            if mark:
                moved = True
            change = "" if va is None or vb is None or not va else f"{relative(va, vb):+.4f}"
            out.append(f"  {k:<{width - 2}}{change:>10}{'':>12}"
                       f"{'-' if va is None else number(va):>14}{'-' if vb is None else number(vb):>14}   {mark}")
            changed.append(n)
        if moved:
            behaviour.append(n)
    only_old = [n for n in old if n not in new and pattern.search(n)]
    only_new = [n for n in new if n not in old and pattern.search(n)]
    for title, ns in (("only in " + args.old, only_old), ("only in " + args.new, only_new)):
        if ns:
            out.append(f"{title}: " + ", ".join(ns))
    out.append("")
    out.append(f"{len(names)} benchmarks compared; {len(set(changed))} with a counter changed; "
               f"{len(behaviour)} with a pass count changed (behaviour changes)"
               + (": " + ", ".join(behaviour) if behaviour else "")
               + (f"; {len(failed)} failed" if failed else ""))
    print("\n".join(line.rstrip() for line in out))
    return 1 if behaviour and args.fail_on_behaviour else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
