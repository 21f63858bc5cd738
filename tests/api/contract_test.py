"""The contract check itself (openapi_contract.py, which every API test's exchange passes through): real exchanges
with the seed-study server pass it, and each deliberately broken copy of one (a body shape, a status, a content type,
a header, an accepted forbidden request) fails it with the rule it breaks.

Usage: contract_test.py --binary PATH/fieldtune --data tests/data
"""
import copy
import json
import unittest

from fieldtune_server import start_demo, run_unittests
from openapi_contract import ContractError, contract

ARGS = None


class ContractTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server, cls.sid = start_demo(ARGS.binary, ARGS.data)
        cls.server.check_contract = False  # the exchanges are checked (and broken) by hand here

    @classmethod
    def tearDownClass(cls):
        cls.assertEqual = None
        code = cls.server.stop()
        assert code == 0, code

    def exchange(self, method, path, body=None, **kw):
        status, headers, out = self.server.request(method, path, body, **kw)
        return {"method": method, "path": "/api/v1" + path, "status": status, "headers": headers, "body": out,
                "request_content_type": "application/json" if body is not None else None,
                "request_body": json.dumps(body).encode() if body is not None else None}

    def check(self, ex):
        contract().check(ex["method"], ex["path"], ex["status"], ex["headers"], ex["body"],
                         request_content_type=ex["request_content_type"], request_body=ex["request_body"])

    def broken(self, ex, what, rule, body=None, **changes):
        bad = copy.deepcopy(ex)
        if body is not None:
            bad["body"] = json.dumps(body).encode()
        bad.update(changes)
        with self.assertRaises(ContractError) as caught:
            self.check(bad)
        message = str(caught.exception)
        self.assertIn(rule, message, message)
        print(f"  broken {what}: {message.splitlines()[0][:150]}")

    def test_real_exchanges_pass_and_broken_copies_fail(self):
        sid = self.sid
        optimum = self.exchange("GET", f"/studies/{sid}/optimum", role="read")
        model = self.exchange("GET", f"/studies/{sid}/model", role="read")
        study = self.exchange("GET", f"/studies/{sid}", role="read")
        trial = self.exchange("POST", f"/studies/{sid}/trials",
                              {"run_id": 1, "responses": {"success": 57}, "client_id": "contract-1"}, role="field")
        for ex in (optimum, model, study, trial):
            self.check(ex)  # the real answers keep the document
        self.assertEqual(trial["status"], 201)
        print(f"  4 real exchanges pass ({contract().checked} checked)")

        o = json.loads(optimum["body"])
        self.assertTrue(o["desirability"]["solutions"][0]["responses"])
        del o["desirability"]["solutions"][0]["responses"][0]["predicted"]
        self.broken(optimum, "optimum solution response without predicted", "'predicted' is a required property",
                    body=o)
        m = json.loads(model["body"])
        m["coefficients"][0]["estimate"] = str(m["coefficients"][0]["estimate"])
        self.broken(model, "model coefficient as a string", "/coefficients/0/estimate", body=m)
        m = json.loads(model["body"])
        m["r_squared"] = 0.9
        self.broken(model, "model with an undeclared key", "does not match", body=m)
        t = json.loads(trial["body"])
        t["version"] = "1"
        self.broken(trial, "trial version as a string", "/version", body=t)
        self.broken(study, "status not listed", "status 202 not listed", status=202)
        self.broken(model, "wrong content type", "Content-Type text/plain",
                    headers=dict(model["headers"], **{"content-type": "text/plain"}))
        self.broken(study, "undeclared header", "header idempotent-replayed sent but not declared",
                    headers=dict(study["headers"], **{"idempotent-replayed": "true"}))
        headers = dict(trial["headers"])
        del headers["location"]
        self.broken(trial, "created trial without Location", "required header location missing", headers=headers)
        self.broken(trial, "a forbidden request accepted", "the server accepted a request the document forbids",
                    request_body=json.dumps({"run_id": 1, "responses": {"success": 57}, "colour": "red"}).encode())
        self.broken(study, "an undocumented path answered", "no documented operation", path="/api/v1/nowhere")


if __name__ == "__main__":
    run_unittests(globals(), required=("data",))
