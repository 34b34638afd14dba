#!/usr/bin/env python3
"""Generates a deterministic corpus of glTF mutants for tests/gltf_mutants_test.sh.

usage: generate.py OUT_DIR COUNT SEED SCENE.gltf...

The seeds are the given scenes (valid glTF) and three written here: a lit, textured triangle
with cameras and all three light types as .gltf with data: URIs, the same with an external
.bin and .png (in OUT_DIR/res), and the same as .glb. Each mutant is one seed with one mutation
(sometimes two) at a random place: a value of another type, a negative or dangling index, a
number out of its range, a deleted member, an unknown enum, an array of the wrong length, a
duplicated index, deep nesting (70 or 20,000 levels), a huge count, another asset version, an
extension required or undeclared, a projective, singular, sheared or non-unit transform, a URI
naming a missing file, a directory, a device or another scheme, a shifted byte offset, JSON
cut short, a broken GLB header or chunk. Before them, the cases issue 17 lists, on the lit seed.
Written: OUT_DIR/seed-*.gltf|glb (the seeds), OUT_DIR/issue-*.gltf (the listed cases),
OUT_DIR/mNNN-*.gltf|glb (the mutants) and OUT_DIR/manifest.tsv (file, seed, mutation).
"""
import base64
import copy
import json
import os
import random
import struct
import sys
import zlib

INDEX_KEYS = {"bufferView", "buffer", "mesh", "camera", "material", "indices", "index", "source", "sampler",
              "skin", "node", "light", "scene", "input", "output", "inverseBindMatrices", "skeleton"}
INDEX_LISTS = {"nodes", "children", "joints"}


def png(w, h):
    raw = b"".join(b"\x00" + b"".join(bytes([255 * ((x + y) % 2), 128, 64, 255]) for x in range(w)) for y in range(h))

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def lit_triangle():
    """A lit, textured triangle: (document, buffer bytes, image bytes); buffer 0 and image 0 have
    no uri yet."""
    pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    nrm = struct.pack("<9f", 0, 0, 1, 0, 0, 1, 0, 0, 1)
    uv = struct.pack("<6f", 0, 0, 1, 0, 0, 1)
    col = struct.pack("<12f", 1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1)
    idx = struct.pack("<3H", 0, 1, 2) + b"\0\0"
    data = pos + nrm + uv + col + idx
    views, off = [], 0
    for part, target in ((pos, 34962), (nrm, 34962), (uv, 34962), (col, 34962), (idx, 34963)):
        views.append({"buffer": 0, "byteOffset": off, "byteLength": len(part) - (2 if part is idx else 0),
                      "target": target})
        off += len(part)
    doc = {
        "asset": {"version": "2.0", "generator": "onyx tests/gltf-mutants"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_ior", "KHR_materials_transmission"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1, 0.9, 0.8], "intensity": 20, "range": 50},
            {"type": "spot", "intensity": 30, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}},
            {"type": "directional", "intensity": 2}]}},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3, 4, 5]}],
        "nodes": [
            {"mesh": 0, "name": "triangle", "rotation": [0, 0, 0.38268343, 0.92387953], "scale": [2, 2, 2]},
            {"translation": [0.5, 0.5, 4], "camera": 0},
            {"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 6, 1], "camera": 1},
            {"translation": [0, 1, 3], "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"translation": [1, 1, 3], "extensions": {"KHR_lights_punctual": {"light": 1}}},
            {"rotation": [-0.70710677, 0, 0, 0.70710677], "extensions": {"KHR_lights_punctual": {"light": 2}},
             "children": [6]},
            {"translation": [0, 0, 1], "mesh": 0},
        ],
        "cameras": [
            {"type": "perspective", "perspective": {"yfov": 0.8, "aspectRatio": 1.0, "znear": 0.1, "zfar": 100}},
            {"type": "orthographic", "orthographic": {"xmag": 2, "ymag": 2, "znear": 0.1, "zfar": 20}}],
        "meshes": [{"name": "tri", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2,
                                                                  "COLOR_0": 3},
                                                   "indices": 4, "material": 0, "mode": 4}]}],
        "materials": [{"name": "glass", "pbrMetallicRoughness": {
            "baseColorFactor": [0.8, 0.8, 0.9, 0.5], "baseColorTexture": {"index": 0, "texCoord": 0},
            "metallicFactor": 0.1, "roughnessFactor": 0.4}, "emissiveFactor": [0.1, 0, 0], "alphaMode": "BLEND",
            "doubleSided": True, "extensions": {"KHR_materials_ior": {"ior": 1.5},
                                                 "KHR_materials_transmission": {"transmissionFactor": 0.5}}}],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9729, "wrapS": 10497, "wrapT": 33071}],
        "images": [{"name": "checker"}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC4"},
            {"bufferView": 4, "componentType": 5123, "count": 3, "type": "SCALAR"}],
        "bufferViews": views,
        "buffers": [{"byteLength": len(data)}],
    }
    return doc, data, png(4, 4)


