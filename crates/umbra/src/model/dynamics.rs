//! UAV motion: the discretised flight model (13).
//!
//! Per slot of τ seconds a UAV moves V_i·τ horizontally along the heading it had at the
//! start of the slot, climbs w·τ with w ∈ {−W_i, 0, +W_i}, and turns u·τ with
//! u ∈ {−U_i, 0, +U_i}; the turn takes effect from the next slot, exactly as (13) writes
//! it. A climb that would leave [Z_min, Z_max] is not an allowed control.

use std::f64::consts::PI;

/// Altitude band Z_min ≤ z ≤ Z_max of (1) and (13).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Airspace {
    /// Z_min in metres. Paper: 200 m.
    pub z_min_m: f64,
    /// Z_max in metres. Paper: 600 m.
    pub z_max_m: f64,
}

impl Airspace {
    /// Whether an altitude lies inside the closed band.
    pub fn contains(&self, z_m: f64) -> bool {
        z_m >= self.z_min_m && z_m <= self.z_max_m
    }
}

/// A UAV's state at a slot instant: position and heading θ (from the x-axis, radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UavState {
    /// `[x, y, z]` in metres.
    pub position_m: [f64; 3],
    /// θ in radians, kept in (−π, π] after every step.
    pub heading_rad: f64,
}

/// One of the three choices (13) offers for turning or climbing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Choice {
    /// −U_i or −W_i (turn clockwise, descend).
    Minus,
    /// 0.
    Zero,
    /// +U_i or +W_i (turn anticlockwise, climb).
    Plus,
}

impl Choice {
    /// All three, in the order planners try them.
    pub const ALL: [Choice; 3] = [Choice::Minus, Choice::Zero, Choice::Plus];

    /// −1, 0 or +1.
    #[inline]
    pub fn sign(self) -> f64 {
        match self {
            Choice::Minus => -1.0,
            Choice::Zero => 0.0,
            Choice::Plus => 1.0,
        }
    }

    /// The choice of sign −1, 0 or +1; `None` for any other number.
    pub fn from_sign(sign: i64) -> Option<Choice> {
        match sign {
            -1 => Some(Choice::Minus),
            0 => Some(Choice::Zero),
            1 => Some(Choice::Plus),
            _ => None,
        }
    }
}

/// A control of (13): a turn choice u and a climb choice w.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Control {
    /// u: −U_i, 0 or +U_i.
    pub turn: Choice,
    /// w: −W_i, 0 or +W_i.
    pub climb: Choice,
}

impl Control {
    /// Straight and level: u = 0, w = 0. Always allowed.
    pub const STRAIGHT: Control = Control { turn: Choice::Zero, climb: Choice::Zero };

    /// The nine controls, turn-major.
    pub const ALL: [Control; 9] = {
        let mut all = [Control::STRAIGHT; 9];
        let mut k = 0;
        while k < 9 {
            all[k] = Control { turn: Choice::ALL[k / 3], climb: Choice::ALL[k % 3] };
            k += 1;
        }
        all
    };
}

/// Wraps an angle into (−π, π]; angles already there are returned unchanged, bit for bit.
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    if a > -PI && a <= PI {
        a
    } else {
        let w = a - 2.0 * PI * ((a + PI) / (2.0 * PI)).floor();
        if w <= -PI {
            w + 2.0 * PI
        } else if w > PI {
            w - 2.0 * PI
        } else {
            w
        }
    }
}

/// One UAV's per-slot increments under (13): V_i·τ, W_i·τ and U_i·τ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics {
    /// V_i·τ: horizontal distance flown per slot, m.
    pub step_m: f64,
    /// W_i·τ: altitude change of a climb choice, m.
    pub climb_m: f64,
    /// U_i·τ: heading change of a turn choice, rad.
    pub turn_rad: f64,
    /// The altitude band.
    pub airspace: Airspace,
}

impl Kinematics {
    /// The increments of a UAV with speed V (m/s), climb rate W (m/s) and turn rate U
    /// (rad/s) for slots of `slot_s` seconds.
    pub fn new(speed_mps: f64, climb_rate_mps: f64, turn_rate_rps: f64, slot_s: f64, airspace: Airspace) -> Self {
        Self {
            step_m: speed_mps * slot_s,
            climb_m: climb_rate_mps * slot_s,
            turn_rad: turn_rate_rps * slot_s,
            airspace,
        }
    }

    /// The altitude after climb choice `w` from altitude `z`, if it stays in the band.
    #[inline]
    pub fn climb_to(&self, z_m: f64, w: Choice) -> Option<f64> {
        let z = match w {
            Choice::Zero => return Some(z_m),
            Choice::Plus => z_m + self.climb_m,
            Choice::Minus => z_m - self.climb_m,
        };
        self.airspace.contains(z).then_some(z)
    }

