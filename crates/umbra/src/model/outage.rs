//! Outage under Rician fading: how often the MRC-combined SNR falls below C.
//!
//! With MRC of independent links, the instantaneous combined SNR at node j is
//! F_j = Σ_i w_ij·y'_ij, where w_ij = P·G0·Ω/(σ0²·d_ij^a) is link i's mean SNR (one term of (3))
//! and y'_ij = y_ij/Ω are independent Rician power gains of factor K and unit mean. Each
//! w·y' is (w/(2(K+1)))·χ'²₂(2K), a scaled non-central χ² with 2 degrees of freedom, so F_j is a
//! weighted sum of non-central χ² variables with Laplace transform (O4)
//!
//!   Λ(s) = E[e^(−s·F)] = Π_i (K+1)/(K+1+w_i·s) · exp(−K·w_i·s/(K+1+w_i·s)).
//!
//! - [`outage_probability`]: P(F < C) exactly (to about 1e-12), by numerical inversion of the
//!   characteristic function: the Bromwich (Gil-Pelaez) integral (O5)
//!   P(F < C) = (1/2πi)∫ e^(sC)·Λ(s)/s ds, taken on the parabola s(θ) = μ(1 + iθ)² through the
//!   saddlepoint μ, which turns it into (2/π)∫₀^∞ Re[e^(s(θ)C)·Λ(s(θ))/(1 + iθ)] dθ with
//!   Gaussian decay, evaluated by the trapezoidal rule with the step halved until two results
//!   agree.
//! - [`chernoff_bound`]: the Chernoff bound min_{s>0} e^(sC)·Λ(s) ≥ P(F < C) (O6), cheap and
//!   conservative, which planner `rrt` plans against.
//! - [`single_link_factor`]: the mean-SNR factor r with which one link's Chernoff bound is ε.
//!   Because log E[e^(−s·w·y')] is convex in w and 0 at w = 0, it is superadditive, so the
//!   bound of any team whose mean SNRs sum to r·C is at most ε: Σ_i w_i ≥ r·C is a sufficient
//!   condition for the outage criterion (O7). Jensen's inequality gives a necessary one for the
//!   bound: e^(sC)·Λ(s) ≥ e^(s(C − Σ w_i)), so a bound below 1 needs Σ_i w_i > C.

use num_complex::Complex64;
use rand::Rng;

/// The normalised weights u_i = w_i/C of the links that contribute (w_i > 0).
fn normalised(terms: &[f64], threshold: f64) -> Vec<f64> {
    terms.iter().filter(|&&w| w > 0.0).map(|&w| w / threshold).collect()
}

/// log Λ(s) for the normalised weights (threshold 1), real s ≥ 0.
fn log_laplace(u: &[f64], k: f64, s: f64) -> f64 {
    u.iter()
        .map(|&w| {
            let z = w * s / (k + 1.0);
            -z.ln_1p() - k * z / (1.0 + z)
        })
        .sum()
}

/// log Λ(s) for complex s.
fn log_laplace_c(u: &[f64], k: f64, s: Complex64) -> Complex64 {
    let mut acc = Complex64::new(0.0, 0.0);
    for &w in u {
        // z = w·s/(K+1); each factor is exp(−ln(1 + z) − K·z/(1 + z)).
        let z = s * (w / (k + 1.0));
        let one_z = Complex64::new(1.0 + z.re, z.im);
        acc = acc - one_z.ln() - (z * k) / one_z;
    }
    acc
}

/// The saddlepoint s* > 0 of e^s·Λ(s) (threshold 1), where the tilted mean
/// Σ_i (u_i/(K+1))·(1/(1 + z_i) + K/(1 + z_i)²) (z_i = u_i·s/(K+1)) equals 1; 0 when the mean Σ u_i is at
/// most 1. Newton's method from 0 on a decreasing convex function never overshoots.
fn saddlepoint(u: &[f64], k: f64) -> f64 {
    let mean: f64 = u.iter().sum();
    if mean <= 1.0 {
        return 0.0;
    }
    let mut s = 0.0f64;
    for _ in 0..200 {
        let (mut f, mut df) = (-1.0, 0.0);
        for &w in u {
            let a = w / (k + 1.0);
            let d = 1.0 / (1.0 + a * s);
            f += a * (d + k * d * d);
            df -= a * a * (d * d + 2.0 * k * d * d * d);
        }
        let next = s - f / df;
        if !(next.is_finite()) || next <= s * (1.0 + 1e-15) {
            break;
        }
        s = next;
    }
    s
}

