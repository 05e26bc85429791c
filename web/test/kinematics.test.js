import { test } from 'node:test';
import assert from 'node:assert/strict';
import { armFromRobot, forwardFrames, linkPoints, flangePose } from '../js/kinematics.js';
import { quatAngle, rpyToQuat } from '../js/pose.js';

const close = (a, b, tol = 1e-12, what = '') => assert.ok(Math.abs(a - b) <= tol, `${what} ${a} != ${b}`);

// The paper's arm (solver/include/ik6r/arm.hpp paperArm) as /robot describes it: its frame
// chain as the server writes it (backend/wire robotJson), from the geometry, the directions
// and the offsets given here.
const D = Math.PI / 180;
const paper = {
  geometry: { d1: 0.081, a1: 0.077, a2: 0.520, a3: 0.066, d4: 0.409, d6: 0.180 },
  direction: [1, 1, 1, 1, 1, 1],
  offset: [0, 0, 0, 0, 0, 0],
};
function robotOf({ geometry = paper.geometry, direction = paper.direction, offset = paper.offset, ...rest } = {}) {
  const g = geometry;
  const origins = [[0, 0, g.d1], [g.a1, 0, 0], [-g.a2, 0, 0], [0, 0, g.a3], [g.d4, 0, 0], [g.d6, 0, 0]];
  const axes = [[0, 0, 1], [0, 1, 0], [0, -1, 0], [1, 0, 0], [0, -1, 0], [1, 0, 0]];
  return {
    name: 'paper',
    joint_names: ['joint1', 'joint2', 'joint3', 'joint4', 'joint5', 'joint6'],
    chain: origins.map((origin, i) => ({ joint: `joint${i + 1}`, origin, axis: axes[i], direction: direction[i], offset: offset[i] })),
    tool: { position: { x: 0, y: 0, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } },
    limits: { lower: [-90 * D, 0, 0, -180 * D, -90 * D, -Math.PI], upper: [90 * D, 180 * D, 180 * D, 180 * D, 90 * D, Math.PI],
      continuous: [false, false, false, false, false, true] },
    ...rest,
  };
}
const paperRobot = robotOf();

test('upright arm (phi2 = phi3 = 90 deg): flange by hand from the frame chain', () => {
  const arm = armFromRobot(paperRobot);
  const { frames } = forwardFrames(arm, [0, Math.PI / 2, Math.PI / 2, 0, 0, 0]);
  const p = frames[6].p;
  close(p[0], 0.077 + 0.409 + 0.180, 1e-12, 'x');
  close(p[1], 0, 1e-12, 'y');
  close(p[2], 0.081 + 0.520 + 0.066, 1e-12, 'z');
  close(frames[2].p[0], 0.077); close(frames[2].p[2], 0.081);
  close(frames[3].p[2], 0.081 + 0.520, 1e-12, 'elbow height');
  close(quatAngle(flangePose(arm, [0, Math.PI / 2, Math.PI / 2, 0, 0, 0]).orientation, { x: 0, y: 0, z: 0, w: 1 }), 0, 1e-7);
});

test('joint 1 turns the whole arm about z', () => {
  const arm = armFromRobot(paperRobot);
  const pose = flangePose(arm, [Math.PI / 2, Math.PI / 2, Math.PI / 2, 0, 0, 0]);
  close(pose.position.x, 0, 1e-12); close(pose.position.y, 0.666, 1e-12); close(pose.position.z, 0.667, 1e-12);
  close(quatAngle(pose.orientation, rpyToQuat({ roll: 0, pitch: 0, yaw: Math.PI / 2 })), 0, 1e-7);
});

test('direction and offset map q to the model angle phi', () => {
  const flipped = armFromRobot(robotOf({ direction: [-1, 1, 1, 1, 1, 1], offset: [0, Math.PI / 2, 0, 0, 0, 0] }));
  const plain = armFromRobot(paperRobot);
  const a = flangePose(flipped, [-0.3, 0.2, 1.0, 0.1, 0.2, 0.3]);
  const b = flangePose(plain, [0.3, 0.2 + Math.PI / 2, 1.0, 0.1, 0.2, 0.3]);
  close(a.position.x, b.position.x, 1e-12); close(a.position.y, b.position.y, 1e-12); close(a.position.z, b.position.z, 1e-12);
  close(quatAngle(a.orientation, b.orientation), 0, 1e-7);
});

