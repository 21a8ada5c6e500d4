#!/usr/bin/env python3
"""Writes examples/normals-modes.json: one low-poly mesh (an octagonal prism with caps), shown
faceted, smooth, and with smoothing groups (sides soft, caps hard), side by side."""
import json, math, os

def prism(sides=8, r=1.0, h=1.6):
    pos, idx, groups = [], [], []
    for k in range(sides):
        a = 2 * math.pi * k / sides
        pos += [r * math.cos(a), r * math.sin(a), -h / 2, r * math.cos(a), r * math.sin(a), h / 2]
    for k in range(sides):  # sides, CCW from outside: smoothing group 1
        b0, t0, b1, t1 = 2 * k, 2 * k + 1, 2 * ((k + 1) % sides), 2 * ((k + 1) % sides) + 1
        idx += [b0, b1, t1, b0, t1, t0]
        groups += [1, 1]
    top, bottom = len(pos) // 3, len(pos) // 3 + 1
    pos += [0, 0, h / 2, 0, 0, -h / 2]
    for k in range(sides):  # caps: groups 2 and 4, sharing no bit with the sides
        t0, t1 = 2 * k + 1, 2 * ((k + 1) % sides) + 1
        b0, b1 = 2 * k, 2 * ((k + 1) % sides)
        idx += [top, t0, t1, bottom, b1, b0]
        groups += [2, 4]
    return pos, idx, groups

pos, idx, groups = prism()
mesh = {"positions": [round(v, 6) for v in pos], "indices": idx}
material = {"diffuse": [0.8, 0.35, 0.3], "specular": [0.7, 0.7, 0.7], "shininess": 30}
def obj(name, x, normals):
    return {"name": name, "mesh": mesh, "normals": normals, "material": material,
            "transform": {"translate": [x, 0, 0], "rotate": [-60, 1, 0, 0]}}
scene = {
    "camera": {"position": [0, 0, 9], "fov_y": 30},
    "image": {"width": 900, "height": 320, "background": [0.05, 0.05, 0.08, 1]},
    "shading": "phong",
    "lights": [{"type": "point", "position": [2, 4, 6]}],
    "objects": [obj("faceted", -2.6, {"mode": "faceted"}),
                obj("smooth", 0, {"mode": "smooth"}),
                obj("smoothing groups", 2.6, {"mode": "smooth", "smoothing_groups": groups})],
}
out = os.path.join(os.path.dirname(__file__), "..", "examples", "normals-modes.json")
with open(out, "w") as f:
    json.dump(scene, f, separators=(",", ":"))
    f.write("\n")
