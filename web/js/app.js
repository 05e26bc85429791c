// The page: wires the server (REST /robot, WebSocket /ws) to the view and the panels.
// Safety rules the page keeps on its side (the server enforces them too): live streaming
// needs control, an armed supervisor and an open link; live turns off on any disconnect or
// e-stop and is never turned back on by itself; e-stop is always one key or click away and
// is sent over both the WebSocket and REST.
import { ArmView } from './scene.js';
import { armFromRobot, linkPoints, armFigure, flangePose } from './kinematics.js';
import { poseFromXyzRpy, quatToRpy, parsePose } from './pose.js';
import { targetMessage, jointsMessage, simpleMessage, pingMessage, enableMessage, jogMessage, jointJogMessage, jogBoundsOf, identifyMessage, handoverMessage, cleanName, whoText, branchLabel, chosenIndex, slotReason, slotLabel } from './protocol.js';
import { jogFromKey, isTypingTarget, isFormControl, applyJog, jointDelta, LINEAR_STEPS_M, ANGULAR_STEPS_RAD, DEFAULT_STEPS } from './jog.js';
import { Connection } from './connection.js';
import { padJog, firstPad, PAD_POLL_MS } from './gamepad.js';
import { TargetCoalescer } from './coalesce.js';
import { warningRows, singularityBars, rampColour, limitProximity, DEFAULT_NEAR } from './warnings.js';
import { displayNumber, fromDisplay, displayStep, formatLength, formatAngle, formatMs, LENGTH_UNITS, ANGLE_UNITS } from './units.js';
import { JointHistory } from './history.js';
import { statusSummary, reasonText } from './status.js';
import { drawJointPlot, JOINT_COLOURS } from './plot.js';

const $ = (id) => document.getElementById(id);
const AXES = [
  { key: 'x', kind: 'length' }, { key: 'y', kind: 'length' }, { key: 'z', kind: 'length' },
  { key: 'roll', kind: 'angle' }, { key: 'pitch', kind: 'angle' }, { key: 'yaw', kind: 'angle' },
];
const PLOT_WINDOW_S = 10;
// A state older than this is stale (the top bar turns red; live jogging stops).
const STALE_STATE_MS = 500;
// A held joint - / + button repeats after this delay at this period (under the server's
// stale timeout, so a held button is one stream).
const JOG_REPEAT_DELAY_MS = 300;
const JOG_REPEAT_MS = 60;
// Start-up milestones on the Performance timeline (tests/e2e/profile_load.mjs prints them).
const mark = (name) => { try { performance.mark(`ik6r:${name}`); } catch { /* no timeline */ } };
mark('modules-evaluated');

// Read-only figures for the e2e measurements (first render, frame times, input->ghost latency).
const stats = { firstArmRenderMs: null, nextFrameAfterArmMs: null, renders: [], latencies: [], ikReplies: 0, badMessages: [], sendTicks: 0, skippedFrames: 0 };

const page = {
  robot: null, arm: null, names: null,
  units: { length: 'mm', angle: 'deg' },
  target: { x: 0.5, y: 0, z: 0.5, roll: 0, pitch: 0, yaw: 0 },
  targetPose: null,
  targetTouched: false,
  ik: null, chosen: -1, lockedBranch: null, ikSeq: 0, ikDirty: false, drawnSeq: 0, shownSeq: 0,
  // drawnSeq: the newest reply on screen, view and panels; the panels are redrawn from frame()
  // (panelsDirty, fieldsDirty), at most every PANEL_PERIOD_MS during a drag.
  panelsDirty: false, fieldsDirty: false,
  state: null, lastStateAt: null, drawnMeasured: null,
  you: false, owner: null, ownerName: null, session: null,
  // This client's name (localStorage NAME_KEY; sent with `identify` on every connect), the
  // pending handover request (state.handover) and what was last logged about control and mode.
  name: null, handover: null, loggedOwner: undefined, loggedMode: null,
  linkStatus: 'connecting',
  live: false,
  rttMs: null,
  // The last live reply's refusal ({code, message} of an ik, joints or jog reply), until a
  // live reply is accepted or live goes off: the status says the arm is not following.
  refusal: null,
  warningLabels: [],
  announcedEstop: null,  // the e-stop state last announced (null: none yet)
  staleTimeoutS: 0.15,
  jogBounds: null,  // the server's per-message jog bounds (hello jog_bounds), null before hello
  near: { ...DEFAULT_NEAR },
  pendingLatencyInput: null,
  pad: null,  // the gamepad or 3D mouse in use: {id, deadman, moving, jogs} (null: none)
  events: [],
  jointEditUntil: 0,
  // Jogging. live: a live jog stream is on (the target keepalive is off until the operator
  // sets a target another way); rebased: the target was put where the arm stopped (jog_stop
  // or the stale hold).
  jog: { steps: { ...DEFAULT_STEPS }, frame: 'base', seq: 0, live: false, lastAt: -Infinity, rebased: true,
    saturated: false, refusal: null, sent: 0, replies: 0, blocked: 0, previews: 0, stops: 0 },
};

let view = null;
let conn = null;
const NAME_KEY = 'ik6r.name';
const history = new JointHistory(4096);
let nextId = 1;
const newId = (prefix) => `${prefix}${nextId++}`;

// ---------------------------------------------------------------- helpers
function positionsInArmOrder(js) {
  if (!js || !Array.isArray(js.position) || js.position.length !== 6) return null;
  if (!Array.isArray(js.name) || !page.names) return js.position.slice();
  const out = page.names.map((n) => js.position[js.name.indexOf(n)]);
  return out.every(Number.isFinite) ? out : null;
}

function setBanner(text) {
  const b = $('banner');
  b.hidden = !text;
  b.textContent = text || '';
}

// Screen readers: the e-stop assertively (the role alert region in index.html).
function announce(text) {
  const el = $('announce');
  el.textContent = '';
  // A new text node each time: the alert is read even when the words are the same as before.
  requestAnimationFrame(() => { el.textContent = text; });
}

function logEvent(text) {
  const t = new Date().toLocaleTimeString();
  page.events.unshift(`${t} ${text}`);
  page.events.length = Math.min(page.events.length, 6);
  $('events').replaceChildren(...page.events.map((e) => Object.assign(document.createElement('li'), { textContent: e })));
}

function connected() { return page.linkStatus === 'connected'; }

// What stops this page from commanding at all, as it sees it (null: nothing).
function commandBlocker(noControl) {
  if (!connected()) return 'not connected';
  if (!page.you) return noControl;
  if (!page.state) return 'no state from the server yet';
  if (page.state.estop) return 'e-stop is latched';
  return null;
}

// Everything the server needs before it streams to the motors, as the page sees it.
function liveBlocker() {
  return commandBlocker('take control first') ?? (page.state.armed ? null : 'arm first');
}

// Live is the dead-man (docs/protocol.md `enable`): while it is on and the page is visible,
// the enable is refreshed every DEADMAN_REFRESH_MS; turning Live off or hiding the tab releases
// it, and the server holds the arm in the same cycle (a page that stops running stops
// refreshing: the server holds at its dead-man timeout).
const DEADMAN_REFRESH_MS = 50;
let lastEnableAt = -Infinity;
let enableHeld = false;
// With a gamepad or 3D mouse connected its dead-man button is the enable (js/gamepad.js):
// held while Live is on, it is refreshed; released, it is released.
let releaseSentLive = false;
function deadmanWanted() {
  return page.live && document.visibilityState === 'visible' && (!page.pad || page.pad.deadman);
}
function refreshDeadman(now) {
  if (!conn || !connected()) { enableHeld = false; return; }
  const want = deadmanWanted();
  if (!page.live) releaseSentLive = false;
  if (want && now - lastEnableAt >= DEADMAN_REFRESH_MS) {
    conn.send(enableMessage(true));
    lastEnableAt = now;
    enableHeld = true;
  } else if (!want && (enableHeld || (page.live && !releaseSentLive))) {
    // Also once when Live goes on with the pad's button up: the first enable engages the
    // server's dead-man mode, so nothing streams until the button is held.
    conn.send(enableMessage(false, newId('d')));
    enableHeld = false;
    releaseSentLive = page.live;
  }
}

