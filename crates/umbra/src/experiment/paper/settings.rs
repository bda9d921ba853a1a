//! What a reproduction of the paper's experiments runs with, and the experiments by name.

use super::{Fig3, Fig12, Table2, Table3, Table4, fig3, fig12, table2, table3, table4};
use crate::experiment::{
    ExperimentError, ExperimentObserver, MAX_RUNS, PlannerFactory, RunResult, compare, on_threads,
};
use crate::scenario::{PlannerKind, Scenario};

/// How many runs, which budgets, how many workers and which seed the paper's experiments use.
/// [`Settings::default`] is `umbra reproduce`'s default.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Runs per planner and point (Table II's fast planners and `complete-certified`, Fig. 12,
    /// Fig. 3's random pattern). The paper uses 100.
    pub runs: usize,
    /// Runs of `complete` (Tables II and III); its plan depends on the run only through its
    /// warm start.
    pub complete_runs: usize,
    /// Runs per point of Table III, flown one after another so that they do not compete.
    pub timing_runs: usize,
    /// Search nodes per interval for `complete`.
    pub budget_nodes: u64,
    /// Search nodes per interval for `complete-certified` (Table II).
    pub certified_budget_nodes: u64,
    /// Worker threads (`None`: the current rayon pool). No figure but plan times depends on it.
    pub jobs: Option<usize>,
    /// The base seed: run r of every scenario uses seed + r, Fig. 3's random pattern draws
    /// run r from stream r of it and Table IV's tree from its stream of interval 0. The shipped
    /// cases' own seed is 1.
    pub seed: u64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            runs: 100,
            complete_runs: 2,
            timing_runs: 3,
            budget_nodes: 1_000_000,
            certified_budget_nodes: 200_000,
            jobs: None,
            seed: 1,
        }
    }
}

impl Settings {
    /// Checks the run counts: each 1..=[`MAX_RUNS`]. (Zero [`jobs`](Self::jobs) is refused
    /// by the experiments that fly runs, when they start flying.)
    pub fn check(&self) -> Result<(), ExperimentError> {
        for runs in [self.runs, self.complete_runs, self.timing_runs] {
            if runs == 0 || runs > MAX_RUNS {
                return Err(ExperimentError::Runs { runs });
            }
        }
        Ok(())
    }

    /// `s` with this seed and `complete`'s node budget.
    pub(super) fn apply(&self, mut s: Scenario) -> Scenario {
        s.planner.search.budget_nodes = self.budget_nodes;
        s.mission.seed = self.seed;
        s
    }

    /// A shipped scenario with this seed and `complete`'s node budget.
    pub(super) fn shipped(&self, name: &str, text: &str) -> Result<Scenario, ExperimentError> {
        let s = Scenario::from_toml_str(text)
            .map_err(|e| ExperimentError::Scenario(crate::ScenarioError::new("", format!("shipped {name}: {e}"))))?;
        Ok(self.apply(s))
    }

    /// `n` runs of each of `planners` on `scenario` on [`Settings::jobs`] workers, as the stage
    /// `label` of `observer`.
    pub(super) fn runs(
        &self,
        scenario: &Scenario,
        planners: &[PlannerKind],
        n: usize,
        label: &str,
        observer: &dyn ExperimentObserver,
    ) -> Result<Vec<RunResult>, ExperimentError> {
        let factories: Vec<PlannerFactory> = planners.iter().map(|&k| k.into()).collect();
        observer.begin(label, planners.len() * n);
        let r = on_threads(self.jobs, || compare(scenario, &factories, n, observer));
        observer.end();
        r?
    }
}

/// One of the paper's experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Experiment {
    /// Table II: E and D of the three methods (and Umbra's own planners) on Cases 1–6.
    Table2,
    /// Table III: plan time per interval as L, N and M vary.
    Table3,
    /// Table IV: operation counts of combination evaluation and tree growth.
    Table4,
    /// Fig. 3: the disguise metric of three movement patterns.
    Fig3,
    /// Fig. 12: mean disguise against C, N and M.
    Fig12,
}

impl Experiment {
    /// The five, in the paper's order.
    pub const ALL: [Experiment; 5] =
        [Experiment::Table2, Experiment::Table3, Experiment::Table4, Experiment::Fig3, Experiment::Fig12];

    /// `table2`, `table3`, `table4`, `fig3` or `fig12`.
    pub fn name(self) -> &'static str {
        match self {
            Experiment::Table2 => "table2",
            Experiment::Table3 => "table3",
            Experiment::Table4 => "table4",
            Experiment::Fig3 => "fig3",
            Experiment::Fig12 => "fig12",
        }
    }

    /// The experiment of a [`name`](Self::name).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|e| e.name() == name)
    }
}

/// The rows of one experiment.
#[derive(Clone, Debug)]
pub enum Section {
    /// [`table2`]'s.
    Table2(Table2),
    /// [`table3`]'s.
    Table3(Table3),
    /// [`table4`]'s.
    Table4(Table4),
    /// [`fig3`]'s.
    Fig3(Fig3),
    /// [`fig12`]'s.
    Fig12(Fig12),
}

/// Runs experiment `what` with `settings`, reporting progress to `observer`.
pub fn reproduce(
    what: Experiment,
    settings: &Settings,
    observer: &dyn ExperimentObserver,
) -> Result<Section, ExperimentError> {
    Ok(match what {
        Experiment::Table2 => Section::Table2(table2(settings, observer)?),
        Experiment::Table3 => Section::Table3(table3(settings, observer)?),
        Experiment::Table4 => Section::Table4(table4(settings, observer)?),
        Experiment::Fig3 => Section::Fig3(fig3(settings, observer)?),
        Experiment::Fig12 => Section::Fig12(fig12(settings, observer)?),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_check_runs() {
        assert!(Settings::default().check().is_ok());
        let bad = Settings { timing_runs: 0, ..Settings::default() };
        assert_eq!(bad.check(), Err(ExperimentError::Runs { runs: 0 }));
        let bad = Settings { runs: MAX_RUNS + 1, ..Settings::default() };
        assert_eq!(bad.check(), Err(ExperimentError::Runs { runs: MAX_RUNS + 1 }));
        let no_workers = Settings { jobs: Some(0), ..Settings::default() };
        let c5 = no_workers.shipped("case5", crate::scenarios::CASE5).unwrap();
        let r = no_workers.runs(&c5, &[PlannerKind::Random], 1, "random", &());
        assert!(matches!(r, Err(ExperimentError::Jobs)));
        for e in Experiment::ALL {
            assert_eq!(Experiment::from_name(e.name()), Some(e));
        }
        assert_eq!(Experiment::from_name("all"), None);
    }
}
