"""The package ships its type stubs and py.typed, and the stubs match the native module."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import umbra


def test_stubs_ship_and_match_the_module() -> None:
    pkg = Path(umbra.__file__).parent
    assert (pkg / "py.typed").is_file() and (pkg / "_umbra.pyi").is_file()
    pytest.importorskip("mypy")
    p = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "umbra._umbra", "--concise"],
        capture_output=True, text=True, timeout=300,
    )
    assert p.returncode == 0, p.stdout + p.stderr


def test_docstrings_name_equations() -> None:
    assert "(13)" in umbra.Planner.__doc__
    assert "(7)" in umbra.Run.metrics.__doc__ and "(10)" in umbra.Run.metrics.__doc__
    assert "(9)" in umbra.compare.__doc__
    assert "(13)" in umbra.Problem.fly.__doc__
