//! The validated problem: fleet, nodes, channel, limits and planner settings.
//!
//! A [`Scenario`] is built from a TOML file with [`Scenario::from_toml_str`] or in code;
//! either way [`Scenario::validate`] decides whether it describes a problem Umbra can fly.
//! Units are in the field names (`_m`, `_s`, `_mps`, `_rps`, `_db`, `_dbm`).

pub mod disturbances;
mod execution;
mod overrides;
pub mod params;
mod parse;
mod parse_world;
mod planner;
pub mod plausible;
mod world;

pub use execution::{ExecutionKind, ExecutionParams, ReplanFrom};
pub use planner::{Acceptance, PlannerKind, PlannerParams, RrtSettings, SearchSettings, TreeSettings, WarmStart};
pub use world::{Criterion, NodeTracks};

use crate::model::Model;
pub use crate::model::area::OperatingArea;
pub use crate::model::channel::Channel;
use crate::model::channel::LinkBudget;
pub use crate::model::dynamics::Airspace;
use crate::model::dynamics::{Kinematics, UavState};
pub use crate::model::fingerprint::Fingerprint;
pub use crate::model::obstacle::{Obstacle, Shape};
pub use crate::model::track::{Track, Waypoint};
use std::fmt;

/// A whole problem instance: what the paper's Section III calls the given data.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// A short label, echoed in outputs.
    pub name: String,
    /// Horizon, slot length and seed.
    pub mission: MissionParams,
    /// The altitude band of (1) and (13).
    pub airspace: Airspace,
    /// Link budget of (3).
    pub channel: Channel,
    /// Threshold C of (4)/(10), possibly changing over time.
    pub eavesdropping: Eavesdropping,
    /// Weight η of (7).
    pub disguise: Disguise,
    /// Safety distance of (5)/(11).
    pub safety: Safety,
    /// Which planner flies the mission and its settings.
    pub planner: PlannerParams,
    /// How plans are flown: (13) exactly, or the continuous model (1) with disturbances
    /// (optional table `[execution]`; default ideal).
    pub execution: ExecutionParams,
    /// Where the local frame lies on the Earth (optional table `[origin]`): x east, y north,
    /// z up at this geodetic point. Needed by `position_geo` and the exports.
    pub origin: Option<crate::model::geodetic::Origin>,
    /// The UAV team, in the order used everywhere (uav index i).
    pub uavs: Vec<Uav>,
    /// The ground nodes, in the order used everywhere (node index j).
    pub nodes: Vec<Node>,
    /// Obstacles and no-fly zones (`[[obstacle]]`, optional): no UAV may ever be inside one.
    pub obstacles: Vec<Obstacle>,
    /// Where the team may fly (`[operating_area]`, optional): no UAV may ever be outside it.
    pub operating_area: Option<OperatingArea>,
}

/// Receding-horizon settings: K intervals of L slots of τ seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct MissionParams {
    /// K, the number of planning intervals flown. Paper: 10.
    pub intervals: usize,
    /// L, slots per interval. Paper: 15.
    pub slots: usize,
    /// τ, the slot length in seconds. Paper: 1 s.
    pub slot_s: f64,
    /// Seed from which every random stream of a run derives.
    pub seed: u64,
}

impl MissionParams {
    /// K·L, the number of slots flown (steps 1..=K·L).
    pub fn total_steps(&self) -> usize {
        self.intervals * self.slots
    }
}

/// Threshold C of (4) and (10), with optional changes over time (Fig. 9), and the criterion
/// that judges it.
#[derive(Clone, Debug, PartialEq)]
pub struct Eavesdropping {
    /// C in dB from step 1. Paper: 3 dB.
    pub threshold_db: f64,
    /// Later thresholds, in increasing `from_step` order.
    pub schedule: Vec<ThresholdChange>,
    /// `criterion`: the mean SNR against C, (10) (the paper's, the default), or the outage
    /// probability under Rician fading against ε.
    pub criterion: Criterion,
    /// `fading_draws`: Rician fading draws per slot and node for the evaluator's decoded fraction
    /// under the outage criterion (default 1000).
    pub fading_draws: usize,
}

