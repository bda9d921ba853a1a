"""The world of docs/model.md for the independent checker: tracks of nodes and obstacles (T1), the
signed distance to an obstacle (O1), exact segment tests (O2), and the operating area (O9), a
stationary keep-in prism (class Area: its signed distance is minus (O1) to the prism of the same
footprint and band, positive inside; a UAV or a segment breaks it when strictly outside), with
the Python standard library alone and no code shared with Umbra.

Exactness. Every float read from a file is a dyadic rational, and `fractions.Fraction` holds it
exactly; positions on a track, the pieces of a slot cut where a track turns, and every
orientation test (a point on an edge, a segment crossing an edge, a point inside a footprint)
are computed on Fractions, so the answer is exact and does not depend on the footprint's
orientation. Distances (O1) are floats.
"""

import math
from fractions import Fraction as Q


def pad3(p):
    return list(p) + [0.0] * (3 - len(p))


class Track:
    """A piecewise-linear track in time (T1): timed waypoints, held before the first and after the
    last, or a constant velocity from `start` at t = 0. Positions are exact (Fractions) or floats."""

    def __init__(self, waypoints=None, start=(0.0, 0.0, 0.0), velocity=(0.0, 0.0, 0.0)):
        if waypoints:
            self.times = [Q(t) for t, _ in waypoints]
            self.points = [[Q(x) for x in pad3(p)] for _, p in waypoints]
            self.velocity = None
        else:
            self.times = []
            self.points = [[Q(x) for x in pad3(start)]]
            self.velocity = [Q(x) for x in pad3(velocity)]
        self.moves = bool(waypoints and len(waypoints) > 1) or (
            self.velocity is not None and any(v != 0 for v in self.velocity)
        )
        self.float_times = [float(t) for t in self.times]
        self.float_points = [[float(x) for x in p] for p in self.points]
        if self.velocity is not None:
            self.float_velocity = [float(v) for v in self.velocity]

    def at(self, t):
        """Exact position at time t (a Fraction)."""
        t = Q(t)
        if self.velocity is not None:
            return [p + t * v for p, v in zip(self.points[0], self.velocity)]
        if t <= self.times[0]:
            return list(self.points[0])
        for k in range(len(self.times) - 1):
            t0, t1 = self.times[k], self.times[k + 1]
            if t <= t1:
                f = (t - t0) / (t1 - t0)
                a, b = self.points[k], self.points[k + 1]
                return [a[i] + f * (b[i] - a[i]) for i in range(3)]
        return list(self.points[-1])

    def at_float(self, t):
        """Position at time t in floats (for distances)."""
        if self.velocity is not None:
            return [p + t * v for p, v in zip(self.float_points[0], self.float_velocity)]
        ts, ps = self.float_times, self.float_points
        if t <= ts[0]:
            return list(ps[0])
        for k in range(len(ts) - 1):
            if t <= ts[k + 1]:
                f = (t - ts[k]) / (ts[k + 1] - ts[k])
                a, b = ps[k], ps[k + 1]
                return [a[i] + f * (b[i] - a[i]) for i in range(3)]
        return list(ps[-1])

    def breaks_between(self, t0, t1):
        """The track's turning times strictly inside (t0, t1) (exact)."""
        return [t for t in self.times if t0 < t < t1]


def node_track(n):
    if "track" in n:
        return Track(waypoints=[(w["t_s"], w["position_m"]) for w in n["track"]])
    return Track(start=n["position_m"], velocity=n.get("velocity_mps", [0.0, 0.0]))


def obstacle_track(o):
    if "track" in o:
        return Track(waypoints=[(w["t_s"], w["offset_m"]) for w in o["track"]])
    return Track(velocity=o.get("velocity_mps", [0.0, 0.0]))


# --- exact predicates on Fractions -------------------------------------------------------------


def cross(ax, ay, bx, by):
    return ax * by - ay * bx


def on_edge(px, py, a, b):
    """Whether (px, py) lies on the closed edge a-b."""
    if cross(b[0] - a[0], b[1] - a[1], px - a[0], py - a[1]) != 0:
        return False
    return min(a[0], b[0]) <= px <= max(a[0], b[0]) and min(a[1], b[1]) <= py <= max(a[1], b[1])


