//! Local improvement of the chosen combination (`planner.polish`).
//!
//! The combination search picks the best combination among the trees' candidates; the best
//! path near a candidate is often better still. A pass tries, for each UAV in team order and
//! each slot in order, every other control of (13) at that slot (the rest of the sequence
//! kept, so the path from that slot on turns with it), and keeps the first change that raises
//! the UAV's (9) term while the whole combination still meets every check the search applies
//! ((10)–(12) at every instant, obstacles, the outage criterion, and, for a certified plan,
//! the terminal certificate). Passes repeat until one improves nothing or `polish` passes are
//! done. Every accepted change passes the search's exact checks, so the plan keeps its
//! status and the induction of certified plans; and nothing is random, so the result does
//! not depend on the thread count.

use super::search::{combination_ok, pair_ok};
use super::{Cand, Rrt};
use crate::model::Point;
use crate::model::channel::db_to_linear;
use crate::model::dynamics::{Choice, Control, UavState};
use crate::model::disguise::{FAST_ANGLE_MAX_ERROR, fast_angle, slot_change};
use crate::model::distance;
use crate::plan::candidates::{Candidate, objective_of};

/// A change must raise (9) by this much (relative) to count: far above rounding.
const MIN_GAIN: f64 = 1e-9;

impl Rrt {
    /// Improves `picks` (a feasible combination, certified when `certify`) by up to `passes`
    /// passes of single-control changes.
    pub(super) fn polish(
        &self,
        picks: &mut [Cand],
        starts: &[UavState],
        thresholds: &[f64],
        cert_db: f64,
        certify: bool,
        passes: u32,
    ) {
        let m = &self.model;
        let (n, nodes) = (picks.len(), m.nodes.len());
        let slack = 1.0 - 1e-9;
        let plan_min: Vec<f64> =
            thresholds.iter().flat_map(|c| std::iter::repeat_n(db_to_linear(*c) * slack, nodes)).collect();
        let cert_min = db_to_linear(cert_db) * slack;
        let d_min_of = |i: usize| m.mean_distance_min_m[i];
        for _ in 0..passes {
            let mut improved = false;
            for i in 0..n {
                // The other UAVs' SNR sums: the new path must make up the rest of (10).
                let others = |f: fn(&Cand) -> &[f64], len: usize| -> Vec<f64> {
                    let mut sum = vec![0.0; len];
                    for c in picks.iter().enumerate().filter(|(h, _)| *h != i).map(|(_, c)| c) {
                        sum.iter_mut().zip(f(c)).for_each(|(s, x)| *s += x);
                    }
                    sum
                };
                let others_snr = others(|c| &c.path.snr_low, plan_min.len());
                let others_cert = others(|c| &c.cert_snr, nodes);
                let kin = &m.kinematics[i];
                let start = &starts[i];
                let slots = picks[i].path.controls.len();
                let mut terms = Terms::of(m, start, &picks[i].path.states);
                for l in 0..slots {
                    for control in Control::ALL {
                        if control == picks[i].path.controls[l] {
                            continue;
                        }
                        // (13) from slot l on; a step out of the altitude band ends the try.
                        let from = if l == 0 { *start } else { picks[i].path.states[l - 1] };
                        let mut tail = Vec::with_capacity(slots - l);
                        let mut s = from;
                        for c in std::iter::once(&control).chain(&picks[i].path.controls[l + 1..]) {
                            match kin.step(&s, *c) {
                                Some(next) => s = next,
                                None => break,
                            }
                            tail.push(s);
                        }
                        if tail.len() < slots - l {
                            continue;
                        }
                        // (9) and (12) from the prefix sums: only the changed slots cost anything.
                        let (estimate, margin_m) = terms.with_tail(m, l, &tail, d_min_of(i));
                        let current = picks[i].path.objective;
                        let gain = MIN_GAIN * current.abs().max(1.0);
                        // The estimate's angles are fast_angle's: each |Δα| within 2ε.
                        let tolerance = 2.0 * FAST_ANGLE_MAX_ERROR * m.eta * (slots * nodes) as f64 / d_min_of(i);
                        if estimate + tolerance <= current + gain || margin_m < -1e-9 {
                            continue;
                        }
                        let mut controls = picks[i].path.controls.clone();
                        controls[l] = control;
                        let states: Vec<UavState> = picks[i].path.states[..l].iter().copied().chain(tail).collect();
                        let points: Vec<Point> =
                            std::iter::once(start.position_m).chain(states.iter().map(|s| s.position_m)).collect();
                        let objective = objective_of(m, i, &points); // (9)
                        if objective <= current + gain {
                            continue;
                        }
                        let path = Candidate::with_objective(m, i, start, states, controls, objective);
                        if path.mean_distance_margin_m < 0.0 // (12)
                            || !path.obstacle_clear
                            || path.snr_low.iter().zip(&others_snr).zip(&plan_min).any(|((s, o), min)| s + o < *min)
                        {
                            continue;
                        }
                        let keep = picks[i].loiter.map_or(Choice::Minus, |l| l.turn);
                        let other = if keep == Choice::Minus { Choice::Plus } else { Choice::Minus };
                        for turn in [keep, other] {
                            let cand = self.cand(i, start, path.clone(), turn);
                            if certify
                                && !(cand.loiter.is_some()
                                    && cand.cert_distance_ok
                                    && cand.cert_snr.iter().zip(&others_cert).all(|(s, o)| s + o >= cert_min))
                            {
                                continue;
                            }
                            if !(0..n).filter(|h| *h != i).all(|h| pair_ok(m, &cand, &picks[h], certify)) {
                                continue;
                            }
                            let trial: Vec<&Cand> =
                                (0..n).map(|h| if h == i { &cand } else { &picks[h] }).collect();
                            if combination_ok(m, &trial, thresholds, cert_db, certify) {
                                picks[i] = cand;
                                terms = Terms::of(m, start, &picks[i].path.states);
                                improved = true;
                                break;
                            }
                        }
                    }
                }
            }
            if !improved {
                break;
            }
        }
    }
}

