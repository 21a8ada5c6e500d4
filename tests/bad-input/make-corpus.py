#!/usr/bin/env python3
"""Writes the bad-input corpus: one file per malformed request body, and cases.json, which says
for each where it goes, with what Content-Type, and the answer it must get (status, error code,
JSON Pointer). Run it again after editing; the files are committed, so tests do not need Python."""
import base64
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
cases = []


def case(name, body, status, code, path=None, endpoint="/v1/render",
         content_type="application/json"):
    if isinstance(body, (dict, list)):
        body = json.dumps(body)
    if isinstance(body, str):
        body = body.encode("utf-8")
    file = f"{len(cases) + 1:03d}-{name}.body"
    with open(os.path.join(HERE, file), "wb") as f:
        f.write(body)
    c = {"name": name, "file": file, "endpoint": endpoint, "content_type": content_type}
    if status is not None:  # None: any 4xx (e.g. 413 or 422 are both right for a bogus claim)
        c["status"] = status
    if code is not None:
        c["code"] = code
    if path is not None:
        c["path"] = path
    cases.append(c)


def scene(**kw):
    s = {"objects": []}
    s.update(kw)
    return s


TRI = {"mesh": {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0]}}

# Not JSON at all, or broken JSON: 400.
case("truncated-json", '{"objects": [{"mesh": {"positions": [0,0,', 400, "malformed_json")
case("empty-body", "", 400, "malformed_json")
case("not-json", "hello, renderer", 400, "malformed_json")
case("invalid-utf8", b'{"objects": [], "x": "\xff\xfe"}', 400, "malformed_json")
case("deep-array-nesting-100000", "[" * 100000 + "]" * 100000, 400, "malformed_json")
case("deep-object-nesting", '{"a":' * 5000 + "1" + "}" * 5000, 400, "malformed_json")
case("nan-literal", '{"objects":[],"lighting":{"ambient":[NaN,0,0]}}', 400, "malformed_json")
case("trailing-garbage", '{"objects":[]} trailing', 400, "malformed_json")
case("single-quotes", "{'objects':[]}", 400, "malformed_json")
# Well-formed but invalid: 422 at the field.
case("top-level-array", "[]", 422, "invalid_scene", "")
case("number-1e400", '{"objects":[],"camera":{"fov_y":1e400}}', 422, "invalid_scene",
     "/camera/fov_y")
case("objects-missing", {"lights": []}, 422, "invalid_scene", "/objects")
case("objects-not-array", {"objects": {}}, 422, "invalid_scene", "/objects")
case("unknown-top-level-key", scene(colour=[1, 0, 0]), 422, "invalid_scene", "/colour")
case("camera-wrong-type", scene(camera=5), 422, "invalid_scene", "/camera")
case("camera-position-two-numbers", scene(camera={"position": [0, 0]}), 422, "invalid_scene",
     "/camera/position")
case("camera-fov-zero", scene(camera={"fov_y": 0}), 422, "invalid_scene", "/camera/fov_y")
case("camera-near-negative", scene(camera={"near": -1}), 422, "invalid_scene", "/camera/near")
case("camera-string-in-vector", scene(camera={"target": [0, "1", 0]}), 422, "invalid_scene",
     "/camera/target/1")
case("image-width-zero", scene(image={"width": 0}), 422, "invalid_scene", "/image/width")
case("image-height-negative", scene(image={"height": -5}), 422, "invalid_scene", "/image/height")
case("image-width-1e9", scene(image={"width": 1000000000}), 413, "too_large", "/image/width")
case("image-samples-zero", scene(image={"samples": 0}), 422, "invalid_scene", "/image/samples")
# Over the configured limit of samples (64 by default): a limit, hence 413.
case("image-samples-65", scene(image={"samples": 65}), 413, "too_large", "/image/samples")
case("image-region-outside", scene(image={"width": 64, "height": 64, "region": [0, 0, 65, 10]}),
     422, "invalid_scene", "/image/region")
case("image-width-fraction", scene(image={"width": 64.5}), 422, "invalid_scene", "/image/width")
case("output-format-gif", scene(output={"format": "gif"}), 422, "invalid_scene", "/output/format")
case("output-bit-depth-12", scene(output={"bit_depth": 12}), 422, "invalid_scene",
     "/output/bit_depth")
case("output-jpeg-16-bit", scene(output={"format": "jpeg", "bit_depth": 16}), 422, "invalid_scene",
     "/output/bit_depth")
case("lighting-model-unknown", scene(lighting={"model": "pbr"}), 422, "invalid_scene",
     "/lighting/model")
case("lighting-ambient-string", scene(lighting={"ambient": "grey"}), 422, "invalid_scene",
     "/lighting/ambient")
