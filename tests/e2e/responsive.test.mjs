// Responsive layout (390x844, 1280x800 and 1920x1080, and the edges: 320x568, phones in
// landscape 844x390 and 568x320, a tablet 768x1024, a wall 2560x1440): the E-STOP is inside the viewport,
// nothing scrolls sideways, the 3D view is the largest thing on screen, on touch-sized screens
// every control is at least 44 px, and each panel folds (its title is a button) and the
// panels can be hidden for the view.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, screenshotDir, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, openAt, inViewport } from './lib/viewports.mjs';

const EXTRA = [
  { name: 'small-phone', width: 320, height: 568, touch: true },
  { name: 'phone-landscape', width: 844, height: 390, touch: true },
  { name: 'small-phone-landscape', width: 568, height: 320, touch: true },
  { name: 'tablet', width: 768, height: 1024 },
  { name: 'wall', width: 2560, height: 1440 },
];

const measure = (page) => page.evaluate(() => {
  const box = (el) => { const r = el.getBoundingClientRect(); return { left: r.left, top: r.top, right: r.right, bottom: r.bottom, width: r.width, height: r.height }; };
  const shown = (el) => el.getClientRects().length > 0 && getComputedStyle(el).visibility !== 'hidden';
  const small = [];
  for (const el of document.querySelectorAll('button, select, input')) {
    if (!shown(el)) continue;
    const r = el.getBoundingClientRect();
    const target = el.type === 'checkbox' ? (el.closest('label') || el).getBoundingClientRect() : r;
    const minW = el.tagName === 'BUTTON' || el.type === 'checkbox' ? 44 : 0;
    if (target.height < 43.5 || target.width < minW - 0.5) small.push(`${el.id || el.className || el.tagName}${el.type === 'checkbox' ? ' (label)' : ''} ${target.width.toFixed(0)}x${target.height.toFixed(0)}`);
  }
  const panel = document.getElementById('panel');
  const pr = panel.getBoundingClientRect();
  const visiblePanel = Math.max(0, Math.min(pr.bottom, innerHeight) - Math.max(pr.top, 0)) * Math.max(0, Math.min(pr.right, innerWidth) - Math.max(pr.left, 0));
  return {
    vw: innerWidth, vh: innerHeight,
    scrollW: document.documentElement.scrollWidth, bodyScrollW: document.body.scrollWidth,
    panelScroll: { sw: panel.scrollWidth, cw: panel.clientWidth },
    panelBox: (() => { const r = pr; const w = Math.max(0, Math.min(r.right, innerWidth) - Math.max(r.left, 0)), h = Math.max(0, Math.min(r.bottom, innerHeight) - Math.max(r.top, 0)); return { width: w, height: h }; })(),
    estop: box(document.getElementById('estop')), view: box(document.getElementById('view')), visiblePanel, small,
    canvas: box(document.querySelector('#view canvas')),
  };
});

run('responsive layout: E-STOP on screen, no sideways scroll, the view first, 44 px targets, folding panels', async () => {
  const server = await startServer();
  const { context } = await launchBrowser();
  for (const vp of [...VIEWPORTS.map((v) => ({ ...v, touch: v.width <= 760 })), ...EXTRA]) {
    const { page, errors } = await openAt(context, `${server.url}/`, vp);
    const m = await measure(page);
    const at = `${vp.name} ${vp.width}x${vp.height}`;
    assert.ok(m.scrollW <= m.vw && m.bodyScrollW <= m.vw, `${at}: scrollWidth ${m.scrollW}/${m.bodyScrollW} > ${m.vw}`);
    assert.ok(m.panelScroll.sw <= m.panelScroll.cw + 1, `${at}: the panel scrolls sideways (${m.panelScroll.sw} > ${m.panelScroll.cw})`);
    assert.ok(inViewport(m.estop, m.vw, m.vh), `${at}: E-STOP at ${JSON.stringify(m.estop)}`);
    assert.ok(m.estop.width >= 44 && m.estop.height >= 44, `${at}: E-STOP ${m.estop.width}x${m.estop.height}`);
    assert.ok(inViewport(m.view, m.vw, m.vh), `${at}: the 3D view is on screen`);
    const viewArea = m.view.width * m.view.height;
    assert.ok(viewArea >= 0.35 * m.vw * m.vh, `${at}: the view is ${(100 * viewArea / (m.vw * m.vh)).toFixed(0)} % of the screen`);
    assert.ok(viewArea >= m.visiblePanel, `${at}: the view is smaller than the panels on screen`);
    assert.ok(Math.abs(m.canvas.width - m.view.width) < 1.5 && Math.abs(m.canvas.height - m.view.height) < 1.5, `${at}: the canvas fills the view`);
    if (vp.touch) assert.deepEqual(m.small, [], `${at}: controls under 44 px`);
    // The panels are usable: a good part of them on screen, and the first control reachable.
    assert.ok(m.panelBox.height >= 150 && m.panelBox.width >= 200, `${at}: the panels on screen are ${m.panelBox.width.toFixed(0)}x${m.panelBox.height.toFixed(0)}`);
    await page.locator('#take-control').scrollIntoViewIfNeeded();
    const take = await page.locator('#take-control').boundingBox();
    assert.ok(inViewport({ left: take.x, top: take.y, right: take.x + take.width, bottom: take.y + take.height, width: take.width, height: take.height }, m.vw, m.vh), `${at}: Take control reachable`);
    await page.screenshot({ path: path.join(screenshotDir(), `responsive_${vp.name}.png`) });

    // A panel folds and unfolds from its title button (keyboard: Enter).
    await page.focus('#warnings-card-toggle');
    await page.keyboard.press('Enter');
    let fold = await page.evaluate(() => ({ exp: document.getElementById('warnings-card-toggle').getAttribute('aria-expanded'),
      shown: document.getElementById('warnings').getClientRects().length > 0 }));
    assert.deepEqual(fold, { exp: 'false', shown: false }, `${at}: folded`);
    await page.keyboard.press('Enter');
    fold = await page.evaluate(() => ({ exp: document.getElementById('warnings-card-toggle').getAttribute('aria-expanded'),
      shown: document.getElementById('workspace-line').getClientRects().length > 0 }));
    assert.deepEqual(fold, { exp: 'true', shown: true }, `${at}: unfolded`);

    // The panels hide: the view takes the whole width, the E-STOP stays.
    await page.click('#panel-toggle');
    await page.waitForFunction(() => Math.abs(document.getElementById('view').getBoundingClientRect().width - innerWidth) < 1, null, { timeout: STEP_MS });
    const hidden = await measure(page);
    assert.ok(inViewport(hidden.estop, hidden.vw, hidden.vh), `${at}: E-STOP with the panels hidden`);
    assert.equal(await page.getAttribute('#panel-toggle', 'aria-expanded'), 'false');
    if (vp.name === 'phone') await page.screenshot({ path: path.join(screenshotDir(), `responsive_${vp.name}_panels_hidden.png`) });
    await page.click('#panel-toggle');
    assert.deepEqual(errors, [], at);
    await page.close();
  }
});
