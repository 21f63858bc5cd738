"""Connections cannot starve the service (issue 17), against the real `fieldtune serve` with 16 workers:

- from one address (127.0.0.1), 512 idle connections and 64 connections trickling a header byte every 2 s, while a
  separate client on 127.0.0.2 times /health and GET /model 200 times each on fresh connections: p99 < 50 ms, every
  trickling connection is cut with a 408 by the header deadline (--header-timeout), the idle ones stay open;
- 200 keep-alive clients on 127.0.0.1 sending a request a second each (below --max-connections-per-address), an SSE
  stream open meanwhile: none refused or dropped, the separate client's p99 < 50 ms, the stream gets its event;
- the limits: the oldest idle connection of an address is closed to make room for a new one, a full address with
  nothing idle is refused with a 503 problem, and so is a full server; the body's minimum rate (--min-body-rate) cuts
  a slow body and not a fast one; /metrics counts all of it;
- bad values of the new flags (and their FIELDTUNE_* variables) are refused at start with the flag's name (exit 2).

The thresholds are the issue's: P99_BUDGET_MS. Only loopback addresses are used (127.0.0.0/8 all reach the server).
Usage: connections_test.py --binary PATH/fieldtune
"""
import http.client
import json
import math
import multiprocessing
import os
import re
import resource
import selectors
import socket
import subprocess
import threading
import time
import unittest

from reliability_support import (STUDY, TOKENS, Client, Server, create_study, remove_files, run_unittests, start,
                                 trial_body)
from fieldtune_server import next_sse_event, read_reply  # noqa: E402 (tests/api, on the path reliability_support sets)

ARGS = None

P99_BUDGET_MS = 50.0     # issue 17: p99 of /health and GET /model under the load
SAMPLES = 200            # timed requests per endpoint
IDLE = 512               # idle connections from one address
TRICKLERS = 64           # connections sending a header byte every TRICKLE_PAUSE_S
TRICKLE_PAUSE_S = 2.0
HEADER_TIMEOUT_S = 5     # --header-timeout of the first test (between two trickled bytes: the cut is the server's)
MEASURE_SPAN_S = 3.0     # the first test's measurement lasts this long (under HEADER_TIMEOUT_S)
CUT_SLACK_S = 1.5        # scheduling slack on this shared 2-core machine when timing a cut
KEEP_ALIVE_CLIENTS = 200
KEEP_ALIVE_SECONDS = 6   # each keep-alive client sends one request a second for this long
TRICKLE_HEAD = b"GET /api/v1/health HTTP/1.1\r\nHost: fieldtune\r\nUser-Agent: trickle\r\n\r\n"
SEPARATE = "127.0.0.2"   # the measuring client's address


def raise_fd_limit():
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    want = 4096 if hard == resource.RLIM_INFINITY else min(hard, 4096)
    if soft < want:
        resource.setrlimit(resource.RLIMIT_NOFILE, (want, hard))


def connect(port, source="127.0.0.1", timeout=10):
    return socket.create_connection(("127.0.0.1", port), timeout=timeout, source_address=(source, 0))


def timed_get(port, path, source=SEPARATE, role="read"):
    """One GET on a fresh connection from `source`: (milliseconds from connect to the last byte, status)."""
    t0 = time.perf_counter()
    with connect(port, source) as sock:
        sock.sendall(f"GET /api/v1{path} HTTP/1.1\r\nHost: fieldtune\r\nAuthorization: Bearer {TOKENS[role]}\r\n"
                     "Connection: close\r\n\r\n".encode())
        reply = read_reply(sock)
    ms = (time.perf_counter() - t0) * 1000
    m = re.match(rb"HTTP/1\.1 (\d{3})", reply)
    return ms, int(m.group(1)) if m else 0


def p99(values):
    """Nearest-rank 99th percentile."""
    ordered = sorted(values)
    return ordered[math.ceil(0.99 * len(ordered)) - 1]


def measure(test, port, model_path, label, span_s=0.0):
    """SAMPLES timed requests of /health and of GET /model, alternating, spread over at least `span_s`; asserts
    every 200 and each p99 in budget."""
    health, model = [], []
    t0 = time.monotonic()
    for i in range(SAMPLES):
        time.sleep(max(0.0, t0 + span_s * i / SAMPLES - time.monotonic()))
        for path, out in (("/health", health), (model_path, model)):
            ms, status = timed_get(port, path)
            test.assertEqual(status, 200, path)
            out.append(ms)
    for name, values in (("/health", health), ("GET /model", model)):
        print(f"  {label}: {name} x{len(values)} from {SEPARATE}: p50 {sorted(values)[len(values) // 2]:.1f} ms, "
              f"p99 {p99(values):.1f} ms, max {max(values):.1f} ms (budget p99 < {P99_BUDGET_MS:.0f} ms)")
        test.assertLess(p99(values), P99_BUDGET_MS, name)


