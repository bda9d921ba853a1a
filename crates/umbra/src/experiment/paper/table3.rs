//! Table III: plan time per interval of the proposed method and complete search as L, N and
//! M vary around Case 5.

use super::{Axis, Settings, published, table3_points};
use crate::experiment::{ExperimentError, ExperimentObserver, PlannerFactory, fly_one, on_threads, percentile};
use crate::plan::PlanStatus;
use crate::scenario::PlannerKind;
use crate::scenarios::CASE5;

/// `complete` is timed over at most this many intervals: its plans run to the node budget.
pub const COMPLETE_INTERVALS: usize = 2;

/// One planner at one point of an axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Table3Row {
    /// The axis.
    pub axis: Axis,
    /// The axis value.
    pub value: f64,
    /// `rrt-paper` (the proposed method) or `complete`.
    pub planner: PlannerKind,
    /// Runs flown.
    pub runs: usize,
    /// Median plan time per interval over the runs, ms (nearest rank).
    pub plan_ms_median: f64,
    /// 95th percentile of the same, ms.
    pub plan_ms_p95: f64,
    /// Intervals whose optimum was proven (complete search).
    pub optimal_intervals: usize,
    /// Intervals flown over the runs.
    pub intervals: usize,
    /// The paper's time, s (NaN where it leaves it blank).
    pub paper_s: f64,
}

/// Table III: two rows per point (`rrt-paper`, then `complete`), points in
/// [`table3_points`]' order.
#[derive(Clone, Debug, PartialEq)]
pub struct Table3 {
    /// The paper's machine.
    pub paper_machine: String,
    /// The rows.
    pub rows: Vec<Table3Row>,
}

/// Table III: at each point of [`table3_points`] around shipped Case 5 (its `complete` budget
/// and seed from `settings`), `rrt-paper` flies [`Settings::timing_runs`] runs and `complete`
/// [`Settings::complete_runs`] runs of the first [`COMPLETE_INTERVALS`] intervals, one run after
/// another (each planner's own work uses [`Settings::jobs`] workers). One stage `table3` of
/// `observer`, a step per point.
pub fn table3(settings: &Settings, observer: &dyn ExperimentObserver) -> Result<Table3, ExperimentError> {
    settings.check()?;
    let c5 = settings.shipped("case5", CASE5)?;
    let points = table3_points(&c5)?;
    let paper = published().table3;
    let mut rows = Vec::new();
    observer.begin("table3", points.len());
    for (k, pt) in points.iter().enumerate() {
        let (pp, pc) = paper.at(pt.axis, pt.value as usize);
        let mut short = pt.scenario.clone();
        short.mission.intervals = short.mission.intervals.min(COMPLETE_INTERVALS);
        for (kind, n, paper_s, scenario) in [
            (PlannerKind::RrtPaper, settings.timing_runs, pp, &pt.scenario),
            (PlannerKind::Complete, settings.complete_runs, pc, &short),
        ] {
            let factory = PlannerFactory::from(kind);
            let results = on_threads(settings.jobs, || {
                (0..n).map(|r| fly_one(scenario, &factory, r)).collect::<Result<Vec<_>, _>>()
            });
            let results = match results {
                Ok(Ok(r)) => r,
                Ok(Err(e)) | Err(e) => {
                    observer.end();
                    return Err(e);
                }
            };
            let ms: Vec<f64> = results.iter().flat_map(|r| r.plan_ms()).collect();
            rows.push(Table3Row {
                axis: pt.axis,
                value: pt.value,
                planner: kind,
                runs: n,
                plan_ms_median: percentile(&ms, 0.5),
                plan_ms_p95: percentile(&ms, 0.95),
                optimal_intervals: results
                    .iter()
                    .map(|r| r.intervals.iter().filter(|i| i.status == PlanStatus::Optimal).count())
                    .sum(),
                intervals: results.iter().map(|r| r.intervals.len()).sum(),
                paper_s,
            });
        }
        observer.run_done(k + 1, points.len());
    }
    observer.end();
    Ok(Table3 { paper_machine: paper.machine, rows })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_pair_the_planners_at_each_point_beside_the_paper() {
        let settings = Settings { timing_runs: 1, complete_runs: 1, budget_nodes: 50, ..Settings::default() };
        let t = table3(&settings, &()).unwrap();
        assert_eq!(t.rows.len(), 24);
        let l15: Vec<&Table3Row> = t.rows.iter().filter(|r| r.axis == Axis::L && r.value == 15.0).collect();
        assert_eq!(l15.iter().map(|r| r.planner).collect::<Vec<_>>(), [PlannerKind::RrtPaper, PlannerKind::Complete]);
        // The paper: 0.56 s (proposed) and 189.56 s (complete) at L = 15; complete flies two
        // intervals of Case 5's ten.
        assert_eq!((l15[0].paper_s, l15[1].paper_s), (0.56, 189.56));
        assert_eq!((l15[0].intervals, l15[1].intervals), (10, 2));
        assert!(t.rows.iter().filter(|r| r.axis == Axis::N && r.value == 4.0).nth(1).unwrap().paper_s.is_nan());
        assert!(t.rows.iter().all(|r| r.plan_ms_median <= r.plan_ms_p95));
    }
}
