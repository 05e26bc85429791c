// Keyboard (at 390x844, 1280x800 and 1920x1080): Esc e-stops wherever the focus is, also in a
// number field; Space e-stops only when no form control has focus, so Space on the focused
// Live switch, the branch lock and a button does what it does there; a focused slider steps
// with the arrow keys; the e-stop reset and the other buttons work with Enter.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, screenshotDir, getJson, until, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, openAt, takeControlAndArm } from './lib/viewports.mjs';

run('keyboard: Esc always e-stops, Space only off form controls', async () => {
  const server = await startServer();
  const { context } = await launchBrowser();
  const estopped = async () => (await getJson(`${server.url}/api/v1/state`)).estop;
  for (const vp of VIEWPORTS) {
    const { page, errors } = await openAt(context, `${server.url}/`, vp);
    await takeControlAndArm(page);

    // Space on the focused Live switch turns live on, then off: no e-stop.
    await page.focus('#live');
    await page.keyboard.press('Space');
    await page.waitForFunction(() => window.ik6r.page.live === true && document.getElementById('live').checked, null, { timeout: STEP_MS });
    assert.equal(await estopped(), false, `${vp.name}: Space on Live is not the e-stop`);
    await page.keyboard.press('Space');
    await page.waitForFunction(() => window.ik6r.page.live === false, null, { timeout: STEP_MS });

    // The branch lock and a plain button.
    await page.focus('#branch-lock');
    await page.keyboard.press('Space');
    assert.equal(await page.isChecked('#branch-lock'), true, `${vp.name}: Space toggles the branch lock`);
    await page.keyboard.press('Space');
    assert.equal(await page.isChecked('#branch-lock'), false);
    await page.focus('#gizmo-rotate');
    await page.keyboard.press('Space');
    assert.equal(await page.evaluate(() => document.getElementById('gizmo-rotate').classList.contains('on')), true, `${vp.name}: Space presses a button`);
    await page.keyboard.press('Enter');
    assert.equal(await estopped(), false, `${vp.name}: no e-stop from Space or Enter on controls`);

    // A focused slider keeps its arrow keys (a fine step), not the jog's 5 mm along y. The
    // joint slider first, once the IK view has settled (a new reply rewrites it).
    const settled = () => page.waitForFunction(() => window.ik6r.coalescer.pending === null && window.ik6r.coalescer.inflight === null
      && window.ik6r.page.drawnSeq === window.ik6r.page.ikSeq, null, { timeout: STEP_MS });
    await settled();
    await page.focus('#joint-2');
    const j3 = await page.evaluate(() => Number(document.getElementById('joint-2').value));
    await page.keyboard.press('ArrowRight');
    const j3after = await page.evaluate(() => Number(document.getElementById('joint-2').value));
    assert.ok(j3after - j3 > 0.0005 && j3after - j3 < 0.0015, `${vp.name}: ArrowRight on the joint 3 slider stepped it by ${j3after - j3}`);
    await settled();
    const before = await page.evaluate(() => ({ ...window.ik6r.page.target }));
    await page.focus('#slider-z');
    await page.keyboard.press('ArrowRight');
    const after = await page.evaluate(() => ({ ...window.ik6r.page.target }));
    assert.ok(after.z - before.z > 0.0001 && after.z - before.z < 0.001, `${vp.name}: ArrowRight on the z slider moved z by ${((after.z - before.z) * 1000).toFixed(2)} mm`);
    assert.ok(Math.abs(after.y - before.y) < 1e-9, `${vp.name}: and not the jog along y`);
    assert.equal(await estopped(), false);

    // Space with nothing focused is the e-stop.
    await page.evaluate(() => document.activeElement && document.activeElement.blur());
    await page.keyboard.press('Space');
    await until('Space on the page body to latch the e-stop', estopped, STEP_MS);
    await page.waitForFunction(() => document.getElementById('estop').classList.contains('latched'), null, { timeout: STEP_MS });
    await page.screenshot({ path: path.join(screenshotDir(), `keyboard_${vp.name}.png`) });
    // Reset from the keyboard: focus the reset button, Enter.
    await page.waitForFunction(() => !document.getElementById('estop-reset').disabled, null, { timeout: STEP_MS });
    await page.focus('#estop-reset');
    await page.keyboard.press('Enter');
    await until('the keyboard reset', async () => !(await estopped()), STEP_MS);

    // Esc in a number field (where Space types) is still the e-stop.
    await page.focus('#num-x');
    await page.keyboard.press('Escape');
    await until('Esc in a field to latch the e-stop', estopped, STEP_MS);
    await page.waitForFunction(() => !document.getElementById('estop-reset').disabled, null, { timeout: STEP_MS });
    await page.click('#estop-reset');
    await until('the reset', async () => !(await estopped()), STEP_MS);
    assert.deepEqual(errors, [], vp.name);
    await page.close();
  }
});
