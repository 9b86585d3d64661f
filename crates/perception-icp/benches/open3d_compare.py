"""Runs the same registration cases through Open3D and through perception-icp, and prints both.

    cargo run --release -p perception-icp --example reference_cases -- /tmp/cases 20
    cargo build --release -p perception-icp --example register
    python3 crates/perception-icp/benches/open3d_compare.py /tmp/cases

Needs `pip install open3d` (and `apt-get install libusb-1.0-0`). Open3D gets the paper's
parameters (voxel 5 mm, normals 10 mm / 30, FPFH 25 mm / 100, RANSAC 15 mm, 3 points, edge 0.9,
distance checker, 50,000 iterations, 0.999; point-to-point ICP 10 mm / 200, point-to-plane 2.5 mm
/ 500), the scan registered onto the model, scan normals towards the camera. Our side runs the
`register` example with the screwdriver's symmetry axis (and its half-turn symmetry). Both sides are timed warm: Open3D runs
every case in this one interpreter, and `register` (a fresh process per case) runs each estimate
5 times and reports its median run, since a process's first estimate also pays for starting
rayon's thread pool and first-touch page faults. Times are the medians over the cases of each
stage; errors are modulo the model's half-turn symmetry about its axis.
"""
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
import open3d as o3d


def quat_to_matrix(x, y, z, w):
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def errors(truth_wo, model_from_scan):
    est_wo = np.linalg.inv(model_from_scan)
    rt, re = truth_wo[:3, :3], est_wo[:3, :3]
    axis = math.degrees(math.acos(np.clip(rt[:, 2] @ re[:, 2], -1, 1)))
    rel = rt.T @ re
    about = math.atan2(rel[1, 0], rel[0, 0])
    about = (about + math.pi / 2) % math.pi - math.pi / 2
    mid = np.array([0, 0, 0.12, 1.0])
    trans = np.linalg.norm((truth_wo @ mid)[:3] - (est_wo @ mid)[:3])
    return axis, abs(math.degrees(about)), trans


def open3d_register(scan, model, viewpoint):
    t = {}
    t0 = time.perf_counter()
    s = scan.voxel_down_sample(0.005)
    t["downsample"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    s.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=0.010, max_nn=30))
    s.orient_normals_towards_camera_location(viewpoint)
    t["normals"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    sf = o3d.pipelines.registration.compute_fpfh_feature(s, o3d.geometry.KDTreeSearchParamHybrid(radius=0.025, max_nn=100))
    t["fpfh"] = time.perf_counter() - t0
    m, mf = model
    t0 = time.perf_counter()
    reg = o3d.pipelines.registration
    r = reg.registration_ransac_based_on_feature_matching(
        s, m, sf, mf, False, 0.015, reg.TransformationEstimationPointToPoint(False), 3,
        [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9), reg.CorrespondenceCheckerBasedOnDistance(0.015)],
        reg.RANSACConvergenceCriteria(50000, 0.999))
    t["ransac"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    c = reg.registration_icp(s, m, 0.010, r.transformation, reg.TransformationEstimationPointToPoint(),
                             reg.ICPConvergenceCriteria(max_iteration=200))
    t["icp_coarse"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    f = reg.registration_icp(s, m, 0.0025, c.transformation, reg.TransformationEstimationPointToPlane(),
                             reg.ICPConvergenceCriteria(max_iteration=500))
    t["icp_fine"] = time.perf_counter() - t0
    t["total"] = sum(t.values())
    return f.transformation, t


def main():
    d = sys.argv[1]
    root = os.path.join(os.path.dirname(__file__), "..", "..", "..")
    register = os.path.join(root, "target", "release", "examples", "register")
    cases = json.load(open(os.path.join(d, "cases.json")))
    model = o3d.io.read_point_cloud(os.path.join(d, "model.ply"))
    model = model.voxel_down_sample(0.005)
    if not model.has_normals():
        model.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=0.010, max_nn=30))
    model.normalize_normals()
    mf = o3d.pipelines.registration.compute_fpfh_feature(model, o3d.geometry.KDTreeSearchParamHybrid(radius=0.025, max_nn=100))
    rows = {"open3d": [], "ours": []}
    statuses = {}
    for case in cases:
        x, y, z, qx, qy, qz, qw = case["world_from_object"]
        truth = np.eye(4)
        truth[:3, :3] = quat_to_matrix(qx, qy, qz, qw)
        truth[:3, 3] = [x, y, z]
        scan = o3d.io.read_point_cloud(os.path.join(d, case["scan"]))
        T, t = open3d_register(scan, (model, mf), np.array(case["viewpoint"]))
        rows["open3d"].append((errors(truth, T), t))
        out = subprocess.run([register, os.path.join(d, case["scan"]), os.path.join(d, "model.ply"),
                              "--viewpoint", ",".join(map(str, case["viewpoint"])), "--axis", "0,0,0,0,0,1", "--symmetry-order", "2",
                              "--repeat", "5"],
                             capture_output=True, text=True)
        # Exit 1 is a status that is not Ok (Ambiguous, say): the pose is still printed.
        if out.returncode not in (0, 1):
            raise RuntimeError(f"register failed on {case['scan']}: {out.stderr}")
        j = json.loads(out.stdout)
        statuses[j["status"]] = statuses.get(j["status"], 0) + 1
        ours_t = {k: v / 1e3 for k, v in j["stage_ms"].items()}
        rows["ours"].append((errors(truth, np.array(j["model_from_scan"])), ours_t))
    for name, data in rows.items():
        errs = np.array([e for e, _ in data])
        stages = data[0][1].keys()
        med = {k: 1e3 * float(np.median([t[k] for _, t in data])) for k in stages}
        ok_axis = int(np.sum((errs[:, 0] < 1.0) & (errs[:, 2] < 0.002)))
        ok_about = int(np.sum(errs[:, 1] < 5.0))
        print(f"{name:7s} n={len(data)} axis<1deg&trans<2mm {ok_axis}  about-axis<5deg {ok_about}  "
              + " ".join(f"{k} {v:.2f}ms" for k, v in med.items()))
    print("our statuses:", statuses)


if __name__ == "__main__":
    main()
