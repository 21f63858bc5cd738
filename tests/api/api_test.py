"""API integration tests: the real `fieldtune serve` binary on a free port with a temporary database.

Usage: api_test.py --binary PATH/fieldtune --data tests/data
The seed numbers are those of JIA Jiangming et al., Trans. CSAM 2022, 53(5): 86-92 (Table 2 data, ANOVA Table 3 and
the coded model), as restated in the project's seed README.
"""
import csv
import gzip
import http.client
import json
import os
import socket
import subprocess
import threading
import time
import unittest

from fieldtune_server import Server, TOKENS, assert_problem, next_sse_event, run_unittests

ARGS = None

# The paper's published values and the tolerances their printed rounding allows.
COEF_TOL = 0.001      # coefficients printed to 2-3 decimals (6.625, 7.975 exact in the data)
F_TOL = 0.006         # F printed to 2 decimals
P_TOL = 0.0001        # p printed to 4 decimals
SS_TOL = 0.01         # SS printed to 2 decimals
R2_TOL = 0.0006       # R² printed to 3 decimals
SETTING_TOL = 1e-9    # natural settings computed from coded +-1
OPTIMUM_SETTING_TOL = 1e-4  # the optimiser's corner, within NLopt's tolerance of the cube vertex
MIN_SUGGESTION_DISTANCE = 0.15  # core SuggestOptions::min_distance (coded units)
PAPER_COEFFICIENTS = {"Intercept": 40.80, "A": 6.625, "B": -3.125, "C": -6.25, "AB": 9.25, "AC": -6.00,
                      "BC": 13.50, "A^2": 7.975, "B^2": 6.475, "C^2": 7.225}
PAPER_ANOVA = {  # source: (SS, df, F, p); None where the paper prints nothing
    "model": (2698.45, 9, 5.87, 0.0146), "A": (351.12, 1, 6.87, 0.0343), "B": (78.13, 1, 1.53, 0.2561),
    "C": (312.50, 1, 6.12, 0.0426), "AB": (342.25, 1, 6.70, 0.0360), "AC": (144.00, 1, 2.82, 0.1370),
    "BC": (729.00, 1, 14.27, 0.0069), "A^2": (267.79, 1, 5.24, 0.0558), "B^2": (176.53, 1, 3.46, 0.1054),
    "C^2": (219.79, 1, 4.30, 0.0767), "residual": (357.55, 7, None, None),
    "lack_of_fit": (216.75, 3, 2.05, 0.2492), "pure_error": (140.80, 4, None, None),
    "total": (3056.00, 16, None, None)}
PAPER_R2 = 0.883

FACTORS = [{"key": "omega", "label": "主动手指角速度", "unit": "rad/s", "low": 2.62, "high": 3.39},
           {"key": "theta", "unit": "deg", "low": 140, "high": 170},
           {"key": "lM", "unit": "mm", "low": 40, "high": 58}]
RESPONSES = [{"key": "success", "unit": "%", "goal": "maximize", "min_value": 0, "max_value": 100}]
SEED_STUDY = {"name": "Tea shoot picker (seed)", "factors": FACTORS, "responses": RESPONSES,
              "design": {"type": "box_behnken", "centre_points": 5}}


def read_seed_rows():
    path = os.path.join(ARGS.data, "tea_bbd_midpoint.csv")
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(lines)]


def check(case, label, expected, actual, tol):
    print(f"  {label}: expected {expected} actual {actual} (tol {tol})")
    case.assertIsNotNone(actual, label)
    case.assertLessEqual(abs(expected - actual), tol, label)


def create_seed(server):
    _, _, study = server.json("POST", "/studies", SEED_STUDY, expect=201)
    return study


def seed_values(study):
    """Pairs each planned run with its result from the paper's table (matched on settings; centre runs in order)."""
    rows = read_seed_rows()
    used = set()
    pairs = []
    for run in study["runs"]:
        s = run["settings"]
        match = next(i for i, r in enumerate(rows) if i not in used and abs(r["omega"] - s["omega"]) < 1e-9
                     and abs(r["theta"] - s["theta"]) < 1e-9 and abs(r["lM"] - s["lM"]) < 1e-9)
        used.add(match)
        pairs.append((run, rows[match]["success"]))
    return pairs


def post_seed_results(case, server, study):
    """Posts the 17 results by run_id with a client_id each; returns the trial ids."""
    ids = []
    pairs = seed_values(study)
    case.assertEqual(len(pairs), 17)
    for run, y in pairs:
        body = {"run_id": run["id"], "responses": {"success": y}, "operator": "Li",
                "client_id": f"seed-{run['std_order']}"}
        _, _, trial = server.json("POST", f"/studies/{study['id']}/trials", body, role="field", expect=201)
        ids.append(trial["id"])
    return ids


def check_paper_model(case, model):
    case.assertTrue(model["estimable"])
    case.assertEqual(model["n"], 17)
    coefs = {c["term"]: c["estimate"] for c in model["coefficients"]}
    for term, value in PAPER_COEFFICIENTS.items():
        check(case, f"coefficient {term}", value, coefs[term], COEF_TOL)
    anova = {r["source"]: r for r in model["anova"]}
    for source, (ss, df, f, p) in PAPER_ANOVA.items():
        row = anova[source]
        check(case, f"SS {source}", ss, row["ss"], SS_TOL)
        case.assertEqual(row["df"], df, source)
        if f is not None:
            check(case, f"F {source}", f, row["f"], F_TOL)
            check(case, f"p {source}", p, row["p"], P_TOL)
    check(case, "R²", PAPER_R2, model["fit"]["r2"], R2_TOL)


