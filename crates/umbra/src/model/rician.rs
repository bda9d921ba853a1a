//! The Rician small-scale power gain of Section III: its pdf f(y) and a sampler.
//!
//! y = |h|² where h is Rician with factor K and E\[y\] = Ω. The pdf is
//! f(y) = (K+1)/Ω · exp(−K − (K+1)y/Ω) · I0(2·sqrt(K(K+1)y/Ω)); it is evaluated with the
//! exponentially scaled Bessel function [`bessel_i0e`] so that K up to 60 and large y
//! neither overflow nor lose precision.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// e^(−|x|)·I0(x): the exponentially scaled modified Bessel function of order 0.
///
/// A power series below |x| = 20 and the large-argument asymptotic series above;
/// relative error under 1e-14 (tested against mpmath).
pub fn bessel_i0e(x: f64) -> f64 {
    let x = x.abs();
    if x <= 20.0 {
        // I0(x) = Σ (x²/4)^k / (k!)², all terms positive.
        let q = 0.25 * x * x;
        let (mut term, mut sum, mut k) = (1.0f64, 1.0f64, 0.0f64);
        while term > 1e-17 * sum {
            k += 1.0;
            term *= q / (k * k);
            sum += term;
        }
        sum * (-x).exp()
    } else {
        // e^(−x) I0(x) ~ (2πx)^(−1/2) Σ c_k x^(−k), c_k = c_{k−1}·(2k−1)²/(8k).
        let (mut term, mut sum, mut k) = (1.0f64, 1.0f64, 0.0f64);
        loop {
            k += 1.0;
            let next = term * (2.0 * k - 1.0) * (2.0 * k - 1.0) / (8.0 * k * x);
            if next.abs() < 1e-17 * sum || next.abs() >= term.abs() {
                break;
            }
            term = next;
            sum += term;
        }
        sum / (2.0 * std::f64::consts::PI * x).sqrt()
    }
}

/// The Rician power-gain distribution with factor K ≥ 0 and mean Ω > 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RicianGain {
    /// K, the ratio of line-of-sight to scattered power (0 is Rayleigh).
    pub k: f64,
    /// Ω = E\[y\].
    pub omega: f64,
}

impl RicianGain {
    /// The distribution of y = |h|² with factor `k` and mean `omega`.
    pub fn new(k: f64, omega: f64) -> Self {
        Self { k, omega }
    }

    /// E\[y\] = Ω, which makes (3) closed-form.
    pub fn mean(&self) -> f64 {
        self.omega
    }

    /// f(y) of Section III; 0 for y < 0.
    pub fn pdf(&self, y: f64) -> f64 {
        if y < 0.0 {
            return 0.0;
        }
        let (k, om) = (self.k, self.omega);
        let x = 2.0 * (k * (k + 1.0) * y / om).sqrt();
        // exp(−K − (K+1)y/Ω) · I0(x) = exp(−K − (K+1)y/Ω + x) · i0e(x).
        (k + 1.0) / om * (-k - (k + 1.0) * y / om + x).exp() * bessel_i0e(x)
    }

    /// Draws y = |ν + σ(n1 + j·n2)|² with ν² = KΩ/(K+1) and 2σ² = Ω/(K+1).
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let nu = (self.k * self.omega / (self.k + 1.0)).sqrt();
        let sigma = (self.omega / (2.0 * (self.k + 1.0))).sqrt();
        let n1: f64 = StandardNormal.sample(rng);
        let n2: f64 = StandardNormal.sample(rng);
        let re = nu + sigma * n1;
        let im = sigma * n2;
        re * re + im * im
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;

