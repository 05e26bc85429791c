// The sizes the page is checked at (phone portrait, laptop, desktop), and opening the page at
// one of them (resized after the load: the page must follow a resize, a rotated phone does).
import path from 'node:path';
import { openPage, pageReady, until, screenshotDir, STEP_MS } from './harness.mjs';

export const VIEWPORTS = [
  { name: 'phone', width: 390, height: 844 },
  { name: 'laptop', width: 1280, height: 800 },
  { name: 'desktop', width: 1920, height: 1080 },
];

export async function openAt(context, url, vp) {
  const opened = await openPage(context, url);
  await opened.page.setViewportSize({ width: vp.width, height: vp.height });
  await pageReady(opened.page);
  // The resize observer has run at this size (the canvas is the view's), and two frames since.
  await opened.page.waitForFunction(([w, h]) => {
    const v = document.getElementById('view').getBoundingClientRect(), c = document.querySelector('#view canvas');
    return innerWidth === w && innerHeight === h && c && Math.abs(c.clientWidth - v.width) < 1.5 && Math.abs(c.clientHeight - v.height) < 1.5;
  }, [vp.width, vp.height], { timeout: STEP_MS, polling: 50 });
  await opened.page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  return opened;
}

// Takes control and arms through the page's buttons (retrying an arm the server lost to a
// busy machine's link hold), and waits until the page shows it armed.
export async function takeControlAndArm(page) {
  await until('control and an armed supervisor', () => page.evaluate(() => {
    const p = window.ik6r.page;
    const el = (id) => document.getElementById(id);
    if (!p.you) { if (!el('take-control').disabled) el('take-control').click(); return false; }
    if (!p.state.armed) {
      if (!el('arm').disabled && !(p._armClickAt > performance.now() - 1500)) { p._armClickAt = performance.now(); el('arm').click(); }
      return false;
    }
    return true;
  }), STEP_MS * 2, 100);
}

// Rectangle helpers run in the page.
export const inViewport = (r, vw, vh) => r.width > 0 && r.height > 0 && r.left >= -0.5 && r.top >= -0.5 && r.right <= vw + 0.5 && r.bottom <= vh + 0.5;

// Two pages at one viewport, named in their name fields (the server shows names, not session ids).
export async function setName(page, name) {
  await page.fill('#client-name', name);
  await page.locator('#client-name').press('Enter');
  await page.locator('#client-name').blur();
}

export async function namedPair(context, url, vp, [first, second]) {
  const A = await openAt(context, url, vp);
  await setName(A.page, first);
  const B = await openAt(context, url, vp);
  await setName(B.page, second);
  return [A, B];
}

export const shot = (page, name) => page.screenshot({ path: path.join(screenshotDir(), `${name}.png`) });
