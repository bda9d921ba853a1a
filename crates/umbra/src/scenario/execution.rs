//! How a mission flies its plans (`[execution]`): the kind, and the disturbances of `flight`.

use super::{limits, params};
use std::fmt;

/// How a mission flies its plans (module `execution`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum ExecutionKind {
    /// Every plan is flown exactly as (13) predicts (the default).
    #[default]
    Ideal,
    /// The continuous model (1), integrated at a fine step, tracked by a controller, with
    /// wind, gusts and measurement noise (`execution::Flight`).
    Flight,
    /// External vehicles flown over MAVLink: position targets out, their state read back
    /// (the `umbra-team` crate; the library itself does no I/O and cannot build it).
    Mavlink,
}

impl ExecutionKind {
    /// Every kind, in the order they are documented.
    pub const ALL: &'static [ExecutionKind] = &[ExecutionKind::Ideal, ExecutionKind::Flight, ExecutionKind::Mavlink];

    /// Every kind's name, in the same order.
    pub const NAMES: &'static [&'static str] = &["ideal", "flight", "mavlink"];

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ExecutionKind::Ideal => "ideal",
            ExecutionKind::Flight => "flight",
            ExecutionKind::Mavlink => "mavlink",
        }
    }

    /// Whether the flown states come from continuous flight (model (1) or a real vehicle)
    /// rather than from (13): their steps are then not moves of (13), as expected.
    pub fn flies_continuously(self) -> bool {
        matches!(self, ExecutionKind::Flight | ExecutionKind::Mavlink)
    }

    /// Parses a name as written in files and on the command line.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|k| k.name() == name)
    }

    /// The valid names, comma-separated, for error messages.
    pub fn names() -> String {
        Self::ALL.iter().map(|k| k.name()).collect::<Vec<_>>().join(", ")
    }
}

impl fmt::Display for ExecutionKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Where each interval after the first is planned from (`execution.replan_from`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum ReplanFrom {
    /// From the states flown at the end of the previous interval, as the paper's loop (Fig. 4)
    /// feeds the simulator's positions back (the default).
    #[default]
    Flown,
    /// From the previous plan's end states: the reference the vehicles track is one continuous
    /// path, and with `planner.deviation_m` covering the tracking error every interval starts
    /// certified (docs/planners.md). The flown states are still what is recorded and evaluated.
    Plan,
}

impl ReplanFrom {
    /// Every choice's name, in the order they are documented.
    pub const NAMES: &'static [&'static str] = &["flown", "plan"];

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ReplanFrom::Flown => "flown",
            ReplanFrom::Plan => "plan",
        }
    }

    /// Parses a name as written in files and on the command line.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "flown" => Some(ReplanFrom::Flown),
            "plan" => Some(ReplanFrom::Plan),
            _ => None,
        }
    }
}

/// The optional `[execution]` table: how plans are flown, and the disturbances of `flight`.
/// Every key is optional; the defaults are the `DEFAULT_*` constants (no wind, no noise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExecutionParams {
    /// `kind`: `ideal` (default), `flight`, or `mavlink` (external vehicles; `fine_step_s` is
    /// then the period of position targets and state reads).
    pub kind: ExecutionKind,
    /// `fine_step_s`: the integration and control step of `flight`, and the sampling step of
    /// the between-slot check, s (default 0.05). The step used is τ/⌈τ/fine_step_s⌉, so slot
    /// instants are sample instants.
    pub fine_step_s: f64,
    /// `wind_mps`: the mean horizontal wind speed, m/s (default 0).
    pub wind_mps: f64,
    /// `wind_dir_deg`: the direction the mean wind blows *towards*, in degrees anticlockwise
    /// from the x-axis, like headings (default 0: towards +x).
    pub wind_dir_deg: f64,
    /// `gust_mps`: the standard deviation of each horizontal gust component (first-order
    /// Gauss–Markov), m/s (default 0: no gusts).
    pub gust_mps: f64,
    /// `gust_tau_s`: the correlation time of the gusts, s (default 5).
    pub gust_tau_s: f64,
    /// `noise_m`: the standard deviation of the controller's position measurement noise per
    /// axis, m (default 0).
    pub noise_m: f64,
    /// `replan_from`: where intervals after the first are planned from (default `flown`).
    pub replan_from: ReplanFrom,
}

impl ExecutionParams {
    /// Default of `fine_step_s` ([`params::FINE_STEP_S`]).
    pub const DEFAULT_FINE_STEP_S: f64 = params::FINE_STEP_S.default_real();
    /// Default of `gust_tau_s` ([`params::GUST_TAU_S`]).
    pub const DEFAULT_GUST_TAU_S: f64 = params::GUST_TAU_S.default_real();

    /// The fine samples per slot of τ seconds: ⌈τ/fine_step_s⌉ (at least 1).
    pub fn samples_per_slot(&self, slot_s: f64) -> usize {
        let n = (slot_s / self.fine_step_s * (1.0 - 1e-12)).ceil();
        if n.is_finite() && n >= 1.0 { n.min(limits::MAX_TRACK_SAMPLES as f64) as usize } else { 1 }
    }

    /// The mean wind as a vector [east, north] = [x, y], m/s.
    pub fn wind_vector_mps(&self) -> [f64; 2] {
        let (s, c) = self.wind_dir_deg.to_radians().sin_cos();
        [self.wind_mps * c, self.wind_mps * s]
    }
}

impl Default for ExecutionParams {
    fn default() -> Self {
        Self {
            kind: ExecutionKind::Ideal,
            fine_step_s: Self::DEFAULT_FINE_STEP_S,
            wind_mps: params::WIND_MPS.default_real(),
            wind_dir_deg: params::WIND_DIR_DEG.default_real(),
            gust_mps: params::GUST_MPS.default_real(),
            gust_tau_s: Self::DEFAULT_GUST_TAU_S,
            noise_m: params::NOISE_M.default_real(),
            replan_from: ReplanFrom::default(),
        }
    }
}