/// From `from_step` on (inclusive), the threshold is `threshold_db`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThresholdChange {
    /// First step (1-based, as in trajectory.csv) at which the new threshold holds.
    pub from_step: usize,
    /// The new C in dB.
    pub threshold_db: f64,
}

impl Eavesdropping {
    /// Default of `fading_draws`.
    pub const DEFAULT_FADING_DRAWS: usize = 1000;

    /// C in dB at a step (1-based): the last schedule entry at or before it, else the base.
    pub fn threshold_db_at(&self, step: usize) -> f64 {
        self.schedule.iter().rev().find(|c| c.from_step <= step).map_or(self.threshold_db, |c| c.threshold_db)
    }

    /// The largest C in force at any step from `step` (1-based) on, dB: the threshold a plan
    /// ending before `step` must leave the team ready for.
    pub fn max_threshold_db_from(&self, step: usize) -> f64 {
        self.schedule
            .iter()
            .filter(|c| c.from_step > step)
            .map(|c| c.threshold_db)
            .fold(self.threshold_db_at(step), f64::max)
    }

    /// The largest C of the mission (from step 1 on), dB.
    pub fn max_threshold_db(&self) -> f64 {
        self.max_threshold_db_from(1)
    }
}

/// Weights of the disguise metric (7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disguise {
    /// η, the weight of the angular term. Paper: 10 (Fig. 3 uses 1).
    pub eta: f64,
}

/// Collision avoidance (5) and (11).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Safety {
    /// d_safe in metres. Paper: 20 m.
    pub d_safe_m: f64,
}

/// One UAV: its start state and its limits (heterogeneous, as in the paper).
#[derive(Clone, Debug, PartialEq)]
pub struct Uav {
    /// Unique name, e.g. `uav1`.
    pub name: String,
    /// State at step 0.
    pub start: UavState,
    /// V_i, the constant horizontal speed of (13), m/s.
    pub speed_mps: f64,
    /// U_i, the turn rate of each turn choice, rad/s. Paper: 1 rad/s.
    pub turn_rate_rps: f64,
    /// W_i, the climb rate of each climb choice, m/s. Paper: 10 m/s.
    pub climb_rate_mps: f64,
    /// D_i of (6)/(12): the least interval-mean distance to every node, m.
    pub mean_distance_min_m: f64,
}

/// A ground node (a transmitter eavesdropped on).
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// Unique name, e.g. `node1`.
    pub name: String,
    /// q_j in metres at t = 0; the paper's nodes are on the ground (z = 0).
    pub position_m: [f64; 3],
    /// How it moves (`velocity_mps` or `[[node.track]]`); `None`: stationary, as in the paper.
    pub track: Option<Track>,
}

