// Forward kinematics from the GET /robot frame chain, so the page draws 8 ghost arms per IK
// reply without 8 /fk round trips. The chain is the server's (the solver's forwardFrames):
//   frame_i = frame_{i-1} * Trans(origin_i) * Rot(axis_i, phi_i),  phi_i = direction_i q_i + offset_i,
//   flange = frame_6 * tool.
// The page holds no geometry of its own; the e2e suite checks these frames against POST /fk.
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

// Trans(origin) Rot(axis, t): one link of the chain (axis a unit vector; Rodrigues).
function link(origin, [x, y, z], t) {
  const c = Math.cos(t), s = Math.sin(t), v = 1 - c;
  return {
    R: [[c + x * x * v, x * y * v - z * s, x * z * v + y * s],
      [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
      [z * x * v - y * s, z * y * v + x * s, c + z * z * v]],
    p: origin.slice(),
  };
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
  if (!Array.isArray(robot.chain) || robot.chain.length !== 6) throw new RangeError('robot.chain: expected 6 links');
  const chain = robot.chain.map((l, i) => {
    const where = `robot.chain[${i}]`;
    if (!l || typeof l !== 'object') throw new RangeError(`${where}: not an object`);
    const origin = finiteArray(l.origin, 3, `${where}.origin`);
    const axis = finiteArray(l.axis, 3, `${where}.axis`);
    const n = Math.hypot(...axis);
    if (!(Math.abs(n - 1) < 1e-9)) throw new RangeError(`${where}.axis: not a unit vector`);
    if (l.direction !== 1 && l.direction !== -1) throw new RangeError(`${where}.direction: expected 1 or -1`);
    if (!Number.isFinite(l.offset)) throw new RangeError(`${where}.offset: not a finite number`);
    return { origin, axis, direction: l.direction, offset: l.offset };
  });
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
  return { chain, tool, limits, names };
}

// The joint frames as transforms, as the solver's forwardFrames (solver/src/forward.cpp)
// defines them: [0] base, [1] after joint 1, [2] after joint 2, [3] after joint 3 (elbow),
// [4] after joint 4, placed where the forearm leaves the elbow offset a3, [5] the wrist
// point after joint 5, [6] the flange (tool applied). frame6 is the origin before the tool.
export function forwardFrames(arm, q) {
  finiteArray(q, 6, 'joints');
  const frames = [identity()];
  arm.chain.forEach((l, i) => frames.push(mul(frames[i], link(l.origin, l.axis, l.direction * q[i] + l.offset))));
  const frame6 = frames[6].p;
  frames[6] = mul(frames[6], arm.tool);
  return { frames, frame6 };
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
