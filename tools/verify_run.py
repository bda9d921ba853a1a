#!/usr/bin/env python3
"""Recompute every figure of an `umbra run` output directory from trajectory.csv alone.

    python3 tools/verify_run.py SCENARIO.toml OUT_DIR

An implementation of the paper's metrics that shares no code with Umbra (standard library
only). It reads the scenario and DIR/trajectory.csv, recomputes E, D, the objective (9),
every constraint margin, the infeasible-interval count and the per-interval rows, and
compares them with DIR/metrics.json and DIR/intervals.csv. It also checks that every step
is a move of the flight model (13). Moving nodes are placed on their tracks at each step, and
obstacles give the smallest clearance at the steps and the steps with a UAV inside one. Under
the outage criterion E and the feasible intervals are not recomputed (they need the outage
probability; tools/outage_reference.py checks it), the other figures are. Exit code 0 when
everything agrees, 1 otherwise.
"""

import csv
import json
import math
import sys
import tomllib

REL = 1e-9  # relative tolerance: the two implementations sum in different orders


def close(a, b, rel=REL, abs_=1e-9):
    if a is None or b is None:
        return a is None and b is None
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= max(abs_, rel * max(abs(a), abs(b)))


def threshold_at(sc, step):
    c = sc["eavesdropping"]["threshold_db"]
    for ch in sc["eavesdropping"].get("schedule", []):
        if ch["from_step"] <= step:
            c = ch["threshold_db"]
    return c


def wrap(a):
    """Angle into (-pi, pi]."""
    a = math.fmod(a + math.pi, 2 * math.pi)
    if a <= 0:
        a += 2 * math.pi
    return a - math.pi


def pad(p):
    return list(p) + [0.0] * (3 - len(p))


def node_at(n, t):
    """A node's position at time t: stationary, at a constant velocity, or on timed waypoints
    (linear between them, held before the first and after the last)."""
    if "track" in n:
        w = [(p["t_s"], pad(p["position_m"])) for p in n["track"]]
        if t <= w[0][0]:
            return w[0][1]
        for (t0, a), (t1, b) in zip(w, w[1:]):
            if t0 <= t <= t1:
                f = (t - t0) / (t1 - t0)
                return [a[k] + f * (b[k] - a[k]) for k in range(3)]
        return w[-1][1]
    p = pad(n["position_m"])
    v = pad(n.get("velocity_mps", [0.0, 0.0]))
    return [p[k] + t * v[k] for k in range(3)]


def offset_at(o, t):
    if "track" in o:
        return node_at({"track": [{"t_s": p["t_s"], "position_m": p["offset_m"]} for p in o["track"]]}, t)
    v = pad(o.get("velocity_mps", [0.0, 0.0]))
    return [t * v[k] for k in range(3)]


def seg_dist(p, a, b):
    ax, ay = b[0] - a[0], b[1] - a[1]
    L2 = ax * ax + ay * ay
    s = 0.0 if L2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * ax + (p[1] - a[1]) * ay) / L2))
    return math.hypot(p[0] - a[0] - s * ax, p[1] - a[1] - s * ay)


def clearance(o, p, t):
    """Signed distance from p to obstacle o at time t (negative inside)."""
    off = offset_at(o, t)
    x, y, z = p[0] - off[0], p[1] - off[1], p[2] - off[2]
    if o["kind"] == "cylinder":
        c = o["centre_m"]
        h = math.hypot(x - c[0], y - c[1]) - o["radius_m"]
    else:
        f = o["footprint_m"]
        d = min(seg_dist((x, y), f[k], f[(k + 1) % len(f)]) for k in range(len(f)))
        inside = False
        for k in range(len(f)):
            (x0, y0), (x1, y1) = f[k], f[(k + 1) % len(f)]
            if (y0 > y) != (y1 > y) and x < x0 + (y - y0) / (y1 - y0) * (x1 - x0):
                inside = not inside
        h = -d if inside and d > 0 else d
    v = max(o["z_min_m"] - z, z - o["z_max_m"])
    return max(h, v) if h <= 0 and v <= 0 else math.hypot(max(h, 0.0), max(v, 0.0))


