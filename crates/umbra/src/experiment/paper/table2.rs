//! Table II: E and D of the paper's three methods on Cases 1–6, beside Umbra's own planners,
//! with D set relative to the proposed method and to `rrt` (the paper's D is on a scale it
//! does not state, so only ratios compare).

use super::{PaperMethod, PublishedTable2, Settings, published};
use crate::experiment::{ExperimentError, ExperimentObserver, PlannerSummary, RunResult};
use crate::scenario::PlannerKind;
use crate::scenarios::PAPER_CASES;

/// Table II's planners in column order: the paper's three methods in its order
/// (`rrt-paper`, `random`, `complete`), then Umbra's `rrt`, `random-walk` and
/// `complete-certified`.
pub const PLANNERS: [PlannerKind; 6] = [
    PlannerKind::RrtPaper,
    PlannerKind::Random,
    PlannerKind::Complete,
    PlannerKind::Rrt,
    PlannerKind::RandomWalk,
    PlannerKind::CompleteCertified,
];

/// One planner on one case.
#[derive(Clone, Debug, PartialEq)]
pub struct Table2Row {
    /// Case number, 1–6.
    pub case: usize,
    /// The planner.
    pub planner: PlannerKind,
    /// The paper's method it implements, if any.
    pub method: Option<PaperMethod>,
    /// Its runs' figures.
    pub summary: PlannerSummary,
    /// The paper's E and D for [`method`](Self::method) on the case (NaN where the paper leaves
    /// them blank, and for Umbra's own planners).
    pub paper: (f64, f64),
    /// What the paper's E says of the intervals breaking (10) ("0", "≥ 1"; `None` where it
    /// gives no E).
    pub paper_infeasible: Option<&'static str>,
    /// D ÷ D(proposed): this planner's D over `rrt-paper`'s on the case (`None` where either
    /// is NaN).
    pub d_over_proposed: Option<f64>,
    /// The half-width of D's 95% CI over `rrt-paper`'s D (0 where the CI is undefined).
    pub d_ci_over_proposed: f64,
    /// The paper's D ÷ its D of the proposed method.
    pub paper_d_over_proposed: Option<f64>,
    /// D(rrt) ÷ D: `rrt`'s D over this planner's.
    pub rrt_d_over: Option<f64>,
}

/// Table II: six rows per case ([`PLANNERS`]'s order), Cases 1–6.
#[derive(Clone, Debug, PartialEq)]
pub struct Table2 {
    /// The rows, case-major.
    pub rows: Vec<Table2Row>,
}

impl Table2 {
    /// The rows of case `case`, in [`PLANNERS`]' order.
    pub fn case(&self, case: usize) -> Vec<&Table2Row> {
        self.rows.iter().filter(|r| r.case == case).collect()
    }
}

/// `a / b`, or `None` when either is NaN (a figure that is missing, not one that is zero).
pub fn ratio(a: f64, b: f64) -> Option<f64> {
    (!a.is_nan() && !b.is_nan()).then(|| a / b)
}

/// The rows of case `case` from its planners' summaries in [`PLANNERS`]' order.
pub fn case_rows(case: usize, summaries: Vec<PlannerSummary>, paper: &PublishedTable2) -> Vec<Table2Row> {
    let d_of = |kind: PlannerKind| {
        PLANNERS
            .iter()
            .position(|&k| k == kind)
            .and_then(|i| summaries.get(i))
            .map_or(f64::NAN, |s| s.mean_disguise.mean)
    };
    let (proposed_d, rrt_d) = (d_of(PlannerKind::RrtPaper), d_of(PlannerKind::Rrt));
    let paper_proposed_d = paper.of(PaperMethod::Proposed, case).1;
    PLANNERS
        .iter()
        .zip(summaries)
        .map(|(&planner, summary)| {
            let method = PaperMethod::of_planner(planner);
            let paper_figures = method.map_or((f64::NAN, f64::NAN), |m| paper.of(m, case));
            let d = summary.mean_disguise.mean;
            Table2Row {
                case,
                planner,
                method,
                paper: paper_figures,
                paper_infeasible: method.and_then(|m| paper.infeasible_intervals(m, case)),
                d_over_proposed: ratio(d, proposed_d),
                d_ci_over_proposed: summary.mean_disguise.ci95.unwrap_or(0.0) / proposed_d,
                paper_d_over_proposed: ratio(paper_figures.1, paper_proposed_d),
                rrt_d_over: ratio(rrt_d, d),
                summary,
            }
        })
        .collect()
}