// ---------------------------------------------------------------- gamepad / 3D mouse
// Polled every PAD_POLL_MS from the timer (not the animation frame: it runs while the view is
// still). The dead-man button gates everything: held, each poll with an axis out of its rest is
// one jog (the jog keys' path, bounded per message); axes back at rest, or the button
// released, end a live jog with jog_stop, and a released button releases the enable.
// getGamepads costs about a millisecond a call in Chromium: with no pad seen it is asked once
// a second (and at once on a gamepadconnected event), with one every PAD_POLL_MS.
let lastPadPoll = -Infinity;
window.addEventListener('gamepadconnected', () => { lastPadPoll = -Infinity; });
function pollGamepad(now) {
  if (now - lastPadPoll < (page.pad ? PAD_POLL_MS : 1000)) return;
  lastPadPoll = now;
  let pad = null;
  try { pad = navigator.getGamepads ? firstPad(navigator.getGamepads()) : null; } catch { pad = null; }
  const was = page.pad;
  if (!pad) {
    if (was) { page.pad = null; stopLiveJog(); logEvent('gamepad disconnected'); renderPad(); }
    return;
  }
  const { deadman, inc } = padJog(pad, page.jog.steps, page.jogBounds);
  if (!was) logEvent(`gamepad: ${pad.id}`);
  page.pad = { id: String(pad.id || 'gamepad'), deadman, moving: Boolean(deadman && inc), jogs: was ? was.jogs : 0 };
  if (was && was.deadman && !deadman) { stopLiveJog(); refreshDeadman(now); }
  if (deadman && inc) {
    if (cartesianJog(inc)) page.pad.jogs += 1;
  } else if (was && was.moving) stopLiveJog();
  renderPad();
}

function renderPad() {
  const el = $('gamepad-status');
  const p = page.pad;
  el.hidden = !p;
  if (!p) return;
  setText(el, `${p.id}: ${p.deadman ? (p.moving ? 'dead-man held · jogging' : 'dead-man held') : 'hold button 1 (the dead-man) to jog'}`);
  el.dataset.deadman = String(p.deadman);
}

function setLive(on, why) {
  const allowed = on && liveBlocker() === null;
  const changed = page.live !== allowed;
  page.live = allowed;
  if (changed) refreshDeadman(performance.now());  // engage before the first live target, release at once
  if (!allowed) page.jog.live = false;
  $('live').checked = allowed;
  if (!allowed) page.refusal = null;
  page.previewWhy = why || '';
  if (changed && allowed) submitTarget();  // the current target goes out live at once
  updateButtons();
  renderStatus();
}

// One summary of the server's mode for the top bar, the overlay in the view and the Live
// line (web/js/status.js): none of them says streaming unless the server's state does.
let renderedStatus = '';
function renderStatus() {
  const now = performance.now();
  const s = statusSummary({
    link: page.linkStatus, state: page.state, stateAgeMs: page.lastStateAt === null ? 0 : now - page.lastStateAt, staleMs: STALE_STATE_MS,
    live: page.live, you: page.you, refusal: page.refusal, ik: page.ik, units: page.units,
  });
  // Disconnected, the last state's warnings and dead-man are history: not shown as current.
  const up = page.linkStatus === 'connected';
  const warn = up && page.warningLabels.length ? `warnings: ${page.warningLabels.join(', ')}` : '';
  const key = `${s.key}|${warn}|${page.previewWhy}`;
  if (key === renderedStatus) return;
  renderedStatus = key;
  const mode = $('mode');
  mode.textContent = s.pill;
  mode.dataset.mode = page.state && page.linkStatus === 'connected' ? page.state.mode || '' : '';
  mode.dataset.level = s.level;
  mode.title = [s.headline, ...s.reasons, ...s.details].join('\n');
  const dm = up && page.state ? page.state.deadman : null;
  const dmEl = $('deadman');
  dmEl.textContent = !up ? 'dead-man —' : !dm || !dm.engaged ? 'dead-man off' : dm.held ? 'dead-man held' : 'dead-man released';
  dmEl.dataset.state = !up ? '' : !dm || !dm.engaged ? 'off' : dm.held ? 'held' : 'released';
  const box = $('view-status');
  box.dataset.level = s.level;
  setText($('view-headline'), s.headline);
  setText($('view-reasons'), s.reasons.length > 1 || (s.reasons.length === 1 && !s.headline.includes(s.reasons[0])) ? s.reasons.join(' · ') : '');
  setText($('view-reach'), s.reach || '');
  const lines = warn ? [...s.details, warn] : s.details;
  $('view-details').replaceChildren(...lines.map((t) => Object.assign(document.createElement('li'), { textContent: t, title: t })));
  const ls = $('live-state');
  ls.textContent = s.liveLine ?? `preview: solve and show only${page.previewWhy ? ` (${page.previewWhy})` : ''}`;
  ls.className = !s.liveLine ? 'muted' : s.streaming ? 'live-on' : 'live-held';
}

function noteLiveReply(msg) {
  if (!page.live) return;
  if (msg.accepted === true) page.refusal = null;
  else if (msg.accepted === false && msg.refusal) page.refusal = { code: msg.refusal.code, message: msg.refusal.message || '' };
  renderStatus();
}

// ---------------------------------------------------------------- target input
function buildTargetRows() {
  const ws = page.robot.workspace || { reach_max: 1, center: { x: 0, y: 0, z: 0.3 } };
  const r = ws.reach_max || 1;
  const c = ws.center || { x: 0, y: 0, z: 0 };
  const ranges = {
    x: [c.x - r, c.x + r], y: [c.y - r, c.y + r], z: [Math.min(0, c.z - r), c.z + r],
    roll: [-Math.PI, Math.PI], pitch: [-Math.PI / 2, Math.PI / 2], yaw: [-Math.PI, Math.PI],
  };
  page.sliderBounds = ranges;
  const rows = AXES.map(({ key, kind }) => {
    const row = document.createElement('div');
    row.className = 'axis-row';
    row.innerHTML = `<label for="slider-${key}">${key}</label>
      <input type="range" id="slider-${key}" step="${kind === 'length' ? 0.0005 : 0.001}" title="drag: ${kind === 'length' ? '0.5 mm' : '0.1°'} per pixel around the current value; with Shift a tenth of that">
      <input type="number" id="num-${key}">
      <span class="unit" id="unit-${key}"></span>`;
    const slider = row.querySelector('input[type=range]');
    const num = row.querySelector('input[type=number]');
    slider.addEventListener('input', () => {
      page.target[key] = clampAxis(key, Number(slider.value));
      targetFromFields();
    });
    bindFineDrag(slider, key, kind);
    num.addEventListener('change', () => {
      try {
        page.target[key] = fromDisplay(kind, num.value, page.units[kind]);
        num.classList.remove('bad');
        targetFromFields();
      } catch (e) {
        num.classList.add('bad');
        num.title = e.message;
      }
    });
    return row;
  });
  $('target-rows').replaceChildren(...rows);
  refreshTargetFields();
}

// Fine control: a target slider spans a window around the current value (at least ±100 mm or
// ±15 deg) and is re-centred on the value whenever it is not being dragged; a drag moves the
// value by the pointer's travel at SLIDER_PER_PX (0.5 mm or 0.1 deg per pixel), a tenth of it
// with Shift held (also when Shift goes down mid-drag). The whole reach is a few drags away;
// the number field takes any value at once.
const SLIDER_PER_PX = { length: 0.0005, angle: 0.1 * Math.PI / 180 };
// The window is at least this either side (a value set on the slider itself, as a script or
// an assistive tool does, can go that far at once); the thumb then moves a little slower than
// the pointer.
const SLIDER_HALF_SPAN = { length: 0.1, angle: 15 * Math.PI / 180 };
const FINE_FACTOR = 0.1;
const sliderDrag = {};

function clampAxis(key, v) {
  const [lo, hi] = page.sliderBounds[key];
  return Math.min(hi, Math.max(lo, v));
}

// The sliders' widths, kept by a ResizeObserver: reading clientWidth while a drag rewrites the
// fields forced a layout per frame.
const sliderWidths = {};
const sliderObserver = typeof ResizeObserver === 'function'
  ? new ResizeObserver((entries) => { for (const e of entries) sliderWidths[e.target.id] = e.contentRect.width; }) : null;
function recentreSlider(key, kind) {
  const slider = $(`slider-${key}`);
  if (sliderObserver && !(slider.id in sliderWidths)) { sliderObserver.observe(slider); sliderWidths[slider.id] = slider.clientWidth; }
  const width = sliderObserver ? sliderWidths[slider.id] : slider.clientWidth;
  const half = Math.max(SLIDER_HALF_SPAN[kind], (Math.max(120, width || 200) / 2) * SLIDER_PER_PX[kind]);
  const v = page.target[key];
  const min = String(v - half), max = String(v + half);
  if (slider.min !== min) slider.min = min;
  if (slider.max !== max) slider.max = max;
}

function bindFineDrag(slider, key, kind) {
  slider.addEventListener('pointerdown', (e) => {
    if (e.button !== 0) return;
    e.preventDefault();  // not the native drag: its rate is the window's, and a click would jump
    slider.focus();
    try { slider.setPointerCapture(e.pointerId); } catch { /* moves still come while over it */ }
    sliderDrag[key] = { id: e.pointerId, lastX: e.clientX };
  });
  slider.addEventListener('pointermove', (e) => {
    const d = sliderDrag[key];
    if (!d || d.id !== e.pointerId) return;
    const dx = e.clientX - d.lastX;
    d.lastX = e.clientX;
    if (dx === 0) return;
    page.target[key] = clampAxis(key, page.target[key] + dx * SLIDER_PER_PX[kind] * (e.shiftKey ? FINE_FACTOR : 1));
    targetFromFields();
  });
  const end = (e) => {
    const d = sliderDrag[key];
    if (!d || (e.pointerId !== undefined && d.id !== e.pointerId)) return;
    delete sliderDrag[key];
    refreshTargetFields();
  };
  for (const ev of ['pointerup', 'pointercancel', 'lostpointercapture']) slider.addEventListener(ev, end);
}

