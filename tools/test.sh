#!/usr/bin/env bash
# Set up, build, and run every test (unit, CLI, and the conformance tests against Mesa's OpenGL).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
ctest --preset release -j"$(nproc)"