test('link lengths stay the geometry for any joints; rotations stay orthonormal', () => {
  const arm = armFromRobot(paperRobot);
  const g = paper.geometry;
  let seed = 11;
  const rnd = () => { seed = (seed * 16807) % 2147483647; return seed / 2147483647; };
  const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  for (let k = 0; k < 200; ++k) {
    const q = Array.from({ length: 6 }, () => (rnd() * 2 - 1) * Math.PI);
    const { frames, frame6 } = forwardFrames(arm, q);
    const elbowCorner = frames[4].p;
    close(dist(frames[1].p, frames[0].p), g.d1, 1e-12, 'd1');
    close(dist(frames[2].p, frames[1].p), g.a1, 1e-12, 'a1');
    close(dist(frames[3].p, frames[2].p), g.a2, 1e-12, 'a2');
    close(dist(elbowCorner, frames[3].p), g.a3, 1e-12, 'a3');
    close(dist(frames[5].p, elbowCorner), g.d4, 1e-12, 'd4');
    close(dist(frame6, frames[5].p), g.d6, 1e-12, 'd6');
    // Joint 4 turns about the forearm: it moves neither frame 4 nor the wrist point.
    const q4 = q.slice(); q4[3] += 0.7;
    const f4 = forwardFrames(arm, q4).frames;
    close(dist(f4[4].p, frames[4].p), 0, 1e-12, 'joint 4 moves frame 4');
    close(dist(f4[5].p, frames[5].p), 0, 1e-12, 'joint 4 moves the wrist point');
    // Joint 6 turns about the tool axis: it never moves the flange origin (tool identity).
    const q2 = q.slice(); q2[5] += 1.0;
    const p2 = forwardFrames(arm, q2).frames[6].p;
    close(dist(p2, frames[6].p), 0, 1e-12, 'joint 6 moves the flange origin');
    for (const f of frames) {
      for (let i = 0; i < 3; ++i) for (let j = 0; j < 3; ++j) {
        const d = f.R[0][i] * f.R[0][j] + f.R[1][i] * f.R[1][j] + f.R[2][i] * f.R[2][j];
        close(d, i === j ? 1 : 0, 1e-12);
      }
    }
  }
});

test('tool offset is applied in the flange frame', () => {
  const arm = armFromRobot({ ...paperRobot, tool: { position: { x: 0.1, y: 0, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } } });
  const pose = flangePose(arm, [0, Math.PI / 2, Math.PI / 2, 0, 0, 0]);
  close(pose.position.x, 0.766, 1e-12);
  assert.equal(linkPoints(arm, [0, Math.PI / 2, Math.PI / 2, 0, 0, 0]).length, 8);
});

test('zero-length links are dropped from the drawn polyline', () => {
  const arm = armFromRobot(robotOf({ geometry: { ...paper.geometry, a1: 0, a3: 0 } }));
  assert.equal(linkPoints(arm, [0, 1, 1, 0, 0, 0]).length, 5);  // no a1, no a3, no tool
});

test('bad descriptions and joints are rejected with the field named', () => {
  assert.throws(() => armFromRobot(robotOf({ geometry: { ...paper.geometry, d4: 'x' } })), /robot.chain\[4\].origin/);
  assert.throws(() => armFromRobot(robotOf({ direction: [1, 1] })), /robot.chain\[2\].direction/);
  assert.throws(() => armFromRobot({ ...paperRobot, chain: paperRobot.chain.slice(0, 5) }), /robot.chain: expected 6/);
  assert.throws(() => armFromRobot({ ...paperRobot, chain: paperRobot.chain.map((l, i) => (i === 1 ? { ...l, axis: [0, 2, 0] } : l)) }), /robot.chain\[1\].axis/);
  assert.throws(() => armFromRobot({ ...paperRobot, limits: {} }), /limits.lower/);
  assert.throws(() => forwardFrames(armFromRobot(paperRobot), [0, 0, 0, 0, 0, NaN]), /joints/);
});
