"""Python planners for the tests, and (13) flown independently in NumPy."""

from __future__ import annotations

import math
import tomllib
from typing import Any, Dict, List

import numpy as np

import umbra


def limits(scenario: umbra.Scenario) -> Dict[str, Any]:
    """The scenario's band, slot length and per-UAV V, U, W, read from its TOML."""
    doc = tomllib.loads(scenario.to_toml())
    return {
        "z": (doc["airspace"]["z_min_m"], doc["airspace"]["z_max_m"]),
        "tau": doc["mission"]["slot_s"],
        "uavs": [(u["speed_mps"], u["turn_rate_rps"], u["climb_rate_mps"]) for u in doc["uav"]],
        "start": [u["position_m"] + [u["heading_rad"]] for u in doc["uav"]],
    }


class RandomChoices:
    """Uniform turn choices; uniform climb choices that keep the UAV in the band. Records
    every problem it saw and every control it returned."""

    name = "py-random"

    def __init__(self) -> None:
        self.controls: List[np.ndarray] = []
        self.problems: List[Dict[str, Any]] = []
        self.resets = 0

    def reset(self) -> None:
        self.resets += 1
        self.controls, self.problems = [], []

    def plan(self, problem: umbra.Problem) -> np.ndarray:
        lim = limits(problem.scenario)
        rng = np.random.default_rng(problem.seed)
        start = problem.start
        n, slots = start.shape[0], problem.slots
        c = np.zeros((slots, n, 2), dtype=np.int64)
        for i in range(n):
            z = start[i, 2]
            climb_m = lim["uavs"][i][2] * lim["tau"]
            for k in range(slots):
                u, w = rng.integers(-1, 2, size=2)
                if not lim["z"][0] <= z + w * climb_m <= lim["z"][1]:
                    w = 0
                z += w * climb_m
                c[k, i] = (u, w)
        self.problems.append(
            {"interval": problem.interval, "first_step": problem.first_step, "start": start,
             "thresholds_db": problem.thresholds_db, "seed": problem.seed}
        )
        self.controls.append(c)
        return c


class Fixed:
    """Returns the same controls every interval (for illegal-control tests)."""

    def __init__(self, controls: Any) -> None:
        self.value = controls

    def plan(self, problem: umbra.Problem) -> Any:
        return self.value


class Raises:
    def plan(self, problem: umbra.Problem) -> Any:
        raise RuntimeError(f"planner failed in interval {problem.interval}")


def fly13(scenario: umbra.Scenario, controls: List[np.ndarray]) -> np.ndarray:
    """The trajectory (K·L + 1, N, 4) that `controls` (one (L, N, 2) array per interval) give
    under (13): move V·τ along the heading before the turn, climb w·W·τ, turn u·U·τ, headings
    wrapped into (−π, π]."""
    lim = limits(scenario)
    tau = lim["tau"]
    state = np.array(lim["start"], dtype=np.float64)
    out = [state.copy()]
    for c in controls:
        for k in range(c.shape[0]):
            for i, (v, u_rate, w_rate) in enumerate(lim["uavs"]):
                x, y, z, th = state[i]
                u, w = c[k, i]
                th2 = th + u * u_rate * tau
                if not -math.pi < th2 <= math.pi:
                    th2 -= 2 * math.pi * math.floor((th2 + math.pi) / (2 * math.pi))
                    if th2 <= -math.pi:
                        th2 += 2 * math.pi
                state[i] = (x + v * tau * math.cos(th), y + v * tau * math.sin(th), z + w * w_rate * tau, th2)
            out.append(state.copy())
    return np.array(out)
