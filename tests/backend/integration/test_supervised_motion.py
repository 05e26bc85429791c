"""The supervisor end to end: the real server, the real arm driver, the real mock board on a
pty. Every assertion is on what reached the serial line (the mock board's --record file)."""
import asyncio
import json
import time
import unittest

from harness import CYCLE_S, STALE_S, MockServerTestCase, bursts, changes, goals, recv_op, take_control_and_arm, wait_for


class SupervisedMotion(MockServerTestCase):
    async def stream(self, ws, start, seconds, rate_hz=50.0, speed=0.3):
        """Live joint targets ramping joint 1 at `speed` rad/s; returns the time of the last send."""
        t0 = time.monotonic()
        last = t0
        while time.monotonic() - t0 < seconds:
            q = list(start)
            q[0] += speed * (time.monotonic() - t0)
            await ws.send(json.dumps({"op": "joints", "joint_state": {"position": q}, "live": True}))
            last = time.monotonic()
            await asyncio.sleep(1.0 / rate_hz)
        return last

    def test_disarmed_sends_no_goal_frames(self):
        start = self.state()["measured"]["position"]

        async def go():
            async with self.connect() as ws:
                await recv_op(ws, "hello")
                await ws.send(json.dumps({"op": "request_control"}))
                await recv_op(ws, "control")
                t0 = time.monotonic()
                while time.monotonic() - t0 < 0.5:
                    q = list(start)
                    q[0] += 0.1
                    await ws.send(json.dumps({"op": "joints", "id": 1, "joint_state": {"position": q}, "live": True}))
                    reply = await recv_op(ws, "joints")
                    self.assertFalse(reply["accepted"])
                    self.assertEqual(reply["refusal"]["code"], "disarmed")
                    await asyncio.sleep(0.02)
        asyncio.run(asyncio.wait_for(go(), 60))
        r = self.http.post(self.server.url("/api/v1/move"), json={"joint_state": {"position": start}}, timeout=30)
        self.assertEqual(r.status_code, 409)
        time.sleep(0.3)
        self.assertEqual(self.server.goal_frames(), [])
        self.assertEqual(self.state()["mode"], "disarmed")

    def test_streaming_respects_the_speed_limits_and_holds_when_stale(self):
        start = self.state()["measured"]["position"]
        vmax = self.info["limits"]["max_velocity"]

        async def go():
            async with self.connect() as ws:
                await self.take_control_and_arm(ws)
                last_send = await self.stream(ws, start, 0.8)
                # Keep the socket open and silent: the stream is stale, not gone.
                await asyncio.sleep(1.0)
                st = self.state()
                self.assertEqual(st["mode"], "holding", st)
                self.assertIn("STALE_COMMAND", st["reasons"], st)
                return last_send
        last_send = asyncio.run(asyncio.wait_for(go(), 60))
        offset = self.mock_offset()
        frames = self.server.goal_frames()
        moved = changes(frames)
        self.assertGreater(len(moved), 10, "the arm should have followed the stream")
        last_change = moved[-1][0] + offset
        hold_after = last_change - last_send
        # Hold within the stale timeout plus one supervisor cycle, one driver cycle, and a
        # margin for scheduling on a loaded machine.
        self.assertLess(hold_after, STALE_S + 2 * CYCLE_S + 0.05, "last goal change %.3f s after the last target" % hold_after)
        # Per frame, no joint moves more than the driver's own step bound; over the whole move
        # no joint is faster than its limit.
        g = goals(frames)
        for a, b in zip(g, g[1:]):
            for i in range(6):
                self.assertLessEqual(abs(b[i] - a[i]), 0.05 + 1e-9)
        t_span = moved[-1][0] - moved[0][0]
        for i in range(6):
            self.assertLessEqual(abs(moved[-1][1][i] - moved[0][1][i]), vmax[i] * t_span * 1.1 + 1e-6)

    def test_estop_from_an_observer_latches(self):
        start = self.state()["measured"]["position"]

        async def go():
            async with self.connect() as ctl, self.connect() as obs:
                await self.take_control_and_arm(ctl)
                await recv_op(obs, "hello")

                async def estop_later():
                    await asyncio.sleep(0.4)
                    await obs.send(json.dumps({"op": "estop", "id": "e"}))
                    await recv_op(obs, "ack")
                    return time.monotonic()
                stopper = asyncio.ensure_future(estop_later())
                await self.stream(ctl, start, 0.8)
                t_estop = await stopper
                # The controller's targets are refused now.
                q = list(start)
                await ctl.send(json.dumps({"op": "joints", "id": "x", "joint_state": {"position": q}, "live": True}))
                reply = await recv_op(ctl, "joints", id="x")
                self.assertFalse(reply["accepted"])
                self.assertEqual(reply["refusal"]["code"], "estopped")
                await asyncio.sleep(0.3)
                return t_estop
        t_estop = asyncio.run(asyncio.wait_for(go(), 60))
        offset = self.mock_offset()
        moved = changes(self.server.goal_frames())
        self.assertTrue(moved)
        # The e-stop holds: goal := present. At most one hold frame after the ack.
        after = [t + offset for t, _ in moved if t + offset > t_estop + 2 * CYCLE_S]
        self.assertLessEqual(len(bursts(after)), 1, after)
        st = self.state()
        self.assertEqual(st["mode"], "estop")
        self.assertTrue(st["estop"])
        self.assertFalse(st["armed"])

    def test_link_loss_holds_and_never_resumes_by_itself(self):
        start = self.state()["measured"]["position"]

        async def go():
            async with self.connect() as ws:
                await self.take_control_and_arm(ws)
                await self.stream(ws, start, 0.3)
                self.assertEqual(self.server.mock_command("unplug").split()[0], "ok")
                wait_for(lambda: self.state()["mode"] == "holding", 20, what="hold on link loss")
                self.assertEqual(self.server.mock_command("plug").split()[0], "ok")
                wait_for(lambda: self.state()["link"]["state"] == "connected", 30, what="reconnect")
                n_before = len(changes(self.server.goal_frames()))
                # Targets keep coming, but nothing moves until the operator arms again.
                t0 = time.monotonic()
                while time.monotonic() - t0 < 0.5:
                    q = list(start)
                    q[0] += 0.02
                    await ws.send(json.dumps({"op": "joints", "id": "after", "joint_state": {"position": q}, "live": True}))
                    reply = await recv_op(ws, "joints", id="after")
                    self.assertFalse(reply["accepted"])
                    await asyncio.sleep(0.02)
                self.assertEqual(len(changes(self.server.goal_frames())), n_before)
                st = self.state()
                self.assertFalse(st["armed"])
                self.assertIn("LINK_LOST", st["reasons"])
        asyncio.run(asyncio.wait_for(go(), 90))

    def test_one_clock_no_frame_steps_more_than_one_bounded_step(self):
        """One motion clock: joint 6 streamed at its full speed for 2 s. With two unsynchronised
        clocks (supervisor ticks and bus cycles) some frames carried two supervisor steps
        (2 x v_max x 10 ms). Now each frame is one step for its own dt, capped at 1.5 bus
        periods: no frame on the line moves joint 6 more than v_max x 1.5 x the slowest bus
        period seen (plus one encoder pulse)."""
        start = self.state()["measured"]["position"]
        vmax6 = self.info["limits"]["max_velocity"][5]
        rates = []

        async def go():
            async with self.connect() as ws:
                await self.take_control_and_arm(ws)
                t0 = time.monotonic()
                while time.monotonic() - t0 < 2.0:
                    q = list(start)
                    q[5] += vmax6 * (time.monotonic() - t0)
                    await ws.send(json.dumps({"op": "joints", "joint_state": {"position": q}, "live": True}))
                    if len(rates) < 40:
                        rates.append(self.state()["link"]["cycle_rate_hz"])
                    await asyncio.sleep(0.02)
        asyncio.run(asyncio.wait_for(go(), 60))
        frames = [(f["t"], f["goal_rad"]["6"]) for f in self.server.goal_frames()]
        slowest = min([r for r in rates if r > 1] or [100.0])
        bound = vmax6 * 1.5 / min(slowest, 100.0) + 2 * 3.1416 / 303750
        steps = [abs(b[1] - a[1]) for a, b in zip(frames, frames[1:])]
        over = [s for s in steps if s > bound]
        self.assertEqual(over, [], "frames over %.4f rad (slowest bus rate %.0f Hz)" % (bound, slowest))
        self.assertGreater(len(frames), 50)
        self.assertGreater(max(steps), 0.5 * vmax6 * 0.01, "joint 6 should have moved at speed")

    def test_sigterm_while_streaming_holds_then_exits(self):
        """Fault matrix L9: SIGTERM while a live stream moves the arm: the arm holds first (at
        most one goal frame after the signal), every WebSocket closes with 1001, the server
        exits 0 within 2 s."""
        import signal
        import websockets
        start = self.state()["measured"]["position"]

        async def go():
            async with self.connect() as ws:
                await self.take_control_and_arm(ws)

                async def stop_later():
                    await asyncio.sleep(0.4)
                    self.server.proc.send_signal(signal.SIGTERM)
                    return time.monotonic()
                stopper = asyncio.ensure_future(stop_later())
                code = None
                try:
                    await self.stream(ws, start, 1.5)
                    while True:
                        await asyncio.wait_for(ws.recv(), 10)
                except websockets.ConnectionClosed as e:
                    code = e.code if e.rcvd is not None else None
                return await stopper, code
        offset = self.mock_offset()
        t_sig, code = asyncio.run(asyncio.wait_for(go(), 60))
        self.assertEqual(code, 1001)
        rc = self.server.proc.wait(10)
        t_exit = time.monotonic()
        self.assertEqual(rc, 0)
        self.assertLess(t_exit - t_sig, 2.0)
        moved = changes(self.server.goal_frames())
        self.assertGreater(len(moved), 5, "the arm should have followed before the signal")
        after = [t + offset for t, _ in moved if t + offset > t_sig + 2 * CYCLE_S]
        self.assertLessEqual(len(bursts(after)), 1, after)

    def test_dead_man_release_holds_within_a_cycle(self):
        """Fault matrix W8: the controller streams while holding its enable, refreshed with
        every target; `enable: false` holds the arm: at most one goal frame after the ack."""
        start = self.state()["measured"]["position"]

        async def go():
            async with self.connect() as ws:
                await self.take_control_and_arm(ws)
                t0 = time.monotonic()
                while time.monotonic() - t0 < 0.5:
                    q = list(start)
                    q[0] += 0.3 * (time.monotonic() - t0)
                    await ws.send(json.dumps({"op": "enable", "held": True}))
                    await ws.send(json.dumps({"op": "joints", "joint_state": {"position": q}, "live": True}))
                    await asyncio.sleep(0.02)
                await ws.send(json.dumps({"op": "enable", "id": "off", "held": False}))
                await recv_op(ws, "ack", id="off")
                t_release = time.monotonic()
                # Targets after the release are refused until the enable is held again.
                await ws.send(json.dumps({"op": "joints", "id": "x", "joint_state": {"position": start}, "live": True}))
                reply = await recv_op(ws, "joints", id="x")
                self.assertEqual(reply["refusal"]["code"], "deadman")
                st = self.state()
                self.assertEqual(st["deadman"], {"engaged": True, "held": False})
                self.assertIn("DEADMAN_RELEASED", [w["code"] for w in st["warnings"]])
                await asyncio.sleep(0.3)
                return t_release
        t_release = asyncio.run(asyncio.wait_for(go(), 60))
        offset = self.mock_offset()
        moved = changes(self.server.goal_frames())
        self.assertGreater(len(moved), 10, "the arm should have followed while the enable was held")
        after = [t + offset for t, _ in moved if t + offset > t_release + 2 * CYCLE_S]
        self.assertLessEqual(len(bursts(after)), 1, after)

    def test_a_motor_fault_is_cleared_by_a_reboot_and_never_moves_by_itself(self):
        """Fault matrix S8: a motor shuts down (overload); the arm holds; only the controller's
        reboot clears it (disarmed, goal := present, torque off) and only a new arm moves."""
        async def go():
            async with self.connect() as ws:
                await self.take_control_and_arm(ws)
                self.assertEqual(self.server.mock_command("fault 3").split()[0], "ok")
                wait_for(lambda: "MOTOR_FAULT" in self.state()["reasons"], 20, what="fault seen")
                st = self.state()
                self.assertEqual(st["mode"], "holding")
                self.assertTrue(st["motors"][2]["alert"])
                # The arm port's fault, passed through: the Dynamixel driver's code is the
                # Hardware Error Status byte (the mock's fault is an overload), its text in words.
                self.assertEqual(st["motors"][2]["error"], 32)
                self.assertEqual(st["motors"][2]["fault"], "overload")
                fault = [w for w in st["warnings"] if w["code"] == "MOTOR_FAULT"]
                self.assertEqual([(w["joint"], w["value"], w["message"]) for w in fault], [(3, 32, "overload")])
                # Armed is refused while a motor is faulted; a reboot from an observer is too.
                async with self.connect() as other:
                    await recv_op(other, "hello")
                    await other.send(json.dumps({"op": "reboot", "id": "o"}))
                    err = await recv_op(other, "error", id="o")
                    self.assertEqual(err["error"]["code"], "not_controller")
                n_before = len(self.server.goal_frames())
                await ws.send(json.dumps({"op": "reboot", "id": "r"}))
                ack = await recv_op(ws, "ack", id="r")
                self.assertTrue(ack["rebooted"])
                wait_for(lambda: "MOTOR_FAULT" not in self.state()["reasons"], 20, what="fault cleared")
                st = self.state()
                self.assertFalse(st["armed"])
                self.assertEqual(st["reasons"], ["MOTOR_REBOOTED"])
                self.assertFalse(any(m["alert"] for m in st["motors"]))
                self.assertEqual([m["fault"] for m in st["motors"]], [""] * 6)
                self.assertFalse(st["motors"][2]["torque"])  # the rebooted motor; the others hold
                time.sleep(0.3)
                # The reboot moved nothing: no new goal position reached the line.
                self.assertEqual(changes(self.server.goal_frames()[n_before:]), [])
                await ws.send(json.dumps({"op": "arm", "id": "a"}))
                self.assertTrue((await recv_op(ws, "ack", id="a"))["armed"])
                wait_for(lambda: self.state()["motors"][2]["torque"], 20, what="torque on after arming")
        asyncio.run(asyncio.wait_for(go(), 90))


