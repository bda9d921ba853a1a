//! The least signed distance (O1) along a straight segment, in closed form.
//!
//! In the obstacle's frame the UAV flies L(s) = a + s·(b − a), s ∈ [0, 1]. Whether the segment
//! enters the solid, or touches it, is decided exactly ([`super::exact`]); the magnitude is
//! then found without sampling:
//!
//! - **Outside** (the segment does not enter): the distance from the segment to the solid. For
//!   a prism it is the least distance to a wall (the rectangle edge × [z_min, z_max]) or, where
//!   an end of the segment is over or under the footprint, that end's vertical gap: the
//!   nearest point of the solid lies on a wall unless it lies straight above or below a point
//!   of the segment, which is then an end. The squared distance to a wall along the segment is
//!   a convex piecewise quadratic in s (pieces where the projection passes an end of the edge
//!   or the altitude crosses the slab), minimised piece by piece. A cylinder is convex: on a
//!   piece beside its side wall the distance is the closest approach to its axis, on a piece
//!   over or under its disc the vertical gap; beside its rim (a quartic in general) the
//!   convex squared distance is minimised by bisection of its derivative to rounding.
//! - **Inside**: minus the greatest depth reached. The depth is min(z − z_min, z_max − z, the
//!   horizontal distance to the footprint's boundary); for a prism every term is convex in s,
//!   for a cylinder concave or linear. A maximum of a minimum of such functions lies at an end,
//!   where two of them are equal, where one's formula changes, or (for a concave term) at its
//!   own maximum; all of these are roots of quadratics, and the depth is evaluated at each.
//!   Edges farther from the segment than the depth can reach are left out.

use super::exact::{self, Location, Pt};
use super::{Obstacle, Shape, point_segment_distance, segment_segment_distance};
use crate::model::Point;

type P2 = [f64; 2];

/// α s² + β s + γ.
#[derive(Clone, Copy, Debug)]
struct Quad {
    a: f64,
    b: f64,
    c: f64,
}

impl Quad {
    const ZERO: Quad = Quad { a: 0.0, b: 0.0, c: 0.0 };

    /// (l0 + l1·s)².
    fn square(l0: f64, l1: f64) -> Quad {
        Quad { a: l1 * l1, b: 2.0 * l0 * l1, c: l0 * l0 }
    }

    /// |w + s·d|².
    fn norm2(w: P2, d: P2) -> Quad {
        Quad { a: d[0] * d[0] + d[1] * d[1], b: 2.0 * (w[0] * d[0] + w[1] * d[1]), c: w[0] * w[0] + w[1] * w[1] }
    }

    fn plus(self, o: Quad) -> Quad {
        Quad { a: self.a + o.a, b: self.b + o.b, c: self.c + o.c }
    }

    fn minus(self, o: Quad) -> Quad {
        Quad { a: self.a - o.a, b: self.b - o.b, c: self.c - o.c }
    }

    /// The real roots and the stationary point (a double root that rounding pushed into the
    /// complex plane lands there).
    fn roots_into(self, out: &mut Vec<f64>) {
        let Quad { a, b, c } = self;
        if a == 0.0 {
            if b != 0.0 {
                out.push(-c / b);
            }
            return;
        }
        out.push(-b / (2.0 * a));
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let q = -0.5 * (b + disc.sqrt().copysign(b));
            out.push(q / a);
            if q != 0.0 {
                out.push(c / q);
            }
        }
    }

    /// Where the quadratic is least on [lo, hi] (it is convex or linear there).
    fn argmin(self, lo: f64, hi: f64) -> f64 {
        if self.a > 0.0 {
            (-self.b / (2.0 * self.a)).clamp(lo, hi)
        } else if self.b > 0.0 {
            lo
        } else {
            hi
        }
    }
}

/// The segment in the obstacle's frame and the slab.
struct Line {
    a: Point,
    d: Point,
    z_lo: f64,
    z_hi: f64,
}

