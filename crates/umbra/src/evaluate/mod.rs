//! The evaluator: every metric and constraint margin, from recorded states alone.
//!
//! [`evaluate`] takes a scenario and a [`Trajectory`] (what was flown, however it was
//! planned) and recomputes (3), (7), (9), (10), (11) and (12) at every step (and the obstacles
//! and the outage criterion where the scenario has them), with the
//! per-instant kernel the between-slot checks also use at one sample per slot, plus a check
//! that each step is one of (13)'s moves and that step 0 is the scenario's start. Every
//! broken constraint is named ([`Violation`]). Everything Umbra reports comes from here, never
//! from a planner's own claims.
//!
//! Steps are numbered as in trajectory.csv: step 0 is the start, steps 1..=K·L are the
//! slots flown, and interval k holds steps k·L+1 ..= (k+1)·L. Per-step metrics (E, D, the
//! margins) range over steps 1..=K·L.
//!
//! [`continuous`] checks the same constraints between slots, on the fine-step track, and
//! [`series`] gives the per-step figures of plots and reports; both share the per-instant
//! kernel with [`evaluate`].

pub mod continuous;
mod kernel;
pub mod series;

pub use kernel::{MAX_LISTED_VIOLATIONS, Violation, ViolationCounts};

use crate::mission::Trajectory;
use crate::model::dynamics::{Choice, wrap_angle};
use crate::model::{Model, distance};
use crate::scenario::{Scenario, ScenarioError};
use kernel::{Tally, tally};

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
    /// Whether step 0 is the scenario's start state (within the position tolerance, 10⁻⁶ m by default, and 10⁻⁹ rad) for every UAV.
    pub start_matches: bool,
    /// How many times each constraint broke (steps for (10) and (11), (interval, UAV, node)
    /// triples for (12), UAV-steps for (13), UAVs for the start).
    pub violation_counts: ViolationCounts,
    /// The first [`MAX_LISTED_VIOLATIONS`] violations, each named by step, pair or node, and
    /// margin, in step order (the start and (13) after the constraints).
    pub violations: Vec<Violation>,
    /// How long eavesdropping took to begin and to last.
    pub acquisition: Acquisition,
    /// min over steps, UAVs and obstacles of the signed distance to the obstacle (O1), m
    /// (negative: inside); `None` without obstacles.
    pub min_obstacle_clearance_m: Option<f64>,
    /// Under the outage criterion: the outage probabilities and the decoded fraction.
    pub outage: Option<OutageEvaluation>,
}

/// The outage criterion's figures (O8): exact outage probabilities per node and step, and how
/// often seeded Rician fading draws decode.
#[derive(Clone, Debug, PartialEq)]
pub struct OutageEvaluation {
    /// ε.
    pub outage_max: f64,
    /// Fading draws per step and node.
    pub fading_draws: usize,
    /// max over steps and nodes of P(F_j < C).
    pub max_outage_probability: f64,
    /// Per node: max over steps of P(F_j < C).
    pub node_max_outage: Vec<f64>,
    /// Per node: the share of (step, draw) pairs at which the drawn F_j reaches C.
    pub node_decoded_fraction: Vec<f64>,
    /// The share of (step, draw) pairs at which every node's drawn F_j reaches C.
    pub decoded_fraction: f64,
    /// P(F_j < C) at steps 1..=K·L, index (step − 1)·M + j.
    pub per_step: Vec<f64>,
}

/// When (10) first held, and from when it held for good.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Acquisition {
    /// The first step from which every later step meets (10) at every node; `None` when the
    /// last step does not.
    pub acquisition_step: Option<usize>,
    /// The first step at which every node has F_j ≥ C; `None` when none does.
    pub first_eavesdropping_step: Option<usize>,
    /// E over the steps from `first_eavesdropping_step` on; `None` without one.
    pub eavesdropping_ratio_after_first: Option<f64>,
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
    /// Per UAV, in team order: the mean over steps 1..=K·L of UAV i's term of (3) divided by
    /// F_j, the node's MRC-combined SNR of (3) that (10) compares with C. Each share lies in
    /// [0, 1] and at every step they add up to 1, so their means do too; a UAV whose share is
    /// near 0 at every node hears nothing. Where some links are infinite (a UAV at the node)
    /// those share the step equally.
    pub uav_snr_share: Vec<f64>,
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

