//! Shortest horizontal routes around obstacles: visibility graphs over their footprints.
//!
//! A UAV that cannot fly over or under an obstacle must go around it. In the plane, the
//! shortest path between two points that avoids the open interiors of simple polygons is a
//! polyline whose bends are convex vertices of the polygons, each leg a segment that enters no
//! polygon: a shortest path in the *visibility graph* of those vertices (Lozano-Pérez and
//! Wesley, 1979). [`Routes`] builds that graph once and runs Dijkstra from a goal, so that the
//! distance from any point to the goal is the least, over the vertices the point sees, of the
//! leg to the vertex plus the vertex's distance ([`Routes::distance`]).
//!
//! - With a clearance c = 0 the distances are exact geodesic distances around the polygons
//!   (paths may touch their boundaries): a lower bound on the length of any path that keeps
//!   out of them, as the arrival bounds need ([`Routes::exact`]).
//! - With c > 0 each convex vertex is pushed out to the corner of the edges' offset lines, and
//!   a leg must keep c from every polygon: the routes keep room to turn, for guidance
//!   ([`Routes::guiding`]). A leg from the query point itself may come nearer, if it must (a UAV
//!   already flying within c of a wall still needs a way out).
//!
//! Cylinders enter as regular polygons: inscribed in the disc for exact bounds (a path that
//! avoids the disc avoids the polygon, so the bound stays a lower bound), circumscribed for
//! guidance.

use super::obstacle::{Obstacle, Shape, point_segment_distance, segment_enters_polygon, segment_segment_distance};
use std::f64::consts::TAU;

/// Sides of the regular polygon a cylinder enters as.
const CYLINDER_SIDES: usize = 24;

/// A polygon in the plane with its bounding box, for quick rejection.
#[derive(Clone, Debug, PartialEq)]
struct Polygon {
    vertices: Vec<[f64; 2]>,
    /// x_min, y_min, x_max, y_max.
    bbox: [f64; 4],
}

impl Polygon {
    fn new(vertices: Vec<[f64; 2]>) -> Self {
        let bbox =
            vertices.iter().fold([f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY], |b, v| {
                [b[0].min(v[0]), b[1].min(v[1]), b[2].max(v[0]), b[3].max(v[1])]
            });
        Self { vertices, bbox }
    }

    /// Whether the segment's bounding box, grown by `c`, misses the polygon's.
    fn far_from(&self, a: [f64; 2], b: [f64; 2], c: f64) -> bool {
        a[0].max(b[0]) + c < self.bbox[0]
            || a[0].min(b[0]) - c > self.bbox[2]
            || a[1].max(b[1]) + c < self.bbox[1]
            || a[1].min(b[1]) - c > self.bbox[3]
    }

    /// Whether segment [a, b] enters the open interior, or comes within `c` of the boundary
    /// (`c` > 0).
    fn blocks(&self, a: [f64; 2], b: [f64; 2], c: f64) -> bool {
        if self.far_from(a, b, c) {
            return false;
        }
        if segment_enters_polygon(a, b, &self.vertices) {
            return true;
        }
        let n = self.vertices.len();
        c > 0.0 && (0..n).any(|k| segment_segment_distance(a, b, self.vertices[k], self.vertices[(k + 1) % n]) < c)
    }
}

/// The footprint of `o` as a polygon (a cylinder's inscribed or circumscribed regular polygon).
fn footprint(o: &Obstacle, circumscribed: bool) -> Vec<[f64; 2]> {
    match &o.shape {
        Shape::Prism { footprint_m } => footprint_m.clone(),
        Shape::Cylinder { centre_m, radius_m } => {
            let r =
                if circumscribed { radius_m / (std::f64::consts::PI / CYLINDER_SIDES as f64).cos() } else { *radius_m };
            (0..CYLINDER_SIDES)
                .map(|k| {
                    let a = TAU * k as f64 / CYLINDER_SIDES as f64;
                    [centre_m[0] + r * a.cos(), centre_m[1] + r * a.sin()]
                })
                .collect()
        }
    }
}

