//! The disguise metric (7), discretised as in (9).
//!
//! α_ij is the angle between the global x-axis and the vector from node j to UAV i, in
//! 3-D, in [0, π] (Fig. 2). Between consecutive slots a UAV–node pair scores
//! η·|Δα| + |Δd|; (7) divides that by τ, and (9) weights it by 1/D_i without dividing.

use super::{Point, distance};

/// α_ij: the angle in [0, π] between the x-axis and the vector from `node` to `uav`.
///
/// Computed as atan2(√(dy² + dz²), dx), which is accurate near 0 and π and gives 0 when
/// the two points coincide (they cannot while nodes lie below Z_min).
#[inline]
pub fn angle(uav: &Point, node: &Point) -> f64 {
    let dx = uav[0] - node[0];
    let dy = uav[1] - node[1];
    let dz = uav[2] - node[2];
    (dy * dy + dz * dz).sqrt().atan2(dx)
}

/// The angle and distance of a UAV–node pair: (α_ij, d_ij).
#[inline]
pub fn bearing(uav: &Point, node: &Point) -> (f64, f64) {
    (angle(uav, node), distance(uav, node))
}

/// Largest error of [`fast_angle`] against [`angle`], rad (tested on a dense grid).
pub(crate) const FAST_ANGLE_MAX_ERROR: f64 = 3e-8;

/// α_ij as [`angle`], by Abramowitz & Stegun's polynomial 4.4.49 for arctan on [0, 1] (error
/// below 2·10⁻⁸) and its reflections: for screening many paths cheaply. Within
/// [`FAST_ANGLE_MAX_ERROR`] of [`angle`]; a choice that matters is always checked with
/// [`angle`].
#[inline]
pub(crate) fn fast_angle(uav: &Point, node: &Point) -> f64 {
    let dx = uav[0] - node[0];
    let dy = uav[1] - node[1];
    let dz = uav[2] - node[2];
    fast_atan2_upper((dy * dy + dz * dz).sqrt(), dx)
}

/// atan2(r, dx) for r ≥ 0, in [0, π], within [`FAST_ANGLE_MAX_ERROR`].
#[inline]
fn fast_atan2_upper(r: f64, dx: f64) -> f64 {
    let ax = dx.abs();
    // Branch-free, so that loops over nodes vectorise; both zero gives 0 as angle() does.
    let (a, b) = (r.min(ax), r.max(ax).max(f64::MIN_POSITIVE));
    let x = a / b;
    let x2 = x * x;
    let p = 0.0028662257 * x2 - 0.0161657367;
    let p = p * x2 + 0.0429096138;
    let p = p * x2 - 0.0752896400;
    let p = p * x2 + 0.1065626393;
    let p = p * x2 - 0.1420889944;
    let p = p * x2 + 0.1999355085;
    let p = p * x2 - 0.3333314528;
    let p = p * x2 + 1.0;
    let t = x * p; // atan(a / b) ∈ [0, π/4]
    let t = if r > ax { std::f64::consts::FRAC_PI_2 - t } else { t }; // atan(r / |dx|)
    if dx < 0.0 { std::f64::consts::PI - t } else { t }
}

/// η·|α(l) − α(l−1)| + |d(l) − d(l−1)|: one pair's change over one slot, the summand of (9)
/// before the 1/D_i weight.
#[inline]
pub fn slot_change(eta: f64, prev: (f64, f64), next: (f64, f64)) -> f64 {
    eta * (next.0 - prev.0).abs() + (next.1 - prev.1).abs()
}

/// g_ij(l) of (7) discretised: [`slot_change`] divided by τ.
#[inline]
pub fn rate(eta: f64, prev: (f64, f64), next: (f64, f64), slot_s: f64) -> f64 {
    slot_change(eta, prev, next) / slot_s
}

/// The (9) objective of one UAV's path against every node: Σ_j Σ_l (1/D_i)·slot_change.
///
/// `path` starts with the state at the start of the interval (l = 0).
pub fn path_objective(eta: f64, mean_distance_min_m: f64, path: &[Point], nodes: &[Point]) -> f64 {
    let mut total = 0.0;
    for q in nodes {
        let mut prev = bearing(&path[0], q);
        for p in &path[1..] {
            let next = bearing(p, q);
            total += slot_change(eta, prev, next);
            prev = next;
        }
    }
    total / mean_distance_min_m // (9)
}

/// [`path_objective`] with nodes that move: `nodes_at(l)` holds the nodes at path point l, so
/// that each change of (9) is between the UAV–node geometry of consecutive slots.
pub fn path_objective_along<'a>(
    eta: f64,
    mean_distance_min_m: f64,
    path: &[Point],
    nodes_at: impl Fn(usize) -> &'a [Point],
) -> f64 {
    let mut total = 0.0;
    for j in 0..nodes_at(0).len() {
        let mut prev = bearing(&path[0], &nodes_at(0)[j]);
        for (l, p) in path.iter().enumerate().skip(1) {
            let next = bearing(p, &nodes_at(l)[j]);
            total += slot_change(eta, prev, next);
            prev = next;
        }
    }
    total / mean_distance_min_m // (9)
}

