// Moving a target slider updates the IK view: a new reply answering the moved target is
// drawn (ghosts and table) soon after the input. The latency is measured input -> frame.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, openPage, pageReady, setSlider, screenshotDir, postJson, until, STEP_MS } from './lib/harness.mjs';

// Best-of-N against this limit: it shows the path has no built-in delay, and a loaded CI
// machine cannot make the best of ten slow. The p95 figure is printed (and reported by
// bench/web/bench_page.mjs), not asserted.
const LIMIT_MS = Number(process.env.IK6R_E2E_SLIDER_LIMIT_MS || 200);

run('slider updates the IK view', async () => {
  const server = await startServer();
  const { context } = await launchBrowser();
  const { page, errors } = await openPage(context, `${server.url}/`);
  await pageReady(page);
  const x0 = await page.evaluate(() => window.ik6r.page.target.x);
  const latencies = [];
  for (let k = 1; k <= 10; ++k) {
    const before = await page.evaluate(() => ({ n: window.ik6r.stats.latencies.length, seq: window.ik6r.page.drawnSeq,
      q: JSON.stringify(window.ik6r.page.ik.solutions.map((s) => s.joint_state.position)) }));
    const x = x0 + (k % 2 ? 1 : -1) * 0.004 * k;
    await setSlider(page, 'x', x);
    await page.waitForFunction((n) => window.ik6r.stats.latencies.length > n, before.n, { timeout: STEP_MS, polling: 10 });
    const after = await page.evaluate(() => ({ seq: window.ik6r.page.drawnSeq, lat: window.ik6r.stats.latencies.at(-1),
      q: JSON.stringify(window.ik6r.page.ik.solutions.map((s) => s.joint_state.position)), x: window.ik6r.page.target.x,
      num: document.getElementById('num-x').value, unit: window.ik6r.page.units.length }));
    assert.ok(after.seq > before.seq, 'a newer IK reply was drawn');
    assert.notEqual(after.q, before.q, 'the slots changed with the target');
    assert.ok(Math.abs(after.x - x) < 1e-3, 'target follows the slider');
    assert.ok(Math.abs(Number(after.num) - x * (after.unit === 'mm' ? 1000 : 1)) < 1, 'the number field follows the slider');
    latencies.push(after.lat);
  }
  latencies.sort((a, b) => a - b);
  console.log(`slider -> ghosts latency ms: min ${latencies[0].toFixed(1)} median ${latencies[5].toFixed(1)} max ${latencies[9].toFixed(1)}`);
  assert.ok(latencies[0] <= LIMIT_MS, `best slider -> ghost latency ${latencies[0].toFixed(1)} ms > ${LIMIT_MS} ms`);
  await page.screenshot({ path: path.join(screenshotDir(), 'slider_ik.png') });

  // A joint slider: the target pose follows by FK (the server's /fk agrees) and the IK view
  // answers with a solution at those joints.
  const q = await page.evaluate(() => {
    const p = window.ik6r.page;
    const i = 0;
    const el = document.getElementById(`joint-${i}`);
    const lo = Number(el.min), hi = Number(el.max);
    el.value = String(lo + 0.3 * (hi - lo));
    el.dispatchEvent(new Event('input', { bubbles: true }));
    return p.names.map((_, j) => Number(document.getElementById(`joint-${j}`).value));
  });
  const fk = await postJson(`${server.url}/api/v1/fk`, { joint_state: { position: q } });
  assert.equal(fk.status, 200, fk.text);
  const shown = await page.evaluate(() => window.ik6r.page.targetPose.position);
  const fp = fk.json.pose.position;
  assert.ok(Math.hypot(shown.x - fp.x, shown.y - fp.y, shown.z - fp.z) < 1e-6, 'target = FK(joint sliders)');
  await until('an IK solution at the slider joints', () => page.evaluate((want) => {
    const p = window.ik6r.page;
    if (!p.ik) return false;
    return p.ik.solutions.some((s) => s.valid && s.joint_state.position.every((v, j) => Math.abs(Math.atan2(Math.sin(v - want[j]), Math.cos(v - want[j]))) < 1e-6));
  }, q), STEP_MS);
  assert.deepEqual(errors, []);
});
