//! GeoJSON (RFC 7946): one FeatureCollection with a `LineString` per UAV (its states at steps
//! 0..=K·L) and a `Point` per node.
//!
//! Positions are [longitude, latitude, height] on WGS84, in that order. RFC 7946's height is
//! above the WGS84 ellipsoid, so heights here are altitude + `[origin] geoid_height_m`.
//! Properties: for a UAV, `name`, `speed_mps`, `mean_distance_min_m` (D_i), `mean_disguise`
//! (its D), `min_mean_distance_margin_m`, and the team's `eavesdropping_ratio` (E) and
//! `team_mean_disguise` (D); for a node, `name`, `eavesdropping_ratio` (its E) and
//! `min_snr_margin_db`. A foreign member `umbra` names the height datum.

use super::GeoRun;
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