impl Line {
    fn at(&self, s: f64) -> Point {
        [self.a[0] + s * self.d[0], self.a[1] + s * self.d[1], self.a[2] + s * self.d[2]]
    }

    fn horizontal(&self, s: f64) -> P2 {
        [self.a[0] + s * self.d[0], self.a[1] + s * self.d[1]]
    }

    /// z(s) − z_lo = l0 + l1·s and z_hi − z(s).
    fn above_floor(&self) -> (f64, f64) {
        (self.a[2] - self.z_lo, self.d[2])
    }

    fn below_ceiling(&self) -> (f64, f64) {
        (self.z_hi - self.a[2], -self.d[2])
    }

    /// The vertical gap to the slab at s (0 inside it).
    fn gap(&self, s: f64) -> f64 {
        let z = self.a[2] + s * self.d[2];
        (self.z_lo - z).max(z - self.z_hi).max(0.0)
    }

    /// s where the altitude crosses the floor and the ceiling.
    fn slab_breaks(&self, out: &mut Vec<f64>) {
        if self.d[2] != 0.0 {
            out.push((self.z_lo - self.a[2]) / self.d[2]);
            out.push((self.z_hi - self.a[2]) / self.d[2]);
        }
    }

    /// The squared vertical gap as a quadratic, in the regime it has at s.
    fn gap_quad(&self, s: f64) -> Quad {
        let z = self.a[2] + s * self.d[2];
        if z < self.z_lo {
            let (l0, l1) = self.above_floor();
            Quad::square(l0, l1)
        } else if z > self.z_hi {
            let (l0, l1) = self.below_ceiling();
            Quad::square(l0, l1)
        } else {
            Quad::ZERO
        }
    }
}

/// The horizontal distance from L(s) to the edge [e0, e1] as pieces: where the foot of the
/// perpendicular passes the edge's ends, and the squared distance on each kind of piece.
struct EdgeTerm {
    e0: P2,
    e1: P2,
    /// The edge parameter of the foot of the perpendicular, t(s) = t0 + t1·s.
    t0: f64,
    t1: f64,
    to_e0: Quad,
    across: Quad,
    to_e1: Quad,
}

impl EdgeTerm {
    fn new(line: &Line, e0: P2, e1: P2) -> EdgeTerm {
        // The same terms (to the bit) whichever way the footprint lists the edge.
        let (e0, e1) = if (e0[0], e0[1]) <= (e1[0], e1[1]) { (e0, e1) } else { (e1, e0) };
        let (ah, dh) = ([line.a[0], line.a[1]], [line.d[0], line.d[1]]);
        let e = [e1[0] - e0[0], e1[1] - e0[1]];
        let len2 = e[0] * e[0] + e[1] * e[1];
        let w0 = [ah[0] - e0[0], ah[1] - e0[1]];
        let w1 = [ah[0] - e1[0], ah[1] - e1[1]];
        let len = len2.sqrt();
        let cross = |u: P2| (e[0] * u[1] - e[1] * u[0]) / len;
        EdgeTerm {
            e0,
            e1,
            t0: (w0[0] * e[0] + w0[1] * e[1]) / len2,
            t1: (dh[0] * e[0] + dh[1] * e[1]) / len2,
            to_e0: Quad::norm2(w0, dh),
            across: Quad::square(cross(w0), cross(dh)),
            to_e1: Quad::norm2(w1, dh),
        }
    }

    fn breaks(&self, out: &mut Vec<f64>) {
        if self.t1 != 0.0 {
            out.push(-self.t0 / self.t1);
            out.push((1.0 - self.t0) / self.t1);
        }
    }

    /// The squared distance as a quadratic, in the regime it has at s.
    fn quad(&self, s: f64) -> Quad {
        let t = self.t0 + self.t1 * s;
        if t <= 0.0 {
            self.to_e0
        } else if t >= 1.0 {
            self.to_e1
        } else {
            self.across
        }
    }

