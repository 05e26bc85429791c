import { test } from 'node:test';
import assert from 'node:assert/strict';
import { jogFromKey, isTypingTarget, isFormControl, applyJog, quatFromRotationVector, jointDelta, JOG_KEYS, LINEAR_STEPS_M, ANGULAR_STEPS_RAD, DEFAULT_STEPS } from '../js/jog.js';
import { jogBoundsOf } from '../js/protocol.js';
import { quatToMatrix, quatAngle, rpyToQuat } from '../js/pose.js';

const steps = { linear: 0.005, angular: 0.01 };
const key = (code, mods = {}) => ({ code, key: code, shiftKey: false, ctrlKey: false, altKey: false, metaKey: false, ...mods });
const near = (a, b, tol = 1e-12) => assert.ok(Math.abs(a - b) <= tol, `${a} != ${b}`);

test('arrows are x/y, Page keys z, each with its sign', () => {
  assert.deepEqual(jogFromKey(key('ArrowUp'), steps), { linear: { x: 0.005, y: 0, z: 0 } });
  assert.deepEqual(jogFromKey(key('ArrowDown'), steps), { linear: { x: -0.005, y: 0, z: 0 } });
  assert.deepEqual(jogFromKey(key('ArrowLeft'), steps), { linear: { x: 0, y: 0.005, z: 0 } });
  assert.deepEqual(jogFromKey(key('ArrowRight'), steps), { linear: { x: 0, y: -0.005, z: 0 } });
  assert.deepEqual(jogFromKey(key('PageUp'), steps), { linear: { x: 0, y: 0, z: 0.005 } });
  assert.deepEqual(jogFromKey(key('PageDown'), steps), { linear: { x: 0, y: 0, z: -0.005 } });
});

test('Shift turns the same key into a turn about that axis', () => {
  assert.deepEqual(jogFromKey(key('ArrowUp', { shiftKey: true }), steps), { angular: { x: 0.01, y: 0, z: 0 } });
  assert.deepEqual(jogFromKey(key('ArrowRight', { shiftKey: true }), steps), { angular: { x: 0, y: -0.01, z: 0 } });
  assert.deepEqual(jogFromKey(key('PageUp', { shiftKey: true }), steps), { angular: { x: 0, y: 0, z: 0.01 } });
});

test('e-stop keys, other keys and browser shortcuts are not jog keys', () => {
  for (const code of ['Escape', 'Space', 'KeyA', 'Enter', 'Tab']) assert.equal(jogFromKey(key(code), steps), null, code);
  assert.equal(jogFromKey(key('ArrowUp', { ctrlKey: true }), steps), null);
  assert.equal(jogFromKey(key('ArrowUp', { altKey: true }), steps), null);
  assert.equal(jogFromKey(key('PageDown', { metaKey: true }), steps), null);
  assert.ok(!('Escape' in JOG_KEYS) && !('Space' in JOG_KEYS));
});

test('the default steps are the middle ones', () => {
  assert.deepEqual(jogFromKey(key('ArrowUp')), { linear: { x: DEFAULT_STEPS.linear, y: 0, z: 0 } });
  assert.ok(LINEAR_STEPS_M.includes(DEFAULT_STEPS.linear) && ANGULAR_STEPS_RAD.includes(DEFAULT_STEPS.angular));
});

test('every offered step fits in one server jog message', () => {
  // The hello's jog_bounds as docs/protocol.md gives them (test_websocket.py pins the server's).
  const JOG_BOUNDS = jogBoundsOf({ op: 'hello', jog_bounds: { linear_m: 0.01, angular_rad: 0.05, joint_rad: 0.05 } });
  for (const s of LINEAR_STEPS_M) assert.ok(s > 0 && s <= JOG_BOUNDS.linear, `${s}`);
  for (const s of ANGULAR_STEPS_RAD) assert.ok(s > 0 && s <= JOG_BOUNDS.angular && s <= JOG_BOUNDS.joint, `${s}`);
});

test('fields the operator types into keep their keys; sliders and buttons do not', () => {
  assert.equal(isTypingTarget({ tagName: 'INPUT', type: 'number' }), true);
  assert.equal(isTypingTarget({ tagName: 'input', type: 'text' }), true);
  assert.equal(isTypingTarget({ tagName: 'INPUT' }), true);  // no type is text
  assert.equal(isTypingTarget({ tagName: 'TEXTAREA' }), true);
  assert.equal(isTypingTarget({ tagName: 'SELECT' }), true);
  assert.equal(isTypingTarget({ tagName: 'DIV', isContentEditable: true }), true);
  assert.equal(isTypingTarget({ tagName: 'INPUT', type: 'range' }), false);
  assert.equal(isTypingTarget({ tagName: 'INPUT', type: 'checkbox' }), false);
  assert.equal(isTypingTarget({ tagName: 'BUTTON' }), false);
  assert.equal(isTypingTarget({ tagName: 'BODY' }), false);
  assert.equal(isTypingTarget(null), false);
});

