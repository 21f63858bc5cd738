"""OpenAPI check: schema/openapi.yaml is a structurally valid OpenAPI 3.1 document, documents exactly the routes
`fieldtune serve --print-routes` registers (and nothing else), and is what the server serves at /api/v1/openapi.yaml.

Usage: openapi_check.py --binary PATH/fieldtune --yaml schema/openapi.yaml
"""
import re
import subprocess
import unittest

from fieldtune_server import Server, run_unittests

ARGS = None
METHODS = {"get", "put", "post", "delete", "options", "head", "patch", "trace"}


def load_yaml(text):
    try:
        import yaml  # Debian python3-yaml
        return yaml.safe_load(text)
    except ImportError:
        return None


def paths_by_indentation(text):
    """Fallback without PyYAML: {path: {methods}} from the block layout (2-space paths, 4-space methods)."""
    out, current, in_paths = {}, None, False
    for line in text.splitlines():
        if re.match(r"^\S", line):
            in_paths = line.startswith("paths:")
            continue
        if not in_paths:
            continue
        m = re.match(r"^  (/\S*):\s*$", line)
        if m:
            current = m.group(1)
            out[current] = set()
            continue
        m = re.match(r"^    (\w+):", line)
        if m and current and m.group(1) in METHODS:
            out[current].add(m.group(1))
    return out


def resolve(doc, ref):
    assert ref.startswith("#/"), ref
    node = doc
    for part in ref[2:].split("/"):
        part = part.replace("~1", "/").replace("~0", "~")
        node = node[part]
    return node


def all_refs(node):
    if isinstance(node, dict):
        for k, v in node.items():
            if k == "$ref":
                yield v
            else:
                yield from all_refs(v)
    elif isinstance(node, list):
        for v in node:
            yield from all_refs(v)


class OpenApiTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with open(ARGS.yaml, encoding="utf-8") as f:
            cls.text = f.read()
        cls.doc = load_yaml(cls.text)
        out = subprocess.run([ARGS.binary, "serve", "--print-routes"], capture_output=True, text=True, check=True)
        cls.routes = set()
        for line in out.stdout.split("\n"):
            if line.strip():
                method, path = line.split()
                assert path.startswith("/api/v1/"), path
                cls.routes.add((method.lower(), path[len("/api/v1"):]))

    def documented(self):
        if self.doc is None:
            return {(m, p) for p, ms in paths_by_indentation(self.text).items() for m in ms}
        return {(m, p) for p, item in self.doc["paths"].items() for m in item if m in METHODS}

    def test_every_route_documented_and_nothing_else(self):
        documented = self.documented()
        print(f"  {len(self.routes)} routes registered, {len(documented)} operations documented")
        self.assertEqual(sorted(self.routes - documented), [], "registered but not documented")
        self.assertEqual(sorted(documented - self.routes), [], "documented but not registered")

    def test_structure_is_openapi_3_1(self):
        if self.doc is None:
            self.assertRegex(self.text, r"(?m)^openapi: 3\.1\.\d+$")
            print("  PyYAML missing: checked the version line and the path table only")
            return
        doc = self.doc
        self.assertRegex(str(doc["openapi"]), r"^3\.1\.\d+$")
        self.assertTrue(doc["info"]["title"])
        self.assertTrue(doc["info"]["version"])
        for ref in all_refs(doc):
            resolve(doc, ref)  # raises KeyError when a $ref points nowhere
        op_ids = []
        for path, item in doc["paths"].items():
            self.assertTrue(path.startswith("/"), path)
            shared = item.get("parameters", [])
            for method, op in item.items():
                if method not in METHODS:
                    continue
                op_ids.append(op["operationId"])
                self.assertTrue(op.get("responses"), f"{method} {path} has no responses")
                for code in op["responses"]:
                    self.assertRegex(str(code), r"^([1-5]\d\d|default)$", f"{method} {path}")
                params = [resolve(doc, p["$ref"]) if "$ref" in p else p for p in shared + op.get("parameters", [])]
                declared = {p["name"] for p in params if p["in"] == "path"}
                for p in params:
                    if p["in"] == "path":
                        self.assertTrue(p.get("required"), f"path parameter {p['name']} must be required")
                self.assertEqual(set(re.findall(r"\{(\w+)\}", path)), declared, f"{method} {path} path parameters")
        self.assertEqual(len(op_ids), len(set(op_ids)), "operationIds must be unique")

    def test_served_document_is_the_file(self):
        server = Server(ARGS.binary).start()
        try:
            status, headers, body = server.request("GET", "/openapi.yaml", role=None)
            self.assertEqual(status, 200)
            self.assertEqual(body.decode("utf-8"), self.text)
        finally:
            server.stop()


if __name__ == "__main__":
    run_unittests(globals(), required=("yaml",))