// Writes only what changed: a drag calls this per pointer event.
function refreshTargetFields() {
  for (const { key, kind } of AXES) {
    const unit = page.units[kind];
    if (!sliderDrag[key]) recentreSlider(key, kind);
    setValue($(`slider-${key}`), String(page.target[key]));
    const num = $(`num-${key}`);
    if (document.activeElement !== num) setValue(num, displayNumber(kind, page.target[key], unit));
    const step = String(displayStep(kind, unit));
    if (num.step !== step) num.step = step;
    const unitLabel = kind === 'length' ? LENGTH_UNITS[unit].label : ANGLE_UNITS[unit].label;
    setText($(`unit-${key}`), unitLabel);
    const name = `target ${key} in ${unit === 'deg' ? 'degrees' : unit === 'rad' ? 'radians' : unitLabel}`;
    if (num.getAttribute('aria-label') !== name) num.setAttribute('aria-label', name);
  }
}

function setValue(input, value) {
  if (input.value !== value) input.value = value;
}

function targetFromFields() {
  page.targetTouched = true;
  page.targetPose = poseFromXyzRpy(page.target);
  view.setTargetPose(page.targetPose);
  refreshTargetFields();
  submitTarget();
}

function targetFromGizmo() {
  page.targetTouched = true;
  const pose = view.targetPose();
  const rpy = quatToRpy(pose.orientation, page.target);
  Object.assign(page.target, { x: pose.position.x, y: pose.position.y, z: pose.position.z }, rpy);
  page.targetPose = parsePose(pose);
  page.fieldsDirty = true;  // the six fields once per frame, not per pointer event
  submitTarget();
}

function setTargetPose(pose) {
  page.targetPose = parsePose(pose);
  const rpy = quatToRpy(page.targetPose.orientation, page.target);
  Object.assign(page.target, { x: pose.position.x, y: pose.position.y, z: pose.position.z }, rpy);
  view.setTargetPose(page.targetPose);
  refreshTargetFields();
}

// The seed: the slot the operator is on (locked or chosen), else the commanded joints.
function currentSeed() {
  const idx = page.lockedBranch ?? page.chosen;
  if (page.ik && idx >= 0) {
    const q = positionsInArmOrder(page.ik.solutions[idx].joint_state);
    if (q && page.ik.solutions[idx].valid) return { name: page.names, position: q };
  }
  const cmd = page.state && positionsInArmOrder(page.state.commanded);
  return cmd ? { name: page.names, position: cmd } : undefined;
}

const coalescer = new TargetCoalescer({
  replyTimeoutMs: 400,
  send: (cmd, seq) => {
    if (!conn) return false;
    if (cmd.kind === 'joints') {
      return conn.send(jointsMessage({ id: newId('j'), names: page.names, position: cmd.q, live: page.live })) && 'noreply';
    }
    const seed = cmd.seed ? { name: page.names, position: cmd.seed } : currentSeed();
    // preview: the IK view of a live jog's pose (the jog itself went to the arm).
    const live = page.live && !cmd.preview;
    return conn.send(targetMessage({ id: newId('t'), seq, pose: cmd.pose, seed, live, branch: page.lockedBranch ?? undefined }));
  },
});

// The operator set the target (slider, field, gizmo, branch, live on): it is streamed again,
// and a live jog stream, if any, is over.
function submitTarget() {
  if (!page.targetPose) return;
  page.jog.live = false;
  coalescer.submit({ kind: 'target', pose: page.targetPose }, performance.now());
}

// ---------------------------------------------------------------- jogging
// Preview: a jog moves the page's target (sliders, gizmo and IK view follow). Live: each key
// press (and each browser key repeat) or button step is one server `jog` op, a bounded
// increment anchored server-side (docs/protocol.md); nothing else is streamed meanwhile, and
// a released key sends jog_stop (the stale hold backs it up); the page then puts its target
// where the arm stopped. web/README.md says why this and not a streamed target.
function jogBlocker() {
  const stale = page.live && (page.lastStateAt === null || performance.now() - page.lastStateAt > STALE_STATE_MS);
  return commandBlocker('take control to jog') ?? (stale ? 'the state is stale' : null);
}

function sendLiveJog(msg) {
  if (!conn || !conn.send(msg)) { logEvent('jog: not connected'); return false; }
  const j = page.jog;
  j.live = true;
  j.lastAt = performance.now();
  j.rebased = false;
  j.sent += 1;
  // No target keepalive and nothing in flight: the jogs are the stream.
  coalescer.reset();
  return true;
}

// A released jog key or button ends a live jog at once (the server's jog_stop) instead of
// leaving the arm to the stale hold, which would also log a STALE_COMMAND warning each time.
function stopLiveJog() {
  if (!page.jog.live || !conn || !page.you) return;
  if (conn.send(simpleMessage('jog_stop', newId('s')))) page.jog.stops += 1;
}

function cartesianJog(inc) {
  if (jogBlocker() !== null) { page.jog.blocked += 1; refreshJogState(); return false; }
  if (page.live) {
    return sendLiveJog(jogMessage({ id: newId('g'), seq: ++page.jog.seq, live: true, ...inc, frame: page.jog.frame, bounds: page.jogBounds }));
  }
  page.targetTouched = true;
  setTargetPose(applyJog(page.targetPose, inc, page.jog.frame));
  submitTarget();
  page.jog.previews += 1;
  return true;
}

function jointJog(i, sign) {
  if (jogBlocker() !== null) { page.jog.blocked += 1; refreshJogState(); return false; }
  const step = sign * page.jog.steps.angular;
  if (page.live) {
    return sendLiveJog(jointJogMessage({ id: newId('g'), seq: ++page.jog.seq, live: true, names: page.names, delta: jointDelta(i, step), bounds: page.jogBounds }));
  }
  // Preview: the joint slider moves by the step (a range input clamps it to the limits).
  const el = $(`joint-${i}`);
  el.value = String(Number(el.value) + step);
  jointSliderMoved();
  page.jog.previews += 1;
  return true;
}

function onJog(msg) {
  const j = page.jog;
  j.replies += 1;
  noteLiveReply(msg);
  if (msg.accepted) {
    j.saturated = Boolean(msg.saturated);
    j.refusal = null;
    let pose = null;
    try { pose = parsePose(msg.pose); } catch { pose = null; }
    if (pose && j.live) {
      page.targetTouched = true;
      setTargetPose(pose);
      const seed = positionsInArmOrder(msg.joint_state);
      coalescer.submit({ kind: 'target', pose: page.targetPose, preview: true, seed }, performance.now());
    }
  } else {
    const why = msg.refusal ? `${msg.refusal.code}: ${msg.refusal.message}` : msg.error_code && msg.error_code.message ? msg.error_code.message : 'not accepted';
    if (why !== j.refusal) logEvent(`jog refused (${why})`);
    j.refusal = why;
  }
  refreshJogState();
}

// After a live jog stream the stale hold stops the arm short of the last increment: the
// target goes where it stopped (FK of the commanded joints), shown with a preview IK view.
function rebaseAfterJog(state) {
  const j = page.jog;
  if (!j.live || j.rebased || state.live || performance.now() - j.lastAt < page.staleTimeoutS * 1000) return;
  const cmd = positionsInArmOrder(state.commanded);
  if (!cmd) return;
  j.rebased = true;
  setTargetPose(flangePose(page.arm, cmd));
  coalescer.submit({ kind: 'target', pose: page.targetPose, preview: true, seed: cmd }, performance.now());
}

function stepLabel(kind, si) {
  const unit = page.units[kind];
  const u = kind === 'length' ? LENGTH_UNITS[unit] : ANGLE_UNITS[unit];
  const v = Number((si * u.scale).toPrecision(3));
  return `${v}${kind === 'angle' && unit === 'deg' ? '°' : ` ${u.label}`}`;
}

