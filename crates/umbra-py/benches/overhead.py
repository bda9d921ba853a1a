"""Benchmark: what `umbra.run` costs over the same run inside the `umbra` binary.

    python crates/umbra-py/benches/overhead.py --umbra target/release/umbra [--repeats 21]

Times, alternating so that a busy machine slows both alike (median of `--repeats`):

- cli: `umbra run SCENARIO --planner P --seed 1 --out DIR`, a whole process;
- start: `umbra --version`, the binary's process start and exit;
- py: `umbra.run(scenario, P, seed=1)` and `run.save(DIR)` in this interpreter (the files
  `umbra run` writes), with `run.metrics` and `run.trajectory` read once;
- py process: the same in a fresh interpreter (`python -c`, importing umbra and NumPy), as
  from a shell; and, within it, the first run and save alone (import excluded).

The run inside the CLI is cli − start; the overhead is py / (cli − start) − 1. Both use all
cores (the binary's default and `threads=None`). Planning dominates both and is the same code,
so on a shared machine its noise dominates that ratio: the script also reports each side's
time outside planning (its total less the sum of its per-interval plan times, from
timing.json and `run.plan_ms`), whose difference is the cost of the Python layer itself. The subprocesses are waited for without a
timeout: `Popen.wait(timeout=…)` polls in sleeps of up to 50 ms, which would add to the CLI's
times.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import umbra


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--umbra", required=True, help="the umbra binary (target/release/umbra)")
    ap.add_argument("--scenario", default="scenarios/paper/case5.toml")
    ap.add_argument("--planner", default="rrt")
    ap.add_argument("--repeats", type=int, default=21)
    a = ap.parse_args()
    scenario = umbra.Scenario.load(a.scenario)
    tmp = Path(tempfile.mkdtemp())
    cli, start, py, fresh = [], [], [], []
    script = (
        "import time, umbra\n"
        "t = time.perf_counter()\n"
        f"run = umbra.run(umbra.Scenario.load({a.scenario!r}), {a.planner!r}, seed=1)\n"
        f"run.save({str(tmp / 'fresh')!r})\n"
        "print(time.perf_counter() - t)\n"
    )
    first, cli_rest, py_rest = [], [], []
    for k in range(a.repeats + 2):
        t0 = time.perf_counter()
        subprocess.run([a.umbra, "run", a.scenario, "--planner", a.planner, "--seed", "1", "--out", str(tmp / "cli")],
                       check=True, stdout=subprocess.DEVNULL)
        t1 = time.perf_counter()
        subprocess.run([a.umbra, "--version"], check=True, stdout=subprocess.DEVNULL)
        t2 = time.perf_counter()
        run = umbra.run(scenario, a.planner, seed=1)
        run.metrics, run.trajectory  # noqa: B018 (the conversions a user pays for)
        run.save(tmp / "py")
        t3 = time.perf_counter()
        p = subprocess.run([sys.executable, "-c", script], check=True, capture_output=True, text=True)
        t4 = time.perf_counter()
        if k >= 2:  # warm-up
            cli.append(t1 - t0)
            start.append(t2 - t1)
            py.append(t3 - t2)
            fresh.append(t4 - t3)
            first.append(float(p.stdout))
            cli_plan = sum(json.loads((tmp / "cli" / "timing.json").read_text())["per_interval_ms"]) / 1e3
            cli_rest.append(t1 - t0 - (t2 - t1) - cli_plan)
            py_rest.append(t3 - t2 - sum(run.plan_ms) / 1e3)
    same = all((tmp / "py" / f).read_bytes() == (tmp / "cli" / f).read_bytes()
               for f in ["trajectory.csv", "metrics.json", "intervals.csv", "scenario.toml"])
    m = {k: statistics.median(v) * 1e3 for k, v in [("cli", cli), ("start", start), ("py", py), ("fresh", fresh), ("first", first),
                                                    ("cli_rest", cli_rest), ("py_rest", py_rest)]}
    inside = m["cli"] - m["start"]
    print(f"{a.scenario}, planner {a.planner}, seed 1; median of {a.repeats} (ms)")
    print(f"  umbra run (process)        {m['cli']:8.2f}")
    print(f"  umbra --version (process)  {m['start']:8.2f}")
    print(f"  run inside the CLI         {inside:8.2f}")
    print(f"  umbra.run + save (Python)  {m['py']:8.2f}")
    print(f"  overhead                   {100 * (m['py'] / inside - 1):+8.1f} %")
    print(f"  python -c (process)        {m['fresh']:8.2f}  ({100 * (m['fresh'] / m['cli'] - 1):+.1f} % on umbra run)")
    print(f"    its first run + save     {m['first']:8.2f}  ({100 * (m['first'] / inside - 1):+.1f} % on the run inside the CLI)")
    print(f"  outside planning: CLI      {m['cli_rest']:8.2f}")
    print(f"  outside planning: Python   {m['py_rest']:8.2f}  "
          f"(Python layer {m['py_rest'] - m['cli_rest']:+.2f} ms = {100 * (m['py_rest'] - m['cli_rest']) / inside:+.1f} % of the run)")
    print(f"  files identical            {same}")


if __name__ == "__main__":
    main()