/// Twice the signed area: positive when the vertices run anticlockwise.
fn signed_area2(poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    (0..n).map(|k| poly[k][0] * poly[(k + 1) % n][1] - poly[(k + 1) % n][0] * poly[k][1]).sum()
}

/// The convex vertices of `poly`, each pushed out by `c` to where the offset lines of its two
/// edges meet (at most 3c from the vertex, for sharp corners).
fn convex_corners(poly: &[[f64; 2]], c: f64) -> Vec<[f64; 2]> {
    let n = poly.len();
    let ccw = signed_area2(poly) > 0.0;
    let mut out = Vec::new();
    for k in 0..n {
        let (p, v, q) = (poly[(k + n - 1) % n], poly[k], poly[(k + 1) % n]);
        let (e1, e2) = ([v[0] - p[0], v[1] - p[1]], [q[0] - v[0], q[1] - v[1]]);
        let turn = e1[0] * e2[1] - e1[1] * e2[0];
        // A convex vertex turns the way the polygon runs.
        if (turn > 0.0) != ccw || turn == 0.0 {
            continue;
        }
        if c == 0.0 {
            out.push(v);
            continue;
        }
        // Outward unit normals of the two edges.
        let normal = |e: [f64; 2]| {
            let len = e[0].hypot(e[1]);
            if ccw { [e[1] / len, -e[0] / len] } else { [-e[1] / len, e[0] / len] }
        };
        let (n1, n2) = (normal(e1), normal(e2));
        let k = (c / (1.0 + n1[0] * n2[0] + n1[1] * n2[1])).min(3.0 * c);
        out.push([v[0] + k * (n1[0] + n2[0]), v[1] + k * (n1[1] + n2[1])]);
    }
    out
}

/// A visibility graph over some polygons, with every vertex's distance to one goal.
#[derive(Clone, Debug, PartialEq)]
pub struct Routes {
    polygons: Vec<Polygon>,
    /// Clearance a leg between vertices keeps from every polygon, m.
    clearance_m: f64,
    vertices: Vec<[f64; 2]>,
    /// Each vertex's shortest route length to the goal (∞: unreachable).
    to_goal: Vec<f64>,
    goal: [f64; 2],
}

impl Routes {
    /// Exact geodesic distances to `goal` around `polygons` (paths may touch them).
    pub fn exact(polygons: Vec<Vec<[f64; 2]>>, goal: [f64; 2]) -> Self {
        Self::build(polygons, goal, 0.0)
    }

    /// Guidance to `goal` around `polygons`, keeping `clearance_m` from them.
    pub fn guiding(polygons: Vec<Vec<[f64; 2]>>, goal: [f64; 2], clearance_m: f64) -> Self {
        Self::build(polygons, goal, clearance_m.max(0.0))
    }

    fn build(polygons: Vec<Vec<[f64; 2]>>, goal: [f64; 2], c: f64) -> Self {
        let polygons: Vec<Polygon> = polygons.into_iter().filter(|p| p.len() >= 3).map(Polygon::new).collect();
        // Corners of one polygon that lie inside or too near another are no way round.
        let vertices: Vec<[f64; 2]> = polygons
            .iter()
            .flat_map(|p| convex_corners(&p.vertices, c))
            .filter(|v| polygons.iter().all(|p| !p.blocks(*v, *v, 0.999 * c)))
            .collect();
        let mut routes = Self { polygons, clearance_m: c, vertices, to_goal: Vec::new(), goal };
        routes.to_goal = routes.dijkstra();
        routes
    }

    /// Whether a leg from `a` to `b` keeps clear of every polygon (by `c`).
    fn clear(&self, a: [f64; 2], b: [f64; 2], c: f64) -> bool {
        self.polygons.iter().all(|p| !p.blocks(a, b, c))
    }

    /// The tolerance a leg between two corners keeps: a hair under c, so that a leg along an
    /// offset edge (exactly c from it) counts as clear.
    fn leg_clearance(&self) -> f64 {
        self.clearance_m * (1.0 - 1e-6)
    }

