#!/usr/bin/env bash
# The container image and the load-balancing config, proven on this machine (issue 5):
#   1. installs podman, runc, debootstrap, nginx (apt-get, only what is missing);
#   2. makes the debian:bookworm-slim base with debootstrap from the machine's own Debian mirror
#      (no registry is reachable), cached as a tarball under /var/cache/lightcast;
#   3. builds docker/Dockerfile as it is (podman build --pull=never) and reports the image size;
#   4. runs the image on 127.0.0.1, waits for its HEALTHCHECK command, renders an example scene
#      with curl, checks the PNG with pngcheck, SIGTERMs it and checks it exited 0;
#   4b. the playground page (issue 15) from that container: tests/browser/playground_test.mjs in
#      headless Chromium against it (the npm packages of tools/browser-deps.sh, in build/release);
#   5. bad configuration: LIGHTCAST_PORT=70000 and an unknown LIGHTCAST_* variable must make the
#      container exit non-zero with a log line naming the variable;
#   6. load balancing: Debian's nginx on 127.0.0.1 with docker/nginx.conf (the compose stack's
#      file, only the upstream addresses and listen port rewritten) in front of three replicas of
#      the image: requests spread across them, and a replica killed mid-request is retried on
#      another;
#   7. faults survived: under a load run through nginx (wrk, 20 s), one replica's server process
#      is SIGKILLed: no request may fail at the client, and the replica must come back by itself
#      (podman's restart policy, as compose's `restart:` and the kubelet do). Prints requests
#      sent, failed and retried, and the time until the killed replica was ready again.
#   8. stored geometry (issue 13): a second nginx from docker/nginx.conf in front of two of the
#      replicas runs the client loop of docs/API.md. An upload and renders by `ref` with
#      `X-Lightcast-Affinity` all reach one replica (each render 200); requests without the
#      header reach both; a key that hashes to the other replica gets 422 unknown_ref there, and
#      the loop (upload with that key, render again) makes it 200.
# Each step prints its time. Needs root (podman rootful, apt-get). Leaves nothing running.
#   bash tools/container-smoke.sh
# Environment: LC_SMOKE_CACHE (default /var/cache/lightcast: the base tarball and podman's
# storage, so a second run reuses the image layer of installed packages while install-deps.sh is
# unchanged); LC_SMOKE_COLD=1 removes every stored image first and builds from nothing.
# (LC_*, not LIGHTCAST_*: lightcast-server refuses unknown LIGHTCAST_* variables.)
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD

cache=${LC_SMOKE_CACHE:-/var/cache/lightcast}
mkdir -p "$cache" 2>/dev/null || cache=$(mktemp -d)
work=$(mktemp -d /tmp/lightcast-smoke.XXXXXX)
image=localhost/lightcast:smoke

# Podman on these machines: runc (crun fails on the hybrid cgroup hierarchy), cgroupfs, file
# events, absolute storage paths; `run` needs the ulimits spelled out.
podman_cmd=(podman --root "$cache/podman/root" --runroot /run/lightcast-podman
  --runtime runc --cgroup-manager cgroupfs --events-backend file)
run_limits=(--ulimit "nofile=$(ulimit -Hn):$(ulimit -Hn)" --ulimit nproc=32768:32768)
pm() { "${podman_cmd[@]}" "$@"; }
# `podman run` with a HEALTHCHECK wants systemd for the check's timer and logs an error without
# it; the checks here are run with `podman healthcheck run`, so those two lines are dropped.
pm_run() { "${podman_cmd[@]}" run "$@" 2> >(grep -v 'unable to get systemd connection' >&2); }

containers=()
pids=()
cleanup() {
  set +e
  for c in "${containers[@]}"; do pm rm -f -t 0 "$c" >/dev/null 2>&1; done
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  rm -rf "$work"
}
trap cleanup EXIT

step_start=0
step() {
  step_start=$(date +%s.%N)
  echo "== container-smoke: $*"
}
step_done() {
  printf '   %.1f s\n' "$(echo "$(date +%s.%N) - $step_start" | bc)"
}
fail() {
  echo "container-smoke: FAILED: $*" >&2
  exit 1
}

