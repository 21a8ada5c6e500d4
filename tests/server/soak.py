#!/usr/bin/python3
"""Soak: the real lightcast-server under twice its capacity for a while, with a mix of work.

  soak.py SERVER_BINARY [--seconds 60] [--clients N]

The server runs with 2 workers and a queue of 2 (capacity 4); by default 8 clients keep
requests in flight: small renders, per-vertex answers, validations, every body of
tests/bad-input, and, on their own threads, slow uploads and oversized bodies. Asserts:
- no 5xx other than 503 and 504, no connection reset or dropped answer (except on the slow and
  oversized requests, which the server is meant to cut);
- the p99 latency of the small renders that were computed (200) under 2 s;
- RSS after the run within 5% of RSS after the warm-up (--warmup);
- open descriptors back to what they were after the warm-up once the clients stop;
(the process figures are read from /metrics, as an operator would).
"""
import argparse
import http.client
import json
import os
import random
import socket
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
BAD_INPUT = os.path.join(ROOT, "tests", "bad-input")

SMALL_RENDER = json.dumps({
    "image": {"width": 64, "height": 64},
    "lights": [{"position": [1, 1, 1, 0]}],
    "objects": [{"primitive": {"type": "sphere", "segments": 16, "rings": 8}}],
})
VERTEX_COLORS = json.dumps({
    "lights": [{"position": [1, 2, 3, 1], "attenuation": {"linear": 0.1}}],
    "objects": [{"primitive": {"type": "torus", "segments": 64, "rings": 32}}],
})
MEDIUM_RENDER = json.dumps({
    "image": {"width": 256, "height": 256, "samples": 4}, "shading": "phong",
    "lights": [{}, {"position": [0, 0, 4, 1], "spot_cutoff": 30}],
    "objects": [{"primitive": {"type": "sphere"}}],
})


def bad_inputs():
    cases = json.load(open(os.path.join(BAD_INPUT, "cases.json")))
    out = []
    for case in cases if isinstance(cases, list) else cases.get("cases", []):
        if "file" in case:
            body = open(os.path.join(BAD_INPUT, case["file"]), "rb").read()
        elif "generate" in case:
            g = case["generate"]
            body = g["byte"].encode() * g["count"]
        else:
            continue
        out.append((case.get("endpoint", "/v1/render"),
                    case.get("content_type", "application/json"), body))
    return out


def request(port, method, path, body=None, headers=None, timeout=30):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    try:
        conn.request(method, path, body=body, headers=headers or {})
        res = conn.getresponse()
        data = res.read()
        return res.status, data
    except (OSError, http.client.HTTPException) as e:
        return None, str(e).encode()
    finally:
        conn.close()