/// One path's bearings to every node at every point (angles by [`fast_angle`]), with prefix
/// sums of its (9) changes and of its distances, so that a path that differs from slot l on is
/// screened from slot l on.
struct Terms {
    /// (α, d) at point k (the start is point 0) and node j, index k·M + j.
    bearings: Vec<(f64, f64)>,
    /// Σ over points 1..=k and nodes of η|Δα| + |Δd|, before the 1/D_i weight of (9).
    changes: Vec<f64>,
    /// Σ over points 1..=k of d_kj, index k·M + j.
    distances: Vec<f64>,
    rho: f64,
}

impl Terms {
    fn of(m: &crate::model::Model, start: &UavState, states: &[UavState]) -> Self {
        let nodes = m.nodes.len();
        let mut t = Self {
            bearings: Vec::with_capacity((states.len() + 1) * nodes),
            changes: vec![0.0; states.len() + 1],
            distances: vec![0.0; (states.len() + 1) * nodes],
            rho: m.deviation_m,
        };
        t.bearings.extend(m.nodes_at(0).iter().map(|q| quick_bearing(&start.position_m, q)));
        for (k, s) in states.iter().enumerate().map(|(k, s)| (k + 1, s)) {
            let mut change = t.changes[k - 1];
            for (j, q) in m.nodes_at(k).iter().enumerate() {
                let b = quick_bearing(&s.position_m, q);
                change += slot_change(m.eta, t.bearings[(k - 1) * nodes + j], b);
                t.distances[k * nodes + j] = t.distances[(k - 1) * nodes + j] + b.1;
                t.bearings.push(b);
            }
            t.changes[k] = change;
        }
        t
    }

    /// The (9) term (within the tolerance of [`fast_angle`]) and the (12) margin of the path
    /// that keeps points 0..=l and then flies `tail` (points l + 1 onwards).
    fn with_tail(&self, m: &crate::model::Model, l: usize, tail: &[UavState], d_min: f64) -> (f64, f64) {
        let nodes = m.nodes.len();
        let mut change = self.changes[l];
        let mut prev: Vec<(f64, f64)> = self.bearings[l * nodes..(l + 1) * nodes].to_vec();
        let mut dist: Vec<f64> = self.distances[l * nodes..(l + 1) * nodes].to_vec();
        for (k, s) in tail.iter().enumerate().map(|(k, s)| (l + 1 + k, s)) {
            for (j, q) in m.nodes_at(k).iter().enumerate() {
                let b = quick_bearing(&s.position_m, q);
                change += slot_change(m.eta, prev[j], b);
                dist[j] += b.1;
                prev[j] = b;
            }
        }
        let slots = (l + tail.len()) as f64;
        let margin = dist.iter().map(|d| d / slots - self.rho - d_min).fold(f64::INFINITY, f64::min); // (12)
        (change / d_min, margin) // (9)
    }
}

/// (α, d) with α by [`fast_angle`].
#[inline]
fn quick_bearing(p: &Point, q: &Point) -> (f64, f64) {
    (fast_angle(p, q), distance(p, q))
}
