#!/usr/bin/python3
"""Resource exhaustion: hostile requests against the real lightcast-server binary.

Each case sends a small or slow hostile request to a server with 2 workers and short deadlines,
and checks:
- its status (4xx, 503 or 504; never 500, never a dropped connection unless the case is about
  cutting a connection);
- its answer time (the deadline plus at most 1 s, or the configured transfer timeouts);
- the server's peak RSS during it (VmHWM from /proc, reset with clear_refs) under the budget
  docs/OPERATIONS.md documents;
- that a small render sent meanwhile is answered within 3 s;
- that the server is alive afterwards.

  exhaustion_test.py SERVER_BINARY GROUP     (GROUP: one of GROUPS below, or "all")
"""
import base64

import brotli  # Debian's python3-brotli (tools/install-deps.sh)
import gzip
import http.client
import json
import os
import select
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import zlib

MiB = 1 << 20
DEADLINE_MS = 3000
HEADER_TIMEOUT_MS = 2000
BODY_TIMEOUT_MS = 4000
ANSWER_TIMEOUT_MS = 4000
DRAIN_TIMEOUT_MS = 2000
# The documented per-request budget (--max-request-memory, default 1.5 GiB) and body limit.
REQUEST_MEMORY = 1536 * MiB
MAX_BODY = 256 * MiB
# Refusals before any work: what parsing the headers and a small body may cost.
REFUSAL_PEAK = 64 * MiB

SMALL_RENDER = json.dumps({
    "image": {"width": 64, "height": 64},
    "lights": [{"position": [1, 1, 1, 0]}],
    "objects": [{"primitive": {"type": "sphere", "segments": 16, "rings": 8}}],
})

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("  FAIL:", message, flush=True)
    return condition


class Server:
    def __init__(self, binary, extra=()):
        self.binary, self.extra = binary, extra
        self.start()

    def restart(self):
        self.stop()
        self.start()

    def start(self):
        binary, extra = self.binary, self.extra
        self.log = tempfile.NamedTemporaryFile(prefix="lightcast-exhaustion-", suffix=".log",
                                               delete=False)
        args = [binary, "--host", "127.0.0.1", "--port", "0", "--workers", "2",
                "--render-threads", "2", "--deadline-ms", str(DEADLINE_MS),
                "--header-timeout-ms", str(HEADER_TIMEOUT_MS),
                "--body-timeout-ms", str(BODY_TIMEOUT_MS),
                "--answer-timeout-ms", str(ANSWER_TIMEOUT_MS), "--read-timeout", "2",
                "--drain-timeout-ms", str(DRAIN_TIMEOUT_MS), *extra]
        self.proc = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT)
        self.port = None
        give_up = time.time() + 20
        while time.time() < give_up and self.port is None:
            with open(self.log.name) as f:
                for line in f:
                    if '"listening"' in line:
                        self.port = json.loads(line)["port"]
            if self.proc.poll() is not None:
                raise RuntimeError("server exited: " + open(self.log.name).read())
            time.sleep(0.05)
        if self.port is None:
            raise RuntimeError("server did not start")

    def status_field(self, name):
        with open(f"/proc/{self.proc.pid}/status") as f:
            for line in f:
                if line.startswith(name + ":"):
                    return int(line.split()[1]) * 1024
        return 0

    def reset_peak(self):
        with open(f"/proc/{self.proc.pid}/clear_refs", "w") as f:
            f.write("5")  # resets VmHWM to the current RSS

    def alive(self):
        if self.proc.poll() is not None:
            return False
        status, _, _ = request(self.port, "GET", "/v1/health", timeout=5)
        return status == 200

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=DRAIN_TIMEOUT_MS / 1000 + 10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        os.unlink(self.log.name)


def request(port, method, path, body=None, headers=None, timeout=30):
    """(status, parsed JSON or raw bytes, seconds); status None when the connection failed."""
    start = time.time()
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    try:
        conn.request(method, path, body=body, headers=headers or {})
        res = conn.getresponse()
        data = res.read()
        try:
            parsed = json.loads(data)
        except ValueError:
            parsed = data
        return res.status, parsed, time.time() - start
    except (OSError, http.client.HTTPException) as e:
        return None, str(e), time.time() - start
    finally:
        conn.close()


