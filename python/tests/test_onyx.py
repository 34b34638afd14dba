"""The onyx Python module against the command line: the same frame gives the same colour hash
and --stats; buffers read from Python are the pictures and values --dump-buffers writes; draws
from NumPy arrays land where they should; a bad call raises onyx.Error naming the call.

Run by ctest (python_module) with PYTHONPATH at the built module and ONYX at the onyx program:
    PYTHONPATH=build/python ONYX=build/bin/onyx python3 -m pytest python/tests
"""

import json
import os
import subprocess

import numpy as np
import pytest

import onyx

ONYX = os.environ.get("ONYX", "onyx")


def cli(*args):
    return subprocess.run([ONYX, *args], check=True, capture_output=True, text=True)


def cli_stats(tmp_path, *args):
    stats = tmp_path / "stats.json"
    cli("render", *args, "--stats", str(stats))
    return json.loads(stats.read_text())


def test_render_is_onyx_renders_frame(tmp_path):
    want = cli_stats(tmp_path, "mirrors", "--width", "64", "--height", "48", "--set", "reflection.depth=3",
                     "--hw", "depth_buffers=2")
    got = onyx.render("mirrors", width=64, height=48, settings={"reflection.depth": 3}, hw={"depth_buffers": 2})
    s = got["stats"]
    assert s["color_hash"] == want["color_hash"]
    for key in ("passes", "units", "hardware", "scene", "specular", "shadows", "illumination",
                "hardware_requirements", "hardware_pinned"):
        assert s[key] == want[key], key
    assert len(s["pass_list"]) == len(want["pass_list"])
    image = got["image"]
    assert image.shape == (48, 64, 4) and image.dtype == np.uint8


def test_render_size_follows_the_cameras_aspect_as_onyx_renders(tmp_path):
    # mirrors' camera is 4:3: the size not given is the camera's, as --width or --height alone gives it.
    want = cli_stats(tmp_path, "mirrors", "--width", "64")
    assert (want["hardware"]["width"], want["hardware"]["height"]) == (64, 48)
    for kw in ({"width": 64}, {"height": 48}):
        got = onyx.render("mirrors", **kw)
        assert got["image"].shape == (48, 64, 4), kw
        assert got["stats"]["color_hash"] == want["color_hash"], kw
    # No size: 512 wide, as onyx render's default (two-cameras is 16:9).
    wide = os.path.join(os.path.dirname(__file__), "..", "..", "scenes", "data", "plain", "two-cameras.gltf")
    assert onyx.render(wide, settings={"aa.samples": 1})["image"].shape == (288, 512, 4)
    # Both given in another shape: kept, with onyx render's note as a warning.
    with pytest.warns(UserWarning, match="aspectRatio 1.333; the image's 40x40 is used"):
        assert onyx.render("mirrors", width=40, height=40)["image"].shape == (40, 40, 4)
    with pytest.raises(onyx.Error, match="width 0 is outside"):
        onyx.render("mirrors", width=0)


def test_render_reports_the_exposure_it_used(tmp_path):
    want = cli_stats(tmp_path, "shadows", "--width", "48")
    got = onyx.render("shadows", width=48)["stats"]["illumination"]
    assert got["exposure_auto"] is True and got["exposure"] == want["illumination"]["exposure"]
    assert got["exposure_meter"] == want["illumination"]["exposure_meter"]
    assert got["exposure"] != 1.0  # metered, not the fixed default
    fixed = onyx.render("shadows", width=48, settings={"lighting.exposure": 0.5})["stats"]["illumination"]
    assert fixed["exposure_auto"] is False and fixed["exposure"] == 0.5
    # The metered value, given back as a fixed one, draws the same frame.
    again = onyx.render("shadows", width=48, settings={"lighting.exposure": repr(got["exposure"])})["stats"]
    assert again["color_hash"] == want["color_hash"]


