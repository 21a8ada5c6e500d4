#!/usr/bin/env python3
"""Relighting over HTTP: the render benchmark's scene (a 1,002,528-triangle sphere grid, 1920x1080,
8 point lights) sent inline, then uploaded once to the geometry store and rendered by reference
while only the lights, the shading mode or the camera change. Prints the median wall time of each
request kind (sent to answer received) and the Server-Timing of its last answer.

    build/release/server/lightcast-server --port 8080 &
    python3 bench/relight_http.py --url http://127.0.0.1:8080 --reps 5
"""
import argparse
import array
import base64
import http.client
import json
import math
import statistics
import time
import urllib.parse


def sphere_grid(n=708):
    pos, idx = array.array("f"), array.array("I")
    for i in range(n + 1):
        th = math.pi * i / n
        for j in range(n + 1):
            ph = 2 * math.pi * j / n
            pos.extend([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)])
    for i in range(n):
        for j in range(n):
            a = i * (n + 1) + j
            b = a + n + 1
            idx.extend([a, b, a + 1, a + 1, b, b + 1])
    return {"positions_b64": base64.b64encode(pos.tobytes()).decode(),
            "indices_b64": base64.b64encode(idx.tobytes()).decode()}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args()
    u = urllib.parse.urlparse(args.url)
    conn = http.client.HTTPConnection(u.hostname, u.port or 80, timeout=600)

    def post(path, body):
        data = json.dumps(body).encode()
        t = time.perf_counter()
        conn.request("POST", path, data, {"Content-Type": "application/json"})
        r = conn.getresponse()
        b = r.read()
        if r.status not in (200, 201):
            raise SystemExit(f"{path}: {r.status} {b[:300]!r}")
        return time.perf_counter() - t, b, r.getheader("Server-Timing", "")

    mesh = sphere_grid()
    lights = [{"type": "point", "position": [3 * math.cos(k), 3 * math.sin(k), 2],
               "diffuse": [0.3, 0.3, 0.3], "attenuation": {"linear": 0.1}} for k in range(8)]
    material = {"specular": [0.5, 0.5, 0.5], "shininess": 20}
    scene = {"camera": {"position": [0, -2.6, 0.5]}, "image": {"width": 1920, "height": 1080},
             "lights": lights, "lighting": {"local_viewer": True},
             "objects": [{"mesh": mesh, "material": material}]}

    def run(label, make, path="/v1/render"):
        times, timing = [], ""
        for k in range(args.reps):
            t, _, timing = post(path, make(k))
            times.append(t * 1000)
        print(f"{label:44s} median {statistics.median(times):7.1f} ms  "
              f"(min {min(times):.1f})  {timing}")
        return statistics.median(times)

    inline = run("inline render", lambda k: scene)
    t, b, _ = post("/v1/meshes", {"mesh": mesh})
    print(f"{'first upload to the store':44s}        {t * 1000:7.1f} ms")
    mesh_id = json.loads(b)["id"]
    ref = dict(scene, objects=[{"ref": mesh_id, "material": material}])

    def moved_light(k, **extra):
        s = json.loads(json.dumps(ref))
        s["lights"][0]["position"] = [k * 0.1, -3, 2]
        s.update(extra)
        return s

    post("/v1/render", ref)  # the one trace
    relight = run("relight (stored, only a light moved)", moved_light)
    run("phong relight", lambda k: moved_light(k, shading="phong"))

    def orbit(k):
        s = json.loads(json.dumps(ref))
        s["camera"]["position"] = [0.05 * (k + 1), -2.6, 0.5]
        return s
    run("orbit (stored, camera moved)", orbit)
    run("vertex-colors inline, base64-f32", lambda k: dict(scene, vertex_output={"encoding": "base64-f32"}),
        "/v1/vertex-colors")
    run("vertex-colors stored, colours only, unorm8",
        lambda k: moved_light(k, vertex_output={"encoding": "base64-unorm8", "fields": ["colors"]}),
        "/v1/vertex-colors")
    print(f"relight / inline render: {relight / inline:.2f}")


if __name__ == "__main__":
    main()