# A free TCP port on 127.0.0.1 (the kernel's choice; nothing else binds it in between here).
free_port() {
  /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'
}

# Waits until `podman healthcheck run` passes (the image's HEALTHCHECK command), at most 30 s.
wait_healthy() {
  local name=$1
  for _ in $(seq 1 150); do
    if pm healthcheck run "$name" >/dev/null 2>&1; then return 0; fi
    [ "$(pm inspect -f '{{.State.Running}}' "$name" 2>/dev/null)" = true ] || {
      pm logs "$name" >&2 || true
      fail "$name stopped before it was healthy"
    }
    sleep 0.2
  done
  pm logs "$name" >&2 || true
  fail "$name not healthy after 30 s"
}

# Debian's nginx with docker/nginx.conf as it is, except what docker/nginx-upstreams.sh changes:
# each `server lightcast:8080 ...;` line (one per upstream block) becomes one line per replica on
# 127.0.0.1 with the same parameters, and nginx listens on 127.0.0.1:<port>. Its JSON access log
# is <dir>/access.log. Waits (at most 5 s) until it answers.
start_nginx() {  # dir, listen port, replica ports...
  local dir=$1 port=$2 addrs=() p
  shift 2
  for p in "$@"; do addrs+=("127.0.0.1:$p"); done
  mkdir -p "$dir"
  sh docker/nginx-upstreams.sh docker/nginx.conf "127.0.0.1:$port" "${addrs[@]}" > "$dir/nginx.conf" ||
    fail "docker/nginx-upstreams.sh"
  nginx -t -p "$dir" -c "$dir/nginx.conf" -g "pid $dir/nginx.pid; error_log $dir/error.log;" 2>&1 |
    tail -1
  nginx -p "$dir" -c "$dir/nginx.conf" \
    -g "pid $dir/nginx.pid; error_log $dir/error.log; daemon off;" > "$dir/access.log" 2>&1 &
  pids+=($!)
  for _ in $(seq 1 50); do curl -s -o /dev/null "http://127.0.0.1:$port/v1/health" && return 0; sleep 0.1; done
  fail "nginx on port $port does not answer"
}

step "install podman runc debootstrap nginx bc"
need=()
for p in podman runc debootstrap nginx-light bc curl pngcheck; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}"
fi
# Installing nginx starts its default site where an init system runs; this test runs its own.
step_done

