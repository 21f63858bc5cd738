#!/usr/bin/env bash
# Load benchmark of `fieldtune serve` with wrk (Debian package wrk), all from one run:
#   GET /health req/s (the ceiling), GET /model req/s (cached model), durable POST /trials req/s with p50/p99 at
#   32 connections (refit included), and the rate of one-row-per-transaction durable SQLite inserts (WAL,
#   synchronous=FULL, same disk) as the baseline; and the work queue's POST /studies/{id}/runs:claim claims/s at the
#   same 32 connections, each claim by a new client (so each takes a new run: one durable write, like a trial) on a
#   study of CLAIM_RUNS planned runs, printed next to POST /trials as their ratio (no budget). Trials are posted for the bench study's planned runs (replicates at
#   the design points, as in the field); with all-distinct free settings the refit is O(n) per commit instead. Budget (issue 3, 2-core machine): /model >= 70 % of /health,
#   trials/s >= plain inserts/s, p99 < 20 ms.
# Usage: tests/bench/load_bench.sh PATH/TO/fieldtune [seconds per phase, default 10]. Exit 1 when over budget.
set -euo pipefail

FIELDTUNE=${1:?usage: load_bench.sh PATH/TO/fieldtune [seconds]}
SECONDS_PER_PHASE=${2:-10}
CONNECTIONS=32
THREADS=2
BASELINE_ROWS=${BASELINE_ROWS:-1000}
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
read -r FIRST_RUN LAST_RUN CLAIM_STUDY < <(python3 - "$BASE" "$TOKEN" "$DATA" "$CLAIM_RUNS" <<'PY'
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
# The claim study: a custom design of distinct settings on a grid inside the region.
n = int(claim_runs)
grid = [{"omega": 2.62 + 0.77 * (i % 100) / 99, "theta": 140 + 30 * ((i // 100) % 100) / 99, "lM": 49.0}
        for i in range(n)]
queue = call("POST", "/studies", dict(study, name="queue", design={"type": "custom", "runs": grid}))
print(min(r["id"] for r in bench["runs"]), max(r["id"] for r in bench["runs"]), queue["id"])
PY
)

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


rps() { grep -o 'Requests/sec: *[0-9.]*' | awk '{print $2}'; }
run_wrk() { wrk -t"$THREADS" -c"$CONNECTIONS" -d"${SECONDS_PER_PHASE}s" "$@"; }

echo "== fieldtune load benchmark: $CONNECTIONS connections, $THREADS wrk threads, ${SECONDS_PER_PHASE}s per phase =="
HEALTH_OUT=$(run_wrk "$BASE/health")
HEALTH=$(echo "$HEALTH_OUT" | rps)
MODEL_OUT=$(run_wrk -H "$AUTH" "$BASE/studies/1/model?response=success")
MODEL=$(echo "$MODEL_OUT" | rps)
POST_OUT=$(run_wrk -H "$AUTH" -H "Content-Type: application/json" -s "$WORK/post.lua" "$BASE/studies/2/trials" -- "$FIRST_RUN" "$LAST_RUN")
POST=$(echo "$POST_OUT" | rps)
P50=$(echo "$POST_OUT" | grep -o 'p50_ms=[0-9.]*' | cut -d= -f2)
P99=$(echo "$POST_OUT" | grep -o 'p99_ms=[0-9.]*' | cut -d= -f2)
NON2XX=$(echo "$POST_OUT" | grep -o 'non2xx=[0-9]*' | cut -d= -f2)
STORED=$(curl -s -H "$AUTH" "$BASE/metrics" | awk '/^fieldtune_trials_stored_total/ {print $2}')
COMMITS=$(curl -s -H "$AUTH" "$BASE/metrics" | awk '/^fieldtune_commits_total/ {print $2}')
REFIT_SUM=$(curl -s -H "$AUTH" "$BASE/metrics" | awk '/^fieldtune_refit_duration_seconds_sum/ {print $2}')
REFITS=$(curl -s -H "$AUTH" "$BASE/metrics" | awk '/^fieldtune_refits_total/ {print $2}')
CLAIM_OUT=$(run_wrk -H "$AUTH" -H "Content-Type: application/json" -s "$WORK/post.lua" "$BASE/studies/$CLAIM_STUDY/runs:claim" -- claim)
CLAIMS=$(echo "$CLAIM_OUT" | rps)
CLAIM_P50=$(echo "$CLAIM_OUT" | grep -o 'p50_ms=[0-9.]*' | cut -d= -f2)
CLAIM_P99=$(echo "$CLAIM_OUT" | grep -o 'p99_ms=[0-9.]*' | cut -d= -f2)
CLAIM_NON2XX=$(echo "$CLAIM_OUT" | grep -o 'non2xx=[0-9]*' | cut -d= -f2)
CLAIMED=$(curl -s -H "$AUTH" "$BASE/metrics" | awk '/^fieldtune_run_claims_total/ {print $2}')
ADDED=$(curl -s -H "$AUTH" "$BASE/studies/$CLAIM_STUDY/runs" | python3 -c 'import json,sys; print(sum(r["source"] == "added" for r in json.load(sys.stdin)["runs"]))')

# Baseline: one row per transaction, durable, in the same folder (same disk), with the sqlite3 shell.
BASELINE_DB="$WORK/data/baseline.db"
{
  echo "PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL;"
  echo "CREATE TABLE t (id INTEGER PRIMARY KEY, study_id INTEGER, settings TEXT, responses TEXT, client_id TEXT UNIQUE) STRICT;"
  for i in $(seq "$BASELINE_ROWS"); do
    echo "INSERT INTO t (study_id, settings, responses, client_id) VALUES (1, '[3.0,150.0,45.0]', '{\"success\":50.0}', 'c$i');"
  done
} > "$WORK/baseline.sql"
T0=$(date +%s.%N)
sqlite3 "$BASELINE_DB" < "$WORK/baseline.sql" > /dev/null
T1=$(date +%s.%N)
BASELINE=$(python3 -c "print(round($BASELINE_ROWS / ($T1 - $T0), 1))")

python3 - "$HEALTH" "$MODEL" "$POST" "$P50" "$P99" "$BASELINE" "$NON2XX" "$STORED" "$COMMITS" "$REFITS" "$REFIT_SUM" \
  "$CLAIMS" "$CLAIM_P50" "$CLAIM_P99" "$CLAIM_NON2XX" "$CLAIMED" "$ADDED" "$CLAIM_RUNS" <<'PY'
import sys
health, model, post, p50, p99, baseline = map(float, sys.argv[1:7])
non2xx, stored, commits, refits = (int(float(x)) for x in sys.argv[7:11])
refit_sum = float(sys.argv[11])
claims, claim_p50, claim_p99 = map(float, sys.argv[12:15])
claim_non2xx, claimed, added, claim_runs = (int(float(x)) for x in sys.argv[15:19])
print(f"GET  /health                 {health:10.1f} req/s   (ceiling)")
print(f"GET  /model                  {model:10.1f} req/s   ({100 * model / health:.1f} % of /health; budget >= 70 %)")
print(f"POST /trials (durable)       {post:10.1f} req/s   p50 {p50:.2f} ms  p99 {p99:.2f} ms (budget < 20 ms); "
      f"non-2xx {non2xx}")
print(f"plain SQLite insert, 1 row/transaction, WAL + synchronous=FULL: {baseline:10.1f} rows/s (budget: trials >= this)")
print(f"trials stored {stored} in {commits} commits ({stored / max(commits, 1):.1f} per commit); "
      f"{refits} refits, mean {1000 * refit_sum / max(refits, 1):.2f} ms")
print(f"POST /runs:claim (durable)   {claims:10.1f} req/s   p50 {claim_p50:.2f} ms  p99 {claim_p99:.2f} ms; "
      f"non-2xx {claim_non2xx}; {claimed} claims of {claim_runs} planned runs, {added} suggestions adopted")
print(f"claims / trials: {claims / post:.2f} (each a new run held by a new client; a trial also refits the model)")
ok = model >= 0.7 * health and post >= baseline and p99 < 20 and non2xx == 0
checks = [("model >= 70% health", model >= 0.7 * health), ("trials >= plain inserts", post >= baseline),
          ("p99 < 20 ms", p99 < 20), ("no errors", non2xx == 0)]
print("budget: " + ", ".join(f"{name} {'PASS' if good else 'FAIL'}" for name, good in checks))
sys.exit(0 if ok else 1)
PY
