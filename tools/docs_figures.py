#!/usr/bin/env python3
"""The figures the docs quote, measured: every block between
`<!-- figure NAME -->` and `<!-- /figure NAME -->` in README.md and docs/*.md is the output of
one generator below, and every generated scenario's first line reruns the command that made it.

    python3 tools/docs_figures.py [--umbra target/release/umbra] [--write] [--short]
                                  [--work DIR] [--only NAME]

Without --write it checks: exit 1, naming the document and the figure, when a block differs
from what the generator gives now (a change of defaults that moves a documented figure fails
here), or when a scenario's first line does not regenerate it. --write rewrites the blocks.
--short leaves out the generators marked long (the JSBSim seed table: 50 flights). --work DIR
keeps the runs, and later calls with the same DIR reuse them; DIR records the binary's SHA-256,
and a DIR made by another binary is refused (exit 2). Generators
that fly JSBSim need tools/python/env.sh's environment. Python standard library only.
"""
import argparse
import csv
import glob
import hashlib
import json
import os
import re
import shlex
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class Runner:
    def __init__(self, umbra, work):
        self.umbra = umbra
        self.work = work

    def run(self, name, argv):
        """`umbra run ARGV --out WORK/NAME` once; its metrics.json."""
        out = os.path.join(self.work, name)
        if not os.path.exists(os.path.join(out, "metrics.json")):
            self.check([self.umbra, "run"] + argv + ["--out", out])
        with open(os.path.join(out, "metrics.json")) as f:
            return json.load(f)

    def jsbsim(self, name, argv):
        """tools/vehicles/fly_jsbsim.sh ARGV --out WORK/NAME once; its metrics.json."""
        out = os.path.join(self.work, name)
        if not os.path.exists(os.path.join(out, "metrics.json")):
            env = dict(os.environ, UMBRA=self.umbra)
            self.check(["bash", os.path.join(ROOT, "tools/vehicles/fly_jsbsim.sh")] + argv + ["--out", out], env)
        with open(os.path.join(out, "metrics.json")) as f:
            return json.load(f)

    @staticmethod
    def check(cmd, env=None):
        p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env=env)
        if p.returncode != 0:
            sys.exit(f"{shlex.join(cmd)} exited {p.returncode}:\n{p.stderr[-3000:]}")
        return p.stdout


def signed(x, digits):
    """A number with a real minus sign, as the docs print them."""
    return f"{x:.{digits}f}".replace("-", "−")


def python_example(r):
    m = r.run("case5-rrt", ["scenarios/paper/case5.toml", "--planner", "rrt", "--seed", "1"])
    return f"prints `E {m['eavesdropping_ratio']:.3f}  D {m['mean_disguise']:.4f}`"


def table2(r):
    """complete-certified against rrt on Cases 1-6: `umbra reproduce table2 --runs 20 --jobs 2`."""
    out = os.path.join(r.work, "table2")
    if not os.path.exists(os.path.join(out, "table2.csv")):
        r.check([r.umbra, "reproduce", "table2", "--runs", "20", "--jobs", "2", "--out", out])
    with open(os.path.join(out, "table2.csv")) as f:
        rows = list(csv.DictReader(f))
    lines = ["| case | E | D | infeasible intervals | proven optimal | largest gap of an interval, (9) "
             "| rrt's D | D(rrt) ÷ D |", "|---|---|---|---|---|---|---|---|"]
    for case in sorted({row["case"] for row in rows}, key=int):
        by = {row["planner"]: row for row in rows if row["case"] == case}
        c, rrt = by["complete-certified"], by["rrt"]
        gap = f"{float(c['max_gap']):.3f}" if c["max_gap"] else "–"
        lines.append(f"| {case} | {float(c['e_mean']):.3f} | {float(c['d_mean']):.3f} ± {float(c['d_ci95']):.3f} "
                     f"| {c['infeasible_intervals']} of {c['intervals']} | {c['optimal_intervals']} of {c['intervals']} "
                     f"| {gap} | {float(rrt['d_mean']):.3f} ± {float(rrt['d_ci95']):.3f} "
                     f"| {float(c['rrt_d_ratio']):.3f} |")
    return "\n".join(lines)


