"""The OpenAPI document matches what the server does: every documented path and method is
called (with the documented example body where there is one) and answers with one of the
documented status codes; the replies carry the documented required fields."""
import unittest

import requests

from harness import ServerTestCase


class OpenApi(ServerTestCase):

    def resolve(self, doc, schema):
        while "$ref" in schema:
            schema = doc["components"]["schemas"][schema["$ref"].rsplit("/", 1)[1]]
        return schema

    def test_every_documented_operation(self):
        doc = requests.get(self.server.url("/api/v1/openapi.json"), timeout=30).json()
        self.assertTrue(doc["openapi"].startswith("3."))
        http = requests.Session()
        walked = 0
        # Control first, so that the operations needing it are reachable as documented.
        order = sorted(doc["paths"].items(), key=lambda kv: (kv[0] != "/api/v1/control/request", kv[0]))
        for path, item in order:
            for method, op in item.items():
                body = None
                if "requestBody" in op:
                    body = op["requestBody"]["content"]["application/json"]["example"]
                r = http.request(method.upper(), self.server.url(path), json=body, timeout=30)
                code = str(r.status_code)
                self.assertIn(code, op["responses"], "%s %s -> %s %s" % (method, path, code, r.text[:200]))
                content = op["responses"][code].get("content", {}).get("application/json")
                if content:
                    schema = self.resolve(doc, content["schema"])
                    reply = r.json()
                    for field in schema.get("required", []):
                        self.assertIn(field, reply, "%s %s: %s missing" % (method, path, field))
                walked += 1
        self.assertGreaterEqual(walked, 15)
        # And nothing the server answers is undocumented: a few routes that must not exist.
        for path in ("/api/v1/shutdown", "/api/v2/ik", "/api/v1/"):
            self.assertEqual(http.get(self.server.url(path), timeout=30).status_code, 404)
        http.close()


if __name__ == "__main__":
    unittest.main()
