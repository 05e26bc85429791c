// The server goes away and comes back on the same port: the page says it is disconnected,
// turns live off (and the controls that need the link), reconnects by itself with a new
// session, and does not turn live back on.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, openPage, pageReady, screenshotDir, skip, armAndGoLive, STEP_MS } from './lib/harness.mjs';

run('reconnects after the server restarts, live stays off', async () => {
  let server = await startServer();
  if (!server.proc) await skip('this test restarts its own server (IK6R_E2E_URL given)');
  const port = Number(new URL(server.url).port);
  const { context } = await launchBrowser();
  const { page, errors } = await openPage(context, `${server.url}/`);
  await pageReady(page);
  // Live needs an armed supervisor, which needs the motor link: only with the mock board.
  const motors = await page.evaluate(() => window.ik6r.page.state.link && window.ik6r.page.state.link.state !== 'none');
  if (motors) {
    await armAndGoLive(page);
  } else {
    await page.click('#take-control');
    await page.waitForFunction(() => window.ik6r.page.you === true, null, { timeout: STEP_MS });
  }
  const session1 = await page.evaluate(() => window.ik6r.page.session);

  await server.stop();
  await page.waitForFunction(() => document.getElementById('link-status').dataset.state === 'lost', null, { timeout: STEP_MS });
  const down = await page.evaluate(() => ({
    live: window.ik6r.page.live, liveBox: document.getElementById('live').checked, you: window.ik6r.page.you,
    banner: document.getElementById('banner').hidden ? '' : document.getElementById('banner').textContent,
    arm: document.getElementById('arm').disabled, take: document.getElementById('take-control').disabled,
  }));
  assert.deepEqual({ live: down.live, liveBox: down.liveBox, you: down.you, arm: down.arm, take: down.take },
    { live: false, liveBox: false, you: false, arm: true, take: true });
  assert.match(down.banner, /Disconnected/);
  await page.screenshot({ path: path.join(screenshotDir(), 'reconnect_down.png') });
  // The state age keeps growing while nothing arrives.
  const age1 = await page.evaluate(() => performance.now() - window.ik6r.page.lastStateAt);
  assert.ok(age1 > 0);

  server = await startServer({ port });
  await page.waitForFunction((s1) => document.getElementById('link-status').dataset.state === 'connected'
    && window.ik6r.page.session && window.ik6r.page.session !== s1, session1, { timeout: 60000, polling: 50 });
  await pageReady(page);
  const up = await page.evaluate(() => ({ live: window.ik6r.page.live, banner: document.getElementById('banner').hidden }));
  assert.deepEqual(up, { live: false, banner: true }, 'reconnected, live still off');
  // The page is usable again: a new IK reply arrives for the target.
  const seq = await page.evaluate(() => window.ik6r.page.drawnSeq);
  await page.evaluate(() => { const el = document.getElementById('slider-z'); el.value = String(Number(el.value) - 0.01); el.dispatchEvent(new Event('input')); });
  await page.waitForFunction((s) => window.ik6r.page.drawnSeq > s, seq, { timeout: STEP_MS });
  // Chromium logs the refused WebSocket connections while the server is down; nothing else.
  const unexpected = errors.filter((e) => !/WebSocket connection to .* failed|ERR_CONNECTION_REFUSED|request failed: .*\/ws/.test(e));
  assert.deepEqual(unexpected, []);
});
