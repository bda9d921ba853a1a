//! Plans from given controls: turn and climb choices made elsewhere (a planner written in
//! another language, a replayed log), flown through (13) from the interval's start and scored
//! as any plan is.
//!
//! [`plan_from_controls`] checks that there is one control per UAV and slot and that every
//! climb keeps the UAV inside the altitude band, as (13) requires; anything else is an
//! [`IllegalControls`] error naming the UAV and the slot, and that the model is of the problem's
//! scenario ([`PlanError::ScenarioMismatch`] otherwise). The plan's status is
//! [`PlanStatus::Unchecked`]: the evaluator decides which constraints held.

use super::candidates::{Candidate, plan_of, score};
use super::{IntervalPlan, IntervalProblem, PlanError, PlanStatus};
use crate::model::Model;
use crate::model::dynamics::{Choice, Control};

/// Controls that (13) cannot fly.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct IllegalControls {
    /// The UAV concerned, when one is.
    pub uav: Option<usize>,
    /// The 1-based slot concerned, when one is.
    pub slot: Option<usize>,
    /// What is wrong, naming the UAV by name.
    pub message: String,
}

/// The plan that flies `controls[i][l]` (UAV i, slot l + 1) by (13) from `problem.start()`.
/// `model` is [`Model::new`] of the problem's scenario: a model of another scenario is
/// [`PlanError::ScenarioMismatch`], controls (13) cannot fly [`PlanError::IllegalControls`].
pub fn plan_from_controls(
    problem: &IntervalProblem<'_>,
    model: &Model,
    controls: Vec<Vec<Control>>,
) -> Result<IntervalPlan, PlanError> {
    problem.expect_scenario("given", model.fingerprint)?;
    let s = problem.scenario;
    let (n, l) = (s.uavs.len(), s.mission.slots);
    let fail = |uav, slot, message| IllegalControls { uav, slot, message };
    if controls.len() != n {
        return Err(fail(None, None, format!("controls for {} UAVs, the scenario has {n}", controls.len())).into());
    }
    if let Some(i) = controls.iter().position(|c| c.len() != l) {
        let message = format!("`{}` has {} controls, an interval has L = {l}", s.uavs[i].name, controls[i].len());
        return Err(fail(Some(i), None, message).into());
    }
    let mut candidates = Vec::with_capacity(n);
    for (i, row) in controls.into_iter().enumerate() {
        let kin = &model.kinematics[i];
        let mut state = problem.start[i];
        let mut states = Vec::with_capacity(l);
        for (k, &c) in row.iter().enumerate() {
            state = kin.step(&state, c).ok_or_else(|| {
                let climb = if c.climb == Choice::Plus { "a climb" } else { "a descent" };
                let message = format!(
                    "`{}`, slot {} (step {}): {climb} of {} m from z = {} m leaves the altitude band [{}, {}] m (13)",
                    s.uavs[i].name,
                    k + 1,
                    problem.first_step + k,
                    kin.climb_m,
                    state.position_m[2],
                    kin.airspace.z_min_m,
                    kin.airspace.z_max_m
                );
                fail(Some(i), Some(k + 1), message)
            })?;
            states.push(state);
        }
        candidates.push(Candidate::new(model, i, &problem.start[i], states, row));
    }
    let picks: Vec<&Candidate> = candidates.iter().collect();
    let sc = score(model, &problem.thresholds_db(), &picks);
    Ok(plan_of(&picks, &sc, PlanStatus::Unchecked))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn flies_thirteen_and_names_illegal_climbs() {
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        s.mission.slots = 3;
        let start = s.start_states();
        let problem = IntervalProblem::new(&s, &start, 0).unwrap();
        let model = Model::new(&s);
        let left_up = Control { turn: Choice::Plus, climb: Choice::Plus };
        let plan =
            plan_from_controls(&problem, &model, vec![vec![left_up, Control::STRAIGHT, Control::STRAIGHT]]).unwrap();
        // Hand-computed from (0, −300, 400), heading 0, V = 30 m/s, W = 10 m/s, U = 1 rad/s:
        // slot 1 moves along the old heading to (30, −300, 410) and turns to 1 rad; slot 2
        // moves 30·(cos 1, sin 1) = (16.2091, 25.2441).
        let st = &plan.states[0];
        assert_eq!(st[0].position_m, [30.0, -300.0, 410.0]);
        assert_eq!(st[0].heading_rad, 1.0);
        assert!((st[1].position_m[0] - 46.209_069_176_044_19).abs() < 1e-9);
        assert!((st[1].position_m[1] - (-274.755_870_455_763_4)).abs() < 1e-9);
        assert_eq!(plan.status, PlanStatus::Unchecked);

        let mut high = s.clone();
        high.uavs[0].start.position_m[2] = 600.0;
        high.uavs[0].start.heading_rad = FRAC_PI_2;
        let start = high.start_states();
        let problem = IntervalProblem::new(&high, &start, 2).unwrap();
        let model = Model::new(&high);
        let illegal = |e: PlanError| match e {
            PlanError::IllegalControls(e) => e,
            other => panic!("not illegal controls: {other:?}"),
        };
        let e = illegal(
            plan_from_controls(&problem, &model, vec![vec![Control::STRAIGHT, left_up, Control::STRAIGHT]])
                .unwrap_err(),
        );
        assert_eq!((e.uav, e.slot), (Some(0), Some(2)));
        assert!(e.message.contains("`uav1`, slot 2 (step 8)"), "{e}");
        assert!(e.message.contains("altitude band [200, 600]"), "{e}");
        let e = illegal(plan_from_controls(&problem, &model, vec![vec![Control::STRAIGHT; 2]]).unwrap_err());
        assert!(e.message.contains("has 2 controls, an interval has L = 3"), "{e}");
        assert!(plan_from_controls(&problem, &model, vec![]).is_err());
        // The model of another scenario (here `s`, whose start is lower) is refused before any
        // control is flown.
        let e = plan_from_controls(&problem, &Model::new(&s), vec![vec![Control::STRAIGHT; 3]]).unwrap_err();
        assert_eq!(
            e,
            PlanError::ScenarioMismatch {
                planner: "given".into(),
                scenario: high.name.clone(),
                expected: s.fingerprint(),
                found: high.fingerprint(),
            }
        );
    }
}
