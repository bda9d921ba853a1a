#!/usr/bin/env python3
"""Recompute every figure of an `umbra run` (or `umbra team`) output directory from trajectory.csv.

    python3 tools/verify_run.py SCENARIO.toml OUT_DIR [--require-feasible] [--json FILE] [--quiet]

An implementation of the paper's metrics and of docs/model.md's extensions that shares no code with
Umbra (Python standard library only; NumPy, when installed, runs the same loops over UAVs, nodes
and pairs giving the same floats bit for bit, see tools/verify_np.py). It reads the scenario and
OUT_DIR/trajectory.csv and recomputes, at slot instants: E, D, the objective (9), every constraint
margin, the violation counts, the infeasible intervals and the per-interval rows, moves of (13),
the start; moving nodes on their tracks (T1); obstacles (O1) and the operating area (O9: a keep-in
prism, its signed distance minus (O1) to the prism of its footprint and band) at each step, inside
an obstacle or outside the area decided exactly; under the outage criterion the exact P(F_j < C) of
(O8) at every step and node (a series of its own, see tools/verify_outage.py) against outage.csv,
and the decoded fraction against its expectation.
Between slots it recomputes metrics.json's `continuous` section at the same fine instants, and
checks exactly what can be: whether each straight segment of (13) between slot states (or each
fine step of a flown track.csv) enters an obstacle (O2) or leaves the operating area (O9), the
least (O1)/(O9) over every segment (for a segment that leaves the area, (O9)'s least over the 65
points s = k/64, as docs/model.md defines it), and the closest approach of two UAVs over each
slot (two straight flights at constant velocity).

Exit status 0 when every recomputed figure agrees with the files; 1 when one disagrees, or, with
--require-feasible, when a constraint is broken (at slots: (10)/(O8), (11), (12), obstacles and
the operating area, (13) for ideal runs, the start; between slots: (4), (5), obstacles and the
area; (6) is reported only);
2 on bad input. --json writes the recomputed figures, violations and disagreements.
"""

import argparse
import csv
import json
import math
import os
import sys
import tomllib
from fractions import Fraction as Q

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from verify_outage import OutageJudge, outage_probability  # noqa: E402
from verify_world import (  # noqa: E402
    Area,
    Shape,
    bbox_gap,
    min_signed_distance,
    node_track,
    pair_min_distance,
    relative_pieces,
    segment_enters,
)

# NumPy, when it is installed and its kernels give Python's floats bit for bit (tools/verify_np.py),
# runs the hot loops over UAVs, nodes and pairs; without it (or with UMBRA_VERIFY_PURE set) the
# same figures come from the pure-Python loops below, which remain the reference.
try:
    if os.environ.get("UMBRA_VERIFY_PURE"):
        raise ImportError("pure Python requested")
    import verify_np as vnp  # noqa: E402
    np = vnp.np
except ImportError:
    vnp = None
    np = None

REL = 1e-9  # relative tolerance: the two implementations sum in different orders
OUTAGE_REL = 1e-9  # outage probabilities: the series against Umbra's inversion
OUTAGE_ABS = 1e-13


def close(a, b, rel=REL, abs_=1e-9):
    if a is None or b is None:
        return a is None and b is None
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= max(abs_, rel * max(abs(a), abs(b)))


def wrap(a):
    """Angle into (-pi, pi]."""
    a = math.fmod(a + math.pi, 2 * math.pi)
    if a <= 0:
        a += 2 * math.pi
    return a - math.pi


