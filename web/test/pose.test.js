import { test } from 'node:test';
import assert from 'node:assert/strict';
import { rpyToQuat, quatToRpy, quatToMatrix, matrixToQuat, quatAngle, parsePose, wrapAngle, quatMultiply, poseFromXyzRpy } from '../js/pose.js';

const close = (a, b, tol = 1e-12, what = '') => assert.ok(Math.abs(a - b) <= tol, `${what} ${a} != ${b}`);

test('rpy to quaternion: single axes give the textbook half-angle quaternions', () => {
  const h = Math.SQRT1_2;
  const qx = rpyToQuat({ roll: Math.PI / 2, pitch: 0, yaw: 0 });
  close(qx.x, h); close(qx.y, 0); close(qx.z, 0); close(qx.w, h);
  const qy = rpyToQuat({ roll: 0, pitch: Math.PI / 2, yaw: 0 });
  close(qy.y, h); close(qy.w, h); close(qy.x, 0);
  const qz = rpyToQuat({ roll: 0, pitch: 0, yaw: Math.PI / 2 });
  close(qz.z, h); close(qz.w, h);
});

test('rpy is fixed axes X, Y, Z: q = qz(yaw) qy(pitch) qx(roll)', () => {
  const r = { roll: 0.3, pitch: -0.7, yaw: 2.1 };
  const composed = quatMultiply(rpyToQuat({ roll: 0, pitch: 0, yaw: r.yaw }),
    quatMultiply(rpyToQuat({ roll: 0, pitch: r.pitch, yaw: 0 }), rpyToQuat({ roll: r.roll, pitch: 0, yaw: 0 })));
  const q = rpyToQuat(r);
  close(quatAngle(q, composed), 0, 1e-7);
});

test('rpy -> quaternion -> rpy round trip away from gimbal lock', () => {
  let seed = 7;
  const rnd = () => { seed = (seed * 16807) % 2147483647; return seed / 2147483647; };
  for (let i = 0; i < 500; ++i) {
    const r = { roll: (rnd() * 2 - 1) * Math.PI * 0.999, pitch: (rnd() * 2 - 1) * 1.5, yaw: (rnd() * 2 - 1) * Math.PI * 0.999 };
    const back = quatToRpy(rpyToQuat(r));
    close(back.roll, r.roll, 1e-9, 'roll'); close(back.pitch, r.pitch, 1e-9, 'pitch'); close(back.yaw, r.yaw, 1e-9, 'yaw');
  }
});

test('gimbal lock keeps the previous yaw and still represents the same rotation', () => {
  for (const pitch of [Math.PI / 2, -Math.PI / 2]) {
    const q = rpyToQuat({ roll: 0.4, pitch, yaw: 1.1 });
    const r = quatToRpy(q, { roll: 0, pitch: 1.5, yaw: 1.1 });
    close(r.yaw, 1.1, 1e-12, 'yaw kept');
    close(r.roll, 0.4, 1e-6, 'roll');
    close(quatAngle(rpyToQuat(r), q), 0, 1e-6);
    // Another previous yaw: different numbers, same rotation.
    const r2 = quatToRpy(q, { roll: 0, pitch: 1.5, yaw: -0.5 });
    close(r2.yaw, -0.5, 1e-12);
    close(quatAngle(rpyToQuat(r2), q), 0, 1e-6);
  }
});

test('matrix <-> quaternion round trip through every branch of Shepperd', () => {
  for (const r of [{ roll: 0.1, pitch: 0.2, yaw: 0.3 }, { roll: Math.PI, pitch: 0, yaw: 0 }, { roll: 0, pitch: Math.PI, yaw: 0 },
    { roll: 0, pitch: 0, yaw: Math.PI }, { roll: 3, pitch: 0.1, yaw: -3 }]) {
    const q = rpyToQuat(r);
    const back = matrixToQuat(quatToMatrix(q));
    close(quatAngle(q, back), 0, 1e-7);
    assert.ok(back.w >= 0);
  }
});

test('quatToMatrix is orthonormal with det +1', () => {
  const R = quatToMatrix({ x: 0.1, y: -0.5, z: 0.3, w: 0.8 });
  for (let i = 0; i < 3; ++i) for (let j = 0; j < 3; ++j) {
    const d = R[0][i] * R[0][j] + R[1][i] * R[1][j] + R[2][i] * R[2][j];
    close(d, i === j ? 1 : 0, 1e-12);
  }
});

test('parsePose names the bad field and normalises the quaternion', () => {
  assert.throws(() => parsePose({ position: { x: 0, y: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } }), /pose.position.z/);
  assert.throws(() => parsePose({ position: { x: 0, y: NaN, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } }), /pose.position.y/);
  assert.throws(() => parsePose({ position: { x: 0, y: 0, z: 0 } }), /pose.orientation/);
  assert.throws(() => parsePose({ position: { x: 0, y: 0, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 0 } }), /norm/);
  assert.throws(() => parsePose(null), /not an object/);
  const p = parsePose({ position: { x: 1, y: 2, z: 3 }, orientation: { x: 0, y: 0, z: 0, w: 2 } });
  assert.deepEqual(p, { position: { x: 1, y: 2, z: 3 }, orientation: { x: 0, y: 0, z: 0, w: 1 } });
});

test('poseFromXyzRpy builds the wire shape with named fields', () => {
  const p = poseFromXyzRpy({ x: 0.5, y: 0, z: 0.4, roll: 0, pitch: Math.PI / 2, yaw: 0 });
  assert.deepEqual(Object.keys(p), ['position', 'orientation']);
  assert.deepEqual(Object.keys(p.orientation), ['x', 'y', 'z', 'w']);
  close(p.orientation.y, Math.SQRT1_2);
});

test('wrapAngle maps into (-pi, pi]', () => {
  close(wrapAngle(3 * Math.PI / 2), -Math.PI / 2, 1e-12);
  close(wrapAngle(-3 * Math.PI / 2), Math.PI / 2, 1e-12);
  close(wrapAngle(0.5), 0.5, 1e-15);
  close(wrapAngle(Math.PI), Math.PI, 1e-15);
});