    #[test]
    #[allow(clippy::excessive_precision)] // reference digits as mpmath printed them
    fn i0e_matches_mpmath() {
        // Reference values: mpmath 1.3, 40 digits, besseli(0, x)·exp(−x).
        let cases = [
            (0.0, 1.0),
            (0.5, 0.645_035_270_449_150_07),
            (1.0, 0.465_759_607_593_640_44),
            (5.0, 0.183_540_812_609_328_35),
            (10.0, 0.127_833_337_163_428_6),
            (19.9, 0.090_008_588_864_389_6),
            (20.1, 0.089_553_763_620_613_44),
            (30.0, 0.073_145_946_482_237_29),
            (100.0, 0.039_944_379_299_096_68),
            (700.0, 0.015_081_295_651_531_358),
            (1000.0, 0.012_617_240_455_891_257),
            (5000.0, 0.005_642_036_898_744_589),
        ];
        for (x, want) in cases {
            let got = bessel_i0e(x);
            assert!(((got - want) / want).abs() < 1e-14, "i0e({x}) = {got}, want {want}");
            assert_eq!(bessel_i0e(-x), got);
        }
    }

    /// ∫ g(y) f(y) dy by composite Simpson on [0, hi].
    fn integrate(g: impl Fn(f64) -> f64, f: &RicianGain, hi: f64) -> f64 {
        let n = 200_000;
        let h = hi / n as f64;
        let mut s = g(0.0) * f.pdf(0.0) + g(hi) * f.pdf(hi);
        for i in 1..n {
            let y = i as f64 * h;
            s += if i % 2 == 1 { 4.0 } else { 2.0 } * g(y) * f.pdf(y);
        }
        s * h / 3.0
    }

    #[test]
    fn pdf_integrates_to_one_with_mean_omega() {
        for (k, omega) in [(0.0, 1.0), (1.0, 2.0), (10.0, 1.0), (60.0, 0.5)] {
            let f = RicianGain::new(k, omega);
            let hi = 40.0 * omega;
            let mass = integrate(|_| 1.0, &f, hi);
            let mean = integrate(|y| y, &f, hi);
            assert!((mass - 1.0).abs() < 1e-9, "K={k}: mass {mass}");
            assert!((mean - f.mean()).abs() < 1e-9, "K={k}: mean {mean}");
            // E[y²] = Ω²(K² + 4K + 2)/(K+1)² for the Rician power gain.
            let second = integrate(|y| y * y, &f, hi);
            let want = omega * omega * (k * k + 4.0 * k + 2.0) / ((k + 1.0) * (k + 1.0));
            assert!((second - want).abs() < 1e-8, "K={k}: E[y²] {second} vs {want}");
        }
    }

    #[test]
    fn pdf_is_finite_for_large_k_and_y() {
        let f = RicianGain::new(60.0, 1.0);
        for y in [0.0, 1.0, 3.0, 50.0, 1e4, 1e8] {
            let p = f.pdf(y);
            assert!(p.is_finite() && p >= 0.0, "pdf({y}) = {p}");
        }
        // K = 0 is the exponential distribution.
        let r = RicianGain::new(0.0, 2.0);
        assert!((r.pdf(1.0) - 0.5 * (-0.5f64).exp()).abs() < 1e-15);
    }

    #[test]
    fn sampler_matches_mean_and_cdf() {
        let f = RicianGain::new(10.0, 1.0);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 200_000;
        let samples: Vec<f64> = (0..n).map(|_| f.sample(&mut rng)).collect();
        let mean = samples.iter().sum::<f64>() / n as f64;
        // sd(y) = Ω·sqrt(2K+1)/(K+1) = 0.4166; 5 standard errors = 0.0047.
        assert!((mean - 1.0).abs() < 0.0047, "sample mean {mean}");
        for y0 in [0.5, 1.0, 1.5] {
            let emp = samples.iter().filter(|&&y| y <= y0).count() as f64 / n as f64;
            let cdf = integrate(|y| if y <= y0 { 1.0 } else { 0.0 }, &f, y0);
            // Binomial sd ≤ 0.5/sqrt(n) = 0.0011; allow 5 sd.
            assert!((emp - cdf).abs() < 0.0056, "F({y0}): empirical {emp}, integral {cdf}");
        }
    }
}
