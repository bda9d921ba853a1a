"""umbra.compare: the numbers of umbra compare's compare.csv and continuous.csv, and the same
results on this machine, through a ProcessPoolExecutor and through a Dask LocalCluster."""

from __future__ import annotations

import logging
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Dict

import numpy as np
import pytest

import planners as planners_module
import umbra
from conftest import cli, read_csv
from planners import RandomChoices


def same(a: Dict[str, np.ndarray], b: Dict[str, np.ndarray]) -> None:
    assert list(a) == list(b)
    for k in a:
        assert a[k].dtype == b[k].dtype, k
        if a[k].dtype == np.float64:
            assert np.array_equal(a[k], b[k], equal_nan=True), k
        else:
            assert list(a[k]) == list(b[k]), k


def test_compare_gives_compare_csv(umbra_bin: str, small: Path, tmp_path: Path) -> None:
    cli(umbra_bin, "compare", str(small), "--planners", "rrt,random,rrt-paper", "--runs", "4", "--seed", "9", "--out", str(tmp_path / "c"))
    s = umbra.Scenario.load(small)
    for table, name in [("compare", "compare.csv"), ("continuous", "continuous.csv")]:
        got = umbra.compare(s, ["rrt", "random", "rrt-paper"], 4, seed=9, table=table, as_frame=False)
        rows = read_csv(tmp_path / "c" / name)
        assert list(got) == list(rows[0])
        assert len(got["run"]) == 12
        for k, col in got.items():
            for v, r in zip(col, rows):
                text = r[k]
                if isinstance(v, str):
                    assert v == text
                elif isinstance(v, (np.integer, int)):
                    assert int(text) == v, k
                elif text == "":
                    assert math.isnan(v), k
                else:
                    assert float(text) == v, k
    assert list(got["planner"][:5]) == ["rrt"] * 4 + ["random"]
    assert list(got["seed"][:4]) == [9, 10, 11, 12]


def test_compare_refuses_bad_experiments(small: Path) -> None:
    s = umbra.Scenario.load(small)
    with pytest.raises(ValueError, match="named twice"):
        umbra.compare(s, ["rrt", "rrt"], 2)
    with pytest.raises(ValueError, match="runs must be between 1 and"):
        umbra.compare(s, ["rrt"], 0)
    with pytest.raises(ValueError, match="runs must be at least 1, got -1"):
        umbra.compare(s, ["rrt"], -1)
    with pytest.raises(ValueError, match="unknown planner"):
        umbra.compare(s, ["nope"], 2)
    with pytest.raises(ValueError, match="table must be"):
        umbra.compare(s, ["rrt"], 2, table="timing")


PLANNERS = ["rrt", "random", RandomChoices()]


def test_process_pool_gives_the_local_results(small: Path) -> None:
    s = umbra.Scenario.load(small)
    local = umbra.compare(s, PLANNERS, 3, as_frame=False)
    assert list(local["planner"][-3:]) == ["py-random"] * 3
    with ProcessPoolExecutor(max_workers=2) as ex:
        pooled = umbra.compare(s, PLANNERS, 3, executor=ex, threads=1, as_frame=False, timeout=120)
    same(local, pooled)
    # The same numbers as each run alone.
    one = umbra.run(s, "random", seed=s.seed + 2)
    assert pooled["eavesdropping_ratio"][5] == one.metrics["eavesdropping_ratio"]
    assert pooled["mean_disguise"][5] == one.metrics["mean_disguise"]


def test_dask_local_cluster_gives_the_local_results(small: Path) -> None:
    distributed = pytest.importorskip("distributed")
    import cloudpickle

    # Workers are fresh processes: ship the test planner's class by value.
    cloudpickle.register_pickle_by_value(planners_module)
    s = umbra.Scenario.load(small)
    local = umbra.compare(s, PLANNERS, 3, as_frame=False)
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster, distributed.Client(cluster, timeout=60) as client:
        remote = umbra.compare(s, PLANNERS, 3, executor=client.get_executor(), threads=1, as_frame=False, timeout=120)
        ran_on = client.run(lambda: 1)
    assert len(ran_on) == 2
    same(local, remote)


def test_dataframe_when_pandas_is_installed(small: Path) -> None:
    pd = pytest.importorskip("pandas")
    s = umbra.Scenario.load(small)
    frame = umbra.compare(s, ["random"], 2)
    assert isinstance(frame, pd.DataFrame)
    same({k: frame[k].to_numpy() for k in frame.columns}, umbra.compare(s, ["random"], 2, as_frame=False))
