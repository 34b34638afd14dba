#!/usr/bin/env python3
"""Draw onyx figure descriptions as SVG and PNG.

usage: python3 bench/studies/plot.py FIG.json [FIG2.json ...] [--out-dir DIR]

The studies' tools (onyx sweep, onyx_stability, onyx_study, onyx_ward_fit,
onyx_refraction_error) write what a figure shows as JSON (the format is described in
bench/studies/figure.hpp); this script draws each FIG.json as FIG.svg and FIG.png, beside it or in
DIR. Every figure has one look (style() below): real fonts, log axes where the description
flags them, each curve its own marker and line style (hollow markers of decreasing size, so
that curves lying on each other stay distinguishable), a curve's style the same in every panel
of a figure, and one legend under the panels, off the data.

Needs matplotlib (Debian: python3-matplotlib); without a display, MPLBACKEND=Agg is used. If
this python3 cannot import matplotlib and Debian's /usr/bin/python3 can, it runs that one.

exit status: 0 every figure drawn, 1 a file missing or not a figure description (the other
files are still drawn), 2 usage error.
"""
import argparse
import json
import math
import os
import sys

DEBIAN_PYTHON = "/usr/bin/python3"

# The look shared by every figure: colour-blind-safe colours (Okabe and Ito), markers and
# line styles enough for ten curves in one panel.
COLOURS = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#8C6D31"]
MARKERS = ["o", "s", "^", "D", "v", "P", "X", "<", ">", "*"]
LINESTYLES = ["-", (0, (5, 2)), (0, (1, 1.4)), (0, (7, 2, 1.5, 2)), (0, (11, 3)),
              (0, (3, 1.5, 1, 1.5, 1, 1.5)), (0, (2.5, 2.5)), (0, (9, 2, 2, 2)), (0, (5, 5)),
              (0, (1, 3.5))]
HATCHES = ["", "///", "...", "xx", "\\\\", "oo"]
PNG_DPI = 150


class FigureError(Exception):
    pass


def import_matplotlib():
    os.environ.setdefault("MPLBACKEND", "Agg")
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        here = os.path.realpath(sys.executable or "")
        if (os.environ.get("ONYX_PLOT_REEXEC") != "1" and os.path.exists(DEBIAN_PYTHON)
                and here != os.path.realpath(DEBIAN_PYTHON)):
            os.environ["ONYX_PLOT_REEXEC"] = "1"
            os.execv(DEBIAN_PYTHON, [DEBIAN_PYTHON, os.path.abspath(__file__)] + sys.argv[1:])
        sys.stderr.write("plot.py: %s cannot import matplotlib: install Debian's python3-matplotlib "
                         "(apt-get install python3-matplotlib)\n" % (sys.executable or "python3"))
        sys.exit(1)
    import matplotlib
    matplotlib.use("Agg")


def style():
    """The rcParams every figure is drawn with."""
    import matplotlib as mpl
    mpl.rcParams.update({
        "font.family": "DejaVu Sans",
        "font.size": 9,
        "axes.titlesize": 9.5,
        "axes.labelsize": 9,
        "figure.titlesize": 11,
        "figure.titleweight": "bold",
        "legend.fontsize": 8.5,
        "legend.frameon": False,
        "xtick.labelsize": 8,
        "ytick.labelsize": 8,
        "axes.grid": True,
        "axes.grid.which": "major",
        "grid.color": "#dddddd",
        "grid.linewidth": 0.6,
        "axes.edgecolor": "#444444",
        "axes.linewidth": 0.8,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "axes.axisbelow": True,
        "lines.linewidth": 1.6,
        "image.interpolation": "nearest",
        "savefig.dpi": PNG_DPI,
        "svg.hashsalt": "onyx-figure",  # the same SVG for the same figure
        "svg.fonttype": "path",
    })


def curve_style(index, colour_index, lines):
    """The look of the index-th curve label of a figure (colour_index: its group's)."""
    return dict(
        color=COLOURS[colour_index % len(COLOURS)],
        marker=MARKERS[index % len(MARKERS)],
        markersize=7.5 - 0.5 * (index % 5),
        markerfacecolor="none",
        markeredgewidth=1.3,
        linestyle=LINESTYLES[index % len(LINESTYLES)] if lines else "none",
        linewidth=max(1.0, 2.0 - 0.12 * index),
        zorder=2 + 0.01 * index,
    )


# ---- reading -------------------------------------------------------------------------------

