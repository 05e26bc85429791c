// E-stop: the Escape key latches it (GET /state says so and keeps saying so), the page turns
// live off and blocks arming; an observer's click latches it too; only a deliberate reset
// by the controller clears it.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, openPage, pageReady, screenshotDir, getJson, until, armAndGoLive, STEP_MS } from './lib/harness.mjs';

run('e-stop latches and the server reports it', async () => {
  const server = await startServer();
  const { context } = await launchBrowser();
  const { page, errors } = await openPage(context, `${server.url}/`);
  await pageReady(page);
  await armAndGoLive(page);

  await page.keyboard.press('Escape');
  const s = await until('GET /state to report the e-stop', async () => {
    const st = await getJson(`${server.url}/api/v1/state`);
    return st.estop ? st : null;
  }, STEP_MS);
  assert.equal(s.mode, 'estop');
  assert.equal(s.armed, false, 'e-stop disarms');
  await page.waitForFunction(() => document.getElementById('estop').classList.contains('latched')
    && document.getElementById('mode').dataset.mode === 'estop', null, { timeout: STEP_MS });
  const ui = await page.evaluate(() => ({ live: window.ik6r.page.live, liveBox: document.getElementById('live').checked,
    liveDisabled: document.getElementById('live').disabled, arm: document.getElementById('arm').disabled,
    reset: document.getElementById('estop-reset').disabled }));
  assert.deepEqual(ui, { live: false, liveBox: false, liveDisabled: true, arm: true, reset: false });
  await page.screenshot({ path: path.join(screenshotDir(), 'estop.png') });

  // Latched: still set a while later, with nobody resetting it.
  await new Promise((r) => setTimeout(r, 500));
  assert.equal((await getJson(`${server.url}/api/v1/state`)).estop, true, 'e-stop stays latched');

  await page.click('#estop-reset');
  await until('the reset to clear the e-stop', async () => !(await getJson(`${server.url}/api/v1/state`)).estop, STEP_MS);

  // From an observer: the button works without control.
  const observer = await openPage(context, `${server.url}/`);
  await pageReady(observer.page);
  assert.equal(await observer.page.evaluate(() => window.ik6r.page.you), false);
  await observer.page.click('#estop');
  await until('the observer e-stop to latch', async () => (await getJson(`${server.url}/api/v1/state`)).estop, STEP_MS);
  assert.deepEqual(errors, []);
  assert.deepEqual(observer.errors, []);
});
