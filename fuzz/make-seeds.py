#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpora (fuzz/corpus/<target>/) and the JSON dictionaries
(fuzz/dict/{scene_json,request,multipart}.dict, from api/openapi.json; the model format
dictionaries are written by hand). Deterministic: run it again after changing the schema or the
examples, and commit what changes. The seeds are small valid inputs of every kind (examples/
shrunk to 32x32 under the targets' limits, every primitive, light, shading mode, output format,
inline mesh encoding and model file format), the malformed requests of tests/bad-input/, and
small generated model files, ASCII and binary.

  python3 fuzz/make-seeds.py
"""

import base64
import hashlib
import json
import math
import os
import shutil
import struct
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FUZZ = os.path.join(ROOT, "fuzz")
CORPUS = os.path.join(FUZZ, "corpus")

MAX_SIZE = 32  # images are shrunk to at most this, under the targets' 64x64
MAX_SEGMENTS = 24  # primitives' tessellation, under the targets' 10k triangles


def b64(data):
    return base64.b64encode(data).decode()


def dump(scene):
    return json.dumps(scene, separators=(",", ":")).encode()


# --- model files ------------------------------------------------------------------------------

CUBE_OBJ = b"""# cube with two smoothing groups
v -1 -1 -1
v  1 -1 -1
v  1  1 -1
v -1  1 -1
v -1 -1  1
v  1 -1  1
v  1  1  1
v -1  1  1
s 1
f 2 3 7 6
f 4 1 5 8
f 3 4 8 7
f 1 2 6 5
s 2
f 5 6 7 8
f 1 4 3 2
"""

TWO_MATERIAL_OBJ = b"""mtllib two.mtl
v 0 0 0
v 1 0 0
v 0 1 0
v 1 1 0
o first
usemtl red
f 1 2 3
o second
g part
usemtl blue
f 2 4 3
"""

TWO_MATERIAL_MTL = b"""newmtl red
Ka 0.1 0 0
Kd 0.9 0.1 0.1
Ks 0.5 0.5 0.5
Ke 0 0 0.2
Ns 250
d 0.5
newmtl blue
Ka 0 0 0.1
Kd 0.1 0.1 0.9
Ks 0 0 0
Ns 10
Tr 0.25
illum 2
map_Kd blue.png
"""

FULL_OBJ = b"""# positions with w and colours, texture coordinates, normals, every face form
mtllib a.mtl
o thing
g one two
v 0 0 0 1
v 1 0 0 1 0 0
v 1 1 0 1 0.5 0.25 0.125
v 0 1 0
v 0.5 0.5 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1 0
vn 0 0 1
vn 0 0 -1
vn 0.577 0.577 0.577
vp 0.5 0.5
s off
usemtl a
f 1/1/1 2/2/1 3/3/1 4/4/1
s 3
f 1//2 2//2 5//3
f -5/-4 -4/-3 -1/-1
f 2 3 5
l 1 2
p 3
s 0
f 3 4 5 1 2
"""

CONCAVE_OBJ = b"""v 0 0 0
v 4 0 0
v 4 4 0
v 2 1 0
v 0 4 0
f 1 2 3 4 5
"""

A_MTL = b"""newmtl a
Ka 0.2 0.2 0.2
Kd 0.8 0.7 0.6
Ks 1 1 1
Ns 96
d 1
"""


def ply_ascii():
    return b"""ply
