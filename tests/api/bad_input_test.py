"""Bad input on every write endpoint of the real `fieldtune serve`: each case gets a clear 4xx with an
application/problem+json body whose detail names the problem, and leaves the database unchanged (every table's row
count and content hash, read with sqlite3, and a digest of every GET listing, before and after each case).

The write endpoints come from `fieldtune serve --print-route-roles` (every method but GET), so a new route gets at
least the generic cases (NaN, huge numbers, invalid UTF-8, deep nesting, unknown fields, oversized bodies, ...).
Also: `../` paths on the static files, SQL-looking strings (rejected or stored verbatim, never executed) and slow
clients cut by the request deadline (serve --request-timeout) or the read timeout (--read-timeout).

Usage: bad_input_test.py --binary PATH/fieldtune
"""
import copy
import hashlib
import json
import os
import re
import socket
import sqlite3
import threading
import time
import unittest

from fieldtune_server import Server, read_reply, run_unittests
from security_test import route_table

ARGS = None

REQUEST_TIMEOUT_S = 3  # serve --request-timeout: the whole request must arrive within this
READ_TIMEOUT_S = 2     # serve --read-timeout: the longest pause inside a request
CUT_SLACK_S = 1.5      # scheduling slack on this shared 2-core machine when timing a cut
PAYLOAD_LIMIT = 1 << 20  # HttpOptions::payload_max_bytes
LONG_STRING = 1_000_000  # "very long": 1 MB, still under the body limit
DEEP = 10_000            # nesting levels
SQL = "'; DROP TABLE trials;--"

SETTINGS = {"omega": 3.0, "theta": 150, "lM": 45}
FACTORS = [{"key": "omega", "unit": "rad/s", "low": 2.62, "high": 3.39},
           {"key": "theta", "unit": "deg", "low": 140, "high": 170},
           {"key": "lM", "unit": "mm", "low": 40, "high": 58}]
STUDY = {"name": "bad input", "factors": FACTORS,
         "responses": [{"key": "success", "unit": "%", "goal": "maximize", "min_value": 0, "max_value": 100}],
         "design": {"type": "box_behnken", "centre_points": 5}}

INVALID_UTF8 = [b"\xff\xfe", b"\xc0\xaf", b"\xe2\x82", b"\xed\xa0\x80"]  # bad bytes, overlong, cut, surrogate
RAW = "__RAW_TOKEN__"


def db_digest(path):
    """{table: (rows, sha256 of the sorted rows)} for every table of the SQLite file."""
    con = sqlite3.connect(path, timeout=30)
    con.text_factory = bytes  # compare bytes: invalid UTF-8 stored by a bug must show, not crash the digest
    try:
        out = {}
        tables = [t.decode() for (t,) in con.execute("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name")]
        for table in tables:
            rows = sorted(repr(r) for r in con.execute(f'SELECT * FROM "{table}"'))
            out[table] = (len(rows), hashlib.sha256("\n".join(rows).encode()).hexdigest())
        return out
    finally:
        con.close()


def api_digest(server):
    """A hash of every GET listing: studies (archived too), each study, its runs and trials; the tokens."""
    parts = []
    paths = ["/studies?archived=true", "/tokens"]
    _, _, studies = server.json("GET", "/studies?archived=true", role="admin", expect=200)
    for s in studies["studies"]:
        paths += [f"/studies/{s['id']}", f"/studies/{s['id']}/runs", f"/studies/{s['id']}/trials"]
    for p in paths:
        status, _, body = server.request("GET", p, role="admin")
        parts.append(f"{p} {status} {body.decode()}")
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def pointer_of(field):
    return "/" + field if field else "/"