/// Upper limits that keep a valid scenario within memory and index widths.
pub mod limits {
    /// Most UAVs in a team.
    pub const MAX_UAVS: usize = 10_000;
    /// The largest team the benchmarks measure (`n200_m20` in `crates/umbra/benches`): beyond
    /// it `umbra generate` warns of the cost.
    pub const MEASURED_UAVS: usize = 200;
    /// The most nodes a shipped scenario has (`scenarios/scale/n50-m50.toml`): beyond them
    /// `umbra generate` warns of the cost.
    pub const MEASURED_NODES: usize = 50;
    /// Most ground nodes.
    pub const MAX_NODES: usize = 10_000;
    /// Most recorded states, N·(K·L + 1).
    pub const MAX_STATES: usize = 50_000_000;
    /// Most samples R per tree.
    pub const MAX_SAMPLES: usize = 5_000_000;
    /// `planner.polish`.
    pub const MAX_POLISH: u32 = 1000;
    /// `planner.polish_window`: 3^6 = 729 turn sequences per slot is already slow.
    pub const MAX_POLISH_WINDOW: usize = 6;
    /// `planner.dual_rounds`.
    pub const MAX_DUAL_ROUNDS: usize = 10_000;
    /// `planner.primitives`: a UAV has at most 6·L + 2 such paths.
    pub const MAX_PRIMITIVES: usize = 100_000;
    /// `planner.certify_intervals`.
    pub const MAX_CERTIFY_INTERVALS: usize = 100;
    /// Most slots L per interval.
    pub const MAX_SLOTS: usize = 10_000;
    /// Most fine-track samples a `flight` mission records, N·(K·L·⌈τ/fine_step_s⌉ + 1).
    pub const MAX_TRACK_SAMPLES: usize = 10_000_000;
    /// Largest magnitude of a coordinate, and of the distance a UAV can fly in a mission, m
    /// (a million km): every distance, angle and SNR computed from them is a finite number.
    pub const MAX_EXTENT_M: f64 = 1e9;
    /// Largest magnitude of a level in dB (powers, gains, thresholds, margins).
    pub const MAX_LEVEL_DB: f64 = 1000.0;
    /// Largest slot length τ, s.
    pub const MAX_SLOT_S: f64 = 1e6;
    /// Largest rate (speed, climb rate, wind, gusts), m/s, and turn rate, rad/s.
    pub const MAX_RATE: f64 = 1e6;
    /// Largest magnitude of a heading, rad (a start's, or a recorded trajectory's).
    pub const MAX_HEADING_RAD: f64 = 1e6;
    /// Largest path-loss exponent a.
    pub const MAX_PATH_LOSS_EXPONENT: f64 = 10.0;
    /// Least distance between a node and the airspace band, m.
    pub const MIN_NODE_GAP_M: f64 = 1e-3;
    /// Most obstacles.
    pub const MAX_OBSTACLES: usize = 1000;
    /// Most vertices of an obstacle's footprint.
    pub const MAX_VERTICES: usize = 10_000;
    /// Most waypoints of a track.
    pub const MAX_WAYPOINTS: usize = 100_000;
    /// Most fading draws per slot and node.
    pub const MAX_FADING_DRAWS: usize = 1_000_000;
    /// Largest Rician factor K under the outage criterion (its inversion is tested to K = 60).
    pub const MAX_OUTAGE_RICIAN_K: f64 = 100.0;
}

/// Why a scenario is not valid: the key it concerns and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioError {
    /// The dotted key path, e.g. `uav[1].speed_mps` (0-based array index), or empty for
    /// the whole document.
    pub key: String,
    /// 1-based line in the source text, where known.
    pub line: Option<usize>,
    /// What is wrong and what would be valid.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(line) = self.line {
            write!(f, "line {line}: ")?;
        }
        if !self.key.is_empty() {
            write!(f, "key `{}`: ", self.key)?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for ScenarioError {}

impl ScenarioError {
    /// An error about `key` (a dotted path; empty for the whole scenario).
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self { key: key.into(), line: None, message: message.into() }
    }

    /// The same error about another key.
    pub fn at_key(self, key: impl Into<String>) -> Self {
        Self { key: key.into(), ..self }
    }
}

fn finite(key: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() { Ok(()) } else { Err(ScenarioError::new(key, format!("must be a finite number, got {v}"))) }
}

fn positive(key: &str, v: f64) -> Result<(), ScenarioError> {
    finite(key, v)?;
    if v > 0.0 { Ok(()) } else { Err(ScenarioError::new(key, format!("must be positive, got {v}"))) }
}

/// `v` is finite and at most `max` in magnitude: numbers beyond would make distances, angles
/// or SNRs that a f64 cannot hold.
fn at_most(key: &str, v: f64, max: f64) -> Result<(), ScenarioError> {
    finite(key, v)?;
    if v.abs() <= max {
        Ok(())
    } else {
        Err(ScenarioError::new(
            key,
            format!("{} is beyond ±{max:e}, the range within which Umbra's distances and SNRs stay finite", short(v)),
        ))
    }
}

/// A number as a person reads it: `1e308`, not 309 digits.
fn short(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e6).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}

