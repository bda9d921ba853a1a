//! The collaborative eavesdropping measure (3) in closed form.
//!
//! With MRC the combined SNR at node j is the sum of the UAVs' SNRs, and since the
//! Rician power gain has mean E\[y_ij\] = Ω, the integral (3) reduces to
//! F_j = Σ_i P·G0·Ω / (σ0²·d_ij^a). G0 (`reference_gain_db`) is the large-scale gain at
//! 1 m, which the paper folds into Ω.

use super::{Point, distance_sq};

/// The ground-to-air link budget of (3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Channel {
    /// P, the nodes' transmit power in dBm. Paper: 20 dBm.
    pub tx_power_dbm: f64,
    /// σ0², the noise power in dBm. Paper: −80 dBm.
    pub noise_dbm: f64,
    /// G0, the large-scale gain at 1 m in dB, which the paper folds into Ω. Umbra: −40 dB
    /// (free space at 1 m and 2.4 GHz).
    pub reference_gain_db: f64,
    /// a, the path-loss exponent. Umbra: 2.0 (line of sight); see the README for why.
    pub path_loss_exponent: f64,
    /// K, the Rician factor of the small-scale gain. Paper: 10.
    pub rician_k: f64,
    /// Ω, the mean of the small-scale power gain y = |h|². Umbra: 1.
    pub omega: f64,
}

/// dB to a linear power ratio.
#[inline]
pub fn db_to_linear(db: f64) -> f64 {
    10f64.powf(db / 10.0)
}

/// A linear power ratio to dB.
#[inline]
pub fn linear_to_db(x: f64) -> f64 {
    10.0 * x.log10()
}

/// The mean link SNR as a function of distance, from a [`Channel`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkBudget {
    /// P·G0·Ω/σ0², linear: the mean SNR at 1 m.
    pub gain_at_1m: f64,
    /// a, the path-loss exponent.
    pub exponent: f64,
}

impl LinkBudget {
    /// The budget of a channel.
    pub fn new(channel: &Channel) -> Self {
        Self {
            gain_at_1m: db_to_linear(channel.tx_power_dbm + channel.reference_gain_db - channel.noise_dbm)
                * channel.omega,
            exponent: channel.path_loss_exponent,
        }
    }

    /// The mean SNR of one UAV–node link, given the squared distance: one term of (3).
    #[inline]
    pub fn snr_at_sq(&self, d_sq_m2: f64) -> f64 {
        if self.exponent == 2.0 {
            self.gain_at_1m / d_sq_m2
        } else {
            self.gain_at_1m / d_sq_m2.powf(0.5 * self.exponent)
        }
    }

    /// The mean SNR of one link between two points: one term of (3).
    #[inline]
    pub fn snr(&self, uav: &Point, node: &Point) -> f64 {
        self.snr_at_sq(distance_sq(uav, node))
    }

    /// F_j of (3): the MRC-combined mean SNR at `node` over the UAVs at `uavs`, linear.
    pub fn combined<'a>(&self, uavs: impl IntoIterator<Item = &'a Point>, node: &Point) -> f64 {
        uavs.into_iter().map(|p| self.snr(p, node)).sum()
    }

    /// The largest distance at which one link alone reaches `threshold_db`.
    pub fn range_m(&self, threshold_db: f64) -> f64 {
        (self.gain_at_1m / db_to_linear(threshold_db)).powf(1.0 / self.exponent)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_channel(a: f64) -> Channel {
        Channel {
            tx_power_dbm: 20.0,
            noise_dbm: -80.0,
            reference_gain_db: -40.0,
            path_loss_exponent: a,
            rician_k: 10.0,
            omega: 1.0,
        }
    }

    #[test]
    fn paper_budget_is_sixty_db_at_one_metre() {
        // 20 dBm − 40 dB + 80 dBm = 60 dB = 1e6.
        let b = LinkBudget::new(&paper_channel(2.0));
        assert!((b.gain_at_1m - 1e6).abs() < 1e-6);
        // At 500 m: 1e6 / 250000 = 4 (6.02 dB).
        assert!((b.snr(&[0.0, -300.0, 400.0], &[0.0, 0.0, 0.0]) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn range_matches_the_readme_figures() {
        // C = 3 dB: sqrt(1e6 / 10^0.3) = 707.9 m for a = 2; (1e6/10^0.3)^(1/2.4) = 237 m for a = 2.4.
        assert!((LinkBudget::new(&paper_channel(2.0)).range_m(3.0) - 707.946).abs() < 1e-3);
        assert!((LinkBudget::new(&paper_channel(2.4)).range_m(3.0) - 237.1).abs() < 0.1);
    }

    #[test]
    fn combining_adds_linear_snrs() {
        let b = LinkBudget::new(&paper_channel(2.0));
        let uavs = [[0.0, 0.0, 500.0], [0.0, 0.0, 1000.0]];
        // 1e6/250000 + 1e6/1e6 = 4 + 1 = 5.
        assert!((b.combined(&uavs, &[0.0, 0.0, 0.0]) - 5.0).abs() < 1e-12);
        let other = LinkBudget::new(&paper_channel(3.0));
        // d = 100: 1e6 / 100^3 = 1.
        assert!((other.snr(&[100.0, 0.0, 0.0], &[0.0, 0.0, 0.0]) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn db_round_trip() {
        assert!((linear_to_db(db_to_linear(3.0)) - 3.0).abs() < 1e-12);
        assert!((db_to_linear(3.0) - 1.995_262_314_968_879_5).abs() < 1e-12);
    }
}
