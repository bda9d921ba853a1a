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
}
