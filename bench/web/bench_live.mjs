// Bench (not a test; nothing is asserted about speed): live control under the page's real
// load. Prints a table: frames drawn per second while dragging the gizmo live (and the
// animation-frame rate the browser gave), input -> ghost on screen (p50/p95), the target
// stream's send intervals (p50/p95/max, and the longest gap against the server's 150 ms stale
// hold), renders while the gizmo is held still, the CPU each process spent per frame drawn
// during the drag (chromium's renderer, GPU and browser processes, this bench's own node process
// that drives the pointer, the server and mock board), and the floor of this machine: an empty
// three.js scene and one that changes every frame, drawn in the same browser at the view's size.
//   node bench/web/bench_live.mjs   (IK6R_BENCH_DRAG_MS=4000, IK6R_BENCH_VP=1280x800,
//   IK6R_BENCH_MOVE_HZ=60 (0: each move waits until the page took the one before),
//   IK6R_BENCH_DRIVER=cdp or playwright (how the moves are sent, below),
//   IK6R_BENCH_PROFILE=1 prints the main thread's self time by function; IK6R_E2E_URL=... runs
//   against a server already up, e.g. one serving an older web/ to compare)
import os from 'node:os';
import { run, startServer, launchBrowser, armAndGoLive, grabGizmo, STEP_MS } from '../../tests/e2e/lib/harness.mjs';
import { openAt } from '../../tests/e2e/lib/viewports.mjs';
import { percentile } from '../../web/js/history.js';
import { processCpuMs, cpuPerFrame } from './proc_cpu.mjs';

const DRAG_MS = Number(process.env.IK6R_BENCH_DRAG_MS || 4000);
const MOVE_HZ = Number(process.env.IK6R_BENCH_MOVE_HZ ?? 60);
const [W, H] = (process.env.IK6R_BENCH_VP || '1280x800').split('x').map(Number);
const f1 = (v) => (Number.isFinite(v) ? v.toFixed(1) : '—');