/// The far nodes' share of (9) for one UAV, as a function of each slot's step alone: a planning
/// estimate for nodes far from the UAV, which a planner of part of the team uses for the nodes it
/// leaves out.
///
/// Far from node j both terms of (9) change almost linearly over a step δ:
/// Δd_j ≈ n_j·δ and Δα_j ≈ ∇α_j·δ, with n = v/d the unit vector from the node,
/// ∇α = (−ρ/d², v_x·v_y/(ρ·d²), v_x·v_z/(ρ·d²)), v = p − q_j and ρ = √(v_y² + v_z²). The sum
/// S(p, δ) = Σ_j η|∇α_j·δ| + |n_j·δ| is homogeneous in δ, so at a point p it depends only on the
/// step's heading θ and slope s = Δz/h, times its horizontal length h. It is tabulated once per
/// UAV, at its start p₀, for [`FAR_FIELD_HEADINGS`] headings and the three slopes of (13)
/// (descending, level, climbing by the UAV's own climb per step), with the distance term's
/// gradient in p, Σ_j sign(n_j·δ)·(δ − n_j(n_j·δ))/d_j, so that a step is judged at its own
/// midpoint m: S(m, δ) ≈ S(p₀, δ) + ∇ₚS·(m − p₀), read back by linear interpolation in θ and in
/// s. Climbs count: a UAV moving away from most far nodes gains distance to all of them by
/// climbing.
#[derive(Clone, Debug, PartialEq)]
pub struct FarField {
    /// Per slope row (descending, level, climbing), per heading: S and ∇ₚS at p₀ for a step of
    /// horizontal length 1.
    table: std::sync::Arc<[[f64; 4]]>,
    /// p₀.
    anchor: Point,
    /// The slope of the climbing row (Δz/h), 0 for a UAV that cannot climb.
    slope: f64,
    /// S for a purely vertical step of 1 m, at p₀.
    vertical: f64,
}

/// Headings of [`FarField`]'s table, evenly spaced over the full turn.
pub const FAR_FIELD_HEADINGS: usize = 64;