function buildJogControls() {
  for (const [id, kind, steps, key] of [['jog-linear-steps', 'length', LINEAR_STEPS_M, 'linear'], ['jog-angular-steps', 'angle', ANGULAR_STEPS_RAD, 'angular']]) {
    $(id).replaceChildren(...steps.map((si, k) => {
      const b = document.createElement('button');
      b.id = `jog-${key}-${k}`;
      b.dataset.step = String(si);
      b.textContent = stepLabel(kind, si);
      b.classList.toggle('on', si === page.jog.steps[key]);
      b.addEventListener('click', () => {
        page.jog.steps[key] = si;
        for (const o of $(id).children) o.classList.toggle('on', o === b);
      });
      return b;
    }));
  }
  for (const frame of ['base', 'tool']) {
    $(`jog-frame-${frame}`).addEventListener('click', () => {
      page.jog.frame = frame;
      $('jog-frame-base').classList.toggle('on', frame === 'base');
      $('jog-frame-tool').classList.toggle('on', frame === 'tool');
    });
  }
  window.addEventListener('keydown', (e) => {
    if (e.code === 'Escape' || e.code === 'Space') return;  // the e-stop's or the focused control's
    if (isTypingTarget(e.target)) return;
    // A focused slider keeps its keys: arrows step that slider (a joint, or a target axis by
    // its fine step), so every slider is operable from the keyboard.
    if (e.target && e.target.tagName === 'INPUT' && e.target.type === 'range') return;
    const inc = jogFromKey(e, page.jog.steps);
    if (!inc) return;
    e.preventDefault();  // no scrolling, and a focused slider does not step as well
    cartesianJog(inc);
  });
  window.addEventListener('keyup', (e) => {
    if (jogFromKey({ code: e.code, key: e.key }, page.jog.steps)) stopLiveJog();
  });
}

function relabelJogSteps() {
  for (const [id, kind] of [['jog-linear-steps', 'length'], ['jog-angular-steps', 'angle']]) {
    for (const b of $(id).children) b.textContent = stepLabel(kind, Number(b.dataset.step));
  }
}

// Hold to repeat; releasing, or any way the pointer or the focus goes away, ends it. The
// pointer is captured: the panel can reflow under a held button (a new event line above it)
// and that must not read as a release.
function bindJogButton(btn, i, sign) {
  let timer = null, held = false;
  const stop = () => {
    if (timer !== null) { clearTimeout(timer); clearInterval(timer); timer = null; }
    if (held) { held = false; stopLiveJog(); }
  };
  btn.addEventListener('pointerdown', (e) => {
    if (e.button !== 0) return;
    stop();
    try { btn.setPointerCapture(e.pointerId); } catch { /* not capturable: leave still stops */ }
    if (!jointJog(i, sign)) return;
    held = true;
    timer = setTimeout(() => {
      timer = setInterval(() => { if (btn.disabled || !jointJog(i, sign)) stop(); }, JOG_REPEAT_MS);
    }, JOG_REPEAT_DELAY_MS);
  });
  for (const ev of ['pointerup', 'pointerleave', 'pointercancel', 'lostpointercapture', 'blur']) btn.addEventListener(ev, stop);
  window.addEventListener('blur', stop);
  btn.addEventListener('click', (e) => { if (e.detail === 0) jointJog(i, sign); });  // Enter on a focused button
}

let renderedJogState = '';
function refreshJogState() {
  const blocker = jogBlocker();
  const j = page.jog;
  const text = blocker ? `jog off: ${blocker}`
    : page.live ? `LIVE jog: each press is one bounded step of the arm${j.saturated ? ' · the arm is behind (saturated)' : ''}`
      : 'preview jog: moves the target';
  const cls = blocker ? 'small blocked' : page.live ? 'small live-on' : 'small muted';
  const key = `${text}|${cls}`;
  if (key !== renderedJogState) {
    renderedJogState = key;
    $('jog-state').textContent = text;
    $('jog-state').className = cls;
    for (const b of document.querySelectorAll('button.jog')) {
      b.disabled = blocker !== null;
      b.title = blocker || b.dataset.what;
      b.setAttribute('aria-label', b.dataset.what);
    }
  }
}

// ---------------------------------------------------------------- joints panel
function buildJointRows() {
  const { lower, upper, continuous } = page.arm.limits;
  const rows = page.names.map((name, i) => {
    const lo = continuous[i] ? Math.min(lower[i], -Math.PI) : lower[i];
    const hi = continuous[i] ? Math.max(upper[i], Math.PI) : upper[i];
    const row = document.createElement('div');
    row.className = 'joint-row';
    row.innerHTML = `<label for="joint-${i}" style="color:${JOINT_COLOURS[i]}">${name}</label>
      <button class="jog" id="jog-${i}-minus" data-what="jog ${name} by minus the angle step (hold to repeat)">−</button>
      <div class="limit-track"><input type="range" id="joint-${i}" min="${lo}" max="${hi}" step="0.001">
        <i class="mark commanded" id="mark-c-${i}"></i><i class="mark measured" id="mark-m-${i}"></i></div>
      <button class="jog" id="jog-${i}-plus" data-what="jog ${name} by the angle step (hold to repeat)">+</button>
      <div class="values"><span id="jt-${i}" title="target (chosen solution)">—</span><span id="jc-${i}" title="commanded">—</span>
        <span id="jm-${i}" title="measured">—</span><span class="muted" id="jl-${i}"></span></div>`;
    row.querySelector('input').addEventListener('input', () => jointSliderMoved());
    bindJogButton(row.querySelector(`#jog-${i}-minus`), i, -1);
    bindJogButton(row.querySelector(`#jog-${i}-plus`), i, 1);
    return row;
  });
  $('joint-rows').replaceChildren(...rows);
  refreshJointLimits();
}

function refreshJointLimits() {
  const { lower, upper, continuous } = page.arm.limits;
  page.names.forEach((_, i) => {
    $(`jl-${i}`).textContent = continuous[i] ? 'continuous'
      : `${formatAngle(lower[i], page.units.angle)} … ${formatAngle(upper[i], page.units.angle)}`;
  });
}

// Direct joint moves: the target pose follows by FK; preview asks the server for the IK view
// of that pose seeded with these joints; live sends the joints themselves.
function jointSliderMoved() {
  page.jointEditUntil = performance.now() + 800;
  const q = page.names.map((_, i) => Number($(`joint-${i}`).value));
  setTargetPose(flangePose(page.arm, q));
  page.targetTouched = true;
  const fig = armFigure(page.arm, q);
  view.setSolid(fig.points, { frames: fig.frames });
  page.jog.live = false;
  if (page.live) coalescer.submit({ kind: 'joints', q }, performance.now());
  else coalescer.submit({ kind: 'target', pose: page.targetPose, seed: q }, performance.now());
}

function markAt(el, q, i) {
  const input = $(`joint-${i}`);
  const lo = Number(input.min), hi = Number(input.max);
  const left = `calc(${(100 * (Math.min(hi, Math.max(lo, q)) - lo) / (hi - lo)).toFixed(2)}% - 1px)`;
  if (el.dataset.left !== left) { el.dataset.left = left; el.style.left = left; }
}

function refreshJointValues() {
  const { lower, upper, continuous } = page.arm.limits;
  const chosenQ = page.ik && page.chosen >= 0 ? positionsInArmOrder(page.ik.solutions[page.chosen].joint_state) : null;
  const cmd = page.state ? positionsInArmOrder(page.state.commanded) : null;
  const meas = page.state ? positionsInArmOrder(page.state.measured) : null;
  const editing = performance.now() < page.jointEditUntil;
  page.names.forEach((_, i) => {
    const fmt = (q) => (q ? formatAngle(q[i], page.units.angle) : '—');
    const cls = (q) => {
      if (!q) return '';
      const p = limitProximity(q[i], lower[i], upper[i], continuous[i]);
      return p >= 1 ? 'at' : p > 0 ? 'near' : '';
    };
    for (const [id, q] of [[`jt-${i}`, chosenQ], [`jc-${i}`, cmd], [`jm-${i}`, meas]]) {
      const el = $(id);
      setText(el, fmt(q));
      const c = cls(q);
      if (el.className !== c) el.className = c;
    }
    if (cmd) markAt($(`mark-c-${i}`), cmd[i], i);
    if (meas) markAt($(`mark-m-${i}`), meas[i], i);
    if (chosenQ && !editing) $(`joint-${i}`).value = String(chosenQ[i]);
  });
}

// ---------------------------------------------------------------- IK view
// A reply is taken at once (seed, chosen slot) but drawn once per frame: during a drag the
// replies can outpace the screen, and only the newest needs ghosts and panels.
function onIk(msg) {
  const now = performance.now();
  const inputAt = coalescer.reply(msg.seq, now);
  stats.ikReplies += 1;
  if (stats.ikReplies === 1) mark('first-ik');
  if (Number.isInteger(msg.seq) && msg.seq < page.ikSeq) return;  // an older answer overtaken
  page.ikSeq = msg.seq || page.ikSeq;
  page.ik = msg;
  noteLiveReply(msg);
  let chosen = chosenIndex(msg);
  if (chosen < 0) {
    // Out of reach: draw the nearest approximation solid so the operator sees the best effort.
    let best = Infinity;
    msg.solutions.forEach((s, i) => {
      if (s.status === 'approximate' && Number.isFinite(s.distance_from_seed) && s.distance_from_seed < best) { best = s.distance_from_seed; chosen = i; }
    });
  }
  page.chosen = chosen;
  if (page.lockedBranch !== null && $('branch-lock').checked === false) page.lockedBranch = null;
  // The live keepalive's replies (50 a second with the pointer held still) are the drawn one
  // again: nothing to redraw.
  if (!replyChanged(msg, chosen)) {
    // The screen already shows what this input asked for: its latency ends with the reply.
    if (inputAt !== null) { stats.latencies.push(now - inputAt); if (stats.latencies.length > 2000) stats.latencies.shift(); }
    page.shownSeq = page.ikSeq;
    if (!page.ikDirty && !page.panelsDirty) page.drawnSeq = page.ikSeq;
    return;
  }
  page.ikDirty = true;
  if (inputAt !== null) page.pendingLatencyInput = page.pendingLatencyInput ?? inputAt;
}