    /// Every vertex's shortest distance to the goal (dense Dijkstra: the graphs are small).
    fn dijkstra(&self) -> Vec<f64> {
        let n = self.vertices.len();
        let c = self.leg_clearance();
        let mut dist: Vec<f64> = self
            .vertices
            .iter()
            .map(|v| if self.clear(*v, self.goal, c) { dist2(*v, self.goal) } else { f64::INFINITY })
            .collect();
        let mut done = vec![false; n];
        let nearest = |dist: &[f64], done: &[bool]| {
            (0..n).filter(|&u| !done[u] && dist[u].is_finite()).min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
        };
        while let Some(u) = nearest(&dist, &done) {
            done[u] = true;
            for v in 0..n {
                if done[v] {
                    continue;
                }
                let d = dist[u] + dist2(self.vertices[u], self.vertices[v]);
                if d < dist[v] && self.clear(self.vertices[u], self.vertices[v], c) {
                    dist[v] = d;
                }
            }
        }
        dist
    }

    /// The goal.
    pub fn goal(&self) -> [f64; 2] {
        self.goal
    }

    /// Whether `p` sees the goal directly (keeping the clearance, or without it if it must).
    pub fn sees_goal(&self, p: [f64; 2]) -> bool {
        self.clear(p, self.goal, self.leg_clearance()) || self.clear(p, self.goal, 0.0)
    }

    /// The shortest route length from `p` to the goal, and the first point it heads for (the
    /// goal itself when it is in sight); ∞ and `None` when no route exists.
    pub fn distance(&self, p: [f64; 2]) -> (f64, Option<[f64; 2]>) {
        if self.sees_goal(p) {
            return (dist2(p, self.goal), Some(self.goal));
        }
        for c in [self.leg_clearance(), 0.0] {
            let best = (0..self.vertices.len())
                .filter(|&v| self.to_goal[v].is_finite())
                .map(|v| (dist2(p, self.vertices[v]) + self.to_goal[v], v))
                .filter(|&(d, v)| d.is_finite() && self.clear(p, self.vertices[v], c))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((d, v)) = best {
                return (d, Some(self.vertices[v]));
            }
            if self.clearance_m == 0.0 {
                break;
            }
        }
        (f64::INFINITY, None)
    }

    /// The least distance from `p` to the boundary of any polygon, m (∞ without polygons).
    pub fn boundary_distance_m(&self, p: [f64; 2]) -> f64 {
        self.polygons
            .iter()
            .flat_map(|poly| {
                let n = poly.vertices.len();
                (0..n).map(move |k| point_segment_distance(p, poly.vertices[k], poly.vertices[(k + 1) % n]))
            })
            .fold(f64::INFINITY, f64::min)
    }
}

#[inline]
fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The footprints of the stationary obstacles whose solid, grown by `margin_m` vertically, spans
/// every altitude in (z_lo, z_hi): the ones a UAV in that layer must go around. `circumscribed`
/// chooses how cylinders enter ([module docs](self)).
pub(crate) fn blocking_footprints(
    obstacles: &[Obstacle],
    z_lo: f64,
    z_hi: f64,
    margin_m: f64,
    circumscribed: bool,
) -> Vec<Vec<[f64; 2]>> {
    obstacles
        .iter()
        .filter(|o| !o.is_moving() && o.z_min_m - margin_m < z_hi && o.z_max_m + margin_m > z_lo)
        .map(|o| footprint(o, circumscribed))
        .collect()
}

