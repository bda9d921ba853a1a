//! Statistics of an experiment's runs: per-planner summaries with confidence intervals, and
//! paired differences between planners flown on the same seeds.
//!
//! With `feature = "serde"` every summary type is `Serialize`, in the form compare.json holds.

use super::RunResult;
use crate::evaluate::continuous::TrackSource;
use crate::evaluate::series::Series;
use crate::plan::PlanStatus;
use crate::scenario::Scenario;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Mean with a 95% confidence interval (Student's t), and the extremes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Summary {
    /// Sample size.
    pub n: usize,
    /// Arithmetic mean (summed in input order); NaN when empty.
    pub mean: f64,
    /// Half-width of the 95% confidence interval of the mean, t(0.975, n−1)·s/√n; `None` for
    /// n < 2, where it is undefined.
    pub ci95: Option<f64>,
    /// Sample standard deviation (n − 1 in the denominator); `None` for n < 2.
    pub sd: Option<f64>,
    /// Smallest value; NaN when empty.
    pub min: f64,
    /// Largest value; NaN when empty.
    pub max: f64,
}

impl Summary {
    /// (mean, half-width of the 95% CI), the half-width 0 where it is undefined (fewer than 2
    /// values): what a figure draws as a point and its band.
    pub fn mean_ci(&self) -> (f64, f64) {
        (self.mean, self.ci95.unwrap_or(0.0))
    }
}

/// Summarises values.
pub fn summarize(values: &[f64]) -> Summary {
    let n = values.len();
    if n == 0 {
        return Summary { n, mean: f64::NAN, ci95: None, sd: None, min: f64::NAN, max: f64::NAN };
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let (sd, ci95) = if n < 2 {
        (None, None)
    } else {
        let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64;
        let sd = var.sqrt();
        let t = StudentsT::new(0.0, 1.0, (n - 1) as f64).map_or(f64::NAN, |d| d.inverse_cdf(0.975));
        (Some(sd), Some(t * sd / (n as f64).sqrt()))
    };
    Summary {
        n,
        mean,
        ci95,
        sd,
        min: values.iter().copied().fold(f64::INFINITY, f64::min),
        max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    }
}

/// Nearest-rank percentile (p in (0, 1]) of unsorted values; NaN when empty.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v[((p * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1]
}

/// Plan-time percentiles, ms (nearest rank).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlanMs {
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Maximum.
    pub max: f64,
}

impl PlanMs {
    /// The percentiles of `ms` (NaN when empty).
    pub fn of(ms: &[f64]) -> Self {
        Self { median: percentile(ms, 0.5), p95: percentile(ms, 0.95), max: percentile(ms, 1.0) }
    }
}

/// Between-slot figures across runs ([`crate::evaluate::continuous`]).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ContinuousSummary {
    /// Where the first run's fine instants came from: the flown track or (13)'s segments;
    /// `None` without runs. compare.json writes its word (`flight`, `segments`, or `""`).
    #[cfg_attr(feature = "serde", serde(serialize_with = "source_word"))]
    pub source: Option<TrackSource>,
    /// The fine step, s.
    pub step_s: f64,
    /// The continuous eavesdropping ratio across runs.
    pub eavesdropping_time_ratio: Summary,
    /// The smallest between-slot SNR margin of any run, dB.
    pub min_snr_margin_db: f64,
    /// The smallest between-slot separation of any run, m (`None` for a lone UAV).
    pub min_separation_m: Option<f64>,
    /// Each run's largest tracking error, across runs, m.
    pub max_tracking_error_m: Summary,
    /// Fine samples breaking a bound of (1), over all runs (`None` for segments).
    pub bounds_violations: Option<usize>,
}

/// A planner's figures across runs: what compare.json holds per planner.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlannerSummary {
    /// Planner name.
    pub planner: String,
    /// Runs.
    pub runs: usize,
    /// E across runs.
    pub eavesdropping_ratio: Summary,
    /// D across runs.
    pub mean_disguise: Summary,
    /// (9) across runs.
    pub objective: Summary,
    /// Each run's smallest SNR margin at slots, dB, across runs.
    pub min_snr_margin_db: Summary,
    /// Intervals failing (10)–(12), over all runs (evaluator).
    pub infeasible_intervals: usize,
    /// Intervals flown, over all runs.
    pub intervals: usize,
    /// Runs with at least one infeasible interval.
    pub runs_with_infeasible: usize,
    /// Intervals the planner reported infeasible (its fallback flew).
    pub planner_infeasible_intervals: usize,
    /// Intervals flown feasible but not certified (`rrt`).
    pub uncertified_intervals: usize,
    /// Intervals proven optimal (complete search).
    pub optimal_intervals: usize,
    /// Largest optimality gap reported (complete search) over intervals with a plan (an
    /// interval without one has an infinite gap and counts as infeasible).
    pub max_gap: Option<f64>,
    /// Largest optimality gap relative to its interval's (9) (the planner's claim), over the same
    /// intervals.
    pub max_relative_gap: Option<f64>,
    /// Plan time per interval over all runs, ms.
    pub plan_ms: PlanMs,
    /// The between-slot figures across runs.
    pub continuous: ContinuousSummary,
}

