#!/usr/bin/env bash
# Builds the libFuzzer targets (build preset `fuzz`, in the `asan` build: clang 16, ASan+UBSan)
# and runs each for SECONDS (default 60) from its committed seed corpus (fuzz/corpus/<target>/)
# with its dictionary (fuzz/dict/<target>.dict), FUZZ_PARALLEL targets at a time (default: the
# cores). New interesting inputs go to a scratch folder, never into the committed corpus; a crash,
# a hang (-timeout=10) or a blow-up (-rss_limit_mb=2048) leaves its input in the scratch folder's
# artifacts and makes the script fail. Prints, per target, the executions, cov and ft of
# libFuzzer's final stats.
#   bash tools/fuzz.sh [SECONDS] [TARGET...]       e.g. bash tools/fuzz.sh 300 obj ply
# Environment: FUZZ_SCRATCH (default build/fuzz-scratch), FUZZ_JOBS (build jobs, default: the
# cores), FUZZ_PARALLEL, FUZZ_FLAGS (more libFuzzer flags, e.g. "-runs=10000000").
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${1:-60}"
shift || true
all=(scene_json obj ply stl gltf glb base64 multipart request)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
scratch="${FUZZ_SCRATCH:-build/fuzz-scratch}"
parallel="${FUZZ_PARALLEL:-$(nproc)}"

cmake --preset asan >/dev/null
cmake --build --preset fuzz -j"${FUZZ_JOBS:-$(nproc)}"

# Stack traces with function, file and line: the sanitizers run `llvm-symbolizer` from PATH, and
# Debian's /usr/bin/llvm-symbolizer points into llvm-14, which is not installed; llvm-16's is.
if [ -x /usr/bin/llvm-symbolizer-16 ]; then
  symbolizer_dir="$PWD/build/symbolizer"
  mkdir -p "$symbolizer_dir"
  ln -sf /usr/bin/llvm-symbolizer-16 "$symbolizer_dir/llvm-symbolizer"
  export PATH="$symbolizer_dir:$PATH"
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0:abort_on_error=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

# One target: its run, then its summary line in $scratch/<target>/summary (and exit 1 on failure).
run_target() {
  local t=$1
  local binary="build/asan/fuzz/${t}_fuzz"
  [ -x "$binary" ] || { echo "fuzz.sh: no target $t" >&2; return 2; }
  mkdir -p "$scratch/$t/corpus" "$scratch/$t/artifacts"
  local log="$scratch/$t/fuzz.log"
  echo "== $t: ${seconds} s (log: $log)"
  # multipart: the in-process server's threads keep allocations across inputs, so libFuzzer's
  # per-input leak check would run every input twice (LeakSanitizer still checks at exit).
  local extra=()
  [ "$t" != multipart ] || extra=(-detect_leaks=0)
  local rc=0
  # The scratch corpus first: libFuzzer writes new inputs into the first folder only.
  # shellcheck disable=SC2086
  "$binary" "$scratch/$t/corpus" "fuzz/corpus/$t" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -dict="fuzz/dict/$t.dict" \
    -print_final_stats=1 -artifact_prefix="$scratch/$t/artifacts/" "${extra[@]}" ${FUZZ_FLAGS:-} \
    >"$log" 2>&1 || rc=$?
  local execs status cov ft line
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  status=$(grep -E '^#[0-9]+.*cov: [0-9]+ ft: [0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.*cov: \([0-9]*\).*/\1/p' <<<"$status")
  ft=$(sed -n 's/.*ft: \([0-9]*\).*/\1/p' <<<"$status")
  line=$(printf '%-10s executions %-10s cov %-6s ft %-6s' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}")
  if [ "$rc" -ne 0 ]; then
    line+="  FAILED (exit $rc): $(ls "$scratch/$t/artifacts" | tr '\n' ' ')"
    grep -E 'ERROR: |SUMMARY: |lightcast fuzz: |runtime error' "$log" | head -5 >&2 || true
  fi
  echo "$line" > "$scratch/$t/summary"
  echo "$line"
  [ "$rc" -eq 0 ]
}

pids=()
names=()
failed=()
for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$parallel" ]; do wait -n || true; done
  run_target "$t" &
  pids+=($!)
  names+=("$t")
done
summary=()
for i in "${!pids[@]}"; do
  wait "${pids[$i]}" || failed+=("${names[$i]}")
  summary+=("$(cat "$scratch/${names[$i]}/summary" 2>/dev/null || echo "${names[$i]} no summary")")
done

echo
echo "fuzz summary (${seconds} s each):"
printf '  %s\n' "${summary[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: failing inputs in $scratch/<target>/artifacts/ for: ${failed[*]}" >&2
  echo "  (minimise with <binary> -minimize_crash=1 -runs=10000 <input>; keep it in" >&2
  echo "   fuzz/regressions/<target>/ once fixed)" >&2
  exit 1
fi