def post_json(port, path, body, extra_headers=None, timeout=30):
    headers = {"Content-Type": "application/json"}
    headers.update(extra_headers or {})
    return request(port, "POST", path, body, headers, timeout)


def multipart(parts):
    boundary = "lightcastboundary7MA4YWxkTrZu0gW"
    out = []
    for name, (content_type, data) in parts.items():
        out.append(f"--{boundary}\r\nContent-Disposition: form-data; name=\"{name}\"; "
                   f"filename=\"{name}\"\r\nContent-Type: {content_type}\r\n\r\n".encode())
        out.append(data if isinstance(data, bytes) else data.encode())
        out.append(b"\r\n")
    out.append(f"--{boundary}--\r\n".encode())
    return b"".join(out), "multipart/form-data; boundary=" + boundary


def hostile(server, name, send, statuses, max_seconds, max_peak, probe=True):
    """Runs `send()` (returns (status, answer, seconds)) with the checks of the module doc."""
    print(f"- {name}", flush=True)
    if server.proc.poll() is not None:
        check(False, f"before {name}: the server had died; restarted")
        server.restart()
    server.reset_peak()
    base = server.status_field("VmRSS")
    result = {}
    thread = threading.Thread(target=lambda: result.update(r=send()))
    thread.start()
    if probe:
        time.sleep(0.3)
        status, _, seconds = post_json(server.port, "/v1/render", SMALL_RENDER, timeout=10)
        check(status == 200 and seconds <= 3.0,
              f"{name}: a small render meanwhile got {status} in {seconds:.2f} s")
    thread.join(max_seconds + 30)
    check(not thread.is_alive(), f"{name}: no answer at all")
    status, answer, seconds = result.get("r", (None, "no answer", 0.0))
    code = answer.get("error", {}).get("code") if isinstance(answer, dict) else None
    check(status in statuses,
          f"{name}: status {status} ({code or str(answer)[:200]}), expected one of {statuses}")
    check(status != 500, f"{name}: 500 {answer}")
    check(seconds <= max_seconds, f"{name}: answered in {seconds:.2f} s, at most {max_seconds}")
    peak = server.status_field("VmHWM") - base
    check(peak <= max_peak, f"{name}: peak RSS grew {peak / MiB:.0f} MiB, "
                            f"budget {max_peak / MiB:.0f} MiB")
    check(server.alive(), f"{name}: the server is not alive afterwards")
    print(f"  {status} {code or ''} in {seconds:.2f} s, peak +{peak / MiB:.0f} MiB", flush=True)


DEADLINE_ANSWER = DEADLINE_MS / 1000 + 1.0  # the deadline plus at most a second
COMPUTE = (200, 413, 422, 504)


# --- deep nesting ---------------------------------------------------------------------------

def nested(depth, leaf="0"):
    return "[" * depth + leaf + "]" * depth


def gltf_text(extras):
    # A valid one-triangle glTF whose asset.extras is `extras` (raw JSON text).
    positions = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    uri = "data:application/octet-stream;base64," + base64.b64encode(positions).decode()
    return ('{"asset":{"version":"2.0","extras":' + extras + '},'
            '"buffers":[{"byteLength":36,"uri":"' + uri + '"}],'
            '"bufferViews":[{"buffer":0,"byteLength":36}],'
            '"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",'
            '"min":[0,0,0],"max":[1,1,0]}],'
            '"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],'
            '"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0}')


def glb(json_text):
    chunk = json_text.encode()
    chunk += b" " * (-len(chunk) % 4)
    body = struct.pack("<II", len(chunk), 0x4E4F534A) + chunk
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def file_scene(file, endpoint_extra=None):
    scene = {"image": {"width": 32, "height": 32}, "objects": [{"file": file}]}
    return json.dumps(scene)


