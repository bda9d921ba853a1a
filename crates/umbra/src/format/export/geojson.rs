//! GeoJSON (RFC 7946): one FeatureCollection with a `LineString` per UAV (its states at steps
//! 0..=K·L) and a `Point` per node.
//!
//! Positions are [longitude, latitude, height] on WGS84, in that order. RFC 7946's height is
//! above the WGS84 ellipsoid, so heights here are altitude + `[origin] geoid_height_m`.
//! Properties: for a UAV, `name`, `speed_mps`, `mean_distance_min_m` (D_i), `mean_disguise`
//! (its D), `min_mean_distance_margin_m`, and the team's `eavesdropping_ratio` (E) and
//! `team_mean_disguise` (D); for a node, `name`, `eavesdropping_ratio` (its E) and
//! `min_snr_margin_db`. A foreign member `umbra` names the height datum.
//!
//! Each no-fly zone ([`GeoZone`]) follows the nodes as a `Polygon` feature: one
//! exterior ring, anticlockwise (RFC 7946's right-hand rule) and closed, of the zone's outline
//! at its ceiling (a cylinder's circumscribed [`CIRCLE_VERTICES`](super::CIRCLE_VERTICES)-gon),
//! heights ellipsoidal as above. Properties: `kind` `"no_fly_zone"`, `name`, the band `z_min_m`
//! and `z_max_m` (local z, m above the origin, at mission time 0), `shape` (`"prism"` or
//! `"cylinder"`), `radius_m` (a cylinder's radius, else `null`) and `moving`. The operating area
//! comes first, the same way, with `kind` `"operating_area"`.

use super::{GeoRun, GeoZone};
use crate::model::geodetic::Geodetic;
use serde_json::{Value, json};

/// The height datum of the GeoJSON positions.
pub const HEIGHT_DATUM: &str =
    "height above the WGS84 ellipsoid (m), RFC 7946: altitude above mean sea level + geoid_height_m";

/// The GeoJSON text of a mission.
pub fn geojson(run: &GeoRun<'_>) -> String {
    let s = run.scenario;
    let e = run.evaluation;
    let n = run.frame.geoid_height_m();
    let position = |g: &Geodetic| json!([g.longitude_deg, g.latitude_deg, g.altitude_m + n]);
    let mut features = Vec::new();
    for (i, uav) in s.uavs.iter().enumerate() {
        let per = e.uavs.get(i);
        features.push(json!({
            "type": "Feature",
            "geometry": { "type": "LineString", "coordinates": run.states[i].iter().map(position).collect::<Vec<_>>() },
            "properties": {
                "kind": "uav",
                "name": uav.name,
                "speed_mps": uav.speed_mps,
                "mean_distance_min_m": uav.mean_distance_min_m,
                "mean_disguise": per.map(|u| u.mean_disguise),
                "min_mean_distance_margin_m": per.map(|u| u.min_mean_distance_margin_m),
                "eavesdropping_ratio": e.eavesdropping_ratio,
                "team_mean_disguise": e.mean_disguise,
                "slot_s": s.mission.slot_s,
            },
        }));
    }
    for (j, (node, g)) in s.nodes.iter().zip(&run.nodes).enumerate() {
        let per = e.nodes.get(j);
        features.push(json!({
            "type": "Feature",
            "geometry": { "type": "Point", "coordinates": position(g) },
            "properties": {
                "kind": "node",
                "name": node.name,
                "eavesdropping_ratio": per.map(|p| p.eavesdropping_ratio),
                "min_snr_margin_db": per.map(|p| p.min_snr_margin_db),
            },
        }));
    }
    features.extend(run.area.iter().chain(&run.zones).map(|z| zone_feature(z, n)));
    let doc = json!({
        "type": "FeatureCollection",
        "features": Value::Array(features),
        "umbra": {
            "scenario": s.name,
            "height_datum": HEIGHT_DATUM,
            "geoid_height_m": n,
            "eavesdropping_ratio": e.eavesdropping_ratio,
            "mean_disguise": e.mean_disguise,
        },
    });
    serde_json::to_string_pretty(&doc).unwrap_or_default() + "\n"
}

/// A no-fly zone's `Polygon` feature, heights ellipsoidal with geoid height `geoid_height_m`.
pub fn zone_feature(z: &GeoZone, geoid_height_m: f64) -> Value {
    let position = |g: &Geodetic| json!([g.longitude_deg, g.latitude_deg, g.altitude_m + geoid_height_m]);
    let mut ring: Vec<Value> = z.ceiling.iter().map(position).collect();
    if let Some(first) = ring.first().cloned() {
        ring.push(first);
    }
    json!({
        "type": "Feature",
        "geometry": { "type": "Polygon", "coordinates": [ring] },
        "properties": {
            "kind": if z.keep_in { "operating_area" } else { "no_fly_zone" },
            "name": z.name,
            "z_min_m": z.z_min_m,
            "z_max_m": z.z_max_m,
            "shape": if z.circle.is_some() { "cylinder" } else { "prism" },
            "radius_m": z.circle.map(|c| c.radius_m),
            "moving": z.moving,
        },
    })
}