class SeedStudyTest(unittest.TestCase):
    """Create the seed study, post its 17 results, read the paper's analysis back; retries; restart."""

    def test_seed_study_end_to_end(self):
        server = Server(ARGS.binary).start()
        try:
            study = create_seed(server)
            sid = study["id"]
            self.assertEqual(len(study["runs"]), 17)
            self.assertEqual(study["factors"][0]["label"], "主动手指角速度")
            post_seed_results(self, server, study)

            _, headers, model = server.json("GET", f"/studies/{sid}/model?response=success", role="read",
                                            expect=200)
            check_paper_model(self, model)
            etag = headers["etag"]
            version = model["version"]

            # Same keys as `fieldtune analyze --format json` on the same data, and the same coefficients.
            cli = subprocess.run([ARGS.binary, "analyze", os.path.join(ARGS.data, "tea_bbd_midpoint.csv"),
                                  "--factor", "omega:2.62:3.39", "--factor", "theta:140:170", "--factor",
                                  "lM:40:58", "--response", "success", "--format", "json"],
                                 capture_output=True, text=True, check=True)
            offline = json.loads(cli.stdout)
            self.assertLessEqual(set(offline.keys()), set(model.keys()))
            for a, b in zip(offline["coefficients"], model["coefficients"]):
                self.assertEqual(a["term"], b["term"])
                self.assertAlmostEqual(a["estimate"], b["estimate"], places=9)
            # Per-run diagnostics only when asked for (issue 18), then the CLI's; everything else the same body.
            self.assertIsNone(model["diagnostics"])
            _, dheaders, with_diag = server.json("GET", f"/studies/{sid}/model?response=success&include=diagnostics",
                                                 role="read", expect=200)
            self.assertEqual(len(with_diag["diagnostics"]), 17)
            for a, b in zip(offline["diagnostics"], with_diag["diagnostics"]):
                for field in ("actual", "predicted", "leverage", "cooks_distance"):
                    self.assertAlmostEqual(a[field], b[field], places=9)
            self.assertEqual(dict(with_diag, diagnostics=None), model)
            self.assertNotEqual(dheaders["etag"], headers["etag"])
            self.assertEqual(server.request("GET", f"/studies/{sid}/model?include=residuals", role="read")[0], 400)
            # gzip when asked: the same document, compressed once per version, with its own ETag.
            status, gheaders, gz = server.request("GET", f"/studies/{sid}/model?response=success", role="read",
                                                  headers={"Accept-Encoding": "gzip, deflate"})
            self.assertEqual(status, 200)
            self.assertEqual(gheaders.get("content-encoding"), "gzip")
            self.assertEqual(json.loads(gzip.decompress(gz)), model)
            self.assertNotEqual(gheaders["etag"], headers["etag"])

            # If-None-Match with the current ETag: 304 and no body.
            status, _, body = server.request("GET", f"/studies/{sid}/model?response=success", role="read",
                                             headers={"If-None-Match": etag})
            self.assertEqual(status, 304)
            self.assertEqual(body, b"")

            # The same client_id with another result: 422 idempotency-key-reused naming the first trial, nothing
            # stored (Stripe's rule; it used to answer the first trial and drop the 99 silently).
            run = study["runs"][0]
            status, headers, reused = server.json(
                "POST", f"/studies/{sid}/trials",
                {"run_id": run["id"], "responses": {"success": 99}, "client_id": f"seed-{run['std_order']}"},
                role="field")
            self.assertEqual(status, 422)
            self.assertEqual(reused["type"], "urn:fieldtune:problem:idempotency-key-reused")
            self.assertNotIn("idempotent-replayed", headers)
            _, _, listed = server.json("GET", f"/studies/{sid}/trials", role="read", expect=200)
            first_trial = [t for t in listed["trials"] if t["client_id"] == f"seed-{run['std_order']}"]
            self.assertEqual(len(first_trial), 1)
            self.assertEqual(reused["trial_id"], first_trial[0]["id"])
            # The same request again: one trial stored, the first one returned (a replay).
            status, headers, replay = server.json(
                "POST", f"/studies/{sid}/trials",
                {"run_id": run["id"], "responses": first_trial[0]["responses"], "operator": "Li",
                 "client_id": f"seed-{run['std_order']}"}, role="field")
            self.assertEqual(status, 200)
            self.assertEqual(headers.get("idempotent-replayed"), "true")
            self.assertEqual(replay["id"], first_trial[0]["id"])
            # The Idempotency-Key header works the same way.
            body = {"settings": {"omega": 3.0, "theta": 150, "lM": 45}, "responses": {"success": 50}}
            other = server.json("POST", "/studies", dict(SEED_STUDY, name="keys"), expect=201)[2]
            first = server.json("POST", f"/studies/{other['id']}/trials", body, role="field",
                                headers={"Idempotency-Key": "k-1"}, expect=201)[2]
            second = server.json("POST", f"/studies/{other['id']}/trials", body, role="field",
                                 headers={"Idempotency-Key": "k-1"}, expect=200)[2]
            self.assertEqual(first["id"], second["id"])
            _, _, listed = server.json("GET", f"/studies/{sid}/trials", role="read", expect=200)
            self.assertEqual(len(listed["trials"]), 17)
            _, _, model_again = server.json("GET", f"/studies/{sid}/model?response=success", role="read")
            self.assertEqual(model_again["version"], version)

            # Runs: all done.
            _, _, runs = server.json("GET", f"/studies/{sid}/runs", role="read", expect=200)
            self.assertEqual([r["status"] for r in runs["runs"]], ["done"] * 17)

            # Incremental listing: nothing after the cursor.
            _, _, page = server.json("GET", f"/studies/{sid}/trials?after={listed['cursor']}", role="read")
            self.assertEqual(page["trials"], [])

            # Restart: everything is still there, with the same model version.
            self.assertEqual(server.stop(), 0)
            server.start()
            _, _, listed2 = server.json("GET", f"/studies/{sid}/trials", role="read", expect=200)
            self.assertEqual(len(listed2["trials"]), 17)
            _, headers2, model2 = server.json("GET", f"/studies/{sid}/model?response=success", role="read",
                                              expect=200)
            self.assertEqual(model2["version"], version)
            self.assertEqual(headers2["etag"], etag)
            check_paper_model(self, model2)
        finally:
            server.stop()

    def test_demo_study_and_archive(self):
        csv_path = os.path.join(ARGS.data, "tea_bbd_midpoint.csv")
        server = Server(ARGS.binary, extra_args=["--demo", csv_path]).start()
        try:
            _, _, studies = server.json("GET", "/studies", role="read", expect=200)
            self.assertEqual(len(studies["studies"]), 1)
            sid = studies["studies"][0]["id"]
            _, _, m = server.json("GET", f"/studies/{sid}/model", role="read", expect=200)
            check_paper_model(self, m)
            # Archived: hidden from the list, still readable, and closed to new trials (409).
            _, _, s = server.json("PATCH", f"/studies/{sid}", {"archived": True}, expect=200)
            self.assertTrue(s["archived"])
            _, _, studies = server.json("GET", "/studies", role="read", expect=200)
            self.assertEqual(studies["studies"], [])
            _, _, studies = server.json("GET", "/studies?archived=true", role="read", expect=200)
            self.assertEqual(len(studies["studies"]), 1)
            status, _, problem = server.json("POST", f"/studies/{sid}/trials",
                                             {"settings": {"omega": 3, "theta": 150, "lM": 45},
                                              "responses": {"success": 50}}, role="field")
            self.assertEqual((status, problem["type"]), (409, "urn:fieldtune:problem:conflict"))
            # A restart with --demo again adds nothing.
            self.assertEqual(server.stop(), 0)
            server.start()
            _, _, studies = server.json("GET", "/studies?archived=true", role="read", expect=200)
            self.assertEqual(len(studies["studies"]), 1)
        finally:
            server.stop()

    def test_exclude_include_and_correct(self):
        server = Server(ARGS.binary).start()
        try:
            study = create_seed(server)
            sid = study["id"]
            ids = post_seed_results(self, server, study)
            tid = ids[0]
            _, _, t = server.json("POST", f"/studies/{sid}/trials/{tid}:exclude", {"reason": "shoot was wet"},
                                  role="field", expect=200)
            self.assertTrue(t["excluded"])
            self.assertEqual(t["version"], 2)
            _, _, m = server.json("GET", f"/studies/{sid}/model", role="read")
            self.assertEqual(m["n"], 16)
            server.json("POST", f"/studies/{sid}/trials/{tid}:include", {"reason": "checked: fine"},
                        role="field", expect=200)
            _, _, m = server.json("GET", f"/studies/{sid}/model", role="read")
            check_paper_model(self, m)
            # Correction with If-Match of the current version (3), then a stale one.
            _, _, trials = server.json("GET", f"/studies/{sid}/trials", role="read")
            t = next(x for x in trials["trials"] if x["id"] == tid)
            self.assertEqual(t["version"], 3)
            original = t["responses"]["success"]
            body = {"run_id": t["run_id"], "responses": {"success": original + 10}, "reason": "typo"}
            _, _, fixed = server.json("PUT", f"/studies/{sid}/trials/{tid}", body, role="field",
                                      headers={"If-Match": '"3"'}, expect=200)
            self.assertEqual(fixed["version"], 4)
            self.assertEqual(fixed["responses"]["success"], original + 10)
            status, _, problem = server.json("PUT", f"/studies/{sid}/trials/{tid}", body, role="field",
                                             headers={"If-Match": '"3"'})
            self.assertEqual((status, problem["type"]), (412, "urn:fieldtune:problem:stale-version"))
            # After the correction /model and /suggestions are of one version, the corrected value in the data.
            _, _, m = server.json("GET", f"/studies/{sid}/model?include=diagnostics", role="read", expect=200)
            row = next(d for d in m["diagnostics"] if d["run"] == tid)
            self.assertEqual(row["actual"], original + 10)
            _, _, sug = server.json("GET", f"/studies/{sid}/suggestions?count=3", role="read", expect=200)
            self.assertEqual(sug["version"], m["version"])
            body["responses"]["success"] = original
            server.json("PUT", f"/studies/{sid}/trials/{tid}", body, role="field", headers={"If-Match": '"4"'},
                        expect=200)
            _, _, m = server.json("GET", f"/studies/{sid}/model", role="read")
            check_paper_model(self, m)
            # The audit trail keeps every row: trials list shows the final state, CSV export has 17 rows.
            status, headers, csv_body = server.request("GET", f"/studies/{sid}/export.csv", role="read")
            self.assertEqual(status, 200)
            self.assertTrue(headers["content-type"].startswith("text/csv"))
            # A BOM, the label and unit rows ('#', skipped on import), the header and the 17 rows.
            self.assertTrue(csv_body.startswith(b"\xef\xbb\xbf"))
            lines = csv_body.decode("utf-8-sig").strip().split("\r\n")
            self.assertEqual([l.split(",")[0] for l in lines[:3]], ["# label", "# unit", "trial_id"])
            self.assertEqual(len(lines), 20)
            # Export -> import into a fresh study of the same design gives the same model.
            other = server.json("POST", "/studies", dict(SEED_STUDY, name="reimport"), expect=201)[2]
            _, _, imported = server.json("POST", f"/studies/{other['id']}/import", raw=csv_body,
                                         content_type="text/csv", role="field", expect=201)
            self.assertEqual(imported["imported"], 17)
            _, _, m2 = server.json("GET", f"/studies/{other['id']}/model", role="read")
            check_paper_model(self, m2)
        finally:
            server.stop()

    def test_events_optimum_predict_suggestions_metrics(self):
        server = Server(ARGS.binary).start()
        try:
            study = create_seed(server)
            sid = study["id"]
            # Server-sent events: the current version first, then one event per new model version.
            conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=20)
            conn.request("GET", f"/api/v1/studies/{sid}/events",
                         headers={"Authorization": "Bearer " + TOKENS["read"]})
            resp = conn.getresponse()
            self.assertEqual(resp.status, 200)
            self.assertTrue(resp.getheader("Content-Type").startswith("text/event-stream"))

            def next_event():
                return next_sse_event(resp)

            self.assertEqual(next_event()["version"], 0)
            run = study["runs"][0]
            _, _, t = server.json("POST", f"/studies/{sid}/trials", {"run_id": run["id"],
                                  "responses": {"success": {"successes": 58, "attempts": 100}}}, role="field",
                                  expect=201)
            self.assertEqual(t["responses"]["success"]["value"], 58.0)
            self.assertEqual(next_event()["version"], t["model_version"])
            conn.close()

            # Suggestions before the model exists: the pending planned runs in run order.
            _, _, sug = server.json("GET", f"/studies/{sid}/suggestions?count=3", role="read", expect=200)
            self.assertEqual([s["reason"] for s in sug["suggestions"]], ["planned"] * 3)
            self.assertEqual(sug["suggestions"][0]["run_id"], study["runs"][1]["id"])

            # No model yet: no optimum, the response listed as not estimable. Its one trial is a count, so the
            # default is the quasi-binomial surface (a proportion by implication), not fitted yet; the least-squares
            # answer (the desirability with it) by name.
            _, _, opt = server.json("GET", f"/studies/{sid}/optimum", role="read", expect=200)
            self.assertEqual(opt["family"], "quasibinomial")
            self.assertEqual(opt["model_optima"], [])
            self.assertEqual(opt["not_estimable"], ["success"])
            _, _, opt = server.json("GET", f"/studies/{sid}/optimum?family=gaussian", role="read", expect=200)
            self.assertEqual(opt["model_optima"], [])
            self.assertEqual(opt["desirability"]["solutions"], [])
            self.assertFalse(opt["desirability"]["capped"])
            self.assertEqual(opt["not_estimable"], ["success"])

            pairs = seed_values(study)
            self.assertEqual(pairs[0][1], 58)  # the first run's result was posted as 58 of 100 attempts
            for r, y in pairs[1:14]:
                server.json("POST", f"/studies/{sid}/trials", {"run_id": r["id"], "responses": {"success": y}},
                            role="field", expect=201)
            # 14 of 17 runs done: the quadratic is estimable; the 3 pending runs come first (run order), and no other
            # suggestion duplicates a pending run (Suggest keeps 0.15 coded units away from them).
            _, _, sug = server.json("GET", f"/studies/{sid}/suggestions?count=5", role="read", expect=200)
            got = sug["suggestions"]
            print("  suggestions with 3 runs pending:", [(s["reason"], s["settings"]["actual"]) for s in got])
            pending = [r for r, _ in pairs[14:]]
            self.assertEqual([s.get("run_id") for s in got[:3]], [r["id"] for r in pending])
            self.assertEqual([s["reason"] for s in got[:3]], ["planned"] * 3)
            for s in got[3:]:
                self.assertIn(s["reason"], ["confirm", "augment", "explore", "relocate"])
                for r in pending:
                    coded = [(s["settings"]["actual"][f["key"]] - r["settings"][f["key"]]) / ((f["high"] - f["low"]) / 2)
                             for f in FACTORS]
                    self.assertGreater(sum(c * c for c in coded) ** 0.5, MIN_SUGGESTION_DISTANCE, "duplicates a pending run")
            for r, y in pairs[14:]:
                server.json("POST", f"/studies/{sid}/trials", {"run_id": r["id"], "responses": {"success": y}},
                            role="field", expect=201)
            # Predict at the design centre: the intercept 40.80 of the paper's coded model.
            _, _, pred = server.json("POST", f"/studies/{sid}/predict",
                                     {"settings": {"omega": 3.005, "theta": 155, "lM": 49}}, role="read",
                                     expect=200)
            check(self, "prediction at the centre", 40.80, pred["predictions"][0]["predicted"], COEF_TOL)
            # The model's maximum over the cube: 88.7 % at omega 3.39, theta 140, lM 40 (seed README), a corner
            # the Box-Behnken design never ran.
            _, _, opt = server.json("GET", f"/studies/{sid}/optimum", role="read", expect=200)
            best = opt["model_optima"][0]
            self.assertEqual((best["response"], best["goal"]), ("success", "maximize"))
            check(self, "model maximum (1 dp)", 88.7, round(best["predicted"], 1), 0)
            for key, value in {"omega": 3.39, "theta": 140.0, "lM": 40.0}.items():
                check(self, f"optimum {key}", value, best["settings"]["actual"][key], OPTIMUM_SETTING_TOL)
            for key, value in {"omega": 1.0, "theta": -1.0, "lM": -1.0}.items():
                check(self, f"optimum coded {key}", value, best["settings"]["coded"][key], OPTIMUM_SETTING_TOL)
            print("  model optimum flags:", best["flags"], "se", best["se"], "ci", best["ci"], "pi", best["pi"])
            self.assertTrue(best["flags"]["on_boundary"])
            self.assertTrue(best["flags"]["outside_design_hull"])
            self.assertTrue(best["flags"]["unvisited_corner"])
            self.assertLess(best["ci"][0], best["predicted"])
            self.assertLess(best["predicted"], best["ci"][1])
            self.assertLess(best["pi"][0], best["ci"][0])
            # The least-squares CI and PI reach 108.5 and 114.7 % here: clipped to the response's 0..100 % (issue 10).
            self.assertEqual(best["ci"][1], 100.0)
            self.assertEqual(best["pi"][1], 100.0)
            self.assertTrue(best["clipped"])
            # Design-Expert's default limits are the observed range 30..74 %: every point above 74 scores d = 1, so
            # the desirability answer is capped below the model's 88.7 %.
            des = opt["desirability"]
            goal = des["goals"][0]
            check(self, "default lower limit (lowest run)", 30.0, goal["lower"], SETTING_TOL)
            check(self, "default upper limit (best run)", 74.0, goal["upper"], SETTING_TOL)
            self.assertTrue(des["capped"])
            self.assertEqual(des["capped_responses"], ["success"])
            self.assertGreaterEqual(len(des["solutions"]), 1)
            check(self, "best overall desirability", 1.0, des["solutions"][0]["desirability"], SETTING_TOL)
            self.assertGreaterEqual(des["solutions"][0]["responses"][0]["predicted"], 74.0)
            # The sphere through the farthest planned run: radius sqrt(2) for a Box-Behnken design (edge midpoints).
            _, _, sph = server.json("GET", f"/studies/{sid}/optimum?region=sphere", role="read", expect=200)
            check(self, "sphere radius", 2 ** 0.5, sph["region"]["radius"], SETTING_TOL)
            coded = sph["model_optima"][0]["settings"]["coded"]
            self.assertLessEqual(sum(v * v for v in coded.values()) ** 0.5, 2 ** 0.5 + OPTIMUM_SETTING_TOL)
            server.json("GET", f"/studies/{sid}/optimum?region=ball", role="read", expect=400)
            # The paper's reported optimum under the design's own coding (omega centre 3.005): 75.08 %.
            _, _, pred = server.json("POST", f"/studies/{sid}/predict",
                                     {"settings": {"omega": 3.379, "theta": 152.994, "lM": 40.038}, "m": 3},
                                     role="read", expect=200)
            p = pred["predictions"][0]
            print("  paper optimum prediction:", p)
            check(self, "paper optimum (2 dp)", 75.08, round(p["predicted"], 2), 0)
            self.assertEqual(p["m"], 3)
            self.assertLess(p["ci"][0], p["predicted"])
            self.assertLess(p["predicted"], p["ci"][1])
            self.assertLess(p["pi"][0], p["ci"][0])
            self.assertGreater(p["pi"][1], p["ci"][1])
            self.assertFalse(p["flags"]["unvisited_corner"])
            # Suggestions with every run done: 5 distinct settings with reason codes, the same on a second call.
            _, _, sug = server.json("GET", f"/studies/{sid}/suggestions?count=5", role="read", expect=200)
            _, _, again = server.json("GET", f"/studies/{sid}/suggestions?count=5", role="read", expect=200)
            got = sug["suggestions"]
            print("  suggestions:", [(s["reason"], s["settings"]["actual"], s["predicted"]) for s in got])
            self.assertEqual(sug, again)
            self.assertEqual(len(got), 5)
            self.assertEqual(len({tuple(sorted(s["settings"]["actual"].items())) for s in got if s["reason"] != "confirm"}),
                             len([s for s in got if s["reason"] != "confirm"]))
            for s in got:
                self.assertIn(s["reason"], ["confirm", "augment", "explore", "relocate"])
                self.assertTrue(s["explanation"])
                self.assertIn("se", s)

            status, headers, text = server.request("GET", "/metrics", role="read")
            self.assertEqual(status, 200)
            text = text.decode()
            self.assertIn("fieldtune_trials_stored_total 17", text)
            self.assertIn('fieldtune_http_requests_total{method="POST",route="/studies/{id}/trials",status="201"} 17',
                          text)
            self.assertIn("fieldtune_refits_total", text)
            self.assertIn("fieldtune_http_request_duration_seconds_bucket", text)
        finally:
            server.stop()


