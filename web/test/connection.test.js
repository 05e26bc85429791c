import { test } from 'node:test';
import assert from 'node:assert/strict';
import { Connection, backoffDelay } from '../js/connection.js';

class FakeSocket {
  static all = [];
  constructor(url, protocol) { this.url = url; this.requested = protocol; this.readyState = 0; this.sent = []; this.protocol = ''; FakeSocket.all.push(this); }
  send(s) { this.sent.push(s); }
  close() { this.readyState = 3; this.onclose?.({ code: 1000, reason: '' }); }
  serverOpens(protocol = 'ik6r.v1') { this.readyState = 1; this.protocol = protocol; this.onopen?.(); }
  serverSends(data) { this.onmessage?.({ data }); }
  serverDrops() { this.readyState = 3; this.onclose?.({ code: 1006, reason: '' }); }
}

function fakeTimers() {
  const t = { queue: [], setTimeout(fn, ms) { t.queue.push({ fn, ms }); return t.queue.length; }, clearTimeout(id) { t.queue[id - 1] = null; } };
  t.runNext = () => { const job = t.queue.find(Boolean); t.queue[t.queue.indexOf(job)] = null; job.fn(); return job.ms; };
  return t;
}

test('backoff doubles and is capped', () => {
  assert.deepEqual([0, 1, 2, 3, 4, 5, 10].map((a) => backoffDelay(a)), [250, 500, 1000, 2000, 4000, 4000, 4000]);
});

test('asks for ik6r.v1, delivers parsed messages, reports bad ones', () => {
  FakeSocket.all = [];
  const got = [], bad = [], status = [];
  const c = new Connection({ url: 'ws://x/ws', WebSocketImpl: FakeSocket, onMessage: (m) => got.push(m.op), onBadMessage: (e) => bad.push(e), onStatus: (s) => status.push(s), timers: fakeTimers() });
  c.open();
  const ws = FakeSocket.all[0];
  assert.equal(ws.requested, 'ik6r.v1');
  assert.equal(c.send({ op: 'ping' }), false, 'not open yet');
  ws.serverOpens();
  assert.equal(c.send({ op: 'ping' }), true);
  assert.deepEqual(JSON.parse(ws.sent[0]), { op: 'ping' });
  ws.serverSends('{"op":"hello"}');
  ws.serverSends('garbage');
  ws.serverSends(new ArrayBuffer(2));
  assert.deepEqual(got, ['hello']);
  assert.equal(bad.length, 2);
  assert.deepEqual(status, ['connecting', 'connected']);
});

test('reconnects after a drop with backoff; close stops it', () => {
  FakeSocket.all = [];
  const timers = fakeTimers();
  const status = [];
  const c = new Connection({ url: 'ws://x/ws', WebSocketImpl: FakeSocket, onMessage: () => {}, onStatus: (s) => status.push(s), timers });
  c.open();
  FakeSocket.all[0].serverOpens();
  FakeSocket.all[0].serverDrops();
  assert.equal(status.at(-1), 'lost');
  assert.equal(timers.runNext(), 250);
  assert.equal(FakeSocket.all.length, 2);
  FakeSocket.all[1].serverDrops();
  assert.equal(timers.runNext(), 500);
  FakeSocket.all[2].serverOpens();
  assert.equal(status.at(-1), 'connected');
  FakeSocket.all[2].serverDrops();
  assert.equal(timers.queue.filter(Boolean)[0].ms, 250, 'a successful open resets the backoff');
  c.close();
  assert.equal(timers.queue.filter(Boolean).length, 0);
});

test('a server that picks another subprotocol is refused', () => {
  FakeSocket.all = [];
  const bad = [];
  const c = new Connection({ url: 'ws://x/ws', WebSocketImpl: FakeSocket, onMessage: () => {}, onBadMessage: (e) => bad.push(e), timers: fakeTimers() });
  c.open();
  FakeSocket.all[0].serverOpens('other.v9');
  assert.match(bad[0], /other.v9/);
  assert.equal(c.isOpen(), false);
});
