"""WebSocket protocol conformance of /ws (fault matrix L8: an Autobahn-like subset, since the
Autobahn test suite itself cannot run here): a raw-socket client that does the RFC 6455 handshake,
masking and framing by hand so that it can send frames no library would. Each violation runs on a
fresh connection and must end it within CLOSE_WITHIN_S with the close code RFC 6455 section 7.4.1
gives (1002 protocol error, 1007 payload not matching its type, 1009 too big); after every case the
server must still serve REST and a fresh WebSocket must get its `hello`.

Where Beast 1.81 picks a code the RFC leaves open, the case accepts the RFC's set and says why."""
import base64
import hashlib
import json
import os
import socket
import struct
import time
import unittest

import requests

from harness import ServerTestCase

GUID = b"258EAFA5-E914-47DA-95CA-C5AB0DC85B11"  # RFC 6455 section 1.3
OP_CONT, OP_TEXT, OP_BINARY, OP_CLOSE, OP_PING, OP_PONG = 0x0, 0x1, 0x2, 0x8, 0x9, 0xA
IO_TIMEOUT_S = 5.0      # every single socket operation
CLOSE_WITHIN_S = 5.0    # a violating connection is closed within this
MESSAGE_MAX = 64 * 1024  # ServerConfig::ws_message_max (backend/server/include/ik6r/server/server.hpp)


