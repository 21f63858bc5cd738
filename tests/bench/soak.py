"""Soak benchmark: the real `fieldtune serve` at a steady submission rate (default 20 trials/s for 600 s) plus reads,
printing the server's memory (VmRSS from /proc/<pid>/status) and the latency p50/p99 of writes and reads in the
first and the last window (a minute each by default), and their ratios end/start.

Trials are posted for the study's planned runs in turn (replicates at the design points, as in the field), each with
a client_id. A field station runs one study after another: every --trials-per-study trials (default 60, a long season)
the load moves to the next study, so the database keeps growing (12000 trials over 200 studies in 10 minutes) while each
study's model document stays the size it has in the field. --trials-per-study 0 keeps everything in one study; its
/model carries no per-run diagnostics (those come with ?include=diagnostics), so its document stays the same size as trials accumulate.
Reads, on the study being written, cycle GET /model, GET /trials?after=<cursor> (incremental) and, every 10th,
GET /optimum. Latency is the time to the whole answer (the client's JSON parsing is not counted).

The trials stay in the live model (the store is append-only), so part of the growth is the data itself, not a leak.
To tell the two apart, a fresh server is then started on the same database and given the same load for a short
check phase: the memory that data needs. Exit 1 when the soaked server's end RSS is over
MEMORY_GROWTH_FACTOR * (that fresh RSS) + MEMORY_NOISE_MB (growth beyond the data and noise), on any non-2xx answer
or transport failure, or when a posted trial is not stored; 2 on bad usage. The growth against the start of the
soak is printed beside it with the same factor (it includes the data).

Usage: soak.py --binary PATH/fieldtune [--seconds 600] [--rate 20] [--read-rate 5] [--window 60] [--check 30]
              [--trials-per-study 60]
"""
import argparse
import json
import os
import random
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "reliability"))
from reliability_support import Client, Server, STUDY, RESPONSE_KEY, once_json, remove_files, start  # noqa: E402

MEMORY_GROWTH_FACTOR = 1.5   # end RSS over the baseline beyond which memory grows "beyond noise"...
MEMORY_NOISE_MB = 10.0       # ...plus this allowance (allocator arenas, SQLite page caches)
WRITER_THREADS = 2           # threads sharing the submission schedule, so one slow write does not stall it
SERVER_THREADS = 16
SAMPLE_INTERVAL_S = 1.0


def rss_mb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS")


def percentile(values, q):
    if not values:
        return float("nan")
    s = sorted(values)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


