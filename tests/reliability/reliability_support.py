"""Shared by the reliability tests and the soak benchmark: the real server (tests/api/fieldtune_server.py) with its
output drained, SIGKILL, a keep-alive HTTP client per thread, and the test study with deterministic trial bodies."""
import http.client
import json
import os
import random
import shutil
import sys
import threading

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "api"))
from fieldtune_server import Server, TOKENS, run_unittests  # noqa: E402,F401 (run_unittests: for the tests)

FACTORS = [{"key": "omega", "unit": "rad/s", "low": 2.62, "high": 3.39},
           {"key": "theta", "unit": "deg", "low": 140, "high": 170},
           {"key": "lM", "unit": "mm", "low": 40, "high": 58}]
RESPONSE_KEY = "success"
STUDY = {"factors": FACTORS,
         "responses": [{"key": RESPONSE_KEY, "unit": "%", "goal": "maximize", "min_value": 0, "max_value": 100}],
         "design": {"type": "box_behnken", "centre_points": 3}}


def start(server):
    """Starts `server` and drains its stdout/stderr in the background (a full pipe would block the server)."""
    server.start()
    for stream in (server.proc.stdout, server.proc.stderr):
        threading.Thread(target=_drain, args=(stream,), daemon=True).start()
    return server


def _drain(stream):
    try:
        for _ in stream:
            pass
    except (OSError, ValueError):  # closed by Server.stop()
        pass


def remove_files(*servers):
    """Deletes each server's temporary folder (its tokens file, and its database when none was given)."""
    for server in servers:
        shutil.rmtree(server.tmp, ignore_errors=True)


def kill(server):
    """SIGKILL, no shutdown of any kind; returns the exit status (-9)."""
    server.proc.kill()
    code = server.proc.wait()
    server.proc.stdout.close()
    server.proc.stderr.close()
    server.proc = None
    return code


class Client:
    """One keep-alive connection (one per thread). request() raises OSError/HTTPException when the transport fails;
    the connection is then dropped and the next request opens a new one."""

    def __init__(self, port, role="admin", timeout=30):
        self.port, self.role, self.timeout = port, role, timeout
        self.conn = None
        self.connects = 0

    def request(self, method, path, body=None):
        if self.conn is None:
            self.conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=self.timeout)
            self.connects += 1
        headers = {"Authorization": "Bearer " + TOKENS[self.role]}
        data = None
        if body is not None:
            data = json.dumps(body).encode()
            headers["Content-Type"] = "application/json"
        try:
            self.conn.request(method, "/api/v1" + path, body=data, headers=headers)
            resp = self.conn.getresponse()
            out = resp.read()
        except Exception:
            self.close()
            raise
        if resp.getheader("Connection", "").lower() == "close":
            self.close()
        return resp.status, out

    def json(self, method, path, body=None):
        status, out = self.request(method, path, body)
        return status, (json.loads(out) if out else None)

    def close(self):
        if self.conn is not None:
            self.conn.close()
            self.conn = None


def once(port, method, path, body=None, role="admin"):
    """One request on its own connection: (status, body bytes)."""
    client = Client(port, role=role)
    try:
        return client.request(method, path, body)
    finally:
        client.close()


def once_json(port, method, path, body=None, role="admin"):
    status, out = once(port, method, path, body, role)
    return status, (json.loads(out) if out else None)


def create_study(port, name):
    status, study = once_json(port, "POST", "/studies", dict(STUDY, name=name))
    if status != 201:
        raise AssertionError(f"POST /studies: {status} {study}")
    return study["id"]


def trial_body(client_id):
    """The same body for the same client_id (seeded by it): settings inside the design cube and a noisy quadratic
    response, so a retry sends exactly what the first attempt sent."""
    rng = random.Random(client_id)
    coded = [rng.uniform(-1, 1) for _ in FACTORS]
    settings = {f["key"]: round(f["low"] + (c + 1) / 2 * (f["high"] - f["low"]), 4) for f, c in zip(FACTORS, coded)}
    a, b, c = coded
    y = 50 + 6 * a - 3 * b - 6 * c + 9 * a * b - 6 * a * c + 13 * b * c + 8 * a * a + 6 * b * b + 7 * c * c
    y = min(100.0, max(0.0, round(y + rng.gauss(0, 5), 3)))
    return {"settings": settings, "responses": {RESPONSE_KEY: y}, "client_id": client_id}
