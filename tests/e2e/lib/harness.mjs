// Shared set-up for the browser tests: start ik6r-server with the mock board on an ephemeral
// port, launch Debian's chromium through playwright-core, collect console errors, and clean
// up (server and browser killed) however the test ends. A missing server binary, chromium
// or npm install is a skip (exit 77, ctest SKIP_RETURN_CODE), never a failure.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

export const SKIP = 77;
// How long a step may take before the test fails: generous, the machines are shared.
export const STEP_MS = Number(process.env.IK6R_E2E_STEP_MS || 20000);
export const REPO = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..', '..');
export const WEB_ROOT = path.join(REPO, 'web');
const CHROMIUM = process.env.IK6R_CHROMIUM || '/usr/bin/chromium';
const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-quic',
  '--no-first-run', '--disable-component-update', '--disable-sync'];

// Ends the test as skipped, after stopping whatever it started (a server it spawned gets
// SIGTERM, so it stops its mock board too).
export async function skip(why) {
  console.log(`SKIP: ${why}`);
  await cleanup();
  process.exit(SKIP);
}

// Where the server binary is: IK6R_SERVER, else <IK6R_BUILD_DIR or build/>/backend/ik6r-server.
export function serverBinary() {
  if (process.env.IK6R_SERVER) return process.env.IK6R_SERVER;
  const build = process.env.IK6R_BUILD_DIR || path.join(REPO, 'build');
  return path.join(build, 'backend', 'ik6r-server');
}

export function screenshotDir() {
  const dir = process.env.IK6R_SCREENSHOT_DIR || path.join(process.env.IK6R_BUILD_DIR || path.join(REPO, 'build'), 'e2e-screenshots');
  fs.mkdirSync(dir, { recursive: true });
  return dir;
}

function loadPlaywright() {
  try {
    return createRequire(path.join(WEB_ROOT, 'package.json'))('playwright-core');
  } catch {
    return null;
  }
}

const cleanups = [];
let cleaning = false;
async function cleanup() {
  if (cleaning) return;
  cleaning = true;
  for (const fn of cleanups.reverse()) {
    try { await fn(); } catch { /* best effort: the rest still runs */ }
  }
}
for (const sig of ['SIGINT', 'SIGTERM']) process.on(sig, () => { cleanup().finally(() => process.exit(1)); });
process.on('exit', () => { for (const p of liveChildren) { try { p.kill('SIGKILL'); } catch { /* gone */ } } });
const liveChildren = new Set();

// Starts the server and resolves {url, proc, output()} once it prints its first line
// `listening on http://127.0.0.1:PORT`. IK6R_E2E_URL runs against a server already up.
export async function startServer({ timeoutMs = 30000, extraArgs = [], port = 0, browser = true } = {}) {
  if (browser) await browserPrerequisites();  // skip before starting anything
  if (process.env.IK6R_E2E_URL) return { url: process.env.IK6R_E2E_URL.replace(/\/$/, ''), proc: null, output: () => '' };
  const bin = serverBinary();
  if (!fs.existsSync(bin)) await skip(`server binary ${bin} is not built`);
  // IK6R_E2E_SERIAL=none runs the tests that need no motors against a server built without the bridge.
  const args = ['--serial', process.env.IK6R_E2E_SERIAL || 'mock', '--port', String(port), '--web-root', WEB_ROOT, ...extraArgs];
  const proc = spawn(bin, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  liveChildren.add(proc);
  let out = '';
  proc.stderr.on('data', (d) => { out += d; });
  const stop = async () => {
    if (proc.exitCode === null && proc.signalCode === null) {
      const exited = new Promise((r) => proc.once('exit', () => r(true)));
      proc.kill('SIGTERM');
      const gone = await Promise.race([exited, new Promise((r) => setTimeout(() => r(false), 3000))]);
      if (!gone) { proc.kill('SIGKILL'); await exited; }
    }
    liveChildren.delete(proc);
  };
  cleanups.push(stop);
  const url = await new Promise((resolve, reject) => {
    let line = '';
    const timer = setTimeout(() => reject(new Error(`server printed no 'listening on' line within ${timeoutMs} ms; output:\n${out}`)), timeoutMs);
    proc.stdout.on('data', (d) => {
      out += d;
      line += d;
      const nl = line.indexOf('\n');
      if (nl < 0) return;
      const first = line.slice(0, nl).trim();
      const m = /^listening on (http:\/\/127\.0\.0\.1:\d+)\/?$/.exec(first);
      clearTimeout(timer);
      if (m) resolve(m[1]); else reject(new Error(`unexpected first line from the server: '${first}'`));
      line = '\0';  // only the first line is parsed
    });
    proc.once('exit', (code, sig) => { clearTimeout(timer); reject(new Error(`server exited (${code ?? sig}) before listening; output:\n${out}`)); });
  });
  proc.stdout.on('data', () => {});  // keep draining so the server never blocks on a full pipe
  onFailureDump(async () => {
    const st = await fetch(`${url}/api/v1/state`).then((r) => r.json()).catch((e) => ({ error: e.message }));
    return `server state: mode ${st.mode} armed ${st.armed} estop ${st.estop} reasons ${JSON.stringify(st.reasons)} link ${JSON.stringify(st.link)}\nserver output:\n${out.slice(-3000)}`;
  });
  return { url, proc, output: () => out, stop };
}

// Launches chromium with a fresh profile; returns {browser, context}.
async function browserPrerequisites() {
  const pw = loadPlaywright();
  if (!pw) await skip(`playwright-core is not installed (run npm ci in ${WEB_ROOT})`);
  if (!fs.existsSync(path.join(WEB_ROOT, 'node_modules', 'three', 'build', 'three.module.js'))) await skip('three is not installed (npm ci in web/)');
  if (!fs.existsSync(CHROMIUM)) await skip(`chromium not found at ${CHROMIUM}`);
  return pw;
}

export async function launchBrowser() {
  const pw = await browserPrerequisites();
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'ik6r-e2e-profile-'));
  cleanups.push(() => fs.rmSync(profile, { recursive: true, force: true }));
  const context = await pw.chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM, args: CHROMIUM_ARGS, headless: true, viewport: { width: 1400, height: 900 }, timeout: 60000,
  });
  cleanups.push(() => context.close());
  return { context };
}

