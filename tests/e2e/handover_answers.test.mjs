// Item 6, the other answers to a handover request. At each viewport: alice holds control and is
// armed, bob asks, alice declines: she keeps control and stays armed, bob's page says so and lets
// him ask again. Then, at the laptop size only (the rule does not depend on the layout and each
// case waits out the server's 10 s), nobody answers: an armed holder keeps control
// (HANDOVER_EXPIRED, the request goes), a disarmed holder's control passes to the asker.
import assert from 'node:assert/strict';
import { run, startServer, launchBrowser, getJson, until, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, takeControlAndArm, namedPair, shot } from './lib/viewports.mjs';

const HANDOVER_TIMEOUT_MS = 10000;  // Supervisor's handover_timeout_s, as documented in docs/protocol.md


async function ask(B, state, bob) {
  await B.page.waitForFunction(() => !document.getElementById('request-handover').disabled, null, { timeout: STEP_MS });
  await B.page.click('#request-handover');
  await until('the server has the handover request', async () => { const h = (await state()).handover; return h && h.name === bob; }, STEP_MS);
}

run('handover declined, and unanswered', async () => {
  const server = await startServer();
  const state = () => getJson(`${server.url}/api/v1/state`);
  const { context } = await launchBrowser();
  for (const vp of VIEWPORTS) {
    const alice = `alice-${vp.name}`, bob = `bob-${vp.name}`;
    const [A, B] = await namedPair(context, `${server.url}/`, vp, [alice, bob]);
    await takeControlAndArm(A.page);
    await until('alice controls', async () => (await state()).controller_name === alice, STEP_MS);

    // Declined: alice keeps control and stays armed; bob is told and may ask again.
    await ask(B, state, bob);
    await A.page.waitForSelector('#handover-prompt:not([hidden])', { timeout: STEP_MS });
    await A.page.click('#handover-decline');
    await until('the request is gone', async () => (await state()).handover === null, STEP_MS);
    const after = await state();
    assert.equal(after.controller_name, alice, vp.name);
    assert.equal(after.armed, true, `${vp.name}: a declined handover leaves the arm armed (${after.reasons})`);
    await A.page.waitForSelector('#handover-prompt', { state: 'hidden', timeout: STEP_MS });
    await B.page.waitForFunction((n) => document.getElementById('events').textContent.includes('HANDOVER_DECLINED')
      && document.getElementById('control-holder').textContent.startsWith(`${n} holds control`)
      && !document.getElementById('control-holder').textContent.includes('handover asked')
      && !document.getElementById('request-handover').disabled
      && document.getElementById('take-control').disabled, alice, { timeout: STEP_MS });
    assert.match(await B.page.locator('#events').textContent(), new RegExp(`HANDOVER_DECLINED: ${alice} keeps control \\(${bob} asked\\)`), vp.name);
    await shot(B.page, `handover_declined_${vp.name}`);

    if (vp.name === 'laptop') {
      // Unanswered while armed: alice keeps control, the request expires for both pages.
      await ask(B, state, bob);
      await A.page.waitForSelector('#handover-prompt:not([hidden])', { timeout: STEP_MS });
      await until('the request expired', async () => (await state()).handover === null, HANDOVER_TIMEOUT_MS + STEP_MS, 100);
      const kept = await state();
      assert.equal(kept.controller_name, alice, 'an armed holder keeps control when she does not answer');
      assert.equal(kept.armed, true, `the arm stays armed (${kept.reasons})`);
      await A.page.waitForSelector('#handover-prompt', { state: 'hidden', timeout: STEP_MS });
      for (const p of [A.page, B.page]) {
        await p.waitForFunction(() => document.getElementById('events').textContent.includes('HANDOVER_EXPIRED'), null, { timeout: STEP_MS });
      }
      await B.page.waitForFunction(() => !document.getElementById('request-handover').disabled, null, { timeout: STEP_MS });
      await shot(B.page, `handover_expired_${vp.name}`);

      // Unanswered while disarmed: control passes to bob.
      await A.page.click('#disarm');
      await until('alice disarmed', async () => (await state()).armed === false, STEP_MS);
      await ask(B, state, bob);
      await until('control passed to bob', async () => (await state()).controller_name === bob, HANDOVER_TIMEOUT_MS + STEP_MS, 100);
      await B.page.waitForFunction(() => window.ik6r.page.you === true, null, { timeout: STEP_MS });
      await A.page.waitForFunction((n) => document.getElementById('take-control').disabled
        && document.getElementById('control-holder').textContent.startsWith(`${n} holds control`), bob, { timeout: STEP_MS });
      await shot(A.page, `handover_passed_${vp.name}`);
      await B.page.click('#release-control');
    } else {
      await A.page.click('#disarm');
      await A.page.click('#release-control');
    }
    await until('nobody holds control', async () => (await state()).controller === null, STEP_MS);
    assert.deepEqual(A.errors, [], vp.name);
    assert.deepEqual(B.errors, [], vp.name);
    await A.page.close();
    await B.page.close();
  }
});
