"""HTTP abuse against the real server (docs/safety.md, fault matrix 3.2 V7-V9, 3.4): body and
header limits, Transfer-Encoding rules, slow and vanishing clients. After each, it still serves."""
import selectors
import socket
import time
import unittest

import requests

from harness import ServerTestCase, raw_http

IK = b'{"pose":{"position":{"x":0.6,"y":0.1,"z":0.4},"orientation":{"x":0,"y":0.7071068,"z":0,"w":0.7071068}}}'


class HttpLimits(ServerTestCase):

    def request(self, head, body=b""):
        return raw_http(self.server.port, head.replace("HOST", self.server.host).encode() + body)

    def assertServing(self):
        self.assertEqual(requests.get(self.server.url("/api/v1/info"), timeout=30).status_code, 200)
        self.assertTrue(self.server.alive())

    def test_a_valid_raw_request(self):
        status, _ = self.request("POST /api/v1/ik HTTP/1.1\r\nHost: HOST\r\nContent-Type: application/json\r\n"
                                 "Content-Length: %d\r\nConnection: close\r\n\r\n" % len(IK), IK)
        self.assertEqual(status, 200)

    def test_ten_megabyte_body(self):
        big = b"[" + b"0," * (5 * 1024 * 1024) + b"0]"
        status, _ = self.request("POST /api/v1/ik HTTP/1.1\r\nHost: HOST\r\nContent-Type: application/json\r\n"
                                 "Content-Length: %d\r\n\r\n" % len(big), big)
        self.assertEqual(status, 413)
        # Declared but never sent: refused from the header alone.
        status, _ = self.request("POST /api/v1/ik HTTP/1.1\r\nHost: HOST\r\nContent-Type: application/json\r\n"
                                 "Content-Length: 1000000000\r\n\r\n")
        self.assertEqual(status, 413)
        self.assertServing()

    def test_chunked_body_over_the_limit(self):
        chunk = b"10000\r\n" + b" " * 0x10000 + b"\r\n"
        status, _ = self.request("POST /api/v1/ik HTTP/1.1\r\nHost: HOST\r\nContent-Type: application/json\r\n"
                                 "Transfer-Encoding: chunked\r\n\r\n", chunk * 2 + b"0\r\n\r\n")
        self.assertIn(status, (413, None))
        self.assertServing()

    def test_chunked_within_the_limit_is_fine(self):
        body = b"%x\r\n" % len(IK) + IK + b"\r\n0\r\n\r\n"
        status, _ = self.request("POST /api/v1/ik HTTP/1.1\r\nHost: HOST\r\nContent-Type: application/json\r\n"
                                 "Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n", body)
        self.assertEqual(status, 200)

    def test_transfer_encoding_rules(self):
        cases = [
            "Transfer-Encoding: chunked\r\nContent-Length: %d\r\n" % len(IK),
            "Content-Length: %d\r\nTransfer-Encoding: chunked\r\n" % len(IK),
            "Transfer-Encoding: gzip\r\nContent-Length: %d\r\n" % len(IK),
            "Transfer-Encoding: gzip, chunked\r\n",
            "Content-Length: %d\r\nContent-Length: %d\r\n" % (len(IK), len(IK)),
        ]
        for extra in cases:
            status, _ = self.request("POST /api/v1/ik HTTP/1.1\r\nHost: HOST\r\nContent-Type: application/json\r\n"
                                     + extra + "\r\n", IK)
            self.assertEqual(status, 400, extra)
        status, _ = self.request("POST /api/v1/ik HTTP/1.0\r\nHost: HOST\r\nContent-Type: application/json\r\n"
                                 "Transfer-Encoding: chunked\r\n\r\n", b"0\r\n\r\n")
        self.assertEqual(status, 400)
        self.assertServing()

    def test_header_over_8k(self):
        status, _ = self.request("GET /api/v1/info HTTP/1.1\r\nHost: HOST\r\nX-Big: " + "a" * 9000 + "\r\n\r\n")
        self.assertEqual(status, 431)
        self.assertServing()

    def test_garbage_and_vanishing_clients(self):
        status, _ = self.request("NOT HTTP AT ALL\r\n\r\n")
        self.assertEqual(status, 400)
        for _ in range(20):  # half a request, then gone
            s = socket.create_connection(("127.0.0.1", self.server.port), timeout=10)
            s.sendall(b"POST /api/v1/ik HTTP/1.1\r\nHost: x\r\nContent-Length: 100\r\n\r\n{\"po")
            s.close()
        self.assertServing()

    def test_pipelined_requests(self):
        one = ("POST /api/v1/ik HTTP/1.1\r\nHost: HOST\r\nContent-Type: application/json\r\nContent-Length: %d\r\n\r\n"
               % len(IK)).replace("HOST", self.server.host).encode() + IK
        s = socket.create_connection(("127.0.0.1", self.server.port), timeout=30)
        s.sendall(one * 20 + b"GET /api/v1/info HTTP/1.1\r\nHost: " + self.server.host.encode() +
                  b"\r\nConnection: close\r\n\r\n")
        out = b""
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            chunk = s.recv(1 << 20)
            if not chunk:
                break
            out += chunk
        s.close()
        self.assertEqual(out.count(b"HTTP/1.1 200 OK"), 21)


