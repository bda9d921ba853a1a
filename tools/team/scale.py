#!/usr/bin/env python3
"""The team as it grows: `umbra team` on wide areas of constant density (docs/team.md).

    python3 tools/team/scale.py [--sizes 10,20,40] [--time-scale 2] [--find-scale 2,4,8]
                                [--intervals 4] [--umbra target/release/umbra] [--work DIR]

For each N, `umbra generate --area-km A×A --layout uniform --uavs N --nodes N --seed 1` with
A = √(N / 2.5) km (2.5 nodes per km², the density of scenarios/scale/), flown by N agents on
loopback for --intervals intervals at --time-scale. Prints one Markdown row per N: the bytes
each UAV sends to its teammates per slot, the agents' plan time per interval (median, p95),
fallbacks, deadline misses and E, all from the run's metrics.json. Then, for the largest N, the
time scales of --find-scale in order, and the largest at which no agent missed a deadline.
Standard library only.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DENSITY_PER_KM2 = 2.5


def scenario(args, work, n):
    path = os.path.join(work, f"uniform-n{n}.toml")
    if not os.path.exists(path):
        side = round(math.sqrt(n / DENSITY_PER_KM2), 2)
        cmd = [args.umbra, "generate", "--area-km", f"{side:g}x{side:g}", "--layout", "uniform", "--uavs", str(n),
               "--nodes", str(n), "--seed", "1", "--out", path]
        subprocess.run(cmd, check=True, capture_output=True, text=True)
    return path


def fly(args, work, n, scale):
    out = os.path.join(work, f"team-n{n}-x{scale:g}")
    if not os.path.exists(os.path.join(out, "metrics.json")):
        cmd = [args.umbra, "team", scenario(args, work, n), "--set", f"mission.intervals={args.intervals}",
               "--time-scale", f"{scale:g}", "--ground-station", "none", "--out", out]
        p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"{' '.join(cmd)} exited {p.returncode}:\n{p.stderr[-3000:]}")
    with open(os.path.join(out, "metrics.json")) as f:
        m = json.load(f)
    t = m["team"]
    return {
        "bytes": t["bytes_per_uav_per_slot"],
        "median": t["plan_ms"]["median"],
        "p95": t["plan_ms"]["p95"],
        "fallbacks": t["fallbacks"],
        "misses": t["deadline_misses"],
        "agent_intervals": m["uavs"] * m["intervals"],
        "e": m["eavesdropping_ratio"],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="10,20,40")
    ap.add_argument("--time-scale", type=float, default=2.0)
    ap.add_argument("--find-scale", default="2,4,8")
    ap.add_argument("--intervals", type=int, default=4)
    ap.add_argument("--umbra", default=os.path.join(ROOT, "target", "release", "umbra"))
    ap.add_argument("--work")
    args = ap.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="umbra-team-scale-")
    sizes = [int(v) for v in args.sizes.split(",")]
    print("| agents (N = M) | area | time scale | bytes per UAV per slot | plan time: median, p95 | fallbacks | "
          "deadline misses | E |")
    print("|---|---|---|---|---|---|---|---|")
    for n in sizes:
        r = fly(args, work, n, args.time_scale)
        side = round(math.sqrt(n / DENSITY_PER_KM2), 2)
        print(f"| {n} | {side:g} × {side:g} km | {args.time_scale:g} | {r['bytes']:.0f} | {r['median']:.0f} ms, "
              f"{r['p95']:.0f} ms | {r['fallbacks']} of {r['agent_intervals']} | {r['misses']} | {r['e']:.4f} |",
              flush=True)
    n, held = sizes[-1], None
    for x in (float(v) for v in args.find_scale.split(",")):
        r = fly(args, work, n, x)
        print(f"N = {n} at time scale {x:g}: {r['misses']} deadline misses, plan time p95 {r['p95']:.0f} ms",
              flush=True)
        if r["misses"] > 0:
            break
        held = x
    print(f"largest time scale held at N = {n}: {held if held is None else f'{held:g}'} (runs in {work})")


if __name__ == "__main__":
    sys.exit(main())
