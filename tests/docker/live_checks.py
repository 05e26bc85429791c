#!/usr/bin/env python3
"""The compose demo from the host, as README's Docker section describes it (ctest docker.live_compose).

    live_checks.py http://127.0.0.1:8080 TOKEN

GET /api/v1/info with the token (and 401 without), one IK call, the WebSocket (subprotocol
ik6r.v1 plus the token's): hello, then a target answered by an ik reply; the link to the mock
board (the other container) up in /api/v1/state; an e-stop that latches. Only the given URL
is contacted.
"""
import asyncio
import json
import sys
import time
import urllib.error
import urllib.request

import websockets


def call(base, path, token=None, body=None):
    """(status, parsed JSON or None)."""
    headers = {"Content-Type": "application/json"}
    if token:
        headers["Authorization"] = f"Bearer {token}"
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(base + path, data=data, headers=headers, method="GET" if body is None else "POST")
    try:
        with urllib.request.urlopen(req, timeout=20) as r:
            return r.status, json.loads(r.read() or b"null")
    except urllib.error.HTTPError as e:
        text = e.read()
        try:
            return e.code, json.loads(text)
        except ValueError:
            return e.code, None


async def ws_hello_and_ik(base, token):
    url = base.replace("http://", "ws://", 1) + "/ws"
    async with websockets.connect(url, subprotocols=["ik6r.v1", f"ik6r.token.{token}"], open_timeout=20,
                                  origin=base) as ws:
        deadline = time.monotonic() + 20
        hello = None
        while hello is None:
            msg = json.loads(await asyncio.wait_for(ws.recv(), timeout=max(0.1, deadline - time.monotonic())))
            if msg.get("op") == "hello":
                hello = msg
        pose = {"position": {"x": 0.4, "y": 0.0, "z": 0.8}, "rpy": {"roll": 0, "pitch": -0.7, "yaw": 0}}
        await ws.send(json.dumps({"op": "target", "id": "live-1", "seq": 1, "pose": pose, "live": False}))
        while True:
            msg = json.loads(await asyncio.wait_for(ws.recv(), timeout=max(0.1, deadline - time.monotonic())))
            if msg.get("op") == "error":
                raise RuntimeError(f"WebSocket error: {msg}")
            if msg.get("op") == "ik" and msg.get("seq") == 1:
                return hello, msg


def main():
    base, token = sys.argv[1].rstrip("/"), sys.argv[2]
    failures = []

    def check(ok, what):
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            failures.append(what)

    status, _ = call(base, "/api/v1/info")
    check(status == 401, f"GET /api/v1/info without the token: {status} (401 expected)")
    status, info = call(base, "/api/v1/info", token)
    check(status == 200 and bool(info) and "version" in info, f"GET /api/v1/info with the token: {status}, version {info and info.get('version')}")

    ik_body = {"pose": {"position": {"x": 0.4, "y": 0, "z": 0.8}, "rpy": {"roll": 0, "pitch": -0.7, "yaw": 0}},
               "seed": {"position": [0, 1.2, 1.5, 0, 0.4, 0]}}
    status, ik = call(base, "/api/v1/ik", token, ik_body)
    check(status == 200 and ik and ik["error_code"]["name"] == "SUCCESS" and len(ik["solutions"]) == 8,
          f"POST /api/v1/ik: {status}, {ik and ik['error_code']['name']}, best slot {ik and ik.get('best_index')}")

    hello, reply = asyncio.run(ws_hello_and_ik(base, token))
    check(hello.get("op") == "hello", f"WebSocket hello: server {hello.get('version')}, session {hello.get('session')}")
    check(reply["error_code"]["name"] == "SUCCESS", f"WebSocket ik reply to target seq 1: {reply['error_code']['name']}")

    # The server's link to the mock board container: up once its driver has started.
    link, deadline = None, time.monotonic() + 60
    while time.monotonic() < deadline:
        status, state = call(base, "/api/v1/state", token)
        link = state.get("link") if status == 200 and state else None
        if isinstance(link, dict) and link.get("state") == "connected":
            break
        time.sleep(1)
    check(isinstance(link, dict) and link.get("state") == "connected", f"link to the mock board in /api/v1/state: {json.dumps(link)}")

    status, _ = call(base, "/api/v1/estop", token, {})
    _, state = call(base, "/api/v1/state", token)
    check(status == 200 and state and state.get("estop") is True, f"POST /api/v1/estop: {status}, state estop {state and state.get('estop')}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