impl PlannerSummary {
    /// Summarises the runs of the planner named `planner` among `results` (in their order).
    pub fn of(planner: &str, results: &[RunResult]) -> Self {
        let rs: Vec<&RunResult> = results.iter().filter(|r| r.planner == planner).collect();
        let stat = |f: &dyn Fn(&RunResult) -> f64| summarize(&rs.iter().map(|r| f(r)).collect::<Vec<_>>());
        let ms: Vec<f64> = rs.iter().flat_map(|r| r.plan_ms()).collect();
        Self {
            planner: planner.to_string(),
            runs: rs.len(),
            eavesdropping_ratio: stat(&|r| r.evaluation.eavesdropping_ratio),
            mean_disguise: stat(&|r| r.evaluation.mean_disguise),
            objective: stat(&|r| r.evaluation.objective),
            min_snr_margin_db: stat(&|r| r.evaluation.min_snr_margin_db),
            infeasible_intervals: rs.iter().map(|r| r.evaluation.infeasible_intervals).sum(),
            intervals: rs.iter().map(|r| r.intervals.len()).sum(),
            runs_with_infeasible: rs.iter().filter(|r| r.evaluation.infeasible_intervals > 0).count(),
            planner_infeasible_intervals: rs.iter().map(|r| r.planner_infeasible()).sum(),
            uncertified_intervals: rs.iter().map(|r| r.uncertified()).sum(),
            optimal_intervals: rs
                .iter()
                .map(|r| r.intervals.iter().filter(|i| i.status == PlanStatus::Optimal).count())
                .sum(),
            max_gap: rs
                .iter()
                .flat_map(|r| r.intervals.iter().filter_map(|i| i.search.map(|s| s.gap)))
                .filter(|g| g.is_finite())
                .reduce(f64::max),
            max_relative_gap: rs
                .iter()
                .flat_map(|r| r.intervals.iter().filter_map(|i| i.search.map(|s| s.gap / i.claim.objective.abs())))
                .filter(|g| g.is_finite())
                .reduce(f64::max),
            plan_ms: PlanMs::of(&ms),
            continuous: ContinuousSummary {
                source: rs.first().map(|r| r.continuous.source),
                step_s: rs.first().map_or(f64::NAN, |r| r.continuous.step_s),
                eavesdropping_time_ratio: stat(&|r| r.continuous.eavesdropping_time_ratio),
                min_snr_margin_db: rs.iter().map(|r| r.continuous.min_snr_margin_db).fold(f64::INFINITY, f64::min),
                min_separation_m: rs.iter().filter_map(|r| r.continuous.min_separation_m).reduce(f64::min),
                max_tracking_error_m: stat(&|r| r.continuous.max_tracking_error_m),
                bounds_violations: rs
                    .iter()
                    .map(|r| r.continuous.bounds.map(|b| b.violations))
                    .try_fold(0, |acc, v| v.map(|v| acc + v)),
            },
        }
    }

    /// One summary per planner named in `planners`, in that order.
    pub fn all(planners: &[&str], results: &[RunResult]) -> Vec<Self> {
        planners.iter().map(|p| Self::of(p, results)).collect()
    }
}

/// A figure of one run that planners are compared on, paired by run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum Metric {
    /// E, the eavesdropping ratio of (10).
    #[cfg_attr(feature = "serde", serde(rename = "E"))]
    E,
    /// D, the mean disguise of (7).
    #[cfg_attr(feature = "serde", serde(rename = "D"))]
    D,
    /// The objective (9), summed over intervals.
    #[cfg_attr(feature = "serde", serde(rename = "objective"))]
    Objective,
    /// The run's smallest SNR margin of (10) at slots, dB.
    #[cfg_attr(feature = "serde", serde(rename = "min_snr_margin_db"))]
    MinSnrMarginDb,
}

impl Metric {
    /// The metrics `umbra compare` pairs: E, then D.
    pub const COMPARED: [Metric; 2] = [Metric::E, Metric::D];

