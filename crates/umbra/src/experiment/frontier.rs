//! The quality–time frontier: one planner flown at several numbers of samples R, each point
//! summarised as [`compare`] summarises a planner (mean D and E with 95% CIs,
//! plan time per interval).
//!
//! Every point flies the same runs (seeds `scenario seed + r`), so a point is exactly the row
//! `umbra compare SCENARIO --planners NAME --runs RUNS --set KEY=R` prints, with KEY the
//! planner's own R ([`samples_key`]).

use super::{ExperimentError, ExperimentObserver, PlannerSummary, compare};
use crate::scenario::{PlannerKind, Scenario};

/// R of the paper's experiments (Section V).
pub const PAPER_SAMPLES: usize = 5000;

/// The R values `umbra bench` sweeps `rrt` over.
pub const FRONTIER_SAMPLES: [usize; 5] = [25, 50, 250, 1000, 5000];

/// One point of a frontier: a planner at R samples per tree, over the experiment's runs.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct FrontierPoint {
    /// The planner.
    pub planner: String,
    /// R (the planner's [`samples_key`]).
    pub samples: usize,
    /// Whether R is the scenario's own R for the planner.
    pub scenario_default: bool,
    /// The runs' figures, as `umbra compare` reports them.
    pub summary: PlannerSummary,
}

/// The key of a planner's samples per tree: `planner.rrt_samples` for `rrt`, `planner.samples`
/// (Algorithm 1's R) for every other.
pub fn samples_key(kind: PlannerKind) -> &'static str {
    match kind {
        PlannerKind::Rrt => "planner.rrt_samples",
        _ => "planner.samples",
    }
}

/// The planner's samples per tree in `s`.
fn samples_of(s: &Scenario, kind: PlannerKind) -> usize {
    match kind {
        PlannerKind::Rrt => s.planner.rrt.samples,
        _ => s.planner.tree.samples,
    }
}

/// Flies `runs` runs of planner `kind` on `scenario` at each R of `samples`, in that order.
///
/// Each point is [`compare`] of `kind` alone on `scenario` with its R set ([`samples_key`]), so its
/// figures do not depend on the other points or on the thread count (plan times aside).
pub fn frontier(
    scenario: &Scenario,
    kind: PlannerKind,
    samples: &[usize],
    runs: usize,
    observer: &dyn ExperimentObserver,
) -> Result<Vec<FrontierPoint>, ExperimentError> {
    samples
        .iter()
        .map(|&r| {
            let mut s = scenario.clone();
            match kind {
                PlannerKind::Rrt => s.planner.rrt.samples = r,
                _ => s.planner.tree.samples = r,
            }
            let results = compare(&s, &[kind.into()], runs, observer)?;
            Ok(FrontierPoint {
                planner: kind.name().to_string(),
                samples: r,
                scenario_default: r == samples_of(scenario, kind),
                summary: PlannerSummary::of(kind.name(), &results),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::summarize;

    fn small() -> Scenario {
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE1).expect("shipped case 1");
        s.mission.intervals = 2;
        s
    }

    #[test]
    fn a_point_is_compare_at_that_r() {
        let s = small();
        let points = frontier(&s, PlannerKind::RrtPaper, &[100, s.planner.tree.samples], 2, &()).unwrap();
        assert_eq!(points.len(), 2);
        assert_eq!((points[0].samples, points[0].scenario_default), (100, false));
        assert!(points[1].scenario_default);
        let mut at = s.clone();
        at.planner.tree.samples = 100;
        let runs = compare(&at, &[PlannerKind::RrtPaper.into()], 2, &()).unwrap();
        let d: Vec<f64> = runs.iter().map(|r| r.evaluation.mean_disguise).collect();
        assert_eq!(points[0].summary.mean_disguise, summarize(&d));
        assert_eq!(points[0].summary.runs, 2);
    }

    #[test]
    fn bad_r_and_runs_are_errors() {
        let s = small();
        assert!(matches!(frontier(&s, PlannerKind::Rrt, &[0], 1, &()), Err(ExperimentError::Scenario(_))));
        assert!(matches!(frontier(&s, PlannerKind::Rrt, &[100], 0, &()), Err(ExperimentError::Runs { runs: 0 })));
    }
}
