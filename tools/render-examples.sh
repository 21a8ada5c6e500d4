#!/usr/bin/env bash
# Renders every scene in examples/ to docs/images/ (the pictures in the README).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/release/cli/lightcast
[ -x "$bin" ] || bash tools/build.sh
mkdir -p docs/images
for scene in examples/*.json; do
  name=$(basename "$scene" .json)
  # examples/NAME.parts: the model files the scene names as parts, NAME=FILE a line.
  parts=()
  if [ -f "examples/$name.parts" ]; then
    while read -r part; do [ -n "$part" ] && parts+=(--part "$part"); done < "examples/$name.parts"
  fi
  "$bin" render "$scene" -o "docs/images/$name.png" "${parts[@]}"
  echo "docs/images/$name.png"
done
