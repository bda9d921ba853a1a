#!/usr/bin/env python3
"""The golden set: the outputs that a refactoring must leave byte-identical.

    python3 tools/golden.py [--umbra target/release/umbra] [--work DIR] [--jobs 2]
                            [--record] [--only NAME_PREFIX]

Flies a fixed list of runs (every planner on the paper's Cases 1-6, every scenario of
scenarios/extensions/ and scenarios/ingress/, one `flight` run, one `umbra team` run and
`umbra reproduce table2 --runs 2`), hashes their trajectory.csv, intervals.csv and metrics.json
(and table2.csv), and compares the hashes with tools/golden.json. Timings are never hashed:
they live in timing.json, team.csv and reproduce.md, which are left out, and in the `team`
section of a team run's metrics.json, which is removed before hashing.

`complete` and `complete-certified` fly two intervals with a budget of 20 000 search nodes per
interval, and `reproduce table2` uses 20 000 nodes for both, so that the whole set runs in a few
minutes on two cores; the outputs are deterministic at any budget given in nodes.

Exit status 0 when every hash matches, 1 (with the differing files named) when one does not,
and 2 when a command fails. `--record` writes tools/golden.json from this build instead.
Python standard library only.
"""
import argparse
import concurrent.futures
import glob
import hashlib
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GOLDEN = os.path.join(ROOT, "tools", "golden.json")
RUN_FILES = ["trajectory.csv", "intervals.csv", "metrics.json"]
PLANNERS = ["rrt", "rrt-paper", "random", "random-walk"]
SEARCH = ["complete", "complete-certified"]
SEARCH_ARGS = ["--set", "mission.intervals=2", "--budget-nodes", "20000"]


def runs():
    """(name, argv after `umbra`, files to hash) for every member of the set."""
    out = []
    for c in range(1, 7):
        s = f"scenarios/paper/case{c}.toml"
        for p in PLANNERS:
            out.append((f"case{c}-{p}", ["run", s, "--planner", p, "--seed", "1"], RUN_FILES))
        for p in SEARCH:
            argv = ["run", s, "--planner", p, "--seed", "1"] + SEARCH_ARGS
            out.append((f"case{c}-{p}", argv, RUN_FILES))
    for s in sorted(glob.glob(os.path.join(ROOT, "scenarios/extensions/*.toml"))):
        stem = os.path.basename(s)[:-5]
        for p in ["rrt", "rrt-paper", "random"]:
            rel = os.path.relpath(s, ROOT)
            out.append((f"ext-{stem}-{p}", ["run", rel, "--planner", p, "--seed", "1"], RUN_FILES))
    for s in sorted(glob.glob(os.path.join(ROOT, "scenarios/ingress/*.toml"))):
        stem = os.path.basename(s)[:-5]
        rel = os.path.relpath(s, ROOT)
        out.append((f"ingress-{stem}-rrt", ["run", rel, "--planner", "rrt", "--seed", "1"], RUN_FILES))
    flight = ["run", "scenarios/paper/case5.toml", "--seed", "1", "--execution", "flight",
              "--wind-mps", "3", "--gust-mps", "1", "--noise-m", "0.5"]
    out.append(("flight-case5", flight, RUN_FILES))
    team = ["team", "scenarios/paper/case5.toml", "--time-scale", "50", "--ground-station", "none"]
    out.append(("team-case5", team, RUN_FILES))
    t2 = ["reproduce", "table2", "--runs", "2", "--budget-nodes", "20000",
          "--certified-budget-nodes", "20000"]
    out.append(("reproduce-table2", t2, ["table2.csv"]))
    return out


def fly(umbra, work, name, argv, files):
    d = os.path.join(work, name)
    cmd = [umbra] + argv + ["--out", d]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if p.returncode != 0:
        return name, None, f"{' '.join(cmd)} exited {p.returncode}:\n{p.stderr[-2000:]}"
    hashes = {}
    for f in files:
        with open(os.path.join(d, f), "rb") as fh:
            data = fh.read()
        if argv[0] == "team" and f == "metrics.json":
            # The `team` section holds wall-clock figures (plan_ms, wall_s) and message counts
            # that depend on scheduling; everything else must match byte for byte.
            m = json.loads(data)
            m.pop("team", None)
            data = json.dumps(m, sort_keys=True).encode()
        hashes[f] = hashlib.sha256(data).hexdigest()
    return name, hashes, None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--umbra", default=os.path.join(ROOT, "target/release/umbra"))
    ap.add_argument("--work", help="keep the outputs here (default: a temporary directory)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--record", action="store_true", help="write tools/golden.json")
    ap.add_argument("--only", default="", help="fly only the members whose name starts so")
    a = ap.parse_args()
    umbra = os.path.abspath(a.umbra)
    work = a.work or tempfile.mkdtemp(prefix="umbra-golden-")
    members = [m for m in runs() if m[0].startswith(a.only)]
    got, failed = {}, []
    # The team member runs alone: its agents keep deadlines in wall-clock time.
    team = [m for m in members if m[1][0] == "team"]
    rest = [m for m in members if m[1][0] != "team"]
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        for name, hashes, err in pool.map(lambda m: fly(umbra, work, *m), rest):
            if err:
                failed.append(err)
            else:
                got[name] = hashes
    for m in team:
        name, hashes, err = fly(umbra, work, *m)
        if err:
            failed.append(err)
        else:
            got[name] = hashes
    if failed:
        sys.stderr.write("\n".join(failed) + "\n")
        return 2
    if a.record:
        old = {}
        if a.only and os.path.exists(GOLDEN):
            with open(GOLDEN) as f:
                old = json.load(f)
        old.update(got)
        with open(GOLDEN, "w") as f:
            json.dump(dict(sorted(old.items())), f, indent=1)
            f.write("\n")
        print(f"recorded {len(got)} members in {os.path.relpath(GOLDEN, ROOT)}")
        return 0
    with open(GOLDEN) as f:
        want = json.load(f)
    differ = []
    for name, hashes in sorted(got.items()):
        if name not in want:
            differ.append(f"{name}: not in the golden set (run with --record)")
            continue
        for f, h in hashes.items():
            if want[name].get(f) != h:
                differ.append(f"{name}/{f} differs (outputs in {work}/{name})")
    if differ:
        print("\n".join(differ))
        print(f"golden set: {len(differ)} files differ")
        return 1
    print(f"golden set: {sum(len(h) for h in got.values())} files of {len(got)} members identical")
    return 0


if __name__ == "__main__":
    sys.exit(main())