/// The Chernoff bound on P(F < C), F = Σ_i w_i·y'_i with Rician factor `k` (terms: the links'
/// mean SNRs w_i, linear; `threshold`: C, linear): min_{s≥0} e^(sC)·Λ(s), at most 1. (O6)
///
/// Always at least the exact probability (any s gives a bound; the minimiser only tightens it).
pub fn chernoff_bound(terms: &[f64], k: f64, threshold: f64) -> f64 {
    let u = normalised(terms, threshold);
    if u.is_empty() {
        return 1.0;
    }
    let s = saddlepoint(&u, k);
    if s <= 0.0 {
        return 1.0;
    }
    // A relative 1e-12 above the computed value covers its rounding.
    ((s + log_laplace(&u, k, s)).exp() * (1.0 + 1e-12)).min(1.0)
}

/// P(F < C) exactly, F = Σ_i w_i·y'_i with Rician factor `k` (terms: the links' mean SNRs w_i,
/// linear; `threshold`: C, linear), by inversion of the characteristic function (O5); see the
/// [module docs](self). 1 with no link.
pub fn outage_probability(terms: &[f64], k: f64, threshold: f64) -> f64 {
    let u = normalised(terms, threshold);
    if u.is_empty() {
        return 1.0;
    }
    // The contour crosses the real axis at μ: the saddlepoint, or far enough right that the
    // Gaussian decay e^(μ(1 − θ²)) dominates the essential singularities at s = −(K+1)/u_i. Where
    // it passes one, |Λ| ≤ e^(−NK + Σ_i K/(2·|Im z_i|)) (z_i = u_i·s/(K+1)) while
    // |e^s| = e^(−(K+1)/u_i); with N links alike the product's exponent is at most
    // N²K²/(64μ) − NK, which μ ≥ NK/16 keeps at −3NK/4 or below. Links of very different means
    // pass their singularities apart, so N counts the links alike: (Σ u_i)²/Σ u_i².
    let n_alike = u.iter().sum::<f64>().powi(2) / u.iter().map(|x| x * x).sum::<f64>();
    let mu = saddlepoint(&u, k).max(1.0).max(n_alike * k / 16.0);
    let f = |theta: f64| -> f64 {
        let s = Complex64::new(mu * (1.0 - theta * theta), 2.0 * mu * theta);
        let e = s + log_laplace_c(&u, k, s) - Complex64::new(1.0, theta).ln();
        e.exp().re
    };
    let scale = f(0.0).abs().max(f64::MIN_POSITIVE);
    // Far enough that the integrand is below 1e-18 of its value at the saddle: |e^s| alone
    // falls as e^(μ(1 − θ²)), and |Λ| only decreases away from it.
    let theta_max = (1.0 + (42.0 + (1.0f64).max(1.0 / scale).ln().max(0.0)) / mu).sqrt() * 1.5;
    let mut h = (0.5 / mu.sqrt()).min(0.5 / mu).min(0.25);
    let trapezoid = |h: f64| -> f64 {
        let n = (theta_max / h).ceil() as usize;
        let mut sum = 0.5 * f(0.0);
        for j in 1..=n {
            sum += f(j as f64 * h);
        }
        sum * h
    };
    let mut prev = trapezoid(h);
    for _ in 0..12 {
        h *= 0.5;
        // The new points only: T(h/2) = T(h)/2 + (h/2)·Σ f at the midpoints.
        let n = (theta_max / (2.0 * h)).ceil() as usize;
        let mid: f64 = (0..n).map(|j| f((2 * j + 1) as f64 * h)).sum();
        let next = 0.5 * prev + h * mid;
        let done = (next - prev).abs() <= 1e-15 * scale.max(next.abs()) + 1e-300;
        prev = next;
        if done {
            break;
        }
    }
    (2.0 / std::f64::consts::PI * prev).clamp(0.0, 1.0)
}

