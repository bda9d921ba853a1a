//! What moves around the team: the nodes' tracks and the obstacles, and what a planner knows
//! of them in the interval it plans.
//!
//! A [`World`] holds every obstacle, the operating area, and each node's track (none: stationary). The evaluator
//! reads it at any instant ([`World::node_at`], [`World::clearance`]). A planner plans one
//! interval against its [`IntervalNodes`]: the nodes' positions at the interval's slot instants and over
//! the next interval (where its terminal certificate must hold), either as the tracks say
//! (tracks known in advance, the paper's assumption) or, when the scenario declares them unknown
//! beyond the present, predicted at constant velocity from what was seen up to the interval's
//! start. With stationary nodes these are empty and every planner reads the same node
//! positions as before.

use super::Point;
use super::area::OperatingArea;
use super::obstacle::Obstacle;
use super::track::Track;

/// Obstacles and node tracks. See the [module docs](self).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct World {
    /// Every obstacle, in scenario order.
    pub obstacles: Vec<Obstacle>,
    /// Where the team may fly (`None`: anywhere in the airspace). In [`World::clearance`] and
    /// [`World::segment_hit`] it has index `obstacles.len()`, after every obstacle.
    pub area: Option<OperatingArea>,
    /// Per node, its track (`None`: stationary at its position).
    pub node_tracks: Vec<Option<Track>>,
    /// Whether planners know the node tracks in advance (otherwise they predict them).
    pub tracks_known: bool,
}

/// The nodes as a planner sees them over one interval (empty vectors: stationary nodes).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IntervalNodes {
    /// The mission step of the interval's first slot (0: no interval set).
    pub first_step: usize,
    /// Time of the interval's slot 0, s.
    pub start_s: f64,
    /// Node positions at slots 0..=L of the interval, index l·M + j; empty when every node is
    /// stationary.
    pub nodes: Vec<Point>,
    /// Per horizon h = 1..=H (index h − 1), per node, the polyline it follows over the h
    /// intervals after this one, for terminal certificates; empty when every node is stationary.
    pub windows: Vec<Vec<Vec<Point>>>,
    /// Instants inside a slot at which a node track turns: (slot l ≥ 1, fraction of the slot in
    /// (0, 1), every node's position then).
    pub breaks: Vec<(usize, f64, Vec<Point>)>,
}

impl World {
    /// Whether some node moves.
    pub fn has_moving_nodes(&self) -> bool {
        self.node_tracks.iter().any(Option::is_some)
    }

    /// Whether anything constrains where a UAV may be: an obstacle or the operating area.
    pub fn has_obstacles(&self) -> bool {
        !self.obstacles.is_empty() || self.area.is_some()
    }

    /// Whether `p` is strictly inside an obstacle or outside the operating area at `t_s`. (O1), (O9)
    pub fn forbids(&self, p: &Point, t_s: f64) -> bool {
        self.obstacles.iter().any(|o| o.contains(p, t_s)) || self.area.as_ref().is_some_and(|a| a.excludes(p))
    }

    /// Whether anything moves (a node or an obstacle): planning then depends on the interval.
    pub fn moves(&self) -> bool {
        self.has_moving_nodes() || self.obstacles.iter().any(Obstacle::is_moving)
    }

    /// Node j's position at time `t_s` (`fixed`: its position when it has no track).
    #[inline]
    pub fn node_at(&self, j: usize, t_s: f64, fixed: &Point) -> Point {
        match self.node_tracks.get(j) {
            Some(Some(track)) => track.at(t_s),
            _ => *fixed,
        }
    }

    /// The smallest signed distance from `p` to any obstacle, or to the outside of the operating
    /// area, at `t_s`, and that solid's index (negative: inside the obstacle, outside the area;
    /// the area's index is `obstacles.len()`); `None` without either. (O1), (O9)
    pub fn clearance(&self, p: &Point, t_s: f64) -> Option<(f64, usize)> {
        let area = self.area.as_ref().map(|a| (a.signed_distance_m(p), self.obstacles.len()));
        self.obstacles
            .iter()
            .enumerate()
            .map(|(k, o)| (o.signed_distance_m(p, t_s), k))
            .chain(area)
            .fold(None, |best: Option<(f64, usize)>, c| if best.is_none_or(|b| c.0 < b.0) { Some(c) } else { best })
    }

