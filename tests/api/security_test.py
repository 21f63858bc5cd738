"""Security of the real `fieldtune serve`: the role matrix of every route (from `serve --print-route-roles`, so a new
route is covered), tokens never logged nor returned after creation, security headers on the API and the dashboard,
CORS off unless configured (--cors-origin / FIELDTUNE_CORS_ORIGIN), and the limit on failed authentications (429 with
Retry-After after --auth-failure-limit failures from one address within --auth-failure-window seconds).

Usage: security_test.py --binary PATH/fieldtune
"""
import http.client
import json
import os
import signal
import sqlite3
import subprocess
import threading
import time
import unittest

from fieldtune_server import Server, TOKENS, run_unittests

ARGS = None

RANK = {"anonymous": 0, "read": 1, "field": 2, "admin": 3}
MISSING_ID = "none"  # not an id: an allowed role reaches the handler, which answers 404 before reading a body
ORIGIN = "https://example.org"
OTHER_ORIGIN = "https://evil.example"
DEFAULT_FAILURE_LIMIT = 20  # AuthRateLimit::Options defaults: 20 failures per 60 s
DEFAULT_FAILURE_WINDOW_S = 60
TEST_FAILURE_LIMIT = 5
TEST_FAILURE_WINDOW_S = 5  # long enough for the checks inside one window on a loaded machine under a sanitizer

SECRETS = set(TOKENS.values())  # every secret this test used: none may appear in any server output
SHOWN_ONCE = {}                 # server label -> the first-start admin secret it may print once
OUTPUTS = []                    # (label, stdout + stderr) of every server this test ran


class CapturedServer(Server):
    """A Server whose stdout and stderr are drained all along and kept (for the log checks)."""

    def __init__(self, label, extra_args=(), env=None, tokens_file=True):
        super().__init__(ARGS.binary, extra_args=extra_args)
        self.label, self.env, self.lines = label, env, []
        if not tokens_file:
            os.remove(self.tokens_file)

    def start(self):
        saved = dict(os.environ)
        os.environ.update(self.env or {})
        try:
            super().start()
        finally:
            os.environ.clear()
            os.environ.update(saved)
        self.lines = list(self.stdout_lines)
        self.drains = [threading.Thread(target=self.drain, args=(f,), daemon=True)
                       for f in (self.proc.stdout, self.proc.stderr)]
        for t in self.drains:
            t.start()
        return self

    def drain(self, f):
        for line in f:
            self.lines.append(line)

    def stop(self):
        if self.proc is None:
            return 0
        self.proc.send_signal(signal.SIGTERM)
        code = self.proc.wait(timeout=20)
        for t in self.drains:
            t.join(timeout=5)
        self.proc.stdout.close()
        self.proc.stderr.close()
        self.proc = None
        OUTPUTS.append((self.label, "".join(self.lines)))
        return code

    def call(self, method, path, secret=None, body=None, headers=None, raw=None):
        """Like request() but with any bearer secret (or none)."""
        h = dict(headers or {})
        if secret is not None:
            h["Authorization"] = "Bearer " + secret
            SECRETS.add(secret)
        return self.request(method, path, body=body, role=None, headers=h, raw=raw)


def route_table(binary):
    """[(method, pattern, role)] from `serve --print-route-roles`: pattern after /api/v1, the least role allowed."""
    out = subprocess.run([binary, "serve", "--print-route-roles"], capture_output=True, text=True, check=True)
    routes = []
    for line in out.stdout.splitlines():
        if line.strip():
            method, path, role = line.split()
            routes.append((method, path[len("/api/v1"):], role))
    return routes


def create_tokens(server):
    """A token per role, created through POST /tokens by the tokens-file admin: {role: secret}."""
    out = {}
    for role in ("read", "field", "admin"):
        _, _, t = server.json("POST", "/tokens", {"name": f"matrix-{role}", "role": role}, expect=201)
        out[role] = t["token"]
        SECRETS.add(t["token"])
    return out