// What the last drawn reply showed: the 8 slots' joints, validity, the chosen slot, reach
// and whether it was accepted. Compared in place (no allocation per reply).
const drawnQ = new Float64Array(48).fill(NaN);
let drawnSig = -1;
function replyChanged(msg, chosen) {
  const sols = Array.isArray(msg.solutions) ? msg.solutions : [];
  let changed = sols.length !== 8;
  let sig = chosen + 16 * (msg.accepted === true ? 1 : msg.accepted === false ? 2 : 3) + 64 * (msg.workspace && msg.workspace.reachable === false ? 1 : 0)
    + 128 * (Array.isArray(msg.warnings) ? msg.warnings.length : 0);
  for (let i = 0; i < sols.length && i < 8; ++i) {
    const p = sols[i].joint_state && sols[i].joint_state.position;
    if (sols[i].valid) sig += 4096 * (1 << i);
    for (let j = 0; j < 6; ++j) {
      const v = p ? p[j] : NaN;
      if (!(Math.abs(v - drawnQ[6 * i + j]) <= 1e-9)) { changed = true; drawnQ[6 * i + j] = v; }
    }
  }
  if (sig !== drawnSig) { changed = true; drawnSig = sig; }
  return changed;
}

function drawIk() {
  const msg = page.ik;
  const chosen = page.chosen;
  page.ikDirty = false;
  const ghosts = msg.solutions.map((s, i) => {
    const q = positionsInArmOrder(s.joint_state);
    if (!q) return null;
    const label = slotLabel(s, i, { chosen: i === chosen });
    const fig = armFigure(page.arm, q);
    return { points: fig.points, frames: fig.frames, valid: Boolean(s.valid), chosen: i === chosen, label: label.text, short: label.short };
  });
  view.setGhosts(ghosts);
  // An invalid slot drawn as the chosen one (out of reach: the nearest approximation) has
  // the invalid figure and a label saying why: it must not look like a valid arm.
  const shown = chosen >= 0 && ghosts[chosen] ? ghosts[chosen] : null;
  view.setSolid(shown ? shown.points : null, shown ? { valid: shown.valid, label: shown.label, short: shown.short, frames: shown.frames } : undefined);
  // The first reply is for the arm's real pose (the first state's): frame that, unless the
  // operator has moved the camera already.
  // Later, while the camera is still on a preset (not orbited) and nothing is being dragged, it
  // follows when the arm, the target or the nearest pose would leave the view (a typed target
  // far away): the operator never loses the arm off screen.
  if (shown && view.framed && !view.dragging && Object.keys(sliderDrag).length === 0) {
    const pts = framedPoints(shown.points);
    if (!page.framedReply || !view.pointsInView(pts)) view.frameArm(pts, view.preset || 'iso');
  }
  if (shown) page.framedReply = true;
  const reachable = !msg.workspace || msg.workspace.reachable !== false;
  view.setApproximate(!reachable && msg.approximate_pose ? msg.approximate_pose : null, page.targetPose);

  page.panelsDirty = true;  // the table, warnings and joints: at most PANEL_PERIOD_MS apart (frame())
  setText($('solve-time'), Number.isFinite(msg.solve_us) ? `solved in ${msg.solve_us.toFixed(0)} µs${msg.accepted === false && page.live ? ' · not accepted' : ''}` : '');
  page.shownSeq = page.ikSeq;  // drawnSeq once the panels show it too (frame())
}

// Slot flags in a few words: "near_wrist_singularity" -> "near wrist".
function flagWord(flag) {
  return String(flag).replace(/_singularity$/, '').replace(/_singular$/, ' singular').replace(/_/g, ' ');
}

// The 8 rows are built once; replies only rewrite what changed (a reply per drag event).
let solutionRows = null;
function buildSolutionRows() {
  solutionRows = Array.from({ length: 8 }, (_, i) => {
    const tr = document.createElement('tr');
    tr.dataset.index = String(i);
    const branch = branchLabel(page.robot.slots[i].branch);  // the server's words (GET /robot slots)
    tr.innerHTML = `<td>${i}</td><td>${branch}</td><td class="status"></td><td></td><td><button class="use-branch">use</button></td>`;
    const use = tr.querySelector('button');
    use.setAttribute('aria-label', `use slot ${i} (${branch}) and lock its branch`);
    use.addEventListener('click', () => {
      page.lockedBranch = i;
      $('branch-lock').checked = true;
      renderSolutionTable();
      submitTarget();
    });
    return { tr, status: tr.children[2], dq: tr.children[3], use };
  });
  $('solutions').tBodies[0].replaceChildren(...solutionRows.map((r) => r.tr));
}

function setText(el, text) {
  if (el.textContent !== text) el.textContent = text;
}

function renderSolutionTable() {
  const ik = page.ik;
  if (!ik || !solutionRows) return;
  ik.solutions.forEach((s, i) => {
    const row = solutionRows[i];
    const d = row.tr.dataset;
    d.valid = String(Boolean(s.valid));
    d.chosen = String(i === page.chosen);
    d.locked = String(i === page.lockedBranch);
    setText(row.status, s.valid ? (s.flags && s.flags.length ? s.flags.map(flagWord).join(', ') : 'ok')
      : `${slotReason(s)}${i === page.chosen ? ' · shown, not sent' : ''}`);
    setText(row.dq, Number.isFinite(s.distance_from_seed) ? formatAngle(s.distance_from_seed, page.units.angle) : '—');
    setText(row.use, i === page.lockedBranch ? 'locked' : 'use');
    row.use.disabled = !s.valid || page.live || i === page.lockedBranch;
    row.use.title = page.live ? 'turn live off to switch branch' : 'switch to this branch and lock it';
  });
}

let renderedWarnings = '';
let renderedBars = '';
function renderWarnings() {
  const ik = page.ik;
  const all = [];
  if (ik && Array.isArray(ik.warnings)) all.push(...ik.warnings);
  if (ik && ik.workspace && ik.workspace.reachable === false && !all.some((w) => w.code === 'OUTSIDE_WORKSPACE')) {
    all.push({ code: 'OUTSIDE_WORKSPACE', value: ik.workspace.margin, joint: null, message: '' });
  }
  if (page.state && Array.isArray(page.state.warnings)) all.push(...page.state.warnings);
  // The measured arm's own singularity warnings (state.measured_warnings): every client gets
  // them, so an observer sees where another client (or a REST script) put the arm. Rows of
  // their own, after the target's: the same code can be true of one and not of the other.
  const measured = page.state && Array.isArray(page.state.measured_warnings) ? page.state.measured_warnings : [];
  const rows = [
    ...warningRows(all, page.units, page.near).map((r) => ({ ...r, source: 'target' })),
    ...warningRows(measured, page.units, page.near).map((r) => ({ ...r, source: 'measured', label: `Measured arm: ${r.label}` })),
  ];
  const key = JSON.stringify(rows);
  if (key !== renderedWarnings) {
    renderedWarnings = key;
    const labels = rows.map((r) => r.label);
    // Announced (politely) when the set of warnings changes, not on each new distance.
    if (labels.join('|') !== page.warningLabels.join('|')) {
      setText($('warnings-live'), labels.length ? `Warnings: ${labels.join(', ')}` : 'No warnings');
    }
    page.warningLabels = labels;
    renderStatus();
    $('warnings').replaceChildren(...rows.map((r) => {
      const li = document.createElement('li');
      li.dataset.code = r.code;
      li.dataset.source = r.source;
      li.style.borderLeftColor = rampColour(r.level);
      li.innerHTML = '<b></b><span></span>';
      li.firstChild.textContent = r.label;
      li.lastChild.textContent = r.detail;
      return li;
    }));
  }
  const ws = ik && ik.workspace;
  const line = $('workspace-line');
  if (ws && Number.isFinite(ws.margin)) {
    setText(line, ws.reachable === false
      ? `outside the workspace by ${formatLength(Math.abs(ws.margin), page.units.length)}: the red frame is the nearest reachable pose`
      : `inside the workspace, ${formatLength(ws.margin, page.units.length)} from its boundary`);
    line.dataset.reachable = String(ws.reachable !== false);
  }
  const slot = ik && page.chosen >= 0 ? ik.solutions[page.chosen] : null;
  const bars = singularityBars(slot && slot.singularity, page.units, page.near);
  const barsKey = JSON.stringify(bars);
  if (barsKey === renderedBars) return;
  renderedBars = barsKey;
  $('singularity-bars').replaceChildren(...bars.map((b) => {
    const row = document.createElement('div');
    row.className = 'bar-row';
    row.dataset.kind = b.kind;
    row.innerHTML = `<span>${b.kind}</span><div class="bar"><i></i></div><span></span>`;
    const fill = row.querySelector('i');
    fill.style.width = `${(100 * Math.max(0.04, 1 - b.level)).toFixed(0)}%`;
    fill.style.background = rampColour(b.level);
    row.lastChild.textContent = b.text;
    return row;
  }));
}

