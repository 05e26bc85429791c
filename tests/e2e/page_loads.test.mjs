// The page loads from the server with no console errors, draws the arm from GET /robot,
// shows the 8 IK slots with labels and a chosen one, and uses no network but the server.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, openPage, pageReady, screenshotDir, getJson } from './lib/harness.mjs';

run('page loads', async () => {
  const server = await startServer();
  const { context } = await launchBrowser();
  const foreign = [];
  context.on('request', (r) => { if (!r.url().startsWith(server.url) && !r.url().startsWith('data:')) foreign.push(r.url()); });
  const { page, errors } = await openPage(context, `${server.url}/`);
  await pageReady(page);
  const robot = await getJson(`${server.url}/api/v1/robot`);

  const view = await page.evaluate(() => {
    const { page: p, view: v } = window.ik6r;
    return {
      robotName: document.getElementById('robot-name').textContent,
      solid: v.solid.visible,
      solidPoints: v.solid.jointPositions().length,
      shell: v.shell.children.length,
      rows: [...document.querySelectorAll('#solutions tbody tr')].map((tr) => ({ index: Number(tr.dataset.index), chosen: tr.dataset.chosen === 'true', valid: tr.dataset.valid === 'true', text: tr.textContent })),
      labels: v.ghosts.map((g) => g.labelEl.textContent),
      sliders: ['x', 'y', 'z', 'roll', 'pitch', 'yaw'].every((k) => document.getElementById(`slider-${k}`) && document.getElementById(`num-${k}`)),
      joints: document.querySelectorAll('#joint-rows input[type=range]').length,
      estopVisible: (() => { const r = document.getElementById('estop').getBoundingClientRect(); return r.width > 0 && r.height > 0 && r.top >= 0 && r.bottom <= innerHeight; })(),
      names: p.names,
    };
  });
  assert.equal(view.robotName, robot.title || robot.name);
  assert.deepEqual(view.names, robot.joint_names);
  assert.ok(view.solid && view.solidPoints >= 5, 'the chosen solution is drawn solid');
  assert.ok(view.shell >= 1, 'workspace shell drawn from /robot workspace');
  assert.equal(view.rows.length, 8, 'eight IK slots listed');
  assert.deepEqual(view.rows.map((r) => r.index), [0, 1, 2, 3, 4, 5, 6, 7]);
  assert.equal(view.rows.filter((r) => r.chosen).length, 1, 'exactly one chosen slot');
  assert.ok(view.rows.some((r) => /front\/up\/noflip/.test(r.text)), 'branch labels in the table');
  assert.ok(view.labels.every((l, i) => l === '' || l.startsWith(`${i} `)), `ghost labels: ${view.labels}`);
  assert.ok(view.sliders, 'x y z roll pitch yaw sliders and fields');
  assert.equal(view.joints, 6, 'six joint sliders');
  assert.ok(view.estopVisible, 'e-stop on screen');
  await page.screenshot({ path: path.join(screenshotDir(), 'page_loads.png') });

  // Units are display only: the fields change, the SI target and the wire do not.
  const before = await page.evaluate(() => ({ x: window.ik6r.page.target.x, seq: window.ik6r.coalescer.seq, num: document.getElementById('num-x').value }));
  await page.selectOption('#unit-length', 'm');
  await page.selectOption('#unit-angle', 'rad');
  const after = await page.evaluate(() => ({ x: window.ik6r.page.target.x, seq: window.ik6r.coalescer.seq, num: document.getElementById('num-x').value,
    unit: document.getElementById('unit-x').textContent, yawUnit: document.getElementById('unit-yaw').textContent }));
  assert.equal(after.x, before.x, 'target unchanged by the units toggle');
  assert.equal(after.seq, before.seq, 'nothing sent for a units change');
  assert.ok(Math.abs(Number(after.num) - before.x) < 1e-4 && Math.abs(Number(before.num) / 1000 - before.x) < 1e-4, `fields ${before.num} mm / ${after.num} m`);
  assert.deepEqual([after.unit, after.yawUnit], ['m', 'rad']);
  assert.deepEqual(foreign, [], 'no request leaves the server (no CDN)');
  assert.deepEqual(errors, [], 'no console errors');
});
