//! compare.md and sweep.md: the Markdown tables `umbra compare` and `umbra sweep` print and
//! write.

use crate::evaluate::continuous::TrackSource;
use crate::experiment::{Comparison, PairedDifference, PlannerSummary, Summary, SweepPoint, run_seed};
use crate::scenario::Scenario;
use std::fmt::Write as _;

/// `0.987 ± 0.004`, or `0.987 ± –` when the interval is undefined (fewer than 2 runs).
pub fn pm(s: &Summary, digits: usize) -> String {
    match s.ci95 {
        Some(c) => format!("{:.*} ± {:.*}", digits, s.mean, digits, c),
        None => format!("{:.*} ± –", digits, s.mean),
    }
}

/// The per-planner table: E and D with CIs, infeasible intervals, plan times.
pub fn summary_table(summaries: &[PlannerSummary]) -> String {
    let mut t = String::from(
        "| planner | runs | E (mean ± 95% CI) | D (mean ± 95% CI) | infeasible intervals | plan time per interval, median / p95 |\n|---|---|---|---|---|---|\n",
    );
    for s in summaries {
        t += &format!(
            "| {} | {} | {} | {} | {} of {} (in {} runs) | {:.2} / {:.2} ms |\n",
            s.planner,
            s.runs,
            pm(&s.eavesdropping_ratio, 3),
            pm(&s.mean_disguise, 3),
            s.infeasible_intervals,
            s.intervals,
            s.runs_with_infeasible,
            s.plan_ms.median,
            s.plan_ms.p95
        );
    }
    t
}

/// The between-slot table: continuous E, the slot D beside it, separation and tracking error.
pub fn continuous_table(scenario: &Scenario, summaries: &[PlannerSummary]) -> String {
    let source = summaries.first().and_then(|s| s.continuous.source);
    let what = if source == Some(TrackSource::Flight) { "the flown track" } else { "(13)'s straight segments" };
    let mut t = format!(
        "Between slots ({what}, every {} s; d_safe = {} m): continuous E is the share of fine instants at which every node has F_j ≥ C; tracking error is the distance from the planned (13) position at the same instant (mean of each run's maximum ± 95% CI, and the worst).\n\n| planner | continuous E (mean ± 95% CI) | worst continuous E | D (mean ± 95% CI) | min SNR margin | min separation | max tracking error | bound violations |\n|---|---|---|---|---|---|---|---|\n",
        summaries.first().map_or(f64::NAN, |s| s.continuous.step_s),
        scenario.safety.d_safe_m
    );
    for s in summaries {
        let c = &s.continuous;
        t += &format!(
            "| {} | {} | {:.4} | {} | {:.3} dB | {} | {:.2} ± {:.2} m (worst {:.2} m) | {} |\n",
            s.planner,
            pm(&c.eavesdropping_time_ratio, 4),
            c.eavesdropping_time_ratio.min,
            pm(&s.mean_disguise, 3),
            c.min_snr_margin_db,
            c.min_separation_m.map_or("-".to_string(), |d| format!("{d:.1} m")),
            c.max_tracking_error_m.mean,
            c.max_tracking_error_m.ci95.unwrap_or(f64::NAN),
            c.max_tracking_error_m.max,
            c.bounds_violations.map_or("-".to_string(), |v| v.to_string()),
        );
    }
    t
}

/// The paired-difference table with each difference's verdict (empty without differences).
pub fn paired_table(diffs: &[PairedDifference]) -> String {
    if diffs.is_empty() {
        return String::new();
    }
    let mut t = String::from(
        "Paired by run (run r of every planner uses seed scenario seed + r): the mean of b − a over runs with its 95% CI; an interval that excludes 0 means the planners differ at the 5% level.\n\n| metric | a | b | runs | mean b − a (95% CI) | differs |\n|---|---|---|---|---|---|\n",
    );
    for d in diffs {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} |",
            d.metric,
            d.a,
            d.b,
            d.difference.n,
            pm(&d.difference, 4),
            d.verdict().text()
        );
    }
    t
}

