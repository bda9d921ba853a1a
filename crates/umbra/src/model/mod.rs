//! The paper's model (Section III and (9)–(13)): dynamics, channel, disguise, constraints; and
//! what Umbra adds to it: moving nodes and obstacles ([`track`], [`obstacle`]) and outage under
//! Rician fading ([`outage`]); the loiter circle that certifies a plan ([`loiter`]); and the
//! local frame on the Earth ([`geodetic`]).
//!
//! Everything here is a pure function of positions and parameters; planners and the
//! evaluator share it, so a metric can never mean one thing in a planner and another
//! in a report.

pub mod area;
pub mod channel;
pub mod constraints;
pub mod disguise;
pub mod dynamics;
pub mod fingerprint;
pub mod geodetic;
pub mod loiter;
pub mod obstacle;
pub mod outage;
pub mod rician;
pub mod routes;
pub mod track;
pub mod world;

/// A position in metres, `[x, y, z]`, in the scenario's local frame (z up).
pub type Point = [f64; 3];

/// Squared Euclidean distance.
#[inline]
pub fn distance_sq(a: &Point, b: &Point) -> f64 {
    let dx = a[0] - b[0];
    let dy = a[1] - b[1];
    let dz = a[2] - b[2];
    dx * dx + dy * dy + dz * dz
}

/// Euclidean distance (2): d_ij = ‖p_i − q_j‖, and δ_ih = ‖p_i − p_h‖ of (5).
#[inline]
pub fn distance(a: &Point, b: &Point) -> f64 {
    distance_sq(a, b).sqrt()
}

use channel::LinkBudget;
use dynamics::Kinematics;

/// A scenario's numbers in the form hot loops want: per-UAV increments, the link budget,
/// node points. Built once per run with `Model::new(&scenario)` (defined beside
/// `Scenario`, which depends on this module, never the reverse).
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// Per UAV: V_i·τ, W_i·τ, U_i·τ and the band.
    pub kinematics: Vec<Kinematics>,
    /// P·G0·Ω/σ0² and a, for (3).
    pub budget: LinkBudget,
    /// q_j.
    pub nodes: Vec<Point>,
    /// η of (7) and (9).
    pub eta: f64,
    /// d_safe of (11), m.
    pub d_safe_m: f64,
    /// D_i of (12), m.
    pub mean_distance_min_m: Vec<f64>,
    /// L.
    pub slots: usize,
    /// τ, s.
    pub slot_s: f64,
    /// ρ: how far a flown position may be from its planned one, m (0 for the evaluator). A
    /// planner that plans against it takes each UAV's SNR at d + ρ and its distances for (12)
    /// at d − ρ (see `plan::candidates`); it raises d_safe by 2ρ itself.
    pub deviation_m: f64,
    /// The deviation a terminal certificate covers, m: how far the next interval's flown
    /// positions may be from the certified circles. 2ρ when each interval is planned from the
    /// flown state (it starts within ρ of the planned end, then flies within ρ of its plan); ρ
    /// when it is planned from the plan's end (`execution.replan_from = "plan"`); 0 for the
    /// evaluator.
    pub cert_deviation_m: f64,
    /// Obstacles and node tracks (shared, read-only).
    pub world: std::sync::Arc<world::World>,
    /// The nodes over the interval being planned ([`Model::set_interval`]); empty for stationary
    /// nodes and for the evaluator, which reads [`Model::world`] at every instant.
    pub interval_nodes: world::IntervalNodes,
    /// Candidates check every segment against the obstacles (`rrt`, `complete`); the others
    /// leave it to the evaluator (`rrt-paper` removes samples and vertices inside them itself).
    pub check_obstacles: bool,
    /// The outage criterion a planner plans for (`rrt`); `None`: the mean criterion (10).
    pub outage: Option<outage::OutageLimit>,
    /// How far planners that check obstacles keep from them beyond ρ, m (`[planner] margin_m`;
    /// 0 for the evaluator).
    pub obstacle_margin_m: f64,
    /// The end of the mission, K·L·τ, s: a terminal certificate keeps moving obstacles clear up
    /// to it ([`Model::cert_obstacle_window_s`]).
    pub mission_end_s: f64,
    /// H: the most intervals after the one being planned over which a terminal certificate holds
    /// moving nodes (`[planner] certify_intervals`).
    pub cert_intervals: usize,
    /// The horizon h ∈ 1..=H that [`Model::cert_nodes`] gives windows for.
    pub cert_horizon: usize,
    /// The fingerprint of the scenario the model was built from ([`fingerprint`]): what planners
    /// and plan builders compare with a problem's before using the model on it.
    pub fingerprint: fingerprint::Fingerprint,
    /// SNR that UAVs outside this model add at its nodes in the worst case ([`Background`]);
    /// `None` for a whole team.
    pub background: Option<std::sync::Arc<Background>>,
}