/// Table II: on each shipped case (its `complete` budget and seed from `settings`), the fast
/// planners (`rrt-paper`, `random`, `rrt`, `random-walk`) fly [`Settings::runs`](Settings#structfield.runs) runs,
/// `complete` [`Settings::complete_runs`] and `complete-certified` [`Settings::runs`](Settings#structfield.runs) within
/// [`Settings::certified_budget_nodes`]. Stages `table2 NAME`, `table2 NAME complete` and
/// `table2 NAME complete-certified` of `observer`.
pub fn table2(settings: &Settings, observer: &dyn ExperimentObserver) -> Result<Table2, ExperimentError> {
    settings.check()?;
    let paper = published().table2;
    let mut rows = Vec::new();
    for (k, (stem, text)) in PAPER_CASES.iter().enumerate() {
        let case = settings.shipped(stem, text)?;
        let fast = settings.runs(
            &case,
            &[PlannerKind::RrtPaper, PlannerKind::Random, PlannerKind::Rrt, PlannerKind::RandomWalk],
            settings.runs,
            &format!("table2 {}", case.name),
            observer,
        )?;
        let label = format!("table2 {} complete", case.name);
        let slow = settings.runs(&case, &[PlannerKind::Complete], settings.complete_runs, &label, observer)?;
        let mut certified_case = case.clone();
        certified_case.planner.search.budget_nodes = settings.certified_budget_nodes;
        let label = format!("table2 {} complete-certified", case.name);
        let certified =
            settings.runs(&certified_case, &[PlannerKind::CompleteCertified], settings.runs, &label, observer)?;
        let results = |kind: PlannerKind| -> &[RunResult] {
            match kind {
                PlannerKind::Complete => &slow,
                PlannerKind::CompleteCertified => &certified,
                _ => &fast,
            }
        };
        let summaries = PLANNERS.iter().map(|&kind| PlannerSummary::of(kind.name(), results(kind))).collect();
        rows.extend(case_rows(k + 1, summaries, &paper));
    }
    Ok(Table2 { rows })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn d_ratios_by_hand() {
        // D of rrt-paper, random, complete, rrt, random-walk, complete-certified.
        let d = [10.0, 12.0, 15.0, 20.0, 8.0, f64::NAN];
        let summaries: Vec<PlannerSummary> = PLANNERS
            .iter()
            .zip(d)
            .map(|(k, d)| {
                let mut s = PlannerSummary::of(k.name(), &[]);
                s.mean_disguise.mean = d;
                s.mean_disguise.ci95 = Some(1.0);
                s
            })
            .collect();
        let paper = published().table2;
        let rows = case_rows(5, summaries, &paper);
        let over: Vec<Option<f64>> = rows.iter().map(|r| r.d_over_proposed).collect();
        assert_eq!(over, [Some(1.0), Some(1.2), Some(1.5), Some(2.0), Some(0.8), None]);
        let rrt: Vec<Option<f64>> = rows.iter().map(|r| r.rrt_d_over).collect();
        assert_eq!(rrt, [Some(2.0), Some(20.0 / 12.0), Some(20.0 / 15.0), Some(1.0), Some(2.5), None]);
        assert_eq!(rows[1].d_ci_over_proposed, 0.1);
        // The paper's Case 5: D = 2.11 (proposed); its random D over that.
        assert_eq!(rows[0].paper_d_over_proposed, Some(1.0));
        assert_eq!(rows[1].paper_d_over_proposed, Some(paper.random_d[4] / 2.11));
        assert_eq!(rows[3].paper_d_over_proposed, None);
        assert_eq!(
            rows.iter().map(|r| r.method).collect::<Vec<_>>()[..4],
            [Some(PaperMethod::Proposed), Some(PaperMethod::Random), Some(PaperMethod::Complete), None]
        );
        assert_eq!(rows[0].paper_infeasible, Some("0"));
        assert!(rows[3].paper.0.is_nan() && rows[3].paper_infeasible.is_none());
        assert_eq!(ratio(1.0, f64::NAN), None);
        assert_eq!(ratio(3.0, 4.0), Some(0.75));
    }
}