run('bench live control', async () => {
  const server = await startServer();
  const { context } = await launchBrowser();
  // Every animation frame the browser gives, and every message the page sends (op, time).
  await context.addInitScript(() => {
    window.__raf = [];
    const raf = window.requestAnimationFrame.bind(window);
    const tick = (t) => { window.__raf.push(performance.now()); if (window.__raf.length > 5000) window.__raf.shift(); raf(tick); };
    raf(tick);
    window.__sent = [];
    const send = WebSocket.prototype.send;
    WebSocket.prototype.send = function (data) {
      try { const m = JSON.parse(data); if (m.op === 'target' || m.op === 'jog') window.__sent.push([performance.now(), m.op, Boolean(m.live)]); } catch { /* not ours */ }
      return send.call(this, data);
    };
  });
  const { page } = await openAt(context, `${server.url}/`, { name: 'bench', width: W, height: H });
  await armAndGoLive(page);
  // IK6R_BENCH_HIDE=selector: hide part of the page for the whole run (what does it cost?).
  if (process.env.IK6R_BENCH_HIDE) await page.addStyleTag({ content: `${process.env.IK6R_BENCH_HIDE} { display: none !important; }` });
  await new Promise((r) => setTimeout(r, 500));

  const at = await grabGizmo(page);
  // Held still: how many frames are drawn when nothing moves.
  const still = await page.evaluate(() => new Promise((resolve) => {
    const n0 = window.ik6r.stats.renders.length, r0 = window.__raf.length, s0 = window.__sent.length;
    setTimeout(() => resolve({ renders: window.ik6r.stats.renders.length - n0, frames: window.__raf.length - r0, sends: window.__sent.length - s0 }), 1000);
  }));
  await page.evaluate(() => { window.ik6r.stats.latencies.length = 0; window.__sent.length = 0; });
  await page.evaluate(() => {
    const r = window.ik6r.view.renderer, set = r.setSize.bind(r);
    window.__resizes = 0;
    r.setSize = (...a) => { window.__resizes += 1; return set(...a); };
  });
  // The input driver. By default each move is one CDP Input.dispatchMouseEvent on a session of
  // its own (the left button held, as the drag's mouse.down left it). IK6R_BENCH_DRIVER=
  // playwright sends page.mouse.move instead, whose bookkeeping cost this node process about
  // 2.7 ms of CPU a move and chromium's renderer and browser processes more, on the same two
  // cores as the page: about a fifth of the machine at 60 moves/s, a cost of the bench and not
  // of a user's mouse (bench/README.md, the page under live control).
  const driver = process.env.IK6R_BENCH_DRIVER === 'playwright' ? null : await context.newCDPSession(page);
  const move = driver
    ? (x, y) => driver.send('Input.dispatchMouseEvent', { type: 'mouseMoved', x, y, button: 'left', buttons: 1 })
    : (x, y) => page.mouse.move(x, y);
  const cdp = process.env.IK6R_BENCH_PROFILE ? await context.newCDPSession(page) : null;
  if (cdp) { await cdp.send('Profiler.enable'); await cdp.send('Profiler.start'); }
  const t0 = await page.evaluate(() => performance.now());
  const cpu0 = processCpuMs();
  const wall0 = Date.now();
  let k = 0;
  const path = () => { const a = (k++ / 40) * 2 * Math.PI; return [at.x + 40 * Math.cos(a) - 40, at.y + 40 * Math.sin(a)]; };
  if (MOVE_HZ > 0) {
    // IK6R_BENCH_MOVE_HZ: a device's pointer, which moves at its own rate however fast the page
    // takes the events (a mouse 60-125 Hz, a SpaceMouse's pointer-emulation about 60): each move
    // is sent on a timer, not after the page handled the one before; the browser queues and
    // coalesces them to its frames as it does a real device's.
    const pending = [];
    await new Promise((resolve) => {
      const timer = setInterval(() => {
        if (Date.now() - wall0 >= DRAG_MS) { clearInterval(timer); resolve(); return; }
        pending.push(move(...path()));
      }, 1000 / MOVE_HZ);
    });
    await Promise.all(pending);
  } else {
    // 0: each CDP move waits until the page handled the one before (the fastest the page takes them).
    while (Date.now() - wall0 < DRAG_MS) await move(...path());
  }
  const moves = k;
  const cpu1 = processCpuMs();
  const d = await page.evaluate((start) => {
    const now = performance.now();
    const s = window.ik6r.stats;
    const renders = s.renders.filter((t) => t >= start);
    const raf = window.__raf.filter((t) => t >= start);
    const sends = window.__sent.filter((e) => e[0] >= start && e[2]).map((e) => e[0]);
    const gaps = sends.slice(1).map((t, i) => t - sends[i]);
    return { scale: window.ik6r.view.dragScale, resizes: window.__resizes, secs: (now - start) / 1000, renders: renders.length, raf: raf.length, lat: s.latencies.slice(), gaps, sends: sends.length, live: window.ik6r.page.live };
  }, t0);
  if (cdp) {
    // Self time by function over the drag (IK6R_BENCH_PROFILE=1): where the main thread goes.
    const { profile } = await cdp.send('Profiler.stop');
    const self = new Map();
    const byId = new Map(profile.nodes.map((n) => [n.id, n]));
    const dt = profile.timeDeltas;
    profile.samples.forEach((id, i) => {
      const n = byId.get(id);
      const key = `${n.callFrame.functionName || '(anon)'} ${n.callFrame.url.split('/').slice(-1)[0]}:${n.callFrame.lineNumber}`;
      self.set(key, (self.get(key) || 0) + (dt[i] || 0) / 1000);
    });
    const top = [...self].sort((a, b) => b[1] - a[1]).slice(0, 25);
    console.log(top.map(([k, v]) => `${v.toFixed(0).padStart(6)} ms  ${k}`).join('\n'));
  }
  await page.mouse.up();
  // The same live stream without the browser's input path: the target moved from a 60 Hz
  // timer in the page (as a slider's input event does), to see what the input dispatch costs.
  const prog = await page.evaluate((ms) => new Promise((resolve) => {
    const s = window.ik6r.stats, p = window.ik6r.page;
    s.latencies.length = 0;
    const t0 = performance.now(), n0 = s.renders.length, x0 = p.target.x;
    const slider = document.getElementById('slider-x');
    let k = 0;
    const timer = setInterval(() => {
      slider.value = String(x0 + 0.03 * Math.sin(k++ / 10));
      slider.dispatchEvent(new Event('input', { bubbles: true }));
      if (performance.now() - t0 > ms) {
        clearInterval(timer);
        const secs = (performance.now() - t0) / 1000;
        resolve({ fps: s.renders.filter((t) => t >= t0).length / secs, lat: s.latencies.slice() });
      }
    }, 1000 / 60);
  }), DRAG_MS);
  // The page's own scene drawn every animation frame with nothing else going on (no IK, no
  // panels): the view's floor on this machine.
  const sceneOnly = await page.evaluate((ms) => new Promise((resolve) => {
    const v = window.ik6r.view;
    let n = 0;
    const t0 = performance.now();
    const loop = () => {
      if (performance.now() - t0 > ms) { resolve(n / ((performance.now() - t0) / 1000)); return; }
      v.target.position.x += 0.0001 * Math.sin(n);
      v.render();
      n += 1;
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }), 3000);
  const server_state = await fetch(`${server.url}/api/v1/state`).then((r) => r.json());

  // The floor: three.js alone in this browser, a canvas the view's size.
  const view = await page.evaluate(() => { const r = document.querySelector('#view canvas').getBoundingClientRect(); return { w: Math.round(r.width), h: Math.round(r.height) }; });
  const floorPage = await context.newPage();
  await floorPage.setViewportSize({ width: W, height: H });
  await floorPage.goto(`${server.url}/css/style.css`);
  const floor = await floorPage.evaluate(async ({ w, h, ms }) => {
    const THREE = await import('/node_modules/three/build/three.module.js');
    document.body.innerHTML = '';
    const renderer = new THREE.WebGLRenderer({ antialias: true });
    renderer.setPixelRatio(window.devicePixelRatio);
    renderer.setSize(w, h);
    document.body.append(renderer.domElement);
    const scene = new THREE.Scene();
    const camera = new THREE.PerspectiveCamera(50, w / h, 0.1, 100);
    camera.position.set(0, 0, 3);
    const measure = (spin) => new Promise((resolve) => {
      let n = 0;
      const t0 = performance.now();
      const cube = spin ? new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), new THREE.MeshNormalMaterial()) : null;
      if (cube) scene.add(cube);
      const loop = () => {
        if (performance.now() - t0 > ms) { if (cube) scene.remove(cube); resolve(n / ((performance.now() - t0) / 1000)); return; }
        if (cube) cube.rotation.y += 0.05;
        renderer.render(scene, camera);
        n += 1;
        requestAnimationFrame(loop);
      };
      requestAnimationFrame(loop);
    });
    return { empty: await measure(false), cube: await measure(true) };
  }, { ...view, ms: 3000 });
  await floorPage.close();

  const cpu = cpuPerFrame(cpu0, cpu1, d.renders);
  const rows = [
    ['machine', `${os.cpus().length} cpus, load ${os.loadavg()[0].toFixed(2)}, view ${view.w}x${view.h}, pointer moves ${MOVE_HZ > 0 ? `${MOVE_HZ} Hz` : 'flood'} by ${driver ? 'CDP' : 'playwright'}`],
    ['pointer moves sent /s', f1(moves / d.secs)],
    ['live drag: frames drawn /s', f1(d.renders / d.secs)],
    ['live drag: animation frames /s (browser)', f1(d.raf / d.secs)],
    [`live drag: CPU ms per frame drawn: ${cpu.labels}`, `${cpu.values}; total ${f1(cpu.total)}`],
    ['input -> ghost on screen p50 / p95 ms', `${f1(percentile(d.lat, 50))} / ${f1(percentile(d.lat, 95))} (n ${d.lat.length})`],
    ['live sends /s', f1(d.sends / d.secs)],
    ['view canvas resized during the drag; resolution at its end', `${d.resizes}; ${d.scale}`],
    ['send interval p50 / p95 / max ms', `${f1(percentile(d.gaps, 50))} / ${f1(percentile(d.gaps, 95))} / ${f1(d.gaps.length ? Math.max(...d.gaps) : NaN)}`],
    ['gizmo held still 1 s: frames drawn / animation frames', `${still.renders} / ${still.frames}`],
    ['gizmo held still 1 s: live sends', String(still.sends)],
    ['still live after the drag; server stale holds', `${d.live}; ${server_state.counters.stale_holds}`],
    ['target moved by a 60 Hz timer (no input events): frames drawn /s', f1(prog.fps)],
    ['  its input -> ghost p50 / p95 ms', `${f1(percentile(prog.lat, 50))} / ${f1(percentile(prog.lat, 95))} (n ${prog.lat.length})`],
    ['the page\'s scene alone, drawn every frame: fps', f1(sceneOnly)],
    ['floor: empty three.js scene fps', f1(floor.empty)],
    ['floor: a cube turning every frame fps', f1(floor.cube)],
  ];
  const wk = Math.max(...rows.map((r) => r[0].length));
  console.log(rows.map(([a, b]) => `${a.padEnd(wk)}  ${b}`).join('\n'));
});
