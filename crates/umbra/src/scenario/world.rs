//! What the paper leaves out: the criterion of (10), what planners know of node tracks, and the
//! validation of node tracks, obstacles, the operating area and the outage criterion.

use super::{Scenario, ScenarioError, at_most, limits, positive};
use crate::model::area::OperatingArea;
use crate::model::obstacle::{Shape, check_simple};
use crate::model::track::Track;

/// How (10) is judged at each slot and node.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[non_exhaustive]
pub enum Criterion {
    /// F_j ≥ C with F_j the mean combined SNR (3): the paper's (10).
    #[default]
    Mean,
    /// P(F_j < C) ≤ ε with F_j the combined SNR under independent Rician fading (O8).
    Outage {
        /// ε, `outage_max`.
        max: f64,
    },
}

impl Criterion {
    /// The word used in files.
    pub fn name(self) -> &'static str {
        match self {
            Criterion::Mean => "mean",
            Criterion::Outage { .. } => "outage",
        }
    }

    /// ε under the outage criterion.
    pub fn outage_max(self) -> Option<f64> {
        match self {
            Criterion::Outage { max } => Some(max),
            Criterion::Mean => None,
        }
    }
}

/// What planners know of the nodes' tracks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum NodeTracks {
    /// Every track is known in advance (the paper's assumption for what it observes).
    #[default]
    Known,
    /// Tracks are unknown beyond the present: planners predict each node at constant velocity
    /// from its position now and its velocity over the last slot, and `rrt` certifies nothing.
    Unknown,
}

impl NodeTracks {
    /// The word used in files.
    pub fn name(self) -> &'static str {
        match self {
            NodeTracks::Known => "known",
            NodeTracks::Unknown => "unknown",
        }
    }
}

/// A track's waypoints: times finite, at least 0 and strictly increasing; positions finite and
/// within the extent. `key` is the track's key (`node[0].track`).
fn check_track(key: &str, track: &Track, positions: &str) -> Result<(), ScenarioError> {
    match track {
        Track::Velocity { velocity_mps, .. } => {
            let vkey = key.replace(".track", ".velocity_mps");
            for (axis, v) in ["x", "y", "z"].iter().zip(velocity_mps) {
                at_most(&format!("{vkey} ({axis})"), *v, limits::MAX_RATE)?;
            }
        }
        Track::Waypoints(w) => {
            if w.is_empty() || w.len() > limits::MAX_WAYPOINTS {
                return Err(ScenarioError::new(
                    key,
                    format!("needs 1 to {} waypoints, got {}", limits::MAX_WAYPOINTS, w.len()),
                ));
            }
            let mut last = f64::NEG_INFINITY;
            for (k, p) in w.iter().enumerate() {
                let tkey = format!("{key}[{k}].t_s");
                at_most(&tkey, p.t_s, limits::MAX_EXTENT_M)?;
                if p.t_s < 0.0 {
                    return Err(ScenarioError::new(tkey, format!("must be zero or more, got {}", p.t_s)));
                }
                if p.t_s <= last {
                    return Err(ScenarioError::new(tkey, format!("times must increase: {} follows {last}", p.t_s)));
                }
                last = p.t_s;
                for (axis, v) in ["x", "y", "z"].iter().zip(p.position_m) {
                    at_most(&format!("{key}[{k}].{positions} ({axis})"), v, limits::MAX_EXTENT_M)?;
                }
            }
        }
    }
    Ok(())
}

/// A prism's or the operating area's footprint: at most [`limits::MAX_VERTICES`] vertices,
/// within the extent, a simple polygon.
fn check_footprint(key: &str, footprint_m: &[[f64; 2]]) -> Result<(), ScenarioError> {
    if footprint_m.len() > limits::MAX_VERTICES {
        return Err(ScenarioError::new(
            key,
            format!("at most {} vertices, got {}", limits::MAX_VERTICES, footprint_m.len()),
        ));
    }
    for (v, p) in footprint_m.iter().enumerate() {
        for (axis, x) in ["x", "y"].iter().zip(p) {
            at_most(&format!("{key} (vertex {v}, {axis})"), *x, limits::MAX_EXTENT_M)?;
        }
    }
    check_simple(footprint_m).map_err(|e| ScenarioError::new(key, e.to_string()))
}

