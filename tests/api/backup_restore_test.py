"""Backup and restore round trip against the real binary: POST /api/v1/admin/backup while writer threads keep posting
trials, then `fieldtune restore` into new databases, servers started on them, and bad inputs to restore.

Usage: backup_restore_test.py --binary PATH/fieldtune
The expected values come from independent sources: the trials each writer saw acknowledged (or sent), the backup
file itself read with Python's sqlite3 module, and the original server's own answers before it stopped.
"""
import hashlib
import json
import os
import random
import shutil
import sqlite3
import subprocess
import tempfile
import threading
import time
import unittest

from fieldtune_server import Server, run_unittests

ARGS = None

WRITERS = 4
BACKUPS_DURING_WRITES = 3
ACKS_BEFORE_FIRST_BACKUP = 300  # with NOTES_CHARS each: a database of more than one backup step
ACKS_AROUND_EACH_BACKUP = 25  # trials acknowledged between backups and after the last
NOTES_CHARS = 6000
BACKUP_STEP_BYTES = 256 * 4096  # server/store/store_backup.cc: kPagesPerStep pages of SQLite's default 4 KiB
ACK_WAIT_TIMEOUT_S = 60
EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2  # restore_command.h
GARBAGE_SEED = 20261214
GARBAGE_BYTES = 64 * 1024

FACTORS = [{"key": "omega", "unit": "rad/s", "low": 2.62, "high": 3.39},
           {"key": "theta", "unit": "deg", "low": 140, "high": 170},
           {"key": "lM", "unit": "mm", "low": 40, "high": 58}]
RESPONSES = [{"key": "success", "unit": "%", "goal": "maximize", "min_value": 0, "max_value": 100}]


def study_body(name):
    return {"name": name, "factors": FACTORS, "responses": RESPONSES,
            "design": {"type": "box_behnken", "centre_points": 5}}