class RoleMatrixTest(unittest.TestCase):
    """Every route x {anonymous, read, field, admin}: 401 (with WWW-Authenticate: Bearer) without a token, 403 with a
    role below the route's, and the handler's own answer otherwise: 404 for a missing study or trial, 200 for a
    GET without a path parameter, 400 for a write without one (a body that is not an object)."""

    def expected(self, method, pattern, needed, role, open_reads):
        if open_reads and needed == "read":
            needed = "anonymous"
        if RANK[role] < RANK[needed]:
            return 401 if role == "anonymous" else 403
        if "{" in pattern:
            return 404
        return 200 if method == "GET" else 400

    def run_matrix(self, open_reads):
        server = CapturedServer(f"matrix open_reads={open_reads}", ["--open-reads"] if open_reads else []).start()
        try:
            secrets = create_tokens(server)
            secrets["anonymous"] = None
            routes = route_table(ARGS.binary)
            table = []
            for method, pattern, needed in routes:
                path = pattern.replace("{id}", str(MISSING_ID)).replace("{tid}", str(MISSING_ID))
                row = []
                for role in ("anonymous", "read", "field", "admin"):
                    want = self.expected(method, pattern, needed, role, open_reads)
                    raw = None if method == "GET" else "[]"
                    headers = {"Content-Type": "application/json"} if raw else {}
                    status, hdrs, body = server.call(method, path, secrets[role], raw=raw, headers=headers)
                    row.append(status)
                    label = f"{role} {method} {pattern} (needs {needed})"
                    self.assertEqual(status, want, f"{label}: {body[:200]!r}")
                    if status >= 400:
                        self.assertEqual(hdrs.get("content-type"), "application/problem+json", label)
                        detail = json.loads(body)["detail"]
                        self.assertNotIn("no endpoint", detail, label)  # matched the route
                    if status == 401:
                        self.assertIn("bearer", hdrs.get("www-authenticate", "").lower(), label)
                    if status == 403:
                        self.assertIn(f"needs {needed}", json.loads(body)["detail"], label)
                table.append(f"  {method:5} {pattern:40} {needed:9} " + " ".join(str(s) for s in row))
            print(f"  role matrix (open_reads={open_reads}): anonymous read field admin")
            print("\n".join(table))
            print(f"  == {len(routes)} routes x 4 roles = {len(routes) * 4} checks")
            self.assertGreaterEqual(len(routes), 20)
        finally:
            self.assertEqual(server.stop(), 0)

    def test_matrix(self):
        self.run_matrix(open_reads=False)

    def test_matrix_open_reads(self):
        self.run_matrix(open_reads=True)

    def test_unknown_and_malformed_tokens(self):
        server = CapturedServer("bad tokens").start()
        try:
            for value in ("Bearer wrong-secret-000000000000", "Bearer ", "Basic YWRtaW46YWRtaW4=", "bearer x",
                          "Bearer " + TOKENS["admin"] + "x", "Bearer " + TOKENS["admin"][:-1]):
                if len(value) > 20:
                    SECRETS.add(value.split(" ", 1)[1])
                status, hdrs, body = server.request("GET", "/studies", role=None, headers={"Authorization": value})
                print(f"  Authorization {value[:14]!r}...: {status}")
                self.assertEqual(status, 401, value)
                self.assertIn("bearer", hdrs["www-authenticate"].lower())
        finally:
            server.stop()