def proven_gaps(r):
    """complete-certified's proven gap per interval at 2e6 nodes, seed 1, Cases 1-6."""
    rel = {}
    for case in range(1, 7):
        out = os.path.join(r.work, f"gaps-case{case}")
        if not os.path.exists(os.path.join(out, "intervals.csv")):
            r.check([r.umbra, "run", f"scenarios/paper/case{case}.toml", "--planner", "complete-certified",
                     "--budget-nodes", "2000000", "--threads", "1", "--out", out])
        with open(os.path.join(out, "intervals.csv")) as f:
            rel[case] = [(0.0 if row["status"] == "optimal" else float(row["gap"]) / float(row["objective"]),
                          row["status"] == "optimal") for row in csv.DictReader(f)]
    pct = lambda x: "0" if x == 0 else f"{100 * x:.1f} %"
    cells = {
        "largest gap ÷ (9) of an interval": [pct(max(g for g, _ in rel[c])) for c in rel],
        "mean over the 10 intervals": [pct(sum(g for g, _ in rel[c]) / len(rel[c])) for c in rel],
        "intervals proven optimal": [str(sum(o for _, o in rel[c])) for c in rel],
        "intervals proven within 1 %": [str(sum(g <= 0.01 for g, _ in rel[c])) for c in rel],
    }
    rows = ["| case | " + " | ".join(str(c) for c in rel) + " |", "|---|" + "---|" * len(rel)]
    rows += [f"| {label} | " + " | ".join(v) + " |" for label, v in cells.items()]
    return "\n".join(rows)


def readme_rrt(r):
    rrt = r.run("case5-rrt", ["scenarios/paper/case5.toml", "--planner", "rrt", "--seed", "1"])
    paper = r.run("case5-rrt-paper", ["scenarios/paper/case5.toml", "--planner", "rrt-paper", "--seed", "1"])
    return (f"on Case 5 (seed 1), D {rrt['mean_disguise']:.2f} against rrt-paper's "
            f"{paper['mean_disguise']:.2f} (plan times: docs/performance.md)")


# rrt's local improvement: the settings before windows of turns, windows alone, and the defaults.
RRT_WINDOWS = [
    ("`rrt_samples = 250`, `polish = 2`, `polish_window = 1`, `primitives = 0`",
     ["--set", "planner.rrt_samples=250", "--set", "planner.polish=2", "--set", "planner.polish_window=1",
      "--set", "planner.primitives=0"]),
    ("`rrt_samples = 250`, `polish = 2`, `polish_window = 2`, `primitives = 0`",
     ["--set", "planner.rrt_samples=250", "--set", "planner.polish=2", "--set", "planner.polish_window=2",
      "--set", "planner.primitives=0"]),
    ("`rrt_samples = 50`, `polish = 2`, `polish_window = 2`, `primitives = 0`",
     ["--set", "planner.polish=2", "--set", "planner.primitives=0"]),
    ("`rrt_samples = 50`, `polish = 3`, `polish_window = 2`, `primitives = 0`", ["--set", "planner.primitives=0"]),
    ("`rrt_samples = 50`, `polish = 3`, `polish_window = 2`, `primitives = 3`", ["--set", "planner.primitives=3"]),
    ("the defaults: `rrt_samples = 50`, `polish = 3`, `polish_window = 2`, `primitives = 10`", []),
]


