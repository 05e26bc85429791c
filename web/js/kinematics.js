// Forward kinematics of the arm class in solver/include/ik6r/arm.hpp, from the GET /robot
// description, so the page draws 8 ghost arms per IK reply without 8 /fk round trips.
// The e2e suite checks these frames against the server's POST /fk.
//   0T1 = Trans(0,0,d1) Rot(z,phi1)        1T2 = Trans(a1,0,0) Rot(y,phi2)
//   2T3 = Trans(-a2,0,0) Rot(y,-phi3)      3T5 = Trans(d4,0,a3) Rot(x,phi4) Rot(y,-phi5)
//   5T6 = Trans(d6,0,0) Rot(x,phi6)        flange = 0T6 * tool,  phi_i = direction_i q_i + offset_i
import { quatToMatrix, matrixToQuat } from './pose.js';

// A transform is {R: row-major 3x3, p: [x,y,z]}.
const identity = () => ({ R: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], p: [0, 0, 0] });

function mul(a, b) {
  const R = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
  const p = [0, 0, 0];
  for (let i = 0; i < 3; ++i) {
    for (let j = 0; j < 3; ++j) R[i][j] = a.R[i][0] * b.R[0][j] + a.R[i][1] * b.R[1][j] + a.R[i][2] * b.R[2][j];
    p[i] = a.R[i][0] * b.p[0] + a.R[i][1] * b.p[1] + a.R[i][2] * b.p[2] + a.p[i];
  }
  return { R, p };
}

const trans = (x, y, z) => ({ R: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], p: [x, y, z] });
function rot(axis, t) {
  const c = Math.cos(t), s = Math.sin(t);
  const R = axis === 'x' ? [[1, 0, 0], [0, c, -s], [0, s, c]]
    : axis === 'y' ? [[c, 0, s], [0, 1, 0], [-s, 0, c]]
      : [[c, -s, 0], [s, c, 0], [0, 0, 1]];
  return { R, p: [0, 0, 0] };
}

function finiteArray(v, n, field) {
  if (!Array.isArray(v) || v.length !== n || !v.every(Number.isFinite)) {
    throw new RangeError(`${field}: expected ${n} finite numbers`);
  }
  return v.slice();
}

// The model the FK needs, validated, from the /robot JSON.
export function armFromRobot(robot) {
  if (!robot || typeof robot !== 'object') throw new RangeError('robot: not an object');
  const g = robot.geometry || {};
  const geometry = {};
  for (const k of ['d1', 'a1', 'a2', 'a3', 'd4', 'd6']) {
    if (!Number.isFinite(g[k])) throw new RangeError(`robot.geometry.${k}: not a finite number`);
    geometry[k] = g[k];
  }
  const direction = robot.direction === undefined ? [1, 1, 1, 1, 1, 1] : finiteArray(robot.direction, 6, 'robot.direction');
  const offset = robot.offset === undefined ? [0, 0, 0, 0, 0, 0] : finiteArray(robot.offset, 6, 'robot.offset');
  let tool = identity();
  if (robot.tool) {
    const t = robot.tool;
    tool = { R: quatToMatrix(t.orientation), p: [t.position.x, t.position.y, t.position.z] };
  }
  const lim = robot.limits || {};
  const limits = {
    lower: finiteArray(lim.lower, 6, 'robot.limits.lower'),
    upper: finiteArray(lim.upper, 6, 'robot.limits.upper'),
    continuous: Array.isArray(lim.continuous) && lim.continuous.length === 6 ? lim.continuous.map(Boolean) : [false, false, false, false, false, false],
  };
  const names = Array.isArray(robot.joint_names) && robot.joint_names.length === 6
    ? robot.joint_names.slice() : ['joint1', 'joint2', 'joint3', 'joint4', 'joint5', 'joint6'];
  return { geometry, direction, offset, tool, limits, names };
}

// The joint frames as transforms, as the solver's forwardFrames (solver/src/forward.cpp)
// defines them: [0] base, [1] after joint 1, [2] after joint 2, [3] after joint 3 (elbow),
// [4] after joint 4, placed where the forearm leaves the elbow offset a3, [5] the wrist
// point after joint 5, [6] the flange (tool applied). frame6 is the origin before the tool.
export function forwardFrames(arm, q) {
  finiteArray(q, 6, 'joints');
  const { d1, a1, a2, a3, d4, d6 } = arm.geometry;
  const phi = q.map((v, i) => arm.direction[i] * v + arm.offset[i]);
  const f0 = identity();
  const f1 = mul(trans(0, 0, d1), rot('z', phi[0]));
  const f2 = mul(mul(f1, trans(a1, 0, 0)), rot('y', phi[1]));
  const f3 = mul(mul(f2, trans(-a2, 0, 0)), rot('y', -phi[2]));
  const f4 = mul(mul(f3, trans(0, 0, a3)), rot('x', phi[3]));
  // Trans(d4,0,0) runs along joint 4's axis, so it commutes with Rot(x, phi4).
  const f5 = mul(mul(f4, trans(d4, 0, 0)), rot('y', -phi[4]));
  const f6bare = mul(mul(f5, trans(d6, 0, 0)), rot('x', phi[5]));
  const f6 = mul(f6bare, arm.tool);
  return { frames: [f0, f1, f2, f3, f4, f5, f6], frame6: f6bare.p };
}

// The polyline the page draws as the arm's links: base, shoulder, upper arm, elbow, the
// a3 offset, wrist point, frame 6, flange.
export function linkPoints(arm, q) {
  return armFigure(arm, q).points;
}

// What a figure of the arm at q needs: its link points (the stick model) and its joint frames
// (the URDF's meshes ride on them; robot.meshes[i].frame indexes them).
export function armFigure(arm, q) {
  const { frames, frame6 } = forwardFrames(arm, q);
  return { points: stickPoints(frames, frame6), frames };
}

function stickPoints(frames, frame6) {
  const pts = [frames[0].p, frames[1].p, frames[2].p, frames[3].p, frames[4].p, frames[5].p, frame6, frames[6].p];
  // Drop zero-length segments (a1 = 0, a3 = 0, no tool) so cylinders are not degenerate.
  const out = [pts[0]];
  for (let i = 1; i < pts.length; ++i) {
    const a = out[out.length - 1], b = pts[i];
    if (Math.hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]) > 1e-9) out.push(b);
  }
  return out;
}

export function transformToPose(t) {
  return { position: { x: t.p[0], y: t.p[1], z: t.p[2] }, orientation: matrixToQuat(t.R) };
}

export function flangePose(arm, q) {
  return transformToPose(forwardFrames(arm, q).frames[6]);
}
