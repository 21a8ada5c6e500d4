#!/usr/bin/env bash
# Installs the Debian 12 packages lightcast needs to build, test and benchmark.
# Idempotent: packages already present are left alone; apt is only run when something is missing.
#   bash tools/install-deps.sh               everything: build, tests, benchmarks, Mesa conformance,
#                                            the sanitizer and fuzz builds (clang 16)
#   bash tools/install-deps.sh --build-only  only what the build needs with
#     -DLIGHTCAST_BUILD_TESTS=OFF -DLIGHTCAST_BUILD_BENCH=OFF -DLIGHTCAST_MESA_TESTS=OFF
#     (the container image's build stage, docker/Dockerfile)
set -euo pipefail

packages=(
  build-essential cmake pkg-config ninja-build
  libembree-dev libtbb-dev libopenimageio-dev libglm-dev
  nlohmann-json3-dev libsimdjson-dev libcpp-httplib-dev libmuparser-dev libhwy-dev
  zlib1g-dev libssl-dev libwebp-dev
  prometheus-cpp-dev libxxhash-dev
  libtinyobjloader-dev libtinygltf-dev
)
test_packages=(
  libgtest-dev libgmock-dev libbenchmark-dev pngcheck apngdis
  libosmesa6-dev
  python3-yaml python3-kubernetes python3-jsonschema python3-brotli
  curl wrk glmark2-data assimp-utils
  clang-16 libclang-rt-16-dev libfuzzer-16-dev llvm-16
  chromium
)
# tests/browser (the glTF Validator, three.js) run in node; Debian's unless one is installed.
command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 || test_packages+=(nodejs npm)

case "${1:-}" in
  "") packages+=("${test_packages[@]}") ;;
  --build-only) ;;
  *) echo "usage: $0 [--build-only]" >&2; exit 2 ;;
esac

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "installing: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
