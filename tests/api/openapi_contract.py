"""The API's contract: checks one request/response exchange against schema/openapi.yaml (JSON Schema 2020-12 through
Debian's python3-jsonschema). Used by fieldtune_server.Server.request, so every exchange of the API tests passes it.

Rules (each failure raises ContractError naming the operation and what broke):
- the path and method match a documented operation (else the answer must be a 404/405 problem);
- the status is listed for the operation, or it is a 4xx/5xx and the operation has a `default` response;
- the Content-Type (without parameters) is one the response declares; a response declaring no content has no body;
- a JSON body is valid against the declared schema (a problem body against Problem), and declares every key it has
  (complete schemas: a key no properties/additionalProperties along its path names is a breach);
- the API's own headers (ETag, Location, Idempotent-Replayed, Retry-After) are declared where they are sent, and a
  header declared `required` is sent;
- a JSON request body that is invalid against the operation's request schema must be refused (4xx): the server may
  not accept what the document forbids.
The document is parsed and every validator built once per process (lazily, per schema node), and an exchange equal
to one that passed (method, path, status, the headers the rules read, both bodies) is not checked again: the check is
a function of those alone.
"""
import gzip
import json
import os
import re
import warnings

import yaml  # Debian python3-yaml
import jsonschema  # Debian python3-jsonschema

DOC_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "schema", "openapi.yaml")
API_PREFIX = "/api/v1"
METHODS = ("get", "put", "post", "delete", "patch", "head", "options")
# Headers that carry API meaning: sent only where the document declares them.
API_HEADERS = ("etag", "location", "idempotent-replayed", "retry-after")


class ContractError(AssertionError):
    pass


