"""Independent optima of the grasp-margin LP for grasp-lp's tests (scipy's HiGHS).

Builds the LP of the paper's Section II-C from its own code (contact frame convention as
documented in grasp_lp::contact_frame), solves it with scipy.optimize.linprog, and writes
tests/fixtures/lp_optima.json. Run once: python3 tools/make_lp_fixtures.py (needs scipy).
"""
import json
import math
import os

import numpy as np
from scipy.optimize import linprog


def frame(n):
    n = n / np.linalg.norm(n)
    a = np.abs(n)
    if a[0] <= a[1] and a[0] <= a[2]:
        h = np.array([1.0, 0, 0])
    elif a[1] <= a[2]:
        h = np.array([0, 1.0, 0])
    else:
        h = np.array([0, 0, 1.0])
    t1 = np.cross(h, n)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    return np.column_stack([t1, t2, n])


def block(p, c, planar):
    r = p - c
    skew = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    if planar:
        return np.vstack([np.eye(3)[:2], skew[2]])
    return np.vstack([np.eye(3), skew])


def solve(g):
    contacts = g["contacts"]
    n = len(contacts)
    c = np.array(g["reference_point"])
    mu, k, nf = g["mu"], g["facets"], g["max_normal_force"]
    a, b = (mu, 1.0) if g["cone"] == "standard" else (1.0, mu)
    nv = 3 * n + 1
    a_eq = np.hstack([np.hstack([block(np.array(ct["position"]), c, g["planar"]) for ct in contacts]),
                      np.zeros((3 if g["planar"] else 6, 1))])
    b_eq = np.zeros(a_eq.shape[0])
    rows, rhs = [], []
    for i, ct in enumerate(contacts):
        R = frame(np.array(ct["normal"], dtype=float))
        local = [np.array([-b * math.cos(2 * math.pi * j / k), -b * math.sin(2 * math.pi * j / k), a])
                 for j in range(1, k + 1)] + [np.array([0, 0, 1.0])]
        for loc in local:  # F_i lambda_i >= eta  ->  -F lambda + eta <= 0
            row = np.zeros(nv)
            row[3 * i:3 * i + 3] = -(R @ loc)
            row[-1] = 1.0
            rows.append(row)
            rhs.append(0.0)
        row = np.zeros(nv)  # n . lambda <= n_f
        row[3 * i:3 * i + 3] = R[:, 2]
        rows.append(row)
        rhs.append(nf)
    cost = np.zeros(nv)
    cost[-1] = -1.0
    bounds = [(None, None)] * (3 * n) + [(0, None)]
    res = linprog(cost, A_ub=np.array(rows), b_ub=np.array(rhs), A_eq=a_eq, b_eq=b_eq, bounds=bounds,
                  method="highs", options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
    assert res.status == 0, res.message
    return -res.fun


def main():
    rng = np.random.default_rng(2026)
    out = []
    for _ in range(50):
        contacts = []
        for i in range(3):
            ang = 2 * math.pi * i / 3 + rng.uniform(-0.6, 0.6)
            radial = np.array([math.cos(ang), math.sin(ang), 0.0])
            pos = radial * 0.02 + np.array([0, 0, rng.uniform(0.1, 0.2)])
            tilt = rng.normal(size=3) * 0.2
            normal = -radial + tilt
            normal /= np.linalg.norm(normal)
            contacts.append({"position": pos.tolist(), "normal": normal.tolist()})
        g = {
            "contacts": contacts,
            "reference_point": [float(rng.uniform(-0.003, 0.003)), float(rng.uniform(-0.003, 0.003)), 0.15],
            "mu": float(rng.uniform(0.2, 1.0)),
            "facets": int(rng.choice([4, 8])),
            "max_normal_force": float(rng.uniform(1.0, 10.0)),
            "planar": bool(rng.random() < 0.5),
            "cone": "standard" if rng.random() < 0.7 else "paper",
        }
        g["eta"] = solve(g)
        out.append(g)
    path = os.path.join(os.path.dirname(__file__), "..", "tests", "fixtures", "lp_optima.json")
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
    print(f"wrote {len(out)} grasps; eta range {min(g['eta'] for g in out):.4f} .. {max(g['eta'] for g in out):.4f}")


if __name__ == "__main__":
    main()
