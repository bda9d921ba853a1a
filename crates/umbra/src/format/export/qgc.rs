//! QGroundControl `.plan` files: one per UAV, in the Plan file format QGroundControl
//! documents (`fileType` "Plan", `version` 1, `mission.version` 2).
//!
//! The mission's items are `SimpleItem`s:
//!
//! 1. `MAV_CMD_DO_CHANGE_SPEED` (178) to the UAV's speed V_i (airspeed), so the autopilot flies
//!    the legs at the speed the plan assumes (`cruiseSpeed` only informs QGroundControl's
//!    estimates);
//! 2. one `MAV_CMD_NAV_WAYPOINT` (16) per slot instant, steps 0..=K·L of trajectory.csv, in
//!    `MAV_FRAME_GLOBAL` (0: altitude above mean sea level; `AltitudeMode` 2, absolute).
//!
//! **Turns and climbs.** (13) flies each slot as a straight leg of V_i·τ and turns at the slot
//! instant. A waypoint's acceptance radius (param 2) is V_i·τ/2: the autopilot switches to the
//! next leg half a slot before each waypoint, where the flyable path of docs/flight.md begins
//! the arc that replaces (13)'s corner (at most U_i·τ of turn over τ seconds). Pass radius
//! (param 3) is 0 and yaw (param 4) is left to the autopilot (`null`). A climb is the next
//! waypoint's altitude: the autopilot climbs along the leg, at most W_i·τ per leg.
//!
//! `plannedHomePosition` is the ground point (z = 0) below the start; `rallyPoints` is present
//! and empty. An `umbra` member names the altitude datum.
//!
//! **Geofence.** `geoFence` (version 2) holds every no-fly zone of the scenario as an
//! exclusion fence (`inclusion` false, fence `version` 1): a prism as a `polygon` of
//! [latitude, longitude] vertices (its footprint at the zone's ceiling, listed anticlockwise),
//! a cylinder as a `circle` with its `center` and `radius` (m). QGroundControl's geofence is
//! two-dimensional: it has no altitude band, so a zone that starts above the ground or ends
//! below the ceiling of the airspace is fenced at every altitude. The `umbra` member then says
//! so (`geofence`) and gives each zone's band (`no_fly_zones`: name, `z_min_m`, `z_max_m`,
//! `moving`). A moving zone is fenced where it is at mission time 0. The operating area comes
//! first among the polygons, as an inclusion fence (`inclusion` true) over its footprint, and
//! the `umbra` member's `operating_area` gives its name and band.

use super::{GeoRun, GeoZone};
use crate::model::geodetic::ALTITUDE_DATUM;
use serde_json::{Value, json};

/// `MAV_CMD_NAV_WAYPOINT`.
pub const MAV_CMD_NAV_WAYPOINT: u16 = 16;
/// `MAV_CMD_DO_CHANGE_SPEED`.
pub const MAV_CMD_DO_CHANGE_SPEED: u16 = 178;
/// `MAV_FRAME_GLOBAL`: latitude, longitude, altitude above mean sea level.
pub const MAV_FRAME_GLOBAL: u8 = 0;
/// `MAV_FRAME_MISSION`: a command that has no position.
pub const MAV_FRAME_MISSION: u8 = 2;
/// QGroundControl's `AltitudeMode` for `MAV_FRAME_GLOBAL` (absolute, AMSL).
pub const QGC_ALTITUDE_MODE_ABSOLUTE: u8 = 2;

/// The acceptance radius of UAV i's waypoints, m: V_i·τ/2.
pub fn acceptance_radius_m(run: &GeoRun<'_>, i: usize) -> f64 {
    0.5 * run.scenario.uavs[i].speed_mps * run.scenario.mission.slot_s
}

