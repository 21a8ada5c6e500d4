#!/usr/bin/env bash
# Set up, build, and run every test (unit, CLI, server, containers, and the conformance tests
# against Mesa's OpenGL). ctest's summary line comes last.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
# The container image built from docker/Dockerfile as it is, run, rendered through, stopped; and
# the nginx load-balancer config in front of three replicas (see README, Containers).
bash tools/container-smoke.sh
ctest --preset release -j"$(nproc)"