def rrt_windows(r):
    """D (mean ± sd) and the lowest E of rrt over 20 runs per paper case, per setting."""
    rows = ["| setting | " + " | ".join(f"Case {c}" for c in range(1, 7)) + " |",
            "|---|" + "---|" * 6]
    for label, extra in RRT_WINDOWS:
        cells = []
        for c in range(1, 7):
            out = os.path.join(r.work, f"windows-{len(rows)}-case{c}")
            if not os.path.exists(os.path.join(out, "compare.csv")):
                r.check([r.umbra, "compare", f"scenarios/paper/case{c}.toml", "--planners", "rrt", "--runs", "20",
                         "--out", out] + extra)
            with open(os.path.join(out, "compare.csv")) as f:
                runs = [row for row in csv.DictReader(f) if row["planner"] == "rrt"]
            d = [float(row["mean_disguise"]) for row in runs]
            e = min(float(row["eavesdropping_ratio"]) for row in runs)
            mean = sum(d) / len(d)
            sd = (sum((x - mean) ** 2 for x in d) / (len(d) - 1)) ** 0.5
            cells.append(f"{mean:.3f} ± {sd:.3f}" + ("" if e == 1.0 else f" (E ≥ {e:.3f})"))
        rows.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


JSBSIM = "scenarios/jsbsim/case5.toml"


# The settings the JSBSim tables compare: the scenario as shipped (plans from the plans' end
# states with rho from the airframe's envelope), and the paper's loop (plans from the flown
# states), without and with a margin.
JSBSIM_SETTINGS = [
    ("as shipped", []),
    ("ρ = 0", ["--deviation-m", "0"]),
    ("from flown states", ["--set", "execution.replan_from=flown"]),
    ("from flown states, ρ = 0 (the paper's loop)", ["--set", "execution.replan_from=flown", "--deviation-m", "0"]),
    ("from flown states, ρ = 0, 1 dB", ["--set", "execution.replan_from=flown", "--deviation-m", "0",
                                          "--margin-db", "1"]),
]


def jsbsim_flight(r, seed, extra):
    """The flight's metrics.json, with `uncertified`: its intervals that did not end certified
    (intervals.csv's `certified` column)."""
    name = f"js-s{seed}-{'-'.join(extra) or 'shipped'}"
    m = r.jsbsim(name, [JSBSIM, "--seed", str(seed)] + extra)
    with open(os.path.join(r.work, name, "intervals.csv")) as f:
        m["uncertified"] = sum(1 for row in csv.DictReader(f) if row["certified"] != "true")
    return m


def jsbsim_ideal(r, seed, extra):
    """The same scenario and settings flown ideally, (13) exactly: the D the airframe is
    measured against."""
    return r.run(f"js-ideal-s{seed}-{'-'.join(extra) or 'shipped'}", [JSBSIM, "--seed", str(seed)] + extra)


def jsbsim_settings(r):
    rows = ["| setting | continuous E | min SNR margin between slots | min separation (d_safe 20 m) | "
            "max tracking error | E at slots | D | D ÷ ideal D | uncertified intervals |",
            "|---|---|---|---|---|---|---|---|---|"]
    for label, extra in JSBSIM_SETTINGS:
        m, ideal = jsbsim_flight(r, 1, extra), jsbsim_ideal(r, 1, extra)
        c = m["continuous"]
        rows.append("| " + " | ".join([
            label, f"{c['eavesdropping_time_ratio']:.4f}", f"{signed(c['min_snr_margin_db'], 3)} dB",
            f"{c['min_separation_m']:.1f} m", f"{c['max_tracking_error_m']:.1f} m",
            f"{m['eavesdropping_ratio']:.4f}", f"{m['mean_disguise']:.3f}",
            f"{m['mean_disguise'] / ideal['mean_disguise']:.3f}",
            f"{m['uncertified']} of {m['intervals']}"]) + " |")
    return "\n".join(rows)


def jsbsim_seed_runs(r, extra):
    return [(jsbsim_flight(r, s, extra), jsbsim_ideal(r, s, extra)) for s in range(1, 11)]


