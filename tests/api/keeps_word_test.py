"""Issue 13, the API keeps its word: idempotency as Stripe does it (a key reused with another body is refused, nothing
stored), a bodyless POST answered at once (RFC 9112 section 6.3: no Content-Length and no Transfer-Encoding is an
empty body), and conditional requests per RFC 9110 (412 for a failed If-Match, If-Match: *, weak If-None-Match,
HEAD on every GET). Every exchange also passes the contract check of fieldtune_server.Server.request.

Usage: keeps_word_test.py --binary PATH/fieldtune --data tests/data
"""
import csv
import io
import json
import os
import re
import socket
import subprocess
import time
import urllib.parse

from fieldtune_server import TOKENS, DemoServerCase, read_reply, run_unittests

ARGS = None
ROUND_TRIP_TOLERANCE = 1e-12  # relative; the same data give the same numbers (the bound)
BODYLESS_BUDGET_S = 0.100  # the bound
BODYLESS_TRIES = 3
READ_TIMEOUT_S = 5  # serve --read-timeout's default: what a bodyless POST used to hang for (then 408)


class KeepsWordTest(DemoServerCase):
    def trials(self):
        return self.server.json("GET", f"/studies/{self.sid}/trials", role="read", expect=200)[2]["trials"]

    def test_reused_key_with_another_body_is_refused(self):
        s, sid = self.server, self.sid
        before = len(self.trials())
        body = {"settings": {"omega": 3.1, "theta": 150, "lM": 45}, "responses": {"success": 61}, "operator": "Li"}
        for how, extra, headers in (("client_id", {"client_id": "kw-1"}, None),
                                    ("Idempotency-Key", {}, {"Idempotency-Key": "kw-2"})):
            status, _, first = s.json("POST", f"/studies/{sid}/trials", dict(body, **extra), role="field",
                                      headers=headers)
            self.assertEqual(status, 201)
            changed = dict(body, **extra, responses={"success": 62})
            status, headers_out, problem = s.json("POST", f"/studies/{sid}/trials", changed, role="field",
                                                  headers=headers)
            self.assertEqual(status, 422)
            self.assertEqual(problem["type"], "urn:fieldtune:problem:idempotency-key-reused")
            self.assertEqual(problem["trial_id"], first["id"])
            self.assertNotIn("idempotent-replayed", headers_out)
            stored = [t for t in self.trials() if t["client_id"] == first["client_id"]]
            self.assertEqual(len(stored), 1)
            self.assertEqual(stored[0]["responses"], {"success": 61.0})  # the first result, not the 62
            status, headers_out, again = s.json("POST", f"/studies/{sid}/trials", dict(body, **extra), role="field",
                                                headers=headers)
            self.assertEqual((status, headers_out.get("idempotent-replayed"), again["id"]), (200, "true", first["id"]))
            print(f"  {how}: reused key with a different body -> 422 and "
                  f"{len(stored)} trial stored; the same body again -> 200 replay of trial {again['id']}")
        self.assertEqual(len(self.trials()), before + 2)
        # An import reusing a key with another row stores none of its rows.
        csv = "omega,theta,lM,success,client_id\n3.2,150,45,60,kw-new\n3.1,150,45,70,kw-1\n"
        status, _, problem = s.json("POST", f"/studies/{sid}/import", role="field", raw=csv, content_type="text/csv")
        self.assertEqual((status, problem["type"]), (422, "urn:fieldtune:problem:idempotency-key-reused"))
        self.assertEqual(len(self.trials()), before + 2)
        print(f"  import with a reused key in row 2 -> {status}, 0 of its 2 rows stored")

    def raw(self, request):
        sock = socket.create_connection(("127.0.0.1", self.server.port), timeout=10)
        try:
            start = time.monotonic()
            sock.sendall(request.encode())
            reply = read_reply(sock)
            return reply, time.monotonic() - start
        finally:
            sock.close()

    def test_bodyless_post_is_an_empty_body(self):
        auth = "Authorization: Bearer " + TOKENS["admin"] + "\r\n"
        # curl -X POST .../admin/backup: no Content-Length, no Transfer-Encoding, keep-alive. The backup itself
        # fsyncs a file, which on a machine busy with builds can take longer than the budget on its own, so what is
        # held to the budget is what the missing framing adds: the best of BODYLESS_TRIES against the best of the
        # same request with Content-Length: 0, the two tried in turn. A hang would add the read timeout; each try is
        # also held to half of it (a tenth, 0.5 s, was once exceeded by the fsync alone on a machine at load 18).
        times = {}
        for _ in range(BODYLESS_TRIES):
            for framing in ("", "Content-Length: 0\r\n"):
                reply, elapsed = self.raw("POST /api/v1/admin/backup HTTP/1.1\r\nHost: t\r\n" + auth + framing +
                                          "\r\n")
                self.assertEqual(reply.split(b"\r\n", 1)[0], b"HTTP/1.1 201 Created", framing)
                self.assertLess(elapsed, READ_TIMEOUT_S / 2)
                times.setdefault(framing, []).append(elapsed)
        best, framed = min(times[""]), min(times["Content-Length: 0\r\n"])
        print(f"  bodyless POST /admin/backup -> 201 in {best * 1000:.1f} ms (best of {BODYLESS_TRIES}); with "
              f"Content-Length: 0 {framed * 1000:.1f} ms; the difference {(best - framed) * 1000:.1f} ms (budget "
              f"{BODYLESS_BUDGET_S * 1000:.0f} ms)")
        self.assertLess(best - framed, BODYLESS_BUDGET_S)
        # A bodyless POST where a body is required is refused at once, not after the read timeout.
        reply, elapsed = self.raw(f"POST /api/v1/studies/{self.sid}/trials HTTP/1.1\r\nHost: t\r\n" + auth + "\r\n")
        status_line = reply.split(b"\r\n", 1)[0]
        print(f"  bodyless POST /trials -> {status_line.decode()} in {elapsed * 1000:.1f} ms")
        self.assertIn(status_line.split(b" ")[1], (b"400", b"415"))
        self.assertLess(elapsed, BODYLESS_BUDGET_S)

    def test_conditional_requests(self):
        s, sid = self.server, self.sid
        t = self.trials()[3]
        url = f"/studies/{sid}/trials/{t['id']}"
        body = {"run_id": t["run_id"], "responses": t["responses"], "reason": "re-read the sheet"}
        v = t["version"]
        # A stale version: 412 Precondition Failed (RFC 9110 section 13.1.1), nothing written.
        status, _, problem = s.json("PUT", url, body, role="field", headers={"If-Match": f'"{v + 5}"'})
        self.assertEqual((status, problem["type"]), (412, "urn:fieldtune:problem:stale-version"))
        # A weak tag never matches If-Match (strong comparison): 412 too.
        status, _, _ = s.json("PUT", url, body, role="field", headers={"If-Match": f'W/"{v}"'})
        self.assertEqual(status, 412)
        # A list with the current version among stale ones, then "*": each applies to the current version.
        status, headers, fixed = s.json("PUT", url, body, role="field", headers={"If-Match": f'"{v + 7}", "{v}"'})
        self.assertEqual((status, fixed["version"], headers["etag"]), (200, v + 1, f'"{v + 1}"'))
        status, headers, fixed = s.json("PUT", url, body, role="field", headers={"If-Match": "*"})
        self.assertEqual((status, fixed["version"]), (200, v + 2))
        print(f"  If-Match stale -> 412, W/ -> 412, list with the current -> 200 (v{v + 1}), * -> 200 (v{v + 2})")
        # If-None-Match: weak comparison, lists and "*" all give 304 on the model and the surface.
        for path in (f"/studies/{sid}/model", f"/studies/{sid}/surface"):
            _, headers, _ = s.request("GET", path, role="read")
            etag = headers["etag"]
            for field in (etag, "W/" + etag, f'"other", {etag}', "*"):
                status, _, out = s.request("GET", path, role="read", headers={"If-None-Match": field})
                self.assertEqual((status, out), (304, b""), field)
            status, _, _ = s.request("GET", path, role="read", headers={"If-None-Match": 'W/"other"'})
            self.assertEqual(status, 200)
        print("  If-None-Match: the tag, W/tag, a list with it and * -> 304; another tag -> 200")

    def test_head_on_every_get(self):
        s, sid = self.server, self.sid
        t = self.trials()[0]
        from openapi_contract import contract
        gets = [template for method, _, template, _ in contract().operations if method == "get"]
        for template in gets:
            path = template.replace("{id}", str(sid)).replace("{tid}", str(t["id"]))
            if path.endswith("/events"):
                continue  # a stream: HEAD is checked below without waiting for events
            g_status, g_headers, g_body = s.request("GET", path, role="admin")
            h_status, h_headers, h_body = s.request("HEAD", path, role="admin")
            self.assertEqual((h_status, h_body), (g_status, b""), path)
            self.assertEqual(h_headers.get("content-type"), g_headers.get("content-type"), path)
            if path.endswith("/metrics"):
                continue  # the counters move between the two requests
            self.assertEqual(h_headers.get("etag"), g_headers.get("etag"), path)
        status, _, body = s.request("HEAD", f"/studies/{sid}/events", role="read")
        self.assertEqual((status, body), (200, b""))
        status, headers, _ = s.request("PATCH", f"/studies/{sid}/model", role="admin", body={})
        self.assertEqual(status, 405)
        self.assertEqual(headers["allow"], "GET, HEAD")
        print(f"  HEAD on {len(gets)} GET operations: the GET's status and headers, no body; Allow lists HEAD")


