"""The SCA peer in receding horizon on the paper's cases, judged by `umbra evaluate`.

For each case: `umbra compare` flies rrt, rrt-paper and complete-certified; the SCA peer flies
the same scenario interval by interval from three start policies (rrt's plan for the interval,
a straight line, the better of the two) in two variants (a: the continuous solution as solved,
b: its nearest (13) controls flown from the interval's true start); every trajectory is written
as a trajectory.csv and judged by `umbra evaluate --json`. Prints one table and writes it as CSV.
See README.md.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import model as m
import sca

REFERENCE_PLANNERS = ("rrt", "rrt-paper", "complete-certified")
POLICIES = ("rrt", "line", "best")  # where each interval's SCA starts
VARIANTS = ("a", "b")  # a: as solved (continuous controls); b: flown under (13)
RRT_SEED_STRIDE = 1000  # interval k's rrt start is planned with seed S + 1000*k


class Umbra:
    """The umbra binary, run as a subprocess."""

    def __init__(self, binary: str, work: Path):
        self.binary = binary
        self.work = work

    def __call__(self, *args: str) -> str:
        done = subprocess.run([self.binary, *args], capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"umbra {' '.join(args)}: exit {done.returncode}\n{done.stderr}")
        return done.stdout

    def rrt_plan(self, scenario: Path, s: m.Scenario, state: m.State, seed: int):
        """rrt's plan for one interval from a state: (states 0..L, plan ms), or None if refused."""
        out = self.work / "rrt-interval"
        args = [
            "run",
            str(scenario),
            "--planner",
            "rrt",
            "--seed",
            str(seed),
            "--set",
            "mission.intervals=1",
            "--out",
            str(out),
        ]
        for i in range(len(s.uavs)):
            x, y, z = (repr(float(v)) for v in state.position_m[i])
            args += [
                "--set",
                f"uav[{i}].position_m=[{x},{y},{z}]",
                "--set",
                f"uav[{i}].heading_rad={repr(m.wrap(float(state.heading_rad[i])))}",
            ]
        try:
            self(*args)
        except RuntimeError as e:
            print(f"  rrt start refused ({str(e).splitlines()[-1]}); using the straight start alone", file=sys.stderr)
            return None
        timing = json.loads((out / "timing.json").read_text())
        return m.read_trajectory(s, out / "trajectory.csv"), float(timing["per_interval_ms"][0])

    def evaluate(self, scenario: Path, trajectory: Path) -> dict:
        return json.loads(self("evaluate", str(scenario), str(trajectory), "--json"))


def controls_from(states: list[m.State], start: m.State):
    """(headings (N, L+1), altitudes (N, L)) of a plan, its headings continued from start's."""
    turns = np.array(
        [
            [m.wrap(float(b.heading_rad[i] - a.heading_rad[i])) for a, b in zip(states, states[1:])]
            for i in range(len(start.heading_rad))
        ]
    )
    headings = start.heading_rad[:, None] + np.concatenate(
        (np.zeros((len(turns), 1)), np.cumsum(turns, axis=1)), axis=1
    )
    altitudes = np.array([st.position_m[:, 2] for st in states[1:]]).T
    return headings, altitudes


def straight(s: m.Scenario, start: m.State):
    """The straight-line start: no turn, no climb."""
    return np.repeat(start.heading_rad[:, None], s.slots + 1, axis=1), np.repeat(
        start.position_m[:, 2:3], s.slots, axis=1
    )


@dataclass
class IntervalLog:
    interval: int
    start_used: str  # which start the flown plan came from
    plan_ms: float  # SCA iterations (both starts for "best"), plus rrt's plan time if used
    rrt_ms: float  # rrt's own plan time (its timing.json), 0 without it
    iterations: int  # subproblems solved, both starts together
    converged: bool  # every start stopped on the relative change
    penalty: float  # rho at the end, of the flown plan
    planned_objective: float  # (9) of the SCA plan flown
    planned_violation: float  # its normalised violation of (10)-(12)
    flown_objective: float  # (9) as flown (= planned for variant a)
    rrt_start_objective: float  # (9) and violation of each start and of SCA from it (nan: not run)
    rrt_start_violation: float
    rrt_sca_objective: float
    rrt_sca_violation: float
    line_start_objective: float
    line_start_violation: float
    line_sca_objective: float
    line_sca_violation: float


