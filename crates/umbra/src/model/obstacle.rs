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
//!   part inside the altitude slab is a closed-form interval of the segment's parameter, and that
//!   part's horizontal projection is tested against the polygon (crossings with every edge, then
//!   the interior between consecutive crossings) or the disc (closest approach to the centre);
//! - over a loiter circle flown for a while, [`Obstacle::ring_hits`] decides whether the annulus
//!   the chords sweep meets the obstacle at any time of the window.
//!
//! With a margin c > 0 the checks use the obstacle inflated by c horizontally (the planar
//! c-neighbourhood of its shape) and vertically (the slab widened by c): a set that contains the
//! Euclidean c-neighbourhood, so a margin check is conservative; with c = 0 it is exact.

use super::Point;
use super::track::{Track, pieces};

/// An obstacle's horizontal shape, at offset 0.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A simple polygon (no self-intersections), vertices in order, closed implicitly.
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
fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

#[inline]
fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

#[inline]
fn lerp2(a: [f64; 2], b: [f64; 2], s: f64) -> [f64; 2] {
    [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]
}

/// Distance from `p` to the segment [a, b] in the plane.
pub fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (ab, ap) = (sub2(b, a), sub2(p, a));
    let len = dot(ab, ab);
    let s = if len > 0.0 { (dot(ap, ab) / len).clamp(0.0, 1.0) } else { 0.0 };
    let d = sub2(p, lerp2(a, b, s));
    d[0].hypot(d[1])
}

/// The parameters s ∈ [0, 1] at which segment [p0, p1] meets segment [a, b] (one for a crossing
/// or a touch, two for a collinear overlap, none otherwise).
fn meets(p0: [f64; 2], p1: [f64; 2], a: [f64; 2], b: [f64; 2], out: &mut Vec<f64>) {
    let (r, e) = (sub2(p1, p0), sub2(b, a));
    let denom = cross(r, e);
    let w = sub2(a, p0);
    if denom != 0.0 {
        let s = cross(w, e) / denom;
        let u = cross(w, r) / denom;
        if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&u) {
            out.push(s);
        }
    } else if cross(w, r) == 0.0 {
        // Collinear: the overlap's ends, in p's parameter.
        let rr = dot(r, r);
        if rr > 0.0 {
            let (sa, sb) = (dot(w, r) / rr, dot(sub2(b, p0), r) / rr);
            let (lo, hi) = (sa.min(sb).max(0.0), sa.max(sb).min(1.0));
            if lo <= hi {
                out.push(lo);
                out.push(hi);
            }
        }
    }
}

/// Distance between segments [p0, p1] and [a, b] in the plane (0 when they meet).
pub fn segment_segment_distance(p0: [f64; 2], p1: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let mut hit = Vec::new();
    meets(p0, p1, a, b, &mut hit);
    if !hit.is_empty() {
        return 0.0;
    }
    point_segment_distance(p0, a, b)
        .min(point_segment_distance(p1, a, b))
        .min(point_segment_distance(a, p0, p1))
        .min(point_segment_distance(b, p0, p1))
}