const pose = { position: { x: 0.5, y: 0.1, z: 0.3 }, orientation: rpyToQuat({ roll: 0.3, pitch: -0.4, yaw: 1.1 }) };
const R = quatToMatrix(pose.orientation);

test('base frame: the position moves along the base axes, the orientation is kept', () => {
  const p = applyJog(pose, { linear: { x: 0.005, y: 0, z: -0.001 } }, 'base');
  near(p.position.x, 0.505); near(p.position.y, 0.1); near(p.position.z, 0.299);
  assert.ok(quatAngle(p.orientation, pose.orientation) < 1e-7);
  assert.deepEqual(pose.position, { x: 0.5, y: 0.1, z: 0.3 }, 'the input pose is not changed');
});

test('tool frame: the position moves along the pose\'s own axes', () => {
  const p = applyJog(pose, { linear: { x: 0, y: 0, z: 0.01 } }, 'tool');
  near(p.position.x, 0.5 + 0.01 * R[0][2]); near(p.position.y, 0.1 + 0.01 * R[1][2]); near(p.position.z, 0.3 + 0.01 * R[2][2]);
  assert.ok(quatAngle(p.orientation, pose.orientation) < 1e-7);
});

test('turns: base Rot(w) R, tool R Rot(w), about the flange point', () => {
  const w = { x: 0, y: 0, z: 0.05 };
  const b = applyJog(pose, { angular: w }, 'base');
  const t = applyJog(pose, { angular: w }, 'tool');
  assert.deepEqual(b.position, pose.position);
  assert.deepEqual(t.position, pose.position);
  near(quatAngle(b.orientation, pose.orientation), 0.05, 1e-9);
  near(quatAngle(t.orientation, pose.orientation), 0.05, 1e-9);
  // Base: the tool's x axis turns about the base z, its z component unchanged.
  const Rb = quatToMatrix(b.orientation);
  near(Rb[2][0], R[2][0], 1e-12);
  near(Math.atan2(Rb[1][0], Rb[0][0]) - Math.atan2(R[1][0], R[0][0]), 0.05, 1e-9);
  // Tool: the tool's own z axis stays put.
  const Rt = quatToMatrix(t.orientation);
  for (let i = 0; i < 3; ++i) near(Rt[i][2], R[i][2], 1e-12);
});

test('ten increments add up to one of ten times the size', () => {
  let p = pose;
  for (let k = 0; k < 10; ++k) p = applyJog(p, { linear: { x: 0.001, y: 0.002, z: 0 }, angular: { x: 0.004, y: 0, z: 0 } }, 'tool');
  const q = applyJog(pose, { linear: { x: 0, y: 0, z: 0 }, angular: { x: 0.04, y: 0, z: 0 } }, 'tool');
  near(quatAngle(p.orientation, q.orientation), 0, 1e-9);
});

test('rotation vector quaternion', () => {
  const q = quatFromRotationVector({ x: 0, y: Math.PI / 2, z: 0 });
  near(q.y, Math.SQRT1_2); near(q.w, Math.SQRT1_2);
  assert.deepEqual(quatFromRotationVector({ x: 0, y: 0, z: 0 }), { x: 0, y: 0, z: 0, w: 1 });
  assert.throws(() => applyJog(pose, {}, 'world'), /frame/);
});

test('joint delta', () => {
  assert.deepEqual(jointDelta(2, -0.01), [0, 0, -0.01, 0, 0, 0]);
  assert.throws(() => jointDelta(6, 0.01), /joint/);
});

test('Space is the e-stop only when no form control has focus', () => {
  for (const el of [{ tagName: 'BUTTON' }, { tagName: 'INPUT', type: 'checkbox' }, { tagName: 'INPUT', type: 'range' },
    { tagName: 'SELECT' }, { tagName: 'TEXTAREA' }, { tagName: 'A', href: 'x' }, { tagName: 'DIV', getAttribute: () => 'button' },
    { tagName: 'DIV', isContentEditable: true }]) assert.equal(isFormControl(el), true, JSON.stringify(el));
  for (const el of [null, undefined, { tagName: 'BODY', getAttribute: () => null }, { tagName: 'CANVAS' }, { tagName: 'A' }, { tagName: 'DIV' }]) {
    assert.equal(isFormControl(el), false, JSON.stringify(el));
  }
});
