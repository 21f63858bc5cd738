"""API test of POST /studies/{id}/runs (one click turns a suggestion into a run on the sheet), against the real
`fieldtune serve` binary: the added run is the next on the sheet (std/run order 18 after the seed's 17), pending
until a trial names it, listed with source "added" and its reason (design runs: source "design"), replayed once per
client_id, fed to the suggestions as a pending point (never as a planned design run), and every refused request leaves
the database as it was. DELETE /studies/{id}/runs/{rid} takes an added run nobody ran off the sheet again (audited
run.remove; a design run, a run with a trial, a claimed run or an archived study's is 409 with its state).

Usage: runs_test.py --binary PATH/fieldtune --data tests/data
"""
import json
import math
import sqlite3
import unittest

import api_test
from fieldtune_server import ServerCase, assert_problem, run_unittests

SETTING_TOL = 1e-9  # natural values are stored as sent (JSON doubles)


def coded(study, settings):
    return [(settings[f["key"]] - (f["low"] + f["high"]) / 2) / ((f["high"] - f["low"]) / 2) for f in study["factors"]]


def distance(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


class SeedRunsCase(ServerCase):
    """One server per test class with the seed study and its 17 results."""

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.study = api_test.create_seed(cls.server)
        cls.sid = cls.study["id"]
        api_test.post_seed_results(unittest.TestCase(), cls.server, cls.study)

    def runs(self, sid=None):
        _, _, out = self.server.json("GET", f"/studies/{sid or self.sid}/runs", role="read", expect=200)
        return out["runs"]


class AddRunTest(SeedRunsCase):
    """POST /studies/{id}/runs: the adopted suggestion on the sheet."""

    def state(self, sid=None):
        sid = sid or self.sid
        _, _, t = self.server.json("GET", f"/studies/{sid}/trials", role="read", expect=200)
        _, _, s = self.server.json("GET", f"/studies/{sid}", role="read", expect=200)
        return json.dumps([self.runs(sid), t, s], sort_keys=True)

    def expect_problem(self, path, body, status, slug, pointer=None, role="field", sid=None):
        before = self.state(sid)
        assert_problem(self, "POST", f"{path} {json.dumps(body)[:80]}", self.server.request("POST", path, body, role=role),
                       status, slug, pointer)
        self.assertEqual(self.state(sid), before, "a refused request changed the data")

    def test_1_adopted_suggestion_is_the_next_pending_run_and_blocks_nearby_suggestions(self):
        _, _, sug = self.server.json("GET", f"/studies/{self.sid}/suggestions?count=5", role="read", expect=200)
        pick = next(s for s in sug["suggestions"] if s["reason"] != "planned")
        settings = pick["settings"]["actual"]
        outside = any(abs(c) > 1 + 1e-9 for c in pick["settings"]["coded"].values())
        print("  adopting", pick["reason"], settings, "outside" if outside else "inside")
        body = {"settings": settings, "reason": pick["reason"], "client_id": "adopt-1", "allow_outside": outside}
        _, headers, run = self.server.json("POST", f"/studies/{self.sid}/runs", body, role="field", expect=201)
        print("  added run:", run)
        self.assertEqual(run["std_order"], 18, "one past the design's 17")
        self.assertEqual(run["run_order"], 18)
        self.assertEqual(run["status"], "pending")
        self.assertEqual(run["trial_ids"], [])
        self.assertEqual(run["reason"], pick["reason"])
        self.assertEqual(run["client_id"], "adopt-1")
        for key, value in settings.items():
            self.assertLessEqual(abs(run["settings"][key] - value), SETTING_TOL, key)
        self.assertNotIn("idempotent-replayed", headers)

        # The same client_id again: the same run, nothing added.
        _, headers, again = self.server.json("POST", f"/studies/{self.sid}/runs", body, role="field", expect=200)
        self.assertEqual(headers.get("idempotent-replayed"), "true")
        self.assertEqual(again["id"], run["id"])
        runs = self.runs()
        self.assertEqual(len(runs), 18)
        self.assertEqual([r["run_order"] for r in runs], list(range(1, 19)), "the sheet in run order, added run last")
        self.assertEqual(runs[-1]["id"], run["id"])
        self.assertEqual(runs[-1]["status"], "pending")
        self.assertEqual(sum(r["status"] == "done" for r in runs), 17)
        # The sheet says where each run came from: the design's 17, then the added one with why it was added.
        print("  sources:", [(r["run_order"], r["source"], r["reason"]) for r in runs[-2:]])
        self.assertEqual([(r["source"], r["reason"]) for r in runs[:-1]], [("design", "")] * 17)
        self.assertEqual((runs[-1]["source"], runs[-1]["reason"]), ("added", pick["reason"]))
        self.assertEqual((run["source"], again["source"], again["reason"]), ("added", "added", pick["reason"]))

        # Suggest sees it as a pending point, not a design run: never listed as planned, nothing suggested near it.
        _, _, sug = self.server.json("GET", f"/studies/{self.sid}/suggestions?count=5", role="read", expect=200)
        got = sug["suggestions"]
        print("  suggestions after adopting:", [(s["reason"], s.get("run_id"), s["settings"]["actual"]) for s in got])
        self.assertTrue(got, "suggestions after adopting")
        self.assertEqual([s for s in got if s["reason"] == "planned" or "run_id" in s], [], "no planned suggestion")
        at = coded(self.study, run["settings"])
        for s in got:
            d = distance(at, coded(self.study, s["settings"]["actual"]))
            print(f"  {s['reason']} at coded distance {d:.4f} (min {api_test.MIN_SUGGESTION_DISTANCE})")
            self.assertGreaterEqual(d, api_test.MIN_SUGGESTION_DISTANCE - 1e-9)

        # A trial for it marks it done.
        _, _, trial = self.server.json("POST", f"/studies/{self.sid}/trials",
                                       {"run_id": run["id"], "responses": {"success": 70}, "client_id": "adopt-1-result"},
                                       role="field", expect=201)
        done = self.runs()[-1]
        self.assertEqual(done["status"], "done")
        self.assertEqual(done["trial_ids"], [trial["id"]])
        # A replay now reports its current status.
        _, _, replay = self.server.json("POST", f"/studies/{self.sid}/runs", body, role="field", expect=200)
        self.assertEqual(replay["status"], "done")

    def test_2_refused_requests_change_nothing(self):
        path = f"/studies/{self.sid}/runs"
        inside = {"omega": 3.0, "theta": 150.0, "lM": 45.0}
        self.expect_problem(path, {"settings": {**inside, "omega": 3.6}}, 422, "outside-region", "/settings/omega")
        self.expect_problem(path, {"reason": "explore"}, 400, "missing-field", "/settings")
        self.expect_problem(path, {"settings": {"omega": 3.0, "theta": 150.0}}, 400, "missing-field", "/settings/lM")
        self.expect_problem(path, {"settings": {**inside, "speed": 1}}, 400, "unknown-field", "/settings/speed")
        self.expect_problem(path, {"settings": inside, "priority": 1}, 400, "unknown-field", "/priority")
        self.expect_problem(path, {"settings": {**inside, "theta": "150"}}, 400, "wrong-type", "/settings/theta")
        self.expect_problem(path, {"settings": inside, "reason": "planned"}, 422, "invalid-value", "/reason")
        self.expect_problem(path, {"settings": inside}, 403, "forbidden", role="read")
        self.expect_problem(path, {"settings": inside}, 401, "unauthorized", role=None)
        before = self.state()
        got, _, out = self.server.request("POST", "/studies/999/runs", {"settings": inside}, role="field")
        self.assertEqual(got, 404, out)
        got, _, out = self.server.request("POST", path, raw='{"settings": {"omega": NaN}}', role="field")
        self.assertEqual(got, 400, out)
        self.assertEqual(self.state(), before)

    def test_3_outside_with_allow_outside_then_archived_is_409(self):
        _, _, other = self.server.json("POST", "/studies", {**api_test.SEED_STUDY, "name": "to archive"}, expect=201)
        sid = other["id"]
        _, _, run = self.server.json("POST", f"/studies/{sid}/runs",
                                     {"settings": {"omega": 3.6, "theta": 150, "lM": 45}, "allow_outside": True},
                                     role="field", expect=201)
        self.assertTrue(run["outside_region"])
        self.assertEqual((run["source"], run["reason"]), ("added", "manual"))
        # Its design runs are all pending: the planned suggestions are design runs only, never the added run.
        _, _, sug = self.server.json("GET", f"/studies/{sid}/suggestions?count=20", role="read", expect=200)
        planned = [s["run_id"] for s in sug["suggestions"] if s["reason"] == "planned"]
        print(f"  planned suggestions of the fresh study: {len(planned)} run ids {planned}")
        self.assertEqual(len(planned), 17)
        self.assertNotIn(run["id"], planned)
        self.assertEqual((run["std_order"], run["run_order"]), (18, 18))
        self.server.json("PATCH", f"/studies/{sid}", {"archived": True}, expect=200)
        self.expect_problem(f"/studies/{sid}/runs", {"settings": {"omega": 3.0, "theta": 150, "lM": 45}}, 409,
                            "conflict", sid=sid)
        self.assertEqual(len(self.runs(sid)), 18)


class RemoveRunTest(SeedRunsCase):
    """An adopted suggestion that will not be run goes off the sheet; nothing else does."""

    def suggestions(self):
        out = self.server.json("GET", f"/studies/{self.sid}/suggestions?count=4", role="read", expect=200)[2]
        return [(s["reason"], s["settings"]["actual"]) for s in out["suggestions"]]

    def add(self, settings, reason="explore", sid=None):
        return self.server.json("POST", f"/studies/{sid or self.sid}/runs", {"settings": settings, "reason": reason},
                                role="field", expect=201)[2]

    def refused(self, rid, state, sid=None):
        sid = sid or self.sid
        before = json.dumps(self.runs(sid), sort_keys=True)
        problem = assert_problem(self, "DELETE", f"run {rid}",
                                 self.server.request("DELETE", f"/studies/{sid}/runs/{rid}", role="field"), 409,
                                 "conflict")
        self.assertEqual((problem.get("run_id"), problem.get("state")), (rid, state))
        self.assertEqual(json.dumps(self.runs(sid), sort_keys=True), before, "a refused removal changed the sheet")

    def test_1_an_adopted_run_without_a_trial_is_removed_and_audited(self):
        before = self.suggestions()
        reason, settings = next(s for s in before if s[0] != "planned")
        run = self.add(settings, reason)
        self.assertEqual(len(self.runs()), 18)
        self.assertNotEqual(self.suggestions(), before, "the pending run keeps suggestions away from it")
        # A read token may not; a field token may (it adopted the suggestion).
        got, _, _ = self.server.request("DELETE", f"/studies/{self.sid}/runs/{run['id']}", role="read")
        self.assertEqual(got, 403)
        _, _, out = self.server.json("DELETE", f"/studies/{self.sid}/runs/{run['id']}", role="field", expect=200)
        print(f"  removed run {run['id']} ({reason} at {settings}): {out}")
        self.assertEqual(out["study_id"], self.sid)
        self.assertEqual((out["removed"]["id"], out["removed"]["reason"]), (run["id"], reason))
        self.assertEqual(out["removed"]["settings"], run["settings"])
        runs = self.runs()
        self.assertEqual(len(runs), 17)
        self.assertNotIn(run["id"], [r["id"] for r in runs])
        # The suggestions are those of the sheet without it again (the same state, deterministic).
        self.assertEqual(self.suggestions(), before)
        # Gone: a second removal is 404.
        assert_problem(self, "DELETE", "again", self.server.request("DELETE", f"/studies/{self.sid}/runs/{run['id']}",
                                                                     role="field"), 404, "not-found")
        # The audit log keeps what was removed and who removed it.
        db = sqlite3.connect(f"file:{self.server.db}?mode=ro", uri=True)
        try:
            rows = db.execute("SELECT actor, detail FROM audit_log WHERE action = 'run.remove' AND study_id = ?",
                              (self.sid,)).fetchall()
        finally:
            db.close()
        self.assertEqual(len(rows), 1)
        detail = json.loads(rows[0][1])
        print(f"  audit run.remove by {rows[0][0]}: {detail}")
        self.assertEqual(rows[0][0], "field-user")
        self.assertEqual((detail["run"], detail["reason"], detail["run_order"]), (run["id"], reason, 18))
        self.assertEqual(detail["settings"], [run["settings"][f["key"]] for f in self.study["factors"]])

    def test_2_design_runs_runs_with_trials_and_claimed_runs_stay(self):
        design = self.runs()[0]
        self.refused(design["id"], "design_run")
        done = self.add({"omega": 3.0, "theta": 150, "lM": 45}, "manual")
        self.server.json("POST", f"/studies/{self.sid}/trials", {"run_id": done["id"], "responses": {"success": 55}},
                         role="field", expect=201)
        self.refused(done["id"], "has_trial")
        # Even excluded, the trial names the run: it stays.
        trial = self.server.json("GET", f"/studies/{self.sid}/trials", role="read", expect=200)[2]["trials"][-1]
        self.server.json("POST", f"/studies/{self.sid}/trials/{trial['id']}:exclude", {"reason": "test"},
                         role="field", expect=200)
        self.refused(done["id"], "has_trial")
        held = self.add({"omega": 2.8, "theta": 165, "lM": 55}, "manual")
        _, _, claim = self.server.json("POST", f"/studies/{self.sid}/runs:claim", {"client": "rig-1", "lease_seconds": 60},
                                       role="field", expect=201)
        self.assertEqual(claim["id"], held["id"], "the only pending run")
        self.refused(held["id"], "claimed")
        self.server.json("POST", f"/studies/{self.sid}/runs/{held['id']}:release", {"client": "rig-1"}, role="field",
                         expect=200)
        self.server.json("DELETE", f"/studies/{self.sid}/runs/{held['id']}", role="field", expect=200)
        # Not a run of this study, or not a number: 404.
        for rid in ("999999", "abc"):
            assert_problem(self, "DELETE", rid, self.server.request("DELETE", f"/studies/{self.sid}/runs/{rid}",
                                                                     role="field"), 404, "not-found")

    def test_3_an_archived_studys_runs_stay(self):
        _, _, other = self.server.json("POST", "/studies", {**api_test.SEED_STUDY, "name": "archived"}, expect=201)
        run = self.add({"omega": 3.0, "theta": 150, "lM": 45}, "manual", sid=other["id"])
        self.server.json("PATCH", f"/studies/{other['id']}", {"archived": True}, expect=200)
        self.refused(run["id"], "archived", sid=other["id"])


if __name__ == "__main__":
    run_unittests(vars(api_test), required=("data",))  # --binary and --data into api_test.ARGS
