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
  [ "$(basename "$program")" = analysis_bench ] && continue
  echo "== $(basename "$program")"
  "$program"
done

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