/// Even-odd crossing test: whether `p` lies inside `poly` (points on the boundary may go either
/// way; callers that care use the distance to the boundary too).
fn crossing_inside(p: [f64; 2], poly: &[[f64; 2]]) -> bool {
    let mut inside = false;
    let n = poly.len();
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Distance from `p` to the polygon's boundary.
fn boundary_distance(p: [f64; 2], poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    (0..n).map(|k| point_segment_distance(p, poly[k], poly[(k + 1) % n])).fold(f64::INFINITY, f64::min)
}

/// Signed distance from `p` to the polygon: negative inside (minus the distance to the boundary).
pub fn polygon_signed_distance(p: [f64; 2], poly: &[[f64; 2]]) -> f64 {
    let d = boundary_distance(p, poly);
    if d > 0.0 && crossing_inside(p, poly) { -d } else { d }
}

/// Whether the closed segment [p0, p1] meets the open interior of `poly`: the segment is cut
/// where it meets the boundary, and each piece lies wholly inside or wholly outside, which its
/// midpoint tells.
pub fn segment_enters_polygon(p0: [f64; 2], p1: [f64; 2], poly: &[[f64; 2]]) -> bool {
    let n = poly.len();
    let mut s = vec![0.0, 1.0];
    for k in 0..n {
        meets(p0, p1, poly[k], poly[(k + 1) % n], &mut s);
    }
    s.sort_by(f64::total_cmp);
    s.dedup();
    if p0 == p1 {
        return polygon_signed_distance(p0, poly) < 0.0;
    }
    s.windows(2).any(|w| w[1] > w[0] && polygon_signed_distance(lerp2(p0, p1, 0.5 * (w[0] + w[1])), poly) < 0.0)
        || polygon_signed_distance(p0, poly) < 0.0
        || polygon_signed_distance(p1, poly) < 0.0
}

/// Whether a polygon is simple: at least three vertices, no zero-length edge, and no two edges
/// meeting except adjacent ones at their shared vertex; `Err` says what is wrong.
pub fn check_simple(poly: &[[f64; 2]]) -> Result<(), String> {
    let n = poly.len();
    if n < 3 {
        return Err(format!("a polygon needs at least 3 vertices, got {n}"));
    }
    for k in 0..n {
        if poly[k] == poly[(k + 1) % n] {
            return Err(format!("vertices {k} and {} coincide", (k + 1) % n));
        }
    }
    for i in 0..n {
        for j in i + 1..n {
            let (a0, a1) = (poly[i], poly[(i + 1) % n]);
            let (b0, b1) = (poly[j], poly[(j + 1) % n]);
            let mut hit = Vec::new();
            meets(a0, a1, b0, b1, &mut hit);
            hit.sort_by(f64::total_cmp);
            hit.dedup();
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            let bad = if adjacent {
                // Adjacent edges share one vertex and must meet there only.
                let shared = if j == i + 1 { 1.0 } else { 0.0 };
                hit.iter().any(|&s| s != shared)
            } else {
                !hit.is_empty()
            };
            if bad {
                return Err(format!("edges {i} and {j} cross or touch: the polygon is not simple"));
            }
        }
    }
    let area: f64 = (0..n).map(|k| cross(poly[k], poly[(k + 1) % n])).sum::<f64>() / 2.0;
    if area == 0.0 {
        return Err("the polygon has zero area".into());
    }
    Ok(())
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

    /// The signed Euclidean distance from `p` to the solid at time `t_s`, m: the distance to it
    /// outside, minus the depth inside. For an extrusion, with h the horizontal and v the
    /// vertical signed distance (negative inside), it is max(h, v) when both are negative and
    /// √(max(h, 0)² + max(v, 0)²) otherwise. (O1)
    pub fn signed_distance_m(&self, p: &Point, t_s: f64) -> f64 {
        let o = self.offset_at(t_s);
        let h = self.horizontal_signed([p[0] - o[0], p[1] - o[1]]);
        let z = p[2] - o[2];
        let v = (self.z_min_m - z).max(z - self.z_max_m);
        if h <= 0.0 && v <= 0.0 { h.max(v) } else { h.max(0.0).hypot(v.max(0.0)) }
    }

    /// Whether `p` is strictly inside the solid at time `t_s`.
    pub fn contains(&self, p: &Point, t_s: f64) -> bool {
        self.signed_distance_m(p, t_s) < 0.0
    }

    /// Whether a UAV flying straight and at constant velocity from `a` (at `t0_s`) to `b` (at
    /// `t1_s`) is ever strictly inside the obstacle inflated by `margin_m`. Exact for margin 0.
    /// (O2)
    pub fn segment_hits(&self, a: &Point, b: &Point, t0_s: f64, t1_s: f64, margin_m: f64) -> bool {
        let Some(track) = &self.track else { return self.static_segment_hits(a, b, margin_m) };
        if t1_s <= t0_s {
            let o = track.at(t0_s);
            let p = [a[0] - o[0], a[1] - o[1], a[2] - o[2]];
            return self.static_segment_hits(&p, &p, margin_m);
        }
        let times = pieces([track], t0_s, t1_s);
        let at = |t: f64| {
            let s = (t - t0_s) / (t1_s - t0_s);
            let o = track.at(t);
            [a[0] + s * (b[0] - a[0]) - o[0], a[1] + s * (b[1] - a[1]) - o[1], a[2] + s * (b[2] - a[2]) - o[2]]
        };
        times.windows(2).any(|w| self.static_segment_hits(&at(w[0]), &at(w[1]), margin_m))
    }

    /// [`Obstacle::segment_hits`] in the obstacle's frame, for a segment `a` → `b`.
    fn static_segment_hits(&self, a: &Point, b: &Point, c: f64) -> bool {
        let (lo, hi) = (self.z_min_m - c, self.z_max_m + c);
        let dz = b[2] - a[2];
        // The part of the segment strictly inside the slab: lo < z(s) < hi.
        let (s0, s1) = if dz == 0.0 {
            if a[2] > lo && a[2] < hi { (0.0, 1.0) } else { return false }
        } else {
            let (u, v) = ((lo - a[2]) / dz, (hi - a[2]) / dz);
            let (u, v) = (u.min(v), u.max(v));
            if v <= 0.0 || u >= 1.0 {
                return false;
            }
            (u.max(0.0), v.min(1.0))
        };
        let p0 = lerp2([a[0], a[1]], [b[0], b[1]], s0);
        let p1 = lerp2([a[0], a[1]], [b[0], b[1]], s1);
        match &self.shape {
            Shape::Cylinder { centre_m, radius_m } => point_segment_distance(*centre_m, p0, p1) < radius_m + c,
            Shape::Prism { footprint_m } => {
                let n = footprint_m.len();
                segment_enters_polygon(p0, p1, footprint_m)
                    || (c > 0.0
                        && (0..n)
                            .any(|k| segment_segment_distance(p0, p1, footprint_m[k], footprint_m[(k + 1) % n]) < c))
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
        // A bow tie crosses itself.
        assert!(check_simple(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]).is_err());
        // Two vertices, a repeated vertex, a flat polygon.
        assert!(check_simple(&[[0.0, 0.0], [1.0, 0.0]]).is_err());
        assert!(check_simple(&[[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]]).is_err());
        assert!(check_simple(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]).is_err());
        // A spike that doubles back along itself.
        assert!(check_simple(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]]).is_err());
        // Three collinear vertices in a row are still simple.
        assert!(check_simple(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]).is_ok());
    }
}
