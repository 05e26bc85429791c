"""A controlling client that vanishes without a FIN (docs/safety.md, fault matrix W2): a child
process streams a live target, then gets SIGSTOP. Its socket stays open and the kernel keeps
ACKing, but nothing is sent or read. The arm must hold within the stale timeout (asserted on
the mock board's record of the serial line), the session must be reaped by the WebSocket idle
timeout, and the server's memory must not grow while it writes to a client that never reads.

Run as `test_stalled_client.py stream WS_URL`, this file is that child."""
import asyncio
import json
import os
import select
import signal
import subprocess
import sys
import time
import unittest

from harness import CYCLE_S, STALE_S, MockServerTestCase, changes, recv_op, take_control_and_arm, wait_for

IDLE_S = 3  # --ws-idle-timeout: pinged after 1.5 s of silence, closed after 3 s


AHEAD = 0.45  # rad: the child's target for joint 1, under the 0.5 rad jump guard


def child_stream(url):
    """Takes control, arms, then streams one live joint target AHEAD rad beyond joint 1's
    commanded position at 50 Hz until stopped: the arm is still on its way when it stops."""
    import websockets

    async def go():
        async with websockets.connect(url, subprotocols=["ik6r.v1"], open_timeout=30, max_queue=None) as ws:
            await take_control_and_arm(ws)
            target = list((await recv_op(ws, "state"))["commanded"]["position"])
            target[0] += AHEAD
            n = 0
            while True:
                n += 1
                await ws.send(json.dumps({"op": "joints", "id": n, "live": True, "joint_state": {"position": target}}))
                if n == 1:
                    r = await recv_op(ws, "joints", id=1)
                    if not r["accepted"]:
                        raise AssertionError("target refused: %r" % r)
                    print("streaming", flush=True)
                await asyncio.sleep(0.02)
    asyncio.run(go())


class StalledClient(MockServerTestCase):
    SERVER_ARGS = ("--ws-idle-timeout", str(IDLE_S))

    def start_child(self):
        err = open(os.path.join(self.server.tmp.name, "child.log"), "wb")
        self.addCleanup(err.close)
        child = subprocess.Popen([sys.executable, os.path.abspath(__file__), "stream", self.server.ws_url],
                                 stdout=subprocess.PIPE, stderr=err)

        def reap():
            if child.poll() is None:
                child.kill()  # SIGKILL ends a stopped process too
            child.wait(10)
            child.stdout.close()
        self.addCleanup(reap)
        r, _, _ = select.select([child.stdout], [], [], 60)
        line = child.stdout.readline().decode().strip() if r else ""
        if line != "streaming":
            with open(err.name, "rb") as f:
                self.fail("child did not start streaming: %r\n%s" % (line, f.read().decode(errors="replace")))
        return child

    def test_sigstopped_controller_holds_and_is_reaped(self):
        start = self.state()["commanded"]["position"][0]
        child = self.start_child()

        def joint1():
            moved = changes(self.server.goal_frames())
            return moved[-1][1][0] if moved else start
        # Under way, with most of the way still to go (>= 0.3 s at 1 rad/s).
        wait_for(lambda: joint1() - start > 0.05, 30, interval=0.005, what="the arm following the target")
        session = self.state()["controller"]
        self.assertTrue(session and session.startswith("ws-"))
        rss_before = self.server.rss_kib()

        os.kill(child.pid, signal.SIGSTOP)
        t_stop = time.monotonic()
        # Before the idle timeout can act (>= 1.5 s after the last frame): the arm holds.
        time.sleep(0.5)
        frames = self.server.goal_frames()
        st = self.state()
        self.assertEqual(st["controller"], session, "reaped too early to judge the hold")
        self.assertEqual(st["mode"], "holding", st)
        self.assertIn("STALE_COMMAND", st["reasons"])
        offset = self.mock_offset()
        moved = changes(frames)
        hold_after = moved[-1][0] + offset - t_stop
        # The last target left the child before SIGSTOP: no goal change later than the stale
        # timeout plus one supervisor and one driver cycle after it (and a scheduling margin).
        self.assertLess(hold_after, STALE_S + 2 * CYCLE_S + 0.05,
                        "last goal change %.3f s after SIGSTOP" % hold_after)
        # It stopped because of the hold, not because it arrived.
        self.assertLess(moved[-1][1][0], start + AHEAD - 0.1)

        # Reaped by the idle timeout: control is released and the arm stays held, disarmed.
        wait_for(lambda: self.state()["controller"] is None, IDLE_S + 20, interval=0.05, what="the session reaped")
        reaped_after = time.monotonic() - t_stop
        st = self.state()
        self.assertFalse(st["armed"])
        self.assertNotEqual(st["mode"], "armed")
        rss_after = self.server.rss_kib()
        print("SIGSTOP: goals held %.3f s after (joint 1 stopped %.3f rad short of the target), session reaped"
              " %.2f s after (idle timeout %d s); RSS %d -> %d KiB"
              % (hold_after, start + AHEAD - moved[-1][1][0], reaped_after, IDLE_S, rss_before, rss_after))
        # Closed within the idle timeout of the last frame it sent (plus polling and load).
        self.assertLess(reaped_after, IDLE_S + 2.0)
        self.assertGreater(reaped_after, IDLE_S / 2 - 0.2)
        self.assertLess(rss_after - rss_before, 1024, "RSS %d -> %d KiB" % (rss_before, rss_after))
        # Nothing moved after the hold, the reaping included (its hold is goal := present).
        moved_after = [t + offset for t, _ in changes(self.server.goal_frames()) if t + offset > t_stop + 0.5]
        self.assertEqual(moved_after, [])
        # The server still serves, and a new client can take control.
        async def again():
            async with self.connect() as ws:
                await take_control_and_arm(ws)
        asyncio.run(asyncio.wait_for(again(), 60))


if __name__ == "__main__":
    if sys.argv[1:2] == ["stream"]:
        child_stream(sys.argv[2])
    else:
        unittest.main()
