"""Scenarios: round trips through TOML and pickle, overrides, and bad input raising
umbra.ScenarioError with the key and line."""

from __future__ import annotations

import pickle
import sys
from pathlib import Path

import numpy as np
import pytest

import umbra
from conftest import case

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    tomllib = None


def test_round_trips() -> None:
    s = umbra.Scenario.load(case(5))
    assert (s.name, s.uavs, s.nodes) == ("case5", ["uav1", "uav2", "uav3"], ["node1", "node2", "node3"])
    assert (s.intervals, s.slots, s.slot_s, s.seed, s.planner, s.execution) == (10, 15, 1.0, 1, "rrt", "ideal")
    text = s.to_toml()
    assert umbra.Scenario.from_toml(text) == s
    assert umbra.Scenario.from_toml(text).to_toml() == text
    assert pickle.loads(pickle.dumps(s)) == s
    assert s != umbra.Scenario.load(case(4))


@pytest.mark.skipif(tomllib is None, reason="tomllib needs Python 3.11")
def test_overrides_apply_and_validate() -> None:
    s = umbra.Scenario.load(case(5))
    t = s.with_overrides(
        {"planner.samples": 1000, "uav[1].speed_mps": 20, "planner.kind": "random", "uav[0].position_m": [-499.0, -300, 400]}
    )
    doc = tomllib.loads(t.to_toml())
    assert doc["planner"]["samples"] == 1000
    assert doc["uav"][1]["speed_mps"] == 20.0 and isinstance(doc["uav"][1]["speed_mps"], float)
    assert doc["uav"][0]["position_m"] == [-499.0, -300.0, 400.0]
    assert t.planner == "random"
    # Everything else is unchanged.
    doc["planner"]["samples"], doc["uav"][1]["speed_mps"] = 5000, 25.0
    doc["planner"]["kind"], doc["uav"][0]["position_m"] = "rrt", [-500.0, -300.0, 400.0]
    assert doc == tomllib.loads(s.to_toml())
    # Any mapping; NumPy scalars are numbers.
    from types import MappingProxyType

    assert s.with_overrides(MappingProxyType({"planner.samples": 1000})) == s.with_overrides({"planner.samples": 1000})
    n = s.with_overrides({"planner.samples": np.int64(700), "safety.d_safe_m": np.float32(25.5)})
    assert tomllib.loads(n.to_toml())["planner"]["samples"] == 700
    assert tomllib.loads(n.to_toml())["safety"]["d_safe_m"] == 25.5
    # A string that looks like a number stays a string, and is refused for a number key.
    with pytest.raises(umbra.ScenarioError) as e:
        s.with_overrides({"planner.samples": "1000"})
    assert e.value.key == "planner.samples"


def test_bad_files_name_key_and_line(tmp_path: Path) -> None:
    text = case(5).read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("seed = 1\n", "seed = 1\nsed = 2\n", 1))
    with pytest.raises(umbra.ScenarioError) as e:
        umbra.Scenario.load(bad)
    assert isinstance(e.value, ValueError)
    assert e.value.line == 11 and e.value.key == "mission.sed" and e.value.path == str(bad)
    assert "unknown field `sed`" in str(e.value) and str(bad) in str(e.value)

    bad.write_text(text.replace("speed_mps = 25.0", "speed_mps = -25.0", 1))
    with pytest.raises(umbra.ScenarioError) as e:
        umbra.Scenario.load(bad)
    assert (e.value.key, e.value.line) == ("uav[1].speed_mps", 52)
    assert "positive" in str(e.value)

    with pytest.raises(umbra.ScenarioError) as e:
        umbra.Scenario.from_toml(text.replace("[airspace]", "[airspace", 1))
    assert e.value.line == 12
    with pytest.raises(FileNotFoundError):
        umbra.Scenario.load(tmp_path / "missing.toml")


