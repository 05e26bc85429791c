// A gamepad or a 3D mouse (the browser Gamepad API; Chromium lists a SpaceMouse there) as a
// jog source, the pure part (no DOM): the pad's axes -> one bounded jog increment per poll,
// and its dead-man button. app.js polls it every PAD_POLL_MS and sends the increment through
// the same path as a jog key (live: a server `jog` op; preview: the target moves).
//
// Mapping. A pad with the 'standard' mapping: left stick up/down ±x, left/right ±y, right
// stick up/down ±z, right stick left/right yaw. Any other pad with six axes or more (a
// SpaceMouse): axes 0-2 translate along x, y, z and axes 3-5 turn about x, y, z. Button 0
// (A / the SpaceMouse's left button) is the dead-man: nothing moves unless it is held.

// Deflection below this is the stick's rest noise; above it the deflection is rescaled to 0..1.
export const PAD_DEADZONE = 0.15;
export const PAD_POLL_MS = 50;  // a jog each poll: well under the server's 150 ms stale hold
export const DEADMAN_BUTTON = 0;

export function shaped(v, deadzone = PAD_DEADZONE) {
  if (!Number.isFinite(v)) return 0;
  const a = Math.abs(v);
  if (a <= deadzone) return 0;
  return Math.sign(v) * Math.min(1, (a - deadzone) / (1 - deadzone));
}

function bounded(v, max) {
  const n = Math.hypot(v.x, v.y, v.z);
  if (n <= max) return v;
  return { x: v.x * max / n, y: v.y * max / n, z: v.z * max / n };
}

const pressed = (b) => Boolean(b && (typeof b === 'object' ? b.pressed || b.value > 0.5 : b > 0.5));

// The first connected pad of navigator.getGamepads() (null: none).
export function firstPad(list) {
  for (const p of list || []) if (p && p.connected !== false) return p;
  return null;
}

// pad -> {deadman (the button is held), inc ({linear?, angular?} at full deflection one step
// of `steps` per poll, or null when every axis rests)}. `bounds`: the server's per-message jog
// bounds (protocol.js jogBoundsOf), which a diagonal deflection is scaled back into; null
// before the server's hello, when no jog can be sent and the increment only moves the preview.
export function padJog(pad, steps, bounds, deadzone = PAD_DEADZONE) {
  if (!pad) return { deadman: false, inc: null };
  const ax = (i) => shaped(pad.axes ? pad.axes[i] : 0, deadzone);
  const deadman = pressed(pad.buttons && pad.buttons[DEADMAN_BUTTON]);
  let lin, ang;
  if (pad.mapping === 'standard') {
    lin = { x: -ax(1), y: -ax(0), z: -ax(3) };
    ang = { x: 0, y: 0, z: -ax(2) };
  } else if (pad.axes && pad.axes.length >= 6) {
    lin = { x: ax(0), y: ax(1), z: ax(2) };
    ang = { x: ax(3), y: ax(4), z: ax(5) };
  } else {
    lin = { x: -ax(1), y: -ax(0), z: 0 };
    ang = { x: 0, y: 0, z: 0 };
  }
  const scale = (v, s) => ({ x: v.x * s, y: v.y * s, z: v.z * s });
  const inc = {};
  const within = (v, max) => (bounds ? bounded(v, max) : v);
  if (lin.x || lin.y || lin.z) inc.linear = within(scale(lin, steps.linear), bounds && bounds.linear);
  if (ang.x || ang.y || ang.z) inc.angular = within(scale(ang, steps.angular), bounds && bounds.angular);
  return { deadman, inc: inc.linear || inc.angular ? inc : null };
}