step "base image debian:bookworm-slim from debootstrap"
rootfs_tar=$cache/debian-bookworm-minbase.tar
if [ ! -s "$rootfs_tar" ]; then
  # The mirror this machine's apt uses (the first URIs of its sources), never a hard-coded host.
  sources=/etc/apt/sources.list.d/debian.sources
  mirror=$(awk '/^URIs:/ {print $2; exit}' "$sources" 2>/dev/null || true)
  [ -n "$mirror" ] || mirror=$(awk '$1 == "deb" {print $2; exit}' /etc/apt/sources.list)
  [ -n "$mirror" ] || fail "no Debian mirror found in $sources or /etc/apt/sources.list"
  rootfs=$work/rootfs
  debootstrap --variant=minbase bookworm "$rootfs" "$mirror" > "$work/debootstrap.log" 2>&1 ||
    { tail -20 "$work/debootstrap.log" >&2; fail "debootstrap"; }
  # The same sources as this machine (bookworm, -updates, -security), in deb822 like the
  # official image; then what makes the official image "slim": no docs, man pages or locales.
  if [ -f "$sources" ]; then
    cp "$sources" "$rootfs/etc/apt/sources.list.d/debian.sources"
    rm -f "$rootfs/etc/apt/sources.list"
  fi
  cat > "$rootfs/etc/dpkg/dpkg.cfg.d/slim" <<'EOF'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/info/*
path-exclude /usr/share/locale/*
path-include /usr/share/locale/locale.alias
EOF
  cat > "$rootfs/etc/apt/apt.conf.d/docker-clean" <<'EOF'
DPkg::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
APT::Update::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
Dir::Cache::pkgcache ""; Dir::Cache::srcpkgcache "";
EOF
  find "$rootfs/usr/share/doc" -mindepth 2 ! -name copyright -delete 2>/dev/null || true
  find "$rootfs/usr/share/locale" -mindepth 1 -maxdepth 1 ! -name locale.alias -exec rm -rf {} +
  rm -rf "$rootfs"/usr/share/man/* "$rootfs"/usr/share/info/* "$rootfs"/var/cache/apt/archives/*.deb \
    "$rootfs"/var/lib/apt/lists/* "$rootfs"/var/cache/debconf/*-old "$rootfs"/var/log/*.log
  tar -C "$rootfs" --numeric-owner -cf "$rootfs_tar.tmp" . && mv "$rootfs_tar.tmp" "$rootfs_tar"
  rm -rf "$rootfs"
fi
if [ "${LC_SMOKE_COLD:-0}" = 1 ]; then
  pm rmi -a -f >/dev/null 2>&1 || true
fi
# Imported once: a new import would be a new image and throw away the build's layer cache.
if ! pm image exists docker.io/library/debian:bookworm-slim; then
  pm import "$rootfs_tar" docker.io/library/debian:bookworm-slim >/dev/null
fi
step_done

step "podman build docker/Dockerfile"
build_start=$(date +%s)
pm build --pull=never --format docker --network host -f docker/Dockerfile -t "$image" . \
  > "$work/build.log" 2>&1 || { tail -40 "$work/build.log" >&2; fail "podman build"; }
grep 'runtime packages:' "$work/build.log" | tail -1 || true
echo "   image build: $(($(date +%s) - build_start)) s"
# Each build leaves its previous stage images untagged; those a day old go (the layer cache of
# an unchanged package list goes with them once a day, which costs one package install).
pm image prune -f --filter until=24h >/dev/null 2>&1 || true
size=$(pm image inspect -f '{{.Size}}' "$image")
echo "   runtime image size: $((size / 1000000)) MB ($size bytes)"
pm image inspect -f 'user={{.Config.User}} entrypoint={{.Config.Entrypoint}} healthcheck={{.Config.Healthcheck.Test}}' "$image"
# The runtime stage must carry no compiler and no -dev package.
if pm_run --rm "${run_limits[@]}" --entrypoint /usr/bin/dpkg-query "$image" -W -f '${Package}\n' |
  grep -E -e '-dev$' -e '^(gcc|g\+\+|cpp|clang)(-[0-9]+)?$' -e '^build-essential$'; then
  fail "the runtime image contains build packages (above)"
fi
step_done

step "run the image, render examples/lit-sphere.json with curl"
port=$(free_port)
pm_run -d --name lightcast-smoke "${run_limits[@]}" -p "127.0.0.1:$port:8080" "$image" >/dev/null
containers+=(lightcast-smoke)
wait_healthy lightcast-smoke
[ "$(pm exec lightcast-smoke id -u)" != 0 ] || fail "the server runs as root"
curl -sS --fail-with-body -o "$work/sphere.png" -H 'Content-Type: application/json' \
  --data-binary @examples/lit-sphere.json "http://127.0.0.1:$port/v1/render" ||
  fail "render through the container"
pngcheck "$work/sphere.png"
curl -sS --fail "http://127.0.0.1:$port/v1/ready" >/dev/null || fail "/v1/ready"
step_done

step "the playground page from the container in headless Chromium, SIGTERM"
curl -sS --fail -o "$work/index.html" "http://127.0.0.1:$port/" || fail "GET / (the playground)"
bash tools/browser-deps.sh "$repo/build/release/npm" >/dev/null
node tests/browser/playground_test.mjs --npm "$repo/build/release/npm" \
  --url "http://127.0.0.1:$port" --work "$repo/build/release/container-playground" ||
  fail "the playground page from the container"
pm kill --signal TERM lightcast-smoke >/dev/null
code=$(timeout 40 "${podman_cmd[@]}" wait lightcast-smoke) || fail "no exit 40 s after SIGTERM"
[ "$code" = 0 ] || { pm logs lightcast-smoke >&2; fail "exit code $code after SIGTERM"; }
echo "   exit code after SIGTERM: $code"
step_done

step "bad configuration is refused with a clear log line"
bad_config() {  # name, env assignment, text the log must contain
  local name=$1 env=$2 want=$3
  pm run --name "$name" "${run_limits[@]}" -e "$env" "$image" > "$work/$name.log" 2>&1 &&
    fail "$env: the container started and exited 0"
  containers+=("$name")
  local code
  code=$(pm inspect -f '{{.State.ExitCode}}' "$name")
  [ "$code" != 0 ] || fail "$env: exit code 0"
  grep -q -- "$want" "$work/$name.log" || { cat "$work/$name.log" >&2; fail "$env: no log line naming $want"; }
  echo "   $env -> exit $code: $(grep -m1 -- "$want" "$work/$name.log")"
}
bad_config lightcast-bad-port LIGHTCAST_PORT=70000 LIGHTCAST_PORT
bad_config lightcast-bad-name LIGHTCAST_WROKERS=2 LIGHTCAST_WROKERS
step_done

step "nginx (docker/nginx.conf) in front of 3 replicas: spread, and a replica killed mid-request"
# The replicas: the image, on the host's network (the rewritten upstream names 127.0.0.1).
replica_ports=()
for i in 1 2 3; do
  p=$(free_port)
  replica_ports+=("$p")
  pm_run -d --name "lightcast-replica-$i" "${run_limits[@]}" --network host --restart always \
    -e LIGHTCAST_HOST=127.0.0.1 -e LIGHTCAST_PORT="$p" "$image" >/dev/null
  containers+=("lightcast-replica-$i")
done
for i in 1 2 3; do wait_healthy "lightcast-replica-$i"; done
lb_port=$(free_port)
start_nginx "$work/nginx" "$lb_port" "${replica_ports[@]}"

# 12 renders, 3 at a time: least_conn gives each replica its share.
: > "$work/codes"
for round in 1 2 3 4; do
  curls=()
  for j in 1 2 3; do
    curl -s -o /dev/null -w '%{http_code}\n' -H 'Content-Type: application/json' \
      --data-binary @examples/lit-sphere.json "http://127.0.0.1:$lb_port/v1/render" >> "$work/codes" &
    curls+=($!)
  done
  wait "${curls[@]}" || true
done
[ "$(grep -c '^200$' "$work/codes")" = 12 ] || { cat "$work/codes"; fail "not every render through nginx was 200"; }
# nginx's access log (JSON, docker/nginx.conf's format) names the upstream of each request.
served=$(grep '"uri":"/v1/render"' "$work/nginx/access.log" | sed -n 's/.*"upstream":"\([^"]*\)".*/\1/p' | sort | uniq -c)
echo "$served" | sed 's/^/   requests per replica: /'
[ "$(echo "$served" | wc -l)" = 3 ] || fail "renders did not reach all 3 replicas"

