//! Preparing data for drawing: decimation, empirical CDFs, ranges, bands and tick labels.

/// Which point of each bucket [`decimate`] keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Keep {
    /// The lowest (for figures whose dips matter: SNR, separation).
    Lowest,
    /// The highest (for figures whose peaks matter: tracking error).
    Highest,
}

/// A series decimated for drawing to at most `buckets` + 2 points: the first and the last
/// point and, per bucket of consecutive points, the lowest or the highest, so that no dip
/// (or peak) is lost. Series no longer than `buckets` are returned whole.
pub fn decimate(xs: &[f64], ys: &[f64], buckets: usize, keep: Keep) -> Vec<(f64, f64)> {
    let n = xs.len().min(ys.len());
    let buckets = buckets.max(1);
    if n <= buckets {
        return xs.iter().copied().zip(ys.iter().copied()).take(n).collect();
    }
    let per = n.div_ceil(buckets);
    let mut out = Vec::with_capacity(buckets + 2);
    out.push((xs[0], ys[0]));
    for start in (0..n).step_by(per) {
        let end = (start + per).min(n);
        let pick = (start..end).reduce(|a, b| {
            let better = match keep {
                Keep::Lowest => ys[b] < ys[a],
                Keep::Highest => ys[b] > ys[a],
            };
            if better { b } else { a }
        });
        if let Some(k) = pick {
            out.push((xs[k], ys[k]));
        }
    }
    out.push((xs[n - 1], ys[n - 1]));
    out
}

/// `lo..hi` padded by `frac` of its width on each side (and widened when empty).
pub fn padded(lo: f64, hi: f64, frac: f64) -> std::ops::Range<f64> {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let w = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
    (lo - frac * w)..(hi + frac * w)
}

/// A tick label: integers without decimals, others with at most three significant decimals.
pub fn tick(v: &f64) -> String {
    if (v - v.round()).abs() < 1e-9 * v.abs().max(1.0) {
        format!("{:.0}", v.round())
    } else {
        let digits = (3 - v.abs().log10().floor() as i32).clamp(1, 6) as usize;
        let s = format!("{v:.digits$}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// A tick label for log axes: powers of ten as `1e4` beyond 10⁴ or below 10⁻², else [`tick`].
pub fn log_tick(v: &f64) -> String {
    if *v >= 1e4 || (*v > 0.0 && *v < 1e-2) { format!("{v:.0e}") } else { tick(v) }
}

/// The top of a y range `lo..hi` raised so that a legend of `entries` lines in the upper
/// corner of a plot `plot_px` pixels high covers no data.
pub fn headroom(lo: f64, hi: f64, entries: usize, plot_px: f64) -> f64 {
    let f = ((entries as f64 * 22.0 + 26.0) / plot_px).min(0.6);
    hi + f / (1.0 - f) * (hi - lo)
}

/// The min and max of finite values (`(inf, −inf)` when there are none).
pub fn extent(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)))
}

/// An empirical CDF of sorted values as a step line of at most about `max_points` points:
/// (x, share of values ≤ x).
pub fn ecdf(sorted: &[f64], max_points: usize) -> Vec<(f64, f64)> {
    let n = sorted.len();
    if n == 0 {
        return Vec::new();
    }
    let stride = n.div_ceil(max_points.max(2) / 2).max(1);
    let mut pts = vec![(sorted[0], 0.0)];
    let mut k = 0;
    while k < n {
        let x = sorted[k];
        let prev = pts.last().map_or(0.0, |p| p.1);
        pts.push((x, prev));
        let next = (k + stride).min(n);
        pts.push((x, next as f64 / n as f64));
        k = next;
    }
    pts.push((sorted[n - 1], 1.0));
    pts
}

/// The closed polygon of a band between `lo` and `hi` over `xs`.
pub fn band(xs: &[f64], lo: &[f64], hi: &[f64]) -> Vec<(f64, f64)> {
    xs.iter().zip(lo).map(|(&x, &y)| (x, y)).chain(xs.iter().zip(hi).rev().map(|(&x, &y)| (x, y))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ecdf_steps_reach_one() {
        let v: Vec<f64> = (0..1000).map(|k| k as f64).collect();
        let p = ecdf(&v, 100);
        assert!(p.len() <= 110, "{}", p.len());
        assert_eq!(p.last().unwrap().1, 1.0);
        assert!(p.windows(2).all(|w| w[1].1 >= w[0].1 && w[1].0 >= w[0].0));
        assert_eq!(ecdf(&[2.0], 10), vec![(2.0, 0.0), (2.0, 0.0), (2.0, 1.0), (2.0, 1.0)]);
        assert!(ecdf(&[], 10).is_empty());
    }

    #[test]
    fn decimate_keeps_every_dip_and_peak() {
        let xs: Vec<f64> = (0..10_000).map(f64::from).collect();
        let mut ys: Vec<f64> = xs.iter().map(|x| (x / 500.0).sin()).collect();
        ys[4321] = -5.0;
        ys[777] = 5.0;
        let low = decimate(&xs, &ys, 100, Keep::Lowest);
        assert!(low.len() <= 102);
        assert!(low.contains(&(4321.0, -5.0)));
        assert_eq!((low[0], *low.last().unwrap()), ((0.0, ys[0]), (9999.0, ys[9999])));
        assert!(low.windows(2).all(|w| w[1].0 >= w[0].0));
        assert!(decimate(&xs, &ys, 100, Keep::Highest).contains(&(777.0, 5.0)));
        assert_eq!(decimate(&xs[..50], &ys[..50], 100, Keep::Lowest).len(), 50);
    }
}
