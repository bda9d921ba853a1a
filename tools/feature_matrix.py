#!/usr/bin/env python3
"""Fly every combination of planner, execution, world, start and mode, and check each run with
tools/verify_run.py (an implementation of docs/model.md that shares no code with Umbra).

    python3 tools/feature_matrix.py [--umbra BIN] [--seeds 1-3] [--jobs 2] [--work DIR]
                                    [--md FILE] [--csv FILE] [--short]

The matrix (docs/feature-matrix.md):

    planner    rrt, complete-certified, rrt-paper, random
    execution  ideal ((13) exactly); flight (model (1), wind 5 m/s, gusts 1 m/s)
    world      none (Case 5); a static no-fly zone; moving obstacles; moving nodes on known
               tracks; the outage criterion (O8)
    start      in place; launched more than 2 km away with an obstacle on the way (a wall, a
               no-fly zone, a moving cylinder)
    mode       `umbra run`; `umbra team` (agent processes over MAVLink, 30 % message loss)

Every run is read back by verify_run.py against the run's own OUT_DIR/scenario.toml, which is
first compared key by key with the source scenario plus the overrides this script passed (so a
scenario Umbra resolved wrongly is caught, not trusted). A combination Umbra refuses by design
(exit 2 or 3 with a message) is recorded as skipped, with the message.

Violations counted per run (all recomputed by verify_run.py):
  at slots       (10) or (O8) steps, (11) steps, (12) (interval, UAV, node) triples, steps with a
                 UAV inside an obstacle (O1), moves that are not (13) (ideal runs), the start
  between slots  fine instants breaking (4), slot segments (or flown fine steps) on which two
                 UAVs pass closer than d_safe, segments entering an obstacle (O2), fine steps
                 breaking a bound of (1)
The gate for a certified planner (rrt, complete-certified), in intervals:
  covered        an interval that follows one the run records as certified (intervals.csv,
                 column `certified`) and still breaks (10)/(O8), (11), (12) or an obstacle at a
                 slot, or (4), (5) or an obstacle (O2) between slots: the certificate promised it
  uncovered_hard any other interval in which a UAV enters an obstacle (O2) or two UAVs pass
                 closer than d_safe: the planners check both on every candidate they fly
A gate violation in a cell that is not in KNOWN_EXCEPTIONS makes the exit status 1, as does any
figure verify_run.py fails to reproduce, or a run that fails.

--short flies a few cells with one seed and three intervals (`--set mission.intervals=3`), for
CI. Nothing here is random: the runs are Umbra's, seeded by --seeds.
"""

import argparse
import concurrent.futures
import csv
import fnmatch
import json
import math
import os
import shlex
import subprocess
import sys
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

PLANNERS = ["rrt", "complete-certified", "rrt-paper", "random"]
CERTIFIED = {"rrt", "complete-certified"}
EXECUTIONS = {
    "ideal": [],
    "flight": ["--execution", "flight", "--wind-mps", "5", "--gust-mps", "1"],
}
# (world, start, scenario)
WORLDS = [
    ("none", "in place", "scenarios/paper/case5.toml"),
    ("no-fly zone", "in place", "scenarios/extensions/nofly.toml"),
    ("moving obstacle", "in place", "scenarios/extensions/moving-obstacle.toml"),
    ("moving nodes", "in place", "scenarios/extensions/convoy.toml"),
    ("outage", "in place", "scenarios/extensions/case5-outage.toml"),
    ("wall", "ingress", "scenarios/ingress/case5-wall.toml"),
    ("no-fly zone", "ingress", "scenarios/ingress/case5-nfz.toml"),
    ("moving obstacle", "ingress", "scenarios/ingress/case5-crossing.toml"),
]
MODES = ["run", "team"]
# complete-certified's exact search with a budget of 10^5 nodes per interval (the scenarios give
# 2*10^6, about 15 s per interval on one thread): the matrix is about features, not optimality.
PLANNER_ARGS = {"complete-certified": ["--budget-nodes", "100000"]}
TEAM_ARGS = ["--loss", "0.3", "--repeats", "1", "--time-scale", "50", "--ground-station", "none"]

