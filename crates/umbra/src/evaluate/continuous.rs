//! Verification between slots: the paper's constraints at every fine instant, not only at
//! slot instants.
//!
//! The planners check (10)–(12) at slot instants; the paper's (4) and (5) hold for all t, and so
//! must the obstacles: checked here at every fine instant, and on every straight segment in
//! closed form (whether it enters, and the least signed distance (O1) along it, which is what
//! `min_obstacle_clearance_m` reports).
//! [`evaluate_track`] recomputes the figures over a [`FineTrack`] (what `flight` flew, every
//! fine step h), and [`evaluate_segments`] does the same for an ideal run by sampling (13)'s
//! straight segments between slot instants at h: what a slot-only check misses.
//!
//! Fine instant k is at t = k·h; it belongs to step ⌈k/n⌉ (n fine steps per slot), whose
//! threshold C applies, and instant k·n is slot instant k. Figures range over instants with
//! t > 0, as the slot evaluator's range over steps 1..=K·L; with n = 1 they are the slot
//! evaluator's figures.

use crate::evaluate::kernel::tally;
use crate::evaluate::{EvaluateError, ViolationCounts};
use crate::execution::{FineSample, FineTrack};
use crate::mission::{MissionRecord, Trajectory};
use crate::model::dynamics::wrap_angle;
use crate::model::{Model, Point, distance};
use crate::scenario::{Scenario, limits};

/// Where the fine instants came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum TrackSource {
    /// The fine-step track flown by `flight`.
    Flight,
    /// (13)'s straight segments between the recorded slot states, sampled at h.
    Segments,
}

impl TrackSource {
    /// The word written to metrics.json.
    pub fn word(self) -> &'static str {
        match self {
            TrackSource::Flight => "flight",
            TrackSource::Segments => "segments",
        }
    }
}

/// The figures of a mission at every fine instant with t > 0.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuousEvaluation {
    /// Flown track or sampled segments.
    pub source: TrackSource,
    /// h, s.
    pub step_s: f64,
    /// Fine instants with t > 0 (per UAV): K·L·n.
    pub samples: usize,
    /// Share of those instants at which every node has F_j ≥ C: (4) over time.
    pub eavesdropping_time_ratio: f64,
    /// The time of the first fine instant from which every later one has F_j ≥ C at every
    /// node, s (h, the first instant, when every instant does; `None` when the last does not):
    /// the between-slot counterpart of the slot evaluator's acquisition step (with one sample
    /// per slot, that step times τ).
    pub acquisition_s: Option<f64>,
    /// min over instants and nodes of 10·log10 F_j − C, dB.
    pub min_snr_margin_db: f64,
    /// min over instants and pairs of δ_ih, m: (5) over time; `None` for a lone UAV.
    pub min_separation_m: Option<f64>,
    /// max over instants and UAVs of ‖p_i(t) − r_i(t)‖, the distance from the planned position
    /// at the same instant, m (0 for segments: the ideal execution flies the plan).
    pub max_tracking_error_m: f64,
    /// min over intervals, UAVs and nodes of (mean d_ij over the interval's instants − D_i), m:
    /// (6) with the integral sampled at h.
    pub min_mean_distance_margin_m: f64,
    /// Mean of (7) at the fine step, (η·|Δα_ij| + |Δd_ij|)/h, over instants, UAVs and nodes.
    pub mean_disguise: f64,
    /// Whether every fine step respects the bounds of (1); `None` for segments (which (1)
    /// cannot fly: their heading jumps at slot instants).
    pub bounds: Option<BoundsCheck>,
    /// Fine instants at which (4) or (5) breaks, and (interval, UAV, node) triples breaking
    /// (6): a run's between-slot health in one place (`dynamics` and `start` are 0 here).
    pub violations: ViolationCounts,
    /// min over UAVs, obstacles and straight segments — (13)'s segments between slots for an
    /// ideal run, the fine steps of a flown track — of the least signed distance (O1) along the
    /// segment, in closed form ([`crate::model::obstacle::Obstacle::segment_min_signed_distance_m`]),
    /// m: no point flown is closer to (or deeper inside) an obstacle. `None` without obstacles.
    pub min_obstacle_clearance_m: Option<f64>,
    /// (UAV, segment) pairs, over the same segments, whose least signed distance is negative:
    /// the segment enters an obstacle, decided exactly (O2); `None` without obstacles.
    pub obstacle_segments: Option<usize>,
}

