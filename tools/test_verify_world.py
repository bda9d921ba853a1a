#!/usr/bin/env python3
"""Hand-computed cases for tools/verify_world.py (the checker's obstacle geometry, (O1) and (O2)).

    python3 tools/test_verify_world.py

Standard library only. Every expected value below is worked out by hand in its comment.
"""

import math
import os
import sys
import unittest
from fractions import Fraction as Q

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from verify_world import Shape, min_signed_distance, segment_enters, segment_min_clearance  # noqa: E402

# The no-fly zone of scenarios/extensions/nofly.toml: anticlockwise, with a reflex vertex (0, 20).
NOFLY = [[-220.0, -300.0], [220.0, -300.0], [220.0, 120.0], [0.0, 20.0], [-220.0, 120.0]]
SQUARE = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]


def prism(footprint, z_lo, z_hi, **extra):
    return Shape(dict(name="p", kind="prism", footprint_m=footprint, z_min_m=z_lo, z_max_m=z_hi, **extra))


def cylinder(centre, radius, z_lo, z_hi, **extra):
    return Shape(dict(name="c", kind="cylinder", centre_m=centre, radius_m=radius, z_min_m=z_lo, z_max_m=z_hi,
                      **extra))


def both_orientations(footprint, z_lo, z_hi, **extra):
    """The same prism with its footprint listed anticlockwise and clockwise."""
    return [prism(footprint, z_lo, z_hi, **extra), prism(list(reversed(footprint)), z_lo, z_hi, **extra)]


def ex(p):
    return [Q(x) for x in p]


def o1(shape, p):
    return shape.signed_distance([float(x) for x in p], ex(p))


def enters(shape, a, b, t0=0, t1=1):
    return segment_enters(shape, ex(a), ex(b), Q(t0), Q(t1))


class PointOnEdge(unittest.TestCase):
    def test_point_on_the_south_edge_is_on_the_surface_in_both_orientations(self):
        for sh in both_orientations(NOFLY, 0.0, 1000.0):
            p = [0.0, -300.0, 400.0]  # on the edge y = -300 from (-220, -300) to (220, -300)
            self.assertFalse(sh.point_inside(ex(p)))
            self.assertEqual(o1(sh, p), 0.0)  # h = 0, v = -400: the surface
            # 1 m north of it: inside, 1 m from that edge and farther from every other: (O1) = -1
            q = [0.0, -299.0, 400.0]
            self.assertTrue(sh.point_inside(ex(q)))
            self.assertEqual(o1(sh, q), -1.0)
            # 1 m south: outside, 1 m away
            self.assertEqual(o1(sh, [0.0, -301.0, 400.0]), 1.0)

    def test_point_on_a_vertex_and_below_the_reflex_vertex(self):
        for sh in both_orientations(NOFLY, 0.0, 1000.0):
            self.assertFalse(sh.point_inside(ex([0.0, 20.0, 400.0])))
            self.assertEqual(o1(sh, [0.0, 20.0, 400.0]), 0.0)
            # (0, 19): inside; the nearest boundary point is the reflex vertex (0, 20) itself (the
            # projections onto both adjacent edges fall before their ends), so (O1) = -1.
            self.assertTrue(sh.point_inside(ex([0.0, 19.0, 400.0])))
            self.assertAlmostEqual(o1(sh, [0.0, 19.0, 400.0]), -1.0, places=12)
            # (0, 21): outside, above the notch
            self.assertFalse(sh.point_inside(ex([0.0, 21.0, 400.0])))

    def test_point_on_the_slab_faces(self):
        for sh in both_orientations(SQUARE, 0.0, 10.0):
            self.assertFalse(sh.point_inside(ex([5.0, 5.0, 10.0])))  # on the top face
            self.assertEqual(o1(sh, [5.0, 5.0, 10.0]), 0.0)
            self.assertEqual(o1(sh, [5.0, 5.0, 9.0]), -1.0)  # max(h = -5, v = -1)
            self.assertEqual(o1(sh, [13.0, 14.0, 10.0]), 5.0)  # horizontal 3-4-5 from (10, 10)
            self.assertEqual(o1(sh, [13.0, 5.0, 14.0]), 5.0)  # h = 3, v = 4

    def test_segment_riding_an_edge_is_allowed_in_both_orientations(self):
        for sh in both_orientations(NOFLY, 0.0, 1000.0):
            a, b = [-100.0, -300.0, 400.0], [100.0, -300.0, 400.0]
            self.assertFalse(enters(sh, a, b))
            self.assertEqual(min_signed_distance(sh, ex(a), ex(b)), 0.0)
            # tilted 1 m northwards at its end: the part beyond its start is inside
            self.assertTrue(enters(sh, a, [100.0, -299.0, 400.0]))
            # riding the whole edge and beyond its two vertices, still on the surface
            self.assertFalse(enters(sh, [-300.0, -300.0, 400.0], [300.0, -300.0, 400.0]))