impl FarField {
    /// The estimate for a UAV at `uav` whose steps are `step_m` long horizontally with climbs of
    /// up to `climb_m`, for the far `nodes` and the angle weight `eta`.
    pub fn of<'a>(
        uav: &Point,
        nodes: impl IntoIterator<Item = &'a Point>,
        eta: f64,
        step_m: f64,
        climb_m: f64,
    ) -> Self {
        // Per node: η∇α, n and 1/d.
        let nodes: Vec<([f64; 3], [f64; 3], f64)> = nodes
            .into_iter()
            .filter_map(|q| {
                let v = [uav[0] - q[0], uav[1] - q[1], uav[2] - q[2]];
                let d = distance(uav, q);
                (d > 0.0).then(|| {
                    let rho = v[1].hypot(v[2]);
                    let d2 = d * d;
                    let angle = if rho > 0.0 {
                        [-rho / d2, v[0] * v[1] / (rho * d2), v[0] * v[2] / (rho * d2)].map(|g| eta * g)
                    } else {
                        [0.0; 3]
                    };
                    (angle, v.map(|x| x / d), 1.0 / d)
                })
            })
            .collect();
        let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let entry = |delta: [f64; 3]| -> [f64; 4] {
            let mut e = [0.0; 4];
            for (angle, n, inv_d) in &nodes {
                let along = dot(n, &delta);
                e[0] += dot(angle, &delta).abs() + along.abs();
                let w = along.signum() * inv_d;
                for x in 0..3 {
                    e[1 + x] += w * (delta[x] - n[x] * along);
                }
            }
            e
        };
        let slope = if step_m > 0.0 { climb_m.abs() / step_m } else { 0.0 };
        let mut table = Vec::with_capacity(3 * FAR_FIELD_HEADINGS);
        for s in [-slope, 0.0, slope] {
            for b in 0..FAR_FIELD_HEADINGS {
                let th = std::f64::consts::TAU * b as f64 / FAR_FIELD_HEADINGS as f64;
                table.push(entry([th.cos(), th.sin(), s]));
            }
        }
        Self { table: table.into(), anchor: *uav, slope, vertical: entry([0.0, 0.0, 1.0])[0] }
    }

    /// The estimated far nodes' η|Δα| + |Δd|, summed, for the step from `a` to `b`.
    #[inline]
    pub fn change(&self, a: &Point, b: &Point) -> f64 {
        let (dx, dy, dz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
        let h = (dx * dx + dy * dy).sqrt();
        if h <= 0.0 {
            return self.vertical * dz.abs();
        }
        use std::f64::consts::TAU;
        let n = FAR_FIELD_HEADINGS;
        // The heading in [0, 2π), in table steps (the polynomial's 3·10⁻⁸ rad are nothing here).
        let upper = fast_atan2_upper(dy.abs(), dx);
        let heading = if dy < 0.0 { TAU - upper } else { upper };
        let u = heading / TAU * n as f64;
        let k = (u as usize).min(n - 1);
        let frac = (u - k as f64).clamp(0.0, 1.0);
        let at = |row: usize| {
            let r = &self.table[row * n..(row + 1) * n];
            let (lo, hi) = (&r[k], &r[(k + 1) % n]);
            [0, 1, 2, 3].map(|x| lo[x] + frac * (hi[x] - lo[x]))
        };
        let level = at(1);
        let e = if self.slope > 0.0 && dz != 0.0 {
            // Linear in the slope between the level row and the row on the step's side.
            let t = (dz / h).abs() / self.slope;
            let side = at(if dz > 0.0 { 2 } else { 0 });
            [0, 1, 2, 3].map(|x| level[x] + t * (side[x] - level[x]))
        } else {
            level
        };
        let shift = [0, 1, 2].map(|x| 0.5 * (a[x] + b[x]) - self.anchor[x]);
        h * (e[0] + e[1] * shift[0] + e[2] * shift[1] + e[3] * shift[2]).max(0.0)
    }

    /// The estimate summed over the steps of `path` (the start, then one point per slot).
    pub fn path_change(&self, path: &[Point]) -> f64 {
        path.windows(2).map(|w| self.change(&w[0], &w[1])).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    #[test]
    fn angles_by_hand() {
        let q = [0.0, 0.0, 0.0];
        assert_eq!(angle(&[10.0, 0.0, 0.0], &q), 0.0);
        assert!((angle(&[-10.0, 0.0, 0.0], &q) - PI).abs() < 1e-15);
        assert!((angle(&[0.0, -300.0, 400.0], &q) - FRAC_PI_2).abs() < 1e-15);
        assert!((angle(&[0.0, 0.0, 400.0], &q) - FRAC_PI_2).abs() < 1e-15);
        // UAV at (400, 300, 0) from the node: cos α = 400/500.
        assert!((angle(&[400.0, 300.0, 0.0], &q) - (0.8f64).acos()).abs() < 1e-15);
        // Symmetric in y and z: the angle ignores which side of the x-axis the UAV is on.
        assert!((angle(&[100.0, -100.0, 0.0], &q) - FRAC_PI_4).abs() < 1e-15);
    }

    #[test]
    fn the_fast_angle_is_within_its_bound_everywhere() {
        // A dense grid over every direction, and the edges: dx = 0, r = 0, r = |dx|.
        let q = [0.0, 0.0, 0.0];
        let mut worst = 0.0f64;
        for i in 0..=2000 {
            let phi = PI * i as f64 / 2000.0;
            for (ry, rz) in [(1.0, 0.0), (0.6, 0.8), (0.0, 1.0)] {
                let p = [phi.cos() * 500.0, phi.sin() * 500.0 * ry, phi.sin() * 500.0 * rz];
                worst = worst.max((fast_angle(&p, &q) - angle(&p, &q)).abs());
            }
        }
        for p in [[0.0, 3.0, 4.0], [5.0, 0.0, 0.0], [-5.0, 0.0, 0.0], [3.0, 3.0, 0.0], [-3.0, 0.0, 3.0], [0.0; 3]] {
            worst = worst.max((fast_angle(&p, &q) - angle(&p, &q)).abs());
        }
        assert!(worst <= FAST_ANGLE_MAX_ERROR, "{worst}");
        // And it is not exact: the bound is needed.
        assert!(worst > 1e-12, "{worst}");
    }

    #[test]
    fn objective_by_hand() {
        // One UAV flying +x past a node at the origin at 400 m altitude, V·τ = 300:
        // points (−300,0,400), (0,0,400), (300,0,400): d = 500, 400, 500;
        // α = acos(−0.6), π/2, acos(0.6).
        let path = [[-300.0, 0.0, 400.0], [0.0, 0.0, 400.0], [300.0, 0.0, 400.0]];
        let q = [[0.0, 0.0, 0.0]];
        let da = (0.6f64).acos() - FRAC_PI_2; // |π/2 − acos(−0.6)| = asin(0.6) = 0.6435
        let expect = (10.0 * da.abs() + 100.0) * 2.0 / 400.0;
        assert!((path_objective(10.0, 400.0, &path, &q) - expect).abs() < 1e-12);
        // Rate (7) with τ = 2 s halves the change.
        let r = rate(10.0, bearing(&path[0], &q[0]), bearing(&path[1], &q[0]), 2.0);
        assert!((r - (10.0 * da.abs() + 100.0) / 2.0).abs() < 1e-12);
    }
}