# The cells of --short: (planner, execution, scenario, mode).
SHORT = [
    ("rrt", "ideal", "scenarios/paper/case5.toml", "run"),
    ("rrt", "ideal", "scenarios/extensions/nofly.toml", "run"),
    ("complete-certified", "ideal", "scenarios/paper/case5.toml", "run"),
    ("rrt", "flight", "scenarios/paper/case5.toml", "run"),
    ("rrt", "ideal", "scenarios/extensions/convoy.toml", "run"),
    ("rrt", "ideal", "scenarios/extensions/case5-outage.toml", "run"),
    ("rrt", "ideal", "scenarios/ingress/case5-wall.toml", "run"),
    ("rrt", "flight", "scenarios/ingress/case5-crossing.toml", "run"),
    ("rrt-paper", "ideal", "scenarios/extensions/nofly.toml", "run"),
    ("rrt", "ideal", "scenarios/extensions/nofly.toml", "team"),
]
SHORT_SET = ["--set", "mission.intervals=3"]

# Cells where a certified planner may break the gate by design, each with the constraint kinds
# it may break and the reason. Keys: (planner or "*certified*", execution, scenario or "*", mode
# or "*").
KNOWN_EXCEPTIONS = [
    {
        "planner": "*certified*", "execution": "flight", "scenario": "*", "mode": "*",
        "kinds": {"covered"},
        "reason": "flown with deviation_m = 0, the certificate covers the planned end states, not the "
                  "flown ones: 1-5 % of flown starts leave the certified set and an interval can then "
                  "break (10) or (4) (docs/flight.md, \"rrt under flight\"; docs/planners.md, "
                  "\"A certificate that survives flight\")",
    },
    {
        "planner": "complete-certified", "execution": "*", "scenario": "scenarios/extensions/case5-outage.toml",
        "mode": "*", "kinds": {"covered"},
        "reason": "under the outage criterion complete-certified plans and certifies the mean (10), not "
                  "(O8) (docs/planners.md, \"Obstacles, moving nodes and outage\"); the evaluator judges "
                  "(O8)",
    },
    {
        "planner": "complete-certified", "execution": "*", "scenario": "*", "mode": "team",
        "kinds": {"covered", "uncovered_hard"},
        "reason": "in a team only rrt has a certified fallback: for the other planners a missed plan is "
                  "flown as loitering with no guarantee (docs/team.md)",
    },
    {
        "planner": "complete-certified", "execution": "ideal", "scenario": "*", "mode": "run",
        "kinds": {"covered"},
        "reason": "complete-certified keeps (10) at slot instants, as the paper states it, not between "
                  "them: (4) can break on a segment of a certified interval (docs/planners.md, \"At every "
                  "instant, not only at slots\")",
    },
    {
        "planner": "*certified*", "execution": "flight", "scenario": "scenarios/ingress/*", "mode": "*",
        "kinds": {"uncovered_hard"},
        "reason": "flown with deviation_m = 0, obstacle clearance holds for the flown track only while the "
                  "tracking error stays within margin_m: a gust can push a UAV past it (docs/model.md, "
                  "\"Planners\" under (O1)-(O3))",
    },
    {
        "planner": "rrt", "execution": "*", "scenario": "*", "mode": "team",
        "kinds": {"uncovered_hard"},
        "reason": "a team before its first certified interval flies rrt's plain rule, which needs every "
                  "UAV to fly it; a UAV that misses a plan (30 % of messages lost) loiters on an "
                  "uncertified circle (docs/team.md, \"What is guaranteed, and what is not\")",
    },
]


def parse_seeds(text):
    seeds = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        if "-" in part:
            a, b = part.split("-", 1)
            seeds.extend(range(int(a), int(b) + 1))
        else:
            seeds.append(int(part))
    if not seeds:
        raise argparse.ArgumentTypeError(f"--seeds: no seed in {text!r}")
    return seeds


def exception_for(planner, execution, scenario, mode, kind):
    for e in KNOWN_EXCEPTIONS:
        if e["planner"] == "*certified*":
            if planner not in CERTIFIED:
                continue
        elif e["planner"] != planner:
            continue
        if e["execution"] not in ("*", execution) or not fnmatch.fnmatchcase(scenario, e["scenario"]):
            continue
        if e["mode"] not in ("*", mode) or kind not in e["kinds"]:
            continue
        return e
    return None


# --- the resolved scenario against the source ------------------------------------------------------


