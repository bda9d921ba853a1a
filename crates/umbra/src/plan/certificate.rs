//! The certified loiter terminal set, shared by `rrt` and `complete-certified`.
//!
//! An interval's end states are certified when every UAV can loiter on a circle
//! ([`Loiter`], either turn direction) such that, in the worst case over every point of every
//! circle, for the next interval:
//!
//! - (10): Σ_i SNR at each UAV's farthest circle point from node j (plus a deviation ρ)
//!   reaches the largest threshold still to come, with a slack of [`CERT_SLACK`] dB
//!   ([`circles_hear`]); under the outage criterion, (O8) on the same terms;
//! - (12): each circle's closest approach to every node, less ρ, is at least D_i
//!   ([`keeps_mean_distance`]), and the band its chords sweep keeps clear of every obstacle
//!   (O3);
//! - (11): any two circles' closest approach exceeds d_safe by 2·deviation and by both
//!   sagittas, the depth the chords flown between slots come inside their circles
//!   ([`circles_apart`]).
//!
//! Loitering keeps the same circles, so the all-loiter plan of the next interval meets
//! (10)–(12) and ends certified again: once one interval ends certified, every later one can.
//!
//! What moves makes the certificate hold for a while, not for ever ([`certification`]):
//! moving obstacles are kept clear up to the end of the mission; moving nodes are held over
//! the next h ≤ H intervals ([`Model::cert_horizon`], `[planner] certify_intervals`), after
//! which the loiter may no longer hear them.

use super::Certification;
use crate::model::Model;
use crate::model::channel::linear_to_db;
use crate::model::dynamics::{Choice, UavState};
use crate::model::loiter::Loiter;

/// Slack on certificate margins (dB and m), far above rounding in repeated steps of (13).
pub const CERT_SLACK: f64 = 1e-6;

/// One UAV's terminal circle and its certificate terms.
#[derive(Clone, Debug)]
pub struct Circle {
    /// The circle, or `None` when U_i·τ is a whole number of turns.
    pub loiter: Option<Loiter>,
    /// Worst-case SNR of the circle at each node (linear), at the farthest point plus ρ; 0
    /// without a circle. Chords lie inside the circle, so they are covered too.
    pub snr: Vec<f64>,
    /// The circle keeps (12) at every point (min distance − ρ ≥ D_i for every node) and its
    /// chords keep clear of every obstacle over the next interval (O3).
    pub distance_ok: bool,
    /// How far the circle's chords (flown between slots) come inside it, m.
    pub sagitta_m: f64,
}

/// Whether `l` keeps (12) for UAV `i` at every point, against each node's positions over the
/// next interval, with a deviation of `rho`.
pub fn keeps_mean_distance(m: &Model, i: usize, l: &Loiter, rho: f64) -> bool {
    (0..m.nodes.len()).all(|j| l.min_distance_to(m.cert_nodes(j)) - rho >= m.mean_distance_min_m[i] + CERT_SLACK)
}

/// The circle UAV `i` loiters from `end` turning by `turn`, with its certificate terms for a
/// deviation of `rho` (m).
pub fn circle(m: &Model, i: usize, end: &UavState, turn: Choice, rho: f64) -> Circle {
    let loiter = Loiter::from_state(&m.kinematics[i], end, turn);
    // Against each node's positions over the certificate's horizon (its one position when
    // stationary), and clear of every obstacle to the end of the mission.
    let window = m.cert_obstacle_window_s();
    match &loiter {
        Some(l) => {
            let sagitta_m = l.sagitta_m(&m.kinematics[i]);
            Circle {
                loiter,
                snr: (0..m.nodes.len())
                    .map(|j| m.budget.snr_at_sq((l.max_distance_to(m.cert_nodes(j)) + rho).powi(2)))
                    .collect(),
                distance_ok: keeps_mean_distance(m, i, l, rho)
                    && l.clear_of(&m.world, sagitta_m, window.0, window.1, rho + m.obstacle_margin_m),
                sagitta_m,
            }
        }
        None => Circle { loiter, snr: vec![0.0; m.nodes.len()], distance_ok: false, sagitta_m: 0.0 },
    }
}