def metric(text, name):
    for line in text.splitlines():
        if line.startswith(name + " "):
            return float(line.split()[1])
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("server")
    ap.add_argument("--seconds", type=float, default=60)
    ap.add_argument("--clients", type=int, default=8)
    # Allocator arenas and connection threads settle in the first half minute (measured: RSS
    # 177 -> 194 MiB in a minute, 189 -> 195 MiB over the next 100 s).
    ap.add_argument("--warmup", type=float, default=None,
                    help="seconds before RSS is taken as the baseline (default: min(30, half))")
    args = ap.parse_args()

    log = tempfile.NamedTemporaryFile(prefix="lightcast-soak-", suffix=".log", delete=False)
    proc = subprocess.Popen([args.server, "--host", "127.0.0.1", "--port", "0", "--workers", "2",
                             "--render-threads", "2", "--queue", "2", "--deadline-ms", "5000",
                             "--header-timeout-ms", "2000", "--body-timeout-ms", "3000",
                             "--read-timeout", "2", "--max-body-bytes", "1M",
                             "--max-body-memory", "64M"],
                            stdout=log, stderr=subprocess.STDOUT)
    port = None
    for _ in range(400):
        for line in open(log.name):
            if '"listening"' in line:
                port = json.loads(line)["port"]
        if port or proc.poll() is not None:
            break
        time.sleep(0.05)
    if not port:
        proc.kill()
        sys.exit("soak: the server did not start: " + open(log.name).read())
    warmup = args.warmup if args.warmup is not None else min(30.0, args.seconds / 2)

    bad = bad_inputs()
    stop = threading.Event()
    lock = threading.Lock()
    counts = {}
    problems = []
    latencies = []

    def record(kind, status, seconds, expected_cut=False):
        with lock:
            counts[(kind, status)] = counts.get((kind, status), 0) + 1
            if status is None and not expected_cut:
                problems.append(f"{kind}: no answer (connection reset or dropped)")
            elif status is not None and status >= 500 and status not in (503, 504):
                problems.append(f"{kind}: {status}")
            if kind == "small-render" and status == 200:
                latencies.append(seconds)

    def client(seed):
        rnd = random.Random(seed)
        while not stop.is_set():
            r = rnd.random()
            start = time.time()
            if r < 0.45:
                kind, path, ctype, body = "small-render", "/v1/render", "application/json", \
                    SMALL_RENDER
            elif r < 0.6:
                kind, path, ctype, body = "vertex-colors", "/v1/vertex-colors", \
                    "application/json", VERTEX_COLORS
            elif r < 0.7:
                kind, path, ctype, body = "medium-render", "/v1/render", "application/json", \
                    MEDIUM_RENDER
            elif r < 0.8:
                kind, path, ctype, body = "validate", "/v1/validate", "application/json", \
                    MEDIUM_RENDER
            else:
                path, ctype, body = rnd.choice(bad)
                kind = "bad-input"
            status, _ = request(port, "POST", path, body, {"Content-Type": ctype})
            # The server may close a connection after answering a body it did not read in full
            # (too large); the client then may see the close first.
            record(kind, status, time.time() - start, expected_cut=(kind == "bad-input" and
                                                                    len(body) > 1 << 20))

    def slow_client():
        while not stop.is_set():
            s = socket.create_connection(("127.0.0.1", port))
            try:
                s.sendall(b"POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: "
                          b"application/json\r\nContent-Length: 1000\r\n\r\n")
                start = time.time()
                while not stop.is_set() and time.time() - start < 5:
                    s.sendall(b" ")
                    time.sleep(0.5)
            except OSError:
                pass
            finally:
                s.close()
            record("slow-upload", 0, 0, expected_cut=True)

    def oversized_client():
        while not stop.is_set():
            status, _ = request(port, "POST", "/v1/render", b" " * (6 << 20),
                                {"Content-Type": "application/json"})
            record("oversized", status, 0, expected_cut=True)
            time.sleep(0.5)

    def scrape():
        status, text = request(port, "GET", "/metrics")
        return text.decode() if status == 200 else ""

    threads = [threading.Thread(target=client, args=(i,)) for i in range(args.clients)]
    threads += [threading.Thread(target=slow_client), threading.Thread(target=oversized_client)]
    start = time.time()
    for t in threads:
        t.start()
    time.sleep(warmup)
    warm = scrape()
    rss_warm = metric(warm, "process_resident_memory_bytes")
    peak_rss = rss_warm
    while time.time() - start < args.seconds:
        time.sleep(1)
        rss = metric(scrape(), "process_resident_memory_bytes")
        if rss:
            peak_rss = max(peak_rss, rss)
    rss_end = metric(scrape(), "process_resident_memory_bytes")
    stop.set()
    for t in threads:
        t.join(30)
    time.sleep(1.0)  # connections close
    # Descriptors after the warm-up had the clients' connections open; now they are closed.
    fds_warm = metric(warm, "process_open_fds")
    fds_end = metric(scrape(), "process_open_fds")
    alive = proc.poll() is None
    proc.terminate()
    proc.wait(30)

    total = sum(counts.values())
    latencies.sort()
    p99 = latencies[int(0.99 * (len(latencies) - 1))] if latencies else float("inf")
    print(f"soak: {args.seconds:.0f} s, {args.clients} clients, {total} requests")
    for (kind, status), n in sorted(counts.items(), key=lambda x: (x[0][0], str(x[0][1]))):
        print(f"  {kind:14s} {status}: {n}")
    print(f"  small renders computed: {len(latencies)}, p50 "
          f"{latencies[len(latencies) // 2] * 1000 if latencies else 0:.0f} ms, p99 {p99 * 1000:.0f} ms")
    growth = (rss_end - rss_warm) / rss_warm if rss_warm and rss_end else float("inf")
    print(f"  RSS after warm-up {rss_warm / 2**20:.0f} MiB, at the end {rss_end / 2**20:.0f} MiB "
          f"({growth * 100:+.1f}%), peak {peak_rss / 2**20:.0f} MiB")
    print(f"  open fds after warm-up {fds_warm:.0f} (clients connected), after {fds_end:.0f}")
    if not alive:
        problems.append("the server died")
    if p99 > 2.0:
        problems.append(f"p99 of small renders {p99:.2f} s (at most 2 s)")
    if growth > 0.05:
        problems.append(f"RSS grew {growth * 100:.1f}% after warm-up (at most 5%)")
    if fds_end is None or fds_warm is None or fds_end > fds_warm:
        problems.append(f"open descriptors {fds_warm} after warm-up, {fds_end} at the end")
    os.unlink(log.name)
    if problems:
        print(f"soak: {len(problems)} problem(s):")
        for p in sorted(set(problems)):
            print("  " + p)
        sys.exit(1)
    print("soak: passed")


if __name__ == "__main__":
    main()