def set_key(doc, key, value):
    """Apply `--set key=value` (dotted keys, `name[i]` indices) to a parsed scenario."""
    parts = key.split(".")
    cur = doc
    for k, p in enumerate(parts):
        idx = None
        if p.endswith("]"):
            p, i = p[:-1].split("[")
            idx = int(i)
        last = k == len(parts) - 1
        if idx is None:
            if last:
                cur[p] = value
            else:
                cur = cur.setdefault(p, {})
        else:
            cur = cur[p][idx]
            if last:
                raise ValueError(f"--set {key}: cannot replace a whole table")


def differences(expected, actual, path=""):
    """Keys of `expected` whose value `actual` does not hold (numbers compared as floats)."""
    out = []
    if isinstance(expected, dict):
        if not isinstance(actual, dict):
            return [f"{path or '.'}: a table in the source, {actual!r} in the run's scenario.toml"]
        for k, v in expected.items():
            if k not in actual:
                out.append(f"{path}{k}: missing from the run's scenario.toml")
            else:
                out.extend(differences(v, actual[k], f"{path}{k}."))
        return out
    if isinstance(expected, list):
        if (isinstance(actual, list) and len(expected) == 2 and len(actual) == 3 and actual[2] == 0
                and all(isinstance(x, (int, float)) for x in expected)):
            actual = actual[:2]  # a 2-D position or velocity is resolved with z = 0
        if not isinstance(actual, list) or len(actual) != len(expected):
            return [f"{path[:-1]}: {expected!r} in the source, {actual!r} in the run's scenario.toml"]
        for i, (a, b) in enumerate(zip(expected, actual)):
            out.extend(differences(a, b, f"{path[:-1]}[{i}]."))
        return out
    if isinstance(expected, (int, float)) and not isinstance(expected, bool) and isinstance(actual, (int, float)):
        if float(expected) != float(actual):
            out.append(f"{path[:-1]}: {expected!r} in the source, {actual!r} in the run's scenario.toml")
        return out
    if expected != actual:
        out.append(f"{path[:-1]}: {expected!r} in the source, {actual!r} in the run's scenario.toml")
    return out


def expected_scenario(source, planner, seed, execution, sets):
    with open(source, "rb") as f:
        doc = tomllib.load(f)
    doc.setdefault("planner", {})["kind"] = planner
    if planner == "complete-certified":
        doc["planner"]["budget_nodes"] = 100000
    doc.setdefault("mission", {})["seed"] = seed
    if execution == "flight":
        x = doc.setdefault("execution", {})
        x.update(kind="flight", wind_mps=5.0, gust_mps=1.0)
    for k in range(0, len(sets), 2):
        key, value = sets[k + 1].split("=", 1)
        set_key(doc, key.strip(), tomllib.loads(f"v = {value}")["v"])
    return doc


# --- one run ---------------------------------------------------------------------------------------


def command(umbra, planner, execution, scenario, mode, seed, out, sets):
    # One planner thread per process (--jobs processes at once); `umbra team` takes the planner
    # as a scenario key.
    if mode == "run":
        cmd = [umbra, "run", scenario, "--planner", planner, "--threads", "1"]
    else:
        cmd = [umbra, "team", scenario] + TEAM_ARGS + ["--set", f'planner.kind="{planner}"', "--threads", "1"]
    return cmd + PLANNER_ARGS.get(planner, []) + ["--seed", str(seed)] + EXECUTIONS[execution] + sets + ["--out", out]


def first_message(text):
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    errs = [ln for ln in lines if not ln.startswith("warning:")]
    return (errs or lines or [""])[-1][:300]