    fn distance(&self, line: &Line, s: f64) -> f64 {
        point_segment_distance(line.horizontal(s), self.e0, self.e1)
    }
}

/// The values of s in [0, 1] among `raw`, sorted, with 0 and 1.
fn knots(raw: &[f64]) -> Vec<f64> {
    let mut s: Vec<f64> = raw.iter().copied().filter(|s| s.is_finite() && *s > 0.0 && *s < 1.0).collect();
    s.push(0.0);
    s.push(1.0);
    s.sort_by(f64::total_cmp);
    s.dedup();
    s
}

impl Obstacle {
    /// The least signed distance (O1) from a UAV flying straight and at constant velocity from
    /// `a` (at `t0_s`) to `b` (at `t1_s`) to the obstacle, m: the distance from the segment to
    /// the solid when it stays out, minus the greatest depth it reaches when it enters.
    /// Computed in closed form on each piece of the obstacle's track (see [`Obstacle::
    /// segment_hits`]), not by sampling; it is negative exactly when `segment_hits(a, b, t0_s,
    /// t1_s, 0.0)` is true, and 0 when the segment touches the surface without entering.
    pub fn segment_min_signed_distance_m(&self, a: &Point, b: &Point, t0_s: f64, t1_s: f64) -> f64 {
        self.in_frame(a, b, t0_s, t1_s).iter().map(|(p, q)| self.static_segment_min(p, q)).fold(f64::INFINITY, f64::min)
    }

    /// [`Obstacle::segment_min_signed_distance_m`] in the obstacle's frame.
    fn static_segment_min(&self, a: &Point, b: &Point) -> f64 {
        let line = Line { a: *a, d: [b[0] - a[0], b[1] - a[1], b[2] - a[2]], z_lo: self.z_min_m, z_hi: self.z_max_m };
        if self.static_segment_hits(a, b, 0.0) {
            let depth = match &self.shape {
                Shape::Prism { footprint_m } => self.prism_depth(&line, footprint_m),
                Shape::Cylinder { centre_m, radius_m } => self.cylinder_depth(&line, *centre_m, *radius_m),
            };
            // The sign is the exact decision's, even where the depth rounds to nothing.
            return -depth.max(f64::MIN_POSITIVE);
        }
        let outside = match &self.shape {
            Shape::Prism { footprint_m } => {
                if self.touches(a, b, footprint_m) {
                    return 0.0;
                }
                prism_distance(&line, footprint_m)
            }
            Shape::Cylinder { centre_m, radius_m } => cylinder_distance(&line, *centre_m, *radius_m),
        };
        outside.max(0.0)
    }

    /// Whether the closed segment meets the closed prism of footprint `poly` (in its frame).
    fn touches(&self, a: &Point, b: &Point, poly: &[P2]) -> bool {
        match super::slab_part(a, b, self.z_min_m, self.z_max_m, false) {
            None => false,
            Some(super::Part::Point(x)) => exact::locate(&Pt::At(x), poly) != Location::Outside,
            Some(super::Part::Chord(c)) => exact::chord_meets(&c, poly),
        }
    }

    /// The greatest of `candidates` (s, an upper bound of the depth there) by the depth the
    /// obstacle gives L(s), taking the highest bounds first and stopping where no bound can
    /// beat the best depth found.
    fn deepest(&self, line: &Line, mut candidates: Vec<(f64, f64)>) -> f64 {
        candidates.retain(|(s, _)| (0.0..=1.0).contains(s));
        candidates.sort_by(|x, y| y.1.total_cmp(&x.1));
        let mut best = f64::NEG_INFINITY;
        for (s, bound) in candidates {
            if bound <= best {
                break;
            }
            best = best.max(-self.signed_in_frame(&line.at(s)));
        }
        best
    }