// ---------------------------------------------------------------- state and control
function onState(msg) {
  const first = page.state === null;
  if (first) mark('first-state');
  page.state = msg;
  page.lastStateAt = performance.now();
  if (typeof msg.you_control === 'boolean') page.you = msg.you_control;
  page.owner = msg.controller ?? null;
  page.ownerName = msg.controller_name ?? null;
  page.handover = msg.handover ?? null;
  logModeChange(msg);
  const meas = positionsInArmOrder(msg.measured);
  if (meas) {
    // Redraw only on motion: a still arm at 50 states/s must not cost 50 frames/s.
    // 1e-4 rad: 0.1 mm at 1 m, under a pixel; the encoder's last bit does not cost frames.
    if (!page.drawnMeasured || meas.some((v, i) => Math.abs(v - page.drawnMeasured[i]) > 1e-4)) {
      const fig = armFigure(page.arm, meas);
      view.setMeasured(fig.points, fig.frames);
      page.drawnMeasured = meas;
    }
    history.push(page.lastStateAt / 1000, meas);
  }
  if (first && !page.targetTouched) {
    let pose = null;
    try { pose = msg.tcp_pose ? parsePose(msg.tcp_pose) : null; } catch { pose = null; }
    if (!pose && meas) pose = flangePose(page.arm, meas);
    if (pose) { setTargetPose(pose); submitTarget(); }
  }
  if (page.live && liveBlocker() !== null) setLive(false, liveBlocker());
  rebaseAfterJog(msg);
  renderStatus();
  if (Boolean(msg.estop) !== page.announcedEstop) {
    if (msg.estop) announce('E-STOP latched: the arm is stopped');
    else if (page.announcedEstop !== null) announce('E-stop reset: arm again to move');
    page.announcedEstop = Boolean(msg.estop);
  }
  $('estop').classList.toggle('latched', Boolean(msg.estop));
  const link = msg.link || {};
  const serial = $('serial-status');
  serial.textContent = `bus ${link.state || '—'}${Number.isFinite(link.quality) ? ` ${(100 * link.quality).toFixed(0)}%` : ''}`;
  serial.dataset.state = link.state === 'connected' ? 'connected' : link.state ? 'lost' : '';
  serial.title = link.message || 'serial link to the motors';
  refreshControl();
  page.panelsDirty = true;  // joints and warnings (also when the state's warnings went away)
}

// The name goes out on every connect (hello) and whenever it is changed.
function sendIdentify() {
  if (!page.name || !conn || !connected()) return;
  conn.send(identifyMessage(page.name, newId('n')));
}

// Every disarm and hold is an event with its reason (state.reasons), whoever caused it.
function logModeChange(msg) {
  const mode = msg.mode || null;
  if (mode === page.loggedMode) return;
  const was = page.loggedMode;
  page.loggedMode = mode;
  if (was === null) return;
  const why = Array.isArray(msg.reasons) && msg.reasons.length ? `: ${msg.reasons.map(reasonText).join('; ')}` : '';
  if (mode === 'disarmed' || mode === 'holding') logEvent(`${mode}${why}`);
  else if (mode === 'armed') logEvent('armed');
}

function refreshControl() {
  const el = $('control-status');
  const observers = page.state && Number.isInteger(page.state.observers) ? page.state.observers : null;
  const holder = whoText(page.owner, page.ownerName);
  el.textContent = page.you ? `you have control${page.name ? ` (${page.name})` : ''}` : holder ? `observer (${holder} controls)` : 'observer (nobody controls)';
  if (observers !== null) el.textContent += ` · ${observers} observing`;
  el.classList.toggle('you', page.you);
  if (connected() && page.loggedOwner !== (page.owner ?? null)) {
    if (page.loggedOwner !== undefined) logEvent(page.you ? 'you have control' : holder ? `control: ${holder}` : 'control: nobody');
    page.loggedOwner = page.owner ?? null;
  }
  // Who holds control and any handover in progress (state.handover, the server's countdown).
  const h = connected() ? page.handover : null;
  const asker = h ? whoText(h.from, h.name) : null;
  const left = h && Number.isFinite(h.expires_in_s) ? ` · ${Math.max(0, Math.ceil(h.expires_in_s))} s` : '';
  const line = $('control-holder');
  const mine = h && h.from === page.session;
  setText(line, !connected() ? '' : page.you ? '' : holder
    ? `${holder} holds control${mine ? `: handover asked${left} (unanswered: passes on if disarmed)` : ''}`
    : 'nobody holds control');
  line.dataset.held = page.you ? 'you' : holder ? 'other' : 'none';
  const prompt = $('handover-prompt');
  const ask = Boolean(page.you && h && !mine);
  prompt.hidden = !ask;
  if (ask) setText($('handover-text'), `${asker} asks for control${left}${page.state && page.state.armed ? ' (the arm holds and disarms if you hand over; unanswered, you keep it)' : ' (unanswered, it passes on)'}`);
  updateButtons();
}

function updateButtons() {
  const up = connected();
  const s = page.state || {};
  // Someone else holds control: Take control is theirs to give (request a handover instead).
  const other = up && !page.you && page.owner !== null && page.owner !== undefined;
  const holder = whoText(page.owner, page.ownerName);
  $('take-control').disabled = !up || page.you || other;
  setText($('take-control'), other ? `Take control (${holder} has it)` : 'Take control');
  $('take-control').title = other ? `${holder} holds control: request a handover` : '';
  const asked = Boolean(page.handover && page.handover.from === page.session);
  $('request-handover').disabled = !other || asked;
  $('request-handover').title = asked ? 'asked: waiting for the answer' : other ? `ask ${holder} to hand control over` : 'nobody else holds control';
  $('release-control').disabled = !up || !page.you;
  const motorsUp = Boolean(s.link && s.link.state === 'connected');
  $('arm').disabled = !up || !page.you || s.armed || s.estop || !motorsUp;
  $('arm').title = motorsUp ? '' : 'the motor link is not connected';
  $('disarm').disabled = !up || !page.you || !s.armed;
  $('estop-reset').disabled = !up || !page.you || !s.estop;
  const blocker = liveBlocker();
  $('live').disabled = blocker !== null && !page.live;
  $('live').title = blocker || '';
  $('safety-note').textContent = !up ? 'Disconnected: live mode is off; reconnecting…'
    : !page.you ? 'Observer: you see everything; take control to command the arm.' : '';
  refreshJogState();
}

function onControl(msg) {
  page.you = Boolean(msg.you);
  page.owner = msg.owner ?? null;
  page.ownerName = msg.owner_name ?? null;
  if (!page.you && page.live) setLive(false, 'control lost');
  refreshControl();
}

function onMessage(msg) {
  switch (msg.op) {
    case 'hello':
      mark('ws-hello');
      page.session = msg.session;
      if (Number.isFinite(msg.stale_timeout_s) && msg.stale_timeout_s > 0) page.staleTimeoutS = msg.stale_timeout_s;
      page.jogBounds = jogBoundsOf(msg);
      sendIdentify();
      logEvent(page.name ? `connected as ${page.name} (server ${msg.version || '?'})` : `connected without a name (session ${String(msg.session).slice(0, 8)}, server ${msg.version || '?'})`);
      coalescer.reset();
      if (page.targetPose) submitTarget();
      break;
    case 'ik': onIk(msg); break;
    case 'state': onState(msg); break;
    case 'control': onControl(msg); break;
    case 'warning':
      logEvent(`${msg.code}${Number.isFinite(msg.value) ? ` ${msg.value.toFixed(3)}` : ''}${msg.message ? `: ${msg.message}` : ''}`);
      if (msg.code === 'ESTOP' || msg.code === 'LINK_LOST' || msg.code === 'MOTOR_FAULT') setLive(false, msg.code.toLowerCase().replace('_', ' '));
      break;
    case 'ack':
      if (msg.of === 'request_handover') {
        logEvent(msg.pending ? `handover requested${msg.message ? `: ${msg.message}` : ''}` : `handover: ${msg.message || 'done'}`);
      } else if (msg.of === 'identify') {
        logEvent(`named ${msg.name ?? page.name}`);
      } else if (msg.of && msg.of !== 'enable') logEvent(`${String(msg.of).replace('_', ' ')} done`);  // enable: 20 a second
      break;
    case 'jog': onJog(msg); break;
    case 'joints':
      noteLiveReply(msg);
      if (page.live && msg.accepted === false) {
        const why = msg.refusal ? `${msg.refusal.code}: ${msg.refusal.message}` : 'not accepted';
        logEvent(`joint move refused (${why})`);
      }
      break;
    case 'pong':
      if (Number.isFinite(msg.t0)) page.rttMs = performance.now() - msg.t0;
      break;
    case 'error':
      logEvent(`${msg.of ? `${String(msg.of).replace('_', ' ')} refused` : 'server error'}${msg.error && msg.error.field ? ` (${msg.error.field})` : ''}: ${msg.error ? msg.error.message : '?'}`);
      if (msg.id && String(msg.id).startsWith('t')) coalescer.reply(Infinity, performance.now());
      break;
    default: break;
  }
}

