// Bench (not a test; nothing is asserted): what each part of the 3D view costs to draw. With
// the gizmo held (as in a drag), the view is redrawn every animation frame for 2 s with all of
// it shown, then with one part hidden at a time, at full and at half resolution; each row
// prints the frames drawn per second, the CPU time a frame took in chromium's GPU process (the
// software rasterizer) and in the page's renderer, and the WebGL draw calls and triangles of
// one frame.
//   node bench/web/bench_draw.mjs          (IK6R_BENCH_VP=1280x800, IK6R_BENCH_MS=2000;
//   IK6R_BENCH_URLS=http://a,http://b measures servers already up, in turn, e.g. one serving an
//   older web/, to compare two versions of the page in one run on the same machine)
import os from 'node:os';
import { run, startServer, launchBrowser, armAndGoLive, grabGizmo } from '../../tests/e2e/lib/harness.mjs';
import { openAt } from '../../tests/e2e/lib/viewports.mjs';
import { processCpuMs } from './proc_cpu.mjs';

const [W, H] = (process.env.IK6R_BENCH_VP || '1280x800').split('x').map(Number);
const MS = Number(process.env.IK6R_BENCH_MS || 2000);


run('bench draw cost', async () => {
  const urls = process.env.IK6R_BENCH_URLS ? process.env.IK6R_BENCH_URLS.split(',') : [(await startServer()).url];
  const { context } = await launchBrowser();
  const rows = [];
  for (const url of urls) {
    const { page } = await openAt(context, `${url}/`, { name: 'bench', width: W, height: H });
    await armAndGoLive(page);
    await new Promise((r) => setTimeout(r, 500));
    const at = await grabGizmo(page);
    await page.mouse.move(at.x + 5, at.y + 5);
    // The drag's own step-down of the resolution is held off: each row sets it.
    const parts = ['everything', 'without the gizmo', 'without the 8 ghosts', 'without the measured outline',
      'without the chosen arm', 'without the workspace shell', 'the arm figures only'];
    const res = [];
    for (const scale of [1, 0.5]) {
      for (const name of parts) {
        const c0 = processCpuMs();
        const r = await page.evaluate(async ({ ms, name, scale }) => {
          const v = window.ik6r.view;
          const figures = [v.solid.group, v.measured.group, ...v.ghosts.map((g) => g.group)];
          const hide = {
            'everything': [],
            'without the gizmo': [v.gizmo.getHelper()],
            'without the 8 ghosts': v.ghosts.map((g) => g.group),
            'without the measured outline': [v.measured.group],
            'without the chosen arm': [v.solid.group],
            'without the workspace shell': [v.shell],
            'the arm figures only': v.scene.children.filter((c) => !figures.includes(c)),
          }[name];
          const dragging = v.dragging;
          v.dragging = false;
          v.setDragScale(scale);
          const saved = hide.map((o) => [o, o.visible]);
          for (const [o] of saved) o.visible = false;
          const out = await new Promise((resolve) => {
            let n = 0;
            const t0 = performance.now();
            const loop = () => {
              if (performance.now() - t0 > ms) {
                resolve({ n, fps: n / ((performance.now() - t0) / 1000), calls: v.renderer.info.render.calls, tris: v.renderer.info.render.triangles });
                return;
              }
              v.target.position.x += 0.0001 * Math.sin(n);
              v.render();
              n += 1;
              requestAnimationFrame(loop);
            };
            requestAnimationFrame(loop);
          });
          for (const [o, shown] of saved) o.visible = shown;
          v.dragging = dragging;
          return out;
        }, { ms: MS, name, scale });
        const c1 = processCpuMs();
        const per = (t) => (c1[t] !== undefined ? ((c1[t] - (c0[t] || 0)) / r.n).toFixed(1) : '—');
        res.push({ name, scale, ...r, gpu: per('gpu-process'), renderer: per('renderer') });
      }
    }
    await page.mouse.up();
    await page.close();
    for (const r of res) rows.push([url, `${r.name}, resolution ${r.scale}`, r.fps.toFixed(1), r.gpu, r.renderer, String(r.calls), String(r.tris)]);
  }
  const head = ['page', 'drawn', 'frames/s', 'gpu-process cpu ms/frame', 'renderer cpu ms/frame', 'draw calls', 'triangles'];
  const all = [head, ...rows.map((r) => (urls.length > 1 ? r : ['', ...r.slice(1)]))];
  const widths = head.map((_, i) => Math.max(...all.map((r) => r[i].length)));
  console.log(`${os.cpus().length} cpus, load ${os.loadavg()[0].toFixed(2)}, viewport ${W}x${H}`);
  console.log(all.map((r) => r.map((c, i) => c.padEnd(widths[i])).join('  ')).join('\n'));
});