    fn prism_depth(&self, line: &Line, poly: &[P2]) -> f64 {
        let n = poly.len();
        let edges: Vec<EdgeTerm> = (0..n).map(|k| EdgeTerm::new(line, poly[k], poly[(k + 1) % n])).collect();
        // No point of the segment is deeper than half the slab, nor than the farther end's
        // distance to any one edge (each distance is convex along the segment).
        let bound = edges
            .iter()
            .map(|e| e.distance(line, 0.0).max(e.distance(line, 1.0)))
            .fold(0.5 * (line.z_hi - line.z_lo), f64::min);
        let (ah, bh) = (line.horizontal(0.0), line.horizontal(1.0));
        let near: Vec<&EdgeTerm> =
            edges.iter().filter(|e| segment_segment_distance(ah, bh, e.e0, e.e1) <= bound).collect();
        let (floor, ceiling) = (line.above_floor(), line.below_ceiling());
        let vertical = [Quad::square(floor.0, floor.1), Quad::square(ceiling.0, ceiling.1)];
        let unbounded = f64::INFINITY;
        let mut candidates = vec![(0.0, unbounded), (1.0, unbounded)];
        let mut roots = Vec::new();
        line.slab_breaks(&mut roots);
        if floor.1 != 0.0 {
            // Equidistant from floor and ceiling.
            roots.push((0.5 * (line.z_lo + line.z_hi) - line.a[2]) / line.d[2]);
        }
        for e in &near {
            e.breaks(&mut roots);
        }
        candidates.extend(roots.drain(..).map(|s| (s, unbounded)));
        for (i, e) in near.iter().enumerate() {
            let pieces = [e.to_e0, e.across, e.to_e1];
            for q in pieces {
                for v in vertical {
                    q.minus(v).roots_into(&mut roots);
                }
            }
            candidates.extend(roots.drain(..).map(|s| (s, e.distance(line, s))));
            for f in &near[i + 1..] {
                for q in pieces {
                    for r in [f.to_e0, f.across, f.to_e1] {
                        q.minus(r).roots_into(&mut roots);
                    }
                }
                candidates.extend(roots.drain(..).map(|s| (s, e.distance(line, s).min(f.distance(line, s)))));
            }
        }
        self.deepest(line, candidates)
    }

    fn cylinder_depth(&self, line: &Line, centre: P2, radius: f64) -> f64 {
        let w = [line.a[0] - centre[0], line.a[1] - centre[1]];
        let dh = [line.d[0], line.d[1]];
        let rho2 = Quad::norm2(w, dh);
        let mut roots = vec![0.0, 1.0];
        line.slab_breaks(&mut roots);
        if line.d[2] != 0.0 {
            roots.push((0.5 * (line.z_lo + line.z_hi) - line.a[2]) / line.d[2]);
        }
        if rho2.a > 0.0 {
            // Closest to the axis: the horizontal depth is greatest.
            roots.push(-rho2.b / (2.0 * rho2.a));
        }
        // r − ρ(s) equal to the height above the floor or below the ceiling: ρ² = (r − l)².
        for (l0, l1) in [line.above_floor(), line.below_ceiling()] {
            rho2.minus(Quad::square(radius - l0, -l1)).roots_into(&mut roots);
        }
        self.deepest(line, roots.into_iter().map(|s| (s, f64::INFINITY)).collect())
    }
}

/// The distance from a segment that does not meet the prism to the prism.
fn prism_distance(line: &Line, poly: &[P2]) -> f64 {
    let n = poly.len();
    let mut best = f64::INFINITY;
    for s in [0.0, 1.0] {
        if exact::locate(&Pt::At(line.horizontal(s)), poly) != Location::Outside {
            best = best.min(line.gap(s));
        }
    }
    let mut raw = Vec::new();
    for k in 0..n {
        let edge = EdgeTerm::new(line, poly[k], poly[(k + 1) % n]);
        raw.clear();
        edge.breaks(&mut raw);
        line.slab_breaks(&mut raw);
        let s = knots(&raw);
        let wall = |s: f64| edge.distance(line, s).hypot(line.gap(s));
        for w in s.windows(2) {
            let mid = 0.5 * (w[0] + w[1]);
            let at = edge.quad(mid).plus(line.gap_quad(mid)).argmin(w[0], w[1]);
            best = best.min(wall(at));
        }
        best = best.min(wall(0.0)).min(wall(1.0));
    }
    best
}

