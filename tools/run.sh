#!/usr/bin/env bash
# The main job: set up, build, and light the example scene, writing its per-vertex colours.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
mkdir -p out
build/release/cli/lightcast vertex-colors examples/lit-sphere.json -o out/lit-sphere.colors.json
echo "wrote out/lit-sphere.colors.json ($(wc -c <out/lit-sphere.colors.json) bytes)"
