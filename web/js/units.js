// Display units. The wire is always SI (m, rad); these only change what the operator reads
// and types.
export const LENGTH_UNITS = { m: { scale: 1, digits: 4, label: 'm' }, mm: { scale: 1000, digits: 1, label: 'mm' } };
export const ANGLE_UNITS = { rad: { scale: 1, digits: 3, label: 'rad' }, deg: { scale: 180 / Math.PI, digits: 1, label: '°' } };

function unitOf(table, name) {
  const u = table[name];
  if (!u) throw new RangeError(`unknown unit '${name}' (expected ${Object.keys(table).join(' or ')})`);
  return u;
}

export function toDisplay(kind, si, unit) {
  return si * unitOf(kind === 'length' ? LENGTH_UNITS : ANGLE_UNITS, unit).scale;
}

export function fromDisplay(kind, value, unit) {
  const v = typeof value === 'string' ? Number(value.trim()) : value;
  if (typeof v !== 'number' || !Number.isFinite(v) || (typeof value === 'string' && value.trim() === '')) {
    throw new RangeError(`'${value}' is not a number`);
  }
  return v / unitOf(kind === 'length' ? LENGTH_UNITS : ANGLE_UNITS, unit).scale;
}

// The number as the field shows it (no unit label), rounded to the unit's resolution.
export function displayNumber(kind, si, unit) {
  const u = unitOf(kind === 'length' ? LENGTH_UNITS : ANGLE_UNITS, unit);
  if (!Number.isFinite(si)) return '—';
  const s = (si * u.scale).toFixed(u.digits);
  return s === `-${(0).toFixed(u.digits)}` ? s.slice(1) : s;
}

export function formatLength(m, unit) {
  return `${displayNumber('length', m, unit)} ${unitOf(LENGTH_UNITS, unit).label}`;
}

export function formatAngle(rad, unit) {
  const u = unitOf(ANGLE_UNITS, unit);
  return `${displayNumber('angle', rad, unit)}${unit === 'deg' ? u.label : ` ${u.label}`}`;
}

// Step of a number field in display units.
export function displayStep(kind, unit) {
  return 10 ** -unitOf(kind === 'length' ? LENGTH_UNITS : ANGLE_UNITS, unit).digits;
}

export function formatMs(seconds) {
  if (!Number.isFinite(seconds)) return '—';
  if (seconds < 1) return `${(seconds * 1000).toFixed(seconds < 0.01 ? 1 : 0)} ms`;
  return `${seconds.toFixed(1)} s`;
}