def group_nesting(server):
    p = server.port
    hostile(server, "glTF with extras nested 100000 deep",
            lambda: post_json(p, "/v1/render", file_scene(
                {"format": "gltf", "data": gltf_text(nested(100000))})),
            (422,), 2.0, REFUSAL_PEAK)
    hostile(server, "glTF with objects nested 100000 deep in a node's extras",
            lambda: post_json(p, "/v1/render", file_scene(
                {"format": "gltf", "data": gltf_text("0").replace(
                    '"nodes":[{"mesh":0}]',
                    '"nodes":[{"mesh":0,"extras":' + '{"a":' * 100000 + '0' + '}' * 100000 +
                    '}]')})),
            (422,), 2.0, REFUSAL_PEAK)
    hostile(server, "GLB whose JSON chunk nests 100000 deep",
            lambda: post_json(p, "/v1/render", file_scene(
                {"format": "glb", "data": base64.b64encode(
                    glb(gltf_text(nested(100000)))).decode()})),
            (422,), 2.0, REFUSAL_PEAK)
    body, ctype = multipart({
        "scene": ("application/json", json.dumps(
            {"objects": [{"file": {"format": "gltf", "part": "m"}}]})),
        "m": ("model/gltf+json", gltf_text(nested(200000, "{}")))})
    hostile(server, "multipart glTF part nesting 200000 deep",
            lambda: request(p, "POST", "/v1/vertex-colors", body, {"Content-Type": ctype}),
            (422,), 2.0, REFUSAL_PEAK)
    hostile(server, "glTF nested 65 deep (one over the rule)",
            lambda: post_json(p, "/v1/render", file_scene(
                {"format": "gltf", "data": gltf_text(nested(64))})),
            (422,), 2.0, REFUSAL_PEAK)
    hostile(server, "scene JSON nested 100000 deep",
            lambda: post_json(p, "/v1/render", '{"objects":' + nested(100000) + '}'),
            (400, 422), 2.0, REFUSAL_PEAK)
    # Ordinary glTF with modest extras still renders.
    status, _, _ = post_json(p, "/v1/render", file_scene(
        {"format": "gltf", "data": gltf_text(nested(20))}))
    check(status == 200, f"a glTF with extras nested 20 deep renders (got {status})")


# --- work that used to pin a worker ----------------------------------------------------------

def obj_shared_vertex_groups(n):
    lines = ["v 0 0 0"]
    for i in range(n):
        a = i * 6.283185 / n
        lines.append(f"v {1 + i % 7:.1f} {a:.6f} {i % 3}")
    for i in range(n - 1):
        lines.append(f"s {i + 1}")
        lines.append(f"f 1 {i + 2} {i + 3}")
    return "\n".join(lines) + "\n"


def ply_no_properties(count):
    return ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement nothing " + str(count) + "\nelement face 1\n"
            "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")


def stl_binary_same_points(triangles):
    out = [b"\0" * 80, struct.pack("<I", triangles)]
    tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)
    out.append(tri * triangles)
    return b"".join(out)


def gltf_node_dag(levels):
    # Node i has node i+1 as its child twice: 2^levels instances of one mesh if expanded.
    text = gltf_text("0")
    nodes = [{"children": [i + 1, i + 1]} for i in range(levels)] + [{"mesh": 0}]
    return text.replace('"nodes":[{"mesh":0}]', '"nodes":' + json.dumps(nodes))


