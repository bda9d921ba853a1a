//! The constraints of the slotted problem: (10) eavesdropping, (11) safety, (12) mean distance.
//!
//! Each function returns a signed margin (positive or zero when the constraint holds), so
//! planners can rank near-misses and the evaluator can report how close a run came.

use super::channel::{LinkBudget, linear_to_db};
use super::{Point, distance, distance_sq};

/// (10) at one slot and node: 10·log10 F_j − C in dB, with F_j over the UAVs at `uavs`.
pub fn eavesdropping_margin_db(budget: &LinkBudget, uavs: &[Point], node: &Point, threshold_db: f64) -> f64 {
    linear_to_db(budget.combined(uavs, node)) - threshold_db
}

/// (11) at one slot: the smallest pairwise distance δ_ih, or `None` for a lone UAV.
pub fn min_separation_m(uavs: &[Point]) -> Option<f64> {
    let mut best: Option<f64> = None;
    for i in 0..uavs.len() {
        for h in 0..i {
            let d2 = distance_sq(&uavs[i], &uavs[h]);
            best = Some(best.map_or(d2, |b| b.min(d2)));
        }
    }
    best.map(f64::sqrt)
}

/// (11) over one slot: the smallest squared distance between two UAVs that move at constant
/// velocity from `a0` to `a1` and from `b0` to `b1` over the same slot, as (13) moves them.
///
/// With w(t) = (a0 − b0) + t·((a1 − a0) − (b1 − b0)), t ∈ [0, 1], |w(t)|² is a quadratic in t;
/// its minimum on [0, 1] is at t* = clamp(−w(0)·Δ/|Δ|², 0, 1).
pub fn segment_min_distance_sq(a0: &Point, a1: &Point, b0: &Point, b1: &Point) -> f64 {
    let w0 = [a0[0] - b0[0], a0[1] - b0[1], a0[2] - b0[2]];
    let dv = [a1[0] - a0[0] - (b1[0] - b0[0]), a1[1] - a0[1] - (b1[1] - b0[1]), a1[2] - a0[2] - (b1[2] - b0[2])];
    let dd = dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2];
    let t = if dd > 0.0 { (-(w0[0] * dv[0] + w0[1] * dv[1] + w0[2] * dv[2]) / dd).clamp(0.0, 1.0) } else { 0.0 };
    let w = [w0[0] + t * dv[0], w0[1] + t * dv[1], w0[2] + t * dv[2]];
    w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
}

/// (12) for one UAV and node: (1/L)·Σ_{l=1..L} d_ij(lτ), over the slot positions `path`
/// (the interval's start state excluded).
pub fn mean_distance_m(path: &[Point], node: &Point) -> f64 {
    path.iter().map(|p| distance(p, node)).sum::<f64>() / path.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::channel::Channel;

    #[test]
    fn margins_by_hand() {
        let budget = LinkBudget::new(&Channel {
            tx_power_dbm: 20.0,
            noise_dbm: -80.0,
            reference_gain_db: -40.0,
            path_loss_exponent: 2.0,
            rician_k: 10.0,
            omega: 1.0,
        });
        // Two UAVs at 1000 m: F = 1 + 1 = 2 → 3.0103 dB; margin over C = 3 dB is 0.0103.
        let uavs = [[1000.0, 0.0, 0.0], [0.0, 1000.0, 0.0]];
        let m = eavesdropping_margin_db(&budget, &uavs, &[0.0, 0.0, 0.0], 3.0);
        assert!((m - (10.0 * 2f64.log10() - 3.0)).abs() < 1e-12);
        assert!((min_separation_m(&uavs).unwrap() - 1000.0 * 2f64.sqrt()).abs() < 1e-9);
        assert_eq!(min_separation_m(&uavs[..1]), None);
        // (12): distances 300, 400, 500 average to 400.
        let path = [[300.0, 0.0, 0.0], [0.0, 400.0, 0.0], [0.0, 300.0, 400.0]];
        assert!((mean_distance_m(&path, &[0.0, 0.0, 0.0]) - 400.0).abs() < 1e-12);
    }

    #[test]
    fn segment_distance_by_hand_and_by_sampling() {
        // Two UAVs crossing: (−30, 0) → (30, 0) and (0, −30) → (0, 30): they meet at t = ½.
        let d = segment_min_distance_sq(&[-30.0, 0.0, 0.0], &[30.0, 0.0, 0.0], &[0.0, -30.0, 0.0], &[0.0, 30.0, 0.0]);
        assert!(d.abs() < 1e-18);
        // Same crossing 10 m apart in height: 10 m at t = ½, whereas both ends are √(30²+30²+10²).
        let d = segment_min_distance_sq(&[-30.0, 0.0, 10.0], &[30.0, 0.0, 10.0], &[0.0, -30.0, 0.0], &[0.0, 30.0, 0.0]);
        assert!((d - 100.0).abs() < 1e-9);
        // Parallel at the same velocity: constant distance.
        let d = segment_min_distance_sq(&[0.0, 0.0, 0.0], &[30.0, 0.0, 0.0], &[0.0, 25.0, 0.0], &[30.0, 25.0, 0.0]);
        assert!((d - 625.0).abs() < 1e-9);
        // Diverging: the minimum is at the start (t* clamps to 0).
        let d = segment_min_distance_sq(&[0.0, 0.0, 0.0], &[-30.0, 0.0, 0.0], &[5.0, 0.0, 0.0], &[35.0, 0.0, 0.0]);
        assert!((d - 25.0).abs() < 1e-9);
        // Against dense sampling, on a few arbitrary segments.
        let cases = [
            ([1.0, 2.0, 3.0], [31.0, -4.0, 13.0], [40.0, 9.0, 0.0], [12.0, 3.0, 8.0]),
            ([0.0, 0.0, 0.0], [20.0, 20.0, 0.0], [25.0, -5.0, 0.0], [0.0, 25.0, 0.0]),
        ];
        for (a0, a1, b0, b1) in cases {
            let sampled = (0..=100_000)
                .map(|k| {
                    let t = k as f64 / 100_000.0;
                    let a = [0, 1, 2].map(|x| a0[x] + t * (a1[x] - a0[x]));
                    let b = [0, 1, 2].map(|x| b0[x] + t * (b1[x] - b0[x]));
                    distance_sq(&a, &b)
                })
                .fold(f64::INFINITY, f64::min);
            let exact = segment_min_distance_sq(&a0, &a1, &b0, &b1);
            assert!(exact <= sampled + 1e-9 && sampled - exact < 1e-3 * (1.0 + exact), "{exact} vs {sampled}");
        }
    }
}
