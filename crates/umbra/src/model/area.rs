//! The operating area: where the team may fly at all.
//!
//! An [`OperatingArea`] is a keep-in solid: a simple polygon (the footprint) extruded between
//! `z_min_m` and `z_max_m`. The constraint is that no UAV is ever strictly outside it (its
//! surface is allowed). It is the complement of an obstacle, and every check is an obstacle
//! check turned inside out (O9):
//!
//! - at an instant, [`OperatingArea::signed_distance_m`] ≥ 0: the distance to the outside
//!   inside the area (the least of the horizontal distance to the footprint's boundary and
//!   the heights above the floor and below the ceiling), minus the distance to the area
//!   outside it. It is exactly minus the signed distance to the prism of the same footprint
//!   and band;
//! - over a straight segment of (13), [`OperatingArea::segment_leaves`] decides exactly (with
//!   margin 0) whether the UAV leaves: an end outside the band (altitude is linear along the
//!   segment), or a horizontal projection that meets the footprint's open exterior, decided by
//!   the same exact predicates as an obstacle's footprint. With a margin c the segment must
//!   keep c from the outside: its ends c inside the band and its projection inside the
//!   footprint, at least c from every edge. That is the area eroded by c, exactly;
//! - over a loiter circle, [`OperatingArea::ring_leaves`]: the footprint is simply connected,
//!   so a circle's band stays inside it iff the whole disc of the outer radius (plus the
//!   margin) does: the centre inside, at least that far from the boundary.
//!
//! The area is stationary. Planners keep it at slots and between them as they keep
//! obstacles; the evaluator counts a UAV outside it as an obstacle violation, named after the
//! area.

use super::Point;
use super::obstacle::{
    Location, extrusion_signed, point_location, polygon_signed_distance, segment_leaves_polygon,
    segment_segment_distance,
};

/// A keep-in prism. See the [module docs](self).
#[derive(Clone, Debug, PartialEq)]
pub struct OperatingArea {
    /// Its name in reports and exports.
    pub name: String,
    /// The footprint: a simple polygon, vertices (x, y) in metres in order (either
    /// orientation), closed implicitly.
    pub footprint_m: Vec<[f64; 2]>,
    /// The floor, m.
    pub z_min_m: f64,
    /// The ceiling, m.
    pub z_max_m: f64,
}

impl OperatingArea {
    /// The name an area has when the scenario gives none.
    pub const DEFAULT_NAME: &'static str = "operating area";

    /// The signed distance from `p` to the outside of the area, m: positive inside, 0 on its
    /// surface, minus the distance to the area outside it. (O9)
    pub fn signed_distance_m(&self, p: &Point) -> f64 {
        -extrusion_signed(polygon_signed_distance([p[0], p[1]], &self.footprint_m), p[2], self.z_min_m, self.z_max_m)
    }

    /// Whether `p` is strictly outside the area.
    pub fn excludes(&self, p: &Point) -> bool {
        self.signed_distance_m(p) < 0.0
    }

    /// Whether the band [z_min + c, z_max − c] misses altitude `z`.
    fn off_band(&self, z: f64, c: f64) -> bool {
        z < self.z_min_m + c || z > self.z_max_m - c
    }

    /// The least horizontal distance from the segment [a, b] to the footprint's boundary.
    fn boundary_distance(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        let f = &self.footprint_m;
        (0..f.len()).map(|k| segment_segment_distance(a, b, f[k], f[(k + 1) % f.len()])).fold(f64::INFINITY, f64::min)
    }

    /// Whether a straight segment from `a` to `b` comes closer than `margin_m` to the outside
    /// of the area (with margin 0: whether it is ever strictly outside), exactly for margin 0.
    /// (O9)
    pub fn segment_leaves(&self, a: &Point, b: &Point, margin_m: f64) -> bool {
        let c = margin_m.max(0.0);
        let (ha, hb) = ([a[0], a[1]], [b[0], b[1]]);
        self.off_band(a[2], c)
            || self.off_band(b[2], c)
            || segment_leaves_polygon(ha, hb, &self.footprint_m)
            || (c > 0.0 && self.boundary_distance(ha, hb) < c)
    }

