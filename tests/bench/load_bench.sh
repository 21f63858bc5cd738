#!/usr/bin/env bash
# Load benchmark of `fieldtune serve` with wrk (Debian package wrk), all from one run, each figure beside its baseline:
#   GET /health req/s (the ceiling) and GET /model req/s (pre-rendered body); durable POST /trials req/s with p50/p99
#   at 32 connections on a study already holding >= 25 000 trials (imported first), the refit mean over that phase,
#   against the rate of one-row-per-transaction durable SQLite inserts (WAL, synchronous=FULL, same disk, measured
#   just before and after that phase); one client posting one trial at a time (p50) against the mean one-row durable
#   transaction measured just before and after it; GET /optimum and
#   GET /suggestions?count=1 p50 on a cached model version. Trials are posted for the bench study's planned runs
#   (replicates at the design points, as in the field). Budget (issue 18, 2-core machine): /model >= 90 % of /health,
#   trials/s >= plain inserts/s, p99 < 20 ms, sequential p50 <= one-row transaction + 0.3 ms, optimum and
#   suggestions p50 < 1 ms. And the work queue: POST /studies/{id}/runs:claim claims/s at the same 32 connections,
#   each claim by a new client (so each takes a new run: one durable write, like a trial) on a study of CLAIM_RUNS
#   planned runs, printed next to POST /trials as their ratio (no budget).
# Usage: tests/bench/load_bench.sh PATH/TO/fieldtune [seconds per phase, default 10]. Exit 1 when over budget.
set -euo pipefail

FIELDTUNE=${1:?usage: load_bench.sh PATH/TO/fieldtune [seconds]}
SECONDS_PER_PHASE=${2:-10}
CONNECTIONS=32
THREADS=2
BASELINE_ROWS=${BASELINE_ROWS:-1000}
PRELOAD_TRIALS=${PRELOAD_TRIALS:-27000}  # in the POST study before the measured phase (imports of 9000 rows)
CLAIM_RUNS=${CLAIM_RUNS:-10000}  # planned runs of the claim study: more than the claims of one phase
HERE=$(cd "$(dirname "$0")" && pwd)
DATA="$HERE/../data/tea_bbd_midpoint.csv"
for tool in wrk curl sqlite3 python3; do
  command -v "$tool" >/dev/null || { echo "load_bench: $tool is missing (scripts/install-deps.sh bench)" >&2; exit 2; }
done

WORK=$(mktemp -d)
SERVER_PID=""
cleanup() {
  if [ -n "$SERVER_PID" ]; then kill -TERM "$SERVER_PID" 2>/dev/null || true; wait "$SERVER_PID" 2>/dev/null || true; fi
  rm -rf "$WORK"
}
trap cleanup EXIT

TOKEN="bench-admin-token-0123456789"
printf 'admin bench %s\n' "$TOKEN" > "$WORK/tokens.txt"
"$FIELDTUNE" serve --db "$WORK/data/bench.db" --port 0 --tokens "$WORK/tokens.txt" --threads 64 > "$WORK/server.out" 2>&1 &
SERVER_PID=$!
for _ in $(seq 100); do
  PORT=$(grep -o 'http://127.0.0.1:[0-9]*' "$WORK/server.out" | head -1 | cut -d: -f3 || true)
  [ -n "${PORT:-}" ] && break
  sleep 0.1
done
[ -n "${PORT:-}" ] || { echo "load_bench: server did not start" >&2; cat "$WORK/server.out" >&2; exit 2; }
BASE="http://127.0.0.1:$PORT/api/v1"
AUTH="Authorization: Bearer $TOKEN"