def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            fig = json.load(f)
    except FileNotFoundError:
        raise FigureError("%s: no such file" % path)
    except IsADirectoryError:
        raise FigureError("%s: a directory, not a figure description" % path)
    except json.JSONDecodeError as e:
        raise FigureError("%s: not valid JSON (line %d column %d: %s)" % (path, e.lineno, e.colno, e.msg))
    except (OSError, UnicodeDecodeError) as e:
        raise FigureError("%s: cannot read it: %s" % (path, e))
    if not isinstance(fig, dict) or fig.get("format") != "onyx-figure":
        raise FigureError("%s: not an onyx figure description (no \"format\": \"onyx-figure\"; "
                          "bench/studies/figure.hpp describes the format)" % path)
    if fig.get("version") != 1:
        raise FigureError("%s: figure format version %r; this plot.py draws version 1" % (path, fig.get("version")))
    panels = fig.get("panels")
    if not isinstance(panels, list) or not panels:
        raise FigureError("%s: no panels" % path)
    for i, p in enumerate(panels):
        where = "%s: panel %d" % (path, i + 1)
        kind = p.get("kind", "curves")
        if kind == "curves":
            for c in p.get("curves", []):
                x, y = c.get("x", []), c.get("y", [])
                if len(x) != len(y):
                    raise FigureError("%s: curve %r has %d x values but %d y values" % (where, c.get("label"), len(x), len(y)))
        elif kind == "bars":
            n = len(p.get("categories", []))
            for s in p.get("series", []):
                if len(s.get("values", [])) != n:
                    raise FigureError("%s: bar series %r needs a value per category (%d)" % (where, s.get("label"), n))
        elif kind == "image":
            if not p.get("image"):
                raise FigureError("%s: an image panel without \"image\"" % where)
        else:
            raise FigureError("%s: unknown kind %r (curves, bars or image)" % (where, kind))
    return fig


def number(v):
    return math.nan if v is None else float(v)


# ---- drawing -------------------------------------------------------------------------------

def legend_styles(fig):
    """Label -> (label index, colour index), in order of first appearance over all panels."""
    labels, groups = {}, {}
    for p in fig["panels"]:
        for c in p.get("curves", []) if p.get("kind", "curves") == "curves" else []:
            label = c.get("label", "")
            if label in labels:
                continue
            group = c.get("group") or ("label:" + label)
            groups.setdefault(group, len(groups))
            labels[label] = (len(labels), groups[group])
    return labels