# A render slow enough to be killed in the middle: the sphere at 2048x2048, 4 samples.
/usr/bin/python3 - examples/lit-sphere.json "$work/slow.json" <<'EOF'
import json, sys
scene = json.load(open(sys.argv[1]))
scene.setdefault("image", {}).update({"width": 2048, "height": 2048, "samples": 4})
json.dump(scene, open(sys.argv[2], "w"))
EOF
: > "$work/slow-codes"
curls=()
for j in 1 2 3; do
  curl -s -o "$work/slow-$j.png" -w '%{http_code}\n' -H 'Content-Type: application/json' \
    --data-binary @"$work/slow.json" "http://127.0.0.1:$lb_port/v1/render" >> "$work/slow-codes" &
  curls+=($!)
done
# Kill replica 2 while it is computing one of them: wait (up to 20 s) until its /metrics shows a
# request in flight, rather than guessing how long nginx and the replica take to get there.
busy=""
for _ in $(seq 1 200); do
  if curl -s "http://127.0.0.1:${replica_ports[1]}/metrics" |
    grep -Eq '^lightcast_requests_in_flight [1-9]'; then busy=yes; break; fi
  sleep 0.1
done
[ -n "$busy" ] || fail "replica 2 never had a render in flight (least_conn gave it none of the three)"
pm kill --signal KILL lightcast-replica-2 >/dev/null
wait "${curls[@]}" || true
cat "$work/slow-codes" | tr '\n' ' ' | sed 's/^/   slow renders with replica 2 killed: /'; echo
[ "$(grep -c '^200$' "$work/slow-codes")" = 3 ] || fail "a render was lost when a replica was killed"
for j in 1 2 3; do pngcheck -q "$work/slow-$j.png" || fail "slow render $j is not a PNG"; done
cmp -s "$work/slow-1.png" "$work/slow-2.png" && cmp -s "$work/slow-1.png" "$work/slow-3.png" ||
  fail "the retried render differs from the others"