def data_uri(mime, b):
    return "data:%s;base64,%s" % (mime, base64.b64encode(b).decode())


def pack_glb(doc, bin_):
    j = json.dumps(doc, separators=(",", ":")).encode()
    j += b" " * (-len(j) % 4)
    bin_ += b"\0" * (-len(bin_) % 4)
    body = struct.pack("<I4s", len(j), b"JSON") + j + struct.pack("<I4s", len(bin_), b"BIN\0") + bin_
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def synthetic_seeds(out):
    """name -> (doc, glb bin or None)."""
    seeds = {}
    doc, data, image = lit_triangle()
    d = copy.deepcopy(doc)
    d["buffers"][0]["uri"] = data_uri("application/octet-stream", data)
    d["images"][0]["uri"] = data_uri("image/png", image)
    seeds["lit"] = (d, None)
    os.makedirs(os.path.join(out, "res"), exist_ok=True)
    with open(os.path.join(out, "res", "tri.bin"), "wb") as f:
        f.write(data)
    with open(os.path.join(out, "res", "tex.png"), "wb") as f:
        f.write(image)
    d = copy.deepcopy(doc)
    d["buffers"][0]["uri"] = "res/tri.bin"
    d["images"][0]["uri"] = "res/tex.png"
    seeds["external"] = (d, None)
    d = copy.deepcopy(doc)
    pad = b"\0" * (-len(data) % 4)
    d["bufferViews"].append({"buffer": 0, "byteOffset": len(data) + len(pad), "byteLength": len(image)})
    d["images"][0]["bufferView"] = len(d["bufferViews"]) - 1
    d["images"][0]["mimeType"] = "image/png"
    blob = data + pad + image
    d["buffers"][0]["byteLength"] = len(blob)
    seeds["glb"] = (d, blob)
    return seeds


# ---- the document as paths ----

def walk(v, path=()):
    yield path, v
    if isinstance(v, dict):
        for k, x in v.items():
            yield from walk(x, path + (k,))
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from walk(x, path + (i,))


def get(doc, path):
    for p in path:
        doc = doc[p]
    return doc


def put(doc, path, value):
    get(doc, path[:-1])[path[-1]] = value


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def is_index(path, v):
    if not isinstance(v, int) or isinstance(v, bool) or not path:
        return False
    last = path[-1]
    if isinstance(last, str):
        return last in INDEX_KEYS or (len(path) >= 2 and path[-2] == "attributes")
    return len(path) >= 2 and path[-2] in INDEX_LISTS and len(path) >= 3  # scenes[i].nodes[k], children[k]


def pick(rng, doc, test):
    cands = [(p, v) for p, v in walk(doc) if p and test(p, v)]
    return rng.choice(cands) if cands else (None, None)


def jp(path):
    s = ""
    for p in path:
        s += "[%d]" % p if isinstance(p, int) else ("." if s else "") + str(p)
    return s or "(root)"


# ---- mutations: each changes doc (or returns bytes for text-level ones) and says what it did ----

OTHER_TYPES = ["bright", -1, 0, 1.5, True, None, [], {}, [1, 2, 3], "0"]


