// Message building and checking for the ik6r.v1 WebSocket (docs/protocol.md). Pure: the
// connection and the UI call these, the unit tests pin the shapes.
import { parsePose } from './pose.js';

export const SUBPROTOCOL = 'ik6r.v1';
export const SLOT_COUNT = 8;

export function jointState(names, position) {
  if (!Array.isArray(position) || position.length !== 6 || !position.every(Number.isFinite)) {
    throw new RangeError('joint_state.position: expected 6 finite numbers');
  }
  return names ? { name: names.slice(), position: position.slice() } : { position: position.slice() };
}

export function targetMessage({ id, seq, pose, seed, live, branch }) {
  const msg = { op: 'target', id, seq, pose: parsePose(pose), live: Boolean(live) };
  if (seed) msg.seed = jointState(seed.name, seed.position);
  if (branch !== undefined && branch !== null) {
    if (!Number.isInteger(branch) || branch < 0 || branch >= SLOT_COUNT) throw new RangeError(`branch: ${branch} is not 0..7`);
    msg.branch = branch;
  }
  return msg;
}

export function jointsMessage({ id, names, position, live }) {
  return { op: 'joints', id, joint_state: jointState(names, position), live: Boolean(live) };
}

// A bounded increment (docs/protocol.md `jog`): exactly one of the joint form (rad per joint)
// and the Cartesian form (m, rotation vector in rad, base or tool axes). The bounds are the
// server's, from its hello (jogBoundsOf): the page never sends more than the server accepts,
// a bigger step is a RangeError here, not an error frame there.
export function jogBoundsOf(hello) {
  const b = hello ? hello.jog_bounds : null;
  if (!b || !['linear_m', 'angular_rad', 'joint_rad'].every((k) => Number.isFinite(b[k]) && b[k] > 0)) return null;
  return { linear: b.linear_m, angular: b.angular_rad, joint: b.joint_rad };
}

function requireBounds(bounds) {
  if (!bounds) throw new RangeError('jog bounds: not known before the server\'s hello');
  return bounds;
}

function vec3(v, field) {
  if (v === null || typeof v !== 'object' || !['x', 'y', 'z'].every((k) => Number.isFinite(v[k]))) {
    throw new RangeError(`${field}: expected {x, y, z} finite numbers`);
  }
  return { x: v.x, y: v.y, z: v.z };
}

export function jogMessage({ id, seq, live, linear, angular, frame = 'base', bounds }) {
  const max = requireBounds(bounds);
  if (!linear && !angular) throw new RangeError('cartesian: give linear, angular or both');
  if (frame !== 'base' && frame !== 'tool') throw new RangeError(`frame: '${frame}' is not base or tool`);
  const cartesian = {};
  if (linear) {
    cartesian.linear = vec3(linear, 'cartesian.linear');
    const n = Math.hypot(linear.x, linear.y, linear.z);
    if (n > max.linear) throw new RangeError(`cartesian.linear: ${n} m is over the jog bound of ${max.linear} m`);
  }
  if (angular) {
    cartesian.angular = vec3(angular, 'cartesian.angular');
    const n = Math.hypot(angular.x, angular.y, angular.z);
    if (n > max.angular) throw new RangeError(`cartesian.angular: ${n} rad is over the jog bound of ${max.angular} rad`);
  }
  const msg = { op: 'jog', id, live: Boolean(live), cartesian, frame };
  if (seq !== undefined) {
    if (!Number.isInteger(seq)) throw new RangeError(`seq: ${seq} is not an integer`);
    msg.seq = seq;
  }
  return msg;
}

export function jointJogMessage({ id, seq, live, names, delta, bounds }) {
  const max = requireBounds(bounds);
  const joint_delta = jointState(names, delta);
  joint_delta.position.forEach((d, i) => {
    if (Math.abs(d) > max.joint) throw new RangeError(`joint_delta.position[${i}]: ${d} rad is over the jog bound of ${max.joint} rad`);
  });
  const msg = { op: 'jog', id, live: Boolean(live), joint_delta };
  if (seq !== undefined) {
    if (!Number.isInteger(seq)) throw new RangeError(`seq: ${seq} is not an integer`);
    msg.seq = seq;
  }
  return msg;
}

const SIMPLE_OPS = new Set(['estop', 'estop_reset', 'arm', 'disarm', 'request_control', 'release_control', 'jog_stop', 'request_handover']);
export function simpleMessage(op, id) {
  if (!SIMPLE_OPS.has(op)) throw new RangeError(`unknown op '${op}'`);
  return { op, id };
}

