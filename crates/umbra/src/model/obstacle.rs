//! Obstacles and no-fly zones: vertical prisms and cylinders, stationary or moving.
//!
//! An [`Obstacle`] is a vertical extrusion of a horizontal shape — a simple polygon (a prism) or
//! a disc (a cylinder) — between `z_min_m` and `z_max_m`, optionally translated over time by a
//! [`Track`] of offsets (piecewise linear). A no-fly zone is a prism from the ground up. The
//! constraint is that no UAV is ever strictly inside one (touching its surface is allowed):
//!
//! - at an instant, [`Obstacle::signed_distance_m`] ≥ 0, the Euclidean distance to the solid
//!   (negative inside: minus the depth);
//! - over a straight segment of (13), [`Obstacle::segment_hits`] decides exactly, not by sampling,
//!   whether the UAV enters it. The segment is split where the obstacle's track turns; on each
//!   piece both move linearly, so in the obstacle's frame the UAV flies a straight segment. Its
//!   part inside the altitude slab has exact ends (an end of the segment, or where it crosses
//!   the top or bottom), and that part's horizontal projection is tested against the polygon's
//!   open interior or the disc (closest approach to the centre);
//!   [`Obstacle::segment_min_signed_distance_m`] gives the least signed distance along it, in
//!   closed form;
//! - over a loiter circle flown for a while, [`Obstacle::ring_hits`] decides whether the annulus
//!   the chords sweep meets the obstacle at any time of the window.
//!
//! Whether a point is inside, on or outside a footprint, and whether a segment meets its
//! boundary or enters its interior, are decided by exact predicates (`exact`): signs of
//! orientation determinants computed exactly, so a point on an edge or a vertex is on the
//! surface whatever the footprint's orientation or first vertex. Distances are floating
//! point, their signs those of the exact decisions; a footprint and its reverse give the same
//! answers bit for bit. A cylinder's surface is decided in floating point.
//!
//! With a margin c > 0 the checks use the obstacle inflated by c horizontally (the planar
//! c-neighbourhood of its shape) and vertically (the slab widened by c): a set that contains the
//! Euclidean c-neighbourhood, so a margin check is conservative; with c = 0 it is exact.

mod clearance;
mod exact;

pub use exact::{Location, segments_meet};

use super::Point;
use super::track::{Track, pieces};
use exact::{Chord, Pt};

/// An obstacle's horizontal shape, at offset 0.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A simple polygon (no self-intersections), vertices in order (either orientation),
    /// closed implicitly.
    Prism {
        /// The vertices (x, y), m.
        footprint_m: Vec<[f64; 2]>,
    },
    /// A disc.
    Cylinder {
        /// The centre (x, y), m.
        centre_m: [f64; 2],
        /// The radius, m.
        radius_m: f64,
    },
}

/// A vertical prism or cylinder, stationary or moving. See the [module docs](self).
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Unique name.
    pub name: String,
    /// The horizontal shape at offset 0.
    pub shape: Shape,
    /// Bottom of the solid, m (at offset 0).
    pub z_min_m: f64,
    /// Top of the solid, m (at offset 0).
    pub z_max_m: f64,
    /// The offset by which the shape is translated at each time; `None`: stationary.
    pub track: Option<Track>,
}

#[inline]
fn sub2(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

#[inline]
fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Distance from `p` to the segment [a, b] in the plane: the same value (to the bit) whichever
/// way the segment is given, and 0 only on it.
pub(crate) fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (a, b) = if (a[0], a[1]) <= (b[0], b[1]) { (a, b) } else { (b, a) };
    let (ab, ap) = (sub2(b, a), sub2(p, a));
    let len2 = dot(ab, ab);
    let t = dot(ap, ab);
    if len2 == 0.0 || t <= 0.0 {
        ap[0].hypot(ap[1])
    } else if t >= len2 {
        let bp = sub2(p, b);
        bp[0].hypot(bp[1])
    } else {
        // The perpendicular distance from the exactly signed (adaptive) cross product.
        let cross = robust::orient2d(
            robust::Coord { x: a[0], y: a[1] },
            robust::Coord { x: b[0], y: b[1] },
            robust::Coord { x: p[0], y: p[1] },
        );
        cross.abs() / len2.sqrt()
    }
}

/// Distance between segments [p0, p1] and [a, b] in the plane: 0 exactly when they meet.
pub fn segment_segment_distance(p0: [f64; 2], p1: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    if segments_meet(p0, p1, a, b) {
        return 0.0;
    }
    point_segment_distance(p0, a, b)
        .min(point_segment_distance(p1, a, b))
        .min(point_segment_distance(a, p0, p1))
        .min(point_segment_distance(b, p0, p1))
}

/// Where `p` lies with respect to `poly`, exactly: inside, on an edge or vertex, or outside.
pub fn point_location(p: [f64; 2], poly: &[[f64; 2]]) -> Location {
    exact::locate(&Pt::At(p), poly)
}

/// Distance from `p` to the polygon's boundary.
fn boundary_distance(p: [f64; 2], poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    (0..n).map(|k| point_segment_distance(p, poly[k], poly[(k + 1) % n])).fold(f64::INFINITY, f64::min)
}