format ascii 1.0
comment a quad
element vertex 4
property float x
property float y
property float z
property float nx
property float ny
property float nz
property uchar red
property uchar green
property uchar blue
element face 1
property list uchar int vertex_indices
end_header
0 0 0 0 0 1 255 0 0
1 0 0 0 0 1 0 255 0
1 1 0 0 0 1 0 0 255
0 1 0 0 0 1 51 102 204
4 0 1 2 3
"""


def ply_binary(big, alpha=False, index_type="int", count_type="uchar", extra=False):
    e = ">" if big else "<"
    header = "ply\nformat %s 1.0\n" % ("binary_big_endian" if big else "binary_little_endian")
    header += "obj_info made by make-seeds.py\n" if extra else ""
    header += "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    header += "property float nx\nproperty float ny\nproperty float nz\n"
    header += "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    if alpha:
        header += "property uchar alpha\n"
    if extra:
        header += "property double confidence\nproperty short flags\n"
    header += "element face 2\nproperty list %s %s vertex_indices\n" % (count_type, index_type)
    if extra:
        header += "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
    header += "end_header\n"
    out = header.encode()
    points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    colours = [(255, 0, 0), (0, 255, 0), (0, 0, 255), (51, 102, 204)]
    for p, c in zip(points, colours):
        out += struct.pack(e + "3f", *p) + struct.pack(e + "3f", 0, 0, 1) + bytes(c)
        if alpha:
            out += bytes([200])
        if extra:
            out += struct.pack(e + "dh", 0.5, 7)
    fmt = {"char": "b", "uchar": "B", "short": "h", "ushort": "H", "int": "i", "uint": "I"}
    for face in ((0, 1, 2), (0, 2, 3)):
        out += struct.pack(e + fmt[count_type], len(face))
        out += struct.pack(e + str(len(face)) + fmt[index_type], *face)
    if extra:
        out += struct.pack(e + "ii", 0, 1)
    return out


def ply_ascii_variants():
    return [
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
        b"property double z\nelement face 1\nproperty list uint8 uint32 vertex_index\n"
        b"end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        b"ply\nformat ascii 1.0\nelement vertex 5\nproperty float32 x\nproperty float32 y\n"
        b"property float32 z\nproperty float32 red\nproperty float32 green\nproperty float32 blue\n"
        b"property float32 alpha\nelement face 2\nproperty list uchar ushort vertex_indices\n"
        b"element material 0\nproperty uchar ambient_red\nend_header\n"
        b"0 0 0 1 0 0 1\n2 0 0 0 1 0 1\n2 2 0 0 0 1 0.5\n0 2 0 1 1 1 1\n1 3 0 0 0 0 1\n"
        b"3 0 1 2\n4 0 2 4 3\n",
    ]


def stl_ascii():
    return b"""solid two
facet normal 0 0 1
  outer loop
    vertex 0 0 0
    vertex 1 0 0
    vertex 0 1 0
  endloop
endfacet
facet normal 0 0 1
  outer loop
    vertex 1 0 0
    vertex 1 1 0
    vertex 0 1 0
  endloop
