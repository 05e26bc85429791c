// Item 8, what can be checked without timing: the view draws only what changed, and the live
// stream keeps itself alive. The gizmo grabbed and held still draws no frame at all (the page
// used to draw every animation frame while a drag was engaged); going live with the pointer
// still held on the gizmo, the page's own stream (a steady paced send with a keepalive) keeps
// the server streaming: REST state stays live, with no stale hold, its target the page's.
// The figures (fps, input -> ghost, send intervals) come from bench/web/bench_live.mjs.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, screenshotDir, getJson, until, armAndGoLive, leaveLiveAndDisarm, grabGizmo, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, openAt, inViewport } from './lib/viewports.mjs';

const frames = (page, n) => page.evaluate((k) => new Promise((resolve) => {
  let left = k;
  const step = () => { if (--left <= 0) resolve(); else requestAnimationFrame(step); };
  requestAnimationFrame(step);
}), n);

run('only changes are drawn; a held control streams on', async () => {
  const server = await startServer();
  const state = () => getJson(`${server.url}/api/v1/state`);
  const { context } = await launchBrowser();
  for (const vp of VIEWPORTS) {
    const { page, errors } = await openAt(context, `${server.url}/`, vp);
    const at = await grabGizmo(page);
    await page.mouse.move(at.x - 12, at.y + 6);
    // The reply to that move drawn, nothing pending: then the pointer stays where it is.
    await page.waitForFunction(() => { const p = window.ik6r.page, c = window.ik6r.coalescer; return p.drawnSeq === p.ikSeq && c.pending === null && c.inflight === null; }, null, { timeout: STEP_MS, polling: 20 });
    await frames(page, 3);
    const before = await page.evaluate(() => ({ n: window.ik6r.stats.renders.length, last: window.ik6r.stats.renders.at(-1), dragging: window.ik6r.view.dragging }));
    assert.equal(before.dragging, true, `${vp.name}: the gizmo is held`);
    await frames(page, 30);
    const after = await page.evaluate(() => ({ n: window.ik6r.stats.renders.length, last: window.ik6r.stats.renders.at(-1) }));
    assert.equal(after.last, before.last, `${vp.name}: 30 animation frames with the gizmo held still drew nothing`);

    // Live with the pointer still held on the gizmo: the stream keeps itself alive.
    await armAndGoLive(page);
    await until('the server streams', async () => (await state()).live, STEP_MS);
    // Counted from here (arming and turning live on are not the held control). Held still for 1.5 s, as an operator would: no stale hold. A page whose keep-alive is
    // broken trips it in every window; a busy 2-core machine (the browser or the server
    // starved past 150 ms) may in one, so up to three windows are tried.
    let s, held = null;
    const windows = [];
    for (let w = 0; w < 3 && held === null; ++w) {
      const stale0 = (await state()).counters.stale_holds;
      await page.evaluate(() => {
        const probe = { last: performance.now(), max: 0 };
        probe.id = setInterval(() => { const n = performance.now(); probe.max = Math.max(probe.max, n - probe.last); probe.last = n; }, 10);
        window.ik6rGapProbe = probe;
      });
      await new Promise((r) => setTimeout(r, 1500));
      const starvedMs = await page.evaluate(() => { clearInterval(window.ik6rGapProbe.id); return window.ik6rGapProbe.max; });
      s = await state();
      windows.push(`${s.counters.stale_holds - stale0} stale holds, longest page timer gap ${starvedMs.toFixed(0)} ms`);
      if (s.counters.stale_holds === stale0) held = w;
      else await until('the stream to resume', async () => (await state()).live, STEP_MS);
    }
    assert.notEqual(held, null, `${vp.name}: a stale hold in every window while the control was held (${windows.join('; ')})`);
    const target = await page.evaluate(() => window.ik6r.page.targetPose.position);
    assert.equal(s.live, true, `${vp.name}: still streaming (${s.mode} ${s.reasons})`);
    assert.ok(!s.reasons.includes('STALE_COMMAND'), vp.name);
    assert.ok(Math.hypot(s.target_pose.position.x - target.x, s.target_pose.position.y - target.y, s.target_pose.position.z - target.z) < 1e-6,
      `${vp.name}: the server's target is the page's`);
    const line = await page.evaluate(() => {
      const el = document.getElementById('live-state');
      el.scrollIntoView({ block: 'nearest' });
      return { text: el.textContent, cls: el.className, r: el.getBoundingClientRect().toJSON(), vw: innerWidth, vh: innerHeight };
    });
    assert.equal(line.text, 'LIVE: targets stream to the arm', vp.name);
    assert.equal(line.cls, 'live-on', vp.name);
    assert.ok(inViewport(line.r, line.vw, line.vh), vp.name);
    await page.screenshot({ path: path.join(screenshotDir(), `render_pacing_${vp.name}.png`) });
    await page.mouse.up();
    await leaveLiveAndDisarm(page);
    await page.evaluate(() => document.getElementById('release-control').click());
    await until('control released', async () => (await state()).controller === null, STEP_MS);
    assert.deepEqual(errors, [], vp.name);
    await page.close();
  }
});
