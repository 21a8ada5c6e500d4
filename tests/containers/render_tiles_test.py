#!/usr/bin/env python3
"""tools/render-tiles.py against a real lightcast-server: the stitched image's pixels equal those
of one full render of the same scene, byte for byte, for tile sizes that do and do not divide
the frame, supersampling, Phong shading and 16-bit output.

    render_tiles_test.py LIGHTCAST_SERVER SOURCE_DIR

Starts the server on a free port of 127.0.0.1, and stops it (SIGTERM, exit 0) at the end.
Prints 'N passed, N failed'.
"""

import importlib.util
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

server_binary, source_dir = sys.argv[1], sys.argv[2]
spec = importlib.util.spec_from_file_location("render_tiles", os.path.join(source_dir, "tools", "render-tiles.py"))
render_tiles = importlib.util.module_from_spec(spec)
spec.loader.exec_module(render_tiles)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def example(name, **image):
    with open(os.path.join(source_dir, "examples", name)) as f:
        scene = json.load(f)
    scene["image"] = dict(scene.get("image") or {}, **image)
    return scene


passed, failed = 0, 0


def check(name, condition, detail=""):
    global passed, failed
    if condition:
        passed += 1
        print(f"ok   {name}")
    else:
        failed += 1
        print(f"FAIL {name} {detail}")


port = free_port()
url = f"http://127.0.0.1:{port}"
log = tempfile.TemporaryFile()
server = subprocess.Popen([server_binary, "--host", "127.0.0.1", "--port", str(port), "--workers", "2"],
                          stdout=log, stderr=subprocess.STDOUT)
try:
    for _ in range(300):
        try:
            with urllib.request.urlopen(url + "/v1/health", timeout=1):
                break
        except OSError:
            if server.poll() is not None:
                break
            time.sleep(0.05)
    else:
        raise SystemExit("lightcast-server did not answer /v1/health within 15 s")
    if server.poll() is not None:
        log.seek(0)
        raise SystemExit("lightcast-server exited: " + log.read().decode(errors="replace"))

    cases = [
        # (name, scene, tile size)
        ("lit-sphere 333x257, tile 64 (does not divide)", example("lit-sphere.json", width=333, height=257), 64),
        ("lit-sphere 256x256, tile 128 (divides)", example("lit-sphere.json", width=256, height=256), 128),
        ("spotlight-plane 300x200, 4 samples, tile 37", example("spotlight-plane.json", width=300, height=200, samples=4), 37),
        ("shading-modes (flat/gouraud/phong) 240x120, tile 50", example("shading-modes.json", width=240, height=120), 50),
        ("two-sided 1 column of tiles 1 pixel wide", example("two-sided.json", width=7, height=40), 1),
    ]
    sixteen = example("lit-sphere.json", width=120, height=90)
    sixteen["output"] = {"format": "png", "bit_depth": 16}
    cases.append(("lit-sphere 16-bit, tile 32", sixteen, 32))

    for name, scene, tile in cases:
        full = render_tiles.decode_png(render_tiles.post_render(url, scene, 120))
        tiled = render_tiles.render_tiled(scene, url, tile=tile, jobs=4)
        w, h, colour, depth, rows = full
        check(f"{name}: size and format", tiled[:4] == full[:4], f"{tiled[:4]} vs {full[:4]}")
        differing = [y for y in range(min(len(rows), len(tiled[4]))) if rows[y] != tiled[4][y]]
        check(f"{name}: every pixel equal", tiled[4] == rows,
              f"{len(differing)} rows differ, first {differing[:5]}")
        # Not a blank frame: the comparison must be able to fail.
        distinct = {row[i:i + 4] for row in rows for i in range(0, len(row), 4)}
        check(f"{name}: the frame has content", len(distinct) > 1)
        # The written PNG decodes to the same pixels (our encoder, through a decoder round trip).
        again = render_tiles.decode_png(render_tiles.encode_png(*tiled))
        check(f"{name}: PNG round trip", again == tiled)

    # The tool end to end: a PNG pngcheck accepts, and --raw is exactly the pixels.
    with tempfile.TemporaryDirectory() as out:
        scene_path = os.path.join(out, "scene.json")
        with open(scene_path, "w") as f:
            json.dump(cases[0][1], f)
        run = subprocess.run([sys.executable, os.path.join(source_dir, "tools", "render-tiles.py"), scene_path,
                              "-o", os.path.join(out, "t.png"), "--raw", os.path.join(out, "t.rgba"),
                              "--server", url, "--tile", "100", "--jobs", "3"], capture_output=True, text=True)
        check("render-tiles.py exits 0", run.returncode == 0, run.stderr)
        full = render_tiles.decode_png(render_tiles.post_render(url, cases[0][1], 120))
        with open(os.path.join(out, "t.rgba"), "rb") as f:
            check("--raw holds the full render's pixels", f.read() == b"".join(full[4]))
        ok = subprocess.run(["pngcheck", "-q", os.path.join(out, "t.png")]).returncode == 0  # install-deps
        check("pngcheck accepts the stitched PNG", ok)
        bad = subprocess.run([sys.executable, os.path.join(source_dir, "tools", "render-tiles.py"), "-",
                              "-o", os.path.join(out, "x.png"), "--server", url],
                             input=json.dumps(example("lit-sphere.json", region=[0, 0, 8, 8])),
                             capture_output=True, text=True)
        check("a scene that already has a region is refused",
              bad.returncode == 1 and "region" in bad.stderr and not os.path.exists(os.path.join(out, "x.png")),
              bad.stderr)
finally:
    server.send_signal(signal.SIGTERM)
    try:
        code = server.wait(timeout=30)
    except subprocess.TimeoutExpired:
        server.kill()
        code = "killed after 30 s"
    check("lightcast-server exits 0 on SIGTERM", code == 0, f"exit {code}")

print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
