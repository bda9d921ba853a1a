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
from verify_world import Area, Shape, min_signed_distance, segment_enters, segment_min_clearance  # noqa: E402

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


# An L: the square [0, 20]^2 without its notch (10, 20] x (10, 20], reflex vertex (10, 10); band [0, 10].
L_AREA = [[0.0, 0.0], [20.0, 0.0], [20.0, 10.0], [10.0, 10.0], [10.0, 20.0], [0.0, 20.0]]


def areas():
    """Anticlockwise and clockwise."""
    return [Area(dict(name="L", footprint_m=fp, z_min_m=0.0, z_max_m=10.0)) for fp in (L_AREA, L_AREA[::-1])]


def ex(p):
    return [Q(x) for x in p]


def o9(area, p):
    return area.signed_distance([float(x) for x in p], ex(p))


class OperatingArea(unittest.TestCase):
    def test_points(self):
        for a in areas():
            # (15, 15) is in the notch: 5 m from the edges x = 10 and y = 10 of the notch -> -5
            self.assertTrue(a.point_outside(ex([15.0, 15.0, 5.0])))
            self.assertEqual(o9(a, [15.0, 15.0, 5.0]), -5.0)
            # (5, 5, 5): 5 m from the edges x = 0 and y = 0 and from the floor and ceiling; the
            # reflex vertex is sqrt(50) away -> 5
            self.assertFalse(a.point_outside(ex([5.0, 5.0, 5.0])))
            self.assertEqual(o9(a, [5.0, 5.0, 5.0]), 5.0)
            self.assertEqual(o9(a, [5.0, 5.0, 2.0]), 2.0)  # the floor is 2 m below
            self.assertEqual(o9(a, [15.0, 8.0, 5.0]), 2.0)  # the notch's edge y = 10 is 2 m north
            # on the surface: the reflex vertex, an edge, the ceiling: allowed, distance 0
            for p in ([10.0, 10.0, 5.0], [15.0, 10.0, 5.0], [5.0, 5.0, 10.0]):
                self.assertFalse(a.point_outside(ex(p)))
                self.assertEqual(o9(a, p), 0.0)
            # above the ceiling by 3 and 4 m west of x = 0: -5
            self.assertTrue(a.point_outside(ex([-4.0, 5.0, 13.0])))
            self.assertEqual(o9(a, [-4.0, 5.0, 13.0]), -5.0)

    def test_chord_across_the_notch_leaves_though_both_ends_are_inside(self):
        for a in areas():
            # (15, 8) -> (8, 15) on x + y = 23: in the notch for 1/7 < s < 5/7. Its sample s = 32/64
            # is (11.5, 11.5), 1.5 m into the notch, the deepest sample -> -1.5
            p, q = ex([15.0, 8.0, 5.0]), ex([8.0, 15.0, 5.0])
            self.assertFalse(a.point_outside(p) or a.point_outside(q))
            self.assertTrue(a.segment_leaves(p, q))
            self.assertEqual(a.min_signed_distance(p, q), -1.5)

    def test_chord_leaving_between_the_samples(self):
        for a in areas():
            # (12, 8 + 1/32) -> (8, 12 + 1/32) on x + y = 20 + 1/32: in the notch for 10 < x < 10 + 1/32,
            # s in (0.5 - 1/128, 0.5), between the samples 31/64 (x = 10.0625, inside) and 32/64
            # (x = 10, on the edge): it leaves; every sample is >= 0, so the least is -5e-324
            p, q = ex([12.0, 8.03125, 5.0]), ex([8.0, 12.03125, 5.0])
            self.assertTrue(a.segment_leaves(p, q))
            self.assertEqual(a.min_signed_distance(p, q), -5e-324)

    def test_segments_inside(self):
        for a in areas():
            # through the reflex vertex on x + y = 20: on the surface there, not outside -> 0
            p, q = ex([5.0, 15.0, 5.0]), ex([15.0, 5.0, 5.0])
            self.assertFalse(a.segment_leaves(p, q))
            self.assertEqual(a.min_signed_distance(p, q), 0.0)
            # riding the notch's edge y = 10: allowed, 0
            p, q = ex([12.0, 10.0, 5.0]), ex([18.0, 10.0, 5.0])
            self.assertFalse(a.segment_leaves(p, q))
            self.assertEqual(a.min_signed_distance(p, q), 0.0)
            # x = 2 from y = 5 to y = 15: 2 m from the edge x = 0 all along; the band 5 m -> 2
            p, q = ex([2.0, 5.0, 5.0]), ex([2.0, 15.0, 5.0])
            self.assertFalse(a.segment_leaves(p, q))
            self.assertEqual(a.min_signed_distance(p, q), 2.0)
            # (5, 5, 2) -> (5, 15, 9): the heights of the ends, 2 above the floor and 1 below the
            # ceiling; horizontally 5 from x = 0 and from x = 10 (at y >= 10) -> 1
            p, q = ex([5.0, 5.0, 2.0]), ex([5.0, 15.0, 9.0])
            self.assertFalse(a.segment_leaves(p, q))
            self.assertEqual(a.min_signed_distance(p, q), 1.0)

    def test_segment_through_the_ceiling(self):
        for a in areas():
            # (5, 5, 5) -> (5, 5, 12): outside above z = 10; the deepest sample is the end, 2 m above -> -2
            p, q = ex([5.0, 5.0, 5.0]), ex([5.0, 5.0, 12.0])
            self.assertTrue(a.segment_leaves(p, q))
            self.assertEqual(a.min_signed_distance(p, q), -2.0)
            # up to the ceiling exactly: allowed; the least is the end's 0
            q = ex([5.0, 5.0, 10.0])
            self.assertFalse(a.segment_leaves(p, q))
            self.assertEqual(a.min_signed_distance(p, q), 0.0)

    def test_footprint_geo_is_refused(self):
        with self.assertRaises(ValueError):
            Area(dict(footprint_geo=[[0.0, 0.0]], z_min_m=0.0, z_max_m=1.0))


if __name__ == "__main__":
    unittest.main()