def test_render_image_is_the_png_onyx_writes(tmp_path):
    png = tmp_path / "frame.png"
    cli("render", "glass-stack", "--width", "40", "--height", "30", "--out", str(png))
    got = onyx.render("glass-stack", width=40, height=30)["image"]
    on_disk = onyx.read_image(str(png))  # RGB, v / 255
    assert on_disk.shape == (30, 40, 3)
    assert np.array_equal(np.rint(on_disk * 255).astype(np.uint8), got[:, :, :3])


def test_buffers_read_from_python_are_dump_buffers(tmp_path):
    trace = tmp_path / "frame.trace"
    dump = tmp_path / "dump"
    cli("render", "shadows", "--width", "48", "--height", "36", "--set", "aa.samples=2", "--trace", str(trace),
        "--dump-buffers", str(dump))
    ctx = onyx.replay(str(trace))
    assert ctx.has_accum_buffer() and ctx.has_stencil_buffer()
    for name, picture in (("color0.png", ctx.picture("color")), ("depth0.png", ctx.picture("depth", 0)),
                          ("stencil.png", ctx.picture("stencil")), ("accum.png", ctx.picture("accum"))):
        on_disk = np.rint(onyx.read_image(str(dump / name)) * 255).astype(np.uint8)
        assert np.array_equal(on_disk, picture), name
    # The accumulation buffer's values, as accum.exr keeps them (RGBA floats).
    assert np.array_equal(onyx.read_image(str(dump / "accum.exr")), ctx.read_accum())
    # The colour buffer as values: the PNG's bytes.
    color = ctx.read_color(0)
    assert np.array_equal(color[:, :, :3], np.rint(onyx.read_image(str(dump / "color0.png")) * 255).astype(np.uint8))


def test_draws_from_numpy_arrays_and_the_z_and_stencil_units():
    ctx = onyx.Context(width=32, height=24, depth_buffers=2, stencil_bits=8, tile_size=16, threads=1)
    ctx.matrix_mode(onyx.MatrixMode.projection)
    ctx.load_identity()
    ctx.ortho(0, 32, 0, 24, -1, 1)
    ctx.matrix_mode(onyx.MatrixMode.modelview)
    ctx.load_identity()
    ctx.clear_color([0, 0, 0, 1])
    ctx.clear(onyx.CLEAR_COLOR | onyx.CLEAR_DEPTH | onyx.CLEAR_STENCIL)
    ctx.stencil_enable(True)
    ctx.stencil_func(onyx.CompareFunc.ALWAYS, 0, 0xFF)
    ctx.stencil_op(onyx.StencilOp.KEEP, onyx.StencilOp.INCR, onyx.StencilOp.INCR)
    quad = np.array([[0, 0, 0], [16, 0, 0], [16, 12, 0], [0, 12, 0]], dtype=np.float32)
    red = np.tile(np.array([[1, 0, 0, 1]], dtype=np.float32), (4, 1))
    ctx.begin_pass(onyx.PassKind.opaque, "a red quad")
    ctx.draw_triangles(quad, colors=red, indices=np.array([0, 1, 2, 0, 2, 3]))
    ctx.draw_triangles(quad + np.array([8, 6, 0], dtype=np.float32), colors=red, indices=[0, 1, 2, 0, 2, 3])
    ctx.end_pass()
    color = ctx.read_color(0)  # rows top to bottom: row 23 is window row 0
    assert tuple(color[23, 0]) == (255, 0, 0, 255)
    assert tuple(color[0, 31]) == (0, 0, 0, 255)
    stencil = ctx.read_stencil()
    assert stencil[23 - 8, 10] == 2  # inside both quads
    assert stencil[23, 0] == 1 and stencil[0, 31] == 0
    assert ctx.read_pixel(10, 8)["stencil"] == 2
    depth = ctx.read_depth(0)
    assert depth.shape == (24, 32) and depth[0, 31] == 1.0
    stats = ctx.stats()
    assert stats["passes"]["opaque"] == 1
    assert [p.label for p in stats["pass_list"] if p.kind == onyx.PassKind.opaque] == ["a red quad"]
    assert ctx.color_hash() == ctx.color_hash(0)