def metrics(port):
    _, text = timed_get_body(port, "/metrics", role="admin")
    values = {}
    for line in text.decode().splitlines():
        if line.startswith("fieldtune_connections"):
            name, value = line.rsplit(" ", 1)
            values[name] = float(value)
    return values


def timed_get_body(port, path, role="read", source=SEPARATE):
    with connect(port, source) as sock:
        sock.sendall(f"GET /api/v1{path} HTTP/1.1\r\nHost: fieldtune\r\nAuthorization: Bearer {TOKENS[role]}\r\n"
                     "Connection: close\r\n\r\n".encode())
        reply = read_reply(sock)
    head, _, body = reply.partition(b"\r\n\r\n")
    return int(head.split()[1]), body


def model_study(port):
    """A study with 15 trials (a quadratic model to read); returns the GET /model path."""
    sid = create_study(port, "connections")
    client = Client(port, role="field")
    for i in range(15):
        status, _ = client.request("POST", f"/studies/{sid}/trials", trial_body(f"conn-{i}"))
        assert status == 201, status
    client.close()
    return sid, f"/studies/{sid}/model?response=success"


def still_open(sockets):
    """How many of `sockets` the server has not closed (nothing readable: no EOF, no reply)."""
    sel = selectors.DefaultSelector()
    for s in sockets:
        sel.register(s, selectors.EVENT_READ)
    readable = len(sel.select(timeout=0))
    sel.close()
    return len(sockets) - readable


class Trickler:
    """TRICKLERS connections sending TRICKLE_HEAD a byte every TRICKLE_PAUSE_S (one thread, a selector). run()
    returns per connection (seconds from its first byte to the server's close, the reply)."""

    def __init__(self, port, count):
        self.socks = [connect(port) for _ in range(count)]
        self.first = [0.0] * count
        self.closed = [None] * count
        self.reply = [b""] * count
        for i, s in enumerate(self.socks):
            s.sendall(TRICKLE_HEAD[:1])
            self.first[i] = time.monotonic()
            s.setblocking(False)
        self.sent = 1

    def run(self, until):
        """Trickles until every connection was closed by the server, or `until` (time.monotonic())."""
        sel = selectors.DefaultSelector()
        for i, s in enumerate(self.socks):
            sel.register(s, selectors.EVENT_READ, i)
        next_tick = self.first[-1] + TRICKLE_PAUSE_S
        while time.monotonic() < until and any(c is None for c in self.closed):
            for key, _ in sel.select(timeout=max(0.0, min(next_tick, until) - time.monotonic())):
                i = key.data
                try:
                    chunk = self.socks[i].recv(65536)
                except (ConnectionResetError, BlockingIOError):
                    chunk = b"" if self.reply[i] else None
                if chunk:
                    self.reply[i] += chunk
                    continue
                if chunk is None:
                    continue
                self.closed[i] = time.monotonic() - self.first[i]
                sel.unregister(self.socks[i])
            if time.monotonic() >= next_tick and self.sent < len(TRICKLE_HEAD):
                for i, s in enumerate(self.socks):
                    if self.closed[i] is None:
                        try:
                            s.send(TRICKLE_HEAD[self.sent:self.sent + 1])
                        except OSError:
                            pass
                self.sent += 1
                next_tick += TRICKLE_PAUSE_S
        sel.close()
        for s in self.socks:
            s.close()
        return self.closed, self.reply