def test_bad_overrides_and_options() -> None:
    s = umbra.Scenario.load(case(5))
    with pytest.raises(umbra.ScenarioError) as e:
        s.with_overrides({"uav[7].speed_mps": 20})
    assert e.value.key == "uav[7].speed_mps" and "out of range" in str(e.value)
    with pytest.raises(umbra.ScenarioError) as e:
        s.with_overrides({"planner.colour": 1})
    assert "colour" in str(e.value)
    with pytest.raises(umbra.ScenarioError) as e:
        s.with_overrides({"planner.samples": object()})
    assert e.value.key == "planner.samples"
    with pytest.raises(umbra.ScenarioError) as e:
        umbra.run(s, wind_mps=3)
    assert e.value.key == "execution.wind_mps" and 'execution="flight"' in str(e.value)
    # Any kind but flight refuses a disturbance asked for, whatever its value.
    with pytest.raises(umbra.ScenarioError) as e:
        umbra.run(s, execution="mavlink", noise_m=0)
    assert e.value.key == "execution.noise_m" and "`mavlink`" in str(e.value)
    with pytest.raises(umbra.ScenarioError) as e:
        umbra.run(s, execution="flight", wind_mps=-1)
    assert e.value.key == "execution.wind_mps"
    with pytest.raises(umbra.ScenarioError) as e:
        umbra.run(s, execution="sideways")
    assert e.value.key == "execution.kind"
    with pytest.raises(TypeError, match="unexpected keyword argument `colour`"):
        umbra.run(s, colour=1)
    with pytest.raises(ValueError, match="unknown planner `rrrt`; expected one of: rrt, rrt-paper"):
        umbra.run(s, "rrrt")


def test_bad_trajectories() -> None:
    s = umbra.Scenario.load(case(1)).with_overrides({"mission.intervals": 1})
    good = umbra.run(s, "random").trajectory
    with pytest.raises(ValueError, match=r"shape \(K·L \+ 1, N, 4\) = \(16, 1, 4\).*got \(15, 1, 4\)"):
        umbra.evaluate(s, good[:-1])
    with pytest.raises(ValueError, match="cannot be read as an array of numbers"):
        umbra.evaluate(s, [["a"]])
    nan = good.copy()
    nan[3, 0, 1] = np.nan
    with pytest.raises(ValueError, match="`uav1` has a non-finite state at step 3"):
        umbra.evaluate(s, nan)
    # float32 and lists are converted.
    assert umbra.evaluate(s, good.astype(np.float32))["steps"] == 15
    assert umbra.evaluate(s, good.tolist()) == umbra.evaluate(s, good)


def test_warnings_and_bad_trajectory_files(tmp_path: Path) -> None:
    degrees = tmp_path / "degrees.toml"
    degrees.write_text(case(1).read_text().replace("heading_rad = 0.0", "heading_rad = 90.0", 1))
    with pytest.warns(UserWarning, match=r"uav\[0\]\.heading_rad"):
        umbra.Scenario.load(degrees)
    s = umbra.Scenario.load(case(1)).with_overrides({"mission.intervals": 1})
    csv = tmp_path / "trajectory.csv"
    csv.write_text("step,t_s,uav,x_m,y_m,z_m,heading_rad\n0,0,uav1,0,-300,400,0\n1,1,uav1,30,-300,four,0\n")
    with pytest.raises(ValueError, match=r"trajectory.csv: line 3: column `z_m`: `four` is not a finite number"):
        umbra.read_trajectory(s, csv)


@pytest.mark.skipif(tomllib is None, reason="tomllib needs Python 3.11")
def test_params_are_the_declared_keys_with_their_defaults() -> None:
    params = {p["key"]: p for p in umbra.params()}
    assert params["planner.budget_nodes"]["default"] == 2_000_000
    assert params["planner.deviation_m"]["symbol"] == "ρ" and params["planner.deviation_m"]["unit"] == "m"
    assert params["execution.kind"]["choices"] == ["ideal", "flight", "mavlink"]
    assert params["planner.samples"]["required"] and params["planner.samples"]["default"] is None
    assert params["uav.speed_mps"]["symbol"] == "V_i" and params["uav.speed_mps"]["label"] == "speed V (m/s)"
    assert params["mission.slots"]["min"] == 1 and params["mission.slots"]["applies_to"] == "model"
    # A key set to its declared default gives the same scenario as the key left out.
    s = umbra.Scenario.load(case(1))
    for key, p in params.items():
        if p["default"] is not None and key.startswith("planner."):
            assert s.with_overrides({key: p["default"]}) == s, key
    # A value beyond the declared maximum is refused, naming the key.
    with pytest.raises(umbra.ScenarioError) as e:
        s.with_overrides({"planner.polish": int(params["planner.polish"]["max"]) + 1})
    assert e.value.key == "planner.polish"
