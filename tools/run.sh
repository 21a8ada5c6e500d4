#!/usr/bin/env bash
# The main job: set up, build, then light and render the example scene into out/, once with the
# command line and once through lightcast-server (started on a free port, stopped with SIGTERM),
# and check that both give the same image.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
mkdir -p out
build/release/cli/lightcast vertex-colors examples/lit-sphere.json -o out/lit-sphere.colors.json
build/release/cli/lightcast render examples/lit-sphere.json -o out/lit-sphere.png

log=$(mktemp)
build/release/server/lightcast-server --host 127.0.0.1 --port 0 >"$log" 2>&1 &
pid=$!
trap 'kill "$pid" 2>/dev/null || true; rm -f "$log"' EXIT
port=""
for _ in $(seq 200); do
  port=$(grep -o '"event":"listening".*"port":[0-9]*' "$log" | grep -o '[0-9]*$' || true)
  [ -n "$port" ] && break
  sleep 0.05
done
[ -n "$port" ] || { cat "$log"; exit 1; }
curl -sf -H 'Content-Type: application/json' --data-binary @examples/lit-sphere.json \
  "http://127.0.0.1:$port/v1/render" -o out/lit-sphere.server.png
curl -sf "http://127.0.0.1:$port/" -o /dev/null  # the playground page is served
kill -TERM "$pid"
wait "$pid"
cmp out/lit-sphere.png out/lit-sphere.server.png
echo "wrote out/lit-sphere.colors.json and out/lit-sphere.png (lightcast-server on port $port gave the same bytes)"
echo "the playground: build/release/server/lightcast-server, then open http://localhost:8080/"