// Opens the page and records console errors and page errors.
export async function openPage(context, url) {
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()} ${r.failure() ? r.failure().errorText : ''}`));
  const pending = new Map();
  page.on('request', (r) => pending.set(r, Date.now()));
  page.on('requestfinished', (r) => pending.delete(r));
  page.on('requestfailed', (r) => pending.delete(r));
  try {
    await page.goto(url, { waitUntil: 'load', timeout: 90000 });
  } catch (e) {
    const now = Date.now();
    const open = [...pending].map(([r, t]) => `${r.url()} (${now - t} ms)`).join(', ');
    throw new Error(`${e.message}\nrequests still open: ${open || 'none'}`);
  }
  onFailureDump(async () => (page.isClosed() ? '' : `page events: ${await page.evaluate(() => document.getElementById('events').innerText)}`));
  return { page, errors };
}

// Polls fn (in node) until it returns a truthy value or the deadline passes.
export async function until(what, fn, timeoutMs = 10000, everyMs = 25) {
  const end = Date.now() + timeoutMs;
  let last;
  for (;;) {
    last = await fn();
    if (last) return last;
    if (Date.now() > end) throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}`);
    await new Promise((r) => setTimeout(r, everyMs));
  }
}

// A GET that a reused keep-alive socket closing under it does not fail: node's fetch reports
// that race as a TypeError ("fetch failed"), and a GET changes nothing, so it is tried again on
// a new connection (three tries in all); an HTTP error status is never retried.
export async function getJson(url) {
  for (let attempt = 1; ; ++attempt) {
    let res;
    try {
      res = await fetch(url);
    } catch (e) {
      if (attempt >= 3 || !(e instanceof TypeError)) throw e;
      await new Promise((r) => setTimeout(r, 50));
      continue;
    }
    if (!res.ok) throw new Error(`GET ${url}: HTTP ${res.status}`);
    return res.json();
  }
}

export async function postJson(url, body) {
  const res = await fetch(url, { method: 'POST', headers: { 'content-type': 'application/json' }, body: body === undefined ? undefined : JSON.stringify(body) });
  const text = await res.text();
  let json = null;
  try { json = JSON.parse(text); } catch { /* not JSON */ }
  return { status: res.status, json, text };
}

// Runs a test body with everything cleaned up afterwards; a thrown error fails with exit 1.
// What the page and the server said last, printed when a test fails.
const diagnostics = [];
export function onFailureDump(fn) { diagnostics.push(fn); }

export function run(name, body) {
  const started = Date.now();
  body().then(async () => {
    await cleanup();
    console.log(`PASS ${name} (${((Date.now() - started) / 1000).toFixed(1)} s)`);
    process.exit(0);
  }, async (e) => {
    console.error(`FAIL ${name}: ${e && e.stack ? e.stack : e}`);
    for (const fn of diagnostics) {
      try { console.error(await fn()); } catch (err) { console.error(`(diagnostics failed: ${err.message})`); }
    }
    await cleanup();
    process.exit(1);
  });
}

// Waits until the page has drawn the arm and holds an IK reply; on a timeout, says which
// part was missing. Generous: CI machines are shared and chromium starts slowly there.
export async function pageReady(page, timeoutMs = 60000) {
  try {
    await page.waitForFunction(() => window.ik6r && window.ik6r.page.arm && window.ik6r.page.ik && window.ik6r.page.state
      && document.getElementById('link-status').dataset.state === 'connected', null, { timeout: timeoutMs, polling: 50 });
  } catch (e) {
    const why = await page.evaluate(() => JSON.stringify({
      module: Boolean(window.ik6r), arm: Boolean(window.ik6r && window.ik6r.page.arm), ik: Boolean(window.ik6r && window.ik6r.page.ik),
      state: Boolean(window.ik6r && window.ik6r.page.state), link: document.getElementById('link-status').dataset.state,
      banner: document.getElementById('banner').textContent, events: document.getElementById('events').textContent,
      sent: window.ik6r ? window.ik6r.coalescer.seq : null,
    })).catch((err) => `page not readable: ${err.message}`);
    throw new Error(`page not ready after ${timeoutMs} ms: ${why}`);
  }
}