function onLinkStatus(status, detail) {
  page.linkStatus = status;
  const el = $('link-status');
  el.textContent = status === 'lost' ? 'disconnected' : status;
  el.dataset.state = status;
  el.title = detail || '';
  if (status !== 'connected') {
    // The bus as the server last saw it is not known now.
    setText($('serial-status'), 'bus —');
    $('serial-status').dataset.state = '';
    coalescer.reset();
    page.you = false;
    if (page.live) setLive(false, 'disconnected');
    setBanner(status === 'connecting' ? '' : 'Disconnected from the server: reconnecting. Live mode is off.');
  } else {
    setBanner('');
  }
  refreshControl();
  renderStatus();
}

// ---------------------------------------------------------------- e-stop
async function estop() {
  if (page.live) setLive(false, 'e-stop');
  const sentWs = conn ? conn.send(simpleMessage('estop', newId('e'))) : false;
  logEvent(`E-STOP pressed${sentWs ? '' : ' (WebSocket down: sent by REST)'}`);
  announce('E-STOP pressed');
  // REST as well: it reaches the server even when the WebSocket is the thing that failed.
  try {
    await fetch('/api/v1/estop', { method: 'POST' });
  } catch (e) {
    if (!sentWs) logEvent(`E-STOP could not reach the server: ${e.message}`);
  }
}

function command(op) {
  if (!conn || !conn.send(simpleMessage(op, newId('c')))) logEvent(`${op}: not connected`);
}

// ---------------------------------------------------------------- loops
const PANEL_PERIOD_MS = 100;
let lastPanels = -Infinity;
function frame() {
  requestAnimationFrame(frame);
  if (stats.firstArmRenderMs !== null && stats.nextFrameAfterArmMs === null) { stats.nextFrameAfterArmMs = performance.now(); mark('next-frame-after-arm'); }
  if (page.ikDirty && page.arm) drawIk();
  // The panels' texts follow at most every PANEL_PERIOD_MS: a software-rastered page repaints
  // every panel it touches, and during a drag that, not the 3D view, was what a frame cost.
  const now = performance.now();
  const dragging = view && (view.dragging || Object.keys(sliderDrag).length > 0);
  if ((page.fieldsDirty || page.panelsDirty) && (!dragging || now - lastPanels >= PANEL_PERIOD_MS)) {
    lastPanels = now;
    if (page.fieldsDirty) { page.fieldsDirty = false; refreshTargetFields(); }
    if (page.panelsDirty) { page.panelsDirty = false; renderSolutionTable(); renderWarnings(); refreshJointValues(); }
  }
  if (!page.panelsDirty) page.drawnSeq = page.shownSeq;
  if (view) view.settle(now);
  // Only what changed is drawn: a gizmo held still, a still arm, no new reply: no frame.
  if (!view || !view.dirty) { stats.skippedFrames += 1; return; }
  view.render();
  const t = performance.now();
  // A ring of the last 600 frame times (no allocation per frame).
  if (stats.renders.length < 600) stats.renders.push(t);
  else { stats.renders.copyWithin(0, 1); stats.renders[599] = t; }
  if (stats.firstArmRenderMs === null && view.solid.visible) {
    stats.firstArmRenderMs = t;
    mark('first-arm-frame');
    setTimeout(afterFirstFrame, 0);  // runs once this frame has been composited
  }
  if (page.pendingLatencyInput !== null) {
    stats.latencies.push(t - page.pendingLatencyInput);
    if (stats.latencies.length > 2000) stats.latencies.shift();
    page.pendingLatencyInput = null;
  }
}

// The live stream, paced by its own timer, not by the animation frames or the input events:
// while live, the newest target goes out every STREAM_PERIOD_MS (50 Hz), a new one or the last
// one again (the keepalive: a pointer held still on the gizmo or a slider never lets the
// server's 150 ms stale hold trip). Preview sends at once (one in flight), for the ghosts.
const STREAM_PERIOD_MS = 20;
function streamTick() {
  const now = performance.now();
  pollGamepad(now);
  refreshDeadman(now);
  // No target keepalive during a live jog stream: the jogs are the stream (see jogging).
  const streaming = page.live && !page.jog.live;
  coalescer.pace(page.live ? Math.min(STREAM_PERIOD_MS, page.staleTimeoutS * 1000 / 4) : null);
  coalescer.tick(now, streaming ? Math.min(STREAM_PERIOD_MS, page.staleTimeoutS * 1000 / 4) : null);
  stats.sendTicks += 1;
}

let lastPlot = 0;
// The plot is drawn only while some of it is on screen (the panel scrolls; a phone folds it).
let plotOnScreen = true;
new IntersectionObserver((entries) => { plotOnScreen = entries[entries.length - 1].isIntersecting; }).observe($('plot'));
function tick() {
  const now = performance.now();
  if (now - lastPlot > 100) {
    lastPlot = now;
    setText($('state-age'), page.lastStateAt === null ? '—' : formatMs((now - page.lastStateAt) / 1000));
    $('state-age').className = page.lastStateAt !== null && now - page.lastStateAt > STALE_STATE_MS ? 'stale' : '';
    refreshJogState();
    renderStatus();
    setText($('rtt'), page.rttMs === null ? '—' : formatMs(page.rttMs / 1000));
    if (page.arm && plotOnScreen) drawJointPlot($('plot'), history, now / 1000, PLOT_WINDOW_S, page.units.angle);
  }
}

// ---------------------------------------------------------------- start-up
async function fetchRobot() {
  const res = await fetch('/api/v1/robot');
  if (!res.ok) throw new Error(`GET /api/v1/robot: HTTP ${res.status}`);
  return res.json();
}

// The first try is the request index.html started before the modules loaded.
async function loadRobot() {
  const early = window.ik6rEarly && window.ik6rEarly.robot;
  for (let attempt = 0; ; ++attempt) {
    try {
      if (attempt === 0 && early) {
        const r = await early;
        if (r.error) throw r.error;
        return r.robot;
      }
      return await fetchRobot();
    } catch (e) {
      setBanner(`Cannot load the robot description (${e.message}); retrying…`);
      await new Promise((r) => setTimeout(r, 2000));
    }
  }
}

function bindControls() {
  $('estop').addEventListener('click', estop);
  // Esc is the e-stop wherever the focus is; Space only where it does nothing else (not on a
  // button, checkbox, slider or field, which keep Space for themselves: Live and the branch
  // lock are switched from the keyboard that way).
  window.addEventListener('keydown', (e) => {
    if (e.code === 'Escape' || (e.code === 'Space' && !isFormControl(e.target))) {
      e.preventDefault();
      e.stopPropagation();
      if (!e.repeat) estop();
    }
  }, { capture: true });
  $('take-control').addEventListener('click', () => command('request_control'));
  $('request-handover').addEventListener('click', () => command('request_handover'));
  for (const [id, accept] of [['handover-accept', true], ['handover-decline', false]]) {
    $(id).addEventListener('click', () => {
      if (accept && page.live) setLive(false, 'control handed over');
      if (!conn || !conn.send(handoverMessage(accept, newId('h')))) logEvent('handover: not connected');
      else logEvent(accept ? 'handing control over' : 'handover declined');
    });
  }
  const nameField = $('client-name');
  nameField.value = page.name || '';
  nameField.addEventListener('change', () => {
    page.name = cleanName(nameField.value);
    nameField.value = page.name || '';
    try { if (page.name) localStorage.setItem(NAME_KEY, page.name); else localStorage.removeItem(NAME_KEY); } catch { /* storage off: this load only */ }
    sendIdentify();
    refreshControl();
  });
  $('release-control').addEventListener('click', () => { setLive(false, 'control released'); command('release_control'); });
  $('arm').addEventListener('click', () => command('arm'));
  $('disarm').addEventListener('click', () => { setLive(false, 'disarmed'); command('disarm'); });
  $('estop-reset').addEventListener('click', () => command('estop_reset'));
  $('live').addEventListener('change', () => setLive($('live').checked, liveBlocker()));
  $('branch-lock').addEventListener('change', () => {
    page.lockedBranch = $('branch-lock').checked && page.chosen >= 0 ? page.chosen : null;
    if (!$('branch-lock').checked) page.lockedBranch = null;
    renderSolutionTable();
    submitTarget();
  });
  $('gizmo-translate').addEventListener('click', () => { view.setGizmoMode('translate'); $('gizmo-translate').classList.add('on'); $('gizmo-rotate').classList.remove('on'); });
  $('gizmo-rotate').addEventListener('click', () => { view.setGizmoMode('rotate'); $('gizmo-rotate').classList.add('on'); $('gizmo-translate').classList.remove('on'); });
  $('target-to-measured').addEventListener('click', () => {
    const meas = page.state && positionsInArmOrder(page.state.measured);
    if (meas) { setTargetPose(flangePose(page.arm, meas)); submitTarget(); }
  });
  for (const [id, kind] of [['unit-length', 'length'], ['unit-angle', 'angle']]) {
    $(id).value = page.units[kind];
    $(id).addEventListener('change', () => {
      page.units[kind] = $(id).value;
      refreshTargetFields();
      refreshJointLimits();
      refreshJointValues();
      relabelJogSteps();
      renderSolutionTable();
      renderWarnings();
    });
  }
}