    /// The least signed distance along a straight segment of (13) from `a` at `t0_s` to `b` at
    /// `t1_s` to any obstacle or the outside of the operating area (∞ without either). (O1), (O9)
    pub fn segment_clearance(&self, a: &Point, b: &Point, t0_s: f64, t1_s: f64) -> f64 {
        self.obstacles
            .iter()
            .map(|o| o.segment_min_signed_distance_m(a, b, t0_s, t1_s))
            .chain(self.area.as_ref().map(|r| r.segment_min_signed_distance_m(a, b)))
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether a straight segment of (13) from `a` at `t0_s` to `b` at `t1_s` stays out of every
    /// obstacle inflated by `margin_m`, and `margin_m` inside the operating area. (O2), (O9)
    pub fn segment_clear(&self, a: &Point, b: &Point, t0_s: f64, t1_s: f64, margin_m: f64) -> bool {
        self.obstacles.iter().all(|o| !o.segment_hits(a, b, t0_s, t1_s, margin_m))
            && self.area.as_ref().is_none_or(|r| !r.segment_leaves(a, b, margin_m))
    }

    /// The index of the first obstacle a straight segment enters, if any, else
    /// `obstacles.len()` when it leaves the operating area.
    pub fn segment_hit(&self, a: &Point, b: &Point, t0_s: f64, t1_s: f64) -> Option<usize> {
        self.obstacles
            .iter()
            .position(|o| o.segment_hits(a, b, t0_s, t1_s, 0.0))
            .or_else(|| self.area.as_ref().filter(|r| r.segment_leaves(a, b, 0.0)).map(|_| self.obstacles.len()))
    }

    /// Whether the annulus r_in ≤ |x − centre| ≤ r_out at altitude `z_m` stays out of every
    /// obstacle inflated by `margin_m` over [`t0_s`, `t1_s`], and `margin_m` inside the operating
    /// area. (O3), (O9)
    #[allow(clippy::too_many_arguments)]
    pub fn ring_clear(
        &self,
        centre: [f64; 2],
        z_m: f64,
        r_in_m: f64,
        r_out_m: f64,
        t0_s: f64,
        t1_s: f64,
        margin_m: f64,
    ) -> bool {
        self.obstacles.iter().all(|o| !o.ring_hits(centre, z_m, r_in_m, r_out_m, t0_s, t1_s, margin_m))
            && self.area.as_ref().is_none_or(|a| !a.ring_leaves(centre, z_m, r_out_m, margin_m))
    }

    /// Node j's track as a planner at time `now_s` sees it: the track itself when tracks are
    /// known, else the constant-velocity prediction from its position now and its velocity over
    /// the last `slot_s` (at t = 0, its initial velocity).
    fn seen(&self, j: usize, now_s: f64, slot_s: f64) -> Option<Track> {
        let track = self.node_tracks.get(j)?.as_ref()?;
        if self.tracks_known {
            return Some(track.clone());
        }
        let p = track.at(now_s);
        let v = if now_s <= 0.0 {
            track.velocity_at(0.0)
        } else {
            let q = track.at(now_s - slot_s);
            [0, 1, 2].map(|x| (p[x] - q[x]) / slot_s)
        };
        Some(Track::Velocity { start_m: [0, 1, 2].map(|x| p[x] - v[x] * now_s), velocity_mps: v }) // (T2)
    }

    /// The nodes over the interval whose slot 0 is at `start_s`, of `slots` slots of `slot_s`, for
    /// nodes stationary at `fixed` unless they have tracks, with certificate windows over the
    /// next 1..=`horizons` intervals.
    pub fn interval_nodes(
        &self,
        fixed: &[Point],
        start_s: f64,
        slots: usize,
        slot_s: f64,
        horizons: usize,
    ) -> IntervalNodes {
        if !self.has_moving_nodes() {
            return IntervalNodes { start_s, ..IntervalNodes::default() };
        }
        let tracks: Vec<Option<Track>> = (0..fixed.len()).map(|j| self.seen(j, start_s, slot_s)).collect();
        let at = |j: usize, t: f64| tracks[j].as_ref().map_or(fixed[j], |tr| tr.at(t));
        let m = fixed.len();
        let mut nodes = Vec::with_capacity((slots + 1) * m);
        for l in 0..=slots {
            let t = start_s + l as f64 * slot_s;
            nodes.extend((0..m).map(|j| at(j, t)));
        }
        let w0 = start_s + slots as f64 * slot_s;
        let windows = (1..=horizons.max(1))
            .map(|h| {
                let w1 = start_s + (1 + h) as f64 * slots as f64 * slot_s;
                (0..m).map(|j| tracks[j].as_ref().map_or_else(|| vec![fixed[j]], |tr| tr.polyline(w0, w1))).collect()
            })
            .collect();
        let mut breaks = Vec::new();
        for l in 1..=slots {
            let (t0, t1) = (start_s + (l - 1) as f64 * slot_s, start_s + l as f64 * slot_s);
            let mut times: Vec<f64> = tracks.iter().flatten().flat_map(|tr| tr.breaks(t0, t1)).collect();
            times.sort_by(f64::total_cmp);
            times.dedup();
            for t in times {
                breaks.push((l, (t - t0) / slot_s, (0..m).map(|j| at(j, t)).collect()));
            }
        }
        IntervalNodes { first_step: 0, start_s, nodes, windows, breaks }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::track::Waypoint;

    #[test]
    fn frames_follow_known_tracks_and_predict_unknown_ones() {
        let track = Track::Waypoints(vec![
            Waypoint { t_s: 0.0, position_m: [0.0, 0.0, 0.0] },
            Waypoint { t_s: 10.0, position_m: [100.0, 0.0, 0.0] },
            Waypoint { t_s: 20.0, position_m: [100.0, 100.0, 0.0] },
        ]);
        let mut w = World { obstacles: vec![], area: None, node_tracks: vec![Some(track), None], tracks_known: true };
        let fixed = [[0.0; 3], [500.0, 0.0, 0.0]];
        // Interval from t = 5 s of 3 slots of 2 s: slots at 5, 7, 9, 11.
        let f = w.interval_nodes(&fixed, 5.0, 3, 2.0, 2);
        let xs: Vec<[f64; 3]> = (0..4).map(|l| f.nodes[l * 2]).collect();
        assert_eq!(xs, vec![[50.0, 0.0, 0.0], [70.0, 0.0, 0.0], [90.0, 0.0, 0.0], [100.0, 10.0, 0.0]]);
        assert_eq!(f.nodes[7], [500.0, 0.0, 0.0]);
        // The turn at t = 10 s falls in slot 3 (9 → 11 s), half way.
        assert_eq!(f.breaks, vec![(3, 0.5, vec![[100.0, 0.0, 0.0], [500.0, 0.0, 0.0]])]);
        // The next interval, 11 → 17 s, is straight along y.
        assert_eq!(f.windows[0][0], vec![[100.0, 10.0, 0.0], [100.0, 70.0, 0.0]]);
        assert_eq!(f.windows[0][1], vec![[500.0, 0.0, 0.0]]);
        // Over two intervals, 11 → 23 s: the track ends at t = 20 s and is held there.
        assert_eq!(f.windows[1][0], vec![[100.0, 10.0, 0.0], [100.0, 100.0, 0.0], [100.0, 100.0, 0.0]]);
        // Unknown beyond the present: at t = 9 s the node was seen moving +x at 10 m/s, so it is
        // predicted at (100 + 10·2, 0) at t = 11 s, where in truth it has turned.
        w.tracks_known = false;
        let p = w.interval_nodes(&fixed, 9.0, 3, 2.0, 1);
        assert_eq!(p.nodes[2], [110.0, 0.0, 0.0]);
        assert!(p.breaks.is_empty());
        assert_eq!(w.node_at(0, 11.0, &fixed[0]), [100.0, 10.0, 0.0]);
        // Stationary nodes: an empty frame.
        let s = World::default().interval_nodes(&fixed, 0.0, 3, 1.0, 1);
        assert!(s.nodes.is_empty() && s.windows.is_empty());
    }
}
