"""Issue 13, the rest of "the API keeps its word": no looseness (a bad boolean or paging query parameter is a 400
naming it; excluding an excluded trial, or including an included one, changes nothing; every body error in one
problem's `errors`, and one rule for 400 against 422), canonical numbers (natural values as stored, coded ones to
12 significant digits, integral values as integers on create and on GET, in JSON and the CSV export), and AIP-158
paging of the trials, studies and tokens listings. Every exchange also passes the contract check of
fieldtune_server.Server.request (schema/openapi.yaml).

Usage: strict_test.py --binary PATH/fieldtune --data tests/data
"""
import csv
import json
import re
import unittest

from fieldtune_server import DemoServerCase, assert_problem, run_unittests

ARGS = None
CODED_DIGITS = 12  # significant digits of a coded value (the bound)
# The seed study's limits (tests/data/tea_bbd_midpoint.csv, from JIA et al. 2022 Table 2).
SEED_LIMITS = {"omega": (2.62, 3.39), "theta": (140.0, 170.0), "lM": (40.0, 58.0)}


def significant_digits(x):
    """The significant digits of the shortest text that reads back to x (repr): 0.9999999999999994 has 16."""
    mantissa = repr(float(x)).lower().split("e")[0].replace("-", "").replace(".", "").lstrip("0")
    return len(mantissa.rstrip("0")) if mantissa else 0


class StrictCase(DemoServerCase):
    def trials(self, query=""):
        return self.server.json("GET", f"/studies/{self.sid}/trials{query}", role="read", expect=200)[2]


