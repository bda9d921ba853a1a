//! The tracking controller of `flight`, and the planned motion it tracks.
//!
//! **The plan as (13) describes it.** Between slot instants, (13) moves a UAV along a
//! straight segment at constant velocity, from p_{l−1} to p_l in τ seconds, and turns
//! instantly at p_l. [`Reference::planned`] is that polyline as a function of time, r(t),
//! from the interval's actual start state; tracking errors are measured against it.
//!
//! **A path (1) can fly.** (1) cannot turn instantly, so the controller follows
//! [`Reference::smoothed`], s(t): each corner of the polyline is replaced by the circular arc
//! tangent to both of its segments at their midpoints, flown from the midpoint of slot l
//! (t = (l − ½)τ) to the midpoint of slot l + 1 (t = (l + ½)τ) with the heading turning
//! uniformly by the corner's angle Δ_l (|Δ_l| ≤ U_i·τ under (13)):
//!
//! - turn rate Δ_l/τ, within |u| ≤ U_i;
//! - speed (V_i)·(Δ_l/2)·cot(Δ_l/2) ≤ V_i (the arc is shorter than the two half-segments);
//! - so s(t) = r(t) at every half-slot instant, and in between s stays within
//!   (V_i·τ/2)·tan(|Δ_l|/4) of r(t): 3.83 m for V_i = 30 m/s, U_i·τ = 1 rad, reached at the slot
//!   instant itself. No flyable path does much better: (1) needs at least τ to turn by U_i·τ.
//!
//! Altitude follows (13)'s linear climbs, which (1) can fly exactly.
//!
//! **Guidance.** With the position p̂ measured at the start t of each fine step, and the mean
//! wind estimate ŵ:
//!
//! ```text
//! v_g* = ṡ(t) + K_p·(s(t) − p̂)                            desired ground velocity
//! v_a* = v_g* − ŵ                                          desired air velocity
//! u    = clamp(θ̇_s(t) + K_θ·wrap(atan2(v_a*) − θ), ±U_i)   turn rate,  (1): θ' = u
//! v    = clamp(v_a*·(cos θ, sin θ), 0, V_i)                airspeed: v_a* projected on the heading
//! w    = clamp(ż_s(t) + K_z·(z_s(t) − ẑ), ±W_i)             climb rate, (1): z' = w
//! ```
//!
//! With no disturbance and no error this reproduces s(t) exactly (u = θ̇_s, v = |ṡ|).
//! Projecting v_a* on the heading slows the UAV while it turns towards the command. The
//! integrator ([`step`]) keeps z in [Z_min, Z_max]. Gains: [`Gains::DEFAULT`], chosen in
//! docs/flight.md.

use crate::model::Point;
use crate::model::dynamics::{UavState, wrap_angle};

/// The gains of the tracking controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// K_p: horizontal position error to ground-velocity correction, 1/s.
    pub position_per_s: f64,
    /// K_θ: heading error to turn rate, 1/s.
    pub heading_per_s: f64,
    /// K_z: altitude error to climb rate, 1/s.
    pub climb_per_s: f64,
}

impl Gains {
    /// The gains Umbra flies with (docs/flight.md explains the choice).
    pub const DEFAULT: Gains = Gains { position_per_s: 1.0, heading_per_s: 3.0, climb_per_s: 1.0 };
}

impl Default for Gains {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// One UAV's bounds in (1): 0 ≤ v ≤ V_i, |u| ≤ U_i, |w| ≤ W_i, Z_min ≤ z ≤ Z_max.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// V_i, m/s.
    pub speed_mps: f64,
    /// U_i, rad/s.
    pub turn_rate_rps: f64,
    /// W_i, m/s.
    pub climb_rate_mps: f64,
    /// Z_min, m.
    pub z_min_m: f64,
    /// Z_max, m.
    pub z_max_m: f64,
}

