#!/usr/bin/env python3
"""Strict reader of Umbra's output files: every .json parses with NaN and Infinity refused,
every .csv cell is a finite number, a documented word, or empty where the README allows it.

    python3 tools/check_outputs.py OUT_DIR [OUT_DIR ...]

Exit status 0 when every file passes; 1 with one line per problem otherwise. Python standard
library only.
"""
import csv
import json
import math
import pathlib
import sys

# Columns that hold words, not numbers.
WORDS = {"uav", "node", "status", "cause", "planner", "source", "param", "value", "feasible", "certified"}
# Columns that may be empty (documented in the README and docs/experiments.md).
EMPTY_OK = {"cause", "min_separation_m", "bound", "gap", "nodes", "max_gap", "bounds_violations", "eta_s",
            "certified_until_step"}


def refuse(name):
    raise ValueError(f"non-finite JSON constant {name}")


def check_json(path, problems):
    try:
        json.loads(path.read_text(), parse_constant=refuse)
    except ValueError as e:
        problems.append(f"{path}: {e}")


def check_csv(path, problems):
    with path.open(newline="") as f:
        rows = csv.reader(f)
        header = next(rows, None)
        if header is None:
            problems.append(f"{path}: empty")
            return
        for line, row in enumerate(rows, start=2):
            if len(row) != len(header):
                problems.append(f"{path}: line {line}: {len(row)} cells under {len(header)} columns")
                continue
            for col, cell in zip(header, row):
                if cell == "":
                    if col not in EMPTY_OK:
                        problems.append(f"{path}: line {line}: `{col}` is empty")
                    continue
                if col in WORDS:
                    continue
                try:
                    x = float(cell)
                except ValueError:
                    problems.append(f"{path}: line {line}: `{col}` = {cell!r} is not a number")
                    continue
                if not math.isfinite(x):
                    problems.append(f"{path}: line {line}: `{col}` = {cell!r} is not finite")


def main(dirs):
    problems = []
    files = 0
    for d in dirs:
        for path in sorted(pathlib.Path(d).rglob("*")):
            if path.suffix == ".json":
                check_json(path, problems)
                files += 1
            elif path.suffix == ".csv":
                check_csv(path, problems)
                files += 1
    for p in problems:
        print(p)
    print(f"{files} files checked, {len(problems)} problems", file=sys.stderr)
    return 1 if problems or files == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
