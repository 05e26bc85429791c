import { test } from 'node:test';
import assert from 'node:assert/strict';
import { layoutLabels, leaderEnd, GAP } from '../js/labels.js';

const overlap = (a, b) => a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;

test('eight labels on one anchor do not overlap and stay in the view', () => {
  const items = Array.from({ length: 9 }, (_, id) => ({ id, ax: 300, ay: 200, w: 150, h: 18 }));
  const out = layoutLabels(items, { w: 640, h: 400 });
  assert.equal(out.length, 9);
  for (const a of out) {
    assert.ok(a.x >= 0 && a.y >= 0 && a.x + a.w <= 640 && a.y + a.h <= 400, JSON.stringify(a));
    for (const b of out) if (a !== b) assert.ok(!overlap(a, b), `${a.id} and ${b.id} overlap`);
  }
  assert.equal(out.crowded, false);
  // The first (the chosen one) gets the place right next to its anchor.
  assert.deepEqual([out[0].x, out[0].y], [308, 191]);
});

test('obstacles are kept clear, also in a small view (the scan finds the room)', () => {
  const obstacles = [{ x: 0, y: 0, w: 390, h: 120 }];
  const items = Array.from({ length: 9 }, (_, id) => ({ id, ax: 20, ay: 130, w: 170, h: 18 }));
  const out = layoutLabels(items, { w: 390, h: 380 }, obstacles);
  for (const a of out) {
    assert.ok(!overlap(a, obstacles[0]), `${a.id} under the obstacle`);
    for (const b of out) if (a !== b) assert.ok(!overlap(a, b), `${a.id} and ${b.id} overlap`);
  }
  assert.ok(GAP > 0);
});

test('the leader ends on the box edge nearest the anchor', () => {
  assert.deepEqual(leaderEnd({ x: 10, y: 10, w: 20, h: 10 }, 0, 15), { x: 10, y: 15 });
  assert.deepEqual(leaderEnd({ x: 10, y: 10, w: 20, h: 10 }, 50, 50), { x: 30, y: 20 });
});

test('too little room is reported as crowded', () => {
  const items = Array.from({ length: 9 }, (_, id) => ({ id, ax: 50, ay: 50, w: 90, h: 30 }));
  assert.equal(layoutLabels(items, { w: 100, h: 100 }).crowded, true);
});
