// A wrist-singular target (phi5 = 0, the pose typed into the number fields) shows the wrist
// singularity warning with its distance, and the wrist bar at the red end of the ramp; the
// same arm with phi5 away from 0 shows none.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, openPage, pageReady, screenshotDir, getJson, postJson, STEP_MS } from './lib/harness.mjs';

run('wrist-singular target shows the wrist warning', async () => {
  const server = await startServer();
  const robot = await getJson(`${server.url}/api/v1/robot`);
  // Mid-range joints (upright for the paper arm), then phi5 = 0 or phi5 = 0.6.
  const mid = robot.limits.lower.map((lo, i) => (robot.limits.continuous[i] ? 0 : (lo + robot.limits.upper[i]) / 2));
  const withPhi5 = (phi5) => { const q = mid.slice(); q[4] = (phi5 - robot.offset[4]) / robot.direction[4]; return q; };
  const fkOf = async (q) => {
    const r = await postJson(`${server.url}/api/v1/fk`, { joint_state: { name: robot.joint_names, position: q } });
    assert.equal(r.status, 200, r.text);
    return r.json;
  };
  const { context } = await launchBrowser();
  const { page, errors } = await openPage(context, `${server.url}/`);
  await pageReady(page);
  await page.selectOption('#unit-length', 'm');
  await page.selectOption('#unit-angle', 'rad');
  const typePose = async (fk) => {
    const p = fk.pose.position, r = fk.rpy;
    const before = await page.evaluate(() => window.ik6r.page.drawnSeq);
    for (const [k, v] of [['x', p.x], ['y', p.y], ['z', p.z], ['roll', r.roll], ['pitch', r.pitch], ['yaw', r.yaw]]) {
      await page.fill(`#num-${k}`, v.toPrecision(15));
      await page.locator(`#num-${k}`).blur();
    }
    // Wait for the answer to the last field, not to an intermediate one.
    await page.waitForFunction((b) => window.ik6r.page.drawnSeq > b && window.ik6r.page.drawnSeq === window.ik6r.page.ikSeq && window.ik6r.coalescer.pending === null
      && window.ik6r.coalescer.inflight === null, before, { timeout: STEP_MS, polling: 10 });
  };
  await typePose(await fkOf(withPhi5(0.6)));
  assert.equal(await page.locator('#warnings li[data-code="NEAR_WRIST_SINGULARITY"]').count(), 0, 'no wrist warning at phi5 = 0.6');
  await typePose(await fkOf(withPhi5(0)));
  await page.waitForSelector('#warnings li[data-code="NEAR_WRIST_SINGULARITY"]', { timeout: STEP_MS });
  const shown = await page.evaluate(() => ({
    text: document.querySelector('#warnings li[data-code="NEAR_WRIST_SINGULARITY"]').textContent,
    bar: document.querySelector('#singularity-bars [data-kind="wrist"]')?.textContent,
    barColour: document.querySelector('#singularity-bars [data-kind="wrist"] i')?.style.background,
    wrist: window.ik6r.page.ik.solutions[window.ik6r.page.chosen].singularity.wrist,
  }));
  assert.match(shown.text, /Wrist singularity/);
  assert.match(shown.text, /\|sin φ5\| 0\.0/);
  assert.ok(Math.abs(shown.wrist) < 1e-3, `chosen slot wrist distance ${shown.wrist}`);
  assert.match(shown.bar, /wrist/);
  assert.match(shown.barColour, /rgb\(2[0-9]{2}, [0-9]{1,2}, [0-9]{1,2}\)/, `wrist bar is red: ${shown.barColour}`);
  await page.screenshot({ path: path.join(screenshotDir(), 'wrist_warning.png') });
  assert.deepEqual(errors, []);
});