/// The footprint of `o` as an exact lower-bound polygon (a cylinder's inscribed polygon).
pub(crate) fn inner_footprint(o: &Obstacle) -> Vec<[f64; 2]> {
    footprint(o, false)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x0: f64, y0: f64, w: f64, h: f64) -> Vec<[f64; 2]> {
        vec![[x0, y0], [x0 + w, y0], [x0 + w, y0 + h], [x0, y0 + h]]
    }

    #[test]
    fn around_a_wall_by_hand() {
        // A wall 200 m wide and 10 m deep across the line from (0, −100) to (0, 100).
        let wall = square(-100.0, 0.0, 200.0, 10.0);
        let r = Routes::exact(vec![wall.clone()], [0.0, 100.0]);
        let (d, via) = r.distance([0.0, -100.0]);
        // The route bends at both corners of one side: (−100, 0), then (−100, 10).
        let two_corners = 100.0f64.hypot(100.0) + 10.0 + 100.0f64.hypot(90.0);
        assert!((d - two_corners).abs() < 1e-9, "{d} vs {two_corners}");
        assert!(via.is_some_and(|v| v[1] == 0.0 && v[0].abs() == 100.0), "{via:?}");
        // In sight: the straight line.
        assert!((r.distance([0.0, 50.0]).0 - 50.0).abs() < 1e-12);
        // Along the wall's face (touching it) is allowed with no clearance.
        let r2 = Routes::exact(vec![wall], [100.0, 50.0]);
        assert!((r2.distance([100.0, -50.0]).0 - 100.0).abs() < 1e-12);
    }

    #[test]
    fn guidance_keeps_its_clearance_and_is_longer_than_the_exact_route() {
        let wall = square(-100.0, 0.0, 200.0, 10.0);
        let exact = Routes::exact(vec![wall.clone()], [0.0, 100.0]).distance([0.0, -100.0]).0;
        let guided = Routes::guiding(vec![wall], [0.0, 100.0], 20.0);
        let (d, via) = guided.distance([0.0, -100.0]);
        assert!(d > exact && d < exact + 4.0 * 20.0 + 1.0, "{d} vs {exact}");
        // The corner it heads for is (±120, −20): 20 m out of both edges.
        let v = via.unwrap();
        assert!((v[0].abs() - 120.0).abs() < 1e-9 && (v[1] + 20.0).abs() < 1e-9, "{v:?}");
    }

    #[test]
    fn an_enclosed_goal_is_unreachable_and_a_non_convex_one_is_reached() {
        // A ring of four overlapping walls around (0, 0). (Walls that only touch would leave
        // a slit of zero width: their surfaces are not inside them.)
        let walls = vec![
            square(-200.0, -200.0, 400.0, 10.0),
            square(-200.0, 190.0, 400.0, 10.0),
            square(-200.0, -195.0, 10.0, 390.0),
            square(190.0, -195.0, 10.0, 390.0),
        ];
        let r = Routes::exact(walls, [0.0, 0.0]);
        assert_eq!(r.distance([0.0, 500.0]), (f64::INFINITY, None));
        assert!(r.distance([50.0, 50.0]).0.is_finite());
        // A U-shaped pocket opening north: from inside the pocket to a point south of it, the
        // route goes out of the mouth and round an arm.
        let u = vec![
            [-100.0, 0.0],
            [100.0, 0.0],
            [100.0, 200.0],
            [80.0, 200.0],
            [80.0, 20.0],
            [-80.0, 20.0],
            [-80.0, 200.0],
            [-100.0, 200.0],
        ];
        let r = Routes::exact(vec![u], [0.0, -50.0]);
        let (d, _) = r.distance([0.0, 100.0]);
        // Out to (80, 200), round (100, 200), down to (100, 0), to the goal.
        let expect = 80.0f64.hypot(100.0) + 20.0 + 200.0 + 100.0f64.hypot(50.0);
        assert!((d - expect).abs() < 1e-9, "{d} vs {expect}");
    }

    #[test]
    fn a_reversed_footprint_gives_the_same_routes() {
        let mut poly = vec![[-220.0, -300.0], [220.0, -300.0], [220.0, 120.0], [0.0, 20.0], [-220.0, 120.0]];
        let a = Routes::guiding(vec![poly.clone()], [0.0, 400.0], 15.0).distance([30.0, -800.0]);
        poly.reverse();
        let b = Routes::guiding(vec![poly], [0.0, 400.0], 15.0).distance([30.0, -800.0]);
        assert!((a.0 - b.0).abs() < 1e-9, "{a:?} vs {b:?}");
    }
}
