// A URDF with meshes, drawn. The test writes two STL boxes under a mesh root
// (package://kuka_kr6_support/... as the KUKA file in tests/urdf/fixtures names them) and
// starts the server with --arm that URDF and --mesh-root. At each viewport the page draws the
// meshes in place of the sticks, for the chosen arm, the measured outline and the ghosts, and
// each mesh frame of the chosen arm is where the server's POST /fk puts that joint frame.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { run, startServer, launchBrowser, screenshotDir, postJson, REPO, STEP_MS } from './lib/harness.mjs';
import { VIEWPORTS, openAt } from './lib/viewports.mjs';

// An ASCII STL of the box [x0,x1] x [y0,y1] x [z0,z1] (12 triangles, outward normals).
function boxStl([x0, x1], [y0, y1], [z0, z1]) {
  const v = (x, y, z) => `vertex ${x} ${y} ${z}`;
  const quads = [
    [[0, 0, -1], [[x0, y0, z0], [x0, y1, z0], [x1, y1, z0], [x1, y0, z0]]],
    [[0, 0, 1], [[x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]]],
    [[0, -1, 0], [[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]]],
    [[0, 1, 0], [[x0, y1, z0], [x0, y1, z1], [x1, y1, z1], [x1, y1, z0]]],
    [[-1, 0, 0], [[x0, y0, z0], [x0, y0, z1], [x0, y1, z1], [x0, y1, z0]]],
    [[1, 0, 0], [[x1, y0, z0], [x1, y1, z0], [x1, y1, z1], [x1, y0, z1]]],
  ];
  let s = 'solid box\n';
  for (const [n, [a, b, c, d]] of quads) {
    for (const t of [[a, b, c], [a, c, d]]) s += `facet normal ${n.join(' ')}\nouter loop\n${t.map((p) => v(...p)).join('\n')}\nendloop\nendfacet\n`;
  }
  return `${s}endsolid box\n`;
}

function quatToRows({ x, y, z, w }) {
  return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]];
}

run('URDF meshes on the page', async () => {
  const root = fs.mkdtempSync(path.join(os.tmpdir(), 'ik6r-meshes-'));
  const dir = path.join(root, 'kuka_kr6_support', 'meshes', 'kr6r700sixx', 'visual');
  fs.mkdirSync(dir, { recursive: true });
  fs.writeFileSync(path.join(dir, 'link_2.stl'), boxStl([0, 0.315], [-0.05, 0.05], [-0.05, 0.05]));  // the upper arm
  fs.writeFileSync(path.join(dir, 'link_6.stl'), boxStl([-10, 10], [-40, 40], [-40, 40]));          // the flange, in mm (scale 0.001)
  const urdf = path.join(REPO, 'tests', 'urdf', 'fixtures', 'kuka-kr6-r700.urdf');
  const server = await startServer({ extraArgs: ['--arm', urdf, '--mesh-root', root] });
  const robot = await (await fetch(`${server.url}/api/v1/robot`)).json();
  assert.deepEqual(robot.meshes.map((m) => [m.frame, m.url]), [
    [2, '/meshes/kuka_kr6_support/meshes/kr6r700sixx/visual/link_2.stl'],
    [6, '/meshes/kuka_kr6_support/meshes/kr6r700sixx/visual/link_6.stl'],
  ]);
  assert.equal((await fetch(`${server.url}/meshes/kuka_kr6_support/..%2F..%2Fetc/passwd`)).status, 404);
  const { context } = await launchBrowser();
  for (const vp of VIEWPORTS) {
    const { page, errors } = await openAt(context, `${server.url}/`, vp);
    await page.waitForFunction(() => window.ik6r.view.meshCount === 2 && window.ik6r.page.ik, null, { timeout: STEP_MS });
    await page.waitForFunction(() => document.getElementById('events').textContent.includes('2 of 2 meshes drawn'), null, { timeout: STEP_MS });
    const seen = await page.evaluate(() => {
      const v = window.ik6r.view, p = window.ik6r.page;
      v.render();
      const q = p.ik.solutions[p.chosen].joint_state.position;
      return {
        q,
        sticks: v.solid.sticksShown(),
        frames: v.solid.meshFrames.map((g) => Array.from(g.matrix.elements)),
        figures: [v.solid, v.measured, ...v.ghosts].map((f) => f.meshFrames ? f.meshFrames.reduce((n, g) => n + g.children.length, 0) : 0),
        measuredShown: v.measured.visible,
      };
    });
    assert.equal(seen.sticks, false, `${vp.name}: the sticks give way to the meshes`);
    assert.deepEqual(seen.figures, Array(10).fill(2), `${vp.name}: every figure draws both meshes`);
    const fk = (await postJson(`${server.url}/api/v1/fk`, { joint_state: { position: seen.q } })).json;
    for (const k of [2, 6]) {
      const e = seen.frames[k];  // column-major
      const want = fk.frames[k];
      const R = quatToRows(want.orientation);
      const got = { p: [e[12], e[13], e[14]], R: [[e[0], e[4], e[8]], [e[1], e[5], e[9]], [e[2], e[6], e[10]]] };
      ['x', 'y', 'z'].forEach((c, i) => assert.ok(Math.abs(got.p[i] - want.position[c]) < 1e-9, `${vp.name}: frame ${k} ${c} ${got.p[i]} vs ${want.position[c]}`));
      for (let i = 0; i < 3; ++i) for (let j = 0; j < 3; ++j) assert.ok(Math.abs(got.R[i][j] - R[i][j]) < 1e-9, `${vp.name}: frame ${k} R${i}${j}`);
    }
    await page.screenshot({ path: path.join(screenshotDir(), `urdf_mesh_${vp.name}.png`) });
    assert.deepEqual(errors, [], vp.name);
    await page.close();
  }
  fs.rmSync(root, { recursive: true, force: true });
});