def jsbsim_seeds(r):
    rows = ["| setting | continuous E: mean (worst) | runs with E < 1 | min SNR margin | min separation | "
            "max tracking error: mean (worst) | D (mean) | D ÷ ideal D (mean) | uncertified intervals |",
            "|---|---|---|---|---|---|---|---|---|"]
    for label, extra in JSBSIM_SETTINGS:
        runs = jsbsim_seed_runs(r, extra)
        ms = [m for m, _ in runs]
        e = [m["continuous"]["eavesdropping_time_ratio"] for m in ms]
        err = [m["continuous"]["max_tracking_error_m"] for m in ms]
        ratio = [m["mean_disguise"] / i["mean_disguise"] for m, i in runs]
        rows.append("| " + " | ".join([
            label, f"{sum(e) / len(e):.4f} ({min(e):.4f})", str(sum(1 for x in e if x < 1.0)),
            f"{signed(min(m['continuous']['min_snr_margin_db'] for m in ms), 3)} dB",
            f"{min(m['continuous']['min_separation_m'] for m in ms):.1f} m",
            f"{sum(err) / len(err):.1f} m ({max(err):.1f} m)",
            f"{sum(m['mean_disguise'] for m in ms) / len(ms):.3f}",
            f"{sum(ratio) / len(ratio):.3f}",
            f"{sum(m['uncertified'] for m in ms)} of {sum(m['intervals'] for m in ms)}",
        ]) + " |")
    return "\n".join(rows)


def jsbsim_rho():
    import tomllib
    with open(os.path.join(ROOT, JSBSIM), "rb") as f:
        return tomllib.load(f)["planner"]["deviation_m"]


def jsbsim_all_seeds(r):
    """The sentence on what the scenario as shipped keeps over seeds 1-10."""
    runs = jsbsim_seed_runs(r, [])
    ms = [m for m, _ in runs]
    rho = jsbsim_rho()
    e_ok = sum(1 for m in ms if m["continuous"]["eavesdropping_time_ratio"] >= 1.0)
    sep_ok = sum(1 for m in ms if m["continuous"]["min_separation_m"] >= 20.0)
    within = sum(1 for m in ms if m["continuous"]["max_tracking_error_m"] <= rho)
    uncertified = sum(m["uncertified"] for m in ms)
    return (f"continuous E = 1 on {e_ok} of 10 seeds, separation at least d_safe on {sep_ok} of 10, "
            f"the tracking error within ρ = {rho:g} m on {within} of 10, and {uncertified} of "
            f"{sum(m['intervals'] for m in ms)} intervals uncertified")


def jsbsim_rho_cost(r):
    """The sentence on what planning for rho costs in the ideal run."""
    with_rho = [jsbsim_ideal(r, s, []) for s in range(1, 11)]
    without = [jsbsim_ideal(r, s, ["--deviation-m", "0"]) for s in range(1, 11)]
    a = sum(m["mean_disguise"] for m in with_rho) / 10
    b = sum(m["mean_disguise"] for m in without) / 10
    return (f"flown ideally, the scenario gives D {a:.3f} with ρ = {jsbsim_rho():g} m and {b:.3f} with ρ = 0 "
            f"(seeds 1–10): planning for the airframe changes D by {100 * (a / b - 1):+.1f} %")


# The SCA peer's committed results (benches/peers/sca/run.sh writes them; see its README).
SCA_RESULTS = os.path.join(ROOT, "benches", "peers", "sca", "results")


def sca_rows(name):
    with open(os.path.join(SCA_RESULTS, name)) as f:
        return list(csv.DictReader(f))


def margin(x):
    """An SNR margin in dB: 3 decimals, 4 where 3 would round a nonzero margin to zero."""
    v = float(x)
    return signed(v, 4 if v != 0 and abs(v) < 0.0005 else 3)


def sca_table(r):
    """Every planner's E, D, infeasible intervals, SNR margin and plan time, from sca-table.csv."""
    lines = ["| case | planner | runs | E (min) | D ± 95 % CI | infeasible intervals (as planned) "
             "| min SNR margin dB | plan ms per interval, median / p95 |", "|---|---|---|---|---|---|---|---|"]
    for row in sca_rows("sca-table.csv"):
        planned = f" ({row['planned_infeasible_intervals']})" if row["planned_infeasible_intervals"] else ""
        lines.append(f"| {row['case']} | {row['planner']} | {row['runs']} "
                     f"| {float(row['E']):.3f} ({float(row['E_min']):.3f}) "
                     f"| {float(row['D']):.3f} ± {float(row['D_ci95']):.3f} "
                     f"| {row['infeasible_intervals']} of {row['intervals']}{planned} "
                     f"| {margin(row['min_snr_margin_db'])} "
                     f"| {float(row['plan_ms_median']):.1f} / {float(row['plan_ms_p95']):.1f} |")
    return "\n".join(lines)


