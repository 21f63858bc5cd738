"""Memory after large answers on many server threads: a study of 6000 trials, then its full trial listing (a ~2.4 MB
JSON document built in memory) answered once on each of 16 keep-alive connections (16 server worker threads).

glibc gives every thread that allocates its own malloc arena (up to 8 per core) and keeps what a request freed in
that arena, so without a cap the server's RSS kept about one listing's peak per worker thread (+460 MB here, growing
with the data and the thread count; +72..78 MB with the cap). serve caps the arenas at 2 (mallopt M_ARENA_MAX).
Asserts: RSS growth after the 16 listings <= RETAINED_LISTINGS_MAX x the growth after the first one + NOISE_MB.

Usage: memory_test.py --binary PATH/fieldtune
"""
import time
import unittest

from reliability_support import (Client, Server, create_study, remove_files, run_unittests, start,
                                 trial_body, FACTORS, RESPONSE_KEY)

ARGS = None
TRIALS = 6000
CONNECTIONS = 16
RETAINED_LISTINGS_MAX = 4  # at most this many listings' worth of memory stays after the 16 (2 arenas + slack)
NOISE_MB = 16.0            # SQLite page caches of the reader connections, thread stacks


def rss_mb(pid):
    with open(f"/proc/{pid}/status") as f:
        return next(int(line.split()[1]) / 1024.0 for line in f if line.startswith("VmRSS:"))


class MemoryTest(unittest.TestCase):

    def test_listings_on_many_threads_keep_bounded_memory(self):
        t0 = time.time()
        server = start(Server(ARGS.binary, extra_args=["--threads", str(CONNECTIONS + 8)]))
        try:
            sid = create_study(server.port, "memory")
            keys = [f["key"] for f in FACTORS]
            lines = [",".join(keys + [RESPONSE_KEY, "client_id"])]
            for i in range(TRIALS):
                body = trial_body(f"m{i}")
                lines.append(",".join([str(body["settings"][k]) for k in keys] +
                                      [str(body["responses"][RESPONSE_KEY]), body["client_id"]]))
            status, _, out = server.request("POST", f"/studies/{sid}/import", raw="\n".join(lines) + "\n",
                                            content_type="text/csv")
            self.assertIn(status, (200, 201), out[:300])
            clients = [Client(server.port, role="read") for _ in range(CONNECTIONS)]
            for c in clients:  # each keep-alive connection now holds its own worker thread
                self.assertEqual(c.request("GET", "/health")[0], 200)
            pid = server.proc.pid
            r0 = rss_mb(pid)
            sizes = []
            rss = []
            for i, c in enumerate(clients):
                status, body = c.request("GET", f"/studies/{sid}/trials")
                self.assertEqual(status, 200)
                sizes.append(len(body))
                rss.append(rss_mb(pid))
                for waiting in clients[i + 1:]:  # within the server's keep-alive timeout, so each keeps its thread
                    self.assertEqual(waiting.request("GET", "/health")[0], 200)
            for c in clients:
                c.close()
            one, all_ = rss[0] - r0, rss[-1] - r0
            budget = RETAINED_LISTINGS_MAX * one + NOISE_MB
            print(f"  {TRIALS} trials, listing {sizes[0] / 1e6:.2f} MB; RSS {r0:.1f} MB before, +{one:.1f} MB after "
                  f"one listing, +{all_:.1f} MB after {CONNECTIONS} on {CONNECTIONS} threads (budget "
                  f"{RETAINED_LISTINGS_MAX} x {one:.1f} + {NOISE_MB:g} = {budget:.1f} MB); RSS after each: "
                  + " ".join(f"{x:.0f}" for x in rss))
            self.assertLessEqual(all_, budget)
        finally:
            self.assertEqual(server.stop(), 0)
            remove_files(server)
        print(f"  runtime {time.time() - t0:.1f} s")


if __name__ == "__main__":
    run_unittests(globals())