class Vertex(unittest.TestCase):
    def test_segment_grazing_a_vertex(self):
        for sh in both_orientations(SQUARE, 0.0, 100.0):
            # the line x + y = 0 meets the square at its vertex (0, 0) only
            a, b = [-5.0, 5.0, 50.0], [5.0, -5.0, 50.0]
            self.assertFalse(enters(sh, a, b))
            self.assertEqual(min_signed_distance(sh, ex(a), ex(b)), 0.0)
            # the line x + y = 1 cuts the corner between (1, 0) and (0, 1); its deepest point
            # (0.5, 0.5) is 0.5 from both edges, so (O1) = -0.5
            a, b = [-4.0, 5.0, 50.0], [6.0, -5.0, 50.0]
            self.assertTrue(enters(sh, a, b))
            self.assertAlmostEqual(min_signed_distance(sh, ex(a), ex(b)), -0.5, places=9)
            # x + y = -1 passes outside, sqrt(2)/2 from the vertex
            a, b = [-6.0, 5.0, 50.0], [4.0, -5.0, 50.0]
            self.assertFalse(enters(sh, a, b))
            self.assertAlmostEqual(min_signed_distance(sh, ex(a), ex(b)), math.sqrt(0.5), places=9)

    def test_segment_through_the_reflex_vertex_along_the_notch(self):
        for sh in both_orientations(NOFLY, 0.0, 1000.0):
            # along the edge (220, 120)-(0, 20) and on through the vertex along the other edge:
            # the segment from (110, 70) to (-110, 70) cuts the notch's top; both ends lie on the
            # two edges of the notch and the chord between them is outside (above the notch).
            self.assertFalse(enters(sh, [110.0, 70.0, 400.0], [-110.0, 70.0, 400.0]))
            # the vertical segment x = 0 from y = 20 down to y = 0 enters (below the vertex)
            self.assertTrue(enters(sh, [0.0, 20.0, 400.0], [0.0, 0.0, 400.0]))
            # from y = 40 to y = 20: ends on the vertex, outside before it
            self.assertFalse(enters(sh, [0.0, 40.0, 400.0], [0.0, 20.0, 400.0]))


class PrismCorner(unittest.TestCase):
    def test_segment_touching_the_top_corner_edge(self):
        for sh in both_orientations(SQUARE, 0.0, 10.0):
            # in the plane y = 5 the segment is z = 10 + x: outside for x < 0, above for x > 0,
            # meeting the solid at its corner edge (x = 0, z = 10) only
            a, b = [-1.0, 5.0, 9.0], [1.0, 5.0, 11.0]
            self.assertFalse(enters(sh, a, b))
            self.assertEqual(min_signed_distance(sh, ex(a), ex(b)), 0.0)

    def test_segment_crossing_the_corner_edge(self):
        for sh in both_orientations(SQUARE, 0.0, 10.0):
            # z = 9.5 + x: inside for 0 < x < 0.5; depth min(x, 10 - z) = min(x, 0.5 - x), at most
            # 0.25 (at x = 0.25), so (O1) = -0.25
            a, b = [-1.0, 5.0, 8.5], [1.0, 5.0, 10.5]
            self.assertTrue(enters(sh, a, b))
            self.assertAlmostEqual(min_signed_distance(sh, ex(a), ex(b)), -0.25, places=9)

    def test_segment_passing_the_corner_edge(self):
        for sh in both_orientations(SQUARE, 0.0, 10.0):
            # z = 10.5 + x passes the corner edge (0, 10) at distance 0.5/sqrt(2) (at x = -0.25,
            # z = 10.25: 0.25 west and 0.25 above)
            a, b = [-1.0, 5.0, 9.5], [1.0, 5.0, 11.5]
            self.assertFalse(enters(sh, a, b))
            self.assertAlmostEqual(min_signed_distance(sh, ex(a), ex(b)), 0.5 / math.sqrt(2.0), places=9)

    def test_climb_through_the_floor_inside_the_footprint(self):
        for sh in both_orientations(SQUARE, 100.0, 200.0):
            # vertical flight at (5, 5) from z = 90 to 100: touches the floor only
            self.assertFalse(enters(sh, [5.0, 5.0, 90.0], [5.0, 5.0, 100.0]))
            self.assertTrue(enters(sh, [5.0, 5.0, 90.0], [5.0, 5.0, 100.5]))
            # the clearance over the first: the floor, 0; over z from 80 to 90: 10
            self.assertEqual(min_signed_distance(sh, ex([5.0, 5.0, 90.0]), ex([5.0, 5.0, 100.0])), 0.0)
            self.assertEqual(min_signed_distance(sh, ex([5.0, 5.0, 80.0]), ex([5.0, 5.0, 90.0])), 10.0)