// Each card's title becomes the button that folds the card (on a phone the panels are below
// the view and long). Collapsed by default there: the joint plot.
function collapsibleCards() {
  const narrow = window.matchMedia('(max-width: 760px)').matches;
  for (const card of document.querySelectorAll('#panel > .card')) {
    const h2 = card.querySelector(':scope > h2');
    if (!h2) continue;
    const btn = document.createElement('button');
    btn.className = 'card-toggle';
    btn.id = `${card.id}-toggle`;
    btn.setAttribute('aria-controls', card.id);
    btn.append(...h2.childNodes);
    h2.append(btn);
    const set = (open) => {
      card.classList.toggle('collapsed', !open);
      btn.setAttribute('aria-expanded', String(open));
      btn.title = open ? 'fold this panel' : 'unfold this panel';
    };
    set(!(narrow && card.id === 'plot-card'));
    btn.addEventListener('click', () => set(card.classList.contains('collapsed')));
  }
  // On a phone or a tablet the unit selects go to the Target card (whose fields they are):
  // the top bar keeps to the status and the E-STOP.
  const phone = window.matchMedia('(max-width: 1100px)');
  const placeUnits = () => {
    const units = document.querySelector('.units');
    if (phone.matches) $('target').insertBefore(units, $('target-rows'));
    else $('topbar').insertBefore(units, $('estop'));
  };
  phone.addEventListener('change', placeUnits);
  placeUnits();
  $('panel-toggle').addEventListener('click', () => {
    const hidden = document.body.classList.toggle('panel-hidden');
    $('panel-toggle').setAttribute('aria-expanded', String(!hidden));
    $('panel-toggle').classList.toggle('on', hidden);
  });
  $('reach-toggle').addEventListener('click', toggleReachability);
}

// The reachability map: fetched once (the server computes it on the first request, off its
// control path, and answers 202 with its progress until then), then shown or hidden.
const reach = { shown: false, loaded: false, loading: false };
async function toggleReachability() {
  reach.shown = !reach.shown;
  $('reach-toggle').classList.toggle('on', reach.shown);
  $('reach-toggle').setAttribute('aria-pressed', String(reach.shown));
  $('reach-legend').hidden = !reach.shown;
  view.showReachability(reach.shown);
  if (reach.loaded || reach.loading || !reach.shown) return;
  reach.loading = true;
  try {
    for (;;) {
      const res = await fetch('/api/v1/reachability');
      const body = await res.json();
      if (res.status === 200) {
        const n = view.setReachability(body.points, body.voxel);
        reach.loaded = true;
        view.showReachability(reach.shown);
        setText($('reach-text'), `reachability at the target's height (${n} voxels of ${formatLength(body.voxel, page.units.length)} in all)`);
        setText($('reach-range'), `0 – 100 % of ${body.orientations} orientations`);
        logEvent(`reachability map: ${n} reachable voxels`);
        break;
      }
      if (res.status !== 202) throw new Error(body.error ? body.error.message : `HTTP ${res.status}`);
      setText($('reach-text'), `reachability: computing${body.total ? ` ${Math.round((100 * body.done) / body.total)} %` : ''}…`);
      await new Promise((r) => setTimeout(r, 500));
    }
  } catch (e) {
    setText($('reach-text'), `reachability: not available (${e.message})`);
  } finally {
    reach.loading = false;
  }
}

// What the camera frames: the arm's joints, the target and (out of reach) the nearest pose.
function framedPoints(armPoints) {
  const pts = (armPoints || []).map((p) => [p[0], p[1], p[2]]);
  if (page.targetPose) pts.push([page.targetPose.position.x, page.targetPose.position.y, page.targetPose.position.z]);
  const ap = page.ik && page.ik.workspace && page.ik.workspace.reachable === false && page.ik.approximate_pose;
  if (ap) pts.push([ap.position.x, ap.position.y, ap.position.z]);
  return pts;
}

function bindCamera() {
  for (const preset of ['reset', 'front', 'side', 'top', 'iso']) {
    $(`cam-${preset}`).addEventListener('click', () => {
      const shown = page.chosen >= 0 && page.ik && positionsInArmOrder(page.ik.solutions[page.chosen].joint_state);
      const meas = page.state && positionsInArmOrder(page.state.measured);
      const q = shown || meas;
      view.frameArm(q ? framedPoints(linkPoints(page.arm, q)) : null, preset === 'reset' ? 'iso' : preset);
      for (const p of ['front', 'side', 'top', 'iso']) $(`cam-${p}`).classList.toggle('on', p === view.preset);
    });
  }
  $('cam-iso').classList.add('on');
  view.orbit.addEventListener('start', () => { for (const p of ['front', 'side', 'top', 'iso']) $(`cam-${p}`).classList.remove('on'); });
}

// What the arm's first frame does not need: the drag gizmo and the workspace shell.
function afterFirstFrame() {
  view.addGizmo().addEventListener('objectChange', targetFromGizmo);
  view.setWorkspace(page.robot.workspace);
  mark('gizmo-and-shell');
}

async function main() {
  const robot = await loadRobot();  // GET /robot started by index.html before the modules loaded
  mark('robot-loaded');
  page.robot = robot;
  try { page.name = cleanName(localStorage.getItem(NAME_KEY)); } catch { page.name = null; }
  page.arm = armFromRobot(robot);
  page.names = page.arm.names;
  // The panels and the top bar get their content before the view measures its container:
  // the robot name and the control status can wrap the top bar, and a resize afterwards
  // reallocates the drawing buffer.
  $('robot-name').textContent = robot.title || robot.name || '';
  setBanner('');
  $('plot-legend').replaceChildren(...page.names.map((n, i) => Object.assign(document.createElement('span'), { textContent: n, style: `color:${JOINT_COLOURS[i]}` })));
  const home = robot.home && positionsInArmOrder(robot.home);
  const q0 = home || [0, 0, 0, 0, 0, 0];
  page.targetPose = parsePose(flangePose(page.arm, q0));
  Object.assign(page.target, page.targetPose.position, quatToRpy(page.targetPose.orientation, page.target));
  collapsibleCards();
  buildTargetRows();
  buildJointRows();
  buildSolutionRows();
  bindControls();
  buildJogControls();
  updateButtons();
  setLive(false);
  const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
  conn = new Connection({
    url: `${proto}//${location.host}/ws`,
    WebSocketImpl: WebSocket,
    onMessage,
    onStatus: onLinkStatus,
    onBadMessage: (m) => { stats.badMessages.push(m); logEvent(`ignored a bad message: ${m}`); },
  });
  conn.open();  // its messages come in later tasks, after the view below exists
  mark('ws-opening');
  view = new ArmView($('view'));
  mark('view-created');
  view.setTargetPose(page.targetPose);
  const home0 = armFigure(page.arm, q0);
  view.setSolid(home0.points, { frames: home0.frames });
  view.frameArm(framedPoints(home0.points));
  // The URDF's meshes, when the server has them: the stick figures stay until they load.
  if (Array.isArray(robot.meshes) && robot.meshes.length > 0) {
    view.loadMeshes(robot.meshes).then((n) => logEvent(`${n} of ${robot.meshes.length} meshes drawn`),
      (e) => logEvent(`meshes not drawn: ${e.message}`));
  }
  mark('arm-set');
  bindCamera();
  // The first frame is the arm's: nothing is drawn before the robot is known.
  requestAnimationFrame(frame);
  setInterval(streamTick, STREAM_PERIOD_MS);
  setInterval(tick, 50);
  window.addEventListener('pagehide', () => refreshDeadman(performance.now()));
  document.addEventListener('visibilitychange', () => refreshDeadman(performance.now()));
  setInterval(() => { if (conn && connected()) conn.send(pingMessage(newId('p'), performance.now())); }, 1000);
}

window.ik6r = { stats, page, coalescer, get view() { return view; } };
main().catch((e) => {
  setBanner(`The page failed to start: ${e.message}`);
  throw e;
});