def preference(it: sca.Iterate):
    """Which of two plans to fly: one that meets (10)-(12) over one that does not, then the
    higher (9), or among plans that break them the smaller violation."""
    feasible = it.violation == 0.0
    return (feasible, it.objective if feasible else -it.violation)


def fly_receding(
    umbra: Umbra, scenario: Path, s: m.Scenario, sub: sca.Subproblem, policy: str, variant: str, seed: int
):
    """K intervals of SCA, each from the state the last one reached. Returns states, logs."""
    state = m.start_state(s)
    states = [state.copy()]
    logs = []
    nan = float("nan")
    for k in range(s.intervals):
        first_step = k * s.slots + 1
        starts = []
        rrt_ms = 0.0
        if policy in ("rrt", "best"):
            planned = umbra.rrt_plan(scenario, s, state, seed + RRT_SEED_STRIDE * k)
            if planned is not None:
                plan_states, rrt_ms = planned
                starts.append(("rrt", *controls_from(plan_states, state)))
        if policy in ("line", "best") or not starts:
            starts.append(("line", *straight(s, state)))
        t0 = time.perf_counter()
        results = {name: sca.optimise(sub, state, h, z, first_step) for name, h, z in starts}
        sca_ms = (time.perf_counter() - t0) * 1e3
        name = max(results, key=lambda n: preference(results[n].best))
        plan = results[name].best
        if variant == "a":
            headings, altitudes = plan.headings, plan.altitudes
        else:
            headings, altitudes = m.quantise(s, state, plan.headings, plan.altitudes)
        positions = m.fly(s, state, headings, altitudes)
        for l in range(s.slots):
            states.append(m.State(positions[:, l, :].copy(), headings[:, l + 1].copy()))
        fields = {}
        for start_name, h, z in starts:
            first = sca.make_iterate(s, state, *sca.project(s, state, h, z), first_step, sub.opt)
            best = results[start_name].best
            fields |= {
                f"{start_name}_start_objective": first.objective,
                f"{start_name}_start_violation": first.violation,
                f"{start_name}_sca_objective": best.objective,
                f"{start_name}_sca_violation": best.violation,
            }
        for key in (
            "rrt_start_objective",
            "rrt_start_violation",
            "rrt_sca_objective",
            "rrt_sca_violation",
            "line_start_objective",
            "line_start_violation",
            "line_sca_objective",
            "line_sca_violation",
        ):
            fields.setdefault(key, nan)
        logs.append(
            IntervalLog(
                interval=k,
                start_used=name,
                plan_ms=sca_ms + rrt_ms,
                rrt_ms=rrt_ms,
                iterations=sum(r.iterations for r in results.values()),
                converged=all(r.converged for r in results.values()),
                penalty=results[name].penalty,
                planned_objective=plan.objective,
                planned_violation=plan.violation,
                flown_objective=m.objective(s, state, positions),
                **fields,
            )
        )
        state = states[-1].copy()
    return states, logs