def dist(p, q):
    return math.sqrt((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2)


def alpha(p, q):
    """The angle between the x-axis and the vector from node q to UAV p, in [0, pi] (Fig. 2)."""
    dx, dy, dz = p[0] - q[0], p[1] - q[1], p[2] - q[2]
    return math.atan2(math.sqrt(dy * dy + dz * dz), dx)


class BadInput(Exception):
    pass


class Run:
    """A scenario and the slot states of one run."""

    def __init__(self, sc, rows):
        self.sc = sc
        for section, items in (("uav", sc.get("uav", [])), ("node", sc.get("node", []))):
            for k, item in enumerate(items):
                if "position_geo" in item:
                    raise BadInput(
                        f"{section}[{k}] gives position_geo: pass the run's OUT_DIR/scenario.toml, "
                        "which holds the local positions Umbra resolved")
        if "operating_area" in sc and "footprint_geo" in sc["operating_area"]:
            raise BadInput("operating_area gives footprint_geo: pass the run's OUT_DIR/scenario.toml, "
                           "which holds the local footprint Umbra resolved")
        self.uavs = sc["uav"]
        self.names = [u["name"] for u in self.uavs]
        m = sc["mission"]
        self.K, self.L, self.tau = m["intervals"], m["slots"], m["slot_s"]
        self.steps = self.K * self.L
        ch = sc["channel"]
        self.gain = 10 ** ((ch["tx_power_dbm"] + ch["reference_gain_db"] - ch["noise_dbm"]) / 10) * ch["omega"]
        self.a = ch["path_loss_exponent"]
        self.kf = ch["rician_k"]
        self.eta = sc["disguise"]["eta"]
        self.d_safe = sc["safety"]["d_safe_m"]
        ev = sc["eavesdropping"]
        self.outage = ev.get("criterion", "mean") == "outage"
        self.eps = ev.get("outage_max")
        self.judge = OutageJudge(self.kf, self.eps) if self.outage else None
        self.node_tracks = [node_track(n) for n in sc["node"]]
        self.shapes = [Shape(o) for o in sc.get("obstacle", [])]
        self.area = Area(sc["operating_area"]) if "operating_area" in sc else None
        self.solids = bool(self.shapes) or self.area is not None  # anything (O1)/(O9) applies to
        self.execution = sc.get("execution", {}).get("kind", "ideal")
        self.pos = {}
        for r in rows:
            key = (int(r["step"]), r["uav"])
            if key in self.pos:
                raise BadInput(f"trajectory.csv: duplicate row for {key[1]} at step {key[0]}")
            self.pos[key] = tuple(float(r[c]) for c in ("x_m", "y_m", "z_m", "heading_rad", "t_s"))
        self.text = {(int(r["step"]), r["uav"]): (r["x_m"], r["y_m"], r["z_m"]) for r in rows}
        for s in range(self.steps + 1):
            for n in self.names:
                if (s, n) not in self.pos:
                    raise BadInput(f"trajectory.csv: no row for {n} at step {s}")
                if abs(self.pos[(s, n)][4] - s * self.tau) > 1e-9:
                    raise BadInput(f"trajectory.csv: t_s of {n} at step {s} is not step * tau")
        if len(self.pos) != len(self.names) * (self.steps + 1):
            raise BadInput("trajectory.csv: rows beyond the mission's steps or UAVs")

    def threshold_db(self, step):
        c = self.sc["eavesdropping"]["threshold_db"]
        for ch in self.sc["eavesdropping"].get("schedule", []):
            if ch["from_step"] <= step:
                c = ch["threshold_db"]
        return c

    def exact(self, step, name):
        """A slot state's position as exact Fractions (the decimal text is the float's shortest
        round-trip form, so Fraction(float(text)) is the float itself)."""
        return [Q(float(x)) for x in self.text[(step, name)]]

    def weights(self, positions, q):
        return [self.gain / dist(p, q) ** self.a for p in positions]  # terms of (3)

    def clearance(self, p, t, exact_p=None, exact_t=None):
        """min over obstacles of (O1) and over the operating area of (O9) at p, time t; and whether p
        is strictly inside an obstacle or strictly outside the area (exact)."""
        best, inside = math.inf, False
        if exact_p is None:
            ep = [Q(x) for x in p]
            et = Q(t)
        else:
            ep, et = exact_p, exact_t
        if self.area is not None:
            best = self.area.signed_distance(list(p), ep)
            inside = self.area.point_outside(ep)
        for sh in self.shapes:
            off = sh.track.at_float(t)
            rel = [p[i] - off[i] for i in range(3)]
            eo = sh.track.at(et)
            erel = [ep[i] - eo[i] for i in range(3)]
            best = min(best, sh.signed_distance(rel, erel))
            inside |= sh.point_inside(erel)
        return best, inside


# --- at slot instants ----------------------------------------------------------------------------


def _node_terms(run, P, nodes):
    """With NumPy: dist, alpha and the terms of (3) (Run.weights) of every UAV at P (N points) and
    node at `nodes` (M points), as N x M arrays, and each node's sum(w) over the UAVs; element by
    element the floats dist, alpha, Run.weights and sum give (tools/verify_np.py)."""
    pa = np.asarray(P, dtype=np.float64).reshape(-1, 3)
    qa = np.asarray(nodes, dtype=np.float64).reshape(-1, 3)
    dx, dy, dz = (pa[:, c, None] - qa[None, :, c] for c in range(3))  # p - q
    d = vnp.dist(dx, dy, dz)
    powed = vnp.pow_(d, run.a)
    if not powed.all():
        raise ZeroDivisionError("float division by zero")  # as gain / 0.0 in Run.weights
    w = run.gain / powed
    return {"d": d, "alpha": vnp.alpha(dx, dy, dz), "w": w, "s": vnp.column_sums(w)}


_PAIRS = {}


def _pair_distances(pa, pairs=None):
    """With NumPy: dist(P[i], P[g]) for the pairs (i, g) (all g < i by default) of the points pa."""
    if pairs is None:
        if pa.shape[0] not in _PAIRS:
            _PAIRS[pa.shape[0]] = vnp.lower_pairs(pa.shape[0])
        pairs = _PAIRS[pa.shape[0]]
    i, g = pairs
    return vnp.dist(pa[i, 0] - pa[g, 0], pa[i, 1] - pa[g, 1], pa[i, 2] - pa[g, 2])


def slot_figures(run):
    names, uavs, L, tau = run.names, run.uavs, run.L, run.tau
    M = len(run.node_tracks)
    out = {"intervals": [], "outage": {}}
    viol = {"eavesdropping": 0, "safety": 0, "mean_distance": 0, "dynamics": 0, "start": 0, "obstacle": 0}
    min_clear, ok_flags = math.inf, []
    g_sum, uav_g = 0.0, [0.0] * len(uavs)
    node_ok, node_margin = [0] * M, [math.inf] * M
    share_sum = [[0.0] * len(uavs) for _ in range(M)]
    node_max_p, node_decoded = [0.0] * M, [0.0] * M
    decoded_all, decoded_var, node_var = 0.0, 0.0, [0.0] * M
    uav_md = [math.inf] * len(uavs)
    fast = vnp is not None
    if fast:
        # (N x M) arrays per step; the terms of the previous step are kept, as its positions and
        # the nodes' are this step's `Pb` and `before` (the same floats)
        share_np = np.zeros((M, len(uavs)))
        uav_g = np.zeros(len(uavs))
        md_min = np.array([float(u["mean_distance_min_m"]) for u in uavs])
        prev = None

    def judge(j, m, terms, p_all):
        """Node j at step s of interval iv, with margin m (dB) and its UAVs' terms (a thunk):
        (10), or (O8) under the outage criterion. Returns p_all times its P(decoded), and ok."""
        iv["min_snr"] = min(iv["min_snr"], m)
        node_margin[j] = min(node_margin[j], m)
        if run.outage:
            pr = outage_probability(terms(), c_lin, run.kf)  # (O5), by the series
            out["outage"][(s, j)] = pr
            node_max_p[j] = max(node_max_p[j], pr)
            node_decoded[j] += 1.0 - pr
            node_var[j] += pr * (1.0 - pr)
            p_all *= 1.0 - pr
            ok = pr <= run.eps  # (O8)
        else:
            ok = m >= 0
        node_ok[j] += ok
        return p_all, ok

    for k in range(run.K):
        iv = {"objective": 0.0, "min_snr": math.inf, "min_sep": None, "ok": 0, "md": math.inf, "inside": False}
        sums = [[0.0] * M for _ in uavs] if not fast else None
        if fast:
            sums_np = np.zeros((len(uavs), M))
        for s in range(k * L + 1, (k + 1) * L + 1):
            P = [run.pos[(s, n)][:3] for n in names]
            Pb = [run.pos[(s - 1, n)][:3] for n in names]
            c_db = run.threshold_db(s)
            c_lin = 10 ** (c_db / 10)
            nodes = [tr.at_float(s * tau) for tr in run.node_tracks]
            before = [tr.at_float((s - 1) * tau) for tr in run.node_tracks]
            if run.solids:
                here, any_inside = math.inf, False
                for n, p in zip(names, P):
                    c, inside = run.clearance(p, s * tau, run.exact(s, n), Q(s) * Q(tau))
                    here, any_inside = min(here, c), any_inside or inside
                min_clear = min(min_clear, here)
                if any_inside:
                    viol["obstacle"] += 1
                    iv["inside"] = True
            if fast:
                cur = _node_terms(run, P, nodes)
                if prev is None:
                    prev = _node_terms(run, Pb, before)
                all_ok, p_all = True, 1.0
                W, S = cur["w"], cur["s"]
                share_np += (W / S[None, :]).T  # UAV i's share of F_j, (3)
                for j, sw in enumerate(S.tolist()):
                    m = 10 * math.log10(sw) - c_db  # (3), (10)
                    p_all, ok = judge(j, m, lambda: W[:, j].tolist(), p_all)
                    all_ok &= ok
            else:
                all_ok, p_all = True, 1.0
                for j, q in enumerate(nodes):
                    w = run.weights(P, q)
                    m = 10 * math.log10(sum(w)) - c_db  # (3), (10)
                    for i, wi in enumerate(w):
                        share_sum[j][i] += wi / sum(w)  # UAV i's share of F_j, (3)
                    p_all, ok = judge(j, m, lambda: w, p_all)
                    all_ok &= ok
            if run.outage:
                decoded_all += p_all
                decoded_var += p_all * (1.0 - p_all)
            ok_flags.append(all_ok)
            if all_ok:
                iv["ok"] += 1
            else:
                viol["eavesdropping"] += 1
            step_sep = None
            if fast:
                if len(P) >= 2:
                    step_sep = float(_pair_distances(np.asarray(P, dtype=np.float64)).min())
            else:
                for i in range(len(P)):
                    for h in range(i):
                        d = dist(P[i], P[h])
                        step_sep = d if step_sep is None else min(step_sep, d)
            if step_sep is not None:
                iv["min_sep"] = step_sep if iv["min_sep"] is None else min(iv["min_sep"], step_sep)
                if step_sep < run.d_safe:  # (11)
                    viol["safety"] += 1
            if fast:
                # the same sums in the same order as the loops below: over UAVs, then nodes
                change = run.eta * np.abs(cur["alpha"] - prev["alpha"]) + np.abs(cur["d"] - prev["d"])
                g_sum = vnp.running_sum(g_sum, change / tau)  # (7)
                uav_g = vnp.running_row_sums(uav_g, change / tau)
                iv["objective"] = vnp.running_sum(iv["objective"], change / md_min[:, None])  # (9)
                sums_np += cur["d"]
                prev = cur
                continue
            for i, u in enumerate(uavs):
                for j, q in enumerate(nodes):
                    q0 = before[j]
                    change = run.eta * abs(alpha(P[i], q) - alpha(Pb[i], q0)) + abs(dist(P[i], q) - dist(Pb[i], q0))
                    g_sum += change / tau  # (7)
                    uav_g[i] += change / tau
                    iv["objective"] += change / u["mean_distance_min_m"]  # (9)
                    sums[i][j] += dist(P[i], q)
        if fast:
            if M:
                margins = sums_np / L - md_min[:, None]  # (12)
                iv["md"] = min(iv["md"], float(margins.min()))
                for i, low in enumerate(margins.min(axis=1).tolist()):
                    uav_md[i] = min(uav_md[i], low)
                viol["mean_distance"] += int(np.count_nonzero(margins < 0))
        else:
            for i, u in enumerate(uavs):
                for j in range(M):
                    margin = sums[i][j] / L - u["mean_distance_min_m"]  # (12)
                    iv["md"] = min(iv["md"], margin)
                    uav_md[i] = min(uav_md[i], margin)
                    viol["mean_distance"] += margin < 0
        iv["feasible"] = (iv["ok"] == L and (iv["min_sep"] is None or iv["min_sep"] >= run.d_safe)
                          and iv["md"] >= 0 and not iv["inside"])
        out["intervals"].append(iv)

    if fast:
        share_sum, uav_g = share_np.tolist(), uav_g.tolist()

    # (13): each step moves V*tau along the previous heading, climbs by -W*tau, 0 or +W*tau,
    # turns by -U*tau, 0 or +U*tau, and stays in the altitude band.
    zmin, zmax = run.sc["airspace"]["z_min_m"], run.sc["airspace"]["z_max_m"]
    for u in uavs:
        V, W, U = u["speed_mps"] * tau, u["climb_rate_mps"] * tau, u["turn_rate_rps"] * tau
        for s in range(1, run.steps + 1):
            x0, y0, z0, h0, _ = run.pos[(s - 1, u["name"])]
            x1, y1, z1, h1, _ = run.pos[(s, u["name"])]
            exy = math.hypot(x1 - (x0 + V * math.cos(h0)), y1 - (y0 + V * math.sin(h0)))
            ez = min(abs((z1 - z0) - w) for w in (-W, 0.0, W))
            eh = min(abs(wrap(h1 - h0 - du)) for du in (-U, 0.0, U))
            # Each recorded position may be off by the evaluator's default tolerance of 1e-6 m,
            # so a step by twice that, and an altitude by the tolerance (docs/model.md).
            if math.hypot(exy, ez) > 2e-6 or eh > 1e-9 or not (zmin - 1e-6 <= z1 <= zmax + 1e-6):
                viol["dynamics"] += 1
        x, y, z, h, _ = run.pos[(0, u["name"])]
        sx, sy, sz = (list(u["position_m"]) + [0.0])[:3]
        if math.dist((x, y, z), (sx, sy, sz)) > 1e-6 or abs(wrap(h - u["heading_rad"])) > 1e-9:
            viol["start"] += 1

    steps = run.steps
    M_ = max(M, 1)
    first_ok = next((i + 1 for i, f in enumerate(ok_flags) if f), None)
    last_bad = max((i + 1 for i, f in enumerate(ok_flags) if not f), default=0)
    acquisition = last_bad + 1 if last_bad < steps else None
    out.update(
        min_obstacle_clearance_m=min_clear if run.solids else None,
        eavesdropping_ratio=sum(ok_flags) / steps,
        mean_disguise=g_sum / (steps * len(uavs) * M_),
        objective=sum(iv["objective"] for iv in out["intervals"]),
        min_snr_margin_db=min(iv["min_snr"] for iv in out["intervals"]),
        min_separation_m=min((iv["min_sep"] for iv in out["intervals"] if iv["min_sep"] is not None), default=None),
        min_mean_distance_margin_m=min(iv["md"] for iv in out["intervals"]),
        infeasible_intervals=sum(not iv["feasible"] for iv in out["intervals"]),
        violations=viol,
        per_node=[{"eavesdropping_ratio": node_ok[j] / steps, "min_snr_margin_db": node_margin[j],
                   "uav_snr_share": [x / steps for x in share_sum[j]]} for j in range(M)],
        per_uav=[{"mean_disguise": uav_g[i] / (steps * M_), "min_mean_distance_margin_m": uav_md[i]}
                 for i in range(len(uavs))],
        acquisition_step=acquisition,
        time_to_first_eavesdrop_s=first_ok * run.tau if first_ok else None,
        eavesdropping_ratio_after_first_eavesdrop=(
            sum(ok_flags[first_ok - 1:]) / (steps - first_ok + 1) if first_ok else None),
        eavesdropping_ratio_after_acquisition=1.0 if acquisition else None,
    )
    if run.outage:
        out["max_outage_probability"] = max(node_max_p)
        out["node_max_outage"] = node_max_p
        out["decoded_expected"] = decoded_all / steps
        out["decoded_var"] = decoded_var / steps ** 2
        out["node_decoded_expected"] = [x / steps for x in node_decoded]
        out["node_decoded_var"] = [x / steps ** 2 for x in node_var]
    return out


# --- between slots -------------------------------------------------------------------------------


def read_track(path, run):
    """track.csv of a flown run: positions per UAV per fine instant, and the recorded airspeed."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        want = ["t_s", "uav", "x_m", "y_m", "z_m", "heading_rad", "speed_mps"]
        if reader.fieldnames != want:
            raise BadInput(f"{path}: header {reader.fieldnames}, expected {want}")
        per = {n: [] for n in run.names}
        for r in reader:
            per[r["uav"]].append((float(r["t_s"]), (r["x_m"], r["y_m"], r["z_m"]),
                                  float(r["heading_rad"]), float(r["speed_mps"])))
    return per


def continuous_figures(run, n, source, track=None):
    """metrics.json's `continuous` figures, recomputed at the same fine instants (n per slot), and
    the exact segment checks. `track`: read_track's result for a flown run, else (13)'s segments."""
    names, tau, L = run.names, run.tau, run.L
    h = tau / n
    total = run.steps * n
    M = len(run.node_tracks)
    uavs = run.uavs
    if track is not None:
        for nm in names:
            if len(track[nm]) != total + 1:
                raise BadInput(f"track.csv: {len(track[nm])} rows for {nm}, expected {total + 1}")
        fpos = [[tuple(float(x) for x in track[nm][k][1]) for k in range(total + 1)] for nm in names]
        epos = lambda i, k: [Q(float(x)) for x in track[names[i]][k][1]]  # noqa: E731
    else:
        slot = [[run.pos[(s, nm)][:3] for s in range(run.steps + 1)] for nm in names]

        def seg_point(i, k):
            l, r = divmod(k, n)
            if r == 0:
                return slot[i][l]
            a, b = slot[i][l], slot[i][l + 1]
            f = r / n
            return tuple(a[c] + f * (b[c] - a[c]) for c in range(3))

        if vnp is None:
            fpos = [[seg_point(i, k) for k in range(total + 1)] for i in range(len(names))]
        epos = None
    F = None
    if vnp is not None:
        if track is not None:
            F = np.asarray(fpos, dtype=np.float64).reshape(len(names), total + 1, 3)
        else:
            # seg_point's floats: a + f * (b - a), f = r / n, elementwise; the slot states themselves at r = 0
            S = np.asarray(slot, dtype=np.float64).reshape(len(names), run.steps + 1, 3)
            F = np.empty((len(names), total + 1, 3))
            F[:, ::n] = S
            for r in range(1, n):
                F[:, r:total:n] = S[:, :-1] + (r / n) * (S[:, 1:] - S[:, :-1])
            fpos = F.tolist() if run.solids else None
    counts = {"eavesdropping": 0, "safety": 0, "mean_distance": 0, "obstacle": 0}
    per_iv = [{"eavesdropping": 0, "safety": 0, "obstacle": 0, "separation": 0, "obstacle_segments": 0}
              for _ in range(run.K)]
    ok_instants, min_margin, min_sep, min_clear = 0, math.inf, None, math.inf
    change_sum, min_md = 0.0, math.inf
    sums = [[0.0] * M for _ in uavs]
    nodes_prev = [tr.at_float(0.0) for tr in run.node_tracks]
    if F is not None:
        # the same figures with NumPy (tools/verify_np.py): per instant, N x M arrays of dist, alpha
        # and the terms of (3) in the loops' order; the previous instant's are kept, as its
        # positions and the nodes' are this instant's `Pb` and `nodes_prev` (the same floats)
        seps = _instant_separations(F, n, run.steps, run.d_safe)
        md_min = np.array([float(u["mean_distance_min_m"]) for u in uavs])
        prev = _node_terms(run, F[:, 0], nodes_prev)
        sums_np = np.zeros((len(uavs), M))
    for k in range(1, total + 1) if F is not None else ():
        t = k * h
        step = -(-k // n)
        c_db = run.threshold_db(step)
        c_lin = 10 ** (c_db / 10)
        nodes = [tr.at_float(t) for tr in run.node_tracks]
        cur = _node_terms(run, F[:, k], nodes)
        all_ok = True
        for j, sw in enumerate(cur["s"].tolist()):
            m = 10 * math.log10(sw) - c_db
            min_margin = min(min_margin, m)
            ok = run.judge.holds(cur["w"][:, j].tolist(), c_lin) if run.outage else m >= 0  # (4), or (O8)
            all_ok &= ok
        ok_instants += all_ok
        counts["eavesdropping"] += not all_ok
        iv = per_iv[(step - 1) // L]
        iv["eavesdropping"] += not all_ok
        sep = seps[k] if seps is not None else None
        if sep is not None:
            min_sep = sep if min_sep is None else min(min_sep, sep)
            counts["safety"] += sep < run.d_safe  # (5)
            iv["safety"] += sep < run.d_safe
        if run.solids:
            P = [fpos[i][k] for i in range(len(names))]
            here, any_inside = math.inf, False
            for i, p in enumerate(P):
                c, inside = run.clearance(p, t, epos(i, k) if epos else None, Q(k) * Q(tau) / n if epos else None)
                here, any_inside = min(here, c), any_inside or inside
            min_clear = min(min_clear, here)
            counts["obstacle"] += any_inside
            iv["obstacle"] += any_inside
        change_sum = vnp.running_sum(
            change_sum, run.eta * np.abs(cur["alpha"] - prev["alpha"]) + np.abs(cur["d"] - prev["d"]))
        sums_np += cur["d"]
        prev = cur
        if k % (n * L) == 0:
            if M:
                margins = sums_np / (n * L) - md_min[:, None]  # (6), sampled
                min_md = min(min_md, float(margins.min()))
                counts["mean_distance"] += int(np.count_nonzero(margins < 0))
            sums_np = np.zeros((len(uavs), M))
    if F is None:
        for k in range(1, total + 1):
            t = k * h
            step = -(-k // n)
            c_db = run.threshold_db(step)
            c_lin = 10 ** (c_db / 10)
            P = [fpos[i][k] for i in range(len(names))]
            Pb = [fpos[i][k - 1] for i in range(len(names))]
            nodes = [tr.at_float(t) for tr in run.node_tracks]
            all_ok = True
            for j, q in enumerate(nodes):
                w = run.weights(P, q)
                m = 10 * math.log10(sum(w)) - c_db
                min_margin = min(min_margin, m)
                ok = run.judge.holds(w, c_lin) if run.outage else m >= 0  # (4), or (O8) at every instant
                all_ok &= ok
            ok_instants += all_ok
            counts["eavesdropping"] += not all_ok
            iv = per_iv[(step - 1) // L]
            iv["eavesdropping"] += not all_ok
            sep = None
            for i in range(len(P)):
                for g in range(i):
                    d = dist(P[i], P[g])
                    sep = d if sep is None else min(sep, d)
            if sep is not None:
                min_sep = sep if min_sep is None else min(min_sep, sep)
                counts["safety"] += sep < run.d_safe  # (5)
                iv["safety"] += sep < run.d_safe
            if run.solids:
                here, any_inside = math.inf, False
                for i, p in enumerate(P):
                    c, inside = run.clearance(p, t, epos(i, k) if epos else None, Q(k) * Q(tau) / n if epos else None)
                    here, any_inside = min(here, c), any_inside or inside
                min_clear = min(min_clear, here)
                counts["obstacle"] += any_inside
                iv["obstacle"] += any_inside
            for i in range(len(uavs)):
                for j, q in enumerate(nodes):
                    q0 = nodes_prev[j]
                    change_sum += run.eta * abs(alpha(P[i], q) - alpha(Pb[i], q0)) + abs(dist(P[i], q) - dist(Pb[i], q0))
                    sums[i][j] += dist(P[i], q)
            nodes_prev = nodes
            if k % (n * L) == 0:
                for i, u in enumerate(uavs):
                    for j in range(M):
                        margin = sums[i][j] / (n * L) - u["mean_distance_min_m"]  # (6), sampled
                        min_md = min(min_md, margin)
                        counts["mean_distance"] += margin < 0
                sums = [[0.0] * M for _ in uavs]
    out = {
        "source": source,
        "samples": total,
        "eavesdropping_time_ratio": ok_instants / total,
        "min_snr_margin_db": min_margin,
        "min_separation_m": min_sep,
        "min_mean_distance_margin_m": min_md,
        "mean_disguise": change_sum / h / (total * len(uavs) * max(M, 1)),
        "min_obstacle_clearance_m": min_clear if run.solids else None,
        "counts": counts,
        "per_interval": per_iv,
    }
    # Exact checks over straight segments: (13)'s slot segments, or the flown fine steps.
    if track is not None:
        seg_n, seg_pos = total, lambda i, k: epos(i, k)  # noqa: E731
        seg_t = lambda k: Q(k) * Q(tau) / n  # noqa: E731
        fp = fpos
        seg_iv = lambda k: (-(-k // n) - 1) // L  # noqa: E731
    else:
        seg_n, seg_pos = run.steps, lambda i, k: run.exact(k, names[i])  # noqa: E731
        seg_t = lambda k: Q(k) * Q(tau)  # noqa: E731
        fp = [[run.pos[(s, nm)][:3] for s in range(run.steps + 1)] for nm in names]
        seg_iv = lambda k: (k - 1) // L  # noqa: E731
    fp_np = None
    if vnp is not None:
        fp_np = np.asarray(fp, dtype=np.float64).reshape(len(names), seg_n + 1, 3)
    out.update(exact_segments(run, seg_n, seg_pos, seg_t, fp, min_clear, per_iv, seg_iv,
                              fp_np, n if track is not None else 1))
    if track is not None:
        out["bounds_violations"] = bounds_violations(run, track, h)
    return out


def exact_segments(run, count, exact_pos, exact_t, fpos, clearance_upper, per_iv, seg_iv, fpos_np=None, group=1):
    """Over `count` straight segments per UAV: (UAV, segment) pairs entering an obstacle (O2) or
    leaving the operating area (O9) (each pair once), the least (O1)/(O9) over them, and the
    closest approach of each pair of UAVs per segment; each also counted in per_iv[seg_iv(segment)],
    its interval. `fpos_np`: fpos as an array, for the pairs with NumPy (`group` segments a slot)."""
    entering, entering_list = 0, []
    best = clearance_upper
    for i, nm in enumerate(run.names):
        for k in range(1, count + 1):
            fa, fb = fpos[i][k - 1], fpos[i][k]
            a = b = None
            hit = False
            for sh in run.shapes:
                ta, tb = float(exact_t(k - 1)), float(exact_t(k))
                oa, ob = sh.track.at_float(ta), sh.track.at_float(tb)
                span = max(abs(oa[c] - ob[c]) for c in range(3))
                ra = [fa[c] - oa[c] for c in range(3)]
                rb = [fb[c] - ob[c] for c in range(3)]
                gap = bbox_gap(sh, [min(ra[c], rb[c]) - span for c in range(3)], [max(ra[c], rb[c]) + span for c in range(3)])
                if gap > 1.0 and gap > best + 1.0:
                    continue  # neither entering nor closer than the best so far
                if a is None:
                    a, b = exact_pos(i, k - 1), exact_pos(i, k)
                t0, t1 = exact_t(k - 1), exact_t(k)
                enters = segment_enters(sh, a, b, t0, t1)
                hit |= enters
                for pa, pb in relative_pieces(sh, a, b, t0, t1):
                    if enters or bbox_gap(sh, [float(x) for x in pa], [float(x) for x in pb]) < best:
                        best = min(best, min_signed_distance(sh, pa, pb))
            if run.area is not None:
                if a is None:
                    a, b = exact_pos(i, k - 1), exact_pos(i, k)
                leaves = run.area.segment_leaves(a, b)
                hit |= leaves
                # a segment inside the area keeps at least the least (O9) at its ends minus its
                # length from the area's outside: only a nearer one can lower the best
                if leaves or area_could_lower(run.area, fa, fb, best):
                    best = min(best, run.area.min_signed_distance(a, b))
            if hit:
                entering += 1
                per_iv[seg_iv(k)]["obstacle_segments"] += 1
                if len(entering_list) < 20:
                    entering_list.append((nm, k))
    pairs_below, exact_min_sep = 0, None
    if fpos_np is not None and vnp is not None:
        pairs_below, exact_min_sep = _segment_pairs_np(run, fpos_np, count, group, per_iv, seg_iv)
    for k in range(1, count + 1) if fpos_np is None or vnp is None else ():
        for i in range(len(run.names)):
            for g in range(i):
                d = pair_min_distance(fpos[i][k - 1], fpos[i][k], fpos[g][k - 1], fpos[g][k])
                exact_min_sep = d if exact_min_sep is None else min(exact_min_sep, d)
                pairs_below += d < run.d_safe
                per_iv[seg_iv(k)]["separation"] += d < run.d_safe
    return {
        "obstacle_segments": entering if run.solids else None,
        "entering": entering_list,
        "exact_min_obstacle_clearance_m": best if run.solids else None,
        "exact_min_separation_m": exact_min_sep,
        "separation_segments": pairs_below,
    }


# Pruning UAV pairs (with NumPy). A pair whose boxes (over a slot's positions) are more than
# `radius` apart is farther than `radius` at every instant of the slot and on every segment in
# it, so it cannot be below d_safe nor below a minimum already found, when radius >= both. The
# distances are computed in floats from the same float points: each coordinate difference and
# each square, sum and square root is off by a few ulp at most, i.e. by far less than
# 1e-9 * (radius + the largest coordinate) + 1 m, the slack added to `radius` before pruning. The
# minimum is never pruned against a guess: `radius` starts from d_safe and from a value that is
# itself one of the minimised terms (a full minimum over all pairs at some instants/segments).


def _prune_radius(threshold, points):
    return threshold + 1.0 + 1e-9 * (threshold + float(np.abs(points).max(initial=0.0)))


def _instant_separations(F, n, steps, d_safe):
    """With NumPy: for each fine instant k (index; F is N x (steps*n + 1) x 3) the least dist over
    the pairs of UAVs, or math.inf where every pair is provably farther than both d_safe and the
    least over all instants (so neither that least nor any count of (5) changes); None for < 2 UAVs."""
    N, total = F.shape[0], steps * n
    if N < 2:
        return None
    if total == 0:
        return [None]
    upper = math.inf  # the least over all pairs at the slot instants, one of the minimised terms
    for k in range(n, total + 1, n):
        upper = min(upper, float(_pair_distances(F[:, k]).min()))
    threshold = max(d_safe, upper)
    radius = _prune_radius(threshold, F)
    seps = [None] * (total + 1)
    for l in range(steps):
        block = F[:, l * n:(l + 1) * n + 1]
        i, g = vnp.close_pairs(block.min(axis=1), block.max(axis=1), radius)
        if i.size == 0:
            for k in range(l * n + 1, (l + 1) * n + 1):
                seps[k] = math.inf
            continue
        a, b = F[i, l * n + 1:(l + 1) * n + 1], F[g, l * n + 1:(l + 1) * n + 1]  # pairs x n x 3
        least = vnp.dist(a[..., 0] - b[..., 0], a[..., 1] - b[..., 1], a[..., 2] - b[..., 2]).min(axis=0)
        for r, d in enumerate(least.tolist()):
            seps[l * n + 1 + r] = d
    if min(seps[1:]) > threshold:
        raise AssertionError("pruned separation above its bound")  # cannot happen: upper is a term
    return seps


def _segment_pairs_np(run, fp, count, group, per_iv, seg_iv):
    """With NumPy: exact_segments' closest approaches of the UAV pairs per segment (fp: N x
    (count + 1) x 3, `group` segments a slot): the count of (pair, segment) below d_safe (also per
    interval) and the least, pair_min_distance's floats; pairs provably farther than both d_safe
    and a least already found are pruned (see above)."""
    N = fp.shape[0]
    if N < 2 or count == 0:
        return 0, None
    below, least = 0, math.inf

    def tally(k, d):
        nonlocal below, least
        b = int(np.count_nonzero(d < run.d_safe))
        below += b
        per_iv[seg_iv(k)]["separation"] += b
        if d.size:
            least = min(least, float(d.min()))

    i_all, g_all = vnp.lower_pairs(N)
    firsts = range(1, count + 1, group)
    for k in firsts:  # every pair on the first segment of each slot: the bound pruning starts from
        tally(k, vnp.pair_min_distance(fp[i_all, k - 1], fp[i_all, k], fp[g_all, k - 1], fp[g_all, k]))
    if group > 1:
        radius = _prune_radius(max(run.d_safe, least), fp)
        for k0 in firsts:
            block = fp[:, k0 - 1:min(count, k0 + group - 1) + 1]
            i, g = vnp.close_pairs(block.min(axis=1), block.max(axis=1), radius)
            for k in range(k0 + 1, min(count, k0 + group - 1) + 1):
                tally(k, vnp.pair_min_distance(fp[i, k - 1], fp[i, k], fp[g, k - 1], fp[g, k]))
    return below, least


def area_could_lower(area, fa, fb, best):
    """A cheap float test: whether the least (O9) over segment fa-fb could be below `best` (+1 m of
    slack). (O9) is 1-Lipschitz, so along the segment it stays above its value at an end minus
    the segment's length."""
    length = math.dist(fa, fb)
    lower = max(area.signed_distance(list(p), [Q(x) for x in p]) for p in (fa, fb)) - length
    return lower <= best + 1.0