// Sets a target slider (SI value) the way a user's drag does: value, then an input event.
export async function setSlider(page, key, value) {
  await page.evaluate(([k, v]) => {
    const el = document.getElementById(`slider-${k}`);
    el.value = String(v);
    el.dispatchEvent(new Event('input', { bubbles: true }));
  }, [key, value]);
}

// Reasons for which the supervisor holds and disarms on its own (docs/safety.md section 1: hold,
// report, never resume by itself). On a loaded machine the mock board's link can miss its
// cycle deadline; an operator re-arms, and so do the tests, a bounded number of times.
const SELF_DISARM = ['LINK_LOST', 'MOTOR_FAULT'];
export function heldByLink(state) {
  return Boolean(state && !state.armed && !state.estop && Array.isArray(state.reasons) && state.reasons.some((r) => SELF_DISARM.includes(r)));
}

// The server holds and disarms on a lost link (loaded machines). Returns a step that, when
// the server has done so, re-arms and goes live again as an operator would, at most three
// times over the test (counting the arm clicks `armAndGoLive` needed at the start); true when
// it re-armed. It re-arms only once the page itself has seen the hold (its state stream lags
// REST).
export function rearmWhenHeld(page, serverUrl, armClicksAtStart) {
  let rearms = armClicksAtStart - 1;
  return async () => {
    const st = await getJson(`${serverUrl}/api/v1/state`);
    if (!heldByLink(st) || rearms >= 3) return false;
    rearms += 1;
    console.log(`the server held the arm (${st.reasons}); re-arming (${rearms})`);
    await page.waitForFunction(() => !window.ik6r.page.state.armed && !window.ik6r.page.live, null, { timeout: STEP_MS });
    await armAndGoLive(page);
    return true;
  };
}

// Back to preview and disarmed through the page's controls (the server may have held the arm
// on its own already), and waits until the page shows it.
export async function leaveLiveAndDisarm(page) {
  await page.evaluate(() => {
    const live = document.getElementById('live'), disarm = document.getElementById('disarm');
    if (live.checked) live.click();
    if (!disarm.disabled) disarm.click();
  });
  await page.waitForFunction(() => window.ik6r.page.state.armed === false && !window.ik6r.page.live, null, { timeout: STEP_MS });
}

// Takes control (if needed), arms and turns live on through the page's own controls. A
// loop on what the page shows, clicking only a control that is enabled in that same moment:
// the server may hold and re-arm between two looks, so no step assumes the previous one.
export async function armAndGoLive(page, { tries = 3 } = {}) {
  const deadline = Date.now() + STEP_MS * (tries + 1);
  let armClicks = 0;
  let lastArmClick = -Infinity;
  for (;;) {
    const now = Date.now();
    const act = await page.evaluate((mayArm) => {
      const p = window.ik6r.page;
      const el = (id) => document.getElementById(id);
      if (p.live) return 'live';
      if (!p.you) { if (!el('take-control').disabled) el('take-control').click(); return 'control'; }
      if (!p.state.armed) {
        if (mayArm && !el('arm').disabled) { el('arm').click(); return 'arm-clicked'; }
        return 'waiting-arm';
      }
      if (!el('live').disabled && !el('live').checked) { el('live').click(); return 'live-clicked'; }
      return 'waiting-live';
    }, now - lastArmClick > 1500 && armClicks < tries);
    if (act === 'live') return Math.max(1, armClicks);
    if (act === 'arm-clicked') { armClicks += 1; lastArmClick = now; }
    if (now > deadline) {
      const st = await page.evaluate(() => JSON.stringify({ mode: window.ik6r.page.state.mode, reasons: window.ik6r.page.state.reasons }));
      throw new Error(`could not arm and go live (${armClicks} arm clicks, last step ${act}, state ${st})`);
    }
    await new Promise((r) => setTimeout(r, 50));
  }
}

// Presses the mouse on the target gizmo (where the target projects into the view) and keeps it
// down; retried while the view is still settling. Returns the point pressed.
export async function grabGizmo(page) {
  for (let attempt = 0; attempt < 8; ++attempt) {
    const p = await page.evaluate(() => {
      const v = window.ik6r.view;
      v.render();
      const q = v.target.position.clone().project(v.camera);
      const r = v.renderer.domElement.getBoundingClientRect();
      return { x: r.left + (q.x + 1) / 2 * r.width, y: r.top + (1 - q.y) / 2 * r.height };
    });
    await page.mouse.move(p.x, p.y);
    await page.mouse.move(p.x + 1, p.y + 1);
    await page.mouse.down();
    if (await page.evaluate(() => window.ik6r.view.dragging)) return p;
    await page.mouse.up();
    await new Promise((r) => setTimeout(r, 200));
  }
  throw new Error('the gizmo drag did not engage');
}
