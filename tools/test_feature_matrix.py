#!/usr/bin/env python3
"""Hand-built cases for tools/feature_matrix.py: the gate of a certified planner, the seed list,
the resolved scenario's comparison with the source, and the known exceptions.

    python3 tools/test_feature_matrix.py

Standard library only; no run of Umbra.
"""

import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import feature_matrix as fm  # noqa: E402


def report(feasible, between, slot=None):
    """A verify_run.py --json report with only what the gate reads."""
    return {"interval_feasible": feasible, "interval_between": between,
            "slot_violations": slot or {"obstacle": 0, "safety": 0}}


def iv(eavesdropping=0, obstacle_segments=0, separation=0, obstacle=0, safety=0):
    return dict(eavesdropping=eavesdropping, obstacle_segments=obstacle_segments, separation=separation,
                obstacle=obstacle, safety=safety)


class Gate(unittest.TestCase):
    def test_an_interval_after_a_certified_one_must_hold(self):
        # Four intervals; 0 and 1 certified. Interval 1 follows certified 0 and is infeasible at a
        # slot; interval 2 follows certified 1 and breaks (4) at 3 fine instants; interval 3 follows
        # uncertified 2, so its (10) failure is not promised away. Covered: 1 and 2.
        rep = report([True, False, True, False], [iv(), iv(), iv(eavesdropping=3), iv(eavesdropping=9)])
        g = fm.gate(rep, [True, True, False, False], True)
        self.assertEqual(g["covered_intervals"], [1, 2])
        self.assertEqual(g["uncovered_hard_intervals"], [])

    def test_obstacles_and_separation_count_anywhere(self):
        # Nothing certified: interval 0 enters an obstacle on 2 segments, interval 2 has a pair
        # closer than d_safe; interval 1 only misses (10), which is not hard.
        rep = report([False, False, False], [iv(obstacle_segments=2), iv(eavesdropping=5), iv(separation=1)])
        g = fm.gate(rep, [False, False, False], True)
        self.assertEqual((g["covered"], g["uncovered_hard_intervals"]), (0, [0, 2]))
        # the same after a certified interval is covered instead
        g = fm.gate(rep, [False, True, False], True)
        self.assertEqual(g["covered_intervals"], [2])
        self.assertEqual(g["uncovered_hard_intervals"], [0])

    def test_the_first_interval_is_never_covered(self):
        rep = report([False], [iv(eavesdropping=1)])
        self.assertEqual(fm.gate(rep, [True], True)["covered"], 0)

    def test_uncertified_planners_have_no_gate(self):
        rep = report([False, False], [iv(obstacle_segments=4), iv(obstacle_segments=4)])
        g = fm.gate(rep, [True, True], False)
        self.assertEqual((g["covered"], g["uncovered_hard"]), (0, 0))

    def test_without_between_slot_figures_a_slot_obstacle_still_counts(self):
        rep = {"interval_feasible": [False], "interval_between": None,
               "slot_violations": {"obstacle": 1, "safety": 0}}
        self.assertEqual(fm.gate(rep, [False], True)["uncovered_hard"], 1)


class Seeds(unittest.TestCase):
    def test_ranges_and_lists(self):
        self.assertEqual(fm.parse_seeds("1-3"), [1, 2, 3])
        self.assertEqual(fm.parse_seeds("1,4, 7"), [1, 4, 7])
        self.assertEqual(fm.parse_seeds("2-3,9"), [2, 3, 9])


class ResolvedScenario(unittest.TestCase):
    def test_a_2d_position_is_resolved_with_z_0(self):
        self.assertEqual(fm.differences({"p": [1.0, 2.0]}, {"p": [1.0, 2.0, 0.0]}), [])
        self.assertEqual(len(fm.differences({"p": [1.0, 2.0]}, {"p": [1.0, 2.0, 5.0]})), 1)

    def test_a_changed_or_missing_key_is_named(self):
        d = fm.differences({"mission": {"intervals": 10, "seed": 1}}, {"mission": {"intervals": 3}})
        self.assertEqual(sorted(d), ["mission.intervals: 10 in the source, 3 in the run's scenario.toml",
                                     "mission.seed: missing from the run's scenario.toml"])

    def test_integers_equal_floats_and_extra_keys_are_fine(self):
        self.assertEqual(fm.differences({"a": 2, "b": [{"x": 1}]}, {"a": 2.0, "b": [{"x": 1.0, "y": 0}], "c": 1}),
                         [])

    def test_set_key(self):
        doc = {"mission": {"intervals": 10}, "uav": [{"speed_mps": 30.0}]}
        fm.set_key(doc, "mission.intervals", 3)
        fm.set_key(doc, "uav[0].speed_mps", 25.0)
        self.assertEqual(doc, {"mission": {"intervals": 3}, "uav": [{"speed_mps": 25.0}]})


class Exceptions(unittest.TestCase):
    def test_flight_covers_only_certificate_lapses(self):
        self.assertIsNotNone(fm.exception_for("rrt", "flight", "scenarios/paper/case5.toml", "run", "covered"))
        self.assertIsNone(fm.exception_for("rrt", "flight", "scenarios/paper/case5.toml", "run", "uncovered_hard"))
        self.assertIsNone(fm.exception_for("rrt", "ideal", "scenarios/paper/case5.toml", "run", "covered"))

    def test_a_team_before_its_first_certificate(self):
        self.assertIsNotNone(fm.exception_for("rrt", "ideal", "scenarios/extensions/nofly.toml", "team",
                                              "uncovered_hard"))
        self.assertIsNone(fm.exception_for("rrt", "ideal", "scenarios/extensions/nofly.toml", "team", "covered"))


if __name__ == "__main__":
    unittest.main()
