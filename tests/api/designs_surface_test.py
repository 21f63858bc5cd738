"""API test of POST /designs:preview and GET /studies/{id}/surface against the real `fieldtune serve`.

The preview must be exactly what POST /studies then stores (same decoder, same core/designs registry): for a
Box-Behnken design (also checked against Table 2 of the seed paper, tests/data/tea_bbd_midpoint.csv), a rotatable
CCD with k = 3 (alpha = 8^(1/4), Montgomery's Design and Analysis of Experiments), a randomised 2-level factorial and
a maximin Latin hypercube (the Latin property and the run count, exact identities);
bad bodies give the problems POST /studies gives, and nothing is stored. The surface grid must equal POST /predict
at sampled grid points, on the seed study loaded as `serve --demo` loads it, whose centre is the paper's intercept.

Usage: designs_surface_test.py --binary PATH/fieldtune --data tests/data
"""
import csv
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fieldtune_server import Server, run_unittests, start_demo  # noqa: E402

ARGS = None

PREDICT_TOLERANCE = 1e-12   # the same core sum through two routes (coded -> natural -> coded rounding only)
CODING_TOLERANCE = 1e-12    # natural <-> coded round trips
CODED_TOLERANCE = 5e-12     # a coded value in an answer has 12 significant digits (issue 13): half a unit of the 12th
PAPER_TWO_DECIMALS = 0.005  # the paper prints its coefficients to 2 decimals (intercept 40.80)

SEED_FACTORS = [
    {"key": "omega", "label": "ω", "unit": "rad/s", "low": 2.62, "high": 3.39},
    {"key": "theta", "label": "θ", "unit": "deg", "low": 140, "high": 170},
    {"key": "lM", "label": "l_M", "unit": "mm", "low": 40, "high": 58},
]


def study_body(design, factors=SEED_FACTORS):
    return {"name": "preview check", "model": "quadratic", "factors": factors,
            "responses": [{"key": "success", "goal": "maximize"}], "design": design}


def run_fields(run):
    return {k: run[k] for k in ("std_order", "run_order", "block", "settings", "coded")}


class DesignPreviewTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = Server(ARGS.binary).start()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def preview(self, design, factors=SEED_FACTORS, role="read"):
        _, _, out = self.server.json("POST", "/designs:preview", {"factors": factors, "design": design}, role=role,
                                     expect=200)
        return out

    def stored_runs(self, design, factors=SEED_FACTORS):
        _, _, study = self.server.json("POST", "/studies", study_body(design, factors), expect=201)
        _, _, listed = self.server.json("GET", f"/studies/{study['id']}/runs", role="read", expect=200)
        runs = listed["runs"] if isinstance(listed, dict) else listed
        return sorted(runs, key=lambda r: r["std_order"]), study

    def assert_same_as_stored(self, design, factors=SEED_FACTORS):
        preview = self.preview(design, factors)
        stored, study = self.stored_runs(design, factors)
        self.assertEqual(preview["n"], len(stored))
        self.assertEqual([r["std_order"] for r in preview["runs"]], list(range(1, len(stored) + 1)),
                         "standard order")
        self.assertEqual([run_fields(r) for r in preview["runs"]], [run_fields(r) for r in stored],
                         f"{design['type']}: preview == stored runs (exact)")
        self.assertEqual([run_fields(r) for r in preview["runs"]],
                         sorted([run_fields(r) for r in study["runs"]], key=lambda r: r["std_order"]),
                         "== the runs POST /studies answers")
        print(f"  {design['type']}: {preview['n']} runs, preview == stored exactly; "
              f"{preview['outside_range']} outside the typed range")
        return preview

    def test_box_behnken_is_stored_and_is_the_papers_table_2(self):
        preview = self.assert_same_as_stored({"type": "box_behnken", "centre_points": 5})
        with open(os.path.join(ARGS.data, "tea_bbd_midpoint.csv")) as f:
            rows = [r for r in csv.DictReader(line for line in f if not line.startswith("#"))]
        self.assertEqual(len(rows), 17)
        for row, run in zip(rows, preview["runs"]):
            self.assertEqual(int(row["std"]), run["std_order"])
            for f in SEED_FACTORS:
                self.assertAlmostEqual(run["settings"][f["key"]], float(row[f["key"]]), delta=CODING_TOLERANCE,
                                       msg=f"std {row['std']} {f['key']}")
        self.assertEqual(preview["outside_range"], 0)
        self.assertEqual(preview["design"], {"type": "box_behnken", "blocks": 1})

    def test_rotatable_ccd_k3(self):
        preview = self.assert_same_as_stored({"type": "central_composite", "alpha": "rotatable", "centre_points": 6})
        alpha = 8 ** 0.25  # (2^3 factorial runs)^(1/4) = 1.68179
        self.assertAlmostEqual(preview["design"]["alpha"], alpha, delta=CODING_TOLERANCE)
        self.assertEqual(preview["n"], 8 + 6 + 6)
        axial = [r for r in preview["runs"] if sorted(abs(c) for c in r["coded"].values())[-2] == 0
                 and max(abs(c) for c in r["coded"].values()) > 0]
        self.assertEqual(len(axial), 6)
        for r in axial:
            self.assertAlmostEqual(max(abs(c) for c in r["coded"].values()), alpha, delta=CODED_TOLERANCE)
            self.assertTrue(r["outside_range"], "an axial run at alpha > 1 leaves [low, high]")
        self.assertEqual(preview["outside_range"], 6)
        self.assertEqual(sum(r["outside_range"] for r in preview["runs"]), 6)
        inscribed = self.preview({"type": "central_composite", "alpha": "rotatable", "inscribed": True})
        self.assertEqual(inscribed["outside_range"], 0, "inscribed: every run inside the typed range")

    def test_randomised_factorial_run_order_is_the_stored_one(self):
        design = {"type": "factorial_2level", "centre_points": 3, "randomize": True, "seed": 7}
        preview = self.assert_same_as_stored(design)
        self.assertEqual(preview["n"], 8 + 3)
        self.assertNotEqual([r["run_order"] for r in preview["runs"]], list(range(1, 12)), "randomised")
        self.assertEqual(sorted(r["run_order"] for r in preview["runs"]), list(range(1, 12)))
        corners = {tuple(sorted(r["coded"].items())) for r in preview["runs"][:8]}
        self.assertEqual(len(corners), 8, "the 8 corners of the cube, each once")

    def test_maximin_latin_hypercube_is_stored_latin_and_keeps_off_the_centre(self):
        # 12 Latin runs and one centre run, the adaptive start of tests/sim/field_sim.cc: checked by identities - each
        # factor at the 12 levels -1 + 2 l / 11 (l = 0..11) once each, then the centre; every run distinct.
        preview = self.assert_same_as_stored({"type": "maximin_latin_hypercube", "points": 12, "centre_points": 1})
        self.assertEqual(preview["n"], 13)
        latin, centre = preview["runs"][:12], preview["runs"][12]
        self.assertEqual(centre["coded"], {f["key"]: 0 for f in SEED_FACTORS})
        for f in SEED_FACTORS:
            levels = sorted(round((r["coded"][f["key"]] + 1) * 11 / 2, 9) for r in latin)
            self.assertEqual(levels, list(range(12)), f"{f['key']}: each of the 12 Latin levels once")
            for r in latin:
                mid, half = (f["low"] + f["high"]) / 2, (f["high"] - f["low"]) / 2
                # coded carries 12 significant digits (CODED_TOLERANCE), scaled by the half-range in settings
                self.assertAlmostEqual(r["settings"][f["key"]], mid + half * r["coded"][f["key"]],
                                       delta=half * CODED_TOLERANCE + CODING_TOLERANCE)
        self.assertEqual(len({tuple(sorted(r["coded"].items())) for r in preview["runs"]}), 13, "13 distinct runs")
        self.assertEqual(preview["outside_range"], 0)
        self.assertEqual(preview["design"]["type"], "maximin_latin_hypercube")

    def test_problems_are_those_of_post_studies_and_nothing_is_stored(self):
        _, _, before = self.server.json("GET", "/studies?archived=true", role="read", expect=200)
        bad = [
            ({"type": "box_behnken"}, SEED_FACTORS[:2]),  # no BBD for k = 2
            ({"type": "box_behnken"}, [dict(SEED_FACTORS[0], high=2.0)] + SEED_FACTORS[1:]),  # high < low
            ({"type": "box_behnken"}, [SEED_FACTORS[0], dict(SEED_FACTORS[1], key="omega"), SEED_FACTORS[2]]),
            ({"type": "central_composite", "alpha": "wide"}, SEED_FACTORS),
            ({"type": "nonsense"}, SEED_FACTORS),
            ({"type": "box_behnken", "centre_points": -1}, SEED_FACTORS),
            ({"type": "box_behnken", "colour": "red"}, SEED_FACTORS),
            ({"type": "maximin_latin_hypercube", "points": 1}, SEED_FACTORS),  # fewer than 2 Latin runs
            ({"type": "maximin_latin_hypercube", "points": 51}, SEED_FACTORS),  # more than core's 50
            ({"type": "maximin_latin_hypercube"}, SEED_FACTORS),  # no points
            ({"type": "box_behnken", "points": 12}, SEED_FACTORS),  # points belong to the Latin hypercube only
        ]
        for design, factors in bad:
            s1, _, p1 = self.server.json("POST", "/designs:preview", {"factors": factors, "design": design}, role="read")
            s2, _, p2 = self.server.json("POST", "/studies", study_body(design, factors))
            self.assertGreaterEqual(s1, 400, design)
            self.assertEqual((s1, p1["type"], p1.get("pointer"), p1["detail"]),
                             (s2, p2["type"], p2.get("pointer"), p2["detail"]), f"{design} {factors}")
        for raw in ("[]", "{}", '{"factors": [], "design": {"type": "box_behnken"}}'):
            status, _, problem = self.server.request("POST", "/designs:preview", raw=raw, role="read")
            self.assertIn(status, (400, 422), raw)
        _, _, after = self.server.json("GET", "/studies?archived=true", role="read", expect=200)
        self.assertEqual(len(after["studies"]), len(before["studies"]), "the preview stores nothing")


class SurfaceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server, cls.sid = start_demo(ARGS.binary, ARGS.data)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def surface(self, query, expect=200):
        return self.server.json("GET", f"/studies/{self.sid}/surface?{query}", role="read", expect=expect)

    def predict(self, settings):
        _, _, out = self.server.json("POST", f"/studies/{self.sid}/predict", {"settings": settings}, role="read",
                                     expect=200)
        return out["predictions"][0]["predicted"]

    def test_grid_equals_predict_at_sampled_points(self):
        n = 7
        _, headers, grid = self.surface(f"response=success&x=omega&y=lM&fixed=theta:0.3&n={n}")
        self.assertEqual(len(grid["x"]["actual"]), n)
        self.assertEqual(len(grid["z"]), n)
        self.assertTrue(all(len(row) == n for row in grid["z"]))
        self.assertAlmostEqual(grid["x"]["actual"][0], 2.62, delta=CODING_TOLERANCE)
        self.assertAlmostEqual(grid["x"]["actual"][-1], 3.39, delta=CODING_TOLERANCE)
        self.assertAlmostEqual(grid["y"]["actual"][0], 40, delta=CODING_TOLERANCE)
        self.assertAlmostEqual(grid["held"]["theta"]["actual"], 155 + 0.3 * 15, delta=CODING_TOLERANCE)
        _, model_headers, model = self.server.json("GET", f"/studies/{self.sid}/model", role="read", expect=200)
        self.assertEqual(headers["etag"], model_headers["etag"], "the snapshot's ETag")
        self.assertEqual(grid["version"], model["version"])
        worst = 0.0
        for r, c in [(0, 0), (0, n - 1), (n - 1, 0), (n - 1, n - 1), (3, 3), (2, 5), (5, 1)]:
            settings = {"omega": grid["x"]["actual"][c], "lM": grid["y"]["actual"][r],
                        "theta": grid["held"]["theta"]["actual"]}
            mean = self.predict(settings)
            worst = max(worst, abs(grid["z"][r][c] - mean))
            self.assertAlmostEqual(grid["z"][r][c], mean, delta=PREDICT_TOLERANCE, msg=f"z[{r}][{c}]")
        print(f"  surface 7x7 vs POST /predict at 7 points: largest difference {worst:.3g}")
        status, _, _ = self.server.request("GET", f"/studies/{self.sid}/surface?x=omega&y=lM&fixed=theta:0.3&n={n}",
                                           role="read", headers={"If-None-Match": headers["etag"]})
        self.assertEqual(status, 304)

    def test_default_grid_centre_is_the_papers_intercept(self):
        _, _, grid = self.surface("")
        self.assertEqual((grid["x"]["key"], grid["y"]["key"]), ("omega", "theta"))
        self.assertEqual(len(grid["z"]), 31)
        self.assertEqual(grid["held"], {"lM": {"coded": 0, "actual": 49}})
        self.assertAlmostEqual(grid["z"][15][15], 40.80, delta=PAPER_TWO_DECIMALS)
        self.assertAlmostEqual(grid["z"][15][15], self.predict({"omega": 3.005, "theta": 155, "lM": 49}),
                               delta=PREDICT_TOLERANCE)

    def test_bad_parameters(self):
        cases = [
            "n=1", "n=102", "n=abc", "x=nope", "x=omega&y=omega", "fixed=lM", "fixed=lM:abc", "fixed=omega:0.5",
            "fixed=nope:1", "range=0", "range=11", "fixed=lM:11", "response=success&fixed=lM:0.1,",
        ]
        for query in cases:
            status, _, problem = self.server.json("GET", f"/studies/{self.sid}/surface?{query}", role="read")
            self.assertEqual((status, problem["type"]), (400, "urn:fieldtune:problem:invalid-parameter"), query)
        status, _, _ = self.server.json("GET", f"/studies/{self.sid}/surface?response=nope", role="read")
        self.assertEqual(status, 404)
        status, _, _ = self.server.json("GET", "/studies/999/surface", role="read")
        self.assertEqual(status, 404)


if __name__ == "__main__":
    run_unittests(globals(), required=("data",))
