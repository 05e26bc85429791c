// Item 6: clients name themselves and control is handed over, not taken. Two pages: alice
// (named in the field) holds control and streams live; bob's Take control is disabled with
// alice's name, he requests a handover; alice gets the prompt with the server's countdown and
// hands over (the arm holds and disarms: "control was handed over"). Bob arms, goes live and
// reloads: the server disarms with CONTROLLER_GONE, and both pages say "DISARMED: the
// controlling client left"; bob's name came back from localStorage and went out with
// `identify` on the new connection. At each viewport; the server's REST state is checked at
// every step.
import assert from 'node:assert/strict';
import { run, startServer, launchBrowser, getJson, until, armAndGoLive, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, inViewport, namedPair, shot } from './lib/viewports.mjs';


async function onScreen(page, sel) {
  return page.evaluate((s) => {
    const el = document.querySelector(s);
    el.scrollIntoView({ block: 'nearest' });
    const r = el.getBoundingClientRect();
    return { r: r.toJSON(), vw: innerWidth, vh: innerHeight };
  }, sel);
}

run('named clients, handover, disarm reasons', async () => {
  const server = await startServer();
  const state = () => getJson(`${server.url}/api/v1/state`);
  const { context } = await launchBrowser();
  for (const vp of VIEWPORTS) {
    const alice = `alice-${vp.name}`, bob = `bob-${vp.name}`;
    const [A, B] = await namedPair(context, `${server.url}/`, vp, [alice, bob]);  // localStorage now holds bob's name (the same browser profile)
    await armAndGoLive(A.page);
    await until('the server knows alice as the controller', async () => (await state()).controller_name === alice, STEP_MS);

    // Bob: Take control is disabled and names alice; so do the top bar and the control panel.
    await B.page.waitForFunction((n) => document.getElementById('take-control').disabled && document.getElementById('take-control').textContent.includes(n), alice, { timeout: STEP_MS });
    const seen = await B.page.evaluate(() => ({
      status: document.getElementById('control-status').textContent, holder: document.getElementById('control-holder').textContent,
      request: document.getElementById('request-handover').disabled,
    }));
    assert.match(seen.status, new RegExp(`observer \\(${alice} controls\\)`), vp.name);
    assert.doesNotMatch(seen.status, /ws-/, `${vp.name}: no session id in the top bar`);
    assert.match(seen.holder, new RegExp(`${alice} holds control`), vp.name);
    assert.equal(seen.request, false, `${vp.name}: request handover is enabled for bob`);

    // Bob asks; alice is prompted with the countdown.
    await B.page.click('#request-handover');
    await until('the server has the handover request', async () => { const h = (await state()).handover; return h && h.name === bob; }, STEP_MS);
    await A.page.waitForSelector('#handover-prompt:not([hidden])', { timeout: STEP_MS });
    const prompt = await A.page.evaluate(() => ({ text: document.getElementById('handover-text').textContent, role: document.getElementById('handover-prompt').getAttribute('role') }));
    assert.match(prompt.text, new RegExp(`^${bob} asks for control · ([0-9]|10) s`), vp.name);
    assert.equal(prompt.role, 'alertdialog');
    const box = await onScreen(A.page, '#handover-prompt');
    assert.ok(inViewport(box.r, box.vw, box.vh), `${vp.name}: the prompt is on screen ${JSON.stringify(box.r)}`);
    assert.match(await B.page.locator('#control-holder').textContent(), /handover asked · [0-9]+ s/, vp.name);
    assert.equal(await B.page.locator('#request-handover').isDisabled(), true, `${vp.name}: one request at a time`);
    await shot(A.page, `handover_prompt_${vp.name}`);

    await A.page.click('#handover-accept');
    await B.page.waitForFunction(() => window.ik6r.page.you === true, null, { timeout: STEP_MS });
    const handed = await state();
    assert.equal(handed.controller_name, bob, vp.name);
    assert.equal(handed.armed, false, `${vp.name}: the arm holds and disarms on a handover`);
    assert.ok(handed.reasons.includes('HANDED_OVER'), `${vp.name}: ${handed.reasons}`);
    await A.page.waitForFunction(() => document.getElementById('view-headline').textContent === 'DISARMED: control was handed over', null, { timeout: STEP_MS });
    await A.page.waitForFunction((n) => document.getElementById('events').textContent.includes(`control: ${n}`), bob, { timeout: STEP_MS });

    // Bob goes live and reloads: the server disarms (CONTROLLER_GONE); both pages say why.
    await armAndGoLive(B.page);
    await B.page.reload({ waitUntil: 'load' });
    await until('the server disarmed with CONTROLLER_GONE', async () => { const s = await state(); return !s.armed && s.controller === null && s.reasons.includes('CONTROLLER_GONE'); }, STEP_MS);
    for (const [who, p] of [['alice', A.page], ['bob', B.page]]) {
      await p.waitForFunction(() => document.getElementById('view-headline').textContent === 'DISARMED: the controlling client left'
        && document.getElementById('mode').textContent.startsWith('disarmed · the controlling client left'), null, { timeout: STEP_MS });
      const h = await onScreen(p, '#view-headline');
      assert.ok(inViewport(h.r, h.vw, h.vh), `${vp.name} ${who}: the headline is on screen`);
    }
    assert.match(await A.page.locator('#events').textContent(), /disarmed: the controlling client left/, vp.name);
    // The reloaded page took its name from localStorage and identified itself again.
    assert.equal(await B.page.inputValue('#client-name'), bob, vp.name);
    await B.page.waitForFunction(() => window.ik6r.page.state && document.getElementById('take-control').disabled === false, null, { timeout: STEP_MS });
    await B.page.click('#take-control');
    await until('bob holds control again under his name', async () => (await state()).controller_name === bob, STEP_MS);
    await shot(A.page, `handover_reload_${vp.name}`);
    await shot(B.page, `handover_bob_${vp.name}`);
    await B.page.click('#release-control');
    await until('nobody holds control', async () => (await state()).controller === null, STEP_MS);
    assert.deepEqual(A.errors, [], vp.name);
    assert.deepEqual(B.errors, [], vp.name);
    await A.page.close();
    await B.page.close();
  }
});
