"""Many REST requests with flat memory: the server's resident set size after a warm-up and after
REQUESTS more requests (/ik and /fk on one keep-alive connection, a bad request every 50, 20
fresh connections a burst) may grow by at most MARGIN_KIB (the 10^6-request figure is
bench/backend's job).

What it can see: a leak of MARGIN_KIB / (the requests counted) and more, 64 B per request at
the default 4000 (4,100 requests counted), so a 100 B/request leak fails it. The margin sits
well above the noise: without a leak the growth was 12-24 KiB over those 4,100 requests in
nine runs on the 2-core development machine (the test prints it: `ctest -R backend.memory
-V`). With a leak injected into the server (leak_shim.c: LEAK_BYTES bytes kept on every
sendmsg/send, about one per response), 100 B grew it by 488 KiB, 60 B by 356 KiB:

    gcc -O2 -shared -fPIC -o /tmp/leak_shim.so tests/backend/integration/leak_shim.c -ldl
    LD_PRELOAD=/tmp/leak_shim.so LEAK_BYTES=100 ctest --test-dir build -R backend.memory -V   # fails

IK6R_MEMORY_REQUESTS=40000 (40,820 requests counted) sees 6.4 B per request: without a leak it
grew by 16 KiB in one run, no more than over 4,100 (the allocator reuses its pages)."""
import os
import sys
import unittest

import requests

from harness import POSE, Server

REQUESTS = int(os.environ.get("IK6R_MEMORY_REQUESTS", "4000"))
MARGIN_KIB = 256


class Memory(unittest.TestCase):
    def test_rss_stays_flat(self):
        with Server() as server:
            http = requests.Session()
            body = {"pose": POSE}

            def burst(n):
                """n requests and the bad and fresh-connection ones among them: the number sent."""
                sent = 0
                for i in range(n):
                    path = "/api/v1/ik" if i % 2 == 0 else "/api/v1/fk"
                    payload = body if i % 2 == 0 else {"joint_state": {"position": [0, 1.2, 1.5, 0, 0.4, 0]}}
                    if i % 50 == 0:  # a bad request now and then
                        r = http.post(server.url(path), data=b'{"pose": NaN}',
                                      headers={"Content-Type": "application/json"}, timeout=30)
                        self.assertEqual(r.status_code, 400)
                        sent += 1
                    r = http.post(server.url(path), json=payload, timeout=30)
                    self.assertEqual(r.status_code, 200)
                    sent += 1
                if n:
                    # fresh connections too, not only keep-alive
                    for _ in range(20):
                        self.assertEqual(requests.get(server.url("/api/v1/info"), timeout=30).status_code, 200)
                        sent += 1
                return sent

            burst(REQUESTS // 4)
            before = server.rss_kib()
            sent = burst(REQUESTS)
            after = server.rss_kib()
            http.close()
            sees = MARGIN_KIB * 1024 / sent
            print("RSS %d -> %d KiB (%+d) over %d requests; the margin %d KiB sees a leak of %.0f B per request"
                  % (before, after, after - before, sent, MARGIN_KIB, sees), file=sys.stderr)
            self.assertLess(after - before, MARGIN_KIB, "RSS %d -> %d KiB over %d requests: more than %d KiB, a leak of "
                            "%.0f B per request or more" % (before, after, sent, MARGIN_KIB, sees))


if __name__ == "__main__":
    unittest.main()