def group_pinning(server):
    p = server.port
    sphere = {"lights": [{}], "objects": [{
        "primitive": {"type": "sphere", "segments": 5_000_000, "rings": 2},
        "normals": {"mode": "smooth", "crease_angle": 30}}]}
    hostile(server, "crease angle on a pole shared by 5M faces (vertex-colors)",
            lambda: post_json(p, "/v1/vertex-colors", json.dumps(sphere)),
            COMPUTE, DEADLINE_ANSWER, REQUEST_MEMORY)
    sphere["image"] = {"width": 64, "height": 64}
    hostile(server, "crease angle on a pole shared by 5M faces (render)",
            lambda: post_json(p, "/v1/render", json.dumps(sphere)),
            COMPUTE, DEADLINE_ANSWER, REQUEST_MEMORY)
    obj = obj_shared_vertex_groups(100_000)
    hostile(server, f"OBJ: one vertex in 100k smoothing groups ({len(obj) // 1024} KiB)",
            lambda: post_json(p, "/v1/vertex-colors", json.dumps(
                {"lights": [{}], "objects": [{"file": {"format": "obj", "data": obj}}]})),
            COMPUTE, DEADLINE_ANSWER, REQUEST_MEMORY)
    hostile(server, "OBJ: smoothing groups with a crease angle too",
            lambda: post_json(p, "/v1/render", json.dumps(
                {"image": {"width": 64, "height": 64}, "lights": [{}], "objects": [
                    {"file": {"format": "obj", "data": obj},
                     "normals": {"mode": "smooth", "crease_angle": 10}}]})),
            COMPUTE, DEADLINE_ANSWER, REQUEST_MEMORY)
    for count in (2**64 - 1, 2**63, 2**32, 10**12):
        hostile(server, f"PLY element with no properties, count {count}",
                lambda: post_json(p, "/v1/render", json.dumps(
                    {"objects": [{"file": {"format": "ply", "data": ply_no_properties(count)}}]})),
                (200, 413, 422), 2.0, REFUSAL_PEAK)  # rows of no bytes: skipped in O(1)
    stl = stl_binary_same_points(100_000)
    hostile(server, "STL: 100k triangles on the same three points (welding)",
            lambda: post_json(p, "/v1/vertex-colors", json.dumps(
                {"lights": [{}], "objects": [{"file": {
                    "format": "stl", "data": base64.b64encode(stl).decode()}}]})),
            COMPUTE, DEADLINE_ANSWER, REQUEST_MEMORY)
    hostile(server, "glTF: a node graph that doubles 40 times",
            lambda: post_json(p, "/v1/render", file_scene(
                {"format": "gltf", "data": gltf_node_dag(40)})),
            (413, 422), 2.0, REFUSAL_PEAK)
    hostile(server, "function surface at 3000x3000 with faceted normals",
            lambda: post_json(p, "/v1/vertex-colors", json.dumps(
                {"lights": [{}], "objects": [{
                    "primitive": {"type": "function", "z": "sin(x)*cos(y)",
                                  "resolution": [3000, 3000]},
                    "normals": {"mode": "faceted"}}]})),
            COMPUTE, DEADLINE_ANSWER, REQUEST_MEMORY)
    hostile(server, "torus 4000x2000 rendered at 2048x2048 with 16 samples",
            lambda: post_json(p, "/v1/render", json.dumps(
                {"image": {"width": 2048, "height": 2048, "samples": 16},
                 "lights": [{} for _ in range(8)], "shading": "phong",
                 "objects": [{"primitive": {"type": "torus", "segments": 4000,
                                            "rings": 2000}}]})),
            COMPUTE, DEADLINE_ANSWER, REQUEST_MEMORY)


# --- memory -----------------------------------------------------------------------------------

