#!/usr/bin/env python3
"""Streams a circle of target poses to ik6r-server over the WebSocket and prints the IK replies.

    python3 examples/ws_circle.py http://127.0.0.1:8080 [--token T] [--points 72] [--rate 50]

Protocol ik6r.v1 (docs/protocol.md): the server greets with `hello`; each `target` carries a
`seq`, and the server answers with an `ik` message naming the seq it solved. Targets are
coalesced (only the newest pending one is solved), so a fast sender may see fewer replies
than targets, never stale ones. `live` stays false: this previews, it never moves the arm.
Each target is seeded with the joints of the previous answer, as a tracking client does, so
the chosen branch stays the same all the way round.

Needs Debian's python3-websockets (10.x). Exit code 0 when the last target was answered and
every answer was a solution.
"""
import argparse
import asyncio
import json
import math
import os
import sys
import time

import websockets

# A circle the paper arm reaches comfortably, away from its joint limits: radius 5 cm in the
# y-z plane, the tool tilted by -0.7 rad about y (the quaternion of that turn, xyzw).
CENTRE = (0.40, 0.0, 0.80)
RADIUS = 0.05
ORIENTATION = {"x": 0.0, "y": math.sin(-0.35), "z": 0.0, "w": math.cos(-0.35)}


def circle_pose(k, points):
    t = 2 * math.pi * k / points
    x, y, z = CENTRE
    return {"position": {"x": x, "y": y + RADIUS * math.cos(t), "z": z + RADIUS * math.sin(t)},
            "orientation": ORIENTATION}


async def next_message(ws, op, deadline):
    """The next message with this op (others, such as the 50 Hz `state`, are skipped)."""
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError(f"no '{op}' message in time")
        msg = json.loads(await asyncio.wait_for(ws.recv(), timeout=left))
        if msg.get("op") == "error":
            raise RuntimeError(f"server error: {msg.get('error')}")
        if msg.get("op") == op:
            return msg


async def stream(url, token, points, rate):
    ws_url = url.replace("http://", "ws://", 1).replace("https://", "wss://", 1).rstrip("/") + "/ws"
    protocols = ["ik6r.v1"] + ([f"ik6r.token.{token}"] if token else [])
    async with websockets.connect(ws_url, subprotocols=protocols, open_timeout=20, max_size=2**20) as ws:
        hello = await next_message(ws, "hello", time.monotonic() + 20)
        print(f"connected to {hello['robot']['name']} (server {hello['version']}, session {hello['session']})")
        print(" seq  best  branch              q1..q6 (rad)                                   solve")

        seed = None
        replies, failures, branches, answered = 0, 0, set(), set()
        last_seq = points - 1
        for seq in range(points):
            target = {"op": "target", "id": f"t{seq}", "seq": seq, "pose": circle_pose(seq, points), "live": False}
            if seed is not None:
                target["seed"] = {"position": seed}
            await ws.send(json.dumps(target))
            # Read whatever answers arrived meanwhile, then pace the stream.
            pace_until = time.monotonic() + 1.0 / rate
            while True:
                try:
                    reply = await next_message(ws, "ik", pace_until)
                except (TimeoutError, asyncio.TimeoutError):
                    break
                q, ok = report(reply, branches)
                seed = q if ok else seed
                answered.add(reply["seq"])
                replies += 1
                failures += 0 if ok else 1
                if reply["seq"] == last_seq:
                    break
        # The answer to the last target must still come, however the others were coalesced.
        deadline = time.monotonic() + 20
        while last_seq not in answered:
            reply = await next_message(ws, "ik", deadline)
            _, ok = report(reply, branches)
            answered.add(reply["seq"])
            replies += 1
            failures += 0 if ok else 1

    slots = sorted({b[1] for b in branches})
    print(f"{points} targets sent, {replies} answered, {failures} without a solution, slots used: {slots}")
    return failures == 0 and len(slots) == 1


def report(reply, branches):
    """Prints one ik reply; returns (joints of the best slot or None, whether it was solved)."""
    best = reply["best_index"]
    ok = reply["error_code"]["name"] == "SUCCESS" and best >= 0
    if not ok:
        print(f"{reply['seq']:4d}  none  {reply['error_code']['name']}")
        return None, False
    slot = reply["solutions"][best]
    branches.add((reply["seq"], best))
    b = slot["branch"]
    q = slot["joint_state"]["position"]
    print(f"{reply['seq']:4d}  {best:4d}  {b['shoulder']:5s} {b['elbow']:4s} {b['wrist']:6s}  "
          + " ".join(f"{v:7.4f}" for v in q) + f"  {reply.get('solve_us', 0):5.1f} us")
    return q, True


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url", help="the server, e.g. http://127.0.0.1:8080")
    parser.add_argument("--token", default=os.environ.get("IK6R_TOKEN", ""),
                        help="access token (default: $IK6R_TOKEN; needed when the server is not on loopback)")
    parser.add_argument("--points", type=int, default=72, help="targets on the circle (default 72)")
    parser.add_argument("--rate", type=float, default=50.0, help="targets per second (default 50)")
    args = parser.parse_args()
    if not (4 <= args.points <= 100000) or not (0.1 <= args.rate <= 1000):
        parser.error("--points must be 4..100000 and --rate 0.1..1000")
    try:
        ok = asyncio.run(stream(args.url, args.token, args.points, args.rate))
    except (OSError, TimeoutError, asyncio.TimeoutError, RuntimeError,
            websockets.exceptions.WebSocketException) as e:
        print(f"ws_circle: {e}", file=sys.stderr)
        return 1
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