def strictly_inside_polygon(px, py, poly):
    """Whether (px, py) is in the open interior of the simple polygon `poly` (either orientation)."""
    n = len(poly)
    inside = False
    for k in range(n):
        a, b = poly[k], poly[(k + 1) % n]
        if on_edge(px, py, a, b):
            return False
        if (a[1] > py) != (b[1] > py):
            x_at = a[0] + (py - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
            if px < x_at:
                inside = not inside
    return inside


def edge_cuts(a, dx, dy, poly, u0, u1):
    """Where the segment a + s(dx, dy), s in [u0, u1] (exact), meets an edge of `poly` (a
    crossing, or the ends of a collinear overlap), with u0 and u1, sorted: between two cuts the
    open piece crosses no edge."""
    cuts = {u0, u1}
    n = len(poly)
    for k in range(n):
        p, r = poly[k], poly[(k + 1) % n]
        ex, ey = r[0] - p[0], r[1] - p[1]
        wx, wy = p[0] - a[0], p[1] - a[1]
        den = cross(dx, dy, ex, ey)
        if den != 0:
            t = cross(wx, wy, dx, dy) / den
            if 0 <= t <= 1:
                s = cross(wx, wy, ex, ey) / den
                if u0 < s < u1:
                    cuts.add(s)
        elif cross(wx, wy, dx, dy) == 0:  # collinear: the overlap's ends
            dd = dx * dx + dy * dy
            for v in (p, r):
                s = ((v[0] - a[0]) * dx + (v[1] - a[1]) * dy) / dd
                if u0 < s < u1:
                    cuts.add(s)
    return sorted(cuts)


def piece_midpoints(a, dx, dy, poly, u0, u1):
    """The midpoint of each piece of the segment between two of its [`edge_cuts`]."""
    cuts = edge_cuts(a, dx, dy, poly, u0, u1)
    return [(a[0] + (s0 + s1) / 2 * dx, a[1] + (s0 + s1) / 2 * dy) for s0, s1 in zip(cuts, cuts[1:])]

class Shape:
    """An obstacle's solid at offset zero: a footprint (polygon or disc) between z_lo and z_hi."""

    def __init__(self, o):
        self.name = o["name"]
        self.kind = o["kind"]
        self.z_lo, self.z_hi = Q(o["z_min_m"]), Q(o["z_max_m"])
        self.fz_lo, self.fz_hi = float(o["z_min_m"]), float(o["z_max_m"])
        if self.kind == "cylinder":
            self.centre = [Q(x) for x in o["centre_m"]]
            self.radius = Q(o["radius_m"])
            self.fcentre = [float(x) for x in o["centre_m"]]
            self.fradius = float(o["radius_m"])
            c, r = self.fcentre, self.fradius
            self.bbox = (c[0] - r, c[1] - r, c[0] + r, c[1] + r)
        else:
            self.poly = [[Q(x) for x in v] for v in o["footprint_m"]]
            self.fpoly = [[float(x) for x in v] for v in o["footprint_m"]]
            xs, ys = [v[0] for v in self.fpoly], [v[1] for v in self.fpoly]
            self.bbox = (min(xs), min(ys), max(xs), max(ys))
        self.track = obstacle_track(o)

    # -- exact -----------------------------------------------------------------------------------

    def point_inside(self, p):
        """p (exact, the obstacle's frame) in the open interior of the solid."""
        if not (self.z_lo < p[2] < self.z_hi):
            return False
        if self.kind == "cylinder":
            dx, dy = p[0] - self.centre[0], p[1] - self.centre[1]
            return dx * dx + dy * dy < self.radius * self.radius
        return strictly_inside_polygon(p[0], p[1], self.poly)

    def segment_enters(self, a, b):
        """Whether the closed segment a-b (exact, the obstacle's frame) meets the open interior (O2)."""
        dz = b[2] - a[2]
        if dz == 0:
            if not (self.z_lo < a[2] < self.z_hi):
                return False
            u0, u1 = Q(0), Q(1)
        else:
            s1, s2 = (self.z_lo - a[2]) / dz, (self.z_hi - a[2]) / dz
            u0, u1 = max(min(s1, s2), Q(0)), min(max(s1, s2), Q(1))
            if u0 >= u1:
                return False
        dx, dy = b[0] - a[0], b[1] - a[1]
        if dx == 0 and dy == 0:
            return self._horizontal_inside(a[0], a[1])
        if self.kind == "cylinder":
            cx, cy = self.centre
            s = ((cx - a[0]) * dx + (cy - a[1]) * dy) / (dx * dx + dy * dy)
            s = min(max(s, u0), u1)
            ex, ey = a[0] + s * dx - cx, a[1] + s * dy - cy
            return ex * ex + ey * ey < self.radius * self.radius
        # Cut the part in the slab at every meeting with an edge: between two cuts it lies wholly
        # inside or outside the footprint (or on an edge), which its midpoint tells.
        return any(strictly_inside_polygon(x, y, self.poly) for x, y in piece_midpoints(a, dx, dy, self.poly, u0, u1))

    def _horizontal_inside(self, x, y):
        if self.kind == "cylinder":
            dx, dy = x - self.centre[0], y - self.centre[1]
            return dx * dx + dy * dy < self.radius * self.radius
        return strictly_inside_polygon(x, y, self.poly)

    # -- floats ----------------------------------------------------------------------------------

    def horizontal_signed(self, x, y, inside):
        """Signed horizontal distance to the footprint (negative inside); `inside` decided exactly."""
        if self.kind == "cylinder":
            return math.hypot(x - self.fcentre[0], y - self.fcentre[1]) - self.fradius
        d = min(point_edge_distance(x, y, self.fpoly[k], self.fpoly[(k + 1) % len(self.fpoly)])
                for k in range(len(self.fpoly)))
        return -d if inside else d

    def signed_distance(self, p, exact_p):
        """(O1) at p (floats, the obstacle's frame); exact_p decides inside/outside the footprint."""
        inside_h = self._horizontal_inside(exact_p[0], exact_p[1])
        h = self.horizontal_signed(p[0], p[1], inside_h)
        if self.kind == "cylinder":
            # decided exactly too, so a point on the surface gives h = 0 at most rounding away
            if inside_h and h > 0.0:
                h = -0.0
            if not inside_h and h < 0.0:
                h = 0.0
        v = max(self.fz_lo - p[2], p[2] - self.fz_hi)
        if h <= 0 and v <= 0:
            return max(h, v)
        return math.hypot(max(h, 0.0), max(v, 0.0))

    def far_from(self, a, b, slack=1.0):
        """A cheap float test: the box around segment a-b (the obstacle's frame) keeps more than
        `slack` from the solid's box, so the segment cannot enter it."""
        x0, y0, x1, y1 = self.bbox
        return (max(a[0], b[0]) < x0 - slack or min(a[0], b[0]) > x1 + slack
                or max(a[1], b[1]) < y0 - slack or min(a[1], b[1]) > y1 + slack
                or max(a[2], b[2]) < self.fz_lo - slack or min(a[2], b[2]) > self.fz_hi + slack)


def point_edge_distance(x, y, a, b):
    ax, ay = b[0] - a[0], b[1] - a[1]
    l2 = ax * ax + ay * ay
    s = 0.0 if l2 == 0 else max(0.0, min(1.0, ((x - a[0]) * ax + (y - a[1]) * ay) / l2))
    return math.hypot(x - a[0] - s * ax, y - a[1] - s * ay)


# --- segments in time --------------------------------------------------------------------------


def relative_pieces(shape, a, b, t0, t1):
    """A UAV flying a->b at constant velocity over [t0, t1] (exact), cut where the obstacle's track
    turns: the straight pieces (A, B) it flies in the obstacle's frame (exact)."""
    times = [t0] + shape.track.breaks_between(t0, t1) + [t1]
    dt = t1 - t0

    def rel(t):
        f = (t - t0) / dt
        o = shape.track.at(t)
        return [a[i] + f * (b[i] - a[i]) - o[i] for i in range(3)]

    pts = [rel(t) for t in times]
    return list(zip(pts, pts[1:]))


def segment_enters(shape, a, b, t0, t1):
    """(O2): whether the UAV's straight flight a->b over [t0, t1] ever enters the obstacle's open
    interior (touching the surface is allowed). a, b, t0, t1 exact."""
    for pa, pb in relative_pieces(shape, a, b, t0, t1):
        fa, fb = [float(x) for x in pa], [float(x) for x in pb]
        if shape.far_from(fa, fb):
            continue
        if shape.segment_enters(pa, pb):
            return True
    return False


def pair_min_distance(a0, a1, b0, b1):
    """Closest approach of two UAVs flying a0->a1 and b0->b1 over the same slot at constant
    velocities (floats): the relative position is linear in time."""
    d0 = [a0[i] - b0[i] for i in range(3)]
    dv = [(a1[i] - b1[i]) - d0[i] for i in range(3)]
    vv = sum(x * x for x in dv)
    s = 0.0 if vv == 0.0 else max(0.0, min(1.0, -sum(d0[i] * dv[i] for i in range(3)) / vv))
    return math.sqrt(sum((d0[i] + s * dv[i]) ** 2 for i in range(3)))


# --- the least signed distance (O1) over a straight segment, in floats -------------------------


def _quadratic_roots(c2, c1, c0):
    """Real roots of c2 s^2 + c1 s + c0 (a linear or constant equation when c2 vanishes)."""
    scale = max(abs(c2), abs(c1), abs(c0))
    if scale == 0.0:
        return []
    if abs(c2) <= 1e-14 * scale:
        return [] if abs(c1) <= 1e-14 * scale else [-c0 / c1]
    disc = c1 * c1 - 4.0 * c2 * c0
    if disc < 0.0:
        if disc > -1e-12 * c1 * c1:
            disc = 0.0
        else:
            return []
    r = math.sqrt(disc)
    q = -0.5 * (c1 + math.copysign(r, c1))
    roots = [q / c2]
    if q != 0.0:
        roots.append(c0 / q)
    return roots


def _golden_min(f, lo=0.0, hi=1.0, iterations=120):
    """The minimum of a convex f on [lo, hi] (golden-section search; exact for convex f up to
    rounding), with the ends compared too."""
    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = lo, hi
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(iterations):
        if fc <= fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    return min(fc, fd, f(lo), f(hi))


def min_signed_distance(shape, a, b):
    """min over s in [0, 1] of (O1) at a + s(b - a) (the obstacle's frame; a, b exact). Inside, (O1)
    is minus the distance to the solid's boundary, the least of convex distances (to each edge)
    and linear ones (to the slab's faces), whose maximum over s lies at an end or where two of them
    cross: those points, found in closed form, are evaluated. Outside, it is the distance to the
    solid, the least of convex functions of s, each minimised by golden section."""
    fa, fb = [float(x) for x in a], [float(x) for x in b]
    d = [fb[i] - fa[i] for i in range(3)]

    def at(s):
        return [fa[i] + s * d[i] for i in range(3)]

    def o1(s):
        p = at(s)
        exact = [Q(x) for x in p]
        return shape.signed_distance(p, exact)

    if shape.segment_enters(a, b):
        cands = {0.0, 1.0}
        # z(s) = z_lo or z_hi crossing the horizontal depth; and the slab's mid-plane
        zl, zh = shape.fz_lo, shape.fz_hi
        lines = [(d[2], fa[2] - zl), (-d[2], zh - fa[2])]  # g(s) = k s + m >= 0 inside
        if d[2] != 0.0:
            cands.add(((zl + zh) / 2.0 - fa[2]) / d[2])
        forms = []  # squared horizontal distances as quadratics in s: (c2, c1, c0)
        if shape.kind == "cylinder":
            cx, cy = shape.fcentre
            r = shape.fradius
            wx, wy = fa[0] - cx, fa[1] - cy
            dd = d[0] * d[0] + d[1] * d[1]
            if dd > 0.0:
                cands.add(-(wx * d[0] + wy * d[1]) / dd)
            # |H - c| = r - g(s): |H - c|^2 = (r - g)^2
            for k, m in lines:
                c2 = dd - k * k
                c1 = 2.0 * (wx * d[0] + wy * d[1]) + 2.0 * k * (r - m)
                c0 = wx * wx + wy * wy - (r - m) ** 2
                cands.update(_quadratic_roots(c2, c1, c0))
        else:
            poly = shape.fpoly
            n = len(poly)
            for e in range(n):
                p, q = poly[e], poly[(e + 1) % n]
                ex, ey = q[0] - p[0], q[1] - p[1]
                ee = ex * ex + ey * ey
                de = d[0] * ex + d[1] * ey
                if de != 0.0:  # the projection onto the edge reaches an end
                    w = (fa[0] - p[0]) * ex + (fa[1] - p[1]) * ey
                    cands.add(-w / de)
                    cands.add((ee - w) / de)
                for v in (p, q):  # distance to a vertex
                    wx, wy = fa[0] - v[0], fa[1] - v[1]
                    forms.append((d[0] ** 2 + d[1] ** 2, 2.0 * (wx * d[0] + wy * d[1]), wx * wx + wy * wy))
                # distance to the edge's line: cross(e, H - p)^2 / |e|^2
                k = (ex * d[1] - ey * d[0]) / math.sqrt(ee)
                m = (ex * (fa[1] - p[1]) - ey * (fa[0] - p[0])) / math.sqrt(ee)
                forms.append((k * k, 2.0 * k * m, m * m))
            for i in range(len(forms)):
                for j in range(i):
                    cands.update(_quadratic_roots(*[x - y for x, y in zip(forms[i], forms[j])]))
                for k, m in lines:
                    c2, c1, c0 = forms[i]
                    cands.update(_quadratic_roots(c2 - k * k, c1 - 2.0 * k * m, c0 - m * m))
        return min(o1(s) for s in cands if 0.0 <= s <= 1.0)

    # Outside all along: the distance to the solid.
    zl, zh = shape.fz_lo, shape.fz_hi

    def dv(s):
        z = fa[2] + s * d[2]
        return max(zl - z, z - zh, 0.0)

    if shape.kind == "cylinder":
        cx, cy = shape.fcentre

        def f(s):
            p = at(s)
            h = max(math.hypot(p[0] - cx, p[1] - cy) - shape.fradius, 0.0)
            return h * h + dv(s) ** 2

        return math.sqrt(_golden_min(f))
    best = math.inf
    poly = shape.fpoly
    n = len(poly)
    for e in range(n):
        p, q = poly[e], poly[(e + 1) % n]

        def f(s, p=p, q=q):
            x = at(s)
            return point_edge_distance(x[0], x[1], p, q) ** 2 + dv(s) ** 2

        best = min(best, _golden_min(f))
    # Stretches whose horizontal projection lies in the closed footprint: only dv counts there.
    for s0, s1 in _closed_footprint_stretches(shape, a, b):
        vals = [s0, s1]
        if d[2] != 0.0:
            vals += [(z - fa[2]) / d[2] for z in (zl, zh)]
        best = min(best, min(dv(s) ** 2 for s in vals if s0 <= s <= s1))
    return math.sqrt(best)


def _closed_footprint_stretches(shape, a, b):
    """The s-intervals of [0, 1] (floats) on which a-b's horizontal projection lies in the closed
    polygon (exact cuts)."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    poly = shape.poly

    if dx == 0 and dy == 0:
        return [(0.0, 1.0)] if inside_closed_polygon(a[0], a[1], poly) else []
    cuts = edge_cuts(a, dx, dy, poly, Q(0), Q(1))
    out = []
    for s0, s1 in zip(cuts, cuts[1:]):
        m = (s0 + s1) / 2
        if inside_closed_polygon(a[0] + m * dx, a[1] + m * dy, poly):
            out.append((float(s0), float(s1)))
    for s in cuts:  # isolated touching points
        if inside_closed_polygon(a[0] + s * dx, a[1] + s * dy, poly):
            out.append((float(s), float(s)))
    return out


# --- the operating area (O9): a stationary keep-in prism ---------------------------------------


def inside_closed_polygon(px, py, poly):
    """Whether (px, py) (exact) lies in the closed polygon `poly` (interior or boundary)."""
    n = len(poly)
    return strictly_inside_polygon(px, py, poly) or any(on_edge(px, py, poly[k], poly[(k + 1) % n])
                                                        for k in range(n))


def segments_meet_2d(a, b, p, q):
    """Whether the closed segments a-b and p-q (exact, 2-D) share a point."""
    d1 = cross(b[0] - a[0], b[1] - a[1], p[0] - a[0], p[1] - a[1])
    d2 = cross(b[0] - a[0], b[1] - a[1], q[0] - a[0], q[1] - a[1])
    d3 = cross(q[0] - p[0], q[1] - p[1], a[0] - p[0], a[1] - p[1])
    d4 = cross(q[0] - p[0], q[1] - p[1], b[0] - p[0], b[1] - p[1])
    if ((d1 > 0 and d2 < 0) or (d1 < 0 and d2 > 0)) and ((d3 > 0 and d4 < 0) or (d3 < 0 and d4 > 0)):
        return True
    return (on_edge(p[0], p[1], a, b) or on_edge(q[0], q[1], a, b)
            or on_edge(a[0], a[1], p, q) or on_edge(b[0], b[1], p, q))


AREA_SAMPLES = 64  # a leaving segment's least signed distance: at s = k/64, k = 0..64 (O9)
TINY = 5e-324  # the smallest positive double


class Area:
    """The operating area (O9): a keep-in prism, a simple polygon (either orientation) between
    z_lo and z_hi, stationary. Its surface is allowed; strictly outside is a violation."""

    def __init__(self, a):
        if "footprint_geo" in a:
            raise ValueError("operating_area gives footprint_geo: pass the run's OUT_DIR/scenario.toml, "
                             "which holds the local footprint Umbra resolved")
        self.name = a.get("name", "operating area")
        self.z_lo, self.z_hi = Q(a["z_min_m"]), Q(a["z_max_m"])
        self.fz_lo, self.fz_hi = float(a["z_min_m"]), float(a["z_max_m"])
        self.poly = [[Q(x) for x in v] for v in a["footprint_m"]]
        self.fpoly = [[float(x) for x in v] for v in a["footprint_m"]]
        # the prism of the same footprint and band, as an obstacle: (O9) is minus its (O1)
        self.solid = Shape(dict(name=self.name, kind="prism", footprint_m=a["footprint_m"],
                                z_min_m=a["z_min_m"], z_max_m=a["z_max_m"]))

    # -- exact -----------------------------------------------------------------------------------

    def point_outside(self, p):
        """p (exact) strictly outside the closed prism: a violation."""
        if not (self.z_lo <= p[2] <= self.z_hi):
            return True
        return not inside_closed_polygon(p[0], p[1], self.poly)

    def segment_leaves(self, a, b):
        """Whether some point of the closed segment a-b (exact) is strictly outside the closed prism."""
        if self.point_outside(a) or self.point_outside(b):
            return True  # the band is convex: with both ends in it, the whole segment is
        dx, dy = b[0] - a[0], b[1] - a[1]
        if dx == 0 and dy == 0:
            return False
        # Cut at every meeting with an edge: between two cuts the open piece crosses no edge, so it
        # lies wholly in the open footprint, wholly outside it, or on an edge; its midpoint tells.
        return any(not inside_closed_polygon(x, y, self.poly) for x, y in piece_midpoints(a, dx, dy, self.poly, Q(0), Q(1)))

    # -- floats ----------------------------------------------------------------------------------

    def signed_distance(self, p, exact_p):
        """(O9) at p (floats; exact_p decides): positive inside, minus the distance to the area
        outside; exactly minus (O1) to the prism of the same footprint and band."""
        return -self.solid.signed_distance(p, exact_p)

    def min_signed_distance(self, a, b):
        """The least (O9) along the straight segment a-b (exact), by the definition of
        docs/model.md: in closed form when the segment stays in the area; else minus the greatest
        of -(O9) over the 65 points s = k/64, and at least the smallest positive double below 0."""
        fa, fb = [float(x) for x in a], [float(x) for x in b]
        if not self.segment_leaves(a, b):
            best = min(fa[2] - self.fz_lo, fb[2] - self.fz_lo, self.fz_hi - fa[2], self.fz_hi - fb[2])
            n = len(self.poly)
            for k in range(n):
                p, q = self.poly[k], self.poly[(k + 1) % n]
                if segments_meet_2d(a, b, p, q):
                    return 0.0 if best >= 0.0 else best
                fp, fq = self.fpoly[k], self.fpoly[(k + 1) % n]
                best = min(best, point_edge_distance(fa[0], fa[1], fp, fq),
                           point_edge_distance(fb[0], fb[1], fp, fq),
                           point_edge_distance(fp[0], fp[1], fa, fb),
                           point_edge_distance(fq[0], fq[1], fa, fb))
            return best
        worst = TINY
        for k in range(AREA_SAMPLES + 1):
            s = k / AREA_SAMPLES
            p = [fa[i] + s * (fb[i] - fa[i]) for i in range(3)]
            worst = max(worst, -self.signed_distance(p, [Q(x) for x in p]))
        return -worst


def bbox_gap(shape, fa, fb):
    """A lower bound on the distance from segment fa-fb (floats, the obstacle's frame) to the
    solid: the gap between their boxes."""
    x0, y0, x1, y1 = shape.bbox
    gx = max(x0 - max(fa[0], fb[0]), min(fa[0], fb[0]) - x1, 0.0)
    gy = max(y0 - max(fa[1], fb[1]), min(fa[1], fb[1]) - y1, 0.0)
    gz = max(shape.fz_lo - max(fa[2], fb[2]), min(fa[2], fb[2]) - shape.fz_hi, 0.0)
    return math.sqrt(gx * gx + gy * gy + gz * gz)


def segment_min_clearance(shape, a, b, t0, t1):
    """The least (O1) over the UAV's straight flight a->b over [t0, t1] (a, b, t0, t1 exact), in the
    obstacle's frame piece by piece (cut where its track turns)."""
    return min(min_signed_distance(shape, pa, pb) for pa, pb in relative_pieces(shape, a, b, t0, t1))