/// The default position tolerance of [`evaluate_with_tolerance`], m: far above rounding, far
/// below any real deviation.
pub const DEFAULT_POSITION_TOLERANCE_M: f64 = 1e-6;
/// The heading tolerance of [`DynamicsCheck`] and of the start check, rad.
const TURN_TOLERANCE_RAD: f64 = 1e-9;

/// A trajectory (or fine track) that does not fit the scenario, or a scenario that is not valid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EvaluateError {
    /// The scenario is not valid ([`Scenario::validate`]): its figures would be meaningless
    /// (no slots, for example, divides by zero).
    #[error("invalid scenario: {0}")]
    Scenario(ScenarioError),
    /// Not one row of states per UAV.
    #[error("{recorded} UAVs recorded, the scenario has {expected}")]
    Uavs {
        /// Rows recorded.
        recorded: usize,
        /// UAVs in the scenario.
        expected: usize,
    },
    /// A UAV's row does not cover every instant 0..=K·L·n.
    #[error("`{uav}` has {recorded} {what}; instants 0..={last} need {}", last + 1)]
    Length {
        /// The UAV's name.
        uav: String,
        /// `states` or `fine samples`.
        what: &'static str,
        /// Entries recorded.
        recorded: usize,
        /// The last instant index.
        last: usize,
    },
    /// A position or heading that is NaN or infinite.
    #[error("`{uav}` has a non-finite state at step {step}")]
    NonFinite {
        /// The UAV's name.
        uav: String,
        /// The step (or fine instant).
        step: usize,
    },
    /// A fine track with no samples per slot.
    #[error("a fine track needs at least one sample per slot")]
    NoSamples,
    /// A fine track whose step is not a positive, finite number of seconds.
    #[error("a fine track needs a positive, finite step, got {step_s} s")]
    TrackStep {
        /// The track's step, s.
        step_s: f64,
    },
}

/// Evaluates a flown trajectory against a scenario. See the [module docs](self).
///
/// Node positions are those of their tracks at each step; obstacles are checked at each step
/// (the segments between steps are [`crate::evaluate::continuous`]'s). Under the outage criterion a step
/// meets (10) when every node's exact P(F_j < C) is at most ε, and [`Evaluation::outage`] holds
/// the probabilities and the decoded fraction of seeded fading draws.
pub fn evaluate(scenario: &Scenario, trajectory: &Trajectory) -> Result<Evaluation, EvaluateError> {
    evaluate_with_tolerance(scenario, trajectory, DEFAULT_POSITION_TOLERANCE_M)
}

/// [`evaluate`] with `tolerance_m`, how far each recorded position may lie from the one flown
/// (for example 0.005·√3 = 0.0087 m for coordinates rounded to centimetres, so 0.01 covers
/// them): step 0 is the start when it lies within `tolerance_m` of it, and a step is a move of
/// (13) when its displacement is within 2·`tolerance_m` of one (both of its ends may be off by
/// `tolerance_m`; (13)'s displacement does not depend on the position). Headings are checked to
/// 10⁻⁹ rad whatever `tolerance_m` is. A `tolerance_m` that is negative or not finite counts as 0.
pub fn evaluate_with_tolerance(
    scenario: &Scenario,
    trajectory: &Trajectory,
    tolerance_m: f64,
) -> Result<Evaluation, EvaluateError> {
    let tolerance_m = if tolerance_m.is_finite() { tolerance_m.max(0.0) } else { 0.0 };
    check_shape(scenario, trajectory)?;
    let model = Model::new(scenario);
    let states = &trajectory.states;
    let mut t = tally(scenario, &model, 1, |i, k| states[i][k].position_m);
    let start_matches = check_start(scenario, trajectory, tolerance_m, &mut t);
    let dynamics = check_dynamics(&model, trajectory, 2.0 * tolerance_m, &mut t);
    let outage = scenario.eavesdropping.criterion.outage_max().map(|max| {
        let (node_decoded_fraction, decoded_fraction) = decoded(scenario, &model, trajectory);
        OutageEvaluation {
            outage_max: max,
            fading_draws: scenario.eavesdropping.fading_draws,
            max_outage_probability: t.node_max_outage.iter().copied().fold(0.0, f64::max),
            node_max_outage: t.node_max_outage.clone(),
            node_decoded_fraction,
            decoded_fraction,
            per_step: std::mem::take(&mut t.outage_series),
        }
    });
    let mut e = from_tally(scenario, t, dynamics, start_matches);
    e.outage = outage;
    Ok(e)
}