/// The `.plan` JSON of UAV `i` (keys sorted, as QGroundControl writes them).
pub fn plan_json(run: &GeoRun<'_>, i: usize) -> String {
    let s = run.scenario;
    let uav = &s.uavs[i];
    let accept = acceptance_radius_m(run, i);
    let mut items = vec![json!({
        "autoContinue": true,
        "command": MAV_CMD_DO_CHANGE_SPEED,
        "doJumpId": 1,
        "frame": MAV_FRAME_MISSION,
        "params": [0, uav.speed_mps, -1, 0, 0, 0, 0],
        "type": "SimpleItem",
    })];
    for (step, g) in run.states[i].iter().enumerate() {
        items.push(json!({
            "AMSLAltAboveTerrain": Value::Null,
            "Altitude": g.altitude_m,
            "AltitudeMode": QGC_ALTITUDE_MODE_ABSOLUTE,
            "autoContinue": true,
            "command": MAV_CMD_NAV_WAYPOINT,
            "doJumpId": step + 2,
            "frame": MAV_FRAME_GLOBAL,
            "params": [0, accept, 0, Value::Null, g.latitude_deg, g.longitude_deg, g.altitude_m],
            "type": "SimpleItem",
        }));
    }
    let start = run.trajectory.states[i][0].position_m;
    let home = run.frame.to_geodetic(&[start[0], start[1], 0.0]);
    let mut plan = json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "Umbra",
        "mission": {
            "version": 2,
            "firmwareType": 0,
            "vehicleType": 1,
            "cruiseSpeed": uav.speed_mps,
            "hoverSpeed": uav.speed_mps,
            "globalPlanAltitudeMode": QGC_ALTITUDE_MODE_ABSOLUTE,
            "plannedHomePosition": [home.latitude_deg, home.longitude_deg, home.altitude_m],
            "items": items,
        },
        "geoFence": geofence(run.area.as_ref(), &run.zones),
        "rallyPoints": { "version": 2, "points": [] },
        "umbra": {
            "scenario": s.name,
            "uav": uav.name,
            "altitude_datum": ALTITUDE_DATUM,
            "slot_s": s.mission.slot_s,
            "acceptance_radius_m": accept,
        },
    });
    if !run.zones.is_empty() {
        plan["umbra"]["geofence"] = json!(GEOFENCE_NOTE);
        plan["umbra"]["no_fly_zones"] = run
            .zones
            .iter()
            .map(|z| json!({ "name": z.name, "z_min_m": z.z_min_m, "z_max_m": z.z_max_m, "moving": z.moving }))
            .collect();
    }
    if let Some(a) = &run.area {
        plan["umbra"]["operating_area"] =
            json!({ "name": a.name, "z_min_m": a.z_min_m, "z_max_m": a.z_max_m, "fence": AREA_NOTE });
    }
    serde_json::to_string_pretty(&plan).unwrap_or_default() + "\n"
}

/// What the `umbra` member says of the geofence when there are no-fly zones.
pub const GEOFENCE_NOTE: &str = "every no-fly zone is an exclusion fence over its outline at all altitudes (a QGroundControl geofence has no altitude band: see no_fly_zones for each band); moving zones where they are at mission time 0";

/// What the `umbra` member says of the operating area's fence.
pub const AREA_NOTE: &str = "the operating area is the inclusion fence over its outline at all altitudes (a QGroundControl geofence has no altitude band: z_min_m and z_max_m give it)";

/// The `geoFence` object: the operating area's inclusion polygon first, then one exclusion
/// polygon or circle per zone, in the scenario's order within each list.
pub fn geofence(area: Option<&GeoZone>, zones: &[GeoZone]) -> Value {
    let mut circles = Vec::new();
    let mut polygons: Vec<Value> = area
        .iter()
        .map(|a| {
            json!({
                "inclusion": true,
                "polygon": a.ceiling.iter().map(|g| json!([g.latitude_deg, g.longitude_deg])).collect::<Vec<_>>(),
                "version": 1,
            })
        })
        .collect();
    for z in zones {
        match &z.circle {
            Some(c) => circles.push(json!({
                "circle": { "center": [c.centre.latitude_deg, c.centre.longitude_deg], "radius": c.radius_m },
                "inclusion": false,
                "version": 1,
            })),
            None => polygons.push(json!({
                "inclusion": false,
                "polygon": z.ceiling.iter().map(|g| json!([g.latitude_deg, g.longitude_deg])).collect::<Vec<_>>(),
                "version": 1,
            })),
        }
    }
    json!({ "version": 2, "circles": circles, "polygons": polygons })
}
