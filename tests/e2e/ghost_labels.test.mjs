// Readable slot labels (at 390x844, 1280x800 and 1920x1080): at the home pose, where most
// wrists share a few pixels, no two labels overlap, all stay inside the 3D view and off its
// status overlay, none is struck through, a label placed away from its wrist has a leader line
// to it, none covers the chosen arm's links, and the chosen slot has a label of its own.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, screenshotDir, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, openAt } from './lib/viewports.mjs';

const overlap = (a, b) => a.left < b.right && b.left < a.right && a.top < b.bottom && b.top < a.bottom;

run('ghost labels do not overlap and the chosen slot is labelled', async () => {
  const server = await startServer();
  const { context } = await launchBrowser();
  for (const vp of VIEWPORTS) {
    const { page, errors } = await openAt(context, `${server.url}/`, vp);
    await page.waitForFunction(() => window.ik6r.page.drawnSeq === window.ik6r.page.ikSeq && window.ik6r.page.chosen >= 0, null, { timeout: STEP_MS });
    const s = await page.evaluate(() => {
      const v = window.ik6r.view;
      v.render();
      const box = (el) => { const r = el.getBoundingClientRect(); return { left: r.left, top: r.top, right: r.right, bottom: r.bottom, width: r.width, height: r.height }; };
      const labels = [...document.querySelectorAll('#view .ghost-label')].filter((el) => !el.hidden && el.getBoundingClientRect().width > 0);
      // Points every 5 px along the chosen arm's links, on screen.
      const c0 = document.getElementById('view').getBoundingClientRect();
      const scr = (v.solid.points || []).map((p) => { const q = v.camera.position.clone().set(p[0], p[1], p[2]).project(v.camera); return [c0.left + (q.x + 1) / 2 * c0.width, c0.top + (1 - q.y) / 2 * c0.height]; });
      const armPts = [];
      for (let i = 0; i + 1 < scr.length; ++i) {
        const [a, b] = [scr[i], scr[i + 1]];
        const n = Math.max(1, Math.ceil(Math.hypot(b[0] - a[0], b[1] - a[1]) / 5));
        for (let k = 0; k <= n; ++k) armPts.push([a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n]);
      }
      return {
        armPts,
        chosen: window.ik6r.page.chosen,
        view: box(document.getElementById('view')),
        status: document.getElementById('view-status') ? box(document.getElementById('view-status')) : { left: 0, top: 0, right: 0, bottom: 0 },
        labels: labels.map((el) => {
          const entry = (v.labelEntries || []).find((e) => e.el === el);
          const line = entry ? entry.line : { style: { display: 'none' }, getAttribute: () => null };
          const c = document.getElementById('view').getBoundingClientRect();
          const r0 = el.getBoundingClientRect();
          const a = entry ? { x: c.left + entry.placed.ax, y: c.top + entry.placed.ay } : { x: r0.left, y: r0.top };
          const r = el.getBoundingClientRect();
          const dx = Math.max(r.left - a.x, 0, a.x - r.right), dy = Math.max(r.top - a.y, 0, a.y - r.bottom);
          return { text: el.textContent, chosen: el.classList.contains('chosen-label'), box: box(el), strike: getComputedStyle(el).textDecorationLine,
            fontPx: parseFloat(getComputedStyle(el).fontSize), away: Math.hypot(dx, dy), leader: line.style.display !== 'none' && line.getAttribute('x1') !== null };
        }),
      };
    });
    assert.ok(s.labels.length >= 4, `${vp.name}: labels shown (${s.labels.length})`);
    const chosen = s.labels.filter((l) => l.chosen);
    assert.equal(chosen.length, 1, `${vp.name}: one chosen label`);
    // (a phone-sized view has the short labels: "0 chosen", the full one in the title)
    assert.ok(chosen[0].text.startsWith(`${s.chosen} `) && /chosen$/.test(chosen[0].text), `${vp.name}: ${chosen[0].text}`);
    for (const [i, a] of s.labels.entries()) {
      assert.equal(a.strike, 'none', `${vp.name}: '${a.text}' struck through`);
      assert.ok(a.fontPx >= 12, `${vp.name}: '${a.text}' ${a.fontPx} px`);
      assert.ok(a.box.left >= s.view.left - 0.5 && a.box.right <= s.view.right + 0.5 && a.box.top >= s.view.top - 0.5 && a.box.bottom <= s.view.bottom + 0.5,
        `${vp.name}: '${a.text}' outside the view`);
      assert.ok(!overlap(a.box, s.status), `${vp.name}: '${a.text}' under the status overlay`);
      if (a.away > 4) assert.ok(a.leader, `${vp.name}: '${a.text}' is ${a.away.toFixed(0)} px from its wrist without a leader line`);
      for (const b of s.labels.slice(i + 1)) assert.ok(!overlap(a.box, b.box), `${vp.name}: '${a.text}' overlaps '${b.text}'`);
      const onArm = s.armPts.filter(([x, y]) => x > a.box.left + 1 && x < a.box.right - 1 && y > a.box.top + 1 && y < a.box.bottom - 1);
      assert.deepEqual(onArm, [], `${vp.name}: '${a.text}' covers the chosen arm's centre line`);
    }
    await page.screenshot({ path: path.join(screenshotDir(), `ghost_labels_${vp.name}.png`) });
    assert.deepEqual(errors, [], vp.name);
    await page.close();
  }
});
