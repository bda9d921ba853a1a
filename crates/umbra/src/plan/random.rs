//! `random`: the paper's first benchmark, random flight (after Yuan et al., the paper's reference 17).
//!
//! Every slot, every UAV draws one of the nine controls of (13) uniformly among those that
//! keep it inside the altitude band. Nothing else is enforced: it is the covertness
//! reference, and its E shows what unplanned flight loses. Its status is `unchecked`; the
//! evaluator decides which intervals met (10)–(12).

use super::candidates::{Candidate, plan_of, score};
use super::{IntervalPlan, IntervalProblem, PlanError, PlanStatus, Planner};
use crate::model::Model;
use crate::model::dynamics::{Control, Kinematics, UavState};
use crate::rng::{Purpose, Streams, UmbraRng};
use crate::scenario::{Scenario, ScenarioError};
use rand::RngExt;

/// Uniformly random controls. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct RandomFlight {
    model: Model,
}

impl RandomFlight {
    /// The planner for `scenario`; validates the scenario.
    pub fn new(scenario: &Scenario) -> Result<Self, ScenarioError> {
        scenario.validate()?;
        Ok(Self { model: Model::new(scenario) })
    }
}

impl Planner for RandomFlight {
    fn name(&self) -> &'static str {
        "random"
    }

    fn plan(&mut self, problem: &IntervalProblem<'_>, streams: &Streams) -> Result<IntervalPlan, PlanError> {
        problem.expect_scenario(self.name(), self.model.fingerprint)?;
        unchecked_flight(&mut self.model, problem, streams, Purpose::RandomFlight, |kin, state, rng| {
            let allowed: Vec<Control> = kin.allowed(state).collect();
            let c = allowed[rng.random_range(0..allowed.len())];
            // Every control in `allowed` keeps the UAV in the band.
            (kin.step(state, c).unwrap_or(*state), c)
        })
    }
}

/// The plan of a planner that checks nothing (status `unchecked`): each UAV flies L slots of
/// `step`, drawing from its own stream (`purpose`, interval, UAV), so the plan does not depend
/// on the thread count. The caller has checked that `problem` is of `model`'s scenario.
pub(super) fn unchecked_flight(
    model: &mut Model,
    problem: &IntervalProblem<'_>,
    streams: &Streams,
    purpose: Purpose,
    step: impl Fn(&Kinematics, &UavState, &mut UmbraRng) -> (UavState, Control),
) -> Result<IntervalPlan, PlanError> {
    if model.needs_interval(problem.first_step) {
        model.set_interval(problem.first_step);
    }
    let m = &*model;
    let candidates: Vec<Candidate> = (0..m.uav_count())
        .map(|i| {
            let kin = &m.kinematics[i];
            let mut rng = streams.rng(purpose, problem.interval, i);
            let mut state = problem.start[i];
            let (mut states, mut controls) = (Vec::with_capacity(m.slots), Vec::with_capacity(m.slots));
            for _ in 0..m.slots {
                let (next, c) = step(kin, &state, &mut rng);
                state = next;
                states.push(state);
                controls.push(c);
            }
            Candidate::new(m, i, &problem.start[i], states, controls)
        })
        .collect();
    let picks: Vec<&Candidate> = candidates.iter().collect();
    Ok(plan_of(&picks, &score(m, &problem.thresholds_db(), &picks), PlanStatus::Unchecked))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dynamics::Choice;

    #[test]
    fn draws_every_allowed_control_about_equally() {
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        s.mission.slots = 9000;
        // Start at the ceiling: climbing is not allowed at step 1, so only 6 controls are.
        s.uavs[0].start.position_m[2] = 600.0;
        let start = s.start_states();
        let problem = IntervalProblem::new(&s, &start, 0).unwrap();
        let plan = RandomFlight::new(&s).unwrap().plan(&problem, &Streams::new(5)).unwrap();
        let mut counts = std::collections::BTreeMap::new();
        for c in &plan.controls[0] {
            *counts.entry(*c).or_insert(0usize) += 1;
        }
        assert_eq!(counts.len(), 9);
        // Mostly mid-band, so each control ≈ 1/9 of 9000 = 1000 (sd ≈ 30).
        for (c, n) in &counts {
            assert!((*n as i64 - 1000).abs() < 150, "{c:?}: {n}");
        }
        assert_ne!(plan.controls[0][0].climb, Choice::Plus);
        assert!(plan.states[0].iter().all(|st| (200.0..=600.0).contains(&st.position_m[2])));
    }
}
