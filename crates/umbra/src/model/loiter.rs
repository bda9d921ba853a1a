//! Loiter circles: the certified fallback manoeuvre of planner `rrt`.
//!
//! Under (13), turning the same way every slot (u = ±U_i, w = 0) moves a UAV along the
//! vertices of a fixed circle. From state (p, θ), with step s = V_i·τ and turn δ = ±U_i·τ,
//! position k is p + s·e^{iθ}·(e^{ikδ} − 1)/(e^{iδ} − 1), so every position lies on the
//! circle of centre c = p − s·e^{iθ}/(e^{iδ} − 1) and radius s/(2·|sin(δ/2)|), at constant
//! altitude, forever. Continuing to loiter keeps the same circle.
//!
//! A team whose circles satisfy (10)–(12) in the worst case over every point of every
//! circle can therefore loiter for any number of intervals: that is the terminal set that
//! makes `rrt` recursively feasible (docs/planners.md).

use crate::model::Point;
use crate::model::dynamics::{Choice, Control, Kinematics, UavState};

/// sin and cos of a UAV's turn per slot U_i·τ, and sin of half of it, for [`Loiter`].
#[derive(Clone, Copy, Debug)]
pub struct LoiterTurns {
    sin: f64,
    cos: f64,
    half: f64,
}

impl LoiterTurns {
    /// The constants of `kin`.
    pub fn of(kin: &Kinematics) -> Self {
        let (sin, cos) = kin.turn_rad.sin_cos();
        Self { sin, cos, half: (0.5 * kin.turn_rad).sin() }
    }
}

/// The circle a UAV flies by turning one way every slot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Loiter {
    /// Centre, x and y, m.
    pub centre: [f64; 2],
    /// Radius, m.
    pub radius_m: f64,
    /// Altitude, m.
    pub z_m: f64,
    /// The turn choice flown every slot.
    pub turn: Choice,
}

impl Loiter {
    /// The circle flown from `state` turning by `turn` (±) every slot; `None` when the turn per
    /// slot is a whole number of revolutions (the "circle" is then a straight line) or `turn` is
    /// [`Choice::Zero`].
    pub fn from_state(kin: &Kinematics, state: &UavState, turn: Choice) -> Option<Self> {
        let (s, c) = state.heading_rad.sin_cos();
        Self::from_state_along(&LoiterTurns::of(kin), kin, state, [c, s], turn)
    }

    /// [`Loiter::from_state`] given `dir` = (cos θ, sin θ) of the state's heading and the
    /// turn constants of `kin`.
    pub fn from_state_along(
        t: &LoiterTurns,
        kin: &Kinematics,
        state: &UavState,
        dir: [f64; 2],
        turn: Choice,
    ) -> Option<Self> {
        if turn == Choice::Zero || t.half.abs() < 1e-6 {
            return None;
        }
        // e^{iθ} / (e^{iδ} − 1) = e^{iθ}·conj(w)/|w|² with w = e^{iδ} − 1, |w|² = 4 sin²(δ/2).
        let (wr, wi) = (t.cos - 1.0, turn.sign() * t.sin);
        let [hc, hs] = dir;
        let norm = 4.0 * t.half * t.half;
        let qr = (hc * wr + hs * wi) / norm;
        let qi = (hs * wr - hc * wi) / norm;
        let [x, y, z] = state.position_m;
        Some(Self {
            centre: [x - kin.step_m * qr, y - kin.step_m * qi],
            radius_m: kin.step_m / (2.0 * t.half.abs()),
            z_m: z,
            turn,
        })
    }

    /// The control flown every slot.
    pub fn control(&self) -> Control {
        Control { turn: self.turn, climb: Choice::Zero }
    }

    /// Horizontal distance from the centre to `q`.
    fn centre_gap(&self, q: &Point) -> f64 {
        let (dx, dy) = (self.centre[0] - q[0], self.centre[1] - q[1]);
        (dx * dx + dy * dy).sqrt()
    }

