#!/usr/bin/env bash
# Runs each libFuzzer target of a fuzz build (the "sanitize" preset: clang, ASan + UBSan, libFuzzer) for a bounded time from its seed corpus, then
# prints one summary line per target: executions, exec/s, coverage, corpus growth. New inputs go to
# BUILD_DIR/corpus/<target> (the committed seeds in tests/fuzz/corpus/ stay as they are); a crash, leak, timeout or
# sanitizer report leaves BUILD_DIR/artifacts/<target>-* and fails the run (exit 1) after every target ran.
# Usage: tests/fuzz/run.sh BUILD_DIR SECONDS_PER_TARGET
set -uo pipefail
build=${1:?usage: run.sh BUILD_DIR SECONDS}
seconds=${2:?usage: run.sh BUILD_DIR SECONDS}
here=$(cd "$(dirname "$0")" && pwd)
targets=(json_request_fuzz csv_import_fuzz)
# An input slower than this is a finding (a request that ties up a server thread).
timeout_s=${FUZZ_TIMEOUT:-20}

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=()
mkdir -p "$build/artifacts"
for target in "${targets[@]}"; do
  binary=$build/tests/fuzz/$target
  if [ ! -x "$binary" ]; then
    echo "fuzz: $binary is missing (build the sanitize preset first)" >&2
    exit 1
  fi
  work=$build/corpus/$target
  mkdir -p "$work"
  args=(-max_total_time="$seconds" -timeout="$timeout_s" -max_len=16384 -print_final_stats=1
        -artifact_prefix="$build/artifacts/$target-")
  [ -f "$here/$target.dict" ] && args+=(-dict="$here/$target.dict")
  log=$build/$target.log
  "$binary" "${args[@]}" "$work" "$here/corpus/$target" >"$log" 2>&1
  rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  added=$(sed -n 's/^stat::new_units_added: *//p' "$log")
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log")
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
  echo "fuzz $target: ${runs:-?} runs in ${seconds} s (${rate:-?} exec/s), ${cov:-cov: ?}," \
       "${added:-?} new inputs, peak RSS ${rss:-?} MB"
  if [ $rc -ne 0 ]; then
    echo "fuzz $target FAILED (exit $rc); log: $log; artifacts: $build/artifacts/$target-*" >&2
    grep -E -A40 '^==[0-9]+==ERROR|runtime error|fuzz invariant failed|ALARM|deadly signal|uncaught exception' \
      "$log" | head -80 >&2
    failed+=("$target")
  fi
done
[ ${#failed[@]} -eq 0 ] || { echo "fuzz: findings in ${failed[*]}" >&2; exit 1; }
