// Accessibility (at 390x844, 1280x800 and 1920x1080): every control has a name (a label, an
// aria-label or its text; the number fields say which axis and unit), no text on screen is
// under 12 px, and live regions announce the mode (polite), the e-stop (an alert) and the
// warnings when they change (polite).
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, screenshotDir, getJson, until, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, openAt } from './lib/viewports.mjs';

const audit = (page) => page.evaluate(() => {
  const rendered = (el) => el.getClientRects().length > 0;
  const nameOf = (el) => {
    const aria = el.getAttribute('aria-label');
    if (aria && aria.trim()) return aria.trim();
    const by = el.getAttribute('aria-labelledby');
    if (by) return by.split(/\s+/).map((id) => document.getElementById(id)?.textContent || '').join(' ').trim();
    if (el.labels && el.labels.length) {
      // The label's own text, without the text of the control inside it (a select's options).
      const t = [...el.labels].map((l) => [...l.childNodes].filter((n) => n !== el && !(n.contains && n.contains(el))).map((n) => n.textContent).join('')).join(' ').trim();
      if (t) return t;
    }
    if (el.tagName === 'BUTTON') return el.textContent.trim();
    return '';
  };
  const unnamed = [...document.querySelectorAll('button, input, select, textarea')].filter((el) => el.type !== 'hidden' && !nameOf(el))
    .map((el) => el.id || el.outerHTML.slice(0, 80));
  const small = [];
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  for (let n = walker.nextNode(); n; n = walker.nextNode()) {
    const el = n.parentElement;
    if (!n.textContent.trim() || !el || !rendered(el) || el.closest('.sr-only')) continue;
    const px = parseFloat(getComputedStyle(el).fontSize);
    if (px < 12) small.push(`${el.tagName.toLowerCase()}#${el.id}.${el.className} '${n.textContent.trim().slice(0, 30)}' ${px}px`);
  }
  const attr = (id, a) => document.getElementById(id)?.getAttribute(a) ?? null;
  return {
    unnamed, small,
    numName: nameOf(document.getElementById('num-x')), jogName: nameOf(document.getElementById('jog-0-plus')),
    mode: [attr('view-headline', 'aria-live'), attr('view-headline', 'role')],
    alert: [attr('announce', 'role'), attr('announce', 'aria-live')],
    warn: [attr('warnings-live', 'aria-live'), attr('warnings-live', 'role')],
  };
});

run('accessibility: names, 12 px text, live regions for mode, e-stop and warnings', async () => {
  const server = await startServer();
  const robot = await getJson(`${server.url}/api/v1/robot`);
  const { context } = await launchBrowser();
  for (const vp of VIEWPORTS) {
    const { page, errors } = await openAt(context, `${server.url}/`, vp);
    // Everything unfolded, so that all the text is measured.
    await page.evaluate(() => { for (const b of document.querySelectorAll('.card-toggle[aria-expanded="false"]')) b.click(); });
    const a = await audit(page);
    assert.deepEqual(a.unnamed, [], `${vp.name}: controls without a name`);
    assert.deepEqual(a.small, [], `${vp.name}: text under 12 px`);
    assert.equal(a.numName, 'target x in mm');
    assert.match(a.jogName, /jog joint1/);
    assert.deepEqual(a.mode, ['polite', 'status']);
    assert.deepEqual(a.alert, ['alert', 'assertive']);
    assert.deepEqual(a.warn, ['polite', 'status']);

    // Warnings announced when they change.
    const far = robot.workspace.center.x + 2 * robot.workspace.reach_max;
    await page.fill('#num-x', String(far * 1000));
    await page.press('#num-x', 'Enter');
    await page.waitForFunction(() => /Outside workspace/.test(document.getElementById('warnings-live').textContent), null, { timeout: STEP_MS });
    // The e-stop is an alert.
    await page.click('#estop');
    await until('the e-stop', async () => (await getJson(`${server.url}/api/v1/state`)).estop, STEP_MS);
    await page.waitForFunction(() => /E-STOP latched/.test(document.getElementById('announce').textContent), null, { timeout: STEP_MS });
    await page.screenshot({ path: path.join(screenshotDir(), `accessibility_${vp.name}.png`), fullPage: false });
    await page.click('#take-control');
    await page.waitForFunction(() => !document.getElementById('estop-reset').disabled, null, { timeout: STEP_MS });
    await page.click('#estop-reset');
    await page.waitForFunction(() => /E-stop reset/.test(document.getElementById('announce').textContent), null, { timeout: STEP_MS });
    assert.deepEqual(errors, [], vp.name);
    await page.close();
  }
});
