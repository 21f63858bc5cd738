"""API tests of proportion responses and the binomial (logit) surface (issue 15): a response declared
`kind: "proportion"` keeps its trials as successes out of attempts through the store, the model cache and the core;
GET /model?family=binomial|quasibinomial, GET /optimum?family=... and GET /suggestions?family=... are answered from the
model snapshot of each version; the quasi-binomial family is the default of a proportion (declared, or a value response
whose trials all arrive as successes out of attempts) and least squares (gaussian) that of a value response with a
plain number among its trials, such as the seed paper's percentages; a trial with 0 attempts (or a plain number
for a proportion) is refused with a 422 and nothing is stored.

Usage: binomial_test.py --binary PATH/fieldtune --data tests/data
Reference numbers: tests/data/binomial_glm_reference.csv, computed once with R's glm(cbind(s, n - s) ~ ...,
family = binomial | quasibinomial), drop1 and anova by tests/reference_r/binomial_glm.R, on (a) the seed study
(JIA Jiangming et al., Trans. CSAM 2022, Table 2, tests/data/tea_bbd_midpoint.csv) as successes out of 300 attempts
per run (3 x 100 picks, successes = rate x 3) and (b) Bliss's beetle mortality (tests/data/beetle_bliss.csv, Dobson &
Barnett Table 7.2: killed out of 56-63 beetles per dose), the quadratic in coded log-dose.
"""
import csv
import math
import os
import unittest

from fieldtune_server import Server, assert_problem, run_unittests

REL_TOL = 1e-6   # the bar: R's numbers matched to 1e-6 relative, here through the API's JSON
ABS_FLOOR = 1e-12  # for reference values that are (near) zero: |expected - actual| <= REL_TOL * max(|expected|, floor)
SEED_ATTEMPTS = 300  # 3 x 100 picks per run (seed README)
PAPER_ROUNDING = 0.005 + 1e-9  # the paper prints 2 decimals

FACTORS = [{"key": "omega", "unit": "rad/s", "low": 2.62, "high": 3.39},
           {"key": "theta", "unit": "deg", "low": 140, "high": 170},
           {"key": "lM", "unit": "mm", "low": 40, "high": 58}]
PROPORTION = {"key": "success", "unit": "%", "goal": "maximize", "kind": "proportion"}
SEED_STUDY = {"name": "Tea shoot picker, success as counts", "factors": FACTORS, "responses": [PROPORTION],
              "design": {"type": "box_behnken", "centre_points": 5}}
# R's term names as the API names them (tests/reference_r/binomial_glm.R writes A^2 for the column A2).
DEVIANCE_FIELDS = {"drop_deviance": "deviance", "drop_lr_chisq": "lr_chisq", "drop_chisq_p": "chisq_p",
                   "drop_f": "f", "drop_f_p": "f_p"}
COEFFICIENT_FIELDS = {"estimate": "estimate", "se": "std_error", "statistic": "statistic", "p": "p",
                      "ci_low": "ci_low", "ci_high": "ci_high"}
FIT_FIELDS = ["deviance", "df_residual", "null_deviance", "pearson_chisq", "dispersion", "deviance_r2",
              "log_likelihood", "mcfadden_r2", "aic"]
LOF_FIELDS = {"lof_deviance": "lof_deviance", "lof_df": "lof_df", "pe_deviance": "pe_deviance", "pe_df": "pe_df",
              "lof_chisq_p": "chisq_p", "pe_dispersion": "pe_dispersion", "lof_f": "f", "lof_f_p": "f_p"}


def read_reference():
    """{(dataset, family): {(kind, name): value}} from the R output."""
    out = {}
    with open(os.path.join(ARGS.data, "binomial_glm_reference.csv")) as f:
        for row in csv.DictReader(l for l in f if not l.startswith("#")):
            out.setdefault((row["dataset"], row["family"]), {})[(row["kind"], row["name"])] = float(row["value"])
    return out


