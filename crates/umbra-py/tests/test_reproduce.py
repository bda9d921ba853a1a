"""umbra.reproduce: the rows of the CSV files `umbra reproduce` writes, from the same library
functions, with the same numbers."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Dict, List, Sequence

import pytest

import umbra
from conftest import cli, read_csv


def same_rows(got: List[Dict[str, Any]], path: Path, timings: Sequence[str] = ()) -> None:
    """`got` holds the rows of the CSV file at `path`, cell for cell; the columns `timings`
    (plan times, which differ from run to run) need only be positive numbers in both."""
    rows = read_csv(path)
    assert len(got) == len(rows)
    for g, r in zip(got, rows):
        assert list(g) == list(r)
        for k, v in g.items():
            text = r[k]
            if k in timings:
                assert isinstance(v, float) and v > 0 and float(text) > 0, k
                continue
            if v is None:
                assert text == "", k
            elif isinstance(v, str):
                assert v == text, k
            elif isinstance(v, int):
                assert int(text) == v, k
            elif math.isnan(v):
                assert text == "NaN", k
            else:
                assert float(text) == v, k


def test_tables_and_figures_are_the_cli_csv_files(umbra_bin: str, tmp_path: Path) -> None:
    small = ["--runs", "1", "--complete-runs", "1", "--budget-nodes", "2000", "--certified-budget-nodes", "2000"]
    for what in ["table2", "table4", "fig3", "fig12"]:
        cli(umbra_bin, "reproduce", what, *small, "--out", str(tmp_path / what))
        got = umbra.reproduce(what, runs=1, complete_runs=1, budget_nodes=2000, certified_budget_nodes=2000, threads=2)
        same_rows(got, tmp_path / what / f"{what}.csv")
    # Table III: the same points, planners, runs and optimality counts; its plan times are
    # measured afresh.
    cli(umbra_bin, "reproduce", "table3", *small, "--timing-runs", "1", "--out", str(tmp_path / "table3"))
    t3 = umbra.reproduce("table3", runs=1, complete_runs=1, timing_runs=1, budget_nodes=2000)
    same_rows(t3, tmp_path / "table3" / "table3.csv", timings=["plan_ms_median", "plan_ms_p95"])
    assert [(r["axis"], r["value"]) for r in t3[::2]] == [(a, v) for a in "LNM" for v in ([5, 10, 15, 20] if a == "L" else [1, 2, 3, 4])]
    t2 = umbra.reproduce("table2", runs=1, complete_runs=1, budget_nodes=2000, certified_budget_nodes=2000)
    assert [r["planner"] for r in t2[:6]] == ["rrt-paper", "random", "complete", "rrt", "random-walk", "complete-certified"]
    rrt = t2[3]
    assert rrt["rrt_d_ratio"] == 1.0
    assert t2[0]["rrt_d_ratio"] == rrt["d_mean"] / t2[0]["d_mean"]
    assert t2[0]["paper_e"] == 1.0 and t2[3]["paper_e"] is None


def test_seed_and_bad_arguments() -> None:
    a = umbra.reproduce("fig3", runs=3, seed=5)
    assert [r["pattern"] for r in a] == ["straight line", "orbit", "random"]
    assert a[2]["runs"] == 3 and a[0]["ci95"] is None
    assert umbra.reproduce("fig3", runs=3, seed=5) == a
    assert umbra.reproduce("fig3", runs=3, seed=6)[2]["mean_disguise"] != a[2]["mean_disguise"]
    with pytest.raises(ValueError, match="unknown experiment `table9`; expected one of: table2, table3"):
        umbra.reproduce("table9")
    with pytest.raises(ValueError, match="runs must be between 1 and"):
        umbra.reproduce("fig3", runs=0)
    with pytest.raises(ValueError, match="threads must be at least 1"):
        umbra.reproduce("fig3", threads=0)
