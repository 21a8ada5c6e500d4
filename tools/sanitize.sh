#!/usr/bin/env bash
# Builds and tests one sanitizer preset (clang 16, tools/install-deps.sh installs it):
#   bash tools/sanitize.sh asan   ASan+UBSan: every test but the container and soak tests,
#                                 the fuzz targets' regression replay among them
#   bash tools/sanitize.sh tsan   TSan: the server's tests (its units, and the real binary
#                                 over HTTP), suppressions in tools/sanitizers/tsan.supp
# A finding fails the test that made it (halt_on_error); the report is in ctest's output.
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:?usage: $0 asan|tsan}"
case "$preset" in asan | tsan) ;; *) echo "usage: $0 asan|tsan" >&2; exit 2 ;; esac
# Stack traces with function, file and line: the sanitizers run `llvm-symbolizer` from PATH, and
# Debian's /usr/bin/llvm-symbolizer points into llvm-14, which is not installed; llvm-16's is.
if [ -x /usr/bin/llvm-symbolizer-16 ]; then
  symbolizer_dir="$PWD/build/symbolizer"
  mkdir -p "$symbolizer_dir"
  ln -sf /usr/bin/llvm-symbolizer-16 "$symbolizer_dir/llvm-symbolizer"
  export PATH="$symbolizer_dir:$PATH"
fi
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j"$(nproc)"
ctest --preset "$preset" -j"$(nproc)"