class ConcurrencyTest(unittest.TestCase):
    """Concurrent submissions and retries: every acknowledged trial stored exactly once; the model sees them all."""

    WRITERS = 16
    PER_WRITER = 10

    def test_concurrent_writers_with_retries(self):
        server = Server(ARGS.binary).start()
        try:
            study = create_seed(server)
            sid = study["id"]
            runs = study["runs"]
            failures = []

            def writer(w):
                try:
                    write_all(w)
                except Exception as e:  # a reset connection is a failure too, not a silently dead thread
                    failures.append((w, repr(e)))

            def write_all(w):
                for j in range(self.PER_WRITER):
                    body = {"run_id": runs[(w + j) % len(runs)]["id"], "responses": {"success": 40 + (w + j) % 20},
                            "client_id": f"w{w}-{j}"}
                    for attempt in range(2):  # the second send is a retry of the first
                        status, _, _ = server.request("POST", f"/studies/{sid}/trials", body, role="field")
                        if status != (201 if attempt == 0 else 200):
                            failures.append((w, j, attempt, status))

            threads = [threading.Thread(target=writer, args=(w,)) for w in range(self.WRITERS)]
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            self.assertEqual(failures, [])
            _, _, trials = server.json("GET", f"/studies/{sid}/trials", role="read", expect=200)
            expected = self.WRITERS * self.PER_WRITER
            print(f"  trials stored: expected {expected} actual {len(trials['trials'])}")
            self.assertEqual(len(trials["trials"]), expected)
            self.assertEqual(len({t["client_id"] for t in trials["trials"]}), expected)
            _, _, model = server.json("GET", f"/studies/{sid}/model", role="read", expect=200)
            self.assertEqual(model["n"], expected)
            self.assertEqual(model["version"], trials["cursor"])
        finally:
            server.stop()