def structure(s: m.Scenario, states: list[m.State]) -> dict:
    """What a trajectory does per slot: turns and climbs at, inside or off their bounds, the
    split of (7) between its angle and distance terms, and how distances oscillate."""
    pos = np.array([st.position_m for st in states]).transpose(1, 0, 2)  # (N, steps+1, 3)
    head = np.array([st.heading_rad for st in states]).T
    turns = np.vectorize(m.wrap)(np.diff(head, axis=1))
    climbs = np.diff(pos[:, :, 2], axis=1)
    u = np.array([[x.turn_rate_rps * s.slot_s] for x in s.uavs])
    w = np.array([[x.climb_rate_mps * s.slot_s] for x in s.uavs])
    d, a = m.distances(s, pos), m.angles(s, pos)  # (N, M, steps+1)
    dd, da = np.abs(np.diff(d, axis=2)), s.eta * np.abs(np.diff(a, axis=2))
    signs = np.sign(np.diff(d, axis=2))
    reversals = np.sum(signs[:, :, 1:] * signs[:, :, :-1] < 0)
    # first-order split of each delta d into the horizontal move and the climb, and how well
    # the horizontal move lines up with the node -> UAV direction (1: straight in or out)
    v = pos[:, None, :-1, :] - s.nodes[None, :, None, :]  # (N, M, steps, 3), at each slot's start
    step = np.diff(pos, axis=1)[:, None, :, :]  # (N, 1, steps, 3)
    dist0 = np.linalg.norm(v, axis=-1)
    vertical = v[..., 2] * step[..., 2] / dist0
    horizontal_dir = step[..., :2] / np.linalg.norm(step[..., :2], axis=-1, keepdims=True)
    radial_dir = v[..., :2] / np.linalg.norm(v[..., :2], axis=-1, keepdims=True)
    alignment = np.abs(np.sum(horizontal_dir * radial_dir, axis=-1))
    tol = 1e-9
    return {
        "radial_alignment": float(alignment.mean()),
        "climb_share_of_delta_d": float(np.sum(signs * vertical) / np.sum(dd)),
        "turn_full_share": float(np.mean(np.abs(np.abs(turns) - u) <= tol)),
        "turn_zero_share": float(np.mean(np.abs(turns) <= tol)),
        "turn_between_share": float(np.mean((np.abs(turns) > tol) & (np.abs(np.abs(turns) - u) > tol))),
        "climb_full_share": float(np.mean(np.abs(np.abs(climbs) - w) <= 1e-6)),
        "climb_zero_share": float(np.mean(np.abs(climbs) <= 1e-6)),
        "mean_abs_delta_d_m": float(dd.mean() / s.slot_s),
        "mean_eta_abs_delta_alpha": float(da.mean() / s.slot_s),
        "distance_reversals_per_interval": float(reversals / (len(s.uavs) * len(s.nodes) * s.intervals)),
        "altitude_min_m": float(pos[:, 1:, 2].min()),
        "altitude_max_m": float(pos[:, 1:, 2].max()),
        "altitude_mean_m": float(pos[:, 1:, 2].mean()),
        "distance_min_m": float(d[:, :, 1:].min()),
        "distance_max_m": float(d[:, :, 1:].max()),
    }


def p95(values: list[float]) -> float:
    """The nearest-rank 95th percentile."""
    v = sorted(values)
    return v[max(0, int(np.ceil(0.95 * len(v))) - 1)]


def mean_ci(values: list[float]) -> tuple[float, float]:
    """Mean and the half-width of its 95% t interval (0 for one value)."""
    if len(values) < 2:
        return float(values[0]), 0.0
    t = {2: 12.706, 3: 4.303, 4: 3.182, 5: 2.776, 6: 2.571, 7: 2.447, 8: 2.365, 9: 2.306, 10: 2.262}
    n = len(values)
    return statistics.fmean(values), t.get(n, 1.96) * statistics.stdev(values) / np.sqrt(n)


def reference_rows(case: str, compare_dir: Path, steps: int) -> list[dict]:
    data = json.loads((compare_dir / "compare.json").read_text())
    per_run = list(csv.DictReader(open(compare_dir / "compare.csv")))
    rows = []
    for p in data["planners"]:
        runs = [r for r in per_run if r["planner"] == p["planner"]]
        e, d = p["eavesdropping_ratio"], p["mean_disguise"]
        rows.append(
            {
                "case": case,
                "planner": p["planner"],
                "runs": p["runs"],
                "E": e["mean"],
                "E_min": e["min"],
                "D": d["mean"],
                "D_ci95": d["ci95"],
                "dynamics_violations": sum(int(r["dynamics_violations"]) for r in runs),
                # a step below C at some node is what E counts; compare.csv has no other counts
                "eavesdropping_violations": round(sum((1.0 - float(r["eavesdropping_ratio"])) for r in runs) * steps),
                "infeasible_intervals": p["infeasible_intervals"],
                "intervals": p["intervals"],
                "min_snr_margin_db": min(float(r["min_snr_margin_db"]) for r in runs),
                "min_separation_m": min(
                    (float(r["min_separation_m"]) for r in runs if r["min_separation_m"]), default=None
                ),
                "min_mean_distance_margin_m": min(float(r["min_mean_distance_margin_m"]) for r in runs),
                "plan_ms_median": p["plan_ms"]["median"],
                "plan_ms_p95": p["plan_ms"]["p95"],
            }
        )
    return rows


