#!/usr/bin/env bash
# Load benchmark of lightcast-server on loopback with wrk (Debian): /v1/vertex-colors on a
# 10,000-vertex scene and /v1/render of a 256x256 lit sphere, at concurrency 1 and 16.
# Bounded: each run lasts DURATION seconds (default 10). Prints a Markdown table.
#   bash bench/server_load.sh [build/release/server/lightcast-server]
set -euo pipefail
cd "$(dirname "$0")/.."
server=${1:-build/release/server/lightcast-server}
duration=${DURATION:-10}
work=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$work"' EXIT

# The scenes.
python3 - "$work" <<'PY'
import json, sys
d = sys.argv[1]
n = 100  # 100 x 100 = 10,000 vertices
pos = []
for y in range(n):
    for x in range(n):
        pos += [round(x * 0.01, 4), round(y * 0.01, 4), round(0.001 * ((x * 7 + y) % 13), 4)]
idx = []
for y in range(n - 1):
    for x in range(n - 1):
        i = y * n + x
        idx += [i, i + 1, i + n, i + 1, i + n + 1, i + n]
json.dump({"lights": [{"type": "point", "position": [2, 2, 4]}],
           "objects": [{"mesh": {"positions": pos, "indices": idx}}]}, open(f"{d}/vertices.json", "w"))
json.dump({"image": {"width": 256, "height": 256},
           "lights": [{"type": "point", "position": [2, 2, 4]}],
           "objects": [{"primitive": {"type": "sphere", "segments": 64, "rings": 32},
                        "material": {"diffuse": [0.8, 0.3, 0.2], "specular": [1, 1, 1], "shininess": 32}}]},
          open(f"{d}/sphere.json", "w"))
for name in ("vertices", "sphere"):
    body = open(f"{d}/{name}.json").read()
    open(f"{d}/{name}.lua", "w").write(
        'wrk.method = "POST"\n'
        'wrk.headers["Content-Type"] = "application/json"\n'
        'wrk.headers["Accept-Encoding"] = "gzip"\n'
        f'wrk.body = {json.dumps(body)}\n')
PY

"$server" --host 127.0.0.1 --port 0 --queue 64 >"$work/log" 2>&1 &
pid=$!
for _ in $(seq 100); do
  port=$(grep -o '"port":[0-9]*' "$work/log" | head -1 | cut -d: -f2 || true)
  [ -n "$port" ] && break
  sleep 0.1
done
[ -n "$port" ] || { cat "$work/log"; exit 1; }

echo "| endpoint | scene | concurrency | requests/s | p50 ms | p99 ms |"
echo "|---|---|---|---|---|---|"
for target in "vertex-colors vertices 10,000-vertex mesh" "render sphere 256x256 lit sphere"; do
  read -r endpoint scene label1 label2 label3 <<<"$target"
  for c in 1 16; do
    threads=$(( c < 2 ? 1 : 2 ))
    out=$(wrk -t"$threads" -c"$c" -d"${duration}s" --latency -s "$work/$scene.lua" \
          "http://127.0.0.1:$port/v1/$endpoint")
    rps=$(awk '/Requests\/sec/ {print $2}' <<<"$out")
    p50=$(awk '$1 == "50%" {print $2}' <<<"$out")
    p99=$(awk '$1 == "99%" {print $2}' <<<"$out")
    errors=$(awk '/Non-2xx/ {print $5}' <<<"$out")
    to_ms() { awk -v v="$1" 'BEGIN { n = v + 0; if (v ~ /us$/) n /= 1000; else if (v ~ /ms$/) n += 0; else if (v ~ /s$/) n *= 1000; printf "%.1f", n }'; }
    echo "| /v1/$endpoint | $label1 $label2 $label3 | $c | $rps | $(to_ms "$p50") | $(to_ms "$p99") |${errors:+ non-2xx: $errors}"
  done
done