retried=$(grep '"uri":"/v1/render"' "$work/nginx/access.log" | grep -c '"upstream":"[^"]*, ' || true)
echo "   requests nginx retried on another replica: $retried"
[ "$retried" -ge 1 ] || fail "no request was retried on another replica"
# And after the kill: everything still answers.
for j in 1 2 3 4 5 6; do
  code=$(curl -s -o /dev/null -w '%{http_code}' -H 'Content-Type: application/json' \
    --data-binary @examples/lit-sphere.json "http://127.0.0.1:$lb_port/v1/render")
  [ "$code" = 200 ] || fail "render after the kill: $code"
done
echo "   6 renders after the kill: all 200"
step_done

step "faults survived: a replica SIGKILLed under load comes back, no request fails"
# `podman kill` counts as a stop by hand, which no restart policy undoes: replica 2 is started
# again, and the crash below is a SIGKILL of a replica's server process from outside.
pm start lightcast-replica-2 >/dev/null
wait_healthy lightcast-replica-2
for i in 1 2 3; do
  curl -sf "http://127.0.0.1:${replica_ports[$((i - 1))]}/v1/ready" >/dev/null || fail "replica $i not ready"
done
cat > "$work/post.lua" <<'EOF'
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
local f = assert(io.open(os.getenv("LC_BODY"), "rb"))
wrk.body = f:read("*a")
f:close()
EOF
log_lines=$(wc -l < "$work/nginx/access.log")
LC_BODY=examples/lit-sphere.json wrk -t 2 -c 6 -d 20s --latency -s "$work/post.lua" \
  "http://127.0.0.1:$lb_port/v1/render" > "$work/wrk.txt" 2>&1 &
wrk_pid=$!
pids+=("$wrk_pid")
sleep 6
victim_pid=$(pm inspect -f '{{.State.Pid}}' lightcast-replica-1)
[ "${victim_pid:-0}" -gt 1 ] || fail "no process id for replica 1"
kill -KILL "$victim_pid"
killed_at=$(date +%s.%N)
recovered=""
for _ in $(seq 1 300); do
  if curl -sf -o /dev/null "http://127.0.0.1:${replica_ports[0]}/v1/ready"; then
    recovered=$(echo "$(date +%s.%N) - $killed_at" | bc)
    break
  fi
  sleep 0.1