class Deadlines(ServerTestCase):
    """With --read-timeout 1: a busy keep-alive connection lives on; a slow one is cut."""

    SERVER_ARGS = ("--read-timeout", "1")

    def test_busy_keep_alive_connection_outlives_the_deadline(self):
        s = socket.create_connection(("127.0.0.1", self.server.port), timeout=10)
        req = ("GET /api/v1/info HTTP/1.1\r\nHost: %s\r\n\r\n" % self.server.host).encode()
        t0 = time.monotonic()
        n = 0
        buf = b""
        try:
            while time.monotonic() - t0 < 2.5:
                s.sendall(req)
                while True:
                    if b"\r\n\r\n" in buf:
                        head, rest = buf.split(b"\r\n\r\n", 1)
                        cl = [h for h in head.split(b"\r\n") if h.lower().startswith(b"content-length")]
                        length = int(cl[0].split(b":")[1])
                        if len(rest) >= length:
                            buf = rest[length:]
                            break
                    chunk = s.recv(65536)
                    self.assertTrue(chunk, "closed after %.2f s and %d requests" % (time.monotonic() - t0, n))
                    buf += chunk
                n += 1
        finally:
            s.close()
        self.assertGreater(n, 10)

    def test_a_client_that_never_reads_is_cut_at_the_write_deadline(self):
        """Fault matrix L4 (HTTP): pipelined requests for a 17 KB document from a client that
        never reads. Once the socket buffers are full the server's write waits, and the 1 s
        write deadline closes the connection; the server does not queue the rest, and others
        are served meanwhile."""
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # no autotuning: buffers fill soon
        s.settimeout(10)
        s.connect(("127.0.0.1", self.server.port))
        req = ("GET /api/v1/openapi.json HTTP/1.1\r\nHost: %s\r\n\r\n" % self.server.host).encode()
        n = 600
        try:
            s.setblocking(False)
            sent, data = 0, req * n
            t0 = time.monotonic()
            while sent < len(data) and time.monotonic() - t0 < 5:
                try:
                    sent += s.send(data[sent:])
                except BlockingIOError:
                    time.sleep(0.01)
            time.sleep(3.0)  # never read: the server's write deadline (1 s) passes
            self.assertEqual(requests.get(self.server.url("/api/v1/info"), timeout=10).status_code, 200)
            s.settimeout(10)
            s.setblocking(True)
            got, closed = 0, False
            try:
                while True:
                    chunk = s.recv(1 << 20)
                    if not chunk:
                        closed = True
                        break
                    got += len(chunk)
            except ConnectionResetError:
                closed = True  # closed with our unread requests still queued: a reset
        finally:
            s.close()
        self.assertTrue(closed)
        self.assertLess(got, n * 17000 // 2, "the server kept writing to a client that does not read")
        self.assertTrue(self.server.alive())

    def test_slow_header_is_cut_at_the_deadline(self):
        s = socket.create_connection(("127.0.0.1", self.server.port), timeout=30)
        try:
            s.sendall(b"GET /api/v1/info HTTP/1.1\r\nHost: x")
            t0 = time.monotonic()
            self.assertEqual(s.recv(100), b"")  # closed by the server, no reply
            self.assertLess(time.monotonic() - t0, 20)
        finally:
            s.close()
        self.assertEqual(requests.get(self.server.url("/api/v1/info"), timeout=30).status_code, 200)

    def test_slowloris_200_connections_while_rest_keeps_working(self):
        """200 connections dribble a header one byte at a time (docs/safety.md, fault matrix L3):
        each is cut at the 1 s request deadline, without a reply, while another client's
        /api/v1/ik calls keep being answered."""
        head = ("GET /api/v1/info HTTP/1.1\r\nHost: %s\r\nUser-Agent: slowloris\r\nX-Slow: %s\r\n\r\n"
                % (self.server.host, "a" * 100)).encode()
        n, read_timeout = 200, 1.0
        sel = selectors.DefaultSelector()
        socks, sent, opened, closed = [], [0] * n, [0.0] * n, {}
        try:
            for i in range(n):
                s = socket.create_connection(("127.0.0.1", self.server.port), timeout=10)
                s.setblocking(False)
                opened[i] = time.monotonic()
                socks.append(s)
                sel.register(s, selectors.EVENT_READ, i)
            http = requests.Session()
            replies, worst, got = 0, 0.0, set()
            next_byte = 0.0
            deadline = time.monotonic() + read_timeout + 20
            while len(closed) < n and time.monotonic() < deadline:
                now = time.monotonic()
                if now >= next_byte:  # one more byte on every open connection, 10 times a second
                    for i, s in enumerate(socks):
                        if i in closed or sent[i] >= len(head) - 1:
                            continue
                        try:
                            sent[i] += s.send(head[sent[i]:sent[i] + 1])
                        except BlockingIOError:
                            pass
                        except OSError:
                            closed[i] = now
                            sel.unregister(s)
                    next_byte = now + 0.1
                for key, _ in sel.select(timeout=0):
                    i = key.data
                    try:
                        data = key.fileobj.recv(4096)
                    except BlockingIOError:
                        continue
                    except OSError:
                        data = b""
                    if data:
                        got.add(i)
                        continue
                    closed[i] = time.monotonic()
                    sel.unregister(key.fileobj)
                t = time.monotonic()
                r = http.post(self.server.url("/api/v1/ik"), data=IK, headers={"Content-Type": "application/json"},
                              timeout=30)
                self.assertEqual(r.status_code, 200)
                worst = max(worst, time.monotonic() - t)
                replies += 1
            http.close()
        finally:
            for s in socks:
                s.close()
            sel.close()
        lifetimes = sorted(closed[i] - opened[i] for i in closed)
        print("slowloris: %d of %d cut after %.2f-%.2f s (%d..%d header bytes sent), %d /ik replies meanwhile, "
              "slowest %.0f ms" % (len(closed), n, lifetimes[0] if lifetimes else -1, lifetimes[-1] if lifetimes else -1,
                                   min(sent), max(sent), replies, worst * 1e3))
        self.assertEqual(len(closed), n, "connections still open after %.0f s" % (read_timeout + 20))
        self.assertEqual(got, set(), "a slow connection got a reply")
        self.assertLess(max(sent), len(head) - 1)  # no header was ever complete
        self.assertGreaterEqual(lifetimes[0], read_timeout - 0.1)
        self.assertLess(lifetimes[-1], read_timeout + 2.0)  # L3: closed <= deadline + 2 s
        self.assertGreater(replies, 20)
        self.assertTrue(self.server.alive())



class ConnectionFlood(ServerTestCase):
    """Fault matrix L10: more idle TCP connections than the server's limit (512 ordinary slots,
    16 reserved). The e-stop still gets through at once, a WebSocket that was connected before
    keeps its state cadence, and the idle sockets are closed at the first-byte deadline (2 s),
    after which everyone is served again."""

    SERVER_ARGS = ("--state-rate", "50")

    def test_idle_flood_leaves_the_estop_reachable(self):
        import asyncio
        import threading
        import websockets
        from harness import recv_op

        gaps, stop = [], threading.Event()

        def watch_state():
            async def go():
                async with websockets.connect(self.server.ws_url, subprotocols=["ik6r.v1"], open_timeout=30) as ws:
                    await recv_op(ws, "hello")
                    await recv_op(ws, "state")
                    last = time.monotonic()
                    while not stop.is_set():
                        await recv_op(ws, "state", timeout=5)
                        now = time.monotonic()
                        gaps.append(now - last)
                        last = now
            asyncio.run(go())

        watcher = threading.Thread(target=watch_state, daemon=True)
        watcher.start()
        time.sleep(1.0)
        flood = []
        try:
            for _ in range(512 + 16 + 40):
                flood.append(socket.create_connection(("127.0.0.1", self.server.port), timeout=10))
            t0 = time.monotonic()
            latched, tries = None, 0
            while latched is None and time.monotonic() - t0 < 5:
                tries += 1
                try:
                    r = requests.post(self.server.url("/api/v1/estop"), timeout=2)
                    if r.status_code == 200:
                        latched = time.monotonic() - t0
                except requests.exceptions.ConnectionError:
                    time.sleep(0.05)
            self.assertIsNotNone(latched, "no e-stop got through in 5 s")
            self.assertLess(latched, 1.0, "e-stop after %.2f s and %d tries" % (latched, tries))
            # Anything else from a reserved slot is refused with a reason, not served.
            r = requests.get(self.server.url("/api/v1/info"), timeout=2)
            self.assertEqual(r.status_code, 503, r.text)
            self.assertEqual(r.json()["error"]["field"], "server")
            # The idle sockets are closed by the server at the first-byte deadline.
            open_after = 0
            time.sleep(2.6)
            for s in flood:
                s.setblocking(False)
                try:
                    open_after += s.recv(1) != b""
                except BlockingIOError:
                    open_after += 1
                except OSError:
                    pass
            self.assertEqual(open_after, 0, "idle sockets still open after the first-byte deadline")
            self.assertEqual(requests.get(self.server.url("/api/v1/info"), timeout=10).status_code, 200)
            self.assertTrue(requests.get(self.server.url("/api/v1/state"), timeout=10).json()["estop"])
        finally:
            for s in flood:
                s.close()
            stop.set()
            watcher.join(10)
        # The stream goes on through the flood (a loaded 2-core machine may delay this client's
        # own reading by a few hundred ms, so the bound is a stall, not the 20 ms cadence).
        self.assertGreater(len(gaps), 50)
        self.assertLess(max(gaps), 1.0, "the WebSocket's state stream stalled during the flood")


if __name__ == "__main__":
    unittest.main()
