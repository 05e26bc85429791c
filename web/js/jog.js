// Jogging, the pure part (no DOM): which key moves which axis, the step sizes, and the
// Cartesian increment applied to a pose the way the server's `jog` op applies it
// (docs/protocol.md: base frame p + v, Rot(w) R; tool frame p + R v, R Rot(w); both about the
// flange point). The page uses applyJog in preview; live it sends the increment itself.
import { makePose, quatMultiply, quatNormalize, quatToMatrix } from './pose.js';

// Every step offered fits in one jog message (the server's hello `jog_bounds`, today 10 mm and
// 0.05 rad), so one key press is exactly one increment, live or not.
const DEG = Math.PI / 180;
export const LINEAR_STEPS_M = [0.001, 0.005, 0.01];
export const ANGULAR_STEPS_RAD = [0.5 * DEG, 1 * DEG, 2.5 * DEG];
export const DEFAULT_STEPS = { linear: 0.005, angular: 1 * DEG };

// Key -> axis and sign. Shift turns the same key into a turn about that axis (roll about x,
// pitch about y, yaw about z): one rule to remember. Axes are those of the jog frame.
export const JOG_KEYS = {
  ArrowUp: ['x', 1], ArrowDown: ['x', -1],
  ArrowLeft: ['y', 1], ArrowRight: ['y', -1],
  PageUp: ['z', 1], PageDown: ['z', -1],
};

// The increment a key event asks for, or null when the key is not a jog key. Ctrl, Alt and
// Meta combinations stay the browser's (and Esc / Space are the e-stop's, never jog keys).
export function jogFromKey({ code, key, shiftKey, ctrlKey, altKey, metaKey }, steps = DEFAULT_STEPS) {
  if (ctrlKey || altKey || metaKey) return null;
  const entry = JOG_KEYS[code] || JOG_KEYS[key];
  if (!entry) return null;
  const [axis, sign] = entry;
  const v = { x: 0, y: 0, z: 0 };
  if (shiftKey) {
    v[axis] = sign * steps.angular;
    return { angular: v };
  }
  v[axis] = sign * steps.linear;
  return { linear: v };
}

// True when the keyboard belongs to a field the operator types into: jog keys must not fire
// there (arrows move the caret or the number, Page keys scroll a list). Takes the element.
const TYPING_INPUTS = new Set(['text', 'number', 'search', 'email', 'password', 'tel', 'url']);
export function isTypingTarget(el) {
  if (!el || typeof el !== 'object') return false;
  if (el.isContentEditable) return true;
  const tag = String(el.tagName || '').toUpperCase();
  if (tag === 'TEXTAREA' || tag === 'SELECT') return true;
  if (tag === 'INPUT') return TYPING_INPUTS.has(String(el.type || 'text').toLowerCase());
  return false;
}

// True when Space belongs to the focused element (a button presses, a checkbox toggles, a
// select opens, a field types a blank): then Space is not the e-stop, Esc still is. On the
// page body, the 3D view or nothing, Space is the e-stop.
const CONTROL_TAGS = new Set(['BUTTON', 'INPUT', 'SELECT', 'TEXTAREA', 'SUMMARY', 'OPTION']);
const CONTROL_ROLES = new Set(['button', 'checkbox', 'switch', 'slider', 'tab', 'menuitem', 'option', 'radio', 'spinbutton', 'textbox', 'combobox']);
export function isFormControl(el) {
  if (!el || typeof el !== 'object') return false;
  if (el.isContentEditable) return true;
  const tag = String(el.tagName || '').toUpperCase();
  if (CONTROL_TAGS.has(tag)) return true;
  if (tag === 'A' && el.href) return true;
  const role = typeof el.getAttribute === 'function' ? el.getAttribute('role') : el.role;
  return CONTROL_ROLES.has(String(role || '').toLowerCase());
}

// Unit quaternion of a rotation vector (axis * angle, rad).
export function quatFromRotationVector({ x, y, z }) {
  const t = Math.hypot(x, y, z);
  if (t < 1e-12) return { x: x / 2, y: y / 2, z: z / 2, w: 1 };
  const s = Math.sin(t / 2) / t;
  return quatNormalize({ x: x * s, y: y * s, z: z * s, w: Math.cos(t / 2) });
}

// The pose moved by `linear` (m) and turned by `angular` (rotation vector, rad) about its own
// origin, along the base axes or the pose's own axes ('tool').
export function applyJog(pose, { linear, angular } = {}, frame = 'base') {
  if (frame !== 'base' && frame !== 'tool') throw new RangeError(`frame: '${frame}' is not base or tool`);
  const p = { ...pose.position };
  let o = pose.orientation;
  if (linear) {
    let v = linear;
    if (frame === 'tool') {
      const R = quatToMatrix(o);
      v = {
        x: R[0][0] * linear.x + R[0][1] * linear.y + R[0][2] * linear.z,
        y: R[1][0] * linear.x + R[1][1] * linear.y + R[1][2] * linear.z,
        z: R[2][0] * linear.x + R[2][1] * linear.y + R[2][2] * linear.z,
      };
    }
    p.x += v.x; p.y += v.y; p.z += v.z;
  }
  if (angular) {
    const turn = quatFromRotationVector(angular);
    o = quatNormalize(frame === 'tool' ? quatMultiply(o, turn) : quatMultiply(turn, o));
  }
  return makePose(p, o);
}

// One joint's delta vector (rad): zeros except joint i.
export function jointDelta(i, step) {
  if (!Number.isInteger(i) || i < 0 || i >= 6) throw new RangeError(`joint ${i} is not 0..5`);
  const d = [0, 0, 0, 0, 0, 0];
  d[i] = step;
  return d;
}