done
wait "$wrk_pid" || fail "wrk: $(cat "$work/wrk.txt")"
sed 's/^/   wrk: /' "$work/wrk.txt" | grep -E 'requests in|Socket errors|Non-2xx|Latency|99%' || true
[ -n "$recovered" ] || fail "replica 1 not ready 30 s after it was killed"
restarts=$(pm inspect -f '{{.RestartCount}}' lightcast-replica-1)
sent=$(sed -n 's/^ *\([0-9]*\) requests in.*/\1/p' "$work/wrk.txt")
non2xx=$(sed -n 's/^ *Non-2xx or 3xx responses: *\([0-9]*\).*/\1/p' "$work/wrk.txt")
socket_errors=$(sed -n 's/^ *Socket errors: *\(.*\)/\1/p' "$work/wrk.txt")
run_log=$(tail -n +"$((log_lines + 1))" "$work/nginx/access.log" | grep '"uri":"/v1/render"' || true)
retried=$(grep -c '"upstream":"[^"]*, ' <<<"$run_log" || true)
# nginx's own view: every status it logged (a 499 is wrk closing its connections at the end of
# the run, with requests in flight), and none may be a 5xx.
statuses=$(sed -n 's/.*"status":\([0-9]*\).*/\1/p' <<<"$run_log" | sort | uniq -c | tr -s ' ' | tr '\n' ',')
server_errors=$(grep -c '"status":5' <<<"$run_log" || true)
printf '   sent %s, failed at the client %s (non-2xx %s, socket errors: %s), retried by nginx %s\n' \
  "${sent:-?}" "${non2xx:-0}" "${non2xx:-0}" "${socket_errors:-none}" "$retried"
echo "   statuses in nginx's log (count status):${statuses%,}"
printf '   replica 1 ready again %.2f s after its SIGKILL (restarts: %s)\n' "$recovered" "$restarts"
[ "${sent:-0}" -gt 0 ] || fail "wrk sent nothing"
[ -z "$non2xx" ] || fail "$non2xx requests failed at the client"
[ -z "$socket_errors" ] || fail "socket errors at the client: $socket_errors"
[ "$server_errors" = 0 ] || fail "nginx answered $server_errors renders with a 5xx"
[ "$retried" -ge 1 ] || fail "no request was retried: the kill did not land in the load run"
[ "$restarts" -ge 1 ] || fail "podman did not restart replica 1"
step_done
step "stored geometry behind nginx, 2 replicas: X-Lightcast-Affinity and the client loop"
# Replicas 1 and 3 behind a second nginx (replica 1 came back from its SIGKILL above with an
# empty store; neither holds geometry: no step before uploads).
aff_lb=$(free_port)
start_nginx "$work/nginx-aff" "$aff_lb" "${replica_ports[0]}" "${replica_ports[2]}"
aff_log=$work/nginx-aff/access.log
lb=http://127.0.0.1:$aff_lb
# The geometry: a quad; the scene: the sphere example's camera and lights, the quad by ref.
/usr/bin/python3 - examples/lit-sphere.json "$work/mesh.json" "$work/scene-by-ref.template" <<'EOF'
import json, sys
mesh = {"mesh": {"positions": [-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0], "indices": [0, 1, 2, 0, 2, 3]}}
json.dump(mesh, open(sys.argv[2], "w"))
scene = json.load(open(sys.argv[1]))
scene["image"].update({"width": 128, "height": 128})
scene["objects"] = [{"name": "quad", "ref": "@ID@", "material": "red_plastic"}]
json.dump(scene, open(sys.argv[3], "w"))
EOF
# POSTs a JSON body through nginx with a fresh X-Request-Id, and the affinity header unless the
# key is "".
post() {  # path, body file, key; prints "<status> <request id> <body's first 300 bytes>"
  local rid=smoke-$RANDOM$RANDOM code
  local args=(-s -o "$work/answer" -w '%{http_code}' -H 'Content-Type: application/json'
    -H "X-Request-Id: $rid" --data-binary @"$2")
  [ -z "$3" ] || args+=(-H "X-Lightcast-Affinity: $3")
  code=$(curl "${args[@]}" "$lb$1") || code=000
  echo "$code $rid $(head -c 300 "$work/answer" | tr -d '\n' | tr -c '[:print:]' '.')"
}
# The replica that answered a request, from nginx's log line (waits up to 2 s for the line).
upstream_of() {  # request id
  local line
  for _ in $(seq 1 40); do
    line=$(grep "\"request_id\":\"$1\"" "$aff_log" || true)
    [ -z "$line" ] || { sed -n 's/.*"upstream":"\([^"]*\)".*/\1/p' <<<"$line"; return 0; }
    sleep 0.05
  done
  echo "(no log line for $1)"
}
key=smoke-quad  # the client's key for this model: known before the upload, sent every time
read -r code rid body <<<"$(post /v1/meshes "$work/mesh.json" "$key")"
[ "$code" = 201 ] || fail "upload through nginx: $code $body"
id=$(sed -n 's/.*"id":"\([0-9a-f]\{64\}\)".*/\1/p' <<<"$body")
[ -n "$id" ] || fail "no id in the upload's answer: $body"
home=$(upstream_of "$rid")
echo "   upload, X-Lightcast-Affinity: $key -> $code on $home, id ${id:0:16}..."
sed "s/@ID@/$id/" "$work/scene-by-ref.template" > "$work/scene-by-ref.json"
: > "$work/aff-codes"
for _ in 1 2 3 4 5 6; do
  read -r code rid body <<<"$(post /v1/render "$work/scene-by-ref.json" "$key")"
  echo "$code $(upstream_of "$rid")" >> "$work/aff-codes"