class Phase:
    """One server under the steady load for `seconds`: latencies and RSS samples, by time since the phase began."""

    def __init__(self, args, port, pid, studies, seconds, first_k):
        self.args, self.port, self.pid, self.studies = args, port, pid, studies  # studies: [(id, planned runs)]
        self.seconds, self.first_k = seconds, first_k  # first_k: index of this phase's first submission
        self.lock = threading.Lock()
        self.writes, self.reads, self.rss = [], [], []  # (t, latency s) / (t, MB)
        self.errors = []
        self.late = 0  # submissions started more than a second after their slot

    def error(self, what):
        with self.lock:
            self.errors.append(what)

    def writer(self, w, t0, stop):
        client = Client(self.port, role="field")
        rng = random.Random(self.first_k + w)
        k = w
        try:
            while not stop.is_set() and k < self.seconds * self.args.rate:
                delay = t0 + k / self.args.rate - time.monotonic()
                if delay > 0:
                    stop.wait(delay)
                elif delay < -1:
                    with self.lock:
                        self.late += 1
                sid, runs = self.study_of(self.first_k + k)
                run = runs[k % len(runs)]
                body = {"run_id": run["id"], "responses": {RESPONSE_KEY: round(rng.uniform(30, 70), 2)},
                        "client_id": f"soak-{self.first_k + k}"}
                a = time.monotonic()
                status, out = client.request("POST", f"/studies/{sid}/trials", body)
                b = time.monotonic()
                if status != 201:
                    self.error(("POST trials", status, out[:300]))
                with self.lock:
                    self.writes.append((a - t0, b - a))
                k += WRITER_THREADS
        except Exception as e:  # noqa: BLE001 - a transport failure is a failure of the soak
            self.error(("writer", repr(e)))
        finally:
            client.close()

    def study_of(self, submission):
        per_study = self.args.trials_per_study or 10**12
        return self.studies[min(len(self.studies) - 1, submission // per_study)]

    def reader(self, t0, stop):
        client = Client(self.port, role="read")
        cursors, k = {}, 0  # study id -> cursor of its incremental listing
        try:
            while not stop.is_set() and k < self.seconds * self.args.read_rate:
                delay = t0 + k / self.args.read_rate - time.monotonic()
                if delay > 0:
                    stop.wait(delay)
                sid, _ = self.study_of(self.first_k + int((time.monotonic() - t0) * self.args.rate))
                path = [f"/studies/{sid}/model", f"/studies/{sid}/trials?after={cursors.get(sid, 0)}"][k % 2]
                if k % 10 == 9:
                    path = f"/studies/{sid}/optimum"
                k += 1
                a = time.monotonic()
                status, out = client.request("GET", path)
                b = time.monotonic()
                if status != 200:
                    self.error(("GET " + path, status, out[:300]))
                elif "trials?" in path:
                    cursors[sid] = json.loads(out)["cursor"]
                with self.lock:
                    self.reads.append((a - t0, b - a))
        except Exception as e:  # noqa: BLE001
            self.error(("reader", repr(e)))
        finally:
            client.close()

    def sampler(self, t0, stop):
        while not stop.wait(SAMPLE_INTERVAL_S):
            with self.lock:
                self.rss.append((time.monotonic() - t0, rss_mb(self.pid)))

    def run(self):
        stop = threading.Event()
        t0 = time.monotonic()
        load = [threading.Thread(target=self.writer, args=(w, t0, stop)) for w in range(WRITER_THREADS)]
        load.append(threading.Thread(target=self.reader, args=(t0, stop)))
        sampler = threading.Thread(target=self.sampler, args=(t0, stop))
        for t in load + [sampler]:
            t.start()
        try:
            for t in load:
                t.join()
        finally:
            stop.set()
            sampler.join()
        return self

    def window(self, lo, hi):
        def values(series):
            return [v for t, v in series if lo <= t < hi]
        rss, writes, reads = values(self.rss), values(self.writes), values(self.reads)
        return {"rss": percentile(rss, 0.5), "rss_max": max(rss) if rss else float("nan"),
                "w50": percentile(writes, 0.5) * 1e3, "w99": percentile(writes, 0.99) * 1e3,
                "r50": percentile(reads, 0.5) * 1e3, "r99": percentile(reads, 0.99) * 1e3,
                "writes": len(writes), "reads": len(reads)}


def stored_trials(port, studies):
    total = 0
    for sid, _ in studies:
        status, listed = once_json(port, "GET", f"/studies/{sid}/trials?after=0", role="read")
        if status != 200:
            raise RuntimeError(f"GET trials: {status}")
        total += len(listed["trials"])
    return total


def create_studies(port, count):
    studies = []
    for i in range(count):
        status, study = once_json(port, "POST", "/studies", dict(STUDY, name=f"soak {i + 1}"))
        if status != 201:
            raise RuntimeError(f"POST /studies: {status}")
        studies.append((study["id"], study["runs"]))
    return studies


def soak(args):
    server = start(Server(args.binary, extra_args=["--threads", str(SERVER_THREADS)]))
    try:
        submissions = (args.seconds + args.check) * args.rate + 2 * WRITER_THREADS
        count = 1 if not args.trials_per_study else int(submissions // args.trials_per_study) + 1
        studies = create_studies(server.port, count)
        main = Phase(args, server.port, server.proc.pid, studies, args.seconds, 0).run()
    finally:
        main_exit = server.stop()
    # The same data in a fresh process, under the same load (its RSS after load: what the data needs), going on
    # where the soak stopped.
    fresh_server = start(Server(args.binary, db=server.db, extra_args=["--threads", str(SERVER_THREADS)]))
    try:
        fresh = Phase(args, fresh_server.port, fresh_server.proc.pid, studies, args.check,
                      len(main.writes) + WRITER_THREADS).run()
        stored = stored_trials(fresh_server.port, studies)
    finally:
        fresh_exit = fresh_server.stop()
        remove_files(server, fresh_server)
    return report(args, main, fresh, stored, (main_exit, fresh_exit))


def report(args, main, fresh, stored, exit_codes):
    w = args.window
    rows = [(f"first {0:.0f}-{w:.0f} s", main.window(0, w)),
            (f"last {args.seconds - w:.0f}-{args.seconds:.0f} s", main.window(args.seconds - w, args.seconds)),
            (f"fresh, same data", fresh.window(args.check / 2, args.check))]
    errors = main.errors + fresh.errors
    per_study = f"{args.trials_per_study} trials per study" if args.trials_per_study else "one study"
    print(f"soak: {args.seconds:.0f} s at {args.rate:g} trials/s + {args.read_rate:g} reads/s ({per_study}); "
          f"{len(main.writes)} "
          f"trials posted ({len(main.writes) / args.seconds:.2f}/s achieved, {main.late} late by > 1 s), "
          f"{len(main.reads)} reads; then {args.check:g} s of the same load on a fresh server on the same database; "
          f"{stored} trials stored, {len(errors)} errors, server exit codes {exit_codes}")
    print(f"{'window':<20}{'RSS MB':>8}{'RSS max':>9}{'write p50':>11}{'write p99':>11}{'read p50':>11}"
          f"{'read p99':>11}{'writes':>8}{'reads':>7}")
    for name, r in rows:
        print(f"{name:<20}{r['rss']:>8.1f}{r['rss_max']:>9.1f}{r['w50']:>9.2f}ms{r['w99']:>9.2f}ms{r['r50']:>9.2f}ms"
              f"{r['r99']:>9.2f}ms{r['writes']:>8}{r['reads']:>7}")
    (_, s), (_, e), (_, f) = rows
    print(f"{'ratio end/start':<20}{e['rss'] / s['rss']:>8.2f}{'':>9}{e['w50'] / s['w50']:>11.2f}"
          f"{e['w99'] / s['w99']:>11.2f}{e['r50'] / s['r50']:>11.2f}{e['r99'] / s['r99']:>11.2f}")
    with_data = MEMORY_GROWTH_FACTOR * s["rss"] + MEMORY_NOISE_MB
    beyond_data = MEMORY_GROWTH_FACTOR * f["rss"] + MEMORY_NOISE_MB
    ok_memory = e["rss"] <= beyond_data
    print(f"memory against the start (includes the data): end {e['rss']:.1f} MB vs {MEMORY_GROWTH_FACTOR} x "
          f"{s['rss']:.1f} + {MEMORY_NOISE_MB:g} = {with_data:.1f} MB: {'within' if e['rss'] <= with_data else 'over'}"
          f"; {(e['rss'] - s['rss']) * 1024 / max(1, stored):.2f} KB per stored trial")
    print(f"memory beyond the data: end {e['rss']:.1f} MB vs {MEMORY_GROWTH_FACTOR} x fresh {f['rss']:.1f} + "
          f"{MEMORY_NOISE_MB:g} = {beyond_data:.1f} MB: {'ok' if ok_memory else 'OVER'} "
          f"(soaked / fresh = {e['rss'] / f['rss']:.2f})")
    for err in errors[:10]:
        print("error:", err)
    ok = ok_memory and not errors and exit_codes == (0, 0) and stored == len(main.writes) + len(fresh.writes)
    print("soak:", "ok" if ok else "FAILED")
    return 0 if ok else 1


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--binary", required=True)
    parser.add_argument("--seconds", type=float, default=600)
    parser.add_argument("--rate", type=float, default=20, help="trial submissions per second")
    parser.add_argument("--read-rate", type=float, default=5, help="reads per second")
    parser.add_argument("--trials-per-study", type=int, default=60, help="trials before the load moves to the next "
                        "study (0: one study for the whole soak)")
    parser.add_argument("--window", type=float, default=None, help="seconds of the first/last window (default: "
                        "60, or a third of --seconds when shorter)")
    parser.add_argument("--check", type=float, default=None, help="seconds of the fresh-server check phase "
                        "(default: the window, at most 30)")
    args = parser.parse_args()
    if args.window is None:
        args.window = min(60.0, args.seconds / 3)
    if args.check is None:
        args.check = min(30.0, args.window)
    if (args.seconds <= 0 or args.rate <= 0 or args.read_rate <= 0 or args.check <= 0 or args.trials_per_study < 0
            or not 0 < args.window <= args.seconds / 2):
        parser.error("--seconds, --rate, --read-rate, --check must be positive and --window at most half of --seconds")
    return soak(args)


if __name__ == "__main__":
    sys.exit(main())
