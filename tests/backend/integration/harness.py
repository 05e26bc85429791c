"""Starts the real ik6r-server (optionally with the real mock board on a pty) for integration
tests: an ephemeral port read from the server's first stdout line, temp dirs, and no process
left behind. Poll-with-deadline helpers instead of sleeps (the CI machine is loaded)."""
import asyncio
import json
import os
import select
import signal
import socket
import subprocess
import tempfile
import time
import unittest

import requests
import websockets

SERVER = os.environ.get("IK6R_SERVER", "")
MOCKBOARD = os.environ.get("IK6R_MOCKBOARD", "")
WEB_ROOT = os.environ.get("IK6R_WEB_ROOT", "")
START_TIMEOUT_S = 60.0

POSE = {"position": {"x": 0.6, "y": 0.1, "z": 0.4},
        "orientation": {"x": 0, "y": 0.7071068, "z": 0, "w": 0.7071068}}
SUB = ["ik6r.v1"]
CYCLE_S = 0.01          # --control-rate 100 (default)
STALE_S = 0.15          # --stale-timeout (default)


class Server:
    def __init__(self, *args, serial="none", mock=False):
        if not SERVER:
            raise RuntimeError("IK6R_SERVER is not set")
        self.tmp = tempfile.TemporaryDirectory(prefix="ik6r-backend-")
        self.record = os.path.join(self.tmp.name, "record.jsonl") if mock else None
        self.control = os.path.join(self.tmp.name, "mock.sock") if mock else None
        cmd = [SERVER, "--port", "0", "--serial", "mock" if mock else serial]
        if mock:
            cmd += ["--mock-record", self.record, "--mock-control", self.control]
            if MOCKBOARD:
                cmd += ["--mockboard", MOCKBOARD]
        cmd += list(args)
        self.stderr = open(os.path.join(self.tmp.name, "stderr.log"), "wb")
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=self.stderr)
        line = self._first_line()
        if not line.startswith("listening on http://"):
            self.stop()
            raise RuntimeError("unexpected first line: %r" % line)
        self.base = line.split("listening on ", 1)[1].strip()
        self.port = int(self.base.rsplit(":", 1)[1])
        self.host = "127.0.0.1:%d" % self.port
        self.ws_url = "ws://%s/ws" % self.host

    def _first_line(self):
        deadline = time.monotonic() + START_TIMEOUT_S
        buf = b""
        fd = self.proc.stdout.fileno()
        while b"\n" not in buf:
            left = deadline - time.monotonic()
            if left <= 0 or self.proc.poll() is not None:
                self.stop()
                raise RuntimeError("server did not start: %r\n%s" % (buf, self.log()))
            r, _, _ = select.select([fd], [], [], left)
            if r:
                chunk = os.read(fd, 4096)
                if not chunk:
                    continue
                buf += chunk
        first, self._rest = buf.split(b"\n", 1)
        return first.decode()

    def next_line(self, timeout=START_TIMEOUT_S):
        """The next stdout line after the first (e.g. the generated token)."""
        deadline = time.monotonic() + timeout
        fd = self.proc.stdout.fileno()
        while b"\n" not in self._rest:
            left = deadline - time.monotonic()
            if left <= 0:
                raise AssertionError("no further stdout line")
            r, _, _ = select.select([fd], [], [], left)
            if r:
                chunk = os.read(fd, 4096)
                if not chunk:
                    raise AssertionError("stdout closed")
                self._rest += chunk
        line, self._rest = self._rest.split(b"\n", 1)
        return line.decode()

    def url(self, path):
        return self.base + path

    def log(self):
        try:
            with open(self.stderr.name, "rb") as f:
                return f.read().decode(errors="replace")
        except OSError:
            return ""

    def rss_kib(self):
        with open("/proc/%d/status" % self.proc.pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        return 0

    def alive(self):
        return self.proc.poll() is None

    def stop(self, sig=signal.SIGTERM, timeout=10):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self.proc.stdout:
            self.proc.stdout.close()
        self.stderr.close()
        return self.proc.returncode

    def close(self):
        self.stop()
        self.tmp.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # --- the mock board's record: one JSON line per instruction packet ---------------------
    def goal_frames(self):
        frames = []
        if not self.record or not os.path.exists(self.record):
            return frames
        with open(self.record) as f:
            for line in f:
                line = line.strip()
                if not line:
                    continue
                try:
                    rec = json.loads(line)
                except ValueError:
                    continue  # a line being written right now
                if rec.get("goal"):
                    frames.append(rec)
        return frames

    def mock_command(self, command):
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        s.settimeout(10)
        s.connect(self.control)
        s.sendall((command + "\n").encode())
        reply = b""
        try:
            while not reply.endswith(b"\n"):
                chunk = s.recv(4096)
                if not chunk:
                    break
                reply += chunk
        finally:
            s.close()
        return reply.decode().strip()


def wait_for(predicate, timeout=20.0, interval=0.02, what="condition"):
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError("timed out waiting for " + what)
        time.sleep(interval)


def raw_http(port, data, timeout=10.0):
    """Sends raw bytes, returns (status or None, everything the server sent before closing)."""
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    try:
        try:
            s.sendall(data)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the server refused early; its reply may still be readable
        out = b""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                chunk = s.recv(65536)
            except (ConnectionResetError, socket.timeout):
                break
            if not chunk:
                break
            out += chunk
            if b"\r\n\r\n" in out and b"Content-Length:" in out:
                head, body = out.split(b"\r\n\r\n", 1)
                for h in head.split(b"\r\n"):
                    if h.lower().startswith(b"content-length:") and len(body) >= int(h.split(b":")[1]):
                        return int(out.split(b" ")[1]), out
    finally:
        s.close()
    if out.startswith(b"HTTP/1."):
        return int(out.split(b" ")[1]), out
    return None, out


class ServerTestCase(unittest.TestCase):
    """One server per test class, started with the class's SERVER_ARGS and stopped after it."""
    SERVER_ARGS = ()

    @classmethod
    def setUpClass(cls):
        cls.server = Server(*cls.SERVER_ARGS)

    @classmethod
    def tearDownClass(cls):
        cls.server.close()


async def recv_op(ws, op, timeout=20.0, id=None):
    """The next WebSocket message with this op (and id, if given); others are skipped."""
    deadline = time.monotonic() + timeout
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            raise AssertionError("no %s message" % op)
        m = json.loads(await asyncio.wait_for(ws.recv(), left))
        if m["op"] == op and (id is None or m.get("id") == id):
            return m


async def take_control_and_arm(ws):
    """hello, request_control, arm; returns the hello. Raises AssertionError when refused."""
    hello = await recv_op(ws, "hello")
    await ws.send(json.dumps({"op": "request_control", "id": "c"}))
    c = await recv_op(ws, "control", id="c")
    if not c["you"]:
        raise AssertionError("control refused: %r" % c)
    await ws.send(json.dumps({"op": "arm", "id": "a"}))
    deadline = time.monotonic() + 20
    while True:
        m = json.loads(await asyncio.wait_for(ws.recv(), max(0.01, deadline - time.monotonic())))
        if m.get("id") == "a" and m["op"] in ("ack", "error"):
            if m["op"] == "error" or not m["armed"]:
                raise AssertionError("arm refused: %r" % m)
            return hello


# --- the mock board's goal frames -------------------------------------------------------------
def goals(frames):
    return [[f["goal_rad"][str(i)] for i in range(1, 7)] for f in frames]


def changes(frames):
    """(t, goal) of each goal frame that differs from the one before it."""
    out, prev = [], None
    for f in frames:
        g = [f["goal_rad"][str(i)] for i in range(1, 7)]
        if prev is not None and max(abs(a - b) for a, b in zip(g, prev)) > 1e-9:
            out.append((f["t"], g))
        prev = g
    return out


def bursts(times, within=0.0005):
    """Reception times merged where the mock board read them in one go (under 0.5 ms apart):
    on a starved machine a frame sent before an event can reach the board together with the
    one sent after it, and counts once."""
    out = []
    for t in sorted(times):
        if not out or t - out[-1] > within:
            out.append(t)
    return out


class MockServerTestCase(unittest.TestCase):
    """A fresh server with the real mock board for each test (the class's SERVER_ARGS), its
    link connected; assertions read what reached the serial line (server.goal_frames())."""
    SERVER_ARGS = ()

    def setUp(self):
        self.server = Server(*self.SERVER_ARGS, mock=True)
        self.addCleanup(self.server.close)  # also when the rest of setUp fails
        self.http = requests.Session()
        self.addCleanup(self.http.close)
        wait_for(lambda: self.state()["link"]["state"] == "connected", 60, what="link connected")
        self.info = self.http.get(self.server.url("/api/v1/info"), timeout=30).json()

    def state(self):
        return self.http.get(self.server.url("/api/v1/state"), timeout=30).json()

    def mock_offset(self):
        """python monotonic time minus the mock board's record clock."""
        t0 = time.monotonic()
        stats = json.loads(self.server.mock_command("stats"))
        t1 = time.monotonic()
        return (t0 + t1) / 2 - stats["t"]

    def connect(self):
        # max_queue=None: these clients stream without reading every state frame; a bounded
        # client queue would stop the client reading and stall its own close handshake.
        return websockets.connect(self.server.ws_url, subprotocols=SUB, open_timeout=30, max_queue=None)

    async def take_control_and_arm(self, ws):
        return await take_control_and_arm(ws)