def read_logs(path: Path) -> list[dict]:
    """intervals.csv of one SCA run, with numbers as numbers."""
    rows = []
    for r in csv.DictReader(open(path)):
        rows.append(
            {k: (v if k == "start_used" else v == "True" if k == "converged" else float(v)) for k, v in r.items()}
        )
    return rows


def sca_row(case: str, planner: str, evaluations: list[dict], logs: list[list[dict]]) -> dict:
    e = [x["eavesdropping_ratio"] for x in evaluations]
    d_mean, d_ci = mean_ci([x["mean_disguise"] for x in evaluations])
    v = lambda key: sum(x["violations"][key] for x in evaluations)  # noqa: E731
    flat = [log for run in logs for log in run]
    plan = [log["plan_ms"] for log in flat]
    seps = [x["min_separation_m"] for x in evaluations if x["min_separation_m"] is not None]
    with_rrt = [log for log in flat if log["rrt_start_objective"] == log["rrt_start_objective"]]
    return {
        "case": case,
        "planner": planner,
        "runs": len(evaluations),
        "E": statistics.fmean(e),
        "E_min": min(e),
        "D": d_mean,
        "D_ci95": d_ci,
        "dynamics_violations": v("dynamics"),
        "infeasible_intervals": sum(x["infeasible_intervals"] for x in evaluations),
        "intervals": sum(x["intervals"] for x in evaluations),
        "min_snr_margin_db": min(x["min_snr_margin_db"] for x in evaluations),
        "min_separation_m": min(seps) if seps else None,
        "min_mean_distance_margin_m": min(x["min_mean_distance_margin_m"] for x in evaluations),
        "plan_ms_median": statistics.median(plan),
        "plan_ms_p95": p95(plan),
        "eavesdropping_violations": v("eavesdropping"),
        "safety_violations": v("safety"),
        "mean_distance_violations": v("mean_distance"),
        "dynamics_violations_over_1e-3": sum(
            1
            for x in evaluations
            for v in x["violation_list"]
            if v["constraint"] == "dynamics"
            and (v["turn_error_rad"] > 1e-3 or v["position_error_m"] > 1e-3 or v["outside_band"])
        ),
        "max_turn_error_rad": max(x["dynamics"]["max_turn_error_rad"] for x in evaluations),
        "max_position_error_m": max(x["dynamics"]["max_position_error_m"] for x in evaluations),
        # intervals whose SCA plan already broke (10)-(12) as planned (the rest of the
        # evaluator's infeasible intervals broke when flown under (13), variant b)
        "planned_infeasible_intervals": sum(log["planned_violation"] > 0 for log in flat),
        # intervals from whose start rrt's own plan breaks (10)-(12) too
        "rrt_start_infeasible_intervals": sum(log["rrt_start_violation"] > 0 for log in with_rrt),
        # (9) of SCA from rrt's plan over (9) of that plan, intervals where both meet (10)-(12)
        "sca_over_rrt_objective": statistics.fmean(
            [
                log["rrt_sca_objective"] / log["rrt_start_objective"]
                for log in with_rrt
                if log["rrt_start_violation"] == 0 and log["rrt_sca_violation"] == 0
            ]
            or [float("nan")]
        ),
        # (9) as flown over (9) as planned: 1 for variant a; what rounding to (13) costs for b
        "flown_over_planned_objective": statistics.fmean(
            log["flown_objective"] / log["planned_objective"] for log in flat
        ),
        "mean_iterations": statistics.fmean(log["iterations"] for log in flat),
        "converged_share": statistics.fmean(log["converged"] for log in flat),
        "rrt_start_won_share": statistics.fmean(log["start_used"] == "rrt" for log in flat),
    }


