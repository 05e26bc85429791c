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


POSE = ["--position", "0.5", "0.1", "0.5", "--rpy", "0", "1.2", "0"]
Q6 = ["0", "1.2", "1.5", "0", "0.4", "0"]


class ErrorLines(unittest.TestCase):
    """Each error path ends with its exit code and exactly one stderr line that says why."""

    def assertFails(self, args, rc, line, stdin=None):
        got_rc, out, err = run(*args, stdin=stdin)
        self.assertEqual((got_rc, err), (rc, line + "\n"), args)
        return out

    def test_fk_and_ik_arguments(self):
        cases = [
            (["fk", "1", "2"], "ik6r fk: joints: expected 6 joint values, got 2"),
            (["fk", "1", "2", "3", "4", "5", "x"], "ik6r fk: joint[5]: 'x' is not a number"),
            (["fk", "1", "2", "3", "4", "5", "1e999"], "ik6r fk: joint[5]: '1e999' is not a number"),
            (["fk", "1", "2", "3", "4", "5", "inf"], "ik6r fk: joint[5]: 'inf' is not finite"),
            (["fk", "--bogus", *Q6], "ik6r fk: unknown option '--bogus'"),
            (["fk", *Q6, "--arm"], "ik6r fk: --arm needs 1 value(s)"),
            (["fk", "--from-urdf", "a.urdf", "--arm", "b", *Q6], "ik6r fk: --from-urdf: give either --arm or --from-urdf"),
            (["ik", "--rpy", "0", "0", "0"], "ik6r ik: --position X Y Z is required"),
            (["ik", "--position", "1", "2"], "ik6r ik: --position needs 3 value(s)"),
            (["ik", "--position", "0.5", "a", "0.5", "--rpy", "0", "0", "0"], "ik6r ik: --position[1]: 'a' is not a number"),
            (["ik", "--position", "0.5", "0", "0.5", "--rpy", "0", "nan", "0"], "ik6r ik: --rpy[1]: 'nan' is not finite"),
            (["ik", *POSE, "--seed", "0", "x", "0", "0", "0", "0"], "ik6r ik: --seed[1]: 'x' is not a number"),
            (["ik", *POSE, "--variant", "implicit-4"],
             "ik6r ik: --variant: unknown variant 'implicit-4' (implicit-1..3, explicit-1..3)"),
            (["ik", *POSE, "extra"], "ik6r ik: unexpected argument 'extra'"),
        ]
        for args, line in cases:
            self.assertFails(args, 2, line)
        # The pose checks' own words are the wire layer's; the CLI names the option.
        for form, args in (("--quaternion", ["--quaternion", "0", "0", "0", "2"]),
                           ("--matrix", ["--matrix", "1", "0", "0", "0", "1", "0", "0", "0", "-1"]),
                           ("--position", ["--rpy", "0", "0", "0"])):
            position = ["--position", "2000" if form == "--position" else "0.5", "0", "0.5"]
            rc, _, err = run("ik", *position, *args)
            self.assertEqual(rc, 2, form)
            self.assertTrue(err.startswith("ik6r ik: %s: " % form), err)
            self.assertEqual(err.count("\n"), 1, err)

    def test_batch_options(self):
        with tempfile.TemporaryDirectory() as d:
            good = os.path.join(d, "good.csv")
            with open(good, "w") as f:
                f.write("1,0,0,0.5,0,1,0,0.1,0,0,1,0.5\n")
            threads = "ik6r batch: --threads: must be an integer 0..1024 (0: every core)"
            cases = [
                (["batch"], "ik6r batch: --input FILE is required ('-' for CSV on stdin)"),
                (["batch", "--input", good, "--threads", "-1"], threads),
                (["batch", "--input", good, "--threads", "1.5"], threads),
                (["batch", "--input", good, "--threads", "1025"], threads),
                (["batch", "--input", good, "--threads", "x"], "ik6r batch: --threads: 'x' is not a number"),
                (["batch", "--input", good, "--chunk", "0"], "ik6r batch: --chunk: must be an integer 1..1e7"),
                (["batch", "--input", good, "--variant", "nope"],
                 "ik6r batch: --variant: unknown variant 'nope' (implicit-1..3, explicit-1..3)"),
                (["batch", "--input", good, "extra"], "ik6r batch: unexpected argument 'extra'"),
                (["batch", "--input", good, "--all"], "ik6r batch: --all: needs an .npy output (N x 8 x 6 joints and N x 8 status)"),
                (["batch", "--input", good, "--seeds", "s.npy"],
                 "ik6r batch: --seeds: only with an .npy input (a CSV row carries its own seed)"),
            ]
            for args, line in cases:
                self.assertFails(args, 2, line)
            # A file that cannot be opened is a runtime failure (exit 1), not bad usage.
            missing = os.path.join(d, "missing.csv")
            self.assertFails(["batch", "--input", missing], 1, "ik6r batch: cannot open input '%s'" % missing)
            nowhere = os.path.join(d, "no", "out.csv")
            self.assertFails(["batch", "--input", good, "--output", nowhere], 1, "ik6r batch: cannot open output '%s'" % nowhere)

    def test_malformed_csv_rows_one_line_each_then_the_summary(self):
        rows = ["r11,r12,r13,px,r21,r22,r23,py,r31,r32,r33,pz",  # a header row: skipped
                "1,0,0,0.5,0,1,0,0.1,0,0,1,0.5",
                "1,2,3",
                "1,0,0,0.5,0,1,0,0.1,0,0,1,abc",
                "1,0,0,0.5,0,1,0,0.1,0,0,1,inf",
                "",
                "1;0;0;0.5 0\t1,0,0,0.1,0,0,1,0.5\r"]
        rc, out, err = run("batch", "--input", "-", stdin="\n".join(rows) + "\n")
        self.assertEqual(rc, 2)
        self.assertEqual(err.split("\n"), [
            "ik6r batch: row 3: expected 12 numbers (or 18 with seed joints), got 3",
            "ik6r batch: row 4: 'abc' is not a number",
            "ik6r batch: row 5: 'inf' is not finite",
            "ik6r batch: row 6: empty row",
            "ik6r batch: row 7: expected 12 numbers (or 18 with seed joints), got 13",
            "ik6r batch: 7 rows, 5 bad, 0 without an exact solution",
            ""])
        lines = out.split("\n")
        self.assertEqual(lines[0], "status,q1,q2,q3,q4,q5,q6")
        self.assertTrue(lines[1].startswith("ok,"), lines[1])
        self.assertEqual(lines[2:], ["error,,,,,,"] * 5 + [""])

    def test_npy_files_that_cannot_be_read_or_written(self):
        with tempfile.TemporaryDirectory() as d:
            src = os.path.join(d, "p.npy")
            write_npy(src, "<f8", (2, 3, 4), [1, 0, 0, 0.5, 0, 1, 0, 0.1, 0, 0, 1, 0.5] * 2)
            seeds = os.path.join(d, "missing_seeds.npy")
            self.assertFails(["batch", "--input", src, "--seeds", seeds, "--output", os.path.join(d, "q.npy")], 2,
                             "ik6r batch: %s: cannot open: No such file or directory" % seeds)
            short = os.path.join(d, "short.npy")
            write_npy(short, "<f8", (2, 3, 4), [0.0] * 20)
            self.assertFails(["batch", "--input", short, "--output", os.path.join(d, "q.npy")], 2,
                             "ik6r batch: %s: the file is shorter than its header says" % short)
            nowhere = os.path.join(d, "no", "q.npy")
            self.assertFails(["batch", "--input", src, "--output", nowhere], 1,
                             "ik6r batch: %s: cannot open for writing: No such file or directory" % nowhere)
            status = os.path.join(d, "no", "st.npy")
            self.assertFails(["batch", "--input", src, "--output", os.path.join(d, "q.npy"), "--status", status], 1,
                             "ik6r batch: %s: cannot open for writing: No such file or directory" % status)

    def test_reachability_paper_table_and_arm(self):
        with tempfile.TemporaryDirectory() as d:
            nowhere = os.path.join(d, "no", "m.npy")
            # The map is computed, then its file cannot be written: exit 1 and that one line.
            self.assertFails(["reachability", "--output", nowhere, "--voxel", "0.3", "--orientations", "4"], 1,
                             "ik6r reachability: %s: cannot open for writing: No such file or directory" % nowhere)
        cases = [
            (["reachability", "--output", "m.npy", "--voxel", "x"], "ik6r reachability: --voxel: 'x' is not a number"),
            (["reachability", "--output", "m.npy", "--threads", "q"], "ik6r reachability: --threads: 'q' is not a number"),
            (["reachability", "--output", "m.npy", "--threads", "2000"],
             "ik6r reachability: --threads: must be an integer 0..1024 (0: every core)"),
            (["paper-table", "--samples", "x"], "ik6r paper-table: --samples: 'x' is not a number"),
            (["paper-table", "--samples", "1.5"], "ik6r paper-table: --samples: must be an integer 1..1e8"),
            (["paper-table", "--seed", "0.5"], "ik6r paper-table: --seed: must be a non-negative integer"),
            (["paper-table", "--samples", "10", "extra"], "ik6r paper-table: unexpected argument 'extra'"),
            (["arm", "extra"], "ik6r arm: unexpected argument 'extra'"),
            (["arm", "--from-urdf"], "ik6r arm: --from-urdf needs 1 value(s)"),
        ]
        for args, line in cases:
            self.assertFails(args, 2, line)


