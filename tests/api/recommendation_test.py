#!/usr/bin/env python3
"""One recommendation (issue 10) through the real server on the seed study (serve --demo, tests/data/tea_bbd_midpoint.csv,
the paper's 17 runs as percentages with physical bounds 0..100 %).

- GET /optimum's `recommended` is the very object GET /suggestions returns as `recommended` (same response, settings,
  estimate, SE, intervals, flags, explanation): one surrogate answers both.
- Every interval the two endpoints and POST /predict return stays inside 0..100 %: the surrogate's by construction
  (logit scale), the quadratic's (88.725 % at the unvisited corner omega 3.39, theta 140, lM 40 with a least-squares PI
  up to 114.7 %) clipped and marked `clipped`.
- The recommendation carries its honesty flags and sits inside the study's cube; bad options are 400s.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import unittest  # noqa: E402

from fieldtune_server import run_unittests, start_demo  # noqa: E402

ARGS = None
LOW, HIGH = 0.0, 100.0  # the seed response's physical bounds (server/cli/serve_demo.cc)
FACTORS = {"omega": (2.62, 3.39), "theta": (140.0, 170.0), "lM": (40.0, 58.0)}
SAME = 1e-12  # the same computation twice: equal to rounding


def inside(testcase, what, interval):
    testcase.assertGreaterEqual(interval[0], LOW, what)
    testcase.assertLessEqual(interval[1], HIGH, what)
    testcase.assertLessEqual(interval[0], interval[1], what)


class RecommendationTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server, cls.sid = start_demo(ARGS.binary, ARGS.data)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def test_optimum_and_suggestions_recommend_the_same(self):
        _, _, opt = self.server.json("GET", f"/studies/{self.sid}/optimum", role="read", expect=200)
        _, _, sug = self.server.json("GET", f"/studies/{self.sid}/suggestions?count=3", role="read", expect=200)
        a, b = opt["recommended"], sug["recommended"]
        self.assertIsNotNone(a)
        print("  recommended:", a["settings"]["actual"], "predicted", a["predicted"], "se", a["se"], "ci", a["ci"],
              "pi", a["pi"], "flags", a["flags"])
        self.assertEqual(set(a), set(b))
        for key in ("predicted", "se", "leverage"):
            self.assertAlmostEqual(a[key], b[key], delta=SAME * max(1.0, abs(a[key])), msg=key)
        for key in ("ci", "pi"):
            for x, y in zip(a[key], b[key]):
                self.assertAlmostEqual(x, y, delta=SAME * 100, msg=key)
        for f in FACTORS:
            self.assertAlmostEqual(a["settings"]["coded"][f], b["settings"]["coded"][f], delta=SAME, msg=f)
        self.assertEqual(a["flags"], b["flags"])
        # The same computation on the same snapshot (Recommend and Suggest share the surrogate fit and its maximiser):
        # the whole object is equal, explanation included, and names the response Suggest works on.
        self.assertEqual(a, b)
        self.assertEqual(a["response"], sug["response"])
        self.assertEqual(a["rule"], "posterior_mean")
        inside(self, "recommended CI", a["ci"])
        inside(self, "recommended PI", a["pi"])
        self.assertTrue(LOW <= a["predicted"] <= HIGH)
        for f, (lo, hi) in FACTORS.items():
            self.assertTrue(lo - 1e-9 <= a["settings"]["actual"][f] <= hi + 1e-9, f)
        for s in sug["suggestions"]:
            inside(self, f"suggestion {s['reason']} CI", s["ci"])
            inside(self, f"suggestion {s['reason']} PI", s["pi"])

    def test_the_quadratic_intervals_are_clipped_to_the_bounds(self):
        _, _, opt = self.server.json("GET", f"/studies/{self.sid}/optimum", role="read", expect=200)
        best = opt["model_optima"][0]
        self.assertAlmostEqual(best["predicted"], 88.725, delta=1e-6)  # the paper's quadratic at (1, -1, -1)
        self.assertTrue(best["flags"]["unvisited_corner"])
        inside(self, "quadratic CI", best["ci"])
        inside(self, "quadratic PI", best["pi"])
        self.assertTrue(best["clipped"])
        for s in opt["desirability"]["solutions"]:
            for r in s["responses"]:
                inside(self, "desirability CI", r["ci"])
                inside(self, "desirability PI", r["pi"])
        _, _, pred = self.server.json("POST", f"/studies/{self.sid}/predict",
                                      {"settings": {"omega": 3.39, "theta": 140, "lM": 40}}, role="read", expect=200)
        p = pred["predictions"][0]
        inside(self, "predict PI", p["pi"])
        self.assertTrue(p["clipped"])
        self.assertTrue(p["flags"]["unvisited_corner"])
        # At the centre the least-squares intervals lie inside the bounds: nothing clipped.
        _, _, centre = self.server.json("POST", f"/studies/{self.sid}/predict",
                                        {"settings": {"omega": 3.005, "theta": 155, "lM": 49}}, role="read",
                                        expect=200)
        self.assertFalse(centre["predictions"][0]["clipped"])

    def test_bad_options_are_refused(self):
        for query in ("confidence=2", "confidence=x", "m=0", "region=ball"):
            self.server.json("GET", f"/studies/{self.sid}/optimum?{query}", role="read", expect=400)


if __name__ == "__main__":
    run_unittests(globals(), required=("data",))