class LoosenessTest(StrictCase):
    def test_bad_query_parameters_are_400_naming_them(self):
        s, sid = self.server, self.sid
        cases = [("GET", "/studies?archived=maybe", "archived"), ("GET", "/studies?archived=1", "archived"),
                 ("GET", "/studies?archived=", "archived"), ("GET", "/studies?page_size=-1", "page_size"),
                 ("GET", "/studies?page_token=bm90LWEtdG9rZW4", "page_token"),
                 ("GET", f"/studies/{sid}/trials?page_size=ten", "page_size"),
                 ("GET", f"/studies/{sid}/trials?page_size=1.5", "page_size"),
                 ("GET", f"/studies/{sid}/trials?page_token=%%%", "page_token"),
                 ("GET", f"/studies/{sid}/trials?after=-3", "after"), ("GET", "/tokens?page_size=x", "page_size")]
        for method, path, name in cases:
            problem = assert_problem(self, method, path, s.request(method, path, role="admin"), 400,
                                     "invalid-parameter")
            self.assertEqual(problem["parameter"], name)
            self.assertIn(name, problem["detail"])
        status, _, problem = s.json("POST", f"/studies/{sid}/import?allow_outside=yes", role="field",
                                    raw="omega,theta,lM,success\n3.1,150,45,60\n", content_type="text/csv")
        self.assertEqual((status, problem["parameter"]), (400, "allow_outside"))
        self.assertEqual(len(self.trials()["trials"]), 17)  # nothing imported
        # The good spellings still work, and archived=false is the default.
        default = s.json("GET", "/studies", role="read", expect=200)[2]["studies"]
        explicit = s.json("GET", "/studies?archived=false", role="read", expect=200)[2]["studies"]
        self.assertEqual([x["id"] for x in default], [x["id"] for x in explicit])
        s.json("GET", "/studies?archived=true", role="read", expect=200)
        print(f"  {len(cases) + 1} bad query parameters -> 400 invalid-parameter, each naming its parameter")

    def test_excluding_twice_changes_nothing(self):
        s, sid = self.server, self.sid
        t = self.trials()["trials"][5]
        url = f"/studies/{sid}/trials/{t['id']}"

        def model_version():
            return s.json("GET", f"/studies/{sid}", role="read", expect=200)[2]["model_version"]

        v0, m0 = t["version"], model_version()
        _, h1, first = s.json("POST", url + ":exclude", {"reason": "wet shoot"}, role="field", expect=200)
        m1 = model_version()
        _, h2, again = s.json("POST", url + ":exclude", {"reason": "another reason"}, role="field", expect=200)
        m2 = model_version()
        print(f"  exclude: version {v0} -> {first['version']} (model {m0} -> {m1}); exclude again: version "
              f"{again['version']}, ETag {h2['etag']}, reason {again['exclusion_reason']!r} (model {m2})")
        self.assertEqual((first["version"], first["excluded"]), (v0 + 1, True))
        self.assertEqual(m1, m0 + 1)
        self.assertEqual((again["version"], h2["etag"], again["excluded"]), (v0 + 1, h1["etag"], True))
        self.assertEqual(again["exclusion_reason"], "wet shoot")  # the first reason stays
        self.assertEqual(m2, m1)  # no new model
        _, _, back = s.json("POST", url + ":include", {"reason": "fine"}, role="field", expect=200)
        _, _, back_again = s.json("POST", url + ":include", {"reason": "fine"}, role="field", expect=200)
        print(f"  include: version {back['version']}; include again: version {back_again['version']}")
        self.assertEqual((back["version"], back["excluded"]), (v0 + 2, False))
        self.assertEqual((back_again["version"], back_again["excluded"]), (v0 + 2, False))
        self.assertEqual(model_version(), m1 + 1)

    def test_every_body_error_in_one_problem(self):
        s, sid = self.server, self.sid
        path = f"/studies/{sid}/trials"
        # Shape errors (400) and value errors (422) together: 400, every one listed, a 400 one first.
        body = {"settings": {"omega": "fast", "theta": 1e20}, "responses": {"success": 300}, "operator": 7,
                "colour": "red"}
        problem = assert_problem(self, "POST", path, s.request("POST", path, body, role="field"), 400, "wrong-type")
        pointers = {e["pointer"]: e["type"].rsplit(":", 1)[1] for e in problem["errors"]}
        print(f"  {len(problem['errors'])} errors: {pointers}")
        self.assertEqual(pointers, {"/operator": "wrong-type", "/colour": "unknown-field",
                                    "/settings/omega": "wrong-type", "/settings/theta": "out-of-range",
                                    "/settings/lM": "missing-field", "/responses/success": "outside-physical-bounds"})
        self.assertEqual(problem["pointer"], problem["errors"][0]["pointer"])
        self.assertEqual(problem["detail"], problem["errors"][0]["detail"])
        # Only value errors: 422, both listed.
        body = {"settings": {"omega": 3.0, "theta": 2e15, "lM": 45}, "responses": {"success": -5}}
        problem = assert_problem(self, "POST", path, s.request("POST", path, body, role="field"), 422, "out-of-range",
                                 pointer="/settings/theta")
        self.assertEqual([e["pointer"] for e in problem["errors"]], ["/settings/theta", "/responses/success"])
        # A study with two bad factors and a bad response: every one in the answer.
        # (factor b's unknown field is "resolution": "step" is a factor's resolution since issue 12)
        study = {"name": "", "factors": [{"key": "a", "low": 1, "high": "2"}, {"key": "b", "low": 1, "high": 2,
                                                                                "resolution": 1}],
                 "responses": [{"key": "y", "weight": 99}], "design": {"type": "factorial_2level"}}
        problem = assert_problem(self, "POST", "/studies", s.request("POST", "/studies", study), 400, "wrong-type",
                                 pointer="/factors/0/high")
        got = sorted(e["pointer"] for e in problem["errors"])
        print(f"  POST /studies: {got}")
        self.assertEqual(got, ["/factors/0/high", "/factors/1/resolution", "/name", "/responses/0/weight"])
        self.assertEqual(len(self.trials()["trials"]), 17)
        # One error is listed too, so a client reads `errors` whatever their number.
        problem = assert_problem(self, "POST", path, s.request("POST", path, {"run_id": 1}, role="field"), 400,
                                 "missing-field", pointer="/responses")
        self.assertEqual(problem["errors"], [{"pointer": "/responses", "detail": problem["detail"],
                                              "type": "urn:fieldtune:problem:missing-field"}])

    def test_one_rule_for_400_and_422(self):
        """The same mistake gets the same status on every field: a missing reason 400, an empty one 422, a wrong
        type 400, a value out of range 422 - on :exclude, :include and the correction alike."""
        s, sid = self.server, self.sid
        t = self.trials()["trials"][2]
        url = f"/studies/{sid}/trials/{t['id']}"
        put = {"run_id": t["run_id"], "responses": t["responses"]}
        if_match = {"If-Match": f'"{t["version"]}"'}
        cases = [("POST", url + ":exclude", {}, None, 400, "missing-field"),
                 ("POST", url + ":exclude", {"reason": ""}, None, 422, "invalid-value"),
                 ("POST", url + ":exclude", {"reason": 5}, None, 400, "wrong-type"),
                 ("POST", url + ":exclude", {"reason": "x" * 2001}, None, 422, "out-of-range"),
                 ("POST", url + ":include", {"reason": ""}, None, 422, "invalid-value"),
                 ("PUT", url, put, if_match, 400, "missing-field"),
                 ("PUT", url, dict(put, reason=""), if_match, 422, "invalid-value"),
                 ("PUT", url, dict(put, reason=5), if_match, 400, "wrong-type"),
                 ("PUT", url, dict(put, reason="x" * 2001), if_match, 422, "out-of-range")]
        for method, path, body, headers, status, slug in cases:
            assert_problem(self, method, path, s.request(method, path, body, role="field", headers=headers), status,
                           slug, pointer="/reason")
        after = next(x for x in self.trials()["trials"] if x["id"] == t["id"])
        self.assertEqual(after["version"], t["version"])  # nothing written


