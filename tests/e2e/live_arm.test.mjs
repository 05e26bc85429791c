// Take control, arm, go live and move the target: the measured arm (mock board, GET /state)
// moves toward the chosen solution. A second page is an observer and cannot command.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, openPage, pageReady, setSlider, screenshotDir, getJson, until, armAndGoLive, rearmWhenHeld, leaveLiveAndDisarm, STEP_MS } from './lib/harness.mjs';

const dist = (a, b) => Math.max(...a.map((v, i) => Math.abs(v - b[i])));

run('live mode moves the measured arm toward the target', async () => {
  const server = await startServer();
  const { context } = await launchBrowser();
  const { page, errors } = await openPage(context, `${server.url}/`);
  await pageReady(page);

  await page.click('#take-control');
  await page.waitForFunction(() => window.ik6r.page.you === true, null, { timeout: STEP_MS });

  // The observer: sees the state, may not arm, release or go live.
  const observer = await openPage(context, `${server.url}/`);
  await pageReady(observer.page);
  const obs = await observer.page.evaluate(() => ({
    you: window.ik6r.page.you, arm: document.getElementById('arm').disabled, live: document.getElementById('live').disabled,
    release: document.getElementById('release-control').disabled, status: document.getElementById('control-status').textContent,
    estop: document.getElementById('estop').disabled,
  }));
  assert.deepEqual({ you: obs.you, arm: obs.arm, live: obs.live, release: obs.release, estop: obs.estop },
    { you: false, arm: true, live: true, release: true, estop: false });
  assert.match(obs.status, /observer/);
  await observer.page.close();

  const rearmIfHeld = rearmWhenHeld(page, server.url, await armAndGoLive(page));
  const start = (await getJson(`${server.url}/api/v1/state`)).measured.position;
  const { x, z } = await page.evaluate(() => window.ik6r.page.target);
  await setSlider(page, 'x', x - 0.03);
  await setSlider(page, 'z', z - 0.04);
  // The reply to the moved target (not to the one that went out when live turned on).
  const sentSeq = await until('the moved target to be sent', () => page.evaluate(() => {
    const c = window.ik6r.coalescer;
    return c.pending === null ? c.seq : null;
  }), STEP_MS);
  const goal = await until('an accepted live IK reply to the moved target', async () => {
    if (await rearmIfHeld()) return null;
    return page.evaluate((seq) => {
      const p = window.ik6r.page;
      return p.ik && p.drawnSeq >= seq && p.ik.accepted === true && p.chosen >= 0 ? p.ik.solutions[p.chosen].joint_state.position : null;
    }, sentSeq);
  }, STEP_MS * 2);
  const d0 = dist(start, goal);
  assert.ok(d0 > 0.005, `the new target is a real move (${d0} rad)`);
  const end = await until('the measured arm to approach the target', async () => {
    if (await rearmIfHeld()) return null;
    const s = await getJson(`${server.url}/api/v1/state`);
    return dist(s.measured.position, goal) < Math.min(0.5 * d0, 0.01) ? s : null;
  }, 60000, 100);
  assert.ok(dist(end.measured.position, start) > 0.5 * d0, 'the measured joints moved');
  // The page draws the same measured arm the server reports.
  await until('the page to show the measured state', () => page.evaluate((g) => {
    const m = window.ik6r.page.state.measured.position;
    return Math.max(...m.map((v, i) => Math.abs(v - g[i]))) < 0.02;
  }, goal), STEP_MS);
  await page.screenshot({ path: path.join(screenshotDir(), 'live_arm.png') });
  // Live is the dead-man: the server sees it held while live is on, and released when it is off.
  const held = (await getJson(`${server.url}/api/v1/state`)).deadman;
  assert.deepEqual(held, { engaged: true, held: true });
  // A hidden tab (fault matrix W9) releases it, and showing the tab again holds it again.
  const setVisibility = (state) => page.evaluate((v) => {
    Object.defineProperty(document, 'visibilityState', { value: v, configurable: true });
    document.dispatchEvent(new Event('visibilitychange'));
  }, state);
  await setVisibility('hidden');
  await until('the dead-man released when the tab hides', async () =>
    !(await getJson(`${server.url}/api/v1/state`)).deadman.held, STEP_MS);
  await setVisibility('visible');
  await until('the dead-man held again when the tab shows', async () =>
    (await getJson(`${server.url}/api/v1/state`)).deadman.held, STEP_MS);
  await page.evaluate(() => { const live = document.getElementById('live'); if (live.checked) live.click(); });
  await until('the dead-man released when live is off', async () =>
    !(await getJson(`${server.url}/api/v1/state`)).deadman.held, STEP_MS);
  await leaveLiveAndDisarm(page);
  assert.deepEqual(errors, []);
});
