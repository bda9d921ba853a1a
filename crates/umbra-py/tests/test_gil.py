"""Planning releases the GIL: other Python threads run while a mission is planned, and two
threads plan in parallel faster than one after the other."""

from __future__ import annotations

import os
import threading
import time

import pytest

import umbra
from conftest import case

# About half a second of planning on one core.
HEAVY = {"mission.intervals": 6, "planner.samples": 20000}


def scenario() -> umbra.Scenario:
    return umbra.Scenario.load(case(5)).with_overrides(HEAVY)


def test_other_threads_run_while_a_mission_plans() -> None:
    s = scenario()
    took = []

    def work() -> None:
        t0 = time.perf_counter()
        umbra.run(s, "rrt", threads=1)
        took.append(time.perf_counter() - t0)

    t = threading.Thread(target=work)
    last = time.perf_counter()
    gaps = []
    t.start()
    while t.is_alive():
        now = time.perf_counter()
        gaps.append(now - last)
        last = now
    t.join()
    # Holding the GIL for the whole run would stop this loop for the whole run.
    assert max(gaps) < 0.5 * took[0], (max(gaps), took[0])


def busy_s() -> float:
    """CPU seconds all processes have used (Linux /proc/stat)."""
    with open("/proc/stat") as f:
        fields = [int(x) for x in f.readline().split()[1:]]
    idle = fields[3] + fields[4]  # idle, iowait
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")


@pytest.mark.skipif((os.cpu_count() or 1) < 2 or not os.path.exists("/proc/stat"), reason="needs two cores, Linux")
def test_two_threads_plan_in_parallel() -> None:
    s = scenario()
    ratios, others = [], []
    for _ in range(5):
        busy0, own0, t0 = busy_s(), time.process_time(), time.perf_counter()
        umbra.run(s, "rrt", threads=1)
        umbra.run(s, "rrt", threads=1)
        sequential = time.perf_counter() - t0
        threads = [threading.Thread(target=umbra.run, args=(s, "rrt"), kwargs={"threads": 1}) for _ in range(2)]
        t1 = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=120)
        parallel = time.perf_counter() - t1
        # Cores other processes took meanwhile: with them busy, no speed-up can show.
        other = (busy_s() - busy0 - (time.process_time() - own0)) / (time.perf_counter() - t0)
        others.append(other)
        if other < 0.3:
            ratios.append(parallel / sequential)
            if len(ratios) >= 2:
                break
    if not ratios:
        pytest.skip(f"other processes kept {min(others):.1f} cores busy: the speed-up needs two idle cores")
    assert min(ratios) < 0.8, f"two threads took {min(ratios):.2f} of the time of one after the other"