class CanonicalNumbersTest(StrictCase):
    def test_seed_study_numbers_as_stored(self):
        s, sid = self.server, self.sid
        _, _, raw_study = s.request("GET", f"/studies/{sid}", role="read")
        _, _, raw_runs = s.request("GET", f"/studies/{sid}/runs", role="read")
        _, _, raw_trials = s.request("GET", f"/studies/{sid}/trials", role="read")
        text = (raw_study + raw_runs + raw_trials).decode()
        for bad in ("3.3899999999999997", "0.9999999999999994", "170.0", "140.0"):
            self.assertNotIn(bad, text)
        self.assertIn('"high":170,', raw_study.decode())
        self.assertIn('"high":3.39,', raw_study.decode())
        runs = json.loads(raw_runs)["runs"]
        levels = {k: {lo, hi, (lo + hi) / 2} for k, (lo, hi) in SEED_LIMITS.items()}
        for run in runs:
            for key, x in run["settings"].items():
                self.assertIn(x, levels[key], (run["std_order"], key))
            for key, c in run["coded"].items():
                self.assertIn(c, (-1, 0, 1), (run["std_order"], key))
        corner = next(r for r in runs if r["std_order"] == 2)
        print(f"  run 2: settings {corner['settings']}, coded {corner['coded']}")
        self.assertEqual(corner["settings"]["omega"], 3.39)
        self.assertEqual(corner["coded"]["omega"], 1)
        # The CSV export: the same stored values, shortest text.
        _, _, export = s.request("GET", f"/studies/{sid}/export.csv", role="read")
        # The keys' header follows the '#' label and unit rows (issue 12), which the CSV reader skips as well.
        lines = [l for l in export.decode("utf-8-sig").splitlines() if not l.startswith("#")]
        rows = list(csv.DictReader(lines))
        omegas = sorted({r["omega"] for r in rows})
        thetas = sorted({r["theta"] for r in rows})
        print(f"  export.csv omega {omegas}, theta {thetas}")
        self.assertEqual(omegas, ["2.62", "3.005", "3.39"])
        self.assertEqual(thetas, ["140", "155", "170"])
        # POST /predict answers the settings as sent, coded to 12 digits.
        _, _, pred = s.json("POST", f"/studies/{sid}/predict", {"settings": {"omega": 3.39, "theta": 152.3,
                                                                              "lM": 41.7}}, role="read", expect=200)
        settings = pred["predictions"][0]["settings"]
        print(f"  predict at omega 3.39, theta 152.3, lM 41.7: {settings}")
        self.assertEqual(settings["actual"], {"omega": 3.39, "theta": 152.3, "lM": 41.7})
        self.assertEqual(settings["coded"]["omega"], 1)
        for c in settings["coded"].values():
            self.assertLessEqual(significant_digits(c), CODED_DIGITS, c)
        # The optimum's and the suggestions' coded settings too.
        _, _, optimum = s.request("GET", f"/studies/{sid}/optimum", role="read")
        _, _, suggestions = s.request("GET", f"/studies/{sid}/suggestions", role="read")
        coded = [float(x) for x in re.findall(rb'"coded":\{([^}]*)\}', optimum + suggestions)
                 for x in re.findall(rb":(-?[0-9.eE+-]+)", x)]
        worst = max(significant_digits(c) for c in coded)
        print(f"  {len(coded)} coded values in /optimum and /suggestions, at most {worst} significant digits")
        self.assertGreater(len(coded), 10)
        self.assertLessEqual(worst, CODED_DIGITS)

    def test_integers_the_same_on_create_and_get(self):
        s = self.server
        study = {"name": "numbers", "factors": [{"key": "a", "low": 140, "high": 170.0},
                                                {"key": "b", "low": 2.62, "high": 3.39}],
                 "responses": [{"key": "y", "weight": 1, "lower": 10.0}],
                 "design": {"type": "central_composite", "centre_points": 2}}
        status, _, created = s.request("POST", "/studies", study)
        self.assertEqual(status, 201)
        sid = json.loads(created)["id"]
        _, _, got = s.request("GET", f"/studies/{sid}", role="read")
        _, _, listed = s.request("GET", "/studies", role="read")
        factors_created = re.search(rb'"factors":\[.*?\]', created).group(0)
        factors_got = re.search(rb'"factors":\[.*?\]', got).group(0)
        print(f"  create: {factors_created.decode()}")
        print(f"  GET:    {factors_got.decode()}")
        self.assertEqual(factors_created, factors_got)
        self.assertIn(factors_got, listed)
        self.assertIn(b'"high":170,', factors_got)
        self.assertIn(b'"low":140,', factors_got)
        self.assertIn(b'"lower":10,', got)
        # The CCD's axial coded values are alpha = 2^(k/4) = sqrt(2) to 12 significant digits; the naturals as stored.
        runs = json.loads(created)["runs"]
        axial = sorted({abs(r["coded"]["a"]) for r in runs} - {0, 1})
        print(f"  CCD |coded a| beyond the cube: {axial} (sqrt 2 = {2 ** 0.5!r})")
        self.assertEqual(len(axial), 1)
        self.assertEqual(axial[0], float(f"{2 ** 0.5:.{CODED_DIGITS}g}"))
        _, _, export = s.request("GET", f"/studies/{sid}/runs", role="read")
        self.assertEqual(json.loads(export)["runs"], [dict(r, status="pending", trial_ids=[], claimed_by=None,
                                                           lease_expires_at=None) for r in runs])


