"""API tests of a study's linear factor constraints, engineering limits and region (schema/002_constraints.sql),
/optimum's m, confidence and region parameters, and suggestions over several responses.

Usage: constraints_test.py --binary PATH/fieldtune --data tests/data
The seed data and its coded model are those of JIA Jiangming et al., Trans. CSAM 2022, 53(5): 86-92 (Table 2 and the
published model), as restated in the project's seed README: the model's own maximum over the cube is 88.7 % at the
corner omega 3.39, theta 140, lM 40; the constraint below cuts that corner off.
"""
import copy
import unittest

import api_test
from api_test import FACTORS, PAPER_COEFFICIENTS, SEED_STUDY, check, seed_values
from fieldtune_server import Server, ServerCase, run_unittests

# omega - 0.01 theta - 0.01 lM <= 1.55: the corner (3.39, 140, 40) gives 1.59 and is cut off; every Box-Behnken run
# satisfies it (the largest, 3.39 - 1.40 - 0.49 = 1.50, at omega 3.39, theta 140, lM 49), and so does the centre.
CONSTRAINT = {"terms": {"omega": 1, "theta": -0.01, "lM": -0.01}, "op": "<=", "rhs": 1.55}
# The same half-space written with ">=".
CONSTRAINT_GE = {"terms": {"omega": -1, "theta": 0.01, "lM": 0.01}, "op": ">=", "rhs": -1.55}
PAPER_MAXIMUM = 88.7           # seed README: the model's maximum over the cube, at the cut-off corner
CONSTRAINT_RESIDUAL_TOL = 1e-6  # natural units of the constraint (omega rad/s): SLSQP's feasibility at convergence
SAME_OPTIMUM_TOL = 1e-6         # coded: the same problem written two ways, solved from the same starts
PAPER_MODEL_TOL = 0.01          # the paper's printed coefficients (2-3 decimals) against the live model at one point
SUGGESTION_SETTING_TOL = 1e-6   # coded: the same suggestion from the same (affinely rescaled) data
DESIRABILITY_TOL = 1e-6         # a desirability computed by hand from a predicted value
# lM's moment-balance limit (seed README): the grip holds a shoot from 38.61 mm; the design's low is 40.
LM_ENGINEERING_LOW = 38.61


def residual(constraint, actual):
    lhs = sum(a * actual[k] for k, a in constraint["terms"].items())
    return lhs - constraint["rhs"] if constraint["op"] == "<=" else constraint["rhs"] - lhs


def paper_model(coded):
    """The paper's published coded model at coded settings (A omega, B theta, C lM)."""
    a, b, c = coded["omega"], coded["theta"], coded["lM"]
    p = PAPER_COEFFICIENTS
    return (p["Intercept"] + p["A"] * a + p["B"] * b + p["C"] * c + p["AB"] * a * b + p["AC"] * a * c +
            p["BC"] * b * c + p["A^2"] * a * a + p["B^2"] * b * b + p["C^2"] * c * c)


def constrained_study(constraint, **extra):
    study = copy.deepcopy(SEED_STUDY)
    study["name"] = "Tea shoot picker, constrained"
    study["constraints"] = [copy.deepcopy(constraint)]
    study["factors"][2]["engineering_low"] = LM_ENGINEERING_LOW
    study.update(extra)
    return study


def post_results(server, study, responses=("success",)):
    for run, y in seed_values(study):
        body = {"run_id": run["id"], "responses": {key: y for key in responses}}
        server.json("POST", f"/studies/{study['id']}/trials", body, role="field", expect=201)


