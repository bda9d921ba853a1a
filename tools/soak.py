#!/usr/bin/env python3
"""Soak test of a long mission: memory and per-interval plan time stay flat.

    python3 tools/soak.py [--umbra target/release/umbra] [--scenario scenarios/paper/case5.toml]
                          [--short 1000] [--long 10000] [--planner rrt]

Flies the scenario with K = SHORT and K = LONG intervals under /usr/bin/time -v and checks:
- peak RSS of the long run ≤ 1.1 × the short run's + the long trajectory's own size (its
  states, 32 bytes each, plus trajectory.csv's bytes, which are built in memory);
- the median plan time of the last 1000 intervals within 10 % of the first 1000's;
- E = 1 over the whole long mission.
Prints the figures; exit status 1 if a check fails. Python standard library only.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile


def fly(umbra, scenario, planner, intervals, out):
    cmd = ["/usr/bin/time", "-v", umbra, "run", scenario, "--planner", planner,
           "--set", f"mission.intervals={intervals}", "--out", out]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{p.stderr}")
    rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", p.stderr).group(1)
    metrics = json.load(open(os.path.join(out, "metrics.json")))
    timing = json.load(open(os.path.join(out, "timing.json")))
    size = os.path.getsize(os.path.join(out, "trajectory.csv"))
    return rss_kb * 1024, wall, metrics, timing["per_interval_ms"], size


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--umbra", default="target/release/umbra")
    a.add_argument("--scenario", default="scenarios/paper/case5.toml")
    a.add_argument("--planner", default="rrt")
    a.add_argument("--short", type=int, default=1000)
    a.add_argument("--long", type=int, default=10000)
    args = a.parse_args()
    with tempfile.TemporaryDirectory() as d:
        rss_s, wall_s, m_s, ms_s, csv_s = fly(args.umbra, args.scenario, args.planner, args.short, f"{d}/short")
        rss_l, wall_l, m_l, ms_l, csv_l = fly(args.umbra, args.scenario, args.planner, args.long, f"{d}/long")
    states = m_l["uavs"] * (m_l["steps"] + 1)
    allowance = states * 32 + csv_l
    first = statistics.median(ms_l[:1000])
    last = statistics.median(ms_l[-1000:])
    checks = [
        (f"peak RSS: K={args.short} {rss_s / 2**20:.1f} MiB, K={args.long} {rss_l / 2**20:.1f} MiB "
         f"(limit 1.1 × short + {allowance / 2**20:.1f} MiB = {(1.1 * rss_s + allowance) / 2**20:.1f} MiB)",
         rss_l <= 1.1 * rss_s + allowance),
        (f"median plan time: first 1000 intervals {first:.3f} ms, last 1000 {last:.3f} ms "
         f"(ratio {last / first:.3f}, limit 1.10)", last <= 1.1 * first),
        (f"E over {m_l['steps']} steps: {m_l['eavesdropping_ratio']}, infeasible intervals {m_l['infeasible_intervals']}, "
         f"between slots {m_l['continuous']['eavesdropping_time_ratio']}", m_l["eavesdropping_ratio"] == 1.0),
    ]
    print(f"{args.scenario}, {args.planner}: wall {wall_s} (K={args.short}), {wall_l} (K={args.long})")
    blocks = [statistics.median(ms_l[k:k + 1000]) for k in range(0, len(ms_l), 1000)]
    print("median plan time per block of 1000 intervals, ms: " + ", ".join(f"{b:.2f}" for b in blocks))
    print("(wall-clock figures: other load on the machine shows as blocks that are slower together)")
    ok = True
    for text, passed in checks:
        print(("ok   " if passed else "FAIL ") + text)
        ok &= passed
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
