#!/usr/bin/env python3
"""The team on its own vehicles: `umbra team SCENARIO --vehicles jsbsim` over seeds and
losses, one JSBSim aircraft per agent paced by the wall clock (docs/team.md).

    python3 tools/team/vehicles.py [--scenarios A.toml,B.toml] [--seeds 1-10] [--losses 0,0.3]
                                   [--acceptance robust|plain] [--time-scale X | --find-scale 5,10,20,40]
                                   [--umbra target/release/umbra] [--work DIR]

Each run's figures come from its metrics.json: continuous E, the smallest continuous
separation and the largest tracking error over the vehicles' reported track, fallbacks and
deadline misses. `--find-scale` first flies seed 1 of every scenario at each scale, in order,
and keeps the largest at which no run misses a deadline, falls back, loses a sample of its
track or tracks worse than the scenario's deviation radius (a late plan is a fallback; a
vehicle whose simulation cannot keep up with the wall clock tracks late); the table is
then measured at that scale. Prints a Markdown table. Needs tools/python/env.sh's environment
for the vehicles; this script itself uses the standard library only.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def seeds(text):
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def fly(args, env, work, scenario, seed, loss, scale):
    tag = "" if args.acceptance == "robust" else f"-{args.acceptance}"
    name = f"{os.path.basename(scenario)[:-5]}{tag}-loss{loss}-x{scale:g}-s{seed}"
    out = os.path.join(work, name)
    if not os.path.exists(os.path.join(out, "metrics.json")):
        cmd = [args.umbra, "team", scenario, "--vehicles", "jsbsim", "--time-scale", f"{scale:g}", "--seed", str(seed),
               "--loss", str(loss), "--acceptance", args.acceptance, "--ground-station", "none", "--out", out]
        p = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"{' '.join(cmd)} exited {p.returncode}:\n{p.stderr[-3000:]}")
    with open(os.path.join(out, "metrics.json")) as f:
        m = json.load(f)
    c, t = m["continuous"], m["team"]
    with open(os.path.join(out, "scenario.toml"), "rb") as f:
        rho = tomllib.load(f).get("planner", {}).get("deviation_m", 0.0)
    with open(os.path.join(out, "intervals.csv")) as f:
        uncertified = sum(1 for row in csv.DictReader(f) if row["certified"] != "true")
    return {
        "uncertified": uncertified,
        "intervals": m["intervals"],
        "e": c["eavesdropping_time_ratio"],
        "track": c["source"] == "flight",
        "sep": c["min_separation_m"],
        "err": c["max_tracking_error_m"],
        "fallbacks": t["fallbacks"],
        "misses": t["deadline_misses"],
        "plan_p95": t["plan_ms"]["p95"],
        "within": c["max_tracking_error_m"] <= rho,
    }


def clean(r):
    return r["track"] and r["misses"] == 0 and r["fallbacks"] == 0 and r["within"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", default="scenarios/jsbsim/case5.toml,scenarios/jsbsim/case6.toml")
    ap.add_argument("--seeds", default="1-10")
    ap.add_argument("--losses", default="0,0.3")
    ap.add_argument("--time-scale", type=float)
    ap.add_argument("--find-scale", default="5,10,20,40")
    ap.add_argument("--acceptance", default="robust", choices=["robust", "plain"])
    ap.add_argument("--umbra", default=os.path.join(ROOT, "target", "release", "umbra"))
    ap.add_argument("--work")
    args = ap.parse_args()
    python = subprocess.run(["bash", os.path.join(ROOT, "tools", "python", "env.sh")], capture_output=True, text=True,
                            check=True).stdout.strip()
    env = dict(os.environ, UMBRA_PYTHON=python,
               UMBRA_JSBSIM_VEHICLE=os.path.join(ROOT, "tools", "vehicles", "jsbsim_vehicle.py"))
    work = args.work or tempfile.mkdtemp(prefix="umbra-team-vehicles-")
    scenarios = args.scenarios.split(",")
    scale = args.time_scale
    if scale is None:
        held = None
        for x in (float(v) for v in args.find_scale.split(",")):
            runs = [fly(args, env, work, s, 1, 0.0, x) for s in scenarios]
            ok = all(clean(r) for r in runs)
            detail = ", ".join(f"{r['misses']} misses, {r['fallbacks']} fallbacks, track {r['track']}, "
                               f"tracking {r['err']:.1f} m" for r in runs)
            print(f"time scale {x:g}: {'held' if ok else 'not held'} ({detail})", file=sys.stderr, flush=True)
            if not ok:
                break
            held = x
        if held is None:
            sys.exit("no time scale tried was held")
        scale = held
    print(f"| scenario | acceptance | loss | time scale | runs | continuous E: mean (worst) | runs with E < 1 | "
          f"min separation | max tracking error: mean (worst) | uncertified intervals | fallbacks | deadline misses | "
          f"plan time p95 (worst) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for s in scenarios:
        for loss in (float(v) for v in args.losses.split(",")):
            rs = [fly(args, env, work, s, seed, loss, scale) for seed in seeds(args.seeds)]
            e = [r["e"] for r in rs]
            err = [r["err"] for r in rs]
            print("| " + " | ".join([
                f"`{s}`", args.acceptance, f"{loss:g}", f"{scale:g}", str(len(rs)),
                f"{sum(e) / len(e):.4f} ({min(e):.4f})", str(sum(1 for x in e if x < 1.0)),
                f"{min(r['sep'] for r in rs):.1f} m", f"{sum(err) / len(err):.1f} m ({max(err):.1f} m)",
                f"{sum(r['uncertified'] for r in rs)} of {sum(r['intervals'] for r in rs)}",
                str(sum(r["fallbacks"] for r in rs)), str(sum(r["misses"] for r in rs)),
                f"{max(r['plan_p95'] for r in rs):.0f} ms",
            ]) + " |", flush=True)
    print(f"(runs in {work})", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
