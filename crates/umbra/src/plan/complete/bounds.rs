//! Upper bounds on the (9) a UAV can still add, and the one-step bounds they are built
//! from. The derivation is in `docs/complete.md`.

use super::search::{ControlSearch, Scratch};
use crate::model::dynamics::{Choice, Kinematics, UavState};
use crate::model::{Point, distance_sq};
use std::f64::consts::PI;

/// Relative inflation of every bound, far above the rounding of the sums it covers.
pub(super) const BOUND_SLACK: f64 = 1e-9;

/// How far a bound built from the per-UAV relaxations (`relaxation.rs`) may exceed a plan's
/// `value` of (9) for the plan to count as optimal: those bounds' own inflation by
/// [`BOUND_SLACK`] (four times over, relative) and the rounding of summing `terms` of them,
/// not a gain any plan could have.
pub(super) fn relaxed_tie(value: f64, terms: usize) -> f64 {
    4.0 * BOUND_SLACK * value.abs() + terms as f64 * 2e-12
}

/// Per-UAV constants of the bounds.
#[derive(Clone, Copy, Debug)]
pub(super) struct UavConst {
    pub(super) kin: Kinematics,
    /// V·τ.
    pub(super) v: f64,
    /// W·τ if the band admits a climb at all, else 0.
    pub(super) w: f64,
    /// Longest step, √((Vτ)² + (Wτ)²).
    pub(super) s: f64,
    /// 1/D_i of (9).
    pub(super) inv_d: f64,
    /// D_i of (12).
    pub(super) d_min: f64,
    /// cos and sin of U·τ, to rotate headings without trigonometry.
    pub(super) turn_cos: f64,
    pub(super) turn_sin: f64,
}

