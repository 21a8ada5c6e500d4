#!/usr/bin/env bash
# Renders every scene in examples/ to docs/images/ (the pictures in the README).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/release/cli/lightcast
[ -x "$bin" ] || bash tools/build.sh
mkdir -p docs/images
for scene in examples/*.json; do
  name=$(basename "$scene" .json)
  "$bin" render "$scene" -o "docs/images/$name.png"
  echo "docs/images/$name.png"
done
