// One source of truth for the mode (at 390x844, 1280x800 and 1920x1080): the top bar and an
// overlay in the 3D view show the server's mode and reasons. Live with a target out of reach
// the server refuses it and holds the arm (STALE_COMMAND): the page then says it holds and
// why (the refusal too), never "LIVE: targets stream", and the overlay gives the nearest
// reachable pose. Live off shows the dead-man released; an e-stop shows in both places, and so
// does a lost link to the server.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, screenshotDir, getJson, until, armAndGoLive, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, openAt, inViewport } from './lib/viewports.mjs';

const shown = (page) => page.evaluate(() => {
  const r = (id) => { const b = document.getElementById(id).getBoundingClientRect(); return { left: b.left, top: b.top, right: b.right, bottom: b.bottom, width: b.width, height: b.height }; };
  const t = (id) => document.getElementById(id).textContent;
  return {
    pill: t('mode'), level: document.getElementById('mode').dataset.level, headline: t('view-headline'),
    details: t('view-details'), reach: t('view-reach'), reasons: t('view-reasons'), live: t('live-state'), deadman: t('deadman'),
    overlay: r('view-status'), reachBox: r('view-reach'), view: r('view'), vw: innerWidth, vh: innerHeight,
    aria: document.getElementById('view-headline').getAttribute('aria-live'),
    mode: window.ik6r.page.state.mode, refusal: window.ik6r.page.refusal,
  };
});

function overlayOnScreen(s, what) {
  assert.ok(inViewport(s.overlay, s.vw, s.vh), `${what}: the overlay is inside the viewport ${JSON.stringify(s.overlay)}`);
  assert.ok(s.overlay.left >= s.view.left - 0.5 && s.overlay.right <= s.view.right + 0.5 && s.overlay.top >= s.view.top - 0.5 && s.overlay.bottom <= s.view.bottom + 0.5,
    `${what}: the overlay is in the 3D view`);
}

run('the page shows the server mode and why, in the top bar and the view', async () => {
  const server = await startServer();
  const robot = await getJson(`${server.url}/api/v1/robot`);
  const { context } = await launchBrowser();
  for (const vp of VIEWPORTS) {
    const { page, errors } = await openAt(context, `${server.url}/`, vp);
    let s = await shown(page);
    assert.match(s.pill, /disarmed/, vp.name);
    assert.match(s.headline, /DISARMED/, vp.name);
    assert.equal(s.aria, 'polite');
    overlayOnScreen(s, `${vp.name} disarmed`);

    await armAndGoLive(page);
    // One summary feeds all three, so they agree in the same moment (a busy machine may let the
    // stream go stale for a moment: then none of them says streaming).
    await page.waitForFunction(() => /STREAMING/.test(document.getElementById('view-headline').textContent), null, { timeout: STEP_MS });
    s = await shown(page);
    if (/STREAMING/.test(s.headline)) {
      assert.match(s.live, /LIVE: targets stream/, vp.name);
      assert.match(s.pill, /streaming/, vp.name);
    } else {
      assert.doesNotMatch(s.live, /targets stream/, vp.name);
      assert.doesNotMatch(s.pill, /streaming/, vp.name);
    }
    assert.match(s.deadman, /held/, vp.name);

    // Out of reach, live: refused, and the server holds the arm.
    const far = robot.workspace.center.x + 2 * robot.workspace.reach_max;
    await page.fill('#num-x', String(far * 1000));
    await page.press('#num-x', 'Enter');
    await page.locator('#num-x').blur();
    await until('the server to hold the arm', async () => (await getJson(`${server.url}/api/v1/state`)).mode === 'holding', STEP_MS);
    await page.waitForFunction(() => window.ik6r.page.state.mode === 'holding' && window.ik6r.page.refusal !== null
      && /out of reach/.test(document.getElementById('view-reach').textContent), null, { timeout: STEP_MS });
    s = await shown(page);
    assert.doesNotMatch(s.live, /targets stream/, `${vp.name}: no streaming claim while holding (${s.live})`);
    assert.match(s.live, /HOLDS/, vp.name);
    assert.ok(s.live.includes(s.refusal.code), `${vp.name}: the refusal (${s.refusal.code}) is named: ${s.live}`);
    assert.match(s.pill, /holding/, vp.name);
    assert.match(s.pill, /stale command/, vp.name);
    assert.match(s.headline, /HOLDING: stale command/, vp.name);
    assert.ok(s.details.includes(`last target refused: ${s.refusal.code}`), `${vp.name}: ${s.details}`);
    assert.match(s.reach, /out of reach by [\d.]+ mm; nearest reachable pose x [-\d.]+, y [-\d.]+, z [-\d.]+ mm/, vp.name);
    assert.ok(inViewport(s.reachBox, s.vw, s.vh) && s.reachBox.height >= 12, `${vp.name}: the nearest reachable pose is on screen, whole`);
    assert.match(s.details, /Outside workspace/, `${vp.name}: the warnings are in the view: ${s.details}`);
    overlayOnScreen(s, `${vp.name} holding`);
    await page.screenshot({ path: path.join(screenshotDir(), `mode_status_holding_${vp.name}.png`) });

    // Live off: the dead-man is released (the server says so), and no live line.
    await page.evaluate(() => document.getElementById('live').click());
    await page.waitForFunction(() => /released/.test(document.getElementById('deadman').textContent)
      && /dead-man released/.test(document.getElementById('view-details').textContent), null, { timeout: STEP_MS });
    s = await shown(page);
    assert.match(s.live, /preview/, vp.name);

    // E-stop: both places.
    await page.keyboard.press('Escape');
    await page.waitForFunction(() => /E-STOP/.test(document.getElementById('view-headline').textContent)
      && /E-STOP/.test(document.getElementById('mode').textContent), null, { timeout: STEP_MS });
    s = await shown(page);
    assert.equal(s.level, 'bad');
    overlayOnScreen(s, `${vp.name} e-stop`);
    await page.screenshot({ path: path.join(screenshotDir(), `mode_status_estop_${vp.name}.png`) });
    await page.waitForFunction(() => !document.getElementById('estop-reset').disabled, null, { timeout: STEP_MS });
    await page.click('#estop-reset');
    await until('the reset', async () => !(await getJson(`${server.url}/api/v1/state`)).estop, STEP_MS);
    assert.deepEqual(errors, [], vp.name);
    await page.close();
  }

  // The server goes away: LINK LOST in both places, and live is off.
  const { page } = await openAt(context, `${server.url}/`, VIEWPORTS[1]);
  await server.stop();
  await page.waitForFunction(() => /LINK LOST/.test(document.getElementById('view-headline').textContent)
    && /link lost/.test(document.getElementById('mode').textContent), null, { timeout: STEP_MS });
  const s = await shown(page);
  assert.equal(s.level, 'bad');
  overlayOnScreen(s, 'link lost');
  await page.screenshot({ path: path.join(screenshotDir(), 'mode_status_link_lost.png') });
});