def mask_bytes(key, data):
    if not data:
        return b""
    k = (key * (len(data) // 4 + 1))[:len(data)]
    return (int.from_bytes(data, "big") ^ int.from_bytes(k, "big")).to_bytes(len(data), "big")


def frame(opcode, payload=b"", fin=True, rsv=0, masked=True, length=None, length_form=None):
    """One frame as bytes. rsv: the 3 reserved bits (0..7, RSV1 is 4). length: the length field
    to claim (default: the payload's). length_form: force 7, 16 or 64 bit length encoding."""
    if isinstance(payload, str):
        payload = payload.encode()
    n = len(payload) if length is None else length
    head = bytes([(0x80 if fin else 0) | (rsv & 7) << 4 | (opcode & 0xF)])
    mbit = 0x80 if masked else 0
    form = length_form or (7 if n < 126 else 16 if n < 65536 else 64)
    if form == 7:
        head += bytes([mbit | n])
    elif form == 16:
        head += bytes([mbit | 126]) + struct.pack("!H", n)
    else:
        head += bytes([mbit | 127]) + struct.pack("!Q", n)
    if not masked:
        return head + payload
    key = os.urandom(4)
    return head + key + mask_bytes(key, payload)


def close_payload(code, reason=b""):
    return struct.pack("!H", code) + reason


class RawWs:
    """A client connection to /ws on 127.0.0.1 with every operation bounded by IO_TIMEOUT_S."""

    def __init__(self, port):
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=IO_TIMEOUT_S)
        self.sock.settimeout(IO_TIMEOUT_S)
        self.buf = b""
        self.eof = False
        key = base64.b64encode(os.urandom(16))
        req = (b"GET /ws HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
               b"Sec-WebSocket-Key: %s\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: ik6r.v1\r\n\r\n"
               % (port, key))
        self.sock.sendall(req)
        deadline = time.monotonic() + IO_TIMEOUT_S
        while b"\r\n\r\n" not in self.buf:
            if not self._fill(deadline):
                raise AssertionError("no handshake reply: %r" % self.buf)
        head, self.buf = self.buf.split(b"\r\n\r\n", 1)
        lines = head.decode("latin-1").split("\r\n")
        if not lines[0].startswith("HTTP/1.1 101"):
            raise AssertionError("handshake refused: %r" % head)
        headers = {k.strip().lower(): v.strip() for k, v in (l.split(":", 1) for l in lines[1:])}
        accept = base64.b64encode(hashlib.sha1(key + GUID).digest()).decode()
        if headers.get("sec-websocket-accept") != accept:
            raise AssertionError("bad Sec-WebSocket-Accept: %r" % headers)
        if headers.get("sec-websocket-protocol") != "ik6r.v1":
            raise AssertionError("subprotocol not agreed: %r" % headers)

    def close(self):
        self.sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def send(self, data):
        """Raw bytes; a server that already failed the connection may refuse the rest."""
        try:
            self.sock.sendall(data)
        except (BrokenPipeError, ConnectionResetError):
            pass

    def _fill(self, deadline):
        left = deadline - time.monotonic()
        if left <= 0 or self.eof:
            return False
        self.sock.settimeout(min(left, IO_TIMEOUT_S))
        try:
            chunk = self.sock.recv(65536)
        except socket.timeout:
            return False
        except ConnectionResetError:
            chunk = b""
        if not chunk:
            self.eof = True
            return False
        self.buf += chunk
        return True

    def _need(self, n, deadline):
        while len(self.buf) < n:
            if not self._fill(deadline):
                return False
        return True

    def recv_frame(self, timeout=IO_TIMEOUT_S):
        """(fin, opcode, payload) of the next server frame, or None at EOF or timeout."""
        deadline = time.monotonic() + timeout
        if not self._need(2, deadline):
            return None
        b0, b1 = self.buf[0], self.buf[1]
        if b1 & 0x80:
            raise AssertionError("the server masked a frame (RFC 6455 section 5.1)")
        n, pos = b1 & 0x7F, 2
        if n == 126:
            if not self._need(4, deadline):
                return None
            n, pos = struct.unpack("!H", self.buf[2:4])[0], 4
        elif n == 127:
            if not self._need(10, deadline):
                return None
            n, pos = struct.unpack("!Q", self.buf[2:10])[0], 10
        if not self._need(pos + n, deadline):
            return None
        payload, self.buf = self.buf[pos:pos + n], self.buf[pos + n:]
        return bool(b0 & 0x80), b0 & 0x0F, payload

    def recv_json(self, op, timeout=IO_TIMEOUT_S, id=None):
        """The next text message with this op (and id); state frames and server pings are skipped."""
        deadline = time.monotonic() + timeout
        while True:
            f = self.recv_frame(max(0.0, deadline - time.monotonic()))
            if f is None:
                raise AssertionError("no %s message (eof=%s)" % (op, self.eof))
            fin, opcode, payload = f
            if opcode == OP_CLOSE:
                raise AssertionError("closed while waiting for %s: %r" % (op, payload))
            if opcode == OP_TEXT:
                m = json.loads(payload)
                if m.get("op") == op and (id is None or m.get("id") == id):
                    return m

    def recv_control(self, opcode, timeout=IO_TIMEOUT_S):
        deadline = time.monotonic() + timeout
        while True:
            f = self.recv_frame(max(0.0, deadline - time.monotonic()))
            if f is None:
                raise AssertionError("no frame with opcode %#x (eof=%s)" % (opcode, self.eof))
            if f[1] == opcode:
                return f[2]
            if f[1] == OP_CLOSE:
                raise AssertionError("closed while waiting for opcode %#x: %r" % (opcode, f[2]))

    def await_close(self, timeout=CLOSE_WITHIN_S):
        """Reads until the server's close frame and then its end of the TCP stream. Returns
        (close payload or None when the TCP stream ended without one, seconds taken); raises
        when the connection is still open after timeout."""
        t0 = time.monotonic()
        deadline = t0 + timeout
        close = None
        while not self.eof:
            f = self.recv_frame(max(0.0, deadline - time.monotonic()))
            if f is None:
                if self.eof:
                    break
                raise AssertionError("connection still open after %.1f s (close frame: %r)" % (timeout, close))
            if f[1] == OP_CLOSE and close is None:
                close = f[2]
                # Beast tears down after its close frame (shutdown, then it drains until our
                # FIN): answering with a close frame is allowed but not needed to end it.
        return close, time.monotonic() - t0


def close_code(payload):
    return None if payload is None or len(payload) < 2 else struct.unpack("!H", payload[:2])[0]


class WsProtocol(ServerTestCase):
    SERVER_ARGS = ("--state-rate", "50")

    def open(self):
        ws = RawWs(self.server.port)
        self.addCleanup(ws.close)
        ws.recv_json("hello")
        return ws

    def assertServing(self):
        self.assertTrue(self.server.alive(), self.server.log())
        self.assertEqual(requests.get(self.server.url("/api/v1/info"), timeout=10).status_code, 200)
        with RawWs(self.server.port) as ws:
            self.assertEqual(ws.recv_json("hello")["op"], "hello")
        state = requests.get(self.server.url("/api/v1/state"), timeout=10).json()
        self.assertEqual(state["counters"]["internal_errors"], 0, self.server.log())

    def assertFailed(self, ws, codes, what):
        """The server failed the connection (RFC 6455 section 7.1.7: it SHOULD send a close frame
        with a section 7.4 code, then close) within CLOSE_WITHIN_S, with one of codes."""
        payload, took = ws.await_close()
        self.assertIsNotNone(payload, "%s: TCP closed without a close frame" % what)
        self.assertIn(close_code(payload), codes, "%s: close payload %r" % (what, payload))
        self.assertLess(took, CLOSE_WITHIN_S)
        self.assertServing()
        return close_code(payload)

    def violation(self, data, codes, what):
        ws = self.open()
        ws.send(data)
        return self.assertFailed(ws, codes, what)

    # --- framing (RFC 6455 section 5.2) ---------------------------------------------------------
    def test_unmasked_client_frame_is_1002(self):
        # Section 5.1: a server MUST close the connection on an unmasked frame (1002, 7.4.1).
        self.violation(frame(OP_TEXT, '{"op":"ping","id":1}', masked=False), {1002}, "unmasked text")
        self.violation(frame(OP_PING, b"x", masked=False), {1002}, "unmasked ping")

    def test_reserved_bits_without_extension_are_1002(self):
        # No extension was negotiated, so any RSV bit set MUST fail the connection (5.2).
        for rsv in (4, 2, 1, 7):
            self.violation(frame(OP_TEXT, '{"op":"ping","id":1}', rsv=rsv), {1002}, "text rsv=%d" % rsv)
        self.violation(frame(OP_PING, b"p", rsv=4), {1002}, "ping rsv1")
        opened = self.open()
        opened.send(frame(OP_TEXT, '{"op":', fin=False) + frame(OP_CONT, '"ping"}', rsv=2))
        self.assertFailed(opened, {1002}, "continuation rsv2")

    def test_reserved_opcodes_are_1002(self):
        # Opcodes 0x3-0x7 and 0xB-0xF are reserved: receiving one MUST fail the connection (5.2).
        for op in (0x3, 0x7, 0xB, 0xF):
            self.violation(frame(op, b"data"), {1002}, "opcode %#x" % op)

    def test_non_minimal_length_is_1002(self):
        # 5.2: "the minimal number of bytes MUST be used to encode the length".
        self.violation(frame(OP_TEXT, '{"op":"ping","id":1}', length_form=16), {1002}, "16-bit length of 20")
        self.violation(frame(OP_TEXT, b"x" * 200, length_form=64), {1002}, "64-bit length of 200")

    def test_64_bit_length_with_high_bit_set_fails(self):
        # 5.2: the most significant bit of a 64-bit length MUST be 0. The RFC's code is 1002; a
        # frame claiming 2^63 bytes is also over any message limit, so 1009 (7.4.1: "a message
        # that is too big for it to process") is accepted as the code of the same failure.
        data = frame(OP_TEXT, b"", length_form=64)
        data = data[:2] + struct.pack("!Q", (1 << 63) | 5) + data[10:] + b"hello"
        self.violation(data, {1002, 1009}, "64-bit length with the MSB set")

    # --- control frames (5.5) -------------------------------------------------------------------
    def test_control_frame_over_125_bytes_is_1002(self):
        self.violation(frame(OP_PING, b"p" * 126), {1002}, "ping of 126 bytes")
        self.violation(frame(OP_PONG, b"p" * 200), {1002}, "pong of 200 bytes")
        self.violation(frame(OP_CLOSE, close_payload(1000, b"r" * 124)), {1002}, "close of 126 bytes")

    def test_fragmented_control_frame_is_1002(self):
        self.violation(frame(OP_PING, b"part", fin=False) + frame(OP_CONT, b"rest"), {1002}, "FIN=0 ping")
        self.violation(frame(OP_CLOSE, close_payload(1000), fin=False), {1002}, "FIN=0 close")

    def test_ping_is_answered_with_the_same_payload(self):
        # 5.5.2/5.5.3: a pong carries the ping's "Application data" exactly (any bytes, 0..125).
        ws = self.open()
        for payload in (b"", b"ik6r\x00\xff\xfe", bytes(range(125))):
            ws.send(frame(OP_PING, payload))
            self.assertEqual(ws.recv_control(OP_PONG), payload)
        # An unsolicited pong is allowed (5.5.3) and ignored.
        ws.send(frame(OP_PONG, b"unsolicited"))
        ws.send(frame(OP_TEXT, '{"op":"ping","id":1}'))
        self.assertEqual(ws.recv_json("pong", id=1)["id"], 1)
        self.assertServing()

    # --- fragmentation (5.4) --------------------------------------------------------------------
    def test_continuation_without_a_message_is_1002(self):
        self.violation(frame(OP_CONT, '{"op":"ping","id":1}'), {1002}, "lone final continuation")
        self.violation(frame(OP_CONT, '{"op":', fin=False), {1002}, "lone non-final continuation")

    def test_new_data_frame_inside_a_fragmented_message_is_1002(self):
        # 5.4: fragments of one message MUST NOT be interleaved with another data frame.
        self.violation(frame(OP_TEXT, '{"op":', fin=False) + frame(OP_TEXT, '{"op":"ping","id":1}'),
                       {1002}, "text inside text")
        self.violation(frame(OP_TEXT, '{"op":', fin=False) + frame(OP_BINARY, b"\x00"), {1002}, "binary inside text")

    def test_fragments_with_a_ping_between_them(self):
        # 5.4: control frames MAY be injected in the middle of a fragmented message; the ping is
        # answered at once and the message is reassembled as if it were not there.
        ws = self.open()
        ws.send(frame(OP_TEXT, '{"op":"pi', fin=False) + frame(OP_PING, b"between")
                + frame(OP_CONT, 'ng","id"', fin=False) + frame(OP_CONT, b"", fin=False)
                + frame(OP_PING, b"again") + frame(OP_CONT, ':1,"t0":2.5}'))
        self.assertEqual(ws.recv_control(OP_PONG), b"between")
        self.assertEqual(ws.recv_control(OP_PONG), b"again")
        pong = ws.recv_json("pong", id=1)
        self.assertEqual(pong["t0"], 2.5)
        ws.send(frame(OP_TEXT, '{"op":"ping","id":2}'))
        self.assertEqual(ws.recv_json("pong", id=2)["id"], 2)
        self.assertServing()

    # --- UTF-8 (5.6, 8.1) -----------------------------------------------------------------------
    def test_invalid_utf8_text_is_1007(self):
        for bad in (b"\xff", b"\xc0\xaf", b"\xed\xa0\x80", b"\xf4\x90\x80\x80", b"\xce"):
            self.violation(frame(OP_TEXT, b'{"op":"ping","id":"' + bad + b'"}'), {1007}, "text %r" % bad)

    def test_invalid_utf8_split_across_fragments_is_1007(self):
        # A 2-byte sequence whose continuation byte, in the next fragment, is not one.
        self.violation(frame(OP_TEXT, b'{"op":"ping","id":"\xce', fin=False) + frame(OP_CONT, b'\x28"}'),
                       {1007}, "sequence broken across fragments")
        # The message ends inside a sequence (only the final fragment shows it).
        self.violation(frame(OP_TEXT, b'{"op":"ping","id":"', fin=False) + frame(OP_CONT, b'x"}\xe2\x82'),
                       {1007}, "message ends mid-sequence")
        # A valid sequence split over three fragments is fine (and gets the op's reply).
        ws = self.open()
        ws.send(frame(OP_TEXT, b'{"op":"ping","id":"\xe2', fin=False) + frame(OP_CONT, b"\x82", fin=False)
                + frame(OP_CONT, b'\xac"}'))
        self.assertEqual(ws.recv_json("pong")["id"], "\u20ac")

    def test_invalid_utf8_fails_before_the_message_ends(self):
        # 8.1 has the endpoint fail the connection when the stream is not UTF-8; Beast checks each
        # fragment as it arrives, so it does not wait for a FIN that never comes.
        ws = self.open()
        ws.send(frame(OP_TEXT, b'{"op":"ping","id":"\xed\xa0\x80', fin=False))
        self.assertFailed(ws, {1007}, "invalid first fragment, no FIN")

    # --- size limit (7.4.1: 1009) ---------------------------------------------------------------
    def test_message_over_the_limit_is_1009(self):
        self.violation(frame(OP_TEXT, b" " * (MESSAGE_MAX + 1)), {1009}, "one frame of 64 KiB + 1")
        self.violation(frame(OP_TEXT, b" " * (MESSAGE_MAX + 4096)), {1009}, "one frame of 68 KiB")

    def test_fragmented_message_over_the_limit_is_1009(self):
        chunk = b" " * 512
        n = MESSAGE_MAX // len(chunk) + 2
        data = frame(OP_TEXT, chunk, fin=False) + b"".join(frame(OP_CONT, chunk, fin=False) for _ in range(n - 2))
        data += frame(OP_CONT, chunk)
        self.violation(data, {1009}, "%d fragments of 512 bytes" % n)

    def test_fragmented_message_at_the_limit_is_accepted(self):
        # The same limit exactly: 64 KiB of JSON (an op padded with whitespace) in 1 KiB fragments.
        body = b'{"op":"ping","id":"limit"}'
        text = body + b" " * (MESSAGE_MAX - len(body))
        parts = [text[i:i + 1024] for i in range(0, len(text), 1024)]
        ws = self.open()
        ws.send(b"".join(frame(OP_TEXT if i == 0 else OP_CONT, p, fin=i == len(parts) - 1)
                         for i, p in enumerate(parts)))
        self.assertEqual(ws.recv_json("pong", id="limit")["id"], "limit")
        self.assertServing()

    # --- the closing handshake (5.5.1, 7.4) -----------------------------------------------------
    def test_close_1000_is_echoed(self):
        ws = self.open()
        ws.send(frame(OP_CLOSE, close_payload(1000, b"bye")))
        payload, took = ws.await_close()
        self.assertEqual(close_code(payload), 1000, payload)
        self.assertLess(took, CLOSE_WITHIN_S)
        self.assertServing()

    def test_close_without_status_is_answered(self):
        # An empty close body means "no status" (1005 to the application, never on the wire):
        # the answer is a close frame with no status or 1000.
        ws = self.open()
        ws.send(frame(OP_CLOSE))
        payload, _ = ws.await_close()
        self.assertIsNotNone(payload)
        self.assertIn(close_code(payload), {None, 1000}, payload)
        self.assertServing()

    def test_close_with_valid_codes_is_answered(self):
        # 7.4.2: 1000-1003, 1007-1011 and 3000-4999 may be sent; the reply echoes it or is 1000.
        for code in (1001, 1003, 1011, 3000, 4999):
            ws = self.open()
            ws.send(frame(OP_CLOSE, close_payload(code, "ok \u00e9".encode())))
            payload, _ = ws.await_close()
            self.assertIn(close_code(payload), {code, 1000}, (code, payload))
        self.assertServing()

    def test_close_with_one_byte_payload_is_1002(self):
        # 5.5.1: a close body, if any, starts with a 2-byte code; 1 byte is not a close body.
        self.violation(frame(OP_CLOSE, b"\x03"), {1002}, "1-byte close")

    def test_close_with_invalid_code_is_1002(self):
        # 7.4.1/7.4.2: 0-999 are not used, 1004 reserved, 1005/1006/1015 MUST NOT be sent in a close
        # frame, 1016-2999 are reserved for the protocol's future.
        for code in (0, 999, 1004, 1005, 1006, 1014, 1015, 1016, 2999):
            self.violation(frame(OP_CLOSE, close_payload(code)), {1002}, "close code %d" % code)

    def test_close_with_code_above_4999(self):
        # 7.4.2 defines codes only up to 4999; what follows 5000 and up is not specified, so an
        # echo, a normal close and a protocol error are all accepted here.
        for code in (5000, 65535):
            self.violation(frame(OP_CLOSE, close_payload(code)), {1000, 1002, code}, "close code %d" % code)

    def test_close_with_invalid_utf8_reason_fails(self):
        # 5.5.1: the reason is UTF-8; 8.1 fails the connection when it is not. 7.4.1's 1007 speaks
        # of data "within a message", and a close frame is a control frame, not a message, so
        # 1002 (protocol error) is a correct answer as well as 1007.
        self.violation(frame(OP_CLOSE, close_payload(1000, b"bad \xff reason")), {1002, 1007}, "close reason 0xff")
        self.violation(frame(OP_CLOSE, close_payload(1000, b"\xce\xba\xed\xa0\x80")), {1002, 1007},
                       "close reason with a surrogate")

    def test_data_after_close_is_ignored(self):
        # 5.5.1: after sending a close the endpoint sends no more data; the server answers the
        # close and does not act on the text behind it.
        ws = self.open()
        ws.send(frame(OP_CLOSE, close_payload(1000)) + frame(OP_TEXT, '{"op":"ping","id":"late"}'))
        deadline = time.monotonic() + CLOSE_WITHIN_S
        seen_close = False
        while not ws.eof and time.monotonic() < deadline:
            f = ws.recv_frame(max(0.0, deadline - time.monotonic()))
            if f is None:
                break
            if f[1] == OP_CLOSE:
                seen_close = True
            elif seen_close:
                self.fail("frame after the close: %r" % (f,))
            elif f[1] == OP_TEXT:
                self.assertNotEqual(json.loads(f[2]).get("id"), "late")
        self.assertTrue(seen_close and ws.eof, (seen_close, ws.eof))
        self.assertServing()


if __name__ == "__main__":
    unittest.main()
