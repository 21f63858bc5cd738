"""Starts and stops the real `fieldtune serve` binary for API tests, and a tiny HTTP client (stdlib only)."""
import argparse
import http.client
import json
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest

from openapi_contract import ContractError, contract

STARTUP_TIMEOUT_S = 20
SHUTDOWN_TIMEOUT_S = 20

TOKENS = {
    "admin": "admin-secret-0123456789abcdef",
    "field": "field-secret-0123456789abcdef",
    "read": "read-secret-0123456789abcdef",
}


class Server:
    """One `fieldtune serve` process on a free port with the given database (a temp folder by default)."""

    def __init__(self, binary, db=None, extra_args=()):
        self.binary = binary
        self.tmp = tempfile.mkdtemp(prefix="fieldtune_api_")
        self.db = db or os.path.join(self.tmp, "data", "fieldtune.db")
        self.tokens_file = os.path.join(self.tmp, "tokens.txt")
        with open(self.tokens_file, "w") as f:
            f.write("# role name secret\n")
            for role, secret in TOKENS.items():
                f.write(f"{role} {role}-user {secret}\n")
        self.extra_args = list(extra_args)
        self.proc = None
        self.port = None
        self.stdout_lines = []
        self.check_contract = True  # every exchange of request() against schema/openapi.yaml

    def start(self):
        args = [self.binary, "serve", "--db", self.db, "--port", "0", "--tokens", self.tokens_file,
                "--threads", "16"] + self.extra_args
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.time() + STARTUP_TIMEOUT_S
        while time.time() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                raise RuntimeError("server exited: " + self.proc.stderr.read())
            self.stdout_lines.append(line)
            m = re.search(r"http://[0-9.]+:(\d+)/", line)
            if m:
                self.port = int(m.group(1))
                return self
        raise RuntimeError("server did not print its URL")

    def stop(self):
        """SIGTERM and wait: a graceful shutdown must end with exit code 0."""
        if self.proc is None:
            return 0
        self.proc.send_signal(signal.SIGTERM)
        try:
            code = self.proc.wait(timeout=SHUTDOWN_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            code = self.proc.wait()
        self.proc.stdout.close()
        self.proc.stderr.close()
        self.proc = None
        return code

    def request(self, method, path, body=None, role="admin", headers=None, content_type="application/json",
                raw=None):
        """Returns (status, headers dict (lower-case keys), body bytes). body: JSON-able; raw: bytes/str as is.
        Every exchange is checked against schema/openapi.yaml (openapi_contract.py): a breach raises ContractError."""
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=30)
        h = dict(headers or {})
        if role and role in TOKENS:
            h["Authorization"] = "Bearer " + TOKENS[role]
        data = None
        if raw is not None:
            data = raw.encode() if isinstance(raw, str) else raw
        elif body is not None:
            data = json.dumps(body).encode()
        if data is not None and content_type:
            h["Content-Type"] = content_type
        conn.request(method, "/api/v1" + path, body=data, headers=h)
        resp = conn.getresponse()
        out = resp.read()
        result = (resp.status, {k.lower(): v for k, v in resp.getheaders()}, out)
        conn.close()
        if self.check_contract:
            try:
                contract().check(method, "/api/v1" + path, result[0], result[1], out,
                                 request_content_type=h.get("Content-Type") if data is not None else None,
                                 request_body=data)
            except ContractError as e:
                survey = os.environ.get("FIELDTUNE_CONTRACT_SURVEY")  # a file: list every breach, fail none
                if not survey:
                    raise
                with open(survey, "a") as f:
                    f.write(str(e) + "\n")
        return result

    def json(self, method, path, body=None, role="admin", expect=None, **kw):
        status, headers, out = self.request(method, path, body, role, **kw)
        if expect is not None and status != expect:
            raise AssertionError(f"{method} {path}: expected {expect}, got {status}: {out[:500]!r}")
        return status, headers, (json.loads(out) if out else None)