impl Scenario {
    /// An obstacle's or the area's name and band (table `table`): a name not empty and not taken
    /// by a UAV, a node or one of the first `earlier` obstacles; finite altitudes, the floor
    /// below the ceiling.
    fn check_solid(
        &self,
        table: &str,
        name: &str,
        earlier: usize,
        z_min_m: f64,
        z_max_m: f64,
    ) -> Result<(), ScenarioError> {
        let key = |f: &str| format!("{table}.{f}");
        if name.trim().is_empty() {
            return Err(ScenarioError::new(key("name"), "must not be empty"));
        }
        let taken = self.uavs.iter().map(|u| &u.name).chain(self.nodes.iter().map(|n| &n.name));
        if let Some(other) = taken.chain(self.obstacles[..earlier].iter().map(|o| &o.name)).find(|n| *n == name) {
            return Err(ScenarioError::new(key("name"), format!("duplicate name `{other}`")));
        }
        at_most(&key("z_min_m"), z_min_m, limits::MAX_EXTENT_M)?;
        at_most(&key("z_max_m"), z_max_m, limits::MAX_EXTENT_M)?;
        if z_min_m >= z_max_m {
            return Err(ScenarioError::new(key("z_max_m"), format!("must exceed z_min_m ({z_min_m}), got {z_max_m}")));
        }
        Ok(())
    }

    /// The operating area's checks: a name of its own, a band that meets the airspace, a
    /// simple footprint.
    fn validate_area(&self, area: &OperatingArea) -> Result<(), ScenarioError> {
        let key = |f: &str| format!("operating_area.{f}");
        self.check_solid("operating_area", &area.name, self.obstacles.len(), area.z_min_m, area.z_max_m)?;
        let a = &self.airspace;
        if area.z_min_m > a.z_max_m || area.z_max_m < a.z_min_m {
            return Err(ScenarioError::new(
                key("z_min_m"),
                format!(
                    "the band [{}, {}] m misses the airspace [{}, {}] m: no UAV could fly in it",
                    area.z_min_m, area.z_max_m, a.z_min_m, a.z_max_m
                ),
            ));
        }
        check_footprint(&key("footprint_m"), &area.footprint_m)
    }