/// Seeded Rician fading at every step and node (stream: step, node): per node the share of draws
/// whose F_j reaches C, and the share of (step, draw) pairs at which every node's does.
fn decoded(scenario: &Scenario, model: &Model, trajectory: &Trajectory) -> (Vec<f64>, f64) {
    use crate::model::channel::db_to_linear;
    use crate::rng::{Purpose, Streams};
    let streams = Streams::new(scenario.mission.seed);
    let (m, draws) = (model.nodes.len(), scenario.eavesdropping.fading_draws);
    let gain = crate::model::rician::RicianGain::new(scenario.channel.rician_k, 1.0);
    let steps = scenario.mission.total_steps();
    let mut node_ok = vec![0usize; m];
    let mut joint = 0usize;
    let mut all = vec![true; draws];
    let mut terms = vec![0.0; trajectory.states.len()];
    for step in 1..=steps {
        let t_s = step as f64 * scenario.mission.slot_s;
        let c = db_to_linear(scenario.eavesdropping.threshold_db_at(step));
        all.iter_mut().for_each(|a| *a = true);
        for (j, ok) in node_ok.iter_mut().enumerate() {
            let q = model.world.node_at(j, t_s, &model.nodes[j]);
            for (t, states) in terms.iter_mut().zip(&trajectory.states) {
                *t = model.budget.snr(&states[step].position_m, &q); // (3)
            }
            let mut rng = streams.rng(Purpose::Fading, step, j);
            for a in all.iter_mut() {
                let f: f64 = terms.iter().map(|w| w * gain.sample(&mut rng)).sum();
                if f >= c {
                    *ok += 1;
                } else {
                    *a = false;
                }
            }
        }
        joint += all.iter().filter(|a| **a).count();
    }
    let total = (steps * draws) as f64;
    (node_ok.iter().map(|&k| k as f64 / total).collect(), joint as f64 / total)
}

