// Bench (not a test; nothing is asserted about speed): the first render of the arm after
// navigation, frames per second while dragging the gizmo in headless chromium, and slider ->
// new ghosts on screen latency (p50/p95) on loopback. It checks only that each measurement
// really happened (the drag engaged, replies came).   node bench/web/bench_page.mjs
import assert from 'node:assert/strict';
import os from 'node:os';
import { run, startServer, launchBrowser, openPage, pageReady, setSlider, STEP_MS } from '../../tests/e2e/lib/harness.mjs';
import { percentile } from '../../web/js/history.js';

const SLIDER_MOVES = Number(process.env.IK6R_E2E_SLIDER_MOVES || 60);
const DRAG_MS = Number(process.env.IK6R_E2E_DRAG_MS || 3000);

run('measure page figures', async () => {
  const server = await startServer();
  const { context } = await launchBrowser();

  // First render, three times: a cold load, then reloads with the module cache warm.
  // firstArmRenderMs: the arm's first frame is submitted (WebGL calls made); the next
  // animation frame comes once the browser has composited that frame, under --disable-gpu
  // after reading the WebGL canvas back from SwiftShader.
  const firstRenders = [];
  const nextFrames = [];
  const { page } = await openPage(context, `${server.url}/`);
  for (let i = 0; i < 3; ++i) {
    if (i > 0) await page.goto(`${server.url}/`, { waitUntil: 'load', timeout: 90000 });
    await page.waitForFunction(() => window.ik6r && window.ik6r.stats.nextFrameAfterArmMs !== null, null, { timeout: 60000, polling: 20 });
    const s = await page.evaluate(() => ({ ...window.ik6r.stats }));
    firstRenders.push(s.firstArmRenderMs);
    nextFrames.push(s.nextFrameAfterArmMs);
  }
  await pageReady(page);

  // Drag the gizmo from its centre in a circle. Grabbing it is retried: on a loaded machine
  // the press can land before the page has drawn the gizmo where it was projected.
  let at = null;
  for (let attempt = 0; attempt < 5 && !at; ++attempt) {
    const p = await page.evaluate(() => {
      const v = window.ik6r.view;
      v.render();
      const q = v.target.position.clone().project(v.camera);
      const r = v.renderer.domElement.getBoundingClientRect();
      return { x: r.left + (q.x + 1) / 2 * r.width, y: r.top + (1 - q.y) / 2 * r.height, target: { ...window.ik6r.page.target } };
    });
    await page.mouse.move(p.x, p.y);
    await page.mouse.move(p.x + 1, p.y + 1);
    await page.mouse.down();
    if (await page.evaluate(() => window.ik6r.view.dragging)) at = p;
    else { await page.mouse.up(); await new Promise((r) => setTimeout(r, 200)); }
  }
  assert.ok(at, 'the gizmo drag engaged');
  const t0 = await page.evaluate(() => performance.now());
  const wall0 = Date.now();
  let k = 0;
  while (Date.now() - wall0 < DRAG_MS) {
    const a = (k++ / 40) * 2 * Math.PI;
    await page.mouse.move(at.x + 40 * Math.cos(a) - 40, at.y + 40 * Math.sin(a));
  }
  const drag = await page.evaluate((start) => {
    const s = window.ik6r.stats;
    const now = performance.now();
    const frames = s.renders.filter((t) => t >= start && t <= now);
    const gaps = frames.slice(1).map((t, i) => t - frames[i]);
    return { fps: frames.length / ((now - start) / 1000), worstGapMs: gaps.length ? Math.max(...gaps) : NaN, target: { ...window.ik6r.page.target } };
  }, t0);
  await page.mouse.up();
  assert.ok(Math.hypot(drag.target.x - at.target.x, drag.target.y - at.target.y, drag.target.z - at.target.z) > 1e-3, 'the drag moved the target');

  // Slider -> ghosts latency.
  await page.evaluate(() => { window.ik6r.stats.latencies.length = 0; });
  const solveUs = [];
  const x0 = drag.target.x;
  for (let i = 0; i < SLIDER_MOVES; ++i) {
    const n = await page.evaluate(() => window.ik6r.stats.latencies.length);
    await setSlider(page, 'x', x0 + 0.02 * Math.sin(i / 5));
    await page.waitForFunction((m) => window.ik6r.stats.latencies.length > m, n, { timeout: STEP_MS, polling: 5 });
    solveUs.push(await page.evaluate(() => window.ik6r.page.ik.solve_us));
  }
  const lat = await page.evaluate(() => window.ik6r.stats.latencies.slice());
  assert.ok(lat.length >= SLIDER_MOVES);

  // Cost of one frame of the view (WebGL draw + labels, finished), apart from the event
  // traffic: what the fps would be if rendering were the only work.
  const frameMs = await page.evaluate(() => {
    const v = window.ik6r.view;
    const gl = v.renderer.getContext();
    const t0 = performance.now();
    for (let i = 0; i < 30; ++i) { v.render(); gl.finish(); }
    return (performance.now() - t0) / 30;
  });

  const figures = {
    machine: { cpus: os.cpus().length, loadavg_1min: Number(os.loadavg()[0].toFixed(2)) },
    render_ms_per_frame: Number(frameMs.toFixed(2)),
    first_render_ms: firstRenders.map((v) => Number(v.toFixed(0))),
    next_frame_after_arm_ms: nextFrames.map((v) => Number(v.toFixed(0))),
    drag_fps: Number(drag.fps.toFixed(1)),
    drag_worst_frame_gap_ms: Number(drag.worstGapMs.toFixed(1)),
    slider_to_ghosts_ms: { p50: Number(percentile(lat, 50).toFixed(1)), p95: Number(percentile(lat, 95).toFixed(1)), max: Number(Math.max(...lat).toFixed(1)), n: lat.length },
    server_solve_us_median: Number.isFinite(solveUs[0]) ? Number(percentile(solveUs, 50).toFixed(1)) : null,
  };
  console.log(`FIGURES ${JSON.stringify(figures)}`);
  console.log(`first render (navigation -> arm drawn): ${figures.first_render_ms.join(', ')} ms (target <= 1000)`);
  console.log(`next frame after the arm's (that frame composited): ${figures.next_frame_after_arm_ms.join(', ')} ms`);
  console.log(`gizmo drag: ${figures.drag_fps} fps, worst frame gap ${figures.drag_worst_frame_gap_ms} ms (target >= 30 fps)`);
  console.log(`one frame of the view (WebGL + labels, gl.finish): ${figures.render_ms_per_frame} ms`);
  console.log(`slider -> new ghosts on screen: p50 ${figures.slider_to_ghosts_ms.p50} ms, p95 ${figures.slider_to_ghosts_ms.p95} ms`);
});