class SaturatedBus(MockServerTestCase):
    """Fault matrix S10: six motors at the default 57,600 baud (the mock board models the wire
    time) cannot carry 100 Hz. The driver settles at what the bus allows, the link stays up,
    the state says so, the log says so, and the arm still follows a live stream."""
    SERVER_ARGS = ("--baud", "57600", "--mock-arg=--wire-baud", "--mock-arg=57600")

    def test_the_rate_settles_and_is_reported(self):
        wait_for(lambda: self.state()["link"]["saturated"], 30, what="bus reported saturated")
        st = self.state()
        self.assertEqual(st["link"]["state"], "connected")
        self.assertTrue(15 < st["link"]["cycle_rate_hz"] < 45, st["link"])
        self.assertIn("BUS_SATURATED", [w["code"] for w in st["warnings"]])
        wait_for(lambda: "BUS_SATURATED: bus saturated" in self.server.log(), 10, what="the log line")
        start = st["measured"]["position"]

        async def go():
            async with self.connect() as ws:
                await take_control_and_arm(ws)
                t0 = time.monotonic()
                while time.monotonic() - t0 < 1.0:
                    q = list(start)
                    q[0] += 0.1
                    await ws.send(json.dumps({"op": "joints", "joint_state": {"position": q}, "live": True}))
                    await asyncio.sleep(0.02)
        asyncio.run(asyncio.wait_for(go(), 60))
        moved = changes(self.server.goal_frames())
        self.assertGreater(len(moved), 5)
        self.assertEqual(self.state()["link"]["state"], "connected")


if __name__ == "__main__":
    unittest.main()
