//! Exact predicates for footprints: where a point lies, whether a segment meets a polygon's
//! boundary or enters its open interior.
//!
//! Every decision is a sign of an orientation determinant (`robust`'s adaptive `orient2d` and
//! `orient3d`, exact for any doubles) or a comparison of doubles, so a point on an edge or at a
//! vertex is on the boundary whatever the polygon's orientation or first vertex, and a
//! footprint and its reverse give the same answers. Distances are floating point; only their
//! signs come from here.
//!
//! A point is either a pair of doubles or the place where a 3-D segment crosses a level
//! ([`Pt::Level`]: where a segment enters an obstacle's slab through its top or bottom); such a
//! point's coordinates need not be doubles, and its predicates are still exact (an `orient2d`
//! in a vertical plane for a coordinate comparison, an `orient3d` for a side of an edge).

use std::cmp::Ordering;

use robust::{Coord, Coord3D, orient2d, orient3d};

use crate::model::Point;

type P2 = [f64; 2];

#[inline]
fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

#[inline]
fn coord(p: P2) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

#[inline]
fn coord3(p: P2, z: f64) -> Coord3D<f64> {
    Coord3D { x: p[0], y: p[1], z }
}

/// The exact sign of the orientation of (a, b, c): +1 when c is left of a → b, −1 right, 0 on
/// the line.
#[inline]
pub(crate) fn orient(a: P2, b: P2, c: P2) -> i8 {
    sign(orient2d(coord(a), coord(b), coord(c)))
}

/// Where a point lies with respect to a polygon.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    /// In the open interior.
    Inside,
    /// On an edge or at a vertex.
    Boundary,
    /// Outside the closed polygon.
    Outside,
}

/// A point of the horizontal plane, known exactly.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Pt {
    /// A pair of doubles.
    At(P2),
    /// Where the segment `a` → `b` crosses altitude `z`, strictly between their altitudes.
    Level { a: Point, b: Point, z: f64 },
}

impl Pt {
    /// The sign of (this point's coordinate `axis`) − `c`.
    fn cmp(&self, axis: usize, c: f64) -> Ordering {
        match *self {
            Pt::At(p) => p[axis].partial_cmp(&c).unwrap_or(Ordering::Equal),
            Pt::Level { a, b, z } => {
                // With s = (z − a_z)/(b_z − a_z), x − c = [(b_x − a_x)(z − a_z) + (b_z − a_z)(a_x − c)]
                // / (b_z − a_z), whose numerator is orient2d((a_x, a_z), (b_x, b_z), (c, z)).
                let o = orient2d(coord([a[axis], a[2]]), coord([b[axis], b[2]]), coord([c, z]));
                (sign(o) * sign(b[2] - a[2])).cmp(&0)
            }
        }
    }

    /// Whether this point is `v`.
    fn is(&self, v: P2) -> bool {
        self.cmp(0, v[0]) == Ordering::Equal && self.cmp(1, v[1]) == Ordering::Equal
    }

    /// The exact sign of orient2d(e0, e1, this point).
    fn side_of(&self, e0: P2, e1: P2) -> i8 {
        match *self {
            Pt::At(p) => orient(e0, e1, p),
            Pt::Level { a, b, z } => {
                // With E0, E1 the edge's ends lifted to z and X the crossing point,
                // det[E1 − E0, a − E0, b − E0] = det[E1 − E0, X − E0, b − a]
                //                              = (b_z − a_z)·orient2d(e0, e1, X).
                let a3 = Coord3D { x: a[0], y: a[1], z: a[2] };
                let b3 = Coord3D { x: b[0], y: b[1], z: b[2] };
                let o = orient3d(coord3(e1, z), a3, b3, coord3(e0, z));
                sign(o) * sign(b[2] - a[2])
            }
        }
    }

    /// The point rounded to doubles (for distances, never for decisions).
    pub(crate) fn approx(&self) -> P2 {
        match *self {
            Pt::At(p) => p,
            Pt::Level { a, b, z } => {
                let s = (z - a[2]) / (b[2] - a[2]);
                [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]
            }
        }
    }

    /// Whether this point, known to lie on the line through `e0` and `e1`, lies on the closed
    /// segment between them.
    fn within(&self, e0: P2, e1: P2) -> bool {
        (0..2).all(|axis| {
            let (x, y) = (self.cmp(axis, e0[axis]), self.cmp(axis, e1[axis]));
            x != y || x == Ordering::Equal
        })
    }
}

/// A piece of the directed line `from` → `to` (distinct points), from `p` to `q` (distinct,
/// in that order along it).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Chord {
    pub from: P2,
    pub to: P2,
    pub p: Pt,
    pub q: Pt,
}