def group_memory(server):
    p = server.port
    plane = {"lights": [{}], "objects": [{
        "primitive": {"type": "plane", "resolution": [3200, 3200]},
        "normals": {"mode": "faceted"}}]}
    hostile(server, "60-byte plane at 3200x3200, faceted, vertex-colors",
            lambda: post_json(p, "/v1/vertex-colors", json.dumps(plane)),
            COMPUTE, DEADLINE_ANSWER, REQUEST_MEMORY)
    plane["vertex_output"] = {"encoding": "base64-f32"}
    plane["objects"][0]["primitive"]["resolution"] = [4000, 2500]
    hostile(server, "plane at 4000x2500, faceted, base64 vertex-colors",
            lambda: post_json(p, "/v1/vertex-colors", json.dumps(plane)),
            COMPUTE, DEADLINE_ANSWER, REQUEST_MEMORY)
    hostile(server, "image 16384x4096 with 64 samples",
            lambda: post_json(p, "/v1/render", json.dumps(
                {"image": {"width": 16384, "height": 4096, "samples": 64}, "objects": []})),
            COMPUTE, DEADLINE_ANSWER, REQUEST_MEMORY)

    # Compressed bodies: what they inflate to counts against --max-body-bytes.
    def inflating(size, compress, encoding):
        # A JSON scene with one long run of spaces: compresses ~1000:1.
        head, tail = b'{"objects":[', b']}'
        raw = head + b" " * (size - len(head) - len(tail)) + tail
        return compress(raw), encoding

    for size, compress, encoding, statuses in (
            (1 << 30, lambda b: gzip.compress(b, 9), "gzip", (413,)),
            (MAX_BODY + 1, lambda b: gzip.compress(b, 9), "gzip", (413,)),
            (1 << 30, lambda b: zlib.compress(b, 9), "deflate", (413,)),
            (1 << 30, lambda b: brotli.compress(b, quality=5), "br", (413,)),
            (MAX_BODY - 1024, lambda b: gzip.compress(b, 9), "gzip", (200, 413, 422))):
        body, enc = inflating(size, compress, encoding)
        # Within the limit the body itself is held; beyond it reading stops at the limit.
        budget = REQUEST_MEMORY if size < MAX_BODY else MAX_BODY + REFUSAL_PEAK
        hostile(server, f"{len(body) // 1024} KiB {enc} body inflating to {size // MiB} MiB",
                lambda: post_json(p, "/v1/render", body, {"Content-Encoding": enc}, timeout=60),
                statuses, DEADLINE_ANSWER + 2, budget)

    # One 10 MB part named by 4000 objects.
    lines = [f"v {i % 1000} {i // 1000} 0" for i in range(200_000)]
    lines += [f"f {i + 1} {i + 2} {i + 3}" for i in range(0, 199_990, 3)]
    obj = ("\n".join(lines) + "\n").encode()
    obj += b"#" * max(0, 10 * MiB - len(obj))
    scene = {"lights": [{}], "objects": [{"file": {"format": "obj", "part": "m"}}] * 4000}
    body, ctype = multipart({"scene": ("application/json", json.dumps(scene)),
                             "m": ("text/plain", obj)})
    hostile(server, "one 10 MB multipart part named by 4000 objects",
            lambda: request(p, "POST", "/v1/vertex-colors", body, {"Content-Type": ctype},
                            timeout=60),
            (413, 422, 504), DEADLINE_ANSWER + 2, REQUEST_MEMORY)
    scene["objects"] = scene["objects"][:40]
    body, ctype = multipart({"scene": ("application/json", json.dumps(scene)),
                             "m": ("text/plain", obj)})
    hostile(server, "the same part named by 40 objects",
            lambda: request(p, "POST", "/v1/vertex-colors", body, {"Content-Type": ctype},
                            timeout=60),
            COMPUTE, DEADLINE_ANSWER + 2, REQUEST_MEMORY)
    parts = {"scene": ("application/json", '{"objects":[]}')}
    parts.update({f"p{i}": ("text/plain", "x") for i in range(5000)})
    body, ctype = multipart(parts)
    hostile(server, "5000 multipart parts",
            lambda: request(p, "POST", "/v1/render", body, {"Content-Type": ctype}),
            (413,), 2.0, REFUSAL_PEAK)


# --- slow and many connections ----------------------------------------------------------------

def trickle(port, prefix, stop, result, key):
    s = socket.create_connection(("127.0.0.1", port))
    start = time.time()
    try:
        s.sendall(prefix)
        # A byte every half second, until the server answers (or closes).
        while not stop.is_set() and time.time() - start < 30:
            if select.select([s], [], [], 0.5)[0]:
                break
            s.sendall(b" ")
        s.settimeout(2)
        data = s.recv(200)
        result[key] = (data[:12], time.time() - start)
    except OSError as e:
        result[key] = (str(e).encode(), time.time() - start)
    finally:
        s.close()


