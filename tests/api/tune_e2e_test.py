"""End-to-end test of `fieldtune tune` (issue 16) against the real binary: three tune processes with the seed
surface as their machine (seed_surface_machine.py: successes out of 100 from the seed paper's quadratic, binomial
noise seeded by the run id) play one study on one server: the 17 planned Box-Behnken runs, then adopted
suggestions, 30 trials in all. One of them (C) is SIGKILLed, tune and machine together, while its machine is in the
middle of its fourth run; its lease (1 s) expires and another process does that run. Checks: every trial stored
exactly once (30 trials, 30 distinct client ids, one per run), no run done twice, every design run done, C's run
done by A or B after the audit log's run.lease_expired for C, no lease left, /metrics' counters; then a fourth tune
without --keep-going stops at once when GET /suggestions says the confirmation is done, and SIGINT releases a
claim. The final /optimum is printed.

Usage: tune_e2e_test.py --binary PATH/fieldtune --data tests/data
"""
import json
import os
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
import unittest

import api_test
from fieldtune_server import TOKENS, ServerCase, metric, run_unittests

HERE = os.path.dirname(os.path.abspath(__file__))
MACHINE = os.path.join(HERE, "seed_surface_machine.py")
LEASE_S = 2.0
HEARTBEAT_S = 0.5
VICTIM_LEASE_S = 1.0     # C's lease: shorter than what A and B still have to do when C dies (below)
RUN_SECONDS = 0.15       # A's and B's machines take this long a run, so the ~20 runs left when C dies outlast its lease
TOTAL_TRIALS = 30
DESIGN_RUNS = 17
VICTIM_DONE = 3          # C's machine completes three runs, then hangs in its fourth
A_TRIALS, B_TRIALS = 14, 13  # with C's 3: 30
PLAY_TIMEOUT_S = 120     # the whole play (typically 15-25 s on 2 loaded cores)


def read_marker(path):
    """The run id a hung machine wrote to `path`, or None before it did."""
    if not os.path.exists(path):
        return None
    with open(path) as f:
        text = f.read()
    return int(text) if text else None