    /// The least signed distance (O9) along the straight segment from `a` to `b`. When the
    /// segment stays inside, it is exact and in closed form: the least of the ends' heights
    /// above the floor and below the ceiling and the segment's distance to each edge. When it
    /// leaves, it is minus the greatest distance to the area among the ends and 63 evenly
    /// spaced points between them: exact for a convex footprint (the distance to a convex set
    /// is convex along a segment, so greatest at an end), else a bound on the depth from
    /// below; its sign is exact either way.
    pub fn segment_min_signed_distance_m(&self, a: &Point, b: &Point) -> f64 {
        if !self.segment_leaves(a, b, 0.0) {
            let heights = [a[2], b[2]].map(|z| (z - self.z_min_m).min(self.z_max_m - z));
            return heights[0].min(heights[1]).min(self.boundary_distance([a[0], a[1]], [b[0], b[1]]));
        }
        const STEPS: usize = 64;
        let depth = (0..=STEPS)
            .map(|k| {
                let s = k as f64 / STEPS as f64;
                -self.signed_distance_m(&[0, 1, 2].map(|x| a[x] + s * (b[x] - a[x])))
            })
            .fold(0.0, f64::max);
        // Outside somewhere (decided exactly), so strictly negative however shallow.
        -depth.max(f64::MIN_POSITIVE)
    }

    /// Whether the annulus r_in ≤ |x − centre| ≤ r_out at altitude `z_m` comes closer than
    /// `margin_m` to the outside: the altitude outside the band shrunk by the margin, or the
    /// disc of radius r_out + margin not inside the footprint. (O9)
    pub fn ring_leaves(&self, centre: [f64; 2], z_m: f64, r_out_m: f64, margin_m: f64) -> bool {
        let c = margin_m.max(0.0);
        let reach = r_out_m.max(0.0) + c;
        self.off_band(z_m, c)
            || match point_location(centre, &self.footprint_m) {
                Location::Outside => true,
                Location::Boundary => reach > 0.0,
                Location::Inside => -polygon_signed_distance(centre, &self.footprint_m) < reach,
            }
    }

    /// The footprint's bounding box, [x_min, y_min, x_max, y_max], m.
    pub fn footprint_box(&self) -> [f64; 4] {
        self.footprint_m.iter().fold([f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY], |b, p| {
            [b[0].min(p[0]), b[1].min(p[1]), b[2].max(p[0]), b[3].max(p[1])]
        })
    }