def set_path(body, field, value):
    """Sets body[a][b]... for field "a/b" (list indices as digits)."""
    keys = field.split("/")
    node = body
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node[k]
    last = keys[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


def del_path(body, field):
    keys = field.split("/")
    node = body
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node[k]
    del node[keys[-1]]


def with_raw(body, field, raw):
    """The JSON text of `body` with `field` replaced by the raw text `raw` (bytes)."""
    b = copy.deepcopy(body)
    set_path(b, field, RAW)
    return json.dumps(b).encode().replace(json.dumps(RAW).encode(), raw)


class Spec:
    """A write endpoint: a valid body and its fields by kind (paths like "settings/omega")."""

    def __init__(self, body, strings=(), numbers=(), bools=(), objects=(), required=(), nested=(), headers=None,
                 empty_ok=False):
        self.body, self.strings, self.numbers, self.bools = body, list(strings), list(numbers), list(bools)
        self.objects, self.required, self.nested = list(objects), list(required), list(nested)
        self.headers = headers or {}
        self.empty_ok = empty_ok  # no body is a valid request (so not a bad-input case)


class Fixture:
    """A server with one study, three trials and the ids the endpoints need."""

    def __init__(self, extra_args=()):
        # --min-body-rate 1: a body at a byte a second keeps its rate, so the request deadline is what cuts it
        # (the rate itself is tested in tests/reliability/connections_test.py).
        self.server = Server(ARGS.binary, extra_args=["--request-timeout", str(REQUEST_TIMEOUT_S),
                                                      "--read-timeout", str(READ_TIMEOUT_S),
                                                      "--min-body-rate", "1"] + list(extra_args))
        self.server.start()
        s = self.server
        _, _, self.study = s.json("POST", "/studies", STUDY, expect=201)
        self.sid = self.study["id"]
        self.runs = self.study["runs"]
        self.trials = []
        for i, run in enumerate(self.runs[:3]):
            _, _, t = s.json("POST", f"/studies/{self.sid}/trials",
                             {"run_id": run["id"], "responses": {"success": 40 + i}}, role="field", expect=201)
            self.trials.append(t)
        self.tid = self.trials[0]["id"]
        self.version = self.trials[0]["version"]
        # A run held by "rig-1" for an hour (the work queue's heartbeat and release need one).
        _, _, claimed = s.json("POST", f"/studies/{self.sid}/runs:claim", {"client": "rig-1", "lease_seconds": 3600},
                               role="field", expect=201)
        self.rid = claimed["id"]

    def path(self, pattern):
        return pattern.replace("{id}", str(self.sid)).replace("{tid}", str(self.tid)).replace("{rid}", str(self.rid))

    def specs(self):
        seed = copy.deepcopy(STUDY)
        return {
            ("POST", "/tokens"): Spec({"name": "phone-9", "role": "field"}, strings=["name", "role"],
                                      required=["name", "role"]),
            ("POST", "/studies"): Spec(seed, strings=["name", "factors/0/key"], numbers=["factors/0/low"],
                                       objects=["design"], required=["name", "factors", "responses", "design",
                                                                     "factors/0/low"],
                                       nested=["design", "factors/0"]),
            ("POST", "/designs:preview"): Spec({"factors": seed["factors"], "design": seed["design"]},
                                               strings=["factors/0/key"], numbers=["factors/0/low"],
                                               objects=["design"], required=["factors", "design", "factors/0/low"],
                                               nested=["design", "factors/0"]),
            ("PATCH", "/studies/{id}"): Spec({"name": "renamed", "notes": "n", "archived": False},
                                             strings=["name", "notes"], bools=["archived"]),
            ("POST", "/studies/{id}/runs"): Spec({"settings": dict(SETTINGS), "reason": "manual", "client_id": "r-1"},
                                                 strings=["reason", "client_id"], numbers=["settings/omega"],
                                                 objects=["settings"], required=["settings", "settings/lM"],
                                                 nested=["settings"]),
            ("POST", "/studies/{id}/runs:claim"): Spec({"client": "rig-2", "lease_seconds": 30}, strings=["client"],
                                                       numbers=["lease_seconds"], required=["client"]),
            ("POST", "/studies/{id}/runs/{rid}:heartbeat"): Spec({"client": "rig-1", "lease_seconds": 30},
                                                                 strings=["client"], numbers=["lease_seconds"],
                                                                 required=["client"]),
            ("POST", "/studies/{id}/runs/{rid}:release"): Spec({"client": "rig-1"}, strings=["client"],
                                                               required=["client"]),
            ("POST", "/studies/{id}/trials"): Spec(
                {"settings": dict(SETTINGS), "responses": {"success": 50}, "operator": "Li", "notes": "n",
                 "client_id": "c-1"},
                strings=["operator", "notes", "client_id"], numbers=["settings/omega", "responses/success"],
                objects=["settings"], required=["responses", "settings/lM"], nested=["settings", "responses"]),
            ("POST", "/studies/{id}/trials/{tid}:exclude"): Spec({"reason": "wet"}, strings=["reason"],
                                                                 required=["reason"]),
            ("POST", "/studies/{id}/trials/{tid}:include"): Spec({"reason": "dry"}, strings=["reason"],
                                                                 required=["reason"]),
            ("PUT", "/studies/{id}/trials/{tid}"): Spec(
                {"run_id": self.trials[0]["run_id"], "responses": {"success": 60}, "notes": "n", "reason": "typo"},
                strings=["reason", "notes"], numbers=["responses/success", "run_id"], objects=["responses"],
                required=["reason", "responses"], nested=["responses"],
                headers={"If-Match": f'"{self.version}"'}),
            ("POST", "/studies/{id}/predict"): Spec({"settings": dict(SETTINGS), "m": 3},
                                                    numbers=["settings/omega", "m"], objects=["settings"],
                                                    required=["settings", "settings/theta"], nested=["settings"]),
            ("POST", "/admin/backup"): Spec({}, empty_ok=True),
        }


class Checker:
    """Sends one bad request and checks the problem and that nothing changed."""

    def __init__(self, case, fixture):
        self.case, self.fx, self.count = case, fixture, 0
        self.last = None  # the state after the previous case: nothing but bad requests comes between two cases

    def snapshot(self):
        return db_digest(self.fx.server.db), api_digest(self.fx.server)

    def expect(self, label, method, path, statuses, slugs=None, pointer=None, detail=None, role="admin", **kw):
        # The state before this case is the one the previous case left (checked equal to the one before it), so every
        # case is still compared with the state the first one found; one snapshot per case instead of two.
        before = self.last or self.snapshot()
        status, headers, out = self.fx.server.request(method, path, role=role, **kw)
        after = self.last = self.snapshot()
        with self.case.subTest(label):
            try:
                problem = json.loads(out)
            except ValueError:
                problem = {}
            text = problem.get("detail", "")
            print(f"  {label}: {method} {path[:60]} -> {status} {problem.get('type', '?').split(':')[-1]} "
                  f"{problem.get('pointer', '')}: {text[:110]}")
            self.case.assertIn(status, statuses, f"{label}: {out[:300]!r}")
            self.case.assertEqual(headers.get("content-type"), "application/problem+json", label)
            self.case.assertEqual(problem.get("status"), status, label)
            self.case.assertTrue(text, f"{label}: empty detail")
            if slugs is not None:
                self.case.assertIn(problem["type"].split(":")[-1], slugs, label)
            if pointer is not None:
                self.case.assertEqual(problem.get("pointer"), pointer, label)
            if detail is not None:  # the detail, or the per-row errors of a CSV import
                self.case.assertRegex(text + " " + json.dumps(problem.get("errors", "")), detail, label)
            self.case.assertEqual(after[0], before[0], f"{label}: the database changed")
            self.case.assertEqual(after[1], before[1], f"{label}: a GET listing changed")
        self.count += 1
        return problem


def json_cases(spec):
    """(label, raw body bytes, statuses, slugs, pointer, detail regex) for one JSON write endpoint."""
    body = spec.body
    cases = []
    # Wrong types: a field of each kind gets a value of another type.
    for f in spec.strings:
        for bad in (12345, ["a"], {"a": 1}):
            b = copy.deepcopy(body)
            set_path(b, f, bad)
            cases.append((f"wrong type {f}={json.dumps(bad)}", json.dumps(b).encode(), {400}, {"wrong-type"},
                          pointer_of(f), re.escape(f.split("/")[-1])))
    for f in spec.numbers:
        for bad in ("3.0", True, [1]):
            b = copy.deepcopy(body)
            set_path(b, f, bad)
            cases.append((f"wrong type {f}={json.dumps(bad)}", json.dumps(b).encode(), {400}, {"wrong-type"},
                          pointer_of(f), re.escape(f.split("/")[-1])))
    for f in spec.bools:
        b = copy.deepcopy(body)
        set_path(b, f, "yes")
        cases.append((f"wrong type {f}=\"yes\"", json.dumps(b).encode(), {400}, {"wrong-type"}, pointer_of(f), f))
    for f in spec.objects:
        b = copy.deepcopy(body)
        set_path(b, f, "x")
        cases.append((f"wrong type {f}=\"x\"", json.dumps(b).encode(), {400}, {"wrong-type"}, pointer_of(f), f))
    for top in ("[]", "null", '"text"', "42"):
        cases.append((f"body {top}", top.encode(), {400}, {"wrong-type"}, "/", "expected an object"))
    # NaN and Infinity as raw tokens, in a number field (or any field).
    target = (spec.numbers or spec.strings or [None])[0]
    for tok in ("NaN", "Infinity", "-Infinity", "nan"):
        raw = with_raw(body, target, tok.encode()) if target else ('{"x": %s}' % tok).encode()
        cases.append((f"{tok} in {target}", raw, {400}, {"non-finite-number"}, None, "NaN and Infinity"))
    # Huge numbers: beyond a double (1e400) and at its edge (1e308).
    for tok in ("1e400", "-1e400"):
        raw = with_raw(body, target, tok.encode()) if target else ('{"x": %s}' % tok).encode()
        cases.append((f"{tok} in {target}", raw, {422}, {"out-of-range"}, None, "overflow|too large"))
    for f in spec.numbers:
        b = copy.deepcopy(body)
        set_path(b, f, 1e308)
        cases.append((f"1e308 in {f}", json.dumps(b).encode(), {400, 422},
                      {"out-of-range", "outside-region", "outside-physical-bounds", "wrong-type", "invalid-value"},
                      pointer_of(f), None))
    # Very long strings (1 MB).
    for f in spec.strings or []:
        b = copy.deepcopy(body)
        set_path(b, f, "x" * LONG_STRING)
        cases.append((f"1 MB string in {f}", json.dumps(b).encode(), {422}, {"out-of-range"}, pointer_of(f),
                      "longer than"))
    if not spec.strings:
        b = dict(copy.deepcopy(body), zzz_long="x" * LONG_STRING)
        cases.append(("1 MB string in an unknown field", json.dumps(b).encode(), {400}, {"unknown-field"},
                      "/zzz_long", "unknown field"))
    # Invalid UTF-8 in a string (or a key), and a lone surrogate escape.
    for f in (spec.strings or [None])[:2]:
        for bad in INVALID_UTF8 + [b"\\ud800"]:
            raw = with_raw(body, f, b'"ab' + bad + b'cd"') if f else b'{"k' + bad + b'": 1}'
            cases.append((f"invalid UTF-8 {bad!r} in {f}", raw, {400}, {"malformed-json"}, None,
                          "not valid JSON or not valid UTF-8"))
    # Deep nesting: 10k arrays, 10k objects, and 10k unclosed brackets.
    f = target or "x"
    b = copy.deepcopy(body) if target else {}
    for label, raw in (("arrays", b"[" * DEEP + b"]" * DEEP), ("objects", b'{"a":' * DEEP + b"1" + b"}" * DEEP),
                       ("unclosed", b"[" * DEEP)):
        text = with_raw(b, f, raw) if target else b'{"x": ' + raw + b"}"
        cases.append((f"{DEEP} nested {label} in {f}", text, {400}, {"malformed-json"}, None, "nested deeper"))
    # Unknown fields, at the top and inside nested objects.
    b = dict(copy.deepcopy(body), zzz_unknown=1)
    cases.append(("unknown field", json.dumps(b).encode(), {400}, {"unknown-field"}, "/zzz_unknown", "zzz_unknown"))
    for n in spec.nested:
        b = copy.deepcopy(body)
        node = b
        for k in n.split("/"):
            node = node[int(k)] if isinstance(node, list) else node[k]
        node["zzz_unknown"] = 1
        cases.append((f"unknown field in {n}", json.dumps(b).encode(), {400}, {"unknown-field"},
                      f"/{n}/zzz_unknown", "zzz_unknown"))
    # Missing fields.
    for f in spec.required:
        b = copy.deepcopy(body)
        del_path(b, f)
        cases.append((f"missing {f}", json.dumps(b).encode(), {400}, {"missing-field"}, pointer_of(f),
                      re.escape(f.split("/")[-1])))
    # Syntax.
    cases.append(("truncated JSON", json.dumps(body).encode()[:-1] or b"{", {400}, {"malformed-json"}, None, None))
    cases.append(("trailing garbage", json.dumps(body).encode() + b" x", {400}, {"malformed-json"}, None, None))
    if not spec.empty_ok:
        cases.append(("empty body", b"", {400}, {"malformed-json"}, None, None))
    return cases


class BadInputTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.fx = Fixture()
        cls.check = Checker(None, cls.fx)

    @classmethod
    def tearDownClass(cls):
        cls.fx.server.stop()

    def setUp(self):
        self.check.case = self

    def write_routes(self):
        return [(m, p) for m, p, _ in route_table(ARGS.binary) if m != "GET"]

    def test_every_json_write_endpoint(self):
        specs = self.fx.specs()
        routes = self.write_routes()
        total = 0
        for method, pattern in routes:
            if pattern.endswith("/import"):
                continue  # text/csv: test_csv_import
            spec = specs.get((method, pattern))
            if spec is None:
                print(f"  {method} {pattern}: no specific table, generic cases only")
                spec = Spec({}, empty_ok=True)
            path = self.fx.path(pattern)
            start = self.check.count
            for label, raw, statuses, slugs, pointer, detail in json_cases(spec):
                self.check.expect(f"{method} {pattern} {label}", method, path, statuses, slugs, pointer, detail,
                                  raw=raw, headers=spec.headers)
            # Transport-level cases for every endpoint.
            self.check.expect(f"{method} {pattern} body over the limit", method, path, {413}, {"payload-too-large"},
                              raw=b'{"notes": "' + b"x" * (PAYLOAD_LIMIT + 1024) + b'"}', headers=spec.headers)
            self.check.expect(f"{method} {pattern} text/plain", method, path, {415}, {"unsupported-media-type"},
                              raw=json.dumps(spec.body), content_type="text/plain", headers=spec.headers)
            n = self.check.count - start
            total += n
            print(f"  == {method} {pattern}: {n} bad-input cases")
        print(f"  == {len(routes) - 1} JSON write endpoints, {total} cases")
        self.assertGreaterEqual(len(routes), 10)

    def test_csv_import(self):
        path = self.fx.path("/studies/{id}/import")
        head = "std,success,notes\n"

        def csv(label, text, statuses, slugs, detail=None, content_type="text/csv"):
            data = text if isinstance(text, bytes) else text.encode()
            return self.check.expect(f"import {label}", "POST", path, statuses, slugs, None, detail, role="field",
                                     raw=data, content_type=content_type)

        csv("as application/json", head + "4,50,\n", {415}, {"unsupported-media-type"}, "text/csv",
            content_type="application/json")
        csv("no rows", head, {422}, {"invalid-csv"}, "no rows")
        for bad in ("NaN", "nan", "inf", "-Infinity", "1e400", "1e308", "abc", "12/0", "5/3", "0x10", ""):
            p = csv(f"response {bad!r}", head + f"4,{bad},\n", {422}, {"invalid-csv", "outside-physical-bounds"})
            if bad:
                self.assertTrue(p["errors"], bad)
        csv("factor 'high'", "omega,theta,lM,success\nhigh,150,45,50\n", {422}, {"invalid-csv"})
        csv("factor 1e400", "omega,theta,lM,success\n1e400,150,45,50\n", {422}, {"invalid-csv"})
        csv("unknown column", "std,success,colour\n4,50,red\n", {422}, {"invalid-csv"})
        csv("missing factor column", "omega,theta,success\n3,150,50\n", {422}, {"invalid-csv"})
        csv("no response column", "std\n4\n", {422}, {"invalid-csv"})
        csv("std not planned", head + "999,50,\n", {422}, {"invalid-csv"})
        csv("std " + SQL, head + f'"{SQL}",50,\n', {422}, {"invalid-csv"})
        csv("unterminated quote", head + '4,50,"open\n', {422}, {"invalid-csv"})
        for bad in INVALID_UTF8:
            csv(f"invalid UTF-8 {bad!r} in notes", head.encode() + b"4,50,ab" + bad + b"cd\n", {422},
                {"invalid-csv"}, "UTF-8")
        csv("1 MB notes", head + "4,50," + "x" * LONG_STRING + "\n", {422}, {"invalid-csv"}, "longer than")
        csv("1 MB operator", "std,success,operator\n4,50," + "x" * LONG_STRING + "\n", {422}, {"invalid-csv"},
            "longer than")
        csv("10001 rows", head + "4,50,\n" * 10001, {413}, {"payload-too-large"}, "10000 rows")
        csv("body over the limit", head + "4,50," + "x" * (PAYLOAD_LIMIT + 1024) + "\n", {413},
            {"payload-too-large"})
        print(f"  == import: cases so far {self.check.count}")

    def test_declared_length_over_the_limit(self):
        """Content-Length of 10 GB with no body: 413 at once or within the read timeout, nothing stored."""
        before = db_digest(self.fx.server.db)
        start = time.time()
        reply = raw_exchange(self.fx.server.port,
                             f"POST /api/v1/studies/{self.fx.sid}/trials HTTP/1.1\r\nHost: x\r\n"
                             f"Authorization: Bearer field-secret-0123456789abcdef\r\n"
                             "Content-Type: application/json\r\nContent-Length: 10000000000\r\n\r\n{".encode())
        elapsed = time.time() - start
        print(f"  declared 10 GB: {reply[:40]!r} after {elapsed:.2f} s (read timeout {READ_TIMEOUT_S} s)")
        self.assertTrue(reply.startswith(b"HTTP/1.1 413"), reply[:200])
        self.assertIn(b"application/problem+json", reply)
        self.assertLess(elapsed, READ_TIMEOUT_S + CUT_SLACK_S)
        self.assertEqual(db_digest(self.fx.server.db), before)
        self.check.count += 1

    def test_sql_in_path_and_query(self):
        self.check.expect("SQL in the study id", "GET", "/studies/1;DROP%20TABLE%20trials", {404}, {"not-found"},
                          role="read")
        self.check.expect("SQL in a cursor", "GET", f"/studies/{self.fx.sid}/trials?after=1%3BDROP%20TABLE%20trials",
                          {400}, {"invalid-parameter"}, role="read")
        self.check.expect("SQL in If-Match", "PUT", self.fx.path("/studies/{id}/trials/{tid}"), {400},
                          {"invalid-parameter"}, role="field", body={"responses": {"success": 1}, "reason": "x"},
                          headers={"If-Match": '"1; DROP TABLE trials"'})

    def test_slow_clients(self):
        port = self.fx.server.port
        body = json.dumps({"settings": SETTINGS, "responses": {"success": 50}, "client_id": "slow-1"}).encode()
        head = (f"POST /api/v1/studies/{self.fx.sid}/trials HTTP/1.1\r\nHost: x\r\n"
                f"Authorization: Bearer field-secret-0123456789abcdef\r\nContent-Type: application/json\r\n"
                f"Content-Length: {len(body)}\r\n\r\n").encode()
        before = db_digest(self.fx.server.db)
        # A byte a second: every pause is under the read timeout, so only the request deadline cuts it.
        cases = [("body at 1 byte/s", head, body, 1.0, REQUEST_TIMEOUT_S),
                 ("headers at 1 byte/s", b"", head + body, 1.0, REQUEST_TIMEOUT_S),
                 ("stalls after half the body", head + body[:len(body) // 2], b"", 0, READ_TIMEOUT_S)]
        for label, first, rest, pause, limit in cases:
            # Another client is served normally meanwhile (the slow one holds one pool thread, not the server).
            result = {}
            t = threading.Thread(target=lambda: result.update(slow_send(port, first, rest, pause, 30)))
            t.start()
            time.sleep(0.5)
            t0 = time.time()
            status, _, _ = self.fx.server.request("GET", "/health", role=None)
            served = time.time() - t0
            t.join()
            reply, elapsed = result["reply"], result["elapsed"]
            status_line = reply.split(b"\r\n")[0]
            print(f"  slow client, {label}: {status_line!r} after {elapsed:.2f} s "
                  f"(limit {limit} s); /health meanwhile {status} in {served * 1000:.0f} ms")
            self.assertEqual(status, 200)
            self.assertTrue(reply.startswith(b"HTTP/1.1 408"), reply[:300])
            self.assertIn(b"application/problem+json", reply)
            self.assertIn(b"X-Content-Type-Options: nosniff", reply)
            problem = json.loads(reply.split(b"\r\n\r\n", 1)[1])
            self.assertEqual(problem["type"], "urn:fieldtune:problem:request-timeout")
            self.assertIn("not received in time", problem["detail"])
            self.assertGreaterEqual(elapsed, limit - 0.5)
            self.assertLess(elapsed, limit + CUT_SLACK_S + 1.0)  # + one pause of the client
            self.check.count += 1
        self.assertEqual(db_digest(self.fx.server.db), before, "a cut request was stored")


class StaticFilesTest(unittest.TestCase):
    """`../` and encoded forms on the dashboard's static files: a 400 problem, nothing outside the web folder."""

    def test_traversal(self):
        server = Server(ARGS.binary)
        web = os.path.join(server.tmp, "web")
        os.makedirs(os.path.join(web, "js"))
        with open(os.path.join(web, "index.html"), "w") as f:
            f.write("<!doctype html><title>fieldtune</title>")
        with open(os.path.join(server.tmp, "secret.txt"), "w") as f:
            f.write("SECRET outside the web folder")
        server.extra_args = ["--web", web]
        server.start()
        try:
            paths = ["/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/..%2f..%2fetc%2fpasswd",
                     "/%2E%2E/secret.txt", "/js/../../secret.txt", "/js/%2e%2e/%2e%2e/secret.txt",
                     "/..%5c..%5csecret.txt", "/%2e%2e%5csecret.txt", "/./../secret.txt",
                     "/api/v1/../../secret.txt", "/index.html%00.txt"]
            count = 0
            for p in paths:
                reply = raw_exchange(server.port, f"GET {p} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n".encode())
                status_line = reply.split(b"\r\n")[0]
                body = reply.split(b"\r\n\r\n", 1)[-1]
                print(f"  GET {p} -> {status_line!r} {body[:90]!r}")
                self.assertRegex(status_line, rb"^HTTP/1.1 4\d\d ", p)
                self.assertNotIn(b"root:", body, p)
                self.assertNotIn(b"SECRET", body, p)
                self.assertIn(b"application/problem+json", reply.split(b"\r\n\r\n", 1)[0], p)
                self.assertIn(b'"detail"', body, p)
                count += 1
            # A double-encoded path is a file name with '%' in it: not found, never the file above.
            reply = raw_exchange(server.port, b"GET /%252e%252e/secret.txt HTTP/1.1\r\nHost: x\r\n\r\n")
            self.assertRegex(reply.split(b"\r\n")[0], rb"^HTTP/1.1 404 ")
            self.assertNotIn(b"SECRET", reply)
            status, _, _ = server.request("GET", "/health", role=None)
            self.assertEqual(status, 200)
            print(f"  == static traversal: {count + 1} paths refused")
        finally:
            server.stop()


class SqlTextTest(unittest.TestCase):
    """SQL-looking strings in every text field a write accepts: stored verbatim as text (read back equal), and every
    table still there with the rows expected."""

    def test_sql_strings_are_text(self):
        fx = Fixture()
        s = fx.server
        try:
            tables = set(db_digest(s.db))
            _, _, study = s.json("POST", "/studies", dict(copy.deepcopy(STUDY), name=SQL, notes=SQL), expect=201)
            sid = study["id"]
            _, _, tok = s.json("POST", "/tokens", {"name": SQL, "role": "read"}, expect=201)
            _, _, t = s.json("POST", f"/studies/{sid}/trials",
                             {"settings": SETTINGS, "responses": {"success": 50}, "operator": SQL, "notes": SQL,
                              "client_id": SQL}, role="field", expect=201)
            s.json("POST", f"/studies/{sid}/trials/{t['id']}:exclude", {"reason": SQL}, role="field", expect=200)
            s.json("PATCH", f"/studies/{sid}", {"notes": SQL + " 2"}, expect=200)
            csv_text = f'std,success,operator,notes,client_id\n4,55,"{SQL}","{SQL}","{SQL} csv"\n'
            s.json("POST", f"/studies/{sid}/import", raw=csv_text, content_type="text/csv", role="field", expect=201)
            # Read back: every string exactly as sent.
            _, _, got = s.json("GET", f"/studies/{sid}", role="read", expect=200)
            self.assertEqual(got["name"], SQL)
            self.assertEqual(got["notes"], SQL + " 2")
            _, _, tokens = s.json("GET", "/tokens", expect=200)
            self.assertIn(SQL, [x["name"] for x in tokens["tokens"]])
            _, _, trials = s.json("GET", f"/studies/{sid}/trials", role="read", expect=200)
            by_client = {x.get("client_id"): x for x in trials["trials"]}
            self.assertEqual(by_client[SQL]["operator"], SQL)
            self.assertEqual(by_client[SQL]["notes"], SQL)
            self.assertEqual(by_client[SQL + " csv"]["notes"], SQL)
            # The database: the same tables, the trials all there (2 + the 3 of the fixture), the token usable.
            digest = db_digest(s.db)
            self.assertEqual(set(digest), tables)
            con = sqlite3.connect(s.db)
            try:
                kinds = dict(con.execute("SELECT kind, count(*) FROM trials GROUP BY kind").fetchall())
                names = [r[0] for r in con.execute("SELECT name FROM studies WHERE id = ?", (sid,))]
            finally:
                con.close()
            print(f"  SQL text stored verbatim: trials by kind {kinds}, study name {names[0]!r}")
            self.assertEqual(kinds.get("result"), 5)
            self.assertEqual(kinds.get("exclude"), 1)
            self.assertEqual(names, [SQL])
            status, _, _ = s.request("GET", "/studies", role=None, headers={"Authorization": "Bearer " + tok["token"]})
            self.assertEqual(status, 200)
        finally:
            s.stop()


def raw_exchange(port, data, timeout=30):
    """Sends `data` at once and reads until the server closes or a full response arrived."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as sock:
        sock.sendall(data)
        return read_reply(sock)


def slow_send(port, first, rest, pause, timeout):
    """Sends `first`, then `rest` a byte per `pause` seconds until the server answers; returns reply and time."""
    start = time.time()
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as sock:
        sock.sendall(first)
        for i in range(len(rest)):
            # Stop sending once the server has answered (or closed).
            sock.settimeout(pause if pause > 0 else timeout)
            try:
                peek = sock.recv(65536, socket.MSG_PEEK)
                if peek or peek == b"":
                    break
            except socket.timeout:
                pass
            try:
                sock.sendall(rest[i:i + 1])
            except (BrokenPipeError, ConnectionResetError):
                break
        sock.settimeout(timeout)
        reply = read_reply(sock)
    return {"reply": reply, "elapsed": time.time() - start}


if __name__ == "__main__":
    run_unittests(globals())
