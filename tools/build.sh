#!/usr/bin/env bash
# Installs what is missing and builds lightcast (Release, the "release" CMake preset).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j"$(nproc)"
