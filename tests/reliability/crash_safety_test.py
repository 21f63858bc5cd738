"""Crash safety: concurrent trial submissions to the real `fieldtune serve`, SIGKILL at seeded random moments, restart
on the same SQLite database, retry of every unacknowledged submission with its client_id.

Asserts, with the numbers printed: every acknowledged trial is stored exactly once under the id it was acknowledged
with and with the values sent; every retried submission is stored once; no stored trial has an unknown client_id;
the model after the last restart equals `fieldtune analyze` run on the study's CSV export (the stored trials).

Usage: crash_safety_test.py --binary PATH/fieldtune [--kills 24] [--seed N]
"""
import csv
import json
import os
import random
import subprocess
import threading
import time
import unittest

from reliability_support import (Client, Server, create_study, kill, once, once_json, remove_files, run_unittests,
                                 start, trial_body, FACTORS, RESPONSE_KEY)

ARGS = None
MIN_KILLS = 20               # issue 6: at least 20 kills
WRITERS = 4                  # concurrent submitting threads
MIN_UP_S, MAX_UP_S = 0.05, 0.8  # the server is killed this long after it is up again (seeded uniform)
# The live model (incremental fit state, server/model_cache) against the CLI's full analysis of the exported CSV: the
# same least-squares problem solved two ways, so they agree to rounding; relative to max(1, |value|).
MODEL_REL_TOL = 1e-8
RETRY_SETTLE_TIMEOUT_S = 30  # the retries after a restart all get an answer within this


def close_enough(a, b, tol=MODEL_REL_TOL):
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


class Ledger:
    """What the clients know: every submission sent, which were acknowledged (2xx), which are still unanswered."""

    def __init__(self):
        self.lock = threading.Lock()
        self.sent = {}        # client_id -> body
        self.acked = {}       # client_id -> trial id of its first 2xx
        self.unacked = set()  # sent, no 2xx yet
        self.retried = {}     # client_id -> "replayed" (200: the lost attempt had committed) or "created" (201)
        self.errors = []      # any non-2xx answer (never expected)


def writer(port, ledger, sid, name, stop):
    """Submits new trials until the server dies (a transport error) or `stop` is set."""
    client = Client(port, role="field", timeout=10)
    seq = 0
    while not stop.is_set():
        cid = f"{name}-{seq}"
        seq += 1
        body = trial_body(cid)
        with ledger.lock:
            ledger.sent[cid] = body
            ledger.unacked.add(cid)
        try:
            status, trial = client.json("POST", f"/studies/{sid}/trials", body)
        except Exception:
            client.close()
            return  # killed: cid stays unacknowledged
        with ledger.lock:
            if status in (200, 201):
                ledger.acked[cid] = trial["id"]
                ledger.unacked.discard(cid)
            else:
                ledger.errors.append((cid, status, trial))
                stop.set()
        if status not in (200, 201):
            break
    client.close()


def retry_unacked(port, ledger, sid):
    client = Client(port, role="field", timeout=RETRY_SETTLE_TIMEOUT_S)
    with ledger.lock:
        pending = sorted(ledger.unacked)
    for cid in pending:
        status, trial = client.json("POST", f"/studies/{sid}/trials", ledger.sent[cid])
        with ledger.lock:
            if status not in (200, 201):
                ledger.errors.append((cid, status, trial))
                continue
            ledger.acked[cid] = trial["id"]
            ledger.unacked.discard(cid)
            ledger.retried[cid] = "replayed" if status == 200 else "created"
    client.close()


def stored_trials(port, sid):
    status, listed = once_json(port, "GET", f"/studies/{sid}/trials", role="read")
    if status != 200:
        raise AssertionError(f"GET trials: {status}")
    return listed["trials"]


def cli_analysis(binary, csv_text, folder):
    """`fieldtune analyze` on the export. The export's std column is empty for trials given by settings (no planned
    run) and analyze reads a std column as run numbers, so it is dropped; every other column is kept as exported."""
    rows = [r for r in csv.reader(csv_text.splitlines()) if r and not r[0].startswith("#")]  # label and unit rows
    drop = rows[0].index("std")
    path = os.path.join(folder, "export.csv")
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows([r[:drop] + r[drop + 1:] for r in rows])
    args = [binary, "analyze", path, "--response", RESPONSE_KEY, "--format", "json"]
    for fac in FACTORS:
        args += ["--factor", f"{fac['key']}:{fac['low']}:{fac['high']}"]
    done = subprocess.run(args, capture_output=True, text=True)
    if done.returncode != 0:
        raise AssertionError(f"fieldtune analyze failed ({done.returncode}): {done.stderr}")
    return json.loads(done.stdout), len(rows) - 1


