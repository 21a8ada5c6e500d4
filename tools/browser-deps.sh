#!/usr/bin/env bash
# Installs the test-only npm packages (tests/browser/package.json, versions pinned by its
# package-lock.json: the Khronos glTF Validator, three.js, puppeteer-core) into a build folder:
#   bash tools/browser-deps.sh [DIR]        default DIR: build/release/npm
# Idempotent: nothing is fetched when DIR already holds the packages of the committed lock.
# ctest runs it as the fixture of the browser tests (tests/browser/CMakeLists.txt). Needs node
# and npm; the tests need Debian's chromium too (tools/install-deps.sh installs both).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
dir="${1:-$root/build/release/npm}"
src="$root/tests/browser"
mkdir -p "$dir"
if [ -f "$dir/package-lock.json" ] && cmp -s "$src/package-lock.json" "$dir/.installed-lock" \
  && [ -d "$dir/node_modules" ]; then
  exit 0
fi
cp "$src/package.json" "$src/package-lock.json" "$dir/"
# puppeteer-core downloads no browser; the tests drive /usr/bin/chromium.
npm ci --prefix "$dir" --no-audit --no-fund --ignore-scripts --loglevel=error
cp "$src/package-lock.json" "$dir/.installed-lock"