/// The factor r ≥ 1 such that one link of mean SNR r·C has a Chernoff bound (O6) of at most
/// `epsilon` (Rician factor `k`): by (O7), any team whose mean SNRs sum to at least r·C meets
/// the outage criterion P(F < C) ≤ ε. Found by bisection, rounded up.
pub fn single_link_factor(k: f64, epsilon: f64) -> f64 {
    let bound = |r: f64| chernoff_bound(&[r], k, 1.0);
    let (mut lo, mut hi) = (1.0f64, 2.0f64);
    while bound(hi) > epsilon && hi < 1e12 {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..100 {
        let mid = (lo * hi).sqrt();
        if bound(mid) > epsilon {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi / lo < 1.0 + 1e-13 {
            break;
        }
    }
    hi
}

/// The outage criterion P(F_j < C) ≤ ε, as a planner checks it: with the Chernoff bound (O6),
/// so that a plan that meets it meets the exact criterion too.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutageLimit {
    /// K, the Rician factor of every link.
    pub rician_k: f64,
    /// ε, the largest outage probability allowed.
    pub max: f64,
}

impl OutageLimit {
    /// Whether links of mean SNRs `terms` (linear) meet P(F < C) ≤ ε at C = `threshold_db`, by
    /// the Chernoff bound.
    pub fn meets(&self, terms: &[f64], threshold_db: f64) -> bool {
        let c = super::channel::db_to_linear(threshold_db);
        // Jensen: the bound is 1 unless the mean exceeds C; skip the minimisation then.
        terms.iter().sum::<f64>() > c && chernoff_bound(terms, self.rician_k, c) <= self.max
    }
}

/// Draws `draws` fading realisations of F = Σ_i w_i·y'_i and counts those with F ≥ C (decoded).
pub fn decoded_draws<R: Rng + ?Sized>(terms: &[f64], k: f64, threshold: f64, draws: usize, rng: &mut R) -> usize {
    let gain = super::rician::RicianGain::new(k, 1.0);
    (0..draws).filter(|_| terms.iter().map(|w| w * gain.sample(rng)).sum::<f64>() >= threshold).count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// 1 − Q1(a, b) by the Poisson–gamma series: P(y' < q) for one link, with a² = 2K and
    /// b² = 2(K+1)q, is Σ_n e^(−K)·K^n/n!·P(n+1, (K+1)q), P the regularised lower incomplete
    /// gamma function (statrs), all terms positive.
    fn marcum_cdf(k: f64, q: f64) -> f64 {
        let x = (k + 1.0) * q;
        let mut total = 0.0;
        let mut log_w = -k; // log of e^(−K)·K^n/n!
        for n in 0..2000 {
            if n > 0 {
                log_w += k.ln() - (n as f64).ln();
            }
            let term = log_w.exp() * statrs::function::gamma::gamma_lr((n + 1) as f64, x);
            total += term;
            if n as f64 > k && term < 1e-18 {
                break;
            }
            if k == 0.0 {
                break;
            }
        }
        total
    }

    #[test]
    fn one_link_agrees_with_the_marcum_q_closed_form() {
        let mut worst: f64 = 0.0;
        for k in [0.0, 0.5, 1.0, 3.0, 10.0, 20.0, 40.0, 60.0, 100.0] {
            for q in [0.01, 0.05, 0.2, 0.4, 0.6, 0.8, 0.95, 1.0, 1.2, 1.6, 2.5, 4.0] {
                let exact = outage_probability(&[1.0 / q], k, 1.0);
                let reference = marcum_cdf(k, q);
                worst = worst.max((exact - reference).abs());
                assert!((exact - reference).abs() < 1e-9, "K {k}, q {q}: {exact} vs {reference}");
                // The Chernoff bound lies above.
                assert!(chernoff_bound(&[1.0 / q], k, 1.0) >= exact, "K {k} q {q}");
            }
        }
        eprintln!("largest |difference| from the one-link closed form: {worst:e}");
        assert!(worst < 1e-11, "worst one-link error {worst}");
        // Scale invariance: only w/C matters.
        let a = outage_probability(&[3.0], 10.0, 2.0);
        let b = outage_probability(&[1.5], 10.0, 1.0);
        assert!((a - b).abs() < 1e-14);
    }

    /// P(Σ λ_i χ'²_2(2K) < x) by Ruben's series of central χ² distributions (an independent
    /// exact method, with β = min λ_i so that every coefficient is positive and they sum to 1).
    fn ruben(terms: &[f64], k: f64, x: f64) -> f64 {
        let lambda: Vec<f64> = terms.iter().map(|w| w / (2.0 * (k + 1.0))).collect();
        let beta = lambda.iter().copied().fold(f64::INFINITY, f64::min);
        let n = 2.0 * lambda.len() as f64;
        let delta = 2.0 * k;
        let mut a = vec![lambda.iter().map(|l| beta / l).product::<f64>() * (-0.5 * delta * lambda.len() as f64).exp()];
        let g = |j: usize| -> f64 {
            lambda
                .iter()
                .map(|l| {
                    let r = 1.0 - beta / l;
                    2.0 * r.powi(j as i32) + j as f64 * delta * (beta / l) * r.powi(j as i32 - 1)
                })
                .sum()
        };
        let gs: Vec<f64> = (1..4000).map(g).collect();
        let mut total = a[0] * statrs::function::gamma::gamma_lr(n / 2.0, x / (2.0 * beta));
        let mut mass = a[0];
        for j in 1..4000 {
            let next = (0..j).map(|r| gs[j - r - 1] * a[r]).sum::<f64>() / (2.0 * j as f64);
            a.push(next);
            mass += next;
            total += next * statrs::function::gamma::gamma_lr(n / 2.0 + j as f64, x / (2.0 * beta));
            if 1.0 - mass < 1e-16 {
                break;
            }
        }
        total
    }

    #[test]
    fn weighted_sums_agree_with_rubens_series() {
        let mut rng = crate::rng::UmbraRng::seed_from_u64(5);
        let mut worst: f64 = 0.0;
        for _ in 0..200 {
            let n = rng.random_range(1..7);
            let k = rng.random_range(0.0..50.0);
            // Means within a factor 10 of each other, so that the series converges in a few
            // hundred terms.
            let terms: Vec<f64> = (0..n).map(|_| rng.random_range(0.3..3.0)).collect();
            let c = rng.random_range(0.15..1.3) * terms.iter().sum::<f64>();
            let (exact, reference) = (outage_probability(&terms, k, c), ruben(&terms, k, c));
            worst = worst.max((exact - reference).abs());
            assert!((exact - reference).abs() < 1e-10, "{terms:?} K {k} C {c}: {exact} vs {reference}");
        }
        eprintln!("largest |difference| from Ruben's series over 200 link sets: {worst:e}");
        assert!(worst < 1e-11, "worst {worst}");
    }

    #[test]
    fn rayleigh_sums_by_hand() {
        // K = 0: y' is exponential with mean 1. One link: P(w·y' < C) = 1 − e^(−C/w).
        let p = outage_probability(&[2.0], 0.0, 1.0);
        assert!((p - (1.0 - (-0.5f64).exp())).abs() < 1e-12, "{p}");
        // Two links of means 2 and 3: hypoexponential, P(F < 1) = 1 − (3e^(−1/3) − 2e^(−1/2))/(3 − 2).
        let want = 1.0 - (3.0 * (-1.0f64 / 3.0).exp() - 2.0 * (-0.5f64).exp());
        let p = outage_probability(&[2.0, 3.0], 0.0, 1.0);
        assert!((p - want).abs() < 1e-12, "{p} vs {want}");
        // Chernoff for one Rayleigh link: min_s e^s/(1 + w·s), at s = 1 − 1/w, is e^(1 − 1/w)/w.
        let cb = chernoff_bound(&[2.0], 0.0, 1.0);
        assert!((cb - (0.5f64).exp() / 2.0).abs() < 1e-12, "{cb}");
        // No link, or a mean below C: the bound is trivial.
        assert_eq!(outage_probability(&[], 10.0, 1.0), 1.0);
        assert_eq!(chernoff_bound(&[0.9], 10.0, 1.0), 1.0);
    }

    #[test]
    fn the_chernoff_bound_is_conservative_and_the_single_link_factor_sufficient() {
        let mut rng = crate::rng::UmbraRng::seed_from_u64(11);
        for _ in 0..300 {
            let n = rng.random_range(1..7);
            let k = rng.random_range(0.0..30.0);
            let terms: Vec<f64> = (0..n).map(|_| rng.random_range(0.05..3.0)).collect();
            let c = rng.random_range(0.2..2.0) * terms.iter().sum::<f64>();
            let exact = outage_probability(&terms, k, c);
            let cb = chernoff_bound(&terms, k, c);
            assert!(cb >= exact - 1e-12, "{terms:?} K {k} C {c}: bound {cb} < exact {exact}");
            // (O7): the single-link bound at the sum is at least the team's.
            let sum: f64 = terms.iter().sum();
            assert!(chernoff_bound(&[sum], k, c) >= cb * (1.0 - 1e-9), "{terms:?} K {k}");
        }
        for k in [0.0, 1.0, 10.0, 40.0] {
            for eps in [0.01, 0.05, 0.2] {
                let r = single_link_factor(k, eps);
                assert!(chernoff_bound(&[r], k, 1.0) <= eps);
                assert!(chernoff_bound(&[r * (1.0 - 1e-9)], k, 1.0) > eps * (1.0 - 1e-6));
                // A team of three links summing to r·C: outage at most ε.
                assert!(outage_probability(&[0.2 * r, 0.3 * r, 0.5 * r], k, 1.0) <= eps);
            }
        }
    }

    /// 1000 random link sets, each against `draws` seeded Monte Carlo draws: how many fall outside
    /// the 99.9 % Wilson interval of their empirical frequency, and the largest |z|.
    fn monte_carlo(sets: usize, draws: usize) -> (usize, f64) {
        use rayon::prelude::*;
        let z999 = 3.290_526_731_491_926; // the 0.9995 standard normal quantile
        let results: Vec<(bool, f64)> = (0..sets)
            .into_par_iter()
            .map(|set| {
                let mut rng = crate::rng::Streams::new(2024).rng(crate::rng::Purpose::Other, set, 0);
                let n = rng.random_range(1..7);
                let k = rng.random_range(0.0..25.0);
                let terms: Vec<f64> = (0..n).map(|_| rng.random_range(0.05..3.0)).collect();
                // Thresholds from far below the mean to above it: outages from ~1e-4 to ~0.9.
                let c = rng.random_range(0.15..1.3) * terms.iter().sum::<f64>();
                let p = outage_probability(&terms, k, c);
                let below = draws - decoded_draws(&terms, k, c, draws, &mut rng);
                let phat = below as f64 / draws as f64;
                let nf = draws as f64;
                let centre = (phat + z999 * z999 / (2.0 * nf)) / (1.0 + z999 * z999 / nf);
                let half =
                    z999 / (1.0 + z999 * z999 / nf) * (phat * (1.0 - phat) / nf + z999 * z999 / (4.0 * nf * nf)).sqrt();
                let inside = (p - centre).abs() <= half;
                if !inside {
                    eprintln!(
                        "set {set}: K {k:.3} terms {terms:?} C {c:.4}: exact {p:e} mc {phat:e} cb {:e}",
                        chernoff_bound(&terms, k, c)
                    );
                }
                let z = (phat - p) / (p * (1.0 - p) / nf).sqrt().max(1e-300);
                (inside, z.abs())
            })
            .collect();
        let outside = results.iter().filter(|r| !r.0).count();
        let worst = results.iter().map(|r| r.1).fold(0.0, f64::max);
        (outside, worst)
    }

    #[test]
    fn agrees_with_monte_carlo_on_random_link_sets() {
        // Short form: 200 sets × 20 000 draws. Under agreement each set falls outside its
        // 99.9 % interval with probability 0.001: 0.2 expected, ≥ 3 has probability 0.001.
        let (outside, worst) = monte_carlo(200, 20_000);
        assert!(outside <= 2, "{outside} of 200 sets outside their 99.9 % interval (worst |z| {worst:.2})");
    }

    #[test]
    #[ignore = "long: 1000 link sets × 10⁶ draws (about a minute on two cores)"]
    fn agrees_with_monte_carlo_on_1000_link_sets_of_a_million_draws() {
        // 1 expected outside; ≥ 5 has probability 0.004 under agreement.
        let (outside, worst) = monte_carlo(1000, 1_000_000);
        eprintln!("{outside} of 1000 sets outside their 99.9 % interval; worst |z| {worst:.2}");
        assert!(outside <= 4, "{outside} of 1000 sets outside their 99.9 % interval (worst |z| {worst:.2})");
    }
}
