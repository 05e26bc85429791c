import { test } from 'node:test';
import assert from 'node:assert/strict';
import { singularityLevel, rampColour, warningRows, singularityBars, limitProximity, DEFAULT_NEAR } from '../js/warnings.js';

const units = { length: 'mm', angle: 'deg' };

test('ramp: 0 far away, rising before the warning distance, 1 inside it', () => {
  assert.equal(singularityLevel(1, 0.1), 0);
  assert.ok(singularityLevel(0.3, 0.1) < 1e-12);
  assert.ok(Math.abs(singularityLevel(0.2, 0.1) - 0.5) < 1e-12);
  assert.equal(singularityLevel(0.1, 0.1), 1);
  assert.equal(singularityLevel(0.01, 0.1), 1);
  assert.equal(singularityLevel(-0.01, 0.02), 1, 'outside the elbow bound is past it');
  assert.equal(singularityLevel(-1.3, 0.02), 1, 'far outside is still past it, not far from it');
  assert.equal(singularityLevel(NaN, 0.1), 0);
  assert.match(rampColour(0), /hsl\(120/);
  assert.match(rampColour(1), /hsl\(0,/);
});

test('warning rows carry type, distance in display units and level', () => {
  const rows = warningRows([
    { code: 'NEAR_WRIST_SINGULARITY', value: 0.05, joint: null, message: '' },
    { code: 'OUTSIDE_WORKSPACE', value: -0.12, joint: null, message: '' },
    { code: 'JOINT_LIMIT', value: null, joint: 2, message: '' },
    { code: 'NEAR_WRIST_SINGULARITY', value: 0.05, joint: null, message: 'again from state' },
    { bogus: true },
  ], units);
  assert.equal(rows.length, 3);
  assert.equal(rows[0].label, 'Wrist singularity');
  assert.match(rows[0].detail, /\|sin φ5\| 0.050 \(2.9°\)/);
  assert.equal(rows[0].level, 1);
  assert.equal(rows[1].detail, '120.0 mm beyond reach; nearest pose shown');
  assert.equal(rows[2].detail, 'joint 2');
});

test('singularity bars for the chosen slot', () => {
  const bars = singularityBars({ shoulder: 0.31, elbow: 0.03, wrist: 0.05 }, { length: 'm', angle: 'rad' });
  assert.deepEqual(bars.map((b) => b.kind), ['shoulder', 'elbow', 'wrist']);
  assert.equal(bars[0].level, 0);
  assert.ok(bars[1].level > 0 && bars[1].level < 1, 'elbow 30 mm is in the ramp of 20 mm');
  assert.equal(bars[2].level, 1);
  assert.equal(bars[0].text, '0.3100 m');
  assert.deepEqual(singularityBars(null, units), []);
  assert.equal(DEFAULT_NEAR.wrist, 0.1);
});

test('joint limit proximity', () => {
  assert.equal(limitProximity(0, -1, 1, false), 0);
  assert.ok(Math.abs(limitProximity(0.95, -1, 1, false) - 0.5) < 1e-12);
  assert.equal(limitProximity(1.2, -1, 1, false), 1);
  assert.equal(limitProximity(100, -1, 1, true), 0);
});
