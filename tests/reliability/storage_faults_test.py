"""Storage faults under the real `fieldtune serve`, injected by its fault VFS (`serve --fault-vfs FILE`, server/store/
fault_vfs.h) on the real SQLite file.

test_random_write_and_fsync_faults: 4 concurrent submitters with client ids while random writes and fsyncs of the
database and WAL fail (SQLITE_FULL / SQLITE_IOERR, >= MIN_FAULTS injected), a reader throughout; every 5xx is retried
with its client_id. Then the faults are cleared. Asserts, with the counts printed: every trial acknowledged 2xx is
stored exactly once with its id and values; every trial answered 5xx was absent (its retry created it: never a
replay of a write reported failed, never stored twice); every read was answered 200; /metrics counted the failures
by kind; the model after a restart equals `fieldtune analyze` on the export (crash_safety_test's check).

test_full_disk: the database capped at its pages (the VFS refuses growth as a full disk does): submissions get 507
with Retry-After and nothing of them stored, /health is degraded, reads still answered; the cap lifted, the same
submissions succeed without a restart and /health is ok again.

Usage: storage_faults_test.py --binary PATH/fieldtune [--seed N]
"""
import http.client
import json
import os
import re
import sqlite3
import threading
import time
import unittest

from crash_safety_test import Ledger, assert_model_matches_cli, stored_trials
from reliability_support import (Client, Server, create_study, once, once_json, remove_files, run_unittests, start,
                                 trial_body, RESPONSE_KEY, TOKENS)

ARGS = None
WRITERS = 4
MIN_FAULTS = 200          # issue 14: at least 200 injected faults over the run
MAX_STORM_S = 180         # the storm ends earlier once MIN_FAULTS were injected (slower under the sanitizers)
WRITE_PROBABILITY = 0.03  # per write of the database or WAL
SYNC_PROBABILITY = 0.15   # per fsync
RETRY_PAUSE_S = 0.01
FULL_DISK_ATTEMPTS = 60   # submissions with large notes until the cap is hit
NOTES = "n" * 9000        # about two overflow pages per trial


def set_control(path, text):
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)
    time.sleep(0.05)  # the VFS re-reads a changed file within 10 ms


def metrics(port):
    status, body = once(port, "GET", "/metrics", role="read")
    if status != 200:
        raise AssertionError(f"GET /metrics: {status}")
    out = {}
    for m in re.finditer(r'^(fieldtune_(?:store|fault_vfs)_\w+)(?:\{(\w+)="(\w+)"\})? (\d+)$', body.decode(), re.M):
        out[(m.group(1), m.group(3) or "")] = int(m.group(4))
    return out


def injected(port):
    m = metrics(port)
    return sum(v for (name, _), v in m.items() if name == "fieldtune_fault_vfs_injected_total")


class FaultLedger(Ledger):
    def __init__(self):
        super().__init__()
        self.failed = {}       # client_id -> the 5xx statuses its attempts got
        self.retry_kind = {}   # client_id -> 201 (created by a retry) or 200 (replayed)
        self.retry_after = 0   # 5xx answers that carried Retry-After


def submitter(port, ledger, sid, name, stop):
    client = Client(port, role="field", timeout=30)
    seq = 0
    while not stop.is_set():
        cid = f"{name}-{seq}"
        seq += 1
        body = trial_body(cid)
        with ledger.lock:
            ledger.sent[cid] = body
        while True:
            status, headers, trial = request_json(client, f"/studies/{sid}/trials", body)
            with ledger.lock:
                if status in (200, 201):
                    if cid in ledger.failed:
                        ledger.retry_kind[cid] = status
                    elif status != 201:
                        ledger.errors.append((cid, status, "first attempt answered as a replay"))
                    ledger.acked[cid] = trial["id"]
                    break
                if status in (503, 507):
                    ledger.failed.setdefault(cid, []).append(status)
                    ledger.retry_after += 1 if headers.get("retry-after") else 0
                else:
                    ledger.errors.append((cid, status, trial))
                    stop.set()
                    break
            time.sleep(RETRY_PAUSE_S)
    client.close()


