// Jogging from the page (docs/protocol.md `jog`, web/README.md). An observer's jog keys and
// buttons do nothing. In preview a jog key moves the target by the step (base or tool axes)
// and a new IK reply is drawn; a joint + button moves that joint's target. As controller,
// armed and live, holding a jog key moves the measured arm along that axis and releasing it
// stops the arm at once (the page sends jog_stop: no stale hold, no STALE_COMMAND); a held
// joint + button turns that joint.
import assert from 'node:assert/strict';
import path from 'node:path';
import { run, startServer, launchBrowser, openPage, pageReady, screenshotDir, getJson, until, armAndGoLive, rearmWhenHeld, leaveLiveAndDisarm, STEP_MS } from './lib/harness.mjs';

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const sub = (a, b) => ({ x: a.x - b.x, y: a.y - b.y, z: a.z - b.z });
const norm = (v) => Math.hypot(v.x, v.y, v.z);

run('jog keys and joint buttons, preview and live', async () => {
  const server = await startServer();
  const { context } = await launchBrowser();
  const { page, errors } = await openPage(context, `${server.url}/`);
  await pageReady(page);
  const snap = (p) => p.evaluate(() => {
    const w = window.ik6r.page;
    return { target: { ...w.targetPose.position }, rpy: { ...w.target }, jog: { ...w.jog, steps: { ...w.jog.steps } }, drawnSeq: w.drawnSeq,
      sent: window.ik6r.coalescer.seq, jogState: document.getElementById('jog-state').textContent,
      buttons: [...document.querySelectorAll('button.jog')].map((b) => b.disabled) };
  });

  // 1. An observer (nobody has control yet): keys and buttons are off.
  let s0 = await snap(page);
  assert.ok(s0.buttons.length === 12 && s0.buttons.every(Boolean), 'joint jog buttons disabled for an observer');
  assert.match(s0.jogState, /take control/);
  await page.keyboard.press('ArrowUp');
  await page.keyboard.press('Shift+PageUp');
  let s1 = await snap(page);
  assert.deepEqual(s1.target, s0.target, 'an observer\'s jog key does not move the target');
  assert.equal(s1.jog.previews + s1.jog.sent, 0);
  assert.ok(s1.jog.blocked >= 2, 'the presses were seen and refused');

  // 2. Controller, preview: a key press moves the target by the step, a new IK reply is drawn.
  await page.click('#take-control');
  await page.waitForFunction(() => window.ik6r.page.you === true && !document.querySelector('button.jog').disabled, null, { timeout: STEP_MS });
  s0 = await snap(page);
  assert.equal(s0.jog.steps.linear, 0.005, 'default step 5 mm');
  await page.keyboard.press('ArrowUp');
  s1 = await snap(page);
  const d1 = sub(s1.target, s0.target);
  assert.ok(Math.abs(d1.x - 0.005) < 1e-9 && Math.abs(d1.y) < 1e-9 && Math.abs(d1.z) < 1e-9, `ArrowUp moves +x by 5 mm: ${JSON.stringify(d1)}`);
  await page.waitForFunction((seq) => window.ik6r.page.drawnSeq >= seq && window.ik6r.page.ikSeq >= seq, s1.sent, { timeout: STEP_MS });
  const numX = await page.evaluate(() => Number(document.getElementById('num-x').value));
  assert.ok(Math.abs(numX - s1.target.x * 1000) < 0.06, 'the x field follows the jog');

  // 10 mm step, PageDown: -z by 10 mm.
  await page.click('#jog-linear-2');
  await page.keyboard.press('PageDown');
  const s2 = await snap(page);
  const d2 = sub(s2.target, s1.target);
  assert.ok(Math.abs(d2.z + 0.01) < 1e-9 && Math.abs(d2.x) < 1e-9 && Math.abs(d2.y) < 1e-9, `PageDown moves -z by 10 mm: ${JSON.stringify(d2)}`);

  // Shift + PageUp turns about z (yaw) by the angle step, in place.
  await page.keyboard.press('Shift+PageUp');
  const s3 = await snap(page);
  assert.ok(norm(sub(s3.target, s2.target)) < 1e-9, 'a turn keeps the position');
  const dyaw = Math.atan2(Math.sin(s3.rpy.yaw - s2.rpy.yaw), Math.cos(s3.rpy.yaw - s2.rpy.yaw));
  assert.ok(Math.abs(dyaw - s3.jog.steps.angular) < 1e-6, `Shift+PageUp: yaw +${s3.jog.steps.angular} (got ${dyaw})`);

  // Tool frame: ArrowUp moves along the tool's own x axis (here not the base x).
  await page.click('#jog-frame-tool');
  const toolX = await page.evaluate(() => {
    const q = window.ik6r.page.targetPose.orientation;
    return { x: 1 - 2 * (q.y * q.y + q.z * q.z), y: 2 * (q.x * q.y + q.z * q.w), z: 2 * (q.x * q.z - q.y * q.w) };
  });
  await page.keyboard.press('ArrowUp');
  const s4 = await snap(page);
  const d4 = sub(s4.target, s3.target);
  assert.ok(norm(sub(d4, { x: 0.01 * toolX.x, y: 0.01 * toolX.y, z: 0.01 * toolX.z })) < 1e-9, `tool frame ArrowUp along the tool x: ${JSON.stringify(d4)}`);
  await page.click('#jog-frame-base');

  // Typing in a number field: the arrow keys are the field's.
  await page.focus('#num-y');
  await page.keyboard.press('ArrowUp');
  await page.keyboard.press('PageDown');
  const s5 = await snap(page);
  assert.equal(s5.jog.previews, s4.jog.previews, 'no jog while typing in a number field');
  await page.click('#jog-linear-1');  // the focus leaves the field

  // A joint + button in preview: that joint's target moves by the angle step.
  const q0 = await page.evaluate(() => Number(document.getElementById('joint-0').value));
  await page.click('#jog-0-plus');
  const q1 = await page.evaluate(() => Number(document.getElementById('joint-0').value));
  assert.ok(Math.abs(q1 - q0 - s4.jog.steps.angular) < 2e-3, `joint 1 + by the step (${q0} -> ${q1})`);
  await until('an IK solution at the jogged joint', () => page.evaluate((want) => {
    const p = window.ik6r.page;
    return p.ik && p.ik.solutions.some((s) => s.valid && Math.abs(s.joint_state.position[0] - want) < 1e-5);
  }, q1), STEP_MS);
  assert.equal((await snap(page)).jog.sent, 0, 'preview sent no jog to the server');
  await page.evaluate(() => { document.getElementById('panel').scrollTop = 0; });  // the target card with the key hint
  await page.screenshot({ path: path.join(screenshotDir(), 'jog_preview.png') });

  // 3. Live. Start from the arm's own pose, so that the first jog is no jump.
  await page.click('#target-to-measured');
  const rearmIfHeld = rearmWhenHeld(page, server.url, await armAndGoLive(page));
  // Holding a key: the first keydown and then repeats (as a browser's key repeat sends them).
  const hold = async (key, ms) => {
    const end = Date.now() + ms;
    try {
      while (Date.now() < end) { await page.keyboard.down(key); await sleep(35); }
    } finally { await page.keyboard.up(key); }
  };
  await page.click('#jog-linear-1');  // 5 mm per press
  let start, moved;
  for (let attempt = 0; ; ++attempt) {
    start = (await getJson(`${server.url}/api/v1/state`)).tcp_pose.position;
    await hold('ArrowLeft', 1500);  // +y
    const end = (await getJson(`${server.url}/api/v1/state`)).tcp_pose.position;
    moved = sub(end, start);
    if (moved.y > 0.01) break;
    if (attempt < 3 && await rearmIfHeld()) continue;
    const j = (await snap(page)).jog;
    assert.fail(`holding ArrowLeft moved the arm ${JSON.stringify(moved)} (jogs sent ${j.sent}, replies ${j.replies}, refusal ${j.refusal})`);
  }
  assert.ok(Math.abs(moved.x) < 0.25 * moved.y && Math.abs(moved.z) < 0.25 * moved.y, `the arm moved along +y: ${JSON.stringify(moved)}`);
  const sLive = await snap(page);
  assert.ok(sLive.jog.sent >= 10 && sLive.jog.replies > 0, `jog ops went out (${sLive.jog.sent}) and were answered (${sLive.jog.replies})`);
  assert.equal(sLive.jog.refusal, null);
  assert.ok(sLive.target.y > start.y + 0.01, 'the page target followed the jogs');

  // Released: the page's jog_stop holds the arm (armed, not a stale hold), and the page puts
  // its target where it stopped.
  const stopped = await until('the arm to stop after the key is released', async () => {
    const a = (await getJson(`${server.url}/api/v1/state`)).tcp_pose.position;
    await sleep(300);
    const st = await getJson(`${server.url}/api/v1/state`);
    return norm(sub(st.tcp_pose.position, a)) < 2e-4 ? st : null;
  }, STEP_MS, 50);
  assert.ok((await snap(page)).jog.stops >= 1, 'the key release sent jog_stop');
  assert.equal(stopped.mode, 'armed', `after jog_stop the arm holds armed, not stale (${stopped.mode} ${stopped.reasons})`);
  assert.ok(!stopped.reasons.includes('STALE_COMMAND'), `no stale hold: ${stopped.reasons}`);
  await page.waitForFunction(() => window.ik6r.page.jog.rebased, null, { timeout: STEP_MS });
  const rebased = await page.evaluate(() => window.ik6r.page.targetPose.position);
  assert.ok(norm(sub(rebased, stopped.tcp_pose.position)) < 0.005, 'the target is where the arm stopped');

  // 4. An observer while the controller is live and the arm holds: its keys and buttons do nothing.
  const observer = await openPage(context, `${server.url}/`);
  await pageReady(observer.page);
  const o0 = await snap(observer.page);
  assert.ok(o0.buttons.every(Boolean), 'observer: joint jog buttons disabled');
  const armBefore = (await getJson(`${server.url}/api/v1/state`)).tcp_pose.position;
  for (let k = 0; k < 10; ++k) { await observer.page.keyboard.press('ArrowUp'); await observer.page.keyboard.press('PageDown'); }
  await observer.page.click('#jog-2-plus', { force: true }).catch(() => {});
  await sleep(300);
  const o1 = await snap(observer.page);
  assert.equal(o1.jog.sent + o1.jog.previews, 0, 'the observer sent no jog');
  assert.deepEqual(o1.target, o0.target, 'the observer\'s target did not move');
  const armAfter = (await getJson(`${server.url}/api/v1/state`)).tcp_pose.position;
  assert.ok(norm(sub(armAfter, armBefore)) < 2e-4, `the arm did not move for the observer (${norm(sub(armAfter, armBefore))} m)`);
  await observer.page.close();

  // 5. Live joint jog: holding joint 1's + button turns joint 1 (and only it).
  const jq0 = (await getJson(`${server.url}/api/v1/state`)).measured.position;
  await page.locator('#jog-0-plus').scrollIntoViewIfNeeded();
  const box = await page.locator('#jog-0-plus').boundingBox();
  let jq1;
  for (let attempt = 0; ; ++attempt) {
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await sleep(1200);
    await page.mouse.up();
    jq1 = (await getJson(`${server.url}/api/v1/state`)).measured.position;
    if (jq1[0] - jq0[0] > 0.02) break;
    if (attempt < 3 && await rearmIfHeld()) continue;
    const j = (await snap(page)).jog;
    assert.fail(`holding joint 1 + moved it by ${jq1[0] - jq0[0]} rad (jogs sent ${j.sent}, replies ${j.replies}, refusal ${j.refusal})`);
  }
  const others = Math.max(...jq1.slice(1).map((v, i) => Math.abs(v - jq0[i + 1])));
  assert.ok(others < 1e-3, `only joint 1 moved (others by ${others} rad)`);
  await page.screenshot({ path: path.join(screenshotDir(), 'jog_live.png') });

  await leaveLiveAndDisarm(page);
  assert.deepEqual(errors, []);
});
