#!/usr/bin/env bash
# Set up, build, and run every test: the Release build's tests (unit, CLI, server, exhaustion,
# soak, the fuzz regressions, and the conformance tests against Mesa's OpenGL); the container
# image and its replicas behind nginx (one killed under load); the tests under ASan+UBSan and the
# server's under TSan; and every fuzz target for a minute. ctest's summary line comes last.
# Each part alone: README, Tests (docs/TESTING.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
# The container image built from docker/Dockerfile as it is, run, rendered through, stopped; the
# nginx load-balancer config in front of three replicas, one SIGKILLed under load.
bash tools/container-smoke.sh
bash tools/sanitize.sh asan
bash tools/sanitize.sh tsan
# From the committed corpus, both cores at once: ~5 minutes.
bash tools/fuzz.sh 60
ctest --preset release -j"$(nproc)"