/// The magnitude `d` made negative, kept below 0 where it rounds to 0.
#[inline]
fn minus_depth(d: f64) -> f64 {
    -d.max(f64::MIN_POSITIVE)
}

/// Signed distance from `p` to the polygon: negative inside (minus the distance to the
/// boundary), exactly 0 on it, positive outside. The sign is [`point_location`]'s.
pub fn polygon_signed_distance(p: [f64; 2], poly: &[[f64; 2]]) -> f64 {
    match point_location(p, poly) {
        Location::Boundary => 0.0,
        Location::Inside => minus_depth(boundary_distance(p, poly)),
        Location::Outside => boundary_distance(p, poly),
    }
}

/// Whether the closed segment [p0, p1] meets the open interior of `poly` (a simple polygon,
/// either orientation), exactly: running along an edge or touching a vertex does not; a
/// crossing, a turn into the interior at a vertex or an end inside does.
pub fn segment_enters_polygon(p0: [f64; 2], p1: [f64; 2], poly: &[[f64; 2]]) -> bool {
    if p0 == p1 {
        return point_location(p0, poly) == Location::Inside;
    }
    exact::chord_enters(&Chord::between(p0, p1), poly)
}

/// Whether the closed segment [p0, p1] leaves the closed polygon `poly` (meets its open
/// exterior), exactly: running along an edge or touching a vertex from inside does not.
pub fn segment_leaves_polygon(p0: [f64; 2], p1: [f64; 2], poly: &[[f64; 2]]) -> bool {
    if p0 == p1 {
        return point_location(p0, poly) == Location::Outside;
    }
    exact::chord_leaves(&Chord::between(p0, p1), poly)
}

/// The signed distance (O1) from a point at altitude `z` to the extrusion of a shape between
/// `z_min` and `z_max`, from `h`, the point's horizontal signed distance to the shape (negative
/// inside): with v the vertical signed distance, max(h, v) when both are negative (minus the
/// depth), √(max(h, 0)² + max(v, 0)²) otherwise.
pub(crate) fn extrusion_signed(h: f64, z: f64, z_min: f64, z_max: f64) -> f64 {
    let v = (z_min - z).max(z - z_max);
    if h <= 0.0 && v <= 0.0 { h.max(v) } else { h.max(0.0).hypot(v.max(0.0)) }
}

/// Why a polygon is not simple ([`check_simple`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PolygonError {
    /// Fewer than three vertices.
    #[error("a polygon needs at least 3 vertices, got {vertices}")]
    TooFewVertices {
        /// Vertices given.
        vertices: usize,
    },
    /// Two consecutive vertices at the same point (a zero-length edge).
    #[error("vertices {first} and {second} coincide")]
    CoincidentVertices {
        /// The first vertex's index.
        first: usize,
        /// The next vertex's index.
        second: usize,
    },
    /// Two edges that cross or touch other than adjacent ones at their shared vertex.
    #[error("edges {first} and {second} cross or touch: the polygon is not simple")]
    EdgesMeet {
        /// The first edge's index (edge k runs from vertex k to vertex k + 1).
        first: usize,
        /// The second edge's index.
        second: usize,
    },
    /// Every vertex on one line.
    #[error("the polygon has zero area")]
    ZeroArea,
}

/// Whether a polygon is simple: at least three vertices, no zero-length edge, and no two edges
/// meeting except adjacent ones at their shared vertex, decided exactly; `Err` says what is
/// wrong.
pub fn check_simple(poly: &[[f64; 2]]) -> Result<(), PolygonError> {
    let n = poly.len();
    if n < 3 {
        return Err(PolygonError::TooFewVertices { vertices: n });
    }
    for k in 0..n {
        if poly[k] == poly[(k + 1) % n] {
            return Err(PolygonError::CoincidentVertices { first: k, second: (k + 1) % n });
        }
    }
    for i in 0..n {
        for j in i + 1..n {
            let (a0, a1) = (poly[i], poly[(i + 1) % n]);
            let (b0, b1) = (poly[j], poly[(j + 1) % n]);
            let bad = if j == i + 1 {
                // Adjacent edges share one vertex and must meet there only.
                exact::folds_back(a0, a1, b1)
            } else if i == 0 && j == n - 1 {
                exact::folds_back(b0, a0, a1)
            } else {
                segments_meet(a0, a1, b0, b1)
            };
            if bad {
                return Err(PolygonError::EdgesMeet { first: i, second: j });
            }
        }
    }
    if (2..n).all(|k| exact::orient(poly[0], poly[1], poly[k]) == 0) {
        return Err(PolygonError::ZeroArea);
    }
    Ok(())
}

/// The horizontal part of a segment that lies in an altitude slab.
#[derive(Clone, Copy, Debug)]
enum Part {
    /// The segment is vertical (or the part is one point): its horizontal position.
    Point([f64; 2]),
    /// From where the segment is first in the slab to where it last is.
    Chord(Chord),
}

