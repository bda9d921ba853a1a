//! The evaluator: every metric and constraint margin, from recorded states alone.
//!
//! [`evaluate`] takes a scenario and a [`Trajectory`] (what was flown, however it was
//! planned) and recomputes (3), (7), (9), (10), (11) and (12) at every step, plus a check
//! that each step is one of (13)'s moves. Everything Umbra reports comes from here, never
//! from a planner's own claims.
//!
//! Steps are numbered as in trajectory.csv: step 0 is the start, steps 1..=K·L are the
//! slots flown, and interval k holds steps k·L+1 ..= (k+1)·L. Per-step metrics (E, D, the
//! margins) range over steps 1..=K·L.

use crate::mission::Trajectory;
use crate::model::channel::linear_to_db;
use crate::model::constraints::min_separation_m;
use crate::model::disguise::{bearing, slot_change};
use crate::model::dynamics::{Choice, wrap_angle};
use crate::model::{Model, Point, distance};
use crate::scenario::Scenario;
use std::fmt;

/// Everything measured on a flown mission.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// K·L, the number of slots flown.
    pub steps: usize,
    /// E: the share of steps at which every node has F_j ≥ C, i.e. (10) holds.
    pub eavesdropping_ratio: f64,
    /// D: the mean of g_ij of (7) over steps, UAVs and nodes.
    pub mean_disguise: f64,
    /// The sum of (9) over intervals.
    pub objective: f64,
    /// min over steps and nodes of 10·log10 F_j − C, dB.
    pub min_snr_margin_db: f64,
    /// min over steps and pairs of δ_ih, m; `None` for a lone UAV.
    pub min_separation_m: Option<f64>,
    /// min over intervals, UAVs and nodes of (mean d_ij − D_i), m.
    pub min_mean_distance_margin_m: f64,
    /// Intervals in which (10), (11) or (12) fails.
    pub infeasible_intervals: usize,
    /// Per interval, in order.
    pub intervals: Vec<IntervalEvaluation>,
    /// Per UAV, in team order.
    pub uavs: Vec<UavEvaluation>,
    /// Per node, in scenario order.
    pub nodes: Vec<NodeEvaluation>,
    /// Whether every step is a move of (13).
    pub dynamics: DynamicsCheck,
}

/// One interval's figures.
#[derive(Clone, Debug, PartialEq)]
pub struct IntervalEvaluation {
    /// (9) over the interval.
    pub objective: f64,
    /// min 10·log10 F_j − C over its steps and nodes, dB.
    pub min_snr_margin_db: f64,
    /// min δ_ih over its steps, m.
    pub min_separation_m: Option<f64>,
    /// min over UAVs and nodes of (mean d_ij − D_i), m.
    pub min_mean_distance_margin_m: f64,
    /// Steps of the interval at which (10) holds for every node.
    pub eavesdropping_steps: usize,
    /// (10), (11) and (12) all hold.
    pub feasible: bool,
}

/// One UAV's figures.
#[derive(Clone, Debug, PartialEq)]
pub struct UavEvaluation {
    /// Mean of g_ij over steps and nodes.
    pub mean_disguise: f64,
    /// min over intervals and nodes of (mean d_ij − D_i), m.
    pub min_mean_distance_margin_m: f64,
}

/// One node's figures.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeEvaluation {
    /// Share of steps with F_j ≥ C.
    pub eavesdropping_ratio: f64,
    /// min over steps of 10·log10 F_j − C, dB.
    pub min_snr_margin_db: f64,
}

/// How well the states follow (13).
#[derive(Clone, Debug, PartialEq)]
pub struct DynamicsCheck {
    /// Largest distance between a recorded position and the nearest position (13) allows.
    pub max_position_error_m: f64,
    /// Largest gap between a recorded heading change and the nearest of {−U_i·τ, 0, U_i·τ}.
    pub max_turn_error_rad: f64,
    /// Steps (per UAV) whose position, heading or altitude (13) does not allow.
    pub violations: usize,
}

/// Tolerances of [`DynamicsCheck`]: far above rounding, far below any real deviation.
const POSITION_TOLERANCE_M: f64 = 1e-6;
const TURN_TOLERANCE_RAD: f64 = 1e-9;

/// A trajectory that does not fit the scenario.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EvaluateError(pub String);

impl fmt::Display for EvaluateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "trajectory does not fit the scenario: {}", self.0)
    }
}

impl std::error::Error for EvaluateError {}