    /// Whether (13) allows `control` from `state` (only the altitude band can forbid it).
    #[inline]
    pub fn allows(&self, state: &UavState, control: Control) -> bool {
        self.climb_to(state.position_m[2], control.climb).is_some()
    }

    /// One slot of (13): the move uses the heading before this slot's turn.
    ///
    /// Returns `None` when the climb would leave the altitude band.
    #[inline]
    pub fn step(&self, state: &UavState, control: Control) -> Option<UavState> {
        let z = self.climb_to(state.position_m[2], control.climb)?;
        Some(UavState { position_m: self.advance(state, z), heading_rad: self.turned(state.heading_rad, control.turn) })
    }

    /// The position after one slot of (13) from `state`, at the altitude `z_m` its climb gives.
    #[inline]
    pub fn advance(&self, state: &UavState, z_m: f64) -> [f64; 3] {
        let (s, c) = state.heading_rad.sin_cos();
        self.advance_along(state, [c, s], z_m)
    }

    /// [`Kinematics::advance`] given `dir` = (cos θ, sin θ) of the state's heading, as
    /// `f64::sin_cos` gives them (so the result is the same to the bit).
    #[inline]
    pub fn advance_along(&self, state: &UavState, dir: [f64; 2], z_m: f64) -> [f64; 3] {
        let [x, y, _] = state.position_m;
        [x + self.step_m * dir[0], y + self.step_m * dir[1], z_m] // (13)
    }

    /// The heading after turn choice `u`: θ + u·τ of (13), wrapped into (−π, π].
    #[inline]
    pub fn turned(&self, heading_rad: f64, u: Choice) -> f64 {
        wrap_angle(heading_rad + u.sign() * self.turn_rad) // (13)
    }

    /// The controls (13) allows from `state`, in [`Control::ALL`] order.
    pub fn allowed(&self, state: &UavState) -> impl Iterator<Item = Control> + '_ {
        let z = state.position_m[2];
        Control::ALL.into_iter().filter(move |c| self.climb_to(z, c.climb).is_some())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kin() -> Kinematics {
        Kinematics { step_m: 30.0, climb_m: 10.0, turn_rad: 1.0, airspace: Airspace { z_min_m: 200.0, z_max_m: 600.0 } }
    }

    #[test]
    fn step_moves_along_the_old_heading_then_turns() {
        // Hand-computed: heading π/2, V·τ = 30: x unchanged, y + 30; climb +10; turn −1 rad.
        let s = UavState { position_m: [5.0, -300.0, 400.0], heading_rad: PI / 2.0 };
        let n = kin().step(&s, Control { turn: Choice::Minus, climb: Choice::Plus }).unwrap();
        assert!((n.position_m[0] - 5.0).abs() < 1e-12);
        assert_eq!(n.position_m[1], -270.0);
        assert_eq!(n.position_m[2], 410.0);
        assert!((n.heading_rad - (PI / 2.0 - 1.0)).abs() < 1e-15);
        // The next step uses the new heading: cos(π/2 − 1) = sin 1 = 0.8414709848.
        let m = kin().step(&n, Control::STRAIGHT).unwrap();
        assert!((m.position_m[0] - (5.0 + 30.0 * 0.841_470_984_807_896_5)).abs() < 1e-9);
        assert!((m.position_m[1] - (-270.0 + 30.0 * 0.540_302_305_868_139_8)).abs() < 1e-9);
    }

    #[test]
    fn climbs_that_leave_the_band_are_not_allowed() {
        let k = kin();
        let top = UavState { position_m: [0.0, 0.0, 600.0], heading_rad: 0.0 };
        assert!(k.step(&top, Control { turn: Choice::Zero, climb: Choice::Plus }).is_none());
        assert_eq!(k.allowed(&top).count(), 6);
        let near = UavState { position_m: [0.0, 0.0, 205.0], heading_rad: 0.0 };
        assert_eq!(k.allowed(&near).count(), 6);
        let mid = UavState { position_m: [0.0, 0.0, 400.0], heading_rad: 0.0 };
        assert_eq!(k.allowed(&mid).count(), 9);
    }

    #[test]
    fn headings_wrap_into_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
        assert!((wrap_angle(PI + 1.0) - (1.0 - PI)).abs() < 1e-12);
        assert!((wrap_angle(7.0 * PI + 0.5) - (-PI + 0.5)).abs() < 1e-12);
        assert_eq!(wrap_angle(0.25), 0.25);
        for k in -20..20 {
            let a = 0.37 * k as f64;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI);
            // a − w is a whole number of turns, to rounding in either direction.
            assert!((((a - w) / (2.0 * PI)).round() * 2.0 * PI - (a - w)).abs() < 1e-12, "{a} → {w}");
        }
    }

    #[test]
    fn all_nine_controls_are_distinct() {
        let mut v = Control::ALL.to_vec();
        v.sort();
        v.dedup();
        assert_eq!(v.len(), 9);
    }
}