impl Part {
    fn approx(&self) -> ([f64; 2], [f64; 2]) {
        match self {
            Part::Point(p) => (*p, *p),
            Part::Chord(c) => (c.p.approx(), c.q.approx()),
        }
    }

    fn enters(&self, poly: &[[f64; 2]]) -> bool {
        match self {
            Part::Point(p) => point_location(*p, poly) == Location::Inside,
            Part::Chord(c) => exact::chord_enters(c, poly),
        }
    }
}

/// The part of the segment `a` → `b` strictly inside the slab lo < z < hi (`open`) or in
/// lo ≤ z ≤ hi, with exact ends; `None` when there is none.
fn slab_part(a: &Point, b: &Point, lo: f64, hi: f64, open: bool) -> Option<Part> {
    let (ah, bh) = ([a[0], a[1]], [b[0], b[1]]);
    let (az, bz) = (a[2], b[2]);
    let within = |z: f64| if open { z > lo && z < hi } else { z >= lo && z <= hi };
    let chord =
        |p: Pt, q: Pt| Some(if ah == bh { Part::Point(ah) } else { Part::Chord(Chord { from: ah, to: bh, p, q }) });
    let level = |z: f64| Pt::Level { a: *a, b: *b, z };
    if az == bz {
        return if within(az) { chord(Pt::At(ah), Pt::At(bh)) } else { None };
    }
    // Ends as the segment is flown from the lower altitude to the higher.
    let (low, high) = if az < bz { (az, bz) } else { (bz, az) };
    if if open { high <= lo || low >= hi } else { high < lo || low > hi } {
        return None;
    }
    let (low_h, high_h) = if az < bz { (ah, bh) } else { (bh, ah) };
    if !open && (high == lo || low == hi) {
        return Some(Part::Point(if high == lo { high_h } else { low_h }));
    }
    let enter = if low >= lo { Pt::At(low_h) } else { level(lo) };
    let leave = if high <= hi { Pt::At(high_h) } else { level(hi) };
    if az < bz { chord(enter, leave) } else { chord(leave, enter) }
}

impl Obstacle {
    /// The offset of the shape at time `t_s` (0 when stationary).
    pub fn offset_at(&self, t_s: f64) -> Point {
        self.track.as_ref().map_or([0.0; 3], |t| t.at(t_s))
    }

    /// Whether the obstacle moves.
    pub fn is_moving(&self) -> bool {
        self.track.is_some()
    }

    /// The horizontal signed distance from `p` (in the obstacle's frame) to the shape: negative
    /// inside.
    fn horizontal_signed(&self, p: [f64; 2]) -> f64 {
        match &self.shape {
            Shape::Prism { footprint_m } => polygon_signed_distance(p, footprint_m),
            Shape::Cylinder { centre_m, radius_m } => (p[0] - centre_m[0]).hypot(p[1] - centre_m[1]) - radius_m,
        }
    }

    /// (O1) for `p` in the obstacle's frame.
    fn signed_in_frame(&self, p: &Point) -> f64 {
        extrusion_signed(self.horizontal_signed([p[0], p[1]]), p[2], self.z_min_m, self.z_max_m)
    }

    /// The signed Euclidean distance from `p` to the solid at time `t_s`, m: the distance to it
    /// outside, minus the depth inside, exactly 0 on a prism's surface. For an extrusion, with
    /// h the horizontal and v the vertical signed distance (negative inside), it is max(h, v)
    /// when both are negative and √(max(h, 0)² + max(v, 0)²) otherwise. (O1)
    pub fn signed_distance_m(&self, p: &Point, t_s: f64) -> f64 {
        let o = self.offset_at(t_s);
        self.signed_in_frame(&[p[0] - o[0], p[1] - o[1], p[2] - o[2]])
    }

    /// Whether `p` is strictly inside the solid at time `t_s`.
    pub fn contains(&self, p: &Point, t_s: f64) -> bool {
        self.signed_distance_m(p, t_s) < 0.0
    }

    /// The straight segments, in the obstacle's frame, that a UAV flying from `a` (at `t0_s`)
    /// to `b` (at `t1_s`) follows: one per linear piece of the obstacle's track.
    fn in_frame(&self, a: &Point, b: &Point, t0_s: f64, t1_s: f64) -> Vec<(Point, Point)> {
        let Some(track) = &self.track else { return vec![(*a, *b)] };
        if t1_s <= t0_s {
            let o = track.at(t0_s);
            let p = [a[0] - o[0], a[1] - o[1], a[2] - o[2]];
            return vec![(p, p)];
        }
        let times = pieces([track], t0_s, t1_s);
        let at = |t: f64| {
            let s = (t - t0_s) / (t1_s - t0_s);
            let o = track.at(t);
            [a[0] + s * (b[0] - a[0]) - o[0], a[1] + s * (b[1] - a[1]) - o[1], a[2] + s * (b[2] - a[2]) - o[2]]
        };
        times.windows(2).map(|w| (at(w[0]), at(w[1]))).collect()
    }