def draw_curves(ax, p, styles, handles):
    from matplotlib.ticker import MaxNLocator
    log_x, log_y = bool(p.get("log_x")), bool(p.get("log_y"))
    all_x, all_y, lines = [], [], []
    for c in p.get("curves", []):
        label = c.get("label", "")
        index, colour = styles[label]
        texts = c.get("point_labels") or [None] * len(c["x"])
        xs, ys, ts = [], [], []
        for x, y, t in zip(c["x"], c["y"], texts):
            x, y = number(x), number(y)
            if math.isnan(x) or (log_x and x <= 0):
                continue
            if log_y and not y > 0:
                y = math.nan  # a log axis has no 0: no point
            xs.append(x)
            ys.append(y)
            ts.append(t)
        all_x += xs
        all_y += [y for y in ys if not math.isnan(y)]
        look = curve_style(index, colour, c.get("style", "lines") == "lines")
        (line,) = ax.plot(xs, ys, label=label, **look)
        lines.append(line)
        handles.setdefault(label, line)
        for x, y, t in zip(xs, ys, ts):
            if t and not math.isnan(y):
                ax.annotate(t, (x, y), xytext=(5, 4), textcoords="offset points", fontsize=7, color=look["color"])
    if log_x:
        ax.set_xscale("log")
    if log_y:
        ax.set_yscale("log")
    if not log_x and all_x and all(float(x).is_integer() for x in all_x) and max(all_x) - min(all_x) <= 20:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.margins(x=0.04, y=0.06)
    if p.get("y_min") is not None:
        ax.set_ylim(bottom=p["y_min"])
    if p.get("y_max") is not None:
        ax.set_ylim(top=p["y_max"])
    if p.get("reverse_x"):
        ax.invert_xaxis()
    # Markers on the limits (a 0 on y_min 0) drawn whole when every point lies within them.
    (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
    if all(x0 <= x <= x1 for x in all_x) and all(y0 <= y <= y1 for y in all_y):
        for line in lines:
            line.set_clip_on(False)


def draw_bars(ax, p, handles):
    from matplotlib.patches import Patch
    cats, series = p.get("categories", []), p.get("series", [])
    n = max(1, len(series))
    width = 0.8 / n
    log_y = bool(p.get("log_y"))
    values = [number(v) for s in series for v in s["values"]]
    positive = [v for v in values if v > 0]
    top = max(positive, default=1.0)
    # A log axis has no 0: the bars rise from the decade below the smallest value.
    base = 10.0 ** math.floor(math.log10(min(positive))) if log_y and positive else 0.0
    for k, s in enumerate(series):
        colour, hatch = COLOURS[k % len(COLOURS)], HATCHES[k % len(HATCHES)]
        for i, v in enumerate(s["values"]):
            x = i - 0.4 + width * (k + 0.5)
            v = number(v)
            if math.isnan(v) or (log_y and v <= 0):
                ax.text(x, base if log_y else 0, "none", ha="center", va="bottom", fontsize=7, color="#666666",
                        rotation=90)
                continue
            ax.bar(x, v - base, width * 0.9, bottom=base, color=colour, hatch=hatch, edgecolor="white",
                   linewidth=0.6, zorder=2)
            if p.get("value_labels"):
                ax.annotate("%.3g" % v, (x, v), xytext=(0, 2), textcoords="offset points", ha="center",
                            va="bottom", fontsize=7)
        handles.setdefault(s.get("label", ""), Patch(facecolor=colour, hatch=hatch, edgecolor="white",
                                                     label=s.get("label", "")))
    ax.set_xticks(range(len(cats)))
    ax.set_xticklabels(cats)
    ax.grid(False, axis="x")
    if log_y:
        ax.set_yscale("log")
        ax.set_ylim(base, top * 2.5)
    else:
        ax.set_ylim(0, top * 1.15)


def draw_image(ax, p, base, where):
    import matplotlib.image as mpimg
    path = os.path.join(base, p["image"])
    try:
        img = mpimg.imread(path)
    except FileNotFoundError:
        raise FigureError("%s: the image %s does not exist" % (where, path))
    except Exception as e:  # a broken or non-PNG file
        raise FigureError("%s: cannot read the image %s: %s" % (where, path, e))
    if p.get("crop"):
        x, y, w, h = p["crop"]
        if x < 0 or y < 0 or x + w > img.shape[1] or y + h > img.shape[0]:
            raise FigureError("%s: crop %r lies outside %s (%dx%d)" % (where, p["crop"], path, img.shape[1], img.shape[0]))
        img = img[y:y + h, x:x + w]
    ax.imshow(img, interpolation="nearest", aspect=p.get("aspect", "equal"))
    ax.grid(False)
    for side in ("top", "right", "bottom", "left"):
        ax.spines[side].set_visible(True)
        ax.spines[side].set_color("#999999")
    xt, yt = p.get("x_ticks") or [], p.get("y_ticks") or []
    ax.set_xticks([t[0] for t in xt])
    ax.set_xticklabels([t[1] for t in xt])
    ax.set_yticks([t[0] for t in yt])
    ax.set_yticklabels([t[1] for t in yt])
    if not xt and not yt:
        ax.tick_params(length=0)


def panel_size(p, base):
    """Inches (width, height) of one panel."""
    kind = p.get("kind", "curves")
    if kind != "image":
        return 4.4, 3.3
    if p.get("aspect") == "auto":
        return 7.0, 2.6
    if p.get("crop"):
        w, h = p["crop"][2], p["crop"][3]
    else:
        import matplotlib.image as mpimg
        try:
            shape = mpimg.imread(os.path.join(base, p["image"])).shape
            w, h = shape[1], shape[0]
        except Exception:
            w, h = 256, 256  # draw_image reports it
    scale = max(1, round(300.0 / w)) if w < 300 else 1  # whole pixels where the width allows
    width = max(2.4, min(3.6, w * scale / PNG_DPI))
    lines = 1 + str(p.get("title", "")).count("\n") if p.get("title") else 0
    return width + 0.2, width * h / w + 0.2 + 0.22 * lines


def legend_columns(labels, width_in):
    """The most legend columns (filled top to bottom, as matplotlib does) that fit the width."""
    for ncol in range(len(labels), 0, -1):
        rows = (len(labels) + ncol - 1) // ncol
        cols = [labels[c * rows:(c + 1) * rows] for c in range(ncol)]
        need = sum(0.062 * max(len(t) for t in col) + 0.95 for col in cols if col)
        if need <= width_in:
            return ncol
    return 1


def draw(fig_desc, path, out_dir):
    import matplotlib.pyplot as plt
    from matplotlib import cm, colors
    from matplotlib.patches import Patch
    base = os.path.dirname(path) or "."
    panels = fig_desc["panels"]
    cols = fig_desc.get("columns") or len(panels)
    cols = max(1, min(cols, len(panels)))
    rows = (len(panels) + cols - 1) // cols
    sizes = [panel_size(p, base) for p in panels]
    pw, ph = max(s[0] for s in sizes), max(s[1] for s in sizes)
    if len(panels) == 1 and panels[0].get("kind", "curves") == "curves":
        pw, ph = 5.8, 3.8
    extra_h = (0.4 if fig_desc.get("title") else 0.0) + (0.8 if fig_desc.get("colorbar") else 0.0)
    fig, axes = plt.subplots(rows, cols, figsize=(pw * cols, ph * rows + extra_h), squeeze=False,
                             constrained_layout=True)
    styles = legend_styles(fig_desc)
    handles = {}
    for i, p in enumerate(panels):
        ax = axes[i // cols][i % cols]
        where = "%s: panel %d" % (path, i + 1)
        kind = p.get("kind", "curves")
        if kind == "curves":
            draw_curves(ax, p, styles, handles)
        elif kind == "bars":
            draw_bars(ax, p, handles)
        else:
            draw_image(ax, p, base, where)
        if p.get("title"):
            ax.set_title(p["title"])
        if p.get("x_label"):
            ax.set_xlabel(p["x_label"])
        if p.get("y_label"):
            ax.set_ylabel(p["y_label"])
    for i in range(len(panels), rows * cols):
        axes[i // cols][i % cols].set_visible(False)
    if fig_desc.get("title"):
        fig.suptitle(fig_desc["title"])
    cb = fig_desc.get("colorbar")
    if cb:
        norm = colors.LogNorm(cb["min"], cb["max"]) if cb.get("log") else colors.Normalize(cb["min"], cb["max"])
        cmap = colors.LinearSegmentedColormap.from_list("onyx", cb["colors"])
        used = [a for row in axes for a in row if a.get_visible()]
        bar = fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=used, orientation="horizontal",
                           fraction=0.05, aspect=45, shrink=0.7)
        bar.set_label(cb.get("label", ""))
    items = list(handles.items())
    for s in fig_desc.get("swatches", []):
        items.append((s["label"], Patch(facecolor=s["color"], edgecolor="#777777", linewidth=0.6, label=s["label"])))
    if items:
        ncol = legend_columns([label for label, _ in items], fig.get_size_inches()[0])
        fig.legend([h for _, h in items], [label for label, _ in items], loc="upper center",
                   bbox_to_anchor=(0.5, 0.0), ncol=ncol, handlelength=3.2, columnspacing=1.6)
    stem = os.path.splitext(os.path.basename(path))[0]
    out = out_dir or base
    written = []
    for ext, meta in ((".svg", {"Date": None}), (".png", {})):
        target = os.path.join(out, stem + ext)
        tmp = target + ".partial"
        try:
            fig.savefig(tmp, format=ext[1:], bbox_inches="tight", pad_inches=0.08, metadata=meta,
                        facecolor="white")
            os.replace(tmp, target)
        except OSError as e:
            if os.path.exists(tmp):
                os.remove(tmp)
            plt.close(fig)
            raise FigureError("%s: cannot write %s: %s" % (path, target, e))
        written.append(target)
    plt.close(fig)
    return written


def main(argv):
    ap = argparse.ArgumentParser(prog="plot.py", description="Draw onyx figure descriptions (bench/studies/figure.hpp) as SVG "
                                 "and PNG.", epilog="Each FIG.json is drawn as FIG.svg and FIG.png, beside it or in "
                                 "--out-dir. Exit status 1 if a file could not be drawn.")
    ap.add_argument("figures", nargs="+", metavar="FIG.json", help="figure descriptions")
    ap.add_argument("--out-dir", metavar="DIR", help="write the SVG and PNG files here (created if missing)")
    args = ap.parse_args(argv)
    if args.out_dir:
        try:
            os.makedirs(args.out_dir, exist_ok=True)
        except OSError as e:
            sys.stderr.write("plot.py: cannot create --out-dir %s: %s\n" % (args.out_dir, e))
            return 1
    import_matplotlib()
    style()
    failed = 0
    for path in args.figures:
        try:
            written = draw(load(path), path, args.out_dir)
            print("plot.py: %s -> %s" % (path, " ".join(written)))
        except FigureError as e:
            sys.stderr.write("plot.py: error: %s\n" % e)
            failed += 1
    if failed:
        sys.stderr.write("plot.py: %d of %d figures not drawn\n" % (failed, len(args.figures)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