def m_type_swap(rng, doc):
    path, v = pick(rng, doc, lambda p, v: not (isinstance(v, str) and v.startswith("data:")))
    others = [o for o in OTHER_TYPES if type(o) is not type(v)]
    new = copy.deepcopy(rng.choice(others))
    put(doc, path, new)
    return "%s: %s -> %s" % (jp(path), type(v).__name__, json.dumps(new))


def m_negative_index(rng, doc):
    path, v = pick(rng, doc, is_index)
    if path is None:
        return None
    new = rng.choice([-1, -2, -2147483648])
    put(doc, path, new)
    return "%s: %d -> %d" % (jp(path), v, new)


def m_dangling_index(rng, doc):
    path, v = pick(rng, doc, is_index)
    if path is None:
        return None
    new = rng.choice([v + 1, v + 7, 1000, 2147483648, 2 ** 53])
    put(doc, path, new)
    return "%s: %d -> %d" % (jp(path), v, new)


OUT_OF_RANGE = [-1, -0.5, -0.001, 0, 1.0001, 1.5, 2, 4, 3.2, 7, 255, 65536, 1e39, -1e39, 1e-45, 0.1]


def m_number(rng, doc):
    path, v = pick(rng, doc, lambda p, v: is_number(v))
    new = rng.choice(OUT_OF_RANGE)
    if isinstance(v, int) and isinstance(new, float) and new == int(new) and abs(new) < 1e15:
        new = int(new)
    put(doc, path, new)
    return "%s: %s -> %s" % (jp(path), json.dumps(v), json.dumps(new))


def m_delete(rng, doc):
    path, v = pick(rng, doc, lambda p, v: isinstance(p[-1], str))
    del get(doc, path[:-1])[path[-1]]
    return "%s deleted" % jp(path)


ENUMS = {"type": ["VEC5", "vec3", "MAT5", "spot ", "perspectiv", "cubemap"], "mode": [7, -1, 100],
         "componentType": [5124, 5127, 0, 5130], "alphaMode": ["OPAQUE ", "ADD"], "target": [34961, 1],
         "magFilter": [9730, 0], "minFilter": [9988], "wrapS": [1, 33072], "wrapT": [10496],
         "mimeType": ["image/webp", "image/ktx2", "text/plain"], "interpolation": ["CUBIC"]}


def m_enum(rng, doc):
    path, v = pick(rng, doc, lambda p, v: isinstance(p[-1], str) and p[-1] in ENUMS and not isinstance(v, dict))
    if path is None:
        return None
    new = rng.choice(ENUMS[path[-1]])
    put(doc, path, new)
    return "%s: %s -> %s" % (jp(path), json.dumps(v), json.dumps(new))


def m_array_length(rng, doc):
    path, v = pick(rng, doc, lambda p, v: isinstance(v, list) and v and all(is_number(x) for x in v))
    if path is None:
        return None
    new = v[:-1] if rng.random() < 0.5 else v + [0.5]
    put(doc, path, new)
    return "%s: %d -> %d numbers" % (jp(path), len(v), len(new))


def m_duplicate(rng, doc):
    path, v = pick(rng, doc, lambda p, v: isinstance(v, list) and v and all(is_index(p + (i,), x)
                                                                            for i, x in enumerate(v)))
    if path is None:
        return None
    v.append(v[0])
    return "%s: %d listed twice" % (jp(path), v[0])


def m_deep(rng, doc):
    depth = 20000 if rng.random() < 0.3 else rng.choice([65, 70, 200])
    token = "@@DEEP@@"
    if rng.random() < 0.5:  # in extras, which tinygltf copies by recursion
        path, v = pick(rng, doc, lambda p, v: isinstance(v, dict) and p[-1] not in ("extensions", "extras"))
        v["extras"] = token
        return ("%s.extras: %d nested arrays" % (jp(path), depth), ("[" * depth + "]" * depth, token))
    path, v = pick(rng, doc, lambda p, v: not (isinstance(v, str) and v.startswith("data:")))
    put(doc, path, token)
    return ("%s wrapped in %d arrays" % (jp(path), depth), ("[" * depth + json.dumps(v) + "]" * depth, token))