    /// Whether a UAV flying straight and at constant velocity from `a` (at `t0_s`) to `b` (at
    /// `t1_s`) is ever strictly inside the obstacle inflated by `margin_m`. Exact for margin 0
    /// (for a prism, in exact arithmetic). (O2)
    pub fn segment_hits(&self, a: &Point, b: &Point, t0_s: f64, t1_s: f64, margin_m: f64) -> bool {
        self.in_frame(a, b, t0_s, t1_s).iter().any(|(p, q)| self.static_segment_hits(p, q, margin_m))
    }

    /// [`Obstacle::segment_hits`] in the obstacle's frame, for a segment `a` → `b`.
    fn static_segment_hits(&self, a: &Point, b: &Point, c: f64) -> bool {
        let Some(part) = slab_part(a, b, self.z_min_m - c, self.z_max_m + c, true) else { return false };
        match &self.shape {
            Shape::Cylinder { centre_m, radius_m } => {
                let (p0, p1) = part.approx();
                point_segment_distance(*centre_m, p0, p1) < radius_m + c
            }
            Shape::Prism { footprint_m } => {
                let n = footprint_m.len();
                part.enters(footprint_m)
                    || (c > 0.0 && {
                        let (p0, p1) = part.approx();
                        (0..n).any(|k| segment_segment_distance(p0, p1, footprint_m[k], footprint_m[(k + 1) % n]) < c)
                    })
            }
        }
    }

    /// Whether the horizontal annulus r_in ≤ |x − centre| ≤ r_out at altitude `z_m` (the band
    /// a loiter circle's chords sweep) meets the obstacle inflated by `margin_m` at any time of
    /// [`t0_s`, `t1_s`]. Over each linear piece of the track the centre, seen from the
    /// obstacle, moves along a segment S; the distances from the annulus' centre to the swept
    /// shape then fill the interval [d_min, d_max], d_min the distance from S to the shape (0 if
    /// S meets it) and d_max the largest distance to it from an end of S, and the two meet iff
    /// d_min < r_out + c and d_max > r_in − c. (O3)
    #[allow(clippy::too_many_arguments)]
    pub fn ring_hits(
        &self,
        centre: [f64; 2],
        z_m: f64,
        r_in_m: f64,
        r_out_m: f64,
        t0_s: f64,
        t1_s: f64,
        margin_m: f64,
    ) -> bool {
        let c = margin_m;
        let offsets: Vec<Point> = match &self.track {
            None => vec![[0.0; 3]],
            Some(t) => t.polyline(t0_s, t1_s.max(t0_s)),
        };
        let piece = |oa: &Point, ob: &Point| -> bool {
            let (zl, zh) = (self.z_min_m + oa[2].min(ob[2]) - c, self.z_max_m + oa[2].max(ob[2]) + c);
            if !(z_m > zl && z_m < zh) {
                return false;
            }
            let ya = [centre[0] - oa[0], centre[1] - oa[1]];
            let yb = [centre[0] - ob[0], centre[1] - ob[1]];
            let (d_min, d_max) = match &self.shape {
                Shape::Cylinder { centre_m, radius_m } => {
                    let far = (ya[0] - centre_m[0])
                        .hypot(ya[1] - centre_m[1])
                        .max((yb[0] - centre_m[0]).hypot(yb[1] - centre_m[1]));
                    ((point_segment_distance(*centre_m, ya, yb) - radius_m).max(0.0), far + radius_m)
                }
                Shape::Prism { footprint_m } => {
                    let n = footprint_m.len();
                    let near = if segment_enters_polygon(ya, yb, footprint_m) {
                        0.0
                    } else {
                        (0..n)
                            .map(|k| segment_segment_distance(ya, yb, footprint_m[k], footprint_m[(k + 1) % n]))
                            .fold(f64::INFINITY, f64::min)
                    };
                    let far = footprint_m
                        .iter()
                        .map(|v| (ya[0] - v[0]).hypot(ya[1] - v[1]).max((yb[0] - v[0]).hypot(yb[1] - v[1])))
                        .fold(0.0, f64::max);
                    (near, far)
                }
            };
            d_min < r_out_m + c && d_max > r_in_m - c
        };
        if offsets.len() == 1 {
            return piece(&offsets[0], &offsets[0]);
        }
        offsets.windows(2).any(|w| piece(&w[0], &w[1]))
    }

    /// The horizontal bounding box of the shape at offset 0, [x_min, y_min, x_max, y_max].
    pub fn footprint_box(&self) -> [f64; 4] {
        match &self.shape {
            Shape::Cylinder { centre_m, radius_m } => {
                [centre_m[0] - radius_m, centre_m[1] - radius_m, centre_m[0] + radius_m, centre_m[1] + radius_m]
            }
            Shape::Prism { footprint_m } => {
                footprint_m.iter().fold([f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY], |b, v| {
                    [b[0].min(v[0]), b[1].min(v[1]), b[2].max(v[0]), b[3].max(v[1])]
                })
            }
        }
    }

    /// The horizontal signed distance from (x, y) to the shape at offset 0: negative inside.
    pub fn horizontal_distance_m(&self, p: [f64; 2]) -> f64 {
        self.horizontal_signed(p)
    }

