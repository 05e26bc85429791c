// Pose conversions on plain objects in the wire shape (ROS geometry_msgs/Pose: named fields,
// quaternion x y z w). Roll-pitch-yaw are fixed axes X, Y, Z: R = Rz(yaw) Ry(pitch) Rx(roll).
// No three.js here so the conversions are unit-tested under node.

export function rpyToQuat({ roll, pitch, yaw }) {
  const cr = Math.cos(roll / 2), sr = Math.sin(roll / 2);
  const cp = Math.cos(pitch / 2), sp = Math.sin(pitch / 2);
  const cy = Math.cos(yaw / 2), sy = Math.sin(yaw / 2);
  return {
    x: sr * cp * cy - cr * sp * sy,
    y: cr * sp * cy + sr * cp * sy,
    z: cr * cp * sy - sr * sp * cy,
    w: cr * cp * cy + sr * sp * sy,
  };
}

export function quatNormalize(q) {
  const n = Math.hypot(q.x, q.y, q.z, q.w);
  if (!(n > 0) || !Number.isFinite(n)) throw new RangeError(`quaternion norm ${n} cannot be normalised`);
  return { x: q.x / n, y: q.y / n, z: q.z / n, w: q.w / n };
}

// Row-major 3x3 rotation matrix of a unit quaternion.
export function quatToMatrix(q) {
  const { x, y, z, w } = quatNormalize(q);
  return [
    [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
  ];
}

// Shepperd's method: picks the largest diagonal term so the division is well conditioned.
export function matrixToQuat(R) {
  const tr = R[0][0] + R[1][1] + R[2][2];
  let q;
  if (tr > 0) {
    const s = 2 * Math.sqrt(tr + 1);
    q = { w: s / 4, x: (R[2][1] - R[1][2]) / s, y: (R[0][2] - R[2][0]) / s, z: (R[1][0] - R[0][1]) / s };
  } else if (R[0][0] > R[1][1] && R[0][0] > R[2][2]) {
    const s = 2 * Math.sqrt(1 + R[0][0] - R[1][1] - R[2][2]);
    q = { w: (R[2][1] - R[1][2]) / s, x: s / 4, y: (R[0][1] + R[1][0]) / s, z: (R[0][2] + R[2][0]) / s };
  } else if (R[1][1] > R[2][2]) {
    const s = 2 * Math.sqrt(1 + R[1][1] - R[0][0] - R[2][2]);
    q = { w: (R[0][2] - R[2][0]) / s, x: (R[0][1] + R[1][0]) / s, y: s / 4, z: (R[1][2] + R[2][1]) / s };
  } else {
    const s = 2 * Math.sqrt(1 + R[2][2] - R[0][0] - R[1][1]);
    q = { w: (R[1][0] - R[0][1]) / s, x: (R[0][2] + R[2][0]) / s, y: (R[1][2] + R[2][1]) / s, z: s / 4 };
  }
  // One hemisphere (w >= 0) so equal rotations print equal.
  if (q.w < 0) q = { x: -q.x, y: -q.y, z: -q.z, w: -q.w };
  return quatNormalize(q);
}

// At pitch = +-90 deg roll and yaw are not separable; `previous` (optional) keeps the yaw the
// user had, so a slider does not jump when the gizmo passes through the gimbal lock.
export function quatToRpy(q, previous) {
  const R = quatToMatrix(q);
  const sp = -R[2][0];
  const cp = Math.hypot(R[0][0], R[1][0]);
  const pitch = Math.atan2(sp, cp);
  if (cp < 1e-9) {
    const yaw = previous ? previous.yaw : 0;
    // R = Rz(yaw) Ry(+-pi/2) Rx(roll): only roll -+ yaw is defined.
    const combined = sp > 0 ? Math.atan2(R[0][1], R[1][1]) : Math.atan2(-R[0][1], R[1][1]);
    const roll = sp > 0 ? combined + yaw : combined - yaw;
    return { roll: wrapAngle(roll), pitch, yaw };
  }
  return { roll: Math.atan2(R[2][1], R[2][2]), pitch, yaw: Math.atan2(R[1][0], R[0][0]) };
}

export function wrapAngle(a) {
  const t = 2 * Math.PI;
  let r = ((a + Math.PI) % t + t) % t - Math.PI;
  if (r === -Math.PI && a > 0) r = Math.PI;
  return r;
}

export function quatMultiply(a, b) {
  return {
    w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
    x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
    y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
    z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
  };
}

// Angle (rad) of the rotation between two unit quaternions.
export function quatAngle(a, b) {
  const d = Math.abs(a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w);
  return 2 * Math.acos(Math.min(1, d));
}

export function makePose(position, orientation) {
  return {
    position: { x: position.x, y: position.y, z: position.z },
    orientation: { x: orientation.x, y: orientation.y, z: orientation.z, w: orientation.w },
  };
}

export function poseFromXyzRpy(t) {
  return makePose(t, rpyToQuat(t));
}

// A parsed wire pose, or a RangeError naming the field (the server's own wording style).
export function parsePose(value, field = 'pose') {
  if (value === null || typeof value !== 'object') throw new RangeError(`${field}: not an object`);
  const p = value.position, o = value.orientation;
  for (const [name, obj, keys] of [['position', p, ['x', 'y', 'z']], ['orientation', o, ['x', 'y', 'z', 'w']]]) {
    if (obj === null || typeof obj !== 'object') throw new RangeError(`${field}.${name}: missing`);
    for (const k of keys) {
      if (typeof obj[k] !== 'number' || !Number.isFinite(obj[k])) throw new RangeError(`${field}.${name}.${k}: not a finite number`);
    }
  }
  return makePose(p, quatNormalize(o));
}
