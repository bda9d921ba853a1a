//! The TOML schema of what the paper leaves out: node tracks, obstacles and the operating area.

use super::parse::RawNode;
use super::{Node, ScenarioError};
use crate::model::area::OperatingArea;
use crate::model::geodetic::{EnuFrame, Geodetic};
use crate::model::obstacle::{Obstacle, Shape};
use crate::model::track::{Track, Waypoint};
use serde::{Deserialize, Serialize};

/// A waypoint of a node's track.
#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawWaypoint {
    pub(super) t_s: f64,
    pub(super) position_m: Vec<f64>,
}

/// A waypoint of an obstacle's track: the offset of its shape.
#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawOffset {
    t_s: f64,
    offset_m: Vec<f64>,
}

/// `[[obstacle]]`.
#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawObstacle {
    name: String,
    kind: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    footprint_m: Option<Vec<Vec<f64>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    centre_m: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius_m: Option<f64>,
    z_min_m: f64,
    z_max_m: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    velocity_mps: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    track: Vec<RawOffset>,
}

/// `[operating_area]`: a footprint in metres or in degrees, and an altitude band in metres.
#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawArea {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    footprint_m: Option<Vec<Vec<f64>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    footprint_geo: Option<Vec<Vec<f64>>>,
    z_min_m: f64,
    z_max_m: f64,
}

/// The operating area from its table: `footprint_m` ([x, y] in metres) or `footprint_geo`
/// ([latitude °, longitude °], which needs `[origin]`; each vertex is placed at the origin's
/// altitude and its x and y kept), never both.
pub(super) fn area_of(a: RawArea, frame: Option<&EnuFrame>) -> Result<OperatingArea, ScenarioError> {
    let key = |f: &str| format!("operating_area.{f}");
    let footprint_m = match (a.footprint_m, a.footprint_geo) {
        (Some(_), Some(_)) => {
            return Err(ScenarioError::new(key("footprint_geo"), "give `footprint_m` or `footprint_geo`, not both"));
        }
        (None, None) => {
            return Err(ScenarioError::new(
                key("footprint_m"),
                "missing: give `footprint_m = [[x, y], …]` (metres) or `footprint_geo = [[latitude °, longitude °], …]` (with [origin])",
            ));
        }
        (Some(f), None) => f
            .iter()
            .enumerate()
            .map(|(v, p)| match *p.as_slice() {
                [x, y] => Ok([x, y]),
                _ => Err(ScenarioError::new(
                    key("footprint_m"),
                    format!("vertex {v} must be [x, y] in metres, got {} numbers", p.len()),
                )),
            })
            .collect::<Result<Vec<_>, _>>()?,
        (None, Some(g)) => {
            let Some(frame) = frame else {
                return Err(ScenarioError::new(
                    key("footprint_geo"),
                    "needs an [origin] table (latitude_deg, longitude_deg, altitude_m): without it there is no frame to place it in",
                ));
            };
            let altitude_m = frame.origin().altitude_m;
            g.iter()
                .enumerate()
                .map(|(v, p)| match *p.as_slice() {
                    [lat, lon] if lat.is_finite() && lon.is_finite() && lat.abs() <= 90.0 && lon.abs() <= 180.0 => {
                        let [x, y, _] = frame.to_local(&Geodetic { latitude_deg: lat, longitude_deg: lon, altitude_m });
                        Ok([x, y])
                    }
                    _ => Err(ScenarioError::new(
                        key("footprint_geo"),
                        format!("vertex {v} must be [latitude ° in [−90, 90], longitude ° in [−180, 180]], got {p:?}"),
                    )),
                })
                .collect::<Result<Vec<_>, _>>()?
        }
    };
    Ok(OperatingArea {
        name: a.name.unwrap_or_else(|| OperatingArea::DEFAULT_NAME.to_string()),
        footprint_m,
        z_min_m: a.z_min_m,
        z_max_m: a.z_max_m,
    })
}

/// The table of an operating area, its footprint in metres.
pub(super) fn raw_area(a: &OperatingArea) -> RawArea {
    RawArea {
        name: (a.name != OperatingArea::DEFAULT_NAME).then(|| a.name.clone()),
        footprint_m: Some(a.footprint_m.iter().map(|v| v.to_vec()).collect()),
        footprint_geo: None,
        z_min_m: a.z_min_m,
        z_max_m: a.z_max_m,
    }
}

/// [x, y] (z = 0) or [x, y, z].
pub(super) fn point_of(v: &[f64]) -> Option<[f64; 3]> {
    match *v {
        [x, y] => Some([x, y, 0.0]),
        [x, y, z] => Some([x, y, z]),
        _ => None,
    }
}

/// A node's track from its `velocity_mps` or `[[node.track]]` (not both), given its position
/// at t = 0 when it has one.
pub(super) fn node_track(j: usize, n: &mut RawNode) -> Result<Option<Track>, ScenarioError> {
    let key = |f: &str| format!("node[{j}].{f}");
    match (n.velocity_mps.take(), std::mem::take(&mut n.track)) {
        (None, w) if w.is_empty() => Ok(None),
        (Some(_), w) if !w.is_empty() => {
            Err(ScenarioError::new(key("velocity_mps"), "give `velocity_mps` or `[[node.track]]`, not both"))
        }
        (Some(v), _) => {
            let v = point_of(&v).ok_or_else(|| {
                ScenarioError::new(
                    key("velocity_mps"),
                    format!("must be [vx, vy] or [vx, vy, vz] in m/s, got {} numbers", v.len()),
                )
            })?;
            Ok(Some(Track::Velocity { start_m: [0.0; 3], velocity_mps: v }))
        }
        (None, w) => {
            let mut out = Vec::with_capacity(w.len());
            for (k, p) in w.into_iter().enumerate() {
                let position_m = point_of(&p.position_m).ok_or_else(|| {
                    ScenarioError::new(
                        format!("node[{j}].track[{k}].position_m"),
                        format!("must be [x, y] or [x, y, z] in metres, got {} numbers", p.position_m.len()),
                    )
                })?;
                out.push(Waypoint { t_s: p.t_s, position_m });
            }
            Ok(Some(Track::Waypoints(out)))
        }
    }
}

