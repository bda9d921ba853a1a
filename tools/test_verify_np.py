#!/usr/bin/env python3
"""tools/verify_np.py's kernels give Python's floats bit for bit, and tools/verify_run.py's
figures are the same, to the last bit, with NumPy and with its pure-Python loops.

    python3 -m pytest -q tools/test_verify_np.py   (skipped without NumPy)
"""

import math
import os
import random
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
vnp = pytest.importorskip("verify_np")
np = vnp.np
import verify_run  # noqa: E402
from verify_world import pair_min_distance  # noqa: E402


def bits(x):
    return np.asarray(x, dtype=np.float64).view(np.int64).tolist()


def test_elementwise_kernels_match_math():
    rng = random.Random(7)
    p = [[rng.uniform(-2e4, 2e4), rng.uniform(-2e4, 2e4), rng.uniform(0, 600)] for _ in range(300)]
    q = [[rng.uniform(-2e4, 2e4), rng.uniform(-2e4, 2e4), 0.0] for _ in range(200)]
    pa, qa = np.array(p), np.array(q)
    dx, dy, dz = (pa[:, c, None] - qa[None, :, c] for c in range(3))
    assert bits(vnp.dist(dx, dy, dz)) == bits([[verify_run.dist(a, b) for b in q] for a in p])
    assert bits(vnp.alpha(dx, dy, dz)) == bits([[verify_run.alpha(a, b) for b in q] for a in p])
    d = vnp.dist(dx, dy, dz)
    for e in (2.0, 2, 2.5, 3.7):
        assert bits(1e-5 / vnp.pow_(d, e)) == bits([[1e-5 / x ** e for x in row] for row in d.tolist()])


def test_sums_keep_pythons_order():
    rng = np.random.default_rng(3)
    w = np.exp(rng.uniform(-30, 5, (500, 60)))
    assert bits(vnp.column_sums(w)) == bits([sum(w[:, j].tolist()) for j in range(60)])
    v = rng.uniform(-1, 1, (40, 50)) * np.exp(rng.uniform(-10, 10, (40, 50)))
    acc = 0.3
    for x in v.ravel().tolist():
        acc += x
    assert vnp.running_sum(0.3, v) == acc
    rows = [0.1 * r for r in range(40)]
    want = []
    for r in range(40):
        a = rows[r]
        for x in v[r].tolist():
            a += x
        want.append(a)
    assert bits(vnp.running_row_sums(np.array(rows), v)) == bits(want)


def test_pair_min_distance_matches():
    rng = random.Random(11)
    cases = []
    for _ in range(3000):
        a0 = [rng.uniform(-1e4, 1e4) for _ in range(3)]
        b0 = [x + rng.uniform(-80, 80) for x in a0]
        step = rng.choice([0.0, 1.0, 30.0])
        a1 = [x + rng.uniform(-step, step) for x in a0]
        b1 = [x + rng.uniform(-step, step) for x in b0]
        if rng.random() < 0.05:
            b1 = [a1[c] - a0[c] + b0[c] for c in range(3)]  # parallel flights: vv = 0
        cases.append((a0, a1, b0, b1))
    arr = [np.array([c[k] for c in cases]) for k in range(4)]
    assert bits(vnp.pair_min_distance(*arr)) == bits([pair_min_distance(*c) for c in cases])


def test_close_pairs_keeps_every_near_pair():
    rng = np.random.default_rng(5)
    lo = rng.uniform(0, 1000, (300, 3))
    hi = lo + rng.uniform(0, 30, (300, 3))
    i, g = vnp.close_pairs(lo, hi, 40.0, chunk=64)
    got = set(zip(i.tolist(), g.tolist()))
    for a in range(300):
        for b in range(a):
            gap = math.sqrt(sum(max(lo[a, c] - hi[b, c], lo[b, c] - hi[a, c], 0.0) ** 2 for c in range(3)))
            assert ((a, b) in got) == (gap <= 40.0)


