// What the arm is doing, in words, from the server's own report: the `state` message's mode,
// reasons, warnings and dead-man, the last live reply's refusal and the page's link. One
// summary feeds the top bar, the overlay in the 3D view and the Live line, so none of them can
// claim streaming while the server holds the arm. Pure (no DOM).
import { formatLength, displayNumber } from './units.js';

// Reasons (state.reasons) and warning codes in the operator's words.
const REASONS = {
  STALE_COMMAND: 'stale command: no accepted target within the stale timeout',
  MOVE_TIMEOUT: 'move timeout: the move was not reached in time',
  MOTOR_REBOOTED: 'motors rebooted: arm again to continue',
  DEADMAN_RELEASED: 'dead-man released: live targets are refused',
  DEADMAN_TIMEOUT: 'dead-man timeout: the enable was not refreshed',
  SINGULARITY_SLOWDOWN: 'slowed near a singularity',
  CONTROLLER_GONE: 'the controlling client left',
  CONTROL_RELEASED: 'control was released',
  DISARMED: 'disarmed by the controller',
  HANDED_OVER: 'control was handed over',
  HANDOVER_EXPIRED: 'handover request expired',
  LINK_LOST: 'motor link lost',
  LINK_RECONNECTING: 'motor link reconnecting',
  LINK_CONNECTING: 'motor link connecting',
  LINK_STOPPED: 'motor link stopped',
  NO_SERIAL_LINK: 'no motor link (solve and show only)',
  MOTOR_FAULT: 'motor fault',
  ESTOP: 'e-stop latched',
  SHUTDOWN: 'server shutting down',
  JUMP_REFUSED: 'jump refused',
};

export function reasonText(code) {
  return REASONS[code] || String(code).toLowerCase().replace(/_/g, ' ');
}

// Refusal codes of live replies (docs/protocol.md `refusal`).
const REFUSALS = {
  jump: 'jump', limits: 'outside the joint limits', disarmed: 'not armed', estopped: 'e-stopped',
  not_controller: 'not the controller', no_link: 'no motor link', deadman: 'dead-man not held',
};

export function refusalText(refusal) {
  if (!refusal) return '';
  const what = REFUSALS[refusal.code] || String(refusal.code || 'refused');
  return `${refusal.code || 'refused'}${what !== refusal.code ? ` (${what})` : ''}${refusal.message ? `: ${refusal.message}` : ''}`;
}

// Warnings of the state message worth a line of their own in the summary.
const STATE_WARNINGS = ['DEADMAN_RELEASED', 'DEADMAN_TIMEOUT', 'MOVE_TIMEOUT', 'MOTOR_REBOOTED', 'SINGULARITY_SLOWDOWN', 'MOTOR_FAULT', 'CONTROLLER_GONE'];

function uniq(list) { return [...new Set(list)]; }

// in: {link ('connected'|...), state (last state message or null), stateAgeMs, staleMs,
//      live (the page's Live switch), you (control), refusal (last live refusal or null),
//      ik (last ik reply), units}
// out: {key, level ('ok'|'live'|'warn'|'bad'|'idle'), headline, pill, reasons [str],
//       details [str], reach (out of reach: by how much and the nearest reachable pose, or
//       null), liveLine, streaming}
export function statusSummary({ link, state, stateAgeMs = 0, staleMs = 500, live = false, you = false, refusal = null, ik = null, units = { length: 'mm' } }) {
  const details = [];
  let level = 'idle', headline, pill, reasons = [];
  let streaming = false;
  const codes = state && Array.isArray(state.reasons) ? state.reasons : [];
  const warnCodes = state && Array.isArray(state.warnings) ? state.warnings.map((w) => w && w.code).filter(Boolean) : [];
  if (link !== 'connected') {
    level = 'bad';
    headline = link === 'connecting' ? 'CONNECTING to the server' : 'LINK LOST: disconnected from the server';
    pill = link === 'connecting' ? 'connecting' : 'link lost';
    details.push('nothing is commanded from this page; live is off');
  } else if (!state) {
    headline = 'WAITING for the server state';
    pill = 'no state';
  } else if (stateAgeMs > staleMs) {
    level = 'bad';
    headline = `STATE STALE: no state for ${(stateAgeMs / 1000).toFixed(1)} s`;
    pill = 'state stale';
  } else if (state.estop || state.mode === 'estop') {
    level = 'bad';
    headline = 'E-STOP latched';
    pill = 'E-STOP';
    details.push(you ? 'reset the e-stop, then arm again' : 'the controller resets it');
  } else if (state.mode === 'holding') {
    level = 'warn';
    reasons = uniq(codes.map(reasonText));
    headline = `HOLDING${reasons.length ? `: ${reasons[0]}` : ''}`;
    pill = `holding${codes.length ? ` · ${codes.map((c) => reasonText(c).split(':')[0]).join(', ')}` : ''}`;
    if (refusal) details.push(`last target refused: ${refusalText(refusal)}`);
  } else if (state.mode === 'armed') {
    if (live && refusal) {
      level = 'warn';
      headline = `REFUSED: ${refusalText(refusal)}`;
      pill = `armed · refused (${refusal.code || '?'})`;
    } else if (state.live) {
      level = 'live';
      streaming = true;
      headline = 'STREAMING: targets go to the arm';
      pill = 'armed · streaming';
    } else {
      level = 'warn';
      headline = 'ARMED: not streaming';
      pill = 'armed';
    }
    reasons = uniq(codes.map(reasonText));
  } else {
    // Every disarm says why (state.reasons): "disarmed: the controlling client left".
    reasons = uniq(codes.map(reasonText));
    headline = reasons.length ? `DISARMED: ${reasons.join('; ')}` : 'DISARMED: preview only';
    pill = `disarmed${codes.length ? ` · ${codes.map((c) => reasonText(c).split(':')[0]).join(', ')}` : ''}`;
  }
  if (state && link === 'connected') {
    for (const c of STATE_WARNINGS) if (warnCodes.includes(c) && !codes.includes(c)) details.push(reasonText(c));
    const dm = state.deadman;
    const said = warnCodes.includes('DEADMAN_RELEASED') || codes.includes('DEADMAN_RELEASED');
    if (dm && dm.engaged && (dm.held || !said)) details.push(`dead-man ${dm.held ? 'held' : 'released'}`);
  }
  let reach = null;
  const ws = ik && ik.workspace;
  if (ws && ws.reachable === false) {
    const p = ik.approximate_pose && ik.approximate_pose.position;
    const by = Number.isFinite(ws.margin) ? ` by ${formatLength(Math.abs(ws.margin), units.length)}` : '';
    const at = p ? `; nearest reachable pose x ${displayNumber('length', p.x, units.length)}, y ${displayNumber('length', p.y, units.length)}, z ${formatLength(p.z, units.length)} (red frame)` : '';
    reach = `out of reach${by}${at}`;
  }
  let liveLine;
  if (!live) liveLine = null;
  else if (streaming) liveLine = 'LIVE: targets stream to the arm';
  else if (state && state.mode === 'holding') liveLine = `LIVE on, but the server HOLDS the arm (${reasons.join('; ') || 'holding'})${refusal ? `; last target refused: ${refusalText(refusal)}` : ''}`;
  else if (refusal) liveLine = `LIVE on, target REFUSED: ${refusalText(refusal)}`;
  else liveLine = `LIVE on, not streaming (${headline.toLowerCase()})`;
  const key = JSON.stringify([level, headline, pill, reasons, details, reach, liveLine]);
  return { key, level, headline, pill, reasons, details, reach, liveLine, streaming };
}