def fly(job):
    """Runs umbra, then verify_run.py; returns the record of the run."""
    planner, execution, scenario, mode, seed, out, umbra, sets = job
    cmd = command(umbra, planner, execution, scenario, mode, seed, out, sets)
    rec = {"planner": planner, "execution": execution, "scenario": scenario, "mode": mode, "seed": seed,
           "command": shlex.join(["umbra"] + cmd[1:]), "out": out}
    t0 = time.monotonic()
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    rec["seconds"] = round(time.monotonic() - t0, 1)
    if p.returncode in (2, 3):
        rec.update(status="skipped", reason=first_message(p.stderr))
        return rec
    if p.returncode != 0:
        rec.update(status="error", reason=f"umbra exit {p.returncode}: {first_message(p.stderr)}")
        return rec
    if mode == "team":
        failed = agents_failed(out, p.stderr)
        if failed:
            rec.update(status="skipped" if failed[1] else "error", reason=failed[0])
            return rec
    resolved = os.path.join(out, "scenario.toml")
    try:
        with open(os.path.join(ROOT, resolved), "rb") as f:
            actual = tomllib.load(f)
        diffs = differences(expected_scenario(os.path.join(ROOT, scenario), planner, seed, execution, sets), actual)
    except (OSError, ValueError, tomllib.TOMLDecodeError) as e:
        diffs = [f"{resolved}: {e}"]
    report = os.path.join(out, "verify.json")
    v = subprocess.run([sys.executable, os.path.join(HERE, "verify_run.py"), resolved, out, "--json", report,
                        "--quiet"], cwd=ROOT, capture_output=True, text=True)
    if v.returncode == 2 or not os.path.exists(os.path.join(ROOT, report)):
        rec.update(status="error", reason=f"verify_run.py: {first_message(v.stderr or v.stdout)}")
        return rec
    with open(os.path.join(ROOT, report)) as f:
        rep = json.load(f)
    certified = []
    ivp = os.path.join(ROOT, out, "intervals.csv")
    if os.path.exists(ivp):
        with open(ivp, newline="") as f:
            certified = [r.get("certified") == "true" for r in csv.DictReader(f)]
    rec.update(status="ok", failures=rep["failures"] + [f"scenario.toml: {d}" for d in diffs],
               E=rep["E"], D=rep["D"], slot=rep["slot_violations"], slot_total=rep["slot_violation_total"],
               between=rep["between_violations"], between_total=rep["between_violation_total"],
               infeasible_intervals=rep["infeasible_intervals"], certified=certified,
               entering=rep.get("entering", []), exact_min_obstacle_clearance_m=rep["exact_min_obstacle_clearance_m"],
               exact_min_separation_m=rep["exact_min_separation_m"])
    rec["gate"] = gate(rep, certified, planner in CERTIFIED)
    return rec


def gate(rep, certified_ivs, certified):
    """The certified planners' promise, broken in how many intervals (see the module's docstring).
    Obstacles and separation per interval come from the exact segment counts between slots (a UAV
    inside an obstacle or too close at a slot is so at the end of the segment leading there)."""
    empty = {"covered": 0, "covered_intervals": [], "uncovered_hard": 0, "uncovered_hard_intervals": []}
    if not certified:
        return empty
    feas = rep["interval_feasible"]
    between = rep.get("interval_between")
    if between is None:  # no between-slot section: the slot figures alone
        between = [{} for _ in feas]
    out = dict(empty, covered_intervals=[], uncovered_hard_intervals=[])
    for k in range(len(feas)):
        b = between[k]
        hard = b.get("obstacle_segments", 0) + b.get("separation", 0) + b.get("obstacle", 0) + b.get("safety", 0)
        if k >= 1 and k - 1 < len(certified_ivs) and certified_ivs[k - 1]:
            if not feas[k] or b.get("eavesdropping", 0) or hard:
                out["covered_intervals"].append(k)
        elif hard:
            out["uncovered_hard_intervals"].append(k)
    # a slot violation that the between-slot counts do not place (no continuous section)
    s = rep["slot_violations"]
    if not rep.get("interval_between") and (s["obstacle"] or s["safety"]):
        out["uncovered_hard_intervals"].append(-1)
    out["covered"] = len(out["covered_intervals"])
    out["uncovered_hard"] = len(out["uncovered_hard_intervals"])
    return out


def agents_failed(out, stderr=""):
    """`umbra team` output whose agents exited with an error (none is killed here): (the reason,
    whether every agent did), else None. Every agent failing at once is a refusal (the planner's
    input check), not a run."""
    try:
        with open(os.path.join(ROOT, out, "metrics.json")) as f:
            team = json.load(f).get("team") or {}
    except (OSError, ValueError):
        return None
    codes = [e.get("code") for e in team.get("exits", []) if e.get("code") != 0]
    if not codes:
        return None
    msg = [ln.strip() for ln in stderr.splitlines() if ": error:" in ln]
    return (f"{len(codes)} of {team.get('agents')} agents exited with code(s) {sorted(set(codes))}"
            + (f" ({msg[0]})" if msg else "") + "; umbra team itself exited 0", len(codes) == team.get("agents"))