impl ControlSearch<'_> {
    /// An upper bound on the (9) that UAV k can still add from state `st` (with (α, d) to
    /// each node `bear` and distance sums `dsum` after `done` slots), or `None` when no continuation
    /// can meet (12) — or, for a lone UAV, (10) in the next slot.
    pub(super) fn bound_uav(
        &self,
        k: usize,
        st: &UavState,
        bear: &[(f64, f64)],
        dsum: &[f64],
        done: usize,
        sc: &mut Scratch,
    ) -> Option<f64> {
        let left = self.slots - done;
        if left == 0 {
            return Some(0.0);
        }
        let u = self.uav[k];
        let eta = self.m.eta;
        let mm = self.m.nodes.len();
        let len = self.slots as f64;
        let alone = self.team.len() == 1 && self.rules.eavesdropping;
        let mean = self.rules.mean_distance;

        // The next move: its heading is fixed and only the climb is free, so its gain is
        // bounded climb by climb, with |Δα| ≤ tan|Δα| in place of two arctangents.
        let mut g1 = f64::NEG_INFINITY;
        sc.e1.iter_mut().for_each(|e| *e = f64::NEG_INFINITY);
        let level = u.kin.advance(st, st.position_m[2]);
        for w in Choice::ALL {
            let Some(z) = u.kin.climb_to(st.position_m[2], w) else { continue };
            let p = [level[0], level[1], z];
            let mut ok = true;
            let mut g = 0.0;
            for (j, q) in self.m.nodes.iter().enumerate() {
                let d2 = distance_sq(&p, q);
                let d = d2.sqrt(); // as `distance` computes it
                if alone && self.m.budget.snr_at_sq(d2) < self.thr_lin_low[done * mm + j] {
                    ok = false; // (10), lone UAV: surely broken
                    break;
                }
                if left == 1 && mean && (dsum[j] + d) / len - u.d_min < 0.0 {
                    ok = false; // (12) at the last slot
                    break;
                }
                g += eta * angle_step(&st.position_m, &p, q) + (d - bear[j].1).abs();
                if let Some(w) = self.prices.get(done * mm + j).filter(|w| **w != 0.0) {
                    g += w * self.m.budget.snr_at_sq(d2) * u.d_min; // priced (3), in units of (9)·D_i
                }
                sc.d[j] = d;
            }
            if ok {
                g1 = g1.max(g);
                for j in 0..mm {
                    sc.e1[j] = sc.e1[j].max(sc.d[j]);
                }
            }
        }
        if g1 == f64::NEG_INFINITY {
            return None;
        }
        let mut total = g1;
        if left > 1 {
            let (sn, cs) = st.heading_rad.sin_cos();
            let centre = [level[0], level[1]];
            for (j, q) in self.m.nodes.iter().enumerate() {
                let (dx, dy) = (centre[0] - q[0], centre[1] - q[1]);
                let rho_c = (dx * dx + dy * dy).sqrt();
                let (ex, ey) = if rho_c > 0.0 { (dx / rho_c, dy / rho_c) } else { (1.0, 0.0) };
                // Headings reachable for the move of slot done + t are θ + m·U, |m| ≤ t − 1;
                // `best` is the largest |cos| between one of them and the line node→UAV.
                let mut best = (cs * ex + sn * ey).abs();
                let (mut px, mut py, mut nx, mut ny) = (cs, sn, cs, sn);
                let mut cum = 0.0;
                let mut sumd = self.cap[done * mm + j].min(sc.e1[j]);
                let mut t = 2;
                while t <= left {
                    (px, py) = (px * u.turn_cos - py * u.turn_sin, px * u.turn_sin + py * u.turn_cos);
                    (nx, ny) = (nx * u.turn_cos + ny * u.turn_sin, ny * u.turn_cos - nx * u.turn_sin);
                    best = best.max((px * ex + py * ey).abs()).max((nx * ex + ny * ey).abs());
                    let c = reachable_cos(best, (t - 2) as f64 * u.v, rho_c);
                    if c >= 1.0 {
                        break; // every direction is reachable from here on
                    }
                    let (g, hd) = later_step(&u, st, rho_c, q, t, c, eta);
                    total += g;
                    if mean {
                        cum += hd;
                        sumd += self.cap[(done + t - 1) * mm + j].min(sc.e1[j] + cum);
                    }
                    t += 1;
                }
                if t <= left {
                    // Slots t..=left: the generic bound at the smallest distance any of them
                    // can have, and for (12) a retreat at full step length.
                    let tail = (left - t + 1) as f64;
                    let (g, _) = later_step(&u, st, rho_c, q, left, 1.0, eta);
                    total += tail * g;
                    if mean {
                        sumd += capped_ramp(sc.e1[j] + cum, u.s, tail, self.cap_after[(done + t - 1) * mm + j]);
                    }
                }
                // (12): even the fastest retreat leaves the mean below D_i.
                if mean && (dsum[j] + sumd) * (1.0 + BOUND_SLACK) < len * u.d_min {
                    return None;
                }
            }
        }
        if !self.prices.is_empty() || !self.circle_prices.is_empty() {
            total += self.priced_later(&u, st, &level, done, left) * u.d_min;
        }
        Some(total * u.inv_d * (1.0 + BOUND_SLACK))
    }

    /// A bound on the priced terms of (3) after the next move, and on the priced circle: each
    /// at the smallest distance to the node that the slot's position can have.
    fn priced_later(&self, u: &UavConst, st: &UavState, level: &Point, done: usize, left: usize) -> f64 {
        let mm = self.m.nodes.len();
        let mut total = 0.0;
        let snr_within = |r: f64| self.m.budget.snr_at_sq(r * r * (1.0 - BOUND_SLACK));
        for (j, q) in self.m.nodes.iter().enumerate() {
            let rho_c = ((level[0] - q[0]).powi(2) + (level[1] - q[1]).powi(2)).sqrt();
            for t in 2..=left {
                let w = self.prices.get((done + t - 1) * mm + j).copied().unwrap_or(0.0);
                if w != 0.0 {
                    total += w * snr_within(distance_low(u, st, rho_c, q, t));
                }
            }
            // The circle passes through the end position, so its worst case is no better.
            let w = self.circle_prices.get(j).copied().unwrap_or(0.0);
            if w != 0.0 {
                total += w * snr_within(distance_low(u, st, rho_c, q, left));
            }
        }
        total
    }
}

/// A lower bound on the distance to node `q` of a UAV in state `st` after t ≥ 1 more moves:
/// horizontally within (t − 1)·V of where the next move ends (at `rho_c` from the node), and
/// within t·W vertically of its altitude now, inside its band.
fn distance_low(u: &UavConst, st: &UavState, rho_c: f64, q: &Point, t: usize) -> f64 {
    let vgap = vertical_gap(&u.kin, st.position_m[2], t as f64 * u.w, q[2]);
    let h = (rho_c - (t - 1) as f64 * u.v).max(0.0);
    (h * h + vgap * vgap).sqrt()
}

/// The distance from altitude `q_z` to the altitudes within `reach` of `z`, inside the band.
pub(super) fn vertical_gap(kin: &Kinematics, z: f64, reach: f64, q_z: f64) -> f64 {
    let lo = (z - reach).max(kin.airspace.z_min_m);
    let hi = (z + reach).min(kin.airspace.z_max_m);
    if q_z < lo {
        lo - q_z
    } else if q_z > hi {
        q_z - hi
    } else {
        0.0
    }
}

