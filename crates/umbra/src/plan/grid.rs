//! An exact nearest-neighbour index on a uniform 3-D grid.
//!
//! Tree vertices lie in a box known before growth starts (L steps of V_i·τ around the
//! root, inside the altitude band), and consecutive vertices are one step apart, so a
//! dense grid with cells of about one step is both simple and fast. It is exact: a query
//! visits shells of cells outwards until no unvisited cell can hold a closer point. Ties
//! go to the smaller id, so results never depend on insertion details.
//!
//! Why not kiddo: its incremental k-d tree refuses inserts once more than a bucket's
//! worth of points share one coordinate, which quantised altitudes (z on a W_i·τ lattice)
//! do all the time.

use super::ops::{NoOps, Ops};
use crate::model::{Point, distance_sq};

const NONE: u32 = u32::MAX;

/// A uniform grid of points with exact nearest-point queries.
#[derive(Clone, Debug)]
pub struct GridIndex {
    origin: Point,
    inv_cell: f64,
    cell_m: f64,
    dims: [usize; 3],
    heads: Vec<u32>,
    next: Vec<u32>,
    points: Vec<Point>,
    ids: Vec<u32>,
}

impl GridIndex {
    /// An empty index over the box `lo ..= hi` with cubic cells of about `cell_m` metres.
    ///
    /// Points outside the box are still found, but queries are fastest inside it.
    pub fn new(lo: Point, hi: Point, cell_m: f64) -> Self {
        let cell_m = if cell_m.is_finite() && cell_m > 0.0 { cell_m } else { 1.0 };
        let mut dims = [1usize; 3];
        for a in 0..3 {
            let span = (hi[a] - lo[a]).max(0.0);
            // At most 512 cells an axis: beyond that the grid costs more memory than it saves.
            dims[a] = ((span / cell_m).floor() as usize + 1).clamp(1, 512);
        }
        Self {
            origin: lo,
            inv_cell: 1.0 / cell_m,
            cell_m,
            dims,
            heads: vec![NONE; dims[0] * dims[1] * dims[2]],
            next: Vec::new(),
            points: Vec::new(),
            ids: Vec::new(),
        }
    }

    /// Number of points held.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the index holds no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    #[inline]
    fn cell_of(&self, p: &Point) -> [usize; 3] {
        let mut c = [0usize; 3];
        for a in 0..3 {
            let f = ((p[a] - self.origin[a]) * self.inv_cell).floor();
            c[a] = if f <= 0.0 { 0 } else { (f as usize).min(self.dims[a] - 1) };
        }
        c
    }

