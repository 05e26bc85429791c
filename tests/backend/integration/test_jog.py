"""The WebSocket `jog` op end to end (docs/protocol.md): the real server, the real arm driver,
the real mock board on a pty. A jog is a bounded increment from the commanded joints that takes
the same supervised path as `joints`; every assertion on motion is on what reached the serial
line (the mock board's --record file)."""
import asyncio
import json
import math
import time
import unittest

from harness import MockServerTestCase, changes, recv_op

JOINT_STEP = 0.01   # rad per message, well inside the 0.05 rad bound
PULSE = 2e-5        # rad: goals reach the line in whole motor pulses (H54: pi / 250,961)


def quat_rotate(q, v):
    """v rotated by the unit quaternion q = {x, y, z, w}."""
    x, y, z, w = q["x"], q["y"], q["z"], q["w"]
    # t = 2 q_vec x v; v' = v + w t + q_vec x t
    tx, ty, tz = 2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])
    return [v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz), v[2] + w * tz + (x * ty - y * tx)]


class Jog(MockServerTestCase):

    def fk(self, q):
        r = self.http.post(self.server.url("/api/v1/fk"), json={"joint_state": {"position": q}}, timeout=30)
        self.assertEqual(r.status_code, 200, r.text)
        return r.json()["pose"]

    async def jog(self, ws, seq, body, live=True):
        await ws.send(json.dumps(dict({"op": "jog", "id": seq, "seq": seq, "live": live}, **body)))
        return await recv_op(ws, "jog", id=seq)

    def test_controller_joint_jog_moves_the_arm_towards_it(self):
        start = self.state()["commanded"]["position"]
        delta = [JOINT_STEP, 0, 0, 0, 0, 0]

        async def go():
            async with self.connect() as ws:
                hello = await self.take_control_and_arm(ws)
                self.assertIn("jog", hello["capabilities"])
                last = None
                t0 = time.monotonic()
                seq = 0
                while time.monotonic() - t0 < 0.8:
                    seq += 1
                    r = await self.jog(ws, seq, {"joint_delta": {"name": hello["robot"]["joint_names"], "position": delta}})
                    self.assertTrue(r["accepted"], r)
                    self.assertEqual(r["seq"], seq)
                    self.assertEqual(r["error_code"]["name"], "SUCCESS")
                    for i in range(6):  # the target is the commanded joints plus the increment
                        self.assertAlmostEqual(r["joint_state"]["position"][i], r["from"]["position"][i] + delta[i], places=12)
                    last = r
                    await asyncio.sleep(0.02)
                # An old seq is ignored and named.
                await ws.send(json.dumps({"op": "jog", "id": "old", "seq": 1, "live": True,
                                          "joint_delta": {"position": delta}}))
                err = await recv_op(ws, "error", id="old")
                self.assertEqual(err["error"]["field"], "seq")
                await asyncio.sleep(0.4)  # stale: the arm holds
                st = self.state()
                self.assertEqual(st["mode"], "holding", st)
                self.assertIn("STALE_COMMAND", st["reasons"])
                return seq, last
        n, last = asyncio.run(asyncio.wait_for(go(), 60))
        moved = changes(self.server.goal_frames())
        self.assertGreater(len(moved), 10, "the arm should have followed the jogs")
        g = [q for _, q in moved]
        # Joint 1 goes up towards the last target, never past it; the other joints stay.
        self.assertGreater(g[-1][0] - start[0], 0.1, "joint 1 moved only %.3f rad in %d jogs" % (g[-1][0] - start[0], n))
        self.assertLessEqual(g[-1][0], last["joint_state"]["position"][0] + PULSE)
        for a, b in zip(g, g[1:]):
            self.assertGreaterEqual(b[0], a[0] - PULSE)
        for i in range(1, 6):
            self.assertLess(abs(g[-1][i] - start[i]), 1e-3, "joint %d moved" % (i + 1))

    def test_jog_stop_holds_at_once_without_a_stale_warning(self):
        async def go():
            async with self.connect() as ws:
                hello = await self.take_control_and_arm(ws)
                self.assertIn("jog_stop", hello["capabilities"])
                names = hello["robot"]["joint_names"]
                for seq in range(1, 16):
                    r = await self.jog(ws, seq, {"joint_delta": {"name": names, "position": [0.05, 0, 0, 0, 0, 0]}})
                    self.assertTrue(r["accepted"], r)
                    await asyncio.sleep(0.02)
                await ws.send(json.dumps({"op": "jog_stop", "id": "stop"}))
                ack = await recv_op(ws, "ack", id="stop")
                self.assertEqual(ack["of"], "jog_stop")
                await asyncio.sleep(0.1)  # the driver's last goals of the stream reach the line
                moved_at_stop = len(changes(self.server.goal_frames()))
                await asyncio.sleep(0.4)  # well past the stale timeout
                return moved_at_stop, self.state()
        moved_at_stop, st = asyncio.run(asyncio.wait_for(go(), 60))
        self.assertGreater(moved_at_stop, 5, "the jogs should have moved the arm")
        self.assertEqual(len(changes(self.server.goal_frames())), moved_at_stop, "a goal changed after jog_stop")
        self.assertEqual(st["mode"], "armed", st)
        self.assertNotIn("STALE_COMMAND", st["reasons"])

    def test_cartesian_jog_in_the_tool_frame(self):
        step = [0.005, 0, 0]  # along the tool's x axis (the approach axis of the paper's frame 6)

        async def go():
            async with self.connect() as ws:
                await self.take_control_and_arm(ws)
                replies = []
                t0 = time.monotonic()
                seq = 0
                while time.monotonic() - t0 < 0.8:
                    seq += 1
                    r = await self.jog(ws, seq, {"cartesian": {"linear": dict(zip("xyz", step))}, "frame": "tool"})
                    self.assertTrue(r["accepted"], r)
                    self.assertGreaterEqual(r["best_index"], 0)
                    replies.append(r)
                    await asyncio.sleep(0.02)
                return replies
        replies = asyncio.run(asyncio.wait_for(go(), 60))
        first = replies[0]
        # The first jog: the asked-for pose is FK(from) moved by R * step, and the IK target
        # reaches it.
        before = self.fk(first["from"]["position"])
        axis = quat_rotate(before["orientation"], step)
        for k, c in enumerate("xyz"):
            self.assertAlmostEqual(first["pose"]["position"][c], before["position"][c] + axis[k], places=9)
        reached = self.fk(first["joint_state"]["position"])
        for c in "xyz":
            self.assertAlmostEqual(reached["position"][c], first["pose"]["position"][c], places=9)
        # The increments add up: every target is on the line, at the same orientation.
        p0 = before["position"]
        unit = [v / 0.005 for v in axis]
        for r in replies:
            d = [r["pose"]["position"][c] - p0[c] for c in "xyz"]
            a = sum(x * u for x, u in zip(d, unit))
            self.assertLess(math.sqrt(max(0.0, sum(x * x for x in d) - a * a)), 1e-6, r["seq"])
            q0, q1 = first["pose"]["orientation"], r["pose"]["orientation"]
            self.assertGreater(abs(sum(q0[c] * q1[c] for c in "xyzw")), 1 - 1e-9, r["seq"])
        self.assertGreater(sum(1 for r in replies if not r["saturated"]), 5)
        # On the serial line: the flange moved along the tool axis. The targets lie on that
        # line and the supervisor scales all joints together (straight in joint space between
        # targets at most 20 mm apart), so the flange stays on it to well under a millimetre
        # (measured 0.0 mm; 12-15 mm when each joint was limited on its own).
        moved = changes(self.server.goal_frames())
        self.assertGreater(len(moved), 10)
        along, lateral = 0.0, 0.0
        for _, q in moved:
            p = self.fk(q)["position"]
            d = [p[c] - p0[c] for c in "xyz"]
            a = sum(x * u for x, u in zip(d, unit))
            along = max(along, a)
            lat = math.sqrt(max(0.0, sum(x * x for x in d) - a * a))
            lateral = max(lateral, lat)
        print("tool jog: %.1f mm along the axis, at most %.1f mm off it" % (along * 1e3, lateral * 1e3))
        self.assertGreater(along, 0.03)
        self.assertLess(lateral, 0.001)

    def test_observer_jog_is_refused(self):
        async def go():
            async with self.connect() as ctl, self.connect() as obs:
                await self.take_control_and_arm(ctl)
                await recv_op(obs, "hello")
                n_before = len(self.server.goal_frames())
                for seq, form in enumerate(({"joint_delta": {"position": [JOINT_STEP, 0, 0, 0, 0, 0]}},
                                            {"cartesian": {"linear": {"x": 0, "y": 0, "z": 0.005}}}), 1):
                    r = await self.jog(obs, seq, form)
                    self.assertFalse(r["accepted"])
                    self.assertEqual(r["refusal"]["code"], "not_controller", r)
                await asyncio.sleep(0.3)
                return n_before
        n_before = asyncio.run(asyncio.wait_for(go(), 60))
        self.assertEqual(len(self.server.goal_frames()), n_before)

    def test_bad_jogs_name_the_field_and_move_nothing(self):
        cases = [
            ({"joint_delta": {"position": [0.01, 0, 0, 0, 0, 0]}, "cartesian": {"linear": {"x": 0, "y": 0, "z": 0}}},
             "cartesian"),
            ({}, "joint_delta"),
            ({"joint_delta": {"position": [0.01, 0, 0]}}, "joint_delta.position"),
            ({"joint_delta": {"position": [0, 0, 0.2, 0, 0, 0]}}, "joint_delta.position[2]"),
            ({"joint_delta": {"position": [0, "0.01", 0, 0, 0, 0]}}, "joint_delta.position[1]"),
            ({"joint_delta": {"position": [0.01, 0, 0, 0, 0, 0]}, "frame": "tool"}, "frame"),
            ({"cartesian": {"linear": {"x": 0.02, "y": 0, "z": 0}}}, "cartesian.linear"),
            ({"cartesian": {"angular": {"x": 0, "y": 0, "z": 0.1}}}, "cartesian.angular"),
            ({"cartesian": {"linear": {"x": 0, "y": 0}}}, "cartesian.linear.z"),
            ({"cartesian": {"linear": {"x": 0, "y": 0, "z": 0.001}}, "frame": "world"}, "frame"),
            ({"joint_delta": {"position": [0.01, 0, 0, 0, 0, 0]}, "live": "yes"}, "live"),
            ({"joint_delta": {"position": [0.01, 0, 0, 0, 0, 0]}, "seq": 1.5}, "seq"),
        ]

        async def go():
            async with self.connect() as ws:
                await self.take_control_and_arm(ws)
                n_before = len(self.server.goal_frames())
                for i, (body, field) in enumerate(cases):
                    msg = dict({"op": "jog", "id": i, "live": True}, **body)
                    await ws.send(json.dumps(msg))
                    err = await recv_op(ws, "error", id=i)
                    self.assertEqual(err["error"]["field"], field, (body, err))
                # NaN and 1e400 do not survive JSON parsing: the whole message is refused.
                for i, text in enumerate(['{"op":"jog","id":100,"live":true,"joint_delta":{"position":[NaN,0,0,0,0,0]}}',
                                          '{"op":"jog","id":101,"live":true,"cartesian":{"linear":{"x":1e400,"y":0,"z":0}}}']):
                    await ws.send(text)
                    err = await recv_op(ws, "error")
                    self.assertEqual(err["error"]["field"], "body", err)
                # The session survives and a good jog still works.
                r = await self.jog(ws, 7, {"joint_delta": {"position": [0, 0, 0, 0, 0, 0]}})
                self.assertTrue(r["accepted"], r)
                await asyncio.sleep(0.3)
                return n_before
        n_before = asyncio.run(asyncio.wait_for(go(), 60))
        # A zero jog commands where the arm already is: not one goal frame since arming.
        self.assertEqual(self.server.goal_frames()[n_before:], [])

if __name__ == "__main__":
    unittest.main()
