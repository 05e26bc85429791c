"""REST against the real server: shapes of protocol.md, validation (400 naming the field),
control rules, static files. The server keeps serving after every bad request."""
import math
import os
import unittest
import xml.etree.ElementTree as ET

import requests

from harness import POSE, WEB_ROOT, Server


class RestApi(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        args = ["--web-root", WEB_ROOT] if WEB_ROOT else []
        cls.server = Server(*args)
        cls.http = requests.Session()

    @classmethod
    def tearDownClass(cls):
        cls.http.close()
        cls.server.close()

    def post(self, path, body=None, **kw):
        return self.http.post(self.server.url(path), json=body, timeout=30, **kw)

    def assertServing(self):
        r = self.http.get(self.server.url("/api/v1/info"), timeout=30)
        self.assertEqual(r.status_code, 200)

    def assertBad(self, path, body, field, raw=None):
        if raw is not None:
            r = self.http.post(self.server.url(path), data=raw, headers={"Content-Type": "application/json"}, timeout=30)
        else:
            r = self.post(path, body)
        self.assertEqual(r.status_code, 400, r.text)
        err = r.json()["error"]
        self.assertTrue(err["field"].startswith(field), err)
        self.assertTrue(err["message"])
        self.assertServing()
        return err

    def test_info_and_robot(self):
        info = self.http.get(self.server.url("/api/v1/info"), timeout=30).json()
        self.assertEqual(len(info["joint_names"]), 6)
        self.assertEqual(info["units"], {"length": "m", "angle": "rad", "time": "s"})
        for key in ("lower", "upper", "continuous", "max_velocity", "max_acceleration"):
            self.assertEqual(len(info["limits"][key]), 6)
        robot = self.http.get(self.server.url("/api/v1/robot"), timeout=30).json()
        self.assertEqual(len(robot["chain"]), 6)
        self.assertEqual(len(robot["motors"]), 6)
        self.assertIn("reach_max", robot["workspace"])

    def test_ik_shape(self):
        r = self.post("/api/v1/ik", {"pose": POSE, "seed": {"position": [0, 1.2, 1.5, 0, 0.4, 0]},
                                     "options": {"variant": "explicit-2"}})
        self.assertEqual(r.status_code, 200)
        j = r.json()
        self.assertEqual(j["error_code"]["name"], "SUCCESS")
        self.assertEqual(j["error_code"]["val"], 1)
        self.assertEqual([s["index"] for s in j["solutions"]], list(range(8)))
        self.assertEqual(j["solutions"][3]["branch"], {"shoulder": "front", "elbow": "down", "wrist": "flip"})
        best = j["solutions"][j["best_index"]]
        self.assertTrue(best["valid"])
        self.assertEqual(len(best["joint_state"]["position"]), 6)
        for key in ("shoulder", "elbow", "wrist"):
            self.assertTrue(math.isfinite(best["singularity"][key]))
        self.assertTrue(j["workspace"]["reachable"])
        # The short path answers the same.
        self.assertEqual(self.post("/ik", {"pose": POSE, "seed": {"position": [0, 1.2, 1.5, 0, 0.4, 0]}}).json()["best_index"],
                         j["best_index"])

    def test_unreachable_is_an_answer(self):
        far = {"position": {"x": 3, "y": 0, "z": 0.5}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}
        j = self.post("/api/v1/ik", {"pose": far}).json()
        self.assertEqual(j["error_code"]["name"], "NO_IK_SOLUTION")
        self.assertEqual(j["error_code"]["val"], -31)
        self.assertFalse(j["workspace"]["reachable"])
        self.assertIn("approximate_pose", j)
        self.assertIn("OUTSIDE_WORKSPACE", [w["code"] for w in j["warnings"]])

    def test_fk_round_trip(self):
        q = [0.1, 1.2, 1.5, 0.2, 0.4, -0.3]
        fk = self.post("/api/v1/fk", {"joint_state": {"position": q}}).json()
        self.assertEqual(len(fk["frames"]), 7)
        self.assertGreater(fk["manipulability"], 0)
        ik = self.post("/api/v1/ik", {"pose": fk["pose"], "seed": {"position": q}}).json()
        best = ik["solutions"][ik["best_index"]]["joint_state"]["position"]
        for a, b in zip(best, q):
            self.assertAlmostEqual(a, b, places=6)

    def test_rpy_and_matrix_inputs(self):
        rpy = dict(POSE)
        del rpy["orientation"]
        rpy = {"position": POSE["position"], "rpy": {"roll": 0, "pitch": 1.5707963, "yaw": 0}}
        mat = {"position": POSE["position"], "matrix": [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]}
        a = self.post("/api/v1/ik", {"pose": rpy}).json()
        b = self.post("/api/v1/ik", {"pose": mat}).json()
        self.assertEqual(a["best_index"], b["best_index"])

    def test_bad_input_names_the_field(self):
        self.assertBad("/api/v1/ik", None, "body", raw=b'{"pose": NaN}')
        self.assertBad("/api/v1/ik", None, "body", raw=b'{"pose": {"position": {"x": Infinity}}}')
        self.assertBad("/api/v1/ik", None, "body", raw=b'{"pose": {"position": {"x": 1e400}}}')
        self.assertBad("/api/v1/ik", None, "body", raw=b"{" + b'"a":' * 1 + b"[" * 5000 + b"]" * 5000 + b"}")
        self.assertBad("/api/v1/ik", None, "body", raw=b"not json")
        self.assertBad("/api/v1/fk", {"joint_state": {"position": [0, 1, 1, 0, 0]}}, "joint_state.position")
        self.assertBad("/api/v1/fk", {"joint_state": {"position": [0, 1, 1, 0, 0, "x"]}}, "joint_state.position[5]")
        bad_q = {"position": POSE["position"], "orientation": {"x": 0, "y": 0, "z": 0, "w": 2}}
        err = self.assertBad("/api/v1/ik", {"pose": bad_q}, "pose.orientation")
        self.assertIn("norm", err["message"])
        mirrored = {"position": POSE["position"], "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}
        self.assertBad("/api/v1/ik", {"pose": mirrored}, "pose.matrix")
        both = dict(POSE, rpy={"roll": 0, "pitch": 0, "yaw": 0})
        self.assertBad("/api/v1/ik", {"pose": both}, "pose")
        self.assertBad("/api/v1/ik", {"pose": {"position": {"x": 1e300, "y": 0, "z": 0}, "orientation": POSE["orientation"]}},
                       "pose.position")
        self.assertBad("/api/v1/ik", {"pose": POSE, "options": {"variant": "fastest"}}, "options.variant")
        self.assertBad("/api/v1/ik", {"pose": POSE, "seed": {"name": ["a"] * 6, "position": [0] * 6}}, "seed.name")

    def test_text_that_breaks_utf8_or_repeats_a_key_is_a_400(self):
        # "\xc3\xa9" (é) once ended the server: the syntax error quoted a lone \xc3, and
        # serialising the error reply threw; over REST it was a 500.
        for raw in ("é".encode(), b"\xe9", b'{"pose": "\xff"}', b'{"pose": tru\xc3'):
            err = self.assertBad("/api/v1/ik", None, "body", raw=raw)
            err["message"].encode("utf-8")  # the reply itself is UTF-8
        self.assertBad("/api/v1/ik", None, "pose", raw=b'{"pose": {}, "pose": {}}')
        state = self.http.get(self.server.url("/api/v1/state"), timeout=30).json()
        self.assertEqual(state["counters"]["internal_errors"], 0)

    def test_wrong_method_type_and_route(self):
        r = self.http.get(self.server.url("/api/v1/ik"), timeout=30)
        self.assertEqual(r.status_code, 405)
        self.assertEqual(r.headers["Allow"], "POST")
        r = self.http.post(self.server.url("/api/v1/ik"), data=b'{"pose": 1}', headers={"Content-Type": "text/plain"}, timeout=30)
        self.assertEqual(r.status_code, 415)
        self.assertEqual(self.http.get(self.server.url("/api/v1/nothing"), timeout=30).status_code, 404)
        self.assertServing()

    def test_host_and_origin_checks(self):
        r = self.http.get(self.server.url("/api/v1/info"), headers={"Host": "evil.example:%d" % self.server.port}, timeout=30)
        self.assertEqual(r.status_code, 421)
        r = self.post("/api/v1/estop", headers={"Origin": "http://evil.example"})
        self.assertEqual(r.status_code, 403)
        self.assertFalse(self.http.get(self.server.url("/api/v1/state"), timeout=30).json()["estop"])

    def test_control_and_move_rules(self):
        move = {"joint_state": {"position": [0.1, 1.2, 1.5, 0, 0.4, 0]}}
        other = {"X-Ik6r-Client": "other"}
        self.assertEqual(self.post("/api/v1/move", move).status_code, 409)
        granted = self.post("/api/v1/control/request").json()
        lease = {"X-Ik6r-Lease": granted.pop("lease")}
        self.assertEqual(granted, {"owner": "rest", "you": True})
        r = self.post("/api/v1/control/request", headers=other)
        self.assertEqual(r.status_code, 409)
        self.assertEqual(r.json(), {"owner": "rest", "you": False})
        # Another script under the same name, without the lease, is not the holder.
        r = self.post("/api/v1/control/request")
        self.assertEqual(r.status_code, 409)
        self.assertIn("lease", r.json()["error_code"]["message"])
        self.assertEqual(self.post("/api/v1/move", move).status_code, 409)
        self.assertEqual(self.post("/api/v1/control/release").json()["owner"], "rest")  # not released
        r = self.post("/api/v1/arm", headers=lease)
        self.assertEqual(r.status_code, 409)  # --serial none: no link to arm
        self.assertIn("serial", r.json()["error_code"]["message"])
        self.assertEqual(self.post("/api/v1/estop", headers=other).json(), {"estop": True})
        self.assertEqual(self.post("/api/v1/move", move, headers=lease).status_code, 423)
        self.assertEqual(self.post("/api/v1/estop/reset", headers=other).status_code, 409)
        self.assertEqual(self.post("/api/v1/estop/reset").status_code, 409)
        self.assertEqual(self.post("/api/v1/estop/reset", headers=lease).json(), {"estop": False})
        state = self.http.get(self.server.url("/api/v1/state"), timeout=30).json()
        self.assertEqual(state["mode"], "disarmed")
        self.assertEqual(state["controller"], "rest")
        self.assertFalse(state["you_control"])
        self.assertTrue(self.http.get(self.server.url("/api/v1/state"), headers=lease, timeout=30).json()["you_control"])
        self.assertEqual(state["link"]["state"], "none")
        self.assertEqual(self.post("/api/v1/control/release", headers=lease).json(), {"owner": None, "you": False})

    @unittest.skipUnless(WEB_ROOT, "IK6R_WEB_ROOT not set")
    def test_static_files(self):
        r = self.http.get(self.server.url("/"), timeout=30)
        self.assertEqual(r.status_code, 200)
        self.assertTrue(r.headers["Content-Type"].startswith("text/html"))
        for bad in ("/../CMakeLists.txt", "/%2e%2e/CMakeLists.txt", "/js/../../CMakeLists.txt"):
            status, _ = __import__("harness").raw_http(
                self.server.port, ("GET %s HTTP/1.1\r\nHost: %s\r\nConnection: close\r\n\r\n" % (bad, self.server.host)).encode())
            self.assertEqual(status, 404, bad)
        self.assertServing()


class RobotFromUrdf(unittest.TestCase):
    """--arm robot.urdf: the server solves for the URDF's arm and serves it back as a URDF."""
    FIXTURE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "urdf", "fixtures", "kuka-kr6-r700.urdf")

    def test_urdf_in_and_out(self):
        with Server("--arm", self.FIXTURE) as from_urdf, Server("--arm", "kuka-kr6-r700") as preset:
            r = requests.get(from_urdf.url("/api/v1/robot.urdf"), timeout=30)
            self.assertEqual(r.status_code, 200)
            self.assertEqual(r.headers["Content-Type"], "application/xml")
            robot = ET.fromstring(r.text)
            self.assertEqual(robot.get("name"), "kuka_kr6r700sixx")
            moving = [j.get("name") for j in robot.iter("joint") if j.get("type") != "fixed"]
            self.assertEqual(moving, ["joint_a%d" % i for i in range(1, 7)])
            self.assertEqual(requests.post(from_urdf.url("/api/v1/robot.urdf"), timeout=30).status_code, 405)
            # The URDF's arm is the preset's, pose for pose.
            q = {"joint_state": {"position": [0.3, -1.1, 0.8, 0.4, 0.5, -0.6]}}
            a = requests.post(from_urdf.url("/api/v1/fk"), json=q, timeout=30).json()["pose"]["position"]
            b = requests.post(preset.url("/api/v1/fk"), json=q, timeout=30).json()["pose"]["position"]
            for k in "xyz":
                self.assertAlmostEqual(a[k], b[k], places=12)


if __name__ == "__main__":
    unittest.main()