def assert_problem(test, method, path, reply, status, slug, pointer=None):
    """Checks that `reply` (Server.request's (status, headers, body)) is the RFC 9457 problem `slug` with `status` (and
    `pointer` when given), with a title and a detail; prints it and returns it as a dict."""
    got, headers, out = reply
    problem = json.loads(out)
    print(f"  {method} {path} -> {got} {problem.get('type')} {problem.get('pointer', '')}: {problem.get('detail', '')[:90]}")
    test.assertEqual(got, status, problem)
    test.assertEqual(headers["content-type"], "application/problem+json")
    test.assertEqual(problem["type"], "urn:fieldtune:problem:" + slug)
    test.assertEqual(problem["status"], status)
    test.assertTrue(problem["title"])
    test.assertTrue(problem["detail"])
    if pointer is not None:
        test.assertEqual(problem.get("pointer"), pointer)
    return problem


def metric(server, name):
    """The value of the unlabelled Prometheus sample `name` in the server's /metrics."""
    _, _, out = server.request("GET", "/metrics", role="read")
    for line in out.decode().splitlines():
        if line.startswith(name + " "):
            return float(line.split()[1])
    raise AssertionError(f"metric {name} missing")


def read_reply(sock):
    """Reads from a raw socket until the server closes it or a whole response (by its Content-Length) arrived."""
    out = b""
    while True:
        try:
            chunk = sock.recv(65536)
        except (ConnectionResetError, socket.timeout):
            break
        if not chunk:
            break
        out += chunk
        head, sep, body = out.partition(b"\r\n\r\n")
        m = re.search(rb"(?i)content-length: *(\d+)", head)
        if sep and m and len(body) >= int(m.group(1)):
            break
    return out


def next_sse_event(resp):
    """The data (JSON) of the next server-sent event on an http.client response."""
    data = None
    while True:
        line = resp.fp.readline().decode()
        if line.startswith("data: "):
            data = json.loads(line[6:])
        if line in ("\n", "\r\n") and data is not None:
            return data


def run_unittests(module_globals, required=(), **options):
    """The `main()` of every test script: parses --binary, the `required` options (strings) and the optional ones
    (name -> (type, default)) into module_globals["ARGS"], and passes the rest of the command line to unittest."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--binary", required=True)
    for name in required:
        parser.add_argument("--" + name, required=True)
    for name, (kind, default) in options.items():
        parser.add_argument("--" + name, type=kind, default=default)
    module_globals["ARGS"], rest = parser.parse_known_args()
    DemoServerCase.ARGS = ServerCase.ARGS = module_globals["ARGS"]
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


class ServerCase(unittest.TestCase):
    """One server on a fresh, empty database per test class, from the script's --binary (run_unittests); the class
    fails if the server does not exit 0 on SIGTERM. A subclass's setUpClass calls super().setUpClass() first."""
    ARGS = None

    @classmethod
    def setUpClass(cls):
        cls.server = Server(ServerCase.ARGS.binary).start()

    @classmethod
    def tearDownClass(cls):
        if cls.server.stop() != 0:
            raise AssertionError("fieldtune serve did not exit 0 on SIGTERM")


class DemoServerCase(unittest.TestCase):
    """One seed-study server (start_demo) per test class, from the script's --binary and --data (run_unittests)."""
    ARGS = None

    @classmethod
    def setUpClass(cls):
        cls.server, cls.sid = start_demo(DemoServerCase.ARGS.binary, DemoServerCase.ARGS.data)

    @classmethod
    def tearDownClass(cls):
        code = cls.server.stop()
        assert code == 0, code


def start_demo(binary, data_dir):
    """A server on a fresh database with the seed study loaded (serve --demo tests/data/tea_bbd_midpoint.csv, as
    `make run`): returns (server, study id). The caller stops the server."""
    server = Server(binary, extra_args=["--demo", os.path.join(data_dir, "tea_bbd_midpoint.csv")]).start()
    _, _, studies = server.json("GET", "/studies", role="read", expect=200)
    return server, studies["studies"][0]["id"]
