#!/usr/bin/env python3
"""Flies scenarios with several planners over many seeds and tabulates what the evaluator says:
E, D, violations at slots and between them, obstacle clearance and, under the outage
criterion, the outage figures. The table in docs/planners.md ("Obstacles, moving nodes, outage")
comes from

    python3 tools/extension_table.py scenarios/extensions/*.toml --planners rrt,rrt-paper --seeds 20

Python standard library only; needs a built `umbra` (target/release/umbra, or --umbra PATH).
"""
import argparse
import csv
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile


def run(umbra, scenario, planner, seed, out):
    subprocess.run(
        [umbra, "run", str(scenario), "--planner", planner, "--seed", str(seed), "--out", str(out)],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    m = json.loads((out / "metrics.json").read_text())
    statuses = [r["status"] for r in csv.DictReader((out / "intervals.csv").open())]
    return m, statuses


def fmt(values, digits):
    lo, hi = min(values), max(values)
    mean = statistics.fmean(values)
    if lo == hi:
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} ({lo:.{digits}f}–{hi:.{digits}f})"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scenarios", nargs="+", type=pathlib.Path)
    p.add_argument("--planners", default="rrt,rrt-paper")
    p.add_argument("--seeds", type=int, default=20)
    p.add_argument("--umbra", default=str(pathlib.Path(__file__).resolve().parents[1] / "target/release/umbra"))
    a = p.parse_args()
    header = (
        "| scenario | planner | E | D | violations at slots: (10)–(12) / obstacle | between slots: (4)–(6) / obstacle "
        "/ segments entering | min clearance, slots / between (m) | intervals `feasible` |"
    )
    print(header)
    print("|---|---|---|---|---|---|---|---|")
    outage_rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for scenario in a.scenarios:
            for planner in a.planners.split(","):
                rows = []
                for seed in range(1, a.seeds + 1):
                    out = pathlib.Path(tmp) / f"{scenario.stem}-{planner}-{seed}"
                    rows.append(run(a.umbra, scenario, planner, seed, out))
                ms = [m for m, _ in rows]
                v = [m["violations"] for m in ms]
                c = [m["continuous"] for m in ms]
                ten_twelve = sum(x["eavesdropping"] + x["safety"] + x["mean_distance"] for x in v)
                obst = sum(x.get("obstacle", 0) for x in v)
                between = sum(x["violations"]["eavesdropping"] + x["violations"]["safety"] + x["violations"]["mean_distance"] for x in c)
                obst_between = sum(x["violations"].get("obstacle", 0) for x in c)
                segments = sum(x.get("obstacle_segments", 0) for x in c)
                clear = [m["min_obstacle_clearance_m"] for m in ms if "min_obstacle_clearance_m" in m]
                clear_c = [x["min_obstacle_clearance_m"] for x in c if "min_obstacle_clearance_m" in x]
                certified = sum(s.count("feasible") for _, s in rows)
                total = sum(len(s) for _, s in rows)
                clearance = f"{min(clear):.1f} / {min(clear_c):.1f}" if clear else "–"
                print(
                    f"| {scenario.stem} | {planner} | {fmt([m['eavesdropping_ratio'] for m in ms], 3)} | "
                    f"{fmt([m['mean_disguise'] for m in ms], 2)} | {ten_twelve} / {obst if clear else '–'} | "
                    f"{between} / {obst_between if clear else '–'} / {segments if clear else '–'} | {clearance} | "
                    f"{certified} of {total} |"
                )
                if "max_outage_probability" in ms[0]:
                    worst = [min(n["decoded_fraction"] for n in m["per_node"]) for m in ms]
                    outage_rows.append(
                        f"| {scenario.stem} | {planner} | {fmt([m['eavesdropping_ratio'] for m in ms], 3)} | "
                        f"{max(m['max_outage_probability'] for m in ms):.4f} | {fmt([m['decoded_fraction'] for m in ms], 4)} | "
                        f"{min(worst):.4f} |"
                    )
    if outage_rows:
        print()
        print("| scenario | planner | E (outage ≤ ε) | max P(F < C) | decoded, all nodes at once | decoded, worst node and seed |")
        print("|---|---|---|---|---|---|")
        for r in outage_rows:
            print(r)
    return 0


if __name__ == "__main__":
    sys.exit(main())