class TokenSecrecyTest(unittest.TestCase):
    """A token's secret is shown once (the POST /tokens answer, or the first-start line) and never again: not in
    GET /tokens, not in any other GET, not in the database (only its SHA-256), not in the server's output."""

    def test_secrets_not_returned_or_stored(self):
        server = CapturedServer("secrecy").start()
        try:
            secrets = create_tokens(server)
            _, _, tok = server.json("POST", "/tokens", {"name": "phone", "role": "field"}, expect=201)
            self.assertEqual(sorted(tok), ["created_at", "id", "name", "role", "token"])
            SECRETS.add(tok["token"])
            secrets["phone"] = tok["token"]
            for s in secrets.values():  # each works at once
                self.assertEqual(server.call("GET", "/studies", s)[0], 200)
            _, _, listed = server.json("GET", "/tokens", expect=200)
            print(f"  GET /tokens: {len(listed['tokens'])} tokens, keys {sorted(listed['tokens'][0])}")
            for t in listed["tokens"]:
                self.assertEqual(sorted(t), ["created_at", "id", "name", "role"])
            everything = ""
            for path in ("/tokens", "/studies", "/metrics", "/health", "/openapi.yaml"):
                status, hdrs, body = server.request("GET", path, role="admin")
                everything += json.dumps(hdrs) + body.decode(errors="replace")
            for s in list(secrets.values()) + list(TOKENS.values()):
                self.assertNotIn(s, everything)
            # The database keeps 32-byte hashes, never a secret.
            con = sqlite3.connect(server.db)
            try:
                tables = [t for (t,) in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")]
                con.text_factory = bytes
                hashes = [h for (h,) in con.execute("SELECT hash FROM tokens")]
                dump = "\n".join(repr(row) for t in tables for row in con.execute(f'SELECT * FROM "{t}"')).encode()
            finally:
                con.close()
            print(f"  tokens table: {len(hashes)} rows, hash lengths {sorted({len(h) for h in hashes})}")
            self.assertEqual({len(h) for h in hashes}, {32})
            for s in list(secrets.values()) + list(TOKENS.values()):
                self.assertNotIn(s.encode(), dump)
        finally:
            server.stop()

    def test_first_start_token_printed_once(self):
        server = CapturedServer("first start", tokens_file=False).start()
        try:
            line = next(l for l in server.lines if "admin token" in l)
            secret = line.split()[-1]
            SHOWN_ONCE[server.label] = secret
            use = {"Authorization": "Bearer " + secret}
            self.assertEqual(server.request("GET", "/tokens", role=None, headers=use)[0], 200)
            for _ in range(3):
                server.request("GET", "/studies", role=None, headers=use)
                server.call("GET", "/studies", secret + "x")  # a wrong one
        finally:
            server.stop()
        out = OUTPUTS[-1][1]
        print(f"  first-start secret appears {out.count(secret)} time(s) in the output")
        self.assertEqual(out.count(secret), 1)
        self.assertIn("shown once", line)


class HeadersTest(unittest.TestCase):
    """nosniff, a CSP with frame-ancestors 'none', no referrer and no framing on API answers (success and problems)
    and on the dashboard's files (and its 404); each header once."""

    def check(self, label, headers):
        names = [k.lower() for k, _ in headers]
        h = {k.lower(): v for k, v in headers}
        print(f"  {label}: CSP {h.get('content-security-policy')!r}")
        self.assertEqual(h.get("x-content-type-options"), "nosniff", label)
        self.assertIn("frame-ancestors 'none'", h.get("content-security-policy", ""), label)
        self.assertEqual(h.get("referrer-policy"), "no-referrer", label)
        self.assertEqual(h.get("x-frame-options"), "DENY", label)
        for name in ("content-security-policy", "x-content-type-options", "referrer-policy", "x-frame-options"):
            self.assertEqual(names.count(name), 1, f"{label}: {name} repeated")
        self.assertNotIn("access-control-allow-origin", h, label)  # CORS off by default
        return h

    def get(self, port, path, headers=None):
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
        conn.request("GET", path, headers=headers or {})
        resp = conn.getresponse()
        resp.read()
        conn.close()
        return resp.status, resp.getheaders()

    def test_headers(self):
        server = CapturedServer("headers")
        web = os.path.join(server.tmp, "web")
        os.makedirs(os.path.join(web, "js"))
        with open(os.path.join(web, "index.html"), "w") as f:
            f.write("<!doctype html><title>fieldtune</title>")
        with open(os.path.join(web, "js", "app.js"), "w") as f:
            f.write("console.log(1);")
        server.extra_args = ["--web", web]
        server.start()
        try:
            auth = {"Authorization": "Bearer " + TOKENS["read"], "Origin": ORIGIN}
            cases = [("/", {}, 200), ("/js/app.js", {}, 200), ("/missing.html", {}, 404),
                     ("/api/v1/health", {"Origin": ORIGIN}, 200), ("/api/v1/studies", auth, 200),
                     ("/api/v1/studies", {"Origin": ORIGIN}, 401), ("/api/v1/nothing", auth, 404),
                     ("/api/v1/openapi.yaml", {}, 200)]
            for path, headers, want in cases:
                status, hdrs = self.get(server.port, path, headers)
                self.assertEqual(status, want, path)
                h = self.check(f"GET {path} {status}", hdrs)
                if path.startswith("/api/"):
                    self.assertIn("default-src 'none'", h["content-security-policy"])
                else:
                    self.assertIn("default-src 'self'", h["content-security-policy"])
        finally:
            server.stop()


class CorsTest(unittest.TestCase):
    """CORS: off by default (no Access-Control-Allow-Origin, preflight refused); with --cors-origin or
    FIELDTUNE_CORS_ORIGIN, the preflight of that origin is answered and its requests carry the header, no other's."""

    def preflight(self, server, origin):
        return server.request("OPTIONS", "/studies", role=None,
                              headers={"Origin": origin, "Access-Control-Request-Method": "POST",
                                       "Access-Control-Request-Headers": "authorization, content-type"})

    def test_off_by_default(self):
        server = CapturedServer("cors off").start()
        try:
            status, h, _ = self.preflight(server, ORIGIN)
            print(f"  default: preflight from {ORIGIN} -> {status}, ACAO {h.get('access-control-allow-origin')}")
            self.assertEqual(status, 405)
            self.assertNotIn("access-control-allow-origin", h)
            status, h, _ = server.request("GET", "/studies", role="read", headers={"Origin": ORIGIN})
            self.assertEqual(status, 200)
            self.assertNotIn("access-control-allow-origin", h)
        finally:
            server.stop()

    def check_configured(self, server):
        status, h, body = self.preflight(server, ORIGIN)
        print(f"  configured: preflight from {ORIGIN} -> {status}, ACAO {h.get('access-control-allow-origin')}, "
              f"methods {h.get('access-control-allow-methods')!r}, headers {h.get('access-control-allow-headers')!r}")
        self.assertEqual(status, 204)
        self.assertEqual(h["access-control-allow-origin"], ORIGIN)
        self.assertIn("POST", h["access-control-allow-methods"])
        self.assertIn("authorization", h["access-control-allow-headers"].lower())
        self.assertIn("content-type", h["access-control-allow-headers"].lower())
        self.assertEqual(body, b"")
        status, h, _ = self.preflight(server, OTHER_ORIGIN)
        print(f"  configured: preflight from {OTHER_ORIGIN} -> {status}, ACAO {h.get('access-control-allow-origin')}")
        self.assertEqual(status, 405)
        self.assertNotIn("access-control-allow-origin", h)
        status, h, _ = server.request("GET", "/studies", role="read", headers={"Origin": ORIGIN})
        self.assertEqual((status, h.get("access-control-allow-origin")), (200, ORIGIN))
        self.assertIn("origin", h.get("vary", "").lower())
        self.assertIn("etag", h.get("access-control-expose-headers", "").lower())
        status, h, _ = server.request("GET", "/studies", role="read", headers={"Origin": OTHER_ORIGIN})
        self.assertEqual(status, 200)
        self.assertNotIn("access-control-allow-origin", h)
        status, h, _ = server.request("GET", "/studies", role="read")
        self.assertNotIn("access-control-allow-origin", h)

    def test_flag(self):
        server = CapturedServer("cors flag", ["--cors-origin", ORIGIN]).start()
        try:
            self.check_configured(server)
        finally:
            server.stop()

    def test_env(self):
        server = CapturedServer("cors env", env={"FIELDTUNE_CORS_ORIGIN": ORIGIN}).start()
        try:
            self.check_configured(server)
        finally:
            server.stop()

    def test_bad_origin_refused_at_start(self):
        out = subprocess.run([ARGS.binary, "serve", "--cors-origin", "example.org", "--port", "0"],
                             capture_output=True, text=True, timeout=20)
        print(f"  --cors-origin example.org: exit {out.returncode}: {out.stderr.strip()}")
        self.assertEqual(out.returncode, 2)
        self.assertIn("--cors-origin", out.stderr)


class AuthRateLimitTest(unittest.TestCase):
    """Failed bearer tokens from one address: 401 up to the limit, then 429 with Retry-After until the window ends;
    valid tokens and anonymous public routes are never limited; another address has its own count."""

    def bad(self, server, i, source="127.0.0.1"):
        return call_from(server.port, source, "GET", "/api/v1/studies", f"wrong-secret-{i:06d}-abcdef")

    def test_limit_and_window(self):
        server = CapturedServer("rate limit", ["--auth-failure-limit", str(TEST_FAILURE_LIMIT),
                                               "--auth-failure-window", str(TEST_FAILURE_WINDOW_S)]).start()
        try:
            statuses = [self.bad(server, i)[0] for i in range(TEST_FAILURE_LIMIT)]
            self.assertEqual(statuses, [401] * TEST_FAILURE_LIMIT)
            status, h, body = self.bad(server, 99)
            problem = json.loads(body)
            print(f"  after {TEST_FAILURE_LIMIT} failures: {status} Retry-After {h.get('retry-after')}: "
                  f"{problem['detail']}")
            self.assertEqual(status, 429)
            self.assertEqual(h["content-type"], "application/problem+json")
            self.assertEqual(problem["type"], "urn:fieldtune:problem:too-many-requests")
            retry = int(h["retry-after"])
            self.assertGreaterEqual(retry, 1)
            self.assertLessEqual(retry, TEST_FAILURE_WINDOW_S)
            self.assertEqual(self.bad(server, 101)[0], 429)
            # Successful requests are not limited while the address is blocked, nor public ones; another address is
            # counted apart.
            for _ in range(30):
                self.assertEqual(server.request("GET", "/studies", role="read")[0], 200)
            self.assertEqual(server.request("GET", "/health", role=None)[0], 200)
            self.assertEqual(self.bad(server, 100, source="127.0.0.2")[0], 401)
            # After Retry-After the address starts a new window.
            time.sleep(retry + 0.2)
            status = self.bad(server, 102)[0]
            print(f"  after waiting {retry} s: {status}")
            self.assertEqual(status, 401)
            _, _, metrics = server.request("GET", "/metrics", role="read")
            self.assertRegex(metrics.decode(), r'status="429"\} [1-9]')
        finally:
            server.stop()

    def test_successes_do_not_count(self):
        server = CapturedServer("rate limit successes", ["--auth-failure-limit", str(TEST_FAILURE_LIMIT)]).start()
        try:
            got = []
            for i in range(TEST_FAILURE_LIMIT):  # failures interleaved with many successes: still under the limit
                for _ in range(10):
                    self.assertEqual(server.request("GET", "/studies", role="field")[0], 200)
                got.append(self.bad(server, i)[0])
            print(f"  {TEST_FAILURE_LIMIT} failures among {10 * TEST_FAILURE_LIMIT} successes: {got}")
            self.assertEqual(got, [401] * TEST_FAILURE_LIMIT)
            self.assertEqual(self.bad(server, 99)[0], 429)
        finally:
            server.stop()

    def test_default_limit(self):
        server = CapturedServer("rate limit default").start()
        try:
            got = [self.bad(server, i)[0] for i in range(DEFAULT_FAILURE_LIMIT + 1)]
            status, h, _ = self.bad(server, 999)
            print(f"  default: {got.count(401)} x 401 then {got[DEFAULT_FAILURE_LIMIT:]} + {status}, "
                  f"Retry-After {h.get('retry-after')}")
            self.assertEqual(got[:DEFAULT_FAILURE_LIMIT], [401] * DEFAULT_FAILURE_LIMIT)
            self.assertEqual(got[DEFAULT_FAILURE_LIMIT], 429)
            self.assertLessEqual(int(h["retry-after"]), DEFAULT_FAILURE_WINDOW_S)
            self.assertGreater(int(h["retry-after"]), DEFAULT_FAILURE_WINDOW_S - 10)
        finally:
            server.stop()


class ZzLogsTest(unittest.TestCase):
    """Runs last (classes run in name order): no secret used by this test appears in any server's stdout or
    stderr, except the first-start admin token on its one line."""

    def test_no_secret_in_any_output(self):
        self.assertGreater(len(OUTPUTS), 0, "no server output collected (run the whole file)")
        total = sum(len(o) for _, o in OUTPUTS)
        print(f"  {len(OUTPUTS)} server runs, {total} bytes of output, {len(SECRETS)} secrets checked")
        for label, out in OUTPUTS:
            for s in SECRETS:
                self.assertNotIn(s, out, f"a secret in the output of '{label}'")
            if label in SHOWN_ONCE:
                self.assertEqual(out.count(SHOWN_ONCE[label]), 1, label)


def call_from(port, source, method, path, secret):
    """One request from the local address `source` (any 127.x.y.z is this host) with a bearer secret."""
    SECRETS.add(secret)
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10, source_address=(source, 0))
    conn.request(method, path, headers={"Authorization": "Bearer " + secret})
    resp = conn.getresponse()
    body = resp.read()
    conn.close()
    return resp.status, {k.lower(): v for k, v in resp.getheaders()}, body


if __name__ == "__main__":
    run_unittests(globals())