def bounds_violations(run, track, h):
    """Fine samples of a flown track breaking a bound of (1) (docs/flight.md: speed in [0, V_i],
    |wrap(dtheta)|/h <= U_i, |dz|/h <= W_i, each with 1e-9 relative and absolute slack; z in band)."""
    zmin, zmax = run.sc["airspace"]["z_min_m"], run.sc["airspace"]["z_max_m"]
    over = lambda x, lim: x > lim * (1 + 1e-9) + 1e-9  # noqa: E731
    bad = 0
    for u in run.uavs:
        rows = track[u["name"]]
        for k, (_, p, hd, v) in enumerate(rows):
            z = float(p[2])
            b = not (zmin <= z <= zmax) or v < 0 or over(v, u["speed_mps"])
            if k > 0:
                _, p0, h0, _ = rows[k - 1]
                b |= over(abs(wrap(hd - h0)) / h, u["turn_rate_rps"])
                b |= over(abs(z - float(p0[2])) / h, u["climb_rate_mps"])
            bad += b
    return bad


# --- comparison ----------------------------------------------------------------------------------


class Checker:
    def __init__(self):
        self.failures = []
        self.notes = []

    def check(self, name, ours, theirs, rel=REL, abs_=1e-9):
        if isinstance(ours, float) or isinstance(theirs, float):
            good = close(ours, theirs, rel, abs_)
        else:
            good = ours == theirs
        if not good:
            self.failures.append(f"{name}: recomputed {ours!r}, file says {theirs!r}")
        return good