impl Chord {
    /// The chord between two distinct pairs of doubles.
    pub(crate) fn between(p0: P2, p1: P2) -> Chord {
        Chord { from: p0, to: p1, p: Pt::At(p0), q: Pt::At(p1) }
    }

    /// The exact side of `v` with respect to the chord's line.
    fn side(&self, v: P2) -> i8 {
        orient(self.from, self.to, v)
    }

    /// Whether `v`, known to lie on the chord's line, lies on the closed chord.
    fn spans(&self, v: P2) -> bool {
        (0..2).all(|axis| {
            let (x, y) = (self.p.cmp(axis, v[axis]), self.q.cmp(axis, v[axis]));
            x != y || x == Ordering::Equal
        })
    }

    /// Whether the closed chord meets the closed edge [e0, e1].
    fn meets_edge(&self, e0: P2, e1: P2) -> bool {
        let (o0, o1) = (self.side(e0), self.side(e1));
        if o0 == 0 && o1 == 0 {
            // Collinear: they overlap iff an end of one lies on the other.
            return self.spans(e0) || self.spans(e1) || self.p.within(e0, e1) || self.q.within(e0, e1);
        }
        o0 * o1 <= 0 && self.p.side_of(e0, e1) * self.q.side_of(e0, e1) <= 0
    }
}

/// Where `p` lies with respect to `poly`: on an edge (exactly), else inside or outside by the
/// parity of the edges crossing the ray from `p` towards +x.
pub(crate) fn locate(p: &Pt, poly: &[P2]) -> Location {
    let n = poly.len();
    let mut inside = false;
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        let o = p.side_of(a, b);
        if o == 0 && p.within(a, b) {
            return Location::Boundary;
        }
        let (below_a, below_b) = (p.cmp(1, a[1]) == Ordering::Less, p.cmp(1, b[1]) == Ordering::Less);
        // The edge straddles p's level (half-open, so a vertex counts once); it crosses the ray
        // iff p is left of the edge directed upwards.
        if below_a != below_b && (o > 0) == (b[1] > a[1]) {
            inside = !inside;
        }
    }
    if inside { Location::Inside } else { Location::Outside }
}

/// The orientation of a simple polygon, exactly: +1 anticlockwise, −1 clockwise (the turn at
/// its lowest-leftmost vertex, which is convex). For a polygon that is not simple, the sign of
/// its area (+1 when that is 0).
pub(crate) fn orientation(poly: &[P2]) -> i8 {
    let n = poly.len();
    if n < 3 {
        return 1;
    }
    let k =
        (0..n).min_by(|&i, &j| poly[i][0].total_cmp(&poly[j][0]).then(poly[i][1].total_cmp(&poly[j][1]))).unwrap_or(0);
    let turn = orient(poly[(k + n - 1) % n], poly[k], poly[(k + 1) % n]);
    if turn != 0 {
        return turn;
    }
    let twice_area: f64 = (0..n).map(|i| poly[i][0] * poly[(i + 1) % n][1] - poly[(i + 1) % n][0] * poly[i][1]).sum();
    if twice_area < 0.0 { -1 } else { 1 }
}

/// Whether the chord meets the open interior of `poly` (a simple polygon, either orientation).
///
/// It does iff an end is inside, or it crosses an edge at a point inside both, or it leaves a
/// boundary point into the interior: an end lying inside an edge, towards the interior side;
/// or a vertex on it, along a direction inside the vertex's interior wedge. Any piece of the
/// chord inside the polygon ends at one of these (or at a crossing), so nothing else can.
pub(crate) fn chord_enters(chord: &Chord, poly: &[P2]) -> bool {
    chord_meets_open(chord, poly, Location::Inside)
}

/// Whether the chord meets the open exterior of `poly`: it leaves the closed polygon. The
/// exterior is the region on the other side of every edge, so the test is
/// [`chord_enters`]'s with the orientation reversed (a convex vertex's exterior wedge is
/// reflex, and the other way round).
pub(crate) fn chord_leaves(chord: &Chord, poly: &[P2]) -> bool {
    chord_meets_open(chord, poly, Location::Outside)
}

