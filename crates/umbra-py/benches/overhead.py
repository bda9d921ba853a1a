"""Benchmark: what `umbra.run` costs over the same run inside the `umbra` binary.

    python crates/umbra-py/benches/overhead.py --umbra target/release/umbra [--repeats 21]

Times, alternating so that a busy machine slows both alike (median of `--repeats`):

- cli: `umbra run SCENARIO --planner P --seed 1 --out DIR`, a whole process;
- start: `umbra --version`, the binary's process start and exit;
- py: `umbra.run(scenario, P, seed=1)` and `run.save(DIR)` in this interpreter (the files
  `umbra run` writes), with `run.metrics` and `run.trajectory` read once;
- py process: the same in a fresh interpreter (`python -c`, importing umbra and NumPy), as
  from a shell.

The run inside the CLI is cli − start; the overhead is py / (cli − start) − 1. Both use all
cores (the binary's default and `threads=None`).
"""

from __future__ import annotations

import argparse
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
        "import umbra\n"
        f"run = umbra.run(umbra.Scenario.load({a.scenario!r}), {a.planner!r}, seed=1)\n"
        f"run.save({str(tmp / 'fresh')!r})\n"
    )
    for k in range(a.repeats + 2):
        t0 = time.perf_counter()
        subprocess.run([a.umbra, "run", a.scenario, "--planner", a.planner, "--seed", "1", "--out", str(tmp / "cli")],
                       check=True, stdout=subprocess.DEVNULL, timeout=300)
        t1 = time.perf_counter()
        subprocess.run([a.umbra, "--version"], check=True, stdout=subprocess.DEVNULL, timeout=60)
        t2 = time.perf_counter()
        run = umbra.run(scenario, a.planner, seed=1)
        run.metrics, run.trajectory  # noqa: B018 (the conversions a user pays for)
        run.save(tmp / "py")
        t3 = time.perf_counter()
        subprocess.run([sys.executable, "-c", script], check=True, timeout=300)
        t4 = time.perf_counter()
        if k >= 2:  # warm-up
            cli.append(t1 - t0)
            start.append(t2 - t1)
            py.append(t3 - t2)
            fresh.append(t4 - t3)
    same = all((tmp / "py" / f).read_bytes() == (tmp / "cli" / f).read_bytes()
               for f in ["trajectory.csv", "metrics.json", "intervals.csv", "scenario.toml"])
    m = {k: statistics.median(v) * 1e3 for k, v in [("cli", cli), ("start", start), ("py", py), ("fresh", fresh)]}
    inside = m["cli"] - m["start"]
    print(f"{a.scenario}, planner {a.planner}, seed 1; median of {a.repeats} (ms)")
    print(f"  umbra run (process)        {m['cli']:8.2f}")
    print(f"  umbra --version (process)  {m['start']:8.2f}")
    print(f"  run inside the CLI         {inside:8.2f}")
    print(f"  umbra.run + save (Python)  {m['py']:8.2f}")
    print(f"  overhead                   {100 * (m['py'] / inside - 1):+8.1f} %")
    print(f"  python -c (process)        {m['fresh']:8.2f}  ({100 * (m['fresh'] / m['cli'] - 1):+.1f} % on umbra run)")
    print(f"  files identical            {same}")


if __name__ == "__main__":
    main()
