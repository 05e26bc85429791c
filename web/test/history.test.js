import { test } from 'node:test';
import assert from 'node:assert/strict';
import { JointHistory, percentile } from '../js/history.js';

test('bounded: the oldest samples drop out', () => {
  const h = new JointHistory(4);
  for (let i = 0; i < 10; ++i) h.push(i, [i, 0, 0, 0, 0, -i]);
  const ts = [];
  h.forEachSince(-Infinity, (t, i) => ts.push([t, h.value(i, 0), h.value(i, 5)]));
  assert.deepEqual(ts, [[6, 6, -6], [7, 7, -7], [8, 8, -8], [9, 9, -9]]);
  assert.equal(h.latestTime(), 9);
});

test('window, bad samples and time order', () => {
  const h = new JointHistory(100);
  for (let i = 0; i < 20; ++i) h.push(i * 0.5, [0, 0, 0, 0, 0, 0]);
  let n = 0;
  h.forEachSince(9.5 - 2, () => { n += 1; });
  assert.equal(n, 5);
  assert.equal(h.push(NaN, [0, 0, 0, 0, 0, 0]), false);
  assert.equal(h.push(20, [0, 0]), false);
  assert.equal(h.push(1, [0, 0, 0, 0, 0, 0]), false, 'time went backwards');
  assert.throws(() => new JointHistory(1), /capacity/);
  h.clear();
  assert.ok(Number.isNaN(h.latestTime()));
});

test('percentile by nearest rank', () => {
  const v = Array.from({ length: 100 }, (_, i) => 100 - i);
  assert.equal(percentile(v, 95), 95);
  assert.equal(percentile(v, 50), 50);
  assert.equal(percentile([7], 95), 7);
  assert.ok(Number.isNaN(percentile([], 95)));
});
