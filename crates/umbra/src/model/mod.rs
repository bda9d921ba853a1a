//! The paper's model (Section III and (9)–(13)): dynamics, channel, disguise, constraints.
//!
//! Everything here is a pure function of positions and parameters; planners and the
//! evaluator share it, so a metric can never mean one thing in a planner and another
//! in a report.

pub mod channel;
pub mod constraints;
pub mod disguise;
pub mod dynamics;
pub mod rician;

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
/// [`crate::Scenario`], which depends on this module, never the reverse).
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
    /// at d − ρ (see [`crate::plan::candidates`]); it raises d_safe by 2ρ itself.
    pub deviation_m: f64,
}

impl Model {
    /// N.
    pub fn uav_count(&self) -> usize {
        self.kinematics.len()
    }
}
