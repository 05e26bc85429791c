// The page's forward kinematics (web/js/kinematics.js, built from GET /robot) agrees with the
// server's POST /fk, flange pose and joint frames: the ghosts are where the solver says.
import assert from 'node:assert/strict';
import { run, startServer, getJson, postJson } from './lib/harness.mjs';
import { armFromRobot, forwardFrames, flangePose } from '../../web/js/kinematics.js';
import { quatAngle } from '../../web/js/pose.js';

run('page FK agrees with /fk', async () => {
  const server = await startServer({ browser: false });
  const robot = await getJson(`${server.url}/api/v1/robot`);
  const arm = armFromRobot(robot);
  let seed = 5;
  const rnd = () => { seed = (seed * 16807) % 2147483647; return seed / 2147483647; };
  for (let k = 0; k < 25; ++k) {
    const q = arm.limits.lower.map((lo, i) => {
      const hi = arm.limits.upper[i];
      return lo + (hi - lo) * rnd();
    });
    const r = await postJson(`${server.url}/api/v1/fk`, { joint_state: { name: arm.names, position: q } });
    assert.equal(r.status, 200, r.text);
    const mine = flangePose(arm, q);
    const theirs = r.json.pose;
    const dp = Math.hypot(mine.position.x - theirs.position.x, mine.position.y - theirs.position.y, mine.position.z - theirs.position.z);
    assert.ok(dp < 1e-9, `flange position differs by ${dp} m at q=${q}`);
    assert.ok(quatAngle(mine.orientation, theirs.orientation) < 1e-6, 'flange orientation differs');
    assert.equal(r.json.frames.length, 7, '/fk returns 7 frames');
    const { frames } = forwardFrames(arm, q);
    r.json.frames.forEach((f, i) => {
      const d = Math.hypot(frames[i].p[0] - f.position.x, frames[i].p[1] - f.position.y, frames[i].p[2] - f.position.z);
      assert.ok(d < 1e-9, `frame ${i} origin differs by ${d} m`);
    });
  }
});