def recompute(sc, rows):
    uavs = sc["uav"]
    outage = sc["eavesdropping"].get("criterion", "mean") == "outage"
    obstacles = sc.get("obstacle", [])
    names = [u["name"] for u in uavs]
    K, L, tau = sc["mission"]["intervals"], sc["mission"]["slots"], sc["mission"]["slot_s"]
    steps = K * L
    ch = sc["channel"]
    gain = 10 ** ((ch["tx_power_dbm"] + ch["reference_gain_db"] - ch["noise_dbm"]) / 10) * ch["omega"]
    a = ch["path_loss_exponent"]
    eta = sc["disguise"]["eta"]
    d_safe = sc["safety"]["d_safe_m"]

    pos = {}
    for r in rows:
        pos[(int(r["step"]), r["uav"])] = (
            float(r["x_m"]), float(r["y_m"]), float(r["z_m"]), float(r["heading_rad"]), float(r["t_s"]))
    assert len(pos) == len(rows), "duplicate rows"
    for s in range(steps + 1):
        for n in names:
            assert (s, n) in pos, f"missing row for {n} at step {s}"
            assert abs(pos[(s, n)][4] - s * tau) < 1e-9, f"t_s of {n} at step {s}"

    def dist(p, q):
        return math.sqrt(sum((p[k] - q[k]) ** 2 for k in range(3)))

    def alpha(p, q):
        # angle between the x-axis and the vector from node q to UAV p, in [0, pi]
        d = dist(p, q)
        return 0.0 if d == 0 else math.acos(max(-1.0, min(1.0, (p[0] - q[0]) / d)))

    out = {"intervals": []}
    min_clear = math.inf
    inside_steps = 0
    ok_steps = 0
    g_sum = 0.0
    min_margin = math.inf
    min_sep = None
    min_md = math.inf
    dyn_viol = 0
    for k in range(K):
        iv = {"objective": 0.0, "min_snr": math.inf, "min_sep": None, "ok": 0, "md": math.inf}
        sums = [[0.0] * len(sc["node"]) for _ in uavs]
        for s in range(k * L + 1, (k + 1) * L + 1):
            P = [pos[(s, n)][:3] for n in names]
            Q = [pos[(s - 1, n)][:3] for n in names]
            c = threshold_at(sc, s)
            nodes = [node_at(n, s * tau) for n in sc["node"]]
            before = [node_at(n, (s - 1) * tau) for n in sc["node"]]
            if obstacles:
                here = min(clearance(o, p, s * tau) for o in obstacles for p in P)
                min_clear = min(min_clear, here)
                if here < 0:
                    inside_steps += 1
                    iv["inside"] = True
            all_ok = True
            for q in nodes:
                F = sum(gain / dist(p, q) ** a for p in P)  # (3)
                m = 10 * math.log10(F) - c
                iv["min_snr"] = min(iv["min_snr"], m)
                all_ok &= m >= 0
            if all_ok:
                ok_steps += 1
                iv["ok"] += 1
            for i in range(len(P)):
                for h in range(i):
                    d = dist(P[i], P[h])
                    iv["min_sep"] = d if iv["min_sep"] is None else min(iv["min_sep"], d)
            for i, u in enumerate(uavs):
                for j, q in enumerate(nodes):
                    q0 = before[j]
                    change = eta * abs(alpha(P[i], q) - alpha(Q[i], q0)) + abs(dist(P[i], q) - dist(Q[i], q0))
                    g_sum += change / tau  # (7)
                    iv["objective"] += change / u["mean_distance_min_m"]  # (9)
                    sums[i][j] += dist(P[i], q)
        for i, u in enumerate(uavs):
            for j in range(len(sc["node"])):
                iv["md"] = min(iv["md"], sums[i][j] / L - u["mean_distance_min_m"])  # (12)
        iv["feasible"] = (
            iv["ok"] == L
            and (iv["min_sep"] is None or iv["min_sep"] >= d_safe)
            and iv["md"] >= 0
            and not iv.get("inside")
        )
        min_margin = min(min_margin, iv["min_snr"])
        if iv["min_sep"] is not None:
            min_sep = iv["min_sep"] if min_sep is None else min(min_sep, iv["min_sep"])
        min_md = min(min_md, iv["md"])
        out["intervals"].append(iv)

    # (13): each step moves V*tau along the previous heading, climbs by -W*tau, 0 or +W*tau,
    # turns by -U*tau, 0 or +U*tau, and stays in the altitude band.
    zmin, zmax = sc["airspace"]["z_min_m"], sc["airspace"]["z_max_m"]
    for u in uavs:
        V, W, U = u["speed_mps"] * tau, u["climb_rate_mps"] * tau, u["turn_rate_rps"] * tau
        for s in range(1, steps + 1):
            x0, y0, z0, h0, _ = pos[(s - 1, u["name"])]
            x1, y1, z1, h1, _ = pos[(s, u["name"])]
            exy = math.hypot(x1 - (x0 + V * math.cos(h0)), y1 - (y0 + V * math.sin(h0)))
            ez = min(abs((z1 - z0) - w) for w in (-W, 0.0, W))
            eh = min(abs(wrap(h1 - h0 - du)) for du in (-U, 0.0, U))
            # Each recorded position may be off by the evaluator's default tolerance of 1e-6 m,
            # so a step by twice that, and an altitude by half the step's (docs/model.md).
            if math.hypot(exy, ez) > 2e-6 or eh > 1e-9 or not (zmin - 1e-6 <= z1 <= zmax + 1e-6):
                dyn_viol += 1

    out.update(
        outage=outage,
        min_obstacle_clearance_m=min_clear if obstacles else None,
        obstacle_steps=inside_steps if obstacles else None,
        eavesdropping_ratio=ok_steps / steps,
        mean_disguise=g_sum / (steps * len(uavs) * len(sc["node"])),
        objective=sum(iv["objective"] for iv in out["intervals"]),
        min_snr_margin_db=min_margin,
        min_separation_m=min_sep,
        min_mean_distance_margin_m=min_md,
        infeasible_intervals=sum(not iv["feasible"] for iv in out["intervals"]),
        dynamics_violations=dyn_viol,
    )
    return out


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    scenario_path, out_dir = sys.argv[1], sys.argv[2]
    with open(scenario_path, "rb") as f:
        sc = tomllib.load(f)
    with open(f"{out_dir}/trajectory.csv", newline="") as f:
        reader = csv.DictReader(f)
        assert reader.fieldnames == ["step", "t_s", "uav", "x_m", "y_m", "z_m", "heading_rad"], reader.fieldnames
        rows = list(reader)
    with open(f"{out_dir}/metrics.json") as f:
        metrics = json.load(f)
    with open(f"{out_dir}/intervals.csv", newline="") as f:
        ivs = list(csv.DictReader(f))

    mine = recompute(sc, rows)
    failures = []

    def check(name, ours, theirs):
        if isinstance(ours, float) or isinstance(theirs, float):
            good = close(ours, theirs)
        else:
            good = ours == theirs
        if not good:
            failures.append(f"{name}: recomputed {ours!r}, file says {theirs!r}")

    keys = ["mean_disguise", "objective", "min_snr_margin_db", "min_separation_m", "min_mean_distance_margin_m"]
    if not mine["outage"]:
        keys += ["eavesdropping_ratio", "infeasible_intervals"]
    for key in keys:
        check(key, mine[key], metrics[key])
    if mine["min_obstacle_clearance_m"] is not None:
        check("min_obstacle_clearance_m", mine["min_obstacle_clearance_m"], metrics["min_obstacle_clearance_m"])
        check("violations.obstacle", mine["obstacle_steps"], metrics["violations"]["obstacle"])
    check("dynamics.violations", mine["dynamics_violations"], metrics["dynamics"]["violations"])
    check("interval rows", len(mine["intervals"]), len(ivs))
    for k, (iv, row) in enumerate(zip(mine["intervals"], ivs)):
        check(f"interval {k} objective", iv["objective"], float(row["objective"]))
        check(f"interval {k} min_snr_margin_db", iv["min_snr"], float(row["min_snr_margin_db"]))
        sep = float(row["min_separation_m"]) if row["min_separation_m"] else None
        check(f"interval {k} min_separation_m", iv["min_sep"], sep)
        check(f"interval {k} min_mean_distance_margin_m", iv["md"], float(row["min_mean_distance_margin_m"]))
        if not mine["outage"]:
            check(f"interval {k} feasible", iv["feasible"], row["feasible"] == "true")

    if failures:
        print(f"{out_dir}: {len(failures)} figure(s) disagree:")
        for f in failures:
            print("  " + f)
        return 1
    print(f"{out_dir}: all figures reproduced from trajectory.csv "
          f"(E {mine['eavesdropping_ratio']:.3f}, D {mine['mean_disguise']:.4f}, "
          f"{len(rows)} rows, {mine['infeasible_intervals']} infeasible intervals)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
