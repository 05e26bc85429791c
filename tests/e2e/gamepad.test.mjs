// Item 10: a gamepad / 3D mouse as a jog source with a dead-man button. navigator.getGamepads
// is replaced in the page (an init script) by one SpaceMouse-like pad (six axes, no standard
// mapping) that the test moves. Live, with the button up the server's dead-man is engaged and
// not held; held, it is held (REST state.deadman); an axis pushed moves the arm along +x
// through jog ops; releasing the button stops it (jog_stop: the state stops streaming) and
// releases the enable. At each viewport.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, screenshotDir, getJson, until, armAndGoLive, leaveLiveAndDisarm, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, openAt, inViewport } from './lib/viewports.mjs';

const PAD_ID = 'Test 3Dconnexion SpaceMouse (Vendor: 256f Product: c635)';

run('gamepad jog with a dead-man button', async () => {
  const server = await startServer();
  const state = () => getJson(`${server.url}/api/v1/state`);
  const { context } = await launchBrowser();
  await context.addInitScript((id) => {
    const buttons = [{ pressed: false, touched: false, value: 0 }, { pressed: false, touched: false, value: 0 }];
    window.__pad = { id, index: 0, connected: true, mapping: '', timestamp: 0, axes: [0, 0, 0, 0, 0, 0], buttons };
    window.__setPad = ({ axes, button }) => {
      if (axes) window.__pad.axes = axes;
      if (button !== undefined) window.__pad.buttons[0] = { pressed: button, touched: button, value: button ? 1 : 0 };
      window.__pad.timestamp = performance.now();
    };
    navigator.getGamepads = () => [window.__pad, null, null, null];
  }, PAD_ID);
  for (const vp of VIEWPORTS) {
    const { page, errors } = await openAt(context, `${server.url}/`, vp);
    await page.waitForFunction((id) => !document.getElementById('gamepad-status').hidden && document.getElementById('gamepad-status').textContent.startsWith(id), PAD_ID, { timeout: STEP_MS });
    assert.match(await page.locator('#gamepad-status').textContent(), /hold button 1 \(the dead-man\) to jog/);
    await armAndGoLive(page);
    // Button up: the dead-man is engaged and released; nothing streams.
    await until('the dead-man engaged, not held', async () => { const d = (await state()).deadman; return d.engaged && !d.held; }, STEP_MS);
    await page.evaluate(() => window.__setPad({ button: true }));
    await until('the dead-man held', async () => (await state()).deadman.held, STEP_MS);
    const x0 = (await state()).tcp_pose.position.x;
    await page.evaluate(() => window.__setPad({ axes: [1, 0, 0, 0, 0, 0] }));
    const moving = await until('the arm moved 10 mm along +x on the pad', async () => {
      const s = await state();
      return s.tcp_pose.position.x - x0 > 0.01 ? s : null;
    }, STEP_MS);
    assert.equal(moving.deadman.held, true, vp.name);
    const shown = await page.evaluate(() => {
      const el = document.getElementById('gamepad-status');
      el.scrollIntoView({ block: 'nearest' });
      return { text: el.textContent, cls: el.dataset.deadman, jogs: window.ik6r.page.pad.jogs, r: el.getBoundingClientRect().toJSON(), vw: innerWidth, vh: innerHeight };
    });
    assert.match(shown.text, /dead-man held · jogging/, vp.name);
    assert.ok(shown.jogs > 0, vp.name);
    assert.ok(inViewport(shown.r, shown.vw, shown.vh), `${vp.name}: the pad line is on screen ${JSON.stringify(shown.r)}`);
    await page.screenshot({ path: path.join(screenshotDir(), `gamepad_${vp.name}.png`) });
    // Release the button with the axis still pushed: jog_stop and enable held:false.
    await page.evaluate(() => window.__setPad({ button: false }));
    const held = await until('the arm held, the dead-man released', async () => {
      const s = await state();
      return !s.live && s.deadman.engaged && !s.deadman.held ? s : null;
    }, STEP_MS);
    assert.equal(held.armed, true, `${vp.name}: still armed (a hold, not a disarm)`);
    await page.waitForFunction(() => document.getElementById('deadman').textContent === 'dead-man released', null, { timeout: STEP_MS });
    const stops = await page.evaluate(() => window.ik6r.page.jog.stops);
    assert.ok(stops > 0, `${vp.name}: jog_stop was sent`);
    // Nothing more moves: the pushed axis does nothing without the button.
    const jogs = await page.evaluate(() => window.ik6r.page.pad.jogs);
    await new Promise((r) => setTimeout(r, 300));
    assert.equal(await page.evaluate(() => window.ik6r.page.pad.jogs), jogs, `${vp.name}: no jog without the dead-man`);
    await page.evaluate(() => window.__setPad({ axes: [0, 0, 0, 0, 0, 0] }));
    await leaveLiveAndDisarm(page);
    await page.evaluate(() => document.getElementById('release-control').click());
    await until('control released', async () => (await state()).controller === null, STEP_MS);
    assert.deepEqual(errors, [], vp.name);
    await page.close();
  }
});