/// The controls of (1) held over one fine step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// v: airspeed, m/s.
    pub speed_mps: f64,
    /// u: turn rate θ', rad/s.
    pub turn_rate_rps: f64,
    /// w: climb rate ż, m/s.
    pub climb_rate_mps: f64,
}

impl Command {
    /// The command with every control clamped into `limits` (NaN becomes 0).
    pub fn saturated(self, limits: &Limits) -> Command {
        let clamp = |x: f64, lo: f64, hi: f64| if x.is_nan() { 0.0 } else { x.clamp(lo, hi) };
        Command {
            speed_mps: clamp(self.speed_mps, 0.0, limits.speed_mps),
            turn_rate_rps: clamp(self.turn_rate_rps, -limits.turn_rate_rps, limits.turn_rate_rps),
            climb_rate_mps: clamp(self.climb_rate_mps, -limits.climb_rate_mps, limits.climb_rate_mps),
        }
    }
}

/// A point of the smoothed path: position, heading, and the rates held there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// s(t), m.
    pub position_m: Point,
    /// θ_s(t), rad.
    pub heading_rad: f64,
    /// |ṡ| horizontally, m/s.
    pub speed_mps: f64,
    /// θ̇_s, rad/s.
    pub turn_rate_rps: f64,
    /// ż_s, m/s.
    pub climb_rate_mps: f64,
}

/// One arc of the smoothed path: from the midpoint of slot l to the midpoint of slot l + 1.
#[derive(Clone, Copy, Debug)]
struct Arc {
    start: [f64; 2],
    heading_rad: f64,
    speed_mps: f64,
    turn_rate_rps: f64,
}

/// A plan's motion over one interval: the polyline (13) describes, and the path (1) flies.
#[derive(Clone, Debug)]
pub struct Reference<'a> {
    start: UavState,
    states: &'a [UavState],
    slot_s: f64,
    speed_mps: f64,
    /// Arc l − 1 spans t ∈ [(l − ½)τ, (l + ½)τ], l = 1..=L.
    arcs: Vec<Arc>,
}

/// sin(x)/x, stable near 0.
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 { 1.0 - x * x / 6.0 } else { x.sin() / x }
}

/// The horizontal displacement of `t` seconds at `speed` from `heading`, turning at `rate`:
/// the exact solution of (1) for constant controls.
fn arc_displacement(heading: f64, speed: f64, rate: f64, t: f64) -> [f64; 2] {
    let half = 0.5 * rate * t;
    let (sn, cs) = (heading + half).sin_cos();
    let chord = speed * t * sinc(half);
    [chord * cs, chord * sn]
}

impl<'a> Reference<'a> {
    /// The reference of a plan's `states` (slots 1..=L) from `start`, for slots of `slot_s`
    /// and speed V_i = `speed_mps`.
    pub fn new(start: UavState, states: &'a [UavState], slot_s: f64, speed_mps: f64) -> Self {
        let mut r = Self { start, states, slot_s, speed_mps, arcs: Vec::new() };
        let last = states.len();
        // The direction of slot l's segment (l = 1..=L), and of the move after the plan (its
        // final heading, which (13) moves along next).
        let dir = |l: usize| -> f64 {
            if l > last {
                return states[last - 1].heading_rad;
            }
            let (a, b) = (r.vertex(l - 1).position_m, r.vertex(l).position_m);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            if dx == 0.0 && dy == 0.0 { r.vertex(l - 1).heading_rad } else { dy.atan2(dx) }
        };
        let half_len = |l: usize| -> f64 {
            if l > last {
                return 0.5 * speed_mps * slot_s;
            }
            let (a, b) = (r.vertex(l - 1).position_m, r.vertex(l).position_m);
            0.5 * (b[0] - a[0]).hypot(b[1] - a[1])
        };
        let mut arcs = Vec::with_capacity(last);
        for l in 1..=last {
            let (d0, d1) = (dir(l), dir(l + 1));
            let delta = wrap_angle(d1 - d0);
            let mid = r.planned((l as f64 - 0.5) * slot_s);
            // The tangent arc spans the two half-segments: length (a + b)/2 · (Δ/2)·cot(Δ/2)·2.
            let legs = half_len(l) + half_len(l + 1);
            let shrink = if delta.abs() < 1e-9 { 1.0 } else { (0.5 * delta) / (0.5 * delta).tan() };
            arcs.push(Arc {
                start: [mid[0], mid[1]],
                heading_rad: d0,
                speed_mps: (legs / slot_s * shrink).min(speed_mps),
                turn_rate_rps: delta / slot_s,
            });
        }
        r.arcs = arcs;
        r
    }