def scenario(rng, n_uav, n_node, outage=False, solids=False):
    sc = {
        "mission": {"intervals": 2, "slots": 3, "slot_s": 1.0},
        "airspace": {"z_min_m": 100.0, "z_max_m": 300.0},
        "channel": {"tx_power_dbm": 20.0, "noise_dbm": -80.0, "reference_gain_db": -40.0,
                    "path_loss_exponent": 2.0, "rician_k": 10.0, "omega": 1.0},
        "eavesdropping": {"threshold_db": 3.0},
        "disguise": {"eta": 10.0},
        "safety": {"d_safe_m": 20.0},
        "uav": [], "node": [],
    }
    if outage or solids:
        sc["eavesdropping"].update(threshold_db=18.5, schedule=[{"from_step": 4, "threshold_db": 10.0}])  # broken, then met
    if outage:
        sc["eavesdropping"].update(criterion="outage", outage_max=0.1)
    if solids:
        sc["obstacle"] = [{"name": "b", "kind": "prism", "footprint_m": [[-90, -90], [90, -90], [90, 90], [-90, 90]],
                           "z_min_m": 0.0, "z_max_m": 200.0}]
        sc["operating_area"] = {"name": "a", "footprint_m": [[-240, -240], [240, -240], [240, 240], [-240, 240]],
                                "z_min_m": 100.0, "z_max_m": 300.0}
    for j in range(n_node):
        sc["node"].append({"name": f"n{j}", "position_m": [rng.uniform(-200, 200), rng.uniform(-200, 200)],
                           "velocity_mps": [rng.uniform(-2, 2), 0.0] if j % 2 else [0.0, 0.0]})
    rows, track = [], {}
    for i in range(n_uav):
        name = f"u{i}"
        p = [rng.uniform(-250, 250), rng.uniform(-250, 250), rng.uniform(120, 280)]
        sc["uav"].append({"name": name, "position_m": list(p), "heading_rad": 0.0, "speed_mps": 20.0,
                          "turn_rate_rps": 1.0, "climb_rate_mps": 5.0, "mean_distance_min_m": 150.0})
        track[name] = []
        for s in range(7):
            rows.append({"step": str(s), "t_s": repr(float(s)), "uav": name, "x_m": repr(p[0]), "y_m": repr(p[1]),
                         "z_m": repr(p[2]), "heading_rad": "0.0"})
            p = [p[0] + rng.uniform(-25, 25), p[1] + rng.uniform(-25, 25), p[2] + rng.uniform(-5, 5)]
    # a "flown" track: 4 fine steps a slot, wandering near the slot states
    for i in range(n_uav):
        name = f"u{i}"
        base = [r for r in rows if r["uav"] == name]
        for k in range(25):
            s, r = divmod(k, 4)
            a = base[s]
            b = base[min(s + 1, 6)]
            f = r / 4
            xyz = [float(a[c]) + f * (float(b[c]) - float(a[c])) + (rng.uniform(-3, 3) if r else 0.0)
                   for c in ("x_m", "y_m", "z_m")]
            track[name].append((k * 0.25, tuple(repr(x) for x in xyz), 0.0, 20.0))
    return sc, rows, track


@pytest.mark.parametrize("kind", ["plain", "outage", "solids", "close"])
def test_fast_and_pure_figures_are_identical(kind, monkeypatch):
    rng = random.Random({"plain": 1, "outage": 2, "solids": 3, "close": 4}[kind])
    n_uav = 40 if kind == "close" else 7
    sc, rows, track = scenario(rng, n_uav, 5, outage=kind == "outage", solids=kind == "solids")
    if kind == "close":
        sc["safety"]["d_safe_m"] = 60.0
    results = []
    for mode in (vnp, None):
        monkeypatch.setattr(verify_run, "vnp", mode)
        run = verify_run.Run(sc, rows)
        figs = [verify_run.slot_figures(run), verify_run.continuous_figures(run, 4, "segments"),
                verify_run.continuous_figures(run, 4, "flight", track)]
        results.append(repr([sorted(f.items(), key=lambda kv: kv[0]) for f in figs]))
    assert results[0] == results[1]


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
