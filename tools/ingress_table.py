#!/usr/bin/env python3
"""The ingress table of docs/planners.md, measured: every scenario of scenarios/ingress/ flown
by rrt (and, for the E columns, rrt-paper and random) over a range of seeds.

    python3 tools/ingress_table.py [--umbra target/release/umbra] [--seeds 1-20] [--jobs 2]
                                   [--out DIR] [--check] [SCENARIO ...]

For each scenario and seed it runs `umbra run SCENARIO --planner P --seed S --out DIR/...` and
reads metrics.json. Per scenario it prints one markdown row: the arrival lower bound LB (the
obstacle-aware one), the latest acquisition (s), mean E, mean E from the first eavesdrop, the
(11) violations at slots and between them, the obstacle violations at slots and the segments
that enter an obstacle (exact), and rrt-paper's and random's mean E.

--check exits 1 unless rrt shows, on every seed: 0 obstacle and 0 (11) violations at slots and
between them, 0 (12) violations at slots, (10) at every step and every fine instant from the
acquisition step on, and acquisition within 1.3 x LB + one interval. The last column counts the
(interval, UAV, node) triples whose mean distance over fine instants, (6), falls below D_i:
reported, not promised (the planner keeps (12), the paper's mean over slots). Python standard library only.
"""
import argparse
import concurrent.futures
import glob
import json
import os
import subprocess
import sys
import tempfile


def seeds_of(text):
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def fly(umbra, scenario, planner, seed, out):
    d = os.path.join(out, f"{os.path.basename(scenario)[:-5]}-{planner}-{seed}")
    if not os.path.exists(os.path.join(d, "metrics.json")):
        cmd = [umbra, "run", scenario, "--planner", planner, "--seed", str(seed), "--out", d]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
    with open(os.path.join(d, "metrics.json")) as f:
        return json.load(f)


def problems(m):
    """What breaks the promise of an rrt transit in run `m` (empty: none)."""
    v, c = m["violations"], m["continuous"]
    cv = c["violations"]
    out = []
    for key, what in [("safety", "(11)"), ("obstacle", "obstacle")]:
        if v.get(key, 0) or cv.get(key, 0):
            out.append(f"{what}: {v.get(key, 0)} at slots, {cv.get(key, 0)} between")
    # (12) is the paper's mean over slot instants; its integral form (6) between slots is reported,
    # not promised.
    if v.get("mean_distance", 0):
        out.append(f"(12): {v['mean_distance']} (interval, UAV, node) triples")
    if c.get("obstacle_segments"):
        out.append(f"{c['obstacle_segments']} segments enter an obstacle")
    acq, lb = m.get("acquisition_step"), m.get("arrival_lower_bound_s")
    interval_s = m["slots"] * m["slot_s"]
    if acq is None:
        out.append("never acquired")
    else:
        if lb is not None and acq * m["slot_s"] > 1.3 * lb + interval_s + 1e-9:
            out.append(f"acquired at {acq * m['slot_s']} s > 1.3 x {lb:.1f} + {interval_s}")
        if m.get("eavesdropping_ratio_after_acquisition") != 1.0:
            out.append("(10) breaks after acquisition")
        between = c.get("acquisition_s")
        if between is None or between > acq * m["slot_s"] + 1e-9:
            out.append(f"(10) breaks between slots after acquisition ({between} s)")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenarios", nargs="*")
    ap.add_argument("--umbra", default="target/release/umbra")
    ap.add_argument("--seeds", default="1-20")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out")
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    scenarios = a.scenarios or sorted(glob.glob("scenarios/ingress/*.toml"))
    seeds = seeds_of(a.seeds)
    out = a.out or tempfile.mkdtemp(prefix="umbra-ingress-")
    jobs = [(s, p, k) for s in scenarios for p in ["rrt", "rrt-paper", "random"] for k in seeds]
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as pool:
        runs = dict(zip(jobs, pool.map(lambda j: fly(a.umbra, j[0], j[1], j[2], out), jobs)))
    print(f"Measured with `python3 tools/ingress_table.py --seeds {a.seeds}` (rrt; acquisition in seconds, "
          "against the obstacle-aware arrival lower bound LB and the target 1.3·LB + T):\n")
    print("| scenario | LB | acquisition (latest) | E | E from first eavesdrop | (11) violations, slots / between "
          "| obstacle steps / segments entering | rrt-paper E | random E | (6) between slots |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    bad = []
    mean = lambda xs: sum(xs) / len(xs)
    for s in scenarios:
        rrt = [runs[(s, "rrt", k)] for k in seeds]
        for k, m in zip(seeds, rrt):
            bad += [f"{s} seed {k}: {p}" for p in problems(m)]
        lb = max(m["arrival_lower_bound_s"] or 0.0 for m in rrt)
        acq = [m["acquisition_step"] * m["slot_s"] for m in rrt if m["acquisition_step"] is not None]
        first = [m["eavesdropping_ratio_after_first_eavesdrop"] for m in rrt
                 if m.get("eavesdropping_ratio_after_first_eavesdrop") is not None]
        safety = sum(m["violations"]["safety"] for m in rrt), sum(m["continuous"]["violations"]["safety"] for m in rrt)
        obstacle = (sum(m["violations"].get("obstacle", 0) for m in rrt),
                    sum(m["continuous"].get("obstacle_segments") or 0 for m in rrt))
        paper = mean([runs[(s, "rrt-paper", k)]["eavesdropping_ratio"] for k in seeds])
        rand = mean([runs[(s, "random", k)]["eavesdropping_ratio"] for k in seeds])
        has_obstacles = any(m.get("min_obstacle_clearance_m") is not None for m in rrt)
        print(f"| {os.path.basename(s)[:-5]} | {lb:.1f} s | {max(acq) if acq else 'never'} s | "
              f"{mean([m['eavesdropping_ratio'] for m in rrt]):.3f} | {mean(first) if first else float('nan'):.3f} | "
              f"{safety[0]} / {safety[1]} | {f'{obstacle[0]} / {obstacle[1]}' if has_obstacles else '–'} | "
              f"{paper:.3f} | {rand:.3f} | {sum(m['continuous']['violations']['mean_distance'] for m in rrt)} |")
    if bad:
        print("\nrrt breaks its promise:\n" + "\n".join(bad), file=sys.stderr)
        if a.check:
            sys.exit(1)


if __name__ == "__main__":
    main()