    fn vertex(&self, l: usize) -> &UavState {
        if l == 0 { &self.start } else { &self.states[(l - 1).min(self.states.len().saturating_sub(1))] }
    }

    /// r at fraction `s` ∈ [0, 1] of slot `l` + 1 (from vertex l to vertex l + 1); `l` ≥ L
    /// gives the last vertex.
    pub fn at(&self, l: usize, s: f64) -> Point {
        let last = self.states.len();
        if l >= last {
            return self.vertex(last).position_m;
        }
        let (a, b) = (self.vertex(l).position_m, self.vertex(l + 1).position_m);
        [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])]
    }

    /// r(t), the (13) polyline, t seconds after the interval's start (past its end: along the
    /// plan's final heading at V_i, level).
    pub fn planned(&self, t_s: f64) -> Point {
        let last = self.states.len();
        let end_s = last as f64 * self.slot_s;
        if last == 0 || t_s >= end_s {
            let v = self.vertex(last);
            let (sn, cs) = v.heading_rad.sin_cos();
            let d = self.speed_mps * (t_s - end_s).max(0.0);
            return [v.position_m[0] + d * cs, v.position_m[1] + d * sn, v.position_m[2]];
        }
        let x = t_s.max(0.0) / self.slot_s;
        let l = (x.floor() as usize).min(last - 1);
        self.at(l, (x - l as f64).clamp(0.0, 1.0))
    }

    /// The planned climb rate at time `t_s`, m/s (0 past the interval's end).
    fn climb_rate(&self, t_s: f64) -> f64 {
        let x = t_s.max(0.0) / self.slot_s;
        let l = x.floor() as usize;
        if l >= self.states.len() {
            0.0
        } else {
            (self.vertex(l + 1).position_m[2] - self.vertex(l).position_m[2]) / self.slot_s
        }
    }

    /// s(t): the flyable path the controller follows (see the [module docs](self)).
    pub fn smoothed(&self, t_s: f64) -> PathPoint {
        let t = t_s.max(0.0);
        let z = self.planned(t)[2];
        let climb = self.climb_rate(t);
        let half = 0.5 * self.slot_s;
        if t < half || self.arcs.is_empty() {
            let [x, y, _] = self.start.position_m;
            let d = arc_displacement(self.start.heading_rad, self.speed_mps, 0.0, t);
            return PathPoint {
                position_m: [x + d[0], y + d[1], z],
                heading_rad: self.start.heading_rad,
                speed_mps: self.speed_mps,
                turn_rate_rps: 0.0,
                climb_rate_mps: climb,
            };
        }
        let k = (((t - half) / self.slot_s).floor() as usize).min(self.arcs.len() - 1);
        let a = &self.arcs[k];
        let dt = t - (k as f64 + 0.5) * self.slot_s;
        let d = arc_displacement(a.heading_rad, a.speed_mps, a.turn_rate_rps, dt);
        PathPoint {
            position_m: [a.start[0] + d[0], a.start[1] + d[1], z],
            heading_rad: wrap_angle(a.heading_rad + a.turn_rate_rps * dt),
            speed_mps: a.speed_mps,
            turn_rate_rps: a.turn_rate_rps,
            climb_rate_mps: climb,
        }
    }
}

