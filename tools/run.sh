#!/usr/bin/env bash
# The main job: set up, build, then light and render the example scene into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
mkdir -p out
build/release/cli/lightcast vertex-colors examples/lit-sphere.json -o out/lit-sphere.colors.json
build/release/cli/lightcast render examples/lit-sphere.json -o out/lit-sphere.png
echo "wrote out/lit-sphere.colors.json and out/lit-sphere.png"
