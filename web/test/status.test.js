import { test } from 'node:test';
import assert from 'node:assert/strict';
import { statusSummary, reasonText, refusalText } from '../js/status.js';

const state = (over = {}) => ({ mode: 'disarmed', reasons: [], estop: false, armed: false, live: false, warnings: [], deadman: { engaged: false, held: false }, ...over });

test('streaming only when the server streams', () => {
  const s = statusSummary({ link: 'connected', state: state({ mode: 'armed', armed: true, live: true }), live: true });
  assert.equal(s.streaming, true);
  assert.equal(s.liveLine, 'LIVE: targets stream to the arm');
  const armedIdle = statusSummary({ link: 'connected', state: state({ mode: 'armed', armed: true, live: false }), live: true });
  assert.equal(armedIdle.streaming, false);
  assert.doesNotMatch(armedIdle.liveLine, /targets stream/);
});

test('holding says why, with the refusal; never the streaming line', () => {
  const s = statusSummary({ link: 'connected', state: state({ mode: 'holding', armed: true, live: false, reasons: ['STALE_COMMAND'] }), live: true,
    refusal: { code: 'jump', message: 'too far' } });
  assert.equal(s.level, 'warn');
  assert.match(s.headline, /^HOLDING: stale command/);
  assert.match(s.pill, /holding · stale command/);
  assert.match(s.liveLine, /HOLDS/);
  assert.match(s.liveLine, /jump \(jump\)|jump: too far/);
  assert.ok(s.details.some((d) => d.startsWith('last target refused: jump')));
});

test('a refused live target while armed is REFUSED, not streaming', () => {
  const s = statusSummary({ link: 'connected', state: state({ mode: 'armed', armed: true, live: true }), live: true, refusal: { code: 'limits', message: '' } });
  assert.equal(s.streaming, false);
  assert.match(s.headline, /^REFUSED: limits \(outside the joint limits\)/);
});

test('e-stop, link lost, stale state, waiting', () => {
  assert.match(statusSummary({ link: 'connected', state: state({ mode: 'estop', estop: true }) }).headline, /E-STOP/);
  assert.equal(statusSummary({ link: 'lost', state: state() }).level, 'bad');
  assert.match(statusSummary({ link: 'lost', state: state() }).headline, /LINK LOST/);
  assert.match(statusSummary({ link: 'connected', state: state(), stateAgeMs: 900, staleMs: 500 }).headline, /STATE STALE/);
  assert.match(statusSummary({ link: 'connected', state: null }).headline, /WAITING/);
});

test('dead-man and the new state warnings are listed', () => {
  const s = statusSummary({ link: 'connected', state: state({ mode: 'armed', armed: true, deadman: { engaged: true, held: false },
    warnings: [{ code: 'DEADMAN_RELEASED' }, { code: 'SINGULARITY_SLOWDOWN' }, { code: 'MOTOR_REBOOTED' }, { code: 'MOVE_TIMEOUT' }] }) });
  for (const t of ['dead-man released: live targets are refused', 'slowed near a singularity', 'motors rebooted: arm again to continue', 'move timeout: the move was not reached in time']) {
    assert.ok(s.details.includes(t), t);
  }
  assert.ok(!s.details.includes('dead-man released'), 'said once');
  const held = statusSummary({ link: 'connected', state: state({ mode: 'armed', armed: true, live: true, deadman: { engaged: true, held: true } }), live: true });
  assert.ok(held.details.includes('dead-man held'));
  assert.match(reasonText('MOVE_TIMEOUT'), /move timeout/);
  assert.equal(refusalText(null), '');
});

test('out of reach gives the nearest reachable pose', () => {
  const s = statusSummary({ link: 'connected', state: state(), units: { length: 'mm' },
    ik: { workspace: { reachable: false, margin: -0.25 }, approximate_pose: { position: { x: 1, y: 0, z: 0.5 } } } });
  assert.equal(s.reach, 'out of reach by 250.0 mm; nearest reachable pose x 1000.0, y 0.0, z 500.0 mm (red frame)');
  assert.equal(statusSummary({ link: 'connected', state: state(), ik: { workspace: { reachable: true, margin: 0.1 } } }).reach, null);
});

test('every disarm says why', () => {
  const s = statusSummary({ link: 'connected', state: state({ reasons: ['CONTROLLER_GONE'] }) });
  assert.equal(s.headline, 'DISARMED: the controlling client left');
  assert.match(s.pill, /^disarmed · the controlling client left/);
  for (const code of ['CONTROL_RELEASED', 'DISARMED', 'ESTOP', 'HANDED_OVER', 'MOTOR_REBOOTED']) {
    const t = statusSummary({ link: 'connected', state: state({ reasons: [code] }) }).headline;
    assert.doesNotMatch(t, /_/, `${code}: ${t}`);
    assert.notEqual(t, 'DISARMED: preview only');
  }
  assert.equal(statusSummary({ link: 'connected', state: state() }).headline, 'DISARMED: preview only');
});
