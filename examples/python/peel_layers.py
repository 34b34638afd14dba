#!/usr/bin/env python3
"""Peel a scene's transparency layer by layer and plot the fragments each layer takes.

The front-to-back method with the TZ buffer (section 3.3, transparency.method=ftb-tz) finds one
layer per iteration; transparency.max_iterations=k stops it after k, so the frames for k = 1, 2, ...
show the composite growing layer by layer, and --stats' transparency.drawn_per_iteration counts
the fragments each iteration's depth pass kept. The figure: those images in a row and the
fragments per layer as bars.

    PYTHONPATH=build/python MPLBACKEND=Agg examples/python/peel_layers.py [SCENE] [--out FILE.png]
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import onyx  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene", nargs="?", default="glass-stack", help="a bundled scene or a .gltf file")
    ap.add_argument("--size", type=int, default=160, help="image width (height 3/4 of it)")
    ap.add_argument("--out", default="peel_layers.png", help="the figure (PNG)")
    args = ap.parse_args()
    w, h = args.size, args.size * 3 // 4

    full = onyx.render(args.scene, width=w, height=h, settings={"transparency.method": "ftb-tz"})
    t = full["stats"].get("transparency")
    if not t:
        raise SystemExit(f"peel_layers: {args.scene} has no blended (alphaMode BLEND) meshes to peel")
    layers = t["layers"]
    frames = [onyx.render(args.scene, width=w, height=h,
                          settings={"transparency.method": "ftb-tz", "transparency.max_iterations": k})
              for k in range(1, layers + 1)]

    fig, axes = plt.subplots(2, max(layers, 1), figsize=(2.4 * max(layers, 2), 4.6), squeeze=False)
    for k, f in enumerate(frames):
        ax = axes[0][k]
        ax.imshow(f["image"][:, :, :3])
        ax.set_title(f"{k + 1} layer{'s' if k else ''}")
        ax.axis("off")
    bars = fig.add_subplot(2, 1, 2)
    for ax in axes[1]:
        ax.remove()
    drawn = t["drawn_per_iteration"]
    bars.bar(range(1, len(drawn) + 1), drawn, color="#4a7bb7")
    bars.set_xlabel("iteration (layer)")
    bars.set_ylabel("fragments kept")
    bars.set_title(f"{args.scene}: {layers} layers, {t['iterations']} iterations ({t['method']})")
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"peel_layers: {layers} layers, fragments per iteration {drawn}; wrote {args.out}")


if __name__ == "__main__":
    main()
