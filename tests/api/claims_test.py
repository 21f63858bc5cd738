"""API test of the work queue (issue 16) against the real `fieldtune serve` binary: POST /studies/{id}/runs:claim,
…/runs/{rid}:heartbeat and :release. Eight concurrent claimers get eight different runs (the first eight of the plan
in run order); a claimer asking again gets its own run; a heartbeat, a release and an expired lease (2 s) each change
who may claim a run (the audit log records the expiry); a trial for the run completes the claim; once the plan is
done a claim adopts the top suggestion (the same point GET /suggestions answers for that state); and each bad input
(negative lease, unknown run, wrong role, someone else's run, a trial for someone else's run) is its own problem with
nothing changed.

Usage: claims_test.py --binary PATH/fieldtune --data tests/data
"""
import json
import math
import sqlite3
import threading
import time
import unittest

import api_test
from fieldtune_server import ServerCase, assert_problem, metric, run_unittests

LEASE_S = 2.0            # the short lease
SLACK_S = 0.6            # past a lease's end before we look (the lease thread wakes at the end + 1 ms)
MIN_DISTANCE = 0.15      # core SuggestOptions::min_distance (coded)
SETTING_TOL = 1e-9       # natural values are stored as computed (JSON doubles)


class ClaimsTest(ServerCase):
    # ---- helpers -------------------------------------------------------------------------------------------------
    def new_study(self):
        return api_test.create_seed(self.server)

    def runs(self, sid):
        _, _, out = self.server.json("GET", f"/studies/{sid}/runs", role="read", expect=200)
        return out["runs"]

    def claim(self, sid, client, lease=60, expect=None):
        return self.server.json("POST", f"/studies/{sid}/runs:claim", {"client": client, "lease_seconds": lease},
                                role="field", expect=expect)

    def lease_call(self, sid, rid, verb, client, lease=None, expect=None):
        body = {"client": client}
        if lease is not None:
            body["lease_seconds"] = lease
        return self.server.json("POST", f"/studies/{sid}/runs/{rid}:{verb}", body, role="field", expect=expect)

    def holders(self, sid):
        return {r["id"]: r["claimed_by"] for r in self.runs(sid)}

    def audit(self, action, sid):
        con = sqlite3.connect(f"file:{self.server.db}?mode=ro", uri=True)
        try:
            return [json.loads(d) for (d,) in con.execute(
                "SELECT detail FROM audit_log WHERE action = ? AND study_id = ? ORDER BY id", (action, sid))]
        finally:
            con.close()

    def state(self, sid):
        _, _, t = self.server.json("GET", f"/studies/{sid}/trials", role="read", expect=200)
        con = sqlite3.connect(f"file:{self.server.db}?mode=ro", uri=True)
        try:
            audit_rows = con.execute("SELECT count(*) FROM audit_log").fetchone()[0]
        finally:
            con.close()
        return json.dumps([self.runs(sid), t, audit_rows], sort_keys=True)

    def expect_problem(self, method, path, body, status, slug, role="field", sid=None, pointer=None):
        before = self.state(sid)
        problem = assert_problem(self, method, f"{path} {json.dumps(body)}",
                                 self.server.request(method, path, body, role=role), status, slug, pointer)
        self.assertEqual(self.state(sid), before, "a refused request changed the data")
        return problem

    # ---- tests -----------------------------------------------------------------------------------------------------
    def test_1_eight_concurrent_claimers_get_eight_different_runs(self):
        study = self.new_study()
        sid = study["id"]
        claims_before = metric(self.server, "fieldtune_run_claims_total")
        start = threading.Barrier(8)
        results = {}

        def claimer(i):
            start.wait()
            results[i] = self.claim(sid, f"rig-{i}")

        threads = [threading.Thread(target=claimer, args=(i,)) for i in range(8)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        ids = {i: r[2]["id"] for i, r in results.items()}
        print("  claimed:", sorted(ids.values()))
        self.assertEqual([results[i][0] for i in range(8)], [201] * 8)
        self.assertEqual(len(set(ids.values())), 8, "two claimers got the same run")
        # They are the first eight runs of the plan in run order (the design's runs come first).
        by_order = sorted(study["runs"], key=lambda r: (r["run_order"], r["id"]))
        self.assertEqual(sorted(ids.values()), sorted(r["id"] for r in by_order[:8]))
        holders = self.holders(sid)
        for i, rid in ids.items():
            self.assertEqual(holders[rid], f"rig-{i}")
            self.assertEqual(results[i][2]["claimed_by"], f"rig-{i}")
            self.assertFalse(results[i][2]["own"])
        self.assertEqual(sum(1 for h in holders.values() if h is not None), 8)
        # Asking again: each gets its own run back (200, own), nothing new is claimed.
        for i in range(8):
            status, _, again = self.claim(sid, f"rig-{i}")
            self.assertEqual((status, again["id"], again["own"]), (200, ids[i], True))
        self.assertEqual(metric(self.server, "fieldtune_run_claims_total") - claims_before, 8)
        self.assertEqual(len(self.audit("run.claim", sid)), 8)
        for i, rid in ids.items():  # clean up for the gauge checks of the other tests
            self.lease_call(sid, rid, "release", f"rig-{i}", expect=200)

    def test_2_heartbeat_release_and_expiry_change_who_may_claim(self):
        sid = self.new_study()["id"]
        first = sorted(self.runs(sid), key=lambda r: (r["run_order"], r["id"]))
        r1, r2 = first[0]["id"], first[1]["id"]
        _, _, a = self.claim(sid, "A", LEASE_S, expect=201)
        self.assertEqual(a["id"], r1)
        t0 = time.time()
        # Heartbeat: at 1.2 s A extends its lease by another 2 s; at 2.6 s (past the first lease) r1 is still A's.
        time.sleep(1.2)
        _, _, hb = self.lease_call(sid, r1, "heartbeat", "A", LEASE_S, expect=200)
        self.assertEqual(hb["claimed_by"], "A")
        self.assertGreater(hb["lease_expires_at"], a["lease_expires_at"])
        time.sleep(max(0.0, t0 + LEASE_S + SLACK_S - time.time()))
        _, _, b = self.claim(sid, "B", 60, expect=201)
        print(f"  after A's heartbeat, B claims run {b['id']} (A holds {r1})")
        self.assertEqual(b["id"], r2, "the heartbeat did not keep run 1 A's")
        # Release: A gives r1 back; C now claims r1 (the first free run), B keeps r2.
        _, _, rel = self.lease_call(sid, r1, "release", "A", expect=200)
        self.assertIsNone(rel["claimed_by"])
        self.assertEqual(self.audit("run.release", sid), [{"run": r1, "client": "A"}])
        _, _, c = self.claim(sid, "C", LEASE_S, expect=201)
        self.assertEqual(c["id"], r1)
        # Expiry: C never heartbeats; after 2 s r1 is free again (the sheet shows nobody, the audit log says so) and D
        # claims it; C's late heartbeat is refused.
        expiries_before = metric(self.server, "fieldtune_run_lease_expiries_total")
        time.sleep(LEASE_S + SLACK_S)
        self.assertIsNone(self.holders(sid)[r1])
        expired = self.audit("run.lease_expired", sid)
        print("  audit run.lease_expired:", expired)
        self.assertEqual([(e["run"], e["client"]) for e in expired], [(r1, "C")])
        self.assertEqual(expired[0]["lease_expires_at"], c["lease_expires_at"])
        self.assertEqual(metric(self.server, "fieldtune_run_lease_expiries_total") - expiries_before, 1)
        _, _, d = self.claim(sid, "D", 60, expect=201)
        self.assertEqual(d["id"], r1)
        problem = self.expect_problem("POST", f"/studies/{sid}/runs/{r1}:heartbeat", {"client": "C"}, 409,
                                      "claim-conflict", sid=sid)
        self.assertEqual((problem["state"], problem["claimed_by"]), ("claimed_by_other", "D"))
        for rid, client in ((r1, "D"), (r2, "B")):
            self.lease_call(sid, rid, "release", client, expect=200)
        self.assertEqual(metric(self.server, "fieldtune_run_leases_active"), 0)

    def test_3_a_trial_completes_the_claim(self):
        study = self.new_study()
        sid = study["id"]
        _, _, a = self.claim(sid, "A", expect=201)
        _, _, b = self.claim(sid, "B", expect=201)
        active = metric(self.server, "fieldtune_run_leases_active")
        # B may not submit a result for A's run while A holds it (a claim taken back is not done twice) ...
        self.expect_problem("POST", f"/studies/{sid}/trials",
                            {"run_id": a["id"], "responses": {"success": 50}, "client": "B"}, 409, "conflict", sid=sid)
        # ... A may.
        body = {"run_id": a["id"], "responses": {"success": {"successes": 61, "attempts": 100}}, "client": "A",
                "client_id": "A-1"}
        _, _, trial = self.server.json("POST", f"/studies/{sid}/trials", body, role="field", expect=201)
        run = next(r for r in self.runs(sid) if r["id"] == a["id"])
        self.assertEqual((run["status"], run["claimed_by"], run["lease_expires_at"]), ("done", None, None))
        self.assertEqual(run["trial_ids"], [trial["id"]])
        self.assertEqual(self.audit("run.complete", sid), [{"run": a["id"], "client": "A", "trial": trial["id"]}])
        self.assertEqual(metric(self.server, "fieldtune_run_leases_active"), active - 1)
        # A's next claim is a new run: the first free one after B's.
        _, _, again = self.claim(sid, "A", expect=201)
        order = [r["id"] for r in sorted(study["runs"], key=lambda r: (r["run_order"], r["id"]))]
        self.assertEqual(again["id"], order[2])
        self.assertNotIn(again["id"], (a["id"], b["id"]))
        # The replayed submission (same client_id) stores nothing more and leaves A's new claim alone.
        status, _, replay = self.server.json("POST", f"/studies/{sid}/trials", body, role="field")
        self.assertEqual((status, replay["id"]), (200, trial["id"]))
        self.assertEqual(self.holders(sid)[again["id"]], "A")
        for rid, client in ((again["id"], "A"), (b["id"], "B")):
            self.lease_call(sid, rid, "release", client, expect=200)

    def test_4_bad_input_is_its_own_problem_and_changes_nothing(self):
        sid = self.new_study()["id"]
        _, _, a = self.claim(sid, "A", expect=201)
        claim = f"/studies/{sid}/runs:claim"
        self.expect_problem("POST", claim, {"client": "B", "lease_seconds": -5}, 422, "out-of-range", sid=sid,
                            pointer="/lease_seconds")
        self.expect_problem("POST", claim, {"client": "B", "lease_seconds": 0}, 422, "out-of-range", sid=sid,
                            pointer="/lease_seconds")
        self.expect_problem("POST", claim, {"lease_seconds": 5}, 400, "missing-field", sid=sid, pointer="/client")
        self.expect_problem("POST", claim, {"client": ""}, 422, "invalid-value", sid=sid, pointer="/client")
        self.expect_problem("POST", claim, {"client": "B", "lease": 5}, 400, "unknown-field", sid=sid)
        self.expect_problem("POST", claim, {"client": "B"}, 403, "forbidden", role="read", sid=sid)
        self.expect_problem("POST", f"/studies/{sid}/runs/{a['id']}:heartbeat", {"client": "A"}, 403, "forbidden",
                            role="read", sid=sid)
        self.expect_problem("POST", "/studies/999999/runs:claim", {"client": "B"}, 404, "not-found", sid=sid)
        self.expect_problem("POST", f"/studies/{sid}/runs/999999:heartbeat", {"client": "A"}, 404, "not-found", sid=sid)
        self.expect_problem("POST", f"/studies/{sid}/runs/999999:release", {"client": "A"}, 404, "not-found", sid=sid)
        p = self.expect_problem("POST", f"/studies/{sid}/runs/{a['id']}:heartbeat", {"client": "B", "lease_seconds": 5},
                                409, "claim-conflict", sid=sid)
        self.assertEqual((p["run_id"], p["state"], p["claimed_by"]), (a["id"], "claimed_by_other", "A"))
        p = self.expect_problem("POST", f"/studies/{sid}/runs/{a['id']}:release", {"client": "B"}, 409,
                                "claim-conflict", sid=sid)
        self.assertEqual(p["state"], "claimed_by_other")
        other = next(r for r in self.runs(sid) if r["claimed_by"] is None)
        p = self.expect_problem("POST", f"/studies/{sid}/runs/{other['id']}:release", {"client": "A"}, 409,
                                "claim-conflict", sid=sid)
        self.assertEqual((p["state"], p["claimed_by"]), ("not_claimed", None))
        self.expect_problem("POST", f"/studies/{sid}/runs/{a['id']}:heartbeat",
                            {"client": "A", "lease_seconds": -1}, 422, "out-of-range", sid=sid,
                            pointer="/lease_seconds")
        self.lease_call(sid, a["id"], "release", "A", expect=200)

    def test_5_after_the_plan_a_claim_adopts_the_top_suggestion(self):
        study = self.new_study()
        sid = study["id"]
        api_test.post_seed_results(unittest.TestCase(), self.server, study)
        _, _, sug = self.server.json("GET", f"/studies/{sid}/suggestions?count=1", role="read", expect=200)
        top = sug["suggestions"][0]
        status, _, x = self.claim(sid, "X", expect=201)
        print(f"  top suggestion {top['reason']} {top['settings']['actual']} -> claimed run {x['id']} {x['reason']}")
        self.assertTrue(x["added"])
        self.assertEqual((x["source"], x["reason"], x["run_order"], x["claimed_by"]), ("added", top["reason"], 18, "X"))
        for key, value in top["settings"]["actual"].items():
            self.assertLessEqual(abs(x["settings"][key] - value), SETTING_TOL, key)
        self.assertEqual(len(self.audit("run.create", sid)), 1)
        # A second claimer gets another new run; it keeps the minimum distance from X's pending run (unless both are
        # confirmation replicates, which share their setting).
        _, _, y = self.claim(sid, "Y", expect=201)
        self.assertEqual((y["run_order"], y["added"]), (19, True))
        dist = math.sqrt(sum((x["coded"][k] - y["coded"][k]) ** 2 for k in x["coded"]))
        print(f"  second claim {y['reason']} at coded distance {dist:.3f}")
        if not (x["reason"] == "confirm" and y["reason"] == "confirm"):
            self.assertGreaterEqual(dist, MIN_DISTANCE - 1e-9)
        for run, client in ((x, "X"), (y, "Y")):
            self.lease_call(sid, run["id"], "release", client, expect=200)


if __name__ == "__main__":
    run_unittests(vars(api_test), required=("data",))  # --binary and --data into api_test.ARGS
