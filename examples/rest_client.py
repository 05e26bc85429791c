#!/usr/bin/env python3
"""REST with Python requests: server info, forward kinematics, then IK back to the same joints.

    python3 examples/rest_client.py http://127.0.0.1:8080 [--token T]

Every call is under /api/v1 (docs/protocol.md). Units are SI (m, rad); a pose is the ROS
geometry_msgs/Pose shape, joints the sensor_msgs/JointState shape. Kinematic outcomes are
answers (HTTP 200 with an error_code); malformed input is a 400 naming the field, shown last.
Needs Debian's python3-requests. Exit code 0 when IK gives back the joints FK started from.
"""
import argparse
import os
import sys

import requests


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url", help="the server, e.g. http://127.0.0.1:8080")
    parser.add_argument("--token", default=os.environ.get("IK6R_TOKEN", ""),
                        help="access token (default: $IK6R_TOKEN; needed when the server is not on loopback)")
    args = parser.parse_args()
    api = args.url.rstrip("/") + "/api/v1"
    session = requests.Session()
    if args.token:
        session.headers["Authorization"] = f"Bearer {args.token}"

    info = session.get(f"{api}/info", timeout=10)
    info.raise_for_status()
    info = info.json()
    print(f"{info['robot']}: joints {info['joint_names']}, serial {info['serial']['kind']}")

    joints = [0.0, 1.2, 1.5, 0.0, 0.4, 0.0]
    fk = session.post(f"{api}/fk", json={"joint_state": {"name": info["joint_names"], "position": joints}}, timeout=10)
    fk.raise_for_status()
    pose = fk.json()["pose"]
    p = pose["position"]
    print(f"fk: position ({p['x']:.4f}, {p['y']:.4f}, {p['z']:.4f}) m, orientation {pose['orientation']}")

    # Seeded with the joints we started from, the best of the 8 slots is those joints.
    ik = session.post(f"{api}/ik", json={"pose": pose, "seed": {"position": joints},
                                         "options": {"variant": "explicit-2"}}, timeout=10)
    ik.raise_for_status()
    ik = ik.json()
    print(f"ik: {ik['error_code']['name']}, best slot {ik['best_index']}")
    for s in ik["solutions"]:
        b = s["branch"]
        q = " ".join(f"{v:7.4f}" for v in s["joint_state"]["position"])
        print(f"  {s['index']}  {b['shoulder']:5s} {b['elbow']:4s} {b['wrist']:6s}  {s['status']:12s} {q}")

    bad = session.post(f"{api}/ik", json={"pose": {"position": {"x": 0.5, "y": 0, "z": 0.4},
                                                   "orientation": {"x": 0, "y": 0, "z": 0, "w": 2}}}, timeout=10)
    print(f"a quaternion of norm 2: HTTP {bad.status_code} {bad.json()['error']}")

    best = ik["solutions"][ik["best_index"]]["joint_state"]["position"] if ik["best_index"] >= 0 else None
    if best is None or max(abs(a - b) for a, b in zip(best, joints)) > 1e-9 or bad.status_code != 400:
        print("rest_client: the server's answers do not match", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except requests.RequestException as e:
        print(f"rest_client: {e}", file=sys.stderr)
        sys.exit(1)
