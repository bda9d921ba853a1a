"""Checks of the SCA peer's model and linearisations (python -m unittest, from this folder).

UMBRA names the umbra binary (run.sh sets it): the model's figures are compared with
`umbra evaluate` on a trajectory of Umbra's own rrt, so both state the same problem.
"""

from __future__ import annotations

import json
import os
import subprocess
import tempfile
import unittest
from pathlib import Path

import numpy as np

import model as m
import sca

ROOT = Path(__file__).resolve().parents[3]
CASE5 = ROOT / "scenarios/paper/case5.toml"


def umbra(*args: str) -> str:
    binary = os.environ.get("UMBRA")
    if not binary:
        raise RuntimeError("UMBRA must name the umbra binary")
    return subprocess.run([binary, *args], check=True, capture_output=True, text=True).stdout


class AgainstUmbra(unittest.TestCase):
    """model.py recomputes Umbra's own metrics of an rrt run of Case 5."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.run_dir = Path(cls.tmp.name) / "rrt"
        umbra("run", str(CASE5), "--planner", "rrt", "--seed", "3", "--out", str(cls.run_dir))
        cls.s = m.load_scenario(CASE5)
        cls.states = m.read_trajectory(cls.s, cls.run_dir / "trajectory.csv")
        cls.metrics = json.loads((cls.run_dir / "metrics.json").read_text())

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def intervals(self):
        s, L = self.s, self.s.slots
        for k in range(s.intervals):
            yield k, self.states[k * L], self.states[k * L : (k + 1) * L + 1]

    def test_fly_reproduces_rrt_positions(self):
        # (13): the controls read back from rrt's trajectory, flown again, give its positions
        for _, start, part in self.intervals():
            h, z = m.controls_of(part)
            flown = m.fly(self.s, start, h, z)
            recorded = np.array([st.position_m for st in part[1:]]).transpose(1, 0, 2)
            self.assertLess(np.abs(flown - recorded).max(), 1e-9)

    def test_objective_and_margins_match_umbra(self):
        s = self.s
        objective, snr, sep, mean_d, g = 0.0, [], [], [], []
        for k, start, part in self.intervals():
            p = np.array([st.position_m for st in part[1:]]).transpose(1, 0, 2)
            objective += m.objective(s, start, p)
            mg = m.margins(s, p, k * s.slots + 1)
            snr.append(mg.snr_db.min())
            sep.append(mg.separation_m.min() + s.d_safe_m)
            mean_d.append(mg.mean_distance_m.min())
        self.assertAlmostEqual(objective, self.metrics["objective"], places=9)  # (9)
        self.assertAlmostEqual(min(snr), self.metrics["min_snr_margin_db"], places=9)  # (10)
        self.assertAlmostEqual(min(sep), self.metrics["min_separation_m"], places=9)  # (11)
        self.assertAlmostEqual(min(mean_d), self.metrics["min_mean_distance_margin_m"], places=9)  # (12)

    def test_quantised_flight_meets_13(self):
        # continuous controls of every size, rounded by quantise(), are moves of (13)
        s = self.s
        rng = np.random.default_rng(7)
        start = m.start_state(s)
        h = start.heading_rad[:, None] + np.concatenate(
            (np.zeros((3, 1)), np.cumsum(rng.uniform(-1, 1, (3, s.slots)), axis=1)), axis=1
        )
        z = start.position_m[:, 2:3] + np.cumsum(rng.uniform(-10, 10, (3, s.slots)), axis=1)
        states = [start]
        for k in range(s.intervals):
            hq, zq = m.quantise(
                s,
                states[-1],
                h - h[:, :1] + states[-1].heading_rad[:, None],
                z - z[:, :1] + states[-1].position_m[:, 2:3],
            )
            p = m.fly(s, states[-1], hq, zq)
            states += [m.State(p[:, l], hq[:, l + 1]) for l in range(s.slots)]
        path = Path(self.tmp.name) / "quantised.csv"
        m.write_trajectory(s, path, states)
        ev = json.loads(umbra("evaluate", str(CASE5), str(path), "--json"))
        self.assertEqual(ev["violations"]["dynamics"], 0)
        self.assertEqual(ev["violations"]["start"], 0)


class Linearisations(unittest.TestCase):
    def setUp(self):
        self.s = m.load_scenario(CASE5)
        self.rng = np.random.default_rng(11)

    def test_snr_expansion_is_a_global_lower_bound(self):
        # (10): t(s) = G*s^(-a/2) lies above its tangent A - B*s in s = d^2, everywhere
        for a in (2.0, 2.4, 3.0):
            for _ in range(200):
                s0, s1 = self.rng.uniform(4e4, 1e6, 2)
                t = lambda x: 1e6 * x ** (-a / 2.0)  # noqa: E731
                lin = (1.0 + a / 2.0) * t(s0) - (a / 2.0) * t(s0) / s0 * s1
                self.assertLessEqual(lin, t(s1) * (1 + 1e-12))
                self.assertAlmostEqual((1.0 + a / 2.0) * t(s0) - (a / 2.0) * t(s0), t(s0))

    def test_surrogate_gradient_matches_finite_differences(self):
        # (9): the sign-fixed surrogate's gradient, set as the subproblem's parameter
        s, opt = self.s, sca.Options()
        sub = sca.Subproblem(s, opt)
        start = m.start_state(s)
        h = start.heading_rad[:, None] + np.concatenate(
            (np.zeros((3, 1)), np.cumsum(self.rng.choice([-1.0, 0.0, 1.0], (3, s.slots)), axis=1)), axis=1
        )
        z = np.clip(
            start.position_m[:, 2:3] + np.cumsum(self.rng.choice([-10.0, 0.0, 10.0], (3, s.slots)), axis=1), 200, 600
        )
        it = sca.make_iterate(s, start, h, z, 1, opt)
        grads = sub._set(start, it, 0.5, 1)
        p0 = m.with_start(start, it.positions)
        signs_a = np.sign(np.diff(m.angles(s, p0), axis=2))
        signs_d = np.sign(np.diff(m.distances(s, p0), axis=2))
        w = np.array([1.0 / u.mean_distance_min_m for u in s.uavs])[:, None, None]

        def surrogate(p):
            q = m.with_start(start, p)
            return float(
                np.sum(
                    w
                    * (s.eta * signs_a * np.diff(m.angles(s, q), axis=2) + signs_d * np.diff(m.distances(s, q), axis=2))
                )
            )

        for _ in range(20):
            i, l, c = self.rng.integers(3), self.rng.integers(s.slots), self.rng.integers(3)
            e = np.zeros_like(it.positions)
            e[i, l, c] = 1e-4
            fd = (surrogate(it.positions + e) - surrogate(it.positions - e)) / 2e-4
            self.assertAlmostEqual(fd, grads[i, l, c], delta=1e-7)

    def test_subproblem_never_predicts_a_loss(self):
        # the iterate itself is feasible for the subproblem, so its optimum is at least as good
        s, opt = self.s, sca.Options()
        sub = sca.Subproblem(s, opt)
        start = m.start_state(s)
        for _ in range(5):
            h = start.heading_rad[:, None] + np.concatenate(
                (np.zeros((3, 1)), np.cumsum(self.rng.uniform(-1, 1, (3, s.slots)), axis=1)), axis=1
            )
            z = np.clip(start.position_m[:, 2:3] + np.cumsum(self.rng.uniform(-10, 10, (3, s.slots)), axis=1), 200, 600)
            it = sca.make_iterate(s, start, h, z, 1, opt)
            _, _, model_merit = sub.solve(start, it, 0.3, 1)
            self.assertGreaterEqual(model_merit, it.merit - 1e-6 * max(1.0, abs(it.merit)))


if __name__ == "__main__":
    unittest.main()