/// [`chord_enters`] (`region` [`Location::Inside`]) or [`chord_leaves`] ([`Location::Outside`]).
fn chord_meets_open(chord: &Chord, poly: &[P2], region: Location) -> bool {
    if locate(&chord.p, poly) == region || locate(&chord.q, poly) == region {
        return true;
    }
    let n = poly.len();
    // The region lies on the side sigma of every edge.
    let sigma = if region == Location::Outside { -orientation(poly) } else { orientation(poly) };
    for k in 0..n {
        let (e0, e1) = (poly[k], poly[(k + 1) % n]);
        let (o0, o1) = (chord.side(e0), chord.side(e1));
        let (op, oq) = (chord.p.side_of(e0, e1), chord.q.side_of(e0, e1));
        if o0 * o1 < 0 && op * oq < 0 {
            return true;
        }
        let strictly_inside = |x: &Pt| x.within(e0, e1) && !x.is(e0) && !x.is(e1);
        if (op == 0 && oq * sigma > 0 && strictly_inside(&chord.p))
            || (oq == 0 && op * sigma > 0 && strictly_inside(&chord.q))
        {
            return true;
        }
    }
    for k in 0..n {
        let v = poly[k];
        if chord.side(v) != 0 || !chord.spans(v) {
            continue;
        }
        // u, v, w in anticlockwise order about the region: near v it lies left of u → v and of v → w,
        // both (a convex or straight vertex) or either (a reflex one).
        let (mut u, mut w) = (poly[(k + n - 1) % n], poly[(k + 1) % n]);
        if sigma < 0 {
            std::mem::swap(&mut u, &mut w);
        }
        let convex = orient(u, v, w) >= 0;
        let into = |left_of_out: i8, left_of_in: i8| {
            if convex { left_of_out > 0 && left_of_in > 0 } else { left_of_out > 0 || left_of_in > 0 }
        };
        // With d = q − p and v on the chord's line, cross(w − v, d) = −side(w) and
        // cross(v − u, d) = side(u); towards p, d flips.
        let (su, sw) = (chord.side(u), chord.side(w));
        if (!chord.q.is(v) && into(-sw, su)) || (!chord.p.is(v) && into(sw, -su)) {
            return true;
        }
    }
    false
}

/// Whether the closed chord meets the closed polygon.
pub(crate) fn chord_meets(chord: &Chord, poly: &[P2]) -> bool {
    let n = poly.len();
    locate(&chord.p, poly) != Location::Outside
        || locate(&chord.q, poly) != Location::Outside
        || (0..n).any(|k| chord.meets_edge(poly[k], poly[(k + 1) % n]))
}

/// Whether the closed segments [p0, p1] and [a, b] meet, exactly.
pub fn segments_meet(p0: P2, p1: P2, a: P2, b: P2) -> bool {
    match (p0 == p1, a == b) {
        (true, true) => p0 == a,
        (true, false) => orient(a, b, p0) == 0 && Pt::At(p0).within(a, b),
        (false, true) => orient(p0, p1, a) == 0 && Pt::At(a).within(p0, p1),
        (false, false) => Chord::between(p0, p1).meets_edge(a, b),
    }
}

/// Whether the edges u → v and v → w, adjacent at v, overlap beyond v (they are collinear and
/// u and w lie on the same side of v).
pub(crate) fn folds_back(u: P2, v: P2, w: P2) -> bool {
    orient(u, v, w) == 0 && (0..2).all(|axis| u[axis].total_cmp(&v[axis]) == w[axis].total_cmp(&v[axis]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_level_crossing_is_judged_as_its_representable_point() {
        // a → b crosses z = 150 at s = 1/2, at (10, 20): every predicate agrees with At((10, 20)).
        let (a, b) = ([0.0, 10.0, 100.0], [20.0, 30.0, 200.0]);
        for (a, b) in [(a, b), (b, a)] {
            let x = Pt::Level { a, b, z: 150.0 };
            let exact = Pt::At([10.0, 20.0]);
            for c in [9.0, 10.0, 11.0, 19.0, 20.0, 21.0] {
                for axis in 0..2 {
                    assert_eq!(x.cmp(axis, c), exact.cmp(axis, c), "axis {axis} vs {c}");
                }
            }
            for (e0, e1) in [([0.0, 0.0], [20.0, 40.0]), ([0.0, 0.0], [40.0, 20.0]), ([0.0, 30.0], [30.0, 0.0])] {
                assert_eq!(x.side_of(e0, e1), exact.side_of(e0, e1), "{e0:?} → {e1:?}");
                assert_eq!(x.side_of(e1, e0), exact.side_of(e1, e0));
            }
            assert!(x.is([10.0, 20.0]) && !x.is([10.0, 20.000000000000004]));
        }
    }

    #[test]
    fn orientation_and_folds_by_hand() {
        let ccw = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let mut cw = ccw;
        cw.reverse();
        assert_eq!((orientation(&ccw), orientation(&cw)), (1, -1));
        assert!(folds_back([0.0, 0.0], [2.0, 0.0], [1.0, 0.0]));
        assert!(!folds_back([0.0, 0.0], [1.0, 0.0], [2.0, 0.0]));
        assert!(!folds_back([0.0, 0.0], [1.0, 0.0], [1.0, 1.0]));
    }
}