done
sort "$work/aff-codes" | uniq -c | sed 's/^ */   renders by ref, same key (count status replica): /'
[ "$(grep -c "^200 $home\$" "$work/aff-codes")" = 6 ] ||
  fail "not every render by ref with the key was 200 on $home"
# Without the header: least_conn over both (two at a time, so both are busy at once).
log_start=$(wc -l < "$aff_log")
for _ in 1 2 3 4; do
  curls=()
  for _ in 1 2; do
    curl -s -o /dev/null -H 'Content-Type: application/json' \
      --data-binary @examples/lit-sphere.json "$lb/v1/render" &
    curls+=($!)
  done
  wait "${curls[@]}" || true
done
spread=$(tail -n +"$((log_start + 1))" "$aff_log" | grep '"uri":"/v1/render"' |
  grep '"status":200' | sed -n 's/.*"upstream":"\([^"]*\)".*/\1/p' | sort | uniq -c)
echo "$spread" | sed 's/^ */   inline renders without the header (count replica): /'
[ "$(echo "$spread" | wc -l)" = 2 ] || fail "requests without the header did not reach both replicas"
# A key that hashes to the other replica: there GET /v1/meshes/<id> is 404 (it lacks the id).
other_key=""
for n in $(seq 1 32); do
  code=$(curl -s -o /dev/null -w '%{http_code}' -H "X-Lightcast-Affinity: smoke-key-$n" \
    "$lb/v1/meshes/$id")
  if [ "$code" = 404 ]; then other_key=smoke-key-$n; break; fi
done
[ -n "$other_key" ] || fail "32 keys all hashed to $home"
# The client loop with that key: render by ref -> 422 unknown_ref, upload, render again -> 200.
read -r code rid body <<<"$(post /v1/render "$work/scene-by-ref.json" "$other_key")"
other=$(upstream_of "$rid")
echo "   render by ref, X-Lightcast-Affinity: $other_key -> $code on $other: $body"
[ "$other" != "$home" ] || fail "$other_key reached $home"
{ [ "$code" = 422 ] && grep -q '"code":"unknown_ref"' <<<"$body" &&
  grep -q '"path":"/objects/0/ref"' <<<"$body"; } || fail "no 422 unknown_ref at /objects/0/ref"
read -r code rid body <<<"$(post /v1/meshes "$work/mesh.json" "$other_key")"
[ "$code" = 201 ] && [ "$(upstream_of "$rid")" = "$other" ] ||
  fail "upload with $other_key: $code on $(upstream_of "$rid")"
grep -q "\"id\":\"$id\"" <<<"$body" || fail "the same mesh has another id on $other: $body"
read -r code rid body <<<"$(post /v1/render "$work/scene-by-ref.json" "$other_key")"
echo "   the loop: upload with $other_key -> 201 on $other (same id), render again -> $code" \
  "on $(upstream_of "$rid")"
[ "$code" = 200 ] && [ "$(upstream_of "$rid")" = "$other" ] ||
  fail "render after the upload: $code $body"
step_done

echo "container-smoke: all passed"
