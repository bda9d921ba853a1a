//! Disturbances of `flight`: a constant wind, first-order Gauss–Markov gusts, and position
//! measurement noise, all drawn from the run's [`Streams`](crate::rng::Streams).
//!
//! - **Wind** is horizontal: the mean vector of `[execution] wind_mps` / `wind_dir_deg` plus a
//!   gust vector g = (g_x, g_y). Ground velocity = air velocity + wind; the vertical speed is
//!   w of (1) exactly.
//! - **Gusts** are a first-order Gauss–Markov process per axis (the shape of the Dryden
//!   spectrum's longitudinal component): dg = −g/T·dt + σ·√(2/T)·dW, stationary standard
//!   deviation σ (`gust_mps`) and correlation time T (`gust_tau_s`). It is discretised
//!   exactly at the fine step h: g ← φ·g + σ·√(1 − φ²)·ξ with φ = e^{−h/T}, ξ ~ N(0, 1), so its
//!   statistics do not depend on h. Each UAV feels its own gusts (independent processes), held
//!   constant over each fine step; a mission starts them from the stationary distribution.
//! - **Measurement noise** is white, N(0, σ²) per axis (`noise_m`), added to the position the
//!   controller sees at every fine step; the true state is what is flown and recorded.

use crate::rng::UmbraRng;
use rand_distr::{Distribution, StandardNormal};

/// Normal draws per fine step and UAV, always taken in this order (so that enabling one
/// disturbance never changes another's realisation): 3 for noise (x, y, z), 2 for gusts.
pub const DRAWS_PER_STEP: usize = 5;

/// The wind and noise model of one mission, at one fine step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disturbances {
    /// Mean wind [x, y], m/s.
    pub mean_wind_mps: [f64; 2],
    /// σ of each gust component, m/s.
    pub gust_mps: f64,
    /// φ = e^{−h/T}.
    pub gust_phi: f64,
    /// σ of the position measurement noise per axis, m.
    pub noise_m: f64,
}

impl Disturbances {
    /// The model for `[execution]` parameters at fine step `step_s`.
    pub fn new(mean_wind_mps: [f64; 2], gust_mps: f64, gust_tau_s: f64, noise_m: f64, step_s: f64) -> Self {
        Self { mean_wind_mps, gust_mps, gust_phi: (-step_s / gust_tau_s).exp(), noise_m }
    }

    /// A gust state drawn from the stationary distribution N(0, σ²) per axis.
    pub fn initial_gust(&self, rng: &mut UmbraRng) -> [f64; 2] {
        let (a, b): (f64, f64) = (StandardNormal.sample(rng), StandardNormal.sample(rng));
        [self.gust_mps * a, self.gust_mps * b]
    }

    /// One fine step's draws: the measurement noise [x, y, z] and the gust innovations.
    pub fn draw(&self, rng: &mut UmbraRng) -> ([f64; 3], [f64; 2]) {
        let mut z = [0.0f64; DRAWS_PER_STEP];
        for v in &mut z {
            *v = StandardNormal.sample(rng);
        }
        ([self.noise_m * z[0], self.noise_m * z[1], self.noise_m * z[2]], [z[3], z[4]])
    }

    /// The gust after one fine step, from innovations ξ drawn by [`Disturbances::draw`].
    pub fn next_gust(&self, gust: [f64; 2], xi: [f64; 2]) -> [f64; 2] {
        let k = self.gust_mps * (1.0 - self.gust_phi * self.gust_phi).max(0.0).sqrt();
        [self.gust_phi * gust[0] + k * xi[0], self.gust_phi * gust[1] + k * xi[1]]
    }

    /// The wind a UAV with gust state `gust` feels: mean plus gust, m/s.
    pub fn wind(&self, gust: [f64; 2]) -> [f64; 2] {
        [self.mean_wind_mps[0] + gust[0], self.mean_wind_mps[1] + gust[1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Purpose, Streams};

    #[test]
    fn gusts_have_the_stationary_spread_and_correlation_time() {
        // σ = 2 m/s, T = 5 s, h = 0.05 s: over many steps the sample variance is σ² = 4, and the
        // lag-T autocorrelation is e^{−1} = 0.368.
        let d = Disturbances::new([0.0, 0.0], 2.0, 5.0, 0.0, 0.05);
        let mut rng = Streams::new(3).rng(Purpose::Execution, 0, 0);
        let mut g = d.initial_gust(&mut rng);
        let n = 400_000;
        let lag = 100; // T / h
        let mut xs = Vec::with_capacity(n);
        for _ in 0..n {
            let (_, xi) = d.draw(&mut rng);
            g = d.next_gust(g, xi);
            xs.push(g[0]);
        }
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
        let cov = xs.windows(lag + 1).map(|w| (w[0] - mean) * (w[lag] - mean)).sum::<f64>() / (n - lag) as f64;
        assert!((var - 4.0).abs() < 0.4, "variance {var}");
        assert!((cov / var - (-1f64).exp()).abs() < 0.06, "autocorrelation {}", cov / var);
    }

    #[test]
    fn no_gust_no_noise_is_exactly_the_mean_wind() {
        let d = Disturbances::new([3.0, -1.0], 0.0, 5.0, 0.0, 0.05);
        let mut rng = Streams::new(1).rng(Purpose::Execution, 0, 0);
        let g = d.initial_gust(&mut rng);
        let (noise, xi) = d.draw(&mut rng);
        assert_eq!(noise, [0.0; 3]);
        assert_eq!(d.wind(d.next_gust(g, xi)), [3.0, -1.0]);
    }
}