def regate(rec):
    """Recompute a record's gate from its run's verify.json and intervals.csv."""
    if rec["status"] != "ok":
        return rec
    if rec["mode"] == "team":
        failed = agents_failed(rec["out"])
        if failed:
            rec.update(status="skipped" if failed[1] else "error", reason=failed[0])
            return rec
    with open(os.path.join(ROOT, rec["out"], "verify.json")) as f:
        rep = json.load(f)
    certified = []
    ivp = os.path.join(ROOT, rec["out"], "intervals.csv")
    if os.path.exists(ivp):
        with open(ivp, newline="") as f:
            certified = [r.get("certified") == "true" for r in csv.DictReader(f)]
    rec["gate"] = gate(rep, certified, rec["planner"] in CERTIFIED)
    return rec


GATE_KINDS = ("covered", "uncovered_hard")


# --- the table -------------------------------------------------------------------------------------


def cell_key(r):
    return (r["planner"], r["execution"], r["scenario"], r["mode"])


def world_of(scenario):
    for w, st, sc in WORLDS:
        if sc == scenario:
            return w, st
    return "?", "?"


def summarise(records):
    cells = {}
    for r in records:
        cells.setdefault(cell_key(r), []).append(r)
    rows = []
    for key, rs in cells.items():
        planner, execution, scenario, mode = key
        world, start = world_of(scenario)
        ok = [r for r in rs if r["status"] == "ok"]
        skipped = [r for r in rs if r["status"] == "skipped"]
        errors = [r for r in rs if r["status"] == "error"]
        row = {"planner": planner, "execution": execution, "world": world, "start": start, "mode": mode,
               "scenario": scenario, "runs": len(ok), "skipped": len(skipped), "errors": len(errors),
               "seeds": " ".join(str(r["seed"]) for r in rs)}
        row["reason"] = (skipped or errors or [{}])[0].get("reason", "")
        if ok:
            def total(part, k):
                return sum(r[part].get(k, 0) for r in ok)
            row.update(
                slot_total=sum(r["slot_total"] for r in ok),
                slot_eavesdropping=total("slot", "eavesdropping"), slot_safety=total("slot", "safety"),
                slot_mean_distance=total("slot", "mean_distance"), slot_obstacle=total("slot", "obstacle"),
                slot_dynamics=total("slot", "dynamics"), slot_start=total("slot", "start"),
                between_total=sum(r["between_total"] for r in ok),
                between_eavesdropping=total("between", "eavesdropping_instants"),
                between_separation=total("between", "separation"),
                between_obstacle_segments=total("between", "obstacle_segments"),
                between_bounds=total("between", "bounds"),
                E=sum(r["E"] for r in ok) / len(ok), E_min=min(r["E"] for r in ok),
                D=sum(r["D"] for r in ok) / len(ok),
                gate_covered=sum(r["gate"]["covered"] for r in ok),
                gate_uncovered_hard=sum(r["gate"]["uncovered_hard"] for r in ok),
                disagreements=sum(len(r["failures"]) for r in ok),
            )
            verdict = []
            for kind in GATE_KINDS:
                n = row["gate_" + kind]
                if n:
                    e = exception_for(planner, execution, scenario, mode, kind)
                    verdict.append(f"{kind.replace('_', ' ')} {n}" + (" (known)" if e else " (NEW)"))
            row["gate"] = "; ".join(verdict) if planner in CERTIFIED else "n/a"
            if planner in CERTIFIED and not verdict:
                row["gate"] = "clean"
        rows.append(row)
    order = {p: i for i, p in enumerate(PLANNERS)}
    worlds = {sc: i for i, (_, _, sc) in enumerate(WORLDS)}
    rows.sort(key=lambda r: (worlds.get(r["scenario"], 99), r["mode"], r["execution"], order.get(r["planner"], 9)))
    return rows