def group_slow(server):
    p = server.port
    print("- 6 uploads and 6 header senders trickling a byte every 0.5 s", flush=True)
    stop = threading.Event()
    results = {}
    threads = []
    for i in range(6):
        threads.append(threading.Thread(target=trickle, args=(
            p, b"POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
               b"Content-Length: 100000\r\n\r\n", stop, results, f"body{i}")))
        threads.append(threading.Thread(target=trickle, args=(
            p, b"POST /v1/render HTTP/1.1\r\nHost: x\r\nX-Slow: ", stop, results, f"head{i}")))
    for t in threads:
        t.start()
    time.sleep(1.0)
    for _ in range(3):
        status, _, seconds = post_json(p, "/v1/render", SMALL_RENDER, timeout=10)
        check(status == 200 and seconds <= 3.0,
              f"slow clients: a small render got {status} in {seconds:.2f} s")
        status, _, seconds = request(p, "GET", "/v1/ready", timeout=10)
        check(status == 200 and seconds <= 1.0,
              f"slow clients: /v1/ready got {status} in {seconds:.2f} s")
        time.sleep(0.5)
    for t in threads:
        t.join(40)
    for key, (data, seconds) in sorted(results.items()):
        limit = (HEADER_TIMEOUT_MS if key.startswith("head") else BODY_TIMEOUT_MS) / 1000
        check(seconds <= limit + 1.5,
              f"slow clients: {key} was held {seconds:.1f} s, its total limit is {limit} s")
        if key.startswith("body"):
            check(data.startswith(b"HTTP/1.1 408"), f"slow clients: {key} got {data!r}")
    print(f"  all dropped within their total limits", flush=True)

    print("- 400 idle connections that send nothing", flush=True)
    idle = [socket.create_connection(("127.0.0.1", p)) for _ in range(400)]
    time.sleep(0.5)
    status, _, seconds = request(p, "GET", "/v1/health", timeout=10)
    check(status in (200, 503) and seconds <= 1.0,
          f"idle connections: /v1/health got {status} in {seconds:.2f} s")
    status, _, seconds = post_json(p, "/v1/render", SMALL_RENDER, timeout=10)
    check(status in (200, 503) and seconds <= 3.0,
          f"idle connections: a small render got {status} in {seconds:.2f} s")
    for s in idle:
        s.close()
    time.sleep(0.5)
    check(server.alive(), "idle connections: the server is not alive afterwards")

    print("- a client that asks for a large answer and never reads it", flush=True)
    big = json.dumps({"lights": [{}], "objects": [{"primitive": {
        "type": "plane", "resolution": [700, 700]}}]})
    s = socket.create_connection(("127.0.0.1", p))
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    s.sendall(b"POST /v1/vertex-colors HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
              + f"Content-Length: {len(big)}\r\n\r\n".encode() + big.encode())
    time.sleep(0.5)
    for _ in range(3):
        status, _, seconds = post_json(p, "/v1/render", SMALL_RENDER, timeout=10)
        check(status == 200 and seconds <= 3.0,
              f"unread answer: a small render got {status} in {seconds:.2f} s")
    time.sleep(ANSWER_TIMEOUT_MS / 1000 + 1)
    s.close()
    check(server.alive(), "unread answer: the server is not alive afterwards")

    print("- endless header lines", flush=True)
    s = socket.create_connection(("127.0.0.1", p))
    start = time.time()
    sent = 0
    try:
        s.sendall(b"GET /v1/health HTTP/1.1\r\nHost: x\r\n")
        while time.time() - start < 10:
            s.sendall(b"X-A: " + b"a" * 1000 + b"\r\n")
            sent += 1007
    except OSError:
        pass
    s.close()
    check(sent < 16 * MiB, f"endless headers: the server took {sent} bytes of headers")
    check(server.alive(), "endless headers: the server is not alive afterwards")
    print(f"  cut after {sent // 1024} KiB", flush=True)


# --- server state -----------------------------------------------------------------------------