fn from_tally(scenario: &Scenario, t: Tally, dynamics: DynamicsCheck, start_matches: bool) -> Evaluation {
    let (n, m) = (scenario.uavs.len(), scenario.nodes.len());
    let steps = t.instants;
    let steps_f = steps as f64;
    let tau = scenario.mission.slot_s;
    let intervals: Vec<IntervalEvaluation> = t
        .intervals
        .iter()
        .enumerate()
        .map(|(k, iv)| IntervalEvaluation {
            objective: iv.objective,
            min_snr_margin_db: iv.min_snr_margin_db,
            min_separation_m: iv.min_separation_m,
            min_mean_distance_margin_m: iv.min_mean_distance_margin_m,
            eavesdropping_steps: iv.eavesdropping_instants,
            feasible: t.interval_feasible(k),
        })
        .collect();
    Evaluation {
        steps,
        eavesdropping_ratio: t.eavesdropping_instants as f64 / steps_f,
        mean_disguise: t.change_sum / tau / (steps_f * (n * m) as f64), // (7)
        objective: intervals.iter().map(|iv| iv.objective).sum(),
        min_snr_margin_db: t.min_snr_margin_db(),
        min_separation_m: t.min_separation_m(),
        min_mean_distance_margin_m: t.min_mean_distance_margin_m(),
        infeasible_intervals: intervals.iter().filter(|iv| !iv.feasible).count(),
        uavs: (0..n)
            .map(|i| UavEvaluation {
                mean_disguise: t.uav_change[i] / tau / (steps_f * m as f64),
                min_mean_distance_margin_m: t.uav_mean_distance_margin_m[i],
            })
            .collect(),
        nodes: (0..m)
            .map(|j| NodeEvaluation {
                eavesdropping_ratio: t.node_ok[j] as f64 / steps_f,
                min_snr_margin_db: t.node_min_margin_db[j],
                uav_snr_share: t.share_sums[j * n..(j + 1) * n].iter().map(|s| (s / steps_f).clamp(0.0, 1.0)).collect(), // (3)
            })
            .collect(),
        intervals,
        dynamics,
        start_matches,
        acquisition: Acquisition {
            acquisition_step: match t.last_lapse_instant {
                None => Some(1),
                Some(k) if k >= steps => None,
                Some(k) => Some(k + 1),
            },
            first_eavesdropping_step: t.first_eavesdropping_instant,
            // Every step before the first success fails, so all successes come from it on.
            eavesdropping_ratio_after_first: t
                .first_eavesdropping_instant
                .map(|f| t.eavesdropping_instants as f64 / (steps - f + 1) as f64),
        },
        violation_counts: t.counts,
        violations: t.violations,
        min_obstacle_clearance_m: t.min_obstacle_clearance_m,
        outage: None,
    }
}

/// Checks that `scenario` is valid and that `trajectory` holds every UAV of it at every step
/// 0..=K·L, with finite numbers only.
pub(crate) fn check_shape(scenario: &Scenario, trajectory: &Trajectory) -> Result<(), EvaluateError> {
    scenario.validate().map_err(EvaluateError::Scenario)?;
    let (n, steps) = (scenario.uavs.len(), scenario.mission.total_steps());
    if trajectory.states.len() != n {
        return Err(EvaluateError::Uavs { recorded: trajectory.states.len(), expected: n });
    }
    for (i, s) in trajectory.states.iter().enumerate() {
        let uav = || scenario.uavs[i].name.clone();
        if s.len() != steps + 1 {
            return Err(EvaluateError::Length { uav: uav(), what: "states", recorded: s.len(), last: steps });
        }
        if let Some(step) =
            s.iter().position(|st| !st.position_m.iter().all(|x| x.is_finite()) || !st.heading_rad.is_finite())
        {
            return Err(EvaluateError::NonFinite { uav: uav(), step });
        }
    }
    Ok(())
}

/// Whether step 0 is the scenario's start for every UAV; lists the ones that are not.
fn check_start(scenario: &Scenario, trajectory: &Trajectory, tolerance_m: f64, t: &mut Tally) -> bool {
    let mut ok = true;
    for (uav, (u, states)) in scenario.uavs.iter().zip(&trajectory.states).enumerate() {
        let s = &states[0];
        let position_error_m = distance(&s.position_m, &u.start.position_m);
        let heading_error_rad = wrap_angle(s.heading_rad - u.start.heading_rad).abs();
        if position_error_m > tolerance_m || heading_error_rad > TURN_TOLERANCE_RAD {
            ok = false;
            t.add(Violation::Start { uav, position_error_m, heading_error_rad });
        }
    }
    ok
}