class Contract:
    def __init__(self, path=DOC_PATH):
        with open(path, encoding="utf-8") as f:
            self.doc = yaml.safe_load(f)
        self.operations = []  # (method, compiled regex, template, operation)
        for template, item in self.doc["paths"].items():
            regex = "^" + re.sub(r"\\\{(\w+)\\\}", r"(?P<\1>[^/]+?)", re.escape(template)) + "$"
            for method in METHODS:
                if method in item:
                    self.operations.append((method, re.compile(regex), template, item[method]))
        # Literal paths before templated ones (/studies/{id}/trials/{tid}:exclude vs .../{tid}).
        self.operations.sort(key=lambda o: o[2].count("{"))
        self._validators = {}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            self._resolver = jsonschema.RefResolver(base_uri="", referrer=self.doc)
        self.checked = 0
        # Every header name a rule reads: the API's own, the media headers and each one a response declares.
        self._read_headers = set(API_HEADERS) | {"content-type", "content-encoding"}
        responses = list(self.doc.get("components", {}).get("responses", {}).values())
        for _, _, _, op in self.operations:
            responses += op.get("responses", {}).values()
        for response in responses:
            self._read_headers |= {k.lower() for k in (self.deref(response).get("headers") or {})}
        self._passed = set()  # keys of exchanges that passed

    # ---- lookup
    def deref(self, node):
        # OpenAPI 3.1: a Reference Object may carry a summary and a description beside $ref (they only override the
        # referenced object's text), so {description, $ref} is followed like a bare $ref.
        while isinstance(node, dict) and "$ref" in node and set(node) <= {"$ref", "summary", "description"}:
            ref = node["$ref"]
            node = self.doc
            for part in ref[2:].split("/"):
                node = node[part.replace("~1", "/").replace("~0", "~")]
        return node

    def find(self, method, path):
        """(template, operation) for a request path (with or without /api/v1 and the query), or (template, None) when
        the path exists but not the method, or (None, None)."""
        path = path.split("?", 1)[0]
        if path.startswith(API_PREFIX):
            path = path[len(API_PREFIX):]
        method = method.lower()
        path_known = None
        for m, regex, template, op in self.operations:
            if regex.match(path):
                if m == method or (method == "head" and m == "get"):
                    return template, op
                path_known = path_known or template
        return path_known, None

    def validator(self, schema):
        key = id(schema)
        v = self._validators.get(key)
        if v is None:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)
                v = jsonschema.Draft202012Validator(schema, resolver=self._resolver)
            self._validators[key] = (v, schema)  # keep schema alive so id() stays unique
            return v
        return v[0]

    def _validate(self, schema, instance, what):
        errors = sorted(self.validator(schema).iter_errors(instance), key=lambda e: [str(p) for p in e.absolute_path])
        if errors:
            lines = []
            for e in errors[:5]:
                while e.context:  # a oneOf/anyOf: the branch that came closest
                    e = jsonschema.exceptions.best_match(e.context)
                lines.append(f"  /{'/'.join(str(p) for p in e.absolute_path)}: {e.message[:300]}")
            raise ContractError(f"{what} does not match the document:\n" + "\n".join(lines))

    def _applicable(self, schema, instance, parts):
        """The schema and every subschema that applies to `instance` through $ref, allOf, the oneOf/anyOf branches
        it matches and if/then/else, flattened."""
        schema = self.deref(schema)
        if not isinstance(schema, dict):
            return parts
        parts.append(schema)
        for sub in schema.get("allOf", []):
            self._applicable(sub, instance, parts)
        for key in ("oneOf", "anyOf"):
            for sub in schema.get(key, []):
                if self.validator(self.deref(sub)).is_valid(instance):
                    self._applicable(sub, instance, parts)
        if "if" in schema:
            branch = "then" if self.validator(schema["if"]).is_valid(instance) else "else"
            if branch in schema:
                self._applicable(schema[branch], instance, parts)
        return parts

    def undeclared(self, schema, instance, path="", out=None):
        """JSON pointers of the object keys in `instance` that no schema along its path declares (properties,
        additionalProperties or patternProperties), following $ref, allOf, the matching oneOf/anyOf branches and
        if/then/else: a response schema must be complete, not merely not contradicted."""
        out = [] if out is None else out
        parts = self._applicable(schema, instance, [])
        if isinstance(instance, dict):
            declared, open_schemas = {}, []
            for part in parts:
                for k, v in part.get("properties", {}).items():
                    declared.setdefault(k, []).append(v)
                if part.get("additionalProperties", False) is not False:
                    open_schemas.append(part["additionalProperties"])
                if "patternProperties" in part:
                    open_schemas.append(True)
            for k, v in instance.items():
                pointer = path + "/" + str(k)
                if k in declared:
                    for sub in declared[k]:
                        self.undeclared(sub, v, pointer, out)
                elif open_schemas:
                    for sub in open_schemas:
                        self.undeclared(sub, v, pointer, out)
                else:
                    out.append(pointer)
        elif isinstance(instance, list):
            for part in parts:
                if "items" in part:
                    for i, v in enumerate(instance):
                        self.undeclared(part["items"], v, f"{path}/{i}", out)
        return out

    # ---- the check
    def check_request(self, method, path, content_type, body):
        """Returns an error text when a JSON request body breaks the operation's request schema, else None."""
        template, op = self.find(method, path)
        if op is None or body is None or not content_type:
            return None
        if content_type.split(";")[0].strip() != "application/json":
            return None
        media = self.deref(op.get("requestBody", {})).get("content", {}).get("application/json")
        if media is None:
            return None
        try:
            instance = json.loads(body)
        except (ValueError, UnicodeDecodeError, RecursionError):
            return "not JSON (or nested too deep to parse)"
        try:
            self._validate(media["schema"], instance, f"request body of {method.upper()} {template}")
        except ContractError as e:
            return str(e)
        return None

    def check(self, method, path, status, headers, body, request_content_type=None, request_body=None):
        """Raises ContractError when the exchange breaks the document. headers: lower-case keys."""
        self.checked += 1
        key = (method.upper(), path, status, tuple(sorted((k, v) for k, v in headers.items() if k in self._read_headers)),
               bytes(body or b""), request_content_type, bytes(request_body) if request_body is not None else None)
        if key in self._passed:
            return
        self._check(method, path, status, headers, body, request_content_type, request_body)
        self._passed.add(key)

    def _check(self, method, path, status, headers, body, request_content_type, request_body):
        if method.upper() == "OPTIONS":  # a CORS preflight: HTTP machinery (the info text), no operation
            if status == 204 and not body:
                return
            if status < 400:
                raise ContractError(f"OPTIONS {path}: a preflight answers 204 with no body or a problem, not {status}")
            self._validate(self.deref(self.doc["components"]["schemas"]["Problem"]), json.loads(body),
                           f"OPTIONS {path} -> {status} body")
            return
        template, op = self.find(method, path)
        where = f"{method.upper()} {path.split('?', 1)[0]} -> {status}"
        if op is None:
            if status not in ((405 if template else 404), 404):
                raise ContractError(f"{where}: no documented operation, yet not a 404/405")
            response = self.deref(self.doc["components"]["responses"]["Problem"])
        else:
            responses = op["responses"]
            response = responses.get(str(status)) or responses.get(status)
            if response is None and status >= 400:  # `default` covers problems only; a success is listed
                response = responses.get("default")
            if response is None:
                raise ContractError(f"{where}: status {status} not listed for {op['operationId']}")
            response = self.deref(response)
            invalid = self.check_request(method, path, request_content_type, request_body)
            if invalid and status < 400:
                raise ContractError(f"{where}: the server accepted a request the document forbids:\n{invalid}")
        self._check_headers(where, response, headers)
        content = response.get("content")
        ctype = headers.get("content-type", "").split(";")[0].strip().lower()
        if method.lower() == "head":
            if body:
                raise ContractError(f"{where}: a HEAD response has a body")
            return
        if not content:
            if body:
                raise ContractError(f"{where}: the document declares no content, the server sent {len(body)} bytes")
            return
        if ctype not in content:
            raise ContractError(f"{where}: Content-Type {ctype or '(none)'} not among {sorted(content)}")
        schema = content[ctype].get("schema")
        if schema is None:
            return
        if headers.get("content-encoding", "").lower() == "gzip":  # Accept-Encoding: gzip asked for it
            try:
                body = gzip.decompress(body)
            except (OSError, EOFError) as e:
                raise ContractError(f"{where}: Content-Encoding gzip, but the body is not gzip ({e})")
        if ctype.endswith("json"):
            try:
                instance = json.loads(body)
            except (ValueError, UnicodeDecodeError, RecursionError) as e:
                raise ContractError(f"{where}: {ctype} body is not JSON ({e})")
            self._validate(schema, instance, f"{where} body")
            extra = self.undeclared(schema, instance)
            if extra:
                raise ContractError(f"{where}: keys the document does not declare: {', '.join(extra[:8])}")
        else:
            try:
                body.decode("utf-8")
            except UnicodeDecodeError:
                raise ContractError(f"{where}: {ctype} body is not UTF-8 text")

    def _check_headers(self, where, response, headers):
        declared = {k.lower(): self.deref(v) for k, v in (response.get("headers") or {}).items()}
        for name in API_HEADERS:
            if name in headers and name not in declared:
                raise ContractError(f"{where}: header {name} sent but not declared for this response")
        for name, spec in declared.items():
            if spec.get("required") and name not in headers:
                raise ContractError(f"{where}: required header {name} missing")
            schema = spec.get("schema")
            if name in headers and schema and schema.get("type") == "string" and "pattern" in schema:
                if not re.search(schema["pattern"], headers[name]):
                    raise ContractError(f"{where}: header {name}: {headers[name]!r} does not match {schema['pattern']}")


_CONTRACT = None


def contract():
    """The process-wide Contract (the document parsed once)."""
    global _CONTRACT
    if _CONTRACT is None:
        _CONTRACT = Contract()
    return _CONTRACT
