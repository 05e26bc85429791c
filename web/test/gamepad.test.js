import { test } from 'node:test';
import assert from 'node:assert/strict';
import { padJog, shaped, firstPad, PAD_DEADZONE } from '../js/gamepad.js';

const steps = { linear: 0.01, angular: 0.02 };
// The server's jog bounds as its hello gives them (protocol.js jogBoundsOf).
const bounds = { linear: 0.01, angular: 0.05, joint: 0.05 };
const btn = (p) => ({ pressed: p, value: p ? 1 : 0 });

test('rest noise is no jog; full deflection is one step', () => {
  assert.equal(shaped(PAD_DEADZONE / 2), 0);
  assert.equal(shaped(1), 1);
  assert.equal(shaped(-1), -1);
  const mouse = { mapping: '', axes: [0.05, 0, 0, 0, 0, 0], buttons: [btn(true)] };
  assert.deepEqual(padJog(mouse, steps, bounds), { deadman: true, inc: null });
  mouse.axes = [1, 0, 0, 0, 0, -1];
  const { inc } = padJog(mouse, steps, bounds);
  assert.deepEqual(inc.linear, { x: 0.01, y: 0, z: 0 });
  assert.deepEqual(inc.angular, { x: 0, y: 0, z: -0.02 });
});

test('increments stay inside the jog op bounds (10 mm, 0.05 rad)', () => {
  const big = { linear: 0.05, angular: 0.5 };
  const { inc } = padJog({ mapping: '', axes: [1, 1, 1, 1, 1, 1], buttons: [btn(false)] }, big, bounds);
  assert.ok(Math.abs(Math.hypot(inc.linear.x, inc.linear.y, inc.linear.z) - 0.01) < 1e-12);
  assert.ok(Math.abs(Math.hypot(inc.angular.x, inc.angular.y, inc.angular.z) - 0.05) < 1e-12);
});

test('standard pad: stick up is +x, the A button the dead-man', () => {
  const pad = { mapping: 'standard', axes: [0, -1, 0, 0], buttons: [btn(false)] };
  const r = padJog(pad, steps, bounds);
  assert.equal(r.deadman, false);
  assert.deepEqual(r.inc.linear, { x: 0.01, y: -0, z: -0 });
  assert.equal(firstPad([null, pad]), pad);
  assert.equal(firstPad([null]), null);
});