class TuneEndToEndTest(ServerCase):
    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.tmp = tempfile.mkdtemp(prefix="fieldtune_tune_")

    def tune(self, client, trials, machine_args=(), keep_going=True, lease=LEASE_S):
        args = [api_test.ARGS.binary, "tune", "--url", f"http://127.0.0.1:{self.server.port}",
                "--study", str(self.sid), "--client", client, "--lease", str(lease), "--heartbeat", str(HEARTBEAT_S)]
        if trials:
            args += ["--trials", str(trials)]
        if keep_going:
            args.append("--keep-going")
        args += ["--", sys.executable, MACHINE, "--seed", "16"] + list(machine_args)
        log = open(os.path.join(self.tmp, client + ".log"), "w+")
        self.addCleanup(log.close)
        env = dict(os.environ, FIELDTUNE_TOKEN=TOKENS["field"])
        # Its own session: SIGKILL of the group takes tune and its machine together (a rig losing power).
        proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=log, env=env, start_new_session=True)
        return proc, log

    def log_text(self, log):
        log.flush()
        log.seek(0)
        return log.read()

    def test_three_machines_play_a_study_one_dies_mid_run(self):
        _, _, study = self.server.json("POST", "/studies", api_test.SEED_STUDY, expect=201)
        self.sid = study["id"]
        design_ids = {r["id"] for r in study["runs"]}
        self.assertEqual(len(design_ids), DESIGN_RUNS)
        marker = os.path.join(self.tmp, "c_hung_on_run")
        count_file = os.path.join(self.tmp, "c_runs")
        start = time.time()
        # A and B take RUN_SECONDS a run: the runs left after C dies (about 20, two machines) take longer than C's lease,
        # so its run is back in the pool (and, a design run, taken first) before they are done, however fast the host.
        a, a_log = self.tune("A", A_TRIALS, ["--sleep", str(RUN_SECONDS)])
        b, b_log = self.tune("B", B_TRIALS, ["--sleep", str(RUN_SECONDS)])
        c, c_log = self.tune("C", 10, ["--hang-after", str(VICTIM_DONE), "--marker", marker,
                                       "--count-file", count_file], lease=VICTIM_LEASE_S)
        # C's machine hangs in its fourth run: kill C (tune and machine) while it holds that run.
        while read_marker(marker) is None:
            self.assertLess(time.time() - start, PLAY_TIMEOUT_S, "C never reached its fourth run")
            self.assertIsNone(c.poll(), "C exited early:\n" + self.log_text(c_log))
            time.sleep(0.05)
        hung_run = read_marker(marker)
        holder = {r["id"]: r["claimed_by"] for r in self.server.json("GET", f"/studies/{self.sid}/runs",
                                                                        role="read")[2]["runs"]}
        self.assertEqual(holder[hung_run], "C", "C does not hold the run its machine is in")
        os.killpg(c.pid, signal.SIGKILL)
        c.wait()
        killed_at = time.time()
        print(f"  C SIGKILLed {killed_at - start:.1f} s in, holding run {hung_run}")
        for p, log, name in ((a, a_log, "A"), (b, b_log, "B")):
            try:
                code = p.wait(timeout=max(1.0, PLAY_TIMEOUT_S - (time.time() - start)))
            except subprocess.TimeoutExpired:
                p.kill()
                self.fail(f"{name} did not finish:\n" + self.log_text(log))
            text = self.log_text(log)
            self.assertEqual(code, 0, f"{name} exited {code}:\n{text}")
            self.assertIn(f"stop: {A_TRIALS if name == 'A' else B_TRIALS} trials done (--trials)", text)
        played = time.time() - start
        print(f"  the study played in {played:.1f} s")
        print("  A's last lines:\n    " + "\n    ".join(self.log_text(a_log).splitlines()[-3:]))

        # Every trial stored exactly once, no run done twice.
        _, _, t = self.server.json("GET", f"/studies/{self.sid}/trials", role="read", expect=200)
        trials = t["trials"]
        self.assertEqual(len(trials), TOTAL_TRIALS)
        client_ids = [x["client_id"] for x in trials]
        self.assertEqual(len(set(client_ids)), TOTAL_TRIALS)
        run_ids = [x["run_id"] for x in trials]
        self.assertNotIn(None, run_ids)
        self.assertEqual(len(set(run_ids)), TOTAL_TRIALS, "a run was done twice")
        for x in trials:
            self.assertEqual(x["client_id"], f"tune:{x['operator']}:run{x['run_id']}")
        by_operator = {}
        for x in trials:
            by_operator[x["operator"]] = by_operator.get(x["operator"], 0) + 1
        print("  trials by machine:", by_operator)
        self.assertEqual(by_operator, {"A": A_TRIALS, "B": B_TRIALS, "C": VICTIM_DONE})
        # The results are what the machine computes for each run (same seed, same run id): nothing lost or mixed up.
        runs = {r["id"]: r for r in self.server.json("GET", f"/studies/{self.sid}/runs", role="read")[2]["runs"]}
        for x in trials:
            run = runs[x["run_id"]]
            out = subprocess.run([sys.executable, MACHINE, "--seed", "16"], input=json.dumps(
                {"run_id": run["id"], "settings": run["settings"], "coded": run["coded"]}), text=True,
                capture_output=True, env=dict(os.environ, **{"FT_" + k: repr(v) for k, v in run["settings"].items()}),
                check=True)
            self.assertEqual(x["responses"]["success"]["successes"], json.loads(out.stdout)["successes"], x["id"])
        # The plan: every design run done; the rest added runs (adopted suggestions), each done; nothing held.
        self.assertTrue(all(runs[i]["status"] == "done" for i in design_ids),
                        [(i, runs[i]["status"], runs[i]["claimed_by"]) for i in design_ids if runs[i]["status"] != "done"])
        added = [r for r in runs.values() if r["source"] == "added"]
        self.assertEqual(len(added), TOTAL_TRIALS - DESIGN_RUNS)
        self.assertTrue(all(r["status"] == "done" and r["reason"] in ("explore", "confirm", "augment", "relocate")
                            for r in added), added)
        self.assertTrue(all(r["claimed_by"] is None for r in runs.values()))
        print("  added runs by reason:", {k: sum(1 for r in added if r["reason"] == k)
                                          for k in sorted({r["reason"] for r in added})})
        # C's run was reclaimed after its lease: the audit log's expiry names C, and A or B did it.
        hung_trial = next(x for x in trials if x["run_id"] == hung_run)
        self.assertIn(hung_trial["operator"], ("A", "B"))
        con = sqlite3.connect(f"file:{self.server.db}?mode=ro", uri=True)
        try:
            expired = [json.loads(d) for (d,) in con.execute(
                "SELECT detail FROM audit_log WHERE action = 'run.lease_expired' AND study_id = ?", (self.sid,))]
            claims = [json.loads(d) for (d,) in con.execute(
                "SELECT detail FROM audit_log WHERE action = 'run.claim' AND study_id = ? ORDER BY id", (self.sid,))]
        finally:
            con.close()
        print(f"  run {hung_run}: lease of C expired {expired}, done by {hung_trial['operator']}")
        self.assertEqual([(e["run"], e["client"]) for e in expired], [(hung_run, "C")])
        reclaims = [cl for cl in claims if cl["run"] == hung_run]
        self.assertEqual([cl["client"] for cl in reclaims], ["C", hung_trial["operator"]])
        self.assertEqual(len(claims), TOTAL_TRIALS + 1, "one claim per trial, and C's lost one")
        self.assertEqual(metric(self.server, "fieldtune_run_leases_active"), 0)
        self.assertGreaterEqual(metric(self.server, "fieldtune_run_lease_expiries_total"), 1)
        self.assertGreaterEqual(metric(self.server, "fieldtune_run_claims_total"), TOTAL_TRIALS + 1)

        # The answer.
        _, _, optimum = self.server.json("GET", f"/studies/{self.sid}/optimum", role="read", expect=200)
        rec = optimum["recommended"]
        print("  /optimum recommended:", json.dumps(rec["settings"]["actual"]), "predicted",
              round(rec["predicted"], 2), "CI", [round(v, 2) for v in rec["ci"]])
        for s in optimum.get("solutions", [])[:1]:
            print("  /optimum model solution:", json.dumps(s.get("settings", {}).get("actual")),
                  "predicted", s.get("predicted"))

        # A fourth machine without --keep-going stops before claiming when the suggestions say the confirmation is
        # done; else it claims (and SIGINT releases the claim).
        _, _, sug = self.server.json("GET", f"/studies/{self.sid}/suggestions?count=1", role="read", expect=200)
        print("  confirm_done:", sug["confirm_done"], "confirmation:", sug["confirmation"])
        d, d_log = self.tune("D", 0, keep_going=False, lease=60)
        if sug["confirm_done"]:
            self.assertEqual(d.wait(timeout=60), 0, self.log_text(d_log))
            self.assertIn("the suggestions say the confirmation is done", self.log_text(d_log))
        else:
            d.wait(timeout=60)
        self.assertEqual(len(self.server.json("GET", f"/studies/{self.sid}/trials", role="read")[2]["trials"]),
                         TOTAL_TRIALS)

    def test_sigint_releases_the_claim(self):
        _, _, study = self.server.json("POST", "/studies", api_test.SEED_STUDY, expect=201)
        self.sid = study["id"]
        marker = os.path.join(self.tmp, "e_hung_on_run")
        e, e_log = self.tune("E", 5, ["--hang-after", "0", "--marker", marker,
                                      "--count-file", os.path.join(self.tmp, "e_runs")], lease=60)
        deadline = time.time() + 60
        while read_marker(marker) is None:
            self.assertLess(time.time(), deadline, self.log_text(e_log))
            time.sleep(0.05)
        run_id = read_marker(marker)
        held = {r["id"]: r["claimed_by"] for r in self.server.json("GET", f"/studies/{self.sid}/runs",
                                                                      role="read")[2]["runs"]}
        self.assertEqual(held[run_id], "E")
        e.send_signal(signal.SIGINT)
        self.assertEqual(e.wait(timeout=30), 130, self.log_text(e_log))
        text = self.log_text(e_log)
        print("  E:", text.splitlines()[-2:])
        self.assertIn(f"released run {run_id}", text)
        held = {r["id"]: r["claimed_by"] for r in self.server.json("GET", f"/studies/{self.sid}/runs",
                                                                      role="read")[2]["runs"]}
        self.assertIsNone(held[run_id])


if __name__ == "__main__":
    run_unittests(vars(api_test), required=("data",))  # --binary and --data into api_test.ARGS