def compare_slots(run, mine, metrics, ivs, outage_rows, ck):
    keys = ["eavesdropping_ratio", "mean_disguise", "objective", "min_snr_margin_db", "min_separation_m",
            "min_mean_distance_margin_m", "infeasible_intervals", "acquisition_step", "time_to_first_eavesdrop_s",
            "eavesdropping_ratio_after_first_eavesdrop", "eavesdropping_ratio_after_acquisition"]
    for key in keys:
        if key in metrics:
            ck.check(key, mine[key], metrics[key])
    v = metrics["violations"]
    for key in ("eavesdropping", "safety", "mean_distance", "dynamics", "start"):
        ck.check(f"violations.{key}", mine["violations"][key], v[key])
    ck.check("start_matches_scenario", mine["violations"]["start"] == 0, metrics["start_matches_scenario"])
    ck.check("dynamics.violations", mine["violations"]["dynamics"], metrics["dynamics"]["violations"])
    if run.solids:
        ck.check("min_obstacle_clearance_m", mine["min_obstacle_clearance_m"], metrics["min_obstacle_clearance_m"])
        ck.check("violations.obstacle", mine["violations"]["obstacle"], v["obstacle"])
    total = sum(mine["violations"][k] for k in mine["violations"] if k != "obstacle" or run.solids)
    ck.check("violations.total", total, v["total"])
    for j, (pn, node) in enumerate(zip(mine["per_node"], metrics["per_node"])):
        for key in ("eavesdropping_ratio", "min_snr_margin_db"):
            ck.check(f"per_node[{node['name']}].{key}", pn[key], node[key])
        theirs = node.get("uav_snr_share")
        if not isinstance(theirs, list) or len(theirs) != len(pn["uav_snr_share"]):
            ck.failures.append(f"per_node[{node['name']}].uav_snr_share: want {len(pn['uav_snr_share'])} numbers, "
                               f"file says {theirs!r}")
        else:
            for uav, ours, t in zip(run.uavs, pn["uav_snr_share"], theirs):
                ck.check(f"per_node[{node['name']}].uav_snr_share[{uav['name']}]", ours, t)
        if run.outage:
            ck.check(f"per_node[{node['name']}].max_outage_probability", mine["node_max_outage"][j],
                     node["max_outage_probability"], OUTAGE_REL, OUTAGE_ABS)
            check_decoded(ck, f"per_node[{node['name']}].decoded_fraction", node["decoded_fraction"],
                          mine["node_decoded_expected"][j], mine["node_decoded_var"][j], metrics["fading_draws"])
    for i, (pu, uav) in enumerate(zip(mine["per_uav"], metrics["per_uav"])):
        for key in ("mean_disguise", "min_mean_distance_margin_m"):
            ck.check(f"per_uav[{uav['name']}].{key}", pu[key], uav[key])
    if run.outage:
        ck.check("criterion", "outage", metrics.get("criterion"))
        ck.check("outage_max", run.eps, metrics.get("outage_max"))
        ck.check("max_outage_probability", mine["max_outage_probability"], metrics["max_outage_probability"],
                 OUTAGE_REL, OUTAGE_ABS)
        check_decoded(ck, "decoded_fraction", metrics["decoded_fraction"], mine["decoded_expected"],
                      mine["decoded_var"], metrics["fading_draws"])
        if outage_rows is None:
            ck.failures.append("outage.csv is missing under the outage criterion")
        else:
            names = [n["name"] for n in run.sc["node"]]
            ck.check("outage.csv rows", len(outage_rows), run.steps * len(names))
            worst = 0.0
            for r in outage_rows:
                s, j = int(r["step"]), names.index(r["node"])
                theirs, ours = float(r["outage_probability"]), mine["outage"][(s, j)]
                worst = max(worst, abs(ours - theirs) / max(abs(theirs), 1e-300) if theirs else abs(ours))
                ck.check(f"outage.csv step {s} {r['node']}", ours, theirs, OUTAGE_REL, OUTAGE_ABS)
            mine["outage_csv_worst_rel"] = worst
    if ivs is None:
        ck.notes.append("no intervals.csv: interval rows not compared")
        return
    ck.check("interval rows", len(mine["intervals"]), len(ivs))
    for k, (iv, row) in enumerate(zip(mine["intervals"], ivs)):
        ck.check(f"interval {k} objective", iv["objective"], float(row["objective"]))
        ck.check(f"interval {k} min_snr_margin_db", iv["min_snr"], float(row["min_snr_margin_db"]))
        sep = float(row["min_separation_m"]) if row["min_separation_m"] else None
        ck.check(f"interval {k} min_separation_m", iv["min_sep"], sep)
        ck.check(f"interval {k} min_mean_distance_margin_m", iv["md"], float(row["min_mean_distance_margin_m"]))
        ck.check(f"interval {k} feasible", iv["feasible"], row["feasible"] == "true")


