import { test } from 'node:test';
import assert from 'node:assert/strict';
import { TargetCoalescer } from '../js/coalesce.js';

function harness(opts = {}) {
  const sent = [];
  const c = new TargetCoalescer({ send: (t, seq) => { if (opts.refuse) return false; sent.push({ t, seq }); return true; }, replyTimeoutMs: 100 });
  return { c, sent };
}

test('one target in flight; newer inputs replace the pending one', () => {
  const { c, sent } = harness();
  c.submit('a', 0);
  c.submit('b', 1);
  c.submit('c', 2);
  assert.deepEqual(sent.map((s) => s.t), ['a']);
  const inputAt = c.reply(1, 5);
  assert.equal(inputAt, 0);
  assert.deepEqual(sent.map((s) => s.t), ['a', 'c']);
  assert.equal(sent[1].seq, 2);
  // The latency of 'c' counts from the first input folded into it ('b' at t=1).
  assert.equal(c.reply(2, 9), 1);
});

test('a lost reply releases the next target after the timeout', () => {
  const { c, sent } = harness();
  c.submit('a', 0);
  c.submit('b', 10);
  c.tick(50, null);
  assert.equal(sent.length, 1);
  c.tick(101, null);
  assert.deepEqual(sent.map((s) => s.t), ['a', 'b']);
});

test('stale replies neither double-send nor report latency', () => {
  const { c, sent } = harness();
  c.submit('a', 0);
  c.reply(1, 1);
  assert.equal(c.reply(1, 2), null);
  assert.equal(sent.length, 1);
});

test('keepalive re-sends the last target when nothing went out for the interval, only when asked', () => {
  const { c, sent } = harness();
  c.submit('a', 0);
  c.reply(1, 1);
  c.tick(30, 50);
  assert.equal(sent.length, 1);
  c.tick(60, 50);
  assert.equal(sent.length, 2);
  assert.equal(sent[1].t, 'a');
  assert.equal(c.reply(2, 61), null, 'a repeat is no latency sample');
  c.tick(200, null);
  assert.equal(sent.length, 2, 'no keepalive in preview');
});

test('keepalive does not wait for a slow reply (the stale timeout is the server clock)', () => {
  const { c, sent } = harness();
  c.submit('a', 0);          // in flight, reply slow
  c.submit('b', 10);         // pending behind it
  c.tick(40, 50);
  assert.equal(sent.length, 1, 'within the interval the in-flight limit holds');
  c.tick(55, 50);
  assert.deepEqual(sent.map((s) => s.t), ['a', 'b'], 'the newest target goes out');
  c.tick(110, 50);
  assert.deepEqual(sent.map((s) => s.t), ['a', 'b', 'b'], 'and is repeated while replies are late');
  assert.equal(c.reply(2, 111), 10, 'the answer to b still reports its input time');
});

test('a send that fails keeps the target pending; reset forgets everything', () => {
  const sent = [];
  let up = false;
  const c = new TargetCoalescer({ send: (t, seq) => { if (!up) return false; sent.push({ t, seq }); return true; } });
  c.submit('a', 0);
  assert.equal(sent.length, 0);
  up = true;
  c.flush(1);
  assert.equal(sent.length, 1);
  c.reset();
  c.tick(1000, 50);
  assert.equal(sent.length, 1, 'nothing re-sent after a reset');
});

test('messages without a reply are not throttled by the in-flight limit', () => {
  const sent = [];
  const c = new TargetCoalescer({ send: (t, seq) => { sent.push({ t, seq }); return 'noreply'; } });
  c.submit('j1', 0);
  c.submit('j2', 1);
  c.submit('j3', 2);
  assert.deepEqual(sent.map((s) => s.t), ['j1', 'j2', 'j3']);
  assert.deepEqual(sent.map((s) => s.seq), [1, 2, 3]);
});

test('a failed send does not burn a sequence number', () => {
  let up = false;
  const seqs = [];
  const c = new TargetCoalescer({ send: (t, seq) => { if (!up) return false; seqs.push(seq); return true; } });
  c.submit('a', 0);
  c.flush(1);
  up = true;
  c.flush(2);
  assert.deepEqual(seqs, [1]);
});

test('paced: inputs wait for the period; the keepalive makes it a steady stream', () => {
  const { c, sent } = harness();
  c.pace(20);
  c.submit('a', 0);
  assert.deepEqual(sent.map((s) => s.t), ['a']);
  c.reply(1, 2);
  c.submit('b', 3);
  c.submit('c', 5);
  assert.equal(sent.length, 1, 'nothing before the period');
  c.tick(14, 20);
  assert.equal(sent.length, 1);
  c.tick(16, 20);  // 3/4 of the period: due (a timer tick a little early)
  assert.deepEqual(sent.map((s) => s.t), ['a', 'c']);
  // Nothing new, no reply: the newest target again each period.
  c.tick(36, 20);
  c.tick(56, 20);
  assert.deepEqual(sent.map((s) => s.t), ['a', 'c', 'c', 'c']);
  c.pace(null);
  c.submit('d', 57);
  c.reply(Infinity, 57);
  assert.equal(sent.at(-1).t, 'd', 'unpaced: at once');
});
