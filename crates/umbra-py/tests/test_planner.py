"""Planners written in Python: flown through the same mission loop, evaluated identically to
the same controls flown independently and evaluated by the umbra binary; illegal controls and
a planner's own errors raised clearly."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

import umbra
from conftest import case, cli
from planners import Fixed, Raises, RandomChoices, fly13

FIGURES = ["eavesdropping_ratio", "mean_disguise", "objective", "min_snr_margin_db", "min_separation_m",
           "min_mean_distance_margin_m", "infeasible_intervals", "violations", "per_uav", "per_node"]


def test_python_planner_is_evaluated_as_its_controls_fly(umbra_bin: str, tmp_path: Path) -> None:
    s = umbra.Scenario.load(case(5))
    planner = RandomChoices()
    run = umbra.run(s, planner, seed=7)
    assert planner.resets == 1 and len(planner.controls) == s.intervals
    assert run.planner == "py-random" and run.metrics["planner"] == "py-random"
    assert all(i["status"] == "unchecked" for i in run.intervals)

    # (13) flown here, independently, from the same controls.
    expected = fly13(s, planner.controls)
    assert np.allclose(run.trajectory, expected, rtol=0, atol=1e-9)

    # The binary evaluates the saved trajectory.csv to the same figures.
    run.save(tmp_path / "py")
    by_cli = json.loads(cli(umbra_bin, "evaluate", str(case(5)), str(tmp_path / "py" / "trajectory.csv"), "--json").stdout)
    assert {k: by_cli[k] for k in FIGURES} == {k: run.metrics[k] for k in FIGURES}
    assert by_cli["violations"]["dynamics"] == 0

    # And the independently flown trajectory, written here as trajectory.csv, to the same E and
    # counts, and D within rounding.
    path = tmp_path / "independent.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["step", "t_s", "uav", "x_m", "y_m", "z_m", "heading_rad"])
        for k, states in enumerate(expected):
            for name, st in zip(s.uavs, states):
                w.writerow([k, float(k), name, *map(repr, map(float, st))])
    ind = json.loads(cli(umbra_bin, "evaluate", str(case(5)), str(path), "--json").stdout)
    assert ind["eavesdropping_ratio"] == run.metrics["eavesdropping_ratio"]
    assert ind["violations"] == run.metrics["violations"]
    assert ind["mean_disguise"] == pytest.approx(run.metrics["mean_disguise"], rel=1e-9)


def test_problem_describes_each_interval() -> None:
    s = umbra.Scenario.load(case(5)).with_overrides({"planner.margin_db": 0.5})
    planner = RandomChoices()
    run = umbra.run(s, planner, seed=2)
    t = run.trajectory
    for k, p in enumerate(planner.problems):
        assert p["interval"] == k and p["first_step"] == 15 * k + 1
        assert np.array_equal(p["start"], t[15 * k])
        assert p["thresholds_db"] == [3.5] * 15
    seeds = [p["seed"] for p in planner.problems]
    assert len(set(seeds)) == len(seeds)
    again = RandomChoices()
    assert np.array_equal(umbra.run(s, again, seed=2).trajectory, t) and [p["seed"] for p in again.problems] == seeds
    other = RandomChoices()
    umbra.run(s, other, seed=3)
    assert [p["seed"] for p in other.problems] != seeds


def test_problem_fly_is_thirteen() -> None:
    s = umbra.Scenario.load(case(5))
    seen = {}

    class Probe(RandomChoices):
        def plan(self, problem: umbra.Problem) -> np.ndarray:
            c = super().plan(problem)
            seen[problem.interval] = problem.fly(c)
            return c

    run = umbra.run(s, Probe(), seed=1)
    for k, states in seen.items():
        assert np.array_equal(states, run.trajectory[15 * k + 1 : 15 * k + 16])


def test_illegal_controls_are_clear_errors() -> None:
    s = umbra.Scenario.load(case(5))
    good = np.zeros((15, 3, 2))
    bad = good.copy()
    bad[4, 1, 0] = 2
    with pytest.raises(ValueError, match=r"controls\[4, 1, 0\] \(slot 5, `uav2`, turn u\) = 2: must be -1, 0 or 1"):
        umbra.run(s, Fixed(bad))
    half = good.copy()
    half[0, 0, 1] = 0.5
    with pytest.raises(ValueError, match="climb w\\) = 0.5"):
        umbra.run(s, Fixed(half))
    with pytest.raises(ValueError, match=r"shape \(L, N, 2\) = \(15, 3, 2\).*got \(15, 2, 2\)"):
        umbra.run(s, Fixed(good[:, :2]))
    up = good.copy()
    up[:, :, 1] = 1  # 400 m + 21 climbs of 10 m leaves the 600 m ceiling in interval 1, slot 6
    with pytest.raises(ValueError, match=r"interval 1: `uav1`, slot 6 \(step 21\): a climb of 10 m from z = 600 m leaves"):
        umbra.run(s, Fixed(up))
    with pytest.raises(RuntimeError, match="planner failed in interval 0"):
        umbra.run(s, Raises())
    with pytest.raises(TypeError, match="plan\\(problem\\) -> controls"):
        umbra.run(s, object())
    # Integer and boolean-free lists are accepted.
    assert umbra.run(s, Fixed(good.astype(int).tolist())).metrics["violations"]["dynamics"] == 0