fn count_in(key: &str, v: usize, max: usize) -> Result<(), ScenarioError> {
    if v == 0 {
        Err(ScenarioError::new(key, "must be at least 1"))
    } else if v > max {
        Err(ScenarioError::new(key, format!("must be at most {max}, got {v}")))
    } else {
        Ok(())
    }
}

impl Scenario {
    /// Parses and validates a scenario from TOML text (the schema is in the README).
    ///
    /// Errors name the key and, where the parser knows it, the line.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        parse::from_toml_str(text)
    }

    /// [`Scenario::from_toml_str`], and the scenario's [`Scenario::warnings`] with the line of
    /// each key in `text`.
    pub fn from_toml_str_with_warnings(text: &str) -> Result<(Self, Vec<ScenarioError>), ScenarioError> {
        let s = parse::from_toml_str(text)?;
        let warnings = s
            .warnings()
            .into_iter()
            .map(|mut w| {
                w.line = parse::line_of_key(text, &w.key);
                w
            })
            .collect();
        Ok((s, warnings))
    }

    /// Things that are valid but probably not meant: a heading beyond ±2π (degrees given
    /// where radians are expected), a value outside its plausible physical range
    /// ([`plausible::PLAUSIBLE`]: speeds, turn and climb rates, slot length, node speeds, wind
    /// against airspeed) with the likely unit mistake, or `[execution]` disturbances that a kind
    /// other than `flight` ignores ([`disturbances`]). Each names its key.
    pub fn warnings(&self) -> Vec<ScenarioError> {
        let mut out = plausible::warnings(self);
        for (i, u) in self.uavs.iter().enumerate() {
            let h = u.start.heading_rad;
            if h.abs() > std::f64::consts::TAU {
                out.push(ScenarioError::new(
                    format!("uav[{i}].heading_rad"),
                    format!(
                        "{h} is more than 2π in magnitude: headings are in radians (degrees? {h}° is {:.6} rad)",
                        h.to_radians()
                    ),
                ));
            }
        }
        if let disturbances::Check::Warning(unflown) = disturbances::check(&self.execution, &[]) {
            out.extend(unflown.iter().map(disturbances::Unflown::to_warning));
        }
        if self.planner.rrt.acceptance.is_robust() && self.nodes.iter().any(|n| n.track.is_some()) {
            out.push(ScenarioError::new(
                "planner.robust",
                "with moving nodes, a UAV that misses plans loiters while the nodes move on: (10)-(12) hold \
                 for every pattern of misses only while a plan certified for up to \
                 `planner.certify_intervals` intervals is found in time (docs/team.md)",
            ));
        }
        out
    }

    /// The scenario written back as TOML in the same schema; it parses to an equal scenario.
    pub fn to_toml_string(&self) -> String {
        parse::to_toml_string(self)
    }

    /// Checks every rule a valid scenario obeys; the TOML reader calls it too.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        // The declared ranges of the model's keys (params/model.rs).
        let m = &self.mission;
        params::INTERVALS.check_count(m.intervals as u64)?;
        params::SLOTS.check_count(m.slots as u64)?;
        params::SLOT_S.check_real(m.slot_s)?;

        let a = &self.airspace;
        params::Z_MIN_M.check_real(a.z_min_m)?;
        params::Z_MAX_M.check_real(a.z_max_m)?;
        if a.z_min_m >= a.z_max_m {
            return Err(ScenarioError::new(
                "airspace.z_max_m",
                format!("must exceed z_min_m ({}), got {}", a.z_min_m, a.z_max_m),
            ));
        }

        let c = &self.channel;
        params::TX_POWER_DBM.check_real(c.tx_power_dbm)?;
        params::NOISE_DBM.check_real(c.noise_dbm)?;
        params::REFERENCE_GAIN_DB.check_real(c.reference_gain_db)?;
        params::PATH_LOSS_EXPONENT.check_real(c.path_loss_exponent)?;
        params::RICIAN_K.check_real(c.rician_k)?;
        params::OMEGA.check_real(c.omega)?;
        let gain_db = c.tx_power_dbm + c.reference_gain_db - c.noise_dbm + 10.0 * c.omega.log10();
        if !(10f64.powf(gain_db / 10.0)).is_normal() {
            return Err(ScenarioError::new(
                "channel",
                format!("the link budget P·G0·Ω/σ0² = {gain_db} dB is outside the range of f64"),
            ));
        }

        let e = &self.eavesdropping;
        params::THRESHOLD_DB.check_real(e.threshold_db)?;
        let mut last = 0;
        for (k, ch) in e.schedule.iter().enumerate() {
            let key = format!("eavesdropping.schedule[{k}]");
            if ch.from_step <= last {
                return Err(ScenarioError::new(
                    format!("{key}.from_step"),
                    if k == 0 {
                        "must be at least 1 (steps are numbered from 1)".to_string()
                    } else {
                        format!("must exceed the previous entry's from_step ({last}), got {}", ch.from_step)
                    },
                ));
            }
            last = ch.from_step;
            params::THRESHOLD_DB.check_real(ch.threshold_db).map_err(|e| e.at_key(format!("{key}.threshold_db")))?;
        }

        params::ETA.check_real(self.disguise.eta)?;
        params::D_SAFE_M.check_real(self.safety.d_safe_m)?;

        // The declared ranges of every [planner] key (params.rs).
        self.planner.check()?;

        if let Some(o) = &self.origin {
            o.check().map_err(|(k, m)| ScenarioError::new(format!("origin.{k}"), m))?;
        }

        let x = &self.execution;
        // The declared ranges of every [execution] key (params.rs).
        params::FINE_STEP_S.check_real(x.fine_step_s)?;
        params::WIND_MPS.check_real(x.wind_mps)?;
        params::WIND_DIR_DEG.check_real(x.wind_dir_deg)?;
        params::GUST_MPS.check_real(x.gust_mps)?;
        params::GUST_TAU_S.check_real(x.gust_tau_s)?;
        params::NOISE_M.check_real(x.noise_m)?;

        count_in("uav", self.uavs.len(), limits::MAX_UAVS)?;
        count_in("node", self.nodes.len(), limits::MAX_NODES)?;
        let states = self.uavs.len().saturating_mul(m.total_steps().saturating_add(1));
        if m.intervals.saturating_mul(m.slots) > u32::MAX as usize || states > limits::MAX_STATES {
            return Err(ScenarioError::new(
                "mission.intervals",
                format!(
                    "the mission would record {states} UAV states (N·(K·L+1)); at most {} are allowed",
                    limits::MAX_STATES
                ),
            ));
        }

        if x.kind.flies_continuously() {
            let samples = (m.total_steps() as f64 * x.samples_per_slot(m.slot_s) as f64 + 1.0) * self.uavs.len() as f64;
            if samples > limits::MAX_TRACK_SAMPLES as f64 {
                return Err(ScenarioError::new(
                    "execution.fine_step_s",
                    format!(
                        "flight would record {samples} fine-track samples (N·(K·L·⌈τ/fine_step_s⌉+1)); at most {} are allowed: use a larger step",
                        limits::MAX_TRACK_SAMPLES
                    ),
                ));
            }
        }

        let mut names: Vec<(&str, String)> = Vec::new();
        for (i, u) in self.uavs.iter().enumerate() {
            let key = |f: &str| format!("uav[{i}].{f}");
            if u.name.trim().is_empty() {
                return Err(ScenarioError::new(key("name"), "must not be empty"));
            }
            names.push((&u.name, key("name")));
            for (axis, v) in ["x", "y", "z"].iter().zip(u.start.position_m) {
                at_most(&format!("{} ({axis})", key("position_m")), v, limits::MAX_EXTENT_M)?;
            }
            at_most(&key("heading_rad"), u.start.heading_rad, limits::MAX_HEADING_RAD)?;
            params::SPEED_MPS.check_real_at(i, u.speed_mps)?;
            params::TURN_RATE_RPS.check_real_at(i, u.turn_rate_rps)?;
            params::CLIMB_RATE_MPS.check_real_at(i, u.climb_rate_mps)?;
            params::MEAN_DISTANCE_MIN_M.check_real_at(i, u.mean_distance_min_m)?;
            // Everywhere the UAV can fly stays within the representable extent.
            let reach = u.speed_mps * m.slot_s * m.total_steps() as f64;
            let far = u.start.position_m[0].abs().max(u.start.position_m[1].abs()) + reach;
            if far.is_nan() || far > limits::MAX_EXTENT_M {
                let (k, v) = if m.slot_s * m.total_steps() as f64 > limits::MAX_EXTENT_M / 1000.0 {
                    ("mission.slot_s".to_string(), m.slot_s)
                } else {
                    (key("speed_mps"), u.speed_mps)
                };
                return Err(ScenarioError::new(
                    k,
                    format!(
                        "{}: `{}` could fly {reach:e} m (V·τ·K·L) and reach {far:e} m from the origin, beyond the ±{:e} m within which Umbra's distances and SNRs stay finite",
                        short(v),
                        u.name,
                        limits::MAX_EXTENT_M
                    ),
                ));
            }
            let z = u.start.position_m[2];
            if !a.contains(z) {
                return Err(ScenarioError::new(
                    key("position_m"),
                    format!("start altitude {z} m is outside the airspace [{}, {}] m", a.z_min_m, a.z_max_m),
                ));
            }
        }
        for (j, n) in self.nodes.iter().enumerate() {
            let key = |f: &str| format!("node[{j}].{f}");
            if n.name.trim().is_empty() {
                return Err(ScenarioError::new(key("name"), "must not be empty"));
            }
            names.push((&n.name, key("name")));
            for (axis, v) in ["x", "y", "z"].iter().zip(n.position_m) {
                at_most(&format!("{} ({axis})", key("position_m")), v, limits::MAX_EXTENT_M)?;
            }
            // A node inside the band could be flown through: d_ij = 0 makes (3) infinite.
            let z = n.position_m[2];
            if z > a.z_min_m - limits::MIN_NODE_GAP_M && z < a.z_max_m + limits::MIN_NODE_GAP_M {
                return Err(ScenarioError::new(
                    key("position_m"),
                    format!(
                        "the node's altitude {z} m lies inside (or within {} m of) the airspace [{}, {}] m, where a UAV could fly through it; \
                         nodes must lie below z_min_m (or above z_max_m)",
                        limits::MIN_NODE_GAP_M,
                        a.z_min_m,
                        a.z_max_m
                    ),
                ));
            }
        }
        for (k, (name, key)) in names.iter().enumerate() {
            if let Some((_, first)) = names[..k].iter().find(|(n, _)| n == name) {
                return Err(ScenarioError::new(
                    key.clone(),
                    format!("duplicate name `{name}` (also used by `{first}`)"),
                ));
            }
        }
        if self.execution.kind == ExecutionKind::Flight {
            // Into a wind w ≥ V_i the UAV's ground speed V_i − w is zero or negative: it cannot
            // follow (13)'s plan at all, let alone at V_i.
            let slowest = self.uavs.iter().enumerate().min_by(|a, b| a.1.speed_mps.total_cmp(&b.1.speed_mps));
            if let Some((i, u)) = slowest.filter(|(_, u)| self.execution.wind_mps >= u.speed_mps) {
                return Err(ScenarioError::new(
                    "execution.wind_mps",
                    format!(
                        "a mean wind of {} m/s is at or above the slowest UAV's airspeed (`{}`, uav[{i}].speed_mps = {} m/s): \
                         flown into the wind it stands still or drifts backwards, so no plan can be flown",
                        short(self.execution.wind_mps),
                        u.name,
                        u.speed_mps
                    ),
                ));
            }
        }
        self.validate_world()?;
        self.check_snr_range()?;
        let d_safe = self.safety.d_safe_m;
        for i in 0..self.uavs.len() {
            for h in 0..i {
                let d = crate::model::distance(&self.uavs[i].start.position_m, &self.uavs[h].start.position_m);
                if d < d_safe {
                    return Err(ScenarioError::new(
                        format!("uav[{i}].position_m"),
                        format!(
                            "`{}` starts {d:.3} m from `{}`, closer than safety.d_safe_m = {d_safe} m",
                            self.uavs[i].name, self.uavs[h].name
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Every SNR of (3) the mission can meet is a finite, positive number: at the farthest a
    /// UAV can be from a node, and at the closest (a node's gap to the altitude band).
    fn check_snr_range(&self) -> Result<(), ScenarioError> {
        let budget = LinkBudget::new(&self.channel);
        let steps = self.mission.total_steps() as f64;
        let horizontal = |p: &[f64; 3]| p[0].abs().max(p[1].abs());
        let uav_far = self
            .uavs
            .iter()
            .map(|u| horizontal(&u.start.position_m) + u.speed_mps * self.mission.slot_s * steps)
            .fold(0.0, f64::max);
        let a = &self.airspace;
        let duration = self.mission.slot_s * steps;
        for (j, n) in self.nodes.iter().enumerate() {
            let q = &n.position_m;
            let moved = n.track.as_ref().map_or(0.0, |t| t.excursion_m(duration));
            let h = std::f64::consts::SQRT_2 * (uav_far + horizontal(q) + moved);
            let v = (a.z_max_m - q[2]).abs().max((a.z_min_m - q[2]).abs());
            let far = budget.snr_at_sq(h * h + v * v);
            let gap = (a.z_min_m - q[2]).max(q[2] - a.z_max_m);
            let near = budget.snr_at_sq(gap * gap);
            if !(far.is_normal() && near.is_finite()) {
                return Err(ScenarioError::new(
                    format!("node[{j}].position_m"),
                    format!(
                        "the mean SNR of (3) at `{}` would range from {far:e} (at {:e} m) to {near:e} (at {gap:e} m), outside what a f64 holds: \
                         check channel (P, σ0², G0, a) and the extent of the scenario",
                        n.name,
                        (h * h + v * v).sqrt()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The identity of this scenario's content ([`crate::model::fingerprint`]): equal for
    /// scenarios equal in every field but `mission.seed`, different when any other field
    /// differs. Planners, executions and models keep the fingerprint of the scenario they were
    /// built for and refuse problems of another. The seed is left out: it names a run's random
    /// streams, which planners and executions are handed with each interval, so one planner may
    /// fly the same scenario under many seeds.
    pub fn fingerprint(&self) -> Fingerprint {
        Fingerprint::of(&Content(self))
    }

    /// The UAVs' start states, in team order.
    pub fn start_states(&self) -> Vec<UavState> {
        self.uavs.iter().map(|u| u.start).collect()
    }

    /// Whether anything constrains where a UAV may be: an obstacle or the operating area.
    pub fn has_obstacles(&self) -> bool {
        !self.obstacles.is_empty() || self.operating_area.is_some()
    }

    /// The name of solid `k` as [`crate::model::world::World::clearance`] numbers them: obstacle
    /// `k`, or the operating area after the last obstacle.
    pub fn solid_name(&self, k: usize) -> &str {
        match (self.obstacles.get(k), &self.operating_area) {
            (Some(o), _) => &o.name,
            (None, Some(a)) if k == self.obstacles.len() => &a.name,
            _ => "?",
        }
    }

    /// The index of the UAV with this name.
    pub fn uav_index(&self, name: &str) -> Option<usize> {
        self.uavs.iter().position(|u| u.name == name)
    }
}

/// A scenario's fields but the seed, rendered for [`Scenario::fingerprint`]. The patterns name
/// every field, so a field added to [`Scenario`] or [`MissionParams`] must be added here.
struct Content<'a>(&'a Scenario);

impl fmt::Debug for Content<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Scenario {
            name,
            mission,
            airspace,
            channel,
            eavesdropping,
            disguise,
            safety,
            planner,
            execution,
            origin,
            uavs,
            nodes,
            obstacles,
            operating_area,
        } = self.0;
        let MissionParams { intervals, slots, slot_s, seed: _ } = mission;
        let mut f = f.debug_struct("Scenario");
        f.field("name", name)
            .field("intervals", intervals)
            .field("slots", slots)
            .field("slot_s", slot_s)
            .field("airspace", airspace)
            .field("channel", channel)
            .field("eavesdropping", eavesdropping)
            .field("disguise", disguise)
            .field("safety", safety)
            .field("planner", planner)
            .field("execution", execution)
            .field("origin", origin)
            .field("uavs", uavs)
            .field("nodes", nodes)
            .field("obstacles", obstacles);
        // Only when there is one, so that scenarios without an area keep their fingerprints.
        if let Some(area) = operating_area {
            f.field("operating_area", area);
        }
        f.finish()
    }
}

impl Uav {
    /// This UAV's increments of (13) for slots of `slot_s` seconds in `airspace`.
    pub fn kinematics(&self, slot_s: f64, airspace: Airspace) -> Kinematics {
        Kinematics::new(self.speed_mps, self.climb_rate_mps, self.turn_rate_rps, slot_s, airspace)
    }
}

// The model is built here, beside the scenario it reads, so that `model` never depends on
// `scenario`.
impl Model {
    /// The model of a (valid) scenario.
    pub fn new(s: &Scenario) -> Self {
        Self {
            kinematics: s.uavs.iter().map(|u| u.kinematics(s.mission.slot_s, s.airspace)).collect(),
            budget: LinkBudget::new(&s.channel),
            nodes: s.nodes.iter().map(|n| n.position_m).collect(),
            eta: s.disguise.eta,
            d_safe_m: s.safety.d_safe_m,
            mean_distance_min_m: s.uavs.iter().map(|u| u.mean_distance_min_m).collect(),
            slots: s.mission.slots,
            slot_s: s.mission.slot_s,
            deviation_m: 0.0,
            cert_deviation_m: 0.0,
            world: std::sync::Arc::new(crate::model::world::World {
                obstacles: s.obstacles.clone(),
                area: s.operating_area.clone(),
                node_tracks: s.nodes.iter().map(|n| n.track.clone()).collect(),
                tracks_known: s.planner.node_tracks == NodeTracks::Known,
            }),
            interval_nodes: crate::model::world::IntervalNodes::default(),
            check_obstacles: false,
            outage: None,
            obstacle_margin_m: 0.0,
            mission_end_s: s.mission.total_steps() as f64 * s.mission.slot_s,
            cert_intervals: s.planner.certify_intervals,
            cert_horizon: 1,
            fingerprint: s.fingerprint(),
            background: None,
        }
    }

    /// The model a planner plans against: d_safe raised by `[planner] margin_m`, and the same
    /// margin kept from obstacles. (The threshold margin is applied by
    /// `plan::IntervalProblem::thresholds_db`.)
    pub fn planning(s: &Scenario) -> Self {
        let mut m = Self::new(s);
        m.d_safe_m += s.planner.margin_m;
        m.obstacle_margin_m = s.planner.margin_m;
        m
    }

    /// Sets ρ (`planner.deviation_m`) and the deviation the terminal certificate covers, which
    /// depends on where each interval is planned from (`execution.replan_from`): 2ρ from the
    /// flown state, ρ from the plan's end, which is then exactly the next interval's start.
    /// Leaves d_safe as it is: a planner that keeps paths 2ρ further apart raises it itself.
    pub fn set_deviation(&mut self, s: &Scenario) {
        let rho = s.planner.rrt.deviation_m;
        self.deviation_m = rho;
        self.cert_deviation_m = match s.execution.replan_from {
            ReplanFrom::Flown => 2.0 * rho,
            ReplanFrom::Plan => rho,
        };
    }
}
