"""WebSocket /ws against the real server: hello, target -> ik, the state stream, coalescing,
control and e-stop rules, bad frames, Origin, vanishing clients, 100 concurrent clients,
graceful shutdown with 1001."""
import asyncio
import json
import signal
import socket
import time
import unittest

import requests
import websockets

from harness import recv_op, ServerTestCase, POSE, Server

SUB = ["ik6r.v1"]


class WebSocket(ServerTestCase):
    SERVER_ARGS = ("--state-rate", "50")

    def run_async(self, coro):
        return asyncio.run(asyncio.wait_for(coro, 120))

    def connect(self, **kw):
        return websockets.connect(self.server.ws_url, subprotocols=SUB, max_size=2 ** 22, open_timeout=30, **kw)

    def assertServing(self):
        self.assertEqual(requests.get(self.server.url("/api/v1/info"), timeout=30).status_code, 200)

    def test_hello_target_ik_and_state(self):
        async def go():
            async with self.connect() as ws:
                self.assertEqual(ws.subprotocol, "ik6r.v1")
                hello = json.loads(await ws.recv())
                self.assertEqual(hello["op"], "hello")
                self.assertTrue(hello["session"].startswith("ws-"))
                self.assertEqual(hello["stale_timeout_s"], 0.15)
                # The numbers docs/protocol.md gives and the page's unit tests use (web/test).
                self.assertEqual(hello["jog_bounds"], {"linear_m": 0.01, "angular_rad": 0.05, "joint_rad": 0.05})
                self.assertEqual(len(hello["robot"]["joint_names"]), 6)
                await ws.send(json.dumps({"op": "target", "id": "t1", "seq": 1, "pose": POSE}))
                ik = await recv_op(ws, "ik")
                self.assertEqual(ik["id"], "t1")
                self.assertEqual(ik["seq"], 1)
                self.assertFalse(ik["accepted"])
                self.assertEqual(len(ik["solutions"]), 8)
                self.assertGreaterEqual(ik["best_index"], 0)
                seqs = []
                for _ in range(5):
                    st = await recv_op(ws, "state")
                    seqs.append(st["seq"])
                self.assertEqual(st["mode"], "disarmed")
                self.assertEqual(len(st["measured"]["position"]), 6)
                self.assertEqual(seqs, sorted(seqs))
                await ws.send(json.dumps({"op": "ping", "id": 9, "t0": 123.5}))
                pong = await recv_op(ws, "pong")
                self.assertEqual((pong["id"], pong["t0"]), (9, 123.5))
        self.run_async(go())

    def test_targets_are_coalesced_and_old_seq_ignored(self):
        async def go():
            async with self.connect() as ws:
                await recv_op(ws, "hello")
                burst = "".join([])  # noqa: the burst is sent without awaiting replies
                for seq in range(1, 31):
                    await ws.send(json.dumps({"op": "target", "seq": seq, "pose": POSE}))
                last = None
                deadline = time.monotonic() + 20
                while last is None or last["seq"] != 30:
                    self.assertLess(time.monotonic(), deadline)
                    last = await recv_op(ws, "ik")
                await ws.send(json.dumps({"op": "target", "id": "old", "seq": 5, "pose": POSE}))
                err = await recv_op(ws, "error")
                self.assertEqual((err["id"], err["error"]["field"]), ("old", "seq"))
        self.run_async(go())

    def test_bad_messages_get_errors_and_the_session_survives(self):
        async def go():
            async with self.connect() as ws:
                await recv_op(ws, "hello")
                cases = [
                    ('{"op": "target", "id": 1, "pose": NaN}', "body"),
                    ('not json', "body"),
                    ('{"op": "fly", "id": 2}', "op"),
                    ('{"id": 3}', "op"),
                    (json.dumps({"op": "target", "id": 4, "pose": {"position": POSE["position"],
                                                                  "orientation": {"x": 0, "y": 0, "z": 0, "w": 0.5}}}),
                     "pose.orientation"),
                    (json.dumps({"op": "joints", "id": 5, "joint_state": {"position": [0, 1, 2]}}), "joint_state.position"),
                    ('{"op":"target","pose":' + "[" * 1000 + "]" * 1000 + "}", "body"),
                    # Unknown keys are errors naming them, at any depth (fault matrix V6).
                    (json.dumps({"op": "target", "id": 6, "pose": POSE, "sead": {"position": [0] * 6}}), "sead"),
                    (json.dumps({"op": "target", "id": 7, "pose": dict(POSE, frame="tool")}), "pose.frame"),
                    (json.dumps({"op": "joints", "id": 8, "joint_state": {"positions": [0] * 6}}),
                     "joint_state.positions"),
                    (json.dumps({"op": "arm", "id": 9, "force": True}), "force"),
                    # Integers out of range are errors, never wrapped (4294967299 was branch 3).
                    (json.dumps({"op": "target", "id": 10, "pose": POSE, "branch": 4294967299}), "branch"),
                    (json.dumps({"op": "target", "id": 11, "pose": POSE, "seq": 2 ** 63 - 1}), "seq"),
                    ('{"op": "target", "id": 12, "live": false, "pose": %s, "live": true}' % json.dumps(POSE), "live"),
                    # W6: no client clock is read; a time stamp is an unknown field, not a hint.
                    (json.dumps({"op": "target", "id": 13, "pose": POSE, "t": time.time() - 3600}), "t"),
                    (json.dumps({"op": "joints", "id": 14, "joint_state": {"position": [0] * 6,
                                                                          "header": {"stamp": -1}}, "stamp": 0}), "stamp"),
                ]
                for text, field in cases:
                    await ws.send(text)
                    err = await recv_op(ws, "error")
                    self.assertTrue(err["error"]["field"].startswith(field), (text[:60], err))
                await ws.send(b"\x00\x01binary")
                err = await recv_op(ws, "error")
                self.assertEqual(err["error"]["field"], "frame")
                await ws.send(json.dumps({"op": "target", "id": "ok", "pose": POSE}))
                self.assertEqual((await recv_op(ws, "ik"))["id"], "ok")
                # An e-stop acts whatever else its message holds.
                await ws.send(json.dumps({"op": "estop", "id": "stop", "reason": "test"}))
                ack = await recv_op(ws, "ack")
                self.assertEqual((ack["id"], ack["estop"]), ("stop", True))
                # Leave the shared server as found: the e-stop reset, control released.
                await ws.send(json.dumps({"op": "request_control", "id": "c"}))
                self.assertTrue((await recv_op(ws, "control", id="c"))["you"])
                await ws.send(json.dumps({"op": "estop_reset", "id": "r"}))
                self.assertFalse((await recv_op(ws, "ack", id="r"))["estop"])
                await ws.send(json.dumps({"op": "release_control", "id": "rel"}))
                await recv_op(ws, "control", id="rel")
        self.run_async(go())

    def test_any_client_text_leaves_the_server_serving(self):
        # One 2-byte frame ("é") from an observer once aborted the server (the parse error
        # quoted half a character and the error reply failed to serialise).
        async def go():
            async with self.connect() as other, self.connect() as ws:
                await recv_op(other, "hello")
                await recv_op(ws, "hello")
                for text in ("é", "\u00e9\u00e9\u00e9", '{"op": "target", "id": "é", "pose": tru\u00e9', "€",
                             '{"op":"ping","id":1,"id":2}'):
                    await ws.send(text)
                    err = await recv_op(ws, "error")
                    self.assertIn(err["error"]["field"], ("body", "id"), (text, err))
                await ws.send(json.dumps({"op": "ping", "id": "still"}))
                self.assertEqual((await recv_op(ws, "pong"))["id"], "still")
                await other.send(json.dumps({"op": "ping", "id": "other"}))
                self.assertEqual((await recv_op(other, "pong"))["id"], "other")
            self.assertServing()
            state = requests.get(self.server.url("/api/v1/state"), timeout=30).json()
            self.assertEqual(state["counters"]["internal_errors"], 0)
        self.run_async(go())

    def test_oversized_message_closes_with_1009(self):
        async def go():
            async with self.connect() as ws:
                await recv_op(ws, "hello")
                await ws.send("x" * (65 * 1024))
                with self.assertRaises(websockets.ConnectionClosed) as cm:
                    while True:
                        await asyncio.wait_for(ws.recv(), 20)
                self.assertEqual(cm.exception.code, 1009)
        self.run_async(go())
        self.assertServing()

    def test_foreign_origin_is_refused(self):
        async def go():
            with self.assertRaises(websockets.InvalidStatusCode) as cm:
                async with websockets.connect(self.server.ws_url, subprotocols=SUB, origin="http://evil.example",
                                              open_timeout=30):
                    pass
            self.assertEqual(cm.exception.status_code, 403)
            async with websockets.connect(self.server.ws_url, subprotocols=SUB,
                                          origin="http://127.0.0.1:%d" % self.server.port, open_timeout=30) as ws:
                await recv_op(ws, "hello")
        self.run_async(go())

    def test_control_and_estop_from_an_observer(self):
        async def go():
            async with self.connect() as a, self.connect() as b:
                ha = await recv_op(a, "hello")
                await recv_op(b, "hello")
                await a.send(json.dumps({"op": "request_control", "id": 1}))
                c = await recv_op(a, "control")
                while not c["you"]:
                    c = await recv_op(a, "control")
                self.assertEqual(c["owner"], ha["session"])
                await b.send(json.dumps({"op": "request_control", "id": 2}))
                c = await recv_op(b, "control")
                while c.get("id") != 2:
                    c = await recv_op(b, "control")
                self.assertFalse(c["you"])
                self.assertEqual(c["owner"], ha["session"])
                # The observer's live target is refused; its e-stop latches for everyone.
                await b.send(json.dumps({"op": "target", "id": "b", "pose": POSE, "live": True}))
                ik = await recv_op(b, "ik")
                self.assertFalse(ik["accepted"])
                self.assertEqual(ik["refusal"]["code"], "not_controller")
                await b.send(json.dumps({"op": "estop", "id": "stop"}))
                self.assertEqual((await recv_op(b, "ack"))["of"], "estop")
                w = await recv_op(a, "warning")
                self.assertEqual(w["code"], "ESTOP")
                st = await recv_op(a, "state")
                while not st["estop"]:
                    st = await recv_op(a, "state")
                self.assertEqual(st["mode"], "estop")
                self.assertTrue(st["you_control"])
                await b.send(json.dumps({"op": "estop_reset", "id": "r"}))
                err = await recv_op(b, "error")
                self.assertEqual(err["error"]["code"], "not_controller")
                await a.send(json.dumps({"op": "estop_reset", "id": "r"}))
                self.assertEqual((await recv_op(a, "ack"))["estop"], False)
                await a.send(json.dumps({"op": "release_control"}))
        self.run_async(go())

    def test_named_clients_and_a_handover(self):
        async def go():
            async with self.connect() as a, self.connect() as b:
                await recv_op(a, "hello")
                hb = await recv_op(b, "hello")
                await a.send(json.dumps({"op": "identify", "id": "n", "name": "Ada"}))
                self.assertEqual((await recv_op(a, "ack", id="n"))["name"], "Ada")
                await b.send(json.dumps({"op": "identify", "id": "n", "name": "Bea"}))
                await recv_op(b, "ack", id="n")
                await a.send(json.dumps({"op": "request_control", "id": "c"}))
                self.assertTrue((await recv_op(a, "control", id="c"))["you"])
                # The observer sees who holds control by name, and asks for it.
                await b.send(json.dumps({"op": "request_control", "id": "c"}))
                c = await recv_op(b, "control", id="c")
                self.assertEqual((c["you"], c["owner_name"]), (False, "Ada"))
                await b.send(json.dumps({"op": "request_handover", "id": "h"}))
                pending = await recv_op(b, "ack", id="h")
                self.assertTrue(pending["pending"])
                self.assertGreater(pending["expires_in_s"], 5)
                st = await recv_op(a, "state")
                while st["handover"] is None:
                    st = await recv_op(a, "state")
                self.assertEqual((st["handover"]["from"], st["handover"]["name"], st["controller_name"]),
                                 (hb["session"], "Bea", "Ada"))
                await a.send(json.dumps({"op": "handover", "id": "yes", "accept": True}))
                self.assertTrue((await recv_op(a, "ack", id="yes"))["accept"])
                deadline = time.monotonic() + 20
                while True:
                    c = await recv_op(b, "control")
                    if c["you"]:
                        break
                    self.assertLess(time.monotonic(), deadline)
                self.assertEqual(c["owner_name"], "Bea")
                await b.send(json.dumps({"op": "identify", "id": "bad", "name": "x" * 41}))
                self.assertEqual((await recv_op(b, "error", id="bad"))["error"]["field"], "name")
                await b.send(json.dumps({"op": "release_control"}))
        self.run_async(go())

    def test_controller_vanishing_releases_control(self):
        async def go():
            ws = await self.connect()
            await recv_op(ws, "hello")
            await ws.send(json.dumps({"op": "request_control"}))
            await recv_op(ws, "control")
            ws.transport.abort()  # no close frame, no FIN handshake: gone mid-stream
            deadline = time.monotonic() + 20
            while requests.get(self.server.url("/api/v1/state"), timeout=30).json()["controller"] is not None:
                self.assertLess(time.monotonic(), deadline)
                await asyncio.sleep(0.05)
        self.run_async(go())
        self.assertServing()

    def test_half_a_frame_then_gone(self):
        async def go():
            ws = await self.connect()
            await recv_op(ws, "hello")
            # A text frame header announcing 100 bytes, 10 of them sent, then the socket dies.
            ws.transport.write(bytes([0x81, 0x80 | 100, 1, 2, 3, 4]) + b"x" * 10)
            ws.transport.abort()
        self.run_async(go())
        self.assertServing()

    def test_hundred_concurrent_clients(self):
        async def client(i):
            async with self.connect() as ws:
                await recv_op(ws, "hello", timeout=60)
                await ws.send(json.dumps({"op": "request_control", "id": i}))
                control = await recv_op(ws, "control", timeout=60, id=i)
                await ws.send(json.dumps({"op": "target", "id": i, "pose": POSE, "live": True}))
                ik = await recv_op(ws, "ik", timeout=60)
                st = await recv_op(ws, "state", timeout=60)
                granted.append(control["you"])
                # Everyone but the holder is refused as an observer (fault matrix L2).
                # (The holder keeps control until it leaves: a release here would let a
                # client still connecting take it, and count twice.)
                if not control["you"]:
                    refused.append(ik["refusal"]["code"] == "not_controller")
                return ik["id"] == i and st["op"] == "state"

        granted, refused = [], []

        async def go():
            results = await asyncio.gather(*[client(i) for i in range(100)])
            self.assertEqual(sum(results), 100)
            self.assertEqual(sum(granted), 1, "exactly one client holds control")
            self.assertEqual((len(refused), all(refused)), (99, True))
        self.run_async(go())
        self.assertServing()