def request_json(client, path, body):
    """POST on the client's keep-alive connection: (status, lower-case headers, JSON body). Client.request drops
    the headers, and the Retry-After of a 5xx is checked here."""
    if client.conn is None:
        client.conn = http.client.HTTPConnection("127.0.0.1", client.port, timeout=client.timeout)
    client.conn.request("POST", "/api/v1" + path, body=json.dumps(body).encode(),
                        headers={"Authorization": "Bearer " + TOKENS[client.role],
                                 "Content-Type": "application/json"})
    resp = client.conn.getresponse()
    out = resp.read()
    headers = {k.lower(): v for k, v in resp.getheaders()}
    return resp.status, headers, (json.loads(out) if out else None)


def reader(port, sid, stop, counts):
    client = Client(port, role="read", timeout=30)
    while not stop.is_set():
        for path in (f"/studies/{sid}/trials", f"/studies/{sid}/model", f"/studies/{sid}"):
            status, _ = client.request("GET", path)
            counts["reads"] += 1
            if status != 200:
                counts["failed"].append((path, status))
        time.sleep(0.005)
    client.close()


class StorageFaultsTest(unittest.TestCase):

    def test_random_write_and_fsync_faults(self):
        t0 = time.time()
        server = Server(ARGS.binary, extra_args=["--threads", "32"])
        control = os.path.join(server.tmp, "faults.txt")
        server.extra_args += ["--fault-vfs", control]
        ledger = FaultLedger()
        start(server)
        try:
            status, _, health = server.json("GET", "/health", role=None)
            self.assertEqual((status, health["status"], health.get("fault_injection")), (200, "ok", True))
            sid = create_study(server.port, "storage faults")
            set_control(control, f"seed {ARGS.seed}\nwrite_error mixed\nwrite_probability {WRITE_PROBABILITY}\n"
                                 f"sync_probability {SYNC_PROBABILITY}\n")
            stop = threading.Event()
            reads = {"reads": 0, "failed": []}
            threads = [threading.Thread(target=submitter, args=(server.port, ledger, sid, f"w{w}", stop))
                       for w in range(WRITERS)]
            threads.append(threading.Thread(target=reader, args=(server.port, sid, stop, reads)))
            for t in threads:
                t.start()
            deadline = time.time() + MAX_STORM_S
            faults = 0
            while time.time() < deadline and not stop.is_set():
                time.sleep(0.5)
                faults = injected(server.port)
                if faults >= MIN_FAULTS:
                    break
            set_control(control, "")  # faults cleared; the submitters' retries go through
            stop.set()
            for t in threads:
                t.join()
            m = metrics(server.port)
            faults = injected(server.port)
            # One write after the faults: it commits and /health is ok again.
            status, _ = once_json(server.port, "POST", f"/studies/{sid}/trials", trial_body("after-faults"),
                                  role="field")
            self.assertEqual(status, 201)
            ledger.sent["after-faults"] = trial_body("after-faults")
            ledger.acked["after-faults"] = stored_trials(server.port, sid)[-1]["id"]
            status, _, health = server.json("GET", "/health", role=None)
            self.assertEqual(health["status"], "ok")

            self.assertEqual(ledger.errors, [], "answers other than 2xx, 503 and 507")
            self.assertEqual(reads["failed"], [], "reads not answered 200 during the faults")
            trials = stored_trials(server.port, sid)
            by_cid = {}
            for t in trials:
                by_cid.setdefault(t["client_id"], []).append(t)
            self.assertEqual(set(by_cid), set(ledger.sent), "stored client_ids != sent")
            self.assertEqual({c: len(v) for c, v in by_cid.items() if len(v) != 1}, {}, "stored more than once")
            for cid, tid in ledger.acked.items():
                t = by_cid[cid][0]
                self.assertEqual(t["id"], tid, cid)
                self.assertEqual(t["responses"][RESPONSE_KEY], ledger.sent[cid]["responses"][RESPONSE_KEY], cid)
            replayed = [c for c, s in ledger.retry_kind.items() if s == 200]
            self.assertEqual(replayed, [], "a write answered 5xx was stored anyway (its retry was a replay)")
            failed_full = sum(v.count(507) for v in ledger.failed.values())
            failed_io = sum(v.count(503) for v in ledger.failed.values())
            answered_5xx = failed_full + failed_io
            self.assertGreaterEqual(faults, MIN_FAULTS, "too few faults injected")
            self.assertGreater(len(ledger.failed), 0, "no fault failed a submission: the test proved nothing")
            self.assertEqual(ledger.retry_after, answered_5xx, "a 5xx without Retry-After")
            store_full = m[("fieldtune_store_write_failures_total", "full")]
            store_io = m[("fieldtune_store_write_failures_total", "io")]
            self.assertGreater(store_full, 0)
            self.assertGreater(store_io, 0)
            print(f"  faults injected: {faults} (write {m[('fieldtune_fault_vfs_injected_total', 'write')]}, "
                  f"fsync {m[('fieldtune_fault_vfs_injected_total', 'sync')]}) over {time.time() - t0:.1f} s; "
                  f"store write failures full {store_full}, io {store_io}; submissions {len(ledger.sent)}, "
                  f"acknowledged at first attempt {len(ledger.sent) - len(ledger.failed)}, answered 5xx "
                  f"{answered_5xx} times (507: {failed_full}, 503: {failed_io}) for {len(ledger.failed)} trials, "
                  f"all then created by their retry (replays: {len(replayed)}); stored {len(trials)}, each once; "
                  f"reads answered {reads['reads']}, failed {len(reads['failed'])}")

            # Restart on the same database: the model equals `fieldtune analyze` on the export.
            self.assertEqual(server.stop(), 0)
            start(server)
            trials = stored_trials(server.port, sid)
            compared, worst, model = assert_model_matches_cli(self, server.port, sid, trials, len(trials),
                                                              ARGS.binary, server.tmp)
            print(f"  model after restart: n {model['n']}, version {model['version']}; {compared} numbers equal "
                  f"to `fieldtune analyze` on the export; largest coefficient difference {worst:.3g}")
        finally:
            if server.proc is not None:
                self.assertEqual(server.stop(), 0)
            remove_files(server)

    def test_full_disk(self):
        server = Server(ARGS.binary)
        control = os.path.join(server.tmp, "faults.txt")
        server.extra_args += ["--fault-vfs", control]
        start(server)
        try:
            sid = create_study(server.port, "full disk")
            for i in range(3):
                status, _ = once_json(server.port, "POST", f"/studies/{sid}/trials", trial_body(f"pre-{i}"),
                                      role="field")
                self.assertEqual(status, 201)
            with sqlite3.connect(f"file:{server.db}?mode=ro", uri=True) as db:
                pages = db.execute("PRAGMA page_count").fetchone()[0]
            set_control(control, f"cap_pages {pages}\n")
            acked, refused = [], []
            for i in range(FULL_DISK_ATTEMPTS):
                body = dict(trial_body(f"big-{i}"), notes=NOTES)
                status, headers, out = server.json("POST", f"/studies/{sid}/trials", body, role="field")
                if status == 201:
                    acked.append(body["client_id"])
                    continue
                self.assertEqual(status, 507, out)
                self.assertEqual(out["type"], "urn:fieldtune:problem:insufficient-storage")
                self.assertTrue(headers.get("retry-after"), "507 without Retry-After")
                refused.append(body)
                if len(refused) >= 5:
                    break
            self.assertEqual(len(refused), 5, f"no 507 within {FULL_DISK_ATTEMPTS} large submissions")
            status, _, health = server.json("GET", "/health", role=None)
            self.assertEqual((status, health["status"]), (200, "degraded"))
            trials = stored_trials(server.port, sid)  # reads are answered
            stored = {t["client_id"] for t in trials}
            self.assertEqual(stored, {f"pre-{i}" for i in range(3)} | set(acked), "a refused trial is stored")
            m = metrics(server.port)
            self.assertGreaterEqual(m[("fieldtune_store_write_failures_total", "full")], len(refused))
            self.assertEqual(m[("fieldtune_store_degraded", "")], 1)
            pid = server.proc.pid

            set_control(control, "")  # space returns
            for body in refused:
                status, _, out = server.json("POST", f"/studies/{sid}/trials", body, role="field")
                self.assertEqual(status, 201, out)  # created now, not a replay: nothing of it was stored before
            status, _, health = server.json("GET", "/health", role=None)
            self.assertEqual(health["status"], "ok")
            self.assertEqual(server.proc.pid, pid, "recovered without a restart")
            trials = stored_trials(server.port, sid)
            self.assertEqual(len(trials), 3 + len(acked) + len(refused))
            print(f"  full disk: capped at {pages} pages; {len(acked)} large trials fitted, then {len(refused)} "
                  f"answered 507 with Retry-After and none of them stored; /health degraded, reads answered; "
                  f"cap lifted: all {len(refused)} created without a restart, /health ok, {len(trials)} stored")
        finally:
            if server.proc is not None:
                self.assertEqual(server.stop(), 0)
            remove_files(server)


if __name__ == "__main__":
    run_unittests(globals(), seed=(int, 20261217))