COLUMNS = [
    "case",
    "planner",
    "runs",
    "E",
    "E_min",
    "D",
    "D_ci95",
    "dynamics_violations",
    "dynamics_violations_over_1e-3",
    "eavesdropping_violations",
    "safety_violations",
    "mean_distance_violations",
    "infeasible_intervals",
    "intervals",
    "min_snr_margin_db",
    "min_separation_m",
    "min_mean_distance_margin_m",
    "max_turn_error_rad",
    "max_position_error_m",
    "plan_ms_median",
    "plan_ms_p95",
    "planned_infeasible_intervals",
    "rrt_start_infeasible_intervals",
    "sca_over_rrt_objective",
    "flown_over_planned_objective",
    "mean_iterations",
    "converged_share",
    "rrt_start_won_share",
]


def fmt(value, digits=3) -> str:
    if value is None or value == "":
        return "-"
    if isinstance(value, float):
        if value != value:
            return "-"
        return f"{value:.{digits}f}"
    return str(value)


def table_line(cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def markdown(rows: list[dict]) -> str:
    head = [
        "case", "planner", "runs", "E (min)", "D ± 95% CI", "violations (10) / (11) / (12) / (13) (> 1e-3)",
        "infeasible intervals", "min SNR margin dB", "min separation m", "min (12) margin m", "plan ms median / p95",
    ]  # fmt: skip
    lines = [table_line(head), table_line(["---"] * len(head))]
    for r in rows:
        counts = ("eavesdropping_violations", "safety_violations", "mean_distance_violations", "dynamics_violations")
        viol = " / ".join(fmt(r.get(k)) for k in counts)
        if r.get("dynamics_violations_over_1e-3") is not None:
            viol += f" ({fmt(r['dynamics_violations_over_1e-3'])})"
        cells = [
            r["case"],
            r["planner"],
            r["runs"],
            f"{fmt(r['E'])} ({fmt(r['E_min'])})",
            f"{fmt(r['D'])} ± {fmt(r['D_ci95'])}",
            viol,
            f"{r['infeasible_intervals']} of {r['intervals']}",
            fmt(r["min_snr_margin_db"]),
            fmt(r["min_separation_m"], 1),
            fmt(r["min_mean_distance_margin_m"], 1),
            f"{fmt(r['plan_ms_median'], 2)} / {fmt(r['plan_ms_p95'], 2)}",
        ]
        lines.append(table_line(cells))
    return "\n".join(lines)


def fly_case(umbra: Umbra, out: Path, c: str, args, policies: list[str], opt: sca.Options) -> None:
    """Every flight of one case, written to out/caseN/."""
    case = f"case{c}"
    case_dir = out / case
    if case_dir.exists():
        shutil.rmtree(case_dir)
    case_dir.mkdir(parents=True)
    scenario = case_dir / "scenario.toml"
    gen = ["generate", "--base", f"scenarios/paper/{case}.toml", "--out", str(scenario)]
    if args.intervals is not None:
        gen += ["--set", f"mission.intervals={args.intervals}"]
    if args.budget_nodes is not None:
        gen += ["--set", f"planner.budget_nodes={args.budget_nodes}"]  # complete-certified's only
    umbra(*gen)
    s = m.load_scenario(scenario)
    if not args.no_compare:
        t0 = time.perf_counter()
        umbra(
            "compare",
            str(scenario),
            "--planners",
            ",".join(REFERENCE_PLANNERS),
            "--runs",
            str(args.seeds),
            "--out",
            str(case_dir / "compare"),
        )
        print(f"{case}: umbra compare, {args.seeds} runs: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    t0 = time.perf_counter()
    sub = sca.Subproblem(s, opt)
    start = m.start_state(s)
    sub.solve(start, sca.make_iterate(s, start, *straight(s, start), 1, opt), opt.radius_rad, 1)
    print(
        f"{case}: SCA subproblem compiled in {(time.perf_counter() - t0) * 1e3:.0f} ms (once per case, not in plan times)",
        file=sys.stderr,
    )
    for policy in policies:
        seeds = [s.seed] if policy == "line" else list(range(s.seed, s.seed + args.seeds))
        for variant in VARIANTS:
            t0 = time.perf_counter()
            for seed in seeds:
                states, logs = fly_receding(umbra, scenario, s, sub, policy, variant, seed)
                run_dir = case_dir / f"sca-{policy}-{variant}-seed{seed}"
                run_dir.mkdir()
                traj = run_dir / "trajectory.csv"
                m.write_trajectory(s, traj, states)
                ev = umbra.evaluate(scenario, traj)
                listed = sum(1 for v in ev["violation_list"] if v["constraint"] == "dynamics")
                if listed != ev["violations"]["dynamics"]:
                    raise RuntimeError(f"{traj}: the violation list is cut short; counts above 1e-3 would be wrong")
                (run_dir / "metrics.json").write_text(json.dumps(ev, indent=1))
                with open(run_dir / "intervals.csv", "w", newline="") as f:
                    w = csv.writer(f)
                    w.writerow(list(IntervalLog.__dataclass_fields__))
                    for log in logs:
                        w.writerow(list(vars(log).values()))
            print(
                f"{case}: sca-{policy} ({variant}), {len(seeds)} runs: {time.perf_counter() - t0:.1f} s",
                file=sys.stderr,
            )
    for planner in ("rrt",) + (("complete-certified",) if not args.no_compare else ()):
        # one run of each Umbra planner at the scenario's seed, for the structure table
        umbra(
            "run",
            str(scenario),
            "--planner",
            planner,
            "--seed",
            str(s.seed),
            "--out",
            str(case_dir / f"umbra-{planner}-seed{s.seed}"),
        )


def summarise(out: Path, cases: list[str], policies: list[str]) -> tuple[list[dict], list[dict]]:
    """The table and the structure figures, from the files fly_case wrote."""
    rows, structures = [], []
    for c in cases:
        case_dir = out / f"case{c}"
        s = m.load_scenario(case_dir / "scenario.toml")
        if (case_dir / "compare" / "compare.json").exists():
            rows += reference_rows(c, case_dir / "compare", s.intervals * s.slots)
        for policy in policies:
            for variant in VARIANTS:
                dirs = sorted(
                    case_dir.glob(f"sca-{policy}-{variant}-seed*"), key=lambda p: int(p.name.rsplit("seed", 1)[1])
                )
                evaluations = [json.loads((d / "metrics.json").read_text()) for d in dirs]
                logs = [read_logs(d / "intervals.csv") for d in dirs]
                rows.append(sca_row(c, f"sca-{policy} ({variant})", evaluations, logs))
                for d in dirs:
                    st = structure(s, m.read_trajectory(s, d / "trajectory.csv"))
                    structures.append(
                        {
                            "case": c,
                            "planner": f"sca-{policy} ({variant})",
                            "seed": int(d.name.rsplit("seed", 1)[1]),
                            **st,
                        }
                    )
        for d in sorted(case_dir.glob("umbra-*-seed*")):
            planner, seed = d.name[len("umbra-") :].rsplit("-seed", 1)
            structures.append(
                {
                    "case": c,
                    "planner": planner,
                    "seed": int(seed),
                    **structure(s, m.read_trajectory(s, d / "trajectory.csv")),
                }
            )
    with open(out / "sca-table.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in COLUMNS})
    with open(out / "sca-structure.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(structures[0]))
        w.writeheader()
        w.writerows(structures)
    return rows, structures


def structure_markdown(structures: list[dict]) -> str:
    """Means over the runs of each case and planner."""
    groups: dict[tuple, list[dict]] = {}
    for r in structures:
        groups.setdefault((r["case"], r["planner"]), []).append(r)
    head = [
        "case", "planner", "runs", "turns at ±U / 0 / between", "climbs at ±W / 0", "mean \\|Δd\\| m",
        "of which climbs", "radial alignment", "mean η\\|Δα\\|", "Δd reversals per interval",
        "altitude min–max (mean) m", "distance min–max m",
    ]  # fmt: skip
    lines = [table_line(head), table_line(["---"] * len(head))]
    for (case, planner), rs in groups.items():
        mean = lambda k: statistics.fmean(r[k] for r in rs)  # noqa: E731
        low = lambda k: min(r[k] for r in rs)  # noqa: E731
        high = lambda k: max(r[k] for r in rs)  # noqa: E731
        cells = [
            case,
            planner,
            len(rs),
            f"{mean('turn_full_share'):.2f} / {mean('turn_zero_share'):.2f} / {mean('turn_between_share'):.2f}",
            f"{mean('climb_full_share'):.2f} / {mean('climb_zero_share'):.2f}",
            f"{mean('mean_abs_delta_d_m'):.2f}",
            f"{mean('climb_share_of_delta_d'):.2f}",
            f"{mean('radial_alignment'):.3f}",
            f"{mean('mean_eta_abs_delta_alpha'):.3f}",
            f"{mean('distance_reversals_per_interval'):.2f}",
            f"{low('altitude_min_m'):.0f}–{high('altitude_max_m'):.0f} ({mean('altitude_mean_m'):.0f})",
            f"{low('distance_min_m'):.0f}–{high('distance_max_m'):.0f}",
        ]
        lines.append(table_line(cells))
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--umbra", required=True, help="the umbra binary")
    ap.add_argument("--cases", default="1,2,3,4,5,6", help="paper cases, comma-separated")
    ap.add_argument("--seeds", type=int, default=5, help="seeds 1..S for rrt's starts (and compare --runs)")
    ap.add_argument("--intervals", type=int, default=None, help="K (default: the scenario's)")
    ap.add_argument(
        "--budget-nodes",
        type=int,
        default=200_000,
        help="complete-certified's planner.budget_nodes per interval (default 2e5, as umbra reproduce table2)",
    )
    ap.add_argument("--policies", default=",".join(POLICIES))
    ap.add_argument("--out", default="target/sca-peer")
    ap.add_argument("--no-compare", action="store_true", help="skip umbra compare (SCA rows only)")
    ap.add_argument("--summarise", action="store_true", help="only rebuild the tables from the files in --out")
    args = ap.parse_args()
    out = Path(args.out)
    cases, policies = args.cases.split(","), args.policies.split(",")
    bad = [c for c in cases if c not in ("1", "2", "3", "4", "5", "6")]
    if bad:
        print(f"--cases: {','.join(bad)} is not a paper case (1-6)", file=sys.stderr)
        return 2
    bad = [p for p in policies if p not in POLICIES]
    if bad:
        print(f"--policies: {','.join(bad)} is not one of {','.join(POLICIES)}", file=sys.stderr)
        return 2
    if not args.summarise:
        out.mkdir(parents=True, exist_ok=True)
        work = out / "tmp"
        work.mkdir(exist_ok=True)
        umbra = Umbra(args.umbra, work)
        started, load_at_start = time.perf_counter(), list(os.getloadavg())
        for c in cases:
            fly_case(umbra, out, c, args, policies, sca.Options())
        shutil.rmtree(work, ignore_errors=True)
        import clarabel
        import cvxpy

        (out / "environment.json").write_text(
            json.dumps(
                {
                    "umbra": umbra("--version").strip(),
                    "cvxpy": cvxpy.__version__,
                    "clarabel": clarabel.__version__,
                    "numpy": np.__version__,
                    "python": sys.version.split()[0],
                    "load_average_at_start": load_at_start,
                    "load_average_at_end": list(os.getloadavg()),
                    "wall_s": time.perf_counter() - started,
                    "cases": args.cases,
                    "seeds": args.seeds,
                    "intervals": args.intervals,
                    "budget_nodes": args.budget_nodes,
                },
                indent=1,
            )
        )
    rows, structures = summarise(out, cases, policies)
    print(markdown(rows))
    print()
    print(structure_markdown(structures))
    print(f"\nwrote {out / 'sca-table.csv'} and {out / 'sca-structure.csv'}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except m.ScenarioError as e:  # a scenario the peer does not cover: names the file and key
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
