// Item 4: the measured arm's warnings reach every client. A REST script (not this page) takes
// control and moves the arm to a wrist singularity (phi5 = 0); the page, an observer that never
// commanded anything, lists "Measured arm: Wrist
// singularity" in the warnings and names it in the view's status overlay, at each viewport.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, screenshotDir, getJson, postJson, until, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, openAt, inViewport } from './lib/viewports.mjs';

async function rest(url, route, lease, body) {
  const res = await fetch(`${url}/api/v1/${route}`, {
    method: 'POST', headers: { 'content-type': 'application/json', 'X-Ik6r-Client': 'script', ...(lease ? { 'X-Ik6r-Lease': lease } : {}) },
    body: JSON.stringify(body ?? {}),
  });
  return { status: res.status, json: await res.json().catch(() => null) };
}

run('the measured arm\'s wrist singularity is shown to an observer', async () => {
  const server = await startServer();
  const robot = await getJson(`${server.url}/api/v1/robot`);
  const ctl = await rest(server.url, 'control/request');
  assert.equal(ctl.status, 200, JSON.stringify(ctl.json));
  const lease = ctl.json.lease;
  // Arming can be lost to a loaded machine's link hold: retried like an operator would.
  await until('the script armed', async () => {
    const st = await getJson(`${server.url}/api/v1/state`);
    if (st.armed) return true;
    await rest(server.url, 'arm', lease);
    return false;
  }, STEP_MS * 2, 300);
  const phi5Zero = (0 - robot.offset[4]) / robot.direction[4];
  // Point-to-point moves of at most 0.4 rad (the jump guard is 0.5 rad).
  await until('the measured arm at the wrist singularity', async () => {
    const st = await getJson(`${server.url}/api/v1/state`);
    if (st.measured_warnings.some((w) => w.code === 'NEAR_WRIST_SINGULARITY')) return true;
    if (!st.armed) await rest(server.url, 'arm', lease);
    const q = st.commanded.position.slice();
    q[4] += Math.max(-0.4, Math.min(0.4, phi5Zero - q[4]));
    await rest(server.url, 'move', lease, { joint_state: { name: robot.joint_names, position: q } });
    return false;
  }, STEP_MS * 3, 400);
  const st = await getJson(`${server.url}/api/v1/state`);
  assert.match(st.measured_warnings.find((w) => w.code === 'NEAR_WRIST_SINGULARITY').message, /^measured arm: /);

  const { context } = await launchBrowser();
  for (const vp of VIEWPORTS) {
    const { page, errors } = await openAt(context, `${server.url}/`, vp);
    await page.waitForSelector('#warnings li[data-source="measured"][data-code="NEAR_WRIST_SINGULARITY"]', { timeout: STEP_MS, state: 'attached' });
    const shown = await page.evaluate(() => {
      const li = document.querySelector('#warnings li[data-source="measured"][data-code="NEAR_WRIST_SINGULARITY"]');
      li.scrollIntoView({ block: 'nearest' });
      const r = li.getBoundingClientRect();
      const details = [...document.querySelectorAll('#view-details li')];
      const line = details.find((d) => /Measured arm: Wrist singularity/.test(d.textContent));
      return {
        you: window.ik6r.page.you, text: li.textContent, rect: { left: r.left, top: r.top, right: r.right, bottom: r.bottom, width: r.width, height: r.height },
        line: line ? line.textContent : null, lineRect: line ? line.getBoundingClientRect().toJSON() : null,
        view: document.getElementById('view').getBoundingClientRect().toJSON(), vw: innerWidth, vh: innerHeight,
        live: document.getElementById('warnings-live').textContent,
      };
    });
    assert.equal(shown.you, false, `${vp.name}: the page is an observer`);
    assert.match(shown.text, /^Measured arm: Wrist singularity\|sin φ5\| 0\.0/, vp.name);
    assert.ok(inViewport(shown.rect, shown.vw, shown.vh), `${vp.name}: the warning row is on screen ${JSON.stringify(shown.rect)}`);
    assert.ok(shown.line, `${vp.name}: the view's overlay names the measured arm's warning`);
    const l = shown.lineRect, v = shown.view;
    assert.ok(l.width > 0 && l.left >= v.left - 0.5 && l.top >= v.top - 0.5 && l.bottom <= v.bottom + 0.5, `${vp.name}: the overlay line is inside the view ${JSON.stringify(l)}`);
    assert.match(shown.live, /Measured arm: Wrist singularity/, vp.name);
    await page.screenshot({ path: path.join(screenshotDir(), `measured_warning_${vp.name}.png`) });
    assert.deepEqual(errors, [], vp.name);
    await page.close();
  }
  // The server still says the script holds control: the page never took it.
  const after = await getJson(`${server.url}/api/v1/state`);
  assert.equal(after.controller, 'rest:script');
});