class PagingTest(StrictCase):
    def page_through(self, path, key, size, role="read"):
        """Every page of `path` at `size`: (the ids in order, the number of pages)."""
        ids, token, pages = [], "", 0
        sep = "&" if "?" in path else "?"
        while True:
            _, _, page = self.server.json("GET", f"{path}{sep}page_size={size}&page_token={token}", role=role,
                                          expect=200)
            pages += 1
            self.assertLessEqual(len(page[key]), size)
            ids += [x["id"] for x in page[key]]
            token = page["next_page_token"]
            if not token:
                return ids, pages
            self.assertEqual(len(page[key]), size)  # only the last page is short
            self.assertLess(pages, 100)

    def test_trials_pages(self):
        s, sid = self.server, self.sid
        everything = self.trials()
        all_ids = [t["id"] for t in everything["trials"]]
        self.assertEqual(everything["next_page_token"], "")
        self.assertEqual(all_ids, sorted(all_ids))
        ids, pages = self.page_through(f"/studies/{sid}/trials", "trials", 5)
        print(f"  {len(all_ids)} trials at page_size 5: {pages} pages, the same ids in the same order: "
              f"{ids == all_ids}")
        self.assertEqual(ids, all_ids)
        self.assertEqual(pages, -(-len(all_ids) // 5))
        # A page beside `after`: the token belongs to its `after`.
        cursor = everything["trials"][9]["cursor"]
        later = [t["id"] for t in everything["trials"] if t["cursor"] > cursor]
        ids, _ = self.page_through(f"/studies/{sid}/trials?after={cursor}", "trials", 3)
        self.assertEqual(ids, later)
        first = self.trials(f"?after={cursor}&page_size=3")
        self.assertTrue(first["next_page_token"])
        self.assertEqual(first["cursor"], everything["cursor"])
        path = f"/studies/{sid}/trials?after=0&page_token={first['next_page_token']}"
        problem = assert_problem(self, "GET", path, s.request("GET", path, role="read"), 400, "invalid-parameter")
        self.assertEqual(problem["parameter"], "page_token")
        # The same token on another listing is refused too.
        path = f"/studies?page_token={first['next_page_token']}"
        self.assertEqual(s.request("GET", path, role="read")[0], 400)
        # page_size above the maximum is served as the maximum (AIP-158: coerce), 0 as all.
        self.assertEqual([t["id"] for t in self.trials("?page_size=5000")["trials"]], all_ids)
        self.assertEqual([t["id"] for t in self.trials("?page_size=0")["trials"]], all_ids)

    def test_studies_and_tokens_pages(self):
        s = self.server
        for i in range(4):
            factors = [{"key": "a", "low": 0, "high": 1}, {"key": "b", "low": 0, "high": 1}]
            body = {"name": f"paging {i}", "factors": factors, "responses": [{"key": "y"}],
                    "design": {"type": "factorial_2level"}}
            sid = s.json("POST", "/studies", body, expect=201)[2]["id"]
            if i == 1:
                s.json("PATCH", f"/studies/{sid}", {"archived": True}, expect=200)
        for archived in ("false", "true"):
            everything = s.json("GET", f"/studies?archived={archived}", role="read", expect=200)[2]
            all_ids = [x["id"] for x in everything["studies"]]
            ids, pages = self.page_through(f"/studies?archived={archived}", "studies", 2)
            print(f"  archived={archived}: {len(all_ids)} studies at page_size 2 in {pages} pages")
            self.assertEqual(ids, all_ids)
            self.assertEqual(pages, -(-len(all_ids) // 2))
        token = s.json("GET", "/studies?archived=true&page_size=1", role="read", expect=200)[2]["next_page_token"]
        self.assertEqual(s.request("GET", f"/studies?archived=false&page_token={token}", role="read")[0], 400)
        for i in range(3):
            s.json("POST", "/tokens", {"name": f"crew {i}", "role": "field"}, expect=201)
        all_ids = [x["id"] for x in s.json("GET", "/tokens", expect=200)[2]["tokens"]]
        ids, pages = self.page_through("/tokens", "tokens", 2, role="admin")
        print(f"  {len(all_ids)} tokens at page_size 2 in {pages} pages")
        self.assertEqual(ids, all_ids)
        self.assertGreaterEqual(len(all_ids), 4)


if __name__ == "__main__":
    run_unittests(globals(), required=("data",))