    /// The metric's name in tables and compare.json: `E`, `D`, `objective`, `min_snr_margin_db`.
    pub fn name(self) -> &'static str {
        match self {
            Metric::E => "E",
            Metric::D => "D",
            Metric::Objective => "objective",
            Metric::MinSnrMarginDb => "min_snr_margin_db",
        }
    }

    /// The metric's value for one run.
    pub fn of(self, r: &RunResult) -> f64 {
        let e = &r.evaluation;
        match self {
            Metric::E => e.eavesdropping_ratio,
            Metric::D => e.mean_disguise,
            Metric::Objective => e.objective,
            Metric::MinSnrMarginDb => e.min_snr_margin_db,
        }
    }
}

impl std::fmt::Display for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The difference `b − a` of one metric between two planners, paired by run (runs of the same
/// index share their seed, so they face the same random streams of the scenario).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PairedDifference {
    /// The metric.
    pub metric: Metric,
    /// The baseline planner.
    pub a: String,
    /// The planner compared with it.
    pub b: String,
    /// The per-run differences b − a, summarised (mean, 95% CI, …): a CI that excludes 0 says the
    /// planners differ on this metric at the 5% level.
    pub difference: Summary,
}

/// What a paired difference says at the 5% level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The 95% CI of b − a lies above 0.
    Greater,
    /// The 95% CI of b − a lies below 0.
    Less,
    /// The 95% CI of b − a contains 0.
    NoDifference,
    /// Fewer than 2 paired runs: no CI.
    Undefined,
}

impl Verdict {
    /// As compare.md writes it: `b > a`, `b < a`, `no`, `–`.
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Greater => "b > a",
            Verdict::Less => "b < a",
            Verdict::NoDifference => "no",
            Verdict::Undefined => "–",
        }
    }
}

impl PairedDifference {
    /// Whether b differs from a: mean − CI > 0, mean + CI < 0, or neither.
    pub fn verdict(&self) -> Verdict {
        let d = &self.difference;
        match d.ci95 {
            Some(c) if d.mean - c > 0.0 => Verdict::Greater,
            Some(c) if d.mean + c < 0.0 => Verdict::Less,
            Some(_) => Verdict::NoDifference,
            None => Verdict::Undefined,
        }
    }
}

/// `b − a` of `metric` over the runs both planners flew with the same run index and seed,
/// in run order; `None` when they share no run.
pub fn paired_difference(results: &[RunResult], a: &str, b: &str, metric: Metric) -> Option<PairedDifference> {
    let mut runs_a: Vec<&RunResult> = results.iter().filter(|r| r.planner == a).collect();
    runs_a.sort_by_key(|r| r.run);
    let diffs: Vec<f64> = runs_a
        .iter()
        .filter_map(|ra| {
            results
                .iter()
                .find(|rb| rb.planner == b && rb.run == ra.run && rb.seed == ra.seed)
                .map(|rb| metric.of(rb) - metric.of(ra))
        })
        .collect();
    (!diffs.is_empty()).then(|| PairedDifference {
        metric,
        a: a.to_string(),
        b: b.to_string(),
        difference: summarize(&diffs),
    })
}

/// The paired differences of every planner in `results` other than `baseline` (in the order
/// they first appear) against `baseline`, each of `metrics` in turn.
pub fn paired(results: &[RunResult], baseline: &str, metrics: &[Metric]) -> Vec<PairedDifference> {
    let mut others: Vec<&str> = Vec::new();
    for r in results {
        if r.planner != baseline && !others.contains(&r.planner.as_str()) {
            others.push(&r.planner);
        }
    }
    others
        .iter()
        .flat_map(|b| metrics.iter().filter_map(move |&m| paired_difference(results, baseline, b, m)))
        .collect()
}

/// Every g_ij of (7) over every UAV, node, step and run of `runs`, sorted: the sample of a
/// disguise CDF. A run whose trajectory does not fit `scenario` adds nothing.
pub fn pooled_disguise(scenario: &Scenario, runs: &[&RunResult]) -> Vec<f64> {
    let mut all = Vec::new();
    for r in runs {
        if let Ok(s) = Series::new(scenario, &r.trajectory) {
            all.extend(s.disguise.iter().flatten().flatten().copied());
        }
    }
    all.sort_by(f64::total_cmp);
    all
}

