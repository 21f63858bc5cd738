"""The dashboard's static files as `fieldtune serve --web DIR` sends them (server/http/static_files.cc), on a web
folder this test writes itself: a content-hashed script with its precompressed .gz is sent gzip-encoded with
Cache-Control: immutable (and identity to a client without gzip); every other file carries an ETag and is answered
304 with no body while it still matches, 200 with the new bytes after it changed; scripts without a .gz are gzipped
on the fly; the manifest's MIME type; the API is untouched. Each decoded body is compared with the file's own bytes.

Usage: static_files_test.py --binary PATH/fieldtune
"""
import gzip
import http.client
import os
import shutil
import tempfile
import time
import unittest

from fieldtune_server import Server, run_unittests

ARGS = None
HASHED = "vendor/lib-0123abcd4567.min.js"  # "-" + 12 hex digits + ".": a content-hashed name
SCRIPT = "function f(x) { return x * 2; }\n" * 400  # 12 KB: worth compressing
INDEX = "<!doctype html><title>t</title>" + "<p>fieldtune</p>" * 50


def get(port, path, headers=None):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    conn.request("GET", path, headers=headers or {})
    resp = conn.getresponse()
    body = resp.read()
    conn.close()
    return resp.status, {k.lower(): v for k, v in resp.getheaders()}, body


class StaticFilesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.web = tempfile.mkdtemp(prefix="fieldtune-web-")
        os.makedirs(os.path.join(cls.web, "vendor"))
        os.makedirs(os.path.join(cls.web, "js"))
        with open(os.path.join(cls.web, HASHED), "w") as f:
            f.write(SCRIPT)
        with open(os.path.join(cls.web, HASHED + ".gz"), "wb") as f:
            f.write(gzip.compress(SCRIPT.encode(), mtime=0))
        with open(os.path.join(cls.web, "js", "app.js"), "w") as f:
            f.write(SCRIPT)
        with open(os.path.join(cls.web, "index.html"), "w") as f:
            f.write(INDEX)
        with open(os.path.join(cls.web, "manifest.webmanifest"), "w") as f:
            f.write('{"name": "fieldtune"}')
        cls.server = Server(ARGS.binary, extra_args=["--web", cls.web]).start()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        shutil.rmtree(cls.web, ignore_errors=True)

    def test_hashed_script_is_sent_precompressed_and_immutable(self):
        status, headers, body = get(self.server.port, "/" + HASHED, {"Accept-Encoding": "gzip"})
        self.assertEqual(status, 200)
        self.assertEqual(headers.get("content-encoding"), "gzip")
        self.assertIn("immutable", headers["cache-control"])
        self.assertIn("max-age=31536000", headers["cache-control"])
        with open(os.path.join(self.web, HASHED + ".gz"), "rb") as f:
            self.assertEqual(body, f.read(), "the .gz file's bytes, as stored")
        self.assertEqual(gzip.decompress(body).decode(), SCRIPT)
        self.assertIn("javascript", headers["content-type"])
        # A client that does not take gzip gets the file itself.
        status, headers, body = get(self.server.port, "/" + HASHED, {"Accept-Encoding": "identity"})
        self.assertEqual((status, headers.get("content-encoding"), body.decode()), (200, None, SCRIPT))
        status, headers, body = get(self.server.port, "/" + HASHED, {"Accept-Encoding": "gzip;q=0"})
        self.assertEqual((status, headers.get("content-encoding")), (200, None))

    def test_other_files_carry_an_etag_and_answer_304_until_they_change(self):
        path = os.path.join(self.web, "index.html")
        status, headers, body = get(self.server.port, "/")
        self.assertEqual((status, body.decode()), (200, INDEX))
        etag = headers["etag"]
        self.assertEqual(headers["cache-control"], "no-cache")
        status, headers, body = get(self.server.port, "/", {"If-None-Match": etag})
        self.assertEqual((status, body), (304, b""))
        self.assertEqual(headers["etag"], etag)
        time.sleep(0.01)
        with open(path, "w") as f:
            f.write(INDEX + "<p>new</p>")
        status, headers, body = get(self.server.port, "/index.html", {"If-None-Match": etag})
        self.assertEqual((status, body.decode()), (200, INDEX + "<p>new</p>"))
        self.assertNotEqual(headers["etag"], etag)

    def test_scripts_without_gz_are_gzipped_on_the_fly(self):
        status, headers, body = get(self.server.port, "/js/app.js", {"Accept-Encoding": "gzip, deflate, br"})
        self.assertEqual((status, headers.get("content-encoding")), (200, "gzip"))
        self.assertEqual(gzip.decompress(body).decode(), SCRIPT)
        self.assertLess(len(body), len(SCRIPT) / 10, "a repetitive script compresses more than tenfold")
        self.assertIn("etag", headers)

    def test_manifest_type_and_missing_files(self):
        status, headers, body = get(self.server.port, "/manifest.webmanifest")
        self.assertEqual((status, headers["content-type"], body), (200, "application/manifest+json", b'{"name": "fieldtune"}'))
        self.assertEqual(get(self.server.port, "/no-such-file.js")[0], 404)
        # The API is not a file: /api/v1/health still answers JSON.
        status, headers, _ = get(self.server.port, "/api/v1/health")
        self.assertEqual(status, 200)
        self.assertIn("json", headers["content-type"])


if __name__ == "__main__":
    run_unittests(globals())