def m_huge_count(rng, doc):
    keys = ("count", "byteLength")
    path, v = pick(rng, doc, lambda p, v: isinstance(p[-1], str) and p[-1] in keys and isinstance(v, int))
    if path is None:
        return None
    new = rng.choice([49999999, 2 ** 31, 2 ** 32 + 3, 2 ** 53, 10 ** 12])
    put(doc, path, new)
    return "%s: %d -> %d" % (jp(path), v, new)


def m_version(rng, doc):
    a = doc["asset"]
    key = rng.choice(["version", "version", "minVersion"])
    new = rng.choice(["7.0", "1.0", "2", "two", "2.0.1", "3.0", "2.1"])
    old = a.get(key)
    a[key] = new
    return "asset.%s: %s -> %s" % (key, json.dumps(old), json.dumps(new))


UNIMPLEMENTED = ["KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_mesh_quantization",
                 "KHR_texture_basisu", "KHR_materials_volume", "KHR_texture_transform"]


def m_extension(rng, doc):
    choice = rng.randrange(4)
    name = rng.choice(UNIMPLEMENTED)
    if choice == 0:  # required and used
        doc.setdefault("extensionsUsed", []).append(name)
        doc.setdefault("extensionsRequired", []).append(name)
        return "extensionsRequired += %s (and extensionsUsed)" % name
    if choice == 1:  # required, not used
        doc.setdefault("extensionsRequired", []).append(name)
        return "extensionsRequired += %s (not in extensionsUsed)" % name
    if choice == 2:  # an extension object nobody declared
        path, v = pick(rng, doc, lambda p, v: isinstance(v, dict) and p[-1] != "extensions" and p[-1] != "extras")
        v.setdefault("extensions", {})["EXT_undeclared"] = {}
        return "%s.extensions.EXT_undeclared added" % jp(path)
    used = doc.get("extensionsUsed", [])  # an implemented one required: legal
    if not used:
        return None
    doc["extensionsRequired"] = [used[0]]
    return "extensionsRequired = [%s] (used, implemented)" % used[0]


MATRICES = {
    "projective": [1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1],
    "w=2": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2],
    "singular": [1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1],
    "zero": [0] * 16,
    "sheared": [1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1],
    "mirror (legal)": [-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 2, 3, 1],
}


def m_transform(rng, doc):
    nodes = doc.get("nodes")
    if not nodes:
        return None
    i = rng.randrange(len(nodes))
    n = nodes[i]
    kind = rng.randrange(5)
    if kind == 0:
        name = rng.choice(sorted(MATRICES))
        for k in ("translation", "rotation", "scale"):
            n.pop(k, None)
        n["matrix"] = MATRICES[name]
        return "nodes[%d].matrix = %s" % (i, name)
    if kind == 1:
        n["matrix"] = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
        n["translation"] = [1, 2, 3]
        return "nodes[%d]: matrix and translation" % i
    if kind == 2:
        n.pop("matrix", None)
        n["scale"] = rng.choice([[0, 0, 0], [1, 0, 1], [1e-40, 1, 1], [1e39, 1, 1]])
        return "nodes[%d].scale = %s" % (i, n["scale"])
    if kind == 3:
        n.pop("matrix", None)
        n["rotation"] = rng.choice([[0, 0, 0, 0], [0, 0, 0, 0.5], [0.5, 0.5, 0.5, 0.6], [0, 0, 0, -1]])
        return "nodes[%d].rotation = %s" % (i, n["rotation"])
    n.pop("matrix", None)
    n["translation"] = rng.choice([[1e39, 0, 0], [0, 0, 1e38], [0, -1e20, 0]])
    return "nodes[%d].translation = %s" % (i, n["translation"])


URIS = ["missing.bin", "./", "res", "/dev/zero", "/dev/null", "file:///does/not/exist.png",
        "http://example.com/x.bin", "%zz.png", "res/../res/tex.png", "res/tri.bin", "res/tex.png",
        "data:application/octet-stream;base64,AAAA", "data:image/png;base64,iVBORw0KGgo=", "data:text/plain,abc"]


