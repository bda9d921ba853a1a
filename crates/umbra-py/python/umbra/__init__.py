"""Umbra from Python: trajectory planning for UAV teams that eavesdrop, covertly and
collaboratively, on ground transmitters (Huang, Savkin & Ni, IEEE TVT 70(10), 2021).

A thin layer over the Rust library ``umbra``: the same planners, receding-horizon mission
loop, evaluator and file formats as the ``umbra`` command line tool.

- :class:`Scenario`: a validated scenario (``Scenario.load(path)``, ``from_toml``,
  ``to_toml``, ``with_overrides``); bad input raises :class:`ScenarioError` with the key and
  line.
- :func:`run`: plan and fly a scenario with a built-in planner or your own
  (:class:`Planner`), as ``umbra run`` does; the :class:`Run` holds the trajectory as a NumPy
  array, the metrics, the intervals, and ``save(dir)`` writes ``umbra run``'s files.
- :func:`params`: every ``[planner]`` and ``[execution]`` key with its unit, range and default,
  from the library's declaration.
- :func:`evaluate`: every metric of any trajectory array, as ``umbra evaluate`` gives them.
- :func:`compare`: many runs of several planners, as ``umbra compare``'s compare.csv, on this
  machine or on any :class:`concurrent.futures.Executor` (process pools, Dask, Ray).
- :func:`reproduce`: the paper's experiments (Tables II-IV, Figs. 3 and 12), as
  ``umbra reproduce`` runs them, one dict per row of the CSV file it writes.

Equations are numbered as in the paper: the flight model (13), the eavesdropping SNR (3),
disguise (7) and the objective (9), and the constraints (10) eavesdropping, (11) safety and
(12) mean distance.
"""

from __future__ import annotations

from concurrent.futures import Executor, Future
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Protocol, Sequence, Union

import numpy as np

from . import _umbra
from ._umbra import (
    Problem,
    Run,
    Scenario,
    ScenarioError,
    __version__,
    evaluate,
    params,
    read_trajectory,
    reproduce,
    run,
)

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = [
    "Planner",
    "Problem",
    "Run",
    "Scenario",
    "ScenarioError",
    "__version__",
    "compare",
    "evaluate",
    "params",
    "read_trajectory",
    "reproduce",
    "run",
]


class Planner(Protocol):
    """A planner written in Python, flown by :func:`run` and :func:`compare` through the same
    mission loop, evaluator and outputs as the built-in planners.

    Each interval, ``plan(problem)`` returns the team's controls of the flight model (13): an
    array of shape (L, N, 2) where ``controls[l, i] = (u, w)`` is UAV i's turn choice u and
    climb choice w in slot l + 1, each -1, 0 or +1 (turn by -U_i, 0 or +U_i; climb by -W_i, 0
    or +W_i). A climb that leaves the altitude band, or any other value, raises ``ValueError``
    naming the UAV and slot. Optional: a ``name`` attribute (results carry it; default: the
    class name) and ``reset()``, called before each mission's first interval. For
    reproducible randomness draw from ``numpy.random.default_rng(problem.seed)``.
    """

    def plan(self, problem: Problem) -> "npt.ArrayLike": ...


PlannerSpec = Union[str, Planner]
"""A built-in planner's name (``rrt``, ``rrt-paper``, ``random``, ``complete``) or a
:class:`Planner`."""


def _fly(scenario: Scenario, planner: PlannerSpec, run: int, seed: Optional[int], threads: Optional[int]) -> Any:
    """One run of an experiment: the task :func:`compare` sends to an executor."""
    return _umbra.fly_row(scenario, planner, run, seed, threads)


def _column(values: List[Any]) -> np.ndarray:
    """One table column as an array: str, int64 (uint64 past its range), or float64 with
    NaN for empty cells."""
    if all(isinstance(v, str) for v in values):
        return np.array(values, dtype=object)
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        try:
            return np.array(values, dtype=np.int64)
        except OverflowError:
            return np.array(values, dtype=np.uint64)
    return np.array([np.nan if v is None else v for v in values], dtype=np.float64)


def compare(
    scenario: Scenario,
    planners: Sequence[PlannerSpec] = ("rrt", "rrt-paper", "random"),
    runs: int = 100,
    *,
    seed: Optional[int] = None,
    executor: Optional[Executor] = None,
    threads: Optional[int] = None,
    table: str = "compare",
    as_frame: Optional[bool] = None,
    timeout: Optional[float] = None,
) -> Any:
    """Flies ``runs`` runs of each planner on ``scenario``, as ``umbra compare`` does, and
    returns one row per planner and run: compare.csv's columns (``planner``, ``run``,
    ``seed``, ``eavesdropping_ratio`` E, ``mean_disguise`` D of (7), ``objective`` (9), the
    margins of (10)-(12), infeasible intervals, ...), with the same numbers.

    Run r of every planner uses seed ``seed + r`` (``seed`` defaults to the scenario's), so
    each run is a task keyed by (planner, run, seed) whose result does not depend on where it
    ran. ``executor`` is any :class:`concurrent.futures.Executor` (a
    ``ProcessPoolExecutor``, Dask's ``client.get_executor()``, Ray's executor adapter): each
    run is submitted as one task; Python planners must then be picklable. Without one, the
    runs fly on this machine's cores (``threads`` workers, default all), with the GIL
    released for the built-in planners. ``timeout`` bounds the wait for each task, s.

    ``table="continuous"`` gives continuous.csv's columns (the checks between slots)
    instead. The result is a dict of NumPy arrays (str columns as object arrays, empty cells
    as NaN), or a pandas DataFrame when ``as_frame`` is true, or is None and pandas is
    installed.
    """
    if table not in ("compare", "continuous"):
        raise ValueError(f"table must be 'compare' or 'continuous', got {table!r}")
    planners = list(planners)
    _umbra.check_compare(scenario, planners, runs, seed)
    if executor is None:
        rows = _umbra.compare_rows(scenario, planners, runs, seed, threads)
    else:
        futures: List[Future[Any]] = [
            executor.submit(_fly, scenario, p, r, seed, threads) for p in planners for r in range(runs)
        ]
        try:
            rows = [f.result(timeout=timeout) for f in futures]
        finally:
            for f in futures:
                f.cancel()
    header = _umbra.columns()[0 if table == "compare" else 1]
    which = 0 if table == "compare" else 1
    result: Dict[str, np.ndarray] = {
        name: _column([row[which][k] for row in rows]) for k, name in enumerate(header)
    }
    if as_frame is None:
        try:
            import pandas  # noqa: F401

            as_frame = True
        except ImportError:
            as_frame = False
    if as_frame:
        import pandas as pd

        return pd.DataFrame(result)
    return result