    /// The largest distance from any point of the circle to `q`.
    pub fn max_distance_m(&self, q: &Point) -> f64 {
        let (h, v) = (self.centre_gap(q) + self.radius_m, self.z_m - q[2]);
        (h * h + v * v).sqrt()
    }

    /// The smallest distance from any point of the circle to `q`.
    pub fn min_distance_m(&self, q: &Point) -> f64 {
        let (h, v) = ((self.centre_gap(q) - self.radius_m).max(0.0), self.z_m - q[2]);
        (h * h + v * v).sqrt()
    }

    /// The largest distance from any point of the circle to any point of the polyline `track`
    /// (a node's positions over an interval): the distance is convex along each piece, so its
    /// vertices suffice. For one point, [`Loiter::max_distance_m`].
    pub fn max_distance_to(&self, track: &[Point]) -> f64 {
        track.iter().map(|q| self.max_distance_m(q)).fold(0.0, f64::max)
    }

    /// A lower bound on the smallest distance from any point of the circle to any point of the
    /// polyline `track`: per piece, √(max(h − r, 0)² + v²) with h the least horizontal distance
    /// from the centre to the piece and v the least altitude gap along it. Exact for one point
    /// ([`Loiter::min_distance_m`]).
    pub fn min_distance_to(&self, track: &[Point]) -> f64 {
        if let [q] = track {
            return self.min_distance_m(q);
        }
        track
            .windows(2)
            .map(|w| {
                let (a, b) = (&w[0], &w[1]);
                let h = crate::model::obstacle::point_segment_distance(self.centre, [a[0], a[1]], [b[0], b[1]]);
                let (lo, hi) = (a[2].min(b[2]), a[2].max(b[2]));
                let v = if self.z_m < lo {
                    lo - self.z_m
                } else if self.z_m > hi {
                    self.z_m - hi
                } else {
                    0.0
                };
                (h - self.radius_m).max(0.0).hypot(v)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether the band the circle's chords sweep (from its sagitta inside to the circle) keeps
    /// `margin_m` from every obstacle of `world` over [`t0_s`, `t1_s`] (O3).
    pub fn clear_of(
        &self,
        world: &crate::model::world::World,
        sagitta_m: f64,
        t0_s: f64,
        t1_s: f64,
        margin_m: f64,
    ) -> bool {
        !world.has_obstacles()
            || world.ring_clear(self.centre, self.z_m, self.radius_m - sagitta_m, self.radius_m, t0_s, t1_s, margin_m)
    }

    /// Whether a UAV of `kin` at `state` can loiter, turning one of `turns`, on a circle whose
    /// chords keep `margin_m` from every obstacle of `world` over [`t0_s`, `t1_s`] (O3): from
    /// such a state some way of flying on stays clear.
    pub fn can_loiter_clear(
        kin: &Kinematics,
        state: &UavState,
        turns: &[Choice],
        world: &crate::model::world::World,
        t0_s: f64,
        t1_s: f64,
        margin_m: f64,
    ) -> bool {
        turns.iter().any(|&turn| {
            Loiter::from_state(kin, state, turn)
                .is_some_and(|c| c.clear_of(world, c.sagitta_m(kin), t0_s, t1_s, margin_m))
        })
    }

    /// The smallest distance between any point of this circle and any point of `other`.
    pub fn min_separation_m(&self, other: &Loiter) -> f64 {
        let gap = (self.centre[0] - other.centre[0]).hypot(self.centre[1] - other.centre[1]);
        // Horizontal: the circles' closest approach (0 if they cross or nest).
        let horizontal = if gap >= self.radius_m + other.radius_m {
            gap - self.radius_m - other.radius_m
        } else if gap + self.radius_m.min(other.radius_m) <= self.radius_m.max(other.radius_m) {
            self.radius_m.max(other.radius_m) - gap - self.radius_m.min(other.radius_m)
        } else {
            0.0
        };
        horizontal.hypot(self.z_m - other.z_m)
    }

    /// How far inside the circle the chords between consecutive slot positions come: between
    /// slots (13) flies the chord, whose midpoint is r·|cos(δ/2)| from the centre, δ = U_i·τ.
    pub fn sagitta_m(&self, kin: &Kinematics) -> f64 {
        self.radius_m * (1.0 - (0.5 * kin.turn_rad).cos().abs())
    }

    /// `slots` slots of loitering from `start` (which must lie on the circle): its states and
    /// controls under (13).
    pub fn fly(&self, kin: &Kinematics, start: &UavState, slots: usize) -> (Vec<UavState>, Vec<Control>) {
        let c = self.control();
        let states: Vec<UavState> =
            std::iter::successors(Some(*start), |s| kin.step(s, c)).skip(1).take(slots).collect();
        let n = states.len();
        (states, vec![c; n])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::distance;
    use crate::scenario::Airspace;

    fn kin(v: f64, u: f64) -> Kinematics {
        Kinematics { step_m: v, climb_m: 10.0, turn_rad: u, airspace: Airspace { z_min_m: 200.0, z_max_m: 600.0 } }
    }

    #[test]
    fn constant_turns_stay_on_the_circle() {
        for (v, u) in [(30.0, 1.0), (25.0, 0.3), (20.0, 2.5), (30.0, 3.1)] {
            let k = kin(v, u);
            for turn in [Choice::Minus, Choice::Plus] {
                let start = UavState { position_m: [120.0, -40.0, 350.0], heading_rad: 0.7 };
                let l = Loiter::from_state(&k, &start, turn).unwrap();
                assert!((l.radius_m - v / (2.0 * (0.5 * u).sin())).abs() < 1e-9);
                let (states, _) = l.fly(&k, &start, 200);
                for s in std::iter::once(&start).chain(&states) {
                    let r = (s.position_m[0] - l.centre[0]).hypot(s.position_m[1] - l.centre[1]);
                    assert!((r - l.radius_m).abs() < 1e-7, "v {v} u {u}: {r} vs {}", l.radius_m);
                    assert_eq!(s.position_m[2], 350.0);
                }
                // Continuing keeps the same circle.
                let again = Loiter::from_state(&k, states.last().unwrap(), turn).unwrap();
                assert!((again.centre[0] - l.centre[0]).abs() < 1e-7 && (again.centre[1] - l.centre[1]).abs() < 1e-7);
            }
        }
        assert!(
            Loiter::from_state(
                &kin(30.0, std::f64::consts::TAU),
                &UavState { position_m: [0.0; 3], heading_rad: 0.0 },
                Choice::Plus
            )
            .is_none()
        );
    }

    #[test]
    fn distance_bounds_hold_for_flown_points() {
        let k = kin(30.0, 1.0);
        let start = UavState { position_m: [300.0, 100.0, 400.0], heading_rad: 2.0 };
        let l = Loiter::from_state(&k, &start, Choice::Plus).unwrap();
        let other =
            Loiter::from_state(&k, &UavState { position_m: [350.0, 160.0, 420.0], heading_rad: -1.0 }, Choice::Minus)
                .unwrap();
        let (a, _) = l.fly(&k, &start, 300);
        let (b, _) = other.fly(&k, &UavState { position_m: [350.0, 160.0, 420.0], heading_rad: -1.0 }, 300);
        let q = [0.0, 0.0, 0.0];
        for (sa, sb) in a.iter().zip(&b) {
            let d = distance(&sa.position_m, &q);
            assert!(d <= l.max_distance_m(&q) + 1e-9 && d >= l.min_distance_m(&q) - 1e-9);
            assert!(distance(&sa.position_m, &sb.position_m) >= l.min_separation_m(&other) - 1e-9);
        }
    }
}