class StaticFilesTest(unittest.TestCase):
    """--web DIR is served at / with security headers; the API stays under /api/v1; no path escapes the folder."""

    def test_web_folder(self):
        server = Server(ARGS.binary)
        web = os.path.join(server.tmp, "web")
        os.makedirs(web)
        with open(os.path.join(web, "index.html"), "w") as f:
            f.write("<!doctype html><title>fieldtune</title>")
        with open(os.path.join(server.tmp, "secret.txt"), "w") as f:
            f.write("outside the web folder")
        server.extra_args = ["--web", web]
        server.start()
        try:
            conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
            conn.request("GET", "/")
            resp = conn.getresponse()
            body = resp.read().decode()
            self.assertEqual(resp.status, 200)
            self.assertIn("<title>fieldtune</title>", body)
            self.assertEqual(resp.getheader("X-Content-Type-Options"), "nosniff")
            self.assertIn("frame-ancestors", resp.getheader("Content-Security-Policy"))
            for path in ("/../secret.txt", "/%2e%2e/secret.txt", "/..%2fsecret.txt"):
                conn.request("GET", path)
                resp = conn.getresponse()
                self.assertNotIn("outside the web folder", resp.read().decode(errors="replace"), path)
                self.assertNotEqual(resp.status, 200, path)
            conn.close()
            status, _, body = server.request("GET", "/health", role=None)
            self.assertEqual((status, json.loads(body)["status"]), (200, "ok"))
        finally:
            server.stop()