/// The distance from a segment that does not enter the cylinder to it.
fn cylinder_distance(line: &Line, centre: P2, radius: f64) -> f64 {
    let w = [line.a[0] - centre[0], line.a[1] - centre[1]];
    let dh = [line.d[0], line.d[1]];
    let rho2 = Quad::norm2(w, dh);
    let rho = |s: f64| {
        let p = line.horizontal(s);
        (p[0] - centre[0]).hypot(p[1] - centre[1])
    };
    let dist = |s: f64| (rho(s) - radius).max(0.0).hypot(line.gap(s));
    let mut raw = Vec::new();
    line.slab_breaks(&mut raw);
    rho2.minus(Quad { a: 0.0, b: 0.0, c: radius * radius }).roots_into(&mut raw);
    let s = knots(&raw);
    let mut best = dist(0.0).min(dist(1.0));
    for win in s.windows(2) {
        let (lo, hi) = (win[0], win[1]);
        let mid = 0.5 * (lo + hi);
        if rho(mid) <= radius {
            // Over or under the disc: the gap is linear here, least at an end.
            best = best.min(dist(lo)).min(dist(hi));
            continue;
        }
        let gap = line.gap_quad(mid);
        let at = if gap.a == 0.0 && gap.b == 0.0 && gap.c == 0.0 {
            // Beside the side wall: closest to the axis.
            rho2.argmin(lo, hi)
        } else {
            // Beside the rim: (ρ − r)² + gap², convex, least where its derivative changes sign.
            let slope = |s: f64| {
                let p = line.horizontal(s);
                let r = rho(s);
                let d_rho = ((p[0] - centre[0]) * dh[0] + (p[1] - centre[1]) * dh[1]) / r;
                let z = line.a[2] + s * line.d[2];
                let (g, d_g) = if z < line.z_lo { (line.z_lo - z, -line.d[2]) } else { (z - line.z_hi, line.d[2]) };
                (r - radius) * d_rho + g * d_g
            };
            bisect_slope(slope, lo, hi)
        };
        best = best.min(dist(at));
    }
    best
}

