//! Fig. 3 of the paper: the disguise metric (7) of three movement patterns.
//!
//! One UAV, one node at the origin, η = 1 (as in Fig. 3), sampled every τ seconds. The paper
//! gives no geometry; Umbra uses the paper's Case 1 UAV (V = 30 m/s, U = 1 rad/s) at 400 m:
//!
//! - **straight line**: level flight along +x at a horizontal offset of 300 m, from
//!   x = −V·T/2 to +V·T/2, so it passes the node half-way;
//! - **orbit**: a level circle of radius 300 m centred above the node, at speed V;
//! - **random**: the flight model (13) at constant altitude, each slot turning by −U·τ, 0 or
//!   +U·τ with equal probability (the paper: "the UAV randomly selects a turning direction"),
//!   starting at (0, −300, 400) heading along +x.
//!
//! The figure reported is the mean over slots of g(l) = (η·|Δα| + |Δd|)/τ.

use crate::model::disguise::{bearing, rate};
use crate::model::dynamics::{Choice, Control, Kinematics, UavState};
use crate::rng::UmbraRng;
use crate::scenario::Airspace;
use rand::RngExt;

/// A movement pattern of Fig. 3a.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pattern {
    /// Level straight line passing the node.
    Straight,
    /// Level circle centred above the node.
    Orbit,
    /// Random turns each slot.
    Random,
}

impl Pattern {
    /// The three patterns in the paper's order.
    pub const ALL: [Pattern; 3] = [Pattern::Straight, Pattern::Orbit, Pattern::Random];

    /// Name as in the paper.
    pub fn name(self) -> &'static str {
        match self {
            Pattern::Straight => "straight line",
            Pattern::Orbit => "orbit",
            Pattern::Random => "random",
        }
    }
}

/// The geometry of the experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Turn rate of the random pattern, rad/s.
    pub turn_rate_rps: f64,
    /// Altitude, m.
    pub altitude_m: f64,
    /// Horizontal offset of the straight line and radius of the orbit, m.
    pub offset_m: f64,
    /// τ, s.
    pub slot_s: f64,
    /// Number of slots.
    pub slots: usize,
    /// η of (7). Fig. 3 uses 1.
    pub eta: f64,
}

impl Default for Geometry {
    fn default() -> Self {
        Self {
            speed_mps: 30.0,
            turn_rate_rps: 1.0,
            altitude_m: 400.0,
            offset_m: 300.0,
            slot_s: 1.0,
            slots: 150,
            eta: 1.0,
        }
    }
}

/// The positions of a pattern at slots 0..=slots.
pub fn positions(pattern: Pattern, g: &Geometry, rng: &mut UmbraRng) -> Vec<[f64; 3]> {
    let n = g.slots;
    let t = |l: usize| l as f64 * g.slot_s;
    match pattern {
        Pattern::Straight => {
            let x0 = -0.5 * g.speed_mps * t(n);
            (0..=n).map(|l| [x0 + g.speed_mps * t(l), -g.offset_m, g.altitude_m]).collect()
        }
        Pattern::Orbit => {
            let w = g.speed_mps / g.offset_m;
            (0..=n)
                .map(|l| {
                    let a = -std::f64::consts::FRAC_PI_2 + w * t(l);
                    [g.offset_m * a.cos(), g.offset_m * a.sin(), g.altitude_m]
                })
                .collect()
        }
        Pattern::Random => {
            let kin = Kinematics {
                step_m: g.speed_mps * g.slot_s,
                climb_m: 0.0,
                turn_rad: g.turn_rate_rps * g.slot_s,
                airspace: Airspace { z_min_m: g.altitude_m, z_max_m: g.altitude_m },
            };
            let mut s = UavState { position_m: [0.0, -g.offset_m, g.altitude_m], heading_rad: 0.0 };
            let mut out = vec![s.position_m];
            for _ in 0..n {
                let turn = Choice::ALL[rng.random_range(0..3)];
                s = kin.step(&s, Control { turn, climb: Choice::Zero }).unwrap_or(s);
                out.push(s.position_m);
            }
            out
        }
    }
}

/// The mean over slots of (7) for a pattern, with the node at the origin.
pub fn mean_disguise(pattern: Pattern, g: &Geometry, rng: &mut UmbraRng) -> f64 {
    let p = positions(pattern, g, rng);
    let q = [0.0; 3];
    let total: f64 = p.windows(2).map(|w| rate(g.eta, bearing(&w[0], &q), bearing(&w[1], &q), g.slot_s)).sum();
    total / g.slots as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn orbit_keeps_distance_and_straight_line_is_symmetric() {
        let g = Geometry::default();
        let mut rng = UmbraRng::seed_from_u64(0);
        let orbit = positions(Pattern::Orbit, &g, &mut rng);
        let d0 = (300.0f64 * 300.0 + 400.0 * 400.0).sqrt();
        for p in &orbit {
            assert!((crate::model::distance(p, &[0.0; 3]) - d0).abs() < 1e-9);
        }
        // On the orbit |Δd| = 0, so (7) is the angular term alone; its mean is positive.
        assert!(mean_disguise(Pattern::Orbit, &g, &mut rng) > 0.0);
        let line = positions(Pattern::Straight, &g, &mut rng);
        assert_eq!(line.len(), 151);
        assert!((line[0][0] + line[150][0]).abs() < 1e-9);
        // The straight line's |ḋ| is below V, and its angle changes by at most π in total.
        let m = mean_disguise(Pattern::Straight, &g, &mut rng);
        assert!(m > 0.0 && m < 30.0 + std::f64::consts::PI / 150.0);
    }
}