def sha256_of(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def restore(backup, target, *extra):
    args = [ARGS.binary, "restore"]
    if backup is not None:
        args += ["--from", backup]
    if target is not None:
        args += ["--db", target]
    out = subprocess.run(args + list(extra), capture_output=True, text=True, timeout=120)
    print(f"  restore {os.path.basename(str(backup))} -> {os.path.basename(str(target))} {' '.join(extra)}: "
          f"exit {out.returncode} {(out.stdout + out.stderr).strip().splitlines()[0]}")
    return out


def backup_rows(path):
    """The backup file read directly: (integrity, studies {id: name}, trial rows {id: (study, client_id, value)},
    journal mode, user_version, audit rows of backups)."""
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        integrity = [r[0] for r in con.execute("PRAGMA integrity_check")]
        studies = dict(con.execute("SELECT id, name FROM studies"))
        trials = {}
        for tid, sid, client_id, responses in con.execute(
                "SELECT id, study_id, client_id, responses FROM trials WHERE kind = 'result'"):
            trials[tid] = (sid, client_id, json.loads(responses)["success"])
        mode = con.execute("PRAGMA journal_mode").fetchone()[0]
        version = con.execute("PRAGMA user_version").fetchone()[0]
        audits = [json.loads(d) for (d,) in con.execute(
            "SELECT detail FROM audit_log WHERE action = 'backup.create' ORDER BY id")]
        return integrity, studies, trials, mode, version, audits
    finally:
        con.close()


def served_trials(server, study_ids):
    out = {}
    for sid in study_ids:
        _, _, listed = server.json("GET", f"/studies/{sid}/trials", role="read", expect=200)
        for t in listed["trials"]:
            out[t["id"]] = (sid, t["client_id"], t["responses"]["success"])
    return out


class BackupRestoreTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="fieldtune_backup_")
        self.backup_dir = os.path.join(self.tmp, "backups")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def start(self, db, *extra):
        return Server(ARGS.binary, db=db, extra_args=list(extra)).start()

    def test_backup_during_writes_and_restore_round_trip(self):
        live_db = os.path.join(self.tmp, "live", "fieldtune.db")
        server = self.start(live_db, "--backup-dir", self.backup_dir)
        try:
            _, _, s1 = server.json("POST", "/studies", study_body("picker A"), expect=201)
            _, _, s2 = server.json("POST", "/studies", study_body("picker B"), expect=201)
            study_ids = [s1["id"], s2["id"]]
            for i, run in enumerate(s1["runs"]):  # every planned run once: an estimable model
                server.json("POST", f"/studies/{s1['id']}/trials",
                            {"run_id": run["id"], "responses": {"success": 40 + 3 * i}, "client_id": f"design-{i}"},
                            role="field", expect=201)

            # Writers: a client_id enters `sent` before its request and `acked` after its 201.
            sent, acked, failures = set(f"design-{i}" for i in range(len(s1["runs"]))), set(), []
            acked |= sent
            lock, stop = threading.Lock(), threading.Event()

            def writer(w):
                rng = random.Random(w)
                j = 0
                while not stop.is_set():
                    sid = study_ids[j % 2]
                    client_id = f"w{w}-{j}"
                    body = {"settings": {"omega": rng.uniform(2.62, 3.39), "theta": rng.uniform(140, 170),
                                         "lM": rng.uniform(40, 58)},
                            "responses": {"success": round(rng.uniform(0, 100), 3)}, "client_id": client_id,
                            "notes": client_id * (NOTES_CHARS // len(client_id))}
                    with lock:
                        sent.add(client_id)
                    try:
                        status, _, out = server.request("POST", f"/studies/{sid}/trials", body, role="field")
                    except Exception as e:  # a reset connection is a failure, not a silently dead thread
                        failures.append((client_id, repr(e)))
                        return
                    if status != 201:
                        failures.append((client_id, status, out[:200]))
                        return
                    with lock:
                        acked.add(client_id)
                    j += 1

            def wait_for_more_acks(count=ACKS_AROUND_EACH_BACKUP):
                with lock:
                    goal = len(acked) + count
                deadline = time.time() + ACK_WAIT_TIMEOUT_S
                while time.time() < deadline and not failures:
                    with lock:
                        if len(acked) >= goal:
                            return
                    time.sleep(0.01)
                self.fail(f"writers stalled: {failures}")

            threads = [threading.Thread(target=writer, args=(w,), daemon=True) for w in range(WRITERS)]
            for t in threads:
                t.start()
            backups, acked_during = [], []
            wait_for_more_acks(ACKS_BEFORE_FIRST_BACKUP)
            for _ in range(BACKUPS_DURING_WRITES):
                wait_for_more_acks()
                with lock:
                    acked_before = set(acked)
                status, _, info = server.json("POST", "/admin/backup", role="admin")
                with lock:
                    sent_after, acked_after = set(sent), set(acked)
                self.assertEqual(status, 201, info)
                backups.append((info, acked_before, sent_after))
                acked_during.append(len(acked_after - acked_before))
            wait_for_more_acks()
            stop.set()
            for t in threads:
                t.join()
            self.assertEqual(failures, [])
            print(f"  writers: {len(acked)} trials acknowledged, {len(backups)} backups taken while writing; "
                  f"acknowledged while each backup ran: {acked_during}")
            self.assertGreater(sum(acked_during), 0, "the writers waited for the backups")

            live = served_trials(server, study_ids)
            self.assertEqual(len(live), len(acked))
            previous = set()
            for info, acked_before, sent_after in backups:
                path = os.path.join(self.backup_dir, info["file"])
                integrity, studies, rows, mode, version, _ = backup_rows(path)
                client_ids = {r[1] for r in rows.values()}
                print(f"  {info['file']}: {info['trials']} trials, {info['bytes']} bytes; acknowledged before "
                      f"{len(acked_before)}, sent by its end {len(sent_after)}, in the file {len(rows)}")
                self.assertRegex(info["file"], r"^fieldtune-\d{8}T\d{6}\.\d{3}Z(-\d+)?\.db$")
                self.assertEqual(os.path.getsize(path), info["bytes"])
                self.assertEqual(sha256_of(path), info["sha256"])
                self.assertEqual(integrity, ["ok"])
                self.assertEqual(mode, "delete")  # one self-contained file
                self.assertFalse(os.path.exists(path + "-wal"))
                self.assertEqual(len(rows), info["trials"])
                self.assertEqual(len(studies), info["studies"])
                self.assertEqual(sorted(studies), sorted(study_ids))
                # A consistent prefix: everything acknowledged before the backup began, nothing never sent, and
                # exactly the live database's trials up to its last id (ids follow commit order).
                self.assertEqual(acked_before - client_ids, set())
                self.assertEqual(client_ids - sent_after, set())
                last = max(rows)
                self.assertEqual({k: v for k, v in live.items() if k <= last}, rows)
                self.assertGreaterEqual(set(rows), previous)
                previous = set(rows)
            # The writes went on around the backups: the first has more than the design runs, the last fewer than
            # all, and each took several backup steps.
            self.assertGreater(backups[0][0]["trials"], len(s1["runs"]))
            self.assertGreater(backups[0][0]["bytes"], 2 * BACKUP_STEP_BYTES)
            self.assertLess(len(previous), len(live))

            # A backup at rest: its trials are all the live ones; it records the earlier backups in its audit log.
            _, _, final = server.json("POST", "/admin/backup", role="admin", expect=201)
            final_path = os.path.join(self.backup_dir, final["file"])
            _, _, final_rows, _, _, audits = backup_rows(final_path)
            self.assertEqual(final_rows, live)
            self.assertEqual([(a["file"], a["sha256"], a["trials"]) for a in audits],
                             [(b[0]["file"], b[0]["sha256"], b[0]["trials"]) for b in backups])
            _, _, live_studies = server.json("GET", "/studies", role="read", expect=200)
            live_models = {sid: server.json("GET", f"/studies/{sid}/model", role="read", expect=200)[2]
                           for sid in study_ids}
            live_lists = {sid: server.json("GET", f"/studies/{sid}/trials", role="read", expect=200)[2]
                          for sid in study_ids}
        finally:
            server.stop()

        # Restore a backup taken during the writes into a new database: the server serves exactly its trials.
        mid_path = os.path.join(self.backup_dir, backups[1][0]["file"])
        _, mid_studies, mid_rows, _, _, _ = backup_rows(mid_path)
        restored = os.path.join(self.tmp, "restored", "fieldtune.db")
        out = restore(mid_path, restored)
        self.assertEqual(out.returncode, EXIT_OK, out.stderr)
        self.assertIn(f"{len(mid_rows)} trials", out.stdout)
        server = self.start(restored)
        try:
            _, _, listed = server.json("GET", "/studies", role="read", expect=200)
            self.assertEqual({s["id"]: s["name"] for s in listed["studies"]}, mid_studies)
            self.assertEqual(served_trials(server, study_ids), mid_rows)
            for sid in study_ids:
                _, _, model = server.json("GET", f"/studies/{sid}/model", role="read", expect=200)
                expected_n = sum(1 for r in mid_rows.values() if r[0] == sid)
                print(f"  restored study {sid}: model n expected {expected_n} actual {model['n']}")
                self.assertEqual(model["n"], expected_n)
        finally:
            server.stop()

        # Restore the backup at rest over it (--force): same studies, trials and model as the original server.
        out = restore(final_path, restored)
        self.assertEqual(out.returncode, EXIT_BAD_INPUT)  # exists, no --force
        with open(restored + "-wal", "wb") as f:  # a WAL left by the old database must not reach the new one
            f.write(b"stale")
        out = restore(final_path, restored, "--force")
        self.assertEqual(out.returncode, EXIT_OK, out.stderr)
        self.assertEqual(sorted(os.listdir(os.path.dirname(restored))), ["fieldtune.db"])
        server = self.start(restored)
        try:
            _, _, listed = server.json("GET", "/studies", role="read", expect=200)
            self.assertEqual(listed, live_studies)
            for sid in study_ids:
                _, _, trials = server.json("GET", f"/studies/{sid}/trials", role="read", expect=200)
                self.assertEqual(trials, live_lists[sid])
                _, _, model = server.json("GET", f"/studies/{sid}/model", role="read", expect=200)
                print(f"  study {sid}: model n {model['n']} (original {live_models[sid]['n']}), version "
                      f"{model['version']} (original {live_models[sid]['version']})")
                self.assertEqual(model, live_models[sid])

            # A running server holds the database: restore refuses, even with --force, and changes nothing.
            inode = os.stat(restored).st_ino
            out = restore(mid_path, restored, "--force")
            self.assertEqual(out.returncode, EXIT_FAILED)
            self.assertIn("open in another process", out.stderr)
            self.assertEqual(os.stat(restored).st_ino, inode)
            self.assertEqual(served_trials(server, study_ids), live)
        finally:
            server.stop()

    def test_bad_inputs_leave_the_target_untouched(self):
        server = self.start(os.path.join(self.tmp, "live", "fieldtune.db"), "--backup-dir", self.backup_dir)
        try:
            _, _, study = server.json("POST", "/studies", study_body("picker"), expect=201)
            server.json("POST", f"/studies/{study['id']}/trials",
                        {"run_id": study["runs"][0]["id"], "responses": {"success": 50}}, role="field", expect=201)
            _, _, info = server.json("POST", "/admin/backup", role="admin", expect=201)
        finally:
            server.stop()
        good = os.path.join(self.backup_dir, info["file"])
        target_dir = os.path.join(self.tmp, "target")
        target = os.path.join(target_dir, "fieldtune.db")
        self.assertEqual(restore(good, target).returncode, EXIT_OK)

        bad = os.path.join(self.tmp, "bad")
        os.makedirs(bad)
        cases = {"missing file": os.path.join(bad, "no-such.db")}

        def write(name, data):
            cases[name] = os.path.join(bad, name.replace(" ", "_"))
            with open(cases[name], "wb") as f:
                f.write(data)

        with open(good, "rb") as f:
            good_bytes = f.read()
        rng = random.Random(GARBAGE_SEED)
        write("text file", b"role name secret\nadmin admin 0123456789abcdef\n")
        write("empty file", b"")
        write("random bytes", bytes(rng.getrandbits(8) for _ in range(GARBAGE_BYTES)))
        write("sqlite header then garbage", good_bytes[:100] + bytes(rng.getrandbits(8)
                                                                       for _ in range(len(good_bytes) - 100)))
        write("truncated backup", good_bytes[:len(good_bytes) // 2])
        other = os.path.join(bad, "not_fieldtune.db")
        con = sqlite3.connect(other)
        con.execute("CREATE TABLE notes (x TEXT)")
        con.commit()
        con.close()
        cases["sqlite but not fieldtune"] = other
        newer = os.path.join(bad, "newer.db")
        shutil.copy(good, newer)
        con = sqlite3.connect(newer)
        con.execute("PRAGMA user_version = 999")
        con.commit()
        con.close()
        cases["newer schema"] = newer
        cases["a folder"] = bad

        before = (sha256_of(target), os.stat(target).st_ino, sorted(os.listdir(target_dir)))
        for name, path in cases.items():
            with self.subTest(name):
                out = restore(path, target, "--force")
                self.assertEqual(out.returncode, EXIT_BAD_INPUT, name)
                self.assertTrue(out.stderr.startswith("fieldtune restore: "), out.stderr)
                self.assertEqual((sha256_of(target), os.stat(target).st_ino, sorted(os.listdir(target_dir))),
                                 before, f"{name} changed the target")
        for args in [(None, target), (good, None), (None, None)]:
            self.assertEqual(restore(*args).returncode, EXIT_BAD_INPUT)
        self.assertEqual(restore(good, target, "--bogus").returncode, EXIT_BAD_INPUT)
        self.assertEqual((sha256_of(target), os.stat(target).st_ino, sorted(os.listdir(target_dir))), before)

    def test_backup_endpoint_roles_and_no_client_path(self):
        server = self.start(os.path.join(self.tmp, "live", "fieldtune.db"), "--backup-dir", self.backup_dir)
        try:
            for role, expected in [(None, 401), ("read", 403), ("field", 403)]:
                status, _, _ = server.request("POST", "/admin/backup", role=role)
                print(f"  POST /admin/backup as {role}: expected {expected} actual {status}")
                self.assertEqual(status, expected)
            status, _, body = server.request("POST", "/admin/backup", {"file": "../../escape.db"})
            problem = json.loads(body)
            self.assertEqual(status, 400)
            self.assertEqual(problem["type"], "urn:fieldtune:problem:unknown-field")
            self.assertEqual(problem["pointer"], "/file")
            self.assertFalse(os.path.exists(os.path.join(self.tmp, "escape.db")))
            self.assertFalse(os.path.exists(self.backup_dir) and os.listdir(self.backup_dir))
            _, _, a = server.json("POST", "/admin/backup", {}, expect=201)
            _, _, b = server.json("POST", "/admin/backup", expect=201)
            self.assertNotEqual(a["file"], b["file"])
            self.assertEqual(sorted(os.listdir(self.backup_dir)), sorted([a["file"], b["file"]]))
        finally:
            server.stop()
        # The default folder is <db folder>/backups.
        db = os.path.join(self.tmp, "other", "fieldtune.db")
        server = self.start(db)
        try:
            _, _, c = server.json("POST", "/admin/backup", expect=201)
            self.assertTrue(os.path.isfile(os.path.join(self.tmp, "other", "backups", c["file"])))
        finally:
            server.stop()


if __name__ == "__main__":
    run_unittests(globals())