case("lighting-local-viewer-string", scene(lighting={"local_viewer": "yes"}), 422,
     "invalid_scene", "/lighting/local_viewer")
case("shading-unknown", scene(shading="toon"), 422, "invalid_scene", "/shading")
case("lights-not-array", scene(lights={"position": [0, 0, 1, 0]}), 422, "invalid_scene", "/lights")
case("light-spot-cutoff-95", scene(lights=[{"spot_cutoff": 95}]), 422, "invalid_scene",
     "/lights/0/spot_cutoff")
case("light-spot-exponent-200", scene(lights=[{}, {"spot_exponent": 200}]), 422, "invalid_scene",
     "/lights/1/spot_exponent")
case("light-attenuation-negative", scene(lights=[{"attenuation": {"constant": -1}}]), 422,
     "invalid_scene", "/lights/0/attenuation/constant")
case("light-type-unknown", scene(lights=[{"type": "area"}]), 422, "invalid_scene",
     "/lights/0/type")
case("light-position-nan-string", scene(lights=[{"position": [0, 0, "NaN", 1]}]), 422,
     "invalid_scene", "/lights/0/position/2")
case("lights-over-limit", scene(lights=[{}] * 65), 413, "too_large", "/lights")
case("material-shininess-129", scene(materials={"shiny": {"shininess": 129}}), 422,
     "invalid_scene", "/materials/shiny/shininess")
case("material-unknown-name", scene(objects=[dict(TRI, material="gold")]), 422, "invalid_scene",
     "/objects/0/material")
case("mesh-positions-not-triples", scene(objects=[{"mesh": {"positions": [0, 0, 0, 1]}}]), 422,
     "invalid_scene", "/objects/0/mesh/positions")
case("mesh-index-out-of-range",
     scene(objects=[{"mesh": {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "indices": [0, 1, 3]}}]),
     422, "invalid_scene", "/objects/0/mesh/indices/2")
case("mesh-index-negative",
     scene(objects=[{"mesh": {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "indices": [0, -1, 2]}}]),
     422, "invalid_scene", "/objects/0/mesh/indices/1")
case("mesh-normals-count-mismatch",
     scene(objects=[{"mesh": {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "normals": [0, 0, 1]}}]),
     422, "invalid_scene", "/objects/0/mesh/normals")
case("mesh-bad-base64", scene(objects=[{"mesh": {"positions_b64": "!!!!not base64"}}]), 422,
     "invalid_scene", "/objects/0/mesh/positions_b64")
case("mesh-base64-not-floats",
     scene(objects=[{"mesh": {"positions_b64": base64.b64encode(b"12345").decode()}}]), 422,
     "invalid_scene", "/objects/0/mesh/positions_b64")
case("mesh-base64-index-out-of-range",
     scene(objects=[{"mesh": {"positions_b64": base64.b64encode(struct.pack("<9f", *[0.0] * 9)).decode(),
                              "indices_b64": base64.b64encode(struct.pack("<3I", 0, 1, 1 << 31)).decode()}}]),
     422, "invalid_scene", "/objects/0/mesh/indices_b64")
case("transform-15-numbers", scene(objects=[dict(TRI, transform=[1] * 15)]), 422, "invalid_scene",
     "/objects/0/transform")
case("transform-unknown-part", scene(objects=[dict(TRI, transform={"shear": [1, 0, 0]})]), 422,
     "invalid_scene", "/objects/0/transform/shear")
case("object-two-geometries",
     scene(objects=[dict(TRI, primitive={"type": "sphere"})]), 422, "invalid_scene", "/objects/0")
case("primitive-type-unknown", scene(objects=[{"primitive": {"type": "teapot"}}]), 422,
     "invalid_scene", "/objects/0/primitive/type")
case("sphere-segments-1e9", scene(objects=[{"primitive": {"type": "sphere", "segments": 1000000000}}]),
     413, "too_large", "/objects/0/primitive")  # the triangle count, made of several fields
case("function-syntax-error", scene(objects=[{"primitive": {"type": "function", "z": "sin(x"}}]), 422,
     "invalid_scene", "/objects/0/primitive/z")
case("function-resolution-huge",
     scene(objects=[{"primitive": {"type": "function", "resolution": [1000000000, 1000000000]}}]),
     413, "too_large", "/objects/0/primitive")
case("file-format-unknown", scene(objects=[{"file": {"format": "fbx", "data": "x"}}]), 422,
     "invalid_scene", "/objects/0/file/format")
case("file-garbage-stl", scene(objects=[{"file": {"format": "stl", "data": "garbage\x01\x02"}}]), 422,
     "invalid_scene")
case("smoothing-groups-wrong-count",
     scene(objects=[dict(TRI, normals={"mode": "smooth", "smoothing_groups": [1, 2]})]), 422,
     "invalid_scene", "/objects/0/normals/smoothing_groups")
