// Explicit branch switch and branch lock: "use" on another valid slot makes it the chosen
// one, and it stays chosen while the target moves.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, openPage, pageReady, setSlider, screenshotDir, getJson, postJson, until, STEP_MS } from './lib/harness.mjs';

run('branch switch and lock', async () => {
  const server = await startServer();
  const robot = await getJson(`${server.url}/api/v1/robot`);
  // Mid-range joints with the wrist bent: several slots are valid there.
  const q = robot.limits.lower.map((lo, i) => (robot.limits.continuous[i] ? 0 : (lo + robot.limits.upper[i]) / 2));
  q[4] = (0.6 - robot.offset[4]) / robot.direction[4];
  const fk = await postJson(`${server.url}/api/v1/fk`, { joint_state: { position: q } });
  assert.equal(fk.status, 200, fk.text);
  const { context } = await launchBrowser();
  const { page, errors } = await openPage(context, `${server.url}/`);
  await pageReady(page);
  await page.selectOption('#unit-length', 'm');
  await page.selectOption('#unit-angle', 'rad');
  const p = fk.json.pose.position, r = fk.json.rpy;
  for (const [k, v] of [['x', p.x], ['y', p.y], ['z', p.z], ['roll', r.roll], ['pitch', r.pitch], ['yaw', r.yaw]]) {
    await page.fill(`#num-${k}`, v.toPrecision(15));
    await page.locator(`#num-${k}`).blur();
  }
  const other = await until('two valid slots', () => page.evaluate(() => {
    const pg = window.ik6r.page;
    if (!pg.ik || window.ik6r.coalescer.pending !== null || window.ik6r.coalescer.inflight !== null) return null;
    const valid = pg.ik.solutions.filter((s) => s.valid).map((s) => s.index);
    const alt = valid.find((i) => i !== pg.chosen);
    return valid.length >= 2 && alt !== undefined ? { alt, chosen: pg.chosen } : null;
  }), STEP_MS);
  await page.click(`#solutions tr[data-index="${other.alt}"] button.use-branch`);
  await page.waitForFunction((i) => window.ik6r.page.chosen === i && window.ik6r.page.lockedBranch === i, other.alt, { timeout: STEP_MS });
  assert.equal(await page.isChecked('#branch-lock'), true);
  // Drag on: the locked branch stays chosen.
  for (let k = 1; k <= 5; ++k) {
    const seq = await page.evaluate(() => window.ik6r.coalescer.seq);
    await setSlider(page, 'z', p.z - 0.005 * k);
    await page.waitForFunction((s) => window.ik6r.page.drawnSeq > s, seq, { timeout: STEP_MS });
    const now = await page.evaluate(() => ({ chosen: window.ik6r.page.chosen, valid: window.ik6r.page.ik.solutions[window.ik6r.page.chosen]?.valid }));
    assert.deepEqual(now, { chosen: other.alt, valid: true }, `step ${k}`);
  }
  await page.screenshot({ path: path.join(screenshotDir(), 'branch_lock.png') });
  assert.deepEqual(errors, []);
});