def sca_flown(r):
    """Each SCA start as solved (a) and flown under (13) (b), from sca-table.csv."""
    by = {(row["case"], row["planner"]): row for row in sca_rows("sca-table.csv")}
    lines = ["| case | start | infeasible intervals a → b | E a → b | min SNR margin dB a → b "
             "| min (12) margin m a → b | (9) flown ÷ planned, b | steps off (13) in a (> 10⁻³) |",
             "|---|---|---|---|---|---|---|---|"]
    for case in sorted({c for c, _ in by}, key=int):
        for start in ("rrt", "line", "best"):
            a, b = by.get((case, f"sca-{start} (a)")), by.get((case, f"sca-{start} (b)"))
            if a is None or b is None:
                continue
            lines.append(f"| {case} | {start} | {a['infeasible_intervals']} → {b['infeasible_intervals']} of "
                         f"{b['intervals']} | {float(a['E']):.3f} → {float(b['E']):.3f} "
                         f"| {margin(a['min_snr_margin_db'])} → {margin(b['min_snr_margin_db'])} "
                         f"| {signed(float(a['min_mean_distance_margin_m']), 1)} → "
                         f"{signed(float(b['min_mean_distance_margin_m']), 1)} "
                         f"| {float(b['flown_over_planned_objective']):.3f} "
                         f"| {a['dynamics_violations']} ({a['dynamics_violations_over_1e-3']}) |")
    return "\n".join(lines)


def sca_structure(r):
    """Turns, radial alignment and |Δd| per slot of rrt, sca-best (b) and complete-certified."""
    groups = {}
    for row in sca_rows("sca-structure.csv"):
        groups.setdefault((row["case"], row["planner"]), []).append(row)
    mean = lambda rows, k: sum(float(x[k]) for x in rows) / len(rows)  # noqa: E731
    order = ("rrt", "sca-best (b)", "complete-certified")
    lines = ["| case | turns at ±U·τ: rrt / sca-best (b) / complete-certified "
             "| radial alignment: same order | mean \\|Δd\\| m per slot: same order |", "|---|---|---|---|"]
    for case in sorted({c for c, _ in groups}, key=int):
        rows = [groups[(case, p)] for p in order]
        cell = lambda k, d: " / ".join(f"{mean(x, k):.{d}f}" for x in rows)  # noqa: E731
        lines.append(f"| {case} | {cell('turn_full_share', 2)} | {cell('radial_alignment', 3)} "
                     f"| {cell('mean_abs_delta_d_m', 2)} |")
    return "\n".join(lines)


# name -> (generator, long)
FIGURES = {
    "python-example": (python_example, False),
    "readme-rrt": (readme_rrt, False),
    "rrt-windows": (rrt_windows, False),
    "table2": (table2, True),
    "proven-gaps": (proven_gaps, True),
    "jsbsim-settings": (jsbsim_settings, False),
    "jsbsim-seeds": (jsbsim_seeds, True),
    "jsbsim-all-seeds": (jsbsim_all_seeds, False),
    "jsbsim-rho-cost": (jsbsim_rho_cost, False),
    "sca-table": (sca_table, False),
    "sca-flown": (sca_flown, False),
    "sca-structure": (sca_structure, False),
}

MARK = re.compile(r"<!-- figure ([a-z0-9-]+) -->(.*?)<!-- /figure \1 -->", re.S)


def documents():
    return [os.path.join(ROOT, "README.md")] + sorted(glob.glob(os.path.join(ROOT, "docs", "*.md")))