/// The bounds of (1) checked over every fine step of a flown track.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundsCheck {
    /// max over steps and UAVs of v / V_i (airspeed as recorded).
    pub max_speed_ratio: f64,
    /// max over steps and UAVs of |wrap(Δθ)|/h / U_i.
    pub max_turn_ratio: f64,
    /// max over steps and UAVs of |Δz|/h / W_i.
    pub max_climb_ratio: f64,
    /// Lowest altitude flown, m.
    pub min_z_m: f64,
    /// Highest altitude flown, m.
    pub max_z_m: f64,
    /// Fine samples (per UAV) breaking a bound: v < 0 or v > V_i, |Δθ|/h > U_i, |Δz|/h > W_i
    /// (each beyond a 10⁻⁹ rounding tolerance) or z outside [Z_min, Z_max].
    pub violations: usize,
}

/// Rounding tolerance of [`BoundsCheck`], relative and absolute (m/s, rad/s).
const BOUND_TOLERANCE: f64 = 1e-9;

/// Evaluates a flown fine-step track against a scenario. See the [module docs](self).
pub fn evaluate_track(scenario: &Scenario, track: &FineTrack) -> Result<ContinuousEvaluation, EvaluateError> {
    let n = track.per_slot;
    let expected = scenario.mission.total_steps() * n + 1;
    check_shape(scenario, track.samples.len(), n)?;
    if !(track.step_s.is_finite() && track.step_s > 0.0) {
        return Err(EvaluateError::TrackStep { step_s: track.step_s });
    }
    for (i, s) in track.samples.iter().enumerate() {
        let uav = || scenario.uavs[i].name.clone();
        if s.len() != expected {
            return Err(EvaluateError::Length {
                uav: uav(),
                what: "fine samples",
                recorded: s.len(),
                last: expected - 1,
            });
        }
        let finite = |p: &Point| p.iter().all(|x| x.is_finite());
        if let Some(k) = s.iter().position(|f| {
            !finite(&f.position_m) || !finite(&f.reference_m) || !f.heading_rad.is_finite() || !f.speed_mps.is_finite()
        }) {
            return Err(EvaluateError::NonFinite { uav: uav(), step: k });
        }
    }
    let mut e = core(
        scenario,
        n,
        track.step_s,
        |i, k| track.samples[i][k].position_m,
        |i, k| {
            let s = &track.samples[i][k];
            distance(&s.position_m, &s.reference_m)
        },
    );
    e.source = TrackSource::Flight;
    e.bounds = Some(bounds(scenario, track));
    let (segments, least) = obstacle_segments(scenario, n, track.step_s, |i, k| track.samples[i][k].position_m);
    e.obstacle_segments = segments;
    e.min_obstacle_clearance_m = least.or(e.min_obstacle_clearance_m);
    Ok(e)
}

/// Over the straight segments between consecutive points of `position` (`n` per slot): the
/// (UAV, segment) pairs that enter an obstacle, and the least signed distance (O1) along any of
/// them, both from the closed-form least signed distance along each segment (whole slot
/// segments at a time when the points between them lie on (13)'s straight segments); `None`
/// without obstacles.
fn obstacle_segments(
    scenario: &Scenario,
    n: usize,
    step_s: f64,
    position: impl Fn(usize, usize) -> Point,
) -> (Option<usize>, Option<f64>) {
    if !scenario.has_obstacles() {
        return (None, None);
    }
    let total = scenario.mission.total_steps() * n;
    let (mut count, mut least) = (0, f64::INFINITY);
    for i in 0..scenario.uavs.len() {
        for k in 1..=total {
            let (a, b) = (position(i, k - 1), position(i, k));
            let (t0, t1) = ((k - 1) as f64 * step_s, k as f64 * step_s);
            let d = scenario
                .obstacles
                .iter()
                .map(|o| o.segment_min_signed_distance_m(&a, &b, t0, t1))
                .chain(scenario.operating_area.as_ref().map(|r| r.segment_min_signed_distance_m(&a, &b)))
                .fold(f64::INFINITY, f64::min);
            count += usize::from(d < 0.0);
            least = least.min(d);
        }
    }
    // With no segment (a mission of no steps), the instants' figure.
    (Some(count), least.is_finite().then_some(least))
}