class MovingObstacle(unittest.TestCase):
    def test_cylinder_crossing_a_hovering_uav(self):
        # The UAV holds (0, 0, 50) over [0, 10] s; the cylinder (radius 5) moves from offset
        # (-20, 0) to (20, 0): at t = 5 s its axis passes through the UAV. At both ends the UAV
        # is 15 m outside, so the slot instants alone see nothing.
        sh = cylinder([0.0, 0.0], 5.0, 0.0, 100.0,
                      track=[{"t_s": 0.0, "offset_m": [-20.0, 0.0]}, {"t_s": 10.0, "offset_m": [20.0, 0.0]}])
        p = [0.0, 0.0, 50.0]
        self.assertTrue(enters(sh, p, p, 0, 10))
        self.assertAlmostEqual(segment_min_clearance(sh, ex(p), ex(p), Q(0), Q(10)), -5.0, places=9)
        # over [0, 2] s the obstacle only reaches offset -12: 7 m clear
        self.assertFalse(enters(sh, p, p, 0, 2))
        self.assertAlmostEqual(segment_min_clearance(sh, ex(p), ex(p), Q(0), Q(2)), 7.0, places=9)

    def test_track_turning_inside_the_slot(self):
        # Out and back within one slot: offsets (-20, 0) at 0 s, (0, 0) at 5 s, (-20, 0) at 10 s.
        # The ends of the slot agree; only the cut at the breakpoint sees the obstacle over the UAV.
        sh = cylinder([0.0, 0.0], 5.0, 0.0, 100.0,
                      track=[{"t_s": 0.0, "offset_m": [-20.0, 0.0]}, {"t_s": 5.0, "offset_m": [0.0, 0.0]},
                             {"t_s": 10.0, "offset_m": [-20.0, 0.0]}])
        p = [0.0, 0.0, 50.0]
        self.assertTrue(enters(sh, p, p, 0, 10))

    def test_moving_prism_across_a_straight_path(self):
        # The UAV flies (0, -20, 50) -> (0, 20, 50) over [0, 10] s; a 10 m square centred on the
        # origin moves from offset (-20, 0) to (20, 0). In the obstacle's frame the UAV flies
        # (20, -20) -> (-20, 20), through the square's centre at t = 5 s: it enters, 5 m deep
        # (the square's half-width). Both orientations.
        sq = [[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]]
        track = [{"t_s": 0.0, "offset_m": [-20.0, 0.0]}, {"t_s": 10.0, "offset_m": [20.0, 0.0]}]
        for sh in both_orientations(sq, 0.0, 100.0, track=track):
            a, b = ex([0.0, -20.0, 50.0]), ex([0.0, 20.0, 50.0])
            self.assertTrue(segment_enters(sh, a, b, Q(0), Q(10)))
            self.assertAlmostEqual(segment_min_clearance(sh, a, b, Q(0), Q(10)), -5.0, places=9)
            # Started 10 m further south, the UAV's relative path is the line x + y = -10, which
            # passes the square's corner (-5, -5) exactly: on the surface, not inside.
            a = ex([0.0, -30.0, 50.0])
            b = ex([0.0, 10.0, 50.0])
            self.assertFalse(segment_enters(sh, a, b, Q(0), Q(10)))
            self.assertAlmostEqual(segment_min_clearance(sh, a, b, Q(0), Q(10)), 0.0, places=9)

    def test_moving_cylinder_missing_a_straight_path(self):
        # As above with a cylinder of radius 5: the relative path x + y = -10 passes the axis at
        # 10/sqrt(2) m, so the clearance is 10/sqrt(2) - 5.
        sh = cylinder([0.0, 0.0], 5.0, 0.0, 100.0,
                      velocity_mps=[4.0, 0.0])  # offset (4t, 0): from (0, 0) at t = 0
        # Over [0, 10] s the obstacle moves from (0, 0) to (40, 0); the UAV flies (20, -30) ->
        # (20, 10): relative (20 - 4t, -30 + 4t), the line x + y = -10 again.
        a, b = ex([20.0, -30.0, 50.0]), ex([20.0, 10.0, 50.0])
        self.assertFalse(segment_enters(sh, a, b, Q(0), Q(10)))
        self.assertAlmostEqual(segment_min_clearance(sh, a, b, Q(0), Q(10)), 10.0 / math.sqrt(2.0) - 5.0, places=9)


if __name__ == "__main__":
    unittest.main()
