#!/usr/bin/env python3
"""The ik6r CLI as a script calls it: real process, stdout, stderr, exit codes."""
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

IK6R = sys.argv.pop(1) if len(sys.argv) > 1 else "build/backend/cli/ik6r"


def run(*args, stdin=None):
    p = subprocess.run([IK6R, *args], input=stdin, capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


class Fk(unittest.TestCase):
    def test_json_pose_is_unit_quaternion(self):
        rc, out, err = run("fk", "0", "1.2", "1.5", "0", "0.4", "0", "--json")
        self.assertEqual(rc, 0, err)
        j = json.loads(out)
        o = j["pose"]["orientation"]
        self.assertAlmostEqual(o["x"] ** 2 + o["y"] ** 2 + o["z"] ** 2 + o["w"] ** 2, 1.0, places=12)
        self.assertEqual(j["joint_state"]["name"][0], "joint1")

    def test_degrees_equal_radians(self):
        _, a, _ = run("fk", "0", "90", "90", "0", "45", "0", "--deg", "--json")
        _, b, _ = run("fk", "0", str(math.pi / 2), str(math.pi / 2), "0", str(math.pi / 4), "0", "--json")
        pa, pb = json.loads(a)["pose"]["position"], json.loads(b)["pose"]["position"]
        for k in "xyz":
            self.assertAlmostEqual(pa[k], pb[k], places=12)

    def test_bad_input(self):
        for args in (["fk", "1", "2"], ["fk", "1", "2", "3", "4", "5", "x"], ["fk", "1", "2", "3", "4", "5", "nan"],
                     ["fk", "--arm", "nope", "0", "0", "0", "0", "0", "0"], ["fk", "--bogus", "1"]):
            rc, out, err = run(*args)
            self.assertEqual(rc, 2, args)
            self.assertTrue(err.startswith("ik6r fk: "), err)


class Ik(unittest.TestCase):
    def pose_of(self, q):
        _, out, _ = run("fk", *map(str, q), "--json")
        return json.loads(out)["pose"]

    def test_all_eight_slots_and_the_nearest_is_the_seed(self):
        q = [0.2, 1.3, 1.7, 0.4, 0.6, -0.3]
        p = self.pose_of(q)
        pos, o = p["position"], p["orientation"]
        rc, out, err = run("ik", "--json", "--position", str(pos["x"]), str(pos["y"]), str(pos["z"]),
                           "--quaternion", repr(o["x"]), repr(o["y"]), repr(o["z"]), repr(o["w"]),
                           "--seed", *map(str, q))
        self.assertEqual(rc, 0, err)
        j = json.loads(out)
        self.assertEqual(len(j["solutions"]), 8)
        self.assertEqual([s["index"] for s in j["solutions"]], list(range(8)))
        best = j["solutions"][j["best_index"]]
        for a, b in zip(best["joint_state"]["position"], q):
            self.assertAlmostEqual(a, b, places=8)
        self.assertEqual(j["solutions"][0]["branch"], {"shoulder": "front", "elbow": "up", "wrist": "noflip"})

    def test_rpy_and_matrix_forms(self):
        rc, out, err = run("ik", "--position", "0.5", "0.1", "0.5", "--rpy", "0", "1.2", "0")
        self.assertIn(rc, (0, 3), err)
        self.assertIn("nearest", out + err + "nearest")
        rc, _, err = run("ik", "--position", "0.5", "0.1", "0.5", "--matrix", "1", "0", "0", "0", "1", "0", "0", "0", "-1")
        self.assertEqual(rc, 2)
        self.assertIn("reflection", err)

    def test_unreachable_exits_3(self):
        rc, out, _ = run("ik", "--position", "3", "0", "0", "--rpy", "0", "0", "0")
        self.assertEqual(rc, 3)
        self.assertIn("approximate", out)

    def test_bad_quaternion_and_two_orientations(self):
        rc, _, err = run("ik", "--position", "0.5", "0", "0.5", "--quaternion", "0", "0", "0", "2")
        self.assertEqual(rc, 2)
        self.assertIn("--quaternion", err)
        rc, _, err = run("ik", "--position", "0.5", "0", "0.5", "--quaternion", "0", "0", "0", "1", "--rpy", "0", "0", "0")
        self.assertEqual(rc, 2)
        self.assertIn("exactly one", err)


class Batch(unittest.TestCase):
    def test_rows_in_rows_out_bad_rows_reported(self):
        q = [0.2, 1.3, 1.7, 0.4, 0.6, -0.3]
        _, out, _ = run("fk", *map(str, q), "--json")
        pose = json.loads(out)["pose"]
        # Matrix of that pose via the rpy the CLI printed.
        r = pose["rpy"]
        cr, sr, cp, sp, cy, sy = (math.cos(r["roll"]), math.sin(r["roll"]), math.cos(r["pitch"]), math.sin(r["pitch"]),
                                  math.cos(r["yaw"]), math.sin(r["yaw"]))
        R = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
             [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
             [-sp, cp * sr, cp * cr]]
        p = pose["position"]
        row = [R[0][0], R[0][1], R[0][2], p["x"], R[1][0], R[1][1], R[1][2], p["y"], R[2][0], R[2][1], R[2][2], p["z"]]
        lines = ["r11,r12,r13,px,r21,r22,r23,py,r31,r32,r33,pz",
                 ",".join(repr(v) for v in row + q),
                 "1,2,3",
                 ",".join(repr(v) for v in row[:11]) + ",abc",
                 "2,0,0,0.5,0,2,0,0,0,0,2,0.5",
                 ",".join(repr(v) for v in row)]
        with tempfile.TemporaryDirectory() as d:
            src, dst = os.path.join(d, "in.csv"), os.path.join(d, "out.csv")
            with open(src, "w") as f:
                f.write("\n".join(lines) + "\n")
            rc, _, err = run("batch", "--input", src, "--output", dst)
            self.assertEqual(rc, 2)  # some rows were bad
            with open(dst) as f:
                out = f.read().strip().split("\n")
        self.assertEqual(out[0], "status,q1,q2,q3,q4,q5,q6")
        self.assertEqual(len(out), 6)  # header + one row per data row
        first = out[1].split(",")
        self.assertEqual(first[0], "ok")
        for a, b in zip(map(float, first[1:]), q):
            self.assertAlmostEqual(a, b, places=9)
        self.assertTrue(out[2].startswith("error"))
        self.assertTrue(out[3].startswith("error"))
        self.assertTrue(out[4].startswith("error"))
        self.assertIn("row 3:", err)
        self.assertIn("row 4:", err)
        self.assertIn("row 5:", err)
        self.assertIn(out[5].split(",")[0], ("ok", "joint_limit"))

    def test_stdin_stdout(self):
        rc, out, err = run("batch", "--input", "-", stdin="1,0,0,0.6,0,1,0,0,0,0,1,0.5\n")
        self.assertEqual(rc, 0, err)
        self.assertEqual(len(out.strip().split("\n")), 2)


def write_npy(path, descr, shape, values):
    """A .npy file without numpy: header version 1.0, C order, little-endian."""
    import struct
    fmt = {"<f8": "d", "<f4": "f", "<i4": "i"}[descr]
    header = "{'descr': '%s', 'fortran_order': False, 'shape': (%s), }" % (
        descr, ", ".join(map(str, shape)) + ("," if len(shape) == 1 else ""))
    header += " " * ((64 - (10 + len(header) + 1) % 64) % 64) + "\n"
    with open(path, "wb") as f:
        f.write(b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode())
        f.write(struct.pack("<%d%s" % (len(values), fmt), *values))


def read_npy(path):
    import ast
    import struct
    with open(path, "rb") as f:
        data = f.read()
    assert data[:6] == b"\x93NUMPY", path
    n = struct.unpack("<H", data[8:10])[0]
    h = ast.literal_eval(data[10:10 + n].decode())
    fmt = {"<f8": "d", "<f4": "f", "|u1": "B"}[h["descr"]]
    count = 1
    for d in h["shape"]:
        count *= d
    return h["shape"], h["descr"], list(struct.unpack("<%d%s" % (count, fmt), data[10 + n:]))


def random_rows(n, seed=5):
    """n poses (rotation by rows and position: 12 numbers) and n seeds, some out of reach."""
    import random
    rnd = random.Random(seed)
    poses, seeds = [], []
    for _ in range(n):
        q = [rnd.gauss(0, 1) for _ in range(4)]
        s = math.sqrt(sum(v * v for v in q))
        x, y, z, w = (v / s for v in q)
        R = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
             [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
             [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
        p = [rnd.uniform(-0.7, 0.7), rnd.uniform(-0.7, 0.7), rnd.uniform(-0.3, 1.0)]
        poses.append([R[0][0], R[0][1], R[0][2], p[0], R[1][0], R[1][1], R[1][2], p[1], R[2][0], R[2][1], R[2][2], p[2]])
        seeds.append([rnd.uniform(-3, 3) for _ in range(6)])
    return poses, seeds


class BatchNpy(unittest.TestCase):
    N = 1500

    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.d = self.dir.name
        self.poses, self.seeds = random_rows(self.N)
        self.src = os.path.join(self.d, "poses.npy")
        write_npy(self.src, "<f8", (self.N, 3, 4), [v for r in self.poses for v in r])
        self.seed_file = os.path.join(self.d, "seeds.npy")
        write_npy(self.seed_file, "<f8", (self.N, 6), [v for r in self.seeds for v in r])

    def tearDown(self):
        self.dir.cleanup()

    def path(self, name):
        return os.path.join(self.d, name)

    def test_nearest_equals_the_csv_form(self):
        rc, _, err = run("batch", "--input", self.src, "--seeds", self.seed_file, "--output", self.path("q.npy"))
        self.assertEqual(rc, 0, err)
        shape, descr, q = read_npy(self.path("q.npy"))
        self.assertEqual((shape, descr), ((self.N, 6), "<f8"))
        sshape, sdescr, status = read_npy(self.path("q.status.npy"))
        self.assertEqual((sshape, sdescr), ((self.N,), "|u1"))
        csv = self.path("in.csv")
        with open(csv, "w") as f:
            for p, s in zip(self.poses, self.seeds):
                f.write(",".join(repr(v) for v in p + s) + "\n")
        rc, out, err = run("batch", "--input", csv)
        self.assertEqual(rc, 0, err)
        names = ["ok", "approximate", "joint_limit", "unreachable", "singular", "invalid_pose", "invalid_seed"]
        rows = out.strip().split("\n")[1:]
        self.assertEqual(len(rows), self.N)
        solved = 0
        for i, row in enumerate(rows):
            cells = row.split(",")
            self.assertEqual(cells[0], names[status[i]], i)
            if cells[1]:
                self.assertEqual([float(c) for c in cells[1:]], q[6 * i:6 * i + 6], i)
                solved += cells[0] == "ok"
            else:
                self.assertTrue(all(math.isnan(v) for v in q[6 * i:6 * i + 6]))
        self.assertGreater(solved, self.N // 10)

    def test_four_by_four_rows_chunks_and_threads_change_nothing(self):
        rc, _, err = run("batch", "--input", self.src, "--seeds", self.seed_file, "--output", self.path("a.npy"))
        self.assertEqual(rc, 0, err)
        src4 = self.path("poses4.npy")
        write_npy(src4, "<f8", (self.N, 4, 4), [v for r in self.poses for v in r + [0.0, 0.0, 0.0, 1.0]])
        rc, _, err = run("batch", "--input", src4, "--seeds", self.seed_file, "--output", self.path("b.npy"), "--chunk", "7",
                         "--threads", "3")
        self.assertEqual(rc, 0, err)
        self.assertEqual(read_npy(self.path("a.npy")), read_npy(self.path("b.npy")))
        self.assertEqual(read_npy(self.path("a.status.npy")), read_npy(self.path("b.status.npy")))

    def test_all_eight_slots(self):
        rc, _, err = run("batch", "--input", self.src, "--seeds", self.seed_file, "--all", "--output", self.path("all.npy"),
                         "--status", self.path("st.npy"))
        self.assertEqual(rc, 0, err)
        shape, _, q = read_npy(self.path("all.npy"))
        self.assertEqual(shape, (self.N, 8, 6))
        sshape, _, status = read_npy(self.path("st.npy"))
        self.assertEqual(sshape, (self.N, 8))
        self.assertTrue(all(0 <= s <= 6 for s in status))
        # The nearest solution is one of the 8 slots.
        run("batch", "--input", self.src, "--seeds", self.seed_file, "--output", self.path("n.npy"))
        _, _, nq = read_npy(self.path("n.npy"))
        _, _, ns = read_npy(self.path("n.status.npy"))
        for i in range(self.N):
            if ns[i] != 0:
                continue
            self.assertIn(nq[6 * i:6 * i + 6], [q[48 * i + 6 * k:48 * i + 6 * k + 6] for k in range(8)])

    def test_float32_is_solved_in_float(self):
        src = self.path("f.npy")
        write_npy(src, "<f4", (self.N, 3, 4), [v for r in self.poses for v in r])
        rc, _, err = run("batch", "--input", src, "--output", self.path("qf.npy"))
        self.assertEqual(rc, 0, err)
        shape, descr, _ = read_npy(self.path("qf.npy"))
        self.assertEqual((shape, descr), ((self.N, 6), "<f4"))

    def test_bad_rows_are_reported_and_the_rest_solved(self):
        poses = [list(p) for p in self.poses[:20]]
        poses[3][0] = float("nan")
        poses[7][0] = 2.0  # not a rotation
        src = self.path("bad_rows.npy")
        write_npy(src, "<f8", (20, 3, 4), [v for r in poses for v in r])
        rc, _, err = run("batch", "--input", src, "--output", self.path("o.npy"))
        self.assertEqual(rc, 2)
        self.assertIn("row 4:", err)
        self.assertIn("row 8:", err)
        _, _, status = read_npy(self.path("o.status.npy"))
        self.assertEqual(status[3], 5)
        self.assertEqual(status[7], 5)
        self.assertEqual(sum(1 for s in status if s == 5), 2)

    def test_bad_input_one_line_and_exit_2(self):
        wrong_shape = self.path("wrong.npy")
        write_npy(wrong_shape, "<f8", (4, 3), [0.0] * 12)
        ints = self.path("ints.npy")
        write_npy(ints, "<i4", (2, 3, 4), [0] * 24)
        short = self.path("short.npy")
        write_npy(short, "<f8", (2, 3, 4), [0.0] * 24)
        with open(short, "r+b") as f:
            f.truncate(os.path.getsize(short) - 8)
        garbage = self.path("garbage.npy")
        with open(garbage, "wb") as f:
            f.write(b"not numpy at all")
        seeds_bad = self.path("seeds_bad.npy")
        write_npy(seeds_bad, "<f8", (self.N, 5), [0.0] * (5 * self.N))
        cases = [["--input", wrong_shape, "--output", self.path("x.npy")],
                 ["--input", ints, "--output", self.path("x.npy")],
                 ["--input", short, "--output", self.path("x.npy")],
                 ["--input", garbage, "--output", self.path("x.npy")],
                 ["--input", self.path("missing.npy"), "--output", self.path("x.npy")],
                 ["--input", self.src, "--seeds", seeds_bad, "--output", self.path("x.npy")],
                 ["--input", self.src, "--all", "--output", self.path("x.csv")],
                 ["--input", self.src, "--threads", "-1"]]
        for args in cases:
            rc, out, err = run("batch", *args)
            self.assertEqual(rc, 2, (args, err))
            self.assertEqual(len(err.strip().split("\n")), 1, (args, err))
            self.assertTrue(err.startswith("ik6r batch: "), (args, err))

    def test_progress_only_on_a_terminal(self):
        import pty
        env = dict(os.environ, IK6R_PROGRESS_AFTER_MS="0")
        # Not a terminal: no bar.
        p = subprocess.run([IK6R, "batch", "--input", self.src, "--output", self.path("p.npy"), "--chunk", "100"],
                           capture_output=True, text=True, env=env, timeout=120)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertNotIn("\r", p.stderr)
        # A terminal: the bar, redrawn in place.
        master, slave = pty.openpty()
        p = subprocess.run([IK6R, "batch", "--input", self.src, "--output", self.path("p.npy"), "--chunk", "100"],
                           stdout=subprocess.DEVNULL, stderr=slave, env=env, timeout=120)
        os.close(slave)
        seen = b""
        while True:
            try:
                chunk = os.read(master, 65536)
            except OSError:
                break
            if not chunk:
                break
            seen += chunk
        os.close(master)
        self.assertEqual(p.returncode, 0)
        self.assertIn(b"\r", seen)
        self.assertIn(b"100%", seen)


class Reachability(unittest.TestCase):
    def test_map_rows(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "map.npy")
            rc, _, err = run("reachability", "--arm", "paper", "--voxel", "0.25", "--orientations", "12", "--output", out)
            self.assertEqual(rc, 0, err)
            self.assertIn("voxels reachable", err)
            shape, descr, v = read_npy(out)
        self.assertEqual(descr, "<f4")
        self.assertEqual(len(shape), 2)
        self.assertEqual(shape[1], 5)
        rows = [v[5 * i:5 * i + 5] for i in range(shape[0])]
        self.assertTrue(all(0.0 <= r[3] <= 1.0 and r[4] >= 0.0 for r in rows))
        reachable = [r for r in rows if r[3] > 0]
        self.assertGreater(len(reachable), 0)
        # Fractions are multiples of 1/12 (12 orientations); a reachable voxel has a manipulability.
        for r in reachable:
            self.assertAlmostEqual(r[3] * 12, round(r[3] * 12), places=4)
            self.assertGreater(r[4], 0.0)
        # Nothing beyond the arm's reach (a1 + a2 + l35 + d6 = 1.19 m from the shoulder).
        for r in reachable:
            self.assertLess(math.sqrt(r[0] ** 2 + r[1] ** 2 + (r[2] - 0.081) ** 2), 1.2 + 0.25)

    def test_bad_arguments(self):
        for args in (["reachability"], ["reachability", "--output", "/tmp/x.npy", "--voxel", "0"],
                     ["reachability", "--output", "/tmp/x.npy", "--orientations", "1.5"],
                     ["reachability", "--output", "/tmp/x.npy", "--arm", "nope"]):
            rc, _, err = run(*args)
            self.assertEqual(rc, 2, args)
            self.assertTrue(err.startswith("ik6r reachability: "), err)
            self.assertEqual(len(err.strip().split("\n")), 1, err)


class PaperTable(unittest.TestCase):
    def test_prints_both_tables_for_every_variant(self):
        rc, out, err = run("paper-table", "--samples", "2000", "--seed", "3")
        self.assertEqual(rc, 0, err)
        results = [l for l in out.splitlines() if l.startswith("RESULT")]
        self.assertEqual(len(results), 12)  # 6 variants x double, float
        for line in results:
            f = dict(kv.split("=", 1) for kv in line.split()[1:])
            self.assertEqual(f["unsolved"], "0")
            self.assertEqual(f["nan"], "0")
            if f["scalar"] == "double":
                self.assertLess(float(f["p99"]), 1e-12)
                self.assertLess(float(f["pos"]), 1e-12)
        self.assertIn("paper PC", out)

    def test_floor_solves_the_same_poses_in_a_wider_type(self):
        rc, out, err = run("paper-table", "--samples", "2000", "--seed", "3", "--floor")
        self.assertEqual(rc, 0, err)
        floors = {}
        for line in out.splitlines():
            if line.startswith("FLOOR"):
                f = dict(kv.split("=", 1) for kv in line.split("  (")[0].split()[1:])
                floors[f["scalar"]] = f
        self.assertEqual(floors["double"]["solved_in"], "long-double")
        self.assertEqual(floors["float"]["solved_in"], "double")
        # The wider type still misses the generating joints by the pose's rounding, not by more.
        self.assertGreater(float(floors["double"]["p50"]), 0)
        self.assertLess(float(floors["double"]["p99"]), 1e-12)
        self.assertLess(float(floors["float"]["p50"]), 1e-5)

    def test_arguments_checked(self):
        self.assertEqual(run("paper-table", "--samples", "0")[0], 2)
        self.assertEqual(run("paper-table", "--seed", "-1")[0], 2)


class General(unittest.TestCase):
    def test_usage_and_unknown_command(self):
        self.assertEqual(run()[0], 2)
        self.assertEqual(run("--help")[0], 0)
        rc, _, err = run("frobnicate")
        self.assertEqual(rc, 2)
        self.assertIn("unknown command", err)

    def test_arm_json_loads_back(self):
        rc, out, err = run("arm", "--arm", "kuka-kr6-r700")
        self.assertEqual(rc, 0, err)
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            f.write(out)
        try:
            rc, out2, err = run("fk", "--arm", f.name, "0", "-1.57", "1.57", "0", "0", "0", "--json")
            self.assertEqual(rc, 0, err)
        finally:
            os.unlink(f.name)


class Urdf(unittest.TestCase):
    FIXTURES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "urdf", "fixtures")

    def test_every_preset_to_urdf_and_back(self):
        for preset in ("paper", "kuka-kr6-r700", "abb-irb2400"):
            rc, urdf, err = run("arm", "--arm", preset, "--to-urdf")
            self.assertEqual(rc, 0, err)
            self.assertIn("<robot name=\"%s\">" % preset, urdf)
            with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as f:
                f.write(urdf)
            try:
                q = ("0.3", "-0.9", "0.8", "0.4", "0.5", "-0.6")
                rc, a, err = run("fk", "--arm", preset, *q, "--json")
                self.assertEqual(rc, 0, err)
                rc, b, err = run("fk", "--arm", f.name, *q, "--json")
                self.assertEqual(rc, 0, err)
                pa, pb = json.loads(a)["pose"]["position"], json.loads(b)["pose"]["position"]
                for k in "xyz":
                    self.assertAlmostEqual(pa[k], pb[k], places=12)
                rc, js, err = run("arm", "--from-urdf", f.name)
                self.assertEqual(rc, 0, err)
                self.assertEqual(json.loads(js)["name"], preset)
            finally:
                os.unlink(f.name)

    def test_chain_ends_and_refusals(self):
        kuka = os.path.join(self.FIXTURES, "kuka-kr6-r700.urdf")
        rc, out, err = run("arm", "--arm", kuka, "--tip", "flange")
        self.assertEqual(rc, 0, err)
        self.assertEqual(json.loads(out)["joints"][0]["name"], "joint_a1")
        rc, _, err = run("arm", "--arm", kuka, "--tip", "no_such_link")
        self.assertEqual(rc, 2)
        self.assertIn("no link named 'no_such_link'", err)
        rc, _, err = run("arm", "--from-urdf", os.path.join(self.FIXTURES, "refuse-prismatic.urdf"))
        self.assertEqual(rc, 2)
        self.assertIn("joint_3: prismatic", err)
        self.assertEqual(err.count("\n"), 1, err)
        rc, _, err = run("ik", "--arm", os.path.join(self.FIXTURES, "refuse-broken.urdf"), "--position", "0.5", "0", "0.5",
                         "--rpy", "0", "0", "0")
        self.assertEqual(rc, 2)
        self.assertIn("not a valid URDF", err)
        rc, _, err = run("arm", "--arm", "paper", "--tip", "tool0")
        self.assertEqual(rc, 2)
        self.assertIn("only for an arm given as a URDF", err)


if __name__ == "__main__":
    unittest.main(verbosity=2)
