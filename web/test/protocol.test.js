import { test } from 'node:test';
import assert from 'node:assert/strict';
import { targetMessage, jointsMessage, simpleMessage, pingMessage, parseServerMessage, branchOf, branchLabel, chosenIndex, slotReason } from '../js/protocol.js';

const pose = { position: { x: 0.6, y: 0.1, z: 0.4 }, orientation: { x: 0, y: 0, z: 0, w: 1 } };

test('target message has the protocol fields and nothing positional', () => {
  const m = targetMessage({ id: 't7', seq: 7, pose, live: false });
  assert.deepEqual(m, { op: 'target', id: 't7', seq: 7, pose, live: false });
  const s = targetMessage({ id: 1, seq: 2, pose, seed: { name: ['a', 'b', 'c', 'd', 'e', 'f'], position: [0, 1, 2, 3, 4, 5] }, live: true, branch: 3 });
  assert.equal(s.branch, 3);
  assert.deepEqual(s.seed.position, [0, 1, 2, 3, 4, 5]);
  assert.equal(s.live, true);
});

test('target message rejects a bad branch, pose or seed', () => {
  assert.throws(() => targetMessage({ id: 1, seq: 1, pose, branch: 8 }), /branch/);
  assert.throws(() => targetMessage({ id: 1, seq: 1, pose, branch: 1.5 }), /branch/);
  assert.throws(() => targetMessage({ id: 1, seq: 1, pose: { position: pose.position } }), /orientation/);
  assert.throws(() => targetMessage({ id: 1, seq: 1, pose, seed: { position: [0, 0, 0] } }), /joint_state.position/);
});

test('joints, simple and ping messages', () => {
  assert.deepEqual(jointsMessage({ id: 4, position: [0, 0, 0, 0, 0, 0], live: true }),
    { op: 'joints', id: 4, joint_state: { position: [0, 0, 0, 0, 0, 0] }, live: true });
  assert.deepEqual(simpleMessage('estop', 9), { op: 'estop', id: 9 });
  assert.throws(() => simpleMessage('self_destruct', 1), /unknown op/);
  assert.deepEqual(pingMessage(3, 12.5), { op: 'ping', id: 3, t0: 12.5 });
});

test('server messages are checked before use', () => {
  assert.throws(() => parseServerMessage('{'), /invalid JSON/);
  assert.throws(() => parseServerMessage('[1]'), /not an object/);
  assert.throws(() => parseServerMessage('{"op":"nope"}'), /unknown/);
  assert.throws(() => parseServerMessage('{"op":"ik","solutions":[1,2]}'), /2 solutions, expected 8/);
  assert.equal(parseServerMessage('{"op":"pong","t0":1}').op, 'pong');
  assert.equal(parseServerMessage('{"op":"ack","id":"c1","of":"arm","armed":true}').of, 'arm');
});

test('branch order: index = 4 shoulder + 2 elbow + wrist', () => {
  assert.deepEqual(branchOf(0), { shoulder: 'front', elbow: 'up', wrist: 'noflip' });
  assert.deepEqual(branchOf(5), { shoulder: 'back', elbow: 'up', wrist: 'flip' });
  assert.equal(branchLabel(branchOf(6)), 'back/down/noflip');
});

test('chosen index and invalid-slot reasons', () => {
  assert.equal(chosenIndex({ best_index: 3 }), 3);
  assert.equal(chosenIndex({ best_index: -1 }), -1);
  assert.equal(chosenIndex({}), -1);
  assert.equal(slotReason({ valid: true }), '');
  assert.equal(slotReason({ valid: false, reasons: ['JOINT_LIMIT:j2', 'UNREACHABLE'] }), 'joint 2 limit, unreachable');
  assert.equal(slotReason({ valid: false, reasons: [], status: 'joint_limit' }), 'joint limit');
});
