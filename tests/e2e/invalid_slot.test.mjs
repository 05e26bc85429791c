// Invalid slots never look like a valid chosen arm (at 390x844, 1280x800 and 1920x1080): out
// of reach the page draws the nearest approximation in the chosen one's place, as the red
// wire cage (not the solid blue), labelled NOT VALID with the reason and "not sent", with its
// table row marked; back in reach the chosen arm is solid blue again, labelled "chosen".
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, screenshotDir, getJson, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, openAt, inViewport } from './lib/viewports.mjs';

const look = (page) => page.evaluate(() => {
  const v = window.ik6r.view, p = window.ik6r.page;
  v.render();
  const el = document.querySelector('.chosen-label');
  const r = el.getBoundingClientRect();
  const row = document.querySelector('#solutions tr[data-chosen="true"]');
  const meshes = v.solid.sticks().filter((m) => m.visible && m.count > 0);
  return {
    chosen: p.chosen, slotValid: p.chosen >= 0 ? p.ik.solutions[p.chosen].valid : null,
    solidVisible: v.solid.visible, solidValid: v.solidValid,
    materials: [...new Set(meshes.map((m) => (m.material === v.invalidMaterial ? 'invalid' : m.material === v.validMaterial ? 'valid' : 'other')))],
    wireframe: meshes.every((m) => m.material.wireframe === true),
    colour: meshes[0] ? meshes[0].material.color.getHexString() : null,
    label: el.textContent, title: el.title, labelInvalid: el.classList.contains('invalid'), labelShown: getComputedStyle(el).display !== 'none' && r.width > 0,
    labelBox: { left: r.left, top: r.top, right: r.right, bottom: r.bottom, width: r.width, height: r.height },
    rowValid: row ? row.dataset.valid : null, rowStatus: row ? row.querySelector('td.status').textContent : null,
    vw: innerWidth, vh: innerHeight,
  };
});

run('an invalid slot is never drawn like the valid chosen arm', async () => {
  const server = await startServer();
  const robot = await getJson(`${server.url}/api/v1/robot`);
  const { context } = await launchBrowser();
  for (const vp of VIEWPORTS) {
    const { page, errors } = await openAt(context, `${server.url}/`, vp);
    await page.waitForFunction(() => window.ik6r.page.drawnSeq === window.ik6r.page.ikSeq && window.ik6r.page.chosen >= 0, null, { timeout: STEP_MS });
    const x0 = await page.evaluate(() => window.ik6r.page.target.x);
    let s = await look(page);
    assert.deepEqual([s.slotValid, s.solidValid, s.materials], [true, true, ['valid']], `${vp.name}: at home the chosen arm is valid and solid`);
    assert.match(s.label, /chosen$/, `${vp.name}: ${s.label}`);

    const far = robot.workspace.center.x + 2 * robot.workspace.reach_max;
    await page.fill('#num-x', String(far * 1000));
    await page.press('#num-x', 'Enter');
    await page.locator('#num-x').blur();
    await page.waitForFunction(() => {
      const p = window.ik6r.page;
      return p.ik && p.ik.workspace.reachable === false && p.drawnSeq === p.ikSeq && p.chosen >= 0;
    }, null, { timeout: STEP_MS });
    s = await look(page);
    assert.equal(s.slotValid, false, `${vp.name}: out of reach the drawn slot is the approximation`);
    assert.equal(s.solidVisible, true);
    assert.equal(s.solidValid, false);
    assert.deepEqual(s.materials, ['invalid'], `${vp.name}: every part of the figure is the invalid cage`);
    assert.ok(s.wireframe, 'a wire cage');
    assert.notEqual(s.colour, '1f8fff', 'not the chosen blue');
    assert.ok(s.labelShown && s.labelInvalid, `${vp.name}: the label is shown and marked invalid`);
    assert.match(s.label, /NOT VALID( \((unreachable|approximate)[^)]*\))?: not sent/, `${vp.name}: ${s.label}`);
    assert.match(s.title, /NOT VALID \((unreachable|approximate)[^)]*\): not sent/, `${vp.name}: the full label ${s.title}`);
    assert.ok(inViewport(s.labelBox, s.vw, s.vh), `${vp.name}: the label is on screen`);
    assert.equal(s.rowValid, 'false');
    assert.match(s.rowStatus, /shown, not sent/);
    await page.screenshot({ path: path.join(screenshotDir(), `invalid_slot_${vp.name}.png`) });

    // Back in reach: the valid chosen arm again.
    await page.fill('#num-x', String(x0 * 1000));
    await page.press('#num-x', 'Enter');
    await page.locator('#num-x').blur();
    await page.waitForFunction(() => {
      const p = window.ik6r.page;
      return p.ik && p.ik.workspace.reachable !== false && p.drawnSeq === p.ikSeq && p.chosen >= 0 && p.ik.solutions[p.chosen].valid;
    }, null, { timeout: STEP_MS });
    s = await look(page);
    assert.deepEqual([s.solidValid, s.materials, s.labelInvalid], [true, ['valid'], false], vp.name);
    assert.match(s.label, /chosen$/);
    assert.deepEqual(errors, [], vp.name);
    await page.close();
  }
});