def read_rows(name):
    with open(os.path.join(ARGS.data, name)) as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(l for l in f if not l.startswith("#"))]


class BinomialApiTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.reference = read_reference()
        cls.server = Server(ARGS.binary).start()
        cls.seed = cls.create_seed()
        cls.beetle = cls.create_beetle()
        cls.percent = cls.create_seed_percent()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    # ---- fixtures
    @classmethod
    def create_seed(cls, spec=SEED_STUDY):
        """A study of `spec` with the seed's 17 results posted as successes out of 300 attempts, one per run."""
        _, _, study = cls.server.json("POST", "/studies", spec, expect=201)
        rows, used = read_rows("tea_bbd_midpoint.csv"), set()
        for run in study["runs"]:
            s = run["settings"]
            i = next(i for i, r in enumerate(rows) if i not in used and all(abs(r[k] - s[k]) < 1e-9 for k in s))
            used.add(i)
            successes = round(rows[i]["success"] * SEED_ATTEMPTS / 100)
            body = {"run_id": run["id"], "responses": {"success": {"successes": successes,
                                                                    "attempts": SEED_ATTEMPTS}}}
            cls.server.json("POST", f"/studies/{study['id']}/trials", body, role="field", expect=201)
        return study

    @classmethod
    def create_seed_percent(cls):
        """The seed study as the paper (and the demo) has it: a value response, each run's rate in percent."""
        _, _, study = cls.server.json("POST", "/studies", dict(SEED_STUDY, responses=[
            {"key": "success", "unit": "%", "goal": "maximize", "min_value": 0, "max_value": 100}]), expect=201)
        rows, used = read_rows("tea_bbd_midpoint.csv"), set()
        for run in study["runs"]:
            s = run["settings"]
            i = next(i for i, r in enumerate(rows) if i not in used and all(abs(r[k] - s[k]) < 1e-9 for k in s))
            used.add(i)
            cls.server.json("POST", f"/studies/{study['id']}/trials",
                            {"run_id": run["id"], "responses": {"success": rows[i]["success"]}}, role="field",
                            expect=201)
        return study

    @classmethod
    def create_beetle(cls):
        rows = read_rows("beetle_bliss.csv")
        study = {"name": "Bliss beetles", "model": "quadratic",
                 "factors": [{"key": "dose", "unit": "log10 mg/l", "low": 1.6907, "high": 1.8839}],
                 "responses": [{"key": "killed", "goal": "minimize", "kind": "proportion"}],
                 "design": {"type": "custom", "runs": [{"dose": r["dose"]} for r in rows]}}
        _, _, created = cls.server.json("POST", "/studies", study, expect=201)
        for run, r in zip(created["runs"], rows):
            body = {"run_id": run["id"], "responses": {"killed": {"successes": int(r["killed"]),
                                                                   "attempts": int(r["beetles"])}}}
            cls.server.json("POST", f"/studies/{created['id']}/trials", body, role="field", expect=201)
        return created

    def model(self, study, family, expect=200, **kw):
        _, headers, body = self.server.json("GET", f"/studies/{study['id']}/model?family={family}", role="read",
                                            expect=expect, **kw)
        return headers, body

    # ---- checks
    def close(self, label, expected, actual):
        print(f"  {label}: R {expected!r} API {actual!r}")
        self.assertIsNotNone(actual, label)
        self.assertLessEqual(abs(expected - actual), REL_TOL * max(abs(expected), ABS_FLOOR), label)

    def check_against_r(self, dataset, family, body):
        ref = self.reference[(dataset, family)]
        self.assertTrue(body["estimable"], body)
        self.assertEqual((body["family"], body["link"]), (family, "logit"))
        coefficients = {c["term"]: c for c in body["coefficients"]}
        table = {t["term"]: t for t in body["deviance_table"]}
        lof = body["lack_of_fit"]
        checked = 0
        for (kind, name), value in ref.items():
            if kind in COEFFICIENT_FIELDS:
                actual = coefficients[name][COEFFICIENT_FIELDS[kind]]
            elif kind in DEVIANCE_FIELDS:
                actual = table[name][DEVIANCE_FIELDS[kind]]
            elif kind in FIT_FIELDS:
                actual = body["fit"][kind]
            elif kind in LOF_FIELDS:
                actual = lof[LOF_FIELDS[kind]]
            else:
                continue  # predictions at R's points: the core's reference test (the API predicts at its optimum)
            self.close(f"{dataset} {family} {kind} {name}", value, actual)
            checked += 1
        if not any(k in LOF_FIELDS for k, _ in ref):
            self.assertIsNone(lof, "no replicated settings: no deviance lack of fit")
        return checked

    def check_rate_optimum(self, dataset, family, factors, optimum, maximize):
        """The optimum's logit and rate from R's coefficients at the API's coded settings, its CI inside 0..100 %."""
        ref = self.reference[(dataset, family)]
        coded = [optimum["settings"]["coded"][f["key"]] for f in factors]
        eta = self.eta_from_r(ref, coded)
        self.close(f"{dataset} {family} optimum eta from R's coefficients", eta, optimum["eta"])
        self.close(f"{dataset} {family} optimum rate", 100 / (1 + math.exp(-eta)), optimum["rate"])
        print(f"  {dataset} {family} optimum {optimum['settings']['actual']}: {optimum['rate']:.3f} % "
              f"CI {optimum['ci_low']:.3f}..{optimum['ci_high']:.3f}")
        self.assertTrue(0 <= optimum["ci_low"] <= optimum["rate"] <= optimum["ci_high"] <= 100, optimum)
        self.assertEqual(optimum["goal"], "maximize" if maximize else "minimize")

    # ---- tests
    def test_proportion_declared_and_kept_as_counts(self):
        _, _, study = self.server.json("GET", f"/studies/{self.seed['id']}", role="read", expect=200)
        response = study["responses"][0]
        self.assertEqual((response["kind"], response["min_value"], response["max_value"]), ("proportion", 0, 100))
        _, _, trials = self.server.json("GET", f"/studies/{self.seed['id']}/trials", role="read", expect=200)
        first = trials["trials"][0]["responses"]["success"]
        self.assertEqual(first["attempts"], SEED_ATTEMPTS)
        self.assertAlmostEqual(first["value"], 100 * first["successes"] / SEED_ATTEMPTS, delta=1e-12)
        _, _, plain = self.server.json("POST", "/studies", dict(SEED_STUDY, responses=[
            {"key": "success", "goal": "maximize"}]), expect=201)
        self.assertEqual(plain["responses"][0]["kind"], "value")
        bad = self.server.request("POST", "/studies", dict(SEED_STUDY, responses=[dict(PROPORTION, kind="count")]))
        assert_problem(self, "POST", "/studies", bad, 422, "invalid-value", "/responses/0/kind")

    def test_seed_matches_r_through_the_api(self):
        for family in ("binomial", "quasibinomial"):
            _, body = self.model(self.seed, family)
            self.assertEqual(body["n"], 17)
            self.assertEqual(body["attempts"], 17 * SEED_ATTEMPTS)
            checked = self.check_against_r("seed", family, body)
            print(f"  seed {family}: {checked} numbers within {REL_TOL} of R")
            self.assertGreaterEqual(checked, 60)
            self.assertTrue(body["read_me"].startswith("Read the binomial (logit) surface"))

    def test_beetle_matches_r_through_the_api(self):
        for family in ("binomial", "quasibinomial"):
            _, body = self.model(self.beetle, family)
            self.assertEqual(body["n"], 8)
            checked = self.check_against_r("beetle", family, body)
            self.assertGreaterEqual(checked, 25)

    def test_optimum_of_the_rate(self):
        for family in ("binomial", "quasibinomial"):
            _, _, body = self.server.json("GET", f"/studies/{self.seed['id']}/optimum?family={family}",
                                          role="read", expect=200)
            self.assertEqual((body["family"], body["not_estimable"]), (family, []))
            self.check_rate_optimum("seed", family, FACTORS, body["model_optima"][0], True)
            # The model's own optimum (in the /model body) is the same search over the same region.
            _, model = self.model(self.seed, family)
            self.assertAlmostEqual(model["optimum"]["rate"], body["model_optima"][0]["rate"], delta=1e-9)
        _, _, low = self.server.json("GET", f"/studies/{self.beetle['id']}/optimum?family=binomial&confidence=0.9",
                                     role="read", expect=200)
        self.check_rate_optimum("beetle", "binomial", [{"key": "dose"}], low["model_optima"][0], False)
        self.assertEqual(low["model_optima"][0]["confidence"], 0.9)

    def same_body(self, path, explicit):
        """The default answer of `path` is the one with `explicit` (bodies and, where given, ETags)."""
        sep = "&" if "?" in path else "?"
        _, headers, default = self.server.request("GET", path, role="read")
        _, explicit_headers, body = self.server.request("GET", f"{path}{sep}{explicit}", role="read")
        self.assertEqual(default, body, f"{path} default vs {explicit}")
        self.assertEqual(headers.get("etag"), explicit_headers.get("etag"))

    def test_default_of_a_proportion_is_the_quasibinomial_surface(self):
        sid = self.seed["id"]
        self.same_body(f"/studies/{sid}/model", "family=quasibinomial")
        self.same_body(f"/studies/{sid}/optimum", "family=quasibinomial")
        _, _, default = self.server.json("GET", f"/studies/{sid}/model", role="read", expect=200)
        self.assertEqual(default["family"], "quasibinomial")
        self.check_against_r("seed", "quasibinomial", default)
        # The Design-Expert table is still there, asked for by name: the paper's ANOVA of the same 17 rates.
        _, gaussian = self.model(self.seed, "gaussian")
        self.assertIn("anova", gaussian)
        self.assertNotIn("family", gaussian)
        _, _, optimum = self.server.json("GET", f"/studies/{sid}/optimum?family=gaussian", role="read", expect=200)
        self.assertIn("desirability", optimum)

    def test_default_of_a_value_response_is_the_least_squares_analysis(self):
        sid = self.percent["id"]
        self.same_body(f"/studies/{sid}/model", "family=gaussian")
        self.same_body(f"/studies/{sid}/optimum", "family=gaussian")
        self.same_body(f"/studies/{sid}/suggestions", "family=gaussian")
        _, body = self.model(self.percent, "gaussian")
        self.check_paper_anova(body)  # as the seed study shows it by default
        _, _, suggestions = self.server.json("GET", f"/studies/{sid}/suggestions", role="read", expect=200)
        self.assertEqual((suggestions["family"], suggestions["model"]), ("gaussian", "surrogate"))
        # A value response has no binomial surface to drive suggestions: asked for explicitly, a 409 saying why.
        reply = self.server.request("GET", f"/studies/{sid}/suggestions?family=binomial", role="read")
        assert_problem(self, "GET", "suggestions", reply, 409, "conflict")

    def test_suggestions_on_the_logit_surface(self):
        """GET /suggestions?family=quasibinomial (the default here): the recommendation is the rate's maximum of the
        logit surface (the GLM's quadratic plus a Matérn residual on the logit scale, core/surrogate.h FromBinomial),
        at the seed's corner A=+1, B=-1, C=-1 as the GLM's own; its CI is eta -+ q se_eta on the logit scale with R's
        quantile (normal or t(7), read off R's CI there) and se_eta the API's se over the delta method's 100 mu (1 - mu);
        its PI for one more run of 300 attempts adds R's dispersion / (300 mu (1 - mu)). (The bare GLM's rate and CI
        there are R's to 1e-6 in the core unit test with the residual off; here the residual moves them.)"""
        sid = self.seed["id"]
        self.same_body(f"/studies/{sid}/suggestions", "family=quasibinomial")
        for family in ("binomial", "quasibinomial"):
            _, _, body = self.server.json("GET", f"/studies/{sid}/suggestions?family={family}", role="read",
                                          expect=200)
            self.check_logit_recommendation(family, body)
            rec = body["recommended"]
            # /optimum of the same family recommends the same, beside the rate's own optimum.
            _, _, optimum = self.server.json("GET", f"/studies/{sid}/optimum?family={family}", role="read",
                                             expect=200)
            self.assertEqual(optimum["recommended"], rec)
            print(f"  seed {family} suggestions: {[g['reason'] for g in body['suggestions']]}, recommended "
                  f"{rec['predicted']:.3f} % CI {rec['ci'][0]:.3f}..{rec['ci'][1]:.3f} PI {rec['pi'][0]:.3f}..{rec['pi'][1]:.3f}")

    def check_logit_recommendation(self, family, body):
        """GET /suggestions' body of the seed study on `family`'s logit surface: the recommendation at the seed's
        corner A=+1, B=-1, C=-1 with its CI and PI from R's quantile and dispersion there
        (test_suggestions_on_the_logit_surface), every suggestion's CI inside 0..100 %."""
        ref = self.reference[("seed", family)]
        self.assertEqual((body["family"], body["model"]), (family, "binomial_glm"))
        self.assertNotIn("family_detail", body)
        rec = body["recommended"]
        coded = [rec["settings"]["coded"][f["key"]] for f in FACTORS]
        self.assertEqual(coded, [1, -1, -1], rec)
        key = "1;-1;-1"
        high = ref[("pred_ci_high", key)] / 100
        q = (math.log(high / (1 - high)) - ref[("pred_eta", key)]) / ref[("pred_se_eta", key)]
        mu = rec["predicted"] / 100
        eta = math.log(mu / (1 - mu))
        se_eta = rec["se"] / (100 * mu * (1 - mu))
        self.close(f"seed {family} recommended ci_low", 100 / (1 + math.exp(-(eta - q * se_eta))), rec["ci"][0])
        self.close(f"seed {family} recommended ci_high", 100 / (1 + math.exp(-(eta + q * se_eta))), rec["ci"][1])
        se_pred = math.sqrt(se_eta ** 2 + ref[("dispersion", "")] / (SEED_ATTEMPTS * mu * (1 - mu)))
        self.close(f"seed {family} recommended pi_low", 100 / (1 + math.exp(-(eta - q * se_pred))), rec["pi"][0])
        self.close(f"seed {family} recommended pi_high", 100 / (1 + math.exp(-(eta + q * se_pred))), rec["pi"][1])
        self.assertEqual(rec["rule"], "rate_posterior_mean")
        for g in body["suggestions"]:
            self.assertTrue(0 < g["ci"][0] <= g["predicted"] <= g["ci"][1] < 100, g)

    def check_paper_anova(self, body):
        """The paper's ANOVA (JIA et al. 2022, Table 3, printed to 2 decimals: model SS 2698.45 on 9 df, F 5.87; BC
        729.00, F 14.27) in a least-squares GET /model body."""
        self.assertNotIn("family", body)
        rows = {r["source"]: r for r in body["anova"]}
        for source, ss, df, f in (("model", 2698.45, 9, 5.87), ("BC", 729.00, 1, 14.27)):
            self.assertEqual(rows[source]["df"], df)
            self.assertAlmostEqual(rows[source]["ss"], ss, delta=PAPER_ROUNDING)
            self.assertAlmostEqual(rows[source]["f"], f, delta=PAPER_ROUNDING)

    def test_undeclared_counts_are_a_proportion_by_implication(self):
        """Issue 15's implied proportion (issue 10's new user): a study created without `kind`, the seed's results
        posted as successes out of 300 attempts. Every default (GET /model, /optimum with its `recommended`,
        /suggestions) is the quasi-binomial logit surface, matched to R's glm as for the declared study; the
        Design-Expert analysis is still there by name (?family=gaussian: the paper's ANOVA). One trial posted as a plain
        number turns every default to least squares (the logit surface can no longer be fitted)."""
        plain = {"key": "success", "unit": "%", "goal": "maximize"}
        study = self.create_seed(dict(SEED_STUDY, responses=[plain]))
        sid = study["id"]
        _, _, stored = self.server.json("GET", f"/studies/{sid}", role="read", expect=200)
        self.assertEqual(stored["responses"][0]["kind"], "value")
        # GET /model: the quasi-binomial surface, R's numbers.
        self.same_body(f"/studies/{sid}/model", "family=quasibinomial")
        _, _, model = self.server.json("GET", f"/studies/{sid}/model", role="read", expect=200)
        self.assertEqual(model["family"], "quasibinomial")
        self.assertEqual((model["n"], model["attempts"]), (17, 17 * SEED_ATTEMPTS))
        checked = self.check_against_r("seed", "quasibinomial", model)
        self.assertGreaterEqual(checked, 60)
        # GET /optimum: the rate's optimum from R's coefficients, and the suggestions' recommendation.
        self.same_body(f"/studies/{sid}/optimum", "family=quasibinomial")
        _, _, optimum = self.server.json("GET", f"/studies/{sid}/optimum", role="read", expect=200)
        self.assertEqual((optimum["family"], optimum["not_estimable"]), ("quasibinomial", []))
        self.check_rate_optimum("seed", "quasibinomial", FACTORS, optimum["model_optima"][0], True)
        # GET /suggestions: the logit surface's recommendation at the seed's corner with R's CI and PI there.
        self.same_body(f"/studies/{sid}/suggestions", "family=quasibinomial")
        _, _, suggestions = self.server.json("GET", f"/studies/{sid}/suggestions", role="read", expect=200)
        self.check_logit_recommendation("quasibinomial", suggestions)
        self.assertEqual(optimum["recommended"], suggestions["recommended"])
        # The Design-Expert analysis by name: the paper's ANOVA of the same 17 rates, the least-squares optimum.
        _, gaussian = self.model(study, "gaussian")
        self.check_paper_anova(gaussian)
        _, _, ls_optimum = self.server.json("GET", f"/studies/{sid}/optimum?family=gaussian", role="read", expect=200)
        self.assertIn("desirability", ls_optimum)
        _, _, ls_suggestions = self.server.json("GET", f"/studies/{sid}/suggestions?family=gaussian", role="read",
                                                expect=200)
        self.assertEqual((ls_suggestions["family"], ls_suggestions["model"]), ("gaussian", "surrogate"))
        # One more trial as a plain number: the response is a measured value again, every default least squares.
        self.server.json("POST", f"/studies/{sid}/trials",
                         {"run_id": study["runs"][0]["id"], "responses": {"success": 58}}, role="field", expect=201)
        self.same_body(f"/studies/{sid}/model", "family=gaussian")
        self.same_body(f"/studies/{sid}/optimum", "family=gaussian")
        self.same_body(f"/studies/{sid}/suggestions", "family=gaussian")
        _, body = self.model(study, "quasibinomial")
        self.assertFalse(body["estimable"])
        self.assertIn("successes out of attempts", body["detail"])

    def test_suggestions_fall_back_while_the_surface_cannot_be_fitted(self):
        study = self.server.json("POST", "/studies", SEED_STUDY, expect=201)[2]
        for run in study["runs"][:5]:
            self.server.json("POST", f"/studies/{study['id']}/trials",
                             {"run_id": run["id"], "responses": {"success": {"successes": 120, "attempts": 300}}},
                             role="field", expect=201)
        _, _, body = self.server.json("GET", f"/studies/{study['id']}/suggestions", role="read", expect=200)
        self.assertEqual(body["family"], "gaussian")
        self.assertIn("quasibinomial surface of 'success' cannot be fitted", body["family_detail"])
        self.assertEqual(body["suggestions"][0]["reason"], "planned")
        reply = self.server.request("GET", f"/studies/{study['id']}/suggestions?family=quasibinomial", role="read")
        assert_problem(self, "GET", "suggestions", reply, 409, "conflict")
        # /optimum's default recommends what /suggestions' default does (the Gaussian surrogate, 5 trials = k + 2, the
        # first count with a recommendation), though the rest of /optimum is the quasi-binomial answer; with the family
        # asked for by name there is no surface to recommend from.
        _, _, optimum = self.server.json("GET", f"/studies/{study['id']}/optimum", role="read", expect=200)
        self.assertEqual(optimum["family"], "quasibinomial")
        self.assertIsNotNone(body["recommended"])
        self.assertEqual(optimum["recommended"], body["recommended"])
        _, _, named = self.server.json("GET", f"/studies/{study['id']}/optimum?family=quasibinomial", role="read",
                                       expect=200)
        self.assertIsNone(named["recommended"])

    def test_suggestions_of_a_desirability_have_no_binomial_family(self):
        two = dict(SEED_STUDY, responses=[PROPORTION, dict(PROPORTION, key="intact")])
        study = self.server.json("POST", "/studies", two, expect=201)[2]
        _, _, body = self.server.json("GET", f"/studies/{study['id']}/suggestions", role="read", expect=200)
        self.assertEqual((body["response"], body["family"]), ("desirability", "gaussian"))
        reply = self.server.request("GET", f"/studies/{study['id']}/suggestions?family=binomial", role="read")
        assert_problem(self, "GET", "suggestions", reply, 400, "invalid-parameter")
        # With trials, /optimum's default (quasi-binomial: every response is a proportion) recommends what
        # /suggestions' default does: the Gaussian surrogate's best overall desirability.
        for i, run in enumerate(study["runs"]):
            counts = {"success": {"successes": 150 + 7 * i, "attempts": 300},
                      "intact": {"successes": 260 - 5 * i, "attempts": 300}}
            self.server.json("POST", f"/studies/{study['id']}/trials", {"run_id": run["id"], "responses": counts},
                             role="field", expect=201)
        _, _, body = self.server.json("GET", f"/studies/{study['id']}/suggestions", role="read", expect=200)
        _, _, optimum = self.server.json("GET", f"/studies/{study['id']}/optimum", role="read", expect=200)
        self.assertEqual(optimum["family"], "quasibinomial")
        self.assertIsNotNone(body["recommended"])
        self.assertEqual(optimum["recommended"], body["recommended"])

    def eta_from_r(self, ref, coded):
        eta = 0.0
        for (kind, name), value in ref.items():
            if kind != "estimate":
                continue
            x = 1.0
            for letter, c in zip("ABC", coded):
                x *= c ** (name.count(letter) * (2 if f"{letter}^2" in name else 1))
            eta += value * x
        return eta

    def test_binomial_model_etag_and_version(self):
        study = self.server.json("POST", "/studies", SEED_STUDY, expect=201)[2]
        trial = {"run_id": study["runs"][0]["id"], "responses": {"success": {"successes": 150, "attempts": 300}}}
        headers, body = self.model(study, "quasibinomial")
        self.assertFalse(body["estimable"])
        self.assertIn("no trials", body["detail"])
        for run in study["runs"]:
            self.server.json("POST", f"/studies/{study['id']}/trials",
                             dict(trial, run_id=run["id"],
                                  responses={"success": {"successes": 100 + run["std_order"] * 7, "attempts": 300}}),
                             role="field", expect=201)
        headers, body = self.model(study, "quasibinomial")
        self.assertTrue(body["estimable"])
        status, _, _ = self.server.request("GET", f"/studies/{study['id']}/model?family=quasibinomial", role="read",
                                           headers={"If-None-Match": headers["etag"]})
        self.assertEqual(status, 304)
        _, binomial = self.model(study, "binomial")
        self.assertNotEqual(self.model(study, "binomial")[0]["etag"], headers["etag"])
        self.assertEqual(binomial["version"], body["version"])
        self.server.json("POST", f"/studies/{study['id']}/trials", trial, role="field", expect=201)
        _, newer = self.model(study, "quasibinomial")
        self.assertGreater(newer["version"], body["version"])
        self.assertEqual(newer["n"], body["n"] + 1)

    def test_zero_attempts_and_numbers_refused(self):
        sid = self.seed["id"]
        _, _, before = self.server.json("GET", f"/studies/{sid}/trials", role="read", expect=200)
        run = self.seed["runs"][0]["id"]
        zero = self.server.request("POST", f"/studies/{sid}/trials",
                                   {"run_id": run, "responses": {"success": {"successes": 0, "attempts": 0}}},
                                   role="field")
        assert_problem(self, "POST", f"/studies/{sid}/trials", zero, 422, "out-of-range",
                       "/responses/success/attempts")
        number = self.server.request("POST", f"/studies/{sid}/trials", {"run_id": run, "responses": {"success": 40}},
                                     role="field")
        assert_problem(self, "POST", f"/studies/{sid}/trials", number, 422, "invalid-value", "/responses/success")
        _, _, after = self.server.json("GET", f"/studies/{sid}/trials", role="read", expect=200)
        self.assertEqual(len(after["trials"]), len(before["trials"]))

    def test_bad_family_is_400(self):
        for path in ("model", "optimum", "suggestions"):
            reply = self.server.request("GET", f"/studies/{self.seed['id']}/{path}?family=poisson", role="read")
            assert_problem(self, "GET", path, reply, 400, "invalid-parameter")

    def test_values_are_not_a_binomial_surface(self):
        _, _, study = self.server.json("POST", "/studies", dict(SEED_STUDY, responses=[
            {"key": "success", "goal": "maximize"}]), expect=201)
        for run in study["runs"]:
            self.server.json("POST", f"/studies/{study['id']}/trials",
                             {"run_id": run["id"], "responses": {"success": 50 + run["std_order"]}}, role="field",
                             expect=201)
        _, body = self.model(study, "binomial")
        self.assertFalse(body["estimable"])
        self.assertIn("successes out of attempts", body["detail"])
        _, _, optimum = self.server.json("GET", f"/studies/{study['id']}/optimum?family=binomial", role="read",
                                         expect=200)
        self.assertEqual((optimum["model_optima"], optimum["not_estimable"]), ([], ["success"]))

    def test_separation_warned_with_finite_output(self):
        # No successes at the two low doses, all at the two high ones: the logit-linear MLE lies at infinity.
        doses = [1.0, 2.0, 3.0, 4.0]
        study = {"name": "separated", "model": "linear",
                 "factors": [{"key": "dose", "low": 1, "high": 4}],
                 "responses": [{"key": "killed", "kind": "proportion", "goal": "maximize"}],
                 "design": {"type": "custom", "runs": [{"dose": d} for d in doses]}}
        _, _, created = self.server.json("POST", "/studies", study, expect=201)
        for run, s in zip(created["runs"], [0, 0, 10, 10]):
            self.server.json("POST", f"/studies/{created['id']}/trials",
                             {"run_id": run["id"], "responses": {"killed": {"successes": s, "attempts": 10}}},
                             role="field", expect=201)
        _, body = self.model(created, "binomial")
        print(f"  separation: {body['separation']}; {body['warnings'][0][:100]}")
        self.assertTrue(body["separation"]["detected"])
        self.assertEqual(len(body["separation"]["runs"]), 4)
        self.assertTrue(any(w.startswith("separation") for w in body["warnings"]))
        for c in body["coefficients"]:
            self.assertTrue(all(c[k] is not None and math.isfinite(c[k]) for k in ("estimate", "std_error")), c)


if __name__ == "__main__":
    run_unittests(globals(), required=("data",))