    /// The horizontal distance from (x, y) to the outside of the shape at offset 0: 0 outside,
    /// the distance to the boundary inside.
    pub fn depth_below_m(&self, p: [f64; 2]) -> f64 {
        (-self.horizontal_signed(p)).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::track::Waypoint;

    fn square() -> Obstacle {
        Obstacle {
            name: "sq".into(),
            shape: Shape::Prism { footprint_m: vec![[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]] },
            z_min_m: 0.0,
            z_max_m: 300.0,
            track: None,
        }
    }

    /// An L-shaped (non-convex) prism: the unit square [0, 200]² less [100, 200]².
    fn ell() -> Obstacle {
        Obstacle {
            name: "ell".into(),
            shape: Shape::Prism {
                footprint_m: vec![
                    [0.0, 0.0],
                    [200.0, 0.0],
                    [200.0, 100.0],
                    [100.0, 100.0],
                    [100.0, 200.0],
                    [0.0, 200.0],
                ],
            },
            z_min_m: 100.0,
            z_max_m: 300.0,
            track: None,
        }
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

    #[test]
    fn signed_distances_by_hand() {
        let s = square();
        // Inside, 10 m from the nearest wall and 290 m below the top: −10.
        assert_eq!(s.signed_distance_m(&[10.0, 50.0, 10.0], 0.0), -10.0);
        // Above the top by 40 m, horizontally inside: 40.
        assert_eq!(s.signed_distance_m(&[50.0, 50.0, 340.0], 0.0), 40.0);
        // Beside a top edge: 30 m out, 40 m up: 50.
        assert!((s.signed_distance_m(&[130.0, 50.0, 340.0], 0.0) - 50.0).abs() < 1e-12);
        // Beside a vertical edge corner: (3, 4) from (100, 100): 5.
        assert!((s.signed_distance_m(&[103.0, 104.0, 100.0], 0.0) - 5.0).abs() < 1e-12);
        let t = tower();
        assert!((t.signed_distance_m(&[80.0, 0.0, 200.0], 0.0) - 30.0).abs() < 1e-12);
        assert!((t.signed_distance_m(&[20.0, 0.0, 390.0], 0.0) + 10.0).abs() < 1e-12);
        assert!(!t.contains(&[50.0, 0.0, 200.0], 0.0), "the surface is not inside");
    }

    /// Dense sampling of a segment: the minimum signed distance along it (a reference that
    /// shares nothing with the exact test but the point distance).
    fn sampled_min(o: &Obstacle, a: &Point, b: &Point, t0: f64, t1: f64) -> f64 {
        (0..=20_000)
            .map(|k| {
                let s = k as f64 / 20_000.0;
                let p = [0, 1, 2].map(|x| a[x] + s * (b[x] - a[x]));
                o.signed_distance_m(&p, t0 + s * (t1 - t0))
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn segments_against_prisms_and_cylinders_by_hand() {
        let l = ell();
        // Through the notch of the L at 200 m: outside all along (the notch is [100, 200]²).
        assert!(!l.segment_hits(&[150.0, 250.0, 200.0], &[250.0, 150.0, 200.0], 0.0, 1.0, 0.0));
        // Its chord across the arm: enters.
        assert!(l.segment_hits(&[50.0, 250.0, 200.0], &[50.0, -50.0, 200.0], 0.0, 1.0, 0.0));
        // The same chord above the top: clear; climbing through the top edge into the solid: hits.
        assert!(!l.segment_hits(&[50.0, 250.0, 310.0], &[50.0, -50.0, 301.0], 0.0, 1.0, 0.0));
        assert!(l.segment_hits(&[50.0, 250.0, 350.0], &[50.0, -50.0, 250.0], 0.0, 1.0, 0.0));
        // Grazing a wall (along x = 200 from outside) is not entering; with a 1 m margin it is.
        assert!(!l.segment_hits(&[200.0, -50.0, 200.0], &[200.0, 150.0, 200.0], 0.0, 1.0, 0.0));
        assert!(l.segment_hits(&[200.0, -50.0, 200.0], &[200.0, 150.0, 200.0], 0.0, 1.0, 1.0));
        // Passing under the slab (it starts at 100 m).
        assert!(!l.segment_hits(&[-50.0, 50.0, 99.0], &[250.0, 50.0, 99.0], 0.0, 1.0, 0.0));
        let t = tower();
        // Passing 49.9 m and 50.1 m from the axis.
        assert!(t.segment_hits(&[-100.0, 49.9, 200.0], &[100.0, 49.9, 200.0], 0.0, 1.0, 0.0));
        assert!(!t.segment_hits(&[-100.0, 50.1, 200.0], &[100.0, 50.1, 200.0], 0.0, 1.0, 0.0));
        assert!(t.segment_hits(&[-100.0, 50.1, 200.0], &[100.0, 50.1, 200.0], 0.0, 1.0, 0.2));
    }

    #[test]
    fn segment_tests_agree_with_dense_sampling_where_sampling_can_tell() {
        use rand::{RngExt, SeedableRng};
        let mut rng = crate::rng::UmbraRng::seed_from_u64(3);
        let moving = Obstacle {
            track: Some(Track::Waypoints(vec![
                Waypoint { t_s: 0.0, position_m: [0.0, 0.0, 0.0] },
                Waypoint { t_s: 0.4, position_m: [60.0, 20.0, 0.0] },
                Waypoint { t_s: 1.0, position_m: [-40.0, 80.0, 30.0] },
            ])),
            ..ell()
        };
        let shapes = [square(), ell(), tower(), moving];
        let (mut hits, mut misses) = (0, 0);
        for o in &shapes {
            for _ in 0..400 {
                let mut p = || {
                    [rng.random_range(-100.0..300.0), rng.random_range(-100.0..300.0), rng.random_range(50.0..450.0)]
                };
                let (a, b) = (p(), p());
                let exact = o.segment_hits(&a, &b, 0.0, 1.0, 0.0);
                let sampled = sampled_min(o, &a, &b, 0.0, 1.0);
                // Sampling finds a point inside: the segment enters. Sampling stays a metre or more
                // outside (its points are 2 cm apart or less): the segment does not.
                if sampled < -1e-9 {
                    assert!(exact, "{}: {a:?} → {b:?} dips to {sampled}", o.name);
                    hits += 1;
                } else if sampled > 1.0 {
                    assert!(!exact, "{}: {a:?} → {b:?} stays {sampled} out", o.name);
                    misses += 1;
                }
            }
        }
        assert!(hits > 100 && misses > 100, "{hits} hits, {misses} misses");
    }

    #[test]
    fn a_sampled_check_can_miss_what_the_exact_one_finds() {
        // Cutting the tower's edge between two samples 1 s apart at 30 m/s: both ends outside.
        let t = tower();
        let (a, b) = ([-15.0, 48.0, 200.0], [15.0, 48.0, 200.0]);
        assert!(t.signed_distance_m(&a, 0.0) > 0.0 && t.signed_distance_m(&b, 0.0) > 0.0);
        assert!(t.segment_hits(&a, &b, 0.0, 1.0, 0.0));
        // A cylinder moving across a hovering UAV's path: the UAV at x = 0 is swept over at t = 5.
        let m = Obstacle {
            track: Some(Track::Velocity { start_m: [-500.0, 0.0, 0.0], velocity_mps: [100.0, 0.0, 0.0] }),
            ..tower()
        };
        let p = [0.0, 0.0, 200.0];
        assert!(!m.contains(&p, 0.0) && !m.contains(&p, 10.0));
        assert!(m.segment_hits(&p, &p, 0.0, 10.0, 0.0));
        assert!(!m.segment_hits(&p, &p, 0.0, 4.4, 0.0));
    }

    #[test]
    fn rings_by_hand() {
        let t = tower();
        // A circle of radius 30 m around (200, 0): its distances span [170, 230]; the tower's
        // surface is 50 m from its axis, so the ring keeps 120 m.
        assert!(!t.ring_hits([200.0, 0.0], 200.0, 26.0, 30.0, 0.0, 15.0, 0.0));
        assert!(!t.ring_hits([200.0, 0.0], 200.0, 26.0, 30.0, 0.0, 15.0, 119.0));
        assert!(t.ring_hits([200.0, 0.0], 200.0, 26.0, 30.0, 0.0, 15.0, 121.0));
        // A circle around the tower, outside it: clear; one that cuts it: hits.
        assert!(!t.ring_hits([0.0, 0.0], 200.0, 56.0, 60.0, 0.0, 15.0, 0.0));
        assert!(t.ring_hits([0.0, 0.0], 200.0, 40.0, 60.0, 0.0, 15.0, 0.0));
        // Above it: clear.
        assert!(!t.ring_hits([60.0, 0.0], 450.0, 26.0, 30.0, 0.0, 15.0, 0.0));
        // A no-fly square inside a large circle: clear as long as the ring misses it.
        let s = square();
        assert!(!s.ring_hits([50.0, 50.0], 200.0, 80.0, 90.0, 0.0, 15.0, 0.0));
        assert!(s.ring_hits([50.0, 50.0], 200.0, 60.0, 90.0, 0.0, 15.0, 0.0));
        // Moving: the square passes over the circle's ring only after t = 10.
        let m = Obstacle {
            track: Some(Track::Velocity { start_m: [-400.0, 0.0, 0.0], velocity_mps: [20.0, 0.0, 0.0] }),
            ..square()
        };
        assert!(!m.ring_hits([300.0, 50.0], 200.0, 26.0, 30.0, 0.0, 10.0, 0.0));
        assert!(m.ring_hits([300.0, 50.0], 200.0, 26.0, 30.0, 0.0, 40.0, 0.0));
    }

    /// nofly's footprint (non-convex: a notch from the north), the L's, and a triangle, each
    /// as listed, reversed and started at every vertex.
    fn listings() -> Vec<Vec<[f64; 2]>> {
        let nofly = vec![[-220.0, -300.0], [220.0, -300.0], [220.0, 120.0], [0.0, 20.0], [-220.0, 120.0]];
        let ell = match ell().shape {
            Shape::Prism { footprint_m } => footprint_m,
            Shape::Cylinder { .. } => unreachable!(),
        };
        let triangle = vec![[0.0, 0.0], [30.0, 10.0], [0.0, 20.0]];
        let mut out = Vec::new();
        for poly in [nofly, ell, triangle] {
            for reversed in [false, true] {
                let mut p = poly.clone();
                if reversed {
                    p.reverse();
                }
                for k in 0..p.len() {
                    p.rotate_left(1);
                    out.push(p.clone());
                    let _ = k;
                }
            }
        }
        out
    }

    fn is_nofly(p: &[[f64; 2]]) -> bool {
        p.contains(&[220.0, -300.0])
    }

    fn is_ell(p: &[[f64; 2]]) -> bool {
        p.contains(&[100.0, 100.0])
    }

    #[test]
    fn points_on_edges_and_vertices_are_on_the_surface_in_every_listing() {
        for poly in listings().iter().filter(|p| is_nofly(p)) {
            // Along the south edge, at the positions a UAV at 30 m/s from x = −500 reaches, and
            // at values that are not multiples of anything.
            for x in (10..=24).map(|k| -500.0 + 30.0 * k as f64).chain([-219.9, 0.1, 1.0 / 3.0, 219.999_999_999_999_97])
            {
                assert_eq!(point_location([x, -300.0], poly), Location::Boundary, "{x} on {poly:?}");
                let d = polygon_signed_distance([x, -300.0], poly);
                assert!(d == 0.0 && d.is_sign_positive(), "{x}: {d:e} on {poly:?}");
            }
            // On the diagonal edge (220, 120)–(0, 20) and at every vertex.
            for p in [[110.0, 70.0], [55.0, 45.0], [11.0, 25.0]].iter().chain(poly.iter()) {
                assert_eq!(point_location(*p, poly), Location::Boundary, "{p:?}");
                assert_eq!(polygon_signed_distance(*p, poly), 0.0);
            }
            // Inside, 120 m below the notch's vertex; in the notch, 6600/√58400 m from its sides.
            assert_eq!(point_location([0.0, -100.0], poly), Location::Inside);
            assert_eq!(polygon_signed_distance([0.0, -100.0], poly), -120.0);
            assert_eq!(point_location([0.0, 50.0], poly), Location::Outside);
            assert!((polygon_signed_distance([0.0, 50.0], poly) - 6600.0 / 58_400f64.sqrt()).abs() < 1e-12);
            // Just off the south edge, either side.
            assert_eq!(point_location([0.0, -300.000_000_000_000_06], poly), Location::Outside);
            assert_eq!(point_location([0.0, -299.999_999_999_999_94], poly), Location::Inside);
            // The solid: on its wall, exactly 0 and not inside.
            let o = Obstacle {
                name: "nfz".into(),
                shape: Shape::Prism { footprint_m: poly.clone() },
                z_min_m: 0.0,
                z_max_m: 1000.0,
                track: None,
            };
            assert_eq!(o.signed_distance_m(&[-20.0, -300.0, 400.0], 0.0), 0.0);
            assert!(!o.contains(&[-20.0, -300.0, 400.0], 0.0));
        }
    }

    #[test]
    fn segments_along_edges_and_through_vertices_by_hand_in_every_listing() {
        // (from, to, enters the L's open interior)
        let ell_cases = [
            // Along an edge, within it and past its ends.
            ([0.0, 0.0], [200.0, 0.0], false),
            ([-50.0, 0.0], [100.0, 0.0], false),
            ([-50.0, 0.0], [250.0, 0.0], false),
            ([0.0, -10.0], [200.0, -10.0], false),
            // Touching the convex vertex (200, 0) from outside; through it into the interior;
            // starting there, inwards and outwards.
            ([250.0, 50.0], [150.0, -50.0], false),
            ([250.0, -50.0], [150.0, 50.0], true),
            ([200.0, 0.0], [150.0, 50.0], true),
            ([200.0, 0.0], [250.0, -50.0], false),
            // The reflex vertex (100, 100): reached from the notch, passed through into the
            // interior, along an edge up to it, and along an edge past it into the interior.
            ([150.0, 150.0], [100.0, 100.0], false),
            ([150.0, 150.0], [50.0, 50.0], true),
            ([100.0, 150.0], [100.0, 100.0], false),
            ([100.0, 150.0], [100.0, 50.0], true),
            ([200.0, 100.0], [100.0, 100.0], false),
            ([200.0, 100.0], [50.0, 100.0], true),
            // Through the notch, clear; across an arm; wholly inside; a point inside and on it.
            ([150.0, 250.0], [250.0, 150.0], false),
            ([50.0, 250.0], [50.0, -50.0], true),
            ([10.0, 10.0], [20.0, 20.0], true),
            ([10.0, 10.0], [10.0, 10.0], true),
            ([0.0, 0.0], [0.0, 0.0], false),
        ];
        let nofly_cases = [
            // The south edge ridden end to end and beyond; the notch's side, ridden; across the
            // notch's mouth, and across the notch 20 m lower: it is wider than 200 m at y = 100
            // (its sides are at x = ±176); the notch's vertex touched from the north; a dive
            // through it; along y = 20 through it.
            ([-500.0, -300.0], [4000.0, -300.0], false),
            ([220.0, 120.0], [0.0, 20.0], false),
            ([-220.0, 120.0], [220.0, 120.0], false),
            ([-100.0, 100.0], [100.0, 100.0], false),
            ([-200.0, 100.0], [200.0, 100.0], true),
            ([0.0, 100.0], [0.0, 20.0], false),
            ([0.0, 100.0], [0.0, 19.0], true),
            ([-30.0, 20.0], [30.0, 20.0], true),
        ];
        for poly in listings() {
            let cases: &[([f64; 2], [f64; 2], bool)] = if is_ell(&poly) {
                &ell_cases
            } else if is_nofly(&poly) {
                &nofly_cases
            } else {
                &[]
            };
            for &(p, q, want) in cases {
                assert_eq!(segment_enters_polygon(p, q, &poly), want, "{p:?} → {q:?} on {poly:?}");
                assert_eq!(segment_enters_polygon(q, p, &poly), want, "{q:?} → {p:?} on {poly:?}");
            }
        }
    }

    #[test]
    fn a_segment_through_a_slab_face_along_a_wall_plane_does_not_enter() {
        // The triangle's wall over the edge (0, 0)–(30, 10); a segment in that wall's plane
        // enters the slab through the top at s = 1/3, over (10, 10/3), a point no double is.
        for poly in listings().into_iter().filter(|p| p.contains(&[30.0, 10.0])) {
            let o = Obstacle {
                name: "tri".into(),
                shape: Shape::Prism { footprint_m: poly.clone() },
                z_min_m: 0.0,
                z_max_m: 100.0,
                track: None,
            };
            let (a, b) = ([0.0, 0.0, 150.0], [30.0, 10.0, 0.0]);
            assert!(!o.segment_hits(&a, &b, 0.0, 1.0, 0.0), "{poly:?}");
            assert!(!o.segment_hits(&b, &a, 0.0, 1.0, 0.0), "{poly:?}");
            assert_eq!(o.segment_min_signed_distance_m(&a, &b, 0.0, 1.0), 0.0);
            // Tilted a hair into the triangle it enters; a hair out it does not.
            let inward = [30.0, 10.000_000_000_001, 0.0];
            let outward = [30.0, 9.999_999_999_999, 0.0];
            assert!(o.segment_hits(&a, &inward, 0.0, 1.0, 0.0));
            assert!(!o.segment_hits(&a, &outward, 0.0, 1.0, 0.0));
            // Leaving the slab through the bottom, the same.
            let low = Obstacle { z_min_m: 50.0, ..o.clone() };
            assert!(!low.segment_hits(&[0.0, 0.0, 75.0], &[30.0, 10.0, 0.0], 0.0, 1.0, 0.0));
        }
    }

    #[test]
    fn simple_polygons_only() {
        assert!(check_simple(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]).is_ok());
        assert!(
            check_simple(match &ell().shape {
                Shape::Prism { footprint_m } => footprint_m,
                _ => unreachable!(),
            })
            .is_ok()
        );
        // A bow tie crosses itself: edge 0 ((0, 0)–(1, 1)) meets edge 2 ((1, 0)–(0, 1)).
        let e = check_simple(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]);
        assert_eq!(e, Err(PolygonError::EdgesMeet { first: 0, second: 2 }));
        assert_eq!(e.unwrap_err().to_string(), "edges 0 and 2 cross or touch: the polygon is not simple");
        // Two vertices, a repeated vertex, a flat polygon (its closing edge runs back over edge 0).
        let e = check_simple(&[[0.0, 0.0], [1.0, 0.0]]);
        assert_eq!(e, Err(PolygonError::TooFewVertices { vertices: 2 }));
        assert_eq!(e.unwrap_err().to_string(), "a polygon needs at least 3 vertices, got 2");
        let e = check_simple(&[[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]]);
        assert_eq!(e, Err(PolygonError::CoincidentVertices { first: 0, second: 1 }));
        assert_eq!(e.unwrap_err().to_string(), "vertices 0 and 1 coincide");
        assert_eq!(
            check_simple(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]),
            Err(PolygonError::EdgesMeet { first: 0, second: 2 })
        );
        assert_eq!(PolygonError::ZeroArea.to_string(), "the polygon has zero area");
        // A spike that doubles back along itself.
        assert!(check_simple(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]]).is_err());
        // Three collinear vertices in a row are still simple.
        assert!(check_simple(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]).is_ok());
        // Every listing of a simple polygon is simple; a listing of a bow tie never is.
        for poly in listings() {
            assert!(check_simple(&poly).is_ok(), "{poly:?}");
        }
        let mut bow = vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        for _ in 0..4 {
            bow.rotate_left(1);
            assert!(check_simple(&bow).is_err());
            bow.reverse();
            assert!(check_simple(&bow).is_err());
        }
        // A vertex touching another edge's interior (exactly, off the grid of its coordinates).
        assert!(check_simple(&[[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [1.5, 0.0], [0.0, 3.0]]).is_err());
        assert!(check_simple(&[[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [1.5, 1e-300], [0.0, 3.0]]).is_ok());
    }
}
