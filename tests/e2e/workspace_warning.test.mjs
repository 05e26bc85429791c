// A target out of reach shows the outside-workspace warning with the margin, the reachable
// line turns false, and the approximate pose is drawn.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, openPage, pageReady, screenshotDir, getJson, STEP_MS } from './lib/harness.mjs';

run('unreachable target shows the workspace warning', async () => {
  const server = await startServer();
  const robot = await getJson(`${server.url}/api/v1/robot`);
  const { context } = await launchBrowser();
  const { page, errors } = await openPage(context, `${server.url}/`);
  await pageReady(page);
  // Twice the reach from the shoulder centre, typed into the field (past the slider's end).
  const c = robot.workspace.center;
  const far = c.x + 2 * robot.workspace.reach_max;
  const unit = await page.evaluate(() => window.ik6r.page.units.length);
  await page.fill('#num-x', String(unit === 'mm' ? far * 1000 : far));
  await page.press('#num-x', 'Enter');
  await page.locator('#num-x').blur();
  await page.waitForSelector('#warnings li[data-code="OUTSIDE_WORKSPACE"]', { timeout: STEP_MS });
  const shown = await page.evaluate(() => ({
    text: document.querySelector('#warnings li[data-code="OUTSIDE_WORKSPACE"]').textContent,
    line: document.getElementById('workspace-line').textContent,
    reachable: document.getElementById('workspace-line').dataset.reachable,
    margin: window.ik6r.page.ik.workspace.margin,
    approx: window.ik6r.view.approx.visible,
    hasApproxPose: Boolean(window.ik6r.page.ik.approximate_pose),
    x: window.ik6r.page.target.x,
  }));
  assert.ok(Math.abs(shown.x - far) < 1e-6, 'typed target taken');
  assert.equal(shown.reachable, 'false');
  assert.ok(shown.margin < 0, `margin ${shown.margin} < 0 outside`);
  assert.match(shown.text, /Outside workspace/);
  assert.match(shown.text, /beyond reach/);
  assert.match(shown.line, /outside the workspace by/);
  assert.equal(shown.approx, shown.hasApproxPose, 'the approximate pose is drawn when the server sends one');
  assert.ok(shown.hasApproxPose, 'protocol: approximate_pose present when not reachable');
  await page.screenshot({ path: path.join(screenshotDir(), 'workspace_warning.png') });
  assert.deepEqual(errors, []);
});