class ConstraintsTest(ServerCase):
    def test_stored_and_returned(self):
        _, _, study = self.server.json("POST", "/studies", constrained_study(CONSTRAINT, region="cube"), expect=201)
        _, _, got = self.server.json("GET", f"/studies/{study['id']}", role="read", expect=200)
        for s in (study, got):
            self.assertEqual(s["region"], "cube")
            self.assertEqual(s["constraints"], [CONSTRAINT])
            self.assertEqual(s["factors"][2]["engineering_low"], LM_ENGINEERING_LOW)
            self.assertIsNone(s["factors"][2]["engineering_high"])
            self.assertIsNone(s["factors"][0]["engineering_low"])
        _, _, plain = self.server.json("POST", "/studies", SEED_STUDY, expect=201)
        self.assertEqual((plain["region"], plain["constraints"]), ("cube", []))

    def test_optimum_and_suggestions_respect_the_constraint(self):
        _, _, study = self.server.json("POST", "/studies", constrained_study(CONSTRAINT), expect=201)
        sid = study["id"]
        post_results(self.server, study)
        _, _, opt = self.server.json("GET", f"/studies/{sid}/optimum", role="read", expect=200)
        self.assertEqual(len(opt["region"]["constraints"]), 1)
        best = opt["model_optima"][0]
        actual, coded = best["settings"]["actual"], best["settings"]["coded"]
        print("  constrained model optimum:", actual, "predicted", best["predicted"], "flags", best["flags"])
        check(self, "constraint residual at the optimum", 0.0, residual(CONSTRAINT, actual), CONSTRAINT_RESIDUAL_TOL)
        self.assertTrue(best["flags"]["on_boundary"])
        self.assertLess(best["predicted"], PAPER_MAXIMUM)
        check(self, "paper's model at the constrained optimum", paper_model(coded), best["predicted"],
              PAPER_MODEL_TOL)
        # Every feasible cube vertex is a feasible point, so the constrained maximum is at least the best of them.
        vertices = [{"omega": a, "theta": b, "lM": c} for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]
        natural = lambda v: {f["key"]: (f["low"] + f["high"]) / 2 + v[f["key"]] * (f["high"] - f["low"]) / 2
                             for f in FACTORS}
        feasible = [v for v in vertices if residual(CONSTRAINT, natural(v)) <= 0]
        self.assertEqual(len(feasible), 7, "only the 88.7 % corner is cut off")
        best_vertex = max(paper_model(v) for v in feasible)
        print(f"  best feasible vertex (paper's model) {best_vertex:.3f}")
        self.assertGreater(best["predicted"], best_vertex - PAPER_MODEL_TOL)
        for s in opt["desirability"]["solutions"]:
            self.assertLessEqual(residual(CONSTRAINT, s["settings"]["actual"]), CONSTRAINT_RESIDUAL_TOL)

        # The same half-space written with ">=": the same optimum.
        _, _, twin = self.server.json("POST", "/studies", constrained_study(CONSTRAINT_GE), expect=201)
        post_results(self.server, twin)
        _, _, opt_ge = self.server.json("GET", f"/studies/{twin['id']}/optimum", role="read", expect=200)
        for key, value in coded.items():
            check(self, f"'>=' form, coded {key}", value, opt_ge["model_optima"][0]["settings"]["coded"][key],
                  SAME_OPTIMUM_TOL)

        # ?region=sphere keeps the study's constraints.
        _, _, sph = self.server.json("GET", f"/studies/{sid}/optimum?region=sphere", role="read", expect=200)
        self.assertEqual(sph["region"]["shape"], "sphere")
        self.assertLessEqual(residual(CONSTRAINT, sph["model_optima"][0]["settings"]["actual"]),
                             CONSTRAINT_RESIDUAL_TOL)

        # Suggestions stay inside the constraint (explore, confirm, relocate along lM's engineering room).
        _, _, sug = self.server.json("GET", f"/studies/{sid}/suggestions?count=8", role="read", expect=200)
        print("  suggestions:", [(s["reason"], s["settings"]["actual"]) for s in sug["suggestions"]])
        self.assertEqual(len(sug["suggestions"]), 8)
        for s in sug["suggestions"]:
            self.assertLessEqual(residual(CONSTRAINT, s["settings"]["actual"]), CONSTRAINT_RESIDUAL_TOL, s)
            self.assertGreaterEqual(s["settings"]["actual"]["lM"], LM_ENGINEERING_LOW - CONSTRAINT_RESIDUAL_TOL)

    def test_free_trials_and_runs_outside_the_constraint_need_allow_outside(self):
        _, _, study = self.server.json("POST", "/studies", constrained_study(CONSTRAINT), expect=201)
        sid = study["id"]
        corner = {"omega": 3.39, "theta": 140, "lM": 40}  # 1.59 > 1.55: inside the cube, outside the constraint
        self.assertGreater(residual(CONSTRAINT, corner), 0)
        for path, body in ((f"/studies/{sid}/trials", {"settings": corner, "responses": {"success": 80}}),
                           (f"/studies/{sid}/runs", {"settings": corner})):
            code, _, out = self.server.request("POST", path, body, role="field")
            print(f"  {path}: {code} {out[:140]!r}")
            self.assertEqual(code, 422, out)
            self.assertIn(b"constraint 1", out)
            self.assertIn(b'"pointer":"/settings"', out.replace(b" ", b""))
        _, _, trial = self.server.json("POST", f"/studies/{sid}/trials",
                                       {"settings": corner, "responses": {"success": 80}, "allow_outside": True},
                                       role="field", expect=201)
        self.assertTrue(trial["outside_region"])
        inside = {"omega": 3.30, "theta": 140, "lM": 40}  # 1.50
        _, _, ok = self.server.json("POST", f"/studies/{sid}/trials",
                                    {"settings": inside, "responses": {"success": 80}}, role="field", expect=201)
        self.assertFalse(ok["outside_region"])

    def test_study_region_is_the_default(self):
        # A study stored with region "sphere": /optimum searches the sphere through the farthest planned run (radius
        # sqrt(2) for a Box-Behnken design, its edge midpoints) unless ?region=cube overrides it.
        study = copy.deepcopy(SEED_STUDY)
        study["region"] = "sphere"
        _, _, study = self.server.json("POST", "/studies", study, expect=201)
        post_results(self.server, study)
        _, _, opt = self.server.json("GET", f"/studies/{study['id']}/optimum", role="read", expect=200)
        self.assertEqual(opt["region"]["shape"], "sphere")
        check(self, "sphere radius", 2 ** 0.5, opt["region"]["radius"], 1e-12)
        _, _, cube = self.server.json("GET", f"/studies/{study['id']}/optimum?region=cube", role="read", expect=200)
        self.assertEqual(cube["region"]["shape"], "cube")
        check(self, "cube maximum (seed README, 1 dp)", PAPER_MAXIMUM, round(cube["model_optima"][0]["predicted"], 1), 0)

    def test_optimum_m_confidence_and_bad_values(self):
        _, _, study = self.server.json("POST", "/studies", SEED_STUDY, expect=201)
        sid = study["id"]
        post_results(self.server, study)
        _, _, one = self.server.json("GET", f"/studies/{sid}/optimum", role="read", expect=200)
        _, _, three = self.server.json("GET", f"/studies/{sid}/optimum?m=3&confidence=0.9", role="read", expect=200)
        a, b = one["model_optima"][0], three["model_optima"][0]
        self.assertEqual((a["m"], b["m"]), (1, 3))
        check(self, "same optimum whatever m", a["predicted"], b["predicted"], 0)
        # A narrower confidence level narrows the CI; the mean of 3 new runs has a narrower PI than one run.
        self.assertLess(b["ci"][1] - b["ci"][0], a["ci"][1] - a["ci"][0])
        self.assertLess(b["pi"][1] - b["pi"][0], a["pi"][1] - a["pi"][0])
        # The same interval as POST /predict at the same setting with the same m and confidence.
        _, _, pred = self.server.json("POST", f"/studies/{sid}/predict",
                                      {"settings": b["settings"]["actual"], "m": 3, "confidence": 0.9}, role="read",
                                      expect=200)
        p = pred["predictions"][0]
        for i in range(2):
            check(self, f"PI[{i}] as /predict", p["pi"][i], b["pi"][i], 1e-9)
            check(self, f"CI[{i}] as /predict", p["ci"][i], b["ci"][i], 1e-9)
        for query in ("m=0", "m=1001", "m=abc", "m=-1", "m=", "confidence=1.5", "confidence=0.2", "confidence=abc",
                      "confidence=nan", "confidence=inf", "region=ball"):
            status, _, body = self.server.request("GET", f"/studies/{sid}/optimum?{query}", role="read")
            self.assertEqual(status, 400, f"{query}: {body!r}")

    def test_bad_limits_are_named(self):
        _, _, listed = self.server.json("GET", "/studies", role="read", expect=200)
        count_before = len(listed["studies"])

        def bad(study, status, pointer, needle):
            code, _, body = self.server.request("POST", "/studies", study)
            text = body.decode()
            print(f"  {pointer}: {code} {text[:160]}")
            self.assertEqual(code, status, text)
            self.assertIn(f'"pointer":"{pointer}"', text.replace(" ", ""))
            self.assertIn(needle, text)

        def with_constraint(**changes):
            c = copy.deepcopy(CONSTRAINT)
            c.update(changes)
            return constrained_study(c)

        bad(with_constraint(terms={"omega": 1, "speed": 2}), 422, "/constraints/0/terms/speed", "not a factor")
        bad(with_constraint(terms={}), 422, "/constraints/0/terms", "at least one term")
        bad(with_constraint(terms={"omega": 0}), 422, "/constraints/0/terms", "nonzero")
        bad(with_constraint(terms={"omega": "1"}), 400, "/constraints/0/terms/omega", "number")
        bad(with_constraint(op="<"), 422, "/constraints/0/op", "op must be")
        bad(with_constraint(rhs=1e300), 422, "/constraints/0/rhs", "")
        bad(with_constraint(rhs=0.5), 422, "/constraints/0", "design centre")  # the centre gives 0.965
        bad(with_constraint(rhs=1.45), 422, "/constraints/0", "planned run")   # a run gives 1.50
        extra = constrained_study(CONSTRAINT)
        extra["constraints"][0]["unit"] = "rad/s"
        bad(extra, 400, "/constraints/0/unit", "")
        not_array = constrained_study(CONSTRAINT)
        not_array["constraints"] = CONSTRAINT
        bad(not_array, 400, "/constraints", "array")
        too_many = constrained_study(CONSTRAINT)
        too_many["constraints"] = [CONSTRAINT] * 21
        bad(too_many, 422, "/constraints", "at most 20")
        bad(constrained_study(CONSTRAINT, region="ball"), 422, "/region", "cube")
        eng = constrained_study(CONSTRAINT)
        eng["factors"][2]["engineering_low"] = 41  # above the design's low 40
        bad(eng, 422, "/factors/2/engineering_low", "must not exceed")
        eng = constrained_study(CONSTRAINT)
        eng["factors"][0]["engineering_high"] = 3.0  # below the design's high 3.39
        bad(eng, 422, "/factors/0/engineering_high", "must not be below")
        eng = constrained_study(CONSTRAINT)
        eng["factors"][0]["engineering_high"] = "3.5"
        bad(eng, 400, "/factors/0/engineering_high", "number")
        # Nothing was stored by any of these.
        _, _, listed = self.server.json("GET", "/studies", role="read", expect=200)
        self.assertEqual(len(listed["studies"]), count_before)