def violations(rows, records):
    """Gate violations outside the known exceptions, and runs that failed or disagree."""
    bad = []
    for r in records:
        if r["status"] == "error":
            bad.append(f"{r['command']}: {r['reason']}")
        elif r["status"] == "ok":
            for f in r["failures"]:
                bad.append(f"{r['command']}: verify_run disagrees: {f}")
            for kind in GATE_KINDS:
                n = r["gate"][kind]
                if n and not exception_for(r["planner"], r["execution"], r["scenario"], r["mode"], kind):
                    bad.append(f"{r['command']}: certified planner breaks its promise ({kind}: intervals "
                               f"{r['gate'][kind + '_intervals']}; at slots {nonzero(r['slot'])}, between slots "
                               f"{nonzero(r['between'])})")
    return bad


def nonzero(d):
    return {k: v for k, v in d.items() if v}


CSV_FIELDS = ["planner", "execution", "world", "start", "mode", "scenario", "seeds", "runs", "skipped", "errors",
              "slot_total", "slot_eavesdropping", "slot_safety", "slot_mean_distance", "slot_obstacle",
              "slot_dynamics", "slot_start", "between_total", "between_eavesdropping", "between_separation",
              "between_obstacle_segments", "between_bounds", "E", "E_min", "D", "gate_covered",
              "gate_uncovered_hard", "gate", "disagreements", "reason"]


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, CSV_FIELDS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6f}" if isinstance(r.get(k), float) else r.get(k, "")) for k in CSV_FIELDS})


def fmt_slot(r):
    parts = [f"{k} {r['slot_' + k]}" for k in ("eavesdropping", "safety", "mean_distance", "obstacle", "dynamics",
                                                 "start") if r.get("slot_" + k)]
    return f"{r['slot_total']}" + (f" ({', '.join(parts)})" if parts else "")


def fmt_between(r):
    parts = [f"{k.replace('_', ' ')} {r['between_' + k]}" for k in ("eavesdropping", "separation",
                                                                   "obstacle_segments", "bounds")
             if r.get("between_" + k)]
    return f"{r['between_total']}" + (f" ({', '.join(parts)})" if parts else "")


