"""umbra.run, Run and umbra.evaluate against the umbra binary: the same files byte for byte,
the same metrics, the trajectory and track equal to the CSVs the binary writes."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import umbra
from conftest import REPO, case, cli, cli_metrics, read_csv

# Every file but timing.json (wall-clock times) is byte-identical for the same scenario and seed.
SAME = ["trajectory.csv", "metrics.json", "intervals.csv", "scenario.toml"]


@pytest.mark.parametrize("n,planner", [(1, "rrt"), (5, "rrt"), (5, "rrt-paper"), (5, "random")])
def test_run_writes_what_the_cli_writes(umbra_bin: str, tmp_path: Path, n: int, planner: str) -> None:
    expected = cli_metrics(umbra_bin, case(n), tmp_path / "cli", "--planner", planner, "--seed", "3")
    run = umbra.run(umbra.Scenario.load(case(n)), planner, seed=3)
    assert run.metrics == expected
    assert run.save(tmp_path / "py") == ["trajectory.csv", "metrics.json", "intervals.csv", "timing.json", "scenario.toml"]
    for name in SAME:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert sorted(p.name for p in (tmp_path / "py").iterdir()) == sorted(p.name for p in (tmp_path / "cli").iterdir())
    timing = json.loads((tmp_path / "py" / "timing.json").read_text())
    assert timing["per_interval_ms"] == run.plan_ms and len(run.plan_ms) == 10

    # The trajectory array is trajectory.csv, parsed here independently.
    rows = read_csv(tmp_path / "cli" / "trajectory.csv")
    s = umbra.Scenario.load(case(n))
    t = run.trajectory
    assert t.shape == (151, len(s.uavs), 4) and t.dtype == np.float64
    for r in rows[:: max(1, len(rows) // 50)]:
        i = s.uavs.index(r["uav"])
        assert list(t[int(r["step"]), i]) == [float(r[c]) for c in ("x_m", "y_m", "z_m", "heading_rad")]
    assert np.array_equal(umbra.read_trajectory(s, tmp_path / "cli" / "trajectory.csv"), t)

    # intervals.csv as dicts, its cells parsed here.
    def parse(text: str) -> object:
        if text in ("", "true", "false"):
            return {"": None, "true": True, "false": False}[text]
        for kind in (int, float):
            try:
                return kind(text)
            except ValueError:
                pass
        return text

    assert run.intervals == [{k: parse(v) for k, v in r.items()} for r in read_csv(tmp_path / "cli" / "intervals.csv")]


def test_flight_run_and_track(umbra_bin: str, tmp_path: Path) -> None:
    s = umbra.Scenario.load(case(1)).with_overrides({"mission.intervals": 2})
    (tmp_path / "s.toml").write_text(s.to_toml())
    flags = ["--execution", "flight", "--wind-mps", "3", "--seed", "2"]
    expected = cli_metrics(umbra_bin, tmp_path / "s.toml", tmp_path / "cli", *flags)
    run = umbra.run(s, seed=2, execution="flight", wind_mps=3)
    assert run.metrics == expected and expected["execution"] == "flight"
    run.save(tmp_path / "py")
    for name in SAME + ["track.csv"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    rows = read_csv(tmp_path / "cli" / "track.csv")
    track = run.track
    assert track is not None and track.shape == (len(rows), 1, 5) and run.track_step_s == 0.05
    cols = ("x_m", "y_m", "z_m", "heading_rad", "speed_mps")
    assert all(list(track[k, 0]) == [float(r[c]) for c in cols] for k, r in enumerate(rows))
    assert umbra.run(s).track is None


def test_evaluate_is_umbra_evaluate(umbra_bin: str, tmp_path: Path) -> None:
    s = umbra.Scenario.load(case(5))
    run = umbra.run(s, "random", seed=4)
    run.save(tmp_path / "r")
    expected = json.loads(cli(umbra_bin, "evaluate", str(case(5)), str(tmp_path / "r" / "trajectory.csv"), "--json").stdout)
    got = umbra.evaluate(s, run.trajectory)
    assert got == expected
    assert got["planner"] == "external" and got["execution"] == "external"
    # A trajectory from elsewhere: the same one shifted off the start; each UAV's start is named.
    moved = run.trajectory.copy()
    moved[:, :, 0] += 5.0
    m = umbra.evaluate(s, moved)
    assert m["start_matches_scenario"] is False and m["violations"]["start"] == 3
    assert [(v["constraint"], v["uav"], v["position_error_m"]) for v in m["violation_list"] if v["constraint"] == "start"] == [
        ("start", u, 5.0) for u in s.uavs
    ]


def test_save_replaces_only_its_own_directories(tmp_path: Path) -> None:
    run = umbra.run(umbra.Scenario.load(case(1)).with_overrides({"mission.intervals": 1}), "random")
    out = tmp_path / "out"
    run.save(out)
    (out / "stale.txt").write_text("from before")
    run.save(out)
    assert not (out / "stale.txt").exists() and (out / ".umbra-output").is_file()
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep")
    with pytest.raises(FileExistsError, match="not written by umbra"):
        run.save(foreign)
    assert [p.name for p in foreign.iterdir()] == ["notes.txt"]
    with pytest.raises(FileExistsError):
        run.save(foreign / "notes.txt")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine", "out"]


def test_readme_script_prints_the_cli_figures(umbra_bin: str, tmp_path: Path) -> None:
    readme = (REPO / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", readme, re.S)
    script = next(b for b in blocks if "umbra.Scenario.load" in b)
    assert len(script.strip().splitlines()) <= 5
    py = subprocess.run([sys.executable, "-c", script], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert py.returncode == 0, py.stderr
    out = cli(umbra_bin, "run", "scenarios/paper/case5.toml", "--out", str(tmp_path / "c5")).stdout
    e = re.search(r"E  eavesdropping ratio +(\S+)", out)
    d = re.search(r"D  mean disguise \(7\) +(\S+)", out)
    assert e and d
    assert py.stdout.split() == ["E", e.group(1), "D", d.group(1)]
