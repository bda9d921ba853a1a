//! `random-walk`: random flight as Yuan et al. (IEEE TIFS 15, 2019; the paper's reference 17)
//! describe it, "each UAV can randomly select its moving direction".
//!
//! Every slot, every UAV draws a new heading uniformly in [0, 2π), not bound by the turn rate
//! U_i, and a climb uniformly among those of (13)'s three (−W_i·τ, 0, +W_i·τ) that keep it
//! inside the altitude band (as `random` keeps it there). As in (13), a slot's move follows the
//! heading of the state before it: x(l + 1) = x(l) + V_i·τ·(cos θ(l), sin θ(l)), z(l + 1) =
//! z(l) + w(l), and θ(l + 1) is the draw. So every move after the mission's first is V_i·τ
//! along a uniformly drawn heading, and positions and climbs are exactly (13)'s; only the turns
//! break U_i·τ, which the evaluator counts as dynamics violations.
//!
//! Draws come from the UAV's own stream ([`Purpose::RandomWalk`], interval, UAV): per slot
//! the heading, then the climb. The result does not depend on the thread count. Nothing else
//! is enforced; the status is `unchecked` and the evaluator decides which intervals met
//! (10)–(12). The controls reported carry the drawn climb and, for the turn, only the sign of
//! the heading change (its size is in the states).

use super::{IntervalPlan, IntervalProblem, PlanError, Planner};
use crate::model::Model;
use crate::model::dynamics::{Choice, Control, Kinematics, UavState, wrap_angle};
use crate::rng::{Purpose, Streams, UmbraRng};
use crate::scenario::{Scenario, ScenarioError};
use rand::RngExt;
use std::f64::consts::TAU;

/// Uniformly random headings. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct RandomWalk {
    model: Model,
}

impl RandomWalk {
    /// The planner for `scenario`; validates the scenario.
    pub fn new(scenario: &Scenario) -> Result<Self, ScenarioError> {
        scenario.validate()?;
        Ok(Self { model: Model::new(scenario) })
    }
}

/// One slot of the random walk from `state`: the move along its heading with a climb drawn
/// among the allowed ones, then a heading drawn uniformly in [0, 2π). Returns the new state
/// and the control reported for it.
pub(crate) fn walk_step(kin: &Kinematics, state: &UavState, rng: &mut UmbraRng) -> (UavState, Control) {
    let heading = rng.random_range(0.0..TAU);
    let climbs: Vec<(Choice, f64)> =
        Choice::ALL.into_iter().filter_map(|w| kin.climb_to(state.position_m[2], w).map(|z| (w, z))).collect();
    // Level flight is always allowed (`climb_to` keeps the altitude for Zero), so this is never empty.
    let (climb, z) =
        climbs.get(rng.random_range(0..climbs.len().max(1))).copied().unwrap_or((Choice::Zero, state.position_m[2]));
    let position_m = kin.advance(state, z); // (13): the move follows the heading before the slot
    let heading_rad = wrap_angle(heading);
    let change = wrap_angle(heading_rad - state.heading_rad);
    let turn = if change > 0.0 {
        Choice::Plus
    } else if change < 0.0 {
        Choice::Minus
    } else {
        Choice::Zero
    };
    (UavState { position_m, heading_rad }, Control { turn, climb })
}

impl Planner for RandomWalk {
    fn name(&self) -> &'static str {
        "random-walk"
    }

    fn plan(&mut self, problem: &IntervalProblem<'_>, streams: &Streams) -> Result<IntervalPlan, PlanError> {
        problem.expect_scenario(self.name(), self.model.fingerprint)?;
        super::random::unchecked_flight(&mut self.model, problem, streams, Purpose::RandomWalk, walk_step)
    }
}

#[cfg(test)]
#[path = "random_walk_tests.rs"]
mod tests;