def check_decoded(ck, name, observed, expected, var_mean, draws):
    """The decoded fraction is a mean of independent seeded draws: it must lie within 6 standard
    deviations of its expectation, the mean of 1 - P(F_j < C) (of the product over nodes)."""
    sd = math.sqrt(var_mean / draws)
    if sd == 0.0:
        ck.check(name, expected, observed, 1e-12, 1e-12)
    elif abs(observed - expected) > 6.0 * sd + 1e-12:
        ck.failures.append(f"{name}: {observed!r} is {abs(observed - expected) / sd:.1f} standard deviations from "
                           f"its expectation {expected!r}")


def compare_continuous(run, cont, theirs, ck):
    ck.check("continuous.samples", cont["samples"], theirs["samples"])
    for key in ("eavesdropping_time_ratio", "min_snr_margin_db", "min_separation_m", "min_mean_distance_margin_m",
                "mean_disguise"):
        ck.check(f"continuous.{key}", cont[key], theirs[key])
    for key in ("eavesdropping", "safety", "mean_distance"):
        ck.check(f"continuous.violations.{key}", cont["counts"][key], theirs["violations"][key])
    if run.solids:
        ck.check("continuous.violations.obstacle", cont["counts"]["obstacle"], theirs["violations"]["obstacle"])
        ck.check("continuous.obstacle_segments (exact)", cont["obstacle_segments"], theirs["obstacle_segments"])
        # docs/model.md defines it over the fine instants; the least (O1) over the whole segments
        # is accepted too (and is what the instants approach from above).
        exact, sampled, file = (cont["exact_min_obstacle_clearance_m"], cont["min_obstacle_clearance_m"],
                                theirs["min_obstacle_clearance_m"])
        if exact > sampled + 1e-9:
            ck.failures.append(f"exact least (O1) over the segments {exact!r} is above the sampled {sampled!r}")
        if close(file, exact, REL, 1e-6):
            pass
        elif close(file, sampled):
            if sampled - exact > 1e-6:
                ck.notes.append(f"continuous.min_obstacle_clearance_m {file:.6f} m is (O1) at the fine instants; "
                                f"over the segments it is {exact:.6f} m (the instants miss {sampled - exact:.6f} m)")
        else:
            ck.failures.append(f"continuous.min_obstacle_clearance_m: file says {file!r}; recomputed {sampled!r} at "
                               f"the fine instants, {exact!r} over the segments")
    if cont["source"] == "segments":
        ck.check("continuous.max_tracking_error_m", 0.0, theirs["max_tracking_error_m"])
        ck.check("continuous.bounds", None, theirs["bounds"])
    elif "bounds_violations" in cont:
        ck.check("continuous.bounds.violations", cont["bounds_violations"], theirs["bounds"]["violations"])
    if cont["exact_min_separation_m"] is not None and theirs["min_separation_m"] is not None:
        if cont["exact_min_separation_m"] > theirs["min_separation_m"] + 1e-9:
            ck.failures.append(f"exact closest approach {cont['exact_min_separation_m']!r} is above the sampled "
                               f"{theirs['min_separation_m']!r}")


