#!/usr/bin/env python3
"""The layering check (DESIGN.md "Layers"): every #include "..." of the source tree must point
down the layers, and code above pipeline/ must reach the pipeline only through its public API
header, pipeline/api.hpp.

    framebuffer <- raster <- pipeline <- {techniques, scenes, io} <- frame <- bench <- {tools, python}

(frame is techniques/frame/; tests/ and examples/ may include anything.) An include is checked
against the layer of the file that contains it:

- a layer includes itself and the layers below it, never one above or beside it;
- above pipeline/, the only header of framebuffer/, raster/ or pipeline/ it may name is
  pipeline/api.hpp (the closed API: the units' implementation headers stay behind it);
- an include names a file of the tree (rooted at the source tree: "raster/setup.hpp").

Usage: check_layers.py [ROOT]   (default: the tree this script is in). Prints one line per bad
include, FILE:LINE: what is wrong, and exits 1 if there is any, 0 otherwise.
"""

import os
import re
import sys

API = "pipeline/api.hpp"

# Layer name -> the layers it may include (besides itself). "api" stands for pipeline/api.hpp.
ALLOWED = {
    "framebuffer": set(),
    "raster": {"framebuffer"},
    "pipeline": {"framebuffer", "raster"},
    "techniques": {"api"},
    "scenes": {"api"},
    "io": {"api"},
    "frame": {"api", "techniques", "scenes", "io"},
    "bench": {"api", "techniques", "scenes", "io", "frame"},
    "tools": {"api", "techniques", "scenes", "io", "frame", "bench"},
    "python": {"api", "techniques", "scenes", "io", "frame", "bench"},  # a face, as tools/
}
LOW = {"framebuffer", "raster", "pipeline"}
FREE = ("tests/", "examples/")  # may include anything
SKIP_DIRS = {".git", "build", "out"}
SOURCE_EXT = (".cpp", ".hpp", ".h", ".cc")
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def layer_of(path):
    """The layer of a path relative to the root, or None for a path outside every layer."""
    if path.startswith("techniques/frame/"):
        return "frame"
    top = path.split("/", 1)[0]
    return top if top in ALLOWED else None


def check_include(src_layer, inc):
    """What is wrong with an include of `inc` from a file of `src_layer`, or None."""
    dst = layer_of(inc)
    if dst is None:
        return None if src_layer is None else f'"{inc}" is outside every layer'
    if src_layer is None or dst == src_layer:
        return None
    if dst in LOW and src_layer not in LOW:
        if inc == API and "api" in ALLOWED[src_layer]:
            return None
        return f'"{inc}" skips the API: {src_layer}/ includes only {API} of the pipeline'
    if dst not in ALLOWED[src_layer]:
        order = ["framebuffer", "raster", "pipeline", "techniques", "scenes", "io", "frame", "bench", "tools", "python"]
        up = order.index(dst) > order.index(src_layer)
        how = "points up" if up else "goes sideways"
        return f'"{inc}" {how}: {src_layer} may include {", ".join(sorted(ALLOWED[src_layer]))} and itself'
    return None


def source_files(root):
    for base, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS and not d.startswith("build"))
        for f in sorted(files):
            if f.endswith(SOURCE_EXT):
                yield os.path.relpath(os.path.join(base, f), root).replace(os.sep, "/")


def check_tree(root):
    """Every bad include below root, as (file, line, message)."""
    problems = []
    for rel in source_files(root):
        if rel.startswith(FREE):
            continue
        src_layer = layer_of(rel)
        with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as fh:
            for n, line in enumerate(fh, 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                inc = m.group(1)
                if src_layer is not None and not os.path.isfile(os.path.join(root, inc)):
                    problems.append((rel, n, f'"{inc}" is not a file of the tree (includes are rooted at the source tree)'))
                    continue
                msg = check_include(src_layer, inc)
                if msg:
                    problems.append((rel, n, msg))
    return problems


def main(argv):
    root = argv[1] if len(argv) > 1 else os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    if not os.path.isdir(root):
        print(f"check_layers: {root}: not a directory", file=sys.stderr)
        return 2
    problems = check_tree(root)
    for f, n, msg in problems:
        print(f"{f}:{n}: {msg}")
    files = sum(1 for _ in source_files(root))
    print(f"check_layers: {files} files, {len(problems)} bad includes", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