class ShutdownTest(unittest.TestCase):
    """SIGTERM with an open event stream and an idle keep-alive connection: a clean exit (code 0), promptly."""

    SHUTDOWN_BUDGET_S = 10

    def test_graceful_shutdown(self):
        server = Server(ARGS.binary).start()
        study = create_seed(server)
        stream = http.client.HTTPConnection("127.0.0.1", server.port, timeout=20)
        stream.request("GET", f"/api/v1/studies/{study['id']}/events",
                       headers={"Authorization": "Bearer " + TOKENS["read"]})
        resp = stream.getresponse()
        self.assertEqual(resp.status, 200)
        idle = http.client.HTTPConnection("127.0.0.1", server.port, timeout=20)
        idle.request("GET", "/api/v1/health")
        idle.getresponse().read()
        start = time.time()
        code = server.stop()
        elapsed = time.time() - start
        print(f"  shutdown: exit code {code}, {elapsed:.2f} s (budget {self.SHUTDOWN_BUDGET_S} s)")
        self.assertEqual(code, 0)
        self.assertLess(elapsed, self.SHUTDOWN_BUDGET_S)
        stream.close()
        idle.close()


class ErrorTest(unittest.TestCase):
    """Every error case: its own status and problem type, a JSON pointer where a field is at fault, and nothing
    changed (trial list and model version the same afterwards)."""

    @classmethod
    def setUpClass(cls):
        cls.server = Server(ARGS.binary).start()
        cls.study = create_seed(cls.server)
        cls.sid = cls.study["id"]
        run = cls.study["runs"][0]
        cls.server.json("POST", f"/studies/{cls.sid}/trials", {"run_id": run["id"], "responses": {"success": 58}},
                        role="field", expect=201)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def state(self):
        _, _, t = self.server.json("GET", f"/studies/{self.sid}/trials", role="read", expect=200)
        _, _, m = self.server.json("GET", f"/studies/{self.sid}/model", role="read", expect=200)
        _, _, s = self.server.json("GET", "/studies", role="read", expect=200)
        return (json.dumps(t, sort_keys=True), m["version"], len(s["studies"]))

    def expect_problem(self, method, path, status, slug, pointer=None, role="field", **kw):
        before = self.state()
        problem = assert_problem(self, method, path, self.server.request(method, path, role=role, **kw), status, slug,
                                 pointer)
        self.assertEqual(self.state(), before, "an error changed the data")
        return problem

    def trials(self):
        return f"/studies/{self.sid}/trials"

    def good(self, **changes):
        body = {"settings": {"omega": 3.0, "theta": 150, "lM": 45}, "responses": {"success": 50}}
        body.update(changes)
        return body

    def test_nan_and_infinity(self):
        self.expect_problem("POST", self.trials(), 400, "non-finite-number",
                            raw='{"settings": {"omega": NaN, "theta": 150, "lM": 45}, "responses": {"success": 1}}')
        self.expect_problem("POST", self.trials(), 400, "non-finite-number",
                            raw='{"settings": {"omega": 3, "theta": 150, "lM": 45}, "responses": {"success": -Infinity}}')

    def test_huge_number(self):
        p = self.expect_problem("POST", self.trials(), 422, "out-of-range",
                                raw='{"settings": {"omega": 3, "theta": 150, "lM": 45}, "responses": {"success": 1e999}}')
        self.assertIn("1e999", p["detail"])

    def test_wrong_type(self):
        self.expect_problem("POST", self.trials(), 400, "wrong-type", pointer="/responses/success",
                            body=self.good(responses={"success": "high"}))
        self.expect_problem("POST", self.trials(), 400, "wrong-type", pointer="/settings/theta",
                            body=self.good(settings={"omega": 3.0, "theta": "150", "lM": 45}))

    def test_unknown_field(self):
        self.expect_problem("POST", self.trials(), 400, "unknown-field", pointer="/colour", body=self.good(colour=1))
        self.expect_problem("POST", self.trials(), 400, "unknown-field", pointer="/responses/speed",
                            body=self.good(responses={"success": 50, "speed": 3}))

    def test_missing_field(self):
        body = self.good()
        del body["responses"]
        self.expect_problem("POST", self.trials(), 400, "missing-field", pointer="/responses", body=body)
        self.expect_problem("POST", self.trials(), 400, "missing-field", pointer="/settings/lM",
                            body=self.good(settings={"omega": 3.0, "theta": 150}))

    def test_out_of_range(self):
        self.expect_problem("POST", self.trials(), 422, "out-of-range", pointer="/responses/success/successes",
                            body=self.good(responses={"success": {"successes": 101, "attempts": 100}}))

    def test_outside_physical_bounds(self):
        self.expect_problem("POST", self.trials(), 422, "outside-physical-bounds", pointer="/responses/success",
                            body=self.good(responses={"success": 120}))

    def test_outside_region_needs_allow_outside(self):
        self.expect_problem("POST", self.trials(), 422, "outside-region", pointer="/settings/omega",
                            body=self.good(settings={"omega": 3.6, "theta": 150, "lM": 45}))

    def test_body_too_large(self):
        big = '{"notes": "' + "x" * (2 << 20) + '"}'
        self.expect_problem("POST", self.trials(), 413, "payload-too-large", raw=big)

    def test_wrong_content_type(self):
        self.expect_problem("POST", self.trials(), 415, "unsupported-media-type", raw=json.dumps(self.good()),
                            content_type="text/plain")

    def test_malformed_json(self):
        self.expect_problem("POST", self.trials(), 400, "malformed-json", raw='{"settings": {')
        self.expect_problem("POST", self.trials(), 400, "malformed-json", raw=b'{"notes": "\xff\xfe"}')
        self.expect_problem("POST", self.trials(), 400, "malformed-json", raw="[" * 100 + "]" * 100)

    def test_study_not_found(self):
        self.expect_problem("POST", "/studies/999/trials", 404, "not-found", body=self.good())
        self.expect_problem("GET", "/studies/999/model", 404, "not-found", role="read")
        self.expect_problem("GET", "/studies/abc", 404, "not-found", role="read")
        self.expect_problem("GET", "/nothing-here", 404, "not-found", role="read")

    def test_method_not_allowed(self):
        p = self.expect_problem("DELETE", f"/studies/{self.sid}", 405, "method-not-allowed", role="admin")
        self.assertIn("GET", p["detail"])

    def test_stale_and_missing_if_match(self):
        _, _, t = self.server.json("GET", self.trials(), role="read")
        tid = t["trials"][0]["id"]
        body = {"run_id": t["trials"][0]["run_id"], "responses": {"success": 60}, "reason": "typo"}
        self.expect_problem("PUT", f"{self.trials()}/{tid}", 412, "stale-version", body=body,
                            headers={"If-Match": '"7"'})
        self.expect_problem("PUT", f"{self.trials()}/{tid}", 428, "precondition-required", body=body)

    def test_bad_design_and_study(self):
        bad = dict(SEED_STUDY, factors=[dict(FACTORS[0], low=3.39, high=2.62)] + FACTORS[1:])
        self.expect_problem("POST", "/studies", 422, "invalid-value", pointer="/factors/0/high", body=bad,
                            role="admin")
        self.expect_problem("POST", "/studies", 400, "missing-field", pointer="/design",
                            body={k: v for k, v in SEED_STUDY.items() if k != "design"}, role="admin")

    def test_csv_import_reports_rows_and_imports_nothing(self):
        csv_text = "std,success\n2,62\n3,abc\n99,40\n4,130\n"
        p = self.expect_problem("POST", f"/studies/{self.sid}/import", 422, "invalid-csv", raw=csv_text,
                                content_type="text/csv")
        self.assertEqual([(e["row"], e["column"]) for e in p["errors"]],
                         [(2, "success"), (3, "std"), (4, "success")])

    def test_internal_details_never_leak(self):
        status, headers, body = self.server.request("GET", "/health", role=None)
        self.assertEqual(status, 200)
        self.assertNotIn("sqlite", json.dumps(dict(headers)).lower())


