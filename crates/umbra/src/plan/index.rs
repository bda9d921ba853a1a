//! Nearest-vertex search for tree growth: kiddo's k-d tree, made total.
//!
//! kiddo's mutable k-d tree refuses an insert when a bucket overflows with points that all
//! share the coordinate it would split on, which altitudes on the W_i·τ lattice cause all the
//! time. Distances do not change under rotation, so the index stores every point (and takes
//! every query) in one fixed, generic rotated frame, in which the altitude levels are tilted
//! planes and no coordinate is shared. Any insert kiddo still refuses goes to an overflow list
//! that every query also scans, so every point is always found. Measured against a uniform
//! grid on Algorithm 1's trees, kiddo wins at every grid cell size (docs/performance.md): the
//! trees' vertices lie along a few chains, and a k-d tree adapts to that where a grid walks
//! empty cells.

use super::ops::{NoOps, Ops};
use crate::model::{Point, distance_sq};
use kiddo::{MutableKdTree, SquaredEuclidean};

/// A fixed rotation (Rz(0.7)·Ry(0.5)·Rx(0.3)), orthonormal to rounding.
fn rotate(p: &Point) -> Point {
    const R: [[f64; 3]; 3] = {
        // cos/sin of 0.3, 0.5 and 0.7 rad, written out (const fn cannot call cos).
        let (ca, sa) = (0.955_336_489_125_606, 0.295_520_206_661_339_6);
        let (cb, sb) = (0.877_582_561_890_372_8, 0.479_425_538_604_203);
        let (cc, sc) = (0.764_842_187_284_488_5, 0.644_217_687_237_691);
        [
            [cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa],
            [sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa],
            [-sb, cb * sa, cb * ca],
        ]
    };
    let mut out = [0.0; 3];
    for (o, row) in out.iter_mut().zip(&R) {
        *o = row[0] * p[0] + row[1] * p[1] + row[2] * p[2];
    }
    out
}

/// An incremental index of points with nearest-point queries.
#[derive(Debug, Default)]
pub struct NearestIndex {
    tree: MutableKdTree<f64, 3>,
    in_tree: usize,
    overflow: Vec<(Point, u32)>,
}

impl NearestIndex {
    /// An empty index.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of points held.
    pub fn len(&self) -> usize {
        self.in_tree + self.overflow.len()
    }

    /// Whether the index holds no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Points kiddo refused, held in the overflow list.
    pub fn overflow(&self) -> usize {
        self.overflow.len()
    }

    /// Adds a point with a caller's id.
    pub fn insert(&mut self, id: u32, p: Point) {
        if self.tree.add(&rotate(&p), id).is_ok() {
            self.in_tree += 1;
        } else {
            self.overflow.push((p, id));
        }
    }

    /// The id and squared distance of the point nearest `q` (distances in the rotated frame,
    /// equal to the true ones up to rounding); on equal distances the smaller id between the
    /// k-d tree's answer and the overflow list's.
    pub fn nearest(&self, q: &Point) -> Option<(u32, f64)> {
        self.nearest_with(q, &mut NoOps)
    }

    /// [`NearestIndex::nearest`], counting the overflow scan into `ops` (kiddo's own work
    /// is not instrumented; see [`super::ops`]).
    pub fn nearest_with<O: Ops>(&self, q: &Point, ops: &mut O) -> Option<(u32, f64)> {
        ops.query();
        let mut best: Option<(f64, u32)> = None;
        if self.in_tree > 0 {
            let nn = self.tree.query(&rotate(q)).nearest_one::<SquaredEuclidean<f64>>().execute();
            best = Some((nn.distance, nn.item));
        }
        for (p, id) in &self.overflow {
            let d2 = distance_sq(p, q);
            ops.distance_eval();
            ops.fpo(9);
            if best.is_none_or(|(b, bid)| d2 < b || (d2 == b && *id < bid)) {
                best = Some((d2, *id));
            }
        }
        best.map(|(d, id)| (id, d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::ChaCha8Rng;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn the_rotation_is_orthonormal() {
        let (x, y, z) = (rotate(&[1.0, 0.0, 0.0]), rotate(&[0.0, 1.0, 0.0]), rotate(&[0.0, 0.0, 1.0]));
        let dot = |a: &Point, b: &Point| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        for (a, b, want) in [(&x, &x, 1.0), (&y, &y, 1.0), (&z, &z, 1.0), (&x, &y, 0.0), (&x, &z, 0.0), (&y, &z, 0.0)] {
            assert!((dot(a, b) - want).abs() < 1e-15);
        }
    }

    #[test]
    fn matches_brute_force_on_an_altitude_lattice() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        // All points at one altitude: kiddo must refuse some inserts; nothing may be lost.
        for lattice in [true, false] {
            let mut idx = NearestIndex::new();
            let mut pts: Vec<Point> = Vec::new();
            assert!(idx.nearest(&[0.0; 3]).is_none());
            for i in 0..3000u32 {
                let z = if lattice { 400.0 } else { rng.random_range(200.0..600.0) };
                let p = [rng.random_range(-600.0..600.0), rng.random_range(-600.0..600.0), z];
                idx.insert(i, p);
                pts.push(p);
                let q =
                    [rng.random_range(-700.0..700.0), rng.random_range(-700.0..700.0), rng.random_range(100.0..700.0)];
                let (id, d2) = idx.nearest(&q).unwrap();
                let want = pts.iter().map(|p| distance_sq(p, &q)).fold(f64::INFINITY, f64::min);
                assert!((d2 - want).abs() <= 1e-9 * want, "point {i}");
                assert_eq!(distance_sq(&pts[id as usize], &q), want, "the nearest point itself");
            }
            assert_eq!(idx.len(), 3000);
            assert_eq!(idx.overflow(), 0, "the rotated frame leaves no shared coordinate");
        }
    }

    #[test]
    fn refused_inserts_are_still_found() {
        // Identical points share every coordinate in every frame: kiddo must refuse some.
        let mut idx = NearestIndex::new();
        for i in 0..200u32 {
            idx.insert(i, [5.0, 5.0, 5.0]);
        }
        idx.insert(200, [100.0, 0.0, 0.0]);
        assert!(idx.overflow() > 0);
        assert_eq!(idx.len(), 201);
        let (id, d2) = idx.nearest(&[5.0, 5.0, 6.0]).unwrap();
        assert!(id < 200 && (d2 - 1.0).abs() < 1e-9);
        assert_eq!(idx.nearest(&[99.0, 0.0, 0.0]).unwrap().0, 200);
    }
}