// The dead-man enable (docs/protocol.md `enable`): held while Live is on and the page is seen.
export function enableMessage(held, id) {
  if (typeof held !== 'boolean') throw new TypeError('held: must be true or false');
  return id === undefined ? { op: 'enable', held } : { op: 'enable', id, held };
}

// The name shown to the others instead of this session's id (docs/protocol.md `identify`:
// 1-40 bytes, no control characters). null when there is nothing worth sending.
export function cleanName(name) {
  const clean = String(name ?? '').replace(/[\u0000-\u001f\u007f]/g, '').trim();
  if (!clean) return null;
  let out = '';
  for (const ch of clean) {
    if (new TextEncoder().encode(out + ch).length > 40) break;
    out += ch;
  }
  return out;
}

export function identifyMessage(name, id) {
  const clean = cleanName(name);
  if (clean === null) throw new RangeError('name: empty');
  return { op: 'identify', id, name: clean };
}

// The holder's answer to a handover request.
export function handoverMessage(accept, id) {
  if (typeof accept !== 'boolean') throw new TypeError('accept: must be true or false');
  return { op: 'handover', id, accept };
}

// Who someone is, for the page's texts: their name when they gave one, else a short session id.
export function whoText(session, name) {
  if (name) return String(name);
  if (session === null || session === undefined) return null;
  return String(session).slice(0, 8);
}

export function pingMessage(id, t0) {
  return { op: 'ping', id, t0 };
}

export function branchLabel(branch) {
  return `${branch.shoulder}/${branch.elbow}/${branch.wrist}`;
}

// docs/protocol.md, server -> client: 'ack' answers estop, estop_reset, arm and disarm;
// 'joints' and 'jog' answer the ops of those names.
const SERVER_OPS = new Set(['hello', 'ik', 'state', 'warning', 'control', 'pong', 'error', 'ack', 'joints', 'jog']);

// A server text frame as an object with a known op, or a RangeError saying what is wrong
// (the page shows it and carries on: a bad frame never takes the page down).
export function parseServerMessage(text) {
  let msg;
  try {
    msg = JSON.parse(text);
  } catch (e) {
    throw new RangeError(`server sent invalid JSON: ${e.message}`);
  }
  if (msg === null || typeof msg !== 'object' || Array.isArray(msg)) throw new RangeError('server message is not an object');
  if (!SERVER_OPS.has(msg.op)) throw new RangeError(`server op '${msg.op}' is unknown`);
  if (msg.op === 'ik') {
    if (!Array.isArray(msg.solutions) || msg.solutions.length !== SLOT_COUNT) {
      throw new RangeError(`ik reply has ${Array.isArray(msg.solutions) ? msg.solutions.length : 'no'} solutions, expected ${SLOT_COUNT}`);
    }
  }
  return msg;
}

// The slot the page draws solid: the server's best index, unless that is -1.
export function chosenIndex(ik) {
  return Number.isInteger(ik.best_index) && ik.best_index >= 0 && ik.best_index < SLOT_COUNT ? ik.best_index : -1;
}

// Why an invalid slot is invalid, in words for the list.
export function slotReason(slot) {
  if (slot.valid) return '';
  const reasons = Array.isArray(slot.reasons) ? slot.reasons : [];
  const words = reasons.map((r) => {
    const m = /^JOINT_LIMIT:j(\d)$/.exec(r);
    if (m) return `joint ${m[1]} limit`;
    return String(r).toLowerCase().replace(/_/g, ' ');
  });
  if (words.length === 0 && slot.status) words.push(String(slot.status).replace(/_/g, ' '));
  return words.join(', ') || 'invalid';
}

// The label of a slot in the 3D view: {text, valid}. A slot that is not valid says why (and,
// drawn as the chosen one, that it is not sent): it must never read like a valid arm.
export function slotLabel(slot, index, { chosen = false } = {}) {
  const name = `${index} ${branchLabel(slot.branch)}`;
  // short: for a view too small for the full labels (the table has the rest).
  if (slot.valid) return { text: chosen ? `${name} · chosen` : name, short: chosen ? `${index} chosen` : `${index}`, valid: true };
  const why = slotReason(slot) || 'invalid';
  return chosen ? { text: `${name} · NOT VALID (${why}): not sent`, short: `${index} NOT VALID: not sent`, valid: false }
    : { text: `${name} ✕ ${why}`, short: `${index} ✕`, valid: false };
}