/// Bounds (on η|Δα| + |Δd|, on |Δd|) for node `q` and the move of slot `done + t` (t ≥ 2)
/// of a UAV in state `st` after `done` slots: `rho_c` is the horizontal distance from the node
/// to where the next move ends, `c` an upper bound on |cos(θ − ψ)| between the move's heading
/// θ and the horizontal bearing ψ node→(start of the move), from [`reachable_cos`].
pub(super) fn later_step(u: &UavConst, st: &UavState, rho_c: f64, q: &Point, t: usize, c: f64, eta: f64) -> (f64, f64) {
    // |v·û| ≤ V·|cos(θ − ψ)|·cos e + W·sin e ≤ √(V²·cos²(θ − ψ) + W²).
    let rho_r = (u.v * u.v * c * c + u.w * u.w).sqrt().min(u.s);
    // Both ends lie within (t − 1)·V horizontally of the end of the next move and within
    // t·W vertically of the UAV's altitude now: r bounds their distance to the node below.
    let r = distance_low(u, st, rho_c, q, t);
    step_bounds(eta, u.s, r, rho_r)
}

/// An upper bound on |cos(θ − ψ)| when some reachable heading θ has |cos(θ − ψ0)| = `best`
/// and the bearing ψ may differ from ψ0 by up to asin(`rh`/`rho_c`) (the move starts within
/// `rh` of the point at horizontal distance `rho_c` where ψ0 is measured):
/// cos(max(0, acos(best) − spread)), without trigonometry.
#[inline]
pub(super) fn reachable_cos(best: f64, rh: f64, rho_c: f64) -> f64 {
    if rh >= rho_c {
        return 1.0;
    }
    let sin_sp = rh / rho_c;
    let cos_sp = (1.0 - sin_sp * sin_sp).max(0.0).sqrt();
    if best >= cos_sp {
        return 1.0;
    }
    let sin_off = (1.0 - best * best).max(0.0).sqrt();
    // Headings were rotated step by step: allow for their rounding.
    (best * cos_sp + sin_off * sin_sp + 1e-12).min(1.0)
}

/// An upper bound on |α(b) − α(a)| for node `q` (α as in [`crate::model::disguise::angle`]):
/// both points seen in the plane (x − q_x, √((y − q_y)² + (z − q_z)²)), the angle between
/// them is atan2(|cross|, dot) ≤ |cross|/dot when dot > 0.
#[inline]
fn angle_step(a: &Point, b: &Point, q: &Point) -> f64 {
    let (ax, bx) = (a[0] - q[0], b[0] - q[0]);
    let ar = ((a[1] - q[1]) * (a[1] - q[1]) + (a[2] - q[2]) * (a[2] - q[2])).sqrt();
    let br = ((b[1] - q[1]) * (b[1] - q[1]) + (b[2] - q[2]) * (b[2] - q[2])).sqrt();
    let cross = (ax * br - bx * ar).abs();
    let dot = ax * bx + ar * br;
    if dot > 0.0 { cross / dot } else { cross.atan2(dot) }
}

/// Σ_{k=1..n} min(cap, a + k·s): distances after n more steps of at most s, capped.
fn capped_ramp(a: f64, s: f64, n: f64, cap: f64) -> f64 {
    let k = if cap.is_finite() { ((cap - a) / s).floor().clamp(0.0, n) } else { n };
    let ramp = k * a + s * k * (k + 1.0) / 2.0;
    if k < n { ramp + (n - k) * cap } else { ramp }
}

/// Upper bounds on one step of at most `s` metres whose two ends are both at least `r` from
/// the node and whose component along the line node→start is at most `rho` in size:
/// (bound on η|Δα| + |Δd|, bound on |Δd|). The derivation is in docs/complete.md.
pub(super) fn step_bounds(eta: f64, s: f64, r: f64, rho: f64) -> (f64, f64) {
    // |Δd|: d_b ≥ d_a − ρ, and d_b² ≤ d_a² + 2·d_a·ρ + s², largest at d_a = r.
    let hd = if rho >= s { s } else { rho.max((r * r + 2.0 * r * rho + s * s).sqrt() - r).min(s) };
    if r <= 0.0 || s <= 0.0 {
        return (hd + eta * PI, hd);
    }
    // η|Δα| ≤ η·φ ≤ c·y with y = 2√(d_a d_b)·sin(φ/2) and y² + Δd² ≤ s².
    let sp = s.min(2.0 * r);
    let a = 2.0 * eta * (sp / (2.0 * r)).min(1.0).asin();
    let c = a / sp;
    let root = (1.0 + c * c).sqrt();
    let joint = if hd >= s / root { s * root } else { hd + c * (s * s - hd * hd).max(0.0).sqrt() };
    (joint.min(hd + a), hd)
}