def test_fragment_capture_trace_and_draw_pixels():
    ctx = onyx.Context(width=16, height=16, tile_size=8, threads=1)
    ctx.matrix_mode(onyx.MatrixMode.projection)
    ctx.ortho(0, 16, 0, 16, -1, 1)
    ctx.matrix_mode(onyx.MatrixMode.modelview)
    ctx.start_trace()
    ctx.begin_fragment_capture()
    ctx.color([0, 1, 0, 1])
    ctx.draw_triangles(np.array([[0, 0, 0], [4, 0, 0], [4, 4, 0], [0, 4, 0]], dtype=np.float32), indices=[0, 1, 2, 0, 2, 3])
    frags = ctx.end_fragment_capture()
    text = ctx.stop_trace()
    assert len(frags) == 16 and {(f["x"], f["y"]) for f in frags} == {(x, y) for x in range(4) for y in range(4)}
    assert "draw_triangles" in text and "begin_fragment_capture" in text
    with pytest.raises(onyx.Error, match="stop_trace"):
        ctx.stop_trace()
    # draw_pixels writes an image (rows top to bottom) that read_color gives back.
    img = np.zeros((16, 16, 4), dtype=np.uint8)
    img[0, 0] = (10, 20, 30, 255)  # the top left
    ctx.draw_pixels(img)
    assert tuple(ctx.read_color(0)[0, 0]) == (10, 20, 30, 255)


def test_errors_are_onyx_errors_naming_the_call():
    ctx = onyx.Context(width=16, height=16, depth_buffers=2, stencil_bits=0)
    with pytest.raises(onyx.Error, match="depth_function"):
        ctx.depth_function(7, onyx.CompareFunc.LESS)
    with pytest.raises(onyx.Error, match="read_stencil"):
        ctx.read_stencil()
    with pytest.raises(onyx.Error, match="positions must be N x 3"):
        ctx.draw_triangles(np.zeros((3, 2), dtype=np.float32))
    with pytest.raises(onyx.Error, match="reflection.depth"):
        onyx.render("mirrors", width=16, height=16, settings={"reflection.depth": 99})
    with pytest.raises(onyx.Error, match="depth_buffers"):
        onyx.Context(width=16, height=16, depth_buffers=9)
    with pytest.raises(onyx.Error, match="unknown scene 'nowhere'"):
        onyx.load_scene("nowhere")
    assert isinstance(onyx.Error("x"), RuntimeError)


def test_sweep_rows_are_the_renders_of_their_settings():
    rows = onyx.sweep("mirrors", grid={"reflection.depth": [0, 2]}, width=32)  # 32 x 24: the camera's 4:3
    assert [r["reflection.depth"] for r in rows] == ["0", "2"]
    for r in rows:
        want = onyx.render("mirrors", width=32, height=24, settings={"reflection.depth": r["reflection.depth"]})
        assert r["color_hash"] == want["stats"]["color_hash"]
        assert r["passes"] == want["stats"]["passes"]["total"]
    assert rows[1]["specular_images"] > rows[0]["specular_images"] == 0


def test_the_walkthrough_peels_and_plots(tmp_path):
    import sys

    script = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python", "peel_layers.py")
    out = tmp_path / "peel.png"
    r = subprocess.run([sys.executable, script, "glass-stack", "--size", "64", "--out", str(out)],
                       check=True, capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    assert out.stat().st_size > 0
    assert "layers, fragments per iteration" in r.stdout
    # A scene without blended meshes has nothing to peel: a clear error, a non-zero exit.
    bad = subprocess.run([sys.executable, script, "shadows", "--size", "32", "--out", str(tmp_path / "x.png")],
                         capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    assert bad.returncode != 0 and "no blended" in bad.stderr
    assert not (tmp_path / "x.png").exists()