endfacet
endsolid two
"""


def stl_binary(header=b"binary stl from make-seeds.py", attribute=0):
    triangles = [((0, 0, 1), (0, 0, 0), (1, 0, 0), (0, 1, 0)),
                 ((0, 0, 1), (1, 0, 0), (1, 1, 0), (0, 1, 0)),
                 ((0, -1, 0), (0, 0, 0), (0, 0, 1), (1, 0, 0))]
    out = header.ljust(80, b"\0")[:80] + struct.pack("<I", len(triangles))
    for t in triangles:
        for v in t:
            out += struct.pack("<3f", *v)
        out += struct.pack("<H", attribute)
    return out


def gltf_buffer():
    b = b""
    for x in (0, 0, 0, 1, 0, 0, 0, 1, 0):
        b += struct.pack("<f", x)
    for _ in range(3):
        b += struct.pack("<3f", 0, 0, 1)
    b += struct.pack("<3H", 0, 1, 2) + struct.pack("<H", 0)
    return b  # 80 bytes


def gltf_json(uri, lights=True, interleaved=False):
    """The triangle of tests/model_files_test.cpp: a node tree, a material, a spot light."""
    h = math.sqrt(0.5)
    buffer = {"byteLength": 80}
    if uri:
        buffer["uri"] = uri
    j = {
        "asset": {"version": "2.0", "generator": "make-seeds.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [
            {"name": "root", "translation": [1, 0, 0], "rotation": [0, h, 0, h],
             "children": [1, 2]},
            {"name": "tri", "translation": [0, 1, 0], "scale": [2, 2, 2], "mesh": 0},
            {"name": "lamp", "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 2, 1]},
        ],
        "meshes": [{"name": "triangle", "primitives": [
            {"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0,
             "mode": 4}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1.0, 0.75]},
                       "emissiveFactor": [0.1, 0.2, 0.3], "doubleSided": True}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 0, "byteOffset": 36, "componentType": 5126, "count": 3,
             "type": "VEC3"},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
        ],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 72},
                        {"buffer": 0, "byteOffset": 72, "byteLength": 6,
                         "target": 34963}],
        "buffers": [buffer],
    }
    if interleaved:
        j["bufferViews"][0]["byteStride"] = 12
    if lights:
        j["extensionsUsed"] = ["KHR_lights_punctual"]
        j["extensions"] = {"KHR_lights_punctual": {"lights": [
            {"type": "spot", "color": [1.0, 0.5, 0.25], "intensity": 3.0, "range": 10.0,
             "spot": {"innerConeAngle": 0.25, "outerConeAngle": 0.5}},
            {"type": "point", "color": [1, 1, 1], "intensity": 1},
            {"type": "directional", "name": "sun"}]}}
        j["nodes"][2]["extensions"] = {"KHR_lights_punctual": {"light": 0}}
    return j


def gltf_unindexed():
    """Two primitives without indices (a triangle list and a strip), no scene: roots found."""
    b = b""
    for x in (0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0):
        b += struct.pack("<f", x)
    for c in (1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1, 1, 1, 1, 1):
        b += struct.pack("<f", c)
    j = {
        "asset": {"version": "2.0"},
        "nodes": [{"mesh": 0, "children": [1]}, {"mesh": 0, "scale": [1, 1, -1]}],
        "meshes": [{"primitives": [
            {"attributes": {"POSITION": 0, "COLOR_0": 1}},
            {"attributes": {"POSITION": 2}, "mode": 5}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC4"},
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
        ],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                        {"buffer": 0, "byteOffset": 48, "byteLength": 64}],
        "buffers": [{"byteLength": len(b),
                     "uri": "data:application/octet-stream;base64," + b64(b)}],
    }
    return j


def glb(j, bin_chunk):
    text = json.dumps(j, separators=(",", ":")).encode()
    while len(text) % 4:
        text += b" "
    while len(bin_chunk) % 4:
        bin_chunk += b"\0"
    out = b"glTF" + struct.pack("<II", 2, 12 + 8 + len(text) + 8 + len(bin_chunk))
    out += struct.pack("<II", len(text), 0x4E4F534A) + text
    out += struct.pack("<II", len(bin_chunk), 0x004E4942) + bin_chunk
    return out


def gltf_text():
    uri = "data:application/octet-stream;base64," + b64(gltf_buffer())
    return json.dumps(gltf_json(uri)).encode()


def glb_file(**kw):
    return glb(gltf_json("", **kw), gltf_buffer())


# --- scenes -----------------------------------------------------------------------------------

def shrink(scene):
    """A scene under the targets' limits: image at most 32x32, few samples, coarse primitives."""
    image = scene.setdefault("image", {})
    w, h = image.get("width", 256), image.get("height", 256)
    scale = max(w / MAX_SIZE, h / MAX_SIZE, 1)
    image["width"], image["height"] = max(1, int(w / scale)), max(1, int(h / scale))
    if "region" in image:
        del image["region"]
    if image.get("samples", 1) > 4:
        image["samples"] = 4
    for o in scene.get("objects", []):
        p = o.get("primitive")
        if not p:
            continue
        for k in ("segments", "rings"):
            if k in p:
                p[k] = min(p[k], MAX_SEGMENTS)
        if "resolution" in p:
            r = p["resolution"]
            p["resolution"] = [min(x, MAX_SEGMENTS) for x in r] if isinstance(r, list) else \
                min(r, MAX_SEGMENTS)
        if p.get("type") in ("sphere", "torus", "cylinder", "cone"):
            p.setdefault("segments", 12)
        if p.get("type") in ("sphere", "torus"):
            p.setdefault("rings", 8)
        if p.get("type") == "function":
            p.setdefault("resolution", [16, 16])
    return scene


def base_scene(objects, **extra):
    s = {
        "camera": {"position": [2, 2, 4], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 45},
        "image": {"width": 16, "height": 16},
        "lights": [{"type": "point", "position": [2, 3, 4]}],
        "objects": objects,
    }
    s.update(extra)
    return s


def file_object(fmt, data, **extra):
    f = {"format": fmt, "data": data}
    f.update(extra.pop("file_extra", {}))
    o = {"file": f}
    o.update(extra)
    return o


TRIANGLE = {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0]}