def regenerated_scenarios(umbra, work):
    """Problems with scenario files whose first line is `# Generated by: umbra generate …`."""
    problems = []
    for path in sorted(glob.glob(os.path.join(ROOT, "scenarios", "**", "*.toml"), recursive=True)):
        with open(path) as f:
            first, body = f.readline(), f.read()
        if not first.startswith("# Generated by: umbra generate "):
            continue
        rel = os.path.relpath(path, ROOT)
        argv = shlex.split(first[len("# Generated by: umbra "):])
        if "--out" in argv:
            i = argv.index("--out")
            del argv[i:i + 2]
        out = os.path.join(work, "regenerated-" + rel.replace("/", "-"))
        p = subprocess.run([umbra] + argv + ["--out", out], cwd=ROOT, capture_output=True, text=True)
        if p.returncode != 0:
            problems.append(f"{rel}: its first line does not run ({p.stderr.strip()})")
            continue
        with open(out) as f:
            f.readline()
            if f.read() != body:
                problems.append(f"{rel}: its first line makes a different scenario (diff {rel} {out})")
    return problems


def binary_matches(work, umbra):
    """Whether WORK's runs were made by this binary: its SHA-256 is kept in WORK/umbra.sha256,
    written by the first call that uses WORK."""
    digest = hashlib.sha256()
    with open(umbra, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    stamp = os.path.join(work, "umbra.sha256")
    os.makedirs(work, exist_ok=True)
    if os.path.exists(stamp):
        with open(stamp) as f:
            return f.read().strip() == digest.hexdigest()
    if any(e != "umbra.sha256" for e in os.listdir(work)):
        return False  # runs of an unknown binary
    with open(stamp, "w") as f:
        f.write(digest.hexdigest() + "\n")
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--umbra", default=os.path.join(ROOT, "target/release/umbra"))
    ap.add_argument("--write", action="store_true", help="rewrite the blocks instead of checking them")
    ap.add_argument("--short", action="store_true", help="leave out the long generators")
    ap.add_argument("--work", help="keep the runs here (default: a temporary directory)")
    ap.add_argument("--only", help="only this figure")
    a = ap.parse_args()
    umbra = os.path.abspath(a.umbra)
    work = a.work or tempfile.mkdtemp(prefix="umbra-docs-figures-")
    if not binary_matches(work, umbra):
        print(f"{work} holds runs of another umbra binary than {umbra}: give a fresh --work "
              "(the generators reuse the runs they find there)", file=sys.stderr)
        return 2
    runner = Runner(umbra, work)
    problems, seen, cache = [], set(), {}
    for doc in documents():
        with open(doc) as f:
            text = f.read()

        def replace(match):
            name, old = match.group(1), match.group(2)
            seen.add(name)
            if name not in FIGURES:
                problems.append(f"{os.path.relpath(doc, ROOT)}: unknown figure `{name}`")
                return match.group(0)
            make, long = FIGURES[name]
            if (a.only and name != a.only) or (a.short and long):
                return match.group(0)
            if name not in cache:
                cache[name] = make(runner)
            # A block that starts on its own line keeps its line breaks.
            new = f"\n{cache[name]}\n" if old.startswith("\n") else cache[name]
            if new != old:
                problems.append(f"{os.path.relpath(doc, ROOT)}: figure `{name}` is stale; now:\n{cache[name]}")
            return f"<!-- figure {name} -->{new}<!-- /figure {name} -->"

        new_text = MARK.sub(replace, text)
        if a.write and new_text != text:
            with open(doc, "w") as f:
                f.write(new_text)
    for name in FIGURES:
        if name not in seen:
            problems.append(f"figure `{name}` appears in no document")
    if not a.only:
        problems += regenerated_scenarios(umbra, work)
    if a.write:
        print(f"docs figures: {len(cache)} generated")
        problems = [p for p in problems if "is stale" not in p]
    if problems:
        print("\n".join(problems))
        return 1
    if not a.write:
        print(f"docs figures: {len(cache)} checked, generated scenarios rerun")
    return 0


if __name__ == "__main__":
    sys.exit(main())
