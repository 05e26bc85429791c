import { test } from 'node:test';
import assert from 'node:assert/strict';
import { targetMessage, jointsMessage, simpleMessage, pingMessage, enableMessage, parseServerMessage, branchLabel, chosenIndex, slotReason, slotLabel } from '../js/protocol.js';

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
  assert.deepEqual(simpleMessage('jog_stop', 'k'), { op: 'jog_stop', id: 'k' });
  assert.throws(() => simpleMessage('self_destruct', 1), /unknown op/);
  assert.deepEqual(enableMessage(true), { op: 'enable', held: true });
  assert.deepEqual(enableMessage(false, 'd1'), { op: 'enable', id: 'd1', held: false });
  assert.throws(() => enableMessage('yes'), /held/);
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

test('a branch reads shoulder/elbow/wrist', () => {
  assert.equal(branchLabel({ shoulder: 'back', elbow: 'down', wrist: 'noflip' }), 'back/down/noflip');
});

test('chosen index and invalid-slot reasons', () => {
  assert.equal(chosenIndex({ best_index: 3 }), 3);
  assert.equal(chosenIndex({ best_index: -1 }), -1);
  assert.equal(chosenIndex({}), -1);
  assert.equal(slotReason({ valid: true }), '');
  assert.equal(slotReason({ valid: false, reasons: ['JOINT_LIMIT:j2', 'UNREACHABLE'] }), 'joint 2 limit, unreachable');
  assert.equal(slotReason({ valid: false, reasons: [], status: 'joint_limit' }), 'joint limit');
});

test('jog messages: the Cartesian and the joint form, within the server bounds', async () => {
  const { jogMessage, jointJogMessage, jogBoundsOf } = await import('../js/protocol.js');
  // The hello's jog_bounds as docs/protocol.md gives them (test_websocket.py pins the server's).
  const bounds = jogBoundsOf({ op: 'hello', jog_bounds: { linear_m: 0.01, angular_rad: 0.05, joint_rad: 0.05 } });
  assert.deepEqual(bounds, { linear: 0.01, angular: 0.05, joint: 0.05 });
  assert.equal(jogBoundsOf({ op: 'hello' }), null);
  assert.equal(jogBoundsOf({ op: 'hello', jog_bounds: { linear_m: 0.01, angular_rad: -1, joint_rad: 0.05 } }), null);
  assert.throws(() => jogMessage({ id: 1, live: true, linear: { x: 0.001, y: 0, z: 0 } }), /jog bounds/);
  assert.throws(() => jointJogMessage({ id: 1, live: true, delta: [0, 0, 0, 0, 0, 0] }), /jog bounds/);
  assert.deepEqual(jogMessage({ id: 'g1', seq: 3, live: true, bounds, linear: { x: 0.005, y: 0, z: 0 }, frame: 'tool' }),
    { op: 'jog', id: 'g1', seq: 3, live: true, cartesian: { linear: { x: 0.005, y: 0, z: 0 } }, frame: 'tool' });
  assert.deepEqual(jogMessage({ id: 'g2', live: false, bounds, angular: { x: 0, y: 0, z: -0.02 } }),
    { op: 'jog', id: 'g2', live: false, cartesian: { angular: { x: 0, y: 0, z: -0.02 } }, frame: 'base' });
  assert.deepEqual(jointJogMessage({ id: 'g3', seq: 4, live: true, bounds, names: ['a', 'b', 'c', 'd', 'e', 'f'], delta: [0, 0.05, 0, 0, 0, 0] }),
    { op: 'jog', id: 'g3', seq: 4, live: true, joint_delta: { name: ['a', 'b', 'c', 'd', 'e', 'f'], position: [0, 0.05, 0, 0, 0, 0] } });
  assert.throws(() => jogMessage({ id: 1, live: true, bounds }), /cartesian/);
  assert.throws(() => jogMessage({ id: 1, live: true, bounds, linear: { x: 0.011, y: 0, z: 0 } }), /cartesian.linear/);
  assert.throws(() => jogMessage({ id: 1, live: true, bounds, angular: { x: 0.04, y: 0.04, z: 0 } }), /cartesian.angular/);
  assert.throws(() => jogMessage({ id: 1, live: true, bounds, linear: { x: NaN, y: 0, z: 0 } }), /cartesian.linear/);
  assert.throws(() => jogMessage({ id: 1, live: true, bounds, linear: { x: 0, y: 0, z: 0.001 }, frame: 'world' }), /frame/);
  assert.throws(() => jogMessage({ id: 1, seq: 1.5, live: true, bounds, linear: { x: 0, y: 0, z: 0.001 } }), /seq/);
  assert.throws(() => jointJogMessage({ id: 1, live: true, bounds, delta: [0, 0, -0.06, 0, 0, 0] }), /joint_delta.position\[2\]/);
  assert.throws(() => jointJogMessage({ id: 1, live: true, bounds, delta: [0, 0, 0] }), /position/);
  assert.equal(parseServerMessage('{"op":"jog","id":"g1","accepted":true}').op, 'jog');
});

test('slot labels: the chosen one says so, an invalid one says why and, chosen, that it is not sent', () => {
  // Slots as replies carry them: the branch in the server's words.
  const b = (shoulder, elbow, wrist) => ({ shoulder, elbow, wrist });
  assert.deepEqual(slotLabel({ valid: true, branch: b('front', 'up', 'noflip') }, 0), { text: '0 front/up/noflip', short: '0', valid: true });
  assert.deepEqual(slotLabel({ valid: true, branch: b('front', 'up', 'flip') }, 1, { chosen: true }), { text: '1 front/up/flip · chosen', short: '1 chosen', valid: true });
  assert.deepEqual(slotLabel({ valid: false, branch: b('front', 'down', 'noflip'), reasons: ['JOINT_LIMIT:j3'] }, 2), { text: '2 front/down/noflip ✕ joint 3 limit', short: '2 ✕', valid: false });
  assert.deepEqual(slotLabel({ valid: false, branch: b('front', 'up', 'noflip'), reasons: ['UNREACHABLE'], status: 'approximate' }, 0, { chosen: true }),
    { text: '0 front/up/noflip · NOT VALID (unreachable): not sent', short: '0 NOT VALID: not sent', valid: false });
});

test('identify: names are cleaned to 1-40 bytes without control characters', async () => {
  const { cleanName, identifyMessage, handoverMessage, whoText } = await import('../js/protocol.js');
  assert.equal(cleanName('  alice\n '), 'alice');
  assert.equal(cleanName(''), null);
  assert.equal(cleanName(null), null);
  assert.equal(new TextEncoder().encode(cleanName('ü'.repeat(30))).length, 40);
  assert.deepEqual(identifyMessage('bob', 'n1'), { op: 'identify', id: 'n1', name: 'bob' });
  assert.throws(() => identifyMessage('  '), RangeError);
  assert.deepEqual(handoverMessage(true, 'h1'), { op: 'handover', id: 'h1', accept: true });
  assert.equal(whoText('ws-12345678abc', null), 'ws-12345');
  assert.equal(whoText('ws-1', 'alice'), 'alice');
  assert.equal(whoText(null, null), null);
});
