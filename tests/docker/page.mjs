// The compose demo's page in chromium, as README's Docker section says to open it:
// http://127.0.0.1:8080/?token=TOKEN once. Passes when the page has drawn the arm, holds an IK
// reply and state over its WebSocket (link "connected"), with no console errors and no request
// to anywhere but the server. Uses the browser tests' harness (tests/e2e/lib/harness.mjs).
//   node tests/docker/page.mjs http://127.0.0.1:8080 TOKEN
import assert from 'node:assert/strict';
import { run, launchBrowser, openPage, pageReady } from '../e2e/lib/harness.mjs';

const [base, token] = process.argv.slice(2);
run('compose demo page', async () => {
  const { context } = await launchBrowser();
  const foreign = [];
  context.on('request', (r) => { if (!r.url().startsWith(base) && !r.url().startsWith('data:')) foreign.push(r.url()); });
  const { page, errors } = await openPage(context, `${base}/?token=${encodeURIComponent(token)}`);
  await pageReady(page);
  const shown = await page.evaluate(() => ({
    robot: document.getElementById('robot-name').textContent,
    rows: document.querySelectorAll('#solutions tbody tr').length,
    link: document.getElementById('link-status').dataset.state,
  }));
  console.log(`page: robot ${shown.robot}, ${shown.rows} IK slots, link ${shown.link}`);
  assert.equal(shown.rows, 8, 'eight IK slots listed');
  // The token now lives in a cookie: a reload without it in the URL still gets the page's API.
  await page.goto(`${base}/`, { waitUntil: 'load' });
  await pageReady(page);
  assert.deepEqual(foreign, [], 'no request leaves the server');
  assert.deepEqual(errors, [], 'no console errors');
});
