"""The plain path of the real `fieldtune serve` (server/http/plain_get.h: API GETs and HEADs answered past httplib's
parser and writer) against httplib itself as the reference: every request below is sent on a raw socket twice, as it
is and with one more header, `X-Via: httplib%21`, whose '%' keeps it on httplib's path (the server reads no such
header). Both answers must be the same bytes, status line, every header and body; /metrics must count the first of
each pair as plain and not the second. Also: two requests pipelined in one write are answered in order, the same
bytes as one at a time; a request the plain path leaves to httplib (Connection: close, a Range, an escaped query,
HTTP/1.0) still answers.

Usage: plain_get_test.py --binary PATH/fieldtune --data DIR
"""
import json
import os
import re
import socket
import unittest

from fieldtune_server import Server, TOKENS, metric, run_unittests

ARGS = None
ORIGIN = "https://example.org"
FORCE = "X-Via: httplib%21"  # a '%' in a field value: the plain path leaves the request to httplib


def read_response(sock, head_only=False):
    """One response from `sock`: (head bytes, body bytes), by its Content-Length (none for HEAD and 304)."""
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = sock.recv(65536)
        if not chunk:
            raise AssertionError("connection closed before the response head: %r" % data)
        data += chunk
    head, rest = data.split(b"\r\n\r\n", 1)
    status = int(head.split(b" ", 2)[1])
    m = re.search(rb"\r\nContent-Length: (\d+)", head)
    length = 0 if head_only or status == 304 or not m else int(m.group(1))
    while len(rest) < length:
        chunk = sock.recv(65536)
        if not chunk:
            raise AssertionError("connection closed in the body")
        rest += chunk
    return head + b"\r\n\r\n", rest[:length], rest[length:]


def request_bytes(method, target, headers):
    lines = [f"{method} {target} HTTP/1.1", "Host: 127.0.0.1"] + headers
    return ("\r\n".join(lines) + "\r\n\r\n").encode()


class PlainGetTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        demo = os.path.join(ARGS.data, "tea_bbd_midpoint.csv")
        cls.server = Server(ARGS.binary, extra_args=["--demo", demo, "--cors-origin", ORIGIN]).start()
        cls.server.check_contract = False  # raw sockets below; the contract tests cover these answers

    @classmethod
    def tearDownClass(cls):
        if cls.server.stop() != 0:
            raise AssertionError("the server did not exit 0 on SIGTERM")

    def exchange(self, raw, head_only=False):
        with socket.create_connection(("127.0.0.1", self.server.port), timeout=10) as s:
            s.sendall(raw)
            head, body, _ = read_response(s, head_only)
            return head, body

    def plain_count(self):
        # /metrics itself is left to httplib (it may be compressed), so reading it counts nothing here.
        return int(metric(self.server, "fieldtune_http_plain_requests_total"))

    def etag(self, target, headers):
        head, _ = self.exchange(request_bytes("GET", target, headers))
        return re.search(rb"\r\nETag: ([^\r]+)", head).group(1).decode()

    def cases(self):
        admin, read = "Authorization: Bearer " + TOKENS["admin"], "Authorization: Bearer " + TOKENS["read"]
        model = "/api/v1/studies/1/model?response=success"
        gzip = "Accept-Encoding: gzip, deflate, br"
        return [
            ("GET", "/api/v1/health", []),
            ("HEAD", "/api/v1/health", []),
            ("GET", "/api/v1/health?", []),
            ("GET", "/api/v1/me", [read]),
            ("GET", "/api/v1/tokens", [admin]),
            ("GET", "/api/v1/studies", [read]),
            ("GET", "/api/v1/studies?limit=1&&limit=1", [read]),
            ("GET", "/api/v1/studies/1", [read, "Origin: " + ORIGIN]),
            ("GET", "/api/v1/studies/1", [read, "Origin: https://other.example"]),
            ("GET", model, [read]),
            ("GET", model, [read, gzip]),
            ("HEAD", model, [read]),
            ("GET", model + "&include=diagnostics", [read]),
            ("GET", model + "&family=quasibinomial", [read, gzip]),
            ("GET", model, [read, "If-None-Match: " + self.etag(model, [read])]),
            ("GET", model, [read, gzip, "If-None-Match: " + self.etag(model, [read, gzip])]),
            ("GET", "/api/v1/studies/1/model?include=everything", [read]),
            ("GET", "/api/v1/studies/1/optimum", [read, gzip]),
            ("GET", "/api/v1/studies/1/suggestions?count=2", [read]),
            ("GET", "/api/v1/studies/1/surface?x=omega&y=theta", [read]),
            ("GET", "/api/v1/studies/1/runs", [read]),
            ("GET", "/api/v1/studies/1/trials?limit=3", [read, "User-Agent: plain-get-test/1.0", "Accept: */*"]),
            ("GET", "/api/v1/studies/1/runs", [read, "Connection: keep-alive"]),
            ("GET", "/api/v1/studies/1/model", []),
            ("GET", "/api/v1/studies/99/model", [read]),
            ("GET", "/api/v1/nothing/here", [read]),
            ("GET", "/api/v1", []),
            ("GET", "/api/v1/studies/1/runs:claim", [admin]),
            ("HEAD", "/api/v1/studies/1/suggestions", [read]),
        ]

    def test_same_bytes_as_httplib(self):
        for method, target, headers in self.cases():
            with self.subTest(method=method, target=target, headers=headers):
                before = self.plain_count()
                plain = self.exchange(request_bytes(method, target, headers), method == "HEAD")
                after_plain = self.plain_count()
                reference = self.exchange(request_bytes(method, target, headers + [FORCE]), method == "HEAD")
                after_reference = self.plain_count()
                self.assertEqual(after_plain - before, 1, "not answered on the plain path")
                self.assertEqual(after_reference - after_plain, 0, "the forced request took the plain path")
                self.assertEqual(plain[0].decode(), reference[0].decode())
                self.assertEqual(plain[1], reference[1])

    def test_pipelined_in_order(self):
        read = "Authorization: Bearer " + TOKENS["read"]
        first = request_bytes("GET", "/api/v1/studies/1/model?response=success", [read])
        second = request_bytes("GET", "/api/v1/health", [])
        alone = [self.exchange(first), self.exchange(second)]
        with socket.create_connection(("127.0.0.1", self.server.port), timeout=10) as s:
            s.sendall(first + second)
            head1, body1, rest = read_response(s)
            if rest:  # the second answer may have come in the same read
                s2 = _Prefixed(s, rest)
                head2, body2, _ = read_response(s2)
            else:
                head2, body2, _ = read_response(s)
        self.assertEqual((head1, body1), alone[0])
        self.assertEqual((head2, body2), alone[1])
        self.assertEqual(json.loads(body2)["status"], "ok")

    def test_left_to_httplib_still_answers(self):
        read = "Authorization: Bearer " + TOKENS["read"]
        for extra, target in [(["Connection: close"], "/api/v1/health"), (["Range: bytes=0-9"], "/api/v1/health"),
                              ([], "/api/v1/studies/1/model?response=succ%65ss"), ([], "/api/v1/studies/1/events")]:
            with self.subTest(extra=extra, target=target):
                before = self.plain_count()
                with socket.create_connection(("127.0.0.1", self.server.port), timeout=10) as s:
                    s.sendall(request_bytes("GET", target, [read] + extra))
                    data = s.recv(65536)
                self.assertTrue(data.startswith(b"HTTP/1.1 200 ") or data.startswith(b"HTTP/1.1 206 "), data[:200])
                self.assertEqual(self.plain_count() - before, 0)
        head, body = self.exchange(b"GET /api/v1/health HTTP/1.0\r\n\r\n")
        self.assertTrue(head.startswith(b"HTTP/1.1 200 OK"), head)
        self.assertEqual(json.loads(body)["status"], "ok")


class _Prefixed:
    """A socket whose first bytes were already read (pipelined answers)."""

    def __init__(self, sock, prefix):
        self.sock, self.prefix = sock, prefix

    def recv(self, n):
        if self.prefix:
            data, self.prefix = self.prefix, b""
            return data
        return self.sock.recv(n)


if __name__ == "__main__":
    run_unittests(globals(), ["data"])