# (method, path template, role needed, body) for every route; {s} is a study id, {t} a trial id.
ROUTE_ROLES = [
    ("GET", "/health", None, None), ("GET", "/openapi.yaml", None, None), ("GET", "/metrics", "read", None),
    ("GET", "/me", "read", None), ("POST", "/tokens", "admin", {}), ("GET", "/tokens", "admin", None),
    ("POST", "/studies", "admin", {}), ("GET", "/studies", "read", None), ("GET", "/studies/{s}", "read", None),
    ("PATCH", "/studies/{s}", "admin", {"bogus": 1}), ("GET", "/studies/{s}/runs", "read", None),
    ("POST", "/studies/{s}/trials", "field", {}), ("GET", "/studies/{s}/trials", "read", None),
    ("POST", "/studies/{s}/trials/{t}:exclude", "field", {}),
    ("POST", "/studies/{s}/trials/{t}:include", "field", {}),
    ("PUT", "/studies/{s}/trials/{t}", "field", {}), ("GET", "/studies/{s}/model", "read", None),
    ("GET", "/studies/{s}/optimum", "read", None), ("GET", "/studies/{s}/suggestions", "read", None),
    ("POST", "/studies/{s}/predict", "read", {}), ("GET", "/studies/{s}/export.csv", "read", None),
    ("POST", "/studies/{s}/import", "field", {}),
]
RANK = {None: 0, "read": 1, "field": 2, "admin": 3}