/// Evaluates an ideal run between slots: (13)'s straight segments between consecutive slot
/// states of `trajectory`, sampled `per_slot` times per slot.
pub fn evaluate_segments(
    scenario: &Scenario,
    trajectory: &Trajectory,
    per_slot: usize,
) -> Result<ContinuousEvaluation, EvaluateError> {
    let n = per_slot.max(1);
    crate::evaluate::check_shape(scenario, trajectory)?;
    let mut e =
        core(scenario, n, scenario.mission.slot_s / n as f64, |i, k| segment_point(trajectory, i, k, n), |_, _| 0.0);
    // (13)'s segments whole: one per UAV and slot.
    let (segments, least) =
        obstacle_segments(scenario, 1, scenario.mission.slot_s, |i, k| trajectory.states[i][k].position_m);
    e.obstacle_segments = segments;
    e.min_obstacle_clearance_m = least.or(e.min_obstacle_clearance_m);
    Ok(e)
}

/// A mission's between-slot figures: its flown track if it has one, else its segments sampled
/// as [`segment_samples_per_slot`] says.
pub fn evaluate_record(scenario: &Scenario, record: &MissionRecord) -> Result<ContinuousEvaluation, EvaluateError> {
    match &record.track {
        Some(track) => evaluate_track(scenario, track),
        None => evaluate_segments(scenario, &record.trajectory, segment_samples_per_slot(scenario)),
    }
}

/// Samples per slot for checking (13)'s segments: ⌈τ/fine_step_s⌉ of `[execution]`, made
/// coarser if needed so that N·K·L·n stays within [`limits::MAX_TRACK_SAMPLES`] (at least 1).
pub fn segment_samples_per_slot(scenario: &Scenario) -> usize {
    let n = scenario.execution.samples_per_slot(scenario.mission.slot_s);
    let per_sample = scenario.uavs.len().max(1).saturating_mul(scenario.mission.total_steps().max(1));
    n.min(limits::MAX_TRACK_SAMPLES / per_sample).max(1)
}

/// (13)'s segments of `trajectory` as a [`FineTrack`], `per_slot` samples per slot: positions
/// interpolated linearly, the heading of the slot's start (the one (13) moves along), speed
/// the segment's horizontal length over τ, reference = position. For plotting and tests;
/// [`evaluate_segments`] does not need it.
pub fn segments(scenario: &Scenario, trajectory: &Trajectory, per_slot: usize) -> FineTrack {
    let n = per_slot.max(1);
    let tau = scenario.mission.slot_s;
    let samples = trajectory
        .states
        .iter()
        .enumerate()
        .map(|(i, states)| {
            if states.len() < 2 {
                return states
                    .iter()
                    .map(|s| FineSample {
                        position_m: s.position_m,
                        heading_rad: s.heading_rad,
                        speed_mps: 0.0,
                        reference_m: s.position_m,
                    })
                    .collect();
            }
            let last = (states.len() - 1) * n;
            (0..=last)
                .map(|k| {
                    let p = segment_point(trajectory, i, k, n);
                    let slot = (k / n).min(states.len() - 2);
                    let (a, b) = (&states[slot], &states[slot + 1]);
                    let horizontal = (b.position_m[0] - a.position_m[0]).hypot(b.position_m[1] - a.position_m[1]);
                    FineSample {
                        position_m: p,
                        heading_rad: if k % n == 0 { states[k / n].heading_rad } else { a.heading_rad },
                        speed_mps: horizontal / tau,
                        reference_m: p,
                    }
                })
                .collect()
        })
        .collect();
    FineTrack { step_s: tau / n as f64, per_slot: n, samples }
}