class Shutdown(unittest.TestCase):
    def test_sigterm_closes_websockets_with_1001(self):
        server = Server()
        try:
            async def go():
                async with websockets.connect(server.ws_url, subprotocols=SUB, open_timeout=30) as ws:
                    await recv_op(ws, "hello")
                    server.proc.send_signal(signal.SIGTERM)
                    with self.assertRaises(websockets.ConnectionClosed) as cm:
                        while True:
                            await asyncio.wait_for(ws.recv(), 20)
                    self.assertEqual(cm.exception.code, 1001)
            asyncio.run(asyncio.wait_for(go(), 60))
            self.assertEqual(server.proc.wait(20), 0)
        finally:
            server.close()


class Token(unittest.TestCase):
    def test_off_loopback_a_token_is_generated_and_same_origin_is_allowed(self):
        server = Server("--bind", "0.0.0.0")
        try:
            self.assertEqual(requests.get(server.url("/api/v1/info").replace("0.0.0.0", "127.0.0.1"), timeout=30).status_code, 401)
            # The token is printed on the second stdout line.
            line = server.next_line()
            self.assertTrue(line.startswith("token: "), line)
            token = line.split()[1]
            url = "http://127.0.0.1:%d/api/v1/estop" % server.port
            auth = {"Authorization": "Bearer " + token}
            lan = {"Host": "robot.lan:%d" % server.port}
            r = requests.post(url, headers=dict(auth, **lan, Origin="http://robot.lan:%d" % server.port), timeout=30)
            self.assertEqual(r.status_code, 200)
            r = requests.post(url, headers=dict(auth, **lan, Origin="http://evil.example"), timeout=30)
            self.assertEqual(r.status_code, 403)
        finally:
            server.close()

    def test_token_required_when_given(self):
        server = Server("--token", "s3cret")
        try:
            self.assertEqual(requests.get(server.url("/api/v1/info"), timeout=30).status_code, 401)
            self.assertEqual(requests.get(server.url("/api/v1/info"), headers={"Authorization": "Bearer s3cret"},
                                          timeout=30).status_code, 200)
            self.assertEqual(requests.get(server.url("/api/v1/openapi.json"), timeout=30).status_code, 200)

            async def go():
                with self.assertRaises(websockets.InvalidStatusCode) as cm:
                    async with websockets.connect(server.ws_url, subprotocols=SUB, open_timeout=30):
                        pass
                self.assertEqual(cm.exception.status_code, 401)
                async with websockets.connect(server.ws_url, subprotocols=SUB + ["ik6r.token.s3cret"],
                                              open_timeout=30) as ws:
                    self.assertEqual(ws.subprotocol, "ik6r.v1")
                    await recv_op(ws, "hello")
            asyncio.run(asyncio.wait_for(go(), 60))
        finally:
            server.close()


if __name__ == "__main__":
    unittest.main()
