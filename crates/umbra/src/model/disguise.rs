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
    let r = (dy * dy + dz * dz).sqrt();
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
/// Far from node j the distance changes over a step (Δx, Δy, Δz) by about
/// h·cos β_j·cos(θ − φ_j), with h and θ the step's horizontal length and heading, φ_j the
/// bearing of the UAV from the node and β_j its elevation, both taken at the start; the angle
/// term η|Δα| falls as h/d and is left out, and so is Δz·sin β_j. With
/// |cos x| = 2/π + (4/π)·Σ_k (−1)^{k+1}·cos(2kx)/(4k² − 1), to k = 3, the sum over the far
/// nodes is h·(A₀ + Σ_k A_k·cos 2kθ + B_k·sin 2kθ), seven coefficients summed once per node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FarField {
    /// A₀, then (A_k, B_k) for k = 1, 2, 3.
    coefficients: [f64; 7],
}

impl FarField {
    /// The estimate for a UAV at `uav` and the far `nodes`.
    pub fn of<'a>(uav: &Point, nodes: impl IntoIterator<Item = &'a Point>) -> Self {
        use std::f64::consts::PI;
        let mut c = [0.0; 7];
        for q in nodes {
            let (dx, dy, dz) = (uav[0] - q[0], uav[1] - q[1], uav[2] - q[2]);
            let h = dx.hypot(dy);
            let d = h.hypot(dz);
            if h <= 0.0 {
                continue;
            }
            let cos_beta = h / d;
            let (c1, s1) = (dx / h, dy / h);
            let mut harmonic = [c1 * c1 - s1 * s1, 2.0 * c1 * s1]; // cos 2φ, sin 2φ
            let double = harmonic;
            c[0] += cos_beta * 2.0 / PI;
            for k in 1..=3 {
                let weight = cos_beta * (if k % 2 == 1 { 4.0 } else { -4.0 }) / (PI * (4 * k * k - 1) as f64);
                c[2 * k - 1] += weight * harmonic[0];
                c[2 * k] += weight * harmonic[1];
                harmonic = [
                    harmonic[0] * double[0] - harmonic[1] * double[1],
                    harmonic[1] * double[0] + harmonic[0] * double[1],
                ];
            }
        }
        Self { coefficients: c }
    }

    /// The estimated Σ_j |Δd_j| over the far nodes for the step from `a` to `b`.
    #[inline]
    pub fn change(&self, a: &Point, b: &Point) -> f64 {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let h = dx.hypot(dy);
        if h <= 0.0 {
            return 0.0;
        }
        let c = &self.coefficients;
        let (c1, s1) = (dx / h, dy / h);
        let double = [c1 * c1 - s1 * s1, 2.0 * c1 * s1];
        let mut harmonic = double;
        let mut sum = c[0];
        for k in 1..=3 {
            sum += c[2 * k - 1] * harmonic[0] + c[2 * k] * harmonic[1];
            harmonic =
                [harmonic[0] * double[0] - harmonic[1] * double[1], harmonic[1] * double[0] + harmonic[0] * double[1]];
        }
        h * sum.max(0.0)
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
