//! `complete`: the paper's second benchmark, exact search over every control sequence.
//! (Being written; until then it flies rrt-paper's plan and says so.)

use super::{IntervalPlan, IntervalProblem, Planner, RrtPaper};
use crate::rng::Streams;
use crate::scenario::Scenario;

/// Exhaustive branch-and-bound search. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct Complete {
    warm: RrtPaper,
}

impl Complete {
    /// The planner for a (valid) scenario, with its budget from `[planner]`.
    pub fn new(scenario: &Scenario) -> Self {
        Self { warm: RrtPaper::new(scenario) }
    }
}

impl Planner for Complete {
    fn name(&self) -> &'static str {
        "complete"
    }

    fn plan(&mut self, problem: &IntervalProblem<'_>, streams: &Streams) -> IntervalPlan {
        self.warm.plan(problem, streams)
    }
}