/// Evaluates a flown trajectory against a scenario. See the [module docs](self).
pub fn evaluate(scenario: &Scenario, trajectory: &Trajectory) -> Result<Evaluation, EvaluateError> {
    let model = Model::new(scenario);
    let (n, m) = (scenario.uavs.len(), scenario.nodes.len());
    let slots = scenario.mission.slots;
    let steps = scenario.mission.total_steps();
    check_shape(scenario, trajectory)?;

    let eta = model.eta;
    let mut ok_steps = 0usize;
    let mut disguise_sum = 0.0;
    let mut uav_disguise = vec![0.0; n];
    let mut node_ok = vec![0usize; m];
    let mut node_min = vec![f64::INFINITY; m];
    let mut uav_md_margin = vec![f64::INFINITY; n];
    let mut intervals = Vec::with_capacity(scenario.mission.intervals);
    let mut prev: Vec<(f64, f64)> = (0..n)
        .flat_map(|i| model.nodes.iter().map(move |q| (i, q)))
        .map(|(i, q)| bearing(&trajectory.states[i][0].position_m, q))
        .collect();
    let mut positions: Vec<Point> = vec![[0.0; 3]; n];
    let mut distance_sums = vec![0.0; n * m];

    for k in 0..scenario.mission.intervals {
        let mut iv = IntervalEvaluation {
            objective: 0.0,
            min_snr_margin_db: f64::INFINITY,
            min_separation_m: None,
            min_mean_distance_margin_m: f64::INFINITY,
            eavesdropping_steps: 0,
            feasible: true,
        };
        distance_sums.iter_mut().for_each(|d| *d = 0.0);
        for step in k * slots + 1..=(k + 1) * slots {
            for (p, s) in positions.iter_mut().zip(&trajectory.states) {
                *p = s[step].position_m;
            }
            let c_db = scenario.eavesdropping.threshold_db_at(step);
            let mut all_ok = true;
            for (j, q) in model.nodes.iter().enumerate() {
                let margin = linear_to_db(model.budget.combined(&positions, q)) - c_db; // (3), (10)
                node_min[j] = node_min[j].min(margin);
                iv.min_snr_margin_db = iv.min_snr_margin_db.min(margin);
                if margin >= 0.0 {
                    node_ok[j] += 1;
                } else {
                    all_ok = false;
                }
            }
            if all_ok {
                ok_steps += 1;
                iv.eavesdropping_steps += 1;
            }
            if let Some(sep) = min_separation_m(&positions) {
                // (11)
                iv.min_separation_m = Some(iv.min_separation_m.map_or(sep, |s: f64| s.min(sep)));
            }
            for (i, p) in positions.iter().enumerate() {
                for (j, q) in model.nodes.iter().enumerate() {
                    let next = bearing(p, q);
                    let change = slot_change(eta, prev[i * m + j], next);
                    prev[i * m + j] = next;
                    let g = change / model.slot_s; // (7)
                    disguise_sum += g;
                    uav_disguise[i] += g;
                    iv.objective += change / model.mean_distance_min_m[i]; // (9)
                    distance_sums[i * m + j] += distance(p, q);
                }
            }
        }
        for i in 0..n {
            for j in 0..m {
                let margin = distance_sums[i * m + j] / slots as f64 - model.mean_distance_min_m[i]; // (12)
                iv.min_mean_distance_margin_m = iv.min_mean_distance_margin_m.min(margin);
                uav_md_margin[i] = uav_md_margin[i].min(margin);
            }
        }
        iv.feasible = iv.eavesdropping_steps == slots
            && iv.min_separation_m.is_none_or(|d| d >= model.d_safe_m)
            && iv.min_mean_distance_margin_m >= 0.0;
        intervals.push(iv);
    }

    let steps_f = steps as f64;
    Ok(Evaluation {
        steps,
        eavesdropping_ratio: ok_steps as f64 / steps_f,
        mean_disguise: disguise_sum / (steps_f * (n * m) as f64),
        objective: intervals.iter().map(|iv| iv.objective).sum(),
        min_snr_margin_db: node_min.iter().copied().fold(f64::INFINITY, f64::min),
        min_separation_m: intervals.iter().filter_map(|iv| iv.min_separation_m).reduce(f64::min),
        min_mean_distance_margin_m: uav_md_margin.iter().copied().fold(f64::INFINITY, f64::min),
        infeasible_intervals: intervals.iter().filter(|iv| !iv.feasible).count(),
        uavs: (0..n)
            .map(|i| UavEvaluation {
                mean_disguise: uav_disguise[i] / (steps_f * m as f64),
                min_mean_distance_margin_m: uav_md_margin[i],
            })
            .collect(),
        nodes: (0..m)
            .map(|j| NodeEvaluation {
                eavesdropping_ratio: node_ok[j] as f64 / steps_f,
                min_snr_margin_db: node_min[j],
            })
            .collect(),
        intervals,
        dynamics: check_dynamics(&model, trajectory),
    })
}

/// Checks that `trajectory` holds every UAV of `scenario` at every step 0..=K·L.
pub(crate) fn check_shape(scenario: &Scenario, trajectory: &Trajectory) -> Result<(), EvaluateError> {
    let (n, steps) = (scenario.uavs.len(), scenario.mission.total_steps());
    if trajectory.states.len() != n {
        return Err(EvaluateError(format!("{} UAVs recorded, the scenario has {n}", trajectory.states.len())));
    }
    for (i, s) in trajectory.states.iter().enumerate() {
        if s.len() != steps + 1 {
            return Err(EvaluateError(format!(
                "`{}` has {} states; steps 0..={steps} need {}",
                scenario.uavs[i].name,
                s.len(),
                steps + 1
            )));
        }
    }
    Ok(())
}

/// Compares every recorded step with the moves (13) allows.
fn check_dynamics(model: &Model, trajectory: &Trajectory) -> DynamicsCheck {
    let mut check = DynamicsCheck { max_position_error_m: 0.0, max_turn_error_rad: 0.0, violations: 0 };
    for (kin, states) in model.kinematics.iter().zip(&trajectory.states) {
        for w in states.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let expected = kin.advance(a, b.position_m[2]);
            let dz = b.position_m[2] - a.position_m[2];
            let climb_error =
                Choice::ALL.iter().map(|c| (dz - c.sign() * kin.climb_m).abs()).fold(f64::INFINITY, f64::min);
            let position_error = distance(&expected, &b.position_m).hypot(climb_error);
            let turn = wrap_angle(b.heading_rad - a.heading_rad);
            let turn_error = Choice::ALL
                .iter()
                .map(|u| wrap_angle(turn - u.sign() * kin.turn_rad).abs())
                .fold(f64::INFINITY, f64::min);
            check.max_position_error_m = check.max_position_error_m.max(position_error);
            check.max_turn_error_rad = check.max_turn_error_rad.max(turn_error);
            if position_error > POSITION_TOLERANCE_M
                || turn_error > TURN_TOLERANCE_RAD
                || !kin.airspace.contains(b.position_m[2])
            {
                check.violations += 1;
            }
        }
    }
    check
}