def generated_scenes():
    s = {}
    primitives = [
        {"type": "sphere", "radius": 1, "segments": 12, "rings": 6},
        {"type": "torus", "major_radius": 1, "minor_radius": 0.3, "segments": 12, "rings": 6},
        {"type": "cylinder", "radius": 0.5, "height": 2, "segments": 10, "caps": True},
        {"type": "cone", "radius": 0.5, "height": 1, "segments": 10, "caps": False},
        {"type": "plane", "size": [2, 2], "resolution": [3, 2]},
        {"type": "box", "size": [1, 2, 3]},
        {"type": "function", "z": "sin(x)*cos(y)+x^2/4-abs(y)", "x": [-1, 1], "y": [-2, 2],
         "resolution": [8, 8]},
    ]
    for p in primitives:
        s["primitive-" + p["type"]] = base_scene([{"primitive": p}])
    s["lights-every-kind"] = base_scene(
        [{"primitive": {"type": "sphere", "segments": 8, "rings": 4}}],
        lights=[
            {},
            {"type": "point", "position": [1, 2, 3], "attenuation":
             {"constant": 1, "linear": 0.5, "quadratic": 0.25}, "space": "eye"},
            {"type": "directional", "direction": [0, -1, -1], "diffuse": [0.5, 0.5, 0.5],
             "specular": [1, 1, 1, 1], "ambient": [0.1, 0.1, 0.1]},
            {"type": "spot", "position": [0, 4, 0, 1], "spot_direction": [0, -1, 0],
             "spot_cutoff": 30, "spot_exponent": 2, "space": "world"},
            {"position": [1, 1, 1, 0], "spot_cutoff": 180},
        ],
        lighting={"model": "opengl", "ambient": [0.2, 0.2, 0.2, 1], "local_viewer": True,
                  "two_side": True, "separate_specular": True})
    for shading in ("flat", "gouraud", "phong"):
        for interpolation in ("perspective", "screen"):
            s["shading-%s-%s" % (shading, interpolation)] = base_scene(
                [{"primitive": {"type": "torus", "segments": 8, "rings": 6},
                  "flat_color": "provoking" if shading == "flat" else "average"}],
                shading=shading, interpolation=interpolation)
    for fmt, depth in (("png", 8), ("png", 16), ("jpeg", 8), ("tiff", 8), ("tiff", 16),
                       ("exr", 16), ("exr", 32), ("webp", 8)):
        s["output-%s-%d" % (fmt, depth)] = base_scene(
            [{"primitive": {"type": "box"}}], output={"format": fmt, "bit_depth": depth},
            image={"width": 8, "height": 6, "samples": 2, "background": [0.1, 0.2, 0.3, 0.5]})
    s["output-passes-exr"] = base_scene(
        [{"primitive": {"type": "box"}}, {"primitive": {"type": "sphere", "segments": 8, "rings": 4}}],
        output={"format": "exr", "bit_depth": 16,
                "passes": ["color", "depth", "distance", "normal", "object_id"]},
        image={"width": 8, "height": 6, "samples": 3})
    s["output-passes-png-normal"] = base_scene(
        [{"primitive": {"type": "box"}}], output={"format": "png", "passes": ["normal"]},
        image={"width": 8, "height": 6}, lighting={"two_side": True})
    s["output-webp-lossy-srgb"] = base_scene(
        [{"primitive": {"type": "box"}}],
        output={"format": "webp", "quality": 60, "color_space": "srgb"},
        image={"width": 8, "height": 6, "background": [0.1, 0.2, 0.3, 0.5]})
    s["vertex-output-srgb"] = base_scene(
        [{"primitive": {"type": "box"}}],
        vertex_output={"encoding": "base64-unorm8", "color_space": "srgb"})
    s["camera-orthographic"] = base_scene(
        [{"primitive": {"type": "cone", "segments": 8}}],
        camera={"projection": "orthographic", "position": [0, 0, 5], "target": [0, 0, 0],
                "up": [0, 1, 0], "near": 0.1, "far": 20},
        image={"width": 24, "height": 12, "region": [2, 2, 20, 10]})
    s["views"] = base_scene(
        [{"primitive": {"type": "torus", "segments": 8, "rings": 6}}],
        image={"width": 8, "height": 6},
        views=[{"camera": {"position": [3, 2, 4]}},
               {"camera": {"projection": "orthographic", "height": 3},
                "image": {"width": 6, "samples": 2}},
               {"camera": {"fit": {"azimuth": 30}}}])
    s["turntable-apng"] = base_scene(
        [{"primitive": {"type": "box"}}], image={"width": 8, "height": 8},
        camera={"fit": {"elevation": 20}},
        turntable={"frames": 3, "axis": [0, 1, 0], "elevation": 10, "azimuth": 5},
        output={"animated": True, "frame_delay_ms": 50, "loops": 2})
    s["camera-matrices"] = base_scene(
        [{"primitive": {"type": "plane"}}],
        camera={"view_matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -3, 1],
                "projection_matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1.02, -1, 0, 0, -0.2, 0]})
    s["mesh-json-every-array"] = base_scene([{
        "name": "tri",
        "mesh": {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0], "indices": [0, 1, 2, 1, 3, 2],
                 "normals": [0, 0, 1] * 4, "colors": [1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1]},
        "transform": {"translate": [0, 1, 0], "rotate": [30, 0, 0, 1], "scale": [1, 2, 1]},
        "color_material": "ambient_and_diffuse", "front_face": "cw", "cull": "back",
        "material": {"ambient": [0.2, 0, 0, 1], "diffuse": [0.8, 0.1, 0.1],
                     "specular": [1, 1, 1], "emission": [0, 0, 0, 1], "shininess": 64},
        "back_material": {"diffuse": [0, 0, 1]},
        "normals": {"mode": "given"}}])
    floats = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    s["mesh-base64"] = base_scene([{
        "mesh": {"positions_b64": b64(floats), "indices_b64": b64(struct.pack("<3I", 0, 1, 2)),
                 "normals_b64": b64(struct.pack("<9f", *([0, 0, 1] * 3))),
                 "colors_b64": b64(struct.pack("<12f", *([0.5] * 12)))},
        "normals": {"mode": "faceted"}}], vertex_output={"encoding": "base64-f32"})
    s["vertex-output-unorm8-fields"] = base_scene([
        {"mesh": dict(TRIANGLE), "normals": {"mode": "faceted"}},
        {"primitive": {"type": "box"}}],
        lighting={"two_side": True},
        vertex_output={"encoding": "base64-unorm8", "fields": ["source_vertex", "colors"]})
    s["vertex-output-glb"] = base_scene([
        {"mesh": dict(TRIANGLE), "front_face": "cw", "cull": "front"},
        {"primitive": {"type": "box"}, "transform": [1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}],
        lighting={"two_side": True}, vertex_output={"format": "glb"})
    s["normals-modes"] = base_scene([
        {"primitive": {"type": "sphere", "segments": 6, "rings": 4},
         "normals": {"mode": "analytic"}},
        {"primitive": {"type": "box"}, "normals": {"mode": "smooth", "weighting": "area",
                                                   "crease_angle": 40}},
        {"mesh": dict(TRIANGLE), "normals": {"mode": "smooth", "weighting": "angle",
                                             "smoothing_groups": [1]}},
        {"mesh": dict(TRIANGLE), "normals": {"mode": "auto", "weighting": "uniform"}}])
    s["materials-named"] = base_scene(
        [{"primitive": {"type": "box"}, "material": "red", "back_material": "blue"}],
        materials={"red": {"diffuse": [1, 0, 0]}, "blue": {"diffuse": [0, 0, 1, 0.5]}})
    s["cull-front-two-side"] = base_scene(
        [{"primitive": {"type": "cylinder", "segments": 8}, "cull": "front"},
         {"primitive": {"type": "plane"}, "cull": "none", "front_face": "ccw"}],
        lighting={"two_side": True})

    # Model files inline: text as it is, binary as base64.
    s["file-obj-smoothing-groups"] = base_scene([file_object("obj", CUBE_OBJ.decode())])
    s["file-obj-mtl"] = base_scene([file_object(
        "obj", TWO_MATERIAL_OBJ.decode(), file_extra={"mtl": TWO_MATERIAL_MTL.decode()})])
    s["file-obj-every-form"] = base_scene([file_object(
        "obj", FULL_OBJ.decode(), file_extra={"mtl": A_MTL.decode()},
        normals={"mode": "smooth", "smoothing_groups": [1, 2, 3, 4, 5, 6, 7, 8]})])
    s["file-obj-concave-base64"] = base_scene([file_object("obj", b64(CONCAVE_OBJ))])
    s["file-ply-ascii"] = base_scene([file_object("ply", ply_ascii().decode(),
                                                  normals={"mode": "given"})])
    s["file-ply-binary-le"] = base_scene([file_object("ply", b64(ply_binary(False, True)))])
    s["file-ply-binary-be"] = base_scene([file_object("ply", b64(ply_binary(True)),
                                                      normals={"mode": "faceted"})])
    s["file-stl-ascii"] = base_scene([file_object("stl", stl_ascii().decode())])
    s["file-stl-binary"] = base_scene([file_object("stl", b64(stl_binary()),
                                                   normals={"mode": "smooth"})])
    s["file-gltf"] = base_scene([file_object("gltf", gltf_text().decode())])
    s["file-glb"] = base_scene([file_object("glb", b64(glb_file()),
                                            transform={"scale": [1, 1, 1]})])
    s["file-gltf-unindexed"] = base_scene(
        [file_object("gltf", json.dumps(gltf_unindexed()))], shading="phong")
    s["files-together"] = base_scene([
        file_object("stl", stl_ascii().decode(), name="a"),
        file_object("obj", CUBE_OBJ.decode(), name="b", transform={"translate": [2, 0, 0]}),
        {"primitive": {"type": "sphere", "segments": 6, "rings": 4}}])
    return s


def example_scenes():
    out = {}
    for name in sorted(os.listdir(os.path.join(ROOT, "examples"))):
        if name.endswith(".json"):
            with open(os.path.join(ROOT, "examples", name)) as f:
                out["example-" + name[:-5]] = shrink(json.load(f))
    with open(os.path.join(ROOT, "tests", "openapi", "valid-scenes.json")) as f:
        for i, scene in enumerate(json.load(f)):
            out["openapi-valid-%d" % i] = shrink(scene)
    return out


def bad_inputs():
    """tests/bad-input/: (file name, bytes, is multipart)."""
    folder = os.path.join(ROOT, "tests", "bad-input")
    with open(os.path.join(folder, "cases.json")) as f:
        cases = json.load(f)["cases"]
    out = []
    for c in cases:
        if "file" not in c:
            continue  # generated by the test (a body over the limit)
        with open(os.path.join(folder, c["file"]), "rb") as f:
            data = f.read()
        if len(data) > 64 * 1024:
            continue  # the deep nesting and over-limit bodies: the corpus stays small
        multipart = "multipart" in c["content_type"]
        if not multipart:
            # The targets' limits (64x64) refuse the default image (640x480) first: what the
            # body is there to test comes after it, so it is given a small image.
            # Inserted as text, so that the rest of the body stays byte for byte.
            try:
                scene = json.loads(data)
            except (ValueError, RecursionError):
                scene = None
            if isinstance(scene, dict) and "image" not in scene:
                at = data.index(b"{") + 1
                image = b'"image":{"width":16,"height":16}' + (b"," if scene else b"")
                data = data[:at] + image + data[at:]
        out.append((c["file"][:-len(".body")], data, multipart))
    return out


# --- multipart --------------------------------------------------------------------------------

def multipart(parts, boundary="XYZ"):
    """parts: (name, filename or None, content type or None, bytes)."""
    out = b""
    for name, filename, ctype, data in parts:
        out += b"--" + boundary.encode() + b"\r\n"
        disposition = 'Content-Disposition: form-data; name="%s"' % name
        if filename:
            disposition += '; filename="%s"' % filename
        out += disposition.encode() + b"\r\n"
        if ctype:
            out += b"Content-Type: " + ctype.encode() + b"\r\n"
        out += b"\r\n" + data + b"\r\n"
    return out + b"--" + boundary.encode() + b"--\r\n"


def multipart_bodies():
    part_scene = lambda objects: dump(base_scene(objects))  # noqa: E731
    json_type = "application/json"
    octet = "application/octet-stream"
    scenes = example_scenes()
    return {
        # The example and the schema test's scene that name parts, with small files in them.
        "example-bunny": multipart([
            ("scene", "bunny.json", json_type, dump(scenes["example-bunny"])),
            ("bunny", "bunny.obj", None, CUBE_OBJ)]),
        "openapi-valid-2-every-format": multipart([
            ("scene", None, json_type, dump(scenes["openapi-valid-2"])),
            ("o", None, None, TWO_MATERIAL_OBJ), ("m", None, None, TWO_MATERIAL_MTL),
            ("bunny", None, None, stl_binary()), ("p", None, None, ply_ascii()),
            ("g", None, None, gltf_text()), ("b", None, None, glb_file())]),
        "obj-and-mtl-parts": multipart([
            ("scene", None, json_type, part_scene(
                [{"file": {"format": "obj", "part": "m.obj", "mtl_part": "m.mtl"}}])),
            ("m.obj", "m.obj", "text/plain", TWO_MATERIAL_OBJ),
            ("m.mtl", "m.mtl", None, TWO_MATERIAL_MTL)]),
        "stl-binary-part": multipart([
            ("scene", "scene.json", json_type, part_scene(
                [{"file": {"format": "stl", "part": "mesh"}}])),
            ("mesh", "m.stl", octet, stl_binary())], boundary="----WebKitFormBoundary7MA4YWxk"),
        "glb-part-named-twice": multipart([
            ("scene", None, None, part_scene(
                [{"file": {"format": "glb", "part": "g"}},
                 {"file": {"format": "glb", "part": "g"}, "transform": {"translate": [1, 0, 0]}}])),
            ("g", "m.glb", "model/gltf-binary", glb_file())], boundary="b"),
        "ply-part-and-unused-part": multipart([
            ("scene", None, json_type, part_scene(
                [{"file": {"format": "ply", "part": "p"}}])),
            ("p", "p.ply", None, ply_binary(False)),
            ("unused", None, "text/plain", b"nothing names this")]),
        "gltf-part-and-inline-obj": multipart([
            ("scene", None, json_type, part_scene(
                [{"file": {"format": "gltf", "part": "t.gltf"}},
                 {"file": {"format": "obj", "data": CONCAVE_OBJ.decode()}}])),
            ("t.gltf", "t.gltf", "model/gltf+json", gltf_text())], boundary="=_abc'()+_,-./:=?"),
        "scene-only": multipart([("scene", None, json_type, part_scene(
            [{"primitive": {"type": "box"}}]))], boundary="0123456789"),
        "fixed-boundary-after-preamble": b"a preamble line\r\n" + multipart([
            ("scene", None, json_type, part_scene([{"primitive": {"type": "plane"}}]))],
            boundary="lightcast-fuzz-boundary"),
    }


# --- dictionaries -----------------------------------------------------------------------------

def schema_words():
    with open(os.path.join(ROOT, "api", "openapi.json")) as f:
        doc = json.load(f)
    keys, values = set(), set()

    def walk(x):
        if isinstance(x, dict):
            if isinstance(x.get("properties"), dict):
                keys.update(x["properties"])
            for e in x.get("enum", []):
                if isinstance(e, str):
                    values.add(e)
            if isinstance(x.get("const"), str):
                values.add(x["const"])
            for v in x.values():
                walk(v)
        elif isinstance(x, list):
            for v in x:
                walk(v)

    walk(doc.get("components", {}))
    return sorted(keys), sorted(values)


def dict_line(token):
    escaped = ""
    for ch in token.encode():
        if ch == 0x22 or ch == 0x5C:
            escaped += "\\" + chr(ch)
        elif 0x20 <= ch < 0x7F:
            escaped += chr(ch)
        else:
            escaped += "\\x%02X" % ch
    return '"%s"' % escaped


def json_dictionary(title, extra=()):
    keys, values = schema_words()
    lines = ["# %s" % title,
             "# Written by fuzz/make-seeds.py from api/openapi.json: every key of the scene",
             "# schema, every enum value, JSON and muparser syntax.", ""]
    lines += [dict_line('"%s":' % k) for k in keys]
    lines += [dict_line('"%s"' % v) for v in values]
    lines += [dict_line(t) for t in (
        "{", "}", "[", "]", ",", ":", "\"", "true", "false", "null", "-", "0", "1", "0.5", "-1",
        "1e38", "1e-38", "3.4028235e38", "1e400", "-0", "4294967295", "2147483648", "65536",
        "16384", "[0,0,0]", "[1,1,1,1]", "[0,0,1]", "{}", "[]", "\\u0000", "\\ud800",
        "sin(", "cos(", "tan(", "sqrt(", "exp(", "log(", "ln(", "abs(", "min(", "max(",
        "sum(", "avg(", "sign(", "rint(", "_pi", "_e", "x", "y", "^", "?", "&&", "||", "/0",
        "AAAA", "AACAPwAAAAA=", "====", "data:application/octet-stream;base64,")]
    lines += [dict_line(t) for t in extra]
    return "\n".join(lines) + "\n"


# --- writing ----------------------------------------------------------------------------------

def write_corpus(target, files):
    folder = os.path.join(CORPUS, target)
    if os.path.isdir(folder):
        shutil.rmtree(folder)
    os.makedirs(folder)
    for name, data in sorted(files.items()):
        with open(os.path.join(folder, name), "wb") as f:
            f.write(data)


def main():
    scenes = dict(example_scenes())
    scenes.update(generated_scenes())
    bad = bad_inputs()

    json_seeds = {name + ".json": dump(scene) for name, scene in scenes.items()}
    json_seeds.update({"bad-" + name: data for name, data, mp in bad if not mp})
    write_corpus("scene_json", json_seeds)
    write_corpus("request", json_seeds)

    mp_seeds = {name + ".body": data for name, data in multipart_bodies().items()}
    mp_seeds.update({"bad-" + name + ".body": data for name, data, mp in bad if mp})
    write_corpus("multipart", mp_seeds)

    write_corpus("obj", {
        "cube-smoothing-groups.obj": CUBE_OBJ,
        "two-materials.obj": TWO_MATERIAL_OBJ + b"\n#MTL\n" + TWO_MATERIAL_MTL,
        "two-materials-no-mtl.obj": TWO_MATERIAL_OBJ,
        "every-form.obj": FULL_OBJ + b"\n#MTL\n" + A_MTL,
        "concave.obj": CONCAVE_OBJ,
        "crlf.obj": CUBE_OBJ.replace(b"\n", b"\r\n"),
        "empty-mtl.obj": b"usemtl x\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n#MTL\n",
    })
    write_corpus("ply", {
        "ascii-quad-normals-colours.ply": ply_ascii(),
        "ascii-doubles.ply": ply_ascii_variants()[0],
        "ascii-float-colours.ply": ply_ascii_variants()[1],
        "binary-le.ply": ply_binary(False),
        "binary-be.ply": ply_binary(True),
        "binary-le-alpha-ushort.ply": ply_binary(False, True, "ushort", "uchar"),
        "binary-be-extra-properties.ply": ply_binary(True, False, "uint", "ushort", True),
    })
    write_corpus("stl", {
        "ascii.stl": stl_ascii(),
        "ascii-crlf.stl": stl_ascii().replace(b"\n", b"\r\n"),
        "binary.stl": stl_binary(),
        "binary-header-says-solid.stl": stl_binary(b"solid but binary", 0x7FFF),
        "ascii-numbers.stl": b"solid n\nfacet normal -0 +0 1e0\nouter loop\nvertex 1.5e-3 -2E+2 "
                             b".5\nvertex 0 0 0\nvertex 1 1 1\nendloop\nendfacet\nendsolid\n",
    })
    gltf_plain = gltf_json("data:application/octet-stream;base64," + b64(gltf_buffer()),
                           lights=False)
    write_corpus("gltf", {
        "triangle-tree-light.gltf": gltf_text(),
        "triangle-no-lights.gltf": json.dumps(gltf_plain).encode(),
        "unindexed-no-scene.gltf": json.dumps(gltf_unindexed()).encode(),
        "strided.gltf": json.dumps(gltf_json(
            "data:application/octet-stream;base64," + b64(gltf_buffer()),
            interleaved=True)).encode(),
        "minimal.gltf": b'{"asset":{"version":"2.0"}}',
    })
    write_corpus("glb", {
        "triangle-tree-light.glb": glb_file(),
        "triangle-no-lights.glb": glb_file(lights=False),
        "json-only.glb": glb({"asset": {"version": "2.0"}}, b"")[:-8],
        "unindexed-embedded-uri.glb": glb(gltf_unindexed(), b""),
    })
    write_corpus("base64", {
        "empty": b"",
        "one-pad.b64": b64(b"ab").encode(),
        "two-pad.b64": b64(b"a").encode(),
        "floats.b64": b64(struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)).encode(),
        "long-avx2.b64": b64(bytes(range(256))).encode(),
        "bad-character.b64": b"AAAA" * 20 + b"A*AA" + b"AAAA" * 4,
        "misplaced-pad.b64": b"AA=A",
        "binary": hashlib.sha256(b"lightcast").digest() * 3,
    })

    os.makedirs(os.path.join(FUZZ, "dict"), exist_ok=True)
    for target, title in (("scene_json", "scene_json_fuzz: a request body (scene JSON)"),
                          ("request", "request_fuzz: a request body, rendered and lit")):
        with open(os.path.join(FUZZ, "dict", target + ".dict"), "w") as f:
            f.write(json_dictionary(title))
    with open(os.path.join(FUZZ, "dict", "multipart.dict"), "w") as f:
        f.write(json_dictionary(
            "multipart_fuzz: a multipart/form-data body whose parts are a scene and its files",
            ("\r\n", "\r\n\r\n", "--", "--XYZ", "--XYZ--", "Content-Disposition: form-data; ",
             'name="scene"', 'name="', 'filename="', "Content-Type: ", "application/json",
             "application/octet-stream", "Content-Transfer-Encoding: ", "; ", "\"\r\n")))
    total = 0
    for dirpath, _, names in os.walk(CORPUS):
        total += sum(os.path.getsize(os.path.join(dirpath, n)) for n in names)
    print("corpus: %d bytes" % total)
    return 0


if __name__ == "__main__":
    sys.exit(main())
