#!/usr/bin/env bash
# Runs the analysis benchmark and the statsmodels baseline on the same data and prints ours / statsmodels.
# Usage: tests/bench/run.sh BUILD_DIR   (e.g. build/release). Other *_bench programs in the folder run too.
set -euo pipefail
build_dir="${1:-build/release}"
here="$(cd "$(dirname "$0")" && pwd)"
bench_dir="$build_dir/tests/bench"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

for program in "$bench_dir"/*_bench; do
  [ -x "$program" ] || continue
  case "$(basename "$program")" in analysis_bench|refit_bench) continue ;; esac
  echo "== $(basename "$program")"
  "$program"
done

echo "== refit_bench (the live refit after one new trial, n = 100 vs 100,000 trials already in the study)"
"$bench_dir/refit_bench" --benchmark_repetitions=3 --benchmark_out="$out/refit.json" --benchmark_out_format=json
/usr/bin/python3 - "$out/refit.json" <<'PY'
import json, sys
best = {}
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    if b.get("run_type") == "aggregate":
        continue
    name = b.get("run_name", b["name"])
    best[name] = min(best.get(name, float("inf")), b["cpu_time"])  # microseconds
for k in (3, 8):
    small, large = best[f"BM_LiveRefit/{k}/100"], best[f"BM_LiveRefit/{k}/100000"]
    ratio = large / small
    print(f"live refit k={k}: n=100 {small:.1f} us, n=100000 {large:.1f} us CPU, ratio {ratio:.2f}"
          f"  (budget <= 2: {'ok' if ratio <= 2 else 'OVER'})")
PY

echo "== analysis_bench"
# Five repetitions; the best one is compared, as the statsmodels baseline reports its best of several runs.
"$bench_dir/analysis_bench" --benchmark_repetitions=5 --benchmark_out="$out/ours.json" --benchmark_out_format=json
echo "== statsmodels baseline (plain QR fit + Type III ANOVA, same matrix)"
/usr/bin/python3 "$here/statsmodels_baseline.py" | tee "$out/statsmodels.txt"

/usr/bin/python3 - "$out/ours.json" "$out/statsmodels.txt" <<'PY'
import json, sys
ours = {}
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    if b.get("run_type") == "aggregate":
        continue
    name = b.get("run_name", b["name"])
    if name not in ours or b["real_time"] < ours[name]["real_time"]:
        ours[name] = b  # the best repetition
sm = dict(line.split() for line in open(sys.argv[2]) if line.startswith("statsmodels_") and len(line.split()) == 2)
scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
def seconds(name, key):
    b = ours[name]
    return b[key] * scale[b["time_unit"]]
for kind, key in (("cpu", "cpu_time"), ("wall", "real_time")):
    refit = seconds("BM_IncrementalRefit", key)
    print(f"incremental refit (n=100k, k=8, 45 terms), {kind}: {refit * 1e3:.3f} ms"
          f"  (budget < 1 ms: {'ok' if refit < 1e-3 else 'OVER'})")
seed = seconds("BM_AnalyzeSeed", "cpu_time")
sm_seed = float(sm["statsmodels_seed_cpu_seconds"])
print(f"seed analysis (17 runs, everything), cpu: ours {seed * 1e6:.1f} us / statsmodels fit + Type III ANOVA "
      f"{sm_seed * 1e6:.1f} us = {seed / sm_seed:.3f}  (budget <= 0.1: {'ok' if seed <= 0.1 * sm_seed else 'OVER'})")
full = ours["BM_AnalyzeFromScratch/1"]
print(f"cross-check on the same data: ours r2={full.get('r2', float('nan')):.9f} intercept={full.get('intercept', float('nan')):.9f}"
      " (statsmodels' line above)")
print("(wall times include waiting for the CPU on a shared machine; cpu times compare the work done)")
for name, what in (("BM_AnalyzeFromScratch/0", "fit + ANOVA + fit statistics"),
                   ("BM_AnalyzeFromScratch/1", "everything (diagnostics, fit summary)")):
    for kind, key, smkey in (("cpu", "cpu_time", "statsmodels_cpu_seconds"), ("wall", "real_time", "statsmodels_wall_seconds")):
        t = seconds(name, key)
        ratio = t / float(sm[smkey])
        print(f"full analysis n=100k k=8, {what}, {kind}: ours {t:.3f} s / statsmodels {float(sm[smkey]):.3f} s"
              f" = {ratio:.3f}  (budget < 0.2: {'ok' if ratio < 0.2 else 'OVER'})")
PY

echo "== load_bench (wrk against the real fieldtune serve; baseline: one-row-per-transaction durable SQLite inserts)"
bash "$here/load_bench.sh" "$build_dir/server/fieldtune"

echo "== soak (${SOAK_SECONDS:-600} s at 20 trials/s + reads against the real fieldtune serve: memory and latency, start vs end)"
python3 "$here/soak.py" --binary "$build_dir/server/fieldtune" --seconds "${SOAK_SECONDS:-600}"