def assert_model_matches_cli(test, port, sid, trials, stored, binary, folder):
    """The live model of study `sid` (served by the server on `port`) against `fieldtune analyze` on the study's CSV
    export: n, version, every coefficient, ANOVA row and fit statistic within MODEL_REL_TOL. Returns (numbers
    compared, largest coefficient difference, the model with its 'intercept')."""
    status, model = once_json(port, "GET", f"/studies/{sid}/model", role="read")
    test.assertEqual(status, 200)
    test.assertTrue(model["estimable"])
    test.assertEqual(model["n"], stored)
    test.assertEqual(model["version"], max(t["id"] for t in trials))
    status, export = once(port, "GET", f"/studies/{sid}/export.csv", role="read")
    test.assertEqual(status, 200)
    offline, rows = cli_analysis(binary, export.decode("utf-8-sig"), folder)
    test.assertEqual(rows, stored)
    test.assertEqual(offline["n"], model["n"])
    compared = 0
    live_coefs = {c["term"]: c for c in model["coefficients"]}
    test.assertEqual([c["term"] for c in offline["coefficients"]], list(live_coefs))
    for c in offline["coefficients"]:
        for field in ("estimate", "std_error", "t", "p"):
            test.assertTrue(close_enough(c[field], live_coefs[c["term"]][field]),
                            f"{c['term']} {field}: analyze {c[field]} live {live_coefs[c['term']][field]}")
            compared += 1
    live_anova = {r["source"]: r for r in model["anova"]}
    test.assertEqual([r["source"] for r in offline["anova"]], list(live_anova))
    for r in offline["anova"]:
        test.assertEqual(r["df"], live_anova[r["source"]]["df"], r["source"])
        for field in ("ss", "ms", "f", "p"):
            test.assertTrue(close_enough(r[field], live_anova[r["source"]][field]),
                            f"{r['source']} {field}: analyze {r[field]} live {live_anova[r['source']][field]}")
            compared += 1
    for field in ("r2", "adj_r2", "std_dev"):
        test.assertTrue(close_enough(offline["fit"][field], model["fit"][field]), field)
        compared += 1
    worst = max(abs(c["estimate"] - live_coefs[c["term"]]["estimate"]) for c in offline["coefficients"])
    model["intercept"] = live_coefs["Intercept"]["estimate"]
    return compared, worst, model


class CrashSafetyTest(unittest.TestCase):

    def check_stored(self, ledger, trials):
        """Every acknowledged trial exactly once, under its acknowledged id, with the values sent; nothing unknown."""
        by_cid = {}
        for t in trials:
            self.assertTrue(t.get("client_id"), f"trial {t['id']} has no client_id")
            by_cid.setdefault(t["client_id"], []).append(t)
        with ledger.lock:
            unknown = set(by_cid) - set(ledger.sent)
            self.assertEqual(unknown, set(), "stored trials with a client_id no client sent")
            dupes = {c: [t["id"] for t in ts] for c, ts in by_cid.items() if len(ts) != 1}
            self.assertEqual(dupes, {}, "client_ids stored more than once")
            for cid, tid in ledger.acked.items():
                self.assertIn(cid, by_cid, f"acknowledged trial {cid} (id {tid}) is missing")
                t = by_cid[cid][0]
                self.assertEqual(t["id"], tid, cid)
                sent = ledger.sent[cid]
                self.assertEqual(t["responses"][RESPONSE_KEY], sent["responses"][RESPONSE_KEY], cid)
                self.assertEqual({k: t["settings"][k] for k in sent["settings"]}, sent["settings"], cid)
            return len(by_cid)

    def test_sigkill_during_concurrent_submissions(self):
        t0 = time.time()
        rng = random.Random(ARGS.seed)
        server = Server(ARGS.binary, extra_args=["--threads", "32"])  # database in its temporary folder
        folder = server.tmp
        ledger = Ledger()
        start(server)
        sid = create_study(server.port, "crash safety")
        kills, up_times, committed_unacked = 0, [], 0
        try:
            while kills < ARGS.kills:
                stop = threading.Event()
                threads = [threading.Thread(target=writer, args=(server.port, ledger, sid, f"k{kills}w{w}", stop))
                           for w in range(WRITERS)]
                for t in threads:
                    t.start()
                up = rng.uniform(MIN_UP_S, MAX_UP_S)
                up_times.append(up)
                time.sleep(up)
                self.assertEqual(kill(server), -9)
                kills += 1
                stop.set()
                for t in threads:
                    t.join()
                start(server)
                with ledger.lock:
                    before = set(ledger.unacked)
                retry_unacked(server.port, ledger, sid)
                committed_unacked += sum(1 for c in before if ledger.retried.get(c) == "replayed")
                self.assertEqual(ledger.errors, [], "non-2xx answers")
                self.assertEqual(ledger.unacked, set(), "unanswered retries")
                self.check_stored(ledger, stored_trials(server.port, sid))

            trials = stored_trials(server.port, sid)
            stored = self.check_stored(ledger, trials)
            self.assertEqual(stored, len(ledger.sent), "every submission sent is stored once (after its retries)")
            retried = len(ledger.retried)
            replayed = sum(1 for v in ledger.retried.values() if v == "replayed")
            print(f"  kills: {kills} (SIGKILL, up {min(up_times):.2f}..{max(up_times):.2f} s each), "
                  f"submissions: {len(ledger.sent)}, acknowledged at first attempt: {len(ledger.sent) - retried}, "
                  f"unacknowledged then retried: {retried} (already committed, replayed: {replayed}; "
                  f"stored by the retry: {retried - replayed}), stored: {stored}")
            self.assertGreaterEqual(kills, MIN_KILLS)
            self.assertGreater(retried, 0, "no kill hit a submission in flight: the test proved nothing")

            # The model after restart against a fresh analysis of the stored trials (export -> fieldtune analyze).
            compared, worst, model = assert_model_matches_cli(self, server.port, sid, trials, stored, ARGS.binary,
                                                              folder)
            print(f"  model after restart: n {model['n']}, version {model['version']}; {compared} coefficient/ANOVA/"
                  f"fit numbers equal to `fieldtune analyze` on the export within {MODEL_REL_TOL} (relative); "
                  f"largest coefficient difference {worst:.3g}; intercept {model['intercept']:.6f}")
        finally:
            if server.proc is not None:
                self.assertEqual(server.stop(), 0)
            remove_files(server)
        print(f"  runtime {time.time() - t0:.1f} s")


if __name__ == "__main__":
    run_unittests(globals(), kills=(int, 24), seed=(int, 20261214))