pub(super) fn obstacle_of(k: usize, o: RawObstacle) -> Result<Obstacle, ScenarioError> {
    let key = |f: &str| format!("obstacle[{k}].{f}");
    let pair = |f: &str, v: &[f64]| -> Result<[f64; 2], ScenarioError> {
        match *v {
            [x, y] => Ok([x, y]),
            _ => Err(ScenarioError::new(key(f), format!("must be [x, y] in metres, got {} numbers", v.len()))),
        }
    };
    let shape = match o.kind.as_str() {
        "prism" => {
            if o.centre_m.is_some() || o.radius_m.is_some() {
                return Err(ScenarioError::new(key("kind"), "a prism has `footprint_m`, not `centre_m` or `radius_m`"));
            }
            let f = o.footprint_m.ok_or_else(|| {
                ScenarioError::new(key("footprint_m"), "missing: a prism needs `footprint_m = [[x, y], …]`")
            })?;
            Shape::Prism { footprint_m: f.iter().map(|v| pair("footprint_m", v)).collect::<Result<_, _>>()? }
        }
        "cylinder" => {
            if o.footprint_m.is_some() {
                return Err(ScenarioError::new(
                    key("kind"),
                    "a cylinder has `centre_m` and `radius_m`, not `footprint_m`",
                ));
            }
            let c = o
                .centre_m
                .ok_or_else(|| ScenarioError::new(key("centre_m"), "missing: a cylinder needs `centre_m = [x, y]`"))?;
            let r = o
                .radius_m
                .ok_or_else(|| ScenarioError::new(key("radius_m"), "missing: a cylinder needs `radius_m`"))?;
            Shape::Cylinder { centre_m: pair("centre_m", &c)?, radius_m: r }
        }
        other => {
            return Err(ScenarioError::new(
                key("kind"),
                format!("unknown obstacle kind `{other}`; expected prism or cylinder"),
            ));
        }
    };
    let track = match (o.velocity_mps, o.track) {
        (None, w) if w.is_empty() => None,
        (Some(_), w) if !w.is_empty() => {
            return Err(ScenarioError::new(
                key("velocity_mps"),
                "give `velocity_mps` or `[[obstacle.track]]`, not both",
            ));
        }
        (Some(v), _) => Some(Track::Velocity {
            start_m: [0.0; 3],
            velocity_mps: point_of(&v).ok_or_else(|| {
                ScenarioError::new(
                    key("velocity_mps"),
                    format!("must be [vx, vy] or [vx, vy, vz] in m/s, got {} numbers", v.len()),
                )
            })?,
        }),
        (None, w) => Some(Track::Waypoints(
            w.into_iter()
                .enumerate()
                .map(|(i, p)| {
                    Ok(Waypoint {
                        t_s: p.t_s,
                        position_m: point_of(&p.offset_m).ok_or_else(|| {
                            ScenarioError::new(
                                format!("obstacle[{k}].track[{i}].offset_m"),
                                format!("must be [dx, dy] or [dx, dy, dz] in metres, got {} numbers", p.offset_m.len()),
                            )
                        })?,
                    })
                })
                .collect::<Result<_, ScenarioError>>()?,
        )),
    };
    Ok(Obstacle { name: o.name, shape, z_min_m: o.z_min_m, z_max_m: o.z_max_m, track })
}

pub(super) fn raw_obstacle(o: &Obstacle) -> RawObstacle {
    let (kind, footprint_m, centre_m, radius_m) = match &o.shape {
        Shape::Prism { footprint_m } => ("prism", Some(footprint_m.iter().map(|v| v.to_vec()).collect()), None, None),
        Shape::Cylinder { centre_m, radius_m } => ("cylinder", None, Some(centre_m.to_vec()), Some(*radius_m)),
    };
    let (velocity_mps, track) = match &o.track {
        None => (None, Vec::new()),
        Some(Track::Velocity { velocity_mps, .. }) => (Some(velocity_mps.to_vec()), Vec::new()),
        Some(Track::Waypoints(w)) => {
            (None, w.iter().map(|p| RawOffset { t_s: p.t_s, offset_m: p.position_m.to_vec() }).collect())
        }
    };
    RawObstacle {
        name: o.name.clone(),
        kind: kind.to_string(),
        footprint_m,
        centre_m,
        radius_m,
        z_min_m: o.z_min_m,
        z_max_m: o.z_max_m,
        velocity_mps,
        track,
    }
}

pub(super) fn raw_node(n: &Node) -> RawNode {
    let (position_m, velocity_mps, track) = match &n.track {
        None => (Some(n.position_m.to_vec()), None, Vec::new()),
        Some(Track::Velocity { velocity_mps, .. }) => {
            (Some(n.position_m.to_vec()), Some(velocity_mps.to_vec()), Vec::new())
        }
        Some(Track::Waypoints(w)) => {
            (None, None, w.iter().map(|p| RawWaypoint { t_s: p.t_s, position_m: p.position_m.to_vec() }).collect())
        }
    };
    RawNode { name: n.name.clone(), position_m, position_geo: None, velocity_mps, track }
}