def keep_alive_load(port, model_path, index, seconds, out):
    """One keep-alive client (a thread of the load process): a request a second, alternating /health and /model."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10, source_address=("127.0.0.1", 0))
    connects, statuses, latencies, errors = 1, [], [], 0
    start = time.monotonic() + (index % 20) / 20.0  # spread over the second
    for k in range(seconds):
        time.sleep(max(0.0, start + k - time.monotonic()))
        t0 = time.perf_counter()
        try:
            conn.request("GET", "/api/v1" + ("/health" if k % 2 == 0 else model_path),
                         headers={"Authorization": "Bearer " + TOKENS["read"]})
            resp = conn.getresponse()
            resp.read()
            statuses.append(resp.status)
            if resp.getheader("Connection", "").lower() == "close":
                conn.close()
                connects += 1
        except (OSError, http.client.HTTPException):
            errors += 1
            conn.close()
            connects += 1
        latencies.append((time.perf_counter() - t0) * 1000)
    conn.close()
    out.put((connects, statuses, latencies, errors))


def load_process(port, model_path, ready, out):
    threads = [threading.Thread(target=keep_alive_load, args=(port, model_path, i, KEEP_ALIVE_SECONDS, out))
               for i in range(KEEP_ALIVE_CLIENTS)]
    for t in threads:
        t.start()
    ready.set()
    for t in threads:
        t.join()


class IdleAndSlowConnectionsTest(unittest.TestCase):
    def test_idle_and_trickling_connections_cost_no_worker(self):
        server = start(Server(ARGS.binary, extra_args=[
            "--header-timeout", str(HEADER_TIMEOUT_S), "--keep-alive-timeout", "60",
            "--max-connections-per-address", str(IDLE + TRICKLERS + 16)]))
        try:
            _, model_path = model_study(server.port)
            started = time.monotonic()
            idle = [connect(server.port) for _ in range(IDLE)]
            trickle = Trickler(server.port, TRICKLERS)
            print(f"  {IDLE} idle and {TRICKLERS} trickling connections from 127.0.0.1 open in "
                  f"{time.monotonic() - started:.2f} s (16 workers, --header-timeout {HEADER_TIMEOUT_S} s)")
            trickling = threading.Thread(target=trickle.run,
                                         args=(time.monotonic() + HEADER_TIMEOUT_S + 2 * CUT_SLACK_S + 1,))
            trickling.start()
            t0 = time.monotonic()
            open_during = metrics(server.port)["fieldtune_connections_open"]
            # Spread over more than one trickle pause: the front takes trickled bytes while it serves the others.
            measure(self, server.port, model_path, f"{IDLE} idle + {TRICKLERS} trickling", span_s=MEASURE_SPAN_S)
            measured_s = time.monotonic() - trickle.first[0]
            print(f"  measured within {time.monotonic() - t0:.2f} s, {measured_s:.2f} s after the first trickled byte; "
                  f"connections open meanwhile: {open_during:.0f}")
            self.assertGreaterEqual(open_during, IDLE + TRICKLERS)
            trickling.join()
            closed, replies = trickle.closed, trickle.reply
            cut = [c for c in closed if c is not None]
            self.assertLess(measured_s, min(cut, default=1e9), "the measurement outlasted the trickling connections")
            print(f"  trickling connections cut: {len(cut)} of {TRICKLERS}, after {min(cut, default=0):.2f} to "
                  f"{max(cut, default=0):.2f} s from their first byte (header deadline {HEADER_TIMEOUT_S} s), "
                  f"{sum(r.startswith(b'HTTP/1.1 408') for r in replies)} with a 408")
            self.assertEqual(len(cut), TRICKLERS)
            for c, reply in zip(closed, replies):
                self.assertGreaterEqual(c, HEADER_TIMEOUT_S - 0.3)
                self.assertLess(c, HEADER_TIMEOUT_S + CUT_SLACK_S)
                self.assertTrue(reply.startswith(b"HTTP/1.1 408"), reply[:100])
                self.assertIn(b"urn:fieldtune:problem:request-timeout", reply)
            kept = still_open(idle)
            m = metrics(server.port)
            print(f"  idle connections still open: {kept} of {IDLE}; metrics: " +
                  ", ".join(f"{k} {v:.0f}" for k, v in sorted(m.items())))
            self.assertEqual(kept, IDLE)
            self.assertEqual(m['fieldtune_connections_timed_out_total{phase="header"}'], TRICKLERS)
            self.assertEqual(m['fieldtune_connections_idle_closed_total{reason="timeout"}'], 0)
            self.assertGreaterEqual(m["fieldtune_connections_accepted_total"], IDLE + TRICKLERS + 2 * SAMPLES)
            self.assertEqual(m['fieldtune_connections_refused_total{limit="per_address"}'], 0)
            for s in idle:
                s.close()
        finally:
            self.assertEqual(server.stop(), 0)
            remove_files(server)

    def test_keep_alive_clients_below_the_address_limit(self):
        server = start(Server(ARGS.binary))
        try:
            sid, model_path = model_study(server.port)
            ctx = multiprocessing.get_context("fork")
            out, ready = ctx.Queue(), ctx.Event()
            load = ctx.Process(target=load_process, args=(server.port, model_path, ready, out))
            load.start()
            ready.wait(30)
            # An SSE stream open through the load: it holds a worker for as long as it lasts, and gets its events.
            stream = http.client.HTTPConnection("127.0.0.1", server.port, timeout=20, source_address=(SEPARATE, 0))
            stream.request("GET", f"/api/v1/studies/{sid}/events",
                           headers={"Authorization": "Bearer " + TOKENS["read"]})
            events = stream.getresponse()
            self.assertEqual(events.status, 200)
            first = next_sse_event(events)
            time.sleep(1.5)  # every client connected and past its first request
            measure(self, server.port, model_path, f"{KEEP_ALIVE_CLIENTS} keep-alive clients at 1 request/s")
            writer = Client(server.port, role="field")
            status, trial = writer.json("POST", f"/studies/{sid}/trials", trial_body("conn-sse"))
            writer.close()
            self.assertEqual(status, 201)
            second = next_sse_event(events)
            self.assertEqual(second["version"], trial["model_version"])
            self.assertGreater(second["version"], first["version"])
            stream.close()
            results = [out.get(timeout=60) for _ in range(KEEP_ALIVE_CLIENTS)]
            load.join(30)
            statuses = [s for r in results for s in r[1]]
            latencies = [ms for r in results for ms in r[2]]
            reconnects = sum(r[0] - 1 for r in results)
            errors = sum(r[3] for r in results)
            m = metrics(server.port)
            refused = m['fieldtune_connections_refused_total{limit="per_address"}'] + \
                m['fieldtune_connections_refused_total{limit="total"}']
            print(f"  keep-alive clients: {len(statuses)} requests, {sum(s == 200 for s in statuses)} x 200, "
                  f"p99 {p99(latencies):.1f} ms; reconnects {reconnects}, transport errors {errors}, "
                  f"refused {refused:.0f}"
                  f"; SSE events: version {first['version']} then {second['version']}")
            self.assertEqual(len(statuses), KEEP_ALIVE_CLIENTS * KEEP_ALIVE_SECONDS)
            self.assertTrue(all(s == 200 for s in statuses))
            self.assertEqual(reconnects, 0)
            self.assertEqual(errors, 0)
            self.assertEqual(refused, 0)
        finally:
            self.assertEqual(server.stop(), 0)
            remove_files(server)


class LimitsTest(unittest.TestCase):
    PER_ADDRESS = 8
    TOTAL = 16

    def test_oldest_idle_closed_first_then_refused(self):
        server = start(Server(ARGS.binary, extra_args=[
            "--max-connections", str(self.TOTAL), "--max-connections-per-address", str(self.PER_ADDRESS),
            "--keep-alive-timeout", "60", "--header-timeout", "60"]))
        try:
            port = server.port
            # A full address of idle connections: a new one closes the oldest of them and is served.
            idle = [connect(port, "127.0.0.3") for _ in range(self.PER_ADDRESS)]
            time.sleep(0.2)
            self.assertTrue(get_until_closed(port, "127.0.0.3").startswith(b"HTTP/1.1 200"))
            self.assertEqual(read_all_now(idle[0]), b"", "the oldest idle connection was not closed")
            self.assertEqual(still_open(idle[1:]), self.PER_ADDRESS - 1)
            # A full address of connections that are sending a request (none idle): a new one is refused (503).
            busy = start_requests([connect(port, "127.0.0.4") for _ in range(self.PER_ADDRESS)])
            time.sleep(0.2)
            refused = exchange(port, "127.0.0.4")
            self.assertTrue(refused.startswith(b"HTTP/1.1 503"), refused[:100])
            self.assertIn(b"too many connections from this address", refused)
            # The server full (7 idle on .3, 8 receiving on .4, 1 more): a new address closes the oldest idle one.
            extra = connect(port, "127.0.0.5")
            time.sleep(0.2)
            self.assertTrue(get_until_closed(port, "127.0.0.6").startswith(b"HTTP/1.1 200"))
            self.assertEqual(read_all_now(idle[1]), b"", "the oldest idle connection was not closed")
            # Nothing idle left to close: the rest of .3 and the extra one start requests, then a new one is refused.
            start_requests(idle[2:] + [extra])
            room = self.TOTAL - len(idle[2:]) - len(busy) - 1
            filler = start_requests([connect(port, "127.0.0.7") for _ in range(room)])
            time.sleep(0.2)
            refused = exchange(port, "127.0.0.8")
            self.assertTrue(refused.startswith(b"HTTP/1.1 503"), refused[:100])
            self.assertIn(b"too many connections open", refused)
            for s in idle + busy + filler + [extra]:
                s.close()
            time.sleep(0.2)
            m = metrics(port)
            print("  limits: " + ", ".join(f"{k} {v:.0f}" for k, v in sorted(m.items())))
            self.assertEqual(m['fieldtune_connections_idle_closed_total{reason="evicted"}'], 2)
            self.assertEqual(m['fieldtune_connections_refused_total{limit="per_address"}'], 1)
            self.assertEqual(m['fieldtune_connections_refused_total{limit="total"}'], 1)
        finally:
            self.assertEqual(server.stop(), 0)
            remove_files(server)

    def test_minimum_body_rate(self):
        rate, allowance = 200, 1  # --min-body-rate (bytes/s), --read-timeout (s): the allowance before it counts
        server = start(Server(ARGS.binary, extra_args=["--min-body-rate", str(rate), "--read-timeout", str(allowance)]))
        try:
            body = json.dumps(dict(STUDY, name="minimum body rate", notes="x" * 700)).encode()
            head = (f"POST /api/v1/studies HTTP/1.1\r\nHost: fieldtune\r\nAuthorization: Bearer {TOKENS['admin']}\r\n"
                    f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\nConnection: close\r\n\r\n"
                    ).encode()
            # At 4 x the rate the body arrives (about 1.2 s); at a fifth of it the deadline
            # (allowance + received / rate) is reached at allowance / (1 - 1/5) = 1.25 s.
            for label, speed, expect in (("fast", 4 * rate, b"HTTP/1.1 201"), ("slow", rate // 5, b"HTTP/1.1 408")):
                t0 = time.monotonic()
                reply = send_at(server.port, head, body, speed)
                elapsed = time.monotonic() - t0
                print(f"  body of {len(body)} bytes at {speed} bytes/s (minimum {rate}, after {allowance} s): "
                      f"{reply[:12]!r} after {elapsed:.2f} s")
                self.assertTrue(reply.startswith(expect), reply[:200])
                if expect.endswith(b"408"):
                    self.assertGreaterEqual(elapsed, allowance / (1 - 1 / 5) - 0.3)
                    self.assertLess(elapsed, allowance / (1 - 1 / 5) + CUT_SLACK_S)
            # A body too large for the front to buffer is read by a worker, at the same rate: cut when it stalls.
            big = (f"POST /api/v1/studies HTTP/1.1\r\nHost: fieldtune\r\nAuthorization: Bearer {TOKENS['admin']}\r\n"
                   f"Content-Type: application/json\r\nContent-Length: 500000\r\n\r\n{{").encode()
            t0 = time.monotonic()
            with connect(server.port) as sock:
                sock.sendall(big)
                reply = read_reply(sock)
            elapsed = time.monotonic() - t0
            print(f"  500000-byte body that stalls: {reply[:12]!r} after {elapsed:.2f} s")
            self.assertTrue(reply.startswith(b"HTTP/1.1 408"), reply[:200])
            self.assertLess(elapsed, allowance + CUT_SLACK_S + 0.5)
            m = metrics(server.port)
            self.assertEqual(m['fieldtune_connections_timed_out_total{phase="body"}'], 2)
        finally:
            self.assertEqual(server.stop(), 0)
            remove_files(server)


class IdleTimeoutTest(unittest.TestCase):
    def test_idle_connections_closed_after_the_keep_alive_timeout(self):
        timeout = 1  # --keep-alive-timeout (s)
        server = start(Server(ARGS.binary, extra_args=["--keep-alive-timeout", str(timeout)]))
        try:
            fresh = connect(server.port)  # sends nothing
            used = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
            used.request("GET", "/api/v1/health")
            resp = used.getresponse()
            resp.read()
            self.assertEqual(resp.status, 200)
            t0 = time.monotonic()
            for sock in (fresh, used.sock):
                sock.settimeout(timeout + CUT_SLACK_S + 1)
                self.assertEqual(read_all_or_none(sock), b"", "an idle connection was not closed")
            elapsed = time.monotonic() - t0
            print(f"  idle connections (one new, one after a request) closed after {elapsed:.2f} s "
                  f"(--keep-alive-timeout {timeout} s)")
            self.assertLess(elapsed, timeout + CUT_SLACK_S)
            fresh.close()
            used.close()
            m = metrics(server.port)
            self.assertEqual(m['fieldtune_connections_idle_closed_total{reason="timeout"}'], 2)
        finally:
            self.assertEqual(server.stop(), 0)
            remove_files(server)


def read_all_now(sock):
    """What the server sent on `sock` by now, b"" when it closed it; None when it is open and silent."""
    sock.settimeout(0.5)
    try:
        return read_all_or_none(sock)
    finally:
        sock.settimeout(10)


def read_all_or_none(sock):
    try:
        chunk = sock.recv(65536)
    except socket.timeout:
        return None
    except ConnectionResetError:
        return b""
    return chunk


def start_requests(socks):
    """Sends the first line of a request on each of `socks` (they are receiving, not idle); returns them."""
    for s in socks:
        s.sendall(b"GET /api/v1/health HTTP/1.1\r\n")
    return socks


def exchange(port, source):
    """GET /health on a new connection from `source`: what the server sent until it closed."""
    with connect(port, source) as sock:
        sock.sendall(b"GET /api/v1/health HTTP/1.1\r\nHost: fieldtune\r\n\r\n")
        return read_reply(sock)


def get_until_closed(port, source):
    """GET /health (Connection: close) from `source`, read until the server closes the connection: once this
    returns, the server no longer counts it among its open connections."""
    with connect(port, source) as sock:
        sock.sendall(f"GET /api/v1/health HTTP/1.1\r\nHost: fieldtune\r\nAuthorization: Bearer {TOKENS['read']}\r\n"
                     "Connection: close\r\n\r\n".encode())
        out = b""
        while chunk := sock.recv(65536):
            out += chunk
        return out


def send_at(port, head, body, speed):
    """Sends head at once, then body at `speed` bytes/s in 10 steps a second; returns the reply."""
    step = max(1, speed // 10)
    with connect(port, timeout=20) as sock:
        sock.sendall(head)
        t0 = time.monotonic()
        for i in range(0, len(body), step):
            time.sleep(max(0.0, t0 + i / speed - time.monotonic()))
            try:
                sock.sendall(body[i:i + step])
            except (BrokenPipeError, ConnectionResetError):
                break
            sock.setblocking(False)
            try:
                if sock.recv(1, socket.MSG_PEEK):
                    break  # answered (cut)
            except BlockingIOError:
                pass
            finally:
                sock.setblocking(True)
                sock.settimeout(20)
        return read_reply(sock)


class BadFlagsTest(unittest.TestCase):
    CASES = [("--header-timeout", "0"), ("--header-timeout", "ten"), ("--min-body-rate", "0"),
             ("--min-body-rate", "-5"), ("--keep-alive-timeout", "3601"), ("--keep-alive-timeout", "1.5"),
             ("--max-connections", "15"), ("--max-connections", "1e4"), ("--max-connections-per-address", "0")]

    def test_bad_values_refused_at_start(self):
        for flag, value in self.CASES:
            p = subprocess.run([ARGS.binary, "serve", "--db", "/nonexistent/x.db", "--port", "0", flag, value],
                               capture_output=True, text=True, timeout=20)
            print(f"  serve {flag} {value!r}: exit {p.returncode}, {p.stderr.strip()}")
            self.assertEqual(p.returncode, 2)
            self.assertIn(flag, p.stderr)
        for flag, value in self.CASES[:1] + self.CASES[2:3] + self.CASES[4:5] + self.CASES[6:]:
            env = dict(os.environ, **{"FIELDTUNE_" + flag[2:].upper().replace("-", "_"): value})
            p = subprocess.run([ARGS.binary, "serve", "--db", "/nonexistent/x.db", "--port", "0"], env=env,
                               capture_output=True, text=True, timeout=20)
            self.assertEqual(p.returncode, 2, flag)
            self.assertIn(flag, p.stderr)

    def test_file_descriptor_limit_said_in_the_log(self):
        server = start(Server(ARGS.binary, extra_args=["--max-connections", "2000"]))
        try:
            line = next(l for l in server.stdout_lines if "file descriptors" in l)
            print("  " + line.strip())
            self.assertRegex(line, r"file descriptors: limit (raised from \d+ to \d+|\d+)")
            self.assertIn("2000 connections", line)  # the soft limit here allows it (raised if need be)
        finally:
            self.assertEqual(server.stop(), 0)
            remove_files(server)


if __name__ == "__main__":
    raise_fd_limit()
    run_unittests(globals())