    /// The distance from `q` to the part of the area inside the altitude band
    /// [`band_min_m`, `band_max_m`]: the closest a UAV flying in both can come to `q`; `None`
    /// when the band misses the area's.
    pub fn distance_within_band_m(&self, q: &Point, band_min_m: f64, band_max_m: f64) -> Option<f64> {
        let (lo, hi) = (self.z_min_m.max(band_min_m), self.z_max_m.min(band_max_m));
        (lo <= hi)
            .then(|| extrusion_signed(polygon_signed_distance([q[0], q[1]], &self.footprint_m), q[2], lo, hi).max(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::obstacle::{Obstacle, Shape};

    /// An L-shaped area: the square [0, 100]² less its quarter [50, 100]², between 100 and 300 m.
    fn ell() -> OperatingArea {
        OperatingArea {
            name: "ell".into(),
            footprint_m: vec![[0.0, 0.0], [100.0, 0.0], [100.0, 50.0], [50.0, 50.0], [50.0, 100.0], [0.0, 100.0]],
            z_min_m: 100.0,
            z_max_m: 300.0,
        }
    }

    #[test]
    fn signed_distances_by_hand() {
        let a = ell();
        // Inside: 10 m from the west wall, 90 m above the floor.
        assert_eq!(a.signed_distance_m(&[10.0, 20.0, 190.0]), 10.0);
        // Nearer the ceiling: 5 m below it.
        assert_eq!(a.signed_distance_m(&[25.0, 25.0, 295.0]), 5.0);
        // On the floor, on a wall, at the reflex corner: 0.
        assert_eq!(a.signed_distance_m(&[25.0, 25.0, 100.0]), 0.0);
        assert_eq!(a.signed_distance_m(&[0.0, 30.0, 200.0]), 0.0);
        assert_eq!(a.signed_distance_m(&[50.0, 50.0, 200.0]), 0.0);
        // In the notch, 10 m from both inner walls.
        assert_eq!(a.signed_distance_m(&[60.0, 60.0, 200.0]), -10.0);
        // Outside beside and above: √(3² + 4²).
        assert!((a.signed_distance_m(&[-3.0, 50.0, 304.0]) + 5.0).abs() < 1e-12);
        // Minus the signed distance to the prism of the same footprint and band.
        let prism = Obstacle {
            name: "p".into(),
            shape: Shape::Prism { footprint_m: a.footprint_m.clone() },
            z_min_m: 100.0,
            z_max_m: 300.0,
            track: None,
        };
        for p in [[10.0, 20.0, 190.0], [60.0, 60.0, 200.0], [-3.0, 50.0, 304.0], [70.0, 10.0, 50.0]] {
            assert_eq!(a.signed_distance_m(&p), -prism.signed_distance_m(&p, 0.0));
        }
    }

    #[test]
    fn segments_that_cut_the_notch_leave_and_those_along_a_wall_do_not() {
        let a = ell();
        let z = 200.0;
        // Both ends inside, the chord crosses the notch: leaves (its ends alone would not say).
        assert!(a.segment_leaves(&[90.0, 30.0, z], &[30.0, 90.0, z], 0.0));
        assert!(a.segment_min_signed_distance_m(&[90.0, 30.0, z], &[30.0, 90.0, z]) < 0.0);
        // The same chord moved below the reflex corner stays inside.
        assert!(!a.segment_leaves(&[80.0, 10.0, z], &[10.0, 40.0, z], 0.0));
        // Along an inner wall, along the other one from the reflex vertex, and through the
        // vertex on x + y = 100 (touching it): inside.
        assert!(!a.segment_leaves(&[100.0, 50.0, z], &[50.0, 50.0, z], 0.0));
        assert!(!a.segment_leaves(&[50.0, 50.0, z], &[50.0, 100.0, z], 0.0));
        assert!(!a.segment_leaves(&[80.0, 20.0, z], &[20.0, 80.0, z], 0.0));
        // Turning out at the reflex corner: the chord through it beyond leaves.
        assert!(a.segment_leaves(&[40.0, 40.0, z], &[60.0, 60.0, z], 0.0));
        // Along the outer wall, and climbing to the ceiling: inside; above it: out.
        assert!(!a.segment_leaves(&[0.0, 0.0, 100.0], &[0.0, 100.0, 300.0], 0.0));
        assert!(a.segment_leaves(&[10.0, 10.0, 250.0], &[20.0, 20.0, 300.5], 0.0));
        // Reversing the footprint changes nothing.
        let mut r = a.clone();
        r.footprint_m.reverse();
        for (p, q) in [([90.0, 30.0], [30.0, 90.0]), ([80.0, 20.0], [20.0, 80.0]), ([40.0, 40.0], [60.0, 60.0])] {
            let (p, q) = ([p[0], p[1], z], [q[0], q[1], z]);
            assert_eq!(a.segment_leaves(&p, &q, 0.0), r.segment_leaves(&p, &q, 0.0));
        }
    }

    #[test]
    fn the_least_signed_distance_along_a_segment_by_hand_and_against_samples() {
        let a = ell();
        // From 10 m inside the south wall to 30 m inside, 20 m under the ceiling at one end.
        let d = a.segment_min_signed_distance_m(&[20.0, 10.0, 200.0], &[30.0, 30.0, 280.0]);
        assert_eq!(d, 10.0);
        // Along y = 45 under the inner wall: 5 m from it and from the reflex corner.
        assert_eq!(a.segment_min_signed_distance_m(&[10.0, 45.0, 200.0], &[90.0, 45.0, 200.0]), 5.0);
        // Cutting the notch along x + y = 120: deepest at (60, 60), 10 m out, a sample point.
        assert_eq!(a.segment_min_signed_distance_m(&[90.0, 30.0, 200.0], &[30.0, 90.0, 200.0]), -10.0);
        // Against dense samples: never above them, and within 1 mm of their least inside.
        let mut rng = 12345u64;
        let mut next = || {
            rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..500 {
            let p = [next() * 120.0 - 10.0, next() * 120.0 - 10.0, 90.0 + next() * 220.0];
            let q = [next() * 120.0 - 10.0, next() * 120.0 - 10.0, 90.0 + next() * 220.0];
            let exact = a.segment_min_signed_distance_m(&p, &q);
            let sampled = (0..=4000)
                .map(|k| {
                    let s = k as f64 / 4000.0;
                    a.signed_distance_m(&[0, 1, 2].map(|x| p[x] + s * (q[x] - p[x])))
                })
                .fold(f64::INFINITY, f64::min);
            assert_eq!(exact < 0.0, a.segment_leaves(&p, &q, 0.0));
            if exact >= 0.0 {
                assert!(exact <= sampled + 1e-9 && sampled - exact < 1e-3, "{p:?} {q:?}: {exact} vs {sampled}");
            } else if sampled < -1e-6 {
                assert!(exact >= sampled - 1e-9, "a depth beyond the samples' {exact} vs {sampled}");
            }
        }
    }

    #[test]
    fn margins_erode_the_area() {
        let a = ell();
        // 10 m from the west wall: clear with 10 m, not with 10.5 m.
        let (p, q) = ([10.0, 10.0, 200.0], [10.0, 40.0, 200.0]);
        assert!(!a.segment_leaves(&p, &q, 10.0));
        assert!(a.segment_leaves(&p, &q, 10.5));
        // 50 m above the floor: the band shrinks by the margin too.
        assert!(a.segment_leaves(&[20.0, 20.0, 150.0], &[30.0, 30.0, 200.0], 50.5));
        // A circle of radius 20 about (25, 25) at 200 m: 5 m to spare.
        assert!(!a.ring_leaves([25.0, 25.0], 200.0, 20.0, 5.0));
        assert!(a.ring_leaves([25.0, 25.0], 200.0, 20.0, 5.5));
        // About a point in the notch, or above the ceiling: out.
        assert!(a.ring_leaves([75.0, 75.0], 200.0, 1.0, 0.0));
        assert!(a.ring_leaves([25.0, 25.0], 301.0, 1.0, 0.0));
        // The west and south walls are 25 m from (25, 25): a 35 m circle crosses them.
        assert!(a.ring_leaves([25.0, 25.0], 200.0, 35.0, 0.0));
    }

    #[test]
    fn the_distance_within_a_band() {
        let a = ell();
        // A node on the ground under the notch, UAVs flying 150 to 400 m: the nearest point of
        // the area in that band is on an inner wall 10 m away, 150 m up.
        let d = a.distance_within_band_m(&[60.0, 60.0, 0.0], 150.0, 400.0).unwrap();
        assert!((d - (10.0f64.powi(2) + 150.0f64.powi(2)).sqrt()).abs() < 1e-9, "{d}");
        assert_eq!(a.distance_within_band_m(&[10.0, 10.0, 0.0], 350.0, 400.0), None);
    }
}