/// (11) between two circles at every instant: their closest approach exceeds d_safe by twice
/// the deviation the certificate covers ([`Model::cert_deviation_m`]) and by both sagittas.
/// `m.d_safe_m` already holds the 2ρ by which a planner keeps paths apart, so the circles keep
/// 2·(cert deviation − ρ) more.
pub fn circles_apart(m: &Model, a: &Loiter, sagitta_a: f64, b: &Loiter, sagitta_b: f64) -> bool {
    let extra = 2.0 * (m.cert_deviation_m - m.deviation_m);
    a.min_separation_m(b) >= m.d_safe_m + extra + sagitta_a + sagitta_b + CERT_SLACK
}

/// (10) on every circle point of node j, summed over the team: `terms` are each UAV's
/// worst-case SNR at node j, in team order; under the outage criterion (O8) too.
pub fn node_hears(m: &Model, cert_db: f64, terms: &[f64]) -> bool {
    let f: f64 = terms.iter().sum();
    linear_to_db(f) - cert_db >= CERT_SLACK // (10) on every circle point
        && m.outage.is_none_or(|o| o.meets(terms, cert_db + CERT_SLACK)) // (O8) on every circle point
}

/// [`node_hears`] for every node, with `circles` the team's circles in team order.
pub fn circles_hear(m: &Model, cert_db: f64, circles: &[&Circle]) -> bool {
    (0..m.nodes.len()).all(|j| {
        let terms: Vec<f64> = circles.iter().map(|c| c.snr[j]).collect();
        node_hears(m, cert_db, &terms)
    })
}

/// Whether the team's end states `ends`, loitering the turns `turns`, are certified at the
/// threshold `cert_db` with a deviation of `rho`: every circle exists and keeps (12) and its
/// clearance, every pair keeps (11), and the team meets (10) on every circle point.
pub fn certified(m: &Model, ends: &[UavState], turns: &[Choice], cert_db: f64, rho: f64) -> bool {
    if ends.len() != turns.len() || ends.len() != m.uav_count() {
        return false;
    }
    let circles: Vec<Circle> = ends.iter().zip(turns).enumerate().map(|(i, (e, &t))| circle(m, i, e, t, rho)).collect();
    let apart = |i: usize, h: usize| match (&circles[i].loiter, &circles[h].loiter) {
        (Some(a), Some(b)) => circles_apart(m, a, circles[i].sagitta_m, b, circles[h].sagitta_m),
        _ => false,
    };
    circles.iter().all(|c| c.loiter.is_some() && c.distance_ok)
        && (0..circles.len()).all(|i| (0..i).all(|h| apart(i, h)))
        && circles_hear(m, cert_db, &circles.iter().collect::<Vec<_>>())
}

/// Turn assignment `mask` of `n` UAVs: UAV i turns Plus when bit n − 1 − i is set, so that
/// counting up the masks changes UAV 1's turn the slowest, Minus before Plus.
pub fn turn_assignment(n: usize, mask: u32) -> Vec<Choice> {
    (0..n).map(|i| if mask >> (n - 1 - i) & 1 == 0 { Choice::Minus } else { Choice::Plus }).collect()
}

/// Some turns (one per UAV) that certify `ends`, trying `first` and then every combination
/// in order (Minus before Plus, UAV 1 slowest); `None` if none does. At most 2^N tries.
pub fn certifying_turns(
    m: &Model,
    ends: &[UavState],
    first: Option<&[Choice]>,
    cert_db: f64,
    rho: f64,
) -> Option<Vec<Choice>> {
    if let Some(t) = first
        && certified(m, ends, t, cert_db, rho)
    {
        return Some(t.to_vec());
    }
    let n = ends.len();
    if n >= 20 {
        return None; // too many to try; the caller's own turns were not certified
    }
    (0..1u32 << n).find_map(|mask| {
        let turns: Vec<Choice> = turn_assignment(n, mask);
        certified(m, ends, &turns, cert_db, rho).then_some(turns)
    })
}

/// What a plan whose end states pass this certificate (at the model's current horizon) proves:
/// loitering keeps (10)–(12) for ever when nothing moves; up to the end of the mission with
/// moving obstacles; up to h intervals after this one with moving nodes.
pub fn certification(m: &Model) -> Certification {
    let w = &m.world;
    let step = |t_s: f64| (t_s / m.slot_s).round() as usize;
    let nodes = w.has_moving_nodes().then(|| step(m.slot_time_s(m.slots * (1 + m.cert_horizon.max(1)))));
    let obstacles = w.obstacles.iter().any(|o| o.is_moving()).then(|| step(m.cert_obstacle_window_s().1));
    let until_step = match (nodes, obstacles) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
    Certification::Loiter { until_step }
}