def verify(scenario_path, out_dir):
    """Recompute a run; returns a report dict (figures, violations, failures, notes)."""
    with open(scenario_path, "rb") as f:
        sc = tomllib.load(f)
    with open(os.path.join(out_dir, "trajectory.csv"), newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames != ["step", "t_s", "uav", "x_m", "y_m", "z_m", "heading_rad"]:
            raise BadInput(f"trajectory.csv: header {reader.fieldnames}")
        rows = list(reader)
    with open(os.path.join(out_dir, "metrics.json")) as f:
        metrics = json.load(f)
    ivs = None
    if os.path.exists(os.path.join(out_dir, "intervals.csv")):
        with open(os.path.join(out_dir, "intervals.csv"), newline="") as f:
            ivs = list(csv.DictReader(f))
    outage_rows = None
    if os.path.exists(os.path.join(out_dir, "outage.csv")):
        with open(os.path.join(out_dir, "outage.csv"), newline="") as f:
            outage_rows = list(csv.DictReader(f))
    run = Run(sc, rows)
    ck = Checker()
    mine = slot_figures(run)
    compare_slots(run, mine, metrics, ivs, outage_rows, ck)
    flown = metrics.get("execution") == "flight"
    cont = None
    theirs = metrics.get("continuous")
    if theirs:
        n = max(1, round(run.tau / theirs["step_s"]))
        track_path = os.path.join(out_dir, "track.csv")
        if theirs["source"] == "flight":
            if os.path.exists(track_path):
                cont = continuous_figures(run, n, "flight", read_track(track_path, run))
                ck.notes.append("between slots: recomputed over track.csv's fine steps (the flown track); "
                                "max_tracking_error_m needs the plan and is not recomputed")
            else:
                ck.notes.append("between slots: flown, but no track.csv; taken from metrics.json")
        else:
            cont = continuous_figures(run, n, "segments")
        if cont is not None:
            compare_continuous(run, cont, theirs, ck)
    else:
        ck.notes.append("metrics.json has no continuous section: between-slot figures not compared")
    # Constraint violations, as this checker counts them.
    v = dict(mine["violations"])
    if flown:
        v["dynamics"] = 0  # a flown run is not (13) (docs/flight.md); its bounds of (1) count instead
    slot_total = sum(v[k] for k in ("eavesdropping", "safety", "mean_distance", "dynamics", "start", "obstacle"))
    between = {}
    if cont is not None:
        between = {
            "eavesdropping_instants": cont["counts"]["eavesdropping"],
            "separation": cont["separation_segments"],
            "obstacle_segments": cont["obstacle_segments"] or 0,
            "bounds": cont.get("bounds_violations", 0),
            "mean_distance_6": cont["counts"]["mean_distance"],
        }
    elif theirs:  # flown without track.csv: metrics.json's figures
        between = {
            "eavesdropping_instants": theirs["violations"]["eavesdropping"],
            "separation": theirs["violations"]["safety"],
            "obstacle_segments": theirs.get("obstacle_segments") or 0,
            "bounds": (theirs.get("bounds") or {}).get("violations", 0),
            "mean_distance_6": theirs["violations"]["mean_distance"],
        }
    between_total = sum(x for k, x in between.items() if k != "mean_distance_6")
    rep = {
        "scenario": scenario_path,
        "out_dir": out_dir,
        "execution": metrics.get("execution"),
        "E": mine["eavesdropping_ratio"],
        "D": mine["mean_disguise"],
        "slot_violations": v,
        "slot_violation_total": slot_total,
        "between_violations": between,
        "between_violation_total": between_total,
        "between_source": (cont or {}).get("source") or (theirs or {}).get("source"),
        "min_obstacle_clearance_m": mine["min_obstacle_clearance_m"],
        "exact_min_obstacle_clearance_m": (cont or {}).get("exact_min_obstacle_clearance_m"),
        "exact_min_separation_m": (cont or {}).get("exact_min_separation_m"),
        "entering": (cont or {}).get("entering", []),
        "outage_csv_worst_rel": mine.get("outage_csv_worst_rel"),
        "infeasible_intervals": mine["infeasible_intervals"],
        # per interval: feasible at slots by this checker ((10)/(O8), (11), (12), obstacles), and
        # the between-slot counts (fine instants, segments) that fall in it
        "interval_feasible": [iv["feasible"] for iv in mine["intervals"]],
        "interval_between": (cont or {}).get("per_interval"),
        "failures": ck.failures,
        "notes": ck.notes,
    }
    if run.area is not None:
        rep["operating_area"] = run.area.name
    return rep


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("out_dir")
    ap.add_argument("--require-feasible", action="store_true",
                    help="exit 1 also when a constraint is broken (at slots or between slots)")
    ap.add_argument("--json", metavar="FILE", help="write the report as JSON")
    ap.add_argument("--quiet", action="store_true", help="print only disagreements and violations")
    args = ap.parse_args(argv)
    try:
        rep = verify(args.scenario, args.out_dir)
    except (BadInput, OSError, KeyError, ValueError, tomllib.TOMLDecodeError) as e:
        print(f"{args.out_dir}: cannot verify: {e.__class__.__name__}: {e}", file=sys.stderr)
        return 2
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rep, f, indent=1, default=str)
    status = 0
    if rep["failures"]:
        print(f"{args.out_dir}: {len(rep['failures'])} figure(s) disagree:")
        for line in rep["failures"]:
            print("  " + line)
        status = 1
    else:
        print(f"{args.out_dir}: all figures reproduced from trajectory.csv "
              f"(E {rep['E']:.3f}, D {rep['D']:.4f}, {rep['infeasible_intervals']} infeasible intervals)")
    if not args.quiet:
        for line in rep["notes"]:
            print("  note: " + line)
    broken = {k: x for k, x in rep["slot_violations"].items() if x}
    broken_between = {k: x for k, x in rep["between_violations"].items() if x}
    if broken or broken_between:
        print(f"  constraints broken: at slots {broken or 'none'}; between slots {broken_between or 'none'}")
        if rep["entering"]:
            what = "entering an obstacle" + (" or leaving the operating area" if rep.get("operating_area") else "")
            print(f"  segments {what} (UAV, step): " +
                  ", ".join(f"({u}, {k})" for u, k in rep["entering"]))
        if args.require_feasible and (rep["slot_violation_total"] or rep["between_violation_total"]):
            status = 1
    return status


if __name__ == "__main__":
    sys.exit(main())