# The seed study with its 17 results (for /model), and a second study that receives the benchmark's trials.
read -r FIRST_RUN LAST_RUN FIELD_FIRST FIELD_LAST CLAIM_STUDY < <(python3 - "$BASE" "$TOKEN" "$DATA" "$CLAIM_RUNS" <<'PY'
import csv, json, sys, urllib.request
base, token, data, claim_runs = sys.argv[1:5]
def call(method, path, body):
    req = urllib.request.Request(base + path, data=json.dumps(body).encode(), method=method,
                                 headers={"Authorization": "Bearer " + token, "Content-Type": "application/json"})
    return json.load(urllib.request.urlopen(req))
study = {"name": "seed", "factors": [{"key": "omega", "low": 2.62, "high": 3.39},
         {"key": "theta", "low": 140, "high": 170}, {"key": "lM", "low": 40, "high": 58}],
         "responses": [{"key": "success", "min_value": 0, "max_value": 100}],
         "design": {"type": "box_behnken", "centre_points": 5}}
seed = call("POST", "/studies", study)
rows = [r for r in csv.DictReader(l for l in open(data) if not l.startswith("#"))]
used = set()
for run in seed["runs"]:
    s = run["settings"]
    i = next(i for i, r in enumerate(rows) if i not in used and all(abs(float(r[k]) - s[k]) < 1e-9 for k in s))
    used.add(i)
    call("POST", f"/studies/{seed['id']}/trials", {"run_id": run["id"], "responses": {"success": float(rows[i]["success"])}})
bench = call("POST", "/studies", dict(study, name="bench"))
field = call("POST", "/studies", dict(study, name="sequential"))
for run in field["runs"]:  # a field-sized study for the one-client phase: the seed's 17 results
    call("POST", f"/studies/{field['id']}/trials", {"run_id": run["id"], "responses": {"success": 50.0}})
# The claim study (4): a custom design of distinct settings on a grid inside the region.
grid = [{"omega": 2.62 + 0.77 * (i % 100) / 99, "theta": 140 + 30 * ((i // 100) % 100) / 99, "lM": 49.0}
        for i in range(int(claim_runs))]
queue = call("POST", "/studies", dict(study, name="queue", design={"type": "custom", "runs": grid}))
print(min(r["id"] for r in bench["runs"]), max(r["id"] for r in bench["runs"]),
      min(r["id"] for r in field["runs"]), max(r["id"] for r in field["runs"]), queue["id"])
PY
)
# The bench study (2) gets PRELOAD_TRIALS results for its planned runs by CSV import (std order, cycling).
python3 - "$BASE" "$TOKEN" "$PRELOAD_TRIALS" <<'PY'
import sys, urllib.request
base, token, total = sys.argv[1], sys.argv[2], int(sys.argv[3])
done = 0
while done < total:
    rows = min(9000, total - done)
    body = "std,success\n" + "".join(f"{(done + i) % 17 + 1},{30 + (done + i) * 7 % 40}\n" for i in range(rows))
    req = urllib.request.Request(base + "/studies/2/import", data=body.encode(), method="POST",
                                 headers={"Authorization": "Bearer " + token, "Content-Type": "text/csv"})
    urllib.request.urlopen(req).read()
    done += rows
PY

cat > "$WORK/post.lua" <<'LUA'
-- Field-like load: each request is a result for one of the bench study's planned runs (cycling; replicates pile up
-- at the design points as in a season), with a unique client_id (thread id + counter) and a varying value.
local counter = 0
local id = 0
local first_run, last_run = 1, 1
local threads = {}
function setup(thread)
  thread:set("id", #threads + 1)
  table.insert(threads, thread)
end
local claim = false  -- args "claim": the work-queue load instead (each request a claim by a new client)
function init(args)
  id = tonumber(wrk.thread:get("id")) or 0
  claim = args[1] == "claim"
  first_run, last_run = tonumber(args[1]) or 1, tonumber(args[2]) or 1
  math.randomseed(id * 7919)
end
function request()
  counter = counter + 1
  if claim then
    return wrk.format("POST", nil, nil, string.format('{"client":"q%d-%d","lease_seconds":3600}', id, counter))
  end
  local run = first_run + (counter * 7 + id) % (last_run - first_run + 1)
  local body = string.format('{"run_id":%d,"responses":{"success":%.1f},"client_id":"b%d-%d"}',
    run, 30 + math.random() * 40, id, counter)
  return wrk.format("POST", nil, nil, body)
end
function done(summary, latency, requests)
  io.write(string.format("LUA p50_ms=%.3f p99_ms=%.3f non2xx=%d\n", latency:percentile(50) / 1000,
    latency:percentile(99) / 1000, summary.errors.status))
end
LUA

cat > "$WORK/p50.lua" <<'LUA'
function done(summary, latency, requests)
  io.write(string.format("LUA p50_ms=%.3f p99_ms=%.3f non2xx=%d\n", latency:percentile(50) / 1000,
    latency:percentile(99) / 1000, summary.errors.status))
end
LUA

metric() { curl -s -H "$AUTH" "$BASE/metrics" | awk -v m="$1" '$1 == m {print $2}'; }
lua_field() { grep -o "$1=[0-9.]*" | cut -d= -f2; }
rps() { grep -o 'Requests/sec: *[0-9.]*' | awk '{print $2}'; }
run_wrk() { wrk -t"$THREADS" -c"$CONNECTIONS" -d"${SECONDS_PER_PHASE}s" "$@"; }

# Baseline: one row per transaction, durable, in the same folder (same disk), with the sqlite3 shell. It is measured
# in quarters of BASELINE_ROWS that bracket the phases it is compared with (one before and one after the 32-connection
# POST phase, one before and one after the one-client phase): the disk's fsync time drifts on a shared machine, and a
# baseline taken minutes away from its phase compared the two under different disks.
BASELINE_DB="$WORK/data/baseline.db"
sqlite3 "$BASELINE_DB" "PRAGMA journal_mode=WAL; CREATE TABLE t (id INTEGER PRIMARY KEY, study_id INTEGER, settings TEXT, responses TEXT, client_id TEXT UNIQUE) STRICT;" > /dev/null
# baseline_quarter K: runs quarter K (0..3) of BASELINE_ROWS one-row durable transactions; prints their wall time in
# seconds. (Called in $(...), a subshell: the quarter number keeps the rows' client ids apart.)
baseline_quarter() {
  local rows=$((BASELINE_ROWS / 4)) sql="$WORK/baseline.sql"
  local first=$(( $1 * rows ))
  {
    echo "PRAGMA synchronous=FULL;"
    for i in $(seq "$rows"); do
      echo "INSERT INTO t (study_id, settings, responses, client_id) VALUES (1, '[3.0,150.0,45.0]', '{\"success\":50.0}', 'c$((first + i))');"
    done
  } > "$sql"
  local t0 t1
  t0=$(date +%s.%N)
  sqlite3 "$BASELINE_DB" < "$sql" > /dev/null
  t1=$(date +%s.%N)
  python3 -c "print($t1 - $t0)"
}

echo "== fieldtune load benchmark: $CONNECTIONS connections, $THREADS wrk threads, ${SECONDS_PER_PHASE}s per phase =="
# /health and /model in PAIRS alternating short phases (the same total time as one phase each), their rates from
# the summed requests: on a shared machine the ceiling drifts by 10-15 % between two 10-second phases, and alternating
# gives both endpoints the same drift instead of one of them all of it.
PAIRS=5
PAIR_SECONDS=$(( (SECONDS_PER_PHASE + PAIRS - 1) / PAIRS ))
requests() { grep -o '[0-9]* requests in' | awk '{print $1}'; }
HEALTH_REQUESTS=0; MODEL_REQUESTS=0; PAIR_RATIOS=""
for _ in $(seq "$PAIRS"); do
  h=$(wrk -t"$THREADS" -c"$CONNECTIONS" -d"${PAIR_SECONDS}s" "$BASE/health" | requests)
  m=$(wrk -t"$THREADS" -c"$CONNECTIONS" -d"${PAIR_SECONDS}s" -H "$AUTH" "$BASE/studies/1/model?response=success" | requests)
  HEALTH_REQUESTS=$((HEALTH_REQUESTS + h)); MODEL_REQUESTS=$((MODEL_REQUESTS + m))
  PAIR_RATIOS="$PAIR_RATIOS $(python3 -c "print(round(100 * $m / $h, 1))")"
done
HEALTH=$(python3 -c "print($HEALTH_REQUESTS / ($PAIRS * $PAIR_SECONDS))")
MODEL=$(python3 -c "print($MODEL_REQUESTS / ($PAIRS * $PAIR_SECONDS))")
STORED0=$(metric fieldtune_trials_stored_total); COMMITS0=$(metric fieldtune_commits_total)
REFIT_SUM0=$(metric fieldtune_refit_duration_seconds_sum); REFITS0=$(metric fieldtune_refits_total)
STUDY_N0=$(curl -s -H "$AUTH" "$BASE/studies/2/model" | python3 -c "import json,sys; print(json.load(sys.stdin)['n'])")
BASE_A=$(baseline_quarter 0)
POST_OUT=$(run_wrk -H "$AUTH" -H "Content-Type: application/json" -s "$WORK/post.lua" "$BASE/studies/2/trials" -- "$FIRST_RUN" "$LAST_RUN")
BASE_B=$(baseline_quarter 1)
POST=$(echo "$POST_OUT" | rps)
P50=$(echo "$POST_OUT" | lua_field p50_ms)
P99=$(echo "$POST_OUT" | lua_field p99_ms)
NON2XX=$(echo "$POST_OUT" | lua_field non2xx)
STORED=$(python3 -c "print(int($(metric fieldtune_trials_stored_total) - $STORED0))")
COMMITS=$(python3 -c "print(int($(metric fieldtune_commits_total) - $COMMITS0))")
REFIT_SUM=$(python3 -c "print($(metric fieldtune_refit_duration_seconds_sum) - $REFIT_SUM0)")
REFITS=$(python3 -c "print(int($(metric fieldtune_refits_total) - $REFITS0))")

# The work queue at the same 32 connections: every claim by a new client takes the next free run of study 4.
CLAIMS0=$(metric fieldtune_run_claims_total)
CLAIM_OUT=$(run_wrk -H "$AUTH" -H "Content-Type: application/json" -s "$WORK/post.lua" "$BASE/studies/$CLAIM_STUDY/runs:claim" -- claim)
CLAIMS=$(echo "$CLAIM_OUT" | rps)
CLAIM_P50=$(echo "$CLAIM_OUT" | lua_field p50_ms)
CLAIM_P99=$(echo "$CLAIM_OUT" | lua_field p99_ms)
CLAIM_NON2XX=$(echo "$CLAIM_OUT" | lua_field non2xx)
CLAIMED=$(python3 -c "print(int($(metric fieldtune_run_claims_total) - $CLAIMS0))")
ADDED=$(curl -s -H "$AUTH" "$BASE/studies/$CLAIM_STUDY/runs" | python3 -c 'import json,sys; print(sum(r["source"] == "added" for r in json.load(sys.stdin)["runs"]))')

# One client, one trial at a time, on the field-sized study 3 (durable, refit included).
BASE_C=$(baseline_quarter 2)
SEQ_OUT=$(wrk -t1 -c1 -d"${SECONDS_PER_PHASE}s" -H "$AUTH" -H "Content-Type: application/json" -s "$WORK/post.lua" \
  "$BASE/studies/3/trials" -- "$FIELD_FIRST" "$FIELD_LAST")
BASE_D=$(baseline_quarter 3)
SEQ_P50=$(echo "$SEQ_OUT" | lua_field p50_ms)
NON2XX=$((NON2XX + $(echo "$SEQ_OUT" | lua_field non2xx)))

# /optimum and /suggestions of the seed study (a cached version: it does not change during the phase).
OPT_OUT=$(wrk -t1 -c1 -d"$(( (SECONDS_PER_PHASE + 1) / 2 ))s" -H "$AUTH" -s "$WORK/p50.lua" "$BASE/studies/1/optimum")
OPT_P50=$(echo "$OPT_OUT" | lua_field p50_ms)
SUG_OUT=$(wrk -t1 -c1 -d"$(( (SECONDS_PER_PHASE + 1) / 2 ))s" -H "$AUTH" -s "$WORK/p50.lua" "$BASE/studies/1/suggestions?count=1")
SUG_P50=$(echo "$SUG_OUT" | lua_field p50_ms)
NON2XX=$((NON2XX + $(echo "$OPT_OUT" | lua_field non2xx) + $(echo "$SUG_OUT" | lua_field non2xx)))

QUARTER_ROWS=$((BASELINE_ROWS / 4))
BASELINE=$(python3 -c "print(round(2 * $QUARTER_ROWS / ($BASE_A + $BASE_B), 1))")  # rows/s around the POST phase
SEQ_TX_MS=$(python3 -c "print(1000 * ($BASE_C + $BASE_D) / (2 * $QUARTER_ROWS))")  # ms each around the one-client phase

python3 - "$HEALTH" "$MODEL" "$POST" "$P50" "$P99" "$BASELINE" "$NON2XX" "$STORED" "$COMMITS" "$REFITS" "$REFIT_SUM" \
  "$STUDY_N0" "$SEQ_P50" "$OPT_P50" "$SUG_P50" "$CLAIMS" "$CLAIM_P50" "$CLAIM_P99" "$CLAIM_NON2XX" "$CLAIMED" \
  "$ADDED" "$CLAIM_RUNS" "$PAIR_RATIOS" "$SEQ_TX_MS" <<'PY'
import sys
health, model, post, p50, p99, baseline = map(float, sys.argv[1:7])
non2xx, stored, commits, refits = (int(float(x)) for x in sys.argv[7:11])
refit_sum = float(sys.argv[11])
study_n0 = int(sys.argv[12])
seq_p50, opt_p50, sug_p50 = map(float, sys.argv[13:16])
claims, claim_p50, claim_p99 = map(float, sys.argv[16:19])
claim_non2xx, claimed, added, claim_runs = (int(float(x)) for x in sys.argv[19:23])
pair_ratios = sys.argv[23]
seq_tx_ms = float(sys.argv[24])  # the one-row transaction around the one-client phase
tx_ms = 1000.0 / baseline  # the mean one-row durable transaction
print(f"GET  /health                 {health:10.1f} req/s   (ceiling)")
print(f"GET  /model                  {model:10.1f} req/s   ({100 * model / health:.1f} % of /health; budget >= 90 %;"
      f" per pair of phases:{pair_ratios} %)")
print(f"POST /trials (durable)       {post:10.1f} req/s   p50 {p50:.2f} ms  p99 {p99:.2f} ms (budget < 20 ms); "
      f"study at {study_n0} trials before the phase; non-2xx {non2xx}")
print(f"plain SQLite insert, 1 row/transaction, WAL + synchronous=FULL: {baseline:10.1f} rows/s = {tx_ms:.3f} ms each "
      f"around the POST phase (budget: trials/s >= this), {seq_tx_ms:.3f} ms each around the one-client phase")
print(f"trials stored {stored} in {commits} commits ({stored / max(commits, 1):.1f} per commit); "
      f"{refits} refits, mean {1000 * refit_sum / max(refits, 1):.3f} ms")
print(f"POST /trials, one client, one at a time: p50 {seq_p50:.3f} ms = one-row transaction + {seq_p50 - seq_tx_ms:.3f} ms "
      f"(budget + 0.3 ms)")
print(f"POST /runs:claim (durable)   {claims:10.1f} req/s   p50 {claim_p50:.2f} ms  p99 {claim_p99:.2f} ms; "
      f"non-2xx {claim_non2xx}; {claimed} claims of {claim_runs} planned runs, {added} suggestions adopted")
print(f"claims / trials: {claims / post:.2f} (each a new run held by a new client; a trial also refits the model)")
print(f"GET  /optimum p50 {opt_p50:.3f} ms, GET /suggestions?count=1 p50 {sug_p50:.3f} ms (cached version; budget < 1 ms)")
checks = [("model >= 90% health", model >= 0.9 * health), ("trials >= plain inserts", post >= baseline),
          ("p99 < 20 ms", p99 < 20), ("study >= 25000 trials", study_n0 >= 25000),
          ("sequential p50 <= tx + 0.3 ms", seq_p50 <= seq_tx_ms + 0.3),
          ("optimum p50 < 1 ms", opt_p50 < 1), ("suggestions p50 < 1 ms", sug_p50 < 1), ("no errors", non2xx == 0)]
ok = all(good for _, good in checks)
print("budget: " + ", ".join(f"{name} {'PASS' if good else 'FAIL'}" for name, good in checks))
sys.exit(0 if ok else 1)
PY