/// What UAVs left out of a model (a part of the team planned on its own) add to the SNR at the
/// model's nodes in the worst case over every way they may fly: a lower bound of their sum of
/// (3), which planners add to the model's own UAVs' terms wherever they check (10).
#[derive(Clone, Debug, PartialEq)]
pub struct Background {
    /// Per node j: the lower bound at every slot of the interval and on every point of the
    /// terminal circles (linear).
    pub snr: Vec<f64>,
    /// Per UAV of the model: the estimate of (9)'s terms at the nodes left out of the model,
    /// which planners add to their objective; `None` where none is wanted.
    pub far: Vec<Option<disguise::FarField>>,
}

impl Model {
    /// The background's SNR at node j (0 for a whole team).
    #[inline]
    pub fn background_snr(&self, j: usize) -> f64 {
        self.background.as_ref().map_or(0.0, |b| b.snr[j])
    }

    /// The estimate of UAV i's (9) terms at the nodes left out of the model, if any.
    #[inline]
    pub fn far_field(&self, i: usize) -> Option<&disguise::FarField> {
        self.background.as_ref().and_then(|b| b.far.get(i)).and_then(Option::as_ref)
    }
}

impl Model {
    /// N.
    pub fn uav_count(&self) -> usize {
        self.kinematics.len()
    }

    /// The node positions at slot l (0..=L) of the interval being planned.
    #[inline]
    pub fn nodes_at(&self, l: usize) -> &[Point] {
        let m = self.nodes.len();
        if self.interval_nodes.nodes.is_empty() { &self.nodes } else { &self.interval_nodes.nodes[l * m..(l + 1) * m] }
    }

    /// The polyline node j follows over the next [`Model::cert_horizon`] intervals (a single point
    /// when stationary): what a terminal certificate must hold against.
    #[inline]
    pub fn cert_nodes(&self, j: usize) -> &[Point] {
        match self.interval_nodes.windows.get(self.cert_horizon.max(1) - 1).and_then(|w| w.get(j)) {
            Some(w) => w,
            None => std::slice::from_ref(&self.nodes[j]),
        }
    }

    /// The times over which a terminal certificate keeps every obstacle clear: from the end of the
    /// interval being planned to the end of the mission (at least one interval), s. A UAV may
    /// loiter its circle for as long as the mission lasts, so a moving obstacle must not meet the
    /// circle at any time of it; stationary obstacles do not depend on time.
    #[inline]
    pub fn cert_obstacle_window_s(&self) -> (f64, f64) {
        let t0 = self.slot_time_s(self.slots);
        (t0, self.mission_end_s.max(self.slot_time_s(2 * self.slots)))
    }

    /// The time of slot l (0..=L) of the interval being planned, s.
    #[inline]
    pub fn slot_time_s(&self, l: usize) -> f64 {
        self.interval_nodes.start_s + l as f64 * self.slot_s
    }

    /// Makes this model plan the interval whose first slot is mission step `first_step`: the
    /// node positions over it (known or predicted) and the clock of moving obstacles.
    pub fn set_interval(&mut self, first_step: usize) {
        let start_s = first_step.saturating_sub(1) as f64 * self.slot_s;
        self.interval_nodes =
            self.world.interval_nodes(&self.nodes, start_s, self.slots, self.slot_s, self.cert_intervals);
        self.interval_nodes.first_step = first_step;
    }

    /// Whether planning the interval of `first_step` needs [`Model::set_interval`] first: something
    /// moves, and the interval nodes are another interval's.
    pub fn needs_interval(&self, first_step: usize) -> bool {
        self.world.moves() && self.interval_nodes.first_step != first_step
    }

    /// This model set to the interval of `first_step`, borrowed when nothing needs to change.
    pub fn at_interval(&self, first_step: usize) -> std::borrow::Cow<'_, Model> {
        if self.needs_interval(first_step) {
            let mut m = self.clone();
            m.set_interval(first_step);
            std::borrow::Cow::Owned(m)
        } else {
            std::borrow::Cow::Borrowed(self)
        }
    }

    /// Whether a straight segment of (13) in slot l (1..=L) of the interval being planned, from
    /// `a` to `b`, keeps `margin_m` plus [`Model::obstacle_margin_m`] from every obstacle; always
    /// true when the model does not check obstacles.
    #[inline]
    pub fn slot_clear(&self, l: usize, a: &Point, b: &Point, margin_m: f64) -> bool {
        !self.check_obstacles
            || !self.world.has_obstacles()
            || self.world.segment_clear(
                a,
                b,
                self.slot_time_s(l - 1),
                self.slot_time_s(l),
                margin_m + self.obstacle_margin_m,
            )
    }
}
