"""Fixtures of the umbra package's tests: the repository, the `umbra` binary (from the
environment variable UMBRA_BIN, set by crates/umbra-cli/tests/suite/python.rs), and small scenarios."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any, Dict, List

import pytest

import umbra

REPO = Path(__file__).resolve().parents[3]


def case(n: int) -> Path:
    return REPO / "scenarios" / "paper" / f"case{n}.toml"


@pytest.fixture(scope="session")
def umbra_bin() -> str:
    path = os.environ.get("UMBRA_BIN")
    if not path:
        pytest.skip("UMBRA_BIN is not set (the cargo test sets it to the umbra binary)")
    return path


def cli(umbra_bin: str, *args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    """Runs the umbra binary, bounded in time."""
    p = subprocess.run([umbra_bin, *args], capture_output=True, text=True, timeout=300)
    if check and p.returncode != 0:
        raise AssertionError(f"umbra {' '.join(args)} exited {p.returncode}: {p.stderr}")
    return p


def cli_metrics(umbra_bin: str, scenario: Path, out: Path, *flags: str) -> Dict[str, Any]:
    """`umbra run` into `out`; its metrics.json."""
    cli(umbra_bin, "run", str(scenario), *flags, "--out", str(out))
    return json.loads((out / "metrics.json").read_text())


@pytest.fixture
def small(tmp_path: Path) -> Path:
    """Case 5 cut to 3 intervals of 8 slots and 400 samples: a quick experiment."""
    s = umbra.Scenario.load(case(5)).with_overrides(
        {"mission.intervals": 3, "mission.slots": 8, "planner.samples": 400}
    )
    path = tmp_path / "small.toml"
    path.write_text(s.to_toml())
    return path


def read_csv(path: Path) -> List[Dict[str, str]]:
    import csv

    with open(path, newline="") as f:
        return list(csv.DictReader(f))
