"""API test of a factor's resolution `step` (schema/005_factor_step.sql) against the real `fieldtune serve`: POST
/studies stores it and GET returns it; bad steps are refused with the field's pointer and nothing stored; generated
design runs (a rotatable CCD's axial runs at alpha = 8^(1/4), Montgomery's Design and Analysis of Experiments, are
off every grid) are stored and previewed at the step's multiples, written as the decimal a person types; on the seed
study (JIA Jiangming et al. 2022, tests/data/tea_bbd_midpoint.csv) every suggestion but a planned run is a multiple
of the steps, inside the region, and adopting one stores exactly those settings.

Usage: step_test.py --binary PATH/fieldtune --data tests/data
"""
import decimal
import json
import math
import unittest

import api_test
from fieldtune_server import ServerCase, assert_problem, run_unittests

GRID_TOL = 1e-9        # relative to the step: 2.62 / 0.01 is 262 within rounding
REGION_TOL = 1e-9      # coded units: the server's region test
ALPHA_K3 = 8 ** 0.25   # rotatable CCD, k = 3 (Montgomery): 1.6818
STEPS = {"omega": "0.01", "theta": "0.5", "lM": "0.2"}
# The seed's Box-Behnken runs are all multiples of these (its centre 3.005 rad/s too), so the study is the paper's.
SEED_STEPS = {"omega": "0.005", "theta": "0.5", "lM": "0.2"}


def factors_with_steps(steps=STEPS):
    return [dict(f, step=float(steps[f["key"]])) for f in api_test.FACTORS]


def decimals(step_text):
    return max(0, -decimal.Decimal(step_text).as_tuple().exponent)


