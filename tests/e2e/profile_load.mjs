// Where the cold first render goes: navigation and resource timing, the page's own marks,
// and (with IK6R_TRACE=file) a chromium trace of the first cold load. Prints, asserts
// nothing. Not a ctest; run it by hand: node tests/e2e/profile_load.mjs
import fs from 'node:fs';
import { run, startServer, launchBrowser } from './lib/harness.mjs';

const RUNS = Number(process.env.IK6R_PROFILE_RUNS || 3);

run('profile the cold load', async () => {
  const server = await startServer();
  for (let k = 0; k < RUNS; ++k) {
    const { context } = await launchBrowser();
    const page = await context.newPage();
    let cdp = null;
    const events = [];
    if (process.env.IK6R_TRACE && k === 0) {
      cdp = await context.newCDPSession(page);
      cdp.on('Tracing.dataCollected', (e) => events.push(...e.value));
      await cdp.send('Tracing.start', { categories: 'devtools.timeline,v8,v8.execute,blink,loading,gpu,disabled-by-default-devtools.timeline', transferMode: 'ReportEvents' });
    }
    await page.goto(`${server.url}/`, { waitUntil: 'load', timeout: 90000 });
    await page.waitForFunction(() => window.ik6r && window.ik6r.stats.firstArmRenderMs !== null, null, { timeout: 60000, polling: 20 });
    await page.waitForFunction(() => window.ik6r.page.ik && window.ik6r.stats.nextFrameAfterArmMs !== null, null, { timeout: 60000, polling: 20 });
    await new Promise((r) => setTimeout(r, 100));
    const t = await page.evaluate(() => {
      const nav = performance.getEntriesByType('navigation')[0];
      const res = performance.getEntriesByType('resource').map((r) => ({ name: r.name.replace(location.origin, ''), start: r.startTime, reqStart: r.requestStart, respStart: r.responseStart, end: r.responseEnd, size: r.encodedBodySize }));
      const marks = performance.getEntriesByType('mark').map((m) => ({ name: m.name, t: m.startTime }));
      const paints = performance.getEntriesByType('paint').map((m) => ({ name: m.name, t: m.startTime }));
      return { nav: { responseEnd: nav.responseEnd, domInteractive: nav.domInteractive, dcl: nav.domContentLoadedEventEnd, load: nav.loadEventEnd }, res, marks, paints, first: window.ik6r.stats.firstArmRenderMs };
    });
    console.log(`--- cold run ${k}: first arm render ${t.first.toFixed(0)} ms`);
    console.log(`nav: response end ${t.nav.responseEnd.toFixed(0)}, domInteractive ${t.nav.domInteractive.toFixed(0)}, DCL end ${t.nav.dcl.toFixed(0)}, load end ${t.nav.load.toFixed(0)}`);
    for (const p of t.paints) console.log(`paint ${p.name} ${p.t.toFixed(0)}`);
    for (const r of t.res) console.log(`res ${r.name.padEnd(58)} start ${r.start.toFixed(0).padStart(5)} req ${r.reqStart.toFixed(0).padStart(5)} resp ${r.respStart.toFixed(0).padStart(5)} end ${r.end.toFixed(0).padStart(5)} ${r.size} B`);
    for (const m of t.marks.sort((a, b) => a.t - b.t)) console.log(`mark ${m.name.padEnd(30)} ${m.t.toFixed(0)}`);
    if (cdp) {
      const done = new Promise((r) => cdp.once('Tracing.tracingComplete', r));
      await cdp.send('Tracing.end');
      await done;
      fs.writeFileSync(process.env.IK6R_TRACE, JSON.stringify({ traceEvents: events }));
      console.log(`trace written to ${process.env.IK6R_TRACE} (${events.length} events)`);
    }
    await context.close();
  }
});