def numbers(node, prefix=""):
    """{pointer: number} of every number in a JSON value."""
    out = {}
    if isinstance(node, dict):
        for k, v in node.items():
            out.update(numbers(v, f"{prefix}/{k}"))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out.update(numbers(v, f"{prefix}/{i}"))
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        out[prefix] = float(node)
    return out


class RoundTripTest(DemoServerCase):
    """An export imports back: into the same study it stores nothing new; into a new study with the same factors it
    reproduces the model (coefficients, ANOVA, fit) and the optimum; `fieldtune analyze export.csv` reads it."""

    def assertClose(self, a, b, what, tolerance=ROUND_TRIP_TOLERANCE):
        na, nb = numbers(a), numbers(b)
        self.assertEqual(sorted(na), sorted(nb), what)
        worst_key = max(na, key=lambda k: abs(na[k] - nb[k]) / max(1.0, abs(na[k])), default=None)
        worst = abs(na[worst_key] - nb[worst_key]) / max(1.0, abs(na[worst_key])) if worst_key else 0.0
        self.assertLessEqual(worst, tolerance, f"{what}{worst_key}: {na.get(worst_key)} vs {nb.get(worst_key)}")
        return len(na), worst

    def assert_named_after(self, disposition, name):
        """Content-Disposition names the file after the study: filename* its name in UTF-8 (path separators and
        quotes as '_', no leading dots), filename an ASCII fallback of letters, digits, '.', '_' and '-' only."""
        star = re.search(r"filename\*=UTF-8''([^;]+)", disposition)
        plain = re.search(r'filename="([^"]*)"', disposition)
        self.assertTrue(star and plain, disposition)
        expected = name.replace("/", "_").replace("\\", "_").replace('"', "_").lstrip("._ ") + ".csv"
        self.assertEqual(urllib.parse.unquote(star.group(1), errors="strict"), expected)
        self.assertRegex(plain.group(1), r"^[A-Za-z0-9._-]+\.csv$")
        print(f"  {name!r}: {disposition}")
        return plain.group(1)

    def test_export_file_name_is_the_studys_and_safe(self):
        s = self.server
        for name, ascii_name in (('茶/采摘 "A" 2026', "A_2026.csv"), ("采摘试验", None), ("../../etc/passwd", "etc_passwd.csv")):
            body = {"name": name, "factors": [{"key": "x", "low": 0, "high": 1}],
                    "responses": [{"key": "y"}], "design": {"type": "factorial_2level"}}
            other = s.json("POST", "/studies", body, expect=201)[2]
            status, headers, _ = s.request("GET", f"/studies/{other['id']}/export.csv", role="read")
            self.assertEqual(status, 200)
            got = self.assert_named_after(headers["content-disposition"], name)
            self.assertEqual(got, ascii_name or f"study-{other['id']}.csv")

    def test_export_imports_back(self):
        s, sid = self.server, self.sid
        trials = s.json("GET", f"/studies/{sid}/trials", role="read", expect=200)[2]["trials"]
        # History worth carrying: an excluded trial, a corrected one, a trial on an added run, one by settings.
        s.json("POST", f"/studies/{sid}/trials/{trials[2]['id']}:exclude", {"reason": "magnet slipped"}, role="field",
               expect=200)
        t = trials[5]
        s.json("PUT", f"/studies/{sid}/trials/{t['id']}", {"run_id": t["run_id"], "responses": {"success": 70},
                                                           "reason": "misread"},
               role="field", headers={"If-Match": f'"{t["version"]}"'}, expect=200)
        added = s.json("POST", f"/studies/{sid}/runs", {"settings": {"omega": 3.2, "theta": 160, "lM": 50}},
                       role="field", expect=201)[2]
        s.json("POST", f"/studies/{sid}/trials", {"run_id": added["id"], "responses": {"success": 66}}, role="field",
               expect=201)
        s.json("POST", f"/studies/{sid}/trials", {"settings": {"omega": 2.9, "theta": 145, "lM": 44},
                                                  "responses": {"success": 59}}, role="field", expect=201)
        status, headers, csv_body = s.request("GET", f"/studies/{sid}/export.csv", role="read")
        self.assertEqual(status, 200)
        # Issue 12: a UTF-8 BOM (Excel), each factor's and response's label and unit in its column in two '#' rows
        # above the keys, and the study's name as the file name.
        self.assertTrue(csv_body.startswith(b"\xef\xbb\xbf"), csv_body[:20])
        table = list(csv.reader(io.StringIO(csv_body.decode("utf-8-sig"), newline="")))
        labels, units, header = table[0], table[1], table[2]
        self.assertEqual((labels[0], units[0]), ("# label", "# unit"))
        self.assertEqual(len(labels), len(header))
        self.assertEqual(len(units), len(header))
        study = s.json("GET", f"/studies/{sid}", role="read", expect=200)[2]
        for item in study["factors"] + study["responses"]:
            column = header.index(item["key"])
            self.assertEqual((labels[column], units[column]), (item["label"], item["unit"]), item["key"])
        print(f"  export label row: {[labels[header.index(f['key'])] for f in study['factors']]}, units "
              f"{[units[header.index(f['key'])] for f in study['factors']]}")
        self.assert_named_after(headers["content-disposition"], study["name"])
        rows = table[2:]
        for column in ("trial_id", "source", "excluded", "exclusion_reason", "client_id", "correction_reason"):
            self.assertIn(column, header)
        n_trials = len(rows) - 1
        excluded_reasons = [r[header.index("exclusion_reason")] for r in rows[1:] if r[header.index("excluded")] == "true"]
        self.assertEqual(excluded_reasons, ["magnet slipped"])
        self.assertIn("misread", [r[header.index("correction_reason")] for r in rows[1:]])
        model = s.json("GET", f"/studies/{sid}/model", role="read", expect=200)[2]
        optimum = s.json("GET", f"/studies/{sid}/optimum", role="read", expect=200)[2]

        # Into the same study: every row is a trial already there; nothing new.
        _, _, same = s.json("POST", f"/studies/{sid}/import", role="field", raw=csv_body, content_type="text/csv",
                            expect=201)
        after = s.json("GET", f"/studies/{sid}/trials", role="read", expect=200)[2]["trials"]
        self.assertEqual((same["imported"], same["replayed"], len(after)), (0, n_trials, n_trials))
        print(f"  export ({n_trials} trials) -> import into the same study -> {same['imported']} new, "
              f"{same['replayed']} replayed")

        # Into a new study with the same factors, responses and design.
        study = s.json("GET", f"/studies/{sid}", role="read", expect=200)[2]
        new_study = {"name": "round trip", "model": study["model"], "design": study["design"],
                     "factors": [{k: v for k, v in f.items() if k != "letter"} for f in study["factors"]],
                     "responses": study["responses"]}
        other = s.json("POST", "/studies", new_study, expect=201)[2]
        _, _, imported = s.json("POST", f"/studies/{other['id']}/import", role="field", raw=csv_body,
                                content_type="text/csv", expect=201)
        self.assertEqual((imported["imported"], imported["replayed"]), (n_trials, 0))
        model2 = s.json("GET", f"/studies/{other['id']}/model", role="read", expect=200)[2]
        optimum2 = s.json("GET", f"/studies/{other['id']}/optimum", role="read", expect=200)[2]
        self.assertEqual(model2["n"], model["n"])
        counts = []
        for key in ("coefficients", "anova", "fit"):
            counts.append(self.assertClose(model[key], model2[key], key))
        o_count, o_worst = self.assertClose(optimum["desirability"]["solutions"][0],
                                            optimum2["desirability"]["solutions"][0], "optimum")
        print(f"  -> import into a new study: {imported['imported']} trials, n = {model2['n']} "
              f"(1 excluded), coefficients/ANOVA/fit {sum(c for c, _ in counts)} numbers, worst relative "
              f"difference {max(w for _, w in counts):.1e}; optimum {o_count} numbers, {o_worst:.1e} "
              f"(tolerance {ROUND_TRIP_TOLERANCE:g})")

        # fieldtune analyze reads the export itself (excluded rows left out, rows numbered by trial_id).
        path = os.path.join(s.tmp, "export.csv")
        with open(path, "wb") as f:
            f.write(csv_body)
        factors = [f"{f['key']}:{f['low']}:{f['high']}" for f in study["factors"]]
        args = [ARGS.binary, "analyze", path, "--response", "success", "--format", "json"]
        for spec in factors:
            args += ["--factor", spec]
        cli = subprocess.run(args, capture_output=True, text=True)
        self.assertEqual(cli.returncode, 0, cli.stderr)
        offline = json.loads(cli.stdout)
        counts = [self.assertClose(model[key], offline[key], key) for key in ("coefficients", "anova", "fit")]
        self.assertEqual(offline["n"], model["n"])
        print(f"  fieldtune analyze export.csv ({cli.stderr.strip()}) equals /model: n = {offline['n']}, "
              f"{sum(c for c, _ in counts)} numbers, worst relative difference {max(w for _, w in counts):.1e} "
              f"(tolerance {ROUND_TRIP_TOLERANCE:g})")


if __name__ == "__main__":
    run_unittests(globals(), required=("data",))
