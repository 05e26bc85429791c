// The reachability map on the page: the reach button fetches GET /api/v1/reachability (202 with
// the progress while the server computes it, then the map) and draws the slice of it through
// the target, each reachable voxel of the target's layer a square coloured by the fraction of
// orientations solved, with a legend; pressed again, it hides. At each viewport; the slice is
// checked against the REST answer, and follows the target to another height.
import assert from 'node:assert/strict';
import { run, startServer, launchBrowser, until, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, openAt, inViewport, shot } from './lib/viewports.mjs';

run('reachability map', async () => {
  const server = await startServer();
  let map = null;
  await until('the map is computed', async () => {
    const r = await fetch(`${server.url}/api/v1/reachability`);
    const body = await r.json();
    if (r.status === 202) { assert.equal(body.state, 'computing'); return false; }
    assert.equal(r.status, 200);
    map = body;
    return true;
  }, STEP_MS * 3, 250);
  assert.equal(map.orientations, 200);
  assert.equal(map.voxel, 0.05);
  assert.ok(map.points.length > 1000, `${map.points.length} reachable voxels`);
  for (const p of map.points) assert.ok(p.length === 5 && p[3] > 0 && p[3] <= 1 && p[4] >= 0, JSON.stringify(p));
  // Near the base and far outside the reach nothing; the middle of the workspace mostly.
  const near = (x, y, z) => map.points.find((p) => Math.hypot(p[0] - x, p[1] - y, p[2] - z) < 0.03);
  assert.equal(near(3, 0, 0), undefined);
  assert.ok(near(0.525, -0.025, 0.531) || near(0.575, 0.025, 0.581), 'a voxel in the middle of the reach');
  const { context } = await launchBrowser();
  for (const vp of VIEWPORTS) {
    const { page, errors } = await openAt(context, `${server.url}/`, vp);
    await page.click('#reach-toggle');
    await page.waitForFunction(() => window.ik6r.view.reach && window.ik6r.view.reach.visible, null, { timeout: STEP_MS });
    const seen = await page.evaluate(() => {
      const v = window.ik6r.view;
      const r = document.getElementById('reach-legend').getBoundingClientRect().toJSON();
      const z = v.target.position.z;
      return { n: v.reach.geometry.drawRange.count, z, voxel: v.reachVoxel, legend: document.getElementById('reach-legend').textContent, r, vw: innerWidth, vh: innerHeight,
        pressed: document.getElementById('reach-toggle').getAttribute('aria-pressed') };
    });
    const layer = map.points.filter((p) => Math.abs(p[2] - seen.z) <= map.voxel / 2).length;
    assert.ok(layer > 10, `${vp.name}: ${layer} voxels at the target's height`);
    assert.equal(seen.n, layer, vp.name);
    assert.match(seen.legend, /reachability at the target's height \([0-9]+ voxels of 50(\.0)? mm in all\).*of 200 orientations/, vp.name);
    assert.ok(inViewport(seen.r, seen.vw, seen.vh), `${vp.name}: the legend is on screen ${JSON.stringify(seen.r)}`);
    assert.equal(seen.pressed, 'true');
    await page.evaluate(() => window.ik6r.view.render());
    await shot(page, `reachability_${vp.name}`);
    // The target 0.3 m lower: the slice follows.
    const lower = await page.evaluate(() => { const v = window.ik6r.view; v.target.position.z -= 0.3; v.render(); return { n: v.reach.geometry.drawRange.count, z: v.target.position.z }; });
    assert.equal(lower.n, map.points.filter((p) => Math.abs(p[2] - lower.z) <= map.voxel / 2).length, vp.name);
    await page.click('#reach-toggle');
    assert.equal(await page.evaluate(() => window.ik6r.view.reach.visible || !document.getElementById('reach-legend').hidden), false, vp.name);
    assert.deepEqual(errors, [], vp.name);
    await page.close();
  }
});