/// compare.md: the title, what the numbers are, `setting` (where it ran), the command that
/// regenerates it, and the three tables.
pub fn compare_markdown(
    scenario: &Scenario,
    runs: usize,
    comparison: &Comparison,
    setting: &str,
    command: &str,
) -> String {
    format!(
        "# {} — {} runs per planner\n\nSeeds {}..{} (scenario seed + run). E and D are means with 95% confidence intervals (Student's t) across runs (– where fewer than 2 runs leave it undefined); infeasible intervals are counted by the evaluator over all runs. {}\n\nRegenerate with `{}`.\n\n{}\n{}\n{}",
        scenario.name,
        runs,
        scenario.mission.seed,
        run_seed(scenario.mission.seed, runs.saturating_sub(1)),
        setting,
        command,
        summary_table(&comparison.summaries),
        paired_table(&comparison.paired),
        continuous_table(scenario, &comparison.summaries),
    )
}

/// The sweep table: one row per value and planner.
pub fn sweep_table(param: &str, points: &[SweepPoint]) -> String {
    let mut t = format!(
        "| {param} | planner | E (mean ± 95% CI) | D (mean ± 95% CI) | infeasible intervals | plan time median |\n|---|---|---|---|---|---|\n"
    );
    for p in points {
        for s in &p.comparison.summaries {
            t += &format!(
                "| {} | {} | {} | {} | {} of {} | {:.2} ms |\n",
                p.value,
                s.planner,
                pm(&s.eavesdropping_ratio, 3),
                pm(&s.mean_disguise, 3),
                s.infeasible_intervals,
                s.intervals,
                s.plan_ms.median
            );
        }
    }
    t
}

/// sweep.md: the title, `setting`, the command that regenerates it, and the sweep table.
pub fn sweep_markdown(
    param: &str,
    base: &Scenario,
    runs: usize,
    points: &[SweepPoint],
    setting: &str,
    command: &str,
) -> String {
    format!(
        "# Sweep of `{param}` on {} — {runs} runs per point\n\n{setting} Each point's scenario, exactly as flown, is in `points/`.\n\nRegenerate with `{command}`.\n\n{}",
        base.name,
        sweep_table(param, points)
    )
}

/// The file stem of a sweep value's scenario under `points/` (`3.5` → `3.5`,
/// `[0.0, 1.0]` → `_0.0__1.0_`).
pub fn point_file(value: &str) -> String {
    value.chars().map(|c| if c.is_ascii_alphanumeric() || "-.".contains(c) { c } else { '_' }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::{Metric, summarize};

    #[test]
    fn pm_and_verdicts_by_hand() {
        let s = summarize(&[1.0, 2.0, 3.0]);
        // mean 2, s = 1, t(0.975, 2) = 4.3027: half-width 4.3027/√3 = 2.4841.
        assert_eq!(pm(&s, 3), "2.000 ± 2.484");
        assert_eq!(pm(&summarize(&[0.5]), 2), "0.50 ± –");
        let d = |values: &[f64]| PairedDifference {
            metric: Metric::D,
            a: "a".into(),
            b: "b".into(),
            difference: summarize(values),
        };
        let t = paired_table(&[d(&[1.0, 1.1, 0.9]), d(&[-1.0, -1.1, -0.9]), d(&[1.0, -1.0, 0.5]), d(&[2.0])]);
        let verdicts: Vec<&str> = t.lines().skip(4).map(|l| l.rsplit('|').nth(1).unwrap().trim()).collect();
        assert_eq!(verdicts, ["b > a", "b < a", "no", "–"]);
        assert_eq!(paired_table(&[]), "");
        assert_eq!(point_file("[0.0, 1.0]"), "_0.0__1.0_");
    }
}
