#!/usr/bin/env bash
# Soaks the Release build's lightcast-server: twice its capacity in concurrent clients for N
# minutes (default 10) with renders, per-vertex answers, validations, every bad input of
# tests/bad-input, slow uploads and oversized bodies; fails on a 5xx other than 503/504, a
# dropped answer, a p99 small render over 2 s, RSS growth over 5% after warm-up, or descriptors
# that do not come back. CI runs the one-minute version (ctest -R soak).
#   bash tools/soak.sh [MINUTES]
set -euo pipefail
cd "$(dirname "$0")/.."
minutes=${1:-10}
server=build/release/server/lightcast-server
[ -x "$server" ] || bash tools/build.sh
exec /usr/bin/python3 tests/server/soak.py "$server" --seconds "$((minutes * 60))"