def m_uri(rng, doc, out):
    path, v = pick(rng, doc, lambda p, v: p[-1] == "uri")
    if path is None:
        return None
    choices = URIS + ["file://" + os.path.abspath(os.path.join(out, "res", "tex.png")),
                      os.path.abspath(os.path.join(out, "res", "tri.bin"))]
    new = rng.choice(choices)
    put(doc, path, new)
    return "%s -> %s" % (jp(path), new)


def m_offset(rng, doc):
    path, v = pick(rng, doc, lambda p, v: isinstance(p[-1], str) and p[-1] in ("byteOffset", "byteStride"))
    if path is None:
        path, v = pick(rng, doc, lambda p, v: len(p) == 2 and p[0] in ("accessors", "bufferViews"))
        if path is None:
            return None
        v["byteOffset"] = rng.choice([2, 4, 12])
        return "%s.byteOffset added: %d" % (jp(path), v["byteOffset"])
    new = v + rng.choice([1, 2, 4, 12, -4])
    put(doc, path, new)
    return "%s: %d -> %d" % (jp(path), v, new)


def m_truncate(rng, text):
    cut = rng.randrange(1, len(text))
    return text[:cut], "JSON cut at byte %d of %d" % (cut, len(text))


def m_glb_container(rng, blob):
    b = bytearray(blob)
    kind = rng.randrange(6)
    if kind == 0:
        struct.pack_into("<I", b, 8, len(b) + 100)
        return bytes(b), "GLB header length + 100"
    if kind == 1:
        struct.pack_into("<I", b, 4, 1)
        return bytes(b), "GLB version 1"
    jl = struct.unpack_from("<I", b, 12)[0]
    if kind == 2:
        struct.pack_into("<I", b, 12, jl + 1000)
        return bytes(b), "JSON chunk length + 1000"
    if kind == 3:
        struct.pack_into("<I", b, 20 + jl, 2 ** 31)
        return bytes(b), "BIN chunk length 2^31"
    if kind == 4:
        return bytes(b[: len(b) - 7]), "GLB cut short by 7 bytes"
    b[16:20] = b"BIN\0"
    return bytes(b), "first chunk typed BIN"


