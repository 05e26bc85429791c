"""`ik6r remote` against the real server: the calls, their JSON output and exit codes."""
import json
import os
import re
import subprocess
import unittest

from harness import ServerTestCase

CLI = os.environ.get("IK6R_CLI", "")


@unittest.skipUnless(CLI, "IK6R_CLI not set")
class RemoteCli(ServerTestCase):

    def run_cli(self, *args):
        p = subprocess.run([CLI, "remote", *args, "--url", self.server.base], capture_output=True, text=True, timeout=60)
        return p.returncode, (json.loads(p.stdout) if p.stdout.strip() else None), p.stderr

    def test_ik_fk_state(self):
        rc, ik, _ = self.run_cli("ik", "--position", "0.6", "0.1", "0.4", "--quaternion", "0", "0.7071068", "0", "0.7071068",
                                 "--seed", "0", "1.2", "1.5", "0", "0.4", "0", "--variant", "implicit-2")
        self.assertEqual(rc, 0)
        self.assertEqual(ik["error_code"]["name"], "SUCCESS")
        q = ik["solutions"][ik["best_index"]]["joint_state"]["position"]
        rc, fk, _ = self.run_cli("fk", *[repr(v) for v in q])
        self.assertEqual(rc, 0)
        self.assertAlmostEqual(fk["pose"]["position"]["x"], 0.6, places=9)
        rc, st, _ = self.run_cli("state")
        self.assertEqual((rc, st["mode"]), (0, "disarmed"))

    def test_exit_codes(self):
        rc, ik, _ = self.run_cli("ik", "--position", "3", "0", "0", "--rpy", "0", "0", "0")
        self.assertEqual(rc, 3)
        self.assertEqual(ik["error_code"]["name"], "NO_IK_SOLUTION")
        rc, _, err = self.run_cli("fk", "1", "2")
        self.assertEqual(rc, 2)
        rc, reply, _ = self.run_cli("ik", "--position", "0.6", "0.1", "0.4", "--quaternion", "0", "0", "0", "2")
        self.assertEqual(rc, 2)
        self.assertEqual(reply["error"]["field"], "pose.orientation")
        rc, reply, err = self.run_cli("move", "--joints", "0", "1", "1", "0", "0", "0")
        self.assertEqual(rc, 1)  # --serial none: disarmed, cannot be armed
        self.assertEqual(reply["error_code"]["name"], "CONTROL_FAILED")
        lease = re.search(r"control lease ([0-9a-f]{32})", err).group(1)
        rc, reply, _ = self.run_cli("estop")
        self.assertEqual((rc, reply), (0, {"estop": True}))
        # Control is held under the lease: another call without it cannot act as the holder.
        rc, reply, _ = self.run_cli("estop", "--reset")
        self.assertEqual(rc, 1)
        self.assertIn("lease", reply["error_code"]["message"])
        rc, reply, _ = self.run_cli("estop", "--reset", "--lease", lease)
        self.assertEqual((rc, reply), (0, {"estop": False}))
        rc, reply, _ = self.run_cli("release", "--lease", lease)
        self.assertEqual((rc, reply), (0, {"owner": None, "you": False}))
        p = subprocess.run([CLI, "remote", "state", "--url", "http://127.0.0.1:1"], capture_output=True, text=True, timeout=60)
        self.assertEqual(p.returncode, 1)


if __name__ == "__main__":
    unittest.main()