/// Where a convex function with derivative `slope` is least on [lo, hi]: bisection to rounding.
fn bisect_slope(slope: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    if slope(lo) >= 0.0 {
        return lo;
    }
    if slope(hi) <= 0.0 {
        return hi;
    }
    let (mut lo, mut hi) = (lo, hi);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if slope(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::track::{Track, Waypoint};
    use rand::{RngExt, SeedableRng};

    fn prism(footprint_m: Vec<P2>, z_min_m: f64, z_max_m: f64) -> Obstacle {
        Obstacle { name: "p".into(), shape: Shape::Prism { footprint_m }, z_min_m, z_max_m, track: None }
    }

    fn square() -> Obstacle {
        prism(vec![[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]], 0.0, 300.0)
    }

    /// [0, 200]² less [100, 200]², between 100 m and 300 m.
    fn ell() -> Obstacle {
        prism(
            vec![[0.0, 0.0], [200.0, 0.0], [200.0, 100.0], [100.0, 100.0], [100.0, 200.0], [0.0, 200.0]],
            100.0,
            300.0,
        )
    }

    fn tower() -> Obstacle {
        Obstacle {
            name: "t".into(),
            shape: Shape::Cylinder { centre_m: [0.0, 0.0], radius_m: 50.0 },
            z_min_m: 0.0,
            z_max_m: 400.0,
            track: None,
        }
    }

    fn reversed(o: &Obstacle) -> Obstacle {
        let mut r = o.clone();
        if let Shape::Prism { footprint_m } = &mut r.shape {
            footprint_m.reverse();
        }
        r
    }

    fn min(o: &Obstacle, a: Point, b: Point) -> f64 {
        o.segment_min_signed_distance_m(&a, &b, 0.0, 1.0)
    }

    #[test]
    fn least_signed_distances_by_hand() {
        let close = |x: f64, want: f64| (x - want).abs() < 1e-9;
        for s in [square(), reversed(&square())] {
            // Over the top by 40 m; beside a wall by 30 m; past the vertical edge at (100, 100)
            // along x + y = 230, which passes it at 30/√2.
            assert!(close(min(&s, [50.0, 50.0, 340.0], [150.0, 50.0, 340.0]), 40.0));
            assert!(close(min(&s, [130.0, -50.0, 100.0], [130.0, 150.0, 100.0]), 30.0));
            assert!(close(min(&s, [110.0, 120.0, 100.0], [130.0, 100.0, 100.0]), 30.0 / 2f64.sqrt()));
            // Past the top edge at x = 100: 30 m out and 40 m up at the closest, 50 m.
            assert!(close(min(&s, [130.0, -50.0, 340.0], [130.0, 150.0, 340.0]), 50.0));
            // Through the middle at 150 m: 50 m deep at the centre; near the top, 10 m.
            assert!(close(min(&s, [-50.0, 50.0, 150.0], [150.0, 50.0, 150.0]), -50.0));
            assert!(close(min(&s, [-50.0, 50.0, 290.0], [150.0, 50.0, 290.0]), -10.0));
            // Descending through the top over the centre to 280 m: 20 m deep at the end.
            assert!(close(min(&s, [50.0, 50.0, 350.0], [50.0, 50.0, 280.0]), -20.0));
            // Along the wall y = 0: on the surface, exactly 0.
            assert_eq!(min(&s, [-50.0, 0.0, 100.0], [150.0, 0.0, 100.0]), 0.0);
        }
        for l in [ell(), reversed(&ell())] {
            // Along the diagonal (t, t) from the notch: inside for t < 100, where the depth is
            // min(t, √2·(100 − t)) (the walls x = 0 and y = 0, and the reflex vertex). To
            // (70, 70) it is deepest at the end, 30√2 m; on to the origin, where
            // t = √2·(100 − t), at t = 100·(2 − √2).
            assert!(close(min(&l, [150.0, 150.0, 200.0], [70.0, 70.0, 200.0]), -30.0 * 2f64.sqrt()));
            assert!(close(min(&l, [150.0, 150.0, 200.0], [0.0, 0.0, 200.0]), -100.0 * (2.0 - 2f64.sqrt())));
            // Through the notch only: 50/√2 m from the reflex vertex at the closest.
            assert!(close(min(&l, [150.0, 250.0, 200.0], [250.0, 150.0, 200.0]), 50.0 * 2f64.sqrt()));
        }
        let t = tower();
        // 30 m off the axis: 20 m deep; 80 m off: 30 m clear; over the disc by 30 m; beside the
        // rim, 30 m out and 40 m up: 50 m; climbing out through the top on the axis: 50 m deep
        // at 350 m (50 m from the side wall and from the top).
        assert!(close(min(&t, [-100.0, 30.0, 200.0], [100.0, 30.0, 200.0]), -20.0));
        assert!(close(min(&t, [-100.0, 80.0, 200.0], [100.0, 80.0, 200.0]), 30.0));
        assert!(close(min(&t, [-100.0, 0.0, 430.0], [100.0, 0.0, 430.0]), 30.0));
        assert!(close(min(&t, [80.0, -100.0, 440.0], [80.0, 100.0, 440.0]), 50.0));
        assert!(close(min(&t, [0.0, 0.0, 350.0], [0.0, 0.0, 450.0]), -50.0));
        // Towards the rim along the line through it at 45°: from (100, 0, 450) to (50, 0, 400),
        // the rim point itself; stopping 10√2 m short of it.
        assert!(close(min(&t, [100.0, 0.0, 450.0], [60.0, 0.0, 410.0]), 10.0 * 2f64.sqrt()));
        // A cylinder crossing a hovering UAV at 100 m/s: swept through the axis over [0, 10] s;
        // over [0, 4.4] s its surface stops 10 m short.
        let m = Obstacle {
            track: Some(Track::Velocity { start_m: [-500.0, 0.0, 0.0], velocity_mps: [100.0, 0.0, 0.0] }),
            ..tower()
        };
        let p = [0.0, 0.0, 200.0];
        assert!(close(m.segment_min_signed_distance_m(&p, &p, 0.0, 10.0), -50.0));
        assert!(close(m.segment_min_signed_distance_m(&p, &p, 0.0, 4.4), 10.0));
        // A zero-length window: the signed distance at that instant.
        assert!(close(m.segment_min_signed_distance_m(&p, &p, 3.0, 3.0), 150.0));
    }

    /// Random segments against each shape, stationary and moving: the closed form is never
    /// above the densely sampled minimum, and is within half a sample's spacing below it (the
    /// signed distance is 1-Lipschitz); it is negative exactly when the segment enters.
    #[test]
    fn the_least_signed_distance_agrees_with_dense_sampling_and_with_the_exact_test() {
        let mut rng = crate::rng::UmbraRng::seed_from_u64(11);
        let moving_ell = Obstacle {
            track: Some(Track::Waypoints(vec![
                Waypoint { t_s: 0.0, position_m: [0.0, 0.0, 0.0] },
                Waypoint { t_s: 0.4, position_m: [60.0, 20.0, 0.0] },
                Waypoint { t_s: 1.0, position_m: [-40.0, 80.0, 30.0] },
            ])),
            ..ell()
        };
        let moving_tower = Obstacle {
            track: Some(Track::Velocity { start_m: [-100.0, 0.0, 0.0], velocity_mps: [200.0, 50.0, -40.0] }),
            ..tower()
        };
        let shapes = [square(), ell(), reversed(&ell()), tower(), moving_ell, moving_tower];
        const SAMPLES: usize = 2000;
        let (mut inside, mut outside) = (0, 0);
        for o in &shapes {
            for _ in 0..250 {
                let mut p = || {
                    [rng.random_range(-100.0..300.0), rng.random_range(-100.0..300.0), rng.random_range(50.0..450.0)]
                };
                let (a, b) = (p(), p());
                let exact = o.segment_min_signed_distance_m(&a, &b, 0.0, 1.0);
                let (mut sampled, mut spacing) = (f64::INFINITY, 0.0f64);
                let mut last: Option<Point> = None;
                for k in 0..=SAMPLES {
                    let s = k as f64 / SAMPLES as f64;
                    let x = [0, 1, 2].map(|i| a[i] + s * (b[i] - a[i]));
                    sampled = sampled.min(o.signed_distance_m(&x, s));
                    let off = o.offset_at(s);
                    let rel = [0, 1, 2].map(|i| x[i] - off[i]);
                    if let Some(l) = last {
                        spacing = spacing.max(crate::model::distance(&l, &rel));
                    }
                    last = Some(rel);
                }
                assert!(exact <= sampled + 1e-9, "{}: {a:?} → {b:?}: {exact} above sampled {sampled}", o.name);
                assert!(sampled - exact <= 0.5 * spacing + 1e-9, "{}: {a:?} → {b:?}: {exact} vs {sampled}", o.name);
                assert_eq!(exact < 0.0, o.segment_hits(&a, &b, 0.0, 1.0, 0.0), "{}: {a:?} → {b:?}: {exact}", o.name);
                if exact < 0.0 { inside += 1 } else { outside += 1 }
            }
        }
        assert!(inside > 300 && outside > 300, "{inside} entering, {outside} not");
    }
}