class StepTest(ServerCase):
    def raw_json(self, method, path, body=None, role="admin", expect=200):
        """The answer with every number as the Decimal of its text (3.2400000000000002 stays that)."""
        status, _, out = self.server.request(method, path, body, role=role)
        self.assertEqual(status, expect, out[:300])
        return json.loads(out, parse_float=decimal.Decimal)

    def assert_on_grid(self, settings, what, steps=STEPS):
        for key, value in settings.items():
            step = decimal.Decimal(steps[key])
            text = decimal.Decimal(value)
            self.assertLessEqual(max(0, -text.as_tuple().exponent), decimals(steps[key]),
                                 f"{what} {key} = {value}: more decimals than the step {step}")
            multiples = float(text) / float(step)
            self.assertLessEqual(abs(multiples - round(multiples)), GRID_TOL * max(1.0, abs(multiples)),
                                 f"{what} {key} = {value} is not a multiple of {step}")

    def test_1_stored_returned_and_design_runs_at_its_multiples(self):
        design = {"type": "central_composite", "alpha": "rotatable", "centre_points": 2}
        body = {"name": "steps", "factors": factors_with_steps(), "responses": api_test.RESPONSES, "design": design}
        preview = self.raw_json("POST", "/designs:preview", {"factors": body["factors"], "design": design}, role="read")
        study = self.raw_json("POST", "/studies", body, expect=201)
        got = self.raw_json("GET", f"/studies/{study['id']}", role="read")
        self.assertEqual({f["key"]: str(f["step"]) for f in got["factors"]}, STEPS)
        runs = self.raw_json("GET", f"/studies/{study['id']}/runs", role="read")["runs"]
        self.assertEqual(len(runs), 16)  # 8 cube + 6 axial + 2 centre
        axial = 0
        for run in runs:
            self.assert_on_grid(run["settings"], f"run {run['std_order']}")
            # Within half a step of the design's own point (alpha in coded units times the half-range).
            for f in api_test.FACTORS:
                c = float(run["coded"][f["key"]])
                half = (f["high"] - f["low"]) / 2
                nearest = min((0.0, 1.0, -1.0, ALPHA_K3, -ALPHA_K3), key=lambda a: abs(a - c))
                self.assertLessEqual(abs(c - nearest) * half, float(STEPS[f["key"]]) / 2 + 1e-12, (run, f["key"]))
                axial += abs(nearest) == ALPHA_K3
        self.assertEqual(axial, 6)
        by_std = {r["std_order"]: r["settings"] for r in runs}
        for run in preview["runs"]:
            self.assertEqual(run["settings"], by_std[run["std_order"]], "the preview is what the study stores")
        lowest = min(float(r["settings"]["omega"]) for r in runs)
        print(f"  CCD axial omega: 3.005 - 1.6818 * 0.385 = {3.005 - ALPHA_K3 * 0.385:.6f} -> stored {lowest}")
        self.assertEqual(lowest, 2.36)

        # Without a step the same design is stored unrounded (the axial run at 2.3575...), and GET says null.
        plain = dict(body, name="no steps", factors=api_test.FACTORS)
        study = self.raw_json("POST", "/studies", plain, expect=201)
        self.assertEqual([f["step"] for f in study["factors"]], [None, None, None])
        runs = self.raw_json("GET", f"/studies/{study['id']}/runs", role="read")["runs"]
        lowest = min(float(r["settings"]["omega"]) for r in runs)
        self.assertAlmostEqual(lowest, 3.005 - ALPHA_K3 * 0.385, delta=1e-12)

    def test_2_bad_steps_are_refused_with_their_pointer(self):
        before = self.server.json("GET", "/studies", role="read", expect=200)[2]
        cases = [  # (step of factor 0 (omega 2.62..3.39), status, slug)
            (0, 422, "invalid-value"), (-0.01, 422, "out-of-range"), (1.0, 422, "invalid-value"),
            (0.05, 422, "invalid-value"),  # 2.62 is not a multiple of 0.05
            ("0.01", 400, "wrong-type")]
        for step, status, slug in cases:
            factors = factors_with_steps()
            factors[0]["step"] = step
            body = {"name": "bad", "factors": factors, "responses": api_test.RESPONSES,
                    "design": {"type": "box_behnken"}}
            assert_problem(self, "POST", f"/studies step {step!r}", self.server.request("POST", "/studies", body),
                           status, slug, "/factors/0/step")
            assert_problem(self, "POST", f"/designs:preview step {step!r}",
                           self.server.request("POST", "/designs:preview",
                                               {"factors": factors, "design": body["design"]}, role="read"),
                           status, slug, "/factors/0/step")
        self.assertEqual(self.server.json("GET", "/studies", role="read", expect=200)[2], before)

    def test_3_suggestions_are_multiples_inside_the_region_and_adopted_as_such(self):
        body = dict(api_test.SEED_STUDY, name="seed with steps", factors=factors_with_steps(SEED_STEPS))
        study = self.server.json("POST", "/studies", body, expect=201)[2]
        api_test.post_seed_results(self, self.server, study)
        out = self.raw_json("GET", f"/studies/{study['id']}/suggestions?count=6", role="read")
        picks = [s for s in out["suggestions"] if s["reason"] != "planned"]
        self.assertGreaterEqual(len(picks), 3)
        for s in picks:
            print(f"  {s['reason']}: {s['settings']['actual']}")
            self.assert_on_grid(s["settings"]["actual"], s["reason"], SEED_STEPS)
            for f in api_test.FACTORS:
                c = float(s["settings"]["coded"][f["key"]])
                self.assertLessEqual(abs(c), 1 + REGION_TOL, f"{s['reason']} {f['key']} coded {c} leaves the cube")
                x = float(s["settings"]["actual"][f["key"]])
                self.assertAlmostEqual(c, (x - (f["low"] + f["high"]) / 2) / ((f["high"] - f["low"]) / 2),
                                       delta=1e-12, msg="coded is the rounded setting's")
        # The same answer without steps: the suggestions differ only by the rounding (the first is the same pick).
        plain = self.server.json("POST", "/studies", dict(api_test.SEED_STUDY, name="seed plain"), expect=201)[2]
        api_test.post_seed_results(self, self.server, plain)
        exact = self.server.json("GET", f"/studies/{plain['id']}/suggestions?count=6", role="read", expect=200)[2]
        first = next(s for s in exact["suggestions"] if s["reason"] != "planned")
        self.assertEqual(first["reason"], picks[0]["reason"])
        for key, value in first["settings"]["actual"].items():
            self.assertLessEqual(abs(value - float(picks[0]["settings"]["actual"][key])),
                                 float(SEED_STEPS[key]) / 2 + 1e-12, key)
        # Adopted as it is suggested: stored at the multiples.
        settings = {k: float(v) for k, v in picks[0]["settings"]["actual"].items()}
        run = self.raw_json("POST", f"/studies/{study['id']}/runs", {"settings": settings, "reason": picks[0]["reason"]},
                            role="field", expect=201)
        self.assert_on_grid(run["settings"], "adopted run", SEED_STEPS)
        self.assertEqual({k: float(v) for k, v in run["settings"].items()}, settings)


if __name__ == "__main__":
    run_unittests(vars(api_test), required=("data",))
