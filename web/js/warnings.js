// Turns ik replies and state messages into the warning rows the page lists, and the colour
// ramp for singularity distances. Pure.
import { formatLength, formatAngle } from './units.js';

// The solver's default warning distances (solver/include/ik6r/inverse.hpp Options): the flag
// turns on below these; the ramp starts at RAMP_SPAN times the distance.
export const DEFAULT_NEAR = { shoulder: 0.05, elbow: 0.02, wrist: 0.1 };
export const RAMP_SPAN = 3;

// 0 = far (green) .. 1 = at or past the warning distance (red).
export function singularityLevel(distance, near) {
  if (!Number.isFinite(distance) || !(near > 0)) return 0;
  // Negative is past the singularity (the elbow distance outside the reach bounds).
  const d = distance;
  if (d <= near) return 1;
  const far = near * RAMP_SPAN;
  if (d >= far) return 0;
  return (far - d) / (far - near);
}

// Green -> amber -> red as a CSS colour.
export function rampColour(level) {
  const l = Math.min(1, Math.max(0, level));
  const hue = 120 * (1 - l);
  return `hsl(${hue.toFixed(0)}, 80%, ${l >= 1 ? 45 : 40}%)`;
}

const LABELS = {
  NEAR_SHOULDER_SINGULARITY: 'Shoulder singularity',
  NEAR_ELBOW_SINGULARITY: 'Elbow singularity',
  NEAR_WRIST_SINGULARITY: 'Wrist singularity',
  OUTSIDE_WORKSPACE: 'Outside workspace',
  JOINT_LIMIT: 'Joint limit',
  JUMP_REFUSED: 'Jump refused',
  STALE_COMMAND: 'Stale command',
  LINK_LOST: 'Link lost',
  MOTOR_FAULT: 'Motor fault',
  ESTOP: 'E-stop',
};

export function warningLabel(code) {
  return LABELS[code] || String(code).toLowerCase().replace(/_/g, ' ');
}

function wristText(v, units) {
  return `|sin φ5| ${v.toFixed(3)} (${formatAngle(Math.asin(Math.min(1, Math.abs(v))), units.angle)})`;
}

// One row per warning: {code, label, detail, level (0..1)}. `units` is {length, angle}.
export function warningRows(warnings, units, near = DEFAULT_NEAR) {
  const rows = [];
  const seen = new Set();
  for (const w of Array.isArray(warnings) ? warnings : []) {
    if (!w || typeof w.code !== 'string') continue;
    const key = `${w.code}:${w.joint ?? ''}`;
    if (seen.has(key)) continue;  // ik and state both carry the chosen slot's warnings
    seen.add(key);
    const v = Number.isFinite(w.value) ? w.value : null;
    let detail = w.message || '';
    let level = 1;
    switch (w.code) {
      case 'NEAR_SHOULDER_SINGULARITY':
        if (v !== null) { detail = `wrist point ${formatLength(v, units.length)} from axis 1`; level = singularityLevel(v, near.shoulder); }
        break;
      case 'NEAR_ELBOW_SINGULARITY':
        if (v !== null) { detail = `${formatLength(v, units.length)} from stretched/folded`; level = singularityLevel(v, near.elbow); }
        break;
      case 'NEAR_WRIST_SINGULARITY':
        if (v !== null) { detail = wristText(v, units); level = singularityLevel(v, near.wrist); }
        break;
      case 'OUTSIDE_WORKSPACE':
        if (v !== null) detail = `${formatLength(Math.abs(v), units.length)} beyond reach; nearest pose shown`;
        break;
      case 'JOINT_LIMIT':
        if (Number.isInteger(w.joint)) detail = `joint ${w.joint}${w.message ? `: ${w.message}` : ''}`;
        break;
      default:
        break;
    }
    rows.push({ code: w.code, label: warningLabel(w.code), detail, level: Math.max(level, 0.0) });
  }
  return rows;
}

// The three distance bars of the chosen slot: [{kind, text, level}].
export function singularityBars(singularity, units, near = DEFAULT_NEAR) {
  if (!singularity) return [];
  return ['shoulder', 'elbow', 'wrist'].filter((k) => Number.isFinite(singularity[k])).map((k) => {
    const v = singularity[k];
    const text = k === 'wrist' ? wristText(v, units) : formatLength(v, units.length);
    return { kind: k, text, level: singularityLevel(v, near[k]) };
  });
}

// How close a joint is to its limits, 0 (mid-range or continuous) .. 1 (at or past a limit).
export function limitProximity(q, lower, upper, continuous, margin = 0.1) {
  if (continuous || !Number.isFinite(q)) return 0;
  const d = Math.min(q - lower, upper - q);
  if (d <= 0) return 1;
  return d >= margin ? 0 : 1 - d / margin;
}
