"""Many REST requests with flat memory: resident set size after a warm-up and after many more
requests stays within a small margin (the 10^6-request figure is bench/backend's job)."""
import os
import unittest

import requests

from harness import POSE, Server

REQUESTS = int(os.environ.get("IK6R_MEMORY_REQUESTS", "4000"))


class Memory(unittest.TestCase):
    def test_rss_stays_flat(self):
        with Server() as server:
            http = requests.Session()
            body = {"pose": POSE}

            def burst(n):
                for i in range(n):
                    path = "/api/v1/ik" if i % 2 == 0 else "/api/v1/fk"
                    payload = body if i % 2 == 0 else {"joint_state": {"position": [0, 1.2, 1.5, 0, 0.4, 0]}}
                    if i % 50 == 0:  # a bad request now and then
                        r = http.post(server.url(path), data=b'{"pose": NaN}',
                                      headers={"Content-Type": "application/json"}, timeout=30)
                        self.assertEqual(r.status_code, 400)
                    r = http.post(server.url(path), json=payload, timeout=30)
                    self.assertEqual(r.status_code, 200)
                if n:
                    # fresh connections too, not only keep-alive
                    for _ in range(20):
                        self.assertEqual(requests.get(server.url("/api/v1/info"), timeout=30).status_code, 200)

            burst(REQUESTS // 4)
            before = server.rss_kib()
            burst(REQUESTS)
            after = server.rss_kib()
            http.close()
            # Allocator noise is a few hundred KiB, so the margin is 1 MiB (or 5 % of the RSS): over
            # REQUESTS requests that catches a leak of margin / REQUESTS bytes per request and more
            # (about 260 B at the default 4000; IK6R_MEMORY_REQUESTS=40000 sees 26 B).
            margin = max(1024, before // 20)
            self.assertLess(after - before, margin, "RSS %d -> %d KiB over %d requests (this run sees a leak of %d B per "
                            "request and more)" % (before, after, REQUESTS, margin * 1024 // REQUESTS))


if __name__ == "__main__":
    unittest.main()
