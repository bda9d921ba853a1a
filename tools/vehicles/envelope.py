#!/usr/bin/env python3
"""An airframe's measured tracking envelope, and the check that the scenarios flown on it plan
for it (docs/field.md, "A certificate the airframe keeps").

    python3 tools/vehicles/envelope.py measure [--airframe J3Cub] [--seeds 11-30] [--write]
    python3 tools/vehicles/envelope.py check

`measure` flies every scenario of scenarios/jsbsim/ on the JSBSim vehicle
(tools/vehicles/fly_jsbsim.sh) over calibration seeds, which are not the seeds the docs report
(1-10), and takes the largest tracking error, the distance between the flown position and
(13)'s planned one at any fine instant. The recommended deviation radius is that error plus
10 %, rounded up to 5 m. `--write` records it in tools/vehicles/AIRFRAME.envelope.toml.

`check` reads every envelope file and every scenario of scenarios/jsbsim/ and exits 1 when a
scenario plans with a deviation radius (`planner.deviation_m`) below its airframe's
recommendation, or does not plan from the plan's end states (`execution.replan_from =
"plan"`): without both, a flown start can leave the certified set. Python standard library
only (the measurement needs tools/python/env.sh's environment, as fly_jsbsim.sh does).
"""
import argparse
import glob
import json
import math
import os
import subprocess
import sys
import tempfile
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENARIOS = os.path.join(ROOT, "scenarios", "jsbsim", "*.toml")


def envelope_path(airframe):
    return os.path.join(ROOT, "tools", "vehicles", f"{airframe}.envelope.toml")


def seeds(text):
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def recommended(worst_m):
    """The deviation radius for a largest measured tracking error: 10 % more, up to 5 m."""
    return 5.0 * math.ceil(1.1 * worst_m / 5.0)


def measure(args):
    umbra = os.environ.get("UMBRA", os.path.join(ROOT, "target", "release", "umbra"))
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for path in sorted(glob.glob(SCENARIOS)):
            rel = os.path.relpath(path, ROOT)
            for s in seeds(args.seeds):
                out = os.path.join(work, f"{os.path.basename(path)}-{s}")
                cmd = ["bash", os.path.join(ROOT, "tools", "vehicles", "fly_jsbsim.sh"), rel, "--seed", str(s),
                       "--out", out]
                p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env=dict(os.environ, UMBRA=umbra))
                if p.returncode != 0:
                    sys.exit(f"{' '.join(cmd)} exited {p.returncode}:\n{p.stderr[-2000:]}")
                with open(os.path.join(out, "metrics.json")) as f:
                    c = json.load(f)["continuous"]
                rows.append((rel, s, c["max_tracking_error_m"], c["eavesdropping_time_ratio"]))
                print(f"{rel} seed {s}: largest tracking error {c['max_tracking_error_m']:.1f} m, "
                      f"continuous E {c['eavesdropping_time_ratio']:.4f}", flush=True)
    worst = max(r[2] for r in rows)
    mean = sum(r[2] for r in rows) / len(rows)
    text = (
        f"# The {args.airframe}'s tracking envelope behind tools/vehicles/jsbsim_vehicle.py's autopilot:\n"
        f"# the largest distance between the flown and the planned position, over every fine instant\n"
        f"# of every flight below. Written by:\n"
        f"#   python3 tools/vehicles/envelope.py measure --airframe {args.airframe} --seeds {args.seeds} --write\n"
        f"airframe = \"{args.airframe}\"\n"
        f"scenarios = [{', '.join(json.dumps(s) for s in sorted({r[0] for r in rows}))}]\n"
        f"seeds = \"{args.seeds}\"\n"
        f"flights = {len(rows)}\n"
        f"max_tracking_error_m = {worst:.1f}\n"
        f"mean_max_tracking_error_m = {mean:.1f}\n"
        f"# 10 % above the largest, rounded up to 5 m: the least planner.deviation_m to plan with\n"
        f"recommended_deviation_m = {recommended(worst):.1f}\n"
    )
    print(text, end="")
    if args.write:
        with open(envelope_path(args.airframe), "w") as f:
            f.write(text)


def check(_args):
    problems = []
    envelopes = {}
    for path in sorted(glob.glob(os.path.join(ROOT, "tools", "vehicles", "*.envelope.toml"))):
        with open(path, "rb") as f:
            e = tomllib.load(f)
        if e["recommended_deviation_m"] < e["max_tracking_error_m"]:
            problems.append(f"{path}: recommended_deviation_m is below max_tracking_error_m")
        envelopes[e["airframe"]] = e
        for rel in e["scenarios"]:
            with open(os.path.join(ROOT, rel), "rb") as f:
                s = tomllib.load(f)
            rho = s.get("planner", {}).get("deviation_m", 0.0)
            if rho < e["recommended_deviation_m"]:
                problems.append(f"{rel}: planner.deviation_m = {rho} is below the {e['airframe']}'s "
                                f"recommended {e['recommended_deviation_m']} m ({path})")
            if s.get("execution", {}).get("replan_from", "flown") != "plan":
                problems.append(f"{rel}: execution.replan_from is not \"plan\"")
    covered = {rel for e in envelopes.values() for rel in e["scenarios"]}
    for path in sorted(glob.glob(SCENARIOS)):
        rel = os.path.relpath(path, ROOT)
        if rel not in covered:
            problems.append(f"{rel}: no airframe envelope lists it")
    if not envelopes:
        problems.append("no tools/vehicles/*.envelope.toml")
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        return 1
    print(f"{len(covered)} scenario(s) plan for their airframe's envelope "
          + ", ".join(f"{a}: {e['recommended_deviation_m']:g} m" for a, e in envelopes.items()))
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    m = sub.add_parser("measure", help="fly the calibration seeds and print (or --write) the envelope")
    m.add_argument("--airframe", default="J3Cub")
    m.add_argument("--seeds", default="11-30", help="calibration seeds, LO-HI (not the docs' 1-10)")
    m.add_argument("--write", action="store_true")
    sub.add_parser("check", help="the scenarios plan for their airframe's envelope")
    args = ap.parse_args()
    if args.command == "measure":
        return measure(args)
    return check(args)


if __name__ == "__main__":
    sys.exit(main())
