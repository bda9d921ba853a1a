//! Fig. 3 (the disguise metric (7) of three movement patterns) and Fig. 12 (mean disguise
//! against C, N and M around Case 5).

use super::{Axis, PublishedFig12, Settings, fig12_points, published};
use crate::experiment::fig3::{Geometry, Pattern, mean_disguise};
use crate::experiment::{ExperimentError, ExperimentObserver, PlannerSummary, summarize};
use crate::rng::{Purpose, Streams};
use crate::scenario::PlannerKind;
use crate::scenarios::CASE5;

/// One pattern of Fig. 3.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fig3Row {
    /// The pattern.
    pub pattern: Pattern,
    /// The mean over slots of (7), averaged over the runs.
    pub mean_disguise: f64,
    /// Half-width of its 95% CI over the runs (`None` for one run).
    pub ci95: Option<f64>,
    /// Runs: [`Settings::runs`](Settings#structfield.runs) for the random pattern, 1 for the others (they do not depend
    /// on the seed).
    pub runs: usize,
    /// The paper's value.
    pub paper: f64,
}

/// Fig. 3.
#[derive(Clone, Debug, PartialEq)]
pub struct Fig3 {
    /// The geometry flown (the paper gives none).
    pub geometry: Geometry,
    /// One row per pattern, in the paper's order.
    pub rows: Vec<Fig3Row>,
}

/// Fig. 3 on [`Geometry::default`]: run r of the random pattern draws from stream r of
/// [`Settings::seed`] ([`Purpose::Other`]). Nothing is flown by a planner and `observer` is not
/// called.
pub fn fig3(settings: &Settings, observer: &dyn ExperimentObserver) -> Result<Fig3, ExperimentError> {
    let _ = observer;
    settings.check()?;
    let g = Geometry::default();
    let paper = published().fig3;
    let streams = Streams::new(settings.seed);
    let rows = Pattern::ALL
        .into_iter()
        .zip([paper.straight, paper.orbit, paper.random])
        .map(|(pattern, paper)| {
            let runs = if pattern == Pattern::Random { settings.runs } else { 1 };
            let values: Vec<f64> =
                (0..runs).map(|r| mean_disguise(pattern, &g, &mut streams.rng(Purpose::Other, r, 0))).collect();
            let s = summarize(&values);
            Fig3Row { pattern, mean_disguise: s.mean, ci95: s.ci95, runs, paper }
        })
        .collect();
    Ok(Fig3 { geometry: g, rows })
}

/// One point of Fig. 12: `rrt-paper`'s runs there.
#[derive(Clone, Debug, PartialEq)]
pub struct Fig12Row {
    /// The axis.
    pub axis: Axis,
    /// The axis value.
    pub value: f64,
    /// The runs' figures.
    pub summary: PlannerSummary,
}

/// Fig. 12.
#[derive(Clone, Debug, PartialEq)]
pub struct Fig12 {
    /// The trends the paper states (it gives curves only).
    pub trends: PublishedFig12,
    /// Runs per point.
    pub runs: usize,
    /// One row per point of [`fig12_points`], in its order.
    pub rows: Vec<Fig12Row>,
}

/// Fig. 12: [`Settings::runs`](Settings#structfield.runs) runs of `rrt-paper` at each point of [`fig12_points`] around
/// shipped Case 5 (seed from `settings`), each point a stage `fig12 AXIS = VALUE` of `observer`.
pub fn fig12(settings: &Settings, observer: &dyn ExperimentObserver) -> Result<Fig12, ExperimentError> {
    settings.check()?;
    let c5 = settings.shipped("case5", CASE5)?;
    let mut rows = Vec::new();
    for pt in fig12_points(&c5)? {
        let label = format!("fig12 {} = {}", pt.axis, pt.value);
        let results = settings.runs(&pt.scenario, &[PlannerKind::RrtPaper], settings.runs, &label, observer)?;
        let summary = PlannerSummary::of(PlannerKind::RrtPaper.name(), &results);
        rows.push(Fig12Row { axis: pt.axis, value: pt.value, summary });
    }
    Ok(Fig12 { trends: published().fig12, runs: settings.runs, rows })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::UmbraRng;

    #[test]
    fn fig3_rows_are_the_patterns_means() {
        let settings = Settings { runs: 3, seed: 7, ..Settings::default() };
        let f = fig3(&settings, &()).unwrap();
        assert_eq!(f.rows.iter().map(|r| r.runs).collect::<Vec<_>>(), [1, 1, 3]);
        let streams = Streams::new(7);
        let by_hand: Vec<f64> = (0..3)
            .map(|r| mean_disguise(Pattern::Random, &f.geometry, &mut streams.rng(Purpose::Other, r, 0)))
            .collect();
        assert_eq!(f.rows[2].mean_disguise, (by_hand[0] + by_hand[1] + by_hand[2]) / 3.0);
        let mut any: UmbraRng = streams.rng(Purpose::Other, 9, 0);
        assert_eq!(f.rows[1].mean_disguise, mean_disguise(Pattern::Orbit, &f.geometry, &mut any));
        assert_eq!(f.rows[1].ci95, None);
        assert_eq!(f.rows[0].paper, 2.0);
    }
}
