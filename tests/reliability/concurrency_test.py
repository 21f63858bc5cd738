"""Concurrency: 16 writer and 16 reader threads over 3 studies of the real `fieldtune serve` for a bounded time.

Asserts, with the numbers printed:
- no error response: every request answers 2xx and no connection fails;
- no lost or duplicated trial: the client_ids stored per study are exactly those written, each once, under the id the
  write was acknowledged with; a client_id that several writers submit at the same moment is stored once and every
  one of them gets that trial back (201 for one, 200 replays for the others);
- every model read is a consistent snapshot: its `n` equals the number of the study's trials with id <= its
  `version` (the model's version is the id of the latest trial row it was built from; no trial is excluded here),
  and the versions one reader sees never go back;
- read-your-write: the model_version a write returns, and the next model the writer reads, include its trial.

Usage: concurrency_test.py --binary PATH/fieldtune [--seconds 20]
"""
import collections
import threading
import time
import unittest

from reliability_support import (Client, Server, create_study, once_json, remove_files, run_unittests, start,
                                 trial_body)

ARGS = None
WRITERS, READERS, STUDIES = 16, 16, 3
SERVER_THREADS = 64  # each keep-alive client connection holds a server thread: 32 here, plus room
SHARED_EVERY = 5     # every 5th submission of a writer uses a client_id shared with the other writers of its study


class Results:
    def __init__(self):
        self.lock = threading.Lock()
        self.errors = []                             # (what, detail): any non-2xx or transport failure
        self.written = collections.defaultdict(set)  # sid -> client_ids written
        self.ids = collections.defaultdict(set)      # (sid, client_id) -> trial ids answered
        self.statuses = collections.Counter()        # 201 / 200 answers to POST trials
        self.model_reads = []                        # (sid, version, n)
        self.list_reads = 0
        self.stale_writes = []                       # read-your-write violations

    def error(self, what, detail):
        with self.lock:
            self.errors.append((what, detail))


def writer(port, results, sids, w, stop):
    sid = sids[w % len(sids)]
    client = Client(port, role="field")
    seq = 0
    try:
        while not stop.is_set():
            cid = f"shared-{sid}-{seq // SHARED_EVERY}" if seq % SHARED_EVERY == 0 else f"s{sid}-w{w}-{seq}"
            seq += 1
            status, trial = client.json("POST", f"/studies/{sid}/trials", trial_body(cid))
            if status not in (200, 201):
                results.error("POST trials", (status, trial))
                return
            with results.lock:
                results.written[sid].add(cid)
                results.ids[(sid, cid)].add(trial["id"])
                results.statuses[status] += 1
                if trial["model_version"] < trial["id"]:
                    results.stale_writes.append(("write response", cid, trial["id"], trial["model_version"]))
            if seq % 7 == 0:
                status, model = client.json("GET", f"/studies/{sid}/model")
                if status != 200:
                    results.error("GET model (writer)", (status, model))
                    return
                if model["version"] < trial["id"]:
                    with results.lock:
                        results.stale_writes.append(("next model read", cid, trial["id"], model["version"]))
    except Exception as e:  # noqa: BLE001 - any transport failure is a test failure
        results.error("writer transport", repr(e))
    finally:
        client.close()


def reader(port, results, sids, r, stop):
    client = Client(port, role="read")
    last = {}
    i = r
    try:
        while not stop.is_set():
            sid = sids[i % len(sids)]
            i += 1
            if i % 4 == 0:
                status, listed = client.json("GET", f"/studies/{sid}/trials?after={last.get(sid, 0)}")
                if status != 200:
                    results.error("GET trials", (status, listed))
                    return
                with results.lock:
                    results.list_reads += 1
                continue
            status, model = client.json("GET", f"/studies/{sid}/model")
            if status != 200:
                results.error("GET model", (status, model))
                return
            if model["version"] < last.get(sid, 0):
                results.error("model version went back", (sid, last[sid], model["version"]))
            last[sid] = model["version"]
            with results.lock:
                results.model_reads.append((sid, model["version"], model["n"], model["estimable"]))
    except Exception as e:  # noqa: BLE001
        results.error("reader transport", repr(e))
    finally:
        client.close()


class ConcurrencyTest(unittest.TestCase):

    def test_readers_and_writers_together(self):
        t0 = time.time()
        server = Server(ARGS.binary, extra_args=["--threads", str(SERVER_THREADS)])
        start(server)
        results = Results()
        try:
            sids = [create_study(server.port, f"concurrency {k}") for k in range(STUDIES)]
            stop = threading.Event()
            threads = [threading.Thread(target=writer, args=(server.port, results, sids, w, stop))
                       for w in range(WRITERS)]
            threads += [threading.Thread(target=reader, args=(server.port, results, sids, r, stop))
                        for r in range(READERS)]
            for t in threads:
                t.start()
            time.sleep(ARGS.seconds)
            stop.set()
            for t in threads:
                t.join()
            elapsed = time.time() - t0

            self.assertEqual(results.errors[:10], [], f"{len(results.errors)} errors")
            self.assertEqual(results.stale_writes[:10], [], "a write not in the model its writer saw next")
            stored_total, shared = 0, 0
            for sid in sids:
                status, listed = once_json(server.port, "GET", f"/studies/{sid}/trials", role="read")
                self.assertEqual(status, 200)
                trials = listed["trials"]
                stored_total += len(trials)
                cids = [t["client_id"] for t in trials]
                self.assertEqual(len(cids), len(set(cids)), f"study {sid}: a client_id stored twice")
                self.assertEqual(set(cids), results.written[sid], f"study {sid}: stored != written")
                for t in trials:
                    self.assertEqual(results.ids[(sid, t["client_id"])], {t["id"]}, t["client_id"])
                    shared += t["client_id"].startswith("shared-")
                # Consistent snapshots: n == trials with id <= version.
                ids = sorted(t["id"] for t in trials)
                for read_sid, version, n, _ in results.model_reads:
                    if read_sid != sid:
                        continue
                    built_from = sum(1 for x in ids if x <= version)
                    self.assertEqual(n, built_from, f"study {sid} model version {version}: n {n}, trials "
                                                    f"with id <= version {built_from}")
                    self.assertTrue(version == 0 or version in ids, f"version {version} is no trial of {sid}")
            estimable = sum(1 for r in results.model_reads if r[3])
            print(f"  {elapsed:.1f} s, {WRITERS} writers + {READERS} readers over {STUDIES} studies: "
                  f"{results.statuses[201]} trials created (201), {results.statuses[200]} concurrent duplicate "
                  f"client_ids replayed (200), {shared} shared client_ids stored once each, stored {stored_total}; "
                  f"{len(results.model_reads)} model reads ({estimable} estimable) all with n == trials up to "
                  f"their version, {results.list_reads} trial listings, 0 errors")
            self.assertEqual(stored_total, results.statuses[201])
            self.assertGreater(results.statuses[200], 0, "no concurrent duplicate happened")
            self.assertGreater(estimable, 0)
        finally:
            self.assertEqual(server.stop(), 0)
            remove_files(server)
        print(f"  runtime {time.time() - t0:.1f} s")


if __name__ == "__main__":
    run_unittests(globals(), seconds=(float, 20))
