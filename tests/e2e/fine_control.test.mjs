// Fine control (at 390x844, 1280x800 and 1920x1080): a 40 px drag on a target slider moves the
// target by millimetres (0.5 mm per pixel), with Shift by a tenth of that, and the slider is
// centred on the new value afterwards; the camera frames the arm (it spans most of the view
// below the view's tools, not a few %), and reset / front / side / top / iso work from the
// keyboard.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, screenshotDir, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, openAt } from './lib/viewports.mjs';

async function drag(page, key, dx, shift) {
  await page.locator(`#slider-${key}`).scrollIntoViewIfNeeded();
  const r = await page.locator(`#slider-${key}`).boundingBox();
  const before = await page.evaluate((k) => window.ik6r.page.target[k], key);
  const x = r.x + r.width / 2, y = r.y + r.height / 2;
  if (shift) await page.keyboard.down('Shift');
  await page.mouse.move(x, y);
  await page.mouse.down();
  for (let k = 1; k <= 4; ++k) await page.mouse.move(x + (dx * k) / 4, y);
  await page.mouse.up();
  if (shift) await page.keyboard.up('Shift');
  const after = await page.evaluate((k) => {
    const el = document.getElementById(`slider-${k}`);
    return { v: window.ik6r.page.target[k], min: Number(el.min), max: Number(el.max), value: Number(el.value) };
  }, key);
  return { moved: after.v - before, ...after };
}

// Fraction of the view the arm (joints) and the target cover (across: of the view's width; up:
// of the band between the view's tools and its legend), and whether all are inside that band.
const framing = (page) => page.evaluate(() => {
  const v = window.ik6r.view;
  v.render();
  const pts = v.solid.jointPositions();
  pts.push(v.target.position.clone());
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const p of pts) {
    const q = p.project(v.camera);
    x0 = Math.min(x0, q.x); x1 = Math.max(x1, q.x); y0 = Math.min(y0, q.y); y1 = Math.max(y1, q.y);
  }
  const dir = v.camera.position.clone().sub(v.orbit.target).normalize();
  // The free band of the view: below its tools and status overlay, above the legend (NDC y).
  const view = document.getElementById('view').getBoundingClientRect();
  const topEl = document.querySelector('#view .view-top').getBoundingClientRect();
  const legend = document.querySelector('#view .legend').getBoundingClientRect();
  const bandTop = 1 - 2 * (topEl.bottom - view.top) / view.height;
  const headline = document.getElementById('view-headline').getBoundingClientRect();
  const framedTop = 1 - 2 * (headline.bottom - view.top) / view.height;
  const bandBottom = legend.height > 0 ? -1 + 2 * (view.bottom - legend.top) / view.height : -1;
  const band = (bandTop - bandBottom) / 2;
  // (inside: below the status headline; its detail lines may cover the top of the arm)
  return { w: (x1 - x0) / 2, h: (y1 - y0) / 2 / band, band,
    inside: x0 >= -1 && x1 <= 1 && y0 >= bandBottom - 0.02 && y1 <= framedTop + 0.02, dir: [dir.x, dir.y, dir.z] };
});

const EXPECT = { front: [1, 0, 0], side: [0, -1, 0], top: [0, 0, 1] };

run('fine slider control and an arm-framed camera with presets', async () => {
  const server = await startServer();
  const { context } = await launchBrowser();
  for (const vp of VIEWPORTS) {
    const { page, errors } = await openAt(context, `${server.url}/`, vp);
    const coarse = await drag(page, 'z', 40, false);
    assert.ok(Math.abs(coarse.moved) > 0.005 && Math.abs(coarse.moved) <= 0.025, `${vp.name}: a 40 px drag moved z by ${(coarse.moved * 1000).toFixed(1)} mm`);
    assert.ok(coarse.moved > 0, 'right is up');
    assert.ok(Math.abs((coarse.min + coarse.max) / 2 - coarse.v) < 1e-9, `${vp.name}: the slider is centred on the value after the drag`);
    const fine = await drag(page, 'z', -40, true);
    assert.ok(fine.moved < 0 && Math.abs(fine.moved) <= Math.abs(coarse.moved) / 5, `${vp.name}: Shift: ${(fine.moved * 1000).toFixed(2)} mm vs ${(coarse.moved * 1000).toFixed(2)} mm`);
    const turn = await drag(page, 'yaw', 40, false);
    assert.ok(Math.abs(turn.moved) > 0 && Math.abs(turn.moved) <= (5 * Math.PI) / 180, `${vp.name}: a 40 px drag turned yaw by ${(turn.moved * 180 / Math.PI).toFixed(2)} deg`);

    let f = await framing(page);
    assert.ok(f.inside, `${vp.name}: the arm and the target are inside the view ${JSON.stringify(f)}`);
    assert.ok(Math.max(f.w, f.h) >= 0.6, `${vp.name}: the arm spans ${(100 * f.w).toFixed(0)} % x ${(100 * f.h).toFixed(0)} % of the free view`);
    await page.screenshot({ path: path.join(screenshotDir(), `fine_control_iso_${vp.name}.png`) });

    for (const preset of ['front', 'side', 'top']) {
      await page.focus(`#cam-${preset}`);
      await page.keyboard.press('Enter');
      f = await framing(page);
      const e = EXPECT[preset];
      assert.ok(f.dir[0] * e[0] + f.dir[1] * e[1] + f.dir[2] * e[2] > 0.999, `${vp.name} ${preset}: camera direction ${f.dir}`);
      assert.ok(f.inside, `${vp.name} ${preset}: the arm is inside the view`);
      assert.equal(await page.evaluate((p) => document.getElementById(`cam-${p}`).classList.contains('on'), preset), true);
      if (preset === 'side') await page.screenshot({ path: path.join(screenshotDir(), `fine_control_side_${vp.name}.png`) });
    }
    // Orbit away (drag on an empty corner of the view), then reset.
    const vr = await page.locator('#view').boundingBox();
    const before = await framing(page);
    await page.mouse.move(vr.x + vr.width - 30, vr.y + vr.height - 60);
    await page.mouse.down();
    await page.mouse.move(vr.x + vr.width - 130, vr.y + vr.height - 90, { steps: 5 });
    await page.mouse.up();
    const moved = await framing(page);
    assert.ok(Math.hypot(...moved.dir.map((d, i) => d - before.dir[i])) > 0.05, `${vp.name}: the orbit drag turned the camera`);
    await page.focus('#cam-reset');
    await page.keyboard.press('Enter');
    f = await framing(page);
    const iso = [1, -1.1, 0.75], n = Math.hypot(...iso);
    assert.ok(f.dir.reduce((a, d, i) => a + d * iso[i] / n, 0) > 0.999, `${vp.name}: reset is the iso view (${f.dir})`);
    assert.ok(f.inside && Math.max(f.w, f.h) >= 0.6, `${vp.name}: reset frames the arm ${JSON.stringify(f)}`);
    assert.deepEqual(errors, [], vp.name);
    await page.close();
  }
});