def write_md(path, rows, records, argv_line, seconds):
    lines = [
        "# Feature matrix: every planner against every feature, checked independently",
        "",
        "Regenerate (from the repository root, with a release build of `umbra`):",
        "",
        "```sh",
        argv_line,
        "```",
        "",
        "Each run is checked by `tools/verify_run.py`, which recomputes every figure from",
        "trajectory.csv (and track.csv for flown runs) with an implementation of [model.md](model.md)",
        "that shares no code with Umbra, against the run's own scenario.toml (itself compared key by",
        "key with the source scenario and the overrides passed). The columns sum over the cell's runs:",
        "",
        "- **at slots**: steps breaking (10) (or (O8) under the outage criterion), steps breaking (11),",
        "  (interval, UAV, node) triples breaking (12), steps with a UAV strictly inside an obstacle (O1),",
        "  steps that are not a move of (13) (ideal runs only: a flown run is not (13)), the start;",
        "- **between slots**: fine instants breaking (4), segments on which two UAVs pass closer than",
        "  d_safe (exact closest approach), segments entering an obstacle (O2, exact: (13)'s slot segments,",
        "  or the flown fine steps of track.csv), fine steps breaking a bound of (1);",
        "- **E**, **D**: the mean over runs of the eavesdropping ratio and mean disguise at slots",
        "  (E min: the worst run);",
        "- **gate** (certified planners only), in intervals: `covered`, intervals that follow an interval",
        "  the run records as certified (intervals.csv column `certified`) and still break (10)/(O8), (11),",
        "  (12) or an obstacle at a slot, or (4), (5) or an obstacle between slots: the certificate",
        "  promised them ([planners.md](planners.md)); `uncovered hard`, other intervals in which a UAV",
        "  enters an obstacle or two UAVs pass closer than d_safe (both are checked on every candidate",
        "  flown). (10) and (12) before a first certified interval (a team still flying in from 2 km",
        "  away, say) are not promised. `clean`: none; `(known)`: on the list below.",
        "",
        "Execution `flight`: `--execution flight --wind-mps 5 --gust-mps 1`. Mode `team`:",
        "`umbra team SCENARIO " + " ".join(TEAM_ARGS) + "` (agent processes over MAVLink, 30 % of",
        "messages lost). Ingress: the team starts more than 2 km from its nodes with an obstacle",
        "on the way.",
        "",
        "Notes on the runs:",
        "",
        "- `complete-certified` runs with `--budget-nodes 100000` (the scenarios give 2·10⁶, about",
        "  15 s per interval on one thread); every process plans on one thread (`--threads 1`), two",
        "  processes at a time.",
        "- A team writes no track.csv, so a team's between-slot figures under `flight` are over (13)'s",
        "  straight segments between the flown slot states, not over the flown path",
        "  ([team.md](team.md)).",
        "- With 30 % loss a team run depends on the timing of the agents' datagrams, not only on the",
        "  seeds: the same command can give other fallbacks and another trajectory, so the `team` rows",
        "  are reproduced in kind, not to the digit.",
        "- A combination Umbra refuses (exit 2 or 3, or every agent of a team exiting with an error",
        "  while `umbra team` itself exits 0) is listed as skipped, with the message.",
        "",
        "## Known exceptions",
        "",
    ]
    for e in KNOWN_EXCEPTIONS:
        who = "rrt, complete-certified" if e["planner"] == "*certified*" else e["planner"]
        lines.append(f"- {who}; execution {e['execution']}; scenario {e['scenario']}; mode {e['mode']}; "
                     f"may break: {', '.join(sorted(e['kinds']))}. {e['reason']}.")
    lines += ["", "## The table", "",
              "| world | start | mode | execution | planner | runs | at slots | between slots | E (min) | D | gate |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        head = f"| {r['world']} | {r['start']} | {r['mode']} | {r['execution']} | {r['planner']} |"
        if not r["runs"]:
            what = "skipped" if r["skipped"] else "error"
            lines.append(f"{head} 0 | {what}: {r['reason'].replace('|', '/')} | | | | |")
            continue
        extra = ""
        if r["skipped"] or r["errors"]:
            extra = f" ({r['skipped']} skipped, {r['errors']} failed: {r['reason'].replace('|', '/')})"
        lines.append(f"{head} {r['runs']}{extra} | {fmt_slot(r)} | {fmt_between(r)} | {r['E']:.4f} "
                     f"({r['E_min']:.4f}) | {r['D']:.4f} | {r['gate']} |")
    bad = [r for r in records if r["status"] == "ok" and (r["gate"]["covered"] or r["gate"]["uncovered_hard"])]
    lines += ["", "## Runs of a certified planner with a gate violation", ""]
    if not bad:
        lines.append("None.")
    for r in bad:
        known = all(exception_for(r["planner"], r["execution"], r["scenario"], r["mode"], k)
                    for k in GATE_KINDS if r["gate"][k])
        lines.append(f"- `{r['command']}`{'' if known else ' **(not a known exception)**'}: covered intervals "
                     f"{r['gate']['covered_intervals']}, uncovered hard intervals "
                     f"{r['gate']['uncovered_hard_intervals']}; at slots {nonzero(r['slot'])}, between slots "
                     f"{nonzero(r['between'])}")
    dis = [r for r in records if r["status"] == "ok" and r["failures"]]
    lines += ["", "## Runs verify_run.py rejects (a figure not reproduced, or an output missing)", ""]
    if not dis:
        lines.append("None: every figure of every run agrees with the independent recomputation.")
    groups = {}
    for r in dis:
        groups.setdefault("; ".join(r["failures"][:5]), []).append(r)
    for why, rs in groups.items():
        lines.append(f"- {why}: {len(rs)} run(s), e.g. `{rs[0]['command']}`")
    n_ok = sum(r["status"] == "ok" for r in records)
    lines += ["", f"{n_ok} runs checked, {sum(r['status'] == 'skipped' for r in records)} skipped, "
              f"{sum(r['status'] == 'error' for r in records)} failed"
              + (f"; {seconds / 60:.0f} min wall time." if seconds is not None else "."), ""]
    with open(path, "w") as f:
        f.write("\n".join(lines))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument("--umbra", default=os.environ.get("UMBRA", os.path.join(ROOT, "target", "release", "umbra")),
                    help="the umbra binary (default: $UMBRA, else target/release/umbra)")
    ap.add_argument("--seeds", type=parse_seeds, default=None, help="e.g. 1-3 or 1,4,7 (default 1-3; --short: 1)")
    ap.add_argument("--jobs", type=int, default=2, help="runs at once, at most 2 (default 2)")
    ap.add_argument("--work", default=None, help="directory for the runs (default out/feature-matrix[-short])")
    ap.add_argument("--md", default=None, help="the table (default docs/feature-matrix.md; --short: none)")
    ap.add_argument("--csv", default=None, help="the CSV (default tools/feature_matrix.csv; --short: none)")
    ap.add_argument("--short", action="store_true", help="a few cells, one seed, three intervals (for CI)")
    ap.add_argument("--only", default=None, help="keep cells whose planner/execution/scenario/mode contain this")
    ap.add_argument("--from-records", metavar="FILE", default=None,
                    help="write the table from a records.jsonl of an earlier invocation instead of flying")
    args = ap.parse_args(argv)
    if not 1 <= args.jobs <= 2:
        print("--jobs: between 1 and 2", file=sys.stderr)
        return 2
    umbra = os.path.abspath(args.umbra)
    if not os.access(umbra, os.X_OK):
        print(f"--umbra: {umbra} is not an executable", file=sys.stderr)
        return 2
    seeds = args.seeds or ([1] if args.short else [1, 2, 3])
    work = os.path.abspath(args.work or os.path.join(ROOT, "out", "feature-matrix" + ("-short" if args.short else "")))
    md = args.md or (None if args.short else os.path.join(ROOT, "docs", "feature-matrix.md"))
    csv_path = args.csv or (None if args.short else os.path.join(HERE, "feature_matrix.csv"))
    if args.short:
        cells, sets = SHORT, SHORT_SET
    else:
        cells = [(p, x, sc, m) for (_, _, sc) in WORLDS for m in MODES for x in EXECUTIONS for p in PLANNERS]
        sets = []
    if args.only:
        cells = [c for c in cells if any(args.only in part for part in c)]
    for _, _, sc, _ in cells:
        if not os.path.exists(os.path.join(ROOT, sc)):
            print(f"{sc}: no such scenario", file=sys.stderr)
            return 2
    os.makedirs(work, exist_ok=True)
    jobs = []
    for s in seeds:  # seed by seed, so an interrupted invocation leaves whole seeds behind
        for (p, x, sc, m) in cells:
            name = f"{m}-{os.path.basename(sc)[:-5]}-{x}-{p}-s{s}"
            out = os.path.relpath(os.path.join(work, name), ROOT)
            jobs.append((p, x, sc, m, s, out, umbra, sets))
    t0 = time.monotonic()
    records = []
    if args.from_records:
        with open(args.from_records) as f:
            records = [json.loads(line) for line in f if line.strip()]
        jobs = []
    log = open(os.path.join(work, "records.jsonl"), "w") if jobs else None
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for rec in pool.map(fly, jobs):
            records.append(rec)
            log.write(json.dumps(rec) + "\n")
            log.flush()
            tag = rec["status"]
            if tag == "ok":
                tag = (f"E {rec['E']:.4f} D {rec['D']:.4f} slots {rec['slot_total']} between {rec['between_total']} "
                       f"gate {rec['gate']['covered']}/{rec['gate']['uncovered_hard']}"
                       + (f" DISAGREES {len(rec['failures'])}" if rec["failures"] else ""))
            else:
                tag += ": " + rec["reason"]
            print(f"[{len(records)}/{len(jobs)}] {rec['seconds']:6.1f} s  {rec['command']}  {tag}", flush=True)
    seconds = time.monotonic() - t0
    if log:
        log.close()
    else:
        seconds = None  # the records' own invocation had the wall time
    seeds = sorted({r["seed"] for r in records})
    records = [regate(r) for r in records]
    rows = summarise(records)
    line = "python3 tools/feature_matrix.py" + (" --short" if args.short else "") + \
        f" --seeds {','.join(map(str, seeds))}" + (f" --only {shlex.quote(args.only)}" if args.only else "")
    if csv_path:
        write_csv(csv_path, rows)
    if md:
        write_md(md, rows, records, line, seconds)
    bad = violations(rows, records)
    for r in rows:
        if r["skipped"]:
            print(f"skipped: {r['planner']} {r['execution']} {r['scenario']} {r['mode']}: {r['reason']}")
    if bad:
        print(f"{len(bad)} problem(s):")
        for b in bad:
            print("  " + b)
        return 1
    print(f"ok: {sum(r['status'] == 'ok' for r in records)} runs checked, "
          f"{sum(r['status'] == 'skipped' for r in records)} skipped"
          + (f", in {seconds:.0f} s" if seconds is not None else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