/// The controller's output for the fine step [t_s, t_s + step_s] (seconds into the interval),
/// for a UAV with measured position `measured`, true heading `heading_rad` and mean wind
/// estimate `wind_mps`; saturated into `limits`.
///
/// The path's position and heading are taken at t_s (when the position is measured); its
/// rates at the step's midpoint, so that a step starting exactly where one arc ends uses the
/// next. With no error and no disturbance the step then reproduces s(t) exactly.
#[allow(clippy::too_many_arguments)]
pub fn command(
    gains: &Gains,
    limits: &Limits,
    reference: &Reference<'_>,
    t_s: f64,
    step_s: f64,
    measured: &Point,
    heading_rad: f64,
    wind_mps: [f64; 2],
) -> Command {
    let now = reference.smoothed(t_s);
    let rates = reference.smoothed(t_s + 0.5 * step_s);
    let (hs, hc) = now.heading_rad.sin_cos();
    let mut va = [0.0; 2];
    for (a, along) in [hc, hs].into_iter().enumerate() {
        let vg = rates.speed_mps * along + gains.position_per_s * (now.position_m[a] - measured[a]);
        va[a] = vg - wind_mps[a];
    }
    let (sn, cs) = heading_rad.sin_cos();
    let turn = if va[0].hypot(va[1]) > 1e-9 {
        rates.turn_rate_rps + gains.heading_per_s * wrap_angle(va[1].atan2(va[0]) - heading_rad)
    } else {
        0.0
    };
    let climb = rates.climb_rate_mps + gains.climb_per_s * (now.position_m[2] - measured[2]);
    Command { speed_mps: va[0] * cs + va[1] * sn, turn_rate_rps: turn, climb_rate_mps: climb }.saturated(limits)
}