class RoleMatrixTest(unittest.TestCase):
    """anonymous / read / field / admin on every endpoint: 401 without a token, 403 with too small a role, and the
    handler reached otherwise (write bodies are invalid on purpose, so nothing is written)."""

    def run_matrix(self, server, open_reads):
        study = create_seed(server)
        sid = study["id"]
        _, _, t = server.json("POST", f"/studies/{sid}/trials", {"run_id": study["runs"][0]["id"],
                              "responses": {"success": 58}}, role="field", expect=201)
        for method, template, needed, body in ROUTE_ROLES:
            path = template.format(s=sid, t=t["id"])
            for role in (None, "read", "field", "admin"):
                status, _, _ = server.request(method, path, body=body, role=role)
                allowed = RANK[role] >= RANK[needed] or (open_reads and needed == "read")
                if allowed:
                    self.assertNotIn(status, (401, 403), f"{role} {method} {path}")
                elif role is None:
                    self.assertEqual(status, 401, f"{role} {method} {path}")
                else:
                    self.assertEqual(status, 403, f"{role} {method} {path}")
        # A wrong token is 401 even on a read route.
        status, headers, _ = server.request("GET", "/studies", role=None,
                                            headers={"Authorization": "Bearer not-a-token"})
        self.assertEqual(status, 401)
        self.assertIn("bearer", headers["www-authenticate"].lower())
        _, _, trials = server.json("GET", f"/studies/{sid}/trials", role="read")
        self.assertEqual(len(trials["trials"]), 1)

    def test_roles(self):
        server = Server(ARGS.binary).start()
        try:
            self.run_matrix(server, open_reads=False)
            # Tokens: an admin creates one; it works at once with its role; the secret is never listed.
            _, _, tok = server.json("POST", "/tokens", {"name": "phone-2", "role": "field"}, expect=201)
            status, _, _ = server.request("GET", "/studies", role=None,
                                          headers={"Authorization": "Bearer " + tok["token"]})
            self.assertEqual(status, 200)
            status, _, body = server.request("GET", "/tokens", role="admin")
            self.assertNotIn(tok["token"], body.decode())
            # GET /me answers the token's own name and role (the dashboard's "signed in as", its role-aware UI).
            status, _, body = server.request("GET", "/me", role=None, headers={"Authorization": "Bearer " + tok["token"]})
            self.assertEqual((status, json.loads(body)), (200, {"name": "phone-2", "role": "field"}))
        finally:
            server.stop()

    def test_open_reads(self):
        server = Server(ARGS.binary, extra_args=["--open-reads"]).start()
        try:
            self.run_matrix(server, open_reads=True)
        finally:
            server.stop()

    def test_first_start_prints_admin_token(self):
        server = Server(ARGS.binary)
        os.remove(server.tokens_file)  # no tokens: the server creates an admin token and writes the file
        server.start()
        try:
            line = next(l for l in server.stdout_lines + [server.proc.stdout.readline()] if "admin token" in l)
            secret = line.split()[-1]
            status, _, _ = server.request("GET", "/tokens", role=None, headers={"Authorization": "Bearer " + secret})
            self.assertEqual(status, 200)
            with open(server.tokens_file) as f:
                self.assertIn(secret, f.read())
        finally:
            server.stop()


if __name__ == "__main__":
    run_unittests(globals(), required=("data",))