    #[inline]
    fn flat(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// Adds a point with a caller's id.
    pub fn insert(&mut self, id: u32, p: Point) {
        let cell = self.flat(self.cell_of(&p));
        let slot = self.points.len() as u32;
        self.points.push(p);
        self.ids.push(id);
        self.next.push(self.heads[cell]);
        self.heads[cell] = slot;
    }

    /// The id and squared distance of the point nearest `q` (smallest id on ties).
    pub fn nearest(&self, q: &Point) -> Option<(u32, f64)> {
        self.nearest_with(q, &mut NoOps)
    }

    /// [`GridIndex::nearest`], counting its operations into `ops`.
    pub fn nearest_with<O: Ops>(&self, q: &Point, ops: &mut O) -> Option<(u32, f64)> {
        if self.points.is_empty() {
            return None;
        }
        let c = self.cell_of(q);
        ops.fpo(9); // cell_of: a subtract, multiply and floor per axis
        let mut best = (f64::INFINITY, u32::MAX);
        let max_r = self.dims.iter().copied().max().unwrap_or(1);
        for r in 0..=max_r {
            self.visit_shell(c, r, q, &mut best, ops);
            // Distance from q to the nearest face of the visited block that has cells beyond it.
            let mut bound = f64::INFINITY;
            for a in 0..3 {
                if c[a] > r {
                    let face = self.origin[a] + (c[a] - r) as f64 * self.cell_m;
                    bound = bound.min(q[a] - face);
                    ops.fpo(4);
                }
                if c[a] + r + 1 < self.dims[a] {
                    let face = self.origin[a] + (c[a] + r + 1) as f64 * self.cell_m;
                    bound = bound.min(face - q[a]);
                    ops.fpo(4);
                }
            }
            ops.fpo(2);
            // Strict, so that an equally near point with a smaller id is still found.
            if bound == f64::INFINITY || best.0 < bound * bound {
                break;
            }
        }
        Some((best.1, best.0))
    }

    /// Visits every cell at Chebyshev distance exactly `r` from cell `c`.
    fn visit_shell<O: Ops>(&self, c: [usize; 3], r: usize, q: &Point, best: &mut (f64, u32), ops: &mut O) {
        let range = |a: usize| {
            let lo = c[a].saturating_sub(r);
            let hi = (c[a] + r).min(self.dims[a] - 1);
            (lo, hi)
        };
        let (x0, x1) = range(0);
        let (y0, y1) = range(1);
        let (z0, z1) = range(2);
        let on_shell = |v: usize, a: usize| v + r == c[a] || v == c[a] + r;
        for z in z0..=z1 {
            let zs = on_shell(z, 2);
            for y in y0..=y1 {
                if zs || on_shell(y, 1) {
                    for x in x0..=x1 {
                        self.visit_cell([x, y, z], q, best, ops);
                    }
                } else {
                    if c[0] >= r {
                        self.visit_cell([c[0] - r, y, z], q, best, ops);
                    }
                    if r > 0 && c[0] + r < self.dims[0] {
                        self.visit_cell([c[0] + r, y, z], q, best, ops);
                    }
                }
            }
        }
    }

    #[inline]
    fn visit_cell<O: Ops>(&self, cell: [usize; 3], q: &Point, best: &mut (f64, u32), ops: &mut O) {
        let mut slot = self.heads[self.flat(cell)];
        while slot != NONE {
            let s = slot as usize;
            let d2 = distance_sq(&self.points[s], q);
            ops.distance_eval();
            ops.fpo(9); // 3 subtract, 3 multiply, 2 add, 1 compare
            let id = self.ids[s];
            if d2 < best.0 || (d2 == best.0 && id < best.1) {
                *best = (d2, id);
            }
            slot = self.next[s];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::ChaCha8Rng;
    use rand::{RngExt, SeedableRng};

    fn brute(points: &[Point], q: &Point) -> (u32, f64) {
        let mut best = (u32::MAX, f64::INFINITY);
        for (i, p) in points.iter().enumerate() {
            let d = distance_sq(p, q);
            if d < best.1 {
                best = (i as u32, d);
            }
        }
        best
    }

    #[test]
    fn matches_brute_force_inside_and_outside_the_box() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for cell in [7.0, 30.0, 500.0] {
            let mut g = GridIndex::new([-450.0, -450.0, 250.0], [450.0, 450.0, 550.0], cell);
            let mut pts = Vec::new();
            assert!(g.nearest(&[0.0, 0.0, 0.0]).is_none());
            for i in 0..2000u32 {
                // Quantised altitudes, as trees produce, plus some points beyond the box.
                let p = [
                    rng.random_range(-600.0..600.0),
                    rng.random_range(-600.0..600.0),
                    250.0 + 10.0 * rng.random_range(0..40) as f64,
                ];
                g.insert(i, p);
                pts.push(p);
                let q =
                    [rng.random_range(-700.0..700.0), rng.random_range(-700.0..700.0), rng.random_range(100.0..700.0)];
                let (id, d2) = g.nearest(&q).unwrap();
                let (bid, bd2) = brute(&pts, &q);
                assert_eq!(d2, bd2, "cell {cell}, point {i}");
                assert_eq!(id, bid);
            }
        }
    }

    #[test]
    fn ties_go_to_the_smaller_id() {
        let mut g = GridIndex::new([0.0; 3], [100.0; 3], 10.0);
        g.insert(5, [10.0, 0.0, 0.0]);
        g.insert(2, [-10.0, 0.0, 0.0]);
        g.insert(9, [0.0, 10.0, 0.0]);
        assert_eq!(g.nearest(&[0.0, 0.0, 0.0]), Some((2, 100.0)));
    }
}
