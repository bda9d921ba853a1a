//! Motion known in advance: a position as a function of time, piecewise linear.
//!
//! A [`Track`] is either timed waypoints (piecewise linear between them, held before the first
//! and after the last) or a constant velocity from a position at t = 0. Ground nodes move along
//! tracks (their position q_j(t) then enters (3), (7), (9), (10) and (12) at every instant), and
//! so do moving obstacles (the track then gives the offset by which the obstacle's shape is
//! translated). Between breakpoints a track is linear in time, so the relative motion of a UAV
//! flying a straight segment of (13) is linear there too: distances are convex on each piece and
//! segment checks stay exact.

use super::Point;

/// One timed waypoint of a [`Track`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    /// Time from the start of the mission, s.
    pub t_s: f64,
    /// Position (or offset) at that time, m.
    pub position_m: Point,
}

/// A position as a function of time. See the [module docs](self).
#[derive(Clone, Debug, PartialEq)]
pub enum Track {
    /// Timed waypoints, times strictly increasing: linear between consecutive ones, the first
    /// position before the first time and the last after the last.
    Waypoints(Vec<Waypoint>),
    /// `start_m + t·velocity_mps`.
    Velocity {
        /// Position at t = 0, m.
        start_m: Point,
        /// Velocity, m/s.
        velocity_mps: Point,
    },
}

#[inline]
fn lerp(a: &Point, b: &Point, s: f64) -> Point {
    [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])]
}

impl Track {
    /// The position at time `t_s`.
    pub fn at(&self, t_s: f64) -> Point {
        match self {
            Track::Velocity { start_m, velocity_mps } => [
                start_m[0] + t_s * velocity_mps[0],
                start_m[1] + t_s * velocity_mps[1],
                start_m[2] + t_s * velocity_mps[2],
            ],
            Track::Waypoints(w) => {
                let Some(first) = w.first() else { return [0.0; 3] };
                if t_s <= first.t_s {
                    return first.position_m;
                }
                // The last waypoint at or before t.
                let k = w.partition_point(|p| p.t_s <= t_s);
                if k >= w.len() {
                    return w[w.len() - 1].position_m;
                }
                let (a, b) = (&w[k - 1], &w[k]);
                lerp(&a.position_m, &b.position_m, (t_s - a.t_s) / (b.t_s - a.t_s)) // (T1)
            }
        }
    }

    /// The velocity at time `t_s`: of the piece that starts at or before it (0 while held).
    pub fn velocity_at(&self, t_s: f64) -> Point {
        match self {
            Track::Velocity { velocity_mps, .. } => *velocity_mps,
            Track::Waypoints(w) => {
                let k = w.partition_point(|p| p.t_s <= t_s);
                if k == 0 || k >= w.len() {
                    return [0.0; 3];
                }
                let (a, b) = (&w[k - 1], &w[k]);
                let dt = b.t_s - a.t_s;
                [0, 1, 2].map(|x| (b.position_m[x] - a.position_m[x]) / dt)
            }
        }
    }

    /// The times strictly inside (t0, t1) at which the track changes velocity, increasing.
    pub fn breaks(&self, t0_s: f64, t1_s: f64) -> impl Iterator<Item = f64> + '_ {
        let w: &[Waypoint] = match self {
            Track::Waypoints(w) => w,
            Track::Velocity { .. } => &[],
        };
        w.iter().map(|p| p.t_s).filter(move |&t| t > t0_s && t < t1_s)
    }

    /// The positions at `t0_s`, at every break inside (t0, t1), and at `t1_s`: the vertices of
    /// the polyline the track follows over [t0, t1].
    pub fn polyline(&self, t0_s: f64, t1_s: f64) -> Vec<Point> {
        let mut out = vec![self.at(t0_s)];
        out.extend(self.breaks(t0_s, t1_s).map(|t| self.at(t)));
        out.push(self.at(t1_s));
        out
    }

    /// The largest distance from the position at t = 0 the track reaches over [0, `t_s`], m.
    pub fn excursion_m(&self, t_s: f64) -> f64 {
        let p0 = self.at(0.0);
        self.polyline(0.0, t_s.max(0.0)).iter().map(|p| super::distance(p, &p0)).fold(0.0, f64::max)
    }
}

/// The times at which UAV motion from `t0_s` to `t1_s` must be split so that every track in
/// `tracks` is linear on each piece: t0, every break inside, t1, increasing and distinct.
pub(crate) fn pieces<'a>(tracks: impl IntoIterator<Item = &'a Track>, t0_s: f64, t1_s: f64) -> Vec<f64> {
    let mut t = vec![t0_s, t1_s];
    for tr in tracks {
        t.extend(tr.breaks(t0_s, t1_s));
    }
    t.sort_by(f64::total_cmp);
    t.dedup();
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn route() -> Track {
        Track::Waypoints(vec![
            Waypoint { t_s: 10.0, position_m: [0.0, 0.0, 0.0] },
            Waypoint { t_s: 20.0, position_m: [100.0, 0.0, 0.0] },
            Waypoint { t_s: 40.0, position_m: [100.0, 200.0, 0.0] },
        ])
    }

    #[test]
    fn waypoints_interpolate_and_hold() {
        let r = route();
        assert_eq!(r.at(0.0), [0.0; 3]);
        assert_eq!(r.at(10.0), [0.0; 3]);
        assert_eq!(r.at(15.0), [50.0, 0.0, 0.0]);
        assert_eq!(r.at(20.0), [100.0, 0.0, 0.0]);
        assert_eq!(r.at(30.0), [100.0, 100.0, 0.0]);
        assert_eq!(r.at(99.0), [100.0, 200.0, 0.0]);
        assert_eq!(r.velocity_at(5.0), [0.0; 3]);
        assert_eq!(r.velocity_at(12.0), [10.0, 0.0, 0.0]);
        assert_eq!(r.velocity_at(20.0), [0.0, 10.0, 0.0]);
        assert_eq!(r.velocity_at(40.0), [0.0; 3]);
        assert_eq!(r.breaks(10.0, 40.0).collect::<Vec<_>>(), vec![20.0]);
        assert_eq!(r.polyline(15.0, 30.0), vec![[50.0, 0.0, 0.0], [100.0, 0.0, 0.0], [100.0, 100.0, 0.0]]);
        // √(100² + 200²) = 223.6 m from the start at most.
        assert!((r.excursion_m(100.0) - 223.606_797_749_979).abs() < 1e-9);
        assert_eq!(pieces([&r, &r], 5.0, 25.0), vec![5.0, 10.0, 20.0, 25.0]);
    }

    #[test]
    fn constant_velocity() {
        let v = Track::Velocity { start_m: [1.0, 2.0, 0.0], velocity_mps: [3.0, -4.0, 0.0] };
        assert_eq!(v.at(2.0), [7.0, -6.0, 0.0]);
        assert_eq!(v.velocity_at(50.0), [3.0, -4.0, 0.0]);
        assert_eq!(v.breaks(0.0, 100.0).count(), 0);
        assert!((v.excursion_m(10.0) - 50.0).abs() < 1e-12);
    }
}