    /// The checks of node tracks, obstacles and the criterion; called by [`Scenario::validate`].
    pub(super) fn validate_world(&self) -> Result<(), ScenarioError> {
        if let Criterion::Outage { max } = self.eavesdropping.criterion {
            positive("eavesdropping.outage_max", max)?;
            if max >= 1.0 {
                return Err(ScenarioError::new(
                    "eavesdropping.outage_max",
                    format!("must lie strictly between 0 and 1, got {max}"),
                ));
            }
            if self.channel.rician_k > limits::MAX_OUTAGE_RICIAN_K {
                return Err(ScenarioError::new(
                    "channel.rician_k",
                    format!(
                        "must be at most {} with criterion = \"outage\" (the range in which its inversion is tested), got {}",
                        limits::MAX_OUTAGE_RICIAN_K,
                        self.channel.rician_k
                    ),
                ));
            }
        }
        let draws = self.eavesdropping.fading_draws;
        if draws == 0 || draws > limits::MAX_FADING_DRAWS {
            return Err(ScenarioError::new(
                "eavesdropping.fading_draws",
                format!("must be between 1 and {}, got {draws}", limits::MAX_FADING_DRAWS),
            ));
        }

        let a = &self.airspace;
        let duration = self.mission.slot_s * self.mission.total_steps() as f64;
        let gap = limits::MIN_NODE_GAP_M;
        let side = |z: f64| {
            if z <= a.z_min_m - gap {
                Some(false)
            } else if z >= a.z_max_m + gap {
                Some(true)
            } else {
                None
            }
        };
        for (j, n) in self.nodes.iter().enumerate() {
            let Some(track) = &n.track else { continue };
            let key = format!("node[{j}].track");
            check_track(&key, track, "position_m")?;
            // The node must stay outside the band all mission long, on one side of it.
            let path = track.polyline(0.0, duration);
            let first = side(path[0][2]);
            if let Some(p) = path.iter().find(|p| side(p[2]).is_none() || side(p[2]) != first) {
                return Err(ScenarioError::new(
                    match track {
                        Track::Velocity { .. } => format!("node[{j}].velocity_mps"),
                        Track::Waypoints(_) => key,
                    },
                    format!(
                        "`{}` would reach altitude {} m, inside (or across) the airspace [{}, {}] m: nodes stay below z_min_m (or above z_max_m) for the whole mission",
                        n.name, p[2], a.z_min_m, a.z_max_m
                    ),
                ));
            }
            let far = track.excursion_m(duration) + n.position_m[0].abs().max(n.position_m[1].abs());
            if far > limits::MAX_EXTENT_M {
                return Err(ScenarioError::new(
                    key,
                    format!("`{}` would move {far:e} m from the origin, beyond ±{:e} m", n.name, limits::MAX_EXTENT_M),
                ));
            }
        }

        if self.obstacles.len() > limits::MAX_OBSTACLES {
            return Err(ScenarioError::new(
                "obstacle",
                format!("at most {} obstacles, got {}", limits::MAX_OBSTACLES, self.obstacles.len()),
            ));
        }
        for (k, o) in self.obstacles.iter().enumerate() {
            let key = |f: &str| format!("obstacle[{k}].{f}");
            self.check_solid(&format!("obstacle[{k}]"), &o.name, k, o.z_min_m, o.z_max_m)?;
            match &o.shape {
                Shape::Prism { footprint_m } => check_footprint(&key("footprint_m"), footprint_m)?,
                Shape::Cylinder { centre_m, radius_m } => {
                    for (axis, x) in ["x", "y"].iter().zip(centre_m) {
                        at_most(&format!("{} ({axis})", key("centre_m")), *x, limits::MAX_EXTENT_M)?;
                    }
                    positive(&key("radius_m"), *radius_m)?;
                    at_most(&key("radius_m"), *radius_m, limits::MAX_EXTENT_M)?;
                }
            }
            if let Some(track) = &o.track {
                check_track(&key("track"), track, "offset_m")?;
                if track.excursion_m(duration) > limits::MAX_EXTENT_M {
                    return Err(ScenarioError::new(
                        key("track"),
                        format!("moves beyond ±{:e} m", limits::MAX_EXTENT_M),
                    ));
                }
            }
        }
        if let Some(area) = &self.operating_area {
            self.validate_area(area)?;
        }
        for (i, u) in self.uavs.iter().enumerate() {
            if let Some(area) = &self.operating_area {
                let d = area.signed_distance_m(&u.start.position_m);
                if d < 0.0 {
                    return Err(ScenarioError::new(
                        format!("uav[{i}].position_m"),
                        format!("`{}` starts outside the operating area `{}` ({:.3} m out)", u.name, area.name, -d),
                    ));
                }
            }
            for o in &self.obstacles {
                let d = o.signed_distance_m(&u.start.position_m, 0.0);
                if d < 0.0 {
                    return Err(ScenarioError::new(
                        format!("uav[{i}].position_m"),
                        format!("`{}` starts inside obstacle `{}` ({:.3} m deep)", u.name, o.name, -d),
                    ));
                }
            }
        }
        Ok(())
    }
}