/// [`ContinuousSummary::source`] as compare.json writes it: the word, or `""` without runs.
#[cfg(feature = "serde")]
fn source_word<S: serde::Serializer>(source: &Option<TrackSource>, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(source.map_or("", TrackSource::word))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_by_hand() {
        // Values 1..=5: mean 3, s = √2.5 = 1.5811; t(0.975, 4) = 2.7764; half-width 1.9632.
        let s = summarize(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(s.mean, 3.0);
        assert!((s.sd.unwrap() - 2.5f64.sqrt()).abs() < 1e-12);
        assert!((s.ci95.unwrap() - 2.776_445 * 2.5f64.sqrt() / 5f64.sqrt()).abs() < 1e-5);
        assert_eq!((s.min, s.max), (1.0, 5.0));
        assert!(summarize(&[]).mean.is_nan());
        assert_eq!(percentile(&[5.0, 1.0, 3.0, 2.0, 4.0], 0.5), 3.0);
        assert_eq!(percentile(&[5.0, 1.0, 3.0, 2.0, 4.0], 0.95), 5.0);
    }

    /// Runs of `planner` with run indices 0.. and seeds 1.., E and D as given (the rest of
    /// each run is one flown run of Case 1, cloned).
    fn runs(planner: &str, e: &[f64], d: &[f64]) -> Vec<RunResult> {
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        s.mission.intervals = 1;
        let template = super::super::fly_one(&s, &crate::scenario::PlannerKind::Random.into(), 0).unwrap();
        e.iter()
            .zip(d)
            .enumerate()
            .map(|(k, (&e, &d))| {
                let mut r = template.clone();
                r.planner = planner.to_string();
                (r.run, r.seed) = (k, 1 + k as u64);
                (r.evaluation.eavesdropping_ratio, r.evaluation.mean_disguise) = (e, d);
                r
            })
            .collect()
    }

    #[test]
    fn paired_differences_by_hand() {
        let mut results = runs("a", &[0.5, 0.5, 0.5], &[10.0, 12.0, 14.0]);
        results.extend(runs("b", &[0.75, 0.75, 0.75], &[11.0, 14.0, 15.0]));
        results.extend(runs("c", &[0.25, 0.5, 0.75], &[9.0, 11.0, 13.0]));
        // D of b − a: 1, 2, 1. Mean 4/3, s = √(1/3); t(0.975, 2) = 4.302653, so the half-width
        // is 4.302653·√(1/3)/√3 = 4.302653/3 = 1.434218: the interval holds 0.
        let d = paired_difference(&results, "a", "b", Metric::D).unwrap();
        assert_eq!((d.metric, d.difference.n), (Metric::D, 3));
        assert!((d.difference.mean - 4.0 / 3.0).abs() < 1e-12);
        assert!((d.difference.sd.unwrap() - (1.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!((d.difference.ci95.unwrap() - 4.302_653 / 3.0).abs() < 1e-6);
        assert_eq!(d.verdict(), Verdict::NoDifference);
        // E of b − a: 0.25 each run, sd 0: b > a. D of c − a: −1 each run: c < a.
        let e = paired_difference(&results, "a", "b", Metric::E).unwrap();
        assert_eq!((e.difference.mean, e.difference.ci95), (0.25, Some(0.0)));
        assert_eq!(e.verdict(), Verdict::Greater);
        assert_eq!(paired_difference(&results, "a", "c", Metric::D).unwrap().verdict(), Verdict::Less);
        // Every other planner against the baseline, E then D.
        let all: Vec<(String, Metric)> =
            paired(&results, "a", &Metric::COMPARED).into_iter().map(|p| (p.b, p.metric)).collect();
        let want = [("b", Metric::E), ("b", Metric::D), ("c", Metric::E), ("c", Metric::D)];
        assert_eq!(all, want.map(|(b, m)| (b.to_string(), m)));
        // A run of b with another seed has no partner: one pair is left, without a CI.
        let mut shifted = results.clone();
        shifted[4].seed += 100;
        shifted[5].seed += 100;
        let one = paired_difference(&shifted, "a", "b", Metric::D).unwrap();
        assert_eq!((one.difference.n, one.difference.mean, one.verdict()), (1, 1.0, Verdict::Undefined));
        assert!(paired_difference(&results, "a", "nobody", Metric::D).is_none());
        assert_eq!(Verdict::Less.text(), "b < a");
    }

    #[test]
    fn pooled_disguise_is_every_g_of_every_run_sorted() {
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        s.mission.intervals = 1;
        let r = runs("a", &[1.0, 1.0], &[1.0, 1.0]);
        let series = Series::new(&s, &r[0].trajectory).unwrap();
        let one: usize = series.disguise.iter().flatten().flatten().count();
        let pooled = pooled_disguise(&s, &[&r[0], &r[1]]);
        assert_eq!(pooled.len(), 2 * one);
        assert!(pooled.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn one_run_has_no_confidence_interval() {
        let s = summarize(&[4.0]);
        assert_eq!((s.n, s.mean, s.ci95, s.sd), (1, 4.0, None, None));
    }
}