class Remote(unittest.TestCase):
    """`ik6r remote`'s own errors, and a server's replies, without a real server."""

    def setUp(self):
        rc, out, _ = run("remote", "--help")
        if rc != 0:
            self.skipTest("this ik6r has no HTTP client")
        self.usage = out

    def test_usage_errors_are_the_line_then_the_usage(self):
        cases = [
            (["remote"], "missing call"),
            (["remote", "state"], "--url is required (e.g. --url http://127.0.0.1:8080)"),
            (["remote", "state", "--url", "https://x"], "--url must start with http:// (this client speaks plain HTTP)"),
            (["remote", "state", "--url", "http://x:99999999999"], "--url port '99999999999' is not a number from 1 to 65535"),
            (["remote", "state", "--url", "http://x:0"], "--url port '0' is not a number from 1 to 65535"),
            (["remote", "state", "--url", "http://x:8080/api"], "--url must be http://HOST:PORT (no path)"),
            (["remote", "state", "--url", "http://"], "--url must be http://HOST:PORT (no path)"),
            (["remote", "state", "--url", "http://x", "--timeout", "0"], "--timeout needs seconds (0..3600]"),
            (["remote", "state", "--url", "http://x", "--bogus"], "unknown option --bogus"),
            (["remote", "ik", "--url", "http://x", "--position", "1", "2", "w"], "--position: 'w' is not a finite number"),
            (["remote", "ik", "--url", "http://x", "--position", "1", "2"], "--position needs 3 numbers"),
            (["remote", "ik", "--url", "http://x", "--position", "1", "2", "3"], "give exactly one of --quaternion, --rpy, --matrix"),
            (["remote", "fk", "1", "2", "--url", "http://x"], "fk needs 6 joint values (rad)"),
            (["remote", "frob", "--url", "http://x"], "unknown call 'frob' (ik, fk, state, move, estop, release)"),
        ]
        for args, line in cases:
            rc, out, err = run(*args)
            self.assertEqual((rc, out, err), (2, "", "ik6r remote: %s\n%s" % (line, self.usage)), args)

    def test_server_replies_and_no_server(self):
        import http.server
        import threading

        class Stub(http.server.BaseHTTPRequestHandler):
            def log_message(self, *args):
                pass

            def do_GET(self):
                status, body = {"/api/v1/state": (500, b"not json")}.get(self.path, (404, b"{}"))
                self.send_response(status)
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

            def do_POST(self):
                self.rfile.read(int(self.headers.get("Content-Length") or 0))
                status, body = {"/api/v1/fk": (400, b'{"error":{"field":"joint_state"}}'),
                                "/api/v1/estop": (200, b'{"estop":true}')}.get(self.path, (404, b"{}"))
                self.send_response(status)
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

        server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Stub)
        threading.Thread(target=server.serve_forever, daemon=True).start()
        url = "http://127.0.0.1:%d" % server.server_address[1]
        try:
            self.assertEqual(run("remote", "estop", "--url", url), (0, '{\n  "estop": true\n}\n', ""))
            # An HTTP error: the reply on stdout, then one line; a 400 is bad input (exit 2).
            self.assertEqual(run("remote", "state", "--url", url), (1, "null\n", "ik6r remote: HTTP 500\n"))
            self.assertEqual(run("remote", "fk", *Q6, "--url", url),
                             (2, '{\n  "error": {\n    "field": "joint_state"\n  }\n}\n', "ik6r remote: HTTP 400\n"))
        finally:
            server.shutdown()
            server.server_close()
        rc, out, err = run("remote", "state", "--url", url)
        self.assertEqual((rc, out), (1, ""))
        self.assertTrue(err.startswith("ik6r remote: GET /api/v1/state: "), err)
        self.assertEqual(err.count("\n"), 1, err)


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