fn check_shape(scenario: &Scenario, uavs: usize, n: usize) -> Result<(), EvaluateError> {
    scenario.validate().map_err(EvaluateError::Scenario)?;
    if uavs != scenario.uavs.len() {
        return Err(EvaluateError::Uavs { recorded: uavs, expected: scenario.uavs.len() });
    }
    if n == 0 {
        return Err(EvaluateError::NoSamples);
    }
    Ok(())
}

/// The point at fine instant k on (13)'s segment between slot states k/n and k/n + 1.
fn segment_point(trajectory: &Trajectory, i: usize, k: usize, n: usize) -> Point {
    let states = &trajectory.states[i];
    let (l, r) = (k / n, k % n);
    if r == 0 {
        return states[l].position_m;
    }
    let (a, b) = (states[l].position_m, states[l + 1].position_m);
    let s = r as f64 / n as f64;
    [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])]
}

/// The figures over instants 1..=K·L·n, from `position(i, k)` and `error(i, k)`.
fn core(
    scenario: &Scenario,
    n: usize,
    step_s: f64,
    position: impl Fn(usize, usize) -> Point,
    error: impl Fn(usize, usize) -> f64,
) -> ContinuousEvaluation {
    let model = Model::new(scenario);
    let (uavs, m) = (scenario.uavs.len(), scenario.nodes.len());
    let t = tally(scenario, &model, n, position);
    let total = t.instants;
    let max_err =
        (1..=total).flat_map(|k| (0..uavs).map(move |i| (i, k))).map(|(i, k)| error(i, k)).fold(0.0, f64::max);
    let tf = total as f64;
    ContinuousEvaluation {
        source: TrackSource::Segments,
        step_s,
        samples: total,
        eavesdropping_time_ratio: t.eavesdropping_instants as f64 / tf, // (4)
        acquisition_s: match t.last_lapse_instant {
            None => Some(step_s),
            Some(k) if k >= total => None,
            Some(k) => Some((k + 1) as f64 * step_s),
        },
        min_snr_margin_db: t.min_snr_margin_db(),
        min_separation_m: t.min_separation_m(), // (5)
        max_tracking_error_m: max_err,
        min_mean_distance_margin_m: t.min_mean_distance_margin_m(), // (6)
        mean_disguise: t.change_sum / step_s / (tf * (uavs * m) as f64), // (7)
        bounds: None,
        violations: t.counts,
        min_obstacle_clearance_m: t.min_obstacle_clearance_m,
        obstacle_segments: None,
    }
}

/// The bounds of (1) over every fine step of `track`.
fn bounds(scenario: &Scenario, track: &FineTrack) -> BoundsCheck {
    let a = &scenario.airspace;
    let h = track.step_s;
    let mut b = BoundsCheck {
        max_speed_ratio: 0.0,
        max_turn_ratio: 0.0,
        max_climb_ratio: 0.0,
        min_z_m: f64::INFINITY,
        max_z_m: f64::NEG_INFINITY,
        violations: 0,
    };
    let over = |x: f64, limit: f64| x > limit * (1.0 + BOUND_TOLERANCE) + BOUND_TOLERANCE;
    for (u, samples) in scenario.uavs.iter().zip(&track.samples) {
        for (k, s) in samples.iter().enumerate() {
            let z = s.position_m[2];
            b.min_z_m = b.min_z_m.min(z);
            b.max_z_m = b.max_z_m.max(z);
            let mut bad = !a.contains(z) || s.speed_mps < 0.0 || over(s.speed_mps, u.speed_mps);
            b.max_speed_ratio = b.max_speed_ratio.max(s.speed_mps / u.speed_mps);
            if k > 0 {
                let p = &samples[k - 1];
                let turn = wrap_angle(s.heading_rad - p.heading_rad).abs() / h;
                let climb = (z - p.position_m[2]).abs() / h;
                b.max_turn_ratio = b.max_turn_ratio.max(turn / u.turn_rate_rps);
                b.max_climb_ratio = b.max_climb_ratio.max(climb / u.climb_rate_mps);
                bad |= over(turn, u.turn_rate_rps) || over(climb, u.climb_rate_mps);
            }
            b.violations += usize::from(bad);
        }
    }
    b
}
