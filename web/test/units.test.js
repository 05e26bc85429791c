import { test } from 'node:test';
import assert from 'node:assert/strict';
import { toDisplay, fromDisplay, displayNumber, formatLength, formatAngle, formatMs, displayStep } from '../js/units.js';

test('lengths: m and mm', () => {
  assert.equal(formatLength(0.5, 'm'), '0.5000 m');
  assert.equal(formatLength(0.5, 'mm'), '500.0 mm');
  assert.equal(toDisplay('length', 0.25, 'mm'), 250);
  assert.equal(fromDisplay('length', '250', 'mm'), 0.25);
  assert.equal(displayStep('length', 'mm'), 0.1);
});

test('angles: rad and deg', () => {
  assert.equal(formatAngle(Math.PI / 2, 'deg'), '90.0°');
  assert.equal(formatAngle(Math.PI / 2, 'rad'), '1.571 rad');
  assert.ok(Math.abs(fromDisplay('angle', '180', 'deg') - Math.PI) < 1e-15);
  assert.equal(toDisplay('angle', 1, 'rad'), 1);
});

test('a display round trip keeps the SI value to the displayed resolution', () => {
  for (const v of [0.123456, -0.9, 1e-4]) {
    const back = fromDisplay('length', displayNumber('length', v, 'mm'), 'mm');
    assert.ok(Math.abs(back - v) <= 0.05e-3 + 1e-15);
  }
});

test('negative zero prints as zero; non-finite as a dash', () => {
  assert.equal(displayNumber('length', -1e-9, 'mm'), '0.0');
  assert.equal(displayNumber('angle', NaN, 'deg'), '—');
});

test('bad input is a clear error, not NaN', () => {
  assert.throws(() => fromDisplay('length', 'abc', 'mm'), /not a number/);
  assert.throws(() => fromDisplay('length', '', 'mm'), /not a number/);
  assert.throws(() => fromDisplay('length', '1', 'inch'), /unknown unit 'inch'/);
  assert.throws(() => formatAngle(1, 'grad'), /unknown unit/);
});

test('milliseconds and seconds', () => {
  assert.equal(formatMs(0.0042), '4.2 ms');
  assert.equal(formatMs(0.042), '42 ms');
  assert.equal(formatMs(3.21), '3.2 s');
  assert.equal(formatMs(Infinity), '—');
});