def group_state(server):
    p = server.port
    print("- 400 requests with made-up methods", flush=True)
    # The first few add the fixed series of an unmatched request with an unknown method; the
    # rest may only move numbers.
    for i in range(10):
        request(p, f"XM{i:05d}", "/")
    request(p, "GET", "/metrics")  # its own series appear once it has been asked
    request(p, "GET", "/v1/health")
    _, before, _ = request(p, "GET", "/metrics")
    for i in range(10, 400):
        request(p, f"XM{i:05d}", "/")
    request(p, "GET", "/v1/health")
    _, after, _ = request(p, "GET", "/metrics")
    check(b"XM0" not in after, "made-up methods appear in /metrics")
    grown = len(after) - len(before)
    check(grown < 256, f"390 more made-up methods grew /metrics by {grown} bytes")
    print(f"  /metrics grew {grown} bytes", flush=True)

    print("- Range headers on API answers", flush=True)
    status, full, _ = request(p, "GET", "/openapi.json")
    ranges = "bytes=" + ",".join(["0-"] * 500)
    status, answer, _ = request(p, "GET", "/openapi.json", headers={"Range": ranges})
    check(status == 200 and answer == full, f"500 ranges: got {status}")
    status, answer, _ = post_json(p, "/v1/render", SMALL_RENDER, {"Range": "bytes=0-9"})
    check(status == 200 and isinstance(answer, bytes) and answer[:4] == b"\x89PNG",
          f"a render with Range bytes=0-9 got {status}")

    print("- 5xx other than 503/504 never", flush=True)
    for body in ('{"objects":[{"primitive":{"type":"sphere","segments":3,"rings":2}}],'
                 '"image":{"width":1,"height":1,"samples":64}}',
                 '{"objects":[],"camera":{"near":1e-30,"far":1e30}}'):
        status, answer, _ = post_json(p, "/v1/render", body)
        check(status is not None and status < 500, f"{body[:60]}: {status} {answer}")


# --- drain ------------------------------------------------------------------------------------

def group_drain(binary):
    print("- SIGTERM with a long computation and a trickling upload in flight", flush=True)
    server = Server(binary, ["--deadline-ms", "60000", "--body-timeout-ms", "60000",
                             "--header-timeout-ms", "60000"])
    p = server.port
    # About 7 s of rendering on 2 cores: still running when the drain time is up.
    heavy = json.dumps({"image": {"width": 2048, "height": 1024, "samples": 64},
                        "shading": "phong", "lights": [{} for _ in range(8)],
                        "objects": [{"primitive": {"type": "sphere", "segments": 512,
                                                   "rings": 256}}]})
    result = {}
    t = threading.Thread(target=lambda: result.update(
        r=post_json(p, "/v1/render", heavy, timeout=60)))
    t.start()
    stop = threading.Event()
    slow = threading.Thread(target=trickle, args=(
        p, b"POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Length: 100000\r\n\r\n", stop,
        result, "slow"))
    slow.start()
    time.sleep(1.0)
    start = time.time()
    server.proc.send_signal(signal.SIGTERM)
    try:
        code = server.proc.wait(timeout=DRAIN_TIMEOUT_MS / 1000 + 5)
    except subprocess.TimeoutExpired:
        code = None
    seconds = time.time() - start
    check(code == 0 and seconds <= DRAIN_TIMEOUT_MS / 1000 + 2.5,
          f"drain: exit {code} after {seconds:.1f} s (drain timeout {DRAIN_TIMEOUT_MS} ms)")
    stop.set()
    t.join(10)
    slow.join(10)
    status = result.get("r", (None,))[0]
    check(status == 504, f"drain: the computation in flight got {status}, not its 504")
    print(f"  exit {code} after {seconds:.1f} s; in-flight computation got {status}", flush=True)
    server.stop()


GROUPS = {"nesting": group_nesting, "pinning": group_pinning, "memory": group_memory,
          "slow": group_slow, "state": group_state}


def main():
    binary, group = sys.argv[1], sys.argv[2]
    names = list(GROUPS) + ["drain"] if group == "all" else [group]
    if any(n not in GROUPS and n != "drain" for n in names):
        sys.exit(f"unknown group {group}; groups: {', '.join(GROUPS)}, drain, all")
    for name in names:
        print(f"== {name}", flush=True)
        if name == "drain":
            group_drain(binary)
            continue
        server = Server(binary)
        try:
            GROUPS[name](server)
        finally:
            alive = server.proc.poll() is None
            server.stop()
            check(alive, f"{name}: the server died")
    if failures:
        print(f"{len(failures)} check(s) failed:")
        for f in failures:
            print("  " + f)
        sys.exit(1)
    print("all checks passed")


if __name__ == "__main__":
    main()