/// Compares every recorded step with the moves (13) allows: a step whose position is more than
/// `tolerance_m` from every allowed one is a violation.
fn check_dynamics(model: &Model, trajectory: &Trajectory, tolerance_m: f64, t: &mut Tally) -> DynamicsCheck {
    let mut check = DynamicsCheck { max_position_error_m: 0.0, max_turn_error_rad: 0.0, violations: 0 };
    for (uav, (kin, states)) in model.kinematics.iter().zip(&trajectory.states).enumerate() {
        for (step, w) in states.windows(2).enumerate() {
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
            // A recorded altitude may be off by half the step's tolerance, as its position.
            let (z, band) = (b.position_m[2], &kin.airspace);
            let outside_band = !band.contains(z)
                && !(band.z_min_m - tolerance_m / 2.0..=band.z_max_m + tolerance_m / 2.0).contains(&z);
            if position_error > tolerance_m || turn_error > TURN_TOLERANCE_RAD || outside_band {
                check.violations += 1;
                t.add(Violation::Dynamics {
                    step: step + 1,
                    uav,
                    position_error_m: position_error,
                    turn_error_rad: turn_error,
                    outside_band,
                });
            }
        }
    }
    check
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dynamics::UavState;

    fn at(x: f64, y: f64, z: f64) -> UavState {
        UavState { position_m: [x, y, z], heading_rad: 0.0 }
    }

    /// Two UAVs over one node at the origin, two steps: both 500 m away at step 1, then one at
    /// 500 m and one at 1000 m. A link's term of (3) is P·G0·Ω/(σ0²·d^a), so at twice the
    /// distance its share is 1/(1 + 2^a) and the nearer one's 2^a/(1 + 2^a).
    #[test]
    fn snr_shares_by_hand() {
        let mut s = Scenario::from_toml_str(crate::scenarios::CASE2).unwrap();
        assert_eq!(s.uavs.len(), 2);
        s.mission.intervals = 1;
        s.mission.slots = 2;
        s.nodes.truncate(1);
        s.nodes[0].position_m = [0.0, 0.0, 0.0];
        s.uavs[0].start = at(300.0, 0.0, 400.0);
        s.uavs[1].start = at(0.0, 300.0, 400.0);
        let near = [s.uavs[0].start, at(300.0, 0.0, 400.0), at(0.0, 400.0, 300.0)];
        let far = [s.uavs[1].start, at(0.0, 300.0, 400.0), at(600.0, 0.0, 800.0)];
        let traj = Trajectory { states: vec![near.to_vec(), far.to_vec()] };
        for a in [2.0, 3.0, 2.4] {
            s.channel.path_loss_exponent = a;
            let e = evaluate(&s, &traj).unwrap();
            let share = &e.nodes[0].uav_snr_share;
            let far_share = 1.0 / (1.0 + 2f64.powf(a));
            // a = 2: (0.5 + 0.8)/2 = 0.65 and (0.5 + 0.2)/2 = 0.35.
            let want = [(0.5 + (1.0 - far_share)) / 2.0, (0.5 + far_share) / 2.0];
            assert_eq!(share.len(), 2);
            for (got, want) in share.iter().zip(want) {
                assert!((got - want).abs() < 1e-12, "a = {a}: {share:?}, want {want}");
            }
            assert!((share[0] + share[1] - 1.0).abs() < 1e-12);
            if a == 2.0 {
                assert!((share[0] - 0.65).abs() < 1e-12 && (share[1] - 0.35).abs() < 1e-12, "{share:?}");
            }
        }
        // One UAV alone hears everything.
        let mut lone = s.clone();
        lone.uavs.truncate(1);
        let e = evaluate(&lone, &Trajectory { states: vec![near.to_vec()] }).unwrap();
        assert_eq!(e.nodes[0].uav_snr_share, vec![1.0]);
    }

    #[test]
    fn shares_of_infinite_and_zero_terms_still_add_up_to_one() {
        let mut sums = [0.0; 3];
        kernel::add_shares(&[1.0, f64::INFINITY, 3.0], &mut sums);
        assert_eq!(sums, [0.0, 1.0, 0.0]);
        kernel::add_shares(&[0.0, 0.0, 0.0], &mut sums);
        assert_eq!(sums, [1.0 / 3.0, 1.0 + 1.0 / 3.0, 1.0 / 3.0]);
        let mut sums = [0.0; 2];
        kernel::add_shares(&[1.0, 3.0], &mut sums);
        assert_eq!(sums, [0.25, 0.75]);
    }
}
