#!/usr/bin/env bash
# Installs the Debian 12 packages lightcast needs to build, test and benchmark.
# Idempotent: packages already present are left alone; apt is only run when something is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ninja-build
  libembree-dev libtbb-dev libopenimageio-dev libglm-dev
  nlohmann-json3-dev libsimdjson-dev libcpp-httplib-dev libmuparser-dev libhwy-dev
  zlib1g-dev libgtest-dev libgmock-dev libbenchmark-dev pngcheck
  libosmesa6-dev
  prometheus-cpp-dev libxxhash-dev curl wrk
  python3-jsonschema
  libtinyobjloader-dev libtinygltf-dev glmark2-data
)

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