class MultiResponseSuggestionsTest(unittest.TestCase):
    """Two responses with goals: suggestions explore the trials' overall desirability D.

    Identity: with the same values under two maximize goals of equal importance and default limits (the observed
    range 30..74 %), D = d = (y - 30) / 44 for every trial, an increasing affine map of y; Suggest's rules (EI, its
    thresholds, the residual GP's evidence, D-optimal points) do not change under such a map, so the suggestions are
    the single-response ones, with predictions mapped the same way.
    """

    def test_desirability_suggestions_equal_the_single_response_ones(self):
        server = Server(api_test.ARGS.binary).start()
        try:
            # Estimates and intervals stay inside physical bounds (D inside 0..1): the identity needs the single
            # response bounded where the map sends 0 and 1, i.e. by the observed range 30..74 %.
            seed = copy.deepcopy(SEED_STUDY)
            seed["responses"] = [dict(SEED_STUDY["responses"][0], min_value=30, max_value=74)]
            _, _, single = server.json("POST", "/studies", seed, expect=201)
            post_results(server, single)
            two = copy.deepcopy(seed)
            two["responses"] = [dict(seed["responses"][0]), dict(seed["responses"][0], key="success_copy")]
            _, _, double = server.json("POST", "/studies", two, expect=201)
            _, _, before = server.json("GET", f"/studies/{double['id']}/suggestions?count=3", role="read",
                                       expect=200)
            self.assertEqual([s["reason"] for s in before["suggestions"]], ["planned"] * 3)
            post_results(server, double, responses=("success", "success_copy"))
            _, _, a = server.json("GET", f"/studies/{single['id']}/suggestions?count=5", role="read", expect=200)
            _, _, b = server.json("GET", f"/studies/{double['id']}/suggestions?count=5", role="read", expect=200)
            self.assertEqual(a["response"], "success")
            self.assertEqual(b["response"], "desirability")
            self.assertEqual(b["responses"], ["success", "success_copy"])
            print("  single:", [(s["reason"], s["settings"]["coded"], s["predicted"]) for s in a["suggestions"]])
            print("  desirability:", [(s["reason"], s["settings"]["coded"], s["predicted"]) for s in b["suggestions"]])
            self.assertEqual(len(a["suggestions"]), len(b["suggestions"]))
            low, high = 30.0, 74.0  # the observed range of the seed table (runs 3 and 9)
            for s, t in zip(a["suggestions"], b["suggestions"]):
                self.assertEqual(s["reason"], t["reason"])
                for key in s["settings"]["coded"]:
                    check(self, f"{s['reason']} coded {key}", s["settings"]["coded"][key],
                          t["settings"]["coded"][key], SUGGESTION_SETTING_TOL)
                if s["predicted"] is None:  # augment points carry no prediction
                    self.assertIsNone(t["predicted"])
                    continue
                check(self, f"{s['reason']} predicted D", (s["predicted"] - low) / (high - low), t["predicted"],
                      DESIRABILITY_TOL)
        finally:
            server.stop()


if __name__ == "__main__":
    run_unittests(vars(api_test), required=("data",))  # --binary and --data into api_test.ARGS