case("cull-unknown", scene(objects=[dict(TRI, cull="sideways")]), 422, "invalid_scene",
     "/objects/0/cull")
case("vertex-output-unknown", scene(vertex_output={"encoding": "hex"}), 422, "invalid_scene",
     "/vertex_output/encoding", endpoint="/v1/vertex-colors")
case("vertex-colors-bad-light", scene(lights=[{"diffuse": [1, 1]}]), 422, "invalid_scene",
     "/lights/0/diffuse", endpoint="/v1/vertex-colors")
case("file-garbage-obj-inline", scene(objects=[{"file": {"format": "obj", "data": "hello world\n"}}]),
     422, "invalid_scene", "/objects/0/file/data")
case("file-truncated-glb", scene(objects=[{"file": {"format": "glb", "data": base64.b64encode(b"glTF\x02\x00\x00\x00\xff\xff").decode()}}]),
     422, "invalid_scene", "/objects/0/file/data")
case("file-ply-claims-2e31-vertices",
     scene(objects=[{"file": {"format": "ply", "data": base64.b64encode(
         b"ply\nformat binary_little_endian 1.0\nelement vertex 2147483648\nproperty float x\n"
         b"property float y\nproperty float z\nend_header\n" + b"\0" * 24).decode()}}]),
     None, None, "/objects/0/file/data")
# Transport: wrong content type, broken multipart.
case("content-type-text-plain", scene(), 415, "unsupported_media_type", content_type="text/plain")
case("content-type-form-urlencoded", "objects=[]", 415, "unsupported_media_type",
     content_type="application/x-www-form-urlencoded")
case("multipart-broken", "--XYZ\r\nthis is not a part header\r\n\r\n", 400, "malformed_multipart",
     content_type="multipart/form-data; boundary=XYZ")
case("multipart-no-boundary", "--XYZ\r\n\r\n", 400, "malformed_multipart",
     content_type="multipart/form-data")
case("multipart-without-scene-part",
     "--XYZ\r\nContent-Disposition: form-data; name=\"mesh\"; filename=\"m.obj\"\r\n\r\nv 0 0 0\r\n--XYZ--\r\n",
     400, "malformed_multipart", content_type="multipart/form-data; boundary=XYZ")
case("multipart-scene-not-json",
     "--XYZ\r\nContent-Disposition: form-data; name=\"scene\"\r\n\r\n{not json\r\n--XYZ--\r\n",
     400, "malformed_json", content_type="multipart/form-data; boundary=XYZ")

case("multipart-garbage-obj-part",
     "--XYZ\r\nContent-Disposition: form-data; name=\"scene\"\r\n\r\n"
     '{"objects":[{"file":{"format":"obj","part":"mesh"}}]}'
     "\r\n--XYZ\r\nContent-Disposition: form-data; name=\"mesh\"; filename=\"m.obj\"\r\n\r\n"
     "\x00\x01 this is no OBJ\r\n--XYZ--\r\n",
     422, "invalid_scene", "/objects/0/file/part", content_type="multipart/form-data; boundary=XYZ")
case("multipart-missing-part",
     "--XYZ\r\nContent-Disposition: form-data; name=\"scene\"\r\n\r\n"
     '{"objects":[{"file":{"format":"stl","part":"nowhere"}}]}'
     "\r\n--XYZ--\r\n",
     422, "invalid_scene", "/objects/0/file/part", content_type="multipart/form-data; boundary=XYZ")

# The per-vertex answer's vertex_output.fields (appended here, so that the files above keep
# their numbers).
case("vertex-output-fields-unknown", scene(objects=[TRI], vertex_output={"fields": ["colors", "colours"]}),
     422, "invalid_scene", "/vertex_output/fields/1", endpoint="/v1/vertex-colors")
case("vertex-output-fields-twice",
     scene(objects=[TRI], vertex_output={"encoding": "base64-unorm8", "fields": ["colors", "colors"]}),
     422, "invalid_scene", "/vertex_output/fields/1", endpoint="/v1/vertex-colors")
case("vertex-output-fields-not-array", scene(objects=[TRI], vertex_output={"fields": "colors"}),
     422, "invalid_scene", "/vertex_output/fields", endpoint="/v1/vertex-colors")

# Generated at test time (a file of this size would bloat the repository): a body over the
# server's --max-body-bytes, which the test sets to 1 MiB.
cases.append({"name": "body-over-limit", "generate": {"byte": " ", "count": (1 << 20) + 1},
              "endpoint": "/v1/render", "content_type": "application/json", "status": 413,
              "code": "too_large"})

with open(os.path.join(HERE, "cases.json"), "w") as f:
    json.dump({"max_body_bytes": 1 << 20, "cases": cases}, f, indent=1)
print(len(cases), "cases")