/// One exact step of (1) over `step_s` seconds with the controls of `command` and the wind
/// `wind_mps` held constant:
///
/// θ(t) = θ0 + u·t;  (x, y) += v·h·sinc(u·h/2)·(cos, sin)(θ0 + u·h/2) + wind·h;  z += w·h,
///
/// with z kept in [Z_min, Z_max] (a climb that would leave the band stops at its edge, so
/// |ż| ≤ |w| still holds). The heading is wrapped into (−π, π].
pub fn step(state: &UavState, command: &Command, wind_mps: [f64; 2], limits: &Limits, step_s: f64) -> UavState {
    let (v, u, w) = (command.speed_mps, command.turn_rate_rps, command.climb_rate_mps);
    let d = arc_displacement(state.heading_rad, v, u, step_s); // (1): ∫ v·(cos θ, sin θ) dt
    let [x, y, z] = state.position_m;
    let z_next = (z + w * step_s).clamp(limits.z_min_m, limits.z_max_m); // (1): Z_min ≤ z ≤ Z_max
    UavState {
        position_m: [x + d[0] + wind_mps[0] * step_s, y + d[1] + wind_mps[1] * step_s, z_next],
        heading_rad: wrap_angle(state.heading_rad + u * step_s), // (1): θ' = u
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn limits() -> Limits {
        Limits { speed_mps: 30.0, turn_rate_rps: 1.0, climb_rate_mps: 10.0, z_min_m: 200.0, z_max_m: 600.0 }
    }

    #[test]
    fn exact_step_matches_the_arc_by_hand() {
        // v = 30, u = 1 rad/s for π/2 s from heading 0: a quarter circle of radius 30 from the
        // origin ends at (30, 30), heading π/2.
        let s = UavState { position_m: [0.0, 0.0, 400.0], heading_rad: 0.0 };
        let c = Command { speed_mps: 30.0, turn_rate_rps: 1.0, climb_rate_mps: 0.0 };
        let e = step(&s, &c, [0.0, 0.0], &limits(), PI / 2.0);
        assert!((e.position_m[0] - 30.0).abs() < 1e-12 && (e.position_m[1] - 30.0).abs() < 1e-12);
        assert!((e.heading_rad - PI / 2.0).abs() < 1e-15);
        // Straight with wind (2, −1) for 2 s at 10 m/s heading 0: (20 + 4, −2).
        let c = Command { speed_mps: 10.0, turn_rate_rps: 0.0, climb_rate_mps: 10.0 };
        let e = step(&s, &c, [2.0, -1.0], &limits(), 2.0);
        assert_eq!(e.position_m, [24.0, -2.0, 420.0]);
        // Climbing out of the band stops at its edge.
        let top = UavState { position_m: [0.0, 0.0, 599.0], heading_rad: 0.0 };
        assert_eq!(step(&top, &c, [0.0, 0.0], &limits(), 1.0).position_m[2], 600.0);
    }

    #[test]
    fn planned_polyline_interpolates_and_extrapolates() {
        let start = UavState { position_m: [0.0, 0.0, 400.0], heading_rad: 0.0 };
        let states = [
            UavState { position_m: [30.0, 0.0, 410.0], heading_rad: PI / 2.0 },
            UavState { position_m: [30.0, 30.0, 410.0], heading_rad: PI / 2.0 },
        ];
        let r = Reference::new(start, &states, 1.0, 30.0);
        assert_eq!(r.planned(0.5), [15.0, 0.0, 405.0]);
        assert_eq!(r.planned(1.0), [30.0, 0.0, 410.0]);
        assert_eq!(r.planned(1.5), [30.0, 15.0, 410.0]);
        let past = r.planned(3.0);
        assert!((past[0] - 30.0).abs() < 1e-12 && (past[1] - 60.0).abs() < 1e-12);
        assert_eq!(r.at(2, 0.0), [30.0, 30.0, 410.0]);
    }

    #[test]
    fn smoothed_corner_by_hand() {
        // A 1-rad left corner at (30, 0), V = 30, τ = 1: the arc tangent at the two segment
        // midpoints has radius 15/tan(0.5) = 27.33 m, speed 30·0.5·cot(0.5) = 27.46 m/s, turn
        // rate 1 rad/s, and passes 15·tan(0.25) = 3.83 m inside the corner at t = 1 s.
        let start = UavState { position_m: [0.0, 0.0, 400.0], heading_rad: 0.0 };
        let p1 = [30.0, 0.0, 400.0];
        let p2 = [30.0 + 30.0 * 1f64.cos(), 30.0 * 1f64.sin(), 400.0];
        let states = [UavState { position_m: p1, heading_rad: 1.0 }, UavState { position_m: p2, heading_rad: 1.0 }];
        let r = Reference::new(start, &states, 1.0, 30.0);
        let at = r.smoothed(1.0);
        assert!((at.speed_mps - 15.0 / 0.5f64.tan()).abs() < 1e-12);
        assert!((at.turn_rate_rps - 1.0).abs() < 1e-12 && (at.heading_rad - 0.5).abs() < 1e-12);
        let dev = crate::model::distance(&at.position_m, &p1);
        assert!((dev - 15.0 * 0.25f64.tan()).abs() < 1e-9, "{dev}");
        // On the polyline at the half-slot instants.
        for t in [0.25, 0.5, 1.5] {
            let (s, p) = (r.smoothed(t).position_m, r.planned(t));
            assert!(crate::model::distance(&s, &p) < 1e-9, "t = {t}: {s:?} vs {p:?}");
        }
    }

    #[test]
    fn commands_respect_the_bounds() {
        let start = UavState { position_m: [0.0, 0.0, 400.0], heading_rad: 0.0 };
        let states = [UavState { position_m: [30.0, 0.0, 390.0], heading_rad: 1.0 }];
        let r = Reference::new(start, &states, 1.0, 30.0);
        let c = command(&Gains::DEFAULT, &limits(), &r, 0.0, 0.05, &[50.0, 80.0, 300.0], PI, [3.0, 0.0]);
        assert!(c.speed_mps >= 0.0 && c.speed_mps <= 30.0);
        assert!(c.turn_rate_rps.abs() <= 1.0 && c.climb_rate_mps.abs() <= 10.0);
    }
}
