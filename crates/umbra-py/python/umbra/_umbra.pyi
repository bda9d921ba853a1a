"""Type stubs of umbra's native module (the Rust extension)."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "Problem",
    "Run",
    "Scenario",
    "ScenarioError",
    "__version__",
    "check_compare",
    "columns",
    "compare_rows",
    "evaluate",
    "fly_row",
    "params",
    "read_trajectory",
    "reproduce",
    "run",
]

__version__: str

_Path = Union[str, "os.PathLike[str]"]
_Cell = Union[str, int, float, bool, None]
_Row = Tuple[List[_Cell], List[_Cell], List[float]]

class ScenarioError(ValueError):
    """A scenario (or an override of one of its keys) that is not valid."""

    key: str
    """The dotted key it concerns (``uav[1].speed_mps``); empty for the whole document."""
    line: Optional[int]
    """The 1-based line in the file or text, where known."""
    path: Optional[str]
    """The file it was read from, if any."""

@final
class Scenario:
    """A validated scenario: the team, the nodes, the channel (3), the constraints (10)-(12),
    the mission's K intervals of L slots, the planner's settings and ``[execution]``."""

    @classmethod
    def load(cls, path: _Path) -> "Scenario": ...
    @classmethod
    def from_toml(cls, text: str) -> "Scenario": ...
    def to_toml(self) -> str: ...
    def with_overrides(self, overrides: Mapping[str, Any]) -> "Scenario": ...
    @property
    def name(self) -> str: ...
    @property
    def uavs(self) -> List[str]: ...
    @property
    def nodes(self) -> List[str]: ...
    @property
    def intervals(self) -> int: ...
    @property
    def slots(self) -> int: ...
    @property
    def slot_s(self) -> float: ...
    @property
    def seed(self) -> int: ...
    @property
    def planner(self) -> str: ...
    @property
    def execution(self) -> str: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> Tuple[Any, Tuple[str]]: ...

@final
class Problem:
    """One interval for a Python planner: the scenario, the team's start states, the
    thresholds of (10) to plan for and a seed for the planner's own randomness."""

    @property
    def scenario(self) -> Scenario: ...
    @property
    def interval(self) -> int: ...
    @property
    def first_step(self) -> int: ...
    @property
    def slots(self) -> int: ...
    @property
    def start(self) -> npt.NDArray[np.float64]: ...
    @property
    def thresholds_db(self) -> List[float]: ...
    @property
    def seed(self) -> int: ...
    def fly(self, controls: npt.ArrayLike) -> npt.NDArray[np.float64]: ...

@final
class Run:
    """One flown mission, its evaluation, and the files ``umbra run`` writes for it."""

    @property
    def trajectory(self) -> npt.NDArray[np.float64]: ...
    @property
    def track(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def track_step_s(self) -> Optional[float]: ...
    @property
    def metrics(self) -> Dict[str, Any]: ...
    @property
    def intervals(self) -> List[Dict[str, _Cell]]: ...
    @property
    def plan_ms(self) -> List[float]: ...
    @property
    def planner(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def scenario(self) -> Scenario: ...
    def save(self, dir: _Path) -> List[str]: ...

def run(
    scenario: Scenario,
    planner: Optional[Any] = None,
    *,
    seed: Optional[int] = None,
    execution: Optional[str] = None,
    threads: Optional[int] = None,
    **options: Any,
) -> Run: ...
def evaluate(scenario: Scenario, trajectory: npt.ArrayLike) -> Dict[str, Any]: ...
def read_trajectory(scenario: Scenario, path: _Path) -> npt.NDArray[np.float64]: ...
def params() -> List[Dict[str, Any]]: ...
def columns() -> Tuple[List[str], List[str]]: ...
def check_compare(scenario: Scenario, planners: Sequence[Any], runs: int, seed: Optional[int] = None) -> List[str]: ...
def compare_rows(
    scenario: Scenario, planners: Sequence[Any], runs: int, seed: Optional[int] = None, threads: Optional[int] = None
) -> List[_Row]: ...
def fly_row(
    scenario: Scenario, planner: Any, run: int, seed: Optional[int] = None, threads: Optional[int] = None
) -> _Row: ...
def reproduce(
    what: str,
    *,
    runs: Optional[int] = None,
    complete_runs: Optional[int] = None,
    timing_runs: Optional[int] = None,
    budget_nodes: Optional[int] = None,
    certified_budget_nodes: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
) -> List[Dict[str, _Cell]]: ...