def main():
    out, count, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    os.makedirs(out, exist_ok=True)
    seeds = {}
    for p in sys.argv[4:]:
        with open(p) as f:
            seeds[os.path.splitext(os.path.basename(p))[0]] = (json.load(f), None)
    seeds.update(synthetic_seeds(out))
    manifest = []

    def write(name, doc, glb_bin, text=None, blob=None):
        path = os.path.join(out, name)
        if glb_bin is not None:
            if blob is None:
                blob = pack_glb(doc, glb_bin)
            with open(path, "wb") as f:
                f.write(blob)
        else:
            if text is None:
                text = json.dumps(doc, separators=(",", ":"))
            with open(path, "w") as f:
                f.write(text)
        return path

    for name, (doc, glb_bin) in sorted(seeds.items()):
        fname = "seed-%s.%s" % (name, "glb" if glb_bin is not None else "gltf")
        write(fname, doc, glb_bin)
        manifest.append((fname, name, "none (a seed)"))

    # The cases issue 17 lists, on the lit seed, before the random ones.
    def issue(name, edit, text_edit=None):
        doc = copy.deepcopy(seeds["lit"][0])
        what = edit(doc)
        text = json.dumps(doc, separators=(",", ":"))
        if text_edit:
            text = text_edit(text)
        fname = "issue-%s.gltf" % name
        write(fname, doc, None, text)
        manifest.append((fname, "lit", what))

    def put_(path, value, what):
        return lambda d: (put(d, path, value), what)[1]

    issue("deep-extras", put_(("nodes", 0, "extras"), "@@DEEP@@", "nodes[0].extras: 20,000 nested arrays"),
          lambda t: t.replace('"@@DEEP@@"', "[" * 20000 + "]" * 20000))
    issue("draco", lambda d: (d["extensionsUsed"].append("KHR_draco_mesh_compression"),
                              d.setdefault("extensionsRequired", []).append("KHR_draco_mesh_compression"),
                              "extensionsRequired Draco")[2])
    issue("version-7", put_(("asset", "version"), "7.0", "asset.version 7.0"))
    issue("negative-buffer-view", put_(("accessors", 0, "bufferView"), -1, "accessors[0].bufferView -1"))
    issue("negative-byte-offset", put_(("accessors", 1, "byteOffset"), -12, "accessors[1].byteOffset -12"))
    issue("position-string", put_(("meshes", 0, "primitives", 0, "attributes", "POSITION"), "0", "POSITION \"0\""))
    issue("intensity-bright", put_(("extensions", "KHR_lights_punctual", "lights", 0, "intensity"), "bright",
                                   "light intensity \"bright\""))
    issue("negative-colour", put_(("extensions", "KHR_lights_punctual", "lights", 0, "color"), [-1, 0.5, 0.5],
                                  "light colour [-1, 0.5, 0.5]"))
    issue("aspect-ratio-0", put_(("cameras", 0, "perspective", "aspectRatio"), 0, "aspectRatio 0"))
    issue("projective", put_(("nodes", 2, "matrix"), MATRICES["projective"], "a projective node matrix"))
    issue("singular-camera", put_(("nodes", 1, "scale"), [0, 0, 0], "the camera node's scale 0"))
    issue("factor", put_(("materials", 0, "pbrMetallicRoughness", "metallicFactor"), 1.5, "metallicFactor 1.5"))
    issue("primitives-object", lambda d: (put(d, ("meshes", 0, "primitives"), d["meshes"][0]["primitives"][0]),
                                          "meshes[0].primitives an object")[1])

    rng = random.Random(seed)
    kinds = [("type", 14, m_type_swap), ("negative-index", 10, m_negative_index),
             ("dangling-index", 8, m_dangling_index), ("number", 15, m_number), ("delete", 12, m_delete),
             ("enum", 6, m_enum), ("array-length", 5, m_array_length), ("duplicate", 3, m_duplicate),
             ("deep", 3, m_deep), ("huge-count", 5, m_huge_count), ("version", 2, m_version),
             ("extension", 4, m_extension), ("transform", 7, m_transform), ("uri", 5, None),
             ("offset", 4, m_offset), ("truncate", 2, None), ("glb", 2, None)]
    weights = [w for _, w, _ in kinds]
    names = sorted(seeds)
    i = 0
    while i < count:
        sname = rng.choice(names)
        base, glb_bin = seeds[sname]
        doc = copy.deepcopy(base)
        kind, _, fn = rng.choices(kinds, weights)[0]
        text = blob = None
        if kind == "truncate":
            text, what = m_truncate(rng, json.dumps(doc, separators=(",", ":")))
            if glb_bin is not None:
                continue
        elif kind == "glb":
            if glb_bin is None:
                continue
            blob, what = m_glb_container(rng, pack_glb(doc, glb_bin))
        elif kind == "uri":
            what = m_uri(rng, doc, out)
        else:
            what = fn(rng, doc)
        if what is None:
            continue
        if isinstance(what, tuple):  # deep nesting: spliced into the text
            what, (deep, token) = what
            text = json.dumps(doc, separators=(",", ":")).replace(json.dumps(token), deep, 1)
            if glb_bin is not None:
                j = text.encode() + b" " * (-len(text.encode()) % 4)
                bin_ = glb_bin + b"\0" * (-len(glb_bin) % 4)
                body = struct.pack("<I4s", len(j), b"JSON") + j + struct.pack("<I4s", len(bin_), b"BIN\0") + bin_
                blob = struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body
        if kind not in ("truncate", "glb", "deep") and rng.random() < 0.15:  # now and then a second one
            second = rng.choice([m_number, m_delete, m_type_swap, m_negative_index])(rng, doc)
            if second:
                what += "; " + second
        fname = "m%03d-%s-%s.%s" % (i, sname, kind, "glb" if glb_bin is not None else "gltf")
        write(fname, doc, glb_bin, text, blob)
        manifest.append((fname, sname, what.replace("\t", " ")))
        i += 1

    with open(os.path.join(out, "manifest.tsv"), "w") as f:
        for row in manifest:
            f.write("\t".join(row) + "\n")


if __name__ == "__main__":
    main()
